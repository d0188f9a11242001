//! Tests of the type-1 NUFFT against its direct sum, and of the spreaders against each other.

use super::*;
use rand::{Rng, SeedableRng};

fn rel_l2(a: &[C64], b: &[C64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(p, q)| (p - q).norm_sqr()).sum();
    let den: f64 = b.iter().map(|q| q.norm_sqr()).sum();
    (num / den).sqrt()
}

fn points(n: usize, seed: u64) -> (Vec<f64>, Vec<C64>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let x = (0..n).map(|_| rng.random_range(-10.0..10.0)).collect();
    let c = (0..n)
        .map(|_| C64::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))
        .collect();
    (x, c)
}

#[test]
fn gauss_legendre_integrates_polynomials_exactly() {
    let (x, w) = gauss_legendre_unit(8);
    // ∫₀¹ z^d dz = 1/(d+1), exact up to degree 2q − 1 = 15.
    for d in 0..16 {
        let s: f64 = x.iter().zip(&w).map(|(z, q)| q * z.powi(d)).sum();
        assert!(
            (s - 1.0 / (d as f64 + 1.0)).abs() < 1e-14,
            "degree {d}: {s}"
        );
    }
}

#[test]
fn error_against_the_direct_sum_falls_with_the_tolerance_and_stays_within_it() {
    let mut planner = FftPlanner::new();
    for n_modes in [255usize, 256] {
        let (x, c) = points(700, n_modes as u64);
        let exact = direct(&x, &c, n_modes);
        let mut last = f64::INFINITY;
        for tol in [1e-3, 1e-6, 1e-9] {
            let plan = Nufft1::new(n_modes, tol, &mut planner);
            let mut out = vec![C64::new(0.0, 0.0); n_modes];
            plan.execute(&x, &c, &mut out);
            let err = rel_l2(&out, &exact);
            println!(
                "M = {n_modes}, tolerance {tol:e}: w = {}, error {err:.3e}",
                plan.width
            );
            assert!(err < tol, "tolerance {tol:e}: relative L2 error {err:.3e}");
            assert!(
                err < last,
                "tolerance {tol:e}: error {err:.3e} did not fall"
            );
            last = err;
        }
    }
}

#[test]
fn the_kernel_polynomials_follow_the_kernel() {
    for width in [3usize, 5, 8, 11, 13] {
        let beta = 2.30 * width as f64;
        let poly = KernelPoly::new(beta, width);
        let mut worst = 0.0f64;
        for s in 0..=200 {
            let delta = s as f64 / 200.0;
            let mut v = [0.0; MAX_LANES];
            poly.eval(2.0 * delta - 1.0, &mut v);
            for (i, vi) in v.iter().enumerate().take(width) {
                let z = 2.0 * (i as f64 + delta) / width as f64 - 1.0;
                worst = worst.max((vi - kernel(beta, z)).abs());
            }
        }
        // Width w serves tolerance 10^−(w−2) (`width_for`): the fit must stay a tenth below.
        let serves = 10f64.powi(-(width as i32 - 2));
        println!("w = {width}: polynomial error {worst:.3e}");
        assert!(
            worst < 0.1 * serves,
            "w = {width}: polynomial error {worst:.3e}, tolerance served {serves:e}"
        );
    }
}

#[test]
fn a_point_on_a_grid_node_gives_a_pure_phase_ramp() {
    // x = 2π·3/M: F_k = exp(−i k x) exactly in exact arithmetic.
    let mut planner = FftPlanner::new();
    let m = 64;
    let plan = Nufft1::new(m, 1e-9, &mut planner);
    let x = 2.0 * PI * 3.0 / m as f64;
    let mut out = vec![C64::new(0.0, 0.0); m];
    plan.execute(&[x], &[C64::new(1.0, 0.0)], &mut out);
    for (j, o) in out.iter().enumerate() {
        let k = mode_of(j, m) as f64;
        let want = C64::from_polar(1.0, -k * x);
        assert!((o - want).norm() < 1e-9, "mode {k}: {o} vs {want}");
    }
}

#[cfg(target_arch = "x86_64")]
#[test]
fn the_avx2_spreaders_agree_with_the_portable_one() {
    // The vector paths fuse the Horner pass (FMA), so they agree with the portable
    // spreader to rounding, not to the bit; the four-point one agrees with four calls of
    // the one-point vector path to the bit (same sums, same order). Every width.
    if !(std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"))
    {
        panic!("this test needs AVX2 and FMA, which every CI machine here has");
    }
    for tolerance in [1e-2, 1e-4, 1e-6, 1e-9, 1e-14] {
        let plan = Nufft1::new(100, tolerance, &mut FftPlanner::new());
        let (x, c) = points(64, 9);
        let n_f = plan.n_fine() as f64;
        let g: Vec<f64> = x
            .iter()
            .map(|v| v.rem_euclid(2.0 * PI) * n_f / (2.0 * PI))
            .collect();
        let (mut portable, mut one, mut four) = (plan.new_grid(), plan.new_grid(), plan.new_grid());
        for (gi, ci) in g.iter().zip(&c) {
            plan.spread_grid(&mut portable, *gi, *ci);
            // SAFETY: checked above.
            unsafe { plan.spread_grid_avx2(&mut one, *gi, *ci) };
        }
        for (gs, cs) in g.chunks(4).zip(c.chunks(4)) {
            let gs: [f64; 4] = gs.try_into().unwrap();
            let cs: [C64; 4] = cs.try_into().unwrap();
            // SAFETY: checked above.
            unsafe { plan.spread4_grid_avx2(&mut four, &gs, &cs) };
        }
        assert_eq!(
            one,
            four,
            "width {}: four-point and one-point AVX2 paths",
            plan.width()
        );
        let err = rel_l2(&one, &portable);
        // Widths 5 to 8 evaluate the kernel in f32 (`spread_f32_avx2`): its documented
        // 7.6e-8 absolute on values up to 1; the others in fused f64.
        let bound = if (5..=8).contains(&plan.width()) {
            2e-7
        } else {
            1e-14
        };
        println!("width {}: AVX2 against portable {err:.2e}", plan.width());
        assert!(
            err < bound,
            "width {}: AVX2 against portable {err:.2e}, bound {bound:.0e}",
            plan.width()
        );
    }
}
