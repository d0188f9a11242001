//! Running a scene through the library and picking one strategy's scores out of the result:
//! shared by the test crates that compare strategies (`aperture_moco.rs`).
#![allow(dead_code)]

use sarmoco::pipeline::{self, RunResult, Silent};
use sarmoco::quality::{TargetQuality, TargetStatus, Theory};
use sarmoco::scene::Scene;
use std::f64::consts::PI;

/// `pipeline::run` on `list`, which must succeed.
pub fn run(scene: &Scene, list: &[&str]) -> RunResult {
    let list: Vec<String> = list.iter().map(|s| s.to_string()).collect();
    pipeline::run(scene, &list, &Silent).expect("the scene runs")
}

/// The scores of strategy `name`, one per target, in the scene's order.
pub fn targets<'a>(r: &'a RunResult, name: &str) -> Vec<&'a TargetQuality> {
    r.strategies
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no strategy {name}"))
        .measurements
        .iter()
        .map(|m| &m.quality)
        .collect()
}

/// A phase difference wrapped to `(−180°, 180°]`.
pub fn wrap_deg(rad: f64) -> f64 {
    ((rad + PI).rem_euclid(2.0 * PI) - PI).to_degrees()
}

/// Asserts that `q` focused (`label` names it in the failure) and returns its deviations
/// from theory: `[range IRW, azimuth IRW]` as fractions, `[range PSLR, azimuth PSLR]` in dB.
pub fn focused_deviations(label: &str, q: &TargetQuality, th: &Theory) -> ([f64; 2], [f64; 2]) {
    assert_eq!(q.status, TargetStatus::Ok, "{label}: {:?}", q.reason);
    (
        [
            q.irw_range_m.unwrap() / th.irw_range_m - 1.0,
            q.irw_azimuth_m.unwrap() / th.irw_azimuth_m - 1.0,
        ],
        [
            q.pslr_range_db.unwrap() - th.pslr_range_db,
            q.pslr_azimuth_db.unwrap() - th.pslr_azimuth_db,
        ],
    )
}

/// Asserts deviations from theory (as [`focused_deviations`] returns them) within
/// `irw_bound` (a fraction) and `pslr_bound_db`, in both axes, naming `label`.
pub fn assert_deviations_within(
    label: &str,
    (irw, pslr): ([f64; 2], [f64; 2]),
    irw_bound: f64,
    pslr_bound_db: f64,
) {
    for (what, i, p) in [("range", irw[0], pslr[0]), ("azimuth", irw[1], pslr[1])] {
        assert!(
            i.abs() < irw_bound,
            "{label}: {what} IRW {:+.3} % of theory (bound {} %)",
            100.0 * i,
            100.0 * irw_bound
        );
        assert!(
            p.abs() < pslr_bound_db,
            "{label}: {what} PSLR {p:+.3} dB from theory (bound {pslr_bound_db} dB)"
        );
    }
}
