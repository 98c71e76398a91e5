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
    if diff_upwind * diff_downwind > 0.0 {
        let (au, ad) = (diff_upwind.abs(), diff_downwind.abs());
        let wind = if diff_downwind <= 0.0 { -1.0 } else { 1.0 };
        (1.0 - sigma) * wind * au.min(ad).min(((1.0 + sigma) * au + (2.0 - sigma) * ad) / 6.0)
    } else {
        0.0
    }
}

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

/// Face fluxes of every material through the interior `dir`-faces.
#[allow(clippy::too_many_arguments)]
pub fn fluxes(
    grid: &Grid,
    dir: usize,
    groups: &[Vec<usize>],
    mats: &[MaterialFields],
    vol_flux: &[f64],
    pre: &[f64],
    mat_flux: &mut [MaterialFlux],
    mass_flux: &mut [f64],
) {
    let multi = mats.len() > 1;
    let outs: Vec<[Option<Out>; 3]> = mat_flux
        .iter_mut()
        .map(|f| [Out::opt(&mut f.volume), Out::opt(&mut f.mass), Out::opt(&mut f.energy)])
        .collect();
    let mass_o = Out::new(mass_flux);
    let cs = grid.cstride()[dir] as isize;
    let nmat = mats.len();
    let hi = |ax: usize| grid.irange(ax).end + usize::from(ax == dir);
    let kr = GHOST..hi(2);
    for_planes(kr, |k| {
        let mut share = [0.0; crate::materials::MAX_MATERIALS];
        for j in GHOST..hi(1) {
            for i in GHOST..hi(0) {
                let f = grid.n(i, j, k);
                let c = grid.c(i, j, k) as isize;
                let flux = vol_flux[f];
                let (donor, upwind, downwind) = if flux > 0.0 { (c - cs, c - 2 * cs, c) } else { (c, c + cs, c - cs) };
                let (donor, upwind, downwind) = (donor as usize, upwind as usize, downwind as usize);
                // Fuzzy share of |flux| among the donor's materials.
                if multi {
                    let mut left = flux.abs();
                    for grp in groups {
                        let gv: f64 = grp.iter().map(|&m| mats[m].vf[donor]).sum::<f64>() * pre[donor];
                        let take = left.min(gv);
                        for &m in grp {
                            share[m] = if gv > 0.0 { take * mats[m].vf[donor] * pre[donor] / gv } else { 0.0 };
                        }
                        left -= take;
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
                    if dvm != 0.0 {
                        let fd = mf.vf_at(donor);
                        let present = mf.vf_at(upwind) > VF_PRESENT && mf.vf_at(downwind) > VF_PRESENT;
                        let rho = &mf.density;
                        let e = &mf.sie;
                        let sigma = (dvm.abs() / (fd * pre[donor])).min(1.0);
                        let lim = if present {
                            van_leer(rho[donor] - rho[upwind], rho[downwind] - rho[donor], sigma)
                        } else {
                            0.0
                        };
                        mflux = dvm * (rho[donor] + lim);
                        let sigma_m = (mflux.abs() / (rho[donor] * fd * pre[donor])).min(1.0);
                        let lim_e =
                            if present { van_leer(e[donor] - e[upwind], e[downwind] - e[donor], sigma_m) } else { 0.0 };
                        eflux = mflux * (e[donor] + lim_e);
                    }
                    outs[m][1].as_ref().unwrap().set(f, mflux);
                    outs[m][2].as_ref().unwrap().set(f, eflux);
                    total_mass += mflux;
                }
                mass_o.set(f, total_mass);
            }
        }
    });
}

/// Updates every interior cell from the face fluxes; writes the post-sweep cell mass.
pub fn update(
    grid: &Grid,
    dir: usize,
    mats: &mut [MaterialFields],
    mat_flux: &[MaterialFlux],
    pre: &[f64],
    post: &[f64],
    cell_mass: &mut [f64],
) {
    let multi = mats.len() > 1;
    let outs: Vec<[Option<Out>; 3]> =
        mats.iter_mut().map(|mf| [Out::opt(&mut mf.vf), Out::opt(&mut mf.density), Out::opt(&mut mf.sie)]).collect();
    let mass_o = Out::new(cell_mass);
    let ns = grid.nstride()[dir];
    for_planes(grid.irange(2), |k| {
        super::interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let lo = grid.n(i, j, k);
            let hi = lo + ns;
            let mut total = 0.0;
            for (m, o) in outs.iter().enumerate() {
                let fl = &mat_flux[m];
                let f_old = if multi { o[0].as_ref().unwrap().get(c) } else { 1.0 };
                let pre_m = f_old * pre[c];
                let post_m = if multi { pre_m + fl.volume[lo] - fl.volume[hi] } else { post[c] };
                if let (Some(rho_o), Some(e_o)) = (&o[1], &o[2]) {
                    let pre_mass = rho_o.get(c) * pre_m;
                    let post_mass = pre_mass + fl.mass[lo] - fl.mass[hi];
                    let post_energy = e_o.get(c) * pre_mass + fl.energy[lo] - fl.energy[hi];
                    // An emptied material keeps zero state; anything else (including NaN or a
                    // negative mass) is passed on unchanged for the health check to report.
                    if post_mass == 0.0 {
                        rho_o.set(c, 0.0);
                        e_o.set(c, 0.0);
                    } else {
                        rho_o.set(c, post_mass / post_m);
                        e_o.set(c, post_energy / post_mass);
                    }
                    total += post_mass;
                }
                if multi {
                    o[0].as_ref().unwrap().set(c, if post_m > 0.0 { post_m / post[c] } else { 0.0 });
                }
            }
            mass_o.set(c, total);
        });
    });
}
