//! Field summary (CloverLeaf's field_summary): mass, momentum, internal, kinetic and total
//! energy of the interior, summed per plane in a fixed order so the figures are reproducible.

use super::interior_plane;
use crate::exact::ExactSum;
use crate::fields::MaterialFields;
use crate::mesh::Grid;
use crate::par::plane_exact_sums;

/// Conserved totals of the interior.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Totals {
    /// Mass, kg.
    pub mass: f64,
    /// Momentum per axis, kg m/s.
    pub momentum: [f64; 3],
    /// Internal energy, J.
    pub internal_energy: f64,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// The rigid projectile's momentum (its share inside the domain: 1/2 per symmetry plane
    /// it straddles), kg m/s; zero without a projectile.
    pub projectile_momentum: [f64; 3],
    /// The rigid projectile's kinetic energy (domain share), J.
    pub projectile_kinetic_energy: f64,
}

impl Totals {
    /// Internal + kinetic energy of the target plus the projectile's kinetic energy, J.
    pub fn total_energy(&self) -> f64 {
        self.internal_energy + self.kinetic_energy + self.projectile_kinetic_energy
    }
    /// Momentum of the target plus the projectile's, kg m/s.
    pub fn total_momentum(&self) -> [f64; 3] {
        let (a, b) = (self.momentum, self.projectile_momentum);
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }
}

thread_local! {
    /// Per worker: the material masses of the two cell planes around a node plane (`sums`),
    /// kept between calls so the totals allocate nothing after the first.
    static NODE_PLANE_MASSES: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Sums the totals of this box, exactly (so that the ranks' sums add to the single-box sum
/// bit for bit; [`Totals::from_sums`] rounds them). Cells count once, in the box that holds
/// them; nodes count once, in the box that owns them (`Grid::owned_nodes`), and a node's mass
/// is 1/8 of each cell around it that lies inside the domain, so a node on a boundary carries
/// the part of its control volume that lies inside.
pub fn sums(grid: &Grid, mats: &[MaterialFields], vel: &[Vec<f64>; 3]) -> [ExactSum; 6] {
    let mut cell = plane_exact_sums::<2, _>(grid.irange(2), |k, acc| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let v = grid.volume(i, j, k);
            for mf in mats {
                if mf.is_void() {
                    continue;
                }
                let mass = mf.vf_at(c) * mf.density[c] * v;
                acc[0].add(mass);
                acc[1].add(mass * mf.sie[c]);
            }
        });
    });
    let inside: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.domain_cells(d));
    let owned: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.owned_nodes(d));
    let massive: Vec<&MaterialFields> = mats.iter().filter(|m| !m.is_void()).collect();
    let nm = massive.len();
    let dims = grid.cdim();
    // the buffer's slot of each material's mass in cell (ci, cj) of cell plane k - 1 + `slot`
    let at = |slot: usize, ci: usize, cj: usize| ((slot * dims[1] + cj) * dims[0] + ci) * nm;
    let node = plane_exact_sums::<4, _>(owned[2].clone(), |k, acc| {
        NODE_PLANE_MASSES.with(|buf| {
            // Each material's mass in the two cell planes around node plane k, computed once
            // per cell here instead of once for each of the cell's 8 nodes; a node then adds
            // them in the order it did before (cell by cell, material by material), so the
            // sums are the same bits.
            let mut buf = buf.borrow_mut();
            buf.resize(2 * dims[0] * dims[1] * nm, 0.0);
            for (slot, ck) in [k - 1, k].into_iter().enumerate() {
                let plane_inside = inside[2].contains(&ck);
                for cj in 0..dims[1] {
                    let row_inside = plane_inside && inside[1].contains(&cj);
                    for ci in 0..dims[0] {
                        let base = at(slot, ci, cj);
                        let slots = &mut buf[base..base + nm];
                        if row_inside && inside[0].contains(&ci) {
                            let c = grid.c(ci, cj, ck);
                            let v = grid.volume(ci, cj, ck);
                            for (x, mf) in slots.iter_mut().zip(&massive) {
                                *x = mf.vf_at(c) * mf.density[c] * v;
                            }
                        } else {
                            // a cell outside the domain adds +0: the node masses are the same
                            // except where every term is zero, and a zero adds nothing below
                            slots.fill(0.0);
                        }
                    }
                }
            }
            for j in owned[1].clone() {
                for i in owned[0].clone() {
                    let mut m = 0.0;
                    // the 8 cells around the node in (dk, dj, di) order, as `cells_around`
                    for slot in 0..2 {
                        for cj in j - 1..=j {
                            for ci in i - 1..=i {
                                let base = at(slot, ci, cj);
                                for x in &buf[base..base + nm] {
                                    m += x;
                                }
                            }
                        }
                    }
                    m *= 0.125;
                    let n = grid.n(i, j, k);
                    let u = [vel[0][n], vel[1][n], vel[2][n]];
                    if m == 0.0 && u.iter().all(|x| x.is_finite()) {
                        // every term below is a zero, which an exact sum does not see
                        continue;
                    }
                    acc[0].add(m * u[0]);
                    acc[1].add(m * u[1]);
                    acc[2].add(m * u[2]);
                    acc[3].add(0.5 * m * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]));
                }
            }
        })
    });
    let [m, ie] = std::mem::take(&mut cell);
    let [px, py, pz, ke] = node;
    [m, ie, px, py, pz, ke]
}

impl Totals {
    /// Totals from the (rank-summed) [`sums`].
    pub fn from_sums(s: &[ExactSum; 6]) -> Totals {
        Totals {
            mass: s[0].value(),
            momentum: [s[2].value(), s[3].value(), s[4].value()],
            internal_energy: s[1].value(),
            kinetic_energy: s[5].value(),
            ..Totals::default()
        }
    }
}

/// The totals of a single box (the whole domain).
pub fn totals(grid: &Grid, mats: &[MaterialFields], vel: &[Vec<f64>; 3]) -> Totals {
    Totals::from_sums(&sums(grid, mats, vel))
}
