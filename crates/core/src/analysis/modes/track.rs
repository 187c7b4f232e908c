//! Following each mode from one instant to the next, so that a mode along a run is one
//! series (the chamber mode's frequency falling as the piston travels).
//!
//! Modes are matched greedily by a distance that weighs how far the eigenvalue moved
//! relative to its size, |λ_a − λ_b| / (|λ_a| + |λ_b| + [`FLOOR`]), and how much its
//! participation changed, 1 − Σ_i min(share_a,i, share_b,i); a mode with no partner within
//! [`MAX_DISTANCE`] starts a new track, and a track with no partner ends (the piston sticking
//! removes v_z and z, a complex pair may split into two real modes). The floor keeps a real
//! eigenvalue near zero (z while the slot areas hardly depend on it: an integrator) on one
//! track as it wanders about 0 by a fraction of 1/s, where a log scale or the angle would
//! jump.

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

/// Eigenvalues this close to 0 \[1/s\] count as alike (a time constant of a second, slower
/// than anything a move of a fraction of a second shows).
pub const FLOOR: f64 = 1.0;

/// The distance between two modes (see the module's text).
pub fn distance(a: &Mode, b: &Mode) -> f64 {
    let size = |m: &Mode| m.re.hypot(m.im);
    let moved = (a.re - b.re).hypot(a.im - b.im) / (size(a) + size(b) + FLOOR);
    // Two instants in the same regime list the same states in the same order: then the
    // partner of each share is at its own index (the same sum, term by term, as the search
    // below, which a change of regime needs).
    let same_states = a.participation.len() == b.participation.len()
        && a.participation
            .iter()
            .zip(&b.participation)
            .all(|((s, _), (t, _))| s == t);
    let overlap: f64 = if same_states {
        a.participation
            .iter()
            .zip(&b.participation)
            .map(|((_, pa), (_, pb))| pa.min(*pb))
            .sum()
    } else {
        a.participation
            .iter()
            .map(|(s, pa)| {
                b.participation
                    .iter()
                    .find(|(t, _)| t == s)
                    .map_or(0.0, |(_, pb)| pa.min(*pb))
            })
            .sum()
    };
    moved + (1.0 - overlap).max(0.0)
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

#[cfg(test)]
mod tests {
    use super::*;
    use faer::c64;

    fn mode(re: f64, im: f64, shares: &[(&'static str, f64)]) -> Mode {
        let syms: Vec<&'static str> = shares.iter().map(|s| s.0).collect();
        let v: Vec<f64> = shares.iter().map(|s| s.1).collect();
        Mode::new(c64::new(re, im), &syms, &v, Vec::new())
    }

    #[test]
    fn the_same_states_in_the_same_order_give_the_searched_distance_to_the_bit() {
        let a = mode(-600.0, 1.1e4, &[("p1", 0.3), ("Q_l1", 0.6), ("z", 0.1)]);
        let b = mode(
            -610.0,
            1.2e4,
            &[("p1", 0.1 / 3.0), ("Q_l1", 0.7), ("z", 0.8 / 3.0)],
        );
        // the same shares listed in another order take the search
        let c = mode(
            -610.0,
            1.2e4,
            &[("z", 0.8 / 3.0), ("p1", 0.1 / 3.0), ("Q_l1", 0.7)],
        );
        assert_eq!(distance(&a, &b).to_bits(), distance(&a, &c).to_bits());
    }

    #[test]
    fn modes_keep_their_tracks_as_they_drift_and_new_ones_start() {
        let mut t = Tracker::new();
        let a = mode(-600.0, 1.1e4, &[("p1", 0.5), ("Q_l1", 0.5)]);
        let b = mode(0.17, 0.0, &[("z", 0.9), ("v_z", 0.1)]);
        let ids = t.assign(&[a.clone(), b.clone()]);
        // the chamber mode climbs 5 %, the integrator wanders across 0
        let a2 = mode(-620.0, 1.16e4, &[("p1", 0.52), ("Q_l1", 0.48)]);
        let b2 = mode(-0.002, 0.0, &[("z", 0.88), ("v_z", 0.12)]);
        let c = mode(-250.0, 720.0, &[("y", 0.5), ("v_y", 0.5)]);
        let ids2 = t.assign(&[c, b2, a2]);
        assert_eq!(ids2[1], ids[1]);
        assert_eq!(ids2[2], ids[0]);
        assert!(!ids.contains(&ids2[0]), "the spool's mode is new");
    }
}
