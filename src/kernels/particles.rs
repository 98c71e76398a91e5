//! Rebar particles coupled to the Eulerian cells (seed section 3, Steps 2-4; docs/DESIGN.md,
//! "Rebar particles").
//!
//! * `update` (after the Lagrangian phase of the cells): each particle takes the cells' velocity
//!   and velocity gradient at its position by overlap-volume weighting (seed Eq. 23; the
//!   velocity from the node control volumes of the staggered grid, the gradient from the
//!   cells), updates its own density (volume change) and deviatoric stress (Jaumann rate,
//!   radial return), takes as heating its mass share of the work the cells' Lagrangian phase
//!   did on its material where it overlaps them (so the particles' internal energy changes by
//!   exactly what the node forces take from the kinetic energy), and moves with the
//!   time-centred velocity (seed Eq. 24).
//! * The remap does not advect particle-carried materials: `face_flux` measures the bar volume
//!   the particles' step takes through each face (split by direction as the sweeps are), the
//!   other materials share only the rest of the face's volume (`advec_cell::fluxes`), and the
//!   bar's cell volume moves by the measured amount, so a bar neither diffuses nor is smeared
//!   and the room it takes in a cell is the room the others leave.
//! * `redeposit` (after the remap): the rebar's mass, momentum, energy, stress and volume are
//!   shared into the cells by overlap volume at the particles' new positions (seed Eqs. 25-26);
//!   the nodes' velocities take the momentum that moved with the rebar mass (so total momentum
//!   is conserved to round-off); the other materials then fill only what the rebar leaves
//!   (`fill_remainder`: what is left of the mismatch after the remap, the volume the particles'
//!   own density change and the cells' differ by), so fractions sum to 1 and nothing embeds in
//!   a bar.

use crate::error::{CelError, Result, Status};
use crate::fields::MaterialFields;
use crate::kernels::halo::{Boundaries, BoundaryKind};
use crate::kernels::strength::{PLASTIC_STRAIN, gradients, radial_return, trial_stress};
use crate::materials::{Model, Strength};
use crate::mesh::Grid;
use crate::rebar::{Particles, overlaps_in};

/// Padded cell ranges a particle may touch in this box: the cells inside the domain (across an
/// internal face the neighbouring box's cells in the ghost layers, so deposits there equal the
/// neighbour's own).
pub fn cell_ranges(grid: &Grid) -> [std::ops::Range<usize>; 3] {
    std::array::from_fn(|d| grid.domain_cells(d))
}

/// Where a particle's centre may go: its influence domain stays inside the domain, so no mass
/// leaves through a face (a bar reaching an outflow face is held there).
pub fn limits(global: &Grid) -> [[f64; 2]; 3] {
    std::array::from_fn(|d| {
        let r = global.irange(d);
        [global.nodes[d][r.start], global.nodes[d][r.end]]
    })
}

/// True if the box with faces `owned` (m) updates the particle centred at `x`: the centre is in
/// [low face, high face), the domain's high face included.
#[inline]
pub fn owns(x: [f64; 3], owned: &[[f64; 2]; 3], limits: &[[f64; 2]; 3]) -> bool {
    (0..3).all(|d| x[d] >= owned[d][0] && (x[d] < owned[d][1] || owned[d][1] >= limits[d][1]))
}

/// Values per particle in a migration message ([`pack`]): id, then per axis position, origin,
/// size, velocity and start-of-step centre, then mass, bar, material, density, energy,
/// plastic strain and the six stress components.
pub const PACKED: usize = 28;

/// Appends particle `n`'s full state (with its start-of-step centre) to `out`.
pub fn pack(rebar: &Rebar, n: usize, out: &mut Vec<f64>) {
    pack_particle(&rebar.particles, &rebar.before, n, out);
}

/// Appends particle `n` of `p` (start-of-step centres `before`) to `out`, as [`pack`] does.
pub fn pack_particle(p: &Particles, before: &[Vec<f64>; 3], n: usize, out: &mut Vec<f64>) {
    out.push(p.id[n] as f64);
    for d in 0..3 {
        out.extend([p.position[d][n], p.origin[d][n], p.size[d][n], p.velocity[d][n], before[d][n]]);
    }
    out.extend([p.mass[n], p.bar[n] as f64, p.material[n] as f64, p.density[n], p.sie[n], p.plastic_strain[n]]);
    out.extend(p.stress.iter().map(|s| s[n]));
}

/// Replaces the box's particles by its particles `keep` and the `received` ones (packed by
/// [`pack`]), in id order.
pub fn rebuild(rebar: &mut Rebar, keep: &[usize], received: &[f64]) {
    let mut buf = Vec::with_capacity(keep.len() * PACKED + received.len());
    for &n in keep {
        pack(rebar, n, &mut buf);
    }
    buf.extend_from_slice(received);
    (rebar.particles, rebar.before) = unpack_sorted(&buf);
}

/// The particles packed in `buf` (by [`pack`]) in id order, with their start-of-step centres.
pub fn unpack_sorted(buf: &[f64]) -> (Particles, [Vec<f64>; 3]) {
    let rows: Vec<&[f64]> = buf.chunks_exact(PACKED).collect();
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_unstable_by_key(|&r| rows[r][0] as u64);
    debug_assert!(order.windows(2).all(|w| rows[w[0]][0] < rows[w[1]][0]), "a particle arrived twice");
    let mut p = Particles::default();
    let mut before: [Vec<f64>; 3] = Default::default();
    for r in order {
        let v = rows[r];
        p.id.push(v[0] as u64);
        for d in 0..3 {
            let a = &v[1 + 5 * d..6 + 5 * d];
            p.position[d].push(a[0]);
            p.origin[d].push(a[1]);
            p.size[d].push(a[2]);
            p.velocity[d].push(a[3]);
            before[d].push(a[4]);
        }
        p.mass.push(v[16]);
        p.bar.push(v[17] as usize);
        p.material.push(v[18] as usize);
        p.density.push(v[19]);
        p.sie.push(v[20]);
        p.plastic_strain.push(v[21]);
        for (q, s) in p.stress.iter_mut().enumerate() {
            s.push(v[22 + q]);
        }
    }
    (p, before)
}

/// True if particle `n`'s influence domain, at the start of the step or now, touches the
/// region `region` (m per axis): a box whose cells (with their ghost layers) reach the region
/// needs the particle for its deposits and its share of the particle's motion.
pub fn reaches(rebar: &Rebar, n: usize, region: &[[f64; 2]; 3]) -> bool {
    let p = &rebar.particles;
    let size = [p.size[0][n], p.size[1][n], p.size[2][n]];
    let before = [rebar.before[0][n], rebar.before[1][n], rebar.before[2][n]];
    touches(p.centre(n), size, region) || touches(before, size, region)
}

/// True if an influence box of `size` centred at `x` touches `region` (m per axis).
pub fn touches(x: [f64; 3], size: [f64; 3], region: &[[f64; 2]; 3]) -> bool {
    (0..3).all(|d| {
        let h = 0.5 * size[d];
        x[d] + h >= region[d][0] && x[d] - h <= region[d][1]
    })
}

/// Tension limit of particle-carried steel in units of its flow stress: the mean stress at
/// which ductile spall (void growth) sets in is about twice the flow stress; an expansion that
/// would take a particle below -2 Y is not applied to it (the room becomes void around the
/// bar, which `fill_remainder` gives to the void), and its pressure never goes below -2 Y.
/// Without a limit the Mie-Grueneisen tension branch kept pulling: a bar wrapped round a
/// projectile nose was stretched to 6% of its density at -160 GPa. With the limit but the
/// volume still growing at -2 Y, the swelling steel squeezed the concrete around it, and the
/// compression work created 2.5 times the run's energy in the strike scene.
pub const TENSION_LIMIT: f64 = 2.0;

/// The tension limit (lowest pressure, Pa) of particle-carried steel of strength `s`.
pub fn tension_limit(s: &Strength) -> f64 {
    match s {
        Strength::None => f64::NEG_INFINITY,
        s => -TENSION_LIMIT * s.yield_stress(0.0, 0.0, 0.0),
    }
}

/// Rebar state of a running solver.
#[derive(Clone, Debug)]
pub struct Rebar {
    /// The particles this box needs, in id order: those whose centre it holds (it updates
    /// them) and those whose influence domain reaches its ghost layers (it deposits them).
    pub particles: Particles,
    /// Total particle count over all boxes (particles are never created or removed).
    pub total: usize,
    /// Per rank: the region (m per axis) its cells and ghost layers cover, which decides
    /// where a particle is sent (`reaches`); empty for a single box.
    pub regions: Vec<[[f64; 2]; 3]>,
    /// Per material: carried by particles (not advected).
    pub fixed: Vec<bool>,
    /// The void material.
    pub void: usize,
    /// Domain faces per axis, m.
    pub limits: [[f64; 2]; 3],
    /// Particle centres at the start of the step (work array).
    pub before: [Vec<f64>; 3],
    /// Per material: the carried material's cell density at the start of the step (work
    /// array; empty for the others), kg/m^3.
    pub density_before: Vec<Vec<f64>>,
    /// Per material: the carried material's cell specific internal energy at the start of
    /// the step (work array; empty for the others), J/kg. What the cells' Lagrangian phase
    /// adds to it is the work of the node forces on that material, which the particles take
    /// as their own heating (`particle_step`).
    pub sie_before: Vec<Vec<f64>>,
    /// Per material: the carried material's cell mass at the start of the step (work array;
    /// empty for the others), kg. The remap does not move it, so it is what the nodes hold of
    /// the bar until `move_momentum` moves it (the remap's volume bookkeeping for the bar can
    /// empty a cell's fraction before its mass is redeposited).
    pub mass_before: Vec<Vec<f64>>,
    /// Rebar mass moved into each node by the step's particle motion (work array, zero
    /// between calls), kg.
    pub node_mass_change: Vec<f64>,
    /// Rebar momentum moved into each node (work array, zero between calls), kg m/s.
    pub node_momentum_change: [Vec<f64>; 3],
    /// Rebar mass that left each node at the node's velocity (work array, zero between
    /// calls), kg.
    pub node_mass_out: Vec<f64>,
    /// Kinetic energy the arriving rebar mass brought to each node (work array, zero between
    /// calls), J.
    pub node_energy_in: Vec<f64>,
    /// Kinetic energy each node lost to the mixing of what arrived with what it held, per
    /// unit of the node's rebar mass after the move (`move_momentum`; work array, zero
    /// between `mixing_heat` calls), J/kg.
    pub node_mixing_loss: Vec<f64>,
    /// Kinetic energy each particle's mass lost when it left its nodes as one parcel (the
    /// nodes' velocities averaged), J (`move_momentum`, work array).
    pub parcel_loss: Vec<f64>,
    /// The nodes `move_momentum` touched (work list, reused every step).
    pub touched: Vec<usize>,
    /// Each particle's new state from `update` before it is written back (work array).
    pub steps: Vec<ParticleStep>,
    /// Particle-carried volume crossing each face of the sweep's direction (work array, one
    /// entry per node index: `face_flux`), m^3.
    pub face_flux: Vec<f64>,
    /// Compression work `fill_remainder` did on the other materials, J (not paid by anyone:
    /// the coupling's energy gap, reported).
    pub exclusion_work: f64,
    /// Largest particle displacement from its seeding position, m.
    pub max_displacement: f64,
    /// Largest particle plastic strain.
    pub max_plastic_strain: f64,
    /// Mass of the particles the boxes updated in the last step (summed exactly over every
    /// box; the census checks each particle was updated once), kg.
    pub census_mass: f64,
    /// Number of those particles.
    pub census_count: usize,
}

impl Rebar {
    /// The coupled state for `particles` of the `fixed` materials.
    pub fn new(grid: &Grid, global: &Grid, particles: Particles, fixed: Vec<bool>, void: usize) -> Rebar {
        let n = grid.node_len();
        let mut mass = crate::exact::ExactSum::new();
        for &m in &particles.mass {
            mass.add(m);
        }
        let (census_mass, census_count) = (mass.value(), particles.len());
        let density_before: Vec<Vec<f64>> =
            fixed.iter().map(|&f| if f { vec![0.0; grid.cell_len()] } else { Vec::new() }).collect();
        Rebar {
            mass_before: density_before.clone(),
            sie_before: density_before.clone(),
            density_before,
            before: std::array::from_fn(|d| particles.position[d].clone()),
            total: particles.len(),
            regions: Vec::new(),
            particles,
            fixed,
            void,
            limits: limits(global),
            node_mass_change: vec![0.0; n],
            node_momentum_change: std::array::from_fn(|_| vec![0.0; n]),
            node_mass_out: vec![0.0; n],
            node_energy_in: vec![0.0; n],
            node_mixing_loss: vec![0.0; n],
            parcel_loss: Vec::new(),
            touched: Vec::new(),
            steps: Vec::new(),
            face_flux: vec![0.0; n],
            exclusion_work: 0.0,
            max_displacement: 0.0,
            max_plastic_strain: 0.0,
            census_mass,
            census_count,
        }
    }
}

/// Records the carried materials' cell densities and masses at the start of a step.
pub fn record_start(grid: &Grid, rebar: &mut Rebar, mats: &[MaterialFields]) {
    let dims = grid.cdim();
    for (m, mf) in mats.iter().enumerate() {
        if !mf.carried {
            continue;
        }
        rebar.density_before[m].copy_from_slice(&mf.density);
        rebar.sie_before[m].copy_from_slice(&mf.sie);
        let mass = &mut rebar.mass_before[m];
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let c = grid.c(i, j, k);
                    mass[c] = mf.vf[c] * mf.density[c] * grid.volume(i, j, k);
                }
            }
        }
    }
}

/// Overlap-volume average over the `dual` (node) or cell volumes around particle `n`.
#[inline]
fn average<const K: usize>(
    grid: &Grid,
    ranges: &[std::ops::Range<usize>; 3],
    p: &Particles,
    n: usize,
    dual: bool,
    mut value: impl FnMut(usize) -> [f64; K],
) -> [f64; K] {
    let (ov, m) = overlaps_in(grid, ranges, p.centre(n), p.edges(n), dual);
    if m == 0 {
        return [0.0; K];
    }
    // the deviations from the first value are averaged, so a uniform field is returned
    // exactly (a bar translating through void keeps its velocity to the last bit)
    let first = value(ov[0].0);
    let mut sum = [0.0; K];
    let mut vol = 0.0;
    for &(c, v) in &ov[..m] {
        let q = value(c);
        for ((s, x), x0) in sum.iter_mut().zip(q).zip(first) {
            *s += v * (x - x0);
        }
        vol += v;
    }
    for (s, x0) in sum.iter_mut().zip(first) {
        *s = if vol > 0.0 { x0 + *s / vol } else { x0 };
    }
    sum
}

/// The node index ranges whose control volumes a particle may touch (the nodes of `cells`).
fn node_ranges(cells: &[std::ops::Range<usize>; 3]) -> [std::ops::Range<usize>; 3] {
    cells.clone()
}

/// The particles' Lagrangian step (see the module notes): velocity and velocity gradient from
/// the cells, density, energy and deviatoric stress updated, centres moved. Particles whose
/// centre is outside
/// `owned` (this box's interior faces, m) are left to their owner. Fails on a state that is not
/// finite or a volume that inverts, naming the particle, its bar and the field (the lowest
/// such particle index; no particle is then changed).
///
/// Each particle's step reads only its own state and the cells, so the steps run in parallel
/// in fixed chunks of particles into `rebar.steps` and are written back after: the same bits
/// for any thread count.
pub fn update(
    grid: &Grid,
    dt: f64,
    cycle: u64,
    models: &[Model],
    strengths: &[Strength],
    v0: &[Vec<f64>; 3],
    v1: &[Vec<f64>; 3],
    mats: &[MaterialFields],
    occupied: &[f64],
    owned: &[[f64; 2]; 3],
    rebar: &mut Rebar,
) -> Result<()> {
    use rayon::prelude::*;
    let lim = rebar.limits;
    let Rebar { particles: p, before, density_before, sie_before, steps, .. } = rebar;
    for d in 0..3 {
        before[d].copy_from_slice(&p.position[d]);
    }
    steps.resize(p.len(), ParticleStep::default());
    let ranges = cell_ranges(grid);
    let cells = Cells {
        grid,
        nodes: node_ranges(&ranges),
        cells: ranges,
        dt,
        cycle,
        models,
        strengths,
        v0,
        v1,
        mats,
        occupied,
        density_before,
        sie_before,
    };
    let particles = &*p;
    let failed = steps
        .par_chunks_mut(PARTICLE_CHUNK)
        .enumerate()
        .filter_map(|(chunk, out)| {
            for (t, step) in out.iter_mut().enumerate() {
                let n = chunk * PARTICLE_CHUNK + t;
                let x = particles.centre(n);
                step.owned = owns(x, owned, &lim);
                if step.owned {
                    match particle_step(&cells, particles, n, &lim) {
                        Ok(s) => *step = s,
                        Err(e) => return Some((n, e)),
                    }
                }
            }
            None
        })
        .min_by_key(|(n, _)| *n);
    if let Some((_, e)) = failed {
        return Err(e);
    }
    for (n, s) in steps.iter().enumerate().filter(|(_, s)| s.owned) {
        for (c, v) in s.stress.iter().enumerate() {
            p.stress[c][n] = *v;
        }
        p.plastic_strain[n] = s.plastic_strain;
        p.density[n] = s.density;
        p.sie[n] = s.sie;
        for d in 0..3 {
            p.velocity[d][n] = s.velocity[d];
            p.position[d][n] = s.position[d];
        }
    }
    Ok(())
}

/// Particles per parallel task of [`update`].
const PARTICLE_CHUNK: usize = 256;

/// A particle's state after its Lagrangian step ([`update`]'s work array, `Rebar::steps`).
#[derive(Clone, Copy, Debug, Default)]
pub struct ParticleStep {
    /// The particle is this box's (its centre inside the box): the rest is its new state.
    owned: bool,
    stress: [f64; 6],
    plastic_strain: f64,
    density: f64,
    sie: f64,
    velocity: [f64; 3],
    position: [f64; 3],
}

/// What a particle's step reads of the cells and the models.
struct Cells<'a> {
    grid: &'a Grid,
    /// The cell and node index ranges a particle may touch (`cell_ranges`, `node_ranges`).
    cells: [std::ops::Range<usize>; 3],
    nodes: [std::ops::Range<usize>; 3],
    dt: f64,
    cycle: u64,
    models: &'a [Model],
    strengths: &'a [Strength],
    v0: &'a [Vec<f64>; 3],
    v1: &'a [Vec<f64>; 3],
    mats: &'a [MaterialFields],
    occupied: &'a [f64],
    density_before: &'a [Vec<f64>],
    sie_before: &'a [Vec<f64>],
}

/// The step of particle `n` (owned by this box) from its start-of-step state and the cells.
fn particle_step(cells: &Cells, p: &Particles, n: usize, lim: &[[f64; 2]; 3]) -> Result<ParticleStep> {
    let Cells {
        grid,
        ref cells,
        ref nodes,
        dt,
        cycle,
        models,
        strengths,
        v0,
        v1,
        mats,
        occupied,
        density_before: before_density,
        sie_before,
    } = *cells;
    let x = p.centre(n);
    // the cells' velocity at the particle (node control volumes) at both ends of the step
    let u = average::<6>(grid, nodes, p, n, true, |c| [v0[0][c], v0[1][c], v0[2][c], v1[0][c], v1[1][c], v1[2][c]]);
    let stride = grid.cstride();
    let m = p.material[n];
    let (rho, e) = (p.density[n], p.sie[n]);
    let (rho_now, rho_then) = (&mats[m].density, &before_density[m]);
    // One pass over the overlapped cells: the end-of-step gradient (the stress rate; see
    // `strength::update`: the symplectic pair is neutrally stable), the cell's volume ratio
    // from the time-centred gradient, and the specific energy the cells' Lagrangian phase
    // gave this material (the heating, below). The volume
    // change: where a cell holds the bar with another material and void (a crack opening
    // next to the bar) or the projectile, the rebar's own density change in the cells'
    // Lagrangian phase (`pdv`: the projectile's room is rigid, and after the corrector the
    // solids in cells with void relax against it), so the bar is not stretched with the
    // opening concrete or the flow around the nose; elsewhere (the bar alone, the bar with
    // void around it, the bar in intact concrete: all move with the same node velocities)
    // the divergence of the cells' velocity at the particle.
    let gq = average::<11>(grid, cells, p, n, false, |c| {
        let k = c / stride[2];
        let j = (c % stride[2]) / stride[1];
        let i = c % stride[1];
        let (g, h) = gradients(grid, v0, v1, i, j, k);
        let occ = occupied.get(c).copied().unwrap_or(0.0);
        let crack = rho_then[c] > 0.0
            && rho_now[c] > 0.0
            && (occ > 0.0
                || (mats.iter().any(|x| x.is_void() && x.vf[c] > 0.0)
                    && mats.iter().any(|x| !x.is_void() && !x.carried && x.vf[c] > 0.0)));
        let ratio = if crack { rho_then[c] / rho_now[c] } else { 1.0 + dt * (g[0][0] + g[1][1] + g[2][2]) };
        [
            h[0][0],
            h[0][1],
            h[0][2],
            h[1][0],
            h[1][1],
            h[1][2],
            h[2][0],
            h[2][1],
            h[2][2],
            ratio,
            mats[m].sie[c] - sie_before[m][c],
        ]
    });
    let g_end = [[gq[0], gq[1], gq[2]], [gq[3], gq[4], gq[5]], [gq[6], gq[7], gq[8]]];
    let dilation = gq[9];
    let fail = |field: &str, v: f64| {
        CelError::new(
            Status::ErrUnstable,
            format!(
                "unstable at cycle {cycle}: rebar particle {n} (bar {}) at ({:.4e}, {:.4e}, {:.4e}) m: field '{field}' = {v:e}",
                p.bar[n], x[0], x[1], x[2]
            ),
        )
    };
    if !(dilation > 0.0) {
        return Err(fail("volume ratio", dilation));
    }
    let floor = tension_limit(&strengths[m]);
    let mut rho1 = rho / dilation;
    // spall: an expansion that would take the steel below its tension limit opens void
    // around it instead (the fill gives the room to the void); the steel keeps its density
    if rho1 < rho && crate::materials::eos(&models[m], rho1, e, (0.0, 0.0)).0 < floor {
        rho1 = rho;
    }
    // Heating: the work the node forces did on this material in the cells the particle
    // overlaps (pressure, viscosity, deviatoric stress, hourglass: `pdv`, `strength`,
    // `hourglass::heat` on the deposited cell state), by mass share. The cells' Lagrangian
    // phase conserves energy to round-off, so the particles' internal energy then changes by
    // exactly what the nodes' kinetic energy loses to the bar. (A particle's own p dV, q and
    // s : grad u from its averaged gradient differ from the cells' at second order, and over
    // a Taylor impact that gap grew to +4% of the energy.)
    let s: [f64; 6] = std::array::from_fn(|c| p.stress[c][n]);
    let e1 = e + gq[10];
    let (mut stress, mut plastic_strain) = (s, p.plastic_strain[n]);
    let shear = strengths[m].shear_modulus();
    if shear > 0.0 {
        let (trial, rate) = trial_stress(s, &g_end, dt, shear);
        let ep = p.plastic_strain[n];
        let (t, dep) = radial_return(trial, strengths[m].yield_stress(ep, rate, e1), shear);
        (stress, plastic_strain) = (t, ep + dep);
    }
    let velocity = [u[3], u[4], u[5]];
    let position: [f64; 3] = std::array::from_fn(|d| {
        let half = 0.5 * p.size[d][n];
        let to = x[d] + dt * 0.5 * (u[d] + u[3 + d]);
        to.clamp(lim[d][0] + half, lim[d][1] - half)
    });
    for (field, v) in
        [("density", rho1), ("specific_internal_energy", e1), ("position", position[0] + position[1] + position[2])]
    {
        if !v.is_finite() {
            return Err(fail(field, v));
        }
    }
    Ok(ParticleStep { owned: true, stress, plastic_strain, density: rho1, sie: e1, velocity, position })
}

/// The particle-carried volume that crosses each `dir`-face of the box in this sweep (m^3,
/// positive towards higher index), into `rebar.face_flux`: the particles' step from their
/// start-of-step centres to their end-of-step ones, split by direction as the remap is (the
/// directions `swept` before this one at their new coordinates, the others at their old), so
/// that over the three sweeps each cell's rebar volume changes by exactly what the deposit at
/// the new centres gives it (the overlaps along `dir` telescope). A particle's material volume
/// is spread uniformly over its influence domain, as `deposit` spreads it.
pub fn face_flux(grid: &Grid, rebar: &mut Rebar, dir: usize, swept: [bool; 3]) {
    let cells = cell_ranges(grid);
    let Rebar { particles: p, before, face_flux: out, .. } = rebar;
    out.fill(0.0);
    let (e1, e2) = ((dir + 1) % 3, (dir + 2) % 3);
    let nodes = &grid.nodes[dir];
    let faces = cells[dir].start..cells[dir].end + 1;
    for n in 0..p.len() {
        let (from, to) = (before[dir][n], p.position[dir][n]);
        if from == to {
            continue;
        }
        let at = |e: usize| if swept[e] { p.position[e][n] } else { before[e][n] };
        let dl = p.edges(n);
        let h = 0.5 * dl[dir];
        let (x1, x2) = (at(e1), at(e2));
        let (o1, m1) =
            crate::rebar::axis_overlaps(&grid.nodes[e1], &cells[e1], x1, x1 - 0.5 * dl[e1], x1 + 0.5 * dl[e1], false);
        let (o2, m2) =
            crate::rebar::axis_overlaps(&grid.nodes[e2], &cells[e2], x2, x2 - 0.5 * dl[e2], x2 + 0.5 * dl[e2], false);
        if m1 == 0 || m2 == 0 {
            continue;
        }
        let scale = p.material_volume(n) / p.volume(n);
        // the faces the influence domain sweeps over
        let (lo, hi) = (from.min(to) - h, from.max(to) + h);
        let first = faces.start + nodes[faces.clone()].partition_point(|&x| x <= lo);
        for i in first..faces.end {
            let x = nodes[i];
            if x >= hi {
                break;
            }
            // the part of the domain below the face before and after the step
            let below = |c: f64| (x - (c - h)).clamp(0.0, 2.0 * h);
            let crossing = below(from) - below(to);
            if crossing == 0.0 {
                continue;
            }
            for &(j, a) in &o1[..m1] {
                for &(k, b) in &o2[..m2] {
                    let mut idx = [0; 3];
                    idx[dir] = i;
                    idx[e1] = j;
                    idx[e2] = k;
                    out[grid.n(idx[0], idx[1], idx[2])] += crossing * a * b * scale;
                }
            }
        }
    }
}

/// Sets the particles' velocity at initialisation: each particle this box owns takes
/// `painted(centre)` where that gives one (the velocity of the last region holding its centre,
/// as a node no mass touches takes it), else the nodes' velocity at it (seed Eq. 23).
pub fn paint_velocity(
    grid: &Grid,
    rebar: &mut Rebar,
    vel: &[Vec<f64>; 3],
    owned: &[[f64; 2]; 3],
    painted: impl Fn([f64; 3]) -> Option<[f64; 3]>,
) {
    let nodes = node_ranges(&cell_ranges(grid));
    let lim = rebar.limits;
    let p = &mut rebar.particles;
    for n in 0..p.len() {
        let x = p.centre(n);
        if owns(x, owned, &lim) {
            let u = painted(x)
                .unwrap_or_else(|| average::<3>(grid, &nodes, p, n, true, |c| [vel[0][c], vel[1][c], vel[2][c]]));
            for d in 0..3 {
                p.velocity[d][n] = u[d];
            }
        }
    }
}

/// Gives the nodes the particles' momentum at initialisation (after [`deposit`]): each node's
/// velocity becomes (m_other v + sum of the particles' share of the node mass times their
/// velocity) / (m_other + the particles' share), with m_other the node's share (1/8 of each
/// cell around it) of the other materials' mass and v its painted velocity. The bar then
/// starts with its mass times its velocity: a node just outside a bar painted with a velocity
/// holds part of the bar's mass but lay outside the painted shape, and left at rest it took
/// 13% of a Taylor bar's kinetic energy away in the first microsecond. Where no particle
/// reaches a node its velocity is unchanged. Covers this box's interior nodes (the caller
/// refreshes the ghosts).
pub fn start_velocity(grid: &Grid, rebar: &Rebar, mats: &[MaterialFields], vel: &mut [Vec<f64>; 3]) {
    let cells = cell_ranges(grid);
    let p = &rebar.particles;
    let ns = grid.nstride();
    let nn = vel[0].len();
    let mut mass = vec![0.0; nn];
    // per node: the particles' share of its mass, and of their momentum relative to the node
    let mut mom: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; nn]);
    for n in 0..p.len() {
        let (first, w) = node_span(grid, &cells, p.centre(n), p.edges(n));
        for (c, wc) in w[2].iter().enumerate().filter(|(_, w)| **w != 0.0) {
            for (b, wb) in w[1].iter().enumerate().filter(|(_, w)| **w != 0.0) {
                for (a, wa) in w[0].iter().enumerate().filter(|(_, w)| **w != 0.0) {
                    let node = (first[0] + a) + (first[1] + b) * ns[1] + (first[2] + c) * ns[2];
                    let m = wa * wb * wc * p.mass[n];
                    mass[node] += m;
                    for d in 0..3 {
                        mom[d][node] += m * (p.velocity[d][n] - vel[d][node]);
                    }
                }
            }
        }
    }
    let inside: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.domain_cells(d));
    for k in grid.nrange(2) {
        for j in grid.nrange(1) {
            for i in grid.nrange(0) {
                let node = grid.n(i, j, k);
                if mass[node] <= 0.0 {
                    continue;
                }
                let mut other = 0.0;
                for dk in 0..2 {
                    for dj in 0..2 {
                        for di in 0..2 {
                            let (ci, cj, ck) = (i - 1 + di, j - 1 + dj, k - 1 + dk);
                            if !(inside[0].contains(&ci) && inside[1].contains(&cj) && inside[2].contains(&ck)) {
                                continue;
                            }
                            let c = grid.c(ci, cj, ck);
                            let v = grid.volume(ci, cj, ck);
                            for mf in mats.iter().filter(|m| !m.is_void() && !m.carried) {
                                other += mf.vf_at(c) * mf.density[c] * v;
                            }
                        }
                    }
                }
                // as an increment on the painted velocity, so particles that move with it leave
                // it unchanged to the last bit
                let other = 0.125 * other;
                for d in 0..3 {
                    vel[d][node] += mom[d][node] / (other + mass[node]);
                }
            }
        }
    }
}

/// Keeps the particles out of the rigid projectile: a particle whose centre the step moved
/// inside the body (`inside(x)` < 0: the signed distance, m) is put back on its surface along
/// the distance's gradient (the body's outward normal). Only the centres of the particles
/// `moved` (the box's own) are changed. Returns how many were moved.
pub fn keep_out(p: &mut Particles, moved: impl Fn(usize) -> bool, inside: impl Fn([f64; 3]) -> f64) -> usize {
    let mut count = 0;
    for n in 0..p.len() {
        let x = p.centre(n);
        let sd = inside(x);
        if !(sd < 0.0) || !moved(n) {
            continue;
        }
        let h = 1e-3 * p.size[0][n].min(p.size[1][n]).min(p.size[2][n]);
        let mut g = [0.0; 3];
        for d in 0..3 {
            let (mut a, mut b) = (x, x);
            a[d] += h;
            b[d] -= h;
            g[d] = (inside(a) - inside(b)) / (2.0 * h);
        }
        let len = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        if len > 0.0 {
            for d in 0..3 {
                p.position[d][n] = x[d] - sd * g[d] / len;
            }
            count += 1;
        }
    }
    count
}

/// Calls `f(particle, cell, share)` for every overlap of every particle centred at `at` with the
/// cells of `ranges`; `share` is V_f / V_p (seed Eqs. 25-26).
fn for_shares(
    grid: &Grid,
    ranges: &[std::ops::Range<usize>; 3],
    p: &Particles,
    at: &[Vec<f64>; 3],
    mut f: impl FnMut(usize, usize, f64),
) {
    for n in 0..p.len() {
        let x = [at[0][n], at[1][n], at[2][n]];
        let (ov, m) = overlaps_in(grid, ranges, x, p.edges(n), false);
        let vp = p.volume(n);
        for &(c, v) in &ov[..m] {
            f(n, c, v / vp);
        }
    }
}

/// Writes the particle-carried materials' cell state from the particles at their current
/// positions (seed Eqs. 25-26): volume fraction = deposited material volume / cell volume,
/// density = deposited mass / deposited volume, energy and plastic strain per unit mass,
/// deviatoric stress per unit volume.
pub fn deposit(grid: &Grid, rebar: &Rebar, mats: &mut [MaterialFields]) {
    let ranges = cell_ranges(grid);
    let Rebar { particles: p, fixed, .. } = rebar;
    for (m, mf) in mats.iter_mut().enumerate() {
        if !fixed[m] {
            continue;
        }
        for a in [&mut mf.vf, &mut mf.density, &mut mf.sie] {
            a.fill(0.0);
        }
        for a in &mut mf.extra {
            a.fill(0.0);
        }
    }
    for_shares(grid, &ranges, p, &p.position, |n, c, w| {
        let mf = &mut mats[p.material[n]];
        let (m, v) = (w * p.mass[n], w * p.material_volume(n));
        mf.vf[c] += v;
        mf.density[c] += m;
        mf.sie[c] += m * p.sie[n];
        if !mf.extra.is_empty() {
            for q in 0..6 {
                mf.extra[q][c] += v * p.stress[q][n];
            }
            mf.extra[PLASTIC_STRAIN][c] += m * p.plastic_strain[n];
        }
    });
    let cs = grid.cstride();
    for (m, mf) in mats.iter_mut().enumerate() {
        if !fixed[m] {
            continue;
        }
        for k in ranges[2].clone() {
            for j in ranges[1].clone() {
                for i in ranges[0].clone() {
                    let c = i + j * cs[1] + k * cs[2];
                    let (vol, mass) = (mf.vf[c], mf.density[c]);
                    if mass <= 0.0 {
                        continue;
                    }
                    // a fraction above 1 (particles pressed into each other) is clamped and
                    // its mass kept in the cell at the higher density
                    let v = grid.volume(i, j, k);
                    mf.vf[c] = (vol / v).min(1.0);
                    mf.density[c] = if vol > v { mass / v } else { mass / vol };
                    mf.sie[c] /= mass;
                    if !mf.extra.is_empty() {
                        for q in 0..6 {
                            mf.extra[q][c] /= vol;
                        }
                        mf.extra[PLASTIC_STRAIN][c] /= mass;
                    }
                }
            }
        }
    }
}

/// One axis of a particle's share of the node masses: the node mass is 1/8 of each cell
/// around it, so the share of node i is (o(i-1) + o(i)) / (2 dl) with o the overlaps of the
/// influence interval with the cells. Returns the first node and up to 5 weights.
#[inline]
fn node_weights(nodes: &[f64], cells: &std::ops::Range<usize>, x: f64, dl: f64, first: usize) -> [f64; 5] {
    let (ov, n) = crate::rebar::axis_overlaps(nodes, cells, x, x - 0.5 * dl, x + 0.5 * dl, false);
    let mut w = [0.0; 5];
    for &(i, o) in &ov[..n] {
        for node in [i, i + 1] {
            if let Some(slot) = node.checked_sub(first).filter(|s| *s < 5) {
                w[slot] += 0.5 * o / dl;
            }
        }
    }
    w
}

/// Per axis, the first node of particle `n`'s node weight span and its weights
/// ([`node_weights`]) at centre `x`, over the cells `cells`.
#[inline]
fn node_span(
    grid: &Grid,
    cells: &[std::ops::Range<usize>; 3],
    x: [f64; 3],
    dl: [f64; 3],
) -> ([usize; 3], [[f64; 5]; 3]) {
    let mut first = [0usize; 3];
    let mut w = [[0.0; 5]; 3];
    for d in 0..3 {
        let nodes = &grid.nodes[d];
        let r = &cells[d];
        let c = first_cell(nodes, r, x[d] - 0.5 * dl[d]);
        first[d] = c;
        w[d] = node_weights(nodes, r, x[d], dl[d], c);
    }
    (first, w)
}

/// The cell of the domain range `r` holding coordinate `lo` (the first of a particle's node
/// weight span, `node_weights`); below or above the range, its first or last cell.
#[inline]
fn first_cell(nodes: &[f64], r: &std::ops::Range<usize>, lo: f64) -> usize {
    (nodes[r.start..=r.end].partition_point(|&v| v <= lo).saturating_sub(1) + r.start).min(r.end - 1)
}

/// Moves the rebar's share of the node masses from the particles' places at the start of the
/// step to their new places, with its momentum: each particle's mass leaves the nodes whose
/// share falls at those nodes' own velocity (so their velocity is unchanged, nothing is
/// extrapolated) and arrives at the nodes whose share rises in proportion to the rise, carrying
/// the momentum that left. Total momentum is conserved to round-off; a receiving node's
/// velocity becomes the mass-weighted mean of what it held and what arrived. Node masses are
/// 1/8 of each cell around the node (`mats` still holds the rebar at its old place). Normal
/// velocities on symmetry faces stay zero.
///
/// The move conserves momentum but not kinetic energy: a particle's mass leaves its nodes as
/// one parcel at their mass-weighted mean velocity, and each receiving node mixes what arrives
/// with what it holds (as the remap's momentum transport does, whose defect `advec_mom`
/// returns as heat). Both losses are recorded, exactly: the parcel's in `parcel_loss`, each
/// node's per unit of its rebar mass after the move in `node_mixing_loss` (complete at the
/// nodes a box owns, as the velocities are); [`mixing_heat`] returns them to the particles.
pub fn move_momentum(
    grid: &Grid,
    bc: &Boundaries,
    rebar: &mut Rebar,
    mats: &[MaterialFields],
    vel: &mut [Vec<f64>; 3],
) {
    let cells = cell_ranges(grid);
    let Rebar {
        particles: p,
        before,
        node_mass_change: dm,
        node_momentum_change: dp,
        node_mass_out: dm_out,
        node_energy_in: ke_in,
        node_mixing_loss: loss,
        parcel_loss,
        touched,
        mass_before,
        fixed,
        ..
    } = rebar;
    let ns = grid.nstride();
    touched.clear();
    parcel_loss.clear();
    parcel_loss.resize(p.len(), 0.0);
    for n in 0..p.len() {
        let (old, new) = ([before[0][n], before[1][n], before[2][n]], p.centre(n));
        let dl = p.edges(n);
        // per axis: the node range both places touch (at most 5 nodes) and the two weight rows
        let mut first = [0usize; 3];
        let mut wo = [[0.0; 5]; 3];
        let mut wn = [[0.0; 5]; 3];
        for d in 0..3 {
            let nodes = &grid.nodes[d];
            let lo = old[d].min(new[d]) - 0.5 * dl[d];
            let r = &cells[d];
            let c = first_cell(nodes, r, lo);
            first[d] = c;
            wo[d] = node_weights(nodes, r, old[d], dl[d], c);
            wn[d] = node_weights(nodes, r, new[d], dl[d], c);
        }
        let m = p.mass[n];
        // per axis, the nodes with a weight at either place (elsewhere both weights are 0, so
        // dw is 0 and the loop below skips the node: the same sums in the same order)
        let span: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| {
            let used = |a: &usize| wo[d][*a] != 0.0 || wn[d][*a] != 0.0;
            let lo = (0..5).find(used).unwrap_or(0);
            let hi = (0..5).rev().find(used).map_or(0, |h| h + 1);
            lo..hi.max(lo)
        });
        let (mut out_m, mut in_w, mut out_p, mut out_ke, mut parcel_ke) = (0.0, 0.0, [0.0; 3], 0.0, 0.0);
        for pass in 0..2 {
            for c in span[2].clone() {
                for b in span[1].clone() {
                    for a in span[0].clone() {
                        let w_old = wo[0][a] * wo[1][b] * wo[2][c];
                        let w_new = wn[0][a] * wn[1][b] * wn[2][c];
                        let dw = w_new - w_old;
                        if dw == 0.0 {
                            continue;
                        }
                        let node = (first[0] + a) + (first[1] + b) * ns[1] + (first[2] + c) * ns[2];
                        if pass == 0 && dw < 0.0 {
                            let lost = -dw * m;
                            out_m += lost;
                            dm[node] -= lost;
                            dm_out[node] += lost;
                            for d in 0..3 {
                                out_p[d] += lost * vel[d][node];
                                dp[d][node] -= lost * vel[d][node];
                                out_ke += 0.5 * lost * vel[d][node] * vel[d][node];
                            }
                            touched.push(node);
                        } else if pass == 0 {
                            in_w += dw;
                        } else if dw > 0.0 {
                            let share = dw / in_w;
                            dm[node] += share * out_m;
                            for d in 0..3 {
                                dp[d][node] += share * out_p[d];
                            }
                            // the parcel's kinetic energy, |out_p|^2 / (2 out_m), by share
                            ke_in[node] += share * parcel_ke;
                            touched.push(node);
                        }
                    }
                }
            }
            if in_w <= 0.0 {
                break;
            }
            if pass == 0 && out_m > 0.0 {
                parcel_ke = 0.5 * (out_p[0] * out_p[0] + out_p[1] * out_p[1] + out_p[2] * out_p[2]) / out_m;
                parcel_loss[n] = out_ke - parcel_ke;
            }
        }
    }
    touched.sort_unstable();
    touched.dedup();
    let inside: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.domain_cells(d));
    let cs = grid.cstride();
    for &node in touched.iter() {
        let (k, j, i) = (node / ns[2], (node % ns[2]) / ns[1], node % ns[1]);
        let (mut mass, mut mass_rebar) = (0.0, 0.0);
        for dk in 0..2 {
            for dj in 0..2 {
                for di in 0..2 {
                    let (ci, cj, ck) = (i + di, j + dj, k + dk);
                    if ci == 0 || cj == 0 || ck == 0 {
                        continue;
                    }
                    let (ci, cj, ck) = (ci - 1, cj - 1, ck - 1);
                    if !(inside[0].contains(&ci) && inside[1].contains(&cj) && inside[2].contains(&ck)) {
                        continue;
                    }
                    let c = ci + cj * cs[1] + ck * cs[2];
                    let v = grid.volume(ci, cj, ck);
                    for (m, mf) in mats.iter().enumerate().filter(|(_, m)| !m.is_void()) {
                        let mm = if mf.carried { mass_before[m][c] } else { mf.vf_at(c) * mf.density[c] * v };
                        mass += mm;
                        if fixed[m] {
                            mass_rebar += mm;
                        }
                    }
                }
            }
        }
        let (mass, mass_rebar) = (0.125 * mass, 0.125 * mass_rebar);
        let after = mass + dm[node];
        let idx = [i, j, k];
        // kinetic energy before: what stayed (at the node's velocity) and what arrived
        let mut ke = ke_in[node];
        for d in 0..3 {
            ke += 0.5 * (mass - dm_out[node]) * vel[d][node] * vel[d][node];
        }
        for d in 0..3 {
            let wall = (0..2).any(|side| {
                let face = if side == 0 { grid.nrange(d).start } else { grid.nrange(d).end - 1 };
                idx[d] == face && grid.at_domain_face(d, side) && bc[d][side] == BoundaryKind::Symmetry
            });
            // a node the rebar left keeps its velocity (its remaining mass is round-off)
            if wall {
                vel[d][node] = 0.0;
            } else if after > 1e-9 * mass && after > 0.0 {
                // (mass v + dp) / after, as an increment: what arrived at the node's own
                // velocity leaves it unchanged to round-off of the difference only
                vel[d][node] += (dp[d][node] - dm[node] * vel[d][node]) / after;
            }
            dp[d][node] = 0.0;
            ke -= 0.5 * after * vel[d][node] * vel[d][node];
        }
        let rebar_after = mass_rebar + dm[node];
        loss[node] = if rebar_after > 0.0 { ke / rebar_after } else { 0.0 };
        dm[node] = 0.0;
        dm_out[node] = 0.0;
        ke_in[node] = 0.0;
    }
}

/// Returns the kinetic energy [`move_momentum`] lost to the particles as internal energy: each
/// particle its own parcel's loss, and each node's loss shared among the particles by their
/// mass at the node after the move (the node weights at their new places). Every box holding
/// a particle computes the same heat, given `node_mixing_loss` valid in the ghost layers (the
/// driver exchanges it), so the particles' copies stay identical.
pub fn mixing_heat(grid: &Grid, rebar: &mut Rebar) {
    let cells = cell_ranges(grid);
    let Rebar { particles: p, node_mixing_loss: loss, parcel_loss, touched, .. } = rebar;
    let ns = grid.nstride();
    for n in 0..p.len() {
        let (first, w) = node_span(grid, &cells, p.centre(n), p.edges(n));
        let mut per_mass = 0.0;
        for (c, wc) in w[2].iter().enumerate().filter(|(_, w)| **w != 0.0) {
            for (b, wb) in w[1].iter().enumerate().filter(|(_, w)| **w != 0.0) {
                for (a, wa) in w[0].iter().enumerate().filter(|(_, w)| **w != 0.0) {
                    let node = (first[0] + a) + (first[1] + b) * ns[1] + (first[2] + c) * ns[2];
                    per_mass += wa * wb * wc * loss[node];
                }
            }
        }
        p.sie[n] += parcel_loss[n] / p.mass[n] + per_mass;
    }
    for &node in touched.iter() {
        loss[node] = 0.0;
    }
}

/// The other materials fill what the particle-carried ones leave in every cell: all of them
/// (the void included) are scaled by the same factor to 1 - f_rebar, the massive ones keeping
/// their mass (density / factor) with the trapezoidal p dV work in their internal energy. With
/// the remap moving the bar's volume by the particles' own face crossings (`face_flux`) the
/// mismatch left here is the difference between the particles' and the cells' volume change:
/// the work is then a few J in the strike scene (it was 1.6 times the scene's energy when the
/// remap gave the others a fixed share of each face and this fill made up the difference; see
/// docs/VALIDATION.md "Rebar"). No massive material is compressed in one step beyond half its
/// volume, nor beyond the rebar's pressure in the cell (or its own, if higher): a residue of
/// concrete in a cell the bar fills is otherwise compressed every step until its pressure
/// diverges. What still does not fit squeezes the rebar's share of that cell (its cell density
/// rises, mass kept, until the next deposit). With `initial`, the overlap is removed instead
/// (densities kept, the mass painted there dropped), as the projectile's volume is carved at
/// initialisation. Returns the work done in this box's own cells, J (positive: compression),
/// summed exactly (the ghost cells' share is their owner's).
pub fn fill_remainder(
    grid: &Grid,
    fixed: &[bool],
    void: usize,
    models: &[Model],
    mats: &mut [MaterialFields],
    initial: bool,
) -> crate::exact::ExactSum {
    let ranges = cell_ranges(grid);
    let cs = grid.cstride();
    let nm = mats.len();
    let mut work = crate::exact::ExactSum::new();
    let own: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.irange(d));
    for k in ranges[2].clone() {
        for j in ranges[1].clone() {
            for i in ranges[0].clone() {
                let c = i + j * cs[1] + k * cs[2];
                let bar: f64 = (0..nm).filter(|&m| fixed[m]).map(|m| mats[m].vf[c]).sum();
                let others: f64 = (0..nm).filter(|&m| !fixed[m]).map(|m| mats[m].vf[c]).sum();
                let room = 1.0 - bar;
                if others == room {
                    continue;
                }
                if others <= 0.0 {
                    // nothing else in the cell: the void takes the room
                    mats[void].vf[c] = room.max(0.0);
                    continue;
                }
                // massive materials follow the common factor down to half their volume per
                // step; the void follows it exactly and takes what the limit leaves over
                let want = room / others;
                // the rebar's pressure: no other material is pressed beyond it (or beyond its
                // own pressure, if higher) by the fill; the rebar takes the rest (below)
                let bar_pressure = (0..nm)
                    .filter(|&m| fixed[m] && mats[m].vf[c] > 0.0)
                    .map(|m| crate::materials::eos(&models[m], mats[m].density[c], mats[m].sie[c], (0.0, 0.0)).0)
                    .fold(f64::NEG_INFINITY, f64::max);
                let v = grid.volume(i, j, k);
                let mut solid = 0.0;
                for m in (0..nm).filter(|&m| !fixed[m] && m != void) {
                    let mf = &mut mats[m];
                    let f = mf.vf[c];
                    if f <= 0.0 {
                        continue;
                    }
                    if initial {
                        let scale = want.max(0.0);
                        mf.vf[c] = f * scale;
                        solid += f * scale;
                        if scale == 0.0 {
                            mf.density[c] = 0.0;
                            mf.sie[c] = 0.0;
                        }
                        continue;
                    }
                    let (rho, e) = (mf.density[c], mf.sie[c]);
                    let hist = mf.history(c);
                    let pressure = |scale: f64| crate::materials::eos(&models[m], rho / scale, e, hist).0;
                    let p0 = pressure(1.0);
                    let mut scale = want.max(0.5);
                    let limit = bar_pressure.max(p0);
                    if scale < 1.0 && pressure(scale) > limit {
                        // bisect for the compression that reaches the limit (a residue of
                        // concrete in a cell the bar fills was otherwise halved in volume,
                        // doubling its density, every step: 30 times the reference density and
                        // 1e15 Pa within 30 steps)
                        let (mut lo, mut hi) = (scale, 1.0);
                        for _ in 0..30 {
                            let mid = 0.5 * (lo + hi);
                            if pressure(mid) > limit {
                                lo = mid;
                            } else {
                                hi = mid;
                            }
                        }
                        scale = hi;
                    }
                    mf.vf[c] = f * scale;
                    solid += f * scale;
                    let p1 = pressure(scale);
                    let w = 0.5 * (p0 + p1) * f * v * (1.0 - scale);
                    mf.density[c] = rho / scale;
                    mf.sie[c] = e + w / (rho * f * v);
                    if own[0].contains(&i) && own[1].contains(&j) && own[2].contains(&k) {
                        work.add(w);
                    }
                }
                let fv = mats[void].vf[c];
                mats[void].vf[c] = if want >= 1.0 { fv * want } else { (room - solid).clamp(0.0, fv.max(0.0)) };
                let others = solid + mats[void].vf[c];
                let left = 1.0 - others;
                if left < bar && bar > 0.0 {
                    let squeeze = left.max(0.0) / bar;
                    for m in (0..nm).filter(|&m| fixed[m]) {
                        let mf = &mut mats[m];
                        if mf.vf[c] > 0.0 && squeeze > 0.0 {
                            mf.density[c] /= squeeze;
                        }
                        mf.vf[c] *= squeeze;
                    }
                }
            }
        }
    }
    work
}
