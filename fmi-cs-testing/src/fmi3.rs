//! The FMI 3.0 side of the conformance suite: a minimal FMI 3.0 Co-Simulation importer and
//! the checks every model runs through the `fmi3*` C ABI of its built library, including
//! that the FMI 3.0 and FMI 2.0 ABIs of the same library give bit-identical trajectories.
//!
//! Called by [`crate::conformance`], so every model that runs the FMI 2.0 suite
//! runs this one too.
#![allow(clippy::not_unsafe_ptr_arg_deref)]

use crate as t2;
use crate::{Fixture, Table, Value};
use fmi_cs::types::*;
use model_description::{Causality, Fmi3Type, VarType};
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::Path;
use std::ptr::{null, null_mut};
use std::sync::Mutex;

#[derive(Default)]
pub struct Log {
    pub messages: Mutex<Vec<(fmi3Status, String, String)>>,
}

impl Log {
    pub fn texts(&self) -> String {
        std::mem::take(&mut *self.messages.lock().unwrap())
            .iter()
            .map(|(_, category, text)| format!("[{category}] {text}"))
            .collect::<Vec<_>>()
            .join("\n")
    }
}

unsafe extern "C" fn capture(
    environment: *mut c_void,
    status: fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        assert!(!p.is_null(), "logMessage called with a NULL string");
        CStr::from_ptr(p).to_string_lossy().into_owned()
    };
    let log = &*(environment as *const Log);
    log.messages
        .lock()
        .unwrap()
        .push((status, text(category), text(message)));
}

type Instantiate = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *const fmi3ValueReference,
    usize,
    fmi3InstanceEnvironment,
    Option<fmi3LogMessageCallback>,
    Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance;
type InstantiateMe = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3InstanceEnvironment,
    Option<fmi3LogMessageCallback>,
) -> fmi3Instance;
type Get<T> = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *mut T,
    usize,
) -> fmi3Status;
type Set<T> = unsafe extern "C" fn(
    fmi3Instance,
    *const fmi3ValueReference,
    usize,
    *const T,
    usize,
) -> fmi3Status;
type Simple = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;

/// The `fmi3*` functions of a loaded FMU library the suite calls.
#[allow(clippy::type_complexity)]
pub struct Library {
    _lib: libloading::Library,
    pub instantiate: Instantiate,
    pub instantiate_me: InstantiateMe,
    pub free_instance: unsafe extern "C" fn(fmi3Instance),
    pub set_debug_logging:
        unsafe extern "C" fn(fmi3Instance, fmi3Boolean, usize, *const fmi3String) -> fmi3Status,
    pub enter_initialization_mode:
        unsafe extern "C" fn(fmi3Instance, fmi3Boolean, f64, f64, fmi3Boolean, f64) -> fmi3Status,
    pub exit_initialization_mode: Simple,
    pub enter_event_mode: Simple,
    pub enter_step_mode: Simple,
    pub terminate: Simple,
    pub reset: Simple,
    pub get_float64: Get<f64>,
    pub set_float64: Set<f64>,
    pub get_float32: Get<f32>,
    pub get_int32: Get<i32>,
    pub set_int32: Set<i32>,
    pub set_uint64: Set<u64>,
    pub get_int64: Get<i64>,
    pub set_int64: Set<i64>,
    pub get_boolean: Get<fmi3Boolean>,
    pub set_boolean: Set<fmi3Boolean>,
    pub get_string: Get<fmi3String>,
    pub set_string: Set<fmi3String>,
    pub get_clock: unsafe extern "C" fn(
        fmi3Instance,
        *const fmi3ValueReference,
        usize,
        *mut fmi3Clock,
    ) -> fmi3Status,
    pub get_number_of_variable_dependencies:
        unsafe extern "C" fn(fmi3Instance, fmi3ValueReference, *mut usize) -> fmi3Status,
    pub get_variable_dependencies: unsafe extern "C" fn(
        fmi3Instance,
        fmi3ValueReference,
        *mut usize,
        *mut fmi3ValueReference,
        *mut usize,
        *mut fmi3DependencyKind,
        usize,
    ) -> fmi3Status,
    pub get_fmu_state: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status,
    pub set_fmu_state: unsafe extern "C" fn(fmi3Instance, fmi3FMUState) -> fmi3Status,
    pub free_fmu_state: unsafe extern "C" fn(fmi3Instance, *mut fmi3FMUState) -> fmi3Status,
    pub serialized_size: unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut usize) -> fmi3Status,
    pub serialize:
        unsafe extern "C" fn(fmi3Instance, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status,
    pub deserialize:
        unsafe extern "C" fn(fmi3Instance, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status,
    pub do_step: unsafe extern "C" fn(
        fmi3Instance,
        f64,
        f64,
        fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut fmi3Boolean,
        *mut f64,
    ) -> fmi3Status,
    pub set_time: unsafe extern "C" fn(fmi3Instance, f64) -> fmi3Status,
}

impl Library {
    /// # Safety
    /// `path` must be an FMU library built from this workspace.
    pub unsafe fn load(path: &Path) -> Library {
        let lib = libloading::Library::new(path)
            .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
        for name in fmi_cs::FMI3_FUNCTIONS {
            let symbol = format!("{name}\0");
            lib.get::<*const c_void>(symbol.as_bytes())
                .unwrap_or_else(|_| panic!("{} does not export {name}", path.display()));
        }
        macro_rules! f {
            ($name:literal) => {
                *lib.get(concat!($name, "\0").as_bytes()).unwrap()
            };
        }
        Library {
            instantiate: f!("fmi3InstantiateCoSimulation"),
            instantiate_me: f!("fmi3InstantiateModelExchange"),
            free_instance: f!("fmi3FreeInstance"),
            set_debug_logging: f!("fmi3SetDebugLogging"),
            enter_initialization_mode: f!("fmi3EnterInitializationMode"),
            exit_initialization_mode: f!("fmi3ExitInitializationMode"),
            enter_event_mode: f!("fmi3EnterEventMode"),
            enter_step_mode: f!("fmi3EnterStepMode"),
            terminate: f!("fmi3Terminate"),
            reset: f!("fmi3Reset"),
            get_float64: f!("fmi3GetFloat64"),
            set_float64: f!("fmi3SetFloat64"),
            get_float32: f!("fmi3GetFloat32"),
            get_int32: f!("fmi3GetInt32"),
            set_int32: f!("fmi3SetInt32"),
            set_uint64: f!("fmi3SetUInt64"),
            get_int64: f!("fmi3GetInt64"),
            set_int64: f!("fmi3SetInt64"),
            get_boolean: f!("fmi3GetBoolean"),
            set_boolean: f!("fmi3SetBoolean"),
            get_string: f!("fmi3GetString"),
            set_string: f!("fmi3SetString"),
            get_clock: f!("fmi3GetClock"),
            get_number_of_variable_dependencies: f!("fmi3GetNumberOfVariableDependencies"),
            get_variable_dependencies: f!("fmi3GetVariableDependencies"),
            get_fmu_state: f!("fmi3GetFMUState"),
            set_fmu_state: f!("fmi3SetFMUState"),
            free_fmu_state: f!("fmi3FreeFMUState"),
            serialized_size: f!("fmi3SerializedFMUStateSize"),
            serialize: f!("fmi3SerializeFMUState"),
            deserialize: f!("fmi3DeserializeFMUState"),
            do_step: f!("fmi3DoStep"),
            set_time: f!("fmi3SetTime"),
            _lib: lib,
        }
    }
}

/// One live FMI 3.0 instance, with its log.
pub struct Instance<'a> {
    pub lib: &'a Library,
    pub c: fmi3Instance,
    pub log: Box<Log>,
}

/// What `fmi3DoStep` reported besides its status.
#[derive(Debug, PartialEq)]
pub struct Step {
    pub status: fmi3Status,
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

impl<'a> Instance<'a> {
    /// `None` when the FMU refused; the log of the attempt either way.
    pub fn try_new(
        lib: &'a Library,
        name: &str,
        token: &str,
        event_mode_used: bool,
        required: &[u32],
    ) -> (Option<Self>, String) {
        let log = Box::<Log>::default();
        let name = CString::new(name).unwrap();
        let token = CString::new(token).unwrap();
        // SAFETY: valid FMI 3.0 arguments; the log outlives the instance.
        let c = unsafe {
            (lib.instantiate)(
                name.as_ptr(),
                token.as_ptr(),
                c"/tmp/fmu/resources/".as_ptr(),
                fmi3False,
                fmi3True,
                event_mode_used as fmi3Boolean,
                fmi3False,
                required.as_ptr(),
                required.len(),
                &*log as *const Log as *mut c_void,
                Some(capture),
                None,
            )
        };
        let texts = log.texts();
        if c.is_null() {
            (None, texts)
        } else {
            (Some(Instance { lib, c, log }), texts)
        }
    }

    pub fn new(lib: &'a Library, token: &str) -> Self {
        let (inst, texts) = Self::try_new(lib, "instance3", token, false, &[]);
        inst.unwrap_or_else(|| panic!("fmi3InstantiateCoSimulation refused: {texts}"))
    }

    pub fn enter_init(&self, start: f64, stop: Option<f64>) -> fmi3Status {
        unsafe {
            (self.lib.enter_initialization_mode)(
                self.c,
                fmi3False,
                0.0,
                start,
                stop.is_some() as fmi3Boolean,
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn exit_init(&self) -> fmi3Status {
        unsafe { (self.lib.exit_initialization_mode)(self.c) }
    }

    pub fn initialize(&self) {
        assert_eq!(self.enter_init(0.0, None), fmi3OK, "{}", self.log.texts());
        assert_eq!(self.exit_init(), fmi3OK, "{}", self.log.texts());
    }

    pub fn step(&self, t: f64, h: f64) -> Step {
        let (mut event, mut stop, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        let status = unsafe {
            (self.lib.do_step)(
                self.c, t, h, fmi3True, &mut event, &mut stop, &mut early, &mut last,
            )
        };
        Step {
            status,
            event_handling_needed: event != 0,
            terminate_simulation: stop != 0,
            early_return: early != 0,
            last_successful_time: last,
        }
    }

    pub fn get_float64(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe {
            (self.lib.get_float64)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        (s, out)
    }

    pub fn set_float64(&self, vrs: &[u32], values: &[f64]) -> fmi3Status {
        unsafe {
            (self.lib.set_float64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    pub fn set_value(&self, table: &Table, name: &str, value: &Value) -> fmi3Status {
        let r = table.vr(name);
        unsafe {
            match value {
                Value::Real(x) => self.set_float64(&[r], &[*x]),
                Value::Integer(x) if table.vars[r as usize].fmi3_type == Fmi3Type::Enumeration => {
                    (self.lib.set_int64)(self.c, &r, 1, &i64::from(*x), 1)
                }
                Value::Integer(x) => (self.lib.set_int32)(self.c, &r, 1, x, 1),
                Value::Boolean(x) => (self.lib.set_boolean)(self.c, &r, 1, &(*x as u8), 1),
                Value::String(x) => {
                    let s = CString::new(*x).unwrap();
                    (self.lib.set_string)(self.c, &r, 1, &s.as_ptr(), 1)
                }
            }
        }
    }

    pub fn get_state(&self) -> fmi3FMUState {
        let mut state: fmi3FMUState = null_mut();
        assert_eq!(
            unsafe { (self.lib.get_fmu_state)(self.c, &mut state) },
            fmi3OK,
            "{}",
            self.log.texts()
        );
        state
    }

    pub fn serialize(&self, state: fmi3FMUState) -> Vec<u8> {
        let mut size = 0usize;
        assert_eq!(
            unsafe { (self.lib.serialized_size)(self.c, state, &mut size) },
            fmi3OK
        );
        let mut buf = vec![0u8; size];
        assert_eq!(
            unsafe { (self.lib.serialize)(self.c, state, buf.as_mut_ptr(), size) },
            fmi3OK
        );
        buf
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe { (self.lib.free_instance)(self.c) }
    }
}

#[track_caller]
fn expect_error(inst: &Instance, status: fmi3Status, needle: &str) {
    let texts = inst.log.texts();
    assert_eq!(
        status, fmi3Error,
        "expected fmi3Error mentioning '{needle}', log: {texts}"
    );
    assert!(
        texts.contains(needle),
        "log should mention '{needle}', got: {texts}"
    );
}

fn ready<'a>(table: &Table, lib: &'a Library, fixture: &Fixture) -> Instance<'a> {
    let inst = Instance::new(lib, &table.token);
    for (name, value) in &fixture.setup {
        assert_eq!(
            inst.set_value(table, name, value),
            fmi3OK,
            "setting {name}: {}",
            inst.log.texts()
        );
    }
    inst.initialize();
    inst
}

/// Every Real output after each of `steps` steps of `h` from `t0`, inputs driven by the
/// fixture: the FMI 3.0 twin of [`t2::trajectory`].
pub fn trajectory(
    table: &Table,
    inst: &Instance,
    fixture: &Fixture,
    t0: f64,
    steps: usize,
    h: f64,
) -> Vec<f64> {
    let outputs = table.real_outputs();
    let time_vr = table.time_vr;
    let mut out = Vec::with_capacity(steps * outputs.len());
    let mut t = t0;
    for _ in 0..steps {
        for (name, f) in &fixture.inputs {
            assert_eq!(
                inst.set_float64(&[table.vr(name)], &[f(t)]),
                fmi3OK,
                "{}",
                inst.log.texts()
            );
        }
        let step = inst.step(t, h);
        assert_eq!(step.status, fmi3OK, "{}", inst.log.texts());
        t += h;
        assert_eq!(step.last_successful_time, t);
        let (s, y) = inst.get_float64(&outputs);
        assert_eq!(s, fmi3OK, "{}", inst.log.texts());
        out.extend(y);
        let (_, now) = inst.get_float64(&[time_vr]);
        assert_eq!(
            now[0], t,
            "the independent variable 'time' follows the steps"
        );
    }
    out
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The whole FMI 3.0 suite for one model of a library (at `path`).
pub fn conformance(table: &Table, path: &Path, lib2: &t2::Library, fixture: &Fixture) {
    // SAFETY: the library under test, built from this workspace.
    let lib = unsafe { Library::load(path) };
    instantiation(table, &lib);
    same_physics_as_fmi2(table, &lib, lib2, fixture);
    bad_values(table, &lib, fixture);
    steps_and_states(table, &lib, fixture);
    fmu_state(table, &lib, lib2, fixture);
    dependencies(table, &lib, fixture);
    not_offered(table, &lib, fixture);
}

fn instantiation(table: &Table, lib: &Library) {
    let tok = table.token.as_str();
    let (inst, log) = Instance::try_new(
        lib,
        "x",
        "{00000000-0000-0000-0000-000000000000}",
        false,
        &[],
    );
    assert!(
        inst.is_none() && log.contains("instantiationToken") && log.contains("does not match"),
        "{log}"
    );
    // The FMI 2.0 GUID is a different interface description: refused as a token.
    let (inst, log) = Instance::try_new(lib, "x", &table.guid, false, &[]);
    assert!(inst.is_none(), "{log}");
    let (inst, log) = Instance::try_new(lib, "", tok, false, &[]);
    assert!(inst.is_none() && log.contains("instanceName"), "{log}");
    let (inst, log) = Instance::try_new(lib, "x", tok, true, &[]);
    assert!(inst.is_none() && log.contains("eventModeUsed"), "{log}");
    let (inst, log) = Instance::try_new(lib, "x", tok, false, &[0]);
    assert!(
        inst.is_none() && log.contains("requiredIntermediateVariables"),
        "{log}"
    );
    // Model Exchange is not offered, and says so.
    let log = Box::<Log>::default();
    let name = CString::new("me").unwrap();
    let t = CString::new(tok).unwrap();
    let me = unsafe {
        (lib.instantiate_me)(
            name.as_ptr(),
            t.as_ptr(),
            null(),
            0,
            0,
            &*log as *const Log as *mut c_void,
            Some(capture),
        )
    };
    assert!(me.is_null());
    assert!(log.texts().contains("Co-Simulation only"));
    // A NULL logMessage is allowed by FMI 3.0.
    let c = unsafe {
        (lib.instantiate)(
            name.as_ptr(),
            t.as_ptr(),
            null(),
            0,
            0,
            0,
            0,
            null(),
            0,
            null_mut(),
            None,
            None,
        )
    };
    assert!(!c.is_null());
    unsafe { (lib.free_instance)(c) };
    // NULL instances are refused, not dereferenced.
    assert_eq!(unsafe { (lib.reset)(null_mut()) }, fmi3Error);
    unsafe { (lib.free_instance)(null_mut()) };
    // Messages carry the instance name (FMI 3.0's logger has no argument for it).
    let inst = Instance::new(lib, tok);
    expect_error(
        &inst,
        inst.step(0.0, 1e-3).status,
        "[instance3] fmi3DoStep: illegal call sequence",
    );
}

fn same_physics_as_fmi2(table: &Table, lib: &Library, lib2: &t2::Library, fixture: &Fixture) {
    let inst2 = t2::Instance::new(lib2, &table.guid);
    for (name, value) in &fixture.setup {
        assert_eq!(t2::set_value(table, &inst2, name, value), fmi2OK);
    }
    inst2.initialize();
    let via2 = t2::trajectory(table, &inst2, fixture, 0.0, 300, 1e-3);
    let inst3 = ready(table, lib, fixture);
    let via3 = trajectory(table, &inst3, fixture, 0.0, 300, 1e-3);
    assert_eq!(
        bits(&via2),
        bits(&via3),
        "{}: FMI 2.0 and FMI 3.0 trajectories differ",
        table.identifier
    );
    // Every other type reads the same through both ABIs.
    for (i, v) in table.vars.iter().enumerate() {
        let r = i as u32;
        match v.var_type {
            VarType::Integer if v.fmi3_type == Fmi3Type::Int32 => {
                let (mut a, mut b) = (0i32, 1i32);
                unsafe {
                    assert_eq!((lib2.get_integer)(inst2.c, &r, 1, &mut a), fmi2OK);
                    assert_eq!((lib.get_int32)(inst3.c, &r, 1, &mut b, 1), fmi3OK);
                }
                assert_eq!(a, b, "{}", v.name);
            }
            VarType::Integer => {
                // A selector: Integer in FMI 2.0, Enumeration (read as Int64) in FMI 3.0.
                let (mut a, mut b) = (0i32, 0i64);
                unsafe {
                    assert_eq!((lib2.get_integer)(inst2.c, &r, 1, &mut a), fmi2OK);
                    assert_eq!((lib.get_int64)(inst3.c, &r, 1, &mut b, 1), fmi3OK);
                }
                assert_eq!(i64::from(a), b, "{}", v.name);
                let mut k = 0i32;
                expect_error(
                    &inst3,
                    unsafe { (lib.get_int32)(inst3.c, &r, 1, &mut k, 1) },
                    "an Enumeration variable, not Int32",
                );
            }
            VarType::Boolean => {
                let (mut a, mut b) = (0i32, 7u8);
                unsafe {
                    assert_eq!((lib2.get_boolean)(inst2.c, &r, 1, &mut a), fmi2OK);
                    assert_eq!((lib.get_boolean)(inst3.c, &r, 1, &mut b, 1), fmi3OK);
                }
                assert!(b <= 1, "fmi3Boolean is 0 or 1");
                assert_eq!(a != 0, b != 0, "{}", v.name);
            }
            VarType::String => {
                let (_, a) = inst2.get_string(r);
                let mut p: fmi3String = null();
                assert_eq!(
                    unsafe { (lib.get_string)(inst3.c, &r, 1, &mut p, 1) },
                    fmi3OK
                );
                let b = unsafe { CStr::from_ptr(p) }.to_string_lossy();
                assert_eq!(a, b, "{}", v.name);
            }
            _ => {}
        }
    }
}

fn bad_values(table: &Table, lib: &Library, fixture: &Fixture) {
    let inst = ready(table, lib, fixture);
    let n = table.vars.len() as u32;
    let time_vr = table.time_vr;
    expect_error(
        &inst,
        inst.get_float64(&[n + 7]).0,
        "unknown value reference",
    );
    expect_error(&inst, inst.set_float64(&[time_vr], &[1.0]), "'time'");
    // nValues must match nValueReferences for scalars.
    let mut two = [0.0; 2];
    expect_error(
        &inst,
        unsafe { (lib.get_float64)(inst.c, &time_vr, 1, two.as_mut_ptr(), 2) },
        "nValues",
    );
    // nValueReferences = 0 with NULL arrays is a valid no-op.
    assert_eq!(
        unsafe { (lib.get_float64)(inst.c, null(), 0, null_mut(), 0) },
        fmi3OK
    );
    // Types this FMU has no variables of: a clear error naming the variable.
    let first = table.vars[0].name;
    let mut f = 0f32;
    expect_error(
        &inst,
        unsafe { (lib.get_float32)(inst.c, &0, 1, &mut f, 1) },
        &format!("'{first}'"),
    );
    expect_error(
        &inst,
        unsafe { (lib.set_uint64)(inst.c, &0, 1, &5, 1) },
        "no UInt64 variables",
    );
    let mut clock = 0u8;
    expect_error(
        &inst,
        unsafe { (lib.get_clock)(inst.c, &time_vr, 1, &mut clock) },
        "no Clock variables",
    );
    for (i, v) in table.vars.iter().enumerate() {
        let r = i as u32;
        match (v.var_type, v.causality) {
            (VarType::Real, Causality::Input) => {
                // A rejected set changes nothing, not even the valid values beside it.
                let (_, before) = inst.get_float64(&[r]);
                expect_error(
                    &inst,
                    inst.set_float64(&[r, r], &[before[0] + 1.0, f64::NAN]),
                    v.name,
                );
                let (_, after) = inst.get_float64(&[r]);
                assert_eq!(bits(&before), bits(&after), "{}", v.name);
                let mut k = 0i32;
                expect_error(
                    &inst,
                    unsafe { (lib.get_int32)(inst.c, &r, 1, &mut k, 1) },
                    &format!("'{}', a Float64 variable, not Int32", v.name),
                );
            }
            (VarType::Real, Causality::Output) => {
                expect_error(&inst, inst.set_float64(&[r], &[0.0]), v.name);
            }
            (VarType::Integer, _) => {
                expect_error(&inst, inst.get_float64(&[r]).0, v.name);
            }
            _ => {}
        }
    }
    // Before initialization, a parameter's range is checked as in FMI 2.0; an Enumeration
    // value must be one of its items (Int64 values beyond Int32 included).
    let fresh = Instance::new(lib, &table.token);
    for (i, v) in table.vars.iter().enumerate() {
        if let Some(sel) = v.selector {
            let r = i as u32;
            for bad in [0i64, sel.items.len() as i64 + 1, i64::from(i32::MAX) + 1] {
                expect_error(
                    &fresh,
                    unsafe { (lib.set_int64)(fresh.c, &r, 1, &bad, 1) },
                    v.name,
                );
            }
            assert_eq!(
                unsafe { (lib.set_int64)(fresh.c, &r, 1, &(sel.items.len() as i64), 1) },
                fmi3OK,
                "{}",
                fresh.log.texts()
            );
        }
    }
    drop(fresh);
    let fresh = Instance::new(lib, &table.token);
    for (i, v) in table.vars.iter().enumerate() {
        if let (VarType::Real, Causality::Parameter) = (v.var_type, v.causality) {
            if let Some(hi) = v.max {
                expect_error(
                    &fresh,
                    fresh.set_float64(&[i as u32], &[hi + 1.0 + hi.abs()]),
                    v.name,
                );
            }
            expect_error(&fresh, fresh.set_float64(&[i as u32], &[f64::NAN]), v.name);
        }
    }
    fresh.initialize();
    assert_eq!(fresh.step(0.0, 1e-3).status, fmi3OK);
}

fn steps_and_states(table: &Table, lib: &Library, fixture: &Fixture) {
    let inst = Instance::new(lib, &table.token);
    expect_error(&inst, inst.step(0.0, 1e-3).status, "illegal call sequence");
    expect_error(&inst, inst.exit_init(), "illegal call sequence");
    drop(inst);

    let inst = ready(table, lib, fixture);
    expect_error(&inst, inst.enter_init(0.0, None), "illegal call sequence");
    let step = inst.step(0.0, 0.02);
    assert_eq!(
        step,
        Step {
            status: fmi3OK,
            event_handling_needed: false,
            terminate_simulation: false,
            early_return: false,
            last_successful_time: 0.02,
        }
    );
    expect_error(&inst, inst.step(0.02, 0.0).status, "communicationStepSize");
    let bad = inst.step(0.5, 1e-3);
    expect_error(&inst, bad.status, "fmi3DoStep: currentCommunicationPoint");
    assert_eq!(
        bad.last_successful_time, 0.02,
        "a refused step says where the instance is"
    );
    // NULL out-arguments are refused before anything happens.
    let (mut a, mut b, mut c) = (0u8, 0u8, 0u8);
    let s = unsafe { (lib.do_step)(inst.c, 0.02, 1e-3, 1, &mut a, &mut b, &mut c, null_mut()) };
    expect_error(&inst, s, "lastSuccessfulTime");
    assert_eq!(inst.step(0.02, 1e-3).last_successful_time, 0.021);

    // A stop time given to fmi3EnterInitializationMode is enforced.
    let stopped = Instance::new(lib, &table.token);
    for (name, value) in &fixture.setup {
        stopped.set_value(table, name, value);
    }
    assert_eq!(stopped.enter_init(0.0, Some(0.01)), fmi3OK);
    assert_eq!(stopped.exit_init(), fmi3OK, "{}", stopped.log.texts());
    assert_eq!(stopped.step(0.0, 0.01).status, fmi3OK);
    expect_error(&stopped, stopped.step(0.01, 1e-3).status, "stopTime");

    // Terminate, then only reset brings it back; reset restores Instantiated.
    assert_eq!(unsafe { (lib.terminate)(inst.c) }, fmi3OK);
    expect_error(
        &inst,
        inst.step(0.021, 1e-3).status,
        "illegal call sequence",
    );
    assert_eq!(unsafe { (lib.reset)(inst.c) }, fmi3OK);
    for (name, value) in &fixture.setup {
        inst.set_value(table, name, value);
    }
    inst.initialize();
    assert_eq!(inst.step(0.0, 1e-3).status, fmi3OK);

    // A model refusing its parameters puts the instance into the Error state.
    if let Some((name, value)) = &fixture.refused_by_initialize {
        // On top of the fixture's setup, as in the FMI 2.0 suite (the refused value may be
        // one the set-up profile uses).
        let broken = Instance::new(lib, &table.token);
        for (n, v) in fixture.setup.iter().chain([(*name, value.clone())].iter()) {
            assert_eq!(
                broken.set_value(table, n, v),
                fmi3OK,
                "{}",
                broken.log.texts()
            );
        }
        assert_eq!(broken.enter_init(0.0, None), fmi3OK);
        expect_error(&broken, broken.exit_init(), name);
        expect_error(
            &broken,
            broken.step(0.0, 1e-3).status,
            "illegal call sequence",
        );
        assert_eq!(unsafe { (lib.reset)(broken.c) }, fmi3OK);
        broken.initialize();
    }
}

fn fmu_state(table: &Table, lib: &Library, lib2: &t2::Library, fixture: &Fixture) {
    let h = 1e-3;
    let inst = ready(table, lib, fixture);
    let _ = trajectory(table, &inst, fixture, 0.0, 50, h);
    let saved = inst.get_state();
    let first = trajectory(table, &inst, fixture, 50.0 * h, 100, h);
    assert_eq!(unsafe { (lib.set_fmu_state)(inst.c, saved) }, fmi3OK);
    let again = trajectory(table, &inst, fixture, 50.0 * h, 100, h);
    assert_eq!(
        bits(&first),
        bits(&again),
        "save/step/restore/step must be bit-identical"
    );

    // Serialized through FMI 3.0, restored into a second FMI 3.0 instance...
    let bytes = inst.serialize(saved);
    let other = ready(table, lib, fixture);
    let mut restored: fmi3FMUState = null_mut();
    assert_eq!(
        unsafe { (lib.deserialize)(other.c, bytes.as_ptr(), bytes.len(), &mut restored) },
        fmi3OK,
        "{}",
        other.log.texts()
    );
    assert_eq!(unsafe { (lib.set_fmu_state)(other.c, restored) }, fmi3OK);
    assert_eq!(
        bits(&first),
        bits(&trajectory(table, &other, fixture, 50.0 * h, 100, h))
    );
    assert_eq!(
        unsafe { (lib.free_fmu_state)(other.c, &mut restored) },
        fmi3OK
    );
    assert!(restored.is_null());

    // ...and into an FMI 2.0 instance of the same library: one core, one state format.
    let inst2 = t2::Instance::new(lib2, &table.guid);
    inst2.initialize();
    let (s, state2) = inst2.deserialize(&bytes);
    assert_eq!(s, fmi2OK, "{}", inst2.log.texts());
    assert_eq!(inst2.set_state(state2), fmi2OK);
    assert_eq!(
        bits(&first),
        bits(&t2::trajectory(table, &inst2, fixture, 50.0 * h, 100, h))
    );
    inst2.free_state(state2);

    // Damaged buffers are refused with FMI 3.0's names.
    let mut flipped = bytes.clone();
    let mid = flipped.len() - 20;
    flipped[mid] ^= 0x40;
    let mut p: fmi3FMUState = null_mut();
    expect_error(
        &inst,
        unsafe { (lib.deserialize)(inst.c, flipped.as_ptr(), flipped.len(), &mut p) },
        "fmi3DeserializeFMUState: serialized FMU state refused",
    );
    let mut small = [0u8; 4];
    expect_error(
        &inst,
        unsafe { (lib.serialize)(inst.c, saved, small.as_mut_ptr(), 4) },
        "fmi3SerializedFMUStateSize",
    );
    let mut saved = saved;
    assert_eq!(unsafe { (lib.free_fmu_state)(inst.c, &mut saved) }, fmi3OK);
}

fn dependencies(table: &Table, lib: &Library, fixture: &Fixture) {
    let inst = ready(table, lib, fixture);
    for (i, v) in table.vars.iter().enumerate() {
        let r = i as u32;
        let mut n = usize::MAX;
        assert_eq!(
            unsafe { (lib.get_number_of_variable_dependencies)(inst.c, r, &mut n) },
            fmi3OK
        );
        let want: Vec<u32> = v.depends_on.iter().map(|d| table.vr(d)).collect();
        assert_eq!(n, want.len(), "{}", v.name);
        let mut own = vec![9usize; n];
        let mut independents = vec![u32::MAX; n];
        let mut theirs = vec![9usize; n];
        let mut kinds = vec![-1; n];
        assert_eq!(
            unsafe {
                (lib.get_variable_dependencies)(
                    inst.c,
                    r,
                    own.as_mut_ptr(),
                    independents.as_mut_ptr(),
                    theirs.as_mut_ptr(),
                    kinds.as_mut_ptr(),
                    n,
                )
            },
            fmi3OK
        );
        assert_eq!(independents, want, "{}", v.name);
        assert!(own.iter().chain(&theirs).all(|&e| e == 0));
        assert!(kinds.iter().all(|&k| k == fmi3Dependent));
        if !want.is_empty() {
            expect_error(
                &inst,
                unsafe {
                    (lib.get_variable_dependencies)(
                        inst.c,
                        r,
                        own.as_mut_ptr(),
                        independents.as_mut_ptr(),
                        theirs.as_mut_ptr(),
                        kinds.as_mut_ptr(),
                        n - 1,
                    )
                },
                "nDependencies",
            );
        }
    }
    let mut n = 0;
    expect_error(
        &inst,
        unsafe { (lib.get_number_of_variable_dependencies)(inst.c, 99_999, &mut n) },
        "unknown value reference",
    );
}

fn not_offered(table: &Table, lib: &Library, fixture: &Fixture) {
    let inst = ready(table, lib, fixture);
    expect_error(
        &inst,
        unsafe { (lib.enter_event_mode)(inst.c) },
        "not supported",
    );
    expect_error(
        &inst,
        unsafe { (lib.enter_step_mode)(inst.c) },
        "hasEventMode",
    );
    expect_error(
        &inst,
        unsafe { (lib.set_time)(inst.c, 0.0) },
        "Model Exchange",
    );
    // None of it changed the instance.
    assert_eq!(inst.step(0.0, 1e-3).status, fmi3OK, "{}", inst.log.texts());
    // Logging categories as declared; an unknown one is refused.
    let cats = [CString::new("logNoSuchCategory").unwrap()];
    let ptrs: Vec<_> = cats.iter().map(|c| c.as_ptr()).collect();
    expect_error(
        &inst,
        unsafe { (lib.set_debug_logging)(inst.c, 1, 1, ptrs.as_ptr()) },
        "unknown log category",
    );
    let events = [CString::new("logEvents").unwrap()];
    let ptrs: Vec<_> = events.iter().map(|c| c.as_ptr()).collect();
    assert_eq!(
        unsafe { (lib.set_debug_logging)(inst.c, 1, 1, ptrs.as_ptr()) },
        fmi3OK
    );
}
