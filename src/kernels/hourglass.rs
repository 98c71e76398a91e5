//! Hourglass control (viscous, Flanagan-Belytschko form) for scenes with strength.
//!
//! The node-velocity patterns xi eta, eta zeta, zeta xi and xi eta zeta of a cell (xi, eta,
//! zeta = +-1 at its corners) give no velocity gradient at the cell centre, so neither the
//! pressure (divergence) nor the deviatoric stress (strain rate) resists them. In a gas they
//! are harmless; in a solid they grow from the grid-scale noise of contact and mixed cells,
//! and the nonlinear constitutive update (compaction, the tension limit, damage) turns them
//! into grid-scale stress that fails concrete far from any load (docs/VALIDATION.md, "Noise
//! in the target"). Each cell resists its own hourglass velocity with
//!
//!   f_a = -Q sum_alpha Gamma_alpha,a (Gamma_alpha . u) = -8 Q (P u)_a,
//!   Q = kappa rho c V^(2/3) / 4
//!
//! (the viscous form of Flanagan and Belytschko 1981, LS-DYNA's hourglass type 1/2 with
//! coefficient kappa, default 0.1), where P is the projection on the hourglass space. On the
//! grid's box cells the hourglass vectors are orthogonal to every linear field, so P u is u
//! minus its trilinear fit's linear part: the control never acts on rigid motion or uniform
//! strain, and the damping rate of a pure hourglass mode is about 16 kappa c / h (1.6 c / h at
//! the default, within the explicit limit 2 / dt for any cfl < 1).
//!
//! The forces use the start-of-step velocity (in `accelerate`); their work over the step's
//! time-centred velocity, 8 Q dt (P u0).(P u_mid) per cell, is heat added to the cell's
//! materials by mass (`heat`), so total energy balances exactly.

use crate::fields::MaterialFields;
use crate::mesh::Grid;
use crate::par::Out;

/// Default hourglass coefficient kappa (LS-DYNA's default QH).
pub const DEFAULT_KAPPA: f64 = 0.1;

/// What the control needs of the solver's cell state: coefficient, mixture density and sound
/// speed, and the rigid projectile's occupancy (empty without one). The void fractions come
/// separately (from the materials, which `heat` also writes).
#[derive(Clone, Copy)]
pub struct Cells<'a> {
    /// Coefficient kappa.
    pub kappa: f64,
    /// Cell mixture density, kg/m^3.
    pub density: &'a [f64],
    /// Cell sound speed (with the shear stiffness), m/s.
    pub sound_speed: &'a [f64],
    /// Projectile volume fraction per cell (empty: no projectile).
    pub occupied: &'a [f64],
}

/// The void material's volume fractions (empty when the scene has no void).
pub fn void_fraction(mats: &[MaterialFields]) -> &[f64] {
    mats.iter().find(|m| m.is_void()).map_or(&[][..], |m| &m.vf[..])
}

/// Void fraction above which a cell gets no hourglass control: 0, i.e. any cell with void.
/// Half-void (0.5, the rule that places the target's faces) gives better depths and energy
/// balance in the Forrestal runs. But the remap's clamp on nearly emptied free-surface nodes
/// (`advec_mom`) then loses momentum above round-off (docs/VALIDATION.md, "Noise in the
/// target"). So 0 stays until that clamp conserves momentum.
pub const DUST_VOID_FRACTION: f64 = 0.0;

/// Hourglass viscosity Q of cell (i, j, k), N s/m. Zero in cells the projectile cuts, and in
/// cells whose void fraction is above [`DUST_VOID_FRACTION`]. Across the contact the node
/// velocities jump from the body's to the target's by design, and damping that jump would be
/// viscous drag on the body. Where void is present, a free surface crosses the cell. Dust
/// there carries no pressure against void (`materials::eos_in_cell`), and it should carry no
/// hourglass force either, which would push it against walls it does not touch.
#[inline(always)]
pub fn coefficient(grid: &Grid, cells: &Cells, void: &[f64], i: usize, j: usize, k: usize) -> f64 {
    let c = grid.c(i, j, k);
    if (!cells.occupied.is_empty() && cells.occupied[c] > 0.0) || (!void.is_empty() && void[c] > DUST_VOID_FRACTION) {
        return 0.0;
    }
    let (kappa, density, sound_speed) = (cells.kappa, cells.density, cells.sound_speed);
    let r = density[c] * sound_speed[c];
    if r == 0.0 {
        return 0.0;
    }
    let area = grid.width_pow_2_3[0][i] * grid.width_pow_2_3[1][j] * grid.width_pow_2_3[2][k];
    0.25 * kappa * r * area
}

/// The hourglass modes of a node field at the corners of a cell: its products Gamma_b . u
/// with the patterns xi eta, xi zeta, eta zeta and xi eta zeta (xi, eta, zeta = +-1 at corner
/// a = di + 2 dj + 4 dk), by the butterflies of the 8-point Walsh-Hadamard transform (18 adds).
#[inline(always)]
fn modes(u: &[f64; 8]) -> [f64; 4] {
    // along xi: the sums and differences of the corner pairs dj + 2 dk
    let s: [f64; 4] = std::array::from_fn(|p| u[2 * p + 1] + u[2 * p]);
    let d: [f64; 4] = std::array::from_fn(|p| u[2 * p + 1] - u[2 * p]);
    // along eta, per dk: the xi eta, xi and eta parts
    let xi_eta = [d[1] - d[0], d[3] - d[2]];
    let xi = [d[1] + d[0], d[3] + d[2]];
    let eta = [s[1] - s[0], s[3] - s[2]];
    [xi_eta[0] + xi_eta[1], xi[1] - xi[0], eta[1] - eta[0], xi_eta[1] - xi_eta[0]]
}

/// 8 P u at the 8 corners from the modes `h` of [`modes`]: sum_b h_b Gamma_b,a. The 4 patterns
/// are orthogonal with norm^2 8 over the corners, so this is 8x the projection on them, which
/// on the grid's box cells is u minus its trilinear fit's linear part.
#[inline(always)]
fn corner_parts(h: &[f64; 4]) -> [f64; 8] {
    let [xi_eta, xi_zeta, eta_zeta, xi_eta_zeta] = *h;
    let mut p = [0.0; 8];
    for (dk, zeta) in [(0, -1.0), (1, 1.0)] {
        // at this zeta, the coefficients of xi eta, xi and eta
        let (a, b, c) = (xi_eta + zeta * xi_eta_zeta, zeta * xi_zeta, zeta * eta_zeta);
        let (apc, amc) = (a + c, a - c);
        p[4 * dk] = amc - b;
        p[4 * dk + 1] = b - apc;
        p[4 * dk + 2] = -amc - b;
        p[4 * dk + 3] = apc + b;
    }
    p
}

/// 8 P u of a velocity component at the 8 corners of cell (i, j, k).
#[inline(always)]
fn parts(grid: &Grid, vel: &[f64], i: usize, j: usize, k: usize) -> [f64; 8] {
    corner_parts(&modes(&super::cell_corners(grid, vel, i, j, k)))
}

/// Hourglass part P u of a velocity component at the 8 corners of cell (i, j, k), corner
/// a = di + 2 dj + 4 dk (the tests' reference; the kernels use 8 P u, [`parts`]).
#[cfg(test)]
fn residual(grid: &Grid, vel: &[f64], i: usize, j: usize, k: usize) -> [f64; 8] {
    parts(grid, vel, i, j, k).map(|p| 0.125 * p)
}

/// Hourglass force on node (i, j, k) from its 8 cells, N (three components), ghosts included
/// (a boundary node's mass includes its ghost cells, the mirror or copy of the interior, so
/// their hourglass force is part of its balance), except the layers `keep` leaves out (the
/// ghost cells across a `non_reflecting` face; `accelerate::ALL_CELLS` elsewhere).
#[inline]
pub fn node_force(
    grid: &Grid,
    cells: &Cells,
    void: &[f64],
    vel: &[Vec<f64>; 3],
    i: usize,
    j: usize,
    k: usize,
    keep: &[[bool; 2]; 3],
) -> [f64; 3] {
    let mut f = [0.0; 3];
    for dk in 0..2 {
        for dj in 0..2 {
            for di in 0..2 {
                if !(keep[0][di] && keep[1][dj] && keep[2][dk]) {
                    continue;
                }
                let (ci, cj, ck) = (i + di - 1, j + dj - 1, k + dk - 1);
                let q = coefficient(grid, cells, void, ci, cj, ck);
                if q == 0.0 {
                    continue;
                }
                // the node is corner (1 - di, 1 - dj, 1 - dk) of that cell
                let a = (1 - di) + 2 * (1 - dj) + 4 * (1 - dk);
                for (d, fd) in f.iter_mut().enumerate() {
                    *fd -= q * parts(grid, &vel[d], ci, cj, ck)[a];
                }
            }
        }
    }
    f
}

/// The hourglass terms of the cells around a plane of node rows, each cell's computed once
/// per plane: for node row (j, k) the cell rows j - 1 and j of cell planes k - 1 and k, with
/// the cell row j kept for node row j + 1 (the rows go up in j). Per cell: its coefficient Q
/// and, where Q > 0, 8 P u (the hourglass part, see [`corner_parts`]) of each velocity component at its 8 corners,
/// computed by the same expressions as [`node_force`], so [`RowCache::node_force`] gives its
/// bits.
pub struct RowCache {
    /// Cells per row (the padded x extent).
    len: usize,
    /// Cell row held by each of the two row slots (usize::MAX: none).
    held: [usize; 2],
    /// Per slot and cell plane (dk): Q per cell, then the 24 values 8 P u (component d,
    /// corner a at index 1 + 8 d + a) per cell, cell-major (25 values per cell).
    values: Vec<f64>,
}

/// Values per cell in a [`RowCache`]: Q and 3 x 8 corner values 8 P u.
const PER_CELL: usize = 25;

impl RowCache {
    /// A cache for the node rows of one plane task (allocated once per thread and reused).
    pub fn new(grid: &Grid) -> RowCache {
        let len = grid.cdim()[0];
        RowCache { len, held: [usize::MAX; 2], values: vec![0.0; 2 * 2 * len * PER_CELL] }
    }

    /// True when the cache has this grid's row length.
    pub fn fits(&self, grid: &Grid) -> bool {
        self.len == grid.cdim()[0]
    }

    /// Forgets the held rows (a new plane, or a new step).
    pub fn reset(&mut self) {
        self.held = [usize::MAX; 2];
    }

    fn slot(&self, s: usize, dk: usize) -> usize {
        (s * 2 + dk) * self.len * PER_CELL
    }

    /// Makes the cell rows j - 1 and j of cell planes k - 1 and k present.
    fn prepare(&mut self, grid: &Grid, cells: &Cells, void: &[f64], vel: &[Vec<f64>; 3], j: usize, k: usize) {
        let cells_x = grid.nrange(0).start - 1..grid.nrange(0).end;
        for cj in [j - 1, j] {
            if self.held.contains(&cj) {
                continue;
            }
            // the slot not holding the other row this node row needs
            let other = if cj == j { j - 1 } else { j };
            let s = if self.held[0] == other { 1 } else { 0 };
            self.held[s] = cj;
            for dk in 0..2 {
                let ck = k + dk - 1;
                let base = self.slot(s, dk);
                for ci in cells_x.clone() {
                    let v = &mut self.values[base + ci * PER_CELL..base + (ci + 1) * PER_CELL];
                    let q = coefficient(grid, cells, void, ci, cj, ck);
                    v[0] = q;
                    if q == 0.0 {
                        continue;
                    }
                    for (d, vd) in vel.iter().enumerate() {
                        v[1 + 8 * d..9 + 8 * d].copy_from_slice(&parts(grid, vd, ci, cj, ck));
                    }
                }
            }
        }
    }

    /// [`node_force`] of node (i, j, k) with every cell counted, from the cached cells (same
    /// bits). `prepare` must have been called for (j, k).
    #[inline(always)]
    fn force(&self, i: usize, j: usize) -> [f64; 3] {
        let mut f = [0.0; 3];
        for dk in 0..2 {
            for dj in 0..2 {
                let cj = j + dj - 1;
                let s = if self.held[0] == cj { 0 } else { 1 };
                let base = self.slot(s, dk);
                for di in 0..2 {
                    let ci = i + di - 1;
                    let v = &self.values[base + ci * PER_CELL..base + (ci + 1) * PER_CELL];
                    let q = v[0];
                    if q == 0.0 {
                        continue;
                    }
                    let a = (1 - di) + 2 * (1 - dj) + 4 * (1 - dk);
                    for (d, fd) in f.iter_mut().enumerate() {
                        *fd -= q * v[1 + 8 * d + a];
                    }
                }
            }
        }
        f
    }

    /// [`node_force`] (every cell counted) of the nodes i0 .. i0 + out.len() of row (j, k)
    /// whose `mass` is positive, added as 4x the force to `out` (the chunk forces of
    /// `accelerate`); the others are left alone.
    pub fn add_row(
        &mut self,
        grid: &Grid,
        cells: &Cells,
        void: &[f64],
        vel: &[Vec<f64>; 3],
        j: usize,
        k: usize,
        i0: usize,
        mass: &[f64],
        out: &mut [[f64; super::accelerate::CHUNK]; 3],
    ) {
        self.prepare(grid, cells, void, vel, j, k);
        for (t, _) in mass.iter().enumerate().filter(|(_, m)| **m > 0.0) {
            let hg = self.force(i0 + t, j);
            for (force, h) in out.iter_mut().zip(hg) {
                // the chunk's forces are 4x (the 1/4 of the face shares is applied there)
                force[t] += 4.0 * h;
            }
        }
    }
}

/// Adds the step's hourglass work (forces from `v0`, over the time-centred velocity) to the
/// internal energy of every cell's materials, shared by mass. The void fractions are read from
/// `mats` (unchanged since the forces were computed).
pub fn heat(grid: &Grid, dt: f64, cells: &Cells, v0: &[Vec<f64>; 3], v1: &[Vec<f64>; 3], mats: &mut [MaterialFields]) {
    // (volume fraction, energy) of every material with mass, and the void's fractions
    let mut parts: Vec<(&[f64], Out)> = Vec::new();
    let mut void: &[f64] = &[];
    for m in mats.iter_mut() {
        let is_void = m.is_void();
        let MaterialFields { vf, sie, .. } = m;
        if is_void {
            void = &vf[..];
        } else {
            parts.push((&vf[..], Out::new(sie)));
        }
    }
    crate::par::for_planes(grid.irange(2), |k| {
        super::interior_plane(grid, k, |i, j, k| {
            let q = coefficient(grid, cells, void, i, j, k);
            if q == 0.0 {
                return;
            }
            // 8 Q (P u0).(P u_mid) = Q sum_b h0_b (h0_b + h1_b) / 2 (the patterns' norm^2 is 8)
            let mut w = 0.0;
            for d in 0..3 {
                let h0 = modes(&super::cell_corners(grid, &v0[d], i, j, k));
                let h1 = modes(&super::cell_corners(grid, &v1[d], i, j, k));
                for b in 0..4 {
                    w += h0[b] * 0.5 * (h0[b] + h1[b]);
                }
            }
            let w = q * dt * w;
            let c = grid.c(i, j, k);
            let mass = cells.density[c] * grid.volume(i, j, k);
            if mass <= 0.0 || w == 0.0 {
                return;
            }
            for (vf, o) in &parts {
                if vf.is_empty() || vf[c] > 0.0 {
                    o.set(c, o.get(c) + w / mass);
                }
            }
        });
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::halo::{self, BoundaryKind, CELL, EVEN, NODE};
    use crate::mesh::{Axis, GHOST, GradedSegment};

    fn graded_grid() -> Grid {
        let x = Axis::uniform(0.0, 1.0, 6).unwrap();
        let y = Axis::graded(&[GradedSegment { start: 0.0, end: 1.0, size_start: 0.1, size_end: 0.3 }]).unwrap();
        let z = Axis::uniform(-0.5, 0.7, 5).unwrap();
        Grid::new([&x, &y, &z])
    }

    fn node_field(g: &Grid, f: impl Fn(usize, usize, usize, [f64; 3]) -> f64) -> Vec<f64> {
        let mut v = vec![0.0; g.node_len()];
        let d = g.ndim();
        for k in 0..d[2] {
            for j in 0..d[1] {
                for i in 0..d[0] {
                    let x = [g.nodes[0][i], g.nodes[1][j], g.nodes[2][k]];
                    v[g.n(i, j, k)] = f(i, j, k, x);
                }
            }
        }
        v
    }

    /// The row cache that `accelerate` uses gives `node_force`'s bits on every node with mass
    /// (pseudo-random velocities, densities and void fractions, some cells with Q = 0), row
    /// after row as the kernel walks a plane.
    #[test]
    fn row_cache_gives_node_force_bits() {
        let g = graded_grid();
        let hash = |n: usize, s: u64| {
            let mut h = (n as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ s;
            h ^= h >> 29;
            h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
            (h >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let vel: [Vec<f64>; 3] = std::array::from_fn(|d| (0..g.node_len()).map(|n| hash(n, d as u64)).collect());
        let density: Vec<f64> = (0..g.cell_len()).map(|c| 2000.0 + 100.0 * hash(c, 7)).collect();
        let sound_speed: Vec<f64> = (0..g.cell_len()).map(|c| 3000.0 + 100.0 * hash(c, 8)).collect();
        let void: Vec<f64> = (0..g.cell_len()).map(|c| if hash(c, 9) > 0.3 { 0.2 } else { 0.0 }).collect();
        let cells = Cells { kappa: 0.1, density: &density, sound_speed: &sound_speed, occupied: &[] };
        let mut cache = RowCache::new(&g);
        let (mut nodes, mut zero_q) = (0, 0);
        for k in g.nrange(2) {
            cache.reset();
            for j in g.nrange(1) {
                let i0 = g.nrange(0).start;
                let m = g.nrange(0).len();
                let mass: Vec<f64> = (0..m).map(|t| if t % 5 == 3 { 0.0 } else { 1.0 }).collect();
                let mut out = [[0.0; crate::kernels::accelerate::CHUNK]; 3];
                cache.add_row(&g, &cells, &void, &vel, j, k, i0, &mass, &mut out);
                for t in 0..m {
                    let want = if mass[t] > 0.0 {
                        node_force(&g, &cells, &void, &vel, i0 + t, j, k, &crate::kernels::accelerate::ALL_CELLS)
                    } else {
                        [0.0; 3]
                    };
                    for d in 0..3 {
                        assert_eq!(
                            (4.0 * want[d]).to_bits(),
                            out[d][t].to_bits(),
                            "node ({}, {j}, {k}) axis {d}",
                            i0 + t
                        );
                    }
                    nodes += 1;
                    zero_q += usize::from(coefficient(&g, &cells, &void, i0 + t, j, k) == 0.0);
                }
            }
        }
        assert!(nodes > 200 && zero_q > 20, "{nodes} nodes, {zero_q} cells without control");
    }

    /// The butterflies give the hourglass part by its definition, u minus the linear part of
    /// its trilinear fit (moments 1, xi, eta, zeta over the corners / 8), to round-off (the
    /// sums are reordered, at most a few ulps of the corner values), for corner values with
    /// mixed signs and magnitudes.
    #[test]
    fn butterflies_give_the_linear_fit_residual() {
        let sign = |a: usize, bit: usize| if (a >> bit) & 1 == 1 { 1.0 } else { -1.0 };
        for n in 0..200u64 {
            let u: [f64; 8] = std::array::from_fn(|a| {
                let h = ((n * 8 + a as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11) as f64 / (1u64 << 53) as f64;
                (h - 0.5) * 10f64.powi((n % 7) as i32 - 3)
            });
            let mut m = [0.0; 4];
            for (a, v) in u.iter().enumerate() {
                m[0] += v;
                for bit in 0..3 {
                    m[1 + bit] += sign(a, bit) * v;
                }
            }
            let scale = u.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            let got = corner_parts(&modes(&u));
            for a in 0..8 {
                let want = u[a] - 0.125 * (m[0] + sign(a, 0) * m[1] + sign(a, 1) * m[2] + sign(a, 2) * m[3]);
                assert!(
                    (0.125 * got[a] - want).abs() <= 8.0 * f64::EPSILON * scale,
                    "corner {a}: {} vs {want}",
                    0.125 * got[a]
                );
            }
        }
    }

    /// Rigid motion and uniform strain (any linear field) carry no hourglass part, on a graded
    /// grid too: the control never resists them (exact up to round-off).
    #[test]
    fn linear_fields_have_no_hourglass_part() {
        let g = graded_grid();
        let u = node_field(&g, |_, _, _, x| 0.3 + 2.0 * x[0] - 1.5 * x[1] + 0.7 * x[2]);
        for k in g.irange(2) {
            for j in g.irange(1) {
                for i in g.irange(0) {
                    for r in residual(&g, &u, i, j, k) {
                        assert!(r.abs() < 1e-13, "residual {r} at ({i}, {j}, {k})");
                    }
                }
            }
        }
    }

    /// A pure hourglass pattern (-1)^(i+j+k) is its own hourglass part, and each interior node
    /// feels -64 Q u from its 8 cells (8 cells x 8 Q): the damping rate 16 kappa c / h.
    #[test]
    fn checkerboard_is_resisted_at_the_stated_rate() {
        let ax = Axis::uniform(0.0, 1.0, 6).unwrap();
        let g = Grid::new([&ax, &ax, &ax]);
        let sign = |i: usize, j: usize, k: usize| if (i + j + k).is_multiple_of(2) { 1.0 } else { -1.0 };
        let u = node_field(&g, |i, j, k, _| sign(i, j, k));
        let zero = vec![0.0; g.node_len()];
        let (rho, c) = (2000.0, 3000.0);
        let density = vec![rho; g.cell_len()];
        let sound = vec![c; g.cell_len()];
        let cells = Cells { kappa: DEFAULT_KAPPA, density: &density, sound_speed: &sound, occupied: &[] };
        let q = coefficient(&g, &cells, &[], GHOST, GHOST, GHOST);
        let h = 1.0 / 6.0;
        assert!((q - 0.25 * DEFAULT_KAPPA * rho * c * h * h).abs() < 1e-9 * q);
        for (i, j, k) in [(GHOST + 2, GHOST + 3, GHOST + 1), (GHOST + 3, GHOST + 3, GHOST + 3)] {
            let f = node_force(
                &g,
                &cells,
                &[],
                &[u.clone(), zero.clone(), zero.clone()],
                i,
                j,
                k,
                &crate::kernels::accelerate::ALL_CELLS,
            );
            let want = -64.0 * q * sign(i, j, k);
            assert!((f[0] - want).abs() < 1e-9 * want.abs(), "force {} against {want}", f[0]);
            assert_eq!((f[1], f[2]), (0.0, 0.0));
            // rate = 64 Q / (rho h^3) = 16 kappa c / h
            let rate = 64.0 * q / (rho * h * h * h);
            assert!((rate - 16.0 * DEFAULT_KAPPA * c / h).abs() < 1e-9 * rate);
        }
    }

    /// The heat equals the work of the forces over the time-centred velocity, summed over the
    /// nodes (the energy balance the solver relies on), for an arbitrary field.
    #[test]
    fn heat_is_the_work_of_the_forces() {
        let g = graded_grid();
        let u0 = node_field(&g, |i, j, k, x| ((i * 7 + j * 3 + k * 5) % 11) as f64 * 0.1 + x[0]);
        let u1 = node_field(&g, |i, j, k, _| ((i * 5 + j * 11 + k * 2) % 7) as f64 * 0.2);
        let v0 = [u0.clone(), u1.clone(), u0.clone()];
        let v1 = [u1.clone(), u0.clone(), u0.clone()];
        let density = vec![2000.0; g.cell_len()];
        let sound = vec![3000.0; g.cell_len()];
        let dt = 1e-6;
        let cells = Cells { kappa: DEFAULT_KAPPA, density: &density, sound_speed: &sound, occupied: &[] };
        // the forces' work, cell by cell over each cell's 8 corners, with the raw velocities
        // (the heat uses the projected ones: equal because P is an orthogonal projection)
        let mut work = 0.0;
        for k in g.irange(2) {
            for j in g.irange(1) {
                for i in g.irange(0) {
                    let q = coefficient(&g, &cells, &[], i, j, k);
                    for d in 0..3 {
                        let r0 = residual(&g, &v0[d], i, j, k);
                        let s = g.nstride();
                        for (a, r) in r0.iter().enumerate() {
                            let n = g.n(i, j, k) + (a & 1) * s[0] + ((a >> 1) & 1) * s[1] + (a >> 2) * s[2];
                            work += -8.0 * q * r * 0.5 * (v0[d][n] + v1[d][n]) * dt;
                        }
                    }
                }
            }
        }
        let mut mats = vec![crate::fields::MaterialFields::default()];
        mats[0].sie = vec![0.0; g.cell_len()];
        mats[0].density = vec![2000.0; g.cell_len()];
        heat(&g, dt, &cells, &v0, &v1, &mut mats);
        let mut heat = 0.0;
        for k in g.irange(2) {
            for j in g.irange(1) {
                for i in g.irange(0) {
                    let c = g.c(i, j, k);
                    heat += mats[0].sie[c] * density[c] * g.volume(i, j, k);
                }
            }
        }
        assert!(heat > 0.0);
        assert!((heat + work).abs() < 1e-12 * heat, "heat {heat} against work {work}");
    }

    /// Momentum change the summary counts (interior-cell share of each node's mass) from the
    /// hourglass forces of a symmetric (mirrored) field: zero for the tangential components.
    #[test]
    fn forces_conserve_tangential_momentum_with_symmetry_planes() {
        let ax = Axis::uniform(0.0, 1.0, 5).unwrap();
        let g = Grid::new([&ax, &ax, &ax]);
        let bc = [[BoundaryKind::Symmetry; 2]; 3];
        let mut rho = vec![0.0; g.cell_len()];
        for (c, r) in rho.iter_mut().enumerate() {
            *r = if c % 3 == 0 { 0.0 } else { 1000.0 + (c * 37 % 101) as f64 };
        }
        halo::fill(&g, &mut rho, CELL, EVEN, &bc);
        let mut sound = vec![3000.0; g.cell_len()];
        halo::fill(&g, &mut sound, CELL, EVEN, &bc);
        let mut vel: [Vec<f64>; 3] =
            std::array::from_fn(|d| (0..g.node_len()).map(|n| ((n * (7 + d) % 13) as f64) - 6.0).collect());
        for (d, v) in vel.iter_mut().enumerate() {
            halo::fill(&g, v, NODE, halo::odd(d), &bc);
        }
        let cells = Cells { kappa: DEFAULT_KAPPA, density: &rho, sound_speed: &sound, occupied: &[] };
        let inside = |d: usize, i: usize| i >= GHOST && i < GHOST + g.cells[d];
        let mut dp = [0.0; 3];
        let mut scale = 0.0;
        for k in g.nrange(2) {
            for j in g.nrange(1) {
                for i in g.nrange(0) {
                    let f = node_force(&g, &cells, &[], &vel, i, j, k, &crate::kernels::accelerate::ALL_CELLS);
                    let (mut m_in, mut m_all) = (0.0, 0.0);
                    for q in 0..8 {
                        let (ci, cj, ck) = (i - 1 + (q & 1), j - 1 + ((q >> 1) & 1), k - 1 + (q >> 2));
                        let m = rho[g.c(ci, cj, ck)] * g.volume(ci, cj, ck);
                        m_all += m;
                        if inside(0, ci) && inside(1, cj) && inside(2, ck) {
                            m_in += m;
                        }
                    }
                    if m_all > 0.0 {
                        for d in 0..3 {
                            let on_plane = [i, j, k][d] == GHOST || [i, j, k][d] == GHOST + g.cells[d];
                            if !on_plane {
                                dp[d] += m_in / m_all * f[d];
                            }
                            scale += f[d].abs();
                        }
                    }
                }
            }
        }
        for d in 0..3 {
            assert!(dp[d].abs() < 1e-12 * scale, "component {d}: {} of {scale}", dp[d]);
        }
    }
}
