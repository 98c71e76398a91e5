//! PdV kernel: the cell volume change of the Lagrangian phase and the work it does.
//!
//! Mixed-cell closure: equal volumetric strain. Every material in a cell, void included,
//! changes volume by the cell's fraction, and does work with its own pressure:
//! de_m = -p_m dV_m / M_m - W_q / M, where W_q = sum_d q_d dV_d is the viscous work shared by
//! mass. Summed over materials this is -(p dV + W_q) with p = sum f_m p_m, exactly the work of
//! the nodal forces in `accelerate`: total energy is conserved to round-off. A cell that holds
//! void transmits no tension unless the material has its own tension limit (HJC;
//! `materials::eos_in_cell`), and after the corrector the solids in
//! it relax against the void (`relax_against_void`): a free surface is neither stretched nor
//! squeezed by the cell it sits in.
//!
//! The predictor advances to the half step with the old velocities and stores each material's
//! half-step pressure (`MaterialFields::half_pressure`); the corrector advances the full step
//! with the time-centred volume fluxes and exactly those pressures, so the work matches the
//! forces whatever the kernels in between (strength: deviatoric work, HJC damage) change.

use super::{face_area, face_velocity, interior_plane};
use crate::fields::MaterialFields;
use crate::materials::{History, MAX_MATERIALS, Model, eos_in_cell};
use crate::mesh::Grid;
use crate::par::{Out, for_planes};

/// Volume change per direction over `dt/2` from the old node velocities.
#[inline(always)]
fn half_step_dv(grid: &Grid, dt: f64, vel0: &[Vec<f64>; 3], i: usize, j: usize, k: usize) -> [f64; 3] {
    let h = 0.5 * dt;
    let dv = |d: usize, ip: usize, jp: usize, kp: usize| {
        h * face_area(grid, d, i, j, k) * face_velocity(grid, &vel0[d], d, ip, jp, kp)
            - h * face_area(grid, d, i, j, k) * face_velocity(grid, &vel0[d], d, i, j, k)
    };
    [dv(0, i + 1, j, k), dv(1, i, j + 1, k), dv(2, i, j, k + 1)]
}

/// Specific energy change of a material doing work with its own pressure `p_m` over its
/// volume change `dvm` (mass `mm`), plus its share by mass of the viscous work `wq`.
#[inline(always)]
fn work(p_m: f64, dvm: f64, mm: f64, mass: f64, wq: f64) -> f64 {
    -p_m * dvm / mm - wq / mass
}

/// Half-step pressure of one material, limited to `floor` (`materials::Floors`).
#[inline(always)]
fn half_pressure(
    model: &Model,
    rho: f64,
    sie: f64,
    hist: History,
    f: f64,
    v: f64,
    dvm: f64,
    mass: f64,
    wq: f64,
    floor: f64,
) -> f64 {
    let (p, _) = eos_in_cell(model, rho, sie, hist, floor);
    let mm = f * rho * v;
    let e = sie + work(p, dvm, mm, mass, wq);
    let rho_h = mm / (f * v + dvm);
    eos_in_cell(model, rho_h, e, hist, floor).0
}

#[inline(always)]
fn occupied_at(occupied: &[f64], c: usize) -> f64 {
    if occupied.is_empty() { 0.0 } else { occupied[c] }
}

/// Shares of the cell's volume change taken by each material, and the factor from the
/// materials' pressures f_m p_m to the cell pressure. Without a rigid projectile in the cell:
/// equal volumetric strain (share = f, factor 1). With the projectile occupying `occ` of the
/// cell and the target filling the rest (a fraction `free`, no free void): the body's part is
/// rigid, so the target takes the whole volume change, share = f / free, and carries its
/// pressure over the whole cell, factor 1 / free (the projectile's surface transmits it): the
/// work sum p_m dV_m is again exactly the cell's p dV. Cells with free void keep equal strain.
#[inline(always)]
fn strain_shares(nm: usize, f: &[f64; MAX_MATERIALS], voids: &[bool], occ: f64) -> ([f64; MAX_MATERIALS], f64) {
    if occ <= 0.0 {
        return (*f, 1.0);
    }
    let (mut free, mut free_void) = (0.0, 0.0);
    for m in 0..nm {
        if voids[m] {
            free_void += (f[m] - occ).max(0.0);
        } else {
            free += f[m];
        }
    }
    free += free_void;
    let mut share = *f;
    // Only a cell where the target fills the rest (no free void beyond 1% of it) gets the rigid
    // treatment: with free void or only dust of target, the target's pressure would otherwise be
    // spread over the whole cell and push its dust nodes with the force of a full cell. Nor
    // does target embedded in the body beyond twice the room it leaves (1 - occ): in a cell the
    // body fills, 1.1% of concrete took the whole cell's volume change and carried its pressure
    // 90 times over, and a node next to it was thrown at 1.4e6 m/s (rc-slab, 14 mm, 0.52 ms).
    let target = free - free_void;
    if free < 0.01 || free_void > 0.01 * free || target > 2.0 * (1.0 - occ) {
        return (share, 1.0);
    }
    for m in 0..nm {
        share[m] = if voids[m] { (f[m] - occ).max(0.0) / free } else { f[m] / free };
    }
    (share, 1.0 / free)
}

/// Predictor: writes the half-step pressure of every material (kept for the corrector) and the
/// mixture's, the pressure the forces use, for the interior cells.
pub fn predict(
    grid: &Grid,
    dt: f64,
    models: &[Model],
    mats: &mut [MaterialFields],
    occupied: &[f64],
    vel0: &[Vec<f64>; 3],
    q: &[Vec<f64>; 3],
    pressure: &mut [f64],
) {
    let p_out = Out::new(pressure);
    let nm = mats.len();
    let mut voids = Vec::new();
    let mut vfs: Vec<&[f64]> = Vec::new();
    let mut dens: Vec<&[f64]> = Vec::new();
    let mut sies: Vec<&[f64]> = Vec::new();
    let mut hists = Vec::new();
    let mut halves = Vec::new();
    let mut floors = Vec::new();
    for (model, mf) in models.iter().zip(mats.iter_mut()) {
        floors.push(crate::materials::Floors::of(model, mf));
        let MaterialFields { vf, density, sie, extra, half_pressure, .. } = mf;
        voids.push(density.is_empty());
        vfs.push(vf);
        dens.push(density);
        sies.push(sie);
        hists.push(crate::fields::history_slices(extra));
        halves.push(Out::opt(half_pressure));
    }
    for_planes(grid.irange(2), |k| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let v = grid.volume(i, j, k);
            let mut f = [0.0; MAX_MATERIALS];
            let mut mass = 0.0;
            for m in 0..nm {
                f[m] = if vfs[m].is_empty() { 1.0 } else { vfs[m][c] };
                if !voids[m] {
                    mass += f[m] * dens[m][c] * v;
                }
            }
            if mass <= 0.0 {
                p_out.set(c, 0.0);
                return;
            }
            let dv = half_step_dv(grid, dt, vel0, i, j, k);
            let dvt = dv[0] + dv[1] + dv[2];
            let wq = q[0][c] * dv[0] + q[1][c] * dv[1] + q[2][c] * dv[2];
            let occ = occupied_at(occupied, c);
            let free: f64 = (0..nm).filter(|&m| voids[m]).map(|m| f[m]).sum::<f64>() - occ;
            let (share, factor) = strain_shares(nm, &f, &voids, occ);
            let mut p = 0.0;
            for m in 0..nm {
                if voids[m] || f[m] <= 0.0 {
                    continue;
                }
                let hist = hists[m].map_or((0.0, 0.0), |(a, b)| (a[c], b[c]));
                // material m changes volume by its share of dV (equal strain without a projectile)
                let pm = half_pressure(
                    &models[m],
                    dens[m][c],
                    sies[m][c],
                    hist,
                    f[m],
                    v,
                    share[m] * dvt,
                    mass,
                    wq,
                    floors[m].at(free),
                );
                halves[m].as_ref().unwrap().set(c, pm);
                p += factor * f[m] * pm;
            }
            p_out.set(c, p);
        });
    });
}

/// Corrector: advances every material's density, energy and volume fraction over the full step.
pub fn correct(
    grid: &Grid,
    mats: &mut [MaterialFields],
    occupied: &[f64],
    vol_flux: &[Vec<f64>; 3],
    q: &[Vec<f64>; 3],
) {
    let s = grid.nstride();
    let nm = mats.len();
    // Each task reads and writes only its own cells, through the write views.
    let mut dens = Vec::new();
    let mut sies = Vec::new();
    let mut vfs = Vec::new();
    let mut voids = Vec::new();
    let mut halves: Vec<&[f64]> = Vec::new();
    for mf in mats.iter_mut() {
        let MaterialFields { vf, density, sie, half_pressure, .. } = mf;
        voids.push(density.is_empty());
        vfs.push(Out::opt(vf));
        dens.push(Out::opt(density));
        sies.push(Out::opt(sie));
        halves.push(half_pressure);
    }
    for_planes(grid.irange(2), |k| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let n = grid.n(i, j, k);
            let v = grid.volume(i, j, k);
            let mut f = [0.0; MAX_MATERIALS];
            let mut mass = 0.0;
            for m in 0..nm {
                f[m] = vfs[m].as_ref().map_or(1.0, |o| o.get(c));
                if !voids[m] {
                    mass += f[m] * dens[m].as_ref().unwrap().get(c) * v;
                }
            }
            if mass <= 0.0 {
                return;
            }
            let dv = [
                vol_flux[0][n + s[0]] - vol_flux[0][n],
                vol_flux[1][n + s[1]] - vol_flux[1][n],
                vol_flux[2][n + s[2]] - vol_flux[2][n],
            ];
            let dvt = dv[0] + dv[1] + dv[2];
            let wq = q[0][c] * dv[0] + q[1][c] * dv[1] + q[2][c] * dv[2];
            let (share, _) = strain_shares(nm, &f, &voids, occupied_at(occupied, c));
            for m in 0..nm {
                if f[m] <= 0.0 {
                    continue;
                }
                // material m changes volume by its share of dV (equal strain without a projectile)
                let dvm = share[m] * dvt;
                if let Some(vo) = &vfs[m] {
                    vo.set(c, (f[m] * v + dvm) / (v + dvt));
                }
                if voids[m] {
                    continue;
                }
                let (d_o, e_o) = (dens[m].as_ref().unwrap(), sies[m].as_ref().unwrap());
                let (rho, e) = (d_o.get(c), e_o.get(c));
                let p_half = halves[m][c];
                let mm = f[m] * rho * v;
                e_o.set(c, e + work(p_half, dvm, mm, mass, wq));
                d_o.set(c, mm / (f[m] * v + dvm));
            }
        });
    });
}

/// Free-surface relaxation: in every cell that holds void, each solid (Mie-Grueneisen or HJC)
/// material takes (or gives back) void volume until its pressure is zero, as far as the void
/// allows, at constant specific energy (expansion into vacuum does no work). Giving back (opening
/// void) needs a free surface: HJC only once fully damaged, Mie-Grueneisen only where the free
/// void exceeds a trace (`materials::VF_SURFACE`). Fractions, densities change;
/// mass and energy do not, so conservation is untouched.
pub fn relax_against_void(
    grid: &Grid,
    models: &[Model],
    mats: &mut [MaterialFields],
    occupied: &[f64],
    vol_flux: &[Vec<f64>; 3],
) {
    let Some(void) = mats.iter().position(|m| m.is_void()) else { return };
    if !models.iter().any(|m| matches!(m, Model::MieGruneisen(_) | Model::Hjc(_))) || mats[void].vf.is_empty() {
        return;
    }
    let s = grid.nstride();
    let nm = mats.len();
    let mut vfs = Vec::new();
    let mut dens = Vec::new();
    let mut sies: Vec<Option<&[f64]>> = Vec::new();
    let mut hists = Vec::new();
    for mf in mats.iter_mut() {
        let MaterialFields { vf, density, sie, extra, .. } = mf;
        vfs.push(Out::new(vf));
        dens.push(Out::opt(density));
        sies.push(if sie.is_empty() { None } else { Some(&sie[..]) });
        hists.push(crate::fields::history_slices(extra));
    }
    for_planes(grid.irange(2), |k| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            // the rigid projectile's share of the void is not free surface: nothing relaxes
            // into it, but a material expanded against the body gives its extra volume back
            // (a remap residue in a cell the body fills stayed expanded a million times
            // and collapsed the time step, rc-slab at 14 mm)
            let occ = occupied_at(occupied, c);
            let fv = vfs[void].get(c);
            if fv <= 0.0 {
                return;
            }
            let n = grid.n(i, j, k);
            let dvt = (vol_flux[0][n + s[0]] - vol_flux[0][n])
                + (vol_flux[1][n + s[1]] - vol_flux[1][n])
                + (vol_flux[2][n + s[2]] - vol_flux[2][n]);
            let vc = grid.volume(i, j, k) + dvt;
            if !(vc > 0.0) {
                return; // an inverted cell is the health check's to report
            }
            let mut v_void = (fv - occ).max(0.0) * vc;
            for m in 0..nm {
                if !matches!(models[m], Model::MieGruneisen(_) | Model::Hjc(_)) {
                    continue;
                }
                let f = vfs[m].get(c);
                if f <= 0.0 {
                    continue;
                }
                let d = dens[m].as_ref().unwrap();
                let (rho, e) = (d.get(c), sies[m].unwrap()[c]);
                let (rho0, may_open) = match &models[m] {
                    // a solid opens void only at a free surface, not at a trace of void
                    Model::MieGruneisen(mg) => {
                        (zero_pressure_density(mg, rho, e), crate::materials::free_surface(fv, occ))
                    }
                    // concrete opens void only once it has failed (D = 1: no tensile strength);
                    // before that it carries its tension (up to T(1 - D)) like the cell's interior
                    Model::Hjc(h) => {
                        let (mu_max, damage) = hists[m].map_or((0.0, 0.0), |(a, b)| (a[c], b[c]));
                        (h.zero_pressure_density(mu_max), damage >= 1.0)
                    }
                    _ => unreachable!(),
                };
                let vm = f * vc;
                let mass = rho * vm;
                // giving back void (dv < 0: the material is expanded below its zero-pressure
                // density, so its pressure is already zero and closing the gap does no work)
                // goes all the way: limited to half the volume per step, a cancellation residue
                // of the remap (1e-12 of a cell's mass) stayed expanded a hundred million
                // times, and its elastic wave speed sqrt(4G / 3 rho) took the time step to
                // 2.5e-10 s (rc-slab at 14 mm, 0.75 ms)
                let dv = (mass / rho0 - vm).min(v_void).max(if may_open { -vm } else { 0.0 });
                if dv == 0.0 {
                    continue;
                }
                v_void -= dv;
                vfs[m].set(c, (vm + dv) / vc);
                d.set(c, mass / (vm + dv));
            }
            vfs[void].set(c, v_void.max(0.0) / vc + occ.min(fv));
        });
    });
}

/// True for a material that takes part in the pressure relaxation: it has an EOS whose pressure
/// follows its density and energy alone (ideal gas, Mie-Grueneisen), and it is advected (not
/// carried by rebar particles, whose own state sets it). HJC is left out: its pressure follows
/// the compaction history, and compacting concrete to meet a neighbour's pressure would be an
/// irreversible crush that the EOS path did not record.
fn relaxes(model: &Model, mf: &MaterialFields) -> bool {
    !mf.carried && matches!(model, Model::IdealGas { .. } | Model::MieGruneisen(_))
}

/// True if the scene can have a cell that [`relax_pressures`] acts on.
pub fn relaxation_applies(models: &[Model], mats: &[MaterialFields]) -> bool {
    models.iter().zip(mats).filter(|(m, f)| relaxes(m, f)).count() >= 2
}

/// Iterations of the pressure relaxation per cell and cycle.
const RELAX_ITERATIONS: usize = 4;
/// Largest share of its volume a material gives up or takes in one relaxation iteration.
const RELAX_STEP: f64 = 0.25;

/// Pressure relaxation (control `pressure_relaxation`, default on; docs/DESIGN.md, "Mixed
/// cells"): after the corrector, in every cell that holds two or more relaxing materials (see
/// [`relaxes`]) and no free void, no rigid projectile and no other material, the materials
/// exchange volume until their pressures agree. Each iteration linearises every pressure,
/// dp_m = -B_m dV_m / V_m with the bulk modulus B_m = rho_m c_m^2, and gives material m the
/// volume dV_m = (V_m / B_m)(p_m - P) with P = sum (V_m / B_m) p_m / sum (V_m / B_m), so that the
/// dV_m sum to zero (the cell's volume is kept), scaled so that no material changes volume by
/// more than a quarter. Each material does the work -P dV_m at the common pressure P, so the
/// energies change by amounts that sum to zero (total energy is kept to round-off) and a
/// material brought to a lower pressure is heated (the exchange is irreversible, as the
/// equilibration it stands for). Mass is untouched. Without it the equal-strain closure of the
/// Lagrangian phase squeezes a stiff gas in a cell shared with a soft one as much as the soft
/// one and the excess stays trapped: a two-gas contact lagged 1.7 cells (issue 3's tube).
pub fn relax_pressures(grid: &Grid, models: &[Model], mats: &mut [MaterialFields], vol_flux: &[Vec<f64>; 3]) {
    let nm = mats.len();
    let s = grid.nstride();
    let mut roles = Vec::new();
    let mut vfs = Vec::new();
    let mut dens = Vec::new();
    let mut sies = Vec::new();
    let mut floors = Vec::new();
    for (model, mf) in models.iter().zip(mats.iter_mut()) {
        roles.push(relaxes(model, mf));
        floors.push(crate::materials::Floors::of(model, mf).full());
        let MaterialFields { vf, density, sie, .. } = mf;
        vfs.push(Out::opt(vf));
        dens.push(Out::opt(density));
        sies.push(Out::opt(sie));
    }
    for_planes(grid.irange(2), |k| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let mut f = [0.0; MAX_MATERIALS];
            let mut present = 0;
            for m in 0..nm {
                f[m] = vfs[m].as_ref().map_or(1.0, |o| o.get(c));
                if f[m] > 0.0 {
                    if !roles[m] {
                        return; // void, concrete, a carried bar or (with vf) a projectile's void
                    }
                    present += 1;
                }
            }
            if present < 2 {
                return;
            }
            let n = grid.n(i, j, k);
            let vc = grid.volume(i, j, k)
                + (vol_flux[0][n + s[0]] - vol_flux[0][n])
                + (vol_flux[1][n + s[1]] - vol_flux[1][n])
                + (vol_flux[2][n + s[2]] - vol_flux[2][n]);
            if !(vc > 0.0) {
                return; // an inverted cell is the health check's to report
            }
            let mut vol = [0.0; MAX_MATERIALS];
            let mut mass = [0.0; MAX_MATERIALS];
            let mut rho = [0.0; MAX_MATERIALS];
            let mut e = [0.0; MAX_MATERIALS];
            for m in (0..nm).filter(|&m| f[m] > 0.0) {
                rho[m] = dens[m].as_ref().unwrap().get(c);
                e[m] = sies[m].as_ref().unwrap().get(c);
                vol[m] = f[m] * vc;
                mass[m] = rho[m] * vol[m];
            }
            let mut changed = false;
            for _ in 0..RELAX_ITERATIONS {
                let mut p = [0.0; MAX_MATERIALS];
                let mut w = [0.0; MAX_MATERIALS];
                let (mut sw, mut swp) = (0.0, 0.0);
                for m in (0..nm).filter(|&m| f[m] > 0.0) {
                    let (pm, c2) = eos_in_cell(&models[m], rho[m], e[m], (0.0, 0.0), floors[m]);
                    let b = rho[m] * c2;
                    if !(b > 0.0 && pm.is_finite()) {
                        return; // a state the health check reports; nothing to linearise
                    }
                    p[m] = pm;
                    w[m] = vol[m] / b;
                    sw += w[m];
                    swp += w[m] * pm;
                }
                let pc = swp / sw;
                let mut scale: f64 = 1.0;
                let mut spread: f64 = 0.0;
                for m in (0..nm).filter(|&m| f[m] > 0.0) {
                    let dv = w[m] * (p[m] - pc);
                    spread = spread.max((p[m] - pc).abs());
                    if dv.abs() > RELAX_STEP * vol[m] {
                        scale = scale.min(RELAX_STEP * vol[m] / dv.abs());
                    }
                }
                if spread <= 1e-9 * pc.abs().max(1e-300) {
                    break;
                }
                for m in (0..nm).filter(|&m| f[m] > 0.0) {
                    let dv = scale * w[m] * (p[m] - pc);
                    vol[m] += dv;
                    e[m] -= pc * dv / mass[m];
                    rho[m] = mass[m] / vol[m];
                }
                changed = true;
            }
            if !changed {
                return;
            }
            for m in (0..nm).filter(|&m| f[m] > 0.0) {
                vfs[m].as_ref().unwrap().set(c, vol[m] / vc);
                dens[m].as_ref().unwrap().set(c, rho[m]);
                sies[m].as_ref().unwrap().set(c, e[m]);
            }
        });
    });
}

/// Density at which a Mie-Grueneisen material has zero pressure at specific energy `e`
/// (Newton from the current density; a few iterations suffice near the reference state).
fn zero_pressure_density(mg: &crate::materials::MieGruneisen, rho: f64, e: f64) -> f64 {
    let mut r = rho;
    for _ in 0..8 {
        let (p, _) = mg.eval(r, e);
        let h = 1e-7 * mg.rho0;
        let dp = (mg.eval(r + h, e).0 - mg.eval(r - h, e).0) / (2.0 * h);
        if !(dp > 0.0) {
            break;
        }
        let next = (r - p / dp).clamp(0.5 * mg.rho0, 2.0 * mg.rho0);
        if (next - r).abs() <= 1e-12 * r {
            r = next;
            break;
        }
        r = next;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::{MAX_MATERIALS, strain_shares};

    fn fractions(target: f64) -> [f64; MAX_MATERIALS] {
        let mut f = [0.0; MAX_MATERIALS];
        f[0] = target;
        f[1] = 1.0 - target;
        f
    }

    /// A cut cell whose target fills the room the body leaves takes the cell's whole volume
    /// change in the target (rigid body), with the pressure carried over the whole cell.
    #[test]
    fn cut_cell_filled_by_target_is_rigid() {
        let (share, factor) = strain_shares(2, &fractions(0.5), &[false, true], 0.5);
        assert_eq!((share[0], share[1], factor), (1.0, 0.0, 2.0));
    }

    /// Target embedded in a cell the body fills (no room left) keeps equal strain: the rigid
    /// rule would make 1.1% of concrete take the whole cell's volume change, 90 times over.
    #[test]
    fn target_embedded_in_a_full_body_cell_keeps_equal_strain() {
        let f = fractions(0.011);
        let (share, factor) = strain_shares(2, &f, &[false, true], 1.0);
        assert_eq!((share[0], share[1], factor), (f[0], f[1], 1.0));
        // up to twice the room, still rigid (the exclusion lags the body by a step)
        let (_, factor) = strain_shares(2, &fractions(0.15), &[false, true], 0.9);
        assert!((factor - 1.0 / 0.15).abs() < 1e-12, "{factor}");
    }
}
