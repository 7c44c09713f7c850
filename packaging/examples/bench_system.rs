//! A whole reference system's cost per communication step through a minimal native master,
//! beside the sum of its FMUs' own costs, measured in the same run.
//!
//! The system is read from a shipped `.ssp` in `dist/` exactly as a tool gets it: its
//! `SystemStructure.ssd` (components, parameter values, connections, step size) and the FMUs
//! embedded in it (each one's `modelDescription.xml` for the GUID and value references, its
//! `binaries/linux64/` library loaded from a temporary copy).
//!
//! - **system**: the least a fixed-step master can do per step: `fmi2GetReal` of every
//!   component's connected outputs, one copy per connection, `fmi2SetReal` of every
//!   component's connected inputs, `fmi2DoStep` of every component (Jacobi: every input
//!   from the outputs of the previous communication point).
//! - **alone**: each component by itself, on a fresh instance with the same parameters,
//!   replaying the inputs it received in the system run (same `fmi2SetReal` + `fmi2DoStep` +
//!   `fmi2GetReal`, same values, so the same code paths inside the FMU).
//!
//! The gap between the system and the sum of its components is what composing costs: the
//! master's copies, and the caches shared by eight instances instead of one. Rounds of each
//! are interleaved, the fastest kept (the machine is shared; see the README's Performance
//! section). Run after `cargo run --release -p packaging` and the SSPs (`cosim --dist dist
//! ssp`):
//!
//! `nice cargo run --release -p packaging --example bench_system [--steps N] [dist/X.ssp ...]`

use fmi_cs::types::{fmi2Boolean, fmi2OK};
use fmi_cs_testing::{Instance, Library};
use packaging::workspace_root;
use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Steps per timed round (the trace each component replays; `--steps N` to change): 12 s,
/// the truck study's measuring window, so the rear axles' lead-in (the first 0.4 s and
/// 1.1 s at 15 m/s) weighs in as it does in a study run. Rounds per measurement.
const STEPS: usize = 12_000;
const ROUNDS: usize = 5;
/// The system of the README's table: the truck under hybrid balance control (full
/// cancellation) with MR dampers, on the gravel road at 15 m/s.
const DEFAULT_SYSTEMS: &[&str] = &["Truck_hb100_gravel15.ssp"];

#[derive(Clone, Debug)]
enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

struct ComponentSpec {
    name: String,
    fmu: String,
    parameters: Vec<(String, Value)>,
}

struct Ssd {
    components: Vec<ComponentSpec>,
    /// (start element, start connector, end element, end connector)
    connections: Vec<(String, String, String, String)>,
    step: f64,
}

fn attribute(e: &BytesStart, key: &str) -> Option<String> {
    e.attributes()
        .flatten()
        .find(|a| a.key.local_name().as_ref() == key.as_bytes())
        .map(|a| a.unescape_value().expect("attribute text").into_owned())
}

/// SSD elements are matched by local name (the prefixes are ssd:, ssv:, osp:).
fn parse_ssd(xml: &str) -> Ssd {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut ssd = Ssd {
        components: Vec::new(),
        connections: Vec::new(),
        step: f64::NAN,
    };
    let mut parameter: Option<String> = None;
    loop {
        let event = reader
            .read_event()
            .expect("well-formed SystemStructure.ssd");
        let (Event::Start(e) | Event::Empty(e)) = &event else {
            if matches!(event, Event::Eof) {
                break;
            }
            continue;
        };
        match e.local_name().as_ref() {
            b"Component" => ssd.components.push(ComponentSpec {
                name: attribute(e, "name").expect("component name"),
                fmu: attribute(e, "source").expect("component source"),
                parameters: Vec::new(),
            }),
            b"Parameter" => parameter = attribute(e, "name"),
            b"Real" | b"Integer" | b"Boolean" if parameter.is_some() => {
                let text = attribute(e, "value").expect("parameter value");
                let value = match e.local_name().as_ref() {
                    b"Real" => Value::Real(text.parse().expect("ssv:Real")),
                    b"Integer" => Value::Integer(text.parse().expect("ssv:Integer")),
                    _ => Value::Boolean(text == "true"),
                };
                let name = parameter.take().unwrap();
                let component = ssd
                    .components
                    .last_mut()
                    .expect("parameter outside a component");
                component.parameters.push((name, value));
            }
            b"Connection" => ssd.connections.push((
                attribute(e, "startElement").unwrap(),
                attribute(e, "startConnector").unwrap(),
                attribute(e, "endElement").unwrap(),
                attribute(e, "endConnector").unwrap(),
            )),
            b"FixedStepAlgorithm" => {
                ssd.step = attribute(e, "baseStepSize").unwrap().parse().unwrap();
            }
            _ => {}
        }
    }
    ssd
}

/// What the master needs of a model description: the GUID, and each variable's value
/// reference by name.
struct Description {
    guid: String,
    model_identifier: String,
    value_references: HashMap<String, u32>,
}

fn parse_model_description(xml: &str) -> Description {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut d = Description {
        guid: String::new(),
        model_identifier: String::new(),
        value_references: HashMap::new(),
    };
    loop {
        match reader
            .read_event()
            .expect("well-formed modelDescription.xml")
        {
            Event::Start(e) | Event::Empty(e) => match e.local_name().as_ref() {
                b"fmiModelDescription" => d.guid = attribute(&e, "guid").unwrap(),
                b"CoSimulation" => {
                    d.model_identifier = attribute(&e, "modelIdentifier").unwrap();
                }
                b"ScalarVariable" => {
                    d.value_references.insert(
                        attribute(&e, "name").unwrap(),
                        attribute(&e, "valueReference").unwrap().parse().unwrap(),
                    );
                }
                _ => {}
            },
            Event::Eof => break,
            _ => {}
        }
    }
    d
}

fn zip_entry(archive: &mut zip::ZipArchive<impl Read + std::io::Seek>, name: &str) -> Vec<u8> {
    let mut bytes = Vec::new();
    archive
        .by_name(name)
        .unwrap_or_else(|_| panic!("no {name} in the archive"))
        .read_to_end(&mut bytes)
        .unwrap();
    bytes
}

/// One component of the system, loaded: its library, description and connected ports.
struct Loaded {
    name: String,
    library: Library,
    description: Description,
    parameters: Vec<(u32, Value)>,
    inputs: Vec<u32>,
    outputs: Vec<u32>,
}

struct System {
    components: Vec<Loaded>,
    /// (source component, index in its outputs) → (destination component, index in its inputs)
    wires: Vec<((usize, usize), (usize, usize))>,
    step: f64,
}

fn load(ssp: &Path, scratch: &Path) -> System {
    let file = std::fs::File::open(ssp).unwrap_or_else(|e| panic!("{}: {e}", ssp.display()));
    let mut archive = zip::ZipArchive::new(file).expect("an .ssp is a zip archive");
    let ssd =
        parse_ssd(&String::from_utf8(zip_entry(&mut archive, "SystemStructure.ssd")).unwrap());
    let mut components: Vec<Loaded> = Vec::new();
    for spec in &ssd.components {
        let fmu_bytes = zip_entry(&mut archive, &spec.fmu);
        let mut fmu = zip::ZipArchive::new(std::io::Cursor::new(fmu_bytes)).unwrap();
        let description = parse_model_description(
            &String::from_utf8(zip_entry(&mut fmu, "modelDescription.xml")).unwrap(),
        );
        let binary = format!("binaries/linux64/{}.so", description.model_identifier);
        // One file per component: a library loaded twice from one path is one instance of
        // its globals, and two components of one FMU are what a master loads.
        let path = scratch.join(format!("{}.so", spec.name));
        std::fs::write(&path, zip_entry(&mut fmu, &binary)).unwrap();
        // SAFETY: an FMU library of ours, loaded as any FMI master loads it.
        let library = unsafe { Library::load(&path) };
        let vr = |name: &str| -> u32 {
            *description
                .value_references
                .get(name)
                .unwrap_or_else(|| panic!("{}: no variable {name}", spec.name))
        };
        let parameters = spec
            .parameters
            .iter()
            .map(|(name, value)| (vr(name), value.clone()))
            .collect();
        components.push(Loaded {
            name: spec.name.clone(),
            library,
            parameters,
            description,
            inputs: Vec::new(),
            outputs: Vec::new(),
        });
    }
    let names: Vec<String> = components.iter().map(|c| c.name.clone()).collect();
    let index = |name: &str| names.iter().position(|n| n == name).unwrap();
    let mut wires = Vec::new();
    for (start, start_port, end, end_port) in &ssd.connections {
        let (s, e) = (index(start), index(end));
        let (s_vr, e_vr) = (
            components[s].description.value_references[start_port],
            components[e].description.value_references[end_port],
        );
        let out = match components[s].outputs.iter().position(|&v| v == s_vr) {
            Some(k) => k,
            None => {
                components[s].outputs.push(s_vr);
                components[s].outputs.len() - 1
            }
        };
        components[e].inputs.push(e_vr);
        wires.push(((s, out), (e, components[e].inputs.len() - 1)));
    }
    System {
        components,
        wires,
        step: ssd.step,
    }
}

/// Instantiate, set the SSD's parameter values, initialize (FMI 2.0 CS, start time 0).
fn instantiate(c: &Loaded) -> Instance<'_> {
    let inst = Instance::new(&c.library, &c.description.guid);
    assert_eq!(inst.setup(0.0, None), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    for (vr, value) in &c.parameters {
        let status = match *value {
            Value::Real(x) => inst.set_reals(&[*vr], &[x]),
            Value::Integer(n) => inst.set_integers(&[*vr], &[n]),
            Value::Boolean(b) => inst.set_booleans(&[*vr], &[b as fmi2Boolean]),
        };
        assert_eq!(status, fmi2OK, "{}: parameter {vr}", c.name);
    }
    assert_eq!(inst.exit_init(), fmi2OK, "{}", c.name);
    inst
}

/// C-ABI calls of one component for one communication step, panicking on any status but OK.
fn exchange(inst: &Instance, c: &Loaded, inputs: &[f64], outputs: &mut [f64], t: f64, h: f64) {
    let lib = &c.library;
    // SAFETY: live instance; buffers sized to the value-reference lists.
    unsafe {
        if !c.inputs.is_empty() {
            let s = (lib.set_real)(inst.c, c.inputs.as_ptr(), c.inputs.len(), inputs.as_ptr());
            assert_eq!(s, fmi2OK, "{}: fmi2SetReal", c.name);
        }
        let s = (lib.do_step)(inst.c, t, h, 1);
        assert_eq!(s, fmi2OK, "{}: fmi2DoStep at {t}", c.name);
        if !c.outputs.is_empty() {
            let s = (lib.get_real)(
                inst.c,
                c.outputs.as_ptr(),
                c.outputs.len(),
                outputs.as_mut_ptr(),
            );
            assert_eq!(s, fmi2OK, "{}: fmi2GetReal", c.name);
        }
    }
}

/// One system run of `steps` steps from fresh instances: ns per step, and, if `record`,
/// each component's inputs at every step (the trace the components replay alone; recorded
/// in the warm-up run only, so that the timed runs do what a master does and no more).
fn run_system(system: &System, record: bool, steps: usize) -> (f64, Vec<Vec<f64>>) {
    let instances: Vec<Instance> = system.components.iter().map(instantiate).collect();
    let mut outputs: Vec<Vec<f64>> = system
        .components
        .iter()
        .map(|c| vec![0.0; c.outputs.len()])
        .collect();
    let mut inputs: Vec<Vec<f64>> = system
        .components
        .iter()
        .map(|c| vec![0.0; c.inputs.len()])
        .collect();
    // The outputs at the start: read once, as a master does after initialization.
    for ((inst, c), out) in instances.iter().zip(&system.components).zip(&mut outputs) {
        if !c.outputs.is_empty() {
            let (s, values) = inst.get_reals(&c.outputs);
            assert_eq!(s, fmi2OK, "{}: initial outputs", c.name);
            out.copy_from_slice(&values);
        }
    }
    let mut trace: Vec<Vec<f64>> = system
        .components
        .iter()
        .map(|c| Vec::with_capacity(if record { c.inputs.len() * steps } else { 0 }))
        .collect();
    let h = system.step;
    let started = Instant::now();
    for k in 0..steps {
        let t = k as f64 * h;
        for &((s, o), (e, i)) in &system.wires {
            inputs[e][i] = outputs[s][o];
        }
        for (n, (inst, c)) in instances.iter().zip(&system.components).enumerate() {
            exchange(inst, c, &inputs[n], &mut outputs[n], t, h);
        }
        if record {
            for (recorded, values) in trace.iter_mut().zip(&inputs) {
                recorded.extend_from_slice(values);
            }
        }
    }
    let ns = started.elapsed().as_nanos() as f64 / steps as f64;
    (ns, trace)
}

/// One component alone, replaying its inputs: ns per step.
fn run_alone(c: &Loaded, trace: &[f64], h: f64, steps: usize) -> f64 {
    let inst = instantiate(c);
    let mut outputs = vec![0.0; c.outputs.len()];
    let n = c.inputs.len();
    let started = Instant::now();
    for k in 0..steps {
        let inputs = &trace[k * n..(k + 1) * n];
        exchange(&inst, c, inputs, &mut outputs, k as f64 * h, h);
    }
    started.elapsed().as_nanos() as f64 / steps as f64
}

fn bench(ssp: &Path, steps: usize) {
    let scratch = std::env::temp_dir().join(format!("bench_system_{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let system = load(ssp, &scratch);
    let (_, trace) = run_system(&system, true, steps); // warm-up, and the inputs each replays
    let mut best_system = f64::INFINITY;
    let mut best_alone = vec![f64::INFINITY; system.components.len()];
    for _ in 0..ROUNDS {
        best_system = best_system.min(run_system(&system, false, steps).0);
        for (best, (c, record)) in best_alone
            .iter_mut()
            .zip(system.components.iter().zip(&trace))
        {
            *best = best.min(run_alone(c, record, system.step, steps));
        }
    }
    let sum: f64 = best_alone.iter().sum();
    println!(
        "\n{} ({} components, {} connections, {} steps of {} s per round)\n",
        ssp.file_name().unwrap().to_string_lossy(),
        system.components.len(),
        system.wires.len(),
        steps,
        system.step
    );
    println!("| component | FMU | in / out | alone ns per step |");
    println!("|---|---|---|---|");
    for (c, ns) in system.components.iter().zip(&best_alone) {
        println!(
            "| {} | {} | {} / {} | {:.0} |",
            c.name,
            c.description.model_identifier,
            c.inputs.len(),
            c.outputs.len(),
            ns
        );
    }
    println!("| **sum of the components** | | | **{sum:.0}** |");
    println!(
        "| **system, native master** | | | **{best_system:.0}** ({:.2}× the sum) |",
        best_system / sum
    );
    println!(
        "(one simulated second costs {:.1} ms: {:.0}× faster than real time)",
        best_system / system.step * 1e-6,
        system.step * 1e9 / best_system
    );
    drop(system);
    std::fs::remove_dir_all(&scratch).ok();
}

fn main() {
    println!("{}\n", fmi_cs_testing::host_line());
    let mut args = std::env::args().skip(1).peekable();
    let mut steps = STEPS;
    if args.peek().map(String::as_str) == Some("--steps") {
        args.next();
        steps = args
            .next()
            .and_then(|n| n.parse().ok())
            .filter(|&n| n > 0)
            .expect("--steps takes a positive number of steps");
    }
    let args: Vec<PathBuf> = args.map(PathBuf::from).collect();
    let systems = if args.is_empty() {
        let dist = workspace_root().join("dist");
        DEFAULT_SYSTEMS.iter().map(|s| dist.join(s)).collect()
    } else {
        args
    };
    for ssp in &systems {
        bench(ssp, steps);
    }
}
