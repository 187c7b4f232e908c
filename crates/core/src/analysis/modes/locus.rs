//! The root locus: the modes at one state of a run as one parameter varies, or the damper is
//! connected or not (issue 22, item 3).
//!
//! **What is held.** The state is the run's at the instant (with the parameters as given);
//! only the linearisation's parameter changes, so the poles move as they would for a small
//! disturbance about *that* operating point with the other value — the classic root locus.
//! Re-running the scenario with each value would move the state too (another z at t, perhaps
//! another friction regime), and the locus would mix the parameter's effect with the run's.
//! The friction regime is the run's at the instant (stuck: v_z and z dropped, as in
//! [`super::modes_at`]).

use super::{modes_of, naming, ModesAt, Tracker};
use crate::model::params::{ParamError, ParamId};
use crate::model::CylinderModel;
use crate::sim::Snapshot;

/// What a root locus varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Varied {
    /// A scalar parameter of the table ([`crate::model::params::PARAM_SPECS`]).
    Param(ParamId),
    /// The damper disconnected (value 0) or connected (value 1).
    Damper,
}

impl Varied {
    /// The name as `--vary` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Varied::Param(id) => id.name(),
            Varied::Damper => "damper",
        }
    }
    /// The SI unit ("-" for the damper's 0/1).
    pub fn unit(self) -> &'static str {
        match self {
            Varied::Param(id) => id.spec().unit,
            Varied::Damper => "-",
        }
    }
    /// The value the snapshot's run has (the paper's, unless --params/--set changed it).
    pub fn value_in(self, model: &CylinderModel, snap: &Snapshot) -> f64 {
        match self {
            Varied::Param(id) => model.params.get(id),
            Varied::Damper => f64::from(u8::from(snap.controls.damper)),
        }
    }
}

/// Why a locus point could not be found.
#[derive(Debug, thiserror::Error)]
pub enum LocusError {
    /// The parameter's rule refuses the value (or its relation to another one).
    #[error("{0}")]
    Param(#[from] ParamError),
    #[error(transparent)]
    Eigen(#[from] super::EigenError),
}

/// The modes at one value of the varied parameter, each with its track id along the values.
#[derive(Debug, Clone, PartialEq)]
pub struct LocusPoint {
    /// The value (SI; 0/1 for the damper).
    pub value: f64,
    pub at: ModesAt,
    pub tracks: Vec<usize>,
}

/// The modes of `model` at the snapshot `snap` with the parameter set to `value`.
pub fn modes_with(
    model: &CylinderModel,
    snap: &Snapshot,
    varied: Varied,
    value: f64,
) -> Result<ModesAt, LocusError> {
    let mut snap = *snap;
    let m = match varied {
        Varied::Param(id) => {
            let mut p = model.params.clone();
            p.set_scalar(id.name(), value)?;
            CylinderModel::new(p)
        }
        Varied::Damper => {
            snap.controls.damper = value != 0.0;
            model.clone()
        }
    };
    let lin = super::linearise(&m, &snap.state, &snap.controls, snap.friction);
    let symbols: Vec<&'static str> = lin.states.iter().map(|&j| naming::SYMBOLS[j]).collect();
    Ok(ModesAt {
        t: snap.t,
        friction: snap.friction,
        damper: snap.controls.damper,
        modes: modes_of(&lin, &symbols)?,
    })
}

/// The root locus over `values` (in their order), each mode followed by continuity from one
/// value to the next ([`Tracker`]), so a plot can join a mode's poles.
pub fn locus(
    model: &CylinderModel,
    snap: &Snapshot,
    varied: Varied,
    values: &[f64],
) -> Result<Vec<LocusPoint>, LocusError> {
    let mut tracker = Tracker::new();
    values
        .iter()
        .map(|&value| {
            let at = modes_with(model, snap, varied, value)?;
            let tracks = tracker.assign(&at.modes);
            Ok(LocusPoint { value, at, tracks })
        })
        .collect()
}
