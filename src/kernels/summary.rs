//! Field summary (CloverLeaf's field_summary): mass, momentum, internal, kinetic and total
//! energy of the interior, summed per plane in a fixed order so the figures are reproducible.

use super::interior_plane;
use crate::fields::MaterialFields;
use crate::mesh::Grid;
use crate::par::plane_sums;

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

/// Sums the totals. Node masses count only the interior cells around each node, so a node on a
/// boundary carries the part of its control volume that lies inside the domain.
pub fn totals(grid: &Grid, mats: &[MaterialFields], vel: &[Vec<f64>; 3]) -> Totals {
    let cell = plane_sums::<2, _>(grid.irange(2), |k| {
        let (mut m, mut ie) = (0.0, 0.0);
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let v = grid.volume(i, j, k);
            for mf in mats {
                if mf.is_void() {
                    continue;
                }
                let mass = mf.vf_at(c) * mf.density[c] * v;
                m += mass;
                ie += mass * mf.sie[c];
            }
        });
        [m, ie]
    });
    let g = crate::mesh::GHOST;
    let inside = |d: usize, i: usize| i >= g && i < g + grid.cells[d];
    let node = plane_sums::<4, _>(grid.nrange(2), |k| {
        let mut s = [0.0; 4];
        for j in grid.nrange(1) {
            for i in grid.nrange(0) {
                let mut m = 0.0;
                for dk in 0..2 {
                    for dj in 0..2 {
                        for di in 0..2 {
                            let (ci, cj, ck) = (i - 1 + di, j - 1 + dj, k - 1 + dk);
                            if inside(0, ci) && inside(1, cj) && inside(2, ck) {
                                let c = grid.c(ci, cj, ck);
                                let v = grid.volume(ci, cj, ck);
                                for mf in mats {
                                    if !mf.is_void() {
                                        m += mf.vf_at(c) * mf.density[c] * v;
                                    }
                                }
                            }
                        }
                    }
                }
                m *= 0.125;
                let n = grid.n(i, j, k);
                let u = [vel[0][n], vel[1][n], vel[2][n]];
                s[0] += m * u[0];
                s[1] += m * u[1];
                s[2] += m * u[2];
                s[3] += 0.5 * m * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
            }
        }
        s
    });
    Totals {
        mass: cell[0],
        momentum: [node[0], node[1], node[2]],
        internal_energy: cell[1],
        kinetic_energy: node[3],
        ..Totals::default()
    }
}
