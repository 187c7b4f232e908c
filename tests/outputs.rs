//! Issue 23, "one rule for every output": one table of every output flag of every command,
//! and for each the same checks, so that a new flag (or a command that forgets the rule)
//! shows up here as a failing row rather than in a user's lost file:
//!
//! - an output that is one of the run's inputs is refused, and nothing is written;
//! - two outputs of one run naming one file are refused;
//! - an output in a folder that cannot be written to is refused before the run, naming it;
//! - an existing file is left byte for byte when the run is refused, and keeps its mode
//!   when a complete run replaces it;
//! - the name's extension matches what is written (a `.png` is a PNG, a `.rrd` starts with
//!   Rerun's magic, an `.fmu` is a zip), and a name promising another format is refused;
//! - an output another run holds is refused at once, at the start, not after the work.
//!
//! Each check runs over every row and reports every row that fails, not just the first.
// A test that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
use common::{root, stderr, BIN};

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

/// What an output must hold.
#[derive(Debug, Clone, Copy)]
enum Holds {
    Png,
    Csv,
    Rrd,
    Svg,
    Gif,
    Toml,
    Zip,
    /// A folder of `frame_NNNNN.png`.
    Frames,
}

impl Holds {
    /// Why `path` does not hold this, if it does not.
    fn wrong(self, path: &Path) -> Option<String> {
        if let Holds::Frames = self {
            let first = path.join("frame_00000.png");
            return Holds::Png.wrong(&first);
        }
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) => return Some(format!("cannot read it: {e}")),
        };
        let starts = |m: &[u8]| bytes.starts_with(m);
        let text = || {
            std::str::from_utf8(&bytes)
                .ok()
                .filter(|t| !t.contains('\0'))
        };
        let ok = match self {
            Holds::Png => starts(b"\x89PNG\r\n\x1a\n"),
            Holds::Rrd => starts(b"RRF2"),
            Holds::Gif => starts(b"GIF8"),
            Holds::Zip => starts(b"PK\x03\x04"),
            Holds::Svg => text().is_some_and(|t| t.contains("<svg")),
            Holds::Csv => text().is_some_and(|t| t.lines().next().is_some_and(|l| l.contains(','))),
            Holds::Toml => text().is_some_and(|t| t.parse::<toml::Table>().is_ok()),
            Holds::Frames => unreachable!(),
        };
        (!ok).then(|| format!("not {self:?}: starts {:?}", &bytes[..bytes.len().min(12)]))
    }
}

/// One output flag of one command.
struct Row {
    /// The command without the output (every row reads `--params p.toml`).
    cmd: &'static [&'static str],
    flag: &'static str,
    /// A good name for the output.
    name: &'static str,
    holds: Holds,
    /// A name that promises another format (`None`: a folder).
    wrong: Option<&'static str>,
    /// Another output flag of the same command, to name the same file with.
    partner: Option<&'static str>,
}

const SIM: &[&str] = &["simulate", "--scenario", "s.toml", "--params", "p.toml"];
const RENDER_AT: &[&str] = &[
    "render",
    "--scenario",
    "s.toml",
    "--params",
    "p.toml",
    "--at",
    "0.001",
];
const RENDER: &[&str] = &["render", "--scenario", "s.toml", "--params", "p.toml"];
const SWEEP: &[&str] = &[
    "sweep",
    "--scenario",
    "s.toml",
    "--params",
    "p.toml",
    "--vary",
    "F_c=50:150:2",
];
const SPECTRUM: &[&str] = &[
    "spectrum",
    "--scenario",
    "s.toml",
    "--params",
    "p.toml",
    "--signal",
    "z",
];
const SPECTROGRAM: &[&str] = &[
    "spectrum",
    "--scenario",
    "s.toml",
    "--params",
    "p.toml",
    "--signal",
    "z",
    "--segment",
    "0.0005",
];
const BONDGRAPH: &[&str] = &["bondgraph", "--scenario", "s.toml", "--params", "p.toml"];

/// Every output flag of every command (`hydropos --help`, docs/cli.md); the window's
/// (`--screenshot`, `--frame-stats`, `--record`) need a display and have their rows in
/// [`WINDOW_ROWS`], checked under Xvfb.
const ROWS: &[Row] = &[
    Row {
        cmd: SIM,
        flag: "--csv",
        name: "run.csv",
        holds: Holds::Csv,
        wrong: Some("run.png"),
        partner: Some("--events"),
    },
    Row {
        cmd: SIM,
        flag: "--events",
        name: "events.csv",
        holds: Holds::Csv,
        wrong: Some("events.rrd"),
        partner: Some("--csv"),
    },
    Row {
        cmd: SIM,
        flag: "--plot",
        name: "run.png",
        holds: Holds::Png,
        wrong: Some("run.jpg"),
        partner: Some("--record"),
    },
    Row {
        cmd: SIM,
        flag: "--record",
        name: "run.rrd",
        holds: Holds::Rrd,
        wrong: Some("run.csv"),
        partner: Some("--plot"),
    },
    Row {
        cmd: &["report", "--params", "p.toml"],
        flag: "--plot",
        name: "report.png",
        holds: Holds::Png,
        wrong: Some("report.svg"),
        partner: None,
    },
    Row {
        cmd: RENDER_AT,
        flag: "--out",
        name: "still.png",
        holds: Holds::Png,
        wrong: Some("still.jpg"),
        partner: Some("--record"),
    },
    Row {
        cmd: RENDER,
        flag: "--out",
        name: "frames",
        holds: Holds::Frames,
        wrong: None,
        partner: None,
    },
    Row {
        cmd: RENDER,
        flag: "--video",
        name: "clip.gif",
        holds: Holds::Gif,
        wrong: Some("clip.png"),
        partner: Some("--record"),
    },
    Row {
        cmd: &[
            "render",
            "--scenario",
            "s.toml",
            "--params",
            "p.toml",
            "--at",
            "0.001",
            "--out",
            "beside.png",
        ],
        flag: "--record",
        name: "render.rrd",
        holds: Holds::Rrd,
        wrong: Some("render.png"),
        partner: None,
    },
    Row {
        cmd: BONDGRAPH,
        flag: "--out",
        name: "graph.svg",
        holds: Holds::Svg,
        wrong: Some("graph.pdf"),
        partner: None,
    },
    Row {
        cmd: BONDGRAPH,
        flag: "--out",
        name: "graph.png",
        holds: Holds::Png,
        wrong: Some("graph.jpg"),
        partner: None,
    },
    Row {
        cmd: SWEEP,
        flag: "--csv",
        name: "sweep.csv",
        holds: Holds::Csv,
        wrong: Some("sweep.png"),
        partner: Some("--plot"),
    },
    Row {
        cmd: SWEEP,
        flag: "--plot",
        name: "sweep.png",
        holds: Holds::Png,
        wrong: Some("sweep.jpg"),
        partner: Some("--csv"),
    },
    Row {
        cmd: &[
            "fit",
            "--scenario",
            "full.toml",
            "--measured",
            "rig.csv",
            "--free",
            "F_c",
            "--params",
            "p.toml",
        ],
        flag: "--out",
        name: "fitted.toml",
        holds: Holds::Toml,
        wrong: Some("fitted.csv"),
        partner: None,
    },
    Row {
        cmd: &[
            "modes",
            "--scenario",
            "s.toml",
            "--params",
            "p.toml",
            "--at",
            "0.001",
            "--vary",
            "damper",
        ],
        flag: "--plot",
        name: "locus.png",
        holds: Holds::Png,
        wrong: Some("locus.svg"),
        partner: None,
    },
    Row {
        cmd: SPECTRUM,
        flag: "--plot",
        name: "spectrum.png",
        holds: Holds::Png,
        wrong: Some("spectrum.jpg"),
        partner: None,
    },
    Row {
        cmd: SPECTROGRAM,
        flag: "--spectrogram",
        name: "spectrogram.png",
        holds: Holds::Png,
        wrong: Some("spectrogram.jpg"),
        partner: Some("--plot"),
    },
    Row {
        cmd: &[
            "bode",
            "--scenario",
            "s.toml",
            "--params",
            "p.toml",
            "--at",
            "0.001",
            "--input",
            "p0",
            "--output",
            "z",
        ],
        flag: "--plot",
        name: "bode.png",
        holds: Holds::Png,
        wrong: Some("bode.jpg"),
        partner: None,
    },
    Row {
        cmd: &["fmu", "--params", "p.toml"],
        flag: "--out",
        name: "cylinder.fmu",
        holds: Holds::Zip,
        wrong: Some("cylinder.zip"),
        partner: None,
    },
];

impl Row {
    fn label(&self) -> String {
        format!("{} {} {}", self.cmd[0], self.flag, self.name)
    }

    /// The command with its output named `out` and `extra` after it.
    fn run(&self, dir: &Path, out: &str, extra: &[&str]) -> Output {
        let mut c = Command::new(BIN);
        c.args(self.cmd)
            .args([self.flag, out])
            .args(extra)
            .current_dir(dir)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .env_remove("RERUN")
            .stdin(Stdio::null());
        c.output().expect("run hydropos")
    }
}

/// A folder with the inputs every row reads: the paper's scenario 2 ms long (`s.toml`), the
/// whole one (`full.toml`, for the fit), its measurement (`rig.csv`), the parameters
/// (`p.toml`).
fn workspace() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let scenario = root().join("assets/scenarios/paper_no_damper.toml");
    let text = std::fs::read_to_string(&scenario).unwrap();
    std::fs::write(
        d.path().join("s.toml"),
        text.replace("duration = 0.3", "duration = 0.002"),
    )
    .unwrap();
    std::fs::write(d.path().join("full.toml"), text).unwrap();
    std::fs::copy(
        root().join("tests/data/rig_no_damper.csv"),
        d.path().join("rig.csv"),
    )
    .unwrap();
    std::fs::copy(
        root().join("assets/params/paper.toml"),
        d.path().join("p.toml"),
    )
    .unwrap();
    d
}

/// Every file under `dir` by name and content (folders by name).
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut all = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(dir).unwrap().to_path_buf();
            if p.is_dir() {
                stack.push(p);
                all.push((rel, b"folder".to_vec()));
            } else {
                all.push((rel, std::fs::read(&p).unwrap_or_default()));
            }
        }
    }
    all.sort();
    all
}

/// Why `o` is not a clean refusal (exit 1, no panic, every needle in the message).
fn not_refused(o: &Output, needles: &[&str]) -> Option<String> {
    let err = stderr(o);
    if o.status.code() != Some(1) || err.contains("panicked") {
        return Some(format!("exit {:?}: {err}", o.status.code()));
    }
    needles
        .iter()
        .find(|n| !err.contains(*n))
        .map(|n| format!("the message lacks {n:?}: {err}"))
}

/// Fails with every row's failure listed.
fn report(check: &str, failures: Vec<String>) {
    assert!(
        failures.is_empty(),
        "{check}: {} of {} rows fail:\n{}",
        failures.len(),
        ROWS.len(),
        failures.join("\n")
    );
}

#[test]
fn an_output_that_is_an_input_is_refused_before_anything_is_written() {
    let d = workspace();
    let mut failures = Vec::new();
    for row in ROWS.iter().filter(|r| r.wrong.is_some()) {
        // a second name of the parameter file, with the extension the output wants, so that
        // only the input check can refuse it
        let link = format!("input_{}", row.name);
        let _ = std::fs::remove_file(d.path().join(&link));
        std::fs::hard_link(d.path().join("p.toml"), d.path().join(&link)).unwrap();
        let before = snapshot(d.path());
        let o = row.run(d.path(), &link, &[]);
        if let Some(why) = not_refused(&o, &[row.flag, &link, "is the --params file"]) {
            failures.push(format!("{}: {why}", row.label()));
        } else if snapshot(d.path()) != before {
            failures.push(format!("{}: files changed", row.label()));
        }
    }
    report("an input as output", failures);
}

#[test]
fn two_outputs_of_one_run_naming_one_file_are_refused() {
    let d = workspace();
    let mut failures = Vec::new();
    for row in ROWS {
        let Some(partner) = row.partner else {
            continue;
        };
        let before = snapshot(d.path());
        let same = format!("same_{}", row.name);
        let o = row.run(d.path(), &same, &[partner, &same]);
        if let Some(why) = not_refused(&o, &[&format!("`{same}`"), "are the same file"]) {
            failures.push(format!("{} and {partner}: {why}", row.label()));
        } else if snapshot(d.path()) != before {
            failures.push(format!("{} and {partner}: files changed", row.label()));
        }
    }
    report("two outputs, one file", failures);
}

/// A folder that cannot be written to: a read-only tmpfs where this test may mount one
/// (root), else a folder without write permission (anyone else).
struct ReadOnly {
    path: PathBuf,
    mounted: bool,
}

impl ReadOnly {
    fn new(parent: &Path) -> Option<ReadOnly> {
        let path = parent.join("ro");
        std::fs::create_dir(&path).unwrap();
        let mounted = Command::new("mount")
            .args(["-t", "tmpfs", "-o", "ro,size=64k", "tmpfs"])
            .arg(&path)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if !mounted {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o555)).unwrap();
        }
        let ro = ReadOnly { path, mounted };
        let probe = ro.path.join("probe");
        if std::fs::write(&probe, b"x").is_ok() {
            let _ = std::fs::remove_file(&probe);
            return None;
        }
        Some(ro)
    }
}

impl Drop for ReadOnly {
    fn drop(&mut self) {
        if self.mounted {
            let _ = Command::new("umount").arg(&self.path).status();
        } else {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&self.path, std::fs::Permissions::from_mode(0o755));
        }
    }
}

#[test]
fn an_output_in_an_unwritable_folder_is_refused_before_the_run() {
    let d = workspace();
    let Some(ro) = ReadOnly::new(d.path()) else {
        assert!(
            std::env::var_os("CI").is_none(),
            "no folder could be made read-only (root without mount)"
        );
        eprintln!("skipped: no folder could be made read-only (root without mount)");
        return;
    };
    let mut failures = Vec::new();
    for row in ROWS {
        let out = format!("ro/{}", row.name);
        let o = row.run(d.path(), &out, &[]);
        // refused before the run: nothing of the run's results was printed
        if let Some(why) = not_refused(&o, &[row.flag, &out]) {
            failures.push(format!("{}: {why}", row.label()));
        } else if !o.stdout.is_empty() {
            failures.push(format!(
                "{}: refused only after the run, which printed {:?}",
                row.label(),
                String::from_utf8_lossy(&o.stdout[..o.stdout.len().min(80)])
            ));
        }
    }
    drop(ro);
    report("an unwritable folder", failures);
}

#[test]
fn each_output_holds_what_its_name_says_and_a_name_promising_another_format_is_refused() {
    let d = workspace();
    let mut failures = Vec::new();
    for row in ROWS {
        let o = row.run(d.path(), row.name, &[]);
        if !o.status.success() {
            failures.push(format!("{}: failed: {}", row.label(), stderr(&o)));
            continue;
        }
        if let Some(why) = row.holds.wrong(&d.path().join(row.name)) {
            failures.push(format!("{}: {why}", row.label()));
        }
        let Some(wrong) = row.wrong else { continue };
        let wrong = &format!("wrong_{wrong}");
        let o = row.run(d.path(), wrong, &[]);
        if let Some(why) = not_refused(&o, &[row.flag, wrong]) {
            failures.push(format!("{} as {wrong}: {why}", row.label()));
        } else if d.path().join(wrong).exists() {
            failures.push(format!("{} as {wrong}: the file was made", row.label()));
        }
    }
    // nothing of the runs' own is left beside the outputs
    for (p, _) in snapshot(d.path()) {
        let n = p.to_string_lossy();
        if n.ends_with(".part") || n.ends_with(".claim") {
            failures.push(format!("left behind: {n}"));
        }
    }
    report("content and extension", failures);
}

#[test]
fn an_existing_file_is_kept_when_the_run_is_refused_and_keeps_its_mode_when_replaced() {
    use std::os::unix::fs::PermissionsExt;
    let d = workspace();
    let mut failures = Vec::new();
    for row in ROWS.iter().filter(|r| r.wrong.is_some()) {
        let path = d.path().join(row.name);
        std::fs::write(&path, b"the user's file").unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
        // refused after the outputs were checked: a parameter out of range
        let o = row.run(d.path(), row.name, &["--set", "m=-1"]);
        if let Some(why) = not_refused(&o, &["--set m=-1"]) {
            failures.push(format!("{} refused: {why}", row.label()));
        }
        if std::fs::read(&path).unwrap() != b"the user's file" {
            failures.push(format!("{}: a refused run changed the file", row.label()));
        }
        let o = row.run(d.path(), row.name, &[]);
        if !o.status.success() {
            failures.push(format!("{}: failed: {}", row.label(), stderr(&o)));
            continue;
        }
        if let Some(why) = row.holds.wrong(&path) {
            failures.push(format!("{} replaced: {why}", row.label()));
        }
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        if mode != 0o600 {
            failures.push(format!("{}: the mode became {mode:o}", row.label()));
        }
    }
    report("an existing file", failures);
}

#[test]
fn an_output_another_run_holds_is_refused_at_the_start() {
    let d = workspace();
    let mut failures = Vec::new();
    for row in ROWS {
        for existing in [false, true] {
            let path = d.path().join(row.name);
            if existing && row.wrong.is_some() {
                std::fs::write(&path, b"the user's file").unwrap();
            }
            let before = snapshot(d.path());
            // this test process is "the other run": it holds the claim a run would take
            let claim = hydropos_core::outputs::claim("the other run", &path).unwrap();
            let started = Instant::now();
            let o = row.run(d.path(), row.name, &[]);
            let took = started.elapsed();
            drop(claim);
            let label = format!("{} (existing: {existing})", row.label());
            if let Some(why) = not_refused(&o, &[row.flag, "being written by another run"]) {
                failures.push(format!("{label}: {why}"));
            } else if took > Duration::from_secs(10) {
                failures.push(format!("{label}: refused only after {took:?}"));
            }
            // the claim file itself is gone with the claim
            if snapshot(d.path()) != before {
                failures.push(format!("{label}: files changed"));
            }
            let _ = std::fs::remove_file(&path);
        }
    }
    report("a claimed output", failures);
}

/// hydropos `args` in `dir`, without a display.
fn hydropos_in(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(BIN);
    c.args(args)
        .current_dir(dir)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("RERUN")
        .stdin(Stdio::null());
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("run hydropos")
}

/// A clip is encoded in its destination's folder: a missing (or full) `$TMPDIR` does not
/// fail it, and nothing of it is left behind.
#[test]
fn a_clip_is_encoded_beside_its_output_not_in_the_temp_folder() {
    let d = workspace();
    std::fs::create_dir(d.path().join("clips")).unwrap();
    let o = hydropos_in(
        d.path(),
        &["render", "--scenario", "s.toml", "--video", "clips/c.gif"],
        &[("TMPDIR", "/nonexistent/tmp")],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(Holds::Gif.wrong(&d.path().join("clips/c.gif")).is_none());
    let names: Vec<_> = std::fs::read_dir(d.path().join("clips"))
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["c.gif"], "only the clip is left");
}

/// A tmpfs of `kib` KiB at `dir` (root only); unmounted when dropped.
struct Tiny(PathBuf);

impl Tiny {
    fn mount(dir: &Path, kib: u32) -> Option<Tiny> {
        std::fs::create_dir(dir).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={kib}k"), "tmpfs"])
            .arg(dir)
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then(|| Tiny(dir.to_path_buf()))
    }
}

impl Drop for Tiny {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// A full disk in the middle of a frame sequence or a clip says so (not "interrupted"),
/// names the file, exits 1, and leaves no partial frame under a frame's name and nothing of
/// the clip.
#[test]
fn a_full_disk_mid_sequence_says_so_and_leaves_no_partial_frame() {
    let d = workspace();
    let text = std::fs::read_to_string(d.path().join("s.toml")).unwrap();
    std::fs::write(
        d.path().join("s50.toml"),
        text.replace("duration = 0.002", "duration = 0.05"),
    )
    .unwrap();
    let Some(tiny) = Tiny::mount(&d.path().join("tiny"), 400) else {
        assert!(
            std::env::var_os("CI").is_none(),
            "no tmpfs could be mounted (needs root)"
        );
        eprintln!("skipped: no tmpfs could be mounted (needs root)");
        return;
    };
    let o = hydropos_in(
        d.path(),
        &["render", "--scenario", "s50.toml", "--out", "tiny/frames"],
        &[],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("No space left on device") && err.contains("tiny/frames/frame_0"),
        "{err}"
    );
    assert!(!err.contains("interrupted"), "{err}");
    for e in std::fs::read_dir(tiny.0.join("frames")).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with("frame_"), "left behind: {name}");
        let bytes = std::fs::read(&p).unwrap();
        assert!(
            bytes.ends_with(b"IEND\xaeB`\x82"),
            "{name} is a partial PNG ({} bytes)",
            bytes.len()
        );
    }
    std::fs::remove_dir_all(tiny.0.join("frames")).unwrap();
    let o = hydropos_in(
        d.path(),
        &["render", "--scenario", "s50.toml", "--video", "tiny/c.gif"],
        &[],
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("No space left on device") && err.contains("tiny/c.gif"),
        "{err}"
    );
    let left: Vec<_> = std::fs::read_dir(&tiny.0).unwrap().collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// The window's own output flags, under a virtual display: `--screenshot`, `--frame-stats`
/// and `--record FILE` follow the one rule as the commands' do (the window checks them with
/// the same plan before it opens, crates/app/src/lib.rs).
struct WindowRow {
    flag: &'static str,
    name: &'static str,
    holds: Holds,
    wrong: &'static str,
}

const WINDOW_ROWS: &[WindowRow] = &[
    WindowRow {
        flag: "--screenshot",
        name: "shot.png",
        holds: Holds::Png,
        wrong: "shot.jpg",
    },
    WindowRow {
        flag: "--frame-stats",
        name: "frames.csv",
        holds: Holds::Csv,
        wrong: "frames.png",
    },
    WindowRow {
        flag: "--record",
        name: "session.rrd",
        holds: Holds::Rrd,
        wrong: "session.csv",
    },
];

/// The window on the 2 ms scenario, paused at 1 ms, closed after three frames, with its
/// output `flag` named `out`, on a virtual display of its own (its home and runtime folders
/// in a folder of their own, outside `dir`, removed when it ends).
fn window_run(dir: &Path, flag: &str, out: &str, extra: &[&str]) -> Output {
    let env = tempfile::tempdir().unwrap();
    let (home, xdg) = (env.path().join("home"), env.path().join("xdg"));
    std::fs::create_dir_all(&home).unwrap();
    std::fs::create_dir_all(&xdg).unwrap();
    Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24", BIN])
        .args([
            "--scenario",
            "s.toml",
            "--params",
            "p.toml",
            "--at",
            "0.001",
        ])
        .args(["--quit-after-frames", "3", "--window-size", "1024x700"])
        .args([flag, out])
        .args(extra)
        .current_dir(dir)
        .env("HOME", &home)
        .env("XDG_RUNTIME_DIR", &xdg)
        .env_remove("RERUN")
        .stdin(Stdio::null())
        .output()
        .expect("run xvfb-run")
}

#[test]
fn the_window_s_outputs_follow_the_same_rule() {
    if Command::new("xvfb-run").arg("--help").output().is_err() {
        assert!(
            std::env::var_os("CI").is_none(),
            "xvfb-run is missing (apt-get install xvfb xauth)"
        );
        eprintln!("skipped: no xvfb-run");
        return;
    }
    use std::os::unix::fs::PermissionsExt;
    let d = workspace();
    let ro = ReadOnly::new(d.path());
    let mut failures = Vec::new();
    for row in WINDOW_ROWS {
        let label = format!("window {} {}", row.flag, row.name);
        // an input as output
        let link = format!("input_{}", row.name);
        std::fs::hard_link(d.path().join("p.toml"), d.path().join(&link)).unwrap();
        let before = snapshot(d.path());
        let o = window_run(d.path(), row.flag, &link, &[]);
        if let Some(why) = not_refused(&o, &[row.flag, &link, "is the --params file"]) {
            failures.push(format!("{label} as an input: {why}"));
        } else if snapshot(d.path()) != before {
            failures.push(format!("{label} as an input: files changed"));
        }
        // an unwritable folder
        if ro.is_some() {
            let out = format!("ro/{}", row.name);
            if let Some(why) = not_refused(
                &window_run(d.path(), row.flag, &out, &[]),
                &[row.flag, &out],
            ) {
                failures.push(format!("{label} in a read-only folder: {why}"));
            }
        }
        // a name promising another format
        let wrong = format!("wrong_{}", row.wrong);
        let o = window_run(d.path(), row.flag, &wrong, &[]);
        if let Some(why) = not_refused(&o, &[row.flag, &wrong]) {
            failures.push(format!("{label} as {wrong}: {why}"));
        } else if d.path().join(&wrong).exists() {
            failures.push(format!("{label} as {wrong}: the file was made"));
        }
        // held by another run: refused at once, nothing changed
        let path = d.path().join(row.name);
        std::fs::write(&path, b"the user's file").unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).unwrap();
        let before = snapshot(d.path());
        let claim = hydropos_core::outputs::claim("the other run", &path).unwrap();
        let started = Instant::now();
        let o = window_run(d.path(), row.flag, row.name, &[]);
        let took = started.elapsed();
        drop(claim);
        if let Some(why) = not_refused(&o, &[row.flag, "being written by another run"]) {
            failures.push(format!("{label} claimed: {why}"));
        } else if took > Duration::from_secs(10) {
            failures.push(format!("{label} claimed: refused only after {took:?}"));
        } else if snapshot(d.path()) != before {
            failures.push(format!("{label} claimed: files changed"));
        }
        // refused for another reason: the file as it was; then replaced whole, its mode kept
        let o = window_run(d.path(), row.flag, row.name, &["--set", "m=-1"]);
        if let Some(why) = not_refused(&o, &["--set m=-1"]) {
            failures.push(format!("{label} refused: {why}"));
        }
        if std::fs::read(&path).unwrap() != b"the user's file" {
            failures.push(format!("{label}: a refused run changed the file"));
        }
        let o = window_run(d.path(), row.flag, row.name, &[]);
        if !o.status.success() {
            failures.push(format!("{label}: failed: {}", stderr(&o)));
            continue;
        }
        if let Some(why) = row.holds.wrong(&path) {
            failures.push(format!("{label}: {why}"));
        }
        let mode = std::fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        if mode != 0o600 {
            failures.push(format!("{label}: the mode became {mode:o}"));
        }
    }
    drop(ro);
    assert!(
        failures.is_empty(),
        "{} failures of the window's outputs:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
