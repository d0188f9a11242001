//! Benchmarks of the many-scatterer echo (issue 17): the per-pulse NUFFT (`echo::nufft`)
//! beside `echo::direct`, in the same run.
//!
//! - `echo_nufft/dense`: the whole true echo of `extended` at a quarter scatterer per
//!   resolution cell (about 60 000 scatterers, 1.9·10⁸ illuminated scatterer-pulses), as
//!   illuminated scatterer-pulses per second;
//! - `echo_nufft/sparse_nufft` and `echo_nufft/sparse_direct`: 300 point targets in the
//!   `ideal` scene's swath, echoed by the NUFFT (`echo.method = "nufft"`) and by the direct
//!   time-domain sum, on the same scatterers and the same track: their ratio is the speed-up.
//!
//! Run: `cargo bench --bench echo` (about 2 minutes); compare the medians within one run.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{Rng, SeedableRng};
use sarmoco::echo::{self, nufft};
use sarmoco::pipeline;
use sarmoco::scene::surface::Scatterer;
use sarmoco::scene::{self, Scene, Target};
use std::hint::black_box;

fn true_track(scene: &Scene) -> Vec<[f64; 3]> {
    pipeline::true_motion(scene)
        .expect("trajectory")
        .2
        .position_m
}

/// The scene's scatterers sorted, its true track, and the NUFFT's illuminated
/// scatterer-pulses (the throughput unit).
fn prepared(scene: &Scene) -> (Vec<[f64; 3]>, Vec<Scatterer>, u64) {
    let track = true_track(scene);
    let sorted = nufft::sorted_by_x(nufft::scene_scatterers(scene));
    let (_, stats) = nufft::synthesize(scene, &track, None, &sorted, scene.echo.tolerance);
    (track, sorted, stats.illuminated_scatterer_pulses)
}

fn bench_dense(c: &mut Criterion) {
    let scene = scene::load(
        "extended",
        &["surfaces.0.scatterers_per_cell=0.25".to_string()],
    )
    .unwrap();
    let (track, sorted, work) = prepared(&scene);
    let mut g = c.benchmark_group("echo_nufft");
    g.sample_size(10);
    g.throughput(Throughput::Elements(work));
    g.bench_function("dense", |b| {
        b.iter(|| {
            black_box(nufft::synthesize(
                &scene,
                &track,
                None,
                &sorted,
                scene.echo.tolerance,
            ))
        })
    });
    g.finish();
}

fn bench_sparse(c: &mut Criterion) {
    let mut scene = scene::load("ideal", &[]).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    scene.targets = (0..300)
        .map(|i| Target {
            name: format!("s{i}"),
            position_m: [
                rng.random_range(400.0..800.0),
                rng.random_range(8550.0..8800.0),
                0.0,
            ],
            amplitude: 1.0,
        })
        .collect();
    let (track, sorted, work) = prepared(&scene);
    let mut g = c.benchmark_group("echo_nufft");
    g.sample_size(10);
    g.throughput(Throughput::Elements(work));
    g.bench_function("sparse_nufft", |b| {
        b.iter(|| {
            black_box(nufft::synthesize(
                &scene,
                &track,
                None,
                &sorted,
                scene.echo.tolerance,
            ))
        })
    });
    g.bench_function("sparse_direct", |b| {
        b.iter(|| black_box(echo::direct(&scene, &track)))
    });
    g.finish();
}

criterion_group!(benches, bench_dense, bench_sparse);
criterion_main!(benches);
