//! The range-Doppler focus of the 4096 × 4096 `bench` strip against its FFT floor, measured
//! interleaved: each round times the floor's rustfft passes, then range compression plus the
//! focus, so that both see the same machine state. On a shared 2-core machine, whose speed
//! drifts by tens of percent from minute to minute, that ratio is steadier than the ratio of
//! two criterion medians taken a minute apart. The passes and the set-up are those of
//! `benches/focus.rs` (`range_doppler_4096/focus` and `fft_floor`).
//!
//! Run: `cargo run --release --example focus_ratio -- 20` (rounds; default 10).

use num_complex::Complex32;
use rustfft::FftPlanner;
use sarmoco::focus::fft::{self, fft_rows};
use sarmoco::focus::{range_compression, range_doppler};
use sarmoco::moco::MocoGeometry;
use sarmoco::{echo, pipeline, scene};
use std::time::Instant;

fn main() {
    let rounds: usize = match std::env::args().nth(1).map(|a| a.parse()) {
        None => 10,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("error: the argument is the number of rounds, a positive integer");
            std::process::exit(2);
        }
    };
    // Metre-scale motion so that both MoCo steps do real work, as in the bench.
    let scene = scene::load(
        "bench",
        &["motion.cross_track=[{amplitude_m = 3.0, frequency_hz = 0.1}, {amplitude_m = 2.0, frequency_hz = 0.4}]".into()],
    )
    .expect("the built-in bench scene loads");
    let track = pipeline::true_motion(&scene)
        .expect("the bench trajectory")
        .2
        .position_m;
    let raw = echo::synthesize(&scene, &track);
    let grid = raw.grid;
    let geometry = MocoGeometry::new(&scene, track);
    let (first, last) = range_doppler::swath_columns(
        &scene,
        grid.n_rg,
        grid.fast_time_start_s,
        grid.sample_rate_hz,
    );
    let n_keep = last - first + 1;
    let mut planner = FftPlanner::new();
    let n_band = range_compression::matched_filter(
        &scene.radar,
        &scene.processing.range_window,
        scene.processing.range_filter,
        &grid,
        &mut planner,
    )
    .iter()
    .filter(|h| **h != Complex32::new(0.0, 0.0))
    .count();
    let rg_f = planner.plan_fft_forward(grid.n_rg);
    let rg_i = planner.plan_fft_inverse(grid.n_rg);
    let az_f = planner.plan_fft_forward(grid.n_az);
    let az_i = planner.plan_fft_inverse(grid.n_az);
    let mut floor_data = raw.data.clone();
    let mut workspace = range_doppler::FocusWorkspace::default();
    let (mut floors, mut focuses, mut ratios) = (vec![], vec![], vec![]);
    for _ in 0..rounds {
        let t = Instant::now();
        fft_rows(&mut floor_data, &rg_f);
        fft_rows(&mut floor_data[..n_band * grid.n_az], &az_f);
        fft_rows(&mut floor_data, &rg_i);
        let kept = &mut floor_data[..n_keep * grid.n_az];
        fft_rows(kept, &az_i);
        fft_rows(kept, &az_f);
        fft_rows(kept, &az_i);
        let floor_ms = t.elapsed().as_secs_f64() * 1e3;
        // The raw copy outside the timing, through `fft::zeroed` as the pipeline's echo is.
        let mut data = fft::zeroed(raw.data.len());
        data.copy_from_slice(&raw.data);
        let copy = echo::RawEcho { grid, data };
        let t = Instant::now();
        let spectrum = range_compression::compress_owned(
            copy,
            &scene.radar,
            &scene.processing.range_window,
            scene.processing.range_filter,
            &mut planner,
        );
        let slc = range_doppler::focus_estimated(
            &spectrum,
            &scene,
            Some(&geometry),
            &mut workspace,
            &mut planner,
        );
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
