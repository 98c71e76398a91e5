//! Reinforcing bars as Lagrangian particles (seed section 3, issue 6): bar geometry, particle
//! seeding (seed Step 1, Eqs. 15-17) and the overlap volumes between a particle's influence
//! domain and the Eulerian cells (seed Step 2, Eqs. 18-21).
//!
//! The coupling into the cycle (the particles' material update, their motion, the rebar's
//! cell state and the remainder the other materials fill) is `kernels::particles`.
//!
//! Beyond the seed: the seed fills whole cells that a bar touches with particles; here a
//! particle is kept only if its centre lies inside the bar, so the bar's volume is resolved to
//! the particle spacing (Delta x / eta), not to whole cells.

use crate::error::{CelError, Result, check_finite, check_positive};
use crate::mesh::{GHOST, Grid};

/// A straight bar: a solid cylinder from `start` to `end` (m) of `diameter` (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bar {
    /// Axis start, m.
    pub start: [f64; 3],
    /// Axis end, m.
    pub end: [f64; 3],
    /// Diameter, m.
    pub diameter: f64,
    /// Material index of the bar's steel.
    pub material: usize,
    /// Bar id (for output and bookkeeping).
    pub id: usize,
}

impl Bar {
    /// Validates the geometry.
    pub fn validate(&self) -> Result<()> {
        for v in self.start.iter().chain(&self.end) {
            check_finite("bar end point", *v)?;
        }
        check_positive("diameter", self.diameter)?;
        if self.length() <= 0.0 {
            return Err(CelError::arg("end", "a bar needs distinct start and end points"));
        }
        Ok(())
    }

    /// Axis length, m.
    pub fn length(&self) -> f64 {
        (0..3).map(|d| (self.end[d] - self.start[d]).powi(2)).sum::<f64>().sqrt()
    }

    /// True if `p` lies inside the bar (within the radius of the axis segment).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let a: [f64; 3] = std::array::from_fn(|d| self.end[d] - self.start[d]);
        let r: [f64; 3] = std::array::from_fn(|d| p[d] - self.start[d]);
        let len2: f64 = a.iter().map(|x| x * x).sum();
        let t = (0..3).map(|d| r[d] * a[d]).sum::<f64>() / len2;
        if !(0.0..=1.0).contains(&t) {
            return false;
        }
        let perp2: f64 = (0..3).map(|d| (r[d] - t * a[d]).powi(2)).sum();
        perp2 <= 0.25 * self.diameter * self.diameter
    }

    /// Axis-aligned bounds, m.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let r = 0.5 * self.diameter;
        (
            std::array::from_fn(|d| self.start[d].min(self.end[d]) - r),
            std::array::from_fn(|d| self.start[d].max(self.end[d]) + r),
        )
    }
}

/// A rebar mat: two orthogonal layers of bars parallel to the face of a slab.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mat {
    /// Axis normal to the slab face (0, 1, 2).
    pub axis: usize,
    /// Coordinate of the face on that axis, m.
    pub face: f64,
    /// +1 if the slab lies on the face's positive side, -1 otherwise.
    pub inward: f64,
    /// Concrete cover from the face to the outer layer's bar surface, m.
    pub cover: f64,
    /// Centre-to-centre spacing of the bars in a layer, m.
    pub spacing: f64,
    /// Position of a layer's first bar from the low end of the extent, m.
    pub offset: f64,
    /// Bar diameter, m.
    pub diameter: f64,
    /// Extent (low corner) of the bars in the two in-plane axes, m (the normal axis ignored).
    pub lo: [f64; 3],
    /// Extent (high corner), m.
    pub hi: [f64; 3],
    /// Material index of the steel.
    pub material: usize,
    /// Id of the first bar; the others follow.
    pub first_id: usize,
}

impl Mat {
    /// The bars: the outer layer runs along axis (axis+1) % 3 with its axis at cover + d/2 from
    /// the face, the inner layer along (axis+2) % 3 at cover + 3d/2 (resting on the outer one);
    /// in each layer the bars stand at lo + offset + i * spacing up to hi.
    pub fn bars(&self) -> Result<Vec<Bar>> {
        if self.axis > 2 {
            return Err(CelError::arg("axis", format!("must be 0, 1 or 2, got {}", self.axis)));
        }
        for (n, v) in [("cover", self.cover), ("offset", self.offset)] {
            check_finite(n, v)?;
            if v < 0.0 {
                return Err(CelError::arg(n, format!("must be >= 0, got {v}")));
            }
        }
        check_positive("spacing", self.spacing)?;
        check_positive("diameter", self.diameter)?;
        check_finite("face", self.face)?;
        if self.inward != 1.0 && self.inward != -1.0 {
            return Err(CelError::arg("inward", format!("must be +1 or -1, got {}", self.inward)));
        }
        let mut out = Vec::new();
        for (layer, depth) in [(0usize, 0.5), (1, 1.5)] {
            let along = (self.axis + 1 + layer) % 3;
            let across = (self.axis + 2 - layer) % 3;
            if !(self.hi[along] > self.lo[along] && self.hi[across] >= self.lo[across]) {
                return Err(CelError::arg("hi", "the mat's extent must have hi > lo in both in-plane axes"));
            }
            let normal = self.face + self.inward * (self.cover + depth * self.diameter);
            let mut i = 0;
            loop {
                let at = self.lo[across] + self.offset + i as f64 * self.spacing;
                if at > self.hi[across] + 1e-12 * self.spacing {
                    break;
                }
                let mut start = [0.0; 3];
                start[self.axis] = normal;
                start[across] = at;
                let mut end = start;
                start[along] = self.lo[along];
                end[along] = self.hi[along];
                out.push(Bar {
                    start,
                    end,
                    diameter: self.diameter,
                    material: self.material,
                    id: self.first_id + out.len(),
                });
                i += 1;
            }
        }
        Ok(out)
    }
}

/// Lagrangian particles, structure of arrays: geometry and the rebar material's state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    /// Global index (the order of seeding): with MPI a box holds only some particles, always
    /// in id order, so every sum over particles runs in the order of a single box.
    pub id: Vec<u64>,
    /// Centres, m.
    pub position: [Vec<f64>; 3],
    /// Centres at seeding, m (for the displacement).
    pub origin: [Vec<f64>; 3],
    /// Influence-domain edges Delta L_p (seed Eq. 15), m.
    pub size: [Vec<f64>; 3],
    /// Mass rho0 V_p (seed Eq. 17), kg.
    pub mass: Vec<f64>,
    /// Bar id.
    pub bar: Vec<usize>,
    /// Material index.
    pub material: Vec<usize>,
    /// Velocity (the cells' velocity at the particle, seed Eq. 23), m/s.
    pub velocity: [Vec<f64>; 3],
    /// Density, kg/m^3 (from the particle's volume change).
    pub density: Vec<f64>,
    /// Specific internal energy, J/kg.
    pub sie: Vec<f64>,
    /// Deviatoric stress (xx, yy, zz, xy, yz, zx), Pa.
    pub stress: [Vec<f64>; 6],
    /// Equivalent plastic strain.
    pub plastic_strain: Vec<f64>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.mass.len()
    }
    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }
    /// Influence-domain volume of particle `p`, m^3.
    pub fn volume(&self, p: usize) -> f64 {
        self.size[0][p] * self.size[1][p] * self.size[2][p]
    }
    /// Current material volume m / rho of particle `p`, m^3.
    pub fn material_volume(&self, p: usize) -> f64 {
        self.mass[p] / self.density[p]
    }
    /// Centre of particle `p`.
    pub fn centre(&self, p: usize) -> [f64; 3] {
        [self.position[0][p], self.position[1][p], self.position[2][p]]
    }
    /// Influence-domain edges of particle `p`.
    pub fn edges(&self, p: usize) -> [f64; 3] {
        [self.size[0][p], self.size[1][p], self.size[2][p]]
    }
    /// Distance of particle `p` from where it was seeded, m.
    pub fn displacement(&self, p: usize) -> f64 {
        (0..3).map(|d| (self.position[d][p] - self.origin[d][p]).powi(2)).sum::<f64>().sqrt()
    }
    fn push(&mut self, id: u64, at: [f64; 3], dl: [f64; 3], density: f64, bar: &Bar) {
        self.id.push(id);
        for d in 0..3 {
            self.position[d].push(at[d]);
            self.origin[d].push(at[d]);
            self.size[d].push(dl[d]);
            self.velocity[d].push(0.0);
        }
        self.mass.push(density * dl[0] * dl[1] * dl[2]);
        self.bar.push(bar.id);
        self.material.push(bar.material);
        self.density.push(density);
        self.sie.push(0.0);
        for s in &mut self.stress {
            s.push(0.0);
        }
        self.plastic_strain.push(0.0);
    }
}

/// Names of the particle quantities (`quantity`, HDF5 `/particles/<name>`).
pub const QUANTITIES: [&str; 13] = [
    "x",
    "y",
    "z",
    "velocity_x",
    "velocity_y",
    "velocity_z",
    "density",
    "specific_internal_energy",
    "plastic_strain",
    "displacement",
    "mass",
    "bar_id",
    "id",
];

/// One particle quantity by name (see [`QUANTITIES`]), SI units.
pub fn quantity(p: &Particles, name: &str) -> Result<Vec<f64>> {
    let axis = |d: usize| p.position[d].clone();
    Ok(match name {
        "x" => axis(0),
        "y" => axis(1),
        "z" => axis(2),
        "velocity_x" => p.velocity[0].clone(),
        "velocity_y" => p.velocity[1].clone(),
        "velocity_z" => p.velocity[2].clone(),
        "density" => p.density.clone(),
        "specific_internal_energy" => p.sie.clone(),
        "plastic_strain" => p.plastic_strain.clone(),
        "displacement" => (0..p.len()).map(|n| p.displacement(n)).collect(),
        "mass" => p.mass.clone(),
        "bar_id" => p.bar.iter().map(|&b| b as f64).collect(),
        "id" => p.id.iter().map(|&b| b as f64).collect(),
        other => return Err(CelError::unknown_among("quantity", other, &QUANTITIES.join(", "))),
    })
}

/// Seeds `eta` particles per axis (seed Eq. 16: at x_lo + (delta - 1/2) Delta x / eta,
/// delta = 1..eta) in every cell a bar's bounds touch, keeping those whose centre lies inside
/// the bar; mass rho0 V_p with the bar material's reference density `rho0[material]`.
///
/// Where a bar is thinner than the particle lattice resolves (its radius below the half
/// diagonal of a particle's box: a 16 mm bar in 20 mm cells with eta 2 or 3, or in the 80 mm
/// cells of a graded mesh's far field with eta 4) it would keep no particle at some places
/// along it, or none at all: it falls apart into pieces, or vanishes. In such cells the
/// particles within the half diagonal of the axis are kept instead (every point of the axis
/// then has one within reach), and the masses of all of the bar's particles in such cells are
/// scaled so that together they carry the mass of the bar's volume there (counted on a
/// lattice 8 times finer per axis). Their density stays rho0, so they carry less material
/// volume than their boxes.
pub fn seed(grid: &Grid, bars: &[Bar], eta: usize, rho0: &[f64]) -> Result<Particles> {
    Ok(seed_where(grid, bars, eta, rho0, |_, _| true)?.0)
}

/// [`seed`] keeping only the particles `wanted(centre, influence-box size)` selects (a box of a
/// decomposed domain keeps those it updates or reaches), with the ids and masses the whole
/// seeding gives them; also returns the whole seeding's particle count. Every box walks all of
/// the bars' cells in the same order, but stores only its own particles.
pub fn seed_where(
    grid: &Grid,
    bars: &[Bar],
    eta: usize,
    rho0: &[f64],
    wanted: impl Fn([f64; 3], [f64; 3]) -> bool,
) -> Result<(Particles, usize)> {
    if eta < 2 {
        return Err(CelError::arg("eta", format!("must be at least 2 (seed Step 1), got {eta}")));
    }
    let mut out = Particles::default();
    let mut seeded = 0usize;
    for bar in bars {
        bar.validate()?;
        let density = *rho0.get(bar.material).ok_or_else(|| CelError::unknown("material id", bar.material))?;
        let (lo, hi) = bar.bounds();
        let range = |d: usize| {
            let n = &grid.nodes[d];
            let first = (GHOST..GHOST + grid.cells[d]).find(|&i| n[i + 1] > lo[d]).unwrap_or(GHOST + grid.cells[d]);
            let last = (GHOST..GHOST + grid.cells[d]).rev().find(|&i| n[i] < hi[d]).map_or(GHOST, |i| i + 1);
            first..last.max(first)
        };
        let (ri, rj, rk) = (range(0), range(1), range(2));
        let cells = || {
            let (ri, rj) = (ri.clone(), rj.clone());
            rk.clone().flat_map(move |k| {
                let ri = ri.clone();
                rj.clone().flat_map(move |j| ri.clone().map(move |i| [i, j, k]))
            })
        };
        let spacing = |idx: [usize; 3], n: usize| -> ([f64; 3], [f64; 3]) {
            let lo_c: [f64; 3] = std::array::from_fn(|d| grid.nodes[d][idx[d]]);
            let dl: [f64; 3] = std::array::from_fn(|d| (grid.nodes[d][idx[d] + 1] - lo_c[d]) / n as f64);
            (lo_c, dl)
        };
        // A cell is thin for the bar where a particle box's half diagonal exceeds its radius.
        let half_diagonal = |dl: [f64; 3]| 0.5 * dl.iter().map(|x| x * x).sum::<f64>().sqrt();
        let radius = 0.5 * bar.diameter;
        let (mut thin_particles, mut thin_boxes, mut thin_volume) = (Vec::new(), 0.0, 0.0);
        for idx in cells() {
            let (lo_c, dl) = spacing(idx, eta);
            let reach = half_diagonal(dl);
            let thin = reach > radius;
            let keep = Bar { diameter: 2.0 * reach.max(radius), ..*bar };
            for c in 0..eta {
                for b in 0..eta {
                    for a in 0..eta {
                        let m = [a, b, c];
                        let p: [f64; 3] = std::array::from_fn(|d| lo_c[d] + (m[d] as f64 + 0.5) * dl[d]);
                        if keep.contains(p) {
                            if thin {
                                thin_boxes += dl[0] * dl[1] * dl[2];
                            }
                            if wanted(p, dl) {
                                if thin {
                                    thin_particles.push(out.len());
                                }
                                out.push(seeded as u64, p, dl, density, bar);
                            }
                            seeded += 1;
                        }
                    }
                }
            }
            if thin {
                // the bar's volume in this cell, on a lattice 8 times finer than the particles'
                let fine = 8 * eta;
                let (lo_f, df) = spacing(idx, fine);
                let mut inside = 0usize;
                for c in 0..fine {
                    for b in 0..fine {
                        for a in 0..fine {
                            let m = [a, b, c];
                            let p: [f64; 3] = std::array::from_fn(|d| lo_f[d] + (m[d] as f64 + 0.5) * df[d]);
                            inside += usize::from(bar.contains(p));
                        }
                    }
                }
                thin_volume += inside as f64 * df[0] * df[1] * df[2];
            }
        }
        if thin_boxes > 0.0 {
            for &n in &thin_particles {
                out.mass[n] *= thin_volume / thin_boxes;
            }
        }
    }
    Ok((out, seeded))
}

/// Overlap of the intervals [a0, a1] and [b0, b1].
#[inline]
fn overlap_1d(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

/// Up to 3 (index, overlap) pairs of the interval [a, b] (centre `x`) with the cells `range` of
/// an axis with node coordinates `nodes` (`dual`: with the control volumes of the nodes
/// `range.start..=range.end` instead, each reaching half way to its neighbours and clipped to
/// the range's ends).
#[inline]
pub fn axis_overlaps(
    nodes: &[f64],
    range: &std::ops::Range<usize>,
    x: f64,
    a: f64,
    b: f64,
    dual: bool,
) -> ([(usize, f64); 3], usize) {
    let mut out = [(0usize, 0.0f64); 3];
    let mut n = 0;
    if range.is_empty() {
        return (out, 0);
    }
    let (first, last) = (range.start, range.end);
    // the cell of `range` holding the centre (clamped)
    let c = (nodes[first..=last].partition_point(|&v| v <= x).saturating_sub(1) + first).min(last - 1);
    let (lo_face, hi_face) = (nodes[first], nodes[last]);
    let candidates = if dual { c.saturating_sub(1)..c + 3 } else { c.saturating_sub(1)..c + 2 };
    for i in candidates {
        let (lo, hi) = if dual {
            if i < first || i > last {
                continue;
            }
            let lo = if i == first { lo_face } else { 0.5 * (nodes[i - 1] + nodes[i]) };
            let hi = if i == last { hi_face } else { 0.5 * (nodes[i] + nodes[i + 1]) };
            (lo, hi)
        } else {
            if i < first || i >= last {
                continue;
            }
            (nodes[i], nodes[i + 1])
        };
        let o = overlap_1d(a, b, lo, hi);
        if o > 0.0 && n < 3 {
            out[n] = (i, o);
            n += 1;
        }
    }
    (out, n)
}

/// Overlap volumes of the influence box (centre `p`, edges `dl`) with the cells of the padded
/// ranges `cells` (`dual`: with the node control volumes of those cells' nodes): up to 27
/// (padded cell or node index, m^3) pairs, zero overlaps left out; each is the product of the
/// three one-dimensional overlaps.
pub fn overlaps_in(
    grid: &Grid,
    cells: &[std::ops::Range<usize>; 3],
    p: [f64; 3],
    dl: [f64; 3],
    dual: bool,
) -> ([(usize, f64); 27], usize) {
    let axis: [([(usize, f64); 3], usize); 3] = std::array::from_fn(|d| {
        axis_overlaps(&grid.nodes[d], &cells[d], p[d], p[d] - 0.5 * dl[d], p[d] + 0.5 * dl[d], dual)
    });
    let mut out = [(0usize, 0.0f64); 27];
    let mut m = 0;
    for &(k, oz) in &axis[2].0[..axis[2].1] {
        for &(j, oy) in &axis[1].0[..axis[1].1] {
            for &(i, ox) in &axis[0].0[..axis[0].1] {
                out[m] = (if dual { grid.n(i, j, k) } else { grid.c(i, j, k) }, ox * oy * oz);
                m += 1;
            }
        }
    }
    (out, m)
}

/// Overlap volumes V_f of the influence box (centre `p`, edges `dl`) with the interior cells:
/// the up-to-8 cells it touches (a box no wider than half a cell) as (padded cell index, m^3).
/// Each volume is the product of the three one-dimensional overlaps, which is the seed's Eq. 18
/// (and its class 1-3 reductions, Eqs. 19-21) in closed form. Parts outside the interior are
/// dropped.
pub fn overlaps(grid: &Grid, p: [f64; 3], dl: [f64; 3]) -> ([(usize, f64); 27], usize) {
    overlaps_in(grid, &std::array::from_fn(|d| grid.irange(d)), p, dl, false)
}

/// Intensive cell quantity `q_cell` (padded cell array) at every particle: the overlap-volume
/// average u_p = sum_f V_f / V_p q_f (seed Eq. 23). Parts of an influence domain outside the
/// interior carry no weight (the average is over the part inside).
pub fn gather(grid: &Grid, p: &Particles, q_cell: &[f64], out: &mut [f64]) {
    for n in 0..p.len() {
        let (ov, m) = overlaps(grid, p.centre(n), p.edges(n));
        let (mut sum, mut vol) = (0.0, 0.0);
        for &(c, v) in &ov[..m] {
            sum += v * q_cell[c];
            vol += v;
        }
        out[n] = if vol > 0.0 { sum / vol } else { 0.0 };
    }
}

/// Extensive particle quantity `q_p` (mass, momentum, volume) shared into the cells by
/// overlap volume, Q_D = sum_n V_{n->D} / V_p Q_n (seed Eqs. 25-26), added to `out` (padded
/// cell array). The total is conserved for particles whose influence domain is inside the
/// interior; a part outside is dropped (and reported: the returned total that left).
pub fn deposit(grid: &Grid, p: &Particles, q_p: &[f64], out: &mut [f64]) -> f64 {
    let mut lost = 0.0;
    for n in 0..p.len() {
        let (ov, m) = overlaps(grid, p.centre(n), p.edges(n));
        let vp = p.volume(n);
        let mut placed = 0.0;
        for &(c, v) in &ov[..m] {
            let share = v / vp * q_p[n];
            out[c] += share;
            placed += share;
        }
        lost += q_p[n] - placed;
    }
    lost
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::Axis;

    fn grid(n: usize, h: f64) -> Grid {
        let a = Axis::uniform(0.0, n as f64 * h, n).unwrap();
        Grid::new([&a, &a, &a])
    }

    /// The seed's Eq. 18 factor on one axis: |L + alpha l dL/2 - (x_E + l dX/2)| for the own
    /// cell (alpha = -1) and the neighbour on the side of the particle (alpha = +1), or, when
    /// the box does not cross a face on this axis (classes 1-3), dL for the own cell and 0 for
    /// the neighbour.
    fn seed_factor(l_p: f64, dl: f64, x_e: f64, dx: f64, alpha: f64) -> f64 {
        let l = if l_p > x_e { 1.0 } else { -1.0 };
        let crosses = (l_p - x_e).abs() + 0.5 * dl > 0.5 * dx;
        if !crosses {
            return if alpha < 0.0 { dl } else { 0.0 };
        }
        (l_p + alpha * l * 0.5 * dl - (x_e + l * 0.5 * dx)).abs()
    }

    #[test]
    fn overlaps_match_the_seed_class_formulas_for_all_27_relationships() {
        let h = 0.1;
        let g = grid(5, h);
        let dl = [h / 4.0, h / 3.0, h / 5.0];
        let centre = 2.5 * h; // centre of interior cell 2 on every axis
        // on each axis: inside the cell, crossing the low face, crossing the high face
        let offsets = |d: usize| [0.0, -0.5 * h + 0.2 * dl[d], 0.5 * h - 0.3 * dl[d]];
        let mut classes = [0usize; 4];
        for ox in offsets(0) {
            for oy in offsets(1) {
                for oz in offsets(2) {
                    let p = [centre + ox, centre + oy, centre + oz];
                    let (got, n) = overlaps(&g, p, dl);
                    let crossing = [ox, oy, oz].iter().filter(|o| **o != 0.0).count();
                    classes[crossing] += 1;
                    assert_eq!(n, 1 << crossing, "class {} has {} cells", crossing + 1, 1 << crossing);
                    // seed Table 3 signs; Table 2 cells (neighbour on the particle's side)
                    for (alpha, beta, gamma) in [
                        (-1.0, -1.0, -1.0),
                        (1.0, -1.0, -1.0),
                        (-1.0, 1.0, -1.0),
                        (1.0, 1.0, -1.0),
                        (-1.0, -1.0, 1.0),
                        (1.0, -1.0, 1.0),
                        (-1.0, 1.0, 1.0),
                        (1.0, 1.0, 1.0),
                    ] {
                        let v = seed_factor(p[0], dl[0], centre, h, alpha)
                            * seed_factor(p[1], dl[1], centre, h, beta)
                            * seed_factor(p[2], dl[2], centre, h, gamma);
                        let side = |o: f64, s: f64| -> usize {
                            let own = GHOST + 2;
                            if s < 0.0 {
                                own
                            } else if o < 0.0 {
                                own - 1
                            } else {
                                own + 1
                            }
                        };
                        let cell = g.c(side(ox, alpha), side(oy, beta), side(oz, gamma));
                        let mine = got[..n].iter().find(|(c, _)| *c == cell).map_or(0.0, |x| x.1);
                        // round-off: coordinates of order the cell position (2.5 h) enter
                        // differences of order the particle size (h/5)
                        assert!(
                            (mine - v).abs() <= 1e-13 * dl.iter().product::<f64>(),
                            "{p:?} {alpha} {beta} {gamma}: {mine} vs {v}"
                        );
                    }
                    let total: f64 = got[..n].iter().map(|x| x.1).sum();
                    let vp: f64 = dl.iter().product();
                    assert!((total - vp).abs() < 1e-13 * vp, "partition of the influence domain");
                }
            }
        }
        // seed Table 1: 1 relationship of class 1, 6 of class 2, 12 of class 3, 8 of class 4
        assert_eq!(classes, [1, 6, 12, 8]);
    }

    #[test]
    fn seeded_bar_volume_converges_to_the_cylinder() {
        let h = 0.01;
        let g = grid(20, h);
        let bar = Bar { start: [0.023, 0.1, 0.1], end: [0.177, 0.1, 0.1], diameter: 0.016, material: 0, id: 7 };
        let exact = std::f64::consts::PI * 0.008 * 0.008 * bar.length();
        for eta in [2, 4, 8, 16] {
            let p = seed(&g, &[bar], eta, &[7850.0]).unwrap();
            let v: f64 = (0..p.len()).map(|i| p.volume(i)).sum();
            let m: f64 = p.mass.iter().sum();
            let err = v / exact - 1.0;
            // Point classification on a lattice of spacing s: only particles within half a
            // diagonal (s sqrt(3)/2) of the bar's surface can be misclassified, so
            // |dV| <= (2 pi r L + 2 pi r^2) s sqrt(3)/2.
            let s = h / eta as f64;
            let r = 0.5 * bar.diameter;
            let bound = (2.0 * std::f64::consts::PI * r * (bar.length() + r)) * s * 3f64.sqrt() / 2.0 / exact;
            println!("eta {eta:>2}: {} particles, volume error {err:+.3e} (bound {bound:.3e})", p.len());
            assert!(err.abs() <= bound, "eta {eta}: volume error {err} above {bound}");
            // sums of 1e5 terms in another order: round-off well under 1e-10
            assert!((m - 7850.0 * v).abs() < 1e-10 * m);
            assert!(p.bar.iter().all(|&b| b == 7));
        }
        assert!(seed(&g, &[bar], 1, &[7850.0]).is_err());
    }

    /// A 16 mm bar in 20 mm cells with eta 2 (particle spacing 10 mm, half diagonal 8.7 mm,
    /// above the radius: thin) and 3 (6.7 mm and 5.8 mm: resolved). With only the particles
    /// whose centre lies inside it, a thin bar kept none at some places (in the rc-slab scene,
    /// whose far-field cells are 80 mm, 4 of 24 bars vanished at eta 3 and 10 at eta 2). Now
    /// every point of the axis (but the last half diagonal at each end, where the lattice
    /// points beyond the end are not the bar's) has a particle within the half diagonal of a
    /// box, as the lattice covers space to that distance; and the bar's mass is that of its
    /// volume to the bound of a point classification on the lattice that decides it (8 times
    /// finer for a thin bar, the particles' own otherwise).
    #[test]
    fn thin_bar_keeps_particles_all_along_it_and_its_mass() {
        let h = 0.02;
        let g = grid(12, h);
        let rho = 7860.0;
        for (bar, eta) in [
            (Bar { start: [0.013, 0.1, 0.1], end: [0.227, 0.1, 0.1], diameter: 0.016, material: 0, id: 1 }, 2),
            (Bar { start: [0.013, 0.1, 0.1], end: [0.227, 0.1, 0.1], diameter: 0.016, material: 0, id: 1 }, 3),
            (Bar { start: [0.02, 0.05, 0.07], end: [0.21, 0.17, 0.13], diameter: 0.016, material: 0, id: 2 }, 2),
        ] {
            let p = seed(&g, &[bar], eta, &[rho]).unwrap();
            let s = h / eta as f64;
            let reach = 0.5 * s * 3f64.sqrt();
            let mut farthest: f64 = 0.0;
            let end = reach / bar.length();
            for q in 0..=200 {
                let t = end + (1.0 - 2.0 * end) * q as f64 / 200.0;
                let x: [f64; 3] = std::array::from_fn(|d| bar.start[d] + t * (bar.end[d] - bar.start[d]));
                let nearest = (0..p.len())
                    .map(|n| (0..3).map(|d| (p.position[d][n] - x[d]).powi(2)).sum::<f64>().sqrt())
                    .fold(f64::INFINITY, f64::min);
                farthest = farthest.max(nearest);
            }
            let r = 0.5 * bar.diameter;
            let exact = std::f64::consts::PI * r * r * bar.length();
            let m: f64 = p.mass.iter().sum();
            let err = m / (rho * exact) - 1.0;
            let lattice = if reach > r { s / 8.0 } else { s };
            let bound = 2.0 * std::f64::consts::PI * r * (bar.length() + r) * lattice * 3f64.sqrt() / 2.0 / exact;
            println!(
                "eta {eta}: {} particles, farthest axis point from a particle {:.2} mm (reach {:.2} mm), mass error {err:+.3e} (bound {bound:.2e})",
                p.len(),
                farthest * 1e3,
                reach * 1e3
            );
            assert!(farthest <= reach * (1.0 + 1e-12), "a stretch of the bar has no particle: {farthest} m");
            assert!(err.abs() <= bound, "eta {eta}: mass error {err}");
            assert!(p.density.iter().all(|&d| d == rho));
        }
    }

    #[test]
    fn deposit_conserves_and_gather_is_first_order() {
        let h = 0.01;
        let g = grid(20, h);
        let bar = Bar { start: [0.03, 0.1, 0.1], end: [0.17, 0.13, 0.08], diameter: 0.012, material: 0, id: 0 };
        let mut p = seed(&g, &[bar], 4, &[7850.0]).unwrap();
        // move the particles off the seeding lattice so that their domains straddle cells
        for n in 0..p.len() {
            for d in 0..3 {
                p.position[d][n] += (0.37 + 0.11 * d as f64) * p.size[d][n];
            }
        }
        let mut cells = vec![0.0; g.cell_len()];
        let lost = deposit(&g, &p, &p.mass, &mut cells);
        let total: f64 = p.mass.iter().sum();
        // mass is conserved to round-off (every domain is inside the interior)
        assert!(lost.abs() < 1e-13 * total && (cells.iter().sum::<f64>() / total - 1.0).abs() < 1e-13);
        // volume fraction of the rebar in the cells: deposited volume / cell volume in [0, 1]
        let vols: Vec<f64> = (0..p.len()).map(|n| p.volume(n)).collect();
        let mut vf = vec![0.0; g.cell_len()];
        deposit(&g, &p, &vols, &mut vf);
        let cell_v = h * h * h;
        assert!(vf.iter().all(|v| v / cell_v <= 1.0 + 1e-12));
        // gather of a field linear in x, y, z: the overlap-volume average of cell-centre values
        // (the seed's Eq. 23) is first order: within the field's change over one cell of the
        // value at the particle
        let f = |x: [f64; 3]| 1.0 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[2];
        let mut q = vec![0.0; g.cell_len()];
        for k in g.irange(2) {
            for j in g.irange(1) {
                for i in g.irange(0) {
                    q[g.c(i, j, k)] = f([g.centre(0, i), g.centre(1, j), g.centre(2, k)]);
                }
            }
        }
        let mut at = vec![0.0; p.len()];
        gather(&g, &p, &q, &mut at);
        let slope = (2.0f64.powi(2) + 3.0f64.powi(2) + 0.5f64.powi(2)).sqrt();
        for n in 0..p.len() {
            let x = [p.position[0][n], p.position[1][n], p.position[2][n]];
            assert!((at[n] - f(x)).abs() <= slope * h, "particle {n}: {} vs {}", at[n], f(x));
        }
        // a uniform field is gathered exactly
        let ones = vec![4.25; g.cell_len()];
        gather(&g, &p, &ones, &mut at);
        assert!(at.iter().all(|v| (v - 4.25).abs() < 1e-14));
        // ... and survives cell -> particle -> cell: the mass-weighted deposit of the gathered
        // value, divided by the deposited mass, is the value again in every cell reached
        // (two weighted averages of up to 8 and a few hundred terms: round-off only, 2e-14
        // being about 20 ulp of 4.25)
        let carried: Vec<f64> = (0..p.len()).map(|n| at[n] * p.mass[n]).collect();
        let (mut q_cells, mut m_cells) = (vec![0.0; g.cell_len()], vec![0.0; g.cell_len()]);
        deposit(&g, &p, &carried, &mut q_cells);
        deposit(&g, &p, &p.mass, &mut m_cells);
        for c in 0..g.cell_len() {
            if m_cells[c] > 0.0 {
                let err = (q_cells[c] / m_cells[c] - 4.25).abs();
                assert!(err < 2e-14, "cell {c}: {err:e}");
            }
        }
        // momentum (mass times a particle velocity field) is conserved by the transfer to 1e-12
        let mom: Vec<f64> = (0..p.len()).map(|n| p.mass[n] * (100.0 + 7.0 * n as f64 % 13.0)).collect();
        let mut pc = vec![0.0; g.cell_len()];
        let lost = deposit(&g, &p, &mom, &mut pc);
        let total: f64 = mom.iter().sum();
        assert!(lost.abs() < 1e-13 * total && (pc.iter().sum::<f64>() / total - 1.0).abs() < 1e-12);
    }
}
