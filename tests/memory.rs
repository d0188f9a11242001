//! The run's size (issue 7, issue 15): a run above the memory limit is refused with one line
//! before it computes or writes anything, and the estimate that decides it follows the peak
//! resident size of the same run, measured here.

use sarmoco::scene;

mod support {
    pub mod cli;
}
use support::cli::{input_error, sarmoco_in, temp_dir};

#[test]
fn memory_above_max_memory_gb_exits_2_before_computing() {
    // Refused before anything is computed or written: `run` checks the memory before it
    // creates `--out`, so the directory must not exist afterwards (no clock involved).
    let dir = temp_dir("memory");
    let out = dir.join("out");
    let o = sarmoco_in(
        &dir,
        &[
            "run",
            "paper",
            "--max-memory-gb",
            "0.5",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let line = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(2), "stderr {line}");
    assert_eq!(line.lines().count(), 1, "not one line: {line}");
    // The figure is the library's estimate, not a number copied here.
    let paper = scene::load("paper", &[]).unwrap();
    let needs = format!(
        "needs about {:.2} GB",
        scene::memory::estimate_run(&paper, &paper.strategies).peak_bytes / 1e9
    );
    for n in [
        "memory",
        needs.as_str(),
        "GB",
        "platform.duration_s",
        "radar.sample_rate_hz",
        "--max-memory-gb",
    ] {
        assert!(line.contains(n), "the message does not name {n:?}: {line}");
    }
    assert!(
        !out.exists(),
        "--out was created, so the run got past its memory check: {line}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn memory_above_half_the_available_memory_exits_2() {
    input_error(
        "memory-default",
        &["run", "paper", "--set", "platform.duration_s=100000"],
        &["memory", "half the available memory", "platform.duration_s"],
    );
}

#[test]
fn max_memory_gb_must_be_positive() {
    for v in ["0", "-1", "nan"] {
        input_error(
            &format!("maxmem{v}"),
            &["run", "ideal", &format!("--max-memory-gb={v}")],
            &["--max-memory-gb"],
        );
    }
}

/// Runs `sarmoco ARGS --out <tmp>` to completion and returns its peak resident set size in
/// bytes: `ru_maxrss` (kB on Linux) of the rusage that `wait4` returns for this one child,
/// so the other tests' children, running in parallel in this process, do not enter it (as
/// they would `getrusage(RUSAGE_CHILDREN)`'s maximum).
#[cfg(target_os = "linux")]
fn peak_rss_bytes(name: &str, args: &[&str]) -> f64 {
    use std::io::Read;
    use std::process::{Command, Stdio};
    let dir = temp_dir(name);
    #[expect(
        clippy::zombie_processes,
        reason = "reaped by `wait4` below, which also returns its rusage"
    )]
    let mut child = Command::new(env!("CARGO_BIN_EXE_sarmoco"))
        .args(args)
        .arg("--out")
        .arg(dir.join("out"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let mut stderr = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut text = String::new();
        let _ = stderr.read_to_string(&mut text);
        text
    });
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: all-zero bytes are a valid `rusage` (integers and `timeval`s).
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    loop {
        // SAFETY: `pid` is this process's unreaped child (`child` is never waited on), and
        // both pointers are to live locals of the right types.
        let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
        if r == pid {
            break;
        }
        let e = std::io::Error::last_os_error();
        assert_eq!(e.kind(), std::io::ErrorKind::Interrupted, "wait4: {e}");
    }
    let err = reader.join().unwrap();
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "sarmoco {args:?} failed (wait status {status}): {err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
    usage.ru_maxrss as f64 * 1024.0
}

/// `scene::memory::estimate_run` against the peak resident size of the same run, measured
/// now, on two scenes whose sizes differ in shape: `paper` with its default strategies (an
/// 18 000 × 1 440 strip, 207 MB, where the strategies' images and chips matter) and `bench`
/// with `truth` alone (4 096 × 4 096, 134 MB, one strategy: strip-sized buffers dominate).
///
/// The measured peak is reproducible to 0.1 % from run to run on one machine; across
/// machines it moves by a few per cent with the thread count (per-thread blocks and chips:
/// the paper run peaked 3 % lower on one thread). Hence the bounds, `estimate / measured`:
/// - `paper` and `bench`: 1 ± 0.05 (measured: see the test's output). The formula counts the
///   two strips the focuser keeps (the shared spectra and its workspace, through scoring)
///   and the buffers of the chip being scored (`scene::memory`).
#[cfg(target_os = "linux")]
#[test]
fn the_memory_estimate_follows_the_peak_rss_measured_now() {
    for (scene_name, strategies, low, high) in [
        ("paper", None, 0.95, 1.05),
        ("bench", Some("truth"), 0.95, 1.05),
        // Each autofocus method's slow-time image (issue 25: +md and +me were not counted).
        ("paper", Some("truth+md"), 0.95, 1.05),
        ("paper", Some("truth+me"), 0.95, 1.05),
    ] {
        let s = scene::load(scene_name, &[]).unwrap();
        let list: Vec<String> = match strategies {
            Some(l) => l.split(',').map(str::to_string).collect(),
            None => s.strategies.clone(),
        };
        let m = scene::memory::estimate_run(&s, &list);
        // The estimate's grid is the one the pipeline allocates.
        let grid = s.data_grid();
        assert_eq!(
            (m.n_az, m.n_rg),
            (grid.n_az as f64, grid.n_rg as f64),
            "{scene_name}: the estimate's raw grid is not the scene's"
        );
        let mut args = vec!["run", scene_name, "--no-images", "--quiet"];
        if let Some(l) = strategies {
            args.extend(["--strategies", l]);
        }
        let measured = peak_rss_bytes(&format!("rss-{scene_name}"), &args);
        let ratio = m.peak_bytes / measured;
        println!(
            "{scene_name} ({} strategies: {}, raw strip {:.0} × {:.0} = {:.1} MB): memory estimate \
             {:.1} MB, measured peak RSS {:.1} MB ({:.0} kB); estimate / measured = {ratio:.3} \
             (bounds {low} to {high})",
            list.len(),
            list.join(","),
            m.n_az,
            m.n_rg,
            m.raw_bytes / 1e6,
            m.peak_bytes / 1e6,
            measured / 1e6,
            measured / 1024.0
        );
        assert!(
            (low..=high).contains(&ratio),
            "{scene_name}: memory estimate {:.1} MB against the measured peak RSS {:.1} MB: \
             ratio {ratio:.3}, expected {low} to {high}",
            m.peak_bytes / 1e6,
            measured / 1e6
        );
    }
}

/// `focus` checks its memory from raw.json before it reads a sample (issue 25: it had no
/// check): with raw.npy removed, the refusal must still be the memory one, and `--out` must
/// not exist. Without the limit the same directory then fails on the missing raw.npy.
#[test]
fn focus_above_max_memory_gb_exits_2_before_reading_samples() {
    let dir = temp_dir("memory-focus");
    let raw = dir.join("raw");
    let o = sarmoco_in(
        &dir,
        &[
            "simulate",
            "ideal",
            "--out",
            raw.to_str().unwrap(),
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_file(raw.join("raw.npy")).unwrap();
    let out = dir.join("img");
    let focus = |extra: &[&str]| {
        let mut args = vec![
            "focus",
            raw.to_str().unwrap(),
            "--estimate",
            "truth",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend(extra);
        sarmoco_in(&dir, &args)
    };
    let o = focus(&["--max-memory-gb", "0.001"]);
    let line = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(2), "stderr {line}");
    assert_eq!(line.lines().count(), 1, "not one line: {line}");
    for n in ["memory", "needs about", "--max-memory-gb 0.001"] {
        assert!(line.contains(n), "the message does not name {n:?}: {line}");
    }
    assert!(
        !out.exists(),
        "--out was created before the memory check: {line}"
    );
    let o = focus(&[]);
    let line = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(o.status.code(), Some(2), "stderr {line}");
    assert!(line.contains("raw.npy"), "not the missing raw.npy: {line}");
    let _ = std::fs::remove_dir_all(&dir);
}
