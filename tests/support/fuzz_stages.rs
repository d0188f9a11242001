//! The stage-file fuzz targets' bodies, shared by `fuzz/` (cargo-fuzz, nightly) and the
//! seeded mutation fuzzer of `tests/fuzz_stages.rs` (stable Rust).
//!
//! Four readers, each fed arbitrary bytes through the files `focus` and `score` read:
//! - [`raw`]: `raw.json` + `raw.npy` through `stages::read_raw`, and a directory that reads
//!   is focused along its `truth.csv`;
//! - [`track`]: a track CSV through `read_track_csv` and `stages::track_at_pulses` (with the
//!   bounds check `focus` applies);
//! - [`targets`]: `targets.json` through `read_targets_json`;
//! - [`slc`]: `slc.json` + `slc.npy` through `stages::score`.
//!
//! The contract: each returns, with a result or a one-line error; a panic is a finding. What
//! is accepted must be usable: a raw strip and a track that read are finite, a score report
//! serialises. The corpus the mutations start from is `tests/corpus/stages/`, the output of
//! `simulate` and `focus` on `tests/corpus/tiny.toml` (200 pulses × 54 samples).
#![allow(dead_code)]

use sarmoco::output::products as p;
use sarmoco::scene::{Navigation, Strategy};
use sarmoco::stages;
use std::path::{Path, PathBuf};

/// The repository root: the manifest's directory, or its parent for the `fuzz/` crate.
fn root() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    if dir.join("tests/corpus").exists() {
        dir.to_path_buf()
    } else {
        dir.parent().unwrap_or(dir).to_path_buf()
    }
}

/// The stored corpus.
pub fn corpus_dir() -> PathBuf {
    root().join("tests/corpus/stages")
}

pub fn corpus(name: &str) -> Vec<u8> {
    std::fs::read(corpus_dir().join(name)).expect("the corpus file")
}

/// Where cargo-fuzz's single input is split into the two files of a stage.
pub const SPLIT: &[u8] = b"\n--next-file--\n";

/// `data` as two files: before and after the first [`SPLIT`] (the second empty if none).
pub fn split(data: &[u8]) -> (&[u8], &[u8]) {
    match data.windows(SPLIT.len()).position(|w| w == SPLIT) {
        Some(i) => (&data[..i], &data[i + SPLIT.len()..]),
        None => (data, &[]),
    }
}

fn line(e: &str) {
    assert!(!e.contains('\n'), "a multi-line error: {e}");
    assert!(!e.is_empty(), "an empty error");
}

/// A scratch directory per process and thread, reused across inputs.
pub fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "sarmoco-fuzz-{tag}-{}-{:?}",
        std::process::id(),
        std::thread::current().id()
    ));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// `raw.json` and `raw.npy` (with the corpus `truth.csv`) read, and focused if they read.
pub fn raw(dir: &Path, json: &[u8], npy: &[u8]) {
    std::fs::write(dir.join(p::RAW_JSON), json).unwrap();
    std::fs::write(dir.join(p::RAW_NPY), npy).unwrap();
    std::fs::write(dir.join(p::TRUTH_CSV), corpus(p::TRUTH_CSV)).unwrap();
    match stages::read_raw(dir) {
        Err(e) => line(&e.to_string()),
        Ok(input) => {
            assert!(
                input
                    .raw
                    .data
                    .iter()
                    .all(|s| s.re.is_finite() && s.im.is_finite()),
                "a raw strip with non-finite samples was accepted"
            );
            // Only a small grid is focused: a mutated scene section that still matches a
            // mutated array is a valid input, but not one to spend the fuzzer's time on.
            if input.raw.data.len() <= 1 << 16 {
                let truth = Strategy {
                    navigation: Navigation::Truth,
                    autofocus: sarmoco::scene::Autofocus::None,
                    focuser: sarmoco::scene::Focuser::RangeDoppler,
                };
                match stages::focus(&input, &stages::TrackSource::Estimate(truth), None) {
                    Err(e) => line(&e.to_string()),
                    Ok(f) => assert!(
                        f.slc
                            .data
                            .iter()
                            .all(|s| s.re.is_finite() && s.im.is_finite()),
                        "focus returned a non-finite SLC"
                    ),
                }
            }
        }
    }
}

/// A track CSV, read and interpolated to the corpus scene's pulses.
pub fn track(dir: &Path, csv: &[u8]) {
    let path = dir.join("track.csv");
    std::fs::write(&path, csv).unwrap();
    let scene = tiny_scene();
    let g = scene.data_grid();
    let pulses = sarmoco::numerics::sampling::pulse_times_s(g.n_az, g.prf_hz);
    match stages::track_at_pulses(&path, &pulses) {
        Err(e) => line(&e.to_string()),
        Ok(t) => {
            assert_eq!(t.t_s.len(), pulses.len());
            match stages::checks::check_track_bounds(&path, &t, &scene) {
                Err(e) => line(&e.to_string()),
                Ok(()) => assert!(
                    t.position_m.iter().flatten().all(|v| v.is_finite()),
                    "an accepted track is not finite"
                ),
            }
        }
    }
}

/// `targets.json`.
pub fn targets(dir: &Path, json: &[u8]) {
    let path = dir.join("targets.json");
    std::fs::write(&path, json).unwrap();
    match p::read_targets_json(&path) {
        Err(e) => line(&e.to_string()),
        Ok(list) => {
            for t in &list {
                assert!(t.azimuth_m.is_finite() && t.slant_range_m > 0.0);
                assert!(!t.name.contains(['/', '\n']), "name {:?} accepted", t.name);
            }
        }
    }
}

/// `slc.json` + `slc.npy` (with the corpus `track.csv`), scored against the corpus targets.
pub fn slc(dir: &Path, json: &[u8], npy: &[u8]) {
    std::fs::write(dir.join(p::SLC_JSON), json).unwrap();
    std::fs::write(dir.join(p::SLC_NPY), npy).unwrap();
    std::fs::write(dir.join(p::TRACK_CSV), corpus(p::TRACK_CSV)).unwrap();
    let targets = dir.join("targets.json");
    std::fs::write(&targets, corpus("targets.json")).unwrap();
    // Scoring costs (chip_size · upsample)² per target: a mutated slc.json may ask for 16384²
    // (a valid request, as for a scene), which is not what the fuzzer should spend time on.
    match p::read_slc_json(&dir.join(p::SLC_JSON)) {
        Err(e) => return line(&e.to_string()),
        Ok(m) if m.quality.chip_size * m.quality.upsample > 128 => return,
        Ok(_) => {}
    }
    let truth = corpus_dir().join(p::TRUTH_CSV);
    match stages::score(dir, &targets, Some(&truth), None) {
        Err(e) => line(&e.to_string()),
        Ok(r) => {
            serde_json::to_string(&r).expect("a score report serialises");
        }
    }
}

fn tiny_scene() -> sarmoco::scene::Scene {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/tiny.toml"),
    )
    .expect("tiny.toml");
    sarmoco::scene::from_str(&text, &[]).expect("tiny.toml validates")
}
