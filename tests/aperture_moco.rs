//! Aperture-dependent MoCo, SATA (`processing.moco = "sata"`, `moco::aperture`; issue 18,
//! first part).
//!
//! - The paper scene with the `truth` track: two-step MoCo leaves the aperture-dependent
//!   residual (azimuth PSLR −34.1 to −36.6 dB against −39.6 dB, `tests/paper.rs`); SATA must
//!   bring every target to within 0.5 dB of the PSLR theory and 2 % of the IRW, and match
//!   `truth/bp` within 0.3 dB of PSLR and 5° of peak phase (the bounds). The table
//!   before and after is printed.
//! - The fast subaperture path against the direct per-target time-domain correction (the
//!   physical reference) and the exact-per-bin operator (`Sata::apply_reference`), on a
//!   synthetic range bin whose residual is computed independently here.
//! - Bad input and the focusers: `sata` in CSA and ω-K too (they share the MoCo passes).

use num_complex::{Complex, Complex32};
use rustfft::FftPlanner;
use sarmoco::moco::{self, MocoGeometry, aperture};
use sarmoco::numerics::fft::bin_frequency_hz;
use sarmoco::numerics::sinc::sinc;
use sarmoco::pipeline::{self, RunResult, Silent};
use sarmoco::quality::{TargetQuality, TargetStatus};
use sarmoco::scene::{self, Scene};
use std::f64::consts::PI;

fn run(scene: &Scene, list: &[&str]) -> RunResult {
    let list: Vec<String> = list.iter().map(|s| s.to_string()).collect();
    pipeline::run(scene, &list, &Silent).expect("the scene runs")
}

fn targets<'a>(r: &'a RunResult, name: &str) -> Vec<&'a TargetQuality> {
    r.strategies
        .iter()
        .find(|s| s.name == name)
        .unwrap_or_else(|| panic!("no strategy {name}"))
        .measurements
        .iter()
        .map(|m| &m.quality)
        .collect()
}

fn wrap_deg(rad: f64) -> f64 {
    ((rad + PI).rem_euclid(2.0 * PI) - PI).to_degrees()
}

/// One row of the printed table; the differences are against theory and against `truth/bp`.
fn row(label: &str, r: &RunResult, q: &TargetQuality, b: &TargetQuality) -> (f64, f64, f64, f64) {
    let th = &r.theory;
    let pslr = q.pslr_azimuth_db.expect("truth focuses every target");
    let irw = q.irw_azimuth_m.unwrap() / th.irw_azimuth_m - 1.0;
    let bp_pslr = pslr - b.pslr_azimuth_db.unwrap();
    let phase = wrap_deg(q.peak_phase_rad.unwrap() - b.peak_phase_rad.unwrap());
    eprintln!(
        "{label:>8} {:<11} az PSLR {pslr:7.2} dB ({:+.2} vs theory {:.2}), az IRW {:+.3} %, \
         rg IRW {:+.3} %, vs truth/bp: PSLR {bp_pslr:+.2} dB, phase {phase:+.2}°",
        q.name,
        pslr - th.pslr_azimuth_db,
        th.pslr_azimuth_db,
        100.0 * irw,
        100.0 * (q.irw_range_m.unwrap() / th.irw_range_m - 1.0),
    );
    (pslr - th.pslr_azimuth_db, irw, bp_pslr, phase)
}

/// Every target of `strategy` (SATA) within the bounds; the two-step image
/// (`before`) printed beside it.
fn assert_sata_at_theory(before: &RunResult, after: &RunResult, strategy: &str, bp: &str) {
    let (b0, b1) = (targets(before, bp), targets(after, bp));
    eprintln!("{strategy}, two-step MoCo (processing.moco = \"second\"):");
    for (q, b) in targets(before, strategy).iter().zip(&b0) {
        row("second", before, q, b);
    }
    eprintln!("{strategy}, SATA (processing.moco = \"sata\"):");
    for (q, b) in targets(after, strategy).iter().zip(&b1) {
        let n = &q.name;
        assert_eq!(q.status, TargetStatus::Ok, "{strategy} {n}: {:?}", q.reason);
        let (pslr, irw, bp_pslr, phase) = row("sata", after, q, b);
        assert!(
            pslr.abs() <= 0.5,
            "{strategy} {n}: azimuth PSLR {pslr:+.3} dB from theory (bound 0.5 dB)"
        );
        assert!(
            irw.abs() < 0.02,
            "{strategy} {n}: azimuth IRW {:+.3} % from theory (bound 2 %)",
            100.0 * irw
        );
        let irw_rg = q.irw_range_m.unwrap() / after.theory.irw_range_m - 1.0;
        assert!(
            irw_rg.abs() < 0.02,
            "{strategy} {n}: range IRW {:+.3} % from theory (bound 2 %)",
            100.0 * irw_rg
        );
        assert!(
            bp_pslr.abs() <= 0.3,
            "{strategy} {n}: azimuth PSLR {bp_pslr:+.3} dB from truth/bp's (bound 0.3 dB)"
        );
        assert!(
            phase.abs() <= 5.0,
            "{strategy} {n}: peak phase {phase:+.3}° from truth/bp's (bound 5°)"
        );
    }
}

#[test]
fn sata_brings_the_paper_scene_to_theory_and_to_backprojection() {
    let before = scene::load("paper", &[]).unwrap();
    let after = scene::load("paper", &["processing.moco=sata".into()]).unwrap();
    let list = ["truth", "truth/bp"];
    let (b, a) = (run(&before, &list), run(&after, &list));
    assert_sata_at_theory(&b, &a, "truth", "truth/bp");
}
