#![allow(non_upper_case_globals)] // matching on the C constants of the FMI headers
//! The bodies of the exported `fmi2*` functions: FMI 2.0's argument conventions over the
//! shared core ([`crate::abi`], [`crate::instance`]).

use crate::abi::{self, guard, slice, slice_mut, text, unsupported, write, Entry};
use crate::instance::Outcome;
use crate::logger::{Category, Logger};
use crate::resource;
use crate::types::*;
use std::ptr;

pub fn get_types_platform() -> fmi2String {
    c"default".as_ptr()
}

pub fn get_version() -> fmi2String {
    c"2.0".as_ptr()
}

/// # Safety
/// Arguments as FMI 2.0 `fmi2Instantiate`.
#[allow(clippy::too_many_arguments)] // mirrors the C signature
pub unsafe fn instantiate(
    models: &[Entry],
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    abi::catching(|| {
        // Without a logger there is no one to tell why; refuse quietly (FMI 2.0 makes it
        // mandatory).
        if functions.is_null() {
            return ptr::null_mut();
        }
        let functions = &*functions;
        let Some(callback) = functions.logger else {
            return ptr::null_mut();
        };
        let name = text(instance_name).unwrap_or("");
        let logger = Logger::new(
            Some(callback),
            functions.componentEnvironment,
            name,
            logging_on != fmi2False,
        );
        if fmu_type != fmi2CoSimulation {
            logger.error(&format!(
                "fmi2Instantiate: fmuType {fmu_type} requested: this FMU supports only \
                 Co-Simulation (fmi2CoSimulation = 1)"
            ));
            return ptr::null_mut();
        }
        let resources = match resource::parse_location(text(resource_location)) {
            Ok(path) => path,
            Err(why) => {
                logger.log(
                    fmi2Warning,
                    Category::StatusWarning,
                    &format!("fmi2Instantiate: {why}; no resources are needed, continuing"),
                );
                None
            }
        };
        abi::instantiate_entry(
            models,
            "fmi2Instantiate",
            "fmuGUID",
            // the method itself, not a closure: no shim of its own to page in
            abi::Entry::guid,
            text(guid),
            logger,
            &resources,
        )
    })
}

/// # Safety
/// `c` as for FMI 2.0.
pub unsafe fn free_instance(c: fmi2Component) {
    abi::free_instance(c)
}

/// # Safety
/// Arguments as FMI 2.0 `fmi2SetDebugLogging`.
pub unsafe fn set_debug_logging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    abi::set_debug_logging(
        c,
        "fmi2SetDebugLogging",
        logging_on != fmi2False,
        n,
        categories,
    )
}

/// # Safety
/// Arguments as FMI 2.0 `fmi2SetupExperiment`.
pub unsafe fn setup_experiment(
    c: fmi2Component,
    _tolerance_defined: fmi2Boolean,
    _tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    guard(c, "fmi2SetupExperiment", |s| {
        s.setup_experiment(
            start_time,
            (stop_time_defined != fmi2False).then_some(stop_time),
        )
    })
}

macro_rules! simple_call {
    ($(#[$doc:meta])* $name:ident, $fmi:literal, $method:ident) => {
        $(#[$doc])*
        /// # Safety
        /// `c` as for FMI 2.0.
        pub unsafe fn $name(c: fmi2Component) -> fmi2Status {
            guard(c, $fmi, |s| s.$method())
        }
    };
}

simple_call!(
    enter_initialization_mode,
    "fmi2EnterInitializationMode",
    enter_initialization_mode
);
simple_call!(
    exit_initialization_mode,
    "fmi2ExitInitializationMode",
    exit_initialization_mode
);
simple_call!(terminate, "fmi2Terminate", terminate);
simple_call!(reset, "fmi2Reset", reset);

macro_rules! get_call {
    ($name:ident, $fmi:literal, $method:ident, $t:ty) => {
        /// # Safety
        /// Arguments as FMI 2.0.
        #[inline] // a call of every step: one frame less across the crate boundary
        pub unsafe fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $t,
        ) -> fmi2Status {
            guard(c, $fmi, |s| {
                let vr = slice(vr, nvr)?;
                let out = slice_mut(value, nvr)?;
                s.$method(vr, out)
            })
        }
    };
}

macro_rules! set_call {
    ($name:ident, $fmi:literal, $method:ident, $t:ty) => {
        /// # Safety
        /// Arguments as FMI 2.0.
        #[inline] // a call of every step: one frame less across the crate boundary
        pub unsafe fn $name(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $t,
        ) -> fmi2Status {
            guard(c, $fmi, |s| {
                let vr = slice(vr, nvr)?;
                let values = slice(value, nvr)?;
                s.$method(vr, values)
            })
        }
    };
}

get_call!(get_real, "fmi2GetReal", get_real, fmi2Real);
get_call!(get_integer, "fmi2GetInteger", get_integer, fmi2Integer);
get_call!(get_boolean, "fmi2GetBoolean", get_boolean, fmi2Boolean);
get_call!(get_string, "fmi2GetString", get_string, fmi2String);
set_call!(set_real, "fmi2SetReal", set_real, fmi2Real);
set_call!(set_integer, "fmi2SetInteger", set_integer, fmi2Integer);
set_call!(set_boolean, "fmi2SetBoolean", set_boolean, fmi2Boolean);

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn set_string(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    guard(c, "fmi2SetString", |s| {
        let vr = slice(vr, nvr)?;
        let values = abi::texts("fmi2SetString", value, nvr)?;
        s.set_string(vr, &values)
    })
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn get_fmu_state(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, "fmi2GetFMUstate", |s| s.get_fmu_state(state))
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn set_fmu_state(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    guard(c, "fmi2SetFMUstate", |s| s.set_fmu_state(state))
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn free_fmu_state(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    guard(c, "fmi2FreeFMUstate", |s| s.free_fmu_state(state))
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn serialized_fmu_state_size(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    abi::serialized_fmu_state_size(c, "fmi2SerializedFMUstateSize", state, size)
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn serialize_fmu_state(
    c: fmi2Component,
    state: fmi2FMUstate,
    buffer: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    abi::serialize_fmu_state(
        c,
        "fmi2SerializeFMUstate",
        "fmi2SerializedFMUstateSize",
        state,
        buffer.cast(),
        size,
    )
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn deserialize_fmu_state(
    c: fmi2Component,
    buffer: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    abi::deserialize_fmu_state(c, "fmi2DeSerializeFMUstate", buffer.cast(), size, state)
}

/// # Safety
/// `c` as for FMI 2.0.
pub unsafe fn get_directional_derivative(c: fmi2Component) -> fmi2Status {
    guard(c, "fmi2GetDirectionalDerivative", |_| {
        unsupported(
            "fmi2GetDirectionalDerivative",
            "providesDirectionalDerivative=\"false\"",
        )
    })
}

/// # Safety
/// `c` as for FMI 2.0.
pub unsafe fn set_real_input_derivatives(c: fmi2Component) -> fmi2Status {
    guard(c, "fmi2SetRealInputDerivatives", |_| {
        unsupported(
            "fmi2SetRealInputDerivatives",
            "canInterpolateInputs=\"false\"",
        )
    })
}

/// # Safety
/// `c` as for FMI 2.0.
pub unsafe fn get_real_output_derivatives(c: fmi2Component) -> fmi2Status {
    guard(c, "fmi2GetRealOutputDerivatives", |_| {
        unsupported(
            "fmi2GetRealOutputDerivatives",
            "maxOutputDerivativeOrder=\"0\"",
        )
    })
}

/// # Safety
/// Arguments as FMI 2.0.
#[inline] // the call of every step: one frame less across the crate boundary
pub unsafe fn do_step(
    c: fmi2Component,
    t: fmi2Real,
    h: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    guard(c, "fmi2DoStep", |s| s.do_step(t, h))
}

/// # Safety
/// `c` as for FMI 2.0.
pub unsafe fn cancel_step(c: fmi2Component) -> fmi2Status {
    // No state allows it: there is never an asynchronous step to cancel.
    guard(c, "fmi2CancelStep", |_| Ok(()))
}

fn status_kind_name(kind: fmi2StatusKind) -> String {
    match kind {
        fmi2DoStepStatus => "fmi2DoStepStatus".into(),
        fmi2PendingStatus => "fmi2PendingStatus".into(),
        fmi2LastSuccessfulTime => "fmi2LastSuccessfulTime".into(),
        fmi2Terminated => "fmi2Terminated".into(),
        other => format!("status kind {other}"),
    }
}

fn not_applicable(function: &'static str, kind: fmi2StatusKind) -> Outcome {
    Err(crate::instance::discard(format!(
        "{function}: {} does not apply (steps run synchronously)",
        status_kind_name(kind)
    )))
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn get_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    guard(c, "fmi2GetStatus", |_| {
        not_applicable("fmi2GetStatus", kind)
    })
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn get_real_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    guard(c, "fmi2GetRealStatus", |s| match kind {
        fmi2LastSuccessfulTime => write(value, s.time()),
        _ => not_applicable("fmi2GetRealStatus", kind),
    })
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn get_integer_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    guard(c, "fmi2GetIntegerStatus", |_| {
        not_applicable("fmi2GetIntegerStatus", kind)
    })
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn get_boolean_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    guard(c, "fmi2GetBooleanStatus", |_| match kind {
        // Our slaves never ask the master to end the simulation.
        fmi2Terminated => write(value, fmi2False),
        _ => not_applicable("fmi2GetBooleanStatus", kind),
    })
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn get_string_status(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    guard(c, "fmi2GetStringStatus", |_| {
        not_applicable("fmi2GetStringStatus", kind)
    })
}
