//! # The command line's grammar
//!
//! The subcommands and their flags, as clap parses them; [`crate::cli`] runs them.

use clap::{Args, Parser, Subcommand};
use sarmoco::scene;
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "sarmoco",
    version,
    about = "SAR raw-echo simulator and image-formation testbed for motion-compensation studies",
    long_about = "Simulates point-target echoes along a true (perturbed) track, estimates the \
                  track with each navigation strategy, motion-compensates with the estimate, \
                  focuses with range-Doppler processing and scores every target (IRW, PSLR, \
                  ISLR, geolocation) against theory."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Simulate, focus and score a scene for every strategy; write images, SLCs and reports.
    Run(RunArgs),
    /// Navigation only (no echoes): the paper's Figs. 4–6 as navigation.png and navigation.csv;
    /// with --seeds N, each strategy's RMS navigation error over N seeds.
    Nav(NavArgs),
    /// Stage 1 of run: simulate the scene into raw.npy, raw.json, truth.csv, the sensor logs
    /// (imu.csv, geostar.csv, altimeter.csv) and targets.json; with --format cphd also
    /// raw.cphd, the phase history as a CPHD 1.0.1.
    Simulate(SimulateArgs),
    /// Stage 2: focus RAW_DIR along one track (--track FILE or --estimate STRATEGY), or a
    /// CPHD along its PVPs (--cphd FILE), into slc.npy, slc.json and track.csv.
    Focus(FocusArgs),
    /// Stage 3: score SLC_DIR/slc.npy (any complex64 .npy with an slc.json) against
    /// targets.json into report.json.
    Score(ScoreArgs),
    /// Monte Carlo over a parameter grid: every --vary combination × every seed × every
    /// strategy; writes sweep.csv, summary.json, summary.md and plots.
    Sweep(SweepArgs),
    /// Combine the output directories of `sweep --shard I/N` into one sweep.
    Merge(MergeArgs),
    /// List the built-in scenes.
    Scenes(CommonArgs),
}

#[derive(Args, Debug, Clone)]
pub struct SweepArgs {
    /// A built-in scene name or a path to a scene TOML file.
    #[arg(default_value = scene::DEFAULT_SCENE)]
    pub scene: String,
    /// A scene key and its values, KEY=V1,V2,… (repeatable; the grid is every combination).
    #[arg(long = "vary", value_name = "KEY=V1,V2,...")]
    pub vary: Vec<String>,
    /// Seeds per combination; each run's seed is derived from (scene seed, seed index).
    #[arg(long, default_value_t = 10)]
    pub seeds: usize,
    /// Comma-separated strategies, replacing the scene's `strategies`.
    #[arg(long, value_delimiter = ',')]
    pub strategies: Option<Vec<String>>,
    /// Override a scene key for every run (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Navigation alone (no echoes): rows are run × strategy.
    #[arg(long)]
    pub nav_only: bool,
    /// Run only shard I of N (1-based), e.g. --shard 2/3; combine with `sarmoco merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Hash the combination into each seed too (default: every combination sees the same
    /// seeds, i.e. common random numbers).
    #[arg(long)]
    pub independent_seeds: bool,
    /// Synthesise the echo for every run, even where runs share the true scene (for checking;
    /// the rows are the same either way).
    #[arg(long)]
    pub no_echo_sharing: bool,
    /// Write no PNG plots.
    #[arg(long)]
    pub no_images: bool,
    /// Memory for the runs in flight, GB (default: half the available memory); bounds how
    /// many runs go at once.
    #[arg(long, value_name = "GB")]
    pub max_memory_gb: Option<f64>,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Args, Debug, Clone)]
pub struct MergeArgs {
    /// Output directories of `sarmoco sweep --shard I/N`.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Write no PNG plots.
    #[arg(long)]
    pub no_images: bool,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Args, Debug, Clone)]
pub struct SimulateArgs {
    /// A built-in scene name or a path to a scene TOML file.
    #[arg(default_value = scene::DEFAULT_SCENE)]
    pub scene: String,
    /// Override a scene key by dotted path (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Also write the phase history as `raw.cphd`, a CPHD 1.0.1 (`cphd`), beside `raw.npy`
    /// (`npy`).
    #[arg(long, value_parser = ["npy", "cphd"], default_value = "npy")]
    pub format: String,
    /// The CPHD's PVP positions along this track (CSV t_s,x_m,y_m,z_m) instead of the true APC.
    #[arg(long, value_name = "TRACK.csv", conflicts_with = "estimate")]
    pub track: Option<PathBuf>,
    /// The CPHD's PVP positions along a strategy's estimate from the simulated sensor logs
    /// (none, imu, geostar, imu+geostar, imu+geostar-rts, truth).
    #[arg(long, value_name = "STRATEGY")]
    pub estimate: Option<String>,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Args, Debug, Clone)]
#[command(group(clap::ArgGroup::new("track_source").required(true).args(["track", "estimate", "cphd"])))]
pub struct FocusArgs {
    /// The directory sarmoco simulate wrote.
    pub raw_dir: PathBuf,
    /// Focus along this track: CSV with columns t_s,x_m,y_m,z_m (MODEL.md frame).
    #[arg(long, value_name = "TRACK.csv")]
    pub track: Option<PathBuf>,
    /// Focus along a strategy's estimate from RAW_DIR's sensor logs: none, imu, geostar,
    /// imu+geostar, imu+geostar-rts, or truth (reads truth.csv); optionally NAV/bp.
    #[arg(long, value_name = "STRATEGY")]
    pub estimate: Option<String>,
    /// Focus the phase history of this CPHD (e.g. RAW_DIR/raw.cphd) along its PVP positions,
    /// instead of raw.npy along a track; the scene comes from RAW_DIR/raw.json.
    #[arg(long, value_name = "FILE.cphd")]
    pub cphd: Option<PathBuf>,
    /// Focuser (default: the strategy's, else the scene's).
    #[arg(long, value_parser = ["rda", "csa", "wk", "bp", "ffbp"])]
    pub focuser: Option<String>,
    /// Also write the SLC as `slc.nitf`, a SICD 1.3 (`sicd`), beside `slc.npy` (`npy`).
    #[arg(long, value_parser = ["npy", "sicd"], default_value = "npy")]
    pub format: String,
    /// Refuse a focus whose memory estimate exceeds this many GB (default: half the available
    /// memory); checked from raw.json before any sample is read.
    #[arg(long, value_name = "GB")]
    pub max_memory_gb: Option<f64>,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Args, Debug, Clone)]
pub struct ScoreArgs {
    /// A directory holding slc.json and the .npy it names (default slc.npy).
    pub slc_dir: PathBuf,
    /// Where the targets should appear (targets.json as simulate writes it).
    #[arg(long, value_name = "targets.json")]
    pub targets: PathBuf,
    /// Also score the navigation error of the image's track against this true track CSV.
    #[arg(long, value_name = "truth.csv")]
    pub truth: Option<PathBuf>,
    /// Extended scenes: also score the image against the motion-free reference that simulate
    /// wrote (slc_reference.json, or its directory): image_quality in report.json.
    #[arg(long, value_name = "slc_reference.json")]
    pub reference: Option<PathBuf>,
    /// Output directory for report.json (default: SLC_DIR).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args, Debug, Clone)]
pub struct NavArgs {
    /// A built-in scene name or a path to a scene TOML file (it needs [imu], [geostar] and
    /// [altimeter]).
    #[arg(default_value = scene::DEFAULT_SCENE)]
    pub scene: String,
    /// Override a scene key by dotted path (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Number of seeds: seed, seed + 1, …, seed + N − 1 (each reproducible with --set seed=K).
    #[arg(long, default_value_t = 1)]
    pub seeds: usize,
    /// Write no PNG.
    #[arg(long)]
    pub no_images: bool,
    #[command(flatten)]
    pub common: CommonArgs,
}

#[derive(Args, Debug, Clone)]
pub struct CommonArgs {
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Print nothing but errors.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// A built-in scene name (see `sarmoco scenes`) or a path to a scene TOML file.
    #[arg(default_value = scene::DEFAULT_SCENE)]
    pub scene: String,
    /// Override a scene key by dotted path, e.g. --set radar.bandwidth_hz=300e6 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Comma-separated strategies to run, replacing the scene's `strategies`.
    #[arg(long, value_delimiter = ',')]
    pub strategies: Option<Vec<String>>,
    /// Write no PNG images (SLCs and reports are still written).
    #[arg(long)]
    pub no_images: bool,
    /// Focusers, a comma list of rda, csa, wk, bp, ffbp: each one but rda adds its image
    /// `S/csa`, `S/wk`, `S/bp`, `S/ffbp` (factorised backprojection) next to every strategy `S`
    /// (same as --set processing.focuser=csa,wk).
    #[arg(long)]
    pub focuser: Option<String>,
    /// Dynamic range of the dB images.
    #[arg(long, default_value_t = 50.0)]
    pub dynamic_range_db: f64,
    /// Also write every SLC as a SICD 1.3 NITF, `slc_S.nitf` beside `slc_S.npy`.
    #[arg(long)]
    pub sicd: bool,
    /// Refuse a run whose memory estimate exceeds this many GB (default: half the available
    /// memory).
    #[arg(long, value_name = "GB")]
    pub max_memory_gb: Option<f64>,
    #[command(flatten)]
    pub common: CommonArgs,
}
