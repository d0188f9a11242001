//! Bad input and clear errors (issue 7): every case exits 2 with one line on stderr that
//! names the key. Panics, interrupted runs and the property tests are in `robustness.rs`.

use sarmoco::scene::{self, SceneError};

mod support {
    pub mod cli;
    pub mod scene_keys;
}
use support::cli::{input_error, sarmoco_in, temp_dir};
use support::scene_keys::{FINITE_KEYS, NON_NEGATIVE_KEYS, POSITIVE_KEYS};

const IDEAL: &str = include_str!("../scenes/ideal.toml");
const PAPER: &str = include_str!("../scenes/paper.toml");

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

/// Issue 18 lifted the flat-ground refusal: a target off the ground is processed (with the
/// processor's DEM, "Terrain"); only one above half the platform altitude is refused.
#[test]
fn target_off_the_ground_is_accepted_and_one_near_the_platform_refused() {
    let text = IDEAL.replace(
        "position_m = [350.0, 8486.607, 0.0]",
        "position_m = [350.0, 8486.607, 5.0]",
    );
    assert_ne!(text, IDEAL);
    let scene = sarmoco::scene::from_str(&text, &[]).expect("an elevated target loads");
    assert_eq!(scene.targets[0].position_m[2], 5.0);
    let below = sarmoco::scene::load(
        "ideal",
        &["targets.1.position_m=[600.0, 8660.254, -0.5]".into()],
    );
    assert!(below.is_ok(), "a target below z = 0 loads: {below:?}");
    let line = input_error(
        "tgt-z-high",
        &[
            "run",
            "ideal",
            "--set",
            "targets.0.position_m=[350.0, 8486.607, 3000.0]",
        ],
        &[
            "targets[0].position_m",
            "'near'",
            "z = 3000 m",
            "above half the platform altitude",
        ],
    );
    assert!(line.contains("from --set targets.0.position_m="), "{line}");
}

/// 5 m of cross-track motion on the ideal scene (MODEL.md §4's sinusoid), as `--set`.
const FIVE_M_CROSS_TRACK: &str =
    "motion.cross_track=[{amplitude_m = 5, frequency_hz = 0.1, phase_rad = 0}]";

#[test]
fn target_at_the_far_swath_edge_under_5_m_of_motion_is_refused_with_the_overrun() {
    // Slant range 10199.9 m, 0.1 m inside swath.far_range_m = 10200 m.
    let (h_m, r_m, far_m) = (5000.0f64, 10199.9f64, 10200.0f64);
    let y_m = (r_m * r_m - h_m * h_m).sqrt();
    let set = format!("targets.2.position_m=[850.0, {y_m:?}, 0.0]");
    // The overrun from MODEL.md's geometry: the main lobe |u| ≤ 1 spans x ± X with
    // X = r tan(asin(λ/La)); the echo reaches sqrt(r² + X²) + D, the window ends at
    // far + D + G with G = c/(2B), so the overrun is r + migration − far − G.
    let s = (scene::C_MPS / 9.6e9 / 1.2f64).min(0.999);
    let half_m = r_m * s / (1.0 - s * s).sqrt();
    let migration_m = (r_m * r_m + half_m * half_m).sqrt() - r_m;
    let guard_m = scene::C_MPS / (2.0 * 150e6);
    let overrun_m = r_m + migration_m - far_m - guard_m;
    assert!(overrun_m > 2.0, "the case overruns by only {overrun_m} m");
    let line = input_error(
        "tgt-clip",
        &["run", "ideal", "--set", FIVE_M_CROSS_TRACK, "--set", &set],
        &[
            "targets[2].position_m",
            "'far'",
            "clipped",
            &format!("range migration {migration_m:.2} m"),
            "motion bound 5.00 m",
            &format!("{overrun_m:.2} m beyond"),
            &format!("guard {guard_m:.2} m"),
            "refused on purpose",
            "inward",
            "swath.far_range_m",
        ],
    );
    eprintln!("far edge under 5 m of motion: {line}");
    // The same target 4 m further in is accepted: the overrun was the range migration.
    let r_in_m = r_m - 4.0;
    let y_in_m = (r_in_m * r_in_m - h_m * h_m).sqrt();
    let set_in = format!("targets.2.position_m=[850.0, {y_in_m:?}, 0.0]");
    let ok = scene::from_str(IDEAL, &[FIVE_M_CROSS_TRACK.to_string(), set_in]);
    assert!(ok.is_ok(), "{ok:?}");
}

#[test]
fn motion_too_large_for_the_receive_window_names_the_motion() {
    // 400 km of motion widens the 400 m swath's window past the 1667 µs pulse interval.
    input_error(
        "motion-pri",
        &[
            "run",
            "ideal",
            "--set",
            "motion.cross_track=[{amplitude_m = 4e5, frequency_hz = 0.1, phase_rad = 0}]",
        ],
        &["error: motion:", "motion margin", "pulse interval"],
    );
    // 9.5 km brings the nearest recorded range (9800 − 9501 m) inside the 750 m the 5 µs
    // pulse lasts.
    input_error(
        "motion-transmit",
        &[
            "run",
            "ideal",
            "--set",
            "motion.vertical=[{amplitude_m = 9500, frequency_hz = 0.1, phase_rad = 0}]",
        ],
        &["error: motion:", "while transmitting", "motion margin"],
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
        &["--focuser", "rda, csa, wk or bp"],
    );
    input_error(
        "flag",
        &["run", "ideal", "--no-such-flag"],
        &["--no-such-flag"],
    );
}

/// `processing.focuser` (issue 20): an unknown name, or one named twice, is refused naming the
/// key, from a scene file and from `--focuser` in a list.
#[test]
fn bad_focusers_exit_2_naming_the_key() {
    file_error(
        "focuser-key",
        &edit(IDEAL, "upsample", Some("16\nfocuser = \"csa,omega\"")),
        &["processing.focuser", "'omega'", "rda, csa, wk or bp"],
    );
    file_error(
        "focuser-twice",
        &edit(IDEAL, "upsample", Some("16\nfocuser = \"wk,wk\"")),
        &["processing.focuser", "'wk'", "twice"],
    );
    input_error(
        "focuser-list",
        &["run", "ideal", "--focuser", "csa,xyz"],
        &["--focuser", "'xyz'"],
    );
}
