//! What a recording holds per sample: the signals (named and in the units of the CSV columns)
//! and the controls, each read from a [`Snapshot`].

use crate::model::state::NAMES;
use crate::sim::Snapshot;

/// One scalar series: its entity path, the label shown in the viewer (with the unit) and how
/// to read it from a snapshot.
pub struct Series {
    pub path: String,
    pub label: String,
    pub read: fn(&Snapshot) -> f64,
}

fn unit_of(name: &str) -> &'static str {
    NAMES
        .iter()
        .find(|(n, _)| *n == name)
        .map_or("", |(_, u)| u)
}

fn signal(name: &str, read: fn(&Snapshot) -> f64) -> Series {
    Series {
        path: format!("signals/{name}"),
        label: format!("{name} [{}]", unit_of(name)),
        read,
    }
}

/// The signals in CSV column order (after `t`), then `p1_minus_p2`.
pub fn signals() -> Vec<Series> {
    vec![
        signal("z", |s| s.state.z),
        signal("v_z", |s| s.state.v_z),
        signal("p1", |s| s.state.p1),
        signal("p2", |s| s.state.p2),
        signal("p_l1", |s| s.state.p_l1),
        signal("p_l2", |s| s.state.p_l2),
        signal("Q_l1", |s| s.state.Q_l1),
        signal("Q_l2", |s| s.state.Q_l2),
        signal("y", |s| s.state.y),
        signal("v_y", |s| s.state.v_y),
        signal("p_a", |s| s.state.p_a),
        Series {
            path: "signals/p1_minus_p2".into(),
            label: format!("p1 - p2 [{}]", unit_of("p1")),
            read: Snapshot::dp,
        },
    ]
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
        read,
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
