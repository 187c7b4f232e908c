//! `hydropos render`: simulate a scenario and render frames off-screen to PNG files, with the
//! same scene renderer as the window and no window or display.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;

use super::common::{progress_bar, ParamArgs};
use crate::record::Recorder;
use crate::render::{Headless, RenderStyle};
use crate::scenario::moves::{MoveTracker, FINE_DT};
use crate::scenario::play::Player;
use crate::scenario::run::GridSampler;
use crate::scenario::Scenario;
use crate::scene::{CameraPreset, SceneMeshes, SceneState};
use crate::sim::{SimConfig, Simulation, Snapshot, StepView};

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Scenario file (TOML), e.g. assets/scenarios/paper_no_damper.toml.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// Output: a folder for numbered frames (frame_00000.png, ...), or with --at a .png file.
    #[arg(long, value_name = "DIR|FILE.png")]
    pub out: PathBuf,
    /// Render one still at this simulated time [s] instead of the whole run.
    #[arg(long, value_name = "T")]
    pub at: Option<f64>,
    /// Frames per second of wall-clock playback.
    #[arg(long, value_name = "N", default_value_t = 30.0)]
    pub fps: f64,
    /// Simulated seconds per wall-clock second (0.01 = 100x slow motion).
    #[arg(long, value_name = "X", default_value_t = 0.05)]
    pub time_scale: f64,
    /// Picture size in pixels.
    #[arg(long, value_name = "WxH", default_value = "1280x720")]
    pub size: String,
    /// Camera preset: section, isometric or damper.
    #[arg(long, value_name = "NAME", default_value = "section")]
    pub camera: String,
    /// Light background instead of dark.
    #[arg(long)]
    pub light: bool,
    #[command(flatten)]
    pub params: ParamArgs,
    #[command(flatten)]
    pub rec: super::record::RecordArgs,
}

/// Parses `WxH`.
pub fn parse_size(s: &str) -> anyhow::Result<[u32; 2]> {
    let bad = || {
        anyhow::anyhow!("--size `{s}` is not allowed: write WIDTHxHEIGHT in pixels, each 1 to 8192, e.g. 1280x720")
    };
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if !(1..=8192).contains(&w) || !(1..=8192).contains(&h) {
        return Err(bad());
    }
    Ok([w, h])
}

fn parse_camera(s: &str) -> anyhow::Result<CameraPreset> {
    CameraPreset::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = CameraPreset::ALL.iter().map(|p| p.name()).collect();
        anyhow::anyhow!(
            "--camera `{s}` is not a preset; allowed: {}",
            names.join(", ")
        )
    })
}

pub fn run(a: RenderArgs) -> anyhow::Result<()> {
    let size = parse_size(&a.size)?;
    let preset = parse_camera(&a.camera)?;
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 1000.0) {
        bail!("--fps {} is not allowed: a number in (0, 1000]", a.fps);
    }
    if !(a.time_scale.is_finite() && a.time_scale > 0.0 && a.time_scale <= 100.0) {
        bail!(
            "--time-scale {} is not allowed: a number in (0, 100]",
            a.time_scale
        );
    }
    let params = a.params.load()?;
    let scenario = Scenario::load(&a.scenario)?;
    if let Some(t) = a.at {
        if !(t.is_finite() && t >= 0.0 && t <= scenario.duration) {
            bail!(
                "--at {t} s is not allowed: a time in [0, {}] s, the scenario's duration",
                scenario.duration
            );
        }
    }
    let scene = std::sync::Arc::new(SceneMeshes::build(&params));
    let camera = scene.camera(preset);
    let style = if a.light {
        RenderStyle::light()
    } else {
        RenderStyle::dark()
    };
    let mut gpu = Headless::new(&scene)?;
    let stem = a
        .scenario
        .file_stem()
        .map_or("render".into(), |s| s.to_string_lossy());
    let mut recorder = a
        .rec
        .start(&params, Some(&scenario), &stem, Some(scene.clone()))?;
    let mut player = Player::new(scenario);
    let mut sim = player.start(params, SimConfig::default())?;
    // The recording samples the run on the CSV's grid, whatever the frame rate.
    let model = sim.model().clone();
    let mut grid = GridSampler::new(1e-4, player.scenario.duration);
    let mut controls = *sim.controls();
    // The recording gets each move's quality factors as the move ends.
    let move_params = sim.params().clone();
    let mut tracker = MoveTracker::new(
        sim.controls().target(),
        GridSampler::new(FINE_DT, player.scenario.duration),
    );
    let mut observe = |v: &StepView| {
        let Some(r) = recorder.as_mut() else { return };
        let now = v.controls.target();
        if now != tracker.commanded() {
            let z = v.state_at(v.t0()).z;
            if let Some(m) = tracker.controls_changed(now, v.t0(), z, &move_params) {
                r.move_ended(&m);
            }
        }
        tracker.feed(v);
        grid.feed(v, &mut |t, x| {
            if *v.controls != controls {
                r.control_change(t, &controls, v.controls, "scenario");
                controls = *v.controls;
            }
            r.sample(&Snapshot::new(&model, t, *x, *v.controls, v.friction));
        });
    };

    if let Some(t) = a.at {
        player.advance_to(&mut sim, t, &mut observe)?;
        let state = SceneState::from_snapshot(&scene, &sim.snapshot());
        let img = gpu.render(&state, &camera, size, &style)?;
        save_png(&img, &a.out)?;
        end_recording(recorder, &mut tracker, &sim);
        eprintln!(
            "wrote {} (t = {:.4} s, {}x{}, {})",
            a.out.display(),
            sim.time(),
            size[0],
            size[1],
            gpu.adapter_info.name
        );
        return Ok(());
    }

    std::fs::create_dir_all(&a.out).with_context(|| {
        format!(
            "cannot create the output folder `{}`; choose a writable path",
            a.out.display()
        )
    })?;
    let dt = a.time_scale / a.fps;
    let duration = player.scenario.duration;
    // the last frame lands on the duration when dt divides it (0.3 / 0.1 is 2.999...)
    let frames = (duration / dt + 1e-9).floor() as u64 + 1;
    // Ctrl-C ends the sequence after the frame being drawn: the frames so far and the
    // recording (flushed and closed) stay usable.
    super::record::catch_interrupt();
    let progress = progress_bar(frames, "rendering frame {pos}/{len}");
    let mut written = 0;
    for k in 0..frames {
        if super::record::interrupted() {
            break;
        }
        let t = (k as f64 * dt).min(duration);
        player.advance_to(&mut sim, t, &mut observe)?;
        let state = SceneState::from_snapshot(&scene, &sim.snapshot());
        let img = gpu.render(&state, &camera, size, &style)?;
        save_png(&img, &a.out.join(format!("frame_{k:05}.png")))?;
        written += 1;
        progress.set_position(written);
    }
    progress.finish_and_clear();
    end_recording(recorder, &mut tracker, &sim);
    if written < frames {
        let kept = match written {
            0 => "no frames".to_string(),
            n => format!("frame_00000.png .. frame_{:05}.png", n - 1),
        };
        bail!(
            "interrupted (Ctrl-C) after {written} of {frames} frames (t = {:.4} s); `{}` holds {kept}",
            sim.time(),
            a.out.display(),
        );
    }
    eprintln!(
        "wrote {frames} frames to {} ({:.4} s simulated per frame, {}x{}, {})",
        a.out.display(),
        dt,
        size[0],
        size[1],
        gpu.adapter_info.name
    );
    Ok(())
}

/// Writes a PNG, naming the file in the error.
pub fn save_png(img: &image::RgbaImage, path: &Path) -> anyhow::Result<()> {
    img.save_with_format(path, image::ImageFormat::Png)
        .with_context(|| {
            format!(
                "cannot write the PNG file `{}`; choose a path in a writable folder",
                path.display()
            )
        })
}

/// Ends the move in progress (its factors go into the recording) and closes the recording.
fn end_recording(recorder: Option<Recorder>, tracker: &mut MoveTracker, sim: &Simulation) {
    if let Some(mut r) = recorder {
        if let Some(m) = tracker.finish(sim.time(), sim.state().z, sim.params()) {
            r.move_ended(&m);
        }
        super::record::report(&r.finish(), sim.time());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_and_cameras_are_validated() {
        assert_eq!(parse_size("320x180").unwrap(), [320, 180]);
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("12").is_err());
        assert!(parse_size("axb").is_err());
        assert!(parse_camera("isometric").is_ok());
        let e = parse_camera("top").unwrap_err().to_string();
        assert!(e.contains("section, isometric, damper"));
    }
}
