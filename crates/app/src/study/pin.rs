//! A study's point loaded as a pin: its run again, sampled as the window samples
//! ([`crate::pins::batch_of_scenario`], the path of the "paper A/B" pins), on a thread
//! of its own so the click does not stall the window; [`PinJob::poll`] hands it over.

use std::sync::mpsc::{channel, Receiver, TryRecvError};

use crate::history::History;
use hydropos_core::model::{Controls, Params};
use hydropos_core::run::Log;
use hydropos_core::study::run::{params_with, Study};

/// A finished point's run, ready to pin.
pub struct PointRun {
    /// The legend's source, e.g. "study F_c = 80 N (paper 3 -> 1)".
    pub source: String,
    pub history: History,
    pub log: Log,
    pub modes: hydropos_core::analysis::modes::ModesAlong,
    pub params: Params,
    pub controls: Controls,
}

/// A point's run being made.
pub struct PinJob {
    /// Which point of the study.
    pub index: usize,
    rx: Receiver<Result<PointRun, String>>,
}

impl PinJob {
    /// Runs point `k` of `study` (`what`: its value as the legend says it).
    pub fn start(study: &Study, k: usize, what: String) -> Self {
        let (tx, rx) = channel();
        let base = study.base.to_toml();
        let overrides = study.plan.overrides(k);
        let scenario = study.scenario.clone();
        let spawned = std::thread::Builder::new().name("study-pin".into()).spawn({
            let tx = tx.clone();
            move || {
                let r = params_with(&base, &overrides)
                    .map_err(|e| e.to_string())
                    .and_then(|params| {
                        crate::pins::batch_of_scenario(&params, &scenario)
                            .map(|b| PointRun {
                                source: format!("study {what} ({})", b.name),
                                history: b.history,
                                log: b.log,
                                modes: b.modes,
                                params,
                                controls: b.controls,
                            })
                            .map_err(|e| format!("{e:#}"))
                    });
                let _ = tx.send(r);
            }
        });
        if let Err(e) = spawned {
            let _ = tx.send(Err(format!("cannot start the run's thread: {e}")));
        }
        Self { index: k, rx }
    }

    /// The run once it is made (never waits).
    pub fn poll(&self) -> Option<Result<PointRun, String>> {
        match self.rx.try_recv() {
            Ok(r) => Some(r),
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => Some(Err("the run's thread stopped".into())),
        }
    }
}
