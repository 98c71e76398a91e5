//! Coupling of the rigid projectile to the Eulerian target (docs/DESIGN.md, "Rigid projectile").
//!
//! * `occupancy`: the projectile's volume fraction of every cell near it, from its exact signed
//!   distance (cells farther than half their diagonal from the surface are 0 or 1; the others
//!   are sampled on `samples`^3 points). A per-cell shifted sub-lattice averages the lattice
//!   error of an axis-aligned body better, but makes the occupancy of a moving body jump from
//!   step to step, and that destabilised the exclusion: not used. Never advected, so the boundary never diffuses.
//! * `constrain` (after `accelerate`): target material may not move into the projectile. At each
//!   node within one cell (control `contact_band`) of the surface, the normal velocity relative to the body is made
//!   non-negative (frictionless; with Coulomb friction the tangential relative velocity is cut
//!   by at most mu times the normal change); nodes inside move with the body. The impulses
//!   given to the nodes are taken from the projectile, so the total momentum is conserved
//!   exactly; the kinetic energy the inelastic constraint removes goes into the internal
//!   energy of the target cells around each node.
//! * `exclude` (after the remap): the projectile's volume is void to the target. A cell whose
//!   void fraction is below the projectile's fraction has its target materials compressed
//!   (mass kept, the compression work added to their internal energy) into the rest of the
//!   cell, at most by half per step. The work is counted.
//! * `pay_exclusion` (control `exclusion_paid`, default off): the projectile pays that work by
//!   an impulse on the cell's target along the body's normal (and the opposite one on the
//!   body), so momentum stays conserved and the work is no longer energy created; what the cut
//!   cell's nodes cannot pay (they already move with the body) the nodes one cell further out
//!   pay in further passes, which also ask again what overlapping node sets fell short of;
//!   what is still unpaid is reported as the energy gap.

use crate::exact::ExactSum;
use crate::fields::MaterialFields;
use crate::kernels::halo::{Boundaries, BoundaryKind};
use crate::mesh::{GHOST, Grid};
use crate::par::{Out, for_planes};
use crate::projectile::{Projectile, add, cross, dot};

/// Padded index range of the cells of axis `d` that overlap [lo, hi] (clipped to the interior).
pub fn cell_span(grid: &Grid, d: usize, lo: f64, hi: f64) -> std::ops::Range<usize> {
    let nodes = &grid.nodes[d];
    let (first, last) = (GHOST, GHOST + grid.cells[d]);
    let a = nodes[first..=last].partition_point(|&x| x <= lo).saturating_sub(1) + first;
    let b = nodes[first..=last].partition_point(|&x| x < hi) + first;
    a.min(last)..b.min(last).max(a.min(last))
}

/// The cell block (padded ranges) around the projectile, one cell of margin.
pub fn block(grid: &Grid, p: &Projectile) -> [std::ops::Range<usize>; 3] {
    let (lo, hi) = p.bounds();
    let mut r: [std::ops::Range<usize>; 3] = [0..0, 0..0, 0..0];
    for d in 0..3 {
        let s = cell_span(grid, d, lo[d], hi[d]);
        let first = GHOST;
        let last = GHOST + grid.cells[d];
        r[d] = s.start.saturating_sub(1).max(first)..(s.end + 1).min(last);
    }
    r
}

/// The block widened into the ghost layers across internal faces (the neighbouring boxes'
/// cells, which the hourglass control reads around the box's own nodes): the occupancy is
/// computed there from the exact geometry, so it equals the neighbour's. A single box: `blk`.
pub fn occupancy_block(grid: &Grid, blk: &[std::ops::Range<usize>; 3]) -> [std::ops::Range<usize>; 3] {
    std::array::from_fn(|d| {
        let (lo, hi) = (GHOST, GHOST + grid.cells[d]);
        let dom = grid.domain_cells(d);
        let start = if blk[d].start == lo { dom.start } else { blk[d].start };
        let end = if blk[d].end == hi { dom.end } else { blk[d].end };
        if blk[d].is_empty() { blk[d].clone() } else { start..end }
    })
}

/// Writes the projectile's volume fraction into `fraction` over `now` (the block around the
/// body) after zeroing the block of the previous call, `before`.
pub fn occupancy(
    grid: &Grid,
    p: &Projectile,
    samples: usize,
    before: &[std::ops::Range<usize>; 3],
    now: &[std::ops::Range<usize>; 3],
    fraction: &mut [f64],
) {
    let o = Out::new(fraction);
    for_planes(before[2].clone(), |k| {
        for j in before[1].clone() {
            for i in before[0].clone() {
                o.set(grid.c(i, j, k), 0.0);
            }
        }
    });
    let n = samples.max(1);
    for_planes(now[2].clone(), |k| {
        for j in now[1].clone() {
            for i in now[0].clone() {
                let w = [grid.width[0][i], grid.width[1][j], grid.width[2][k]];
                let lo = [grid.nodes[0][i], grid.nodes[1][j], grid.nodes[2][k]];
                let centre = [lo[0] + 0.5 * w[0], lo[1] + 0.5 * w[1], lo[2] + 0.5 * w[2]];
                let half_diag = 0.5 * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
                let sd = p.signed_distance(centre);
                let f = if sd >= half_diag {
                    0.0
                } else if sd <= -half_diag {
                    1.0
                } else {
                    inside_samples(p, lo, w, n) as f64 / (n * n * n) as f64
                };
                o.set(grid.c(i, j, k), f);
            }
        }
    });
}

/// How many of the `n`^3 sample points of the cell at `lo` with widths `w` lie inside the body
/// (signed distance below 0). For even `n` the cell is split into its 8 octants of (n/2)^3
/// samples each; an octant whose centre lies at least its half diagonal (plus a margin far
/// above the distance's round-off) from the surface has all its samples on that side (the
/// signed distance changes by at most the distance moved), so only the octants the surface
/// cuts are sampled point by point. The count, and so the fraction, is the one every point
/// would give.
fn inside_samples(p: &Projectile, lo: [f64; 3], w: [f64; 3], n: usize) -> usize {
    let sample = |a: usize, b: usize, c: usize| {
        [
            lo[0] + (a as f64 + 0.5) / n as f64 * w[0],
            lo[1] + (b as f64 + 0.5) / n as f64 * w[1],
            lo[2] + (c as f64 + 0.5) / n as f64 * w[2],
        ]
    };
    let count = |r: [std::ops::Range<usize>; 3]| {
        let mut inside = 0usize;
        for c in r[2].clone() {
            for b in r[1].clone() {
                for a in r[0].clone() {
                    if p.signed_distance(sample(a, b, c)) < 0.0 {
                        inside += 1;
                    }
                }
            }
        }
        inside
    };
    if !n.is_multiple_of(2) || n < 4 {
        return count([0..n, 0..n, 0..n]);
    }
    let h = n / 2;
    let half = [0.25 * w[0], 0.25 * w[1], 0.25 * w[2]];
    let half_diag = (half[0] * half[0] + half[1] * half[1] + half[2] * half[2]).sqrt();
    let margin = 1e-9 * (w[0] + w[1] + w[2]);
    let mut inside = 0usize;
    for oc in 0..8 {
        let o = [oc & 1, (oc >> 1) & 1, oc >> 2];
        let centre: [f64; 3] = std::array::from_fn(|d| lo[d] + (2 * o[d] + 1) as f64 * half[d]);
        let sd = p.signed_distance(centre);
        if sd >= half_diag + margin {
            continue;
        }
        if sd <= -(half_diag + margin) {
            inside += h * h * h;
            continue;
        }
        inside += count(std::array::from_fn(|d| o[d] * h..(o[d] + 1) * h));
    }
    inside
}

/// Default width of the band of nodes outside the surface that the contact constraint acts
/// on, in units of the largest adjacent cell width (control `contact_band`). One cell: every
/// node of a cell the surface cuts is constrained, so the face velocities of the remap move
/// the target out of the body's way at the body's normal speed and nothing is left to
/// squeeze. It also drives nodes whose control volume (the dual cell, half a cell each way)
/// lies wholly outside the body, so the body pushes like one up to a cell fatter, an extra
/// resistance that vanishes only as the cells shrink. Half a cell (`contact_band = 0.5`, the
/// nodes whose control volume reaches the body) leaves part of the swept target in the cut
/// cells for `exclude`, whose work is then energy created unless the body pays it
/// (`exclusion_paid = 1`, `pay_exclusion`): the alternative measured in docs/VALIDATION.md
/// ("Contact band"), not yet the default.
pub const DEFAULT_CONTACT_BAND: f64 = 1.0;

/// Result of one `constrain` call (symmetry images included).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Exchange {
    /// Impulse on the projectile, N s.
    pub impulse: [f64; 3],
    /// Angular impulse on the projectile about its centre of mass, N m s.
    pub angular: [f64; 3],
    /// Kinetic energy the constraint moved into the target's internal energy, J (domain share).
    pub dissipated: f64,
    /// Nodes constrained.
    pub nodes: usize,
}

/// Exact sums of a box's share of the exchange (its own nodes only), in the order impulse x,
/// y, z, angular impulse x, y, z, dissipated energy; the driver adds the ranks' sums.
pub type ExchangeSums = [ExactSum; 7];

impl Exchange {
    /// The exchange from the (rank-summed) sums and node count.
    pub fn from_sums(s: &ExchangeSums, nodes: usize) -> Exchange {
        Exchange {
            impulse: [s[0].value(), s[1].value(), s[2].value()],
            angular: [s[3].value(), s[4].value(), s[5].value()],
            dissipated: s[6].value(),
            nodes,
        }
    }
}

/// Which low faces are symmetry planes that contain the projectile's axis (mirror images).
pub fn mirrors(grid: &Grid, bc: &Boundaries, p: &Projectile) -> [bool; 3] {
    let mut m = [false; 3];
    for d in 0..3 {
        if bc[d][0] == BoundaryKind::Symmetry {
            let x0 = grid.nodes[d][GHOST];
            let (lo, _) = p.bounds();
            m[d] = lo[d] < x0 + 1e-12 * (1.0 + x0.abs());
        }
    }
    m
}

/// Applies the contact constraint to the end-of-Lagrange node velocities `vel1` around the
/// projectile; returns this box's share of the exchange (impulses to apply to the projectile,
/// already summed over the mirror images of the symmetry planes in `mirror`; nodes on a face
/// shared with a neighbouring box are constrained by both, counted by the owner) and the
/// number of constrained nodes it owns.
pub fn constrain(
    grid: &Grid,
    p: &Projectile,
    blk: &[std::ops::Range<usize>; 3],
    mirror: [bool; 3],
    band_cells: f64,
    rho_ref: f64,
    density: &[f64],
    vel0: &[Vec<f64>; 3],
    vel1: &mut [Vec<f64>; 3],
    mats: &mut [MaterialFields],
) -> (ExchangeSums, usize) {
    let mut ex: ExchangeSums = std::array::from_fn(|_| ExactSum::new());
    let mut nodes = 0;
    // the mirror plane is the domain's low face: in this box only if the box starts there
    let on_plane = |d: usize, i: usize| mirror[d] && grid.offset[d] == 0 && i == GHOST;
    let owned = [grid.owned_nodes(0), grid.owned_nodes(1), grid.owned_nodes(2)];
    // nodes of the block (node index i spans cells i-1 and i)
    for k in blk[2].start..=blk[2].end {
        for j in blk[1].start..=blk[1].end {
            for i in blk[0].start..=blk[0].end {
                let x = [grid.nodes[0][i], grid.nodes[1][j], grid.nodes[2][k]];
                let wmax = grid.width[0][i - 1]
                    .max(grid.width[0][i])
                    .max(grid.width[1][j - 1])
                    .max(grid.width[1][j])
                    .max(grid.width[2][k - 1])
                    .max(grid.width[2][k]);
                let band = band_cells * wmax;
                let sd = p.signed_distance(x);
                if sd >= band {
                    continue;
                }
                let n = grid.n(i, j, k);
                let mine = owned[0].contains(&i) && owned[1].contains(&j) && owned[2].contains(&k);
                let plane = [on_plane(0, i), on_plane(1, j), on_plane(2, k)];
                let mass = super::node_mass(grid, density, i, j, k);
                let vp = p.point_velocity(x);
                let u = [vel1[0][n], vel1[1][n], vel1[2][n]];
                // the step's acceleration of the node: the forces' work in the PdV and strength
                // kernels is taken over the time-centred velocity, so a kick du after
                // `accelerate` changes that work by 1/2 m (u - u0).du, which the heat deposited
                // below makes up for (the step's energy then balances exactly)
                let accel = [u[0] - vel0[0][n], u[1] - vel0[1][n], u[2] - vel0[2][n]];
                // a node carrying only dust (mean density below 1e-3 of the target's) moves with
                // the body, whatever its forces: its velocity is force over nothing
                let dual = 0.125
                    * (0..8)
                        .map(|q| grid.volume(i - 1 + (q & 1), j - 1 + ((q >> 1) & 1), k - 1 + (q >> 2)))
                        .sum::<f64>();
                let dust = mass < 1e-3 * rho_ref * dual;
                if mass <= 0.0 || (dust && sd < 0.0) {
                    if mass > 0.0 {
                        // the dust's momentum change still goes to the body, its kinetic
                        // energy relative to the body into the cells
                        let du = [vp[0] - u[0], vp[1] - u[1], vp[2] - u[2]];
                        let lost = 0.5 * mass * dot(du, du) + 0.5 * mass * dot(accel, du);
                        if mine {
                            let share = exchange(&mut ex, p, x, mass, du, mirror, plane);
                            ex[6].add(share * lost);
                        }
                        deposit(grid, mats, i, j, k, lost / mass);
                    }
                    for d in 0..3 {
                        vel1[d][n] = vp[d];
                    }
                    continue;
                }
                let w = [u[0] - vp[0], u[1] - vp[1], u[2] - vp[2]];
                let du = if sd <= -0.5 * wmax {
                    [-w[0], -w[1], -w[2]]
                } else {
                    let nrm = p.normal(x, 1e-3 * wmax);
                    let wn = dot(w, nrm);
                    if wn >= 0.0 {
                        continue;
                    }
                    let mut du = [-wn * nrm[0], -wn * nrm[1], -wn * nrm[2]];
                    if p.friction > 0.0 {
                        let wt = add(w, nrm, -wn);
                        let wt_n = dot(wt, wt).sqrt();
                        if wt_n > 0.0 {
                            let s = (p.friction * (-wn) / wt_n).min(1.0);
                            du = add(du, wt, -s);
                        }
                    }
                    du
                };
                // mirror-plane nodes keep a zero normal velocity
                let mut du = du;
                for d in 0..3 {
                    if on_plane(d, [i, j, k][d]) {
                        du[d] = 0.0;
                    }
                }
                let u1 = add(u, du, 1.0);
                for d in 0..3 {
                    vel1[d][n] = u1[d];
                }
                // kinetic energy removed (node frame of the body): 1/2 m |du|^2 + m du . w, and
                // the time-centring term
                let lost = -(0.5 * mass * dot(du, du) + mass * dot(du, w)) + 0.5 * mass * dot(accel, du);
                if mine {
                    let share = exchange(&mut ex, p, x, mass, du, mirror, plane);
                    nodes += 1;
                    ex[6].add(share * lost);
                }
                deposit(grid, mats, i, j, k, lost / mass);
            }
        }
    }
    (ex, nodes)
}

/// Adds the impulse `mass du` given to a node at `x` (and its mirror images) to the body's
/// exchange with the opposite sign; returns the node's share of its physical node (1/2 per
/// mirror plane it lies on, `on_plane`), for the energy bookkeeping.
fn exchange(
    ex: &mut ExchangeSums,
    p: &Projectile,
    x: [f64; 3],
    mass: f64,
    du: [f64; 3],
    mirror: [bool; 3],
    on_plane: [bool; 3],
) -> f64 {
    let jn = [mass * du[0], mass * du[1], mass * du[2]];
    let r = [x[0] - p.state.centre[0], x[1] - p.state.centre[1], x[2] - p.state.centre[2]];
    let mut imp = jn;
    let mut ang = cross(r, jn);
    let mut share = 1.0;
    for d in 0..3 {
        if !mirror[d] {
            continue;
        }
        if on_plane[d] {
            // on the plane: its own image; no normal impulse, only rotation about the normal
            share *= 0.5;
        } else {
            imp = [2.0 * imp[0], 2.0 * imp[1], 2.0 * imp[2]];
            ang = [2.0 * ang[0], 2.0 * ang[1], 2.0 * ang[2]];
        }
        imp[d] = 0.0;
        for (e, a) in ang.iter_mut().enumerate() {
            if e != d {
                *a = 0.0;
            }
        }
    }
    for d in 0..3 {
        ex[d].add(-imp[d]);
        ex[3 + d].add(-ang[d]);
    }
    share
}

/// Adds the specific energy `de_node` of a node (J per kg of node mass) to the interior cells
/// around it, each cell receiving its 1/8 share by mass.
fn deposit(grid: &Grid, mats: &mut [MaterialFields], i: usize, j: usize, k: usize, de_node: f64) {
    let inside = |d: usize, c: usize| c >= GHOST && c < GHOST + grid.cells[d];
    for dk in 0..2 {
        for dj in 0..2 {
            for di in 0..2 {
                let (ci, cj, ck) = (i - 1 + di, j - 1 + dj, k - 1 + dk);
                if !(inside(0, ci) && inside(1, cj) && inside(2, ck)) {
                    continue;
                }
                let c = grid.c(ci, cj, ck);
                // node mass share of this cell is m_cell / 8; the energy m_cell/8 de_node is
                // spread over the cell's mass: de = de_node / 8
                for mf in mats.iter_mut().filter(|m| !m.is_void()) {
                    if mf.vf_at(c) > 0.0 {
                        mf.sie[c] += 0.125 * de_node;
                    }
                }
            }
        }
    }
}

/// Keeps the target out of the projectile: in every cell of the block whose void fraction is
/// below the projectile's fraction, the target materials are compressed into the rest of the
/// cell (at most to half their volume per call). Returns this box's exact sums of the volume of
/// target displaced, the volume of target left inside the projectile's volume (m^3) and the
/// compression work (J).
pub fn exclude(
    grid: &Grid,
    blk: &[std::ops::Range<usize>; 3],
    fraction: &[f64],
    void: usize,
    models: &[crate::materials::Model],
    mats: &mut [MaterialFields],
    cell_work: Option<&mut [f64]>,
) -> [ExactSum; 3] {
    let cw = cell_work.map(Out::new);
    let mut vfs = Vec::new();
    let mut dens = Vec::new();
    let mut sies = Vec::new();
    let mut hists = Vec::new();
    let mut carried = Vec::new();
    for mf in mats.iter_mut() {
        carried.push(mf.carried);
        let MaterialFields { vf, density, sie, extra, .. } = mf;
        vfs.push(Out::new(vf));
        dens.push(Out::opt(density));
        sies.push(Out::opt(sie));
        hists.push(crate::fields::history_slices(extra));
    }
    crate::par::plane_exact_sums::<3, _>(blk[2].clone(), |k, acc| {
        for j in blk[1].clone() {
            for i in blk[0].clone() {
                let c = grid.c(i, j, k);
                if let Some(cw) = &cw {
                    cw.set(c, 0.0);
                }
                let phi = fraction[c];
                if phi <= 0.0 {
                    continue;
                }
                let fv = vfs[void].get(c);
                if fv >= phi {
                    continue;
                }
                // particle-carried rebar is not squeezed here (its place is its particles'):
                // it counts as target that stays
                let fixed: f64 = (0..carried.len()).filter(|&m| carried[m]).map(|m| vfs[m].get(c)).sum();
                let target = 1.0 - fv - fixed;
                let want = 1.0 - phi - fixed;
                if want <= 0.0 || target <= 0.0 {
                    acc[1].add((target + fixed - (1.0 - phi)).max(0.0) * grid.volume(i, j, k));
                    continue;
                }
                // at most halve the target's volume per step, and compress no solid beyond
                // 1.2 times its reference density: target trapped inside the body is left
                // there (reported as embedded) rather than squeezed to unbounded pressure
                let mut scale = (want / target).max(0.5);
                for (m, d) in dens.iter().enumerate() {
                    if let (Some(d), Some(r0)) = (d, models[m].reference_density())
                        && vfs[m].get(c) > 0.0
                        && !carried[m]
                    {
                        scale = scale.max((d.get(c) / (1.2 * r0)).min(1.0));
                    }
                }
                if scale >= 1.0 {
                    continue;
                }
                let v = grid.volume(i, j, k);
                let mut wc = 0.0;
                for (m, d) in dens.iter().enumerate() {
                    if let Some(d) = d {
                        let f = vfs[m].get(c);
                        if f > 0.0 && !carried[m] {
                            // the compression work (trapezoidal p dV) goes into the material's
                            // internal energy, so what it later gives back was paid for
                            let e_o = sies[m].as_ref().unwrap();
                            let (rho, e) = (d.get(c), e_o.get(c));
                            let hist = hists[m].map_or((0.0, 0.0), |(a, b)| (a[c], b[c]));
                            let p0 = crate::materials::eos(&models[m], rho, e, hist).0;
                            let p1 = crate::materials::eos(&models[m], rho / scale, e, hist).0;
                            let dv = f * v * (1.0 - scale);
                            let mass = rho * f * v;
                            let w = 0.5 * (p0 + p1) * dv;
                            e_o.set(c, e + w / mass);
                            acc[2].add(w);
                            wc += w;
                            vfs[m].set(c, f * scale);
                            d.set(c, rho / scale);
                        }
                    }
                }
                if let Some(cw) = &cw {
                    cw.set(c, wc);
                }
                let new_target = target * scale;
                vfs[void].set(c, 1.0 - new_target - fixed);
                acc[0].add((target - new_target) * v);
                acc[1].add((new_target - want).max(0.0) * v);
            }
        }
    })
}

/// At initialisation: the projectile's volume becomes void, removing whatever target material
/// the regions painted there (densities kept, so the mass removed is the overlap's).
pub fn carve(
    grid: &Grid,
    blk: &[std::ops::Range<usize>; 3],
    fraction: &[f64],
    void: usize,
    mats: &mut [MaterialFields],
) {
    for k in blk[2].clone() {
        for j in blk[1].clone() {
            for i in blk[0].clone() {
                let c = grid.c(i, j, k);
                let phi = fraction[c];
                let fv = mats[void].vf[c];
                if phi <= fv {
                    continue;
                }
                let scale = if fv < 1.0 { (1.0 - phi) / (1.0 - fv) } else { 0.0 };
                for (m, mf) in mats.iter_mut().enumerate() {
                    if m != void {
                        mf.vf[c] *= scale;
                    }
                }
                mats[void].vf[c] = phi;
            }
        }
    }
}

/// Distances along the ray `origin + s dir` (s >= 0) to where the non-void fraction first
/// exceeds 1/2 (the target face) and then falls below 1/2 again (the rear face), sampled every
/// quarter of the smallest cell of the domain `global`; infinite where not found. Each box
/// samples the points in its own cells (`grid`); the ranks combine the samples (`comm`).
pub fn faces_along(
    grid: &Grid,
    global: &Grid,
    mats: &[MaterialFields],
    void: usize,
    origin: [f64; 3],
    dir: [f64; 3],
    comm: &crate::comm::Comm,
) -> (f64, f64) {
    let hmin = (0..3)
        .map(|d| global.width[d][GHOST..GHOST + global.cells[d]].iter().cloned().fold(f64::INFINITY, f64::min))
        .fold(f64::INFINITY, f64::min);
    let lo: Vec<f64> = (0..3).map(|d| global.nodes[d][GHOST]).collect();
    let hi: Vec<f64> = (0..3).map(|d| global.nodes[d][GHOST + global.cells[d]]).collect();
    let step = 0.25 * hmin;
    // solid fraction at each sample this box holds, -1 where another box holds it
    let mut solid = Vec::new();
    let mut s = 0.0;
    loop {
        let x = add(origin, dir, s);
        if (0..3).any(|d| x[d] < lo[d] - 1e-12 || x[d] > hi[d] + 1e-12) {
            break;
        }
        let local: Vec<Option<usize>> = (0..3)
            .map(|d| {
                let gi = cell_span(global, d, x[d], x[d]).start.min(GHOST + global.cells[d] - 1) - GHOST;
                let li = gi.checked_sub(grid.offset[d])?;
                (li < grid.cells[d]).then_some(li + GHOST)
            })
            .collect();
        solid.push(match local[..] {
            [Some(i), Some(j), Some(k)] => 1.0 - mats[void].vf_at(grid.c(i, j, k)),
            _ => -1.0,
        });
        s += step;
    }
    comm.max_each(&mut solid);
    let (mut face, mut rear) = (f64::INFINITY, f64::INFINITY);
    for (n, &v) in solid.iter().enumerate() {
        let s = n as f64 * step;
        if face.is_infinite() {
            if v > 0.5 {
                face = s;
            }
        } else if v < 0.5 {
            rear = s;
            break;
        }
    }
    (face, rear)
}

/// The target's mass in cell `c` of volume `v` (all materials), kg.
fn cell_mass(mats: &[MaterialFields], c: usize, v: f64) -> f64 {
    mats.iter().filter(|m| !m.is_void()).map(|m| m.vf_at(c) * m.density[c]).sum::<f64>() * v
}

/// Adds `share` of what each cell of the block was solved to pay (`solved`, from
/// `pay_exclusion`) to the work still asked of it (`cell_work`): the next pass asks again what
/// overlapping node sets fell short of, in proportion to each cell's part.
pub fn ask_again(grid: &Grid, blk: &[std::ops::Range<usize>; 3], share: f64, solved: &[f64], cell_work: &mut [f64]) {
    for k in blk[2].clone() {
        for j in blk[1].clone() {
            for i in blk[0].clone() {
                let c = grid.c(i, j, k);
                cell_work[c] += share * solved[c];
            }
        }
    }
}

/// Makes the projectile pay the compression work `exclude` did in each cell (`cell_work`, J):
/// an impulse j n on the target around the cell, along the body's outward normal n at the cell
/// centre, with the opposite impulse on the body (so momentum is conserved), and j chosen so
/// that the body's loss of kinetic energy equals the work plus the target's kinetic energy
/// gain: j w - j^2 / (2 M) = W, w the body's normal approach speed relative to the nodes that
/// take the impulse (their mass-weighted mean velocity), M the mass of those nodes. The
/// impulse reaches them in proportion to their mass (each gets the velocity change j n / M).
///
/// `reach` says which nodes: 0, the cell's own 8; r > 0, the (2 + 2 r)^3 nodes of the
/// (1 + 2 r)^3 cells around it. Where the body does not approach the nodes (w <= 0) nothing is
/// paid; where w^2 < 2 W / M only M w is (their relative approach is then used up, as it is for
/// the cell's own nodes when they already move with the body). Afterwards `cell_work` holds
/// what is left of each cell's work and `solved` (a cell array) what its impulse was solved to
/// pay (in the block's cells): where node sets overlap, the impulses add on the shared nodes
/// and pay less than that, and the driver asks for the shortfall again in proportion to
/// `solved` (`Solver::move_projectile`). `rate` (3 cell arrays) is a work array for the
/// velocity change per cell; `fill` fills its ghosts across internal faces between the two
/// loops. The ghost nodes are read (reach > 0), so their velocities must be current. Returns the body's exchange sums (own cells), the
/// target's exact kinetic energy gain (own nodes, J) and the sum of the work the impulses were
/// solved to pay (own cells, J).
pub fn pay_exclusion(
    grid: &Grid,
    p: &Projectile,
    blk: &[std::ops::Range<usize>; 3],
    mirror: [bool; 3],
    reach: usize,
    cell_work: &mut [f64],
    solved: &mut [f64],
    mats: &[MaterialFields],
    vel: &mut [Vec<f64>; 3],
    rate: &mut [Vec<f64>; 3],
    fill: impl FnOnce(&mut [Vec<f64>; 3]),
) -> (ExchangeSums, ExactSum, ExactSum) {
    let r = reach;
    let mut ex: ExchangeSums = std::array::from_fn(|_| ExactSum::new());
    let mut solved_sum = ExactSum::new();
    let pad = [grid.cells[0] + 2 * GHOST, grid.cells[1] + 2 * GHOST, grid.cells[2] + 2 * GHOST];
    let wide = |d: usize| blk[d].start.saturating_sub(2)..(blk[d].end + 2).min(pad[d]);
    // all of it: the halo fill copies neighbours' cells, which may lie outside their blocks
    for rt in rate.iter_mut() {
        rt.fill(0.0);
    }
    // the mirror plane is the domain's low face: in this box only if the box starts there
    let mirrored = |d: usize| mirror[d] && grid.offset[d] == 0;
    let on_plane = |d: usize, i: usize| mirrored(d) && i == GHOST;
    // the mass of node (i, j, k): an eighth of its 8 cells' (across a mirror plane the cells
    // are the images of the interior ones)
    let node_mass = |i: usize, j: usize, k: usize| {
        let mut m = 0.0;
        for q in 0..8 {
            let mut ci = [i - 1 + (q & 1), j - 1 + ((q >> 1) & 1), k - 1 + (q >> 2)];
            for d in 0..3 {
                if mirrored(d) && ci[d] < GHOST {
                    ci[d] = 2 * GHOST - 1 - ci[d];
                }
            }
            let c = grid.c(ci[0], ci[1], ci[2]);
            m += cell_mass(mats, c, grid.volume(ci[0], ci[1], ci[2]));
        }
        0.125 * m
    };
    for k in blk[2].clone() {
        for j in blk[1].clone() {
            for i in blk[0].clone() {
                let c = grid.c(i, j, k);
                let work = cell_work[c];
                solved[c] = 0.0;
                if work <= 0.0 {
                    continue;
                }
                let mut settle = |left: f64| {
                    solved_sum.add(work - left);
                    cell_work[c] = left;
                    solved[c] = work - left;
                };
                let w = [grid.width[0][i], grid.width[1][j], grid.width[2][k]];
                let x = [grid.nodes[0][i] + 0.5 * w[0], grid.nodes[1][j] + 0.5 * w[1], grid.nodes[2][k] + 0.5 * w[2]];
                let nrm = p.normal(x, 1e-3 * w[0].max(w[1]).max(w[2]));
                let vb = p.point_velocity(x);
                let (mut big_m, mut u) = (0.0, [0.0; 3]);
                for e in k - r..=k + 1 + r {
                    for b in j - r..=j + 1 + r {
                        for a in i - r..=i + 1 + r {
                            let m = node_mass(a, b, e);
                            let n = grid.n(a, b, e);
                            big_m += m;
                            for d in 0..3 {
                                u[d] += m * vel[d][n];
                            }
                        }
                    }
                }
                if big_m <= 0.0 {
                    settle(work);
                    continue;
                }
                let wn = dot([vb[0] - u[0] / big_m, vb[1] - u[1] / big_m, vb[2] - u[2] / big_m], nrm);
                if wn <= 0.0 {
                    settle(work);
                    continue;
                }
                let disc = wn * wn - 2.0 * work / big_m;
                let (jn, left) = if disc > 0.0 {
                    (2.0 * work / (wn + disc.sqrt()), 0.0)
                } else {
                    (big_m * wn, work - 0.5 * big_m * wn * wn)
                };
                settle(left);
                let imp = [jn * nrm[0], jn * nrm[1], jn * nrm[2]];
                exchange(&mut ex, p, x, 1.0, imp, mirror, [false; 3]);
                for d in 0..3 {
                    rate[d][c] = imp[d] / big_m;
                }
            }
        }
    }
    fill(rate);
    // the mirror planes: the ghost cells hold the images (normal component reversed)
    for d in 0..3 {
        if !mirrored(d) {
            continue;
        }
        for layer in 0..=r.min(GHOST - 1) {
            let plane = |e: usize| if e == d { GHOST - 1 - layer..GHOST - layer } else { wide(e) };
            for k in plane(2) {
                for j in plane(1) {
                    for i in plane(0) {
                        let mut src = [i, j, k];
                        src[d] = GHOST + layer;
                        let (c, s) = (grid.c(i, j, k), grid.c(src[0], src[1], src[2]));
                        for e in 0..3 {
                            rate[e][c] = if e == d { -rate[e][s] } else { rate[e][s] };
                        }
                    }
                }
            }
        }
    }
    let mut gain = ExactSum::new();
    let owned = [grid.owned_nodes(0), grid.owned_nodes(1), grid.owned_nodes(2)];
    // the nodes the block's cells reach (interior and box-face nodes; ghosts are refreshed after)
    let nodes = |d: usize| blk[d].start.saturating_sub(r).max(GHOST)..=(blk[d].end + r).min(GHOST + grid.cells[d]);
    for k in nodes(2) {
        for j in nodes(1) {
            for i in nodes(0) {
                let mut du = [0.0; 3];
                for e in k - 1 - r..=k + r {
                    for b in j - 1 - r..=j + r {
                        for a in i - 1 - r..=i + r {
                            let c = grid.c(a, b, e);
                            for d in 0..3 {
                                du[d] += rate[d][c];
                            }
                        }
                    }
                }
                if du == [0.0; 3] {
                    continue;
                }
                let n = grid.n(i, j, k);
                let u = [vel[0][n], vel[1][n], vel[2][n]];
                for d in 0..3 {
                    vel[d][n] = u[d] + du[d];
                }
                if owned[0].contains(&i) && owned[1].contains(&j) && owned[2].contains(&k) {
                    let mut share = 1.0;
                    for d in 0..3 {
                        if on_plane(d, [i, j, k][d]) {
                            share *= 0.5;
                        }
                    }
                    let m = node_mass(i, j, k);
                    let u1 = add(u, du, 1.0);
                    gain.add(share * 0.5 * m * (dot(u1, u1) - dot(u, u)));
                }
            }
        }
    }
    (ex, gain, solved_sum)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::projectile::{Geometry, Nose};

    /// The octant shortcut of `inside_samples` counts exactly what sampling every point counts,
    /// for cells of several sizes scattered through the surface of a tilted, offset ogive (the
    /// Forrestal body): every cell whose centre lies within a cell diagonal of the surface.
    #[test]
    fn octant_shortcut_counts_every_sample_alike() {
        let geometry = Geometry { diameter: 0.0762, length: 0.53, nose: Nose::Ogive { crh: 3.0 }, mass: 13.0 };
        let axis = {
            let a = [0.1, -0.2, -1.0];
            let n: f64 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
            [a[0] / n.sqrt(), a[1] / n.sqrt(), a[2] / n.sqrt()]
        };
        let p = Projectile::new(geometry, [0.013, -0.007, 0.021], axis, [0.0; 3], [0.0; 3], None, 0.0).unwrap();
        let (mut cut, mut cells) = (0, 0);
        for &h in &[0.016, 0.0073, 0.003] {
            let w = [h, 0.9 * h, 1.1 * h];
            let (lo, hi) = p.bounds();
            let n_ax: [usize; 3] = std::array::from_fn(|d| ((hi[d] - lo[d] + 2.0 * h) / w[d]).ceil() as usize);
            for k in 0..n_ax[2] {
                for j in 0..n_ax[1] {
                    for i in 0..n_ax[0] {
                        let c0 =
                            [lo[0] - h + i as f64 * w[0], lo[1] - h + j as f64 * w[1], lo[2] - h + k as f64 * w[2]];
                        let centre = [c0[0] + 0.5 * w[0], c0[1] + 0.5 * w[1], c0[2] + 0.5 * w[2]];
                        if p.signed_distance(centre).abs() > 1.2 * h {
                            continue;
                        }
                        cells += 1;
                        for n in [4, 6, 8] {
                            let mut all = 0;
                            for c in 0..n {
                                for b in 0..n {
                                    for a in 0..n {
                                        let x = [
                                            c0[0] + (a as f64 + 0.5) / n as f64 * w[0],
                                            c0[1] + (b as f64 + 0.5) / n as f64 * w[1],
                                            c0[2] + (c as f64 + 0.5) / n as f64 * w[2],
                                        ];
                                        all += usize::from(p.signed_distance(x) < 0.0);
                                    }
                                }
                            }
                            cut += usize::from(all > 0 && all < n * n * n);
                            assert_eq!(inside_samples(&p, c0, w, n), all, "cell {c0:?} widths {w:?}, {n} samples");
                        }
                    }
                }
            }
        }
        // the surface really passes through many of the cells checked
        assert!(cells > 1000 && cut > 1000, "{cells} cells, {cut} cut");
    }
}
