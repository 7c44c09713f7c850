//! A model's variable table with the model type taken out: what the conformance suites read.
//!
//! The suites are plain functions of a [`Table`], not generic over the model type, so they
//! are compiled once, in this crate, for every test executable and platform. Generic over
//! the model, they were compiled again for every model in every test executable, at the
//! optimization level of a release build: the conformance test of the FMU crate with the
//! most models cost more than its library, and each foreign platform's test build
//! (scripts/test-foreign.sh) paid it all again. Only [`Table::of`] and the state forging
//! that needs the model's own type stay generic, a few lines per model.

use crate::Value;
use fmi_cs::Model;
use model_description::{Access, Causality, Fmi3Type, Selector, VarType, Variability};

/// One row of a model's table: everything of [`model_description::Var`] the suites use,
/// and the default model's value where they need it.
#[derive(Debug, Clone)]
pub struct Row {
    pub name: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub depends_on: &'static [&'static str],
    pub selector: Option<&'static Selector>,
    pub var_type: VarType,
    pub fmi3_type: Fmi3Type,
    /// The value of a `M::default()` model: what an instance holds before anything is set.
    pub default: Value,
}

/// States no instance of ours wrote, each with a valid checksum: see [`Table::forge_states`].
pub struct ForgedStates {
    /// The state with its time set to NaN.
    pub nan_time: Vec<u8>,
    /// The state with its first Real parameter that has a maximum set above it, and the
    /// parameter's name; `None` when the model has no such parameter.
    pub parameter_out_of_range: Option<(&'static str, Vec<u8>)>,
}

/// A model as the suites see it (see the module documentation for why not the model type).
pub struct Table {
    /// `modelIdentifier`.
    pub identifier: &'static str,
    /// The FMI 2.0 GUID and the FMI 3.0 instantiation token the descriptions carry.
    pub guid: String,
    pub token: String,
    /// The value reference of FMI 3.0's independent variable `time`.
    pub time_vr: u32,
    /// Rows in value-reference order (a variable's value reference is its row index).
    pub vars: Vec<Row>,
    /// What [`model_description::table_problems`] finds wrong with the table.
    pub problems: Vec<String>,
    forge: fn(&str, &[u8]) -> ForgedStates,
}

impl Table {
    pub fn of<M: Model>() -> Table {
        let model = M::default();
        let vars = M::VARIABLES
            .iter()
            .map(|v| Row {
                name: v.name,
                causality: v.causality,
                variability: v.variability,
                unit: v.unit,
                min: v.min,
                max: v.max,
                depends_on: v.depends_on,
                selector: v.selector,
                var_type: v.var_type(),
                fmi3_type: v.fmi3_type(),
                default: match &v.access {
                    Access::Real(get, _) => Value::Real(get(&model)),
                    Access::Integer(get, _) => Value::Integer(get(&model)),
                    Access::Boolean(get, _) => Value::Boolean(get(&model)),
                    // The suites set Strings from `&'static str`; a default is never set back.
                    Access::String(..) => Value::String(""),
                },
            })
            .collect();
        Table {
            identifier: M::MODEL_IDENTIFIER,
            guid: model_description::guid::<M>(),
            token: model_description::instantiation_token::<M>(),
            time_vr: model_description::time_value_reference::<M>(),
            vars,
            problems: model_description::table_problems::<M>(),
            forge: forge_states::<M>,
        }
    }

    /// The value reference of the variable called `name`; panics if there is none.
    pub fn vr(&self, name: &str) -> u32 {
        self.vars
            .iter()
            .position(|v| v.name == name)
            .unwrap_or_else(|| panic!("{}: no variable '{name}'", self.identifier)) as u32
    }

    fn real_with(&self, causality: Causality) -> Vec<u32> {
        self.vars
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == causality && v.var_type == VarType::Real)
            .map(|(i, _)| i as u32)
            .collect()
    }

    /// Value references of the Real outputs.
    pub fn real_outputs(&self) -> Vec<u32> {
        self.real_with(Causality::Output)
    }

    /// Value references of the Real inputs.
    pub fn real_inputs(&self) -> Vec<u32> {
        self.real_with(Causality::Input)
    }

    /// Serialized states made from `bytes` (a state our library serialized), as someone
    /// crafting a state file would make them: the checksum is valid, the content is not.
    pub fn forge_states(&self, bytes: &[u8]) -> ForgedStates {
        (self.forge)(&self.guid, bytes)
    }
}

fn forge_states<M: Model>(guid: &str, bytes: &[u8]) -> ForgedStates {
    use fmi_cs::state_codec::{deserialize, serialize, Core};
    let core: Core<M> = deserialize(guid, bytes).expect("our own state decodes");
    let mut crafted = core.clone();
    crafted.time = f64::NAN;
    let nan_time = serialize(guid, &crafted).expect("serializes");
    let parameter_out_of_range =
        M::VARIABLES
            .iter()
            .find_map(|v| match (v.causality, &v.access, v.max) {
                (Causality::Parameter, Access::Real(_, Some(set)), Some(hi)) => {
                    let mut crafted = core.clone();
                    set(&mut crafted.model, hi.abs() * 2.0 + 1.0);
                    Some((v.name, serialize(guid, &crafted).expect("serializes")))
                }
                _ => None,
            });
    ForgedStates {
        nan_time,
        parameter_out_of_range,
    }
}
