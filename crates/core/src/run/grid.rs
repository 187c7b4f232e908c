//! Sampling a run on a fixed time grid k·dt from the solver's dense output.

use crate::model::State;
use crate::sim::StepView;

/// Emits samples at the grid times k·dt as the run is served, each from the piece of
/// trajectory that holds it, and the run's end itself when it is not on the grid.
#[derive(Debug, Clone)]
pub struct GridSampler {
    dt: f64,
    next: u64,
    end: f64,
    end_done: bool,
}

impl GridSampler {
    /// The grid 0, dt, 2·dt, … up to `end` (and `end` itself).
    pub fn new(dt: f64, end: f64) -> Self {
        Self {
            dt,
            next: 0,
            end,
            end_done: false,
        }
    }

    /// An open-ended grid whose first sample is the first grid time at or after `t`.
    pub fn from_time(dt: f64, t: f64) -> Self {
        Self {
            dt,
            next: (t / dt - 1e-9).ceil().max(0.0) as u64,
            end: f64::INFINITY,
            end_done: false,
        }
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    fn slack(&self) -> f64 {
        1e-9 * self.dt
    }

    /// The state `x` at time `t` before any piece exists (the start of a run): emitted if
    /// `t` is the next grid time.
    pub fn at_start(&mut self, t: f64, x: &State, f: &mut dyn FnMut(f64, &State)) {
        let tg = self.next as f64 * self.dt;
        if (tg - t).abs() <= self.slack() && tg <= self.end + self.slack() {
            f(tg.min(self.end), x);
            self.next += 1;
        }
    }

    /// Calls `f(t, state)` for every grid time not yet emitted up to `hi` (which `view` must
    /// cover), and for the end of the grid when `hi` reaches it.
    pub fn feed_until(&mut self, view: &StepView, hi: f64, f: &mut dyn FnMut(f64, &State)) {
        self.feed_by(view, hi, |v, t| v.state_at(t), |t, x| f(t, &x));
    }

    /// [`Self::feed_until`] for a reader of z only (`f(t, z)`): the same times and the same
    /// z, bit for bit, without interpolating the other states (nor z, when its polynomial
    /// is constant: [`crate::solver::dense::Component::constant`]). Generic over `f` and with
    /// z's polynomial copied out of the step, so the loop over a piece's ~50 grid times is
    /// one inlined body (this is 30 000 samples per paper move).
    #[inline]
    pub fn feed_z_until(&mut self, view: &StepView, hi: f64, f: impl FnMut(f64, f64)) {
        let (z, origin) = (view.z_component(), view.origin());
        // A stuck piston's z is constant: most of a move's grid times once it has settled.
        match z.constant() {
            Some(c) => self.feed_by(view, hi, |_, _| c, f),
            None => self.feed_by(view, hi, |_, t| z.at(t - origin), f),
        }
    }

    /// Moves past the grid times up to `hi` without reading the trajectory.
    pub fn skip_until(&mut self, view: &StepView, hi: f64) {
        self.feed_by(view, hi, |_, _| (), |_, _| {});
    }

    fn feed_by<X>(
        &mut self,
        view: &StepView,
        hi: f64,
        value: impl Fn(&StepView, f64) -> X,
        mut f: impl FnMut(f64, X),
    ) {
        let slack = self.slack();
        let hi = hi.min(self.end);
        let t1 = view.t1();
        loop {
            let t = self.next as f64 * self.dt;
            if t > hi + slack {
                break;
            }
            f(t.min(self.end), value(view, t.min(t1)));
            self.next += 1;
        }
        if !self.end_done && self.end.is_finite() && (hi - self.end).abs() <= slack {
            self.end_done = true;
            let last_grid = (self.next as f64 - 1.0) * self.dt;
            if (self.end - last_grid).abs() > slack {
                f(self.end, value(view, self.end.min(t1)));
            }
        }
    }
}
