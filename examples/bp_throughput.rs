//! Exact backprojection throughput, the fast path against the reference (the loop before
//! issue 23), measured interleaved on one thread: each round forms one target's chip of the
//! `ideal` scene (as `benches/focus.rs`, group `backprojection`) with each path, and reports
//! pixel-pulse pairs per second of **process CPU time** (`CLOCK_PROCESS_CPUTIME_ID`) as well as
//! of wall time. On a shared machine the CPU time is what one core gave the run; the wall time
//! also counts the time the scheduler gave other jobs.
//!
//! Run: `cargo run --release --example bp_throughput -- 5` (rounds; default 3). The last line,
//! `chip: ROWS x COLS pixels, P pulses per pixel, K range samples, fast R pairs/CPU-s`, is what
//! `scripts/fastsar-bench` reads to time FastSAR on the same counts (`P` = pairs / pixels).

#[path = "../benches/support/chip.rs"]
mod chip;

use rustfft::FftPlanner;
use sarmoco::focus::backprojection::{self, Interpolation};
use sarmoco::scene;
use std::time::Instant;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let rounds: usize = match std::env::args().nth(1).map(|a| a.parse()) {
        None => 3,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("error: the argument is the number of rounds, a positive integer");
            std::process::exit(2);
        }
    };
    let scene = scene::load("ideal", &[]).expect("the built-in scene loads");
    let mut planner = FftPlanner::new();
    let (track, spectrum, one, pool) = chip::centre_chip(&scene, &mut planner);
    let (mut fast_cpu, mut fast_wall, mut ref_cpu, mut ref_wall) = (vec![], vec![], vec![], vec![]);
    let mut pairs = 0u64;
    for round in 0..rounds {
        let mut time = |reference: bool| {
            let (c, w) = (chip::cpu_s(), Instant::now());
            let n = pool.install(|| {
                if reference {
                    backprojection::focus_reference(
                        &spectrum,
                        &scene,
                        &track,
                        &one,
                        &mut planner,
                        Interpolation::Linear,
                    )
                } else {
                    backprojection::focus_counted(&spectrum, &scene, &track, &one, &mut planner)
                }
                .expect("backprojection runs")
                .1
            });
            (n, chip::cpu_s() - c, w.elapsed().as_secs_f64())
        };
        let (n, fc, fw) = time(false);
        let (_, rc, rw) = time(true);
        pairs = n;
        println!(
            "round {round}: fast {:.3e} pairs/CPU-s ({:.3e}/wall-s), reference {:.3e} \
             pairs/CPU-s ({:.3e}/wall-s), CPU ratio {:.1}",
            n as f64 / fc,
            n as f64 / fw,
            n as f64 / rc,
            n as f64 / rw,
            rc / fc
        );
        fast_cpu.push(fc);
        fast_wall.push(fw);
        ref_cpu.push(rc);
        ref_wall.push(rw);
    }
    let n = pairs as f64;
    let (fc, fw, rc, rw) = (
        median(&mut fast_cpu),
        median(&mut fast_wall),
        median(&mut ref_cpu),
        median(&mut ref_wall),
    );
    println!(
        "median of {rounds} rounds, one thread, {pairs} pixel-pulses per chip: fast {:.3e} \
         pairs/CPU-s ({:.3e}/wall-s), reference {:.3e} pairs/CPU-s ({:.3e}/wall-s); fast is \
         {:.1}× the reference in CPU time",
        n / fc,
        n / fw,
        n / rc,
        n / rw,
        rc / fc
    );
    let grid = backprojection::output_grid(&spectrum, &scene);
    let region = &backprojection::regions(&scene, &grid, &one)[0];
    let (rows, cols) = (region.rows.len(), region.cols.len());
    println!(
        "chip: {rows} x {cols} pixels, {} pulses per pixel, {} range samples, fast {:.4e} pairs/CPU-s",
        (n / (rows * cols) as f64).round(),
        spectrum.grid.n_rg,
        n / fc
    );
}
