//! `cel_set_log_callback`: the library's `log` records (initialisation, checkpoints, restarts,
//! instabilities, forced CFL numbers) delivered to a host callback.

use std::ffi::{c_char, c_void};
use std::sync::RwLock;
use std::sync::atomic::{AtomicBool, Ordering};

use super::{CEL_OK, guard_free, to_cstring};
use crate::error::CelError;

/// Log callback: `level` 1 error, 2 warning, 3 info, 4 debug, 5 trace; `message` is a
/// NUL-terminated UTF-8 string valid during the call only; `user` is passed through. It may be
/// called from any thread that is inside a cel3d call, so it must be thread-safe.
pub type cel_log_fn = Option<unsafe extern "C" fn(level: i32, message: *const c_char, user: *mut c_void)>;

/// No records.
pub const CEL_LOG_OFF: i32 = 0;
/// Errors only.
pub const CEL_LOG_ERROR: i32 = 1;
/// Errors and warnings.
pub const CEL_LOG_WARN: i32 = 2;
/// Plus information (initialisation, checkpoints, restarts).
pub const CEL_LOG_INFO: i32 = 3;
/// Plus debugging detail.
pub const CEL_LOG_DEBUG: i32 = 4;
/// Everything.
pub const CEL_LOG_TRACE: i32 = 5;

struct Sink {
    f: unsafe extern "C" fn(i32, *const c_char, *mut c_void),
    user: usize,
}

static SINK: RwLock<Option<Sink>> = RwLock::new(None);
static INSTALLED: AtomicBool = AtomicBool::new(false);

struct HostLogger;

impl log::Log for HostLogger {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::max_level()
    }
    fn log(&self, r: &log::Record) {
        if !self.enabled(r.metadata()) {
            return;
        }
        let Ok(sink) = SINK.read() else { return };
        if let Some(s) = sink.as_ref() {
            let msg = to_cstring(&r.args().to_string());
            // SAFETY: the host's callback with the host's user pointer; the message outlives the call.
            unsafe { (s.f)(r.level() as i32, msg.as_ptr(), s.user as *mut c_void) };
        }
    }
    fn flush(&self) {}
}

static LOGGER: HostLogger = HostLogger;

/// Sends the library's log records at `level` (`CEL_LOG_ERROR` .. `CEL_LOG_TRACE`) and more
/// severe to `callback` (NULL or `CEL_LOG_OFF` stops them). Process-wide. Fails with
/// `CEL_ERR_WRONG_STATE` if the process already has another Rust `log` logger.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_set_log_callback(callback: cel_log_fn, user: *mut c_void, level: i32) -> i32 {
    guard_free("cel_set_log_callback", || {
        if !(CEL_LOG_OFF..=CEL_LOG_TRACE).contains(&level) {
            return Err(CelError::arg("level", format!("must be CEL_LOG_OFF (0) .. CEL_LOG_TRACE (5), got {level}")));
        }
        if !INSTALLED.load(Ordering::Acquire) {
            log::set_logger(&LOGGER).map_err(|_| {
                CelError::state("the process already has a Rust `log` logger; cel3d's records go to it")
            })?;
            INSTALLED.store(true, Ordering::Release);
        }
        let filter = match (callback, level) {
            (None, _) | (_, CEL_LOG_OFF) => log::LevelFilter::Off,
            (_, 1) => log::LevelFilter::Error,
            (_, 2) => log::LevelFilter::Warn,
            (_, 3) => log::LevelFilter::Info,
            (_, 4) => log::LevelFilter::Debug,
            _ => log::LevelFilter::Trace,
        };
        let mut sink = SINK.write().map_err(|_| CelError::state("log sink lock poisoned"))?;
        *sink = callback.map(|f| Sink { f, user: user as usize });
        log::set_max_level(filter);
        Ok(CEL_OK)
    })
}
