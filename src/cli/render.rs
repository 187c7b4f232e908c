//! `hydropos render`: simulate a scenario and render frames off-screen to PNG files, with the
//! same scene renderer as the window and no window or display.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;

use super::common::{escape_controls, progress_bar, ParamArgs};
use hydropos_core::limits;
use hydropos_core::outputs::{self, Format, OutputPlan};
use hydropos_core::run::{on_sample, Fanout, Log, Runner};
use hydropos_core::scenario::Scenario;
use hydropos_core::sim::SimConfig;
use hydropos_record::Recorder;
use hydropos_render::overlay::{self, Overlay};
use hydropos_render::video::{self, frame_count, VideoEncoder, VideoFormat};
use hydropos_render::{Headless, RenderStyle};
use hydropos_scene::colormap::PressureMap;
use hydropos_scene::{CameraPreset, PressureColours, SceneMeshes, SceneState};

#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Scenario file (TOML), e.g. assets/scenarios/paper_no_damper.toml.
    #[arg(long, value_name = "FILE")]
    pub scenario: PathBuf,
    /// Output: a folder for numbered frames (frame_00000.png, ...), or with --at a .png file.
    #[arg(long, value_name = "DIR|FILE.png", required_unless_present = "video")]
    pub out: Option<PathBuf>,
    /// Output: one clip of the whole run instead of frames: .gif (built in), .mp4 or .webm
    /// (through the system's ffmpeg).
    #[arg(long, value_name = "FILE.gif|FILE.mp4|FILE.webm", conflicts_with_all = ["out", "at"])]
    pub video: Option<PathBuf>,
    /// Draw the time, the playback speed, the pressure legend, the caption and a strip of z
    /// and p1 - p2 over each picture.
    #[arg(long)]
    pub overlay: bool,
    /// Render one still at this simulated time (s) instead of the whole run.
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub at: Option<f64>,
    /// Frames per second of wall-clock playback.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 30.0,
        allow_negative_numbers = true
    )]
    pub fps: f64,
    /// Simulated seconds per wall-clock second (0.01 = 100x slow motion; 1e-4 to 100).
    #[arg(
        long,
        value_name = "X",
        default_value_t = 0.05,
        allow_negative_numbers = true
    )]
    pub time_scale: f64,
    /// The most frames a sequence may have (a guard against a slip of --time-scale or --fps).
    #[arg(long, value_name = "N", default_value_t = limits::MAX_FRAMES)]
    pub max_frames: u64,
    /// Picture size in pixels.
    #[arg(long, value_name = "WxH", default_value = "1280x720")]
    pub size: String,
    /// Camera preset: section, isometric or damper.
    #[arg(long, value_name = "NAME", default_value = "section")]
    pub camera: String,
    /// Pressure colours: absolute (tank to supply on viridis) or difference (relative to the
    /// chambers' mean on a diverging map, ± a tenth of the supply pressure: p1 > p2 at a
    /// glance).
    #[arg(long, value_name = "NAME", default_value = "absolute")]
    pub pressure_colours: String,
    /// Light background instead of dark.
    #[arg(long)]
    pub light: bool,
    /// Multisampling: 4 (smooth edges) or 1 (none: what the window draws on a software
    /// rasteriser, to compare a picture with the window's pixel for pixel). Default: 4 for a
    /// still (`--at`); for frames and clips as the window has it, 4 on a GPU and 1 on a
    /// software rasteriser, where 4 triples a frame's cost.
    #[arg(long, value_name = "N")]
    pub samples: Option<u32>,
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

pub fn parse_pressure_colours(s: &str) -> anyhow::Result<PressureColours> {
    PressureColours::from_name(s).ok_or_else(|| {
        let names: Vec<&str> = PressureColours::ALL.iter().map(|c| c.name()).collect();
        anyhow::anyhow!(
            "--pressure-colours `{s}` is not allowed; allowed: {}",
            names.join(", ")
        )
    })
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

/// Where the pictures of a sequence go.
enum Sink {
    Folder(PathBuf),
    Video(PathBuf, VideoEncoder),
}

/// Why a render ended before its last frame: its failure, else an interrupt.
fn why_stopped(failure: &Option<anyhow::Error>) -> String {
    match failure {
        Some(e) => format!("{e:#}"),
        None => hydropos_core::interrupt::INTERRUPTED.to_string(),
    }
}

pub fn run(a: RenderArgs) -> anyhow::Result<()> {
    let size = parse_size(&a.size)?;
    if let Some(n) = a.samples.filter(|n| !matches!(n, 1 | 4)) {
        bail!("--samples {n} is not allowed: 1 (no multisampling) or 4");
    }
    let preset = parse_camera(&a.camera)?;
    let colours = parse_pressure_colours(&a.pressure_colours)?;
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 1000.0) {
        bail!("--fps {} is not allowed: a number in (0, 1000]", a.fps);
    }
    limits::time_scale(a.time_scale)?;
    let format = match &a.video {
        Some(v) => {
            let f = VideoFormat::from_path(v).map_err(anyhow::Error::msg)?;
            if f.needs_ffmpeg() {
                video::check_ffmpeg()
                    .map_err(|e| anyhow::anyhow!("--video `{}`: {e}", v.display()))?;
            }
            if f == VideoFormat::Gif && (size[0] > 65535 || size[1] > 65535) {
                bail!("--size: a GIF is at most 65535 pixels a side");
            }
            Some(f)
        }
        None => None,
    };
    let params = a.params.load()?;
    let scenario = Scenario::load(&a.scenario)?;
    let mut plan = OutputPlan::new();
    plan.input("--scenario", &a.scenario);
    if let Some(p) = &a.params.params {
        plan.input("--params", p);
    }
    if let Some(t) = a.at {
        if !(t.is_finite() && t >= 0.0 && t <= scenario.duration) {
            bail!(
                "--at {t} s is not allowed: a time in [0, {}] s, the scenario's duration",
                scenario.duration
            );
        }
    } else {
        let frames = frame_count(scenario.duration, a.time_scale / a.fps);
        limits::frames(frames, a.fps, a.time_scale, a.max_frames)?;
    }
    match (&a.video, &a.out) {
        (Some(v), _) => {
            plan.output("--video", v, Format::CLIP);
        }
        (None, Some(out)) if a.at.is_some() => {
            plan.output("--out", out, Format::PNG);
        }
        (None, Some(out)) => {
            plan.frame_folder("--out", out);
        }
        (None, None) => bail!("--out or --video is needed: where the pictures go"),
    }
    a.rec.plan(&mut plan);
    // Nothing is created before every output was checked against the inputs and each other.
    plan.check()?;
    let scene = std::sync::Arc::new(SceneMeshes::build(&params));
    let camera = scene.camera(preset);
    let style = if a.light {
        RenderStyle::light()
    } else {
        RenderStyle::dark()
    };
    let mut painter = if a.overlay {
        let (p_z, p0) = (scene.layout.p_z, scene.layout.p0);
        let map = match colours {
            PressureColours::Absolute => PressureMap::for_supply(p_z, p0),
            // the legend counts from the mean: which mean does not matter
            PressureColours::Difference => PressureMap::clip_difference(p_z, p0, 0.0, 0.0),
        };
        Some(strip_and_captions(&params, &scenario, a.time_scale, map)?.painter())
    } else {
        None
    };
    let mut gpu = match (a.samples, a.at) {
        (Some(n), _) => Headless::with_samples(&scene, n)?,
        (None, Some(_)) => Headless::with_samples(&scene, hydropos_render::SAMPLES)?,
        (None, None) => Headless::for_sequence(&scene)?,
    };
    let drawn_by = format!(
        "{}, {}",
        gpu.adapter_info.name,
        match gpu.samples() {
            1 => "no multisampling".to_string(),
            n => format!("{n}× multisampling"),
        }
    );
    let stem = a
        .scenario
        .file_stem()
        .map_or("render".into(), |s| s.to_string_lossy());
    let mut recorder = a.rec.start(
        &params,
        Some(&scenario),
        &stem,
        Some(scene.clone()),
        colours,
    )?;
    // The recording samples the run on the CSV's grid, whatever the frame rate.
    let sample_dt = recorder.as_ref().map(|_| 1e-4);
    let mut runner = Runner::for_scenario(params, &scenario, SimConfig::default(), sample_dt)?;
    let mut picture = |runner: &Runner| -> anyhow::Result<image::RgbImage> {
        let state = SceneState::in_colours(&scene, &runner.snapshot(), colours, true);
        Ok(overlay::frame(
            &mut gpu,
            &state,
            &camera,
            size,
            &style,
            painter.as_mut(),
            runner.time(),
        )?)
    };

    let duration = scenario.duration;
    if let (Some(t), Some(out)) = (a.at, &a.out) {
        let drawn = runner
            .advance_to(t, None, &mut recorder.as_mut())
            .map_err(anyhow::Error::from)
            .and_then(|_| picture(&runner))
            .and_then(|img| save_png_rgb(&img, out, "--out"));
        let problem = end_recording(recorder, &mut runner, drawn.is_ok(), duration);
        drawn?;
        if let Some(p) = problem {
            bail!("{p}");
        }
        eprintln!(
            "wrote {} (t = {:.4} s, {}x{}, {})",
            out.display(),
            runner.time(),
            size[0],
            size[1],
            gpu.adapter_info.name
        );
        return Ok(());
    }

    let dt = a.time_scale / a.fps;
    let frames = frame_count(duration, dt);
    let mut made_folder = false;
    let mut sink = match (&a.video, format, &a.out) {
        (Some(path), Some(format), _) => Sink::Video(
            path.clone(),
            VideoEncoder::start(format, size, a.fps, outputs::temp_for("--video", path)?)
                .with_context(|| {
                    format!(
                        "starting the {} encoder for `{}`",
                        format.name(),
                        path.display()
                    )
                })?,
        ),
        (_, _, Some(out)) => {
            made_folder = !out.exists();
            std::fs::create_dir_all(out).with_context(|| {
                format!(
                    "cannot create the output folder `{}`; choose a writable path",
                    out.display()
                )
            })?;
            Sink::Folder(out.clone())
        }
        _ => bail!("--out or --video is needed: where the pictures go"),
    };
    // Ctrl-C ends the sequence after the frame being drawn: the frames so far and the
    // recording (flushed and closed) stay usable; a clip is not written at all.
    super::record::catch_interrupt();
    let progress = progress_bar(frames, "rendering frame {pos}/{len}");
    let started = std::time::Instant::now();
    let mut written = 0;
    let mut failure = None;
    for k in 0..frames {
        if super::record::interrupted() {
            break;
        }
        let t = (k as f64 * dt).min(duration);
        let r = runner
            .advance_to(t, None, &mut recorder.as_mut())
            .map_err(anyhow::Error::from)
            .and_then(|_| picture(&runner))
            .and_then(|img| match &mut sink {
                Sink::Folder(dir) => {
                    save_png_rgb(&img, &dir.join(format!("frame_{k:05}.png")), "the frame")
                }
                Sink::Video(path, enc) => enc
                    .push(img)
                    .with_context(|| format!("encoding `{}`", path.display())),
            });
        if let Err(e) = r {
            failure = Some(e);
            break;
        }
        written += 1;
        progress.set_position(written);
    }
    // A clip is whole or not at all: the encoder's temporary file is copied to the name
    // only when every frame went in and the encoder finished cleanly.
    let clip = match sink {
        Sink::Video(path, enc) if written == frames => {
            progress.set_message("encoding");
            match enc.finish().and_then(|tmp| {
                let bytes = tmp.as_file().metadata().map(|m| m.len()).unwrap_or(0);
                outputs::commit_temp("--video", &path, tmp).map_err(std::io::Error::other)?;
                Ok(bytes)
            }) {
                Ok(bytes) => Some((path, bytes)),
                Err(e) => {
                    failure = Some(anyhow::anyhow!("encoding `{}` failed: {e}", path.display()));
                    written = 0;
                    None
                }
            }
        }
        Sink::Video(path, enc) => {
            drop(enc);
            let why = why_stopped(&failure);
            failure = Some(anyhow::anyhow!(
                "{why} after {written} of {frames} frames (t = {:.4} s); the clip `{}` was not written{}",
                runner.time(),
                path.display(),
                if path.exists() { " (the file there is as it was)" } else { "" }
            ));
            written = 0;
            None
        }
        Sink::Folder(_) => None,
    };
    progress.finish_and_clear();
    let problem = end_recording(recorder, &mut runner, written == frames, duration);
    // (a frame folder's failure is said below, with the frames it holds)
    if let Some(e) = failure.take_if(|_| a.video.is_some()) {
        let rec = problem.map_or(String::new(), |p| format!("; {p}"));
        bail!("{e:#}{rec}");
    }
    let elapsed = started.elapsed().as_secs_f64();
    if let Some((path, bytes)) = clip {
        if let Some(p) = problem {
            bail!("the clip {} was written, but {p}", path.display());
        }
        // a GIF stores its frame delay in whole hundredths of a second: say what it plays at
        let fps = match format {
            Some(VideoFormat::Gif) => {
                let stored = 100.0 / f64::from(hydropos_render::video::gif_delay_cs(a.fps));
                if (stored - a.fps).abs() > 1e-9 * a.fps {
                    format!(
                        "{stored} fps (asked {}: a GIF's frame delay is whole hundredths of a second)",
                        a.fps
                    )
                } else {
                    format!("{} fps", a.fps)
                }
            }
            _ => format!("{} fps", a.fps),
        };
        eprintln!(
            "wrote {} ({}, {frames} frames at {fps}, {:.4} s simulated per frame, {}x{}, {:.1} MB; \
             {:.1} frames/s on {})",
            path.display(),
            format.map_or("", VideoFormat::name),
            dt,
            size[0],
            size[1],
            bytes as f64 / 1e6,
            frames as f64 / elapsed.max(1e-9),
            drawn_by
        );
        return Ok(());
    }
    let out = a.out.as_deref().unwrap_or(Path::new(""));
    if written < frames {
        if written == 0 && made_folder {
            // the folder this run made holds nothing: leave no trace
            let _ = std::fs::remove_dir(out);
        }
        let kept = match written {
            0 => "no frames".to_string(),
            n => format!("frame_00000.png .. frame_{:05}.png", n - 1),
        };
        let why = why_stopped(&failure);
        let rec = problem.map_or(String::new(), |p| format!("; {p}"));
        bail!(
            "{why} after {written} of {frames} frames (t = {:.4} s); `{}` holds {kept}{rec}",
            runner.time(),
            out.display(),
        );
    }
    if let Some(p) = problem {
        bail!(
            "all {frames} frames were written to {}, but {p}",
            out.display()
        );
    }
    eprintln!(
        "wrote {frames} frames to {} ({:.4} s simulated per frame, {}x{}, {})",
        out.display(),
        dt,
        size[0],
        size[1],
        drawn_by
    );
    Ok(())
}

/// Simulated ahead once for the overlay: z and p1 − p2 over the whole run (every
/// [`STRIP_DT`]) and the run's captions (the events' teaching sentences and the scenario's
/// own, [`hydropos_core::run::captions`]). The run driver takes the same steps
/// whatever the sampling, so the strip is the run the frames show.
fn strip_and_captions(
    params: &hydropos_core::model::Params,
    scenario: &Scenario,
    time_scale: f64,
    pressure_map: PressureMap,
) -> anyhow::Result<Overlay> {
    let mut runner = Runner::for_scenario(
        params.clone(),
        scenario,
        SimConfig::default(),
        Some(STRIP_DT),
    )?;
    let mut strip = Vec::new();
    let mut log = Log::default();
    {
        let mut samples = on_sample(|s| {
            strip.push((s.t, s.state.z, s.state.p1 - s.state.p2));
            Ok(())
        });
        let mut sinks: [&mut dyn hydropos_core::run::Sink; 2] = [&mut log, &mut samples];
        let mut fan = Fanout(&mut sinks);
        runner.advance_to(scenario.duration, None, &mut fan)?;
        runner.finish(&mut fan);
    }
    // the window's caption table, and the lesson's own captions where the scenario has them
    let captions: Vec<(f64, String)> =
        hydropos_core::run::captions::all_captions(&log.events, &scenario.cues, params)
            .into_iter()
            .map(|c| (c.t, c.text))
            .collect();
    // The overlay draws with the bundled font only: a character it lacks would be an empty
    // box on every frame, so such a title or caption is refused before any frame is drawn.
    let texts = std::iter::once(("the scenario's name".to_string(), &scenario.name)).chain(
        captions
            .iter()
            .map(|(t, text)| (format!("the caption at t = {t:.4} s"), text)),
    );
    for (what, text) in texts {
        let missing = hydropos_figures::plot::undrawable(text);
        if !missing.is_empty() {
            let listed: Vec<String> = missing
                .iter()
                .map(|&c| {
                    format!(
                        "{} (U+{:04X})",
                        escape_controls(&c.to_string()),
                        u32::from(c)
                    )
                })
                .collect();
            bail!(
                "--overlay: {what} `{}` holds {}, which the bundled font ({}) cannot draw: \
                 write it with Latin, Greek or Cyrillic letters, or leave --overlay out",
                escape_controls(text),
                listed.join(", "),
                hydropos_figures::plot::FONT_NAME
            );
        }
    }
    Ok(Overlay {
        title: scenario.name.clone(),
        time_scale,
        duration: scenario.duration,
        pressure_map,
        strip,
        captions,
    })
}

/// The strip's sampling [s]: 0.2 ms is finer than a pixel of a 0.3 s run at 1920 px.
const STRIP_DT: f64 = 2e-4;

/// Writes an RGB picture as PNG whole (see [`save_png`]).
pub fn save_png_rgb(img: &image::RgbImage, path: &Path, arg: &str) -> anyhow::Result<()> {
    outputs::write_whole(arg, path, |w| {
        outputs::encode_png_rgb(w, img.as_raw(), [img.width(), img.height()])
    })?;
    Ok(())
}

/// Writes a PNG whole (see [`hydropos_core::outputs::write_whole`]): a failure leaves no partial
/// file and an existing one as it was; `arg` names it in the error.
pub fn save_png(img: &image::RgbaImage, path: &Path, arg: &str) -> anyhow::Result<()> {
    outputs::write_whole(arg, path, |w| {
        outputs::encode_png_rgba(w, img.as_raw(), [img.width(), img.height()])
    })?;
    Ok(())
}

/// Ends the move in progress (its factors go into the recording) and closes the recording;
/// returns a line when the recording is incomplete.
fn end_recording(
    mut recorder: Option<Recorder>,
    runner: &mut Runner,
    complete: bool,
    duration: f64,
) -> Option<String> {
    runner.finish(&mut recorder.as_mut());
    let r = recorder?;
    super::record::close(r, complete, runner.time(), duration)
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
        assert_eq!(
            parse_pressure_colours("difference").unwrap(),
            PressureColours::Difference
        );
        let e = parse_pressure_colours("relative").unwrap_err().to_string();
        assert!(
            e.contains("--pressure-colours `relative`") && e.contains("absolute, difference"),
            "{e}"
        );
        let e = parse_camera("top").unwrap_err().to_string();
        assert!(e.contains("section, isometric, damper"));
    }
}
