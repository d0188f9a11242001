//! Time-domain backprojection (`S/bp`) against the range-Doppler algorithm (issue 4): on the
//! ideal scene the two must give the same point-target response, and on the seed scene with
//! metre-scale motion BP along the true track must give the **ideal** response, without the
//! two-step MoCo residual that lifts the RDA's azimuth sidelobes (MODEL.md §6). Its chips are
//! placed by the strategy's own range-Doppler image, never by the truth (issue 15): the last
//! two tests.
//!
//! Tolerances, a few times the agreement reached (BP's cubic interpolation error is below
//! −71 dB, see `focus::backprojection`, and the measurement resolves 0.1 % and 0.05 dB,
//! MODEL.md §8): IRW 0.5 % (measured within 0.065 %; 0.15 % with the linear interpolation
//! before issue 23); PSLR 0.5 dB (measured within 0.13 dB, 0.23 dB with linear: the uniform
//! azimuth sidelobes, where the two focusers' error floors meet); peak position 0.002 grid
//! cells (measured within 0.0003); peak phase 0.2° (measured within 0.03°). The
//! phase is compared at the upsampled peak sample, where both images carry the same
//! zero-Doppler-grid phase `4π (r_j − R0) / λ`, so only the focusers' constants can differ.

use num_complex::{Complex, Complex32};
use rustfft::FftPlanner;
use sarmoco::focus::backprojection::{
    self, ChipCentre, UPSAMPLE, interpolate_linear, upsample_pulse,
};
use sarmoco::numerics::fft::bin_frequency_hz;
use sarmoco::numerics::sinc::sinc;
use sarmoco::pipeline;
use sarmoco::quality::{self, TargetQuality, TargetStatus};
use sarmoco::scene::{self, Scene};
use std::f64::consts::PI;

mod support {
    pub mod runs;
}
use support::runs::{run, targets, wrap_deg};

/// Largest peak-relative difference of the same pixels formed in two regions: their tiles and
/// f32 roundings differ (twice the worst 6e-4 rad per pixel-pulse, `backprojection::fast`).
const TILING_BOUND: f32 = 1.2e-3;

/// Asserts the bounds for `bp` against `reference`, target by target, on a grid of
/// `cell_az_m × cell_rg_m`, and prints every difference.
fn assert_matches(
    label: &str,
    bp: &[&TargetQuality],
    reference: &[&TargetQuality],
    cell_az_m: f64,
    cell_rg_m: f64,
    pslr_floor_db: Option<f64>,
) {
    assert_eq!(bp.len(), reference.len());
    for (b, r) in bp.iter().zip(reference) {
        let n = &b.name;
        assert_eq!(b.status, TargetStatus::Ok, "{label} {n}: BP {:?}", b.reason);
        assert_eq!(
            r.status,
            TargetStatus::Ok,
            "{label} {n}: reference {:?}",
            r.reason
        );
        let irw_rg = b.irw_range_m.unwrap() / r.irw_range_m.unwrap() - 1.0;
        let irw_az = b.irw_azimuth_m.unwrap() / r.irw_azimuth_m.unwrap() - 1.0;
        let pslr_rg = b.pslr_range_db.unwrap() - r.pslr_range_db.unwrap();
        let pslr_az = b.pslr_azimuth_db.unwrap() - r.pslr_azimuth_db.unwrap();
        let pos_az = (b.peak_azimuth_m.unwrap() - r.peak_azimuth_m.unwrap()) / cell_az_m;
        let pos_rg = (b.peak_slant_range_m.unwrap() - r.peak_slant_range_m.unwrap()) / cell_rg_m;
        let phase = wrap_deg(b.peak_phase_rad.unwrap() - r.peak_phase_rad.unwrap());
        let peak = b.peak_db.unwrap() - r.peak_db.unwrap();
        eprintln!(
            "{label} {n}: BP − reference: IRW rg {:+.3} % az {:+.3} %; PSLR rg {pslr_rg:+.3} dB \
             az {pslr_az:+.3} dB (BP {:.2}, ref {:.2}); position rg {pos_rg:+.4} az {pos_az:+.4} \
             cells; phase {phase:+.2}°; peak {peak:+.3} dB",
            100.0 * irw_rg,
            100.0 * irw_az,
            b.pslr_azimuth_db.unwrap(),
            r.pslr_azimuth_db.unwrap(),
        );
        for (what, d) in [("range", irw_rg), ("azimuth", irw_az)] {
            assert!(
                d.abs() < 0.005,
                "{label} {n}: {what} IRW differs by {:+.3} % from the reference (bound 0.5 %)",
                100.0 * d
            );
        }
        for (what, d, reference) in [
            ("range", pslr_rg, r.pslr_range_db.unwrap()),
            ("azimuth", pslr_az, r.pslr_azimuth_db.unwrap()),
        ] {
            if let Some(floor) = pslr_floor_db.filter(|&f| reference < f) {
                // Sidelobes this low are at the focusers' own error floors, not the window's.
                assert!(
                    reference + d < floor,
                    "{label} {n}: {what} PSLR {:.2} dB, reference {reference:.2} dB: both \
                     should be below {floor} dB",
                    reference + d
                );
                continue;
            }
            assert!(
                d.abs() <= 0.5,
                "{label} {n}: {what} PSLR differs by {d:+.3} dB from the reference (bound 0.5 dB)"
            );
        }
        for (what, d) in [("range", pos_rg), ("azimuth", pos_az)] {
            assert!(
                d.abs() <= 0.002,
                "{label} {n}: {what} peak position differs by {d:+.5} cells (bound 0.002)"
            );
        }
        assert!(
            phase.abs() <= 0.2,
            "{label} {n}: peak phase differs by {phase:+.3}° from the reference (bound 0.2°)"
        );
        // Same σ, same peak: BP's scale sqrt(K_a)/PRF is the RDA's stationary-phase gain.
        assert!(
            peak.abs() <= 0.2,
            "{label} {n}: peak level differs by {peak:+.3} dB from the reference (bound 0.2 dB)"
        );
    }
}

#[test]
fn ideal_scene_bp_matches_the_range_doppler_image() {
    let scene = scene::load("ideal", &[]).unwrap();
    let result = run(&scene, &["truth", "truth/bp"]);
    let grid = result.strategies[0].slc.grid;
    assert_eq!(
        grid, result.strategies[1].slc.grid,
        "BP must use the RDA's zero-Doppler grid"
    );
    assert_matches(
        "ideal",
        &targets(&result, "truth/bp"),
        &targets(&result, "truth"),
        grid.azimuth_spacing_m,
        grid.range_spacing_m,
        None,
    );
}

/// With a Taylor window in azimuth, BP weights each pulse by `W_a(f/B_a)` at its Doppler
/// `f = 2v sin φ / λ`, which must reproduce the RDA's weighting in Doppler. Taylor times the
/// two-way pattern puts the azimuth sidelobes near −62 dB, at the focusers' error floors (near
/// target, RDA −62.26 dB; BP −62.23 dB, −60.3 dB with the linear reads before issue 23); below
/// −55 dB the PSLR is only required to stay below −55 dB in both images.
#[test]
fn ideal_scene_bp_matches_the_range_doppler_image_with_taylor_windows() {
    let scene = scene::load(
        "ideal",
        &[
            "processing.range_window=taylor".into(),
            "processing.azimuth_window=taylor".into(),
        ],
    )
    .unwrap();
    let result = run(&scene, &["truth", "truth/bp"]);
    let grid = result.strategies[0].slc.grid;
    assert_matches(
        "ideal, Taylor",
        &targets(&result, "truth/bp"),
        &targets(&result, "truth"),
        grid.azimuth_spacing_m,
        grid.range_spacing_m,
        Some(-55.0),
    );
    eprintln!(
        "ideal, Taylor: theory azimuth PSLR {:.2} dB",
        result.theory.pslr_azimuth_db
    );
}

/// On the seed scene, BP along the true track focuses the moving data to the response the RDA
/// gives the same scene without motion; the RDA's own `truth` image keeps the two-step residual.
#[test]
fn paper_scene_bp_along_the_true_track_gives_the_ideal_response() {
    let moving = scene::load("paper", &[]).unwrap();
    // The peak phases are compared on the same range grid, so the still scene keeps the
    // moving one's raw window (swath ± the 5 m motion bound): one zero-frequency term of
    // 5 sin(0) = 0 m gives no motion but the same bound.
    let still = scene::load(
        "paper",
        &["motion.cross_track=[{amplitude_m = 5.0, frequency_hz = 0.0, phase_rad = 0.0}]".into()],
    )
    .unwrap();
    assert_eq!(moving.data_grid(), still.data_grid());
    let a = run(&moving, &["truth", "truth/bp"]);
    let b = run(&still, &["truth"]);
    let grid = b.strategies[0].slc.grid;
    let bp = targets(&a, "truth/bp");
    assert_matches(
        "paper",
        &bp,
        &targets(&b, "truth"),
        grid.azimuth_spacing_m,
        grid.range_spacing_m,
        None,
    );
    let theory = a.theory.pslr_azimuth_db;
    for (q, rda) in bp.iter().zip(targets(&a, "truth")) {
        eprintln!(
            "paper {}: azimuth PSLR with motion: BP {:.2} dB, RDA two-step {:.2} dB, theory \
             {theory:.2} dB — BP has no two-step MoCo residual",
            q.name,
            q.pslr_azimuth_db.unwrap(),
            rda.pslr_azimuth_db.unwrap_or(f64::NAN),
        );
        let p = q.pslr_azimuth_db.unwrap();
        // Measured within 0.09 dB.
        assert!(
            (p - theory).abs() <= 0.25,
            "paper {}: BP azimuth PSLR {p:.2} dB, theory {theory:.2} dB (bound 0.25 dB)",
            q.name
        );
    }
}

/// A band-limited pulse: the spectrum `X(f) = rect(f/B) exp(−j2πf τd)` on `n` bins, and its
/// exact continuous value at fractional sample `x` (the band-limited continuation of the
/// inverse DFT, bins below `n/2` positive, the rest negative, as the upsampling places them).
fn pulse(
    n: usize,
    fs: f64,
    b: f64,
    delay_samples: f64,
) -> (Vec<Complex32>, impl Fn(f64) -> Complex<f64>) {
    let freqs: Vec<f64> = (0..n).map(|k| bin_frequency_hz(k, n, fs) / fs).collect();
    let spectrum: Vec<Complex<f64>> = freqs
        .iter()
        .map(|&f| {
            if (f * fs).abs() <= 0.5 * b {
                Complex::from_polar(1.0, -2.0 * PI * f * delay_samples)
            } else {
                Complex::new(0.0, 0.0)
            }
        })
        .collect();
    let row = spectrum
        .iter()
        .map(|z| Complex32::new(z.re as f32, z.im as f32))
        .collect();
    let exact = move |x: f64| {
        spectrum
            .iter()
            .zip(&freqs)
            .map(|(z, &f)| z * Complex::from_polar(1.0, 2.0 * PI * f * x))
            .sum::<Complex<f64>>()
            / n as f64
    };
    (row, exact)
}

/// Linear interpolation on the 8× data: a tone at the band edge `ν = B / (2 · 8 fs)` cycles
/// per upsampled sample has the worst error `(πν)²/2` (−37.5 dB at 150 MHz in 180 MHz), and
/// a compressed pulse's error relative to its peak stays below that; its RMS over the main
/// lobe is below −45 dB. Every 8th upsampled sample is the original fast-time sample.
#[test]
fn linear_interpolation_on_8x_data_meets_its_error_bound() {
    let (n, fs, b) = (360usize, 180e6, 150e6);
    let nu = b / (2.0 * UPSAMPLE as f64 * fs);
    let bound = (PI * nu).powi(2) / 2.0;
    let mut planner = FftPlanner::new();

    // The band-edge tone, as a single bin just inside B/2.
    let k_edge = ((0.5 * b / fs) * n as f64).floor() as usize;
    let mut tone = vec![Complex32::new(0.0, 0.0); n];
    tone[k_edge] = Complex32::new(n as f32, 0.0);
    let up = upsample_pulse(&tone, UPSAMPLE, &mut planner);
    let nu_tone = k_edge as f64 / (n * UPSAMPLE) as f64;
    let mut worst_tone = 0.0f64;
    for i in 0..400 {
        let pos = 100.0 + i as f64 * 0.137;
        let want = Complex::from_polar(1.0, 2.0 * PI * nu_tone * pos);
        let got = interpolate_linear(&up, pos);
        worst_tone = worst_tone.max((Complex::new(got.re as f64, got.im as f64) - want).norm());
    }
    let tone_theory = (PI * nu_tone).powi(2) / 2.0;
    eprintln!(
        "band-edge tone: worst linear-interpolation error {:.2} dB, theory (πν)²/2 = {:.2} dB",
        20.0 * worst_tone.log10(),
        20.0 * tone_theory.log10()
    );
    // Measured 0.2 % below theory: the 400 positions sample the worst one closely.
    assert!(
        (worst_tone / tone_theory - 1.0).abs() < 0.01,
        "band-edge tone: worst error {worst_tone:.4e}, theory {tone_theory:.4e} (±1 %)"
    );

    // A compressed pulse at a fractional delay.
    let delay = 170.3;
    let (row, exact) = pulse(n, fs, b, delay);
    let up = upsample_pulse(&row, UPSAMPLE, &mut planner);
    let peak = exact(delay).norm();
    let mut fast = row.clone();
    planner.plan_fft_inverse(n).process(&mut fast);
    for i in [0, 100, 170, 359] {
        let want = fast[i] / n as f32;
        assert!(
            (up[UPSAMPLE * i] - want).norm() < 1e-5 * peak as f32,
            "upsampled sample {} is {}, the fast-time sample {i} is {want}",
            UPSAMPLE * i,
            up[UPSAMPLE * i]
        );
    }
    let (mut worst, mut sum2, mut count) = (0.0f64, 0.0f64, 0usize);
    for i in 0..1000 {
        let x = delay - 5.0 + i as f64 * 0.01;
        let got = interpolate_linear(&up, x * UPSAMPLE as f64);
        let err = (Complex::new(got.re as f64, got.im as f64) - exact(x)).norm() / peak;
        worst = worst.max(err);
        if (x - delay).abs() <= fs / b {
            sum2 += err * err;
            count += 1;
        }
    }
    let rms = (sum2 / count as f64).sqrt();
    eprintln!(
        "compressed pulse: worst error {:.2} dB, main-lobe RMS {:.2} dB of the peak (bound {:.2} dB)",
        20.0 * worst.log10(),
        20.0 * rms.log10(),
        20.0 * bound.log10()
    );
    assert!(
        worst <= bound,
        "compressed pulse: worst error {:.2} dB of the peak, bound (πν)²/2 = {:.2} dB",
        20.0 * worst.log10(),
        20.0 * bound.log10()
    );
    assert!(
        rms < 10f64.powf(-45.0 / 20.0),
        "compressed pulse: main-lobe RMS error {:.2} dB of the peak, bound −45 dB",
        20.0 * rms.log10()
    );
}

#[test]
fn bp_region_keys_are_validated() {
    for (set, key) in [
        ("processing.bp_region=everything", "processing.bp_region"),
        (
            "processing.bp_chip_azimuth_m=0",
            "processing.bp_chip_azimuth_m",
        ),
        (
            "processing.bp_chip_range_m=-5",
            "processing.bp_chip_range_m",
        ),
    ] {
        let err = scene::load("ideal", &[set.to_string()]).unwrap_err();
        assert_eq!(err.key, key, "{set}: error {err}");
    }
    let full = scene::load("ideal", &["processing.bp_region=full".into()]).unwrap();
    assert_eq!(full.processing.bp_region, scene::BpRegion::Full);
}

/// `bp_region = "full"` forms every pixel, block by block, and agrees with `chips` where the
/// chips are: a narrow swath and a short flight keep the full grid small (6000 × 38 pixels, in
/// two row blocks of 4096, the chip across their boundary at 1024 m; too narrow for a
/// 64-sample quality chip, so only the pixels are compared).
#[test]
fn full_region_agrees_with_the_chips() {
    let set = |region: &str| -> Vec<String> {
        [
            "platform.duration_s=10",
            "swath.near_range_m=9985",
            "swath.far_range_m=10015",
            "targets=[{name = \"c\", position_m = [1024.0, 8660.254, 0.0]}]",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([format!("processing.bp_region={region}")])
        .collect()
    };
    let chips = run(&scene::load("ideal", &set("chips")).unwrap(), &["truth/bp"]);
    let full = run(&scene::load("ideal", &set("full")).unwrap(), &["truth/bp"]);
    let (a, b) = (&chips.strategies[0].slc, &full.strategies[0].slc);
    assert_eq!(a.grid, b.grid);
    let peak = a.data.iter().map(|z| z.norm()).fold(0.0f32, f32::max);
    let (mut worst, mut outside) = (0.0f32, 0usize);
    for (x, y) in a.data.iter().zip(&b.data) {
        if x.norm() > 0.0 {
            worst = worst.max((x - y).norm());
        } else if y.norm() > 1e-6 * peak {
            outside += 1;
        }
    }
    eprintln!(
        "full vs chips: largest difference {:.2e} of the peak inside the chip; {outside} pixels \
         formed outside it",
        worst / peak
    );
    // The fast path's tiles differ between the two layouts, and with them its f32 rounding:
    // at most 6e-4 rad of phase per pixel-pulse (`focus::backprojection::fast`) in each, so
    // 1.2e-3 of the peak between them (measured 1.8e-6).
    assert!(
        worst <= TILING_BOUND * peak,
        "full and chips differ by {:.2e} of the peak inside the chip (bound {TILING_BOUND:.1e})",
        worst / peak
    );
    assert!(
        outside > 0,
        "the full region formed no pixel outside the chip"
    );
}

/// `backprojection::focus` forms pixels only about the chip centres it is handed, and reads
/// nothing else about where targets are: centres moved by +30 m in azimuth (120 rows) and by
/// +12 range columns (10.0 m) move the formed region by exactly as much, while the scene's
/// target stays where it was; where the two regions overlap, their pixels agree to the fast
/// path's rounding.
#[test]
fn bp_forms_pixels_only_about_the_centres_it_is_given() {
    let scene = scene::load(
        "ideal",
        &[
            "platform.duration_s=4".into(),
            "targets=[{name = \"c\", position_m = [300.0, 8660.254, 0.0]}]".into(),
        ],
    )
    .unwrap();
    let (_, _, track) = pipeline::true_motion(&scene).unwrap();
    let raw = pipeline::synthesize_raw(&scene, &track);
    let mut planner = FftPlanner::new();
    let spectrum = pipeline::compress(&scene, &raw, &mut planner);
    drop(raw);
    let grid = backprojection::output_grid(&spectrum, &scene);
    let target = &pipeline::expected_targets(&scene)[0];
    // On a grid point, so that a move by whole samples is one.
    let k = ((target.azimuth_m - grid.azimuth_origin_m) / grid.azimuth_spacing_m).round();
    let j = ((target.slant_range_m - grid.range_origin_m) / grid.range_spacing_m).round();
    let at = |dk: f64, dj: f64| ChipCentre {
        azimuth_m: grid.azimuth_origin_m + (k + dk) * grid.azimuth_spacing_m,
        slant_range_m: grid.range_origin_m + (j + dj) * grid.range_spacing_m,
    };
    let (move_rows, move_cols) = ((30.0 / grid.azimuth_spacing_m).round() as usize, 12usize);
    let centres = [[at(0.0, 0.0)], [at(move_rows as f64, move_cols as f64)]];

    let mut formed = Vec::new();
    for c in &centres {
        let slc = backprojection::focus(&spectrum, &scene, &track.position_m, c, &mut planner)
            .expect("backprojection runs");
        assert_eq!(slc.grid, grid, "focus must use its output grid");
        let region = backprojection::regions(&scene, &grid, c)
            .pop()
            .expect("the chip lies on the grid");
        // The bounding box of the formed (non-zero) pixels, and how many there are.
        let formed_at: Vec<(usize, usize)> = (0..slc.data.len())
            .filter(|&i| slc.data[i].norm() > 0.0)
            .map(|i| (i / grid.n_rg, i % grid.n_rg))
            .collect();
        let count = formed_at.len();
        let span = |v: &mut dyn Iterator<Item = usize>| {
            v.fold(None, |acc: Option<(usize, usize)>, x| {
                Some(acc.map_or((x, x), |(lo, hi)| (lo.min(x), hi.max(x))))
            })
            .map_or(0..0, |(lo, hi)| lo..hi + 1)
        };
        let rows = span(&mut formed_at.iter().map(|p| p.0));
        let cols = span(&mut formed_at.iter().map(|p| p.1));
        eprintln!(
            "centre ({:.2} m, {:.2} m): formed rows {rows:?} columns {cols:?} ({count} pixels), \
             region rows {:?} columns {:?}",
            c[0].azimuth_m, c[0].slant_range_m, region.rows, region.cols
        );
        assert_eq!(
            (rows.clone(), cols.clone()),
            (region.rows.clone(), region.cols.clone()),
            "the formed pixels span rows {rows:?} columns {cols:?}, the chip about the centre is \
             rows {:?} columns {:?}",
            region.rows,
            region.cols
        );
        assert_eq!(
            count,
            rows.len() * cols.len(),
            "{count} pixels formed in a {} × {} chip",
            rows.len(),
            cols.len()
        );
        formed.push((slc, region));
    }
    let ((a, ra), (b, rb)) = (&formed[0], &formed[1]);
    let moved = (
        rb.rows.start as isize - ra.rows.start as isize,
        rb.cols.start as isize - ra.cols.start as isize,
    );
    eprintln!(
        "centres moved by {move_rows} rows ({:.2} m) and {move_cols} columns ({:.2} m): region \
         moved by {} rows and {} columns",
        move_rows as f64 * grid.azimuth_spacing_m,
        move_cols as f64 * grid.range_spacing_m,
        moved.0,
        moved.1
    );
    assert_eq!(
        moved,
        (move_rows as isize, move_cols as isize),
        "the region moved by {moved:?} (rows, columns), its centre by ({move_rows}, {move_cols})"
    );
    assert_eq!(
        (ra.rows.len(), ra.cols.len()),
        (rb.rows.len(), rb.cols.len())
    );
    let peak = a.data.iter().map(|z| z.norm()).fold(0.0f32, f32::max);
    let mut worst = 0.0f32;
    for r in rb.rows.start..ra.rows.end {
        for q in rb.cols.start..ra.cols.end {
            let i = r * grid.n_rg + q;
            worst = worst.max((a.data[i] - b.data[i]).norm());
        }
    }
    eprintln!(
        "overlap: largest difference {:.2e} of the peak",
        worst / peak
    );
    // Different tiles, different f32 rounding (see `full_region_agrees_with_the_chips`;
    // measured 3.9e-5).
    assert!(
        worst <= TILING_BOUND * peak,
        "the two chips differ by {:.2e} of the peak where they overlap (bound \
         {TILING_BOUND:.1e})",
        worst / peak
    );
}

/// The image shift that a linear range error predicts (MODEL.md §9) for target `i` focused
/// along `estimate`: the estimate's range error to the target, `e(t) = |P̂(t) − T| − |P(t) − T|`,
/// fitted by a line `a + s (t − t_T)` over the pulses whose main lobe sees it, weighted by the
/// two-way pattern the data carry (to first order the weighted fit is the linear phase that
/// maximises the peak). Backprojection puts the peak where the range history along `P̂`
/// matches the target's along `P`: `δx = R0 s / v` in azimuth and `−a − δx² / (2 R0)` in slant
/// range. The range-Doppler image moves the same way but for the part of `s` that the
/// estimate's along-track error `e_x` makes (`e_x v / R0`, shifting BP by `e_x`): its MoCo
/// corrects only the line of sight. Returns (azimuth m, slant range m).
fn predicted_shift_m(
    scene: &Scene,
    i: usize,
    estimate: &[[f64; 3]],
    truth: &[[f64; 3]],
) -> (f64, f64) {
    let target_m = &scene.targets[i].position_m;
    let r0 = scene.closest_range_m(&scene.targets[i]);
    let v = scene.platform.speed_mps;
    let prf = scene.radar.prf_hz;
    let la_per_lambda = scene.radar.antenna_length_m / scene.radar.wavelength_m();
    let dist = |p: &[f64; 3]| {
        (0..3)
            .map(|a| (p[a] - target_m[a]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    // Weighted sums of 1, τ, e, τ² and τ e, τ = t − t_T.
    let t_target_s = target_m[0] / v;
    let (mut sw, mut st, mut se, mut stt, mut ste) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (p, (est, tru)) in estimate.iter().zip(truth).enumerate() {
        let u = la_per_lambda * (target_m[0] - tru[0]) / dist(tru);
        if u.abs() > 1.0 {
            continue;
        }
        let w = sinc(u).powi(2);
        let tau_s = p as f64 / prf - t_target_s;
        let e_m = dist(est) - dist(tru);
        sw += w;
        st += w * tau_s;
        se += w * e_m;
        stt += w * tau_s * tau_s;
        ste += w * tau_s * e_m;
    }
    let slope_mps = (ste - st * se / sw) / (stt - st * st / sw);
    let at_target_m = (se - slope_mps * st) / sw;
    let shift_az_m = r0 * slope_mps / v;
    (
        shift_az_m,
        -at_target_m - shift_az_m * shift_az_m / (2.0 * r0),
    )
}

/// Issue 15, no truth in the focusers: on the paper scene the IMU's velocity drift moves the
/// late targets by tens of metres in azimuth (`R0 δv / v`, MODEL.md §9). `imu/bp` places its
/// chips where its own range-Doppler image along the IMU track shows each target, so it
/// measures every target that `imu` measures, and the scorer's chip about each BP peak lies
/// wholly in formed pixels. The two focusers' peak offsets are printed side by side.
///
/// Both focusers match the data's range history with the one along the estimated track, so
/// both move the peak as [`predicted_shift_m`] says, and they differ only where their geometry
/// does: backprojection follows the estimate's along-track error `e_x` (each pixel's range is
/// exact along `P̂`), which the range-Doppler MoCo leaves alone (it corrects only the line of
/// sight, `moco`). Bounds, from the agreement measured on seed 1 with room for the focusers'
/// sub-cell error floors (0.05 cells, the first test here): where both images are `ok`, BP −
/// RDA equals `e_x` within 0.025 m (0.1 azimuth cell; measured 0.005 m) and both offsets
/// equal the prediction within 0.25 m in azimuth (half the 0.5 m IRW; measured 0.16 m) and
/// 0.03 m in range (measured 0.021 m); for every target measured in both, BP − RDA is within
/// 0.2 m in azimuth (measured 0.10 m: a defocused main lobe's brightest point moves with the
/// focusers' different residual phase) and 0.05 m in range (measured 0.020 m).
#[test]
fn imu_bp_measures_every_target_the_range_doppler_image_measures() {
    let scene = scene::load("paper", &[]).unwrap();
    let result = run(&scene, &["imu", "imu/bp"]);
    let (rda, bp) = (targets(&result, "imu"), targets(&result, "imu/bp"));
    let bp_slc = &result.strategies[1].slc;
    let config = pipeline::quality_config(&scene);
    let (_, _, truth) = pipeline::true_motion(&scene).unwrap();
    let estimate = &result.strategies[0].estimate.track.position_m;
    let fmt = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:+.3}"));
    let diff = |a: Option<f64>, b: Option<f64>| a.zip(b).map(|(a, b)| b - a);
    let status = |q: &TargetQuality| format!("{:?}", q.status).to_lowercase();
    eprintln!(
        "| target | status RDA / BP | azimuth offset RDA | BP | BP − RDA | e_x | predicted | \
         range offset RDA | BP | BP − RDA | predicted |"
    );
    eprintln!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (i, (r, b)) in rda.iter().zip(&bp).enumerate() {
        let n = &r.name;
        let (az_m, rg_m) = predicted_shift_m(&scene, i, estimate, &truth.position_m);
        // The estimate's along-track error when the target is at zero Doppler.
        let p = (scene.targets[i].position_m[0] / scene.platform.speed_mps * scene.radar.prf_hz)
            .round() as usize;
        let e_x = estimate[p][0] - truth.position_m[p][0];
        let (d_az, d_rg) = (
            diff(r.peak_offset_azimuth_m, b.peak_offset_azimuth_m),
            diff(r.peak_offset_range_m, b.peak_offset_range_m),
        );
        eprintln!(
            "| {n} | {} / {} | {} | {} | {} | {e_x:+.3} | {az_m:+.3} | {} | {} | {} | {rg_m:+.3} |",
            status(r),
            status(b),
            fmt(r.peak_offset_azimuth_m),
            fmt(b.peak_offset_azimuth_m),
            fmt(d_az),
            fmt(r.peak_offset_range_m),
            fmt(b.peak_offset_range_m),
            fmt(d_rg),
        );
        if r.status == TargetStatus::Unmeasurable {
            continue;
        }
        assert_ne!(
            b.status,
            TargetStatus::Unmeasurable,
            "{n}: imu measures it ({:?}), imu/bp does not: {:?}",
            r.status,
            b.reason
        );
        // The scorer's chip about the BP peak it finds must hold no unformed (zero) pixel.
        let (k, j) = quality::find_peak(&bp_slc.data, &bp_slc.grid, &result.expected, i, &config)
            .unwrap_or_else(|e| panic!("{n}: no BP peak: {e}"));
        let g = &bp_slc.grid;
        let side = config.chip_size;
        let k0 = k.saturating_sub(side / 2).min(g.n_az - side);
        let j0 = j.saturating_sub(side / 2).min(g.n_rg - side);
        let unformed = (k0..k0 + side)
            .flat_map(|q| (j0..j0 + side).map(move |c| q * g.n_rg + c))
            .filter(|&c| bp_slc.data[c].norm() == 0.0)
            .count();
        assert_eq!(
            unformed, 0,
            "{n}: the scorer's {side}×{side} chip about the BP peak (row {k}, column {j}) holds \
             {unformed} unformed pixels"
        );
        let (d_az, d_rg) = (d_az.unwrap(), d_rg.unwrap());
        assert!(
            d_az.abs() <= 0.2 && d_rg.abs() <= 0.05,
            "{n}: BP − RDA peak offset {d_az:+.3} m in azimuth (bound 0.2 m), {d_rg:+.3} m in \
             range (bound 0.05 m)"
        );
        if r.status != TargetStatus::Ok || b.status != TargetStatus::Ok {
            continue;
        }
        assert!(
            (d_az - e_x).abs() <= 0.025,
            "{n}: BP − RDA azimuth offset {d_az:+.3} m, the estimate's along-track error \
             {e_x:+.3} m (bound 0.025 m)"
        );
        for (what, q) in [("RDA", r), ("BP", b)] {
            let (az, rg) = (
                q.peak_offset_azimuth_m.unwrap(),
                q.peak_offset_range_m.unwrap(),
            );
            assert!(
                (az - az_m).abs() <= 0.25 && (rg - rg_m).abs() <= 0.03,
                "{n}: {what} peak offset {az:+.3} m azimuth, {rg:+.3} m range; the linear range \
                 error predicts {az_m:+.3} m (bound 0.25 m) and {rg_m:+.3} m (bound 0.03 m)"
            );
        }
    }
    for (stage, s) in &result.timings_s {
        eprintln!("timings_s {stage}: {s:.3}");
    }
}
