//! Benchmark of SATA (`processing.moco = "sata"`, `moco::aperture`) on the 4096 × 4096 `bench`
//! strip with metre-scale motion (issue 18): the range-Doppler focus with two-step MoCo
//! (`focus_second`) beside the same focus with SATA after it (`focus_sata`), in the same run,
//! each from the raw echo (range compression included, as `benches/focus.rs` times it). The
//! added cost is `focus_sata / focus_second − 1`; the issue bounds it by 50 %.
//!
//! Run: `cargo bench --bench aperture` (about 2 minutes); compare the medians within one run.

use criterion::{Criterion, criterion_group, criterion_main};

#[path = "support/strip.rs"]
mod strip;
use rustfft::FftPlanner;
use sarmoco::focus::range_doppler;
use sarmoco::scene::MocoOrder;
use std::hint::black_box;
use strip::Strip;

fn bench_sata(c: &mut Criterion) {
    let strip = Strip::new();
    let mut g = c.benchmark_group("range_doppler_4096_sata");
    g.sample_size(10);
    g.measurement_time(std::time::Duration::from_secs(40));
    for (name, order) in [
        ("focus_second", MocoOrder::Second),
        ("focus_sata", MocoOrder::Sata),
    ] {
        let scene = strip.with_moco(order);
        g.bench_function(name, |b| {
            let mut planner = FftPlanner::new();
            let mut workspace = range_doppler::FocusWorkspace::default();
            b.iter(|| black_box(strip.focus_scene(&scene, &mut workspace, &mut planner)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_sata);
criterion_main!(benches);
