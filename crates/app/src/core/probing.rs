//! Probing bonds from the window: adding and removing a probe, its values over the whole
//! history re-served from the checkpoints (the probes themselves are `crate::probes`).

use hydropos_core::run::RunError;

use super::AppCore;
use crate::probes::{bond_name, full_graph, reconstruct, Probe, MAX_PROBES};

impl AppCore {
    /// Probes bond `id`: its effort, flow and power over the whole history (reconstructed
    /// from the checkpoints), then live.
    pub fn add_probe(&mut self, id: &str) {
        let Some(b) = full_graph()
            .bond_index(id)
            .and_then(|b| u8::try_from(b).ok())
        else {
            self.say(format!("no bond `{id}` in the bond graph"), true);
            return;
        };
        if self.run.probes.get(b).is_some() {
            self.say(
                format!("bond {} is probed already", bond_name(b.into())),
                false,
            );
            return;
        }
        if self.run.probes.probes.len() >= MAX_PROBES {
            self.say(
                format!("at most {MAX_PROBES} probes: remove one (✕ beside its panes' toggles) to probe bond {}", bond_name(b.into())),
                true,
            );
            return;
        }
        let start = std::time::Instant::now();
        self.run.probes.probes.push(Probe::new(b));
        self.run.probes.follow(self.run.runner.model());
        if let Err(e) = self.rebuild_probes() {
            self.run.probes.probes.retain(|p| p.bond != b);
            self.say(
                format!("cannot probe bond {}: {e}", bond_name(b.into())),
                true,
            );
            return;
        }
        self.say(
            format!(
                "probe on bond {}: e, f and P over the {} samples in the plots ({:.0} ms to re-serve the history)",
                bond_name(b.into()),
                self.run.history.len(),
                start.elapsed().as_secs_f64() * 1e3
            ),
            false,
        );
    }

    /// Stops probing bond `id`.
    pub fn remove_probe(&mut self, id: &str) {
        let Some(b) = full_graph().bond_index(id) else {
            return;
        };
        self.run.probes.probes.retain(|p| usize::from(p.bond) != b);
        if self.run.probes.is_empty() {
            self.run.probes.truncate(0);
        }
    }

    /// Every probe's values over the whole history, re-served from the checkpoints.
    fn rebuild_probes(&mut self) -> Result<(), RunError> {
        let bonds: Vec<u8> = self.run.probes.probes.iter().map(|p| p.bond).collect();
        let rows = reconstruct(&self.run.timeline, &self.run.history, self.time(), &bonds)?;
        self.run.probes.t = self.run.history.t.clone();
        for (k, p) in self.run.probes.probes.iter_mut().enumerate() {
            *p = Probe::new(p.bond);
            for r in &rows {
                p.push(r.get(k).copied().unwrap_or([f64::NAN; 3]));
            }
        }
        Ok(())
    }

    /// Puts the probes back in step with the history where something cut or restarted it
    /// without telling them (a guard: the restart and the branch do tell them).
    pub fn sync_probes(&mut self) {
        if self.run.probes.is_empty() || self.run.probes.in_step(&self.run.history) {
            return;
        }
        if let Err(e) = self.rebuild_probes() {
            self.run.probes.truncate(0);
            self.say(
                format!("the probes could not follow the history: {e}"),
                true,
            );
        }
    }
}
