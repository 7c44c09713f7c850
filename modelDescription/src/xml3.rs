//! The FMI 3.0 `modelDescription.xml`, from the same table as the FMI 2.0 one.
//!
//! What differs from FMI 2.0 (FMI 3.0 standard, sections 2.4 and 4.3): one element per type
//! (`Float64`, `Int32`, `Boolean`, `String` with a `Start` child, `Enumeration`), the
//! mandatory independent variable `time`, `ModelStructure` entries by value reference (not
//! by index), `instantiationToken` instead of `guid`, the Co-Simulation capability flags of
//! FMI 3.0, display units beside each unit, and selectors as true Enumerations (an
//! `EnumerationType` per selector; FMI 2.0 keeps them Integers, see `Selector`).

use crate::xml::{causality_name, initial_name, is_zero, variability_name};
use crate::{
    format_real, units, Access, Causality, Describe, Fmi3Type, Initial, Var, GENERATOR,
    LOG_CATEGORIES,
};
use serde::Serialize;

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct FmiModelDescription {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "Vec::is_empty")]
    unit_definitions: Vec<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Vec::is_empty")]
    type_definitions: Vec<TypeDefinitions>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

/// Capabilities. Model Exchange and Scheduled Execution are not offered (no element), event
/// mode neither (`hasEventMode="false"`): a step always runs to its end.
#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canGetAndSetFMUState")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUState")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivatives")]
    directional_derivatives: bool,
    #[serde(rename = "@providesAdjointDerivatives")]
    adjoint_derivatives: bool,
    #[serde(rename = "@providesPerElementDependencies")]
    per_element_dependencies: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@providesIntermediateUpdate")]
    intermediate_update: bool,
    #[serde(rename = "@mightReturnEarlyFromDoStep")]
    might_return_early: bool,
    #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate")]
    return_early_after_update: bool,
    #[serde(rename = "@hasEventMode")]
    has_event_mode: bool,
    #[serde(rename = "@providesEvaluateDiscreteStates")]
    evaluate_discrete_states: bool,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

#[derive(Serialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnit,
    #[serde(rename = "DisplayUnit", skip_serializing_if = "Vec::is_empty")]
    display: Vec<DisplayUnit>,
}

#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i32,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i32,
    #[serde(rename = "@A", skip_serializing_if = "is_zero")]
    a: i32,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    rad: i32,
}

#[derive(Serialize)]
struct DisplayUnit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@factor")]
    factor: String,
}

/// One `EnumerationType` per selector: its items with the values the Integer of FMI 2.0
/// carries (1..n).
#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "EnumerationType")]
    enumerations: Vec<EnumerationType>,
}

#[derive(Serialize)]
struct EnumerationType {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Item")]
    items: Vec<EnumerationItem>,
}

#[derive(Serialize)]
struct EnumerationItem {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@value")]
    value: i32,
    #[serde(rename = "@description", skip_serializing_if = "str::is_empty")]
    description: &'static str,
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
struct Category {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: String,
    #[serde(rename = "@stopTime")]
    stop_time: String,
    #[serde(rename = "@stepSize")]
    step_size: String,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "$value")]
    variables: Vec<Variable>,
}

/// The attributes every variable element has.
#[derive(Serialize)]
struct Common {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description", skip_serializing_if = "str::is_empty")]
    description: &'static str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
}

#[derive(Serialize)]
enum Variable {
    Float64(Float64),
    Int32(Integer),
    Boolean(Scalar),
    String(StringVariable),
    Enumeration(Enumeration),
}

#[derive(Serialize)]
struct Float64 {
    #[serde(flatten)]
    common: Common,
    #[serde(rename = "@unit", skip_serializing_if = "str::is_empty")]
    unit: &'static str,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct Integer {
    #[serde(flatten)]
    common: Common,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct Scalar {
    #[serde(flatten)]
    common: Common,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct StringVariable {
    #[serde(flatten)]
    common: Common,
    #[serde(rename = "Start", skip_serializing_if = "Option::is_none")]
    start: Option<StartValue>,
}

#[derive(Serialize)]
struct StartValue {
    #[serde(rename = "@value")]
    value: String,
}

#[derive(Serialize)]
struct Enumeration {
    #[serde(flatten)]
    common: Common,
    #[serde(rename = "@declaredType")]
    declared_type: &'static str,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "$value")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
enum Unknown {
    Output(Dependencies),
    InitialUnknown(Dependencies),
}

#[derive(Serialize)]
struct Dependencies {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
}

/// The value reference of the independent variable `time`, which only FMI 3.0 declares:
/// the first one after the table's rows, so that every row keeps its FMI 2.0 value
/// reference.
pub fn time_value_reference<M: Describe>() -> u32 {
    M::VARIABLES.len() as u32
}

/// A bound as `xs:double` accepts it; an infinite bound is no bound.
fn bound(x: Option<f64>) -> Option<String> {
    x.filter(|x| x.is_finite()).map(format_real)
}

fn variable<M: Describe>(vr: u32, v: &Var<M>, model: &M) -> Variable {
    let common = Common {
        name: v.name,
        value_reference: vr,
        description: v.description,
        causality: causality_name(v.causality),
        variability: variability_name(v.variability),
        // The FMI 3.0 defaults (section 2.4.7.5) are those of FMI 2.0: written where they
        // are not implied, plus always for outputs and calculated parameters, since some
        // importers do not derive them.
        initial: v
            .initial()
            .filter(|_| v.causality != Causality::Input)
            .and_then(|i| match (v.causality, i) {
                (Causality::Parameter, Initial::Exact) => None,
                _ => Some(initial_name(i)),
            }),
    };
    let with_start = v.has_start();
    match (&v.access, v.fmi3_type()) {
        (Access::Real(get, _), _) => Variable::Float64(Float64 {
            common,
            unit: v.unit,
            min: bound(v.min),
            max: bound(v.max),
            start: with_start.then(|| format_real(get(model))),
        }),
        (Access::Integer(get, _), Fmi3Type::Enumeration) => Variable::Enumeration(Enumeration {
            common,
            declared_type: v.selector.map_or("", |sel| sel.type_name),
            start: with_start.then(|| get(model).to_string()),
        }),
        (Access::Integer(get, _), _) => Variable::Int32(Integer {
            common,
            min: v.min.map(|x| format!("{}", x as i64)),
            max: v.max.map(|x| format!("{}", x as i64)),
            start: with_start.then(|| get(model).to_string()),
        }),
        (Access::Boolean(get, _), _) => Variable::Boolean(Scalar {
            common,
            start: with_start.then(|| get(model).to_string()),
        }),
        (Access::String(get, _), _) => Variable::String(StringVariable {
            common,
            start: with_start.then(|| StartValue {
                value: get(model).to_string(),
            }),
        }),
    }
}

/// Value references of the inputs an output depends on, in ascending order.
fn dependency_list<M: Describe>(v: &Var<M>) -> String {
    let mut vrs: Vec<u32> = v
        .depends_on
        .iter()
        .map(|name| {
            crate::value_reference::<M>(name)
                .unwrap_or_else(|| panic!("'{}' depends on undeclared '{name}'", v.name))
        })
        .collect();
    vrs.sort_unstable();
    vrs.iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

pub(crate) fn render<M: Describe>(token: &str) -> String {
    let model = M::default();
    let vars = M::VARIABLES;

    let mut unit_names: Vec<&'static str> = vars
        .iter()
        .map(|v| v.unit)
        .filter(|u| !u.is_empty())
        .collect();
    // `time` is in seconds.
    unit_names.push("s");
    unit_names.sort_unstable();
    unit_names.dedup();
    let units: Vec<Unit> = unit_names
        .into_iter()
        .map(|name| {
            let def = units::lookup(name)
                .unwrap_or_else(|| panic!("unit '{name}' is not in units::KNOWN_UNITS"));
            Unit {
                name: def.name,
                base: BaseUnit {
                    kg: def.kg,
                    m: def.m,
                    s: def.s,
                    a: def.a,
                    rad: def.rad,
                },
                display: units::DISPLAY_UNITS
                    .iter()
                    .filter(|(unit, _, _)| *unit == name)
                    .map(|&(_, display, factor)| DisplayUnit {
                        name: display,
                        factor: format_real(factor),
                    })
                    .collect(),
            }
        })
        .collect();

    let mut enumerations: Vec<EnumerationType> = Vec::new();
    for sel in vars.iter().filter_map(|v| v.selector) {
        if enumerations.iter().any(|e| e.name == sel.type_name) {
            continue;
        }
        enumerations.push(EnumerationType {
            name: sel.type_name,
            items: sel
                .items
                .iter()
                .enumerate()
                .map(|(i, item)| EnumerationItem {
                    name: item.name,
                    value: crate::Selector::value_at(i),
                    description: item.description,
                })
                .collect(),
        });
    }
    let type_definitions = if enumerations.is_empty() {
        Vec::new()
    } else {
        vec![TypeDefinitions { enumerations }]
    };

    let mut variables = vec![Variable::Float64(Float64 {
        common: Common {
            name: "time",
            value_reference: time_value_reference::<M>(),
            description: "Simulation time",
            causality: "independent",
            variability: "continuous",
            initial: None,
        },
        unit: "s",
        min: None,
        max: None,
        start: None,
    })];
    variables.extend(
        vars.iter()
            .enumerate()
            .map(|(vr, v)| variable(vr as u32, v, &model)),
    );

    let mut unknowns: Vec<Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(vr, v)| {
            Unknown::Output(Dependencies {
                value_reference: vr as u32,
                dependencies: Some(dependency_list(v)),
            })
        })
        .collect();
    // As in FMI 2.0 (section 2.4.8 of FMI 3.0): outputs with initial approx or calculated and
    // all calculated parameters, with the same dependencies on the Knowns of Initialization
    // Mode (parameters, feedthrough inputs), here by value reference.
    unknowns.extend(
        vars.iter()
            .enumerate()
            .filter(|(_, v)| {
                (v.causality == Causality::Output
                    && matches!(v.initial(), Some(Initial::Approx | Initial::Calculated)))
                    || v.causality == Causality::CalculatedParameter
            })
            .map(|(vr, v)| {
                Unknown::InitialUnknown(Dependencies {
                    value_reference: vr as u32,
                    dependencies: Some(
                        crate::initial_dependencies::<M>(v)
                            .iter()
                            .map(|d| d.to_string())
                            .collect::<Vec<_>>()
                            .join(" "),
                    ),
                })
            }),
    );

    let ex = M::DEFAULT_EXPERIMENT;
    let md = FmiModelDescription {
        fmi_version: "3.0",
        model_name: M::MODEL_IDENTIFIER,
        instantiation_token: token.to_string(),
        description: M::DESCRIPTION,
        generation_tool: GENERATOR,
        version: env!("CARGO_PKG_VERSION"),
        naming: "structured",
        co_simulation: CoSimulation {
            model_identifier: M::MODEL_IDENTIFIER,
            needs_execution_tool: false,
            once_per_process: false,
            get_set_state: true,
            serialize_state: true,
            directional_derivatives: false,
            adjoint_derivatives: false,
            per_element_dependencies: false,
            variable_step: true,
            max_output_derivative_order: 0,
            intermediate_update: false,
            might_return_early: false,
            return_early_after_update: false,
            has_event_mode: false,
            evaluate_discrete_states: false,
        },
        unit_definitions: vec![UnitDefinitions { units }],
        type_definitions,
        log_categories: LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(name, description)| Category { name, description })
                .collect(),
        },
        default_experiment: DefaultExperiment {
            start_time: format_real(ex.start_time),
            stop_time: format_real(ex.stop_time),
            step_size: format_real(ex.step_size),
        },
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure { unknowns },
    };

    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    md.serialize(ser).expect("model description serializes");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}

/// The complete FMI 3.0 `modelDescription.xml` of a model, instantiation token included.
pub fn model_description3_xml<M: Describe>() -> String {
    render::<M>(&crate::instantiation_token::<M>())
}
