//! `cel_field_*`, `cel_sim_summary`, `cel_output_write`: reading results.

use std::ffi::c_char;

use super::{CEL_OK, arg_str, cel_sim, guard, out_ptr, write_sized};
use crate::error::{CelError, Status};

/// Shape of a cell field: `shape[0..3] = {nx, ny, nz}` (the array is x fastest, i.e.
/// `[nz][ny][nx]` in C, `(nx, ny, nz)` in Fortran). Fields: "density" (kg/m^3, mixture),
/// "pressure" (Pa), "sie" (J/kg, mass-weighted), "sound_speed" (m/s), "velocity_x|y|z" (m/s,
/// cell average of the 8 nodes), "viscosity" (Pa, the sum of the three directional artificial
/// viscosities of the current state, which the next step uses), and with more than one material
/// "volume_fraction/<material>", "material_density/<material>", "material_sie/<material>",
/// "material_pressure/<material>" (multi-material scenes), "plastic_strain", "material_plastic_strain/<material>"
/// (materials with strength), "damage", "material_damage/<material>" (HJC). On a handle from
/// `cel_sim_create_mpi`, after initialisation, the shape is this rank's box (`cel_sim_local_box`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_field_shape(sim: *const cel_sim, name: *const c_char, shape: *mut i64) -> i32 {
    guard("cel_field_shape", sim as *mut cel_sim, |s| {
        let n = arg_str("name", name)?;
        out_ptr("shape", shape)?;
        if !s.field_names().iter().any(|f| f == n) {
            return Err(CelError::unknown_among("field", n, &s.field_names().join(", ")));
        }
        let c = match s.solver.as_ref() {
            Some(solver) => solver.grid.cells,
            None => s.cells()?,
        };
        // SAFETY: checked non-NULL; the header says shape holds 3 int64_t.
        let out = unsafe { std::slice::from_raw_parts_mut(shape, 3) };
        for d in 0..3 {
            out[d] = c[d] as i64;
        }
        Ok(CEL_OK)
    })
}

/// Copies cell field `name` into `buffer`, which holds `len` doubles; `len` must equal
/// nx*ny*nz of `cel_field_shape` (under MPI: this rank's box). The buffer stays the caller's.
/// Running state only.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_field_read(sim: *const cel_sim, name: *const c_char, buffer: *mut f64, len: i64) -> i32 {
    guard("cel_field_read", sim as *mut cel_sim, |s| {
        let n = arg_str("name", name)?;
        out_ptr("buffer", buffer)?;
        let cells = s.running("cel_field_read")?.grid.interior_cells();
        if len != cells as i64 {
            return Err(CelError::new(
                Status::ErrSize,
                format!("argument 'len': field '{n}' has {cells} values, got len = {len}"),
            ));
        }
        // SAFETY: the caller promises len writable doubles.
        let out = unsafe { std::slice::from_raw_parts_mut(buffer, cells) };
        s.read_field(n, out)?;
        Ok(CEL_OK)
    })
}

/// Conserved totals of the domain. Set `struct_size = sizeof(cel_summary)` before the call.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct cel_summary {
    /// `sizeof(cel_summary)` as compiled by the caller (in).
    pub struct_size: i64,
    /// Simulated time, s.
    pub time: f64,
    /// Completed cycles.
    pub cycle: i64,
    /// Mass, kg.
    pub mass: f64,
    /// Momentum of the target plus the rigid projectile's domain share, kg m/s.
    pub momentum: [f64; 3],
    /// Internal energy, J.
    pub internal_energy: f64,
    /// Kinetic energy of the target, J.
    pub kinetic_energy: f64,
    /// Internal + kinetic energy, plus the projectile's kinetic energy (domain share), J.
    pub total_energy: f64,
    /// (mass - initial mass) / initial mass.
    pub mass_error: f64,
    /// (total energy - initial) / initial.
    pub energy_error: f64,
    /// Last time step, s.
    pub dt: f64,
    /// Mass that came in through the open (`outflow`, `non_reflecting`) faces over the run,
    /// kg (negative: it went out).
    pub mass_in: f64,
    /// Momentum that came in through the open faces over the run (the ghost cells' impulse
    /// on the face nodes included), kg m/s.
    pub momentum_in: [f64; 3],
    /// Energy that came in through the open faces over the run (the ghost cells' work on the
    /// face nodes included), J.
    pub energy_in: f64,
    /// Energy the `non_reflecting` faces' dashpots took out over the run, J (>= 0).
    pub energy_absorbed: f64,
    /// (mass - mass_in - initial mass) / initial mass: zero to round-off.
    pub mass_balance_error: f64,
    /// (total energy - energy_in + energy_absorbed - initial) / initial: what the solver itself
    /// created or lost.
    pub energy_balance_error: f64,
}

/// Fills `*out` with the current totals (running state). Only the first `out->struct_size`
/// bytes are written.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_sim_summary(sim: *const cel_sim, out: *mut cel_summary) -> i32 {
    guard("cel_sim_summary", sim as *mut cel_sim, |s| {
        out_ptr("out", out)?;
        // SAFETY: checked non-NULL; read the caller's size first.
        let size = unsafe { super::struct_size(out, "out->struct_size", "cel_summary") }?;
        let solver = s.running("cel_sim_summary")?;
        let pool = s.pool.as_ref().unwrap();
        let t = pool.install(|| solver.totals());
        let rel = |a: f64, b: f64| if b != 0.0 { (a - b) / b } else { a - b };
        let (mass_in, momentum_in, energy_in) = pool.install(|| solver.crossing_total());
        let absorbed = solver.energy_absorbed_total();
        let e0 = solver.initial.total_energy();
        let sum = cel_summary {
            struct_size: size,
            time: solver.time,
            cycle: solver.cycle as i64,
            mass: t.mass,
            momentum: t.total_momentum(),
            internal_energy: t.internal_energy,
            kinetic_energy: t.kinetic_energy,
            total_energy: t.total_energy(),
            mass_error: rel(t.mass, solver.initial.mass),
            energy_error: rel(t.total_energy(), solver.initial.total_energy()),
            dt: solver.dt_last,
            mass_in,
            momentum_in,
            energy_in,
            energy_absorbed: absorbed,
            mass_balance_error: rel(t.mass - mass_in, solver.initial.mass),
            energy_balance_error: rel(t.total_energy() - energy_in + absorbed, e0),
        };
        // SAFETY: the caller declared `size` bytes at `out`.
        unsafe { super::write_sized(&sum, out, size) };
        Ok(CEL_OK)
    })
}

/// Writes the current state into directory `dir` (created if missing): `fields_<cycle>.h5`
/// (needs the hdf5 feature, else `CEL_ERR_NOT_BUILT`), the XDMF time series `fields.xmf`
/// that ParaView opens, `history.csv` and `summary.json`. Every file is written to a
/// temporary name and renamed, so a crash never leaves a half-written file.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_output_write(sim: *mut cel_sim, dir: *const c_char) -> i32 {
    guard("cel_output_write", sim, |s| {
        let d = arg_str("dir", dir)?;
        s.write_output(std::path::Path::new(d))?;
        Ok(CEL_OK)
    })
}

/// A zero-copy view of a stored field (`cel_field_view`). Element (i, j, k) of the interior,
/// 0 <= i < shape[0] etc., is `data[i * strides[0] + j * strides[1] + k * strides[2]]`. The
/// memory stays the library's: read only, valid until the next step, restart or destroy of
/// the handle. `base`, `padded` and `offset` describe the whole padded array (ghost layers
/// included), for Fortran's `c_f_pointer` (`cel_field_view_f` in the module does that).
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct cel_view {
    /// `sizeof(cel_view)` as compiled by the caller.
    pub struct_size: i64,
    /// First interior value.
    pub data: *const f64,
    /// Interior extent: cells for a cell field, cells + 1 for a node field.
    pub shape: [i64; 3],
    /// Element strides per axis (x is 1).
    pub strides: [i64; 3],
    /// Start of the padded array.
    pub base: *const f64,
    /// Padded extent per axis.
    pub padded: [i64; 3],
    /// Index of the first interior element per axis inside the padded array (0-based).
    pub offset: [i64; 3],
    /// 0 = cell-centred, 1 = node-centred.
    pub location: i32,
}

/// Fills `*view` with a zero-copy read-only view of field `name` (running state): "density",
/// "pressure", "sound_speed" (cell, mixture), "velocity_x|y|z" (node-centred: the solver's own
/// nodal velocities) and "volume_fraction/<material>" (multi-material scenes). Fields that are
/// computed when read (e.g. "sie", damage) are not viewable: `CEL_ERR_UNKNOWN`, use
/// `cel_field_read`. Set `view->struct_size`. Valid until the next step, restart or destroy.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_field_view(sim: *const cel_sim, name: *const c_char, view: *mut cel_view) -> i32 {
    guard("cel_field_view", sim as *mut cel_sim, |s| {
        let n = arg_str("name", name)?;
        out_ptr("view", view)?;
        // SAFETY: checked non-NULL; read the caller's size first.
        let size = unsafe { super::struct_size(view, "view->struct_size", "cel_view") }?;
        let (array, node) = s.field_array(n)?;
        let g = &s.running("cel_field_view")?.grid;
        let (dims, strides) = if node { (g.ndim(), g.nstride()) } else { (g.cdim(), g.cstride()) };
        let gh = crate::mesh::GHOST;
        let first = gh * (strides[0] + strides[1] + strides[2]);
        let v = cel_view {
            struct_size: size,
            // SAFETY: `first` lies inside the padded array.
            data: unsafe { array.as_ptr().add(first) },
            shape: std::array::from_fn(|d| (g.cells[d] + usize::from(node)) as i64),
            strides: strides.map(|x| x as i64),
            base: array.as_ptr(),
            padded: dims.map(|x| x as i64),
            offset: [gh as i64; 3],
            location: i32::from(node),
        };
        // SAFETY: `view` holds at least `size` bytes (the caller's struct).
        unsafe { write_sized(&v, view, size) };
        Ok(CEL_OK)
    })
}
