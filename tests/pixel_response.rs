//! The exact response through the processor's pixels (`quality::pixel_response`), on the
//! built-in `terrain` scene with `processing.dem = "scene"`, without running the focusers:
//!
//! - `with_no_motion_every_slope_gives_the_flat_theory`: along the nominal track the pixel's
//!   height drops out of its range (module doc), so the predicted azimuth PSLR of every target,
//!   on any slope, is the flat theory's, in backprojection and in RDA + SATA. Bound 0.05 dB,
//!   the upsampling's accuracy (MODEL.md §8).
//! - `the_scorer_path_matches_the_direct_reference`: on the paper's true motion, the scorer's
//!   path (pixel samples, FFT upsampling) against the slow direct evaluation on the fine grid,
//!   every target: within 0.05 dB (MODEL.md §8).

use sarmoco::focus::ImageGrid;
use sarmoco::moco::MocoGeometry;
use sarmoco::pipeline;
use sarmoco::quality::QualityConfig;
use sarmoco::quality::pixel_response::{
    PixelResponse, predicted_pslr_azimuth_db, predicted_pslr_azimuth_db_reference,
};
use sarmoco::scene::{self, Focuser, Scene};

fn terrain() -> Scene {
    scene::load(
        "terrain",
        &[
            "processing.dem=\"scene\"".to_string(),
            "processing.moco=\"sata\"".to_string(),
        ],
    )
    .expect("terrain loads")
}

/// The zero-Doppler grid of the range-Doppler focuser (row `k` at `x = v k / PRF`).
fn grid(scene: &Scene) -> ImageGrid {
    ImageGrid {
        n_az: scene.data_grid().n_az,
        n_rg: 1,
        azimuth_origin_m: 0.0,
        azimuth_spacing_m: scene.platform.speed_mps / scene.radar.prf_hz,
        range_origin_m: 0.0,
        range_spacing_m: 1.0,
    }
}

#[test]
fn with_no_motion_every_slope_gives_the_flat_theory() {
    let scene = terrain();
    let theory = pipeline::theory(&scene).unwrap();
    let g = grid(&scene);
    let config = QualityConfig::default();
    let nominal: Vec<[f64; 3]> = (0..g.n_az)
        .map(|k| {
            [
                scene.platform.speed_mps * k as f64 / scene.radar.prf_hz,
                0.0,
                scene.platform.altitude_m,
            ]
        })
        .collect();
    let geometry = MocoGeometry::new(&scene, nominal.clone());
    for focuser in [Focuser::Backprojection, Focuser::RangeDoppler] {
        for t in &scene.targets {
            let r = PixelResponse::new(&scene, focuser, &geometry, &nominal, t);
            let pslr =
                predicted_pslr_azimuth_db(&r, &g, config.chip_size, config.upsample).unwrap();
            eprintln!(
                "{focuser:?} {:<12} z {:6.1} m: predicted PSLR {pslr:.3} dB, theory {:.3} dB",
                t.name, t.position_m[2], theory.pslr_azimuth_db
            );
            assert!(
                (pslr - theory.pslr_azimuth_db).abs() < 0.05,
                "{focuser:?} {}: no motion, predicted PSLR {pslr:.3} dB against the flat theory \
                 {:.3} dB",
                t.name,
                theory.pslr_azimuth_db
            );
        }
    }
}

#[test]
fn the_scorer_path_matches_the_direct_reference() {
    let scene = terrain();
    let g = grid(&scene);
    let config = QualityConfig::default();
    let (_, _, track) = pipeline::true_motion(&scene).unwrap();
    let truth = &track.position_m;
    let geometry = MocoGeometry::new(&scene, truth.clone());
    for t in &scene.targets {
        let r = PixelResponse::new(&scene, Focuser::Backprojection, &geometry, truth, t);
        let fast = predicted_pslr_azimuth_db(&r, &g, config.chip_size, config.upsample).unwrap();
        let slow =
            predicted_pslr_azimuth_db_reference(&r, &g, config.chip_size, config.upsample).unwrap();
        eprintln!(
            "{:<12} z {:6.1} m: predicted PSLR {fast:.3} dB (scorer's path), {slow:.3} dB \
             (direct)",
            t.name, t.position_m[2]
        );
        assert!(
            (fast - slow).abs() < 0.05,
            "{}: the scorer's path gives {fast:.3} dB, the direct reference {slow:.3} dB",
            t.name
        );
    }
}
