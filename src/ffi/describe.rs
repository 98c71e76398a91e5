//! `cel_grid_*`, `cel_boundary_*`, `cel_material_*`, `cel_region_*`, `cel_velocity_*`: the
//! description of a simulation (describing state only).

use std::ffi::c_char;

use super::{CEL_OK, arg_array, arg_slice, arg_str, cel_sim, guard, out_ptr};
use crate::error::{CelError, Result, Status};
use crate::kernels::halo::BoundaryKind;
use crate::materials::{JohnsonCook, Material, MieGruneisen, Strength};
use crate::mesh::{Axis, GradedSegment};
use crate::regions::Shape;
use crate::sim::{Deposit, Region, Simulation, Thermo, VelocityInit};

fn axis_arg(axis: i32) -> Result<usize> {
    if (0..3).contains(&axis) {
        Ok(axis as usize)
    } else {
        Err(CelError::arg("axis", format!("must be 0 (x), 1 (y) or 2 (z), got {axis}")))
    }
}

fn cells_arg(cells: i64) -> Result<usize> {
    if (1..=crate::mesh::MAX_CELLS_PER_AXIS as i64).contains(&cells) {
        Ok(cells as usize)
    } else {
        Err(CelError::arg("cells", format!("must be in 1..2^24, got {cells}")))
    }
}

/// Sets axis `axis` (0 = x, 1 = y, 2 = z) to `cells` equal cells on `[lo, hi]` (m).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_grid_set_uniform(sim: *mut cel_sim, axis: i32, lo: f64, hi: f64, cells: i64) -> i32 {
    guard("cel_grid_set_uniform", sim, |s| {
        let d = axis_arg(axis)?;
        s.set_axis(d, Axis::uniform(lo, hi, cells_arg(cells)?)?)?;
        Ok(CEL_OK)
    })
}

/// Sets axis `axis` from `count` strictly increasing node coordinates (m): `count - 1` cells.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_grid_set_nodes(sim: *mut cel_sim, axis: i32, nodes: *const f64, count: i64) -> i32 {
    guard("cel_grid_set_nodes", sim, |s| {
        let d = axis_arg(axis)?;
        if nodes.is_null() {
            return Err(CelError::new(Status::ErrNull, "argument 'nodes' is NULL"));
        }
        cells_arg(count.saturating_sub(1))?;
        let x = arg_slice("nodes", nodes, count)?;
        for (i, w) in x.windows(2).enumerate() {
            if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
                return Err(CelError::arg(
                    "nodes",
                    format!("must be finite and strictly increasing (entries {i}, {})", i + 1),
                ));
            }
        }
        s.set_axis(d, Axis { nodes: x.to_vec() })?;
        Ok(CEL_OK)
    })
}

/// Sets a graded axis from `count` segments, 4 doubles each: start, end, cell size at start,
/// cell size at end (m). Sizes vary geometrically within a segment; segments must touch.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_grid_set_graded(sim: *mut cel_sim, axis: i32, segments: *const f64, count: i64) -> i32 {
    guard("cel_grid_set_graded", sim, |s| {
        let d = axis_arg(axis)?;
        let v = arg_slice("segments", segments, count.checked_mul(4).unwrap_or(-1))?;
        let segs: Vec<GradedSegment> =
            v.chunks(4).map(|c| GradedSegment { start: c[0], end: c[1], size_start: c[2], size_end: c[3] }).collect();
        s.set_axis(d, Axis::graded(&segs)?)?;
        Ok(CEL_OK)
    })
}

/// Sets the boundary of one face: `axis` 0-2, `side` 0 = low, 1 = high, `kind` "symmetry"
/// (mirror plane), "wall" (rigid, no penetration, free slip: numerically the same mirror) or
/// "outflow" (transmitting: zero-gradient ghost cells) or "non_reflecting" (absorbing, for
/// solid targets: the face's nodes feel the material inside plus a dashpot traction of
/// density times longitudinal wave speed times the normal velocity, and density times shear
/// wave speed times the tangential velocity, so waves at normal incidence leave without
/// reflection and the face never adds energy; material crosses it as through "outflow").
/// Default: symmetry on every face.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_boundary_set(sim: *mut cel_sim, axis: i32, side: i32, kind: *const c_char) -> i32 {
    guard("cel_boundary_set", sim, |s| {
        let d = axis_arg(axis)?;
        if !(0..2).contains(&side) {
            return Err(CelError::arg("side", format!("must be 0 (low) or 1 (high), got {side}")));
        }
        let k = arg_str("kind", kind)?;
        let kind = BoundaryKind::from_name(k)
            .ok_or_else(|| CelError::unknown("boundary kind (symmetry, outflow, non_reflecting)", k))?;
        s.set_boundary(d, side as usize, kind)?;
        Ok(CEL_OK)
    })
}

fn add_material(s: &mut Simulation, m: Material, id: *mut i32) -> Result<i32> {
    out_ptr("id", id)?;
    let i = s.add_material(m)?;
    // SAFETY: checked non-NULL.
    unsafe { *id = i as i32 };
    Ok(CEL_OK)
}

/// Declares an ideal gas `p = (gamma - 1) rho e`; its id goes to `*id`. Names are 1-64
/// characters of [A-Za-z0-9_-] and unique.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_material_add_ideal_gas(
    sim: *mut cel_sim,
    name: *const c_char,
    gamma: f64,
    id: *mut i32,
) -> i32 {
    guard("cel_material_add_ideal_gas", sim, |s| {
        let n = arg_str("name", name)?;
        add_material(s, Material::ideal_gas(n, gamma)?, id)
    })
}

/// Declares void (empty space: no mass, zero pressure, no state arrays). Cells no region
/// covers become void when a void material is declared.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_material_add_void(sim: *mut cel_sim, name: *const c_char, id: *mut i32) -> i32 {
    guard("cel_material_add_void", sim, |s| {
        let n = arg_str("name", name)?;
        add_material(s, Material::void(n)?, id)
    })
}

/// Declares a Mie-Grueneisen solid (seed Eq. 27, LS-DYNA form): reference density `rho0`
/// (kg/m^3), bulk sound speed `c0` (m/s), `gamma0`, volume correction `a`, Us-up coefficients
/// `s1`, `s2`, `s3`. No strength until `cel_material_set_elastic_plastic` or
/// `cel_material_set_johnson_cook`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_material_add_mie_gruneisen(
    sim: *mut cel_sim,
    name: *const c_char,
    rho0: f64,
    c0: f64,
    gamma0: f64,
    a: f64,
    s1: f64,
    s2: f64,
    s3: f64,
    id: *mut i32,
) -> i32 {
    guard("cel_material_add_mie_gruneisen", sim, |s| {
        let n = arg_str("name", name)?;
        let mg = MieGruneisen { rho0, c0, gamma0, a, s1, s2, s3 };
        add_material(s, Material::mie_gruneisen(n, mg)?, id)
    })
}

/// Declares a material from a preset ("air", "rebar-steel", "steel-42crmo4", "copper-ofhc",
/// "steel-4340", "hjc-23mpa", "hjc-48mpa"; docs/API.md lists their parameters and sources)
/// under the name `name`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_material_add_preset(
    sim: *mut cel_sim,
    preset: *const c_char,
    name: *const c_char,
    id: *mut i32,
) -> i32 {
    guard("cel_material_add_preset", sim, |s| {
        let p = arg_str("preset", preset)?;
        let n = arg_str("name", name)?;
        add_material(s, crate::presets::material(p, n)?, id)
    })
}

/// Number of HJC parameters (the length of the arrays of `cel_material_add_hjc`).
pub const CEL_HJC_PARAMETERS: i32 = 20;

/// Declares an HJC concrete (seed Eqs. 9-14: HJC pressure, strength and damage) from `count` =
/// `CEL_HJC_PARAMETERS` doubles in this order (SI): density (kg/m^3), shear_modulus (Pa), A, B,
/// C, N, fc (Pa), T (Pa), efmin, eps0 (1/s), smax, p_crush (Pa), mu_crush, p_lock (Pa), mu_lock,
/// D1, D2, K1, K2, K3 (Pa). Ill-posed values (mu_lock <= mu_crush, p_lock <= p_crush, fc <= 0,
/// a non-monotone dense curve, ...) are rejected with a message naming the parameter.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_material_add_hjc(
    sim: *mut cel_sim,
    name: *const c_char,
    params: *const f64,
    count: i32,
    id: *mut i32,
) -> i32 {
    guard("cel_material_add_hjc", sim, |s| {
        let n = arg_str("name", name)?;
        let p = hjc_params(params, count)?;
        add_material(s, Material::hjc(n, p)?, id)
    })
}

fn hjc_count(count: i32) -> Result<()> {
    if count == CEL_HJC_PARAMETERS {
        return Ok(());
    }
    Err(CelError::new(
        Status::ErrSize,
        format!("argument 'count': the HJC model has {CEL_HJC_PARAMETERS} parameters, got {count}"),
    ))
}

fn hjc_params(params: *const f64, count: i32) -> Result<crate::hjc::HjcParams> {
    hjc_count(count)?;
    let v = arg_array::<20>("params", params)?;
    Ok(crate::hjc::HjcParams::from_array(v))
}

/// Copies the parameters of HJC preset `preset` ("hjc-23mpa", "hjc-48mpa") into `params`
/// (`count` = `CEL_HJC_PARAMETERS`, the order of `cel_material_add_hjc`), so that a host can
/// start from a preset and change a few values. Needs no simulation handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_hjc_preset_parameters(preset: *const c_char, params: *mut f64, count: i32) -> i32 {
    super::guard_free("cel_hjc_preset_parameters", || {
        let p = arg_str("preset", preset)?;
        hjc_count(count)?;
        out_ptr("params", params)?;
        let crate::materials::Model::Hjc(h) = crate::presets::material(p, "preset")?.model else {
            return Err(CelError::arg("preset", format!("'{p}' is not an HJC preset (hjc-23mpa, hjc-48mpa)")));
        };
        // SAFETY: the caller promises `count` writable doubles; count was checked.
        let out = unsafe { std::slice::from_raw_parts_mut(params, CEL_HJC_PARAMETERS as usize) };
        out.copy_from_slice(&h.p.as_array());
        Ok(CEL_OK)
    })
}

/// Gives a solid elastic-perfectly plastic strength: shear modulus (Pa), yield stress (Pa).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_material_set_elastic_plastic(
    sim: *mut cel_sim,
    material: i32,
    shear_modulus: f64,
    yield_stress: f64,
) -> i32 {
    guard("cel_material_set_elastic_plastic", sim, |s| {
        let m = material_arg(s, material)?;
        s.set_strength(m, Strength::ElasticPlastic { shear_modulus, yield_stress })?;
        Ok(CEL_OK)
    })
}

/// Gives a solid Johnson-Cook strength: Y = (A + B ep^n)(1 + C ln(rate/rate0))(1 - T*^m), with
/// shear modulus (Pa), A and B (Pa), n, C, m, reference rate (1/s), room and melt temperature
/// (K), specific heat (J/(kg K)); temperature from adiabatic heating T = T_room + e / c_p.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_material_set_johnson_cook(
    sim: *mut cel_sim,
    material: i32,
    shear_modulus: f64,
    a: f64,
    b: f64,
    n: f64,
    c: f64,
    m: f64,
    reference_rate: f64,
    room_temperature: f64,
    melt_temperature: f64,
    specific_heat: f64,
) -> i32 {
    guard("cel_material_set_johnson_cook", sim, |s| {
        let id = material_arg(s, material)?;
        let jc = JohnsonCook {
            shear_modulus,
            a,
            b,
            n,
            c,
            m,
            rate0: reference_rate,
            t_room: room_temperature,
            t_melt: melt_temperature,
            specific_heat,
        };
        s.set_strength(id, Strength::JohnsonCook(jc))?;
        Ok(CEL_OK)
    })
}

/// Sets a material's transport priority in the fuzzy-interface remap: from a mixed donor cell,
/// higher priorities are drained first; equal priorities share by volume fraction (default 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_material_set_priority(sim: *mut cel_sim, material: i32, priority: i32) -> i32 {
    guard("cel_material_set_priority", sim, |s| {
        let m = material_arg(s, material)?;
        s.set_priority(m, priority)?;
        Ok(CEL_OK)
    })
}

pub(crate) fn material_arg(s: &Simulation, id: i32) -> Result<usize> {
    if id < 0 || id as usize >= s.materials.len() {
        return Err(CelError::new(
            Status::ErrUnknown,
            format!("argument 'material': unknown material id {id} ({} declared)", s.materials.len()),
        ));
    }
    Ok(id as usize)
}

/// The material id and the optional velocity (NULL = rest) every region fill takes.
fn region_args(s: &Simulation, material: i32, velocity: *const f64) -> Result<(usize, [f64; 3])> {
    let m = material_arg(s, material)?;
    let v = if velocity.is_null() { [0.0; 3] } else { arg_array::<3>("velocity", velocity)? };
    Ok((m, v))
}

fn fill(s: &mut Simulation, material: i32, shape: Shape, density: f64, sie: f64, velocity: *const f64) -> Result<i32> {
    let (m, velocity) = region_args(s, material, velocity)?;
    s.add_region(Region { material: m, shape, density, thermo: Thermo::Sie(sie), velocity })?;
    Ok(CEL_OK)
}

/// Fills the whole domain with `material` at `density` (kg/m^3) and specific internal energy
/// `sie` (J/kg); `velocity` (3 doubles, m/s) may be NULL for rest. Regions paint in call order:
/// a later region replaces the covered fraction of every cell it touches.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_region_fill_all(
    sim: *mut cel_sim,
    material: i32,
    density: f64,
    sie: f64,
    velocity: *const f64,
) -> i32 {
    guard("cel_region_fill_all", sim, |s| fill(s, material, Shape::All, density, sie, velocity))
}

/// Fills the axis-aligned box `[lo, hi]` (3 doubles each, m); cells cut by the box get the
/// exact covered volume fraction. See `cel_region_fill_all` for the other arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_region_fill_box(
    sim: *mut cel_sim,
    material: i32,
    lo: *const f64,
    hi: *const f64,
    density: f64,
    sie: f64,
    velocity: *const f64,
) -> i32 {
    guard("cel_region_fill_box", sim, |s| {
        let shape = Shape::Box { lo: arg_array("lo", lo)?, hi: arg_array("hi", hi)? };
        fill(s, material, shape, density, sie, velocity)
    })
}

/// Fills a sphere (`centre` 3 doubles, `radius`, m); cut cells get sampled volume fractions
/// (control "fill_samples" per axis).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_region_fill_sphere(
    sim: *mut cel_sim,
    material: i32,
    centre: *const f64,
    radius: f64,
    density: f64,
    sie: f64,
    velocity: *const f64,
) -> i32 {
    guard("cel_region_fill_sphere", sim, |s| {
        let shape = Shape::Sphere { centre: arg_array("centre", centre)?, radius };
        fill(s, material, shape, density, sie, velocity)
    })
}

/// Fills a finite cylinder: disc centre `base` (3 doubles), `axis` vector (3 doubles; its
/// length is the cylinder's length), `radius` (m).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_region_fill_cylinder(
    sim: *mut cel_sim,
    material: i32,
    base: *const f64,
    axis: *const f64,
    radius: f64,
    density: f64,
    sie: f64,
    velocity: *const f64,
) -> i32 {
    guard("cel_region_fill_cylinder", sim, |s| {
        let shape = Shape::Cylinder { base: arg_array("base", base)?, axis: arg_array("axis", axis)?, radius };
        fill(s, material, shape, density, sie, velocity)
    })
}

/// Fills from a caller array of volume fractions, one per cell, x fastest (`[nz][ny][nx]` in
/// C), each in [0, 1]; `len` must equal nx*ny*nz (set the grid first). The data is copied.
/// Node velocities are set where the surrounding cells are at least half covered.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_region_fill_fractions(
    sim: *mut cel_sim,
    material: i32,
    fractions: *const f64,
    len: i64,
    density: f64,
    sie: f64,
    velocity: *const f64,
) -> i32 {
    guard("cel_region_fill_fractions", sim, |s| {
        let f = arg_slice("fractions", fractions, len)?;
        fill(s, material, Shape::Fractions(f.to_vec()), density, sie, velocity)
    })
}

/// Fills the closed triangulated surface of an STL file (`path`, ASCII or binary) with
/// `material`: the volume fraction of each cell by sub-cell sampling (control `fill_samples`).
/// `scale` is metres per file unit (1 for m, 0.001 for mm). Set the grid first. An open
/// surface, an unreadable file or a surface outside the grid is refused with the reason;
/// zero-area triangles are dropped, and a surface far larger or smaller than the grid is
/// warned about through the log callback. See `cel_region_fill_all` for the other arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_region_fill_stl(
    sim: *mut cel_sim,
    material: i32,
    path: *const c_char,
    scale: f64,
    density: f64,
    sie: f64,
    velocity: *const f64,
) -> i32 {
    guard("cel_region_fill_stl", sim, |s| {
        let p = arg_str("path", path)?;
        let (m, velocity) = region_args(s, material, velocity)?;
        let (surface, notes) = crate::stl::read(std::path::Path::new(p), scale)?;
        if notes.degenerate > 0 {
            log::warn!("{p}: {} zero-area triangles dropped", notes.degenerate);
        }
        s.add_surface_region(m, &surface, density, Thermo::Sie(sie), velocity)?;
        Ok(CEL_OK)
    })
}

/// Host geometry test for `cel_region_fill_function`: `x` points to 3 doubles (m); return a
/// value <= 0 inside the solid and > 0 outside (a signed distance, or -1 / +1).
pub type cel_inside_fn = Option<unsafe extern "C" fn(x: *const f64, user: *mut std::ffi::c_void) -> f64>;

/// Fills where the host's `inside` function is <= 0, by sub-cell sampling (control
/// `fill_samples` per axis; the function is called at every sample point of every cell, during
/// this call only). Set the grid first. See `cel_region_fill_all` for the other arguments.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_region_fill_function(
    sim: *mut cel_sim,
    material: i32,
    inside: cel_inside_fn,
    user: *mut std::ffi::c_void,
    density: f64,
    sie: f64,
    velocity: *const f64,
) -> i32 {
    guard("cel_region_fill_function", sim, |s| {
        let f = inside.ok_or_else(|| CelError::new(Status::ErrNull, "argument 'inside' is NULL"))?;
        let (m, velocity) = region_args(s, material, velocity)?;
        // SAFETY: the host's function with the host's user pointer, on a 3-double point.
        let test = |x: [f64; 3]| unsafe { f(x.as_ptr(), user) } <= 0.0;
        s.add_function_region(m, test, density, Thermo::Sie(sie), velocity)?;
        Ok(CEL_OK)
    })
}

/// Adds `energy` (J, inside the domain: for an octant, an eighth of the full blast) to the
/// cells whose centre lies within `radius` (m) of `centre`, shared by mass; with radius 0 (or
/// no centre inside) the cell holding `centre` gets it all. Applied after the regions.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_region_deposit_energy(
    sim: *mut cel_sim,
    centre: *const f64,
    radius: f64,
    energy: f64,
) -> i32 {
    guard("cel_region_deposit_energy", sim, |s| {
        s.add_deposit(Deposit { centre: arg_array("centre", centre)?, radius, energy })?;
        Ok(CEL_OK)
    })
}

/// Sets every node velocity to `speed * (x - centre) / |x - centre|` (m/s; negative = inflow
/// towards `centre`, as in the Noh problem). Applied after the regions.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_velocity_set_radial(sim: *mut cel_sim, centre: *const f64, speed: f64) -> i32 {
    guard("cel_velocity_set_radial", sim, |s| {
        s.add_velocity(VelocityInit::Radial { centre: arg_array("centre", centre)?, speed })?;
        Ok(CEL_OK)
    })
}
