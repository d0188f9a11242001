//! Factorised backprojection against fast exact backprojection on the same grid, measured
//! interleaved on one thread in process CPU time: each round forms the `ideal` scene's centre
//! target's chip widened to ±200 m of azimuth (1601 × 70 pixels, as `benches/focus.rs`
//! `backprojection/wide_chip_*`) by both, and the FFBP image's difference from the exact one
//! (relative L2 over the chip) is printed once.
//!
//! Run: `cargo run --release --example ffbp_ratio -- 3` (rounds; default 3), optionally with
//! `FIRST_PULSES MERGE` after the rounds to try other factorisations (defaults:
//! `FfbpSettings::default()`), `reference` (or `-`) after those to run FFBP's slow reference
//! kernels (or not), and `OVERSAMPLING TAPS` after that (e.g. `-- 3 16 2 - 1.5 12`).

#[path = "../benches/support/chip.rs"]
mod chip;

use rustfft::FftPlanner;
use sarmoco::focus::backprojection::{self, ffbp::FfbpKernels, ffbp::FfbpSettings};
use sarmoco::scene;

fn main() {
    let rounds = chip::arg(1, "the number of rounds", 3);
    let mut settings = FfbpSettings::default();
    settings.first_pulses = chip::arg(2, "FIRST_PULSES", settings.first_pulses);
    settings.merge = chip::arg(3, "MERGE", settings.merge);
    if std::env::args().nth(4).as_deref() == Some("reference") {
        settings.kernels = FfbpKernels::Reference;
    }
    if let Some(q) = std::env::args().nth(5) {
        settings.oversampling = q.parse().unwrap_or_else(|_| {
            eprintln!("error: OVERSAMPLING (argument 5) must be a number");
            std::process::exit(2);
        });
        settings.taps = 2 * chip::arg(6, "TAPS", settings.taps).div_ceil(2);
    }
    if settings.merge < 2 {
        eprintln!("error: MERGE (argument 3) must be at least 2");
        std::process::exit(2);
    }
    let wide = scene::load(
        "ideal",
        &[
            "processing.bp_region=\"chips\"".into(),
            "processing.bp_chip_azimuth_m=200".into(),
        ],
    )
    .expect("the built-in scene loads");
    let mut planner = FftPlanner::new();
    let (track, spectrum, one, pool) = chip::centre_chip(&wide, &mut planner);
    let (mut exact_cpu, mut ffbp_cpu) = (vec![], vec![]);
    for round in 0..rounds {
        let c = chip::cpu_s();
        let (exact, pairs) = pool
            .install(|| backprojection::focus_counted(&spectrum, &wide, &track, &one, &mut planner))
            .expect("exact backprojection runs");
        let e = chip::cpu_s() - c;
        let c = chip::cpu_s();
        let (fast, _) = pool
            .install(|| {
                backprojection::focus_ffbp(&spectrum, &wide, &track, &one, &mut planner, &settings)
            })
            .expect("FFBP runs");
        let f = chip::cpu_s() - c;
        if round == 0 {
            let (mut d2, mut r2) = (0.0f64, 0.0f64);
            for (a, b) in fast.data.iter().zip(&exact.data) {
                d2 += (a - b).norm_sqr() as f64;
                r2 += b.norm_sqr() as f64;
            }
            println!(
                "first_pulses {} merge {} oversampling {} taps {}: FFBP − exact, relative L2 \
                 {:.1} dB; exact {pairs} pairs",
                settings.first_pulses,
                settings.merge,
                settings.oversampling,
                settings.taps,
                10.0 * (d2 / r2).log10()
            );
        }
        println!(
            "round {round}: exact {e:.3} CPU-s, FFBP {f:.3} CPU-s, ratio {:.2}",
            e / f
        );
        exact_cpu.push(e);
        ffbp_cpu.push(f);
    }
    exact_cpu.sort_by(f64::total_cmp);
    ffbp_cpu.sort_by(f64::total_cmp);
    let (e, f) = (exact_cpu[rounds / 2], ffbp_cpu[rounds / 2]);
    println!(
        "median of {rounds} rounds, one thread, 1601 × 70 pixels: exact {e:.3} CPU-s, FFBP {f:.3} \
         CPU-s: FFBP is {:.1}× faster",
        e / f
    );
}
