//! Friction damper with electromagnetic drive ([Riazian & Zarkandy] §2; friction damper of [Guglielmino 2008]
//! §7.4).
//!
//! Friction. [Riazian & Zarkandy] (§3, end) uses the simplified Coulomb model, `force = -μ·N·sign(v_rel)`.
//! We regularize it: `force = -μ·N·sat(v_rel / v_stick)`, `sat(x) = clamp(x, -1, 1)`.
//! While sliding (`|v_rel| >= v_stick`) the force is exactly `∓μN`; in the stick band it is
//! no larger than `μN` and opposes the motion. Why regularized and not a stick–slip
//! (Karnopp) model: a stuck damper carries whatever force keeps its two ends together, and
//! that force depends on the masses and the other forces on them, which only the plant
//! knows — a damper FMU that sees `v_rel` alone cannot compute it. The regularized law needs
//! only `v_rel`, is dissipative at every instant (`force·v_rel = -μN·|v_rel|·|sat| <= 0`),
//! and keeps the feedthrough gain `μN/v_stick` finite. That gain matters in co-simulation:
//! the plant holds the force over a step, which is stable only if roughly
//! `μ·N_max·h / (v_stick·m_wheel) < 2`; the default `v_stick = 0.05 m/s` keeps it ≈ 1 for a
//! 40 kg wheel at h = 1 ms ([Zamahsari 2010] Table 5.1). Lower it only with smaller steps.
//!
//! Drive. The normal force on the friction shoes comes from a coil facing a permanent
//! magnet ([Riazian & Zarkandy] §2, Fig. 1). The magnet alone presses the shoes with the residual force
//! `N_res` (the residual friction `μ·N_res` that remains at zero command, also the
//! "residual constant friction force" of [Guglielmino 2008] §7.4.1); the coil current `I` adds
//! `k_ni·I`. Linear in `I`: the linearization about the magnet's bias of the quadratic
//! magnetic force `∝ (Φ_pm + k·I)²` (assumption: [Riazian & Zarkandy] gives no drive characteristic).
//! The coil's electrical lag `L/R` is the actuator `tau`, on the current; the maximum normal
//! force `N_max` is enforced by limiting the current command to
//! `min(I_max, (N_max − N_res)/k_ni)`, so `N` never exceeds `N_max`.
//!
//! Command. At each communication point: a demand opposing the motion asks for
//! `N = |force_demand|/μ`, i.e. `I = (N − N_res)/k_ni`, clamped to the current range; a
//! demand along the motion cannot be produced (a friction device only resists) and gets
//! `I = 0`.

use crate::actuator::Actuator;
use crate::finite;
use fmi_cs::{Describe, Model, Var};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FrictionDamper {
    pub mu: f64,
    pub k_ni: f64,
    pub i_max: f64,
    pub n_max: f64,
    pub n_res: f64,
    pub v_stick: f64,
    pub tau: f64,
    pub delay: f64,
    pub v_rel: f64,
    pub deflection: f64,
    pub force_demand: f64,
    pub force: f64,
    pub current: f64,
    pub normal_force: f64,
    pub power: f64,
    pub energy: f64,
    pub demand_unrealized: bool,
    pub unrealized_count: i32,
    time: f64,
    actuator: Actuator,
}

impl Default for FrictionDamper {
    fn default() -> Self {
        FrictionDamper {
            // [Guglielmino 2008] §7.4.3: nominal friction coefficient of the material 0.4
            mu: 0.4,
            // assumed drive: 1600 N/A, 3.5 A coil, normal force limited to 5 kN (2 kN friction),
            // 50 N from the magnet alone (20 N residual friction)
            k_ni: 1600.0,
            i_max: 3.5,
            n_max: 5000.0,
            n_res: 50.0,
            v_stick: 0.05,
            tau: 0.011,
            delay: 0.0,
            v_rel: 0.0,
            deflection: 0.0,
            force_demand: 0.0,
            force: 0.0,
            current: 0.0,
            normal_force: 50.0,
            power: 0.0,
            energy: 0.0,
            demand_unrealized: false,
            unrealized_count: 0,
            time: 0.0,
            actuator: Actuator::default(),
        }
    }
}

impl FrictionDamper {
    /// Largest current the drive is allowed: the coil limit or the normal-force limit.
    pub fn current_limit(&self) -> f64 {
        self.i_max
            .min((self.n_max - self.n_res) / self.k_ni)
            .max(0.0)
    }

    /// Normal force for coil current `i`.
    pub fn normal_force_at(&self, i: f64) -> f64 {
        self.n_res + self.k_ni * i
    }

    /// Regularized sign of the sliding velocity.
    fn sat(&self, v: f64) -> f64 {
        (v / self.v_stick).clamp(-1.0, 1.0)
    }

    /// Force on the body for normal force `n` at relative velocity `v`.
    pub fn force_at(&self, n: f64, v: f64) -> f64 {
        -self.mu * n * self.sat(v)
    }

    /// Current command for the present inputs and whether the demand is out of reach.
    pub fn command(&self) -> (f64, bool) {
        let (v, f) = (self.v_rel, self.force_demand);
        if f * v > 0.0 {
            // pushing along the motion: impossible for friction
            return (0.0, f.abs() > crate::force_tolerance(f));
        }
        let wanted = (f.abs() / self.mu - self.n_res) / self.k_ni;
        let limit = self.current_limit();
        let i = wanted.clamp(0.0, limit);
        let sliding = v.abs() >= self.v_stick;
        let unrealized = if wanted > limit {
            // saturated: the friction force at the limit, sliding or stuck, is short
            self.mu * self.normal_force_at(limit) < f.abs() - crate::force_tolerance(f)
        } else if wanted < 0.0 {
            // below the residual friction: only a problem while sliding (stuck, the
            // friction force can be anything up to μ·N_res)
            sliding && self.mu * self.n_res - f.abs() > crate::force_tolerance(f)
        } else {
            false
        };
        (i, unrealized)
    }

    fn refresh_outputs(&mut self, command: f64) {
        self.current = self.actuator.output_now(self.time, command);
        self.normal_force = self.normal_force_at(self.current);
        self.force = self.force_at(self.normal_force, self.v_rel);
        self.power = -self.force * self.v_rel;
    }
}

impl Describe for FrictionDamper {
    const MODEL_IDENTIFIER: &'static str = "FrictionDamper";
    const DESCRIPTION: &'static str = "Friction damper with electromagnetic drive (coil against a \
        permanent magnet): regularized Coulomb friction -mu*N*sat(v_rel/v_stick), coil lag and \
        transport delay on the current, N_max, residual friction. Force on the body, positive up.";
    const NOTES: &'static str =
        "Device of [Riazian & Zarkandy] section 2 and of the friction damper study of \
         [Guglielmino 2008] section 7.4. mu = 0.4 is the nominal friction coefficient of the \
         shoe material given there (section 7.4.3). Neither source gives a drive curve; assumed: \
         k_ni = 1600 N/A (linearized about the magnet bias), i_max = 3.5 A, n_max = 5 kN \
         (2 kN of friction), n_res = 50 N from the magnet alone (20 N residual friction), \
         v_stick = 0.05 m/s, tau = 11 ms, no delay.\n\n\
         Actuator: the command goes through the transport delay, then the first-order lag; \
         both act on the control variable, not on the force, so the device stays dissipative. \
         The truck study of [Guglielmino 2008] uses an 11 ms lag (5-20 ms studied); \
         [Riazian & Zarkandy] studies delays of 10, 20 and 30 ms.";
    const VARIABLES: &'static [Var<Self>] = &[
        Var::<Self>::parameter("mu", "", "Friction coefficient of the shoes (dimensionless): friction force per newton of normal force",
            |m| m.mu, |m, x| m.mu = x).min(0.0).max(2.0),
        Var::<Self>::parameter("k_ni", "N/A", "Normal force the coil adds per ampere of coil current",
            |m| m.k_ni, |m, x| m.k_ni = x).min(0.0).max(1e6),
        Var::<Self>::parameter("i_max", "A", "Largest coil current the drive can supply", |m| m.i_max, |m, x| m.i_max = x).min(0.0).max(100.0),
        Var::<Self>::parameter("n_max", "N", "Largest normal force on the shoes (limits the current command)",
            |m| m.n_max, |m, x| m.n_max = x).min(0.0).max(1e6),
        Var::<Self>::parameter("n_res", "N", "Normal force of the permanent magnet alone (residual friction mu*n_res)",
            |m| m.n_res, |m, x| m.n_res = x).min(0.0).max(1e6),
        Var::<Self>::parameter("v_stick", "m/s", "Half width of the stick band of the regularized friction law: below this |v_rel| the friction force falls linearly to 0",
            |m| m.v_stick, |m, x| m.v_stick = x).min(1e-6).max(1.0),
        Var::<Self>::parameter("tau", "s", "Electrical time constant L/R of the coil: first-order lag of the current (0 = none)",
            |m| m.tau, |m, x| m.tau = x).min(0.0).max(1.0),
        Var::<Self>::parameter("delay", "s", "Transport delay of the drive: a current command takes effect this long later (0 = none)",
            |m| m.delay, |m, x| m.delay = x).min(0.0).max(1.0),
        Var::<Self>::input("v_rel", "m/s", "Rate of deflection (positive = extension)",
            |m| m.v_rel, |m, x| m.v_rel = x).min(-crate::V_REL_MAX).max(crate::V_REL_MAX),
        Var::<Self>::input("deflection", "m", "z_body_corner - z_wheel from static equilibrium (unused)",
            |m| m.deflection, |m, x| m.deflection = x).min(-crate::DEFLECTION_MAX).max(crate::DEFLECTION_MAX),
        Var::<Self>::input("force_demand", "N", "Force on the body asked by the controller",
            |m| m.force_demand, |m, x| m.force_demand = x).min(-crate::FORCE_DEMAND_MAX).max(crate::FORCE_DEMAND_MAX),
        Var::<Self>::output("force", "N", "Force on the body, positive up", |m| m.force)
        .at(|m| &m.force)
            .depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::output("current", "A", "Coil current now (after delay and lag)", |m| m.current)
        .at(|m| &m.current)
            .depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::output("normal_force", "N", "Normal force on the friction shoes", |m| m.normal_force)
        .at(|m| &m.normal_force)
            .depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::output("power", "W", "Dissipated power -force*v_rel (>= 0)", |m| m.power)
        .at(|m| &m.power)
            .depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::output("energy", "J", "Energy dissipated since the start", |m| m.energy)
        .at(|m| &m.energy),
        Var::<Self>::boolean_output("demand_unrealized",
            "The present demand cannot be realized (along the motion, saturated, or below the residual friction while sliding)",
            |m| m.demand_unrealized).depends_on(&["v_rel", "force_demand"]),
        Var::<Self>::integer_output("unrealized_count",
            "Number of communication steps whose demand could not be realized",
            |m| m.unrealized_count),
    ];
}

impl Model for FrictionDamper {
    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        for (name, x) in [
            ("mu", self.mu),
            ("k_ni", self.k_ni),
            ("i_max", self.i_max),
            ("n_max", self.n_max),
            ("n_res", self.n_res),
            ("v_stick", self.v_stick),
        ] {
            finite(name, x)?;
        }
        if self.mu <= 0.0 {
            return Err(format!(
                "parameter 'mu' = {}: the friction coefficient must be > 0",
                self.mu
            ));
        }
        if self.k_ni <= 0.0 {
            return Err(format!("parameter 'k_ni' = {}: must be > 0", self.k_ni));
        }
        if self.v_stick <= 0.0 {
            return Err(format!(
                "parameter 'v_stick' = {}: must be > 0",
                self.v_stick
            ));
        }
        if self.n_res < 0.0 || self.n_res > self.n_max {
            return Err(format!(
                "parameter 'n_res' = {}: must lie in [0, n_max = {}]",
                self.n_res, self.n_max
            ));
        }
        if self.i_max < 0.0 {
            return Err(format!("parameter 'i_max' = {}: must be >= 0", self.i_max));
        }
        self.actuator.configure(self.tau, self.delay, 0.0)?;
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
        let i_integral = self.actuator.advance(t, h, |_| {});
        // v_rel held: -force·v = μ·v·sat(v)·N(t), N affine in I: exact.
        let n_integral = self.n_res * h + self.k_ni * i_integral;
        self.energy += self.mu * self.v_rel * self.sat(self.v_rel) * n_integral;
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
        assert_table_ok::<FrictionDamper>();
    }

    #[test]
    fn coulomb_force_at_constant_normal_force() {
        let mut rng = Rng(99);
        for _ in 0..2000 {
            let d = FrictionDamper {
                mu: rng.uniform(0.05, 0.8),
                v_stick: rng.uniform(1e-3, 0.1),
                ..Default::default()
            };
            let n = rng.uniform(0.0, 5000.0);
            let v = rng.uniform(-2.0, 2.0);
            let f = d.force_at(n, v);
            if v.abs() >= d.v_stick {
                assert_eq!(f, -d.mu * n * v.signum(), "sliding: ±μN");
            } else {
                assert!(f.abs() <= d.mu * n, "stuck: no more than μN");
            }
            assert!(f * v <= 0.0);
        }
    }

    #[test]
    fn demand_maps_to_current() {
        let mut d = FrictionDamper {
            tau: 0.0,
            ..Default::default()
        };
        d.initialize(0.0).unwrap();
        d.v_rel = 0.3;
        d.force_demand = -800.0; // N = 2000, I = (2000 - 50)/1600
        d.update_outputs();
        assert!((d.current - 1950.0 / 1600.0).abs() < 1e-12);
        assert!((d.force + 800.0).abs() < 1e-9);
        assert!(!d.demand_unrealized);
        d.force_demand = 800.0; // along the motion
        d.update_outputs();
        assert_eq!(d.current, 0.0);
        assert!((d.force + 0.4 * 50.0).abs() < 1e-12, "residual friction");
        assert!(d.demand_unrealized);
        d.force_demand = -5000.0; // above μ N_max = 2000
        d.update_outputs();
        assert!((d.normal_force - 5000.0).abs() < 1e-9);
        assert!(d.demand_unrealized);
        d.force_demand = -5.0; // below the residual friction, sliding
        d.update_outputs();
        assert!(d.demand_unrealized);
        d.v_rel = 0.01; // stuck band: fine
        d.update_outputs();
        assert!(!d.demand_unrealized);
    }

    #[test]
    fn lag_on_the_coil_current() {
        let tau = 0.011;
        let mut d = FrictionDamper {
            tau,
            ..Default::default()
        };
        d.initialize(0.0).unwrap();
        d.v_rel = -0.2;
        d.force_demand = 1000.0;
        let mut t = 0.0;
        for _ in 0..11 {
            d.do_step(t, 1e-3).unwrap();
            t += 1e-3;
        }
        let target = (1000.0 / 0.4 - 50.0) / 1600.0;
        assert!((d.current / target - (1.0 - (-1.0f64).exp())).abs() < 1e-9);
    }

    #[test]
    fn dissipative_at_every_instant_on_random_inputs() {
        let mut rng = Rng(4242);
        for case in 0..50 {
            let mut d = FrictionDamper {
                mu: rng.uniform(0.05, 0.8),
                tau: rng.uniform(0.0, 0.03),
                delay: if case % 3 == 0 {
                    0.0
                } else {
                    rng.uniform(0.0, 0.03)
                },
                v_stick: rng.uniform(1e-3, 0.1),
                ..Default::default()
            };
            d.initialize(0.0).unwrap();
            let mut t = 0.0;
            for _ in 0..400 {
                d.v_rel = rng.uniform(-1.0, 1.0) * if case % 2 == 0 { 1.0 } else { 0.05 };
                d.force_demand = rng.uniform(-4e3, 4e3);
                d.update_outputs();
                assert!(d.force * d.v_rel <= 0.0);
                assert!(d.normal_force <= d.n_max * (1.0 + 1e-12));
                assert!(d.force.abs() <= d.mu * d.normal_force * (1.0 + 1e-12));
                let e0 = d.energy;
                let h = rng.uniform(1e-4, 3e-3);
                d.do_step(t, h).unwrap();
                t += h;
                assert!(d.force * d.v_rel <= 0.0);
                assert!(d.energy >= e0);
            }
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        for (d, name) in [
            (
                FrictionDamper {
                    mu: 0.0,
                    ..Default::default()
                },
                "'mu'",
            ),
            (
                FrictionDamper {
                    mu: -0.1,
                    ..Default::default()
                },
                "'mu'",
            ),
            (
                FrictionDamper {
                    mu: f64::NAN,
                    ..Default::default()
                },
                "'mu'",
            ),
            (
                FrictionDamper {
                    n_res: 6000.0,
                    ..Default::default()
                },
                "'n_res'",
            ),
            (
                FrictionDamper {
                    v_stick: 0.0,
                    ..Default::default()
                },
                "'v_stick'",
            ),
            (
                FrictionDamper {
                    tau: -1.0,
                    ..Default::default()
                },
                "'tau'",
            ),
            (
                FrictionDamper {
                    delay: -1.0,
                    ..Default::default()
                },
                "'delay'",
            ),
        ] {
            let mut d = d;
            let e = d.initialize(0.0).unwrap_err();
            assert!(e.contains(name), "{e}");
        }
    }
}
