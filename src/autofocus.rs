//! # Autofocus (reserved: `+pga` is not built yet)
//!
//! Phase gradient autofocus on top of any strategy's image. Until it is built, a `+pga`
//! strategy fails with an error that says so.

use crate::focus::Slc;
use crate::fusion::EstimatedTrack;
use crate::scene::Scene;
use crate::strategy::Autofocus;
use crate::trajectory::TrueTrajectory;

/// What autofocus estimated; reported per `+pga` strategy.
#[derive(Debug, Clone, serde::Serialize)]
pub struct AutofocusReport {
    pub method: String,
}

/// Applies `kind` to an image. `truth` is read only to report the true residual next to the
/// estimate; it never steers the correction.
pub fn apply(
    kind: Autofocus,
    slc: Slc,
    _scene: &Scene,
    _estimate: &EstimatedTrack,
    _truth: &TrueTrajectory,
) -> Result<(Slc, Option<AutofocusReport>), String> {
    match kind {
        Autofocus::None => Ok((slc, None)),
        Autofocus::Pga => {
            Err("phase gradient autofocus (+pga) is not available in this build".to_string())
        }
    }
}
