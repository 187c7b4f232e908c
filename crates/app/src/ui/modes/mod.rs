//! The Modes panel (O, toolbar "Modes"; issue 22): the linearised modes at the time shown —
//! live while playing, exact at the cursor when paused or scrubbing —, as a pole map, a
//! table with names and participation bars, and a strip of the modes' frequencies and
//! damping over the whole run that scrubs with the timeline. A row's ▶ animates that mode's
//! shape in the cutaway ([`animation`]).
//!
//! - [`animation`]: the swing of the cutaway along a mode's eigenvector;
//! - `pole_map`: the complex plane on symmetric log axes (fast and slow modes both read);
//! - [`locus`]: the root locus over a parameter, drawn in the pole map;
//! - [`spectrum`]: the spectrum of a plotted signal over the plots' range, the modes marked;
//! - `strip`: each tracked mode's frequency and ζ along the run (`Run::modes`, a sink).
//!
//! It reads the core and pushes commands only (the cursor, a pause); the modes at the time
//! shown are found here, from the shown state, as `hydropos modes --at` finds them.

pub mod animation;
pub mod locus;
mod pole_map;
pub mod spectrum;
mod strip;
mod unfilled;

use eframe::egui::{self, RichText};

use super::HydroUi;
use crate::core::Command;
use animation::{fmt_hz, fmt_tau, ModeAnimation};
use hydropos_core::analysis::modes::{friction_name, modes_at, naming, Mode, ModesAt};
use hydropos_core::units::fixed;
use hydropos_palette::ui as colors;

/// The Modes panel's state.
#[derive(Default)]
pub struct ModesPanel {
    pub open: bool,
    /// The mode being animated in the cutaway.
    pub animation: Option<ModeAnimation>,
    /// The modes last found, and the time and parameters they were found for (paused, they
    /// are not found again each frame).
    shown: Option<Shown>,
    /// The lesson pause whose Modes cues were applied (once per pause).
    lesson_applied: Option<f64>,
    /// The root locus section.
    pub locus: locus::LocusPanel,
    /// The spectrum section.
    pub spectrum: spectrum::SpectrumView,
}

struct Shown {
    t: f64,
    params: hydropos_core::model::Params,
    modes: Result<ModesAt, String>,
}

impl ModesPanel {
    /// The modes the panel shows (after a frame with it open).
    pub fn modes(&self) -> Option<&ModesAt> {
        self.shown.as_ref().and_then(|s| s.modes.as_ref().ok())
    }

    /// Stops the animation.
    pub fn stop(&mut self) {
        self.animation = None;
    }
}

/// The order the table lists modes in: the oscillating ones by falling frequency, then the
/// real ones by falling rate (the ones a user looks for first at the top).
pub fn table_order(modes: &[Mode]) -> Vec<usize> {
    let mut ix: Vec<usize> = (0..modes.len()).collect();
    ix.sort_by(|&a, &b| {
        let (ma, mb) = (&modes[a], &modes[b]);
        (mb.freq_hz > 0.0)
            .cmp(&(ma.freq_hz > 0.0))
            .then(mb.freq_hz.total_cmp(&ma.freq_hz))
            .then(mb.re.abs().total_cmp(&ma.re.abs()))
    });
    ix
}

/// Real modes at least this fast \[1/s\] are listed in one line under the table, not as rows.
pub const FAST_RATE: f64 = 1e5;

/// A real mode faster than [`FAST_RATE`].
pub fn is_fast(m: &Mode) -> bool {
    m.freq_hz == 0.0 && m.re <= -FAST_RATE
}

/// A mode's colour: its dominant state's family.
pub fn mode_colour(m: &Mode) -> egui::Color32 {
    colors::MODE_FAMILIES[m.dominant().map_or(1, naming::family)]
}

/// The text of a mode's frequency cell: "1.69 kHz" or "real".
pub fn freq_text(m: &Mode) -> String {
    if m.freq_hz > 0.0 {
        fmt_hz(m.freq_hz)
    } else {
        "real".into()
    }
}

/// The oscillating mode in which `which` — a state's symbol ("p2") or a family of states
/// ([`naming::FAMILIES`], "damper spool") — takes the largest share.
pub fn mode_of(modes: &[Mode], which: &str) -> Option<usize> {
    let family = naming::FAMILIES.iter().position(|f| *f == which);
    let share = |m: &Mode| -> f64 {
        m.participation
            .iter()
            .filter(|(s, _)| *s == which || Some(naming::family(s)) == family)
            .map(|p| p.1)
            .sum()
    };
    (0..modes.len())
        .filter(|&i| modes[i].freq_hz > 0.0)
        .max_by(|&a, &b| share(&modes[a]).total_cmp(&share(&modes[b])))
        .filter(|&i| share(&modes[i]) > 0.0)
}

impl HydroUi {
    /// A lesson's pause that shows the modes (`show_modes`, `animate_mode`): the panel
    /// opens and the family's mode swings in the cutaway, once per pause.
    pub(super) fn lesson_modes(&mut self) {
        let Some(t) = self.core.lesson_paused_at() else {
            self.modes.lesson_applied = None;
            return;
        };
        if self.modes.lesson_applied == Some(t) {
            return;
        }
        self.modes.lesson_applied = Some(t);
        let cues: Vec<_> = self
            .core
            .lesson
            .active()
            .iter()
            .filter(|c| c.t == t && c.show_modes)
            .cloned()
            .collect();
        if cues.is_empty() {
            return;
        }
        self.modes.open = true;
        let Some(which) = cues.iter().find_map(|c| c.animate_mode.clone()) else {
            return;
        };
        let snap = self.core.snapshot();
        let found = modes_at(super::bondgraph::shown_model(&self.core), &snap);
        match found {
            Ok(at) => match mode_of(&at.modes, &which) {
                Some(i) => {
                    self.modes.animation =
                        Some(ModeAnimation::new(at.modes[i].clone(), snap, self.wall_now()));
                }
                None => self.core.say(
                    format!(
                        "the lesson asks for the mode of {which}, but no oscillating mode holds it at t = {t:.4} s"
                    ),
                    false,
                ),
            },
            Err(e) => self.core.say(format!("no modes at t = {t:.4} s: {e}"), true),
        }
    }

    /// The Modes panel at the right of the window (docked: it covers nothing).
    pub(super) fn modes_panel(&mut self, ui: &mut egui::Ui) {
        if !self.modes.open {
            self.modes.animation = None;
            return;
        }
        // a fixed share of the window: the cutaway it animates stays in view, and the
        // table's columns are laid out for this width
        let width = (0.3 * ui.ctx().content_rect().width()).clamp(PANEL_MIN, PANEL_MAX);
        egui::Panel::right("modes")
            .resizable(false)
            .exact_size(width)
            .show(ui, |ui| {
                let (_, region) = crate::retained::Region::around(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| self.modes_ui(ui))
                });
                self.modes_region = Some(region);
            });
    }

    /// Finds the modes at the time shown unless they were found for it already.
    fn modes_now(&mut self) {
        let snap = self.core.snapshot();
        if let Some(s) = &self.modes.shown {
            if s.t == snap.t && &s.params == self.core.params() {
                return;
            }
        }
        let model = super::bondgraph::shown_model(&self.core);
        let modes = modes_at(model, &snap).map_err(|e| e.to_string());
        self.modes.shown = Some(Shown {
            t: snap.t,
            params: self.core.params().clone(),
            modes,
        });
    }

    fn modes_ui(&mut self, ui: &mut egui::Ui) {
        self.modes_now();
        let Some(shown) = &self.modes.shown else {
            return;
        };
        let at = match &shown.modes {
            Ok(at) => at.clone(),
            Err(e) => {
                ui.colored_label(colors::ERROR, format!("no modes at this instant: {e}"));
                return;
            }
        };
        let when = if self.core.playback.cursor.is_some() {
            "at the cursor"
        } else if self.core.playback.playing {
            "live"
        } else {
            "at the present"
        };
        ui.horizontal_wrapped(|ui| {
            ui.heading(format!("Modes at t = {} ms", fixed(at.t * 1e3, 1)));
            ui.label(format!(
                "({when}; piston {}, damper {})",
                friction_name(at.friction),
                if at.damper { "on" } else { "off" }
            ));
        });
        if at.friction == hydropos_core::model::Friction::Stuck {
            ui.label("The piston is stuck: z and v_z are held, as the hybrid model holds them.");
        }
        let overlay = self.modes.locus.overlay();
        let pins = self.pins_at(at.t);
        let poles: Vec<pole_map::PinPoles> = pins
            .iter()
            .map(|(label, color, at)| pole_map::PinPoles {
                label: label.clone(),
                color: *color,
                modes: &at.modes,
            })
            .collect();
        pole_map::pole_map(ui, &at.modes, self.animated_index(&at), &overlay, &poles);
        {
            let snap = self.core.snapshot();
            let model = super::bondgraph::shown_model(&self.core);
            self.modes.locus.ui(ui, model, &snap);
        }
        ui.add_space(4.0);
        let chosen = self.modes_table(ui, &at);
        if let Some(choice) = chosen {
            self.choose_animation(&at, choice);
        }
        for (label, color, pin) in &pins {
            let modes: Vec<String> = table_order(&pin.modes)
                .into_iter()
                .map(|i| &pin.modes[i])
                .filter(|m| m.freq_hz > 0.0)
                .map(|m| format!("{} ζ {}", freq_text(m), fixed(m.zeta, 3)))
                .collect();
            ui.colored_label(
                *color,
                format!(
                    "◇ {label}: {}",
                    if modes.is_empty() {
                        "no oscillating mode".into()
                    } else {
                        modes.join(" · ")
                    }
                ),
            );
        }
        ui.add_space(6.0);
        ui.label(RichText::new("Along the run (click: show that instant)").strong());
        let pinned: Vec<(egui::Color32, &hydropos_core::analysis::modes::ModesAlong)> = self
            .core
            .run
            .pins
            .pins
            .iter()
            .filter(|p| p.visible)
            .map(|p| (p.color, &p.modes))
            .collect();
        let clicked = strip::strip(ui, &self.core.run.modes, &pinned, self.core.shown_time());
        if let Some(t) = clicked {
            self.push(Command::SetCursor(t));
        }
        ui.add_space(6.0);
        let (t0, t1) = self.plots.shown;
        self.modes
            .spectrum
            .ui(ui, &self.core.run.history, t0, t1, &at.modes);
        // a spectrum the user stopped on goes into the recording (issue 22, item 6)
        if self.core.outputs.recorder.is_some() && !self.core.playback.playing {
            if let Some(s) = self.modes.spectrum.to_record() {
                self.core.outputs.spectrum_shown(s);
            }
        }
        if let Some((t, e)) = &self.core.run.modes.failed {
            ui.colored_label(
                colors::ERROR,
                format!(
                    "the modes at t = {} ms could not be found: {e}",
                    fixed(t * 1e3, 1)
                ),
            );
        }
    }

    /// Each visible pin's modes at `t` (its last linearisation at or before it), with its
    /// legend and colour.
    pub fn pins_at(&self, t: f64) -> Vec<(String, egui::Color32, ModesAt)> {
        let c = &self.core;
        c.run
            .pins
            .visible_labelled((c.params(), c.controls().damper))
            .into_iter()
            .filter_map(|(p, label)| {
                let points = p.modes.points();
                let k = points.partition_point(|q| q.at.t <= t + 1e-12);
                let q = points.get(k.checked_sub(1)?)?;
                Some((label, p.color, q.at.clone()))
            })
            .collect()
    }

    /// The index (in `at.modes`) of the mode animated, if it is one of the modes shown.
    fn animated_index(&self, at: &ModesAt) -> Option<usize> {
        let a = self.modes.animation.as_ref()?;
        at.modes
            .iter()
            .position(|m| m.re == a.mode.re && m.im == a.mode.im)
    }

    /// The table; returns the row whose ▶ / ■ was pressed (Some(None): stop).
    fn modes_table(&mut self, ui: &mut egui::Ui, at: &ModesAt) -> Option<Option<usize>> {
        let animated = self.animated_index(at);
        let mut pressed = None;
        // unstriped: each row's participation bar sets it apart, and stripes would fill
        // the table's whole area every frame (`unfilled`)
        egui::Grid::new("modes_table")
            .num_columns(5)
            .spacing([8.0, 4.0])
            .show(ui, |ui| {
                for h in ["", "mode and what it is made of", "f", "ζ", "τ"] {
                    ui.label(RichText::new(h).strong());
                }
                ui.end_row();
                for i in table_order(&at.modes) {
                    let m = &at.modes[i];
                    if is_fast(m) {
                        continue;
                    }
                    let on = animated == Some(i);
                    let button = if on { "■" } else { "▶" };
                    if ui
                        .add(egui::Button::new(
                            RichText::new(button).color(mode_colour(m)),
                        ))
                        .on_hover_text(if on {
                            "stop the animation"
                        } else {
                            "animate this mode's shape in the cutaway"
                        })
                        .clicked()
                    {
                        pressed = Some(if on { None } else { Some(i) });
                    }
                    ui.vertical(|ui| {
                        ui.set_max_width(NAME_WIDTH);
                        ui.add(egui::Label::new(&m.name).wrap());
                        participation_bar(ui, m);
                    });
                    ui.label(RichText::new(freq_text(m)).strong());
                    ui.label(fixed(m.zeta, 3));
                    ui.label(fmt_tau(m.tau_s));
                    ui.end_row();
                }
            });
        let fast: Vec<&Mode> = at.modes.iter().filter(|m| is_fast(m)).collect();
        if !fast.is_empty() {
            let names: Vec<&str> = fast.iter().map(|m| m.name.as_str()).collect();
            ui.label(format!(
                "and {} real mode{} faster than {} 1/s (τ under 10 µs, gone before a plot shows it): {}",
                fast.len(),
                if fast.len() == 1 { "" } else { "s" },
                pole_map::decade_label(FAST_RATE),
                names.join(", ")
            ));
        }
        pressed
    }

    /// Starts or stops the animation of a mode; starting pauses the run (the swing is about
    /// the state shown).
    fn choose_animation(&mut self, at: &ModesAt, choice: Option<usize>) {
        match choice {
            None => self.modes.animation = None,
            Some(i) => {
                self.push(Command::Pause);
                let now = self.wall_now();
                self.modes.animation = Some(ModeAnimation::new(
                    at.modes[i].clone(),
                    self.core.snapshot(),
                    now,
                ));
            }
        }
    }
}

/// The width of the table's name column (names wrap; the bar is as wide) [points].
const NAME_WIDTH: f32 = 150.0;
/// The panel's width: 30 % of the window within these \[points\].
const PANEL_MIN: f32 = 380.0;
const PANEL_MAX: f32 = 520.0;

/// The largest shares of a mode as a bar of its states' families and their symbols.
fn participation_bar(ui: &mut egui::Ui, m: &Mode) {
    let mut shares: Vec<(&str, f64)> = m.participation.clone();
    shares.sort_by(|a, b| b.1.total_cmp(&a.1));
    let (rect, resp) = ui.allocate_exact_size(egui::vec2(NAME_WIDTH, 14.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let mut x = rect.left();
    for (sym, s) in &shares {
        let w = (*s as f32).clamp(0.0, 1.0) * rect.width();
        let r = egui::Rect::from_min_size(egui::pos2(x, rect.top()), egui::vec2(w, rect.height()));
        painter.rect_filled(r, 0.0, colors::MODE_FAMILIES[naming::family(sym)]);
        if w > 34.0 {
            painter.text(
                r.center(),
                egui::Align2::CENTER_CENTER,
                *sym,
                egui::FontId::proportional(11.0),
                colors::MARK_NUMBER,
            );
        }
        x += w;
    }
    let text: Vec<String> = shares
        .iter()
        .filter(|(_, s)| *s >= 0.005)
        .map(|(sym, s)| format!("{sym} {} %", fixed(s * 100.0, 0)))
        .collect();
    resp.on_hover_text(text.join(", "));
}
