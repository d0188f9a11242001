//! # The run: scene → echoes → per strategy (estimate, compensate, focus, score)
//!
//! One straight line, as `sarmoco run` executes it (STYLE.md, hyperfine):
//! 1. the true track at the pulse times, and the navigation sensors' logs (if the scene has
//!    them);
//! 2. echoes along the **true** track ([`crate::echo::synthesize`]), then range compression —
//!    both shared by every strategy;
//! 3. per strategy: the estimated track ([`crate::fusion::estimate`]), first-order MoCo on a
//!    copy of the range spectra, range-Doppler focusing with second-order MoCo (or, for
//!    `S/bp`, backprojection along the estimated track with no MoCo, in chips placed where
//!    the range-Doppler image along the same track shows each target; `S/ffbp` the same by
//!    factorised backprojection), and scoring.
//!
//! Each step is a public stage function ([`synthesize_raw`], [`simulate_nav`], [`compress`],
//! [`estimate_navigated`], [`form_image`], [`score_image`], [`crate::quality::theory::theory_of`]); `sarmoco simulate`,
//! `focus` and `score` ([`crate::stages`]) call the same functions, so they reproduce `run`.
//!
//! Focusing sees only the estimated track. The true track reaches it only as the `truth`
//! strategy's estimate.

pub mod extended;

use crate::echo::{self, RawEcho};
use crate::focus::doppler_centroid::CentroidUsed;
use crate::focus::range_compression::RangeSpectrum;
use crate::focus::{Slc, autofocus, range_compression};
use crate::fusion::{self, EstimatedTrack, NavRms};
use crate::numerics::sampling::pulse_times_s;
use crate::quality::autofocus::AutofocusReport;
use crate::quality::theory::{ResponseModel, theory_of};
use crate::quality::{self, Measurement, QualityConfig, Theory};
use crate::scene::{EchoKey, ExpectedTarget, Navigation, Scene, Strategy};
use crate::sensors::{self, NavLog};
use crate::trajectory::{Track, TrueTrajectory, nominal_position_m};
use num_complex::Complex32;
use rustfft::FftPlanner;
use std::time::Instant;

mod buffers;
pub mod finite;
mod image;
mod motion;
mod targets;
pub use buffers::RunBuffers;
pub use image::{believed_antenna_axes, chip_centres, form_image};
pub use motion::{
    attitude_error, check_motion_bound, draw_true_motion, geostar_summary, navigation_error,
    true_antenna_axes, true_motion,
};
pub use targets::{expected_targets, quality_config, score};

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
    /// The measured noise floor, dB in the image's scale.
    pub noise_floor_db: Option<f64>,
    pub estimate: EstimatedTrack,
    /// RMS of the estimate against the true track at the pulse times (MODEL.md §6 for `los`).
    pub nav_rms: NavRms,
    /// With `[attitude]`: the attitude RMS error and the lever arm's LOS contribution.
    pub attitude_error: Option<fusion::AttitudeError>,
    /// What autofocus estimated, for `+pga`, `+md` and `+me` strategies.
    pub autofocus: Option<AutofocusReport>,
    /// The Doppler centroid the image was processed about, and how it was decided.
    pub doppler_centroid: CentroidUsed,
}

/// Everything a run produced, before anything is written.
pub struct RunResult {
    pub theory: Theory,
    pub expected: Vec<ExpectedTarget>,
    pub strategies: Vec<StrategyOutcome>,
    /// Stage name → seconds, in stage order.
    pub timings_s: Vec<(String, f64)>,
    /// GEOSTAR's fixes against the truth and their predicted 1σ, when the scene has sensors.
    pub geostar: Option<sensors::GeostarSummary>,
    /// Scenes with surfaces: the motion-free reference and the image-domain scores
    /// ([`extended`]).
    pub extended: Option<extended::Extended>,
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

/// The theoretical point-target response of the scene's processing (MODEL.md §8).
pub fn theory(scene: &Scene) -> Result<Theory, PipelineError> {
    theory_of(&ResponseModel::of(scene)).map_err(PipelineError::Runtime)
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
            sensors::simulate_with(
                truth,
                scene.platform.duration_s,
                &n.imu,
                &n.geostar,
                &n.altimeter,
                n.rdss.as_ref(),
                scene.seed,
            )
        })
        .transpose()
}

/// One strategy's estimated track at the pulse times (MODEL.md §5). Only `truth` is handed the
/// true trajectory.
pub fn estimate(
    strategy: Navigation,
    scene: &Scene,
    nav: Option<&NavLog>,
    truth: &TrueTrajectory,
    pulse_t_s: &[f64],
) -> Result<EstimatedTrack, String> {
    match strategy {
        Navigation::Truth => {
            let mut e = truth_estimate(truth.sample_apc(pulse_t_s));
            e.attitude_rad = truth.attitude().map(|a| a.sample(pulse_t_s));
            Ok(e)
        }
        s => estimate_navigated(s, scene, nav, pulse_t_s),
    }
}

/// The `truth` strategy's estimate: the true track at the pulse times, as given.
pub fn truth_estimate(true_track: Track) -> EstimatedTrack {
    EstimatedTrack {
        strategy: "truth".into(),
        track: true_track,
        fit: None,
        sigma_m: None,
        attitude_rad: None,
    }
}

/// The estimate of every strategy but `truth`: the nominal track (`none`), or a fusion of the
/// sensor logs `nav` with the scene's sensor models (MODEL.md §5). Never sees the true track.
pub fn estimate_navigated(
    strategy: Navigation,
    scene: &Scene,
    nav: Option<&NavLog>,
    pulse_t_s: &[f64],
) -> Result<EstimatedTrack, String> {
    let mut estimate = fusion_estimate(strategy, scene, nav, pulse_t_s)?;
    // The fusion estimated the reference point; its own attitude turns the lever arm.
    let attitude =
        fusion::lever_arm::strategy_attitude(strategy, nav, pulse_t_s, scene.lever_arm_attitude)
            .map_err(|e| e.to_string())?;
    if let Some(attitude) = attitude {
        fusion::lever_arm::apply(&mut estimate, attitude, scene.platform.lever_arm_m);
    }
    Ok(estimate)
}

/// The fusion's estimate of the reference point ([`estimate_navigated`] before the lever arm).
fn fusion_estimate(
    strategy: Navigation,
    scene: &Scene,
    nav: Option<&NavLog>,
    pulse_t_s: &[f64],
) -> Result<EstimatedTrack, String> {
    let v = scene.platform.speed_mps;
    let h = scene.platform.altitude_m;
    match (strategy, nav) {
        (Navigation::Truth, _) => Err("the truth strategy needs the true track".to_string()),
        (Navigation::None, _) => Ok(fusion::nominal_track(pulse_t_s, v, h)),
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
            fusion::estimate(s, nav, pulse_t_s, v, h, &config).map_err(|e| e.to_string())
        }
        (s, None) => Err(format!(
            "strategy {s} needs the scene's [imu], [geostar] and [altimeter] sections"
        )),
    }
}

/// The raw stage: echoes along the true APC positions, plus receiver noise when the scene
/// asks for it (MODEL.md §3). This is what `sarmoco simulate` writes as `raw.npy`.
pub fn synthesize_raw(scene: &Scene, true_track: &Track) -> RawEcho {
    if echo::nufft::uses_nufft(scene) {
        let sorted = extended::sorted_scatterers(scene);
        return extended::echo_along(scene, true_track, &sorted, true).0;
    }
    let axes = true_antenna_axes(scene, &true_track.t_s);
    let mut raw = echo::synthesize_pointed(scene, &true_track.position_m, axes.as_deref());
    // The autofocus test hook: a known slow-time phase, part of the data (scene::injection).
    echo::inject_phase_error(&mut raw, |t| scene.injected_phase_rad(t));
    if let Some(snr_db) = scene.noise.snr_db {
        echo::add_noise(&mut raw, snr_db, scene.seed);
    }
    raw
}

/// Range compression of raw data with the scene's window and filter (MODEL.md §7). The echo
/// is only read; a caller done with it drops it, so that the two strip-sized arrays coexist
/// only during compression.
pub fn compress(scene: &Scene, raw: &RawEcho, planner: &mut FftPlanner<f32>) -> RangeSpectrum {
    range_compression::compress(
        raw,
        &scene.radar,
        &scene.processing.range_window,
        scene.processing.range_filter,
        planner,
    )
}

/// Seconds per stage name, in stage order.
pub type StageTimes = Vec<(&'static str, f64)>;

/// What scoring measured on one image.
pub struct Scored {
    pub measurements: Vec<Measurement>,
    pub entropy: f64,
    pub contrast: f64,
    /// The measured noise floor, dB in the image's scale (`quality::noise_floor_db`).
    pub noise_floor_db: Option<f64>,
}

/// The scoring stage: every target's quality (with its SNR over the measured noise floor),
/// and the image's entropy, contrast and noise floor. This is all `sarmoco score` computes;
/// it needs no scene.
pub fn score_image(
    slc: &Slc,
    expected: &[ExpectedTarget],
    theory: &Theory,
    config: &QualityConfig,
) -> Scored {
    let noise_floor_db = quality::noise_floor_db(&slc.data, &slc.grid, expected, config);
    let mut measurements = score(slc, expected, theory, config);
    for m in &mut measurements {
        m.quality.image_snr_db = m
            .quality
            .peak_db
            .zip(noise_floor_db)
            .map(|(p, n)| p - n)
            .filter(|v| v.is_finite());
    }
    let (entropy, contrast) = quality::entropy_and_contrast(&slc.data);
    Scored {
        measurements,
        entropy,
        contrast,
        noise_floor_db,
    }
}

/// What the rows and columns of the raw strip, the spectra and an SLC are, for messages.
pub const RAW_AXES: (&str, &str) = ("pulse", "sample");
pub const SPECTRA_AXES: (&str, &str) = ("pulse", "range-frequency bin");
pub const SLC_AXES: (&str, &str) = ("azimuth row", "range column");

/// Runs the scene for `strategies` (names as in MODEL.md §5): the stage functions that
/// `sarmoco simulate`, `focus` and `score` call, in one process.
pub fn run(
    scene: &Scene,
    strategies: &[String],
    progress: &dyn Progress,
) -> Result<RunResult, PipelineError> {
    parse_strategies(scene, strategies)?;
    let mut echo = echo_stage(scene, progress, 3 + strategies.len())?;
    // The run's own echo: its reference image moves into the result instead of being copied.
    let reference = echo.reference.take();
    let mut buffers = RunBuffers::default();
    buffers.adopt(strategies, echo.raw_buffer.take());
    run_on_echo(scene, &echo, reference, strategies, progress, &mut buffers)
}

/// What every strategy of a run shares, and what a sweep shares between runs with equal
/// [`EchoKey`]s: the true motion, and the range spectra of the echo along it.
pub struct EchoStage {
    /// The scene inputs this stage was formed from ([`EchoKey::of`]).
    pub key: EchoKey,
    pub truth: TrueTrajectory,
    pub pulse_t_s: Vec<f64>,
    pub true_track: Track,
    pub spectrum: RangeSpectrum,
    /// Scenes with surfaces: the motion-free reference image, the scatterers echoed and the
    /// illuminated scatterer-pulses of the true echo ([`extended`]).
    pub reference: Option<(Slc, usize, u64)>,
    /// Seconds spent forming the reference, synthesising the echo and compressing it.
    pub reference_s: Option<f64>,
    pub echo_s: f64,
    pub range_compression_s: f64,
    /// The raw strip's buffer, once compressed: the focuser's workspace is the same size, so
    /// a caller that focuses next hands it over ([`RunBuffers::adopt`]) instead of freeing it
    /// and faulting in as much fresh memory; every caller takes it at once.
    pub raw_buffer: Option<Vec<Complex32>>,
}

/// Steps 1 and 2 of [`run`]: the true motion, the echo along it, its range compression. The
/// raw echo is dropped once compressed.
pub fn echo_stage(
    scene: &Scene,
    progress: &dyn Progress,
    total: usize,
) -> Result<EchoStage, PipelineError> {
    let mut planner = FftPlanner::new();
    progress.stage(1, total, "echo");
    let t = Instant::now();
    let (truth, pulse_t_s, true_track) = true_motion(scene)?;
    let mut reference_s = None;
    // Extended scenes: the scatterers once, the motion-free reference first (its strip is
    // freed before the true echo's is made), then the true echo of the same set.
    let (raw, reference) = if echo::nufft::uses_nufft(scene) {
        let sorted = extended::sorted_scatterers(scene);
        let reference = if scene.surfaces.is_empty() {
            None
        } else {
            let t = Instant::now();
            let slc = extended::reference(scene, &sorted, &mut planner)
                .map_err(|e| PipelineError::Runtime(format!("reference: {e}")))?;
            reference_s = Some(t.elapsed().as_secs_f64());
            Some(slc)
        };
        let (raw, pulses) = extended::echo_along(scene, &true_track, &sorted, true);
        (raw, reference.map(|r| (r, sorted.len(), pulses)))
    } else {
        (synthesize_raw(scene, &true_track), None)
    };
    finite::check_samples("the raw echoes", &raw.data, raw.grid.n_rg, RAW_AXES, scene)
        .map_err(PipelineError::Runtime)?;
    let echo_s = t.elapsed().as_secs_f64() - reference_s.unwrap_or(0.0);

    progress.stage(2, total, "range compression");
    let t = Instant::now();
    let spectrum = compress(scene, &raw, &mut planner);
    let raw_buffer = Some(raw.data);
    let n_rg = spectrum.grid.n_rg;
    finite::check_samples(
        "the range spectra",
        &spectrum.data,
        n_rg,
        SPECTRA_AXES,
        scene,
    )
    .map_err(PipelineError::Runtime)?;
    Ok(EchoStage {
        key: EchoKey::of(scene),
        truth,
        pulse_t_s,
        true_track,
        spectrum,
        reference,
        reference_s,
        echo_s,
        range_compression_s: t.elapsed().as_secs_f64(),
        raw_buffer,
    })
}

fn parse_strategies(scene: &Scene, strategies: &[String]) -> Result<Vec<Strategy>, PipelineError> {
    crate::scene::validate::require_targets(scene)
        .map_err(|e| PipelineError::Input(e.to_string()))?;
    strategies
        .iter()
        .map(|s| s.parse::<Strategy>().map_err(PipelineError::Input))
        .collect()
}

/// Steps 3 onwards of [`run`] on an echo stage formed before, for this scene or for one with
/// the same [`EchoKey`] (a sweep's runs that differ only after the echo). The results are
/// those of [`run`], bit for bit; an echo of another scene is refused.
pub fn run_with_echo(
    scene: &Scene,
    echo: &EchoStage,
    strategies: &[String],
    progress: &dyn Progress,
) -> Result<RunResult, PipelineError> {
    run_with_echo_in(
        scene,
        echo,
        strategies,
        progress,
        &mut RunBuffers::default(),
    )
}

/// [`run_with_echo`] with buffers kept from an earlier run: a sweep's runs on one echo
/// (`sweep::run`) fault in one focus workspace, not one per run.
pub fn run_with_echo_in(
    scene: &Scene,
    echo: &EchoStage,
    strategies: &[String],
    progress: &dyn Progress,
    buffers: &mut RunBuffers,
) -> Result<RunResult, PipelineError> {
    run_on_echo(scene, echo, None, strategies, progress, buffers)
}

/// [`run_with_echo`], with the reference image given by value when the caller owns it
/// (otherwise the echo stage's is copied into the result).
fn run_on_echo(
    scene: &Scene,
    echo: &EchoStage,
    reference: Option<(Slc, usize, u64)>,
    strategies: &[String],
    progress: &dyn Progress,
    buffers: &mut RunBuffers,
) -> Result<RunResult, PipelineError> {
    if echo.key != EchoKey::of(scene) {
        return Err(PipelineError::Runtime(
            "the echo stage was formed for a scene with another echo: form it again".into(),
        ));
    }
    let parsed = parse_strategies(scene, strategies)?;
    let total = 3 + strategies.len();
    let mut timings: Vec<(String, f64)> = Vec::new();
    let mut add_s = |name: &str, s: f64| match timings.iter_mut().find(|(n, _)| n == name) {
        Some((_, acc)) => *acc += s,
        None => timings.push((name.to_string(), s)),
    };
    if let Some(s) = echo.reference_s {
        add_s("reference", s);
    }
    add_s("echo", echo.echo_s);
    add_s("range_compression", echo.range_compression_s);
    let (truth, pulse_t_s, true_track, spectrum) = (
        &echo.truth,
        &echo.pulse_t_s,
        &echo.true_track,
        &echo.spectrum,
    );
    let RunBuffers { workspace, planner } = buffers;

    progress.stage(3, total, "navigation");
    let t = Instant::now();
    let nav = simulate_nav(scene, truth).map_err(|e| PipelineError::Input(e.to_string()))?;
    let geostar = geostar_summary(scene, nav.as_ref(), truth);
    add_s("navigation", t.elapsed().as_secs_f64());

    let theory = theory(scene)?;
    let expected = expected_targets(scene);
    let qconfig = quality_config(scene);
    let mut outcomes = Vec::with_capacity(parsed.len());
    for (i, (name, spec)) in strategies.iter().zip(&parsed).enumerate() {
        progress.stage(4 + i, total, name);
        let t = Instant::now();
        let estimate = estimate(spec.navigation, scene, nav.as_ref(), truth, pulse_t_s)
            .map_err(|e| PipelineError::Input(format!("strategy {name}: {e}")))?;
        let what = format!("the track of {name}");
        finite::check_track(&what, &estimate.track.t_s, &estimate.track.position_m)
            .map_err(PipelineError::Runtime)?;
        let nav_rms = navigation_error(scene, &estimate, true_track)
            .map_err(|e| PipelineError::Runtime(format!("strategy {name}: {e}")))?;
        let attitude_error = attitude_error(scene, &estimate, truth)
            .map_err(|e| PipelineError::Runtime(format!("strategy {name}: {e}")))?;
        add_s("navigation", t.elapsed().as_secs_f64());
        let axes = believed_antenna_axes(scene, &estimate);
        let (slc, stage_s, centroid) = form_image(
            scene,
            spec.focuser,
            spectrum,
            &estimate.track,
            axes.as_deref(),
            &expected,
            workspace,
            planner,
        )
        .map_err(|e| PipelineError::Runtime(format!("strategy {name}: {e}")))?;
        for (stage, s) in stage_s {
            add_s(stage, s);
        }
        let t = Instant::now();
        let (slc, af_estimate) = autofocus::apply(spec.autofocus, slc, scene)
            .map_err(|e| PipelineError::Runtime(format!("strategy {name}: {e}")))?;
        // Scoring, not focusing: the estimate is set beside the true residual only now.
        let autofocus = af_estimate
            .map(|p| quality::autofocus::score(&p, scene, &estimate.track, true_track))
            .transpose()
            .map_err(|e| PipelineError::Runtime(format!("strategy {name}: {e}")))?;
        add_s("autofocus", t.elapsed().as_secs_f64());
        let what = format!("the SLC of {name}");
        finite::check_samples(&what, &slc.data, slc.grid.n_rg, SLC_AXES, scene)
            .map_err(PipelineError::Runtime)?;

        let t = Instant::now();
        // A squinted image is deskewed about the centroid it was processed about.
        let strategy_qconfig = targets::quality_config_about(scene, centroid.used_hz);
        let qconfig = if centroid.estimate.is_some() {
            &strategy_qconfig
        } else {
            &qconfig
        };
        let mut scored = score_image(&slc, &expected, &theory, qconfig);
        let measured = scored.measurements.iter_mut().map(|m| &mut m.quality);
        quality::moco_residual::annotate(
            measured,
            scene,
            spec.focuser,
            (&estimate.track.position_m, &true_track.position_m),
            theory.irw_azimuth_m,
            (&slc.grid, qconfig),
        );
        add_s("quality", t.elapsed().as_secs_f64());
        outcomes.push(StrategyOutcome {
            name: name.clone(),
            slc,
            measurements: scored.measurements,
            entropy: scored.entropy,
            contrast: scored.contrast,
            noise_floor_db: scored.noise_floor_db,
            estimate,
            nav_rms,
            attitude_error,
            autofocus,
            doppler_centroid: centroid,
        });
    }
    let extended = match reference.or_else(|| echo.reference.clone()) {
        Some((slc, scatterers, pulses)) => {
            let t = Instant::now();
            let images: Vec<&Slc> = outcomes.iter().map(|o| &o.slc).collect();
            let e = extended::score(scene, slc, &images, scatterers, pulses)
                .map_err(PipelineError::Runtime)?;
            add_s("image_quality", t.elapsed().as_secs_f64());
            // A count beside the echo's seconds, as `bp_pixel_pulses`: the true NUFFT echo's
            // illuminated scatterer-pulses, so its throughput can be read from any run.
            add_s("echo_scatterer_pulses", pulses as f64);
            Some(e)
        }
        None => None,
    };
    Ok(RunResult {
        theory,
        expected,
        strategies: outcomes,
        timings_s: timings,
        geostar,
        extended,
    })
}
