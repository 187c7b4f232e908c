//! The ghosts of the pinned runs (issue 10, item 4): each visible pin's piston and spool,
//! translucent in its colour, at the instant the view shows, from the pin's history.

use eframe::egui;

use crate::history::Series;
use crate::pins::Pin;
use crate::AppCore;
use hydropos_palette::ui as colors;
use hydropos_scene::SceneState;

/// A pin's piston position z and, if it ran with the damper, spool position y \[m\] at `t`:
/// its nearest sample (samples are 0.1 ms apart), none when `t` is outside its history.
pub fn pose_at(pin: &Pin, t: f64) -> Option<(f64, Option<f64>)> {
    let h = &pin.history;
    let (first, last) = (*h.t.first()?, *h.t.last()?);
    let half = 0.5 * crate::core::HISTORY_DT;
    if t < first - half || t > last + half {
        return None;
    }
    let i = h.nearest(t)?;
    let si = |s: Series| h.values(s).get(i).copied();
    let y = if pin.damper() { si(Series::Y) } else { None };
    Some((si(Series::Z)?, y))
}

/// Adds the ghost of every visible pin at the shown instant to `state`; returns their
/// legends (name and colour) for the view's key.
pub fn add_ghosts(core: &AppCore, state: &mut SceneState) -> Vec<(String, egui::Color32)> {
    let t = core.shown_time();
    let live = (core.params(), core.controls().damper);
    let mut shown = Vec::new();
    for (pin, label) in core.run.pins.visible_labelled(live) {
        if let Some((z, y)) = pose_at(pin, t) {
            state.add_ghost(&core.run.scene, z, y, colors::ghost_linear(pin.color));
            shown.push((label, pin.color));
        }
    }
    shown
}

/// The view's legend: its `lines` in `text`, then a line per ghost in its pin's colour.
pub fn legend_job(
    lines: &[String],
    text: egui::Color32,
    ghosts: &[(String, egui::Color32)],
) -> egui::text::LayoutJob {
    let font = egui::FontId::proportional(13.0);
    let mut job = egui::text::LayoutJob::default();
    job.append(
        &lines.join("\n"),
        0.0,
        egui::TextFormat::simple(font.clone(), text),
    );
    if !ghosts.is_empty() {
        job.append(
            "\ntranslucent: the pinned runs at this instant",
            0.0,
            egui::TextFormat::simple(font.clone(), text),
        );
    }
    for (label, color) in ghosts {
        job.append(
            &format!("\n■ {label}"),
            0.0,
            egui::TextFormat::simple(font.clone(), *color),
        );
    }
    job
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_names_each_ghost_in_its_colour() {
        let pin = hydropos_palette::ui::PINS[0];
        let job = legend_job(
            &["section plane".to_string()],
            colors::LEGEND_TEXT,
            &[("A: damper off".to_string(), pin)],
        );
        assert!(
            job.text.contains("section plane\ntranslucent"),
            "{}",
            job.text
        );
        let s = job.sections.last().unwrap();
        assert!(job.text.ends_with("\n■ A: damper off"), "{}", job.text);
        assert_eq!(s.format.color, pin);
        let plain = legend_job(&["x".to_string()], colors::LEGEND_TEXT, &[]);
        assert_eq!(plain.text, "x");
    }
}
