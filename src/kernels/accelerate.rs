//! Accelerate kernel: node velocities from the pressure and viscosity forces on the node's
//! control volume (a quarter of each adjacent face), u1 = u0 + dt F / m_node, with m_node an
//! eighth of the mass of the 8 surrounding cells. Nodes with no mass are at rest (they touch
//! only void faces, which carry no material; a stale velocity would invert void cells). Symmetry planes zero the normal component.

use super::face_area;
use crate::kernels::halo::{Boundaries, BoundaryKind};
use crate::mesh::Grid;
use crate::par::{Out, for_planes};

/// What a `non_reflecting` face's dashpot needs: the cells' longitudinal sound speed (the eos
/// kernel's mixture speed, m/s) and, for the shear impedance, the materials and their shear
/// moduli (Pa, as the eos kernel gets them).
pub struct Impedance<'a> {
    /// Mixture longitudinal sound speed per cell, m/s.
    pub sound_speed: &'a [f64],
    /// The materials (volume fractions for the shear modulus mixture).
    pub mats: &'a [crate::fields::MaterialFields],
    /// Shear modulus per material, Pa (0 for fluids).
    pub shear: &'a [f64],
}

/// Every cell around a node counts (`keep` of a node on no `non_reflecting` face).
pub const ALL_CELLS: [[bool; 2]; 3] = [[true; 2]; 3];

/// Which of the two cell layers around node (i, j, k) along each axis lie inside the domain
/// for the node's dynamics (`keep[d][l]`: the layer at index idx_d - 1 + l); `None` unless the
/// node sits on a `non_reflecting` face, whose outer layer is the ghost cells.
#[inline(always)]
fn absorbing_layers(grid: &Grid, bc: &Boundaries, i: usize, j: usize, k: usize) -> Option<[[bool; 2]; 3]> {
    let g = crate::mesh::GHOST;
    let idx = [i, j, k];
    let mut keep = ALL_CELLS;
    let mut any = false;
    for d in 0..3 {
        if bc[d][0] == BoundaryKind::NonReflecting && idx[d] == g {
            keep[d][0] = false;
            any = true;
        }
        if bc[d][1] == BoundaryKind::NonReflecting && idx[d] == g + grid.cells[d] {
            keep[d][1] = false;
            any = true;
        }
    }
    any.then_some(keep)
}

/// Advances the interior node velocities (boundary nodes included) over `dt`. Nodes on a
/// `non_reflecting` face go through [`absorbing_node`].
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
    impedance: &Impedance,
) {
    let [a, b, c] = vel1;
    let outs = [Out::new(a), Out::new(b), Out::new(c)];
    let g = crate::mesh::GHOST;
    for_planes(grid.nrange(2), |k| {
        for j in grid.nrange(1) {
            for i in grid.nrange(0) {
                let n = grid.n(i, j, k);
                if let Some(keep) = absorbing_layers(grid, bc, i, j, k) {
                    let u = absorbing_node(
                        grid,
                        dt,
                        density,
                        pressure,
                        q,
                        stress,
                        vel0,
                        bc,
                        hourglass,
                        impedance,
                        &keep,
                        [i, j, k],
                    );
                    for (o, u) in outs.iter().zip(u) {
                        o.set(n, u);
                    }
                    continue;
                }
                let mass = super::node_mass(grid, density, i, j, k);
                if mass <= 0.0 {
                    // a node with no mass around it is at rest (its faces carry only void)
                    for o in &outs {
                        o.set(n, 0.0);
                    }
                    continue;
                }
                let step_by_mass = 0.25 * dt / mass;
                let hg =
                    hourglass.map(|(h, void)| super::hourglass::node_force(grid, h, void, vel0, i, j, k, &ALL_CELLS));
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

/// The new velocity of a node on a `non_reflecting` face (Lysmer and Kuhlemeyer's viscous
/// boundary): its mass, pressure, viscosity, deviatoric and hourglass forces come only from the
/// cells inside (`keep`), as at a free surface, and each face it lies on adds the traction
/// -rho c_p u_n normal and -rho c_s u_t tangential to it over the node's quarter of the adjacent
/// faces, rho and the speeds from the inner cell (c_p the eos kernel's longitudinal speed,
/// c_s = sqrt(G / rho) with G the fraction-weighted shear modulus). The dashpot is taken at the
/// time-centred velocity (u0 + u1) / 2, so its work -C |u_mid|^2 dt never adds energy; the
/// interior cells' forces on the node are the ones their PdV and s:D work pays for, so nothing
/// outside the domain does work on it.
#[allow(clippy::too_many_arguments)]
fn absorbing_node(
    grid: &Grid,
    dt: f64,
    density: &[f64],
    pressure: &[f64],
    q: &[Vec<f64>; 3],
    stress: &[Vec<f64>],
    vel0: &[Vec<f64>; 3],
    bc: &Boundaries,
    hourglass: Option<(&super::hourglass::Cells, &[f64])>,
    imp: &Impedance,
    keep: &[[bool; 2]; 3],
    [i, j, k]: [usize; 3],
) -> [f64; 3] {
    let g = crate::mesh::GHOST;
    let n = grid.n(i, j, k);
    let inside = |l: [usize; 3]| keep[0][l[0]] && keep[1][l[1]] && keep[2][l[2]];
    let cell = |l: [usize; 3]| (i - 1 + l[0], j - 1 + l[1], k - 1 + l[2]);
    let mut mass = 0.0;
    for l in corners() {
        if inside(l) {
            let (ci, cj, ck) = cell(l);
            mass += density[grid.c(ci, cj, ck)] * grid.volume(ci, cj, ck);
        }
    }
    let mass = 0.125 * mass;
    if mass <= 0.0 {
        return [0.0; 3];
    }
    // forces, N: each inside cell pushes the node with its pressure plus viscosity on a quarter
    // of its d-face (towards +d when the node is on the cell's high d-side), and with its
    // deviatoric stress as in `update`
    let mut force = [0.0; 3];
    for l in corners().filter(|&l| inside(l)) {
        let (ci, cj, ck) = cell(l);
        let c = grid.c(ci, cj, ck);
        for (d, f) in force.iter_mut().enumerate() {
            let sign = if l[d] == 0 { 1.0 } else { -1.0 };
            *f += 0.25 * sign * face_area(grid, d, ci, cj, ck) * (pressure[c] + q[d][c]);
            if !stress.is_empty() {
                for b in 0..3 {
                    let s = stress[crate::kernels::strength::component(d, b)][c];
                    let sign_b = if l[b] == 0 { -1.0 } else { 1.0 };
                    *f += 0.25 * s * sign_b * face_area(grid, b, ci, cj, ck);
                }
            }
        }
    }
    if let Some((h, void)) = hourglass {
        let hg = super::hourglass::node_force(grid, h, void, vel0, i, j, k, keep);
        for d in 0..3 {
            force[d] += hg[d];
        }
    }
    let damping = damping(grid, density, imp, keep, [i, j, k], false);
    let idx = [i, j, k];
    std::array::from_fn(|d| {
        let on_wall = |side: usize| {
            bc[d][side] == BoundaryKind::Symmetry && idx[d] == if side == 0 { g } else { g + grid.cells[d] }
        };
        if on_wall(0) || on_wall(1) {
            return 0.0;
        }
        // m (u1 - u0) = dt (F - C (u0 + u1) / 2)
        let half = 0.5 * damping[d] * dt;
        ((mass - half) * vel0[d][n] + dt * force[d]) / (mass + half)
    })
}

/// Dashpot coefficients of a node on `non_reflecting` faces per velocity component, N s/m:
/// over each such face (the layers `keep` leaves out), rho c_p for the normal component and
/// rho c_s for the two tangential ones, times the node's quarter of each inner cell's face.
/// `domain_only`: only the cells inside the domain (not the mirror ghosts across a symmetry
/// plane), the share of the node that the totals count (`summary::sums`).
fn damping(
    grid: &Grid,
    density: &[f64],
    imp: &Impedance,
    keep: &[[bool; 2]; 3],
    [i, j, k]: [usize; 3],
    domain_only: bool,
) -> [f64; 3] {
    let domain: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.domain_cells(d));
    let in_domain = |c: [usize; 3]| !domain_only || (0..3).all(|d| domain[d].contains(&c[d]));
    let inside = |l: [usize; 3]| keep[0][l[0]] && keep[1][l[1]] && keep[2][l[2]];
    let mut damping = [0.0; 3];
    for a in 0..3 {
        for side in (0..2).filter(|&s| !keep[a][s]) {
            for l in corners().filter(|&l| l[a] == 1 - side && inside(l)) {
                let (ci, cj, ck) = (i - 1 + l[0], j - 1 + l[1], k - 1 + l[2]);
                if !in_domain([ci, cj, ck]) {
                    continue;
                }
                let c = grid.c(ci, cj, ck);
                let rho = density[c];
                let shear: f64 =
                    imp.mats.iter().zip(imp.shear).filter(|(m, _)| !m.is_void()).map(|(m, gm)| m.vf_at(c) * gm).sum();
                let share = 0.25 * face_area(grid, a, ci, cj, ck);
                for (b, cb) in damping.iter_mut().enumerate() {
                    *cb += share * if b == a { rho * imp.sound_speed[c] } else { (rho * shear.max(0.0)).sqrt() };
                }
            }
        }
    }
    damping
}

/// Energy the `non_reflecting` faces' dashpots took out of the domain this step, J (>= 0): sum
/// over the nodes on such faces that this box owns (each once) of dt C_d ((u0 + u1) / 2)^2, C
/// over the cells inside the domain (a node on a symmetry plane counts its inner half, as the
/// totals do), with `vel1` the velocities `update` just wrote. Added to `acc` in a fixed order.
#[allow(clippy::too_many_arguments)]
pub fn absorbed_work(
    grid: &Grid,
    dt: f64,
    density: &[f64],
    imp: &Impedance,
    bc: &Boundaries,
    vel0: &[Vec<f64>; 3],
    vel1: &[Vec<f64>; 3],
    acc: &mut crate::exact::ExactSum,
) {
    let owned: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.owned_nodes(d));
    let g = crate::mesh::GHOST;
    for a in 0..3 {
        for side in 0..2 {
            if bc[a][side] != BoundaryKind::NonReflecting || !grid.at_domain_face(a, side) {
                continue;
            }
            let plane = if side == 0 { g } else { g + grid.cells[a] };
            let mut r = owned.clone();
            r[a] = plane..plane + 1;
            for k in r[2].clone() {
                for j in r[1].clone() {
                    for i in r[0].clone() {
                        let Some(keep) = absorbing_layers(grid, bc, i, j, k) else { continue };
                        // a node on several such faces counts on the first of them only
                        // (`keep[b][s2]` is false exactly on face (b, s2))
                        let earlier = (0..3).any(|b| (0..2).any(|s2| (b, s2) < (a, side) && !keep[b][s2]));
                        if earlier {
                            continue;
                        }
                        let c = damping(grid, density, imp, &keep, [i, j, k], true);
                        let n = grid.n(i, j, k);
                        for d in 0..3 {
                            let mid = 0.5 * (vel0[d][n] + vel1[d][n]);
                            acc.add(dt * c[d] * mid * mid);
                        }
                    }
                }
            }
        }
    }
}

/// The 8 cells around a node as layer triples (0 = below the node along that axis, 1 = above).
fn corners() -> impl Iterator<Item = [usize; 3]> {
    (0..8).map(|a| [a & 1, (a >> 1) & 1, (a >> 2) & 1])
}
