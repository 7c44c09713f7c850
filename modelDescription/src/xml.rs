//! `modelDescription.xml` as serde structures, written by quick-xml.

use crate::{
    format_real, units, Access, Causality, Describe, Initial, Var, Variability, GENERATOR,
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
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(
        rename = "UnitDefinitions",
        skip_serializing_if = "UnitDefinitions::is_empty"
    )]
    unit_definitions: UnitDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

impl UnitDefinitions {
    fn is_empty(&self) -> bool {
        self.units.is_empty()
    }
}

#[derive(Serialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnit,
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

/// Shared with the FMI 3.0 writer: the same names in both standards.
pub(crate) fn is_zero(x: &i32) -> bool {
    *x == 0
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
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description", skip_serializing_if = "str::is_empty")]
    description: std::borrow::Cow<'static, str>,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "$value")]
    type_element: TypeElement,
}

#[derive(Serialize)]
enum TypeElement {
    Real(RealAttributes),
    Integer(IntegerAttributes),
    Boolean(StartOnly),
    String(StartOnly),
}

#[derive(Serialize)]
struct RealAttributes {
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
struct IntegerAttributes {
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct StartOnly {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs", skip_serializing_if = "Unknowns::is_empty")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns", skip_serializing_if = "Unknowns::is_empty")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

impl Unknowns {
    fn is_empty(&self) -> bool {
        self.unknowns.is_empty()
    }
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
}

/// Shared with the FMI 3.0 writer: the same names in both standards.
pub(crate) fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

/// Shared with the FMI 3.0 writer: the same names in both standards.
pub(crate) fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// Shared with the FMI 3.0 writer: the same names in both standards.
pub(crate) fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

fn type_element<M: Describe>(v: &Var<M>, model: &M) -> TypeElement {
    let with_start = v.has_start();
    let bound = |x: Option<f64>| x.map(format_real);
    match &v.access {
        Access::Real(get, _) => TypeElement::Real(RealAttributes {
            unit: v.unit,
            min: bound(v.min),
            max: bound(v.max),
            start: with_start.then(|| format_real(get(model))),
        }),
        Access::Integer(get, _) => TypeElement::Integer(IntegerAttributes {
            min: v.min.map(|x| format!("{}", x as i64)),
            max: v.max.map(|x| format!("{}", x as i64)),
            start: with_start.then(|| get(model).to_string()),
        }),
        Access::Boolean(get, _) => TypeElement::Boolean(StartOnly {
            start: with_start.then(|| get(model).to_string()),
        }),
        Access::String(get, _) => TypeElement::String(StartOnly {
            start: with_start.then(|| get(model).to_string()),
        }),
    }
}

/// Index list (1-based positions in `ModelVariables`) of the inputs an output depends on.
fn dependency_list<M: Describe>(v: &Var<M>) -> String {
    let vars = M::VARIABLES;
    let mut indices: Vec<usize> = v
        .depends_on
        .iter()
        .map(|name| {
            vars.iter()
                .position(|w| w.name == *name)
                .unwrap_or_else(|| panic!("'{}' depends on undeclared '{name}'", v.name))
                + 1
        })
        .collect();
    indices.sort_unstable();
    indices
        .iter()
        .map(|i| i.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

/// Index list (1-based) of the Knowns an initial unknown depends on
/// ([`crate::initial_dependencies`]).
fn initial_dependency_list<M: Describe>(v: &Var<M>) -> String {
    crate::initial_dependencies::<M>(v)
        .iter()
        .map(|vr| (vr + 1).to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

pub(crate) fn render<M: Describe>(guid: &str) -> String {
    let model = M::default();
    let vars = M::VARIABLES;

    let mut unit_names: Vec<&'static str> = vars
        .iter()
        .map(|v| v.unit)
        .filter(|u| !u.is_empty())
        .collect();
    unit_names.sort_unstable();
    unit_names.dedup();
    let units = unit_names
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
            }
        })
        .collect();

    let variables = vars
        .iter()
        .enumerate()
        .map(|(vr, v)| ScalarVariable {
            name: v.name,
            value_reference: vr as u32,
            description: v.description_text(),
            causality: causality_name(v.causality),
            variability: variability_name(v.variability),
            // `initial` is written only where it is not the default the standard implies,
            // plus always for outputs: some importers do not derive it.
            initial: v
                .initial()
                .filter(|_| v.causality != Causality::Input)
                .and_then(|i| match (v.causality, i) {
                    (Causality::Parameter, Initial::Exact) => None,
                    _ => Some(initial_name(i)),
                }),
            type_element: type_element(v, &model),
        })
        .collect();

    let outputs = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| Unknown {
            index: i + 1,
            dependencies: Some(dependency_list(v)),
        })
        .collect();

    // FMI 2.0 section 2.2.8: InitialUnknowns holds the outputs with initial approx or
    // calculated and all calculated parameters, each with its dependencies on the Knowns of
    // Initialization Mode (inputs and variables with initial="exact", i.e. our
    // parameters). A missing list would mean "depends on every Known", inputs included, and
    // masters that order initialization by it (OMSimulator) then see an algebraic loop
    // through every closed loop. What the FMI layer does at initialization fixes the lists:
    // `initialize` sees the parameters, and an output is brought up to date from the inputs
    // only through `update_outputs`, i.e. through its declared feedthrough (`depends_on`);
    // a plant, whose outputs have none, starts from its parameters alone. The conformance
    // suite of fmi-cs checks this on every model.
    let initial_unknowns = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            (v.causality == Causality::Output
                && matches!(v.initial(), Some(Initial::Approx | Initial::Calculated)))
                || v.causality == Causality::CalculatedParameter
        })
        .map(|(i, v)| Unknown {
            index: i + 1,
            dependencies: Some(initial_dependency_list(v)),
        })
        .collect();

    let ex = M::DEFAULT_EXPERIMENT;
    let md = FmiModelDescription {
        fmi_version: "2.0",
        model_name: M::MODEL_IDENTIFIER,
        guid: guid.to_string(),
        description: M::DESCRIPTION,
        generation_tool: GENERATOR,
        version: env!("CARGO_PKG_VERSION"),
        naming: "structured",
        event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: M::MODEL_IDENTIFIER,
            needs_execution_tool: false,
            variable_step: true,
            interpolate_inputs: false,
            max_output_derivative_order: 0,
            asynchronous: false,
            once_per_process: false,
            no_memory_functions: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        },
        unit_definitions: UnitDefinitions { units },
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
        model_structure: ModelStructure {
            outputs: Unknowns { unknowns: outputs },
            initial_unknowns: Unknowns {
                unknowns: initial_unknowns,
            },
        },
    };

    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    md.serialize(ser).expect("model description serializes");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}

/// The complete `modelDescription.xml` of a model, GUID included.
pub fn model_description_xml<M: Describe>() -> String {
    render::<M>(&crate::guid::<M>())
}
