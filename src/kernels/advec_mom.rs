//! Momentum remap (Eulerian phase, one direction) on the staggered grid, after CloverLeaf's
//! advec_mom: node mass fluxes are averages of the cell mass fluxes around the node, velocity
//! is reconstructed with the same van Leer limiter, and momentum is conserved exactly.
//!
//! Kinetic energy fix (DeBar 1974): remapping momentum loses kinetic energy (the discrete
//! dissipation of the limited scheme). Each node's loss, kinetic energy carried in minus out
//! minus the change of its own kinetic energy, is returned to the internal energy of the 8
//! cells around it in proportion to their mass, so total energy is conserved to round-off.

use super::advec_cell::van_leer_select;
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

crate::simd::wide_kernel! {
    /// The momentum and kinetic-energy fluxes through a row of node faces (the same operations
    /// as the per-node form with branches, as selects): `flux` the node mass fluxes, `pre` the
    /// pre-sweep node masses at offsets 0 and +1 along the sweep, `vel` per component the node
    /// velocities at offsets -1, 0, +1, +2; the donor is the node below the face when the
    /// flux goes up (upwind -1, downwind +1), else the node above (upwind +2, downwind 0).
    fn flux_row(
        flux: &[f64],
        pre: [&[f64]; 2],
        vel: [[&[f64]; 4]; 3],
        mom_out: [&mut [f64]; 3],
        ke_out: &mut [f64],
    ) {
        let len = ke_out.len();
        let flux = &flux[..len];
        let [pre0, pre1] = pre.map(|p| &p[..len]);
        let vel = vel.map(|c| c.map(|r| &r[..len]));
        let [m0, m1, m2] = mom_out;
        let mom_out = [&mut m0[..len], &mut m1[..len], &mut m2[..len]];
        for t in 0..len {
            let nf = flux[t];
            let up = nf > 0.0;
            let m = if up { pre0[t] } else { pre1[t] };
            let sigma = if m > 0.0 { (nf.abs() / m).min(1.0) } else { 1.0 };
            let mut ke = 0.0;
            for d in 0..3 {
                let [um, u0, u1, u2] = vel[d].map(|r| r[t]);
                let (donor, upwind, downwind) = if up { (u0, um, u1) } else { (u1, u2, u0) };
                let adv = donor + van_leer_select(donor - upwind, downwind - donor, sigma);
                mom_out[d][t] = nf * adv;
                ke += adv * adv;
            }
            ke_out[t] = 0.5 * nf * ke;
        }
    }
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
                let ns = ns as usize;
                // the row's nodes at offsets -1, 0, +1, +2 along dir
                let at = |o: usize| n0 + o * ns - ns..n0 + o * ns - ns + len;
                let vel_rows = [0, 1, 2].map(|d| [0, 1, 2, 3].map(|o| &v[d][at(o)]));
                flux_row(true, &node_flux[at(1)], [&mass_pre[at(1)], &mass_pre[at(2)]], vel_rows, mom_row, ke_row);
            }
        });
    }
    let [a, b, c] = vel;
    let vo = [Out::new(a), Out::new(b), Out::new(c)];
    let dd = Out::new(ke_defect);
    let mf = &*mom_flux;
    let g = GHOST;
    let ir = grid.nrange(0);
    let wall_at = |d: usize, idx: usize| {
        (bc[d][0] == BoundaryKind::Symmetry && idx == g)
            || (bc[d][1] == BoundaryKind::Symmetry && idx == g + grid.cells[d])
    };
    let ns = ns as usize;
    for_planes(grid.nrange(2), |k| {
        for j in grid.nrange(1) {
            let (n0, len) = (grid.n(ir.start, j, k), ir.len());
            // SAFETY: row (j, k) of plane k belongs to this task alone (`par`).
            let (mut vel_row, defect_row) = unsafe { (vo.each_ref().map(|o| o.slice(n0, len)), dd.slice(n0, len)) };
            // The general update of one node (t along the row), with the bounds and the walls.
            let node = |t: usize, vel_row: &mut [&mut [f64]; 3], defect_row: &mut [f64]| {
                let (i, n) = (ir.start + t, n0 + t);
                let up = n - ns;
                let (mpre, mpost) = (mass_pre[n], mass_post[n]);
                if mpost <= 0.0 {
                    defect_row[t] = 0.0;
                    return;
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
                let emptied = emptied(mpre, mpost, nf_in, nf_out);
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
                    if wall_at(d, [i, j, k][d]) {
                        u1 = 0.0;
                    }
                    ke_old += u0 * u0;
                    ke_new += u1 * u1;
                    vel_row[d][t] = u1;
                }
                defect_row[t] = (0.5 * mpre * ke_old + ke_flux[up] - ke_flux[n] - 0.5 * mpost * ke_new) * per_mass;
            };
            if wall_at(1, j) || wall_at(2, k) {
                for t in 0..len {
                    node(t, &mut vel_row, defect_row);
                }
                continue;
            }
            // Elsewhere the plain update as selects (wide vectors, `simd`), leaving the nodes
            // that need the general form (emptied or without mass, or on an x wall) as they
            // were; then those nodes (the same bits as the general form everywhere).
            let skip =
                [g, g + grid.cells[0]].map(|i| if wall_at(0, i) { i.wrapping_sub(ir.start) } else { usize::MAX });
            // the row's nodes, and the nodes one below along the sweep
            let (here, below) = (n0..n0 + len, n0 - ns..n0 - ns + len);
            velocity_row(
                true,
                [&mass_pre[here.clone()], &mass_post[here.clone()]],
                [&node_flux[below.clone()], &node_flux[here.clone()]],
                [0, 1, 2].map(|d| [&mf[d][below.clone()], &mf[d][here.clone()]]),
                [&ke_flux[below.clone()], &ke_flux[here.clone()]],
                skip,
                &mut vel_row,
                defect_row,
            );
            for t in 0..len {
                let n = n0 + t;
                if special(mass_pre[n], mass_post[n], node_flux[n - ns], node_flux[n], t, skip) {
                    node(t, &mut vel_row, defect_row);
                }
            }
        }
    });
}

/// True where the sweep (nearly) empties a node (see [`update`]): its velocity is then bounded.
#[inline(always)]
fn emptied(mpre: f64, mpost: f64, nf_in: f64, nf_out: f64) -> bool {
    let outflow = nf_out.max(0.0) + (-nf_in).max(0.0);
    (mpre <= 0.0) | (outflow > mpre) | (mpost < 1e-3 * (mpre + nf_in.abs() + nf_out.abs()))
}

/// True where a node needs [`update`]'s general form: no mass after the sweep, emptied, or at
/// row position `skip` (an x wall).
#[inline(always)]
fn special(mpre: f64, mpost: f64, nf_in: f64, nf_out: f64, t: usize, skip: [usize; 2]) -> bool {
    !(mpost > 0.0) | emptied(mpre, mpost, nf_in, nf_out) | (t == skip[0]) | (t == skip[1])
}

crate::simd::wide_kernel! {
    /// [`update`]'s plain velocity and defect update of a row of nodes, as selects: `mass` the
    /// nodes' mass before and after the sweep, and per face below and at each node (`[in,
    /// out]`) the node mass flux, the momentum fluxes per component and the kinetic-energy
    /// flux. Nodes that are [`special`] keep their velocity and defect (the caller updates them).
    fn velocity_row(
        mass: [&[f64]; 2],
        flux: [&[f64]; 2],
        mom: [[&[f64]; 2]; 3],
        ke: [&[f64]; 2],
        skip: [usize; 2],
        vel: &mut [&mut [f64]; 3],
        defect: &mut [f64],
    ) {
        let len = defect.len();
        let [pre, post] = mass.map(|m| &m[..len]);
        let [f_in, f_out] = flux.map(|f| &f[..len]);
        let mom = mom.map(|c| c.map(|r| &r[..len]));
        let [ke_in, ke_out] = ke.map(|r| &r[..len]);
        let [v0, v1, v2] = vel;
        let vel = [&mut v0[..len], &mut v1[..len], &mut v2[..len]];
        for t in 0..len {
            let (mpre, mpost) = (pre[t], post[t]);
            let per_mass = 1.0 / mpost;
            let keep = special(mpre, mpost, f_in[t], f_out[t], t, skip);
            let (mut ke_old, mut ke_new) = (0.0, 0.0);
            for d in 0..3 {
                let u0 = vel[d][t];
                let u1 = (u0 * mpre + mom[d][0][t] - mom[d][1][t]) * per_mass;
                ke_old += u0 * u0;
                ke_new += u1 * u1;
                vel[d][t] = if keep { u0 } else { u1 };
            }
            let e = (0.5 * mpre * ke_old + ke_in[t] - ke_out[t] - 0.5 * mpost * ke_new) * per_mass;
            defect[t] = if keep { defect[t] } else { e };
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::advec_cell::van_leer;
    use crate::simd::samples;

    /// The momentum-flux and velocity-update rows, as selects and in their AVX2 copies (where
    /// the CPU has it), give the bits of the per-node branching form they replace, for inputs
    /// that include signed zeros, infinities and NaN (compared as bits); nodes the general form
    /// must update ([`special`]) are left as they were.
    #[test]
    fn momentum_rows_give_the_branching_forms_bits() {
        let len = 61;
        let col = |s: u64| samples(len, s);
        let (flux, pre0, pre1) = (col(1), col(2), col(3));
        let vel: [[Vec<f64>; 4]; 3] =
            std::array::from_fn(|d| std::array::from_fn(|o| col(10 + 4 * d as u64 + o as u64)));
        let vel_refs = [0, 1, 2].map(|d| [0, 1, 2, 3].map(|o| &vel[d][o][..]));
        for wide in [true, false] {
            let mut mom: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; len]);
            let mut ke = vec![0.0; len];
            let [a, b, c] = &mut mom;
            flux_row(wide, &flux, [&pre0, &pre1], vel_refs, [a, b, c], &mut ke);
            for t in 0..len {
                let nf = flux[t];
                let m = if nf > 0.0 { pre0[t] } else { pre1[t] };
                let sigma = if m > 0.0 { (nf.abs() / m).min(1.0) } else { 1.0 };
                let mut k = 0.0;
                for d in 0..3 {
                    let [um, u0, u1, u2] = [0, 1, 2, 3].map(|o| vel[d][o][t]);
                    let (donor, upwind, downwind) = if nf > 0.0 { (u0, um, u1) } else { (u1, u2, u0) };
                    let adv = donor + van_leer(donor - upwind, downwind - donor, sigma);
                    assert_eq!(mom[d][t].to_bits(), (nf * adv).to_bits(), "momentum flux {d}, node {t}, wide {wide}");
                    k += adv * adv;
                }
                assert_eq!(ke[t].to_bits(), (0.5 * nf * k).to_bits(), "kinetic flux, node {t}, wide {wide}");
            }
        }
        let (pre, post, f_in, f_out, ke_in, ke_out) = (col(40), col(41), col(42), col(43), col(44), col(45));
        let mom: [[Vec<f64>; 2]; 3] =
            std::array::from_fn(|d| std::array::from_fn(|s| col(50 + 2 * d as u64 + s as u64)));
        let mom_refs = [0, 1, 2].map(|d| [&mom[d][0][..], &mom[d][1][..]]);
        let (v_start, defect_start): ([Vec<f64>; 3], Vec<f64>) = (std::array::from_fn(|d| col(60 + d as u64)), col(63));
        let skip = [3, usize::MAX];
        for wide in [true, false] {
            let [mut a, mut b, mut c] = v_start.clone();
            let mut defect = defect_start.clone();
            let mut vel = [&mut a[..], &mut b[..], &mut c[..]];
            velocity_row(
                wide,
                [&pre, &post],
                [&f_in, &f_out],
                mom_refs,
                [&ke_in, &ke_out],
                skip,
                &mut vel,
                &mut defect,
            );
            for t in 0..len {
                let keep = special(pre[t], post[t], f_in[t], f_out[t], t, skip);
                let (mut ke_old, mut ke_new) = (0.0, 0.0);
                for d in 0..3 {
                    let u0 = v_start[d][t];
                    let u1 = (u0 * pre[t] + mom[d][0][t] - mom[d][1][t]) * (1.0 / post[t]);
                    ke_old += u0 * u0;
                    ke_new += u1 * u1;
                    let want = if keep { u0 } else { u1 };
                    assert_eq!(vel[d][t].to_bits(), want.to_bits(), "velocity {d}, node {t}, wide {wide}");
                }
                let e = (0.5 * pre[t] * ke_old + ke_in[t] - ke_out[t] - 0.5 * post[t] * ke_new) * (1.0 / post[t]);
                let want = if keep { defect_start[t] } else { e };
                assert_eq!(defect[t].to_bits(), want.to_bits(), "defect, node {t}, wide {wide}");
            }
        }
    }
}
