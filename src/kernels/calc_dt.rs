//! Stable time step: CFL on sound speed (augmented by the viscosity, c_eff^2 = c^2 + 2 q / rho)
//! plus flow speed, cell by cell, along each axis. Void cells do not limit the step.

use super::interior_plane;
use crate::mesh::Grid;
use crate::par::plane_min;

/// Smallest `width_d / (c_eff + |u_d|)` over interior cells and axes (no CFL factor applied);
/// infinity when every cell is void.
pub fn stable(grid: &Grid, density: &[f64], sound_speed: &[f64], q: &[Vec<f64>; 3], vel: &[Vec<f64>; 3]) -> f64 {
    let ns = grid.nstride();
    plane_min(grid.irange(2), |k| {
        let mut kmin = f64::INFINITY;
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let rho = density[c];
            if rho <= 0.0 {
                return;
            }
            let cs = sound_speed[c];
            let c2 = cs * cs + 2.0 * (q[0][c] + q[1][c] + q[2][c]) / rho;
            let ceff = c2.max(0.0).sqrt();
            let n0 = grid.n(i, j, k);
            for d in 0..3 {
                let mut umax: f64 = 0.0;
                for dk in 0..2 {
                    for dj in 0..2 {
                        for di in 0..2 {
                            umax = umax.max(vel[d][n0 + di * ns[0] + dj * ns[1] + dk * ns[2]].abs());
                        }
                    }
                }
                let w = [grid.width[0][i], grid.width[1][j], grid.width[2][k]][d];
                let t = w / (ceff + umax).max(1e-300);
                kmin = kmin.min(t);
            }
        });
        kmin
    })
}
