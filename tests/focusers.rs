//! Chirp scaling (`S/csa`) and ω-K (`S/wk`) beside the range-Doppler algorithm and exact
//! backprojection (issue 20): on the ideal scene every target at theory, uniform and Taylor,
//! and the same response as backprojection.
//!
//! Tolerances are the issue's: IRW within 2 % and PSLR within 0.3 dB of theory; against BP,
//! PSLR within 0.5 dB and peak phase within 5°. One exception, as in `backprojection.rs`:
//! Taylor times the two-way pattern puts the azimuth sidelobes near −62 dB, below BP's own
//! error floor (its 8× linear interpolation, measured −60.3 dB on the near target against the
//! RDA's −62.3 dB), so there a PSLR below −55 dB in both images counts as a match. Each test
//! prints every measured value.

use sarmoco::pipeline::{self, RunResult, Silent};
use sarmoco::scene;

mod support {
    pub mod residual;
    pub mod runs;
}
use support::residual::predicted_azimuth_cut;
use support::runs::{assert_deviations_within, focused_deviations, run, targets, wrap_deg};

/// Sidelobes below this are at the focusers' error floors, not the window's (see the module
/// doc).
const BP_FLOOR_DB: f64 = -55.0;

/// Every target of `strategy` within the bounds of theory and of `truth/bp`.
fn assert_at_theory_and_bp(label: &str, r: &RunResult, strategy: &str) {
    let th = &r.theory;
    let bp = targets(r, "truth/bp");
    for (q, b) in targets(r, strategy).iter().zip(&bp) {
        let n = &q.name;
        let ([irw_rg, irw_az], [pslr_rg, pslr_az]) =
            focused_deviations(&format!("{label} {strategy} {n}"), q, th);
        let bp_pslr_rg = q.pslr_range_db.unwrap() - b.pslr_range_db.unwrap();
        let bp_pslr_az = q.pslr_azimuth_db.unwrap() - b.pslr_azimuth_db.unwrap();
        let phase = wrap_deg(q.peak_phase_rad.unwrap() - b.peak_phase_rad.unwrap());
        eprintln!(
            "{label} {strategy} {n}: IRW rg {:+.3} % az {:+.3} % of theory; PSLR rg {:.2} dB \
             ({pslr_rg:+.3}) az {:.2} dB ({pslr_az:+.3}); against BP: PSLR rg {bp_pslr_rg:+.3} \
             az {bp_pslr_az:+.3} dB, phase {phase:+.3}°, peak {:+.3} dB",
            100.0 * irw_rg,
            100.0 * irw_az,
            q.pslr_range_db.unwrap(),
            q.pslr_azimuth_db.unwrap(),
            q.peak_db.unwrap() - b.peak_db.unwrap(),
        );
        assert_deviations_within(
            &format!("{label} {strategy} {n}"),
            ([irw_rg, irw_az], [pslr_rg, pslr_az]),
            0.02,
            0.3,
        );
        for (what, d, bp_db) in [
            ("range", bp_pslr_rg, b.pslr_range_db.unwrap()),
            ("azimuth", bp_pslr_az, b.pslr_azimuth_db.unwrap()),
        ] {
            if bp_db < BP_FLOOR_DB {
                assert!(
                    bp_db + d < BP_FLOOR_DB,
                    "{label} {strategy} {n}: {what} PSLR {:.2} dB, BP's {bp_db:.2} dB: both \
                     should be below {BP_FLOOR_DB} dB",
                    bp_db + d
                );
                continue;
            }
            assert!(
                d.abs() <= 0.5,
                "{label} {strategy} {n}: {what} PSLR {d:+.3} dB from BP's (bound 0.5 dB)"
            );
        }
        assert!(
            phase.abs() <= 5.0,
            "{label} {strategy} {n}: peak phase {phase:+.3}° from BP's (bound 5°)"
        );
    }
}

#[test]
fn ideal_scene_csa_and_wk_meet_theory_and_match_bp() {
    let scene = scene::load("ideal", &[]).unwrap();
    let r = run(&scene, &["truth/csa", "truth/wk", "truth/bp"]);
    for s in ["truth/csa", "truth/wk"] {
        assert_at_theory_and_bp("uniform", &r, s);
    }
}

#[test]
fn ideal_scene_csa_and_wk_with_taylor_windows_meet_theory_and_match_bp() {
    let scene = scene::load(
        "ideal",
        &[
            "processing.range_window=taylor".into(),
            "processing.azimuth_window=taylor".into(),
        ],
    )
    .unwrap();
    let r = run(&scene, &["truth/csa", "truth/wk", "truth/bp"]);
    for s in ["truth/csa", "truth/wk"] {
        assert_at_theory_and_bp("Taylor", &r, s);
    }
}

/// The paper's scene with its metre-scale motion: the five strategies fall in the same order
/// for every frequency-domain focuser (ranked by image entropy, which every image has, focused
/// or not), and each focuser's `truth` image has the azimuth PSLR that the two-step residual
/// predicts (MODEL.md §6; the same prediction for every focuser, since all share the MoCo),
/// within the 0.5 dB.
#[test]
fn paper_scene_every_focuser_orders_the_strategies_alike_and_keeps_the_two_step_residual() {
    paper_orders_and_residual(&["imu", "imu+geostar", "truth"]);
}

/// The same with all five strategies (`none` and `geostar` do not focus; 15 images, about
/// 1.5 minutes): `cargo test --release --test focusers -- --ignored`.
#[test]
#[ignore]
fn paper_scene_every_focuser_orders_all_five_strategies_alike() {
    paper_orders_and_residual(&["none", "imu", "geostar", "imu+geostar", "truth"]);
}

fn paper_orders_and_residual(navs: &[&str]) {
    let scene = scene::load("paper", &[]).unwrap();
    let list: Vec<String> = ["", "/csa", "/wk"]
        .iter()
        .flat_map(|f| navs.iter().map(move |n| format!("{n}{f}")))
        .collect();
    let r = pipeline::run(&scene, &list, &Silent).expect("the paper scene runs");
    let entropy = |name: &str| {
        r.strategies
            .iter()
            .find(|s| s.name == name)
            .unwrap_or_else(|| panic!("no strategy {name}"))
            .entropy
    };
    let mut orders = Vec::new();
    for f in ["", "/csa", "/wk"] {
        let mut ranked: Vec<(&str, f64)> = navs
            .iter()
            .map(|n| (*n, entropy(&format!("{n}{f}"))))
            .collect();
        ranked.sort_by(|a, b| a.1.total_cmp(&b.1));
        eprintln!("paper, focuser '{f}': strategies by image entropy {ranked:.4?}");
        orders.push(ranked.iter().map(|(n, _)| *n).collect::<Vec<_>>());
    }
    for (o, f) in orders.iter().zip(["", "/csa", "/wk"]).skip(1) {
        assert_eq!(
            o, &orders[0],
            "paper: focuser '{f}' orders the strategies {o:?}, the RDA {:?}",
            orders[0]
        );
    }
    for f in ["truth", "truth/csa", "truth/wk"] {
        for (i, q) in targets(&r, f).iter().enumerate() {
            let measured = q.pslr_azimuth_db.expect("truth focuses every target");
            let predicted = predicted_azimuth_cut(&scene, i, &|r| r).pslr_db;
            eprintln!(
                "paper {f} {}: azimuth PSLR {measured:.2} dB, predicted from the two-step \
                 residual {predicted:.2} dB",
                q.name
            );
            assert!(
                (measured - predicted).abs() <= 0.5,
                "paper {f} {}: azimuth PSLR {measured:.2} dB, predicted {predicted:.2} dB \
                 (bound 0.5 dB)",
                q.name
            );
        }
    }
}

/// `processing.focuser` lists (and `--focuser`, which sets it): every focuser other than the
/// RDA adds `S/name` beside each strategy `S`, in the list's order; a strategy that names its
/// own focuser is kept as it is.
#[test]
fn focuser_lists_add_one_image_per_focuser() {
    let scene = scene::load("ideal", &["processing.focuser=csa,wk,bp".into()]).unwrap();
    assert_eq!(
        scene.strategies,
        ["truth", "truth/csa", "truth/wk", "truth/bp"]
    );
    assert_eq!(scene.processing.focuser, scene::Focuser::ChirpScaling);
    let scene = scene::load(
        "paper",
        &[
            "processing.focuser=rda,wk".into(),
            "strategies=[\"imu\", \"truth/csa\"]".into(),
        ],
    )
    .unwrap();
    assert_eq!(scene.strategies, ["imu", "imu/wk", "truth/csa"]);
    let scene = scene::load("ideal", &[]).unwrap();
    assert_eq!(scene.strategies, ["truth"]);
    assert_eq!(scene.processing.focusers, [scene::Focuser::RangeDoppler]);
}
