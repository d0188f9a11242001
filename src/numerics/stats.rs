//! # Sample statistics
//!
//! Mean, sample standard deviation and Student's 95 % confidence interval of the mean: what
//! `sarmoco nav --seeds` and the sweeps' summaries report over seeds.

use serde::Serialize;

/// Mean, std and 95 % CI of one quantity over independent samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Number of samples.
    pub n: usize,
    pub mean: f64,
    /// Sample standard deviation (`n − 1` in the denominator); `None` for one sample.
    pub std: Option<f64>,
    pub ci95_low: Option<f64>,
    pub ci95_high: Option<f64>,
}

/// Two-sided 95 % quantile of Student's t with `dof` degrees of freedom: a table to 30, then
/// the Cornish-Fisher expansion about the normal quantile (error below 1e-3 there).
pub fn t_975(dof: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    if (1..=30).contains(&dof) {
        return TABLE[dof - 1];
    }
    let z: f64 = 1.959_964;
    let v = dof.max(1) as f64;
    z + (z.powi(3) + z) / (4.0 * v)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * v * v)
}

/// Mean and sample standard deviation of `values`; the std is `None` with fewer than two
/// values, and the mean is NaN for none.
pub fn mean_std(values: &[f64]) -> (f64, Option<f64>) {
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, None);
    }
    let var = values.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, Some(var.sqrt()))
}

/// Statistics of `values` (finite), `None` when empty.
pub fn stats(values: &[f64]) -> Option<Stats> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let (mean, std) = mean_std(values);
    let Some(std) = std else {
        return Some(Stats {
            n,
            mean,
            std: None,
            ci95_low: None,
            ci95_high: None,
        });
    };
    let half = t_975(n - 1) * std / (n as f64).sqrt();
    Some(Stats {
        n,
        mean,
        std: Some(std),
        ci95_low: Some(mean - half),
        ci95_high: Some(mean + half),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ci_of_a_known_sample() {
        // 1..=5: mean 3, std sqrt(2.5), t(0.975, 4) = 2.776.
        let s = stats(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        let half = 2.776 * 2.5f64.sqrt() / 5f64.sqrt();
        assert!((s.mean - 3.0).abs() < 1e-12);
        assert!((s.std.unwrap() - 2.5f64.sqrt()).abs() < 1e-12);
        assert!((s.ci95_high.unwrap() - 3.0 - half).abs() < 1e-12);
        assert!(stats(&[]).is_none());
        assert!(stats(&[1.0]).unwrap().std.is_none());
    }

    #[test]
    fn t_quantile_joins_the_table_smoothly() {
        // The expansion at 30 against the table's 2.042, and the normal limit.
        let v = {
            let z: f64 = 1.959_964;
            z + (z.powi(3) + z) / 120.0 + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / 86_400.0
        };
        assert!((v - 2.042).abs() < 1e-3, "expansion at 30 gives {v}");
        assert!((t_975(100_000) - 1.96).abs() < 1e-3);
        assert!(t_975(31) < t_975(30) && t_975(31) > 2.03);
    }
}

/// Selection by rank among positive finite values in two streaming passes, without
/// collecting them: the element [`RankSelector::nth`] returns is what
/// `values.select_nth_unstable_by(rank, f64::total_cmp)` returns, bit for bit, without the
/// copy of every value (an image's noise floor reads 10⁷ pixels).
///
/// Positive finite f64 order as their bit patterns do, so pass 1 ([`RankSelector::count`])
/// counts them by their top 16 bits (the exponent and 4 mantissa bits: 16 bins per octave),
/// and pass 2 keeps only the bin that holds the rank and selects in it. Both passes must see
/// the same sequence. A value that is not positive and finite is a caller's error (debug
/// assertion): such values would not order by their bits.
pub struct RankSelector {
    counts: Vec<u64>,
    /// How many values pass 1 counted.
    pub count: usize,
}

const RANK_SHIFT: u32 = 48;

impl RankSelector {
    /// Pass 1: the histogram of `values`.
    pub fn count(values: impl Iterator<Item = f64>) -> Self {
        let mut counts = vec![0u64; 1 << (64 - RANK_SHIFT)];
        let mut count = 0usize;
        for v in values {
            debug_assert!(v > 0.0 && v.is_finite(), "{v} is not positive and finite");
            counts[(v.to_bits() >> RANK_SHIFT) as usize] += 1;
            count += 1;
        }
        Self { counts, count }
    }

    /// Pass 2: the element of rank `rank` (0-based, ascending) of the same values; `None`
    /// when `rank` is not below [`RankSelector::count`].
    pub fn nth(&self, values: impl Iterator<Item = f64>, rank: usize) -> Option<f64> {
        let mut below = 0usize;
        let (bin, in_bin) = self.counts.iter().enumerate().find_map(|(bin, &n)| {
            let n = n as usize;
            if rank < below + n {
                Some((bin as u64, n))
            } else {
                below += n;
                None
            }
        })?;
        let mut kept = Vec::with_capacity(in_bin);
        kept.extend(values.filter(|v| v.to_bits() >> RANK_SHIFT == bin));
        let (_, nth, _) = kept.select_nth_unstable_by(rank - below, f64::total_cmp);
        Some(*nth)
    }
}

#[cfg(test)]
mod selection_tests {
    use super::RankSelector;
    use rand::{Rng, SeedableRng};

    /// Against the sort it replaces, on values spread over many octaves, on ties, and at the
    /// ends of the ranks.
    #[test]
    fn the_two_pass_selection_equals_the_sort() {
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let spread: Vec<f64> = (0..20_001)
            .map(|_| -rng.random::<f64>().max(1e-300).ln() * 10f64.powi(rng.random_range(-30..30)))
            .collect();
        let ties: Vec<f64> = (0..5_000).map(|i| [1.5, 2.0, 2.0, 1e-7][i % 4]).collect();
        for values in [&spread, &ties] {
            let mut sorted = values.clone();
            sorted.sort_by(f64::total_cmp);
            for rank in [0, 1, values.len() / 3, values.len() / 2, values.len() - 1] {
                let selector = RankSelector::count(values.iter().copied());
                assert_eq!(selector.count, values.len());
                let got = selector.nth(values.iter().copied(), rank);
                assert_eq!(
                    got.map(f64::to_bits),
                    Some(sorted[rank].to_bits()),
                    "rank {rank}: {got:?} against {}",
                    sorted[rank]
                );
            }
            let selector = RankSelector::count(values.iter().copied());
            assert_eq!(selector.nth(values.iter().copied(), values.len()), None);
        }
        assert_eq!(
            RankSelector::count(std::iter::empty()).nth(std::iter::empty(), 0),
            None
        );
    }
}
