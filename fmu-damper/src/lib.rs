//! Damper FMUs: one controllable suspension device with its actuator each.
//!
//! Every FMU has the same ports (`shared/DESIGN.md`): inputs `v_rel`, `deflection`,
//! `force_demand`; output `force`, the force ON THE BODY, positive up (a passive damper
//! gives `force = -c·v_rel`; dissipative iff `force·v_rel <= 0`). Besides `force` each
//! controllable device reports its control variable, the dissipated power
//! `power = -force·v_rel`, the cumulative dissipated `energy`, and whether the demand could
//! be realized (`demand_unrealized`, `unrealized_count`).
//!
//! | model identifier | device |
//! |---|---|
//! | `ViscousDamper` | passive linear / bilinear (bound ≠ rebound) reference, ignores the demand |
//! | `IdealVariableDamper` | continuously variable `c ∈ [c_min, c_max]` |
//! | `FrictionDamper` | Coulomb friction, normal force from a coil against a permanent magnet |
//! | `MRDamper` | MR damper, Bouc–Wen with shear thinning ([Guglielmino 2008] eqs. 7.6–7.8) |
//! | `MRDamperSpencer` | MR damper, phenomenological model of Spencer et al. (1997), scaled |
//!
//! The lag and delay of every controllable device are the one [`actuator::Actuator`].

pub mod actuator;
pub mod friction;
pub mod hysteresis;
pub mod ideal;
pub mod mr;
mod rk4;
pub mod viscous;

pub use friction::FrictionDamper;
pub use ideal::IdealVariableDamper;
pub use mr::{MRDamper, MRDamperSpencer};
pub use viscous::ViscousDamper;

pub use fmi_cs::Model;

/// The damper port contract in plain Rust, for callers without the C ABI (benches, tests):
/// every damper takes `v_rel`, `deflection` and `force_demand` and gives `force`.
pub trait Ports: Model {
    fn set_ports(&mut self, v_rel: f64, deflection: f64, force_demand: f64);
    fn output_force(&self) -> f64;
}

macro_rules! ports {
    ($($t:ty),*) => {$(
        impl Ports for $t {
            fn set_ports(&mut self, v_rel: f64, deflection: f64, force_demand: f64) {
                self.v_rel = v_rel;
                self.deflection = deflection;
                self.force_demand = force_demand;
            }
            fn output_force(&self) -> f64 {
                self.force
            }
        }
    )*};
}
ports!(
    ViscousDamper,
    IdealVariableDamper,
    FrictionDamper,
    MRDamper,
    MRDamperSpencer
);

fmi_cs::export_fmus!(
    ViscousDamper,
    IdealVariableDamper,
    FrictionDamper,
    MRDamper,
    MRDamperSpencer
);

/// Largest suspension velocity the damper FMUs accept [m/s] (the declared range of
/// `v_rel`): a pothole hit at motorway speed stays below 5 m/s; beyond this no damper
/// model of ours is meant to be used, and the stiff MR models are checked up to it.
pub const V_REL_MAX: f64 = 10.0;
/// Largest suspension deflection from static equilibrium [m] (declared range of
/// `deflection`): a truck's suspension travel is well under half a metre.
pub const DEFLECTION_MAX: f64 = 1.0;
/// Largest force demand [N] (declared range of `force_demand`): ten times the force of
/// the largest device of the set.
pub const FORCE_DEMAND_MAX: f64 = 1e6;
/// The communication step the devices are built for (the reference systems' 1 ms).
pub const DESIGN_STEP: f64 = 1e-3;

/// Relative tolerance used to decide whether a demand was met.
pub(crate) fn force_tolerance(target: f64) -> f64 {
    1e-2 * target.abs() + 1.0
}

/// Check that a parameter is finite (the layer checks declared ranges; this also names the
/// parameter when called from `initialize`).
pub(crate) fn finite(name: &str, x: f64) -> Result<(), String> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(format!("parameter '{name}' = {x}: must be finite"))
    }
}

#[cfg(test)]
pub(crate) mod testutil {
    /// xorshift64*: a tiny deterministic generator for the property loops.
    pub struct Rng(pub u64);
    impl Rng {
        pub fn next_u64(&mut self) -> u64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
        }
        /// uniform in [lo, hi)
        pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// Every table renders without problems.
    pub fn assert_table_ok<M: fmi_cs::Describe>() {
        let problems = fmi_cs::model_description::table_problems::<M>();
        assert!(problems.is_empty(), "{problems:?}");
        let xml = fmi_cs::model_description::model_description_xml::<M>();
        assert!(xml.contains(M::MODEL_IDENTIFIER));
    }
}
