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

/// What the node forces of a step are computed from: the cell state at the start of the
/// Lagrangian step and the node velocities u0.
pub struct NodeForces<'a> {
    /// Cell mixture density, kg/m^3.
    pub density: &'a [f64],
    /// Cell pressure (predicted to the half step), Pa.
    pub pressure: &'a [f64],
    /// Artificial viscosity per axis, Pa.
    pub viscosity: &'a [Vec<f64>; 3],
    /// Deviatoric stress components (empty without strength), Pa.
    pub stress: &'a [Vec<f64>],
    /// Node velocities at the start of the step, m/s.
    pub vel0: &'a [Vec<f64>; 3],
    /// The hourglass control's cells and the void fraction, where it is on.
    pub hourglass: Option<(&'a super::hourglass::Cells<'a>, &'a [f64])>,
    /// What the dashpots of `non_reflecting` faces need.
    pub impedance: Impedance<'a>,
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

/// Nodes per chunk of a row: the pressure forces of a chunk are computed in loops over
/// contiguous slices (independent nodes side by side, so the compiler vectorises them and the
/// four-term sums overlap), then the stress and hourglass terms are added node by node.
pub const CHUNK: usize = 64;

/// Pressure and viscosity forces of a chunk of a node row, 4x the force in N (each face's full
/// area; the velocity update applies the node's quarter), and the nodes' masses, kg.
struct ChunkForces {
    mass: [f64; CHUNK],
    force: [[f64; CHUNK]; 3],
}

/// Fills `out` for nodes i0..i0 + m of row (j, k), m <= CHUNK: the nodal mass (an eighth of
/// the 8 cells', summed over dk, dj, di) and, per axis d, the sum over the 4 cell pairs
/// straddling the node along d of face area x ((p + q_d) below - (p + q_d) above), in a fixed
/// order, so every node gets the same bits as a node-by-node loop.
#[inline(always)]
fn chunk_forces(
    grid: &Grid,
    density: &[f64],
    pressure: &[f64],
    q: &[Vec<f64>; 3],
    j: usize,
    k: usize,
    i0: usize,
    m: usize,
    out: &mut ChunkForces,
) {
    let w = &grid.width;
    // the cells i0 - 1 .. i0 + m - 1 of the 4 cell rows around the node row: entry t is the
    // cell below node i0 + t along x, t + 1 the cell above
    let wx = &w[0][i0 - 1..i0 + m];
    let wy = [w[1][j - 1], w[1][j]];
    let wz = [w[2][k - 1], w[2][k]];
    let rows = |a| cell_rows(grid, a, i0, m, j, k);
    let (p, rho) = (rows(pressure), rows(density));
    let [qx, qy, qz] = [rows(&q[0]), rows(&q[1]), rows(&q[2])];
    let [fx, fy, fz] = &mut out.force;
    let (fx, fy, fz, mass) = (&mut fx[..m], &mut fy[..m], &mut fz[..m], &mut out.mass[..m]);
    for (t, mass) in mass.iter_mut().enumerate() {
        let mut sum = 0.0;
        for dk in 0..2 {
            for dj in 0..2 {
                for di in 0..2 {
                    sum += rho[dj][dk][t + di] * (wx[t + di] * wy[dj] * wz[dk]);
                }
            }
        }
        *mass = 0.125 * sum;
    }
    // d = 0: the pairs (cell i - 1, cell i) in rows (dj, dk) = (0,0), (1,0), (0,1), (1,1)
    for (t, fx) in fx.iter_mut().enumerate() {
        let mut f = 0.0;
        for dk in 0..2 {
            for dj in 0..2 {
                let (pr, qr) = (p[dj][dk], qx[dj][dk]);
                f += (wy[dj] * wz[dk]) * ((pr[t] + qr[t]) - (pr[t + 1] + qr[t + 1]));
            }
        }
        *fx = f;
    }
    // d = 1: the rows dj = 0 / 1 straddle the node, across rows dk; d = 2: dk = 0 / 1, across dj
    fn swap(r: [[&[f64]; 2]; 2]) -> [[&[f64]; 2]; 2] {
        [[r[0][0], r[1][0]], [r[0][1], r[1][1]]]
    }
    transverse_force(swap(p), swap(qy), wx, wz, fy);
    transverse_force(p, qz, wx, wy, fz);
}

/// Force along a transverse axis (y or z) on a chunk's nodes, 4x N, summed in (o, di) order:
/// over the two cell rows `o` across the other transverse axis and the two cells di along x,
/// face area wx[t + di] w_other[o] times (p + q) below minus (p + q) above the node
/// (`p[o][0]`, `p[o][1]`).
#[inline(always)]
fn transverse_force(p: [[&[f64]; 2]; 2], q: [[&[f64]; 2]; 2], wx: &[f64], w_other: [f64; 2], out: &mut [f64]) {
    for (t, out) in out.iter_mut().enumerate() {
        let mut f = 0.0;
        for o in 0..2 {
            for di in 0..2 {
                let c = t + di;
                let lo = p[o][0][c] + q[o][0][c];
                let hi = p[o][1][c] + q[o][1][c];
                f += (wx[c] * w_other[o]) * (lo - hi);
            }
        }
        *out = f;
    }
}

/// The cells i0 - 1 .. i0 + m - 1 of the 4 cell rows (j - 1 + dj, k - 1 + dk) around node
/// row (j, k), as `[dj][dk]`: entry t is the cell below node i0 + t along x, t + 1 the one above.
#[inline(always)]
fn cell_rows<'a>(grid: &Grid, a: &'a [f64], i0: usize, m: usize, j: usize, k: usize) -> [[&'a [f64]; 2]; 2] {
    let row = |dj: usize, dk: usize| {
        let s = grid.c(i0 - 1, j - 1 + dj, k - 1 + dk);
        &a[s..s + m + 1]
    };
    [[row(0, 0), row(0, 1)], [row(1, 0), row(1, 1)]]
}

/// Adds the deviatoric stress forces (4x, N) to a chunk's forces, term by term in a fixed
/// order: over the 8 cells (dk, dj, di) and b, s_db * sign * A_b, sign -1 where the node is on
/// the cell's high b-face. This is the adjoint of `strength`'s velocity-gradient stencil, so
/// the s:D work is exactly balanced.
#[inline(always)]
fn chunk_stress(
    grid: &Grid,
    stress: &[Vec<f64>],
    j: usize,
    k: usize,
    i0: usize,
    m: usize,
    force: &mut [[f64; CHUNK]; 3],
) {
    let w = &grid.width;
    let wx = &w[0][i0 - 1..i0 + m];
    let wy = [w[1][j - 1], w[1][j]];
    let wz = [w[2][k - 1], w[2][k]];
    let s: [[[&[f64]; 2]; 2]; 6] = std::array::from_fn(|q| cell_rows(grid, &stress[q], i0, m, j, k));
    for (d, force) in force.iter_mut().enumerate() {
        let components = [0, 1, 2].map(|b| crate::kernels::strength::component(d, b));
        for (t, f) in force[..m].iter_mut().enumerate() {
            let mut acc = *f;
            for dk in 0..2 {
                for dj in 0..2 {
                    for di in 0..2 {
                        let c = t + di;
                        let side = [di, dj, dk];
                        let area = [wy[dj] * wz[dk], wx[c] * wz[dk], wx[c] * wy[dj]];
                        for b in 0..3 {
                            let sign = if side[b] == 0 { -1.0 } else { 1.0 };
                            acc += s[components[b]][dj][dk][c] * sign * area[b];
                        }
                    }
                }
            }
            *f = acc;
        }
    }
}

/// Advances the interior node velocities (boundary nodes included) over `dt`. Rows of nodes
/// go in chunks ([`chunk_forces`]); symmetry planes then zero the normal component, and nodes
/// on a `non_reflecting` face are replaced by [`absorbing_node`] (which reads only `vel0`).
pub fn update(grid: &Grid, dt: f64, forces: &NodeForces, vel1: &mut [Vec<f64>; 3], bc: &Boundaries) {
    let NodeForces { density, pressure, viscosity: q, stress, vel0, hourglass, .. } = *forces;
    let [a, b, c] = vel1;
    let outs = [Out::new(a), Out::new(b), Out::new(c)];
    let g = crate::mesh::GHOST;
    let nodes = grid.nrange(0);
    // is node index `idx` along axis d on a face of that kind
    let on_face = |kind: BoundaryKind, d: usize, idx: usize| {
        (bc[d][0] == kind && idx == g) || (bc[d][1] == kind && idx == g + grid.cells[d])
    };
    let absorbing = bc.iter().flatten().any(|&kind| kind == BoundaryKind::NonReflecting);
    for_planes(grid.nrange(2), |k| {
        let mut chunk = ChunkForces { mass: [0.0; CHUNK], force: [[0.0; CHUNK]; 3] };
        HOURGLASS_ROWS.with_borrow_mut(|rows| {
            if hourglass.is_some() {
                // each cell's hourglass terms once per plane (`hourglass::RowCache`)
                if rows.as_ref().is_none_or(|r| !r.fits(grid)) {
                    *rows = Some(super::hourglass::RowCache::new(grid));
                }
                rows.as_mut().unwrap().reset();
            }
            for j in grid.nrange(1) {
                let n0 = grid.n(0, j, k);
                for i0 in nodes.clone().step_by(CHUNK) {
                    let m = CHUNK.min(nodes.end - i0);
                    chunk_forces(grid, density, pressure, q, j, k, i0, m, &mut chunk);
                    if !stress.is_empty() {
                        chunk_stress(grid, stress, j, k, i0, m, &mut chunk.force);
                    }
                    if let Some((h, void)) = hourglass {
                        let rows = rows.as_mut().unwrap();
                        rows.add_row(grid, h, void, vel0, j, k, i0, &chunk.mass[..m], &mut chunk.force);
                    }
                    // SAFETY: the row (j, k) of plane k belongs to this task alone (`par`).
                    let rows = outs.each_ref().map(|o| unsafe { o.slice(n0 + i0, m) });
                    for (d, row) in rows.into_iter().enumerate() {
                        let (mass, force, u0) =
                            (&chunk.mass[..m], &chunk.force[d][..m], &vel0[d][n0 + i0..n0 + i0 + m]);
                        for t in 0..m {
                            // a node with no mass around it is at rest (its faces carry only void)
                            row[t] = if mass[t] <= 0.0 { 0.0 } else { u0[t] + 0.25 * dt / mass[t] * force[t] };
                        }
                    }
                }
                // symmetry planes: no normal velocity
                for i in [nodes.start, nodes.end - 1] {
                    if on_face(BoundaryKind::Symmetry, 0, i) {
                        outs[0].set(n0 + i, 0.0);
                    }
                }
                for (d, idx) in [(1, j), (2, k)] {
                    if on_face(BoundaryKind::Symmetry, d, idx) {
                        for i in nodes.clone() {
                            outs[d].set(n0 + i, 0.0);
                        }
                    }
                }
                if absorbing {
                    let whole_row =
                        on_face(BoundaryKind::NonReflecting, 1, j) || on_face(BoundaryKind::NonReflecting, 2, k);
                    for i in super::row_face_nodes(nodes.clone(), whole_row) {
                        if let Some(keep) = absorbing_layers(grid, bc, i, j, k) {
                            let u = absorbing_node(grid, dt, forces, bc, &keep, &dropped(&keep), [i, j, k]);
                            for (o, u) in outs.iter().zip(u) {
                                o.set(n0 + i, u);
                            }
                        }
                    }
                }
            }
        });
    });
}

thread_local! {
    /// Each worker's hourglass row cache, kept from step to step (no allocation in a step).
    static HOURGLASS_ROWS: std::cell::RefCell<Option<super::hourglass::RowCache>> = const { std::cell::RefCell::new(None) };
}

/// The new velocity of a node on a `non_reflecting` face (Lysmer and Kuhlemeyer's viscous
/// boundary): its mass, pressure, viscosity, deviatoric and hourglass forces come only from the
/// cells inside (`keep`), as at a free surface, and each face it lies on (`dashpot`) adds the traction
/// -rho c_p u_n normal and -rho c_s u_t tangential to it over the node's quarter of the adjacent
/// faces, rho and the speeds from the inner cell (c_p the eos kernel's longitudinal speed,
/// c_s = sqrt(G / rho) with G the fraction-weighted shear modulus). The dashpot is taken at the
/// time-centred velocity (u0 + u1) / 2, so its work -C |u_mid|^2 dt never adds energy; the
/// interior cells' forces on the node are the ones their PdV and s:D work pays for, so nothing
/// outside the domain does work on it.
fn absorbing_node(
    grid: &Grid,
    dt: f64,
    forces: &NodeForces,
    bc: &Boundaries,
    keep: &[[bool; 2]; 3],
    dashpot: &[[bool; 2]; 3],
    [i, j, k]: [usize; 3],
) -> [f64; 3] {
    let NodeForces { density, pressure, viscosity: q, stress, vel0, hourglass, impedance: ref imp } = *forces;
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
    let damping = damping(grid, density, imp, keep, dashpot, [i, j, k], false);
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
    dashpot: &[[bool; 2]; 3],
    [i, j, k]: [usize; 3],
    domain_only: bool,
) -> [f64; 3] {
    let domain: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.domain_cells(d));
    let in_domain = |c: [usize; 3]| !domain_only || (0..3).all(|d| domain[d].contains(&c[d]));
    let inside = |l: [usize; 3]| keep[0][l[0]] && keep[1][l[1]] && keep[2][l[2]];
    let mut damping = [0.0; 3];
    for a in 0..3 {
        for side in (0..2).filter(|&s| dashpot[a][s]) {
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
pub fn absorbed_work(
    grid: &Grid,
    dt: f64,
    forces: &NodeForces,
    bc: &Boundaries,
    vel1: &[Vec<f64>; 3],
    acc: &mut crate::exact::ExactSum,
) {
    let NodeForces { density, vel0, impedance: ref imp, .. } = *forces;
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
                        let c = damping(grid, density, imp, &keep, &dropped(&keep), [i, j, k], true);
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

/// The layers `keep` leaves out (the `non_reflecting` faces a node lies on, for the dashpot).
fn dropped(keep: &[[bool; 2]; 3]) -> [[bool; 2]; 3] {
    keep.map(|k| k.map(|x| !x))
}

/// Momentum and energy the ghost cells of `outflow` faces gave the domain this step, added to
/// `acc` (a [`super::crossing::Crossing`]: momentum per axis, kg m/s, and energy, J; into the
/// domain positive). A node on such a face feels the ghosts' copied pressure and stress, and
/// no cell's PdV or s:D work pays for that force. Over the nodes on outflow faces that this box
/// owns (each once), with `u1` the velocity `update` gave and `u_in` the one the inside cells'
/// forces alone give (as [`absorbing_node`] computes it, the dashpot of a `non_reflecting`
/// face it also lies on included), the ghosts' impulse is m (u1 - u_in) and their work
/// m (u1 - u_in) . (u0 + u1) / 2, m the node's mass inside the domain as the totals count it
/// (half a node per symmetry plane). Call it before the contact changes `vel1`.
pub fn ghost_exchange(
    grid: &Grid,
    dt: f64,
    forces: &NodeForces,
    bc: &Boundaries,
    vel1: &[Vec<f64>; 3],
    acc: &mut super::crossing::Crossing,
) {
    let NodeForces { density, vel0, .. } = *forces;
    let g = crate::mesh::GHOST;
    let owned: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.owned_nodes(d));
    let domain: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.domain_cells(d));
    let on = |kind: BoundaryKind, d: usize, side: usize, idx: usize| {
        bc[d][side] == kind && grid.at_domain_face(d, side) && idx == if side == 0 { g } else { g + grid.cells[d] }
    };
    for a in 0..3 {
        for side in 0..2 {
            if bc[a][side] != BoundaryKind::Outflow || !grid.at_domain_face(a, side) {
                continue;
            }
            let mut r = owned.clone();
            let plane = if side == 0 { g } else { g + grid.cells[a] };
            r[a] = plane..plane + 1;
            // in parallel over the plane's outer axis (exact sums: the same bits for any split)
            let outer = if a == 2 { 1 } else { 2 };
            let part = crate::par::plane_exact_sums::<5, _>(r[outer].clone(), |x, acc| {
                let mut r = r.clone();
                r[outer] = x..x + 1;
                for k in r[2].clone() {
                    for j in r[1].clone() {
                        for i in r[0].clone() {
                            let idx = [i, j, k];
                            // a node on several outflow faces counts on the first of them only
                            if (0..3).any(|b| {
                                (0..2).any(|s2| (b, s2) < (a, side) && on(BoundaryKind::Outflow, b, s2, idx[b]))
                            }) {
                                continue;
                            }
                            let mut keep = ALL_CELLS;
                            let mut dashpot = [[false; 2]; 3];
                            for b in 0..3 {
                                for s2 in 0..2 {
                                    let nr = on(BoundaryKind::NonReflecting, b, s2, idx[b]);
                                    if nr || on(BoundaryKind::Outflow, b, s2, idx[b]) {
                                        keep[b][s2] = false;
                                    }
                                    dashpot[b][s2] = nr;
                                }
                            }
                            let u_in = absorbing_node(grid, dt, forces, bc, &keep, &dashpot, idx);
                            let mut m = 0.0;
                            super::cells_around(&domain, idx, |ci, cj, ck| {
                                m += density[grid.c(ci, cj, ck)] * grid.volume(ci, cj, ck);
                            });
                            let m = 0.125 * m;
                            let n = grid.n(i, j, k);
                            let mut work = 0.0;
                            for d in 0..3 {
                                let impulse = m * (vel1[d][n] - u_in[d]);
                                acc[1 + d].add(impulse);
                                work += impulse * 0.5 * (vel0[d][n] + vel1[d][n]);
                            }
                            acc[super::crossing::ENERGY].add(work);
                        }
                    }
                }
            });
            super::crossing::merge(acc, &part);
        }
    }
}

/// The 8 cells around a node as layer triples (0 = below the node along that axis, 1 = above).
fn corners() -> impl Iterator<Item = [usize; 3]> {
    (0..8).map(|a| [a & 1, (a >> 1) & 1, (a >> 2) & 1])
}
