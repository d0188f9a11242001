//! Bad input, failures and clear errors (issue 7): every case exits 2 with one line on stderr
//! that names the key; no input panics; a killed run leaves nothing half-written.

use proptest::prelude::*;
use sarmoco::scene::{self, SceneError};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

mod support {
    pub mod fuzz_input;
}

const IDEAL: &str = include_str!("../scenes/ideal.toml");
const PAPER: &str = include_str!("../scenes/paper.toml");
const BENCH: &str = include_str!("../scenes/bench.toml");

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sarmoco-errors-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn sarmoco_in(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sarmoco"))
        .args(args)
        .current_dir(dir)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("the binary starts")
}

/// Runs `sarmoco ARGS --out <tmp>` and asserts exit 2, one line on stderr, naming every
/// `needle`; returns the line.
fn input_error(name: &str, args: &[&str], needles: &[&str]) -> String {
    let dir = temp_dir(name);
    let out = dir.join("out");
    let mut all: Vec<&str> = args.to_vec();
    all.extend(["--out", out.to_str().unwrap()]);
    let o = sarmoco_in(&dir, &all);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{args:?}: stderr {err}");
    assert_eq!(
        err.trim().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    for n in needles {
        assert!(
            err.contains(n),
            "{args:?}: the message does not name {n:?}: {err}"
        );
    }
    assert!(
        !out.join("report.json").exists(),
        "{args:?} left report.json"
    );
    let _ = std::fs::remove_dir_all(&dir);
    err.trim().to_string()
}

/// Writes `text` as a scene file and expects an input error naming `needles`.
fn file_error(name: &str, text: &str, needles: &[&str]) -> String {
    let path =
        std::env::temp_dir().join(format!("sarmoco-errors-{name}-{}.toml", std::process::id()));
    std::fs::write(&path, text).unwrap();
    let line = input_error(name, &["run", path.to_str().unwrap()], needles);
    let _ = std::fs::remove_file(&path);
    line
}

/// `text` with the line that starts with `key =` replaced (or removed, for `None`).
fn edit(text: &str, key: &str, value: Option<&str>) -> String {
    let mut done = false;
    let out: Vec<String> = text
        .lines()
        .filter_map(|l| {
            let is_key =
                !done && l.split('=').next().map(str::trim) == Some(key) && l.contains('=');
            if !is_key {
                return Some(l.to_string());
            }
            done = true;
            value.map(|v| format!("{key} = {v}"))
        })
        .collect();
    assert!(done, "{key} is not in the scene");
    out.join("\n")
}

fn lib_error(text: &str, overrides: &[&str]) -> SceneError {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match scene::from_str(text, &o) {
        Ok(_) => panic!("{overrides:?} was accepted"),
        Err(e) => e,
    }
}

// ---- Keys ----------------------------------------------------------------------------

#[test]
fn unknown_key_from_set_suggests_the_close_one() {
    input_error(
        "unknown-set",
        &["run", "ideal", "--set", "radar.prf_hzz=700"],
        &["radar.prf_hzz", "did you mean radar.prf_hz?", "from --set"],
    );
}

#[test]
fn unknown_key_in_a_file_suggests_the_close_one() {
    let text = IDEAL.replace("duration_s = 8.0", "duraton_s = 8.0");
    file_error(
        "unknown-file",
        &text,
        &["platform.duraton_s", "did you mean platform.duration_s?"],
    );
    let text = IDEAL.replace("[processing]", "[procesing]");
    file_error(
        "unknown-section",
        &text,
        &["procesing", "did you mean processing?"],
    );
}

#[test]
fn unknown_key_without_a_close_one_lists_the_keys() {
    let line = input_error(
        "unknown-far",
        &["run", "ideal", "--set", "radar.colour=7"],
        &["radar.colour", "unknown key", "prf_hz", "carrier_hz"],
    );
    assert!(!line.contains("did you mean"), "{line}");
}

#[test]
fn missing_required_key_is_named() {
    file_error(
        "missing",
        &edit(IDEAL, "prf_hz", None),
        &["radar.prf_hz", "required and missing"],
    );
    let no_swath: String = IDEAL.replace(
        "[swath]\nnear_range_m = 9800.0\nfar_range_m = 10200.0\n",
        "",
    );
    file_error(
        "missing-table",
        &no_swath,
        &["swath", "required and missing"],
    );
}

#[test]
fn wrong_type_in_a_file_is_named() {
    file_error(
        "type-file",
        &edit(IDEAL, "prf_hz", Some("\"fast\"")),
        &["radar.prf_hz", "wrong type", "expected f64"],
    );
    file_error(
        "type-int",
        &edit(IDEAL, "upsample", Some("16.5")),
        &["processing.upsample", "wrong type"],
    );
}

#[test]
fn wrong_type_from_set_is_named_and_marked() {
    input_error(
        "type-set",
        &["run", "ideal", "--set", "targets.0.amplitude=loud"],
        &[
            "targets[0].amplitude",
            "wrong type",
            "from --set targets.0.amplitude=loud",
        ],
    );
}

// ---- Numbers ---------------------------------------------------------------------------

#[test]
fn nan_in_a_file_is_named() {
    file_error(
        "nan-file",
        &edit(IDEAL, "prf_hz", Some("nan")),
        &["radar.prf_hz", "NaN", "finite"],
    );
}

#[test]
fn infinity_in_a_file_is_named() {
    file_error(
        "inf-file",
        &edit(IDEAL, "speed_mps", Some("inf")),
        &["platform.speed_mps", "inf", "finite"],
    );
    file_error(
        "ninf-file",
        &edit(IDEAL, "far_range_m", Some("-inf")),
        &["swath.far_range_m", "finite"],
    );
}

#[test]
fn nan_from_set_is_named_and_marked() {
    input_error(
        "nan-set",
        &["run", "ideal", "--set", "radar.prf_hz=nan"],
        &["radar.prf_hz", "NaN", "from --set radar.prf_hz=nan"],
    );
}

#[test]
fn non_positive_rate_length_speed_bandwidth_duration_exits_2() {
    input_error(
        "zero-bw",
        &["run", "ideal", "--set", "radar.bandwidth_hz=0"],
        &["radar.bandwidth_hz", "greater than zero"],
    );
    input_error(
        "neg-speed",
        &["run", "ideal", "--set", "platform.speed_mps=-150"],
        &["platform.speed_mps", "greater than zero"],
    );
}

/// Every numeric key, as `--set` path, with a value that is valid in its scene.
const POSITIVE_KEYS: &[&str] = &[
    "radar.carrier_hz",
    "radar.bandwidth_hz",
    "radar.sample_rate_hz",
    "radar.pulse_len_s",
    "radar.prf_hz",
    "radar.antenna_length_m",
    "platform.speed_mps",
    "platform.altitude_m",
    "platform.duration_s",
    "swath.near_range_m",
    "swath.far_range_m",
    "processing.search_azimuth_m",
    "processing.search_range_m",
    "processing.upsample",
    "processing.chip_size",
    "processing.rcmc_taps",
    "imu.rate_hz",
    "imu.random_correlation_s",
    "geostar.rate_hz",
    "altimeter.rate_hz",
    "motion.turbulence_correlation_s",
];
const NON_NEGATIVE_KEYS: &[&str] = &[
    "imu.random_std_m",
    "geostar.variance_m2",
    "altimeter.std_m",
    "motion.cross_track.0.frequency_hz",
    "motion.turbulence_std_m.1",
    "targets.0.amplitude",
];
const FINITE_KEYS: &[&str] = &[
    "noise.snr_db",
    "motion.cross_track.0.amplitude_m",
    "motion.cross_track.0.phase_rad",
    "imu.systematic_cross_track_m.1",
    "targets.0.position_m.0",
    "targets.0.position_m.1",
    "targets.0.position_m.2",
];

/// The paper scene with turbulence and noise, so that every numeric key exists.
fn full_paper() -> String {
    PAPER.replace(
        "[imu]",
        "turbulence_std_m = [0.0, 0.1, 0.0]\nturbulence_correlation_s = 1.0\n\n[noise]\nsnr_db = 10.0\n\n[imu]",
    )
}

#[test]
fn every_numeric_key_refuses_nan_infinity_and_out_of_range_values() {
    let text = full_paper();
    scene::from_str(&text, &[]).expect("the full paper scene is valid");
    let is_int = |k: &str| k.starts_with("processing.") && !k.ends_with("_m");
    let mut checked = 0;
    let all = POSITIVE_KEYS
        .iter()
        .chain(NON_NEGATIVE_KEYS)
        .chain(FINITE_KEYS);
    for key in all {
        let bad: Vec<&str> = if is_int(key) {
            vec!["0", "-1", "nan"]
        } else if POSITIVE_KEYS.contains(key) {
            vec!["nan", "inf", "-inf", "0", "-1"]
        } else if NON_NEGATIVE_KEYS.contains(key) {
            vec!["nan", "inf", "-1"]
        } else {
            vec!["nan", "inf", "-inf"]
        };
        for v in bad {
            let set = format!("{key}={v}");
            let e = lib_error(&text, &[&set]);
            let dotted = e.key.replace('[', ".").replace(']', "");
            // Keys named by the check that failed: the key itself, or for a value that breaks
            // a relation (e.g. a tiny carrier), the relation's key plus "from --set".
            assert!(
                dotted.starts_with(key) || e.message.contains("from --set"),
                "--set {set}: {e}"
            );
            assert!(
                e.message.contains(&set) || dotted.starts_with(key),
                "--set {set}: {e}"
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "only {checked} cases");
}

// ---- Sampling --------------------------------------------------------------------------

#[test]
fn sample_rate_below_bandwidth_exits_2() {
    input_error(
        "fs",
        &["run", "ideal", "--set", "radar.sample_rate_hz=100e6"],
        &["radar.sample_rate_hz", "radar.bandwidth_hz"],
    );
}

#[test]
fn prf_below_the_doppler_extent_exits_2_unless_aliasing_is_allowed() {
    input_error(
        "prf",
        &["run", "ideal", "--set", "radar.prf_hz=300"],
        &["radar.prf_hz", "4 v / La", "radar.allow_azimuth_aliasing"],
    );
    let ok = scene::from_str(
        IDEAL,
        &[
            "radar.prf_hz=450".to_string(),
            "radar.allow_azimuth_aliasing=true".to_string(),
        ],
    );
    assert!(ok.is_ok(), "{ok:?}");
}

// ---- Swath -----------------------------------------------------------------------------

#[test]
fn pulse_longer_than_the_swath_window_allows_exits_2() {
    input_error(
        "pulse",
        &["run", "ideal", "--set", "radar.pulse_len_s=9e-4"],
        &["radar.pulse_len_s", "pulse interval"],
    );
}

#[test]
fn near_range_not_below_far_range_exits_2() {
    input_error(
        "near-far",
        &["run", "ideal", "--set", "swath.near_range_m=10300"],
        &["swath.near_range_m", "swath.far_range_m"],
    );
}

#[test]
fn swath_below_the_altitude_exits_2() {
    input_error(
        "below-alt",
        &["run", "ideal", "--set", "platform.altitude_m=9900"],
        &["swath.near_range_m", "platform.altitude_m"],
    );
}

// ---- Targets ---------------------------------------------------------------------------

#[test]
fn target_outside_the_swath_names_the_target() {
    input_error(
        "tgt-swath",
        &[
            "run",
            "ideal",
            "--set",
            "targets.1.position_m=[600.0, 9500.0, 0.0]",
        ],
        &["targets[1].position_m", "'centre'", "outside the swath"],
    );
}

#[test]
fn target_outside_the_illuminated_span_names_the_target() {
    input_error(
        "tgt-span",
        &[
            "run",
            "ideal",
            "--set",
            "targets.2.position_m=[1190.0, 8833.035, 0.0]",
        ],
        &[
            "targets[2].position_m",
            "'far'",
            "not fully illuminated",
            "platform.duration_s",
        ],
    );
}

#[test]
fn empty_target_list_exits_2_for_run_but_not_for_nav() {
    let text: String = PAPER.split("[[targets]]").next().unwrap().to_string();
    file_error("no-targets", &text, &["targets", "[[targets]]"]);
    let path = std::env::temp_dir().join(format!("sarmoco-errors-nt-{}.toml", std::process::id()));
    std::fs::write(&path, &text).unwrap();
    let dir = temp_dir("no-targets-nav");
    let o = sarmoco_in(
        &dir,
        &[
            "nav",
            path.to_str().unwrap(),
            "--no-images",
            "--quiet",
            "--out",
            "out",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&path);
}

// ---- Sensors and fusion ----------------------------------------------------------------

#[test]
fn fusion_degree_beyond_the_geostar_epochs_exits_2() {
    input_error(
        "degree",
        &[
            "run",
            "paper",
            "--set",
            "fusion.degree=6",
            "--set",
            "geostar.rate_hz=0.1",
        ],
        &[
            "fusion.degree",
            "GEOSTAR epochs",
            "geostar.rate_hz",
            "from --set fusion.degree=6",
        ],
    );
}

#[test]
fn non_positive_sensor_rates_exit_2() {
    for key in ["imu.rate_hz", "geostar.rate_hz", "altimeter.rate_hz"] {
        input_error(
            &format!("rate-{key}"),
            &["run", "paper", "--set", &format!("{key}=0")],
            &[key, "greater than zero"],
        );
    }
}

#[test]
fn a_sensor_too_slow_to_measure_twice_exits_2() {
    input_error(
        "slow-imu",
        &["run", "paper", "--set", "imu.rate_hz=0.01"],
        &["imu.rate_hz", "at least twice"],
    );
}

// ---- Resources -------------------------------------------------------------------------

#[test]
fn memory_above_max_memory_gb_exits_2_before_computing() {
    let t = Instant::now();
    let line = input_error(
        "memory",
        &["run", "paper", "--max-memory-gb", "0.5"],
        &[
            "memory",
            "needs about 1.",
            "GB",
            "platform.duration_s",
            "radar.sample_rate_hz",
            "--max-memory-gb",
        ],
    );
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "took {:?}: {line}",
        t.elapsed()
    );
}

#[test]
fn memory_above_half_the_available_memory_exits_2() {
    input_error(
        "memory-default",
        &["run", "paper", "--set", "platform.duration_s=100000"],
        &["memory", "half the available memory", "platform.duration_s"],
    );
}

#[test]
fn max_memory_gb_must_be_positive() {
    for v in ["0", "-1", "nan"] {
        input_error(
            &format!("maxmem{v}"),
            &["run", "ideal", &format!("--max-memory-gb={v}")],
            &["--max-memory-gb"],
        );
    }
}

#[test]
fn the_memory_estimate_follows_the_measured_paper_run() {
    // /usr/bin/time -v sarmoco run paper --no-images: peak RSS 1 080 844 kB (1.107 GB).
    let s = scene::load("paper", &[]).unwrap();
    let m = scene::memory::estimate_run(&s, &s.strategies);
    let measured = 1_080_844.0 * 1024.0;
    let ratio = m.peak_bytes / measured;
    assert!(
        (0.8..1.25).contains(&ratio),
        "estimate {:.3} GB against the measured {:.3} GB",
        m.peak_bytes / 1e9,
        measured / 1e9
    );
    assert_eq!(m.raw_bytes, 18000.0 * 1440.0 * 8.0);
}

// ---- Command line ----------------------------------------------------------------------

#[test]
fn unknown_strategy_exits_2() {
    input_error(
        "strategy-cli",
        &["run", "ideal", "--strategies", "truth,magic"],
        &["--strategies", "'magic'"],
    );
    file_error(
        "strategy-file",
        &IDEAL.replace("seed = 1", "seed = 1\nstrategies = [\"trooth\"]"),
        &["strategies", "'trooth'"],
    );
}

#[test]
fn malformed_set_exits_2() {
    input_error(
        "set-no-eq",
        &["run", "ideal", "--set", "radarprf"],
        &["--set", "KEY=VALUE"],
    );
    input_error(
        "set-empty",
        &["run", "ideal", "--set", "radar..prf_hz=1"],
        &["--set", "empty key"],
    );
    input_error(
        "set-index",
        &["run", "ideal", "--set", "targets.9.amplitude=1"],
        &["targets.9.amplitude", "out of range"],
    );
    input_error(
        "set-below",
        &["run", "ideal", "--set", "radar.prf_hz.x=1"],
        &["radar.prf_hz.x", "not a table"],
    );
}

#[test]
fn unreadable_scene_file_exits_2() {
    input_error(
        "no-file",
        &["run", "/no/such/scene.toml"],
        &["SCENE", "/no/such/scene.toml"],
    );
    let dir = temp_dir("dir-scene");
    input_error(
        "dir-file",
        &["run", dir.to_str().unwrap()],
        &["SCENE", "readable"],
    );
    let bin = dir.join("binary.toml");
    std::fs::write(&bin, [0xff, 0xfe, 0x00, 0x80]).unwrap();
    input_error(
        "bin-file",
        &["run", bin.to_str().unwrap()],
        &["SCENE", "UTF-8"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn invalid_toml_names_the_line() {
    file_error(
        "toml",
        "name = \"x\"\n[radar\n",
        &["scene file", "not valid TOML", "line 2"],
    );
}

#[test]
fn non_writable_out_exits_2() {
    let dir = temp_dir("out-file");
    let file = dir.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let under = file.join("out");
    let o = sarmoco_in(&dir, &["run", "ideal", "--out", under.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("--out"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn usage_errors_exit_2_in_one_line() {
    input_error(
        "focuser",
        &["run", "ideal", "--focuser", "xyz"],
        &["--focuser", "rda, bp"],
    );
    input_error(
        "flag",
        &["run", "ideal", "--no-such-flag"],
        &["--no-such-flag"],
    );
}

// ---- Panics ----------------------------------------------------------------------------

#[test]
fn a_panic_prints_one_line_and_exits_1() {
    let dir = temp_dir("panic");
    let o = Command::new(env!("CARGO_BIN_EXE_sarmoco"))
        .args(["scenes"])
        .env_remove("RUST_BACKTRACE")
        .env("SARMOCO_TEST_PANIC", "1")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error: internal error: test panic"),
        "{err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("stack backtrace"),
        "{err}"
    );
    // With RUST_BACKTRACE the standard report is kept, and the exit code is still 1.
    let o = Command::new(env!("CARGO_BIN_EXE_sarmoco"))
        .args(["scenes"])
        .env("RUST_BACKTRACE", "1")
        .env("SARMOCO_TEST_PANIC", "1")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("panicked") && err.contains("internal error"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- Nothing half-written --------------------------------------------------------------

/// Every file with a final name in `out` is complete: PNGs end with IEND, `.npy` payloads
/// match their header, JSON parses. Returns the temporary files seen.
fn assert_complete(out: &Path) -> Vec<String> {
    let mut temporary = Vec::new();
    let Ok(entries) = std::fs::read_dir(out) else {
        return temporary;
    };
    for e in entries {
        let path = e.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if name.starts_with('.') {
            assert!(name.contains(".partial-"), "unexpected hidden file {name}");
            temporary.push(name);
            continue;
        }
        let bytes = std::fs::read(&path).unwrap();
        if name.ends_with(".png") {
            assert!(
                bytes.len() > 12 && &bytes[bytes.len() - 8..bytes.len() - 4] == b"IEND",
                "{name} is truncated"
            );
        } else if name.ends_with(".npy") {
            let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
            let header = String::from_utf8_lossy(&bytes[10..10 + len]).to_string();
            let shape: Vec<usize> = header
                .split("'shape': (")
                .nth(1)
                .unwrap()
                .split(')')
                .next()
                .unwrap()
                .split(',')
                .filter(|s| !s.trim().is_empty())
                .map(|s| s.trim().parse().unwrap())
                .collect();
            assert_eq!(
                bytes.len() - 10 - len,
                shape.iter().product::<usize>() * 8,
                "{name} is truncated"
            );
        } else if name.ends_with(".json") {
            serde_json::from_slice::<serde_json::Value>(&bytes)
                .unwrap_or_else(|e| panic!("{name} is not complete JSON: {e}"));
        }
    }
    temporary
}

fn run_and_kill(dir: &Path, scene: &str, after: Duration) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sarmoco"))
        .args(["run", scene, "--out", "out", "--quiet"])
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    let _ = child.kill(); // SIGKILL
    let _ = child.wait();
}

#[test]
fn a_killed_run_leaves_nothing_half_written() {
    let dir = temp_dir("kill");
    let out = dir.join("out");
    // The paper scene killed early, mid-computation.
    run_and_kill(&dir, "paper", Duration::from_millis(1500));
    assert!(
        !out.join("report.json").exists(),
        "a killed run left report.json"
    );
    for e in std::fs::read_dir(&out).into_iter().flatten() {
        let name = e.unwrap().file_name().to_string_lossy().to_string();
        assert!(
            !(name.ends_with(".png") || name.ends_with(".npy")),
            "a killed run left {name}"
        );
    }
    // The ideal scene killed at several moments, some of them while writing.
    let mut temporary = Vec::new();
    for ms in [900, 1300, 1600] {
        run_and_kill(&dir, "ideal", Duration::from_millis(ms));
        temporary.extend(assert_complete(&out));
    }
    // The next run clears the temporaries that dead runs left.
    let o = sarmoco_in(
        &dir,
        &[
            "run",
            "ideal",
            "--out",
            "out",
            "--quiet",
            "--strategies",
            "truth",
            "--no-images",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        assert_complete(&out).is_empty(),
        "temporaries left after a complete run"
    );
    eprintln!("temporaries seen after kills: {temporary:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- No panic on any input (proptest) ----------------------------------------------------

/// A replacement value for a mutated key.
fn any_value() -> impl Strategy<Value = toml::Value> {
    prop_oneof![
        Just(toml::Value::Float(f64::NAN)),
        Just(toml::Value::Float(f64::INFINITY)),
        Just(toml::Value::Float(f64::NEG_INFINITY)),
        Just(toml::Value::Float(1e300)),
        Just(toml::Value::Float(-1e300)),
        Just(toml::Value::Float(1e-300)),
        Just(toml::Value::Float(0.0)),
        Just(toml::Value::Float(-1.0)),
        Just(toml::Value::Integer(0)),
        Just(toml::Value::Integer(-1)),
        Just(toml::Value::Integer(i64::MAX)),
        Just(toml::Value::Integer(i64::MIN)),
        (-1e7f64..1e7).prop_map(toml::Value::Float),
        (-100i64..100_000).prop_map(toml::Value::Integer),
        any::<bool>().prop_map(toml::Value::Boolean),
        "[a-z+/:0-9.]{0,12}".prop_map(toml::Value::String),
        Just(toml::Value::Array(vec![])),
        Just(toml::Value::Array(vec![toml::Value::Float(1.0); 3])),
        Just(toml::Value::Table(toml::Table::new())),
    ]
}

/// Every path to a value in the tree, tables and arrays included.
fn paths(v: &toml::Value, prefix: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        toml::Value::Table(t) => {
            for (k, c) in t {
                prefix.push(k.clone());
                out.push(prefix.clone());
                paths(c, prefix, out);
                prefix.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                prefix.push(i.to_string());
                out.push(prefix.clone());
                paths(c, prefix, out);
                prefix.pop();
            }
        }
        _ => {}
    }
}

/// Deletes (value `None`) or replaces the value at `path`.
fn mutate(v: &mut toml::Value, path: &[String], value: Option<toml::Value>) {
    let (head, rest) = path.split_first().unwrap();
    match v {
        toml::Value::Table(t) => {
            if rest.is_empty() {
                match value {
                    Some(x) => {
                        t.insert(head.clone(), x);
                    }
                    None => {
                        t.remove(head);
                    }
                }
            } else if let Some(c) = t.get_mut(head) {
                mutate(c, rest, value);
            }
        }
        toml::Value::Array(a) => {
            let i: usize = head.parse().unwrap();
            if i >= a.len() {
                return;
            }
            if rest.is_empty() {
                match value {
                    Some(x) => a[i] = x,
                    None => {
                        a.remove(i);
                    }
                }
            } else {
                mutate(&mut a[i], rest, value);
            }
        }
        _ => {}
    }
}

static BINARY_RUNS: AtomicUsize = AtomicUsize::new(0);
/// Accepted mutants of small scenes run through the binary, at most this many per test run.
const MAX_BINARY_RUNS: usize = 3;

proptest! {
    #![proptest_config(ProptestConfig { cases: 600, ..ProptestConfig::default() })]

    /// Mutated shipped scenes are either validated or refused with a SceneError naming a key;
    /// never a panic. A few accepted small ones also run through the binary.
    #[test]
    fn mutated_scenes_are_validated_or_refused(
        which in 0usize..3,
        picks in proptest::collection::vec((any::<prop::sample::Index>(), proptest::option::weighted(0.8, any_value())), 1..4),
        as_set in any::<bool>(),
    ) {
        let base = [IDEAL, PAPER, BENCH][which];
        let mut tree = toml::Value::Table(toml::from_str(base).unwrap());
        let mut overrides = Vec::new();
        for (index, value) in &picks {
            let mut all = Vec::new();
            paths(&tree, &mut Vec::new(), &mut all);
            let path = index.get(&all).clone();
            match (as_set, value) {
                (true, Some(v)) => {
                    let text = toml::to_string(&toml::Table::from_iter([("v".to_string(), v.clone())]))
                        .unwrap_or_default();
                    let text = text.trim().trim_start_matches("v = ").to_string();
                    overrides.push(format!("{}={text}", path.join(".")));
                }
                _ => mutate(&mut tree, &path, value.clone()),
            }
        }
        let Ok(text) = toml::to_string(&tree) else {
            return Ok(());
        };
        let result = scene::from_str(&text, &overrides);
        let accepted = result.as_ref().ok().map(|s| {
            (scene::memory::estimate_run(s, &s.strategies).peak_bytes, s.targets.is_empty())
        });
        if std::env::var_os("SARMOCO_PROP_TRACE").is_some() {
            eprintln!("prop-case {}", match &result { Ok(_) => "accepted".to_string(), Err(e) => format!("refused {e}") });
        }
        support::fuzz_input::judge(result);
        if let Some((bytes, no_targets)) = accepted
            && which == 0
            && bytes < 0.3e9
            && !no_targets
            && BINARY_RUNS.fetch_add(1, Ordering::SeqCst) < MAX_BINARY_RUNS
        {
            let dir = temp_dir(&format!("prop-{}", BINARY_RUNS.load(Ordering::SeqCst)));
            std::fs::write(dir.join("scene.toml"), &text).unwrap();
            let mut args = vec!["run", "scene.toml", "--out", "out", "--quiet", "--no-images"];
            for o in &overrides {
                args.extend(["--set", o.as_str()]);
            }
            let o = sarmoco_in(&dir, &args);
            let err = String::from_utf8_lossy(&o.stderr).to_string();
            prop_assert!(!err.contains("panicked") && !err.contains("internal error"), "{err}");
            prop_assert!(matches!(o.status.code(), Some(0..=2)), "{:?}: {err}", o.status);
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}

// ---- Fuzz fallback on stable Rust ------------------------------------------------------

/// The cargo-fuzz target's body over seeded random inputs (README, "Fuzzing"). Ignored by
/// default; `SARMOCO_FUZZ_ITERS` sets the count (default 20 000).
#[test]
#[ignore]
fn fuzz_scene_inputs_stable() {
    use rand::{Rng, SeedableRng};
    let iters: usize = std::env::var("SARMOCO_FUZZ_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let seed: u64 = std::env::var("SARMOCO_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(7);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let tokens: &[&str] = &[
        "nan",
        "inf",
        "-inf",
        "1e309",
        "-0",
        "0",
        "-1",
        "1e-320",
        "9223372036854775807",
        "18446744073709551616",
        "[",
        "]",
        "{",
        "}",
        "\"",
        "'",
        "=",
        ".",
        ",",
        "\n",
        "[[targets]]",
        "[radar]",
        "true",
        "\"x\"",
        "#",
        "\\u0000",
        "prf_hz",
        "targets.0.",
        "motion.",
        "position_m = [1, 2]",
        "= [",
        "[imu]",
        "rate_hz = 0",
    ];
    let bases = [IDEAL, PAPER, BENCH];
    let started = Instant::now();
    for i in 0..iters {
        let input: Vec<u8> = match rng.random_range(0..4) {
            0 => (0..rng.random_range(0..200))
                .map(|_| rng.random())
                .collect(),
            1 | 2 => {
                let mut t = bases[rng.random_range(0..3)].as_bytes().to_vec();
                for _ in 0..rng.random_range(1..6) {
                    let at = rng.random_range(0..=t.len());
                    match rng.random_range(0..3) {
                        0 => {
                            let tok = tokens[rng.random_range(0..tokens.len())];
                            t.splice(at..at, tok.bytes());
                        }
                        1 => {
                            let end = (at + rng.random_range(0..20)).min(t.len());
                            t.drain(at..end);
                        }
                        _ => {
                            if at < t.len() {
                                t[at] = rng.random();
                            }
                        }
                    }
                }
                t
            }
            _ => {
                let mut s = String::from("#set");
                for _ in 0..rng.random_range(1..4) {
                    let key = POSITIVE_KEYS
                        .iter()
                        .chain(NON_NEGATIVE_KEYS)
                        .chain(FINITE_KEYS)
                        .nth(rng.random_range(0..34))
                        .unwrap();
                    let value = tokens[rng.random_range(0..tokens.len())];
                    s.push('\n');
                    s.push_str(&format!("{key}={value}"));
                }
                s.into_bytes()
            }
        };
        let ok = std::panic::catch_unwind(|| support::fuzz_input::check(&input));
        assert!(
            ok.is_ok(),
            "iteration {i} (seed {seed}) found a panic on input {:?}",
            String::from_utf8_lossy(&input)
        );
    }
    eprintln!(
        "{iters} inputs (seed {seed}) in {:.1} s, no findings",
        started.elapsed().as_secs_f64()
    );
}
