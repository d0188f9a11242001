//! Autofocus as a comparison (issue 21): PGA, map drift and minimum entropy judged by how much
//! of a known phase error they recover.
//!
//! - **Injected errors on `ideal`** (the test hook `processing.azimuth_phase_error`,
//!   `scene::injection`): quadratic π and 4π, cubic 2π and a sinusoid of 1 rad at three cycles
//!   per aperture, on the `truth` track. Each method recovers what it models to below π/8 of
//!   residual RMS: PGA and minimum entropy every case, map drift the quadratics with two
//!   subapertures and (the default, six) every case. PGA takes one scatterer per target.
//! - **Clutter** (a dense random-scatterer patch; extended scenes, issue 17, had not landed):
//!   with `imu+geostar`, each method lowers the residual RMS phase and raises the coherence
//!   against a motion-free focus of the same scatterers.
//!
//! Residuals are the scorer's (`quality::autofocus`): RMS of (true residual − estimate) with
//! the constant and linear term per covered stretch removed; no method sees the truth.

use rand::{Rng, SeedableRng};
use sarmoco::focus::Slc;
use sarmoco::focus::autofocus;
use sarmoco::focus::range_doppler::FocusWorkspace;
use sarmoco::pipeline::{self, RunResult, Silent};
use sarmoco::quality::autofocus::{AutofocusReport, score};
use sarmoco::scene::{self, Autofocus, Focuser, Navigation, Scene, Target};
use std::f64::consts::PI;

fn run(scene: &Scene, list: &[&str]) -> RunResult {
    let names: Vec<String> = list.iter().map(|s| s.to_string()).collect();
    pipeline::run(scene, &names, &Silent).expect("the scene runs")
}

fn af<'a>(r: &'a RunResult, n: &str) -> &'a AutofocusReport {
    let s = r.strategies.iter().find(|s| s.name == n).unwrap();
    s.autofocus.as_ref().expect("an autofocus strategy reports")
}

fn mean_irw(r: &RunResult, n: &str) -> f64 {
    let s = r.strategies.iter().find(|s| s.name == n).unwrap();
    s.measurements
        .iter()
        .map(|m| m.quality.irw_azimuth_m.unwrap_or(f64::NAN))
        .sum::<f64>()
        / s.measurements.len() as f64
}

/// The detrended RMS of `f` over `[a, b]` s, by a fine sum: the closed form of what the scorer
/// must report as the true residual for an injected error alone.
fn detrended_rms(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let n = 20_000;
    let t: Vec<f64> = (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect();
    let mut y: Vec<f64> = t.iter().map(|&t| f(t)).collect();
    sarmoco::numerics::series::detrend(&mut y);
    (y.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt()
}

const CASES: [(&str, f64); 4] = [
    ("quadratic", PI),
    ("quadratic", 4.0 * PI),
    ("cubic", 2.0 * PI),
    ("sinusoid", 1.0),
];

fn injected(kind: &str, amplitude_rad: f64, extra: &[String]) -> Scene {
    let mut set = vec![
        format!("processing.azimuth_phase_error={kind}"),
        format!("processing.azimuth_phase_error_rad={amplitude_rad}"),
    ];
    set.extend_from_slice(extra);
    scene::load("ideal", &set).unwrap()
}

#[test]
fn each_method_recovers_the_injected_errors_it_models() {
    let bound = PI / 8.0;
    let mut failures = Vec::new();
    eprintln!("case | method | true residual (rad) | after (rad) | iterations | scatterers | s");
    for (kind, amp) in CASES {
        let scene = injected(kind, amp, &[]);
        let r = run(&scene, &["truth+pga", "truth+md", "truth+me"]);
        // The hook and the scorer: on the truth track the residual is the injected phase
        // alone, so its detrended RMS over the covered stretch has a closed form.
        let pga = af(&r, "truth+pga");
        assert_eq!(pga.segments_s.len(), 1, "{kind}: one covered stretch");
        let [a, b] = pga.segments_s[0];
        let expected = detrended_rms(|t| scene.injected_phase_rad(t), a, b);
        let aperture = scene.reference_aperture_s();
        if kind == "quadratic" {
            // A u² over a stretch of length L: A (L/T)² √(4/45).
            let closed = amp * ((b - a) / aperture).powi(2) * (4.0f64 / 45.0).sqrt();
            assert!(
                (expected / closed - 1.0).abs() < 1e-3,
                "detrended RMS {expected} against the closed form {closed}"
            );
        }
        assert!(
            (pga.true_residual_rms_rad / expected - 1.0).abs() < 1e-3,
            "{kind} {amp:.3}: the scorer's true residual {:.4} rad, the injected error's {:.4}",
            pga.true_residual_rms_rad,
            expected
        );
        // One scatterer per target (issue 21: not the target's own range sidelobes).
        assert_eq!(
            pga.scatterers,
            scene.targets.len(),
            "{kind} {amp:.3}: PGA counted {} scatterers for {} targets",
            pga.scatterers,
            scene.targets.len()
        );
        for method in ["truth+pga", "truth+md", "truth+me"] {
            let a = af(&r, method);
            eprintln!(
                "{kind} {amp:.3} | {method} | {:.3} | {:.4} | {} | {} | {:.2} | IRW {:.4} m",
                a.true_residual_rms_rad,
                a.corrected_residual_rms_rad,
                a.iterations,
                a.scatterers,
                a.seconds,
                mean_irw(&r, method)
            );
            if a.corrected_residual_rms_rad >= bound {
                failures.push(format!(
                    "{kind} {amp:.3}: {method} leaves {:.4} rad (bound π/8)",
                    a.corrected_residual_rms_rad
                ));
            }
        }
    }
    // Map drift with two subapertures: the quadratic per aperture it models.
    for (kind, amp) in &CASES[..2] {
        let scene = injected(kind, *amp, &["processing.map_drift_subapertures=2".into()]);
        let r = run(&scene, &["truth+md"]);
        let a = af(&r, "truth+md");
        eprintln!(
            "{kind} {amp:.3} | truth+md, 2 subapertures | {:.3} | {:.4} | {} | {} | {:.2}",
            a.true_residual_rms_rad,
            a.corrected_residual_rms_rad,
            a.iterations,
            a.scatterers,
            a.seconds
        );
        if a.corrected_residual_rms_rad >= bound {
            failures.push(format!(
                "{kind} {amp:.3}: map drift with 2 subapertures leaves {:.4} rad",
                a.corrected_residual_rms_rad
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}

/// A dense random-scatterer patch in the paper's radar and sensors, 12 s of flight: `n`
/// scatterers uniformly over 4–8 s of slow time and ±30 m of slant range about 10 km, with
/// Rayleigh amplitudes (circular Gaussian reflectivity, MODEL.md §3), from `seed`.
fn clutter_scene(seed: u64, n: usize, motion: bool) -> Scene {
    let mut set = vec![
        format!("seed={seed}"),
        "platform.duration_s=12".into(),
        "swath.near_range_m=9950".into(),
        "swath.far_range_m=10050".into(),
        // Over 12 s instead of the paper's 30 s the GEOSTAR fit is poorer; 0.1 m² instead of
        // 10 m² per axis keeps the fused residual near the paper's few radians.
        "geostar.variance_m2=0.1".into(),
        // Replaced below: a placeholder inside the narrowed swath, for validation.
        "targets=[{ name = \"p\", position_m = [900.0, 8660.254, 0.0] }]".into(),
    ];
    if !motion {
        set.push("motion.cross_track=[]".into());
    }
    let mut s = scene::load("paper", &set).unwrap();
    let h = s.platform.altitude_m;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x0063_6c75_7474_6572);
    s.targets = (0..n)
        .map(|i| {
            let x = 600.0 + 600.0 * rng.random::<f64>();
            let r = 9970.0 + 60.0 * rng.random::<f64>();
            let u: f64 = rng.random::<f64>().max(1e-12);
            Target {
                name: format!("c{i}"),
                position_m: [x, (r * r - h * h).sqrt(), 0.0],
                amplitude: (-u.ln()).sqrt(),
            }
        })
        .collect();
    s
}

/// Mean coherence magnitude of `a` against `b` over blocks of 64 rows × 16 range bins that hold
/// energy, each block's `max |Σ a(k+dk, j+dj) b*(k, j)| / √(Σ|a|² Σ|b|²)` over integer shifts
/// `|dk| ≤ 32`, `|dj| ≤ 2` (coregistration: the linear phase no autofocus can observe moves the
/// image, by `R0 δv/v`), weighted by the block's energy in `b`. Blockwise, so that the slowly
/// varying constant phase does not decide it either.
fn coherence(a: &Slc, b: &Slc) -> f64 {
    use num_complex::Complex64;
    let (n_az, n_rg) = (a.grid.n_az, a.grid.n_rg);
    let at = |s: &Slc, k: isize, j: isize| -> Complex64 {
        if k < 0 || j < 0 || k >= n_az as isize || j >= n_rg as isize {
            return Complex64::new(0.0, 0.0);
        }
        let x = s.data[k as usize * n_rg + j as usize];
        Complex64::new(x.re as f64, x.im as f64)
    };
    let (mut num, mut den) = (0.0, 0.0);
    for k0 in (0..n_az).step_by(64) {
        for j0 in (0..n_rg).step_by(16) {
            let cells: Vec<(isize, isize)> = (k0..(k0 + 64).min(n_az))
                .flat_map(|k| (j0..(j0 + 16).min(n_rg)).map(move |j| (k as isize, j as isize)))
                .collect();
            let eb: f64 = cells.iter().map(|&(k, j)| at(b, k, j).norm_sqr()).sum();
            if eb <= 0.0 {
                continue;
            }
            let mut best = 0.0f64;
            for dk in -32..=32isize {
                for dj in -2..=2isize {
                    let (mut c, mut ea) = (Complex64::new(0.0, 0.0), 0.0);
                    for &(k, j) in &cells {
                        let x = at(a, k + dk, j + dj);
                        c += x * at(b, k, j).conj();
                        ea += x.norm_sqr();
                    }
                    if ea > 0.0 {
                        best = best.max(c.norm() / (ea * eb).sqrt());
                    }
                }
            }
            num += eb * best;
            den += eb;
        }
    }
    num / den
}

/// The image of `scene` along `navigation`'s track (range-Doppler), and the tracks.
fn focus(
    scene: &Scene,
    navigation: Navigation,
) -> (Slc, sarmoco::trajectory::Track, sarmoco::trajectory::Track) {
    let (truth, pulse_t_s, true_track) = pipeline::true_motion(scene).unwrap();
    let raw = pipeline::synthesize_raw(scene, &true_track);
    let mut planner = rustfft::FftPlanner::new();
    let spectrum = pipeline::compress(scene, &raw, &mut planner);
    drop(raw);
    let nav = pipeline::simulate_nav(scene, &truth).unwrap();
    let est = pipeline::estimate(navigation, scene, nav.as_ref(), &truth, &pulse_t_s).unwrap();
    let (slc, _, _) = pipeline::form_image(
        scene,
        Focuser::RangeDoppler,
        &spectrum,
        &est.track,
        None,
        &[],
        &mut FocusWorkspace::default(),
        &mut planner,
    )
    .unwrap();
    (slc, est.track, true_track)
}

/// Every method must lower the residual and raise the coherence on every seed (issue 21's
/// clutter acceptance).
fn clutter_seeds(seeds: &[u64]) {
    let n = 600;
    let mut failures = Vec::new();
    for &seed in seeds {
        let scene = clutter_scene(seed, n, true);
        let reference = focus(&clutter_scene(seed, n, false), Navigation::Truth).0;
        let (slc, track, true_track) = focus(&scene, Navigation::ImuGeostar);
        let before = coherence(&slc, &reference);
        for method in Autofocus::METHODS {
            let (out, est) = autofocus::apply(method, slc.clone(), &scene).unwrap();
            let rep = score(&est.unwrap(), &scene, &track, &true_track).unwrap();
            let after = coherence(&out, &reference);
            eprintln!(
                "seed {seed}, {n} scatterers, imu+geostar{}: residual {:.3} → {:.3} rad, \
                 coherence {before:.3} → {after:.3}, {} iterations, {} scatterers, {:.2} s",
                method.suffix(),
                rep.true_residual_rms_rad,
                rep.corrected_residual_rms_rad,
                rep.iterations,
                rep.scatterers,
                rep.seconds
            );
            let worse =
                rep.corrected_residual_rms_rad >= rep.true_residual_rms_rad || after <= before;
            if worse {
                failures.push(format!(
                    "seed {seed} {}: residual {:.3} → {:.3} rad, coherence {before:.3} → \
                     {after:.3}",
                    method.suffix(),
                    rep.true_residual_rms_rad,
                    rep.corrected_residual_rms_rad
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("; "));
}

/// Five seeds of clutter (about five minutes on two cores): run with
/// `cargo test --release --test autofocus_methods -- --ignored`.
#[test]
#[ignore = "five seeds of clutter, about five minutes"]
fn on_clutter_every_method_improves_imu_geostar() {
    clutter_seeds(&[1, 2, 3, 4, 5]);
}

/// PGA on one seed of clutter (seed 1, about 15 s): each iteration's update and its residual
/// against the truth, through PGA's observer (the truth stays in the test), then the issue's
/// clutter acceptance for `+pga`: the residual falls, to below π/8 as on the injected cases,
/// and the coherence with the motion-free focus rises. With the old per-scatterer window
/// PGA diverged here (8.73 → 49.7 rad; module docs of `focus::pga`).
#[test]
fn on_one_clutter_seed_pga_improves_imu_geostar() {
    let (seed, n) = (1, 600);
    let scene = clutter_scene(seed, n, true);
    let reference = focus(&clutter_scene(seed, n, false), Navigation::Truth).0;
    let (slc, track, true_track) = focus(&scene, Navigation::ImuGeostar);
    let before = coherence(&slc, &reference);
    let (out, est) = sarmoco::focus::pga::pga_observed(slc, &scene, &mut |e| {
        let rep = score(e, &scene, &track, &true_track).unwrap();
        eprintln!(
            "iteration {}: update {:.3} rad, {} scatterers, residual {:.3} → {:.3} rad",
            e.iterations,
            e.update_rms_rad.last().copied().unwrap_or(0.0),
            e.scatterers,
            rep.true_residual_rms_rad,
            rep.corrected_residual_rms_rad
        );
    })
    .unwrap();
    let rep = score(&est, &scene, &track, &true_track).unwrap();
    let after = coherence(&out, &reference);
    eprintln!(
        "seed {seed}, imu+geostar+pga: residual {:.3} → {:.3} rad, coherence {before:.3} → \
         {after:.3}, {} iterations (updates {:.3?} rad)",
        rep.true_residual_rms_rad,
        rep.corrected_residual_rms_rad,
        rep.iterations,
        rep.update_rms_rad
    );
    assert!(
        rep.corrected_residual_rms_rad < rep.true_residual_rms_rad.min(PI / 8.0),
        "PGA leaves {:.3} rad of {:.3} (bound π/8 = {:.3})",
        rep.corrected_residual_rms_rad,
        rep.true_residual_rms_rad,
        PI / 8.0
    );
    assert!(
        after > before,
        "coherence with the motion-free focus {before:.3} → {after:.3}"
    );
}
