//! Locating a zero of an event function on a step's dense output.

use super::dense::Step;
use super::radau::C;

/// Finds the first time in (step.t0, step.t1] at which `g` changes from `g0 = g(t0)` to the
/// opposite sign (or to zero), looking at the stage nodes first so that a crossing that
/// returns within the step is still seen. Returns the time, found by the Illinois method to
/// within `t_tol`.
pub fn locate<G: FnMut(&[f64]) -> f64>(step: &Step, g0: f64, mut g: G, t_tol: f64) -> Option<f64> {
    locate_t(step, g0, |_, y| g(y), t_tol)
}

/// [`locate`] for an event function of the step's (local) time as well as of the state: the
/// stick/slip test under a force that varies in time (a sine sweep's).
pub fn locate_t<G: FnMut(f64, &[f64]) -> f64>(
    step: &Step,
    g0: f64,
    mut g: G,
    t_tol: f64,
) -> Option<f64> {
    let n = step.n();
    // On the stack for the model's sizes: this runs two or three times per step.
    let mut stack = [0.0; 16];
    let mut heap = Vec::new();
    let y: &mut [f64] = if n <= stack.len() {
        &mut stack[..n]
    } else {
        heap.resize(n, 0.0);
        &mut heap
    };
    let crossed = |a: f64, b: f64| (a < 0.0 && b >= 0.0) || (a > 0.0 && b <= 0.0);
    let (mut ta, mut ga) = (step.t0, g0);
    for (k, c) in C.iter().enumerate() {
        let tb = step.t0 + c * step.h;
        // At a node the polynomial is y0 + Z_k: no basis to evaluate.
        step.node_into(k, y);
        let gb = g(tb, y);
        if crossed(ga, gb) {
            let mut eval = |t: f64| {
                step.interpolate(t, y);
                g(t, y)
            };
            return Some(illinois(&mut eval, ta, ga, tb, gb, t_tol));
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
