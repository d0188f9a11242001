//! The 4096 × 4096 `bench` strip with metre-scale motion, its focus and its FFT floor: shared,
//! by `#[path]`, by `benches/focus.rs`, `examples/focus_ratio.rs` and `examples/focusers_ratio.rs`, so that all time exactly
//! the same work. Each user calls only some of it.
#![allow(dead_code)]

use num_complex::Complex32;
use rustfft::{Fft, FftPlanner};
use sarmoco::echo::{self, RawEcho};
use sarmoco::focus::{Slc, range_doppler};
use sarmoco::moco::MocoGeometry;
use sarmoco::numerics::fft::fft_rows;
use sarmoco::pipeline;
use sarmoco::scene::{self, MocoOrder, Scene};
use std::sync::Arc;

/// A frequency-domain focuser's entry point (`range_doppler::focus_estimated` and its peers).
pub type FocusFn = fn(
    &sarmoco::focus::range_compression::RangeSpectrum,
    &Scene,
    Option<&MocoGeometry>,
    &mut range_doppler::FocusWorkspace,
    &mut FftPlanner<f32>,
) -> Slc;

pub struct Strip {
    pub scene: Scene,
    pub raw: RawEcho,
    pub geometry: MocoGeometry,
    /// Range bins of the swath: the rows of the last three azimuth passes.
    n_keep: usize,
    /// Range-frequency bins inside the range band: the rows of the azimuth forward pass.
    n_band: usize,
}

/// The floor's plans, made once.
pub struct FloorPlans {
    range: [Arc<dyn Fft<f32>>; 2],
    azimuth: [Arc<dyn Fft<f32>>; 2],
}

/// The number of rounds an interleaved example takes as its first argument (default 10); a
/// bad one exits 2 with a one-line error.
pub fn rounds_from_args() -> usize {
    match std::env::args().nth(1).map(|a| a.parse()) {
        None => 10,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("error: the argument is the number of rounds, a positive integer");
            std::process::exit(2);
        }
    }
}

impl Strip {
    pub fn new() -> Self {
        // Metre-scale motion so that both MoCo steps do real work.
        let scene = scene::load(
            "bench",
            &["motion.cross_track=[{amplitude_m = 3.0, frequency_hz = 0.1}, {amplitude_m = 2.0, frequency_hz = 0.4}]".into()],
        )
        .expect("the built-in bench scene loads");
        let track = pipeline::true_motion(&scene)
            .expect("the bench trajectory")
            .2
            .position_m;
        let raw = echo::synthesize(&scene, &track);
        let grid = raw.grid;
        let geometry = MocoGeometry::new(&scene, track);
        let (first, last) = range_doppler::swath_columns(
            &scene,
            grid.n_rg,
            grid.fast_time_start_s,
            grid.sample_rate_hz,
        );
        // The rows the focuser's azimuth pass visits: those the range compression marks as
        // inside the range band.
        let n_band = pipeline::compress(&scene, &raw, &mut FftPlanner::new())
            .in_band
            .iter()
            .filter(|&&b| b)
            .count();
        Self {
            scene,
            raw,
            geometry,
            n_keep: last - first + 1,
            n_band,
        }
    }

    /// What `pipeline::run` does after the echo, for one strategy: range compression (which
    /// only reads the echo and writes the spectra into a new array), then both MoCo steps,
    /// RCMC and azimuth compression, with the focuser's workspace reused from call to call as
    /// it is across strategies.
    pub fn focus(
        &self,
        workspace: &mut range_doppler::FocusWorkspace,
        planner: &mut FftPlanner<f32>,
    ) -> Slc {
        self.focus_with(range_doppler::focus_estimated, workspace, planner)
    }

    /// [`Self::focus`] with another frequency-domain focuser's `focus_estimated` (chirp
    /// scaling, ω-K): the same compression, MoCo and workspace.
    pub fn focus_with(
        &self,
        focuser: FocusFn,
        workspace: &mut range_doppler::FocusWorkspace,
        planner: &mut FftPlanner<f32>,
    ) -> Slc {
        let spectrum = pipeline::compress(&self.scene, &self.raw, planner);
        focuser(
            &spectrum,
            &self.scene,
            Some(&self.geometry),
            workspace,
            planner,
        )
    }

    /// The strip's scene with `processing.moco = order`.
    pub fn with_moco(&self, order: MocoOrder) -> Scene {
        let mut scene = self.scene.clone();
        scene.processing.moco = order;
        scene
    }

    /// [`Self::focus`] of the strip's echo under another scene (e.g. [`Self::with_moco`]):
    /// range compression, then the range-Doppler focus along the true track.
    pub fn focus_scene(
        &self,
        scene: &Scene,
        workspace: &mut range_doppler::FocusWorkspace,
        planner: &mut FftPlanner<f32>,
    ) -> Slc {
        let spectrum = pipeline::compress(scene, &self.raw, planner);
        range_doppler::focus_estimated(&spectrum, scene, Some(&self.geometry), workspace, planner)
    }

    pub fn floor_plans(&self, planner: &mut FftPlanner<f32>) -> FloorPlans {
        let grid = self.raw.grid;
        FloorPlans {
            range: [
                planner.plan_fft_forward(grid.n_rg),
                planner.plan_fft_inverse(grid.n_rg),
            ],
            azimuth: [
                planner.plan_fft_forward(grid.n_az),
                planner.plan_fft_inverse(grid.n_az),
            ],
        }
    }

    /// The FFT passes the focus makes, on a strip-sized array: range forward (compression),
    /// azimuth forward over the range-frequency rows inside the range band (the focuser skips
    /// the others, which are zero), range inverse, then on the swath's range bins the
    /// second-order pair (azimuth inverse + forward) and the final azimuth inverse.
    pub fn floor(&self, data: &mut [Complex32], plans: &FloorPlans) {
        let n_az = self.raw.grid.n_az;
        let [rg_f, rg_i] = &plans.range;
        let [az_f, az_i] = &plans.azimuth;
        fft_rows(data, rg_f);
        fft_rows(&mut data[..self.n_band * n_az], az_f);
        fft_rows(data, rg_i);
        let kept = &mut data[..self.n_keep * n_az];
        fft_rows(kept, az_i);
        fft_rows(kept, az_f);
        fft_rows(kept, az_i);
    }
}
