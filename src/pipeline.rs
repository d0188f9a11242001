//! # The run: scene → echoes → per strategy (estimate, compensate, focus, score)
//!
//! One straight line, as `sarmoco run` executes it (STYLE.md, hyperfine):
//! 1. the true track at the pulse times, and the navigation sensors' logs (if the scene has
//!    them);
//! 2. echoes along the **true** track ([`crate::echo::synthesize`]), then range compression —
//!    both shared by every strategy;
//! 3. per strategy: the estimated track ([`crate::fusion::estimate`]), first-order MoCo on a
//!    copy of the range spectra, range-Doppler focusing with second-order MoCo (or, for
//!    `S/bp`, backprojection along the estimated track with no MoCo), and scoring.
//!
//! Focusing sees only the estimated track. The true track reaches it only as the `truth`
//! strategy's estimate.

use crate::autofocus::{self, AutofocusReport};
use crate::echo;
use crate::focus::{Slc, backprojection, range_compression, range_doppler};
use crate::fusion::{self, EstimatedTrack, NavRms, Strategy};
use crate::moco::MocoGeometry;
use crate::quality::{self, ExpectedTarget, Measurement, QualityConfig, Theory};
use crate::scene::{Focuser, Scene};
use crate::sensors::{self, NavLog};
use crate::strategy::StrategySpec;
use crate::trajectory::{self, Track, TrueTrajectory};
use num_complex::Complex;
use rayon::prelude::*;
use rustfft::FftPlanner;
use std::time::Instant;

/// A failure while running a valid scene.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error("{0}")]
    Input(String),
    #[error("{0}")]
    Runtime(String),
}

/// What one strategy produced.
pub struct StrategyOutcome {
    pub name: String,
    pub slc: Slc,
    pub measurements: Vec<Measurement>,
    pub entropy: f64,
    pub contrast: f64,
    pub estimate: EstimatedTrack,
    /// RMS of the estimate against the true track at the pulse times (MODEL.md §6 for `los`).
    pub nav_rms: NavRms,
    /// What autofocus estimated, for `+pga` strategies.
    pub autofocus: Option<AutofocusReport>,
}

/// Everything a run produced, before anything is written.
pub struct RunResult {
    pub theory: Theory,
    pub expected: Vec<ExpectedTarget>,
    pub strategies: Vec<StrategyOutcome>,
    /// Stage name → seconds, in stage order.
    pub timings_s: Vec<(String, f64)>,
}

/// Progress as the library reports it; the CLI draws it.
pub trait Progress: Sync {
    /// A stage started: `step` of `total`, with a short label.
    fn stage(&self, step: usize, total: usize, label: &str);
}

/// A progress sink that shows nothing.
pub struct Silent;
impl Progress for Silent {
    fn stage(&self, _: usize, _: usize, _: &str) {}
}

/// The theoretical point-target response from the actual spectral weighting (MODEL.md §8):
/// in range, the range window over `B`; in azimuth, the azimuth window times the two-way
/// pattern `sinc²(u)`, `u = La f_η / (2v)`, over the processed band `4v/La`.
pub fn theory(scene: &Scene) -> Result<Theory, PipelineError> {
    let b = scene.radar.bandwidth_hz;
    let ba = scene.azimuth_band_hz();
    let v = scene.platform.speed_mps;
    let la = scene.radar.antenna_length_m;
    let rw = &scene.processing.range_window;
    let aw = &scene.processing.azimuth_window;
    Theory::from_weights(
        &|f: f64| Complex::new(rw.weight(f / b), 0.0),
        b,
        &|f: f64| {
            Complex::new(
                aw.weight(f / ba) * echo::sinc(la * f / (2.0 * v)).powi(2),
                0.0,
            )
        },
        ba,
        v,
    )
    .map_err(PipelineError::Runtime)
    .and_then(|t| {
        // The report prints theory next to every measurement: never a non-finite number.
        let values = [
            t.irw_range_m,
            t.irw_azimuth_m,
            t.pslr_range_db,
            t.pslr_azimuth_db,
            t.islr_range_db,
            t.islr_azimuth_db,
            t.mainlobe_width_range_m,
            t.mainlobe_width_azimuth_m,
            t.islr_half_extent_range_m,
            t.islr_half_extent_azimuth_m,
        ];
        if values.iter().all(|x| x.is_finite()) {
            Ok(t)
        } else {
            Err(PipelineError::Runtime(format!(
                "the theoretical response is not finite ({t:?}): the weighting has no main lobe"
            )))
        }
    })
}

/// Where each target should appear on the zero-Doppler grid.
pub fn expected_targets(scene: &Scene) -> Vec<ExpectedTarget> {
    scene
        .targets
        .iter()
        .map(|t| ExpectedTarget {
            name: t.name.clone(),
            azimuth_m: t.position_m[0],
            slant_range_m: scene.closest_range_m(t),
        })
        .collect()
}

pub fn quality_config(scene: &Scene) -> QualityConfig {
    QualityConfig {
        chip_size: scene.processing.chip_size,
        upsample: scene.processing.upsample,
        search_azimuth_m: scene.processing.search_azimuth_m,
        search_range_m: scene.processing.search_range_m,
        defocus_factor: 1.5,
        keep_chip: true,
    }
}

/// Scores every target of an image.
pub fn score(
    slc: &Slc,
    expected: &[ExpectedTarget],
    theory: &Theory,
    config: &QualityConfig,
) -> Vec<Measurement> {
    (0..expected.len())
        .into_par_iter()
        .map(|i| quality::measure_target(&slc.data, &slc.grid, expected, i, theory, config))
        .collect()
}

/// The navigation sensors' logs along the true track, when the scene has sensors.
pub fn simulate_nav(
    scene: &Scene,
    truth: &TrueTrajectory,
) -> Result<Option<NavLog>, sensors::SensorError> {
    scene
        .nav
        .as_ref()
        .map(|n| {
            sensors::simulate(
                truth,
                scene.platform.duration_s,
                &n.imu,
                &n.geostar,
                &n.altimeter,
                scene.seed,
            )
        })
        .transpose()
}

/// One strategy's estimated track at the pulse times (MODEL.md §5). Only `truth` is handed the
/// true trajectory.
pub fn estimate(
    strategy: Strategy,
    scene: &Scene,
    nav: Option<&NavLog>,
    truth: &TrueTrajectory,
    pulse_t_s: &[f64],
) -> Result<EstimatedTrack, String> {
    let v = scene.platform.speed_mps;
    let h = scene.platform.altitude_m;
    match (strategy, nav) {
        (Strategy::Truth, _) => Ok(EstimatedTrack {
            strategy: "truth".into(),
            track: truth.sample(pulse_t_s),
            fit: None,
            sigma_m: None,
        }),
        (Strategy::None, _) => Ok(EstimatedTrack {
            strategy: "none".into(),
            track: Track {
                t_s: pulse_t_s.to_vec(),
                position_m: pulse_t_s
                    .iter()
                    .map(|&t| trajectory::nominal_position_m(t, v, h))
                    .collect(),
            },
            fit: None,
            sigma_m: None,
        }),
        (s, Some(nav)) => {
            let sensors = scene.nav.as_ref().ok_or_else(|| {
                format!("strategy {s} needs the scene's sensor models, but it declares none")
            })?;
            let config = fusion::FusionConfig {
                degree: scene.fusion_degree,
                sensors: fusion::SensorModel::new(
                    &sensors.imu,
                    &sensors.geostar,
                    &sensors.altimeter,
                ),
            };
            fusion::estimate(s, nav, None, pulse_t_s, v, h, &config).map_err(|e| e.to_string())
        }
        (s, None) => Err(format!(
            "strategy {s} needs the scene's [imu], [geostar] and [altimeter] sections"
        )),
    }
}

/// Runs the scene for `strategies` (names as in MODEL.md §5).
pub fn run(
    scene: &Scene,
    strategies: &[String],
    progress: &dyn Progress,
) -> Result<RunResult, PipelineError> {
    crate::scene::validate::require_targets(scene)
        .map_err(|e| PipelineError::Input(e.to_string()))?;
    let parsed: Vec<StrategySpec> = strategies
        .iter()
        .map(|s| s.parse::<StrategySpec>().map_err(PipelineError::Input))
        .collect::<Result<_, _>>()?;
    let total = 3 + strategies.len();
    let mut timings: Vec<(String, f64)> = Vec::new();
    let mut add_time = |name: &str, t: Instant| {
        let s = t.elapsed().as_secs_f64();
        match timings.iter_mut().find(|(n, _)| n == name) {
            Some((_, acc)) => *acc += s,
            None => timings.push((name.to_string(), s)),
        }
    };

    progress.stage(1, total, "echo");
    let t = Instant::now();
    let (truth, pulse_t_s, true_track) = true_motion(scene)?;
    let mut raw = echo::synthesize(scene, &true_track.position_m);
    if let Some(snr_db) = scene.noise.snr_db {
        echo::add_noise(&mut raw, snr_db, scene.seed);
    }
    add_time("echo", t);

    progress.stage(2, total, "range compression");
    let t = Instant::now();
    let mut planner = FftPlanner::new();
    let spectrum = range_compression::compress_owned(
        raw,
        &scene.radar,
        &scene.processing.range_window,
        scene.processing.range_filter,
        &mut planner,
    );
    add_time("range_compression", t);

    progress.stage(3, total, "navigation");
    let t = Instant::now();
    let nav = simulate_nav(scene, &truth).map_err(|e| PipelineError::Input(e.to_string()))?;
    add_time("navigation", t);

    let theory = theory(scene)?;
    let expected = expected_targets(scene);
    let qconfig = quality_config(scene);
    let mut outcomes = Vec::with_capacity(parsed.len());
    let mut workspace = range_doppler::FocusWorkspace::default();
    for (i, (name, spec)) in strategies.iter().zip(&parsed).enumerate() {
        progress.stage(4 + i, total, name);
        let t = Instant::now();
        let estimate = estimate(spec.navigation, scene, nav.as_ref(), &truth, &pulse_t_s)
            .map_err(|e| PipelineError::Input(format!("strategy {name}: {e}")))?;
        let nav_rms = navigation_error(scene, &estimate, &true_track)
            .map_err(|e| PipelineError::Runtime(format!("strategy {name}: {e}")))?;
        add_time("navigation", t);
        let slc = match spec.focuser {
            Focuser::RangeDoppler => {
                let t = Instant::now();
                let geometry = MocoGeometry::new(scene, estimate.track.position_m.clone());
                add_time("moco", t);
                // Both MoCo steps run inside the focuser, on its transposed copy of the
                // shared spectra; their time is part of `focus`.
                let t = Instant::now();
                let slc = range_doppler::focus_estimated(
                    &spectrum,
                    scene,
                    Some(&geometry),
                    &mut workspace,
                    &mut planner,
                );
                add_time("focus", t);
                slc
            }
            Focuser::Backprojection => {
                let t = Instant::now();
                let slc = backprojection::focus(
                    &spectrum,
                    scene,
                    &estimate.track.position_m,
                    &expected,
                    &mut planner,
                )
                .map_err(|e| PipelineError::Runtime(format!("strategy {name}: {e}")))?;
                add_time("focus", t);
                slc
            }
        };
        let t = Instant::now();
        let (slc, autofocus) = autofocus::apply(spec.autofocus, slc, scene, &estimate, &truth)
            .map_err(|e| PipelineError::Runtime(format!("strategy {name}: {e}")))?;
        add_time("autofocus", t);

        let t = Instant::now();
        let measurements = score(&slc, &expected, &theory, &qconfig);
        let entropy = quality::image_entropy(&slc.data);
        let contrast = quality::image_contrast(&slc.data);
        add_time("quality", t);
        outcomes.push(StrategyOutcome {
            name: name.clone(),
            slc,
            measurements,
            entropy,
            contrast,
            estimate,
            nav_rms,
            autofocus,
        });
    }
    Ok(RunResult {
        theory,
        expected,
        strategies: outcomes,
        timings_s: timings,
    })
}

/// The navigation stage alone, for `sarmoco nav`: the true track and every strategy's estimate
/// at the pulse times, with their RMS errors.
pub struct Navigation {
    pub truth: Track,
    pub estimates: Vec<(Strategy, EstimatedTrack, NavRms)>,
}

/// RMS error of an estimate against the true track, with the LOS at the reference range.
fn navigation_error(
    scene: &Scene,
    estimate: &EstimatedTrack,
    true_track: &Track,
) -> Result<NavRms, fusion::FusionError> {
    fusion::nav_rms(
        &estimate.track,
        true_track,
        scene.swath.reference_range_m(),
        scene.platform.speed_mps,
        scene.platform.altitude_m,
    )
}

/// The true trajectory, the pulse times and the true APC at each pulse: what the echo is
/// synthesised along, and what every estimate is scored against.
pub fn true_motion(scene: &Scene) -> Result<(TrueTrajectory, Vec<f64>, Track), PipelineError> {
    let grid = scene.data_grid();
    let pulse_t_s = trajectory::pulse_times_s(grid.n_az, grid.prf_hz);
    let truth = TrueTrajectory::new(
        &scene.motion,
        scene.platform.speed_mps,
        scene.platform.altitude_m,
        scene.platform.duration_s,
        scene.seed,
    )
    .map_err(|e| PipelineError::Runtime(e.to_string()))?;
    let true_track = truth.sample(&pulse_t_s);
    Ok((truth, pulse_t_s, true_track))
}

/// Runs the navigation stages for `strategies` with the scene's seed; no echoes.
pub fn navigate(scene: &Scene, strategies: &[Strategy]) -> Result<Navigation, PipelineError> {
    let (truth, pulse_t_s, true_track) = true_motion(scene)?;
    let nav = simulate_nav(scene, &truth).map_err(|e| PipelineError::Input(e.to_string()))?;
    let mut estimates = Vec::with_capacity(strategies.len());
    for &s in strategies {
        let e = estimate(s, scene, nav.as_ref(), &truth, &pulse_t_s)
            .map_err(|e| PipelineError::Input(format!("strategy {s}: {e}")))?;
        let rms = navigation_error(scene, &e, &true_track)
            .map_err(|e| PipelineError::Runtime(format!("strategy {s}: {e}")))?;
        estimates.push((s, e, rms));
    }
    Ok(Navigation {
        truth: true_track,
        estimates,
    })
}
