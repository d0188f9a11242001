//! # The sweep's figures: its headline metrics as plain data for [`crate::output::sweepplot`]
//!
//! One figure per headline metric: azimuth IRW, azimuth PSLR, azimuth peak offset, peak loss
//! and the navigation RMS (cross-track and LOS; with `--nav-only` the y, z and LOS RMS). The
//! azimuth IRW and the peak loss also draw what each target's predicted MoCo residual implies,
//! one `S (predicted)` line per strategy ([`predicted_of`]). Along x the
//! first varied key; each strategy's mean over seeds (of the per-seed target mean, see
//! [`super::summary`]) with its 95 % CI. With more varied keys there is one panel per value
//! (combination) of the other keys, in grid order, at most [`MAX_PANELS`].

use super::Plan;
use super::summary::Summary;
use crate::output::sweepplot::{Interval, Panel, SweepFigure};

/// Panels drawn at most; a larger grid draws its first ones.
pub const MAX_PANELS: usize = 24;

/// The metrics plotted, with their axis labels.
pub fn plotted_metrics(nav_only: bool) -> Vec<(&'static str, &'static str)> {
    let mut m = Vec::new();
    if !nav_only {
        m.extend([
            ("irw_azimuth_m", "azimuth IRW (m)"),
            ("pslr_azimuth_db", "azimuth PSLR (dB)"),
            ("peak_offset_azimuth_m", "azimuth peak offset (m)"),
            ("peak_loss_db", "peak loss (dB)"),
        ]);
    }
    m.push(("nav_rms_error_y_m", "cross-track (y) nav RMS error (m)"));
    if nav_only {
        m.push(("nav_rms_error_z_m", "vertical (z) nav RMS error (m)"));
    }
    m.push((
        "nav_rms_error_los_m",
        "LOS nav RMS error at the reference range (m)",
    ));
    m
}

/// The prediction drawn beside a measured metric, if the report has one: the peak loss and
/// the azimuth IRW that each target's predicted MoCo residual implies (MODEL.md §6,
/// [`crate::quality::moco_residual`]). Each strategy then has a second line, `S (predicted)`.
pub fn predicted_of(metric: &str) -> Option<&'static str> {
    match metric {
        "peak_loss_db" => Some("predicted_peak_loss_db"),
        "irw_azimuth_m" => Some("predicted_irw_azimuth_m"),
        _ => None,
    }
}

/// The figures of a sweep: `(file name, figure)` per plotted metric.
pub fn figures(plan: &Plan, summary: &Summary) -> Vec<(String, SweepFigure)> {
    plotted_metrics(plan.nav_only)
        .into_iter()
        .map(|(metric, label)| {
            (
                format!("sweep_{metric}.png"),
                figure(plan, summary, metric, label),
            )
        })
        .collect()
}

fn figure(plan: &Plan, summary: &Summary, metric: &str, label: &str) -> SweepFigure {
    let x_values: Vec<String> = plan
        .vary
        .first()
        .map_or_else(|| vec!["scene".to_string()], |v| v.values.clone());
    let n_first = x_values.len();
    // Combination c = i · P + p: the first key (index i) varies slowest.
    let n_panels = (plan.combinations() / n_first).max(1);
    let panels = (0..n_panels.min(MAX_PANELS))
        .map(|p| {
            let combos: Vec<usize> = (0..n_first).map(|i| i * n_panels + p).collect();
            let title = if plan.vary.len() > 1 {
                let values = plan.values_of(combos[0]);
                plan.vary[1..]
                    .iter()
                    .zip(&values[1..])
                    .map(|(v, x)| format!("{} = {x}", v.key))
                    .collect::<Vec<_>>()
                    .join(", ")
            } else {
                String::new()
            };
            let series = |m: &str| {
                plan.strategies
                    .iter()
                    .map(|s| {
                        combos
                            .iter()
                            .map(|&c| {
                                summary.get(c, s, m).map(|st| Interval {
                                    mean: st.mean,
                                    low: st.ci95_low.unwrap_or(st.mean),
                                    high: st.ci95_high.unwrap_or(st.mean),
                                })
                            })
                            .collect::<Vec<_>>()
                    })
                    .collect::<Vec<_>>()
            };
            let mut values = series(metric);
            if let Some(p) = predicted_of(metric) {
                values.extend(series(p));
            }
            Panel { title, values }
        })
        .collect();
    SweepFigure {
        title: format!(
            "{}: {label}, mean over {} seeds with 95 % CI",
            plan.scene, plan.seeds
        ),
        metric: metric.to_string(),
        y_label: label.to_string(),
        x_key: plan.vary.first().map(|v| v.key.clone()),
        x_values,
        strategies: plan
            .strategies
            .iter()
            .cloned()
            .chain(
                predicted_of(metric)
                    .into_iter()
                    .flat_map(|_| plan.strategies.iter().map(|s| format!("{s} (predicted)"))),
            )
            .collect(),
        panels,
    }
}
