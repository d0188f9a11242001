//! # The SICD 1.3 XML of a sarmoco SLC
//!
//! The elements in the order of `SICD_schema_V1.3.0_2021_11_30.xsd`. Numbers are Rust's
//! shortest round-trip text, so a reader gets the f64 that was computed. What sarmoco does
//! not model is left out where the schema allows (Radiometric, Antenna, ErrorStatistics),
//! never invented.
//!
//! - **Grid:** `SLANT`, `RGZERO`. Row: `ImpRespBW = 2B/c`, `KCtr = 2 f0 / c`; column:
//!   `ImpRespBW = B_a / v` (the processed Doppler band over the speed), `KCtr = 0` (zero
//!   Doppler). `DeltaK1,2 = ∓ImpRespBW/2`, `DeltaKCOAPoly = 0`. `ImpRespWid` is the theory's
//!   IRW (MODEL.md §8), computed from the actual weighting. `Sgn = −1` (the phase
//!   `exp(−j4π f0 R/c)` of MODEL.md §3).
//! - **Weighting:** `WgtType/WindowName` names the window (`UNIFORM`, `HANNING`, `HAMMING`,
//!   `TAYLOR`, `KAISER`) and a `Parameter` `sarmoco_window` gives it in the scene-file syntax;
//!   in azimuth the two-way antenna pattern `sinc²(La f / 2v)` multiplies it (`…*SINC2_ANTENNA`,
//!   with `antenna_length_m` and `speed_mps`). `WgtFunct` samples the whole amplitude
//!   weighting across the band, for any reader.
//! - **ImageFormation:** `RMA` with `INCA` (zero-Doppler, closest-approach geometry) for every
//!   focuser: `RMAlgoType` `RG_DOP` for range-Doppler and the backprojections (which form the
//!   same grid), `CSA` for chirp scaling, `OMEGA_K` for ω-K; the focuser, strategy and MoCo
//!   order are `Processing` entries. `DRateSFPoly = 1` (a straight track at constant speed).

use super::SicdProduct;
use super::geometry::SicdGeometry;
use crate::numerics::window::Window;
use crate::output::xml_write::Xml;
use crate::scene::{C_MPS, Focuser};
use nalgebra::Vector3;

/// The SICD 1.3 namespace.
pub const SICD_NS: &str = "urn:SICD:1.3.0";

/// Samples of `WgtFunct` across the band.
const WGT_SAMPLES: usize = 257;

fn window_name(w: &Window) -> &'static str {
    match w {
        Window::Uniform => "UNIFORM",
        Window::Hann => "HANNING",
        Window::Hamming { .. } => "HAMMING",
        Window::Taylor { .. } => "TAYLOR",
        Window::Kaiser { .. } => "KAISER",
    }
}

/// One Grid direction (SICD `DirParamType`).
struct Direction<'a> {
    uvect: Vector3<f64>,
    ss_m: f64,
    imp_resp_wid_m: f64,
    imp_resp_bw_cyc_per_m: f64,
    kctr_cyc_per_m: f64,
    window: &'a Window,
    /// `(antenna_length_m, speed_mps, band_hz)`: the two-way pattern over the band.
    antenna: Option<(f64, f64, f64)>,
}

fn direction(x: &mut Xml, tag: &str, d: &Direction) {
    x.open(tag, "");
    x.xyz("UVectECF", &d.uvect);
    x.leaf("SS", d.ss_m);
    x.leaf("ImpRespWid", d.imp_resp_wid_m);
    x.leaf("Sgn", -1);
    x.leaf("ImpRespBW", d.imp_resp_bw_cyc_per_m);
    x.leaf("KCtr", d.kctr_cyc_per_m);
    x.leaf("DeltaK1", -0.5 * d.imp_resp_bw_cyc_per_m);
    x.leaf("DeltaK2", 0.5 * d.imp_resp_bw_cyc_per_m);
    x.poly2("DeltaKCOAPoly", &[&[0.0]]);
    x.open("WgtType", "");
    let base = window_name(d.window);
    match d.antenna {
        None => x.leaf("WindowName", base),
        Some(_) => x.leaf("WindowName", format!("{base}*SINC2_ANTENNA")),
    }
    match d.window {
        Window::Hamming { alpha } => x.param("COEFFICIENT", alpha),
        Window::Taylor { sll_db, nbar, .. } => {
            x.param("NBAR", nbar);
            x.param("SLL", -sll_db);
        }
        Window::Kaiser { beta } => x.param("BETA", beta),
        Window::Uniform | Window::Hann => {}
    }
    x.param("sarmoco_window", d.window);
    if let Some((la, v, _)) = d.antenna {
        x.param("antenna_length_m", la);
        x.param("speed_mps", v);
    }
    x.close("WgtType");
    x.open("WgtFunct", &format!(" size=\"{WGT_SAMPLES}\""));
    for i in 0..WGT_SAMPLES {
        let u = i as f64 / (WGT_SAMPLES - 1) as f64 - 0.5;
        let pattern = match d.antenna {
            Some((la, v, band)) => crate::numerics::sinc::sinc(la * u * band / (2.0 * v)).powi(2),
            None => 1.0,
        };
        let a = format!(" index=\"{}\"", i + 1);
        x.leaf_attr("Wgt", &a, d.window.weight(u) * pattern);
    }
    x.close("WgtFunct");
    x.close(tag);
}

/// The SICD XML document of `p` (without an XML declaration, as sarkit writes it).
pub fn sicd_xml(p: &SicdProduct) -> String {
    let g: &SicdGeometry = &p.geometry;
    let sc = p.scene;
    let r = &sc.radar;
    let mut x = Xml::default();
    x.open("SICD", &format!(" xmlns=\"{SICD_NS}\""));

    x.open("CollectionInfo", "");
    x.collection_identity(&format!("{}_{}", sc.name, p.strategy));
    x.close("CollectionInfo");

    x.open("ImageCreation", "");
    x.leaf(
        "Application",
        format!("sarmoco {}", env!("CARGO_PKG_VERSION")),
    );
    x.close("ImageCreation");

    x.open("ImageData", "");
    x.leaf("PixelType", "RE32F_IM32F");
    x.leaf("NumRows", g.num_rows);
    x.leaf("NumCols", g.num_cols);
    x.leaf("FirstRow", 0);
    x.leaf("FirstCol", 0);
    x.open("FullImage", "");
    x.leaf("NumRows", g.num_rows);
    x.leaf("NumCols", g.num_cols);
    x.close("FullImage");
    x.open("SCPPixel", "");
    x.leaf("Row", g.scp_pixel[0]);
    x.leaf("Col", g.scp_pixel[1]);
    x.close("SCPPixel");
    x.close("ImageData");

    x.open("GeoData", "");
    x.leaf("EarthModel", "WGS_84");
    x.open("SCP", "");
    x.xyz("ECF", &g.scp_ecf);
    x.open("LLH", "");
    x.leaf("Lat", g.scp_llh.lat_deg);
    x.leaf("Lon", g.scp_llh.lon_deg);
    x.leaf("HAE", g.scp_llh.height_m);
    x.close("LLH");
    x.close("SCP");
    x.open("ImageCorners", "");
    for (name, c) in ["1:FRFC", "2:FRLC", "3:LRLC", "4:LRFC"]
        .iter()
        .zip(g.corners_deg)
    {
        x.open("ICP", &format!(" index=\"{name}\""));
        x.leaf("Lat", c[0]);
        x.leaf("Lon", c[1]);
        x.close("ICP");
    }
    x.close("ImageCorners");
    x.close("GeoData");

    let v = g.speed_mps;
    let band_az_hz = sc.azimuth_band_hz();
    x.open("Grid", "");
    x.leaf("ImagePlane", "SLANT");
    x.leaf("Type", "RGZERO");
    // Column c is at along-track −(c − c_scp)·SS from the SCP: t = t_scp − ycol / v.
    x.poly2("TimeCOAPoly", &[&[g.scp_time_s, -1.0 / v]]);
    direction(
        &mut x,
        "Row",
        &Direction {
            uvect: g.row_uvect,
            ss_m: g.row_ss_m,
            imp_resp_wid_m: p.theory.irw_range_m,
            imp_resp_bw_cyc_per_m: 2.0 * r.bandwidth_hz / C_MPS,
            kctr_cyc_per_m: 2.0 * r.carrier_hz / C_MPS,
            window: &sc.processing.range_window,
            antenna: None,
        },
    );
    direction(
        &mut x,
        "Col",
        &Direction {
            uvect: g.col_uvect,
            ss_m: g.col_ss_m,
            imp_resp_wid_m: p.theory.irw_azimuth_m,
            imp_resp_bw_cyc_per_m: band_az_hz / v,
            kctr_cyc_per_m: 0.0,
            window: &sc.processing.azimuth_window,
            antenna: Some((r.antenna_length_m, v, band_az_hz)),
        },
    );
    x.close("Grid");

    let grid = sc.data_grid();
    let t_end_s = grid.n_az as f64 / grid.prf_hz;
    x.open("Timeline", "");
    x.leaf("CollectStart", super::COLLECT_START);
    x.leaf("CollectDuration", t_end_s);
    x.open("IPP", " size=\"1\"");
    x.open("Set", " index=\"1\"");
    x.leaf("TStart", 0.0);
    x.leaf("TEnd", t_end_s);
    x.leaf("IPPStart", 0);
    x.leaf("IPPEnd", grid.n_az - 1);
    x.poly1("IPPPoly", &[0.0, grid.prf_hz]);
    x.close("Set");
    x.close("IPP");
    x.close("Timeline");

    x.open("Position", "");
    x.open("ARPPoly", "");
    for (tag, i) in [("X", 0), ("Y", 1), ("Z", 2)] {
        x.poly1(tag, &[g.arp0_ecf[i], g.arp_vel_ecf[i]]);
    }
    x.close("ARPPoly");
    x.close("Position");

    let (f_min, f_max) = (
        r.carrier_hz - 0.5 * r.bandwidth_hz,
        r.carrier_hz + 0.5 * r.bandwidth_hz,
    );
    x.open("RadarCollection", "");
    x.open("TxFrequency", "");
    x.leaf("Min", f_min);
    x.leaf("Max", f_max);
    x.close("TxFrequency");
    x.open("Waveform", " size=\"1\"");
    x.open("WFParameters", " index=\"1\"");
    x.leaf("TxPulseLength", r.pulse_len_s);
    x.leaf("TxRFBandwidth", r.bandwidth_hz);
    x.leaf("TxFreqStart", f_min);
    x.leaf("TxFMRate", r.chirp_rate_hz_per_s());
    x.leaf("RcvDemodType", "CHIRP");
    x.leaf("RcvWindowLength", grid.n_rg as f64 / grid.sample_rate_hz);
    x.leaf("ADCSampleRate", grid.sample_rate_hz);
    x.leaf("RcvFMRate", 0.0);
    x.close("WFParameters");
    x.close("Waveform");
    x.leaf("TxPolarization", "V");
    x.open("RcvChannels", " size=\"1\"");
    x.open("ChanParameters", " index=\"1\"");
    x.leaf("TxRcvPolarization", "V:V");
    x.close("ChanParameters");
    x.close("RcvChannels");
    x.close("RadarCollection");

    x.open("ImageFormation", "");
    x.open("RcvChanProc", "");
    x.leaf("NumChanProc", 1);
    x.leaf("ChanIndex", 1);
    x.close("RcvChanProc");
    x.leaf("TxRcvPolarizationProc", "V:V");
    x.leaf("TStartProc", 0.0);
    x.leaf("TEndProc", t_end_s);
    x.open("TxFrequencyProc", "");
    x.leaf("MinProc", f_min);
    x.leaf("MaxProc", f_max);
    x.close("TxFrequencyProc");
    x.leaf("ImageFormAlgo", "RMA");
    x.leaf("STBeamComp", "NO");
    x.leaf("ImageBeamComp", "NO");
    x.leaf("AzAutofocus", "NO");
    x.leaf("RgAutofocus", "NO");
    x.open("Processing", "");
    x.leaf("Type", "sarmoco");
    x.leaf("Applied", "true");
    x.param("strategy", p.strategy);
    x.param("focuser", p.focuser.name());
    x.param("moco", crate::output::report::moco_name(sc.processing.moco));
    x.param("range_filter", format!("{:?}", sc.processing.range_filter));
    x.param(
        "frame",
        "nominal track (speed_mps t, 0, altitude_m) of the geo frame",
    );
    x.close("Processing");
    x.close("ImageFormation");

    let coa = g.scp_coa();
    x.open("SCPCOA", "");
    x.leaf("SCPTime", coa.scp_time_s);
    x.xyz("ARPPos", &coa.arp_pos);
    x.xyz("ARPVel", &coa.arp_vel);
    x.xyz("ARPAcc", &Vector3::zeros());
    x.leaf("SideOfTrack", coa.side_of_track);
    x.leaf("SlantRange", coa.slant_range_m);
    x.leaf("GroundRange", coa.ground_range_m);
    x.leaf("DopplerConeAng", coa.doppler_cone_deg);
    x.leaf("GrazeAng", coa.graze_deg);
    x.leaf("IncidenceAng", coa.incidence_deg);
    x.leaf("TwistAng", coa.twist_deg);
    x.leaf("SlopeAng", coa.slope_deg);
    x.leaf("AzimAng", coa.azim_deg);
    x.leaf("LayoverAng", coa.layover_deg);
    x.close("SCPCOA");

    x.open("RMA", "");
    x.leaf(
        "RMAlgoType",
        match p.focuser {
            Focuser::ChirpScaling => "CSA",
            Focuser::OmegaK => "OMEGA_K",
            Focuser::RangeDoppler | Focuser::Backprojection | Focuser::Ffbp => "RG_DOP",
        },
    );
    x.leaf("ImageType", "INCA");
    x.open("INCA", "");
    x.poly1("TimeCAPoly", &[g.scp_time_s, -1.0 / v]);
    x.leaf("R_CA_SCP", g.scp_range_m);
    x.leaf("FreqZero", r.carrier_hz);
    x.poly2("DRateSFPoly", &[&[1.0]]);
    x.close("INCA");
    x.close("RMA");

    x.close("SICD");
    x.text
}
