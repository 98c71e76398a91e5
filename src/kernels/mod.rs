//! Physics kernels, one step of the algorithm per module (CloverLeaf-style driver/kernel
//! split). Kernels are functions over field slices: no handles, I/O, MPI or allocation.

pub mod accelerate;
pub mod advec_cell;
pub mod advec_mom;
pub mod calc_dt;
pub mod couple;
pub mod crossing;
pub mod eos;
pub mod flux_calc;
pub mod halo;
pub mod hourglass;
pub mod particles;
pub mod pdv;
pub mod strength;
pub mod summary;
pub mod viscosity;

use crate::mesh::Grid;

/// Calls `f(i, j, k)` for every interior cell of plane `k`.
#[inline(always)]
pub(crate) fn interior_plane(grid: &Grid, k: usize, mut f: impl FnMut(usize, usize, usize)) {
    for j in grid.irange(1) {
        for i in grid.irange(0) {
            f(i, j, k);
        }
    }
}

/// Calls `f(ci, cj, ck)` for each of the 8 cells around node (i, j, k) whose padded indices
/// lie in `inside` (per axis; e.g. `Grid::domain_cells`, the cells a node's share in the
/// totals counts), in (dk, dj, di) order.
#[inline(always)]
pub(crate) fn cells_around(
    inside: &[std::ops::Range<usize>; 3],
    [i, j, k]: [usize; 3],
    mut f: impl FnMut(usize, usize, usize),
) {
    for ck in k - 1..=k {
        for cj in j - 1..=j {
            for ci in i - 1..=i {
                if inside[0].contains(&ci) && inside[1].contains(&cj) && inside[2].contains(&ck) {
                    f(ci, cj, ck);
                }
            }
        }
    }
}

/// The node indices of a row that can lie on a face across it: the whole row `r` when `whole`
/// (the row lies in such a face), else its two ends, each once (one when the row is one node).
#[inline]
pub(crate) fn row_face_nodes(r: std::ops::Range<usize>, whole: bool) -> impl Iterator<Item = usize> {
    let (first, last) = (r.start, r.end - 1);
    let ends = [first, last].into_iter().take(if first == last { 1 } else { 2 });
    let (all, ends) = if whole { (Some(r), None) } else { (None, Some(ends)) };
    all.into_iter().flatten().chain(ends.into_iter().flatten())
}

/// A node field at the 8 corners of cell (i, j, k), corner c = di + 2 dj + 4 dk.
#[inline(always)]
pub(crate) fn cell_corners(grid: &Grid, vel: &[f64], i: usize, j: usize, k: usize) -> [f64; 8] {
    let s = grid.nstride();
    let n = grid.n(i, j, k);
    std::array::from_fn(|c| vel[n + (c & 1) * s[0] + ((c >> 1) & 1) * s[1] + (c >> 2) * s[2]])
}

/// Average of the `d`-component of node velocity over the 4 nodes of the `d`-face of cell
/// `(i,j,k)` at its low side (node plane `i` for d = 0).
#[inline(always)]
pub(crate) fn face_velocity(grid: &Grid, vel: &[f64], d: usize, i: usize, j: usize, k: usize) -> f64 {
    let s = grid.nstride();
    let n = grid.n(i, j, k);
    let (a, b) = match d {
        0 => (s[1], s[2]),
        1 => (s[0], s[2]),
        _ => (s[0], s[1]),
    };
    0.25 * (vel[n] + vel[n + a] + vel[n + b] + vel[n + a + b])
}

/// Mass of the control volume of node (i, j, k): 1/8 of each of its 8 cells' mass, from the
/// cell (mixture) density.
#[inline(always)]
pub(crate) fn node_mass(grid: &Grid, density: &[f64], i: usize, j: usize, k: usize) -> f64 {
    let cs = grid.cstride();
    // cell (i-1, j-1, k-1) is the lowest of the 8 around node (i,j,k)
    let c0 = grid.c(i - 1, j - 1, k - 1);
    let mut mass = 0.0;
    for dk in 0..2 {
        for dj in 0..2 {
            for di in 0..2 {
                mass += density[c0 + di + dj * cs[1] + dk * cs[2]] * grid.volume(i - 1 + di, j - 1 + dj, k - 1 + dk);
            }
        }
    }
    0.125 * mass
}

/// Area of the `d`-face of padded cell (i, j, k).
#[inline(always)]
pub(crate) fn face_area(grid: &Grid, d: usize, i: usize, j: usize, k: usize) -> f64 {
    match d {
        0 => grid.width[1][j] * grid.width[2][k],
        1 => grid.width[0][i] * grid.width[2][k],
        _ => grid.width[0][i] * grid.width[1][j],
    }
}
