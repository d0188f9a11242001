//! # Reading a SICD for `score`
//!
//! `score` reads a SICD NITF as it reads `slc.npy` + `slc.json` (README, "SICD and CPHD"):
//!
//! - **Grid:** `Grid/Type = RGZERO` with `RMA/INCA` (the zero-Doppler slant-range grid that
//!   sarmoco and most stripmap processors write). Slant range of SICD row `i` is
//!   `R_CA_SCP + (i − SCPPixel/Row) · Row/SS`; the along-track position of column `c` is
//!   `x = |V_ARP| · t_CA(c)`, `t_CA` from `INCA/TimeCAPoly` at `ycol = (c − SCPPixel/Col) ·
//!   Col/SS` and `|V_ARP|` the speed of `Position/ARPPoly` at the SCP time. Columns whose time
//!   decreases (`TimeCAPoly`'s linear term < 0, left-looking) are reversed so that the image's
//!   rows grow along track, as `slc.npy`'s do. `targets.json`'s `azimuth_m` and
//!   `slant_range_m` are in these coordinates.
//! - **Theory** (MODEL.md §8): `bandwidth_hz = Row/ImpRespBW · c / 2`, `azimuth_band_hz =
//!   Col/ImpRespBW · |V_ARP|`; the windows from `WgtType` (`Parameter sarmoco_window` when
//!   present, else `WindowName` UNIFORM, HANNING, HAMMING `COEFFICIENT`, TAYLOR `NBAR`/`SLL`,
//!   KAISER `BETA`), and the azimuth antenna pattern from `Parameter antenna_length_m`. The
//!   processing gains are not in a SICD, so peak loss is not scored.
//! - **Pixels:** one uncompressed image segment of `RE32F_IM32F` (`PVTYPE R`, 32 bits, two
//!   bands, `IMODE P`). Anything else, a file cut short or a missing element is refused,
//!   naming the file and the field.

use super::xml_read::{self, Element};
use crate::focus::ImageGrid;
use crate::numerics::window::Window;
use crate::output::products::{
    DEFAULT_CHIP_SIZE, DEFAULT_SEARCH_AZIMUTH_M, DEFAULT_SEARCH_RANGE_M, DEFAULT_UPSAMPLE,
    ProductError, SlcMeta,
};
use crate::quality::QualityConfig;
use crate::quality::theory::ResponseModel;
use crate::scene::{C_MPS, QualityRules};
use num_complex::Complex32;
use std::path::Path;

/// A SICD's image in `slc.npy`'s order (`[n_az, n_rg]`) and what `score` needs about it.
pub struct SicdImage {
    pub meta: SlcMeta,
    pub data: Vec<Complex32>,
}

struct Bytes<'a> {
    path: &'a Path,
    b: &'a [u8],
}

impl Bytes<'_> {
    fn err(&self, field: &str, what: impl std::fmt::Display) -> ProductError {
        ProductError::new(self.path, format!("{field}: {what}"))
    }
    fn text(&self, at: usize, len: usize, field: &str) -> Result<&str, ProductError> {
        let s = self.b.get(at..at + len).ok_or_else(|| {
            self.err(
                field,
                format!(
                    "the file ends at byte {} before this NITF field (bytes {at}..{}): it is \
                     truncated; write it again",
                    self.b.len(),
                    at + len
                ),
            )
        })?;
        std::str::from_utf8(s).map_err(|_| self.err(field, "is not ASCII: not a NITF header"))
    }
    fn num(&self, at: usize, len: usize, field: &str) -> Result<u64, ProductError> {
        let t = self.text(at, len, field)?;
        t.trim()
            .parse()
            .map_err(|_| self.err(field, format!("'{t}' is not a number: not a NITF 2.1 file")))
    }
}

/// Reads the SICD NITF at `path` (module docs).
pub fn read_sicd(path: &Path) -> Result<SicdImage, ProductError> {
    let bytes =
        std::fs::read(path).map_err(|e| ProductError::new(path, format!("cannot read: {e}")))?;
    let f = Bytes { path, b: &bytes };
    if f.text(0, 9, "FHDR/FVER")? != "NITF02.10" {
        return Err(f.err("FHDR/FVER", "is not NITF02.10: a SICD is a NITF 2.1 file"));
    }
    // File header (MIL-STD-2500C): FL at byte 342, then HL, NUMI and the segment lengths.
    let fl = f.num(342, 12, "FL")?;
    if fl != bytes.len() as u64 {
        return Err(f.err(
            "FL",
            format!(
                "the header gives the file length {fl} bytes, but the file has {}: it is \
                 truncated or padded; write it again",
                bytes.len()
            ),
        ));
    }
    let hl = f.num(354, 6, "HL")? as usize;
    let numi = f.num(360, 3, "NUMI")?;
    if numi != 1 {
        return Err(f.err(
            "NUMI",
            format!("{numi} image segments: only single-segment SICDs are read"),
        ));
    }
    let lish = f.num(363, 6, "LISH001")? as usize;
    let li = f.num(369, 10, "LI001")? as usize;
    let mut at = 379;
    let mut skipped = 0usize;
    for (count_field, widths) in [("NUMS", (4, 6)), ("NUMX", (0, 0)), ("NUMT", (4, 5))] {
        let n = f.num(at, 3, count_field)? as usize;
        at += 3;
        for _ in 0..n {
            skipped += f.num(at, widths.0, count_field)? as usize;
            skipped += f.num(at + widths.0, widths.1, count_field)? as usize;
            at += widths.0 + widths.1;
        }
    }
    let numdes = f.num(at, 3, "NUMDES")?;
    if numdes == 0 {
        return Err(f.err(
            "NUMDES",
            "no data extension segment: a SICD holds its XML in one",
        ));
    }
    let ldsh = f.num(at + 3, 4, "LDSH001")? as usize;
    let ld = f.num(at + 7, 9, "LD001")? as usize;

    let image = hl;
    let pixels = image + lish;
    let des = pixels + li + skipped;
    let xml_at = des + ldsh;
    let xml_text = f.text(xml_at, ld, "DESDATA (the SICD XML)")?;
    let xml = xml_read::parse(xml_text).map_err(|e| f.err("SICD XML", e))?;
    if xml.name != "SICD" {
        return Err(f.err(
            "SICD XML",
            format!("the root is <{}>, not <SICD>", xml.name),
        ));
    }
    let meta_x = Xml { path, root: &xml };

    // The image subheader: the pixel layout (fields at their fixed offsets up to IGEOLO).
    let nrows = f.num(image + 333, 8, "NROWS")? as usize;
    let ncols = f.num(image + 341, 8, "NCOLS")? as usize;
    let pvtype = f.text(image + 349, 3, "PVTYPE")?.trim().to_string();
    let pixel_type = meta_x.text("ImageData/PixelType")?;
    if pixel_type != "RE32F_IM32F" || pvtype != "R" {
        return Err(meta_x.err(
            "ImageData/PixelType",
            format!(
                "is {pixel_type} (NITF PVTYPE {pvtype}): score reads complex float32 pixels \
                 (RE32F_IM32F) only; convert the image"
            ),
        ));
    }
    let num_rows = meta_x.usize("ImageData/NumRows")?;
    let num_cols = meta_x.usize("ImageData/NumCols")?;
    if (num_rows, num_cols) != (nrows, ncols) || num_rows == 0 || num_cols == 0 {
        return Err(meta_x.err(
            "ImageData/NumRows",
            format!(
                "{num_rows} x {num_cols} disagrees with NITF NROWS x NCOLS = {nrows} x {ncols}"
            ),
        ));
    }
    if li != nrows * ncols * 8 {
        return Err(f.err(
            "LI001",
            format!(
                "{li} bytes is not NROWS x NCOLS x 8 = {}",
                nrows * ncols * 8
            ),
        ));
    }
    let raw = bytes.get(pixels..pixels + li).ok_or_else(|| {
        f.err(
            "LI001",
            "the image segment runs past the end of the file: it is truncated",
        )
    })?;

    let meta = read_grid(&meta_x, path, nrows, ncols)?;
    let reverse = meta.1;
    let meta = meta.0;
    let (n_az, n_rg) = (ncols, nrows);
    let mut data = vec![Complex32::new(0.0, 0.0); n_az * n_rg];
    for (i, px) in raw.chunks_exact(8).enumerate() {
        let (row, col) = (i / ncols, i % ncols);
        let k = if reverse { ncols - 1 - col } else { col };
        let re = f32::from_be_bytes([px[0], px[1], px[2], px[3]]);
        let im = f32::from_be_bytes([px[4], px[5], px[6], px[7]]);
        data[k * n_rg + row] = Complex32::new(re, im);
    }
    Ok(SicdImage { meta, data })
}

struct Xml<'a> {
    path: &'a Path,
    root: &'a Element,
}

impl Xml<'_> {
    fn err(&self, field: &str, what: impl std::fmt::Display) -> ProductError {
        ProductError::new(self.path, format!("SICD {field}: {what}"))
    }
    fn el(&self, field: &str) -> Result<&Element, ProductError> {
        self.root.at(field).ok_or_else(|| {
            self.err(
                field,
                "is missing: score needs it to place and weigh the image",
            )
        })
    }
    fn text(&self, field: &str) -> Result<String, ProductError> {
        Ok(self.el(field)?.text.trim().to_string())
    }
    fn f64(&self, field: &str) -> Result<f64, ProductError> {
        let t = self.text(field)?;
        t.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.err(field, format!("'{t}' is not a finite number")))
    }
    fn usize(&self, field: &str) -> Result<usize, ProductError> {
        let t = self.text(field)?;
        t.parse()
            .map_err(|_| self.err(field, format!("'{t}' is not a count")))
    }
    /// A 1-D polynomial's coefficients by exponent.
    fn poly1(&self, field: &str) -> Result<Vec<f64>, ProductError> {
        let e = self.el(field)?;
        let mut c = vec![0.0; e.children.len().max(1)];
        for coef in &e.children {
            let k: usize = coef
                .attr("exponent1")
                .and_then(|k| k.parse().ok())
                .ok_or_else(|| self.err(field, "a Coef without its exponent1"))?;
            let v: f64 = coef.text.trim().parse().map_err(|_| {
                self.err(
                    field,
                    format!("a coefficient '{}' is not a number", coef.text),
                )
            })?;
            if k >= c.len() {
                c.resize(k + 1, 0.0);
            }
            c[k] = v;
        }
        Ok(c)
    }
    fn param(&self, field: &str, name: &str) -> Option<String> {
        self.root.at(field).and_then(|w| {
            w.children
                .iter()
                .find(|p| p.name == "Parameter" && p.attr("name") == Some(name))
                .map(|p| p.text.trim().to_string())
        })
    }
    fn window(&self, dir: &str) -> Result<Window, ProductError> {
        let field = format!("Grid/{dir}/WgtType");
        let spec = match self.param(&field, "sarmoco_window") {
            Some(s) => s,
            None => match self.root.at(&format!("{field}/WindowName")) {
                None => "uniform".to_string(),
                Some(n) => {
                    let p = |k: &str| self.param(&field, k).unwrap_or_default();
                    match n.text.trim() {
                        "UNIFORM" => "uniform".into(),
                        "HANNING" | "HANN" => "hann".into(),
                        "HAMMING" if p("COEFFICIENT").is_empty() => "hamming".into(),
                        "HAMMING" => format!("hamming:{}", p("COEFFICIENT")),
                        "TAYLOR" => {
                            format!("taylor:{}:{}", p("SLL").trim_start_matches('-'), p("NBAR"))
                        }
                        "KAISER" => format!("kaiser:{}", p("BETA")),
                        other => {
                            return Err(self.err(
                                &format!("{field}/WindowName"),
                                format!("'{other}' is not a weighting score knows: UNIFORM, HANNING, HAMMING, TAYLOR or KAISER"),
                            ));
                        }
                    }
                }
            },
        };
        Window::parse(&spec).map_err(|e| self.err(&field, format!("{spec}: {e}")))
    }
}

/// The grid and theory of the SICD; `true` when its columns run backwards in time.
fn read_grid(
    x: &Xml,
    path: &Path,
    nrows: usize,
    ncols: usize,
) -> Result<(SlcMeta, bool), ProductError> {
    x.el("Grid")?;
    let grid_type = x.text("Grid/Type")?;
    if grid_type != "RGZERO" {
        return Err(x.err(
            "Grid/Type",
            format!("is {grid_type}: score reads zero-Doppler slant-range grids (RGZERO) only"),
        ));
    }
    let row_ss = x.f64("Grid/Row/SS")?;
    let col_ss = x.f64("Grid/Col/SS")?;
    let scp_row = x.f64("ImageData/SCPPixel/Row")?;
    let scp_col = x.f64("ImageData/SCPPixel/Col")?;
    let first_row = x.f64("ImageData/FirstRow")?;
    let first_col = x.f64("ImageData/FirstCol")?;
    let r_ca = x.f64("RMA/INCA/R_CA_SCP")?;
    let t_ca = x.poly1("RMA/INCA/TimeCAPoly")?;
    let (t0, dt_dy) = (t_ca[0], t_ca.get(1).copied().unwrap_or(0.0));
    if dt_dy == 0.0 {
        return Err(x.err(
            "RMA/INCA/TimeCAPoly",
            "has no linear term: the columns have no time",
        ));
    }
    let mut v = [0.0; 3];
    for (i, axis) in ["X", "Y", "Z"].iter().enumerate() {
        let p = x.poly1(&format!("Position/ARPPoly/{axis}"))?;
        // d/dt of the polynomial at the SCP time.
        v[i] = p
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, c)| k as f64 * c * t0.powi(k as i32 - 1))
            .sum();
    }
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if speed.is_nan() || speed <= 0.0 {
        return Err(x.err("Position/ARPPoly", "gives no velocity at the SCP time"));
    }
    let reverse = dt_dy < 0.0;
    // Along-track x of SICD column c: speed · (t0 + dt_dy · (c − c_scp) · SS).
    let x_of_col = |c: f64| speed * (t0 + dt_dy * (c + first_col - scp_col) * col_ss);
    let (azimuth_origin_m, azimuth_spacing_m) = if reverse {
        (x_of_col((ncols - 1) as f64), -speed * dt_dy * col_ss)
    } else {
        (x_of_col(0.0), speed * dt_dy * col_ss)
    };
    let grid = ImageGrid {
        n_az: ncols,
        n_rg: nrows,
        azimuth_origin_m,
        azimuth_spacing_m,
        range_origin_m: r_ca + (first_row - scp_row) * row_ss,
        range_spacing_m: row_ss,
    };
    let positive = |field: &str| -> Result<f64, ProductError> {
        let v = x.f64(field)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(x.err(field, format!("{v} must be positive")))
        }
    };
    let antenna_length_m = match x.param("Grid/Col/WgtType", "antenna_length_m") {
        None => None,
        Some(t) => Some(t.parse::<f64>().ok().filter(|v| *v > 0.0).ok_or_else(|| {
            x.err(
                "Grid/Col/WgtType/Parameter antenna_length_m",
                format!("'{t}' is not a length"),
            )
        })?),
    };
    let response = ResponseModel {
        bandwidth_hz: positive("Grid/Row/ImpRespBW")? * C_MPS / 2.0,
        azimuth_band_hz: positive("Grid/Col/ImpRespBW")? * speed,
        speed_mps: speed,
        antenna_length_m,
        range_window: x.window("Row")?,
        azimuth_window: x.window("Col")?,
        gains: None,
    };
    let strategy = x
        .param("ImageFormation/Processing", "strategy")
        .unwrap_or_else(|| "sicd".to_string());
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let meta = SlcMeta {
        grid,
        response,
        quality: QualityConfig {
            chip_size: DEFAULT_CHIP_SIZE,
            upsample: DEFAULT_UPSAMPLE,
            search_azimuth_m: DEFAULT_SEARCH_AZIMUTH_M,
            search_range_m: DEFAULT_SEARCH_RANGE_M,
            rules: QualityRules::default(),
            keep_chip: true,
            deskew: None,
        },
        strategy,
        scene: None,
        altitude_m: None,
        reference_range_m: None,
        track_file: None,
        slc_file: name,
        digests: Default::default(),
    };
    Ok((meta, reverse))
}
