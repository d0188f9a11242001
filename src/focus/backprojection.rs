//! # Time-domain backprojection (reserved: not built yet)
//!
//! The exact reference focuser of MODEL.md §7: every pixel of the zero-Doppler grid summed
//! coherently over the pulses that see it, along the strategy's estimated track. Until it is
//! built, a `/bp` strategy fails with an error that says so.

use super::Slc;
use super::range_compression::RangeSpectrum;
use crate::quality::ExpectedTarget;
use crate::scene::Scene;
use rustfft::FftPlanner;

/// Focuses range spectra by backprojection along `track_m` (one APC per pulse).
pub fn focus(
    _spectrum: &RangeSpectrum,
    _scene: &Scene,
    _track_m: &[[f64; 3]],
    _targets: &[ExpectedTarget],
    _planner: &mut FftPlanner<f32>,
) -> Result<Slc, String> {
    Err("the backprojection focuser (/bp) is not available in this build".to_string())
}
