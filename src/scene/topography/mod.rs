//! # Topography: terrain heights of the scene, and the heights the processor believes
//!
//! `[topography]` gives the scene's terrain, the truth the echo sees; `processing.dem` gives the
//! processor's digital elevation model (DEM), the only heights MoCo and focusing are handed
//! ([`dem`]). Both are a [`HeightField`]:
//!
//! - **flat**: `z = 0` everywhere (no `[topography]`; `processing.dem = "flat"`);
//! - **grid**: a float32 `.npy` (heights in metres) or a 16-bit greyscale PNG
//!   (`z = height_offset_m + height_scale_m · v / 65535`), on the ground-grid convention of
//!   `[[surfaces]]` (`scene::surface`): pixel `[row, col]` covers
//!   `x ∈ origin_x + row·dx + [0, dx)`, `y ∈ origin_y + col·dy + [0, dy)`, rows along track,
//!   columns across. A pixel's height belongs to its **centre**; between centres the height is
//!   bilinear, between the outermost centres and the grid's edge it is the edge value, and
//!   **outside the grid it is 0** (a step where the grid's border is not at 0: give the map a
//!   border at height 0 to avoid it);
//! - **hill** (`"builtin:hill"`): the Gaussian
//!   `z = hill_height_m · exp(−|p − hill_centre_m|² / (2 hill_width_m²))`, evaluated
//!   analytically (defaults: 300 m high, `hill_width_m` = 500 m, centred on the track's midpoint
//!   at the swath centre's ground range). Its steepest slope is
//!   `hill_height_m / hill_width_m · e^{−1/2}` (0.36, 20°, by default).
//!
//! **Slant range to ground.** A pixel of the zero-Doppler grid (azimuth `x`, slant range `r`
//! from the nominal track `(x, 0, H)`) is the terrain point `(x, y, h(x, y))` with
//! `y² + (H − h(x, y))² = r²` ([`ground_point`]), solved by the fixed point
//! `y ← sqrt(r² − (H − h(x, y))²)` from the flat-ground `y`. Its contraction factor is
//! `|∂y/∂y_prev| = (H − h) |∂h/∂y| / y = |∂h/∂y| / tan θ`, `θ` the off-nadir angle: below 1
//! as long as the terrain faces the radar less steeply than the local grazing angle allows,
//! which is exactly the condition for **no layover** (0.21 for the default hill at 10 km). A
//! slope steeper than that (layover) has several ground points at one slant range and is not
//! modelled: the iteration then stops after [`GROUND_ITERATIONS`] steps at an unconverged point.
//!
//! Assumptions: heights are single-valued over the ground (no overhangs); the grid's
//! bilinear surface is continuous but its slope is not (it does not matter to ranges).

pub mod dem;
mod load;

pub use dem::{Dem, DemSource};
pub use load::{RawTopography, resolve_paths, validate_topography};

/// The fixed point's step budget ([`ground_point`]): at a contraction factor of
/// 0.5 it reaches 10⁻¹² m in 45 steps.
pub const GROUND_ITERATIONS: usize = 64;

/// A height grid: `rows × cols` heights (m), row-major, rows along track (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct HeightGrid {
    pub rows: usize,
    pub cols: usize,
    pub heights_m: Vec<f64>,
    pub origin_m: [f64; 2],
    pub pixel_m: [f64; 2],
}

impl HeightGrid {
    /// Bilinear height at `(x, y)` between pixel centres, edge value up to the grid's edge,
    /// 0 outside it (module doc).
    pub fn height_m(&self, x: f64, y: f64) -> f64 {
        let u = (x - self.origin_m[0]) / self.pixel_m[0];
        let w = (y - self.origin_m[1]) / self.pixel_m[1];
        if !(u >= 0.0 && w >= 0.0 && u < self.rows as f64 && w < self.cols as f64) {
            return 0.0;
        }
        let axis = |s: f64, n: usize| {
            let c = (s - 0.5).clamp(0.0, (n - 1) as f64);
            let i = (c as usize).min(n.saturating_sub(2));
            (i, (i + 1).min(n - 1), c - i as f64)
        };
        let (i0, i1, a) = axis(u, self.rows);
        let (j0, j1, b) = axis(w, self.cols);
        let at = |i: usize, j: usize| self.heights_m[i * self.cols + j];
        (1.0 - a) * ((1.0 - b) * at(i0, j0) + b * at(i0, j1))
            + a * ((1.0 - b) * at(i1, j0) + b * at(i1, j1))
    }
}

/// Terrain heights over the ground (module doc).
#[derive(Debug, Clone, PartialEq, Default)]
pub enum HeightField {
    /// `z = 0`.
    #[default]
    Flat,
    /// A height grid read from a file.
    Grid(HeightGrid),
    /// The built-in Gaussian hill.
    Hill {
        centre_m: [f64; 2],
        height_m: f64,
        width_m: f64,
    },
}

impl HeightField {
    /// True for `z = 0` everywhere.
    pub fn is_flat(&self) -> bool {
        matches!(self, HeightField::Flat)
    }

    /// Height of the terrain at ground position `(x, y)`, m.
    pub fn height_m(&self, x: f64, y: f64) -> f64 {
        match self {
            HeightField::Flat => 0.0,
            HeightField::Grid(g) => g.height_m(x, y),
            HeightField::Hill {
                centre_m,
                height_m,
                width_m,
            } => {
                let (dx, dy) = (x - centre_m[0], y - centre_m[1]);
                height_m * (-(dx * dx + dy * dy) / (2.0 * width_m * width_m)).exp()
            }
        }
    }

    /// The highest point of the field, m (0 when flat or entirely below 0).
    pub fn max_height_m(&self) -> f64 {
        match self {
            HeightField::Flat => 0.0,
            HeightField::Grid(g) => g.heights_m.iter().copied().fold(0.0, f64::max),
            HeightField::Hill { height_m, .. } => height_m.max(0.0),
        }
    }
}

/// The terrain point at zero Doppler and slant range `r_m` from the nominal track at along-track
/// position `x_m` and altitude `altitude_m`, on the surface `height(x, y)`: `(y, z)`, or `None`
/// inside the nadir (module doc, "Slant range to ground"). With `height` identically 0 it is
/// `(sqrt(r² − H²), 0)` exactly, the flat-ground point.
pub fn ground_point(
    height: impl Fn(f64, f64) -> f64,
    x_m: f64,
    r_m: f64,
    altitude_m: f64,
) -> Option<(f64, f64)> {
    let y = ground_range_m(r_m, altitude_m, 0.0)?;
    let z = height(x_m, y);
    if z == 0.0 {
        return Some((y, 0.0));
    }
    iterate_ground_point(height, x_m, r_m, altitude_m, (y, z))
}

/// [`ground_point`] started from the ground range `y_start_m` of a point nearby (a warm start:
/// a metre along track on a smooth DEM converges in fewer steps than the cold start from the
/// flat point); the same fixed point, to its 10⁻⁹ m tolerance.
pub fn ground_point_from(
    height: impl Fn(f64, f64) -> f64,
    x_m: f64,
    r_m: f64,
    altitude_m: f64,
    y_start_m: f64,
) -> Option<(f64, f64)> {
    let z = height(x_m, y_start_m);
    iterate_ground_point(height, x_m, r_m, altitude_m, (y_start_m, z))
}

/// The ground range of slant range `r_m` from `altitude_m` to height `h_m`; `None` inside the
/// nadir.
fn ground_range_m(r_m: f64, altitude_m: f64, h_m: f64) -> Option<f64> {
    let g2 = r_m * r_m - (altitude_m - h_m) * (altitude_m - h_m);
    (g2 > 0.0).then(|| g2.sqrt())
}

fn iterate_ground_point(
    height: impl Fn(f64, f64) -> f64,
    x_m: f64,
    r_m: f64,
    altitude_m: f64,
    (mut y, mut z): (f64, f64),
) -> Option<(f64, f64)> {
    for _ in 0..GROUND_ITERATIONS {
        let next = ground_range_m(r_m, altitude_m, z)?;
        let done = (next - y).abs() <= 1e-9;
        y = next;
        z = height(x_m, y);
        if done {
            break;
        }
    }
    Some((y, z))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bilinear lookup: exact at pixel centres, linear between them, 0 outside the grid.
    #[test]
    fn grid_lookup_is_bilinear_between_centres_and_zero_outside() {
        let g = HeightGrid {
            rows: 2,
            cols: 3,
            heights_m: vec![0.0, 10.0, 20.0, 100.0, 110.0, 120.0],
            origin_m: [100.0, 1000.0],
            pixel_m: [10.0, 5.0],
        };
        // Centres at x = 105, 115; y = 1002.5, 1007.5, 1012.5.
        assert_eq!(g.height_m(105.0, 1002.5), 0.0);
        assert_eq!(g.height_m(115.0, 1012.5), 120.0);
        let mid = g.height_m(110.0, 1005.0);
        assert!((mid - 55.0).abs() < 1e-12, "mid-cell height {mid}, want 55");
        assert_eq!(g.height_m(99.9, 1005.0), 0.0);
        assert_eq!(g.height_m(110.0, 1015.1), 0.0);
        assert_eq!(g.height_m(101.0, 1002.5), 0.0, "edge value up to the edge");
    }

    /// The ground point lies on the terrain at the asked slant range.
    #[test]
    fn ground_point_is_on_the_terrain_at_the_slant_range() {
        let hill = HeightField::Hill {
            centre_m: [0.0, 8660.0],
            height_m: 300.0,
            width_m: 500.0,
        };
        let h = 5000.0;
        for r in [9800.0, 9900.0, 10_000.0, 10_100.0] {
            let (y, z) = ground_point(|x, y| hill.height_m(x, y), 0.0, r, h).unwrap();
            assert!(
                (z - hill.height_m(0.0, y)).abs() < 1e-9,
                "z {z} off the terrain"
            );
            let range = (y * y + (h - z) * (h - z)).sqrt();
            assert!((range - r).abs() < 1e-8, "range {range} m, want {r} m");
        }
        let flat = ground_point(|_, _| 0.0, 0.0, 10_000.0, h).unwrap();
        assert_eq!(flat, ((10_000.0f64 * 10_000.0 - h * h).sqrt(), 0.0));
    }
}
