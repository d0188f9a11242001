//! The focusing core against theory (MODEL.md §7–8): the chirp's matched filter, the ideal
//! scene with uniform and Taylor weighting across the swath, and the fast echo against the
//! direct reference. The quantities are deterministic, so each tolerance is a few times the
//! agreement reached, but not below the measurement's own precision (16× upsampling measures
//! IRW to 0.1 % and PSLR to 0.05 dB, MODEL.md §8: its error depends on where a peak falls
//! between samples, so another target position may see up to that).

use num_complex::Complex32;
use rustfft::FftPlanner;
use sarmoco::echo;
use sarmoco::focus::range_compression;
use sarmoco::pipeline::{self, RunResult, Silent};
use sarmoco::quality::{self, TargetStatus};
use sarmoco::scene::{self, C_MPS, Scene};

mod support {
    pub mod compare;
}
use support::compare::relative_l2;

fn run(scene: &Scene) -> RunResult {
    pipeline::run(scene, &["truth".to_string()], &Silent).expect("the ideal scene runs")
}

fn true_track(scene: &Scene) -> Vec<[f64; 3]> {
    pipeline::true_motion(scene)
        .expect("trajectory")
        .2
        .position_m
}

/// Upsamples one compressed pulse by `factor` from its range spectrum, inserting the zeros at
/// the spectral minimum (Nyquist, for baseband data), and returns the power.
fn upsampled_power(spectrum_row: &[Complex32], factor: usize) -> Vec<f64> {
    let n = spectrum_row.len();
    let m = n * factor;
    let mut padded = vec![Complex32::new(0.0, 0.0); m];
    let half = n / 2;
    padded[..half].copy_from_slice(&spectrum_row[..half]);
    padded[m - (n - half)..].copy_from_slice(&spectrum_row[half..]);
    FftPlanner::new().plan_fft_inverse(m).process(&mut padded);
    padded.iter().map(|z| z.norm_sqr() as f64).collect()
}

/// The chirp's compressed response in range for one pulse, measured on its 16×-upsampled cut.
fn chirp_cut(filter: &str) -> (quality::CutMetrics, f64) {
    let scene = scene::load("ideal", &[format!("processing.range_filter={filter}")]).unwrap();
    let mut planner = FftPlanner::new();
    let grid = scene.data_grid();
    let raw = echo::synthesize(&scene, &true_track(&scene));
    let spectrum = range_compression::compress(
        &raw,
        &scene.radar,
        &scene.processing.range_window,
        scene.processing.range_filter,
        &mut planner,
    );
    // The pulse at the "centre" target's closest approach: t = x / v.
    let k =
        (scene.targets[1].position_m[0] / scene.platform.speed_mps * grid.prf_hz).round() as usize;
    let row = spectrum.pulses(k..k + 1);
    let power = upsampled_power(&row, 16);
    let spacing_m = C_MPS / (2.0 * grid.sample_rate_hz * 16.0);
    // Keep ±40 m about the peak: the other targets are hundreds of metres away.
    let peak = power
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i)
        .unwrap();
    let half = (40.0 / spacing_m) as usize;
    let cut = &power[peak - half..peak + half];
    let m = quality::analyse_cut(cut, spacing_m, None).expect("a measurable main lobe");
    (m, 0.886 * C_MPS / (2.0 * scene.radar.bandwidth_hz))
}

/// The plain matched filter `conj(S)` gives the uniform sinc up to the chirp's Fresnel ripple
/// at B·Tp = 750 (measured: PSLR 0.07 dB above −13.26 dB, IRW +0.9 %; bounds 0.15 dB, 2 %);
/// the equalised filter gives it to the measurement's own precision (measured 0.002 dB and
/// −0.02 %; bounds 0.01 dB, the rounding of −13.26 dB, and 0.1 %).
#[test]
fn chirp_matched_filter_gives_the_uniform_sinc() {
    for (filter, pslr_tol_db, irw_tol) in [("matched", 0.15, 0.02), ("equalised", 0.01, 0.001)] {
        let (m, irw_theory) = chirp_cut(filter);
        println!(
            "{filter} filter: PSLR {:.4} dB (theory −13.26), IRW {:.5} m (theory {irw_theory:.5} m, \
             {:+.3} %)",
            m.pslr_db,
            m.irw_m,
            100.0 * (m.irw_m / irw_theory - 1.0)
        );
        assert!(
            (m.pslr_db + 13.26).abs() <= pslr_tol_db,
            "{filter} filter: PSLR {:.3} dB, expected −13.26 ± {pslr_tol_db}",
            m.pslr_db
        );
        assert!(
            (m.irw_m / irw_theory - 1.0).abs() < irw_tol,
            "{filter} filter: IRW {:.4} m, theory {irw_theory:.4} m ± {:.1} %",
            m.irw_m,
            irw_tol * 100.0
        );
    }
}

/// The bounds every target of the uniform ideal scene must meet (issue 2).
fn assert_uniform_bounds(scene: &Scene, result: &RunResult) {
    let theory = &result.theory;
    let irw_range_expected = 0.886 * C_MPS / (2.0 * scene.radar.bandwidth_hz);
    let s = &result.strategies[0];
    let cell_rg = theory.irw_range_m.min(s.slc.grid.range_spacing_m);
    let cell_az = theory.irw_azimuth_m.min(s.slc.grid.azimuth_spacing_m);
    assert_eq!(s.measurements.len(), scene.targets.len());
    for m in &s.measurements {
        let q = &m.quality;
        let n = &q.name;
        assert_eq!(
            q.status,
            TargetStatus::Ok,
            "{n}: status {:?} ({:?})",
            q.status,
            q.reason
        );
        let irw_rg = q.irw_range_m.unwrap();
        println!(
            "{n}: range IRW {irw_rg:.5} m (0.886 c/2B {irw_range_expected:.5} m, {:+.3} %), PSLR \
             {:.3} dB, ISLR {:.3} dB; azimuth IRW {:.5} m (theory {:.5} m, {:+.3} %); offsets \
             azimuth {:+.5} m, range {:+.5} m (cells {cell_az:.4} m, {cell_rg:.4} m)",
            100.0 * (irw_rg / irw_range_expected - 1.0),
            q.pslr_range_db.unwrap(),
            q.islr_range_db.unwrap(),
            q.irw_azimuth_m.unwrap(),
            theory.irw_azimuth_m,
            100.0 * (q.irw_azimuth_m.unwrap() / theory.irw_azimuth_m - 1.0),
            q.peak_offset_azimuth_m.unwrap(),
            q.peak_offset_range_m.unwrap()
        );
        assert!(
            (irw_rg / irw_range_expected - 1.0).abs() < 0.001,
            "{n}: range IRW {irw_rg:.5} m, expected 0.886 c/2B = {irw_range_expected:.5} m ± 0.1 %"
        );
        let pslr_rg = q.pslr_range_db.unwrap();
        assert!(
            (pslr_rg + 13.26).abs() <= 0.05,
            "{n}: range PSLR {pslr_rg:.3} dB, expected −13.26 ± 0.05"
        );
        let islr_rg = q.islr_range_db.unwrap();
        assert!(
            (islr_rg + 10.16).abs() <= 0.1,
            "{n}: range ISLR {islr_rg:.3} dB, expected −10.16 ± 0.1 (MODEL.md §8)"
        );
        let irw_az = q.irw_azimuth_m.unwrap();
        assert!(
            (irw_az / theory.irw_azimuth_m - 1.0).abs() < 0.001,
            "{n}: azimuth IRW {irw_az:.5} m, theory {:.5} m ± 0.1 %",
            theory.irw_azimuth_m
        );
        let off_az = q.peak_offset_azimuth_m.unwrap();
        let off_rg = q.peak_offset_range_m.unwrap();
        assert!(
            off_az.abs() < 0.001 * cell_az,
            "{n}: azimuth peak offset {off_az:.6} m, bound 0.001 cell = {:.6} m",
            0.001 * cell_az
        );
        assert!(
            off_rg.abs() < 0.001 * cell_rg,
            "{n}: range peak offset {off_rg:.6} m, bound 0.001 cell = {:.6} m",
            0.001 * cell_rg
        );
    }
}

#[test]
fn ideal_scene_uniform_meets_theory_across_the_swath() {
    let scene = scene::load("ideal", &[]).unwrap();
    // Near, centre and far: the scene spans the swath.
    let ranges: Vec<f64> = scene
        .targets
        .iter()
        .map(|t| scene.closest_range_m(t))
        .collect();
    let span = ranges.iter().cloned().fold(f64::MIN, f64::max)
        - ranges.iter().cloned().fold(f64::MAX, f64::min);
    assert!(
        span > 0.5 * (scene.swath.far_range_m - scene.swath.near_range_m),
        "targets span only {span} m"
    );
    let result = run(&scene);
    // Theory itself agrees with MODEL.md §8's uniform row.
    let b_m = C_MPS / (2.0 * scene.radar.bandwidth_hz);
    println!(
        "theory: range IRW·B {:.5} (MODEL.md 0.886), PSLR {:.4} dB (−13.26)",
        result.theory.irw_range_m / b_m,
        result.theory.pslr_range_db
    );
    assert!(
        (result.theory.irw_range_m / b_m - 0.886).abs() < 0.0005,
        "theory range IRW·B {:.5}, MODEL.md 0.886 (± 0.0005, its rounding)",
        result.theory.irw_range_m / b_m
    );
    assert!(
        (result.theory.pslr_range_db + 13.26).abs() < 0.005,
        "theory range PSLR {:.4} dB, MODEL.md −13.26 (± 0.005, its rounding)",
        result.theory.pslr_range_db
    );
    assert_uniform_bounds(&scene, &result);
}

#[test]
fn ideal_scene_taylor_meets_theory() {
    let scene = scene::load(
        "ideal",
        &[
            "processing.range_window=taylor".into(),
            "processing.azimuth_window=taylor".into(),
        ],
    )
    .unwrap();
    let result = run(&scene);
    let theory = &result.theory;
    for m in &result.strategies[0].measurements {
        let q = &m.quality;
        let n = &q.name;
        assert_eq!(q.status, TargetStatus::Ok, "{n}: {:?}", q.reason);
        let pslr = q.pslr_range_db.unwrap();
        println!(
            "{n}: Taylor range PSLR {pslr:.3} dB (theory {:.3} dB, MODEL.md −35.2), range IRW \
             {:+.3} %, azimuth IRW {:+.3} % from theory",
            theory.pslr_range_db,
            100.0 * (q.irw_range_m.unwrap() / theory.irw_range_m - 1.0),
            100.0 * (q.irw_azimuth_m.unwrap() / theory.irw_azimuth_m - 1.0)
        );
        assert!(
            (pslr - theory.pslr_range_db).abs() <= 0.05,
            "{n}: Taylor range PSLR {pslr:.3} dB, theory {:.3} dB ± 0.05 (MODEL.md −35.2)",
            theory.pslr_range_db
        );
        let (irw_rg, irw_az) = (q.irw_range_m.unwrap(), q.irw_azimuth_m.unwrap());
        assert!(
            (irw_rg / theory.irw_range_m - 1.0).abs() < 0.001,
            "{n}: Taylor range IRW {irw_rg:.5} m, theory {:.5} m ± 0.1 %",
            theory.irw_range_m
        );
        assert!(
            (irw_az / theory.irw_azimuth_m - 1.0).abs() < 0.001,
            "{n}: Taylor azimuth IRW {irw_az:.5} m, theory {:.5} m ± 0.1 %",
            theory.irw_azimuth_m
        );
    }
}

#[test]
fn fast_echo_matches_direct_reference() {
    // Straight track, and a perturbed one, so that the ranges are not a smooth function of k.
    for set in [
        vec![],
        vec![
            "motion.cross_track=[{amplitude_m = 3.0, frequency_hz = 0.1}, {amplitude_m = 2.0, frequency_hz = 0.4}]".to_string(),
            "motion.vertical=[{amplitude_m = 0.5, frequency_hz = 0.3, phase_rad = 1.0}]".to_string(),
        ],
    ] {
        let scene = scene::load("ideal", &set).unwrap();
        let track = true_track(&scene);
        let fast = echo::synthesize(&scene, &track);
        let slow = echo::direct(&scene, &track);
        let err = relative_l2(&fast.data, &slow.data);
        println!("fast vs direct echo, {} motion terms: relative L2 error {err:.3e}", set.len());
        // Both are f32 sums of the same f64 phases: they agree to f32 rounding (3.0e-8
        // measured); 10× that leaves room for another summation order or libm.
        assert!(err < 3e-7, "fast vs direct echo: relative L2 error {err:.3e} (bound 3e-7), motion {set:?}");
        let energy: f64 = slow.data.iter().map(|z| z.norm_sqr() as f64).sum();
        assert!(energy > 0.0, "the reference echo is empty");
    }
}

/// A recycled image buffer is not zeroed before the focus writes into it
/// (`FocusWorkspace::recycle`): every sample must be written, for every frequency-domain
/// focuser, with first- or second-order MoCo or SATA. A spare full of NaN must give the same bits
/// as a fresh, zeroed buffer.
#[test]
fn a_recycled_image_buffer_is_wholly_overwritten() {
    use sarmoco::focus::range_doppler::FocusWorkspace;
    use sarmoco::scene::Focuser;
    for moco in ["second", "first", "sata"] {
        let scene = scene::load(
            "ideal",
            &[
                format!("processing.moco=\"{moco}\""),
                "motion.cross_track=[{amplitude_m = 0.5, frequency_hz = 0.2, phase_rad = 0.3}]"
                    .into(),
            ],
        )
        .unwrap();
        let (_, _, track) = pipeline::true_motion(&scene).unwrap();
        let raw = pipeline::synthesize_raw(&scene, &track);
        let mut planner = FftPlanner::new();
        let spectrum = pipeline::compress(&scene, &raw, &mut planner);
        for focuser in [
            Focuser::RangeDoppler,
            Focuser::ChirpScaling,
            Focuser::OmegaK,
        ] {
            let form = |workspace: &mut FocusWorkspace, planner: &mut FftPlanner<f32>| {
                pipeline::form_image(
                    &scene,
                    focuser,
                    &spectrum,
                    &track,
                    None,
                    &[],
                    workspace,
                    planner,
                )
                .unwrap()
                .0
            };
            let fresh = form(&mut FocusWorkspace::default(), &mut planner);
            let mut workspace = FocusWorkspace::default();
            workspace.recycle(vec![Complex32::new(f32::NAN, f32::NAN); fresh.data.len()]);
            let reused = form(&mut workspace, &mut planner);
            let differ = fresh
                .data
                .iter()
                .zip(&reused.data)
                .filter(|(a, b)| {
                    a.re.to_bits() != b.re.to_bits() || a.im.to_bits() != b.im.to_bits()
                })
                .count();
            assert_eq!(
                differ,
                0,
                "{focuser:?}, moco {moco}: {differ} of {} samples differ from a fresh buffer's",
                fresh.data.len()
            );
        }
    }
}
