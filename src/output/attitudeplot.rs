//! # The attitude figure of `sarmoco nav` (`attitude.png`, with `[attitude]` only)
//!
//! The true roll, pitch and yaw against the attitude the IMU reports, which the `imu`,
//! `imu+geostar` and `imu+geostar-rts` strategies turn the lever arm with
//! (`fusion::lever_arm`; `none` and `geostar` take zero, the level line), and the IMU's
//! attitude error per axis (with `imu.model = "inertial"` the drift of its `δψ`; with the
//! polynomial model only the interpolation's, near zero). 1600×1600, four panels, angles in
//! mrad; drawn with the navigation figure's panels ([`super::navplot`]). This module only
//! serialises.

use super::navplot::{Curve, draw_panel};
use super::plotstyle::{FONT_NAME, register_font};
use crate::navigation::Navigated;
use crate::scene::{Navigation, Scene};
use plotters::prelude::*;
use std::path::Path;

const WIDTH_PX: u32 = 1600;
const HEIGHT_PX: u32 = 1600;

/// Writes the figure (module doc). `Ok(false)` when the run has no attitude (nothing written).
pub fn write_attitude_png(
    path: &Path,
    scene: &Scene,
    navigated: &Navigated,
) -> Result<bool, String> {
    let Some(truth) = &navigated.truth_attitude_rad else {
        return Ok(false);
    };
    let imu = navigated
        .estimates
        .iter()
        .find(|(s, _, _)| *s == Navigation::Imu)
        .and_then(|(_, e, _)| e.attitude_rad.as_ref())
        .ok_or("the attitude figure needs the imu estimate's attitude")?;
    if imu.len() != truth.len() || navigated.truth.t_s.len() != truth.len() {
        return Err(format!(
            "the attitude series differ in length: truth {}, IMU {}",
            truth.len(),
            imu.len()
        ));
    }
    let t_s = &navigated.truth.t_s;
    let mrad =
        |v: &[[f64; 3]], axis: usize| -> Vec<f64> { v.iter().map(|a| 1e3 * a[axis]).collect() };
    register_font()?;
    let (w, h) = (WIDTH_PX, HEIGHT_PX);
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let title = format!(
            "{}: true attitude against the IMU's (seed {}), lever arm [{}, {}, {}] m",
            scene.name,
            scene.seed,
            scene.platform.lever_arm_m[0],
            scene.platform.lever_arm_m[1],
            scene.platform.lever_arm_m[2]
        );
        let root = root
            .titled(&title, (FONT_NAME, 30))
            .map_err(|e| e.to_string())?;
        let panels = root.split_evenly((4, 1));
        let names = ["Roll", "Pitch", "Yaw"];
        for axis in 0..3 {
            draw_panel(
                &panels[axis],
                &format!(
                    "{} (none and geostar take zero: the arm unrotated)",
                    names[axis]
                ),
                &format!("{} (mrad)", names[axis].to_lowercase()),
                t_s,
                None,
                &[
                    Curve {
                        label: "truth",
                        values: mrad(truth, axis),
                        color: RGBColor(0, 0, 0),
                        width: 4,
                    },
                    Curve {
                        label: "IMU (imu and the fusions)",
                        values: mrad(imu, axis),
                        color: RGBColor(214, 39, 40),
                        width: 2,
                    },
                ],
            )?;
        }
        let colors = [
            RGBColor(31, 119, 180),
            RGBColor(44, 160, 44),
            RGBColor(148, 103, 189),
        ];
        let curves: Vec<Curve<'_>> = (0..3)
            .map(|axis| Curve {
                label: names[axis],
                values: imu
                    .iter()
                    .zip(truth)
                    .map(|(e, t)| 1e3 * (e[axis] - t[axis]))
                    .collect(),
                color: colors[axis],
                width: 2,
            })
            .collect();
        draw_panel(
            &panels[3],
            "The IMU's attitude error (IMU − truth)",
            "error (mrad)",
            t_s,
            None,
            &curves,
        )?;
        root.present().map_err(|e| e.to_string())?;
    }
    super::write_rgb_png(path, w as usize, h as usize, buffer).map_err(|e| e.to_string())?;
    Ok(true)
}
