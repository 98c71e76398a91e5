//! Ghost-layer refresh at the physical boundaries (the serial stand-in for the MPI halo
//! exchange): `symmetry` mirrors (odd parity for the normal vector component), `outflow` and
//! `non_reflecting` copy the boundary value outwards (zero gradient; a `non_reflecting` face's
//! ghost cells then feed only the remap: `accelerate` replaces their forces by a dashpot). The
//! driver declares which fields each kernel needs refreshed.

use crate::mesh::{GHOST, Grid};
use crate::par::{Out, for_planes};

/// Boundary kind of one face of the domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundaryKind {
    /// Reflecting wall / symmetry plane.
    Symmetry,
    /// Transmitting (zero-gradient) boundary.
    Outflow,
    /// Absorbing boundary for solids and fluids (Lysmer and Kuhlemeyer's viscous boundary): the
    /// face's nodes feel only the material inside plus a dashpot traction -rho c_p u_n normal
    /// and -rho c_s u_t tangential to the face, so a wave reaching it at normal incidence leaves
    /// and the face can only take energy out. Material crosses it like `outflow`.
    NonReflecting,
}

impl BoundaryKind {
    /// Parses the scene/API name.
    pub fn from_name(s: &str) -> Option<BoundaryKind> {
        match s {
            "symmetry" | "reflect" | "wall" => Some(BoundaryKind::Symmetry),
            "outflow" | "transmit" => Some(BoundaryKind::Outflow),
            "non_reflecting" | "absorbing" => Some(BoundaryKind::NonReflecting),
            _ => None,
        }
    }
    /// Name used in scenes and the API.
    pub fn name(self) -> &'static str {
        match self {
            BoundaryKind::Symmetry => "symmetry",
            BoundaryKind::Outflow => "outflow",
            BoundaryKind::NonReflecting => "non_reflecting",
        }
    }
}

/// Boundary kinds per axis, `[low, high]`.
pub type Boundaries = [[BoundaryKind; 2]; 3];

/// Where an array's entries sit along one axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loc {
    /// Cell centres.
    Cell,
    /// Nodes (or faces normal to this axis).
    Node,
}

/// A cell-centred scalar.
pub const CELL: [Loc; 3] = [Loc::Cell, Loc::Cell, Loc::Cell];
/// A node-centred quantity.
pub const NODE: [Loc; 3] = [Loc::Node, Loc::Node, Loc::Node];
/// Face array normal to axis `d`.
pub fn face(d: usize) -> [Loc; 3] {
    let mut l = CELL;
    l[d] = Loc::Node;
    l
}

/// Parity of a scalar: even under every reflection.
pub const EVEN: [bool; 3] = [false; 3];

/// Parity of vector component (or face flux) `d`: odd under reflection in axis `d`.
pub fn odd(d: usize) -> [bool; 3] {
    let mut p = EVEN;
    p[d] = true;
    p
}

/// Parity of tensor component (a, b): odd under reflection in an axis that is exactly one of
/// `a` and `b` (s_xy changes sign across x = 0 and y = 0; s_xx never does).
pub fn odd2(a: usize, b: usize) -> [bool; 3] {
    let mut p = EVEN;
    for (d, v) in p.iter_mut().enumerate() {
        *v = (a == d) != (b == d);
    }
    p
}

/// Where a box's ghost layers come from: the physical boundary kinds on the domain's faces, the
/// neighbouring ranks' boxes across internal faces (`kernels` see an internal face as `outflow`,
/// which applies no wall condition; its ghosts are then overwritten by the exchange).
#[derive(Clone, Debug)]
pub struct Edges {
    /// Boundary kind per face as the kernels see it.
    pub bc: Boundaries,
    /// Rank across each face (None on a face of the domain).
    pub neighbours: [[Option<usize>; 2]; 3],
    /// The communicator of the exchange.
    pub comm: std::sync::Arc<crate::comm::Comm>,
}

impl Edges {
    /// A box that is the whole domain.
    pub fn serial(bc: Boundaries) -> Edges {
        Edges { bc, neighbours: [[None; 2]; 3], comm: std::sync::Arc::new(crate::comm::Comm::serial()) }
    }
    /// True when some face is internal.
    pub fn decomposed(&self) -> bool {
        self.neighbours.iter().flatten().any(Option::is_some)
    }
}

/// Refreshes the ghosts of `a` on every face: the boundary condition on the domain's faces, the
/// halo exchange on internal ones, axis after axis (so corners and edges are filled as in a
/// single box).
pub fn refresh(grid: &Grid, a: &mut [f64], loc: [Loc; 3], odd: [bool; 3], edges: &Edges) {
    if !edges.decomposed() {
        fill(grid, a, loc, odd, &edges.bc);
        return;
    }
    if a.is_empty() {
        return;
    }
    for ax in 0..3 {
        refresh_axis(grid, a, loc, odd, edges, ax);
    }
}

/// Refreshes the ghosts of `a` across the two faces normal to axis `ax` only (boundary
/// condition or exchange): what a kernel that reads its neighbours along `ax` alone needs (a
/// remap sweep along `ax`). The ghost layers of the other axes keep what they held, and so do
/// the corner ghosts this copies from them.
pub fn refresh_axis(grid: &Grid, a: &mut [f64], loc: [Loc; 3], odd: [bool; 3], edges: &Edges, ax: usize) {
    if a.is_empty() {
        return;
    }
    let physical = [edges.neighbours[ax][0].is_none(), edges.neighbours[ax][1].is_none()];
    fill_axis(grid, a, loc, odd, &edges.bc, ax, physical);
    if !(physical[0] && physical[1]) {
        edges.comm.exchange(grid, &edges.neighbours, a, loc, ax);
    }
}

/// Sets every ghost entry of the array `a` (cells or nodes, `loc` CELL or NODE) to NaN: a check
/// that no kernel reads ghosts it did not refresh (see `Solver::poison_stale_ghosts`).
pub fn poison(grid: &Grid, a: &mut [f64], loc: [Loc; 3]) {
    if a.is_empty() {
        return;
    }
    let nodes = loc.contains(&Loc::Node);
    let (dims, stride) = if nodes { (grid.ndim(), grid.nstride()) } else { (grid.cdim(), grid.cstride()) };
    let last = |d: usize| GHOST + grid.cells[d] + usize::from(nodes);
    let interior = |d: usize, i: usize| (GHOST..last(d)).contains(&i);
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                if !(interior(0, i) && interior(1, j) && interior(2, k)) {
                    a[i * stride[0] + j * stride[1] + k * stride[2]] = f64::NAN;
                }
            }
        }
    }
}

/// Fills the ghosts of `a` across internal faces only, leaving the domain's faces as they are:
/// for arrays a kernel computes on the box's own faces whose ghosts the single-box solver never
/// sets (the volume fluxes: the remap reads the donor volumes of ghost cells).
pub fn exchange(grid: &Grid, a: &mut [f64], loc: [Loc; 3], edges: &Edges) {
    if !edges.decomposed() || a.is_empty() {
        return;
    }
    for ax in 0..3 {
        if edges.neighbours[ax].iter().any(Option::is_some) {
            edges.comm.exchange(grid, &edges.neighbours, a, loc, ax);
        }
    }
}

/// Refreshes the ghosts of `a`. `odd[d]`: the quantity changes sign on reflection across a
/// symmetry plane normal to axis d (see [`odd`], [`odd2`]). Node and face arrays use node strides.
pub fn fill(grid: &Grid, a: &mut [f64], loc: [Loc; 3], odd: [bool; 3], bc: &Boundaries) {
    if a.is_empty() {
        return;
    }
    // Axes one after another (later axes then copy the ghosts of earlier ones: corners are
    // filled); within an axis the rows are independent and run in parallel.
    for ax in 0..3 {
        fill_axis(grid, a, loc, odd, bc, ax, [true, true]);
    }
}

/// The boundary condition along axis `ax` on the sides flagged in `sides`.
fn fill_axis(grid: &Grid, a: &mut [f64], loc: [Loc; 3], odd: [bool; 3], bc: &Boundaries, ax: usize, sides: [bool; 2]) {
    let node_layout = loc.contains(&Loc::Node);
    let (dims, stride) = if node_layout { (grid.ndim(), grid.nstride()) } else { (grid.cdim(), grid.cstride()) };
    let g = GHOST;
    if !(sides[0] || sides[1]) {
        return;
    }
    {
        let n = grid.cells[ax];
        let (o1, o2) = match ax {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let odd = odd[ax];
        // (ghost index, source index, negate) for both sides
        let mut pairs = [(0usize, 0usize, false); 2 * GHOST];
        let mut used = 0;
        let mut zero = [None; 2];
        for side in (0..2).filter(|&s| sides[s]) {
            let kind = bc[ax][side];
            let flip = odd && kind == BoundaryKind::Symmetry;
            for s in 0..g {
                let (dst, src) = match (loc[ax], side, kind) {
                    (Loc::Cell, 0, BoundaryKind::Symmetry) => (g - 1 - s, g + s),
                    (Loc::Cell, _, BoundaryKind::Symmetry) => (g + n + s, g + n - 1 - s),
                    (Loc::Cell, 0, BoundaryKind::Outflow | BoundaryKind::NonReflecting) => (g - 1 - s, g),
                    (Loc::Cell, _, BoundaryKind::Outflow | BoundaryKind::NonReflecting) => (g + n + s, g + n - 1),
                    (Loc::Node, 0, BoundaryKind::Symmetry) => (g - 1 - s, g + 1 + s),
                    (Loc::Node, _, BoundaryKind::Symmetry) => (g + n + 1 + s, g + n - 1 - s),
                    (Loc::Node, 0, BoundaryKind::Outflow | BoundaryKind::NonReflecting) => (g - 1 - s, g),
                    (Loc::Node, _, BoundaryKind::Outflow | BoundaryKind::NonReflecting) => (g + n + 1 + s, g + n),
                };
                pairs[used] = (dst, src, flip);
                used += 1;
            }
            if flip && loc[ax] == Loc::Node {
                zero[side] = Some(if side == 0 { g } else { g + n });
            }
        }
        let out = Out::new(a);
        let pairs = &pairs[..used];
        // Layer by layer: each ghost layer is copied from its source along the plane's o1 lines
        // (contiguous for the y and z faces, where o1 is x), then the zeroed symmetry nodes.
        // No pair reads another's ghost, so the order of the layers does not matter.
        let (n1, s1) = (dims[o1], stride[o1]);
        for_planes(0..dims[o2], |b| {
            let plane = b * stride[o2];
            for &(dst, src, flip) in pairs {
                let (d0, s0) = (plane + dst * stride[ax], plane + src * stride[ax]);
                for t in 0..n1 {
                    let v = out.get(s0 + t * s1);
                    out.set(d0 + t * s1, if flip { -v } else { v });
                }
            }
            for z in zero.iter().flatten() {
                let z0 = plane + z * stride[ax];
                for t in 0..n1 {
                    out.set(z0 + t * s1, 0.0);
                }
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Axis;

    #[test]
    fn symmetry_mirrors_and_flips_normal() {
        let ax = Axis::uniform(0.0, 1.0, 4).unwrap();
        let grid = Grid::new([&ax, &ax, &ax]);
        let mut u = vec![0.0; grid.node_len()];
        for (i, v) in u.iter_mut().enumerate() {
            *v = i as f64;
        }
        let bc = [[BoundaryKind::Symmetry; 2]; 3];
        fill(&grid, &mut u, NODE, odd(0), &bc);
        let g = GHOST;
        assert_eq!(u[grid.n(g, 3, 3)], 0.0);
        assert_eq!(u[grid.n(g - 1, 3, 3)], -u[grid.n(g + 1, 3, 3)]);
        let mut c = vec![0.0; grid.cell_len()];
        for (i, v) in c.iter_mut().enumerate() {
            *v = i as f64;
        }
        fill(&grid, &mut c, CELL, EVEN, &bc);
        assert_eq!(c[grid.c(g - 1, 3, 3)], c[grid.c(g, 3, 3)]);
        assert_eq!(c[grid.c(g - 2, 3, 3)], c[grid.c(g + 1, 3, 3)]);
    }
}
