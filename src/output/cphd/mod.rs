//! # CPHD: the phase history as the NGA's Compensated Phase History Data, version 1.0.1
//!
//! `simulate --format cphd` writes `raw.cphd` beside `raw.npy` (README, "CPHD: the phase
//! history for other processors"), which other processors read (sarkit, sarpy, FastSAR).
//! One channel, one vector per pulse, in the **FX domain**: range-compressed by the
//! transmitted chirp and compensated to a stabilisation reference point (SRP) that moves with
//! the nominal track ([`signal`] gives the transform and its inverse, [`pvp`] the per-vector
//! parameters, [`xml`] the metadata). The PVP positions are the navigation a processor will
//! believe: the true APC by default, or a strategy's estimate.
//!
//! **Why FX and not TOA.** sarmoco's raw echoes are chirps in fast time; CPHD holds
//! *compensated* phase history, which needs the pulse removed. The FX domain after range
//! compression is CPHD's main form: every FX sample is one frequency of the transmitted band,
//! a processor (polar format, backprojection, sarkit's own tools) works there directly, and it
//! keeps only the `B / fs` of the spectrum that holds signal. TOA would be the same data
//! inverse-transformed.
//!
//! **File layout** (CPHD 1.0.1 D&I §2.1, as sarkit writes it): the header `CPHD/1.0.1`, `KEY :=
//! value` lines and the section terminator `\f\n`; then, each at a 64-byte boundary with zero
//! padding, the XML (followed by `\f\n`), the PVP block and the signal block, which ends the
//! file. Numbers are big-endian; samples `CF8` (complex float32).
//!
//! ## References
//! - NGA.STND.0068-1_1.0.1, *Compensated Phase History Data (CPHD) Design & Implementation
//!   Description Document*, version 1.0.1 (2018).

pub mod pvp;
pub mod read;
pub mod signal;
pub mod xml;

use super::OutputError;
use crate::echo::RawEcho;
use crate::scene::Scene;
use crate::trajectory::Track;
use std::io::Write;
use std::path::Path;

/// The first line of the file.
pub const FILE_TYPE: &str = "CPHD/1.0.1";
/// Blocks start at multiples of this many bytes.
pub const ALIGN: u64 = 64;
/// The section terminator.
pub const TERMINATOR: &[u8] = b"\x0c\n";

fn align(n: u64) -> u64 {
    n.div_ceil(ALIGN) * ALIGN
}

/// The header and the blocks' places (module docs).
pub struct Header {
    pub text: Vec<u8>,
    pub xml_offset: u64,
    pub pvp_offset: u64,
    pub signal_offset: u64,
    pub signal_size: u64,
}

/// The header of a file with `xml_len`, `pvp_size` and `signal_size` bytes of blocks.
pub fn header(xml_len: u64, pvp_size: u64, signal_size: u64) -> Header {
    let render = |xml_off: u64, pvp_off: u64, sig_off: u64| {
        let mut s = format!("{FILE_TYPE}\n");
        for (k, v) in [
            ("XML_BLOCK_SIZE", xml_len.to_string()),
            ("XML_BLOCK_BYTE_OFFSET", xml_off.to_string()),
            ("PVP_BLOCK_SIZE", pvp_size.to_string()),
            ("PVP_BLOCK_BYTE_OFFSET", pvp_off.to_string()),
            ("SIGNAL_BLOCK_SIZE", signal_size.to_string()),
            ("SIGNAL_BLOCK_BYTE_OFFSET", sig_off.to_string()),
            ("CLASSIFICATION", "UNCLASSIFIED".to_string()),
            ("RELEASE_INFO", "UNRESTRICTED".to_string()),
        ] {
            s.push_str(&format!("{k} := {v}\n"));
        }
        let mut b = s.into_bytes();
        b.extend_from_slice(TERMINATOR);
        b
    };
    // The offsets' digits change the header's length: place the blocks after the longest
    // header they could need (20 digits each), then render with the real numbers.
    let widest = render(u64::MAX, u64::MAX, u64::MAX).len() as u64;
    let xml_offset = align(widest);
    let pvp_offset = align(xml_offset + xml_len + TERMINATOR.len() as u64);
    let signal_offset = align(pvp_offset + pvp_size);
    Header {
        text: render(xml_offset, pvp_offset, signal_offset),
        xml_offset,
        pvp_offset,
        signal_offset,
        signal_size,
    }
}

/// Writes the CPHD of `raw` at `path`, with the PVPs of `track` (positions at the pulse
/// times, local frame) named `track_name` (through [`super::write_atomic_with`]).
pub fn write_cphd(
    path: &Path,
    scene: &Scene,
    raw: &RawEcho,
    track: &Track,
    track_name: &str,
) -> Result<(), OutputError> {
    let grid = raw.grid;
    if track.position_m.len() != grid.n_az {
        return Err(OutputError::new(
            path,
            format!(
                "the track has {} positions for {} pulses",
                track.position_m.len(),
                grid.n_az
            ),
        ));
    }
    let comp = signal::Compensation::new(&scene.radar, &grid);
    let pvps = pvp::vectors(scene, track, &comp.fx);
    let text = xml::cphd_xml(&xml::Layout {
        scene,
        track_name,
        fx: comp.fx,
        pvps: &pvps,
    });
    let n_s = comp.fx.n_samples;
    let pvp_size = (pvps.len() * pvp::NUM_BYTES_PVP) as u64;
    let signal_size = (grid.n_az * n_s * 8) as u64;
    let h = header(text.len() as u64, pvp_size, signal_size);
    let zeros = |w: &mut dyn Write, n: u64| w.write_all(&vec![0u8; n as usize]);
    super::write_atomic_with(path, |w| {
        w.write_all(&h.text)?;
        zeros(w, h.xml_offset - h.text.len() as u64)?;
        w.write_all(text.as_bytes())?;
        w.write_all(TERMINATOR)?;
        let xml_end = h.xml_offset + text.len() as u64 + TERMINATOR.len() as u64;
        zeros(w, h.pvp_offset - xml_end)?;
        let mut block = Vec::with_capacity(pvp_size as usize);
        for p in &pvps {
            p.write_be(&mut block);
        }
        w.write_all(&block)?;
        zeros(w, h.signal_offset - h.pvp_offset - pvp_size)?;
        let n_rg = grid.n_rg;
        let mut vector = vec![num_complex::Complex32::new(0.0, 0.0); n_s];
        let mut bytes = Vec::with_capacity(n_s * 8);
        for (k, p) in pvps.iter().enumerate() {
            comp.compensate_row(
                &raw.data[k * n_rg..(k + 1) * n_rg],
                p.toa_srp_s(),
                &mut vector,
            );
            bytes.clear();
            for s in &vector {
                bytes.extend_from_slice(&s.re.to_be_bytes());
                bytes.extend_from_slice(&s.im.to_be_bytes());
            }
            w.write_all(&bytes)?;
        }
        Ok(())
    })
}
