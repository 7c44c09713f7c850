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
mod xml3;

pub use html::{documentation_html, variables_markdown};
pub use var::{
    is_legal_combination, Access, Causality, Fmi3Type, Initial, Item, Selector, Var, VarType,
    Variability,
};
pub use xml::model_description_xml;
pub use xml3::{model_description3_xml, time_value_reference};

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
    uuid_of(&xml::render::<M>(""))
}

/// The FMI 3.0 `instantiationToken`, made the same way from the FMI 3.0 description.
pub fn instantiation_token<M: Describe>() -> String {
    uuid_of(&xml3::render::<M>(""))
}

/// The first 128 bits of SHA-256 of `text`, formatted as a UUID in braces.
fn uuid_of(text: &str) -> String {
    use sha2::{Digest, Sha256};
    let digest = Sha256::digest(text.as_bytes());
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

/// Value references (ascending) of the Knowns an initial unknown depends on, in both
/// standards: every parameter (causality parameter, initial exact), and for an output its
/// feedthrough inputs (see the comment on `InitialUnknowns` in the FMI 2.0 writer).
pub fn initial_dependencies<M: Describe>(v: &Var<M>) -> Vec<u32> {
    M::VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, w)| {
            w.causality == Causality::Parameter
                || (v.causality == Causality::Output && v.depends_on.contains(&w.name))
        })
        .map(|(i, _)| i as u32)
        .collect()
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
        if let Some(sel) = v.selector {
            problems.extend(selector_problems(v, sel));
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

/// A selector is an Integer parameter whose range is exactly its items, each item a plain
/// identifier, unique, and described without `;` (the separator of the listing).
fn selector_problems<M>(v: &Var<M>, sel: &Selector) -> Vec<String> {
    let mut problems = Vec::new();
    if v.var_type() != VarType::Integer || v.causality != Causality::Parameter {
        problems.push(format!(
            "'{}': a selector must be an Integer parameter",
            v.name
        ));
    }
    if sel.items.is_empty() {
        problems.push(format!("'{}': a selector needs items", v.name));
    }
    if v.min != Some(1.0) || v.max != Some(sel.items.len() as f64) {
        problems.push(format!(
            "'{}': a selector's range must be [1, {}] (its items)",
            v.name,
            sel.items.len()
        ));
    }
    if !is_structured_name(sel.type_name) {
        problems.push(format!(
            "'{}': selector type name '{}' is not an identifier",
            v.name, sel.type_name
        ));
    }
    for (i, it) in sel.items.iter().enumerate() {
        if it.name.contains('.') || !is_structured_name(it.name) {
            problems.push(format!(
                "'{}': item '{}' is not an identifier",
                v.name, it.name
            ));
        }
        if sel.items[..i].iter().any(|o| o.name == it.name) {
            problems.push(format!("'{}': item '{}' declared twice", v.name, it.name));
        }
        if it.description.contains(';') {
            problems.push(format!(
                "'{}': description of item '{}' contains ';'",
                v.name, it.name
            ));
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
