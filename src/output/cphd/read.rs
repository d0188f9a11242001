//! # Reading a CPHD for `focus --cphd`
//!
//! A CPHD 1.0.1 (or 1.1.0) file of one channel, FX domain, `SGN = −1`, `CF8` samples and no
//! compression: what [`super::write_cphd`] writes, and what sarkit writes from it. The header's
//! blocks must lie inside the file, the XML must name every PVP that CPHD requires (D&I
//! Table 4-1) with its standard size and format, and the PVP and signal arrays must fit their
//! blocks. Anything else is refused naming the file and the field, with the fix.

use super::pvp;
use crate::output::products::ProductError;
use crate::output::sicd::xml_read::{self, Element};
use nalgebra::Vector3;
use num_complex::Complex32;
use std::collections::BTreeMap;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// What `focus` needs of one vector.
#[derive(Debug, Clone, PartialEq)]
pub struct VectorParams {
    pub tx_time_s: f64,
    pub tx_pos: Vector3<f64>,
    pub rcv_pos: Vector3<f64>,
    pub srp_pos: Vector3<f64>,
    pub sc0_hz: f64,
    pub scss_hz: f64,
}

impl VectorParams {
    /// `(|TxPos − SRPPos| + |RcvPos − SRPPos|) / c`, as [`pvp::Pvp::toa_srp_s`].
    pub fn toa_srp_s(&self) -> f64 {
        ((self.tx_pos - self.srp_pos).norm() + (self.rcv_pos - self.srp_pos).norm())
            / crate::scene::C_MPS
    }
}

/// A CPHD's one channel.
pub struct CphdData {
    pub num_vectors: usize,
    pub num_samples: usize,
    pub vectors: Vec<VectorParams>,
    /// `[num_vectors][num_samples]`.
    pub signal: Vec<Complex32>,
    /// `CollectionID/Parameter sarmoco_track`, when a sarmoco file.
    pub track_name: Option<String>,
}

fn err(path: &Path, field: &str, what: impl std::fmt::Display) -> ProductError {
    ProductError::new(path, format!("{field}: {what}"))
}

/// The first line and the `KEY := value` pairs up to the section terminator.
fn read_header(path: &Path, bytes: &[u8]) -> Result<BTreeMap<String, String>, ProductError> {
    let end = bytes
        .windows(2)
        .position(|w| w == super::TERMINATOR)
        .ok_or_else(|| {
            err(
                path,
                "header",
                "no section terminator (\\f\\n) in the first bytes: not a CPHD file, or cut short",
            )
        })?;
    let text = std::str::from_utf8(&bytes[..end])
        .map_err(|_| err(path, "header", "is not text: not a CPHD file"))?;
    let mut lines = text.lines();
    let first = lines.next().unwrap_or("");
    if first != "CPHD/1.0.1" && first != "CPHD/1.1.0" {
        return Err(err(
            path,
            "file type header",
            format!("'{first}' is not CPHD/1.0.1 or CPHD/1.1.0: not a CPHD file"),
        ));
    }
    let mut kvp = BTreeMap::new();
    for line in lines {
        let (k, v) = line.split_once(" := ").ok_or_else(|| {
            err(
                path,
                "header",
                format!("'{line}' is not a KEY := value line"),
            )
        })?;
        kvp.insert(k.to_string(), v.to_string());
    }
    Ok(kvp)
}

fn kvp_u64(path: &Path, kvp: &BTreeMap<String, String>, key: &str) -> Result<u64, ProductError> {
    let v = kvp
        .get(key)
        .ok_or_else(|| err(path, key, "is missing from the header: CPHD requires it"))?;
    v.trim()
        .parse()
        .map_err(|_| err(path, key, format!("'{v}' is not a byte count")))
}

struct Meta<'a> {
    path: &'a Path,
    root: &'a Element,
}

impl Meta<'_> {
    fn text(&self, field: &str) -> Result<String, ProductError> {
        self.root
            .at(field)
            .map(|e| e.text.trim().to_string())
            .ok_or_else(|| {
                err(
                    self.path,
                    field,
                    "is missing from the CPHD XML: CPHD requires it",
                )
            })
    }
    fn count(&self, field: &str) -> Result<usize, ProductError> {
        let t = self.text(field)?;
        t.parse()
            .map_err(|_| err(self.path, field, format!("'{t}' is not a count")))
    }
}

fn read_at(
    path: &Path,
    file: &mut std::fs::File,
    at: u64,
    len: u64,
    field: &str,
) -> Result<Vec<u8>, ProductError> {
    let mut b = vec![0u8; len as usize];
    file.seek(SeekFrom::Start(at))
        .and_then(|_| file.read_exact(&mut b))
        .map_err(|e| {
            err(
                path,
                field,
                format!("cannot read bytes {at}..{}: {e}", at + len),
            )
        })?;
    Ok(b)
}

/// Reads the CPHD at `path` (module docs).
pub fn read_cphd(path: &Path) -> Result<CphdData, ProductError> {
    let mut file = std::fs::File::open(path)
        .map_err(|e| ProductError::new(path, format!("cannot read: {e}")))?;
    let file_len = file
        .metadata()
        .map_err(|e| ProductError::new(path, format!("cannot read: {e}")))?
        .len();
    let mut head = Vec::new();
    (&mut file)
        .take(64 * 1024)
        .read_to_end(&mut head)
        .map_err(|e| ProductError::new(path, format!("cannot read: {e}")))?;
    let kvp = read_header(path, &head)?;
    let block = |size: &str, offset: &str| -> Result<(u64, u64), ProductError> {
        let (s, o) = (kvp_u64(path, &kvp, size)?, kvp_u64(path, &kvp, offset)?);
        if o.saturating_add(s) > file_len {
            return Err(err(
                path,
                size,
                format!(
                    "the block runs to byte {}, but the file ends at byte {file_len}: it is \
                     truncated; write it again",
                    o.saturating_add(s)
                ),
            ));
        }
        Ok((o, s))
    };
    let (xml_at, xml_len) = block("XML_BLOCK_SIZE", "XML_BLOCK_BYTE_OFFSET")?;
    let (pvp_at, pvp_len) = block("PVP_BLOCK_SIZE", "PVP_BLOCK_BYTE_OFFSET")?;
    let (sig_at, sig_len) = block("SIGNAL_BLOCK_SIZE", "SIGNAL_BLOCK_BYTE_OFFSET")?;
    let xml_bytes = read_at(path, &mut file, xml_at, xml_len, "XML block")?;
    let xml_text =
        std::str::from_utf8(&xml_bytes).map_err(|_| err(path, "XML block", "is not UTF-8 text"))?;
    let root = xml_read::parse(xml_text).map_err(|e| err(path, "CPHD XML", e))?;
    if root.name != "CPHD" {
        return Err(err(
            path,
            "CPHD XML",
            format!("the root is <{}>, not <CPHD>", root.name),
        ));
    }
    let m = Meta { path, root: &root };
    let fmt = m.text("Data/SignalArrayFormat")?;
    if fmt != "CF8" {
        return Err(err(
            path,
            "Data/SignalArrayFormat",
            format!(
                "is {fmt}: sarmoco reads complex float32 samples (CF8) only; convert the \
                 signal array to CF8"
            ),
        ));
    }
    for (field, want) in [("Global/DomainType", "FX"), ("Global/SGN", "-1")] {
        let have = m.text(field)?;
        if have != want {
            return Err(err(
                path,
                field,
                format!("is {have}: sarmoco reads FX-domain phase history with SGN = -1 only"),
            ));
        }
    }
    if m.count("Data/NumCPHDChannels")? != 1 {
        return Err(err(
            path,
            "Data/NumCPHDChannels",
            "sarmoco reads a CPHD of one channel only",
        ));
    }
    if root.at("Data/SignalCompressionID").is_some() {
        return Err(err(
            path,
            "Data/SignalCompressionID",
            "the signal is compressed: sarmoco reads uncompressed CF8 only",
        ));
    }
    let n_v = m.count("Data/Channel/NumVectors")?;
    let n_s = m.count("Data/Channel/NumSamples")?;
    let sig_off = m.count("Data/Channel/SignalArrayByteOffset")? as u64;
    let pvp_off = m.count("Data/Channel/PVPArrayByteOffset")? as u64;
    let nb_pvp = m.count("Data/NumBytesPVP")? as u64;

    // Every PVP the standard requires, with its size and format, and its byte offset.
    let mut offsets = BTreeMap::new();
    for (name, words, format) in pvp::FIELDS {
        if name == "SIGNAL" {
            continue;
        }
        let field = format!("PVP/{name}");
        let off = m.count(&format!("{field}/Offset")).map_err(|_| {
            err(
                path,
                &field,
                "is missing from the CPHD XML: the CPHD standard requires this per-vector \
                 parameter; write the file with it",
            )
        })?;
        let size = m.count(&format!("{field}/Size"))?;
        let have = m.text(&format!("{field}/Format"))?;
        if size != words || have.replace(' ', "") != format {
            return Err(err(
                path,
                &field,
                format!("has Size {size} and Format {have}: CPHD requires {words} and {format}"),
            ));
        }
        if (off as u64).saturating_add(words as u64).saturating_mul(8) > nb_pvp {
            return Err(err(
                path,
                &format!("{field}/Offset"),
                format!("{off} runs past Data/NumBytesPVP = {nb_pvp}"),
            ));
        }
        offsets.insert(name, off * 8); // below NumBytesPVP: no overflow
    }
    // Saturating: a crafted count must not wrap into a small size.
    let pvp_bytes = (n_v as u64).saturating_mul(nb_pvp);
    if pvp_off.saturating_add(pvp_bytes) > pvp_len {
        return Err(err(
            path,
            "PVP_BLOCK_SIZE",
            format!(
                "{pvp_len} bytes cannot hold {n_v} vectors of {nb_pvp} bytes at offset {pvp_off}"
            ),
        ));
    }
    let sig_bytes = (n_v as u64).saturating_mul(n_s as u64).saturating_mul(8);
    if sig_off.saturating_add(sig_bytes) > sig_len {
        return Err(err(
            path,
            "SIGNAL_BLOCK_SIZE",
            format!("{sig_len} bytes cannot hold {n_v} x {n_s} CF8 samples at offset {sig_off}"),
        ));
    }
    let raw_pvp = read_at(path, &mut file, pvp_at + pvp_off, pvp_bytes, "PVP block")?;
    let f8 = |v: &[u8], at: usize| f64::from_be_bytes(v[at..at + 8].try_into().expect("8 bytes"));
    let xyz = |v: &[u8], at: usize| Vector3::new(f8(v, at), f8(v, at + 8), f8(v, at + 16));
    let vectors = raw_pvp
        .chunks_exact(nb_pvp as usize)
        .map(|v| VectorParams {
            tx_time_s: f8(v, offsets["TxTime"]),
            tx_pos: xyz(v, offsets["TxPos"]),
            rcv_pos: xyz(v, offsets["RcvPos"]),
            srp_pos: xyz(v, offsets["SRPPos"]),
            sc0_hz: f8(v, offsets["SC0"]),
            scss_hz: f8(v, offsets["SCSS"]),
        })
        .collect();
    // The signal decoded vector by vector: no second copy of the block in memory.
    let mut signal = Vec::with_capacity(n_v * n_s);
    file.seek(SeekFrom::Start(sig_at + sig_off))
        .map_err(|e| err(path, "signal block", format!("cannot seek: {e}")))?;
    let mut reader = std::io::BufReader::new(&mut file);
    let mut vector = vec![0u8; n_s * 8];
    for k in 0..n_v {
        reader
            .read_exact(&mut vector)
            .map_err(|e| err(path, "signal block", format!("cannot read vector {k}: {e}")))?;
        signal.extend(vector.chunks_exact(8).map(|s| {
            Complex32::new(
                f32::from_be_bytes([s[0], s[1], s[2], s[3]]),
                f32::from_be_bytes([s[4], s[5], s[6], s[7]]),
            )
        }));
    }
    let track_name = root.child("CollectionID").and_then(|c| {
        c.children
            .iter()
            .find(|p| p.name == "Parameter" && p.attr("name") == Some("sarmoco_track"))
            .map(|p| p.text.trim().to_string())
    });
    Ok(CphdData {
        num_vectors: n_v,
        num_samples: n_s,
        vectors,
        signal,
        track_name,
    })
}
