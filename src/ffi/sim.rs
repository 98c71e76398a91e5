//! `cel_sim_*`: handle lifecycle and time stepping.

use std::ffi::{CString, c_char, c_void};

use super::{CEL_ERR_NULL, CEL_OK, arg_str, cel_sim, guard, guard_free, out_ptr, set_thread_error};
use crate::error::{CelError, Status, check_finite};
use crate::sim::{Phase, Simulation};

/// Creation options. Set `struct_size = sizeof(cel_config)` so the struct can grow; fields
/// beyond the size the caller passes take their defaults. Pass NULL for all defaults.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct cel_config {
    /// `sizeof(cel_config)` as compiled by the caller.
    pub struct_size: i64,
    /// Threads of this handle's pool; 0 = `CEL_NUM_THREADS` or all cores.
    pub threads: i64,
    /// Memory budget for the fields in bytes; 0 = what the machine has available.
    pub memory_limit_bytes: i64,
}

/// Progress callback of `cel_sim_advance_to`: called after every step with the simulated time
/// (s) and cycle; return 0 to continue, non-zero to stop (the call then returns
/// `CEL_ERR_CANCELLED`).
pub type cel_progress_fn = Option<unsafe extern "C" fn(time: f64, cycle: i64, user: *mut c_void) -> i32>;

/// Creates a simulation handle in the *describing* state and stores it in `*out_sim`.
/// `config` may be NULL. On failure `*out_sim` is set to NULL and the message is in
/// `cel_last_error()`. Free with `cel_sim_destroy`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_create(config: *const cel_config, out_sim: *mut *mut cel_sim) -> i32 {
    guard_free("cel_sim_create", || {
        out_ptr("out_sim", out_sim)?;
        // SAFETY: checked non-NULL.
        unsafe { *out_sim = std::ptr::null_mut() };
        // SAFETY: the caller's config or NULL.
        let h = unsafe { new_handle(config) }?;
        // SAFETY: checked non-NULL.
        unsafe { *out_sim = Box::into_raw(h) };
        Ok(CEL_OK)
    })
}

/// A new describing handle with the caller's config (NULL = defaults).
///
/// # Safety
/// `config` is NULL or points to the caller's `cel_config` prefix of `struct_size` bytes.
pub(crate) unsafe fn new_handle(config: *const cel_config) -> crate::error::Result<Box<cel_sim>> {
    let mut sim = Simulation::new();
    // SAFETY: per the contract.
    let c = unsafe { read_config(config) }?;
    sim.threads = c.threads as usize;
    sim.memory_limit = c.memory_limit_bytes as usize;
    Ok(Box::new(cel_sim { inner: sim, last_error: CString::default() }))
}

/// Reads the caller's prefix of a `cel_config` (NULL = defaults), validated.
unsafe fn read_config(config: *const cel_config) -> crate::error::Result<cel_config> {
    let mut c = cel_config { struct_size: std::mem::size_of::<cel_config>() as i64, threads: 0, memory_limit_bytes: 0 };
    if config.is_null() {
        return Ok(c);
    }
    // SAFETY: read the size first, then only the fields the caller's struct has.
    let size = unsafe { super::struct_size(config, "config.struct_size", "cel_config") }?;
    let n = (size as usize).min(std::mem::size_of::<cel_config>());
    // SAFETY: copy the caller's prefix of the struct.
    unsafe { std::ptr::copy_nonoverlapping(config as *const u8, &mut c as *mut cel_config as *mut u8, n) };
    if c.threads < 0 || c.threads > 4096 {
        return Err(CelError::arg("config.threads", format!("must be in 0..4096, got {}", c.threads)));
    }
    if c.memory_limit_bytes < 0 {
        return Err(CelError::arg("config.memory_limit_bytes", format!("must be >= 0, got {}", c.memory_limit_bytes)));
    }
    Ok(c)
}

/// Writes a checkpoint of a running handle to `path` (UTF-8): the complete state, so that
/// `cel_sim_restart` continues the run bit for bit. Written to a temporary name, flushed and
/// renamed, so a crash never leaves a partial checkpoint under `path`. Format: docs/OUTPUT.md.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_checkpoint(sim: *mut cel_sim, path: *const c_char) -> i32 {
    guard("cel_sim_checkpoint", sim, |s| {
        let p = arg_str("path", path)?;
        if p.is_empty() {
            return Err(CelError::arg("path", "is empty"));
        }
        crate::checkpoint::write(s, std::path::Path::new(p))?;
        Ok(CEL_OK)
    })
}

/// Creates a running handle from a checkpoint written by `cel_sim_checkpoint` (or the runner's
/// `--checkpoint-every`; a multi-rank one, `path` + `.rank<r>of<n>`, is gathered onto this one
/// rank) and stores it in `*out_sim`; `config` (may be NULL) sets threads and
/// memory budget as for `cel_sim_create` (results do not depend on the thread count). A
/// truncated, damaged or foreign file is rejected (`CEL_ERR_IO`, nothing loaded, `*out_sim`
/// NULL). Free with `cel_sim_destroy`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_restart(
    path: *const c_char,
    config: *const cel_config,
    out_sim: *mut *mut cel_sim,
) -> i32 {
    guard_free("cel_sim_restart", || {
        out_ptr("out_sim", out_sim)?;
        // SAFETY: checked non-NULL.
        unsafe { *out_sim = std::ptr::null_mut() };
        let p = arg_str("path", path)?;
        // SAFETY: the caller's config or NULL.
        let c = unsafe { read_config(config) }?;
        let sim = crate::checkpoint::read(std::path::Path::new(p), c.threads as usize, c.memory_limit_bytes as usize)?;
        let h = Box::new(cel_sim { inner: sim, last_error: CString::default() });
        // SAFETY: checked non-NULL.
        unsafe { *out_sim = Box::into_raw(h) };
        Ok(CEL_OK)
    })
}

/// Destroys a handle and sets `*sim` to NULL. Accepts NULL and `*sim == NULL` (no-op).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_destroy(sim: *mut *mut cel_sim) {
    if sim.is_null() {
        return;
    }
    // SAFETY: the caller passes the address of a handle pointer from cel_sim_create.
    let p = unsafe { *sim };
    if p.is_null() {
        return;
    }
    let _ = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        // SAFETY: p came from Box::into_raw in cel_sim_create and is destroyed once.
        drop(unsafe { Box::from_raw(p) });
    }));
    // SAFETY: checked non-NULL above.
    unsafe { *sim = std::ptr::null_mut() };
}

/// Full message of the last failed call on this handle ("" if none). Owned by the handle,
/// valid until the next failing call on it or its destruction. NULL handle gives a static
/// message.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_last_error(sim: *const cel_sim) -> *const c_char {
    if sim.is_null() {
        return c"argument 'sim' is NULL".as_ptr();
    }
    // SAFETY: valid handle per the contract.
    unsafe { (*sim).last_error.as_ptr() }
}

/// Sets a numerical control before `cel_sim_initialize`. Names: "cfl" (0-1, default 0.5),
/// "dt_growth" (>= 1, default 1.1), "dt_initial_fraction" (default 0.1), "dt_min_fraction"
/// (collapse threshold, default 1e-6), "dt_max" (s), "viscosity_quadratic" (default 1.0),
/// "viscosity_linear" (default 0.5), "hourglass" (hourglass viscosity of solids, 0-0.5,
/// default 0.1, 0 = off), "kinetic_energy_fix" (1 or 0, default 1), "cfl_unchecked"
/// (1 accepts cfl >= 1, for scenes built to go unstable; default 0), "contact_band" (nodes
/// outside the projectile's surface its contact acts on, in cells, 0-2, default 1),
/// "exclusion_paid" (1: the projectile pays the work of squeezing target out of its volume;
/// 0, default: that work is reported as energy created), "pressure_relaxation" (1, default:
/// gases and Mie-Grueneisen materials sharing a cell relax to a common pressure after the
/// Lagrangian phase; 0: equal strain alone), "interface_compression" (1, default: the volume
/// leaving a mixed cell is shared by compressive Hyper-C face fractions, so an interface stays
/// about a cell wide; 0: van Leer face fractions),
/// "fill_samples" (sub-cell samples per axis for curved regions, 1-64, default 4),
/// "history_every" (cycles between history rows, >= 1, default 1).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_set_control(sim: *mut cel_sim, name: *const c_char, value: f64) -> i32 {
    guard("cel_sim_set_control", sim, |s| {
        let n = arg_str("name", name)?;
        s.set_control(n, value)?;
        Ok(CEL_OK)
    })
}

/// Builds the grid, allocates only the fields the declared materials need, paints the regions
/// in the order given and computes the initial state. Moves the handle to the running state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_initialize(sim: *mut cel_sim) -> i32 {
    guard("cel_sim_initialize", sim, |s| {
        s.initialize()?;
        Ok(CEL_OK)
    })
}

/// Takes one stable time step. `dt_taken` (may be NULL) receives the step in seconds.
/// On an instability the call returns `CEL_ERR_UNSTABLE` naming cycle, time, cell, material
/// and field, and the handle is poisoned (its fields stay as they were after the last good
/// step is not guaranteed: write output only from healthy handles).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_step(sim: *mut cel_sim, dt_taken: *mut f64) -> i32 {
    guard("cel_sim_step", sim, |s| {
        let dt = s.step(f64::INFINITY)?;
        if !dt_taken.is_null() {
            // SAFETY: caller's pointer, checked non-NULL.
            unsafe { *dt_taken = dt };
        }
        Ok(CEL_OK)
    })
}

/// Takes one step no longer than `dt_max` (s, > 0; the host's cap: its own stability limit,
/// output or coupling times). `dt_taken` (may be NULL) receives the step taken, which is the
/// smaller of `dt_max` and the stable step (`cel_sim_stable_dt`). Errors as `cel_sim_step`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_step_max(sim: *mut cel_sim, dt_max: f64, dt_taken: *mut f64) -> i32 {
    guard("cel_sim_step_max", sim, |s| {
        if !(dt_max > 0.0) {
            return Err(CelError::arg("dt_max", format!("must be > 0, got {dt_max}")));
        }
        let dt = s.step(dt_max)?;
        if !dt_taken.is_null() {
            // SAFETY: caller's pointer, checked non-NULL.
            unsafe { *dt_taken = dt };
        }
        Ok(CEL_OK)
    })
}

/// The step (s) the next uncapped `cel_sim_step` would take: CFL on the current state, the
/// growth limit and the `dt_max` control; nothing is advanced. Running state.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_stable_dt(sim: *mut cel_sim, dt: *mut f64) -> i32 {
    guard("cel_sim_stable_dt", sim, |s| {
        out_ptr("dt", dt)?;
        let v = s.stable_dt()?;
        // SAFETY: checked non-NULL.
        unsafe { *dt = v };
        Ok(CEL_OK)
    })
}

/// The cell that sets the stable step (`cel_sim_dt_limit`). Set `struct_size =
/// sizeof(cel_dt_limit)` before the call.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct cel_dt_limit {
    /// `sizeof(cel_dt_limit)` as compiled by the caller (in).
    pub struct_size: i64,
    /// Global cell index (i, j, k), 0-based; -1 when the box holds no mass.
    pub cell: [i64; 3],
    /// Axis along which it limits (0 x, 1 y, 2 z; -1 when none).
    pub axis: i64,
    /// Its material of largest volume fraction (void excluded; -1 when none).
    pub material: i64,
    /// The step this cell allows, CFL factor applied, s (infinity when none).
    pub step: f64,
    /// Cell width along `axis`, m.
    pub width: f64,
    /// Mixture sound speed of the cell, m/s.
    pub sound_speed: f64,
    /// Viscous speed sqrt(2 q / rho), m/s.
    pub viscous_speed: f64,
    /// Largest |velocity| along `axis` over the cell's nodes, m/s.
    pub flow_speed: f64,
}

/// Fills `*out` with the cell that limits the next step (running state): after preparing the
/// step as `cel_sim_stable_dt` does, the cell of smallest `width / (c_eff + |u|)`. Only the
/// first `out->struct_size` bytes are written. Under MPI the call is collective and gives the
/// cell of the calling rank's box (the rank whose `step` equals the stable step holds the
/// global one). The health check's error for a collapsed step names the same cell.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_dt_limit(sim: *mut cel_sim, out: *mut cel_dt_limit) -> i32 {
    guard("cel_sim_dt_limit", sim, |s| {
        out_ptr("out", out)?;
        // SAFETY: checked non-null; the caller owns the struct.
        let size = unsafe { super::struct_size(out, "out->struct_size", "cel_dt_limit") }?;
        let cfl = s.running("cel_sim_dt_limit")?.controls.cfl;
        let v = match s.dt_limit()? {
            Some((l, cell, main)) => cel_dt_limit {
                struct_size: size,
                cell: cell.map(|c| c as i64),
                axis: l.axis as i64,
                material: main.map_or(-1, |m| m as i64),
                step: cfl * l.time,
                width: l.width,
                sound_speed: l.sound_speed,
                viscous_speed: l.viscous_speed,
                flow_speed: l.flow_speed,
            },
            None => cel_dt_limit {
                struct_size: size,
                cell: [-1; 3],
                axis: -1,
                material: -1,
                step: f64::INFINITY,
                ..Default::default()
            },
        };
        // SAFETY: the caller declared `size` bytes at `out`.
        unsafe { super::write_sized(&v, out, size) };
        Ok(CEL_OK)
    })
}

/// Steps until the simulated time reaches `t_end` (s), landing on it exactly. `progress` may
/// be NULL; `user` is passed through. Returns `CEL_WARN_END_TIME` if `t_end` is not later than
/// the current time, `CEL_ERR_CANCELLED` if the callback asked to stop.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_advance_to(
    sim: *mut cel_sim,
    t_end: f64,
    progress: cel_progress_fn,
    user: *mut c_void,
) -> i32 {
    guard("cel_sim_advance_to", sim, |s| {
        check_finite("t_end", t_end)?;
        let now = s.running("cel_sim_advance_to")?.time;
        if t_end <= now {
            return Ok(Status::WarnEndTime.code());
        }
        s.advance_to(t_end, |t, c| match progress {
            // SAFETY: the host's callback with the host's user pointer.
            Some(f) => unsafe { f(t, c as i64, user) == 0 },
            None => true,
        })?;
        Ok(CEL_OK)
    })
}

/// Current simulated time in seconds (running state).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_time(sim: *const cel_sim, time: *mut f64) -> i32 {
    guard("cel_sim_time", sim as *mut cel_sim, |s| {
        out_ptr("time", time)?;
        let t = s.running("cel_sim_time")?.time;
        // SAFETY: checked non-NULL.
        unsafe { *time = t };
        Ok(CEL_OK)
    })
}

/// Completed cycles (running state).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_cycle(sim: *const cel_sim, cycle: *mut i64) -> i32 {
    guard("cel_sim_cycle", sim as *mut cel_sim, |s| {
        out_ptr("cycle", cycle)?;
        let c = s.running("cel_sim_cycle")?.cycle;
        // SAFETY: checked non-NULL.
        unsafe { *cycle = c as i64 };
        Ok(CEL_OK)
    })
}

/// Lifecycle state: 0 describing, 1 running, 2 poisoned; -1 for a NULL handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_state(sim: *const cel_sim) -> i32 {
    if sim.is_null() {
        set_thread_error("cel_sim_state: argument 'sim' is NULL");
        return CEL_ERR_NULL;
    }
    // SAFETY: valid handle per contract.
    match unsafe { &(*sim).inner.phase } {
        Phase::Describing => 0,
        Phase::Running => 1,
        Phase::Poisoned => 2,
    }
}
