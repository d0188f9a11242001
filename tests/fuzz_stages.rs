//! A seeded mutation fuzzer over the stage-file readers (issue 25), on stable Rust.
//!
//! Each target starts from its stored corpus (`tests/corpus/stages/`, the files of `simulate`
//! and `focus` on `tests/corpus/tiny.toml`) and feeds mutated copies to the bodies in
//! `tests/support/fuzz_stages.rs`, which the cargo-fuzz targets in `fuzz/` share. The
//! mutations are those of a byte fuzzer (bit flips, interesting bytes, deletions,
//! duplications, truncation) and of a format-aware one (a number replaced by a token such as
//! `1e308`, `NaN`, `-0`, `18446744073709551616`; JSON and CSV punctuation; a byte-order
//! mark), one to four per input, from a ChaCha8 stream seeded per target and iteration, so a
//! finding is reproduced by its (target, seed, iteration).
//!
//! `cargo test` runs [`DEFAULT_ITERS`] inputs per target. For a long run:
//!
//! ```sh
//! SARMOCO_FUZZ_SECONDS=60 cargo test --release --test fuzz_stages -- --ignored --nocapture
//! ```
//!
//! (`SARMOCO_FUZZ_ITERS=N` bounds the count instead; `SARMOCO_FUZZ_SEED` changes the seed.)

mod support {
    pub mod fuzz_stages;
}
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::{Duration, Instant};
use support::fuzz_stages as body;

/// Inputs per target in the default test run.
const DEFAULT_ITERS: usize = 150;

const TOKENS: &[&[u8]] = &[
    b"1e308",
    b"-1e308",
    b"1e309",
    b"NaN",
    b"nan",
    b"inf",
    b"-0",
    b"0",
    b"-1",
    b"18446744073709551616",
    b"9223372036854775807",
    b"4294967296",
    b"null",
    b"true",
    b"\"\"",
    b"[]",
    b"{}",
    b"\"x\":1,",
    b",",
    b"\n",
    b"\r\n",
    b"\"",
    b"#",
    b"\xef\xbb\xbf",
    b"t_s",
    b"x_m",
    b"'<c16'",
    b"'>c8'",
    b"(1, 2, 3)",
    b"True",
    b"../",
    b"\xff\xfe",
];

fn is_num(b: u8) -> bool {
    b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-')
}

/// One to four mutations of `input`.
fn mutate(rng: &mut ChaCha8Rng, input: &[u8]) -> Vec<u8> {
    let mut v = input.to_vec();
    for _ in 0..rng.random_range(1..=4) {
        let n = v.len();
        let at = if n == 0 { 0 } else { rng.random_range(0..n) };
        match rng.random_range(0..8) {
            0 if n > 0 => v[at] ^= 1 << rng.random_range(0..8),
            1 if n > 0 => {
                const BYTES: &[u8] = b"\0\xff\"{}[],\n-9e:'";
                v[at] = BYTES[rng.random_range(0..BYTES.len())];
            }
            2 if n > 0 => {
                let len = rng.random_range(1..=16.min(n - at));
                v.drain(at..at + len);
            }
            3 if n > 0 => {
                let len = rng.random_range(1..=64.min(n - at));
                let piece = v[at..at + len].to_vec();
                v.splice(at..at, piece);
            }
            4 => {
                let t = TOKENS[rng.random_range(0..TOKENS.len())];
                v.splice(at..at, t.iter().copied());
            }
            5 => {
                // A number replaced by a token: the format-aware mutation.
                if let Some(start) = (at..n).chain(0..at).find(|&i| v[i].is_ascii_digit()) {
                    let mut end = start;
                    while end < n && is_num(v[end]) {
                        end += 1;
                    }
                    let t = TOKENS[rng.random_range(0..12)];
                    v.splice(start..end, t.iter().copied());
                }
            }
            6 if n > 0 => v.truncate(at),
            _ if n > 0 => {
                // The .npy header is where a binary file is parsed: mutate it more often.
                let h = rng.random_range(0..n.min(128));
                v[h] = rng.random();
            }
            _ => {}
        }
    }
    v
}

#[derive(Clone, Copy, Debug)]
enum Target {
    Raw,
    Track,
    Targets,
    Slc,
}

/// Runs `count` inputs (or until `until`) of `target`; returns how many ran.
fn fuzz(target: Target, seed: u64, count: usize, until: Option<Instant>) -> usize {
    let dir = body::scratch(&format!("{target:?}"));
    let (first, second) = match target {
        Target::Raw => (body::corpus("raw.json"), body::corpus("raw.npy")),
        Target::Track => (body::corpus("track.csv"), Vec::new()),
        Target::Targets => (body::corpus("targets.json"), Vec::new()),
        Target::Slc => (body::corpus("slc.json"), body::corpus("slc.npy")),
    };
    let mut ran = 0;
    for i in 0..count {
        if until.is_some_and(|t| Instant::now() >= t) {
            break;
        }
        let mut rng =
            ChaCha8Rng::seed_from_u64(seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        // Mutate one of the two files (or both), keeping the other as stored.
        let which = rng.random_range(0..3);
        let a = if which != 1 {
            mutate(&mut rng, &first)
        } else {
            first.clone()
        };
        let b = if which != 0 && !second.is_empty() {
            mutate(&mut rng, &second)
        } else {
            second.clone()
        };
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| match target {
            Target::Raw => body::raw(&dir, &a, &b),
            Target::Track => body::track(&dir, &a),
            Target::Targets => body::targets(&dir, &a),
            Target::Slc => body::slc(&dir, &a, &b),
        }));
        if result.is_err() {
            let keep =
                std::env::temp_dir().join(format!("sarmoco-fuzz-finding-{target:?}-{seed}-{i}"));
            std::fs::write(&keep, [a.as_slice(), body::SPLIT, b.as_slice()].concat()).unwrap();
            panic!(
                "{target:?}: seed {seed}, input {i} panicked; input kept in {}",
                keep.display()
            );
        }
        ran += 1;
    }
    let _ = std::fs::remove_dir_all(&dir);
    ran
}

fn seed() -> u64 {
    std::env::var("SARMOCO_FUZZ_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(25)
}

const TARGETS: [Target; 4] = [Target::Raw, Target::Track, Target::Targets, Target::Slc];

#[test]
fn stage_readers_survive_mutated_corpora() {
    for t in TARGETS {
        assert_eq!(fuzz(t, seed(), DEFAULT_ITERS, None), DEFAULT_ITERS);
    }
}

/// The stored corpus itself is accepted by every reader: the mutations start from valid files.
#[test]
fn the_stored_corpus_reads() {
    let dir = body::scratch("corpus");
    sarmoco::stages::read_raw(&body::corpus_dir()).expect("raw.json + raw.npy read");
    body::raw(&dir, &body::corpus("raw.json"), &body::corpus("raw.npy"));
    let targets = body::corpus_dir().join("targets.json");
    let truth = body::corpus_dir().join("truth.csv");
    sarmoco::stages::score(&body::corpus_dir(), &targets, Some(&truth), None)
        .expect("the SLC scores");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
#[ignore = "long: SARMOCO_FUZZ_SECONDS=60 or SARMOCO_FUZZ_ITERS=N"]
fn fuzz_stage_readers_long() {
    let secs: Option<u64> = std::env::var("SARMOCO_FUZZ_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok());
    let iters: usize = std::env::var("SARMOCO_FUZZ_ITERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(usize::MAX);
    let only = std::env::var("SARMOCO_FUZZ_TARGET").ok();
    for t in TARGETS {
        if only
            .as_deref()
            .is_some_and(|o| !format!("{t:?}").eq_ignore_ascii_case(o))
        {
            continue;
        }
        let start = Instant::now();
        let until = secs.map(|s| start + Duration::from_secs(s));
        let ran = fuzz(
            t,
            seed(),
            iters,
            until.or(Some(start + Duration::from_secs(60))),
        );
        println!(
            "{t:?}: {ran} inputs in {:.1} s (seed {}), no finding",
            start.elapsed().as_secs_f64(),
            seed()
        );
    }
}
