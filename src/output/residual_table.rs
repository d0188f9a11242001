//! # The report's table of predicted MoCo residuals
//!
//! Per target: its height, the residual MoCo phase predicted there along the strategy's track
//! at the processor's DEM (RMS and peak over the aperture, constant and linear terms removed),
//! and the peak loss and azimuth IRW that residual predicts (`quality::moco_residual`) and the
//! azimuth PSLR of the exact response through the processor's pixels
//! (`quality::pixel_response`), beside the measured ones.

use crate::quality::TargetQuality;
use std::fmt::Write;

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_string(), |v| format!("{v:.digits$}"))
}

/// The Markdown table for one strategy's targets; empty when none carries a prediction.
pub fn markdown(targets: &[TargetQuality], dem: &str) -> String {
    if targets
        .iter()
        .all(|q| q.predicted_moco_residual_rad.is_none())
    {
        return String::new();
    }
    let mut md = String::new();
    let _ = writeln!(
        md,
        "\nMoCo residual predicted at each target (processor's DEM: {dem}; constant and linear \
         terms removed, they do not defocus):\n"
    );
    let _ = writeln!(
        md,
        "| target | height (m) | residual RMS (rad) | residual peak (rad) | predicted peak loss \
         (dB) | measured peak loss (dB) | predicted IRW az (m) | measured IRW az (m) | predicted \
         PSLR az (dB) | measured PSLR az (dB) |"
    );
    let _ = writeln!(md, "|---|---|---|---|---|---|---|---|---|---|");
    for q in targets {
        let r = q.predicted_moco_residual_rad;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            q.name,
            opt(q.height_m, 1),
            opt(r.map(|r| r.rms), 3),
            opt(r.map(|r| r.peak), 3),
            opt(q.predicted_peak_loss_db, 2),
            opt(q.peak_loss_db, 2),
            opt(q.predicted_irw_azimuth_m, 4),
            opt(q.irw_azimuth_m, 4),
            opt(q.predicted_pslr_azimuth_db, 2),
            opt(q.pslr_azimuth_db, 2),
        );
    }
    md
}
