//! A simulation: the description a host builds (grid, boundaries, materials, regions), the
//! lifecycle state machine (describe -> initialize -> step ... ), and field access. The C API
//! (`ffi`) and the scene runner (`scene`) both drive this type, so they share one code path.

use crate::driver::{Controls, Solver};
use crate::error::{CelError, Result, Status, check_finite, check_non_negative, check_positive};
use crate::fields::{Fields, bytes_per_cell};
use crate::io::{HistoryRow, OutputRecord};
use crate::kernels::halo::{Boundaries, BoundaryKind};
use crate::kernels::summary::Totals;
use crate::materials::{MAX_MATERIALS, Material, Model, sie_from_pressure};
use crate::mesh::{Axis, GHOST, Grid};
use crate::regions::Shape;

/// Lifecycle state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Grid, materials, regions may be set; `initialize` not yet called.
    Describing,
    /// Initialised: may step, read fields, write output.
    Running,
    /// A fatal error or panic happened; only destroy and error queries are allowed.
    Poisoned,
}

/// Initial thermodynamic state of a region: density and either energy or pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Thermo {
    /// Specific internal energy, J/kg.
    Sie(f64),
    /// Pressure, Pa (converted with the material's EOS).
    Pressure(f64),
}

/// A region fill waiting for `initialize`.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Material index.
    pub material: usize,
    /// Shape.
    pub shape: Shape,
    /// Material density in the region, kg/m^3 (ignored for void).
    pub density: f64,
    /// Initial energy or pressure.
    pub thermo: Thermo,
    /// Initial velocity of the nodes inside, m/s.
    pub velocity: [f64; 3],
}

/// Initial velocity fields applied after the regions.
#[derive(Clone, Debug, PartialEq)]
pub enum VelocityInit {
    /// `u = speed * (x - centre) / |x - centre|` (negative speed = inflow), 0 at the centre.
    Radial {
        /// Centre.
        centre: [f64; 3],
        /// Radial speed, m/s.
        speed: f64,
    },
}

impl VelocityInit {
    /// The field's velocity at point `x` (m), m/s.
    pub fn at(&self, x: [f64; 3]) -> [f64; 3] {
        let VelocityInit::Radial { centre, speed } = self;
        let p = [x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]];
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        std::array::from_fn(|d| if r > 0.0 { speed * p[d] / r } else { 0.0 })
    }
}

/// An energy deposit applied after the regions (e.g. the Sedov point blast).
#[derive(Clone, Debug, PartialEq)]
pub struct Deposit {
    /// Centre.
    pub centre: [f64; 3],
    /// Cells whose centre lies within this radius share the energy (at least the cell holding
    /// the centre).
    pub radius: f64,
    /// Energy inside the domain, J.
    pub energy: f64,
}

/// The materials the bars carry (true per material index) and the void material's index.
pub(crate) type CarriedMaterials = (Vec<bool>, usize);

/// A simulation handle's contents.
pub struct Simulation {
    /// Lifecycle phase.
    pub phase: Phase,
    /// Axes (x, y, z).
    pub axes: [Option<Axis>; 3],
    /// Boundaries.
    pub bc: Boundaries,
    /// Materials.
    pub materials: Vec<Material>,
    /// Regions in paint order.
    pub regions: Vec<Region>,
    /// Velocity fields.
    pub velocity_init: Vec<VelocityInit>,
    /// Energy deposits.
    pub deposits: Vec<Deposit>,
    /// Sub-cell samples per axis for curved region shapes.
    pub fill_samples: usize,
    /// Numerical controls.
    pub controls: Controls,
    /// Threads of this handle's pool (0 = CEL_NUM_THREADS or all cores).
    pub threads: usize,
    /// Memory budget for the fields in bytes (0 = no limit beyond allocation failure).
    pub memory_limit: usize,
    /// The solver, once initialised.
    pub solver: Option<Solver>,
    /// This handle's thread pool.
    pub pool: Option<rayon::ThreadPool>,
    /// The worker threads of `pool`: dropping the handle joins them, so no thread of a
    /// destroyed handle outlives `cel_sim_destroy`.
    pub pool_workers: std::sync::Arc<std::sync::Mutex<Vec<std::thread::JoinHandle<()>>>>,
    /// Last error message of this handle.
    pub last_error: String,
    /// Why the handle was poisoned.
    pub poison_reason: String,
    /// Cycles between history rows.
    pub history_every: u64,
    /// History rows recorded so far.
    pub history: Vec<HistoryRow>,
    /// Field files written so far (for the XDMF series).
    pub outputs: Vec<OutputRecord>,
    /// Wall seconds spent stepping.
    pub wall_seconds: f64,
    /// The rigid projectile, if declared (`cel_projectile_set_*`, scene `[projectile]`).
    pub projectile: Option<ProjectileSpec>,
    /// Reinforcing bars, if declared (`cel_rebar_add_*`, scene `[rebar]`).
    pub rebar: Option<RebarSpec>,
    /// The communicator (a single serial rank unless `cel_sim_create_mpi` gave one).
    pub comm: std::sync::Arc<crate::comm::Comm>,
    /// Boxes per axis requested for the decomposition (None = automatic).
    pub decomposition: Option<[usize; 3]>,
}

/// Declared reinforcing bars.
#[derive(Clone, Debug, PartialEq)]
pub struct RebarSpec {
    /// The bars.
    pub bars: Vec<crate::rebar::Bar>,
    /// Particles per axis in each cell a bar touches (seed eta, default 4).
    pub eta: usize,
}

/// A declared rigid projectile.
#[derive(Clone, Debug)]
pub struct ProjectileSpec {
    /// The body in its initial state.
    pub body: crate::projectile::Projectile,
    /// Sub-cell samples per axis for its occupancy (default 6).
    pub samples: usize,
    /// Cut-off of the deceleration filter, Hz (default 10 kHz).
    pub filter_hz: f64,
}

impl Default for Simulation {
    fn default() -> Self {
        Simulation::new()
    }
}

impl Drop for Simulation {
    /// Stops the pool and joins its workers.
    fn drop(&mut self) {
        drop(self.pool.take());
        let workers = std::mem::take(&mut *self.pool_workers.lock().unwrap_or_else(|e| e.into_inner()));
        for w in workers {
            let _ = w.join();
        }
    }
}

impl Simulation {
    /// An empty description with symmetry boundaries.
    pub fn new() -> Simulation {
        Simulation {
            phase: Phase::Describing,
            axes: [None, None, None],
            bc: [[BoundaryKind::Symmetry; 2]; 3],
            materials: Vec::new(),
            regions: Vec::new(),
            velocity_init: Vec::new(),
            deposits: Vec::new(),
            fill_samples: 4,
            controls: Controls::default(),
            threads: 0,
            memory_limit: 0,
            solver: None,
            pool: None,
            pool_workers: Default::default(),
            last_error: String::new(),
            poison_reason: String::new(),
            history_every: 1,
            history: Vec::new(),
            outputs: Vec::new(),
            wall_seconds: 0.0,
            projectile: None,
            rebar: None,
            comm: std::sync::Arc::new(crate::comm::Comm::serial()),
            decomposition: None,
        }
    }

    fn need(&self, phase: Phase, call: &str) -> Result<()> {
        if self.phase == Phase::Poisoned {
            return Err(CelError::new(
                Status::ErrPoisoned,
                format!("{call}: handle is poisoned ({}); destroy it", self.poison_reason),
            ));
        }
        if self.phase != phase {
            let msg = match phase {
                Phase::Describing => format!("{call}: only allowed before cel_sim_initialize"),
                Phase::Running => format!("{call}: call cel_sim_initialize first"),
                Phase::Poisoned => unreachable!(),
            };
            return Err(CelError::state(msg));
        }
        Ok(())
    }

    /// Runs this simulation on the ranks of `comm` (before `cel_sim_initialize`).
    pub fn set_communicator(&mut self, comm: crate::comm::Comm) -> Result<()> {
        self.need(Phase::Describing, "cel_sim_set_communicator")?;
        self.comm = std::sync::Arc::new(comm);
        Ok(())
    }

    /// Marks the handle poisoned.
    pub fn poison(&mut self, why: &str) {
        self.phase = Phase::Poisoned;
        self.poison_reason = why.to_string();
    }

    /// Sets axis `d` (0, 1, 2).
    pub fn set_axis(&mut self, d: usize, axis: Axis) -> Result<()> {
        self.need(Phase::Describing, "cel_grid_set_axis")?;
        if d > 2 {
            return Err(CelError::arg("axis", format!("must be 0, 1 or 2, got {d}")));
        }
        self.axes[d] = Some(axis);
        Ok(())
    }

    /// Sets the boundary kind of face `side` (0 = low, 1 = high) of axis `d`.
    pub fn set_boundary(&mut self, d: usize, side: usize, kind: BoundaryKind) -> Result<()> {
        self.need(Phase::Describing, "cel_boundary_set")?;
        if d > 2 || side > 1 {
            return Err(CelError::arg("face", format!("axis must be 0-2 and side 0-1, got ({d}, {side})")));
        }
        self.bc[d][side] = kind;
        Ok(())
    }

    /// Declares a material; returns its id.
    pub fn add_material(&mut self, m: Material) -> Result<usize> {
        self.need(Phase::Describing, "cel_material_add")?;
        if self.materials.iter().any(|x| x.name == m.name) {
            return Err(CelError::arg("name", format!("material '{}' is already declared", m.name)));
        }
        if self.materials.len() >= MAX_MATERIALS {
            return Err(CelError::arg("material", format!("at most {MAX_MATERIALS} materials per simulation")));
        }
        self.materials.push(m);
        Ok(self.materials.len() - 1)
    }

    /// Sets the fuzzy-remap priority of a material.
    pub fn set_priority(&mut self, material: usize, priority: i32) -> Result<()> {
        self.need(Phase::Describing, "cel_material_set_priority")?;
        let m = self.materials.get_mut(material).ok_or_else(|| CelError::unknown("material id", material))?;
        m.priority = priority;
        Ok(())
    }

    /// Sets the strength model of a declared solid.
    pub fn set_strength(&mut self, material: usize, s: crate::materials::Strength) -> Result<()> {
        self.need(Phase::Describing, "cel_material_set_strength")?;
        let m = self.materials.get(material).ok_or_else(|| CelError::unknown("material id", material))?.clone();
        self.materials[material] = m.with_strength(s)?;
        Ok(())
    }

    /// Declares the rigid projectile (replacing any earlier one).
    pub fn set_projectile(&mut self, body: crate::projectile::Projectile) -> Result<()> {
        self.need(Phase::Describing, "cel_projectile_set")?;
        let (samples, filter_hz) = self.projectile.as_ref().map_or((6, 1.0e4), |p| (p.samples, p.filter_hz));
        self.projectile = Some(ProjectileSpec { body, samples, filter_hz });
        Ok(())
    }

    /// Declares a reinforcing bar (its material must be a Mie-Grueneisen solid that no region
    /// fills: the material is carried by particles, not advected).
    pub fn add_bar(&mut self, bar: crate::rebar::Bar) -> Result<()> {
        self.need(Phase::Describing, "cel_rebar_add_bar")?;
        bar.validate()?;
        let m = self.materials.get(bar.material).ok_or_else(|| CelError::unknown("material id", bar.material))?;
        if !matches!(m.model, Model::MieGruneisen(_)) {
            return Err(CelError::arg(
                "material",
                format!(
                    "cel_rebar_add_bar: bar material '{}' must be a Mie-Grueneisen solid (e.g. preset rebar-steel)",
                    m.name
                ),
            ));
        }
        self.rebar.get_or_insert(RebarSpec { bars: Vec::new(), eta: 4 }).bars.push(bar);
        Ok(())
    }

    /// Declares the bars of a rebar mat (two orthogonal layers); returns how many.
    pub fn add_rebar_mat(&mut self, mat: crate::rebar::Mat) -> Result<usize> {
        self.need(Phase::Describing, "cel_rebar_add_mat")?;
        let bars = mat.bars()?;
        for b in &bars {
            self.add_bar(*b)?;
        }
        Ok(bars.len())
    }

    /// Particles per axis in each cell a bar touches (>= 2; default 4, as in the seed).
    pub fn set_rebar_eta(&mut self, eta: usize) -> Result<()> {
        self.need(Phase::Describing, "cel_rebar_set_eta")?;
        if !(2..=16).contains(&eta) {
            return Err(CelError::arg("eta", format!("must be 2..16 (seed Step 1: eta >= 2), got {eta}")));
        }
        self.rebar.get_or_insert(RebarSpec { bars: Vec::new(), eta: 4 }).eta = eta;
        Ok(())
    }

    /// The declared projectile, for its setters.
    pub fn projectile_mut(&mut self, call: &str) -> Result<&mut ProjectileSpec> {
        self.need(Phase::Describing, call)?;
        self.projectile
            .as_mut()
            .ok_or_else(|| CelError::state(format!("{call}: no projectile declared (cel_projectile_set)")))
    }

    /// Material id by name.
    pub fn material_id(&self, name: &str) -> Result<usize> {
        self.materials.iter().position(|m| m.name == name).ok_or_else(|| CelError::unknown("material", name))
    }

    /// Adds a region fill.
    pub fn add_region(&mut self, r: Region) -> Result<()> {
        self.need(Phase::Describing, "cel_region_fill")?;
        let m = self.materials.get(r.material).ok_or_else(|| CelError::unknown("material id", r.material))?;
        let n = self
            .axes
            .iter()
            .map(|a| a.as_ref().map(|a| a.cells()))
            .collect::<Option<Vec<_>>>()
            .map(|v| v.iter().product());
        if matches!(r.shape, Shape::Fractions(_)) && n.is_none() {
            return Err(CelError::state("cel_region_fill_fractions: set all three grid axes first"));
        }
        r.shape.validate(n)?;
        if !m.is_void() {
            check_positive("density", r.density)?;
            match r.thermo {
                Thermo::Sie(e) => check_non_negative("sie", e)?,
                Thermo::Pressure(p) => check_non_negative("pressure", p)?,
            };
        }
        for v in r.velocity {
            check_finite("velocity", v)?;
        }
        self.regions.push(r);
        Ok(())
    }

    /// The grid of the axes set so far (for initialisation and for fills computed while
    /// describing); the error names the first missing axis.
    fn described_grid(&self, call: &str) -> Result<Grid> {
        let axes: Vec<&Axis> = self
            .axes
            .iter()
            .enumerate()
            .map(|(d, a)| {
                a.as_ref().ok_or_else(|| {
                    CelError::state(format!(
                        "{call}: axis {d} not set (set all three grid axes first: cel_grid_set_uniform)"
                    ))
                })
            })
            .collect::<Result<_>>()?;
        Ok(Grid::new([axes[0], axes[1], axes[2]]))
    }

    /// Fills a closed surface (metres): its volume fraction per cell by sub-cell sampling
    /// (`fill_samples` per axis). Refuses a surface that misses the grid; warns through `log`
    /// when it is far larger or smaller than the grid (a units slip).
    pub fn add_surface_region(
        &mut self,
        material: usize,
        surface: &crate::stl::Surface,
        density: f64,
        thermo: Thermo,
        velocity: [f64; 3],
    ) -> Result<()> {
        self.need(Phase::Describing, "cel_region_fill_stl")?;
        let grid = self.described_grid("cel_region_fill_stl")?;
        let (lo, hi) = surface.bounds;
        let g = |d: usize| (grid.nodes[d][GHOST], grid.nodes[d][GHOST + grid.cells[d]]);
        let span = |a: f64, b: f64| b - a;
        for d in 0..3 {
            let (a, b) = g(d);
            if hi[d] <= a || lo[d] >= b {
                return Err(CelError::arg(
                    "path",
                    format!(
                        "the surface spans [{:e}, {:e}] m on axis {d}, outside the grid [{a:e}, {b:e}] m: check the \
                         scale (metres per file unit, e.g. 0.001 for a file in mm)",
                        lo[d], hi[d]
                    ),
                ));
            }
            let ratio = span(lo[d], hi[d]) / span(a, b);
            if !(1e-2..=1e2).contains(&ratio) {
                log::warn!(
                    "the STL surface is {ratio:.3e} times the grid's extent on axis {d}: is the scale (metres per file unit) right?"
                );
            }
        }
        let shape = Shape::Fractions(surface.fractions(&grid, self.fill_samples));
        self.add_region(Region { material, shape, density, thermo, velocity })
    }

    /// Fills where `inside(x)` holds (a host's signed distance or inside/outside test), by
    /// sub-cell sampling (`fill_samples` per axis).
    pub fn add_function_region(
        &mut self,
        material: usize,
        inside: impl Fn([f64; 3]) -> bool,
        density: f64,
        thermo: Thermo,
        velocity: [f64; 3],
    ) -> Result<()> {
        self.need(Phase::Describing, "cel_region_fill_function")?;
        let grid = self.described_grid("cel_region_fill_function")?;
        let shape = Shape::Fractions(crate::regions::sampled_fractions(&grid, self.fill_samples, inside));
        self.add_region(Region { material, shape, density, thermo, velocity })
    }

    /// Adds a radial velocity field.
    pub fn add_velocity(&mut self, v: VelocityInit) -> Result<()> {
        self.need(Phase::Describing, "cel_velocity_set_radial")?;
        let VelocityInit::Radial { centre, speed } = &v;
        for c in centre {
            check_finite("centre", *c)?;
        }
        check_finite("speed", *speed)?;
        self.velocity_init.push(v);
        Ok(())
    }

    /// Adds an energy deposit.
    pub fn add_deposit(&mut self, d: Deposit) -> Result<()> {
        self.need(Phase::Describing, "cel_region_deposit_energy")?;
        for c in d.centre {
            check_finite("centre", c)?;
        }
        check_non_negative("radius", d.radius)?;
        check_positive("energy", d.energy)?;
        self.deposits.push(d);
        Ok(())
    }

    /// Sets the numerical controls (validated).
    pub fn set_controls(&mut self, c: Controls) -> Result<()> {
        self.need(Phase::Describing, "cel_sim_set_control")?;
        if c.cfl_unchecked {
            if !(c.cfl > 0.0 && c.cfl.is_finite()) {
                return Err(CelError::arg("cfl", format!("must be finite and > 0, got {}", c.cfl)));
            }
            if c.cfl >= 1.0 {
                log::warn!("cfl = {} >= 1 accepted (cfl_unchecked): the run is expected to go unstable", c.cfl);
            }
        } else if !(c.cfl > 0.0 && c.cfl < 1.0) {
            return Err(CelError::arg(
                "cfl",
                format!("must be in (0, 1), got {} (set cfl_unchecked = 1 to force an unstable run)", c.cfl),
            ));
        }
        if !(c.dt_growth >= 1.0 && c.dt_growth.is_finite()) {
            return Err(CelError::arg("dt_growth", format!("must be finite and >= 1, got {}", c.dt_growth)));
        }
        if !(c.dt_initial_fraction > 0.0 && c.dt_initial_fraction <= 1.0) {
            return Err(CelError::arg(
                "dt_initial_fraction",
                format!("must be in (0, 1], got {}", c.dt_initial_fraction),
            ));
        }
        if !(c.dt_min_fraction >= 0.0 && c.dt_min_fraction < 1.0) {
            return Err(CelError::arg("dt_min_fraction", format!("must be in [0, 1), got {}", c.dt_min_fraction)));
        }
        if !(c.dt_max > 0.0) {
            return Err(CelError::arg("dt_max", format!("must be > 0, got {}", c.dt_max)));
        }
        check_non_negative("viscosity_quadratic", c.viscosity.quadratic)?;
        check_non_negative("viscosity_linear", c.viscosity.linear)?;
        self.controls = c;
        Ok(())
    }

    /// Sets one named control (see `cel_sim_set_control`).
    pub fn set_control(&mut self, name: &str, value: f64) -> Result<()> {
        self.need(Phase::Describing, "cel_sim_set_control")?;
        check_finite("value", value)
            .or_else(|e| if name == "dt_max" && value == f64::INFINITY { Ok(value) } else { Err(e) })?;
        let mut c = self.controls.clone();
        match name {
            "cfl" => c.cfl = value,
            "dt_growth" => c.dt_growth = value,
            "dt_initial_fraction" => c.dt_initial_fraction = value,
            "dt_min_fraction" => c.dt_min_fraction = value,
            "dt_max" => c.dt_max = value,
            "viscosity_quadratic" => c.viscosity.quadratic = value,
            "viscosity_linear" => c.viscosity.linear = value,
            "hourglass" => {
                if !(0.0..=0.5).contains(&value) {
                    return Err(CelError::arg(
                        "value",
                        format!(
                            "hourglass must be in [0, 0.5] (default 0.1; above 0.5 the damping is unstable), got {value}"
                        ),
                    ));
                }
                c.hourglass = value;
            }
            "kinetic_energy_fix"
            | "cfl_unchecked"
            | "exclusion_paid"
            | "pressure_relaxation"
            | "interface_compression" => {
                if value != 0.0 && value != 1.0 {
                    return Err(CelError::arg("value", format!("{name} must be 0 or 1, got {value}")));
                }
                match name {
                    "cfl_unchecked" => c.cfl_unchecked = value == 1.0,
                    "exclusion_paid" => c.exclusion_paid = value == 1.0,
                    "pressure_relaxation" => c.pressure_relaxation = value == 1.0,
                    "interface_compression" => c.interface_compression = value == 1.0,
                    _ => c.kinetic_energy_fix = value == 1.0,
                }
            }
            "contact_band" => {
                if !(0.0..=2.0).contains(&value) {
                    return Err(CelError::arg(
                        "value",
                        format!("contact_band must be in [0, 2] cells (default 1), got {value}"),
                    ));
                }
                c.contact_band = value;
            }
            "fill_samples" => {
                if !(1.0..=64.0).contains(&value) || value.fract() != 0.0 {
                    return Err(CelError::arg(
                        "value",
                        format!("fill_samples must be an integer in 1..64, got {value}"),
                    ));
                }
                self.fill_samples = value as usize;
                return Ok(());
            }
            "history_every" => {
                if !(value >= 1.0 && value.fract() == 0.0) {
                    return Err(CelError::arg("value", format!("history_every must be an integer >= 1, got {value}")));
                }
                self.history_every = value as u64;
                return Ok(());
            }
            _ => {
                return Err(CelError::unknown_among(
                    "control",
                    name,
                    "cfl, cfl_unchecked, dt_growth, dt_initial_fraction, dt_min_fraction, dt_max, \
                     viscosity_quadratic, viscosity_linear, hourglass, kinetic_energy_fix, contact_band, exclusion_paid, \
                     pressure_relaxation, interface_compression, fill_samples, history_every",
                ));
            }
        }
        self.set_controls(c)
    }

    /// The first region that lies entirely outside the grid (index and message), if any axes
    /// are set: almost always a unit error (mm for m), so it is refused rather than ignored.
    pub fn region_outside_grid(&self) -> Option<(usize, String)> {
        let ext: Vec<(f64, f64)> = self
            .axes
            .iter()
            .map(|a| a.as_ref().map(|a| (a.nodes[0], a.nodes[a.nodes.len() - 1])))
            .collect::<Option<_>>()?;
        self.regions.iter().enumerate().find_map(|(i, r)| {
            let (lo, hi) = r.shape.bounds()?;
            let d = (0..3).find(|&d| hi[d] <= ext[d].0 || lo[d] >= ext[d].1)?;
            Some((
                i,
                format!(
                    "the region's extent [{:e}, {:e}] m on axis {} lies outside the grid [{:e}, {:e}] m (coordinates are in metres)",
                    lo[d],
                    hi[d],
                    ["x", "y", "z"][d],
                    ext[d].0,
                    ext[d].1
                ),
            ))
        })
    }

    /// Builds the grid, allocates the fields, paints the regions and computes the initial state.
    pub fn initialize(&mut self) -> Result<()> {
        self.need(Phase::Describing, "cel_sim_initialize")?;
        if let Some((i, why)) = self.region_outside_grid() {
            return Err(CelError::arg("region", format!("cel_sim_initialize: region {i} (in fill order): {why}")));
        }
        if self.regions.is_empty() && !self.materials.is_empty() && self.axes.iter().all(Option::is_some) {
            return Err(CelError::state("cel_sim_initialize: no region filled (cel_region_fill_box)"));
        }
        let (grid, pool, mut fields) = self.allocate()?;
        pool.install(|| self.paint(&grid, &mut fields))?;
        let models: Vec<Model> = self.materials.iter().map(|m| m.model.clone()).collect();
        // energy scale of the negativity test: the largest initial specific internal or kinetic
        let u2max = self
            .comm
            .max((0..3).map(|d| fields.velocity0[d].iter().fold(0.0f64, |a, &b| a.max(b * b))).fold(0.0f64, f64::max))
            .max(1e-30);
        // Gas energy is absolute (negative = unphysical beyond round-off of the energy scale);
        // a solid's Mie-Grueneisen energy is relative to its reference state and may go below
        // zero on cooling, so only an absurd value (-c0^2) is flagged there.
        let sie_floor = fields
            .mats
            .iter()
            .zip(&models)
            .map(|(mf, model)| match model {
                Model::MieGruneisen(mg) => -mg.c0 * mg.c0,
                // The HJC pressure does not depend on internal energy: its energy is bookkeeping
                // of the work done, which the remap's mixing of compaction histories can drive
                // below zero without any effect on the motion; only NaN/Inf is an instability.
                Model::Hjc(_) => f64::NEG_INFINITY,
                _ => -1e-9 * self.comm.max(mf.sie.iter().fold(0.0f64, |a, &b| a.max(b.abs()))).max(u2max) - 1e-300,
            })
            .collect();
        let mut solver = self.solver(grid, fields, sie_floor)?;
        if let (Some(ps), Some(pc)) = (&self.projectile, &mut solver.projectile) {
            let (g, mats) = (&solver.grid, &mut solver.fields.mats);
            crate::kernels::couple::carve(g, &pc.block, &pc.fraction, pc.void, mats);
            let mut flight = crate::projectile::Flight::new(&pc.body, f64::INFINITY, f64::INFINITY, ps.filter_hz);
            let (face, rear) = crate::kernels::couple::faces_along(
                g,
                &solver.global_grid,
                mats,
                pc.void,
                flight.tip0,
                flight.dir,
                &solver.edges.comm,
            );
            flight.face = face;
            flight.rear = rear;
            pc.flight = flight;
        }
        if let Some(spec) = &self.rebar {
            pool.install(|| self.seed_rebar(spec, &mut solver))?;
        }
        pool.install(|| {
            solver.refresh_velocity0();
            solver.exchange_masses();
            solver.update_eos();
            solver.initial = solver.totals();
        });
        // under MPI rank 0 speaks for the run
        if self.comm.is_root() {
            log::info!(
                "initialised {}x{}x{} cells ({} threads, about {} MiB of fields), materials: {}",
                solver.global_grid.cells[0],
                solver.global_grid.cells[1],
                solver.global_grid.cells[2],
                pool.current_num_threads(),
                (solver.grid.cell_len() * bytes_per_cell(&self.materials)) >> 20,
                self.materials.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
            );
        }
        self.history.push(HistoryRow {
            time: 0.0,
            cycle: 0,
            dt: 0.0,
            mass: solver.initial.mass,
            kinetic_energy: solver.initial.kinetic_energy,
            internal_energy: solver.initial.internal_energy,
            total_energy: solver.initial.total_energy(),
            projectile: solver.projectile_row(&solver.initial),
            bars: solver.bar_row(),
        });
        self.solver = Some(solver);
        self.pool = Some(pool);
        self.phase = Phase::Running;
        Ok(())
    }

    /// The materials the bars carry (per material) and the void material (which fills the room
    /// a moving bar leaves).
    pub(crate) fn rebar_materials(&self, spec: &RebarSpec) -> Result<CarriedMaterials> {
        let void = self.materials.iter().position(|m| m.is_void()).ok_or_else(|| {
            CelError::state("cel_sim_initialize: rebar needs a void material (it fills the room a moving bar leaves)")
        })?;
        let mut fixed = vec![false; self.materials.len()];
        for b in &spec.bars {
            fixed[b.material] = true;
        }
        Ok((fixed, void))
    }

    /// Seeds the bars' particles (on the whole domain's grid, so every box holds the same list),
    /// gives them the painted velocity, writes the rebar's cell state and removes the painted
    /// material the bars displace.
    fn seed_rebar(&self, spec: &RebarSpec, solver: &mut Solver) -> Result<()> {
        use crate::kernels::particles;
        if spec.bars.is_empty() {
            return Ok(());
        }
        let (fixed, void) = self.rebar_materials(spec)?;
        if let Some(r) = self.regions.iter().find(|r| fixed[r.material]) {
            return Err(CelError::arg(
                "material",
                format!(
                    "cel_sim_initialize: material '{}' carries rebar particles and cannot also fill a region \
                     (declare a second material for that)",
                    self.materials[r.material].name
                ),
            ));
        }
        let rho0: Vec<f64> = self.materials.iter().map(|m| m.model.reference_density().unwrap_or(0.0)).collect();
        // each box stores the particles it updates or reaches (what the migration would leave it)
        let owned = solver.owned_faces();
        let lim = particles::limits(&solver.global_grid);
        let region = solver.box_regions().get(self.comm.rank()).copied();
        let wanted = |x: [f64; 3], size: [f64; 3]| {
            region.is_none_or(|r| particles::owns(x, &owned, &lim) || particles::touches(x, size, &r))
        };
        let (p, total) = crate::rebar::seed_where(&solver.global_grid, &spec.bars, spec.eta, &rho0, wanted)?;
        if total == 0 {
            return Err(CelError::arg("bar", "cel_sim_initialize: no bar lies inside the grid (no particle seeded)"));
        }
        solver.attach_rebar(p, fixed, void);
        solver.rebar.as_mut().unwrap().total = total;
        solver.refresh_velocity0();
        let mut rb = solver.rebar.take().unwrap();
        particles::paint_velocity(&solver.grid, &mut rb, &solver.fields.velocity0, &owned, |x| {
            self.painted_velocity(&solver.grid, x)
        });
        solver.rebar = Some(rb);
        // the boxes' particles that reach their neighbours' (each box then holds them once)
        solver.migrate_particles();
        solver.census()?;
        let rb = solver.rebar.as_ref().unwrap();
        let mats = &mut solver.fields.mats;
        particles::deposit(&solver.grid, rb, mats);
        particles::fill_remainder(&solver.grid, &rb.fixed, rb.void, &solver.models, mats, true);
        particles::start_velocity(&solver.grid, rb, &solver.fields.mats, &mut solver.fields.velocity0);
        if self.comm.is_root() {
            log::info!("rebar: {} bars, {} particles (eta {})", spec.bars.len(), rb.total, spec.eta);
        }
        solver.refresh_velocity0();
        Ok(())
    }

    /// The initial velocity painted at point `x` (m): the last region holding it (a region
    /// given by a per-cell fraction array holds the points of the cells it fills at least half),
    /// then the velocity fields; `None` where no region holds it and no field is given (m/s).
    fn painted_velocity(&self, grid: &Grid, x: [f64; 3]) -> Option<[f64; 3]> {
        // the interior cell holding x, per axis (None outside this box)
        let cell = |d: usize| {
            let r = grid.irange(d);
            let i = grid.nodes[d][r.start..=r.end].partition_point(|&v| v <= x[d]);
            (i >= 1 && i <= r.len()).then(|| r.start + i - 1)
        };
        let holds = |r: &Region| match &r.shape {
            Shape::Fractions(_) => match (cell(0), cell(1), cell(2)) {
                (Some(i), Some(j), Some(k)) => r.shape.fraction(grid, i, j, k, 1) >= 0.5,
                _ => false,
            },
            s => s.contains(x),
        };
        let mut u = self.regions.iter().rev().find(|r| holds(r)).map(|r| r.velocity);
        for v in &self.velocity_init {
            u = Some(v.at(x));
        }
        u
    }

    /// Builds the solver of a checkpointed run: allocates as `initialize` does, then lets `load`
    /// overwrite the state (clock, controller, fields, projectile) instead of painting regions.
    pub(crate) fn restore(&mut self, load: impl FnOnce(&mut Solver) -> Result<()>) -> Result<()> {
        let (grid, pool, fields) = self.allocate()?;
        let n = self.materials.len();
        let mut solver = self.solver(grid, fields, vec![0.0; n])?;
        load(&mut solver)?;
        pool.install(|| solver.update_eos());
        self.solver = Some(solver);
        self.pool = Some(pool);
        self.phase = Phase::Running;
        Ok(())
    }

    /// Grid, thread pool and zeroed fields for the description (memory checked first).
    fn allocate(&self) -> Result<(Grid, rayon::ThreadPool, Fields)> {
        let grid = self.local_grid()?;
        if self.materials.is_empty() {
            return Err(CelError::state("cel_sim_initialize: no material declared (cel_material_add_ideal_gas)"));
        }
        let padded = grid.cell_len() as u128;
        let need = padded * bytes_per_cell(&self.materials) as u128;
        let limit =
            if self.memory_limit > 0 { self.memory_limit as u128 } else { available_memory().unwrap_or(u128::MAX) };
        if need > limit {
            return Err(CelError::new(
                Status::ErrMemory,
                format!("the grid needs about {} MiB of fields but only {} MiB are available", need >> 20, limit >> 20),
            ));
        }
        let threads = resolve_threads(self.threads);
        let workers = self.pool_workers.clone();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .spawn_handler(move |thread| {
                let h = std::thread::Builder::new().name(format!("cel3d-{}", thread.index())).spawn(|| thread.run())?;
                workers.lock().unwrap_or_else(|e| e.into_inner()).push(h);
                Ok(())
            })
            .build()
            .map_err(|e| CelError::new(Status::ErrArg, format!("cannot build a pool of {threads} threads: {e}")))?;
        let fields = pool.install(|| Fields::allocate(&grid, &self.materials))?;
        Ok((grid, pool, fields))
    }

    /// The whole domain's grid, its decomposition over the ranks, and this rank's box.
    fn boxes(&self) -> Result<(Grid, crate::comm::Decomposition, Grid)> {
        let global = self.described_grid("cel_sim_initialize")?;
        let d = crate::comm::Decomposition::new(self.comm.size(), global.cells, self.decomposition)?;
        let (offset, cells) = d.box_of(self.comm.rank());
        let local = global.sub(offset, cells);
        Ok((global, d, local))
    }

    /// This rank's box.
    fn local_grid(&self) -> Result<Grid> {
        Ok(self.boxes()?.2)
    }

    /// The solver around allocated fields: models, remap priority groups, the projectile coupled
    /// in its declared state.
    fn solver(&self, grid: Grid, fields: Fields, sie_floor: Vec<f64>) -> Result<Solver> {
        let models: Vec<Model> = self.materials.iter().map(|m| m.model.clone()).collect();
        let mut prio: Vec<i32> = self.materials.iter().map(|m| m.priority).collect();
        prio.sort_unstable_by(|a, b| b.cmp(a));
        prio.dedup();
        let groups = prio
            .iter()
            .map(|p| (0..self.materials.len()).filter(|&m| self.materials[m].priority == *p).collect())
            .collect();
        let (global_grid, decomposition, _) = self.boxes()?;
        let rank = self.comm.rank();
        let neighbours: [[Option<usize>; 2]; 3] =
            std::array::from_fn(|d| std::array::from_fn(|side| decomposition.neighbour(rank, d, side)));
        let mut edge_bc = self.bc;
        for d in 0..3 {
            for side in 0..2 {
                if neighbours[d][side].is_some() {
                    edge_bc[d][side] = BoundaryKind::Outflow;
                }
            }
        }
        let edges = crate::kernels::halo::Edges { bc: edge_bc, neighbours, comm: self.comm.clone() };
        let mut solver = Solver {
            edges,
            decomposition,
            global_grid,
            grid,
            fields,
            materials: self.materials.clone(),
            models,
            strengths: self.materials.iter().map(|m| m.strength).collect(),
            shear: self.materials.iter().map(|m| m.strength.shear_modulus()).collect(),
            groups,
            bc: self.bc,
            controls: self.controls.clone(),
            time: 0.0,
            cycle: 0,
            dt_last: 0.0,
            dt_first: 0.0,
            dt_collapse: None,
            pay_solved: Vec::new(),
            initial: Totals::default(),
            timers: [0.0; crate::driver::KERNELS.len()],
            sie_floor,
            energy_unbalanced: crate::exact::ExactSum::new(),
            energy_absorbed: crate::exact::ExactSum::new(),
            crossing: crate::kernels::crossing::none(),
            crossing_saved: Vec::new(),
            projectile: None,
            rebar: None,
            eos_fresh: false,
            viscosity_fresh: false,
            poison_ghosts: false,
        };
        if let Some(ps) = &self.projectile {
            let void = self.materials.iter().position(|m| m.is_void()).ok_or_else(|| {
                CelError::state(
                    "cel_sim_initialize: a projectile needs a void material (its volume is void to the target)",
                )
            })?;
            let pc = crate::projectile::Coupled::new(
                ps.body.clone(),
                &solver.grid,
                &solver.global_grid,
                &solver.bc,
                void,
                ps.samples,
            )?;
            let mut pc = pc;
            if solver.controls.exclusion_paid {
                pc.cell_work = vec![0.0; solver.grid.cell_len()];
                pc.pay_rate = std::array::from_fn(|_| vec![0.0; solver.grid.cell_len()]);
            }
            solver.projectile = Some(pc);
        }
        Ok(solver)
    }

    fn paint(&self, grid: &Grid, f: &mut Fields) -> Result<()> {
        let multi = self.materials.len() > 1;
        let nc = grid.cell_len();
        let mut covered = vec![0.0f64; nc];
        // Mass and momentum per unit volume each cell receives from the regions, kept for the
        // cells of the whole domain that this box holds, its ghosts across internal faces
        // included (the fill is geometric, so a neighbouring rank computes the same numbers),
        // so that the node velocities below are the same for any decomposition.
        let mut mass_density = vec![0.0f64; nc];
        let mut momentum_density: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0f64; nc]);
        let inside: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| grid.domain_cells(d));
        let in_domain =
            |i: usize, j: usize, k: usize| inside[0].contains(&i) && inside[1].contains(&j) && inside[2].contains(&k);
        let interior = |i: usize, j: usize, k: usize| {
            grid.irange(0).contains(&i) && grid.irange(1).contains(&j) && grid.irange(2).contains(&k)
        };
        for r in &self.regions {
            let mat = &self.materials[r.material];
            let sie = match r.thermo {
                Thermo::Sie(e) => e,
                Thermo::Pressure(p) => sie_from_pressure(&mat.model, r.density, p)?,
            };
            let rho_r = if mat.is_void() { 0.0 } else { r.density };
            for k in inside[2].clone() {
                for j in inside[1].clone() {
                    for i in inside[0].clone() {
                        let c = grid.c(i, j, k);
                        let phi = r.shape.fraction(grid, i, j, k, self.fill_samples);
                        if phi <= 0.0 {
                            continue;
                        }
                        // what the cell held keeps 1 - phi of its volume (as its materials below)
                        mass_density[c] = mass_density[c] * (1.0 - phi) + phi * rho_r;
                        for d in 0..3 {
                            momentum_density[d][c] = momentum_density[d][c] * (1.0 - phi) + phi * rho_r * r.velocity[d];
                        }
                        if !interior(i, j, k) {
                            continue;
                        }
                        for (m, mf) in f.mats.iter_mut().enumerate() {
                            let old = if multi { mf.vf[c] } else { covered[c] };
                            let keep = old * (1.0 - phi);
                            let new_f = if m == r.material { keep + phi } else { keep };
                            if m == r.material && !mf.is_void() && new_f > 0.0 {
                                let m_old = keep * mf.density[c];
                                let m_new = phi * r.density;
                                let mass = m_old + m_new;
                                mf.sie[c] = if mass > 0.0 { (m_old * mf.sie[c] + m_new * sie) / mass } else { sie };
                                mf.density[c] = mass / new_f;
                            }
                            if multi {
                                mf.vf[c] = new_f;
                            }
                        }
                        covered[c] = covered[c] * (1.0 - phi) + phi;
                    }
                }
            }
            // the velocity of a node no mass touches: the last region's that holds the node
            let points = !matches!(r.shape, Shape::Fractions(_));
            for k in grid.nrange(2) {
                for j in grid.nrange(1) {
                    for i in grid.nrange(0) {
                        let p = [grid.nodes[0][i], grid.nodes[1][j], grid.nodes[2][k]];
                        let inside = if points {
                            r.shape.contains(p)
                        } else {
                            let mut s = 0.0;
                            let mut cnt = 0.0;
                            for dk in 0..2 {
                                for dj in 0..2 {
                                    for di in 0..2 {
                                        let (ci, cj, ck) = (i - 1 + di, j - 1 + dj, k - 1 + dk);
                                        if grid.irange(0).contains(&ci)
                                            && grid.irange(1).contains(&cj)
                                            && grid.irange(2).contains(&ck)
                                        {
                                            s += r.shape.fraction(grid, ci, cj, ck, 1);
                                            cnt += 1.0;
                                        }
                                    }
                                }
                            }
                            s >= 0.5 * cnt
                        };
                        if inside {
                            let n = grid.n(i, j, k);
                            for d in 0..3 {
                                f.velocity0[d][n] = r.velocity[d];
                            }
                        }
                    }
                }
            }
        }
        // Node velocities: the momentum the regions gave the eight cells around a node over
        // their mass (cells of the domain only), so each region's material starts with its
        // mass times its velocity; taking the velocity of the region that holds the node point
        // left the nodes just outside a curved surface at rest, and a Taylor bar started with
        // 7.7% less momentum than its mass times its speed.
        for k in grid.nrange(2) {
            for j in grid.nrange(1) {
                for i in grid.nrange(0) {
                    let (mut mass, mut mom) = (0.0, [0.0; 3]);
                    for dk in 0..2 {
                        for dj in 0..2 {
                            for di in 0..2 {
                                let (ci, cj, ck) = (i - 1 + di, j - 1 + dj, k - 1 + dk);
                                if !in_domain(ci, cj, ck) {
                                    continue;
                                }
                                let c = grid.c(ci, cj, ck);
                                let v = grid.volume(ci, cj, ck);
                                mass += v * mass_density[c];
                                for d in 0..3 {
                                    mom[d] += v * momentum_density[d][c];
                                }
                            }
                        }
                    }
                    if mass > 0.0 {
                        let n = grid.n(i, j, k);
                        for d in 0..3 {
                            f.velocity0[d][n] = mom[d] / mass;
                        }
                    }
                }
            }
        }
        // What no region covered becomes void, if declared.
        let void = self.materials.iter().position(|m| m.is_void());
        let mut gap_error = Ok(());
        'cells: for k in grid.irange(2) {
            for j in grid.irange(1) {
                for i in grid.irange(0) {
                    let c = grid.c(i, j, k);
                    let gap = 1.0 - covered[c];
                    if gap > 1e-12 {
                        match void {
                            Some(v) if multi => f.mats[v].vf[c] += gap,
                            _ => {
                                gap_error = Err(CelError::state(format!(
                                    "cel_sim_initialize: cell ({}, {}, {}) is only {:.3}% covered by regions and no void material is declared",
                                    i - GHOST + grid.offset[0],
                                    j - GHOST + grid.offset[1],
                                    k - GHOST + grid.offset[2],
                                    100.0 * covered[c]
                                )));
                                break 'cells;
                            }
                        }
                    }
                }
            }
        }
        // every rank stops on the first rank's error (no rank is left waiting in a collective)
        self.comm.agree(gap_error)?;
        for v in &self.velocity_init {
            for k in grid.nrange(2) {
                for j in grid.nrange(1) {
                    for i in grid.nrange(0) {
                        let u = v.at([grid.nodes[0][i], grid.nodes[1][j], grid.nodes[2][k]]);
                        let n = grid.n(i, j, k);
                        for d in 0..3 {
                            f.velocity0[d][n] = u[d];
                        }
                    }
                }
            }
        }
        for d in &self.deposits {
            let mut cells = Vec::new();
            let mut mass = crate::exact::ExactSum::new();
            let cell_mass = |c: usize, v: f64| -> f64 {
                f.mats.iter().filter(|m| !m.is_void()).map(|m| m.vf_at(c) * m.density[c] * v).sum()
            };
            for k in grid.irange(2) {
                for j in grid.irange(1) {
                    for i in grid.irange(0) {
                        let x = [grid.centre(0, i), grid.centre(1, j), grid.centre(2, k)];
                        let r2: f64 = (0..3).map(|a| (x[a] - d.centre[a]).powi(2)).sum();
                        if r2 <= d.radius * d.radius {
                            let c = grid.c(i, j, k);
                            mass.add(cell_mass(c, grid.volume(i, j, k)));
                            cells.push(c);
                        }
                    }
                }
            }
            if self.comm.sum_u64(cells.len() as u64) == 0 {
                // the cell of the whole domain that holds the centre, if it is in this box
                let global = self.described_grid("cel_sim_initialize")?;
                let idx: Vec<usize> = (0..3)
                    .map(|a| {
                        let nodes = &global.nodes[a];
                        let r = global.irange(a);
                        r.clone().find(|&i| d.centre[a] >= nodes[i] && d.centre[a] <= nodes[i + 1]).unwrap_or(r.start)
                    })
                    .collect();
                let local: Vec<Option<usize>> = (0..3)
                    .map(|a| {
                        // idx is a padded index of the whole grid; the box's cells start at offset
                        let li = (idx[a] - GHOST).checked_sub(grid.offset[a])?;
                        (li < grid.cells[a]).then_some(li + GHOST)
                    })
                    .collect();
                if let [Some(i), Some(j), Some(k)] = local[..] {
                    let c = grid.c(i, j, k);
                    mass.add(cell_mass(c, grid.volume(i, j, k)));
                    cells.push(c);
                }
            }
            let mut total = [mass];
            self.comm.sum_exact(&mut total);
            let mass = total[0].value();
            if mass <= 0.0 {
                return Err(CelError::state("cel_region_deposit_energy: the deposit lies in cells with no mass"));
            }
            let de = d.energy / mass;
            for c in cells {
                for m in f.mats.iter_mut().filter(|m| !m.is_void()) {
                    m.sie[c] += de;
                }
            }
        }
        // the velocity ghosts are refreshed by the solver (`initialize`), which knows the
        // box's neighbours
        Ok(())
    }

    /// The solver, if running.
    pub fn running(&self, call: &str) -> Result<&Solver> {
        self.need(Phase::Running, call)?;
        Ok(self.solver.as_ref().unwrap())
    }

    /// The cell of this rank's box that limits the next step (see `Solver::dt_limit_report`),
    /// after preparing the step as [`Simulation::stable_dt`] does (collective under MPI).
    pub fn dt_limit(&mut self) -> Result<Option<crate::driver::DtLimitCell>> {
        self.stable_dt()?;
        Ok(self.solver.as_ref().unwrap().dt_limit_cell())
    }

    /// The step the next `step` would take if not capped (CFL on the current state, growth
    /// limit, `dt_max` control), without stepping. The state is unchanged.
    pub fn stable_dt(&mut self) -> Result<f64> {
        self.need(Phase::Running, "cel_sim_stable_dt")?;
        let solver = self.solver.as_mut().unwrap();
        Ok(self.pool.as_ref().unwrap().install(|| solver.prepare()))
    }

    /// A field stored as one padded array, for zero-copy views: the array and whether it is
    /// node-centred. The mixture density, pressure and sound speed are current after every
    /// step; the node velocities are the velocities themselves.
    pub fn field_array(&self, name: &str) -> Result<(&[f64], bool)> {
        let s = self.running("cel_field_view")?;
        let f = &s.fields;
        let stored = "density, pressure, sound_speed, velocity_x, velocity_y, velocity_z, volume_fraction/<material>";
        match name {
            "density" => return Ok((&f.density, false)),
            "pressure" => return Ok((&f.pressure, false)),
            "sound_speed" => return Ok((&f.sound_speed, false)),
            "velocity_x" => return Ok((&f.velocity0[0], true)),
            "velocity_y" => return Ok((&f.velocity0[1], true)),
            "velocity_z" => return Ok((&f.velocity0[2], true)),
            _ => {}
        }
        if let Some(m) = name.strip_prefix("volume_fraction/") {
            let id = self.material_id(m)?;
            if !f.mats[id].vf.is_empty() {
                return Ok((&f.mats[id].vf, false));
            }
        }
        if self.field_names().iter().any(|n| n == name) {
            Err(CelError::unknown_among("view (this field is computed when read: use cel_field_read)", name, stored))
        } else {
            Err(CelError::unknown_among("field", name, stored))
        }
    }

    /// Takes one step no longer than `dt_cap` (infinite = uncapped). Returns the step taken.
    pub fn step(&mut self, dt_cap: f64) -> Result<f64> {
        self.need(Phase::Running, "cel_sim_step")?;
        if !(dt_cap > 0.0) {
            return Err(CelError::arg("dt_max", format!("must be > 0, got {dt_cap}")));
        }
        let solver = self.solver.as_mut().unwrap();
        let pool = self.pool.as_ref().unwrap();
        let every = self.history_every;
        let t0 = std::time::Instant::now();
        let r = pool.install(|| {
            let dt = solver.prepare().min(dt_cap);
            solver.advance(dt)?;
            let row = if solver.cycle.is_multiple_of(every) {
                let t = solver.totals();
                Some(HistoryRow {
                    time: solver.time,
                    cycle: solver.cycle,
                    dt,
                    mass: t.mass,
                    kinetic_energy: t.kinetic_energy,
                    internal_energy: t.internal_energy,
                    total_energy: t.total_energy(),
                    projectile: solver.projectile_row(&t),
                    bars: solver.bar_row(),
                })
            } else {
                None
            };
            Ok::<_, CelError>((dt, row))
        });
        self.wall_seconds += t0.elapsed().as_secs_f64();
        match r {
            Ok((dt, row)) => {
                self.history.extend(row);
                Ok(dt)
            }
            Err(e) => {
                if e.status == Status::ErrUnstable {
                    if self.comm.is_root() {
                        log::error!("{}", e.message);
                    }
                    self.poison(&e.message);
                }
                Err(e)
            }
        }
    }

    /// Steps until `t_end` (landing on it exactly); `progress(time, cycle)` may return false to
    /// stop early. Returns the number of steps taken.
    pub fn advance_to(&mut self, t_end: f64, mut progress: impl FnMut(f64, u64) -> bool) -> Result<u64> {
        self.need(Phase::Running, "cel_sim_advance_to")?;
        check_finite("t_end", t_end)?;
        let mut steps = 0;
        loop {
            let t = self.solver.as_ref().unwrap().time;
            let left = t_end - t;
            if left <= 1e-12 * t_end.abs().max(1e-300) {
                break;
            }
            // Avoid a sliver step: split the last two steps evenly when close to t_end.
            self.step(left)?;
            steps += 1;
            let s = self.solver.as_ref().unwrap();
            if !progress(s.time, s.cycle) {
                return Err(CelError::new(
                    Status::ErrCancelled,
                    format!("stopped by the progress callback at cycle {}", s.cycle),
                ));
            }
        }
        Ok(steps)
    }

    /// Interior cell counts.
    pub fn cells(&self) -> Result<[usize; 3]> {
        let mut n = [0; 3];
        for d in 0..3 {
            n[d] = self.axes[d].as_ref().ok_or_else(|| CelError::state("grid axes not set"))?.cells();
        }
        Ok(n)
    }

    /// Names of the cell fields available for this simulation.
    pub fn field_names(&self) -> Vec<String> {
        let mut v: Vec<String> =
            ["density", "pressure", "sie", "sound_speed", "velocity_x", "velocity_y", "velocity_z", "viscosity"]
                .iter()
                .map(|s| s.to_string())
                .collect();
        if self.materials.len() > 1 {
            for m in &self.materials {
                v.push(format!("volume_fraction/{}", m.name));
            }
            for m in self.materials.iter().filter(|m| !m.is_void()) {
                v.push(format!("material_density/{}", m.name));
                v.push(format!("material_sie/{}", m.name));
                v.push(format!("material_pressure/{}", m.name));
            }
        }
        if self.materials.iter().any(|m| m.has_strength()) {
            v.push("plastic_strain".into());
            for m in self.materials.iter().filter(|m| m.has_strength()) {
                v.push(format!("material_plastic_strain/{}", m.name));
            }
        }
        if self.materials.iter().any(|m| matches!(m.model, Model::Hjc(_))) {
            v.push("damage".into());
            for m in self.materials.iter().filter(|m| matches!(m.model, Model::Hjc(_))) {
                v.push(format!("material_damage/{}", m.name));
            }
        }
        v
    }

    /// Copies cell field `name` (interior, x fastest) into `out` (length = cell count).
    pub fn read_field(&self, name: &str, out: &mut [f64]) -> Result<()> {
        let s = self.running("cel_field_read")?;
        let g = &s.grid;
        let n = g.interior_cells();
        if out.len() != n {
            return Err(CelError::new(
                Status::ErrSize,
                format!("argument 'len': field '{name}' has {n} values, buffer holds {}", out.len()),
            ));
        }
        let f = &s.fields;
        let mat_of = |prefix: &str| -> Result<Option<usize>> {
            match name.strip_prefix(prefix) {
                Some(m) => Ok(Some(self.material_id(m)?)),
                None => Ok(None),
            }
        };
        let ns = g.nstride();
        let node_avg = |a: &[f64], i: usize, j: usize, k: usize| {
            let n0 = g.n(i, j, k);
            let mut s = 0.0;
            for dk in 0..2 {
                for dj in 0..2 {
                    for di in 0..2 {
                        s += a[n0 + di * ns[0] + dj * ns[1] + dk * ns[2]];
                    }
                }
            }
            0.125 * s
        };
        enum Src<'a> {
            Cell(&'a [f64]),
            Node(&'a [f64]),
            Sie,
            Visc,
            Vf(usize),
            MatCell(&'a [f64], usize),
            MatPressure(usize),
            /// Volume-fraction-weighted mean of extra quantity `q` over the materials that have it.
            Mixed(usize),
        }
        use crate::kernels::strength::{DAMAGE, PLASTIC_STRAIN};
        let extra_of = |prefix: &str, q: usize| -> Result<Option<&[f64]>> {
            match mat_of(prefix)? {
                Some(m) if f.mats[m].extra.len() > q => Ok(Some(&f.mats[m].extra[q][..])),
                Some(_) => Err(CelError::unknown(
                    "field (the material has no such state: plastic strain needs strength, damage needs HJC)",
                    name,
                )),
                None => Ok(None),
            }
        };
        let src = match name {
            "density" => Src::Cell(&f.density),
            "pressure" => Src::Cell(&f.pressure),
            "sound_speed" => Src::Cell(&f.sound_speed),
            "sie" => Src::Sie,
            "viscosity" => Src::Visc,
            "velocity_x" => Src::Node(&f.velocity0[0]),
            "velocity_y" => Src::Node(&f.velocity0[1]),
            "velocity_z" => Src::Node(&f.velocity0[2]),
            "plastic_strain" if f.mats.iter().any(|m| m.extra.len() > PLASTIC_STRAIN) => Src::Mixed(PLASTIC_STRAIN),
            "damage" if f.mats.iter().any(|m| m.extra.len() > DAMAGE) => Src::Mixed(DAMAGE),
            _ => {
                let (ep, dmg) =
                    (extra_of("material_plastic_strain/", PLASTIC_STRAIN)?, extra_of("material_damage/", DAMAGE)?);
                if let Some(a) = ep.or(dmg) {
                    Src::MatCell(
                        a,
                        mat_of(if ep.is_some() { "material_plastic_strain/" } else { "material_damage/" })?.unwrap(),
                    )
                } else if let Some(m) = mat_of("material_pressure/")? {
                    if f.mats[m].is_void() {
                        return Err(CelError::unknown("field (void has no pressure)", name));
                    }
                    Src::MatPressure(m)
                } else if let Some(m) = mat_of("volume_fraction/")? {
                    if self.materials.len() == 1 {
                        return Err(CelError::unknown("field (single-material scene has no volume fractions)", name));
                    }
                    Src::Vf(m)
                } else if let Some(m) = mat_of("material_density/")? {
                    let mf = &f.mats[m];
                    if mf.is_void() {
                        return Err(CelError::unknown("field (void has no density)", name));
                    }
                    Src::MatCell(&mf.density, m)
                } else if let Some(m) = mat_of("material_sie/")? {
                    let mf = &f.mats[m];
                    if mf.is_void() {
                        return Err(CelError::unknown("field (void has no energy)", name));
                    }
                    Src::MatCell(&mf.sie, m)
                } else {
                    return Err(CelError::unknown_among("field", name, &self.field_names().join(", ")));
                }
            }
        };
        let mut o = 0;
        for k in g.irange(2) {
            for j in g.irange(1) {
                for i in g.irange(0) {
                    let c = g.c(i, j, k);
                    out[o] = match &src {
                        Src::Cell(a) => a[c],
                        Src::Node(a) => node_avg(a, i, j, k),
                        Src::Visc => f.viscosity[0][c] + f.viscosity[1][c] + f.viscosity[2][c],
                        Src::Vf(m) => f.mats[*m].vf[c],
                        Src::MatCell(a, m) => {
                            if f.mats[*m].vf_at(c) > 0.0 {
                                a[c]
                            } else {
                                0.0
                            }
                        }
                        Src::MatPressure(m) => {
                            let mf = &f.mats[*m];
                            if mf.vf_at(c) > 0.0 {
                                let occ = s.projectile.as_ref().map_or(0.0, |p| p.fraction[c]);
                                let free = crate::materials::free_void(&f.mats, c, occ);
                                let (rho, e) = (mf.density[c], mf.sie[c]);
                                crate::materials::eos_in_cell(
                                    &s.models[*m],
                                    rho,
                                    e,
                                    mf.history(c),
                                    crate::materials::Floors::of(&s.models[*m], mf).at(free),
                                )
                                .0
                            } else {
                                0.0
                            }
                        }
                        Src::Mixed(q) => {
                            let (mut w, mut v) = (0.0, 0.0);
                            for mf in f.mats.iter().filter(|m| m.extra.len() > *q) {
                                w += mf.vf_at(c);
                                v += mf.vf_at(c) * mf.extra[*q][c];
                            }
                            if w > 0.0 { v / w } else { 0.0 }
                        }
                        Src::Sie => {
                            let (mut m, mut e) = (0.0, 0.0);
                            for mf in f.mats.iter().filter(|m| !m.is_void()) {
                                let mm = mf.vf_at(c) * mf.density[c];
                                m += mm;
                                e += mm * mf.sie[c];
                            }
                            if m > 0.0 { e / m } else { 0.0 }
                        }
                    };
                    o += 1;
                }
            }
        }
        Ok(())
    }
}

impl Simulation {
    /// Writes `fields_<cycle>.h5`, `fields.xmf`, `history.csv` and `summary.json` into `dir`.
    pub fn write_output(&mut self, dir: &std::path::Path) -> Result<()> {
        let solver = self.running("cel_output_write")?;
        let comm = self.comm.clone();
        let root = comm.is_root();
        if root {
            std::fs::create_dir_all(dir).map_err(|e| CelError::io(dir, e))?;
        }
        let names = self.field_names();
        let n = solver.grid.interior_cells();
        let g = &solver.global_grid;
        let file = crate::io::field_file_name(solver.cycle);
        let (time, cycle, cells) = (solver.time, solver.cycle, g.cells);
        // Rank 0 writes the whole domain into one file, a field at a time: each box's field is
        // read, checked and gathered, so no rank holds more than one field beyond its state.
        // The file keeps a temporary name until every rank has found its fields finite.
        let mut out: Option<Result<crate::io::hdf5_fields::FieldFile>> = root.then(|| {
            let nodes: Vec<&[f64]> = (0..3).map(|d| &g.nodes[d][GHOST..GHOST + g.cells[d] + 1]).collect();
            crate::io::hdf5_fields::FieldFile::create(
                &dir.join(&file),
                time,
                cycle,
                [nodes[0], nodes[1], nodes[2]],
                cells,
            )
        });
        let mut bad = Ok(());
        for name in &names {
            let mut v = vec![0.0; n];
            self.read_field(name, &mut v)?;
            if bad.is_ok()
                && let Some(i) = v.iter().position(|x| !x.is_finite())
            {
                let g = &solver.grid;
                let (nx, ny) = (g.cells[0], g.cells[1]);
                let (ci, cj, ck) = (i % nx + g.offset[0], (i / nx) % ny + g.offset[1], i / (nx * ny) + g.offset[2]);
                bad = Err(CelError::new(
                    Status::ErrUnstable,
                    format!(
                        "cel_output_write: field '{name}' has a non-finite value at cell ({ci}, {cj}, {ck}); not written"
                    ),
                ));
            }
            // collective: every rank gathers every field, whatever it or rank 0 found
            let whole = comm.gather_cells(&solver.decomposition, v);
            if let (Some(Ok(f)), Some(values)) = (out.as_mut(), whole)
                && let Err(e) = f.add_cells(&crate::io::hdf5_fields::NamedField { name, values: &values })
            {
                out = Some(Err(e));
            }
        }
        comm.agree(bad)?;
        let summary = self.summary_json()?;
        let solver = self.solver.as_ref().unwrap();
        // the particles, gathered in id order on rank 0 (collective)
        let gathered = solver.gather_particles()?;
        let written = match out {
            Some(f) => f.and_then(|mut f| {
                let quantities = gathered.unwrap_or_default();
                let particles: Vec<crate::io::hdf5_fields::NamedField> = quantities
                    .iter()
                    .map(|(name, values)| crate::io::hdf5_fields::NamedField { name, values })
                    .collect();
                f.add_particles(&particles)?;
                f.finish()
            }),
            None => Ok(()),
        };
        comm.agree(written)?;
        self.outputs.retain(|r| r.file != file);
        let particles = solver.rebar.as_ref().map_or(0, |r| r.total as u64);
        self.outputs.push(OutputRecord { time, cycle, file, particles });
        if root {
            crate::io::atomic_write(&dir.join("fields.xmf"), crate::io::xdmf(&self.outputs, cells, &names).as_bytes())?;
            crate::io::atomic_write(&dir.join("history.csv"), crate::io::history_csv(&self.history).as_bytes())?;
            crate::io::atomic_write(&dir.join("summary.json"), summary.as_bytes())?;
        }
        Ok(())
    }

    /// `summary.json` text: cells, cycles, wall seconds, cell-updates per second, conservation
    /// errors, kernel time shares.
    pub fn summary_json(&self) -> Result<String> {
        let s = self.running("summary")?;
        let pool = self.pool.as_ref().unwrap();
        let t = pool.install(|| s.totals());
        let cells = s.global_grid.interior_cells();
        let rel = |a: f64, b: f64| if b != 0.0 { (a - b) / b } else { a - b };
        let total_kernel: f64 = s.timers.iter().sum();
        let shares: serde_json::Map<String, serde_json::Value> = crate::driver::KERNELS
            .iter()
            .zip(s.timers)
            .map(|(k, v)| (k.to_string(), serde_json::json!(if total_kernel > 0.0 { v / total_kernel } else { 0.0 })))
            .collect();
        // what the non_reflecting faces took out belongs to the balance (zero without them)
        let absorbed = s.energy_absorbed_total();
        let (mass_in, momentum_in, energy_in) = s.crossing_total();
        let v = serde_json::json!({
            "version": crate::VERSION,
            "cells": cells,
            "grid": s.global_grid.cells,
            "ranks": self.comm.size(),
            "decomposition": s.decomposition.dims,
            "halo_bytes_sent_by_rank0": self.comm.halo_bytes(),
            "materials": self.materials.iter().map(|m| m.name.clone()).collect::<Vec<_>>(),
            "threads": pool.current_num_threads(),
            "cycles": s.cycle,
            "time_s": s.time,
            "wall_seconds": self.wall_seconds,
            "cell_updates_per_second": if self.wall_seconds > 0.0 { (cells as f64 * s.cycle as f64) / self.wall_seconds } else { 0.0 },
            "mass_kg": t.mass,
            "total_energy_J": t.total_energy(),
            "mass_relative_error": rel(t.mass - mass_in, s.initial.mass),
            "energy_relative_error": rel(t.total_energy() + absorbed - energy_in, s.initial.total_energy()),
            "mass_change_relative": rel(t.mass, s.initial.mass),
            "energy_change_relative": rel(t.total_energy(), s.initial.total_energy()),
            "energy_unbalanced_by_remap_J": s.energy_unbalanced_total(),
            "energy_absorbed_by_boundaries_J": absorbed,
            "through_open_faces": {
                "mass_in_kg": mass_in,
                "momentum_in_kg_m_per_s": momentum_in,
                "energy_in_J": energy_in,
            },
            "kernel_time_share": shares,
        });
        let mut v = v;
        if let Some(r) = &s.rebar {
            v["rebar"] = serde_json::json!({
                "particles": r.total,
                "particles_held_by_rank0": r.particles.len(),
                "max_displacement_m": r.max_displacement,
                "max_plastic_strain": r.max_plastic_strain,
                "exclusion_work_J": r.exclusion_work,
            });
        }
        if let Some(pc) = &s.projectile {
            let f = &pc.flight;
            let num = |x: f64| if x.is_finite() { serde_json::json!(x) } else { serde_json::Value::Null };
            let status = ["flying", "stopped", "exited", "left_domain"][f.status as usize];
            let ke0 = {
                let mut b = pc.body.clone();
                b.state = b.initial;
                b.kinetic_energy()
            };
            v["projectile"] = serde_json::json!({
                "status": status,
                "depth_of_penetration_m": f.depth_max,
                "depth_now_m": f.depth(&pc.body),
                "residual_velocity_m_s": num(f.residual_velocity),
                "time_to_stop_s": num(if f.status == crate::projectile::Status::Stopped { f.stop_time } else { f64::NAN }),
                "exit_time_s": num(f.exit_time),
                "velocity_m_s": pc.body.state.velocity,
                "tip_m": pc.body.tip(),
                "axis": pc.body.state.axis,
                "target_face_distance_m": num(f.face),
                "target_rear_distance_m": num(f.rear),
                "kinetic_energy_J": pc.body.kinetic_energy(),
                "initial_kinetic_energy_J": ke0,
                "constraint_dissipation_J": pc.dissipated / pc.share,
                "target_volume_displaced_m3": pc.displaced / pc.share,
                "exclusion_work_J": pc.exclusion_work / pc.share,
                "exclusion_paid_J": pc.exclusion_paid / pc.share,
                "max_target_volume_inside_m3": pc.embedded_max / pc.share,
                "projectile_volume_m3": pc.body.geometry.volume(),
                "momentum_total_kg_m_s": t.total_momentum(),
                "domain_share": pc.share,
            });
        }
        Ok(serde_json::to_string_pretty(&v).unwrap() + "\n")
    }
}

/// Threads for a handle: explicit, else `CEL_NUM_THREADS`, else all cores.
pub fn resolve_threads(requested: usize) -> usize {
    if requested > 0 {
        return requested;
    }
    if let Some(n) = std::env::var("CEL_NUM_THREADS").ok().and_then(|s| s.parse::<usize>().ok()).filter(|&n| n > 0) {
        return n;
    }
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
}

/// Physical memory available now (Linux `MemAvailable`), bytes.
pub fn available_memory() -> Option<u128> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = s.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
