//! A study running behind the window: [`run_study`] (the code of `hydropos sweep`) on a
//! thread of its own with its pool, each finished row sent through a channel. The UI thread
//! only polls the channel ([`Job::poll`]): neither the live run nor a frame waits for a run.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{channel, Receiver, TryRecvError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use hydropos_core::study::run::{run_study, CaseError, Row, Study};

/// Called from the study's threads after each row (the window asks for a repaint).
pub type Wake = Arc<dyn Fn() + Send + Sync>;

enum Msg {
    Row(Row),
    /// The study could not start (its threads).
    Failed(String),
    Done,
}

/// A study in flight, or finished.
pub struct Job {
    pub study: Arc<Study>,
    /// Row `k` of the plan once it has come in.
    pub rows: Vec<Option<Row>>,
    rx: Receiver<Msg>,
    cancel: Arc<AtomicBool>,
    started: Instant,
    /// How long it took, once every row is in.
    pub took: Option<Duration>,
    /// Why it stopped before its rows, if it did.
    pub error: Option<String>,
    finished: bool,
}

/// The threads a study of the window gets: every core but one, which the window keeps for
/// the live run and the interface.
pub fn threads() -> usize {
    std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .saturating_sub(1)
        .max(1)
}

impl Job {
    /// Starts the study on `jobs` threads; `wake` is called after every row.
    pub fn start(study: Study, jobs: usize, wake: Option<Wake>) -> Self {
        let study = Arc::new(study);
        let n = study.plan.points.len();
        let (tx, rx) = channel();
        let cancel = Arc::new(AtomicBool::new(false));
        let (s2, c2) = (study.clone(), cancel.clone());
        let spawned = std::thread::Builder::new()
            .name("study".into())
            .spawn(move || {
                let send_row = |row: &Row| {
                    // the window may have gone: nobody is listening then
                    let _ = tx.send(Msg::Row(row.clone()));
                    if let Some(w) = &wake {
                        w();
                    }
                };
                let done = match run_study(&s2, Some(jobs), Some(&c2), &send_row) {
                    Ok(_) => Msg::Done,
                    Err(e) => Msg::Failed(e.to_string()),
                };
                let _ = tx.send(done);
                if let Some(w) = &wake {
                    w();
                }
            });
        let mut job = Self {
            study,
            rows: vec![None; n],
            rx,
            cancel,
            started: Instant::now(),
            took: None,
            error: None,
            finished: false,
        };
        if let Err(e) = spawned {
            job.error = Some(format!("cannot start the study's thread: {e}"));
            job.finished = true;
        }
        job
    }

    /// Takes the rows that came in since the last call (never waits); how many.
    pub fn poll(&mut self) -> usize {
        let mut got = 0;
        loop {
            match self.rx.try_recv() {
                Ok(Msg::Row(row)) => {
                    if let Some(slot) = self.rows.get_mut(row.index) {
                        *slot = Some(row);
                        got += 1;
                    }
                }
                Ok(Msg::Failed(e)) => {
                    self.error = Some(e);
                    self.finish();
                }
                Ok(Msg::Done) => self.finish(),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    if !self.finished {
                        self.error = Some("the study's thread stopped unexpectedly".into());
                        self.finish();
                    }
                    break;
                }
            }
        }
        got
    }

    fn finish(&mut self) {
        self.finished = true;
        self.took.get_or_insert(self.started.elapsed());
    }

    /// The plan's size.
    pub fn total(&self) -> usize {
        self.rows.len()
    }

    /// Rows in (run, failed or not run).
    pub fn done(&self) -> usize {
        self.rows.iter().filter(|r| r.is_some()).count()
    }

    /// Rows whose run failed or was refused (not those cancelled).
    pub fn failed(&self) -> usize {
        self.rows
            .iter()
            .flatten()
            .filter(|r| matches!(r.outcome, Err(CaseError::Refused(_) | CaseError::Failed(_))))
            .count()
    }

    /// Whether rows are still to come.
    pub fn running(&self) -> bool {
        !self.finished
    }

    /// Whether it was cancelled.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Seconds since it started (its duration once finished).
    pub fn elapsed(&self) -> f64 {
        self.took
            .unwrap_or_else(|| self.started.elapsed())
            .as_secs_f64()
    }

    /// Stops starting runs: those running finish, the others come in as not run.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }
}

impl Drop for Job {
    /// A study replaced or closed stops starting runs (its thread ends after those running).
    fn drop(&mut self) {
        self.cancel();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::setup::Setup;
    use hydropos_core::model::Params;

    #[test]
    fn rows_come_in_through_the_channel_in_plan_order_slots() {
        let p = Params::paper().unwrap();
        let s = Setup {
            n: 3,
            ..Setup::default()
        };
        let study = s.build(&p, None).unwrap();
        let direct: Vec<Row> = (0..3)
            .map(|k| study.run_one(&study.base.to_toml(), k))
            .collect();
        let mut job = Job::start(study, 2, None);
        let t0 = Instant::now();
        while job.running() {
            job.poll();
            assert!(t0.elapsed().as_secs() < 600, "the study did not finish");
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(job.done(), 3);
        assert_eq!(job.failed(), 0);
        for (k, r) in job.rows.iter().enumerate() {
            assert_eq!(r.as_ref().unwrap(), &direct[k]);
        }
    }
}
