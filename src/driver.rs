//! The time-step driver: the whole algorithm of one cycle reads as the sequence of kernels
//! (as CloverLeaf's hydro.f90 does), with the halo refreshes each kernel needs declared here,
//! the stable time step, the per-kernel timers and the after-step health check.
//!
//! One cycle: eos -> viscosity -> dt -> PdV predictor -> eos at the half step -> accelerate ->
//! flux_calc -> strength (deviatoric stress, HJC shear damage) -> PdV corrector (+ free-surface
//! relaxation) -> HJC compaction -> remap sweeps (x, y, z on even cycles, z, y, x on odd ones), each
//! sweep = advec_cell + advec_mom (+ kinetic energy fix). The cycle's eos and viscosity are
//! computed at the end of the cycle before (`update_eos`, `update_viscosity`), so that the
//! fields between cycles are the current state's and their arrays can hold the remap's work
//! while it runs (`Fields::swap_remap_loan`); `prepare` computes them only when not fresh.

use std::time::Instant;

use crate::error::{CelError, Result, Status};
use crate::fields::Fields;
use crate::kernels::halo::{self, Boundaries, CELL, NODE, face};
use crate::kernels::summary::Totals;
use crate::kernels::viscosity::ViscosityCoefficients;
use crate::kernels::{
    accelerate, advec_cell, advec_mom, calc_dt, couple, crossing, eos, flux_calc, hourglass, pdv, strength, summary,
    viscosity,
};
use crate::materials::{Material, Model};
use crate::mesh::Grid;

/// Kernel names, in the order of the timer table.
pub const KERNELS: [&str; 12] = [
    "eos",
    "viscosity",
    "calc_dt",
    "pdv",
    "accelerate",
    "flux_calc",
    "advec_cell",
    "advec_mom",
    "halo+check",
    "strength",
    "projectile",
    "rebar",
];

/// Numerical controls of the run.
#[derive(Clone, Debug, PartialEq)]
pub struct Controls {
    /// CFL number (0, 1).
    pub cfl: f64,
    /// Largest ratio dt(n+1)/dt(n).
    pub dt_growth: f64,
    /// First step as a fraction of the stable step.
    pub dt_initial_fraction: f64,
    /// A step below this fraction of the first step is reported as a collapse.
    pub dt_min_fraction: f64,
    /// Upper bound on any step, s.
    pub dt_max: f64,
    /// Artificial viscosity coefficients.
    pub viscosity: ViscosityCoefficients,
    /// Return the kinetic energy lost by the momentum remap to internal energy.
    pub kinetic_energy_fix: bool,
    /// Accept a CFL number of 1 or more (control `cfl_unchecked`): only for building scenes
    /// that must go unstable (the health-check tests); off by default.
    pub cfl_unchecked: bool,
    /// Hourglass viscosity coefficient kappa (control `hourglass`, `kernels::hourglass`);
    /// acts only in scenes with a strength material; 0 switches it off.
    pub hourglass: f64,
    /// Width of the band of nodes outside the projectile's surface that the contact
    /// constraint acts on, in cells (control `contact_band`, `kernels::couple`).
    pub contact_band: f64,
    /// The projectile pays the exclusion's compression work (control `exclusion_paid`,
    /// `couple::pay_exclusion`); off: the work is the coupling's reported energy gap.
    pub exclusion_paid: bool,
    /// Relax the pressures of the gases and Mie-Grueneisen materials sharing a cell after the
    /// Lagrangian phase (control `pressure_relaxation`, `pdv::relax_pressures`); default on.
    pub pressure_relaxation: bool,
    /// Share the volume leaving a mixed cell by compressive (Hyper-C) face fractions instead of
    /// van Leer ones (control `interface_compression`, `advec_cell::hyper_c`); default on.
    pub interface_compression: bool,
}

impl Default for Controls {
    fn default() -> Self {
        Controls {
            cfl: 0.5,
            dt_growth: 1.1,
            dt_initial_fraction: 0.1,
            dt_min_fraction: 1e-6,
            dt_max: f64::INFINITY,
            viscosity: ViscosityCoefficients::default(),
            kinetic_energy_fix: true,
            cfl_unchecked: false,
            hourglass: crate::kernels::hourglass::DEFAULT_KAPPA,
            contact_band: crate::kernels::couple::DEFAULT_CONTACT_BAND,
            exclusion_paid: false,
            pressure_relaxation: true,
            interface_compression: true,
        }
    }
}

/// The cell that limits the time step: the limit, the cell's global (i, j, k) index and its
/// material of largest volume fraction (void excluded).
pub type DtLimitCell = (calc_dt::Limit, [usize; 3], Option<usize>);

/// Particle quantities by name (`crate::rebar::QUANTITIES`), one value per particle in id order.
pub type ParticleColumns = Vec<(&'static str, Vec<f64>)>;

/// Solver state of an initialised simulation.
pub struct Solver {
    /// The padded local box.
    pub grid: Grid,
    /// Field arrays.
    pub fields: Fields,
    /// Declared materials.
    pub materials: Vec<Material>,
    /// Models, indexed like `materials` (kernels take these).
    pub models: Vec<Model>,
    /// Strength models, indexed like `materials`.
    pub strengths: Vec<crate::materials::Strength>,
    /// Shear modulus per material (0 without strength), for the wave speed.
    pub shear: Vec<f64>,
    /// Fuzzy-remap priority groups (highest priority first).
    pub groups: Vec<Vec<usize>>,
    /// Boundary kinds of the domain's faces.
    pub bc: Boundaries,
    /// This box's faces: boundary kinds as the kernels see them, neighbouring ranks, the
    /// communicator (a single box: `Edges::serial(bc)`).
    pub edges: halo::Edges,
    /// The decomposition of the domain over the ranks (1x1x1 for a single box).
    pub decomposition: crate::comm::Decomposition,
    /// The whole domain's grid (the box's `grid` is a slice of it).
    pub global_grid: Grid,
    /// Numerical controls.
    pub controls: Controls,
    /// Simulated time, s.
    pub time: f64,
    /// Completed cycles.
    pub cycle: u64,
    /// Last step taken, s (0 before the first).
    pub dt_last: f64,
    /// First step taken, s.
    pub dt_first: f64,
    /// The cell that set a step below the collapse limit (see [`Solver::dt_limit_report`]),
    /// for the error the health check raises.
    pub dt_collapse: Option<String>,
    /// Work array of the exclusion payment (`couple::pay_exclusion`'s `solved`), allocated at
    /// the first payment; not part of the state.
    pub pay_solved: Vec<f64>,
    /// Totals at initialisation.
    pub initial: Totals,
    /// Seconds spent per kernel (see [`KERNELS`]).
    pub timers: [f64; KERNELS.len()],
    /// Lowest specific internal energy accepted per material by the health check, J/kg.
    pub sie_floor: Vec<f64>,
    /// Total energy the kinetic-energy fix could not balance (J, summed over the run; positive
    /// = created): kinetic energy the remap created in cells with no internal energy to pay
    /// for it, minus the loss returned to dust-only cells. With closed boundaries, total energy
    /// minus this is conserved to round-off.
    pub energy_unbalanced: crate::exact::ExactSum,
    /// Energy the `non_reflecting` faces' dashpots took out of the domain (J, summed over the
    /// run, this rank's nodes; `accelerate::absorbed_work`): zero without such faces.
    pub energy_absorbed: crate::exact::ExactSum,
    /// Mass, momentum and energy that came in through the open faces (summed over the run,
    /// this rank's part; `kernels::crossing`, and `accelerate::ghost_exchange` for the
    /// Lagrangian phase; into the domain positive): all zero when every face is a symmetry
    /// plane. The dashpots' share is `energy_absorbed`, not this.
    pub crossing: crate::kernels::crossing::Crossing,
    /// Scratch: the open faces' node velocities before a remap sweep.
    pub crossing_saved: crossing::Saved,
    /// The rigid projectile, if the scene has one.
    pub projectile: Option<crate::projectile::Coupled>,
    /// The rebar particles, if the scene has bars.
    pub rebar: Option<crate::kernels::particles::Rebar>,
    /// True when the mixture arrays (density, pressure, sound speed, deviatoric stress) belong
    /// to the current state: set by [`Solver::update_eos`] at the end of every cycle (so fields
    /// read, written or viewed between cycles are current), cleared when a cycle starts, and
    /// `prepare` does not recompute them while set (one eos pass per cycle either way).
    pub eos_fresh: bool,
    /// The same for the viscosities ([`Solver::update_viscosity`]).
    pub viscosity_fresh: bool,
    /// Set by [`Solver::poison_stale_ghosts`] (a checking aid, off in every run).
    pub poison_ghosts: bool,
}

macro_rules! timed {
    ($self:ident, $slot:expr, $e:expr) => {{
        let t0 = Instant::now();
        let r = $e;
        $self.timers[$slot] += t0.elapsed().as_secs_f64();
        r
    }};
}

/// Sets every ghost of a material's state arrays to NaN (`Solver::poison_stale_ghosts`).
fn poison_material(grid: &Grid, mf: &mut crate::fields::MaterialFields) {
    for a in mf.arrays_mut() {
        halo::poison(grid, a, CELL);
    }
}

impl Solver {
    /// True when any material has mass (otherwise stepping only advances the clock).
    fn has_mass(&self) -> bool {
        self.materials.iter().any(|m| !m.is_void())
    }

    /// Refreshes the ghosts of the material state arrays across the faces normal to `dir`: the
    /// remap sweep along `dir` reads its cells' neighbours along `dir` only, so the other axes'
    /// ghost layers (the most costly, for x: one strided touch per row) are not refreshed. No
    /// kernel reads the material ghosts outside the sweeps except through its own refresh or
    /// exchange (`poison_stale_ghosts` checks that).
    fn halo_materials(&mut self, dir: usize) {
        let (g, edges) = (&self.grid, &self.edges);
        for mf in &mut self.fields.mats {
            if self.poison_ghosts {
                poison_material(g, mf);
            }
            halo::refresh_axis(g, &mut mf.vf, CELL, halo::EVEN, edges, dir);
            halo::refresh_axis(g, &mut mf.density, CELL, halo::EVEN, edges, dir);
            halo::refresh_axis(g, &mut mf.sie, CELL, halo::EVEN, edges, dir);
            for (q, a) in mf.extra.iter_mut().enumerate() {
                let parity = if q < 6 {
                    let (x, y) = strength::COMPONENTS[q];
                    halo::odd2(x, y)
                } else {
                    halo::EVEN
                };
                halo::refresh_axis(g, a, CELL, parity, edges, dir);
            }
        }
    }

    /// Checking aid: when on, every ghost of the material state arrays is set to NaN before each
    /// sweep's refresh and after the remap, and every ghost of the node velocities before each
    /// momentum sweep's refresh, so a kernel that reads such a ghost nobody refreshed for it
    /// turns the result into NaN (tests compare such a run bit for bit with an
    /// ordinary one). Off by default; it costs a pass over every array per sweep.
    #[doc(hidden)]
    pub fn poison_stale_ghosts(&mut self, on: bool) {
        self.poison_ghosts = on;
    }

    fn halo_velocity(&mut self, which1: bool) {
        let (g, edges) = (&self.grid, &self.edges);
        let v = if which1 { &mut self.fields.velocity1 } else { &mut self.fields.velocity0 };
        for (d, a) in v.iter_mut().enumerate() {
            halo::refresh(g, a, NODE, halo::odd(d), edges);
        }
    }

    /// Refreshes the end-of-step velocities' ghosts across the faces normal to `dir` only (what
    /// the momentum sweep along `dir` reads); poisoned first under `poison_stale_ghosts`.
    fn halo_velocity1_along(&mut self, dir: usize) {
        let (g, edges) = (&self.grid, &self.edges);
        for (d, a) in self.fields.velocity1.iter_mut().enumerate() {
            if self.poison_ghosts {
                halo::poison(g, a, NODE);
            }
            halo::refresh_axis(g, a, NODE, halo::odd(d), edges, dir);
        }
    }

    /// The hourglass coefficient when the control acts: a scene with strength and kappa > 0.
    fn hourglass_kappa(&self) -> Option<f64> {
        (!self.fields.stress.is_empty() && self.controls.hourglass > 0.0).then_some(self.controls.hourglass)
    }

    /// Mixture density/pressure/sound speed of the interior, ghosts refreshed.
    pub fn update_eos(&mut self) {
        self.eos_fresh = true;
        let f = &mut self.fields;
        let occ = self.projectile.as_ref().map_or(&[][..], |p| &p.fraction[..]);
        eos::update(
            &self.grid,
            &self.models,
            &self.shear,
            &f.mats,
            occ,
            &mut f.density,
            &mut f.pressure,
            &mut f.sound_speed,
        );
        for a in [&mut f.density, &mut f.pressure, &mut f.sound_speed] {
            halo::refresh(&self.grid, a, CELL, halo::EVEN, &self.edges);
        }
        if !f.stress.is_empty() {
            strength::mix(&self.grid, &f.mats, &mut f.stress);
            for (q, a) in f.stress.iter_mut().enumerate() {
                let (x, y) = strength::COMPONENTS[q];
                halo::refresh(&self.grid, a, CELL, halo::odd2(x, y), &self.edges);
            }
        }
    }

    /// The artificial viscosity of the current state (what the next step uses), ghosts
    /// refreshed. Run at the end of every cycle after `update_eos` (its arrays hold remap work
    /// during the remap, `Fields::swap_remap_loan`), so a field read between cycles is current.
    pub fn update_viscosity(&mut self) {
        self.viscosity_fresh = true;
        let f = &mut self.fields;
        viscosity::update(
            &self.grid,
            self.controls.viscosity,
            &f.mats,
            &f.density,
            &f.sound_speed,
            &f.velocity0,
            &mut f.viscosity,
        );
        for a in f.viscosity.iter_mut() {
            halo::refresh(&self.grid, a, CELL, halo::EVEN, &self.edges);
        }
    }

    /// Stable step from the current state (eos and viscosity must be current), CFL applied.
    pub fn stable_dt(&self) -> f64 {
        let f = &self.fields;
        let raw = calc_dt::stable(&self.grid, &f.density, &f.sound_speed, &f.viscosity, &f.velocity0);
        (self.controls.cfl * self.edges.comm.min(raw)).min(self.controls.dt_max)
    }

    /// Global (i, j, k) of storage cell `c` (0-based, interior cells only).
    pub fn global_cell(&self, c: usize) -> [usize; 3] {
        let g = &self.grid;
        let s = g.cstride();
        let (k, r) = (c / s[2], c % s[2]);
        let (j, i) = (r / s[1], r % s[1]);
        let gh = crate::mesh::GHOST;
        [i - gh + g.offset[0], j - gh + g.offset[1], k - gh + g.offset[2]]
    }

    /// Which cell of this rank's box limits the stable step, and why: its global index, the axis,
    /// the width, sound speed, viscous speed sqrt(2q/rho), flow speed and mixture pressure, and
    /// the materials in it (volume fraction, density, specific internal energy; HJC history). `None` when the box holds no mass. Computed from the
    /// state [`Solver::prepare`] left (call it after `prepare`, before `advance`); serial, for
    /// reports only.
    pub fn dt_limit_report(&self) -> Option<String> {
        self.dt_limit().map(|(_, r)| r)
    }

    /// The limiting cell of this rank's box (see [`Solver::dt_limit_report`]), its global index
    /// and its material of largest volume fraction (void excluded).
    pub fn dt_limit_cell(&self) -> Option<DtLimitCell> {
        let f = &self.fields;
        let l = calc_dt::limiting(&self.grid, &f.density, &f.sound_speed, &f.viscosity, &f.velocity0)?;
        let main = (0..f.mats.len())
            .filter(|&m| !f.mats[m].is_void())
            .max_by(|&a, &b| f.mats[a].vf_at(l.cell).total_cmp(&f.mats[b].vf_at(l.cell)).then(b.cmp(&a)));
        Some((l, self.global_cell(l.cell), main))
    }

    /// [`Solver::dt_limit_report`] with the limit itself.
    fn dt_limit(&self) -> Option<(calc_dt::Limit, String)> {
        let f = &self.fields;
        let (l, _, _) = self.dt_limit_cell()?;
        let [i, j, k] = self.global_cell(l.cell);
        let parts: Vec<String> = f
            .mats
            .iter()
            .enumerate()
            .filter(|(_, mf)| !mf.is_void() && mf.vf_at(l.cell) > 0.0)
            .map(|(m, mf)| {
                let mut t = format!(
                    "{} vf {:.3e} rho {:.4e} e {:.3e}",
                    self.materials[m].name,
                    mf.vf_at(l.cell),
                    mf.density[l.cell],
                    mf.sie[l.cell]
                );
                if matches!(self.models[m], crate::materials::Model::Hjc(_)) {
                    let (mu_max, damage) = mf.history(l.cell);
                    t += &format!(" mu_max {mu_max:.3e} D {damage:.3}");
                }
                t
            })
            .collect();
        let report = format!(
            "cell ({i}, {j}, {k}) along {}: width {:.3e} m, c {:.4e} m/s, sqrt(2q/rho) {:.4e} m/s, |u| {:.4e} m/s, p {:.3e} Pa [{}]",
            ["x", "y", "z"][l.axis],
            l.width,
            l.sound_speed,
            l.viscous_speed,
            l.flow_speed,
            f.pressure[l.cell],
            parts.join("; ")
        );
        Some((l, report))
    }

    /// Prepares a step: eos, viscosity and the stable step (with the growth limit). Returns the
    /// step the solver would take, before any cap from the caller.
    pub fn prepare(&mut self) -> f64 {
        if !self.has_mass() {
            return self.controls.dt_max;
        }
        if !self.eos_fresh {
            timed!(self, 0, self.update_eos());
        }
        if !self.viscosity_fresh {
            timed!(self, 1, self.update_viscosity());
        }
        let mut dt = timed!(self, 2, self.stable_dt());
        if self.dt_last > 0.0 {
            dt = dt.min(self.controls.dt_growth * self.dt_last);
        } else {
            dt *= self.controls.dt_initial_fraction;
        }
        // under MPI only the rank whose box sets the step raises it (its message names the cell)
        let collapse_here = self.dt_collapse.is_some() || self.edges.comm.size() == 1;
        if self.dt_first > 0.0 && dt < self.controls.dt_min_fraction * self.dt_first && collapse_here {
            // the step is about to be refused: name the cell now, while the state is the one
            // that set the step (on the rank whose box holds it)
            self.dt_collapse =
                self.dt_limit().filter(|(l, _)| self.controls.cfl * l.time <= dt * (1.0 + 1e-12)).map(|(_, r)| r);
        }
        dt
    }

    /// Advances one cycle with step `dt` (from [`Solver::prepare`], possibly reduced).
    pub fn advance(&mut self, dt: f64) -> Result<()> {
        if dt == f64::INFINITY && !self.has_mass() {
            // an argument error, not an instability: the handle stays usable
            return Err(CelError::arg(
                "dt_max",
                format!(
                    "cycle {}: the grid holds no mass, so it has no stable time step; set the \
                     control dt_max or step with cel_sim_advance_to",
                    self.cycle
                ),
            ));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(CelError::new(
                Status::ErrUnstable,
                format!("cycle {}: time step {dt} is not positive and finite", self.cycle),
            ));
        }
        if self.has_mass() {
            self.eos_fresh = false;
            self.viscosity_fresh = false;
            if let Some(rb) = &mut self.rebar {
                crate::kernels::particles::record_start(&self.grid, rb, &self.fields.mats);
            }
            self.lagrange(dt);
            if self.rebar.is_some() {
                timed!(self, 11, self.move_particles(dt))?;
            }
            self.remap();
            if self.rebar.is_some() {
                timed!(self, 11, self.redeposit_particles())?;
            }
            if self.projectile.is_some() {
                timed!(self, 10, self.move_projectile(dt));
            }
            timed!(self, 8, self.edges.comm.agree(self.check(dt)))?;
            timed!(self, 0, self.update_eos());
        }
        std::mem::swap(&mut self.fields.velocity0, &mut self.fields.velocity1);
        if self.has_mass() {
            timed!(self, 1, self.update_viscosity());
        }
        if self.dt_first == 0.0 {
            self.dt_first = dt;
        }
        self.dt_last = dt;
        self.time += dt;
        self.cycle += 1;
        Ok(())
    }

    fn lagrange(&mut self, dt: f64) {
        let kappa = self.hourglass_kappa();
        let (g, edges) = (&self.grid, &self.edges);
        let bc = &edges.bc;
        let f = &mut self.fields;
        // the half-step pressures live in the mass face fluxes, dead until the remap
        f.swap_pressure_loan();
        timed!(self, 3, {
            let occ = self.projectile.as_ref().map_or(&[][..], |p| &p.fraction[..]);
            pdv::predict(g, dt, &self.models, &mut f.mats, occ, &f.velocity0, &f.viscosity, &mut f.pressure);
            halo::refresh(g, &mut f.pressure, CELL, halo::EVEN, edges);
        });
        timed!(self, 4, {
            if kappa.is_some() {
                // the hourglass control reads the void fraction of the ghost cells too
                if let Some(v) = f.mats.iter_mut().find(|m| m.is_void()) {
                    halo::refresh(g, &mut v.vf, CELL, halo::EVEN, edges);
                }
            }
            let occupied = self.projectile.as_ref().map_or(&[][..], |p| &p.fraction[..]);
            let cells = kappa.map(|kappa| hourglass::Cells {
                kappa,
                density: &f.density,
                sound_speed: &f.sound_speed,
                occupied,
            });
            let forces = accelerate::NodeForces {
                density: &f.density,
                pressure: &f.pressure,
                viscosity: &f.viscosity,
                stress: &f.stress,
                vel0: &f.velocity0,
                hourglass: cells.as_ref().map(|c| (c, hourglass::void_fraction(&f.mats))),
                impedance: accelerate::Impedance { sound_speed: &f.sound_speed, mats: &f.mats, shear: &self.shear },
            };
            accelerate::update(g, dt, &forces, &mut f.velocity1, bc);
            if bc.iter().flatten().any(|&k| k == halo::BoundaryKind::NonReflecting) {
                accelerate::absorbed_work(g, dt, &forces, bc, &f.velocity1, &mut self.energy_absorbed);
            }
            if bc.iter().flatten().any(|&k| k == halo::BoundaryKind::Outflow) {
                accelerate::ghost_exchange(g, dt, &forces, bc, &f.velocity1, &mut self.crossing);
            }
            for (d, a) in f.velocity1.iter_mut().enumerate() {
                halo::refresh(g, a, NODE, halo::odd(d), edges);
            }
        });
        if let Some(pc) = &mut self.projectile {
            timed!(self, 10, {
                let rho_ref = self.models.iter().filter_map(Model::reference_density).fold(0.0, f64::max);
                let (mut sums, nodes) = couple::constrain(
                    g,
                    &pc.body,
                    &pc.block,
                    pc.mirror,
                    self.controls.contact_band,
                    rho_ref,
                    &f.density,
                    &f.velocity0,
                    &mut f.velocity1,
                    &mut f.mats,
                );
                // every rank applies the same (exactly summed) exchange to its copy of the body
                edges.comm.sum_exact(&mut sums);
                pc.last = couple::Exchange::from_sums(&sums, edges.comm.sum_u64(nodes as u64) as usize);
                for (d, a) in f.velocity1.iter_mut().enumerate() {
                    halo::refresh(g, a, NODE, halo::odd(d), edges);
                }
            });
        }
        timed!(self, 5, {
            flux_calc::update(g, dt, &f.velocity0, &f.velocity1, &mut f.volume_flux);
            for (d, a) in f.volume_flux.iter_mut().enumerate() {
                halo::exchange(g, a, face(d), edges);
            }
        });
        // The strength kernel works on the start-of-step state (its deviatoric work uses the
        // start-of-step material volume, as the stress forces do); the corrector then uses the
        // predictor's stored half-step pressures, untouched by what the strength kernel changes.
        if !f.stress.is_empty() {
            timed!(self, 9, strength::update(g, dt, &self.strengths, &mut f.mats, &f.velocity0, &f.velocity1));
        }
        if let Some(kappa) = kappa {
            let occupied = self.projectile.as_ref().map_or(&[][..], |p| &p.fraction[..]);
            timed!(
                self,
                4,
                hourglass::heat(
                    g,
                    dt,
                    &hourglass::Cells { kappa, density: &f.density, sound_speed: &f.sound_speed, occupied },
                    &f.velocity0,
                    &f.velocity1,
                    &mut f.mats
                )
            );
        }
        timed!(self, 3, {
            let occ = self.projectile.as_ref().map_or(&[][..], |p| &p.fraction[..]);
            pdv::correct(g, &mut f.mats, occ, &f.volume_flux, &f.viscosity);
            let occ = self.projectile.as_ref().map_or(&[][..], |p| &p.fraction[..]);
            pdv::relax_against_void(g, &self.models, &mut f.mats, occ, &f.volume_flux);
            if self.controls.pressure_relaxation && pdv::relaxation_applies(&self.models, &f.mats) {
                pdv::relax_pressures(g, &self.models, &mut f.mats, &f.volume_flux);
            }
            f.swap_pressure_loan();
        });
        if self.strengths.iter().any(|s| matches!(s, crate::materials::Strength::Hjc(_))) {
            timed!(self, 9, strength::compaction(g, &self.strengths, &mut f.mats));
        }
    }

    fn remap(&mut self) {
        let order: [usize; 3] = if self.cycle.is_multiple_of(2) { [0, 1, 2] } else { [2, 1, 0] };
        let mut remaining = [true; 3];
        // the cell work arrays live in the mixture stress, dead until `update_eos`, and the
        // other work arrays in the arrays the remap does not read
        self.fields.swap_cell_loan();
        self.fields.swap_remap_loan();
        for &dir in &order {
            timed!(self, 8, self.halo_materials(dir));
            let open = crossing::any_open(&self.edges.bc);
            if open {
                crossing::before_sweep(&self.grid, &self.edges.bc, &self.fields.velocity1, &mut self.crossing_saved);
            }
            timed!(self, 6, {
                let (g, edges) = (&self.grid, &self.edges);
                let f = &mut self.fields;
                advec_cell::volumes(g, dir, remaining, &f.volume_flux, &mut f.pre_volume, &mut f.post_volume);
                if let Some(rb) = &mut self.rebar {
                    crate::kernels::particles::face_flux(g, rb, dir, remaining.map(|r| !r));
                }
                let carried = self.rebar.as_ref().map_or(&[][..], |r| &r.face_flux[..]);
                advec_cell::fluxes(
                    g,
                    dir,
                    &self.groups,
                    &f.mats,
                    &f.volume_flux[dir],
                    carried,
                    &f.pre_volume,
                    self.controls.interface_compression,
                    &mut f.mat_flux,
                    &mut f.mass_flux,
                );
                advec_cell::update(
                    g,
                    dir,
                    carried,
                    &mut f.mats,
                    &f.mat_flux,
                    &f.pre_volume,
                    &f.post_volume,
                    &mut f.cell_mass,
                );
                halo::refresh(g, &mut f.cell_mass, CELL, halo::EVEN, edges);
                halo::refresh(g, &mut f.mass_flux, face(dir), halo::odd(dir), edges);
                // the extra quantities' face fluxes are read; the momentum work lives in them
                f.swap_momentum_loan();
            });
            // the momentum sweep reads its nodes' neighbours along `dir` only (the full refresh
            // follows the last sweep)
            timed!(self, 8, self.halo_velocity1_along(dir));
            timed!(self, 7, {
                let (g, edges) = (&self.grid, &self.edges);
                let bc = &edges.bc;
                let f = &mut self.fields;
                advec_mom::node_mass(
                    g,
                    dir,
                    &f.mass_flux,
                    &f.cell_mass,
                    &mut f.node_flux,
                    &mut f.node_mass_pre,
                    &mut f.node_mass_post,
                );
                advec_mom::update(
                    g,
                    dir,
                    &f.node_flux,
                    &f.node_mass_pre,
                    &f.node_mass_post,
                    &mut f.velocity1,
                    &mut f.momentum_flux,
                    &mut f.kinetic_flux,
                    &mut f.kinetic_defect,
                    bc,
                );
                if self.controls.kinetic_energy_fix {
                    let e = advec_mom::kinetic_energy_fix(g, &mut f.mats, &f.cell_mass, &f.kinetic_defect);
                    self.energy_unbalanced.merge(&e);
                }
                if open {
                    let sweep = crossing::Sweep {
                        dir,
                        mats: &f.mats,
                        mat_flux: &f.mat_flux,
                        mass_flux: &f.mass_flux,
                        cell_mass: &f.cell_mass,
                        mass_post: &f.node_mass_post,
                        vel: &f.velocity1,
                        momentum_flux: &f.momentum_flux,
                        kinetic_flux: &f.kinetic_flux,
                        kinetic_defect: &f.kinetic_defect,
                    };
                    let x = crossing::after_sweep(g, bc, &sweep, &self.crossing_saved);
                    crossing::merge(&mut self.crossing, &x);
                }
                f.swap_momentum_loan();
            });
            remaining[dir] = false;
        }
        self.fields.swap_remap_loan();
        self.fields.swap_cell_loan();
        if self.poison_ghosts {
            for mf in &mut self.fields.mats {
                poison_material(&self.grid, mf);
            }
        }
        self.halo_velocity(true);
        self.exchange_masses();
    }

    /// This box's faces, m: it updates the rebar particles centred inside.
    pub fn owned_faces(&self) -> [[f64; 2]; 3] {
        let g = &self.grid;
        std::array::from_fn(|d| {
            let r = g.irange(d);
            [g.nodes[d][r.start], g.nodes[d][r.end]]
        })
    }

    /// The rebar particles' Lagrangian step (`kernels::particles::update`), after the cells'.
    fn move_particles(&mut self, dt: f64) -> Result<()> {
        // the particles near a box face read the Lagrangian-phase fractions and densities of
        // the neighbour's cells in the ghost layers, and the energy the neighbour's Lagrangian
        // phase gave the carried materials there (their heating)
        self.exchange_masses();
        if self.edges.decomposed() {
            let (g, edges) = (&self.grid, &self.edges);
            for mf in self.fields.mats.iter_mut().filter(|m| m.carried) {
                halo::exchange(g, &mut mf.sie, CELL, edges);
            }
        }
        let owned = self.owned_faces();
        let (g, f) = (&self.grid, &self.fields);
        let occ = self.projectile.as_ref().map_or(&[][..], |p| &p.fraction[..]);
        let rebar = self.rebar.as_mut().unwrap();
        let r = crate::kernels::particles::update(
            g,
            dt,
            self.cycle,
            &self.models,
            &self.strengths,
            &f.velocity0,
            &f.velocity1,
            &f.mats,
            occ,
            &owned,
            rebar,
        );
        self.edges.comm.agree(r)?;
        if let Some(pc) = &self.projectile {
            // the body where the step will leave it (its exchange is applied after the remap)
            let mut body = pc.body.clone();
            body.apply_impulse(pc.last.impulse, pc.last.angular);
            let s = body.state;
            body.advance(dt, s.velocity, s.omega);
            let lim = rebar.limits;
            let before = &rebar.before;
            let mine =
                |n: usize| crate::kernels::particles::owns([before[0][n], before[1][n], before[2][n]], &owned, &lim);
            let mirror = pc.mirror;
            let inside = |x: [f64; 3]| {
                // the body and its images in the symmetry planes it is cut by
                let mut sd = body.signed_distance(x);
                for d in 0..3 {
                    if mirror[d] {
                        let mut y = x;
                        y[d] = 2.0 * lim[d][0] - x[d];
                        sd = sd.min(body.signed_distance(y));
                    }
                }
                sd
            };
            crate::kernels::particles::keep_out(&mut rebar.particles, mine, inside);
        }
        self.migrate_particles();
        Ok(())
    }

    /// Per rank: the region (m per axis) its box's cells and ghost layers cover (where
    /// particles are sent); empty for a single box.
    pub fn box_regions(&self) -> Vec<[[f64; 2]; 3]> {
        let ranks = self.edges.comm.size();
        if ranks == 1 {
            return Vec::new();
        }
        let g = &self.global_grid;
        (0..ranks)
            .map(|r| {
                let (off, n) = self.decomposition.box_of(r);
                std::array::from_fn(|d| {
                    let lo = off[d].saturating_sub(crate::mesh::GHOST);
                    let hi = (off[d] + n[d] + crate::mesh::GHOST).min(g.cells[d]);
                    [g.nodes[d][crate::mesh::GHOST + lo], g.nodes[d][crate::mesh::GHOST + hi]]
                })
            })
            .collect()
    }

    /// Couples `particles` (of the `fixed` materials; `void` the void material) to the cells:
    /// marks the carried materials and their tension limits, and makes the rebar state.
    pub fn attach_rebar(&mut self, particles: crate::rebar::Particles, fixed: Vec<bool>, void: usize) {
        use crate::kernels::particles;
        for (m, (mf, &f)) in self.fields.mats.iter_mut().zip(&fixed).enumerate() {
            mf.carried = f;
            mf.tension_floor = particles::tension_limit(&self.strengths[m]);
        }
        let mut rb = particles::Rebar::new(&self.grid, &self.global_grid, particles, fixed, void);
        rb.regions = self.box_regions();
        self.rebar = Some(rb);
    }

    /// The rebar columns of a history row (None without bars).
    pub fn bar_row(&self) -> Option<crate::io::BarRow> {
        self.rebar.as_ref().map(|r| crate::io::BarRow {
            max_displacement: r.max_displacement,
            particles: r.census_count as u64,
            mass: r.census_mass,
        })
    }

    /// Indices of the particles this box updates: those whose centre it held at the start of
    /// the step (every particle has exactly one such box).
    pub fn owned_particles(&self) -> Vec<usize> {
        let Some(rebar) = &self.rebar else { return Vec::new() };
        let (owned, lim) = (self.owned_faces(), rebar.limits);
        (0..rebar.particles.len())
            .filter(|&n| {
                crate::kernels::particles::owns(
                    [rebar.before[0][n], rebar.before[1][n], rebar.before[2][n]],
                    &owned,
                    &lim,
                )
            })
            .collect()
    }

    /// Migration: each box sends the particles it updated to every other box whose region
    /// they reach (start-of-step or new influence domain), with their full state, and keeps
    /// only its own and those it receives, in id order. A box then holds just the particles its
    /// cells need, each updated by one box, so results are bitwise those of a single box
    /// (every sum over particles runs in id order). Nothing to do in a single box.
    pub fn migrate_particles(&mut self) {
        if !self.edges.decomposed() {
            return;
        }
        use crate::kernels::particles;
        let keep = self.owned_particles();
        let me = self.edges.comm.rank();
        let rebar = self.rebar.as_mut().unwrap();
        let mut sends: Vec<Vec<f64>> = vec![Vec::new(); rebar.regions.len()];
        for &n in &keep {
            for (r, region) in rebar.regions.iter().enumerate() {
                if r != me && particles::reaches(rebar, n, region) {
                    particles::pack(rebar, n, &mut sends[r]);
                }
            }
        }
        let received = self.edges.comm.all_to_all_varcount(&sends);
        particles::rebuild(rebar, &keep, &received);
    }

    /// The particle quantities of `crate::rebar::QUANTITIES` over every box, in id order, on
    /// rank 0 (None on the others; collective). Each box sends the particles it updates.
    pub fn gather_particles(&self) -> Result<Option<ParticleColumns>> {
        let Some(rebar) = &self.rebar else { return Ok(Some(Vec::new())) };
        let names = crate::rebar::QUANTITIES;
        let local: Vec<Vec<f64>> =
            names.iter().map(|q| crate::rebar::quantity(&rebar.particles, q)).collect::<Result<_>>()?;
        let mine = self.owned_particles();
        let mut buf = Vec::with_capacity(mine.len() * names.len());
        for &n in &mine {
            buf.extend(local.iter().map(|v| v[n]));
        }
        let Some(all) = self.edges.comm.gather_varcount(&buf) else { return Ok(None) };
        let mut rows: Vec<&[f64]> = all.chunks_exact(names.len()).collect();
        let id = names.iter().position(|&q| q == "id").unwrap();
        rows.sort_unstable_by_key(|r| r[id] as u64);
        Ok(Some(names.iter().enumerate().map(|(q, &name)| (name, rows.iter().map(|r| r[q]).collect())).collect()))
    }

    /// After the remap: the rebar's cell state from the particles at their new places, the
    /// momentum that moved with them, the other materials in what remains.
    fn redeposit_particles(&mut self) -> Result<()> {
        use crate::kernels::particles;
        let (g, edges) = (&self.grid, &self.edges);
        let f = &mut self.fields;
        let rebar = self.rebar.as_mut().unwrap();
        particles::move_momentum(g, &edges.bc, rebar, &f.mats, &mut f.velocity1);
        // the nodes' mixing losses, complete where a box owns the node, to every box whose
        // particles reach it; then the particles take them as heat before they are deposited
        if edges.decomposed() {
            halo::exchange(g, &mut rebar.node_mixing_loss, NODE, edges);
        }
        particles::mixing_heat(g, rebar);
        particles::deposit(g, rebar, &mut f.mats);
        let mut work = [particles::fill_remainder(g, &rebar.fixed, rebar.void, &self.models, &mut f.mats, false)];
        edges.comm.sum_exact(&mut work);
        rebar.exclusion_work += work[0].value();
        self.census()?;
        self.halo_velocity(true);
        self.exchange_masses();
        Ok(())
    }

    /// The particle census over all boxes (collective): every particle updated by exactly one
    /// box, checked by count and sum of ids; sets the census mass and count and the largest
    /// bar displacement and plastic strain.
    pub fn census(&mut self) -> Result<()> {
        let mut largest = [0.0f64; 2];
        // the census: every particle updated by exactly one box (count, sum of ids, mass)
        let mut census: [crate::exact::ExactSum; 3] = std::array::from_fn(|_| crate::exact::ExactSum::new());
        for n in self.owned_particles() {
            let p = &self.rebar.as_ref().unwrap().particles;
            largest = [largest[0].max(p.displacement(n)), largest[1].max(p.plastic_strain[n])];
            census[0].add(1.0);
            census[1].add(p.id[n] as f64);
            census[2].add(p.mass[n]);
        }
        self.edges.comm.max_each(&mut largest);
        self.edges.comm.sum_exact(&mut census);
        let rebar = self.rebar.as_mut().unwrap();
        [rebar.max_displacement, rebar.max_plastic_strain] = largest;
        let (count, ids) = (census[0].value(), census[1].value());
        rebar.census_mass = census[2].value();
        rebar.census_count = count as usize;
        // ids are 0..total (seeding order): a lost or doubled particle changes the count or,
        // with one lost and another doubled, the sum of ids
        let total = rebar.total as f64;
        if count != total || ids != total * (total - 1.0) / 2.0 {
            return Err(CelError::new(
                Status::ErrUnstable,
                format!(
                    "cycle {}: rebar particle census failed: {count} particles updated of {} (sum of ids {ids}, \
                     expected {}): a particle was lost or held twice",
                    self.cycle,
                    rebar.total,
                    total * (total - 1.0) / 2.0
                ),
            ));
        }
        Ok(())
    }

    /// Refreshes the ghosts of the start-of-step velocities (after painting the initial state).
    pub fn refresh_velocity0(&mut self) {
        self.halo_velocity(false);
    }

    /// Brings the material volume fractions and densities of the ghost cells across internal
    /// faces up to date (the last sweep changed them after its refresh): the totals weigh each
    /// node by the mass of all 8 cells around it. Nothing to do in a single box.
    pub fn exchange_masses(&mut self) {
        if !self.edges.decomposed() {
            return;
        }
        let (g, edges) = (&self.grid, &self.edges);
        for mf in &mut self.fields.mats {
            halo::exchange(g, &mut mf.vf, CELL, edges);
            halo::exchange(g, &mut mf.density, CELL, edges);
        }
    }

    /// Applies the step's exchange to the projectile, moves it, recomputes its occupancy and
    /// keeps the target out of its new volume.
    fn move_projectile(&mut self, dt: f64) {
        let pc = self.projectile.as_mut().unwrap();
        let (v0, w0) = (pc.body.state.velocity, pc.body.state.omega);
        pc.velocity_before = v0;
        pc.body.apply_impulse(pc.last.impulse, pc.last.angular);
        pc.force = [pc.last.impulse[0] / dt, pc.last.impulse[1] / dt, pc.last.impulse[2] / dt];
        pc.dissipated += pc.last.dissipated;
        let s = pc.body.state;
        let mid = |a: [f64; 3], b: [f64; 3]| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])];
        pc.body.advance(dt, mid(v0, s.velocity), mid(w0, s.omega));
        let before = couple::occupancy_block(&self.grid, &pc.block);
        pc.block = couple::block(&self.grid, &pc.body);
        let g = &self.grid;
        let now = couple::occupancy_block(g, &pc.block);
        couple::occupancy(g, &pc.body, pc.samples, &before, &now, &mut pc.fraction);
        let pay = self.controls.exclusion_paid;
        let cell_work = if pay { Some(&mut pc.cell_work[..]) } else { None };
        let mut sums =
            couple::exclude(g, &pc.block, &pc.fraction, pc.void, &self.models, &mut self.fields.mats, cell_work);
        self.edges.comm.sum_exact(&mut sums);
        let [moved, left, work] = [sums[0].value(), sums[1].value(), sums[2].value()];
        pc.displaced += moved;
        pc.exclusion_work += work;
        pc.embedded = left;
        pc.embedded_max = pc.embedded_max.max(left);
        if pay {
            // the node masses read the neighbours' cells as `exclude` left them
            self.exchange_masses();
            // First the cut cell's own nodes; what they cannot pay (they already move with the
            // body) the nodes one cell further out pay, from their fresh velocities. The node
            // sets overlap, so the impulses add on shared nodes and pay less than each was
            // solved for: that shortfall is asked again (with what is left), in proportion to
            // what each cell's impulse was solved to pay, until it is below 1% of that
            // pass's payment (at most PAY_PASSES passes in all).
            const PAY_PASSES: usize = 5;
            if self.pay_solved.len() != self.grid.cell_len() {
                // once per run: a work array of the payment (not part of the state)
                self.pay_solved = vec![0.0; self.grid.cell_len()];
            }
            for pass in 0..PAY_PASSES {
                let pc = self.projectile.as_mut().unwrap();
                let (g, edges) = (&self.grid, &self.edges);
                let ke0 = pc.body.kinetic_energy();
                let (mut ex, gain, solved) = couple::pay_exclusion(
                    g,
                    &pc.body,
                    &pc.block,
                    pc.mirror,
                    pass.min(1),
                    &mut pc.cell_work,
                    &mut self.pay_solved,
                    &self.fields.mats,
                    &mut self.fields.velocity1,
                    &mut pc.pay_rate,
                    |r| {
                        for a in r.iter_mut() {
                            halo::exchange(g, a, CELL, edges);
                        }
                    },
                );
                edges.comm.sum_exact(&mut ex);
                let mut sums = [gain, solved];
                edges.comm.sum_exact(&mut sums);
                let e = couple::Exchange::from_sums(&ex, 0);
                pc.body.apply_impulse(e.impulse, e.angular);
                for d in 0..3 {
                    pc.force[d] += e.impulse[d] / dt;
                }
                // what the body gave, less the target's kinetic energy gain: the work paid
                let paid = (ke0 - pc.body.kinetic_energy()) * pc.share - sums[0].value();
                pc.exclusion_paid += paid;
                self.halo_velocity(true);
                // the overlap's shortfall (all ranks; the modelled part of the domain, like the work)
                let solved = sums[1].value();
                let short = solved - paid;
                let converged = pass > 0 && !(solved > 0.0 && short > 0.01 * solved);
                if converged || pass + 1 == PAY_PASSES {
                    break;
                }
                let s = if solved > 0.0 { (short / solved).clamp(0.0, 1.0) } else { 0.0 };
                let pc = self.projectile.as_mut().unwrap();
                couple::ask_again(&self.grid, &pc.block, s, &self.pay_solved, &mut pc.cell_work);
            }
        }
        let pc = self.projectile.as_mut().unwrap();
        let (lo, hi) = pc.body.bounds();
        // the whole domain's faces
        let g = &self.global_grid;
        let inside = (0..3).all(|d| {
            let (a, b) = (g.nodes[d][crate::mesh::GHOST], g.nodes[d][crate::mesh::GHOST + g.cells[d]]);
            // a mirror plane cuts the body by design
            (pc.mirror[d] || lo[d] >= a) && hi[d] <= b
        });
        let time = self.time + dt;
        pc.flight.update(&pc.body, v0, dt, time, inside);
    }

    /// Health check after a step: NaN/Inf, negative density or energy beyond round-off, volume
    /// fractions outside [0, 1], collapsing time step. Names cycle, time, cell, material, field.
    fn check(&self, dt: f64) -> Result<()> {
        let g = &self.grid;
        let gh = crate::mesh::GHOST;
        let fail = |c: usize, mat: &str, field: &str, v: f64| {
            let s = g.cstride();
            let (k, r) = (c / s[2], c % s[2]);
            let (j, i) = (r / s[1], r % s[1]);
            CelError::new(
                Status::ErrUnstable,
                format!(
                    "unstable at cycle {} (t = {:.6e} s): cell ({}, {}, {}) material '{}' field '{}' = {v:e}",
                    self.cycle + 1,
                    self.time + dt,
                    i - gh + g.offset[0],
                    j - gh + g.offset[1],
                    k - gh + g.offset[2],
                    mat,
                    field
                ),
            )
        };
        if self.dt_first > 0.0 && dt < self.controls.dt_min_fraction * self.dt_first {
            return Err(CelError::new(
                Status::ErrUnstable,
                format!(
                    "unstable at cycle {}: time step collapsed to {dt:e} s (first step {:e} s); the step is set by {}",
                    self.cycle + 1,
                    self.dt_first,
                    self.dt_collapse.as_deref().unwrap_or("the caller's cap, not a cell")
                ),
            ));
        }
        let bad = crate::par::plane_min(g.irange(2), |k| {
            let mut first = f64::INFINITY;
            crate::kernels::interior_plane(g, k, |i, j, k| {
                if first < f64::INFINITY {
                    return;
                }
                let c = g.c(i, j, k);
                let mut sum = 0.0;
                for (m, mf) in self.fields.mats.iter().enumerate() {
                    let f = mf.vf_at(c);
                    sum += f;
                    let bad_vf = !(-1e-12..=1.0 + 1e-12).contains(&f);
                    let bad_state = !mf.is_void()
                        && f > 0.0
                        && (!(mf.density[c] >= 0.0 && mf.density[c].is_finite())
                            || !(mf.sie[c] >= self.sie_floor[m] && mf.sie[c].is_finite()));
                    if bad_vf || bad_state {
                        first = c as f64;
                        return;
                    }
                }
                if (sum - 1.0).abs() > 1e-9 {
                    first = c as f64;
                }
            });
            first
        });
        if bad < f64::INFINITY {
            let c = bad as usize;
            let mut sum = 0.0;
            for (m, mf) in self.fields.mats.iter().enumerate() {
                let name = &self.materials[m].name;
                let f = mf.vf_at(c);
                sum += f;
                if !(-1e-12..=1.0 + 1e-12).contains(&f) {
                    return Err(fail(c, name, "volume_fraction", f));
                }
                if !mf.is_void() && f > 0.0 {
                    if !(mf.density[c] >= 0.0 && mf.density[c].is_finite()) {
                        return Err(fail(c, name, "density", mf.density[c]));
                    }
                    if !(mf.sie[c].is_finite() && mf.sie[c] >= self.sie_floor[m]) {
                        return Err(fail(c, name, "sie", mf.sie[c]));
                    }
                }
            }
            let parts: Vec<String> = self
                .fields
                .mats
                .iter()
                .enumerate()
                .map(|(m, mf)| format!("{} {:e}", self.materials[m].name, mf.vf_at(c)))
                .collect();
            let mut e = fail(c, "(all)", "volume_fraction_sum", sum);
            e.message += &format!(" (fractions: {})", parts.join(", "));
            return Err(e);
        }
        // Velocities: a NaN anywhere poisons everything downstream.
        let interior_node = |n: usize| {
            let s = g.nstride();
            let (k, r) = (n / s[2], n % s[2]);
            let (j, i) = (r / s[1], r % s[1]);
            g.nrange(0).contains(&i) && g.nrange(1).contains(&j) && g.nrange(2).contains(&k)
        };
        for d in 0..3 {
            if let Some(n) =
                self.fields.velocity1[d].iter().enumerate().position(|(n, v)| !v.is_finite() && interior_node(n))
            {
                let s = g.nstride();
                let (k, r) = (n / s[2], n % s[2]);
                let (j, i) = (r / s[1], r % s[1]);
                return Err(CelError::new(
                    Status::ErrUnstable,
                    format!(
                        "unstable at cycle {} (t = {:.6e} s): node ({}, {}, {}) field 'velocity_{}' = {}",
                        self.cycle + 1,
                        self.time + dt,
                        (i + g.offset[0]) as i64 - gh as i64,
                        (j + g.offset[1]) as i64 - gh as i64,
                        (k + g.offset[2]) as i64 - gh as i64,
                        ["x", "y", "z"][d],
                        self.fields.velocity1[d][n]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The projectile's history columns for totals `t` (None without a projectile).
    pub fn projectile_row(&self, t: &Totals) -> Option<crate::io::ProjectileRow> {
        let pc = self.projectile.as_ref()?;
        let b = &pc.body;
        let m = t.total_momentum();
        let dir = pc.flight.dir;
        Some(crate::io::ProjectileRow {
            tip: b.tip(),
            velocity: b.state.velocity,
            deceleration: pc.flight.deceleration,
            deceleration_filtered: pc.flight.filtered,
            depth: pc.flight.depth(b),
            force: pc.force,
            kinetic_energy: b.kinetic_energy(),
            total_momentum: m[0] * dir[0] + m[1] * dir[1] + m[2] * dir[2],
        })
    }

    /// Total energy the kinetic-energy fix could not balance, J, over all ranks (see the
    /// field `energy_unbalanced`; a collective call under MPI).
    pub fn energy_unbalanced_total(&self) -> f64 {
        let mut s = [self.energy_unbalanced.clone()];
        self.edges.comm.sum_exact(&mut s);
        s[0].value()
    }

    /// Energy the `non_reflecting` faces took out, J, over all ranks (see the field
    /// `energy_absorbed`; a collective call under MPI).
    pub fn energy_absorbed_total(&self) -> f64 {
        let mut s = [self.energy_absorbed.clone()];
        self.edges.comm.sum_exact(&mut s);
        s[0].value()
    }

    /// What came in through the open faces over the run, over all ranks: mass (kg), momentum
    /// (kg m/s) and energy (J), into the domain positive (see the field `crossing`; a
    /// collective call under MPI).
    pub fn crossing_total(&self) -> (f64, [f64; 3], f64) {
        let mut s = self.crossing.clone();
        self.edges.comm.sum_exact(&mut s);
        (s[0].value(), [s[1].value(), s[2].value(), s[3].value()], s[crossing::ENERGY].value())
    }

    /// Conserved totals now (the projectile's domain share included); a collective call under
    /// MPI, with the same bits on every rank and for every decomposition.
    pub fn totals(&self) -> Totals {
        let mut s = summary::sums(&self.grid, &self.fields.mats, &self.fields.velocity0);
        self.edges.comm.sum_exact(&mut s);
        let mut t = Totals::from_sums(&s);
        if let Some(pc) = &self.projectile {
            let v = pc.body.state.velocity;
            let m = pc.body.geometry.mass * pc.share;
            t.projectile_momentum = [m * v[0], m * v[1], m * v[2]];
            t.projectile_kinetic_energy = pc.share * pc.body.kinetic_energy();
        }
        t
    }
}
