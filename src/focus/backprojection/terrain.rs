//! # Backprojection onto the processor's DEM
//!
//! On flat ground pixel `(x_k, r_j)` is `(x_k, sqrt(r_j² − H²), 0)` (parent module doc). With a
//! DEM that is not flat (`processing.dem`, [`crate::scene::topography::dem`]) it is the DEM
//! point at zero Doppler and slant range `r_j` from the nominal track,
//! `X = (x_k, y, h(x_k, y))` with `y² + (H − h)² = r_j²`, solved per pixel by the fixed point of
//! [`crate::scene::topography::ground_point`]. The image stays on the zero-Doppler grid in slant
//! range, so a target on the DEM peaks at its own closest-approach slant range
//! `sqrt(y_T² + (H − z_T)²)` and along-track position, as in every other focuser.
//!
//! Along the nominal track the range to `X` is `sqrt((x_k − v t)² + r_j²)` whatever its height,
//! so the DEM matters only through the track's deviation `d = P̂ − P_nom`: the pixel's LOS
//! error is `≈ −dy sin θ + dz cos θ` with the off-nadir angle `θ` of the **terrain** point,
//! which for a point `Δz` above the plane differs from the flat one's by
//! `Δθ ≈ Δz sin θ / (r cos θ)` (issue 18: at 10 km, 5 m of motion and 100 m of height that is
//! about 3 cm, 12 rad at X band). Backprojection onto the DEM removes it exactly for targets
//! on the DEM.
//!
//! **Data window.** A region's fast-time window is first bounded on flat ground. A DEM point
//! at the same nominal range is at most `2 |d|` farther or nearer from `P̂` (the triangle
//! inequality twice: `| |P̂ − X| − |P_nom − X| | ≤ |d|` for both points), so the window is
//! widened by twice the largest deviation over the region's pulses.
//!
//! Assumption: no layover (the fixed point's condition, `topography` module doc).

use super::{Prepared, Projector, Region};

impl Prepared {
    /// Pixel `(row, col)` of the region (region-relative): `[y, z]`, on the DEM or on flat
    /// ground; `None` inside the nadir.
    #[inline]
    pub(crate) fn point(&self, row: usize, col: usize) -> Option<[f64; 2]> {
        match &self.terrain {
            Some(points) => points[row * self.width + col],
            None => self.ground[col].map(|y| [y, 0.0]),
        }
    }
}

impl Projector<'_> {
    /// Every pixel of `region` on the DEM, `[row][col]` (module doc).
    pub(crate) fn terrain_points(&self, region: &Region) -> Vec<Option<[f64; 2]>> {
        use rayon::prelude::*;
        let rs: Vec<f64> = region.cols.clone().map(|j| self.r_m(j)).collect();
        let rows: Vec<usize> = region.rows.clone().collect();
        rows.par_iter()
            .flat_map_iter(|&k| {
                let x = self.x_m(k);
                rs.iter().map(move |&r| {
                    self.dem
                        .ground_point(x, r, self.altitude_m)
                        .map(|(y, z)| [y, z])
                })
            })
            .collect()
    }

    /// The largest `|P̂ − P_nom|` over `pulses`, m.
    pub(crate) fn largest_deviation_m(&self, pulses: std::ops::Range<usize>) -> f64 {
        pulses
            .map(|p| {
                let a = &self.track_m[p];
                let x_nom = self.speed_mps * p as f64 / self.prf_hz;
                ((a[0] - x_nom).powi(2) + a[1].powi(2) + (a[2] - self.altitude_m).powi(2)).sqrt()
            })
            .fold(0.0, f64::max)
    }
}
