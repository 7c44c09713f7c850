//! One FMU instance: the FMI 2.0 Co-Simulation state machine around a model.

use crate::logger::Logger;
use crate::state::{self, Snapshot};
use crate::types::*;
use crate::Model;
use model_description::{Access, Causality, Variability};
use std::ffi::CString;

/// FMI 2.0 CS states (section 4.2.4) that an instance of ours can be in. The asynchronous
/// states (stepInProgress, stepCanceled) are unreachable: `canRunAsynchronuously="false"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

/// Why a call failed. `kills` puts the instance into the Error state: the model itself failed
/// (bad parameters at initialization, a failed step), so its state can no longer be trusted.
/// A rejected argument (unknown value reference, NaN, an illegal call) leaves the instance
/// as it was: the call simply had no effect.
#[derive(Debug)]
pub struct Failure {
    pub status: fmi2Status,
    pub message: String,
    pub kills: bool,
}

pub type Outcome<T = ()> = Result<T, Failure>;

pub fn rejected(message: impl Into<String>) -> Failure {
    Failure {
        status: fmi2Error,
        message: message.into(),
        kills: false,
    }
}

fn model_failed(message: impl Into<String>) -> Failure {
    Failure {
        status: fmi2Error,
        message: message.into(),
        kills: true,
    }
}

pub fn discard(message: impl Into<String>) -> Failure {
    Failure {
        status: fmi2Discard,
        message: message.into(),
        kills: false,
    }
}

use State::*;

/// A function of the FMI API and the states in which the standard (and our stricter rule
/// for Error: only FreeInstance, Reset and SetFMUstate) allows it.
///
/// Inlined on purpose: every call of the API checks its state through [`crate::abi::guard`]
/// with its name as a literal, so once inlined the match on the name folds to a constant
/// and the check costs a comparison, not a string match per call.
#[inline(always)]
pub fn allowed_states(function: &str) -> &'static [State] {
    match function {
        "fmi2FreeInstance" | "fmi2Reset" => &[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
        ],
        "fmi2SetFMUstate" => &[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
        ],
        "fmi2SetDebugLogging"
        | "fmi2GetFMUstate"
        | "fmi2FreeFMUstate"
        | "fmi2SerializedFMUstateSize"
        | "fmi2SerializeFMUstate"
        | "fmi2DeSerializeFMUstate" => &[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
        ],
        "fmi2SetupExperiment" | "fmi2EnterInitializationMode" => &[Instantiated],
        "fmi2ExitInitializationMode" => &[InitializationMode],
        "fmi2Terminate" => &[StepComplete, StepFailed],
        "fmi2GetReal"
        | "fmi2GetInteger"
        | "fmi2GetBoolean"
        | "fmi2GetString"
        | "fmi2GetDirectionalDerivative" => {
            &[InitializationMode, StepComplete, StepFailed, Terminated]
        }
        "fmi2SetReal"
        | "fmi2SetInteger"
        | "fmi2SetBoolean"
        | "fmi2SetString"
        | "fmi2SetRealInputDerivatives" => &[Instantiated, InitializationMode, StepComplete],
        "fmi2GetRealOutputDerivatives" => &[StepComplete, StepFailed, Terminated],
        "fmi2DoStep" => &[StepComplete],
        "fmi2CancelStep" => &[],
        "fmi2GetStatus"
        | "fmi2GetRealStatus"
        | "fmi2GetIntegerStatus"
        | "fmi2GetBooleanStatus"
        | "fmi2GetStringStatus" => &[StepComplete, StepFailed, Terminated],
        _ => fmi3_allowed_states(function),
    }
}

/// The same for FMI 3.0 Co-Simulation without Event Mode: Step Mode is `StepComplete`
/// (FMI 3.0 section 4.2, `eventModeUsed = false`); the calls FMI 3.0 renamed map to the
/// states of their FMI 2.0 twins. Calls of interfaces we do not offer (Model Exchange,
/// Scheduled Execution, clocks, event mode, derivatives) are let through in every live
/// state so that their body can say they are not supported.
#[inline(always)]
fn fmi3_allowed_states(function: &str) -> &'static [State] {
    match function {
        "fmi3FreeInstance" | "fmi3Reset" | "fmi3SetFMUState" => allowed_states("fmi2SetFMUstate"),
        "fmi3SetDebugLogging"
        | "fmi3GetFMUState"
        | "fmi3FreeFMUState"
        | "fmi3SerializedFMUStateSize"
        | "fmi3SerializeFMUState"
        | "fmi3DeserializeFMUState"
        | "fmi3GetNumberOfVariableDependencies"
        | "fmi3GetVariableDependencies" => allowed_states("fmi2GetFMUstate"),
        "fmi3EnterInitializationMode" => &[Instantiated],
        "fmi3ExitInitializationMode" => &[InitializationMode],
        "fmi3Terminate" => allowed_states("fmi2Terminate"),
        "fmi3DoStep" => &[StepComplete],
        f if f.starts_with("fmi3Get") => allowed_states("fmi2GetReal"),
        f if f.starts_with("fmi3Set") => allowed_states("fmi2SetReal"),
        f if f.starts_with("fmi3") => allowed_states("fmi2GetFMUstate"),
        _ => &[],
    }
}

/// The type-erased face of an instance, so that one `fmi2Component` can hold any model.
pub trait Slave {
    fn logger(&self) -> &Logger;
    fn logger_mut(&mut self) -> &mut Logger;
    fn state(&self) -> State;
    fn set_state(&mut self, state: State);
    fn model_identifier(&self) -> &'static str;
    /// What the table says about a value reference (None if it names no row), so that an
    /// ABI can check types in its own terms before calling into the core.
    fn variable_info(&self, vr: fmi2ValueReference) -> Option<VariableInfo>;
    fn variable_count(&self) -> usize;
    /// The FMI 3.0 type of a row, without allocating (checked on every fmi3 get/set).
    fn fmi3_type(&self, vr: fmi2ValueReference) -> Option<model_description::Fmi3Type>;

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Outcome;
    fn enter_initialization_mode(&mut self) -> Outcome;
    fn exit_initialization_mode(&mut self) -> Outcome;
    fn terminate(&mut self) -> Outcome;
    fn reset(&mut self) -> Outcome;
    fn do_step(&mut self, t: f64, h: f64) -> Outcome;
    fn time(&self) -> f64;

    fn get_real(&mut self, vr: &[fmi2ValueReference], out: &mut [f64]) -> Outcome;
    fn get_integer(&mut self, vr: &[fmi2ValueReference], out: &mut [i32]) -> Outcome;
    fn get_boolean(&mut self, vr: &[fmi2ValueReference], out: &mut [fmi2Boolean]) -> Outcome;
    /// The returned pointers stay valid until the next call of any function on this instance
    /// that returns strings.
    fn get_string(&mut self, vr: &[fmi2ValueReference], out: &mut [fmi2String]) -> Outcome;

    fn set_real(&mut self, vr: &[fmi2ValueReference], values: &[f64]) -> Outcome;
    fn set_integer(&mut self, vr: &[fmi2ValueReference], values: &[i32]) -> Outcome;
    fn set_boolean(&mut self, vr: &[fmi2ValueReference], values: &[fmi2Boolean]) -> Outcome;
    fn set_string(&mut self, vr: &[fmi2ValueReference], values: &[&str]) -> Outcome;

    fn get_fmu_state(&mut self, target: *mut fmi2FMUstate) -> Outcome;
    fn set_fmu_state(&mut self, source: fmi2FMUstate) -> Outcome;
    fn free_fmu_state(&mut self, target: *mut fmi2FMUstate) -> Outcome;
    fn serialize_fmu_state(&mut self, source: fmi2FMUstate) -> Outcome<Vec<u8>>;
    fn deserialize_fmu_state(&mut self, bytes: &[u8], target: *mut fmi2FMUstate) -> Outcome;
}

/// One row of the table, seen without the model type.
pub struct VariableInfo {
    pub name: &'static str,
    pub var_type: model_description::VarType,
    pub fmi3_type: model_description::Fmi3Type,
    pub causality: Causality,
    /// Value references of the inputs this variable depends on directly (outputs only).
    pub depends_on: Vec<fmi2ValueReference>,
}

/// How a Real variable is read from the model.
type RealGetter<M> = fn(&M) -> f64;

/// [`Instance::output_offsets`] of an output read through its getter.
const COMPUTED: usize = usize::MAX;

/// The byte offset within `model` of the field `place` projects to, if it lies wholly
/// inside the struct and is aligned for an `f64` (a projection through a pointer, to the
/// heap, does not: that output is read through its getter). A type's fields lie at the
/// same offsets in every value of it, so one model gives the offsets of all.
fn field_offset<M>(model: &M, place: fn(&M) -> &f64) -> Option<usize> {
    let base = model as *const M as usize;
    let at = place(model) as *const f64 as usize;
    let offset = at.checked_sub(base)?;
    let inside = offset
        .checked_add(std::mem::size_of::<f64>())
        .is_some_and(|end| end <= std::mem::size_of::<M>());
    (inside && offset % std::mem::align_of::<f64>() == 0).then_some(offset)
}

/// The offsets of the Real outputs ([`Instance::output_offsets`]) for `model`.
fn output_offsets<M: Model>(model: &M) -> Box<[usize]> {
    real_output_rows::<M>()
        .map(|v| {
            v.place
                .and_then(|place| field_offset(model, place))
                .unwrap_or(COMPUTED)
        })
        .collect()
}

/// A Real input as `fmi2SetReal` needs it every communication step: its setter and the
/// range a value must lie in to be let in without a word. The range is closed and finite
/// (an absent bound is ±`f64::MAX`), so one pair of comparisons also refuses NaN and ±inf;
/// a row that is no Real input gets the empty range (+inf, −inf), which refuses every
/// value, so the fast path needs no separate "is this an input" test.
struct RealInput<M> {
    set: fn(&mut M, f64),
    lo: f64,
    hi: f64,
}

impl<M> RealInput<M> {
    fn of(v: &model_description::Var<M>) -> Self {
        match v.access {
            Access::Real(_, Some(set)) if v.causality == Causality::Input => RealInput {
                set,
                lo: v.min.unwrap_or(f64::NEG_INFINITY).max(-f64::MAX),
                hi: v.max.unwrap_or(f64::INFINITY).min(f64::MAX),
            },
            _ => RealInput {
                set: |_, _| {},
                lo: f64::INFINITY,
                hi: f64::NEG_INFINITY,
            },
        }
    }

    /// Whether the general path would let `x` in without a word: finite and in range
    /// (always false for a row that is no Real input). Non-short-circuit `&`: two
    /// comparisons and no branch.
    #[inline(always)]
    fn accepts(&self, x: f64) -> bool {
        (x >= self.lo) & (x <= self.hi)
    }
}

/// Cache-line aligned: the instance (and the model inside it) then lies the same way in
/// every process. At malloc's 16-byte alignment the same QuarterCar library measured 406
/// to 461 ns per exchange depending on nothing but the length of the path it was loaded
/// from (which shifts the heap); aligned, 413–423 across six paths.
#[repr(align(64))]
pub struct Instance<M: Model> {
    pub(crate) logger: Logger,
    pub(crate) guid: String,
    pub(crate) core: Core<M>,
    /// Backing store of the last `fmi2GetString` answer.
    strings: Vec<CString>,
    /// The getter of every Real output, gathered once: the guard after each step reads
    /// them without walking the whole variable table.
    real_outputs: Vec<RealGetter<M>>,
    /// Per Real output (the same order): the byte offset of its field in the model where
    /// its variable declares one ([`model_description::Var::place`]), read directly by
    /// the guard; [`COMPUTED`] for one read through its getter.
    output_offsets: Box<[usize]>,
    /// Some output has an offset.
    any_placed: bool,
    /// What those getters returned after the last step, in the same order, while
    /// `outputs_cached`: the guard reads every output anyway, and `fmi2GetReal` of the
    /// outputs (the other call of every communication step) then copies these instead of
    /// calling each getter a second time. A getter is a function of the model alone, so
    /// the copy is its value bit for bit until the model changes.
    output_values: Box<[f64]>,
    /// Per value reference: its index in `output_values`, or `usize::MAX` (not a Real
    /// output).
    output_slot: Box<[usize]>,
    /// `output_values` hold the present outputs: set by a step that passed its guard,
    /// cleared by everything that can change the model (a set, a refresh, a step, reset,
    /// a restored state).
    outputs_cached: bool,
    /// The getter of each value reference that is a Real variable (`fmi2GetReal` checks
    /// a reference and finds its getter with one lookup).
    real_getters: Vec<Option<RealGetter<M>>>,
    /// One entry per value reference for `fmi2SetReal`'s fast path ([`RealInput`]):
    /// setting inputs is the other call of every communication step, and an input can be
    /// set in every state in which `fmi2SetReal` is allowed, so the check is the range
    /// alone.
    real_inputs: Box<[RealInput<M>]>,
}

/// Everything that an FMU state snapshot captures.
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Core<M> {
    pub model: M,
    pub state: State,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// Parameters or inputs were set since the model last initialized itself.
    pub needs_initialization: bool,
    /// Inputs were set since outputs were last brought up to date.
    pub outputs_stale: bool,
}

impl<M: Model> Core<M> {
    fn new() -> Self {
        Core {
            model: M::fresh(),
            state: Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            needs_initialization: true,
            outputs_stale: false,
        }
    }
}

/// How far a `currentCommunicationPoint` may lie from the instance's time, and a step's end
/// from `stopTime`: a few units in the last place of the larger of the two times and the
/// step, never a fraction of the time itself.
///
/// Why a few ulps suffice for every master: the instance does not keep its own running
/// sum; after each step its time is the master's point plus the master's step,
/// `fl(t + h)`, so only the rounding of one step enters, never an accumulated drift. A
/// master that accumulates `t += h` (FMPy, OMSimulator) computes exactly that same sum:
/// 0 ulp apart, after 10^6 steps as after one. A master that keeps integer nanoseconds and
/// converts each point (libcosim), or computes `t0 + k·h`, differs from `fl(t + h)` by at
/// most the rounding of its conversion plus that of our sum, 1.5 ulp of t. Eight
/// `f64::EPSILON` of `max(|t|, h)` is 8 to 16 ulps (the factor of 2 is where in its binade
/// the value lies), five times the worst case; including h keeps the tolerance meaningful
/// at t = 0. A relative 1e-9, as used before, let a point 1 s off through at t = 1e9 s;
/// here that tolerance is 2e-6 s.
fn time_tolerance(t: f64, h: f64) -> f64 {
    // both finite here: a plain comparison, not `f64::max`'s NaN handling
    let (t, h) = (t.abs(), h.abs());
    8.0 * f64::EPSILON * if t > h { t } else { h }
}

#[cold]
#[inline(never)]
fn refuse_step_size(h: f64) -> Failure {
    rejected(format!(
        "fmi2DoStep: communicationStepSize must be finite and > 0, got {h}"
    ))
}

#[cold]
#[inline(never)]
fn refuse_point(t: f64, time: f64) -> Failure {
    rejected(format!(
        "fmi2DoStep: currentCommunicationPoint {t} does not match the instance's time {time} \
         (FMI 2.0 CS steps must be contiguous; roll back with fmi2SetFMUstate)"
    ))
}

/// How far past `stopTime` a last step may end. A master that accumulates its clock
/// (`t += h`, N steps) drifts from the exact sum by up to N/2 ulps of t, e.g. 5e5 ulps
/// (6e-8 s at 1000 s) for 10^6 steps, so the stop check allows that bound, N·ε·|stop|,
/// but never more than half a step: a step that ends half a step late was meant to.
fn stop_tolerance(start: f64, stop: f64, h: f64) -> f64 {
    let steps = ((stop - start) / h).max(1.0);
    (time_tolerance(stop, h) + steps * f64::EPSILON * stop.abs()).min(0.5 * h)
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, guid: String) -> Self {
        // (offsets within the model: the same wherever the instance is moved to)
        let core = Core::new();
        let output_offsets = output_offsets(&core.model);
        Instance {
            logger,
            guid,
            core,
            strings: Vec::new(),
            real_outputs: real_output_rows::<M>().map(real_getter).collect(),
            any_placed: output_offsets.iter().any(|&o| o != COMPUTED),
            output_offsets,
            output_values: vec![0.0; real_output_count::<M>()].into_boxed_slice(),
            output_slot: {
                let mut next = 0;
                M::VARIABLES
                    .iter()
                    .map(|v| {
                        if is_real_output(v) {
                            next += 1;
                            next - 1
                        } else {
                            usize::MAX
                        }
                    })
                    .collect()
            },
            outputs_cached: false,
            real_getters: M::VARIABLES
                .iter()
                .map(|v| match v.access {
                    Access::Real(get, _) => Some(get),
                    _ => None,
                })
                .collect(),
            real_inputs: M::VARIABLES.iter().map(RealInput::of).collect(),
        }
    }

    fn variable(
        &self,
        function: &str,
        vr: fmi2ValueReference,
        expected: model_description::VarType,
    ) -> Outcome<&'static model_description::Var<M>> {
        match M::VARIABLES.get(vr as usize) {
            Some(v) if v.var_type() == expected => Ok(v),
            Some(v) => Err(rejected(format!(
                "{function}: value reference {vr} is '{}', a {:?} variable, not {expected:?}",
                v.name,
                v.var_type()
            ))),
            None => Err(rejected(format!(
                "{function}: unknown value reference {vr} ({} has value references 0..{})",
                M::MODEL_IDENTIFIER,
                M::VARIABLES.len().saturating_sub(1)
            ))),
        }
    }

    /// Bring computed values up to date before they are read. Whatever was recomputed is
    /// checked for finiteness, so no value is ever handed out as NaN or inf.
    #[inline]
    fn refresh(&mut self) -> Outcome {
        // after a step (every `fmi2GetReal` of a co-simulation) nothing is stale
        if self.core.needs_initialization || self.core.outputs_stale {
            self.refresh_now()
        } else {
            Ok(())
        }
    }

    fn refresh_now(&mut self) -> Outcome {
        self.outputs_cached = false;
        let core = &mut self.core;
        if core.needs_initialization && matches!(core.state, InitializationMode | Instantiated) {
            core.model
                .initialize(core.start_time)
                .map_err(|e| model_failed(format!("initialization failed: {e}")))?;
            core.needs_initialization = false;
            core.outputs_stale = true;
        }
        if core.outputs_stale {
            core.model.update_outputs();
            core.outputs_stale = false;
            check_finite(&core.model, true).map_err(|e| {
                model_failed(format!(
                    "{e} (at t = {}, from the parameters and inputs as set)",
                    core.time
                ))
            })?;
        }
        Ok(())
    }

    /// Can the instance adopt this restored core? Everything a serialized state carries is
    /// checked as if it had been set through the API: the instance's own fields, every
    /// settable variable against its declared range, every Real variable for finiteness,
    /// and the model's own parameter checks ([`Model::check_restored`]).
    fn check_restored(&self, core: &Core<M>) -> Outcome {
        let bad = |why: String| rejected(format!("FMU state refused: {why}"));
        if core.state == Error {
            return Err(bad("it was taken in the Error state".into()));
        }
        if !core.time.is_finite() || !core.start_time.is_finite() {
            return Err(bad(format!(
                "time {} / start time {} not finite",
                core.time, core.start_time
            )));
        }
        if let Some(stop) = core.stop_time {
            if !stop.is_finite() || stop < core.start_time {
                return Err(bad(format!(
                    "stop time {stop} before start time {}",
                    core.start_time
                )));
            }
        }
        for v in M::VARIABLES {
            let value = match v.access {
                Access::Real(get, _) => get(&core.model),
                Access::Integer(get, _) => get(&core.model) as f64,
                _ => continue,
            };
            if v.access.var_type() == model_description::VarType::Real && !value.is_finite() {
                return Err(bad(format!("'{}' = {value} is not finite", v.name)));
            }
            if matches!(v.causality, Causality::Parameter | Causality::Input) {
                self.check_range("FMU state", v, value)
                    .map_err(|f| bad(f.message))?;
            }
        }
        // Parameters set during initialization mode but not yet used are checked when
        // initialization ends, exactly as without a state round trip.
        let pending =
            core.needs_initialization && matches!(core.state, Instantiated | InitializationMode);
        if !pending {
            core.model
                .check_restored(core.start_time)
                .map_err(|e| bad(format!("the model refuses it: {e}")))?;
            core.model.check_finite().map_err(bad)?;
        }
        Ok(())
    }

    /// May this variable be written now? FMI 2.0 section 4.2.4 and the variable's own
    /// causality and variability decide; no per-variable code is involved.
    fn check_settable(&self, function: &str, v: &model_description::Var<M>) -> Outcome {
        let state = self.core.state;
        match v.causality {
            Causality::Output | Causality::CalculatedParameter | Causality::Local => {
                return Err(rejected(format!(
                    "{function}: '{}' is computed by the FMU ({:?}) and cannot be set",
                    v.name, v.causality
                )))
            }
            Causality::Parameter
                if v.variability == Variability::Fixed && state == StepComplete =>
            {
                return Err(rejected(format!(
                    "{function}: '{}' is a fixed parameter and cannot be set after initialization \
                     (call fmi2Reset first)",
                    v.name
                )))
            }
            _ => {}
        }
        Ok(())
    }

    fn check_range(&self, function: &str, v: &model_description::Var<M>, x: f64) -> Outcome {
        if !x.is_finite() {
            return Err(rejected(format!(
                "{function}: value {x} for '{}' is not finite",
                v.name
            )));
        }
        if let Some(lo) = v.min.filter(|lo| x < *lo) {
            return Err(rejected(format!(
                "{function}: value {x} for '{}' is below its minimum {lo}",
                v.name
            )));
        }
        if let Some(hi) = v.max.filter(|hi| x > *hi) {
            return Err(rejected(format!(
                "{function}: value {x} for '{}' is above its maximum {hi}",
                v.name
            )));
        }
        Ok(())
    }

    fn note_set(&mut self, v: &model_description::Var<M>) {
        self.outputs_cached = false;
        if v.causality == Causality::Input {
            self.note_input_set();
            return;
        }
        match self.core.state {
            Instantiated | InitializationMode => self.core.needs_initialization = true,
            _ => {}
        }
        if v.variability == Variability::Tunable {
            self.core.outputs_stale = true;
        }
    }

    /// What setting any input changes: outputs must be recomputed before they are read, and
    /// before initialization is done the model must initialize itself again.
    fn note_input_set(&mut self) {
        self.outputs_cached = false;
        match self.core.state {
            Instantiated | InitializationMode => self.core.needs_initialization = true,
            _ => {}
        }
        self.core.outputs_stale = true;
    }

    /// Validate every value first, then write them all: a rejected call changes nothing.
    /// Two passes over the (cheap) row lookup instead of a list of rows, so that setting
    /// inputs every communication step allocates nothing.
    fn set_values<T: Copy>(
        &mut self,
        function: &str,
        ty: model_description::VarType,
        vr: &[fmi2ValueReference],
        values: &[T],
        check: impl Fn(&Self, &model_description::Var<M>, T) -> Outcome,
        write: impl Fn(&mut M, &model_description::Var<M>, T),
    ) -> Outcome {
        for (&r, &x) in vr.iter().zip(values) {
            let v = self.variable(function, r, ty)?;
            self.check_settable(function, v)?;
            check(self, v, x)?;
        }
        for (&r, &x) in vr.iter().zip(values) {
            let v = &M::VARIABLES[r as usize];
            write(&mut self.core.model, v, x);
            self.note_set(v);
        }
        Ok(())
    }

    /// `fmi2GetReal` beyond the copy of the outputs a step left (before the first step,
    /// after a set, references that are no Real output), out of line so that the copy
    /// keeps a small frame.
    #[inline(never)]
    fn get_real_general(&mut self, vr: &[fmi2ValueReference], out: &mut [f64]) -> Outcome {
        let getters = &self.real_getters;
        let mut real = true;
        for &r in vr {
            real &= matches!(getters.get(r as usize), Some(Some(_)));
        }
        if real {
            // The common call: every reference a Real. Same order as `get_values` (all
            // checked, then brought up to date, then read), one table lookup per value.
            self.refresh()?;
            for (&r, slot) in vr.iter().zip(out.iter_mut()) {
                if let Some(Some(get)) = self.real_getters.get(r as usize) {
                    *slot = get(&self.core.model);
                }
            }
            return Ok(());
        }
        // some reference is not a Real variable: the general path names it
        self.get_values(
            "fmi2GetReal",
            model_description::VarType::Real,
            vr,
            out,
            |m, v| real_getter(v)(m),
        )
    }

    /// `fmi2SetReal` beyond the fast path (a parameter, a refused value or reference),
    /// out of line so that the fast path keeps a small frame.
    #[cold]
    #[inline(never)]
    fn set_real_general(&mut self, vr: &[fmi2ValueReference], values: &[f64]) -> Outcome {
        self.set_values(
            "fmi2SetReal",
            model_description::VarType::Real,
            vr,
            values,
            |inst, v, x| inst.check_range("fmi2SetReal", v, x),
            |m, v, x| {
                if let Access::Real(_, Some(set)) = v.access {
                    set(m, x)
                }
            },
        )
    }

    fn get_values<T>(
        &mut self,
        function: &str,
        ty: model_description::VarType,
        vr: &[fmi2ValueReference],
        out: &mut [T],
        read: impl Fn(&M, &model_description::Var<M>) -> T,
    ) -> Outcome {
        for &r in vr {
            self.variable(function, r, ty)?;
        }
        self.refresh()?;
        for (&r, slot) in vr.iter().zip(out.iter_mut()) {
            *slot = read(&self.core.model, &M::VARIABLES[r as usize]);
        }
        Ok(())
    }
}

/// Every Real the model computes and its hidden state must be finite; the error names the
/// first that is not. Inputs and parameters need no look: the setters only let finite
/// values in. After initialization (`all`) calculated parameters and locals are checked
/// too; after a step only the outputs and the hidden state, since nothing else changes
/// there (and a calculated parameter's getter may compute, which would cost every step).
fn check_finite<M: Model>(model: &M, all: bool) -> Result<(), String> {
    for v in M::VARIABLES {
        let wanted = match v.causality {
            Causality::Output => true,
            Causality::Parameter | Causality::Input => false,
            _ => all,
        };
        if !wanted {
            continue;
        }
        if let Access::Real(get, _) = v.access {
            let x = get(model);
            if !x.is_finite() {
                return Err(format!(
                    "'{}' = {x} is not finite: the model cannot follow these parameters and \
                     inputs (the instance is unusable until fmi2Reset or fmi2SetFMUstate)",
                    v.name
                ));
            }
        }
    }
    model.check_finite()
}

/// Whether every value is finite, without a branch per value and in vector lanes: `x·0`
/// is 0 for a finite `x` and NaN for an infinite or NaN one, so the lanes' sums stay 0
/// exactly when all are finite (a product with 0 cannot overflow, and a sum of zeros is
/// 0). `is_finite` is an integer test per value that the baseline x86-64 (SSE2, no 64-bit
/// vector compare) does one value at a time: ~5 instructions a value, 100 of a
/// QuarterCar's 18 outputs at every step. Below 8 values (a damper's or controller's
/// outputs) the plain test per value, which measured 4–8 instructions fewer there. Public
/// for the models' own [`crate::Model::check_finite`] of their hidden state, which runs
/// beside it.
#[inline(always)]
pub fn all_finite(values: &[f64]) -> bool {
    if values.len() < 8 {
        return values.iter().fold(true, |ok, x| ok & x.is_finite());
    }
    let mut lanes = [0.0f64; 4];
    let chunks = values.chunks_exact(4);
    let rest = chunks.remainder();
    for chunk in chunks {
        for (lane, &x) in lanes.iter_mut().zip(chunk) {
            *lane += x * 0.0;
        }
    }
    for (lane, &x) in lanes.iter_mut().zip(rest) {
        *lane += x * 0.0;
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) == 0.0
}

/// Whether a row is a Real output: one of the values the step's guard reads.
fn is_real_output<M>(v: &model_description::Var<M>) -> bool {
    v.causality == Causality::Output && matches!(v.access, Access::Real(..))
}

/// The Real output rows in table order: the order of `Instance::real_outputs`,
/// `output_offsets` and `output_values`.
fn real_output_rows<M: Model>() -> impl Iterator<Item = &'static model_description::Var<M>> {
    M::VARIABLES.iter().filter(|v| is_real_output(v))
}

/// Real outputs in the table (the length of `Instance::real_outputs`).
fn real_output_count<M: Model>() -> usize {
    real_output_rows::<M>().count()
}

fn real_getter<M>(v: &model_description::Var<M>) -> fn(&M) -> f64 {
    match v.access {
        Access::Real(get, _) => get,
        _ => unreachable!("type checked by Instance::variable"),
    }
}

impl<M: Model> Slave for Instance<M> {
    fn logger(&self) -> &Logger {
        &self.logger
    }

    fn logger_mut(&mut self) -> &mut Logger {
        &mut self.logger
    }

    fn state(&self) -> State {
        self.core.state
    }

    fn set_state(&mut self, state: State) {
        self.core.state = state;
    }

    fn model_identifier(&self) -> &'static str {
        M::MODEL_IDENTIFIER
    }

    fn variable_info(&self, vr: fmi2ValueReference) -> Option<VariableInfo> {
        let v = M::VARIABLES.get(vr as usize)?;
        Some(VariableInfo {
            name: v.name,
            var_type: v.var_type(),
            fmi3_type: v.fmi3_type(),
            causality: v.causality,
            depends_on: v
                .depends_on
                .iter()
                .filter_map(|name| model_description::value_reference::<M>(name))
                .collect(),
        })
    }

    fn variable_count(&self) -> usize {
        M::VARIABLES.len()
    }

    fn fmi3_type(&self, vr: fmi2ValueReference) -> Option<model_description::Fmi3Type> {
        M::VARIABLES.get(vr as usize).map(|v| v.fmi3_type())
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Outcome {
        if !start.is_finite() {
            return Err(rejected(format!(
                "fmi2SetupExperiment: startTime {start} is not finite"
            )));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return Err(rejected(format!(
                    "fmi2SetupExperiment: stopTime {stop} must be finite and not before startTime {start}"
                )));
            }
        }
        self.core.start_time = start;
        self.core.time = start;
        self.core.stop_time = stop;
        self.core.needs_initialization = true;
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Outcome {
        self.core.state = InitializationMode;
        self.core.needs_initialization = true;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Outcome {
        self.refresh()?;
        self.core.state = StepComplete;
        self.logger.event(&format!(
            "{} initialized at t = {}",
            M::MODEL_IDENTIFIER,
            self.core.time
        ));
        Ok(())
    }

    fn terminate(&mut self) -> Outcome {
        self.core.state = Terminated;
        Ok(())
    }

    fn reset(&mut self) -> Outcome {
        self.outputs_cached = false;
        self.core = Core::new();
        self.strings.clear();
        self.logger
            .event("reset: all parameters and start values restored");
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Outcome {
        // Plain comparisons, each false for NaN: `is_finite` beside `<=` compiled to some
        // thirty integer instructions per check, every step.
        if !(h > 0.0 && h <= f64::MAX) {
            return Err(refuse_step_size(h));
        }
        let time = self.core.time;
        if !(t.abs() <= f64::MAX && (t - time).abs() <= time_tolerance(time, h)) {
            return Err(refuse_point(t, time));
        }
        if let Some(stop) = self.core.stop_time {
            if t + h > stop + stop_tolerance(self.core.start_time, stop, h) {
                return Err(rejected(format!(
                    "fmi2DoStep: step from {t} by {h} goes past stopTime {stop}"
                )));
            }
        }
        self.core
            .model
            .check_step(h)
            .map_err(|e| rejected(format!("fmi2DoStep: {e}")))?;
        self.outputs_cached = false;
        self.core
            .model
            .do_step(t, h)
            .map_err(|e| model_failed(format!("fmi2DoStep at t = {t}: {e}")))?;
        self.core.time = t + h;
        self.core.outputs_stale = false;
        // The guard of every step: all Real outputs and the hidden state finite, without a
        // branch per value; only a failure walks the table to name the first offender.
        // The values are kept for `fmi2GetReal` (`output_values`). Two passes: the getter
        // calls alone (a call clobbers every register the test would keep), then the test
        // over the stored values without a call in the loop.
        let model = &self.core.model;
        if self.any_placed {
            let base = (model as *const M).cast::<u8>();
            let reads = self.real_outputs.iter().zip(self.output_offsets.iter());
            for ((get, &offset), value) in reads.zip(self.output_values.iter_mut()) {
                *value = if offset != COMPUTED {
                    // SAFETY: `offset` is that of an aligned f64 field inside `M`
                    // (`field_offset`), the one the output's variable declares as its
                    // place, in this live, borrowed model.
                    unsafe { base.add(offset).cast::<f64>().read() }
                } else {
                    get(model)
                };
            }
        } else {
            // (a model without places: the plain loop, a few instructions less a value)
            for (get, value) in self.real_outputs.iter().zip(self.output_values.iter_mut()) {
                *value = get(model);
            }
        }
        let outputs_finite = all_finite(&self.output_values);
        if outputs_finite && model.check_finite().is_ok() {
            self.outputs_cached = true;
            return Ok(());
        }
        check_finite(model, false)
            .map_err(|e| model_failed(format!("fmi2DoStep from t = {t} by h = {h}: {e}")))
    }

    fn time(&self) -> f64 {
        self.core.time
    }

    fn get_real(&mut self, vr: &[fmi2ValueReference], out: &mut [f64]) -> Outcome {
        if self.outputs_cached {
            // After a step, nothing set since: Real outputs are the values the step's
            // guard read (nothing is stale, so no refresh is skipped). One pass that
            // copies as it checks; a reference that is no Real output leaves for the
            // general path, which writes every value again (or refuses the call, and
            // then what `out` holds is undefined for FMI).
            let (slots, values) = (&self.output_slot, &self.output_values);
            for (&r, slot) in vr.iter().zip(out.iter_mut()) {
                match slots.get(r as usize).and_then(|&i| values.get(i)) {
                    Some(&x) => *slot = x,
                    None => return self.get_real_general(vr, out),
                }
            }
            return Ok(());
        }
        self.get_real_general(vr, out)
    }

    fn get_integer(&mut self, vr: &[fmi2ValueReference], out: &mut [i32]) -> Outcome {
        self.get_values(
            "fmi2GetInteger",
            model_description::VarType::Integer,
            vr,
            out,
            |m, v| match v.access {
                Access::Integer(get, _) => get(m),
                _ => unreachable!(),
            },
        )
    }

    fn get_boolean(&mut self, vr: &[fmi2ValueReference], out: &mut [fmi2Boolean]) -> Outcome {
        self.get_values(
            "fmi2GetBoolean",
            model_description::VarType::Boolean,
            vr,
            out,
            |m, v| match v.access {
                Access::Boolean(get, _) => get(m) as fmi2Boolean,
                _ => unreachable!(),
            },
        )
    }

    fn get_string(&mut self, vr: &[fmi2ValueReference], out: &mut [fmi2String]) -> Outcome {
        let mut getters = Vec::with_capacity(vr.len());
        for &r in vr {
            match self
                .variable("fmi2GetString", r, model_description::VarType::String)?
                .access
            {
                Access::String(get, _) => getters.push(get),
                _ => unreachable!("type checked by Instance::variable"),
            }
        }
        self.refresh()?;
        self.strings = getters
            .into_iter()
            .map(|get| crate::logger::to_c_string(get(&self.core.model)))
            .collect();
        for (slot, s) in out.iter_mut().zip(&self.strings) {
            *slot = s.as_ptr();
        }
        Ok(())
    }

    fn set_real(&mut self, vr: &[fmi2ValueReference], values: &[f64]) -> Outcome {
        // The common call: inputs only, every value finite and in range, checked in one
        // pass without a branch per value. It then changes what the general path below
        // would (same setters, same order, same flags), without the per-row checks that
        // only a parameter or a rejected value needs.
        let n = vr.len().min(values.len());
        let (vr, values) = (&vr[..n], &values[..n]);
        let table = &self.real_inputs;
        let mut accepted = true;
        for (&r, &x) in vr.iter().zip(values) {
            match table.get(r as usize) {
                Some(input) => accepted &= input.accepts(x),
                None => {
                    accepted = false;
                    break;
                }
            }
        }
        if accepted {
            for (&r, &x) in vr.iter().zip(values) {
                // SAFETY: every reference was just found in the table.
                let input = unsafe { table.get_unchecked(r as usize) };
                (input.set)(&mut self.core.model, x);
            }
            if n > 0 {
                self.note_input_set();
            }
            return Ok(());
        }
        self.set_real_general(vr, values)
    }

    fn set_integer(&mut self, vr: &[fmi2ValueReference], values: &[i32]) -> Outcome {
        self.set_values(
            "fmi2SetInteger",
            model_description::VarType::Integer,
            vr,
            values,
            |inst, v, x| {
                // A selector's value must name one of its items; the message lists them all,
                // which a bare "above its maximum" would not.
                if let Some(sel) = v.selector {
                    if sel.item(x).is_none() {
                        return Err(rejected(format!(
                            "fmi2SetInteger: value {x} for '{}' is not one of its items: {}",
                            v.name,
                            sel.listing()
                        )));
                    }
                }
                inst.check_range("fmi2SetInteger", v, x as f64)
            },
            |m, v, x| {
                if let Access::Integer(_, Some(set)) = v.access {
                    set(m, x)
                }
            },
        )
    }

    fn set_boolean(&mut self, vr: &[fmi2ValueReference], values: &[fmi2Boolean]) -> Outcome {
        self.set_values(
            "fmi2SetBoolean",
            model_description::VarType::Boolean,
            vr,
            values,
            |_, _, _| Ok(()),
            |m, v, x| {
                if let Access::Boolean(_, Some(set)) = v.access {
                    set(m, x != fmi2False)
                }
            },
        )
    }

    fn set_string(&mut self, vr: &[fmi2ValueReference], values: &[&str]) -> Outcome {
        self.set_values(
            "fmi2SetString",
            model_description::VarType::String,
            vr,
            values,
            |_, _, _| Ok(()),
            |m, v, x| {
                if let Access::String(_, Some(set)) = v.access {
                    set(m, x)
                }
            },
        )
    }

    fn get_fmu_state(&mut self, target: *mut fmi2FMUstate) -> Outcome {
        state::store(target, &self.core)
    }

    fn set_fmu_state(&mut self, source: fmi2FMUstate) -> Outcome {
        let snapshot: &Snapshot<M> = state::borrow(source)?;
        self.check_restored(&snapshot.core)?;
        self.outputs_cached = false;
        self.core = snapshot.core.clone();
        Ok(())
    }

    fn free_fmu_state(&mut self, target: *mut fmi2FMUstate) -> Outcome {
        state::free::<M>(target)
    }

    fn serialize_fmu_state(&mut self, source: fmi2FMUstate) -> Outcome<Vec<u8>> {
        let snapshot: &Snapshot<M> = state::borrow(source)?;
        state::serialize(&self.guid, &snapshot.core)
    }

    fn deserialize_fmu_state(&mut self, bytes: &[u8], target: *mut fmi2FMUstate) -> Outcome {
        let core: Core<M> = state::deserialize(&self.guid, bytes)?;
        self.check_restored(&core)?;
        state::store(target, &core)
    }
}

#[cfg(test)]
mod tests {
    use super::all_finite;

    /// The guard's test finds one non-finite value in any position of any length (the
    /// lanes and the remainder), and passes every finite one, signed zeros, subnormals
    /// and the largest included.
    #[test]
    fn all_finite_finds_any_non_finite_value() {
        let finite = [
            0.0,
            -0.0,
            1.0,
            -3.5e300,
            f64::MAX,
            -f64::MAX,
            5e-324,
            f64::MIN_POSITIVE,
        ];
        for len in 0..=21 {
            let values: Vec<f64> = (0..len).map(|i| finite[i % finite.len()]).collect();
            assert!(all_finite(&values), "{values:?}");
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -f64::NAN] {
                for at in 0..len {
                    let mut v = values.clone();
                    v[at] = bad;
                    assert!(!all_finite(&v), "{v:?}");
                }
            }
        }
    }
}
