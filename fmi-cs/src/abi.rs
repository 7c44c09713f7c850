//! What the FMI 2.0 and FMI 3.0 C ABIs share: the models a library carries, the component
//! behind an `fmi2Component` / `fmi3Instance`, the one `guard` every call goes through
//! (state machine, panic containment, logging), argument marshalling, and the FMU-state
//! calls. [`crate::fmi2`] and [`crate::fmi3`] are thin wrappers over this and over the
//! instance core ([`crate::instance`]); [`crate::export_fmus!`] writes the `#[no_mangle]`
//! shims that call them.

use crate::instance::{allowed_states, rejected, Failure, Outcome, Slave, State};
use crate::logger::{Category, Logger};
use crate::types::*;
use crate::Model;
use std::ffi::{c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr;
use std::sync::OnceLock;

/// One model a library can instantiate, chosen by its GUID (FMI 2.0) or instantiation
/// token (FMI 3.0).
pub struct Entry {
    pub model_identifier: &'static str,
    /// Compute the GUID / the instantiation token (each renders the whole model description
    /// and hashes it: 0.1–1 ms); [`Entry::guid`] and [`Entry::instantiation_token`] do it
    /// once per loaded library.
    pub compute_guid: fn() -> String,
    pub compute_instantiation_token: fn() -> String,
    /// The tokens once computed. Immutable after their one initialization (thread-safe),
    /// and plain byte arrays: nothing to drop when the importer `dlclose`s the library (no
    /// heap block is left behind, no destructor runs at unload).
    guid_cache: OnceLock<TokenText>,
    token_cache: OnceLock<TokenText>,
    pub create: fn(Logger, String) -> Box<dyn Slave>,
    /// What packaging reads of a `describe` build ([`describe`]). Only there: a table entry
    /// keeps the functions it points to, so every other build (the shipped libraries, the
    /// tests) would compile and carry four renderers per model that nothing calls.
    #[cfg(feature = "describe")]
    pub renderers: Renderers,
}

/// The describe-only renderers of one model (see [`Entry::renderers`]).
#[cfg(feature = "describe")]
pub struct Renderers {
    pub model_description: fn() -> String,
    pub model_description3: fn() -> String,
    pub documentation: fn() -> String,
    pub variables_markdown: fn() -> String,
}

impl Entry {
    pub const fn of<M: Model>() -> Self {
        Entry {
            model_identifier: M::MODEL_IDENTIFIER,
            // A shipped build carries its GUIDs and tokens (EMBEDDED_TOKENS), and then its
            // table points to no renderer, so none is compiled into the library. A model
            // missing from the embedded list gets an empty GUID and token, which no
            // description carries: packaging's instantiation of every shipped model with
            // its rendered GUID and token would refuse that library.
            compute_guid: if EMBEDDED_TOKENS.is_some() {
                not_rendered
            } else {
                model_description::guid::<M>
            },
            compute_instantiation_token: if EMBEDDED_TOKENS.is_some() {
                not_rendered
            } else {
                model_description::instantiation_token::<M>
            },
            guid_cache: OnceLock::new(),
            token_cache: OnceLock::new(),
            create: create::<M>,
            #[cfg(feature = "describe")]
            renderers: Renderers {
                model_description: model_description::model_description_xml::<M>,
                model_description3: model_description::model_description3_xml::<M>,
                documentation: model_description::documentation_html::<M>,
                variables_markdown: model_description::variables_markdown::<M>,
            },
        }
    }

    /// The model's FMI 2.0 GUID: the compiled-in one of a shipped build, else computed on
    /// first use.
    pub fn guid(&self) -> &str {
        match EMBEDDED_TOKENS {
            Some(table) => lookup_tokens(table, self.model_identifier).map_or("", |(guid, _)| guid),
            None => self
                .guid_cache
                .get_or_init(|| TokenText::new(&(self.compute_guid)()))
                .as_str(),
        }
    }

    /// The model's FMI 3.0 instantiation token: the compiled-in one of a shipped build, else
    /// computed on first use.
    pub fn instantiation_token(&self) -> &str {
        match EMBEDDED_TOKENS {
            Some(table) => {
                lookup_tokens(table, self.model_identifier).map_or("", |(_, token)| token)
            }
            None => self
                .token_cache
                .get_or_init(|| TokenText::new(&(self.compute_instantiation_token)()))
                .as_str(),
        }
    }
}

/// What a build with [`EMBEDDED_TOKENS`] answers for a model it has no tokens for.
fn not_rendered() -> String {
    String::new()
}

// GUIDs and instantiation tokens embedded at compile time: `(identifier, guid, token)`,
// compiled by the build script from the environment variable `FMI_CS_EMBEDDED_TOKENS` of
// the build (`identifier guid token`, one model per line); `None` without it.
//
// Why: the GUID is a hash of the rendered model description, and rendering the
// descriptions of a library's models costs 0.1–1 ms, paid by the first `fmi2Instantiate`
// after every load (FMPy `dlclose`s after each instance). The packaging step renders them
// anyway, in the `describe` build of the same source, and hands them to the shipped build
// in this variable (cargo rebuilds when it changes); it then instantiates every model of
// the shipped binary with the rendered GUID and token, so an embedded value that differed
// from the rendered one could not ship. Builds without the variable (plain `cargo build`,
// the tests) render on first use as before.
include!(concat!(env!("OUT_DIR"), "/embedded_tokens.rs"));

/// Whether this build carries embedded GUIDs and tokens (`FMI_CS_EMBEDDED_TOKENS`).
pub fn tokens_embedded() -> bool {
    EMBEDDED_TOKENS.is_some()
}

/// The `(guid, token)` of `identifier` in a table of `(identifier, guid, token)`.
pub fn lookup_tokens<'a>(
    table: &[(&'a str, &'a str, &'a str)],
    identifier: &str,
) -> Option<(&'a str, &'a str)> {
    table
        .iter()
        .find(|(id, _, _)| *id == identifier)
        .map(|&(_, guid, token)| (guid, token))
}

/// A GUID or token held inline (`{8-4-4-4-12}` is 38 bytes; longer text is never produced by
/// `model_description`, and would be cut, so no instance could match it).
struct TokenText {
    bytes: [u8; 48],
    len: u8,
}

impl TokenText {
    fn new(text: &str) -> Self {
        let mut bytes = [0; 48];
        let len = text.len().min(bytes.len());
        bytes[..len].copy_from_slice(&text.as_bytes()[..len]);
        TokenText {
            bytes,
            len: len as u8,
        }
    }

    fn as_str(&self) -> &str {
        // A whole copy of an ASCII `String`: a cut cannot split a character.
        std::str::from_utf8(&self.bytes[..self.len as usize]).unwrap_or("")
    }
}

fn create<M: Model>(logger: Logger, guid: String) -> Box<dyn Slave> {
    Box::new(crate::instance::Instance::<M>::new(logger, guid))
}

/// What `fmi2Component` / `fmi3Instance` points to. The tag lets a stale or foreign
/// pointer be refused rather than dereferenced as an instance.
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
/// `c` must be NULL or a pointer returned by an instantiate function and not yet freed.
unsafe fn component<'a>(c: *mut c_void) -> Option<&'a mut Component> {
    let comp = c.cast::<Component>();
    if comp.is_null() || (*comp).tag != COMPONENT_LIVE {
        return None;
    }
    Some(&mut *comp)
}

/// The core words its messages in FMI 2.0 terms ("fmi2SetReal: value ... for 'x'"); an
/// FMI 3.0 caller is told the function it called, and FMI 3.0's names for the calls a
/// message recommends.
fn retitle(function: &str, message: String) -> String {
    if !function.starts_with("fmi3") {
        return message;
    }
    let body = match message.split_once(": ") {
        Some((head, rest)) if head.starts_with("fmi") && !head.contains(' ') => rest,
        _ => &message,
    };
    let body = body
        .replace("fmi2SetFMUstate", "fmi3SetFMUState")
        .replace("fmi2SerializedFMUstateSize", "fmi3SerializedFMUStateSize")
        .replace("fmi2Reset", "fmi3Reset")
        .replace("FMI 2.0 CS", "FMI 3.0 CS");
    format!("{function}: {body}")
}

/// Run one API call on an instance: check the call is allowed in the current state, run it
/// with panics caught, log any failure through the importer's logger, and map it to a status
/// (the status codes of FMI 2.0 and 3.0 have the same values).
///
/// Inlined into every entry point on purpose, with everything but the successful call out
/// of line ([`refuse_sequence`], [`failed`], [`panicked`]): `function` is then a literal, so
/// the state check folds to a test of one bit of a constant mask, and a successful call
/// costs the tag check, the state read, the body and the status, not a string match of
/// the function's name and a frame of the error paths (which once was most of a
/// `fmi2SetReal`'s cost beside the model's own work).
///
/// # Safety
/// `c` as for [`component`].
#[inline(always)]
pub unsafe fn guard(
    c: *mut c_void,
    function: &'static str,
    body: impl FnOnce(&mut dyn Slave) -> Outcome,
) -> fmi2Status {
    let Some(comp) = component(c) else {
        return fmi2Error;
    };
    let slave: *mut dyn Slave = &mut *comp.slave;
    let state = (*slave).state();
    if !state_allowed(function, state) {
        return refuse_sequence(&mut *slave, function, state);
    }
    // SAFETY: `slave` points into the live component for the whole call.
    let result = catch_unwind(AssertUnwindSafe(|| body(unsafe { &mut *slave })));
    match result {
        Ok(Ok(())) => fmi2OK,
        Ok(Err(failure)) => failed(&mut *slave, function, failure),
        Err(payload) => panicked(&mut *slave, function, payload),
    }
}

/// Whether `function` may be called in `state`, as a bit of a mask: with `function` a
/// literal (every caller of [`guard`]) the mask is a constant.
#[inline(always)]
fn state_allowed(function: &str, state: State) -> bool {
    let mask = allowed_states(function)
        .iter()
        .fold(0u32, |m, &s| m | 1 << s as u32);
    mask & 1 << state as u32 != 0
}

/// A call in a state that does not allow it: nothing changes, the logger says why.
#[cold]
#[inline(never)]
fn refuse_sequence(slave: &mut dyn Slave, function: &'static str, state: State) -> fmi2Status {
    let message = catch_unwind(|| {
        format!(
            "{function}: illegal call sequence (the instance is in state {state:?}; \
             {function} is allowed in {:?})",
            allowed_states(function)
        )
    });
    match message {
        Ok(message) => failed(slave, function, rejected(message)),
        Err(payload) => panicked(slave, function, payload),
    }
}

/// A call that failed: a failure of the model itself puts the instance into the Error
/// state; every failure is logged.
#[cold]
#[inline(never)]
fn failed(slave: &mut dyn Slave, function: &'static str, failure: Failure) -> fmi2Status {
    let Failure {
        status,
        message,
        kills,
    } = failure;
    if kills {
        slave.set_state(State::Error);
    }
    slave.logger().log(
        status,
        Category::for_status(status),
        &retitle(function, message),
    );
    status
}

/// A call that panicked: the instance is unusable until reset.
#[cold]
#[inline(never)]
fn panicked(
    slave: &mut dyn Slave,
    function: &'static str,
    payload: Box<dyn std::any::Any + Send>,
) -> fmi2Status {
    slave.set_state(State::Error);
    let reset = if function.starts_with("fmi3") {
        "fmi3Reset"
    } else {
        "fmi2Reset"
    };
    slave.logger().error(&format!(
        "{function}: internal error, the instance is unusable until {reset}: {}",
        panic_text(&*payload)
    ));
    fmi2Error
}

/// Slices from the importer's (pointer, length) pairs; `n == 0` needs no valid pointer.
///
/// # Safety
/// A non-NULL `p` must point to `n` valid elements for the duration of the call.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Outcome<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(rejected("array argument is NULL"))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

/// # Safety
/// As [`slice`], writable.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Outcome<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(rejected("array argument is NULL"))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

/// # Safety
/// `s` NULL or a NUL-terminated C string valid for the duration of the call.
pub unsafe fn text<'a>(s: *const std::ffi::c_char) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        CStr::from_ptr(s).to_str().ok()
    }
}

/// Strings from the importer's array, each checked to be non-NULL UTF-8.
///
/// # Safety
/// As [`slice`] for the array, as [`text`] for each element.
pub unsafe fn texts<'a>(
    function: &str,
    p: *const *const std::ffi::c_char,
    n: usize,
) -> Outcome<Vec<&'a str>> {
    let raw = slice(p, n)?;
    let mut out = Vec::with_capacity(n);
    for (i, &s) in raw.iter().enumerate() {
        out.push(
            text(s)
                .ok_or_else(|| rejected(format!("{function}: string {i} is NULL or not UTF-8")))?,
        );
    }
    Ok(out)
}

/// # Safety
/// `p` NULL or valid for a write of `T`.
pub unsafe fn write<T>(p: *mut T, value: T) -> Outcome {
    if p.is_null() {
        return Err(rejected("output pointer is NULL"));
    }
    *p = value;
    Ok(())
}

pub fn unsupported(function: &'static str, why: &str) -> Outcome {
    Err(rejected(format!("{function}: not supported ({why})")))
}

/// The shared part of instantiation, once the ABI's own arguments are checked and a logger
/// exists: find the model whose `token` (GUID or instantiation token) the importer names,
/// create the instance and hand out its pointer; NULL (with a logged reason) otherwise.
pub fn instantiate_entry(
    models: &[Entry],
    function: &str,
    token_name: &str,
    token_of: fn(&Entry) -> &str,
    token: Option<&str>,
    logger: Logger,
    resources: &dyn std::fmt::Debug,
) -> *mut c_void {
    let refuse = |logger: &Logger, why: String| {
        logger.error(&format!("{function}: {why}"));
        ptr::null_mut()
    };
    if logger.instance_name().is_empty() {
        return refuse(&logger, "instanceName must be a non-empty string".into());
    }
    let Some(token) = token.filter(|g| !g.is_empty()) else {
        return refuse(&logger, format!("{token_name} is NULL or empty"));
    };
    let Some(entry) = models.iter().find(|e| token_of(e) == token) else {
        let known: Vec<String> = models
            .iter()
            .map(|e| format!("{} {}", e.model_identifier, token_of(e)))
            .collect();
        return refuse(
            &logger,
            format!(
                "{token_name} {token} does not match this binary ({}): the modelDescription.xml \
                 and the binary come from different builds",
                known.join(", ")
            ),
        );
    };
    // Formatted only for a logger that shows events: with logging off (the usual case) an
    // instantiation formats nothing, and the first one after a load pages in no formatting
    // code for a message nobody reads.
    if logger.is_enabled(Category::Events) {
        logger.event(&format!(
            "instantiated {} ({token_name} {token}), resources at {resources:?}",
            entry.model_identifier
        ));
    }
    // The core always keys FMU states by the FMI 2.0 GUID, so a state serialized through
    // one ABI restores through the other.
    let slave = (entry.create)(logger, entry.guid().to_string());
    Box::into_raw(Box::new(Component {
        tag: COMPONENT_LIVE,
        slave,
    }))
    .cast()
}

/// Run an instantiation with panics caught (a panic gives NULL).
pub fn catching(f: impl FnOnce() -> *mut c_void) -> *mut c_void {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(ptr::null_mut())
}

/// # Safety
/// `c` as for [`component`].
pub unsafe fn free_instance(c: *mut c_void) {
    let Some(comp) = component(c) else { return };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        comp.tag = 0;
        drop(Box::from_raw(comp as *mut Component));
    }));
}

/// # Safety
/// Arguments as `fmi2SetDebugLogging` / `fmi3SetDebugLogging`.
pub unsafe fn set_debug_logging(
    c: *mut c_void,
    function: &'static str,
    logging_on: bool,
    n: usize,
    categories: *const *const std::ffi::c_char,
) -> fmi2Status {
    guard(c, function, |s| {
        let names = texts(function, categories, n)?;
        s.logger_mut()
            .set_debug_logging(logging_on, &names)
            .map_err(|e| rejected(format!("{function}: {e}")))
    })
}

/// # Safety
/// Arguments as `fmi2SerializedFMUstateSize` / `fmi3SerializedFMUStateSize`.
pub unsafe fn serialized_fmu_state_size(
    c: *mut c_void,
    function: &'static str,
    state: *mut c_void,
    size: *mut usize,
) -> fmi2Status {
    guard(c, function, |s| {
        if size.is_null() {
            return Err(rejected(format!("{function}: size pointer is NULL")));
        }
        *size = s.serialize_fmu_state(state)?.len();
        Ok(())
    })
}

/// # Safety
/// Arguments as `fmi2SerializeFMUstate` / `fmi3SerializeFMUState`.
pub unsafe fn serialize_fmu_state(
    c: *mut c_void,
    function: &'static str,
    size_function: &'static str,
    state: *mut c_void,
    buffer: *mut u8,
    size: usize,
) -> fmi2Status {
    guard(c, function, |s| {
        let bytes = s.serialize_fmu_state(state)?;
        if size < bytes.len() {
            return Err(rejected(format!(
                "{function}: buffer of {size} bytes is too small, {} needed \
                 (ask {size_function})",
                bytes.len()
            )));
        }
        let out = slice_mut(buffer, bytes.len())?;
        out.copy_from_slice(&bytes);
        Ok(())
    })
}

/// # Safety
/// Arguments as `fmi2DeSerializeFMUstate` / `fmi3DeserializeFMUState`.
pub unsafe fn deserialize_fmu_state(
    c: *mut c_void,
    function: &'static str,
    buffer: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> fmi2Status {
    guard(c, function, |s| {
        let bytes = slice(buffer, size)?;
        s.deserialize_fmu_state(bytes, state)
    })
}

/// Packaging's window into a `describe` build: what the library would write as
/// `modelDescription.xml` (both standards) and documentation. Returns the full length of
/// the answer (copying at most `capacity` bytes into `buffer`), or -1 for an unknown index
/// or item.
///
/// # Safety
/// `buffer` must be NULL or point to `capacity` writable bytes.
#[cfg(feature = "describe")]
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
        1 => (entry.renderers.model_description)(),
        2 => (entry.renderers.documentation)(),
        3 => (entry.renderers.variables_markdown)(),
        // rendered, never embedded: this is where packaging learns them
        4 => (entry.compute_guid)(),
        5 => (entry.renderers.model_description3)(),
        6 => (entry.compute_instantiation_token)(),
        _ => return -1,
    };
    if !buffer.is_null() {
        let n = answer.len().min(capacity);
        ptr::copy_nonoverlapping(answer.as_ptr(), buffer, n);
    }
    answer.len() as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_tokens_are_looked_up_by_model_identifier() {
        let table = crate::embedded_tokens::parse_token_lines(
            "QuarterCar {a-1} {t-1}\nHalfTruck {a-5} {t-5}\n",
        )
        .unwrap();
        assert_eq!(lookup_tokens(&table, "HalfTruck"), Some(("{a-5}", "{t-5}")));
        assert_eq!(
            lookup_tokens(&table, "QuarterCar"),
            Some(("{a-1}", "{t-1}"))
        );
        // a prefix of an identifier is not that identifier
        assert_eq!(lookup_tokens(&table, "Half"), None);
        assert_eq!(lookup_tokens(&[], "Seat"), None);
    }

    #[test]
    fn a_line_that_is_not_three_fields_fails_the_build() {
        use crate::embedded_tokens::parse_token_lines;
        assert!(parse_token_lines("Seat {a-6}\n")
            .unwrap_err()
            .contains("'Seat {a-6}'"));
        assert!(parse_token_lines("Seat {a-6} {t-6} extra").is_err());
        // blank lines (a trailing newline) are no entry
        assert_eq!(
            parse_token_lines("\nSeat {a} {t}\n\n").unwrap(),
            [("Seat", "{a}", "{t}")]
        );
        assert_eq!(parse_token_lines("").unwrap(), []);
    }
}
