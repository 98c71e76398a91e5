//! Momentum remap (Eulerian phase, one direction) on the staggered grid, after CloverLeaf's
//! advec_mom: node mass fluxes are averages of the cell mass fluxes around the node, velocity
//! is reconstructed with the same van Leer limiter, and momentum is conserved exactly.
//!
//! Kinetic energy fix (DeBar 1974): remapping momentum loses kinetic energy (the discrete
//! dissipation of the limited scheme). Each node's loss, kinetic energy carried in minus out
//! minus the change of its own kinetic energy, is returned to the internal energy of the 8
//! cells around it in proportion to their mass, so total energy is conserved to round-off.

use super::advec_cell::van_leer;
use crate::fields::MaterialFields;
use crate::kernels::halo::{Boundaries, BoundaryKind};
use crate::mesh::{GHOST, Grid};
use crate::par::{Out, for_planes};

/// Node range along axis `ax`: interior nodes, widened by `lo`/`hi` along `dir`.
fn range(grid: &Grid, ax: usize, dir: usize, lo: usize, hi: usize) -> std::ops::Range<usize> {
    let r = grid.nrange(ax);
    if ax == dir { r.start - lo..r.end + hi } else { r }
}

/// Node fluxes and node masses before and after the sweep.
pub fn node_mass(
    grid: &Grid,
    dir: usize,
    mass_flux: &[f64],
    cell_mass: &[f64],
    node_flux: &mut [f64],
    pre: &mut [f64],
    post: &mut [f64],
) {
    let ns = grid.nstride();
    let (t0, t1) = match dir {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let ns_dir = ns[dir];
    {
        let nf = Out::new(node_flux);
        let mp = Out::new(post);
        let ir = range(grid, 0, dir, 2, 1);
        for_planes(range(grid, 2, dir, 2, 1), |k| {
            for j in range(grid, 1, dir, 2, 1) {
                let n0 = grid.n(ir.start, j, k);
                let len = ir.len();
                // the node's flux: the mass fluxes through both dir-faces of the 4 cells around
                // its node line, the cells at node offsets -a t0 - b t1, in (b, a) order
                let faces: [[&[f64]; 2]; 4] = std::array::from_fn(|p| {
                    let f = n0 - (p & 1) * ns[t0] - (p >> 1) * ns[t1];
                    [&mass_flux[f..f + len], &mass_flux[f + ns_dir..f + ns_dir + len]]
                });
                // SAFETY: row (j, k) of plane k belongs to this task alone (`par`).
                let out = unsafe { nf.slice(n0, len) };
                for (t, o) in out.iter_mut().enumerate() {
                    let mut s = 0.0;
                    for [lo, hi] in &faces {
                        s += lo[t] + hi[t];
                    }
                    *o = 0.125 * s;
                }
                // the post-sweep mass (an eighth of the 8 cells'), from index GHOST - 1 along dir
                let (i_lo, rows_ok) =
                    if dir == 0 { (GHOST - 1, true) } else { (ir.start, [j, k][dir - 1] >= GHOST - 1) };
                if !rows_ok {
                    continue;
                }
                let len = ir.end - i_lo;
                let cells: [[&[f64]; 2]; 2] = std::array::from_fn(|dk| {
                    std::array::from_fn(|dj| {
                        let c = grid.c(i_lo - 1, j - 1 + dj, k - 1 + dk);
                        &cell_mass[c..c + len + 1]
                    })
                });
                // SAFETY: as above.
                let out = unsafe { mp.slice(grid.n(i_lo, j, k), len) };
                for (t, o) in out.iter_mut().enumerate() {
                    let mut m = 0.0;
                    for row in cells.iter().flatten() {
                        m += row[t];
                        m += row[t + 1];
                    }
                    *o = 0.125 * m;
                }
            }
        });
    }
    let mpre = Out::new(pre);
    let nfs = &*node_flux;
    let mpost = &*post;
    let ir = range(grid, 0, dir, 1, 1);
    for_planes(range(grid, 2, dir, 1, 1), |k| {
        for j in range(grid, 1, dir, 1, 1) {
            let n0 = grid.n(ir.start, j, k);
            let len = ir.len();
            let (post, flux_in, flux_out) =
                (&mpost[n0..n0 + len], &nfs[n0 - ns_dir..n0 - ns_dir + len], &nfs[n0..n0 + len]);
            // SAFETY: row (j, k) of plane k belongs to this task alone (`par`).
            let out = unsafe { mpre.slice(n0, len) };
            for t in 0..len {
                out[t] = post[t] - flux_in[t] + flux_out[t];
            }
        }
    });
}

/// Momentum and kinetic-energy fluxes between nodes, then the velocity update of the interior
/// nodes; writes each node's kinetic energy defect per unit of its post-sweep mass (J/kg, 0
/// where that mass is 0: one division per node, not one per cell and node in the fix).
pub fn update(
    grid: &Grid,
    dir: usize,
    node_flux: &[f64],
    mass_pre: &[f64],
    mass_post: &[f64],
    vel: &mut [Vec<f64>; 3],
    mom_flux: &mut [Vec<f64>; 3],
    ke_flux: &mut [f64],
    ke_defect: &mut [f64],
    bc: &Boundaries,
) {
    let ns = grid.nstride()[dir] as isize;
    {
        let [a, b, c] = mom_flux;
        let mo = [Out::new(a), Out::new(b), Out::new(c)];
        let ko = Out::new(ke_flux);
        let v = &*vel;
        let ir = range(grid, 0, dir, 1, 0);
        for_planes(range(grid, 2, dir, 1, 0), |k| {
            for j in range(grid, 1, dir, 1, 0) {
                let (n0, len) = (grid.n(ir.start, j, k), ir.len());
                // SAFETY: row (j, k) of plane k belongs to this task alone (`par`).
                let (mom_row, ke_row) = unsafe { (mo.each_ref().map(|o| o.slice(n0, len)), ko.slice(n0, len)) };
                for (t, &nf) in node_flux[n0..n0 + len].iter().enumerate() {
                    let n = (n0 + t) as isize;
                    let (donor, upwind, downwind) =
                        if nf > 0.0 { (n, n - ns, n + ns) } else { (n + ns, n + 2 * ns, n) };
                    let (donor, upwind, downwind) = (donor as usize, upwind as usize, downwind as usize);
                    let sigma = if mass_pre[donor] > 0.0 { (nf.abs() / mass_pre[donor]).min(1.0) } else { 1.0 };
                    let mut ke = 0.0;
                    for d in 0..3 {
                        let u = &v[d];
                        let lim = van_leer(u[donor] - u[upwind], u[downwind] - u[donor], sigma);
                        let adv = u[donor] + lim;
                        mom_row[d][t] = nf * adv;
                        ke += adv * adv;
                    }
                    ke_row[t] = 0.5 * nf * ke;
                }
            }
        });
    }
    let [a, b, c] = vel;
    let vo = [Out::new(a), Out::new(b), Out::new(c)];
    let dd = Out::new(ke_defect);
    let mf = &*mom_flux;
    let g = GHOST;
    let ir = grid.nrange(0);
    for_planes(grid.nrange(2), |k| {
        for j in grid.nrange(1) {
            let (n0, len) = (grid.n(ir.start, j, k), ir.len());
            // SAFETY: row (j, k) of plane k belongs to this task alone (`par`).
            let (vel_row, defect_row) = unsafe { (vo.each_ref().map(|o| o.slice(n0, len)), dd.slice(n0, len)) };
            for t in 0..len {
                let (i, n) = (ir.start + t, n0 + t);
                let up = n - ns as usize;
                let (mpre, mpost) = (mass_pre[n], mass_post[n]);
                if mpost <= 0.0 {
                    defect_row[t] = 0.0;
                    continue;
                }
                let (mut ke_old, mut ke_new) = (0.0, 0.0);
                let (nf_in, nf_out) = (node_flux[up], node_flux[n]);
                // A node that the sweep (nearly) empties keeps a residue of mass that is the
                // difference of much larger numbers, while the limited face velocities of its
                // inflow and outflow differ: the residue's velocity would be that difference of
                // momenta over the residue (1e6 m/s and more at a free surface). Where the
                // residue is below 1e-3 of the mass through the node, or the node sends out more
                // mass than it holds (node fluxes are averages of cell fluxes and can, next to
                // void), the velocity is bounded by
                // the ones it was made of (the node's own and the two advected face
                // velocities); the momentum this changes is the residue's, negligible.
                // (mpre is derived from mpost and the fluxes, so where the cell remap flushed a
                // residue it can even come out negative: then u0 carries no information.)
                // one division per node (the velocities and the defect are per unit of mpost)
                let per_mass = 1.0 / mpost;
                let outflow = nf_out.max(0.0) + (-nf_in).max(0.0);
                let emptied = mpre <= 0.0 || outflow > mpre || mpost < 1e-3 * (mpre + nf_in.abs() + nf_out.abs());
                for d in 0..3 {
                    let u0 = vel_row[d][t];
                    let mut u1 = (u0 * mpre + mf[d][up] - mf[d][n]) * per_mass;
                    if emptied {
                        let own = mpre > 0.0 || (nf_in == 0.0 && nf_out == 0.0);
                        let (mut lo, mut hi) = if own { (u0, u0) } else { (f64::INFINITY, f64::NEG_INFINITY) };
                        for (m, q) in [(mf[d][up], nf_in), (mf[d][n], nf_out)] {
                            if q != 0.0 {
                                lo = lo.min(m / q);
                                hi = hi.max(m / q);
                            }
                        }
                        u1 = if lo <= hi {
                            u1.clamp(lo, hi)
                        } else if u1.is_finite() {
                            u1
                        } else {
                            0.0
                        };
                    }
                    let idx = [i, j, k][d];
                    let wall = (bc[d][0] == BoundaryKind::Symmetry && idx == g)
                        || (bc[d][1] == BoundaryKind::Symmetry && idx == g + grid.cells[d]);
                    if wall {
                        u1 = 0.0;
                    }
                    ke_old += u0 * u0;
                    ke_new += u1 * u1;
                    vel_row[d][t] = u1;
                }
                defect_row[t] = (0.5 * mpre * ke_old + ke_flux[up] - ke_flux[n] - 0.5 * mpost * ke_new) * per_mass;
            }
        }
    });
}

/// Returns each node's kinetic energy defect to the internal energy of its 8 cells, by mass
/// (`ke_defect` per unit node mass, from [`update`]: a cell's share is its eighth of the mass
/// times that).
/// A negative share (the remap created kinetic energy) is taken from internal energy only down
/// to zero, and cells holding only dust receive nothing. Material carried by rebar particles
/// receives nothing either (its cell state is rewritten from the particles after the remap, so
/// heat given to it would be lost): the other materials of its cell share the cell's part, and
/// where the rebar is the cell's only mass that part is not returned. Returns the change of
/// total energy these exceptions cause (J, positive = energy created) so the driver can account
/// for it.
pub fn kinetic_energy_fix(
    grid: &Grid,
    mats: &mut [MaterialFields],
    cell_mass: &[f64],
    ke_defect: &[f64],
) -> crate::exact::ExactSum {
    let mut outs: Vec<Option<Out>> = Vec::new();
    let mut mats_vf: Vec<&[f64]> = Vec::new();
    // the receiving materials' fraction and density (their cell mass, where rebar shares the
    // cell), and the particle-carried materials' fractions
    let mut receivers: Vec<(&[f64], &[f64])> = Vec::new();
    let mut carried: Vec<&[f64]> = Vec::new();
    for mf in mats.iter_mut() {
        let crate::fields::MaterialFields { vf, density, sie, carried: is_carried, .. } = mf;
        if *is_carried {
            carried.push(vf);
            continue;
        }
        if !density.is_empty() {
            mats_vf.push(vf);
            receivers.push((vf, density));
        }
        outs.push(Out::opt(sie));
    }
    let ns = grid.nstride();
    let [unbalanced] = crate::par::plane_exact_sums::<1, _>(grid.irange(2), |k, acc| {
        let excess = &mut acc[0];
        super::interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let mc = cell_mass[c];
            if mc <= 0.0 {
                return;
            }
            let n0 = grid.n(i, j, k);
            let mut defect = 0.0;
            for dk in 0..2 {
                for dj in 0..2 {
                    for di in 0..2 {
                        defect += ke_defect[n0 + di * ns[0] + dj * ns[1] + dk * ns[2]];
                    }
                }
            }
            let e = 0.125 * mc * defect;
            let matter: f64 = mats_vf.iter().map(|v| if v.is_empty() { 1.0 } else { v[c] }).sum();
            if matter < crate::materials::VF_DUST {
                // dust only (or rebar alone): its share is not returned, so the total falls by it
                excess.add(-e);
                return;
            }
            // the mass that receives it: the cell's, or where rebar shares the cell the others'
            let m_recv = if carried.iter().any(|v| v[c] > 0.0) {
                receivers.iter().map(|(v, d)| v[c] * d[c]).sum::<f64>() * grid.volume(i, j, k)
            } else {
                mc
            };
            if !(m_recv > 0.0) {
                excess.add(-e);
                return;
            }
            let de = e / m_recv;
            // The same specific increment for every material in the cell; clip at zero energy.
            let mut emin = f64::INFINITY;
            for o in outs.iter().flatten() {
                emin = emin.min(o.get(c));
            }
            let applied = de.max(-emin.max(0.0));
            excess.add((applied - de) * m_recv);
            for o in outs.iter().flatten() {
                o.set(c, o.get(c) + applied);
            }
        });
    });
    unbalanced
}
