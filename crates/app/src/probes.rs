//! Probes: bonds of the bond graph whose effort, flow and power are plotted over the history
//! (click a bond in the bond-graph panel). Each probe holds its three values at every sample
//! of the [`History`], in the plots' display units, exact: the bond's values computed by
//! [`BondGraph::evaluate`] from the run's state at that sample.
//!
//! How the past is made exact, cheaply: the history keeps only five series, not the state, so
//! a probe added later re-serves the run from the timeline's checkpoints (the same clones that
//! give the cursor its exact state: a clone advanced to the same times takes the same solver
//! steps), evaluating the graph at every sample it emits — a one-time cost of the simulated
//! history (the paper's 0.3 s move: a few milliseconds) instead of keeping every state (more
//! than three times the history's memory, in every run, probed or not). From then on the probes are
//! a sink of the run: each new sample is evaluated as it is pushed. Memory: three numbers per
//! sample per probe.

use std::sync::OnceLock;

use super::history::{decimate, History};
use super::minmax::MinMaxPyramid;
use super::timeline::Timeline;
use hydropos_core::bondgraph::{BondGraph, Domain};
use hydropos_core::model::CylinderModel;
use hydropos_core::run::{on_sample, RunError, Sink, SinkError};
use hydropos_core::sim::Snapshot;
use hydropos_core::units::{self, Unit};

/// At most this many probes at once (each adds up to three panes).
pub const MAX_PROBES: usize = 3;

/// What of a probed bond a pane plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Quantity {
    Effort,
    Flow,
    Power,
}

impl Quantity {
    pub const ALL: [Quantity; 3] = [Quantity::Effort, Quantity::Flow, Quantity::Power];

    /// The bond-graph symbol: e, f, P = e·f.
    pub fn symbol(self) -> &'static str {
        match self {
            Quantity::Effort => "e",
            Quantity::Flow => "f",
            Quantity::Power => "P",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// One quantity of one probed bond: what a probe's plot pane shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct ProbePane {
    /// The bond's index in [`full_graph`].
    pub bond: u8,
    pub q: Quantity,
}

/// Watts (the power panes' unit).
const W: Unit = hydropos_core::units::W;

/// The graph with the damper: every bond that can be probed. The graph without the damper
/// has the same bonds first, in the same order (a test holds it), so a bond's index is the
/// same in both.
pub fn full_graph() -> &'static BondGraph {
    graph(true)
}

/// The two graphs, without and with the damper.
fn graphs() -> &'static [BondGraph; 2] {
    static G: OnceLock<[BondGraph; 2]> = OnceLock::new();
    G.get_or_init(|| [BondGraph::new(false), BondGraph::new(true)])
}

/// The graph with or without the damper (made once).
pub fn graph(damper: bool) -> &'static BondGraph {
    &graphs()[usize::from(damper)]
}

/// A bond's name for a reader: `from → to`.
pub fn bond_name(bond: usize) -> String {
    full_graph()
        .bonds
        .get(bond)
        .map_or_else(|| "?".into(), |b| format!("{} → {}", b.from, b.to))
}

impl ProbePane {
    /// The display unit of this quantity of the bond.
    pub fn unit(self) -> Unit {
        let domain = full_graph()
            .bonds
            .get(self.bond as usize)
            .map_or(Domain::Hydraulic, |b| b.domain);
        match (self.q, domain) {
            (Quantity::Effort, Domain::Hydraulic) => units::MPA,
            (Quantity::Effort, Domain::Mechanical) => units::N,
            (Quantity::Flow, Domain::Hydraulic) => units::L_MIN,
            (Quantity::Flow, Domain::Mechanical) => units::M_S,
            (Quantity::Power, _) => W,
        }
    }

    /// "e · 0_p1 → 1_A": the quantity and the bond (static: the panes' labels are).
    pub fn label(self) -> &'static str {
        static LABELS: OnceLock<Vec<[String; 3]>> = OnceLock::new();
        let table = LABELS.get_or_init(|| {
            (0..full_graph().bonds.len())
                .map(|b| Quantity::ALL.map(|q| format!("{} · {}", q.symbol(), bond_name(b))))
                .collect()
        });
        table
            .get(self.bond as usize)
            .map_or("probe", |l| l[self.q.index()].as_str())
    }

    /// The smallest span of values the pane shows [display unit].
    pub fn min_span(self) -> f64 {
        match self.unit().symbol {
            "MPa" => 0.1,
            "N" => 10.0,
            "L/min" => 0.1,
            "m/s" => 0.01,
            _ => 1.0,
        }
    }
}

/// One probed bond: its effort, flow and power at each history sample [display units].
#[derive(Debug, Clone)]
pub struct Probe {
    /// The bond's index in [`full_graph`].
    pub bond: u8,
    cols: [Vec<f64>; 3],
    pyramids: [MinMaxPyramid; 3],
}

impl Probe {
    pub(crate) fn new(bond: u8) -> Self {
        Self {
            bond,
            cols: Default::default(),
            pyramids: Default::default(),
        }
    }

    pub fn id(&self) -> &'static str {
        full_graph()
            .bonds
            .get(self.bond as usize)
            .map_or("?", |b| b.id.as_str())
    }

    /// Effort, flow and power in SI → display units.
    pub(crate) fn push(&mut self, si: [f64; 3]) {
        for q in Quantity::ALL {
            let u = ProbePane { bond: self.bond, q }.unit();
            let k = q.index();
            self.cols[k].push(u.from_si(si[k]));
            self.pyramids[k].push(&self.cols[k]);
        }
    }

    fn truncate(&mut self, n: usize) {
        for (c, p) in self.cols.iter_mut().zip(&mut self.pyramids) {
            if n < c.len() {
                c.truncate(n);
                p.clear();
                for k in 1..=n {
                    p.push(&c[..k]);
                }
            }
        }
    }

    /// The values of quantity `q` [display unit], one per history sample (NaN where the bond
    /// is not in the graph: a damper bond while the damper is off).
    pub fn values(&self, q: Quantity) -> &[f64] {
        &self.cols[q.index()]
    }
}

/// The probes and the samples' times they hold values for (the history's, while in step).
#[derive(Debug, Clone, Default)]
pub struct Probes {
    pub probes: Vec<Probe>,
    pub(crate) t: Vec<f64>,
    /// The model the run's samples come from (the run's parameters), set before each drive.
    model: Option<CylinderModel>,
}

/// Effort, flow and power [SI] of each of `bonds` at `snap` (NaN where the bond is not in the
/// graph of the snapshot's damper setting, or the state has no values).
fn values_at(model: &CylinderModel, snap: &Snapshot, bonds: &[u8]) -> Vec<[f64; 3]> {
    let g = &graphs()[usize::from(snap.controls.damper)];
    let values = g.evaluate(model, snap).ok();
    bonds
        .iter()
        .map(|&b| {
            values
                .as_ref()
                .and_then(|v| v.bonds.get(b as usize))
                .map_or([f64::NAN; 3], |v| [v.effort, v.flow, v.power()])
        })
        .collect()
}

impl Probes {
    pub fn is_empty(&self) -> bool {
        self.probes.is_empty()
    }

    /// The probe of bond `bond` ([`full_graph`] index).
    pub fn get(&self, bond: u8) -> Option<&Probe> {
        self.probes.iter().find(|p| p.bond == bond)
    }

    /// The sample times the probes hold values for.
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// A pane's value at history sample `i` [display unit].
    pub fn value(&self, pane: ProbePane, i: usize) -> Option<f64> {
        self.get(pane.bond)?
            .values(pane.q)
            .get(i)
            .copied()
            .filter(|v| v.is_finite())
    }

    /// A pane's points over [t0, t1], decimated like the history's (NaN samples left out).
    pub fn decimated(&self, pane: ProbePane, t0: f64, t1: f64, buckets: usize) -> Vec<[f64; 2]> {
        let Some(p) = self.get(pane.bond) else {
            return Vec::new();
        };
        let k = pane.q.index();
        if p.cols[k].len() != self.t.len() {
            return Vec::new();
        }
        let mut pts = decimate(&self.t, &p.cols[k], &p.pyramids[k], t0, t1, buckets);
        pts.retain(|q| q[1].is_finite());
        pts
    }

    /// The run's model from now on (cloned only when its parameters changed).
    pub fn follow(&mut self, model: &CylinderModel) {
        if self.probes.is_empty() {
            return;
        }
        if self.model.as_ref().is_none_or(|m| m.params != model.params) {
            self.model = Some(model.clone());
        }
    }

    /// A new run: no samples yet (the probes stay).
    pub fn clear_samples(&mut self) {
        self.truncate(0);
    }

    /// Keeps the first `n` samples (a branch discards the rest, as the history does).
    pub fn truncate(&mut self, n: usize) {
        self.t.truncate(n);
        for p in &mut self.probes {
            p.truncate(n);
        }
    }

    /// Whether the probes hold values for exactly the history's samples.
    pub(crate) fn in_step(&self, history: &History) -> bool {
        self.t.len() == history.len() && self.t.last() == history.t.last()
    }
}

/// Every sample of the history, re-served from the timeline's checkpoints: for each sample
/// time of `history`, the values of `bonds` (NaN where no re-served sample has that time; a
/// test holds that none is missing). `now` is the run's present.
pub fn reconstruct(
    timeline: &Timeline,
    history: &History,
    now: f64,
    bonds: &[u8],
) -> Result<Vec<Vec<[f64; 3]>>, RunError> {
    let mut got: Vec<(f64, Vec<[f64; 3]>)> = Vec::with_capacity(history.len() + 16);
    for i in 0..timeline.len() {
        let Some(ck) = timeline.get(i) else { break };
        let model = ck.runner.model().clone();
        if i == 0 {
            // the first sample was emitted before the first checkpoint was taken
            let s = ck.runner.snapshot();
            got.push((s.t, values_at(&model, &s, bonds)));
        }
        let end = timeline.get(i + 1).map_or(now, |n| n.time());
        if end > ck.time() {
            let mut run = ck.runner.clone();
            let mut sink = on_sample(|s: &Snapshot| {
                got.push((s.t, values_at(&model, s, bonds)));
                Ok(())
            });
            run.advance_to(end, None, &mut sink)?;
        }
    }
    // the first sample emitted at each time is the one the history kept
    let mut out = Vec::with_capacity(history.len());
    let mut k = 0;
    for &t in &history.t {
        while k < got.len() && got[k].0 < t {
            k += 1;
        }
        if k < got.len() && got[k].0 == t {
            out.push(std::mem::take(&mut got[k].1));
            k += 1;
        } else {
            out.push(vec![[f64::NAN; 3]; bonds.len()]);
        }
    }
    Ok(out)
}

/// The probes are a sink of the run: each sample's values as it is pushed.
impl Sink for Probes {
    fn sample(&mut self, s: &Snapshot) -> Result<(), SinkError> {
        if self.probes.is_empty() || self.t.last().is_some_and(|&last| s.t <= last) {
            return Ok(());
        }
        let bonds: Vec<u8> = self.probes.iter().map(|p| p.bond).collect();
        let vals = match &self.model {
            Some(m) => values_at(m, s, &bonds),
            None => vec![[f64::NAN; 3]; bonds.len()],
        };
        self.t.push(s.t);
        for (p, v) in self.probes.iter_mut().zip(vals) {
            p.push(v);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_graph_without_the_damper_is_the_first_bonds_of_the_one_with_it() {
        let (a, b) = (BondGraph::new(false), BondGraph::new(true));
        assert!(b.bonds.len() > a.bonds.len() && b.bonds.len() < 256);
        for (x, y) in a.bonds.iter().zip(&b.bonds) {
            assert_eq!(x.id, y.id);
        }
        let p = ProbePane {
            bond: b.bond_index("1_A-TF_A").unwrap() as u8,
            q: Quantity::Effort,
        };
        assert_eq!(p.label(), "e · 1_A → TF_A");
        assert_eq!(p.unit().symbol, "MPa");
    }
}
