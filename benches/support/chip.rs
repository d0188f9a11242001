//! What the backprojection examples share (`examples/bp_throughput.rs`,
//! `examples/ffbp_ratio.rs`, `examples/ffbp_whole.rs`): their arguments, process CPU time, and
//! a scene's centre-target chip along the true track, range compressed.

use rustfft::FftPlanner;
use sarmoco::focus::backprojection::ChipCentre;
use sarmoco::focus::range_compression::RangeSpectrum;
use sarmoco::scene::Scene;
use sarmoco::{echo, pipeline};

/// Positive integer argument `i` of the command line, else `default`; a bad one is a one-line
/// error naming it (`name`) and exit code 2. Not every example that shares this file uses it.
#[allow(dead_code)]
pub fn arg(i: usize, name: &str, default: usize) -> usize {
    match std::env::args().nth(i).map(|a| a.parse::<usize>()) {
        None => default,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("error: {name} (argument {i}) must be a positive integer");
            std::process::exit(2);
        }
    }
}

/// CPU seconds used by this process so far (`CLOCK_PROCESS_CPUTIME_ID`; NaN where it fails).
pub fn cpu_s() -> f64 {
    #[cfg(target_os = "linux")]
    {
        let mut t = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: a valid clock id and a valid out-pointer.
        let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
        if rc == 0 {
            return t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9;
        }
    }
    f64::NAN
}

/// The true track, the range spectra and the chip centre of `scene`'s second target (the
/// centre one of `ideal`), and a one-thread pool to time them on.
pub fn centre_chip(
    scene: &Scene,
    planner: &mut FftPlanner<f32>,
) -> (
    Vec<[f64; 3]>,
    RangeSpectrum,
    [ChipCentre; 1],
    rayon::ThreadPool,
) {
    let track = pipeline::true_motion(scene)
        .expect("trajectory")
        .2
        .position_m;
    let raw = echo::synthesize(scene, &track);
    let spectrum = pipeline::compress(scene, &raw, planner);
    let expected = pipeline::expected_targets(scene);
    let one = [ChipCentre {
        azimuth_m: expected[1].azimuth_m,
        slant_range_m: expected[1].slant_range_m,
    }];
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    (track, spectrum, one, pool)
}
