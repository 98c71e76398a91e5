//! Accelerate kernel: node velocities from the pressure and viscosity forces on the node's
//! control volume (a quarter of each adjacent face), u1 = u0 + dt F / m_node, with m_node an
//! eighth of the mass of the 8 surrounding cells. Nodes with no mass are at rest (they touch
//! only void faces, which carry no material; a stale velocity would invert void cells). Symmetry planes zero the normal component.

use super::face_area;
use crate::kernels::halo::{Boundaries, BoundaryKind};
use crate::mesh::Grid;
use crate::par::{Out, for_planes};

/// Advances the interior node velocities (boundary nodes included) over `dt`.
#[allow(clippy::too_many_arguments)]
pub fn update(
    grid: &Grid,
    dt: f64,
    density: &[f64],
    pressure: &[f64],
    q: &[Vec<f64>; 3],
    stress: &[Vec<f64>],
    vel0: &[Vec<f64>; 3],
    vel1: &mut [Vec<f64>; 3],
    bc: &Boundaries,
    hourglass: Option<(&super::hourglass::Cells, &[f64])>,
) {
    let [a, b, c] = vel1;
    let outs = [Out::new(a), Out::new(b), Out::new(c)];
    let g = crate::mesh::GHOST;
    for_planes(grid.nrange(2), |k| {
        for j in grid.nrange(1) {
            for i in grid.nrange(0) {
                let n = grid.n(i, j, k);
                let mass = super::node_mass(grid, density, i, j, k);
                if mass <= 0.0 {
                    // a node with no mass around it is at rest (its faces carry only void)
                    for o in &outs {
                        o.set(n, 0.0);
                    }
                    continue;
                }
                let step_by_mass = 0.25 * dt / mass;
                let hg = hourglass.map(|(h, void)| super::hourglass::node_force(grid, h, void, vel0, i, j, k));
                for d in 0..3 {
                    // The 4 (a, b) cell pairs straddling the node along d.
                    let mut force = 0.0;
                    for t1 in 0..2 {
                        for t0 in 0..2 {
                            let (lo, hi, ii, jj, kk) = match d {
                                0 => {
                                    let (jj, kk) = (j - 1 + t0, k - 1 + t1);
                                    (grid.c(i - 1, jj, kk), grid.c(i, jj, kk), i, jj, kk)
                                }
                                1 => {
                                    let (ii, kk) = (i - 1 + t0, k - 1 + t1);
                                    (grid.c(ii, j - 1, kk), grid.c(ii, j, kk), ii, j, kk)
                                }
                                _ => {
                                    let (ii, jj) = (i - 1 + t0, j - 1 + t1);
                                    (grid.c(ii, jj, k - 1), grid.c(ii, jj, k), ii, jj, k)
                                }
                            };
                            let area = face_area(grid, d, ii, jj, kk);
                            force += area * ((pressure[lo] + q[d][lo]) - (pressure[hi] + q[d][hi]));
                        }
                    }
                    // Deviatoric stress: force_a = sum over the 8 cells and b of s_ab * sign * A_b / 4,
                    // sign -1 where the node is on the cell's high b-face: the adjoint of the
                    // velocity-gradient stencil of `strength`, so s:D work is exactly balanced.
                    if !stress.is_empty() {
                        for dk in 0..2 {
                            for dj in 0..2 {
                                for di in 0..2 {
                                    let (ci, cj, ck) = (i - 1 + di, j - 1 + dj, k - 1 + dk);
                                    let cc = grid.c(ci, cj, ck);
                                    let side = [di, dj, dk];
                                    for b in 0..3 {
                                        let q = crate::kernels::strength::component(d, b);
                                        let sign = if side[b] == 0 { -1.0 } else { 1.0 };
                                        force += stress[q][cc] * sign * face_area(grid, b, ci, cj, ck);
                                    }
                                }
                            }
                        }
                    }
                    if let Some(h) = hg {
                        // `force` holds 4x the force (step_by_mass has the 1/4 of the face shares)
                        force += 4.0 * h[d];
                    }
                    let idx = [i, j, k][d];
                    let on_wall = |side: usize| {
                        bc[d][side] == BoundaryKind::Symmetry && idx == if side == 0 { g } else { g + grid.cells[d] }
                    };
                    let u = if on_wall(0) || on_wall(1) { 0.0 } else { vel0[d][n] + step_by_mass * force };
                    outs[d].set(n, u);
                }
            }
        }
    });
}
