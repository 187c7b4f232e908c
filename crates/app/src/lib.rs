//! The interactive program: an eframe window with the live cutaway, controls and plots.
//!
//! - [`core`]: the simulation, the command queue and the history (no window, no GPU);
//! - [`history`]: the plotted samples and their decimation;
//! - [`export`]: the plotted samples as CSV;
//! - [`probes`]: bonds of the bond graph plotted over the history (exact, from the checkpoints);
//! - [`ui`]: the egui interface (also driven by the egui_kittest tests).

pub mod clip;
pub mod core;
pub mod export;
pub mod frame_stats;
pub mod history;
pub mod lesson;
pub mod minmax;
pub mod pins;
pub mod probes;
pub mod retained;
// The Study panel's form, background runs and pins (issue 12).
pub mod study;
pub mod timeline;
pub mod ui;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use anyhow::anyhow;
use eframe::egui;

use hydropos_core::model::geometry::Target;
use hydropos_core::model::Params;
use hydropos_render::callback::WindowScene;

pub use self::core::{AppCore, Command};
pub use self::ui::HydroUi;

/// How the window is started.
#[derive(Debug, Clone, Default)]
pub struct WindowOptions {
    pub params: Option<Params>,
    /// Save a screenshot of the window to this PNG file ...
    pub screenshot: Option<PathBuf>,
    /// ... after this many frames, then exit.
    pub quit_after_frames: Option<u64>,
    /// Record from the start (`--record [FILE]`); None inside: a new file under recordings/.
    pub record: Option<Option<PathBuf>>,
    /// The parameter file given with `--params` (an input: no output may be written over it).
    pub params_file: Option<PathBuf>,
    /// Open with this scenario loaded (`--scenario FILE`, read by the caller) ...
    pub scenario: Option<hydropos_core::scenario::Scenario>,
    /// ... its file (an input) ...
    pub scenario_file: Option<PathBuf>,
    /// ... played to this time and paused there (`--at T`; without it the scenario plays).
    pub at: Option<f64>,
    /// Pin the paper's move without and with the damper at the start (`--pin-paper-ab`).
    pub pin_paper_ab: bool,
    /// Write what each frame costs to this CSV when the window closes (`--frame-stats`).
    pub frame_stats: Option<PathBuf>,
    /// The window's inner size in points (`--window-size WxH`); else the remembered one.
    pub window_size: Option<[f32; 2]>,
    /// Start in presentation mode (`--present`).
    pub present: bool,
    /// Open with the bond-graph panel shown (`--bondgraph`).
    pub bondgraph: bool,
    /// Open with the Modes panel shown (`--modes`).
    pub modes: bool,
    /// Load this measurement at the start (`--measured FILE`; an input, only read).
    pub measured: Option<PathBuf>,
    /// Open the Study panel with this study running (`--study NAME=LO:HI:N[:log]`, SI).
    pub study: Option<String>,
}

/// What the user needs when no window can be opened.
pub const NO_DISPLAY: &str =
    "no display: neither DISPLAY nor WAYLAND_DISPLAY is set, so no window can be opened. \
Run hydropos inside a desktop session (or ssh -X), or under a virtual display: \
`xvfb-run -a -s \"-screen 0 1280x800x24\" hydropos` (Debian/Ubuntu: apt-get install xvfb xauth). \
To make pictures without any window use `hydropos render --scenario FILE --out DIR`";

struct Shot {
    path: PathBuf,
    after: u64,
    requested: bool,
    result: Arc<Mutex<Option<Result<(), String>>>>,
}

/// Where the window leaves `--frame-stats`' outcome on exit: the summary (None: no frames)
/// or why the CSV was not written.
type StatsSlot = Arc<Mutex<Option<Result<Option<String>, String>>>>;

/// The eframe application around [`HydroUi`].
pub struct HydroApp {
    pub ui: HydroUi,
    frames: u64,
    shot: Option<Shot>,
    quit_after: Option<u64>,
    persist: bool,
    /// No size asked for and none remembered: at the first frame that knows the monitor, the
    /// window is made 90 % of it (eframe opens it at 1280×800 before it knows the screen).
    fit_to_monitor: bool,
    /// With `--frame-stats`: the rows, written on exit; the summary or the write's error.
    stats: Option<frame_stats::FrameStats>,
    stats_result: StatsSlot,
    /// With `--record`: set on exit to what went wrong with the recording, if anything (the
    /// window then exits non-zero and says so).
    record_problem: Option<Arc<Mutex<Option<String>>>>,
    /// The Modes panel painted from a picture while it stays the same (none with
    /// `HYDROPOS_RETAINED=0`).
    retained: Option<retained::Retained>,
}

impl HydroApp {
    /// The panels' colour, which the frame is cleared to (`HydroUi::panels_on_clear`).
    fn panel_colour(&self) -> egui::Color32 {
        ui::theme_visuals(self.ui.dark).panel_fill
    }
}

impl eframe::App for HydroApp {
    /// The panels' colour: they are not filled again on top of it (`HydroUi::panels_on_clear`).
    fn clear_color(&self, _visuals: &egui::Visuals) -> [f32; 4] {
        self.panel_colour().to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        if let Some(s) = self.stats.as_mut() {
            s.frame_start(hydropos_render::callback::last_pass_cpu());
        }
        if self.fit_to_monitor {
            let ctx = ui.ctx().clone();
            if let Some(m) = ctx.input(|i| i.viewport().monitor_size) {
                self.fit_to_monitor = false;
                let size = first_size(m);
                if size != egui::vec2(1280.0, 800.0) {
                    ctx.send_viewport_cmd(egui::ViewportCommand::InnerSize(size));
                    let corner = ((m - size) * 0.5).to_pos2();
                    ctx.send_viewport_cmd(egui::ViewportCommand::OuterPosition(corner));
                }
            }
        }
        self.ui.ui(ui);
        let clear = self.panel_colour();
        if let Some(r) = self.retained.as_mut() {
            r.apply(
                ui.ctx(),
                frame.wgpu_render_state(),
                self.ui.modes_region,
                clear,
            );
        }
        if let Some(s) = self.stats.as_mut() {
            s.parts(frame_stats::FrameParts {
                painted: frame_stats::painted_windows(ui.ctx()),
                from_picture: self.retained.as_ref().is_some_and(|r| r.from_picture),
                ..self.ui.frame_parts
            });
        }
        self.frames += 1;
        let ctx = ui.ctx().clone();
        if hydropos_core::interrupt::interrupted() {
            // SIGTERM or Ctrl-C closes the window as its close button does: the recording
            // and the frame statistics are finished and closed (`on_exit`)
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
        if let Some(shot) = self.shot.as_mut() {
            if !shot.requested && self.frames >= shot.after {
                shot.requested = true;
                let path = shot.path.clone();
                let result = shot.result.clone();
                let c2 = ctx.clone();
                ctx.request_screenshot(move |img: Arc<egui::ColorImage>| {
                    let [w, h] = img.size;
                    let bytes: Vec<u8> = img.pixels.iter().flat_map(|p| p.to_array()).collect();
                    // written whole: a failure leaves no partial file (hydropos_core::outputs)
                    let r = hydropos_core::outputs::write_whole("--screenshot", &path, |out| {
                        hydropos_core::outputs::encode_png_rgba(out, &bytes, [w as u32, h as u32])
                    })
                    .map(|_| ())
                    .map_err(|e| e.to_string());
                    if let Ok(mut g) = result.lock() {
                        *g = Some(r);
                    }
                    c2.send_viewport_cmd(egui::ViewportCommand::Close);
                });
            }
            ctx.request_repaint();
        } else if let Some(n) = self.quit_after {
            if self.frames >= n {
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            ctx.request_repaint();
        }
    }

    /// Closing the window closes the recording, so the file is complete.
    fn on_exit(&mut self) {
        if let Some(s) = self.stats.as_mut() {
            let r = s.finish().map_err(|e| e.to_string());
            if let Ok(mut g) = self.stats_result.lock() {
                *g = Some(r);
            }
        }
        let was_recording = self.ui.core.outputs.recorder.is_some();
        self.ui.core.finish_recording();
        if let Some(slot) = &self.record_problem {
            let core = &self.ui.core;
            let problem = match &core.outputs.last_recording {
                Some(st) if st.error.is_some() || st.dropped > 0 => Some(format!(
                    "the recording is incomplete: {}{}",
                    st.error.clone().unwrap_or_default(),
                    if st.dropped > 0 {
                        format!(" ({} samples dropped)", st.dropped)
                    } else {
                        String::new()
                    }
                )),
                Some(_) => None,
                None if !was_recording => Some(format!(
                    "the recording asked for with --record did not start: {}",
                    core.notice
                        .as_ref()
                        .map_or("(no reason given)", |n| n.text.as_str())
                )),
                None => Some("the recording was lost".into()),
            };
            if let Ok(mut g) = slot.lock() {
                *g = problem;
            }
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        if self.persist {
            eframe::set_value(storage, eframe::APP_KEY, &self.ui.persisted());
        }
    }
}

/// The window's first size on a monitor of `monitor` points: 90 % of it (the title bar and a
/// panel keep their room), never smaller than 1024×640 nor larger than the monitor.
pub fn first_size(monitor: egui::Vec2) -> egui::Vec2 {
    let want = monitor * 0.9;
    egui::vec2(
        want.x.max(1024.0_f32.min(monitor.x)),
        want.y.max(640.0_f32.min(monitor.y)),
    )
    .round()
}

/// Opens the window and runs until it is closed.
pub fn run_window(opts: WindowOptions) -> anyhow::Result<()> {
    let has_display = ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|s| !s.is_empty()));
    if !has_display {
        return Err(anyhow!(NO_DISPLAY));
    }
    if opts.screenshot.is_some() != opts.quit_after_frames.is_some() && opts.screenshot.is_some() {
        return Err(anyhow!(
            "--screenshot FILE needs --quit-after-frames N (the frame after which to save it)"
        ));
    }
    let params = match opts.params.clone() {
        Some(p) => p,
        None => Params::paper()?,
    };
    // Outputs are checked against the inputs and each other before the window opens.
    let mut plan = hydropos_core::outputs::OutputPlan::new();
    if let Some(p) = &opts.params_file {
        plan.input("--params", p);
    }
    if let Some(p) = &opts.scenario_file {
        plan.input("--scenario", p);
    }
    if let Some(Some(p)) = &opts.record {
        plan.output("--record", p, hydropos_core::outputs::Format::RRD);
    }
    if let Some(p) = &opts.screenshot {
        plan.output("--screenshot", p, hydropos_core::outputs::Format::PNG);
    }
    if let Some(p) = &opts.frame_stats {
        plan.output("--frame-stats", p, hydropos_core::outputs::Format::CSV);
    }
    if let Some(p) = &opts.measured {
        plan.input("--measured", p);
    }
    plan.check()?;
    // issue 12: a bad measurement or study is refused before the window opens
    let measured = match &opts.measured {
        Some(p) => Some(hydropos_core::measured::Measurement::load(p)?),
        None => None,
    };
    let study = match &opts.study {
        Some(a) => Some(self::study::setup::Setup::from_vary_arg(a).map_err(|e| anyhow!(e))?),
        None => None,
    };
    let mut core = AppCore::new(params, Target::T3, false)?;
    if opts.pin_paper_ab {
        core.push(Command::PinPaperAB);
    }
    match (&opts.scenario, opts.at) {
        (Some(sc), Some(t)) => core.start_at(sc, t)?,
        (Some(sc), None) => core.play_scenario(sc)?,
        (None, Some(_)) => return Err(anyhow!("--at T needs --scenario FILE")),
        (None, None) => {}
    }
    let from_scenario = opts.scenario.is_some();
    let open_bondgraph = opts.bondgraph;
    let open_modes = opts.modes;
    if let Some(file) = &opts.record {
        // an unwritable folder is reported before the window opens
        match file {
            Some(p) => hydropos_record::check_folder(p, false)?,
            None => {
                hydropos_record::check_folder(&core.outputs.record_dir.join("session.rrd"), true)?
            }
        }
        core.outputs.record_file = file.clone();
        core.push(Command::StartRecording);
    }
    let result = Arc::new(Mutex::new(None));
    let record_problem = opts.record.as_ref().map(|_| Arc::new(Mutex::new(None)));
    let problem_slot = record_problem.clone();
    let scripted = opts.screenshot.is_some() || opts.quit_after_frames.is_some();
    let shot = opts.screenshot.clone().map(|path| Shot {
        path,
        after: opts.quit_after_frames.unwrap_or(10).max(1),
        requested: false,
        result: result.clone(),
    });
    let viewport = egui::ViewportBuilder::default()
        .with_inner_size(opts.window_size.unwrap_or([1280.0, 800.0]))
        .with_title("hydropos — hydraulic positional cylinder");
    let sized = opts.window_size.is_some();
    let stats = opts.frame_stats.clone().map(frame_stats::FrameStats::new);
    let stats_result = Arc::new(Mutex::new(None));
    let stats_slot = stats_result.clone();
    let native = eframe::NativeOptions {
        viewport,
        renderer: eframe::Renderer::Wgpu,
        // the 3D view has its own depth buffer and multisampling (hydropos_render)
        depth_buffer: 0,
        multisampling: 0,
        // a size asked for is not overridden by the remembered one
        persist_window: !scripted && opts.window_size.is_none(),
        ..Default::default()
    };
    let quit_after = if shot.is_some() {
        None
    } else {
        opts.quit_after_frames
    };
    let present = opts.present;
    hydropos_core::interrupt::catch_interrupt();
    eframe::run_native(
        "hydropos",
        native,
        Box::new(move |cc| {
            // an idle window draws no frame: a signal wakes it, and the frame closes it
            let waker = cc.egui_ctx.clone();
            hydropos_core::interrupt::on_interrupt(move || waker.request_repaint());
            let mut ui = HydroUi::new(core);
            ui.panels_on_clear = true;
            // eframe keeps the window's size under "window" (its STORAGE_WINDOW_KEY)
            let remembered = cc.storage.and_then(|s| s.get_string("window")).is_some();
            let fit_to_monitor = !scripted && !sized && !remembered;
            ui.bondgraph.open = open_bondgraph;
            ui.modes.open = open_modes;
            if !scripted {
                if let Some(p) = cc
                    .storage
                    .and_then(|s| eframe::get_value::<ui::Persisted>(s, eframe::APP_KEY))
                {
                    // a scenario given on the command line keeps its own damper setting
                    ui.restore(&ui::Persisted {
                        damper: p.damper && !from_scenario,
                        ..p
                    });
                }
            }
            if let Some(m) = measured {
                ui.measured.path = m.origin.clone();
                ui.core.notice = Some(self::core::Notice {
                    text: format!(
                        "measurement {} loaded: grey dots in the plots; its factors under Measurement",
                        m.label()
                    ),
                    error: false,
                });
                ui.measured.loaded = Some(Arc::new(m));
            }
            if let Some(setup) = study {
                ui.study.setup = setup;
                ui.study.open = true;
                let ctx = cc.egui_ctx.clone();
                let wake: self::study::job::Wake = Arc::new(move || ctx.request_repaint());
                ui.start_study(Some(wake));
            }
            if let Some(rs) = cc.wgpu_render_state.as_ref() {
                WindowScene::install(rs, &ui.core.run.scene, ui.core.run.scene_generation);
                ui.gpu_ready = true;
                ui.renderer = Some(hydropos_render::describe_adapter(&rs.adapter.get_info()));
            }
            if present {
                ui.set_presenting(&cc.egui_ctx, true);
            }
            Ok(Box::new(HydroApp {
                ui,
                frames: 0,
                shot,
                quit_after,
                persist: !scripted,
                fit_to_monitor,
                stats,
                stats_result: stats_slot,
                record_problem: problem_slot,
                retained: retained::enabled().then(retained::Retained::default),
            }))
        }),
    )
    .map_err(|e| {
        anyhow!(
            "the window could not be opened: {e}. If no GPU adapter was found, install software \
             rendering (Debian/Ubuntu: apt-get install mesa-vulkan-drivers libvulkan1, or \
             libegl1 libgl1-mesa-dri for GL)"
        )
    })?;
    if let Some(r) = stats_result.lock().ok().and_then(|mut g| g.take()) {
        match r {
            Ok(Some(summary)) => eprintln!("frame stats: {summary}"),
            Ok(None) => eprintln!("frame stats: too few frames for a summary"),
            Err(e) => return Err(anyhow!(e)),
        }
    }
    if let Some(problem) = record_problem.and_then(|p| p.lock().ok().and_then(|mut g| g.take())) {
        return Err(anyhow!("{problem}"));
    }
    if opts.screenshot.is_some() {
        let r = result.lock().ok().and_then(|mut g| g.take());
        match r {
            Some(Ok(())) => {}
            Some(Err(e)) => return Err(anyhow!(e)),
            None => return Err(anyhow!("the window closed before the screenshot was taken")),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_size_is_most_of_the_monitor() {
        assert_eq!(
            first_size(egui::vec2(1920.0, 1080.0)),
            egui::vec2(1728.0, 972.0)
        );
        // a small screen: at least 1024×640, never beyond the screen
        assert_eq!(
            first_size(egui::vec2(1280.0, 720.0)),
            egui::vec2(1152.0, 648.0)
        );
        assert_eq!(
            first_size(egui::vec2(800.0, 600.0)),
            egui::vec2(800.0, 600.0)
        );
    }
}
