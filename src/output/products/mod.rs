//! # Stage products: the open file formats between `simulate`, `focus` and `score`
//!
//! README, "Stages and their files", documents every file; this module is the only code that
//! reads or writes them:
//! - tracks and sensor logs as CSV with a header of unit-carrying names (`t_s,x_m,y_m,z_m`),
//!   in the one CSV dialect of every sarmoco file ([`csv_writer`], [`csv_records`]);
//! - `targets.json`: where each target should appear on the zero-Doppler grid;
//! - `slc.json`: the grid of an SLC `.npy` and the spectral weighting its theory comes from.
//!
//! Floats are written with Rust's shortest round-trip representation (`{:?}` for f64, and
//! serde_json's, which reads them back exactly with `float_roundtrip`), so a value read back is
//! bit-identical to the value written: the stages reproduce `run` to the last digit.
//!
//! Every reading error is one line: the file, the key or column, and the fix.

mod reference;
mod slc;

pub use reference::{ReferenceDomain, read_reference_json, write_reference_json};
pub use slc::{
    DEFAULT_CHIP_SIZE, DEFAULT_SEARCH_AZIMUTH_M, DEFAULT_SEARCH_RANGE_M, DEFAULT_UPSAMPLE, SlcMeta,
    read_digests, read_slc_json, write_slc_json,
};

use super::{OutputError, write_atomic, write_atomic_with};
use crate::numerics::window::Window;
use crate::scene::ExpectedTarget;
use crate::sensors::NavLog;
use crate::trajectory::Track;
use serde_json::{Map, Value, json};
use std::path::{Path, PathBuf};

/// A stage input file is missing, malformed or inconsistent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct ProductError {
    pub path: PathBuf,
    pub message: String,
}

impl ProductError {
    pub fn new(path: &Path, message: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

// ---------------------------------------------------------------------------------- CSV
//
// Every CSV that sarmoco reads or writes (the track and sensor logs here, `sweep.csv`,
// `navigation.csv`) is one dialect: RFC 4180 as the csv crate reads and writes it. Cells are
// separated by `,`; a cell holding a comma, a double quote, CR or LF is quoted, with a quote
// inside doubled; records end in `\n`. RFC 4180 says CRLF, but the files have always ended
// their lines in `\n`, so CRLF is read and not written. The callers format numbers
// themselves (`{:?}` or `{}`), so the bytes on disk do not depend on the csv crate's own
// float formatting.

/// A CSV writer of sarmoco's dialect on `w`. Call `flush` at the end; its errors convert to
/// `std::io::Error` with `?`.
pub fn csv_writer<W: std::io::Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .delimiter(b',')
        .quote(b'"')
        .double_quote(true)
        .quote_style(csv::QuoteStyle::Necessary)
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(w)
}

/// The records of CSV `text` in sarmoco's dialect, each with the file line it starts on
/// (1-based; a line ends in LF, CRLF or a lone CR). Empty lines are skipped, and so are lines
/// starting with `#` if `comments`. Records are returned as they are: ragged ones too, and
/// cells untrimmed, so the caller can name the line of a bad one.
pub fn csv_records(text: &str, comments: bool) -> Result<Vec<(usize, csv::StringRecord)>, String> {
    let bytes = text.as_bytes();
    // The offsets of the bytes that end a line: an LF, or a CR that no LF follows.
    let breaks: Vec<usize> = (0..bytes.len())
        .filter(|&i| bytes[i] == b'\n' || (bytes[i] == b'\r' && bytes.get(i + 1) != Some(&b'\n')))
        .collect();
    let line_at = |offset: usize| 1 + breaks.partition_point(|&b| b < offset);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(comments.then_some(b'#'))
        .from_reader(bytes);
    let mut out = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        let more = reader.read_record(&mut record).map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            format!("line {line}: {e}")
        })?;
        if !more {
            return Ok(out);
        }
        let scanned_from = record.position().map_or(0, |p| p.byte() as usize);
        let line = line_at(record_start(bytes, scanned_from, comments));
        out.push((line, std::mem::take(&mut record)));
    }
}

/// Where a record starts that the csv reader began to scan at `at`: past what the reader skips
/// before a record (a byte-order mark at the start of the text, the ends of empty lines, and
/// comment lines, which run to the next LF).
fn record_start(bytes: &[u8], mut at: usize, comments: bool) -> usize {
    if at == 0 && bytes.starts_with(b"\xef\xbb\xbf") {
        at = 3;
    }
    loop {
        match bytes.get(at) {
            Some(b'\r' | b'\n') => at += 1,
            Some(b'#') if comments => {
                at = bytes[at..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .map_or(bytes.len(), |n| at + n + 1);
            }
            _ => return at,
        }
    }
}

/// Writes columns of equal length under `header`, one row per index, shortest round-trip
/// floats (`{:?}`).
pub fn write_csv(path: &Path, header: &[&str], columns: &[&[f64]]) -> Result<(), OutputError> {
    let n = columns.first().map_or(0, |c| c.len());
    if columns.iter().any(|c| c.len() != n) || columns.len() != header.len() {
        return Err(OutputError::new(path, "columns of unequal length"));
    }
    write_atomic_with(path, |w| {
        let mut out = csv_writer(w);
        out.write_record(header)?;
        for i in 0..n {
            out.write_record(columns.iter().map(|c| format!("{:?}", c[i])))?;
        }
        out.flush()
    })
}

/// A cell or header as a one-line message shows it: control characters escaped (a quoted
/// cell may hold a newline) and at most 60 characters.
fn shown(text: &str) -> String {
    let escaped: String = text.chars().flat_map(char::escape_debug).collect();
    match escaped.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &escaped[..i]),
        None => escaped,
    }
}

/// A record that holds nothing but white space: a blank line.
fn is_blank(record: &csv::StringRecord) -> bool {
    record.len() == 1 && record[0].trim().is_empty()
}

/// Reads the `wanted` columns (any order, extra columns ignored) of a CSV with a header row.
/// Every cell must be a finite number; a `t_s` column must increase strictly. Cells are
/// trimmed of white space and may be quoted; blank lines and lines starting with `#` are
/// skipped.
pub fn read_csv(path: &Path, wanted: &[&str]) -> Result<Vec<Vec<f64>>, ProductError> {
    let err = |m: String| ProductError::new(path, m);
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read it ({e})")))?;
    // A UTF-8 byte-order mark (spreadsheets write one) is not part of the first column's name.
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let records = csv_records(text, true).map_err(err)?;
    let mut records = records.into_iter().filter(|(_, r)| !is_blank(r));
    let (_, header) = records.next().ok_or_else(|| {
        err(format!(
            "is empty: it needs a header row {}",
            wanted.join(",")
        ))
    })?;
    let names: Vec<&str> = header.iter().map(str::trim).collect();
    if let Some((i, n)) = names
        .iter()
        .enumerate()
        .find(|(i, n)| names[..*i].contains(n))
    {
        let first = names.iter().position(|m| m == n).unwrap_or(0) + 1;
        return Err(err(format!(
            "column '{}' appears twice in the header (columns {first} and {}): which one is \
             meant is not clear; rename or remove one",
            shown(n),
            i + 1
        )));
    }
    let index: Vec<usize> = wanted
        .iter()
        .map(|w| {
            names.iter().position(|n| n == w).ok_or_else(|| {
                err(format!(
                    "has no column '{w}' (header: {}): the header must name {}",
                    shown(&names.join(",")),
                    wanted.join(",")
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    let mut columns = vec![Vec::new(); wanted.len()];
    let mut line_of_row = Vec::new();
    for (line, cells) in records {
        line_of_row.push(line);
        if cells.len() != names.len() {
            return Err(err(format!(
                "line {line}: {} cells, but the header has {} columns",
                cells.len(),
                names.len()
            )));
        }
        for (k, &j) in index.iter().enumerate() {
            let cell = cells[j].trim();
            let v = cell
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    err(format!(
                        "line {line}, column '{}': '{}' is not a finite number",
                        wanted[k],
                        shown(cell)
                    ))
                })?;
            columns[k].push(v);
        }
    }
    if columns[0].is_empty() {
        return Err(err("has a header but no rows".to_string()));
    }
    if let Some(k) = wanted.iter().position(|w| *w == "t_s")
        && let Some(i) = columns[k].windows(2).position(|w| w[1] <= w[0])
    {
        return Err(err(format!(
            "column 't_s' does not increase at line {} ({} then {}): sort the rows by time \
                 and remove duplicate times",
            line_of_row[i + 1],
            columns[k][i],
            columns[k][i + 1]
        )));
    }
    Ok(columns)
}

/// A track as `t_s,x_m,y_m,z_m` (MODEL.md §2 frame).
pub fn write_track_csv(path: &Path, track: &Track) -> Result<(), OutputError> {
    let [x, y, z] = [track.axis(0), track.axis(1), track.axis(2)];
    write_csv(
        path,
        &["t_s", "x_m", "y_m", "z_m"],
        &[&track.t_s, &x, &y, &z],
    )
}

pub fn read_track_csv(path: &Path) -> Result<Track, ProductError> {
    let c = read_csv(path, &["t_s", "x_m", "y_m", "z_m"])?;
    Ok(Track {
        position_m: (0..c[0].len())
            .map(|i| [c[1][i], c[2][i], c[3][i]])
            .collect(),
        t_s: c[0].clone(),
    })
}

/// The sensor logs, each at its own rate: `imu.csv` (`t_s,x_m,y_m,z_m`, the IMU's position),
/// `geostar.csv` (`t_s,x_m,y_m`) and `altimeter.csv` (`t_s,z_m`) in `dir`.
///
/// With `[attitude]`, `imu.csv` has three more columns, `roll_rad,pitch_rad,yaw_rad`: the
/// attitude the IMU reports ([`NavLog::imu_attitude_rad`]); without, it is as before.
pub fn write_nav_logs(dir: &Path, nav: &NavLog) -> Result<(), OutputError> {
    match &nav.imu_attitude_rad {
        None => write_track_csv(&dir.join(IMU_CSV), &nav.imu)?,
        Some(att) => {
            let track = &nav.imu;
            let [x, y, z] = [track.axis(0), track.axis(1), track.axis(2)];
            let [r, p, yaw] = [0, 1, 2].map(|a| att.iter().map(|v| v[a]).collect::<Vec<f64>>());
            write_csv(
                &dir.join(IMU_CSV),
                &IMU_ATTITUDE_COLUMNS,
                &[&track.t_s, &x, &y, &z, &r, &p, &yaw],
            )?
        }
    }
    let gx: Vec<f64> = nav.geostar_xy_m.iter().map(|p| p[0]).collect();
    let gy: Vec<f64> = nav.geostar_xy_m.iter().map(|p| p[1]).collect();
    match &nav.rdss {
        None => write_csv(
            &dir.join(GEOSTAR_CSV),
            &["t_s", "x_m", "y_m"],
            &[&nav.geostar_t_s, &gx, &gy],
        )?,
        // RDSS fixes carry their predicted covariance: the Kalman/RTS strategy weighs them by it.
        Some(r) => {
            let cov = |a: usize, b: usize| -> Vec<f64> {
                r.predicted_cov_m2.iter().map(|c| c[a][b]).collect()
            };
            write_csv(
                &dir.join(GEOSTAR_CSV),
                &GEOSTAR_RDSS_COLUMNS,
                &[
                    &nav.geostar_t_s,
                    &gx,
                    &gy,
                    &cov(0, 0),
                    &cov(0, 1),
                    &cov(1, 1),
                ],
            )?
        }
    }
    write_csv(
        &dir.join(ALTIMETER_CSV),
        &["t_s", "z_m"],
        &[&nav.altimeter_t_s, &nav.altimeter_z_m],
    )
}

pub fn read_nav_logs(dir: &Path) -> Result<NavLog, ProductError> {
    let imu_path = dir.join(IMU_CSV);
    let imu = read_track_csv(&imu_path)?;
    let imu_attitude_rad = if csv_has_column(&imu_path, "roll_rad") {
        let c = read_csv(&imu_path, &IMU_ATTITUDE_COLUMNS)?;
        Some(
            (0..c[0].len())
                .map(|i| [c[4][i], c[5][i], c[6][i]])
                .collect(),
        )
    } else {
        None
    };
    let geostar_path = dir.join(GEOSTAR_CSV);
    let rdss = csv_has_column(&geostar_path, "cov_xx_m2");
    let g = if rdss {
        read_csv(&geostar_path, &GEOSTAR_RDSS_COLUMNS)?
    } else {
        read_csv(&geostar_path, &["t_s", "x_m", "y_m"])?
    };
    let a = read_csv(&dir.join(ALTIMETER_CSV), &["t_s", "z_m"])?;
    let n = g[0].len();
    Ok(NavLog {
        imu,
        imu_attitude_error_rad: None,
        imu_attitude_rad,
        geostar_xy_m: (0..n).map(|i| [g[1][i], g[2][i]]).collect(),
        geostar_t_s: g[0].clone(),
        altimeter_t_s: a[0].clone(),
        altimeter_z_m: a[1].clone(),
        // The log keeps what the strategies read (the fixes' covariance); the truth diagnostics
        // and the dropped fixes stay with the simulation's own report.
        rdss: rdss.then(|| crate::sensors::rdss::RdssLog {
            predicted_cov_m2: (0..n)
                .map(|i| [[g[3][i], g[4][i]], [g[4][i], g[5][i]]])
                .collect(),
            fix_error_m: Vec::new(),
            failed: Vec::new(),
            attempted: n,
            max_iterations: 0,
        }),
    })
}

/// `geostar.csv` for `geostar.model = "rdss"`: the fixes and their predicted covariance.
const GEOSTAR_RDSS_COLUMNS: [&str; 6] =
    ["t_s", "x_m", "y_m", "cov_xx_m2", "cov_xy_m2", "cov_yy_m2"];

/// Whether the CSV's header row names `column` (false for an unreadable file: the read that
/// follows reports it).
fn csv_has_column(path: &Path, column: &str) -> bool {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| csv_records(t.strip_prefix('\u{feff}').unwrap_or(&t), true).ok())
        .and_then(|records| {
            records
                .into_iter()
                .find(|(_, r)| !is_blank(r))
                .map(|(_, h)| h.iter().any(|n| n.trim() == column))
        })
        .unwrap_or(false)
}

pub const RAW_NPY: &str = "raw.npy";
pub const RAW_JSON: &str = "raw.json";
/// The phase history as a CPHD 1.0.1 (`simulate --format cphd`).
pub const RAW_CPHD: &str = "raw.cphd";
pub const TRUTH_CSV: &str = "truth.csv";
pub const IMU_CSV: &str = "imu.csv";
/// `imu.csv`'s columns with `[attitude]` (see [`write_nav_logs`]).
const IMU_ATTITUDE_COLUMNS: [&str; 7] = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "roll_rad",
    "pitch_rad",
    "yaw_rad",
];
pub const GEOSTAR_CSV: &str = "geostar.csv";
pub const ALTIMETER_CSV: &str = "altimeter.csv";
pub const TARGETS_JSON: &str = "targets.json";
pub const SLC_NPY: &str = "slc.npy";
/// The SICD 1.3 NITF of `focus --format sicd`.
pub const SLC_NITF: &str = "slc.nitf";
pub const SLC_JSON: &str = "slc.json";
pub const TRACK_CSV: &str = "track.csv";
/// Scenes with surfaces: every scatterer echoed, float64 `[N, 5]` (`simulate`).
pub const SCATTERERS_NPY: &str = "scatterers.npy";
/// Scenes with surfaces: the motion-free reference image and its `slc.json`
/// (`products::reference`, [`read_reference_json`]).
pub const SLC_REFERENCE_NPY: &str = "slc_reference.npy";
pub const SLC_REFERENCE_JSON: &str = "slc_reference.json";

// --------------------------------------------------------------------------------- JSON

/// Writes pretty JSON with a final newline, atomically.
pub fn write_json_value(path: &Path, doc: &Value) -> Result<(), OutputError> {
    let text = serde_json::to_string_pretty(doc).map_err(|e| OutputError::new(path, e))?;
    write_atomic(path, format!("{text}\n").as_bytes())
}

pub fn read_json_object(path: &Path) -> Result<Map<String, Value>, ProductError> {
    let err = |m: String| ProductError::new(path, m);
    let text = std::fs::read_to_string(path).map_err(|e| err(format!("cannot read it ({e})")))?;
    match serde_json::from_str::<Value>(&text) {
        Ok(Value::Object(m)) => Ok(m),
        Ok(_) => Err(err("is not a JSON object ({...})".to_string())),
        Err(e) => Err(err(format!("is not valid JSON: {e}"))),
    }
}

/// Typed access to the keys of a JSON object, with errors that name the file and key.
pub struct Keys<'a> {
    pub path: &'a Path,
    pub map: &'a Map<String, Value>,
    /// Dotted prefix of this object inside the file, e.g. `targets[2].`.
    pub prefix: String,
}

impl<'a> Keys<'a> {
    pub fn new(path: &'a Path, map: &'a Map<String, Value>) -> Self {
        Self {
            path,
            map,
            prefix: String::new(),
        }
    }

    fn err(&self, key: &str, m: impl std::fmt::Display) -> ProductError {
        ProductError::new(self.path, format!("{}{key}: {m}", self.prefix))
    }

    pub fn opt_f64(&self, key: &str) -> Result<Option<f64>, ProductError> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v
                .as_f64()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| self.err(key, format!("{v} is not a finite number"))),
        }
    }

    pub fn f64(&self, key: &str, what: &str) -> Result<f64, ProductError> {
        self.opt_f64(key)?
            .ok_or_else(|| self.err(key, format!("missing: add it ({what})")))
    }

    pub fn positive(&self, key: &str, what: &str) -> Result<f64, ProductError> {
        let v = self.f64(key, what)?;
        if v > 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("{v} must be positive ({what})")))
        }
    }

    pub fn opt_usize(&self, key: &str) -> Result<Option<usize>, ProductError> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => v
                .as_u64()
                .map(|n| Some(n as usize))
                .ok_or_else(|| self.err(key, format!("{v} is not a whole number ≥ 0"))),
        }
    }

    pub fn usize(&self, key: &str, what: &str) -> Result<usize, ProductError> {
        self.opt_usize(key)?
            .ok_or_else(|| self.err(key, format!("missing: add it ({what})")))
    }

    pub fn opt_str(&self, key: &str) -> Result<Option<&'a str>, ProductError> {
        match self.map.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.as_str())),
            Some(v) => Err(self.err(key, format!("{v} is not a string"))),
        }
    }

    pub fn window(&self, key: &str) -> Result<Window, ProductError> {
        match self.opt_str(key)? {
            None => Ok(Window::Uniform),
            Some(s) => Window::parse(s).map_err(|e| self.err(key, e)),
        }
    }
}

// ------------------------------------------------------------------------------ targets

/// `targets.json`: each target's name, scene position and amplitude, and where it should
/// appear on the zero-Doppler grid (`azimuth_m`, `slant_range_m`), which is all `score` reads.
pub fn write_targets_json(
    path: &Path,
    scene: &crate::scene::Scene,
    expected: &[ExpectedTarget],
) -> Result<(), OutputError> {
    let targets: Vec<Value> = scene
        .targets
        .iter()
        .zip(expected)
        .map(|(t, e)| {
            json!({
                "name": t.name,
                "position_m": t.position_m,
                "amplitude": t.amplitude,
                "azimuth_m": e.azimuth_m,
                "slant_range_m": e.slant_range_m,
            })
        })
        .collect();
    write_json_value(
        path,
        &json!({ "format": "sarmoco-targets-1", "targets": targets }),
    )
}

pub fn read_targets_json(path: &Path) -> Result<Vec<ExpectedTarget>, ProductError> {
    let doc = read_json_object(path)?;
    let list = match doc.get("targets") {
        Some(Value::Array(a)) if !a.is_empty() => a,
        _ => {
            return Err(ProductError::new(
                path,
                "targets: missing or empty: add \"targets\": [{\"name\": ..., \"azimuth_m\": ..., \
                 \"slant_range_m\": ...}]",
            ));
        }
    };
    let mut names = std::collections::BTreeSet::new();
    list.iter()
        .enumerate()
        .map(|(i, t)| {
            let Value::Object(m) = t else {
                return Err(ProductError::new(
                    path,
                    format!("targets[{i}]: is not an object"),
                ));
            };
            let keys = Keys {
                path,
                map: m,
                prefix: format!("targets[{i}]."),
            };
            // A name is required and must be unique: score reports targets by name, and the
            // name goes into file names and report tables (scene::validate::check_name).
            let name = keys.opt_str("name")?.ok_or_else(|| {
                ProductError::new(
                    path,
                    format!("targets[{i}].name: missing: give every target a name"),
                )
            })?;
            crate::scene::validate::check_name("", name).map_err(|e| {
                ProductError::new(path, format!("targets[{i}].name: {}", e.message))
            })?;
            if names.contains(name) {
                return Err(ProductError::new(
                    path,
                    format!(
                        "targets[{i}].name: '{name}' is used twice: give every target its own name"
                    ),
                ));
            }
            names.insert(name.to_string());
            Ok(ExpectedTarget {
                name: name.to_string(),
                azimuth_m: keys.f64("azimuth_m", "along-track position of the peak, m")?,
                slant_range_m: keys.positive("slant_range_m", "closest-approach slant range, m")?,
                amplitude: keys.opt_f64("amplitude")?,
            })
        })
        .collect()
}
