//! SATA on the `terrain` scene's sloped and level targets (README "Terrain"), on one synthetic
//! range bin, without the focuser: each target after RCMC and second-order MoCo on the
//! perfect DEM along the true track, its azimuth spectrum corrected by `moco::aperture::Sata`
//! with `N` subapertures, then azimuth-compressed with the spectrum's own phase-only matched
//! filter and the azimuth window, cut (64 rows) and upsampled 16× as the scorer does.
//!
//! `sata_against_the_pixel_prediction_on_one_range_bin` prints the azimuth PSLR for `N` = 8 to
//! 512 beside the two-step image, the uncorrupted one and `predicted_pslr_azimuth_db`
//! (`quality::pixel_response`), and asserts: the uncorrupted spectrum gives the flat theory
//! within 0.05 dB (MODEL.md §8, the upsampling's accuracy); at the default `N`
//! (`aperture::SUBAPERTURES`) SATA is within 0.5 dB of the prediction on the feet and the top
//! (issue 18's bound). The steep along-track flank (`flank-early`) misses it at every `N`
//! (README "Terrain"): printed, not asserted.
//! `cargo test --release --test sata_slope -- --nocapture`.

use num_complex::{Complex, Complex32};
use rustfft::FftPlanner;
use sarmoco::focus::ImageGrid;
use sarmoco::moco::{MocoGeometry, aperture};
use sarmoco::numerics::fft::bin_frequency_hz;
use sarmoco::numerics::sinc::sinc;
use sarmoco::pipeline;
use sarmoco::quality::cut::analyse_cut;
use sarmoco::quality::pixel_response::{PixelResponse, predicted_pslr_azimuth_db};
use sarmoco::scene::{self, Focuser};
use std::f64::consts::PI;

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Azimuth PSLR of the compressed spectrum `s` (FFT order, one range bin): 64 samples about
/// row `row` (circularly), upsampled 16× by zero-padding at Nyquist, centred on the peak.
fn pslr_db(s: &[Complex32], row: usize, spacing_m: f64, planner: &mut FftPlanner<f64>) -> f64 {
    let n = s.len();
    let mut time: Vec<Complex<f64>> = s
        .iter()
        .map(|c| Complex::new(c.re as f64, c.im as f64))
        .collect();
    planner.plan_fft_inverse(n).process(&mut time);
    let chip = 64;
    let mut spec: Vec<Complex<f64>> = (0..chip)
        .map(|i| time[(row + n + i - chip / 2) % n])
        .collect();
    planner.plan_fft_forward(chip).process(&mut spec);
    let up = 16;
    let mut padded = vec![Complex::new(0.0, 0.0); chip * up];
    for (i, v) in spec.iter().enumerate() {
        let j = if i < chip / 2 {
            i
        } else {
            chip * up - (chip - i)
        };
        padded[j] = *v;
    }
    planner.plan_fft_inverse(chip * up).process(&mut padded);
    let power: Vec<f64> = padded.iter().map(|c| c.norm_sqr()).collect();
    let m = power.len();
    let peak = (0..m).fold(0, |b, i| if power[i] > power[b] { i } else { b });
    let cut: Vec<f64> = (0..m).map(|i| power[(peak + m + i - m / 2) % m]).collect();
    analyse_cut(&cut, spacing_m / up as f64, None)
        .unwrap()
        .pslr_db
}

#[test]
fn sata_against_the_pixel_prediction_on_one_range_bin() {
    let scene = scene::load(
        "terrain",
        &[
            "processing.dem=\"scene\"".to_string(),
            "processing.moco=\"sata\"".to_string(),
        ],
    )
    .unwrap();
    let theory = pipeline::theory(&scene).unwrap();
    let (_, _, track) = pipeline::true_motion(&scene).unwrap();
    let truth = track.position_m.clone();
    let n = truth.len();
    let geometry = MocoGeometry::new(&scene, truth.clone());
    let mut flat_pslrs = Vec::new();
    for name in ["flank-early", "foot-early", "foot-late", "top"] {
        let t = scene.targets.iter().find(|t| t.name == name).unwrap();
        let target = t.position_m;
        let r_t = scene.closest_range_m(t);
        let (v, prf) = (scene.platform.speed_mps, scene.radar.prf_hz);
        let lambda = scene.radar.wavelength_m();
        let la = scene.radar.antenna_length_m;
        let k_rad = 4.0 * PI / lambda;
        // After RCMC and second-order MoCo on the DEM: the residual is `δr` of the module doc of
        // `moco_residual`, directly per pulse.
        let mut clean = vec![Complex32::new(0.0, 0.0); n];
        let mut dirty = clean.clone();
        for k in 0..n {
            let nominal = geometry.nominal_m(k);
            let r_nom = dist(&nominal, &target);
            let u = la * (target[0] - truth[k][0]) / dist(&truth[k], &target) / lambda;
            if u.abs() > 1.0 {
                continue;
            }
            let residual = (dist(&truth[k], &target) - r_nom) - geometry.los_error_m(k, r_t);
            let amp = sinc(u).powi(2);
            let c = Complex::from_polar(amp, -k_rad * r_nom);
            let d = Complex::from_polar(amp, -k_rad * (r_nom + residual));
            clean[k] = Complex32::new(c.re as f32, c.im as f32);
            dirty[k] = Complex32::new(d.re as f32, d.im as f32);
        }
        let mut planner = FftPlanner::<f32>::new();
        let fft = planner.plan_fft_forward(n);
        fft.process(&mut clean);
        fft.process(&mut dirty);
        // The phase-only matched filter of the clean spectrum, times the azimuth window.
        let band = scene.azimuth_band_hz();
        let window = &scene.processing.azimuth_window;
        let filter: Vec<Complex32> = (0..n)
            .map(|b| {
                let f = bin_frequency_hz(b, n, prf);
                let c = clean[b];
                if f.abs() > 0.5 * band || c.norm() == 0.0 {
                    return Complex32::new(0.0, 0.0);
                }
                c.conj() / c.norm() * window.weight(f / band) as f32
            })
            .collect();
        let compress = |s: &[Complex32]| -> Vec<Complex32> {
            s.iter().zip(&filter).map(|(a, b)| a * b).collect()
        };
        // The clean spectrum's own phase-only filter takes the target to row 0 (circularly).
        let row = 0;
        let mut p64 = FftPlanner::<f64>::new();
        let spacing = v / prf;
        let flat = pslr_db(&compress(&clean), row, spacing, &mut p64);
        let two_step = pslr_db(&compress(&dirty), row, spacing, &mut p64);
        let grid = ImageGrid {
            n_az: n,
            n_rg: 1,
            azimuth_origin_m: 0.0,
            azimuth_spacing_m: spacing,
            range_origin_m: 0.0,
            range_spacing_m: 1.0,
        };
        let response = PixelResponse::new(&scene, Focuser::RangeDoppler, &geometry, &truth, t);
        let predicted = predicted_pslr_azimuth_db(&response, &grid, 64, 16).unwrap();
        eprintln!(
            "{name}: theory {:.2} dB; uncorrupted {flat:.2}; two-step {two_step:.2}; \
             predicted (pixels on the DEM) {predicted:.2}",
            theory.pslr_azimuth_db
        );
        // Up to N = 512 (Δ ≈ 1 Hz, far below the stationary-phase spread √K_a ≈ 12 Hz): the
        // limit of the exact-per-bin operator, whose own reference (`apply_reference`) is for flat
        // ground only.
        for subapertures in [8, 16, 32, 64, 128, 256, 512] {
            let sata = aperture::Sata::new(&geometry, n, band, subapertures, 0.0, &mut planner);
            let mut s = dirty.clone();
            sata.apply(&mut s, r_t, &mut sata.scratch());
            let pslr = pslr_db(&compress(&s), row, spacing, &mut p64);
            eprintln!("{name} SATA N = {subapertures:3}: {pslr:.2} dB");
            if subapertures == aperture::SUBAPERTURES && name != "flank-early" {
                assert!(
                    (pslr - predicted).abs() < 0.5,
                    "{name}: SATA with N = {subapertures} reads {pslr:.2} dB against the \
                     predicted {predicted:.2} dB"
                );
            }
        }
        flat_pslrs.push(flat);
    }
    for flat in flat_pslrs {
        assert!(
            (flat - theory.pslr_azimuth_db).abs() < 0.05,
            "the uncorrupted spectrum gives {flat:.2} dB against theory {:.2} dB",
            theory.pslr_azimuth_db
        );
    }
}
