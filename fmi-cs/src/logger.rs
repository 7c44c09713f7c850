#![allow(non_upper_case_globals)] // matching on the C constants of the FMI headers
//! The importer's logger, called the way every importer can digest.

use crate::types::*;
use model_description::LOG_CATEGORIES;
use std::ffi::CString;

/// Index of a category in [`LOG_CATEGORIES`]; `logAll` is not a real category but a switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    StatusWarning = 1,
    StatusError = 2,
}

impl Category {
    fn name(self) -> &'static str {
        LOG_CATEGORIES[self as usize].0
    }

    fn bit(self) -> u32 {
        1 << (self as u32)
    }

    pub fn for_status(status: fmi2Status) -> Self {
        match status {
            fmi2OK => Category::Events,
            fmi2Warning => Category::StatusWarning,
            _ => Category::StatusError,
        }
    }
}

const ALL: u32 = 0b111;
/// With logging off, an importer still hears why a call failed: that is not debug output.
const WHEN_LOGGING_OFF: u32 =
    (1 << Category::StatusWarning as u32) | (1 << Category::StatusError as u32);

/// The importer's callback, as each standard declares it.
#[derive(Clone, Copy)]
enum Sink {
    Fmi2(fmi2CallbackLogger),
    Fmi3(fmi3LogMessageCallback),
}

pub struct Logger {
    callback: Option<Sink>,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: u32,
}

impl Logger {
    pub fn new(
        callback: Option<fmi2CallbackLogger>,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Logger {
            callback: callback.map(Sink::Fmi2),
            environment,
            instance_name: to_c_string(instance_name),
            enabled: if logging_on { ALL } else { WHEN_LOGGING_OFF },
        }
    }

    /// A logger for an instance created through `fmi3InstantiateCoSimulation`.
    pub fn fmi3(
        callback: Option<fmi3LogMessageCallback>,
        environment: fmi3InstanceEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Logger {
            callback: callback.map(Sink::Fmi3),
            environment,
            instance_name: to_c_string(instance_name),
            enabled: if logging_on { ALL } else { WHEN_LOGGING_OFF },
        }
    }

    /// Whether the instance was created through the FMI 3.0 ABI.
    pub fn is_fmi3(&self) -> bool {
        matches!(self.callback, Some(Sink::Fmi3(_)))
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("")
    }

    /// `fmi2SetDebugLogging`: no categories means all of them; names are those of
    /// `LogCategories`, `logAll` included.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), String> {
        if !on {
            self.enabled = WHEN_LOGGING_OFF;
            return Ok(());
        }
        if categories.is_empty() {
            self.enabled = ALL;
            return Ok(());
        }
        let mut mask = 0;
        for name in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == name) {
                Some(i) if LOG_CATEGORIES[i].0 == "logAll" => mask |= ALL,
                Some(i) => mask |= 1 << i,
                None => {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(format!(
                        "unknown log category '{name}' (this FMU declares {})",
                        known.join(", ")
                    ));
                }
            }
        }
        self.enabled = mask;
        Ok(())
    }

    pub fn is_enabled(&self, category: Category) -> bool {
        self.enabled & category.bit() != 0
    }

    pub fn log(&self, status: fmi2Status, category: Category, message: &str) {
        if !self.is_enabled(category) {
            return;
        }
        let Some(callback) = self.callback else {
            return;
        };
        let category = to_c_string(category.name());
        match callback {
            Sink::Fmi2(callback) => {
                // Importers hand the message to printf-style formatting (and FMPy's ctypes
                // logger cannot expand varargs), so a literal '%' must arrive as "%%".
                let message = to_c_string(&message.replace('%', "%%"));
                // SAFETY: the importer gave us this callback for the lifetime of the
                // instance; all pointers are valid NUL-terminated strings during the call.
                unsafe {
                    callback(
                        self.environment,
                        self.instance_name.as_ptr(),
                        status,
                        category.as_ptr(),
                        message.as_ptr(),
                    );
                }
            }
            Sink::Fmi3(callback) => {
                // FMI 3.0's callback takes the finished text (no format string, so no '%'
                // escaping) and no instance name: it is prefixed so that a master logging
                // several instances can tell them apart.
                let message = to_c_string(&format!("[{}] {message}", self.instance_name()));
                // SAFETY: as above.
                unsafe {
                    callback(
                        self.environment,
                        status,
                        category.as_ptr(),
                        message.as_ptr(),
                    )
                }
            }
        }
    }

    pub fn event(&self, message: &str) {
        self.log(fmi2OK, Category::Events, message);
    }

    pub fn error(&self, message: &str) {
        self.log(fmi2Error, Category::StatusError, message);
    }
}

/// A C string from any Rust string; an interior NUL would truncate the text silently, so it
/// is shown as U+FFFD instead.
pub fn to_c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default()
}
