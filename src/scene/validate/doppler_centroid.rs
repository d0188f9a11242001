//! # `processing.doppler_centroid`
//!
//! `"estimate"`, `"zero"` or a number in Hz; absent, [`DopplerCentroid::default_for`]. A
//! number must be finite and within `±2 v sin(MAX_SQUINT_DEG) / λ`: the centroid of the
//! largest squint the focusers are checked at ([`super::MAX_SQUINT_DEG`], docs/focusers.md).
//! Any centroid within that bound is processed: the focusers unwrap the azimuth bins about it
//! (`focus::unwrapped_dopplers_hz`), so it need not lie within ±PRF/2.

use super::super::*;
use super::num;

/// Parses `processing.doppler_centroid`.
pub(super) fn parse(
    value: Option<&toml::Value>,
    radar: &Radar,
    platform: &Platform,
) -> Result<DopplerCentroid, SceneError> {
    const KEY: &str = "processing.doppler_centroid";
    let hz = match value {
        None => return Ok(DopplerCentroid::default_for(radar)),
        Some(toml::Value::String(s)) => match s.as_str() {
            "estimate" => return Ok(DopplerCentroid::Estimate),
            "zero" => return Ok(DopplerCentroid::Zero),
            other => {
                return Err(SceneError::new(
                    KEY,
                    format!(
                        "'{other}' is not a Doppler centroid: use \"estimate\" (from the \
                         data), \"zero\" or a number in Hz"
                    ),
                ));
            }
        },
        Some(toml::Value::Float(v)) => *v,
        Some(toml::Value::Integer(v)) => *v as f64,
        Some(other) => {
            return Err(SceneError::new(
                KEY,
                format!("is {other}: use \"estimate\" (from the data), \"zero\" or a number in Hz"),
            ));
        }
    };
    if !hz.is_finite() {
        return Err(SceneError::new(
            KEY,
            format!("is {}: give a finite number in Hz", num(hz)),
        ));
    }
    let limit_hz =
        2.0 * platform.speed_mps * super::MAX_SQUINT_DEG.to_radians().sin() / radar.wavelength_m();
    if hz.abs() > limit_hz {
        return Err(SceneError::new(
            KEY,
            format!(
                "is {} Hz: beyond ±{limit_hz:.0} Hz, the centroid of a {}° squint at this speed \
                 and wavelength, where the focusers are checked; give a centroid within it",
                num(hz),
                super::MAX_SQUINT_DEG
            ),
        ));
    }
    Ok(DopplerCentroid::Hz(hz))
}
