//! Ideal continuously variable damper: `force = -c·v_rel` with `c ∈ [c_min, c_max]`
//! ([Ceiling algorithm] Table 2: 1910–11400 N·s/m). At each communication point the controller
//! electronics choose the `c` that realizes the demand as closely as the range allows,
//! `c = clamp(-force_demand / v_rel, c_min, c_max)`; that command goes through the shared
//! delay + first-order lag (valve dynamics). Because the lagged `c(t)` is always a convex
//! combination of admissible commands, `c(t) >= c_min >= 0` and the device dissipates at
//! every instant whatever the demand: `force·v_rel = -c·v_rel² <= 0`.

use crate::actuator::Actuator;
use crate::finite;
use fmi_cs::{Describe, Model, Var};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct IdealVariableDamper {
    pub c_min: f64,
    pub c_max: f64,
    pub tau: f64,
    pub delay: f64,
    pub v_rel: f64,
    pub deflection: f64,
    pub force_demand: f64,
    pub force: f64,
    pub damping: f64,
    pub damping_command: f64,
    pub power: f64,
    pub energy: f64,
    pub demand_unrealized: bool,
    pub unrealized_count: i32,
    time: f64,
    actuator: Actuator,
}

impl Default for IdealVariableDamper {
    fn default() -> Self {
        IdealVariableDamper {
            c_min: 1910.0,
            c_max: 11400.0,
            tau: 0.011,
            delay: 0.0,
            v_rel: 0.0,
            deflection: 0.0,
            force_demand: 0.0,
            force: 0.0,
            damping: 1910.0,
            damping_command: 1910.0,
            power: 0.0,
            energy: 0.0,
            demand_unrealized: false,
            unrealized_count: 0,
            time: 0.0,
            actuator: Actuator::default(),
        }
    }
}

impl IdealVariableDamper {
    /// The damping command for the present inputs, and whether the demand is out of reach
    /// (wrong sign: it would need c < 0; or saturated at c_min / c_max).
    pub fn command(&self) -> (f64, bool) {
        let (v, f) = (self.v_rel, self.force_demand);
        if v == 0.0 {
            // any c gives zero force; keep the valve soft
            return (self.c_min, f.abs() > crate::force_tolerance(f));
        }
        let wanted = -f / v;
        let c = wanted.clamp(self.c_min, self.c_max);
        let unrealized = (-(c * v) - f).abs() > crate::force_tolerance(f);
        (c, unrealized)
    }

    fn refresh_outputs(&mut self, command: f64) {
        self.damping_command = command;
        self.damping = self.actuator.output_now(self.time, command);
        self.force = -self.damping * self.v_rel;
        self.power = -self.force * self.v_rel;
    }
}

impl Describe for IdealVariableDamper {
    const MODEL_IDENTIFIER: &'static str = "IdealVariableDamper";
    const DESCRIPTION: &'static str = "Ideal continuously variable damper c in [c_min, c_max] \
        with actuator delay and first-order lag on c; force = -c*v_rel on the body, positive up.";
    const NOTES: &'static str =
        "Defaults: c_min = 1910 and c_max = 11400 N.s/m, the controllable damper of \
         [Ceiling algorithm] Table 2; tau = 11 ms, as the truck study of [Guglielmino 2008]; \
         no delay.\n\n\
         Actuator: the command goes through the transport delay, then the first-order lag; \
         both act on the control variable, not on the force, so the device stays dissipative. \
         The truck study of [Guglielmino 2008] uses an 11 ms lag (5-20 ms studied); \
         [Riazian & Zarkandy] studies delays of 10, 20 and 30 ms.";
    const VARIABLES: &'static [Var<Self>] = &[
        Var::<Self>::parameter(
            "c_min",
            "N.s/m",
            "Lowest damping coefficient the damper can be set to: force per m/s of v_rel",
            |m| m.c_min,
            |m, x| m.c_min = x,
        ).min(0.0).max(1e6),
        Var::<Self>::parameter(
            "c_max",
            "N.s/m",
            "Highest damping coefficient the damper can be set to: force per m/s of v_rel",
            |m| m.c_max,
            |m, x| m.c_max = x,
        ).min(0.0).max(1e6),
        Var::<Self>::parameter(
            "tau",
            "s",
            "Time constant of the first-order lag of the actuator on c (0 = none)",
            |m| m.tau,
            |m, x| m.tau = x,
        ).min(0.0).max(1.0),
        Var::<Self>::parameter(
            "delay",
            "s",
            "Transport delay of the actuator on c: a command takes effect this long later (0 = none)",
            |m| m.delay,
            |m, x| m.delay = x,
        ).min(0.0).max(1.0),
        Var::<Self>::input(
            "v_rel",
            "m/s",
            "Rate of deflection (positive = extension)",
            |m| m.v_rel,
            |m, x| m.v_rel = x,
        ).min(-crate::V_REL_MAX).max(crate::V_REL_MAX),
        Var::<Self>::input(
            "deflection",
            "m",
            "z_body_corner - z_wheel from static equilibrium (unused)",
            |m| m.deflection,
            |m, x| m.deflection = x,
        ).min(-crate::DEFLECTION_MAX).max(crate::DEFLECTION_MAX),
        Var::<Self>::input(
            "force_demand",
            "N",
            "Force on the body asked by the controller",
            |m| m.force_demand,
            |m, x| m.force_demand = x,
        ).min(-crate::FORCE_DEMAND_MAX).max(crate::FORCE_DEMAND_MAX),
        Var::<Self>::output("force", "N", "Force on the body, positive up", |m| m.force)
        .at(|m| &m.force)
            .depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::output(
            "damping",
            "N.s/m",
            "Damping coefficient realized now (after delay and lag)",
            |m| m.damping,
        )
        .at(|m| &m.damping)
        .depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::output(
            "damping_command",
            "N.s/m",
            "Damping coefficient commanded for the present demand",
            |m| m.damping_command,
        )
        .at(|m| &m.damping_command)
        .depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::output("power", "W", "Dissipated power -force*v_rel (>= 0)", |m| {
            m.power
        })
        .at(|m| &m.power)
        .depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::output("energy", "J", "Energy dissipated since the start", |m| {
            m.energy
        })
        .at(|m| &m.energy),
        Var::<Self>::boolean_output(
            "demand_unrealized",
            "The present demand cannot be realized (wrong sign or c saturated)",
            |m| m.demand_unrealized,
        )
        .depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::integer_output(
            "unrealized_count",
            "Number of communication steps whose demand could not be realized",
            |m| m.unrealized_count,
        ),
    ];
}

impl Model for IdealVariableDamper {
    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        finite("c_min", self.c_min)?;
        finite("c_max", self.c_max)?;
        if self.c_min < 0.0 {
            return Err(format!("parameter 'c_min' = {}: must be >= 0", self.c_min));
        }
        if self.c_min > self.c_max {
            return Err(format!(
                "parameter 'c_min' = {} > 'c_max' = {}: the damping range is empty",
                self.c_min, self.c_max
            ));
        }
        self.actuator.configure(self.tau, self.delay, self.c_min)?;
        self.time = start_time;
        self.energy = 0.0;
        self.unrealized_count = 0;
        self.update_outputs();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let (command, unrealized) = self.command();
        if unrealized {
            self.unrealized_count = self.unrealized_count.saturating_add(1);
        }
        self.demand_unrealized = unrealized;
        self.actuator.record(t, command);
        // v_rel held: energy = v² ∫ c dt, and the actuator integrates c exactly.
        let c_integral = self.actuator.advance(t, h, |_| {});
        self.energy += self.v_rel * self.v_rel * c_integral;
        self.time = t + h;
        self.refresh_outputs(command);
        Ok(())
    }

    fn update_outputs(&mut self) {
        let (command, unrealized) = self.command();
        self.demand_unrealized = unrealized;
        self.refresh_outputs(command);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{assert_table_ok, Rng};

    #[test]
    fn table_is_valid() {
        assert_table_ok::<IdealVariableDamper>();
    }

    #[test]
    fn realizes_demand_inside_the_range() {
        let mut d = IdealVariableDamper {
            tau: 0.0,
            ..Default::default()
        };
        d.initialize(0.0).unwrap();
        d.v_rel = 0.2;
        d.force_demand = -1000.0; // c = 5000
        d.update_outputs();
        assert_eq!(d.force, -1000.0);
        assert!(!d.demand_unrealized);
        d.force_demand = 1000.0; // wrong sign: c_min
        d.update_outputs();
        assert_eq!(d.force, -1910.0 * 0.2);
        assert!(d.demand_unrealized);
        d.force_demand = -5000.0; // c = 25000 > c_max
        d.update_outputs();
        assert_eq!(d.force, -11400.0 * 0.2);
        assert!(d.demand_unrealized);
        d.do_step(0.0, 1e-3).unwrap();
        assert_eq!(d.unrealized_count, 1);
    }

    #[test]
    fn lag_step_reaches_63_percent_at_tau() {
        for (tau, h) in [(0.005, 1e-3), (0.011, 1e-3), (0.015, 5e-4), (0.02, 2.5e-3)] {
            let mut d = IdealVariableDamper {
                tau,
                ..Default::default()
            };
            d.initialize(0.0).unwrap();
            d.v_rel = 0.1;
            d.force_demand = -800.0; // c: 1910 -> 8000
            d.update_outputs();
            let f0 = d.force;
            let n = (tau / h).round() as usize;
            let mut t = 0.0;
            for _ in 0..n {
                d.do_step(t, h).unwrap();
                t += h;
            }
            let ratio = (d.force - f0) / (-800.0 - f0);
            assert!(
                (ratio - (1.0 - (-1.0f64).exp())).abs() < 1e-9,
                "tau {tau}: {ratio}"
            );
        }
    }

    #[test]
    fn delay_shifts_the_force_exactly_with_varying_steps() {
        let delay = 0.02;
        let mut d = IdealVariableDamper {
            tau: 0.0,
            delay,
            ..Default::default()
        };
        d.initialize(0.0).unwrap();
        d.v_rel = -0.1;
        let demand = |t: f64| 200.0 + 600.0 * (0.5 + 0.5 * (25.0 * t).sin());
        let mut rng = Rng(7);
        let mut t = 0.0;
        let mut applied: Vec<(f64, f64)> = Vec::new();
        while t < 0.3 {
            let h = rng.uniform(2e-4, 2.5e-3);
            d.force_demand = demand(t);
            d.update_outputs();
            applied.push((t, d.force_demand));
            d.do_step(t, h).unwrap();
            t += h;
            let expected = applied
                .iter()
                .rev()
                .find(|&&(tk, _)| tk <= t - delay + 1e-12)
                .map_or(1910.0 * 0.1, |&(_, f)| f);
            assert!((d.force - expected).abs() < 1e-9 * expected.abs(), "t {t}");
        }
    }

    #[test]
    fn dissipative_at_every_instant_on_random_inputs() {
        let mut rng = Rng(12345);
        for case in 0..50 {
            let c_min = rng.uniform(0.0, 3000.0);
            let mut d = IdealVariableDamper {
                c_min,
                c_max: c_min + rng.uniform(0.0, 10000.0),
                tau: rng.uniform(0.0, 0.03),
                delay: if case % 2 == 0 {
                    0.0
                } else {
                    rng.uniform(0.0, 0.03)
                },
                ..Default::default()
            };
            d.initialize(0.0).unwrap();
            let mut t = 0.0;
            for _ in 0..400 {
                d.v_rel = rng.uniform(-1.5, 1.5);
                d.force_demand = rng.uniform(-2e4, 2e4);
                d.update_outputs();
                assert!(d.force * d.v_rel <= 0.0, "{} {}", d.force, d.v_rel);
                let e0 = d.energy;
                let h = rng.uniform(1e-4, 3e-3);
                d.do_step(t, h).unwrap();
                t += h;
                assert!(d.force * d.v_rel <= 0.0);
                assert!(d.energy >= e0);
                assert!(
                    d.damping >= d.c_min * (1.0 - 1e-12) && d.damping <= d.c_max * (1.0 + 1e-12)
                );
            }
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        let mut d = IdealVariableDamper {
            c_min: 2000.0,
            c_max: 1000.0,
            ..Default::default()
        };
        assert!(d.initialize(0.0).unwrap_err().contains("'c_min'"));
        let mut d = IdealVariableDamper {
            tau: -0.01,
            ..Default::default()
        };
        assert!(d.initialize(0.0).unwrap_err().contains("'tau'"));
        let mut d = IdealVariableDamper {
            delay: -0.01,
            ..Default::default()
        };
        assert!(d.initialize(0.0).unwrap_err().contains("'delay'"));
        let mut d = IdealVariableDamper {
            c_max: f64::NAN,
            ..Default::default()
        };
        assert!(d.initialize(0.0).unwrap_err().contains("'c_max'"));
    }

    #[test]
    fn initialize_is_idempotent() {
        let mut a = IdealVariableDamper {
            delay: 0.01,
            ..Default::default()
        };
        a.initialize(0.0).unwrap();
        a.v_rel = 0.3;
        a.force_demand = -2000.0;
        a.do_step(0.0, 1e-3).unwrap();
        a.initialize(0.0).unwrap();
        let mut b = IdealVariableDamper {
            delay: 0.01,
            ..Default::default()
        };
        b.v_rel = 0.3;
        b.force_demand = -2000.0;
        b.initialize(0.0).unwrap();
        a.do_step(0.0, 1e-3).unwrap();
        b.do_step(0.0, 1e-3).unwrap();
        assert_eq!(a.force.to_bits(), b.force.to_bits());
        assert_eq!(a.energy.to_bits(), b.energy.to_bits());
    }
}
