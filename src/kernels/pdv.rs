//! PdV kernel: the cell volume change of the Lagrangian phase and the work it does.
//!
//! Mixed cells use equal volumetric strain: every material in a cell changes volume by the same
//! fraction as the cell (volume fractions are unchanged by the Lagrangian phase), so material
//! `m` gets de_m = -p_m dV / (rho_m V) - W_q / M, where W_q = sum_d q_d dV_d is the viscous work
//! shared by mass. Summed over materials this is -(p dV + W_q) with p = sum f_m p_m, which is
//! exactly the work of the nodal forces in `accelerate`: total energy is conserved to round-off.
//!
//! The predictor advances to the half step with the old velocities and returns the half-step
//! pressure; the corrector recomputes that half-step pressure per material (cheaper than
//! storing it) and advances the full step with the time-centred volume fluxes.

use super::{face_area, face_velocity, interior_plane};
use crate::fields::MaterialFields;
use crate::materials::{Model, eos};
use crate::mesh::Grid;
use crate::par::{Out, for_planes};

/// Volume change per direction over `dt/2` from the old node velocities.
#[inline(always)]
fn half_step_dv(grid: &Grid, dt: f64, vel0: &[Vec<f64>; 3], i: usize, j: usize, k: usize) -> [f64; 3] {
    let h = 0.5 * dt;
    let dv = |d: usize, ip: usize, jp: usize, kp: usize| {
        h * face_area(grid, d, i, j, k) * face_velocity(grid, &vel0[d], d, ip, jp, kp)
            - h * face_area(grid, d, i, j, k) * face_velocity(grid, &vel0[d], d, i, j, k)
    };
    [dv(0, i + 1, j, k), dv(1, i, j + 1, k), dv(2, i, j, k + 1)]
}

/// Half-step pressure of material `m` in cell `c` with volume `v`, mass `mass`.
#[inline(always)]
fn half_pressure(model: &Model, mf: &MaterialFields, c: usize, v: f64, mass: f64, dv: [f64; 3], q: [f64; 3]) -> f64 {
    half_pressure_raw(model, mf.density[c], mf.sie[c], v, mass, dv, q)
}

#[inline(always)]
fn cell_mass(mats: &[MaterialFields], c: usize, v: f64) -> f64 {
    let mut m = 0.0;
    for mf in mats {
        if !mf.is_void() {
            m += mf.vf_at(c) * mf.density[c] * v;
        }
    }
    m
}

/// Predictor: writes the half-step mixture pressure of the interior cells.
pub fn predict(
    grid: &Grid,
    dt: f64,
    models: &[Model],
    mats: &[MaterialFields],
    vel0: &[Vec<f64>; 3],
    q: &[Vec<f64>; 3],
    pressure: &mut [f64],
) {
    let p_out = Out::new(pressure);
    for_planes(grid.irange(2), |k| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let v = grid.volume(i, j, k);
            let mass = cell_mass(mats, c, v);
            if mass <= 0.0 {
                p_out.set(c, 0.0);
                return;
            }
            let dv = half_step_dv(grid, dt, vel0, i, j, k);
            let qc = [q[0][c], q[1][c], q[2][c]];
            let mut p = 0.0;
            for (m, mf) in mats.iter().enumerate() {
                let f = mf.vf_at(c);
                if mf.is_void() || f <= 0.0 {
                    continue;
                }
                p += f * half_pressure(&models[m], mf, c, v, mass, dv, qc);
            }
            p_out.set(c, p);
        });
    });
}

/// Corrector: advances every material's density and energy over the full step.
pub fn correct(
    grid: &Grid,
    dt: f64,
    models: &[Model],
    mats: &mut [MaterialFields],
    vel0: &[Vec<f64>; 3],
    vol_flux: &[Vec<f64>; 3],
    q: &[Vec<f64>; 3],
) {
    let s = grid.nstride();
    // Each task reads and writes only its own cells, through the write views.
    let mut dens_out = Vec::new();
    let mut sie_out = Vec::new();
    let mut vfs: Vec<Option<&[f64]>> = Vec::new();
    let mut voids = Vec::new();
    for mf in mats.iter_mut() {
        let MaterialFields { vf, density, sie } = mf;
        voids.push(density.is_empty());
        vfs.push(if vf.is_empty() { None } else { Some(&vf[..]) });
        dens_out.push(Out::new(density));
        sie_out.push(Out::new(sie));
    }
    let nm = models.len();
    for_planes(grid.irange(2), |k| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let n = grid.n(i, j, k);
            let v = grid.volume(i, j, k);
            // Rebuild a read-only view of this cell's state for the shared helpers.
            let mut mass = 0.0;
            for m in 0..nm {
                if !voids[m] {
                    let f = vfs[m].map_or(1.0, |a| a[c]);
                    mass += f * dens_out[m].get(c) * v;
                }
            }
            if mass <= 0.0 {
                return;
            }
            let dv_half = half_step_dv(grid, dt, vel0, i, j, k);
            let dv = [
                vol_flux[0][n + s[0]] - vol_flux[0][n],
                vol_flux[1][n + s[1]] - vol_flux[1][n],
                vol_flux[2][n + s[2]] - vol_flux[2][n],
            ];
            let qc = [q[0][c], q[1][c], q[2][c]];
            let dvt = dv[0] + dv[1] + dv[2];
            let wq = qc[0] * dv[0] + qc[1] * dv[1] + qc[2] * dv[2];
            for m in 0..nm {
                let f = vfs[m].map_or(1.0, |a| a[c]);
                if voids[m] || f <= 0.0 {
                    continue;
                }
                let rho = dens_out[m].get(c);
                let e0 = sie_out[m].get(c);
                let p_half = half_pressure_raw(&models[m], rho, e0, v, mass, dv_half, qc);
                sie_out[m].set(c, e0 - p_half * dvt / (rho * v) - wq / mass);
                dens_out[m].set(c, rho * v / (v + dvt));
            }
        });
    });
}

/// `half_pressure` on raw values (the corrector reads through its write views).
#[inline(always)]
fn half_pressure_raw(model: &Model, rho: f64, sie: f64, v: f64, mass: f64, dv: [f64; 3], q: [f64; 3]) -> f64 {
    let (p, _) = eos(model, rho, sie);
    let dvt = dv[0] + dv[1] + dv[2];
    let wq = q[0] * dv[0] + q[1] * dv[1] + q[2] * dv[2];
    let e = sie - p * dvt / (rho * v) - wq / mass;
    let rho_h = rho * v / (v + dvt);
    eos(model, rho_h, e).0
}
