//! Locating a zero of an event function on a step's dense output.

use super::dense::Step;
use super::radau::C;

/// Finds the first time in (step.t0, step.t1] at which `g` changes from `g0 = g(t0)` to the
/// opposite sign (or to zero), looking at the stage nodes first so that a crossing that
/// returns within the step is still seen. Returns the time, found by the Illinois method to
/// within `t_tol`.
pub fn locate<G: FnMut(&[f64]) -> f64>(step: &Step, g0: f64, mut g: G, t_tol: f64) -> Option<f64> {
    let n = step.n();
    let mut y = vec![0.0; n];
    let mut eval = |t: f64, y: &mut Vec<f64>| {
        step.interpolate(t, y);
        g(y)
    };
    let crossed = |a: f64, b: f64| (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0);
    let (mut ta, mut ga) = (step.t0, g0);
    for c in C {
        let tb = step.t0 + c * step.h;
        let gb = eval(tb, &mut y);
        if crossed(ga, gb) {
            return Some(illinois(&mut |t| eval(t, &mut y), ta, ga, tb, gb, t_tol));
        }
        ta = tb;
        ga = gb;
    }
    None
}

fn illinois<F: FnMut(f64) -> f64>(
    g: &mut F,
    mut a: f64,
    mut ga: f64,
    mut b: f64,
    mut gb: f64,
    tol: f64,
) -> f64 {
    let mut side = 0;
    for _ in 0..100 {
        if (b - a).abs() <= tol {
            break;
        }
        let c = if gb != ga {
            (a * gb - b * ga) / (gb - ga)
        } else {
            0.5 * (a + b)
        };
        let c = if c <= a.min(b) || c >= a.max(b) {
            0.5 * (a + b)
        } else {
            c
        };
        let gc = g(c);
        if (gc < 0.0) == (ga < 0.0) && gc != 0.0 {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        } else {
            b = c;
            gb = gc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
            if gc == 0.0 {
                break;
            }
        }
    }
    // The end on the far side of the crossing, so the event has really happened there.
    b
}
