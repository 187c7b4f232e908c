//! The run's owner: the one [`Runner`] (and so the one copy of the parameters), what the run
//! has emitted (the plotted history, the log, the probes), its checkpoints, the pinned
//! reference runs, and the cutaway's meshes built from its parameters.

use std::sync::Arc;

use hydropos_core::analysis::modes::{self, ModesAlong};
use hydropos_core::model::Params;
use hydropos_core::run::{Fanout, Log, RunError, Runner, Sink};
use hydropos_core::scenario::Scenario;
use hydropos_scene::SceneMeshes;

use super::outputs::WindowOutputs;
use crate::history::History;
use crate::pins::Pins;
use crate::probes::Probes;
use crate::timeline::Timeline;

/// The run and what it made.
pub struct Run {
    /// The run driver: the simulation, the scenario being played, the sampling and the moves.
    pub runner: Runner,
    /// The plotted samples (a sink of the run).
    pub history: History,
    /// Finished moves with their quality factors, the model's events and the control changes
    /// (a sink of the run).
    pub log: Log,
    /// The bond-graph probes (a sink of the run; `app::probes`).
    pub probes: Probes,
    /// The linearised modes along the run, every millisecond (a sink of the run; the Modes
    /// panel's strip).
    pub modes: ModesAlong,
    /// Checkpoints of the run, to show any past instant exactly.
    pub timeline: Timeline,
    /// Reference runs drawn over this one.
    pub pins: Pins,
    /// The cutaway's meshes, built from the runner's parameters (only by
    /// `rebuild_scene`).
    pub scene: Arc<SceneMeshes>,
    /// Bumped whenever `scene` is rebuilt, so the GPU copy follows.
    pub scene_generation: u64,
    /// The scenario the history was started from: kept after the scenario ends and the
    /// operator takes over (the runner's own scenario is gone then), for what names the
    /// history (pins, figures, the scenario list's choice) and for a study of it.
    played: Option<Scenario>,
}

impl Run {
    pub fn new(runner: Runner) -> Self {
        let scene = Arc::new(SceneMeshes::build(runner.params()));
        let modes = ModesAlong::new(runner.model().clone(), modes::sink::EVERY_S);
        Self {
            runner,
            history: History::default(),
            log: Log::default(),
            probes: Probes::default(),
            modes,
            timeline: Timeline::default(),
            pins: Pins::default(),
            scene,
            scene_generation: 1,
            played: None,
        }
    }

    /// The parameters in force (the runner's: the window holds no other copy).
    pub fn params(&self) -> &Params {
        self.runner.params()
    }

    /// The scenario the history was started from, also after it has ended.
    pub fn played(&self) -> Option<&Scenario> {
        self.played.as_ref()
    }

    /// The one list of the window's sinks, fed in this order: the history, the log, the
    /// outputs (the recording, if any), the probes and the modes. `outputs` is left out
    /// where the run re-serves what the outputs have already taken (a branch).
    fn with_sinks<R>(
        history: &mut History,
        log: &mut Log,
        outputs: Option<&mut WindowOutputs>,
        probes: &mut Probes,
        modes: &mut ModesAlong,
        f: impl FnOnce(&mut dyn Sink) -> R,
    ) -> R {
        let mut outputs = outputs;
        let mut sinks: [&mut dyn Sink; 5] = [history, log, &mut outputs, probes, modes];
        f(&mut Fanout(&mut sinks))
    }

    /// Runs `f` on the runner with every sink of the window.
    pub fn drive<R>(
        &mut self,
        outputs: &mut WindowOutputs,
        f: impl FnOnce(&mut Runner, &mut dyn Sink) -> R,
    ) -> R {
        self.probes.follow(self.runner.model());
        let runner = &mut self.runner;
        Self::with_sinks(
            &mut self.history,
            &mut self.log,
            Some(outputs),
            &mut self.probes,
            &mut self.modes,
            |sink| f(runner, sink),
        )
    }

    /// A new run in place of this one (the pins stay): its own history, log and time line.
    pub fn restart(&mut self, runner: Runner, played: Option<Scenario>) {
        let params_changed = runner.params() != self.params();
        self.runner = runner;
        self.history.clear();
        self.probes.clear_samples();
        self.modes.clear();
        self.modes.follow(self.runner.model());
        self.log = Log::default();
        self.timeline.clear();
        self.played = played;
        if params_changed {
            self.rebuild_scene();
        }
    }

    /// The run goes on from the present state with the parameters `p` (told to the sinks),
    /// and the cutaway is rebuilt for them.
    pub fn set_params(&mut self, p: Params, outputs: &mut WindowOutputs) {
        self.drive(outputs, |runner, sink| runner.set_params(p, sink));
        self.rebuild_scene();
    }

    /// The one place the cutaway's meshes are built after the parameters changed.
    fn rebuild_scene(&mut self) {
        self.scene = Arc::new(SceneMeshes::build(self.runner.params()));
        self.scene_generation += 1;
    }

    /// Keeps a checkpoint now (after an operator action: a clone would not make it itself).
    pub fn checkpoint(&mut self) {
        self.timeline
            .push(&self.runner, self.history.len(), &self.log);
    }

    /// Keeps a checkpoint if the run has gone far enough since the last one.
    pub fn maybe_checkpoint(&mut self) {
        self.timeline
            .maybe_push(&self.runner, self.history.len(), &self.log);
    }

    /// Discards what the run emitted after `t` \[s\] and makes it go on from there: the
    /// checkpoint before `t` is served again to it, into the history, log and probes cut back
    /// to that checkpoint (so they hold exactly what a run to `t` emits); the outputs are told
    /// of the branch (and of the parameters, if the branch undid a change). Returns whether it
    /// branched (false: no checkpoint before `t`).
    pub fn branch_at(&mut self, t: f64, outputs: &mut WindowOutputs) -> Result<bool, RunError> {
        let discarded_to = self.runner.time();
        let Some(ck) = self
            .timeline
            .index_for(t)
            .and_then(|i| self.timeline.get(i).cloned())
        else {
            return Ok(false);
        };
        self.history.truncate(ck.history_len);
        self.probes.truncate(ck.history_len);
        self.probes.follow(ck.runner.model());
        self.modes.truncate_after(ck.time());
        self.modes.follow(ck.runner.model());
        self.log.events.truncate(ck.events);
        self.log.moves.truncate(ck.moves);
        self.log.changes.truncate(ck.changes);
        let timeline = &mut self.timeline;
        let served = Self::with_sinks(
            &mut self.history,
            &mut self.log,
            None,
            &mut self.probes,
            &mut self.modes,
            |sink| timeline.branch_at(t, sink),
        )?;
        let Some((runner, _)) = served else {
            return Ok(false);
        };
        let before = self.runner.params().clone();
        self.runner = runner;
        outputs.branch(t, discarded_to);
        if self.runner.params() != &before {
            // a parameter changed after the branch point is undone with the rest
            outputs.params_changed(t, &before, self.runner.params());
            self.rebuild_scene();
        }
        self.checkpoint();
        Ok(true)
    }
}
