//! Doppler-centroid helpers shared by `doppler_centroid.rs` and `body_steering.rs`: the
//! estimator's range-block centres, the peak of an image about a place (on its samples, and
//! refined by FFT upsampling), and what the two-way pattern predicts for processing a target
//! about zero Doppler when its spectrum is centred elsewhere.
#![allow(dead_code)]

use num_complex::Complex64;
use rustfft::FftPlanner;
use sarmoco::focus::doppler_centroid::RANGE_BLOCKS;
use sarmoco::focus::range_doppler::swath_columns;
use sarmoco::focus::{ImageGrid, Slc};
use sarmoco::scene::{C_MPS, Scene};
use std::f64::consts::PI;

/// The centre slant range of each of the estimator's range blocks.
pub fn block_centres_m(scene: &Scene) -> Vec<f64> {
    let grid = scene.data_grid();
    let (first, last) = swath_columns(
        scene,
        grid.n_rg,
        grid.fast_time_start_s,
        grid.sample_rate_hz,
    );
    let width = last + 1 - first;
    (0..RANGE_BLOCKS)
        .map(|b| {
            let (c0, c1) = (
                first + b * width / RANGE_BLOCKS,
                first + (b + 1) * width / RANGE_BLOCKS,
            );
            grid.slant_range_m(0.5 * (c0 + c1 - 1) as f64)
        })
        .collect()
}

/// The `targets=[…]` setting of one target per range block of the estimator (those of
/// `only`, or all), each 9 m short of its block's centre slant range (its range walk stays in
/// the block), on the ground at x = 700 and 800 m alternately (no quality chip holds two).
pub fn targets_per_block(scene: &Scene, only: Option<&[usize]>) -> String {
    let targets: Vec<String> = block_centres_m(scene)
        .iter()
        .enumerate()
        .filter(|(b, _)| only.is_none_or(|o| o.contains(b)))
        .map(|(b, &r)| {
            let r0 = r - 9.0;
            let y = (r0 * r0 - scene.platform.altitude_m.powi(2)).sqrt();
            let x = 700.0 + 100.0 * (b % 2) as f64;
            format!("{{name = \"b{b}\", position_m = [{x}, {y}, 0.0]}}")
        })
        .collect();
    format!("targets=[{}]", targets.join(", "))
}

/// Every range block of `e` has signal and lies within 5 Hz of `predicted_hz(range_m)` at
/// its centre range; prints each against it.
pub fn assert_blocks_within_5_hz(
    e: &sarmoco::focus::doppler_centroid::CentroidEstimate,
    predicted_hz: &dyn Fn(f64) -> f64,
) {
    for b in &e.range_blocks {
        let hz = b.hz.expect("signal in every range block");
        let f = predicted_hz(b.range_m);
        eprintln!(
            "  range block {:.1} m: {hz:.3} Hz, predicted {f:.3} Hz ({:+.3} Hz), coefficient \
             {:.3}, energy share {:.3}",
            b.range_m,
            hz - f,
            b.coefficient,
            b.energy_share
        );
        assert!(
            (hz - f).abs() < 5.0,
            "range block at {:.1} m: {hz:.3} Hz, {:+.3} Hz from the predicted {f:.3} Hz (bound \
             5 Hz)",
            b.range_m,
            hz - f
        );
    }
}

/// The row and column of the largest sample of `slc` within `x_m ± half_x_m` and
/// `[r_lo_m, r_hi_m]`.
pub fn largest_sample_at(
    slc: &Slc,
    x_m: f64,
    half_x_m: f64,
    (r_lo_m, r_hi_m): (f64, f64),
) -> (usize, usize) {
    let g = slc.grid;
    let row = |x: f64| ((x - g.azimuth_origin_m) / g.azimuth_spacing_m).round() as isize;
    let col = |r: f64| ((r - g.range_origin_m) / g.range_spacing_m).round() as isize;
    let clamp = |v: isize, n: usize| v.clamp(0, n as isize - 1) as usize;
    let (k0, k1) = (
        clamp(row(x_m - half_x_m), g.n_az),
        clamp(row(x_m + half_x_m), g.n_az),
    );
    let (j0, j1) = (clamp(col(r_lo_m), g.n_rg), clamp(col(r_hi_m), g.n_rg));
    let (mut best, mut at) = (0.0f32, (k0, j0));
    for k in k0..=k1 {
        for j in j0..=j1 {
            let a = slc.data[k * g.n_rg + j].norm();
            if a > best {
                (best, at) = (a, (k, j));
            }
        }
    }
    at
}

/// [`largest_sample_at`]'s `(|sample|, x_m, r_m)`.
pub fn largest_sample(slc: &Slc, x_m: f64, half_x_m: f64, r_m: (f64, f64)) -> (f64, f64, f64) {
    let g = slc.grid;
    let (k, j) = largest_sample_at(slc, x_m, half_x_m, r_m);
    (
        slc.data[k * g.n_rg + j].norm() as f64,
        g.azimuth_origin_m + k as f64 * g.azimuth_spacing_m,
        g.range_origin_m + j as f64 * g.range_spacing_m,
    )
}

/// The largest sample of `slc` within `half_x_m` × `[r_lo_m, r_hi_m]` of along-track `x_m`,
/// refined by 8× FFT upsampling of a 32 × 32 chip about it (MODEL.md §8) after shifting the
/// chip's azimuth spectrum by `−centre_hz` (the centre of the band the image was processed
/// about), so that its zeros go into the spectral gap: `(|peak|, x_m, r_m)`.
#[allow(clippy::needless_range_loop)] // column passes of a 2-D FFT read clearest by index
pub fn refined_peak(
    slc: &Slc,
    speed_mps: f64,
    centre_hz: f64,
    x_m: f64,
    half_x_m: f64,
    (r_lo_m, r_hi_m): (f64, f64),
) -> (f64, f64, f64) {
    let g = slc.grid;
    let at = largest_sample_at(slc, x_m, half_x_m, (r_lo_m, r_hi_m));
    let n = 32usize;
    let up = 8usize;
    let m = n * up;
    let ks = at.0.saturating_sub(n / 2).min(g.n_az - n);
    let js = at.1.saturating_sub(n / 2).min(g.n_rg - n);
    let mut planner = FftPlanner::<f64>::new();
    let (fwd, inv) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(m));
    // Rows (range) then columns (azimuth), forward; the spectrum's low frequencies are copied
    // into the corners of an m × m array (zeros in the middle: at the shifted Nyquist).
    let dt_s = g.azimuth_spacing_m / speed_mps;
    let mut chip: Vec<Vec<Complex64>> = (0..n)
        .map(|a| {
            let shift = Complex64::from_polar(1.0, -2.0 * PI * centre_hz * a as f64 * dt_s);
            let mut r: Vec<Complex64> = (0..n)
                .map(|b| {
                    let v = slc.data[(ks + a) * g.n_rg + js + b];
                    Complex64::new(v.re as f64, v.im as f64) * shift
                })
                .collect();
            fwd.process(&mut r);
            r
        })
        .collect();
    for b in 0..n {
        let mut c: Vec<Complex64> = (0..n).map(|a| chip[a][b]).collect();
        fwd.process(&mut c);
        for a in 0..n {
            chip[a][b] = c[a];
        }
    }
    let place = |i: usize| if i < n / 2 { i } else { i + m - n };
    let mut big = vec![vec![Complex64::new(0.0, 0.0); m]; m];
    for a in 0..n {
        for b in 0..n {
            big[place(a)][place(b)] = chip[a][b];
        }
    }
    for r in big.iter_mut() {
        inv.process(r);
    }
    let (mut peak, mut pos) = (0.0f64, (0usize, 0usize));
    for b in 0..m {
        let mut c: Vec<Complex64> = (0..m).map(|a| big[a][b]).collect();
        inv.process(&mut c);
        for (a, v) in c.iter().enumerate() {
            if v.norm() > peak {
                (peak, pos) = (v.norm(), (a, b));
            }
        }
    }
    let x = g.azimuth_origin_m + (ks as f64 + pos.0 as f64 / up as f64) * g.azimuth_spacing_m;
    let r = g.range_origin_m + (js as f64 + pos.1 as f64 / up as f64) * g.range_spacing_m;
    (peak / (n * n) as f64, x, r)
}

/// What the pattern predicts for processing about zero Doppler a target at `r0_m` whose
/// azimuth spectrum is the two-way pattern `G(f) = sinc²((La / 2v)(f − f_dc))`, `|u| ≤ 1`
/// (MODEL.md §3; the stationary-phase amplitude of the spectrum is `G` times a constant):
///
/// - **loss**: the coherent peak of the part of the spectrum inside the processed band
///   `|f| ≤ B_a/2`, against the whole lobe's (processed about the centroid):
///   `Σ_{|f| ≤ B_a/2} G / Σ G`;
/// - **ambiguity**: the part at `f` whose alias `f_p = f − PRF` falls inside the band, which
///   the focuser takes for Doppler `f_p`. The range-Doppler focuser's RCMC then maps its range
///   `R0 / D(f)` to `r = R0 D(f_p) / D(f)`, and its matched filter at range `r` leaves the
///   phase `(4π f0 / c)(r D(f_p) − R0 D(f))`, about `−π R0 λ PRF f_p / v²` plus a constant:
///   the image `Σ G(f) sinc(2B (r − r(f)) / c) exp(jΦ(f, r)) exp(j2π f_p x / v)`, whose peak
///   lies near `x = −PRF λ R0 / 2v` and is searched here over `r` and `x`. The SRC taken at
///   `f_p` instead of `f` (about 0.4 rad of range QPE at 550 Hz) is left out.
///
/// Returns `(loss, ambiguity level, its x offset, its range offset)` as amplitude ratios to
/// the about-the-centroid peak and metres.
pub fn zero_doppler_prediction(
    scene: &Scene,
    grid: &ImageGrid,
    f_dc_hz: f64,
    (x0_m, r0_m): (f64, f64),
) -> (f64, f64, f64, f64) {
    let v = scene.platform.speed_mps;
    let la = scene.radar.antenna_length_m;
    let lambda = scene.radar.wavelength_m();
    let f0 = scene.radar.carrier_hz;
    let prf = scene.radar.prf_hz;
    let b_hz = scene.radar.bandwidth_hz;
    let half_band = 0.5 * scene.azimuth_band_hz();
    let sinc = |x: f64| {
        if x == 0.0 {
            1.0
        } else {
            (PI * x).sin() / (PI * x)
        }
    };
    let d = |f: f64| (1.0 - (lambda * f / (2.0 * v)).powi(2)).sqrt();
    let df = 0.25;
    let lobe: Vec<(f64, f64)> = (0..)
        .map(|i| f_dc_hz - 2.0 * v / la + i as f64 * df)
        .take_while(|&f| f <= f_dc_hz + 2.0 * v / la)
        .map(|f| (f, sinc(la / (2.0 * v) * (f - f_dc_hz)).powi(2)))
        .collect();
    let full: f64 = lobe.iter().map(|&(_, g)| g).sum();
    let kept: f64 = lobe
        .iter()
        .filter(|&&(f, _)| f.abs() <= half_band)
        .map(|&(_, g)| g)
        .sum();
    let aliased: Vec<(f64, f64, f64)> = lobe
        .iter()
        .filter(|&&(f, _)| (f - prf).abs() <= half_band)
        .map(|&(f, g)| (f, f - prf, g))
        .collect();
    let r_of = |f: f64, fp: f64| r0_m * d(fp) / d(f);
    let (r_min, r_max) = aliased.iter().fold(
        (f64::INFINITY, f64::NEG_INFINITY),
        |(lo, hi), &(f, fp, _)| (lo.min(r_of(f, fp)), hi.max(r_of(f, fp))),
    );
    // On the image's own samples about the predicted place (the measurement takes the
    // largest sample: the ambiguity is spread, and its hard edges in azimuth, where the
    // processed band's edges fall, would ring in an FFT-upsampled chip).
    let x_centre = -prf * lambda * r0_m / (2.0 * v);
    let row = |x: f64| ((x - grid.azimuth_origin_m) / grid.azimuth_spacing_m).round() as i64;
    let col = |r: f64| ((r - grid.range_origin_m) / grid.range_spacing_m).round() as i64;
    let mut best = (0.0, 0.0, 0.0);
    for j in col(r_min - 2.0)..=col(r_max + 2.0) {
        let r = grid.range_origin_m + j as f64 * grid.range_spacing_m;
        let terms: Vec<(f64, Complex64)> = aliased
            .iter()
            .map(|&(f, fp, g)| {
                let phase = 4.0 * PI * f0 / C_MPS * (r * d(fp) - r0_m * d(f));
                let w = g * sinc(2.0 * b_hz * (r - r_of(f, fp)) / C_MPS);
                (fp, Complex64::from_polar(w, phase))
            })
            .collect();
        for k in row(x0_m + x_centre - 30.0)..=row(x0_m + x_centre + 30.0) {
            let x = grid.azimuth_origin_m + k as f64 * grid.azimuth_spacing_m - x0_m;
            let a: Complex64 = terms
                .iter()
                .map(|&(fp, t)| t * Complex64::from_polar(1.0, 2.0 * PI * fp * x / v))
                .sum();
            if a.norm() > best.0 {
                best = (a.norm(), x, r - r0_m);
            }
        }
    }
    (kept / full, best.0 / full, best.1, best.2)
}

/// Processed about zero Doppler (`r_zero`) against about the centroid (`r_about`, the same
/// scene otherwise; strategy `truth`, range-Doppler), every target of `about` shows the peak
/// loss and the azimuth ambiguity that [`zero_doppler_prediction`] gives for its centroid
/// `f_dc_hz(R0)`, within 0.5 dB, the ambiguity on the predicted sample.
pub fn assert_zero_doppler_loss_and_ambiguity(
    about: &Scene,
    r_about: &sarmoco::pipeline::RunResult,
    r_zero: &sarmoco::pipeline::RunResult,
    f_dc_hz: &dyn Fn(f64) -> f64,
) {
    let (img_about, img_zero) = (&r_about.strategies[0].slc, &r_zero.strategies[0].slc);
    let used_hz = r_about.strategies[0].doppler_centroid.used_hz;
    assert_eq!(r_zero.strategies[0].doppler_centroid.used_hz, 0.0);
    let v = about.platform.speed_mps;
    for t in &about.targets {
        let r0 = about.closest_range_m(t);
        let x0 = t.position_m[0];
        let (loss, amb, amb_dx, amb_dr) =
            zero_doppler_prediction(about, &img_zero.grid, f_dc_hz(r0), (x0, r0));
        let (a_about, ..) = refined_peak(img_about, v, used_hz, x0, 5.0, (r0 - 5.0, r0 + 5.0));
        let (a_main, x_main, _) = refined_peak(img_zero, v, 0.0, x0, 5.0, (r0 - 5.0, r0 + 5.0));
        let (a_amb, x_amb, r_amb) =
            largest_sample(img_zero, x0 + amb_dx, 30.0, (r0 - 5.0, r0 + amb_dr + 15.0));
        let db = |a: f64| 20.0 * a.log10();
        let (loss_db, amb_db) = (db(a_main / a_about), db(a_amb / a_about));
        eprintln!(
            "{} (R0 {r0:.1} m): about zero Doppler, peak {loss_db:+.3} dB against about the \
             estimate (pattern: {:+.3} dB, at x {:+.3} m); ambiguity {amb_db:+.3} dB (pattern: \
             {:+.3} dB) at x {:+.2} m, r {:+.2} m (pattern: {amb_dx:+.2} m, {amb_dr:+.2} m)",
            t.name,
            db(loss),
            x_main - x0,
            db(amb),
            x_amb - x0,
            r_amb - r0
        );
        assert!(
            (loss_db - db(loss)).abs() <= 0.5,
            "{}: peak loss {loss_db:+.3} dB, the pattern predicts {:+.3} dB (bound 0.5 dB)",
            t.name,
            db(loss)
        );
        assert!(
            (amb_db - db(amb)).abs() <= 0.5,
            "{}: ambiguity {amb_db:+.3} dB, the pattern predicts {:+.3} dB (bound 0.5 dB)",
            t.name,
            db(amb)
        );
        // On the predicted sample, within a resolution cell of the alias band (v / 200 Hz).
        assert!(
            (x_amb - x0 - amb_dx).abs() <= 0.75,
            "{}: ambiguity at x {:+.2} m, predicted {amb_dx:+.2} m",
            t.name,
            x_amb - x0
        );
    }
}
