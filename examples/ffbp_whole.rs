//! Factorised against fast exact backprojection on the whole `paper` grid
//! (`processing.bp_region = "full"`, 18 000 × 488 pixels), in one process: the echo and the
//! range compression once, then `ROUNDS` FFBP images and one exact image on all threads, wall
//! time and process CPU time of each, the ratio, and the image-wide difference of the two
//! (relative L2 over the whole grid, in dB).
//!
//! Run: `cargo run --release --example ffbp_whole -- 3` (rounds of FFBP; default 3). The
//! exact image takes some 10–20 s on two cores. `FIRST_PULSES MERGE` after the rounds try
//! other factorisations (defaults: `FfbpSettings::default()`).

// Its argument parsing and process CPU clock, not its chip.
#[allow(dead_code)]
#[path = "../benches/support/chip.rs"]
mod chip;

use rustfft::FftPlanner;
use sarmoco::focus::backprojection::{self, ffbp::FfbpSettings};
use sarmoco::{echo, pipeline, scene};
use std::time::Instant;

fn main() {
    let rounds = chip::arg(1, "ROUNDS", 3);
    let mut settings = FfbpSettings::default();
    settings.first_pulses = chip::arg(2, "FIRST_PULSES", settings.first_pulses);
    settings.merge = chip::arg(3, "MERGE", settings.merge);
    if settings.merge < 2 {
        eprintln!("error: MERGE (argument 3) must be at least 2");
        std::process::exit(2);
    }
    let paper = scene::load("paper", &["processing.bp_region=\"full\"".into()])
        .expect("the built-in scene loads");
    let mut planner = FftPlanner::new();
    let track = pipeline::true_motion(&paper)
        .expect("trajectory")
        .2
        .position_m;
    let raw = echo::synthesize(&paper, &track);
    let spectrum = pipeline::compress(&paper, &raw, &mut planner);

    let mut walls = vec![];
    let mut ffbp = None;
    for round in 0..rounds {
        let (t, c) = (Instant::now(), chip::cpu_s());
        let (slc, pairs) =
            backprojection::focus_ffbp(&spectrum, &paper, &track, &[], &mut planner, &settings)
                .expect("FFBP runs");
        let (wall, cpu) = (t.elapsed().as_secs_f64(), chip::cpu_s() - c);
        println!(
            "round {round}: FFBP {wall:.3} s wall, {cpu:.3} CPU-s, {pairs} stage-0 pairs \
             (first_pulses {}, merge {})",
            settings.first_pulses, settings.merge
        );
        walls.push(wall);
        ffbp = Some(slc);
    }
    let (t, c) = (Instant::now(), chip::cpu_s());
    let (exact, pairs) =
        backprojection::focus_counted(&spectrum, &paper, &track, &[], &mut planner)
            .expect("exact backprojection runs");
    let (wall, cpu) = (t.elapsed().as_secs_f64(), chip::cpu_s() - c);
    println!("exact: {wall:.3} s wall, {cpu:.3} CPU-s, {pairs} pairs");

    let ffbp = ffbp.expect("at least one round");
    let (mut d2, mut r2) = (0.0f64, 0.0f64);
    for (a, b) in ffbp.data.iter().zip(&exact.data) {
        d2 += (a - b).norm_sqr() as f64;
        r2 += b.norm_sqr() as f64;
    }
    walls.sort_by(f64::total_cmp);
    let median = walls[rounds / 2];
    println!(
        "whole paper grid: exact {wall:.3} s, FFBP median of {rounds} {median:.3} s (min {:.3}): \
         FFBP is {:.1}× faster (by the min {:.1}×); FFBP − exact over the whole grid {:.1} dB \
         relative L2",
        walls[0],
        wall / median,
        wall / walls[0],
        10.0 * (d2 / r2).log10()
    );
}
