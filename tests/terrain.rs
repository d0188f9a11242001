//! Terrain (issue 18, second part): `[topography]`, `processing.dem`, MoCo and backprojection
//! on the DEM, on the built-in `terrain` scene (the paper's motion over a 300 m hill, eight
//! targets on its top, flanks, feet and the flat), `truth` strategy.
//!
//! - `flat_dem_defocus_matches_the_predicted_residual`: with `processing.dem = "flat"` and
//!   two-step MoCo every target whose predicted residual is below 2 rad RMS has the peak loss
//!   (within 0.5 dB) and azimuth IRW (within 5 %) that its residual phase predicts
//!   (`quality::moco_residual`); every target above it is reported `defocused`. In `truth/bp`
//!   on the same flat DEM the targets that focus (the two 0.3 m ones) have the azimuth PSLR
//!   of their exact response through the flat pixels (`quality::pixel_response`) within
//!   0.5 dB.
//! - `scene_dem_with_sata_and_backprojection_is_at_theory`: with `processing.dem = "scene"`,
//!   SATA and `truth/bp` on the DEM: IRW within 2 % of theory, peak loss below 0.1 dB, peaks at
//!   the true zero-Doppler position within 0.1 resolution cells, azimuth PSLR within 0.5 dB of
//!   `predicted_pslr_azimuth_db` (`quality::pixel_response`: for backprojection the exact
//!   response through the pixels on the DEM; for SATA that of the target's own corrected echo,
//!   the flat theory with the truth track) on every target: issue 18's bound.
//! - `a_zero_dem_takes_the_dem_path_and_gives_the_flat_image`: a DEM file of zeros runs the DEM
//!   code (not the flat shortcut) and gives the flat image: backprojection bit for bit, the RDA
//!   to rounding.

use sarmoco::pipeline::RunResult;
use sarmoco::quality::{TargetQuality, TargetStatus};
use sarmoco::scene::{self, Scene};

mod support {
    pub mod cli;
    pub mod runs;
}
use support::runs::{run, targets};

fn terrain(sets: &[&str]) -> Scene {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    scene::load("terrain", &sets).expect("terrain loads")
}

#[test]
fn flat_dem_defocus_matches_the_predicted_residual() {
    let scene = terrain(&[
        "processing.dem=\"flat\"",
        "processing.moco=\"second\"",
        "processing.focuser=\"rda,bp\"",
    ]);
    let r = run(&scene, &["truth", "truth/bp"]);
    let theory = r.theory;
    let mut compared = 0;
    let mut largest_loss_db = 0.0f64;
    for q in targets(&r, "truth") {
        let res = q.predicted_moco_residual_rad.expect("a prediction");
        let (loss, want_loss) = (q.peak_loss_db.unwrap(), q.predicted_peak_loss_db.unwrap());
        let (irw, want_irw) = (q.irw_azimuth_m.unwrap(), q.predicted_irw_azimuth_m.unwrap());
        eprintln!(
            "{:<12} z {:6.1} m, residual RMS {:6.3} rad (peak {:6.3}); peak loss {loss:5.2} dB \
             (predicted {want_loss:5.2}); az IRW {irw:.4} m (predicted {want_irw:.4}, theory \
             {:.4}); {:?}",
            q.name,
            q.height_m.unwrap(),
            res.rms,
            res.peak,
            theory.irw_azimuth_m,
            q.status
        );
        if res.rms < 2.0 {
            compared += 1;
            largest_loss_db = largest_loss_db.max(want_loss);
            assert!(
                (loss - want_loss).abs() < 0.5,
                "{}: peak loss {loss:.2} dB, predicted {want_loss:.2} dB",
                q.name
            );
            assert!(
                (irw / want_irw - 1.0).abs() < 0.05,
                "{}: azimuth IRW {irw:.4} m, predicted {want_irw:.4} m",
                q.name
            );
        } else {
            assert_eq!(
                q.status,
                TargetStatus::Defocused,
                "{}: residual {:.2} rad RMS, yet {:?}",
                q.name,
                res.rms,
                q.status
            );
        }
    }
    // The comparison must include real defocus, not only focused targets.
    assert!(compared >= 3, "only {compared} targets below 2 rad RMS");
    assert!(
        largest_loss_db > 1.0,
        "the largest predicted loss below 2 rad RMS is {largest_loss_db:.2} dB: nothing defocused"
    );
    // Backprojection onto the flat DEM: the targets that focus (the 0.3 m ones; the rest are
    // above the DEM) read the PSLR of their exact response through the flat pixels.
    let mut focused = 0;
    for q in targets(&r, "truth/bp") {
        let Some(pslr) = q.pslr_azimuth_db else {
            continue;
        };
        let predicted = q.predicted_pslr_azimuth_db.expect("a predicted PSLR");
        eprintln!(
            "truth/bp {:<12} z {:6.1} m: az PSLR {pslr:.2} dB, predicted {predicted:.2} dB \
             (theory {:.2})",
            q.name,
            q.height_m.unwrap(),
            theory.pslr_azimuth_db
        );
        focused += 1;
        assert!(
            (pslr - predicted).abs() < 0.5,
            "truth/bp {}: azimuth PSLR {pslr:.2} dB against the predicted {predicted:.2} dB",
            q.name
        );
    }
    assert!(
        focused >= 2,
        "only {focused} targets focus in truth/bp on the flat DEM"
    );
}

/// The along-track slope of the scene's terrain at a target, `|∂h/∂x|` by central difference.
fn along_track_slope(scene: &Scene, name: &str) -> f64 {
    let t = scene.targets.iter().find(|t| t.name == name).unwrap();
    let [x, y, _] = t.position_m;
    let h = |x: f64| scene.topography.height_m(x, y);
    ((h(x + 1.0) - h(x - 1.0)) / 2.0).abs()
}

fn assert_at_theory(scene: &Scene, r: &RunResult, strategy: &str) {
    let th = &r.theory;
    for q in targets(r, strategy) {
        let q: &TargetQuality = q;
        let pslr = q.pslr_azimuth_db.unwrap_or(f64::NAN);
        let predicted = q.predicted_pslr_azimuth_db.expect("a predicted PSLR");
        let irw = q.irw_azimuth_m.unwrap() / th.irw_azimuth_m - 1.0;
        let irw_rg = q.irw_range_m.unwrap() / th.irw_range_m - 1.0;
        let (off_az, off_rg) = (
            q.peak_offset_azimuth_m.unwrap() / th.irw_azimuth_m,
            q.peak_offset_range_m.unwrap() / th.irw_range_m,
        );
        let slope = along_track_slope(scene, &q.name);
        eprintln!(
            "{strategy:<9} {:<12} z {:6.1} m, slope {slope:.3}: az PSLR {pslr:7.2} dB (predicted \
             {predicted:7.2}, {:+.2}; theory {:+.2}), az IRW {:+.2} %, rg IRW {:+.2} %, loss \
             {:.2} dB, offset az {off_az:+.3} rg {off_rg:+.3} cells",
            q.name,
            q.height_m.unwrap(),
            pslr - predicted,
            pslr - th.pslr_azimuth_db,
            100.0 * irw,
            100.0 * irw_rg,
            q.peak_loss_db.unwrap()
        );
        assert_eq!(q.status, TargetStatus::Ok, "{strategy} {}", q.name);
        assert!(
            irw.abs() < 0.02 && irw_rg.abs() < 0.02,
            "{strategy} {}: IRW az {:+.2} %, rg {:+.2} % of theory",
            q.name,
            100.0 * irw,
            100.0 * irw_rg
        );
        assert!(
            q.peak_loss_db.unwrap().abs() < 0.1,
            "{strategy} {}: peak loss {:.2} dB",
            q.name,
            q.peak_loss_db.unwrap()
        );
        assert!(
            off_az.abs() < 0.1 && off_rg.abs() < 0.1,
            "{strategy} {}: peak {off_az:+.3} cells in azimuth, {off_rg:+.3} in range from its \
             true zero-Doppler position",
            q.name
        );
        // With no motion the prediction is the flat theory on every slope
        // (`tests/pixel_response.rs`); under motion it is what the pixels on the DEM give in
        // backprojection, and SATA's target-corrected echo (the flat theory, with the truth).
        assert!(
            (pslr - predicted).abs() < 0.5,
            "{strategy} {}: azimuth PSLR {pslr:.2} dB against the predicted {predicted:.2} \
             dB at slope {slope:.3}",
            q.name
        );
    }
}

#[test]
fn scene_dem_with_sata_and_backprojection_is_at_theory() {
    let scene = terrain(&[
        "processing.dem=\"scene\"",
        "processing.moco=\"sata\"",
        "processing.focuser=\"rda,bp\"",
    ]);
    let r = run(&scene, &["truth", "truth/bp"]);
    assert_at_theory(&scene, &r, "truth/bp");
    assert_at_theory(&scene, &r, "truth");
}

#[test]
fn a_zero_dem_takes_the_dem_path_and_gives_the_flat_image() {
    let dir = support::cli::temp_dir("zero-dem");
    let path = dir.join("zero.npy");
    // 4 × 4 pixels of 0 m over the whole scene: a DEM that is flat, but read from a file.
    support::cli::write_npy_f32(&path, 4, 4, &[0.0; 16]);
    let sets = |dem: &str| -> Vec<String> {
        vec![
            format!("processing.dem={dem}"),
            "processing.focuser=rda,bp".into(),
            "processing.dem_origin_m=[0.0, 0.0]".into(),
            "processing.dem_pixel_m=[2000.0, 3000.0]".into(),
        ]
    };
    let file = scene::load("paper", &sets(&format!("\"{}\"", path.display()))).unwrap();
    assert!(
        !file.processing.dem.is_flat(),
        "a file DEM takes the DEM path"
    );
    let flat = scene::load("paper", &["processing.focuser=rda,bp".into()]).unwrap();
    let a = run(&file, &["truth", "truth/bp"]);
    let b = run(&flat, &["truth", "truth/bp"]);
    let image = |r: &RunResult, n: &str| {
        r.strategies
            .iter()
            .find(|s| s.name == n)
            .unwrap()
            .slc
            .data
            .clone()
    };
    assert!(
        image(&a, "truth/bp") == image(&b, "truth/bp"),
        "backprojection onto a zero DEM differs from flat ground"
    );
    let (x, y) = (image(&a, "truth"), image(&b, "truth"));
    let d2: f64 = x
        .iter()
        .zip(&y)
        .map(|(p, q)| (p - q).norm_sqr() as f64)
        .sum();
    let r2: f64 = y.iter().map(|q| q.norm_sqr() as f64).sum();
    let rel_db = 10.0 * (d2 / r2).log10();
    eprintln!("RDA on a zero DEM against flat ground: {rel_db:.1} dB relative L2");
    // The DEM path's two-square-root LOS against the flat path's one-square-root form: the
    // same value to f64 rounding, so the f32 image differs by rounding only.
    assert!(
        rel_db < -100.0,
        "RDA on a zero DEM differs by {rel_db:.1} dB"
    );
}
