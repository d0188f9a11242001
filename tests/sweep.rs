//! `sarmoco sweep` and `sarmoco merge` through the binary: shards merge to the whole, any row
//! reproduces with `sarmoco run`, GEOSTAR noise scales the fused navigation error as the
//! least-squares theory says, and a small imaging sweep plots one line per strategy.

use sarmoco::fusion::{gm_residual_variance, ls_theory_rms_m};
use sarmoco::numerics::sampling::{pulse_times_s, sample_times_s};
use sarmoco::scene;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sarmoco(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sarmoco"))
        .args(args)
        .output()
        .expect("the binary starts")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sarmoco-sweep-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what} failed ({:?}): {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The paper scene shrunk for imaging tests: 8 s of flight, a 100 m swath, one target at
/// 10 km slant range mid-flight, 8× chip upsampling. Same sensors as the paper.
const SMALL: [&str; 5] = [
    "platform.duration_s=8",
    "swath.near_range_m=9950",
    "swath.far_range_m=10050",
    "processing.upsample=8",
    "targets=[{name = \"mid\", position_m = [600.0, 8660.254, 0.0]}]",
];
const IMAGING_STRATEGIES: &str = "imu,imu+geostar,truth";

fn small_sweep_args<'a>(out: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
    let mut a = vec!["sweep", "paper"];
    for s in SMALL {
        a.extend(["--set", s]);
    }
    a.extend([
        "--vary",
        "geostar.variance_m2=1,100",
        "--seeds",
        "3",
        "--strategies",
        IMAGING_STRATEGIES,
        "--out",
        out,
        "--quiet",
    ]);
    a.extend(extra);
    a
}

/// A parsed `sweep.csv`: header and records, read by the csv crate with its defaults.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn read_csv(path: &Path) -> Csv {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    Csv { header, rows }
}

impl Csv {
    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("sweep.csv has no column {name}: {:?}", self.header))
    }
    fn f64(&self, row: &[String], name: &str) -> Option<f64> {
        let s = &row[self.col(name)];
        (!s.is_empty()).then(|| s.parse().unwrap())
    }
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Runs the small imaging sweep once (unsharded) for the tests that read it.
fn imaging_sweep() -> &'static PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let out = temp_dir("imaging");
        let o = sarmoco(&small_sweep_args(out.to_str().unwrap(), &[]));
        ok(&o, "the imaging sweep");
        out
    })
}

#[test]
fn three_shards_merged_equal_the_unsharded_sweep_row_for_row() {
    let whole = imaging_sweep();
    let mut dirs = Vec::new();
    for i in 1..=3 {
        let d = temp_dir(&format!("shard{i}"));
        let shard = format!("{i}/3");
        let o = sarmoco(&small_sweep_args(
            d.to_str().unwrap(),
            &["--shard", &shard, "--no-images"],
        ));
        ok(&o, &format!("shard {shard}"));
        dirs.push(d);
    }
    // Each shard holds a third of the 6 runs, none twice.
    let shard_rows: Vec<usize> = dirs
        .iter()
        .map(|d| read_csv(&d.join("sweep.csv")).rows.len())
        .collect();
    let whole_csv = read_csv(&whole.join("sweep.csv"));
    assert_eq!(
        shard_rows.iter().sum::<usize>(),
        whole_csv.rows.len(),
        "shard rows {shard_rows:?} do not add up to the unsharded {}",
        whole_csv.rows.len()
    );
    assert!(
        shard_rows.iter().all(|&n| n > 0),
        "an empty shard: {shard_rows:?}"
    );

    let merged = temp_dir("merged");
    let mut args = vec!["merge"];
    // Out of order on purpose: the merge sorts into the canonical order.
    for d in dirs.iter().rev() {
        args.push(d.to_str().unwrap());
    }
    args.extend(["--out", merged.to_str().unwrap(), "--quiet"]);
    ok(&sarmoco(&args), "merge");

    let a = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    let b = std::fs::read_to_string(merged.join("sweep.csv")).unwrap();
    for (i, (x, y)) in a.lines().zip(b.lines()).enumerate() {
        assert_eq!(x, y, "sweep.csv line {} differs", i + 1);
    }
    assert_eq!(a.lines().count(), b.lines().count(), "row counts differ");
    for f in ["summary.json", "summary.md"] {
        let x = std::fs::read_to_string(whole.join(f)).unwrap();
        let y = std::fs::read_to_string(merged.join(f)).unwrap();
        assert!(
            x == y,
            "{f} of the merge differs from the unsharded sweep's"
        );
    }

    // A cancelled shard leaves its directory empty (or holding only a killed writer's hidden
    // temporaries): the merge of the rest warns, names it, and counts its runs as missing.
    let cancelled = temp_dir("cancelled");
    std::fs::create_dir_all(&cancelled).unwrap();
    std::fs::write(cancelled.join(".sweep.csv.partial-4000000"), "half a row").unwrap();
    std::fs::create_dir_all(cancelled.join(".sarmoco-staging-4000000")).unwrap();
    std::fs::write(cancelled.join(".sarmoco.lock"), "4000000").unwrap();
    let partial = temp_dir("partial");
    let o = sarmoco(&[
        "merge",
        dirs[0].to_str().unwrap(),
        cancelled.to_str().unwrap(),
        dirs[2].to_str().unwrap(),
        "--out",
        partial.to_str().unwrap(),
    ]);
    ok(&o, "merge with a cancelled shard");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(cancelled.to_str().unwrap()) && err.contains("no finished shard"),
        "the cancelled shard was not named: {err}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(partial.join("summary.json")).unwrap())
            .unwrap();
    let missing = summary["missing_runs"].as_u64().expect("missing_runs");
    let shard2 = read_csv(&dirs[1].join("sweep.csv"));
    let (seed, v) = (shard2.col("seed"), shard2.col("geostar.variance_m2"));
    let shard2_runs = shard2
        .rows
        .iter()
        .map(|r| (r[seed].clone(), r[v].clone()))
        .collect::<std::collections::BTreeSet<_>>()
        .len() as u64;
    assert_eq!(
        missing, shard2_runs,
        "missing_runs {missing} is not the cancelled shard's {shard2_runs} runs"
    );
    // A directory that holds anything else is not taken for a cancelled shard.
    let stray = temp_dir("stray");
    std::fs::create_dir_all(&stray).unwrap();
    std::fs::write(stray.join("notes.txt"), "not a shard").unwrap();
    let o = sarmoco(&[
        "merge",
        dirs[0].to_str().unwrap(),
        stray.to_str().unwrap(),
        "--out",
        partial.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "a stray directory was merged");

    // A shard given twice is refused, naming the file.
    let o = sarmoco(&[
        "merge",
        dirs[0].to_str().unwrap(),
        dirs[0].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "a repeated shard was accepted");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("sweep.csv") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn a_row_reproduces_with_run_and_its_recorded_seed() {
    let dir = imaging_sweep();
    let csv = read_csv(&dir.join("sweep.csv"));
    // The last imu+geostar row whose target was measured (random navigation, so the rerun
    // must redraw the same sensor noise).
    let row = csv
        .rows
        .iter()
        .rev()
        .find(|r| r[csv.col("strategy")] == "imu+geostar" && csv.f64(r, "irw_azimuth_m").is_some())
        .expect("a measured imu+geostar row");
    let seed = &row[csv.col("seed")];
    let variance = &row[csv.col("geostar.variance_m2")];
    let out = temp_dir("rerun");
    let mut args = vec!["run", "paper"];
    for s in SMALL {
        args.extend(["--set", s]);
    }
    let set_v = format!("geostar.variance_m2={variance}");
    let set_seed = format!("seed={seed}");
    args.extend(["--set", &set_v, "--set", &set_seed]);
    args.extend([
        "--strategies",
        IMAGING_STRATEGIES,
        "--no-images",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    ok(&sarmoco(&args), "the rerun");
    let report = json(&out.join("report.json"));
    assert_eq!(report["scene"]["seed"].to_string(), *seed);
    let s = report["strategies"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"] == "imu+geostar")
        .unwrap();
    let target = &s["targets"][0];
    assert_eq!(target["name"], row[csv.col("target")].as_str());
    assert_eq!(target["status"], row[csv.col("status")].as_str());
    // Both sides print the shortest round-trip decimal and serde_json parses it correctly
    // rounded (its `float_roundtrip` feature), so the numbers must be identical, bit for bit.
    let same = |a: Option<f64>, b: Option<f64>, what: &str| match (a, b) {
        (None, None) => {}
        (Some(x), Some(y)) => assert!(
            x.to_bits() == y.to_bits(),
            "{what}: sweep.csv {x:?}, run {y:?}"
        ),
        _ => panic!("{what}: sweep.csv {a:?}, run {b:?}"),
    };
    let mut compared = 0;
    for m in sarmoco::sweep::TARGET_METRICS {
        same(csv.f64(row, m), target[m].as_f64(), m);
        compared += 1;
    }
    for m in sarmoco::sweep::IMAGE_METRICS {
        same(csv.f64(row, m), s[m].as_f64(), m);
    }
    for (m, axis) in sarmoco::sweep::NAV_METRICS
        .iter()
        .zip(["x", "y", "z", "los"])
    {
        same(csv.f64(row, m), s["nav_rms_error_m"][axis].as_f64(), m);
    }
    // The predictions, flattened (`predicted_moco_residual_rad.rms` → `…_rms_rad`).
    for m in sarmoco::sweep::PREDICTED_METRICS {
        let want = match m.strip_prefix("predicted_moco_residual_") {
            Some(part) => {
                target["predicted_moco_residual_rad"][part.trim_end_matches("_rad")].as_f64()
            }
            None => target[m].as_f64(),
        };
        assert!(
            want.is_some(),
            "report.json has no {m} for a measured target"
        );
        same(csv.f64(row, m), want, m);
    }
    assert!(
        csv.f64(row, "irw_azimuth_m").is_some(),
        "the row measured nothing"
    );
    // Every target metric of the report is a column, the calibrated peak loss among them.
    assert_eq!(compared, sarmoco::sweep::TARGET_METRICS.len());
    assert!(sarmoco::sweep::TARGET_METRICS.contains(&"peak_loss_db"));
}

#[test]
fn imaging_sweep_summarises_and_plots_one_line_per_strategy() {
    let dir = imaging_sweep();
    let summary = json(&dir.join("summary.json"));
    let strategies: Vec<&str> = IMAGING_STRATEGIES.split(',').collect();
    assert_eq!(summary["strategies"], serde_json::json!(strategies));
    assert_eq!(summary["missing_runs"], 0);
    let groups = summary["groups"].as_array().unwrap();
    // One group per strategy and combination, each over the 3 seeds.
    assert_eq!(groups.len(), 2 * strategies.len());
    for g in groups {
        assert_eq!(g["runs"], 3, "{g}");
        let f = g["focused_fraction"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&f));
        let irw = &g["metrics"]["irw_azimuth_m"];
        // Mean inside its own CI (which needs two seeds with a value).
        if let (Some(m), Some(lo), Some(hi)) = (
            irw["mean"].as_f64(),
            irw["ci95_low"].as_f64(),
            irw["ci95_high"].as_f64(),
        ) {
            assert!(lo <= m && m <= hi, "{irw}");
            assert!(irw["n"].as_u64().unwrap() >= 2, "{irw}");
        }
    }
    // truth focuses the target on every seed, at theory's IRW; its navigation error is 0.
    let small: Vec<String> = SMALL.iter().map(|s| s.to_string()).collect();
    let theory = sarmoco::pipeline::theory(&scene::load("paper", &small).unwrap()).unwrap();
    for g in groups.iter().filter(|g| g["strategy"] == "truth") {
        assert_eq!(g["focused_fraction"], 1.0, "{g}");
        // The truth track focuses to theory: measured +0.12 % on the 8× chip; 0.5 % bound.
        let irw = g["metrics"]["irw_azimuth_m"]["mean"].as_f64().unwrap();
        println!(
            "truth, combination {}: azimuth IRW {irw:.5} m on an 8× chip, theory {:.5} m ({:+.3} %)",
            g["combination"],
            theory.irw_azimuth_m,
            100.0 * (irw / theory.irw_azimuth_m - 1.0)
        );
        assert!(
            (irw - theory.irw_azimuth_m).abs() < 0.005 * theory.irw_azimuth_m,
            "truth azimuth IRW {irw:.5} m, theory {:.5} m ± 0.5 %",
            theory.irw_azimuth_m
        );
        assert_eq!(g["metrics"]["nav_rms_error_y_m"]["mean"], 0.0);
    }
    // The figures exist, are PNGs of the panel size, and the legend has one entry per
    // strategy: each strategy colour is present in the picture.
    for m in [
        "irw_azimuth_m",
        "pslr_azimuth_db",
        "peak_offset_azimuth_m",
        "peak_loss_db",
        "nav_rms_error_y_m",
        "nav_rms_error_los_m",
    ] {
        let path = dir.join(format!("sweep_{m}.png"));
        let img = image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .to_rgb8();
        assert_eq!(img.dimensions(), (1000, 760), "{m}");
        let palette = [[31u8, 119, 180], [255, 127, 14], [44, 160, 44]];
        for (c, s) in palette.iter().zip(&strategies) {
            let n = img.pixels().filter(|p| p.0 == *c).count();
            assert!(
                n > 50,
                "{m}: strategy {s}'s colour {c:?} has only {n} pixels"
            );
        }
        // The IRW and peak-loss figures add one `S (predicted)` line per strategy, in the
        // next three colours; no other figure has a fourth series.
        let more = [
            [214u8, 39, 40],
            [148, 103, 189],
            [140, 86, 75],
            [227, 119, 194],
        ];
        let lines = if sarmoco::sweep::figures::predicted_of(m).is_some() {
            3
        } else {
            0
        };
        for (k, c) in more.iter().enumerate() {
            let n = img.pixels().filter(|p| p.0 == *c).count();
            if k < lines {
                assert!(n > 0, "{m}: predicted line {k}'s colour {c:?} is missing");
            } else {
                assert_eq!(
                    n, 0,
                    "{m}: a series colour {c:?} too many appears ({n} pixels)"
                );
            }
        }
    }
}

/// GEOSTAR noise sweep, navigation only, common random numbers across the variances.
///
/// The fused cross-track error at pulse `t` is the LS fit's error to the GEOSTAR noise plus
/// the part of the IMU's Gauss-Markov error the quadratic cannot absorb (the polynomial
/// drift it absorbs exactly). With the same seed the GEOSTAR draws are the same standard
/// normals scaled by `√v`, so per seed `MS(v) = v·A + 2√v·B + C`. Theory, independent of the
/// sweep: `E[A] = L²`, the LS leverage (`fusion::ls_theory_rms_m` at unit variance);
/// `E[B] = 0` (the GEOSTAR noise is independent of the IMU's); `E[C] = G`, the exact variance
/// of the IMU's stationary Gauss-Markov error minus its own LS projection, averaged over the
/// pulses (`fusion::gm_residual_variance`). So `E[MS(v)] = v L² + G`, and the RMS grows like
/// `√v` only once `v L² ≫ G`. Checked, each within 4 standard errors of the seed-to-seed
/// scatter (seeds are independent):
/// 1. `MS(1)`, `MS(10)` and `MS(100)` each against `v L² + G`;
/// 2. slope: `(MS(100) − MS(1))/99` per seed against `L²`;
/// 3. intercept: `MS(1) − slope` per seed against `G`;
/// 4. affinity: `MS(10) − MS(1) − 9·slope` per seed has mean 0 (a pure function of `B`);
/// 5. `imu` does not change at all: its rows are identical across the three variances.
#[test]
fn geostar_noise_sweep_scales_fused_error_as_ls_theory_and_leaves_imu_alone() {
    const N: usize = 400;
    let out = temp_dir("geostar");
    let n = N.to_string();
    let o = sarmoco(&[
        "sweep",
        "paper",
        "--vary",
        "geostar.variance_m2=1,10,100",
        "--nav-only",
        "--seeds",
        &n,
        "--strategies",
        "imu,imu+geostar",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--no-images",
    ]);
    ok(&o, "the GEOSTAR sweep");
    let csv = read_csv(&out.join("sweep.csv"));
    assert_eq!(csv.rows.len(), 3 * N * 2, "rows are run × strategy");
    let series = |strategy: &str, v: &str, col: &str| -> Vec<f64> {
        csv.rows
            .iter()
            .filter(|r| {
                r[csv.col("strategy")] == strategy && r[csv.col("geostar.variance_m2")] == v
            })
            .map(|r| csv.f64(r, col).unwrap())
            .collect()
    };
    // 5. IMU draws come from their own streams: identical, bit for bit.
    for col in sarmoco::sweep::NAV_METRICS {
        let base = series("imu", "1", col);
        for v in ["10", "100"] {
            assert_eq!(
                series("imu", v, col),
                base,
                "imu {col} changed at variance {v}"
            );
        }
    }
    let ms = |v: &str| -> Vec<f64> {
        series("imu+geostar", v, "nav_rms_error_y_m")
            .iter()
            .map(|r| r * r)
            .collect()
    };
    let (ms1, ms10, ms100) = (ms("1"), ms("10"), ms("100"));
    let mean_se = |x: &[f64]| {
        let n = x.len() as f64;
        let m = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
        (m, (var / n).sqrt())
    };

    let sc = scene::load("paper", &[]).unwrap();
    let grid = sc.data_grid();
    let pulses = pulse_times_s(grid.n_az, grid.prf_hz);
    let nav = sc.nav.as_ref().unwrap();
    let epochs = sample_times_s(sc.platform.duration_s, nav.geostar.rate_hz);
    let l2 = ls_theory_rms_m(&epochs, sc.fusion_degree, 1.0, &pulses).powi(2);
    let residual = gm_residual_variance(
        nav.imu.random_kind,
        nav.imu.random_std_m,
        nav.imu.random_correlation_s,
        &epochs,
        sc.fusion_degree,
        &pulses,
    )
    .expect("an identifiable fit");
    let g = residual.iter().sum::<f64>() / residual.len() as f64;
    println!(
        "imu+geostar cross-track over {N} seeds; theory MS(v) = v L² + G with L² = {l2:.5} \
         m²/m² (LS leverage) and G = {g:.6} m² (the {} error of {} m, {} s, minus its \
         degree-{} LS projection)",
        nav.imu.random_kind, nav.imu.random_std_m, nav.imu.random_correlation_s, sc.fusion_degree
    );

    // 1. The mean square at each variance against theory.
    for (v, m) in [(1.0, &ms1), (10.0, &ms10), (100.0, &ms100)] {
        let (m_ms, se_ms) = mean_se(m);
        let theory = v * l2 + g;
        let rms = m_ms.sqrt();
        println!(
            "  variance {v:>5} m²: MS {m_ms:.6} ± {se_ms:.6} m², theory {theory:.6} m² \
             ({:+.2} SE); RMS {rms:.4} m, theory {:.4} m; RMS/√v = {:.4}",
            (m_ms - theory) / se_ms,
            theory.sqrt(),
            rms / v.sqrt()
        );
        assert!(
            (m_ms - theory).abs() < 4.0 * se_ms,
            "variance {v} m²: fused cross-track MS {m_ms:.6} m², theory v L² + G = \
             {theory:.6} m² (4 SE = {:.6} m²)",
            4.0 * se_ms
        );
    }

    // 2.–4. Slope, intercept and affinity, per seed.
    let slope: Vec<f64> = ms100
        .iter()
        .zip(&ms1)
        .map(|(a, b)| (a - b) / 99.0)
        .collect();
    let (slope_m, slope_se) = mean_se(&slope);
    let intercept: Vec<f64> = (0..N).map(|i| ms1[i] - slope[i]).collect();
    let (g_m, g_se) = mean_se(&intercept);
    let affine: Vec<f64> = (0..N).map(|i| ms10[i] - ms1[i] - 9.0 * slope[i]).collect();
    let (aff_m, aff_se) = mean_se(&affine);
    println!(
        "  slope {slope_m:.5} ± {slope_se:.5} m²/m² (theory L² {l2:.5}); intercept \
         {g_m:.6} ± {g_se:.6} m² (theory G {g:.6}); affinity residual {aff_m:.6} ± \
         {aff_se:.6} m² (theory 0)"
    );
    assert!(
        (slope_m - l2).abs() < 4.0 * slope_se,
        "MS slope {slope_m:.5} m² per m² of GEOSTAR variance, LS theory {l2:.5} (4 SE = {:.5})",
        4.0 * slope_se
    );
    assert!(
        (g_m - g).abs() < 4.0 * g_se,
        "MS intercept {g_m:.6} m², theory G {g:.6} m² (4 SE = {:.6})",
        4.0 * g_se
    );
    assert!(
        aff_m.abs() < 4.0 * aff_se,
        "MS(10) − MS(1) − 9·slope = {aff_m:.6} m², not 0 within 4 SE = {:.6}",
        4.0 * aff_se
    );
}

#[test]
fn bad_sweep_input_is_one_line_and_exit_2() {
    let out = temp_dir("bad");
    let o = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec![
                "sweep",
                "paper",
                "--vary",
                "geostar.varianc_m2=1,10",
                "--nav-only",
                "--out",
                o,
            ],
            "did you mean geostar.variance_m2",
        ),
        (
            vec![
                "sweep",
                "paper",
                "--vary",
                "geostar.variance_m2=1,10",
                "--shard",
                "4/3",
                "--out",
                o,
            ],
            "--shard",
        ),
        (
            vec![
                "sweep",
                "paper",
                "--vary",
                "geostar.variance_m2",
                "--out",
                o,
            ],
            "--vary",
        ),
        (
            vec![
                "sweep",
                "paper",
                "--vary",
                "geostar.variance_m2=1,-5",
                "--nav-only",
                "--out",
                o,
            ],
            "geostar.variance_m2",
        ),
        (
            vec!["sweep", "paper", "--seeds", "0", "--out", o],
            "--seeds",
        ),
        (vec!["merge", o, "--out", o], "sweep.json"),
    ] {
        let r = sarmoco(&args);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: '{err}' lacks '{needle}'");
    }
}
