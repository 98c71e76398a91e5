//! Structure-of-arrays state of the local box. Per-material arrays exist only for declared
//! materials (void has a volume fraction only); volume fractions exist only when a scene has
//! more than one material. Work arrays of the remap are allocated once and reused every step.

use crate::error::{CelError, Result, Status};
use crate::materials::Material;
use crate::mesh::Grid;

/// State arrays of one material (cell-centred, padded).
#[derive(Clone, Debug, Default)]
pub struct MaterialFields {
    /// Volume fraction; empty when the scene has a single material (implicitly 1).
    pub vf: Vec<f64>,
    /// Material density (mass / material volume), kg/m^3; empty for void.
    pub density: Vec<f64>,
    /// Specific internal energy, J/kg; empty for void.
    pub sie: Vec<f64>,
    /// Mass-specific quantities remapped with the material, only for materials with strength:
    /// deviatoric stress s_xx, s_yy, s_zz, s_xy, s_yz, s_zx (Pa) and equivalent plastic strain
    /// (see `kernels::strength` for the indices); HJC adds mu_max and damage.
    pub extra: Vec<Vec<f64>>,
    /// Work array of the Lagrangian phase: the material's half-step pressure (Pa) from the PdV
    /// predictor, which the corrector's work uses, so the work matches the forces whatever the
    /// kernels between them change. It lives in the material's mass face flux
    /// (`Fields::swap_pressure_loan`), so it is empty outside the Lagrangian phase (and for void).
    pub half_pressure: Vec<f64>,
    /// Carried by rebar particles (`kernels::particles`): not advected, its cell state written
    /// from the particles every step, and its pressure keeps tension in cells with void (the
    /// particles' own density sets it, so no remnant can be stretched without limit).
    pub carried: bool,
    /// Lowest pressure of a carried material (its tension limit), Pa; unused otherwise.
    pub tension_floor: f64,
}

impl MaterialFields {
    /// The state arrays the remap carries (fraction, density, energy, extras), allocated or not.
    pub fn arrays_mut(&mut self) -> impl Iterator<Item = &mut Vec<f64>> {
        [&mut self.vf, &mut self.density, &mut self.sie].into_iter().chain(self.extra.iter_mut())
    }
    /// Volume fraction at `c` (1 for a single-material scene).
    #[inline(always)]
    pub fn vf_at(&self, c: usize) -> f64 {
        if self.vf.is_empty() { 1.0 } else { self.vf[c] }
    }
    /// History the pressure depends on at `c`: (mu_max, damage) for HJC, zeros otherwise.
    #[inline(always)]
    pub fn history(&self, c: usize) -> crate::materials::History {
        history_slices(&self.extra).map_or((0.0, 0.0), |(a, b)| (a[c], b[c]))
    }
    /// True for void (no density array).
    #[inline(always)]
    pub fn is_void(&self) -> bool {
        self.density.is_empty()
    }
}

/// The (mu_max, damage) arrays among a material's `extra` quantities (HJC only; None otherwise).
pub fn history_slices(extra: &[Vec<f64>]) -> Option<(&[f64], &[f64])> {
    use crate::kernels::strength::{DAMAGE, MU_MAX};
    (extra.len() > DAMAGE).then(|| (&extra[MU_MAX][..], &extra[DAMAGE][..]))
}

/// Remap work arrays for one material and the current sweep direction (face arrays).
#[derive(Clone, Debug, Default)]
pub struct MaterialFlux {
    /// Material volume through each face (m^3); empty for a single-material scene.
    pub volume: Vec<f64>,
    /// Material mass through each face (kg); empty for void.
    pub mass: Vec<f64>,
    /// Internal energy through each face (J); empty for void.
    pub energy: Vec<f64>,
    /// Fluxes of the `extra` quantities (quantity times mass).
    pub extra: Vec<Vec<f64>>,
}

/// All fields of a simulation's local box.
#[derive(Clone, Debug, Default)]
pub struct Fields {
    /// Per-material state, in declaration order.
    pub mats: Vec<MaterialFields>,
    /// Mixture density sum(f rho), kg/m^3 (cell).
    pub density: Vec<f64>,
    /// Mixture pressure sum(f p), Pa (cell).
    pub pressure: Vec<f64>,
    /// Mixture sound speed, m/s (cell).
    pub sound_speed: Vec<f64>,
    /// Mixture deviatoric stress sum(f s) (xx, yy, zz, xy, yz, zx), Pa; empty without strength.
    pub stress: Vec<Vec<f64>>,
    /// Artificial viscosity acting on the x, y, z faces, Pa (cell).
    pub viscosity: [Vec<f64>; 3],
    /// Node velocity at the start of the step, m/s.
    pub velocity0: [Vec<f64>; 3],
    /// Node velocity at the end of the Lagrangian phase / after remap, m/s.
    pub velocity1: [Vec<f64>; 3],
    /// Volume swept through each x, y, z face in the Lagrangian phase, m^3.
    pub volume_flux: [Vec<f64>; 3],
    /// Remap work: cell volume before / after the current sweep, m^3.
    pub pre_volume: Vec<f64>,
    /// See `pre_volume`.
    pub post_volume: Vec<f64>,
    /// Remap work: cell mass after the current sweep, kg.
    pub cell_mass: Vec<f64>,
    /// Remap work: total mass through each face of the current sweep direction, kg.
    pub mass_flux: Vec<f64>,
    /// Remap work: per-material face fluxes of the current sweep direction.
    pub mat_flux: Vec<MaterialFlux>,
    /// Remap work: node-centred mass flux between node i and i+1 (current direction), kg.
    pub node_flux: Vec<f64>,
    /// Remap work: node mass before / after the current sweep, kg.
    pub node_mass_pre: Vec<f64>,
    /// See `node_mass_pre`.
    pub node_mass_post: Vec<f64>,
    /// Remap work: momentum flux per component between nodes, kg m/s.
    pub momentum_flux: [Vec<f64>; 3],
    /// Remap work: kinetic energy flux between nodes, J.
    pub kinetic_flux: Vec<f64>,
    /// Remap work: kinetic energy lost by the momentum remap at each node per unit of its
    /// post-sweep mass, J/kg (0 where that mass is 0).
    pub kinetic_defect: Vec<f64>,
    /// How many of the momentum remap's 8 work arrays (`momentum_work` order) live in the
    /// strength materials' extra-quantity face fluxes (`swap_momentum_loan`); those are not
    /// allocated on their own.
    pub momentum_lent: usize,
    /// True when the remap's cell work arrays (pre/post volume, cell mass) live in the mixture
    /// stress arrays (`swap_cell_loan`); then they are not allocated on their own.
    pub cells_lent: bool,
    /// How many of the remap's arrays (`remap_loan_parts` order) live, while it runs, in arrays
    /// it does not read (`swap_remap_loan`); those are not allocated on their own.
    pub remap_lent: usize,
    /// Lengths of a cell and of a node (or face) array of this box.
    pub lens: (usize, usize),
}

/// Number of momentum-remap work arrays (`Fields::swap_momentum_loan`).
const MOMENTUM_WORK: usize = 8;
/// Number of remap cell work arrays (`Fields::swap_cell_loan`).
const CELL_WORK: usize = 3;

/// Arrays that are dead while the remap runs and hold its work then (`Fields::swap_remap_loan`):
/// the start-of-step velocities (3), the mixture pressure and sound speed, the three
/// viscosities, and the mixture stress arrays the cell loan leaves.
fn remap_hosts(materials: &[Material]) -> usize {
    let strength = materials.iter().any(|m| m.has_strength());
    3 + 2 + 3 + if strength { 6 - CELL_WORK } else { 0 }
}

/// The remap's own arrays that can live in `remap_hosts` (all but each material's mass face
/// flux, which holds the half-step pressure outside the remap): the total mass flux, each
/// material's volume, energy and extra-quantity face fluxes, and the momentum and cell work
/// arrays the other loans do not hold.
fn remap_tenants(materials: &[Material]) -> usize {
    let multi = materials.len() > 1;
    let strength = materials.iter().any(|m| m.has_strength());
    let per: usize = materials
        .iter()
        .map(|m| usize::from(multi) + usize::from(!m.is_void()) + if m.has_strength() { m.extra_count() } else { 0 })
        .sum();
    1 + per + (MOMENTUM_WORK - momentum_lendable(materials)) + if strength { 0 } else { CELL_WORK }
}

/// How many momentum-remap work arrays the extra-quantity face fluxes of these materials hold.
fn momentum_lendable(materials: &[Material]) -> usize {
    let donors: usize = materials.iter().filter(|m| m.has_strength()).map(Material::extra_count).sum();
    donors.min(MOMENTUM_WORK)
}

/// Bytes one cell costs for a scene with these materials (used before allocating).
pub fn bytes_per_cell(materials: &[Material]) -> usize {
    let multi = materials.len() > 1;
    let mut per = 0usize;
    for m in materials {
        let state = if m.is_void() { 0 } else { 2 } + m.extra_count();
        let vf = usize::from(multi);
        // state + face fluxes (the half-step pressure lives in the mass flux,
        // `Fields::swap_pressure_loan`)
        per += (state + vf) * 2;
    }
    // cell: density, pressure, sound speed, 3 viscosity, pre/post volume, cell mass = 9
    // node/face: 6 velocity, 3 volume flux, mass flux, node flux, 2 node mass, 3 momentum flux,
    // kinetic flux, kinetic defect = 18
    let strength = materials.iter().any(|m| m.has_strength());
    let stress = if strength { 6 } else { 0 };
    // the remap's work arrays that live in arrays dead during it (`Fields::swap_*_loan`)
    let lent = momentum_lendable(materials) + if strength { CELL_WORK } else { 0 };
    let remap = remap_hosts(materials).min(remap_tenants(materials));
    (per + 9 + 18 + stress - lent - remap) * std::mem::size_of::<f64>()
}

fn alloc(n: usize, what: &str) -> Result<Vec<f64>> {
    let mut v: Vec<f64> = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        CelError::new(Status::ErrMemory, format!("cannot allocate {what}: {n} doubles ({} MiB)", (n * 8) >> 20))
    })?;
    v.resize(n, 0.0);
    Ok(v)
}

impl Fields {
    /// Allocates every array the scene needs, fallibly.
    pub fn allocate(grid: &Grid, materials: &[Material]) -> Result<Fields> {
        let nc = grid.cell_len();
        let nn = grid.node_len();
        let multi = materials.len() > 1;
        let mut f = Fields { lens: (nc, nn), ..Fields::default() };
        // the remap's own arrays (`remap_loan_parts`) are allocated below, those not lent
        for m in materials {
            let mut mf = MaterialFields::default();
            let mut fl = MaterialFlux::default();
            if multi {
                mf.vf = alloc(nc, "volume fraction")?;
            }
            if !m.is_void() {
                mf.density = alloc(nc, "density")?;
                mf.sie = alloc(nc, "internal energy")?;
                fl.mass = alloc(nn, "mass flux")?;
            }
            if m.has_strength() {
                for _ in 0..m.extra_count() {
                    mf.extra.push(alloc(nc, "stress")?);
                    fl.extra.push(Vec::new());
                }
            }
            f.mats.push(mf);
            f.mat_flux.push(fl);
        }
        if materials.iter().any(|m| m.has_strength()) {
            for _ in 0..6 {
                f.stress.push(alloc(nc, "stress")?);
            }
        }
        f.density = alloc(nc, "density")?;
        f.pressure = alloc(nc, "pressure")?;
        f.sound_speed = alloc(nc, "sound speed")?;
        for d in 0..3 {
            f.viscosity[d] = alloc(nc, "viscosity")?;
            f.velocity0[d] = alloc(nn, "velocity")?;
            f.velocity1[d] = alloc(nn, "velocity")?;
            f.volume_flux[d] = alloc(nn, "volume flux")?;
        }
        f.cells_lent = !f.stress.is_empty();
        f.momentum_lent = momentum_lendable(materials);
        f.remap_lent = remap_hosts(materials).min(remap_tenants(materials));
        let lent = f.remap_lent;
        let (hosts, tenants) = f.remap_loan_parts();
        for (h, _) in hosts.take(lent) {
            // a host holds a face array while lent (`swap_remap_loan`)
            h.try_reserve_exact(nn - h.len()).map_err(|_| {
                CelError::new(
                    Status::ErrMemory,
                    format!("cannot allocate remap work: {nn} doubles ({} MiB)", (nn * 8) >> 20),
                )
            })?;
        }
        for (t, node) in tenants.skip(lent) {
            *t = alloc(if node { nn } else { nc }, "remap work")?;
        }
        Ok(f)
    }

    /// The arrays of `swap_remap_loan`: the hosts (dead while the remap runs) and the remap's
    /// own arrays that can live in them, each with `true` for a node (or face) array and
    /// `false` for a cell array. The order is fixed; the first `remap_lent` pairs are lent.
    #[allow(clippy::type_complexity)]
    fn remap_loan_parts(
        &mut self,
    ) -> (impl Iterator<Item = (&mut Vec<f64>, bool)>, impl Iterator<Item = (&mut Vec<f64>, bool)>) {
        let Fields {
            mats,
            pressure,
            sound_speed,
            stress,
            viscosity,
            velocity0,
            mass_flux,
            mat_flux,
            node_flux,
            node_mass_pre,
            node_mass_post,
            momentum_flux: [m0, m1, m2],
            kinetic_flux,
            kinetic_defect,
            pre_volume,
            post_volume,
            cell_mass,
            momentum_lent,
            cells_lent,
            ..
        } = self;
        // the cell loan holds the first stress arrays
        let stress_free = if *cells_lent { CELL_WORK } else { 0 };
        let hosts = velocity0.iter_mut().map(|v| (v, true)).chain(
            [pressure, sound_speed]
                .into_iter()
                .chain(viscosity.iter_mut())
                .chain(stress.iter_mut().skip(stress_free))
                .map(|v| (v, false)),
        );
        let multi = mats.len() > 1;
        // each material's mass flux stays: it holds the half-step pressure outside the remap
        let fluxes = mats.iter().zip(mat_flux.iter_mut()).flat_map(move |(m, fl)| {
            let MaterialFlux { volume, energy, extra, .. } = fl;
            multi.then_some(volume).into_iter().chain((!m.is_void()).then_some(energy)).chain(extra.iter_mut())
        });
        let momentum = [node_flux, node_mass_pre, node_mass_post, m0, m1, m2, kinetic_flux, kinetic_defect]
            .into_iter()
            .skip(*momentum_lent);
        let cells = [pre_volume, post_volume, cell_mass].into_iter().take(if *cells_lent { 0 } else { CELL_WORK });
        let tenants = std::iter::once(mass_flux)
            .chain(fluxes)
            .chain(momentum)
            .map(|v| (v, true))
            .chain(cells.map(|v| (v, false)));
        (hosts, tenants)
    }

    /// Lends the remap's own arrays (the first `remap_lent` of `remap_loan_parts`) the storage
    /// of arrays it does not read: the start-of-step velocities (the remap moves `velocity1`;
    /// the end of the cycle swaps them and the next Lagrangian phase writes it afresh), the
    /// mixture pressure and sound speed and the mixture stress the cell loan leaves (the end of
    /// the cycle's `update_eos` writes them afresh), and the viscosities (written afresh after
    /// it, `Solver::update_viscosity`). Its own inverse: the remap calls it before its first
    /// sweep and after its last. The storage takes the length of its current role (contents
    /// are dead in both; a host's capacity is a node array's, so no reallocation).
    pub fn swap_remap_loan(&mut self) {
        let (nc, nn) = self.lens;
        let len = |node: bool| if node { nn } else { nc };
        let lent = self.remap_lent;
        let (hosts, tenants) = self.remap_loan_parts();
        for ((h, host_node), (t, tenant_node)) in hosts.zip(tenants).take(lent) {
            std::mem::swap(h, t);
            if h.is_empty() {
                t.resize(len(tenant_node), 0.0);
            } else {
                h.resize(len(host_node), 0.0);
            }
        }
    }

    /// The momentum remap's work arrays (node flux, node mass before and after, the three
    /// momentum fluxes, the kinetic energy flux and defect), and the face fluxes beside them.
    fn momentum_work(&mut self) -> ([&mut Vec<f64>; MOMENTUM_WORK], &mut [MaterialFlux]) {
        let Fields {
            mat_flux,
            node_flux,
            node_mass_pre,
            node_mass_post,
            momentum_flux: [m0, m1, m2],
            kinetic_flux,
            kinetic_defect,
            ..
        } = self;
        ([node_flux, node_mass_pre, node_mass_post, m0, m1, m2, kinetic_flux, kinetic_defect], mat_flux)
    }

    /// Swaps the momentum remap's lent work arrays with the extra-quantity face fluxes that hold
    /// them (the first `momentum_lent`, in material and quantity order). It is its own inverse:
    /// the remap calls it after `advec_cell::update` (the last reader of those fluxes in a
    /// sweep) and again after the sweep's last reader of the momentum work; the next sweep's
    /// `advec_cell::fluxes` writes the fluxes afresh. Each kernel writes what it reads within
    /// the sweep, so nothing is carried from one use of the storage to the other. Swapping
    /// moves the vectors' pointers, not their contents.
    pub fn swap_momentum_loan(&mut self) {
        let lent = self.momentum_lent;
        let (work, mat_flux) = self.momentum_work();
        let donors = mat_flux.iter_mut().flat_map(|fl| fl.extra.iter_mut());
        for (w, d) in work.into_iter().zip(donors).take(lent) {
            std::mem::swap(w, d);
        }
    }

    /// Swaps each material's half-step pressure with its mass face flux (the mass flux arrays
    /// are node arrays, longer than a cell array). Its own inverse: the Lagrangian phase calls it
    /// before `pdv::predict`, which writes the half-step pressure, and after `pdv::correct`, its
    /// last reader; the remap writes the mass fluxes afresh in every sweep.
    pub fn swap_pressure_loan(&mut self) {
        for (mf, fl) in self.mats.iter_mut().zip(&mut self.mat_flux) {
            if !mf.is_void() {
                std::mem::swap(&mut mf.half_pressure, &mut fl.mass);
            }
        }
    }

    /// Swaps the remap's cell work arrays (pre/post volume, cell mass) with the first three
    /// mixture stress arrays when `cells_lent`. Its own inverse: the remap calls it before its
    /// first sweep and after its last. The mixture stress is dead in between (accelerate has
    /// read it; `update_eos` writes it afresh at the end of the cycle, before any reader).
    pub fn swap_cell_loan(&mut self) {
        if !self.cells_lent {
            return;
        }
        let [s0, s1, s2, ..] = &mut self.stress[..] else { unreachable!("six stress arrays") };
        std::mem::swap(&mut self.pre_volume, s0);
        std::mem::swap(&mut self.post_volume, s1);
        std::mem::swap(&mut self.cell_mass, s2);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::materials::Material;
    use crate::mesh::{Axis, Grid};

    /// Arrays a `Fields` holds between steps (none of them lent out), each counted once.
    fn arrays(f: &Fields) -> usize {
        let mut n = 0;
        let mut count = |v: &Vec<f64>| n += usize::from(!v.is_empty());
        for (m, fl) in f.mats.iter().zip(&f.mat_flux) {
            [&m.vf, &m.density, &m.sie, &m.half_pressure].into_iter().chain(&m.extra).for_each(&mut count);
            [&fl.volume, &fl.mass, &fl.energy].into_iter().chain(&fl.extra).for_each(&mut count);
        }
        f.stress.iter().for_each(&mut count);
        [
            &f.density,
            &f.pressure,
            &f.sound_speed,
            &f.pre_volume,
            &f.post_volume,
            &f.cell_mass,
            &f.mass_flux,
            &f.node_flux,
        ]
        .into_iter()
        .chain([&f.node_mass_pre, &f.node_mass_post, &f.kinetic_flux, &f.kinetic_defect])
        .chain(f.viscosity.iter().chain(&f.velocity0).chain(&f.velocity1).chain(&f.volume_flux).chain(&f.momentum_flux))
        .for_each(&mut count);
        n
    }

    /// `bytes_per_cell` (what the runner and the bench report) counts exactly the arrays that
    /// `allocate` makes, with the remap's and the Lagrangian phase's work arrays living in the
    /// arrays dead while they are used: a gas (8 hosts for 13 of the remap's arrays), the
    /// Forrestal scene (HJC and void: 9 extra fluxes hold all 8 momentum arrays, 11 hosts for
    /// 13), a steel bar in void (7 hold 7 of the 8, 11 hosts for 12).
    #[test]
    fn bytes_per_cell_counts_the_allocated_arrays() {
        let ax = Axis::uniform(0.0, 1.0, 4).unwrap();
        let g = Grid::new([&ax, &ax, &ax]);
        let gas = vec![Material::ideal_gas("gas", 1.4).unwrap()];
        let void = Material::void("void").unwrap();
        let forrestal = vec![crate::presets::material("hjc-23mpa", "concrete").unwrap(), void.clone()];
        let bar = vec![crate::presets::material("steel-42crmo4", "steel").unwrap(), void];
        let slab = vec![
            crate::presets::material("hjc-48mpa", "concrete").unwrap(),
            crate::presets::material("rebar-steel", "rebar").unwrap(),
            Material::void("void").unwrap(),
        ];
        for (mats, expected) in [(gas, 184), (forrestal, 296), (bar, 272), (slab, 456)] {
            let mut f = Fields::allocate(&g, &mats).unwrap();
            assert_eq!(arrays(&f) * 8, bytes_per_cell(&mats), "{}", mats[0].name);
            assert_eq!(bytes_per_cell(&mats), expected, "{}", mats[0].name);
            // the counts `bytes_per_cell` uses are the loan's own lists
            let (hosts, tenants) = f.remap_loan_parts();
            assert_eq!(
                (hosts.count(), tenants.count()),
                (remap_hosts(&mats), remap_tenants(&mats)),
                "{}",
                mats[0].name
            );
        }
    }

    /// Each loan is its own inverse, and while it is out the borrowed arrays have the lender's
    /// length (so the borrower's indices are in bounds) and the lender is empty.
    #[test]
    fn loans_swap_storage_and_give_it_back() {
        let ax = Axis::uniform(0.0, 1.0, 4).unwrap();
        let g = Grid::new([&ax, &ax, &ax]);
        let mats = vec![crate::presets::material("hjc-23mpa", "concrete").unwrap(), Material::void("void").unwrap()];
        let mut f = Fields::allocate(&g, &mats).unwrap();
        let before = arrays(&f);
        // the Lagrangian phase's loan
        f.swap_pressure_loan();
        assert!(f.mat_flux[0].mass.is_empty() && f.mats[0].half_pressure.len() >= g.cell_len());
        f.swap_pressure_loan();
        // the remap's, nested as `Solver::remap` takes them: every host of the Forrestal scene
        // lent (11 of its 13 tenants), a cell array then holding a face array at a node
        // array's length without reallocating; the momentum work in the extra fluxes' storage
        let pressure = f.pressure.as_ptr();
        f.swap_cell_loan();
        assert!(f.stress[..3].iter().all(Vec::is_empty) && f.cell_mass.len() == g.cell_len());
        f.swap_remap_loan();
        assert_eq!(f.remap_lent, 11);
        assert!(f.pressure.is_empty() && f.velocity0.iter().all(Vec::is_empty) && f.stress.iter().all(Vec::is_empty));
        assert_eq!(f.mat_flux[0].extra[0].as_ptr(), pressure);
        assert!(f.mass_flux.len() == g.node_len() && f.mat_flux[0].extra.iter().all(|v| v.len() == g.node_len()));
        f.swap_momentum_loan();
        assert!(f.mat_flux[0].extra[..8].iter().all(Vec::is_empty) && f.kinetic_defect.len() == g.node_len());
        assert_eq!(f.node_flux.as_ptr(), pressure);
        f.swap_momentum_loan();
        f.swap_remap_loan();
        f.swap_cell_loan();
        assert_eq!((f.pressure.as_ptr(), f.pressure.len()), (pressure, g.cell_len()));
        assert_eq!(arrays(&f), before);
        assert!(f.mats[0].half_pressure.is_empty() && f.cell_mass.is_empty() && f.node_flux.is_empty());
    }
}
