//! What a recording holds per sample, from [`hydropos_core::signals::SIGNALS`]: each signal in SI at
//! `signals/<name>` (the CSV's values), the same in its display unit at
//! `signals_display/<name>` where that differs (what the layout plots: MPa, mm, L/min), and the
//! controls; each read from a [`Snapshot`].

use hydropos_core::signals::{Pane, Signal, SIGNALS};
use hydropos_core::sim::Snapshot;

/// Root of the signals in SI units.
pub const SI_ROOT: &str = "signals";
/// Root of the signals in their display units.
pub const DISPLAY_ROOT: &str = "signals_display";

/// How a series reads its value.
#[derive(Clone, Copy)]
enum Read {
    /// A signal, in SI or in its display unit.
    Signal(&'static Signal, bool),
    Snapshot(fn(&Snapshot) -> f64),
}

/// One scalar series: its entity path, the label shown in the viewer (with the unit), the
/// pane it is plotted in, and how to read it from a snapshot.
#[derive(Clone)]
pub struct Series {
    pub path: String,
    pub label: String,
    /// The layout's pane, for a displayed signal.
    pub pane: Option<Pane>,
    read: Read,
}

impl Series {
    /// The series' value in a snapshot.
    pub fn value(&self, s: &Snapshot) -> f64 {
        match self.read {
            Read::Signal(sig, false) => (sig.read)(&s.state),
            Read::Signal(sig, true) => sig.display_value(&s.state),
            Read::Snapshot(f) => f(s),
        }
    }
}

/// The signals in SI in CSV column order (after `t`, then `p1_minus_p2`), then those whose
/// display unit is not SI again in that unit.
pub fn signals() -> Vec<Series> {
    let si = SIGNALS.iter().map(|s| Series {
        path: format!("{SI_ROOT}/{}", s.name),
        label: s.si_label(),
        pane: (s.display == s.si).then_some(s.pane),
        read: Read::Signal(s, false),
    });
    let display = SIGNALS
        .iter()
        .filter(|s| s.display != s.si)
        .map(|s| Series {
            path: format!("{DISPLAY_ROOT}/{}", s.name),
            label: s.display_label(),
            pane: Some(s.pane),
            read: Read::Signal(s, true),
        });
    si.chain(display).collect()
}

/// The entity paths plotted in a pane of the layout.
pub fn in_pane(pane: Pane) -> Vec<String> {
    signals()
        .into_iter()
        .filter(|s| s.pane == Some(pane))
        .map(|s| format!("/{}", s.path))
        .collect()
}

fn flag(b: bool) -> f64 {
    if b {
        1.0
    } else {
        0.0
    }
}

/// The operator's controls as series (open/connected = 1, closed = 0).
pub fn controls() -> Vec<Series> {
    let c = |path: &str, label: &str, read: fn(&Snapshot) -> f64| Series {
        path: format!("controls/{path}"),
        label: label.into(),
        pane: None,
        read: Read::Snapshot(read),
    };
    vec![
        c("valve_1", "valve I open [1/0]", |s| {
            flag(s.controls.valve_1)
        }),
        c("valve_2", "valve II open [1/0]", |s| {
            flag(s.controls.valve_2)
        }),
        c("sleeve_deg", "sleeve angle [deg]", |s| {
            s.controls.sleeve_deg
        }),
        c("damper", "damper connected [1/0]", |s| {
            flag(s.controls.damper)
        }),
        c("target", "active target [1..4, 0 = none]", |s| {
            s.target.map_or(0.0, |t| f64::from(t.number()))
        }),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pane_has_series_and_every_signal_a_pane() {
        for p in Pane::ALL {
            assert!(!in_pane(p).is_empty(), "{p:?}");
        }
        let all = signals();
        for s in &SIGNALS {
            assert!(
                all.iter()
                    .any(|x| x.pane == Some(s.pane) && x.path.ends_with(&format!("/{}", s.name))),
                "{}",
                s.name
            );
        }
        // Pressures are plotted in MPa, not Pa.
        assert!(in_pane(Pane::Chambers)
            .iter()
            .all(|p| p.starts_with("/signals_display/")));
        assert!(all
            .iter()
            .any(|s| s.path == "signals_display/p1" && s.label == "p1 [MPa]"));
    }
}
