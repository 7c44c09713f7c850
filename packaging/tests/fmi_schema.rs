//! Every shipped model description read by rust-fmi's `fmi-schema` (the reader its `fmi`
//! importer uses: typed bindings of the FMI 2.0 and 3.0 schemas, so a missing required
//! attribute, an unknown causality/variability/initial or a value that does not parse fails
//! the read), then checked for what the schema types cannot say: the archive's identity,
//! every variable read, unique value references, a ModelStructure whose entries point at
//! existing variables of the right causality, and the FMI 3.0 description declaring the same
//! variables (name, value reference, causality) as the FMI 2.0 one.
//!
//! It reads dist/ as packaging wrote it, so it runs after packaging (scripts/test.sh does):
//! `cargo test --release -p packaging --test fmi_schema -- --ignored`.

use std::collections::{BTreeMap, BTreeSet};
use std::io::Read;
use std::path::{Path, PathBuf};

use fmi_schema::fmi2::{Causality as Causality2, Fmi2ModelDescription};
use fmi_schema::fmi3::{Causality as Causality3, Fmi3ModelDescription, VariableDependency};
use fmi_schema::traits::FmiModelDescription;

fn dist() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../dist")
}

fn archives(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e} (run packaging first)", dir.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "fmu"))
        .collect();
    found.sort();
    assert!(!found.is_empty(), "no .fmu in {}", dir.display());
    found
}

fn stem(path: &Path) -> String {
    path.file_stem().unwrap().to_string_lossy().into_owned()
}

/// modelDescription.xml of an archive, as the bytes a tool reads.
fn description_text(path: &Path) -> String {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let mut text = String::new();
    zip.by_name("modelDescription.xml")
        .unwrap()
        .read_to_string(&mut text)
        .unwrap();
    text
}

/// A variable as both standards declare it: value reference and causality.
type Declared = BTreeMap<String, (u32, String)>;

fn check_fmi2(path: &Path) -> Declared {
    let id = stem(path);
    let text = description_text(path);
    let md = Fmi2ModelDescription::deserialize(&text)
        .unwrap_or_else(|e| panic!("{id}: fmi-schema refuses the FMI 2.0 description: {e}"));
    assert_eq!(md.fmi_version, "2.0", "{id}");
    assert_eq!(md.co_simulation.as_ref().unwrap().model_identifier, id);
    assert!(md.model_exchange.is_none(), "{id}: Co-Simulation only");
    assert!(
        md.guid.len() == 38 && md.guid.starts_with('{') && md.guid.ends_with('}'),
        "{id}: GUID {}",
        md.guid
    );
    let variables = &md.model_variables.variables;
    assert_eq!(
        variables.len(),
        text.matches("<ScalarVariable").count(),
        "{id}"
    );
    let mut references = BTreeSet::new();
    for v in variables {
        // Value references are unique per base type; ours are unique over all variables.
        assert!(
            references.insert(v.value_reference),
            "{id}: {} reuses its VR",
            v.name
        );
    }
    // ModelStructure indices are 1-based positions in ModelVariables.
    let at = |index: u32| -> &fmi_schema::fmi2::ScalarVariable {
        variables
            .get(index as usize - 1)
            .unwrap_or_else(|| panic!("{id}: ModelStructure index {index} out of range"))
    };
    let outputs = &md.model_structure.outputs.unknowns;
    let declared_outputs = variables
        .iter()
        .filter(|v| v.causality == Causality2::Output)
        .count();
    assert_eq!(
        outputs.len(),
        declared_outputs,
        "{id}: every output listed once"
    );
    for unknown in outputs {
        assert_eq!(at(unknown.index).causality, Causality2::Output, "{id}");
        for &d in &unknown.dependencies {
            // Co-Simulation outputs depend on inputs only (FMI 2.0 §3.3.1).
            assert_eq!(
                at(d).causality,
                Causality2::Input,
                "{id}: output dependency {d}"
            );
        }
    }
    for unknown in &md.model_structure.initial_unknowns.unknowns {
        let v = at(unknown.index);
        assert!(
            matches!(
                v.causality,
                Causality2::Output | Causality2::CalculatedParameter | Causality2::Local
            ),
            "{id}: initial unknown {}",
            v.name
        );
        for &d in &unknown.dependencies {
            assert!(
                matches!(at(d).causality, Causality2::Input | Causality2::Parameter),
                "{id}: initial unknown {} depends on {}",
                v.name,
                at(d).name
            );
        }
    }
    variables
        .iter()
        .map(|v| {
            (
                v.name.clone(),
                (v.value_reference, format!("{:?}", v.causality)),
            )
        })
        .collect()
}

/// Where fmi-schema 0.8.0 departs from the FMI 3.0 schema (fmi3Variable.xsd, fmi3Unit.xsd),
/// each with the refusal it produces and the edit that reads around it. It reads strictly
/// (an attribute it does not model is an error), so each departure refuses valid
/// descriptions:
/// - `Float64` lacks `unit` (fmi3Float64Attributes -> fmi3RealAttributes: quantity, unit,
///   displayUnit, relativeQuantity, unbounded). Read around by dropping the Float64 units,
///   each first checked here against UnitDefinitions.
/// - `BaseUnit` names the ampere and kelvin exponents `a` and `k`; the schema says `A`, `K`.
///   Read around by renaming them.
///
/// - No `Enumeration` variable type (it is skipped silently; see `check_fmi3`).
///
/// Any other refusal fails the test; once fmi-schema reads a construct, its detour is no
/// longer taken (the test prints which were).
/// An edit of the description text (model identifier, text) that reads around one departure.
type ReadAround = fn(&str, &str) -> String;

const DEPARTURES: [(&str, ReadAround); 3] = [
    (
        r#"unknown field "unit" in element "FmiFloat64""#,
        drop_float64_units,
    ),
    (r#"unknown field "A" in element "BaseUnit""#, |_, t| {
        rename_base_unit_exponent(t, "A", "a")
    }),
    (r#"unknown field "K" in element "BaseUnit""#, |_, t| {
        rename_base_unit_exponent(t, "K", "k")
    }),
];

fn rename_base_unit_exponent(text: &str, schema_name: &str, fmi_schema_name: &str) -> String {
    let (from, to) = (
        format!(" {schema_name}=\""),
        format!(" {fmi_schema_name}=\""),
    );
    let mut pieces = text.split("<BaseUnit");
    let mut out = pieces.next().unwrap().to_owned();
    for element in pieces {
        // Every attribute of the element, the first included, follows a space.
        let end = element.find("/>").unwrap();
        out.push_str("<BaseUnit");
        out.push_str(&element[..end].replace(&from, &to));
        out.push_str(&element[end..]);
    }
    out
}

fn drop_float64_units(id: &str, text: &str) -> String {
    let defined: BTreeSet<&str> = text
        .split("<Unit name=\"")
        .skip(1)
        .map(|rest| rest.split('"').next().unwrap())
        .collect();
    let mut out = String::with_capacity(text.len());
    for (i, element) in text.split("<Float64 ").enumerate() {
        if i == 0 {
            out.push_str(element);
            continue;
        }
        out.push_str("<Float64 ");
        let end = element.find("/>").or_else(|| element.find('>')).unwrap();
        let (attributes, rest) = element.split_at(end);
        match attributes.find(" unit=\"") {
            Some(start) => {
                let value_start = start + " unit=\"".len();
                let value_end = value_start + attributes[value_start..].find('"').unwrap();
                let unit = &attributes[value_start..value_end];
                assert!(
                    defined.contains(unit),
                    "{id}: unit {unit} not in UnitDefinitions"
                );
                out.push_str(&attributes[..start]);
                out.push_str(&attributes[value_end + 1..]);
            }
            None => out.push_str(attributes),
        }
        out.push_str(rest);
    }
    out
}

/// The FMI 3.0 description as fmi-schema reads it, and the departures that had to be read
/// around.
fn read_fmi3(id: &str, text: &str) -> (Fmi3ModelDescription, Vec<&'static str>) {
    let mut text = text.to_owned();
    let mut detours = Vec::new();
    loop {
        let error = match Fmi3ModelDescription::deserialize(&text) {
            Ok(md) => return (md, detours),
            Err(e) => e.to_string(),
        };
        let Some((refusal, edit)) = DEPARTURES
            .iter()
            .find(|(refusal, _)| error.contains(refusal) && !detours.contains(refusal))
        else {
            panic!("{id}: fmi-schema refuses the FMI 3.0 description: {error} (after reading around {detours:?})");
        };
        detours.push(*refusal);
        text = edit(id, &text);
    }
}

/// Name, value reference and causality of every `<Enumeration>` variable of the text.
fn enumeration_variables(text: &str) -> Vec<(String, u32, Causality3)> {
    let attribute = |element: &str, name: &str| -> Option<String> {
        let start = element.find(&format!(" {name}=\""))? + name.len() + 3;
        Some(element[start..start + element[start..].find('"')?].to_owned())
    };
    text.split("<Enumeration ")
        .skip(1)
        .map(|rest| {
            let element = format!(" {}", &rest[..rest.find('>').unwrap()]);
            let causality = match attribute(&element, "causality").as_deref() {
                Some("parameter") => Causality3::Parameter,
                Some("input") => Causality3::Input,
                Some("output") => Causality3::Output,
                other => panic!("Enumeration with causality {other:?}"),
            };
            (
                attribute(&element, "name").unwrap(),
                attribute(&element, "valueReference")
                    .unwrap()
                    .parse()
                    .unwrap(),
                causality,
            )
        })
        .collect()
}

fn check_fmi3(path: &Path) -> Declared {
    let id = stem(path);
    let text = description_text(path);
    let (md, detours) = read_fmi3(&id, &text);
    for detour in detours {
        eprintln!("{id}: FMI 3.0 read around fmi-schema's departure from the schema: {detour}");
    }
    assert_eq!(md.fmi_version, "3.0", "{id}");
    assert_eq!(md.co_simulation.as_ref().unwrap().model_identifier, id);
    assert!(
        md.model_exchange.is_none() && md.scheduled_execution.is_none(),
        "{id}: Co-Simulation only"
    );
    assert!(!md.instantiation_token.is_empty(), "{id}");
    let declared_tags = ["Float64", "Int32", "Boolean", "String"]
        .iter()
        .map(|tag| text.matches(&format!("<{tag} ")).count())
        .sum::<usize>();
    // fmi-schema 0.8.0 has no Enumeration variable (fmi3Variable.xsd has one) and skips the
    // elements it does not know inside ModelVariables without a word: they are read from the
    // text here, so that the rest of the checks see every variable.
    let enumerations = enumeration_variables(&text);
    assert_eq!(
        md.model_variables.len(),
        declared_tags,
        "{id}: variables fmi-schema read"
    );
    if !enumerations.is_empty() {
        eprintln!(
            "{id}: FMI 3.0 read around fmi-schema's departure from the schema: \
             no Enumeration variables ({} read from the text)",
            enumerations.len()
        );
    }
    let mut by_reference = BTreeMap::new();
    let read = md
        .model_variables
        .iter_abstract()
        .map(|v| (v.name(), v.value_reference(), v.causality()));
    for (name, vr, causality) in
        read.chain(enumerations.iter().map(|(n, v, c)| (n.as_str(), *v, *c)))
    {
        // FMI 3.0: value references are unique over all variables.
        let previous = by_reference.insert(vr, (name, causality));
        assert!(previous.is_none(), "{id}: {name} reuses its VR");
    }
    let causality = |vr: u32| -> Causality3 {
        by_reference
            .get(&vr)
            .unwrap_or_else(|| panic!("{id}: ModelStructure names VR {vr}, no variable has it"))
            .1
    };
    let mut listed_outputs = BTreeSet::new();
    for unknown in &md.model_structure.unknowns {
        match unknown {
            VariableDependency::Output(u) => {
                assert_eq!(causality(u.value_reference), Causality3::Output, "{id}");
                assert!(
                    listed_outputs.insert(u.value_reference),
                    "{id}: output listed twice"
                );
                for &d in u.dependencies.iter().flat_map(|l| l.0.iter()) {
                    assert_eq!(
                        causality(d),
                        Causality3::Input,
                        "{id}: output dependency {d}"
                    );
                }
            }
            VariableDependency::InitialUnknown(u) => {
                assert!(
                    matches!(
                        causality(u.value_reference),
                        Causality3::Output | Causality3::CalculatedParameter | Causality3::Local
                    ),
                    "{id}: initial unknown VR {}",
                    u.value_reference
                );
                for &d in u.dependencies.iter().flat_map(|l| l.0.iter()) {
                    assert!(
                        matches!(causality(d), Causality3::Input | Causality3::Parameter),
                        "{id}: initial unknown VR {} depends on VR {d}",
                        u.value_reference
                    );
                }
            }
            other => panic!("{id}: a Co-Simulation FMU without states lists {other:?}"),
        }
    }
    let declared_outputs = by_reference
        .values()
        .filter(|(_, c)| *c == Causality3::Output)
        .count();
    assert_eq!(
        listed_outputs.len(),
        declared_outputs,
        "{id}: every output listed"
    );
    by_reference
        .into_iter()
        .filter(|(_, (_, c))| *c != Causality3::Independent)
        .map(|(vr, (name, c))| (name.to_owned(), (vr, format!("{c:?}"))))
        .collect()
}

#[test]
#[ignore = "reads dist/: run after packaging (scripts/test.sh does)"]
fn fmi_schema_reads_every_shipped_description_and_both_standards_declare_the_same_variables() {
    let fmi2 = archives(&dist());
    let fmi3 = archives(&dist().join("3.0"));
    assert_eq!(
        fmi2.iter().map(|p| stem(p)).collect::<Vec<_>>(),
        fmi3.iter().map(|p| stem(p)).collect::<Vec<_>>(),
        "one FMI 3.0 archive per FMI 2.0 archive"
    );
    for (path2, path3) in fmi2.iter().zip(&fmi3) {
        let (two, three) = (check_fmi2(path2), check_fmi3(path3));
        assert_eq!(two, three, "{}: the two standards disagree", stem(path2));
        eprintln!(
            "{}: fmi-schema reads FMI 2.0 and 3.0 ({} variables, same names, VRs, causalities)",
            stem(path2),
            two.len()
        );
    }
}
