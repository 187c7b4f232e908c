//! The real window: started under a virtual X display (Xvfb), it saves a screenshot after a
//! few frames and exits; the screenshot must show the 3D view and the plots. The tests that
//! need `xvfb-run` are ignored unless asked for (`scripts/test` installs it and passes
//! `--include-ignored`), and fail when it is missing.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_hydropos")
}

/// Needs `xvfb-run`: a missing one fails the test (it is ignored unless asked for).
fn need_xvfb() {
    common::require_tool("xvfb-run", "apt-get install xvfb xauth");
}

fn run_with_timeout(mut cmd: Command, limit: Duration) -> (i32, String) {
    let child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the program");
    wait_with_timeout(child, limit)
}

/// The exit code and the output of `child`, which must end within `limit`.
fn wait_with_timeout(mut child: std::process::Child, limit: Duration) -> (i32, String) {
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let out = child.wait_with_output().expect("output");
            let text = String::from_utf8_lossy(&out.stderr).to_string()
                + &String::from_utf8_lossy(&out.stdout);
            return (status.code().unwrap_or(-1), text);
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            panic!("the program did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

/// The program in a virtual display, with its own runtime folder and home under `dir`.
fn under_xvfb(dir: &Path) -> Command {
    let runtime = dir.join("xdg");
    std::fs::create_dir_all(&runtime).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let mut cmd = Command::new("xvfb-run");
    cmd.args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(bin())
        .env("XDG_RUNTIME_DIR", &runtime)
        .env("HOME", dir);
    cmd
}

#[test]
fn without_a_display_the_message_says_what_to_do() {
    let mut cmd = Command::new(bin());
    cmd.env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET");
    let (code, text) = run_with_timeout(cmd, Duration::from_secs(60));
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("no display"), "{text}");
    assert!(text.contains("xvfb-run"), "{text}");
    assert!(text.contains("hydropos render"), "{text}");
    assert!(!text.contains("panicked"), "{text}");
}

#[test]
#[ignore = "needs Xvfb"]
fn the_real_window_under_xvfb_shows_the_3d_view_and_the_plots() {
    need_xvfb();
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("window.png");
    let mut cmd = under_xvfb(dir.path());
    cmd.arg("--screenshot")
        .arg(&shot)
        .args(["--quit-after-frames", "8"]);
    let (code, text) = run_with_timeout(cmd, Duration::from_secs(300));
    assert_eq!(code, 0, "{text}");
    check_screenshot(&shot);
    check_panels_are_the_clear_colour(&shot);
}

fn check_screenshot(path: &Path) {
    let img = image::open(path)
        .unwrap_or_else(|e| panic!("screenshot {} unreadable: {e}", path.display()))
        .to_rgba8();
    let (w, h) = img.dimensions();
    assert!(w >= 800 && h >= 600, "window {w}x{h}");
    let count = |x0: u32, y0: u32, x1: u32, y1: u32, f: &dyn Fn([u8; 4]) -> bool| {
        let mut n = 0;
        for y in y0..y1.min(h) {
            for x in x0..x1.min(w) {
                if f(img.get_pixel(x, y).0) {
                    n += 1;
                }
            }
        }
        n
    };
    // the 3D view (upper middle): oil at supply pressure is the top of viridis (yellow) and
    // the drains at tank pressure its bottom (purple)
    let yellow = count(w / 5, 0, w - 110, h * 2 / 3, &|p| {
        p[0] > 200 && p[1] > 180 && p[2] < 110
    });
    let purple = count(w / 5, 0, w - 110, h * 2 / 3, &|p| {
        p[0] > 45 && p[0] < 120 && p[1] < 40 && p[2] > 60
    });
    assert!(
        yellow > 800,
        "3D view: only {yellow} pixels of high-pressure oil"
    );
    assert!(purple > 300, "3D view: only {purple} pixels of drain oil");
    // the plot panes (bottom): many pixels off the panel background (lines, grid, labels)
    let bg = img.get_pixel(w - 3, h - 3).0;
    let plots = count(w / 4, h * 3 / 4, w, h, &|p| {
        (0..3).any(|k| (p[k] as i32 - bg[k] as i32).abs() > 40)
    });
    assert!(plots > 1500, "plots: only {plots} pixels drawn");
}

#[test]
#[ignore = "needs Xvfb"]
fn the_window_records_from_the_start_with_record() {
    need_xvfb();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("session.rrd");
    let mut cmd = under_xvfb(dir.path());
    cmd.arg("--record")
        .arg(&rrd)
        .args(["--quit-after-frames", "6"]);
    let (code, text) = run_with_timeout(cmd, Duration::from_secs(300));
    assert_eq!(code, 0, "{text}");
    // closing the window flushed the file: parameters, meshes and the first samples are in it
    let rb = hydropos::record::readback::read_rrd(&rrd).unwrap();
    assert!(
        rb.entity("docs/params").is_some(),
        "{:?}",
        rb.entities.keys().collect::<Vec<_>>()
    );
    assert!(rb.entity("scene/piston").is_some());
    assert!(!rb.series("signals/z").is_empty());
    // issue 23: closed with a footer, as `rerun rrd verify` asks
    assert_eq!(
        rb.indexed,
        Some(rb.chunks),
        "the footer indexes every chunk"
    );
}

/// SIGTERM (a logout, `kill`) closes the window as its close button does: the recording is
/// finished with its footer and nothing of the run is left behind (issue 23).
#[test]
#[ignore = "needs Xvfb"]
fn sigterm_closes_the_window_and_its_recording() {
    need_xvfb();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("sigterm-session.rrd");
    let mut cmd = under_xvfb(dir.path());
    cmd.arg("--record").arg(&rrd);
    let child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start the program");
    // the program itself, not xvfb-run: the process named hydropos whose arguments name the
    // recording (read from /proc: a fresh Debian has no pgrep)
    let ours = |p: &std::fs::DirEntry| {
        let dir = p.path();
        std::fs::read_to_string(dir.join("comm")).is_ok_and(|c| c.trim() == "hydropos")
            && std::fs::read(dir.join("cmdline")).is_ok_and(|c| {
                c.split(|&b| b == 0)
                    .any(|a| a == rrd.as_os_str().as_encoded_bytes())
            })
    };
    let t0 = Instant::now();
    let pid = loop {
        let found = std::fs::read_dir("/proc")
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(ours)
            .find_map(|e| e.file_name().to_str()?.parse::<i32>().ok());
        if let (Some(p), true) = (found, rrd.exists()) {
            break p;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "the window did not start"
        );
        std::thread::sleep(Duration::from_millis(200));
    };
    // a few seconds of the run into the recording (held: none of it written yet)
    std::thread::sleep(Duration::from_secs(3));
    // SAFETY: kill(2) on a process id we found; no memory is involved
    assert_eq!(unsafe { libc::kill(pid, libc::SIGTERM) }, 0);
    let (code, err) = wait_with_timeout(child, Duration::from_secs(180));
    assert_eq!(
        code, 0,
        "the window did not close on SIGTERM as on a close: {err}"
    );
    let rb = hydropos::record::readback::read_rrd(&rrd).unwrap();
    assert_eq!(rb.indexed, Some(rb.chunks), "closed with its footer: {err}");
    assert!(
        !rb.series("signals/z").is_empty(),
        "the held samples were written"
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("sigterm-session") && n != "sigterm-session.rrd")
        .collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// The Modes panel is painted from its picture while it stays the same (`retained.rs`,
/// issue 22's frame-time goal), and that picture is the panel as painted live: the same
/// pixels, to the dithering's one level, in the same place.
#[test]
#[ignore = "needs Xvfb"]
fn the_modes_panel_from_its_picture_is_the_panel_painted_live() {
    need_xvfb();
    let dir = tempfile::tempdir().unwrap();
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenarios/paper_damper.toml"
    );
    let window = |name: &str, retained: &str| {
        let png = dir.path().join(format!("{name}.png"));
        let csv = dir.path().join(format!("{name}.csv"));
        let mut cmd = under_xvfb(dir.path());
        cmd.args(["--scenario", scenario, "--at", "0.1", "--modes"])
            .args(["--window-size", "1280x800", "--quit-after-frames", "12"])
            .arg("--screenshot")
            .arg(&png)
            .arg("--frame-stats")
            .arg(&csv)
            .env("HYDROPOS_RETAINED", retained);
        let (code, text) = run_with_timeout(cmd, Duration::from_secs(300));
        assert_eq!(code, 0, "{text}");
        let stats = std::fs::read_to_string(&csv).unwrap();
        let mut lines = stats.lines();
        let column = lines
            .next()
            .and_then(|h| h.split(',').position(|c| c == "panel_from_picture"))
            .expect("a panel_from_picture column");
        let from_picture: Vec<bool> = lines
            .map(|l| l.split(',').nth(column) == Some("1"))
            .collect();
        (image::open(&png).unwrap().to_rgba8(), from_picture)
    };
    let (picture, from_picture) = window("picture", "1");
    let (live, from_live) = window("live", "0");
    // paused and untouched, every frame after the first two shows the picture
    assert!(
        from_picture.len() >= 10 && from_picture[3..].iter().all(|&p| p),
        "{from_picture:?}"
    );
    assert!(from_live.iter().all(|&p| !p), "{from_live:?}");
    // the panel: the right 30 % of the window, below the toolbar, above the timeline
    let (w, h) = picture.dimensions();
    let bg = picture.get_pixel(w - 3, h - 3).0;
    let (mut drawn, mut worst) = (0, 0);
    for y in 70..h - 90 {
        for x in w * 7 / 10 + 6..w - 2 {
            let (a, b) = (picture.get_pixel(x, y).0, live.get_pixel(x, y).0);
            worst = (0..3)
                .map(|k| a[k].abs_diff(b[k]))
                .max()
                .unwrap()
                .max(worst);
            drawn += usize::from((0..3).any(|k| a[k].abs_diff(bg[k]) > 40));
        }
    }
    assert!(
        drawn > 5000,
        "the panel shows only {drawn} pixels of text and plots"
    );
    assert!(
        worst <= 2,
        "the panel from its picture differs from the panel painted live by {worst} levels"
    );
}

/// The real window clears each frame to the panels' colour and does not fill the panels
/// again (issue 25, item 9): the empty corners of the side panel and the status line show
/// the dark theme's panel colour exactly, not eframe's default clear.
fn check_panels_are_the_clear_colour(shot: &Path) {
    let img = image::open(shot).unwrap().to_rgba8();
    let (w, h) = img.dimensions();
    let panel = eframe::egui::Visuals::dark().panel_fill.to_array();
    for (x, y) in [(3, h - 3), (3, h - 20), (w - 3, 3 * h / 4)] {
        assert_eq!(
            img.get_pixel(x, y).0,
            panel,
            "the pixel ({x}, {y}) of the window is not the panels' colour"
        );
    }
}
