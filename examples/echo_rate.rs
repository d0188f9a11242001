//! The NUFFT echo's throughput, illuminated scatterer-pulses per second, on one thread and on
//! all: the `echo_nufft/dense` workload of `benches/echo.rs` (the whole true echo of
//! `extended` at a quarter scatterer per resolution cell). One thread's rate is steadier than
//! criterion's wall-clock median on a shared machine, and the ratio of two builds' one-thread
//! rates, taken alternately, is how a change to the spreading loop is judged before the bench.
//!
//! Run: `cargo run --release --example echo_rate -- 3` (rounds; default 3); a second argument
//! `one` times one thread only. It also prints a hash of the echo's bits, so that a change
//! meant to give the same bits can be seen to.

use sarmoco::echo::nufft;
use sarmoco::pipeline;
use sarmoco::scene;
use std::time::Instant;

/// This process's CPU time (user and system), s, from `/proc/self/stat` (Linux; clock ticks of
/// 10 ms): the work per CPU-second is steadier than per wall-second when other jobs share the
/// cores.
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after_name = stat.rsplit(')').next().unwrap_or("");
    let fields: Vec<f64> = after_name
        .split_whitespace()
        .map(|f| f.parse().unwrap_or(0.0))
        .collect();
    // utime and stime are fields 14 and 15 of the whole line, 12 and 13 after the name.
    (fields.get(11).unwrap_or(&0.0) + fields.get(12).unwrap_or(&0.0)) / 100.0
}

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("rounds: a whole number"))
        .unwrap_or(3);
    let scene = scene::load(
        "extended",
        &["surfaces.0.scatterers_per_cell=0.25".to_string()],
    )
    .expect("the built-in extended scene");
    let track = pipeline::true_motion(&scene)
        .expect("trajectory")
        .2
        .position_m;
    let sorted = nufft::sorted_by_x(nufft::scene_scatterers(&scene));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let only_one = std::env::args().nth(2).as_deref() == Some("one");
    let mut hash = None;
    for (label, pool) in [("1 thread", Some(&one)), ("all threads", None)] {
        if only_one && pool.is_none() {
            break;
        }
        let mut rates = vec![];
        let mut cpu_rates = vec![];
        for _ in 0..rounds {
            let (t, cpu) = (Instant::now(), cpu_s());
            let (raw, stats) = match pool {
                Some(p) => p.install(|| {
                    nufft::synthesize(&scene, &track, None, &sorted, scene.echo.tolerance)
                }),
                None => nufft::synthesize(&scene, &track, None, &sorted, scene.echo.tolerance),
            };
            // FNV-1a over the samples' bits.
            hash.get_or_insert_with(|| {
                raw.data.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
                    let bits = (u64::from(v.re.to_bits()) << 32) | u64::from(v.im.to_bits());
                    (h ^ bits).wrapping_mul(0x0100_0000_01b3)
                })
            });
            let work = stats.illuminated_scatterer_pulses as f64;
            rates.push(work / t.elapsed().as_secs_f64());
            cpu_rates.push(work / (cpu_s() - cpu));
        }
        rates.sort_by(f64::total_cmp);
        cpu_rates.sort_by(f64::total_cmp);
        println!(
            "{label}: median {:.3e} illuminated scatterer-pulses/s over {rounds} rounds (best \
             {:.3e}); per CPU-second {:.3e}",
            rates[rounds / 2],
            rates[rounds - 1],
            cpu_rates[rounds / 2]
        );
    }
    println!(
        "echo bits: FNV-1a {:016x}",
        hash.expect("one round at least")
    );
}
