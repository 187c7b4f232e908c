//! Rerun recordings of `hydropos simulate --record`: read back with Rerun's own decoder and
//! its dataframe query engine (the same version as the writer), compared with the same run's
//! CSV; a run killed part way and one interrupted with Ctrl-C; bad destinations.
// A test or benchmark that cannot go on fails with its message: unwrapping is its way to say so.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use hydropos::record::readback::{read_rrd, Readback};

fn exe() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_hydropos"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn scenario(name: &str) -> String {
    format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn run(args: &[&str]) -> Output {
    exe().args(args).output().expect("run hydropos")
}

/// `hydropos simulate` of the shipped scenario `name` with `extra` arguments.
fn simulate(name: &str, extra: &[&str]) -> Output {
    let sc = scenario(name);
    let mut args = vec!["simulate", "--scenario", sc.as_str()];
    args.extend_from_slice(extra);
    run(&args)
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// CSV rows as numbers, by column name.
fn read_csv(p: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let s = std::fs::read_to_string(p).unwrap();
    let mut lines = s.lines();
    let head: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    (head, rows)
}

fn col(head: &[String], name: &str) -> usize {
    head.iter().position(|h| h == name).unwrap()
}

fn assert_series_eq(rb: &Readback, head: &[String], rows: &[Vec<f64>], name: &str) {
    let s = rb.series(&format!("signals/{name}"));
    assert_eq!(s.len(), rows.len(), "signals/{name}: one value per CSV row");
    let (it, iv) = (col(head, "t"), col(head, name));
    for (k, ((t, v), r)) in s.iter().zip(rows).enumerate() {
        assert!((t - r[it]).abs() < 1e-9, "row {k}: t {t} vs {}", r[it]);
        // The CSV prints 13 significant digits.
        let tol = 1e-11 * r[iv].abs().max(1e-300);
        assert!(
            (v - r[iv]).abs() <= tol,
            "signals/{name} row {k} (t = {t}): {v} vs CSV {}",
            r[iv]
        );
    }
}

#[test]
fn paper_move_recording_matches_its_csv() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, rrd) = (dir.path().join("run.csv"), dir.path().join("run.rrd"));
    let out = simulate(
        "paper_no_damper.toml",
        &[
            "--csv",
            csv.to_str().unwrap(),
            "--record",
            rrd.to_str().unwrap(),
            "--json",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rb = read_rrd(&rrd).unwrap();
    assert!(rb.truncated.is_none(), "{:?}", rb.truncated);
    assert!(rb.has_blueprint, "the layout travels with the file");
    assert_eq!(
        rb.indexed,
        Some(rb.chunks),
        "the footer indexes every chunk"
    );

    let (head, rows) = read_csv(&csv);
    assert_eq!(rows.len(), 3001);
    for name in ["z", "p1", "p2"] {
        assert_series_eq(&rb, &head, &rows, name);
    }
    // Every CSV column is a series, with its unit in the label, plus p1 - p2.
    for name in head.iter().skip(1) {
        let e = rb
            .entity(&format!("signals/{name}"))
            .unwrap_or_else(|| panic!("signals/{name} missing"));
        assert_eq!(e.scalars.len(), rows.len(), "signals/{name}");
        assert!(e.components.iter().any(|c| c == "SeriesLines:names"));
    }
    let dp = rb.series("signals/p1_minus_p2");
    let (ip1, ip2) = (col(&head, "p1"), col(&head, "p2"));
    for ((_, v), r) in dp.iter().zip(&rows) {
        assert!((v - (r[ip1] - r[ip2])).abs() <= 1e-11 * r[ip1].abs());
    }

    // Controls as series (a point where one changes and at the end of each batch) and the
    // scenario's change as a log entry.
    for c in ["valve_1", "valve_2", "sleeve_deg", "damper", "target"] {
        let s = rb.series(&format!("controls/{c}"));
        assert!(!s.is_empty(), "controls/{c}");
        assert!(
            (s.last().unwrap().0 - 0.3).abs() < 1e-9,
            "controls/{c} reaches the end"
        );
    }
    let target = rb.series("controls/target");
    assert!(
        target.iter().all(|&(_, v)| v == 1.0),
        "the paper's move commands target 1: {target:?}"
    );
    assert_eq!(target[0].0, 0.0);
    let valve_2 = rb.series("controls/valve_2");
    assert!(
        valve_2.iter().all(|&(_, v)| v == 0.0),
        "valve II stays closed"
    );
    let log = &rb.entity("controls/log").unwrap().texts;
    assert_eq!(
        log,
        &vec!["scenario: valve I open, valve II closed, target 1".to_string()]
    );

    // The cutaway: every part's mesh once at the start, built by the renderer's geometry code,
    // and its colour on the timeline only (static data would hide every later colour).
    let scene = hydropos::scene::SceneMeshes::build(&hydropos::model::Params::paper().unwrap());
    for pm in &scene.parts {
        let p = format!("scene/{}", pm.part.name());
        let e = rb.entity(&p).unwrap_or_else(|| panic!("{p} missing"));
        assert!(!e.is_static, "{p}: nothing of a part is static");
        for c in [
            "Mesh3D:vertex_positions",
            "Mesh3D:triangle_indices",
            "Mesh3D:albedo_factor",
        ] {
            assert!(
                e.components.iter().any(|x| x == c),
                "{p}: {c} in {:?}",
                e.components
            );
        }
        assert_eq!(e.component_times["Mesh3D:vertex_positions"], [0.0], "{p}");
        assert_eq!(e.component_times["Mesh3D:albedo_factor"][0], 0.0, "{p}");
    }
    // Every SCENE_DT of simulated time (and at the end): the piston's transform (it moves all
    // through the run) and the chambers' colours (their pressures change); parts at rest get
    // one entry at the start.
    let poses = (0.3 / hydropos::record::scene::SCENE_DT).round() as usize + 1;
    let piston = rb.entity("scene/piston").unwrap();
    assert!(piston
        .components
        .iter()
        .any(|c| c == "Transform3D:translation"));
    assert!(
        piston.rows >= poses / 2 && piston.rows <= poses + 1,
        "piston poses: {} (at most {poses} + 1)",
        piston.rows
    );
    for p in ["scene/oil/chamber1", "scene/oil/chamber2"] {
        let e = rb.entity(p).unwrap();
        assert!(
            e.rows > poses / 2 && e.rows <= 2 * poses + 2,
            "{p}: pose once and a colour per scene step, {} rows",
            e.rows
        );
    }
    // The flow arrows: a set (possibly empty) wherever the flows changed, the first at t = 0.
    let flows = rb.entity("scene/flows").expect("scene/flows");
    for c in ["Arrows3D:vectors", "Arrows3D:origins", "Arrows3D:colors"] {
        assert!(
            flows.components.iter().any(|x| x == c),
            "scene/flows: {c} in {:?}",
            flows.components
        );
    }
    assert!(
        flows.rows > 10 && flows.rows <= poses + 1,
        "scene/flows rows {}",
        flows.rows
    );
    for p in ["scene/sleeve", "scene/damper/spool"] {
        let e = rb.entity(p).unwrap();
        assert!(
            e.components.iter().any(|c| c == "Transform3D:mat3x3"),
            "{p}"
        );
        assert!(e.rows >= 1, "{p}");
    }

    // The documents and the quality factors of the move, at its end.
    let params = &rb.entity("docs/params").unwrap().texts[0];
    assert!(
        params.contains("F_c") && params.contains("[positions]"),
        "{params}"
    );
    let sc = &rb.entity("docs/scenario").unwrap().texts[0];
    assert!(sc.contains("Paper experiment"), "{sc}");
    let q = &json["moves"][0]["factors"];
    for name in [
        "overshoot_pct",
        "setting_time_ms",
        "time_constant_ms",
        "oscillation_pct",
        "deviation_mm",
    ] {
        let s = rb.series(&format!("quality/{name}"));
        assert_eq!(s.len(), 1, "quality/{name}");
        // serde_json's float parsing may be off by one ulp.
        let expect = q[name].as_f64().unwrap();
        assert!(
            (s[0].1 - expect).abs() <= 1e-14 * expect.abs(),
            "quality/{name}: {} vs {expect}",
            s[0].1
        );
        assert!((s[0].0 - 0.3).abs() < 1e-9, "logged when the move ends");
    }
    assert_eq!(rb.entity("quality/log").unwrap().texts.len(), 1);
    // The model's events: the JSON's list as text entries, and one marker each on z [mm].
    let events = json["events"].as_array().unwrap();
    let log = &rb.entity("events/log").unwrap().texts;
    assert_eq!(log.len(), events.len());
    for (e, l) in events.iter().zip(log) {
        let want = format!(
            "{}: {}",
            e["kind"].as_str().unwrap(),
            e["text"].as_str().unwrap()
        );
        assert_eq!(l, &want);
    }
    assert!(
        log.iter().any(|l| l.starts_with("stick: piston sticks")),
        "{log:?}"
    );
    let markers = rb.series("events/markers");
    assert_eq!(markers.len(), events.len());
    let stick = events.iter().find(|e| e["kind"] == "stick").unwrap();
    let (t, z_mm) = *markers
        .iter()
        .find(|m| (m.0 - stick["t"].as_f64().unwrap()).abs() < 2e-9)
        .expect("a marker at the stick");
    assert!(
        (z_mm + 1.195).abs() < 0.01,
        "the stick's marker at z = {z_mm} mm (t = {t})"
    );
}

/// The same file through Rerun's dataframe API (the query engine of the viewer's store).
#[test]
fn the_query_engine_reads_the_recording() {
    use rerun::dataframe::{QueryEngine, QueryExpression};
    use rerun::external::arrow::array::{Array, AsArray};
    use rerun::external::arrow::datatypes::Float64Type;

    let dir = tempfile::tempdir().unwrap();
    let (csv, rrd) = (dir.path().join("run.csv"), dir.path().join("run.rrd"));
    let out = simulate(
        "paper_damper.toml",
        &[
            "--duration",
            "0.05",
            "--csv",
            csv.to_str().unwrap(),
            "--record",
            rrd.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (head, rows) = read_csv(&csv);
    let engines = QueryEngine::from_rrd_filepath(&rerun::ChunkStoreConfig::DEFAULT, &rrd).unwrap();
    let engine = engines
        .iter()
        .find(|(id, _)| !id.is_blueprint())
        .map(|(_, e)| e)
        .unwrap();
    let query = QueryExpression {
        filtered_index: Some(rerun::TimelineName::from("sim_time")),
        ..Default::default()
    };
    for name in ["z", "p1", "p2", "p_a"] {
        let column = format!("/signals/{name}:Scalars:scalars");
        let mut values = Vec::new();
        for batch in engine.query(query.clone()).batch_iter() {
            let Some(c) = batch.column_by_name(&column) else {
                panic!("{column} not in {:?}", batch.schema());
            };
            let list = c.as_list::<i32>();
            for i in 0..list.len() {
                if list.is_valid(i) {
                    values.push(list.value(i).as_primitive::<Float64Type>().value(0));
                }
            }
        }
        let ic = col(&head, name);
        assert_eq!(values.len(), rows.len(), "{column}");
        for (v, r) in values.iter().zip(&rows) {
            assert!(
                (v - r[ic]).abs() <= 1e-11 * r[ic].abs(),
                "{column}: {v} vs {}",
                r[ic]
            );
        }
    }
}

/// What the viewer draws: Rerun's latest-at query (the one its views run) of the chambers'
/// colour at t = 0, 0.05 and 0.3 s is the window's colour (the same colour map) of p1 and p2 at
/// the pose it comes from, a time on the timeline, not static data.
#[test]
fn a_latest_at_query_finds_the_chambers_coloured_by_their_pressure() {
    chambers_coloured_as_the_window(hydropos::scene::PressureColours::Absolute);
}

/// Issue 25, item 3: `--pressure-colours difference` records the oil in the difference
/// colours (the clips' span: the chambers' mean ± a tenth of the supply), says so in
/// `controls/log`, and p1 above p2 reads as chamber 1 redder than chamber 2.
#[test]
fn a_recording_keeps_the_difference_colours() {
    chambers_coloured_as_the_window(hydropos::scene::PressureColours::Difference);
}

/// The paper's move without the damper recorded to `rrd` in the colours named `colours`.
fn record_in_colours(rrd: &Path, colours: &str) -> Output {
    simulate(
        "paper_no_damper.toml",
        &[
            "--record",
            rrd.to_str().unwrap(),
            "--pressure-colours",
            colours,
        ],
    )
}

fn chambers_coloured_as_the_window(colours: hydropos::scene::PressureColours) {
    use hydropos::scene::{PressureColours, PressureMap};
    use rerun::dataframe::external::re_chunk_store::{ChunkTrackingMode, LatestAtQuery};
    use rerun::dataframe::{EntityPath, QueryEngine, TimeInt, TimelineName};

    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let out = record_in_colours(&rrd, colours.name());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let log = read_rrd(&rrd).unwrap();
    let said = log
        .entity("controls/log")
        .map(|e| {
            e.texts
                .iter()
                .any(|t| t.contains("pressure colours: difference"))
        })
        .unwrap_or(false);
    assert_eq!(
        said,
        colours == PressureColours::Difference,
        "controls/log names the difference colours when they are shown"
    );
    let engines = QueryEngine::from_rrd_filepath(&rerun::ChunkStoreConfig::DEFAULT, &rrd).unwrap();
    let engine = engines
        .iter()
        .find(|(id, _)| !id.is_blueprint())
        .map(|(_, e)| e)
        .unwrap();
    let guard = engine.engine.read();
    let cache = guard.cache();
    let albedo = rerun::Mesh3D::descriptor_albedo_factor().component;
    let scalars = rerun::Scalars::descriptor_scalars().component;
    let at =
        |t_ns: i64| LatestAtQuery::new(TimelineName::from("sim_time"), TimeInt::new_temporal(t_ns));

    // The window's colour map, from the parameters the run used (a clip's fixed span for
    // the difference colours).
    let scene = hydropos::scene::SceneMeshes::build(&hydropos::model::Params::paper().unwrap());
    let (p_z, p0) = (scene.layout.p_z, scene.layout.p0);
    let window_colour = |p: f64, p1: f64, p2: f64| {
        let map = match colours {
            PressureColours::Absolute => PressureMap::for_supply(p_z, p0),
            PressureColours::Difference => PressureMap::clip_difference(p_z, p0, p1, p2),
        };
        let c = map.linear(p);
        hydropos::palette::recording::rgba([c[0], c[1], c[2], 1.0])
    };
    let mut seen = Vec::new();
    let mut redder_where_higher = 0;
    for t in [0.0, 0.05, 0.3] {
        let t_ns = (t * 1e9_f64).round() as i64;
        let mut at_pose = Vec::new();
        for part in ["oil/chamber1", "oil/chamber2"] {
            let entity = EntityPath::from(format!("scene/{part}"));
            let r = cache.latest_at(ChunkTrackingMode::Ignore, &at(t_ns), &entity, [albedo]);
            let colour = r
                .component_mono::<rerun::components::AlbedoFactor>(albedo)
                .unwrap_or_else(|| panic!("{entity} has no colour at t = {t}"));
            let (t_pose, _) = r.max_index();
            assert!(
                !t_pose.is_static(),
                "{entity}: the colour at t = {t} is static data, the same at every time"
            );
            assert!(t_pose.as_i64() <= t_ns);
            // The pressures at the pose the colour was logged with (a sample of the grid).
            let p = |signal: &str| {
                let sig = EntityPath::from(format!("signals/{signal}"));
                let rp = cache.latest_at(
                    ChunkTrackingMode::Ignore,
                    &at(t_pose.as_i64()),
                    &sig,
                    [scalars],
                );
                assert_eq!(rp.max_index().0, t_pose, "{sig} has a sample at the pose");
                rp.component_mono::<rerun::components::Scalar>(scalars)
                    .unwrap()
                    .0
                     .0
            };
            at_pose.push((entity, colour.0, p("p1"), p("p2")));
        }
        for (k, (entity, colour, p1, p2)) in at_pose.iter().enumerate() {
            let p = if k == 0 { *p1 } else { *p2 };
            assert_eq!(
                *colour,
                window_colour(p, *p1, *p2),
                "{entity} at t = {t}: colour vs the window's colour of {p} Pa"
            );
            seen.push(*colour);
        }
        // red above the mean, blue below it
        let rb = |c: rerun::datatypes::Rgba32| {
            let [r, _, b, _] = c.to_array();
            (i32::from(r), i32::from(b))
        };
        let (c1, c2) = (rb(at_pose[0].1), rb(at_pose[1].1));
        let (p1, p2) = (at_pose[0].2, at_pose[0].3);
        if (p1 - p2).abs() > 0.05 * (p0 - p_z) {
            let (hi, lo) = if p1 > p2 { (c1, c2) } else { (c2, c1) };
            if hi.0 - hi.1 > lo.0 - lo.1 {
                redder_where_higher += 1;
            }
        }
    }
    // The move changes the pressures, so the oil's colours change over time.
    assert_ne!(seen[0], seen[2], "chamber 1 at 0 and 0.05 s");
    assert_ne!(seen[1], seen[3], "chamber 2 at 0 and 0.05 s");
    if colours == PressureColours::Difference {
        assert!(
            redder_where_higher >= 1,
            "the chamber at the higher pressure is the redder one"
        );
    }
}

fn spawn_long_recording(rrd: &Path) -> std::process::Child {
    exe()
        .args([
            "simulate",
            "--scenario",
            &scenario("tour_all_positions.toml"),
            "--duration",
            "30",
            "--record",
            rrd.to_str().unwrap(),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until the file holds more than `bytes` (the meshes and documents alone take about
/// 0.9 MB).
fn wait_for_growth(rrd: &Path, bytes: u64) {
    let start = Instant::now();
    while std::fs::metadata(rrd).map_or(0, |m| m.len()) <= bytes {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the recording did not grow"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The samples of signals/z start at 0 and follow the 1e-4 s grid without a gap.
fn assert_contiguous(rb: &Readback) -> f64 {
    let z = rb.series("signals/z");
    assert!(z.len() > 100, "{} samples", z.len());
    for (k, (t, _)) in z.iter().enumerate() {
        assert!((t - k as f64 * 1e-4).abs() < 1e-9, "sample {k} at t = {t}");
    }
    z.last().unwrap().0
}

#[test]
fn a_killed_run_leaves_a_readable_recording() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("killed.rrd");
    let mut child = spawn_long_recording(&rrd);
    wait_for_growth(&rrd, 2_500_000);
    child.kill().unwrap();
    child.wait().unwrap();
    let rb = read_rrd(&rrd).unwrap();
    let t_end = assert_contiguous(&rb);
    assert!(
        t_end < 30.0,
        "killed part way, yet recorded up to {t_end} s"
    );
    assert!(rb.entity("docs/params").is_some());
    eprintln!(
        "killed run: readable up to t = {t_end} s ({:?})",
        rb.truncated
    );
}

#[test]
fn ctrl_c_flushes_and_closes_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("interrupted.rrd");
    let child = spawn_long_recording(&rrd);
    wait_for_growth(&rrd, 2_000_000);
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    let err = text(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("interrupted (Ctrl-C or SIGTERM)"), "{err}");
    assert!(err.contains("recording: `"), "{err}");
    let rb = read_rrd(&rrd).unwrap();
    assert!(rb.truncated.is_none(), "closed cleanly: {:?}", rb.truncated);
    let t_end = assert_contiguous(&rb);
    assert!(t_end < 30.0);
}

/// `simulate --record FILE` of the paper's move is refused before the run starts, with a
/// message naming the file and saying `why`.
fn record_refused_before_the_run(file: &str, why: &str) {
    let out = simulate("paper_no_damper.toml", &["--record", file]);
    let err = text(&out.stderr);
    assert!(!out.status.success());
    // (`--record` when the output check refuses it, `the recording` when creating it fails)
    assert!(
        err.contains("cannot write") && err.contains(&format!("`{file}`")) && err.contains(why),
        "{err}"
    );
    assert!(out.stdout.is_empty(), "the run must not start");
}

#[test]
fn an_unwritable_destination_is_refused_before_the_run() {
    record_refused_before_the_run("/nonexistent-folder/run.rrd", "does not exist");
}

#[test]
fn a_viewer_that_is_not_listening_is_reported_before_the_run() {
    // A port that was free a moment ago.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("never.rrd");
    let out = simulate(
        "paper_no_damper.toml",
        &[
            "--connect",
            &format!("127.0.0.1:{port}"),
            "--record",
            rrd.to_str().unwrap(),
        ],
    );
    assert!(!rrd.exists(), "no empty recording is left behind");
    let err = text(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains(&format!("no Rerun viewer is listening at 127.0.0.1:{port}"))
            && err.contains("pip install rerun-sdk==0.36.3"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn spawn_without_a_viewer_says_how_to_install_one() {
    // Some other program on the viewer's default port (this test, or whoever holds it): the
    // spawned viewer gets a port of its own, so it is not taken for a viewer.
    let _squatter = std::net::TcpListener::bind(("127.0.0.1", hydropos::record::DEFAULT_PORT));
    let empty = tempfile::tempdir().unwrap();
    let out = exe()
        .env("PATH", empty.path())
        .args([
            "simulate",
            "--scenario",
            &scenario("paper_no_damper.toml"),
            "--spawn",
        ])
        .output()
        .unwrap();
    let err = text(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("cannot start the Rerun viewer")
            && err.contains("pip install rerun-sdk==0.36.3"),
        "{err}"
    );
}

#[test]
fn record_without_a_file_writes_into_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let sc = dir.path().join("short move.toml");
    std::fs::copy(scenario("move_3_to_2.toml"), &sc).unwrap();
    let out = exe()
        .current_dir(dir.path())
        .args([
            "simulate",
            "--scenario",
            sc.to_str().unwrap(),
            "--duration",
            "0.02",
            "--record",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let files: Vec<PathBuf> = std::fs::read_dir(dir.path().join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(files.len(), 1, "{files:?}");
    let name = files[0].file_name().unwrap().to_string_lossy().to_string();
    assert!(
        name.starts_with("short_move-") && name.ends_with("Z.rrd"),
        "{name}"
    );
    assert!(text(&out.stderr).contains(&name));
    assert_eq!(read_rrd(&files[0]).unwrap().series("signals/z").len(), 201);
}

#[test]
fn a_full_disk_is_reported_before_the_run() {
    record_refused_before_the_run("/dev/full", "No space left on device");
}

/// The latest value of a series at `t` (of the rows at one instant, the last logged).
fn latest_at(s: &[(f64, f64)], t: f64) -> Option<f64> {
    s.iter().rev().find(|(ts, _)| *ts <= t + 1e-12).map(|p| p.1)
}

#[test]
fn control_changes_are_steps_and_log_entries() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("tour.rrd");
    let out = simulate(
        "tour_all_positions.toml",
        &["--record", rrd.to_str().unwrap()],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let rb = read_rrd(&rrd).unwrap();
    let target = rb.series("controls/target");
    let sleeve = rb.series("controls/sleeve_deg");
    // Far fewer points than samples, yet the right value at every sample time.
    assert!(target.len() < 100, "{} points", target.len());
    // One point per instant: the viewer would average points that share one.
    for s in [target, sleeve] {
        assert!(s.windows(2).all(|w| w[0].0 < w[1].0), "{s:?}");
    }
    for k in 0..=12_000 {
        let t = k as f64 * 1e-4;
        // The sample at an event's instant still shows the controls before it.
        let (want_target, want_sleeve) = match t {
            t if t < 0.3 + 1e-9 => (1.0, 0.0),
            t if t < 0.6 + 1e-9 => (4.0, 90.0),
            t if t < 0.9 + 1e-9 => (2.0, 90.0),
            _ => (3.0, 0.0),
        };
        assert_eq!(latest_at(target, t), Some(want_target), "target at t = {t}");
        assert_eq!(latest_at(sleeve, t), Some(want_sleeve), "sleeve at t = {t}");
    }
    let log = &rb.entity("controls/log").unwrap().texts;
    assert_eq!(
        log,
        &vec![
            "scenario: valve I open, valve II closed, target 1".to_string(),
            "scenario: valve I closed, valve II open, sleeve 90 deg, target 4".to_string(),
            "scenario: valve I open, valve II closed, target 2".to_string(),
            "scenario: valve I closed, valve II open, sleeve 0 deg, target 3".to_string(),
        ]
    );
    // Four moves, each with its factors at its end.
    assert_eq!(rb.series("quality/overshoot_pct").len(), 4);
    assert_eq!(rb.entity("quality/log").unwrap().texts.len(), 4);
}

/// Live streaming into a real Rerun gRPC server (`rerun --port P --save FILE`, headless).
/// Needs the Rerun CLI of the same version: `RERUN_BIN`, else `rerun` on PATH (what
/// `pip install rerun-sdk==0.36.3` installs; scripts/test installs it). Ignored unless asked
/// for (`--include-ignored`); without a viewer it fails.
#[test]
#[ignore = "needs the Rerun viewer"]
fn connect_streams_the_run_to_a_running_viewer() {
    let on_path = std::env::var_os("PATH").and_then(|p| {
        std::env::split_paths(&p)
            .map(|d| d.join("rerun"))
            .find(|f| f.is_file())
    });
    let bin = match (std::env::var("RERUN_BIN"), on_path) {
        (Ok(b), _) => b,
        (Err(_), Some(p)) => p.to_string_lossy().into_owned(),
        (Err(_), None) => {
            panic!(
                "no Rerun viewer: set RERUN_BIN or put `rerun` on PATH \
                 (pip install rerun-sdk==0.36.3; scripts/test installs it)"
            );
        }
    };
    let dir = tempfile::tempdir().unwrap();
    let (live, saved) = (dir.path().join("live.rrd"), dir.path().join("saved.rrd"));
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    // In a process group of its own: pip's `rerun` is a Python wrapper around the viewer's
    // binary, and the signal must reach both.
    let server = {
        use std::os::unix::process::CommandExt;
        Command::new(&bin)
            .args([
                "--port",
                &port.to_string(),
                "--save",
                live.to_str().unwrap(),
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .process_group(0)
            .spawn()
            .unwrap_or_else(|e| panic!("RERUN_BIN={bin}: {e}"))
    };
    let start = Instant::now();
    while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "the server did not listen"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = simulate(
        "paper_no_damper.toml",
        &[
            "--connect",
            &format!("127.0.0.1:{port}"),
            "--record",
            saved.to_str().unwrap(),
        ],
    );
    // SIGTERM makes the server close its file (SIGINT would do too, but a test run started
    // in the background by a shell inherits SIGINT ignored).
    // `--` before the group's negative id: without it some kill(1)s read `-N` as an option
    Command::new("kill")
        .args(["-s", "TERM", "--", &format!("-{}", server.id())])
        .status()
        .unwrap();
    let _ = server.wait_with_output();
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains(&format!("streamed to the viewer at 127.0.0.1:{port}")));
    let (a, b) = (read_rrd(&live).unwrap(), read_rrd(&saved).unwrap());
    for name in ["signals/z", "signals/p1", "signals/p2"] {
        assert_eq!(a.series(name).len(), 3001, "{name} streamed");
        assert_eq!(a.series(name), b.series(name), "{name}: streamed = saved");
    }
    assert!(a.entity("scene/piston").is_some() && a.entity("docs/params").is_some());
}

/// The recording carries the modes along the run (issue 22): each tracked oscillating mode's
/// frequency and ζ a millisecond, equal to `hydropos modes --at t`, and the pole map at the
/// end, laid out in the blueprint's tabs.
#[test]
fn the_recording_carries_the_modes_along_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let out = simulate("paper_no_damper.toml", &["--record", rrd.to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let rb = read_rrd(&rrd).unwrap();
    let freq: Vec<&String> = rb
        .entities
        .keys()
        .filter(|k| k.starts_with("modes/freq_hz/"))
        .collect();
    assert!(
        freq.iter().any(|k| k.contains("chambers")),
        "a chamber mode's series: {freq:?}"
    );
    for k in &freq {
        let zeta = k.replace("freq_hz", "zeta");
        assert_eq!(
            rb.series(k).len(),
            rb.series(&zeta).len(),
            "{k} and {zeta} side by side"
        );
    }
    // at 100 ms every oscillating mode `modes --at` lists is in a series, at that instant
    let o = run(&[
        "modes",
        "--scenario",
        &scenario("paper_no_damper.toml"),
        "--at",
        "0.1",
        "--json",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let at_100: Vec<f64> = freq
        .iter()
        .filter_map(|k| {
            rb.series(k)
                .iter()
                .find(|(t, _)| (t - 0.1).abs() < 1e-9)
                .map(|p| p.1)
        })
        .collect();
    let listed: Vec<f64> = v["modes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["freq_hz"].as_f64().unwrap())
        .filter(|f| *f > 0.0)
        .collect();
    assert_eq!(at_100.len(), listed.len(), "{at_100:?} vs {listed:?}");
    for f in &listed {
        assert!(
            at_100.iter().any(|g| (g - f).abs() <= 1e-9 * f),
            "{f} Hz not recorded at 0.1 s: {at_100:?}"
        );
    }
    // the chamber modes along the whole run: one point a millisecond
    let longest = freq.iter().map(|k| rb.series(k).len()).max().unwrap();
    assert!(longest >= 290, "{longest} points");
    let map = rb
        .entity("modes/pole_map")
        .expect("the pole map at the end");
    assert!(
        map.components.iter().any(|c| c.contains("positions")),
        "{:?}",
        map.components
    );
}

/// A colour mode that does not exist is refused before anything is written.
#[test]
fn an_unknown_pressure_colour_mode_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("run.rrd");
    let out = record_in_colours(&rrd, "relative");
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(
        err.contains("--pressure-colours `relative`") && err.contains("absolute, difference"),
        "{err}"
    );
    assert!(!rrd.exists(), "nothing is written");
}
