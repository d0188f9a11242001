//! Extended scenes (issue 17): the per-pulse NUFFT echo against the direct sum of the same
//! signal model under the seed paper's motion, point targets focused from the NUFFT echo
//! against theory (MODEL.md §8), and speckle physics over uniform patches (MODEL.md §3).

use num_complex::Complex;
use rand::{Rng, SeedableRng};
use sarmoco::echo::nufft;
use sarmoco::pipeline::{self, Silent};
use sarmoco::quality::TargetStatus;
use sarmoco::scene::surface::Scatterer;
use sarmoco::scene::{self, C_MPS};

mod support {
    pub mod compare;
}
use support::compare::relative_l2_rows;

/// The paper's radar and motion (scenes/paper.toml) over a short flight, one point target.
fn paper_motion_scene(duration_s: f64, extra: &str) -> String {
    format!(
        r#"
name = "nufft-test"
seed = 1
strategies = ["truth"]
[radar]
carrier_hz = 9.6e9
bandwidth_hz = 150e6
sample_rate_hz = 180e6
pulse_len_s = 5e-6
prf_hz = 600.0
antenna_length_m = 1.2
[platform]
speed_mps = 150.0
altitude_m = 5000.0
duration_s = {duration_s}
[swath]
near_range_m = 9800.0
far_range_m = 10200.0
[motion]
cross_track = [
    {{ amplitude_m = 3.0, frequency_hz = 0.1, phase_rad = 0.0 }},
    {{ amplitude_m = 2.0, frequency_hz = 0.4, phase_rad = 0.0 }},
]
[[targets]]
name = "centre"
position_m = [375.0, 8660.254, 0.0]
{extra}
"#
    )
}

#[test]
fn nufft_echo_matches_the_direct_sum_under_the_paper_motion() {
    let scene = scene::from_str(&paper_motion_scene(5.0, ""), &[]).unwrap();
    let track = pipeline::true_motion(&scene).unwrap().2.position_m;
    // 500 random scatterers in the swath, x where the flight illuminates them.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let h = scene.platform.altitude_m;
    let scatterers: Vec<Scatterer> = (0..500)
        .map(|_| {
            let r: f64 = rng.random_range(9850.0..10150.0);
            Scatterer {
                position_m: [rng.random_range(300.0..450.0), (r * r - h * h).sqrt(), 0.0],
                amplitude: Complex::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)),
            }
        })
        .collect();
    let sorted = nufft::sorted_by_x(scatterers.clone());
    // 24 pulses across the stretch that sees them (t from 0.3 to 4.7 s).
    let pulses: Vec<usize> = (0..24).map(|i| 180 + i * 115).collect();
    let exact = nufft::direct_rows(&scene, &track, None, &scatterers, &pulses);
    let energy: f64 = exact.iter().flatten().map(|v| v.norm_sqr()).sum();
    assert!(energy > 0.0, "the pulses see the scatterers");
    let mut last = f64::INFINITY;
    for tol in [1e-3, 1e-6, 1e-9] {
        let fast = nufft::nufft_rows(&scene, &track, None, &sorted, &pulses, tol);
        let err = relative_l2_rows(&fast, &exact);
        println!("echo.tolerance {tol:e}: relative L2 error against the direct sum {err:.3e}");
        assert!(
            err < last,
            "tolerance {tol:e}: error {err:.3e} did not fall"
        );
        last = err;
        if tol == 1e-6 {
            assert!(
                err < 1e-5,
                "tolerance 1e-6: relative L2 error {err:.3e}, bound 1e-5"
            );
        }
        assert!(err < tol, "tolerance {tol:e}: relative L2 error {err:.3e}");
    }
}

#[test]
fn the_injected_phase_error_reaches_the_nufft_echo() {
    // The autofocus test hook multiplies pulse k by exp(jφ(t_k)) on the time-domain path; the
    // NUFFT path must record the same error (and the motion-free reference must not). Pulse
    // by pulse, the echo with a 4π quadratic error over the aperture equals the one without,
    // turned by φ(t_k), to f32 rounding (the rotation is one complex f32 multiply per sample).
    let plain = scene::load("ideal", &["echo.method=nufft".to_string()]).unwrap();
    let injected = scene::load(
        "ideal",
        &[
            "echo.method=nufft".to_string(),
            "processing.azimuth_phase_error=quadratic".to_string(),
            format!(
                "processing.azimuth_phase_error_rad={}",
                4.0 * std::f64::consts::PI
            ),
        ],
    )
    .unwrap();
    let (_, _, track) = pipeline::true_motion(&plain).unwrap();
    let a = pipeline::synthesize_raw(&plain, &track);
    let b = pipeline::synthesize_raw(&injected, &track);
    let n_rg = a.grid.n_rg;
    let (mut worst, mut turned) = (0.0f64, 0usize);
    for k in 0..a.grid.n_az {
        let t = k as f64 / a.grid.prf_hz;
        let phi = injected.injected_phase_rad(t);
        let z = Complex::from_polar(1.0, phi);
        let (mut num, mut den) = (0.0f64, 0.0f64);
        for (x, y) in a.data[k * n_rg..(k + 1) * n_rg]
            .iter()
            .zip(&b.data[k * n_rg..(k + 1) * n_rg])
        {
            let x = Complex::new(x.re as f64, x.im as f64) * z;
            let y = Complex::new(y.re as f64, y.im as f64);
            num += (x - y).norm_sqr();
            den += y.norm_sqr();
        }
        if den > 0.0 {
            worst = worst.max((num / den).sqrt());
            if phi.abs() > 0.1 {
                turned += 1;
            }
        }
    }
    assert!(
        turned > 100,
        "only {turned} pulses with energy carry the error"
    );
    assert!(
        worst < 1e-6,
        "NUFFT echo with the injected error against the plain one turned by φ: {worst:.2e}"
    );
}

#[test]
fn point_targets_focused_from_the_nufft_echo_meet_theory() {
    // The ideal scene's bounds (tests/focusing.rs, `assert_uniform_bounds`): range IRW
    // theory's (0.8859 c/2B unrounded, MODEL.md's 0.886) ± 0.15 % (the focusing test's 0.1 %
    // plus half again: this band-limited echo's peaks fall elsewhere between samples, and 16×
    // upsampling measures IRW only to about 0.1 %, MODEL.md §8; measured −0.09 to −0.11 %), PSLR −13.26 ± 0.05 dB, ISLR −10.16 ± 0.1 dB, azimuth IRW theory's
    // ± 0.1 %, peak offsets below 0.001 of a cell.
    let scene = scene::load("ideal", &["echo.method=nufft".to_string()]).unwrap();
    assert!(nufft::uses_nufft(&scene));
    let result = pipeline::run(&scene, &["truth".to_string()], &Silent).unwrap();
    let theory = &result.theory;
    let irw_rg_theory = theory.irw_range_m;
    let b_m = C_MPS / (2.0 * scene.radar.bandwidth_hz);
    assert!(
        (irw_rg_theory / b_m - 0.886).abs() < 0.0005,
        "theory IRW·B {}",
        irw_rg_theory / b_m
    );
    let s = &result.strategies[0];
    let cell_rg = theory.irw_range_m.min(s.slc.grid.range_spacing_m);
    let cell_az = theory.irw_azimuth_m.min(s.slc.grid.azimuth_spacing_m);
    for m in &s.measurements {
        let q = &m.quality;
        let n = &q.name;
        assert_eq!(q.status, TargetStatus::Ok, "{n}: {:?}", q.reason);
        let (irw_rg, irw_az) = (q.irw_range_m.unwrap(), q.irw_azimuth_m.unwrap());
        let (pslr, islr) = (q.pslr_range_db.unwrap(), q.islr_range_db.unwrap());
        let (off_az, off_rg) = (
            q.peak_offset_azimuth_m.unwrap(),
            q.peak_offset_range_m.unwrap(),
        );
        println!(
            "{n}: range IRW {irw_rg:.5} m ({:+.3} %), PSLR {pslr:.3} dB, ISLR {islr:.3} dB; \
             azimuth IRW {irw_az:.5} m ({:+.3} %); offsets {off_az:+.5} m, {off_rg:+.5} m",
            100.0 * (irw_rg / irw_rg_theory - 1.0),
            100.0 * (irw_az / theory.irw_azimuth_m - 1.0)
        );
        assert!(
            (irw_rg / irw_rg_theory - 1.0).abs() < 0.0015,
            "{n}: range IRW {irw_rg:.5}"
        );
        assert!((pslr + 13.26).abs() <= 0.05, "{n}: range PSLR {pslr:.3} dB");
        assert!((islr + 10.16).abs() <= 0.1, "{n}: range ISLR {islr:.3} dB");
        assert!(
            (irw_az / theory.irw_azimuth_m - 1.0).abs() < 0.001,
            "{n}: azimuth IRW {irw_az:.5} m, theory {:.5}",
            theory.irw_azimuth_m
        );
        assert!(
            off_az.abs() < 0.001 * cell_az,
            "{n}: azimuth offset {off_az:.6} m"
        );
        assert!(
            off_rg.abs() < 0.001 * cell_rg,
            "{n}: range offset {off_rg:.6} m"
        );
    }
}

/// A float32 `.npy` map in a temporary folder.
fn write_npy_map(
    name: &str,
    rows: usize,
    cols: usize,
    value: impl Fn(usize, usize) -> f32,
) -> String {
    let dir = std::env::temp_dir().join(format!("sarmoco-extended-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let mut dict =
        format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({rows}, {cols}), }}");
    let unpadded = 10 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    dict.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    bytes.extend_from_slice(dict.as_bytes());
    for r in 0..rows {
        for c in 0..cols {
            bytes.extend_from_slice(&value(r, c).to_le_bytes());
        }
    }
    std::fs::write(&path, bytes).unwrap();
    path.to_string_lossy().to_string()
}

/// Intensities of the truth image inside a ground rectangle (x0..x1 along track, slant
/// range r0..r1), with a margin of a few resolution cells kept off its edges by the caller.
fn intensities(slc: &sarmoco::focus::Slc, x: [f64; 2], r: [f64; 2]) -> Vec<f64> {
    let g = &slc.grid;
    let mut out = Vec::new();
    for k in 0..g.n_az {
        let az = g.azimuth_origin_m + k as f64 * g.azimuth_spacing_m;
        if az < x[0] || az > x[1] {
            continue;
        }
        for j in 0..g.n_rg {
            let rg = g.range_origin_m + j as f64 * g.range_spacing_m;
            if rg >= r[0] && rg <= r[1] {
                out.push(slc.data[k * g.n_rg + j].norm_sqr() as f64);
            }
        }
    }
    out
}

fn mean_std(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64;
    (m, var.sqrt())
}

/// A straight-track scene over one map at y from 8560 m (slant ≈ 9900 m), 1 m pixels, the
/// point target far from it.
fn patch_scene(map: &str, sigma0_db: [f64; 2], per_cell: f64, speckle: bool) -> scene::Scene {
    let text = format!(
        r#"
name = "patch"
seed = 3
strategies = ["truth"]
[radar]
carrier_hz = 9.6e9
bandwidth_hz = 150e6
sample_rate_hz = 180e6
pulse_len_s = 5e-6
prf_hz = 600.0
antenna_length_m = 1.2
[platform]
speed_mps = 150.0
altitude_m = 5000.0
duration_s = 5.0
[swath]
near_range_m = 9800.0
far_range_m = 10200.0
[[targets]]
name = "far"
position_m = [375.0, 8833.035, 0.0]
[[surfaces]]
reflectivity = "{map}"
origin_m = [300.0, 8560.0]
pixel_m = [1.0, 1.0]
sigma0_db = [{}, {}]
scatterers_per_cell = {per_cell}
speckle = {speckle}
"#,
        sigma0_db[0], sigma0_db[1]
    );
    scene::from_str(&text, &[]).unwrap()
}

fn slant(y: f64) -> f64 {
    (y * y + 5000.0f64 * 5000.0).sqrt()
}

#[test]
fn speckle_physics_over_uniform_patches() {
    // One map, two halves across track: value 0 (−20 dB) and 1 (−10 dB), 150 × 120 pixels.
    let map = write_npy_map(
        "halves.npy",
        150,
        120,
        |_, c| if c < 60 { 0.0 } else { 1.0 },
    );
    let scene = patch_scene(&map, [-20.0, -10.0], 4.0, true);
    let result = pipeline::run(&scene, &["truth".to_string()], &Silent).unwrap();
    let slc = &result.strategies[0].slc;
    // Keep 8 m off every edge: the response's sidelobes mix the halves there.
    let x = [308.0, 442.0];
    let low = intensities(slc, x, [slant(8560.0 + 8.0), slant(8560.0 + 52.0)]);
    let high = intensities(slc, x, [slant(8560.0 + 68.0), slant(8560.0 + 112.0)]);
    let (m_low, s_low) = mean_std(&low);
    let (m_high, s_high) = mean_std(&high);
    let ratio_db = 10.0 * (m_high / m_low).log10();
    for (name, m, s) in [("low", m_low, s_low), ("high", m_high, s_high)] {
        assert!(
            (s / m - 1.0).abs() < 0.05,
            "{name} patch: intensity std/mean {:.4}, expected 1 ± 0.05",
            s / m
        );
    }
    assert!(
        (ratio_db - 10.0).abs() < 0.3,
        "patches measure {ratio_db:.3} dB apart, expected 10 ± 0.3"
    );

    // speckle = false, one scatterer per cell, uniform map at value 0.5 (−15 dB): the
    // documented behaviour (scene::surface's notes) is that every scatterer has exactly the
    // same power σ⁰ × (lattice cell area), and the mean level still follows σ⁰: 5 dB above
    // the −20 dB half above, to the same 0.3 dB. The intensity's std/mean is printed; with
    // random phases and positions jittered over whole cells it stays close to speckle's 1.
    let uniform = write_npy_map("uniform.npy", 150, 120, |_, _| 0.5);
    let scene = patch_scene(&uniform, [-20.0, -10.0], 1.0, false);
    let set = scene::surface::scatterers(&scene);
    let p0 = set[0].amplitude.norm_sqr();
    let worst = set
        .iter()
        .map(|s| (s.amplitude.norm_sqr() / p0 - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-12,
        "speckle = false: scatterer powers differ by {worst:.3e}"
    );
    let result = pipeline::run(&scene, &["truth".to_string()], &Silent).unwrap();
    let v = intensities(&result.strategies[0].slc, x, [slant(8568.0), slant(8672.0)]);
    let (m, s) = mean_std(&v);
    let level_db = 10.0 * (m / m_low).log10();
    println!(
        "speckle = false, 1 per cell: intensity std/mean {:.4}; level {level_db:.3} dB above the −20 dB patch",
        s / m
    );
    assert!(
        (level_db - 5.0).abs() < 0.3,
        "speckle = false: level {level_db:.3} dB, expected 5 ± 0.3"
    );
}

#[test]
fn strategy_ordering_on_a_reduced_extended_scene() {
    // `extended` with a quarter scatterer per resolution cell (about 60 000 scatterers) so
    // that the test stays short; `sarmoco run extended` is the full scene. Seed 1.
    let scene = scene::load(
        "extended",
        &["surfaces.0.scatterers_per_cell=0.25".to_string()],
    )
    .unwrap();
    let names: Vec<String> = ["none", "imu", "geostar", "imu+geostar", "truth"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let result = pipeline::run(&scene, &names, &Silent).unwrap();
    let e = result.extended.as_ref().expect("extended scores");
    println!("| strategy | coherence | windows | NMSE (dB) | sharpness ratio |");
    let mut coh = std::collections::BTreeMap::new();
    for (s, q) in result.strategies.iter().zip(&e.image_quality) {
        println!(
            "| {} | {:.4} | {} | {:.2} | {:.3} |",
            s.name,
            q.coherence.unwrap(),
            q.coherence_windows,
            q.nmse_db.unwrap(),
            q.sharpness_ratio.unwrap()
        );
        coh.insert(s.name.clone(), q.coherence.unwrap());
    }
    let c = |n: &str| coh[n];
    // `truth` differs from the reference only by two-step MoCo's aperture-dependent residual
    // (MODEL.md §6): about `d φ²/2` of LOS at squint φ, at most 5 m · 0.026² / 2 = 1.7 mm, or
    // 0.68 rad, at the processed band's edge (±250 Hz, φ = 250 λ / 2v); over a uniform band
    // φ² has RMS 1/√5 of its edge value, so σ ≤ 0.30 rad and γ ≥ exp(−σ²/2) = 0.956
    // (quality::image_domain's notes).
    assert!(
        c("truth") > 0.95,
        "truth's coherence {} is below the aperture-dependent residual's bound 0.956",
        c("truth")
    );
    assert!(
        c("truth") > c("imu+geostar"),
        "truth {} ≤ imu+geostar {}",
        c("truth"),
        c("imu+geostar")
    );
    assert!(
        c("imu+geostar") > c("imu"),
        "imu+geostar {} ≤ imu {}",
        c("imu+geostar"),
        c("imu")
    );
    assert!(
        c("none") < c("imu+geostar"),
        "none {} ≥ imu+geostar {}",
        c("none"),
        c("imu+geostar")
    );
    assert!(
        c("geostar") < c("imu+geostar"),
        "geostar {} ≥ imu+geostar {}",
        c("geostar"),
        c("imu+geostar")
    );
}

/// The issue's mean over five seeds, on the reduced scene of the test above (about 35 s on 2
/// idle cores), with the same bounds on the means.
#[test]
fn strategy_ordering_mean_over_five_seeds() {
    let names: Vec<String> = ["none", "imu", "geostar", "imu+geostar", "truth"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut sum = std::collections::BTreeMap::<String, f64>::new();
    for seed in 1..=5 {
        let scene = scene::load(
            "extended",
            &[
                "surfaces.0.scatterers_per_cell=0.25".to_string(),
                format!("seed={seed}"),
            ],
        )
        .unwrap();
        let result = pipeline::run(&scene, &names, &Silent).unwrap();
        let e = result.extended.as_ref().expect("extended scores");
        let row: Vec<String> = result
            .strategies
            .iter()
            .zip(&e.image_quality)
            .map(|(s, q)| {
                *sum.entry(s.name.clone()).or_default() += q.coherence.unwrap() / 5.0;
                format!("{} {:.4}", s.name, q.coherence.unwrap())
            })
            .collect();
        println!("seed {seed}: {}", row.join(", "));
    }
    let c = |n: &str| sum[n];
    println!(
        "mean over 5 seeds: {}",
        names
            .iter()
            .map(|n| format!("{n} {:.4}", c(n)))
            .collect::<Vec<_>>()
            .join(", ")
    );
    assert!(c("truth") > 0.95, "truth's mean coherence {}", c("truth"));
    assert!(
        c("truth") > c("imu+geostar") && c("imu+geostar") > c("imu"),
        "{sum:?}"
    );
    assert!(
        c("none") < c("imu+geostar") && c("geostar") < c("imu+geostar"),
        "{sum:?}"
    );
}
