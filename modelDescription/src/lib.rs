//! Variable declarations -> `modelDescription.xml`, GUID and documentation.
//!
//! A model implements [`Describe`]: its identifier, a description and one `const` table of
//! [`Var`] rows. Everything an importer sees of the interface is generated from that table
//! here; the FMI layer (`fmi-cs`) dispatches `fmi2Get*/fmi2Set*` through the same rows.

mod html;
pub mod references;
pub mod units;
mod var;
mod xml;

pub use html::{documentation_html, variables_markdown};
pub use var::{is_legal_combination, Access, Causality, Initial, Var, VarType, Variability};
pub use xml::model_description_xml;

/// The experiment an importer gets by default (FMI `DefaultExperiment`).
#[derive(Debug, Clone, Copy)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// What a model declares about itself. The FMI layer adds behaviour; this is the interface.
pub trait Describe: Default + 'static {
    /// `modelIdentifier` and `modelName`: also the `.fmu` and shared-library file name.
    const MODEL_IDENTIFIER: &'static str;
    const DESCRIPTION: &'static str;
    /// Notes for the model's `documentation/index.html`: where the defaults come from, the
    /// assumptions, the publications cited. Plain text; a blank line starts a paragraph.
    /// Kept out of the variable descriptions, which a tool shows in its parameter dialog.
    const NOTES: &'static str = "";
    const VARIABLES: &'static [Var<Self>];
    const DEFAULT_EXPERIMENT: Experiment = Experiment {
        start_time: 0.0,
        stop_time: 1.0,
        step_size: 1e-3,
    };
}

/// Version of the generator (becomes `generationTool` and part of every GUID).
pub const GENERATOR: &str = concat!("semi-active-suspension-fmus ", env!("CARGO_PKG_VERSION"));

/// FMI log categories every FMU of ours declares, in `LogCategories` order.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Informational messages: initialization, resets, parameter summaries",
    ),
    (
        "logStatusWarning",
        "Messages of calls that return fmi2Warning",
    ),
    (
        "logStatusError",
        "Messages of calls that return fmi2Error (bad arguments, illegal calls, failed steps)",
    ),
    ("logAll", "All of the above"),
];

/// The GUID: a SHA-256 of the whole model description (rendered with an empty GUID),
/// formatted as a UUID. Any change of a name, unit, start value, range or description gives
/// a new GUID, and the same source always gives the same one.
pub fn guid<M: Describe>() -> String {
    use sha2::{Digest, Sha256};
    let digest = Sha256::digest(xml::render::<M>("").as_bytes());
    let h: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &h[0..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..32]
    )
}

/// Index of a variable by name (its value reference), for models and tests.
pub fn value_reference<M: Describe>(name: &str) -> Option<u32> {
    M::VARIABLES
        .iter()
        .position(|v| v.name == name)
        .map(|i| i as u32)
}

/// Everything wrong with a table that would make a non-conformant FMU. Empty when fine.
pub fn table_problems<M: Describe>() -> Vec<String> {
    let mut problems = Vec::new();
    let vars = M::VARIABLES;
    for (i, v) in vars.iter().enumerate() {
        if v.name.is_empty() || !is_structured_name(v.name) {
            problems.push(format!("'{}': not a structured FMI name", v.name));
        }
        if vars[..i].iter().any(|w| w.name == v.name) {
            problems.push(format!("'{}': declared twice", v.name));
        }
        if !is_legal_combination(v.causality, v.variability, v.initial()) {
            problems.push(format!(
                "'{}': illegal causality/variability/initial {:?}/{:?}/{:?}",
                v.name,
                v.causality,
                v.variability,
                v.initial()
            ));
        }
        if v.var_type() != VarType::Real && v.variability == Variability::Continuous {
            problems.push(format!("'{}': non-Real variables must be discrete", v.name));
        }
        if !v.unit.is_empty() && units::lookup(v.unit).is_none() {
            problems.push(format!("'{}': unit '{}' is not defined", v.name, v.unit));
        }
        for dep in v.depends_on {
            match vars.iter().find(|w| w.name == *dep) {
                Some(w) if w.causality == Causality::Input => {}
                _ => problems.push(format!(
                    "'{}': depends on '{}', which is no input",
                    v.name, dep
                )),
            }
        }
        if !v.depends_on.is_empty() && v.causality != Causality::Output {
            problems.push(format!("'{}': only outputs declare dependencies", v.name));
        }
        let settable = match &v.access {
            Access::Real(_, s) => s.is_some(),
            Access::Integer(_, s) => s.is_some(),
            Access::Boolean(_, s) => s.is_some(),
            Access::String(_, s) => s.is_some(),
        };
        let must_be_settable = matches!(v.causality, Causality::Parameter | Causality::Input);
        if settable != must_be_settable {
            problems.push(format!(
                "'{}': setter present = {settable}, expected {must_be_settable}",
                v.name
            ));
        }
        if let (Some(lo), Some(hi)) = (v.min, v.max) {
            if lo > hi {
                problems.push(format!("'{}': min {lo} > max {hi}", v.name));
            }
        }
        if v.has_start() {
            let start = match &v.access {
                Access::Real(get, _) => Some(get(&M::default())),
                Access::Integer(get, _) => Some(get(&M::default()) as f64),
                _ => None,
            };
            if let Some(x) = start {
                if !x.is_finite() {
                    problems.push(format!("'{}': start value {x} is not finite", v.name));
                }
                if v.min.is_some_and(|lo| x < lo) || v.max.is_some_and(|hi| x > hi) {
                    problems.push(format!("'{}': start value {x} outside [min, max]", v.name));
                }
            }
        }
    }
    problems
}

/// FMI 2.0 `variableNamingConvention="structured"`: dot-separated identifiers, each an
/// ASCII letter or `_` followed by letters, digits and `_` (array subscripts are not used).
pub fn is_structured_name(name: &str) -> bool {
    name.split('.').all(|part| {
        let mut chars = part.chars();
        matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
            && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
    })
}

/// `f64` as FMI XML writes it: shortest text that reads back to the same bits.
pub fn format_real(x: f64) -> String {
    format!("{x:?}")
}

#[cfg(test)]
mod tests;
