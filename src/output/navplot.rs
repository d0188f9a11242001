//! # Navigation figures: the seed paper's Figs. 4–6
//!
//! Serialises the navigation stage for a reader (MODEL.md §1, §4, §5): the true deviation from
//! the nominal track against what the IMU, GEOSTAR (with the altimeter), the least-squares
//! fused IMU+GEOSTAR track and the Kalman/RTS track (`imu+geostar-rts`) believe, each
//! estimate's error, and the RTS smoother's own ±1σ.
//!
//! - Deviations are from the nominal track `(v t, 0, H)` (MODEL.md §2): `x − v t`, `y`, `z − H`.
//! - The PNG (1600×1600, plotters bitmap backend, text in the bundled DejaVu Sans) has four
//!   panels: cross-track deviations (the paper's figures in one), cross-track errors of every
//!   estimate, the cross-track errors of the two fused estimates at their own scale with the
//!   RTS ±1σ band, and vertical errors (IMU and fused, with the band).
//! - CSV columns: `t_s`, then `truth_`, `imu_`, `geostar_`, `fused_` (least squares) and `rts_`
//!   deviations `dx_m`, `dy_m`, `dz_m`, then the RTS 1σ `rts_sigma_x_m`, `rts_sigma_y_m`,
//!   `rts_sigma_z_m`.
//! - Files are written to a temporary name in the target directory and renamed, so a reader
//!   never sees a half-written file.
//! - With `geostar.model = "rdss"`, [`write_geostar_png`] draws GEOSTAR's fixes alone
//!   (`geostar_fixes.png`): the x and y fix errors against time inside their predicted ±1σ,
//!   and the x–y scatter of the errors with the predicted 1σ and 2σ ellipses of the mean
//!   covariance (the RDSS error is anisotropic and correlated).
//! - This module only serialises; it computes nothing the other stages do not.

use super::plotstyle::{FONT_NAME, draw_legend, register_font};
use crate::navigation::Navigated;
use crate::scene::{Navigation, Scene};
use crate::trajectory::Track;
use plotters::prelude::*;
use std::path::Path;

const WIDTH_PX: u32 = 1600;
const HEIGHT_PX: u32 = 1600;

/// The series of the navigation figure: deviations from nominal, per axis x, y, z, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct NavigationPlot {
    pub title: String,
    pub t_s: Vec<f64>,
    pub truth_m: [Vec<f64>; 3],
    pub imu_m: [Vec<f64>; 3],
    pub geostar_m: [Vec<f64>; 3],
    pub fused_m: [Vec<f64>; 3],
    /// The Kalman/RTS track's deviations and its reported 1σ per axis.
    pub rts_m: [Vec<f64>; 3],
    pub rts_sigma_m: [Vec<f64>; 3],
}

impl NavigationPlot {
    /// The figure of one navigation run of `scene` (its seed): truth against the IMU,
    /// GEOSTAR, least-squares and Kalman/RTS estimates, which `navigated` must hold.
    pub fn from_navigated(scene: &Scene, navigated: &Navigated) -> Result<Self, String> {
        let estimate = |s: Navigation| {
            navigated
                .estimates
                .iter()
                .find(|(k, _, _)| *k == s)
                .map(|(_, e, _)| e)
                .ok_or_else(|| format!("the navigation figure needs the {s} estimate"))
        };
        let rts = estimate(Navigation::ImuGeostarRts)?;
        let rts_sigma_m = rts
            .sigma_m
            .as_ref()
            .ok_or("the Kalman/RTS estimate reported no 1σ")?;
        Self::from_tracks(
            &format!(
                "{}: true cross-track motion against IMU, GEOSTAR, IMU+GEOSTAR and Kalman/RTS (seed {})",
                scene.name, scene.seed
            ),
            &navigated.truth,
            &estimate(Navigation::Imu)?.track,
            &estimate(Navigation::Geostar)?.track,
            &estimate(Navigation::ImuGeostar)?.track,
            &rts.track,
            rts_sigma_m,
            scene.platform.speed_mps,
            scene.platform.altitude_m,
        )
    }

    /// Deviations from nominal of five tracks sampled at the same times, and the RTS 1σ.
    #[allow(clippy::too_many_arguments)]
    pub fn from_tracks(
        title: &str,
        truth: &Track,
        imu: &Track,
        geostar: &Track,
        fused: &Track,
        rts: &Track,
        rts_sigma_m: &[[f64; 3]],
        speed_mps: f64,
        altitude_m: f64,
    ) -> Result<Self, String> {
        if rts_sigma_m.len() != truth.t_s.len() {
            return Err(format!(
                "navigation plot: {} RTS σ values for the truth's {} times",
                rts_sigma_m.len(),
                truth.t_s.len()
            ));
        }
        for (name, tr) in [
            ("imu", imu),
            ("geostar", geostar),
            ("fused", fused),
            ("rts", rts),
        ] {
            if tr.t_s != truth.t_s || tr.position_m.len() != truth.position_m.len() {
                return Err(format!(
                    "navigation plot: the {name} track is not sampled at the truth's {} times",
                    truth.t_s.len()
                ));
            }
        }
        let dev = |tr: &Track| -> [Vec<f64>; 3] {
            let mut out = [vec![], vec![], vec![]];
            for (&t, p) in tr.t_s.iter().zip(&tr.position_m) {
                out[0].push(p[0] - speed_mps * t);
                out[1].push(p[1]);
                out[2].push(p[2] - altitude_m);
            }
            out
        };
        Ok(Self {
            title: title.to_string(),
            t_s: truth.t_s.clone(),
            truth_m: dev(truth),
            imu_m: dev(imu),
            geostar_m: dev(geostar),
            fused_m: dev(fused),
            rts_m: dev(rts),
            rts_sigma_m: std::array::from_fn(|k| rts_sigma_m.iter().map(|s| s[k]).collect()),
        })
    }

    fn check(&self) -> Result<(), String> {
        let n = self.t_s.len();
        if n < 2 {
            return Err(format!("navigation plot needs at least 2 times, got {n}"));
        }
        for (name, series) in [
            ("truth", &self.truth_m),
            ("imu", &self.imu_m),
            ("geostar", &self.geostar_m),
            ("fused", &self.fused_m),
            ("rts", &self.rts_m),
            ("rts sigma", &self.rts_sigma_m),
        ] {
            for (axis, s) in series.iter().enumerate() {
                if s.len() != n {
                    return Err(format!(
                        "navigation plot: {name} axis {axis} has {} values for {n} times",
                        s.len()
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The columns of `navigation.csv`.
const NAVIGATION_COLUMNS: [&str; 19] = [
    "t_s",
    "truth_dx_m",
    "truth_dy_m",
    "truth_dz_m",
    "imu_dx_m",
    "imu_dy_m",
    "imu_dz_m",
    "geostar_dx_m",
    "geostar_dy_m",
    "geostar_dz_m",
    "fused_dx_m",
    "fused_dy_m",
    "fused_dz_m",
    "rts_dx_m",
    "rts_dy_m",
    "rts_dz_m",
    "rts_sigma_x_m",
    "rts_sigma_y_m",
    "rts_sigma_z_m",
];

/// Writes the deviations as CSV, one row per time (header in the module's brief), numbers in
/// `{}` form.
pub fn write_navigation_csv(path: &Path, data: &NavigationPlot) -> Result<(), String> {
    data.check()?;
    // The shared writer streams to `.NAME.partial-PID`, renames, and cleans stale partials.
    super::write_atomic_with(path, |w| {
        let mut out = super::products::csv_writer(w);
        out.write_record(NAVIGATION_COLUMNS)?;
        let series = [
            &data.truth_m,
            &data.imu_m,
            &data.geostar_m,
            &data.fused_m,
            &data.rts_m,
            &data.rts_sigma_m,
        ];
        for (i, t) in data.t_s.iter().enumerate() {
            let values = series
                .iter()
                .flat_map(|s| s.iter().map(move |axis| axis[i]));
            out.write_record(std::iter::once(*t).chain(values).map(|v| v.to_string()))?;
        }
        out.flush()
    })
    .map_err(|e| e.to_string())
}

/// Lowest and highest value over several series, padded by 5 %.
fn range_of(series: &[&[f64]]) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &v in s.iter().filter(|v| v.is_finite()) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-3);
    (lo - pad, hi + pad)
}

pub(super) type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

pub(super) struct Curve<'a> {
    pub label: &'a str,
    pub values: Vec<f64>,
    pub color: RGBColor,
    pub width: u32,
}

/// A shaded band between two series (the RTS ±1σ), drawn under the curves.
pub(super) struct Band<'a> {
    label: &'a str,
    lower: Vec<f64>,
    upper: Vec<f64>,
    color: RGBColor,
}

pub(super) fn draw_panel(
    area: &Area<'_>,
    title: &str,
    y_label: &str,
    t_s: &[f64],
    band: Option<&Band<'_>>,
    curves: &[Curve<'_>],
) -> Result<(), String> {
    let mut series: Vec<&[f64]> = curves.iter().map(|c| c.values.as_slice()).collect();
    if let Some(b) = band {
        series.push(&b.lower);
        series.push(&b.upper);
    }
    let (y0, y1) = range_of(&series);
    let (t0, t1) = (t_s[0], t_s[t_s.len() - 1]);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT_NAME, 26))
        .margin(12)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(t0..t1, y0..y1)
        .map_err(|e| format!("drawing {title}: {e}"))?;
    chart
        .configure_mesh()
        .x_desc("time t (s)")
        .y_desc(y_label)
        .label_style((FONT_NAME, 18))
        .axis_desc_style((FONT_NAME, 20))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| format!("drawing {title}: {e}"))?;
    if let Some(b) = band {
        let fill = b.color.mix(0.35).filled();
        let outline: Vec<(f64, f64)> = t_s
            .iter()
            .copied()
            .zip(b.upper.iter().copied())
            .chain(t_s.iter().copied().zip(b.lower.iter().copied()).rev())
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(outline, fill)))
            .map_err(|e| format!("drawing {title}: {e}"))?
            .label(b.label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 7), (x + 32, y + 7)], fill));
    }
    for c in curves {
        let style = ShapeStyle::from(c.color).stroke_width(c.width);
        chart
            .draw_series(LineSeries::new(
                t_s.iter().copied().zip(c.values.iter().copied()),
                style,
            ))
            .map_err(|e| format!("drawing {title}: {e}"))?
            .label(c.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 32, y)], style));
    }
    draw_legend(&mut chart).map_err(|e| format!("drawing {title}: {e}"))?;
    Ok(())
}

/// Renders GEOSTAR's fix errors (module docs) as a 1600×1200 PNG.
pub fn write_geostar_png(
    path: &Path,
    title: &str,
    g: &crate::sensors::GeostarSummary,
) -> Result<(), String> {
    let n = g.t_s.len();
    if n < 2 || g.error_m.len() != n || g.sigma_m.len() != n {
        return Err(format!(
            "GEOSTAR plot: {n} times, {} errors, {} σ values: need equal counts of at least 2",
            g.error_m.len(),
            g.sigma_m.len()
        ));
    }
    register_font()?;
    let (w, h) = (WIDTH_PX, 1200u32);
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root
            .titled(title, (FONT_NAME, 28))
            .map_err(|e| e.to_string())?;
        let (left, right) = root.split_horizontally(w * 5 / 8);
        let rows = left.split_evenly((2, 1));
        let band_c = RGBColor(170, 200, 235);
        let err_c = RGBColor(31, 119, 180);
        for (axis, name) in [(0, "x (along track)"), (1, "y (cross-track)")] {
            let sigma: Vec<f64> = g.sigma_m.iter().map(|s| s[axis]).collect();
            draw_panel(
                &rows[axis],
                &format!("GEOSTAR {name} fix error, with the predicted ±1σ"),
                &format!("{} error (m)", ["x", "y"][axis]),
                &g.t_s,
                Some(&Band {
                    label: "predicted ±1σ",
                    lower: sigma.iter().map(|s| -s).collect(),
                    upper: sigma,
                    color: band_c,
                }),
                &[Curve {
                    label: "fix − truth",
                    values: g.error_m.iter().map(|e| e[axis]).collect(),
                    color: err_c,
                    width: 2,
                }],
            )?;
        }
        // Scatter with the ellipses of the flight's mean predicted covariance.
        let [sx, sy] = g.predicted_std_m;
        let cxy = g.predicted_correlation * sx * sy;
        let ellipse = |k: f64| -> Vec<(f64, f64)> {
            // Cholesky of [[sx², cxy], [cxy, sy²]] maps the unit circle onto the 1σ ellipse.
            let l11 = sx;
            let l21 = if sx > 0.0 { cxy / sx } else { 0.0 };
            let l22 = (sy * sy - l21 * l21).max(0.0).sqrt();
            (0..=200)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / 200.0;
                    let (c, s) = (a.cos(), a.sin());
                    (k * l11 * c, k * (l21 * c + l22 * s))
                })
                .collect()
        };
        let e2 = ellipse(2.0);
        let reach = g
            .error_m
            .iter()
            .flat_map(|e| [e[0].abs(), e[1].abs()])
            .chain(e2.iter().flat_map(|p| [p.0.abs(), p.1.abs()]))
            .filter(|v| v.is_finite())
            .fold(1e-3f64, f64::max)
            * 1.05;
        let mut chart = ChartBuilder::on(&right)
            .caption(
                "x–y fix errors and predicted 1σ, 2σ ellipses",
                (FONT_NAME, 24),
            )
            .margin(12)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(-reach..reach, -reach..reach)
            .map_err(|e| format!("drawing the GEOSTAR scatter: {e}"))?;
        chart
            .configure_mesh()
            .x_desc("x error (m)")
            .y_desc("y error (m)")
            .label_style((FONT_NAME, 18))
            .axis_desc_style((FONT_NAME, 20))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(|e| format!("drawing the GEOSTAR scatter: {e}"))?;
        chart
            .draw_series(
                g.error_m
                    .iter()
                    .map(|e| Circle::new((e[0], e[1]), 3, err_c.mix(0.6).filled())),
            )
            .map_err(|e| format!("drawing the GEOSTAR scatter: {e}"))?;
        for (k, label) in [(1.0, "predicted 1σ"), (2.0, "predicted 2σ")] {
            let style =
                ShapeStyle::from(RGBColor(214, 39, 40)).stroke_width(if k == 1.0 { 3 } else { 2 });
            chart
                .draw_series(std::iter::once(PathElement::new(ellipse(k), style)))
                .map_err(|e| format!("drawing the GEOSTAR scatter: {e}"))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 32, y)], style));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT_NAME, 18))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| format!("drawing the GEOSTAR scatter: {e}"))?;
        root.present().map_err(|e| e.to_string())?;
    }
    super::write_rgb_png(path, w as usize, h as usize, buffer).map_err(|e| e.to_string())
}

/// Renders the navigation figure as a PNG.
pub fn write_navigation_png(path: &Path, data: &NavigationPlot) -> Result<(), String> {
    data.check()?;
    register_font()?;
    let (w, h) = (WIDTH_PX, HEIGHT_PX);
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let root = root
            .titled(&data.title, (FONT_NAME, 30))
            .map_err(|e| e.to_string())?;
        let panels = root.split_evenly((4, 1));
        let truth_c = RGBColor(0, 0, 0);
        let imu_c = RGBColor(214, 39, 40);
        let geostar_c = RGBColor(120, 160, 220);
        let fused_c = RGBColor(44, 160, 44);
        let rts_c = RGBColor(148, 103, 189);
        let band_c = RGBColor(197, 176, 213);
        // The band is the smoother's ±1σ about zero: its error curve should stay inside it
        // about 68 % of the time.
        let rts_band = |axis: usize| Band {
            label: "Kalman/RTS ±1σ (its own)",
            lower: data.rts_sigma_m[axis].iter().map(|s| -s).collect(),
            upper: data.rts_sigma_m[axis].clone(),
            color: band_c,
        };
        let err = |est: &[Vec<f64>; 3], axis: usize| -> Vec<f64> {
            est[axis]
                .iter()
                .zip(&data.truth_m[axis])
                .map(|(e, t)| e - t)
                .collect()
        };
        let ls_curve = |axis: usize, label| Curve {
            label,
            values: err(&data.fused_m, axis),
            color: fused_c,
            width: 3,
        };
        let rts_curve = |axis: usize, label| Curve {
            label,
            values: err(&data.rts_m, axis),
            color: rts_c,
            width: 2,
        };
        // Noisy GEOSTAR first and fused last, so the fused track lies visibly on the truth.
        draw_panel(
            &panels[0],
            "Cross-track deviation from the nominal track (paper Figs. 4–6)",
            "y deviation (m)",
            &data.t_s,
            None,
            &[
                Curve {
                    label: "GEOSTAR",
                    values: data.geostar_m[1].clone(),
                    color: geostar_c,
                    width: 1,
                },
                Curve {
                    label: "IMU",
                    values: data.imu_m[1].clone(),
                    color: imu_c,
                    width: 2,
                },
                Curve {
                    label: "truth",
                    values: data.truth_m[1].clone(),
                    color: truth_c,
                    width: 4,
                },
                Curve {
                    label: "IMU+GEOSTAR (fused)",
                    values: data.fused_m[1].clone(),
                    color: fused_c,
                    width: 2,
                },
            ],
        )?;
        draw_panel(
            &panels[1],
            "Cross-track error of each estimate (estimate − truth)",
            "y error (m)",
            &data.t_s,
            None,
            &[
                Curve {
                    label: "GEOSTAR",
                    values: err(&data.geostar_m, 1),
                    color: geostar_c,
                    width: 1,
                },
                Curve {
                    label: "IMU",
                    values: err(&data.imu_m, 1),
                    color: imu_c,
                    width: 2,
                },
                ls_curve(1, "IMU+GEOSTAR (least squares)"),
                rts_curve(1, "IMU+GEOSTAR (Kalman/RTS)"),
            ],
        )?;
        draw_panel(
            &panels[2],
            "Cross-track error of the fused estimates, with the RTS smoother's ±1σ",
            "y error (m)",
            &data.t_s,
            Some(&rts_band(1)),
            &[
                ls_curve(1, "IMU+GEOSTAR (least squares)"),
                rts_curve(1, "IMU+GEOSTAR (Kalman/RTS)"),
            ],
        )?;
        draw_panel(
            &panels[3],
            "Vertical error of the IMU and the fused estimates (the altimeter alone is off this \
             scale)",
            "z error (m)",
            &data.t_s,
            Some(&rts_band(2)),
            &[
                Curve {
                    label: "IMU",
                    values: err(&data.imu_m, 2),
                    color: imu_c,
                    width: 2,
                },
                ls_curve(2, "IMU+altimeter (least squares)"),
                rts_curve(2, "IMU+altimeter (Kalman/RTS)"),
            ],
        )?;
        root.present().map_err(|e| e.to_string())?;
    }
    super::write_rgb_png(path, w as usize, h as usize, buffer).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fusion::{FusionConfig, SensorModel, estimate};
    use crate::numerics::sampling::pulse_times_s;
    use crate::scene::{AltimeterConfig, GeostarConfig, ImuConfig, Navigation, RandomKind};
    use crate::sensors::simulate;
    use crate::trajectory::TrueTrajectory;
    use std::fs;

    /// The seed scenario's figure, rendered where a reader can look at it.
    fn seed_plot() -> NavigationPlot {
        let model = crate::scene::seed_model();
        let truth = TrueTrajectory::new(&model, 150.0, 5000.0, 30.0, 0).unwrap();
        let imu = ImuConfig {
            rate_hz: 50.0,
            systematic_m: [[0.0; 3], [0.0, 0.1, 0.01], [0.0; 3]],
            random_std_m: 0.1,
            random_kind: RandomKind::GaussMarkov,
            random_correlation_s: 10.0,
            inertial: None,
        };
        let g = GeostarConfig {
            rate_hz: 5.0,
            variance_m2: 10.0,
        };
        let a = AltimeterConfig {
            rate_hz: 5.0,
            std_m: 1.0,
        };
        // Seed 3 is typical: its fused cross-track RMS is 0.45 m, the Monte Carlo value.
        let nav = simulate(&truth, 30.0, &imu, &g, &a, 3).unwrap();
        let t = pulse_times_s(18_001, 600.0);
        let full = |s| {
            let config = FusionConfig {
                degree: 2,
                sensors: SensorModel::new(&imu, &g, &a),
            };
            estimate(s, &nav, &t, 150.0, 5000.0, &config).unwrap()
        };
        let est = |s| full(s).track;
        let rts = full(Navigation::ImuGeostarRts);
        NavigationPlot::from_tracks(
            "Seed scenario (seed 3): IMU 50 Hz, GEOSTAR 5 Hz (10 m²), altimeter 5 Hz (1 m), \
             quadratic fit and Kalman/RTS",
            &truth.sample(&t),
            &est(Navigation::Imu),
            &est(Navigation::Geostar),
            &est(Navigation::ImuGeostar),
            &rts.track,
            rts.sigma_m.as_ref().unwrap(),
            150.0,
            5000.0,
        )
        .unwrap()
    }

    #[test]
    fn writes_png_and_csv_for_the_seed_scenario() {
        let dir = std::env::temp_dir().join("sarmoco_navplot_test");
        fs::create_dir_all(&dir).unwrap();
        let data = seed_plot();
        let png = dir.join("seed_navigation.png");
        let csv = dir.join("seed_navigation.csv");
        write_navigation_png(&png, &data).unwrap();
        write_navigation_csv(&csv, &data).unwrap();
        println!("wrote {} and {}", png.display(), csv.display());
        let img = image::open(&png).unwrap();
        assert_eq!((img.width(), img.height()), (WIDTH_PX, HEIGHT_PX));
        let text = fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "t_s,truth_dx_m,truth_dy_m,truth_dz_m,imu_dx_m,imu_dy_m,imu_dz_m,geostar_dx_m,\
             geostar_dy_m,geostar_dz_m,fused_dx_m,fused_dy_m,fused_dz_m,rts_dx_m,rts_dy_m,\
             rts_dz_m,rts_sigma_x_m,rts_sigma_y_m,rts_sigma_z_m"
        );
        assert_eq!(lines.count(), data.t_s.len());
        // No temporary file is left behind.
        let leftovers: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".partial-"))
            .collect();
        assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    }

    #[test]
    fn mismatched_series_are_refused() {
        let mut data = seed_plot();
        data.fused_m[1].pop();
        let dir = std::env::temp_dir().join("sarmoco_navplot_test");
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bad.csv");
        let err = write_navigation_csv(&path, &data).unwrap_err();
        assert!(err.contains("fused"), "{err}");
        assert!(!path.exists());
    }
}
