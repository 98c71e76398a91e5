//! The C API: the only place with `extern "C"`. It is a thin layer over `sim::Simulation`:
//! pointer and string checks, the panic boundary, status codes and last-error messages.
//! One file per C noun (sim, grid/boundary/material/region, field/output, verify).
#![allow(non_camel_case_types)]
#![allow(clippy::missing_safety_doc)]

use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::error::{CelError, Result, Status};
use crate::sim::Simulation;

pub mod describe;
pub mod field;
pub mod log;
pub mod mpi;
pub mod projectile;
pub mod rebar;
pub mod sim;
pub mod verify;

/// Major version.
pub const CEL_VERSION_MAJOR: u32 = 0;
/// Minor version.
pub const CEL_VERSION_MINOR: u32 = 1;
/// Patch version.
pub const CEL_VERSION_PATCH: u32 = 0;
/// Combined version: major * 10000 + minor * 100 + patch.
pub const CEL_VERSION: u32 = CEL_VERSION_MAJOR * 10000 + CEL_VERSION_MINOR * 100 + CEL_VERSION_PATCH;
/// ABI number: changes whenever a struct layout or a signature changes incompatibly.
pub const CEL_ABI_VERSION: u32 = 1;

/// Success.
pub const CEL_OK: i32 = 0;
/// A required pointer argument was NULL.
pub const CEL_ERR_NULL: i32 = -1;
/// An argument is out of range or not finite.
pub const CEL_ERR_ARG: i32 = -2;
/// A buffer length does not match the field size.
pub const CEL_ERR_SIZE: i32 = -3;
/// The call is not allowed in the handle's current lifecycle state.
pub const CEL_ERR_WRONG_STATE: i32 = -4;
/// Unknown name or id.
pub const CEL_ERR_UNKNOWN: i32 = -5;
/// File input/output failed.
pub const CEL_ERR_IO: i32 = -6;
/// The run went numerically unstable; the handle is poisoned.
pub const CEL_ERR_UNSTABLE: i32 = -7;
/// The handle is poisoned by an earlier panic or fatal error.
pub const CEL_ERR_POISONED: i32 = -8;
/// Internal error (a Rust panic was caught at the boundary); the handle is poisoned.
pub const CEL_ERR_PANIC: i32 = -9;
/// The library was built without the feature this call needs.
pub const CEL_ERR_NOT_BUILT: i32 = -10;
/// The scene file is invalid.
pub const CEL_ERR_SCENE: i32 = -11;
/// Not enough memory for the requested grid.
pub const CEL_ERR_MEMORY: i32 = -12;
/// The run was stopped by the progress callback.
pub const CEL_ERR_CANCELLED: i32 = -13;
/// An MPI call failed, or MPI is not initialised, or the library was built without MPI.
pub const CEL_ERR_MPI: i32 = -14;
/// Warning: the requested time was already reached (nothing done).
pub const CEL_WARN_END_TIME: i32 = 1;

/// Opaque simulation handle. Create with `cel_sim_create`, free with `cel_sim_destroy`.
/// One handle may be used by one thread at a time; many handles may exist per process.
pub struct cel_sim {
    pub(crate) inner: Simulation,
    pub(crate) last_error: CString,
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

pub(crate) fn to_cstring(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

pub(crate) fn set_thread_error(msg: &str) {
    LAST_ERROR.with(|e| *e.borrow_mut() = to_cstring(msg));
}

/// Runs `f` inside the panic boundary, without a handle. Errors go to the thread-local message.
pub(crate) fn guard_free(call: &str, f: impl FnOnce() -> Result<i32>) -> i32 {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(code)) => code,
        Ok(Err(e)) => {
            set_thread_error(&format!("{call}: {}", e.message));
            e.status.code()
        }
        Err(_) => {
            set_thread_error(&format!("{call}: internal error (panic caught)"));
            CEL_ERR_PANIC
        }
    }
}

/// Runs `f` on the handle inside the panic boundary. On error the message is stored on the
/// handle and thread-locally; a panic poisons the handle.
pub(crate) fn guard(call: &str, sim: *mut cel_sim, f: impl FnOnce(&mut Simulation) -> Result<i32>) -> i32 {
    if sim.is_null() {
        set_thread_error(&format!("{call}: argument 'sim' is NULL"));
        return CEL_ERR_NULL;
    }
    // SAFETY: non-NULL handles come from cel_sim_create; the caller uses one handle from one
    // thread at a time (documented in the header).
    let h = unsafe { &mut *sim };
    let r = catch_unwind(AssertUnwindSafe(|| f(&mut h.inner)));
    let (code, msg) = match r {
        Ok(Ok(code)) => return code,
        Ok(Err(e)) => (e.status.code(), e.message),
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            h.inner.poison(&format!("internal error in {call}: {what}"));
            (CEL_ERR_PANIC, format!("internal error (panic caught): {what}; the handle is now poisoned"))
        }
    };
    let full = if msg.starts_with("cel_") { msg } else { format!("{call}: {msg}") };
    h.inner.last_error = full.clone();
    h.last_error = to_cstring(&full);
    set_thread_error(&full);
    code
}

/// Borrows a NUL-terminated UTF-8 string argument.
pub(crate) fn arg_str<'a>(name: &str, p: *const c_char) -> Result<&'a str> {
    if p.is_null() {
        return Err(CelError::new(Status::ErrNull, format!("argument '{name}' is NULL")));
    }
    // SAFETY: non-NULL and NUL-terminated per the header contract.
    unsafe { CStr::from_ptr(p) }.to_str().map_err(|_| CelError::arg(name, "is not valid UTF-8"))
}

/// Reads a fixed-length array argument.
pub(crate) fn arg_array<const N: usize>(name: &str, p: *const f64) -> Result<[f64; N]> {
    if p.is_null() {
        return Err(CelError::new(Status::ErrNull, format!("argument '{name}' is NULL")));
    }
    let mut a = [0.0; N];
    // SAFETY: the header documents that `name` points to N doubles.
    a.copy_from_slice(unsafe { std::slice::from_raw_parts(p, N) });
    Ok(a)
}

/// Borrows a counted array argument.
pub(crate) fn arg_slice<'a>(name: &str, p: *const f64, len: i64) -> Result<&'a [f64]> {
    if p.is_null() {
        return Err(CelError::new(Status::ErrNull, format!("argument '{name}' is NULL")));
    }
    if len < 0 {
        return Err(CelError::new(Status::ErrSize, format!("argument 'len' of '{name}' is negative ({len})")));
    }
    // SAFETY: the caller promises `len` readable doubles at `p`.
    Ok(unsafe { std::slice::from_raw_parts(p, len as usize) })
}

/// Checks an output pointer.
/// Copies `value` into the caller's struct `out`, at most `size` bytes (the caller's
/// `struct_size`), so that an older caller with a smaller struct is never overrun.
///
/// # Safety
/// `out` must point to at least `size` writable bytes.
pub(crate) unsafe fn write_sized<T: Copy>(value: &T, out: *mut T, size: i64) {
    let n = (size.max(0) as usize).min(std::mem::size_of::<T>());
    // SAFETY: at most the caller's declared size is written, from a value of at least that size.
    unsafe { std::ptr::copy_nonoverlapping(value as *const T as *const u8, out as *mut u8, n) };
}

/// The `struct_size` a caller set in the versioned struct at `p` (non-NULL, checked by the
/// caller), validated to 8..=4096 bytes; `arg` names it in the error (`out->struct_size`).
///
/// # Safety
/// `p` points to at least 8 readable bytes.
pub(crate) unsafe fn struct_size<T>(p: *const T, arg: &str, type_name: &str) -> Result<i64> {
    // SAFETY: the caller's struct starts with its i64 size (contract above).
    let size = unsafe { std::ptr::read_unaligned(p as *const i64) };
    if !(8..=4096).contains(&size) {
        return Err(CelError::arg(arg, format!("must be sizeof({type_name}), got {size}")));
    }
    Ok(size)
}

pub(crate) fn out_ptr<T>(name: &str, p: *mut T) -> Result<()> {
    if p.is_null() { Err(CelError::new(Status::ErrNull, format!("argument '{name}' is NULL"))) } else { Ok(()) }
}

/// Library version as the combined number `major * 10000 + minor * 100 + patch`
/// (equal to `CEL_VERSION` of the header the program was compiled with, if they match).
#[unsafe(no_mangle)]
pub extern "C" fn cel_version() -> u32 {
    CEL_VERSION
}

/// Library version as a static NUL-terminated string, e.g. "0.1.0". Never NULL; do not free.
#[unsafe(no_mangle)]
pub extern "C" fn cel_version_string() -> *const c_char {
    static V: &[u8] = concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes();
    V.as_ptr() as *const c_char
}

/// ABI number of the library (compare with `CEL_ABI_VERSION`).
#[unsafe(no_mangle)]
pub extern "C" fn cel_abi_version() -> u32 {
    CEL_ABI_VERSION
}

/// Fixed message of a status code (static string; never NULL; do not free). Unknown codes
/// give "unknown status code".
#[unsafe(no_mangle)]
pub extern "C" fn cel_status_message(code: i32) -> *const c_char {
    static MESSAGES: std::sync::OnceLock<Vec<(i32, CString)>> = std::sync::OnceLock::new();
    static UNKNOWN: &[u8] = b"unknown status code\0";
    let table = MESSAGES.get_or_init(|| Status::ALL.iter().map(|s| (s.code(), to_cstring(s.message()))).collect());
    table.iter().find(|(c, _)| *c == code).map_or(UNKNOWN.as_ptr() as *const c_char, |(_, m)| m.as_ptr())
}

/// Full message of the last failed call on this thread (any handle, or none: e.g. a failed
/// `cel_sim_create`). Empty string if none. Valid until the next failing call on this thread.
#[unsafe(no_mangle)]
pub extern "C" fn cel_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Whether the library was built with an optional feature: "hdf5" or "mpi". 1 = yes, 0 = no
/// (also for NULL or unknown names).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_has_feature(name: *const c_char) -> i32 {
    let Ok(n) = arg_str("name", name) else { return 0 };
    match n {
        "hdf5" => i32::from(cfg!(feature = "hdf5")),
        "mpi" => i32::from(cfg!(feature = "mpi")),
        _ => 0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_constants_match_the_status_table() {
        let consts = [
            (CEL_OK, Status::Ok),
            (CEL_ERR_NULL, Status::ErrNull),
            (CEL_ERR_ARG, Status::ErrArg),
            (CEL_ERR_SIZE, Status::ErrSize),
            (CEL_ERR_WRONG_STATE, Status::ErrWrongState),
            (CEL_ERR_UNKNOWN, Status::ErrUnknown),
            (CEL_ERR_IO, Status::ErrIo),
            (CEL_ERR_UNSTABLE, Status::ErrUnstable),
            (CEL_ERR_POISONED, Status::ErrPoisoned),
            (CEL_ERR_PANIC, Status::ErrPanic),
            (CEL_ERR_NOT_BUILT, Status::ErrNotBuilt),
            (CEL_ERR_SCENE, Status::ErrScene),
            (CEL_ERR_MEMORY, Status::ErrMemory),
            (CEL_ERR_CANCELLED, Status::ErrCancelled),
            (CEL_ERR_MPI, Status::ErrMpi),
            (CEL_WARN_END_TIME, Status::WarnEndTime),
        ];
        assert_eq!(consts.len(), Status::ALL.len(), "every status needs a CEL_ constant");
        for (c, s) in consts {
            assert_eq!(c, s.code(), "{s:?}");
            assert_eq!(Status::from_code(c), Some(s));
        }
        let mut codes: Vec<i32> = Status::ALL.iter().map(|s| s.code()).collect();
        codes.sort();
        codes.dedup();
        assert_eq!(codes.len(), Status::ALL.len(), "codes are never reused");
    }

    #[test]
    fn version_macro_combines_the_parts() {
        assert_eq!(CEL_VERSION, 100);
        assert_eq!(cel_version(), CEL_VERSION);
        let s = unsafe { CStr::from_ptr(cel_version_string()) }.to_str().unwrap();
        assert_eq!(s, format!("{CEL_VERSION_MAJOR}.{CEL_VERSION_MINOR}.{CEL_VERSION_PATCH}"));
    }
}
