//! `cel_projectile_*`: the rigid projectile (describing state: shape, state, options; running
//! state: its readout).

use std::ffi::c_char;

use super::{CEL_OK, arg_array, arg_str, cel_sim, guard, out_ptr};
use crate::error::{CelError, Result};
use crate::projectile::{Geometry, Nose, Projectile};

fn nose_arg(nose: &str, crh: f64) -> Result<Nose> {
    match nose {
        "ogive" => Ok(Nose::Ogive { crh }),
        "hemisphere" => Ok(Nose::Hemisphere),
        "flat" => Ok(Nose::Flat),
        other => Err(CelError::unknown_among("nose", other, "ogive, hemisphere, flat")),
    }
}

/// Declares the rigid projectile: nose `"ogive"` (caliber-radius-head `crh`, nose length
/// d sqrt(crh - 1/4)), `"hemisphere"` or `"flat"` (`crh` ignored); shank diameter (m), total
/// length (m), mass (kg); nose tip position `tip[3]` (m), unit-or-not axis `axis[3]` (tail to
/// tip), velocity `velocity[3]` (m/s) of the centre of mass. Inertia from the geometry scaled to
/// the mass (`cel_projectile_set_inertia` overrides), frictionless (`cel_projectile_set_friction`),
/// no spin (`cel_projectile_set_angular_velocity`). Replaces an earlier declaration. The scene
/// needs a void material: the projectile's volume is void to the target.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_projectile_set(
    sim: *mut cel_sim,
    nose: *const c_char,
    crh: f64,
    diameter: f64,
    length: f64,
    mass: f64,
    tip: *const f64,
    axis: *const f64,
    velocity: *const f64,
) -> i32 {
    guard("cel_projectile_set", sim, |s| {
        let nose = nose_arg(arg_str("nose", nose)?, crh)?;
        let g = Geometry { diameter, length, nose, mass };
        let (t, a, v) =
            (arg_array::<3>("tip", tip)?, arg_array::<3>("axis", axis)?, arg_array::<3>("velocity", velocity)?);
        s.set_projectile(Projectile::new(g, t, a, v, [0.0; 3], None, 0.0)?)?;
        Ok(CEL_OK)
    })
}

fn rebuild(
    s: &mut crate::sim::Simulation,
    call: &str,
    edit: impl FnOnce(&mut Projectile) -> Result<()>,
) -> Result<i32> {
    let spec = s.projectile_mut(call)?;
    let mut p = spec.body.clone();
    edit(&mut p)?;
    let st = p.initial;
    let tip = p.tip();
    spec.body = Projectile::new(p.geometry, tip, st.axis, st.velocity, st.omega, Some(p.inertia), p.friction)?;
    Ok(CEL_OK)
}

/// Sets the projectile's angular velocity (rad/s, world frame) at the start.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_projectile_set_angular_velocity(sim: *mut cel_sim, omega: *const f64) -> i32 {
    guard("cel_projectile_set_angular_velocity", sim, |s| {
        let w = arg_array::<3>("omega", omega)?;
        rebuild(s, "cel_projectile_set_angular_velocity", |p| {
            p.initial.omega = w;
            p.state.omega = w;
            Ok(())
        })
    })
}

/// Sets the principal moments of inertia about the centre of mass (kg m^2): about the axis and
/// about a transverse axis (instead of the geometry scaled to the mass).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_projectile_set_inertia(sim: *mut cel_sim, axial: f64, transverse: f64) -> i32 {
    guard("cel_projectile_set_inertia", sim, |s| {
        crate::error::check_positive("axial", axial)?;
        crate::error::check_positive("transverse", transverse)?;
        rebuild(s, "cel_projectile_set_inertia", |p| {
            p.inertia = (axial, transverse);
            Ok(())
        })
    })
}

/// Sets the Coulomb friction coefficient between projectile and target (>= 0; default 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_projectile_set_friction(sim: *mut cel_sim, mu: f64) -> i32 {
    guard("cel_projectile_set_friction", sim, |s| {
        crate::error::check_non_negative("mu", mu)?;
        rebuild(s, "cel_projectile_set_friction", |p| {
            p.friction = mu;
            Ok(())
        })
    })
}

/// Readout of the projectile. Set `struct_size = sizeof(cel_projectile_state)` before the call.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct cel_projectile_state {
    /// `sizeof(cel_projectile_state)` as compiled by the caller (in).
    pub struct_size: i64,
    /// 0 flying, 1 stopped in the target, 2 exited the target (perforation), 3 left the domain.
    pub status: i64,
    /// Simulated time, s.
    pub time: f64,
    /// Nose tip, m.
    pub tip: [f64; 3],
    /// Unit axis (tail to tip).
    pub axis: [f64; 3],
    /// Velocity of the centre of mass, m/s.
    pub velocity: [f64; 3],
    /// Angular velocity, rad/s.
    pub angular_velocity: [f64; 3],
    /// Force on the whole body in the last step, N.
    pub force: [f64; 3],
    /// Deceleration along the initial line of flight in the last step, m/s^2 (raw).
    pub deceleration: f64,
    /// The same through the low-pass filter (docs/OUTPUT.md), m/s^2.
    pub deceleration_filtered: f64,
    /// Nose-tip depth below the target face along the initial line of flight, m.
    pub depth: f64,
    /// Deepest depth so far (the depth of penetration once stopped), m.
    pub depth_max: f64,
    /// Forward velocity when it exited or left (0 when stopped, NaN while flying), m/s.
    pub residual_velocity: f64,
    /// Time it stopped, exited or left, s (NaN while flying).
    pub end_time: f64,
}

/// Fills `*out` with the projectile's state (running state). Only the first `out->struct_size`
/// bytes are written.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_projectile_get_state(sim: *const cel_sim, out: *mut cel_projectile_state) -> i32 {
    guard("cel_projectile_get_state", sim as *mut cel_sim, |s| {
        out_ptr("out", out)?;
        // SAFETY: checked non-null; the caller owns the struct.
        let size = unsafe { super::struct_size(out, "out->struct_size", "cel_projectile_state") }?;
        let solver = s.running("cel_projectile_get_state")?;
        let pc = solver
            .projectile
            .as_ref()
            .ok_or_else(|| CelError::state("cel_projectile_get_state: no projectile declared"))?;
        let b = &pc.body;
        let f = &pc.flight;
        let st = cel_projectile_state {
            struct_size: size,
            status: f.status as i64,
            time: solver.time,
            tip: b.tip(),
            axis: b.state.axis,
            velocity: b.state.velocity,
            angular_velocity: b.state.omega,
            force: pc.force,
            deceleration: f.deceleration,
            deceleration_filtered: f.filtered,
            depth: f.depth(b),
            depth_max: f.depth_max,
            residual_velocity: f.residual_velocity,
            end_time: f.stop_time,
        };
        // SAFETY: the caller declared `size` bytes at `out`.
        unsafe { super::write_sized(&st, out, size) };
        Ok(CEL_OK)
    })
}
