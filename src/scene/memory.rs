//! # Memory estimate of a run, checked before computing
//!
//! A scene that is valid can still ask for more memory than the machine has: a long flight,
//! a wide swath or a high sampling rate grows the raw strip as `n_az × n_rg`. The estimate
//! here follows the buffers `pipeline::run` holds at once, so that `sarmoco run` can refuse
//! such a scene with exit code 2 before it allocates anything.
//!
//! ## The formula
//! With `N = n_az · n_rg` raw samples and `M = n_az · n_keep` image samples (`n_keep` the
//! swath's range columns), 8 bytes per `Complex<f32>` sample, `S` strategies, `T` targets and
//! `C = (chip_size · upsample)²` samples per upsampled quality chip, the peak is the largest
//! of the stages:
//! - **echo and range compression:** the raw strip and its range spectra, `2 N · 8`;
//! - **focusing the last strategy:** the shared spectra and the focuser's workspace (one
//!   strip: the raw strip's buffer, handed over once compressed, or allocated by the first
//!   range-Doppler focus, backprojection's pilot image included, and kept to the end of the
//!   run), `2 N · 8`, the image being formed, `M · 8`,
//!   and the `S − 1` images and chips already kept, `(S − 1)(M · 8 + T · C · 4)`
//!   (backprojection's own working space is bounded by `2 N + M` samples, any autofocus
//!   method, `+pga`, `+md` or `+me`, adds `2 M`: its slow-time rows and corrected image);
//! - **scoring:** the spectra, the workspace, every image and chip, and the buffers of the
//!   chip being measured (`f64` complex, power and `f32` copy, `C · 28` bytes; the targets
//!   are measured one after the other). The image-wide scores stream over the image and keep
//!   no copy of it (`quality::image`);
//!
//! plus, for scenes with surfaces, two copies of the scatterer set (40 bytes each) and the
//! reference image `M · 8`; plus what every stage holds: the tracks (`n_az · 24` bytes per track, `2 S + 4` of them),
//! the navigation logs (64 bytes per IMU, GEOSTAR and altimeter sample), with the inertial
//! IMU the error-state smoother of `imu+geostar-rts` (5.7 kB per node: 50 nodes a second
//! plus the aid epochs; `fusion::inertial_rts`), the turbulence
//! splines (40 bytes per grid sample per axis) and a fixed 32 MB for the program, its font,
//! the FFT plans and the theory's 131 072-point FFT.
//!
//! `tests/memory.rs` (`the_memory_estimate_follows_the_peak_rss_measured_now`) runs the
//! binary on the `paper` and `bench` scenes and compares the estimate with the peak resident
//! size it measures.

use super::{Autofocus, Strategy};
use super::{Focuser, Scene, SceneError};

/// Bytes of one raw or image sample (`Complex<f32>`).
const SAMPLE_BYTES: f64 = 8.0;
/// The program itself: binary, font, thread stacks, FFT plans, the theory's FFT.
const BASE_BYTES: f64 = 32e6;

/// The estimate and its parts, bytes (f64, so that absurd scenes cannot overflow).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemoryEstimate {
    pub n_az: f64,
    pub n_rg: f64,
    /// The raw strip alone, `n_az · n_rg · 8`.
    pub raw_bytes: f64,
    /// The upsampled quality chips kept for the figures.
    pub chip_bytes: f64,
    /// Tracks, navigation logs and turbulence.
    pub navigation_bytes: f64,
    /// The peak over the stages, everything included.
    pub peak_bytes: f64,
}

/// The grid size of [`Scene::data_grid`] in f64, without rounding to an FFT length when it is
/// absurd (so that the estimate of an impossible scene is quick and finite).
fn grid_size(scene: &Scene) -> (f64, f64, f64) {
    let fs = scene.radar.sample_rate_hz;
    let tp = scene.radar.pulse_len_s;
    let c = super::C_MPS;
    // The recorded window of `Scene::data_grid`: the swath widened by the motion margin.
    let (near_m, far_m) = scene.recorded_range_m();
    let needed = (2.0 * (far_m - near_m) / c + tp) * fs + 1.0;
    let n_rg = if needed < 1e12 {
        super::next_smooth(needed.ceil() as usize) as f64
    } else {
        needed
    };
    let n_az = (scene.platform.duration_s * scene.radar.prf_hz)
        .ceil()
        .max(1.0);
    let n_keep = (2.0 * (scene.swath.far_range_m - scene.swath.near_range_m) / c * fs + 2.0)
        .min(n_rg)
        .max(1.0);
    (n_az, n_rg, n_keep)
}

/// Estimates the peak memory of `pipeline::run` for `strategies` on `scene`.
pub fn estimate_run(scene: &Scene, strategies: &[String]) -> MemoryEstimate {
    let (n_az, n_rg, n_keep) = grid_size(scene);
    let n = n_az * n_rg;
    let m = n_az * n_keep;
    let specs: Vec<Strategy> = strategies.iter().filter_map(|s| s.parse().ok()).collect();
    let s = specs.len().max(1) as f64;
    let targets = scene.targets.len() as f64;
    let chip = (scene.processing.chip_size as f64 * scene.processing.upsample as f64).powi(2);
    let chips_per_strategy = targets * chip * 4.0;
    let working = |spec: &Strategy| {
        let focus = match spec.focuser {
            Focuser::RangeDoppler | Focuser::ChirpScaling | Focuser::OmegaK => m,
            Focuser::Backprojection | Focuser::Ffbp => 2.0 * n + m,
        };
        // PGA, map drift and minimum entropy all take the image to slow time and back
        // (`focus::autofocus::slow_time`): the slow-time rows and the corrected image beside
        // the focused one, two images more at their peak, measured alike (`tests/memory.rs`).
        let autofocus = if spec.autofocus == Autofocus::None {
            0.0
        } else {
            2.0 * m
        };
        (focus + autofocus) * SAMPLE_BYTES
    };
    let max_working = specs.iter().map(working).fold(m * SAMPLE_BYTES, f64::max);
    // The shared range spectra and the focuser's workspace, one strip each.
    let strips = 2.0 * n * SAMPLE_BYTES;
    let kept_per_strategy = m * SAMPLE_BYTES + chips_per_strategy;
    let echo_stage = 2.0 * n * SAMPLE_BYTES;
    let focus_stage = strips + max_working + (s - 1.0) * kept_per_strategy;
    let score_stage = strips + s * kept_per_strategy + chip * 28.0;
    let navigation_bytes = navigation_bytes(scene, n_az, 2.0 * s + 4.0);
    // Scenes with surfaces: the scatterer set (generated, then sorted by x: two copies at
    // once) lives through the echoes, and the reference image through the run.
    let surface_bytes = if scene.surfaces.is_empty() {
        0.0
    } else {
        2.0 * super::surface::expected_count(scene) * super::surface::SCATTERER_BYTES
            + m * SAMPLE_BYTES
    };
    let peak = echo_stage.max(focus_stage).max(score_stage)
        + navigation_bytes
        + BASE_BYTES
        + surface_bytes;
    MemoryEstimate {
        n_az,
        n_rg,
        raw_bytes: n * SAMPLE_BYTES,
        chip_bytes: s * chips_per_strategy,
        navigation_bytes,
        peak_bytes: peak,
    }
}

/// Estimates the peak memory of `navigation::navigate` (no echoes) over all five strategies.
pub fn estimate_nav(scene: &Scene) -> MemoryEstimate {
    let (n_az, n_rg, _) = grid_size(scene);
    let navigation_bytes = navigation_bytes(scene, n_az, 16.0);
    MemoryEstimate {
        n_az,
        n_rg,
        raw_bytes: 0.0,
        chip_bytes: 0.0,
        navigation_bytes,
        peak_bytes: navigation_bytes + BASE_BYTES,
    }
}

fn navigation_bytes(scene: &Scene, n_az: f64, tracks: f64) -> f64 {
    let d = scene.platform.duration_s;
    let sensors = scene.nav.as_ref().map_or(0.0, |nav| {
        (nav.imu.rate_hz + nav.geostar.rate_hz + nav.altimeter.rate_hz) * d * 64.0
    });
    // Per node three 18-state vectors and two 18 × 18 covariances in f64, plus the node.
    let smoother = scene
        .nav
        .as_ref()
        .filter(|nav| nav.imu.inertial.is_some())
        .map_or(0.0, |nav| {
            (d / 0.02 + (nav.geostar.rate_hz + nav.altimeter.rate_hz) * d) * 5_700.0
        });
    let turbulence = scene.motion.turbulence.iter().flatten().count() as f64 * 10_000.0 * d * 40.0;
    n_az * 24.0 * tracks + sensors + smoother + turbulence
}

/// The default limit: half the available memory (`MemAvailable` of `/proc/meminfo`), else
/// half of `MemTotal`, else 4 GB where `/proc/meminfo` cannot be read.
pub fn default_limit_bytes() -> f64 {
    let meminfo = std::fs::read_to_string("/proc/meminfo").unwrap_or_default();
    let field = |name: &str| {
        meminfo
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|rest| {
                rest.trim()
                    .trim_end_matches("kB")
                    .trim()
                    .parse::<f64>()
                    .ok()
            })
            .map(|kb| kb * 1024.0)
    };
    field("MemAvailable:")
        .or_else(|| field("MemTotal:"))
        .map_or(4e9, |b| 0.5 * b)
}

fn gb(bytes: f64) -> String {
    format!("{:.2} GB", bytes / 1e9)
}

/// Refuses an estimate above `limit_bytes`, naming the keys that shrink it. `limit_source`
/// says where the limit came from, e.g. "half the available memory".
pub fn check(
    estimate: &MemoryEstimate,
    limit_bytes: f64,
    limit_source: &str,
) -> Result<(), SceneError> {
    if estimate.peak_bytes <= limit_bytes {
        return Ok(());
    }
    let mut keys: Vec<&str> = Vec::new();
    if estimate.raw_bytes > 0.0 {
        keys.extend([
            "platform.duration_s",
            "swath.near_range_m/far_range_m",
            "radar.sample_rate_hz",
            "radar.prf_hz",
            "fewer strategies",
        ]);
    }
    if estimate.chip_bytes > 0.25 * estimate.peak_bytes {
        keys.extend(["processing.upsample", "processing.chip_size"]);
    }
    if estimate.navigation_bytes > 0.25 * estimate.peak_bytes {
        keys.extend([
            "platform.duration_s",
            "imu.rate_hz",
            "geostar.rate_hz",
            "altimeter.rate_hz",
        ]);
    }
    keys.dedup();
    let grid = if estimate.raw_bytes > 0.0 {
        format!(
            " (raw strip {:.0} pulses × {:.0} samples = {})",
            estimate.n_az,
            estimate.n_rg,
            gb(estimate.raw_bytes)
        )
    } else {
        String::new()
    };
    Err(SceneError::new(
        "memory",
        format!(
            "the run needs about {}{grid}, above the limit {} ({limit_source}): shrink it with \
             {}, or raise --max-memory-gb",
            gb(estimate.peak_bytes),
            gb(limit_bytes),
            keys.join(", ")
        ),
    ))
}

/// Asks the system for `bytes` at once, and gives them back, before any computing: a run the
/// limit allows (`--max-memory-gb` raised above what the machine has) but the system cannot
/// hold stops here with one error line, instead of aborting at the first allocation that
/// fails. The reservation is not touched, so it costs an `mmap` and no resident memory. It
/// catches what Linux's default overcommit refuses (more than RAM and swap in one request)
/// and anything beyond the address space; with `vm.overcommit_memory = 1` only the latter.
pub fn reserve(bytes: f64) -> Result<(), SceneError> {
    let refuse = || {
        SceneError::new(
            "memory",
            format!(
                "the system cannot reserve the {} the run needs: it has less memory than the \
                 limit assumes; lower --max-memory-gb to what the machine has and shrink the run",
                gb(bytes)
            ),
        )
    };
    if !(bytes.is_finite() && bytes >= 0.0) || bytes >= isize::MAX as f64 {
        return Err(refuse());
    }
    let mut probe: Vec<u8> = Vec::new();
    probe
        .try_reserve_exact(bytes as usize)
        .map_err(|_| refuse())
}
