//! # One strategy's image: the focuser the scene names, along the believed track
//!
//! [`form_image`] decides the Doppler centroid ([`focus::doppler_centroid::resolve`]), then
//! runs a frequency-domain focuser (RDA, CSA, ω-K, with two-step MoCo inside it) or
//! backprojection (exact or factorised, in chips placed by [`chip_centres`] on a range-Doppler
//! pilot image along the same track, or on the whole grid). It sees only the track it is given.

use super::StageTimes;
use crate::focus::doppler_centroid::CentroidUsed;
use crate::focus::range_compression::RangeSpectrum;
use crate::focus::{self, Slc, backprojection, chirp_scaling, omega_k, range_doppler};
use crate::fusion::EstimatedTrack;
use crate::moco::MocoGeometry;
use crate::quality::{self, QualityConfig};
use crate::scene::{BpRegion, ExpectedTarget, Focuser, Scene};
use crate::trajectory::Track;
use rustfft::FftPlanner;
use std::time::Instant;

/// Forms the image of range spectra along a believed `track` (one APC per pulse): range-Doppler
/// with first- and second-order MoCo inside the focuser (the spectra are only read); or
/// backprojection along the track with no MoCo. Returns the image and the seconds spent per
/// stage: `moco` and `focus`, plus `bp_pilot` for backprojection chips (see [`chip_centres`]),
/// and for backprojection `bp_focus` (its seconds, also counted in `focus`) and
/// `bp_pixel_pulses` (a count, not seconds: the pixel-pulse pairs summed).
///
/// `antenna_axes` is a body-fixed antenna's axis per pulse as the strategy believes it
/// ([`believed_antenna_axes`]; `None` with the zero-Doppler antenna): backprojection takes
/// its pattern exactly (`focus::backprojection::focus_pointed`).
///
/// `expected` only centres the peak search that places backprojection chips, as it centres
/// the scorer's; no pixel is formed from it.
///
/// The Doppler centroid is decided first ([`focus::doppler_centroid::resolve`]: estimated
/// from these data after first-order MoCo along `track` for `processing.doppler_centroid =
/// "estimate"`, with its seconds under `doppler_centroid`), and returned with the image.
#[allow(clippy::too_many_arguments)] // the believed track and pointing, the data, the buffers
pub fn form_image(
    scene: &Scene,
    focuser: Focuser,
    spectrum: &RangeSpectrum,
    track: &Track,
    antenna_axes: Option<&[[f64; 3]]>,
    expected: &[ExpectedTarget],
    workspace: &mut range_doppler::FocusWorkspace,
    planner: &mut FftPlanner<f32>,
) -> Result<(Slc, StageTimes, CentroidUsed), String> {
    if track.position_m.len() != spectrum.grid.n_az {
        return Err(format!(
            "the track has {} positions but the data have {} pulses",
            track.position_m.len(),
            spectrum.grid.n_az
        ));
    }
    let t = Instant::now();
    let (scene, centroid) =
        focus::doppler_centroid::resolve(scene, spectrum, &track.position_m, planner)?;
    let scene = scene.as_ref();
    let mut stage_s: StageTimes = Vec::new();
    if centroid.estimate.is_some() {
        stage_s.push(("doppler_centroid", t.elapsed().as_secs_f64()));
    }
    let slc = match focuser {
        Focuser::RangeDoppler | Focuser::ChirpScaling | Focuser::OmegaK => {
            let (slc, moco_s, focus_s) =
                frequency_domain_image(scene, focuser, spectrum, track, workspace, planner);
            stage_s.extend([("moco", moco_s), ("focus", focus_s)]);
            slc
        }
        Focuser::Backprojection | Focuser::Ffbp => {
            let centres = match scene.processing.bp_region {
                // The whole grid is formed: there is nothing to place.
                BpRegion::Full => Vec::new(),
                BpRegion::Chips => {
                    let t = Instant::now();
                    let pilot = range_doppler_image(scene, spectrum, track, workspace, planner).0;
                    let centres = chip_centres(&pilot, expected, &super::quality_config(scene));
                    // The pilot image is strip-sized: free it before backprojection allocates
                    // its own.
                    drop(pilot);
                    stage_s.push(("bp_pilot", t.elapsed().as_secs_f64()));
                    centres
                }
            };
            let t = Instant::now();
            let (slc, pairs) = if focuser == Focuser::Ffbp {
                backprojection::focus_ffbp(
                    spectrum,
                    scene,
                    &track.position_m,
                    &centres,
                    planner,
                    &backprojection::ffbp::FfbpSettings::default(),
                )?
            } else {
                backprojection::focus_pointed(
                    spectrum,
                    scene,
                    &track.position_m,
                    antenna_axes,
                    &centres,
                    planner,
                )?
            };
            let bp_s = t.elapsed().as_secs_f64();
            stage_s.push(("focus", bp_s));
            // Throughput from any run: the backprojection's own seconds (also in `focus`) and
            // the pixel-pulse pairs it summed.
            stage_s.push(("bp_focus", bp_s));
            stage_s.push(("bp_pixel_pulses", pairs as f64));
            slc
        }
    };
    Ok((slc, stage_s, centroid))
}

/// A body-fixed antenna's axis at each pulse as `estimate` believes it: the body x axis
/// turned by the strategy's own attitude (`fusion::lever_arm`: the IMU's for the IMU-based
/// strategies, zero for `none` and `geostar`, the true one for `truth`, also when its track
/// was read back from a file; zero where the estimate carries none, as without
/// `[attitude]`). `None` with the zero-Doppler antenna.
pub fn believed_antenna_axes(scene: &Scene, estimate: &EstimatedTrack) -> Option<Vec<[f64; 3]>> {
    use crate::scene::AntennaSteering;
    use crate::trajectory::attitude::body_x_axis;
    if scene.radar.antenna_steering == AntennaSteering::ZeroDoppler {
        return None;
    }
    Some(match &estimate.attitude_rad {
        Some(angles) => angles.iter().map(|&a| body_x_axis(a)).collect(),
        // `truth` read back from `truth.csv` (`sarmoco focus --estimate truth`) has positions
        // only; the true attitude is the scene's, as `run` hands it.
        None if estimate.strategy == "truth" && scene.attitude.is_present() => {
            return super::true_antenna_axes(scene, &estimate.track.t_s);
        }
        None => vec![body_x_axis([0.0; 3]); estimate.track.position_m.len()],
    })
}

/// The range-Doppler image along `track` with the scene's MoCo, and the seconds spent on the
/// MoCo geometry and on focusing. Both MoCo steps run inside the focuser, on its transposed
/// copy of the shared spectra, so their time is part of focusing; the first is the geometry
/// alone.
fn range_doppler_image(
    scene: &Scene,
    spectrum: &RangeSpectrum,
    track: &Track,
    workspace: &mut range_doppler::FocusWorkspace,
    planner: &mut FftPlanner<f32>,
) -> (Slc, f64, f64) {
    let focuser = Focuser::RangeDoppler;
    frequency_domain_image(scene, focuser, spectrum, track, workspace, planner)
}

/// [`range_doppler_image`] for any frequency-domain focuser (RDA, CSA, ω-K): the same two-step
/// MoCo, passes and workspace.
fn frequency_domain_image(
    scene: &Scene,
    focuser: Focuser,
    spectrum: &RangeSpectrum,
    track: &Track,
    workspace: &mut range_doppler::FocusWorkspace,
    planner: &mut FftPlanner<f32>,
) -> (Slc, f64, f64) {
    let t = Instant::now();
    let geometry = MocoGeometry::new(scene, track.position_m.clone());
    let moco_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let focus = match focuser {
        Focuser::ChirpScaling => chirp_scaling::focus_estimated,
        Focuser::OmegaK => omega_k::focus_estimated,
        _ => range_doppler::focus_estimated,
    };
    let slc = focus(spectrum, scene, Some(&geometry), workspace, planner);
    (slc, moco_s, t.elapsed().as_secs_f64())
}

/// Where backprojection chips go: each target's peak in `pilot`, the range-Doppler image
/// along the same estimated track, found by the scorer's own search (its window about the
/// expected position and its nearest-target rule, [`quality::find_peak`]). So the chip sits
/// where the strategy's own geometry puts the target, as the range-Doppler image shows it,
/// not where the truth says it is (issue 15).
pub fn chip_centres(
    pilot: &Slc,
    expected: &[ExpectedTarget],
    config: &QualityConfig,
) -> Vec<backprojection::ChipCentre> {
    let g = &pilot.grid;
    (0..expected.len())
        .map(
            |i| match quality::find_peak(&pilot.data, g, expected, i, config) {
                Ok((k, j)) => backprojection::ChipCentre {
                    azimuth_m: g.azimuth_origin_m + k as f64 * g.azimuth_spacing_m,
                    slant_range_m: g.range_origin_m + j as f64 * g.range_spacing_m,
                },
                // No signal in the target's search window (or the window is off the grid):
                // there is no better guess than the expected position. The backprojection
                // chip goes there, and the scorer reports whatever it then finds.
                Err(_) => backprojection::ChipCentre {
                    azimuth_m: expected[i].azimuth_m,
                    slant_range_m: expected[i].slant_range_m,
                },
            },
        )
        .collect()
}
