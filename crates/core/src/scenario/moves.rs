//! Positioning moves: a change of the commanded target starts one, the next change (or the
//! run's end) ends it, and its quality factors come from z on the fine grid in between. The
//! batch runner, the window and `hydropos render` all follow moves with one [`MoveTracker`].

use crate::analysis::paper::{factors_text, FactorRow};
use crate::analysis::quality::{QualityFactors, QualityStream};
use crate::model::geometry::Target;
use crate::model::Params;
use crate::sim::StepView;

use crate::run::GridSampler;

/// How long a move's piston must stay stuck before the move's factors count as final \[s\]:
/// a stuck piston can still slip, so T, t_p and the overshoot may change until then.
pub const SETTLE_HOLD: f64 = 0.02;
/// The travel towards the target below which a piston counts as never having left its start
/// \[m\] (1 µm; a stuck piston's z is exact, so a real move is far above it).
pub const NO_TRAVEL: f64 = 1e-6;

/// Whether a move's factors describe a positioning that happened and finished.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The piston came to rest and stayed stuck for [`SETTLE_HOLD`] before the move ended:
    /// its factors are final.
    Settled,
    /// The move ended (the next command, or the run's end) while the piston was moving or had
    /// rested less than [`SETTLE_HOLD`]: overshoot, t_p, T and δ0 are not defined yet.
    Unsettled,
    /// The piston never left its start (travel towards the target ≤ [`NO_TRAVEL`]): there is
    /// no travel to measure overshoot, t_p, T or δ0 against.
    NoTravel,
}

impl Outcome {
    /// Of a move whose trace is `trace`, towards `z_target`.
    fn of(trace: &QualityStream, z_start: f64, z_target: f64) -> Self {
        let dir = if z_target >= z_start { 1.0 } else { -1.0 };
        if (trace.last().1 - z_start) * dir <= NO_TRAVEL {
            Outcome::NoTravel
        } else if trace.rested_for() >= SETTLE_HOLD {
            Outcome::Settled
        } else {
            Outcome::Unsettled
        }
    }

    /// Why there are no factors, in words ("" when settled).
    pub fn why_no_factors(self) -> String {
        match self {
            Outcome::Settled => String::new(),
            Outcome::Unsettled => format!(
                "the piston had not settled when the move ended (it must rest {:.0} ms before the factors count)",
                SETTLE_HOLD * 1e3
            ),
            Outcome::NoTravel => "the piston never left its start".into(),
        }
    }
}

/// One positioning move: from the commanded target's switch to the next change.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Move {
    /// The target commanded before the switch (None if none was).
    pub from: Option<u8>,
    pub to: u8,
    /// Switching instant and end of the move's window \[s\].
    pub t_start: f64,
    pub t_end: f64,
    pub z_start: f64,
    pub z_target: f64,
    pub z_end: f64,
    /// The factors over the move's window; only overshoot, t_p, T and δ0 of a
    /// [`Outcome::Settled`] move mean anything (|Δz| always does): read them through
    /// [`Move::settled_factors`].
    pub factors: QualityFactors,
    pub outcome: Outcome,
}

impl Move {
    /// The factors, if the move happened and settled.
    pub fn settled_factors(&self) -> Option<&QualityFactors> {
        (self.outcome == Outcome::Settled).then_some(&self.factors)
    }

    /// One factor of the paper's table, if it is defined for this move.
    pub fn factor(&self, row: &FactorRow) -> Option<f64> {
        (self.outcome == Outcome::Settled || !row.needs_settling).then(|| (row.get)(&self.factors))
    }

    /// The factors in words ("overshoot 5.00 %, …"), or why there are none and |Δz| at the end.
    pub fn factors_text(&self, sep: &str) -> String {
        match self.outcome {
            Outcome::Settled => factors_text(&self.factors, sep),
            o => format!(
                "no factors: {}{sep}position deviation {:.3} mm at the end",
                o.why_no_factors(),
                self.factors.deviation_mm
            ),
        }
    }

    /// The factors with NaN for each one that is not defined (for figures, which leave NaN
    /// out).
    pub fn defined_factors(&self) -> QualityFactors {
        let r = self.reported_factors();
        let v = |x: Option<f64>| x.unwrap_or(f64::NAN);
        QualityFactors {
            overshoot_pct: v(r.overshoot_pct),
            setting_time_ms: v(r.setting_time_ms),
            time_constant_ms: v(r.time_constant_ms),
            oscillation_pct: v(r.oscillation_pct),
            deviation_mm: r.deviation_mm,
        }
    }

    /// The factors as files write them: each one that is defined, else null (the four that
    /// need a settled move, `needs_settling` in [`crate::analysis::paper::ROWS`]; |Δz|
    /// always).
    pub fn reported_factors(&self) -> ReportedFactors {
        let settled = self.settled_factors();
        ReportedFactors {
            overshoot_pct: settled.map(|q| q.overshoot_pct),
            setting_time_ms: settled.map(|q| q.setting_time_ms),
            time_constant_ms: settled.map(|q| q.time_constant_ms),
            oscillation_pct: settled.map(|q| q.oscillation_pct),
            deviation_mm: self.factors.deviation_mm,
        }
    }
}

/// A move's factors as the JSON writes them: null where the move did not settle (or never
/// travelled); |Δz| always.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct ReportedFactors {
    pub overshoot_pct: Option<f64>,
    pub setting_time_ms: Option<f64>,
    pub time_constant_ms: Option<f64>,
    pub oscillation_pct: Option<f64>,
    pub deviation_mm: f64,
}

/// Step of the fine grid on which quality factors are evaluated (SPEC §7: ≤ 2e-5 s) \[s\].
pub const FINE_DT: f64 = 1e-5;

/// A move in progress: its switch and the trajectory of z since then, on the fine grid.
#[derive(Debug, Clone)]
pub struct OpenMove {
    pub from: Option<Target>,
    pub to: Target,
    pub t_start: f64,
    pub z_start: f64,
    /// z from the switching instant on, in memory that does not grow while the piston rests
    /// and with the factors the whole trace would give (see [`QualityStream`]).
    trace: QualityStream,
}

impl OpenMove {
    /// A move that starts now, at time `t` with the piston at `z`.
    pub fn start(from: Option<Target>, to: Target, t: f64, z: f64) -> Self {
        Self {
            from,
            to,
            t_start: t,
            z_start: z,
            trace: QualityStream::new(t, z),
        }
    }

    /// The move with its quality factors over the trace so far; it ends at the last sample.
    pub fn so_far(&self, p: &Params) -> Move {
        let z_target = self.to.position(p);
        let (t_end, z_end) = self.trace.last();
        Move {
            from: self.from.map(Target::number),
            to: self.to.number(),
            t_start: self.t_start,
            t_end,
            z_start: self.z_start,
            z_target,
            z_end,
            factors: self.trace.factors(z_target),
            outcome: Outcome::of(&self.trace, self.z_start, z_target),
        }
    }
}

/// Follows the commanded target through a run: tell it each change of the controls
/// ([`MoveTracker::controls_changed`]) and feed it every solver step ([`MoveTracker::feed_until`]);
/// it keeps the open move's z on the fine grid and hands back each move as it ends.
#[derive(Debug, Clone)]
pub struct MoveTracker {
    commanded: Option<Target>,
    /// The last target commanded (a move through a sleeve turn starts from it).
    last_target: Option<Target>,
    open: Option<OpenMove>,
    fine: GridSampler,
}

impl MoveTracker {
    /// A run whose controls command `commanded`; `fine` is its grid of [`FINE_DT`].
    pub fn new(commanded: Option<Target>, fine: GridSampler) -> Self {
        Self {
            commanded,
            last_target: commanded,
            open: None,
            fine,
        }
    }

    /// The target commanded now.
    pub fn commanded(&self) -> Option<Target> {
        self.commanded
    }

    /// The move in progress with its factors so far.
    pub fn current(&self, p: &Params) -> Option<Move> {
        self.open.as_ref().map(|m| m.so_far(p))
    }

    /// The controls now command `now` (at time `t`, piston at `z`): if that is another target,
    /// the move in progress ends here (and is returned) and a move to `now` starts, from the
    /// last target commanded (also when the controls commanded none in between, as while the
    /// sleeve turns).
    pub fn controls_changed(
        &mut self,
        now: Option<Target>,
        t: f64,
        z: f64,
        p: &Params,
    ) -> Option<Move> {
        if now == self.commanded {
            return None;
        }
        if let Some(m) = self.open.as_ref().filter(|m| m.t_start == t) {
            // Another change at the instant the open move began (a scenario's events at one
            // time): one control change, so one move, from where the first came from.
            let from = m.from;
            self.open = now
                .filter(|&to| Some(to) != from)
                .map(|to| OpenMove::start(from, to, t, z));
            self.commanded = now;
            if now.is_some() {
                self.last_target = now;
            }
            return None;
        }
        let ended = self.finish(t, z, p);
        self.open = now.map(|to| OpenMove::start(self.last_target, to, t, z));
        self.commanded = now;
        if now.is_some() {
            self.last_target = now;
        }
        ended
    }

    /// Records z on the fine grid up to `hi` from a piece of trajectory (for the move in
    /// progress).
    pub fn feed_until(&mut self, view: &StepView, hi: f64) {
        match self.open.as_mut() {
            // z only: this is 30 000 samples per paper move.
            Some(m) => self.fine.feed_z_until(view, hi, |t, z| {
                if t > m.t_start {
                    m.trace.push(t, z);
                }
            }),
            None => self.fine.skip_until(view, hi),
        }
    }

    /// From `t` on the fine grid has no end (a scenario's run continues under the operator).
    pub fn open_ended(&mut self, t: f64) {
        self.fine = GridSampler::from_time(self.fine.dt(), t + 0.5 * self.fine.dt());
    }

    /// Ends the move in progress at `t` (piston at `z`), e.g. when the run ends.
    pub fn finish(&mut self, t_end: f64, z_end: f64, p: &Params) -> Option<Move> {
        let mut m = self.open.take()?;
        if m.trace.last().0 < t_end {
            m.trace.push(t_end, z_end);
        }
        Some(Move {
            t_end,
            z_end,
            ..m.so_far(p)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::paper::ROWS;
    use crate::analysis::quality::quality_factors;
    use crate::run::{on_sample, run_scenario, Fanout, Log, Sink};
    use crate::scenario::{builtin, BUILTIN};
    use crate::sim::SimConfig;

    fn bits(q: &QualityFactors) -> [u64; 5] {
        [
            q.overshoot_pct.to_bits(),
            q.setting_time_ms.to_bits(),
            q.time_constant_ms.to_bits(),
            q.oscillation_pct.to_bits(),
            q.deviation_mm.to_bits(),
        ]
    }

    /// Every shipped scenario, two seconds longer (at rest, where a whole trace grows and the
    /// tracker's does not), sampled on the fine grid beside the run: each move's factors are
    /// those of the whole fine-grid trace, bit for bit.
    #[test]
    fn the_trackers_factors_are_those_of_the_whole_trace() {
        let params = Params::paper().unwrap();
        for (name, _) in BUILTIN {
            let sc = builtin(name).unwrap();
            let sc = sc.clone().with_duration(sc.duration + 2.0, "test").unwrap();
            let mut samples: Vec<(f64, f64)> = Vec::new();
            let mut log = Log::default();
            let mut grid = on_sample(|s| {
                samples.push((s.t, s.state.z));
                Ok(())
            });
            {
                let mut sinks: [&mut dyn Sink; 2] = [&mut grid, &mut log];
                run_scenario(
                    &params,
                    &sc,
                    SimConfig::default(),
                    Some(FINE_DT),
                    &mut Fanout(&mut sinks),
                )
                .unwrap();
            }
            assert!(!log.moves.is_empty(), "{name}: no move");
            for m in &log.moves {
                let mut trace = vec![(m.t_start, m.z_start)];
                trace.extend(
                    samples
                        .iter()
                        .filter(|&&(t, _)| t > m.t_start && t <= m.t_end),
                );
                if trace.last().is_some_and(|&(t, _)| t < m.t_end) {
                    trace.push((m.t_end, m.z_end));
                }
                let full = quality_factors(&trace, m.t_start, m.z_start, m.z_target);
                assert_eq!(bits(&m.factors), bits(&full), "{name}: {m:?} vs {full:?}");
            }
        }
    }

    fn moves_of(params: &Params, sc: &crate::scenario::Scenario) -> Vec<Move> {
        let mut log = Log::default();
        run_scenario(params, sc, SimConfig::default(), None, &mut log).unwrap();
        log.moves
    }

    /// A move reports factors only when it happened: the paper's move settles; the same move
    /// cut off mid-travel, or with a friction the piston cannot break, has none (|Δz| only).
    #[test]
    fn factors_only_for_moves_that_happened() {
        let paper = Params::paper().unwrap();
        let sc = builtin("paper_no_damper.toml").unwrap();
        let m = moves_of(&paper, &sc);
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].outcome, Outcome::Settled);
        assert!(m[0].settled_factors().is_some());
        let t_p = &ROWS[1];
        assert_eq!(m[0].factor(t_p), Some(m[0].factors.setting_time_ms));

        // cut off 0.1 ms before the piston would have rested: no t_p, T, δp or δ0
        let short = sc.clone().with_duration(0.03, "test").unwrap();
        let m = moves_of(&paper, &short);
        assert_eq!(m[0].outcome, Outcome::Unsettled, "{m:?}");
        assert_eq!(m[0].factor(t_p), None);
        let dev = ROWS.iter().find(|r| r.field == "deviation_mm").unwrap();
        assert_eq!(m[0].factor(dev), Some(m[0].factors.deviation_mm));
        let r = m[0].reported_factors();
        assert_eq!(
            (
                r.overshoot_pct,
                r.setting_time_ms,
                r.time_constant_ms,
                r.oscillation_pct
            ),
            (None, None, None, None)
        );
        assert!(m[0]
            .factors_text(", ")
            .starts_with("no factors: the piston had not settled"));

        // a friction the pressures cannot beat: the piston never leaves target 3
        let mut stuck = paper.clone();
        stuck.F_c = 1e9;
        let m = moves_of(&stuck, &sc);
        assert_eq!(m[0].outcome, Outcome::NoTravel, "{m:?}");
        assert!(m[0].settled_factors().is_none());
        assert!((m[0].factors.deviation_mm - 40.0).abs() < 1e-6, "{m:?}");
    }

    /// The reported factors (the JSON's) and the table's `needs_settling` say the same.
    #[test]
    fn the_reported_factors_follow_the_tables_needs_settling() {
        let paper = Params::paper().unwrap();
        let sc = builtin("paper_no_damper.toml").unwrap();
        let short = sc.with_duration(0.03, "test").unwrap();
        for m in moves_of(&paper, &short) {
            let json = serde_json::to_value(m.reported_factors()).unwrap();
            for r in &ROWS {
                assert_eq!(json[r.field].as_f64(), m.factor(r), "{}", r.field);
            }
        }
    }

    /// Many changes at one instant are one control change: one move, from where the first
    /// came from (a scenario listing 2000 events at t = 0.05 made 1999 zero-length moves).
    #[test]
    fn changes_at_one_instant_make_one_move() {
        let paper = Params::paper().unwrap();
        let mut text = String::from(
            "name = \"many at once\"\nduration = 0.3\n[start]\nposition = 3\ndamper = false\n",
        );
        for k in 0..200 {
            let (v1, v2) = if k % 2 == 0 {
                (true, false)
            } else {
                (false, true)
            };
            text.push_str(&format!(
                "[[events]]\nt = 0.05\nvalve_1 = {v1}\nvalve_2 = {v2}\n"
            ));
        }
        // the last pair leaves valve II open: back to target 3, so no move at all ...
        let sc = crate::scenario::Scenario::from_toml_str(&text, "test").unwrap();
        assert!(
            moves_of(&paper, &sc).is_empty(),
            "{:?}",
            moves_of(&paper, &sc)
        );
        // ... one more leaves valve I open: one move 3 -> 1 from t = 0.05
        text.push_str("[[events]]\nt = 0.05\nvalve_1 = true\nvalve_2 = false\n");
        let sc = crate::scenario::Scenario::from_toml_str(&text, "test").unwrap();
        let m = moves_of(&paper, &sc);
        assert_eq!(m.len(), 1, "{m:?}");
        assert_eq!((m[0].from, m[0].to, m[0].t_start), (Some(3), 1, 0.05));
        assert_eq!(m[0].outcome, Outcome::Settled);
    }
}
