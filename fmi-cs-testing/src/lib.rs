//! A minimal FMI 2.0 CS importer for tests, and a conformance suite every FMU crate runs on
//! each of its models through the real C ABI of its built library (FMI 2.0 here, then FMI
//! 3.0 in [`fmi3`]).
//!
//! A dev-dependency of the FMU crates only, so the shipped libraries never contain it.
// FMU states are opaque tokens the FMU hands out; passing them back is the point.
#![allow(clippy::not_unsafe_ptr_arg_deref)]

pub mod allocations;
pub mod fmi3;
mod table;

pub use table::{ForgedStates, Row, Table};

use fmi_cs::types::*;
use fmi_cs::Model;
use model_description::{Causality, VarType, Variability};
use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Every message an instance sent to its logger.
#[derive(Default)]
pub struct Log {
    pub messages: Mutex<Vec<Message>>,
}

#[derive(Debug, Clone)]
pub struct Message {
    pub environment: usize,
    pub instance: String,
    pub status: fmi2Status,
    pub category: String,
    pub text: String,
}

impl Log {
    pub fn take(&self) -> Vec<Message> {
        std::mem::take(&mut *self.messages.lock().unwrap())
    }

    pub fn texts(&self) -> String {
        self.take()
            .iter()
            .map(|m| m.text.clone())
            .collect::<Vec<_>>()
            .join("\n")
    }
}

/// The logger as importers written in C declare it. Our FMUs pre-format the message, so
/// no variadic arguments follow; declaring none here is what FMPy's ctypes logger does too.
unsafe extern "C" fn capture(
    environment: *mut c_void,
    instance: *const c_char,
    status: fmi2Status,
    category: *const c_char,
    message: *const c_char,
) {
    let text = |p: *const c_char| {
        assert!(!p.is_null(), "logger called with a NULL string");
        CStr::from_ptr(p).to_string_lossy().into_owned()
    };
    let log = &*(environment as *const Log);
    log.messages.lock().unwrap().push(Message {
        environment: environment as usize,
        instance: text(instance),
        status,
        category: text(category),
        // Undo the '%' escaping a printf-style logger would undo.
        text: text(message).replace("%%", "%"),
    });
}

type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;

/// The exported functions of a loaded FMU library.
#[allow(clippy::type_complexity)]
pub struct Library {
    pub path: PathBuf,
    _lib: libloading::Library,
    pub instantiate: Instantiate,
    pub free_instance: unsafe extern "C" fn(fmi2Component),
    pub set_debug_logging:
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status,
    pub setup_experiment:
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status,
    pub enter_initialization_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub exit_initialization_mode: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub terminate: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub reset: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub get_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status,
    pub get_integer: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status,
    pub get_boolean: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status,
    pub get_string:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut fmi2String) -> fmi2Status,
    pub set_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status,
    pub set_integer:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status,
    pub set_boolean:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status,
    pub set_string:
        unsafe extern "C" fn(fmi2Component, *const u32, usize, *const fmi2String) -> fmi2Status,
    pub get_fmu_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub set_fmu_state: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status,
    pub free_fmu_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub serialized_size:
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status,
    pub serialize:
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status,
    pub deserialize: unsafe extern "C" fn(
        fmi2Component,
        *const fmi2Byte,
        usize,
        *mut fmi2FMUstate,
    ) -> fmi2Status,
    pub do_step: unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status,
    pub cancel_step: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    pub get_status:
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Status) -> fmi2Status,
    pub get_real_status:
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut f64) -> fmi2Status,
    pub get_boolean_status:
        unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status,
}

impl Library {
    /// # Safety
    /// `path` must be an FMU library built from this workspace.
    pub unsafe fn load(path: &Path) -> Library {
        let lib = libloading::Library::new(path)
            .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()));
        for name in fmi_cs::FMI2_CS_FUNCTIONS {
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
            path: path.to_path_buf(),
            instantiate: f!("fmi2Instantiate"),
            free_instance: f!("fmi2FreeInstance"),
            set_debug_logging: f!("fmi2SetDebugLogging"),
            setup_experiment: f!("fmi2SetupExperiment"),
            enter_initialization_mode: f!("fmi2EnterInitializationMode"),
            exit_initialization_mode: f!("fmi2ExitInitializationMode"),
            terminate: f!("fmi2Terminate"),
            reset: f!("fmi2Reset"),
            get_real: f!("fmi2GetReal"),
            get_integer: f!("fmi2GetInteger"),
            get_boolean: f!("fmi2GetBoolean"),
            get_string: f!("fmi2GetString"),
            set_real: f!("fmi2SetReal"),
            set_integer: f!("fmi2SetInteger"),
            set_boolean: f!("fmi2SetBoolean"),
            set_string: f!("fmi2SetString"),
            get_fmu_state: f!("fmi2GetFMUstate"),
            set_fmu_state: f!("fmi2SetFMUstate"),
            free_fmu_state: f!("fmi2FreeFMUstate"),
            serialized_size: f!("fmi2SerializedFMUstateSize"),
            serialize: f!("fmi2SerializeFMUstate"),
            deserialize: f!("fmi2DeSerializeFMUstate"),
            do_step: f!("fmi2DoStep"),
            cancel_step: f!("fmi2CancelStep"),
            get_status: f!("fmi2GetStatus"),
            get_real_status: f!("fmi2GetRealStatus"),
            get_boolean_status: f!("fmi2GetBooleanStatus"),
            _lib: lib,
        }
    }
}

/// The library the conformance tests load: by default the one cargo built beside the test
/// executable (`target/<profile>/deps/`); with `FMI_CS_TEST_LIBRARY_DIR` set, the file of
/// that name in that directory, so the tests run against the binaries shipped in `dist/`
/// (for another platform too: a Windows test executable under Wine loads the shipped DLL).
pub fn built_library(crate_lib_name: &str) -> PathBuf {
    use std::env::consts::{DLL_PREFIX, DLL_SUFFIX};
    let file = format!("{DLL_PREFIX}{crate_lib_name}{DLL_SUFFIX}");
    if let Some(dir) = std::env::var_os("FMI_CS_TEST_LIBRARY_DIR") {
        let path = PathBuf::from(dir).join(&file);
        assert!(path.exists(), "{} does not exist", path.display());
        return path;
    }
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe.parent().expect("deps directory");
    // Test binaries live in deps/ beside the library; examples live in examples/, and
    // the copy in deps/ is the one their build refreshes (target/<profile>/ holds a copy
    // only a `cargo build -p <crate>` updates, which may be stale).
    let profile = deps.parent().unwrap();
    [
        deps.join(&file),
        profile.join("deps").join(&file),
        profile.join(&file),
    ]
    .into_iter()
    .find(|p| p.exists())
    .unwrap_or_else(|| panic!("{file} not found next to {}", exe.display()))
}

/// One live instance, with its log.
pub struct Instance<'a> {
    pub lib: &'a Library,
    pub c: fmi2Component,
    pub log: Box<Log>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

fn callbacks(log: &Log) -> Box<fmi2CallbackFunctions> {
    // SAFETY: transmuting between the variadic and the fixed-argument logger type: the FMU
    // calls it with exactly five arguments, as every C importer's variadic logger expects.
    let logger: fmi2CallbackLogger = unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(
                *mut c_void,
                *const c_char,
                fmi2Status,
                *const c_char,
                *const c_char,
            ),
            fmi2CallbackLogger,
        >(capture)
    };
    Box::new(fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: log as *const Log as *mut c_void,
    })
}

impl<'a> Instance<'a> {
    /// Instantiate with a logger that records everything; `None` when the FMU refused.
    pub fn try_new(
        lib: &'a Library,
        name: &str,
        guid: &str,
        resources: Option<&str>,
    ) -> (Option<Self>, Vec<Message>) {
        let log = Box::<Log>::default();
        let cb = callbacks(&log);
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let resources = resources.map(|r| CString::new(r).unwrap());
        // SAFETY: valid FMI 2.0 arguments.
        let c = unsafe {
            (lib.instantiate)(
                name.as_ptr(),
                fmi2CoSimulation,
                guid.as_ptr(),
                resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*cb,
                fmi2False,
                fmi2True,
            )
        };
        let messages = log.take();
        if c.is_null() {
            (None, messages)
        } else {
            (
                Some(Instance {
                    lib,
                    c,
                    log,
                    _callbacks: cb,
                }),
                messages,
            )
        }
    }

    pub fn new(lib: &'a Library, guid: &str) -> Self {
        let (inst, messages) = Self::try_new(lib, "instance", guid, None);
        inst.unwrap_or_else(|| panic!("instantiate refused: {messages:?}"))
    }

    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY: live instance.
        unsafe {
            (self.lib.setup_experiment)(
                self.c,
                0,
                0.0,
                start,
                stop.is_some() as i32,
                stop.unwrap_or(0.0),
            )
        }
    }

    pub fn enter_init(&self) -> fmi2Status {
        unsafe { (self.lib.enter_initialization_mode)(self.c) }
    }

    pub fn exit_init(&self) -> fmi2Status {
        unsafe { (self.lib.exit_initialization_mode)(self.c) }
    }

    /// setup(0) + enter + exit, asserting OK.
    pub fn initialize(&self) {
        self.initialize_at(0.0);
    }

    /// setup(start) + enter + exit, asserting OK.
    pub fn initialize_at(&self, start: f64) {
        assert_eq!(self.setup(start, None), fmi2OK, "{}", self.log.texts());
        assert_eq!(self.enter_init(), fmi2OK, "{}", self.log.texts());
        assert_eq!(self.exit_init(), fmi2OK, "{}", self.log.texts());
    }

    pub fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { (self.lib.do_step)(self.c, t, h, fmi2True) }
    }

    pub fn reset(&self) -> fmi2Status {
        unsafe { (self.lib.reset)(self.c) }
    }

    pub fn get_reals(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe { (self.lib.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }

    pub fn set_reals(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        unsafe { (self.lib.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn get_integers(&self, vrs: &[u32]) -> (fmi2Status, Vec<i32>) {
        let mut out = vec![0; vrs.len()];
        let s =
            unsafe { (self.lib.get_integer)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }

    pub fn get_booleans(&self, vrs: &[u32]) -> (fmi2Status, Vec<fmi2Boolean>) {
        let mut out = vec![0; vrs.len()];
        let s =
            unsafe { (self.lib.get_boolean)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }

    pub fn set_booleans(&self, vrs: &[u32], values: &[fmi2Boolean]) -> fmi2Status {
        unsafe { (self.lib.set_boolean)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn set_integers(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        unsafe { (self.lib.set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    pub fn set_string(&self, vr: u32, value: &str) -> fmi2Status {
        let v = CString::new(value).unwrap();
        let p = v.as_ptr();
        unsafe { (self.lib.set_string)(self.c, &vr, 1, &p) }
    }

    pub fn get_string(&self, vr: u32) -> (fmi2Status, String) {
        let mut p: fmi2String = std::ptr::null();
        let s = unsafe { (self.lib.get_string)(self.c, &vr, 1, &mut p) };
        let text = if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        };
        (s, text)
    }

    pub fn get_state(&self) -> fmi2FMUstate {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            unsafe { (self.lib.get_fmu_state)(self.c, &mut state) },
            fmi2OK,
            "{}",
            self.log.texts()
        );
        state
    }

    pub fn set_state(&self, state: fmi2FMUstate) -> fmi2Status {
        unsafe { (self.lib.set_fmu_state)(self.c, state) }
    }

    pub fn free_state(&self, mut state: fmi2FMUstate) {
        assert_eq!(
            unsafe { (self.lib.free_fmu_state)(self.c, &mut state) },
            fmi2OK
        );
        assert!(
            state.is_null(),
            "fmi2FreeFMUstate must set the state to NULL"
        );
    }

    pub fn serialize(&self, state: fmi2FMUstate) -> Vec<u8> {
        let mut size = 0usize;
        assert_eq!(
            unsafe { (self.lib.serialized_size)(self.c, state, &mut size) },
            fmi2OK
        );
        let mut buf = vec![0u8; size];
        assert_eq!(
            unsafe { (self.lib.serialize)(self.c, state, buf.as_mut_ptr().cast(), size) },
            fmi2OK
        );
        buf
    }

    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, fmi2FMUstate) {
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        let s = unsafe {
            (self.lib.deserialize)(self.c, bytes.as_ptr().cast(), bytes.len(), &mut state)
        };
        (s, state)
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: live instance, freed once.
        unsafe { (self.lib.free_instance)(self.c) }
    }
}

/// Value references of the Real outputs of a model.
pub fn real_outputs<M: Model>() -> Vec<u32> {
    // Straight from the table: a Table would render both descriptions for its GUIDs.
    M::VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output && v.var_type() == VarType::Real)
        .map(|(i, _)| i as u32)
        .collect()
}

/// An input as a function of time.
pub type InputSignal = fn(f64) -> f64;

/// What the conformance suite needs to know beyond the table.
pub struct Fixture {
    /// A parameter assignment that `initialize` must refuse (set after `setup`), as (name,
    /// value as Real or String); the suite checks that the refusal kills the instance
    /// until fmi2Reset and that the message names the parameter.
    pub refused_by_initialize: Option<(&'static str, Value)>,
    /// Values to set before initialization so that the run is not trivially zero (e.g. a
    /// road profile, non-zero inputs).
    pub setup: Vec<(&'static str, Value)>,
    /// Inputs to drive during the run, as functions of time.
    pub inputs: Vec<(&'static str, InputSignal)>,
}

#[derive(Clone, Debug)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'static str),
}

pub fn vr<M: Model>(name: &str) -> u32 {
    model_description::value_reference::<M>(name).unwrap_or_else(|| panic!("no variable '{name}'"))
}

pub fn set_value(table: &Table, inst: &Instance, name: &str, value: &Value) -> fmi2Status {
    let r = table.vr(name);
    match value {
        Value::Real(x) => inst.set_reals(&[r], &[*x]),
        Value::Integer(x) => inst.set_integers(&[r], &[*x]),
        Value::Boolean(x) => unsafe { (inst.lib.set_boolean)(inst.c, &r, 1, &(*x as i32)) },
        Value::String(x) => inst.set_string(r, x),
    }
}

/// Run `steps` steps of `h` from t = 0 and return every Real output after each step.
pub fn trajectory(
    table: &Table,
    inst: &Instance,
    fixture: &Fixture,
    t0: f64,
    steps: usize,
    h: f64,
) -> Vec<f64> {
    let outputs = table.real_outputs();
    let mut out = Vec::with_capacity(steps * outputs.len());
    let mut t = t0;
    for _ in 0..steps {
        for (name, f) in &fixture.inputs {
            assert_eq!(
                inst.set_reals(&[table.vr(name)], &[f(t)]),
                fmi2OK,
                "{}",
                inst.log.texts()
            );
        }
        assert_eq!(inst.step(t, h), fmi2OK, "{}", inst.log.texts());
        t += h;
        let (s, y) = inst.get_reals(&outputs);
        assert_eq!(s, fmi2OK, "{}", inst.log.texts());
        out.extend(y);
    }
    out
}

fn ready<'a>(table: &Table, lib: &'a Library, fixture: &Fixture) -> Instance<'a> {
    let inst = Instance::new(lib, &table.guid);
    for (name, value) in &fixture.setup {
        assert_eq!(
            set_value(table, &inst, name, value),
            fmi2OK,
            "setting {name}: {}",
            inst.log.texts()
        );
    }
    inst.initialize();
    inst
}

#[track_caller]
fn expect_error(inst: &Instance, status: fmi2Status, needle: &str) {
    let texts = inst.log.texts();
    assert_eq!(
        status, fmi2Error,
        "expected fmi2Error mentioning '{needle}', log: {texts}"
    );
    assert!(
        texts.contains(needle),
        "log should mention '{needle}', got: {texts}"
    );
}

/// The whole conformance suite for one model of a library.
pub fn conformance<M: Model>(lib: &Library, fixture: &Fixture) {
    conformance_of(&Table::of::<M>(), lib, fixture);
}

/// [`conformance`] of the model `table` describes.
pub fn conformance_of(table: &Table, lib: &Library, fixture: &Fixture) {
    let problems = &table.problems;
    assert!(problems.is_empty(), "{}: {problems:#?}", table.identifier);
    instantiation(table, lib);
    illegal_calls(table, lib, fixture);
    bad_values(table, lib, fixture);
    declared_dependencies(table, lib, fixture);
    steps(table, lib, fixture);
    any_step_size_of(table, lib, fixture);
    error_state_and_reset(table, lib, fixture);
    fmu_state(table, lib, fixture);
    status_queries(table, lib, fixture);
    logging(table, lib);
    threads(table, lib, fixture);
    // The same library through its FMI 3.0 ABI, against the FMI 2.0 results above.
    crate::fmi3::conformance(table, &lib.path, lib, fixture);
}

fn instantiation(table: &Table, lib: &Library) {
    let guid = table.guid.clone();
    let log = Box::<Log>::default();
    let cb = callbacks(&log);
    let name = CString::new("x").unwrap();
    let g = CString::new(guid.clone()).unwrap();
    unsafe {
        // NULL and empty instance names.
        assert!((lib.instantiate)(
            std::ptr::null(),
            1,
            g.as_ptr(),
            std::ptr::null(),
            &*cb,
            0,
            0
        )
        .is_null());
        assert!(log.texts().contains("instanceName"));
        let empty = CString::new("").unwrap();
        assert!(
            (lib.instantiate)(empty.as_ptr(), 1, g.as_ptr(), std::ptr::null(), &*cb, 0, 0)
                .is_null()
        );
        assert!(log.texts().contains("instanceName"));
        // NULL, empty and wrong GUIDs.
        assert!((lib.instantiate)(
            name.as_ptr(),
            1,
            std::ptr::null(),
            std::ptr::null(),
            &*cb,
            0,
            0
        )
        .is_null());
        assert!(log.texts().contains("GUID"));
        let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        assert!((lib.instantiate)(
            name.as_ptr(),
            1,
            wrong.as_ptr(),
            std::ptr::null(),
            &*cb,
            0,
            0
        )
        .is_null());
        assert!(log.texts().contains("does not match"));
        // Model Exchange is not offered.
        assert!(
            (lib.instantiate)(name.as_ptr(), 0, g.as_ptr(), std::ptr::null(), &*cb, 0, 0).is_null()
        );
        assert!(log.texts().contains("Co-Simulation"));
        // No callbacks, or no logger: refused without a crash.
        assert!((lib.instantiate)(
            name.as_ptr(),
            1,
            g.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0
        )
        .is_null());
        let no_logger = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        assert!((lib.instantiate)(
            name.as_ptr(),
            1,
            g.as_ptr(),
            std::ptr::null(),
            &no_logger,
            0,
            0
        )
        .is_null());
        // NULL component handles are refused, not dereferenced.
        assert_eq!((lib.do_step)(std::ptr::null_mut(), 0.0, 1e-3, 1), fmi2Error);
        (lib.free_instance)(std::ptr::null_mut());
    }
    for location in [
        "file:///tmp/some%20dir/resources",
        "file:///tmp/some%20dir/resources/",
        "file:/tmp/resources",
        "file://localhost/tmp/%7Bguid%7D/resources/",
        "file:///C:/Temp/resources",
    ] {
        let (inst, messages) = Instance::try_new(lib, "r", &guid, Some(location));
        assert!(inst.is_some(), "{location} refused: {messages:?}");
    }
    let (inst, _) = Instance::try_new(lib, "r", &guid, None);
    assert!(inst.is_some(), "NULL fmuResourceLocation must be accepted");
}

fn illegal_calls(table: &Table, lib: &Library, fixture: &Fixture) {
    let inst = Instance::new(lib, &table.guid);
    let outputs = table.real_outputs();
    expect_error(&inst, inst.step(0.0, 1e-3), "illegal call sequence");
    if !outputs.is_empty() {
        expect_error(
            &inst,
            inst.get_reals(&outputs[..1]).0,
            "illegal call sequence",
        );
    }
    expect_error(&inst, inst.exit_init(), "illegal call sequence");
    expect_error(
        &inst,
        unsafe { (lib.terminate)(inst.c) },
        "illegal call sequence",
    );
    // The rejected calls left the instance usable.
    drop(inst);
    let inst = ready(table, lib, fixture);
    expect_error(&inst, inst.setup(0.0, None), "illegal call sequence");
    expect_error(&inst, inst.enter_init(), "illegal call sequence");
    expect_error(
        &inst,
        unsafe { (lib.cancel_step)(inst.c) },
        "illegal call sequence",
    );
    assert_eq!(inst.step(0.0, 1e-3), fmi2OK, "{}", inst.log.texts());
    assert_eq!(unsafe { (lib.terminate)(inst.c) }, fmi2OK);
    expect_error(&inst, inst.step(1e-3, 1e-3), "illegal call sequence");
    assert_eq!(inst.reset(), fmi2OK);
}

fn bad_values(table: &Table, lib: &Library, fixture: &Fixture) {
    let inst = ready(table, lib, fixture);
    let n = table.vars.len() as u32;
    expect_error(&inst, inst.get_reals(&[n + 7]).0, "unknown value reference");
    expect_error(
        &inst,
        inst.set_reals(&[n], &[1.0]),
        "unknown value reference",
    );
    // nvr == 0 with NULL arrays is a valid no-op.
    assert_eq!(
        unsafe { (lib.get_real)(inst.c, std::ptr::null(), 0, std::ptr::null_mut()) },
        fmi2OK
    );
    assert_eq!(
        unsafe { (lib.set_real)(inst.c, std::ptr::null(), 0, std::ptr::null()) },
        fmi2OK
    );
    for (i, v) in table.vars.iter().enumerate() {
        let i = i as u32;
        match (v.var_type, v.causality, v.variability) {
            (VarType::Real, Causality::Output | Causality::CalculatedParameter, _) => {
                expect_error(&inst, inst.set_reals(&[i], &[0.0]), v.name);
            }
            (VarType::Real, Causality::Input, _) => {
                expect_error(&inst, inst.set_reals(&[i], &[f64::NAN]), v.name);
                expect_error(&inst, inst.set_reals(&[i], &[f64::INFINITY]), v.name);
                if let Some(lo) = v.min {
                    expect_error(&inst, inst.set_reals(&[i], &[lo - 1.0 - lo.abs()]), v.name);
                }
                if let Some(hi) = v.max {
                    expect_error(&inst, inst.set_reals(&[i], &[hi + 1.0 + hi.abs()]), v.name);
                }
            }
            (VarType::Real, Causality::Parameter, Variability::Fixed) => {
                expect_error(&inst, inst.set_reals(&[i], &[1.0]), "fixed parameter");
            }
            (VarType::Integer, _, _) => {
                // An Integer value reference read as Real is refused by type.
                expect_error(&inst, inst.get_reals(&[i]).0, v.name);
            }
            _ => {}
        }
    }
    // A call with one bad value among good ones is refused whole: the good input before
    // the bad one keeps its value (inputs take a fast path of their own in the core).
    let inputs = table.real_inputs();
    if let [first, .., last] = inputs[..] {
        let (_, before) = inst.get_reals(&[first]);
        let v = &table.vars[first as usize];
        let other = match (v.min, v.max) {
            (_, Some(hi)) if hi > before[0] => (before[0] + hi) / 2.0,
            (Some(lo), _) if lo < before[0] => (before[0] + lo) / 2.0,
            _ => before[0] + 1.0,
        };
        expect_error(
            &inst,
            inst.set_reals(&[first, last], &[other, f64::NAN]),
            "not finite",
        );
        assert_eq!(
            inst.get_reals(&[first]),
            (fmi2OK, before),
            "{}: a refused fmi2SetReal changed it",
            v.name
        );
    }
    // Before initialization, a parameter's range and finiteness are checked.
    let fresh = Instance::new(lib, &table.guid);
    for (i, v) in table.vars.iter().enumerate() {
        if let (VarType::Real, Causality::Parameter) = (v.var_type, v.causality) {
            expect_error(&fresh, fresh.set_reals(&[i as u32], &[f64::NAN]), v.name);
            if let Some(hi) = v.max {
                expect_error(
                    &fresh,
                    fresh.set_reals(&[i as u32], &[hi + 1.0 + hi.abs()]),
                    v.name,
                );
            }
            if let Some(lo) = v.min {
                expect_error(
                    &fresh,
                    fresh.set_reals(&[i as u32], &[lo - 1.0 - lo.abs()]),
                    v.name,
                );
            }
        }
    }
    // A selector takes only its items: the error names the variable and lists them.
    for (i, v) in table.vars.iter().enumerate() {
        if let Some(sel) = v.selector {
            let first = format!("1 = {}", sel.items[0].name);
            for bad in [0, sel.items.len() as i32 + 1, -1, i32::MAX] {
                let status = fresh.set_integers(&[i as u32], &[bad]);
                let texts = fresh.log.texts();
                assert_eq!(status, fmi2Error, "{}: {bad} accepted", v.name);
                assert!(
                    texts.contains(v.name) && texts.contains(&first),
                    "{}: the refusal of {bad} should name it and list its items: {texts}",
                    v.name
                );
            }
            for value in 1..=sel.items.len() as i32 {
                assert_eq!(fresh.set_integers(&[i as u32], &[value]), fmi2OK);
            }
            if let Value::Integer(default) = v.default {
                assert_eq!(fresh.set_integers(&[i as u32], &[default]), fmi2OK);
            }
        }
    }
    // All those rejections left it usable.
    fresh.initialize();
    assert_eq!(fresh.step(0.0, 1e-3), fmi2OK);
}

/// `ModelStructure` says what the model does: an input that an output does not list among
/// its dependencies leaves it bit-for-bit unchanged, both when set in Initialization Mode
/// (the output's `InitialUnknowns` entry: its feedthrough inputs and the parameters) and
/// when set at a communication point (its `Outputs` entry); and no input moves a
/// calculated parameter.
fn declared_dependencies(table: &Table, lib: &Library, fixture: &Fixture) {
    let vars = &table.vars;
    let real = |v: &Row| v.var_type == VarType::Real;
    let unknowns: Vec<u32> = (0..vars.len() as u32)
        .filter(|&i| {
            let v = &vars[i as usize];
            real(v)
                && matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter
                )
        })
        .collect();
    let prepared = || {
        let inst = Instance::new(lib, &table.guid);
        for (name, value) in &fixture.setup {
            assert_eq!(
                set_value(table, &inst, name, value),
                fmi2OK,
                "{}",
                inst.log.texts()
            );
        }
        assert_eq!(inst.setup(0.0, None), fmi2OK);
        assert_eq!(inst.enter_init(), fmi2OK);
        inst
    };
    for (k, input) in vars.iter().enumerate() {
        if input.causality != Causality::Input || !real(input) {
            continue;
        }
        let k = k as u32;
        // A value inside the input's range that differs from anything a setup would give.
        let x = input.min.map_or(0.37, |lo| lo + 0.37);
        let unaffected: Vec<u32> = unknowns
            .iter()
            .copied()
            .filter(|&u| !vars[u as usize].depends_on.contains(&input.name))
            .collect();
        if unaffected.is_empty() {
            continue;
        }
        let base = prepared();
        let moved = prepared();
        assert_eq!(moved.set_reals(&[k], &[x]), fmi2OK, "{}", moved.log.texts());
        assert_eq!(base.exit_init(), fmi2OK, "{}", base.log.texts());
        assert_eq!(moved.exit_init(), fmi2OK, "{}", moved.log.texts());
        let (a, b) = (
            base.get_reals(&unaffected).1,
            moved.get_reals(&unaffected).1,
        );
        for (j, &u) in unaffected.iter().enumerate() {
            assert_eq!(
                a[j].to_bits(),
                b[j].to_bits(),
                "{}: initial '{}' changed with input '{}' ({} -> {}), which it does not declare",
                table.identifier,
                vars[u as usize].name,
                input.name,
                a[j],
                b[j]
            );
        }
        // At a communication point: same step on both, then the input set on one.
        let moved = prepared();
        assert_eq!(moved.exit_init(), fmi2OK);
        assert_eq!(base.step(0.0, 1e-3), fmi2OK, "{}", base.log.texts());
        assert_eq!(moved.step(0.0, 1e-3), fmi2OK, "{}", moved.log.texts());
        assert_eq!(moved.set_reals(&[k], &[x]), fmi2OK, "{}", moved.log.texts());
        let (a, b) = (
            base.get_reals(&unaffected).1,
            moved.get_reals(&unaffected).1,
        );
        for (j, &u) in unaffected.iter().enumerate() {
            assert_eq!(
                a[j].to_bits(),
                b[j].to_bits(),
                "{}: '{}' changed at a communication point with input '{}', which it does not \
                 declare",
                table.identifier,
                vars[u as usize].name,
                input.name
            );
        }
    }
}

/// Largest magnitude a Real output of this unit may reach in any run of ours: far above
/// anything physical for a vehicle suspension, far below what a numerical blow-up gives.
fn physical_bound(unit: &str) -> f64 {
    match unit {
        // (road distance travelled included)
        "m" => 1e4,
        "m/s" => 100.0,
        "m/s2" | "rad/s2" => 1e5,
        "rad" => 10.0,
        "rad/s" => 1e3,
        "N" => 1e7,
        "A" => 1e3,
        "W" => 1e9,
        "J" => 1e9,
        _ => 1e12,
    }
}

/// One step of `h` from `t`, or, where the model refuses it as more work than one step may
/// take (issue: bounded work per doStep; the message then says "use steps of at most X s"),
/// the same interval in the advised steps. Any other refusal fails the test; so does a
/// bounded-work refusal of a step below 0.1 s, or an advice that does not work.
fn step_or_split(inst: &Instance, t: f64, h: f64, mut before_each: impl FnMut(f64)) -> f64 {
    before_each(t);
    let status = inst.step(t, h);
    if status == fmi2OK {
        return t + h;
    }
    let log = inst.log.texts();
    let advice = log
        .split("use steps of at most ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|x| x.parse::<f64>().ok());
    let Some(limit) = advice.filter(|&l| h >= 0.1 && l > 0.0 && l < h) else {
        panic!("h = {h:e} at t = {t}: status {status}: {log}");
    };
    let n = (h / limit).ceil() as usize + 1;
    let mut tt = t;
    for _ in 0..n {
        before_each(tt);
        let hh = h / n as f64;
        assert_eq!(
            inst.step(tt, hh),
            fmi2OK,
            "advised step {hh:e}: {}",
            inst.log.texts()
        );
        tt += hh;
    }
    tt
}

/// Every step size h > 0, from 1e-12 s to 1 s, gives finite outputs within physical
/// bounds: a sweep of fixed steps per decade, then a seeded random (log-uniform) mix,
/// through the C ABI with the fixture's inputs driven. A master's tiny last step before
/// stopTime (OMSimulator: ~1e-12 s) must not produce a derivative blow-up.
pub fn any_step_size<M: Model>(lib: &Library, fixture: &Fixture) {
    any_step_size_of(&Table::of::<M>(), lib, fixture);
}

/// [`any_step_size`] of the model `table` describes.
pub fn any_step_size_of(table: &Table, lib: &Library, fixture: &Fixture) {
    let outputs = table.real_outputs();
    let check = |inst: &Instance, t: f64, h: f64| {
        let (s, y) = inst.get_reals(&outputs);
        assert_eq!(s, fmi2OK, "{}", inst.log.texts());
        for (&r, &x) in outputs.iter().zip(&y) {
            let v = &table.vars[r as usize];
            let bound = physical_bound(v.unit);
            assert!(
                x.is_finite() && x.abs() <= bound,
                "{}: '{}' = {x} {} after a step of h = {h:e} s at t = {t} (bound {bound:e})",
                table.identifier,
                v.name,
                v.unit
            );
        }
    };
    let drive = |inst: &Instance, t: f64| {
        for (name, f) in &fixture.inputs {
            assert_eq!(inst.set_reals(&[table.vr(name)], &[f(t)]), fmi2OK);
        }
    };
    let mut hs: Vec<f64> = (-12..=0).map(|e| 10f64.powi(e)).collect();
    hs.extend([3e-3, 0.3]);
    for &h in &hs {
        let inst = ready(table, lib, fixture);
        // A normal run up to 0.5 s, then steps of h (10 of them, and to 2 s for h >= 0.1 s).
        let mut t = 0.0;
        for _ in 0..500 {
            drive(&inst, t);
            assert_eq!(inst.step(t, 1e-3), fmi2OK, "{}", inst.log.texts());
            t += 1e-3;
        }
        for _ in 0..10 {
            t = step_or_split(&inst, t, h, |tt| drive(&inst, tt));
            check(&inst, t, h);
        }
    }
    // A seeded log-uniform mix over 1e-12 .. 1 s (SplitMix64: deterministic, no dependency).
    let mut z: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = move || {
        z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut x = z;
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((x ^ (x >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    };
    let inst = ready(table, lib, fixture);
    let mut t = 0.0;
    for _ in 0..300 {
        let h = 10f64.powf(-12.0 + 12.0 * uniform());
        t = step_or_split(&inst, t, h, |tt| drive(&inst, tt));
        check(&inst, t, h);
    }
}

fn steps(table: &Table, lib: &Library, fixture: &Fixture) {
    let inst = ready(table, lib, fixture);
    expect_error(&inst, inst.step(0.0, 0.0), "communicationStepSize");
    expect_error(&inst, inst.step(0.0, -1e-3), "communicationStepSize");
    expect_error(&inst, inst.step(0.0, f64::NAN), "communicationStepSize");
    expect_error(&inst, inst.step(0.5, 1e-3), "does not match");
    // Communication points within tolerance of the instance's time are accepted: libcosim
    // sends integer nanoseconds, FMPy accumulates floating-point sums.
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(inst.step(t, 0.1), fmi2OK, "{}", inst.log.texts());
        t += 0.1;
    }
    assert_eq!(inst.step(1.0, 0.25), fmi2OK, "{}", inst.log.texts());
    // A few ulps off (an integer-nanosecond clock converted to seconds) is accepted ...
    let t = 1.25 + 3.0 * f64::EPSILON;
    assert_eq!(inst.step(t, 1e-4), fmi2OK, "{}", inst.log.texts());
    // ... a microsecond off is not, nor is 1 s off at t = 1e8 s (a relative tolerance of
    // 1e-9 accepted 0.1 s there; 1e8 rather than the issue's 1e9 s because the road's
    // sine is exact only to 5e8 s and refuses a later start).
    expect_error(&inst, inst.step(t + 1e-4 + 1e-6, 1e-4), "does not match");
    let late = Instance::new(lib, &table.guid);
    for (name, value) in &fixture.setup {
        set_value(table, &late, name, value);
    }
    assert_eq!(late.setup(1e8, None), fmi2OK);
    assert_eq!(late.enter_init(), fmi2OK);
    assert_eq!(late.exit_init(), fmi2OK, "{}", late.log.texts());
    expect_error(&late, late.step(1e8 + 0.1, 0.1), "does not match");
    assert_eq!(late.step(1e8, 0.1), fmi2OK, "{}", late.log.texts());
    // Points from a master accumulating t += h and from one computing t = k*h, taken in
    // turn, both stay within the tolerance (h = 1/3 us is not representable exactly).
    let acc = ready(table, lib, fixture);
    let h = 1e-6 / 3.0;
    let mut t_acc = 0.0;
    for k in 0..2000u32 {
        let t_mul = k as f64 * h;
        let t = if k % 2 == 0 { t_acc } else { t_mul };
        assert_eq!(acc.step(t, h), fmi2OK, "step {k}: {}", acc.log.texts());
        t_acc = t + h;
    }

    // A stop time is enforced.
    let inst = Instance::new(lib, &table.guid);
    for (name, value) in &fixture.setup {
        set_value(table, &inst, name, value);
    }
    assert_eq!(inst.setup(0.0, Some(0.01)), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    assert_eq!(inst.exit_init(), fmi2OK, "{}", inst.log.texts());
    assert_eq!(inst.step(0.0, 0.005), fmi2OK);
    assert_eq!(
        inst.step(0.005, 0.005),
        fmi2OK,
        "the last step may end exactly at stopTime"
    );
    expect_error(&inst, inst.step(0.01, 0.001), "stopTime");

    // Any positive step size is accepted, however it varies (canHandleVariableCommunicationStepSize).
    let a = ready(table, lib, fixture);
    let outputs = table.real_outputs();
    let mut t = 0.0;
    for h in [1e-3, 2.5e-3, 0.5e-3, 1e-6, 0.05, 1e-3] {
        assert_eq!(a.step(t, h), fmi2OK, "step {h}: {}", a.log.texts());
        t += h;
        let (s, y) = a.get_reals(&outputs);
        assert_eq!(s, fmi2OK);
        assert!(
            y.iter().all(|x| x.is_finite()),
            "outputs after a step of {h}: {y:?}"
        );
    }
}

fn error_state_and_reset(table: &Table, lib: &Library, fixture: &Fixture) {
    // Reset restores every parameter and start value.
    let inst = ready(table, lib, fixture);
    let defaults = Instance::new(lib, &table.guid);
    defaults.initialize();
    assert_eq!(inst.step(0.0, 1e-3), fmi2OK);
    assert_eq!(inst.reset(), fmi2OK);
    inst.initialize();
    let all_reals: Vec<u32> = table
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.var_type == VarType::Real)
        .map(|(i, _)| i as u32)
        .collect();
    let (_, after_reset) = inst.get_reals(&all_reals);
    let (_, fresh) = defaults.get_reals(&all_reals);
    assert_eq!(
        after_reset.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        fresh.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        "fmi2Reset must restore all parameters and start values"
    );

    let Some((name, value)) = &fixture.refused_by_initialize else {
        return;
    };
    // On top of the fixture's setup (the refused value may be one the set-up profile or
    // mode uses, or a cross-check of two parameters each within its declared range alone).
    let inst = Instance::new(lib, &table.guid);
    for (setup_name, setup_value) in fixture.setup.iter().chain([(*name, value.clone())].iter()) {
        assert_eq!(
            set_value(table, &inst, setup_name, setup_value),
            fmi2OK,
            "{}",
            inst.log.texts()
        );
    }
    assert_eq!(inst.setup(0.0, None), fmi2OK);
    assert_eq!(inst.enter_init(), fmi2OK);
    expect_error(&inst, inst.exit_init(), name);
    // In the Error state only FreeInstance, Reset and SetFMUstate are accepted.
    expect_error(&inst, inst.step(0.0, 1e-3), "illegal call sequence");
    let outputs = table.real_outputs();
    if !outputs.is_empty() {
        expect_error(
            &inst,
            inst.get_reals(&outputs[..1]).0,
            "illegal call sequence",
        );
    }
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    expect_error(
        &inst,
        unsafe { (lib.get_fmu_state)(inst.c, &mut state) },
        "illegal call sequence",
    );
    assert_eq!(inst.reset(), fmi2OK);
    inst.initialize();
    assert_eq!(inst.step(0.0, 1e-3), fmi2OK);
}

fn fmu_state(table: &Table, lib: &Library, fixture: &Fixture) {
    let h = 1e-3;
    let inst = ready(table, lib, fixture);
    let _ = trajectory(table, &inst, fixture, 0.0, 50, h);
    let saved = inst.get_state();
    let first = trajectory(table, &inst, fixture, 50.0 * h, 100, h);
    assert_eq!(inst.set_state(saved), fmi2OK, "{}", inst.log.texts());
    let again = trajectory(table, &inst, fixture, 50.0 * h, 100, h);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(&first),
        bits(&again),
        "save/step/restore/step must be bit-identical"
    );

    // Serialized, into a second instance.
    let bytes = inst.serialize(saved);
    let other = ready(table, lib, fixture);
    let (s, restored) = other.deserialize(&bytes);
    assert_eq!(s, fmi2OK, "{}", other.log.texts());
    assert_eq!(other.set_state(restored), fmi2OK);
    let serialized_run = trajectory(table, &other, fixture, 50.0 * h, 100, h);
    assert_eq!(
        bits(&first),
        bits(&serialized_run),
        "serialize/deserialize must be bit-identical"
    );
    other.free_state(restored);

    // Overwriting a state in place (non-NULL *FMUstate) is allowed.
    let mut reused = saved;
    assert_eq!(unsafe { (lib.get_fmu_state)(inst.c, &mut reused) }, fmi2OK);
    assert_eq!(reused, saved);

    // Damaged buffers are refused with a message, never a crash.
    let mut truncated = bytes.clone();
    truncated.truncate(bytes.len() / 2);
    let (s, p) = inst.deserialize(&truncated);
    expect_error(&inst, s, "serialized FMU state refused");
    assert!(p.is_null());
    let mut flipped = bytes.clone();
    let mid = flipped.len() - 20;
    flipped[mid] ^= 0x40;
    expect_error(
        &inst,
        inst.deserialize(&flipped).0,
        "serialized FMU state refused",
    );
    expect_error(&inst, inst.deserialize(&[]).0, "refused");
    let mut other_guid = bytes.clone();
    other_guid[20] ^= 0x01;
    expect_error(&inst, inst.deserialize(&other_guid).0, "refused");
    let mut size = 0usize;
    let mut small = vec![0u8; 4];
    assert_eq!(
        unsafe { (lib.serialized_size)(inst.c, saved, &mut size) },
        fmi2OK
    );
    expect_error(
        &inst,
        unsafe { (lib.serialize)(inst.c, saved, small.as_mut_ptr().cast(), 4) },
        "too small",
    );
    // A crafted state: a valid checksum over a payload no instance of ours wrote is still
    // checked like parameters (issue 10), and refusing it changes nothing.
    let forged = table.forge_states(&bytes);
    expect_error(
        &inst,
        inst.deserialize(&forged.nan_time).0,
        "FMU state refused",
    );
    if let Some((name, forged)) = &forged.parameter_out_of_range {
        expect_error(&inst, inst.deserialize(forged).0, name);
    }
    assert_eq!(
        inst.set_state(saved),
        fmi2OK,
        "the instance is still usable"
    );
    // A pointer that is no state of ours.
    let mut bogus = [0u64; 8];
    expect_error(
        &inst,
        inst.set_state(bogus.as_mut_ptr().cast()),
        "not created by this FMU",
    );
    inst.free_state(saved);
    let mut null_state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { (lib.free_fmu_state)(inst.c, &mut null_state) },
        fmi2OK
    );
}

fn status_queries(table: &Table, lib: &Library, fixture: &Fixture) {
    let inst = ready(table, lib, fixture);
    assert_eq!(inst.step(0.0, 0.02), fmi2OK);
    let mut t = 0.0;
    assert_eq!(
        unsafe { (lib.get_real_status)(inst.c, fmi2LastSuccessfulTime, &mut t) },
        fmi2OK
    );
    assert_eq!(t, 0.02);
    let mut terminated = 7;
    assert_eq!(
        unsafe { (lib.get_boolean_status)(inst.c, fmi2Terminated, &mut terminated) },
        fmi2OK
    );
    assert_eq!(terminated, fmi2False);
    let mut status = 0;
    assert_eq!(
        unsafe { (lib.get_status)(inst.c, fmi2DoStepStatus, &mut status) },
        fmi2Discard
    );
    assert_eq!(
        unsafe { (lib.get_real_status)(inst.c, fmi2Terminated, &mut t) },
        fmi2Discard
    );
}

fn logging(table: &Table, lib: &Library) {
    let guid = table.guid.clone();
    // The component environment comes back, the category is never NULL, '%' survives.
    let (inst, messages) = Instance::try_new(lib, "100% inst", &guid, None);
    let inst = inst.expect("instantiate");
    let env = &*inst.log as *const Log as usize;
    assert!(messages
        .iter()
        .all(|m| m.environment == env && m.instance == "100% inst"));
    // With logging on, the instantiation is an event naming the model (it is formatted only
    // for a logger that shows events).
    assert!(
        messages.iter().any(|m| m.category == "logEvents"
            && m.text
                .contains(&format!("instantiated {}", table.identifier))),
        "{messages:?}"
    );
    expect_error(
        &inst,
        inst.set_reals(&[9999], &[0.0]),
        "unknown value reference",
    );
    let cats = ["logNoSuchCategory"].map(|c| CString::new(c).unwrap());
    let ptrs: Vec<_> = cats.iter().map(|c| c.as_ptr()).collect();
    expect_error(
        &inst,
        unsafe { (lib.set_debug_logging)(inst.c, 1, 1, ptrs.as_ptr()) },
        "unknown log category",
    );
    // Filters are honoured: only logEvents enabled, so an error is not reported...
    let events = [CString::new("logEvents").unwrap()];
    let ptrs: Vec<_> = events.iter().map(|c| c.as_ptr()).collect();
    assert_eq!(
        unsafe { (lib.set_debug_logging)(inst.c, 1, 1, ptrs.as_ptr()) },
        fmi2OK
    );
    inst.log.take();
    assert_eq!(inst.set_reals(&[9999], &[0.0]), fmi2Error);
    assert!(inst.log.take().is_empty());
    // ...and with logging off, errors still are, events are not.
    assert_eq!(
        unsafe { (lib.set_debug_logging)(inst.c, 0, 0, std::ptr::null()) },
        fmi2OK
    );
    assert_eq!(inst.set_reals(&[9999], &[0.0]), fmi2Error);
    let after = inst.log.take();
    assert!(!after.is_empty() && after.iter().all(|m| m.category == "logStatusError"));
    inst.initialize();
    assert!(inst.log.take().iter().all(|m| m.category != "logEvents"));
}

fn threads(table: &Table, lib: &Library, fixture: &Fixture) {
    let run = || {
        let inst = ready(table, lib, fixture);
        trajectory(table, &inst, fixture, 0.0, 200, 1e-3)
    };
    let reference = run();
    let bits: Vec<u64> = reference.iter().map(|x| x.to_bits()).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..8)
            .map(|_| {
                scope.spawn(|| {
                    let instances: Vec<Instance> =
                        (0..13).map(|_| ready(table, lib, fixture)).collect();
                    instances
                        .iter()
                        .map(|inst| trajectory(table, inst, fixture, 0.0, 200, 1e-3))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for handle in handles {
            for run in handle.join().expect("thread") {
                assert_eq!(run.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), bits);
            }
        }
    });
}

/// Load, instantiate, step, free and unload the library `cycles` times in this process.
pub fn load_unload_cycles<M: Model>(path: &Path, fixture: &Fixture, cycles: usize) {
    let table = &Table::of::<M>();
    for _ in 0..cycles {
        // SAFETY: our own library.
        let lib = unsafe { Library::load(path) };
        let inst = ready(table, &lib, fixture);
        assert_eq!(inst.step(0.0, 1e-3), fmi2OK);
        drop(inst);
        drop(lib);
    }
}

/// Through the C ABI of `lib`, every Real output of `M` reads bit for bit what the same
/// model driven in plain Rust reads, wherever the FMI layer takes it from (the values its
/// step's finiteness guard kept, a place, a getter, a refresh after a set):
/// - after the inputs from `input(k, t)` are set before each of `steps` steps of `h` (the
///   Rust model then runs [`Model::update_outputs`], as the layer does before such a read);
/// - after each step, and in a read that mixes an input in among the outputs;
/// - after a state saved half-way is restored (which must read differently from the last
///   step's), and a step after it;
/// - after `fmi2Reset`, in initialization mode, against a default model initialized.
///
/// Returns the Rust model after its `steps` steps, for checks on what it holds.
pub fn outputs_through_the_c_abi_are_the_models<M: Model + Clone>(
    lib: &Library,
    input: fn(usize, f64) -> f64,
    h: f64,
    steps: usize,
) -> M {
    use model_description::Access;
    let (ins, outs) = (real_inputs::<M>(), real_outputs::<M>());
    let read = |m: &M, vrs: &[u32]| -> Vec<u64> {
        vrs.iter()
            .map(|&r| match M::VARIABLES[r as usize].access {
                Access::Real(get, _) => get(m).to_bits(),
                _ => unreachable!("a Real variable"),
            })
            .collect()
    };
    let inst = Instance::new(lib, &model_description::guid::<M>());
    inst.initialize();
    let bits = |vrs: &[u32]| -> Vec<u64> {
        let (status, y) = inst.get_reals(vrs);
        assert_eq!(status, fmi2OK, "{}", inst.log.texts());
        y.iter().map(|x| x.to_bits()).collect()
    };
    let name = M::MODEL_IDENTIFIER;
    let agree = |m: &M, vrs: &[u32], when: std::fmt::Arguments| {
        assert_eq!(bits(vrs), read(m, vrs), "{name}: {when}");
    };
    let mut mixed = outs.clone();
    if let Some(&first) = ins.first() {
        mixed.insert(outs.len().min(1), first);
    }
    let mut m = M::default();
    m.initialize(0.0).expect("default parameters");
    let mut saved = None;
    for k in 0..steps {
        let t = k as f64 * h;
        if !ins.is_empty() {
            let x: Vec<f64> = (0..ins.len()).map(|i| input(i, t)).collect();
            assert_eq!(inst.set_reals(&ins, &x), fmi2OK, "{}", inst.log.texts());
            for (&r, &x) in ins.iter().zip(&x) {
                if let Access::Real(_, Some(set)) = M::VARIABLES[r as usize].access {
                    set(&mut m, x);
                }
            }
            m.update_outputs();
            agree(&m, &outs, format_args!("after the set at step {k}"));
        }
        assert_eq!(inst.step(t, h), fmi2OK, "{}", inst.log.texts());
        m.do_step(t, h).expect("a step");
        agree(&m, &outs, format_args!("after step {k}"));
        agree(&m, &mixed, format_args!("outputs and an input, step {k}"));
        if k == steps / 2 {
            saved = Some((inst.get_state(), m.clone(), t + h));
        }
    }
    // A state from before: what it holds, not the values the last step left.
    let (state, mut then, t) = saved.expect("a saved state");
    assert_eq!(inst.set_state(state), fmi2OK, "{}", inst.log.texts());
    agree(&then, &outs, format_args!("the restored state"));
    // Else restoring would prove nothing.
    assert_ne!(
        read(&then, &outs),
        read(&m, &outs),
        "{name}: the restored state reads as the last step's"
    );
    assert_eq!(inst.step(t, h), fmi2OK, "{}", inst.log.texts());
    then.do_step(t, h).expect("a step");
    agree(&then, &outs, format_args!("a step after it"));
    inst.free_state(state);
    // Reset: the defaults again (read in initialization mode, as the model initializes).
    assert_eq!(inst.reset(), fmi2OK, "{}", inst.log.texts());
    assert_eq!(inst.enter_init(), fmi2OK, "{}", inst.log.texts());
    let mut fresh = M::default();
    fresh.initialize(0.0).expect("default parameters");
    fresh.update_outputs();
    agree(&fresh, &outs, format_args!("after fmi2Reset"));
    m
}

/// Every Real output declared at a place in the model ([`model_description::Var::place`],
/// which the FMI layer reads at its offset instead of calling the getter) is a field of
/// the struct: at the same offset in two instances (the default and a fresh one, and
/// after `steps` steps), inside the struct, and what the getter returns. Then
/// [`outputs_through_the_c_abi_are_the_models`] with the offsets in use.
pub fn outputs_read_at_their_places<M: Model + Clone>(
    lib: &Library,
    input: fn(usize, f64) -> f64,
    h: f64,
    steps: usize,
) {
    use model_description::Access;
    let outs = real_outputs::<M>();
    let getter = |r: u32| match M::VARIABLES[r as usize].access {
        Access::Real(get, _) => get,
        _ => unreachable!("a Real output"),
    };
    let offsets = |m: &M| -> Vec<Option<usize>> {
        outs.iter()
            .map(|&r| {
                M::VARIABLES[r as usize].place.map(|place| {
                    let offset = place(m) as *const f64 as usize - m as *const M as usize;
                    assert!(
                        offset + std::mem::size_of::<f64>() <= std::mem::size_of::<M>(),
                        "{}: the place of '{}' is outside the struct",
                        M::MODEL_IDENTIFIER,
                        M::VARIABLES[r as usize].name
                    );
                    assert_eq!(
                        place(m).to_bits(),
                        getter(r)(m).to_bits(),
                        "{}: '{}' at its place and by its getter",
                        M::MODEL_IDENTIFIER,
                        M::VARIABLES[r as usize].name
                    );
                    offset
                })
            })
            .collect()
    };
    let fresh = M::fresh();
    let mut m = M::default();
    m.initialize(0.0).expect("default parameters");
    let declared = offsets(&m);
    assert_eq!(offsets(&fresh), declared, "{}", M::MODEL_IDENTIFIER);
    assert!(
        declared.iter().any(Option::is_some),
        "{}: no output declares its place",
        M::MODEL_IDENTIFIER
    );
    let after = outputs_through_the_c_abi_are_the_models::<M>(lib, input, h, steps);
    assert_eq!(offsets(&after), declared, "{}", M::MODEL_IDENTIFIER);
}

/// Mean wall-clock cost [ns] of one `fmi2DoStep(h)` followed by one `fmi2GetReal` of
/// `outputs`, through the C ABI, best of three rounds of `steps` (the machine may be shared).
pub fn c_abi_step_cost(inst: &Instance, outputs: &[u32], h: f64, steps: usize) -> f64 {
    let mut values = vec![0.0; outputs.len()];
    let mut t = 0.0;
    let mut step = |t: &mut f64| {
        // SAFETY: live instance; buffers sized to `outputs`.
        unsafe {
            assert_eq!((inst.lib.do_step)(inst.c, *t, h, fmi2True), fmi2OK);
            assert_eq!(
                (inst.lib.get_real)(inst.c, outputs.as_ptr(), outputs.len(), values.as_mut_ptr()),
                fmi2OK
            );
        }
        *t += h;
    };
    for _ in 0..steps / 10 {
        step(&mut t);
    }
    (0..3)
        .map(|_| {
            let started = std::time::Instant::now();
            for _ in 0..steps {
                step(&mut t);
            }
            started.elapsed().as_nanos() as f64 / steps as f64
        })
        .fold(f64::INFINITY, f64::min)
}

/// Value references of the Real inputs of a model.
pub fn real_inputs<M: Model>() -> Vec<u32> {
    // Straight from the table: a Table would render both descriptions for its GUIDs.
    M::VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Input && v.var_type() == VarType::Real)
        .map(|(i, _)| i as u32)
        .collect()
}

/// One line naming the machine a benchmark ran on: processor, CPUs, load average. The
/// ratios to the bounds move with the host (the README's tables were measured on several
/// hosts of one machine kind, which the tables could not tell apart without it), so every
/// bench prints it first. Linux's `/proc` where it exists; elsewhere what `std` knows.
pub fn host_line() -> String {
    let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    let field = |key: &str| {
        cpuinfo
            .lines()
            .find(|l| l.split(':').next().is_some_and(|k| k.trim() == key))
            .and_then(|l| l.split_once(':'))
            .map(|(_, v)| v.trim().to_string())
    };
    let processor = match (field("model name"), field("cpu family"), field("model")) {
        (Some(name), Some(family), Some(model)) => {
            format!("{name} (family {family}, model {model})")
        }
        (Some(name), _, _) => name,
        _ => std::env::consts::ARCH.to_string(),
    };
    let cpus = std::thread::available_parallelism().map_or(0, |n| n.get());
    let load = std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "unknown".into());
    format!(
        "host: {processor}, {cpus} CPUs, {} {}, load average {load}",
        std::env::consts::OS,
        std::env::consts::ARCH
    )
}

/// Cost [ns per call] of `figure` and of `bound`, measured in the same run: rounds of
/// `calls` calls of each, interleaved, the least disturbed (fastest) round of each kept.
/// The machine is shared and its speed drifts; interleaving makes the RATIO meaningful
/// even when the absolute figures move by ±30 %.
pub fn cost_beside_bound(
    mut figure: impl FnMut(),
    mut bound: impl FnMut(),
    calls: usize,
    rounds: usize,
) -> (f64, f64) {
    let time = |f: &mut dyn FnMut()| {
        let started = std::time::Instant::now();
        for _ in 0..calls {
            f();
        }
        started.elapsed().as_nanos() as f64 / calls as f64
    };
    for _ in 0..calls / 10 + 1 {
        figure();
        bound();
    }
    let (mut best_figure, mut best_bound) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..rounds {
        best_figure = best_figure.min(time(&mut figure));
        best_bound = best_bound.min(time(&mut bound));
    }
    (best_figure, best_bound)
}

/// One co-simulation exchange of an instance through the C ABI, as a fast master does it:
/// `fmi2SetReal` of `inputs` (values from `input(k, t)`), `fmi2DoStep(t, h)`, `fmi2GetReal`
/// of `outputs`; advances `t`. Panics on any status but OK.
pub struct Exchange<'a> {
    pub inst: &'a Instance<'a>,
    pub inputs: Vec<u32>,
    pub outputs: Vec<u32>,
    pub input: fn(usize, f64) -> f64,
    pub h: f64,
    pub t: f64,
    values_in: Vec<f64>,
    values_out: Vec<f64>,
}

impl<'a> Exchange<'a> {
    pub fn new(
        inst: &'a Instance<'a>,
        inputs: Vec<u32>,
        outputs: Vec<u32>,
        input: fn(usize, f64) -> f64,
        h: f64,
    ) -> Self {
        let (ni, no) = (inputs.len(), outputs.len());
        Exchange {
            inst,
            inputs,
            outputs,
            input,
            h,
            t: 0.0,
            values_in: vec![0.0; ni],
            values_out: vec![0.0; no],
        }
    }

    pub fn step(&mut self) {
        for (k, v) in self.values_in.iter_mut().enumerate() {
            *v = (self.input)(k, self.t);
        }
        // SAFETY: live instance; buffers sized to the value-reference lists.
        unsafe {
            if !self.inputs.is_empty() {
                let s = (self.inst.lib.set_real)(
                    self.inst.c,
                    self.inputs.as_ptr(),
                    self.inputs.len(),
                    self.values_in.as_ptr(),
                );
                assert_eq!(s, fmi2OK, "fmi2SetReal");
            }
            let s = (self.inst.lib.do_step)(self.inst.c, self.t, self.h, fmi2True);
            assert_eq!(s, fmi2OK, "fmi2DoStep at t = {}", self.t);
            let s = (self.inst.lib.get_real)(
                self.inst.c,
                self.outputs.as_ptr(),
                self.outputs.len(),
                self.values_out.as_mut_ptr(),
            );
            assert_eq!(s, fmi2OK, "fmi2GetReal");
        }
        self.t += self.h;
    }

    /// The last outputs read.
    pub fn outputs(&self) -> &[f64] {
        &self.values_out
    }
}
