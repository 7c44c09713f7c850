//! Force–displacement and force–velocity loops of the MR dampers for a 22 mm, 1 Hz
//! sinusoidal stroke ([Guglielmino 2008] Fig. 7.39) at 0, 0.5, 1 and 2 A.
//!
//! `cargo run --release -p fmu-damper --example loops > loops.csv`
//! Columns: model, current_A, t_s, deflection_m, v_rel_m_s, force_N (on the body), and
//! `resisting_N = -force_N`, the damper force as the study plots it. The third cycle is
//! printed (the first starts from z = 0). Energy per cycle goes to stderr.

use fmu_damper::mr::{Mr, MrPhysics};
use fmu_damper::{MRDamper, MRDamperSpencer, Model};

const AMPLITUDE: f64 = 0.022;
const FREQUENCY: f64 = 1.0;
const H: f64 = 1e-3;

fn run<P: MrPhysics>(name: &str, mut d: Mr<P>)
where
    Mr<P>: Model,
{
    d.tau = 0.0;
    for current in [0.0, 0.5, 1.0, 2.0] {
        d.initialize(0.0).unwrap();
        let steps = (3.0 / FREQUENCY / H).round() as usize;
        let per_cycle = (1.0 / FREQUENCY / H).round() as usize;
        let x = |t: f64| AMPLITUDE * (2.0 * std::f64::consts::PI * FREQUENCY * t).sin();
        let mut e_cycle = 0.0;
        for k in 0..steps {
            let t = k as f64 * H;
            d.deflection = x(t);
            d.v_rel = (x(t + H) - x(t)) / H;
            if k == 2 * per_cycle {
                e_cycle = d.energy;
            }
            if k >= 2 * per_cycle {
                // outputs of the previous step: the state at t, at the held current
                println!(
                    "{name},{current},{t:.4},{:.6e},{:.6e},{:.3},{:.3}",
                    d.deflection, d.v_rel, d.force, -d.force
                );
            }
            d.step_with_command(t, H, current);
        }
        eprintln!(
            "{name} {current} A: energy absorbed over the 3rd cycle {:.1} J",
            d.energy - e_cycle
        );
    }
}

fn main() {
    println!("model,current_A,t_s,deflection_m,v_rel_m_s,force_N,resisting_N");
    run("MRDamper", MRDamper::default());
    run("MRDamperSpencer", MRDamperSpencer::default());
}
