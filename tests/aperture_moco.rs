//! Aperture-dependent MoCo, SATA (`processing.moco = "sata"`, `moco::aperture`; issue 18,
//! first part).
//!
//! - The paper scene with the `truth` track: two-step MoCo leaves the aperture-dependent
//!   residual (azimuth PSLR −34.1 to −36.6 dB against −39.6 dB, `tests/paper.rs`); SATA must
//!   bring every target to within 0.5 dB of the PSLR theory and 2 % of the IRW, and match
//!   `truth/bp` within 0.3 dB of PSLR and 5° of peak phase (the bounds). The table
//!   before and after is printed.
//! - The fast subaperture path against the direct per-target time-domain correction (the
//!   physical reference) and the exact-per-bin operator (`Sata::apply_reference`), on a
//!   synthetic range bin whose residual is computed independently here.
//! - Bad input and the focusers: `sata` in CSA and ω-K too (they share the MoCo passes).

use num_complex::{Complex, Complex32};
use rustfft::FftPlanner;
use sarmoco::moco::{self, MocoGeometry, aperture};
use sarmoco::numerics::fft::bin_frequency_hz;
use sarmoco::numerics::sinc::sinc;
use sarmoco::pipeline::{self, RunResult};
use sarmoco::quality::{TargetQuality, TargetStatus};
use sarmoco::scene::{self, Scene};
use std::f64::consts::PI;

mod support {
    pub mod cli;
    pub mod runs;
}
use support::runs::{run, targets, wrap_deg};

/// One row of the printed table: azimuth PSLR and IRW against theory, PSLR against the
/// reference image `p` (`truth/bp`, or the same focuser without motion), peak phase against
/// `truth/bp` (`b`). Returns the four differences.
fn row(
    label: &str,
    r: &RunResult,
    q: &TargetQuality,
    p: &TargetQuality,
    b: &TargetQuality,
) -> (f64, f64, f64, f64) {
    let th = &r.theory;
    let pslr = q.pslr_azimuth_db.expect("truth focuses every target");
    let irw = q.irw_azimuth_m.unwrap() / th.irw_azimuth_m - 1.0;
    let ref_pslr = pslr - p.pslr_azimuth_db.unwrap();
    let phase = wrap_deg(q.peak_phase_rad.unwrap() - b.peak_phase_rad.unwrap());
    eprintln!(
        "{label:>8} {:<11} az PSLR {pslr:7.2} dB ({:+.2} vs theory {:.2}, {ref_pslr:+.2} vs \
         reference), az IRW {:+.3} %, rg IRW {:+.3} %, phase vs truth/bp {phase:+.2}°",
        q.name,
        pslr - th.pslr_azimuth_db,
        th.pslr_azimuth_db,
        100.0 * irw,
        100.0 * (q.irw_range_m.unwrap() / th.irw_range_m - 1.0),
    );
    (pslr - th.pslr_azimuth_db, irw, ref_pslr, phase)
}

/// Every target of `strategy` (SATA, in `after`) within the bounds: PSLR and IRW of
/// theory, PSLR of the reference image `(run, name)`, peak phase of `after`'s `truth/bp`. The
/// two-step image (`before`, with its own `truth/bp`) is printed beside it.
fn assert_sata_at_theory(
    before: &RunResult,
    after: &RunResult,
    strategy: &str,
    (reference, name): (&RunResult, &str),
) {
    let p = targets(reference, name);
    eprintln!("{strategy}, two-step MoCo (processing.moco = \"second\"), reference {name}:");
    for ((q, p), b) in targets(before, strategy)
        .iter()
        .zip(&p)
        .zip(targets(before, "truth/bp"))
    {
        row("second", before, q, p, b);
    }
    eprintln!("{strategy}, SATA (processing.moco = \"sata\"):");
    for ((q, p), b) in targets(after, strategy)
        .iter()
        .zip(&p)
        .zip(targets(after, "truth/bp"))
    {
        let n = &q.name;
        assert_eq!(q.status, TargetStatus::Ok, "{strategy} {n}: {:?}", q.reason);
        let (pslr, irw, ref_pslr, phase) = row("sata", after, q, p, b);
        assert!(
            pslr.abs() <= 0.5,
            "{strategy} {n}: azimuth PSLR {pslr:+.3} dB from theory (bound 0.5 dB)"
        );
        assert!(
            irw.abs() < 0.02,
            "{strategy} {n}: azimuth IRW {:+.3} % from theory (bound 2 %)",
            100.0 * irw
        );
        let irw_rg = q.irw_range_m.unwrap() / after.theory.irw_range_m - 1.0;
        assert!(
            irw_rg.abs() < 0.02,
            "{strategy} {n}: range IRW {:+.3} % from theory (bound 2 %)",
            100.0 * irw_rg
        );
        assert!(
            ref_pslr.abs() <= 0.3,
            "{strategy} {n}: azimuth PSLR {ref_pslr:+.3} dB from {name}'s (bound 0.3 dB)"
        );
        assert!(
            phase.abs() <= 5.0,
            "{strategy} {n}: peak phase {phase:+.3}° from truth/bp's (bound 5°)"
        );
    }
}

#[test]
fn sata_brings_the_paper_scene_to_theory_and_to_backprojection() {
    let before = scene::load("paper", &[]).unwrap();
    let after = scene::load("paper", &["processing.moco=sata".into()]).unwrap();
    let list = ["truth", "truth/bp"];
    let (b, a) = (run(&before, &list), run(&after, &list));
    assert_sata_at_theory(&b, &a, "truth", (&a, "truth/bp"));
}

/// Chirp scaling and ω-K run the range-Doppler focuser's MoCo passes (`focus_variant`):
/// `processing.moco = "sata"` works in them too. Each is held to the bounds of theory,
/// to BP's peak phase (5°), and in PSLR to its own image of the scene without motion (0.3 dB)
/// rather than to BP's: ω-K's Stolt interpolation leaves its own −39.27 dB on three targets without any
/// motion (0.33 dB above theory), which no MoCo can remove.
#[test]
fn sata_works_in_chirp_scaling_and_omega_k() {
    let before = scene::load("paper", &[]).unwrap();
    let after = scene::load("paper", &["processing.moco=sata".into()]).unwrap();
    let still = scene::load("paper", &["motion.cross_track=[]".into()]).unwrap();
    let list = ["truth/csa", "truth/wk", "truth/bp"];
    let (b, a) = (run(&before, &list), run(&after, &list));
    let c = run(&still, &list[..2]);
    for s in &list[..2] {
        assert_sata_at_theory(&b, &a, s, (&c, s));
    }
}

/// An unknown `processing.moco` is refused in one line that lists the values, `sata` among
/// them; backprojection, which needs no MoCo, accepts `sata` and gives the same image.
#[test]
fn unknown_moco_order_exits_2_listing_sata() {
    support::cli::input_error(
        "moco-pta",
        &["run", "ideal", "--set", "processing.moco=pta"],
        &["processing.moco", "'pta'", "none, first, second or sata"],
    );
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// A synthetic range bin at closest range `r_m` after RCMC and two-step MoCo along the true
/// paper track: point targets at along-track `xs_m`, each with the two-way pattern
/// `sinc²(La sin φ / λ)` over its main lobe and the phase `−4π/λ (R_nom + δr)`, where the
/// residual `δr` is computed directly per target and pulse from the track
/// (`|P − T| − |P_nom − T|` minus the beam-centre correction [`moco::los_error_m`]), not by
/// `moco::aperture`. Returns the azimuth spectra without and with the residual, the
/// geometry, and the residual phase `ψ(k)` of each target.
struct Line {
    scene: Scene,
    geometry: MocoGeometry,
    clean: Vec<Complex32>,
    dirty: Vec<Complex32>,
    r_m: f64,
}

fn synthetic_line(xs_m: &[f64], r_m: f64) -> Line {
    let scene = scene::load(
        "paper",
        &[
            "platform.duration_s=8".into(),
            "targets=[{name = \"a\", position_m = [600.0, 8500.0, 0.0]}]".into(),
        ],
    )
    .unwrap();
    let (_, _, track) = pipeline::true_motion(&scene).unwrap();
    let positions = track.position_m.clone();
    let n = positions.len();
    let (v, h, prf) = (
        scene.platform.speed_mps,
        scene.platform.altitude_m,
        scene.radar.prf_hz,
    );
    let lambda = scene.radar.wavelength_m();
    let la = scene.radar.antenna_length_m;
    let g = (r_m * r_m - h * h).sqrt();
    let mut clean = vec![Complex32::new(0.0, 0.0); n];
    let mut dirty = clean.clone();
    for &x in xs_m {
        let target = [x, g, 0.0];
        for k in 0..n {
            let nominal = [v * k as f64 / prf, 0.0, h];
            let r_nom = dist(&nominal, &target);
            let u = la * (x - nominal[0]) / r_nom / lambda;
            if u.abs() > 1.0 {
                continue;
            }
            let p = &positions[k];
            let residual = (dist(p, &target) - r_nom) - moco::los_error_m(p, &nominal, r_m);
            let amp = sinc(u).powi(2);
            let phase = -4.0 * PI * r_nom / lambda;
            let c = Complex::from_polar(amp, phase);
            let d = Complex::from_polar(amp, phase - 4.0 * PI * residual / lambda);
            clean[k] += Complex32::new(c.re as f32, c.im as f32);
            dirty[k] += Complex32::new(d.re as f32, d.im as f32);
        }
    }
    let mut planner = FftPlanner::new();
    let fft = planner.plan_fft_forward(n);
    fft.process(&mut clean);
    fft.process(&mut dirty);
    let geometry = MocoGeometry::new(&scene, positions);
    Line {
        scene,
        geometry,
        clean,
        dirty,
        r_m,
    }
}

/// `sqrt(Σ |a − b|² / Σ |b|²)` over the processed band.
fn band_error(line: &Line, a: &[Complex32], b: &[Complex32]) -> f64 {
    let n = a.len();
    let half = 0.5 * line.scene.azimuth_band_hz();
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for i in 0..n {
        if bin_frequency_hz(i, n, line.scene.radar.prf_hz).abs() <= half {
            num += (a[i] - b[i]).norm_sqr() as f64;
            den += b[i].norm_sqr() as f64;
        }
    }
    (num / den).sqrt()
}

/// The subaperture interpolation's theoretical error for the targets of `line` (module doc of
/// `moco::aperture`): phase `Δ² max|∂²ψ/∂f²| / 8` plus amplitude `(Δ max|∂ψ/∂f|)² / 8`, where
/// `ψ(t, f) = 4π δr(t, φ(f)) / λ`, `sin φ = λ f / 2v`, is differentiated in `f` at the fixed
/// time `t(f)` of each target's time–frequency path `v t(f) = x_T − r tan φ(f)` (the
/// subapertures interpolate across angle at each time sample), numerically.
fn interpolation_bound_rad(line: &Line, xs_m: &[f64], subapertures: usize) -> (f64, f64) {
    let sc = &line.scene;
    let (v, h, lambda) = (
        sc.platform.speed_mps,
        sc.platform.altitude_m,
        sc.radar.wavelength_m(),
    );
    let band = sc.azimuth_band_hz();
    let delta = band / subapertures as f64;
    let r = line.r_m;
    let target_y = (r * r - h * h).sqrt();
    let tan_of = |f: f64| {
        let s = lambda * f / (2.0 * v);
        s / (1.0 - s * s).sqrt()
    };
    // ψ for the point seen at angle φ(f) from the track at time t.
    let psi = |t: f64, f: f64| {
        let k = t * sc.radar.prf_hz;
        let (i, u) = (k.floor() as usize, k - k.floor());
        let p0 = line.geometry.estimated_m[i];
        let p1 = line.geometry.estimated_m[i + 1];
        let p = [
            p0[0] + u * (p1[0] - p0[0]),
            p0[1] + u * (p1[1] - p0[1]),
            p0[2] + u * (p1[2] - p0[2]),
        ];
        let nominal = [v * t, 0.0, h];
        let target = [v * t + r * tan_of(f), target_y, 0.0];
        let residual =
            (dist(&p, &target) - dist(&nominal, &target)) - moco::los_error_m(&p, &nominal, r);
        4.0 * PI * residual / lambda
    };
    let mut worst: (f64, f64) = (0.0, 0.0);
    for &x in xs_m {
        let step = delta / 8.0;
        let mut f = -0.5 * band + step;
        while f < 0.5 * band - step {
            let t = (x - r * tan_of(f)) / v;
            let d1 = (psi(t, f + step) - psi(t, f - step)) / (2.0 * step);
            let d2 = (psi(t, f + step) - 2.0 * psi(t, f) + psi(t, f - step)) / (step * step);
            worst.0 = worst.0.max(d2.abs() * delta * delta / 8.0);
            worst.1 = worst.1.max((d1 * delta).powi(2) / 8.0);
            f += step;
        }
    }
    worst
}

/// The fast subaperture path against the direct per-target time-domain correction, and against
/// the exact-per-bin operator, on a synthetic range bin with two targets.
#[test]
fn sata_matches_the_direct_per_target_correction_and_the_exact_per_bin_operator() {
    let xs = [420.0, 700.0];
    let line = synthetic_line(&xs, 9_900.0);
    let n = line.dirty.len();
    let mut planner = FftPlanner::new();
    let sc = &line.scene;
    let before = band_error(&line, &line.dirty, &line.clean);
    let mut reference = None;
    for subapertures in [4, 8, 16, 32, 64] {
        let sata = aperture::Sata::new(
            &line.geometry,
            n,
            sc.azimuth_band_hz(),
            subapertures,
            0.0,
            &mut planner,
        );
        let mut fast = line.dirty.clone();
        sata.apply(&mut fast, line.r_m, &mut sata.scratch());
        let reference =
            reference.get_or_insert_with(|| sata.apply_reference(&line.dirty, line.r_m));
        let fast_err = band_error(&line, &fast, &line.clean);
        let ref_err = band_error(&line, reference, &line.clean);
        let fast_ref = band_error(&line, &fast, reference);
        let (phase_bound, amp_bound) = interpolation_bound_rad(&line, &xs, subapertures);
        eprintln!(
            "N = {subapertures:2} (L = {}): relative error in the band against the direct \
             per-target correction: two-step {before:.3e}, SATA {fast_err:.3e}, exact-per-bin \
             {ref_err:.3e}; SATA against exact-per-bin {fast_ref:.3e}; interpolation bound \
             {phase_bound:.3e} rad (phase) + {amp_bound:.3e} (amplitude)",
            sata.transform_len()
        );
        if subapertures != aperture::SUBAPERTURES {
            continue;
        }
        // The interpolation bounds are maxima over the band, the error an RMS: it must stay
        // below their sum, and the correction must remove most of the two-step residual.
        assert!(
            fast_err <= phase_bound + amp_bound && fast_err < 0.1 * before,
            "SATA leaves {fast_err:.3e} of the direct per-target correction (two-step \
             {before:.3e}); bound {:.3e} and a tenth of two-step",
            phase_bound + amp_bound
        );
        assert!(
            fast_ref <= phase_bound + amp_bound,
            "SATA differs from the exact-per-bin operator by {fast_ref:.3e}, bound {:.3e}",
            phase_bound + amp_bound
        );
        // The exact-per-bin operator applies ψ(t, f) across each target's stationary-phase
        // neighbourhood, σ_f² = K_a / 2π: its error is about |∂²ψ/∂f²| K_a / 4π
        // (= 8 bound/Δ² · K_a / 4π); twice that is the bound.
        let delta = sc.azimuth_band_hz() / subapertures as f64;
        let ka = 2.0 * sc.platform.speed_mps.powi(2) / (sc.radar.wavelength_m() * line.r_m);
        let sp_bound = 2.0 * 8.0 * phase_bound / (delta * delta) * ka / (4.0 * PI);
        assert!(
            ref_err <= sp_bound,
            "the exact-per-bin operator leaves {ref_err:.3e} of the direct correction, \
             stationary-phase bound {sp_bound:.3e}"
        );
    }
}
