//! What crosses the open domain faces (`outflow` and `non_reflecting`) in the remap: mass,
//! momentum and energy, summed exactly, so the conservation figures can count them as the
//! dashpot work is counted (DESIGN.md, "Boundaries": the ledger). The Lagrangian phase's part,
//! the ghost cells' work on the nodes of outflow faces, is `accelerate::ghost_exchange`.
//!
//! The cell part is the material mass and internal energy through the open faces. The node
//! part follows from the momentum remap: a node whose 8 cells lie inside the domain changes its
//! momentum and kinetic energy (with its defect, which the kinetic-energy fix returns to its
//! cells) by exactly its two links' fluxes, so along a row such nodes add up to the fluxes at
//! the ends of their run. A node on an open face straddles it: it is counted by its own change
//! (its domain share of mass, as `summary::sums` counts it, times its velocities before and
//! after, plus the domain cells' share of its defect). Nodes on symmetry planes count as
//! inside (their mirror half is the ghosts'), with their run weighted by the share the totals
//! give them, and nothing crosses a symmetry plane. So, with the kinetic-energy fix on, a
//! sweep changes the total energy by the sum here plus what the fix could not balance, to
//! round-off; the closed-box audit (docs/VALIDATION.md) is the check that symmetry planes carry
//! nothing.

use crate::exact::ExactSum;
use crate::fields::MaterialFields;
use crate::kernels::halo::{Boundaries, BoundaryKind};
use crate::mesh::{GHOST, Grid};
use crate::par::plane_exact_sums;
use rayon::prelude::*;

/// Into the domain through its open faces, summed exactly: mass (kg), momentum per axis
/// (kg m/s) and energy (J), in that order.
pub type Crossing = [ExactSum; 5];

/// Index of the energy sum in a [`Crossing`].
pub const ENERGY: usize = 4;

/// An empty [`Crossing`].
pub fn none() -> Crossing {
    std::array::from_fn(|_| ExactSum::new())
}

/// Adds `b` into `a`.
pub fn merge(a: &mut Crossing, b: &Crossing) {
    for (x, y) in a.iter_mut().zip(b) {
        x.merge(y);
    }
}

/// True when side `side` of axis `d` is a face of the whole domain that material can cross.
fn open_face(grid: &Grid, bc: &Boundaries, d: usize, side: usize) -> bool {
    bc[d][side] != BoundaryKind::Symmetry && grid.at_domain_face(d, side)
}

/// Whether padded node index `idx` on axis `d` lies on an open face, and on a symmetry plane.
fn node_faces(grid: &Grid, bc: &Boundaries, d: usize, idx: usize) -> (bool, bool) {
    let side = if idx == GHOST {
        0
    } else if idx == GHOST + grid.cells[d] {
        1
    } else {
        return (false, false);
    };
    if !grid.at_domain_face(d, side) {
        return (false, false);
    }
    let open = bc[d][side] != BoundaryKind::Symmetry;
    (open, !open)
}

/// True when the domain has an open face. Every box then does the sweep's sums, also one that
/// touches none: its runs' links at internal faces cancel its neighbours'.
pub fn any_open(bc: &Boundaries) -> bool {
    bc.iter().flatten().any(|&k| k != BoundaryKind::Symmetry)
}

/// Calls `f(i, j, k)` for every owned node of plane `k` on an open face, each once, in a fixed
/// order.
fn open_nodes(grid: &Grid, bc: &Boundaries, k: usize, mut f: impl FnMut(usize, usize, usize)) {
    let owned: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.owned_nodes(d));
    let on_open = |d: usize, idx: usize| node_faces(grid, bc, d, idx).0;
    for j in owned[1].clone() {
        let whole = on_open(1, j) || on_open(2, k);
        for i in super::row_face_nodes(owned[0].clone(), whole).filter(|&i| whole || on_open(0, i)) {
            f(i, j, k);
        }
    }
}

/// The open faces' node velocities before a sweep, one list per owned node plane (reused: no
/// allocation once they have grown).
pub type Saved = Vec<Vec<[f64; 3]>>;

/// Records the velocities of the open faces' nodes before a sweep, plane by plane in parallel.
pub fn before_sweep(grid: &Grid, bc: &Boundaries, vel: &[Vec<f64>; 3], saved: &mut Saved) {
    let planes = grid.owned_nodes(2);
    saved.resize_with(planes.len(), Vec::new);
    saved.par_iter_mut().zip(planes.into_par_iter()).for_each(|(plane, k)| {
        plane.clear();
        open_nodes(grid, bc, k, |i, j, k| {
            let n = grid.n(i, j, k);
            plane.push([vel[0][n], vel[1][n], vel[2][n]]);
        });
    });
}

/// The arrays of a finished sweep along `dir` that the crossing is read from.
pub struct Sweep<'a> {
    /// The sweep's axis.
    pub dir: usize,
    /// The materials (their face fluxes are `mat_flux`).
    pub mats: &'a [MaterialFields],
    /// Per-material face fluxes of the sweep.
    pub mat_flux: &'a [crate::fields::MaterialFlux],
    /// Total mass flux through each dir-face, kg (ghosts refreshed).
    pub mass_flux: &'a [f64],
    /// Cell masses after the sweep, kg (ghosts refreshed).
    pub cell_mass: &'a [f64],
    /// Node masses after the sweep (8 cells' eighths, ghosts included), kg.
    pub mass_post: &'a [f64],
    /// Node velocities after the sweep, m/s.
    pub vel: &'a [Vec<f64>; 3],
    /// Momentum flux from node n to node n + 1 along dir, per axis, kg m/s.
    pub momentum_flux: &'a [Vec<f64>; 3],
    /// Kinetic energy flux from node n to node n + 1 along dir, J.
    pub kinetic_flux: &'a [f64],
    /// Each node's kinetic energy defect per unit of its post-sweep mass, J/kg.
    pub kinetic_defect: &'a [f64],
}

/// What crossed the open faces in a finished sweep, given the velocities `saved` by
/// [`before_sweep`]: into the domain positive.
pub fn after_sweep(grid: &Grid, bc: &Boundaries, s: &Sweep, saved: &Saved) -> Crossing {
    let dir = s.dir;
    let owned: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.owned_nodes(d));
    let k0 = owned[2].start;
    let mut acc = plane_exact_sums::<5, _>(owned[2].clone(), |k, acc| {
        open_face_nodes(grid, bc, s, k, &saved[k - k0], acc);
        if dir != 2 {
            runs(grid, bc, s, |q| q == k, acc);
        }
    });
    if dir == 2 {
        // the runs go along z: split them by y instead
        let by_y = plane_exact_sums::<5, _>(owned[1].clone(), |j, acc| runs(grid, bc, s, |q| q == j, acc));
        merge(&mut acc, &by_y);
    }
    // cells: material mass and internal energy through the open dir-faces
    let t: Vec<usize> = (0..3).filter(|&d| d != dir).collect();
    for side in (0..2).filter(|&side| open_face(grid, bc, dir, side)) {
        let sign = if side == 0 { 1.0 } else { -1.0 };
        let plane = GHOST + side * grid.cells[dir];
        for b in grid.irange(t[1]) {
            for a in grid.irange(t[0]) {
                let mut idx = [0; 3];
                idx[dir] = plane;
                idx[t[0]] = a;
                idx[t[1]] = b;
                let face = grid.n(idx[0], idx[1], idx[2]);
                for (mf, fl) in s.mats.iter().zip(s.mat_flux) {
                    if mf.is_void() || mf.carried {
                        continue;
                    }
                    acc[0].add(sign * fl.mass[face]);
                    acc[ENERGY].add(sign * fl.energy[face]);
                }
            }
        }
    }
    acc
}

/// The own change of the open faces' nodes in plane `k` (`saved`: their velocities before).
fn open_face_nodes(grid: &Grid, bc: &Boundaries, s: &Sweep, k: usize, saved: &[[f64; 3]], acc: &mut Crossing) {
    let inside: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.domain_cells(d));
    let ns = grid.nstride()[s.dir];
    let mut next = saved.iter();
    open_nodes(grid, bc, k, |i, j, k| {
        let u0 = next.next().expect("the same nodes as before_sweep");
        let n = grid.n(i, j, k);
        let (mut m_post, mut m_pre) = (0.0, 0.0);
        super::cells_around(&inside, [i, j, k], |ci, cj, ck| {
            let c = grid.c(ci, cj, ck);
            m_post += s.cell_mass[c];
            // the mass before the sweep: the dir-faces' fluxes undone
            let lo = grid.n(ci, cj, ck);
            m_pre += s.cell_mass[c] - s.mass_flux[lo] + s.mass_flux[lo + ns];
        });
        let (m_post, m_pre) = (0.125 * m_post, 0.125 * m_pre);
        let u1 = [s.vel[0][n], s.vel[1][n], s.vel[2][n]];
        let (mut ke0, mut ke1) = (0.0, 0.0);
        for d in 0..3 {
            acc[1 + d].add(m_post * u1[d] - m_pre * u0[d]);
            ke0 += u0[d] * u0[d];
            ke1 += u1[d] * u1[d];
        }
        acc[ENERGY].add(0.5 * m_post * ke1 - 0.5 * m_pre * ke0 + m_post * s.kinetic_defect[n]);
    });
}

/// The fluxes through the end links of the runs of inside nodes along the sweep axis, for the
/// rows whose outer transverse index passes `pick` (z for the x and y sweeps, y for z).
fn runs(grid: &Grid, bc: &Boundaries, s: &Sweep, pick: impl Fn(usize) -> bool, acc: &mut Crossing) {
    let dir = s.dir;
    let t: Vec<usize> = (0..3).filter(|&d| d != dir).collect();
    let owned: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.owned_nodes(d));
    let r = owned[dir].clone();
    let (lo_open, _) = node_faces(grid, bc, dir, r.start);
    let (hi_open, _) = node_faces(grid, bc, dir, r.end - 1);
    let a = if lo_open { r.start + 1 } else { r.start };
    let b = if hi_open { r.end - 2 } else { r.end - 1 };
    if a > b {
        return;
    }
    // a run's end on a symmetry plane passes nothing; one at an internal face passes what the
    // neighbouring box's run takes (the exact sums cancel)
    let lo_link = !node_faces(grid, bc, dir, a).1;
    let hi_link = !node_faces(grid, bc, dir, b).1;
    for q in owned[t[1]].clone().filter(|&q| pick(q)) {
        let (q_open, q_sym) = node_faces(grid, bc, t[1], q);
        if q_open {
            continue;
        }
        for p in owned[t[0]].clone() {
            let (p_open, p_sym) = node_faces(grid, bc, t[0], p);
            if p_open {
                continue;
            }
            // the totals' share of a node on symmetry planes across the row
            let w = if p_sym { 0.5 } else { 1.0 } * if q_sym { 0.5 } else { 1.0 };
            let node = |x: usize| {
                let mut idx = [0; 3];
                idx[dir] = x;
                idx[t[0]] = p;
                idx[t[1]] = q;
                grid.n(idx[0], idx[1], idx[2])
            };
            for (on, link, sign) in [(lo_link, node(a - 1), 1.0), (hi_link, node(b), -1.0)] {
                if !on {
                    continue;
                }
                for d in 0..3 {
                    acc[1 + d].add(sign * w * s.momentum_flux[d][link]);
                }
                acc[ENERGY].add(sign * w * s.kinetic_flux[link]);
            }
        }
    }
}
