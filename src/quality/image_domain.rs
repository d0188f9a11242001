//! # Image-domain scoring of extended scenes against the motion-free reference
//!
//! For a distributed scene the point-target metrics say little: motion error shows as smeared
//! texture, lost contrast and decorrelation. Each strategy's SLC `a` is compared with the
//! `reference` SLC `b` (the same scatterers echoed along the nominal track and focused with no
//! motion error), pixel for pixel on the same grid:
//! Every score is taken over the **clutter footprint**: the pixels that the scene's surfaces
//! cover ([`Footprint`], one rectangle per surface on the image grid). A strip is mostly
//! empty around a map (the `extended` scene's map fills 13 % of its windows): averaged over
//! the whole strip, the coherence mostly measured windows that hold only sidelobe leakage and
//! numerical noise, and `truth` scored 0.39 against 0.994 over the clutter itself.
//! - **coherence**: over non-overlapping windows of `w_az × w_rg` pixels (`coherence_window`,
//!   default 16 × 16) on the image grid, `γ = |Σ a b*| / √(Σ|a|² Σ|b|²)`; its mean over the
//!   windows that lie wholly inside one surface's footprint and where both images have energy,
//!   and the map of `γ` per window (NaN elsewhere; a PNG in the outputs). `γ = 1` means the
//!   same complex texture up to a constant phase; a shift by a resolution cell or a defocus
//!   decorrelates speckle. A residual phase error of RMS `σ` (rad) across the aperture, the
//!   same for the window's scatterers, lowers `γ` to `|E e^{jφ}| ≈ exp(−σ²/2)` for Gaussian
//!   `φ` (Bamler & Hartl, *Inverse Problems* 14, 1998, §4.2: decorrelation by a common phase
//!   screen).
//! - **nmse_db**: the magnitude NMSE `10 log10(Σ(|a| − |b|)² / Σ|b|²)` over the footprint's
//!   pixels; both images carry the same processing gains, so no scale is fitted.
//! - **entropy** and **contrast** of the footprint's pixels (`quality::entropy_and_contrast`),
//!   and **sharpness_ratio** = contrast / the reference's.
//! - **clutter under each reflector**: the reference image's mean intensity over a ring about
//!   the reflector's expected position (from 10 to 30 m in azimuth and range, the main lobe
//!   and its near sidelobes left out), `clutter_db = 10 log10(mean |b|²)`, and the
//!   signal-to-clutter ratio `scr_db = peak_db − clutter_db` of the strategy's measured peak.

use super::{ImageGrid, entropy_and_contrast, image_contrast};
use crate::scene::ExpectedTarget;
use num_complex::Complex32;
use std::ops::Range;

/// One surface's footprint on the image grid: rows (azimuth) and columns (slant range),
/// half-open, clipped to the grid.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Footprint {
    pub azimuth: Range<usize>,
    pub range: Range<usize>,
}

impl Footprint {
    fn contains(&self, rows: &Range<usize>, cols: &Range<usize>) -> bool {
        rows.start >= self.azimuth.start
            && rows.end <= self.azimuth.end
            && cols.start >= self.range.start
            && cols.end <= self.range.end
    }
}

/// The pixels of the union of `footprints`, row-major, as indices into the image.
fn footprint_pixels(grid: &ImageGrid, footprints: &[Footprint]) -> Vec<usize> {
    let mut inside = vec![false; grid.n_az * grid.n_rg];
    for f in footprints {
        for k in f.azimuth.start..f.azimuth.end.min(grid.n_az) {
            let row = k * grid.n_rg;
            inside[row + f.range.start.min(grid.n_rg)..row + f.range.end.min(grid.n_rg)]
                .iter_mut()
                .for_each(|v| *v = true);
        }
    }
    (0..inside.len()).filter(|&i| inside[i]).collect()
}

/// The image-domain scores of one image against the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageQuality {
    /// Mean windowed coherence over the footprint; `None` when no window inside it has energy
    /// in both images.
    pub coherence: Option<f64>,
    /// Windows that entered the mean.
    pub coherence_windows: usize,
    pub nmse_db: Option<f64>,
    pub entropy: f64,
    pub contrast: f64,
    pub sharpness_ratio: Option<f64>,
    /// The coherence per window, `[n_win_az][n_win_rg]` (NaN outside the footprint and where a
    /// window has no energy).
    pub coherence_map: Vec<f32>,
    pub map_shape: [usize; 2],
}

/// Windowed coherence of `a` against `b` (same grid), windows `[w_az, w_rg]`, over the
/// windows wholly inside one of `footprints`: the mean, the windows counted, the map and its
/// shape.
pub fn coherence(
    a: &[Complex32],
    b: &[Complex32],
    grid: &ImageGrid,
    window: [usize; 2],
    footprints: &[Footprint],
) -> (Option<f64>, usize, Vec<f32>, [usize; 2]) {
    let [wa, wr] = [window[0].max(1), window[1].max(1)];
    let (na, nr) = (grid.n_az / wa, grid.n_rg / wr);
    let mut map = vec![f32::NAN; na * nr];
    let (mut sum, mut count) = (0.0f64, 0usize);
    for i in 0..na {
        for j in 0..nr {
            let (rows, cols) = (i * wa..(i + 1) * wa, j * wr..(j + 1) * wr);
            if !footprints.iter().any(|f| f.contains(&rows, &cols)) {
                continue;
            }
            let (mut cross_re, mut cross_im, mut pa, mut pb) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for k in rows {
                let row = k * grid.n_rg;
                for l in cols.clone() {
                    let (x, y) = (a[row + l], b[row + l]);
                    let (xr, xi, yr, yi) = (x.re as f64, x.im as f64, y.re as f64, y.im as f64);
                    cross_re += xr * yr + xi * yi;
                    cross_im += xi * yr - xr * yi;
                    pa += xr * xr + xi * xi;
                    pb += yr * yr + yi * yi;
                }
            }
            let den = (pa * pb).sqrt();
            if den > 0.0 && den.is_finite() {
                let g = (cross_re * cross_re + cross_im * cross_im).sqrt() / den;
                map[i * nr + j] = g as f32;
                sum += g;
                count += 1;
            }
        }
    }
    (
        (count > 0).then(|| sum / count as f64),
        count,
        map,
        [na, nr],
    )
}

/// Magnitude NMSE of `a` against `b`, dB.
pub fn nmse_db(a: &[Complex32], b: &[Complex32]) -> Option<f64> {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        let (ma, mb) = (x.norm() as f64, y.norm() as f64);
        num += (ma - mb).powi(2);
        den += mb * mb;
    }
    let v = 10.0 * (num / den).log10();
    v.is_finite().then_some(v)
}

/// Every image-domain score of `a` against the reference `b` over `footprints` (module
/// notes).
pub fn score(
    a: &[Complex32],
    b: &[Complex32],
    grid: &ImageGrid,
    window: [usize; 2],
    footprints: &[Footprint],
) -> ImageQuality {
    let (coherence, coherence_windows, coherence_map, map_shape) =
        coherence(a, b, grid, window, footprints);
    let pixels = footprint_pixels(grid, footprints);
    let a_in: Vec<Complex32> = pixels.iter().map(|&i| a[i]).collect();
    let b_in: Vec<Complex32> = pixels.iter().map(|&i| b[i]).collect();
    let (entropy, contrast) = entropy_and_contrast(&a_in);
    let reference_contrast = image_contrast(&b_in);
    let ratio = contrast / reference_contrast;
    ImageQuality {
        coherence,
        coherence_windows,
        nmse_db: nmse_db(&a_in, &b_in),
        entropy,
        contrast,
        sharpness_ratio: ratio.is_finite().then_some(ratio),
        coherence_map,
        map_shape,
    }
}

/// The reference image's clutter level about a reflector: `10 log10` of the mean intensity
/// over the ring `10 m ≤ max(|Δaz|, |Δrg|) ≤ 30 m` about its expected position (module notes).
pub fn clutter_db(
    reference: &[Complex32],
    grid: &ImageGrid,
    target: &ExpectedTarget,
) -> Option<f64> {
    let k0 = ((target.azimuth_m - grid.azimuth_origin_m) / grid.azimuth_spacing_m).round() as i64;
    let j0 = ((target.slant_range_m - grid.range_origin_m) / grid.range_spacing_m).round() as i64;
    let (inner, outer) = (10.0, 30.0);
    let ka = (outer / grid.azimuth_spacing_m).ceil() as i64;
    let jr = (outer / grid.range_spacing_m).ceil() as i64;
    let (mut sum, mut n) = (0.0f64, 0usize);
    for k in (k0 - ka).max(0)..(k0 + ka + 1).min(grid.n_az as i64) {
        let daz = ((k - k0) as f64 * grid.azimuth_spacing_m).abs();
        for j in (j0 - jr).max(0)..(j0 + jr + 1).min(grid.n_rg as i64) {
            let drg = ((j - j0) as f64 * grid.range_spacing_m).abs();
            if daz.max(drg) < inner || daz.max(drg) > outer {
                continue;
            }
            sum += reference[k as usize * grid.n_rg + j as usize].norm_sqr() as f64;
            n += 1;
        }
    }
    let v = 10.0 * (sum / n as f64).log10();
    (n > 0 && v.is_finite()).then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n_az: usize, n_rg: usize) -> ImageGrid {
        ImageGrid {
            n_az,
            n_rg,
            azimuth_origin_m: 0.0,
            azimuth_spacing_m: 0.25,
            range_origin_m: 0.0,
            range_spacing_m: 0.8,
        }
    }

    fn whole(g: &ImageGrid) -> Footprint {
        Footprint {
            azimuth: 0..g.n_az,
            range: 0..g.n_rg,
        }
    }

    fn noise(n: usize, seed: u64) -> Vec<Complex32> {
        use rand::SeedableRng;
        use rand_distr::{Distribution, StandardNormal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let re: f32 = StandardNormal.sample(&mut rng);
                let im: f32 = StandardNormal.sample(&mut rng);
                Complex32::new(re, im)
            })
            .collect()
    }

    #[test]
    fn coherence_of_an_image_with_itself_rotated_and_scaled_is_one() {
        let g = grid(64, 64);
        let a = noise(64 * 64, 1);
        let b: Vec<Complex32> = a
            .iter()
            .map(|z| z * Complex32::from_polar(3.0, 1.1))
            .collect();
        let (c, count, map, shape) = coherence(&a, &b, &g, [16, 16], &[whole(&g)]);
        assert_eq!((shape, count), ([4, 4], 16));
        assert!((c.unwrap() - 1.0).abs() < 1e-6, "coherence {c:?}");
        assert!(map.iter().all(|v| (v - 1.0).abs() < 1e-5));
    }

    #[test]
    fn coherence_of_independent_speckle_is_the_bias_of_its_window() {
        // For independent circular Gaussian images, E|γ̂| over L pixels ≈ √π / (2√L)
        // (the Rayleigh mean of the sample coherence's magnitude): 0.0554 for L = 256.
        let g = grid(256, 256);
        let a = noise(256 * 256, 2);
        let b = noise(256 * 256, 3);
        let c = coherence(&a, &b, &g, [16, 16], &[whole(&g)]).0.unwrap();
        let expected = std::f64::consts::PI.sqrt() / (2.0 * 16.0);
        assert!(
            (c / expected - 1.0).abs() < 0.1,
            "coherence {c:.4}, expected {expected:.4} ± 10 %"
        );
    }

    #[test]
    fn nmse_of_a_scaled_magnitude_is_known() {
        // |a| = 1.1 |b| everywhere: NMSE = 0.1² = −20 dB.
        let b = noise(1000, 4);
        let a: Vec<Complex32> = b.iter().map(|z| z * 1.1).collect();
        let v = nmse_db(&a, &b).unwrap();
        assert!((v + 20.0).abs() < 1e-3, "NMSE {v:.4} dB, expected −20");
    }

    #[test]
    fn the_scores_see_only_the_footprint() {
        // Inside the footprint `a` is `b` turned by a constant phase; outside, both hold
        // independent noise 60 dB down (sidelobe leakage and rounding about a map). Over the
        // footprint, coherence is 1 and the NMSE is −∞ (`None`); a mean over the whole strip
        // would have counted the outside windows near the independent-speckle bias.
        let g = grid(256, 64);
        let fp = Footprint {
            azimuth: 64..128,
            range: 16..48,
        };
        let b: Vec<Complex32> = noise(256 * 64, 5)
            .into_iter()
            .enumerate()
            .map(|(i, z)| {
                let (k, l) = (i / 64, i % 64);
                if fp.azimuth.contains(&k) && fp.range.contains(&l) {
                    z
                } else {
                    z * 1e-3
                }
            })
            .collect();
        let far = noise(256 * 64, 6);
        let a: Vec<Complex32> = b
            .iter()
            .zip(&far)
            .enumerate()
            .map(|(i, (z, n))| {
                let (k, l) = (i / 64, i % 64);
                if fp.azimuth.contains(&k) && fp.range.contains(&l) {
                    z * Complex32::from_polar(1.0, 0.7)
                } else {
                    n * 1e-3
                }
            })
            .collect();
        let q = score(&a, &b, &g, [16, 16], std::slice::from_ref(&fp));
        assert_eq!(q.coherence_windows, 4 * 2, "windows inside the footprint");
        let c = q.coherence.unwrap();
        assert!((c - 1.0).abs() < 1e-5, "coherence over the footprint {c}");
        assert!(q.nmse_db.is_none_or(|v| v < -100.0), "NMSE {:?}", q.nmse_db);
        let ratio = q.sharpness_ratio.unwrap();
        assert!((ratio - 1.0).abs() < 1e-5, "sharpness ratio {ratio}");
        // The whole strip would have been fooled: its mean sits near 8/64 · 1 + 56/64 · 0.055.
        let strip = coherence(&a, &b, &g, [16, 16], &[whole(&g)]).0.unwrap();
        assert!(strip < 0.3, "whole-strip coherence {strip:.3}");
    }
}
