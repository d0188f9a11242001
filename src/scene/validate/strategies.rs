//! # Strategy lists and focuser suffixes
//!
//! The strategy grammar's checks against a scene (`NAV[+pga|+md|+me][/bp|/csa|/wk|/ffbp]`,
//! [`crate::scene::strategy`]) and the focuser list of `processing.focuser`.

use super::super::*;

mod body_steering;

/// Checks a strategy list against the strategy grammar (`NAV[+pga|+md|+me][/bp]`, see
/// [`crate::scene::strategy`]), the sensors the scene has and its processing: the injected
/// azimuth QPE is a range-Doppler matched-filter error, so it refuses backprojection.
pub fn validate_strategies(
    list: &[String],
    has_nav: bool,
    processing: &Processing,
    radar: &Radar,
    key: &str,
) -> Result<(), SceneError> {
    let squint_deg = radar.squint_deg;
    if list.is_empty() {
        return Err(SceneError::new(
            key,
            "is empty: name at least one strategy, e.g. truth",
        ));
    }
    body_steering::check(list, processing, radar)?;
    if squint_deg != 0.0 && processing.moco == MocoOrder::Sata {
        return Err(SceneError::new(
            "radar.squint_deg",
            format!(
                "is {squint_deg}, but processing.moco = \"sata\" splits the Doppler band about \
                 zero: set radar.squint_deg = 0 or use processing.moco = \"second\""
            ),
        ));
    }
    for (i, s) in list.iter().enumerate() {
        let spec: Strategy = s.parse().map_err(|e: String| SceneError::new(key, e))?;
        if !has_nav && spec.needs_sensors() {
            return Err(SceneError::new(
                key,
                format!(
                    "strategy '{s}' needs navigation sensors, but the scene has no [imu], \
                     [geostar] and [altimeter] sections: add them or run truth/none"
                ),
            ));
        }
        let is_bp = |f: &Focuser| matches!(f, Focuser::Backprojection | Focuser::Ffbp);
        let backprojection = is_bp(&spec.focuser) || processing.focusers.iter().any(is_bp);
        if processing.azimuth_qpe_rad != 0.0 && backprojection {
            return Err(SceneError::new(
                "processing.azimuth_qpe_rad",
                format!(
                    "injects a phase error into the range-Doppler azimuth matched filter, which \
                     backprojection (strategy '{s}') does not have: drop the /bp strategies or \
                     set it to 0"
                ),
            ));
        }
        // Squint (`radar.squint_deg`) is handled by the RDA, CSA, ω-K and exact backprojection
        // (docs/focusers.md). FFBP's subimage interpolation and the autofocus methods' Doppler
        // subapertures are still centred on zero Doppler: refused rather than wrong.
        if squint_deg != 0.0 {
            let ffbp = matches!(spec.focuser, Focuser::Ffbp)
                || processing
                    .focusers
                    .iter()
                    .any(|f| matches!(f, Focuser::Ffbp));
            if ffbp || spec.autofocus != Autofocus::None {
                return Err(SceneError::new(
                    "radar.squint_deg",
                    format!(
                        "is {squint_deg}, but strategy '{s}' uses {}, which assumes zero \
                         Doppler centroid: set radar.squint_deg = 0 or drop that strategy",
                        if ffbp {
                            "fast factorised backprojection"
                        } else {
                            "autofocus"
                        }
                    ),
                ));
            }
        }
        // Compared as parsed, so that spellings of one strategy (`truth`, `Truth`,
        // `truth/rda`) do not run it twice.
        if let Some(first) = list[..i]
            .iter()
            .find(|o| o.parse::<Strategy>().is_ok_and(|o| o == spec))
        {
            return Err(SceneError::new(
                key,
                format!(
                    "strategy '{s}' is '{first}' again (both are {}): name each once",
                    spec.name()
                ),
            ));
        }
    }
    Ok(())
}

/// With `processing.focuser = "bp"` (or `"ffbp"`), every range-Doppler strategy `S` gets
/// `S/bp` (or `S/ffbp`) next to it, so that the report sets the backprojected image beside the
/// approximate one.
pub fn with_focuser(list: Vec<String>, focuser: Focuser) -> Vec<String> {
    with_focusers(list, &[focuser])
}

/// [`with_focuser`] for every focuser of a list, in its order: `processing.focuser =
/// "csa,wk,bp"` gives `S, S/csa, S/wk, S/bp` for every range-Doppler strategy `S` (a strategy
/// with its own suffix is kept as it is).
pub fn with_focusers(list: Vec<String>, focusers: &[Focuser]) -> Vec<String> {
    let extra: Vec<Focuser> = focusers
        .iter()
        .copied()
        .filter(|&f| f != Focuser::RangeDoppler)
        .collect();
    if extra.is_empty() {
        return list;
    }
    let mut out = Vec::with_capacity((1 + extra.len()) * list.len());
    for s in &list {
        out.push(s.clone());
        let has_suffix = s
            .rsplit_once('/')
            .is_some_and(|(_, f)| Focuser::from_name(f).is_some());
        if has_suffix {
            continue;
        }
        for f in &extra {
            let other = format!("{s}/{}", f.name());
            if !list.contains(&other) && !out.contains(&other) {
                out.push(other);
            }
        }
    }
    out
}

/// `processing.focuser`: one focuser or a comma list of them (`rda`, `csa`, `wk`, `bp`), each
/// named once.
pub(super) fn parse_focusers(text: &str) -> Result<Vec<Focuser>, SceneError> {
    let mut out = Vec::new();
    for name in text.split(',').map(str::trim) {
        let f = Focuser::from_name(name).ok_or_else(|| {
            SceneError::new(
                "processing.focuser",
                format!(
                    "'{name}' is not a focuser: use rda, csa, wk or bp (or a comma list, e.g. \
                     csa,wk)"
                ),
            )
        })?;
        if out.contains(&f) {
            return Err(SceneError::new(
                "processing.focuser",
                format!("'{name}' is listed twice: name each focuser once"),
            ));
        }
        out.push(f);
    }
    Ok(out)
}
