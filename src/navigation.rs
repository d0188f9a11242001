//! # Navigation alone: the seed paper's experiment without echoes (`sarmoco nav`)
//!
//! The true track, every navigation strategy's estimate of it and their RMS errors
//! ([`navigate`]), and the same over many seeds ([`monte_carlo`]): each strategy's mean ± std
//! of the RMS error per axis and of the LOS at the reference range (MODEL.md §6, §9), and
//! GEOSTAR's fixes pooled over the seeds. No echoes are formed, so no image is involved.
//!
//! Seeds are `scene.seed + i`, `i = 0 … seeds − 1`, each reproducible with `--set seed=K`.
//! The seeds run in parallel; every one draws from its own seeded streams, so the result does
//! not depend on the thread count.

use crate::fusion::{EstimatedTrack, NavRms};
use crate::numerics::stats::mean_std;
use crate::pipeline::{self, PipelineError};
use crate::scene::{Navigation, Scene};
use crate::sensors::GeostarSummary;
use crate::trajectory::Track;
use rayon::prelude::*;

/// The navigation stage alone, for `sarmoco nav`: the true track and every strategy's estimate
/// at the pulse times, with their RMS errors.
pub struct Navigated {
    pub truth: Track,
    /// With `[attitude]`: the true roll, pitch and yaw at the pulse times, rad (each
    /// estimate's own is `EstimatedTrack::attitude_rad`).
    pub truth_attitude_rad: Option<Vec<[f64; 3]>>,
    pub estimates: Vec<(Navigation, EstimatedTrack, NavRms)>,
    /// GEOSTAR's fixes against the truth and their predicted 1σ.
    pub geostar: Option<GeostarSummary>,
}

/// Runs the navigation stages for `strategies` with the scene's seed; no echoes.
pub fn navigate(scene: &Scene, strategies: &[Navigation]) -> Result<Navigated, PipelineError> {
    let (truth, pulse_t_s, true_track) = pipeline::draw_true_motion(scene)?;
    let nav =
        pipeline::simulate_nav(scene, &truth).map_err(|e| PipelineError::Input(e.to_string()))?;
    let mut estimates = Vec::with_capacity(strategies.len());
    for &s in strategies {
        let e = pipeline::estimate(s, scene, nav.as_ref(), &truth, &pulse_t_s)
            .map_err(|e| PipelineError::Input(format!("strategy {s}: {e}")))?;
        let rms = pipeline::navigation_error(scene, &e, &true_track)
            .map_err(|e| PipelineError::Runtime(format!("strategy {s}: {e}")))?;
        estimates.push((s, e, rms));
    }
    Ok(Navigated {
        truth_attitude_rad: truth.attitude().map(|a| a.sample(&pulse_t_s)),
        truth: true_track,
        geostar: pipeline::geostar_summary(scene, nav.as_ref(), &truth),
        estimates,
    })
}

/// Mean and sample std over seeds (std 0 for one seed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanStd {
    pub mean: f64,
    pub std: f64,
}

fn mean_and_std(values: &[f64]) -> MeanStd {
    let (mean, std) = mean_std(values);
    MeanStd {
        mean,
        std: std.unwrap_or(0.0),
    }
}

/// GEOSTAR's fixes pooled over the seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct PooledGeostar {
    pub model: String,
    /// RMS over seeds of each seed's predicted 1σ, x and y, m.
    pub predicted_std_m: [f64; 2],
    /// RMS over seeds of each seed's measured RMS error, x and y, m.
    pub rms_error_m: [f64; 2],
    /// The predicted x–y correlation (the geometry's, the same for every seed).
    pub predicted_correlation: f64,
    /// The mean over seeds of the measured x–y correlation.
    pub measured_correlation: f64,
    pub fixes: usize,
    pub failed_fixes: usize,
}

/// What [`monte_carlo`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct MonteCarlo {
    pub first_seed: u64,
    pub seeds: usize,
    /// Per strategy: the RMS error in x, y, z and LOS at the reference range, over seeds.
    pub rms_m: Vec<(Navigation, [MeanStd; 4])>,
    pub geostar: Option<PooledGeostar>,
}

/// Runs [`navigate`] for `strategies` over `seeds` seeds from the scene's own.
pub fn monte_carlo(
    scene: &Scene,
    strategies: &[Navigation],
    seeds: usize,
) -> Result<MonteCarlo, PipelineError> {
    type SeedRun = (Vec<[f64; 4]>, Option<GeostarSummary>);
    let runs: Vec<SeedRun> = (0..seeds as u64)
        .into_par_iter()
        .map(|i| {
            let mut sc = scene.clone();
            sc.seed = scene.seed.wrapping_add(i);
            navigate(&sc, strategies).map(|n| {
                let rms = n
                    .estimates
                    .iter()
                    .map(|(_, _, r)| [r.x, r.y, r.z, r.los])
                    .collect();
                (rms, n.geostar)
            })
        })
        .collect::<Result<_, _>>()?;
    let rms_m = strategies
        .iter()
        .enumerate()
        .map(|(si, s)| {
            let axis = |ai: usize| {
                let v: Vec<f64> = runs.iter().map(|r| r.0[si][ai]).collect();
                mean_and_std(&v)
            };
            (*s, [axis(0), axis(1), axis(2), axis(3)])
        })
        .collect();
    let geostar: Vec<&GeostarSummary> = runs.iter().filter_map(|r| r.1.as_ref()).collect();
    let pooled = (!geostar.is_empty()).then(|| {
        // RMS of the per-seed values (each a per-seed RMS over its fixes).
        let pooled = |f: &dyn Fn(&GeostarSummary) -> f64| {
            (geostar.iter().map(|g| f(g).powi(2)).sum::<f64>() / geostar.len() as f64).sqrt()
        };
        PooledGeostar {
            model: geostar[0].model.to_string(),
            predicted_std_m: [
                pooled(&|g| g.predicted_std_m[0]),
                pooled(&|g| g.predicted_std_m[1]),
            ],
            rms_error_m: [pooled(&|g| g.rms_error_m[0]), pooled(&|g| g.rms_error_m[1])],
            predicted_correlation: geostar[0].predicted_correlation,
            measured_correlation: geostar.iter().map(|g| g.measured_correlation).sum::<f64>()
                / geostar.len() as f64,
            fixes: geostar.iter().map(|g| g.fixes).sum(),
            failed_fixes: geostar.iter().map(|g| g.failed.len()).sum(),
        }
    });
    Ok(MonteCarlo {
        first_seed: scene.seed,
        seeds,
        rms_m,
        geostar: pooled,
    })
}
