//! The bodies of the exported `fmi3*` functions: FMI 3.0 Co-Simulation (without Event Mode)
//! over the same core as FMI 2.0 ([`crate::abi`], [`crate::instance`]).
//!
//! What FMI 3.0 adds on top of the core: `nValues` beside `nValueReferences`, the 1-byte
//! `fmi3Boolean`, Enumerations through `fmi3GetInt64`/`fmi3SetInt64`, the independent
//! variable `time` (value reference [`model_description::time_value_reference`]), the
//! out-arguments of `fmi3DoStep`, and dependency queries. Every other function of
//! `fmi3Functions.h` is exported and returns `fmi3Error` with a message saying what this FMU
//! does not offer (Model Exchange, Scheduled Execution, Event Mode, clocks, derivatives,
//! configuration mode, types it has no variables of).

use crate::abi::{self, guard, slice, slice_mut, text, unsupported, write, Entry};
use crate::instance::{rejected, Outcome, Slave};
use crate::logger::Logger;
use crate::types::*;
use model_description::Fmi3Type;
use std::ptr;

pub fn get_version() -> fmi3String {
    c"3.0".as_ptr()
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3InstantiateCoSimulation`.
#[allow(clippy::too_many_arguments)] // mirrors the C signature
pub unsafe fn instantiate_co_simulation(
    models: &[Entry],
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate_variables: *const fmi3ValueReference,
    n_required_intermediate_variables: usize,
    instance_environment: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
    _intermediate_update: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    abi::catching(|| {
        // FMI 3.0 allows a NULL logMessage: the instance then reports nothing.
        let logger = Logger::fmi3(
            log_message,
            instance_environment,
            text(instance_name).unwrap_or(""),
            logging_on != fmi3False,
        );
        if event_mode_used != fmi3False {
            logger.error(
                "fmi3InstantiateCoSimulation: eventModeUsed = true, but this FMU has no Event \
                 Mode (hasEventMode=\"false\"): steps always run to their end",
            );
            return ptr::null_mut();
        }
        if n_required_intermediate_variables > 0 {
            logger.error(&format!(
                "fmi3InstantiateCoSimulation: {n_required_intermediate_variables} \
                 requiredIntermediateVariables requested, but this FMU provides no \
                 intermediate update (providesIntermediateUpdate=\"false\")"
            ));
            return ptr::null_mut();
        }
        // No model needs resources: the path is reported, not opened.
        let resources = text(resource_path);
        abi::instantiate_entry(
            models,
            "fmi3InstantiateCoSimulation",
            "instantiationToken",
            abi::Entry::instantiation_token,
            text(instantiation_token),
            logger,
            &resources,
        )
    })
}

/// `fmi3InstantiateModelExchange` and `fmi3InstantiateScheduledExecution`: not offered.
///
/// # Safety
/// `instance_name` NULL or a C string.
pub unsafe fn instantiate_not_offered(
    function: &str,
    interface: &str,
    instance_name: fmi3String,
    instance_environment: fmi3InstanceEnvironment,
    log_message: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    abi::catching(|| {
        let logger = Logger::fmi3(
            log_message,
            instance_environment,
            text(instance_name).unwrap_or(""),
            true,
        );
        logger.error(&format!(
            "{function}: this FMU offers Co-Simulation only ({interface} is not declared in its \
             modelDescription.xml); use fmi3InstantiateCoSimulation"
        ));
        ptr::null_mut()
    })
}

/// # Safety
/// `c` as for FMI 3.0.
pub unsafe fn free_instance(c: fmi3Instance) {
    abi::free_instance(c)
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3SetDebugLogging`.
pub unsafe fn set_debug_logging(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    abi::set_debug_logging(
        c,
        "fmi3SetDebugLogging",
        logging_on != fmi3False,
        n,
        categories,
    )
}

/// FMI 3.0 merges FMI 2.0's SetupExperiment into EnterInitializationMode.
///
/// # Safety
/// Arguments as FMI 3.0 `fmi3EnterInitializationMode`.
pub unsafe fn enter_initialization_mode(
    c: fmi3Instance,
    _tolerance_defined: fmi3Boolean,
    _tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    guard(c, "fmi3EnterInitializationMode", |s| {
        s.setup_experiment(
            start_time,
            (stop_time_defined != fmi3False).then_some(stop_time),
        )?;
        s.enter_initialization_mode()
    })
}

/// # Safety
/// `c` as for FMI 3.0.
pub unsafe fn exit_initialization_mode(c: fmi3Instance) -> fmi3Status {
    // Without Event Mode the instance goes straight to Step Mode.
    guard(c, "fmi3ExitInitializationMode", |s| {
        s.exit_initialization_mode()
    })
}

/// # Safety
/// `c` as for FMI 3.0.
pub unsafe fn terminate(c: fmi3Instance) -> fmi3Status {
    guard(c, "fmi3Terminate", |s| s.terminate())
}

/// # Safety
/// `c` as for FMI 3.0.
pub unsafe fn reset(c: fmi3Instance) -> fmi3Status {
    guard(c, "fmi3Reset", |s| s.reset())
}

/// "a Float64", "an Int32": type names read in messages.
fn with_article(type_name: &str) -> String {
    let vowel = type_name.starts_with(['A', 'E', 'I', 'O', 'U']);
    format!("{} {type_name}", if vowel { "an" } else { "a" })
}

fn check_counts(function: &str, n_value_references: usize, n_values: usize) -> Outcome {
    // Every variable of ours is a scalar: one value per value reference.
    if n_values != n_value_references {
        return Err(rejected(format!(
            "{function}: nValues = {n_values} but nValueReferences = {n_value_references} \
             (every variable of this FMU is a scalar)"
        )));
    }
    Ok(())
}

/// Refuse any value reference that is not a variable of type `wanted` (the independent
/// variable `time` is a Float64 that may be read but not set).
fn check_types(
    s: &dyn Slave,
    function: &str,
    vr: &[fmi3ValueReference],
    wanted: Fmi3Type,
    setting: bool,
) -> Outcome {
    let time_vr = s.variable_count() as u32;
    for &r in vr {
        if r == time_vr {
            if wanted != Fmi3Type::Float64 {
                return Err(rejected(format!(
                    "{function}: value reference {r} is 'time', a Float64 variable, not {}",
                    wanted.name()
                )));
            }
            if setting {
                return Err(rejected(format!(
                    "{function}: 'time' (value reference {r}) is the independent variable and \
                     cannot be set"
                )));
            }
            continue;
        }
        match s.fmi3_type(r) {
            Some(t) if t == wanted => {}
            Some(t) => {
                let name = s.variable_info(r).map_or("", |v| v.name);
                return Err(rejected(format!(
                    "{function}: value reference {r} is '{name}', {} variable, not {}",
                    with_article(t.name()),
                    wanted.name()
                )));
            }
            None => {
                return Err(rejected(format!(
                    "{function}: unknown value reference {r} ({} has value references 0..{}, \
                     {time_vr} = time)",
                    s.model_identifier(),
                    time_vr
                )))
            }
        }
    }
    Ok(())
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3GetFloat64`.
pub unsafe fn get_float64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetFloat64";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        let out = slice_mut(values, nvr)?;
        check_types(s, F, vr, Fmi3Type::Float64, false)?;
        let time_vr = s.variable_count() as u32;
        if !vr.contains(&time_vr) {
            return s.get_real(vr, out);
        }
        let rows: Vec<u32> = vr.iter().copied().filter(|&r| r != time_vr).collect();
        let mut row_values = vec![0.0; rows.len()];
        s.get_real(&rows, &mut row_values)?;
        let mut next = row_values.into_iter();
        for (&r, slot) in vr.iter().zip(out.iter_mut()) {
            *slot = if r == time_vr {
                s.time()
            } else {
                next.next().unwrap_or(f64::NAN)
            };
        }
        Ok(())
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3SetFloat64`.
pub unsafe fn set_float64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetFloat64";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        let values = slice(values, nvr)?;
        check_types(s, F, vr, Fmi3Type::Float64, true)?;
        s.set_real(vr, values)
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3GetInt32`.
pub unsafe fn get_int32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetInt32";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        let out = slice_mut(values, nvr)?;
        check_types(s, F, vr, Fmi3Type::Int32, false)?;
        s.get_integer(vr, out)
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3SetInt32`.
pub unsafe fn set_int32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetInt32";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        let values = slice(values, nvr)?;
        check_types(s, F, vr, Fmi3Type::Int32, true)?;
        s.set_integer(vr, values)
    })
}

/// Enumerations (FMI 3.0 reads and writes them as Int64).
///
/// # Safety
/// Arguments as FMI 3.0 `fmi3GetInt64`.
pub unsafe fn get_int64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetInt64";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        let out = slice_mut(values, nvr)?;
        check_types(s, F, vr, Fmi3Type::Enumeration, false)?;
        let mut narrow = vec![0i32; nvr];
        s.get_integer(vr, &mut narrow)?;
        for (slot, x) in out.iter_mut().zip(narrow) {
            *slot = x.into();
        }
        Ok(())
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3SetInt64`.
pub unsafe fn set_int64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetInt64";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        let values = slice(values, nvr)?;
        check_types(s, F, vr, Fmi3Type::Enumeration, true)?;
        let mut narrow = Vec::with_capacity(nvr);
        for (&r, &x) in vr.iter().zip(values) {
            narrow.push(i32::try_from(x).map_err(|_| {
                let name = s.variable_info(r).map_or("", |v| v.name);
                rejected(format!(
                    "{F}: value {x} for '{name}' is not an item of its type"
                ))
            })?);
        }
        s.set_integer(vr, &narrow)
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3GetBoolean`.
pub unsafe fn get_boolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetBoolean";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        let out = slice_mut(values, nvr)?;
        check_types(s, F, vr, Fmi3Type::Boolean, false)?;
        let mut wide = vec![fmi2False; nvr];
        s.get_boolean(vr, &mut wide)?;
        for (slot, x) in out.iter_mut().zip(wide) {
            *slot = if x != fmi2False { fmi3True } else { fmi3False };
        }
        Ok(())
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3SetBoolean`.
pub unsafe fn set_boolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetBoolean";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        let values = slice(values, nvr)?;
        check_types(s, F, vr, Fmi3Type::Boolean, true)?;
        let wide: Vec<fmi2Boolean> = values
            .iter()
            .map(|&b| if b != fmi3False { fmi2True } else { fmi2False })
            .collect();
        s.set_boolean(vr, &wide)
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3GetString`.
pub unsafe fn get_string(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3String,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetString";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        let out = slice_mut(values, nvr)?;
        check_types(s, F, vr, Fmi3Type::String, false)?;
        s.get_string(vr, out)
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3SetString`.
pub unsafe fn set_string(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3String,
    n_values: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetString";
    guard(c, F, |s| {
        check_counts(F, nvr, n_values)?;
        let vr = slice(vr, nvr)?;
        check_types(s, F, vr, Fmi3Type::String, true)?;
        let values = abi::texts(F, values, nvr)?;
        s.set_string(vr, &values)
    })
}

/// The getters and setters of types this FMU declares no variable of (Float32, Int8..UInt64
/// except Enumerations as Int64, Binary, Clock): `nValueReferences = 0` is a valid no-op,
/// anything else is refused naming the variable and its real type.
///
/// # Safety
/// `vr` must point to `nvr` value references (or be anything if `nvr == 0`).
pub unsafe fn no_such_type(
    c: fmi3Instance,
    function: &'static str,
    type_name: &'static str,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    guard(c, function, |s| {
        let vr = slice(vr, nvr)?;
        let time_vr = s.variable_count() as u32;
        let Some(&r) = vr.first() else {
            return Ok(());
        };
        let what = if r == time_vr {
            "'time', a Float64 variable".to_string()
        } else if let Some(t) = s.fmi3_type(r) {
            let name = s.variable_info(r).map_or("", |v| v.name);
            format!("'{name}', {} variable", with_article(t.name()))
        } else {
            return Err(rejected(format!(
                "{function}: unknown value reference {r} (and this FMU has no {type_name} \
                 variables)"
            )));
        };
        Err(rejected(format!(
            "{function}: value reference {r} is {what}: this FMU has no {type_name} variables"
        )))
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3DoStep`.
#[allow(clippy::too_many_arguments)] // mirrors the C signature
pub unsafe fn do_step(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    guard(c, F, |s| {
        for (name, p) in [
            ("eventHandlingNeeded", event_handling_needed),
            ("terminateSimulation", terminate_simulation),
            ("earlyReturn", early_return),
        ] {
            if p.is_null() {
                return Err(rejected(format!("{F}: {name} is NULL")));
            }
        }
        if last_successful_time.is_null() {
            return Err(rejected(format!("{F}: lastSuccessfulTime is NULL")));
        }
        // No events, no request to stop, no early return: a step either completes or
        // fails, and on failure lastSuccessfulTime says where the instance still is.
        *event_handling_needed = fmi3False;
        *terminate_simulation = fmi3False;
        *early_return = fmi3False;
        *last_successful_time = s.time();
        let result = s.do_step(current_communication_point, communication_step_size);
        *last_successful_time = s.time();
        result
    })
}

/// Dependencies in Step Mode: an output depends on the inputs its table row names
/// (`ModelStructure/Output`); every other variable on none of the knowns.
fn dependencies(s: &dyn Slave, function: &str, vr: fmi3ValueReference) -> Outcome<Vec<u32>> {
    if vr == s.variable_count() as u32 {
        return Ok(Vec::new());
    }
    s.variable_info(vr).map(|v| v.depends_on).ok_or_else(|| {
        rejected(format!(
            "{function}: unknown value reference {vr} ({} has value references 0..{})",
            s.model_identifier(),
            s.variable_count()
        ))
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3GetNumberOfVariableDependencies`.
pub unsafe fn get_number_of_variable_dependencies(
    c: fmi3Instance,
    vr: fmi3ValueReference,
    n_dependencies: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3GetNumberOfVariableDependencies";
    guard(c, F, |s| {
        let n = dependencies(s, F, vr)?.len();
        write(n_dependencies, n)
    })
}

/// # Safety
/// Arguments as FMI 3.0 `fmi3GetVariableDependencies`.
pub unsafe fn get_variable_dependencies(
    c: fmi3Instance,
    dependent: fmi3ValueReference,
    element_indices_of_dependent: *mut usize,
    independents: *mut fmi3ValueReference,
    element_indices_of_independents: *mut usize,
    dependency_kinds: *mut fmi3DependencyKind,
    n_dependencies: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetVariableDependencies";
    guard(c, F, |s| {
        let deps = dependencies(s, F, dependent)?;
        if n_dependencies != deps.len() {
            return Err(rejected(format!(
                "{F}: nDependencies = {n_dependencies}, but value reference {dependent} has {} \
                 (ask fmi3GetNumberOfVariableDependencies)",
                deps.len()
            )));
        }
        let own = slice_mut(element_indices_of_dependent, deps.len())?;
        let others = slice_mut(independents, deps.len())?;
        let their = slice_mut(element_indices_of_independents, deps.len())?;
        let kinds = slice_mut(dependency_kinds, deps.len())?;
        for (i, &d) in deps.iter().enumerate() {
            // Element index 0 = the whole (scalar) variable.
            own[i] = 0;
            others[i] = d;
            their[i] = 0;
            kinds[i] = fmi3Dependent;
        }
        Ok(())
    })
}

/// # Safety
/// Arguments as FMI 3.0.
pub unsafe fn get_fmu_state(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    guard(c, "fmi3GetFMUState", |s| s.get_fmu_state(state))
}

/// # Safety
/// Arguments as FMI 3.0.
pub unsafe fn set_fmu_state(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    guard(c, "fmi3SetFMUState", |s| s.set_fmu_state(state))
}

/// # Safety
/// Arguments as FMI 3.0.
pub unsafe fn free_fmu_state(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    guard(c, "fmi3FreeFMUState", |s| s.free_fmu_state(state))
}

/// # Safety
/// Arguments as FMI 3.0.
pub unsafe fn serialized_fmu_state_size(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    abi::serialized_fmu_state_size(c, "fmi3SerializedFMUStateSize", state, size)
}

/// # Safety
/// Arguments as FMI 3.0.
pub unsafe fn serialize_fmu_state(
    c: fmi3Instance,
    state: fmi3FMUState,
    buffer: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    abi::serialize_fmu_state(
        c,
        "fmi3SerializeFMUState",
        "fmi3SerializedFMUStateSize",
        state,
        buffer,
        size,
    )
}

/// # Safety
/// Arguments as FMI 3.0.
pub unsafe fn deserialize_fmu_state(
    c: fmi3Instance,
    buffer: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    abi::deserialize_fmu_state(c, "fmi3DeserializeFMUState", buffer, size, state)
}

/// A function of an interface or capability this FMU does not declare.
///
/// # Safety
/// `c` as for FMI 3.0.
pub unsafe fn not_offered(c: fmi3Instance, function: &'static str, why: &str) -> fmi3Status {
    guard(c, function, |_| unsupported(function, why))
}

pub const NO_MODEL_EXCHANGE: &str = "Model Exchange is not offered: this is a Co-Simulation FMU";
pub const NO_EVENT_MODE: &str =
    "hasEventMode=\"false\": instantiated with eventModeUsed = false, the instance goes from \
     Initialization Mode straight to Step Mode";
pub const NO_CLOCKS: &str = "this FMU declares no clocks";
pub const NO_CONFIGURATION: &str = "this FMU declares no structural parameters";
pub const NO_SCHEDULED_EXECUTION: &str = "Scheduled Execution is not offered";
