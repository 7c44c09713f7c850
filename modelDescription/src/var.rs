//! The variable table: the one place a model declares its interface.
//!
//! A row holds everything FMI needs to know about a variable and, through plain function
//! pointers, how to read and write it on the model struct. The value reference of a
//! variable is its row index, so nothing has to keep two lists in step.
//!
//! Rust infers the model type of a row from the table's type, but not through a chained
//! builder call (`.min(..)`, `.depends_on(..)`): there, name the model once, with a module
//! alias (`type V = Var<MyModel>;` then `V::parameter(..).min(0.0)`) or a typed closure
//! argument (`|m: &MyModel| m.c`).

/// FMI 2.0 causality (the subset a Co-Simulation slave of ours uses).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI 2.0 `initial` attribute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// The FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

/// The FMI 3.0 type element of a variable, and so which `fmi3Get*/fmi3Set*` reach it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi3Type {
    Float64,
    Int32,
    Boolean,
    String,
    /// Read and written with `fmi3GetInt64` / `fmi3SetInt64` (FMI 3.0 section 2.4.7.6).
    Enumeration,
}

impl Fmi3Type {
    pub const fn name(self) -> &'static str {
        match self {
            Fmi3Type::Float64 => "Float64",
            Fmi3Type::Int32 => "Int32",
            Fmi3Type::Boolean => "Boolean",
            Fmi3Type::String => "String",
            Fmi3Type::Enumeration => "Enumeration",
        }
    }
}

/// One named choice of a [`Selector`]. Its value is its position in the list plus one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Item {
    /// A plain identifier (what a user types, what an SSP or script names).
    pub name: &'static str,
    /// What the choice is, in a few words (may be empty).
    pub description: &'static str,
}

/// A parameter that picks one of a few named choices (a road profile, a road class).
///
/// FMI 2.0 made this an `Enumeration`, but libcosim 0.11 drops every FMI 2.0 Enumeration
/// variable ("Enumeration variable type not supported ... will be ignored") and, with it,
/// any SSP binding of one ("No such variable"), measured with libcosimpy 0.0.6; and an
/// `ssc:Enumeration` connector aborts it. Strings are dropped by OMSimulator's SSP import.
/// An Integer is applied by all of them (FMPy, libcosim, OMSimulator take `ssv:Integer`),
/// so the FMI 2.0 description declares an Integer with `min = 1`, `max = number of
/// items`, and lists the items in the variable's description (`Items: 1 = flat; 2 = ...`,
/// see [`Var::description_text`]) and in the documentation. The values are those an FMI
/// Enumeration of the same items has (1, 2, ...), so an FMI 3.0 description can declare an
/// `EnumerationType` named `type_name` from the same list with the same values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Selector {
    /// Type name for an enumeration type declaration (e.g. FMI 3.0 `EnumerationType`).
    pub type_name: &'static str,
    pub items: &'static [Item],
}

impl Selector {
    /// The value of the item at `index` (0-based): `index + 1`.
    pub const fn value_at(index: usize) -> i32 {
        index as i32 + 1
    }

    /// The item a value selects, if any.
    pub fn item(&self, value: i32) -> Option<&'static Item> {
        usize::try_from(value)
            .ok()
            .and_then(|v| v.checked_sub(1))
            .and_then(|i| self.items.get(i))
    }

    /// The value of the item called `name`.
    pub fn value_of(&self, name: &str) -> Option<i32> {
        self.items
            .iter()
            .position(|it| it.name == name)
            .map(Self::value_at)
    }

    /// `1 = flat; 2 = iso8608 (ISO 8608 class, ...); ...`: the items as a user reads them.
    pub fn listing(&self) -> String {
        self.items
            .iter()
            .enumerate()
            .map(|(i, it)| {
                if it.description.is_empty() {
                    format!("{} = {}", Self::value_at(i), it.name)
                } else {
                    format!("{} = {} ({})", Self::value_at(i), it.name, it.description)
                }
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// How a variable is read from and written to the model struct.
///
/// Plain `fn` pointers (not closures) so that a table can be a `const` and cost nothing at
/// run time; a `None` setter means the variable is computed by the model.
pub enum Access<M> {
    Real(fn(&M) -> f64, Option<fn(&mut M, f64)>),
    Integer(fn(&M) -> i32, Option<fn(&mut M, i32)>),
    Boolean(fn(&M) -> bool, Option<fn(&mut M, bool)>),
    String(fn(&M) -> &str, Option<fn(&mut M, &str)>),
}

impl<M> Access<M> {
    pub const fn var_type(&self) -> VarType {
        match self {
            Access::Real(..) => VarType::Real,
            Access::Integer(..) => VarType::Integer,
            Access::Boolean(..) => VarType::Boolean,
            Access::String(..) => VarType::String,
        }
    }

    const fn is_settable(&self) -> bool {
        match self {
            Access::Real(_, s) => s.is_some(),
            Access::Integer(_, s) => s.is_some(),
            Access::Boolean(_, s) => s.is_some(),
            Access::String(_, s) => s.is_some(),
        }
    }
}

/// One row of a model's variable table.
pub struct Var<M> {
    pub name: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// Unit symbol as declared in `UnitDefinitions` (empty for dimensionless or non-Real).
    pub unit: &'static str,
    pub description: &'static str,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// For outputs: the inputs that act on it within the same communication point (direct
    /// feedthrough). Empty means the output is a function of the slave's state only.
    pub depends_on: &'static [&'static str],
    /// For an Integer parameter that picks one of a few named choices: the choices.
    pub selector: Option<&'static Selector>,
    pub access: Access<M>,
    /// For a Real variable whose value is a field of the model struct: that field, as a
    /// projection (`|m| &m.a.b[2].c`, a plain path of fields and constant indices, no
    /// branch, no enum, nothing behind a pointer), which the FMI layer turns into an
    /// offset once per instance and then reads without calling the getter. The guard of
    /// every step reads every output: a getter call each was 40 of a QuarterCar's ~440 ns
    /// per exchange, 110 of a HalfTruck's ~1 000 (measured by leaving the calls out).
    /// `None`: read through the getter (a computed value).
    pub place: Option<fn(&M) -> &f64>,
}

impl<M> Var<M> {
    const fn new(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        unit: &'static str,
        description: &'static str,
        access: Access<M>,
    ) -> Self {
        Var {
            name,
            causality,
            variability,
            unit,
            description,
            min: None,
            max: None,
            depends_on: &[],
            selector: None,
            access,
            place: None,
        }
    }

    /// A Real parameter, fixed after initialization.
    pub const fn parameter(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64),
    ) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            unit,
            description,
            Access::Real(get, Some(set)),
        )
    }

    /// An Integer parameter, fixed after initialization.
    pub const fn integer_parameter(
        name: &'static str,
        description: &'static str,
        get: fn(&M) -> i32,
        set: fn(&mut M, i32),
    ) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            "",
            description,
            Access::Integer(get, Some(set)),
        )
    }

    /// A Boolean parameter, fixed after initialization.
    pub const fn boolean_parameter(
        name: &'static str,
        description: &'static str,
        get: fn(&M) -> bool,
        set: fn(&mut M, bool),
    ) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            "",
            description,
            Access::Boolean(get, Some(set)),
        )
    }

    /// A parameter that selects one item of `selector` (an Integer 1..=n, see [`Selector`]
    /// for why not an FMI Enumeration or a String), fixed after initialization.
    pub const fn selector_parameter(
        name: &'static str,
        selector: &'static Selector,
        description: &'static str,
        get: fn(&M) -> i32,
        set: fn(&mut M, i32),
    ) -> Self {
        let mut v = Self::integer_parameter(name, description, get, set);
        v.selector = Some(selector);
        v.min(1.0).max(selector.items.len() as f64)
    }

    /// A String parameter, fixed after initialization.
    pub const fn string_parameter(
        name: &'static str,
        description: &'static str,
        get: fn(&M) -> &str,
        set: fn(&mut M, &str),
    ) -> Self {
        Self::new(
            name,
            Causality::Parameter,
            Variability::Fixed,
            "",
            description,
            Access::String(get, Some(set)),
        )
    }

    /// A Real parameter the model derives from other parameters at initialization.
    pub const fn calculated_parameter(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        get: fn(&M) -> f64,
    ) -> Self {
        Self::new(
            name,
            Causality::CalculatedParameter,
            Variability::Fixed,
            unit,
            description,
            Access::Real(get, None),
        )
    }

    /// A continuous Real input.
    pub const fn input(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        get: fn(&M) -> f64,
        set: fn(&mut M, f64),
    ) -> Self {
        Self::new(
            name,
            Causality::Input,
            Variability::Continuous,
            unit,
            description,
            Access::Real(get, Some(set)),
        )
    }

    /// A continuous Real output.
    pub const fn output(
        name: &'static str,
        unit: &'static str,
        description: &'static str,
        get: fn(&M) -> f64,
    ) -> Self {
        Self::new(
            name,
            Causality::Output,
            Variability::Continuous,
            unit,
            description,
            Access::Real(get, None),
        )
    }

    /// A discrete Integer output (counters).
    pub const fn integer_output(
        name: &'static str,
        description: &'static str,
        get: fn(&M) -> i32,
    ) -> Self {
        Self::new(
            name,
            Causality::Output,
            Variability::Discrete,
            "",
            description,
            Access::Integer(get, None),
        )
    }

    /// A discrete Boolean output (flags).
    pub const fn boolean_output(
        name: &'static str,
        description: &'static str,
        get: fn(&M) -> bool,
    ) -> Self {
        Self::new(
            name,
            Causality::Output,
            Variability::Discrete,
            "",
            description,
            Access::Boolean(get, None),
        )
    }

    /// Parameter that may be changed between communication steps.
    pub const fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    /// A Real output or input that changes only at communication points.
    pub const fn discrete(mut self) -> Self {
        self.variability = Variability::Discrete;
        self
    }

    /// Where the value lives in the model ([`Var::place`]); the getter must read exactly
    /// that field.
    pub const fn at(mut self, place: fn(&M) -> &f64) -> Self {
        self.place = Some(place);
        self
    }

    pub const fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }

    pub const fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }

    pub const fn range(self, min: f64, max: f64) -> Self {
        self.min(min).max(max)
    }

    /// Declare direct feedthrough from these inputs to this output.
    pub const fn depends_on(mut self, inputs: &'static [&'static str]) -> Self {
        self.depends_on = inputs;
        self
    }

    pub const fn var_type(&self) -> VarType {
        self.access.var_type()
    }

    /// The FMI 3.0 type of the same row: one table, two standards.
    /// A selector is an FMI 3.0 Enumeration of its items (same values 1..n): FMI 2.0 keeps it
    /// an Integer for libcosim's sake (see [`Selector`]), FMI 3.0 importers all read
    /// Enumerations.
    pub const fn fmi3_type(&self) -> Fmi3Type {
        if self.selector.is_some() {
            return Fmi3Type::Enumeration;
        }
        match self.var_type() {
            VarType::Real => Fmi3Type::Float64,
            VarType::Integer => Fmi3Type::Int32,
            VarType::Boolean => Fmi3Type::Boolean,
            VarType::String => Fmi3Type::String,
        }
    }

    /// The description an importer shows: the row's description, and for a selector its
    /// items, as `<description> Items: 1 = flat; 2 = iso8608 (...); ...` (tools without
    /// enumerations show nothing else of them; scripts may parse this fixed form).
    pub fn description_text(&self) -> std::borrow::Cow<'static, str> {
        match self.selector {
            None => self.description.into(),
            Some(sel) if self.description.is_empty() => format!("Items: {}", sel.listing()).into(),
            Some(sel) => format!("{} Items: {}", self.description, sel.listing()).into(),
        }
    }

    /// The `initial` attribute that FMI 2.0 implies for this causality and variability.
    pub const fn initial(&self) -> Option<Initial> {
        match (self.causality, self.variability) {
            (Causality::Input, _) => None,
            (Causality::Parameter, _) => Some(Initial::Exact),
            (_, Variability::Constant) => Some(Initial::Exact),
            (Causality::CalculatedParameter, _) | (Causality::Output, _) => {
                Some(Initial::Calculated)
            }
            (Causality::Local, _) => {
                if self.access.is_settable() {
                    Some(Initial::Exact)
                } else {
                    Some(Initial::Calculated)
                }
            }
        }
    }

    /// Whether the XML carries a `start` value (and the importer may rely on it).
    pub const fn has_start(&self) -> bool {
        matches!(
            self.initial(),
            None | Some(Initial::Exact) | Some(Initial::Approx)
        )
    }
}

/// Whether (causality, variability, initial) is one of the combinations FMI 2.0 allows
/// (tables in section 2.2.7 of the standard).
pub fn is_legal_combination(
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
) -> bool {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    let pair_ok = match variability {
        V::Constant => matches!(causality, C::Output | C::Local),
        V::Fixed | V::Tunable => {
            matches!(causality, C::Parameter | C::CalculatedParameter | C::Local)
        }
        V::Discrete | V::Continuous => matches!(causality, C::Input | C::Output | C::Local),
    };
    if !pair_ok {
        return false;
    }
    match (causality, variability) {
        (C::Input, _) => initial.is_none(),
        (C::Parameter, _) => initial == Some(I::Exact),
        (_, V::Constant) => initial == Some(I::Exact),
        (C::CalculatedParameter, _) => matches!(initial, Some(I::Approx | I::Calculated)),
        (C::Output, _) => initial.is_some(),
        (C::Local, V::Fixed | V::Tunable) => matches!(initial, Some(I::Approx | I::Calculated)),
        (C::Local, _) => initial.is_some(),
    }
}
