//! `cosim_driver <plan> <out.csv>`: a minimal fixed-step co-simulation of FMU libraries
//! through their C ABI, for running the same system with the binaries of two platforms
//! (this program built for Linux, and built for Windows and run under Wine).
//!
//! The plan is written by `cosim/src/cosim/driver.py` from the Python master's own schedule
//! (component order, reads, writes), so both follow one algorithm. One record a line,
//! fields separated by tabs:
//!
//! ```text
//! time <start> <stop> <step> <steps> <ordered|jacobi>
//! component <name> <library path> <guid>
//! parameter <component> <R|I|B|S> <vr> <value>
//! signal <component> <R|I|B> <vr>          (index = order of appearance)
//! read <component> <signal index>...
//! write <component> <vr>:<signal index>... (Real inputs)
//! order <component>...
//! ```
//!
//! The CSV holds `time` and every signal after each communication point, each number in
//! Rust's shortest round-trip form (exact).

use fmi_cs_testing::{Instance, Library};
use std::io::Write;
use std::path::Path;

fn fail(why: String) -> ! {
    eprintln!("cosim_driver: {why}");
    std::process::exit(1)
}

fn check(status: i32, what: &str, instance: &Instance) {
    if status != 0 {
        fail(format!("{what}: status {status}: {}", instance.log.texts()));
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 3 {
        fail("usage: cosim_driver <plan> <out.csv>".into());
    }
    let plan =
        std::fs::read_to_string(&args[1]).unwrap_or_else(|e| fail(format!("{}: {e}", args[1])));
    let lines: Vec<Vec<&str>> = plan.lines().map(|l| l.split('\t').collect()).collect();
    let records = |kind: &'static str| lines.iter().filter(move |l| l[0] == kind);
    let time = records("time")
        .next()
        .unwrap_or_else(|| fail("no time line".into()));
    let num = |s: &str| -> f64 {
        s.parse()
            .unwrap_or_else(|_| fail(format!("not a number: {s}")))
    };
    let (start, stop, h) = (num(time[1]), num(time[2]), num(time[3]));
    let steps: usize = time[4]
        .parse()
        .unwrap_or_else(|_| fail("bad step count".into()));
    let ordered = time[5] == "ordered";

    // Libraries first (several components share one), then instances borrowing them.
    let components: Vec<&Vec<&str>> = records("component").collect();
    let mut libraries: Vec<(String, Library)> = Vec::new();
    for c in &components {
        if !libraries.iter().any(|(p, _)| p == c[2]) {
            // SAFETY: an FMU library of this workspace, named by the plan.
            let lib = unsafe { Library::load(Path::new(c[2])) };
            libraries.push((c[2].to_string(), lib));
        }
    }
    let index_of = |name: &str| {
        components
            .iter()
            .position(|c| c[1] == name)
            .unwrap_or_else(|| fail(format!("unknown component {name}")))
    };
    let instances: Vec<Instance> = components
        .iter()
        .map(|c| {
            let lib = &libraries.iter().find(|(p, _)| p == c[2]).unwrap().1;
            let (inst, log) = Instance::try_new(lib, c[1], c[3], None);
            inst.unwrap_or_else(|| fail(format!("{}: instantiate refused: {log:?}", c[1])))
        })
        .collect();
    for inst in &instances {
        check(inst.setup(start, Some(stop)), "setup", inst);
    }
    for p in records("parameter") {
        let inst = &instances[index_of(p[1])];
        let vr: u32 = p[3]
            .parse()
            .unwrap_or_else(|_| fail(format!("bad vr {}", p[3])));
        let status = match p[2] {
            "R" => inst.set_reals(&[vr], &[num(p[4])]),
            "I" => inst.set_integers(
                &[vr],
                &[p[4]
                    .parse()
                    .unwrap_or_else(|_| fail(format!("bad integer {}", p[4])))],
            ),
            "B" => inst.set_booleans(&[vr], &[(p[4] == "1") as i32]),
            _ => inst.set_string(vr, p.get(4).copied().unwrap_or("")),
        };
        check(status, &format!("set {}.{vr}", p[1]), inst);
    }
    for inst in &instances {
        check(inst.enter_init(), "enterInitializationMode", inst);
        check(inst.exit_init(), "exitInitializationMode", inst);
    }

    let signals: Vec<(usize, &str, u32)> = records("signal")
        .map(|s| {
            (
                index_of(s[1]),
                s[2],
                s[3].parse().unwrap_or_else(|_| fail("bad vr".into())),
            )
        })
        .collect();
    let n = components.len();
    let mut reads: Vec<Vec<usize>> = vec![Vec::new(); n];
    for r in records("read") {
        reads[index_of(r[1])] = r[2..].iter().map(|i| i.parse().unwrap()).collect();
    }
    let mut writes: Vec<(Vec<u32>, Vec<usize>)> = vec![(Vec::new(), Vec::new()); n];
    for w in records("write") {
        let entry = &mut writes[index_of(w[1])];
        for pair in &w[2..] {
            let (vr, source) = pair
                .split_once(':')
                .unwrap_or_else(|| fail(format!("bad write {pair}")));
            entry.0.push(vr.parse().unwrap());
            entry.1.push(source.parse().unwrap());
        }
    }
    let order: Vec<usize> = records("order")
        .next()
        .map(|o| o[1..].iter().map(|c| index_of(c)).collect())
        .unwrap_or_else(|| fail("no order line".into()));

    let mut values = vec![0.0f64; signals.len()];
    let read = |c: usize, values: &mut Vec<f64>| {
        for &i in &reads[c] {
            let (_, kind, vr) = signals[i];
            let inst = &instances[c];
            values[i] = match kind {
                "R" => {
                    let (s, v) = inst.get_reals(&[vr]);
                    check(s, "getReal", inst);
                    v[0]
                }
                "I" => {
                    let (s, v) = inst.get_integers(&[vr]);
                    check(s, "getInteger", inst);
                    v[0] as f64
                }
                _ => {
                    let (s, v) = inst.get_booleans(&[vr]);
                    check(s, "getBoolean", inst);
                    (v[0] != 0) as i32 as f64
                }
            };
        }
    };
    let write = |c: usize, values: &Vec<f64>| {
        let (vrs, sources) = &writes[c];
        if !vrs.is_empty() {
            let v: Vec<f64> = sources.iter().map(|&i| values[i]).collect();
            check(instances[c].set_reals(vrs, &v), "setReal", &instances[c]);
        }
    };
    let exchange = |values: &mut Vec<f64>| {
        for &c in &order {
            if ordered {
                write(c, values);
            }
            read(c, values);
        }
        for &c in &order {
            write(c, values);
        }
    };

    let out = std::fs::File::create(&args[2]).unwrap_or_else(|e| fail(format!("{}: {e}", args[2])));
    let mut out = std::io::BufWriter::new(out);
    let mut row = |t: f64, values: &Vec<f64>| {
        let mut line = format!("{t:?}");
        for v in values {
            line.push_str(&format!(",{v:?}"));
        }
        writeln!(out, "{line}").unwrap_or_else(|e| fail(e.to_string()));
    };
    let mut t = start;
    exchange(&mut values);
    row(t, &values);
    for k in 1..=steps {
        for &c in &order {
            check(instances[c].step(t, h), "doStep", &instances[c]);
        }
        t = start + k as f64 * h;
        exchange(&mut values);
        row(t, &values);
    }
}
