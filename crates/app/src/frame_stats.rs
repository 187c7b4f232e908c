//! What each frame of the window costs (`hydropos --frame-stats FILE`). Per frame: the wall
//! time, and the CPU time it took split into its parts — the simulation, the plots, the 3D
//! view's UI, the rest of egui's layout (all on the UI thread), the 3D pass (every thread,
//! llvmpipe's rasteriser threads included), egui's tessellation, painting and present on the
//! UI thread, and the other threads' work outside the 3D pass (on a software rasteriser:
//! rasterising egui's pass). CPU time, not wall time, because on a shared machine the wall
//! time of each part grows with the load; the CPU times add up to the process's.
//! Written as CSV when the window closes; a summary goes to stderr.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use eframe::egui;

/// The parts of one frame that `HydroUi::ui` measures itself [s of the UI thread's CPU].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameParts {
    /// `AppCore::frame`: the simulation (or the replay) and the sinks.
    pub sim: f64,
    /// The plot panes: the decimated series, egui_plot's layout (its lines are tessellated
    /// later with the rest of egui's shapes).
    pub plots: f64,
    /// The 3D view's UI: its state, ghosts, legend and labels (not the 3D pass).
    pub view: f64,
    /// The whole of `HydroUi::ui`.
    pub ui: f64,
    /// The 3D view's size in pixels.
    pub view_px: [u32; 2],
    /// egui's painted area, in windows ([`painted_windows`]).
    pub painted: f64,
    /// The Modes panel was painted from its picture (`crate::retained`).
    pub from_picture: bool,
}

pub use hydropos_render::cpu_time::{process_cpu, thread_cpu, PassCpu};

/// Times `f` into `slot` [s of this thread's CPU].
pub fn timed<R>(slot: &mut f64, f: impl FnOnce() -> R) -> R {
    let t0 = thread_cpu();
    let r = f();
    *slot = thread_cpu() - t0;
    r
}

/// One finished frame \[ms\].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FrameRow {
    pub frame: u64,
    pub t_s: f64,
    /// Wall time from this frame's start to the next's.
    pub frame_ms: f64,
    /// The process's CPU time in that time (every thread): the sum of the parts below.
    pub cpu_ms: f64,
    pub sim_ms: f64,
    pub plots_ms: f64,
    pub view_ms: f64,
    pub egui_layout_ms: f64,
    /// The 3D pass, submitted on its own and waited for (every thread).
    pub scene3d_ms: f64,
    /// The UI thread after `ui`: egui's tessellation, its buffers, submit and present.
    pub tessellate_paint_ms: f64,
    /// The other threads outside the 3D pass: on a software rasteriser, egui's pass.
    pub raster_ms: f64,
    pub view_px: [u32; 2],
    /// egui's painted area, in windows ([`painted_windows`]).
    pub painted_windows: f64,
    /// The Modes panel was painted from its picture (1) or live (0) (`crate::retained`).
    pub panel_from_picture: bool,
}

pub const CSV_HEADER: &str = "frame,t_s,frame_ms,cpu_ms,sim_ms,plots_ms,view_ms,egui_layout_ms,\
scene3d_ms,tessellate_paint_ms,raster_ms,view_w,view_h,painted_windows,panel_from_picture";

/// The area egui's shapes of this frame cover, in windows: each shape's bounding box inside
/// its clip rectangle (a text's rows, not its whole box), summed over every layer, over the
/// window's area. A software rasteriser (llvmpipe) shades every one of these pixels, so its
/// time per frame follows this; the frame's clear colour is not counted (a memset, not a
/// shader run). Read within the frame, before egui hands its shapes on.
pub fn painted_windows(ctx: &egui::Context) -> f64 {
    let screen = ctx.content_rect();
    let inside = |r: egui::Rect, clip: egui::Rect| {
        let r = r.intersect(clip).intersect(screen);
        if r.is_positive() {
            r.area()
        } else {
            0.0
        }
    };
    let layers: Vec<egui::LayerId> = ctx.memory(|m| m.layer_ids().collect());
    let area: f32 = ctx.graphics(|g| {
        layers
            .iter()
            .filter_map(|l| g.get(*l))
            .flat_map(|list| list.all_entries())
            .map(|c| match &c.shape {
                egui::Shape::Text(t) => t
                    .galley
                    .rows
                    .iter()
                    .map(|row| inside(row.rect().translate(t.pos.to_vec2()), c.clip_rect))
                    .sum(),
                shape => inside(shape.visual_bounding_rect(), c.clip_rect),
            })
            .sum()
    });
    f64::from(area / screen.area().max(1.0))
}

impl FrameRow {
    fn csv(&self) -> String {
        format!(
            "{},{:.4},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{:.3},{},{},{:.3},{}",
            self.frame,
            self.t_s,
            self.frame_ms,
            self.cpu_ms,
            self.sim_ms,
            self.plots_ms,
            self.view_ms,
            self.egui_layout_ms,
            self.scene3d_ms,
            self.tessellate_paint_ms,
            self.raster_ms,
            self.view_px[0],
            self.view_px[1],
            self.painted_windows,
            u8::from(self.panel_from_picture)
        )
    }
}

/// Clocks at a frame's start [s].
#[derive(Debug, Clone, Copy)]
struct Clocks {
    wall: Instant,
    process: f64,
    thread: f64,
}

impl Clocks {
    fn now() -> Self {
        Self {
            wall: Instant::now(),
            process: process_cpu(),
            thread: thread_cpu(),
        }
    }
}

/// Collects a row per frame; written to `path` at the end.
pub struct FrameStats {
    pub path: PathBuf,
    began: Instant,
    open: Option<(Clocks, FrameParts)>,
    pub rows: Vec<FrameRow>,
}

impl FrameStats {
    /// Starts collecting (and makes the 3D pass measurable: see
    /// [`hydropos_render::callback::set_timing`]).
    pub fn new(path: PathBuf) -> Self {
        hydropos_render::callback::set_timing(true);
        Self {
            path,
            began: Instant::now(),
            open: None,
            rows: Vec::new(),
        }
    }

    /// At the start of a frame (on the UI thread): closes the previous frame's row, whose 3D
    /// pass took `pass`.
    pub fn frame_start(&mut self, pass: PassCpu) {
        let now = Clocks::now();
        if let Some((o, p)) = self.open.take() {
            let ms = 1e3;
            let process = now.process - o.process;
            let thread = now.thread - o.thread;
            self.rows.push(FrameRow {
                frame: self.rows.len() as u64,
                t_s: o.wall.duration_since(self.began).as_secs_f64(),
                frame_ms: now.wall.duration_since(o.wall).as_secs_f64() * ms,
                cpu_ms: process * ms,
                sim_ms: p.sim * ms,
                plots_ms: p.plots * ms,
                view_ms: p.view * ms,
                egui_layout_ms: (p.ui - p.sim - p.plots - p.view).max(0.0) * ms,
                scene3d_ms: pass.process * ms,
                tessellate_paint_ms: (thread - p.ui - pass.thread).max(0.0) * ms,
                raster_ms: (process - thread - (pass.process - pass.thread)).max(0.0) * ms,
                view_px: p.view_px,
                painted_windows: p.painted,
                panel_from_picture: p.from_picture,
            });
        }
        self.open = Some((now, FrameParts::default()));
    }

    /// The parts `HydroUi::ui` measured in the frame now open.
    pub fn parts(&mut self, parts: FrameParts) {
        if let Some(o) = self.open.as_mut() {
            o.1 = parts;
        }
    }

    /// The rows after the first `skip` (the start-up frames), averaged.
    pub fn summary(rows: &[FrameRow], skip: usize) -> Option<String> {
        let r = rows.get(skip..).filter(|r| !r.is_empty())?;
        let n = r.len() as f64;
        let mean = |f: fn(&FrameRow) -> f64| r.iter().map(f).sum::<f64>() / n;
        let frame = mean(|x| x.frame_ms);
        let cpu = mean(|x| x.cpu_ms);
        Some(format!(
            "{} frames: {:.1} frames/s ({frame:.1} ms a frame, wall); CPU {cpu:.1} ms a frame \
             (every thread; {:.1} frames per CPU-second): simulation {:.1}, plots {:.1}, \
             3D view UI {:.1}, egui layout {:.1}, 3D pass {:.1}, tessellation + paint + present \
             {:.1}, egui's pass rasterised {:.1} ms; 3D view {}×{} px; egui painted {:.2} \
             windows of pixels; the Modes panel from its picture in {} frames",
            r.len(),
            1e3 / frame,
            1e3 / cpu,
            mean(|x| x.sim_ms),
            mean(|x| x.plots_ms),
            mean(|x| x.view_ms),
            mean(|x| x.egui_layout_ms),
            mean(|x| x.scene3d_ms),
            mean(|x| x.tessellate_paint_ms),
            mean(|x| x.raster_ms),
            r[r.len() - 1].view_px[0],
            r[r.len() - 1].view_px[1],
            mean(|x| x.painted_windows),
            r.iter().filter(|x| x.panel_from_picture).count(),
        ))
    }

    /// Writes the CSV (whole, under its name) and returns the summary.
    pub fn finish(&mut self) -> Result<Option<String>, hydropos_core::outputs::OutputError> {
        self.frame_start(PassCpu::default());
        self.open = None;
        let rows = &self.rows;
        hydropos_core::outputs::write_whole("--frame-stats", &self.path, |out: &mut dyn Write| {
            writeln!(out, "{CSV_HEADER}")?;
            for r in rows {
                writeln!(out, "{}", r.csv())?;
            }
            Ok(())
        })?;
        Ok(Self::summary(rows, 10.min(rows.len() / 4)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spin(s: f64) {
        let t0 = thread_cpu();
        let mut x = 0u64;
        while thread_cpu() - t0 < s {
            for i in 0..10_000u64 {
                x = x.wrapping_add(i * i);
            }
        }
        std::hint::black_box(x);
    }

    #[test]
    fn rows_split_the_frames_cpu_and_the_summary_averages_them() {
        let mut s = FrameStats {
            path: PathBuf::from("unused.csv"),
            began: Instant::now(),
            open: None,
            rows: Vec::new(),
        };
        s.frame_start(PassCpu::default());
        let mut parts = FrameParts {
            view_px: [800, 300],
            ..Default::default()
        };
        let ui0 = thread_cpu();
        timed(&mut parts.sim, || spin(0.004));
        parts.ui = thread_cpu() - ui0;
        s.parts(parts);
        spin(0.003);
        s.frame_start(PassCpu::default());
        let r = s.rows[0];
        assert!(r.sim_ms >= 4.0 && r.sim_ms < 40.0, "{r:?}");
        assert!(r.cpu_ms >= 7.0, "{r:?}");
        assert!(r.tessellate_paint_ms >= 3.0, "{r:?}");
        // the spun 7 ms of this thread's CPU took at least 7 ms of wall time (the process's
        // CPU may be more: the other tests run on threads of the same process)
        assert!(r.frame_ms >= 7.0, "{r:?}");
        let line = r.csv();
        assert_eq!(
            line.split(',').count(),
            CSV_HEADER.split(',').count(),
            "{line}"
        );
        let text = FrameStats::summary(&s.rows, 0).unwrap();
        assert!(
            text.contains("1 frames") && text.contains("800×300"),
            "{text}"
        );
        assert!(FrameStats::summary(&s.rows, 1).is_none());
    }
}
