//! # The CPHD 1.0.1 XML of sarmoco's phase history
//!
//! Elements in the order of `CPHD_schema_V1.0.1_2018_05_21.xsd`; numbers in Rust's shortest
//! round-trip text ([`crate::output::xml_write`]). What sarmoco does not model is left out
//! where the schema allows (Antenna, ErrorParameters, noise levels, support arrays).
//!
//! - **SceneCoordinates:** `IARP` is the SICD's reference point (mid-flight, reference
//!   range, on `z = 0`; [`crate::output::sicd::geometry::reference_point_local`]); the
//!   reference surface is the plane `z = 0` of the local frame, `uIAX` along track and `uIAY`
//!   toward the scene (so `uIAZ = uIAX × uIAY` is up). Image-area coordinates are therefore the
//!   local `(x − x_ref, y − y_ref)`.
//! - **Dwell:** `CODTimePoly = (x_ref + IAX) / v` (zero Doppler of the nominal track);
//!   `DwellTimePoly` is the main lobe's aperture time at the far range, `2 R_far λ / (La v)`
//!   (MODEL.md §3: the echo holds `|u| ≤ 1`), at most half the collection. The image area
//!   spans the swath's ground ranges and the along-track positions whose whole dwell the
//!   collection holds.
//! - **ReferenceGeometry:** CPHD D&I §6.5.1–6.5.2 (monostatic) at the reference vector, the
//!   middle pulse, as sarkit's `compute_reference_geometry` computes it.
//! - **TxRcv:** the reference waveform: one LFM chirp (`PulseLength = Tp`, `RFBandwidth = B`,
//!   `LFMRate = Kr`, centred on `f0`) and one receiver sampling at `fs` for `n_rg / fs`, not
//!   deramped (`LFMRate = 0`).
//! - **CollectionID Parameters:** `sarmoco_track` names the track the PVPs carry;
//!   `sarmoco_signal` states the transform from `raw.npy` ([`super::signal`]).

use super::pvp::{self, Pvp};
use super::signal::FxGrid;
use crate::geodesy::{ecef_to_enu_rotation, ecef_to_geodetic};
use crate::output::sicd::geometry::reference_point_local;
use crate::output::xml_write::Xml;
use crate::scene::Scene;
use nalgebra::Vector3;

/// The CPHD 1.0.1 namespace.
pub const CPHD_NS: &str = "http://api.nsgreg.nga.mil/schema/cphd/1.0.1";
/// The one channel's identifier.
pub const CHANNEL_ID: &str = "1";

/// The planar scene coordinates (module docs), ECF.
pub struct SceneFrame {
    pub iarp: Vector3<f64>,
    pub uiax: Vector3<f64>,
    pub uiay: Vector3<f64>,
    pub uiaz: Vector3<f64>,
    pub x_ref_m: f64,
    /// `(X1, Y1, X2, Y2)`, m.
    pub area_m: [f64; 4],
    pub dwell_s: f64,
    pub speed_mps: f64,
}

impl SceneFrame {
    pub fn of(scene: &Scene, pvps: &[Pvp]) -> Self {
        let frame = &scene.geo;
        let r = frame.rotation();
        let reference = reference_point_local(scene);
        let h = scene.platform.altitude_m;
        let v = scene.platform.speed_mps;
        let ground = |r_m: f64| (r_m * r_m - h * h).max(0.0).sqrt();
        let t_last = pvps.last().map_or(0.0, |p| p.tx_time_s);
        let aperture = 2.0 * scene.swath.far_range_m * scene.radar.wavelength_m()
            / (scene.radar.antenna_length_m * v);
        let dwell_s = aperture.min(0.5 * t_last);
        let (x_lo, x_hi) = (0.5 * v * dwell_s, v * (t_last - 0.5 * dwell_s));
        let uiax = Vector3::new(r[(0, 0)], r[(0, 1)], r[(0, 2)]);
        let uiay = Vector3::new(r[(1, 0)], r[(1, 1)], r[(1, 2)]);
        Self {
            iarp: frame.to_ecef(reference),
            uiax,
            uiay,
            uiaz: uiax.cross(&uiay),
            x_ref_m: reference[0],
            area_m: [
                x_lo - reference[0],
                ground(scene.swath.near_range_m) - reference[1],
                x_hi - reference[0],
                ground(scene.swath.far_range_m) - reference[1],
            ],
            dwell_s,
            speed_mps: v,
        }
    }
    /// Image-area coordinates of an ECF point.
    pub fn iac(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let d = p - self.iarp;
        Vector3::new(d.dot(&self.uiax), d.dot(&self.uiay), d.dot(&self.uiaz))
    }
    fn cod_time_s(&self, iax: f64) -> f64 {
        (self.x_ref_m + iax) / self.speed_mps
    }
}

/// CPHD D&I §6.5.2 for a monostatic ARP against the SRP, as sarkit computes it.
struct Monostatic {
    arp: Vector3<f64>,
    varp: Vector3<f64>,
    side: &'static str,
    slant_m: f64,
    ground_m: f64,
    dca_deg: f64,
    graze_deg: f64,
    azim_deg: f64,
    twist_deg: f64,
    slope_deg: f64,
    layover_deg: f64,
}

fn monostatic(arp: Vector3<f64>, varp: Vector3<f64>, srp: Vector3<f64>) -> Monostatic {
    let g = ecef_to_geodetic(&srp);
    let enu = ecef_to_enu_rotation(g.lat_deg, g.lon_deg);
    let row = |i: usize| Vector3::new(enu[(i, 0)], enu[(i, 1)], enu[(i, 2)]);
    let (ueast, unor, uup) = (row(0), row(1), row(2));
    let r = (arp - srp).norm();
    let uarp = (arp - srp) / r;
    let rdot = uarp.dot(&varp);
    let ea = arp
        .normalize()
        .dot(&srp.normalize())
        .clamp(-1.0, 1.0)
        .acos();
    let uvarp = varp.normalize();
    let left = arp.normalize().cross(&uvarp);
    let look = if left.dot(&uarp) < 0.0 { 1.0 } else { -1.0 };
    let ugpy = uup.cross(&uarp).normalize();
    let ugpx = ugpy.cross(&uup);
    let graz = uarp.dot(&ugpx).clamp(-1.0, 1.0).acos();
    let azim = ugpx.dot(&ueast).atan2(ugpx.dot(&unor));
    let uspn = (uarp.cross(&uvarp) * look).normalize();
    let twist = -uspn.dot(&ugpy).clamp(-1.0, 1.0).asin();
    let slope = uup.dot(&uspn).clamp(-1.0, 1.0).acos();
    let lo = (-uspn).dot(&ueast).atan2((-uspn).dot(&unor));
    Monostatic {
        arp,
        varp,
        side: if look > 0.0 { "L" } else { "R" },
        slant_m: r,
        ground_m: srp.norm() * ea,
        dca_deg: (-rdot / varp.norm()).clamp(-1.0, 1.0).acos().to_degrees(),
        graze_deg: graz.to_degrees(),
        azim_deg: azim.to_degrees().rem_euclid(360.0),
        twist_deg: twist.to_degrees(),
        slope_deg: slope.to_degrees(),
        layover_deg: lo.to_degrees().rem_euclid(360.0),
    }
}

/// What the XML needs besides the scene.
pub struct Layout<'a> {
    pub scene: &'a Scene,
    pub track_name: &'a str,
    pub fx: FxGrid,
    pub pvps: &'a [Pvp],
}

fn ll(x: &mut Xml, tag: &str, attrs: &str, p: &Vector3<f64>) {
    let g = ecef_to_geodetic(p);
    x.open(tag, attrs);
    x.leaf("Lat", g.lat_deg);
    x.leaf("Lon", g.lon_deg);
    x.close(tag);
}

fn xy(x: &mut Xml, tag: &str, a: f64, b: f64) {
    x.open(tag, "");
    x.leaf("X", a);
    x.leaf("Y", b);
    x.close(tag);
}

/// `SceneCoordinates/ImageGrid` over the image area: lines along track every `La/4` (half
/// the azimuth resolution `La/2`), samples in ground range every half slant-range cell
/// projected to the ground at the reference range, `c/(4B) · r_ref/y_ref`.
fn image_grid(x: &mut Xml, sc: &Scene, sf: &SceneFrame) {
    let [x1, y1, x2, y2] = sf.area_m;
    let r = sc.swath.reference_range_m();
    let y_ref = reference_point_local(sc)[1];
    let dx = 0.25 * sc.radar.antenna_length_m;
    let dy = 0.5 * sc.radar.slant_resolution_m() * r / y_ref;
    // CPHD D&I §6.2: pixel centres at (line − IARP line) · spacing; the grid's edge is half a
    // pixel before the first.
    let lines = ((x2 - x1) / dx).ceil().max(1.0);
    let samples = ((y2 - y1) / dy).ceil().max(1.0);
    x.open("ImageGrid", "");
    x.open("IARPLocation", "");
    x.leaf("Line", -x1 / dx - 0.5);
    x.leaf("Sample", -y1 / dy - 0.5);
    x.close("IARPLocation");
    x.open("IAXExtent", "");
    x.leaf("LineSpacing", dx);
    x.leaf("FirstLine", 0);
    x.leaf("NumLines", lines as u64);
    x.close("IAXExtent");
    x.open("IAYExtent", "");
    x.leaf("SampleSpacing", dy);
    x.leaf("FirstSample", 0);
    x.leaf("NumSamples", samples as u64);
    x.close("IAYExtent");
    x.close("ImageGrid");
}

/// The CPHD XML document (without an XML declaration).
pub fn cphd_xml(l: &Layout) -> String {
    let sc = l.scene;
    let r = &sc.radar;
    let g = sc.data_grid();
    let pv = l.pvps;
    let sf = SceneFrame::of(sc, pv);
    let mut x = Xml::default();
    x.open("CPHD", &format!(" xmlns=\"{CPHD_NS}\""));

    x.open("CollectionID", "");
    x.collection_identity(&format!("{}_{}", sc.name, l.track_name));
    x.leaf("ReleaseInfo", "UNRESTRICTED");
    x.param("sarmoco_version", env!("CARGO_PKG_VERSION"));
    x.param("sarmoco_track", l.track_name);
    x.param(
        "sarmoco_signal",
        "FFT(raw.npy pulse) / FFT(chirp replica) * exp(+j2pi((f0+f) TOA_SRP - f fast_time_start_s)), in-band bins; README CPHD",
    );
    x.close("CollectionID");

    let fold = |f: fn(&Pvp) -> f64, min: bool| {
        pv.iter().map(f).fold(
            if min {
                f64::INFINITY
            } else {
                f64::NEG_INFINITY
            },
            |a, b| {
                if min { a.min(b) } else { a.max(b) }
            },
        )
    };
    let (toa_min, toa_max) = (fold(|p| p.toa1_s, true), fold(|p| p.toa2_s, false));
    let (fx1, fx2) = (l.fx.sc0_hz(), l.fx.fx2_hz());
    x.open("Global", "");
    x.leaf("DomainType", "FX");
    x.leaf("SGN", -1);
    x.open("Timeline", "");
    x.leaf("CollectionStart", crate::output::sicd::COLLECT_START);
    x.leaf("TxTime1", fold(|p| p.tx_time_s, true));
    x.leaf("TxTime2", fold(|p| p.tx_time_s, false));
    x.close("Timeline");
    x.open("FxBand", "");
    x.leaf("FxMin", fx1);
    x.leaf("FxMax", fx2);
    x.close("FxBand");
    x.open("TOASwath", "");
    x.leaf("TOAMin", toa_min);
    x.leaf("TOAMax", toa_max);
    x.close("TOASwath");
    x.close("Global");

    x.open("SceneCoordinates", "");
    x.leaf("EarthModel", "WGS_84");
    x.open("IARP", "");
    x.xyz("ECF", &sf.iarp);
    let ig = ecef_to_geodetic(&sf.iarp);
    x.open("LLH", "");
    x.leaf("Lat", ig.lat_deg);
    x.leaf("Lon", ig.lon_deg);
    x.leaf("HAE", ig.height_m);
    x.close("LLH");
    x.close("IARP");
    x.open("ReferenceSurface", "");
    x.open("Planar", "");
    x.xyz("uIAX", &sf.uiax);
    x.xyz("uIAY", &sf.uiay);
    x.close("Planar");
    x.close("ReferenceSurface");
    let [x1, y1, x2, y2] = sf.area_m;
    x.open("ImageArea", "");
    xy(&mut x, "X1Y1", x1, y1);
    xy(&mut x, "X2Y2", x2, y2);
    x.close("ImageArea");
    // Clockwise on the map: the local (x, y) is a proper rotation of (east, north).
    x.open("ImageAreaCornerPoints", "");
    for (i, (a, b)) in [(x1, y1), (x1, y2), (x2, y2), (x2, y1)].iter().enumerate() {
        let p = sf.iarp + sf.uiax * *a + sf.uiay * *b;
        ll(&mut x, "IACP", &format!(" index=\"{}\"", i + 1), &p);
    }
    x.close("ImageAreaCornerPoints");
    image_grid(&mut x, sc, &sf);
    x.close("SceneCoordinates");

    x.open("Data", "");
    x.leaf("SignalArrayFormat", "CF8");
    x.leaf("NumBytesPVP", pvp::NUM_BYTES_PVP);
    x.leaf("NumCPHDChannels", 1);
    x.open("Channel", "");
    x.leaf("Identifier", CHANNEL_ID);
    x.leaf("NumVectors", pv.len());
    x.leaf("NumSamples", l.fx.n_samples);
    x.leaf("SignalArrayByteOffset", 0);
    x.leaf("PVPArrayByteOffset", 0);
    x.close("Channel");
    x.leaf("NumSupportArrays", 0);
    x.close("Data");

    let all_same = |f: fn(&Pvp) -> u64| pv.iter().all(|p| f(p) == f(&pv[0]));
    let toa_fixed = all_same(|p| p.toa1_s.to_bits()) && all_same(|p| p.toa2_s.to_bits());
    let srp_fixed = pv.iter().all(|p| p.srp_pos == pv[0].srp_pos);
    let ref_index = pv.len() / 2;
    x.open("Channel", "");
    x.leaf("RefChId", CHANNEL_ID);
    x.leaf("FXFixedCPHD", true);
    x.leaf("TOAFixedCPHD", toa_fixed);
    x.leaf("SRPFixedCPHD", srp_fixed);
    x.open("Parameters", "");
    x.leaf("Identifier", CHANNEL_ID);
    x.leaf("RefVectorIndex", ref_index);
    x.leaf("FXFixed", true);
    x.leaf("TOAFixed", toa_fixed);
    x.leaf("SRPFixed", srp_fixed);
    x.leaf("SignalNormal", true);
    x.open("Polarization", "");
    x.leaf("TxPol", "V");
    x.leaf("RcvPol", "V");
    x.close("Polarization");
    x.leaf("FxC", 0.5 * (fx1 + fx2));
    x.leaf("FxBW", fx2 - fx1);
    x.leaf("TOASaved", toa_max - toa_min);
    x.open("DwellTimes", "");
    x.leaf("CODId", "COD");
    x.leaf("DwellId", "DWELL");
    x.close("DwellTimes");
    x.open("TxRcv", "");
    x.leaf("TxWFId", "CHIRP");
    x.leaf("RcvId", "RCV");
    x.close("TxRcv");
    x.close("Parameters");
    x.close("Channel");

    x.open("PVP", "");
    let mut offset = 0;
    for (name, words, format) in pvp::FIELDS {
        x.open(name, "");
        x.leaf("Offset", offset);
        x.leaf("Size", words);
        x.leaf("Format", format);
        x.close(name);
        offset += words;
    }
    x.close("PVP");

    x.open("Dwell", "");
    x.leaf("NumCODTimes", 1);
    x.open("CODTime", "");
    x.leaf("Identifier", "COD");
    x.poly2(
        "CODTimePoly",
        &[&[sf.x_ref_m / sf.speed_mps], &[1.0 / sf.speed_mps]],
    );
    x.close("CODTime");
    x.leaf("NumDwellTimes", 1);
    x.open("DwellTime", "");
    x.leaf("Identifier", "DWELL");
    x.poly2("DwellTimePoly", &[&[sf.dwell_s]]);
    x.close("DwellTime");
    x.close("Dwell");

    let rv = &pv[ref_index];
    let srp_iac = sf.iac(&rv.srp_pos);
    let m = monostatic(
        (rv.tx_pos + rv.rcv_pos) / 2.0,
        (rv.tx_vel + rv.rcv_vel) / 2.0,
        rv.srp_pos,
    );
    let (r_tx, r_rcv) = (
        (rv.tx_pos - rv.srp_pos).norm(),
        (rv.rcv_pos - rv.srp_pos).norm(),
    );
    x.open("ReferenceGeometry", "");
    x.open("SRP", "");
    x.xyz("ECF", &rv.srp_pos);
    x.xyz("IAC", &srp_iac);
    x.close("SRP");
    x.leaf(
        "ReferenceTime",
        rv.tx_time_s + r_tx / (r_tx + r_rcv) * (rv.rcv_time_s - rv.tx_time_s),
    );
    x.leaf("SRPCODTime", sf.cod_time_s(srp_iac.x));
    x.leaf("SRPDwellTime", sf.dwell_s);
    x.open("Monostatic", "");
    x.xyz("ARPPos", &m.arp);
    x.xyz("ARPVel", &m.varp);
    x.leaf("SideOfTrack", m.side);
    x.leaf("SlantRange", m.slant_m);
    x.leaf("GroundRange", m.ground_m);
    x.leaf("DopplerConeAngle", m.dca_deg);
    x.leaf("GrazeAngle", m.graze_deg);
    x.leaf("IncidenceAngle", 90.0 - m.graze_deg);
    x.leaf("AzimuthAngle", m.azim_deg);
    x.leaf("TwistAngle", m.twist_deg);
    x.leaf("SlopeAngle", m.slope_deg);
    x.leaf("LayoverAngle", m.layover_deg);
    x.close("Monostatic");
    x.close("ReferenceGeometry");

    x.open("TxRcv", "");
    x.leaf("NumTxWFs", 1);
    x.open("TxWFParameters", "");
    x.leaf("Identifier", "CHIRP");
    x.leaf("PulseLength", r.pulse_len_s);
    x.leaf("RFBandwidth", r.bandwidth_hz);
    x.leaf("FreqCenter", r.carrier_hz);
    x.leaf("LFMRate", r.chirp_rate_hz_per_s());
    x.leaf("Polarization", "V");
    x.close("TxWFParameters");
    x.leaf("NumRcvs", 1);
    x.open("RcvParameters", "");
    x.leaf("Identifier", "RCV");
    x.leaf("WindowLength", g.n_rg as f64 / g.sample_rate_hz);
    x.leaf("SampleRate", g.sample_rate_hz);
    x.leaf("IFFilterBW", g.sample_rate_hz);
    x.leaf("FreqCenter", r.carrier_hz);
    x.leaf("Polarization", "V");
    x.close("RcvParameters");
    x.close("TxRcv");

    x.close("CPHD");
    x.text
}
