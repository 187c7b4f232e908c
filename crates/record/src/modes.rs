//! The modes along the recorded run (issue 22): the tracked oscillating modes' frequency
//! and damping ratio as series (`modes/freq_hz/<track>`, `modes/zeta/<track>`), and the pole
//! map at the end of the recording (`modes/pole_map`), found on the worker thread from the
//! samples it writes by the same sink the window's Modes panel uses
//! ([`ModesAlong`]), one linearisation a millisecond.

use std::collections::HashMap;

use hydropos_core::analysis::modes::{naming, sink::EVERY_S, symlog, ModesAlong};
use hydropos_core::model::{CylinderModel, Params};
use hydropos_core::run::Sink;
use hydropos_core::sim::Snapshot;
use rerun::RecordingStream;

use super::held::HeldSeries;
use super::{LogError, TIMELINE};

/// The entities of the mode series and of the pole map.
pub const FREQ: &str = "modes/freq_hz";
pub const ZETA: &str = "modes/zeta";
pub const POLE_MAP: &str = "modes/pole_map";

/// The modes of the recorded run, logged as they are found.
pub(super) struct ModesLog {
    along: ModesAlong,
    /// How many of `along`'s points are logged.
    logged: usize,
    /// Each track's entity name ("chambers_3"): its family at first sight and its id.
    names: HashMap<usize, String>,
}

impl ModesLog {
    pub(super) fn new(params: &Params) -> Self {
        Self {
            along: ModesAlong::new(CylinderModel::new(params.clone()), EVERY_S),
            logged: 0,
            names: HashMap::new(),
        }
    }

    /// The parameters from here on.
    pub(super) fn params(&mut self, params: &Params) {
        self.along.follow(&CylinderModel::new(params.clone()));
    }

    /// A branch: the run goes on from `t` \[s\]; what is logged after it is overwritten on
    /// the timeline by the branch's own points.
    pub(super) fn branch(&mut self, t: f64) {
        self.along.truncate_after(t);
        self.logged = self.logged.min(self.along.points().len());
    }

    pub(super) fn sample(&mut self, s: &Snapshot) {
        // the sink never fails; a linearisation that fails is kept in `failed`
        let _ = self.along.sample(s);
    }

    /// How many points wait to be logged.
    pub(super) fn unlogged(&self) -> usize {
        self.along.points().len().saturating_sub(self.logged)
    }

    /// Moves the points found since the last call into `held` (a column per track and
    /// series, sent with the signals: one row each through Rerun's batcher was most of a long
    /// batch's writing, and a chunk each batch most of the footer's index), and keeps only the
    /// last point.
    pub(super) fn collect(&mut self, held: &mut HeldSeries) {
        for p in &self.along.points()[self.logged..] {
            for (m, &id) in p.at.modes.iter().zip(&p.tracks) {
                if m.freq_hz <= 0.0 {
                    continue;
                }
                let name = self.names.entry(id).or_insert_with(|| {
                    let fam = naming::FAMILIES[m.dominant().map_or(1, naming::family)];
                    format!("{}_{id}", fam.replace(' ', "_"))
                });
                held.push(&format!("{FREQ}/{name}"), p.at.t, m.freq_hz);
                held.push(&format!("{ZETA}/{name}"), p.at.t, m.zeta);
            }
        }
        // what is held as columns is let go: the recorder's memory stays bounded (issue 23)
        self.along.forget_logged();
        self.logged = self.along.points().len();
    }

    /// The pole map of the last point, at its time: each eigenvalue at (symlog Re λ,
    /// symlog f) with its name, frequency and ζ as its label.
    pub(super) fn pole_map(&self, rec: &RecordingStream) -> Result<(), LogError> {
        let Some(p) = self.along.points().last() else {
            return Ok(());
        };
        rec.set_duration_secs(TIMELINE, p.at.t);
        let positions: Vec<[f32; 2]> =
            p.at.modes
                .iter()
                // y down in a 2D view: the frequency axis is drawn upwards
                .map(|m| [symlog(m.re) as f32, -(symlog(m.freq_hz) as f32)])
                .collect();
        let labels: Vec<String> =
            p.at.modes
                .iter()
                .map(|m| {
                    format!(
                        "{}: Re λ {:.3e} 1/s, f {:.1} Hz, ζ {:.3}",
                        m.name, m.re, m.freq_hz, m.zeta
                    )
                })
                .collect();
        rec.log(
            POLE_MAP,
            &rerun::Points2D::new(positions)
                .with_labels(labels)
                .with_radii([0.08]),
        )?;
        Ok(())
    }
}
