//! The hydraulic steady state with the piston held (SPEC §9, "Initial state"), and the
//! friction dead band around a target that follows from it.

use nalgebra::{DMatrix, DVector};

use super::controls::Controls;
use super::damper;
use super::hydraulics::throttle_flow;
use super::piston::{pressure_force, Friction};
use super::state::{ix, State, N_FULL, SCALES};
use super::system::CylinderModel;
use crate::solver::{OdeSystem, Radau5, Step, Tolerances};

/// The steady state could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("no hydraulic steady state found with the piston held at z = {z} m: {why}")]
pub struct SteadyError {
    pub z: f64,
    pub why: SteadyCause,
}

/// Why the steady state could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SteadyCause {
    #[error("{0}")]
    Solver(String),
    #[error("singular Jacobian")]
    Singular,
    #[error("Newton stalled (residual {0:.3e})")]
    Stalled(f64),
    #[error("Newton did not converge in 60 iterations")]
    NoConvergence,
    #[error("no target is commanded")]
    NoTarget,
}

/// The held-piston system used to relax the pressures.
struct Held<'a> {
    model: &'a CylinderModel,
    controls: Controls,
    rest: State,
}

impl OdeSystem for Held<'_> {
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let x = State::from_slice(y, &self.rest);
        self.model
            .derivatives(&x, &self.controls, Friction::Stuck, dy);
    }
    fn sparsity(&self) -> Option<&[u64]> {
        Some(&super::system::SPARSITY)
    }
}

/// The unknowns of the steady state: every state but v_z and z (which are held).
fn unknowns(damper: bool) -> Vec<usize> {
    let mut u = vec![ix::P_L1, ix::P_L2, ix::Q_L1, ix::Q_L2, ix::P1, ix::P2];
    if damper {
        u.extend([ix::Y, ix::V_Y, ix::P_A]);
    }
    u
}

/// The steady state with the piston held at `z` under `controls`: all derivatives zero.
/// With the damper off, the damper's states are set to the steady state it would have when
/// connected, so switching it on later starts from a charged accumulator.
pub fn steady_state(
    model: &CylinderModel,
    controls: &Controls,
    z: f64,
) -> Result<State, SteadyError> {
    let p = &model.params;
    let fail = |why: SteadyCause| SteadyError { z, why };
    let base = Controls {
        damper: false,
        ..*controls
    };
    let mut x = first_guess(model, &base, z);
    if newton(model, &base, &mut x, false).is_err() {
        // Far from the guess: relax the held-piston hydraulics with the stiff solver first.
        x = relax(model, &base, first_guess(model, &base, z)).map_err(fail)?;
    }
    // The damper's start values (SPEC §9), then one Newton solve of everything together.
    let pa = x.p2 * p.R_a / (p.R_a + p.R_td);
    let d = damper::flows(p, &model.derived, x.p1, x.p2, 0.0, 0.0, pa);
    x.p_a = pa;
    x.y = (p.C_s * (p.A_t * d.dp_bridge - p.F_s0)).max(0.0);
    x.v_y = 0.0;
    let with_damper = Controls {
        damper: true,
        ..*controls
    };
    let mut xd = x;
    newton(model, &with_damper, &mut xd, true).map_err(fail)?;
    if controls.damper {
        Ok(xd)
    } else {
        Ok(State {
            y: xd.y,
            v_y: xd.v_y,
            p_a: xd.p_a,
            ..x
        })
    }
}

/// A guess per chamber: with p1 = p2 the chambers do not exchange flow, so each chamber's
/// pressure balances its throttle and conduit against its own outflow; found by bisection.
fn first_guess(model: &CylinderModel, c: &Controls, z: f64) -> State {
    let p = &model.params;
    // Outflows of chambers 1 and 2 with both at pressure pc.
    let outflow = |pc: f64| -> [f64; 2] {
        let f = model.flows(
            &State {
                p1: pc,
                p2: pc,
                z,
                ..State::default()
            },
            c,
        );
        [f.Q_out1, f.Q_out2]
    };
    let mut chamber = [0.0; 2];
    for (i, out) in chamber.iter_mut().enumerate() {
        // g(pc) = supply flow at p_l = pc + R_l·Q − outflow: positive at pc = p_z, negative at p0.
        let g = |pc: f64| {
            let q = outflow(pc)[i];
            throttle_flow(p, pc + p.R_l * q) - q
        };
        let (mut lo, mut hi) = (p.p_z, p.p0);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if g(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        *out = 0.5 * (lo + hi);
    }
    let q = [outflow(chamber[0])[0], outflow(chamber[1])[1]];
    State {
        p_l1: chamber[0] + p.R_l * q[0],
        p_l2: chamber[1] + p.R_l * q[1],
        Q_l1: q[0],
        Q_l2: q[1],
        p1: chamber[0],
        p2: chamber[1],
        z,
        ..State::default()
    }
}

/// Integrates the held-piston hydraulics (8 states) for 0.5 s towards their steady state.
fn relax(model: &CylinderModel, base: &Controls, x: State) -> Result<State, SteadyCause> {
    let sys = Held {
        model,
        controls: *base,
        rest: x,
    };
    let mut solver = Radau5::new(8, Tolerances::relative_to(1e-6, &SCALES[..8]), &SCALES[..8]);
    let mut y = x.to_array()[..8].to_vec();
    let (mut t, t_end) = (0.0, 0.5);
    let mut step = Step::default();
    while t < t_end {
        solver
            .step(&sys, t, &y, t_end, &mut step)
            .map_err(|e| SteadyCause::Solver(e.to_string()))?;
        t = step.t1();
        y = step.y1();
    }
    let mut x = State::from_slice(&y, &x);
    newton(model, base, &mut x, false)?;
    Ok(x)
}

/// Damped Newton on the held-piston residual, with a finite-difference Jacobian.
fn newton(
    model: &CylinderModel,
    controls: &Controls,
    x: &mut State,
    damper: bool,
) -> Result<(), SteadyCause> {
    let idx = unknowns(damper);
    let k = idx.len();
    let resid = |x: &State| -> Vec<f64> {
        let mut dx = [0.0; N_FULL];
        model.derivatives(x, controls, Friction::Stuck, &mut dx);
        idx.iter().map(|&i| dx[i]).collect()
    };
    let put = |x: &State, u: &[f64]| -> State {
        let mut a = x.to_array();
        for (j, &i) in idx.iter().enumerate() {
            a[i] = u[j];
        }
        State::from_slice(&a, x)
    };
    let mut u: Vec<f64> = idx.iter().map(|&i| x.to_array()[i]).collect();
    let mut r = resid(x);
    for _ in 0..60 {
        let mut jac = DMatrix::<f64>::zeros(k, k);
        for j in 0..k {
            let h = 1e-7 * u[j].abs().max(SCALES[idx[j]] * 1e-6);
            let mut up = u.clone();
            up[j] += h;
            let rp = resid(&put(x, &up));
            for i in 0..k {
                jac[(i, j)] = (rp[i] - r[i]) / h;
            }
        }
        // Weigh residuals by the diagonal so the line search compares like with like.
        let w: Vec<f64> = (0..k)
            .map(|i| 1.0 / (jac[(i, i)].abs() * SCALES[idx[i]]).max(1e-300))
            .collect();
        let norm = |r: &[f64]| {
            r.iter()
                .zip(&w)
                .map(|(a, b)| (a * b).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let mut delta = DVector::from_iterator(k, r.iter().map(|v| -v));
        if !jac.lu().solve_mut(&mut delta) {
            return Err(SteadyCause::Singular);
        }
        let n0 = norm(&r);
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..30 {
            let trial: Vec<f64> = u
                .iter()
                .zip(delta.iter())
                .map(|(a, d)| a + lambda * d)
                .collect();
            let rt = resid(&put(x, &trial));
            if rt.iter().all(|v| v.is_finite()) && norm(&rt) <= n0 * (1.0 - 1e-4 * lambda)
                || n0 == 0.0
            {
                u = trial;
                r = rt;
                accepted = true;
                break;
            }
            lambda *= 0.5;
        }
        *x = put(x, &u);
        let step: f64 = delta
            .iter()
            .zip(&idx)
            .map(|(d, &i)| (lambda * d / SCALES[i]).abs())
            .fold(0.0, f64::max);
        if step < 1e-15 || (!accepted && norm(&r) < 1e-9) {
            return Ok(());
        }
        if !accepted {
            return Err(SteadyCause::Stalled(norm(&r)));
        }
    }
    Err(SteadyCause::NoConvergence)
}

/// The pressure force A·(p1 − p2) of the held steady state at z \[N\].
pub fn held_force(model: &CylinderModel, controls: &Controls, z: f64) -> Result<f64, SteadyError> {
    let x = steady_state(model, controls, z)?;
    Ok(pressure_force(&model.params, x.p1, x.p2))
}

/// The friction dead band around the commanded target: the interval of z in which the held
/// steady state's pressure force does not overcome Coulomb friction, so a piston that stops
/// there stays stuck \[m\]. Found by bisection within one slot width of the target.
pub fn dead_band(model: &CylinderModel, controls: &Controls) -> Result<(f64, f64), SteadyError> {
    let p = &model.params;
    let target = controls.target().ok_or(SteadyError {
        z: f64::NAN,
        why: SteadyCause::NoTarget,
    })?;
    let zk = target.position(p);
    let reach = p.b;
    let inside = |z: f64| held_force(model, controls, z).map(|f| f.abs() <= p.F_c);
    let edge = |dir: f64| -> Result<f64, SteadyError> {
        let (mut a, mut b) = (zk, zk + dir * reach);
        if inside(b)? {
            return Ok(b);
        }
        for _ in 0..40 {
            let m = 0.5 * (a + b);
            if inside(m)? {
                a = m;
            } else {
                b = m;
            }
        }
        Ok(a)
    };
    Ok((edge(-1.0)?, edge(1.0)?))
}
