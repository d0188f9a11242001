//! # Running the sweep: one pipeline run per (combination, seed), in parallel
//!
//! Runs whose scenes have equal [`EchoKey`]s (the same seed and the same true scene: they
//! differ only in navigation, fusion, azimuth processing or scoring keys) share one echo and
//! one range compression: they are grouped, each group runs on one worker, and the worker
//! holds one echo stage at a time, so memory stays at one strip per worker. Each run's rows
//! are those of running it alone, bit for bit ([`pipeline::run_with_echo`]).

use super::plan::{Plan, Prepared, RunSpec};
use super::{PREDICTED_METRICS, Row, SweepError, TARGET_METRICS, input};
use crate::pipeline::{self, PipelineError, Silent};
use crate::quality::TargetQuality;
use crate::scene::{EchoKey, Navigation, Scene};
use rayon::prelude::*;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// A target's metrics by their `report.json` names (serialised, so the names cannot drift),
/// then its predictions ([`PREDICTED_METRICS`]), which the report leaves out when unset.
fn target_metrics(q: &TargetQuality) -> Result<Vec<Option<f64>>, SweepError> {
    let value = serde_json::to_value(q).map_err(|e| SweepError::Runtime(e.to_string()))?;
    let mut metrics = TARGET_METRICS
        .iter()
        .map(|name| match value.get(*name) {
            Some(serde_json::Value::Null) => Ok(None),
            Some(v) => Ok(v.as_f64().and_then(finite)),
            None => Err(SweepError::Runtime(format!(
                "TargetQuality has no field {name}: update sweep::TARGET_METRICS"
            ))),
        })
        .collect::<Result<Vec<_>, _>>()?;
    metrics.extend(PREDICTED_METRICS.iter().map(|name| {
        let v = match name.strip_prefix("predicted_moco_residual_") {
            Some(part) => value
                .get("predicted_moco_residual_rad")
                .and_then(|r| r.get(part.trim_end_matches("_rad"))),
            None => value.get(*name),
        };
        v.and_then(serde_json::Value::as_f64).and_then(finite)
    }));
    Ok(metrics)
}

fn status_name(q: &TargetQuality) -> String {
    serde_json::to_value(q.status)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Runs one (combination, seed) and returns its rows.
pub fn run_one(plan: &Plan, spec: &RunSpec) -> Result<Vec<Row>, SweepError> {
    let scene = plan.load_run(spec)?;
    let row = |strategy: &str, target: &str, status: String, reason: String, metrics| Row {
        run: spec.run,
        combination: spec.combination,
        seed_index: spec.seed_index,
        seed: spec.seed,
        strategy: strategy.to_string(),
        target: target.to_string(),
        status,
        reason,
        values: spec.values.clone(),
        metrics,
    };
    let failed = |e: PipelineError| run_error(plan, spec, e);
    let mut rows = Vec::new();
    if plan.nav_only {
        let strategies: Vec<Navigation> = plan
            .strategies
            .iter()
            .map(|s| {
                s.parse::<Navigation>()
                    .map_err(|e| input("--strategies", e.0))
            })
            .collect::<Result<_, _>>()?;
        let nav = crate::navigation::navigate(&scene, &strategies).map_err(failed)?;
        for (s, _, rms) in &nav.estimates {
            let metrics = [rms.x, rms.y, rms.z, rms.los].map(finite).to_vec();
            rows.push(row(
                &s.to_string(),
                "",
                String::new(),
                String::new(),
                metrics,
            ));
        }
    } else {
        let result = pipeline::run(&scene, &plan.strategies, &Silent).map_err(failed)?;
        rows = imaging_rows(spec, &result)?;
    }
    Ok(rows)
}

fn run_error(plan: &Plan, spec: &RunSpec, e: PipelineError) -> SweepError {
    SweepError::Runtime(format!(
        "run {} ({}): {e}",
        spec.run,
        plan.reproduce_command(spec)
    ))
}

/// The rows of one imaging run: one per strategy and target.
fn imaging_rows(spec: &RunSpec, result: &pipeline::RunResult) -> Result<Vec<Row>, SweepError> {
    let mut rows = Vec::new();
    for s in &result.strategies {
        let nav = [s.nav_rms.x, s.nav_rms.y, s.nav_rms.z, s.nav_rms.los].map(finite);
        for m in &s.measurements {
            let q = &m.quality;
            let mut metrics = target_metrics(q)?;
            metrics.push(finite(s.entropy));
            metrics.push(finite(s.contrast));
            metrics.push(s.noise_floor_db);
            metrics.extend(nav);
            rows.push(Row {
                run: spec.run,
                combination: spec.combination,
                seed_index: spec.seed_index,
                seed: spec.seed,
                strategy: s.name.clone(),
                target: q.name.clone(),
                status: status_name(q),
                reason: q.reason.clone().unwrap_or_default(),
                values: spec.values.clone(),
                metrics,
            });
        }
    }
    Ok(rows)
}

/// Where a sweep's time went, for sizing a cluster job from a small trial (`timing.json`).
/// Not part of `summary.json`, which must not depend on the machine or on sharding.
#[derive(Debug, Clone, Default)]
pub struct SweepTiming {
    pub runs: usize,
    /// Echo stages formed: one per group of runs with equal echo keys.
    pub echoes_synthesised: usize,
    /// Strategy results taken from an earlier run of the same group (the memo) instead of
    /// being focused and scored again.
    pub results_reused: usize,
    pub wall_s: f64,
    pub runs_per_minute: f64,
    /// Stage name → seconds summed over the runs (the echo and range compression once per
    /// echo formed), as in `report.json`'s `timings_s`.
    pub stage_s: Vec<(String, f64)>,
}

impl SweepTiming {
    /// `timing.json`'s object.
    pub fn to_json(&self) -> serde_json::Value {
        let stages: serde_json::Map<String, serde_json::Value> = self
            .stage_s
            .iter()
            .map(|(n, s)| (n.clone(), serde_json::json!(s)))
            .collect();
        serde_json::json!({
            "format": "sarmoco-sweep-timing-1",
            "runs": self.runs,
            "echoes_synthesised": self.echoes_synthesised,
            "results_reused": self.results_reused,
            "wall_s": self.wall_s,
            "runs_per_minute": self.runs_per_minute,
            "stage_s": stages,
        })
    }

    fn add(&mut self, stage: &str, s: f64) {
        match self.stage_s.iter_mut().find(|(n, _)| n == stage) {
            Some((_, acc)) => *acc += s,
            None => self.stage_s.push((stage.to_string(), s)),
        }
    }
}

/// Everything a strategy's rows depend on besides its estimated track, given the echo: the
/// whole scene except what only the estimate reads (the navigation sensors, the fusion degree)
/// and what does not reach a row (the scene's name and strategy list). Exhaustive, like
/// [`EchoKey::of`], so that a new scene field must be placed before it compiles.
fn after_echo_key(scene: &Scene) -> String {
    let Scene {
        name: _,
        seed,
        radar,
        platform,
        swath,
        processing,
        noise,
        quality,
        motion,
        attitude,
        nav: _,
        fusion_degree: _,
        lever_arm_attitude: _,
        strategies: _,
        targets,
        surfaces,
        topography,
        echo,
        geo: _,
        coherence_window,
    } = scene;
    format!(
        "{:?}",
        (
            seed,
            radar,
            platform,
            swath,
            processing,
            noise,
            quality,
            (motion, attitude),
            targets,
            surfaces,
            (topography, echo),
            coherence_window
        )
    )
}

/// A strategy's rows from an earlier run of the same group, keyed by everything they depend
/// on: the strategy, [`after_echo_key`], and the estimated track bit for bit. A strategy whose
/// estimate a varied key does not move (`truth` under `geostar.*`, `imu` under `fusion.*`)
/// is then focused and scored once per echo, not once per run. Each entry holds its track
/// (24 bytes a pulse); past [`MEMO_LIMIT_BYTES`] per group no more are kept, and the rest are
/// computed.
#[derive(Default)]
struct Memo {
    entries: Vec<MemoEntry>,
    bytes: usize,
}

struct MemoEntry {
    strategy: String,
    after_echo: String,
    track: Vec<[u64; 3]>,
    rows: Vec<Row>,
}

/// What one group's memo may hold, bytes (counted in each run's memory estimate).
pub(crate) const MEMO_LIMIT_BYTES: usize = 64 << 20;

impl Memo {
    fn get(&self, strategy: &str, after_echo: &str, track: &[[u64; 3]]) -> Option<&[Row]> {
        self.entries
            .iter()
            .find(|e| e.strategy == strategy && e.after_echo == after_echo && e.track == track)
            .map(|e| e.rows.as_slice())
    }

    fn insert(&mut self, strategy: &str, after_echo: &str, track: Vec<[u64; 3]>, rows: Vec<Row>) {
        let bytes = track.len() * 24;
        if self.bytes + bytes <= MEMO_LIMIT_BYTES {
            self.bytes += bytes;
            self.entries.push(MemoEntry {
                strategy: strategy.to_string(),
                after_echo: after_echo.to_string(),
                track,
                rows,
            });
        }
    }
}

/// The estimated track of `strategy` in this run, as bits, or `None` when it cannot be formed
/// here (the run itself then reports why).
fn estimate_bits(
    strategy: &str,
    scene: &Scene,
    nav: Option<&crate::sensors::NavLog>,
    echo: &pipeline::EchoStage,
) -> Option<Vec<[u64; 3]>> {
    let spec = strategy.parse::<crate::scene::Strategy>().ok()?;
    let est = pipeline::estimate(spec.navigation, scene, nav, &echo.truth, &echo.pulse_t_s).ok()?;
    Some(
        est.track
            .position_m
            .iter()
            .map(|p| p.map(f64::to_bits))
            .collect(),
    )
}

/// One group of runs that share an echo, run in turn on one worker.
fn run_group(
    plan: &Plan,
    group: &[(RunSpec, Scene)],
    timing: &Mutex<SweepTiming>,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<(usize, Vec<Row>)>, SweepError> {
    let (first_spec, first_scene) = &group[0];
    let total = 3 + plan.strategies.len();
    let mut echo = pipeline::echo_stage(first_scene, &Silent, total)
        .map_err(|e| run_error(plan, first_spec, e))?;
    {
        let mut t = timing.lock().expect("timing lock");
        t.echoes_synthesised += 1;
        t.add("echo", echo.echo_s);
        t.add("range_compression", echo.range_compression_s);
    }
    let mut memo = Memo::default();
    let mut buffers = pipeline::RunBuffers::default();
    buffers.adopt(&plan.strategies, echo.raw_buffer.take());
    let mut out = Vec::with_capacity(group.len());
    for (spec, scene) in group {
        let after_echo = after_echo_key(scene);
        let nav = pipeline::simulate_nav(scene, &echo.truth).ok().flatten();
        let tracks: Vec<Option<Vec<[u64; 3]>>> = plan
            .strategies
            .iter()
            .map(|s| estimate_bits(s, scene, nav.as_ref(), &echo))
            .collect();
        let todo: Vec<String> = plan
            .strategies
            .iter()
            .zip(&tracks)
            .filter(|(s, t)| {
                t.as_ref()
                    .is_none_or(|t| memo.get(s, &after_echo, t).is_none())
            })
            .map(|(s, _)| s.clone())
            .collect();
        let mut fresh: Vec<Row> = Vec::new();
        if !todo.is_empty() {
            let result = pipeline::run_with_echo_in(scene, &echo, &todo, &Silent, &mut buffers)
                .map_err(|e| run_error(plan, spec, e))?;
            let mut t = timing.lock().expect("timing lock");
            for (stage, s) in &result.timings_s {
                if stage != "echo" && stage != "range_compression" {
                    t.add(stage, *s);
                }
            }
            drop(t);
            fresh = imaging_rows(spec, &result)?;
            buffers.recycle(result);
        }
        // The rows in the strategy list's order, each strategy's rows in target order.
        let mut rows = Vec::new();
        for (s, track) in plan.strategies.iter().zip(tracks) {
            let mine: Vec<Row> = fresh.iter().filter(|r| &r.strategy == s).cloned().collect();
            if !mine.is_empty() || todo.contains(s) {
                if let Some(track) = track {
                    memo.insert(s, &after_echo, track, mine.clone());
                }
                rows.extend(mine);
            } else {
                let track = track.expect("a memo hit has a track");
                let earlier = memo.get(s, &after_echo, &track).expect("a memo hit");
                timing.lock().expect("timing lock").results_reused += 1;
                rows.extend(earlier.iter().map(|r| Row {
                    run: spec.run,
                    combination: spec.combination,
                    seed_index: spec.seed_index,
                    seed: spec.seed,
                    values: spec.values.clone(),
                    ..r.clone()
                }));
            }
        }
        out.push((spec.run, rows));
        progress();
    }
    Ok(out)
}

/// Progress as the sweep reports it; the CLI draws it.
pub trait SweepProgress: Sync {
    /// `done` of `total` runs have finished.
    fn run_done(&self, done: usize, total: usize);
}

impl SweepProgress for Silent {
    fn run_done(&self, _: usize, _: usize) {}
}

/// Runs the prepared sweep (its shard only) and returns the rows in canonical order, with
/// where the time went.
pub fn execute(
    prepared: &Prepared,
    progress: &dyn SweepProgress,
) -> Result<(Vec<Row>, SweepTiming), SweepError> {
    let start = Instant::now();
    let plan = &prepared.plan;
    let runs: Vec<RunSpec> = (0..plan.total_runs().unwrap_or(0))
        .map(|r| plan.run_at(r))
        .filter(|r| prepared.shard.is_none_or(|s| s.contains(r, plan.seeds)))
        .collect();
    let total = runs.len();
    let done = AtomicUsize::new(0);
    let tick = || progress.run_done(done.fetch_add(1, Ordering::Relaxed) + 1, total);
    progress.run_done(0, total);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(prepared.concurrency)
        .build()
        .map_err(|e| SweepError::Runtime(format!("cannot start the worker threads: {e}")))?;
    let timing = Mutex::new(SweepTiming {
        runs: total,
        ..SweepTiming::default()
    });
    let mut per_run: Vec<(usize, Vec<Row>)> = if plan.nav_only {
        pool.install(|| {
            runs.par_iter()
                .map(|r| {
                    let rows = run_one(plan, r);
                    tick();
                    rows.map(|rows| (r.run, rows))
                })
                .collect::<Result<_, _>>()
        })?
    } else {
        // Groups in order of their first run, runs in order within a group.
        let mut groups: Vec<Vec<(RunSpec, Scene)>> = Vec::new();
        let mut index = std::collections::HashMap::<EchoKey, usize>::new();
        let scenes: Vec<Scene> = pool.install(|| {
            runs.par_iter()
                .map(|r| plan.load_run(r))
                .collect::<Result<_, _>>()
        })?;
        for (r, scene) in runs.into_iter().zip(scenes) {
            if !prepared.share_echoes {
                groups.push(vec![(r, scene)]);
                continue;
            }
            let g = *index.entry(EchoKey::of(&scene)).or_insert_with(|| {
                groups.push(Vec::new());
                groups.len() - 1
            });
            groups[g].push((r, scene));
        }
        let per_group: Vec<Vec<(usize, Vec<Row>)>> = pool.install(|| {
            groups
                .par_iter()
                .map(|g| run_group(plan, g, &timing, &tick))
                .collect::<Result<_, _>>()
        })?;
        per_group.into_iter().flatten().collect()
    };
    per_run.sort_by_key(|(run, _)| *run);
    let mut timing = timing.into_inner().expect("timing lock");
    timing.wall_s = start.elapsed().as_secs_f64();
    timing.runs_per_minute = if timing.wall_s > 0.0 {
        total as f64 * 60.0 / timing.wall_s
    } else {
        0.0
    };
    Ok((
        per_run.into_iter().flat_map(|(_, rows)| rows).collect(),
        timing,
    ))
}
