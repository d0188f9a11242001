//! # Scatterer selection: one per target, range bins by energy on clutter
//!
//! Autofocus needs bright, isolated responses to read the phase error from. The image
//! `[rg][az]` is cut into blocks of one synthetic aperture along azimuth; in each block:
//!
//! 1. **Range bins by energy.** Every range bin's energy over the block, and its brightest
//!    row there (the centre-shift point of PGA, Wahl et al. 1994). Bins are taken in order of
//!    energy, within [`DYNAMIC_RANGE_DB`] of the block's most energetic and at most
//!    [`PER_BLOCK`] — the standard PGA range-bin selection, which on clutter is all there is.
//! 2. **The peak is the scatterer's own.** A bin's brightest row must also be the brightest of
//!    that bin over one aperture about it (half an aperture each side): otherwise it is the
//!    tail of a target in the next block.
//! 3. **One per target: a 2-D local maximum.** A bin is skipped when a more energetic bin
//!    already taken lies within [`RANGE_NEIGHBOURHOOD_BINS`] range bins of it and its peak
//!    within [`AZIMUTH_NEIGHBOURHOOD_ROWS`] rows of that one's. A point response is separable
//!    (range cut × azimuth cut), so its range sidelobes peak in the target's own row, however
//!    defocused it is in azimuth; the azimuth reach need only absorb the rounding of a flat
//!    defocused top, and kept short it leaves clutter its range bins. So a target's own range sidelobes (uniform
//!    window: the sinc's, still −30 dB about 10 resolution cells out, i.e. 12 bins at the
//!    default 1 m cell and 0.83 m spacing) never count as scatterers of their own, and a
//!    target is found once, at the maximum of its 2-D neighbourhood. Two targets closer than
//!    the neighbourhood count as one. On clutter the neighbourhood removes only the bins that
//!    see the same scatterer as a stronger neighbour.
//!
//! The selection reads only the image.

use num_complex::Complex32;
use rayon::prelude::*;

/// Scatterers per block at most.
pub const PER_BLOCK: usize = 48;
/// Bins whose block energy is more than this below the block's most energetic are left out.
pub const DYNAMIC_RANGE_DB: f64 = 30.0;
/// Range half-width of a scatterer's neighbourhood, bins (module docs, step 3).
pub const RANGE_NEIGHBOURHOOD_BINS: usize = 16;
/// Azimuth half-width of a scatterer's neighbourhood, rows.
pub const AZIMUTH_NEIGHBOURHOOD_ROWS: usize = 16;
/// A selected scatterer: range bin `j` and peak row `k`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pick {
    pub j: usize,
    pub k: usize,
}

/// The scatterers of an image `[rg][az]` (`n_rg` rows of `n_az`), blocks of `block` rows
/// (module docs).
pub fn select(image: &[Complex32], n_az: usize, n_rg: usize, block: usize) -> Vec<Pick> {
    let power = |j: usize, k: usize| image[j * n_az + k].norm_sqr();
    let global_max = image.iter().map(|s| s.norm_sqr()).fold(0.0f32, f32::max);
    if global_max <= 0.0 || block == 0 {
        return Vec::new();
    }
    let n_blocks = n_az.div_ceil(block);
    let half = block / 2;
    let per_block: Vec<Vec<Pick>> = (0..n_blocks)
        .into_par_iter()
        .map(|b| {
            let (k0, k1) = (b * block, ((b + 1) * block).min(n_az));
            // (j, peak row, peak power, energy)
            let mut cands: Vec<(usize, usize, f32, f64)> = Vec::new();
            for j in 0..n_rg {
                let (mut k, mut p, mut e) = (k0, 0.0f32, 0.0f64);
                for q in k0..k1 {
                    let v = power(j, q);
                    e += v as f64;
                    if v > p {
                        (k, p) = (q, v);
                    }
                }
                if p <= global_max * 1e-5 {
                    continue;
                }
                let (a0, a1) = (k.saturating_sub(half), (k + half + 1).min(n_az));
                if (a0..a1).any(|q| power(j, q) > p) {
                    continue;
                }
                cands.push((j, k, p, e));
            }
            cands.sort_by(|a, b| b.3.total_cmp(&a.3));
            let Some(&(_, _, _, top)) = cands.first() else {
                return Vec::new();
            };
            let floor = top * 10f64.powf(-DYNAMIC_RANGE_DB / 10.0);
            // Accepted scatterers with their azimuth neighbourhood half-width.
            let mut taken: Vec<(Pick, usize)> = Vec::new();
            for (j, k, _, e) in cands {
                if e < floor || taken.len() >= PER_BLOCK {
                    break;
                }
                let shadowed = taken.iter().any(|(t, reach)| {
                    t.j.abs_diff(j) <= RANGE_NEIGHBOURHOOD_BINS && t.k.abs_diff(k) <= *reach
                });
                if shadowed {
                    continue;
                }
                taken.push((Pick { j, k }, AZIMUTH_NEIGHBOURHOOD_ROWS));
            }
            taken.into_iter().map(|(p, _)| p).collect()
        })
        .collect();
    per_block.into_iter().flatten().collect()
}

/// Which pulses the picks see: within `fraction` of their half aperture `half_rows` of their
/// peak row (`|u| ≤ 0.75` is the two-way pattern above −10 dB in amplitude).
pub fn coverage(picks: &[Pick], n_az: usize, half_rows: f64, fraction: f64) -> Vec<bool> {
    let mut covered = vec![false; n_az];
    let reach = (fraction * half_rows).floor() as usize;
    for p in picks {
        let (a, b) = (p.k.saturating_sub(reach), (p.k + reach + 1).min(n_az));
        covered[a..b].iter_mut().for_each(|c| *c = true);
    }
    covered
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::sinc::sinc;

    /// A separable point response `sinc(range) × sinc(azimuth)`: the old rule (a local maximum
    /// in range at the row's peak) took every range sidelobe within 30 dB as a scatterer of
    /// its own; the 2-D neighbourhood takes the target once, at its peak.
    #[test]
    fn a_point_target_is_one_scatterer_not_its_range_sidelobes() {
        let (n_az, n_rg, block) = (2000, 120, 1000);
        let targets = [(40usize, 500usize, 1.0f32), (90, 1400, 0.5)];
        let mut image = vec![Complex32::new(0.0, 0.0); n_az * n_rg];
        for &(j0, k0, a) in &targets {
            for j in 0..n_rg {
                let r = sinc((j as f64 - j0 as f64) / 1.2) as f32;
                for k in 0..n_az {
                    let s = sinc((k as f64 - k0 as f64) / 2.0) as f32;
                    image[j * n_az + k] += Complex32::new(a * r * s, 0.0);
                }
            }
        }
        // The old rule's count, for the record: local maxima in range at the peak row.
        let old: usize = targets
            .iter()
            .map(|&(_, k0, _)| {
                (1..n_rg - 1)
                    .filter(|&j| {
                        let p = |j: usize| image[j * n_az + k0].norm_sqr();
                        p(j) >= p(j - 1) && p(j) >= p(j + 1) && p(j) > 1e-3 * p(40)
                    })
                    .count()
            })
            .sum();
        let picks = select(&image, n_az, n_rg, block);
        eprintln!("picks {picks:?}; the old range-only rule finds {old} maxima within 30 dB");
        assert!(
            old > 2 * targets.len(),
            "the test image has range sidelobes"
        );
        assert_eq!(
            picks,
            vec![Pick { j: 40, k: 500 }, Pick { j: 90, k: 1400 }],
            "one scatterer per target, at its peak"
        );
    }
}
