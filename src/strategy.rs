//! # Strategy names: navigation, autofocus and focuser
//!
//! A strategy is named by its sensors, then its autofocus, then its focuser where more than
//! one exists (MODEL.md §5):
//!
//! `NAV[+pga][/bp]`, e.g. `imu+geostar`, `imu+geostar+pga`, `truth/bp`, `none+pga`.
//!
//! - `NAV` is a navigation strategy of [`crate::fusion::Strategy`] (`none`, `imu`, `geostar`,
//!   `imu+geostar`, `imu+geostar-rts`, `truth`, …): the track that motion compensation believes;
//! - `+pga` runs phase-gradient autofocus on the image that track gives;
//! - `/bp` forms the image by time-domain backprojection along the track instead of the
//!   range-Doppler algorithm (`/rda`, the default, is not written).

use crate::fusion::Strategy;
use crate::scene::Focuser;
use std::fmt;
use std::str::FromStr;

/// Autofocus applied after focusing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Autofocus {
    None,
    /// Phase gradient autofocus, blockwise along azimuth for stripmap.
    Pga,
}

/// One strategy as the pipeline runs it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StrategySpec {
    pub navigation: Strategy,
    pub autofocus: Autofocus,
    pub focuser: Focuser,
}

impl StrategySpec {
    /// The canonical name, as reports print it.
    pub fn name(&self) -> String {
        let mut s = self.navigation.to_string();
        if self.autofocus == Autofocus::Pga {
            s.push_str("+pga");
        }
        if self.focuser == Focuser::Backprojection {
            s.push_str("/bp");
        }
        s
    }

    /// Whether the navigation part needs the scene's IMU, GEOSTAR and altimeter.
    pub fn needs_sensors(&self) -> bool {
        !matches!(self.navigation, Strategy::None | Strategy::Truth)
    }
}

impl fmt::Display for StrategySpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for StrategySpec {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let text = text.trim();
        let (base, focuser) = match text.rsplit_once('/') {
            Some((b, "bp")) => (b, Focuser::Backprojection),
            Some((b, "rda")) => (b, Focuser::RangeDoppler),
            Some((_, other)) => {
                return Err(format!(
                    "unknown focuser '/{other}' in strategy '{text}': use /bp or /rda"
                ));
            }
            None => (text, Focuser::RangeDoppler),
        };
        let (nav, autofocus) = match base.strip_suffix("+pga") {
            Some(n) => (n, Autofocus::Pga),
            None => (base, Autofocus::None),
        };
        let navigation = nav.parse::<Strategy>().map_err(|e| {
            format!(
                "unknown strategy '{text}': {e}; a strategy is NAV[+pga][/bp], e.g. \
                 imu+geostar+pga or truth/bp"
            )
        })?;
        Ok(StrategySpec {
            navigation,
            autofocus,
            focuser,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_compose() {
        for name in [
            "none",
            "imu",
            "geostar",
            "imu+geostar",
            "truth",
            "imu+geostar+pga",
            "none+pga",
            "truth/bp",
            "imu+geostar+pga/bp",
            "imu+geostar-rts",
            "imu+geostar-rts+pga",
            "imu+geostar-rts/bp",
            "imu+geostar-rts+pga/bp",
        ] {
            let s: StrategySpec = name.parse().unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.name(), name);
        }
        let s: StrategySpec = "imu+geostar+pga".parse().unwrap();
        assert_eq!(s.navigation, Strategy::ImuGeostar);
        assert_eq!(s.autofocus, Autofocus::Pga);
        // The `-rts` suffix is part of the navigation name; only `+pga` is stripped.
        let s: StrategySpec = "imu+geostar-rts+pga".parse().unwrap();
        assert_eq!(s.navigation, Strategy::ImuGeostarRts);
        assert_eq!(s.autofocus, Autofocus::Pga);
        assert_eq!("truth/rda".parse::<StrategySpec>().unwrap().name(), "truth");
        for bad in ["", "magic", "imu+pga+geostar", "truth/xyz", "pga"] {
            assert!(bad.parse::<StrategySpec>().is_err(), "'{bad}' was accepted");
        }
    }
}
