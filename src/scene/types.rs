//! # Validated scene types
//!
//! Validated scene types: every value here has passed `scene::validate`, so the physics stages
//! take them as given (MODEL.md §2, §3, §10).

use crate::numerics::window::Window;

/// Speed of light in vacuum, m/s.
pub const C_MPS: f64 = 299_792_458.0;

/// The radar: a linear-FM pulse radar with a broadside-steered antenna (MODEL.md §3).
#[derive(Debug, Clone, PartialEq)]
pub struct Radar {
    pub carrier_hz: f64,
    pub bandwidth_hz: f64,
    pub sample_rate_hz: f64,
    pub pulse_len_s: f64,
    pub prf_hz: f64,
    pub antenna_length_m: f64,
    pub allow_azimuth_aliasing: bool,
    /// Mounting squint of the beam centre in the slant plane, degrees, forward (toward +x)
    /// positive: the beam centre's line of sight has along-track direction cosine
    /// `sin θ_sq` ([`Self::squint_sin`]). 0 is broadside.
    pub squint_deg: f64,
    /// How the antenna's length axis points (`radar.antenna_steering`, [`AntennaSteering`]).
    pub antenna_steering: AntennaSteering,
}

/// How the antenna's length axis `â` points (`radar.antenna_steering`; echo.rs, "Body-fixed
/// antenna"). The pattern is `G(u) = sinc²(u)`, `u = (La/λ)(ŝ · â − sin θ_sq)`, `ŝ` the unit
/// line of sight APC → target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AntennaSteering {
    /// Yaw-steered to zero Doppler of the nominal track whatever the attitude: `â = x̂`
    /// (MODEL.md §3), the model of before issue 19.
    #[default]
    ZeroDoppler,
    /// Fixed to the body: `â(t) = R(t) x̂_body`, the body's x axis turned by the attitude
    /// at pulse `t` (`R = R_z(ψ) R_y(θ) R_x(φ)`, [`super::attitude`]).
    Body,
}

impl AntennaSteering {
    /// The key's value as the scene file spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::ZeroDoppler => "zero-doppler",
            Self::Body => "body",
        }
    }
}

impl Radar {
    pub fn wavelength_m(&self) -> f64 {
        C_MPS / self.carrier_hz
    }
    /// Chirp rate `Kr = B / Tp`, Hz/s (MODEL.md §3).
    pub fn chirp_rate_hz_per_s(&self) -> f64 {
        self.bandwidth_hz / self.pulse_len_s
    }
    /// `sin θ_sq`: the along-track direction cosine of the beam centre's line of sight.
    /// Exactly 0 at broadside, so that every squinted expression reduces to the broadside one
    /// bit for bit.
    pub fn squint_sin(&self) -> f64 {
        if self.squint_deg == 0.0 {
            0.0
        } else {
            self.squint_deg.to_radians().sin()
        }
    }
    /// `cos θ_sq = D(f_dc)`, the migration factor at the centroid. Exactly 1 at broadside.
    pub fn squint_cos(&self) -> f64 {
        if self.squint_deg == 0.0 {
            1.0
        } else {
            self.squint_deg.to_radians().cos()
        }
    }
    /// `tan θ_sq`: the beam centre's along-track lead over the zero-Doppler point, per metre
    /// of closest-approach range (`x_T − x_APC = R0 tan θ_sq`). Exactly 0 at broadside.
    pub fn squint_tan(&self) -> f64 {
        if self.squint_deg == 0.0 {
            0.0
        } else {
            self.squint_deg.to_radians().tan()
        }
    }
    /// The Doppler centroid of the squinted beam, `f_dc = 2 v sin θ_sq / λ`, Hz (C&W eq.
    /// 4.33). The focusers take it through [`crate::focus::doppler_centroid_hz`], the one
    /// place an estimate from the data would replace it.
    pub fn doppler_centroid_hz(&self, speed_mps: f64) -> f64 {
        2.0 * speed_mps * self.squint_sin() / self.wavelength_m()
    }
    /// Slant-range resolution cell `c / (2B)`, m.
    pub fn slant_resolution_m(&self) -> f64 {
        C_MPS / (2.0 * self.bandwidth_hz)
    }
}

/// The nominal platform: straight, level flight along x at `altitude_m` (MODEL.md §2).
#[derive(Debug, Clone, PartialEq)]
pub struct Platform {
    pub speed_mps: f64,
    pub altitude_m: f64,
    pub duration_s: f64,
    /// The APC from the navigation reference point (the IMU) in the body frame `[x, y, z]`,
    /// m (`platform.lever_arm_m`, default zero; [`super::attitude`]).
    pub lever_arm_m: [f64; 3],
}

/// The slant-range window that is recorded and imaged.
#[derive(Debug, Clone, PartialEq)]
pub struct Swath {
    pub near_range_m: f64,
    pub far_range_m: f64,
}

impl Swath {
    /// The reference range of first-order MoCo and SRC: the swath centre (MODEL.md §6).
    pub fn reference_range_m(&self) -> f64 {
        0.5 * (self.near_range_m + self.far_range_m)
    }
}

/// A point target in the local frame (x along track, y toward the scene, z up), metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub name: String,
    pub position_m: [f64; 3],
    pub amplitude: f64,
}

/// Where a target should appear in a focused image: its zero-Doppler position (MODEL.md §2),
/// what scoring searches about.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpectedTarget {
    pub name: String,
    pub azimuth_m: f64,
    pub slant_range_m: f64,
    /// Its scattering amplitude `σ`, when known: with the processing's gains it gives the
    /// peak a perfectly focused image has, and so the peak loss.
    pub amplitude: Option<f64>,
}

/// Motion-compensation order (MODEL.md §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MocoOrder {
    None,
    First,
    Second,
    /// Second order, then the aperture-dependent residual removed in subapertures (SATA,
    /// `moco::aperture`), in the frequency-domain focusers.
    Sata,
}

/// What Doppler centroid the frequency-domain focusers process about
/// (`processing.doppler_centroid`; `focus::doppler_centroid_hz`, `focus::doppler_centroid`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DopplerCentroid {
    /// From the known geometry: `2 v sin θ_sq / λ` of `radar.squint_deg` (0 at broadside).
    Nominal,
    /// Estimated from the data of each strategy (the ACCC, `focus::doppler_centroid`).
    Estimate,
    /// Zero Doppler, whatever the beam's pointing.
    Zero,
    /// A given value, Hz.
    Hz(f64),
}

impl DopplerCentroid {
    /// The default mode: the one place it is decided. [`Self::Nominal`] with the zero-Doppler
    /// antenna, which keeps every output of before `processing.doppler_centroid` byte for
    /// byte; with a body-fixed antenna (`radar.antenna_steering = "body"`) [`Self::Estimate`].
    pub fn default_for(radar: &Radar) -> Self {
        match radar.antenna_steering {
            AntennaSteering::ZeroDoppler => Self::Nominal,
            // The attitude moves the centroid and the processor does not know it.
            AntennaSteering::Body => Self::Estimate,
        }
    }
}

/// The range reference filter (see `focus::range_compression`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RangeFilter {
    /// `W · conj(S)`: the plain matched filter of MODEL.md §7.
    Matched,
    /// `W · conj(S) / |S|²`: the window exactly, without the chirp's Fresnel ripple.
    Equalised,
}

/// Which focuser forms the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Focuser {
    RangeDoppler,
    /// Chirp scaling (`focus::chirp_scaling`).
    ChirpScaling,
    /// ω-K with Stolt interpolation (`focus::omega_k`).
    OmegaK,
    Backprojection,
    /// Fast factorised backprojection (`focus::backprojection::ffbp`).
    Ffbp,
}

impl Focuser {
    /// The name in `processing.focuser`, `--focuser` and strategy suffixes (`S/csa`).
    pub fn name(self) -> &'static str {
        match self {
            Focuser::RangeDoppler => "rda",
            Focuser::ChirpScaling => "csa",
            Focuser::OmegaK => "wk",
            Focuser::Backprojection => "bp",
            Focuser::Ffbp => "ffbp",
        }
    }

    /// The focuser of a name, `None` for an unknown one.
    pub fn from_name(name: &str) -> Option<Focuser> {
        [
            Focuser::RangeDoppler,
            Focuser::ChirpScaling,
            Focuser::OmegaK,
            Focuser::Backprojection,
            Focuser::Ffbp,
        ]
        .into_iter()
        .find(|f| f.name() == name)
    }
}

/// Which pixels the backprojection focuser forms (see `focus::backprojection`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BpRegion {
    /// A rectangle about each expected target; every other pixel is zero.
    Chips,
    /// The whole zero-Doppler grid.
    Full,
}

/// Image-formation and scoring settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Processing {
    pub range_window: Window,
    pub azimuth_window: Window,
    pub range_filter: RangeFilter,
    /// Upsampling factor of the quality chips (MODEL.md §8).
    pub upsample: usize,
    /// Taps of the windowed-sinc RCMC interpolator (MODEL.md §7: at least 16).
    pub rcmc_taps: usize,
    pub moco: MocoOrder,
    /// The first focuser of `processing.focuser` (the default of `sarmoco focus --track`).
    pub focuser: Focuser,
    /// Every focuser `processing.focuser` lists: each one other than the RDA adds `S/name`
    /// beside every strategy `S` ([`crate::scene::validate::with_focusers`]).
    pub focusers: Vec<Focuser>,
    /// Secondary range compression on or off (MODEL.md §7 step 4).
    pub src: bool,
    /// Side of the square quality chip, samples.
    pub chip_size: usize,
    /// Half-width of the peak search about the expected position, m.
    pub search_azimuth_m: f64,
    pub search_range_m: f64,
    /// Pixels that backprojection forms.
    pub bp_region: BpRegion,
    /// Half-sizes of a backprojection chip about each expected target, m.
    pub bp_chip_azimuth_m: f64,
    pub bp_chip_range_m: f64,
    /// A known quadratic phase error injected into the range-Doppler azimuth matched filter,
    /// `φ_e (2 f_η / B_a)²`, `φ_e` rad at the processed band's edges (the main lobe's first
    /// nulls): a defocus of known size for testing the scorer (MODEL.md §8–9). 0 by default.
    pub azimuth_qpe_rad: f64,
    /// The Doppler centroid the frequency-domain focusers process about
    /// (`processing.doppler_centroid`).
    pub doppler_centroid: DopplerCentroid,
    /// A known slow-time phase error injected into the echo (`processing.azimuth_phase_error`,
    /// `_rad`, `_cycles`; see [`crate::scene::injection`]), the autofocus test hook. None by
    /// default.
    pub azimuth_phase_error: super::PhaseErrorInjection,
    /// Map drift (`+md`): subapertures per synthetic aperture (`processing.map_drift_subapertures`,
    /// 2 to 16, default 6; 2 models a quadratic per aperture, more resolve higher orders).
    pub map_drift_subapertures: usize,
    /// The processor's DEM (`processing.dem`, [`super::topography::dem`]): the only heights
    /// MoCo and focusing see.
    pub dem: super::topography::Dem,
}

/// When a measured target counts as defocused (MODEL.md §8, "the PSLR trap"): its PSLR and
/// ISLR are then withheld. Each is a tolerance against the theoretical response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualityRules {
    /// IRW above `(1 + irw_tolerance)` × theory's, in either axis.
    pub irw_tolerance: f64,
    /// Null-to-null main-lobe width above `(1 + mainlobe_tolerance)` × theory's.
    pub mainlobe_tolerance: f64,
    /// Measured PSLR more than this many dB *below* theory's: a sidelobe that vanished was
    /// swallowed by a widened main lobe.
    pub pslr_below_theory_db: f64,
}

impl Default for QualityRules {
    fn default() -> Self {
        Self {
            irw_tolerance: 0.10,
            mainlobe_tolerance: 0.15,
            pslr_below_theory_db: 1.0,
        }
    }
}

/// Receiver noise (MODEL.md §3): complex white Gaussian noise of power `10^(−snr_db/10)` per
/// raw sample, so `snr_db` is the raw single-sample SNR of a unit-amplitude target at beam centre.
#[derive(Debug, Clone, PartialEq)]
pub struct Noise {
    pub snr_db: Option<f64>,
}
