//! # `radar.squint_deg`
//!
//! The squint must be finite, within ±[`MAX_SQUINT_DEG`], and leave the main lobe short of
//! grazing (docs/focusers.md, "Squint").

use super::super::*;
use super::num;

/// The largest `|radar.squint_deg|`: the squinted focusers are checked at 10° (`ideal`
/// geometry) and 15° (the stress scene, where the RDA and CSA already fall measurably short,
/// docs/focusers.md); beyond 30° nothing has been measured.
pub const MAX_SQUINT_DEG: f64 = 30.0;

/// The largest along-track direction cosine the main lobe may reach, `|sin θ_sq| + λ/La`.
const MAX_LOBE_SIN: f64 = 0.95;

/// Checks `radar.squint_deg` (already finite) against the limits above.
pub(super) fn check(radar: &Radar) -> Result<(), SceneError> {
    if radar.squint_deg.abs() > MAX_SQUINT_DEG {
        return Err(SceneError::new(
            "radar.squint_deg",
            format!(
                "is {}: beyond ±{MAX_SQUINT_DEG}°, where the focusers' squinted forms are \
                 checked (docs/focusers.md); give a squint within ±{MAX_SQUINT_DEG}°",
                num(radar.squint_deg)
            ),
        ));
    }
    // The main lobe spans along-track direction cosines sin θ_sq ± λ/La (echo.rs): it must
    // stay short of grazing for the ranges and apertures to be finite.
    let lobe_edge = radar.squint_sin().abs() + radar.wavelength_m() / radar.antenna_length_m;
    if lobe_edge > MAX_LOBE_SIN {
        return Err(SceneError::new(
            "radar.squint_deg",
            format!(
                "is {}: with the beam width λ/La = {:.3} the main lobe reaches a direction \
                 cosine of {lobe_edge:.3} along track, beyond {MAX_LOBE_SIN}: lower the squint \
                 or lengthen radar.antenna_length_m",
                num(radar.squint_deg),
                radar.wavelength_m() / radar.antenna_length_m
            ),
        ));
    }
    Ok(())
}

/// Parses `radar.antenna_steering`: `"zero-doppler"` (the default) or `"body"`.
pub(super) fn steering(value: Option<&str>) -> Result<AntennaSteering, SceneError> {
    match value {
        None | Some("zero-doppler") => Ok(AntennaSteering::ZeroDoppler),
        Some("body") => Ok(AntennaSteering::Body),
        Some(other) => Err(SceneError::new(
            "radar.antenna_steering",
            format!(
                "'{other}' is not an antenna steering: use \"zero-doppler\" (yaw-steered to \
                 zero Doppler, the default) or \"body\" (fixed to the body, turned by the \
                 attitude)"
            ),
        )),
    }
}
