//! # Where the targets should be, and how they are measured
//!
//! The expected zero-Doppler position of every target (MODEL.md §2: along-track `x` and the
//! closest-approach slant range) and the quality settings of the scene, shared by `run` and
//! the stages.

use crate::focus::Slc;
use crate::quality::{self, Measurement, QualityConfig, Theory};
use crate::scene::{ExpectedTarget, Scene};
use rayon::prelude::*;

/// Where each target should appear on the zero-Doppler grid.
pub fn expected_targets(scene: &Scene) -> Vec<ExpectedTarget> {
    scene
        .targets
        .iter()
        .map(|t| ExpectedTarget {
            name: t.name.clone(),
            azimuth_m: t.position_m[0],
            slant_range_m: scene.closest_range_m(t),
            amplitude: Some(t.amplitude),
        })
        .collect()
}

pub fn quality_config(scene: &Scene) -> QualityConfig {
    quality_config_about(scene, crate::focus::doppler_centroid_hz(scene))
}

/// [`quality_config`] for an image processed about the centroid `doppler_centroid_hz` (one
/// estimated from the data, `focus::doppler_centroid::resolve`).
pub fn quality_config_about(scene: &Scene, doppler_centroid_hz: f64) -> QualityConfig {
    QualityConfig {
        chip_size: scene.processing.chip_size,
        upsample: scene.processing.upsample,
        search_azimuth_m: scene.processing.search_azimuth_m,
        search_range_m: scene.processing.search_range_m,
        rules: scene.quality,
        keep_chip: true,
        // A squinted image is scored in its own frame (`quality::deskew`).
        deskew: (!scene.broadside_lobe()).then_some(crate::quality::deskew::Deskew {
            carrier_hz: scene.radar.carrier_hz,
            speed_mps: scene.platform.speed_mps,
            doppler_centroid_hz,
        }),
    }
}

/// Scores every target of an image.
pub fn score(
    slc: &Slc,
    expected: &[ExpectedTarget],
    theory: &Theory,
    config: &QualityConfig,
) -> Vec<Measurement> {
    (0..expected.len())
        .into_par_iter()
        .map(|i| quality::measure_target(&slc.data, &slc.grid, expected, i, theory, config))
        .collect()
}
