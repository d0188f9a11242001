//! # The echo key: what the true track, the raw echo and its range spectra depend on
//!
//! A sweep over navigation, fusion or azimuth-processing keys leaves the true scene unchanged,
//! so its runs can share one echo and one range compression (`crate::sweep`). Sharing is only
//! right if the key holds **every** input of those stages. The key is therefore built by an
//! exhaustive destructuring of [`Scene`] and [`Processing`]: a field added to either does not
//! compile until it is placed on one side, "echo" or "after the echo".
//!
//! The echo side: the seed (it draws the turbulence of the true track and the receiver noise),
//! the radar, the platform, the swath (and with them the data grid), the receiver noise, the
//! true motion, the targets, the surfaces, the terrain (`[topography]`) and the echo method (`[[surfaces]]`, `[echo]`), the range window and filter of range compression (MODEL.md
//! §2–3, §7), and the test hook `processing.azimuth_phase_error`, which is multiplied into the
//! raw pulses. Everything else is read only after the echo: the geodetic anchor `[geo]` (RDSS
//! and the SICD files), the navigation sensors and their fusion, the strategies, the azimuth processing (window, MoCo order, focusers, RCMC, SRC,
//! chips, backprojection region, the matched filter's `azimuth_qpe_rad`, map drift's
//! subapertures, the processor's DEM `processing.dem*`) and the scoring rules.

use super::{Processing, Scene};

/// The echo stage's inputs, printed exactly: two scenes with equal keys give the same true
/// track, the same raw echo and the same range spectra, bit for bit. `Debug` of `f64` is the
/// shortest text that parses back to the same value, so equal text means equal values.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct EchoKey(String);

impl EchoKey {
    pub fn of(scene: &Scene) -> EchoKey {
        let Scene {
            name: _,
            seed,
            radar,
            platform,
            swath,
            processing,
            noise,
            quality: _,
            motion,
            attitude,
            nav: _,
            fusion_degree: _,
            lever_arm_attitude: _,
            strategies: _,
            targets,
            surfaces,
            topography,
            echo,
            geo: _,
            coherence_window: _,
        } = scene;
        let Processing {
            range_window,
            range_filter,
            azimuth_phase_error,
            map_drift_subapertures: _,
            azimuth_window: _,
            upsample: _,
            rcmc_taps: _,
            moco: _,
            focuser: _,
            focusers: _,
            src: _,
            chip_size: _,
            search_azimuth_m: _,
            search_range_m: _,
            bp_region: _,
            bp_chip_azimuth_m: _,
            bp_chip_range_m: _,
            azimuth_qpe_rad: _,
            doppler_centroid: _,
            dem: _,
        } = processing;
        EchoKey(format!(
            "{:?}",
            (
                seed,
                radar,
                platform,
                swath,
                noise,
                (motion, attitude),
                targets,
                range_window,
                range_filter,
                azimuth_phase_error,
                surfaces,
                (topography, echo)
            )
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::load;

    fn paper_with(sets: &[&str]) -> Scene {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        load("paper", &sets).expect("paper loads")
    }

    /// The keys a navigation sweep varies leave the key alone; every key that shapes the echo
    /// changes it (one per echo-side section, and the seed).
    #[test]
    fn navigation_keys_share_and_echo_keys_do_not() {
        let base = EchoKey::of(&paper_with(&[]));
        for set in [
            "geostar.variance_m2=100",
            "imu.random_std_m=0.5",
            "fusion.degree=3",
            "processing.moco=\"first\"",
            "processing.upsample=4",
            "processing.azimuth_window=\"taylor\"",
            "quality.irw_tolerance=0.2",
            "strategies=[\"truth\"]",
            "fusion.lever_arm_attitude=\"level\"",
        ] {
            assert_eq!(
                EchoKey::of(&paper_with(&[set])),
                base,
                "{set} changed the echo key"
            );
        }
        for set in [
            "seed=2",
            "radar.prf_hz=1200",
            "platform.speed_mps=151",
            "swath.far_range_m=10400",
            "noise.snr_db=10",
            "motion.cross_track.0.amplitude_m=2.5",
            "targets.0.amplitude=2",
            "processing.range_window=\"taylor\"",
            "attitude.roll=[{amplitude_rad = 0.01, frequency_hz = 0.5}]",
            "platform.lever_arm_m=[0.0, 0.0, -1.0]",
        ] {
            assert_ne!(
                EchoKey::of(&paper_with(&[set])),
                base,
                "{set} left the echo key unchanged: a sweep would reuse a stale echo"
            );
        }
    }
}
