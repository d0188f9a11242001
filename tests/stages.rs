//! The stage commands as a user meets them (issue 8): `simulate` → `focus` → `score` gives
//! `run`'s numbers to the last digit; a hand-edited track moves the targets by what geometry
//! predicts; an image written outside sarmoco is scored correctly; broken files get one-line
//! errors with exit code 2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn sarmoco(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sarmoco"))
        .args(args)
        .output()
        .expect("the binary starts")
}

fn ok(args: &[&str]) {
    let o = sarmoco(args);
    assert!(
        o.status.success(),
        "sarmoco {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sarmoco-stages-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// The paper scene shrunk to 8 s with its two early targets: every navigation strategy, cheap.
const SMALL_PAPER: [&str; 4] = [
    "--set",
    "platform.duration_s=8",
    "--set",
    "targets=[{name=\"near\",position_m=[400.0,8498.212,0.0]},{name=\"far\",position_m=[900.0,8821.542,0.0]}]",
];

#[test]
fn stages_give_the_numbers_of_run_to_the_last_digit() {
    let dir = temp_dir("equal");
    let (raw, run) = (dir.join("raw"), dir.join("run"));
    let strategies = ["none", "imu+geostar", "imu+geostar-rts", "truth"];
    let list = strategies.join(",");
    let mut args = vec!["run", "paper"];
    args.extend(SMALL_PAPER);
    args.extend([
        "--strategies",
        &list,
        "--no-images",
        "--quiet",
        "--out",
        s(&run),
    ]);
    ok(&args);
    let mut args = vec!["simulate", "paper"];
    args.extend(SMALL_PAPER);
    args.extend(["--quiet", "--out", s(&raw)]);
    ok(&args);
    let run_report = json(&run.join("report.json"));
    let targets = raw.join("targets.json");
    let truth = raw.join("truth.csv");
    for (i, name) in strategies.iter().enumerate() {
        let slc = dir.join(format!("slc-{i}"));
        ok(&[
            "focus",
            s(&raw),
            "--estimate",
            name,
            "--quiet",
            "--out",
            s(&slc),
        ]);
        ok(&[
            "score",
            s(&slc),
            "--targets",
            s(&targets),
            "--truth",
            s(&truth),
            "--quiet",
        ]);
        // The image itself, sample for sample.
        let from_run = std::fs::read(run.join(format!("slc_{name}.npy"))).unwrap();
        let from_stages = std::fs::read(slc.join("slc.npy")).unwrap();
        assert!(
            from_run == from_stages,
            "{name}: slc.npy differs from run's slc_{name}.npy"
        );
        let stage_report = json(&slc.join("report.json"));
        let a = &run_report["strategies"][i];
        let b = &stage_report["strategies"][0];
        assert_eq!(a["name"], b["name"]);
        // The MoCo-residual prediction (issue 18) is formed by `run` only: `score` is not
        // handed the estimated track, so it leaves those five keys out. Everything else the
        // same.
        let strip = |v: &serde_json::Value| {
            let mut v = v.clone();
            for t in v["targets"].as_array_mut().into_iter().flatten() {
                for k in [
                    "height_m",
                    "predicted_moco_residual_rad",
                    "predicted_peak_loss_db",
                    "predicted_irw_azimuth_m",
                    "predicted_pslr_azimuth_db",
                ] {
                    t.as_object_mut().map(|o| o.remove(k));
                }
            }
            v
        };
        let (a, b) = (&strip(a), &strip(b));
        // Compared as the text written: the same number to the last digit.
        for key in [
            "targets",
            "entropy",
            "contrast",
            "nav_rms_error_m",
            "image_grid",
        ] {
            let (x, y) = (a[key].to_string(), b[key].to_string());
            assert!(x == y, "{name}: {key} differs:\nrun    {x}\nstages {y}");
        }
        assert_eq!(
            run_report["theory"].to_string(),
            stage_report["theory"].to_string()
        );
        assert_eq!(
            run_report["scene"].to_string(),
            stage_report["scene"].to_string()
        );
    }
    // The comparison above compares something: the truth image focuses both targets.
    let truth_targets = run_report["strategies"][3]["targets"].as_array().unwrap();
    assert!(
        truth_targets.iter().all(|t| t["status"] == "ok"),
        "{truth_targets:?}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// One simulation of the ideal scene, shared by the tests that focus it.
fn ideal_raw() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = temp_dir("ideal-raw");
        ok(&["simulate", "ideal", "--quiet", "--out", s(&dir)]);
        dir
    })
}

/// A track CSV's header and rows, read by the csv crate (with its defaults) and serde.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().iter().map(String::from).collect();
    let rows = reader.deserialize().map(Result::unwrap).collect();
    (header, rows)
}

/// Writes a track CSV with the csv crate's defaults (its floats read back exactly).
fn write_csv(path: &Path, header: &[String], rows: &[Vec<f64>]) {
    let mut writer = csv::Writer::from_path(path).unwrap();
    writer.write_record(header).unwrap();
    for r in rows {
        writer.serialize(r).unwrap();
    }
    writer.flush().unwrap();
}

fn range_offsets(report: &Path) -> Vec<(String, f64, f64)> {
    json(report)["strategies"][0]["targets"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| {
            assert_eq!(t["status"], "ok", "{t}");
            (
                t["name"].as_str().unwrap().to_string(),
                t["peak_offset_range_m"].as_f64().unwrap(),
                t["peak_offset_azimuth_m"].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_track_offset_by_half_a_metre_toward_the_scene_moves_targets_by_the_geometry() {
    let raw = ideal_raw();
    let dir = temp_dir("dy");
    let dy_m = 0.5;
    let (header, mut rows) = read_csv(&raw.join("truth.csv"));
    assert_eq!(header, ["t_s", "x_m", "y_m", "z_m"]);
    for r in &mut rows {
        r[2] += dy_m;
    }
    let track = dir.join("offset.csv");
    write_csv(&track, &header, &rows);
    let targets = raw.join("targets.json");
    let scene = json(&raw.join("raw.json"));
    let h = scene["platform"]["altitude_m"].as_f64().unwrap();
    let r_ref = scene["swath"]["reference_range_m"].as_f64().unwrap();
    let list = json(&targets)["targets"].as_array().unwrap().clone();
    // Focusing believes the APC at y = dy (MODEL.md §2: y toward the scene), so it takes each
    // echo to be shorter than on the nominal track by the LOS change
    // Δr(T) = sqrt(y² + (H − z)²) − sqrt((y − dy)² + (H − z)²) ≈ dy · y / R, and lengthens it
    // by that much; the echo was recorded on the nominal track, so the target moves *away*.
    // - Backprojection evaluates Δr at every target: each moves by its own Δr(T).
    // - Range-Doppler MoCo shifts the envelope only in its first, range-invariant step, at the
    //   reference target T_ref = (·, sqrt(r_ref² − H²), 0); the second step is phase only
    //   (MODEL.md §6). Every target moves by Δr(T_ref).
    let delta_r =
        |y: f64, dz: f64| (y * y + dz * dz).sqrt() - ((y - dy_m).powi(2) + dz * dz).sqrt();
    let at_reference = delta_r((r_ref * r_ref - h * h).sqrt(), h);
    let mut worst_gap = f64::MAX;
    for (focuser, truth_name) in [("rda", "truth"), ("bp", "truth/bp")] {
        let (base, moved) = (
            dir.join(format!("truth-{focuser}")),
            dir.join(format!("offset-{focuser}")),
        );
        ok(&[
            "focus",
            s(raw),
            "--estimate",
            truth_name,
            "--quiet",
            "--out",
            s(&base),
        ]);
        ok(&[
            "focus",
            s(raw),
            "--track",
            s(&track),
            "--focuser",
            focuser,
            "--quiet",
            "--out",
            s(&moved),
        ]);
        for d in [&base, &moved] {
            ok(&["score", s(d), "--targets", s(&targets), "--quiet"]);
        }
        let before = range_offsets(&base.join("report.json"));
        let after = range_offsets(&moved.join("report.json"));
        for ((name, b, b_az), (_, a, a_az)) in before.iter().zip(&after) {
            let t = list.iter().find(|t| t["name"] == name.as_str()).unwrap();
            let p: Vec<f64> = t["position_m"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect();
            let own = delta_r(p[1], h - p[2]);
            let (predicted, other) = match focuser {
                "bp" => (own, at_reference),
                _ => (at_reference, own),
            };
            let measured = a - b;
            // The peak comes from a noise-free chip upsampled 16× (0.052 m cells) and refined
            // between samples; 0.5 mm is a quarter of the 2 mm by which the two predictions
            // differ at the near and far targets, so the test tells them apart.
            assert!(
                (measured - predicted).abs() < 5e-4,
                "{focuser} {name}: range shift {measured:.5} m, geometry predicts {predicted:.5} m"
            );
            if name != "centre" {
                worst_gap = worst_gap.min((predicted - other).abs());
            }
            // A constant cross-track offset moves nothing along track: measured below
            // 0.5 µm; 5 µm is 2·10⁻⁵ of the azimuth cell.
            assert!(
                (a_az - b_az).abs() < 5e-6,
                "{focuser} {name}: azimuth moved by {:.2e} m, bound 5 µm",
                a_az - b_az
            );
            println!(
                "{focuser} {name}: range shift {measured:.6} m, predicted {predicted:.6} m; \
                 azimuth moved {:+.2e} m",
                a_az - b_az
            );
        }
    }
    assert!(
        worst_gap > 2e-3,
        "the two predictions differ by only {worst_gap} m"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A complex64 `.npy` written without sarmoco: NEP 1, version 1.0.
fn write_npy(path: &Path, descr: &str, shape: [usize; 2], bytes_per_value: usize, data: &[u8]) {
    let mut dict = format!(
        "{{'descr': '{descr}', 'fortran_order': False, 'shape': ({}, {}), }}",
        shape[0], shape[1]
    );
    while (10 + dict.len() + 1) % 64 != 0 {
        dict.push(' ');
    }
    dict.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    assert_eq!(data.len(), shape[0] * shape[1] * bytes_per_value);
    out.extend_from_slice(data);
    std::fs::write(path, out).unwrap();
}

fn sinc(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        (std::f64::consts::PI * x).sin() / (std::f64::consts::PI * x)
    }
}

/// −3 dB full width of |sinc(x/ρ)|² in units of ρ, by bisection on the formula itself.
fn sinc_half_power_width() -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if sinc(mid).powi(2) > 0.5 {
            lo = mid
        } else {
            hi = mid
        }
    }
    2.0 * lo
}

const C_MPS: f64 = 299_792_458.0;

/// The 2-D sinc of resolutions ρ_az = v / B_a and ρ_rg = c / (2B) on a grid `spacing` of
/// each, as an outside processor would write it, with the minimal `slc.json`.
fn write_foreign_slc(dir: &Path, n: [usize; 2], descr: &str) -> (f64, f64) {
    let (speed, band_az, band_rg) = (100.0, 400.0, 100e6);
    let (rho_az, rho_rg) = (speed / band_az, C_MPS / (2.0 * band_rg));
    let (d_az, d_rg) = (0.8 * rho_az, 0.8 * rho_rg);
    let (az0, rg0) = (50.0, 5000.0);
    let (x_t, r_t) = (az0 + 101.3 * d_az, rg0 + 77.6 * d_rg);
    let mut bytes = Vec::new();
    for k in 0..n[0] {
        let fa = sinc((az0 + k as f64 * d_az - x_t) / rho_az);
        for j in 0..n[1] {
            let v = fa * sinc((rg0 + j as f64 * d_rg - r_t) / rho_rg);
            if descr == "<c16" {
                bytes.extend_from_slice(&v.to_le_bytes());
                bytes.extend_from_slice(&0f64.to_le_bytes());
            } else {
                bytes.extend_from_slice(&(v as f32).to_le_bytes());
                bytes.extend_from_slice(&0f32.to_le_bytes());
            }
        }
    }
    let width = if descr == "<c16" { 16 } else { 8 };
    write_npy(&dir.join("slc.npy"), descr, n, width, &bytes);
    let minimal = serde_json::json!({
        "n_az": n[0], "n_rg": n[1],
        "azimuth_origin_m": az0, "azimuth_spacing_m": d_az,
        "range_origin_m": rg0, "range_spacing_m": d_rg,
        "speed_mps": speed, "bandwidth_hz": band_rg, "azimuth_band_hz": band_az,
    });
    std::fs::write(dir.join("slc.json"), minimal.to_string()).unwrap();
    let targets = serde_json::json!({
        "targets": [{ "name": "sinc", "azimuth_m": x_t, "slant_range_m": r_t }]
    });
    std::fs::write(dir.join("targets.json"), targets.to_string()).unwrap();
    (rho_az, rho_rg)
}

#[test]
fn score_measures_the_width_of_a_sinc_written_outside_sarmoco() {
    let dir = temp_dir("foreign");
    let (rho_az, rho_rg) = write_foreign_slc(&dir, [256, 200], "<c8");
    ok(&[
        "score",
        s(&dir),
        "--targets",
        s(&dir.join("targets.json")),
        "--quiet",
    ]);
    let report = json(&dir.join("report.json"));
    let t = &report["strategies"][0]["targets"][0];
    assert_eq!(t["status"], "ok", "{t}");
    let w = sinc_half_power_width();
    for (key, rho) in [("irw_azimuth_m", rho_az), ("irw_range_m", rho_rg)] {
        let known = w * rho;
        let measured = t[key].as_f64().unwrap();
        println!(
            "{key}: measured {measured:.6} m, the sinc's −3 dB width {known:.6} m ({:+.4} %)",
            100.0 * (measured / known - 1.0)
        );
        // Measured within 0.005 %; the bound is the measurement's precision (MODEL.md §8).
        assert!(
            (measured / known - 1.0).abs() < 0.001,
            "{key}: measured {measured:.5} m, the sinc's −3 dB width is {known:.5} m"
        );
    }
    // The peak sits where the script put it, to a small fraction of a cell.
    for key in ["peak_offset_azimuth_m", "peak_offset_range_m"] {
        let off = t[key].as_f64().unwrap();
        println!("{key}: {off:+.3e} m");
        // Measured below 0.05 mm; 0.5 mm is 0.0004 of the range cell.
        assert!(off.abs() < 5e-4, "{key} = {off} m, bound 0.5 mm");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn fails_with(args: &[&str], needles: &[&str]) {
    let o = sarmoco(args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: '{n}' missing from: {err}");
    }
}

/// `truth.csv` of the ideal scene rewritten as a user's tool might: `cells(t, x, y, z)` gives
/// a row's cells, `header` the header line; CRLF line ends, a comment on line 2, so row `k` is
/// on line `k + 3`.
fn rewritten_truth(path: &Path, header: &str, cells: impl Fn(usize, [&str; 4]) -> String) {
    let text = std::fs::read_to_string(ideal_raw().join("truth.csv")).unwrap();
    let mut out = format!("{header}\r\n# written by another tool\r\n");
    for (k, line) in text.lines().skip(1).enumerate() {
        let c: Vec<&str> = line.split(',').collect();
        out += &cells(k, [c[0], c[1], c[2], c[3]]);
        out += "\r\n";
    }
    std::fs::write(path, out).unwrap();
}

#[test]
fn track_csvs_in_the_shapes_other_tools_write_are_read_or_refused_in_one_line() {
    use sarmoco::output::products::read_track_csv;
    let raw = ideal_raw();
    let dir = temp_dir("track-csv");
    let truth = read_track_csv(&raw.join("truth.csv")).unwrap();
    // Read as written: a byte-order mark, quoted cells, CRLF, a comment and a blank line, cells
    // padded with spaces, an extra column, and the columns in another order.
    let other = dir.join("other.csv");
    rewritten_truth(
        &other,
        "\u{feff}\"z_m\", speed_mps ,\"t_s\",x_m,\"y_m\"",
        |k, [t, x, y, z]| {
            let blank = if k == 5 { "\r\n" } else { "" };
            format!("{blank}\"{z}\",100,\"{t}\", {x} ,{y}")
        },
    );
    assert_eq!(
        read_track_csv(&other).unwrap(),
        truth,
        "{}",
        other.display()
    );

    let out = dir.join("out");
    let focus = |track: &Path, needles: &[&str]| {
        fails_with(
            &["focus", s(raw), "--track", s(track), "--out", s(&out)],
            needles,
        )
    };
    let missing = dir.join("missing.csv");
    rewritten_truth(&missing, "\"t_s\",\"x_m\",\"z_m\"", |_, [t, x, _, z]| {
        format!("{t},{x},{z}")
    });
    focus(
        &missing,
        &[
            "missing.csv",
            "has no column 'y_m' (header: t_s,x_m,z_m)",
            "the header must name t_s,x_m,y_m,z_m",
        ],
    );
    let nan = dir.join("nan.csv");
    rewritten_truth(&nan, "t_s,x_m,y_m,z_m", |k, [t, x, y, z]| {
        let y = if k == 7 { "NaN" } else { y };
        format!("{t},{x},{y},{z}")
    });
    focus(
        &nan,
        &[
            "nan.csv",
            "line 10, column 'y_m': 'NaN' is not a finite number",
        ],
    );
    // A quoted comma is inside its cell: a number that is not one, not a ragged row.
    let comma = dir.join("comma.csv");
    rewritten_truth(&comma, "t_s,x_m,y_m,z_m", |k, [t, x, y, z]| {
        let z = if k == 2 { "\"5000,0\"" } else { z };
        format!("{t},{x},{y},{z}")
    });
    focus(
        &comma,
        &[
            "comma.csv",
            "line 5, column 'z_m': '5000,0' is not a finite number",
        ],
    );
    let ragged = dir.join("ragged.csv");
    rewritten_truth(&ragged, "t_s,x_m,y_m,z_m", |k, [t, x, y, z]| {
        let extra = if k == 10 { ",1.0" } else { "" };
        format!("{t},{x},{y},{z}{extra}")
    });
    focus(
        &ragged,
        &[
            "ragged.csv",
            "line 13: 5 cells, but the header has 4 columns",
        ],
    );
    // A quote that is not closed runs to the end of the file: the line where it opens.
    let open = dir.join("open.csv");
    rewritten_truth(&open, "t_s,x_m,y_m,z_m", |k, [t, x, y, z]| {
        let x = if k == 4 {
            format!("\"{x}")
        } else {
            x.to_string()
        };
        format!("{t},{x},{y},{z}")
    });
    focus(
        &open,
        &["open.csv", "line 7: 2 cells, but the header has 4 columns"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn broken_files_get_one_line_errors_and_exit_code_2() {
    // A complex128 image: the dtype is named, and the fix.
    let dir = temp_dir("broken");
    let c16 = dir.join("c16");
    std::fs::create_dir_all(&c16).unwrap();
    write_foreign_slc(&c16, [64, 64], "<c16");
    let targets = c16.join("targets.json");
    fails_with(
        &["score", s(&c16), "--targets", s(&targets)],
        &["slc.npy", "'<c16'", "complex64"],
    );
    // A shape that is not the JSON's.
    let shape = dir.join("shape");
    std::fs::create_dir_all(&shape).unwrap();
    write_foreign_slc(&shape, [64, 64], "<c8");
    let mut meta = json(&shape.join("slc.json"));
    meta["n_az"] = serde_json::json!(65);
    std::fs::write(shape.join("slc.json"), meta.to_string()).unwrap();
    fails_with(
        &["score", s(&shape), "--targets", s(&targets)],
        &["slc.npy", "[64, 64]", "n_az"],
    );
    // A missing key in the minimal slc.json.
    meta.as_object_mut().unwrap().remove("bandwidth_hz");
    std::fs::write(shape.join("slc.json"), meta.to_string()).unwrap();
    fails_with(
        &["score", s(&shape), "--targets", s(&targets)],
        &["slc.json", "bandwidth_hz: missing"],
    );

    let raw = ideal_raw();
    let (header, rows) = read_csv(&raw.join("truth.csv"));
    // A track without z_m.
    let no_z = dir.join("no_z.csv");
    let rows3: Vec<Vec<f64>> = rows.iter().map(|r| r[..3].to_vec()).collect();
    write_csv(&no_z, &header[..3], &rows3);
    let out = dir.join("out");
    fails_with(
        &["focus", s(raw), "--track", s(&no_z), "--out", s(&out)],
        &["no_z.csv", "no column 'z_m'"],
    );
    // Time that goes backwards.
    let mut swapped = rows.clone();
    swapped.swap(10, 11);
    let back = dir.join("back.csv");
    write_csv(&back, &header, &swapped);
    fails_with(
        &["focus", s(raw), "--track", s(&back), "--out", s(&out)],
        &["back.csv", "'t_s' does not increase at line 13"],
    );
    // raw.npy of another shape than raw.json's grid.
    let other = dir.join("raw-other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::copy(raw.join("raw.json"), other.join("raw.json")).unwrap();
    write_npy(&other.join("raw.npy"), "<c8", [3, 4], 8, &[0u8; 96]);
    fails_with(
        &["focus", s(&other), "--estimate", "none", "--out", s(&out)],
        &["raw.npy", "[3, 4]", "n_pulses"],
    );
    // A raw.json whose documented grid contradicts its scene.
    let mut doc = json(&raw.join("raw.json"));
    doc["grid"]["prf_hz"] = serde_json::json!(700.0);
    std::fs::write(other.join("raw.json"), doc.to_string()).unwrap();
    fails_with(
        &["focus", s(&other), "--estimate", "none", "--out", s(&out)],
        &["raw.json", "grid.prf_hz"],
    );
    // Neither or both track sources.
    fails_with(&["focus", s(raw), "--out", s(&out)], &["--track"]);
    let _ = std::fs::remove_dir_all(&dir);
}
