//! SATA's added cost on the 4096 × 4096 `bench` strip, measured interleaved: each round times
//! the range-Doppler focus with two-step MoCo, then with SATA after it (range compression
//! included in both, as in `benches/aperture.rs`), so that both see the same machine state;
//! on a shared 2-core machine that ratio is steadier than two criterion medians taken a
//! minute apart. Prints the median of the per-round ratios `sata / second`.
//!
//! Run: `cargo run --release --example sata_ratio -- 10` (rounds; default 10).

#[path = "../benches/support/strip.rs"]
mod strip;

use rustfft::FftPlanner;
use sarmoco::focus::range_doppler::FocusWorkspace;
use sarmoco::scene::MocoOrder;
use std::time::Instant;
use strip::Strip;

fn main() {
    let rounds = strip::rounds_from_args();
    let strip = Strip::new();
    let mut planner = FftPlanner::new();
    let mut workspace = FocusWorkspace::default();
    let scenes = [MocoOrder::Second, MocoOrder::Sata].map(|order| strip.with_moco(order));
    let mut ms = [vec![], vec![]];
    let mut ratios = vec![];
    for _ in 0..rounds {
        for (scene, times) in scenes.iter().zip(ms.iter_mut()) {
            let t = Instant::now();
            std::hint::black_box(strip.focus_scene(scene, &mut workspace, &mut planner));
            times.push(t.elapsed().as_secs_f64() * 1e3);
        }
        ratios.push(ms[1].last().unwrap() / ms[0].last().unwrap());
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (second, sata, ratio) = (median(&mut ms[0]), median(&mut ms[1]), median(&mut ratios));
    println!(
        "{rounds} rounds: focus with two-step MoCo {second:.0} ms, with SATA {sata:.0} ms \
         (medians); per-round ratio sata/second median {ratio:.3}: SATA adds {:.1} %",
        100.0 * (ratio - 1.0)
    );
}
