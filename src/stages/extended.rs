//! # Extended scenes through the stages: the scatterer set, the reference, `score --reference`
//!
//! `run` forms an extended scene's motion-free reference once and scores every strategy
//! against it (`pipeline::extended`, README "Extended scenes"). Through files:
//! - [`simulate_files`]: `simulate` of a scene with surfaces also writes
//!   - `scatterers.npy`, every scatterer the echo summed (point targets included), float64
//!     `[N, 5]`: `x_m, y_m, z_m, amplitude_re, amplitude_im`, in the echo's order (sorted by
//!     `x`). The map and seed in `raw.json` regenerate them; this is the set itself, for other
//!     tools;
//!   - the reference, `slc_reference.npy` with `slc_reference.json`
//!     (`output::products::reference`: its grid, and the coherence window and footprints
//!     that the scores are taken over).
//! - [`image_quality`]: `score --reference` scores an image against it, with the same
//!   functions as `run` (`quality::image_domain::score` and `clutter_db`,
//!   `output::image_quality::report_of`), so the `image_quality` object is `run`'s to the
//!   last digit.

use super::StageError;
use super::checks;
use crate::focus::Slc;
use crate::output::image_quality::{ImageQualityReport, reference_domain, report_of};
use crate::output::products::{self as p, ProductError, SlcMeta};
use crate::output::{digest, npy};
use crate::pipeline::{self, extended};
use crate::quality::Measurement;
use crate::quality::image_domain;
use crate::scene::surface::Scatterer;
use crate::scene::{ExpectedTarget, Scene};
use rustfft::FftPlanner;
use std::path::{Path, PathBuf};

/// Columns of `scatterers.npy`.
pub const SCATTERER_COLUMNS: [&str; 5] = ["x_m", "y_m", "z_m", "amplitude_re", "amplitude_im"];

/// For a scene with surfaces, writes `scatterers.npy`, `slc_reference.npy` and
/// `slc_reference.json` into `out` and returns their names (none for a point scene).
///
/// `sorted` is the set the true echo summed (`pipeline::extended::sorted_scatterers`, made once
/// by `simulate` for both); `None` for a point scene.
pub fn simulate_files(
    scene: &Scene,
    sorted: Option<Vec<Scatterer>>,
    out: &Path,
) -> Result<Vec<String>, StageError> {
    let Some(sorted) = sorted else {
        return Ok(Vec::new());
    };
    let table: Vec<f64> = sorted
        .iter()
        .flat_map(|s| {
            let [x, y, z] = s.position_m;
            [x, y, z, s.amplitude.re, s.amplitude.im]
        })
        .collect();
    npy::write_float64(
        &out.join(p::SCATTERERS_NPY),
        &[sorted.len(), SCATTERER_COLUMNS.len()],
        &table,
    )?;
    drop(table);
    let reference = extended::reference(scene, &sorted, &mut FftPlanner::new())
        .map_err(|e| StageError::Runtime(format!("the reference image: {e}")))?;
    drop(sorted);
    let what = "the reference image";
    pipeline::finite::check_samples(
        what,
        &reference.data,
        reference.grid.n_rg,
        pipeline::SLC_AXES,
        scene,
    )
    .map_err(StageError::Runtime)?;
    let npy_path = out.join(p::SLC_REFERENCE_NPY);
    let g = reference.grid;
    npy::write_complex64(&npy_path, &[g.n_az, g.n_rg], &reference.data)?;
    let mut meta = SlcMeta::of_scene(scene, "reference", g, p::SLC_REFERENCE_NPY, None);
    let d = digest::of_file(&npy_path)
        .map_err(|e| StageError::Runtime(format!("cannot read {}: {e}", npy_path.display())))?;
    meta.digests.insert(p::SLC_REFERENCE_NPY.to_string(), d);
    p::write_reference_json(
        &out.join(p::SLC_REFERENCE_JSON),
        &meta,
        &reference_domain(scene, &g),
    )?;
    Ok(vec![
        p::SCATTERERS_NPY.to_string(),
        p::SLC_REFERENCE_NPY.to_string(),
        p::SLC_REFERENCE_JSON.to_string(),
    ])
}

/// `--reference PATH`: `slc_reference.json`, or a directory holding it.
pub fn reference_json(path: &Path) -> PathBuf {
    if path.is_dir() {
        path.join(p::SLC_REFERENCE_JSON)
    } else {
        path.to_path_buf()
    }
}

/// `slc`'s `image_quality` against the reference at `reference` (`--reference`), its point
/// targets' clutter levels at `expected` and their measured peaks in `measurements`.
pub fn image_quality(
    reference: &Path,
    slc: &Slc,
    slc_json: &Path,
    expected: &[ExpectedTarget],
    measurements: &[Measurement],
) -> Result<ImageQualityReport, StageError> {
    let json = reference_json(reference);
    let input = |path: &Path, m: String| StageError::Input(ProductError::new(path, m).to_string());
    if !json.is_file() {
        return Err(input(
            &json,
            format!(
                "--reference: no such file: give the {} that simulate wrote for a scene with \
                 surfaces, or its directory",
                p::SLC_REFERENCE_JSON
            ),
        ));
    }
    let (meta, domain) = p::read_reference_json(&json)?;
    let dir = json.parent().unwrap_or(Path::new("."));
    checks::verify_digest(dir, &meta.slc_file, &meta.digests, &json, false)?;
    let npy_path = dir.join(&meta.slc_file);
    let (shape, data) =
        npy::read_complex64(&npy_path).map_err(|m| ProductError::new(&npy_path, m))?;
    if shape != [meta.grid.n_az, meta.grid.n_rg] {
        return Err(input(
            &npy_path,
            format!(
                "has shape {shape:?}, but {} says [n_az, n_rg] = [{}, {}]: write the \
                 reference again with sarmoco simulate",
                json.display(),
                meta.grid.n_az,
                meta.grid.n_rg
            ),
        ));
    }
    if let Some((row, col, count)) = pipeline::finite::first_non_finite(&data, meta.grid.n_rg) {
        return Err(input(
            &npy_path,
            format!(
                "holds {count} non-finite samples (first at azimuth row {row}, range column \
                 {col}): write the reference again with sarmoco simulate"
            ),
        ));
    }
    if meta.grid != slc.grid {
        return Err(input(
            slc_json,
            format!(
                "the image's grid ({} × {} from x = {} m, r = {} m) is not the reference's \
                 ({} × {} from x = {} m, r = {} m, {}): score an image focused from the same \
                 raw directory",
                slc.grid.n_az,
                slc.grid.n_rg,
                slc.grid.azimuth_origin_m,
                slc.grid.range_origin_m,
                meta.grid.n_az,
                meta.grid.n_rg,
                meta.grid.azimuth_origin_m,
                meta.grid.range_origin_m,
                json.display()
            ),
        ));
    }
    let q = image_domain::score(
        &slc.data,
        &data,
        &slc.grid,
        domain.coherence_window,
        &domain.footprints,
    );
    let clutter_db: Vec<Option<f64>> = expected
        .iter()
        .map(|t| image_domain::clutter_db(&data, &meta.grid, t))
        .collect();
    Ok(report_of(
        &q,
        domain.coherence_window,
        measurements,
        &clutter_db,
    ))
}
