//! # Sweeps: Monte Carlo runs over a grid of scene parameters
//!
//! A sweep is the full grid: every combination of the `--vary` values × every seed index ×
//! every strategy. Each (combination, seed index) is one *run*: one call of
//! [`crate::pipeline::run`] with all strategies, so the echoes are synthesised once and shared by
//! the strategies (or, with `nav_only`, one call of [`crate::navigation::navigate`]).
//!
//! ## Seeds
//! The seed of a run is [`run_seed`]: a SplitMix64 hash of (scene seed, combination, seed
//! index). By default the combination enters as 0, i.e. every combination sees the same
//! seeds (*common random numbers*): a difference between two parameter values is then not
//! blurred by different noise draws, and a stream the varied key does not touch (the IMU's,
//! when GEOSTAR's variance is varied) is identical across the combinations. With
//! `independent_seeds` the combination index is hashed in too, so that the combinations are
//! statistically independent. Either way the seed is written to `sweep.csv` and
//! `sarmoco run SCENE --set seed=K --set KEY=V …` reproduces the row exactly, because a run
//! is loaded through the same [`crate::scene::load`] with the same overrides in the same order: the
//! base `--set`s, then the varied keys, then `seed=K`.
//!
//! ## Order and shards
//! Runs are numbered combination-major (`run = combination · seeds + seed index`, the first
//! key varying slowest), and rows within a run follow the strategy list, then the scene's
//! targets. That is the canonical row order of `sweep.csv`. `--shard I/N` (1-based) takes the
//! runs with `run mod N = I − 1`, round robin so that shards get a like mix of combinations;
//! [`merge`] sorts the union of shard rows by run, which gives back the unsharded order.
//!
//! ## Memory
//! Runs go in parallel on a rayon pool whose size is bounded by
//! [`crate::scene::memory::estimate_run`]: at most `limit / peak` runs at once (at least one, at most
//! the number of threads). A run above the limit on its own is refused before computing.

pub mod csv;
pub mod figures;
mod files;
mod plan;
mod run;
pub mod summary;

pub use files::{
    CSV_FILE, Manifest, Merged, PLAN_FILE, SUMMARY_JSON, SUMMARY_MD, TIMING_FILE, merge,
    write_outputs,
};
pub use plan::{Plan, Prepared, Request, RunSpec, Shard, Vary, prepare, run_seed, splitmix64};
pub use run::{SweepProgress, SweepTiming, execute, run_one};

use crate::scene::SceneError;

/// The per-target metrics of `sweep.csv`, named as in `report.json` ([`crate::quality::TargetQuality`]).
pub const TARGET_METRICS: [&str; 17] = [
    "irw_range_m",
    "irw_azimuth_m",
    "pslr_range_db",
    "pslr_azimuth_db",
    "islr_range_db",
    "islr_azimuth_db",
    "islr_2d_db",
    "mainlobe_range_m",
    "mainlobe_azimuth_m",
    "peak_offset_azimuth_m",
    "peak_offset_range_m",
    "peak_db",
    "peak_loss_db",
    "image_snr_db",
    "peak_phase_rad",
    "peak_azimuth_m",
    "peak_slant_range_m",
];

/// The per-target predictions of `sweep.csv` (MODEL.md §6, [`crate::quality::moco_residual`]):
/// `report.json`'s optional `height_m`, `predicted_moco_residual_rad.{rms,peak}` (flattened),
/// `predicted_peak_loss_db` and `predicted_irw_azimuth_m`; empty where the report has none.
pub const PREDICTED_METRICS: [&str; 5] = [
    "height_m",
    "predicted_moco_residual_rms_rad",
    "predicted_moco_residual_peak_rad",
    "predicted_peak_loss_db",
    "predicted_irw_azimuth_m",
];

/// Per-strategy image metrics, as in `report.json`.
pub const IMAGE_METRICS: [&str; 3] = ["entropy", "contrast", "noise_floor_db"];

/// The navigation RMS errors, `report.json`'s `nav_rms_error_m.{x,y,z,los}` flattened.
pub const NAV_METRICS: [&str; 4] = [
    "nav_rms_error_x_m",
    "nav_rms_error_y_m",
    "nav_rms_error_z_m",
    "nav_rms_error_los_m",
];

/// Bad sweep input (exit code 2) or a failed run (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("{0}")]
    Input(String),
    #[error("{0}")]
    Runtime(String),
}

impl From<SceneError> for SweepError {
    fn from(e: SceneError) -> Self {
        SweepError::Input(e.to_string())
    }
}

pub(crate) fn input(key: &str, message: impl std::fmt::Display) -> SweepError {
    SweepError::Input(format!("{key}: {message}"))
}

/// One row of `sweep.csv`: a run × strategy × target (a run × strategy with `nav_only`).
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub run: usize,
    pub combination: usize,
    pub seed_index: usize,
    pub seed: u64,
    pub strategy: String,
    /// Target name; empty with `nav_only`.
    pub target: String,
    /// `ok`, `defocused`, `unmeasurable`; empty with `nav_only`.
    pub status: String,
    pub reason: String,
    /// The varied values, one per `--vary`.
    pub values: Vec<String>,
    /// Aligned with [`metric_names`]; `None` where the report has `null`.
    pub metrics: Vec<Option<f64>>,
}

/// The metric columns of a sweep, in `sweep.csv` order.
pub fn metric_names(nav_only: bool) -> Vec<&'static str> {
    if nav_only {
        NAV_METRICS.to_vec()
    } else {
        TARGET_METRICS
            .iter()
            .chain(&PREDICTED_METRICS)
            .chain(&IMAGE_METRICS)
            .chain(&NAV_METRICS)
            .copied()
            .collect()
    }
}

#[cfg(test)]
mod tests;
