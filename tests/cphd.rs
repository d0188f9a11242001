//! CPHD (issue 22): `simulate --format cphd` writes the phase history as a CPHD 1.0.1 whose
//! layout, sizes and PVPs follow the standard and the track it carries; `focus --cphd` reads
//! it back to the image of `raw.npy`; bad CPHDs stop `focus` with exit 2 naming the file and
//! the field. sarkit's own checks (cphdcheck, the signal against raw.npy, a numpy
//! backprojection) run in `scripts/sarkit-check` (README, "CPHD"), which needs Python and PyPI.

mod support {
    pub mod cli;
    pub mod hostile;
}
use sarmoco::output::cphd::{self, pvp, read::read_cphd};
use sarmoco::scene::C_MPS;
use std::path::{Path, PathBuf};
use support::cli::temp_dir;
use support::hostile::*;

fn read_csv_track(path: &Path) -> Vec<[f64; 4]> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

fn npy_c64(path: &Path) -> Vec<num_complex::Complex32> {
    sarmoco::output::npy::read_complex64(path).unwrap().1
}

/// The small paper scene (motion and sensors) simulated with `--format cphd` and `extra`.
fn paper_cphd(dir: &Path, name: &str, extra: &[&str]) -> PathBuf {
    let raw = dir.join(name);
    let mut args = vec!["simulate", "paper"];
    args.extend(SMALL_PAPER);
    args.extend(["--format", "cphd"]);
    args.extend(extra);
    args.extend(["--out", s(&raw), "--quiet"]);
    ok(dir, &args);
    raw
}

#[test]
fn the_file_has_the_standards_layout_and_the_pvps_of_the_true_track() {
    let dir = temp_dir("cphd-layout");
    let raw = paper_cphd(&dir, "raw", &[]);
    let path = raw.join("raw.cphd");
    let bytes = std::fs::read(&path).unwrap();
    // CPHD D&I §2.1: the type line, KEY := value lines, the section terminator.
    let end = bytes.windows(2).position(|w| w == b"\x0c\n").unwrap();
    let head = std::str::from_utf8(&bytes[..end]).unwrap();
    let mut lines = head.lines();
    assert_eq!(lines.next(), Some("CPHD/1.0.1"));
    let kvp: std::collections::BTreeMap<&str, u64> = lines
        .filter_map(|l| l.split_once(" := "))
        .filter_map(|(k, v)| v.parse().ok().map(|v| (k, v)))
        .collect();
    let (xml_at, xml_len) = (kvp["XML_BLOCK_BYTE_OFFSET"], kvp["XML_BLOCK_SIZE"]);
    let (pvp_at, pvp_len) = (kvp["PVP_BLOCK_BYTE_OFFSET"], kvp["PVP_BLOCK_SIZE"]);
    let (sig_at, sig_len) = (kvp["SIGNAL_BLOCK_BYTE_OFFSET"], kvp["SIGNAL_BLOCK_SIZE"]);
    for (k, v) in [("xml", xml_at), ("pvp", pvp_at), ("signal", sig_at)] {
        assert_eq!(v % cphd::ALIGN, 0, "{k} block at {v}, not 64-aligned");
    }
    assert!(xml_at > end as u64 && pvp_at >= xml_at + xml_len + 2 && sig_at >= pvp_at + pvp_len);
    let x = (xml_at + xml_len) as usize;
    assert_eq!(&bytes[x..x + 2], b"\x0c\n", "no terminator after the XML");
    assert_eq!(
        bytes.len() as u64,
        sig_at + sig_len,
        "the signal does not end the file"
    );

    let set = [SMALL_PAPER[1].to_string(), SMALL_PAPER[3].to_string()];
    let scene = sarmoco::scene::load("paper", &set).unwrap();
    let g = scene.data_grid();
    let fx = cphd::signal::FxGrid::of(&scene.radar, &g);
    let data = read_cphd(&path).unwrap();
    assert_eq!((data.num_vectors, data.num_samples), (g.n_az, fx.n_samples));
    assert_eq!(pvp_len, (g.n_az * pvp::NUM_BYTES_PVP) as u64);
    assert_eq!(sig_len, (g.n_az * fx.n_samples * 8) as u64);
    // The kept band: every bin within ±B/2, so NumSamples · SCSS is B to one bin.
    let band = fx.n_samples as f64 * fx.df_hz;
    assert!(
        (band - scene.radar.bandwidth_hz).abs() <= fx.df_hz,
        "{} samples x {} Hz = {band} Hz for B = {}",
        fx.n_samples,
        fx.df_hz,
        scene.radar.bandwidth_hz
    );
    assert_eq!(data.track_name.as_deref(), Some("truth"));

    // The PVPs are truth.csv in the scene's frame, and the SRP's delay is theirs.
    let truth = read_csv_track(&raw.join("truth.csv"));
    let mut worst_pos: f64 = 0.0;
    let mut worst_toa: f64 = 0.0;
    for (v, t) in data.vectors.iter().zip(&truth) {
        assert_eq!(v.tx_time_s, t[0]);
        assert_eq!(v.tx_pos, v.rcv_pos, "stop-and-go: RcvPos = TxPos");
        let local = scene.geo.to_local(&v.tx_pos);
        worst_pos = (0..3)
            .map(|i| (local[i] - t[i + 1]).abs())
            .fold(worst_pos, f64::max);
        let toa = 2.0 * (v.tx_pos - v.srp_pos).norm() / C_MPS;
        worst_toa = worst_toa.max((v.toa_srp_s() - toa).abs());
    }
    // ECEF and back in f64: ~1e-9 m at 6.4e6 m.
    assert!(worst_pos < 1e-6, "TxPos off truth.csv by {worst_pos} m");
    assert!(worst_toa < 1e-15, "SRP delay off by {worst_toa} s");
    // The motion moves the SRP's delay: TOA1/TOA2 are not fixed, as the XML must say.
    let xml = std::str::from_utf8(&bytes[xml_at as usize..x]).unwrap();
    assert!(
        xml.contains("<TOAFixed>false</TOAFixed>"),
        "TOAFixed with motion"
    );
    assert!(xml.contains("<DomainType>FX</DomainType>") && xml.contains("<SGN>-1</SGN>"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn focus_reads_the_cphd_to_the_image_of_raw_npy_along_the_navigation_it_carries() {
    let dir = temp_dir("cphd-focus");
    let raw = paper_cphd(&dir, "raw", &["--estimate", "imu+geostar"]);
    let (a, b) = (dir.join("from-cphd"), dir.join("from-npy"));
    let cphd = raw.join("raw.cphd");
    ok(
        &dir,
        &[
            "focus",
            s(&raw),
            "--cphd",
            s(&cphd),
            "--out",
            s(&a),
            "--quiet",
        ],
    );
    ok(
        &dir,
        &[
            "focus",
            s(&raw),
            "--estimate",
            "imu+geostar",
            "--out",
            s(&b),
            "--quiet",
        ],
    );
    // The PVPs are the estimate that focus --estimate believes (its track.csv).
    let (ta, tb) = (
        read_csv_track(&a.join("track.csv")),
        read_csv_track(&b.join("track.csv")),
    );
    let worst = ta
        .iter()
        .zip(&tb)
        .flat_map(|(p, q)| (1..4).map(move |i| (p[i] - q[i]).abs()))
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-6,
        "the CPHD's track is {worst} m from imu+geostar's"
    );
    let truth = read_csv_track(&raw.join("truth.csv"));
    let off = tb
        .iter()
        .zip(&truth)
        .map(|(p, q)| (p[2] - q[2]).abs())
        .fold(0.0, f64::max);
    assert!(
        off > 0.01,
        "the estimate is the truth ({off} m): the test would not see a swap"
    );
    // Two float32 roundings per sample (the CPHD, the inverse transform), adding
    // incoherently in the focus: a few 2^-24 of the image's peak.
    let (ia, ib) = (npy_c64(&a.join("slc.npy")), npy_c64(&b.join("slc.npy")));
    let peak = ib.iter().map(|z| z.norm()).fold(0.0f32, f32::max) as f64;
    let diff = ia
        .iter()
        .zip(&ib)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0f32, f32::max) as f64;
    let bound = 4.0 * 2f64.powi(-24) * peak;
    assert!(
        diff <= bound,
        "SLC from the CPHD vs raw.npy: max |diff| {diff:e}, bound {bound:e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Replaces `from` by `to` (same length, so the header's sizes stay right).
fn replace_all(bytes: &mut [u8], from: &str, to: &str) {
    assert_eq!(from.len(), to.len());
    let f = from.as_bytes();
    let mut hits = 0;
    for i in 0..bytes.len().saturating_sub(f.len()) {
        if &bytes[i..i + f.len()] == f {
            bytes[i..i + f.len()].copy_from_slice(to.as_bytes());
            hits += 1;
        }
    }
    assert!(hits > 0, "{from} not in the file");
}

#[test]
fn bad_cphds_are_refused_naming_the_file_and_the_field() {
    let dir = temp_dir("cphd-bad");
    let raw = dir.join("raw");
    ok(
        &dir,
        &[
            "simulate",
            "ideal",
            "--format",
            "cphd",
            "--out",
            s(&raw),
            "--quiet",
        ],
    );
    let good = std::fs::read(raw.join("raw.cphd")).unwrap();
    type Edit = Box<dyn Fn(&mut Vec<u8>)>;
    let cases: Vec<(&str, Edit, &[&str])> = vec![
        (
            "truncated",
            Box::new(|b| b.truncate(b.len() - 1000)),
            &["cut.cphd", "SIGNAL_BLOCK_SIZE", "truncated"],
        ),
        (
            "header-only",
            Box::new(|b| b.truncate(150)),
            &["cut.cphd", "header"],
        ),
        (
            "no-txpos",
            Box::new(|b| {
                replace_all(b, "<TxPos>", "<TxPoz>");
                replace_all(b, "</TxPos>", "</TxPoz>");
            }),
            &["cut.cphd", "PVP/TxPos", "missing"],
        ),
        (
            "real-samples",
            Box::new(|b| replace_all(b, ">CF8<", "> F8<")),
            &["cut.cphd", "Data/SignalArrayFormat", "F8", "CF8"],
        ),
        (
            "integer-samples",
            Box::new(|b| replace_all(b, ">CF8<", ">CI4<")),
            &["cut.cphd", "Data/SignalArrayFormat", "CI4"],
        ),
        (
            "toa-domain",
            Box::new(|b| replace_all(b, "<DomainType>FX<", "<DomainType>TO<")),
            &["cut.cphd", "Global/DomainType"],
        ),
    ];
    for (name, edit, needles) in cases {
        let mut bytes = good.clone();
        edit(&mut bytes);
        let cut = raw.join("cut.cphd");
        std::fs::write(&cut, &bytes).unwrap();
        let out = dir.join(name);
        refused(
            &dir,
            &[
                "focus",
                s(&raw),
                "--cphd",
                s(&cut),
                "--out",
                s(&out),
                "--quiet",
            ],
            needles,
        );
        assert!(
            !out.join("slc.npy").exists(),
            "{name}: an image was written"
        );
    }
    // A CPHD of a longer flight, and the PVP-track flags without a CPHD.
    let other = dir.join("longer");
    let longer = [
        "simulate",
        "ideal",
        "--set",
        "platform.duration_s=9",
        "--format",
        "cphd",
        "--out",
        s(&other),
        "--quiet",
    ];
    ok(&dir, &longer);
    let theirs = other.join("raw.cphd");
    refused(
        &dir,
        &[
            "focus",
            s(&raw),
            "--cphd",
            s(&theirs),
            "--out",
            s(&dir.join("o")),
            "--quiet",
        ],
        &["raw.cphd", "Data/Channel", "not of this scene"],
    );
    refused(
        &dir,
        &[
            "simulate",
            "ideal",
            "--estimate",
            "imu",
            "--out",
            s(&dir.join("e")),
            "--quiet",
        ],
        &["--estimate", "--format cphd"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A CPHD of eight pulses of the ideal scene's grid, written through the library.
fn tiny_cphd(path: &Path) {
    let scene = sarmoco::scene::load("ideal", &[]).unwrap();
    let mut grid = scene.data_grid();
    grid.n_az = 8;
    let data = (0..grid.n_az * grid.n_rg)
        .map(|i| num_complex::Complex32::new((i % 7) as f32, (i % 5) as f32))
        .collect();
    let raw = sarmoco::echo::RawEcho { grid, data };
    let t_s: Vec<f64> = (0..8).map(|k| k as f64 / grid.prf_hz).collect();
    let v = scene.platform.speed_mps;
    let h = scene.platform.altitude_m;
    let track = sarmoco::trajectory::Track {
        position_m: t_s.iter().map(|t| [v * t, 0.0, h]).collect(),
        t_s,
    };
    cphd::write_cphd(path, &scene, &raw, &track, "truth").unwrap();
}

#[test]
fn mutated_cphds_are_refused_or_read_never_a_panic() {
    use rand::{Rng, SeedableRng};
    let dir = temp_dir("cphd-mutated");
    let good = dir.join("good.cphd");
    tiny_cphd(&good);
    let bytes = std::fs::read(&good).unwrap();
    let data = read_cphd(&good).expect("the unmutated file reads");
    assert_eq!((data.num_vectors, data.vectors.len()), (8, 8));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
    let path = dir.join("m.cphd");
    let mut refused = 0;
    let rounds = 400;
    for _ in 0..rounds {
        let mut b = bytes.clone();
        match rng.random_range(0..3) {
            0 => b.truncate(rng.random_range(0..b.len())),
            // The header and the XML, where the sizes, offsets and formats are.
            1 => {
                let reach = 12_000.min(b.len());
                for _ in 0..rng.random_range(1..6) {
                    let i = rng.random_range(0..reach);
                    b[i] = rng.random();
                }
            }
            _ => {
                let i = rng.random_range(0..320.min(b.len()));
                b[i] = b"0123456789"[rng.random_range(0..10)];
            }
        }
        std::fs::write(&path, &b).unwrap();
        if read_cphd(&path).is_err() {
            refused += 1;
        }
    }
    // Most mutations break something the reader checks; none may panic (this test would).
    assert!(
        refused > rounds / 4,
        "only {refused} of {rounds} mutated files refused"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
