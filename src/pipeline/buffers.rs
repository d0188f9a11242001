//! # Buffers kept from one run to the next on one echo
//!
//! A sweep runs a group of scenes that share an echo one after the other on one worker
//! (`sweep::run`). Each run would fault in a strip-sized focus workspace and fresh images;
//! kept here instead, they are written again, not zeroed by the kernel again. No result
//! depends on them (`tests/focusing.rs`, `a_recycled_image_buffer_is_wholly_overwritten`).

use super::RunResult;
use crate::focus::range_doppler;
use crate::scene::{Focuser, Strategy};
use num_complex::Complex32;
use rustfft::FftPlanner;

/// What [`super::run_with_echo_in`] keeps from one run to the next on the same echo: the focuser's
/// workspace (with the images handed back by [`RunBuffers::recycle`]) and the FFT plans. The
/// results do not depend on it: every buffer is overwritten or zeroed before use.
pub struct RunBuffers {
    pub(super) workspace: range_doppler::FocusWorkspace,
    pub(super) planner: FftPlanner<f32>,
}

impl Default for RunBuffers {
    fn default() -> Self {
        Self {
            workspace: Default::default(),
            planner: FftPlanner::new(),
        }
    }
}

impl RunBuffers {
    /// Takes the echo stage's raw buffer ([`super::EchoStage::raw_buffer`]) as the focus workspace
    /// when `strategies` all focus in the frequency domain, which uses it; otherwise frees it
    /// (backprojection needs no workspace, and would only carry the raw strip's memory).
    pub fn adopt(&mut self, strategies: &[String], raw: Option<Vec<Complex32>>) {
        let frequency_domain = |s: &String| {
            s.parse::<Strategy>().is_ok_and(|s| {
                matches!(
                    s.focuser,
                    Focuser::RangeDoppler | Focuser::ChirpScaling | Focuser::OmegaK
                )
            })
        };
        if let Some(raw) = raw
            && strategies.iter().all(frequency_domain)
        {
            self.workspace.adopt(raw);
        }
    }

    /// Hands a finished run's images back for the next run's.
    pub fn recycle(&mut self, result: RunResult) {
        for o in result.strategies {
            self.workspace.recycle(o.slc.data);
        }
    }
}
