//! The body-fixed antenna (issue 19, `radar.antenna_steering = "body"`; echo.rs, "Body-fixed
//! antenna"): the beam follows the body's x axis turned by the attitude.
//!
//! - The echo: the fast path against the slow direct one, and the NUFFT path against its
//!   term-by-term reference, under a yaw; a body-fixed antenna at zero attitude is the
//!   zero-Doppler antenna, bit for bit.
//! - Acceptance, on the `ideal` geometry with a constant yaw ψ = −2° (an `[attitude]` yaw
//!   sinusoid of frequency 0 and phase π/2): the beam centre's line of sight has along-track
//!   cosine `ŝ_x = −sin ψ sin θ_l`, `sin θ_l = sqrt(1 − (H/R)²)`, so the centroid is
//!   `f_dc(R) = −2 v sin ψ sin θ_l / λ` (290 Hz at 10 km, moving 3.9 Hz across the 400 m
//!   swath), not the issue's `2 v sin 2° / λ` = 335 Hz, which is a 2° mounting squint's (a
//!   rotation in the slant plane, not about the vertical). Every range block's estimate is
//!   within 5 Hz of `f_dc` at its range; processed about the estimate every target is at
//!   theory; processed about zero Doppler, the loss and ambiguity the pattern predicts;
//!   backprojection with the pattern about each pulse's believed axis puts the peak at the
//!   target, at theory.
//!
//! Every test prints what it measured.

use sarmoco::echo::{self, nufft};
use sarmoco::pipeline;
use sarmoco::scene::{self, Scene};
use sarmoco::trajectory::attitude::body_x_axis;

mod support {
    pub mod centroid;
    pub mod compare;
    pub mod runs;
}
use support::centroid::{
    assert_blocks_within_5_hz, assert_zero_doppler_loss_and_ambiguity, targets_per_block,
};
use support::compare::{relative_l2, relative_l2_rows};
use support::runs::{assert_deviations_within, focused_deviations, run, targets};

/// The constant yaw, rad (−2°: the centroid comes out positive, as the shared zero-Doppler
/// prediction assumes).
const YAW_RAD: f64 = -0.034_906_585_039_886_59;

/// The settings of a body-fixed antenna under the constant yaw.
fn body_set() -> Vec<String> {
    vec![
        "radar.antenna_steering=\"body\"".into(),
        format!(
            "attitude.yaw=[{{amplitude_rad = {YAW_RAD}, frequency_hz = 0.0, phase_rad = {}}}]",
            std::f64::consts::FRAC_PI_2
        ),
    ]
}

#[test]
fn the_body_echo_fast_and_nufft_paths_match_their_references() {
    let scene = body_scene(None, Some(&[0, 3, 7]));
    let (_, _, track) = pipeline::true_motion(&scene).unwrap();
    let axes = pipeline::true_antenna_axes(&scene, &track.t_s).expect("a body-fixed antenna");
    let a = axes[0];
    eprintln!("antenna axis under ψ = {YAW_RAD} rad: {a:?}");
    assert!((a[0] - YAW_RAD.cos()).abs() < 1e-15 && (a[1] - YAW_RAD.sin()).abs() < 1e-15);
    let fast = echo::synthesize_pointed(&scene, &track.position_m, Some(&axes));
    let slow = echo::direct_pointed(&scene, &track.position_m, Some(&axes));
    let err = relative_l2(&fast.data, &slow.data);
    eprintln!("body echo, fast vs direct: relative L2 {err:.3e}");
    // As tests/focusing.rs's broadside bound: both are f32 sums of the same f64 phases.
    assert!(
        err < 3e-7,
        "fast vs direct body echo: relative L2 {err:.3e} (bound 3e-7)"
    );
    // The yaw moved the beam: the zero-Doppler antenna's echo is another one.
    let zero = echo::synthesize(&scene, &track.position_m);
    let moved = relative_l2(&zero.data, &slow.data);
    eprintln!("body echo against the zero-Doppler antenna's: relative L2 {moved:.3}");
    assert!(
        moved > 0.5,
        "the yaw left the echo nearly unchanged ({moved:.3})"
    );

    // The NUFFT path against its term-by-term reference on a few pulses (f64 rows).
    let sorted = nufft::sorted_by_x(nufft::scene_scatterers(&scene));
    let pulses: Vec<usize> = (0..scene.data_grid().n_az).step_by(397).collect();
    let exact = nufft::direct_rows(&scene, &track.position_m, Some(&axes), &sorted, &pulses);
    let tol = scene.echo.tolerance;
    let fast = nufft::nufft_rows(
        &scene,
        &track.position_m,
        Some(&axes),
        &sorted,
        &pulses,
        tol,
    );
    let err = relative_l2_rows(&fast, &exact);
    eprintln!(
        "body NUFFT echo vs its direct reference, {} pulses: relative L2 {err:.3e} (tolerance \
         {tol:.0e})",
        pulses.len()
    );
    // As tests/extended.rs's bound at 1e-6 (NaN, an empty reference, fails too).
    assert!(err < 10.0 * tol, "NUFFT body echo: relative L2 {err:.3e}");
}

#[test]
fn a_body_fixed_antenna_at_zero_attitude_is_the_zero_doppler_antenna_bit_for_bit() {
    let set = ["radar.antenna_steering=\"body\"".to_string()];
    let body = scene::load("ideal", &set).unwrap();
    let plain = scene::load("ideal", &[]).unwrap();
    let (_, _, track) = pipeline::true_motion(&plain).unwrap();
    let a = pipeline::synthesize_raw(&body, &track);
    let b = pipeline::synthesize_raw(&plain, &track);
    let same = a.data.iter().zip(&b.data).all(|(x, y)| x == y);
    eprintln!(
        "zero attitude: axis {:?}; body and zero-Doppler echoes identical: {same}",
        body_x_axis([0.0; 3])
    );
    assert_eq!(a.grid, b.grid);
    assert!(
        same,
        "a body-fixed antenna at zero attitude changed the echo"
    );
}

/// The `ideal` scene with the body-fixed antenna under the constant yaw and
/// `processing.doppler_centroid` as given (`None`: the default, which is `"estimate"` with
/// `"body"`), one target per range block of the estimator, 9 m short of the block's centre
/// (as `doppler_centroid.rs`'s squinted scene, for the same reasons), at x = 700 and 800 m
/// alternately. The flight is 11 s (1650 m): the lobe's leads that validation allows for a 2°
/// yaw bound are ±620 m (`Scene::lobe_sine_span`, conservative; the beam really spans 40 to
/// 570 m ahead at 10 km), and each target's zero-Doppler ambiguity (−625 m) stays in the
/// image.
fn body_scene(doppler_centroid: Option<&str>, only: Option<&[usize]>) -> Scene {
    let mut set = body_set();
    set.push("platform.duration_s=11".into());
    if let Some(dc) = doppler_centroid {
        set.push(format!("processing.doppler_centroid=\"{dc}\""));
    }
    let mut placeholder = set.clone();
    placeholder.push("targets=[{name = \"t\", position_m = [700.0, 8660.254, 0.0]}]".into());
    let placeholder = scene::load("ideal", &placeholder).expect("the body scene validates");
    set.push(targets_per_block(&placeholder, only));
    scene::load("ideal", &set).expect("the body scene validates")
}

/// The centroid of the yawed beam at slant range `r_m` from the nominal track (module doc):
/// `2 v ŝ_x / λ` with `ŝ_x = −sin ψ sqrt(1 − (H/R)²)`, the beam centre `ŝ · â = 0`.
fn predicted_centroid_hz(scene: &Scene, r_m: f64) -> f64 {
    let sin_look = (1.0 - (scene.platform.altitude_m / r_m).powi(2)).sqrt();
    2.0 * scene.platform.speed_mps * (-YAW_RAD.sin() * sin_look) / scene.radar.wavelength_m()
}

/// The estimate per range block against the beam's centroid at its range; every target of
/// the range-Doppler, CSA and ω-K images formed about the one estimated value at theory (IRW
/// within 2 %, PSLR within 0.5 dB). The one value leaves the swath's edges 1.7 Hz off their
/// own centroid (`δu = 0.0068` of the pattern, whose band edges are its nulls: the energy cut
/// is `δu³/3`, and the window off-centre by `δu` moves the peak at second order, below
/// 10⁻³ dB; README "Body-fixed antenna").
#[test]
fn a_two_degree_yaw_estimate_within_5_hz_of_the_beam_and_targets_at_theory() {
    let scene = body_scene(None, None);
    let issue_hz =
        2.0 * scene.platform.speed_mps * 2f64.to_radians().sin() / scene.radar.wavelength_m();
    let r = run(&scene, &["truth", "truth/csa", "truth/wk"]);
    let used = &r.strategies[0].doppler_centroid;
    assert_eq!(used.mode, "estimate", "the default with \"body\"");
    let e = used.estimate.as_ref().expect("an estimate");
    eprintln!(
        "yaw −2°, body-fixed: estimate {:.3} Hz (ACCC {:.3} Hz + {} PRF), coefficient {:.3}; \
         the issue's 2 v sin 2° / λ = {issue_hz:.3} Hz is a 2° mounting squint's",
        e.doppler_centroid_hz, e.fractional_hz, e.ambiguity, e.coefficient
    );
    assert_blocks_within_5_hz(e, &|r_m| predicted_centroid_hz(&scene, r_m));
    let th = &r.theory;
    // Range-Doppler, CSA and ω-K alike take the one estimated value over the swath.
    for (name, q) in ["truth", "truth/csa", "truth/wk"]
        .iter()
        .flat_map(|n| targets(&r, n).into_iter().map(move |q| (n, q)))
    {
        let label = format!("{name} about the estimate, {}", q.name);
        let dev = focused_deviations(&label, q, th);
        eprintln!(
            "  {label}: IRW rg {:+.3} % az {:+.3} %; PSLR rg {:+.3} dB az {:+.3} dB from theory",
            100.0 * dev.0[0],
            100.0 * dev.0[1],
            dev.1[0],
            dev.1[1]
        );
        assert_deviations_within(&label, dev, 0.02, 0.5);
    }
}

#[test]
fn a_two_degree_yaw_about_zero_doppler_shows_the_loss_and_ambiguity_the_pattern_predicts() {
    let about = body_scene(Some("estimate"), None);
    let zero = body_scene(Some("zero"), None);
    let r_about = run(&about, &["truth"]);
    let r_zero = run(&zero, &["truth"]);
    let f_dc = |r0: f64| predicted_centroid_hz(&about, r0);
    assert_zero_doppler_loss_and_ambiguity(&about, &r_about, &r_zero, &f_dc);
}

/// Backprojection with the body-fixed pattern about the believed axis (`truth`: the true
/// attitude) on the nearest and farthest blocks' targets: the scorer's peak (16× upsampled,
/// deskewed) within a tenth of a resolution cell of the target (range 0.1 m, azimuth
/// 0.05 m), the target at theory.
#[test]
fn backprojection_with_the_body_fixed_beam_puts_the_target_at_theory() {
    let scene = body_scene(None, Some(&[0, 7]));
    let r = run(&scene, &["truth/bp"]);
    let th = &r.theory;
    for (t, q) in scene.targets.iter().zip(targets(&r, "truth/bp")) {
        let r0 = scene.closest_range_m(t);
        let (dx, dr) = (
            q.peak_offset_azimuth_m.expect("a peak"),
            q.peak_offset_range_m.expect("a peak"),
        );
        let label = format!("truth/bp, {}", t.name);
        let dev = focused_deviations(&label, q, th);
        eprintln!(
            "  {label} (R0 {r0:.1} m): peak at x {:+.3} m, r {:+.3} m; IRW rg {:+.3} % az \
             {:+.3} %; PSLR rg {:+.3} dB az {:+.3} dB from theory",
            dx,
            dr,
            100.0 * dev.0[0],
            100.0 * dev.0[1],
            dev.1[0],
            dev.1[1]
        );
        assert!(
            dx.abs() < 0.05 && dr.abs() < 0.1,
            "{label}: peak {dx:+.3} m, {dr:+.3} m off"
        );
        assert_deviations_within(&label, dev, 0.02, 0.5);
    }
}
