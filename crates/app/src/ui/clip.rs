//! The "Export clip" dialog: what to render (range, speed, size, format, overlay), then a
//! progress bar while [`crate::clip::ClipJob`] draws on its own thread.

use eframe::egui;

use super::HydroUi;
use crate::clip::{ClipJob, ClipRequest, FPS, SIZES};
use crate::core::{scale_label, Notice, TIME_SCALES};
use hydropos_render::video::VideoFormat;

/// The dialog's choices and the clip being made.
pub struct ClipDialog {
    pub open: bool,
    pub format: VideoFormat,
    pub size_index: usize,
    pub overlay: bool,
    /// The whole history instead of the time range the plots show.
    pub all: bool,
    /// Playback speed (an index into the time ladder); None: the window's.
    pub scale_index: Option<usize>,
    pub job: Option<ClipJob>,
    /// What the last clip came to.
    pub last: Option<Result<String, String>>,
}

impl Default for ClipDialog {
    fn default() -> Self {
        Self {
            open: false,
            format: VideoFormat::Gif,
            size_index: 1,
            overlay: true,
            all: false,
            scale_index: None,
            job: None,
            last: None,
        }
    }
}

const FORMATS: [VideoFormat; 3] = [VideoFormat::Gif, VideoFormat::Mp4, VideoFormat::Webm];

impl HydroUi {
    /// The request the dialog's choices make now.
    pub fn clip_request(&self) -> ClipRequest {
        let d = &self.clip;
        let h = &self.core.run.history;
        let (first, last) = (
            h.t.first().copied().unwrap_or(0.0),
            h.t.last().copied().unwrap_or(0.0),
        );
        let (t0, t1) = if d.all {
            (first, last)
        } else {
            (self.plots.shown.0.max(first), self.plots.shown.1.min(last))
        };
        let scale = d.scale_index.unwrap_or(self.core.playback.scale_index);
        ClipRequest {
            format: d.format,
            t0,
            t1,
            time_scale: TIME_SCALES[scale.min(TIME_SCALES.len() - 1)],
            size: SIZES[d.size_index.min(SIZES.len() - 1)],
            overlay: d.overlay,
            dark: self.dark,
            // a clip's frame has its own shape: the preset's framing for it, unless the user
            // turned the camera
            camera: if self.camera_framed {
                self.core.run.scene.camera(self.preset)
            } else {
                self.camera
            },
            pressure_colours: self.pressure_colours,
        }
    }

    /// Starts the clip the dialog describes (the "Export" button).
    pub fn start_clip(&mut self) {
        let request = self.clip_request();
        match ClipJob::start(&self.core, request, self.core.outputs.record_dir.clone()) {
            Ok(job) => {
                self.clip.job = Some(job);
                self.clip.last = None;
            }
            Err(e) => self.clip.last = Some(Err(format!("{e:#}"))),
        }
    }

    /// Takes the finished clip's outcome into the status line.
    fn poll_clip(&mut self) {
        let Some(r) = self.clip.job.as_ref().and_then(ClipJob::poll) else {
            return;
        };
        self.clip.job = None;
        self.core.notice = Some(match &r {
            Ok(text) => Notice {
                text: text.clone(),
                error: false,
            },
            Err(e) => Notice {
                text: format!("the clip was not written: {e}"),
                error: true,
            },
        });
        self.clip.last = Some(r);
    }

    pub(super) fn clip_window(&mut self, ctx: &egui::Context) {
        self.poll_clip();
        if self.clip.job.is_some() {
            // the progress bar moves while the window is otherwise idle (paused)
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        if !self.clip.open {
            return;
        }
        let mut open = true;
        egui::Window::new("Export clip — the history shown, as a video")
            .open(&mut open)
            .collapsible(false)
            .default_pos([300.0, 90.0])
            .show(ctx, |ui| self.clip_ui(ui));
        self.clip.open = open;
    }

    fn clip_ui(&mut self, ui: &mut egui::Ui) {
        if let Some(job) = &self.clip.job {
            let (n, total) = (job.done(), job.total);
            ui.label(format!(
                "rendering {} frames of {:.4} .. {:.4} s to a {} …",
                total,
                job.request.t0,
                job.request.t1,
                job.request.format.name()
            ));
            let frac = n as f32 / total.max(1) as f32;
            let eta = job
                .eta_s()
                .map_or(String::new(), |s| format!(", about {s:.0} s left"));
            ui.add(
                egui::ProgressBar::new(frac)
                    .text(format!("frame {n} of {total} ({:.0} %){eta}", frac * 100.0)),
            );
            if ui
                .button("Cancel")
                .on_hover_text("stop after this frame; no file is written")
                .clicked()
            {
                job.cancel();
            }
            return;
        }
        egui::Grid::new("clip choices")
            .num_columns(2)
            .show(ui, |ui| {
                ui.label("time range");
                ui.horizontal(|ui| {
                    ui.radio_value(&mut self.clip.all, false, "shown in the plots");
                    ui.radio_value(&mut self.clip.all, true, "the whole history");
                });
                ui.end_row();
                ui.label("playback speed");
                let current = self.clip.scale_index.unwrap_or(self.core.playback.scale_index);
                egui::ComboBox::from_id_salt("clip speed")
                    .selected_text(scale_label(TIME_SCALES[current.min(TIME_SCALES.len() - 1)]))
                    .show_ui(ui, |ui| {
                        for (i, s) in TIME_SCALES.iter().enumerate() {
                            if ui.selectable_label(i == current, scale_label(*s)).clicked() {
                                self.clip.scale_index = Some(i);
                            }
                        }
                    });
                ui.end_row();
                ui.label("size");
                ui.horizontal(|ui| {
                    for (i, [w, h]) in SIZES.iter().enumerate() {
                        ui.radio_value(&mut self.clip.size_index, i, format!("{w}×{h}"));
                    }
                });
                ui.end_row();
                ui.label("format");
                ui.horizontal(|ui| {
                    for f in FORMATS {
                        ui.radio_value(&mut self.clip.format, f, f.name())
                            .on_hover_text(if f.needs_ffmpeg() {
                                "encoded by the system's ffmpeg"
                            } else {
                                "built in"
                            });
                    }
                });
                ui.end_row();
                ui.label("overlay");
                ui.checkbox(
                    &mut self.clip.overlay,
                    "time and speed, pressure legend, the events as captions, a strip of z and p1 − p2",
                );
                ui.end_row();
            });
        let r = self.clip_request();
        let problem = r.problem();
        ui.separator();
        match &problem {
            Some(p) => {
                ui.colored_label(ui.visuals().error_fg_color, p);
            }
            None => {
                ui.label(format!(
                    "{} frames at {FPS} fps ({:.1} s of video), t = {:.4} .. {:.4} s, into {}/clip-<UTC time>.{}",
                    r.frames(),
                    r.frames() as f64 / FPS,
                    r.t0,
                    r.t1,
                    self.core.outputs.record_dir.display(),
                    r.format.ext()
                ));
            }
        }
        if ui
            .add_enabled(problem.is_none(), egui::Button::new("Export"))
            .clicked()
        {
            self.start_clip();
        }
        match &self.clip.last {
            Some(Ok(text)) => {
                ui.label(text);
            }
            Some(Err(e)) => {
                ui.colored_label(ui.visuals().error_fg_color, e);
            }
            None => {}
        }
    }
}
