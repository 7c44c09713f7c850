//! The generic FMI Co-Simulation layer (FMI 2.0 and FMI 3.0), written once for every FMU of
//! the set.
//!
//! A model crate implements [`Model`] (physics) and [`Describe`] (its variable table), then
//! writes `fmi_cs::export_fmus!(MyModel);`. This crate supplies both C ABIs over one core:
//! the FMI state machine, logging through the importer's callback, range and NaN checks, FMU
//! state save/restore/serialization, and panic containment ([`abi`], `instance`, `state`),
//! with [`fmi2`] and [`fmi3`] as thin wrappers that translate each standard's calling
//! conventions. Several models may share one library: `fmi2Instantiate` picks the model by
//! GUID, `fmi3InstantiateCoSimulation` by instantiation token, so each `.fmu` built from the
//! library carries the same binary under its own model identifier.
//!
//! Conventions the layer enforces for every model:
//! - value reference = row index in `VARIABLES`; start values = `Default` of the model;
//! - a rejected argument (unknown value reference, wrong type, NaN, out of `[min, max]`,
//!   setting an output or a fixed parameter after initialization, a bad step) returns
//!   `fmi2Error`, logs why and changes nothing;
//! - a failure of the model itself (parameters refused by `initialize`, a failed
//!   `do_step`, a panic) returns `fmi2Error` and leaves the instance in the Error state, in
//!   which only `fmi2FreeInstance`, `fmi2Reset` and `fmi2SetFMUstate` are accepted.

pub mod abi;
// the parser the build script runs on FMI_CS_EMBEDDED_TOKENS (tested here)
#[cfg(test)]
mod embedded_tokens;
pub mod fmi2;
pub mod fmi3;
mod instance;
pub mod logger;
pub mod resource;
mod state;
pub mod types;

pub use instance::{all_finite, State};

/// The FMU-state encoding, for the conformance suite (crate `fmi-cs-testing`), which forges
/// states with valid checksums to check that restored states are validated like parameters.
/// Not part of the FMI interface.
#[doc(hidden)]
pub mod state_codec {
    pub use crate::instance::Core;
    pub use crate::state::{deserialize, serialize};
}
pub use model_description::{self, Describe, Experiment, Item, Selector, Var};

/// The physics side of an FMU. Inputs and parameters arrive through the setters of the
/// variable table; the layer guarantees they are finite and within their declared range.
pub trait Model: Describe + Clone + serde::Serialize + serde::de::DeserializeOwned {
    /// The model of a new (or reset) instance, with its default parameters. The layer
    /// calls [`Model::initialize`] before any value of it is read (every getter is refused
    /// in the Instantiated state; only setters and FMU-state calls reach it), so a model
    /// whose initialized default is costly to build (a plant: its mechanism, static
    /// equilibrium and eigenvalue analysis) may return its parameters alone and leave the
    /// building to initialization, which does it anyway from the parameters as set.
    fn fresh() -> Self {
        Self::default()
    }

    /// Check the parameters (cross-checks the declared ranges cannot express) and put the
    /// model into its initial state at `start_time`, outputs included. Called when
    /// initialization mode ends, and whenever values are read during initialization mode
    /// after a change, so it must compute from the parameters alone (idempotent).
    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        let _ = start_time;
        Ok(())
    }

    /// Advance from `t` to `t + h` with the inputs held constant, and leave the outputs at
    /// their values for `t + h`. The master may have set inputs and stepped without reading
    /// outputs in between, so `update_outputs` need not have run: a model with feedthrough
    /// that keeps state derived from its outputs recomputes what it needs here.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), String>;

    /// Can the model take a step of `h` with a bounded amount of work? Called before
    /// [`Model::do_step`]; a refusal is a bad argument (fmi2Error, the instance stays as it
    /// was and may step again with a shorter `h`), so the message says which step works.
    fn check_step(&self, h: f64) -> Result<(), String> {
        let _ = h;
        Ok(())
    }

    /// Recompute outputs that depend directly on inputs (those declared with
    /// `depends_on`), after the master set new inputs between steps. Models without direct
    /// feedthrough keep the default.
    fn update_outputs(&mut self) {}

    /// Internal state the variable table does not show (integrator states, filter
    /// memories) that must be finite after every step. The layer already checks every Real
    /// output, local and calculated parameter after each step and at the end of
    /// initialization; a model whose integrated state is not all visible names the first
    /// non-finite quantity here. Runs after every step, so it must be cheap.
    fn check_finite(&self) -> Result<(), String> {
        Ok(())
    }

    /// Check a model restored from an FMU state (`fmi2SetFMUstate`,
    /// `fmi2DeSerializeFMUstate`) before the instance adopts it: a serialized state is
    /// bytes from outside, and a valid checksum only proves that it was not damaged in
    /// transit, not that a model of ours wrote it. The layer has already checked the
    /// declared ranges and the finiteness of every Real variable; the default reruns the
    /// parameter checks of [`Model::initialize`] on a copy and requires the calculated
    /// parameters to be what those parameters give. A model that keeps structure derived
    /// from its parameters (a built mechanism, ring-buffer indices) also checks that here.
    fn check_restored(&self, start_time: f64) -> Result<(), String> {
        let mut rebuilt = self.clone();
        rebuilt.initialize(start_time)?;
        for v in Self::VARIABLES {
            if v.causality != model_description::Causality::CalculatedParameter {
                continue;
            }
            if let model_description::Access::Real(get, _) = v.access {
                if get(&rebuilt).to_bits() != get(self).to_bits() {
                    return Err(format!(
                        "calculated parameter '{}' = {} does not follow from the parameters \
                         (they give {})",
                        v.name,
                        get(self),
                        get(&rebuilt)
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Write the exported `fmi2*` functions of a library carrying the given models.
///
/// With the crate feature `describe` enabled in the calling crate, the library also exports
/// `fmi_cs_describe`, which packaging uses to read the model descriptions out of the very
/// code that implements them. Release binaries are built without it and export only the
/// standard FMI 2.0 functions.
#[macro_export]
macro_rules! export_fmus {
    ($($model:ty),+ $(,)?) => {
        // The shims mirror the C signatures of both standards, however many arguments.
        #[allow(clippy::too_many_arguments)]
        const _: () = {
            use $crate::{abi, fmi2, fmi3};
            use $crate::types::*;

            // A `static`, not a `const`: each entry caches its GUID (a const would be a
            // fresh copy at every use).
            static MODELS: [abi::Entry; [$(stringify!($model)),+].len()] = [$(abi::Entry::of::<$model>()),+];

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String { fmi2::get_types_platform() }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> fmi2String { fmi2::get_version() }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(c: fmi2Component, on: fmi2Boolean, n: usize, cat: *const fmi2String) -> fmi2Status {
                fmi2::set_debug_logging(c, on, n, cat)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(name: fmi2String, ty: fmi2Type, guid: fmi2String, res: fmi2String,
                functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging_on: fmi2Boolean) -> fmi2Component {
                fmi2::instantiate(&MODELS, name, ty, guid, res, functions, visible, logging_on)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) { fmi2::free_instance(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(c: fmi2Component, tol_defined: fmi2Boolean, tol: fmi2Real,
                start: fmi2Real, stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status {
                fmi2::setup_experiment(c, tol_defined, tol, start, stop_defined, stop)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status { fmi2::enter_initialization_mode(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status { fmi2::exit_initialization_mode(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status { fmi2::terminate(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status { fmi2::reset(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Real) -> fmi2Status { fmi2::get_real(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status { fmi2::get_integer(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status { fmi2::get_boolean(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status { fmi2::get_string(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Real) -> fmi2Status { fmi2::set_real(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status { fmi2::set_integer(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status { fmi2::set_boolean(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status { fmi2::set_string(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status { fmi2::get_fmu_state(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status { fmi2::set_fmu_state(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status { fmi2::free_fmu_state(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status { fmi2::serialized_fmu_state_size(c, s, size) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(c: fmi2Component, s: fmi2FMUstate, b: *mut fmi2Byte, size: usize) -> fmi2Status { fmi2::serialize_fmu_state(c, s, b, size) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: fmi2Component, b: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status { fmi2::deserialize_fmu_state(c, b, size, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(c: fmi2Component, _u: *const fmi2ValueReference, _nu: usize,
                _z: *const fmi2ValueReference, _nz: usize, _dv: *const fmi2Real, _dz: *mut fmi2Real) -> fmi2Status {
                fmi2::get_directional_derivative(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize,
                _order: *const fmi2Integer, _v: *const fmi2Real) -> fmi2Status {
                fmi2::set_real_input_derivatives(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize,
                _order: *const fmi2Integer, _v: *mut fmi2Real) -> fmi2Status {
                fmi2::get_real_output_derivatives(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean) -> fmi2Status { fmi2::do_step(c, t, h, no_prior) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status { fmi2::cancel_step(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status { fmi2::get_status(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status { fmi2::get_real_status(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Integer) -> fmi2Status { fmi2::get_integer_status(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status { fmi2::get_boolean_status(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2String) -> fmi2Status { fmi2::get_string_status(c, k, v) }

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> fmi3String { fmi3::get_version() }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(c: fmi3Instance, on: fmi3Boolean, n: usize, cat: *const fmi3String) -> fmi3Status { fmi3::set_debug_logging(c, on, n, cat) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(name: fmi3String, _token: fmi3String, _res: fmi3String, _visible: fmi3Boolean, _logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment, log: Option<fmi3LogMessageCallback>) -> fmi3Instance { fmi3::instantiate_not_offered("fmi3InstantiateModelExchange", "ModelExchange", name, env, log) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(name: fmi3String, token: fmi3String, res: fmi3String, visible: fmi3Boolean, logging_on: fmi3Boolean,
                event_mode_used: fmi3Boolean, early_return_allowed: fmi3Boolean, required: *const fmi3ValueReference, n_required: usize,
                env: fmi3InstanceEnvironment, log: Option<fmi3LogMessageCallback>, update: Option<fmi3IntermediateUpdateCallback>) -> fmi3Instance { fmi3::instantiate_co_simulation(&MODELS, name, token, res, visible, logging_on, event_mode_used, early_return_allowed, required, n_required, env, log, update) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(name: fmi3String, _token: fmi3String, _res: fmi3String, _visible: fmi3Boolean, _logging_on: fmi3Boolean,
                env: fmi3InstanceEnvironment, log: Option<fmi3LogMessageCallback>, _clock_update: Option<fmi3ClockUpdateCallback>,
                _lock: Option<fmi3LockPreemptionCallback>, _unlock: Option<fmi3UnlockPreemptionCallback>) -> fmi3Instance { fmi3::instantiate_not_offered("fmi3InstantiateScheduledExecution", "ScheduledExecution", name, env, log) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) { fmi3::free_instance(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(c: fmi3Instance, tol_defined: fmi3Boolean, tol: fmi3Float64, start: fmi3Float64,
                stop_defined: fmi3Boolean, stop: fmi3Float64) -> fmi3Status { fmi3::enter_initialization_mode(c, tol_defined, tol, start, stop_defined, stop) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status { fmi3::exit_initialization_mode(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status { fmi3::not_offered(c, "fmi3EnterEventMode", fmi3::NO_EVENT_MODE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status { fmi3::terminate(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status { fmi3::reset(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Float32, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3GetFloat32", "Float32", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Float32, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3SetFloat32", "Float32", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Float64, nv: usize) -> fmi3Status { fmi3::get_float64(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Float64, nv: usize) -> fmi3Status { fmi3::set_float64(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int8, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3GetInt8", "Int8", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int8, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3SetInt8", "Int8", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt8, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3GetUInt8", "UInt8", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt8, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3SetUInt8", "UInt8", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Int16, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3GetInt16", "Int16", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Int16, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3SetInt16", "Int16", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt16, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3GetUInt16", "UInt16", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt16, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3SetUInt16", "UInt16", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int32, nv: usize) -> fmi3Status { fmi3::get_int32(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int32, nv: usize) -> fmi3Status { fmi3::set_int32(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt32, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3GetUInt32", "UInt32", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt32, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3SetUInt32", "UInt32", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Int64, nv: usize) -> fmi3Status { fmi3::get_int64(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Int64, nv: usize) -> fmi3Status { fmi3::set_int64(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3UInt64, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3GetUInt64", "UInt64", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3UInt64, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3SetUInt64", "UInt64", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3Boolean, nv: usize) -> fmi3Status { fmi3::get_boolean(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3Boolean, nv: usize) -> fmi3Status { fmi3::set_boolean(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *mut fmi3String, nv: usize) -> fmi3Status { fmi3::get_string(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, v: *const fmi3String, nv: usize) -> fmi3Status { fmi3::set_string(c, vr, nvr, v, nv) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _sizes: *mut usize, _v: *mut fmi3Binary, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3GetBinary", "Binary", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _sizes: *const usize, _v: *const fmi3Binary, _nv: usize) -> fmi3Status { fmi3::no_such_type(c, "fmi3SetBinary", "Binary", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *mut fmi3Clock) -> fmi3Status { fmi3::no_such_type(c, "fmi3GetClock", "Clock", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(c: fmi3Instance, vr: *const fmi3ValueReference, nvr: usize, _v: *const fmi3Clock) -> fmi3Status { fmi3::no_such_type(c, "fmi3SetClock", "Clock", vr, nvr) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: fmi3Instance, vr: fmi3ValueReference, n: *mut usize) -> fmi3Status { fmi3::get_number_of_variable_dependencies(c, vr, n) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(c: fmi3Instance, dependent: fmi3ValueReference, own: *mut usize, independents: *mut fmi3ValueReference,
                their: *mut usize, kinds: *mut fmi3DependencyKind, n: usize) -> fmi3Status { fmi3::get_variable_dependencies(c, dependent, own, independents, their, kinds, n) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status { fmi3::get_fmu_state(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, s: fmi3FMUState) -> fmi3Status { fmi3::set_fmu_state(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, s: *mut fmi3FMUState) -> fmi3Status { fmi3::free_fmu_state(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: fmi3Instance, s: fmi3FMUState, size: *mut usize) -> fmi3Status { fmi3::serialized_fmu_state_size(c, s, size) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(c: fmi3Instance, s: fmi3FMUState, b: *mut fmi3Byte, size: usize) -> fmi3Status { fmi3::serialize_fmu_state(c, s, b, size) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(c: fmi3Instance, b: *const fmi3Byte, size: usize, s: *mut fmi3FMUState) -> fmi3Status { fmi3::deserialize_fmu_state(c, b, size, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(c: fmi3Instance, _u: *const fmi3ValueReference, _nu: usize, _k: *const fmi3ValueReference, _nk: usize,
                _seed: *const fmi3Float64, _ns: usize, _sens: *mut fmi3Float64, _nsens: usize) -> fmi3Status { fmi3::not_offered(c, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives=\"false\"") }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(c: fmi3Instance, _u: *const fmi3ValueReference, _nu: usize, _k: *const fmi3ValueReference, _nk: usize,
                _seed: *const fmi3Float64, _ns: usize, _sens: *mut fmi3Float64, _nsens: usize) -> fmi3Status { fmi3::not_offered(c, "fmi3GetAdjointDerivative", "providesAdjointDerivatives=\"false\"") }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status { fmi3::not_offered(c, "fmi3EnterConfigurationMode", fmi3::NO_CONFIGURATION) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status { fmi3::not_offered(c, "fmi3ExitConfigurationMode", fmi3::NO_CONFIGURATION) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _i: *mut fmi3Float64, _q: *mut fmi3IntervalQualifier) -> fmi3Status { fmi3::not_offered(c, "fmi3GetIntervalDecimal", fmi3::NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _n: *mut fmi3UInt64, _r: *mut fmi3UInt64,
                _q: *mut fmi3IntervalQualifier) -> fmi3Status { fmi3::not_offered(c, "fmi3GetIntervalFraction", fmi3::NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _s: *mut fmi3Float64) -> fmi3Status { fmi3::not_offered(c, "fmi3GetShiftDecimal", fmi3::NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _n: *mut fmi3UInt64, _r: *mut fmi3UInt64) -> fmi3Status { fmi3::not_offered(c, "fmi3GetShiftFraction", fmi3::NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _i: *const fmi3Float64) -> fmi3Status { fmi3::not_offered(c, "fmi3SetIntervalDecimal", fmi3::NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _n: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status { fmi3::not_offered(c, "fmi3SetIntervalFraction", fmi3::NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _s: *const fmi3Float64) -> fmi3Status { fmi3::not_offered(c, "fmi3SetShiftDecimal", fmi3::NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _n: *const fmi3UInt64, _r: *const fmi3UInt64) -> fmi3Status { fmi3::not_offered(c, "fmi3SetShiftFraction", fmi3::NO_CLOCKS) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: fmi3Instance) -> fmi3Status { fmi3::not_offered(c, "fmi3EvaluateDiscreteStates", fmi3::NO_EVENT_MODE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(c: fmi3Instance, _update: *mut fmi3Boolean, _stop: *mut fmi3Boolean, _nominals: *mut fmi3Boolean, _values: *mut fmi3Boolean,
                _next_defined: *mut fmi3Boolean, _next: *mut fmi3Float64) -> fmi3Status { fmi3::not_offered(c, "fmi3UpdateDiscreteStates", fmi3::NO_EVENT_MODE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status { fmi3::not_offered(c, "fmi3EnterContinuousTimeMode", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: fmi3Instance, _no_prior: fmi3Boolean, _event: *mut fmi3Boolean, _stop: *mut fmi3Boolean) -> fmi3Status { fmi3::not_offered(c, "fmi3CompletedIntegratorStep", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, _t: fmi3Float64) -> fmi3Status { fmi3::not_offered(c, "fmi3SetTime", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: fmi3Instance, _x: *const fmi3Float64, _n: usize) -> fmi3Status { fmi3::not_offered(c, "fmi3SetContinuousStates", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status { fmi3::not_offered(c, "fmi3GetContinuousStateDerivatives", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status { fmi3::not_offered(c, "fmi3GetEventIndicators", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status { fmi3::not_offered(c, "fmi3GetContinuousStates", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: fmi3Instance, _x: *mut fmi3Float64, _n: usize) -> fmi3Status { fmi3::not_offered(c, "fmi3GetNominalsOfContinuousStates", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: fmi3Instance, _n: *mut usize) -> fmi3Status { fmi3::not_offered(c, "fmi3GetNumberOfEventIndicators", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: fmi3Instance, _n: *mut usize) -> fmi3Status { fmi3::not_offered(c, "fmi3GetNumberOfContinuousStates", fmi3::NO_MODEL_EXCHANGE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: fmi3Instance) -> fmi3Status { fmi3::not_offered(c, "fmi3EnterStepMode", fmi3::NO_EVENT_MODE) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(c: fmi3Instance, _vr: *const fmi3ValueReference, _nvr: usize, _orders: *const fmi3Int32,
                _v: *mut fmi3Float64, _nv: usize) -> fmi3Status { fmi3::not_offered(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder=\"0\"") }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(c: fmi3Instance, t: fmi3Float64, h: fmi3Float64, no_prior: fmi3Boolean, event: *mut fmi3Boolean,
                stop: *mut fmi3Boolean, early: *mut fmi3Boolean, last: *mut fmi3Float64) -> fmi3Status { fmi3::do_step(c, t, h, no_prior, event, stop, early, last) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(c: fmi3Instance, _clock: fmi3ValueReference, _t: fmi3Float64) -> fmi3Status { fmi3::not_offered(c, "fmi3ActivateModelPartition", fmi3::NO_SCHEDULED_EXECUTION) }

            #[cfg(feature = "describe")]
            #[no_mangle]
            pub unsafe extern "C" fn fmi_cs_describe(index: u32, item: u32, buffer: *mut u8, capacity: usize) -> i64 {
                abi::describe(&MODELS, index, item, buffer, capacity)
            }
        };
    };
}

/// The names of every function an FMI 2.0 Co-Simulation FMU must export (common + CS).
pub const FMI2_CS_FUNCTIONS: &[&str] = &[
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The names of every function an FMI 3.0 FMU must export (`fmi3Functions.h`: common,
/// Model Exchange, Co-Simulation and Scheduled Execution functions; those of interfaces this
/// FMU does not offer return `fmi3Error`, or NULL for the instantiate functions).
pub const FMI3_FUNCTIONS: &[&str] = &[
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3SetFloat32",
    "fmi3GetFloat64",
    "fmi3SetFloat64",
    "fmi3GetInt8",
    "fmi3SetInt8",
    "fmi3GetUInt8",
    "fmi3SetUInt8",
    "fmi3GetInt16",
    "fmi3SetInt16",
    "fmi3GetUInt16",
    "fmi3SetUInt16",
    "fmi3GetInt32",
    "fmi3SetInt32",
    "fmi3GetUInt32",
    "fmi3SetUInt32",
    "fmi3GetInt64",
    "fmi3SetInt64",
    "fmi3GetUInt64",
    "fmi3SetUInt64",
    "fmi3GetBoolean",
    "fmi3SetBoolean",
    "fmi3GetString",
    "fmi3SetString",
    "fmi3GetBinary",
    "fmi3SetBinary",
    "fmi3GetClock",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];
