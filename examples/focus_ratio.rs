//! The range-Doppler focus of the 4096 × 4096 `bench` strip against its FFT floor, measured
//! interleaved: each round times the floor's rustfft passes, then range compression plus the
//! focus, so that both see the same machine state. On a shared 2-core machine, whose speed
//! drifts by tens of percent from minute to minute, that ratio is steadier than the ratio of
//! two criterion medians taken a minute apart. The passes and the set-up are those of
//! `benches/focus.rs` (`range_doppler_4096/focus` and `fft_floor`), from the same file,
//! `benches/support/strip.rs`.
//!
//! Run: `cargo run --release --example focus_ratio -- 20` (rounds; default 10).

#[path = "../benches/support/strip.rs"]
mod strip;

use rustfft::FftPlanner;
use sarmoco::focus::range_doppler::FocusWorkspace;
use std::time::Instant;
use strip::Strip;

fn main() {
    let rounds: usize = match std::env::args().nth(1).map(|a| a.parse()) {
        None => 10,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("error: the argument is the number of rounds, a positive integer");
            std::process::exit(2);
        }
    };
    let strip = Strip::new();
    let mut planner = FftPlanner::new();
    let plans = strip.floor_plans(&mut planner);
    let mut floor_data = strip.raw.data.clone();
    let mut workspace = FocusWorkspace::default();
    let (mut floors, mut focuses, mut ratios) = (vec![], vec![], vec![]);
    for _ in 0..rounds {
        let t = Instant::now();
        strip.floor(&mut floor_data, &plans);
        let floor_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let slc = strip.focus(&mut workspace, &mut planner);
        let focus_ms = t.elapsed().as_secs_f64() * 1e3;
        std::hint::black_box(slc);
        floors.push(floor_ms);
        focuses.push(focus_ms);
        ratios.push(focus_ms / floor_ms);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    println!(
        "{rounds} rounds: fft_floor median {:.1} ms, focus median {:.1} ms; \
         focus / floor per round: median {:.2}, min {:.2}, max {:.2}",
        median(&mut floors),
        median(&mut focuses),
        median(&mut ratios),
        ratios[0],
        ratios[ratios.len() - 1],
    );
}
