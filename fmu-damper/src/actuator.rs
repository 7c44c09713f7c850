//! Actuator dynamics shared by every controllable device: a pure transport delay followed
//! by a first-order lag, both exact for any sequence of communication steps.
//!
//! The signal that goes through it is the device's *physical control variable* (valve
//! damping coefficient, coil current), not the force: the controller electronics map the
//! force demand to a command at each communication point (sample and hold), the command
//! travels through the delay (computation, transport: [Riazian & Zarkandy] uses 10, 20, 30 ms) and the
//! drive answers with a first-order lag (coil inductance, valve: [Guglielmino 2008] §7.6, time
//! constant 5–20 ms, 11 ms by default). Lagging the control variable rather than the force
//! keeps every device physical: a lagged damping coefficient still gives `f = -c·v`, so a
//! semi-active device stays dissipative however fast the velocity reverses.
//!
//! Exactness. The command `u(s)` is piecewise constant and right-continuous: a value
//! recorded at `t_k` holds on `[t_k, t_{k+1})`. The delayed signal `u(s − delay)` is
//! therefore piecewise constant too, with breakpoints `t_k + delay`, which may fall anywhere
//! inside a communication step. [`Actuator::advance`] splits a step at those breakpoints
//! and advances the lag over each piece with the closed form
//! `y(s) = u + (y0 − u)·exp(−(s − s0)/tau)`, so the result does not depend on how the
//! master chooses its steps (variable steps included), up to rounding.
//!
//! Storage. The history is a time-stamped ring buffer (`VecDeque<(t_k, u_k)>`) allocated in
//! [`Actuator::configure`] (called from `initialize`) with room for `delay / MIN_STEP + 4`
//! entries, where [`MIN_STEP`] = 0.1 ms is the smallest communication step we plan for.
//! Entries older than `now − delay` are dropped at every step (their last value is kept in
//! `before`), so the buffer holds about `delay / h + 2` entries. Only if a master steps
//! faster than `MIN_STEP` for a whole delay does the buffer grow (amortized doubling, once;
//! it never shrinks), which is the only allocation after initialization.

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Smallest communication step the preallocated history is sized for.
pub const MIN_STEP: f64 = 1e-4;

/// Largest preallocation (entries): a 100 s delay does not reserve 16 MB up front.
const MAX_PREALLOCATION: usize = 1 << 16;

/// Relative tolerance on time stamps, the same as the FMI layer's on communication points:
/// a breakpoint `t_k + delay` that rounding puts a hair after `t + h` still counts as reached.
fn tolerance(t: f64) -> f64 {
    1e-9 * t.abs().max(1.0)
}

/// Integral over `[0, len]` of the lag output that starts at `y0` with constant input `u`.
pub fn lag_integral(u: f64, y0: f64, tau: f64, len: f64) -> f64 {
    if tau > 0.0 {
        u * len + (y0 - u) * tau * (-(-len / tau).exp_m1())
    } else {
        u * len
    }
}

/// Lag output after `len` from `y0` with constant input `u`.
pub fn lag_value(u: f64, y0: f64, tau: f64, len: f64) -> f64 {
    if tau > 0.0 {
        u + (y0 - u) * (-len / tau).exp()
    } else {
        u
    }
}

/// One piece of a step on which the delayed command is constant.
#[derive(Debug, Clone, Copy)]
pub struct Segment {
    /// Start of the piece (absolute time).
    pub s0: f64,
    /// Length of the piece (> 0).
    pub len: f64,
    /// Lag input (the delayed command) on the piece.
    pub u: f64,
    /// Lag output at `s0`.
    pub y0: f64,
    /// Lag time constant (0: the output equals the input).
    pub tau: f64,
    /// `exp(−len/tau)`, the lag's decay over the whole piece (0 without lag): computed once
    /// for the piece's end value, and what an integrator stepping the piece in one sub-step
    /// needs again.
    pub decay: f64,
}

impl Segment {
    /// Actuator output at `s0 + sigma`, `0 ≤ sigma ≤ len`.
    pub fn value(&self, sigma: f64) -> f64 {
        lag_value(self.u, self.y0, self.tau, sigma)
    }

    /// Actuator output at the end of the piece, `value(len)`.
    pub fn end_value(&self) -> f64 {
        if self.tau > 0.0 {
            self.u + (self.y0 - self.u) * self.decay
        } else {
            self.u
        }
    }

    /// Integral of the actuator output over the piece.
    pub fn integral(&self) -> f64 {
        lag_integral(self.u, self.y0, self.tau, self.len)
    }
}

/// Transport delay + first-order lag on one control variable.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Actuator {
    tau: f64,
    delay: f64,
    /// `(t_k, u_k)`: command `u_k` holds from `t_k` on; increasing `t_k`.
    history: VecDeque<(f64, f64)>,
    /// The command before the first entry of `history`.
    before: f64,
    /// Lag output at the time of the last `advance` (or at the start).
    y: f64,
    /// `exp(−len/tau)` of the piece length with these bits: a master stepping at a fixed
    /// step asks for the same decay every step. Not part of an FMU state.
    #[serde(skip)]
    decay_cache: Option<(u64, f64)>,
}

impl Actuator {
    /// Set the dynamics and the rest state (`initial` for the command before the start and
    /// for the lag output). Allocates the history; call from `initialize` only.
    pub fn configure(&mut self, tau: f64, delay: f64, initial: f64) -> Result<(), String> {
        if !(tau.is_finite() && tau >= 0.0) {
            return Err(format!(
                "parameter 'tau' = {tau}: the actuator time constant must be finite and >= 0"
            ));
        }
        if !(delay.is_finite() && delay >= 0.0) {
            return Err(format!(
                "parameter 'delay' = {delay}: the transport delay must be finite and >= 0"
            ));
        }
        self.tau = tau;
        self.delay = delay;
        let capacity = ((delay / MIN_STEP).ceil() as usize)
            .saturating_add(4)
            .min(MAX_PREALLOCATION);
        if self.history.capacity() < capacity {
            self.history = VecDeque::with_capacity(capacity);
        }
        self.history.clear();
        self.before = initial;
        self.y = initial;
        self.decay_cache = None;
        Ok(())
    }

    pub fn tau(&self) -> f64 {
        self.tau
    }

    pub fn delay(&self) -> f64 {
        self.delay
    }

    /// Number of commands currently stored (for tests of the buffer bound).
    pub fn stored(&self) -> usize {
        self.history.len()
    }

    pub fn capacity(&self) -> usize {
        self.history.capacity()
    }

    /// The command in force at time `s` (right-continuous, with time tolerance).
    pub fn command_at(&self, s: f64) -> f64 {
        // without delay the history stays empty: no search (twice per step)
        if self.history.is_empty() {
            return self.before;
        }
        let tol = tolerance(s);
        let n = self.history.partition_point(|&(tk, _)| tk <= s + tol);
        if n == 0 {
            self.before
        } else {
            self.history[n - 1].1
        }
    }

    /// Time of the first command recorded strictly after `s` (beyond tolerance).
    fn next_change_after(&self, s: f64) -> f64 {
        if self.history.is_empty() {
            return f64::INFINITY;
        }
        let tol = tolerance(s);
        let n = self.history.partition_point(|&(tk, _)| tk <= s + tol);
        self.history.get(n).map_or(f64::INFINITY, |&(tk, _)| tk)
    }

    /// Record the command that holds from `t` on (the sample of this communication point).
    /// A later or equal time stamp already stored (a repeated point) is replaced.
    pub fn record(&mut self, t: f64, u: f64) {
        if self.delay == 0.0 {
            // Without delay a command is in force from its own instant on and nothing older
            // is ever asked for again (every later request is at or after `t`): it is the
            // one command, and the history stays empty.
            self.history.clear();
            self.before = u;
            return;
        }
        let tol = tolerance(t);
        while self.history.back().is_some_and(|&(tk, _)| tk >= t - tol) {
            self.history.pop_back();
        }
        self.history.push_back((t, u));
    }

    /// The actuator output at time `t`, given the command `u_now` of this very instant
    /// (which matters only without lag and without delay: then the device follows its
    /// command at once, i.e. has direct feedthrough from the demand).
    pub fn output_now(&self, t: f64, u_now: f64) -> f64 {
        if self.tau > 0.0 {
            self.y
        } else if self.delay <= tolerance(t) {
            u_now
        } else {
            self.command_at(t - self.delay)
        }
    }

    /// `exp(−len/tau)` (0 without lag), remembered for the last `len`.
    fn decay(&mut self, len: f64) -> f64 {
        if self.tau <= 0.0 {
            return 0.0;
        }
        let key = len.to_bits();
        match self.decay_cache {
            Some((k, decay)) if k == key => decay,
            _ => {
                let decay = (-len / self.tau).exp();
                self.decay_cache = Some((key, decay));
                decay
            }
        }
    }

    /// Advance from `t` to `t + h`, calling `piece` for every sub-interval on which the
    /// delayed command is constant (in time order). Returns the integral of the output
    /// over the step.
    pub fn advance(&mut self, t: f64, h: f64, mut piece: impl FnMut(&Segment)) -> f64 {
        let mut integral = 0.0;
        self.advance_pieces(t, h, |seg| {
            piece(seg);
            integral += seg.integral();
        });
        integral
    }

    /// [`Self::advance`] without the integral of the output (one `exp_m1` per piece that a
    /// device integrating its own state does not need). `#[inline]`: once a step, and
    /// inlined its closure's captures stay in registers instead of going through a frame.
    #[inline]
    pub fn advance_pieces(&mut self, t: f64, h: f64, mut piece: impl FnMut(&Segment)) {
        let end = t + h;
        let mut s = t;
        let mut y = self.y;
        loop {
            let u = self.command_at(s - self.delay);
            let next = self.next_change_after(s - self.delay) + self.delay;
            // A breakpoint within tolerance of the step end belongs to the next step.
            let s1 = if next >= end - tolerance(end) {
                end
            } else {
                next
            };
            let len = s1 - s;
            let seg = Segment {
                s0: s,
                len,
                u,
                y0: y,
                tau: self.tau,
                decay: self.decay(len),
            };
            if seg.len > 0.0 {
                piece(&seg);
                y = seg.end_value();
            }
            s = s1;
            if s1 >= end {
                break;
            }
        }
        self.y = if self.tau > 0.0 {
            y
        } else {
            self.command_at(end - self.delay)
        };
        // Forget what can no longer be reached: from now on nothing before end - delay is
        // asked for. Keep the last command at or before that instant in `before`.
        let horizon = end - self.delay;
        let tol = tolerance(horizon);
        while let Some(&(tk, uk)) = self.history.front() {
            if tk <= horizon + tol {
                self.before = uk;
                self.history.pop_front();
            } else {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn configured(tau: f64, delay: f64) -> Actuator {
        let mut a = Actuator::default();
        a.configure(tau, delay, 0.0).unwrap();
        a
    }

    /// Drive the actuator with `input(t)` sampled at the step starts of `steps` and return
    /// (time, output) at every communication point.
    fn run(a: &mut Actuator, steps: &[f64], input: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
        let mut t = 0.0;
        let mut out = vec![(0.0, a.output_now(0.0, input(0.0)))];
        for &h in steps {
            a.record(t, input(t));
            a.advance(t, h, |_| {});
            t += h;
            out.push((t, a.output_now(t, input(t))));
        }
        out
    }

    #[test]
    fn lag_step_reaches_63_percent_at_tau_for_any_steps() {
        for tau in [0.005, 0.011, 0.02] {
            // irregular steps that land exactly on t = tau
            let n = 7;
            let mut steps: Vec<f64> = (0..n).map(|i| (1.0 + i as f64) / 28.0 * tau).collect();
            let sum: f64 = steps.iter().sum();
            steps.iter_mut().for_each(|h| *h *= tau / sum);
            let mut a = configured(tau, 0.0);
            let out = run(&mut a, &steps, |_| 1.0);
            let (t_end, y_end) = *out.last().unwrap();
            assert!((t_end - tau).abs() < 1e-15);
            let expected = 1.0 - (-1.0f64).exp(); // 0.632120...
            assert!((y_end - expected).abs() < 1e-12, "tau {tau}: {y_end}");
            assert!((expected - 0.632).abs() < 1e-3);
        }
    }

    #[test]
    fn lag_integral_matches_closed_form() {
        let mut a = configured(0.01, 0.0);
        a.record(0.0, 2.0);
        let integral = a.advance(0.0, 0.03, |_| {});
        // ∫0^T 2 (1 - e^{-t/tau}) dt = 2 (T - tau (1 - e^{-T/tau}))
        let exact = 2.0 * (0.03 - 0.01 * (1.0 - (-3.0f64).exp()));
        assert!((integral - exact).abs() < 1e-15);
    }

    #[test]
    fn delay_shifts_exactly_with_varying_steps() {
        let delay = 0.02;
        let input = |t: f64| (37.0 * t).sin() + if t > 0.013 { 1.0 } else { 0.0 };
        // pseudo-random steps between 0.2 ms and 3 ms
        let mut rng = 0x2545_f491_4f6c_dd1du64;
        let mut steps = Vec::new();
        for _ in 0..400 {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            steps.push(2e-4 + 2.8e-3 * (rng >> 11) as f64 / (1u64 << 53) as f64);
        }
        let mut a = configured(0.0, delay);
        let mut t = 0.0;
        let mut sampled: Vec<(f64, f64)> = Vec::new(); // what was recorded
        for &h in &steps {
            let u = input(t);
            sampled.push((t, u));
            a.record(t, u);
            a.advance(t, h, |_| {});
            t += h;
            let y = a.output_now(t, input(t));
            // the recorded sample in force at t - delay, or the rest value 0
            let expected = sampled
                .iter()
                .rev()
                .find(|&&(tk, _)| tk <= t - delay + 1e-12)
                .map_or(0.0, |&(_, u)| u);
            assert_eq!(y, expected, "t = {t}");
            assert!(a.stored() <= (delay / 2e-4) as usize + 3);
        }
    }

    #[test]
    fn delay_then_lag_is_step_independent() {
        // the same input sampled on a 1 ms grid, run with 1 ms steps and with the 1 ms
        // intervals cut into uneven pieces: identical outputs at the shared points
        let input = |k: usize| ((k * 7919) % 13) as f64 - 6.0;
        let (tau, delay) = (0.011, 0.0207);
        let mut a = configured(tau, delay);
        let mut b = configured(tau, delay);
        for k in 0..200 {
            let t = k as f64 * 1e-3;
            a.record(t, input(k));
            a.advance(t, 1e-3, |_| {});
            let mut s = t;
            for frac in [0.3, 0.25, 0.45] {
                b.record(s, input(k));
                b.advance(s, frac * 1e-3, |_| {});
                s += frac * 1e-3;
            }
            let ta = (k + 1) as f64 * 1e-3;
            let (ya, yb) = (a.output_now(ta, 0.0), b.output_now(ta, 0.0));
            assert!((ya - yb).abs() < 1e-12, "k {k}: {ya} vs {yb}");
        }
    }

    #[test]
    fn breakpoints_split_the_step() {
        let mut a = configured(0.0, 0.0025);
        a.record(0.0, 1.0);
        let mut pieces = Vec::new();
        a.advance(0.0, 0.001, |s| pieces.push((s.s0, s.len, s.u)));
        a.record(0.001, 2.0);
        a.advance(0.001, 0.001, |s| pieces.push((s.s0, s.len, s.u)));
        a.record(0.002, 3.0);
        a.advance(0.002, 0.001, |s| pieces.push((s.s0, s.len, s.u)));
        // on [0.002, 0.003): 0 until 0.0025, then 1
        let last: Vec<_> = pieces.iter().filter(|p| p.0 >= 0.002 - 1e-15).collect();
        assert_eq!(last.len(), 2);
        assert!((last[0].1 - 0.0005).abs() < 1e-15 && last[0].2 == 0.0);
        assert!(last[1].2 == 1.0);
    }

    #[test]
    fn no_allocation_after_configure_at_or_above_the_minimum_step() {
        for (delay, h) in [
            (0.03, 1e-3),
            (0.02, MIN_STEP),
            (0.0, 1e-3),
            (0.0105, 3.3e-4),
        ] {
            let mut a = configured(0.011, delay);
            let capacity = a.capacity();
            let mut t = 0.0;
            for k in 0..5000 {
                a.record(t, (k % 17) as f64);
                a.advance(t, h, |_| {});
                t += h;
            }
            assert_eq!(a.capacity(), capacity, "delay {delay}, h {h}");
            assert!(a.stored() <= (delay / h).ceil() as usize + 2);
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        let mut a = Actuator::default();
        assert!(a.configure(-1e-3, 0.0, 0.0).unwrap_err().contains("'tau'"));
        assert!(a
            .configure(0.0, -1e-3, 0.0)
            .unwrap_err()
            .contains("'delay'"));
        assert!(a.configure(f64::NAN, 0.0, 0.0).is_err());
        assert!(a.configure(0.0, f64::INFINITY, 0.0).is_err());
    }
}
