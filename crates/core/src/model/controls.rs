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
