//! The one table of the simulated signals: name, SI and display unit, description, and where
//! each is plotted. The CSV's columns, the recording's series and their labels, and the
//! window's plotted history all come from [`SIGNALS`].

use crate::model::State;
use crate::units::{self, Unit};

/// The pane of a recording's layout a signal is plotted in: one quantity per pane, so that no
/// series looks flat beside one a hundred times larger.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Pane {
    /// The piston's position z.
    Piston,
    /// The damper spool's position y (about 1 mm, beside z's 40 mm it would be a flat line).
    Spool,
    /// Chamber pressures p1, p2 and their difference.
    Chambers,
    /// Supply-line pressures and the accumulator's.
    Lines,
    /// Piston and spool velocities.
    Velocities,
    /// Supply-line flows.
    Flows,
}

impl Pane {
    /// In the order the layout shows them.
    pub const ALL: [Pane; 6] = [
        Pane::Piston,
        Pane::Spool,
        Pane::Velocities,
        Pane::Chambers,
        Pane::Lines,
        Pane::Flows,
    ];

    /// The pane's title (its unit is that of its signals' display unit).
    pub fn title(self) -> &'static str {
        match self {
            Pane::Piston => "Piston position z",
            Pane::Spool => "Spool position y",
            Pane::Chambers => "Chamber pressures",
            Pane::Lines => "Line and accumulator pressures",
            Pane::Velocities => "Velocities",
            Pane::Flows => "Supply-line flows",
        }
    }
}

/// One simulated signal.
#[derive(Debug, Clone, Copy)]
pub struct Signal {
    /// Its id (the row's index in [`SIGNALS`]).
    pub id: SignalId,
    /// The CSV column and the recording's entity `signals/<name>`.
    pub name: &'static str,
    /// What the window and the viewer call it ("spool y").
    pub label: &'static str,
    /// The unit inside the program and in the CSV.
    pub si: Unit,
    /// The unit it is shown in.
    pub display: Unit,
    /// What it is, in a few words.
    pub what: &'static str,
    pub pane: Pane,
    /// Whether it is a CSV column (p1 − p2 is not: it is p1 minus p2).
    pub csv: bool,
    /// Its value in a state \[SI\].
    pub read: fn(&State) -> f64,
}

impl Signal {
    /// Its value in a state, in the display unit.
    pub fn display_value(&self, s: &State) -> f64 {
        self.display.from_si((self.read)(s))
    }

    /// `"label [display unit]"`, e.g. "spool y \[mm\]".
    pub fn display_label(&self) -> String {
        self.display.label(self.label)
    }

    /// `"label [SI unit]"`, e.g. "spool y \[m\]".
    pub fn si_label(&self) -> String {
        self.si.label(self.label)
    }
}

/// Makes [`SignalId`] and [`SIGNALS`] from one list, so that an id and its row cannot part.
macro_rules! signals {
    ($( $id:ident => { $($field:ident : $value:expr),* $(,)? } ),* $(,)?) => {
        /// A signal by name: one variant per row of [`SIGNALS`], in its order. Commands, panels,
        /// the recorder, the CSV writer and the measured-data reader name signals by it.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum SignalId {
            $($id),*
        }

        impl SignalId {
            /// Every signal, in the table's order.
            pub const ALL: [SignalId; [$(SignalId::$id),*].len()] = [$(SignalId::$id),*];
        }

        /// Every signal: the CSV columns in their order (after `t`), then the derived ones.
        pub const SIGNALS: [Signal; SignalId::ALL.len()] = [
            $( Signal { id: SignalId::$id, $($field: $value),* } ),*
        ];
    };
}

signals! {
    Z => {
        name: "z",
        label: "z",
        si: units::M,
        display: units::MM,
        what: "piston position",
        pane: Pane::Piston,
        csv: true,
        read: |s| s.z,
    },
    VZ => {
        name: "v_z",
        label: "v_z",
        si: units::M_S,
        display: units::M_S,
        what: "piston velocity",
        pane: Pane::Velocities,
        csv: true,
        read: |s| s.v_z,
    },
    P1 => {
        name: "p1",
        label: "p1",
        si: units::PA,
        display: units::MPA,
        what: "pressure in chamber 1",
        pane: Pane::Chambers,
        csv: true,
        read: |s| s.p1,
    },
    P2 => {
        name: "p2",
        label: "p2",
        si: units::PA,
        display: units::MPA,
        what: "pressure in chamber 2",
        pane: Pane::Chambers,
        csv: true,
        read: |s| s.p2,
    },
    PL1 => {
        name: "p_l1",
        label: "p_l1",
        si: units::PA,
        display: units::MPA,
        what: "pressure in supply line 1",
        pane: Pane::Lines,
        csv: true,
        read: |s| s.p_l1,
    },
    PL2 => {
        name: "p_l2",
        label: "p_l2",
        si: units::PA,
        display: units::MPA,
        what: "pressure in supply line 2",
        pane: Pane::Lines,
        csv: true,
        read: |s| s.p_l2,
    },
    QL1 => {
        name: "Q_l1",
        label: "Q_l1",
        si: units::M3_S,
        display: units::L_MIN,
        what: "flow in supply line 1",
        pane: Pane::Flows,
        csv: true,
        read: |s| s.Q_l1,
    },
    QL2 => {
        name: "Q_l2",
        label: "Q_l2",
        si: units::M3_S,
        display: units::L_MIN,
        what: "flow in supply line 2",
        pane: Pane::Flows,
        csv: true,
        read: |s| s.Q_l2,
    },
    Y => {
        name: "y",
        label: "spool y",
        si: units::M,
        display: units::MM,
        what: "damper spool position",
        pane: Pane::Spool,
        csv: true,
        read: |s| s.y,
    },
    VY => {
        name: "v_y",
        label: "spool v_y",
        si: units::M_S,
        display: units::M_S,
        what: "damper spool velocity",
        pane: Pane::Velocities,
        csv: true,
        read: |s| s.v_y,
    },
    PA => {
        name: "p_a",
        label: "accumulator p_a",
        si: units::PA,
        display: units::MPA,
        what: "accumulator pressure",
        pane: Pane::Lines,
        csv: true,
        read: |s| s.p_a,
    },
    P1MinusP2 => {
        name: "p1_minus_p2",
        label: "p1 − p2",
        si: units::PA,
        display: units::MPA,
        what: "pressure difference across the piston",
        pane: Pane::Chambers,
        csv: false,
        read: |s| s.p1 - s.p2,
    },
}

impl SignalId {
    /// Its row of the table.
    pub fn signal(self) -> &'static Signal {
        &SIGNALS[self as usize]
    }

    /// The CSV column and the recording's entity name (the paper's symbol).
    pub fn name(self) -> &'static str {
        self.signal().name
    }

    /// The signal of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// The symbol of its SI unit, which files use.
    pub fn unit(self) -> &'static str {
        self.signal().si.symbol
    }

    /// Its value in a model state \[SI\].
    pub fn read(self, x: &State) -> f64 {
        (self.signal().read)(x)
    }
}

impl std::fmt::Display for SignalId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The signal of a name.
pub fn by_name(name: &str) -> Option<&'static Signal> {
    SignalId::from_name(name).map(SignalId::signal)
}

/// The CSV's columns after `t`, in order.
pub fn csv_columns() -> impl Iterator<Item = &'static Signal> {
    SIGNALS.iter().filter(|s| s.csv)
}

/// The CSV header: `t` and the columns.
pub fn csv_header() -> String {
    std::iter::once("t")
        .chain(csv_columns().map(|s| s.name))
        .collect::<Vec<_>>()
        .join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_header_is_the_documented_one() {
        assert_eq!(csv_header(), "t,z,v_z,p1,p2,p_l1,p_l2,Q_l1,Q_l2,y,v_y,p_a");
    }

    #[test]
    fn every_state_is_read_once_and_names_are_unique() {
        let s = State {
            p_l1: 1.0,
            p_l2: 2.0,
            Q_l1: 3.0,
            Q_l2: 4.0,
            p1: 5.0,
            p2: 6.0,
            v_z: 7.0,
            z: 8.0,
            y: 9.0,
            v_y: 10.0,
            p_a: 11.0,
        };
        let mut read: Vec<f64> = csv_columns().map(|c| (c.read)(&s)).collect();
        read.sort_by(f64::total_cmp);
        assert_eq!(read, (1..=11).map(f64::from).collect::<Vec<_>>());
        for (i, a) in SIGNALS.iter().enumerate() {
            assert!(
                SIGNALS[i + 1..].iter().all(|b| b.name != a.name),
                "{}",
                a.name
            );
        }
        assert_eq!(by_name("p1_minus_p2").map(|d| (d.read)(&s)), Some(-1.0));
        assert_eq!(
            by_name("y").map(Signal::display_label),
            Some("spool y [mm]".into())
        );
    }
}
