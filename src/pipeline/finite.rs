//! # Non-finite values at the stage boundaries
//!
//! Validation bounds every key (`scene::validate`), but a combination of valid keys can still
//! overflow `Complex<f32>` samples (≈ 3.4e38) or a geometry product, and NaN spreads silently
//! through FFTs: one NaN sample of the raw strip makes its whole range line NaN, and the
//! azimuth transform makes the whole image NaN, which scoring would report as "no signal".
//! So each stage's output is checked where it is handed on (raw echoes, range spectra, track,
//! SLC), and the error says which stage went non-finite, where first, and which keys of the
//! scene most likely caused it.

use crate::scene::Scene;
use num_complex::Complex32;

/// The first non-finite sample of `data` (row-major, `n_cols` columns) and how many there are.
pub fn first_non_finite(data: &[Complex32], n_cols: usize) -> Option<(usize, usize, usize)> {
    let bad = |s: &Complex32| !(s.re.is_finite() && s.im.is_finite());
    // Chunks with a branch-free test first: the raw strip alone is 10⁸ samples, and an
    // early-exit scan of each sample does not vectorise. A float is not finite exactly when
    // its exponent bits are all ones.
    const CHUNK: usize = 1024;
    let any_bad = |chunk: &[Complex32]| {
        chunk.iter().fold(0u32, |acc, s| {
            let e = |x: f32| u32::from(x.to_bits() & 0x7f80_0000 == 0x7f80_0000);
            acc | e(s.re) | e(s.im)
        }) != 0
    };
    let chunk = data.chunks(CHUNK).position(any_bad)?;
    let first = chunk * CHUNK + data[chunk * CHUNK..].iter().position(bad)?;
    let count = data[first..].iter().filter(|s| bad(s)).count();
    let n = n_cols.max(1);
    Some((first / n, first % n, count))
}

/// The keys most likely behind a non-finite result, from the values that are largest for
/// their kind: a huge target amplitude, a very low SNR, large motion. Always ends with the
/// fallback advice.
pub fn likely_keys(scene: &Scene) -> String {
    let mut keys = Vec::new();
    if let Some((i, t)) = scene
        .targets
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.amplitude.total_cmp(&b.1.amplitude))
        && t.amplitude > 1e15
    {
        keys.push(format!("targets[{i}].amplitude = {:e}", t.amplitude));
    }
    if let Some(snr) = scene.noise.snr_db
        && snr < -100.0
    {
        keys.push(format!("noise.snr_db = {snr}"));
    }
    let bound_m = scene.motion_bound_m();
    if bound_m > 1e3 {
        keys.push(format!(
            "the motion (bound {bound_m:.3e} m: motion.*.amplitude_m, motion.turbulence_std_m)"
        ));
    }
    if keys.is_empty() {
        "no key stands out: check the scene's largest and smallest values".to_string()
    } else {
        format!("likely cause: {}", keys.join(", "))
    }
}

/// Refuses a stage output with a non-finite sample: `what` names the stage's product, e.g.
/// "the raw echoes" or "the SLC of imu+geostar", `rows`/`cols` what its axes are.
pub fn check_samples(
    what: &str,
    data: &[Complex32],
    n_cols: usize,
    axes: (&str, &str),
    scene: &Scene,
) -> Result<(), String> {
    match first_non_finite(data, n_cols) {
        None => Ok(()),
        Some((row, col, count)) => Err(format!(
            "{what} hold {count} non-finite samples (first at {} {row}, {} {col}): {}; give \
             physical values",
            axes.0,
            axes.1,
            likely_keys(scene)
        )),
    }
}

/// Refuses a track with a non-finite position.
pub fn check_track(what: &str, t_s: &[f64], position_m: &[[f64; 3]]) -> Result<(), String> {
    let bad = position_m
        .iter()
        .zip(t_s)
        .position(|(p, t)| !(t.is_finite() && p.iter().all(|v| v.is_finite())));
    match bad {
        None => Ok(()),
        Some(i) => Err(format!(
            "{what} is not finite at pulse {i} (t = {} s): a sensor or motion key is beyond \
             what the estimator can represent; give physical values",
            t_s[i]
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::first_non_finite;
    use num_complex::Complex32;

    /// The chunked scan finds what a plain scan finds: the first non-finite sample and their
    /// count, on either part, at chunk edges, and for each kind of non-finite value.
    #[test]
    fn the_chunked_scan_finds_the_first_non_finite_sample() {
        let n = 5000;
        for &at in &[0, 1, 1023, 1024, 1025, 3071, n - 1] {
            for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
                for on_re in [true, false] {
                    let mut data = vec![Complex32::new(1.0, f32::MAX); n];
                    let s = if on_re {
                        Complex32::new(bad, 0.0)
                    } else {
                        Complex32::new(0.0, bad)
                    };
                    data[at] = s;
                    data[n - 1 - (n - 1 - at) / 2] = s;
                    let count = if at == n - 1 - (n - 1 - at) / 2 { 1 } else { 2 };
                    assert_eq!(
                        first_non_finite(&data, 100),
                        Some((at / 100, at % 100, count)),
                        "a {bad} at {at}"
                    );
                }
            }
        }
        let clean = vec![Complex32::new(f32::MIN_POSITIVE, -f32::MAX); n];
        assert_eq!(first_non_finite(&clean, 100), None);
        assert_eq!(first_non_finite(&[], 100), None);
    }
}
