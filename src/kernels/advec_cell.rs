//! Cell remap (Eulerian phase, one direction): material volume, mass and internal energy move
//! through the faces of the fixed grid by the volumes the Lagrangian phase swept.
//!
//! Fuzzy interface treatment (seed section 2.4, ref. [26]): the volume leaving a donor cell is
//! shared among its materials in proportion to their volume fractions, group by group in
//! priority order (a higher-priority group is drained first; equal priorities share). Each
//! material's density and energy at the face use van Leer's limited reconstruction (as in
//! CloverLeaf's advec_cell), from the neighbours that contain that material.

use crate::fields::{MaterialFields, MaterialFlux};
use crate::mesh::{GHOST, Grid};
use crate::par::{Out, for_planes};

/// van Leer's monotone limited correction (CloverLeaf form), for Courant number `sigma`.
#[inline(always)]
pub fn van_leer(diff_upwind: f64, diff_downwind: f64, sigma: f64) -> f64 {
    if diff_upwind * diff_downwind > 0.0 { van_leer_monotone(diff_upwind, diff_downwind, sigma) } else { 0.0 }
}

/// The correction where the profile is monotone (`diff_upwind * diff_downwind > 0`).
#[inline(always)]
fn van_leer_monotone(diff_upwind: f64, diff_downwind: f64, sigma: f64) -> f64 {
    let (au, ad) = (diff_upwind.abs(), diff_downwind.abs());
    let wind = if diff_downwind <= 0.0 { -1.0 } else { 1.0 };
    (1.0 - sigma) * wind * au.min(ad).min(((1.0 + sigma) * au + (2.0 - sigma) * ad) / 6.0)
}

/// Compressive (downwind-biased, bounded) face value of a volume fraction: Leonard's
/// normalised-variable form of the Hyper-C limiter. With `f_up`, `f_donor`, `f_acceptor` the
/// fractions upwind of the donor, in the donor and in the acceptor, and phi = (f_donor - f_up) /
/// (f_acceptor - f_up): where the profile is monotone (0 < phi < 1) the face takes
/// min(phi / sigma, 1) of the way from `f_up` to `f_acceptor`, the most downwind value that keeps
/// the donor between its neighbours after a step of Courant number `sigma`; elsewhere (extrema,
/// flat profiles) the donor's own fraction. An interface crossing the grid then stays one or two
/// cells wide instead of spreading like the van Leer reconstruction.
#[inline(always)]
pub fn hyper_c(f_up: f64, f_donor: f64, f_acceptor: f64, sigma: f64) -> f64 {
    let span = f_acceptor - f_up;
    if span.abs() <= 1e-12 {
        return f_donor;
    }
    let phi = (f_donor - f_up) / span;
    if !(phi > 0.0 && phi < 1.0) {
        return f_donor;
    }
    let phi_face = if sigma > phi { phi / sigma } else { 1.0 };
    f_up + phi_face * span
}

/// Shares `take` among the materials of `grp` in proportion to `weight`, none more than its
/// `cap`; what a capped material cannot take goes to the others by remaining capacity.
#[inline(always)]
fn distribute(take: f64, grp: &[usize], weight: &[f64], cap: &[f64], share: &mut [f64]) {
    let wsum: f64 = grp.iter().map(|&m| weight[m]).sum();
    let mut given = 0.0;
    for &m in grp {
        let s = if wsum > 0.0 { (take * weight[m] / wsum).min(cap[m]) } else { 0.0 };
        share[m] = s;
        given += s;
    }
    let rest = take - given;
    if rest > 0.0 {
        let room: f64 = grp.iter().map(|&m| cap[m] - share[m]).sum();
        if room > 0.0 {
            for &m in grp {
                share[m] += rest * (cap[m] - share[m]) / room;
            }
        }
    }
}

/// The fuzzy share of a face volume `volume` (m^3) among the materials of the donor (cells
/// `[upwind, donor, downwind]` along the sweep): weights are the donor's volume fractions
/// reconstructed to the face (compressive or van Leer, with Courant number `sigma`, bounded to
/// [0, 1]), priority groups drain in order, and no material gives more than its fraction of
/// the donor's volume `pre_donor` times the face's `part` of the donor's outflow.
#[inline(always)]
fn fuzzy_share(
    mats: &[MaterialFields],
    groups: &[Vec<usize>],
    [upwind, donor, downwind]: [usize; 3],
    volume: f64,
    sigma: f64,
    pre_donor: f64,
    part: f64,
    compress: bool,
    share: &mut [f64],
) {
    let mut weight = [0.0; crate::materials::MAX_MATERIALS];
    let mut cap = [0.0; crate::materials::MAX_MATERIALS];
    for (m, mf) in mats.iter().enumerate() {
        // particle-carried materials move with their particles (`carried`)
        if mf.carried {
            continue;
        }
        let f = &mf.vf;
        let face = if compress {
            hyper_c(f[upwind], f[donor], f[downwind], sigma)
        } else {
            f[donor] + van_leer(f[donor] - f[upwind], f[downwind] - f[donor], sigma)
        };
        weight[m] = face.clamp(0.0, 1.0).min(f[donor] * 1e6);
        cap[m] = f[donor] * pre_donor * part;
    }
    let mut left = volume;
    for grp in groups {
        let gcap: f64 = grp.iter().map(|&m| cap[m]).sum();
        let take = left.min(gcap);
        distribute(take, grp, &weight, &cap, share);
        left -= take;
    }
}

/// The material that fills the `donor` cell alone (fraction exactly 1, every other remapped
/// material exactly 0) and the cells on both sides of it along the sweep, if there is one:
/// its face takes the whole volume the donor may give. Particle-carried materials do not
/// count (they do not take part in the sharing).
#[inline(always)]
fn alone(mats: &[MaterialFields], donor: usize, upwind: usize, downwind: usize) -> Option<usize> {
    let mut found = None;
    for (m, mf) in mats.iter().enumerate() {
        if mf.carried {
            continue;
        }
        let f = &mf.vf;
        if f[donor] == 0.0 {
            continue;
        }
        if found.is_some() || !(f[donor] == 1.0 && f[upwind] == 1.0 && f[downwind] == 1.0) {
            return None;
        }
        found = Some(m);
    }
    found
}

/// Off only in the test that checks the void and still-row shortcuts against the general
/// update (`shortcuts_equal_the_general_remap`); tests elsewhere may run meanwhile and then
/// take the general path, which gives the same results.
#[cfg(test)]
static SHORTCUTS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Whether the still-row and lone-void shortcuts of [`fluxes`] and [`update`] are taken
/// (always, outside that test).
#[inline(always)]
fn shortcuts() -> bool {
    #[cfg(test)]
    {
        SHORTCUTS.load(std::sync::atomic::Ordering::Relaxed)
    }
    #[cfg(not(test))]
    {
        true
    }
}

/// Volume fraction below which a material's residue in a cell is flushed (see `update`).
pub const VF_FLUSH: f64 = 1e-20;

/// Relative size below which a material's mass left in a cell after a sweep is round-off of the
/// sweep's mass balance and is flushed (see `update`; the mass dropped per cell is below this
/// fraction of the mass that went through it).
pub const MASS_ROUNDOFF: f64 = 1e-12;

/// Void fraction below which the void left in a cell after a sweep is round-off of the volume
/// balance (the materials' pre-sweep volumes plus their face volumes against the cell's
/// post-sweep volume, computed in different orders) and is given to the materials. Left in
/// place, such a trace (1e-16 of the cell, measured) appeared in pure concrete cells every
/// sweep and spread through the fuzzy sharing: 19% of the Forrestal target's cells after 200
/// cycles at 16 mm, each then treated as a free-surface cell (no hourglass control, void
/// relaxation) and taking the remap's general path.
pub const VOID_ROUNDOFF: f64 = 1e-12;

/// Volume fractions below this are treated as absent for reconstruction (not for transport).
const VF_PRESENT: f64 = 1e-8;

/// Pre- and post-sweep cell volumes of every padded cell. `remaining[d]` is true for the
/// directions not yet remapped this step, the current one included.
pub fn volumes(
    grid: &Grid,
    dir: usize,
    remaining: [bool; 3],
    vol_flux: &[Vec<f64>; 3],
    pre: &mut [f64],
    post: &mut [f64],
) {
    let (pre_o, post_o) = (Out::new(pre), Out::new(post));
    let dims = grid.cdim();
    let ns = grid.nstride();
    for_planes(0..dims[2], |k| {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let c = grid.c(i, j, k);
                let n = grid.n(i, j, k);
                let v = grid.volume(i, j, k);
                let dv = |d: usize| vol_flux[d][n + ns[d]] - vol_flux[d][n];
                let mut pv = v;
                for d in 0..3 {
                    if remaining[d] {
                        pv += dv(d);
                    }
                }
                pre_o.set(c, pv);
                post_o.set(c, pv - dv(dir));
            }
        }
    });
}

/// Face fluxes of every material through the interior `dir`-faces. `carried` (empty without
/// rebar) is the particle-carried volume that crosses each face this sweep (m^3, positive
/// towards higher index; `particles::face_flux`): the other materials share the rest of the
/// face's volume, so the volume a bar takes into a cell is the volume they leave it.
pub fn fluxes(
    grid: &Grid,
    dir: usize,
    groups: &[Vec<usize>],
    mats: &[MaterialFields],
    vol_flux: &[f64],
    carried: &[f64],
    pre: &[f64],
    compress: bool,
    mat_flux: &mut [MaterialFlux],
    mass_flux: &mut [f64],
) {
    let multi = mats.len() > 1;
    // any material with extra quantities (the chunk records their fluxes' inputs)
    let extras = mats.iter().any(|m| !m.extra.is_empty());
    let mut outs: Vec<[Option<Out>; 3]> = Vec::new();
    let mut extra_outs: Vec<Vec<Out>> = Vec::new();
    for f in mat_flux.iter_mut() {
        let MaterialFlux { volume, mass, energy, extra } = f;
        outs.push([Out::opt(volume), Out::opt(mass), Out::opt(energy)]);
        extra_outs.push(extra.iter_mut().map(|v| Out::new(v)).collect());
    }
    let mass_o = Out::new(mass_flux);
    let cs = grid.cstride()[dir] as isize;
    let ns_dir = grid.nstride()[dir];
    let nmat = mats.len();
    let hi = |ax: usize| grid.irange(ax).end + usize::from(ax == dir);
    let kr = GHOST..hi(2);
    // Row by row in chunks of CHUNK faces: first each face's fluxes but the extra quantities'
    // (recording their inputs at the face's entry t of the chunk: the flux's direction, each
    // material's mass flux, mass Courant number and whether it is limited), then the extra
    // quantities' fluxes, one quantity at a time over the chunk
    let faces = GHOST..hi(0);
    for_planes(kr, |k| {
        // each material's share of a face's volume (m^3); every face writes every entry the
        // sharing gives (all materials, or the one of a single-material scene)
        let mut share = [0.0; crate::materials::MAX_MATERIALS];
        FLUX_CHUNK.with_borrow_mut(|chunk| {
            for j in GHOST..hi(1) {
                let (row, nf) = (grid.n(faces.start, j, k), faces.len());
                let still = |v: &[f64]| v.is_empty() || v[row..row + nf].iter().all(|&x| x == 0.0);
                if shortcuts() && still(vol_flux) && still(carried) {
                    // nothing crosses the row's faces (the material around them at rest, or void):
                    // what the loop below writes there, without its sharing (see `quiet_row`)
                    quiet_row(&outs, &extra_outs, &mass_o, row, nf);
                    continue;
                }
                for i0 in faces.clone().step_by(CHUNK) {
                    let len = CHUNK.min(faces.end - i0);
                    chunk.moving = [false; crate::materials::MAX_MATERIALS];
                    let lone = if multi && carried.is_empty() && shortcuts() {
                        alone_chunk(mats, grid.c(i0, j, k), cs as usize, len)
                    } else {
                        None
                    };
                    if let Some(m) = lone {
                        // one material alone around every face of the chunk: what the face loop
                        // below gives each face, in loops over the chunk
                        let f0 = grid.n(i0, j, k);
                        let (cs, c0) = (cs as usize, grid.c(i0, j, k));
                        let mf = &mats[m];
                        let faces = [f0 - ns_dir, f0, f0 + ns_dir].map(|f| &vol_flux[f..f + len]);
                        let [vol_o, mass_o_m, energy_o] =
                            outs[m].each_ref().map(|o| unsafe { o.as_ref().unwrap().slice(f0, len) });
                        // SAFETY (above and below): the faces of row (j, k) belong to this plane's task alone.
                        let total = unsafe { mass_o.slice(f0, len) };
                        alone_flux_row(
                            true,
                            faces,
                            [window(pre, c0 - cs, len), window(pre, c0, len)],
                            stencil(&mf.density, c0, cs, len),
                            stencil(&mf.sie, c0, cs, len),
                            [vol_o, mass_o_m, energy_o, total],
                            &mut chunk.sigma[m][..len],
                            &mut chunk.inflow[..len],
                        );
                        for (n, o) in outs.iter().enumerate().filter(|(n, _)| *n != m) {
                            // the others' share is 0: volume sgn * 0, no mass, no energy
                            let vol = unsafe { o[0].as_ref().unwrap().slice(f0, len) };
                            for (v, inflow) in vol.iter_mut().zip(&chunk.inflow[..len]) {
                                *v = if *inflow { 0.0 } else { -0.0 };
                            }
                            if !mats[n].is_void() {
                                for q in &o[1..] {
                                    unsafe { q.as_ref().unwrap().slice(f0, len) }.fill(0.0);
                                }
                                if extras {
                                    chunk.mass[n][..len].fill(0.0);
                                    chunk.sigma[n][..len].fill(0.0);
                                    chunk.limited[n][..len].fill(false);
                                }
                            }
                        }
                        if extras {
                            let mass = unsafe { outs[m][1].as_ref().unwrap().slice(f0, len) };
                            chunk.mass[m][..len].copy_from_slice(mass);
                            for (l, q) in chunk.limited[m][..len].iter_mut().zip(&*mass) {
                                *l = *q != 0.0;
                            }
                            chunk.moving[m] = mass.iter().any(|q| *q != 0.0);
                        }
                    }
                    for t in (0..len).filter(|_| lone.is_none()) {
                        let i = i0 + t;
                        let f = grid.n(i, j, k);
                        let c = grid.c(i, j, k) as isize;
                        // the volume the materials the remap moves (not the particle-carried ones)
                        // take through a face
                        let moved = |f: usize| vol_flux[f] - carried.get(f).copied().unwrap_or(0.0);
                        let flux = moved(f);
                        let (donor, upwind, downwind) =
                            if flux > 0.0 { (c - cs, c - 2 * cs, c) } else { (c, c + cs, c - cs) };
                        let (donor, upwind, downwind) = (donor as usize, upwind as usize, downwind as usize);
                        // Fuzzy share of |flux| among the donor's materials: weights are the donor's
                        // volume fractions reconstructed to the face (van Leer, bounded to [0, 1]), so
                        // an interface moving through the grid is not smeared like first-order upwind;
                        // priority groups drain in order; no material gives more than it has.
                        if multi {
                            // the donor's total outflow this sweep (it may lose volume through both
                            // faces): each face may take at most its proportional part of a material
                            let nsd = ns_dir as isize;
                            let fi = f as isize;
                            let (lo_face, hi_face) = if flux > 0.0 { (fi - nsd, fi) } else { (fi, fi + nsd) };
                            let out_total = moved(hi_face as usize).max(0.0) + (-moved(lo_face as usize)).max(0.0);
                            let part = if out_total > 0.0 { (flux.abs() / out_total).min(1.0) } else { 1.0 };
                            if let Some(m) = alone(mats, donor, upwind, downwind) {
                                // what the sharing below gives such a face, bit for bit: the material's
                                // weight is 1 and its cap the donor's part, every other's weight and cap 0
                                share[..nmat].fill(0.0);
                                share[m] = flux.abs().min(pre[donor] * part);
                            } else {
                                let sigma = (flux.abs() / pre[donor]).min(1.0);
                                fuzzy_share(
                                    mats,
                                    groups,
                                    [upwind, donor, downwind],
                                    flux.abs(),
                                    sigma,
                                    pre[donor],
                                    part,
                                    compress,
                                    &mut share,
                                );
                            }
                        } else {
                            share[0] = flux.abs();
                        }
                        let sgn = if flux > 0.0 { 1.0 } else { -1.0 };
                        let mut total_mass = 0.0;
                        for m in 0..nmat {
                            let mf = &mats[m];
                            let dvm = sgn * share[m];
                            if let Some(o) = &outs[m][0] {
                                o.set(f, dvm);
                            }
                            if mf.is_void() {
                                continue;
                            }
                            let (mut mflux, mut eflux) = (0.0, 0.0);
                            let mut sigma_m = 0.0;
                            let mut present = false;
                            if dvm != 0.0 {
                                let fd = mf.vf_at(donor);
                                present = mf.vf_at(upwind) > VF_PRESENT && mf.vf_at(downwind) > VF_PRESENT;
                                let rho = &mf.density;
                                let e = &mf.sie;
                                let sigma = (dvm.abs() / (fd * pre[donor])).min(1.0);
                                let lim = if present {
                                    van_leer(rho[donor] - rho[upwind], rho[downwind] - rho[donor], sigma)
                                } else {
                                    0.0
                                };
                                mflux = dvm * (rho[donor] + lim);
                                let held = rho[donor] * fd * pre[donor];
                                sigma_m = if held > 0.0 { (mflux.abs() / held).min(1.0) } else { 1.0 };
                                let lim_e = if present {
                                    van_leer(e[donor] - e[upwind], e[downwind] - e[donor], sigma_m)
                                } else {
                                    0.0
                                };
                                eflux = mflux * (e[donor] + lim_e);
                            }
                            outs[m][1].as_ref().unwrap().set(f, mflux);
                            outs[m][2].as_ref().unwrap().set(f, eflux);
                            if extras {
                                chunk.mass[m][t] = mflux;
                                chunk.sigma[m][t] = sigma_m;
                                chunk.limited[m][t] = present && mflux != 0.0;
                                chunk.moving[m] |= mflux != 0.0;
                            }
                            total_mass += mflux;
                        }
                        if extras {
                            chunk.inflow[t] = flux > 0.0;
                        }
                        mass_o.set(f, total_mass);
                    }
                    // stress, plastic strain and damage ride with the mass, like the energy: one
                    // loop over the chunk's contiguous faces per quantity
                    let f0 = grid.n(i0, j, k);
                    // the cells at offsets -2, -1, 0 and +1 along dir from each face's upper cell
                    let (cs, c0) = (cs as usize, grid.c(i0, j, k));
                    let inflow = &chunk.inflow[..len];
                    for (m, mf) in mats.iter().enumerate() {
                        let (mflux, sigma, limited) =
                            (&chunk.mass[m][..len], &chunk.sigma[m][..len], &chunk.limited[m][..len]);
                        for (x, o) in mf.extra.iter().zip(&extra_outs[m]) {
                            // SAFETY: the faces of row (j, k) belong to this plane's task alone.
                            let o = unsafe { o.slice(f0, len) };
                            if shortcuts() && !chunk.moving[m] {
                                // no mass of this material crosses the chunk's faces (absent from
                                // every donor, or at rest): each flux below is +0 times the donor's
                                // value, a zero, and `update` adds it to the cell's own amount (a
                                // zero's sign can differ only where that amount is an exact -0)
                                o.fill(0.0);
                                continue;
                            }
                            extra_flux_row(true, o, stencil(x, c0, cs, len), inflow, limited, sigma, mflux);
                        }
                    }
                }
            }
        });
    });
}

/// `len` values of `x` from `start`.
#[inline(always)]
fn window(x: &[f64], start: usize, len: usize) -> &[f64] {
    &x[start..start + len]
}

/// A cell quantity `x` at offsets -2, -1, 0 and +1 (cell stride `cs` along the sweep) from the
/// upper cells `c0 ..` of a chunk of `len` faces.
#[inline(always)]
fn stencil(x: &[f64], c0: usize, cs: usize, len: usize) -> [&[f64]; 4] {
    std::array::from_fn(|o| window(x, c0 + o * cs - 2 * cs, len))
}

/// The material that fills every cell the faces of a chunk can draw on alone, if there is one
/// (cells at offsets -2 .. +1 along the sweep from each face's upper cell `c0 + t`): a massive
/// material with fraction exactly 1 there, every other exactly 0 in both cells next to each
/// face. For either sign of each face's flux, [`alone`] then names it. None when a material is
/// particle-carried.
fn alone_chunk(mats: &[MaterialFields], c0: usize, cs: usize, len: usize) -> Option<usize> {
    if mats.iter().any(|m| m.carried || m.vf.is_empty()) {
        return None;
    }
    let cells = |o: usize| c0 + o * cs - 2 * cs..c0 + o * cs - 2 * cs + len;
    let m = mats.iter().position(|m| !m.is_void() && m.vf[c0 - cs] == 1.0)?;
    let full = (0..4).all(|o| mats[m].vf[cells(o)].iter().all(|&f| f == 1.0));
    let empty = |n: usize| (1..3).all(|o| mats[n].vf[cells(o)].iter().all(|&f| f == 0.0));
    (full && (0..mats.len()).all(|n| n == m || empty(n))).then_some(m)
}

crate::simd::wide_kernel! {
    /// The fluxes through a chunk of faces with one massive material alone around them
    /// ([`alone_chunk`]), as [`fluxes`]' face loop computes them (the same operations, as
    /// selects): `faces` the volume through the faces below, at and above each face, `pre`
    /// the pre-sweep volume of the cells below and above it, `rho` and `sie` the material's in
    /// the cells at offsets -2 .. +1; out the material's volume, mass and energy fluxes and the
    /// face's total mass flux, the mass Courant number and whether the flux goes up.
    fn alone_flux_row(
        faces: [&[f64]; 3],
        pre: [&[f64]; 2],
        rho: [&[f64]; 4],
        sie: [&[f64]; 4],
        out: [&mut [f64]; 4],
        sigma_out: &mut [f64],
        inflow_out: &mut [bool],
    ) {
        let len = sigma_out.len();
        let [below, at, above] = faces.map(|f| &f[..len]);
        let [pre_lo, pre_hi] = pre.map(|p| &p[..len]);
        let [r_m2, r_m1, r_0, r_p1] = rho.map(|c| &c[..len]);
        let [e_m2, e_m1, e_0, e_p1] = sie.map(|c| &c[..len]);
        let [vol_o, mass_o, energy_o, total_o] = out;
        let (vol_o, mass_o, energy_o, total_o) = (&mut vol_o[..len], &mut mass_o[..len], &mut energy_o[..len], &mut total_o[..len]);
        let inflow_out = &mut inflow_out[..len];
        for t in 0..len {
            let flux = at[t];
            let inf = flux > 0.0;
            // the donor's faces (it is the cell below when the flux goes up)
            let (lo, hi) = if inf { (below[t], flux) } else { (flux, above[t]) };
            let out_total = hi.max(0.0) + (-lo).max(0.0);
            let part = if out_total > 0.0 { (flux.abs() / out_total).min(1.0) } else { 1.0 };
            let pre_d = if inf { pre_lo[t] } else { pre_hi[t] };
            let dvm = if inf { 1.0 } else { -1.0 } * flux.abs().min(pre_d * part);
            let (rd, ru, rn) = if inf { (r_m1[t], r_m2[t], r_0[t]) } else { (r_0[t], r_p1[t], r_m1[t]) };
            let (ed, eu, en) = if inf { (e_m1[t], e_m2[t], e_0[t]) } else { (e_0[t], e_p1[t], e_m1[t]) };
            // the donor's fraction is 1: fd * pre = pre, rho * fd * pre = rho * pre
            let sigma = (dvm.abs() / pre_d).min(1.0);
            let mflux = dvm * (rd + van_leer_select(rd - ru, rn - rd, sigma));
            let held = rd * pre_d;
            let sigma_m = if held > 0.0 { (mflux.abs() / held).min(1.0) } else { 1.0 };
            let eflux = mflux * (ed + van_leer_select(ed - eu, en - ed, sigma_m));
            let moving = dvm != 0.0;
            vol_o[t] = dvm;
            mass_o[t] = if moving { mflux } else { 0.0 };
            energy_o[t] = if moving { eflux } else { 0.0 };
            total_o[t] = 0.0 + if moving { mflux } else { 0.0 };
            sigma_out[t] = if moving { sigma_m } else { 0.0 };
            inflow_out[t] = inf;
        }
    }
}

/// [`van_leer`] as selects, with no branch (the same bits): the form the loops compiled for
/// wide vectors use (`simd`).
#[inline(always)]
pub(crate) fn van_leer_select(diff_upwind: f64, diff_downwind: f64, sigma: f64) -> f64 {
    let v = van_leer_monotone(diff_upwind, diff_downwind, sigma);
    if diff_upwind * diff_downwind > 0.0 { v } else { 0.0 }
}

crate::simd::wide_kernel! {
    /// One extra quantity's fluxes through a chunk of faces (kg times the quantity): `cells` are
    /// the quantity in the cells at offsets -2, -1, 0 and +1 along the sweep from each face's
    /// upper cell; per face, whether the donor is the lower cell (`inflow`), whether the van Leer
    /// correction applies, the mass Courant number and the material's mass flux. Every input is
    /// read at every face and the choices are selects, so the loop vectorises.
    fn extra_flux_row(
        out: &mut [f64],
        cells: [&[f64]; 4],
        inflow: &[bool],
        limited: &[bool],
        sigma: &[f64],
        mass_flux: &[f64],
    ) {
        let len = out.len();
        let [x_m2, x_m1, x_0, x_p1] = cells.map(|c| &c[..len]);
        let (inflow, limited, sigma, mass_flux) = (&inflow[..len], &limited[..len], &sigma[..len], &mass_flux[..len]);
        for t in 0..len {
            let inf = inflow[t];
            let donor = if inf { x_m1[t] } else { x_0[t] };
            let upwind = if inf { x_m2[t] } else { x_p1[t] };
            let downwind = if inf { x_0[t] } else { x_m1[t] };
            let lim = van_leer_select(donor - upwind, downwind - donor, sigma[t]);
            out[t] = mass_flux[t] * (donor + if limited[t] { lim } else { 0.0 });
        }
    }
}

/// The fluxes of a row of `nf` faces from face `row` on through which no volume moves: for each
/// material the face volume is the sign times a zero share, -0 (a zero whose sign no update can
/// see: it is added to the cell's own volume, a fraction >= +0 times a volume), the mass, energy
/// and total mass fluxes are the +0 the loop starts from, and each extra quantity's flux is +0
/// (the loop's +0 times the donor's value; `update` adds it to the cell's own amount, so a
/// zero's sign can differ only where that amount is an exact -0).
fn quiet_row(outs: &[[Option<Out>; 3]], extra_outs: &[Vec<Out>], mass_o: &Out, row: usize, nf: usize) {
    for (o, xo) in outs.iter().zip(extra_outs) {
        for (q, value) in o.iter().zip([-0.0, 0.0, 0.0]) {
            if let Some(q) = q {
                // SAFETY: the faces of row (j, k) belong to this plane's task alone.
                unsafe { q.slice(row, nf) }.fill(value);
            }
        }
        for q in xo {
            // SAFETY: as above.
            unsafe { q.slice(row, nf) }.fill(0.0);
        }
    }
    // SAFETY: as above.
    unsafe { mass_o.slice(row, nf) }.fill(0.0);
}

/// The inputs of a chunk of a face row's extra-quantity fluxes ([`fluxes`]): per face whether
/// the flux goes towards higher index (the donor is the cell below), and per material and
/// face the mass flux (kg), the mass Courant number and whether the van Leer correction
/// applies.
struct FluxChunk {
    inflow: [bool; CHUNK],
    moving: [bool; crate::materials::MAX_MATERIALS],
    mass: [[f64; CHUNK]; crate::materials::MAX_MATERIALS],
    sigma: [[f64; CHUNK]; crate::materials::MAX_MATERIALS],
    limited: [[bool; CHUNK]; crate::materials::MAX_MATERIALS],
}

/// Updates every interior cell from the face fluxes; writes the post-sweep cell mass. The
/// particle-carried materials' volume moves by `carried` (see `fluxes`; their mass, energy
/// and stress stay put: the particles' deposit after the remap replaces them), so the void is
/// what all the materials, the bar at its new place included, leave free.
pub fn update(
    grid: &Grid,
    dir: usize,
    carried: &[f64],
    mats: &mut [MaterialFields],
    mat_flux: &[MaterialFlux],
    pre: &[f64],
    post: &[f64],
    cell_mass: &mut [f64],
) {
    let multi = mats.len() > 1;
    // any material with extra quantities (the chunk records the masses they are updated with)
    let extras = mats.iter().any(|m| !m.extra.is_empty());
    // particle-carried materials (their volume moves by `carried`)
    let mut fixed = [false; crate::materials::MAX_MATERIALS];
    for (f, m) in fixed.iter_mut().zip(mats.iter()) {
        *f = m.carried;
    }
    let mut outs: Vec<[Option<Out>; 3]> = Vec::new();
    let mut extra_outs: Vec<Vec<Out>> = Vec::new();
    for mf in mats.iter_mut() {
        let MaterialFields { vf, density, sie, extra, .. } = mf;
        outs.push([Out::opt(vf), Out::opt(density), Out::opt(sie)]);
        extra_outs.push(extra.iter_mut().map(|v| Out::new(v)).collect());
    }
    let mass_o = Out::new(cell_mass);
    let ns = grid.nstride()[dir];
    let nmat = outs.len();
    let is_void: Vec<bool> = outs.iter().map(|o| o[1].is_none()).collect();
    let void_idx = is_void.iter().position(|&v| v);
    const N: usize = crate::materials::MAX_MATERIALS;
    // Row by row in chunks of CHUNK cells: first each cell's volumes, masses, energies and
    // fractions (its materials' masses before and after the sweep recorded at the cell's entry
    // t of the chunk), then the extra quantities, one at a time over the chunk
    let cells = grid.irange(0);
    for_planes(grid.irange(2), |k| {
        MASS_CHUNK.with_borrow_mut(|chunk| {
            for j in grid.irange(1) {
                for i0 in cells.clone().step_by(CHUNK) {
                    let len = CHUNK.min(cells.end - i0);
                    let (c0, lo0) = (grid.c(i0, j, k), grid.n(i0, j, k));
                    let lone = match void_idx {
                        Some(v) if multi && carried.is_empty() && !fixed.contains(&true) && shortcuts() => {
                            alone_cells(&outs, mat_flux, v, c0, lo0, ns, len)
                        }
                        _ => None,
                    };
                    // one material alone in the chunk's cells and through their faces: what the
                    // cell loop below gives each cell, in loops over the chunk, unless a cell
                    // needs its special cases (a flush, an emptied material)
                    let done = lone.is_some_and(|(m, v)| {
                        let (o, fl) = (&outs[m], &mat_flux[m]);
                        // SAFETY (here and below): the cells of row (j, k) belong to this plane's task alone.
                        let [rho, sie] = [1, 2].map(|q| unsafe { o[q].as_ref().unwrap().slice(c0, len) });
                        let faces = |x| [window(x, lo0, len), window(x, lo0 + ns, len)];
                        let sc = &mut chunk.scratch;
                        alone_update_row(
                            true,
                            [window(pre, c0, len), window(post, c0, len)],
                            [&*rho, &*sie],
                            [faces(&fl.volume[..]), faces(&fl.mass[..]), faces(&fl.energy[..])],
                            [&mut sc.rho[..len], &mut sc.sie[..len], &mut sc.vf[..len], &mut sc.void_vf[..len]],
                            [&mut chunk.mass0[m][..len], &mut chunk.mass[m][..len]],
                            &mut sc.regular[..len],
                        );
                        if !sc.regular[..len].iter().all(|&r| r) {
                            return false;
                        }
                        rho.copy_from_slice(&sc.rho[..len]);
                        sie.copy_from_slice(&sc.sie[..len]);
                        unsafe { o[0].as_ref().unwrap().slice(c0, len) }.copy_from_slice(&sc.vf[..len]);
                        unsafe { outs[v][0].as_ref().unwrap().slice(c0, len) }.copy_from_slice(&sc.void_vf[..len]);
                        unsafe { mass_o.slice(c0, len) }.copy_from_slice(&chunk.mass[m][..len]);
                        for (n, o) in outs.iter().enumerate().filter(|&(n, _)| n != m && n != v) {
                            // the others: zero volume, mass and state
                            for q in o.iter().flatten() {
                                unsafe { q.slice(c0, len) }.fill(0.0);
                            }
                            chunk.mass0[n][..len].fill(0.0);
                            chunk.mass[n][..len].fill(0.0);
                        }
                        chunk.mass0[v][..len].fill(0.0);
                        chunk.mass[v][..len].fill(0.0);
                        true
                    });
                    for t in (0..len).filter(|_| !done) {
                        let i = i0 + t;
                        let c = grid.c(i, j, k);
                        let lo = grid.n(i, j, k);
                        let hi = lo + ns;
                        if multi
                            && shortcuts()
                            && let Some(v) = void_idx
                            && carried.is_empty()
                            && void_alone(&outs, mat_flux, v, c, lo, hi)
                        {
                            // void in the cell and through both its faces, nothing else: what the
                            // general update below gives such a cell, without its material loops
                            let fl = &mat_flux[v];
                            let vol_v = outs[v][0].as_ref().unwrap().get(c) * pre[c] + fl.volume[lo] - fl.volume[hi];
                            // the void takes what the others leave, post - (+0) = post
                            let vol_v = if vol_v >= 0.0 { post[c] } else { vol_v };
                            for (m, o) in outs.iter().enumerate() {
                                let vol_m = if m == v { vol_v } else { 0.0 };
                                if let (Some(rho_o), Some(e_o)) = (&o[1], &o[2]) {
                                    rho_o.set(c, 0.0);
                                    e_o.set(c, 0.0);
                                }
                                let r = vol_m / post[c];
                                o[0].as_ref().unwrap().set(c, if r > 1.0 { 1.0 } else { r });
                                if extras {
                                    chunk.mass0[m][t] = 0.0;
                                    chunk.mass[m][t] = 0.0;
                                }
                            }
                            mass_o.set(c, 0.0);
                            continue;
                        }
                        let (mut vol, mut mass, mut energy, mut mass0) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
                        for (m, o) in outs.iter().enumerate() {
                            let fl = &mat_flux[m];
                            let f_old = if multi { o[0].as_ref().unwrap().get(c) } else { 1.0 };
                            let pre_m = f_old * pre[c];
                            vol[m] = if multi { pre_m + fl.volume[lo] - fl.volume[hi] } else { post[c] };
                            if fixed[m] && !carried.is_empty() {
                                vol[m] = (vol[m] + carried[lo] - carried[hi]).max(0.0);
                            }
                            if let (Some(rho_o), Some(e_o)) = (&o[1], &o[2]) {
                                mass0[m] = rho_o.get(c) * pre_m;
                                mass[m] = mass0[m] + fl.mass[lo] - fl.mass[hi];
                                energy[m] = e_o.get(c) * mass0[m] + fl.energy[lo] - fl.energy[hi];
                            }
                        }
                        if multi {
                            // Flush material left in a cell at a fraction below VF_FLUSH (zero included:
                            // a material whose volume left exactly can keep a round-off mass of 1e-37 kg,
                            // and mass / 0 is not a density): such residues sink into subnormal numbers
                            // where 0/0 appears; the mass dropped is below 1e-20 of a cell's (far under the
                            // 1e-12 conservation tolerance).
                            for m in 0..nmat {
                                let residue = vol[m] != 0.0 || mass[m] != 0.0;
                                // a dust-sized volume whose mass is gone (or below zero by round-off) is
                                // flushed as well: a massive material with volume but no mass has no density.
                                // So is a mass below MASS_ROUNDOFF of the mass that took part in the sweep
                                // (held plus moved): it is the cancellation error of that sum, and the
                                // density, energy and history computed from it are noise (measured: a
                                // residue at vf 4e-20 with density 8e-14 kg/m^3, energy 9e18 J/kg and
                                // damage -9e15, whose HJC pressure of 4e51 Pa broke the 250 m/s
                                // Forrestal run)
                                if is_void[m] || fixed[m] {
                                    continue;
                                }
                                let fl = &mat_flux[m];
                                let moved = mass0[m].abs() + fl.mass[lo].abs() + fl.mass[hi].abs();
                                let massless = (mass[m] <= 0.0 && vol[m] < crate::materials::VF_DUST * post[c])
                                    || (mass[m] > 0.0 && mass[m] < MASS_ROUNDOFF * moved);
                                if vol[m] >= 0.0 && (vol[m] < VF_FLUSH * post[c] || massless) && residue {
                                    let to = void_idx.unwrap_or_else(|| {
                                        (0..nmat).max_by(|&x, &y| vol[x].total_cmp(&vol[y])).unwrap()
                                    });
                                    if to != m {
                                        vol[to] += vol[m];
                                        vol[m] = 0.0;
                                        mass[m] = 0.0;
                                        energy[m] = 0.0;
                                    }
                                }
                            }
                        }
                        if let Some(v) = void_idx {
                            // the void is what the materials leave free: fractions then sum to 1 without
                            // drift (the void has no mass, so nothing conserved is touched)
                            let matter: f64 = (0..nmat).filter(|&m| m != v).map(|m| vol[m]).sum();
                            if vol[v] >= 0.0 && matter >= 0.0 {
                                if matter > 0.0 && post[c] - matter < VOID_ROUNDOFF * post[c] {
                                    // overfull (by round-off or by the void running out), or void
                                    // left at the round-off of the volume balance: the materials fill
                                    // the cell (their densities change, masses stay); one material
                                    // alone takes the whole cell, fraction exactly 1
                                    let mut present = (0..nmat).filter(|&m| m != v && vol[m] != 0.0);
                                    match (present.next(), present.next()) {
                                        (Some(m), None) => vol[m] = post[c],
                                        _ => {
                                            let s = post[c] / matter;
                                            for m in (0..nmat).filter(|&m| m != v) {
                                                vol[m] *= s;
                                            }
                                        }
                                    }
                                    vol[v] = 0.0;
                                } else {
                                    vol[v] = post[c] - matter;
                                }
                            }
                        }
                        let mut total = 0.0;
                        for (m, o) in outs.iter().enumerate() {
                            if let (Some(rho_o), Some(e_o)) = (&o[1], &o[2]) {
                                // An emptied material keeps zero state; anything else (including NaN or a
                                // negative mass) is passed on unchanged for the health check to report.
                                if mass[m] == 0.0 {
                                    rho_o.set(c, 0.0);
                                    e_o.set(c, 0.0);
                                } else if vol[m] == 0.0 && fixed[m] {
                                    // a bar's volume carried out ahead of its mass (redeposited next)
                                } else {
                                    rho_o.set(c, mass[m] / vol[m]);
                                    e_o.set(c, energy[m] / mass[m]);
                                }
                                total += mass[m];
                            }
                            if multi {
                                // ratios of volumes: clamp the round-off above 1 (NaN and negative values
                                // pass through to the health check)
                                let r = vol[m] / post[c];
                                o[0].as_ref().unwrap().set(c, if r > 1.0 { 1.0 } else { r });
                            }
                        }
                        mass_o.set(c, total);
                        if extras {
                            for m in 0..nmat {
                                chunk.mass0[m][t] = mass0[m];
                                chunk.mass[m][t] = mass[m];
                            }
                        }
                    }
                    // the extra quantities ride with the mass, as the energy does: q_new =
                    // (q m0 + flux in - flux out) / m, a loop over the chunk's contiguous cells
                    for (m, xs) in extra_outs.iter().enumerate() {
                        let (m0, m1) = (&chunk.mass0[m][..len], &chunk.mass[m][..len]);
                        // a material absent from every cell of the chunk after the sweep: each
                        // quantity is 0 there, what the select below gives
                        let present = m1.iter().any(|&v| v != 0.0);
                        for (x, xf) in xs.iter().zip(&mat_flux[m].extra) {
                            // SAFETY: the cells of row (j, k) belong to this plane's task alone.
                            let x = unsafe { x.slice(c0, len) };
                            if shortcuts() && !present {
                                x.fill(0.0);
                                continue;
                            }
                            extra_update_row(true, x, m0, m1, &xf[lo0..lo0 + len], &xf[lo0 + ns..lo0 + ns + len]);
                        }
                    }
                }
            }
        });
    });
}

crate::simd::wide_kernel! {
    /// One extra quantity of a chunk of cells after the sweep: q = (q m0 + flux in - flux out) /
    /// m with the material's masses before (`m0`) and after (`m1`) and the fluxes through the
    /// cells' lower and upper faces; 0 where the material is gone. The quotient is computed
    /// before the test, so the loop is a select that vectorises (an emptied material's is
    /// discarded).
    fn extra_update_row(x: &mut [f64], m0: &[f64], m1: &[f64], flux_lo: &[f64], flux_hi: &[f64]) {
        let len = x.len();
        let (m0, m1, flux_lo, flux_hi) = (&m0[..len], &m1[..len], &flux_lo[..len], &flux_hi[..len]);
        for t in 0..len {
            let q = (x[t] * m0[t] + flux_lo[t] - flux_hi[t]) / m1[t];
            x[t] = if m1[t] == 0.0 { 0.0 } else { q };
        }
    }
}

/// The massive material alone in every cell of a chunk (cells `c0 ..`, lower dir-faces `lo0
/// ..`, `len` of them), with the void material `void`: fraction exactly 1 there, every other
/// material fraction and density exactly 0 and volume and mass fluxes exactly 0 through the
/// cells' faces. Returns (that material, `void`).
fn alone_cells(
    outs: &[[Option<Out>; 3]],
    mat_flux: &[MaterialFlux],
    void: usize,
    c0: usize,
    lo0: usize,
    ns: usize,
    len: usize,
) -> Option<(usize, usize)> {
    let m = (0..outs.len()).find(|&m| m != void && outs[m][0].as_ref().unwrap().get(c0) == 1.0)?;
    let read = |o: &Option<Out>, test: &dyn Fn(f64) -> bool| (c0..c0 + len).all(|c| test(o.as_ref().unwrap().get(c)));
    let zero = |x: &[f64]| x.iter().all(|&v| v == 0.0);
    let faces_zero = |x: &[f64]| x.is_empty() || (zero(&x[lo0..lo0 + len]) && zero(&x[lo0 + ns..lo0 + ns + len]));
    if !read(&outs[m][0], &|f| f == 1.0) {
        return None;
    }
    let others = outs.iter().zip(mat_flux).enumerate().filter(|&(n, _)| n != m).all(|(_, (o, fl))| {
        read(&o[0], &|f| f == 0.0)
            && (o[1].is_none() || read(&o[1], &|r| r == 0.0))
            && faces_zero(&fl.volume)
            && faces_zero(&fl.mass)
    });
    others.then_some((m, void))
}

crate::simd::wide_kernel! {
    /// A chunk of cells with one massive material alone ([`alone_cells`]), as [`update`]'s cell
    /// loop computes it (the same operations, as selects): `cells` the pre- and post-sweep
    /// volumes, `state` the material's density and specific energy, `faces` its volume, mass
    /// and energy fluxes through the cells' lower and upper faces; out its new density,
    /// energy, fraction and the void's fraction, its masses before and after, and per cell
    /// whether the loop takes no special case there (positive volume and mass, no flush).
    fn alone_update_row(
        cells: [&[f64]; 2],
        state: [&[f64]; 2],
        faces: [[&[f64]; 2]; 3],
        out: [&mut [f64]; 4],
        masses: [&mut [f64]; 2],
        regular: &mut [bool],
    ) {
        let len = regular.len();
        let [pre, post] = cells.map(|c| &c[..len]);
        let [rho, sie] = state.map(|c| &c[..len]);
        let [[vol_lo, vol_hi], [mass_lo, mass_hi], [en_lo, en_hi]] = faces.map(|f| f.map(|x| &x[..len]));
        let [rho_o, sie_o, vf_o, void_o] = out;
        let (rho_o, sie_o, vf_o, void_o) = (&mut rho_o[..len], &mut sie_o[..len], &mut vf_o[..len], &mut void_o[..len]);
        let [mass0_o, mass_o] = masses;
        let (mass0_o, mass_o) = (&mut mass0_o[..len], &mut mass_o[..len]);
        for t in 0..len {
            // the fraction is 1: f_old * pre = pre
            let pre_m = pre[t];
            let vol = pre_m + vol_lo[t] - vol_hi[t];
            let mass0 = rho[t] * pre_m;
            let mass = mass0 + mass_lo[t] - mass_hi[t];
            let energy = sie[t] * mass0 + en_lo[t] - en_hi[t];
            let moved = mass0.abs() + mass_lo[t].abs() + mass_hi[t].abs();
            let massless = (mass <= 0.0 && vol < crate::materials::VF_DUST * post[t])
                || (mass > 0.0 && mass < MASS_ROUNDOFF * moved);
            let flush = vol >= 0.0 && (vol < VF_FLUSH * post[t] || massless);
            regular[t] = vol > 0.0 && mass > 0.0 && !flush;
            // the void takes what the material leaves, or nothing at round-off
            let fill = post[t] - vol < VOID_ROUNDOFF * post[t];
            let vol = if fill { post[t] } else { vol };
            let void_vol = if fill { 0.0 } else { post[t] - vol };
            rho_o[t] = mass / vol;
            sie_o[t] = energy / mass;
            let r = vol / post[t];
            vf_o[t] = if r > 1.0 { 1.0 } else { r };
            let r = void_vol / post[t];
            void_o[t] = if r > 1.0 { 1.0 } else { r };
            mass0_o[t] = mass0;
            mass_o[t] = mass;
        }
    }
}

/// Whether cell `c` (dir-faces `lo` and `hi`) holds only the void material `void` and only void
/// crosses its faces this sweep: every other material has fraction, density and volume and mass
/// fluxes exactly zero there (its energy flux is then zero too). [`update`] then gives each
/// such material zero volume, mass and energy (the volume +0 whatever the zero fluxes' signs:
/// +0 + (+-0) - (+-0) = +0), and nothing is flushed.
#[inline(always)]
fn void_alone(
    outs: &[[Option<Out>; 3]],
    mat_flux: &[MaterialFlux],
    void: usize,
    c: usize,
    lo: usize,
    hi: usize,
) -> bool {
    outs.iter().zip(mat_flux).enumerate().all(|(m, (o, fl))| {
        m == void
            || (o[0].as_ref().unwrap().get(c) == 0.0
                && o[1].as_ref().is_none_or(|rho| rho.get(c) == 0.0)
                && fl.volume[lo] == 0.0
                && fl.volume[hi] == 0.0
                && (fl.mass.is_empty() || (fl.mass[lo] == 0.0 && fl.mass[hi] == 0.0)))
    })
}

/// Per material, the masses (kg) of a chunk's cells before and after the sweep ([`update`]).
struct MassChunk {
    mass0: [[f64; CHUNK]; crate::materials::MAX_MATERIALS],
    mass: [[f64; CHUNK]; crate::materials::MAX_MATERIALS],
    scratch: AloneScratch,
}

/// A lone material's new state for a chunk of cells, held until every cell is known to take
/// no special case ([`alone_update_row`]).
struct AloneScratch {
    rho: [f64; CHUNK],
    sie: [f64; CHUNK],
    vf: [f64; CHUNK],
    void_vf: [f64; CHUNK],
    regular: [bool; CHUNK],
}

thread_local! {
    /// Each worker's chunk records, kept from sweep to sweep (neither allocated nor cleared
    /// in a step: every entry is written before it is read).
    static FLUX_CHUNK: std::cell::RefCell<FluxChunk> = const {
        std::cell::RefCell::new(FluxChunk {
            inflow: [false; CHUNK],
            moving: [false; crate::materials::MAX_MATERIALS],
            mass: [[0.0; CHUNK]; crate::materials::MAX_MATERIALS],
            sigma: [[0.0; CHUNK]; crate::materials::MAX_MATERIALS],
            limited: [[false; CHUNK]; crate::materials::MAX_MATERIALS],
        })
    };
    static MASS_CHUNK: std::cell::RefCell<MassChunk> = const {
        std::cell::RefCell::new(MassChunk {
            mass0: [[0.0; CHUNK]; crate::materials::MAX_MATERIALS],
            mass: [[0.0; CHUNK]; crate::materials::MAX_MATERIALS],
            scratch: AloneScratch {
                rho: [0.0; CHUNK],
                sie: [0.0; CHUNK],
                vf: [0.0; CHUNK],
                void_vf: [0.0; CHUNK],
                regular: [false; CHUNK],
            },
        })
    };
}

/// Faces (in [`fluxes`]) or cells (in [`update`]) per chunk of a row: the chunk's faces or
/// cells are settled one by one, then its extra quantities go in loops over contiguous slices.
const CHUNK: usize = 64;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Axis, GHOST};
    use crate::simd::samples;

    /// The extra quantities' flux and update loops, as selects and in their AVX2 copies (where
    /// the CPU has it), give the bits of the branching form they replace, for inputs that
    /// include signed zeros, infinities and NaN (compared as bits, NaN included).
    #[test]
    fn extra_quantity_loops_give_the_branching_forms_bits() {
        let len = 61;
        let col = |s: u64| samples(len, s);
        let (x_m2, x_m1, x_0, x_p1) = (col(1), col(2), col(3), col(4));
        let (sigma, mflux) = (col(5).iter().map(|v| v.abs().min(1.0)).collect::<Vec<_>>(), col(6));
        let inflow: Vec<bool> = col(7).iter().map(|v| *v > 0.0).collect();
        let limited: Vec<bool> = col(8).iter().map(|v| *v >= 0.0).collect();
        let mut wide = vec![0.0; len];
        extra_flux_row(true, &mut wide, [&x_m2, &x_m1, &x_0, &x_p1], &inflow, &limited, &sigma, &mflux);
        let mut narrow = vec![0.0; len];
        extra_flux_row(false, &mut narrow, [&x_m2, &x_m1, &x_0, &x_p1], &inflow, &limited, &sigma, &mflux);
        for t in 0..len {
            let (donor, upwind, downwind) =
                if inflow[t] { (x_m1[t], x_m2[t], x_0[t]) } else { (x_0[t], x_p1[t], x_m1[t]) };
            let lim = if limited[t] { van_leer(donor - upwind, downwind - donor, sigma[t]) } else { 0.0 };
            let branching = mflux[t] * (donor + lim);
            assert_eq!(wide[t].to_bits(), branching.to_bits(), "flux, face {t}");
            assert_eq!(narrow[t].to_bits(), branching.to_bits(), "flux, face {t}");
        }
        let (m0, flux_lo, flux_hi) = (col(9), col(10), col(11));
        let m1: Vec<f64> = col(12).iter().map(|v| if v.is_sign_negative() { 0.0 } else { *v }).collect();
        let x = col(13);
        let (mut wide, mut narrow) = (x.clone(), x.clone());
        extra_update_row(true, &mut wide, &m0, &m1, &flux_lo, &flux_hi);
        extra_update_row(false, &mut narrow, &m0, &m1, &flux_lo, &flux_hi);
        for t in 0..len {
            let q = (x[t] * m0[t] + flux_lo[t] - flux_hi[t]) / m1[t];
            let select = if m1[t] == 0.0 { 0.0 } else { q };
            assert_eq!(wide[t].to_bits(), select.to_bits(), "update, cell {t}");
            assert_eq!(narrow[t].to_bits(), select.to_bits(), "update, cell {t}");
        }
    }

    /// The compressive face fraction: a sharp step sends the acceptor's value through the face
    /// (donor-acceptor), a smooth monotone profile gives min(phi / sigma, 1) of the way from the
    /// upwind to the acceptor value, an extremum or a flat profile the donor's own; and after a
    /// step of Courant number sigma the donor stays between its neighbours (the bound the
    /// limiter is built on) for every donor value and Courant number tried.
    #[test]
    fn hyper_c_is_downwind_at_a_step_and_bounded() {
        assert_eq!(hyper_c(1.0, 0.5, 0.0, 0.3), 0.0);
        assert_eq!(hyper_c(0.0, 0.5, 1.0, 0.3), 1.0);
        assert!((hyper_c(0.0, 0.2, 1.0, 0.5) - 0.4).abs() < 1e-15);
        assert_eq!(hyper_c(0.0, 0.7, 0.2, 0.3), 0.7);
        assert_eq!(hyper_c(0.4, 0.4, 0.4, 0.3), 0.4);
        for &(fu, fa) in &[(0.0, 1.0), (1.0, 0.0), (0.2, 0.9)] {
            for step in 1..20 {
                let fd = fu + (fa - fu) * step as f64 / 20.0;
                for &sigma in &[0.05, 0.3, 0.7, 1.0] {
                    // 1D update of the donor with the upwind value flowing in (the worst
                    // case of the normalised-variable bound): it gains sigma f_u and loses
                    // sigma times the face value
                    let face = hyper_c(fu, fd, fa, sigma);
                    let (lo, hi) = (fu.min(fa), fu.max(fa));
                    assert!((lo..=hi).contains(&face), "face {face} outside [{lo}, {hi}]");
                    let new = fd + sigma * (fu - face);
                    assert!(new >= lo - 1e-15 && new <= hi + 1e-15, "donor {fd} -> {new} at sigma {sigma}");
                }
            }
        }
    }

    /// A face whose donor holds the solid alone takes the shortcut (`alone`); with the upwind
    /// cell half void it goes through the fuzzy sharing instead. The donor and its faces are
    /// the same in both, so the two must give the same face volumes bit for bit: the whole
    /// face volume to the solid (capped at the donor's volume when the face asks for more),
    /// none to the void, whichever priority order drains first.
    #[test]
    fn lone_material_shortcut_equals_the_sharing() {
        let x = Axis::uniform(0.0, 4.0, 4).unwrap();
        let yz = Axis::uniform(0.0, 1.0, 1).unwrap();
        let g = Grid::new([&x, &yz, &yz]);
        let (nc, nn) = (g.cell_len(), g.node_len());
        let v = g.volume(GHOST, GHOST, GHOST);
        // the face between interior cells 1 and 2 (the donor is cell 1 for a positive flux)
        let face = g.n(GHOST + 2, GHOST, GHOST);
        let upwind = g.c(GHOST, GHOST, GHOST);
        for groups in [vec![vec![1], vec![0]], vec![vec![0], vec![1]], vec![vec![0, 1]]] {
            for courant in [0.3, 1.5] {
                let run = |upwind_solid: f64| {
                    let mut solid = MaterialFields {
                        vf: vec![1.0; nc],
                        density: vec![2400.0; nc],
                        sie: vec![10.0; nc],
                        ..Default::default()
                    };
                    let mut void = MaterialFields { vf: vec![0.0; nc], ..Default::default() };
                    solid.vf[upwind] = upwind_solid;
                    void.vf[upwind] = 1.0 - upwind_solid;
                    let mats = [solid, void];
                    let mut vol_flux = vec![0.0; nn];
                    vol_flux[face] = courant * v;
                    let mut fl = vec![
                        MaterialFlux {
                            volume: vec![0.0; nn],
                            mass: vec![0.0; nn],
                            energy: vec![0.0; nn],
                            extra: vec![],
                        },
                        MaterialFlux { volume: vec![0.0; nn], ..Default::default() },
                    ];
                    let mut mass_flux = vec![0.0; nn];
                    fluxes(&g, 0, &groups, &mats, &vol_flux, &[], &vec![v; nc], true, &mut fl, &mut mass_flux);
                    (fl[0].volume[face], fl[1].volume[face], mass_flux[face])
                };
                let (alone, shared) = (run(1.0), run(0.5));
                assert_eq!(alone, shared, "groups {groups:?}, Courant number {courant}");
                assert_eq!(alone.0, (courant * v).min(v));
                assert_eq!(alone.1, 0.0);
            }
        }
    }

    /// One sweep of a solid (2 extra quantities) and the void: `fluxes` then `update`, with the
    /// shortcuts on or off; the outputs start at 7 so that an entry left unwritten shows.
    /// Returns (face fluxes, total mass flux, materials after, cell masses).
    fn sweep(
        shortcuts_on: bool,
        g: &Grid,
        dir: usize,
        groups: &[Vec<usize>],
        mats: &[MaterialFields],
        vol_flux: &[f64],
        pre: &[f64],
        post: &[f64],
    ) -> (Vec<MaterialFlux>, Vec<f64>, Vec<MaterialFields>, Vec<f64>) {
        use std::sync::atomic::Ordering;
        let nn = g.node_len();
        SHORTCUTS.store(shortcuts_on, Ordering::Relaxed);
        let solid = MaterialFlux {
            volume: vec![7.0; nn],
            mass: vec![7.0; nn],
            energy: vec![7.0; nn],
            extra: vec![vec![7.0; nn]; 2],
        };
        let mut fl = vec![solid, MaterialFlux { volume: vec![7.0; nn], ..Default::default() }];
        let mut mass_flux = vec![7.0; nn];
        fluxes(g, dir, groups, mats, vol_flux, &[], pre, false, &mut fl, &mut mass_flux);
        let mut after = mats.to_vec();
        let mut cell_mass = vec![0.0; g.cell_len()];
        update(g, dir, &[], &mut after, &fl, pre, post, &mut cell_mass);
        SHORTCUTS.store(true, Ordering::Relaxed);
        (fl, mass_flux, after, cell_mass)
    }

    /// The shortcuts for still face rows (no volume through any face of the row), for chunks
    /// through which a material's mass does not move, and for cells holding and passing only
    /// void give what the general remap gives: every cell's fractions, densities, energies,
    /// extra quantities (stress of both signs included) and mass bit for bit, and every face
    /// flux equal (a zero flux's sign may differ, which the cells do not see). The grid has a
    /// solid block with a mixed column, void beside it, rows with and without flux, and
    /// outflow and inflow faces next to the void, swept along each axis.
    #[test]
    fn shortcuts_equal_the_general_remap() {
        let (x, y, z) = (
            Axis::uniform(0.0, 6.0, 6).unwrap(),
            Axis::uniform(0.0, 3.0, 3).unwrap(),
            Axis::uniform(0.0, 2.0, 2).unwrap(),
        );
        let g = Grid::new([&x, &y, &z]);
        let (nc, nn) = (g.cell_len(), g.node_len());
        let dims = g.cdim();
        let mut solid = MaterialFields {
            vf: vec![0.0; nc],
            density: vec![0.0; nc],
            sie: vec![0.0; nc],
            extra: vec![vec![0.0; nc], vec![0.0; nc]],
            ..Default::default()
        };
        let mut void = MaterialFields { vf: vec![1.0; nc], ..Default::default() };
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let c = g.c(i, j, k);
                    let f = if i < GHOST + 3 {
                        1.0
                    } else if i == GHOST + 3 {
                        0.4
                    } else {
                        0.0
                    };
                    if f > 0.0 {
                        let w = (i + 3 * j + 7 * k) as f64;
                        solid.vf[c] = f;
                        solid.density[c] = 2000.0 + 10.0 * w;
                        solid.sie[c] = 50.0 + w;
                        solid.extra[0][c] = -3.0e6 + 1.0e5 * w;
                        solid.extra[1][c] = 1.0e-3 * w;
                        void.vf[c] = 1.0 - f;
                    }
                }
            }
        }
        let mats = vec![solid, void];
        let groups = vec![vec![0], vec![1]];
        let v = g.volume(GHOST, GHOST, GHOST);
        for dir in 0..3 {
            // volume through the faces of the first interior row (j, k) only, both signs, and
            // through one face of the void
            let mut vol_flux = vec![0.0; nn];
            for i in GHOST..GHOST + 7 {
                let f = g.n(i, GHOST, GHOST);
                vol_flux[f] = if i % 2 == 0 { 0.05 * v } else { -0.03 * v };
            }
            vol_flux[g.n(GHOST + 5, GHOST + 2, GHOST + 1)] = 0.02 * v;
            let ns = g.nstride()[dir];
            let pre = vec![v; nc];
            let mut post = vec![v; nc];
            for k in g.irange(2) {
                for j in g.irange(1) {
                    for i in g.irange(0) {
                        let (c, lo) = (g.c(i, j, k), g.n(i, j, k));
                        post[c] = pre[c] - (vol_flux[lo + ns] - vol_flux[lo]);
                    }
                }
            }
            let run = |on: bool| {
                let (fl, mass_flux, mats, cell_mass) = sweep(on, &g, dir, &groups, &mats, &vol_flux, &pre, &post);
                (mats, fl, mass_flux, cell_mass)
            };
            let (general, quick) = (run(false), run(true));
            let bits = |a: &[f64]| a.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let interior = |arr: &[f64]| {
                let mut out = Vec::new();
                for k in g.irange(2) {
                    for j in g.irange(1) {
                        for i in g.irange(0) {
                            out.push(arr[g.c(i, j, k)]);
                        }
                    }
                }
                out
            };
            for (a, b) in general.0.iter().zip(&quick.0) {
                for (p, q) in [&a.vf, &a.density, &a.sie]
                    .into_iter()
                    .chain(&a.extra)
                    .zip([&b.vf, &b.density, &b.sie].into_iter().chain(&b.extra))
                {
                    if !p.is_empty() {
                        assert_eq!(bits(&interior(p)), bits(&interior(q)), "sweep {dir}");
                    }
                }
            }
            assert_eq!(bits(&general.3), bits(&quick.3), "cell masses, sweep {dir}");
            let hi = |ax: usize| g.irange(ax).end + usize::from(ax == dir);
            for k in GHOST..hi(2) {
                for j in GHOST..hi(1) {
                    for i in GHOST..hi(0) {
                        let f = g.n(i, j, k);
                        assert_eq!(general.2[f], quick.2[f], "mass flux at {i} {j} {k}, sweep {dir}");
                        for (a, b) in general.1.iter().zip(&quick.1) {
                            for (p, q) in [&a.volume, &a.mass, &a.energy]
                                .into_iter()
                                .chain(&a.extra)
                                .zip([&b.volume, &b.mass, &b.energy].into_iter().chain(&b.extra))
                            {
                                if !p.is_empty() {
                                    assert_eq!(p[f], q[f], "face flux at {i} {j} {k}, sweep {dir}");
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// The chunk paths for one material alone ([`alone_flux_row`] for faces, [`alone_update_row`]
    /// for cells) give the face and cell loops' results bit for bit: the fluxes (volume, mass
    /// and energy of both materials, the total mass flux; the extra quantities' to the sign of a
    /// zero, as the other shortcuts) and every cell's fractions, densities, energies, extra
    /// quantities and mass. A solid block (fraction 1 everywhere, one cell mixed, whose row and
    /// neighbours take the loops), pseudo-random densities, energies, stresses, pre-sweep
    /// volumes and face volumes of both signs, exact zeros and a -0 among them, swept along
    /// each axis.
    #[test]
    fn alone_chunks_give_the_loops_bits() {
        // unit cells, 7 x 3 x 4
        let axis = |n: usize| Axis::uniform(0.0, n as f64, n).unwrap();
        let g = Grid::new([&axis(7), &axis(3), &axis(4)]);
        let (nc, nn) = (g.cell_len(), g.node_len());
        let hash = |n: usize, s: u64| {
            let mut h = (n as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ s;
            h ^= h >> 29;
            h = h.wrapping_mul(0xBF58_476D_1CE4_E5B9);
            (h >> 11) as f64 / (1u64 << 53) as f64
        };
        let mixed = g.c(GHOST + 4, GHOST + 1, GHOST + 1);
        let mut solid = MaterialFields {
            vf: vec![1.0; nc],
            density: (0..nc).map(|c| 2000.0 + 500.0 * hash(c, 1)).collect(),
            sie: (0..nc).map(|c| 1e3 * hash(c, 2)).collect(),
            extra: vec![(0..nc).map(|c| 1e7 * (hash(c, 3) - 0.5)).collect(), (0..nc).map(|c| hash(c, 4)).collect()],
            ..Default::default()
        };
        let mut void = MaterialFields { vf: vec![0.0; nc], ..Default::default() };
        solid.vf[mixed] = 0.7;
        void.vf[mixed] = 0.3;
        let mats = vec![solid, void];
        let groups = vec![vec![0], vec![1]];
        let v = g.volume(GHOST, GHOST, GHOST);
        let pre: Vec<f64> = (0..nc).map(|c| v * (0.9 + 0.2 * hash(c, 5))).collect();
        for dir in 0..3 {
            let vol_flux: Vec<f64> = (0..nn)
                .map(|f| match f % 11 {
                    0 => 0.0,
                    1 => -0.0,
                    _ => 0.3 * v * (hash(f, 6 + dir as u64) - 0.5),
                })
                .collect();
            // the post-sweep volumes as `volumes` gives them
            let ns = g.nstride()[dir];
            let post: Vec<f64> = (0..nc)
                .map(|c| {
                    let [i, j, k] = [c % g.cdim()[0], c / g.cdim()[0] % g.cdim()[1], c / (g.cdim()[0] * g.cdim()[1])];
                    let n = g.n(i, j, k);
                    if n + ns < nn { pre[c] - (vol_flux[n + ns] - vol_flux[n]) } else { pre[c] }
                })
                .collect();
            let run = |on: bool| sweep(on, &g, dir, &groups, &mats, &vol_flux, &pre, &post);
            let (general, quick) = (run(false), run(true));
            let bits = |a: &[f64], c: usize| if a.is_empty() { 0 } else { a[c].to_bits() };
            for k in g.irange(2) {
                for j in g.irange(1) {
                    for i in g.irange(0) {
                        let c = g.c(i, j, k);
                        assert_eq!(
                            general.3[c].to_bits(),
                            quick.3[c].to_bits(),
                            "mass of cell {i} {j} {k}, sweep {dir}"
                        );
                        for (a, b) in general.2.iter().zip(&quick.2) {
                            for (p, q) in [&a.vf, &a.density, &a.sie]
                                .into_iter()
                                .chain(&a.extra)
                                .zip([&b.vf, &b.density, &b.sie].into_iter().chain(&b.extra))
                            {
                                assert_eq!(
                                    bits(p, c),
                                    bits(q, c),
                                    "{} vs {} in cell {i} {j} {k}, sweep {dir}",
                                    p[c],
                                    q[c]
                                );
                            }
                        }
                    }
                }
            }
            let hi = |ax: usize| g.irange(ax).end + usize::from(ax == dir);
            let cs = g.cstride()[dir];
            let (mut alone_rows, mut loop_rows) = (0, 0);
            for k in GHOST..hi(2) {
                for j in GHOST..hi(1) {
                    let len = hi(0) - GHOST;
                    match alone_chunk(&mats, g.c(GHOST, j, k), cs, len) {
                        Some(_) => alone_rows += 1,
                        None => loop_rows += 1,
                    }
                    for i in GHOST..hi(0) {
                        let f = g.n(i, j, k);
                        let at = format!("face {i} {j} {k}, sweep {dir}");
                        assert_eq!(general.1[f].to_bits(), quick.1[f].to_bits(), "mass flux at {at}");
                        for (a, b) in general.0.iter().zip(&quick.0) {
                            for (p, q) in
                                [&a.volume, &a.mass, &a.energy].into_iter().zip([&b.volume, &b.mass, &b.energy])
                            {
                                if !p.is_empty() {
                                    assert_eq!(p[f].to_bits(), q[f].to_bits(), "{} vs {} at {at}", p[f], q[f]);
                                }
                            }
                            for (p, q) in a.extra.iter().zip(&b.extra) {
                                assert_eq!(p[f], q[f], "extra flux at {at}");
                            }
                        }
                    }
                }
            }
            assert!(alone_rows > 5 && loop_rows > 0, "sweep {dir}: {alone_rows} rows alone, {loop_rows} not");
        }
    }

    /// A grid of one unit cell: (grid, the cell, its lower and upper x-faces, its volume).
    fn one_cell() -> (Grid, usize, usize, usize, f64) {
        let ax = Axis::uniform(0.0, 1.0, 1).unwrap();
        let g = Grid::new([&ax, &ax, &ax]);
        let c = g.c(GHOST, GHOST, GHOST);
        let (lo, hi) = (g.n(GHOST, GHOST, GHOST), g.n(GHOST + 1, GHOST, GHOST));
        let v = g.volume(GHOST, GHOST, GHOST);
        (g, c, lo, hi, v)
    }

    /// A material alone in a cell stays alone: where the volume balance of a sweep leaves void
    /// at its round-off (the material's pre-sweep volume plus its face volumes against the
    /// cell's post-sweep volume, summed in different orders), the material takes the whole
    /// cell, fraction exactly 1 and void exactly 0, with its mass unchanged; a real void
    /// (1e-6 of the cell) stays.
    #[test]
    fn void_round_off_is_given_to_the_material() {
        let (g, c, lo, hi, v) = one_cell();
        let (nc, nn) = (g.cell_len(), g.node_len());
        // face volumes whose two sums differ in the last bit, (v + a) - b < v - (b - a): the
        // material's volume falls one ulp short of the cell's
        let (a, b) = (0.2 * v, 0.3 * v);
        let post_vol = v - (b - a);
        assert!((v + a) - b < post_vol, "the two orders round alike for these values");
        for (real_void, vf_solid) in [(0.0, 1.0), (1e-6, 1.0 - 1e-6)] {
            let mut solid =
                MaterialFields { vf: vec![0.0; nc], density: vec![0.0; nc], sie: vec![0.0; nc], ..Default::default() };
            let mut void = MaterialFields { vf: vec![0.0; nc], ..Default::default() };
            solid.vf[c] = vf_solid;
            solid.density[c] = 2000.0;
            void.vf[c] = real_void;
            let mut fs =
                MaterialFlux { volume: vec![0.0; nn], mass: vec![0.0; nn], energy: vec![0.0; nn], extra: vec![] };
            fs.volume[lo] = a;
            fs.volume[hi] = b;
            fs.mass[lo] = 2000.0 * a;
            fs.mass[hi] = 2000.0 * b;
            let fv = MaterialFlux { volume: vec![0.0; nn], ..Default::default() };
            let mut mats = vec![solid, void];
            let (pre, post) = (vec![v; nc], vec![post_vol; nc]);
            let mut cell_mass = vec![0.0; nc];
            update(&g, 0, &[], &mut mats, &[fs, fv], &pre, &post, &mut cell_mass);
            let mass = 2000.0 * vf_solid * v + 2000.0 * a - 2000.0 * b;
            assert_eq!(cell_mass[c], mass);
            if real_void == 0.0 {
                assert_eq!((mats[0].vf[c], mats[1].vf[c]), (1.0, 0.0));
            } else {
                assert!(
                    (mats[1].vf[c] * post_vol - real_void * v).abs() < 1e-9 * real_void * v,
                    "void {}",
                    mats[1].vf[c]
                );
            }
        }
    }

    /// A material that leaves a cell through one face except for a mass at the round-off of
    /// that balance is flushed to the void (no density, energy or history made of noise), and
    /// one that keeps a real share stays.
    #[test]
    fn round_off_residue_is_flushed_and_real_residue_kept() {
        let (g, c, lo, hi, v) = one_cell();
        let (nc, nn) = (g.cell_len(), g.node_len());
        for (left, flushed) in [(1e-10, true), (1e-6, false)] {
            let mut solid =
                MaterialFields { vf: vec![0.0; nc], density: vec![0.0; nc], sie: vec![0.0; nc], ..Default::default() };
            let mut void = MaterialFields { vf: vec![0.0; nc], ..Default::default() };
            solid.vf[c] = 0.5;
            solid.density[c] = 2000.0;
            solid.sie[c] = 100.0;
            void.vf[c] = 0.5;
            let held = 2000.0 * 0.5 * v;
            // the solid's volume leaves at the high face, its mass all but `left` kg (1e-13 and
            // 1e-9 of the 1000 kg held: below and above MASS_ROUNDOFF)
            let mut fs =
                MaterialFlux { volume: vec![0.0; nn], mass: vec![0.0; nn], energy: vec![0.0; nn], extra: vec![] };
            fs.volume[hi] = 0.5 * v * (1.0 - 1e-3);
            fs.mass[hi] = held - left;
            fs.energy[hi] = 100.0 * (held - left);
            let mut fv = MaterialFlux { volume: vec![0.0; nn], ..Default::default() };
            fv.volume[lo] = 0.5 * v * (1.0 - 1e-3);
            let mut mats = vec![solid, void];
            let (pre, post) = (vec![v; nc], vec![v; nc]);
            let mut cell_mass = vec![0.0; nc];
            update(&g, 0, &[], &mut mats, &[fs, fv], &pre, &post, &mut cell_mass);
            if flushed {
                assert_eq!((mats[0].vf[c], mats[0].density[c], mats[0].sie[c]), (0.0, 0.0, 0.0));
                assert_eq!(mats[1].vf[c], 1.0);
            } else {
                // kept, with its energy to the cancellation error of the balance: one ulp of
                // the 1e5 J held over the 1e-4 J left is 1.5e-7 relative; asserted to 1e-5
                assert!(mats[0].vf[c] > 0.0);
                assert!((mats[0].sie[c] - 100.0).abs() < 1e-5 * 100.0, "sie {}", mats[0].sie[c]);
                // mass to one ulp of the 1000 kg held (1.1e-13 kg, 1.1e-7 of it), asserted to 1e-6
                assert!((cell_mass[c] - left).abs() < 1e-6 * left, "mass {}", cell_mass[c]);
            }
        }
    }
}
