//! The fast backprojector (issue 23) against the slow exact reference it replaced, and the
//! cubic interpolator both read the 8× data with.
//!
//! - `fast_path_matches_the_reference_*`: on every chip of `ideal`, `paper` and `terrain` (on
//!   its DEM) the fast path
//!   (`focus::backprojection::fast`: f32 offsets from f64 tile centres, vectorised) and the
//!   reference (`focus::backprojection::reference`: f64 per pixel-pulse, libm `sin_cos`), both
//!   with cubic interpolation, agree below −60 dB relative L2 (the bound; the fast
//!   path's own rounding bound is about −64 dB per pixel-pulse at worst, see its module doc).
//!   The difference from the focuser before issue 23 (the reference with linear
//!   interpolation) is printed: it is that interpolator's error, not the fast path's.
//! - `every_simd_path_gives_the_portable_sums`, `the_loop_follows_an_f64_evaluation_of_the_same_sum`:
//!   the fast path's per-pixel loop on one synthetic tile, on each code path and against f64.
//! - `cubic_interpolation_on_8x_data_meets_its_error_bound`: the documented error of cubic
//!   Lagrange on the 8× data, `(9/16)(2πν)⁴/24` at the band edge.

use num_complex::{Complex, Complex32};
use rustfft::FftPlanner;
use sarmoco::focus::backprojection::fast::{PulseConsts, SimdPath, TilePixels, accumulate_on};
use sarmoco::focus::backprojection::{
    self, ChipCentre, Interpolation, UPSAMPLE, interpolate_cubic, upsample_pulse,
};
use sarmoco::focus::{Slc, range_compression::RangeSpectrum};
use sarmoco::numerics::fft::bin_frequency_hz;
use sarmoco::pipeline;
use sarmoco::scene::{self, Scene};
use std::f64::consts::{PI, TAU};

/// The scene's range spectra along its true track, the track, and a chip centre on every
/// target's true position (where the true track focuses it).
fn prepare(scene: &Scene) -> (RangeSpectrum, Vec<[f64; 3]>, Vec<ChipCentre>) {
    let (_, _, track) = pipeline::true_motion(scene).unwrap();
    let raw = pipeline::synthesize_raw(scene, &track);
    let mut planner = FftPlanner::new();
    let spectrum = pipeline::compress(scene, &raw, &mut planner);
    let centres = pipeline::expected_targets(scene)
        .iter()
        .map(|e| ChipCentre {
            azimuth_m: e.azimuth_m,
            slant_range_m: e.slant_range_m,
        })
        .collect();
    (spectrum, track.position_m, centres)
}

/// `‖a − b‖ / ‖b‖` in dB over each chip of `scene` about `centres`.
fn chip_differences_db(scene: &Scene, centres: &[ChipCentre], a: &Slc, b: &Slc) -> Vec<f64> {
    assert_eq!(a.grid, b.grid);
    let g = a.grid;
    backprojection::regions(scene, &g, centres)
        .iter()
        .map(|region| {
            let (mut d2, mut r2) = (0.0f64, 0.0f64);
            for k in region.rows.clone() {
                for j in region.cols.clone() {
                    let i = k * g.n_rg + j;
                    d2 += (a.data[i] - b.data[i]).norm_sqr() as f64;
                    r2 += b.data[i].norm_sqr() as f64;
                }
            }
            10.0 * (d2 / r2).log10()
        })
        .collect()
}

/// Fast against the cubic reference on every chip, below −60 dB; the pair counts agree (the
/// `|u| ≤ 1` test in f32 and f64 may disagree only within rounding of the lobe's edge).
/// Returns the fast image, for further comparisons.
fn assert_fast_matches_reference(label: &str, scene: &Scene) -> (Slc, Slc) {
    let (spectrum, track, centres) = prepare(scene);
    let mut planner = FftPlanner::new();
    let (fast, n_fast) =
        backprojection::focus_counted(&spectrum, scene, &track, &centres, &mut planner).unwrap();
    let (reference, n_ref) = backprojection::focus_reference(
        &spectrum,
        scene,
        &track,
        &centres,
        &mut planner,
        Interpolation::Cubic,
    )
    .unwrap();
    let pairs_rel = (n_fast as f64 - n_ref as f64).abs() / n_ref as f64;
    eprintln!("{label}: {n_fast} pixel-pulses fast, {n_ref} reference");
    assert!(
        n_ref > 0 && pairs_rel < 1e-5,
        "{label}: the fast path summed {n_fast} pixel-pulses, the reference {n_ref}"
    );
    let diffs = chip_differences_db(scene, &centres, &fast, &reference);
    assert_eq!(
        diffs.len(),
        centres.len(),
        "{label}: a chip is off the grid"
    );
    for (i, d) in diffs.iter().enumerate() {
        eprintln!("{label} chip {i}: fast − reference (cubic) {d:.1} dB relative L2");
        assert!(
            *d < -60.0,
            "{label} chip {i}: fast and reference differ by {d:.1} dB relative L2 (bound −60 dB)"
        );
    }
    (fast, reference)
}

#[test]
fn fast_path_matches_the_reference_on_every_chip_of_ideal() {
    let scene = scene::load("ideal", &[]).unwrap();
    let (fast, _) = assert_fast_matches_reference("ideal", &scene);
    // The focuser before issue 23: the same sums with linear interpolation.
    let (spectrum, track, centres) = prepare(&scene);
    let (old, _) = backprojection::focus_reference(
        &spectrum,
        &scene,
        &track,
        &centres,
        &mut FftPlanner::new(),
        Interpolation::Linear,
    )
    .unwrap();
    for (i, d) in chip_differences_db(&scene, &centres, &fast, &old)
        .iter()
        .enumerate()
    {
        eprintln!("ideal chip {i}: fast − before issue 23 (linear) {d:.1} dB relative L2");
        // Linear interpolation's own error: its worst case is −37.5 dB per pulse, its
        // pulse-to-pulse part below −48 dB (`focus::backprojection`).
        assert!(
            *d < -30.0,
            "ideal chip {i}: the fast image differs from the linear one by {d:.1} dB"
        );
    }
}

/// With the paper's metre-scale motion in the data and the track, and with a Taylor window in
/// azimuth, so that the weight table's shape is exercised too.
#[test]
fn fast_path_matches_the_reference_on_every_chip_of_paper() {
    let scene = scene::load("paper", &[]).unwrap();
    assert_fast_matches_reference("paper", &scene);
    let tapered = scene::load("ideal", &["processing.azimuth_window=taylor".into()]).unwrap();
    assert_fast_matches_reference("ideal, Taylor", &tapered);
}

/// Backprojection onto a DEM (`processing.dem = "scene"` on the `terrain` hill): every pixel
/// off the plane, the fast path's height offsets exercised on every chip.
#[test]
fn fast_path_matches_the_reference_on_every_chip_of_terrain() {
    let scene = scene::load("terrain", &["processing.dem=\"scene\"".into()]).unwrap();
    assert_fast_matches_reference("terrain, DEM", &scene);
}

/// A band-limited pulse: the spectrum `X(f) = rect(f/B) exp(−j2πf τd)` on `n` bins, and its
/// exact continuous value at fractional sample `x` (as in `tests/backprojection.rs`).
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

/// Cubic Lagrange on the 8× data: a tone at the band edge `ν = B / (2 · 8 fs)` cycles per
/// upsampled sample has the worst error `(9/16)(2πν)⁴/24` (at offset ½; −71.4 dB at 150 MHz in
/// 180 MHz), and a compressed pulse's error relative to its peak stays below that.
#[test]
fn cubic_interpolation_on_8x_data_meets_its_error_bound() {
    let (n, fs, b) = (360usize, 180e6, 150e6);
    let mut planner = FftPlanner::new();
    let k_edge = ((0.5 * b / fs) * n as f64).floor() as usize;
    let mut tone = vec![Complex32::new(0.0, 0.0); n];
    tone[k_edge] = Complex32::new(n as f32, 0.0);
    let up = upsample_pulse(&tone, UPSAMPLE, &mut planner);
    let nu_tone = k_edge as f64 / (n * UPSAMPLE) as f64;
    let theory = |nu: f64| 9.0 / 16.0 * (2.0 * PI * nu).powi(4) / 24.0;
    let mut worst_tone = 0.0f64;
    for i in 0..800 {
        let pos = 100.0 + i as f64 * 0.0613;
        let want = Complex::from_polar(1.0, 2.0 * PI * nu_tone * pos);
        let got = interpolate_cubic(&up, pos);
        worst_tone = worst_tone.max((Complex::new(got.re as f64, got.im as f64) - want).norm());
    }
    eprintln!(
        "band-edge tone: worst cubic-interpolation error {:.2} dB, theory (9/16)(2πν)⁴/24 = \
         {:.2} dB",
        20.0 * worst_tone.log10(),
        20.0 * theory(nu_tone).log10()
    );
    // The leading-order theory is 0.9 % above the exact worst case at this ν; the f32 data
    // add about 10⁻⁷.
    assert!(
        (worst_tone / theory(nu_tone) - 1.0).abs() < 0.03,
        "band-edge tone: worst error {worst_tone:.4e}, theory {:.4e} (±3 %)",
        theory(nu_tone)
    );

    let delay = 170.3;
    let (row, exact) = pulse(n, fs, b, delay);
    let up = upsample_pulse(&row, UPSAMPLE, &mut planner);
    let peak = exact(delay).norm();
    let bound = theory(b / (2.0 * UPSAMPLE as f64 * fs));
    let mut worst = 0.0f64;
    for i in 0..1000 {
        let x = delay - 5.0 + i as f64 * 0.01;
        let got = interpolate_cubic(&up, x * UPSAMPLE as f64);
        let err = (Complex::new(got.re as f64, got.im as f64) - exact(x)).norm() / peak;
        worst = worst.max(err);
    }
    eprintln!(
        "compressed pulse: worst cubic error {:.2} dB of the peak (bound {:.2} dB)",
        20.0 * worst.log10(),
        20.0 * bound.log10()
    );
    assert!(
        worst <= bound,
        "compressed pulse: worst error {:.2} dB of the peak, bound {:.2} dB",
        20.0 * worst.log10(),
        20.0 * bound.log10()
    );
}

/// A tile of 16 × 16 pixels at 10 km, one pulse per along-track step, random-ish data.
/// Each pulse's constants with the f64 `X_c − P̂` they were formed from.
type Pulses = Vec<(PulseConsts, [f64; 3])>;

fn tile_case() -> (TilePixels, Pulses, Vec<Complex32>, Vec<f32>) {
    let mut px = TilePixels::default();
    for a in 0..16 {
        for b in 0..16 {
            // A height offset as on a DEM of slope 0.36 along track (the terrain scene's
            // steepest), keeping |δ| within the 7.0 m the bound is stated for.
            let (dx, dy) = (-2.0 + 0.25 * a as f64, -6.5 + 0.87 * b as f64);
            let dz = 0.36 * dx;
            px.dx.push(dx as f32);
            px.dy.push(dy as f32);
            px.dz.push(dz as f32);
            px.d2.push((dx * dx + dy * dy + dz * dz) as f32);
            px.valid.push(if (a + b) % 7 == 3 { 0.0 } else { 1.0 });
        }
    }
    let data: Vec<Complex32> = (0..400)
        .map(|i| {
            let f = i as f32;
            Complex32::new((0.37 * f).sin(), (0.11 * f).cos())
        })
        .collect();
    // Steps of 10⁻⁶, so that an entry either side of a rounding boundary does not matter.
    let table: Vec<f32> = (0..1024).map(|i| 1.0 - i as f32 * 1e-6).collect();
    let consts = (0..40)
        .map(|p| {
            let ax = -130.0 + 6.5 * p as f64;
            let ay = 8_660.254_037_844_386 + 0.013 * p as f64;
            let az = -5000.0;
            let rc2 = ax * ax + ay * ay + az * az;
            let rc = f64::sqrt(rc2);
            let consts = PulseConsts {
                u_centre: 0.0,
                ax: ax as f32,
                ay: ay as f32,
                az: az as f32,
                rc: rc as f32,
                rc2: rc2 as f32,
                inv_rc: (1.0 / rc) as f32,
                u_per_sin: 38.4,
                base: 190,
                pos_frac: 0.3 + 0.01 * p as f32,
                samples_per_m: 9.6,
                cycles_frac: -0.4 + 0.02 * p as f32,
                cycles_per_m: 64.0,
                last_tap: 396,
                table_scale: 511.5,
                range_series: sarmoco::focus::backprojection::fast::range_series_allowed(
                    rc, 7.0, 64.0,
                ),
                // Half the pulses with the quadratic weight, half with the table.
                weight_quadratic: if p % 2 == 0 {
                    sarmoco::focus::backprojection::fast::weight_quadratic(
                        &table,
                        38.4 * ax / rc,
                        38.4 * (2.0 + ax.abs() * 7.0 / rc) / (rc - 7.0),
                    )
                } else {
                    None
                },
            };
            (consts, [ax, ay, az])
        })
        .collect();
    (px, consts, data, table)
}

/// The AVX2 and AVX-512 paths are written out (`fast_avx2`, `fast_avx512`: FMAs, the range
/// series): each of their pixel-pulse terms is within the loop's 6·10⁻⁴ of the f64 sum, as the
/// portable one's is (`the_loop_follows_an_f64_evaluation_of_the_same_sum`), so over `P` pulses
/// the two sums differ by at most `2 · 6·10⁻⁴ · P`; the lobe counts are equal.
#[test]
fn every_simd_path_gives_the_portable_sums() {
    let (px, consts, data, table) = tile_case();
    let run = |path: SimdPath| {
        let n = px.dx.len();
        let (mut re, mut im, mut count) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (c, _) in &consts {
            accumulate_on(path, &px, c, &data, &table, &mut re, &mut im, &mut count);
        }
        (re, im, count)
    };
    assert!(
        consts
            .iter()
            .step_by(2)
            .all(|(c, _)| c.weight_quadratic.is_some()),
        "the case's even pulses do not take the quadratic weight"
    );
    let want = run(SimdPath::Portable);
    let formed: f32 = want.2.iter().sum();
    assert!(
        formed > 0.0 && want.0.iter().any(|&v| v != 0.0),
        "the case forms nothing"
    );
    for path in [SimdPath::Avx2, SimdPath::Avx512] {
        if !path.available() {
            eprintln!("{path:?}: not on this CPU");
            continue;
        }
        let got = run(path);
        assert_eq!(
            got.2, want.2,
            "{path:?}: lobe counts differ from the portable path"
        );
        let (mut worst, mut bound) = (0.0f64, 0.0f64);
        for i in 0..want.0.len() {
            let d = ((got.0[i] - want.0[i]) as f64).hypot((got.1[i] - want.1[i]) as f64);
            worst = worst.max(d);
            bound = bound.max(2.0 * 6e-4 * want.2[i] as f64);
            assert!(
                d <= 2.0 * 6e-4 * want.2[i] as f64,
                "{path:?}, pixel {i}: |sum − portable| = {d:.3e} over {} pulses",
                want.2[i]
            );
        }
        eprintln!(
            "{path:?}: worst |sum − portable| {worst:.2e} (bound {bound:.2e}, {formed} \
             pixel-pulses)"
        );
    }
}

/// The loop against the same sum in f64 (exact range, libm sin_cos, f64 Lagrange weights),
/// per pixel-pulse, with `|δ|` up to 7.0 m (a height offset included, as on a DEM): the error stays within the module doc's bound
/// for the phase, 6·10⁻⁴ of a unit sample, and its RMS is printed.
#[test]
fn the_loop_follows_an_f64_evaluation_of_the_same_sum() {
    for path in [SimdPath::Portable, SimdPath::Avx2, SimdPath::Avx512] {
        if path.available() {
            loop_against_f64(path);
        } else {
            eprintln!("{path:?}: not on this CPU");
        }
    }
}

fn loop_against_f64(path: SimdPath) {
    let (px, consts, data, table) = tile_case();
    let (mut worst, mut sum2, mut pairs) = (0.0f64, 0.0f64, 0usize);
    for (c, [ax, ay, az]) in &consts {
        let n = px.dx.len();
        let (mut re, mut im, mut count) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        accumulate_on(path, &px, c, &data, &table, &mut re, &mut im, &mut count);
        let rc = (ax * ax + ay * ay + az * az).sqrt();
        for i in 0..n {
            let (x, y) = (ax + px.dx[i] as f64, ay + px.dy[i] as f64);
            let z = az + px.dz[i] as f64;
            let r = (x * x + y * y + z * z).sqrt();
            let dr = r - rc;
            let u = c.u_per_sin as f64 * x / r;
            if u.abs() > 1.0 || px.valid[i] == 0.0 {
                assert_eq!(count[i], 0.0, "pixel {i}: counted outside the lobe");
                continue;
            }
            assert_eq!(count[i], 1.0, "pixel {i}: not counted inside the lobe");
            let entry = ((u + 1.0) * c.table_scale as f64).round() as usize;
            let w = table[entry.min(table.len() - 1)] as f64;
            let pos = c.base as f64 + c.pos_frac as f64 + dr * c.samples_per_m as f64;
            let s = interpolate_cubic(&data, pos);
            let phase = TAU * (c.cycles_frac as f64 + dr * c.cycles_per_m as f64);
            let z = num_complex::Complex::new(s.re as f64, s.im as f64)
                * num_complex::Complex::from_polar(w, phase);
            let err = ((re[i] as f64 - z.re).powi(2) + (im[i] as f64 - z.im).powi(2)).sqrt();
            worst = worst.max(err);
            sum2 += err * err;
            pairs += 1;
        }
    }
    let rms = (sum2 / pairs as f64).sqrt();
    eprintln!(
        "{path:?}: |fast − f64| per pixel-pulse over {pairs} pairs: worst {worst:.2e} ({:.1} dB), RMS \
         {rms:.2e} ({:.1} dB)",
        20.0 * worst.log10(),
        20.0 * rms.log10()
    );
    assert!(pairs > 1000, "only {pairs} pairs inside the lobe");
    assert!(
        worst < 6e-4,
        "{path:?}: worst error {worst:.2e}, bound 6e-4"
    );
}

/// The quadratic weight against the table it replaces, on the windows a user may set: where it
/// is accepted, built from the small table the loop uses (`QUADRATIC_TABLE` entries), it follows
/// the large table within 1.03 · 10⁻⁵ (the acceptance bound, measured at `D/2`, and
/// the cubic error's ratio of its largest value to that) at every node of the large table the
/// tile's pixels may reach; it is refused where the reach makes its error larger; and it is
/// accepted at the default scene's reach (`La/λ = 38.6`, a 4 m tile at 10 km), so the fast
/// loop uses it there.
#[test]
fn the_weight_quadratic_follows_the_table_or_is_refused() {
    use sarmoco::focus::backprojection::fast::QUADRATIC_TABLE;
    use sarmoco::focus::backprojection::fast::weight_quadratic;
    use sarmoco::numerics::window::Window;
    let n = 1usize << 15;
    for spec in [
        "uniform",
        "taylor:-35:4",
        "taylor:-60:6",
        "kaiser:2.5",
        "hamming",
        "hann",
    ] {
        let window = Window::parse(spec).unwrap();
        // `W_a(u/2) cos^{3/2} φ` at broadside with La/λ = 38.6 (the default scene's).
        let table_of = |n: usize| -> Vec<f32> {
            (0..n)
                .map(|i| {
                    let u = -1.0 + 2.0 * i as f64 / (n - 1) as f64;
                    let sin_phi = u / 38.6;
                    (window.weight(0.5 * u) * (1.0 - sin_phi * sin_phi).powf(0.75)) as f32
                })
                .collect()
        };
        let (table, small) = (table_of(n), table_of(QUADRATIC_TABLE));
        let scale = 0.5 * (n - 1) as f64;
        let (mut accepted, mut worst) = (0usize, 0.0f64);
        for k in 0..200 {
            let u_c = -0.995 + 0.00995 * k as f64;
            let reach = 38.6 * 2.0 / 10_000.0;
            let Some([u_e, w0, w1, w2]) = weight_quadratic(&small, u_c, reach) else {
                continue;
            };
            accepted += 1;
            let (lo, hi) = ((u_c - reach).max(-1.0), (u_c + reach).min(1.0));
            let (i_lo, i_hi) = (((lo + 1.0) * scale) as usize, ((hi + 1.0) * scale) as usize);
            for (i, &t) in table
                .iter()
                .enumerate()
                .take(i_hi.min(n - 1) + 1)
                .skip(i_lo)
            {
                let d = i as f64 / scale - 1.0 - u_e as f64;
                let q = w0 as f64 + w1 as f64 * d + w2 as f64 * d * d;
                worst = worst.max((q - t as f64).abs());
            }
        }
        eprintln!(
            "{spec}: quadratic accepted at {accepted} of 200 tile centres, worst {worst:.2e}"
        );
        assert!(
            worst < 1.03e-5 + 1e-7,
            "{spec}: the quadratic is {worst:.3e} off the table where it was accepted"
        );
        assert!(
            accepted >= 190,
            "{spec}: accepted at only {accepted} of 200 tile centres at the default reach"
        );
        // A reach of a whole lobe: no quadratic follows a window over it.
        assert!(
            spec == "uniform" || weight_quadratic(&small, 0.3, 0.5).is_none(),
            "{spec}: a quadratic accepted over half the lobe"
        );
    }
}
