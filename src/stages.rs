//! # Stages through files: `simulate`, `focus` and `score`
//!
//! `sarmoco run` in three commands that meet at open files (README, "Stages and their files";
//! formats in [`crate::output::products`]):
//! 1. [`simulate`]: the scene → `raw.npy` (echoes along the true track, MODEL.md §3),
//!    `raw.json`, `truth.csv`, the sensor logs and `targets.json`;
//! 2. [`focus`]: `raw.npy` + one track (a file, or an estimate from the logs) → `slc.npy`,
//!    `slc.json` and `track.csv`;
//! 3. [`score`]: any complex64 `.npy` with an `slc.json` + `targets.json` → `report.json`.
//!
//! Each calls the same [`crate::pipeline`] stage functions as `run`, and every number crosses
//! the files bit-exactly (f32 samples as stored, f64 in shortest round-trip text), so the stages
//! give `run`'s numbers to the last digit. `focus` sees the true track only for `--estimate
//! truth`, which reads `truth.csv`.

use crate::focus::Slc;
use crate::focus::range_doppler::FocusWorkspace;
use crate::fusion::{self, EstimatedTrack};
use crate::numerics::sampling::pulse_times_s;
use crate::output::products::{self as p, ProductError};
use crate::output::report::{NavRmsReport, StrategyReport};
use crate::output::{OutputError, npy};
use crate::pipeline::{self, PipelineError};
use crate::quality::{TargetQuality, Theory};
use crate::scene::{self, BpRegion, Focuser, MocoOrder, RangeFilter, Scene};
use crate::scene::{Autofocus, Navigation, Strategy};
use crate::trajectory::{self, Track};
use rustfft::FftPlanner;
use serde::Serialize;
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

pub mod checks;
pub mod cphd;
pub mod extended;

/// A stage failed: bad input (exit code 2) or a failure while running (exit code 1).
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    #[error("{0}")]
    Input(String),
    #[error("{0}")]
    Runtime(String),
}

impl From<ProductError> for StageError {
    fn from(e: ProductError) -> Self {
        StageError::Input(e.to_string())
    }
}
impl From<OutputError> for StageError {
    fn from(e: OutputError) -> Self {
        StageError::Runtime(e.to_string())
    }
}
impl From<PipelineError> for StageError {
    fn from(e: PipelineError) -> Self {
        match e {
            PipelineError::Input(m) => StageError::Input(m),
            PipelineError::Runtime(m) => StageError::Runtime(m),
        }
    }
}

// ------------------------------------------------------------------------------ simulate

/// What `simulate` wrote.
pub struct Simulated {
    pub scene: Scene,
    pub files: Vec<String>,
}

/// Simulates the scene of `tree` (a scene file's tree after `--set`) into `out`; with `cphd`,
/// writes `raw.cphd` too, its PVPs along that track ([`cphd`]).
pub fn simulate(
    tree: toml::Table,
    out: &Path,
    cphd: Option<&cphd::CphdTrack>,
) -> Result<Simulated, StageError> {
    let scene_json =
        serde_json::to_value(&tree).map_err(|e| StageError::Input(format!("scene: {e}")))?;
    let scene = scene::from_tree(tree).map_err(|e| StageError::Input(e.to_string()))?;
    scene::validate::require_targets(&scene).map_err(|e| StageError::Input(e.to_string()))?;
    let (truth, pulse_t_s, true_track) = pipeline::true_motion(&scene)?;
    // A scene with surfaces: its scatterers generated and sorted once, for the true echo and
    // for `scatterers.npy` and the reference (surfaces always take the NUFFT echo).
    let sorted =
        (!scene.surfaces.is_empty()).then(|| pipeline::extended::sorted_scatterers(&scene));
    let raw = match &sorted {
        Some(sorted) => pipeline::extended::echo_along(&scene, &true_track, sorted, true).0,
        None => pipeline::synthesize_raw(&scene, &true_track),
    };
    let (n_rg, axes) = (raw.grid.n_rg, pipeline::RAW_AXES);
    pipeline::finite::check_samples("the raw echoes", &raw.data, n_rg, axes, &scene)
        .map_err(StageError::Runtime)?;
    let nav =
        pipeline::simulate_nav(&scene, &truth).map_err(|e| StageError::Input(e.to_string()))?;
    let grid = raw.grid;
    npy::write_complex64(&out.join(p::RAW_NPY), &[grid.n_az, grid.n_rg], &raw.data)?;
    let mut files = vec![p::RAW_NPY.to_string(), p::TRUTH_CSV.to_string()];
    if let Some(source) = cphd {
        let pvp = cphd::pvp_track(&scene, source, &true_track, nav.as_ref(), &pulse_t_s)?;
        let path = out.join(p::RAW_CPHD);
        crate::output::cphd::write_cphd(&path, &scene, &raw, &pvp.1, &pvp.0)?;
        files.push(p::RAW_CPHD.to_string());
    }
    drop(raw);
    // Scenes with surfaces: the scatterer set and the motion-free reference.
    let extended_files = extended::simulate_files(&scene, sorted, out)?;
    files.extend(extended_files.iter().cloned());
    p::write_track_csv(&out.join(p::TRUTH_CSV), &true_track)?;
    if let Some(nav) = &nav {
        p::write_nav_logs(out, nav)?;
        files.extend([p::IMU_CSV, p::GEOSTAR_CSV, p::ALTIMETER_CSV].map(String::from));
    }
    p::write_targets_json(
        &out.join(p::TARGETS_JSON),
        &scene,
        &pipeline::expected_targets(&scene),
    )?;
    files.push(p::TARGETS_JSON.to_string());
    let mut doc = describe(&scene);
    let m = doc.as_object_mut().expect("an object");
    let mut listed = Map::new();
    listed.insert("raw".into(), json!(p::RAW_NPY));
    listed.insert("truth".into(), json!(p::TRUTH_CSV));
    listed.insert("targets".into(), json!(p::TARGETS_JSON));
    if cphd.is_some() {
        listed.insert("cphd".into(), json!(p::RAW_CPHD));
    }
    if !extended_files.is_empty() {
        listed.insert("scatterers".into(), json!(p::SCATTERERS_NPY));
        listed.insert("reference".into(), json!(p::SLC_REFERENCE_JSON));
    }
    if nav.is_some() {
        listed.insert("imu".into(), json!(p::IMU_CSV));
        listed.insert("geostar".into(), json!(p::GEOSTAR_CSV));
        listed.insert("altimeter".into(), json!(p::ALTIMETER_CSV));
    }
    m.insert("files".into(), Value::Object(listed));
    m.insert("scene".into(), scene_json);
    // Ties the files to this raw.json: `focus` refuses a file whose digest differs.
    let mut digests = Map::new();
    for name in &files {
        let path = out.join(name);
        let d = crate::output::digest::of_file(&path)
            .map_err(|e| StageError::Runtime(format!("cannot read {}: {e}", path.display())))?;
        digests.insert(name.clone(), json!(d));
    }
    m.insert("digests".into(), Value::Object(digests));
    // raw.json last: its presence means the directory is complete.
    p::write_json_value(&out.join(p::RAW_JSON), &doc)?;
    files.push(p::RAW_JSON.to_string());
    Ok(Simulated { scene, files })
}

fn moco_name(m: MocoOrder) -> &'static str {
    crate::output::report::moco_name(m)
}

/// The documented, derived sections of `raw.json`: everything needed to focus `raw.npy`, with
/// units in the key names. `focus` rebuilds the scene from the `scene` section and checks that
/// it gives exactly these values.
pub fn describe(scene: &Scene) -> Value {
    let g = scene.data_grid();
    let r = &scene.radar;
    let pr = &scene.processing;
    json!({
        "format": "sarmoco-raw-1",
        "data": {
            "file": p::RAW_NPY,
            "dtype": "complex64",
            "shape": [g.n_az, g.n_rg],
            "rows": "pulse k, transmitted at t_s = k / prf_hz",
            "columns": "fast-time sample j at fast_time_start_s + j / sample_rate_hz, i.e. slant range c (fast_time_start_s + j / sample_rate_hz) / 2",
            "baseband": "demodulated by exp(-j 2 pi carrier_hz t); unit-amplitude target echo has amplitude 1 at beam centre",
        },
        "grid": {
            "n_pulses": g.n_az,
            "n_samples": g.n_rg,
            "prf_hz": g.prf_hz,
            "sample_rate_hz": g.sample_rate_hz,
            "fast_time_start_s": g.fast_time_start_s,
            "range_spacing_m": g.range_spacing_m(),
            "first_slant_range_m": g.slant_range_m(0.0),
        },
        "radar": {
            "carrier_hz": r.carrier_hz,
            "wavelength_m": r.wavelength_m(),
            "bandwidth_hz": r.bandwidth_hz,
            "pulse_len_s": r.pulse_len_s,
            "chirp_rate_hz_per_s": r.chirp_rate_hz_per_s(),
            "antenna_length_m": r.antenna_length_m,
        },
        "platform": {
            "speed_mps": scene.platform.speed_mps,
            "altitude_m": scene.platform.altitude_m,
            "duration_s": scene.platform.duration_s,
            "frame": "x along track, y toward the scene, z up; nominal APC (speed_mps t, 0, altitude_m)",
        },
        "swath": {
            "near_range_m": scene.swath.near_range_m,
            "far_range_m": scene.swath.far_range_m,
            "reference_range_m": scene.swath.reference_range_m(),
        },
        "processing": {
            "range_window": pr.range_window.to_string(),
            "azimuth_window": pr.azimuth_window.to_string(),
            "azimuth_band_hz": scene.azimuth_band_hz(),
            "range_filter": match pr.range_filter {
                RangeFilter::Matched => "matched",
                RangeFilter::Equalised => "equalised",
            },
            "moco": moco_name(pr.moco),
            "focuser": crate::output::report::focuser_name(pr.focuser),
            "src": pr.src,
            "rcmc_taps": pr.rcmc_taps,
            "bp_region": match pr.bp_region {
                BpRegion::Chips => "chips",
                BpRegion::Full => "full",
            },
            "bp_chip_azimuth_m": pr.bp_chip_azimuth_m,
            "bp_chip_range_m": pr.bp_chip_range_m,
            "fusion_degree": scene.fusion_degree,
        },
    })
}

// --------------------------------------------------------------------------------- focus

/// The raw data of a `simulate` directory, ready to focus.
pub struct RawInput {
    pub dir: PathBuf,
    pub scene: Scene,
    pub raw: crate::echo::RawEcho,
    /// `raw.json`'s digests of the files beside it, checked as each is read.
    pub digests: BTreeMap<String, String>,
}

/// Reads `raw.json` and `raw.npy` of `dir`, checking them against each other.
pub fn read_raw(dir: &Path) -> Result<RawInput, StageError> {
    let (json_path, scene, digests) = read_raw_scene(dir)?;
    let npy_path = dir.join(p::RAW_NPY);
    let (shape, data) =
        npy::read_complex64(&npy_path).map_err(|m| ProductError::new(&npy_path, m))?;
    let grid = scene.data_grid();
    if shape != [grid.n_az, grid.n_rg] {
        return Err(StageError::Input(
            ProductError::new(
                &npy_path,
                format!(
                    "has shape {shape:?}, but raw.json grid says [n_pulses, n_samples] = [{}, {}]: \
                     the files are from different runs; simulate again",
                    grid.n_az, grid.n_rg
                ),
            )
            .to_string(),
        ));
    }
    // After the shape, whose message is the more specific.
    checks::verify_digest(dir, p::RAW_NPY, &digests, &json_path, true)?;
    pipeline::finite::check_samples("its samples", &data, grid.n_rg, pipeline::RAW_AXES, &scene)
        .map_err(|m| StageError::Input(ProductError::new(&npy_path, m).to_string()))?;
    Ok(RawInput {
        dir: dir.to_path_buf(),
        scene,
        raw: crate::echo::RawEcho { grid, data },
        digests,
    })
}

/// `raw.json` of `dir`: its path, the scene it describes (checked against its derived
/// sections) and the digests of the files beside it.
pub fn read_raw_scene(
    dir: &Path,
) -> Result<(PathBuf, Scene, BTreeMap<String, String>), StageError> {
    let json_path = dir.join(p::RAW_JSON);

    let doc = p::read_json_object(&json_path)?;
    let err = |m: String| StageError::Input(ProductError::new(&json_path, m).to_string());
    let tree = match doc.get("scene") {
        Some(v @ Value::Object(_)) => {
            serde::Deserialize::deserialize(v.clone()).map_err(|e: serde_json::Error| {
                err(format!(
                    "scene: not a scene tree ({e}): write the scene file's keys"
                ))
            })?
        }
        _ => {
            return Err(err(
                "scene: missing: raw.json needs the scene section that sarmoco simulate writes"
                    .to_string(),
            ));
        }
    };
    let scene = scene::from_tree(tree).map_err(|e| err(format!("scene.{e}")))?;
    // The derived sections are documentation, but they must not contradict the scene.
    let derived = describe(&scene);
    checks::check_raw_sections(&json_path, &doc, &derived)?;
    for section in ["grid", "radar", "platform", "swath", "processing"] {
        let Some(Value::Object(want)) = derived.get(section) else {
            continue;
        };
        let Some(have) = doc.get(section) else {
            continue;
        };
        for (key, w) in want {
            if let Some(h) = have.get(key)
                && h != w
            {
                return Err(err(format!(
                    "{section}.{key} is {h} but the scene section gives {w}: edit the \
                         scene section (sarmoco focuses with it) and leave {section} as \
                         simulate wrote it"
                )));
            }
        }
    }
    let digests = p::read_digests(&json_path, &doc)?;
    Ok((json_path, scene, digests))
}

/// Which track `focus` believes.
#[derive(Debug, Clone)]
pub enum TrackSource {
    /// A track CSV (`t_s,x_m,y_m,z_m`), interpolated to the pulse times unless given at them.
    File(PathBuf),
    /// A strategy estimated from the directory's sensor logs (`truth` reads `truth.csv`).
    Estimate(Strategy),
    /// The PVP track of a CPHD ([`cphd::read_raw_cphd`]), at the pulse times.
    Cphd { path: PathBuf, track: Track },
}

/// What `focus` wrote.
pub struct Focused {
    pub name: String,
    pub slc: Slc,
    pub estimate: EstimatedTrack,
}

/// The track at the pulse times: as given if its times are the pulse times, else a cubic
/// spline through it (MODEL.md §5), which must cover the flight.
pub fn track_at_pulses(path: &Path, pulse_t_s: &[f64]) -> Result<Track, StageError> {
    let track = p::read_track_csv(path)?;
    if track.t_s == pulse_t_s {
        return Ok(track);
    }
    let (first, last) = (pulse_t_s[0], pulse_t_s[pulse_t_s.len() - 1]);
    let (t0, t1) = (track.t_s[0], track.t_s[track.t_s.len() - 1]);
    if t0 > first || t1 < last || track.t_s.len() < 4 {
        return Err(StageError::Input(
            ProductError::new(
                path,
                format!(
                    "column 't_s' covers {t0}..{t1} s with {} rows, but the pulses span \
                     {first}..{last} s: give at least 4 rows over the whole flight",
                    track.t_s.len()
                ),
            )
            .to_string(),
        ));
    }
    trajectory::interpolate_cubic(&track, pulse_t_s)
        .map_err(|e| StageError::Input(ProductError::new(path, e.to_string()).to_string()))
}

/// A track given whole (a file, a CPHD's PVPs), its image named `label` (`label/focuser`).
fn given_track(track: Track, label: &str, focuser: Focuser) -> (String, EstimatedTrack, Focuser) {
    let name = match focuser {
        Focuser::RangeDoppler => label.to_string(),
        other => format!("{label}/{}", other.name()),
    };
    let estimate = EstimatedTrack {
        strategy: label.into(),
        track,
        fit: None,
        sigma_m: None,
        attitude_rad: None,
    };
    (name, estimate, focuser)
}

/// Focuses `input` along `source` with `focuser` (the scene's when `None`).
pub fn focus(
    input: &RawInput,
    source: &TrackSource,
    focuser: Option<Focuser>,
) -> Result<Focused, StageError> {
    let scene = &input.scene;
    let grid = input.raw.grid;
    let pulse_t_s = pulse_times_s(grid.n_az, grid.prf_hz);
    let (name, estimate, focuser) = match source {
        TrackSource::File(path) => {
            let track = track_at_pulses(path, &pulse_t_s)?;
            checks::check_track_bounds(path, &track, scene)?;
            given_track(track, "track", focuser.unwrap_or(scene.processing.focuser))
        }
        TrackSource::Cphd { track, .. } => given_track(
            track.clone(),
            "cphd",
            focuser.unwrap_or(scene.processing.focuser),
        ),
        TrackSource::Estimate(spec) => {
            if spec.autofocus != Autofocus::None {
                return Err(StageError::Input(format!(
                    "--estimate {spec}: focus runs no autofocus: use {} here, or sarmoco run \
                     for +pga",
                    spec.navigation
                )));
            }
            let focuser = focuser.unwrap_or(spec.focuser);
            let estimate = match spec.navigation {
                Navigation::Truth => {
                    let json = input.dir.join(p::RAW_JSON);
                    checks::verify_digest(&input.dir, p::TRUTH_CSV, &input.digests, &json, false)?;
                    let path = input.dir.join(p::TRUTH_CSV);
                    let track = track_at_pulses(&path, &pulse_t_s)?;
                    checks::check_track_bounds(&path, &track, scene)?;
                    pipeline::truth_estimate(track)
                }
                s => {
                    let nav = if spec.needs_sensors() {
                        let json = input.dir.join(p::RAW_JSON);
                        for log in [p::IMU_CSV, p::GEOSTAR_CSV, p::ALTIMETER_CSV] {
                            checks::verify_digest(&input.dir, log, &input.digests, &json, false)?;
                        }
                        let nav = p::read_nav_logs(&input.dir)?;
                        checks::check_log_coverage(&input.dir, &nav, scene, &pulse_t_s)?;
                        Some(nav)
                    } else {
                        None
                    };
                    pipeline::estimate_navigated(s, scene, nav.as_ref(), &pulse_t_s)
                        .map_err(|e| StageError::Input(format!("--estimate {spec}: {e}")))?
                }
            };
            let spec = Strategy {
                navigation: spec.navigation,
                autofocus: spec.autofocus,
                focuser,
            };
            (spec.name(), estimate, focuser)
        }
    };
    let what = format!("the track of {name}");
    pipeline::finite::check_track(&what, &estimate.track.t_s, &estimate.track.position_m)
        .map_err(StageError::Runtime)?;
    let expected = pipeline::expected_targets(scene);
    let mut planner = FftPlanner::new();
    let spectrum = pipeline::compress(scene, &input.raw, &mut planner);
    let (n_rg, axes) = (spectrum.grid.n_rg, pipeline::SPECTRA_AXES);
    pipeline::finite::check_samples("the range spectra", &spectrum.data, n_rg, axes, scene)
        .map_err(StageError::Runtime)?;
    let axes = pipeline::believed_antenna_axes(scene, &estimate);
    let (slc, _, _) = pipeline::form_image(
        scene,
        focuser,
        &spectrum,
        &estimate.track,
        axes.as_deref(),
        &expected,
        &mut FocusWorkspace::default(),
        &mut planner,
    )
    .map_err(|e| StageError::Runtime(format!("focusing {name}: {e}")))?;
    let what = format!("the SLC of {name}");
    pipeline::finite::check_samples(&what, &slc.data, slc.grid.n_rg, pipeline::SLC_AXES, scene)
        .map_err(StageError::Runtime)?;
    Ok(Focused {
        name,
        slc,
        estimate,
    })
}

/// The file formats `focus` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlcFormat {
    /// `slc.npy` (with `slc.json` and `track.csv`).
    Npy,
    /// `slc.nitf`, a SICD 1.3 ([`crate::output::sicd`]), beside the `.npy` files.
    Sicd,
}

/// Writes `slc.npy`, `track.csv`, with [`SlcFormat::Sicd`] `slc.nitf`, and then `slc.json`
/// into `out`.
pub fn write_focused(
    out: &Path,
    scene: &Scene,
    f: &Focused,
    format: SlcFormat,
) -> Result<(), StageError> {
    let g = f.slc.grid;
    npy::write_complex64(&out.join(p::SLC_NPY), &[g.n_az, g.n_rg], &f.slc.data)?;
    p::write_track_csv(&out.join(p::TRACK_CSV), &f.estimate.track)?;
    let mut meta = p::SlcMeta::of_scene(scene, &f.name, g, p::SLC_NPY, Some(p::TRACK_CSV));
    let mut written = vec![p::SLC_NPY, p::TRACK_CSV];
    if format == SlcFormat::Sicd {
        let theory = crate::quality::theory::theory_of(&meta.response)
            .map_err(|e| StageError::Runtime(format!("the SICD's theory: {e}")))?;
        crate::output::sicd::write_sicd(&out.join(p::SLC_NITF), scene, &f.name, &f.slc, &theory)?;
        written.push(p::SLC_NITF);
    }
    for name in written {
        let path = out.join(name);
        let d = crate::output::digest::of_file(&path)
            .map_err(|e| StageError::Runtime(format!("cannot read {}: {e}", path.display())))?;
        meta.digests.insert(name.to_string(), d);
    }
    p::write_slc_json(&out.join(p::SLC_JSON), &meta)?;
    Ok(())
}

// --------------------------------------------------------------------------------- score

/// `report.json` of `score`: `run`'s schema, with `scene` taken from `slc.json`
/// (`scene_summary`, `null` for an outside image) and one strategy, the image's.
#[derive(Debug, Clone, Serialize)]
pub struct ScoreReport {
    pub sarmoco_version: String,
    pub scene: Value,
    pub theory: Theory,
    pub strategies: Vec<StrategyReport>,
    pub timings_s: BTreeMap<String, f64>,
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The SICD that `score` reads instead of `slc.npy` + `slc.json`: `path` itself when it is a
/// `.nitf`/`.ntf` file, or `path/slc.nitf` in a directory without `slc.json`.
pub fn sicd_input(path: &Path) -> Option<PathBuf> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if path.is_file() && (ext.eq_ignore_ascii_case("nitf") || ext.eq_ignore_ascii_case("ntf")) {
        return Some(path.to_path_buf());
    }
    let nitf = path.join(p::SLC_NITF);
    (!path.join(p::SLC_JSON).exists() && nitf.is_file()).then_some(nitf)
}

/// Scores the image of `slc_dir` (or of a SICD, [`sicd_input`]) against `targets`; with `truth`, also the navigation error
/// of the track the image names (`track_file`) against that true track; with `reference`
/// (an extended scene's `slc_reference.json`, [`extended`]), its `image_quality`.
pub fn score(
    slc_dir: &Path,
    targets: &Path,
    truth: Option<&Path>,
    reference: Option<&Path>,
) -> Result<ScoreReport, StageError> {
    let (meta, shape, data, json_path, npy_path) = match sicd_input(slc_dir) {
        Some(path) => {
            let img = crate::output::sicd::read::read_sicd(&path)?;
            let shape = vec![img.meta.grid.n_az, img.meta.grid.n_rg];
            (img.meta, shape, img.data, path.clone(), path)
        }
        None => {
            let json_path = slc_dir.join(p::SLC_JSON);
            let meta = p::read_slc_json(&json_path)?;
            checks::verify_digest(slc_dir, &meta.slc_file, &meta.digests, &json_path, false)?;
            let npy_path = slc_dir.join(&meta.slc_file);
            let (shape, data) =
                npy::read_complex64(&npy_path).map_err(|m| ProductError::new(&npy_path, m))?;
            (meta, shape, data, json_path, npy_path)
        }
    };
    if let Some((row, col, count)) = pipeline::finite::first_non_finite(&data, meta.grid.n_rg) {
        return Err(StageError::Input(
            ProductError::new(
                &npy_path,
                format!(
                    "holds {count} non-finite samples (first at azimuth row {row}, range column \
                 {col}): an image must be finite to be scored; replace them (e.g. \
                 numpy.nan_to_num) or fix the processor"
                ),
            )
            .to_string(),
        ));
    }
    if shape != [meta.grid.n_az, meta.grid.n_rg] {
        return Err(StageError::Input(
            ProductError::new(
                &npy_path,
                format!(
                    "has shape {shape:?}, but {} says [n_az, n_rg] = [{}, {}]: make n_az and \
                     n_rg the array's shape (rows azimuth, columns range)",
                    json_path.display(),
                    meta.grid.n_az,
                    meta.grid.n_rg
                ),
            )
            .to_string(),
        ));
    }
    let expected = p::read_targets_json(targets)?;
    let theory = crate::quality::theory::theory_of(&meta.response)
        .map_err(|e| StageError::Input(ProductError::new(&json_path, e.to_string()).to_string()))?;
    let nav_rms = match truth {
        None => NavRmsReport {
            x: None,
            y: None,
            z: None,
            los: None,
        },
        Some(truth_path) => {
            let need = |v: Option<f64>, key: &str| {
                v.ok_or_else(|| {
                    StageError::Input(
                        ProductError::new(
                            &json_path,
                            format!("{key}: missing, and --truth needs it for the LOS error"),
                        )
                        .to_string(),
                    )
                })
            };
            let h = need(meta.altitude_m, "altitude_m")?;
            let rr = need(meta.reference_range_m, "reference_range_m")?;
            let track_name = meta.track_file.as_deref().ok_or_else(|| {
                StageError::Input(
                    ProductError::new(
                        &json_path,
                        "track_file: missing, and --truth needs the track the image was focused \
                         along",
                    )
                    .to_string(),
                )
            })?;
            checks::verify_digest(slc_dir, track_name, &meta.digests, &json_path, false)?;
            let track = p::read_track_csv(&slc_dir.join(track_name))?;
            let truth_track = track_at_pulses(truth_path, &track.t_s)?;
            let r = fusion::nav_rms(&track, &truth_track, rr, meta.response.speed_mps, h)
                .map_err(|e| StageError::Input(format!("--truth: {e}")))?;
            NavRmsReport {
                x: finite(r.x),
                y: finite(r.y),
                z: finite(r.z),
                los: finite(r.los),
            }
        }
    };
    let slc = Slc {
        grid: meta.grid,
        data,
    };
    let t = Instant::now();
    let scored = pipeline::score_image(&slc, &expected, &theory, &meta.quality);
    let image_quality = match reference {
        None => None,
        Some(r) => Some(extended::image_quality(
            r,
            &slc,
            &json_path,
            &expected,
            &scored.measurements,
        )?),
    };
    let quality_s = t.elapsed().as_secs_f64();
    let mut files = BTreeMap::new();
    files.insert("slc".to_string(), meta.slc_file.clone());
    if json_path != npy_path {
        files.insert("slc_grid".to_string(), p::SLC_JSON.to_string());
    }
    let targets: Vec<TargetQuality> = scored
        .measurements
        .iter()
        .map(|m| m.quality.clone())
        .collect();
    Ok(ScoreReport {
        sarmoco_version: env!("CARGO_PKG_VERSION").to_string(),
        scene: meta.scene.clone().unwrap_or(Value::Null),
        theory,
        strategies: vec![StrategyReport {
            name: meta.strategy.clone(),
            nav_rms_error_m: nav_rms,
            attitude_error: None,
            entropy: finite(scored.entropy),
            contrast: finite(scored.contrast),
            noise_floor_db: scored.noise_floor_db,
            image_grid: meta.grid,
            targets,
            files,
            autofocus: None,
            image_quality,
            doppler_centroid_hz: None,
        }],
        timings_s: [("quality".to_string(), quality_s)].into_iter().collect(),
    })
}

pub fn write_score_report(path: &Path, report: &ScoreReport) -> Result<(), StageError> {
    let doc = serde_json::to_value(report).map_err(|e| StageError::Runtime(e.to_string()))?;
    p::write_json_value(path, &doc)?;
    Ok(())
}
