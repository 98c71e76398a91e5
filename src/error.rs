//! Errors of the solver core, and the one table that gives both the C status codes and their
//! messages (STYLE.md convention 2: success 0, errors negative, warnings positive, never reused).

use std::fmt;

macro_rules! status_table {
    ($( $name:ident = $code:expr, $msg:expr; )*) => {
        /// Status kinds; the C codes are their discriminants.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Status { $( #[doc = $msg] $name = $code, )* }
        impl Status {
            /// Numeric code as returned through the C API.
            pub fn code(self) -> i32 { self as i32 }
            /// Fixed message for the code.
            pub fn message(self) -> &'static str { match self { $( Status::$name => $msg, )* } }
            /// All statuses, for the header test and the docs.
            pub const ALL: &'static [Status] = &[ $( Status::$name, )* ];
            /// Looks a code up; `None` for an unknown code.
            pub fn from_code(code: i32) -> Option<Status> {
                match code { $( $code => Some(Status::$name), )* _ => None }
            }
        }
    };
}

status_table! {
    Ok = 0, "success";
    ErrNull = -1, "a required pointer argument was NULL";
    ErrArg = -2, "an argument is out of range or not finite";
    ErrSize = -3, "a buffer length does not match the field size";
    ErrWrongState = -4, "the call is not allowed in the handle's current lifecycle state";
    ErrUnknown = -5, "unknown name or id (material, field, boundary, region)";
    ErrIo = -6, "file input/output failed";
    ErrUnstable = -7, "the run went numerically unstable (NaN, negative density or energy, collapsing time step)";
    ErrPoisoned = -8, "the handle is poisoned by an earlier panic or fatal error; destroy it";
    ErrPanic = -9, "internal error (a Rust panic was caught at the API boundary)";
    ErrNotBuilt = -10, "the library was built without the feature this call needs";
    ErrScene = -11, "the scene file is invalid";
    ErrMemory = -12, "the requested grid or particle count does not fit in memory";
    ErrCancelled = -13, "the run was stopped by the progress callback";
    ErrMpi = -14, "an MPI call failed, or MPI is not initialised, or the library was built without MPI";
    WarnEndTime = 1, "warning: the requested time was already reached";
}

/// An error from the solver core: a status kind and a full message naming what was wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct CelError {
    /// Kind of failure (maps to the C status code).
    pub status: Status,
    /// Human-readable message naming the argument, cell, field or call.
    pub message: String,
}

impl CelError {
    /// Makes an error of kind `status`.
    pub fn new(status: Status, message: impl Into<String>) -> CelError {
        CelError { status, message: message.into() }
    }
    /// An invalid-argument error that names the argument.
    pub fn arg(name: &str, why: impl fmt::Display) -> CelError {
        CelError::new(Status::ErrArg, format!("argument '{name}': {why}"))
    }
    /// An unknown-name error.
    pub fn unknown(what: &str, name: impl fmt::Display) -> CelError {
        CelError::new(Status::ErrUnknown, format!("unknown {what} '{name}'"))
    }
    /// An unknown-name error listing the known names.
    pub fn unknown_among(what: &str, name: impl fmt::Display, known: &str) -> CelError {
        CelError::new(Status::ErrUnknown, format!("unknown {what} '{name}' (known: {known})"))
    }
    /// A wrong-lifecycle-state error naming the expected call.
    pub fn state(msg: impl Into<String>) -> CelError {
        CelError::new(Status::ErrWrongState, msg)
    }
    /// An I/O error.
    pub fn io(path: &std::path::Path, e: impl fmt::Display) -> CelError {
        CelError::new(Status::ErrIo, format!("{}: {e}", path.display()))
    }
}

impl fmt::Display for CelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CelError {}

/// Result with a [`CelError`].
pub type Result<T> = std::result::Result<T, CelError>;

/// Checks that a parameter is finite (and positive when asked).
pub fn check_finite(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() { Ok(v) } else { Err(CelError::arg(name, format!("must be finite, got {v}"))) }
}

/// Checks that a parameter is finite and > 0.
pub fn check_positive(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(CelError::arg(name, format!("must be finite and > 0, got {v}"))) }
}

/// Checks that a parameter is finite and >= 0.
pub fn check_non_negative(name: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(CelError::arg(name, format!("must be finite and >= 0, got {v}")))
    }
}
