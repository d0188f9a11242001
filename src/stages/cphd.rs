//! # The CPHD side of `simulate` and `focus`
//!
//! - `simulate --format cphd` writes `raw.cphd` ([`crate::output::cphd`]) beside `raw.npy`,
//!   its PVPs along the true track by default, or along a track file (`--track`) or a
//!   strategy's estimate from the simulated sensor logs (`--estimate`), as `focus` takes them.
//! - `focus RAW_DIR --cphd FILE` reads the phase history and the navigation from the CPHD:
//!   the scene from `RAW_DIR/raw.json`, the echoes by the inverse of the CPHD transform
//!   ([`crate::output::cphd::signal::Compensation::uncompensate_row`]), and the track the
//!   image is focused along from the PVPs (`(TxPos + RcvPos) / 2`, CPHD D&I §6.5.2, in the
//!   scene's local frame). `raw.npy` is not read.

use super::{RawInput, StageError, checks, read_raw_scene, track_at_pulses};
use crate::numerics::sampling::pulse_times_s;
use crate::output::cphd::read::read_cphd;
use crate::output::cphd::signal::Compensation;
use crate::output::products::{self as p, ProductError};
use crate::pipeline;
use crate::scene::{Autofocus, Navigation, Scene, Strategy};
use crate::sensors::NavLog;
use crate::trajectory::Track;
use num_complex::Complex32;
use std::path::{Path, PathBuf};

/// The track a CPHD's PVPs carry.
#[derive(Debug, Clone)]
pub enum CphdTrack {
    /// The true APC (the default).
    Truth,
    /// A track CSV (`t_s,x_m,y_m,z_m`), as `focus --track` reads it.
    File(PathBuf),
    /// A strategy estimated from the simulated sensor logs, as `focus --estimate`.
    Estimate(Strategy),
}

/// The name and the track (at the pulse times) of `source`.
pub fn pvp_track(
    scene: &Scene,
    source: &CphdTrack,
    true_track: &Track,
    nav: Option<&NavLog>,
    pulse_t_s: &[f64],
) -> Result<(String, Track), StageError> {
    match source {
        CphdTrack::Truth => Ok(("truth".into(), true_track.clone())),
        CphdTrack::File(path) => {
            let track = track_at_pulses(path, pulse_t_s)?;
            checks::check_track_bounds(path, &track, scene)?;
            Ok(("track".into(), track))
        }
        CphdTrack::Estimate(spec) => {
            if spec.autofocus != Autofocus::None {
                return Err(StageError::Input(format!(
                    "--estimate {spec}: a CPHD carries navigation, not autofocus: use {}",
                    spec.navigation
                )));
            }
            let track = match spec.navigation {
                Navigation::Truth => true_track.clone(),
                s => {
                    pipeline::estimate_navigated(s, scene, nav, pulse_t_s)
                        .map_err(|e| StageError::Input(format!("--estimate {spec}: {e}")))?
                        .track
                }
            };
            Ok((spec.navigation.name().to_string(), track))
        }
    }
}

fn input(path: &Path, m: impl Into<String>) -> StageError {
    StageError::Input(ProductError::new(path, m).to_string())
}

/// The echoes and the PVP track of the CPHD at `cphd`, for the scene of `dir/raw.json`
/// (module docs). The CPHD must be of that scene: its vectors the pulses, its samples the
/// scene's band.
pub fn read_raw_cphd(dir: &Path, cphd: &Path) -> Result<(RawInput, Track), StageError> {
    let (json_path, scene, digests) = read_raw_scene(dir)?;
    // sarmoco's own raw.cphd is tied to raw.json; a CPHD from elsewhere is checked by content.
    if cphd == dir.join(p::RAW_CPHD) {
        checks::verify_digest(dir, p::RAW_CPHD, &digests, &json_path, false)?;
    }
    let data = read_cphd(cphd)?;
    let grid = scene.data_grid();
    let comp = Compensation::new(&scene.radar, &grid);
    let fx = comp.fx;
    if data.num_vectors != grid.n_az || data.num_samples != fx.n_samples {
        return Err(input(
            cphd,
            format!(
                "Data/Channel: {} vectors x {} samples, but {} gives {} pulses x {} in-band \
                 samples: the CPHD is not of this scene; simulate again with --format cphd",
                data.num_vectors,
                data.num_samples,
                json_path.display(),
                grid.n_az,
                fx.n_samples
            ),
        ));
    }
    let pulse_t = pulse_times_s(grid.n_az, grid.prf_hz);
    let close = |a: f64, b: f64, rel: f64| (a - b).abs() <= rel * b.abs();
    for (k, v) in data.vectors.iter().enumerate() {
        let bad = if !close(v.sc0_hz, fx.sc0_hz(), 1e-12) {
            Some(("SC0", v.sc0_hz, fx.sc0_hz()))
        } else if !close(v.scss_hz, fx.df_hz, 1e-9) {
            Some(("SCSS", v.scss_hz, fx.df_hz))
        } else if (v.tx_time_s - pulse_t[k]).abs() > 1e-9 {
            Some(("TxTime", v.tx_time_s, pulse_t[k]))
        } else {
            None
        };
        if let Some((field, have, want)) = bad {
            return Err(input(
                cphd,
                format!(
                    "PVP/{field} of vector {k} is {have}, but the scene gives {want}: the CPHD \
                     is not of this scene's band and pulses"
                ),
            ));
        }
        let finite = [v.tx_pos, v.rcv_pos, v.srp_pos]
            .iter()
            .all(|p| p.iter().all(|c| c.is_finite()));
        if !finite {
            return Err(input(
                cphd,
                format!("PVP/TxPos, RcvPos or SRPPos of vector {k} is not finite"),
            ));
        }
    }
    let n_rg = grid.n_rg;
    let mut raw = vec![Complex32::new(0.0, 0.0); grid.n_az * n_rg];
    for (k, v) in data.vectors.iter().enumerate() {
        let row = &data.signal[k * fx.n_samples..(k + 1) * fx.n_samples];
        comp.uncompensate_row(row, v.toa_srp_s(), &mut raw[k * n_rg..(k + 1) * n_rg]);
    }
    pipeline::finite::check_samples("its signal", &raw, n_rg, pipeline::RAW_AXES, &scene)
        .map_err(|m| input(cphd, m))?;
    let track = Track {
        t_s: pulse_t,
        position_m: data
            .vectors
            .iter()
            .map(|v| scene.geo.to_local(&((v.tx_pos + v.rcv_pos) / 2.0)))
            .collect(),
    };
    checks::check_track_bounds(cphd, &track, &scene)?;
    let input = RawInput {
        dir: dir.to_path_buf(),
        scene,
        raw: crate::echo::RawEcho { grid, data: raw },
        digests,
    };
    Ok((input, track))
}
