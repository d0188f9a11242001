//! # Shared numerics: the bottom layer
//!
//! Mathematics that several stages use and that knows nothing of radar: FFT plans and
//! transposes, unit phasors, the sinc, spectral windows, cubic splines, Gauss-Markov
//! processes, uniform sample times, series helpers, sample statistics and the power moments of a
//! complex image. Nothing here imports from any
//! other module of the crate (`tests/architecture.rs`).

pub mod fft;
pub mod fused;
pub mod gauss_markov;
pub mod npy_header;
pub mod nufft;
pub mod phasor;
pub mod power_moments;
pub mod sampling;
pub mod series;
pub mod sinc;
pub mod spline;
pub mod stats;
pub mod window;
