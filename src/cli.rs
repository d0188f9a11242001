//! # Command line
//!
//! Parse, validate once, check the output directory, run, write (STYLE.md, hyperfine). Exit
//! codes: 0 success, 2 bad input or usage (one line naming the key and the fix), 1 a failure
//! at run time.

use crate::args::{
    Cli, Command, FocusArgs, MergeArgs, NavArgs, RunArgs, ScoreArgs, SimulateArgs, SweepArgs,
};
use crate::progress::{Bar, SweepBar};
use sarmoco::navigation;
use sarmoco::output::staging::{ClaimError, Staging};
use sarmoco::output::{attitudeplot, navplot, navreport, run_files};
use sarmoco::pipeline;
use sarmoco::scene::{self, Navigation};
use sarmoco::stages;
use sarmoco::sweep;
use std::path::Path;

/// An error with its exit code: 2 for input, 1 for run time.
#[derive(Debug)]
pub struct Failure {
    pub code: i32,
    pub message: String,
}

impl Failure {
    pub fn input(message: impl ToString) -> Self {
        Self {
            code: 2,
            message: message.to_string(),
        }
    }
    pub fn runtime(message: impl ToString) -> Self {
        Self {
            code: 1,
            message: message.to_string(),
        }
    }
}

impl From<scene::SceneError> for Failure {
    fn from(e: scene::SceneError) -> Self {
        Failure::input(e)
    }
}

pub fn execute(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Run(args) => run(args),
        Command::Nav(args) => nav(args),
        Command::Simulate(args) => simulate(args),
        Command::Focus(args) => focus(args),
        Command::Score(args) => score(args),
        Command::Sweep(args) => sweep(args),
        Command::Merge(args) => merge(args),
        Command::Scenes(args) => {
            let _ = &args.out;
            if !args.quiet {
                for (name, about, _) in scene::BUILTIN_SCENES {
                    let mark = if *name == scene::DEFAULT_SCENE {
                        " (default)"
                    } else {
                        ""
                    };
                    println!("{name:8} {about}{mark}");
                }
            }
            Ok(())
        }
    }
}

fn run(args: RunArgs) -> Result<(), Failure> {
    let mut set = args.set.clone();
    if let Some(f) = &args.focuser {
        if let Some(bad) = f
            .split(',')
            .map(str::trim)
            .find(|name| scene::Focuser::from_name(name).is_none())
        {
            return Err(Failure::input(format!(
                "--focuser: '{bad}' is not a focuser: use rda, csa, wk or bp, or a comma list \
                 such as csa,wk"
            )));
        }
        set.push(format!("processing.focuser={f}"));
    }
    let mut scene = scene::load(&args.scene, &set)?;
    if let Some(list) = &args.strategies {
        scene::validate::validate_strategies(
            list,
            scene.nav.is_some(),
            &scene.processing,
            &scene.radar,
            "--strategies",
        )?;
        scene.strategies = scene::validate::with_focusers(list.clone(), &scene.processing.focusers);
    }
    if !(args.dynamic_range_db.is_finite() && args.dynamic_range_db > 0.0) {
        return Err(Failure::input(format!(
            "--dynamic-range-db: {} is not a positive number of dB: use e.g. 50",
            args.dynamic_range_db
        )));
    }
    scene::validate::require_targets(&scene)?;
    let (limit_bytes, limit_source) = memory_limit(args.max_memory_gb)?;
    let estimate = scene::memory::estimate_run(&scene, &scene.strategies);
    scene::memory::check(&estimate, limit_bytes, &limit_source)?;
    scene::memory::reserve(estimate.peak_bytes)?;
    let staging = begin(&args.common.out, "run")?;

    let bar = Bar::new(args.common.quiet);
    let result = pipeline::run(&scene, &scene.strategies, &bar).map_err(pipeline_failure)?;
    bar.finish();

    let options = run_files::Options {
        images: !args.no_images,
        dynamic_range_db: args.dynamic_range_db,
        sicd: args.sicd,
    };
    let out = &args.common.out;
    let report =
        run_files::write(staging.dir(), &scene, &result, &options).map_err(Failure::runtime)?;
    staging.publish("report.json").map_err(Failure::runtime)?;
    if !args.common.quiet {
        for line in run_files::summary_lines(&report, out) {
            println!("{line}");
        }
    }
    Ok(())
}

fn stage_failure(e: stages::StageError) -> Failure {
    match e {
        stages::StageError::Input(m) => Failure::input(m),
        stages::StageError::Runtime(m) => Failure::runtime(m),
    }
}

/// Claims `--out` for `command` (README, "Errors and interrupted runs"): created, probed,
/// locked, with a staging directory the command writes into and publishes at the end.
fn begin(dir: &Path, command: &str) -> Result<Staging, Failure> {
    Staging::begin(dir, command).map_err(|e| match e {
        ClaimError::Busy { .. } => Failure::input(format!("--out: {e}")),
        ClaimError::Io(e) => {
            Failure::input(format!("--out: {e}: choose a directory you can write to"))
        }
    })
}

fn simulate(args: SimulateArgs) -> Result<(), Failure> {
    let cphd = match (args.format.as_str(), &args.track, &args.estimate) {
        ("cphd", None, None) => Some(stages::cphd::CphdTrack::Truth),
        ("cphd", Some(t), None) => Some(stages::cphd::CphdTrack::File(t.clone())),
        ("cphd", None, Some(e)) => Some(stages::cphd::CphdTrack::Estimate(
            e.parse()
                .map_err(|m| Failure::input(format!("--estimate: {m}")))?,
        )),
        (_, None, None) => None,
        _ => {
            return Err(Failure::input(
                "--track/--estimate: they choose the CPHD's PVP track: add --format cphd, or \
                 drop them (raw.npy is always along the true track)",
            ));
        }
    };
    let tree = scene::load_tree(&args.scene, &args.set)?;
    let scene = scene::from_tree(tree.clone())?;
    scene::validate::require_targets(&scene)?;
    let (limit_bytes, limit_source) = memory_limit(None)?;
    let estimate = scene::memory::estimate_run(&scene, &[]);
    scene::memory::check(&estimate, limit_bytes, &limit_source)?;
    scene::memory::reserve(estimate.peak_bytes)?;
    let staging = begin(&args.common.out, "simulate")?;
    let done = stages::simulate(tree, staging.dir(), cphd.as_ref()).map_err(stage_failure)?;
    staging.publish("raw.json").map_err(Failure::runtime)?;
    if !args.common.quiet {
        let g = done.scene.data_grid();
        println!(
            "simulated {} (seed {}): {} pulses x {} samples; wrote {} in {}",
            done.scene.name,
            done.scene.seed,
            g.n_az,
            g.n_rg,
            done.files.join(", "),
            args.common.out.display()
        );
    }
    Ok(())
}

/// The memory check of `focus`, from raw.json alone: before raw.npy or the CPHD is read, as
/// `run` checks before it synthesises. The strategy is the one asked for (`truth` for a given
/// track), with the `--focuser` asked for; reading a CPHD holds its signal beside the raw
/// strip it restores, one strip more.
fn focus_memory_check(args: &FocusArgs) -> Result<(), Failure> {
    let (limit_bytes, limit_source) = memory_limit(args.max_memory_gb)?;
    let (_, scene, _) = stages::read_raw_scene(&args.raw_dir).map_err(stage_failure)?;
    let mut strategy = args.estimate.clone().unwrap_or_else(|| "truth".into());
    if let Some(f) = args.focuser.as_deref().filter(|f| *f != "rda")
        && !strategy.contains('/')
    {
        strategy = format!("{strategy}/{f}");
    }
    let mut estimate = scene::memory::estimate_run(&scene, &[strategy]);
    if args.cphd.is_some() {
        estimate.peak_bytes += estimate.raw_bytes;
    }
    scene::memory::check(&estimate, limit_bytes, &limit_source)?;
    scene::memory::reserve(estimate.peak_bytes)?;
    Ok(())
}

fn focus(args: FocusArgs) -> Result<(), Failure> {
    let focuser = args
        .focuser
        .as_deref()
        .map(|f| scene::Focuser::from_name(f).unwrap_or(scene::Focuser::RangeDoppler));
    focus_memory_check(&args)?;
    let (input, source) = match (&args.track, &args.estimate, &args.cphd) {
        (Some(t), None, None) => (
            stages::read_raw(&args.raw_dir).map_err(stage_failure)?,
            stages::TrackSource::File(t.clone()),
        ),
        (None, Some(e), None) => {
            let spec = e
                .parse()
                .map_err(|m| Failure::input(format!("--estimate: {m}")))?;
            (
                stages::read_raw(&args.raw_dir).map_err(stage_failure)?,
                stages::TrackSource::Estimate(spec),
            )
        }
        (None, None, Some(c)) => {
            let (input, track) =
                stages::cphd::read_raw_cphd(&args.raw_dir, c).map_err(stage_failure)?;
            let path = c.clone();
            (input, stages::TrackSource::Cphd { path, track })
        }
        _ => {
            return Err(Failure::input(
                "give exactly one of --track TRACK.csv, --estimate STRATEGY and --cphd FILE",
            ));
        }
    };
    let staging = begin(&args.common.out, "focus")?;
    let focused = stages::focus(&input, &source, focuser).map_err(stage_failure)?;
    let format = if args.format == "sicd" {
        stages::SlcFormat::Sicd
    } else {
        stages::SlcFormat::Npy
    };
    stages::write_focused(staging.dir(), &input.scene, &focused, format).map_err(stage_failure)?;
    staging.publish("slc.json").map_err(Failure::runtime)?;
    if !args.common.quiet {
        println!(
            "focused {} along {}: {} x {}; wrote slc.npy, slc.json, track.csv{} in {}",
            input.scene.name,
            focused.name,
            focused.slc.grid.n_az,
            focused.slc.grid.n_rg,
            if format == stages::SlcFormat::Sicd {
                ", slc.nitf"
            } else {
                ""
            },
            args.common.out.display()
        );
    }
    Ok(())
}

fn score(args: ScoreArgs) -> Result<(), Failure> {
    // A SICD file given as SLC_DIR: its report goes beside it.
    let beside = match args.slc_dir.is_file() {
        true => args
            .slc_dir
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| ".".into()),
        false => args.slc_dir.clone(),
    };
    let out = args.out.clone().unwrap_or(beside);
    let staging = begin(&out, "score")?;
    let report = stages::score(
        &args.slc_dir,
        &args.targets,
        args.truth.as_deref(),
        args.reference.as_deref(),
    )
    .map_err(stage_failure)?;
    stages::write_score_report(&staging.dir().join("report.json"), &report)
        .map_err(stage_failure)?;
    staging.publish("report.json").map_err(Failure::runtime)?;
    if !args.quiet {
        for s in &report.strategies {
            let ok = s
                .targets
                .iter()
                .filter(|q| q.status == sarmoco::quality::TargetStatus::Ok)
                .count();
            println!("  {:14} {}/{} targets focused", s.name, ok, s.targets.len());
        }
        println!("wrote {}", out.join("report.json").display());
    }
    Ok(())
}

fn nav(args: NavArgs) -> Result<(), Failure> {
    let scene = scene::load(&args.scene, &args.set)?;
    if scene.nav.is_none() {
        return Err(Failure::input(format!(
            "SCENE: '{}' has no navigation sensors: add [imu], [geostar] and [altimeter], or \
             use the paper scene",
            args.scene
        )));
    }
    if args.seeds == 0 {
        return Err(Failure::input("--seeds: 0 runs nothing: use 1 or more"));
    }
    let (limit_bytes, limit_source) = memory_limit(None)?;
    let estimate = scene::memory::estimate_nav(&scene);
    scene::memory::check(&estimate, limit_bytes, &limit_source)?;
    // The Monte Carlo keeps every seed's RMS errors (4 per strategy) and GEOSTAR summary.
    let per_seed_bytes = (Navigation::ALL.len() * 4 * 8 + 256) as f64;
    let results_bytes = args.seeds as f64 * per_seed_bytes;
    if estimate.peak_bytes + results_bytes > limit_bytes {
        return Err(Failure::input(format!(
            "--seeds: {} seeds hold about {:.2} GB of results, above the limit {:.2} GB \
             ({limit_source}): give fewer seeds",
            args.seeds,
            results_bytes / 1e9,
            limit_bytes / 1e9
        )));
    }
    scene::memory::reserve(estimate.peak_bytes + results_bytes)?;
    let staging = begin(&args.common.out, "nav")?;
    let out = staging.dir();
    let first = navigation::navigate(&scene, &Navigation::ALL).map_err(pipeline_failure)?;
    let plot = navplot::NavigationPlot::from_navigated(&scene, &first).map_err(Failure::runtime)?;
    navplot::write_navigation_csv(&out.join("navigation.csv"), &plot).map_err(Failure::runtime)?;
    if !args.no_images {
        navplot::write_navigation_png(&out.join("navigation.png"), &plot)
            .map_err(Failure::runtime)?;
        // With `[attitude]` only: the attitude truth against the IMU's.
        attitudeplot::write_attitude_png(&out.join("attitude.png"), &scene, &first)
            .map_err(Failure::runtime)?;
        if let Some(g) = first.geostar.as_ref().filter(|g| g.model == "rdss") {
            let title = format!(
                "{}: GEOSTAR as RDSS, fix errors (seed {})",
                scene.name, scene.seed
            );
            navplot::write_geostar_png(&out.join("geostar_fixes.png"), &title, g)
                .map_err(Failure::runtime)?;
        }
    }
    let mc =
        navigation::monte_carlo(&scene, &Navigation::ALL, args.seeds).map_err(pipeline_failure)?;
    navreport::write_navigation_json(&out.join("navigation.json"), &scene.name, &mc)
        .map_err(Failure::runtime)?;
    staging
        .publish("navigation.json")
        .map_err(Failure::runtime)?;
    let out = &args.common.out;
    if !args.common.quiet {
        println!(
            "{}: RMS navigation error over {} seed(s) from {} (mean ± std):",
            scene.name, args.seeds, scene.seed
        );
        for l in navreport::summary_lines(&mc) {
            println!("  {l}");
        }
        println!("wrote {}", out.join("navigation.csv").display());
    }
    Ok(())
}

fn sweep_failure(e: sweep::SweepError) -> Failure {
    match e {
        sweep::SweepError::Input(m) => Failure::input(m),
        sweep::SweepError::Runtime(m) => Failure::runtime(m),
    }
}

fn sweep(args: SweepArgs) -> Result<(), Failure> {
    let (limit_bytes, limit_source) = memory_limit(args.max_memory_gb)?;
    let request = sweep::Request {
        scene: args.scene.clone(),
        set: args.set.clone(),
        vary: args.vary.clone(),
        seeds: args.seeds,
        strategies: args.strategies.clone(),
        nav_only: args.nav_only,
        independent_seeds: args.independent_seeds,
        shard: args.shard.clone(),
        share_echoes: !args.no_echo_sharing,
        memory_limit_bytes: limit_bytes,
        memory_limit_source: limit_source,
    };
    let prepared = sweep::prepare(&request).map_err(sweep_failure)?;
    let out = &args.common.out;
    let staging = begin(out, "sweep")?;
    let bar = SweepBar::new(args.common.quiet);
    let (rows, timing) = sweep::execute(&prepared, &bar).map_err(sweep_failure)?;
    let (plan, shard) = (&prepared.plan, prepared.shard);
    sweep::write_outputs(staging.dir(), plan, shard, &rows, args.no_images)
        .map_err(sweep_failure)?;
    // Beside, not inside, summary.json: that one must not depend on the machine or sharding.
    let timing_text = format!("{:#}\n", timing.to_json());
    sarmoco::output::write_atomic(
        &staging.dir().join(sweep::TIMING_FILE),
        timing_text.as_bytes(),
    )
    .map_err(|e| Failure::runtime(e.to_string()))?;
    staging
        .publish(sweep::SUMMARY_JSON)
        .map_err(Failure::runtime)?;
    if !args.common.quiet {
        let runs = rows
            .iter()
            .map(|r| r.run)
            .collect::<std::collections::BTreeSet<_>>();
        println!(
            "{}: {} runs ({} at once, about {:.2} GB each), {} rows",
            prepared.plan.scene,
            runs.len(),
            prepared.concurrency,
            prepared.run_peak_bytes / 1e9,
            rows.len()
        );
        println!(
            "{:.1} runs/min; {} echoes synthesised for {} runs",
            timing.runs_per_minute, timing.echoes_synthesised, timing.runs
        );
        println!("wrote {}", out.join(sweep::SUMMARY_MD).display());
    }
    Ok(())
}

fn merge(args: MergeArgs) -> Result<(), Failure> {
    let out = &args.common.out;
    // Writing the merge over a shard would destroy that shard's rows: compare the canonical
    // paths (symlinks, `.` and `..` resolved), as far as they exist.
    if let Ok(out_c) = out.canonicalize()
        && let Some(d) = args
            .dirs
            .iter()
            .find(|d| d.canonicalize().is_ok_and(|d| d == out_c))
    {
        return Err(Failure::input(format!(
            "--out: {} is the input directory {}: the merge would overwrite that shard; \
             write it elsewhere, e.g. --out merged",
            out.display(),
            d.display()
        )));
    }
    let merged = sweep::merge(&args.dirs).map_err(sweep_failure)?;
    let staging = begin(out, "merge")?;
    sweep::write_outputs(
        staging.dir(),
        &merged.plan,
        None,
        &merged.rows,
        args.no_images,
    )
    .map_err(sweep_failure)?;
    staging
        .publish(sweep::SUMMARY_JSON)
        .map_err(Failure::runtime)?;
    for dir in &merged.unfinished {
        eprintln!(
            "warning: {} holds no finished shard (cancelled, killed or still running): its runs \
             are counted as missing; rerun that shard and merge again",
            dir.display()
        );
    }
    if !args.common.quiet {
        if merged.missing_runs > 0 {
            eprintln!(
                "warning: {} of {} runs are in none of the directories: a shard is missing",
                merged.missing_runs,
                merged.plan.total_runs().unwrap_or(usize::MAX)
            );
        }
        println!(
            "merged {} directories, {} rows; wrote {}",
            args.dirs.len(),
            merged.rows.len(),
            out.join(sweep::SUMMARY_MD).display()
        );
    }
    Ok(())
}

/// The memory limit in bytes and where it came from.
fn memory_limit(max_memory_gb: Option<f64>) -> Result<(f64, String), Failure> {
    match max_memory_gb {
        Some(gb) if gb.is_finite() && gb > 0.0 => Ok((gb * 1e9, format!("--max-memory-gb {gb}"))),
        Some(gb) => Err(Failure::input(format!(
            "--max-memory-gb: {gb} is not a positive number of GB: use e.g. 8"
        ))),
        None => Ok((
            scene::memory::default_limit_bytes(),
            "half the available memory".to_string(),
        )),
    }
}

fn pipeline_failure(e: pipeline::PipelineError) -> Failure {
    match e {
        pipeline::PipelineError::Input(m) => Failure::input(m),
        pipeline::PipelineError::Runtime(m) => Failure::runtime(m),
    }
}
