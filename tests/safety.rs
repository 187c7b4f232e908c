//! Issue 9, "never lose a file, never hang, never run away": one test per failure the issue
//! lists (the command, its exit status, its message, and the files before and after), and a
//! property test over random combinations of output paths.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{root, stderr, BIN};

use std::collections::BTreeMap;
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use proptest::prelude::*;

fn paper_scenario() -> PathBuf {
    root().join("assets/scenarios/paper_no_damper.toml")
}

/// hydropos with `args`, in `dir`, without a display and without RERUN in the environment.
fn cmd(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.args(args)
        .current_dir(dir)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .env_remove("RERUN")
        .stdin(Stdio::null());
    c
}

fn run_in(dir: &Path, args: &[&str]) -> Output {
    cmd(dir, args).output().expect("run hydropos")
}

/// Exit 1, no panic, a message with every needle.
fn refused(o: &Output, needles: &[&str]) {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(1), "exit {:?}: {err}", o.status);
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "message lacks {n:?}: {err}");
    }
}

/// Everything under `dir`: files by content, links by target, folders by name.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, String> {
    let mut m = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(dir).unwrap().to_path_buf();
            let meta = std::fs::symlink_metadata(&p).unwrap();
            let v = if meta.file_type().is_symlink() {
                format!("link -> {}", std::fs::read_link(&p).unwrap().display())
            } else if meta.is_dir() {
                stack.push(p.clone());
                "folder".to_string()
            } else {
                format!("file {:?}", std::fs::read(&p).unwrap())
            };
            m.insert(rel, v);
        }
    }
    m
}

/// A folder with a copy of the paper's scenario (`s.toml`, 0.002 s long so runs are quick)
/// and of its parameters (`p.toml`).
fn workspace() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(paper_scenario())
        .unwrap()
        .replace("duration = 0.3", "duration = 0.002");
    std::fs::write(d.path().join("s.toml"), text).unwrap();
    std::fs::copy(
        root().join("assets/params/paper.toml"),
        d.path().join("p.toml"),
    )
    .unwrap();
    d
}

/// A port on which nothing listens.
fn closed_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

// ---- data loss --------------------------------------------------------------------------

#[test]
fn an_input_is_never_an_output() {
    for args in [
        &["simulate", "--scenario", "s.toml", "--csv", "s.toml"][..],
        &["simulate", "--scenario", "s.toml", "--record", "s.toml"],
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--params",
            "p.toml",
            "--csv",
            "p.toml",
        ],
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--csv",
            "./sub/../s.toml",
        ],
        &[
            "render",
            "--scenario",
            "s.toml",
            "--at",
            "0.001",
            "--out",
            "s.toml",
        ],
        &["report", "--params", "p.toml", "--plot", "p.toml"],
    ] {
        let d = workspace();
        std::fs::create_dir(d.path().join("sub")).unwrap();
        let before = snapshot(d.path());
        let o = run_in(d.path(), args);
        refused(&o, &["is the --", "never writes over one of its inputs"]);
        assert_eq!(snapshot(d.path()), before, "{args:?} changed the files");
    }
}

#[test]
fn an_input_behind_a_link_or_a_second_name_is_found() {
    let d = workspace();
    std::os::unix::fs::symlink("s.toml", d.path().join("out.csv")).unwrap();
    std::fs::hard_link(d.path().join("s.toml"), d.path().join("hard.csv")).unwrap();
    let before = snapshot(d.path());
    for out in ["out.csv", "hard.csv"] {
        let o = run_in(
            d.path(),
            &["simulate", "--scenario", "s.toml", "--csv", out],
        );
        refused(&o, &["is the --scenario file"]);
    }
    assert_eq!(snapshot(d.path()), before);
}

#[test]
fn two_outputs_never_share_a_file() {
    let d = workspace();
    let before = snapshot(d.path());
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--csv",
            "x",
            "--record",
            "x",
        ],
    );
    refused(&o, &["--record `x` and --csv `x` are the same file"]);
    assert_eq!(snapshot(d.path()), before, "no `x` was made");
}

#[test]
fn a_refused_viewer_leaves_existing_files_as_they_were() {
    let d = workspace();
    std::fs::write(d.path().join("old.rrd"), b"d\n").unwrap();
    std::fs::write(d.path().join("old.csv"), b"t,z\n0,1\n").unwrap();
    let before = snapshot(d.path());
    let addr = format!("127.0.0.1:{}", closed_port());
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--record",
            "old.rrd",
            "--csv",
            "old.csv",
            "--connect",
            &addr,
        ],
    );
    refused(&o, &["no Rerun viewer is listening at"]);
    assert_eq!(snapshot(d.path()), before);
    // the same with new names: nothing is left behind
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--record",
            "new.rrd",
            "--csv",
            "new.csv",
            "--connect",
            &addr,
        ],
    );
    refused(&o, &["no Rerun viewer is listening at"]);
    assert_eq!(snapshot(d.path()), before);
}

#[test]
fn a_missing_recordings_folder_leaves_the_csv_as_it_was() {
    let d = workspace();
    std::fs::write(d.path().join("old.csv"), b"t,z\n0,1\n").unwrap();
    // `recordings` is a file, so the default recording's folder cannot be made
    std::fs::write(d.path().join("recordings"), b"not a folder").unwrap();
    let before = snapshot(d.path());
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--csv",
            "old.csv",
            "--record",
        ],
    );
    refused(&o, &["recordings"]);
    assert_eq!(snapshot(d.path()), before);
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--csv",
            "old.csv",
            "--record",
            "no/such/run.rrd",
        ],
    );
    refused(&o, &["the folder `no/such` does not exist"]);
    assert_eq!(snapshot(d.path()), before);
}

#[test]
fn an_existing_csv_is_replaced_only_by_a_complete_run() {
    let d = workspace();
    std::fs::write(d.path().join("old.csv"), b"precious\n").unwrap();
    // A run that fails part way (the valve switch needs steps below 2e-5 s at any rtol up to
    // the default 1e-5) keeps the old file and puts its partial rows beside it.
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--csv",
            "old.csv",
            "--h-min",
            "2e-5",
        ],
    );
    refused(
        &o,
        &[
            "step size",
            "`old.csv` was left as it was",
            "old.csv.incomplete",
        ],
    );
    assert_eq!(
        std::fs::read(d.path().join("old.csv")).unwrap(),
        b"precious\n"
    );
    let part = std::fs::read_to_string(d.path().join("old.csv.incomplete")).unwrap();
    assert!(part.starts_with("t,z,") && part.ends_with('\n'), "{part}");
    // A complete run replaces it.
    let o = run_in(
        d.path(),
        &["simulate", "--scenario", "s.toml", "--csv", "old.csv"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.path().join("old.csv")).unwrap();
    assert_eq!(text.lines().count(), 1 + 21, "0 .. 2 ms every 0.1 ms");
    let names: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".part"))
        .collect();
    assert!(names.is_empty(), "temporary files left: {names:?}");
}

#[test]
fn a_dangling_link_at_the_default_recording_name_is_never_followed() {
    let d = workspace();
    let rec = d.path().join("recordings");
    std::fs::create_dir(&rec).unwrap();
    let victims = d.path().join("victims");
    std::fs::create_dir(&victims).unwrap();
    // Links at the stamped names of the next few seconds.
    let now = std::time::SystemTime::now();
    for k in 0..6 {
        let stamp = hydropos::outputs::utc_stamp(now + Duration::from_secs(k));
        std::os::unix::fs::symlink(
            victims.join(format!("v{k}")),
            rec.join(format!("s-{stamp}.rrd")),
        )
        .unwrap();
    }
    let o = run_in(d.path(), &["simulate", "--scenario", "s.toml", "--record"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_dir(&victims).unwrap().count(),
        0,
        "a link was followed"
    );
    let made: Vec<PathBuf> = std::fs::read_dir(&rec)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            !std::fs::symlink_metadata(p)
                .unwrap()
                .file_type()
                .is_symlink()
        })
        .collect();
    assert_eq!(made.len(), 1, "{made:?}");
    assert!(made[0].to_string_lossy().ends_with("-2.rrd"), "{made:?}");
    // and an explicit path that is a dangling link is refused
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--csv",
            &format!(
                "recordings/s-{}.rrd",
                hydropos::outputs::utc_stamp(now + Duration::from_secs(5))
            ),
        ],
    );
    refused(&o, &["symbolic link", "does not follow"]);
    assert_eq!(std::fs::read_dir(&victims).unwrap().count(), 0);
}

// ---- unbounded work ---------------------------------------------------------------------

#[test]
fn durations_sampling_tolerances_and_frame_counts_have_limits() {
    let d = workspace();
    let before = snapshot(d.path());
    let s = ["simulate", "--scenario", "s.toml"];
    let with = |extra: &[&str]| {
        let mut a = s.to_vec();
        a.extend_from_slice(extra);
        run_in(d.path(), &a)
    };
    refused(
        &with(&["--duration", "1e9"]),
        &["--duration: 1e9 s is not allowed", "[1e-5, 1e5] s"],
    );
    refused(
        &with(&["--duration", "1e-300"]),
        &["--duration", "is not allowed", "[1e-5, 1e5] s"],
    );
    refused(
        &with(&["--duration", "-1"]),
        &["--duration: -1 s is not allowed"],
    );
    refused(
        &with(&["--sample-dt", "1e-12", "--csv", "big.csv"]),
        &[
            "--sample-dt 1e-12 s is not allowed",
            "[1e-6, 1] s",
            "because",
        ],
    );
    for r in ["1e-20", "1", "1e300", "-1"] {
        refused(
            &with(&["--rtol", r]),
            &["--rtol", "is not allowed", "[1e-10, 1e-4]", "because"],
        );
        // the same limits on every command that runs the model
        for cmd in [
            &["sweep", "--scenario", "s.toml", "--vary", "F_c=50,100"][..],
            &[
                "fit",
                "--scenario",
                "s.toml",
                "--measured",
                "m.csv",
                "--free",
                "F_c",
            ][..],
        ] {
            let mut a = cmd.to_vec();
            a.extend_from_slice(&["--rtol", r]);
            refused(&run_in(d.path(), &a), &["--rtol", "[1e-10, 1e-4]"]);
        }
    }
    refused(
        &with(&["--duration", "600", "--csv", "big.csv"]),
        &["6.000e6 samples", "--max-rows N"],
    );
    let r = ["render", "--scenario", "s.toml", "--out", "frames"];
    let render = |extra: &[&str]| {
        let mut a = r.to_vec();
        a.extend_from_slice(extra);
        run_in(d.path(), &a)
    };
    refused(
        &render(&["--time-scale", "1e-9"]),
        &["--time-scale 1e-9 is not allowed", "[1e-4, 100]", "because"],
    );
    refused(
        &render(&["--time-scale", "1e-4", "--fps", "1000"]),
        &["20001 frames", "--max-frames N"],
    );
    assert_eq!(snapshot(d.path()), before, "a refused run made files");
}

/// A target far outside any cylinder passes "finite" but made the run print "z inf": it is
/// refused by the parameter rules, naming the `--set` argument and the allowed range.
#[test]
fn a_target_outside_any_stroke_is_refused() {
    let d = workspace();
    for v in ["1e308", "-2", "5"] {
        let o = run_in(
            d.path(),
            &[
                "simulate",
                "--scenario",
                "s.toml",
                "--set",
                &format!("positions.3={v}"),
            ],
        );
        refused(&o, &["--set positions.3=", "must lie within [-1, 1] m"]);
        assert!(!stderr(&o).contains("inf"), "{}", stderr(&o));
    }
}

#[test]
fn a_scenario_duration_has_the_same_limits() {
    let d = workspace();
    let text = std::fs::read_to_string(d.path().join("s.toml"))
        .unwrap()
        .replace("duration = 0.002", "duration = 1e9");
    std::fs::write(d.path().join("long.toml"), text).unwrap();
    let o = run_in(d.path(), &["simulate", "--scenario", "long.toml"]);
    refused(
        &o,
        &[
            "long.toml, line",
            "`duration` = 1e9 s is not allowed",
            "[1e-5, 1e5] s",
        ],
    );
}

// ---- hangs ------------------------------------------------------------------------------

/// A listener that accepts connections and never says a word.
fn silent_listener() -> (u16, std::thread::JoinHandle<()>) {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = l.local_addr().unwrap().port();
    let h = std::thread::spawn(move || {
        let mut held = Vec::new();
        l.set_nonblocking(true).unwrap();
        let t = Instant::now();
        while t.elapsed() < Duration::from_secs(20) {
            if let Ok((c, _)) = l.accept() {
                held.push(c);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    });
    (port, h)
}

#[test]
fn connect_to_a_silent_listener_returns_within_the_handshake_limit() {
    let d = workspace();
    std::fs::write(d.path().join("old.rrd"), b"d\n").unwrap();
    let before = snapshot(d.path());
    let (port, _keep) = silent_listener();
    let t = Instant::now();
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--connect",
            &format!("127.0.0.1:{port}"),
            "--record",
            "old.rrd",
        ],
    );
    let took = t.elapsed();
    refused(&o, &["did not answer as a Rerun viewer within 3 s"]);
    assert!(took < Duration::from_secs(6), "took {took:?}");
    assert_eq!(snapshot(d.path()), before);
}

#[test]
fn ctrl_c_while_waiting_for_a_silent_viewer_exits_within_a_second() {
    let d = workspace();
    let (port, _keep) = silent_listener();
    let mut child = cmd(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--connect",
            &format!("127.0.0.1:{port}"),
            "--record",
            "r.rrd",
        ],
    )
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    std::thread::sleep(Duration::from_millis(800));
    let t = Instant::now();
    Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        assert!(
            t.elapsed() < Duration::from_secs(1),
            "still running 1 s after Ctrl-C"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(!d.path().join("r.rrd").exists());
}

/// A 60 s copy of the workspace's scenario (`long.toml`), and hydropos `args` in `d` started
/// on it, its stderr piped.
fn spawn_long(d: &Path, args: &[&str]) -> std::process::Child {
    let text = std::fs::read_to_string(d.join("s.toml"))
        .unwrap()
        .replace("duration = 0.002", "duration = 60");
    std::fs::write(d.join("long.toml"), text).unwrap();
    let mut all = vec!["simulate", "--scenario", "long.toml"];
    all.extend_from_slice(args);
    cmd(d, &all)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn sigterm_closes_the_outputs_and_says_what_they_hold() {
    let d = workspace();
    let mut child = spawn_long(d.path(), &["--record", "r.rrd", "--csv", "r.csv"]);
    std::thread::sleep(Duration::from_millis(1500));
    let t = Instant::now();
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let out = loop {
        if child.try_wait().unwrap().is_some() {
            break child.wait_with_output().unwrap();
        }
        assert!(
            t.elapsed() < Duration::from_secs(1),
            "still running 1 s after SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(10));
    };
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(
        err.contains("`r.csv` holds") && err.contains("of 60 s"),
        "{err}"
    );
    let rb = hydropos::record::readback::read_rrd(&d.path().join("r.rrd")).unwrap();
    assert!(
        !rb.series("signals/z").is_empty(),
        "the recording holds the run so far"
    );
    let csv = std::fs::read_to_string(d.path().join("r.csv")).unwrap();
    assert!(csv.ends_with('\n'), "whole rows only");
}

#[test]
fn spawn_without_a_display_says_so_and_starts_nothing() {
    let d = workspace();
    // a `rerun` on PATH that would leave a mark if it were started
    let bin = d.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let fake = bin.join("rerun");
    std::fs::write(
        &fake,
        format!("#!/bin/sh\ntouch {}/started\n", d.path().display()),
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    let o = cmd(d.path(), &["simulate", "--scenario", "s.toml", "--spawn"])
        .env("PATH", &bin)
        .output()
        .unwrap();
    refused(&o, &["no display", "--record FILE"]);
    assert!(!stderr(&o).contains("streamed to the viewer"));
    assert!(!d.path().join("started").exists());
}

// ---- honest exit status -----------------------------------------------------------------

#[test]
fn a_full_disk_fails_the_run_and_says_what_was_kept() {
    let d = workspace();
    let o = run_in(
        d.path(),
        &["simulate", "--scenario", "s.toml", "--csv", "/dev/full"],
    );
    refused(&o, &["writing `/dev/full` failed: No space left on device"]);
    assert!(!stderr(&o).contains("os error"), "{}", stderr(&o));
    let o = run_in(d.path(), &["report", "--plot", "/dev/full"]);
    refused(&o, &["No space left on device"]);
    assert!(!stderr(&o).contains("ImageError"), "{}", stderr(&o));
}

#[test]
fn a_file_size_limit_mid_run_leaves_whole_rows_and_a_non_zero_exit() {
    // `ulimit -f` makes the kernel refuse writes past 200 kB (EFBIG, as a full disk refuses
    // them with ENOSPC): the CSV must end in a whole row, and the run must say so.
    let d = workspace();
    let sc = paper_scenario();
    let script = format!(
        "ulimit -f 400; trap '' XFSZ; exec {BIN} simulate --scenario {} --csv big.csv",
        sc.display()
    );
    let o = Command::new("sh")
        .args(["-c", &script])
        .current_dir(d.path())
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("File too large"), "{err}");
    assert!(
        err.contains("the CSV is incomplete: `big.csv` holds") && err.contains("of 0.3 s"),
        "{err}"
    );
    let text = std::fs::read_to_string(d.path().join("big.csv")).unwrap();
    assert!(text.ends_with('\n'), "a partial last row");
    for l in text.lines().skip(1) {
        assert_eq!(l.split(',').count(), 12, "{l}");
    }
    let rows = text.lines().count() - 1;
    assert!(err.contains(&format!("{rows} rows")), "{err}");
}

#[test]
fn rerun_off_in_the_environment_is_refused_before_the_run() {
    let d = workspace();
    let before = snapshot(d.path());
    let o = cmd(
        d.path(),
        &["simulate", "--scenario", "s.toml", "--record", "r.rrd"],
    )
    .env("RERUN", "off")
    .output()
    .unwrap();
    refused(&o, &["RERUN=off", "unset it"]);
    assert_eq!(snapshot(d.path()), before);
}

// ---- messages ---------------------------------------------------------------------------

#[test]
fn set_errors_blame_the_set_argument() {
    let d = workspace();
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--set",
            "throttle_law=cubic",
        ],
    );
    refused(&o, &["--set throttle_law=cubic", "cubic", "sqrt"]);
    assert!(!stderr(&o).contains("paper.toml"), "{}", stderr(&o));
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--set",
            "positions.2=0.05",
        ],
    );
    refused(&o, &["--set positions.2=0.05", "ordered"]);
    assert!(!stderr(&o).contains("paper.toml"), "{}", stderr(&o));
}

#[test]
fn a_type_error_in_a_parameter_file_names_its_line() {
    let d = workspace();
    let text = std::fs::read_to_string(d.path().join("p.toml")).unwrap();
    let line = text.lines().position(|l| l.starts_with("F_c =")).unwrap() + 1;
    std::fs::write(
        d.path().join("p.toml"),
        text.replace("F_c = 100.0", "F_c = \"heavy\""),
    )
    .unwrap();
    let o = run_in(
        d.path(),
        &["simulate", "--scenario", "s.toml", "--params", "p.toml"],
    );
    refused(&o, &[&format!("p.toml, line {line}"), "invalid type"]);
}

#[test]
fn control_characters_never_reach_the_terminal() {
    let d = workspace();
    let text = std::fs::read_to_string(d.path().join("s.toml"))
        .unwrap()
        .replacen("name = \"", "name = \"\\u001b[2J\\u0007", 1);
    std::fs::write(d.path().join("s.toml"), text).unwrap();
    let o = run_in(d.path(), &["simulate", "--scenario", "s.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!o.stdout.contains(&0x1b) && !o.stdout.contains(&0x07));
    assert!(String::from_utf8_lossy(&o.stdout).contains("\\u{1b}[2J"));
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--set",
            "F_c=\u{1b}]0;pwned\u{7}",
        ],
    );
    refused(&o, &["--set F_c=\\u{1b}]0;pwned\\u{7}"]);
    assert!(!o.stderr.contains(&0x1b) && !o.stderr.contains(&0x07));
}

/// A bidirectional override in a scenario's name is printed as an escape (it would print
/// the rest of the line reversed), and a caption holding one is refused; a caption's limit is
/// in characters as read ("é" written as e + a combining accent is one).
#[test]
fn bidi_controls_are_escaped_and_captions_are_counted_in_characters() {
    let d = workspace();
    let text = std::fs::read_to_string(d.path().join("s.toml")).unwrap();
    let named = text.replacen("name = \"", "name = \"\\u202Eevil ", 1);
    std::fs::write(d.path().join("s.toml"), &named).unwrap();
    let o = run_in(d.path(), &["simulate", "--scenario", "s.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains('\u{202e}'), "{out}");
    assert!(out.contains("\\u{202e}evil"), "{out}");
    // 150 accented letters, each two code points: 150 characters, within the 160
    let accents = "e\u{301}".repeat(150);
    let captioned = format!("{text}caption = \"{accents}\"\n");
    std::fs::write(d.path().join("c.toml"), captioned).unwrap();
    let o = run_in(d.path(), &["simulate", "--scenario", "c.toml"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let flipped = format!("{text}caption = \"abc \\u202E def\"\n");
    std::fs::write(d.path().join("b.toml"), flipped).unwrap();
    let o = run_in(d.path(), &["simulate", "--scenario", "b.toml"]);
    refused(&o, &["b.toml", "caption", "U+202E"]);
    assert!(!stderr(&o).contains('\u{202e}'), "{}", stderr(&o));
}

/// A title or caption with a character the bundled font lacks is refused before any frame is
/// drawn (it was drawn as empty boxes), naming the character.
#[test]
fn an_overlay_text_the_font_cannot_draw_is_refused_naming_the_character() {
    let d = workspace();
    let text = std::fs::read_to_string(d.path().join("s.toml")).unwrap();
    let named = text.replacen("name = \"", "name = \"\u{6f22}\u{5b57} ", 1);
    std::fs::write(d.path().join("cjk.toml"), named).unwrap();
    let before = snapshot(d.path());
    let o = run_in(
        d.path(),
        &[
            "render",
            "--scenario",
            "cjk.toml",
            "--overlay",
            "--at",
            "0.001",
            "--out",
            "still.png",
        ],
    );
    refused(&o, &["--overlay", "U+6F22", "U+5B57", "DejaVu Sans"]);
    assert_eq!(snapshot(d.path()), before, "nothing was written");
}

// ---- the property ------------------------------------------------------------------------

/// The paths a careless user might give as an output.
const CANDIDATES: &[&str] = &[
    "new.csv",
    "new.rrd",
    "s.toml",
    "p.toml",
    "old.csv",
    "old.rrd",
    "link_to_s",
    "link_to_p",
    "dangling",
    "sub",
    "missing/x.csv",
    "sub/../old.csv",
    "/dev/null",
];

fn prepared() -> tempfile::TempDir {
    let d = workspace();
    let p = d.path();
    std::fs::write(p.join("old.csv"), b"old csv\n").unwrap();
    std::fs::write(p.join("old.rrd"), b"old rrd\n").unwrap();
    std::os::unix::fs::symlink("s.toml", p.join("link_to_s")).unwrap();
    std::os::unix::fs::symlink("p.toml", p.join("link_to_p")).unwrap();
    std::os::unix::fs::symlink("nowhere/file", p.join("dangling")).unwrap();
    std::fs::create_dir(p.join("sub")).unwrap();
    d
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    /// Whatever the outputs, a refused run changes nothing and leaves nothing, and a run that
    /// succeeds changed only the files it was asked to write (never an input, never through a
    /// link).
    #[test]
    fn no_refused_run_changes_an_existing_file(
        csv in proptest::option::of(0..CANDIDATES.len()),
        rec in proptest::option::of(0..CANDIDATES.len()),
        params in any::<bool>(),
        viewer_refuses in any::<bool>(),
    ) {
        let d = prepared();
        let before = snapshot(d.path());
        let mut args = vec!["simulate".to_string(), "--scenario".into(), "s.toml".into()];
        if params {
            args.extend(["--params".into(), "p.toml".into()]);
        }
        if let Some(k) = csv {
            args.extend(["--csv".into(), CANDIDATES[k].into()]);
        }
        if let Some(k) = rec {
            args.extend(["--record".into(), CANDIDATES[k].into()]);
        }
        if viewer_refuses {
            args.extend(["--connect".into(), format!("127.0.0.1:{}", closed_port())]);
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = run_in(d.path(), &refs);
        prop_assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        let after = snapshot(d.path());
        if !o.status.success() {
            prop_assert_eq!(&after, &before, "a refused run changed files: {:?} {}", args, stderr(&o));
        } else {
            // Only the named outputs changed or appeared: by their own names, or, for a link
            // named as an output, its target (written through; the link stays a link).
            let lexical = |k: usize| PathBuf::from(CANDIDATES[k].trim_start_matches("sub/../"));
            let mut named: Vec<PathBuf> = [csv, rec].iter().flatten().map(|&k| lexical(k)).collect();
            for n in named.clone() {
                if let Some(target) = before.get(&n).and_then(|v| v.strip_prefix("link -> ")) {
                    named.push(PathBuf::from(target));
                    prop_assert_eq!(&after[&n], &before[&n], "the link {:?} was replaced", n);
                }
            }
            for (path, v) in &after {
                if before.get(path) != Some(v) {
                    prop_assert!(named.contains(path), "{:?} changed by {:?}", path, args);
                }
            }
            let mut inputs = vec![Path::new("s.toml")];
            if params {
                inputs.push(Path::new("p.toml"));
            }
            for i in inputs {
                prop_assert_eq!(&after[i], &before[i], "the input {:?} changed", i);
            }
        }
        // No temporary files are ever left.
        prop_assert!(!after.keys().any(|p| p.to_string_lossy().ends_with(".part")), "{:?}", after.keys());
    }
}

#[test]
#[ignore = "needs Xvfb"]
fn the_window_recording_to_a_full_disk_exits_non_zero_and_says_so() {
    common::require_tool("xvfb-run", "apt-get install xvfb xauth");
    let d = tempfile::tempdir().unwrap();
    let runtime = d.path().join("xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    let mut child = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24", BIN])
        .args(["--record", "/dev/full", "--quit-after-frames", "4"])
        .current_dir(d.path())
        .env("XDG_RUNTIME_DIR", &runtime)
        .env("HOME", d.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t.elapsed() > Duration::from_secs(300) {
            let _ = child.kill();
            panic!("the window did not close within 300 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("did not start") && err.contains("No space left on device"),
        "{err}"
    );
}

// ---- issue 23: one rule for every output ---------------------------------------------------

/// `--csv /dev/stdout > run.csv` writes the CSV into run.csv through the shell's descriptor
/// and leaves `/dev/stdout` a link (a stand-in link to `/proc/self/fd/1` here: the real
/// /dev/stdout of the machine is not risked); the summary follows the CSV, not over it.
#[test]
fn a_link_to_the_stdout_descriptor_is_written_through_never_replaced() {
    let d = workspace();
    let stdout_link = d.path().join("stdout");
    std::os::unix::fs::symlink("/proc/self/fd/1", &stdout_link).unwrap();
    let out = std::fs::File::create(d.path().join("run.csv")).unwrap();
    let o = cmd(
        d.path(),
        &["simulate", "--scenario", "s.toml", "--csv", "stdout"],
    )
    .stdout(out)
    .output()
    .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let meta = std::fs::symlink_metadata(&stdout_link).unwrap();
    assert!(
        meta.file_type().is_symlink(),
        "the link was replaced by a file"
    );
    let text = std::fs::read_to_string(d.path().join("run.csv")).unwrap();
    assert!(text.starts_with("t,z,v_z,"), "{text}");
    assert_eq!(
        text.lines().filter(|l| l.split(',').count() == 12).count(),
        1 + 21,
        "every row of the CSV, 0 .. 2 ms: {text}"
    );
}

/// `--csv /dev/stdout | head`, `--events /dev/fd/1`: a pipe is written in place.
#[test]
fn stdout_as_a_pipe_takes_the_csv_and_the_events() {
    let d = workspace();
    for (flag, path, first) in [
        ("--csv", "/dev/stdout", "t,z,v_z,"),
        ("--csv", "/dev/fd/1", "t,z,v_z,"),
        ("--events", "/dev/stdout", "t,kind,text"),
    ] {
        let o = cmd(d.path(), &["simulate", "--scenario", "s.toml", flag, path])
            .stdout(Stdio::piped())
            .output()
            .unwrap();
        assert!(o.status.success(), "{flag} {path}: {}", stderr(&o));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains(first), "{flag} {path}: {text}");
    }
}

/// A link the user names is written through to its target, which keeps its mode; the link
/// stays a link.
#[test]
fn an_explicit_link_is_written_through_and_the_mode_is_kept() {
    use std::os::unix::fs::PermissionsExt;
    let d = workspace();
    std::fs::create_dir(d.path().join("data")).unwrap();
    let real = d.path().join("data/real.csv");
    std::fs::write(&real, b"old\n").unwrap();
    std::fs::set_permissions(&real, std::fs::Permissions::from_mode(0o600)).unwrap();
    std::os::unix::fs::symlink("data/real.csv", d.path().join("link.csv")).unwrap();
    std::fs::write(d.path().join("private.events.csv"), b"{}").unwrap();
    std::fs::set_permissions(
        d.path().join("private.events.csv"),
        std::fs::Permissions::from_mode(0o600),
    )
    .unwrap();
    let o = run_in(
        d.path(),
        &[
            "simulate",
            "--scenario",
            "s.toml",
            "--csv",
            "link.csv",
            "--events",
            "private.events.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let link = std::fs::symlink_metadata(d.path().join("link.csv")).unwrap();
    assert!(link.file_type().is_symlink(), "the link was replaced");
    assert!(std::fs::read_to_string(&real).unwrap().starts_with("t,z,"));
    for f in [real, d.path().join("private.events.csv")] {
        let mode = std::fs::metadata(&f).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o600, "{}", f.display());
    }
}

/// An interrupted run keeps an existing `--events` file byte for byte, puts the partial list
/// beside it and says so (the CSV and the recording did already; the events did not).
#[test]
fn an_interrupted_run_keeps_an_existing_event_list() {
    let d = workspace();
    std::fs::write(d.path().join("ev.csv"), b"precious\n").unwrap();
    let child = spawn_long(
        d.path(),
        &["--events", "ev.csv", "--record", "r.rrd", "--csv", "r.csv"],
    );
    std::thread::sleep(Duration::from_millis(1500));
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(
        std::fs::read(d.path().join("ev.csv")).unwrap(),
        b"precious\n"
    );
    assert!(
        err.contains("`ev.csv` was left as it was") && err.contains("ev.csv.incomplete"),
        "{err}"
    );
    let part = std::fs::read_to_string(d.path().join("ev.csv.incomplete")).unwrap();
    assert!(part.starts_with("t,kind,text\n"), "{part}");
    assert!(part.contains("valve_1"), "{part}");
}
