//! Extended scenes through the stage commands (issue 17, "Stages"): `simulate` writes the
//! scatterer set (`scatterers.npy`) and the motion-free reference (`slc_reference.npy`,
//! `slc_reference.json`); `focus` then `score --reference` give each strategy the
//! `image_quality` that `run` gives, to the last digit; a reference that does not belong to
//! the image is refused in one line with exit code 2.
//!
//! The scene is `extended` at a quarter scatterer per resolution cell (about 60 000
//! scatterers), as in `tests/extended.rs`.

use sarmoco::echo::nufft;
use sarmoco::scene;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const REDUCED: [&str; 2] = ["--set", "surfaces.0.scatterers_per_cell=0.25"];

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

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// A float64 `.npy` as numpy writes it (version 1.0, C order): its shape and values.
fn read_f64_npy(path: &Path) -> (Vec<usize>, Vec<f64>) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00", "{}", path.display());
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
    assert!(header.contains("'descr': '<f8'"), "{header}");
    assert!(header.contains("'fortran_order': False"), "{header}");
    let dims = &header[header.find("'shape': (").unwrap() + 10..];
    let shape: Vec<usize> = dims[..dims.find(')').unwrap()]
        .split(',')
        .filter(|d| !d.trim().is_empty())
        .map(|d| d.trim().parse().unwrap())
        .collect();
    let values = bytes[10 + len..]
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    (shape, values)
}

#[test]
fn stages_give_run_s_image_quality_and_write_the_scatterer_set() {
    let dir = std::env::temp_dir().join(format!("sarmoco-extended-stages-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (raw, run) = (dir.join("raw"), dir.join("run"));
    let strategies = ["imu+geostar", "truth"];
    let list = strategies.join(",");
    let mut args = vec!["run", "extended"];
    args.extend(REDUCED);
    args.extend([
        "--strategies",
        &list,
        "--no-images",
        "--quiet",
        "--out",
        s(&run),
    ]);
    ok(&args);
    let mut args = vec!["simulate", "extended"];
    args.extend(REDUCED);
    args.extend(["--quiet", "--out", s(&raw)]);
    ok(&args);

    // The scatterer set is the one the echo summed, bit for bit.
    let scene = scene::load(
        "extended",
        &["surfaces.0.scatterers_per_cell=0.25".to_string()],
    )
    .unwrap();
    let want = nufft::sorted_by_x(nufft::scene_scatterers(&scene));
    let (shape, table) = read_f64_npy(&raw.join("scatterers.npy"));
    assert_eq!(shape, [want.len(), 5], "scatterers.npy shape");
    assert!(want.len() > 50_000, "{} scatterers", want.len());
    for (i, (row, w)) in table.chunks_exact(5).zip(&want).enumerate() {
        let expect = [
            w.position_m[0],
            w.position_m[1],
            w.position_m[2],
            w.amplitude.re,
            w.amplitude.im,
        ];
        assert!(
            row.iter()
                .zip(&expect)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "scatterer {i}: file {row:?}, echo {expect:?}"
        );
    }
    let raw_json = json(&raw.join("raw.json"));
    assert_eq!(raw_json["files"]["scatterers"], "scatterers.npy");
    assert_eq!(raw_json["files"]["reference"], "slc_reference.json");
    for f in ["scatterers.npy", "slc_reference.npy", "slc_reference.json"] {
        assert!(raw_json["digests"][f].is_string(), "raw.json digests.{f}");
    }

    // The reference is run's, sample for sample.
    let a = std::fs::read(run.join("slc_reference.npy")).unwrap();
    let b = std::fs::read(raw.join("slc_reference.npy")).unwrap();
    assert!(a == b, "simulate's slc_reference.npy differs from run's");

    let run_report = json(&run.join("report.json"));
    let targets = raw.join("targets.json");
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
            "--reference",
            s(&raw),
            "--quiet",
        ]);
        let stage = json(&slc.join("report.json"));
        let (x, y) = (
            run_report["strategies"][i]["image_quality"].to_string(),
            stage["strategies"][0]["image_quality"].to_string(),
        );
        println!("{name}: image_quality {y}");
        assert!(
            x == y,
            "{name}: image_quality differs:\nrun    {x}\nstages {y}"
        );
        // What is compared holds numbers: the coherence and each reflector's clutter level.
        let q = &stage["strategies"][0]["image_quality"];
        assert!(q["coherence"].as_f64().is_some(), "{name}: {q}");
        let reflectors = q["reflectors"].as_array().unwrap();
        assert_eq!(reflectors.len(), scene.targets.len());
        assert!(
            reflectors
                .iter()
                .all(|r| r["clutter_db"].as_f64().is_some()),
            "{q}"
        );
    }
    // truth's coherence against the reference: the bound of tests/extended.rs.
    let truth_coh = run_report["strategies"][1]["image_quality"]["coherence"]
        .as_f64()
        .unwrap();
    assert!(truth_coh > 0.956, "truth's coherence {truth_coh}");

    // Without --reference there is no image_quality, as for a point scene.
    let slc = dir.join("slc-1");
    let plain = dir.join("plain");
    ok(&[
        "score",
        s(&slc),
        "--targets",
        s(&targets),
        "--quiet",
        "--out",
        s(&plain),
    ]);
    assert!(json(&plain.join("report.json"))["strategies"][0]["image_quality"].is_null());

    refusals(&dir, &raw, &slc, &targets);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Each broken or foreign reference: exit code 2 and one line naming the file and the key.
fn refusals(dir: &Path, raw: &Path, slc: &Path, targets: &Path) {
    let fails = |reference: &Path, needles: &[&str]| {
        let out = dir.join("refused");
        let o = sarmoco(&[
            "score",
            s(slc),
            "--targets",
            s(targets),
            "--reference",
            s(reference),
            "--out",
            s(&out),
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{}: {err}", reference.display());
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        for n in needles {
            assert!(
                err.contains(n),
                "{}: {err:?} lacks {n:?}",
                reference.display()
            );
        }
        assert!(
            !out.join("report.json").exists(),
            "no report beside a refusal"
        );
    };
    let edited = |name: &str, edit: &dyn Fn(&mut serde_json::Value)| -> PathBuf {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::copy(raw.join("slc_reference.npy"), d.join("slc_reference.npy")).unwrap();
        let mut doc = json(&raw.join("slc_reference.json"));
        edit(&mut doc);
        std::fs::write(d.join("slc_reference.json"), doc.to_string()).unwrap();
        d
    };
    fails(&dir.join("nowhere"), &["nowhere", "--reference"]);
    // An image's own slc.json is not a reference.
    fails(&slc.join("slc.json"), &["slc.json", "image_domain"]);
    // A grid moved along track: not the image's.
    let moved = edited("moved", &|d| {
        let x = d["azimuth_origin_m"].as_f64().unwrap();
        d["azimuth_origin_m"] = serde_json::json!(x + 10.0);
    });
    fails(&moved, &["slc.json", "grid", "reference"]);
    // A footprint off the grid.
    let off = edited("off", &|d| {
        d["image_domain"]["footprints"][0]["range_columns"] = serde_json::json!([0, 1_000_000]);
    });
    fails(&off, &["image_domain.footprints[0]", "grid"]);
    let zero = edited("zero", &|d| {
        d["image_domain"]["coherence_window"] = serde_json::json!([0, 16]);
    });
    fails(&zero, &["image_domain.coherence_window"]);
    // The samples replaced behind the JSON's back.
    let swapped = edited("swapped", &|_| {});
    let mut bytes = std::fs::read(swapped.join("slc_reference.npy")).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 1;
    std::fs::write(swapped.join("slc_reference.npy"), bytes).unwrap();
    fails(&swapped, &["slc_reference.npy", "digest"]);
}
