//! # `slc_reference.json`: the motion-free reference, and where images are scored against it
//!
//! An extended scene's reference image (`pipeline::extended::reference`: the same scatterers
//! echoed along the nominal straight track, focused with no motion error) is written as
//! `slc_reference.npy` with `slc_reference.json`. The JSON is an `slc.json` (format
//! `sarmoco-slc-1`, strategy `reference`) with one more object, `image_domain`:
//! - `coherence_window`: `[rows, columns]` of the coherence windows (`coherence_window` of
//!   the scene);
//! - `footprints`: per surface, the pixels its map covers on the reference's grid, as
//!   half-open index ranges `{"azimuth_rows": [start, end], "range_columns": [start, end]}`
//!   (`pipeline::extended::footprints`).
//!
//! That is everything `score --reference` needs besides the two images to give the
//! `image_quality` that `run` gives, without rebuilding the scene.

use super::write_json_value;
use super::{Keys, ProductError, SlcMeta, read_json_object, read_slc_json, slc::slc_json};
use crate::output::OutputError;
use crate::quality::image_domain::Footprint;
use serde_json::{Value, json};
use std::path::Path;

/// The reference's `image_domain` object.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceDomain {
    pub coherence_window: [usize; 2],
    pub footprints: Vec<Footprint>,
}

/// Writes `slc_reference.json`: `meta`'s `slc.json` plus `image_domain`.
pub fn write_reference_json(
    path: &Path,
    meta: &SlcMeta,
    domain: &ReferenceDomain,
) -> Result<(), OutputError> {
    let mut doc = slc_json(meta);
    let footprints: Vec<Value> = domain
        .footprints
        .iter()
        .map(|f| {
            json!({
                "azimuth_rows": [f.azimuth.start, f.azimuth.end],
                "range_columns": [f.range.start, f.range.end],
            })
        })
        .collect();
    doc.as_object_mut().expect("an object").insert(
        "image_domain".into(),
        json!({
            "coherence_window": domain.coherence_window,
            "footprints": footprints,
        }),
    );
    write_json_value(path, &doc)
}

/// Reads `slc_reference.json`: its `slc.json` part and its `image_domain`, every footprint
/// checked to lie on the grid.
pub fn read_reference_json(path: &Path) -> Result<(SlcMeta, ReferenceDomain), ProductError> {
    let meta = read_slc_json(path)?;
    let doc = read_json_object(path)?;
    let fix = "write it with sarmoco simulate, which forms the reference of a scene with surfaces";
    let domain = match doc.get("image_domain") {
        Some(Value::Object(m)) => m,
        _ => {
            return Err(ProductError::new(
                path,
                format!("image_domain: missing, so this is not a reference image: {fix}"),
            ));
        }
    };
    let k = Keys {
        path,
        map: domain,
        prefix: "image_domain.".into(),
    };
    let pair = |v: Option<&Value>, key: &str| -> Result<[usize; 2], ProductError> {
        let bad = || {
            ProductError::new(
                path,
                format!("{}{key}: must be two whole numbers [start, end]", k.prefix),
            )
        };
        match v {
            Some(Value::Array(a)) if a.len() == 2 => {
                let n: Vec<Option<u64>> = a.iter().map(Value::as_u64).collect();
                match (n[0], n[1]) {
                    (Some(x), Some(y)) => Ok([x as usize, y as usize]),
                    _ => Err(bad()),
                }
            }
            _ => Err(bad()),
        }
    };
    let coherence_window = pair(domain.get("coherence_window"), "coherence_window")?;
    if coherence_window.contains(&0) {
        return Err(ProductError::new(
            path,
            "image_domain.coherence_window: a window of no pixels: give [rows, columns] ≥ 1",
        ));
    }
    let Some(Value::Array(list)) = domain.get("footprints") else {
        return Err(ProductError::new(
            path,
            format!("image_domain.footprints: missing or not a list: {fix}"),
        ));
    };
    let mut footprints = Vec::with_capacity(list.len());
    for (i, f) in list.iter().enumerate() {
        let key = format!("footprints[{i}]");
        let Value::Object(f) = f else {
            return Err(ProductError::new(
                path,
                format!("image_domain.{key}: not an object"),
            ));
        };
        let rows = pair(f.get("azimuth_rows"), &format!("{key}.azimuth_rows"))?;
        let cols = pair(f.get("range_columns"), &format!("{key}.range_columns"))?;
        if rows[0] > rows[1]
            || cols[0] > cols[1]
            || rows[1] > meta.grid.n_az
            || cols[1] > meta.grid.n_rg
        {
            return Err(ProductError::new(
                path,
                format!(
                    "image_domain.{key}: rows {rows:?}, columns {cols:?} are not ranges on the \
                     {} × {} grid: give start ≤ end ≤ n_az, n_rg",
                    meta.grid.n_az, meta.grid.n_rg
                ),
            ));
        }
        footprints.push(Footprint {
            azimuth: rows[0]..rows[1],
            range: cols[0]..cols[1],
        });
    }
    Ok((
        meta,
        ReferenceDomain {
            coherence_window,
            footprints,
        },
    ))
}
