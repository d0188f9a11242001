//! Fast factorised backprojection (`focus::backprojection::ffbp`, issue 23) against fast exact
//! backprojection in the same run, along the true track (the `truth` strategy's track), on
//! every chip of `ideal` and `paper`.
//!
//! The bounds: every target within 2 % IRW, 0.5 dB PSLR and 10° peak phase of exact
//! BP. The image-wide difference (relative L2 over the chips, dB) is printed beside the
//! per-target values; FFBP's only approximation is its azimuth interpolation of demodulated
//! subimages, once per stage (module doc), so these differences are what it costs.

use num_complex::Complex32;
use rustfft::FftPlanner;
use sarmoco::focus::Slc;
use sarmoco::focus::backprojection::{
    self, ChipCentre,
    ffbp::{FfbpKernels, FfbpSettings},
};
use sarmoco::pipeline;
use sarmoco::quality::{self, TargetStatus};
use sarmoco::scene::{self, BpRegion, Scene};
use std::f64::consts::PI;

fn wrap_deg(rad: f64) -> f64 {
    ((rad + PI).rem_euclid(2.0 * PI) - PI).to_degrees()
}

/// `‖a − b‖ / ‖b‖` in dB over all pixels.
fn difference_db(a: &[Complex32], b: &[Complex32]) -> f64 {
    let (mut d2, mut r2) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        d2 += (x - y).norm_sqr() as f64;
        r2 += y.norm_sqr() as f64;
    }
    10.0 * (d2 / r2).log10()
}

/// Forms `scene`'s chips (about each target's true position) by exact BP and by FFBP along the
/// true track (FFBP over the whole grid instead if `ffbp_full`), prints and checks every target
/// against the bounds, and returns the image-wide difference in dB (over the chips;
/// with `ffbp_full`, over the exact image's chips only).
fn assert_ffbp_matches_exact(label: &str, scene: &Scene, ffbp_full: bool) -> f64 {
    let (_, _, track) = pipeline::true_motion(scene).unwrap();
    let raw = pipeline::synthesize_raw(scene, &track);
    let mut planner = FftPlanner::new();
    let spectrum = pipeline::compress(scene, &raw, &mut planner);
    let expected = pipeline::expected_targets(scene);
    let centres: Vec<ChipCentre> = expected
        .iter()
        .map(|e| ChipCentre {
            azimuth_m: e.azimuth_m,
            slant_range_m: e.slant_range_m,
        })
        .collect();
    let exact: Slc =
        backprojection::focus(&spectrum, scene, &track.position_m, &centres, &mut planner).unwrap();
    let mut ffbp_scene = scene.clone();
    if ffbp_full {
        ffbp_scene.processing.bp_region = BpRegion::Full;
    }
    let (fast, _) = backprojection::focus_ffbp(
        &spectrum,
        &ffbp_scene,
        &track.position_m,
        &centres,
        &mut planner,
        &FfbpSettings::default(),
    )
    .unwrap();
    assert_eq!(fast.grid, exact.grid);
    // Over the chips: the exact image is zero elsewhere.
    let on_chips: Vec<Complex32> = (fast.data.iter().zip(&exact.data))
        .map(|(f, e)| {
            if e.norm_sqr() > 0.0 {
                *f
            } else {
                Complex32::new(0.0, 0.0)
            }
        })
        .collect();
    let image_db = difference_db(&on_chips, &exact.data);
    eprintln!("{label}: FFBP − exact BP, image-wide relative L2 {image_db:.1} dB");
    let theory = pipeline::theory(scene).unwrap();
    let config = pipeline::quality_config(scene);
    for i in 0..expected.len() {
        let f =
            quality::measure_target(&fast.data, &fast.grid, &expected, i, &theory, &config).quality;
        let e = quality::measure_target(&exact.data, &exact.grid, &expected, i, &theory, &config)
            .quality;
        let n = &e.name;
        assert_eq!(
            e.status,
            TargetStatus::Ok,
            "{label} {n}: exact {:?}",
            e.reason
        );
        assert_eq!(
            f.status,
            TargetStatus::Ok,
            "{label} {n}: FFBP {:?}",
            f.reason
        );
        let irw_rg = f.irw_range_m.unwrap() / e.irw_range_m.unwrap() - 1.0;
        let irw_az = f.irw_azimuth_m.unwrap() / e.irw_azimuth_m.unwrap() - 1.0;
        let pslr_rg = f.pslr_range_db.unwrap() - e.pslr_range_db.unwrap();
        let pslr_az = f.pslr_azimuth_db.unwrap() - e.pslr_azimuth_db.unwrap();
        let phase = wrap_deg(f.peak_phase_rad.unwrap() - e.peak_phase_rad.unwrap());
        let peak = f.peak_db.unwrap() - e.peak_db.unwrap();
        eprintln!(
            "{label} {n}: FFBP − exact: IRW rg {:+.3} % az {:+.3} %; PSLR rg {pslr_rg:+.3} dB \
             az {pslr_az:+.3} dB (exact az {:.2}); phase {phase:+.2}°; peak {peak:+.3} dB",
            100.0 * irw_rg,
            100.0 * irw_az,
            e.pslr_azimuth_db.unwrap(),
        );
        for (what, d) in [("range", irw_rg), ("azimuth", irw_az)] {
            assert!(
                d.abs() <= 0.02,
                "{label} {n}: {what} IRW differs by {:+.3} % from exact BP (bound 2 %)",
                100.0 * d
            );
        }
        for (what, d) in [("range", pslr_rg), ("azimuth", pslr_az)] {
            assert!(
                d.abs() <= 0.5,
                "{label} {n}: {what} PSLR differs by {d:+.3} dB from exact BP (bound 0.5 dB)"
            );
        }
        assert!(
            phase.abs() <= 10.0,
            "{label} {n}: peak phase differs by {phase:+.2}° from exact BP (bound 10°)"
        );
    }
    image_db
}

#[test]
fn ffbp_matches_exact_bp_on_every_target_of_ideal() {
    let scene = scene::load("ideal", &[]).unwrap();
    assert_ffbp_matches_exact("ideal", &scene, false);
}

#[test]
fn ffbp_matches_exact_bp_on_every_target_of_paper() {
    let scene = scene::load("paper", &[]).unwrap();
    assert_ffbp_matches_exact("paper", &scene, false);
}

/// FFBP of the whole `paper` grid (`processing.bp_region = "full"`: its own long blocks, each
/// subaperture's pulses upsampled as it is formed) against exact BP's chips, target by target:
/// the same bounds as on the chips.
#[test]
fn ffbp_of_the_whole_paper_grid_matches_exact_bp_on_every_target() {
    let scene = scene::load("paper", &[]).unwrap();
    assert_ffbp_matches_exact("paper, FFBP whole grid", &scene, true);
}

/// FFBP on its vectorised kernels (stage 0 on the fast exact path's loop, merges with tabulated
/// taps and polynomial phasors) against FFBP on the slow f64 reference kernels, on every chip
/// of `ideal`: the same factorisation, so the difference is only the kernels' own. Bound: the
/// issue's −60 dB for the fast exact path against its reference, whose f32 error analysis
/// (`fast.rs`, at most about −64 dB per pixel-pulse) stage 0 inherits; the merges' table and
/// phasor add below −100 dB (`merge.rs`).
#[test]
fn vectorised_ffbp_kernels_follow_the_reference_kernels() {
    let scene = scene::load("ideal", &[]).unwrap();
    let (_, _, track) = pipeline::true_motion(&scene).unwrap();
    let raw = pipeline::synthesize_raw(&scene, &track);
    let mut planner = FftPlanner::new();
    let spectrum = pipeline::compress(&scene, &raw, &mut planner);
    let centres: Vec<ChipCentre> = pipeline::expected_targets(&scene)
        .iter()
        .map(|e| ChipCentre {
            azimuth_m: e.azimuth_m,
            slant_range_m: e.slant_range_m,
        })
        .collect();
    let mut form = |kernels: FfbpKernels| {
        let settings = FfbpSettings {
            kernels,
            ..FfbpSettings::default()
        };
        backprojection::focus_ffbp(
            &spectrum,
            &scene,
            &track.position_m,
            &centres,
            &mut planner,
            &settings,
        )
        .unwrap()
    };
    let (fast, fast_pairs) = form(FfbpKernels::Vectorised);
    let (slow, slow_pairs) = form(FfbpKernels::Reference);
    let db = difference_db(&fast.data, &slow.data);
    eprintln!("ideal: FFBP vectorised − reference kernels, relative L2 {db:.1} dB");
    assert!(
        db < -60.0,
        "FFBP's vectorised kernels differ from the reference kernels by {db:.1} dB (bound −60 dB)"
    );
    // The pairs |u| ≤ 1 decides: the same up to pixel-pulses at the lobe's edge, where f32
    // and f64 may round `|u|` to either side of 1 (a few per million).
    let rel = (fast_pairs as f64 / slow_pairs as f64 - 1.0).abs();
    assert!(
        rel < 1e-5,
        "stage-0 pairs: vectorised {fast_pairs}, reference {slow_pairs} (relative {rel:.2e}, bound 1e-5)"
    );
}
