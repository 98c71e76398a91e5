//! Stable time step: CFL on sound speed (augmented by the viscosity, c_eff^2 = c^2 + 2 q / rho)
//! plus flow speed, cell by cell, along each axis. Void cells do not limit the step.

use super::interior_plane;
use crate::mesh::Grid;
use crate::par::plane_min;

/// The cell that sets the stable step and the terms of its limit (for progress lines and for
/// the message when the step collapses).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limit {
    /// `width / (c_eff + |u|)`, s (no CFL factor applied).
    pub time: f64,
    /// Storage index of the cell.
    pub cell: usize,
    /// Axis along which the cell limits.
    pub axis: usize,
    /// Cell width along `axis`, m.
    pub width: f64,
    /// Sound speed of the cell's mixture, m/s.
    pub sound_speed: f64,
    /// Viscous part of the effective sound speed, sqrt(2 q / rho), m/s.
    pub viscous_speed: f64,
    /// Largest |u_axis| over the cell's 8 nodes, m/s.
    pub flow_speed: f64,
}

/// `(time, axis, width, sound_speed, viscous_speed, flow_speed)` of the axis that limits cell
/// `(i, j, k)`; `None` for a cell without mass.
#[inline(always)]
fn cell_limit(
    grid: &Grid,
    density: &[f64],
    sound_speed: &[f64],
    q: &[Vec<f64>; 3],
    vel: &[Vec<f64>; 3],
    (i, j, k): (usize, usize, usize),
) -> Option<Limit> {
    let ns = grid.nstride();
    let c = grid.c(i, j, k);
    let rho = density[c];
    if rho <= 0.0 {
        return None;
    }
    let cs = sound_speed[c];
    let qv = 2.0 * (q[0][c] + q[1][c] + q[2][c]) / rho;
    let ceff = (cs * cs + qv).max(0.0).sqrt();
    let n0 = grid.n(i, j, k);
    let mut best: Option<Limit> = None;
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
        if best.is_none_or(|b| t < b.time) {
            best = Some(Limit {
                time: t,
                cell: c,
                axis: d,
                width: w,
                sound_speed: cs,
                viscous_speed: qv.max(0.0).sqrt(),
                flow_speed: umax,
            });
        }
    }
    best
}

/// Smallest `width_d / (c_eff + |u_d|)` over interior cells and axes (no CFL factor applied);
/// infinity when every cell is void.
pub fn stable(grid: &Grid, density: &[f64], sound_speed: &[f64], q: &[Vec<f64>; 3], vel: &[Vec<f64>; 3]) -> f64 {
    plane_min(grid.irange(2), |k| {
        let mut kmin = f64::INFINITY;
        interior_plane(grid, k, |i, j, k| {
            if let Some(l) = cell_limit(grid, density, sound_speed, q, vel, (i, j, k)) {
                kmin = kmin.min(l.time);
            }
        });
        kmin
    })
}

/// The cell that gives [`stable`] its value (the first in storage order on a tie); `None` when
/// every cell is void. Serial: called for reports, not every step.
pub fn limiting(
    grid: &Grid,
    density: &[f64],
    sound_speed: &[f64],
    q: &[Vec<f64>; 3],
    vel: &[Vec<f64>; 3],
) -> Option<Limit> {
    let mut best: Option<Limit> = None;
    for k in grid.irange(2) {
        interior_plane(grid, k, |i, j, k| {
            if let Some(l) = cell_limit(grid, density, sound_speed, q, vel, (i, j, k))
                && best.is_none_or(|b| l.time < b.time)
            {
                best = Some(l);
            }
        });
    }
    best
}
