//! The generic FMI 2.0 Co-Simulation layer, written once for every FMU of the set.
//!
//! A model crate implements [`Model`] (physics) and [`Describe`] (its variable table), then
//! writes `fmi_cs::export_fmus!(MyModel);`. This crate supplies the C ABI, the FMI state
//! machine, logging through the importer's callback, range and NaN checks, FMU state
//! save/restore/serialization, and panic containment. Several models may share one library:
//! `fmi2Instantiate` picks the model by GUID, so each `.fmu` built from the library carries
//! the same binary under its own model identifier.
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
mod instance;
pub mod logger;
pub mod resource;
mod state;
#[cfg(feature = "testing")]
pub mod testing;
pub mod types;

pub use instance::State;
pub use model_description::{self, Describe, Experiment, Var};

/// The physics side of an FMU. Inputs and parameters arrive through the setters of the
/// variable table; the layer guarantees they are finite and within their declared range.
pub trait Model: Describe + Clone + serde::Serialize + serde::de::DeserializeOwned {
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
        const _: () = {
            use $crate::abi;
            use $crate::types::*;

            const MODELS: &[abi::Entry] = &[$(abi::Entry::of::<$model>()),+];

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> fmi2String { abi::get_types_platform() }
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> fmi2String { abi::get_version() }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(c: fmi2Component, on: fmi2Boolean, n: usize, cat: *const fmi2String) -> fmi2Status {
                abi::set_debug_logging(c, on, n, cat)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(name: fmi2String, ty: fmi2Type, guid: fmi2String, res: fmi2String,
                functions: *const fmi2CallbackFunctions, visible: fmi2Boolean, logging_on: fmi2Boolean) -> fmi2Component {
                abi::instantiate(MODELS, name, ty, guid, res, functions, visible, logging_on)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) { abi::free_instance(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(c: fmi2Component, tol_defined: fmi2Boolean, tol: fmi2Real,
                start: fmi2Real, stop_defined: fmi2Boolean, stop: fmi2Real) -> fmi2Status {
                abi::setup_experiment(c, tol_defined, tol, start, stop_defined, stop)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status { abi::enter_initialization_mode(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status { abi::exit_initialization_mode(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status { abi::terminate(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status { abi::reset(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Real) -> fmi2Status { abi::get_real(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Integer) -> fmi2Status { abi::get_integer(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2Boolean) -> fmi2Status { abi::get_boolean(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *mut fmi2String) -> fmi2Status { abi::get_string(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Real) -> fmi2Status { abi::set_real(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Integer) -> fmi2Status { abi::set_integer(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2Boolean) -> fmi2Status { abi::set_boolean(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(c: fmi2Component, vr: *const fmi2ValueReference, n: usize, v: *const fmi2String) -> fmi2Status { abi::set_string(c, vr, n, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status { abi::get_fmu_state(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, s: fmi2FMUstate) -> fmi2Status { abi::set_fmu_state(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, s: *mut fmi2FMUstate) -> fmi2Status { abi::free_fmu_state(c, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: fmi2Component, s: fmi2FMUstate, size: *mut usize) -> fmi2Status { abi::serialized_fmu_state_size(c, s, size) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(c: fmi2Component, s: fmi2FMUstate, b: *mut fmi2Byte, size: usize) -> fmi2Status { abi::serialize_fmu_state(c, s, b, size) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: fmi2Component, b: *const fmi2Byte, size: usize, s: *mut fmi2FMUstate) -> fmi2Status { abi::deserialize_fmu_state(c, b, size, s) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(c: fmi2Component, _u: *const fmi2ValueReference, _nu: usize,
                _z: *const fmi2ValueReference, _nz: usize, _dv: *const fmi2Real, _dz: *mut fmi2Real) -> fmi2Status {
                abi::get_directional_derivative(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize,
                _order: *const fmi2Integer, _v: *const fmi2Real) -> fmi2Status {
                abi::set_real_input_derivatives(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: fmi2Component, _vr: *const fmi2ValueReference, _n: usize,
                _order: *const fmi2Integer, _v: *mut fmi2Real) -> fmi2Status {
                abi::get_real_output_derivatives(c)
            }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(c: fmi2Component, t: fmi2Real, h: fmi2Real, no_prior: fmi2Boolean) -> fmi2Status { abi::do_step(c, t, h, no_prior) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status { abi::cancel_step(c) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Status) -> fmi2Status { abi::get_status(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Real) -> fmi2Status { abi::get_real_status(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Integer) -> fmi2Status { abi::get_integer_status(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2Boolean) -> fmi2Status { abi::get_boolean_status(c, k, v) }
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, k: fmi2StatusKind, v: *mut fmi2String) -> fmi2Status { abi::get_string_status(c, k, v) }

            #[cfg(feature = "describe")]
            #[no_mangle]
            pub unsafe extern "C" fn fmi_cs_describe(index: u32, item: u32, buffer: *mut u8, capacity: usize) -> i64 {
                abi::describe(MODELS, index, item, buffer, capacity)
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
