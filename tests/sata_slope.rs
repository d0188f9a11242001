//! SATA on the `terrain` scene's sloped and level targets (README "Terrain"), on one synthetic
//! range bin, without the focuser: each target after RCMC and second-order MoCo on the
//! perfect DEM along the true track, its azimuth spectrum corrected by `moco::aperture::Sata`
//! with `N` subapertures, then azimuth-compressed with the spectrum's own phase-only matched
//! filter and the azimuth window, cut (64 rows) and upsampled 16× as the scorer does.
//!
//! `sata_against_its_ideal_on_one_range_bin` prints, per target, the azimuth PSLR of the
//! uncorrupted spectrum, of the direct per-target correction (`exp(+jk δr_T)` in time: SATA's
//! ideal, the flat IRF), backprojection's pixel prediction (`quality::pixel_response`), the
//! clean echo with only the nominal mapping's phase error applied, and SATA for `N` = 8 to 128
//! with the nominal mapping `sin φ = λ f / (2v)` and with the Doppler mapping
//! (`aperture::DOPPLER_STEPS`, the DEM point whose actual Doppler is the subaperture's), with
//! their in-band errors against the uncorrupted spectrum. It asserts: the uncorrupted spectrum
//! and the direct correction give the flat theory within 0.05 dB (MODEL.md §8, the
//! upsampling's accuracy); at the DEM's default `N` (`aperture::subapertures_for`) SATA is
//! within 0.5 dB of that ideal on every target (issue 18's bound); on the steep flank the
//! Doppler mapping leaves less in-band error than the nominal one.
//! `cargo test --release --test sata_slope -- --nocapture`.

use num_complex::{Complex, Complex32};
use rustfft::FftPlanner;
use sarmoco::focus::ImageGrid;
use sarmoco::moco::aperture::{ApertureResidual, residual_on_dem_m};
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

/// The nominal mapping's phase error along one target's aperture (`moco::aperture`'s DEM
/// submodule): at pulse `k` the target's energy is at its actual Doppler, `sin φ_T − (dδr_T/dt)
/// / v`; the nominal mapping applies there the residual of the DEM point at that angle
/// instead of `δr_T`. Returns the applied residual per pulse (0 outside the aperture).
fn nominal_mapping_residual_m(
    geometry: &MocoGeometry,
    dem: &sarmoco::scene::topography::Dem,
    target: &[f64; 3],
    r_t: f64,
    residual_m: &[f64],
) -> Vec<f64> {
    let res = ApertureResidual::new(geometry);
    let (v, prf) = (geometry.speed_mps, geometry.prf_hz);
    (0..residual_m.len())
        .map(|k| {
            let (Some(&before), Some(&after)) =
                (residual_m.get(k.wrapping_sub(1)), residual_m.get(k + 1))
            else {
                return 0.0;
            };
            let rate_mps = (after - before) * prf / 2.0;
            let nominal = geometry.nominal_m(k);
            let sin_t = (target[0] - nominal[0]) / dist(&nominal, target);
            let s = sin_t - rate_mps / v;
            residual_on_dem_m(&res, dem, k as f64, r_t, s / (1.0 - s * s).sqrt(), Some(0))
        })
        .collect()
}

/// Along-track slopes where the nominal Doppler ↔ angle mapping misses SATA's ideal by more
/// than 0.5 dB (README "Terrain": flank-early, 0.364).
const STEEP_SLOPE: f64 = 0.3;

#[test]
fn sata_against_its_ideal_on_one_range_bin() {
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
    let mut table = Vec::new();
    for t in &scene.targets {
        let name = t.name.as_str();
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
        let mut residual_m = vec![None; n];
        let mut every_residual_m = vec![0.0; n];
        for k in 0..n {
            let nominal = geometry.nominal_m(k);
            let r_nom = dist(&nominal, &target);
            let u = la * (target[0] - truth[k][0]) / dist(&truth[k], &target) / lambda;
            let residual = (dist(&truth[k], &target) - r_nom) - geometry.los_error_m(k, r_t);
            every_residual_m[k] = residual;
            if u.abs() > 1.0 {
                continue;
            }
            residual_m[k] = Some(residual);
            let amp = sinc(u).powi(2);
            let c = Complex::from_polar(amp, -k_rad * r_nom);
            let d = Complex::from_polar(amp, -k_rad * (r_nom + residual));
            clean[k] = Complex32::new(c.re as f32, c.im as f32);
            dirty[k] = Complex32::new(d.re as f32, d.im as f32);
        }
        // Lead's hypothesis (1): the direct per-target correction `exp(+jk δr_T)` in time.
        let direct: Vec<Complex32> = dirty
            .iter()
            .zip(&residual_m)
            .map(|(d, r)| d * Complex::from_polar(1.0, (k_rad * r.unwrap_or(0.0)) as f32))
            .collect();
        // Hypothesis (2): the nominal mapping's error alone, `exp(jk (applied − δr_T))` on the
        // clean echo.
        let applied =
            nominal_mapping_residual_m(&geometry, &geometry.dem, &target, r_t, &every_residual_m);
        let mut mapping_error_rad = Vec::new();
        let mut modelled: Vec<Complex32> = (0..n)
            .map(|k| {
                let Some(r) = residual_m[k] else {
                    return clean[k];
                };
                let e = k_rad * (applied[k] - r);
                mapping_error_rad.push(e);
                clean[k] * Complex::from_polar(1.0, e as f32)
            })
            .collect();
        let mut planner = FftPlanner::<f32>::new();
        let fft = planner.plan_fft_forward(n);
        let mut direct = direct;
        for s in [&mut clean, &mut dirty, &mut direct, &mut modelled] {
            fft.process(s);
        }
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
        let pslr =
            |s: &[Complex32], p64: &mut FftPlanner<f64>| pslr_db(&compress(s), row, spacing, p64);
        let flat = pslr(&clean, &mut p64);
        let two_step = pslr(&dirty, &mut p64);
        let direct = pslr(&direct, &mut p64);
        let modelled = pslr(&modelled, &mut p64);
        let error_rms = (mapping_error_rad.iter().map(|e| e * e).sum::<f64>()
            / mapping_error_rad.len() as f64)
            .sqrt();
        let error_peak = mapping_error_rad.iter().fold(0.0f64, |a, e| a.max(e.abs()));
        let grid = ImageGrid {
            n_az: n,
            n_rg: 1,
            azimuth_origin_m: 0.0,
            azimuth_spacing_m: spacing,
            range_origin_m: 0.0,
            range_spacing_m: 1.0,
        };
        let bp = PixelResponse::new(&scene, Focuser::Backprojection, &geometry, &truth, t);
        let bp_pixels = predicted_pslr_azimuth_db(&bp, &grid, 64, 16).unwrap();
        eprintln!(
            "{name}: theory {:.2} dB; uncorrupted {flat:.2}; two-step {two_step:.2}; direct \
             per-target correction {direct:.2}; backprojection's pixel prediction \
             {bp_pixels:.2}; the nominal mapping's error alone {modelled:.2} (its phase \
             {error_rms:.4} rad RMS, {error_peak:.4} peak)",
            theory.pslr_azimuth_db
        );
        let slope = {
            let h = |x: f64| scene.topography.height_m(x, target[1]);
            ((h(target[0] + 1.0) - h(target[0] - 1.0)) / 2.0).abs()
        };
        let mut by_n = Vec::new();
        for subapertures in [8, 16, 32, 64, 128] {
            // [nominal, Doppler mapping] × [PSLR dB, in-band relative error].
            let mut got = [[0.0; 2]; 2];
            for (steps, g) in [0, aperture::DOPPLER_STEPS].into_iter().zip(&mut got) {
                let sata = aperture::Sata::new(&geometry, n, band, subapertures, 0.0, &mut planner)
                    .with_doppler_steps(steps);
                let mut s = dirty.clone();
                sata.apply(&mut s, r_t, &mut sata.scratch());
                let (mut e2, mut c2) = (0.0f64, 0.0f64);
                for b in (0..n).filter(|&b| filter[b].norm() > 0.0) {
                    e2 += (s[b] - clean[b]).norm_sqr() as f64;
                    c2 += clean[b].norm_sqr() as f64;
                }
                *g = [pslr(&s, &mut p64), (e2 / c2).sqrt()];
            }
            eprintln!(
                "{name} SATA N = {subapertures:3}: nominal mapping {:.2} dB (in-band error \
                 {:.2e}), Doppler mapping {:.2} dB ({:.2e})",
                got[0][0], got[0][1], got[1][0], got[1][1]
            );
            by_n.push((subapertures, got));
        }
        table.push((
            name.to_string(),
            slope,
            flat,
            direct,
            bp_pixels,
            modelled,
            by_n,
        ));
    }
    eprintln!(
        "\ntarget | slope | uncorrupted | direct | BP pixels | nominal mapping's error alone | \
         SATA N: nominal / Doppler mapping (dB)"
    );
    for (name, slope, flat, direct, bp, modelled, by_n) in &table {
        let cells: Vec<String> = by_n
            .iter()
            .map(|(n, g)| format!("{n}: {:.2} / {:.2}", g[0][0], g[1][0]))
            .collect();
        eprintln!(
            "{name:<12} | {slope:.3} | {flat:.2} | {direct:.2} | {bp:.2} | {modelled:.2} | {}",
            cells.join(" | ")
        );
    }
    for (name, slope, flat, direct, _, _, by_n) in &table {
        assert!(
            (flat - theory.pslr_azimuth_db).abs() < 0.05,
            "{name}: the uncorrupted spectrum gives {flat:.2} dB against theory {:.2} dB",
            theory.pslr_azimuth_db
        );
        // SATA's ideal (hypothesis 1 of README "Terrain"): the target's own echo corrected.
        assert!(
            (direct - flat).abs() < 0.05,
            "{name}: the direct per-target correction gives {direct:.2} dB, the uncorrupted \
             spectrum {flat:.2} dB"
        );
        let default_n = aperture::subapertures_for(&geometry.dem);
        let (_, [nominal, doppler]) = by_n.iter().find(|(n, _)| *n == default_n).copied().unwrap();
        assert!(
            (doppler[0] - flat).abs() < 0.5,
            "{name}: SATA with N = {default_n} reads {:.2} dB against its ideal {flat:.2} dB",
            doppler[0]
        );
        if *slope >= STEEP_SLOPE {
            // The mechanism: on the steep flank the Doppler mapping removes the nominal
            // mapping's error (measured at N = 64: in-band 1.03·10⁻² to 5.8·10⁻³).
            assert!(
                doppler[1] < 0.8 * nominal[1],
                "{name}: the Doppler mapping leaves {:.2e} of in-band error, the nominal one \
                 {:.2e}",
                doppler[1],
                nominal[1]
            );
        }
    }
}
