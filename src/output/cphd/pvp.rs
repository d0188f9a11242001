//! # The per-vector parameters (PVP) of sarmoco's CPHD
//!
//! One vector per pulse `k`, in ECF (the scene's local frame on WGS-84 at `[geo]`,
//! [`crate::geodesy::LocalFrame`]). Every required PVP of CPHD 1.0.1 (D&I §4, Table 4-1) and
//! `SIGNAL`, as big-endian F8 (I8 for `SIGNAL`), in this order: 28 words, 224 bytes.
//!
//! - **Times:** `TxTime = k / PRF` after `Global/Timeline/CollectionStart` (slow time 0);
//!   `RcvTime = TxTime + τ_srp`, the SRP echo's arrival.
//! - **Positions:** the track the file carries, as given at the pulse times: the true APC by
//!   default, or a strategy's estimate. **Stop-and-go** (MODEL.md §2): the echo was made with
//!   the platform at its transmit position, so `RcvPos = TxPos` and `RcvVel = TxVel`; a
//!   processor using these PVPs gets exactly the simulated ranges.
//! - **Velocities:** central differences of the positions (one-sided at the ends), the
//!   track's own velocity to `O(Δt²)` (about 10⁻⁷ m/s for the paper's motion at 600 Hz).
//! - **SRP:** moves with the nominal track, a stripmap's natural choice: the ground point
//!   `(v t_k, y_ref, 0)` broadside of the nominal APC at the reference range
//!   (`y_ref = sqrt(r_ref² − H²)`, the SICD's reference point at every pulse). `τ_srp =
//!   (|TxPos − SRPPos| + |RcvPos − SRPPos|) / c`.
//! - **Band:** `FX1 = SC0`, `FX2` the last sample's frequency, `SCSS = fs / n_rg`
//!   ([`super::signal`]).
//! - **Swath:** `TOA1 = τ0 + Tp/2 − τ_srp`, `TOA2 = τ0 + n_rg/fs − Tp/2 − τ_srp`: the delays
//!   whose whole pulse lies in the raw window (MODEL.md §3's window holds the swath's echoes
//!   whole), relative to the SRP.
//! - **Doppler:** `aFDOP = −(2/c) V̂·(APC − SRP)/|APC − SRP|`, `aFRR1 = 2 fx_C / (c Kr)`,
//!   `aFRR2 = 2 / (c Kr)` (the LFM rate `Kr` of `TxRcv`), `TDTropoSRP = 0` (no troposphere is
//!   modelled), `SIGNAL = 1`.

use super::signal::FxGrid;
use crate::geodesy::LocalFrame;
use crate::scene::{C_MPS, Scene};
use crate::trajectory::Track;
use nalgebra::Vector3;

/// `(name, words, Format)` in file order.
pub const FIELDS: [(&str, usize, &str); 18] = [
    ("TxTime", 1, "F8"),
    ("TxPos", 3, XYZ),
    ("TxVel", 3, XYZ),
    ("RcvTime", 1, "F8"),
    ("RcvPos", 3, XYZ),
    ("RcvVel", 3, XYZ),
    ("SRPPos", 3, XYZ),
    ("aFDOP", 1, "F8"),
    ("aFRR1", 1, "F8"),
    ("aFRR2", 1, "F8"),
    ("FX1", 1, "F8"),
    ("FX2", 1, "F8"),
    ("TOA1", 1, "F8"),
    ("TOA2", 1, "F8"),
    ("TDTropoSRP", 1, "F8"),
    ("SC0", 1, "F8"),
    ("SCSS", 1, "F8"),
    ("SIGNAL", 1, "I8"),
];
const XYZ: &str = "X=F8;Y=F8;Z=F8;";

/// Bytes per vector.
pub const NUM_BYTES_PVP: usize = 28 * 8;

/// One vector's parameters (module docs), s, m, m/s, Hz.
#[derive(Debug, Clone, PartialEq)]
pub struct Pvp {
    pub tx_time_s: f64,
    pub tx_pos: Vector3<f64>,
    pub tx_vel: Vector3<f64>,
    pub rcv_time_s: f64,
    pub rcv_pos: Vector3<f64>,
    pub rcv_vel: Vector3<f64>,
    pub srp_pos: Vector3<f64>,
    pub afdop: f64,
    pub afrr1: f64,
    pub afrr2: f64,
    pub fx1_hz: f64,
    pub fx2_hz: f64,
    pub toa1_s: f64,
    pub toa2_s: f64,
    pub td_tropo_srp_s: f64,
    pub sc0_hz: f64,
    pub scss_hz: f64,
    pub signal: i64,
}

impl Pvp {
    /// The SRP's two-way time of arrival, `(|Tx − SRP| + |Rcv − SRP|) / c`.
    pub fn toa_srp_s(&self) -> f64 {
        ((self.tx_pos - self.srp_pos).norm() + (self.rcv_pos - self.srp_pos).norm()) / C_MPS
    }

    /// The 224 big-endian bytes of this vector.
    pub fn write_be(&self, out: &mut Vec<u8>) {
        let mut f = |v: f64| out.extend_from_slice(&v.to_be_bytes());
        f(self.tx_time_s);
        self.tx_pos.iter().for_each(|v| f(*v));
        self.tx_vel.iter().for_each(|v| f(*v));
        f(self.rcv_time_s);
        self.rcv_pos.iter().for_each(|v| f(*v));
        self.rcv_vel.iter().for_each(|v| f(*v));
        self.srp_pos.iter().for_each(|v| f(*v));
        for v in [
            self.afdop,
            self.afrr1,
            self.afrr2,
            self.fx1_hz,
            self.fx2_hz,
            self.toa1_s,
            self.toa2_s,
            self.td_tropo_srp_s,
            self.sc0_hz,
            self.scss_hz,
        ] {
            f(v);
        }
        out.extend_from_slice(&self.signal.to_be_bytes());
    }
}

/// The SRP of pulse time `t_s` in the local frame (module docs).
pub fn srp_local(scene: &Scene, t_s: f64) -> [f64; 3] {
    let y_ref = crate::output::sicd::geometry::reference_point_local(scene)[1];
    [scene.platform.speed_mps * t_s, y_ref, 0.0]
}

/// Central differences of `track` (one-sided at its ends), m/s.
pub fn velocities_local(track: &Track) -> Vec<[f64; 3]> {
    let (t, p) = (&track.t_s, &track.position_m);
    let n = p.len();
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            let dt = t[b] - t[a];
            std::array::from_fn(|i| {
                if dt > 0.0 {
                    (p[b][i] - p[a][i]) / dt
                } else {
                    0.0
                }
            })
        })
        .collect()
}

/// The vectors of `scene` along `track` (positions at the pulse times, local frame).
pub fn vectors(scene: &Scene, track: &Track, fx: &FxGrid) -> Vec<Pvp> {
    let frame: &LocalFrame = &scene.geo;
    let to_ecf_dir = frame.rotation().transpose();
    let g = scene.data_grid();
    let tp = scene.radar.pulse_len_s;
    let kr = scene.radar.chirp_rate_hz_per_s();
    let window_s = g.n_rg as f64 / g.sample_rate_hz;
    let (fx1, fx2) = (fx.sc0_hz(), fx.fx2_hz());
    let fx_c = 0.5 * (fx1 + fx2);
    let vel = velocities_local(track);
    track
        .t_s
        .iter()
        .zip(&track.position_m)
        .zip(&vel)
        .map(|((&t, p), v)| {
            let pos = frame.to_ecef(*p);
            let vel = to_ecf_dir * Vector3::from(*v);
            let srp = frame.to_ecef(srp_local(scene, t));
            let mut pvp = Pvp {
                tx_time_s: t,
                tx_pos: pos,
                tx_vel: vel,
                rcv_time_s: 0.0,
                rcv_pos: pos,
                rcv_vel: vel,
                srp_pos: srp,
                afdop: 0.0,
                afrr1: 2.0 * fx_c / (C_MPS * kr),
                afrr2: 2.0 / (C_MPS * kr),
                fx1_hz: fx1,
                fx2_hz: fx2,
                toa1_s: 0.0,
                toa2_s: 0.0,
                td_tropo_srp_s: 0.0,
                sc0_hz: fx.sc0_hz(),
                scss_hz: fx.df_hz,
                signal: 1,
            };
            let toa = pvp.toa_srp_s();
            pvp.rcv_time_s = t + toa;
            pvp.toa1_s = g.fast_time_start_s + 0.5 * tp - toa;
            pvp.toa2_s = g.fast_time_start_s + window_s - 0.5 * tp - toa;
            pvp.afdop = -2.0 / C_MPS * vel.dot(&(pos - srp).normalize());
            pvp
        })
        .collect()
}
