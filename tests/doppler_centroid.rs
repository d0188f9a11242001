//! Doppler-centroid estimation from the data (issue 19, `focus::doppler_centroid`) and
//! `processing.doppler_centroid`.
//!
//! - The ACCC fast path against the slow power-spectrum centroid (Wiener–Khinchin identity).
//! - On an analytic signal (a sinc²-pattern Doppler spectrum, circular Gaussian, with white
//!   noise) the estimate is unbiased and scatters as the second-order statistics of the lag-one
//!   sum predict (computed here from the spectrum).
//! - A pure tone through `estimate`'s layout, and an empty swath: an error naming the key.
//! - Acceptance, on the `ideal` geometry at a 2° mounting squint (a body-fixed antenna yawed
//!   2° has another, range-dependent centroid: `body_steering.rs`): every range block within
//!   5 Hz of `2 v sin 2° / λ`;
//!   processed about the estimate, every target at theory; processed about zero Doppler, the
//!   peak loss and the azimuth ambiguity that the pattern predicts.
//!
//! Every test prints what it measured.

use num_complex::{Complex32, Complex64};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rustfft::FftPlanner;
use sarmoco::focus::doppler_centroid::{
    AZIMUTH_BLOCK_PULSES, estimate, lag_one, power_spectrum_centroid_reference,
};
use sarmoco::focus::range_compression::RangeSpectrum;
use sarmoco::scene::{self, Scene};
use std::f64::consts::PI;

mod support {
    pub mod centroid;
    pub mod runs;
}
use support::centroid::{
    assert_blocks_within_5_hz, assert_zero_doppler_loss_and_ambiguity, targets_per_block,
};
use support::runs::{assert_deviations_within, focused_deviations, run, targets};

fn gaussian(rng: &mut ChaCha8Rng, power: f64) -> Complex64 {
    let (re, im): (f64, f64) = (StandardNormal.sample(rng), StandardNormal.sample(rng));
    Complex64::new(re, im) * (0.5 * power).sqrt()
}

#[test]
fn accc_matches_the_power_spectrum_centroid_reference() {
    let mut rng = ChaCha8Rng::seed_from_u64(19);
    let (n_pulses, n_rg) = (48, 7);
    let rows: Vec<Complex32> = (0..n_pulses * n_rg)
        .map(|i| {
            // A tone at 0.13 PRF under noise, so the sum has a definite phase.
            let k = (i / n_rg) as f64;
            let z = Complex64::from_polar(1.0, 2.0 * PI * 0.13 * k) + gaussian(&mut rng, 0.5);
            Complex32::new(z.re as f32, z.im as f32)
        })
        .collect();
    let fast = lag_one(&rows, n_rg, 1..6);
    let slow = power_spectrum_centroid_reference(&rows, n_rg, 1..6);
    let rel = (fast.lag_one - slow.lag_one).norm() / slow.lag_one.norm();
    let df_hz = fast.fractional_hz(600.0).unwrap() - slow.fractional_hz(600.0).unwrap();
    eprintln!(
        "ACCC {:.6} Hz, power-spectrum centroid {:.6} Hz (PRF 600): lag-one sums differ by \
         {rel:.2e} relative, {df_hz:+.2e} Hz",
        fast.fractional_hz(600.0).unwrap(),
        slow.fractional_hz(600.0).unwrap()
    );
    assert!(rel < 1e-9, "lag-one sums differ by {rel:.3e} relative");
    assert!((fast.energy - slow.energy).abs() <= 1e-12 * slow.energy);
}

/// The analytic case: `n_lines` independent azimuth lines of `n` pulses, each a circular
/// Gaussian process with the two-way pattern's Doppler spectrum `sinc²(u)`, `u = (f − f_c) La
/// / 2v`, `|u| ≤ 1` (MODEL.md §3), plus white noise at SNR 0 dB (noise power = signal power).
/// The prediction is the linearised phase variance of the lag-one sum: with `x_k = s(k+1)
/// s*(k)` of a circular Gaussian process, `cov(x_a, x_b) = |R(a−b)|²` and the pseudo-covariance
/// `R(a−b+1) R(b−a+1)` (Isserlis), so `var φ = [Σ|R|² − Re(e^{−2jφ} Σ R R)] / (2 |Σ E x|²)`,
/// with `R` the inverse DFT of the spectrum plus the noise. Over 1000 trials the estimate's
/// mean is within 4 standard errors of `f_c`, and its scatter is the predicted one within
/// ±10 % (the sampling scatter of a standard deviation over 1000 trials is 2.2 %; 3000 trials
/// gave a ratio of 1.007).
#[test]
fn accc_is_unbiased_with_the_predicted_scatter_on_an_analytic_signal() {
    let (prf_hz, n, n_lines, trials) = (600.0, 256usize, 16usize, 1000usize);
    let half_band_hz = 250.0; // 2v/La at 150 m/s and 1.2 m.
    let centre_bin = 59usize;
    let fc_hz = prf_hz * centre_bin as f64 / n as f64;
    // The power spectrum on the circle of n bins, symmetric about bin 59.
    let power: Vec<f64> = (0..n)
        .map(|b| {
            let d = ((b + n - centre_bin) % n) as f64;
            let d = if d > n as f64 / 2.0 { d - n as f64 } else { d };
            let u = d * prf_hz / n as f64 / half_band_hz;
            if u.abs() > 1.0 {
                0.0
            } else if u == 0.0 {
                1.0
            } else {
                ((PI * u).sin() / (PI * u)).powi(2)
            }
        })
        .collect();
    let signal_power: f64 = power.iter().sum();
    let noise_power = signal_power;
    // R(d) = Σ_b P_b exp(j2π b d / n) + σ² δ(d), circular.
    let r = |d: i64| -> Complex64 {
        let d = d.rem_euclid(n as i64) as f64;
        let s: Complex64 = power
            .iter()
            .enumerate()
            .map(|(b, &p)| p * Complex64::from_polar(1.0, 2.0 * PI * b as f64 * d / n as f64))
            .sum();
        if d == 0.0 { s + noise_power } else { s }
    };
    let r1 = r(1);
    let phi = r1.arg();
    let pairs = n - 1;
    let (mut cov, mut pseudo) = (0.0, Complex64::new(0.0, 0.0));
    for a in 0..pairs as i64 {
        for b in 0..pairs as i64 {
            cov += r(a - b).norm_sqr();
            pseudo += r(a - b + 1) * r(b - a + 1);
        }
    }
    let mu2 = (n_lines * pairs) as f64 * (n_lines * pairs) as f64 * r1.norm_sqr();
    let var_phi =
        n_lines as f64 * (cov - (pseudo * Complex64::from_polar(1.0, -2.0 * phi)).re) / (2.0 * mu2);
    let sigma_hz = prf_hz / (2.0 * PI) * var_phi.sqrt();

    let mut rng = ChaCha8Rng::seed_from_u64(1989);
    let mut planner = FftPlanner::<f64>::new();
    let ifft = planner.plan_fft_inverse(n);
    let estimates: Vec<f64> = (0..trials)
        .map(|_| {
            let mut rows = vec![Complex32::new(0.0, 0.0); n * n_lines];
            for line in 0..n_lines {
                let mut s: Vec<Complex64> = power.iter().map(|&p| gaussian(&mut rng, p)).collect();
                ifft.process(&mut s);
                for k in 0..n {
                    let z = s[k] + gaussian(&mut rng, noise_power);
                    rows[k * n_lines + line] = Complex32::new(z.re as f32, z.im as f32);
                }
            }
            lag_one(&rows, n_lines, 0..n_lines)
                .fractional_hz(prf_hz)
                .unwrap()
        })
        .collect();
    let mean = estimates.iter().sum::<f64>() / trials as f64;
    let std =
        (estimates.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / (trials - 1) as f64).sqrt();
    let standard_error = sigma_hz / (trials as f64).sqrt();
    eprintln!(
        "analytic: true centroid {fc_hz:.3} Hz; mean estimate {mean:.3} Hz ({:+.3} Hz, {:.2} \
         standard errors); scatter {std:.3} Hz against {sigma_hz:.3} Hz predicted (ratio \
         {:.3}); {n_lines} lines × {n} pulses, SNR 0 dB, {trials} trials",
        mean - fc_hz,
        (mean - fc_hz) / standard_error,
        std / sigma_hz
    );
    assert!(
        (mean - fc_hz).abs() < 4.0 * standard_error,
        "bias {:+.3} Hz, beyond 4 standard errors ({:.3} Hz)",
        mean - fc_hz,
        4.0 * standard_error
    );
    assert!(
        (0.9..1.1).contains(&(std / sigma_hz)),
        "scatter {std:.3} Hz against {sigma_hz:.3} Hz predicted"
    );
}

/// `estimate` reads the range spectra's `[f_τ][t]` layout: a pure azimuth tone at 100 Hz,
/// with a quadratic phase across range frequency (so that every range column holds some of
/// it), is 100 Hz in every block, with correlation coefficient 1; an all-zero record has no
/// estimate, and says which key to set.
#[test]
fn a_tone_is_its_frequency_and_silence_is_an_error() {
    let scene = scene::load("ideal", &[]).unwrap();
    let grid = scene.data_grid();
    let (n_az, n_rg) = (grid.n_az, grid.n_rg);
    let tone_hz = 100.0;
    let row: Vec<Complex32> = (0..n_az)
        .map(|k| {
            let z = Complex64::from_polar(1.0, 2.0 * PI * tone_hz * k as f64 / grid.prf_hz);
            Complex32::new(z.re as f32, z.im as f32)
        })
        .collect();
    let mut spectrum = RangeSpectrum {
        grid,
        data: (0..n_rg)
            .flat_map(|j| {
                let spread = Complex32::from_polar(1.0, 0.7 * (j * j) as f32 / n_rg as f32);
                row.iter().map(move |&v| v * spread)
            })
            .collect(),
        in_band: vec![true; n_rg],
    };
    let mut planner = FftPlanner::new();
    let e = estimate(&spectrum, &scene, None, &mut planner).unwrap();
    eprintln!(
        "tone at {tone_hz} Hz: estimate {:.6} Hz, coefficient {:.6}, {} range × {} azimuth \
         blocks ({AZIMUTH_BLOCK_PULSES} pairs each)",
        e.doppler_centroid_hz,
        e.coefficient,
        e.range_blocks.len(),
        e.azimuth_blocks.len()
    );
    assert!((e.doppler_centroid_hz - tone_hz).abs() < 1e-3);
    assert!((e.coefficient - 1.0).abs() < 1e-4);
    for b in &e.range_blocks {
        assert!((b.hz.unwrap() - tone_hz).abs() < 1e-3, "{b:?}");
    }
    spectrum.data.fill(Complex32::new(0.0, 0.0));
    let err = estimate(&spectrum, &scene, None, &mut planner).unwrap_err();
    eprintln!("silence: {err}");
    assert!(err.contains("processing.doppler_centroid") && err.contains("no signal"));
}

// ---- Acceptance: 2° squint on the ideal geometry ------------------------------------------

/// The `ideal` scene's radar, platform and swath at 2° forward squint, with
/// `doppler_centroid` as given, and one target per range block of the estimator
/// (`RANGE_BLOCKS` across the swath's columns), so that every block holds a scatterer of its
/// own: a block with none sees only the range sidelobes of its neighbours' migration curves,
/// cut at its edge, and is biased (its `energy_share` says so). Each target sits 9 m short of
/// its block's centre, so that its range walk (`R0 / cos φ` over the lobe, 0.4 to 18 m at
/// 10 km) stays inside the 50 m block. The beam centre leads a target by `R tan 2°` (349 m
/// at 10 km) and the main lobe spans ±260 m about it, so the targets sit at 700 and 800 m
/// (alternating, so that no quality chip holds two): each is seen whole within the 8 s (1200
/// m) flight, and each one's zero-Doppler ambiguity (`−PRF λ R / 2v`, about −625 m) lies
/// inside the image too.
fn squinted(doppler_centroid: &str) -> Scene {
    let mut set: Vec<String> = vec![
        "radar.squint_deg=2".into(),
        format!("processing.doppler_centroid=\"{doppler_centroid}\""),
    ];
    let placeholder = scene::load(
        "ideal",
        &[
            set[0].clone(),
            "targets=[{name = \"t\", position_m = [700.0, 8660.254, 0.0]}]".into(),
        ],
    )
    .expect("the squinted scene validates");
    set.push(targets_per_block(&placeholder, None));
    scene::load("ideal", &set).expect("the squinted scene validates")
}

fn theory_centroid_hz(scene: &Scene) -> f64 {
    2.0 * scene.platform.speed_mps * 2f64.to_radians().sin() / scene.radar.wavelength_m()
}

#[test]
fn two_degree_squint_estimate_within_5_hz_and_targets_at_theory() {
    let scene = squinted("estimate");
    let f_theory = theory_centroid_hz(&scene);
    let r = run(&scene, &["truth"]);
    let used = &r.strategies[0].doppler_centroid;
    let e = used.estimate.as_ref().expect("an estimate");
    eprintln!(
        "2° squint: theory {f_theory:.3} Hz; estimate {:.3} Hz (ACCC {:.3} Hz + {} PRF), \
         coefficient {:.3}",
        e.doppler_centroid_hz, e.fractional_hz, e.ambiguity, e.coefficient
    );
    assert_blocks_within_5_hz(e, &|_| f_theory);
    for b in &e.azimuth_blocks {
        eprintln!(
            "  azimuth block {:.1} m: {} Hz, coefficient {:.3}",
            b.azimuth_m,
            b.hz.map_or("null".into(), |h| format!("{h:.3}")),
            b.coefficient
        );
    }
    assert_eq!(used.used_hz, e.doppler_centroid_hz);
    let th = &r.theory;
    for q in targets(&r, "truth") {
        let label = format!("about the estimate, {}", q.name);
        let ([irw_rg, irw_az], [pslr_rg, pslr_az]) = focused_deviations(&label, q, th);
        eprintln!(
            "  {label}: IRW rg {:+.3} % az {:+.3} %; PSLR rg {pslr_rg:+.3} dB az \
             {pslr_az:+.3} dB from theory",
            100.0 * irw_rg,
            100.0 * irw_az
        );
        assert_deviations_within(&label, ([irw_rg, irw_az], [pslr_rg, pslr_az]), 0.02, 0.5);
    }
}

#[test]
fn zero_doppler_processing_shows_the_loss_and_ambiguity_the_pattern_predicts() {
    let about = squinted("estimate");
    let zero = squinted("zero");
    let f_dc = theory_centroid_hz(&about);
    let r_about = run(&about, &["truth"]);
    let r_zero = run(&zero, &["truth"]);
    assert_zero_doppler_loss_and_ambiguity(&about, &r_about, &r_zero, &|_| f_dc);
}
