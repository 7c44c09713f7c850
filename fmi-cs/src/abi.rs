#![allow(non_upper_case_globals)] // matching on the C constants of the FMI headers
//! The bodies of the exported `fmi2*` functions. [`crate::export_fmus!`] writes the
//! `#[no_mangle]` shims that call these; everything here is generic over the models a
//! library carries and never lets a panic cross into the importer.

use crate::instance::{allowed_states, rejected, Failure, Outcome, Slave, State};
use crate::logger::{Category, Logger};
use crate::types::*;
use crate::{resource, Model};
use std::ffi::CStr;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;
use std::sync::OnceLock;

/// One model a library can instantiate, chosen by its GUID.
pub struct Entry {
    pub model_identifier: &'static str,
    /// Computes the GUID (renders the whole model description and hashes it: 0.1–1 ms);
    /// [`Entry::guid`] does it once per loaded library.
    pub compute_guid: fn() -> String,
    /// The GUID once computed. Immutable after its one initialization (thread-safe), and a
    /// plain byte array: nothing to drop when the importer `dlclose`s the library (no heap
    /// block is left behind, no destructor runs at unload).
    guid_cache: OnceLock<GuidText>,
    pub create: fn(Logger, String) -> Box<dyn Slave>,
    pub model_description: fn() -> String,
    pub documentation: fn() -> String,
    pub variables_markdown: fn() -> String,
}

impl Entry {
    pub const fn of<M: Model>() -> Self {
        Entry {
            model_identifier: M::MODEL_IDENTIFIER,
            compute_guid: model_description::guid::<M>,
            guid_cache: OnceLock::new(),
            create: create::<M>,
            model_description: model_description::model_description_xml::<M>,
            documentation: model_description::documentation_html::<M>,
            variables_markdown: model_description::variables_markdown::<M>,
        }
    }

    /// The model's GUID, computed on first use.
    pub fn guid(&self) -> &str {
        let text = self
            .guid_cache
            .get_or_init(|| GuidText::new(&(self.compute_guid)()));
        // The bytes are a whole copy of a `String` (ASCII: a cut cannot split a character).
        std::str::from_utf8(&text.bytes[..text.len as usize]).unwrap_or("")
    }
}

/// A GUID held inline (`{8-4-4-4-12}` is 38 bytes; longer text is never produced by
/// `model_description::guid`, and would be cut, so no instance could match it).
struct GuidText {
    bytes: [u8; 48],
    len: u8,
}

impl GuidText {
    fn new(guid: &str) -> Self {
        let mut bytes = [0; 48];
        let len = guid.len().min(bytes.len());
        bytes[..len].copy_from_slice(&guid.as_bytes()[..len]);
        GuidText {
            bytes,
            len: len as u8,
        }
    }
}

fn create<M: Model>(logger: Logger, guid: String) -> Box<dyn Slave> {
    Box::new(crate::instance::Instance::<M>::new(logger, guid))
}

/// What `fmi2Component` points to. The tag lets a stale or foreign pointer be refused
/// rather than dereferenced as an instance.
struct Component {
    tag: u64,
    slave: Box<dyn Slave>,
}

const COMPONENT_LIVE: u64 = 0x5341_5346_4d55_494e; // "SASFMUIN"

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// # Safety
/// `c` must be NULL or a pointer returned by `instantiate` and not yet freed.
unsafe fn component<'a>(c: fmi2Component) -> Option<&'a mut Component> {
    let comp = c.cast::<Component>();
    if comp.is_null() || (*comp).tag != COMPONENT_LIVE {
        return None;
    }
    Some(&mut *comp)
}

/// Run one API call on an instance: check the call is allowed in the current state, run it
/// with panics caught, log any failure through the importer's logger, and map it to a status.
///
/// # Safety
/// `c` as for [`component`].
pub unsafe fn guard(
    c: fmi2Component,
    function: &'static str,
    body: impl FnOnce(&mut dyn Slave) -> Outcome,
) -> fmi2Status {
    let Some(comp) = component(c) else {
        return fmi2Error;
    };
    let slave: *mut dyn Slave = &mut *comp.slave;
    let result = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `slave` points into the live component for the whole call.
        let slave = unsafe { &mut *slave };
        let state = slave.state();
        if !allowed_states(function).contains(&state) {
            return Err(rejected(format!(
                "{function}: illegal call sequence (the instance is in state {state:?}; \
                 {function} is allowed in {:?})",
                allowed_states(function)
            )));
        }
        body(slave)
    }));
    let slave = &mut *slave;
    match result {
        Ok(Ok(())) => fmi2OK,
        Ok(Err(Failure {
            status,
            message,
            kills,
        })) => {
            if kills {
                slave.set_state(State::Error);
            }
            slave
                .logger()
                .log(status, Category::for_status(status), &message);
            status
        }
        Err(payload) => {
            slave.set_state(State::Error);
            slave.logger().error(&format!(
                "{function}: internal error, the instance is unusable until fmi2Reset: {}",
                panic_text(&*payload)
            ));
            fmi2Error
        }
    }
}

/// Slices from the importer's (pointer, length) pairs; `n == 0` needs no valid pointer.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Outcome<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(rejected("array argument is NULL"))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Outcome<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(rejected("array argument is NULL"))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

unsafe fn text<'a>(s: fmi2String) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        CStr::from_ptr(s).to_str().ok()
    }
}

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
    let result = catch_unwind(AssertUnwindSafe(|| {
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
        let refuse = |why: String| {
            logger.error(&format!("fmi2Instantiate: {why}"));
            ptr::null_mut()
        };
        if name.is_empty() {
            return refuse("instanceName must be a non-empty string".into());
        }
        if fmu_type != fmi2CoSimulation {
            return refuse(format!(
                "fmuType {fmu_type} requested: this FMU supports only Co-Simulation (fmi2CoSimulation = 1)"
            ));
        }
        let Some(guid) = text(guid).filter(|g| !g.is_empty()) else {
            return refuse("fmuGUID is NULL or empty".into());
        };
        let Some(entry) = models.iter().find(|e| e.guid() == guid) else {
            let known: Vec<String> = models
                .iter()
                .map(|e| format!("{} {}", e.model_identifier, e.guid()))
                .collect();
            return refuse(format!(
                "fmuGUID {guid} does not match this binary ({}): the modelDescription.xml \
                 and the binary come from different builds",
                known.join(", ")
            ));
        };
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
        logger.event(&format!(
            "instantiated {} (GUID {guid}), resources at {:?}",
            entry.model_identifier, resources
        ));
        let slave = (entry.create)(logger, guid.to_string());
        Box::into_raw(Box::new(Component {
            tag: COMPONENT_LIVE,
            slave,
        }))
        .cast()
    }));
    result.unwrap_or(ptr::null_mut())
}

/// # Safety
/// `c` as for [`component`].
pub unsafe fn free_instance(c: fmi2Component) {
    let Some(comp) = component(c) else { return };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        comp.tag = 0;
        drop(Box::from_raw(comp as *mut Component));
    }));
}

/// # Safety
/// Arguments as FMI 2.0 `fmi2SetDebugLogging`.
pub unsafe fn set_debug_logging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    guard(c, "fmi2SetDebugLogging", |s| {
        let raw = slice(categories, n)?;
        let mut names = Vec::with_capacity(n);
        for &p in raw {
            names.push(
                text(p).ok_or_else(|| {
                    rejected("fmi2SetDebugLogging: a category is NULL or not UTF-8")
                })?,
            );
        }
        s.logger_mut()
            .set_debug_logging(logging_on != fmi2False, &names)
            .map_err(|e| rejected(format!("fmi2SetDebugLogging: {e}")))
    })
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
        let raw = slice(value, nvr)?;
        let mut values = Vec::with_capacity(nvr);
        for &p in raw {
            values.push(
                text(p).ok_or_else(|| rejected("fmi2SetString: value is NULL or not UTF-8"))?,
            );
        }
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
    guard(c, "fmi2SerializedFMUstateSize", |s| {
        if size.is_null() {
            return Err(rejected("fmi2SerializedFMUstateSize: size pointer is NULL"));
        }
        *size = s.serialize_fmu_state(state)?.len();
        Ok(())
    })
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn serialize_fmu_state(
    c: fmi2Component,
    state: fmi2FMUstate,
    buffer: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    guard(c, "fmi2SerializeFMUstate", |s| {
        let bytes = s.serialize_fmu_state(state)?;
        if size < bytes.len() {
            return Err(rejected(format!(
                "fmi2SerializeFMUstate: buffer of {size} bytes is too small, {} needed \
                 (ask fmi2SerializedFMUstateSize)",
                bytes.len()
            )));
        }
        let out = slice_mut(buffer.cast::<u8>(), bytes.len())?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

/// # Safety
/// Arguments as FMI 2.0.
pub unsafe fn deserialize_fmu_state(
    c: fmi2Component,
    buffer: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    guard(c, "fmi2DeSerializeFMUstate", |s| {
        let bytes = slice(buffer.cast::<u8>(), size)?;
        s.deserialize_fmu_state(bytes, state)
    })
}

fn unsupported(function: &'static str, why: &str) -> Outcome {
    Err(rejected(format!("{function}: not supported ({why})")))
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

unsafe fn write<T>(p: *mut T, value: T) -> Outcome {
    if p.is_null() {
        return Err(rejected("output pointer is NULL"));
    }
    *p = value;
    Ok(())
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

/// Packaging's window into a `describe` build: what the library would write as
/// `modelDescription.xml` and documentation. Returns the full length of the answer (copying
/// at most `capacity` bytes into `buffer`), or -1 for an unknown index or item.
///
/// # Safety
/// `buffer` must be NULL or point to `capacity` writable bytes.
pub unsafe fn describe(
    models: &[Entry],
    index: u32,
    item: u32,
    buffer: *mut u8,
    capacity: usize,
) -> i64 {
    let Some(entry) = models.get(index as usize) else {
        return -1;
    };
    let answer = match item {
        0 => entry.model_identifier.to_string(),
        1 => (entry.model_description)(),
        2 => (entry.documentation)(),
        3 => (entry.variables_markdown)(),
        4 => entry.guid().to_string(),
        _ => return -1,
    };
    if !buffer.is_null() {
        let n = answer.len().min(capacity);
        ptr::copy_nonoverlapping(answer.as_ptr(), buffer, n);
    }
    answer.len() as i64
}
