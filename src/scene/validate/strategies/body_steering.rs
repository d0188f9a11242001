//! # What a body-fixed antenna may be processed with
//!
//! `radar.antenna_steering = "body"` moves the beam with the attitude, so the Doppler centroid
//! moves with range and time (echo.rs, "Body-fixed antenna"). Range-Doppler, CSA and ω-K
//! process about the centroid estimated from the data (`processing.doppler_centroid`, default
//! `"estimate"` with `"body"`), and exact backprojection takes the pattern about each pulse's
//! believed axis (`focus::backprojection::focus_pointed`). The rest assume a beam about a
//! fixed centroid and are refused rather than wrong:
//! - fast factorised backprojection: its subimages' weights and footprints are the fast
//!   path's lead-and-range beam;
//! - the autofocus methods: their Doppler subapertures are centred on the nominal centroid;
//! - `processing.moco = "sata"`: it splits the Doppler band about zero.

use super::super::super::*;

/// Refuses, naming `radar.antenna_steering`, what cannot process a body-fixed antenna.
pub(super) fn check(
    list: &[String],
    processing: &Processing,
    radar: &Radar,
) -> Result<(), SceneError> {
    if radar.antenna_steering != AntennaSteering::Body {
        return Ok(());
    }
    let refuse = |what: &str| {
        Err(SceneError::new(
            "radar.antenna_steering",
            format!(
                "is \"body\", but {what} assumes a beam about a fixed Doppler centroid: set \
                 radar.antenna_steering = \"zero-doppler\" or drop it"
            ),
        ))
    };
    if processing.moco == MocoOrder::Sata {
        return refuse("processing.moco = \"sata\"");
    }
    if processing.focusers.contains(&Focuser::Ffbp) {
        return refuse("processing.focuser = \"ffbp\"");
    }
    for s in list {
        let Ok(spec) = s.parse::<Strategy>() else {
            continue; // the grammar's own error comes from the caller
        };
        if spec.focuser == Focuser::Ffbp {
            return refuse(&format!("strategy '{s}' (fast factorised backprojection)"));
        }
        if spec.autofocus != Autofocus::None {
            return refuse(&format!("strategy '{s}' (autofocus)"));
        }
    }
    Ok(())
}
