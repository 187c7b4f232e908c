//! The operator's controls: the two shutoff valves, the sleeve angle and the damper.

use super::geometry::{Group, Target};

/// What the operator has set. Changes take effect instantly (valve switching as in the paper).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Controls {
    /// Control shutoff valve I (drains the left group, targets 1 and 2) is open.
    pub valve_1: bool,
    /// Control shutoff valve II (drains the right group, targets 3 and 4) is open.
    pub valve_2: bool,
    /// Sleeve angle \[deg\]; detents at 0/180 (targets 1, 3) and 90/270 (targets 2, 4).
    pub sleeve_deg: f64,
    /// The damper (spool valve and accumulator) is connected.
    pub damper: bool,
}

impl Controls {
    /// The controls that hold the piston at `target`: its detent and its group's valve open.
    pub fn holding(target: Target, damper: bool) -> Self {
        let left = target.group() == Group::Left;
        Self {
            valve_1: left,
            valve_2: !left,
            sleeve_deg: target.detent_deg(),
            damper,
        }
    }

    /// The commanded target: exactly one valve open and the sleeve at a detent.
    pub fn target(&self) -> Option<Target> {
        match (self.valve_1, self.valve_2) {
            (true, false) => Target::from_controls(self.sleeve_deg, Group::Left),
            (false, true) => Target::from_controls(self.sleeve_deg, Group::Right),
            _ => None,
        }
    }

    /// Whether the valve draining `group` is open.
    pub fn valve_open(&self, group: Group) -> bool {
        match group {
            Group::Left => self.valve_1,
            Group::Right => self.valve_2,
        }
    }
}

/// What kind of value a control takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlKind {
    /// Open or closed, connected or not.
    Switch,
    /// An angle \[deg\].
    AngleDeg,
}

/// One of the operator's controls: its name (a scenario event's key, the FMU's input), kind
/// and meaning. The FMU's inputs are generated from [`CONTROL_SPECS`].
#[derive(Debug, Clone, Copy)]
pub struct ControlSpec {
    pub name: &'static str,
    pub kind: ControlKind,
    pub what: &'static str,
    /// Its value in a set of controls (a switch as 0 or 1).
    pub read: fn(&Controls) -> f64,
    /// Sets it (a switch is on for a value other than 0).
    pub write: fn(&mut Controls, f64),
}

/// Every control, in the order of [`Controls`]' fields.
pub const CONTROL_SPECS: [ControlSpec; 4] = [
    ControlSpec {
        name: "valve_1",
        kind: ControlKind::Switch,
        what: "Control shutoff valve I is open (drains the left group, targets 1 and 2).",
        read: |c| f64::from(u8::from(c.valve_1)),
        write: |c, v| c.valve_1 = v != 0.0,
    },
    ControlSpec {
        name: "valve_2",
        kind: ControlKind::Switch,
        what: "Control shutoff valve II is open (drains the right group, targets 3 and 4).",
        read: |c| f64::from(u8::from(c.valve_2)),
        write: |c, v| c.valve_2 = v != 0.0,
    },
    ControlSpec {
        name: "sleeve_deg",
        kind: ControlKind::AngleDeg,
        what: "Sleeve angle; detents at 0/180 (targets 1, 3) and 90/270 (targets 2, 4).",
        read: |c| c.sleeve_deg,
        write: |c, v| c.sleeve_deg = v,
    },
    ControlSpec {
        name: "damper",
        kind: ControlKind::Switch,
        what: "The damper (spool valve and accumulator, Fig. 8) is connected.",
        read: |c| f64::from(u8::from(c.damper)),
        write: |c, v| c.damper = v != 0.0,
    },
];

#[cfg(test)]
mod table_tests {
    use super::*;

    #[test]
    fn every_control_is_read_and_written_by_its_row() {
        let mut c = Controls {
            valve_1: false,
            valve_2: false,
            sleeve_deg: 0.0,
            damper: false,
        };
        for (k, spec) in CONTROL_SPECS.iter().enumerate() {
            (spec.write)(&mut c, 1.0 + k as f64);
            assert_ne!((spec.read)(&c), 0.0, "{}", spec.name);
        }
        assert_eq!(
            (c.valve_1, c.valve_2, c.sleeve_deg, c.damper),
            (true, true, 3.0, true)
        );
    }
}
