//! # `image_quality` in `report.json`, and the extended scene's extra files
//!
//! For scenes with surfaces (`pipeline::extended`): each strategy's `image_quality` object
//! (`coherence`, `coherence_windows`, `nmse_db`, `entropy`, `contrast`, `sharpness_ratio`,
//! the `coherence_window`, all over the surfaces' footprint, and per point target its
//! `clutter_db` and `scr_db`), the reference SLC
//! `slc_reference.npy` with `slc_reference.json`, and a coherence map `coherence_S.png` per
//! strategy (grey level 255·γ per window, black outside the footprint and where a window has
//! no energy). Only
//! serialises what `quality::image_domain` measured.

use super::products::ReferenceDomain;
use super::{OutputError, npy, products, write_rgb_png};
use crate::focus::ImageGrid;
use crate::pipeline::RunResult;
use crate::quality::Measurement;
use crate::quality::image_domain::ImageQuality;
use crate::scene::Scene;
use serde::Serialize;
use std::path::Path;

/// One strategy's image-domain scores.
#[derive(Debug, Clone, Serialize)]
pub struct ImageQualityReport {
    pub coherence: Option<f64>,
    /// Windows inside the footprint that the mean coherence is over.
    pub coherence_windows: usize,
    pub coherence_window: [usize; 2],
    pub nmse_db: Option<f64>,
    pub entropy: Option<f64>,
    pub contrast: Option<f64>,
    pub sharpness_ratio: Option<f64>,
    pub reflectors: Vec<ReflectorClutter>,
}

/// A point target over clutter: the reference's clutter level about it and the strategy's
/// measured peak over it.
#[derive(Debug, Clone, Serialize)]
pub struct ReflectorClutter {
    pub name: String,
    pub clutter_db: Option<f64>,
    pub scr_db: Option<f64>,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Strategy `i`'s `image_quality`, for scenes with surfaces.
pub fn for_strategy(scene: &Scene, result: &RunResult, i: usize) -> Option<ImageQualityReport> {
    let e = result.extended.as_ref()?;
    let q = e.image_quality.get(i)?;
    let s = &result.strategies[i];
    Some(report_of(
        q,
        scene.coherence_window,
        &s.measurements,
        &e.clutter_db,
    ))
}

/// The `image_quality` object of one image: its scores against the reference `q`, and each
/// point target's clutter level (`clutter_db`, from the reference, in `measurements`' order)
/// and signal-to-clutter ratio (its measured peak over that level). `run` and
/// `score --reference` both build it here.
pub fn report_of(
    q: &ImageQuality,
    coherence_window: [usize; 2],
    measurements: &[Measurement],
    clutter_db: &[Option<f64>],
) -> ImageQualityReport {
    let reflectors = measurements
        .iter()
        .zip(clutter_db)
        .map(|(m, c)| ReflectorClutter {
            name: m.quality.name.clone(),
            clutter_db: *c,
            scr_db: m
                .quality
                .peak_db
                .zip(*c)
                .map(|(p, c)| p - c)
                .filter(|v| v.is_finite()),
        })
        .collect();
    ImageQualityReport {
        coherence: q.coherence,
        coherence_windows: q.coherence_windows,
        coherence_window,
        nmse_db: q.nmse_db,
        entropy: finite(q.entropy),
        contrast: finite(q.contrast),
        sharpness_ratio: q.sharpness_ratio,
        reflectors,
    }
}

/// The reference's `image_domain` (`products::reference`): the scene's coherence window and
/// its surfaces' footprints on `grid`.
pub fn reference_domain(scene: &Scene, grid: &ImageGrid) -> ReferenceDomain {
    ReferenceDomain {
        coherence_window: scene.coherence_window,
        footprints: crate::pipeline::extended::footprints(scene, grid),
    }
}

/// Writes `slc_reference.npy`, `slc_reference.json` and, with images, `coherence_S.png`.
/// Returns (strategy or `reference`, kind, file name) for the report's file lists.
pub fn write_files(
    out: &Path,
    scene: &Scene,
    result: &RunResult,
    images: bool,
) -> Result<Vec<(String, String, String)>, OutputError> {
    let Some(e) = &result.extended else {
        return Ok(Vec::new());
    };
    let mut files = Vec::new();
    let r = &e.reference;
    npy::write_complex64(
        &out.join(products::SLC_REFERENCE_NPY),
        &[r.grid.n_az, r.grid.n_rg],
        &r.data,
    )?;
    let meta = products::SlcMeta::of_scene(
        scene,
        "reference",
        r.grid,
        products::SLC_REFERENCE_NPY,
        None,
    );
    products::write_reference_json(
        &out.join(products::SLC_REFERENCE_JSON),
        &meta,
        &reference_domain(scene, &r.grid),
    )?;
    files.push((
        "reference".into(),
        "slc".into(),
        products::SLC_REFERENCE_NPY.into(),
    ));
    files.push((
        "reference".into(),
        "slc_grid".into(),
        products::SLC_REFERENCE_JSON.into(),
    ));
    if images {
        for (s, q) in result.strategies.iter().zip(&e.image_quality) {
            let [h, w] = q.map_shape;
            if h == 0 || w == 0 {
                continue;
            }
            // Rows along track go down the picture, as in the SLC images.
            let rgb: Vec<u8> = q
                .coherence_map
                .iter()
                .flat_map(|&g| {
                    let v = if g.is_finite() {
                        (255.0 * g.clamp(0.0, 1.0)).round() as u8
                    } else {
                        0
                    };
                    [v, v, v]
                })
                .collect();
            let name = format!("coherence_{}.png", s.name.replace('/', "_"));
            write_rgb_png(&out.join(&name), w, h, rgb)?;
            files.push((s.name.clone(), "coherence".into(), name));
        }
    }
    Ok(files)
}
