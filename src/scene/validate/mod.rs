//! # Validation: raw scene → [`Scene`]
//!
//! Raw scene → validated [`Scene`]: every check on user input lives here, before any
//! computing starts. Each error names its key and the way out.

use super::raw::*;
use super::*;
mod attitude;
mod inertial;
mod motion;
mod sensors;

use crate::numerics::sampling::sample_count;
use crate::numerics::window::Window;
pub use attitude::MAX_LEVER_ARM_M;
use attitude::{validate_attitude, validate_lever_arm, validate_lever_arm_attitude};
use motion::validate_motion;
use sensors::validate_nav;
pub use sensors::{RDSS_DEFAULT_HEADING_DEG, RDSS_DEFAULT_ORIGIN, RDSS_DEFAULT_RANGE_STD_M};

/// Names of the strategies this build knows (MODEL.md §5).
pub const KNOWN_STRATEGIES: &[&str] = &[
    "none",
    "imu",
    "geostar",
    "imu+geostar",
    "imu+geostar-rts",
    "truth",
];

/// A number as a message shows it: exponent form when plain digits would run long.
pub fn num(v: f64) -> String {
    let a = v.abs();
    if v.is_finite() && a != 0.0 && !(1e-4..1e15).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// A length or time for a message: two decimals, or [`num`] when that would run long.
fn num_short(v: f64) -> String {
    if v.is_finite() && v.abs() < 1e9 {
        format!("{v:.2}")
    } else {
        num(v)
    }
}

/// The largest magnitude any dimensional key may take (Hz, m, s, m², dB): a light year is
/// 9.5e15 m, and every product the simulator forms of two such values (r², f·r/c) stays far
/// inside f64. Beyond it a value is a typo, and it would overflow a later stage into NaN.
pub const MAX_MAGNITUDE: f64 = 1e15;

fn finite(key: &str, v: f64) -> Result<f64, SceneError> {
    if !v.is_finite() {
        return Err(SceneError::new(
            key,
            format!("is {}: give a finite number", num(v)),
        ));
    }
    if v.abs() > MAX_MAGNITUDE {
        return Err(SceneError::new(
            key,
            format!(
                "is {}: beyond ±1e15, outside any physical range of this simulator (it would \
                 overflow a later stage): give a physical value",
                num(v)
            ),
        ));
    }
    Ok(v)
}

/// `v` must not exceed `max` (a bound from physics, `why`).
fn at_most(key: &str, v: f64, max: f64, why: &str) -> Result<f64, SceneError> {
    if v <= max {
        Ok(v)
    } else {
        Err(SceneError::new(
            key,
            format!("is {}: above {}, {why}", num(v), num(max)),
        ))
    }
}

fn positive(key: &str, v: f64) -> Result<f64, SceneError> {
    finite(key, v)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(SceneError::new(
            key,
            format!("is {}: it must be greater than zero", num(v)),
        ))
    }
}

fn non_negative(key: &str, v: f64) -> Result<f64, SceneError> {
    finite(key, v)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(SceneError::new(
            key,
            format!("is {}: it must not be negative", num(v)),
        ))
    }
}

fn int_in(key: &str, v: i64, lo: i64, hi: i64) -> Result<usize, SceneError> {
    if (lo..=hi).contains(&v) {
        Ok(v as usize)
    } else {
        Err(SceneError::new(
            key,
            format!("is {v}: use a whole number from {lo} to {hi}"),
        ))
    }
}

mod doppler_centroid;
mod names;
mod squint;
mod strategies;
use names::amplitude;
pub use names::{MAX_AMPLITUDE, check_name};
pub use squint::MAX_SQUINT_DEG;
use strategies::parse_focusers;
pub use strategies::{validate_strategies, with_focuser, with_focusers};

fn window(key: &str, spec: Option<&str>) -> Result<Window, SceneError> {
    Window::parse(spec.unwrap_or("uniform")).map_err(|e| SceneError::new(key, e.0))
}

/// Validates a raw scene and fills its defaults.
pub fn validate(raw: RawScene) -> Result<Scene, SceneError> {
    let r = &raw.radar;
    let radar = Radar {
        carrier_hz: at_most(
            "radar.carrier_hz",
            positive("radar.carrier_hz", r.carrier_hz)?,
            3e12,
            "the top of the terahertz band (wavelength 0.1 mm): give the carrier in Hz, e.g. 9.6e9",
        )?,
        bandwidth_hz: positive("radar.bandwidth_hz", r.bandwidth_hz)?,
        sample_rate_hz: positive("radar.sample_rate_hz", r.sample_rate_hz)?,
        pulse_len_s: positive("radar.pulse_len_s", r.pulse_len_s)?,
        prf_hz: positive("radar.prf_hz", r.prf_hz)?,
        antenna_length_m: positive("radar.antenna_length_m", r.antenna_length_m)?,
        allow_azimuth_aliasing: r.allow_azimuth_aliasing.unwrap_or(false),
        squint_deg: finite("radar.squint_deg", r.squint_deg.unwrap_or(0.0))?,
        antenna_steering: squint::steering(r.antenna_steering.as_deref())?,
    };
    let p = &raw.platform;
    let platform = Platform {
        speed_mps: positive("platform.speed_mps", p.speed_mps)?,
        altitude_m: at_most(
            "platform.altitude_m",
            positive("platform.altitude_m", p.altitude_m)?,
            4e7,
            "higher than a geostationary orbit (3.6e7 m): give the altitude in m, e.g. 5000",
        )?,
        duration_s: positive("platform.duration_s", p.duration_s)?,
        lever_arm_m: validate_lever_arm(p.lever_arm_m.as_deref())?,
    };
    let swath = Swath {
        near_range_m: positive("swath.near_range_m", raw.swath.near_range_m)?,
        far_range_m: positive("swath.far_range_m", raw.swath.far_range_m)?,
    };

    if radar.carrier_hz <= radar.bandwidth_hz {
        return Err(SceneError::new(
            "radar.bandwidth_hz",
            format!(
                "{} Hz is not below the carrier {} Hz: the baseband model needs B < f0",
                radar.bandwidth_hz, radar.carrier_hz
            ),
        ));
    }
    if radar.sample_rate_hz < radar.bandwidth_hz {
        return Err(SceneError::new(
            "radar.sample_rate_hz",
            format!(
                "{} Hz is below radar.bandwidth_hz = {} Hz: complex sampling needs fs ≥ B; \
                 raise it (1.2 B is usual)",
                radar.sample_rate_hz, radar.bandwidth_hz
            ),
        ));
    }
    if radar.bandwidth_hz * radar.pulse_len_s < 2.0 {
        return Err(SceneError::new(
            "radar.pulse_len_s",
            format!(
                "the time-bandwidth product B·Tp = {:.2} is below 2: a chirp needs more; \
                 lengthen the pulse or widen the band",
                radar.bandwidth_hz * radar.pulse_len_s
            ),
        ));
    }
    if radar.antenna_length_m <= radar.wavelength_m() {
        return Err(SceneError::new(
            "radar.antenna_length_m",
            format!(
                "{} m is not longer than the wavelength {:.4} m: the beam model needs La > λ",
                radar.antenna_length_m,
                radar.wavelength_m()
            ),
        ));
    }
    squint::check(&radar)?;
    let doppler_extent_hz = 4.0 * platform.speed_mps / radar.antenna_length_m;
    if radar.prf_hz < doppler_extent_hz && !radar.allow_azimuth_aliasing {
        return Err(SceneError::new(
            "radar.prf_hz",
            format!(
                "{} Hz is below the main-lobe Doppler extent {:.1} Hz (4 v / La): raise it, or \
                 set radar.allow_azimuth_aliasing = true to study ambiguities",
                radar.prf_hz, doppler_extent_hz
            ),
        ));
    }
    if swath.near_range_m >= swath.far_range_m {
        return Err(SceneError::new(
            "swath.near_range_m",
            format!(
                "{} m is not below swath.far_range_m = {} m: swap or fix them",
                swath.near_range_m, swath.far_range_m
            ),
        ));
    }
    if swath.near_range_m <= platform.altitude_m {
        return Err(SceneError::new(
            "swath.near_range_m",
            format!(
                "{} m is not beyond platform.altitude_m = {} m: no ground point lies at that \
                 slant range; raise the near range",
                swath.near_range_m, platform.altitude_m
            ),
        ));
    }
    // The recorded window is the swath widened on either side by the motion margin D + G
    // (`Scene::data_grid`), so the pulse-interval and transmit checks use it. When the swath
    // alone would fit, the motion is what to change, and its key is named.
    let motion = validate_motion(raw.motion.as_ref())?;
    let attitude = validate_attitude(raw.attitude.as_ref())?;
    // As `Scene::motion_bound_m`: the lever arm's bound adds exactly 0 without attitude.
    let bound_m = motion.deviation_bound_m() + attitude.lever_arm_bound_m(platform.lever_arm_m);
    if !bound_m.is_finite() {
        return Err(SceneError::new(
            "motion",
            "the motion bound (the 3-D norm of Σ|A| + 4σ per axis) overflows: give \
             amplitudes and turbulence of a physical size",
        ));
    }
    let margin_m = bound_m + radar.slant_resolution_m();
    let swath_window_s = 2.0 * (swath.far_range_m - swath.near_range_m) / C_MPS;
    let window_s = swath_window_s + 4.0 * margin_m / C_MPS + radar.pulse_len_s;
    let pri_s = 1.0 / radar.prf_hz;
    if window_s + radar.pulse_len_s > pri_s {
        let motion_alone = bound_m > 0.0 && swath_window_s + 2.0 * radar.pulse_len_s <= pri_s;
        return Err(SceneError::new(
            if motion_alone {
                "motion"
            } else {
                "radar.pulse_len_s"
            },
            format!(
                "the receive window ({:.2} µs: the swath, the motion margin {} m either side \
                 and one pulse) and the pulse ({:.2} µs) do not fit in the pulse interval \
                 {:.2} µs: shorten the pulse, narrow the swath, reduce the motion \
                 (motion.*.amplitude_m, motion.turbulence_std_m) or lower radar.prf_hz",
                window_s * 1e6,
                num_short(margin_m),
                radar.pulse_len_s * 1e6,
                pri_s * 1e6
            ),
        ));
    }
    let first_range_m = swath.near_range_m - margin_m;
    if 2.0 * first_range_m / C_MPS < radar.pulse_len_s {
        let motion_alone = bound_m > 0.0 && 2.0 * swath.near_range_m / C_MPS >= radar.pulse_len_s;
        return Err(SceneError::new(
            if motion_alone {
                "motion"
            } else {
                "radar.pulse_len_s"
            },
            format!(
                "{} µs is longer than the echo delay of the nearest recorded range {} m \
                 (swath.near_range_m less the motion margin {} m): the echo would arrive \
                 while transmitting; shorten the pulse, reduce the motion or move \
                 swath.near_range_m out",
                radar.pulse_len_s * 1e6,
                num_short(first_range_m),
                num_short(margin_m)
            ),
        ));
    }

    let pr = &raw.processing;
    let focusers = parse_focusers(pr.focuser.as_deref().unwrap_or("rda"))?;
    let processing = Processing {
        range_window: window("processing.range_window", pr.range_window.as_deref())?,
        azimuth_window: window("processing.azimuth_window", pr.azimuth_window.as_deref())?,
        range_filter: match pr.range_filter.as_deref().unwrap_or("equalised") {
            "equalised" => RangeFilter::Equalised,
            "matched" => RangeFilter::Matched,
            other => {
                return Err(SceneError::new(
                    "processing.range_filter",
                    format!("'{other}' is not a range filter: use equalised or matched"),
                ));
            }
        },
        upsample: int_in("processing.upsample", pr.upsample.unwrap_or(16), 1, 64)?,
        rcmc_taps: {
            let t = int_in("processing.rcmc_taps", pr.rcmc_taps.unwrap_or(16), 2, 64)?;
            if t % 2 != 0 {
                return Err(SceneError::new(
                    "processing.rcmc_taps",
                    format!("is {t}: use an even number (16 or more is accurate, MODEL.md §7)"),
                ));
            }
            t
        },
        moco: match pr.moco.as_deref().unwrap_or("second") {
            "none" => MocoOrder::None,
            "first" => MocoOrder::First,
            "second" => MocoOrder::Second,
            "sata" => MocoOrder::Sata,
            other => {
                return Err(SceneError::new(
                    "processing.moco",
                    format!("'{other}' is not a MoCo order: use none, first, second or sata"),
                ));
            }
        },
        focuser: focusers[0],
        focusers,
        src: pr.src.unwrap_or(true),
        chip_size: int_in("processing.chip_size", pr.chip_size.unwrap_or(64), 16, 256)?,
        search_azimuth_m: positive(
            "processing.search_azimuth_m",
            pr.search_azimuth_m.unwrap_or(100.0),
        )?,
        search_range_m: positive(
            "processing.search_range_m",
            pr.search_range_m.unwrap_or(30.0),
        )?,
        bp_region: match pr.bp_region.as_deref().unwrap_or("chips") {
            "chips" => BpRegion::Chips,
            "full" => BpRegion::Full,
            other => {
                return Err(SceneError::new(
                    "processing.bp_region",
                    format!(
                        "'{other}' is not a backprojection region: use chips (about each \
                         target, fast) or full (the whole grid, slow)"
                    ),
                ));
            }
        },
        bp_chip_azimuth_m: positive(
            "processing.bp_chip_azimuth_m",
            pr.bp_chip_azimuth_m.unwrap_or(40.0),
        )?,
        bp_chip_range_m: positive(
            "processing.bp_chip_range_m",
            pr.bp_chip_range_m.unwrap_or(20.0),
        )?,
        azimuth_qpe_rad: finite(
            "processing.azimuth_qpe_rad",
            pr.azimuth_qpe_rad.unwrap_or(0.0),
        )?,
        doppler_centroid: doppler_centroid::parse(pr.doppler_centroid.as_ref(), &radar, &platform)?,
        azimuth_phase_error: phase_error_injection(pr)?,
        map_drift_subapertures: int_in(
            "processing.map_drift_subapertures",
            pr.map_drift_subapertures.unwrap_or(6),
            2,
            16,
        )?,
        dem: Default::default(),
    };
    let noise = Noise {
        snr_db: match raw.noise.snr_db {
            Some(v) => {
                let v = finite("noise.snr_db", v)?;
                if v.abs() > 300.0 {
                    return Err(SceneError::new(
                        "noise.snr_db",
                        format!(
                            "is {} dB: beyond ±300 dB the noise power over- or underflows; \
                             omit the key for a noiseless run",
                            num(v)
                        ),
                    ));
                }
                Some(v)
            }
            None => None,
        },
    };

    let rq = &raw.quality;
    let defaults = QualityRules::default();
    let quality = QualityRules {
        irw_tolerance: positive(
            "quality.irw_tolerance",
            rq.irw_tolerance.unwrap_or(defaults.irw_tolerance),
        )?,
        mainlobe_tolerance: positive(
            "quality.mainlobe_tolerance",
            rq.mainlobe_tolerance.unwrap_or(defaults.mainlobe_tolerance),
        )?,
        pslr_below_theory_db: non_negative(
            "quality.pslr_below_theory_db",
            rq.pslr_below_theory_db
                .unwrap_or(defaults.pslr_below_theory_db),
        )?,
    };
    let nav = validate_nav(&raw)?;
    let fusion_degree = int_in("fusion.degree", raw.fusion.degree.unwrap_or(2), 0, 6)?;
    if let Some(nav) = &nav {
        let d = platform.duration_s;
        for (key, rate_hz) in [
            ("imu.rate_hz", nav.imu.rate_hz),
            ("geostar.rate_hz", nav.geostar.rate_hz),
            ("altimeter.rate_hz", nav.altimeter.rate_hz),
        ] {
            let n = sample_count(d, rate_hz);
            if n < 2 {
                return Err(SceneError::new(
                    key,
                    format!(
                        "{rate_hz} Hz gives {n} sample over the {d} s flight: raise it so the \
                         sensor measures at least twice"
                    ),
                ));
            }
        }
        for (sensor, key, rate_hz) in [
            ("GEOSTAR", "geostar.rate_hz", nav.geostar.rate_hz),
            ("altimeter", "altimeter.rate_hz", nav.altimeter.rate_hz),
        ] {
            let epochs = sample_count(d, rate_hz);
            if epochs <= fusion_degree {
                return Err(SceneError::new(
                    "fusion.degree",
                    format!(
                        "{fusion_degree} needs at least {} {sensor} epochs, but the flight has \
                         {epochs}: lower fusion.degree or raise {key}",
                        fusion_degree + 1
                    ),
                ));
            }
        }
    }

    let strategies = match &raw.strategies {
        Some(list) => list.clone(),
        None if nav.is_some() => KNOWN_STRATEGIES.iter().map(|s| s.to_string()).collect(),
        None => vec!["truth".to_string()],
    };
    validate_strategies(
        &strategies,
        nav.is_some(),
        &processing,
        &radar,
        "strategies",
    )?;
    let strategies = with_focusers(strategies, &processing.focusers);

    let scene_name = raw.name.clone().unwrap_or_else(|| "scene".to_string());
    check_name("name", &scene_name)?;
    let mut scene = Scene {
        name: scene_name,
        seed: raw.seed.unwrap_or(1),
        radar,
        platform,
        swath,
        processing,
        noise,
        quality,
        motion,
        attitude,
        nav,
        fusion_degree,
        lever_arm_attitude: validate_lever_arm_attitude(raw.fusion.lever_arm_attitude.as_deref())?,
        strategies,
        targets: Vec::new(),
        surfaces: Vec::new(),
        topography: Default::default(),
        echo: super::surface::validate_echo(&raw.echo)?,
        geo: sensors::validate_geo(raw.geo.as_ref())?,
        coherence_window: match raw.quality.coherence_window {
            None => [16, 16],
            Some([a, r]) => [
                int_in("quality.coherence_window[0]", a, 2, 4096)?,
                int_in("quality.coherence_window[1]", r, 2, 4096)?,
            ],
        },
    };
    scene.topography = super::topography::validate_topography(raw.topography.as_ref(), &scene)?;
    scene.processing.dem = super::topography::dem::validate_dem(&raw.processing, &scene)?;
    scene.targets = validate_targets(&scene, &raw.targets)?;
    scene.surfaces = super::surface::validate_surfaces(&scene, &raw.surfaces)?;
    if !scene.surfaces.is_empty() && scene.echo.method == super::surface::EchoMethod::Time {
        return Err(SceneError::new(
            "echo.method",
            "'time' synthesises point targets only, and the scene has [[surfaces]]: use auto \
             or nufft",
        ));
    }
    Ok(scene)
}

/// Imaging needs targets: `sarmoco run` and [`crate::pipeline::run`] call this; `sarmoco nav`
/// does not, since navigation alone images nothing.
pub fn require_targets(scene: &Scene) -> Result<(), SceneError> {
    if scene.targets.is_empty() {
        return Err(SceneError::new(
            "targets",
            "the scene has no [[targets]]: add at least one point target to image \
             (or run `sarmoco nav` for navigation alone)",
        ));
    }
    Ok(())
}

fn validate_targets(scene: &Scene, raw: &[RawTarget]) -> Result<Vec<Target>, SceneError> {
    let track_end_m = scene.platform.speed_mps * (scene.n_pulses() - 1) as f64 / scene.radar.prf_hz;
    let mut out: Vec<Target> = Vec::with_capacity(raw.len());
    for (i, t) in raw.iter().enumerate() {
        let name = t.name.clone().unwrap_or_else(|| format!("T{}", i + 1));
        let key = format!("targets[{i}]");
        for (a, v) in t.position_m.iter().enumerate() {
            finite(&format!("{key}.position_m[{a}]"), *v)?;
        }
        let amplitude = amplitude(&format!("{key}.amplitude"), t.amplitude.unwrap_or(1.0))?;
        check_name(&format!("{key}.name"), &name)?;
        if out.iter().any(|o| o.name == name) {
            return Err(SceneError::new(
                format!("{key}.name"),
                format!("'{name}' is used twice: give every target its own name"),
            ));
        }
        let [x, y, z] = t.position_m;
        // Targets keep their own z (the echo uses it, the processor's DEM decides how well
        // they focus); `on_terrain = true` puts one on `[topography]`.
        let z = match t.on_terrain {
            Some(true) if z != 0.0 => {
                return Err(SceneError::new(
                    format!("{key}.position_m"),
                    format!(
                        "target '{name}' has z = {} m and on_terrain = true: the terrain gives \
                         z; set z to 0 or remove on_terrain",
                        num(z)
                    ),
                ));
            }
            Some(true) => scene.topography.height_m(x, y),
            _ => z,
        };
        if (scene.platform.altitude_m - z) < 0.5 * scene.platform.altitude_m {
            return Err(SceneError::new(
                format!("{key}.position_m"),
                format!(
                    "target '{name}' is at z = {} m, above half the platform altitude {} m: \
                     lower it",
                    num(z),
                    num(scene.platform.altitude_m)
                ),
            ));
        }
        let target = Target {
            name: name.clone(),
            position_m: [x, y, z],
            amplitude,
        };
        if y <= 0.0 {
            return Err(SceneError::new(
                format!("{key}.position_m"),
                format!("target '{name}' must lie on the imaged side: give it y > 0"),
            ));
        }
        let r = scene.closest_range_m(&target);
        if r < scene.swath.near_range_m || r > scene.swath.far_range_m {
            return Err(SceneError::new(
                format!("{key}.position_m"),
                format!(
                    "target '{name}' is at slant range {} m, outside the swath \
                     [{}, {}] m: move it or widen swath.near_range_m/far_range_m",
                    num((r * 10.0).round() / 10.0),
                    num(scene.swath.near_range_m),
                    num(scene.swath.far_range_m)
                ),
            ));
        }
        // The pulses that see it: APC at x − lead for the leads of the main lobe (broadside:
        // x ± X). With a squint its image (zero-Doppler position x) must lie in the flight
        // too.
        let (lead_lo, lead_hi) = scene.aperture_leads_m(r);
        let (apc_lo, apc_hi) = (x - lead_hi, x - lead_lo);
        if apc_lo < 0.0 || apc_hi > track_end_m || x < 0.0 || x > track_end_m {
            let aperture = if scene.radar.squint_deg == 0.0 {
                format!("x ± {:.1} m", lead_hi)
            } else {
                format!(
                    "[{apc_lo:.1}, {apc_hi:.1}] m (squint {}°), its image at x",
                    num(scene.radar.squint_deg)
                )
            };
            let (lo, hi) = (lead_hi.max(0.0), (track_end_m + lead_lo).min(track_end_m));
            return Err(SceneError::new(
                format!("{key}.position_m"),
                format!(
                    "target '{name}' at x = {x:.1} m is not fully illuminated: its main-lobe \
                     aperture spans {aperture}, but the flight covers [0, {track_end_m:.1}] \
                     m; move it to x in [{lo:.1}, {hi:.1}] or lengthen platform.duration_s"
                ),
            ));
        }
        let bound_m = scene.motion_bound_m();
        let guard_m = scene.raw_guard_m();
        let half = lead_lo.abs().max(lead_hi.abs());
        let migration_m = (r * r + half * half).sqrt() - r;
        let reach_m = r + migration_m + bound_m;
        let (_, window_far_m) = scene.recorded_range_m();
        let overrun_m = reach_m - window_far_m;
        if overrun_m > 0.0 {
            let inward_m = (overrun_m * 100.0).ceil() / 100.0;
            return Err(SceneError::new(
                format!("{key}.position_m"),
                format!(
                    "target '{name}' at slant range {} m would have its echo clipped: it \
                     reaches {reach_m:.2} m (range migration {migration_m:.2} m over the \
                     main-lobe aperture x ± {half:.1} m, plus the motion bound {bound_m:.2} m), \
                     {overrun_m:.2} m beyond the recorded window's far end {window_far_m:.2} m \
                     (swath.far_range_m + motion bound + guard {guard_m:.2} m); the window's \
                     margin holds the motion, not the range migration, so a target this close \
                     to the far edge is refused on purpose: move it at least {inward_m:.2} m \
                     inward (slant range ≤ {:.2} m) or raise swath.far_range_m by as much",
                    num((r * 100.0).round() / 100.0),
                    r - inward_m
                ),
            ));
        }
        out.push(target);
    }
    Ok(out)
}

/// `processing.azimuth_phase_error*` (see [`crate::scene::injection`]).
fn phase_error_injection(
    pr: &crate::scene::raw::RawProcessing,
) -> Result<crate::scene::PhaseErrorInjection, SceneError> {
    use crate::scene::{PhaseErrorInjection, PhaseErrorKind};
    let key = "processing.azimuth_phase_error";
    let name = pr.azimuth_phase_error.as_deref().unwrap_or("none");
    let kind = PhaseErrorKind::parse(name).ok_or_else(|| {
        SceneError::new(
            key,
            format!(
                "'{name}' is not an injected phase error: use one of {}",
                PhaseErrorKind::NAMES.join(", ")
            ),
        )
    })?;
    let defaults = PhaseErrorInjection::default();
    Ok(PhaseErrorInjection {
        kind,
        amplitude_rad: finite(
            "processing.azimuth_phase_error_rad",
            pr.azimuth_phase_error_rad.unwrap_or(0.0),
        )?,
        cycles_per_aperture: positive(
            "processing.azimuth_phase_error_cycles",
            pr.azimuth_phase_error_cycles
                .unwrap_or(defaults.cycles_per_aperture),
        )?,
    })
}
