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
    /// kernels between them change; empty for void.
    pub half_pressure: Vec<f64>,
    /// Carried by rebar particles (`kernels::particles`): not advected, its cell state written
    /// from the particles every step, and its pressure keeps tension in cells with void (the
    /// particles' own density sets it, so no remnant can be stretched without limit).
    pub carried: bool,
    /// Lowest pressure of a carried material (its tension limit), Pa; unused otherwise.
    pub tension_floor: f64,
}

impl MaterialFields {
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
    /// Remap work: kinetic energy lost by the momentum remap at each node, J.
    pub kinetic_defect: Vec<f64>,
}

/// Bytes one cell costs for a scene with these materials (used before allocating).
pub fn bytes_per_cell(materials: &[Material]) -> usize {
    let multi = materials.len() > 1;
    let mut per = 0usize;
    for m in materials {
        let state = if m.is_void() { 0 } else { 2 } + m.extra_count();
        let vf = usize::from(multi);
        per += (state + vf) * 2; // state + face fluxes
        per += usize::from(!m.is_void()); // half-step pressure
    }
    // cell: density, pressure, sound speed, 3 viscosity, pre/post volume, cell mass = 9
    // node/face: 6 velocity, 3 volume flux, mass flux, node flux, 2 node mass, 3 momentum flux,
    // kinetic flux, kinetic defect = 18
    let stress = if materials.iter().any(|m| m.has_strength()) { 6 } else { 0 };
    (per + 9 + 18 + stress) * std::mem::size_of::<f64>()
}

fn alloc(n: usize, what: &str) -> Result<Vec<f64>> {
    let mut v: Vec<f64> = Vec::new();
    v.try_reserve_exact(n).map_err(|_| {
        CelError::new(Status::ErrMemory, format!("cannot allocate {what}: {n} doubles ({} MiB)", n * 8 >> 20))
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
        let mut f = Fields::default();
        for m in materials {
            let mut mf = MaterialFields::default();
            let mut fl = MaterialFlux::default();
            if multi {
                mf.vf = alloc(nc, "volume fraction")?;
                fl.volume = alloc(nn, "volume flux")?;
            }
            if !m.is_void() {
                mf.density = alloc(nc, "density")?;
                mf.sie = alloc(nc, "internal energy")?;
                mf.half_pressure = alloc(nc, "half-step pressure")?;
                fl.mass = alloc(nn, "mass flux")?;
                fl.energy = alloc(nn, "energy flux")?;
            }
            if m.has_strength() {
                for _ in 0..m.extra_count() {
                    mf.extra.push(alloc(nc, "stress")?);
                    fl.extra.push(alloc(nn, "stress flux")?);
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
            f.momentum_flux[d] = alloc(nn, "momentum flux")?;
        }
        f.pre_volume = alloc(nc, "pre volume")?;
        f.post_volume = alloc(nc, "post volume")?;
        f.cell_mass = alloc(nc, "cell mass")?;
        f.mass_flux = alloc(nn, "mass flux")?;
        f.node_flux = alloc(nn, "node flux")?;
        f.node_mass_pre = alloc(nn, "node mass")?;
        f.node_mass_post = alloc(nn, "node mass")?;
        f.kinetic_flux = alloc(nn, "kinetic flux")?;
        f.kinetic_defect = alloc(nn, "kinetic defect")?;
        Ok(f)
    }
}
