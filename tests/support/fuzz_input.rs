//! The fuzz target's body, shared by `fuzz/` (cargo-fuzz, nightly) and the stable-Rust
//! fallback in `tests/errors.rs` (`fuzz_scene_inputs_stable`, ignored by default).
//!
//! The bytes are read as UTF-8 (lossily). Text that starts with `#set` is a list of
//! `--set KEY=VALUE` overrides, one a line, applied to the shipped scenes; any other text is
//! a scene file. Either way the result must be a validated scene whose memory estimate is
//! finite, or a [`sarmoco::scene::SceneError`] that names a key in one line. A panic, a hang
//! or a non-finite value in a validated scene is a finding.

use sarmoco::scene::{self, Scene};

/// Runs one input; panics on a finding.
pub fn check(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    if let Some(rest) = text.strip_prefix("#set") {
        let overrides: Vec<String> = rest.lines().map(str::to_string).collect();
        for (_, _, base) in scene::BUILTIN_SCENES {
            judge(scene::from_str(base, &overrides));
        }
    } else {
        judge(scene::from_str(&text, &[]));
    }
}

/// The contract of `scene::from_str` on any input.
pub fn judge(result: Result<Scene, scene::SceneError>) {
    match result {
        Ok(s) => {
            let positive = [
                s.radar.carrier_hz,
                s.radar.bandwidth_hz,
                s.radar.sample_rate_hz,
                s.radar.pulse_len_s,
                s.radar.prf_hz,
                s.radar.antenna_length_m,
                s.platform.speed_mps,
                s.platform.altitude_m,
                s.platform.duration_s,
                s.swath.near_range_m,
                s.swath.far_range_m,
                s.processing.search_azimuth_m,
                s.processing.search_range_m,
            ];
            assert!(
                positive.iter().all(|v| v.is_finite() && *v > 0.0),
                "validated scene holds a non-positive or non-finite value: {positive:?}"
            );
            assert!(s.swath.near_range_m < s.swath.far_range_m);
            for t in &s.targets {
                assert!(t.position_m.iter().all(|v| v.is_finite()), "{t:?}");
                assert!(t.amplitude.is_finite() && t.amplitude >= 0.0, "{t:?}");
            }
            let m = scene::memory::estimate_run(&s, &s.strategies);
            assert!(
                m.peak_bytes.is_finite() && m.peak_bytes > 0.0,
                "memory estimate {m:?}"
            );
            let n = scene::memory::estimate_nav(&s);
            assert!(n.peak_bytes.is_finite(), "nav memory estimate {n:?}");
            if m.peak_bytes < 4e9 {
                let g = s.data_grid();
                assert!(g.n_az >= 1 && g.n_rg >= 1, "{g:?}");
            }
        }
        Err(e) => {
            assert!(!e.key.trim().is_empty(), "an error without a key: {e:?}");
            assert!(
                !e.message.trim().is_empty(),
                "an error without a message: {e:?}"
            );
            let line = e.to_string();
            assert!(!line.contains('\n'), "a multi-line error: {line}");
            assert!(!line.contains("panicked"), "{line}");
        }
    }
}
