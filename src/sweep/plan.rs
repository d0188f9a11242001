//! # The sweep's plan: the grid, the seeds, the shard and the memory it may use

use super::{SweepError, input};
use crate::scene::{self, Scene, SceneError, Strategy};
use serde::{Deserialize, Serialize};

/// One `--vary KEY=V1,V2,…`: the values are kept as written, because each is applied as the
/// override `KEY=V` and printed as such in `sweep.csv`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Vary {
    pub key: String,
    pub values: Vec<String>,
}

impl Vary {
    /// Parses `KEY=V1,V2,…`. Commas inside `[…]` or `{…}` belong to the value, so a list such
    /// as `imu.systematic_cross_track_m=[0,0.1,0.01],[0,0.2,0.01]` gives two values.
    pub fn parse(spec: &str) -> Result<Self, SweepError> {
        let Some((key, list)) = spec.split_once('=') else {
            return Err(input(
                "--vary",
                format!(
                    "'{spec}' is not KEY=V1,V2,…: write e.g. --vary geostar.variance_m2=1,10,100"
                ),
            ));
        };
        let key = key.trim().to_string();
        if key.is_empty() || key.split('.').any(str::is_empty) {
            return Err(input(
                "--vary",
                format!(
                    "'{spec}' has an empty key: write e.g. --vary geostar.variance_m2=1,10,100"
                ),
            ));
        }
        if key == "seed" {
            return Err(input(
                "--vary",
                "seed is what --seeds varies: use --seeds N (and --set seed=K for the base seed)",
            ));
        }
        let mut values = Vec::new();
        let (mut depth, mut start) = (0i32, 0usize);
        for (i, c) in list.char_indices() {
            match c {
                '[' | '{' => depth += 1,
                ']' | '}' => depth -= 1,
                ',' if depth == 0 => {
                    values.push(list[start..i].trim().to_string());
                    start = i + 1;
                }
                _ => {}
            }
        }
        values.push(list[start..].trim().to_string());
        if values.iter().any(String::is_empty) {
            return Err(input(
                "--vary",
                format!(
                    "'{spec}' has an empty value: list values separated by commas, e.g. {key}=1,10,100"
                ),
            ));
        }
        for (i, v) in values.iter().enumerate() {
            if values[..i].contains(v) {
                return Err(input(
                    "--vary",
                    format!("'{spec}' lists {v} twice: give each value once"),
                ));
            }
        }
        Ok(Vary { key, values })
    }
}

/// `--shard I/N`: the `I`-th of `N` shards, 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    pub fn parse(spec: &str) -> Result<Self, SweepError> {
        let bad = || {
            input(
                "--shard",
                format!("'{spec}' is not I/N with 1 ≤ I ≤ N: write e.g. --shard 2/3"),
            )
        };
        let (i, n) = spec.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether a run belongs to this shard, of a sweep with `seeds` seeds per combination. With
    /// at least as many seeds as shards, by seed index (round robin): every combination of a
    /// seed then lands in one shard, where the runs share their echo (README, "Echo sharing").
    /// With fewer, by run number (round robin), so that no shard is empty.
    pub fn contains(&self, run: &RunSpec, seeds: usize) -> bool {
        let k = if seeds >= self.count {
            run.seed_index
        } else {
            run.run
        };
        k % self.count == self.index - 1
    }
}

/// Everything that defines a sweep's grid: equal plans give equal rows.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Plan {
    /// The scene as given (built-in name or path).
    pub scene: String,
    /// The scene's own seed, after the base overrides: the root of every run seed.
    pub scene_seed: u64,
    /// `--set` overrides applied to every run, before the varied keys.
    pub set: Vec<String>,
    pub vary: Vec<Vary>,
    pub seeds: usize,
    /// Strategy names as the rows carry them (for `nav_only`, navigation strategies).
    pub strategies: Vec<String>,
    pub nav_only: bool,
    pub independent_seeds: bool,
}

/// One (combination, seed index) of the grid.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunSpec {
    pub run: usize,
    pub combination: usize,
    pub seed_index: usize,
    pub seed: u64,
    /// The varied values of this combination, one per `--vary`.
    pub values: Vec<String>,
}

/// SplitMix64's finaliser (Steele, Lea & Flood 2014): a bijection of `u64` that spreads
/// neighbouring inputs over the whole range.
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of a run, from the scene seed, the combination (0 with common random numbers)
/// and the seed index. 63 bits, so that it is a TOML integer and `--set seed=K` takes it.
pub fn run_seed(scene_seed: u64, combination: u64, seed_index: u64) -> u64 {
    let h = splitmix64(splitmix64(splitmix64(scene_seed) ^ combination) ^ seed_index);
    h >> 1
}

impl Plan {
    /// Number of parameter combinations (1 with nothing varied), saturating at `usize::MAX`
    /// (a plan read from a file may claim any size; [`Plan::total_runs`] is the checked count).
    pub fn combinations(&self) -> usize {
        self.vary
            .iter()
            .map(|v| v.values.len())
            .fold(1usize, usize::saturating_mul)
    }

    /// Runs in the grid, `combinations × seeds`, or `None` if the product overflows.
    pub fn total_runs(&self) -> Option<usize> {
        self.vary
            .iter()
            .try_fold(1usize, |n, v| n.checked_mul(v.values.len()))
            .and_then(|c| c.checked_mul(self.seeds))
    }

    /// The varied values of combination `c`, the first key varying slowest.
    pub fn values_of(&self, mut c: usize) -> Vec<String> {
        let mut out = vec![String::new(); self.vary.len()];
        for (k, v) in self.vary.iter().enumerate().rev() {
            out[k] = v.values[c % v.values.len()].clone();
            c /= v.values.len();
        }
        out
    }

    /// Run number `run` of the grid (`run = combination · seeds + seed index`).
    pub fn run_at(&self, run: usize) -> RunSpec {
        let (c, s) = (run / self.seeds, run % self.seeds);
        let mix = if self.independent_seeds {
            c as u64 + 1
        } else {
            0
        };
        RunSpec {
            run,
            combination: c,
            seed_index: s,
            seed: run_seed(self.scene_seed, mix, s as u64),
            values: self.values_of(c),
        }
    }

    /// Every run of the grid, in canonical order (for a checked plan: [`prepare`] bounds its
    /// size; an overflowing plan gives none).
    pub fn runs(&self) -> Vec<RunSpec> {
        (0..self.total_runs().unwrap_or(0))
            .map(|r| self.run_at(r))
            .collect()
    }

    /// The overrides of a combination without the seed: base `--set`s, then the varied keys.
    pub fn overrides(&self, values: &[String]) -> Vec<String> {
        let mut set = self.set.clone();
        for (v, value) in self.vary.iter().zip(values) {
            set.push(format!("{}={value}", v.key));
        }
        set
    }

    /// The overrides of a run, `seed=K` last.
    pub fn run_overrides(&self, run: &RunSpec) -> Vec<String> {
        let mut set = self.overrides(&run.values);
        set.push(format!("seed={}", run.seed));
        set
    }

    /// The command that reproduces a run on its own.
    pub fn reproduce_command(&self, run: &RunSpec) -> String {
        let mut cmd = format!("sarmoco run {}", self.scene);
        for s in self.run_overrides(run) {
            cmd.push_str(&format!(" --set '{s}'"));
        }
        if !self.nav_only {
            cmd.push_str(&format!(" --strategies {}", self.strategies.join(",")));
        }
        cmd
    }

    /// Loads the scene of a run, exactly as `sarmoco run` with the same overrides would.
    pub fn load_run(&self, run: &RunSpec) -> Result<Scene, SweepError> {
        let set = self.run_overrides(run);
        scene::load(&self.scene, &set).map_err(|e| self.vary_error(e))
    }

    /// An error from a varied key names `--vary`, not `--set`.
    fn vary_error(&self, e: SceneError) -> SweepError {
        let mut text = e.to_string();
        for v in &self.vary {
            for value in &v.values {
                let from = format!("(from --set {}={value})", v.key);
                if text.contains(&from) {
                    text = text.replace(&from, &format!("(from --vary {}={value})", v.key));
                }
            }
        }
        SweepError::Input(text)
    }
}

/// What the user asked for, before it is checked.
#[derive(Debug, Clone, Default)]
pub struct Request {
    pub scene: String,
    pub set: Vec<String>,
    /// `--vary` specs as written.
    pub vary: Vec<String>,
    pub seeds: usize,
    pub strategies: Option<Vec<String>>,
    pub nav_only: bool,
    pub independent_seeds: bool,
    pub shard: Option<String>,
    /// Runs with equal echo keys share one echo stage (`--no-echo-sharing` turns it off).
    pub share_echoes: bool,
    /// Memory limit for concurrent runs, bytes.
    pub memory_limit_bytes: f64,
    /// Where the limit came from, for the error message.
    pub memory_limit_source: String,
}

/// A checked sweep: every combination loads and validates, and fits in memory.
#[derive(Debug, Clone)]
pub struct Prepared {
    pub plan: Plan,
    pub shard: Option<Shard>,
    /// Runs allowed at once by the memory estimate.
    pub concurrency: usize,
    /// The memory estimate of the largest run, bytes (with echo sharing, its memo's bound).
    pub run_peak_bytes: f64,
    /// Whether runs with equal echo keys share one echo stage.
    pub share_echoes: bool,
}

/// Checks a request before anything is computed: every combination's scene is loaded and
/// validated (a bad key or value fails here, exit 2, with the existing did-you-mean message),
/// the strategies are checked against the scene, and the largest run is checked for memory.
pub fn prepare(req: &Request) -> Result<Prepared, SweepError> {
    if req.seeds == 0 {
        return Err(input("--seeds", "0 runs nothing: use 1 or more"));
    }
    let vary: Vec<Vary> = req
        .vary
        .iter()
        .map(|s| Vary::parse(s))
        .collect::<Result<_, _>>()?;
    for (i, v) in vary.iter().enumerate() {
        if vary[..i].iter().any(|w| w.key == v.key) {
            return Err(input(
                "--vary",
                format!(
                    "{} is varied twice: give all its values in one --vary",
                    v.key
                ),
            ));
        }
        if req
            .set
            .iter()
            .any(|s| s.split_once('=').is_some_and(|(k, _)| k.trim() == v.key))
        {
            return Err(input(
                "--vary",
                format!("{} is also given by --set: drop one of them", v.key),
            ));
        }
    }
    let shard = req.shard.as_deref().map(Shard::parse).transpose()?;
    let base = scene::load(&req.scene, &req.set)?;
    if req.nav_only && base.nav.is_none() {
        return Err(input(
            "SCENE",
            format!(
                "'{}' has no navigation sensors, so --nav-only has nothing to sweep: add [imu], \
                 [geostar] and [altimeter], or use the paper scene",
                req.scene
            ),
        ));
    }
    let mut plan = Plan {
        scene: req.scene.clone(),
        scene_seed: base.seed,
        set: req.set.clone(),
        vary,
        seeds: req.seeds,
        strategies: Vec::new(),
        nav_only: req.nav_only,
        independent_seeds: req.independent_seeds,
    };
    if plan.total_runs().is_none() {
        return Err(input(
            "--seeds",
            format!(
                "{} seeds × {} combinations overflows the run count: give fewer seeds or \
                 values",
                req.seeds,
                plan.combinations()
            ),
        ));
    }
    let combos = plan.combinations();
    let mut run_peak_bytes: f64 = 0.0;
    let mut rows_per_run = 0usize;
    for c in 0..combos {
        let values = plan.values_of(c);
        let set = plan.overrides(&values);
        let sc = scene::load(&req.scene, &set).map_err(|e| plan.vary_error(e))?;
        let listed = req
            .strategies
            .clone()
            .unwrap_or_else(|| sc.strategies.clone());
        scene::validate::validate_strategies(
            &listed,
            sc.nav.is_some(),
            &sc.processing,
            &sc.radar,
            if req.strategies.is_some() {
                "--strategies"
            } else {
                "strategies"
            },
        )?;
        let strategies = if req.nav_only {
            navigation_strategies(&listed)?
        } else {
            scene::validate::require_targets(&sc)?;
            scene::validate::with_focusers(listed, &sc.processing.focusers)
        };
        if c == 0 {
            plan.strategies = strategies.clone();
        } else if plan.strategies != strategies {
            return Err(input(
                "--vary",
                format!(
                    "combination {} changes the strategy list to {}: vary strategies by running \
                     one sweep per list, or fix them with --strategies",
                    values.join(", "),
                    strategies.join(",")
                ),
            ));
        }
        let estimate = if req.nav_only {
            scene::memory::estimate_nav(&sc)
        } else {
            scene::memory::estimate_run(&sc, &strategies)
        };
        scene::memory::check(&estimate, req.memory_limit_bytes, &req.memory_limit_source)
            .map_err(|e| plan.vary_error(e))?;
        run_peak_bytes = run_peak_bytes.max(estimate.peak_bytes);
        let targets = if req.nav_only { 1 } else { sc.targets.len() };
        rows_per_run = rows_per_run.max(strategies.len().saturating_mul(targets));
    }
    if req.share_echoes && !req.nav_only {
        run_peak_bytes += super::run::MEMO_LIMIT_BYTES as f64;
    }
    let rows_bytes = rows_bytes(&plan, shard, rows_per_run)?;
    let threads = rayon::current_num_threads().max(1);
    let free_bytes = req.memory_limit_bytes - rows_bytes;
    if free_bytes < run_peak_bytes {
        return Err(input(
            "--seeds",
            format!(
                "the sweep's rows alone need about {:.2} GB ({} runs × {rows_per_run} rows), \
                 and one run {:.2} GB more, above the limit {:.2} GB ({}): give fewer --seeds or \
                 --vary values, split it with --shard I/N, or raise --max-memory-gb",
                rows_bytes / 1e9,
                shard_runs(&plan, shard),
                run_peak_bytes / 1e9,
                req.memory_limit_bytes / 1e9,
                req.memory_limit_source
            ),
        ));
    }
    scene::memory::reserve(rows_bytes + run_peak_bytes).map_err(SweepError::from)?;
    let by_memory = (free_bytes / run_peak_bytes.max(1.0)).floor() as usize;
    Ok(Prepared {
        plan,
        shard,
        concurrency: by_memory.clamp(1, threads),
        run_peak_bytes,
        share_echoes: req.share_echoes,
    })
}

/// The navigation strategies behind a strategy list (`imu+pga/bp` → `imu`), each once.
fn navigation_strategies(list: &[String]) -> Result<Vec<String>, SweepError> {
    let mut out: Vec<String> = Vec::new();
    for s in list {
        let spec: Strategy = s.parse().map_err(|e| input("--strategies", e))?;
        let name = spec.navigation.to_string();
        if !out.contains(&name) {
            out.push(name);
        }
    }
    Ok(out)
}

/// Runs of the grid in `shard` (all of them without one).
fn shard_runs(plan: &Plan, shard: Option<Shard>) -> usize {
    let total = plan.total_runs().unwrap_or(usize::MAX);
    shard.map_or(total, |s| {
        if plan.seeds >= s.count {
            // By seed index ([`Shard::contains`]): whole seeds, every combination of each.
            plan.seeds
                .div_ceil(s.count)
                .saturating_mul(plan.combinations())
        } else {
            total.div_ceil(s.count)
        }
    })
}

/// Bytes of one row of `sweep.csv` as the sweep holds it until the end: the struct, its
/// metrics, its strings (a reason is at most a few hundred bytes) and the varied values.
fn row_bytes(plan: &Plan) -> f64 {
    let values: usize = plan
        .vary
        .iter()
        .map(|v| v.values.iter().map(String::len).max().unwrap_or(0) + 24)
        .sum();
    let metrics = super::metric_names(plan.nav_only).len() * std::mem::size_of::<Option<f64>>();
    (std::mem::size_of::<super::Row>() + metrics + values + 512) as f64
}

/// What the sweep holds besides its runs in flight: every row of its shard (kept until the
/// files are written) and their text in `sweep.csv`, counted twice to be an upper bound.
fn rows_bytes(plan: &Plan, shard: Option<Shard>, rows_per_run: usize) -> Result<f64, SweepError> {
    let runs = shard_runs(plan, shard) as f64;
    let bytes = runs * rows_per_run.max(1) as f64 * row_bytes(plan) * 2.0;
    if bytes.is_finite() {
        Ok(bytes)
    } else {
        Err(input(
            "--seeds",
            "the sweep's size overflows: give fewer seeds",
        ))
    }
}
