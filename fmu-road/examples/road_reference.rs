//! Reference values of the Road model computed in plain Rust (no FMI), for the FMPy test
//! that checks the packaged FMU gives the same numbers:
//! `road_reference PROFILE CLASS SPEED SEED OFFSET STOP H` prints `t,z_road,dz_road` after
//! each step of `H` up to `STOP` (round-trip decimal text).

use fmi_cs::Model;
use fmu_road::Road;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [profile, class, speed, seed, offset, stop, h] = args.as_slice() else {
        eprintln!("usage: road_reference PROFILE CLASS SPEED SEED OFFSET STOP H");
        std::process::exit(2);
    };
    let number = |s: &str| s.parse::<f64>().expect("a number");
    let mut road = Road {
        profile: fmu_road::profile(profile),
        iso_class: fmu_road::iso_class(class),
        speed: number(speed),
        seed: seed.parse().expect("an integer seed"),
        offset: number(offset),
        ..Road::default()
    };
    road.initialize(0.0).unwrap_or_else(|e| panic!("{e}"));
    let (stop, h) = (number(stop), number(h));
    let steps = (stop / h).round() as usize;
    println!("t,z_road,dz_road");
    for k in 0..steps {
        let t = k as f64 * h;
        road.do_step(t, h).expect("step");
        println!("{:?},{:?},{:?}", t + h, road.z_road, road.dz_road);
    }
}
