//! The states' paper symbols and a plain name for a mode from the states that take part in it.

use crate::model::state::N_FULL;

/// The paper's symbol of each state, in the order of [`crate::model::state::ix`].
pub const SYMBOLS: [&str; N_FULL] = [
    "p_l1", "p_l2", "Q_l1", "Q_l2", "p1", "p2", "v_z", "z", "y", "v_y", "p_a",
];

/// The parts of the circuit a mode can belong to, with the states that make them up: each
/// side's conduit and chamber on its own, so that a name says which side rings.
const PARTS: [(&str, &[&str]); 10] = [
    ("conduit pressure p_l1", &["p_l1"]),
    ("conduit pressure p_l2", &["p_l2"]),
    ("conduit flow Q_l1", &["Q_l1"]),
    ("conduit flow Q_l2", &["Q_l2"]),
    ("chamber pressure p1", &["p1"]),
    ("chamber pressure p2", &["p2"]),
    ("piston", &["v_z"]),
    ("positioning loop", &["z"]),
    ("damper spool", &["y", "v_y"]),
    ("accumulator", &["p_a"]),
];

/// A part is named when it holds at least this share of the mode (at most [`MAX_PARTS`] of
/// them, largest first); the largest part is named always.
pub const NAMED_SHARE: f64 = 0.25;
/// The most parts a name lists.
pub const MAX_PARTS: usize = 3;

/// The plain name of a mode from its participation shares (symbol, share): the parts of
/// the circuit holding a large share, largest first, joined by " + " ("chamber pressure p1 +
/// conduit flow Q_l1"). Symbols of no part (a test system's) are parts of their own.
pub fn name(shares: &[(&'static str, f64)]) -> String {
    let symbols: Vec<&'static str> = shares.iter().map(|s| s.0).collect();
    let values: Vec<f64> = shares.iter().map(|s| s.1).collect();
    Parts::of(&symbols).name(&values)
}

/// The parts of a list of states, looked up once: every mode of an instant has the same
/// states, and the look-up by symbol was most of the cost of naming them.
#[derive(Debug, Clone, PartialEq)]
pub struct Parts {
    /// The distinct parts in the order the states first name them.
    labels: Vec<&'static str>,
    /// Each state's index into `labels`.
    of_state: Vec<usize>,
}

impl Parts {
    /// The parts of states `symbols`.
    pub fn of(symbols: &[&'static str]) -> Self {
        let mut labels: Vec<&'static str> = Vec::new();
        let of_state = symbols
            .iter()
            .map(|&sym| {
                let part = PARTS
                    .iter()
                    .find(|(_, states)| states.contains(&sym))
                    .map_or(sym, |(name, _)| name);
                labels.iter().position(|&l| l == part).unwrap_or_else(|| {
                    labels.push(part);
                    labels.len() - 1
                })
            })
            .collect();
        Self { labels, of_state }
    }

    /// The name ([`name`]) of a mode whose states, in the order given to [`Parts::of`], hold
    /// `shares`.
    pub fn name(&self, shares: &[f64]) -> String {
        let mut sums = vec![0.0; self.labels.len()];
        for (&k, &share) in self.of_state.iter().zip(shares) {
            sums[k] += share;
        }
        // a stable sort of the parts in first-named order: ties as the sort of (part, share)
        let mut order: Vec<usize> = (0..sums.len()).collect();
        order.sort_by(|&a, &b| sums[b].total_cmp(&sums[a]));
        let mut out = String::new();
        for (k, &p) in order
            .iter()
            .enumerate()
            .filter(|&(k, &p)| k == 0 || sums[p] >= NAMED_SHARE)
            .take(MAX_PARTS)
        {
            if k > 0 {
                out.push_str(" + ");
            }
            out.push_str(self.labels[p]);
        }
        out
    }
}

/// The families of parts a mode's colour and legend go by (the window's pole map and
/// strip), in the order of [`family`]'s indices.
pub const FAMILIES: [&str; 6] = [
    "conduit",
    "chambers",
    "piston",
    "positioning loop",
    "damper spool",
    "accumulator",
];

/// The family (an index into [`FAMILIES`]) of a state's symbol; an unknown symbol (a test
/// system's) counts as a chamber.
pub fn family(symbol: &str) -> usize {
    match symbol {
        "p_l1" | "p_l2" | "Q_l1" | "Q_l2" => 0,
        "v_z" => 2,
        "z" => 3,
        "y" | "v_y" => 4,
        "p_a" => 5,
        _ => 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The name as it was made before [`Parts`] (the reference of the test below).
    fn name_before(shares: &[(&'static str, f64)]) -> String {
        let mut parts: Vec<(&str, f64)> = Vec::new();
        for &(sym, share) in shares {
            let part = PARTS
                .iter()
                .find(|(_, states)| states.contains(&sym))
                .map_or(sym, |(name, _)| name);
            match parts.iter_mut().find(|(n, _)| *n == part) {
                Some((_, s)) => *s += share,
                None => parts.push((part, share)),
            }
        }
        parts.sort_by(|a, b| b.1.total_cmp(&a.1));
        let named: Vec<&str> = parts
            .iter()
            .enumerate()
            .filter(|(k, (_, s))| *k == 0 || *s >= NAMED_SHARE)
            .take(MAX_PARTS)
            .map(|(_, (n, _))| *n)
            .collect();
        named.join(" + ")
    }

    #[test]
    fn parts_name_as_before_ties_included() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
        let syms: Vec<&'static str> = SYMBOLS.iter().copied().chain(["x", "x", "w"]).collect();
        let parts = Parts::of(&syms);
        for case in 0..2000 {
            // coarse shares make ties between parts common
            let v: Vec<f64> = syms
                .iter()
                .map(|_| {
                    if case % 2 == 0 {
                        f64::from(rng.random_range(0..4u8)) / 8.0
                    } else {
                        rng.random::<f64>()
                    }
                })
                .collect();
            let pairs: Vec<(&'static str, f64)> = syms.iter().copied().zip(v.clone()).collect();
            assert_eq!(parts.name(&v), name_before(&pairs));
            assert_eq!(name(&pairs), name_before(&pairs));
        }
    }

    #[test]
    fn the_largest_part_names_the_mode() {
        assert_eq!(
            name(&[("y", 0.2), ("v_y", 0.2), ("p2", 0.3)]),
            "damper spool + chamber pressure p2"
        );
        assert_eq!(
            name(&[("Q_l1", 0.45), ("p1", 0.5), ("p_l1", 0.05)]),
            "chamber pressure p1 + conduit flow Q_l1"
        );
        assert_eq!(name(&[("x", 0.2), ("v", 0.1)]), "x");
    }
}
