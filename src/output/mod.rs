//! # Output: images, arrays and reports
//!
//! Exporters only serialise; every number they write was computed upstream.
//! - [`npy`]: complex64 `.npy` arrays readable by `numpy.load`;
//! - [`image`]: dB images of SLCs and of the quality chips (PNG);
//! - [`report`]: `report.json` (the product's API) and `report.md`;
//! - [`run_files`]: everything `sarmoco run` writes, in order;
//! - [`products`]: the stage files of `simulate`, `focus` and `score` (CSV, JSON);
//! - [`sicd`]: an SLC as a SICD 1.3 NITF (`focus --format sicd`, `run --sicd`);
//! - [`navplot`], [`navreport`]: the navigation figures, `navigation.csv` and
//!   `navigation.json` of `sarmoco nav`;
//! - [`phaseplot`]: the autofocus figure `phase_error_S.png` of each autofocus strategy;
//! - [`autofocus_table`]: the autofocus comparison table of `report.md`;
//! - [`sweepplot`]: the sweep figures `sweep_<metric>.png`.
//!
//! Every file is written to a temporary name in its directory and renamed into place
//! ([`write_atomic`]), so an interrupted run never leaves a truncated file that looks complete.

pub mod attitudeplot;
pub mod autofocus_table;
pub mod cphd;
pub mod digest;
pub mod extended_figure;
pub mod figures;
pub mod image;
pub mod image_quality;
pub mod navplot;
pub mod navreport;
pub mod npy;
pub mod phaseplot;
pub mod plotstyle;
pub mod products;
pub mod report;
pub mod residual_table;
pub mod run_files;
pub mod sicd;
pub mod staging;
pub mod sweepplot;
pub mod xml_write;

use std::io::Write;
use std::path::{Path, PathBuf};

/// An output could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {message}")]
pub struct OutputError {
    pub path: PathBuf,
    pub message: String,
}

impl OutputError {
    pub fn new(path: &Path, message: impl ToString) -> Self {
        Self {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}

/// Writes `bytes` to `path` through a temporary sibling and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// Like [`write_atomic`], with the content streamed by `fill`.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_else(|| "out".to_string());
    let tmp = dir.join(format!(".{name}.partial-{}", std::process::id()));
    let result = (|| {
        let file = std::fs::File::create(&tmp)?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        OutputError::new(path, e)
    })
}

/// Creates `dir` if needed and checks that a file can be created in it, before any computing.
/// Temporaries that a killed run left (`.NAME.partial-PID` of a process that no longer runs)
/// are removed.
/// Encodes an RGB8 pixel buffer (`width × height × 3`, rows top down) as PNG and writes it
/// atomically: every figure's last step.
pub fn write_rgb_png(
    path: &Path,
    width: usize,
    height: usize,
    rgb: Vec<u8>,
) -> Result<(), OutputError> {
    let img = ::image::RgbImage::from_raw(width as u32, height as u32, rgb)
        .ok_or_else(|| OutputError::new(path, "figure buffer has the wrong size"))?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        ::image::ImageFormat::Png,
    )
    .map_err(|e| OutputError::new(path, e))?;
    write_atomic(path, &bytes)
}

pub fn ensure_writable_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|e| OutputError::new(dir, e))?;
    remove_stale_partials(dir);
    let probe = dir.join(format!(".sarmoco-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|e| OutputError::new(dir, e))?;
    std::fs::remove_file(&probe).map_err(|e| OutputError::new(dir, e))
}

/// Removes `.NAME.partial-PID` files whose writer is gone. Where process ids cannot be
/// checked (no `/proc`), nothing is removed: the names stay clearly temporary.
fn remove_stale_partials(dir: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        let Some(pid) = name
            .strip_prefix('.')
            .and_then(|n| n.rsplit_once(".partial-"))
            .and_then(|(_, pid)| pid.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}
