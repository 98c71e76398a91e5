//! `cel_sim_create_mpi` and the decomposition calls: a handle that runs on the ranks of the
//! host's communicator. The header does not include `<mpi.h>`: the communicator crosses as its
//! Fortran integer handle (`MPI_Comm_c2f(comm)` from C, the `INTEGER` of `use mpi`, or
//! `comm%MPI_VAL` of `use mpi_f08`). The library duplicates it, frees only the duplicate at
//! `cel_sim_destroy`, and never initialises or finalises MPI.

use super::{CEL_OK, cel_sim, guard, guard_free, out_ptr};
use crate::error::{CelError, Status};

/// Creates a handle (as `cel_sim_create`) whose simulation is decomposed over the ranks of the
/// communicator with Fortran handle `fortran_comm`. Every rank of the communicator must call
/// this and then make the same calls in the same order (describe, initialise, step, write):
/// steps, reductions and output are collective. MPI must be initialised by the host, with
/// `MPI_THREAD_SERIALIZED` or more (a lower level is accepted with a warning). Without the
/// `mpi` feature this returns `CEL_ERR_NOT_BUILT`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_create_mpi(
    config: *const super::sim::cel_config,
    fortran_comm: i32,
    out_sim: *mut *mut cel_sim,
) -> i32 {
    guard_free("cel_sim_create_mpi", || {
        out_ptr("out_sim", out_sim)?;
        // SAFETY: checked non-NULL.
        unsafe { *out_sim = std::ptr::null_mut() };
        #[cfg(feature = "mpi")]
        {
            // SAFETY: the host's communicator handle, valid during the call.
            let comm = unsafe { host_comm(fortran_comm) }?;
            // SAFETY: the caller's config or NULL.
            let mut h = unsafe { super::sim::new_handle(config) }?;
            h.inner.set_communicator(comm)?;
            // SAFETY: checked non-NULL.
            unsafe { *out_sim = Box::into_raw(h) };
            Ok(CEL_OK)
        }
        #[cfg(not(feature = "mpi"))]
        {
            let _ = (config, fortran_comm);
            Err(CelError::new(
                Status::ErrNotBuilt,
                "cel_sim_create_mpi: this library was built without the 'mpi' feature",
            ))
        }
    })
}

/// Restarts a checkpoint written by a handle on the ranks of a communicator (files `path` +
/// `.rank<r>of<n>`, as `cel_sim_checkpoint` wrote them) on the ranks of `fortran_comm`.
/// Collective. On the writers' rank count each rank reads its own file; on another, each reads
/// every file in turn and keeps its box of the automatic decomposition. Results continue bit
/// for bit either way. Per-rank files of two rank counts beside `path`: `CEL_ERR_IO`. Without
/// the `mpi` feature: `CEL_ERR_NOT_BUILT`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_restart_mpi(
    path: *const std::ffi::c_char,
    config: *const super::sim::cel_config,
    fortran_comm: i32,
    out_sim: *mut *mut cel_sim,
) -> i32 {
    guard_free("cel_sim_restart_mpi", || {
        out_ptr("out_sim", out_sim)?;
        // SAFETY: checked non-NULL.
        unsafe { *out_sim = std::ptr::null_mut() };
        let p = super::arg_str("path", path)?;
        #[cfg(feature = "mpi")]
        {
            // SAFETY: as in cel_sim_create_mpi.
            let comm = unsafe { host_comm(fortran_comm) }?;
            // SAFETY: the caller's config or NULL.
            let h = unsafe { super::sim::new_handle(config) }?;
            let sim = crate::checkpoint::read_on(
                std::path::Path::new(p),
                h.inner.threads,
                h.inner.memory_limit,
                std::sync::Arc::new(comm),
            )?;
            let h = Box::new(cel_sim { inner: sim, last_error: std::ffi::CString::default() });
            // SAFETY: checked non-NULL.
            unsafe { *out_sim = Box::into_raw(h) };
            Ok(CEL_OK)
        }
        #[cfg(not(feature = "mpi"))]
        {
            let _ = (p, config, fortran_comm);
            Err(CelError::new(
                Status::ErrNotBuilt,
                "cel_sim_restart_mpi: this library was built without the 'mpi' feature",
            ))
        }
    })
}

/// The duplicate of the host's communicator with Fortran handle `fortran_comm`.
///
/// # Safety
/// `fortran_comm` is a communicator handle of the host (checked against MPI_COMM_NULL).
#[cfg(feature = "mpi")]
unsafe fn host_comm(fortran_comm: i32) -> crate::error::Result<crate::comm::Comm> {
    if !mpi::environment::is_initialized() || mpi::environment::is_finalized() {
        return Err(CelError::new(Status::ErrMpi, "MPI is not initialised (call MPI_Init_thread first)"));
    }
    // SAFETY: rsmpi's C shim around MPI_Comm_f2c.
    let raw = unsafe { mpi::ffi::RSMPI_Comm_f2c(fortran_comm as mpi::ffi::MPI_Fint) };
    // SAFETY: reading MPI's null-handle constant.
    if raw == unsafe { mpi::ffi::RSMPI_COMM_NULL } {
        return Err(CelError::arg("fortran_comm", "is MPI_COMM_NULL"));
    }
    // SAFETY: a communicator handle of the host, valid during the call.
    unsafe { crate::comm::Comm::duplicate(raw) }
}

/// Sets the boxes per axis of the decomposition (before `cel_sim_initialize`); their product
/// must equal the rank count, and every box needs at least 4 cells per axis. 0, 0, 0 restores
/// the automatic choice (the factorisation with the least internal face area).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_set_decomposition(sim: *mut cel_sim, px: i32, py: i32, pz: i32) -> i32 {
    guard("cel_sim_set_decomposition", sim, |s| {
        if s.phase != crate::sim::Phase::Describing {
            return Err(CelError::state("cel_sim_set_decomposition: only allowed before cel_sim_initialize"));
        }
        s.decomposition = match (px, py, pz) {
            (0, 0, 0) => None,
            _ if px > 0 && py > 0 && pz > 0 => Some([px as usize, py as usize, pz as usize]),
            _ => {
                return Err(CelError::arg(
                    "px, py, pz",
                    format!("boxes per axis must all be positive (or all 0 for automatic), got {px}, {py}, {pz}"),
                ));
            }
        };
        Ok(CEL_OK)
    })
}

/// This rank's box of the grid (after `cel_sim_initialize`): the global index of its first
/// cell and its cell counts per axis (`offset[3]`, `cells[3]`), plus this rank and the rank
/// count. `cel_field_read` and the views give this box (x fastest); a single-rank handle's box
/// is the whole grid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_local_box(
    sim: *mut cel_sim,
    offset: *mut i64,
    cells: *mut i64,
    rank: *mut i32,
    ranks: *mut i32,
) -> i32 {
    guard("cel_sim_local_box", sim, |s| {
        out_ptr("offset", offset)?;
        out_ptr("cells", cells)?;
        out_ptr("rank", rank)?;
        out_ptr("ranks", ranks)?;
        let g = &s.running("cel_sim_local_box")?.grid;
        for d in 0..3 {
            // SAFETY: checked non-NULL; the caller passes arrays of 3.
            unsafe {
                *offset.add(d) = g.offset[d] as i64;
                *cells.add(d) = g.cells[d] as i64;
            }
        }
        // SAFETY: checked non-NULL.
        unsafe {
            *rank = s.comm.rank() as i32;
            *ranks = s.comm.size() as i32;
        }
        Ok(CEL_OK)
    })
}
