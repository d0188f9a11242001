//! # Extended scenes in the run: the NUFFT echo, the motion-free reference, image scoring
//!
//! A scene with `[[surfaces]]` (or `echo.method = "nufft"`) is echoed by
//! [`crate::echo::nufft`] over its whole scatterer set, points and surfaces in one sum. A
//! scene with surfaces also gets, once per run and before the true echo (so that its strip
//! is freed before the true one is made):
//! - **`reference`**: the same scatterers echoed along the **nominal** straight track and
//!   focused with range-Doppler along that same track, so with no motion error and no MoCo
//!   correction. It has no receiver noise: it is the motion-free image, the target of every
//!   strategy. It is on the strategies' zero-Doppler grid.
//! - after the strategies, each one's [`ImageQuality`] against it over the surfaces'
//!   footprints ([`footprints`]), and the clutter under each point target
//!   (`quality::image_domain`).

use super::{compress, expected_targets, form_image, true_antenna_axes};
use crate::echo::{self, RawEcho, nufft};
use crate::focus::{ImageGrid, Slc, range_doppler};
use crate::fusion;
use crate::numerics::sampling::pulse_times_s;
use crate::quality::image_domain::{self, Footprint, ImageQuality};
use crate::scene::surface::Scatterer;
use crate::scene::{Focuser, Scene};
use crate::trajectory::Track;
use rustfft::FftPlanner;

/// What an extended scene adds to a run.
pub struct Extended {
    pub reference: Slc,
    /// Per strategy, in run order.
    pub image_quality: Vec<ImageQuality>,
    /// Per point target: the reference's clutter level about it, dB (`None` off the grid).
    pub clutter_db: Vec<Option<f64>>,
    /// Scatterers echoed (point targets included).
    pub scatterers: usize,
    /// Illuminated scatterer-pulses of the true echo.
    pub scatterer_pulses: u64,
}

/// The scene's scatterers sorted by x, as the NUFFT echo takes them.
pub fn sorted_scatterers(scene: &Scene) -> Vec<Scatterer> {
    nufft::sorted_by_x(nufft::scene_scatterers(scene))
}

/// The NUFFT echo of `sorted` along `track`. With `as_recorded` (the true echo, not the
/// motion-free reference) it is what the radar records, as `pipeline::synthesize_raw` makes
/// it on the time-domain path: the injected slow-time phase error of the autofocus test hook
/// (`scene::injection`), then the scene's receiver noise.
pub fn echo_along(
    scene: &Scene,
    track: &Track,
    sorted: &[Scatterer],
    as_recorded: bool,
) -> (RawEcho, u64) {
    // The true echo's antenna follows the true attitude; the motion-free reference's is the
    // nominal one's.
    let axes = if as_recorded {
        true_antenna_axes(scene, &track.t_s)
    } else {
        None
    };
    let (mut raw, stats) = nufft::synthesize(
        scene,
        &track.position_m,
        axes.as_deref(),
        sorted,
        scene.echo.tolerance,
    );
    if as_recorded {
        echo::inject_phase_error(&mut raw, |t| scene.injected_phase_rad(t));
        if let Some(snr_db) = scene.noise.snr_db {
            echo::add_noise(&mut raw, snr_db, scene.seed);
        }
    }
    (raw, stats.illuminated_scatterer_pulses)
}

/// The motion-free reference image (module notes).
pub fn reference(
    scene: &Scene,
    sorted: &[Scatterer],
    planner: &mut FftPlanner<f32>,
) -> Result<Slc, String> {
    let grid = scene.data_grid();
    let pulse_t_s = pulse_times_s(grid.n_az, grid.prf_hz);
    let nominal = fusion::nominal_track(
        &pulse_t_s,
        scene.platform.speed_mps,
        scene.platform.altitude_m,
    );
    let (raw, _) = echo_along(scene, &nominal.track, sorted, false);
    let spectrum = compress(scene, &raw, planner);
    drop(raw);
    let mut workspace = range_doppler::FocusWorkspace::default();
    let (slc, _, _) = form_image(
        scene,
        Focuser::RangeDoppler,
        &spectrum,
        &nominal.track,
        None,
        &expected_targets(scene),
        &mut workspace,
        planner,
    )?;
    Ok(slc)
}

/// Each surface's footprint on `grid`: the pixels whose zero-Doppler position lies on the map,
/// `x` from `origin_m[0]` to `origin_m[0] + rows · dx` and slant range `√(y² + H²)` over
/// `y` from `origin_m[1]` to `origin_m[1] + cols · dy` (the ground plane `z = 0`, as the
/// scatterers). Clipped to the grid; a surface off the grid has an empty footprint.
pub fn footprints(scene: &Scene, grid: &ImageGrid) -> Vec<Footprint> {
    let h = scene.platform.altitude_m;
    let pixels = |lo: f64, hi: f64, origin: f64, spacing: f64, n: usize| {
        let first = ((lo - origin) / spacing).ceil().clamp(0.0, n as f64) as usize;
        let last = ((hi - origin) / spacing).floor() + 1.0;
        first..(last.clamp(0.0, n as f64) as usize).max(first)
    };
    scene
        .surfaces
        .iter()
        .map(|s| {
            let x = [
                s.origin_m[0],
                s.origin_m[0] + s.map.rows as f64 * s.pixel_m[0],
            ];
            let y = [
                s.origin_m[1],
                s.origin_m[1] + s.map.cols as f64 * s.pixel_m[1],
            ];
            let near_y = if y[0] <= 0.0 && y[1] >= 0.0 {
                0.0
            } else {
                y[0].abs().min(y[1].abs())
            };
            let far_y = y[0].abs().max(y[1].abs());
            let slant = |g: f64| (g * g + h * h).sqrt();
            Footprint {
                azimuth: pixels(
                    x[0].min(x[1]),
                    x[0].max(x[1]),
                    grid.azimuth_origin_m,
                    grid.azimuth_spacing_m,
                    grid.n_az,
                ),
                range: pixels(
                    slant(near_y),
                    slant(far_y),
                    grid.range_origin_m,
                    grid.range_spacing_m,
                    grid.n_rg,
                ),
            }
        })
        .collect()
}

/// Scores every strategy's image against the reference, over the surfaces' footprints.
pub fn score(
    scene: &Scene,
    reference: Slc,
    images: &[&Slc],
    scatterers: usize,
    scatterer_pulses: u64,
) -> Result<Extended, String> {
    let mut image_quality = Vec::with_capacity(images.len());
    let footprints = footprints(scene, &reference.grid);
    for slc in images {
        if slc.grid != reference.grid {
            return Err("a strategy's image is not on the reference's grid".to_string());
        }
        image_quality.push(image_domain::score(
            &slc.data,
            &reference.data,
            &slc.grid,
            scene.coherence_window,
            &footprints,
        ));
    }
    let clutter_db = expected_targets(scene)
        .iter()
        .map(|t| image_domain::clutter_db(&reference.data, &reference.grid, t))
        .collect();
    Ok(Extended {
        reference,
        image_quality,
        clutter_db,
        scatterers,
        scatterer_pulses,
    })
}
