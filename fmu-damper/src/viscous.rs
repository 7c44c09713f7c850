//! Passive viscous damper: the reference device. Linear, or bilinear with separate bound
//! (compression, `v_rel < 0`) and rebound (extension, `v_rel > 0`) coefficients, like the
//! benchmark damper of the truck study ([Guglielmino 2008] §7.6.2: bound and rebound damping ratios
//! 0.15 and 0.35). It ignores the force demand.

use crate::finite;
use fmi_cs::{Describe, Model, Var};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ViscousDamper {
    pub c_rebound: f64,
    pub c_bound: f64,
    pub v_rel: f64,
    pub deflection: f64,
    pub force_demand: f64,
    pub force: f64,
    pub power: f64,
    pub energy: f64,
}

impl Default for ViscousDamper {
    fn default() -> Self {
        ViscousDamper {
            // [Zamahsari 2010] Table 5.1: 980 N·s/m, equal in bound and rebound (linear)
            c_rebound: 980.0,
            c_bound: 980.0,
            v_rel: 0.0,
            deflection: 0.0,
            force_demand: 0.0,
            force: 0.0,
            power: 0.0,
            energy: 0.0,
        }
    }
}

impl ViscousDamper {
    /// Force on the body for relative velocity `v` (positive = extension = rebound).
    pub fn force_at(&self, v: f64) -> f64 {
        let c = if v > 0.0 {
            self.c_rebound
        } else {
            self.c_bound
        };
        -c * v
    }
}

impl Describe for ViscousDamper {
    const MODEL_IDENTIFIER: &'static str = "ViscousDamper";
    const DESCRIPTION: &'static str = "Passive viscous damper (linear or bilinear bound/rebound), \
        the reference device; ignores force_demand. force = -c*v_rel on the body, positive up.";
    const NOTES: &'static str =
        "Defaults: 980 N.s/m in bound and rebound, the passive damper of [Zamahsari 2010] \
         Table 5.1.";
    const VARIABLES: &'static [Var<Self>] = &[
        Var::<Self>::parameter(
            "c_rebound",
            "N.s/m",
            "Damping coefficient in rebound (extension, v_rel > 0): force per m/s of v_rel",
            |m| m.c_rebound,
            |m, x| m.c_rebound = x,
        )
        .min(0.0)
        .max(1e6),
        Var::<Self>::parameter(
            "c_bound",
            "N.s/m",
            "Damping coefficient in bound (compression, v_rel < 0): force per m/s of v_rel",
            |m| m.c_bound,
            |m, x| m.c_bound = x,
        )
        .min(0.0)
        .max(1e6),
        Var::<Self>::input(
            "v_rel",
            "m/s",
            "Rate of deflection (positive = extension)",
            |m| m.v_rel,
            |m, x| m.v_rel = x,
        )
        .min(-crate::V_REL_MAX)
        .max(crate::V_REL_MAX),
        Var::<Self>::input(
            "deflection",
            "m",
            "z_body_corner - z_wheel from static equilibrium (unused)",
            |m| m.deflection,
            |m, x| m.deflection = x,
        )
        .min(-crate::DEFLECTION_MAX)
        .max(crate::DEFLECTION_MAX),
        Var::<Self>::input(
            "force_demand",
            "N",
            "Force asked by a controller (ignored by a passive damper)",
            |m| m.force_demand,
            |m, x| m.force_demand = x,
        )
        .min(-crate::FORCE_DEMAND_MAX)
        .max(crate::FORCE_DEMAND_MAX),
        Var::<Self>::output("force", "N", "Force on the body, positive up", |m| m.force)
            .at(|m| &m.force)
            .depends_on(&["v_rel"]),
        Var::<Self>::output("power", "W", "Dissipated power -force*v_rel", |m| m.power)
            .at(|m| &m.power)
            .depends_on(&["v_rel"]),
        Var::<Self>::output("energy", "J", "Energy dissipated since the start", |m| {
            m.energy
        })
        .at(|m| &m.energy),
    ];
}

impl Model for ViscousDamper {
    fn initialize(&mut self, _start_time: f64) -> Result<(), String> {
        finite("c_rebound", self.c_rebound)?;
        finite("c_bound", self.c_bound)?;
        for (name, c) in [("c_rebound", self.c_rebound), ("c_bound", self.c_bound)] {
            if c < 0.0 {
                return Err(format!(
                    "parameter '{name}' = {c}: a damping coefficient must be >= 0"
                ));
            }
        }
        self.energy = 0.0;
        self.update_outputs();
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64) -> Result<(), String> {
        // v_rel is held over the step: the force is constant and the energy exact.
        self.update_outputs();
        self.energy += self.power * h;
        Ok(())
    }

    fn update_outputs(&mut self) {
        self.force = self.force_at(self.v_rel);
        self.power = -self.force * self.v_rel;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::assert_table_ok;

    #[test]
    fn table_is_valid() {
        assert_table_ok::<ViscousDamper>();
    }

    #[test]
    fn bilinear_force_and_energy() {
        let mut d = ViscousDamper {
            c_rebound: 3000.0,
            c_bound: 1000.0,
            ..Default::default()
        };
        d.initialize(0.0).unwrap();
        d.v_rel = 0.5;
        d.update_outputs();
        assert_eq!(d.force, -1500.0);
        d.v_rel = -0.5;
        d.update_outputs();
        assert_eq!(d.force, 500.0);
        d.force_demand = 1e6; // ignored
        d.update_outputs();
        assert_eq!(d.force, 500.0);
        for k in 0..1000 {
            d.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        // 1 s at 0.5 m/s in bound: c v^2 T = 1000 * 0.25 = 250 J
        assert!((d.energy - 250.0).abs() < 1e-9);
    }

    #[test]
    fn negative_coefficient_is_refused() {
        let mut d = ViscousDamper {
            c_bound: -1.0,
            ..Default::default()
        };
        assert!(d.initialize(0.0).unwrap_err().contains("'c_bound'"));
    }
}
