//! Checkpoint/restart: the complete state of a running simulation in one file, so that a
//! restarted run continues bit for bit as if it had never stopped.
//!
//! File layout (little endian):
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `CEL3DCKP` |
//! | 4 | format version ([`FORMAT_VERSION`]) |
//! | 8 | payload length n |
//! | n | payload (below) |
//! | 8 | FNV-1a 64 checksum of the payload |
//!
//! The payload is the description the solver is rebuilt from (axes, boundaries, materials,
//! controls, the projectile as declared) followed by the state: clock and time-step controller
//! (time, cycle, last and first step), the initial totals, the energy bookkeeping, the health
//! check's energy floors, every material's state arrays (volume fraction, density, energy,
//! deviatoric stress, plastic strain, HJC compaction and damage; ghosts included), both node
//! velocity arrays, the coupled projectile (body, occupancy, exchange, flight record and
//! filter state), the history rows and the list of field files written. Work arrays that
//! every step recomputes before reading (pressure, viscosity, fluxes) are not stored.
//!
//! A file that is truncated, has another magic or version, or fails the checksum is rejected
//! with a message; nothing of it is loaded. Files are written atomically (`io::atomic_write`).

use std::path::Path;

use crate::driver::Controls;
use crate::error::{CelError, Result, Status};
use crate::hjc::{Hjc, HjcParams};
use crate::io::{BarRow, HistoryRow, OutputRecord, ProjectileRow};
use crate::kernels::couple::Exchange;
use crate::kernels::halo::BoundaryKind;
use crate::kernels::summary::Totals;
use crate::kernels::viscosity::ViscosityCoefficients;
use crate::materials::{JohnsonCook, Material, MieGruneisen, Model, Strength};
use crate::mesh::Axis;
use crate::projectile::{Coupled, Flight, Geometry, Nose, Projectile, State};
use crate::sim::{ProjectileSpec, Simulation};

/// File magic.
pub const MAGIC: &[u8; 8] = b"CEL3DCKP";
/// Format version this library writes and reads.
pub const FORMAT_VERSION: u32 = 6;
const HEADER: usize = 8 + 4 + 8;

/// Serialises into a byte buffer.
#[derive(Default)]
pub struct Writer {
    buf: Vec<u8>,
}

/// Reads back what [`Writer`] wrote; every read is bounds-checked.
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl Writer {
    fn bytes(&mut self, b: &[u8]) {
        self.buf.extend_from_slice(b);
    }
    /// An enum variant: its tag, then its data.
    fn variant(&mut self, tag: u64, data: &impl Pack) {
        tag.pack(self);
        data.pack(self);
    }
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if n > self.buf.len() - self.pos {
            return Err(corrupt(format!("payload ends early (needs {n} bytes at offset {})", self.pos)));
        }
        let s = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn len(&mut self, min_item: usize) -> Result<usize> {
        let n = u64::unpack(self)?;
        let left = (self.buf.len() - self.pos) as u64;
        if n.saturating_mul(min_item as u64) > left {
            return Err(corrupt(format!("a length of {n} items exceeds the {left} bytes left")));
        }
        Ok(n as usize)
    }
}

fn corrupt(why: String) -> CelError {
    CelError::new(Status::ErrIo, format!("checkpoint is corrupt: {why}"))
}

/// A type that goes into a checkpoint.
pub trait Pack: Sized {
    /// Appends `self`.
    fn pack(&self, w: &mut Writer);
    /// Reads one value.
    fn unpack(r: &mut Reader) -> Result<Self>;
}

impl Pack for u64 {
    fn pack(&self, w: &mut Writer) {
        w.bytes(&self.to_le_bytes());
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        Ok(u64::from_le_bytes(r.take(8)?.try_into().unwrap()))
    }
}

impl Pack for i64 {
    fn pack(&self, w: &mut Writer) {
        (*self as u64).pack(w);
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        Ok(u64::unpack(r)? as i64)
    }
}

impl Pack for f64 {
    fn pack(&self, w: &mut Writer) {
        self.to_bits().pack(w);
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        Ok(f64::from_bits(u64::unpack(r)?))
    }
}

impl Pack for usize {
    fn pack(&self, w: &mut Writer) {
        (*self as u64).pack(w);
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        usize::try_from(u64::unpack(r)?).map_err(|_| corrupt("an index does not fit this machine".into()))
    }
}

impl Pack for i32 {
    fn pack(&self, w: &mut Writer) {
        (*self as i64 as u64).pack(w);
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        i32::try_from(u64::unpack(r)? as i64).map_err(|_| corrupt("an i32 is out of range".into()))
    }
}

impl Pack for bool {
    fn pack(&self, w: &mut Writer) {
        w.bytes(&[u8::from(*self)]);
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        match r.take(1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(corrupt(format!("boolean byte {b}"))),
        }
    }
}

impl Pack for String {
    fn pack(&self, w: &mut Writer) {
        self.len().pack(w);
        w.bytes(self.as_bytes());
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        let n = r.len(1)?;
        String::from_utf8(r.take(n)?.to_vec()).map_err(|_| corrupt("a name is not UTF-8".into()))
    }
}

impl<T: Pack> Pack for Vec<T> {
    fn pack(&self, w: &mut Writer) {
        self.len().pack(w);
        for x in self {
            x.pack(w);
        }
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        let n = r.len(1)?;
        (0..n).map(|_| T::unpack(r)).collect()
    }
}

impl<T: Pack> Pack for Option<T> {
    fn pack(&self, w: &mut Writer) {
        self.is_some().pack(w);
        if let Some(x) = self {
            x.pack(w);
        }
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        Ok(if bool::unpack(r)? { Some(T::unpack(r)?) } else { None })
    }
}

impl<T: Pack, const N: usize> Pack for [T; N] {
    fn pack(&self, w: &mut Writer) {
        for x in self {
            x.pack(w);
        }
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        let v: Vec<T> = (0..N).map(|_| T::unpack(r)).collect::<Result<_>>()?;
        Ok(v.try_into().unwrap_or_else(|_| unreachable!()))
    }
}

impl<A: Pack, B: Pack> Pack for (A, B) {
    fn pack(&self, w: &mut Writer) {
        self.0.pack(w);
        self.1.pack(w);
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        Ok((A::unpack(r)?, B::unpack(r)?))
    }
}

impl Pack for std::ops::Range<usize> {
    fn pack(&self, w: &mut Writer) {
        (self.start, self.end).pack(w);
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        let (a, b) = <(usize, usize)>::unpack(r)?;
        Ok(a..b)
    }
}

/// Packs a struct field by field (adding a field to the struct without listing it here fails
/// to compile, so a checkpoint cannot silently miss state).
macro_rules! packed {
    ($t:ty { $($f:ident),* $(,)? }) => {
        impl Pack for $t {
            fn pack(&self, w: &mut Writer) {
                $( self.$f.pack(w); )*
            }
            fn unpack(r: &mut Reader) -> Result<Self> {
                Ok(Self { $( $f: Pack::unpack(r)?, )* })
            }
        }
    };
}

/// Packs a fieldless or tuple-free enum through a tag.
macro_rules! tagged {
    ($t:ty, $what:literal { $($tag:literal => $v:path),* $(,)? }) => {
        impl Pack for $t {
            fn pack(&self, w: &mut Writer) {
                let tag: u64 = match self { $( $v => $tag, )* };
                tag.pack(w);
            }
            fn unpack(r: &mut Reader) -> Result<Self> {
                match u64::unpack(r)? {
                    $( $tag => Ok($v), )*
                    t => Err(corrupt(format!(concat!("unknown ", $what, " tag {}"), t))),
                }
            }
        }
    };
}

packed!(Axis { nodes });
packed!(MieGruneisen { rho0, c0, gamma0, a, s1, s2, s3 });
packed!(JohnsonCook { shear_modulus, a, b, n, c, m, rate0, t_room, t_melt, specific_heat });
packed!(HjcParams {
    density,
    shear_modulus,
    a,
    b,
    c,
    n,
    fc,
    t,
    efmin,
    eps0,
    smax,
    p_crush,
    mu_crush,
    p_lock,
    mu_lock,
    d1,
    d2,
    k1,
    k2,
    k3
});
packed!(Hjc { p, k_elastic, mu_plock });
packed!(Material { name, model, priority, strength });
packed!(ViscosityCoefficients { quadratic, linear });
packed!(Controls {
    cfl,
    dt_growth,
    dt_initial_fraction,
    dt_min_fraction,
    dt_max,
    viscosity,
    kinetic_energy_fix,
    cfl_unchecked,
    hourglass,
    contact_band,
    exclusion_paid
});
packed!(Geometry { diameter, length, nose, mass });
packed!(State { centre, axis, velocity, omega });
packed!(Projectile { geometry, xi_cm, inertia, friction, state, initial });
packed!(ProjectileSpec { body, samples, filter_hz });
packed!(Exchange { impulse, angular, dissipated, nodes });
packed!(Flight {
    dir,
    tip0,
    face,
    rear,
    filter_hz,
    filtered,
    filtered_rate,
    deceleration,
    depth_max,
    status,
    stop_time,
    v0,
    exit_time,
    residual_velocity
});
packed!(Coupled {
    body,
    fraction,
    block,
    mirror,
    void,
    samples,
    last,
    force,
    velocity_before,
    dissipated,
    displaced,
    embedded,
    embedded_max,
    exclusion_work,
    cell_work,
    pay_rate,
    exclusion_paid,
    share,
    flight
});
packed!(crate::rebar::Bar { start, end, diameter, material, id });
packed!(crate::sim::RebarSpec { bars, eta });
packed!(crate::rebar::Particles {
    id,
    position,
    origin,
    size,
    mass,
    bar,
    material,
    velocity,
    density,
    sie,
    stress,
    plastic_strain
});

/// The rebar state of a box that is not rebuilt from the description: its particles (with
/// their start-of-step centres, which decide the box that updated them), the total count and
/// the accumulated results. The work arrays are refilled at the next step's start.
struct RebarState {
    particles: crate::rebar::Particles,
    before: [Vec<f64>; 3],
    total: usize,
    exclusion_work: f64,
    max_displacement: f64,
    max_plastic_strain: f64,
}
packed!(RebarState { particles, before, total, exclusion_work, max_displacement, max_plastic_strain });

packed!(Totals { mass, momentum, internal_energy, kinetic_energy, projectile_momentum, projectile_kinetic_energy });
packed!(ProjectileRow {
    tip,
    velocity,
    deceleration,
    deceleration_filtered,
    depth,
    force,
    kinetic_energy,
    total_momentum
});
packed!(HistoryRow { time, cycle, dt, mass, kinetic_energy, internal_energy, total_energy, projectile, bars });
packed!(BarRow { max_displacement, particles, mass });
packed!(OutputRecord { time, cycle, file, particles });

tagged!(BoundaryKind, "boundary" { 0 => BoundaryKind::Symmetry, 1 => BoundaryKind::Outflow });
tagged!(crate::projectile::Status, "projectile status" {
    0 => crate::projectile::Status::Flying,
    1 => crate::projectile::Status::Stopped,
    2 => crate::projectile::Status::Exited,
    3 => crate::projectile::Status::LeftDomain,
});

impl Pack for Nose {
    fn pack(&self, w: &mut Writer) {
        match self {
            Nose::Ogive { crh } => w.variant(0, crh),
            Nose::Hemisphere => 1u64.pack(w),
            Nose::Flat => 2u64.pack(w),
        }
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        match u64::unpack(r)? {
            0 => Ok(Nose::Ogive { crh: f64::unpack(r)? }),
            1 => Ok(Nose::Hemisphere),
            2 => Ok(Nose::Flat),
            t => Err(corrupt(format!("unknown nose tag {t}"))),
        }
    }
}

impl Pack for Model {
    fn pack(&self, w: &mut Writer) {
        match self {
            Model::IdealGas { gamma } => w.variant(0, gamma),
            Model::MieGruneisen(m) => w.variant(1, m),
            Model::Hjc(h) => w.variant(2, h),
            Model::Void => 3u64.pack(w),
        }
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        match u64::unpack(r)? {
            0 => Ok(Model::IdealGas { gamma: f64::unpack(r)? }),
            1 => Ok(Model::MieGruneisen(Pack::unpack(r)?)),
            2 => Ok(Model::Hjc(Pack::unpack(r)?)),
            3 => Ok(Model::Void),
            t => Err(corrupt(format!("unknown material model tag {t}"))),
        }
    }
}

impl Pack for Strength {
    fn pack(&self, w: &mut Writer) {
        match self {
            Strength::None => 0u64.pack(w),
            Strength::ElasticPlastic { shear_modulus, yield_stress } => w.variant(1, &(*shear_modulus, *yield_stress)),
            Strength::JohnsonCook(j) => w.variant(2, j),
            Strength::Hjc(h) => w.variant(3, h),
        }
    }
    fn unpack(r: &mut Reader) -> Result<Self> {
        match u64::unpack(r)? {
            0 => Ok(Strength::None),
            1 => {
                let (shear_modulus, yield_stress) = <(f64, f64)>::unpack(r)?;
                Ok(Strength::ElasticPlastic { shear_modulus, yield_stress })
            }
            2 => Ok(Strength::JohnsonCook(Pack::unpack(r)?)),
            3 => Ok(Strength::Hjc(Pack::unpack(r)?)),
            t => Err(corrupt(format!("unknown strength tag {t}"))),
        }
    }
}

/// The state arrays of one material (the remap work array `half_pressure` is recomputed).
struct MaterialState {
    vf: Vec<f64>,
    density: Vec<f64>,
    sie: Vec<f64>,
    extra: Vec<Vec<f64>>,
}
packed!(MaterialState { vf, density, sie, extra });

/// FNV-1a, 64 bit.
fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The checkpoint bytes of a running simulation.
pub fn encode(sim: &Simulation) -> Result<Vec<u8>> {
    let s = sim.running("cel_sim_checkpoint")?;
    let mut w = Writer::default();
    crate::VERSION.to_string().pack(&mut w);
    // description
    let axes: Vec<Axis> = sim.axes.iter().map(|a| a.clone().expect("running implies axes")).collect();
    axes.pack(&mut w);
    sim.bc.pack(&mut w);
    sim.materials.pack(&mut w);
    sim.controls.pack(&mut w);
    (sim.fill_samples, sim.history_every).pack(&mut w);
    sim.projectile.pack(&mut w);
    sim.rebar.pack(&mut w);
    // the rank layout this file belongs to (one file per rank under MPI)
    ((sim.comm.size(), sim.comm.rank()), s.decomposition.dims).pack(&mut w);
    // clock, controller, bookkeeping
    (s.time, s.cycle).pack(&mut w);
    (s.dt_last, s.dt_first).pack(&mut w);
    s.initial.pack(&mut w);
    s.timers.pack(&mut w);
    s.sie_floor.pack(&mut w);
    // this rank's exact accumulator (its limbs), so a restart continues the sum exactly
    (s.energy_unbalanced.limbs(), s.energy_unbalanced.nonfinite()).pack(&mut w);
    // fields
    s.fields.mats.len().pack(&mut w);
    for mf in &s.fields.mats {
        // write through the same layout MaterialState reads
        mf.vf.pack(&mut w);
        mf.density.pack(&mut w);
        mf.sie.pack(&mut w);
        mf.extra.pack(&mut w);
    }
    s.fields.velocity0.pack(&mut w);
    s.fields.velocity1.pack(&mut w);
    s.projectile.pack(&mut w);
    s.rebar
        .as_ref()
        .map(|r| RebarState {
            particles: r.particles.clone(),
            before: r.before.clone(),
            total: r.total,
            exclusion_work: r.exclusion_work,
            max_displacement: r.max_displacement,
            max_plastic_strain: r.max_plastic_strain,
        })
        .pack(&mut w);
    // host-visible records
    sim.history.pack(&mut w);
    sim.outputs.pack(&mut w);
    sim.wall_seconds.pack(&mut w);
    let payload = w.buf;
    let mut out = Vec::with_capacity(HEADER + payload.len() + 8);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    out.extend_from_slice(&checksum(&payload).to_le_bytes());
    Ok(out)
}

/// Writes a checkpoint of a running simulation to `path` atomically.
pub fn write(sim: &Simulation, path: &Path) -> Result<()> {
    let comm = sim.comm.clone();
    let path = &rank_path(path, &comm);
    let written = encode(sim).and_then(|bytes| crate::io::atomic_write(path, &bytes).map(|_| bytes.len()));
    let bytes_len = comm.agree(written)?;
    let s = sim.running("cel_sim_checkpoint")?;
    if comm.is_root() {
        log::info!("checkpoint {} written: cycle {}, t = {:e} s, {} bytes", path.display(), s.cycle, s.time, bytes_len);
    }
    Ok(())
}

/// Checks the framing (magic, version, length, checksum) and returns the payload.
fn payload<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a [u8]> {
    let bad = |why: String| CelError::new(Status::ErrIo, format!("{}: not a usable checkpoint: {why}", path.display()));
    if bytes.len() < HEADER + 8 {
        return Err(bad(format!("{} bytes is shorter than the {}-byte frame", bytes.len(), HEADER + 8)));
    }
    if &bytes[..8] != MAGIC {
        return Err(bad("wrong magic (not a cel3d checkpoint)".into()));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if version != FORMAT_VERSION {
        return Err(bad(format!("format version {version}; this library reads version {FORMAT_VERSION}")));
    }
    let n = u64::from_le_bytes(bytes[12..20].try_into().unwrap());
    let have = (bytes.len() - HEADER - 8) as u64;
    if n != have {
        return Err(bad(format!("truncated or padded: the header promises {n} payload bytes, the file has {have}")));
    }
    let body = &bytes[HEADER..HEADER + n as usize];
    let want = u64::from_le_bytes(bytes[HEADER + n as usize..].try_into().unwrap());
    if checksum(body) != want {
        return Err(bad("checksum mismatch (the file is damaged)".into()));
    }
    Ok(body)
}

/// Rebuilds a running simulation from checkpoint bytes; `threads` as for a new handle (results
/// do not depend on it).
pub fn decode(
    bytes: &[u8],
    path: &Path,
    threads: usize,
    memory_limit: usize,
    comm: std::sync::Arc<crate::comm::Comm>,
) -> Result<Simulation> {
    let body = payload(bytes, path)?;
    let r = &mut Reader { buf: body, pos: 0 };
    let _written_by = String::unpack(r)?;
    let mut sim = Simulation::new();
    sim.threads = threads;
    sim.memory_limit = memory_limit;
    sim.comm = comm;
    let axes: Vec<Axis> = Pack::unpack(r)?;
    if axes.len() != 3 {
        return Err(corrupt(format!("{} axes", axes.len())));
    }
    for (d, a) in axes.into_iter().enumerate() {
        if a.nodes.len() < 2 || a.nodes.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(corrupt(format!("axis {d} nodes are not strictly increasing")));
        }
        sim.axes[d] = Some(a);
    }
    sim.bc = Pack::unpack(r)?;
    sim.materials = Pack::unpack(r)?;
    sim.controls = Pack::unpack(r)?;
    (sim.fill_samples, sim.history_every) = Pack::unpack(r)?;
    sim.projectile = Pack::unpack(r)?;
    sim.rebar = Pack::unpack(r)?;
    let carried = match &sim.rebar {
        Some(spec) => {
            if spec.bars.iter().any(|b| b.material >= sim.materials.len()) {
                return Err(corrupt("a bar of an undeclared material".into()));
            }
            Some(sim.rebar_materials(spec)?)
        }
        None => None,
    };
    let ((ranks, rank), dims): ((usize, usize), [usize; 3]) = Pack::unpack(r)?;
    if ranks != sim.comm.size() || rank != sim.comm.rank() {
        return Err(CelError::new(
            Status::ErrMpi,
            format!(
                "{}: written by rank {rank} of {ranks}, read by rank {} of {} (restart on the rank count that wrote it)",
                path.display(),
                sim.comm.rank(),
                sim.comm.size()
            ),
        ));
    }
    sim.decomposition = Some(dims);
    let (time, cycle): (f64, u64) = Pack::unpack(r)?;
    let (dt_last, dt_first): (f64, f64) = Pack::unpack(r)?;
    let initial: Totals = Pack::unpack(r)?;
    let timers: [f64; crate::driver::KERNELS.len()] = Pack::unpack(r)?;
    let sie_floor: Vec<f64> = Pack::unpack(r)?;
    let (limbs, nonfinite): (Vec<i64>, f64) = Pack::unpack(r)?;
    if limbs.len() != crate::exact::BINS + 1 {
        return Err(corrupt(format!("{} limbs in the energy accumulator", limbs.len())));
    }
    let nmat = usize::unpack(r)?;
    if nmat != sim.materials.len() || sie_floor.len() != nmat {
        return Err(corrupt(format!("{nmat} material states for {} materials", sim.materials.len())));
    }
    sim.restore(|solver| {
        for (m, mf) in solver.fields.mats.iter_mut().enumerate() {
            let st = MaterialState::unpack(r)?;
            let name = &format!("material {m}");
            fit(&mut mf.vf, st.vf, name, "volume_fraction")?;
            fit(&mut mf.density, st.density, name, "density")?;
            fit(&mut mf.sie, st.sie, name, "sie")?;
            if st.extra.len() != mf.extra.len() {
                return Err(corrupt(format!(
                    "material {m}: {} strength arrays, expected {}",
                    st.extra.len(),
                    mf.extra.len()
                )));
            }
            for (a, b) in mf.extra.iter_mut().zip(st.extra) {
                fit(a, b, name, "strength state")?;
            }
        }
        let v0: [Vec<f64>; 3] = Pack::unpack(r)?;
        let v1: [Vec<f64>; 3] = Pack::unpack(r)?;
        for (d, (a, b)) in v0.into_iter().zip(v1).enumerate() {
            fit(&mut solver.fields.velocity0[d], a, "nodes", "velocity")?;
            fit(&mut solver.fields.velocity1[d], b, "nodes", "velocity")?;
        }
        let projectile: Option<Coupled> = Pack::unpack(r)?;
        if projectile.is_some() != solver.projectile.is_some() {
            return Err(corrupt("projectile state does not match the declaration".into()));
        }
        if let Some(pc) = &projectile {
            if pc.fraction.len() != solver.grid.cell_len() {
                return Err(corrupt("projectile occupancy has the wrong length".into()));
            }
        }
        solver.projectile = projectile;
        let rebar: Option<RebarState> = Pack::unpack(r)?;
        match (rebar, carried) {
            (Some(st), Some((fixed, void))) => {
                let n = st.particles.len();
                let p = &st.particles;
                let lengths =
                    [p.id.len(), p.bar.len(), p.material.len(), p.density.len(), p.sie.len(), p.plastic_strain.len()];
                let axes = p.position.iter().chain(&p.origin).chain(&p.size).chain(&p.velocity).chain(&st.before);
                if lengths.iter().any(|&l| l != n)
                    || axes.chain(&p.stress).any(|a| a.len() != n)
                    || p.material.iter().any(|&m| m >= fixed.len() || !fixed[m])
                    || n > st.total
                {
                    return Err(corrupt(format!("rebar particles: inconsistent arrays for {n} particles")));
                }
                solver.attach_rebar(st.particles, fixed, void);
                let rb = solver.rebar.as_mut().unwrap();
                rb.before = st.before;
                rb.total = st.total;
                rb.exclusion_work = st.exclusion_work;
                rb.max_displacement = st.max_displacement;
                rb.max_plastic_strain = st.max_plastic_strain;
            }
            (None, None) => {}
            _ => return Err(corrupt("rebar state does not match the declaration".into())),
        }
        solver.time = time;
        solver.cycle = cycle;
        solver.dt_last = dt_last;
        solver.dt_first = dt_first;
        solver.initial = initial;
        solver.timers = timers;
        solver.sie_floor = sie_floor.clone();
        solver.energy_unbalanced = crate::exact::ExactSum::from_limbs(&limbs, nonfinite);
        Ok(())
    })?;
    sim.history = Pack::unpack(r)?;
    sim.outputs = Pack::unpack(r)?;
    sim.wall_seconds = f64::unpack(r)?;
    if r.pos != body.len() {
        return Err(corrupt(format!("{} bytes left over after the state", body.len() - r.pos)));
    }
    Ok(sim)
}

/// Moves a stored array into an allocated one of the same length.
fn fit(dst: &mut Vec<f64>, src: Vec<f64>, who: &str, what: &str) -> Result<()> {
    if dst.len() != src.len() {
        return Err(corrupt(format!("{who} {what}: {} values, the grid needs {}", src.len(), dst.len())));
    }
    *dst = src;
    Ok(())
}

/// The file of this rank for checkpoint `path`: `path` itself on a single rank, else
/// `path` with `.rank<r>of<n>` appended (one file per rank, each holding its box).
pub fn rank_path(path: &Path, comm: &crate::comm::Comm) -> std::path::PathBuf {
    if comm.size() == 1 {
        return path.to_path_buf();
    }
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(format!(".rank{}of{}", comm.rank(), comm.size()));
    path.with_file_name(name)
}

/// Reads and rebuilds a checkpoint file.
pub fn read(path: &Path, threads: usize, memory_limit: usize) -> Result<Simulation> {
    read_on(path, threads, memory_limit, std::sync::Arc::new(crate::comm::Comm::serial()))
}

/// Reads and rebuilds this rank's file of checkpoint `path` (see [`rank_path`]) written by a run
/// on as many ranks as `comm` has; collective.
pub fn read_on(
    path: &Path,
    threads: usize,
    memory_limit: usize,
    comm: std::sync::Arc<crate::comm::Comm>,
) -> Result<Simulation> {
    let c = comm.clone();
    c.agree(read_rank(&rank_path(path, &c), threads, memory_limit, comm))
}

fn read_rank(
    path: &Path,
    threads: usize,
    memory_limit: usize,
    comm: std::sync::Arc<crate::comm::Comm>,
) -> Result<Simulation> {
    use std::io::Read;
    let mut f = std::fs::File::open(path).map_err(|e| CelError::io(path, e))?;
    let len = f.metadata().map_err(|e| CelError::io(path, e))?.len() as usize;
    let mut bytes = Vec::new();
    bytes.try_reserve_exact(len).map_err(|_| {
        CelError::new(Status::ErrMemory, format!("{}: cannot allocate {} MiB to read it", path.display(), len >> 20))
    })?;
    f.read_to_end(&mut bytes).map_err(|e| CelError::io(path, e))?;
    let root = comm.is_root();
    let sim = decode(&bytes, path, threads, memory_limit, comm)?;
    let s = sim.running("cel_sim_restart")?;
    if root {
        log::info!("restarted from {}: cycle {}, t = {:e} s", path.display(), s.cycle, s.time);
    }
    Ok(sim)
}

/// Name of the periodic checkpoint of a cycle (the runner's `--checkpoint-every`).
pub fn file_name(cycle: u64) -> String {
    format!("checkpoint_{cycle:08}.cel3d")
}

/// Periodic checkpoints in `dir` (single-rank names), oldest first, as (cycle, path).
pub fn periodic_files(dir: &Path) -> Vec<(u64, std::path::PathBuf)> {
    periodic_files_with(dir, "")
}

/// Periodic checkpoint files in `dir` whose names end in `.cel3d` + `suffix` (a rank's suffix
/// under MPI), oldest first.
fn periodic_files_with(dir: &Path, suffix: &str) -> Vec<(u64, std::path::PathBuf)> {
    let mut v: Vec<(u64, std::path::PathBuf)> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            let cycle = name.strip_prefix("checkpoint_")?.strip_suffix(suffix)?.strip_suffix(".cel3d")?.parse().ok()?;
            Some((cycle, e.path()))
        })
        .collect();
    v.sort();
    v
}

/// Writes the periodic checkpoint of the current cycle into `dir` and removes all but the
/// newest `keep` periodic checkpoints there. Returns the new file.
pub fn write_periodic(sim: &Simulation, dir: &Path, keep: usize) -> Result<std::path::PathBuf> {
    let cycle = sim.running("checkpoint")?.cycle;
    std::fs::create_dir_all(dir).map_err(|e| CelError::io(dir, e))?;
    let path = dir.join(file_name(cycle));
    write(sim, &path)?;
    let own = rank_path(&path, &sim.comm);
    let suffix = own.to_string_lossy()[path.to_string_lossy().len()..].to_string();
    let files = periodic_files_with(dir, &suffix);
    for (_, old) in files.iter().take(files.len().saturating_sub(keep.max(1))) {
        std::fs::remove_file(old).map_err(|e| CelError::io(old, e))?;
    }
    Ok(path)
}
