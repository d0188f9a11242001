//! report.json's scene block and report.md's radar line carry the settings that are not the
//! defaults, and only those, so default reports are unchanged.

use super::*;

/// `key` of report.json's scene block is `expected`, and report.md's radar line holds
/// `fragment` exactly when `expected` is set, for the scene `name` with `sets`.
fn assert_reported_only_when_set(
    name: &str,
    sets: &[String],
    key: &str,
    expected: Option<serde_json::Value>,
    fragment: &str,
) {
    let scene = crate::scene::load(name, sets).unwrap();
    let summary = scene_summary(&scene);
    let json = serde_json::to_value(&summary).unwrap();
    assert_eq!(json.get(key).cloned(), expected, "{name} {sets:?}: {key}");
    let line = radar_line(&summary);
    assert_eq!(
        line.contains(fragment),
        expected.is_some(),
        "{name} {sets:?}: {line}"
    );
}

/// The squint is in report.json's scene block and report.md's radar line when the scene
/// has one, and absent from both at broadside.
#[test]
fn the_squint_is_reported_only_when_there_is_one() {
    for (name, squint) in [("ideal", None), ("stress", Some(15.0))] {
        assert_reported_only_when_set(
            name,
            &[],
            "squint_deg",
            squint.map(|q: f64| serde_json::json!(q)),
            "squint 15°",
        );
    }
}

/// A body-fixed antenna is in both reports; the default steering in neither.
#[test]
fn the_antenna_steering_is_reported_only_when_it_is_body() {
    for (sets, steering) in [
        (vec![], None),
        (
            vec!["radar.antenna_steering=\"body\"".to_string()],
            Some("body"),
        ),
    ] {
        assert_reported_only_when_set(
            "ideal",
            &sets,
            "antenna_steering",
            steering.map(|a| serde_json::json!(a)),
            "antenna steering `body`",
        );
    }
}
