use super::*;
use rustfft::FftPlanner;

/// The f32 phasors equal f64 `exp(jφ)` to f32 precision over the residual's range.
#[test]
fn small_phase_rotation_matches_f64() {
    let phases: Vec<f32> = (0..20_001)
        .map(|i| (i as f32 - 10_000.0) * 1.3e-3)
        .collect();
    let mut z = vec![Complex32::new(1.0, 0.0); phases.len()];
    rotate_small(&mut z, &phases);
    for (z, &p) in z.iter().zip(&phases) {
        let want = Complex::from_polar(1.0f64, p as f64);
        let err = ((z.re as f64 - want.re).powi(2) + (z.im as f64 - want.im).powi(2)).sqrt();
        // The polynomials' 4·10⁻⁸ and f32 rounding, plus the reduction's |φ|·2⁻²⁴.
        let bound = 2e-7 + p.abs() as f64 * 6e-8;
        assert!(
            err < bound,
            "φ = {p} rad: exp(jφ) off by {err:.2e} (bound {bound:.2e})"
        );
    }
}

#[test]
fn fast_len_is_the_smallest_five_smooth_size() {
    for (n, want) in [
        (1, 1),
        (7, 8),
        (17, 18),
        (1881, 1920),
        (2049, 2160),
        (4096, 4096),
    ] {
        assert_eq!(fast_len(n), want, "fast_len({n})");
    }
}

/// The one-square-root form inside `apply` equals `residual_m`, and the residual is
/// `dy sin θ (1 − cos φ)` to first order in a cross-track offset `dy`.
#[test]
fn residual_matches_its_linear_form() {
    let (v, h, prf, f0) = (150.0, 5000.0, 600.0, 9.6e9);
    let dy = 2.0;
    let est: Vec<[f64; 3]> = (0..100).map(|k| [v * k as f64 / prf, dy, h]).collect();
    let mut g = MocoGeometry {
        estimated_m: est,
        speed_mps: v,
        altitude_m: h,
        prf_hz: prf,
        reference_range_m: 10_000.0,
        carrier_hz: f0,
        reference_los_m: Vec::new(),
        dem: Default::default(),
        squint_tan: 0.0,
    };
    g.reference_los_m = vec![0.0; 100];
    let res = ApertureResidual::new(&g);
    let r = 10_000.0;
    let sin_theta = (r * r - h * h).sqrt() / r;
    for phi in [0.0f64, 0.01, 0.026] {
        let got = res.residual_m(40.5, r, phi.tan(), 0.0);
        let want = dy * sin_theta * (1.0 - phi.cos());
        // Second order in dy: dy² cos²θ φ² / (2r) ≈ 1.3·10⁻⁸ m at φ = 0.026.
        assert!(
            (got - want).abs() < 1e-7,
            "φ = {phi}: residual {got:.3e} m, linear form {want:.3e} m"
        );
    }
}

/// On the `terrain` scene's DEM (flank-early's range bin, the truth track): the fast path's
/// phases equal the slow reference [`residual_on_dem_m`] taken with the same number of steps
/// to f32 rounding, and [`DOPPLER_STEPS`] steps are within 10⁻⁴ rad of the converged fixed
/// point, so the mapping moves a −39.6 dB sidelobe (10⁻² of the peak) by under 0.1 dB.
#[test]
fn dem_mapping_matches_its_reference() {
    let scene = crate::scene::load(
        "terrain",
        &[
            "processing.dem=\"scene\"".to_string(),
            "processing.moco=\"sata\"".to_string(),
        ],
    )
    .unwrap();
    // The true track as `pipeline::true_motion` draws it (the scene has no `[attitude]`, so
    // the APC is the reference point), from the trajectory layer below this one.
    assert!(
        !scene.attitude.is_present(),
        "the terrain scene gained an attitude"
    );
    let grid = scene.data_grid();
    let truth = crate::trajectory::TrueTrajectory::new(
        &scene.motion,
        scene.platform.speed_mps,
        scene.platform.altitude_m,
        scene.platform.duration_s,
        scene.seed,
    )
    .unwrap();
    let track = truth.sample_apc(&crate::numerics::sampling::pulse_times_s(
        grid.n_az,
        grid.prf_hz,
    ));
    let g = MocoGeometry::new(&scene, track.position_m.clone());
    let t = scene
        .targets
        .iter()
        .find(|t| t.name == "flank-early")
        .unwrap();
    let r_m = scene.closest_range_m(t);
    let n_az = g.estimated_m.len();
    let mut planner = FftPlanner::new();
    let sata = Sata::new(
        &g,
        n_az,
        scene.azimuth_band_hz(),
        subapertures_for(&g.dem),
        0.0,
        &mut planner,
    );
    let mut s = sata.scratch();
    sata.phases(r_m, &mut s);
    let dem = sata.dem.as_ref().expect("the scene's DEM is not flat");
    let k_rad = sata.wavenumber_rad_per_m;
    let (l, step) = (sata.len, n_az as f64 / sata.len as f64);
    let (mut fast_err, mut step_err, mut shift) = (0.0f64, 0.0f64, 0.0f64);
    for (i, sub) in sata.subapertures.iter().enumerate() {
        for m in 0..l {
            let k = m as f64 * step;
            let at = |steps| {
                k_rad * residual_on_dem_m(&sata.residual, dem, k, r_m, sub.tan_squint, steps)
            };
            let (nominal, stepped, converged) = (at(Some(0)), at(Some(DOPPLER_STEPS)), at(None));
            let fast = s.phases[i * l + m] as f64;
            fast_err = fast_err.max((fast - stepped).abs() / stepped.abs().max(1.0));
            step_err = step_err.max((stepped - converged).abs());
            shift = shift.max((converged - nominal).abs());
        }
    }
    eprintln!(
        "DEM mapping: fast against reference {fast_err:.1e} (relative), {DOPPLER_STEPS} step(s) \
         against the fixed point {step_err:.1e} rad; the mapping moves ψ by up to {shift:.3} rad"
    );
    // f32 rounding of ψ (a few radians) and of the f64 sums in another order.
    assert!(
        fast_err < 1e-6,
        "fast path off its reference by {fast_err:.1e}"
    );
    assert!(step_err < 1e-4, "one step leaves {step_err:.1e} rad");
    // The mapping must matter here, or this test checks nothing.
    assert!(
        shift > 1e-2,
        "the Doppler mapping moves ψ by only {shift:.1e} rad"
    );
}
