//! `cel_rebar_*`: reinforcing bars carried by Lagrangian particles (describing state: bars,
//! mats, particles per cell; running state: the particles' readout). Units SI: m, kg/m^3.

use std::ffi::c_char;

use super::describe::material_arg;
use super::{CEL_OK, arg_array, arg_str, cel_sim, guard, out_ptr};
use crate::error::{CelError, Result, Status};
use crate::rebar::{Bar, Mat};

fn id_arg(name: &str, id: i32) -> Result<usize> {
    if id < 0 {
        return Err(CelError::arg(name, format!("must be >= 0, got {id}")));
    }
    Ok(id as usize)
}

/// Declares one straight bar of material `material` (a Mie-Grueneisen solid, e.g. preset
/// `rebar-steel`, that fills no region): a solid cylinder from `start[3]` to `end[3]` (m) of
/// `diameter` (m), with id `bar_id` (>= 0, reported with its particles). The bar is seeded with
/// particles at `cel_sim_initialize`; the scene then needs a void material.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_rebar_add_bar(
    sim: *mut cel_sim,
    material: i32,
    start: *const f64,
    end: *const f64,
    diameter: f64,
    bar_id: i32,
) -> i32 {
    guard("cel_rebar_add_bar", sim, |s| {
        let material = material_arg(s, material)?;
        let (start, end) = (arg_array::<3>("start", start)?, arg_array::<3>("end", end)?);
        s.add_bar(Bar { start, end, diameter, material, id: id_arg("bar_id", bar_id)? })?;
        Ok(CEL_OK)
    })
}

/// Declares `count` bars of material `material` from arrays, for hosts that hold their bar
/// geometry already: `starts` and `ends` are `3 * count` doubles (x, y, z of bar 0, then bar
/// 1, ...; m), `diameters` `count` doubles (m), `ids` `count` ints (NULL: the ids 0, 1, ...).
/// Either every bar is declared or, on an error (which names the bar), none.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_rebar_add_bars(
    sim: *mut cel_sim,
    material: i32,
    count: i64,
    starts: *const f64,
    ends: *const f64,
    diameters: *const f64,
    ids: *const i32,
) -> i32 {
    guard("cel_rebar_add_bars", sim, |s| {
        let material = material_arg(s, material)?;
        if count < 0 {
            return Err(CelError::new(Status::ErrSize, format!("argument 'count' is negative ({count})")));
        }
        let n = count as usize;
        let a = super::arg_slice("starts", starts, 3 * count)?;
        let b = super::arg_slice("ends", ends, 3 * count)?;
        let d = super::arg_slice("diameters", diameters, count)?;
        let ids: Vec<i32> = if ids.is_null() {
            (0..n as i32).collect()
        } else {
            // SAFETY: the header documents `count` readable ints at `ids`.
            unsafe { std::slice::from_raw_parts(ids, n) }.to_vec()
        };
        let mut bars = Vec::with_capacity(n);
        for i in 0..n {
            let bar = Bar {
                start: [a[3 * i], a[3 * i + 1], a[3 * i + 2]],
                end: [b[3 * i], b[3 * i + 1], b[3 * i + 2]],
                diameter: d[i],
                material,
                id: id_arg("ids", ids[i])?,
            };
            bar.validate().map_err(|e| CelError::new(e.status, format!("bar {i}: {}", e.message)))?;
            bars.push(bar);
        }
        let before = s.rebar.clone();
        for (i, bar) in bars.into_iter().enumerate() {
            if let Err(e) = s.add_bar(bar) {
                s.rebar = before;
                return Err(CelError::new(e.status, format!("bar {i}: {}", e.message)));
            }
        }
        Ok(CEL_OK)
    })
}

/// Declares a rebar mat: two orthogonal layers of bars parallel to the slab face normal to axis
/// `axis` (0 = x, 1 = y, 2 = z) at coordinate `face` (m); `inward` +1 if the slab lies on the
/// face's positive side, -1 otherwise. The outer layer runs along axis (axis + 1) % 3 with its
/// bar axes `cover + diameter / 2` from the face, the inner one along (axis + 2) % 3 at
/// `cover + 3 diameter / 2`; in each layer the bars stand at `lo + offset + i * spacing` up to
/// `hi` across, and run from `lo` to `hi` along (`lo[3]`, `hi[3]`: the mat's extent, the normal
/// component ignored). Ids from `first_id` on; `*count` (may be NULL) receives how many bars.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_rebar_add_mat(
    sim: *mut cel_sim,
    material: i32,
    axis: i32,
    face: f64,
    inward: f64,
    cover: f64,
    spacing: f64,
    offset: f64,
    diameter: f64,
    lo: *const f64,
    hi: *const f64,
    first_id: i32,
    count: *mut i32,
) -> i32 {
    guard("cel_rebar_add_mat", sim, |s| {
        let material = material_arg(s, material)?;
        if !(0..3).contains(&axis) {
            return Err(CelError::arg("axis", format!("must be 0, 1 or 2, got {axis}")));
        }
        let mat = Mat {
            axis: axis as usize,
            face,
            inward,
            cover,
            spacing,
            offset,
            diameter,
            lo: arg_array::<3>("lo", lo)?,
            hi: arg_array::<3>("hi", hi)?,
            material,
            first_id: id_arg("first_id", first_id)?,
        };
        let n = s.add_rebar_mat(mat)?;
        if !count.is_null() {
            // SAFETY: non-NULL, points to an int per the header.
            unsafe { *count = n as i32 };
        }
        Ok(CEL_OK)
    })
}

/// Particles per axis in each cell a bar touches (seed eta; 2..16, default 4).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_rebar_set_eta(sim: *mut cel_sim, eta: i32) -> i32 {
    guard("cel_rebar_set_eta", sim, |s| {
        if eta < 0 {
            return Err(CelError::arg("eta", format!("must be 2..16, got {eta}")));
        }
        s.set_rebar_eta(eta as usize)?;
        Ok(CEL_OK)
    })
}

/// Number of rebar particles (0 without bars) after `cel_sim_initialize`. Under MPI: the
/// particles this rank updates (those whose centre its box held at the start of the last
/// step); the counts of all ranks add up to the total, and the quantity `"id"` gives each
/// particle's global index.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_rebar_count(sim: *mut cel_sim, count: *mut i64) -> i32 {
    guard("cel_rebar_count", sim, |s| {
        out_ptr("count", count)?;
        let n = s.running("cel_rebar_count")?.owned_particles().len();
        // SAFETY: checked non-NULL.
        unsafe { *count = n as i64 };
        Ok(CEL_OK)
    })
}

/// Copies one particle quantity into `out` (`len` doubles, at least `cel_rebar_count`):
/// `"x"`, `"y"`, `"z"` (m), `"velocity_x"`, `"velocity_y"`, `"velocity_z"` (m/s), `"density"`
/// (kg/m^3), `"specific_internal_energy"` (J/kg), `"plastic_strain"`, `"displacement"` (m,
/// from the seeding position), `"mass"` (kg), `"bar_id"`, `"id"` (the particle's global index,
/// in seeding order). The particles are those `cel_rebar_count` counts, in id order.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_rebar_read(sim: *mut cel_sim, quantity: *const c_char, out: *mut f64, len: i64) -> i32 {
    guard("cel_rebar_read", sim, |s| {
        let q = arg_str("quantity", quantity)?;
        out_ptr("out", out)?;
        let solver = s.running("cel_rebar_read")?;
        let p = solver
            .rebar
            .as_ref()
            .map(|r| &r.particles)
            .ok_or_else(|| CelError::state("cel_rebar_read: the scene has no bars"))?;
        let all = crate::rebar::quantity(p, q)?;
        let values: Vec<f64> = solver.owned_particles().into_iter().map(|n| all[n]).collect();
        if len < values.len() as i64 {
            return Err(CelError::new(
                Status::ErrSize,
                format!("cel_rebar_read: 'len' is {len} but there are {} particles", values.len()),
            ));
        }
        // SAFETY: `out` holds at least `len` >= values.len() doubles (checked above).
        unsafe { std::ptr::copy_nonoverlapping(values.as_ptr(), out, values.len()) };
        Ok(CEL_OK)
    })
}
