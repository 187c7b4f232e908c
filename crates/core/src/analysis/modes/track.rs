//! Following each mode from one instant to the next, so that a mode along a run is one
//! series (the chamber mode's frequency falling as the piston travels).
//!
//! Modes are matched greedily by a distance that weighs how far the eigenvalue moved on a
//! log scale (|ln|λ_a| − ln|λ_b||), how far its angle in the upper half-plane (its ζ) turned,
//! and how much its participation changed (1 − Σ_i min(share_a,i, share_b,i)); a mode with no
//! partner within [`MAX_DISTANCE`] starts a new track, and a track with no partner ends (the
//! piston sticking removes v_z and z, a complex pair may split into two real modes).

use super::Mode;

/// The farthest two modes may lie apart and still be one track.
pub const MAX_DISTANCE: f64 = 1.0;

/// A track's last mode.
#[derive(Debug, Clone)]
struct Last {
    id: usize,
    mode: Mode,
}

/// Hands out track ids to the modes of successive instants.
#[derive(Debug, Clone, Default)]
pub struct Tracker {
    last: Vec<Last>,
    next_id: usize,
}

/// The distance between two modes (see the module's text).
pub fn distance(a: &Mode, b: &Mode) -> f64 {
    let mag = |m: &Mode| m.re.hypot(m.im).max(f64::MIN_POSITIVE).ln();
    let angle = |m: &Mode| m.im.atan2(m.re);
    let overlap: f64 = a
        .participation
        .iter()
        .map(|(s, pa)| {
            b.participation
                .iter()
                .find(|(t, _)| t == s)
                .map_or(0.0, |(_, pb)| pa.min(*pb))
        })
        .sum();
    (mag(a) - mag(b)).abs() + (angle(a) - angle(b)).abs() + (1.0 - overlap).max(0.0)
}

impl Tracker {
    pub fn new() -> Self {
        Self::default()
    }

    /// The track id of each of `modes` (in their order).
    pub fn assign(&mut self, modes: &[Mode]) -> Vec<usize> {
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for (i, m) in modes.iter().enumerate() {
            for (k, l) in self.last.iter().enumerate() {
                let d = distance(&l.mode, m);
                if d <= MAX_DISTANCE {
                    pairs.push((d, i, k));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut ids = vec![usize::MAX; modes.len()];
        let mut taken = vec![false; self.last.len()];
        for (_, i, k) in pairs {
            if ids[i] == usize::MAX && !taken[k] {
                ids[i] = self.last[k].id;
                taken[k] = true;
            }
        }
        for id in ids.iter_mut().filter(|id| **id == usize::MAX) {
            *id = self.next_id;
            self.next_id += 1;
        }
        self.last = ids
            .iter()
            .zip(modes)
            .map(|(&id, m)| Last {
                id,
                mode: m.clone(),
            })
            .collect();
        ids
    }
}
