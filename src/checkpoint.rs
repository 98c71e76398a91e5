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
pub const FORMAT_VERSION: u32 = 10;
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
    exclusion_paid,
    pressure_relaxation,
    interface_compression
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

tagged!(BoundaryKind, "boundary" { 0 => BoundaryKind::Symmetry, 1 => BoundaryKind::Outflow, 2 => BoundaryKind::NonReflecting });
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
    (s.energy_absorbed.limbs(), s.energy_absorbed.nonfinite()).pack(&mut w);
    s.crossing.iter().map(|x| (x.limbs(), x.nonfinite())).collect::<Vec<_>>().pack(&mut w);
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

/// The description a checkpoint's solver is rebuilt from.
struct Description {
    axes: Vec<Axis>,
    bc: [[BoundaryKind; 2]; 3],
    materials: Vec<Material>,
    controls: Controls,
    fill_samples: usize,
    history_every: u64,
    projectile: Option<ProjectileSpec>,
    rebar: Option<crate::sim::RebarSpec>,
}

/// One rank's file, parsed: the description, the rank layout that wrote it and its state.
struct Snapshot {
    description: Description,
    /// (rank count, rank) of the writer.
    ranks: usize,
    rank: usize,
    /// Boxes per axis of the writer's decomposition.
    dims: [usize; 3],
    time: f64,
    cycle: u64,
    dt_last: f64,
    dt_first: f64,
    initial: Totals,
    timers: [f64; crate::driver::KERNELS.len()],
    sie_floor: Vec<f64>,
    energy_unbalanced: crate::exact::ExactSum,
    energy_absorbed: crate::exact::ExactSum,
    crossing: crate::kernels::crossing::Crossing,
    mats: Vec<MaterialState>,
    velocity0: [Vec<f64>; 3],
    velocity1: [Vec<f64>; 3],
    projectile: Option<Coupled>,
    rebar: Option<RebarState>,
    history: Vec<HistoryRow>,
    outputs: Vec<OutputRecord>,
    wall_seconds: f64,
}

/// Parses checkpoint bytes (framing checked) into a snapshot.
fn parse(bytes: &[u8], path: &Path) -> Result<Snapshot> {
    let body = payload(bytes, path)?;
    let r = &mut Reader { buf: body, pos: 0 };
    let _written_by = String::unpack(r)?;
    let description = Description {
        axes: Pack::unpack(r)?,
        bc: Pack::unpack(r)?,
        materials: Pack::unpack(r)?,
        controls: Pack::unpack(r)?,
        fill_samples: Pack::unpack(r)?,
        history_every: Pack::unpack(r)?,
        projectile: Pack::unpack(r)?,
        rebar: Pack::unpack(r)?,
    };
    let ((ranks, rank), dims): ((usize, usize), [usize; 3]) = Pack::unpack(r)?;
    if ranks == 0 || rank >= ranks || dims.iter().product::<usize>() != ranks {
        return Err(corrupt(format!("rank {rank} of {ranks} on {dims:?} boxes")));
    }
    let (time, cycle): (f64, u64) = Pack::unpack(r)?;
    let (dt_last, dt_first): (f64, f64) = Pack::unpack(r)?;
    let initial: Totals = Pack::unpack(r)?;
    let timers = Pack::unpack(r)?;
    let sie_floor: Vec<f64> = Pack::unpack(r)?;
    let (limbs, nonfinite): (Vec<i64>, f64) = Pack::unpack(r)?;
    let (limbs_absorbed, nonfinite_absorbed): (Vec<i64>, f64) = Pack::unpack(r)?;
    let crossing_limbs: Vec<(Vec<i64>, f64)> = Pack::unpack(r)?;
    if crossing_limbs.len() != 5 || crossing_limbs.iter().any(|(l, _)| l.len() != crate::exact::BINS + 1) {
        return Err(corrupt("malformed open-face accumulators".into()));
    }
    if limbs.len() != crate::exact::BINS + 1 {
        return Err(corrupt(format!("{} limbs in the energy accumulator", limbs.len())));
    }
    let nmat = usize::unpack(r)?;
    let nmat_declared = description.materials.len();
    if nmat != nmat_declared || sie_floor.len() != nmat {
        return Err(corrupt(format!("{nmat} material states for {nmat_declared} materials")));
    }
    let mats = (0..nmat).map(|_| MaterialState::unpack(r)).collect::<Result<Vec<_>>>()?;
    let snapshot = Snapshot {
        description,
        ranks,
        rank,
        dims,
        time,
        cycle,
        dt_last,
        dt_first,
        initial,
        timers,
        sie_floor,
        energy_unbalanced: crate::exact::ExactSum::from_limbs(&limbs, nonfinite),
        energy_absorbed: crate::exact::ExactSum::from_limbs(&limbs_absorbed, nonfinite_absorbed),
        crossing: std::array::from_fn(|q| {
            crate::exact::ExactSum::from_limbs(&crossing_limbs[q].0, crossing_limbs[q].1)
        }),
        mats,
        velocity0: Pack::unpack(r)?,
        velocity1: Pack::unpack(r)?,
        projectile: Pack::unpack(r)?,
        rebar: Pack::unpack(r)?,
        history: Pack::unpack(r)?,
        outputs: Pack::unpack(r)?,
        wall_seconds: f64::unpack(r)?,
    };
    if r.pos != body.len() {
        return Err(corrupt(format!("{} bytes left over after the state", body.len() - r.pos)));
    }
    Ok(snapshot)
}

/// A described (not yet running) simulation from a checkpoint's description, on `comm`.
fn describe(
    d: &Description,
    threads: usize,
    memory_limit: usize,
    comm: std::sync::Arc<crate::comm::Comm>,
) -> Result<(Simulation, Option<crate::sim::CarriedMaterials>)> {
    let mut sim = Simulation::new();
    sim.threads = threads;
    sim.memory_limit = memory_limit;
    sim.comm = comm;
    if d.axes.len() != 3 {
        return Err(corrupt(format!("{} axes", d.axes.len())));
    }
    for (k, a) in d.axes.iter().enumerate() {
        if a.nodes.len() < 2 || a.nodes.windows(2).any(|w| !(w[1] > w[0])) {
            return Err(corrupt(format!("axis {k} nodes are not strictly increasing")));
        }
        sim.axes[k] = Some(a.clone());
    }
    sim.bc = d.bc;
    sim.materials = d.materials.clone();
    sim.controls = d.controls.clone();
    (sim.fill_samples, sim.history_every) = (d.fill_samples, d.history_every);
    sim.projectile = d.projectile.clone();
    sim.rebar = d.rebar.clone();
    let carried = match &sim.rebar {
        Some(spec) => {
            if spec.bars.iter().any(|b| b.material >= sim.materials.len()) {
                return Err(corrupt("a bar of an undeclared material".into()));
            }
            Some(sim.rebar_materials(spec)?)
        }
        None => None,
    };
    Ok((sim, carried))
}

/// The clock, controller and bookkeeping of a snapshot into `solver`.
fn load_clock(solver: &mut crate::driver::Solver, s: &Snapshot) {
    solver.time = s.time;
    solver.cycle = s.cycle;
    solver.dt_last = s.dt_last;
    solver.dt_first = s.dt_first;
    solver.initial = s.initial;
    solver.timers = s.timers;
    solver.sie_floor = s.sie_floor.clone();
}

/// Checks a rebar state's arrays against its particle count and the carried materials.
fn check_rebar(st: &RebarState, fixed: &[bool]) -> Result<()> {
    let n = st.particles.len();
    let p = &st.particles;
    let lengths = [p.id.len(), p.bar.len(), p.material.len(), p.density.len(), p.sie.len(), p.plastic_strain.len()];
    let axes = p.position.iter().chain(&p.origin).chain(&p.size).chain(&p.velocity).chain(&st.before);
    if lengths.iter().any(|&l| l != n)
        || axes.chain(&p.stress).any(|a| a.len() != n)
        || p.material.iter().any(|&m| m >= fixed.len() || !fixed[m])
        || n > st.total
    {
        return Err(corrupt(format!("rebar particles: inconsistent arrays for {n} particles")));
    }
    Ok(())
}

/// Attaches a rebar state's particles to `solver` with its accumulated results.
fn load_rebar(solver: &mut crate::driver::Solver, st: RebarState, fixed: Vec<bool>, void: usize) {
    solver.attach_rebar(st.particles, fixed, void);
    let rb = solver.rebar.as_mut().unwrap();
    rb.before = st.before;
    rb.total = st.total;
    rb.exclusion_work = st.exclusion_work;
    rb.max_displacement = st.max_displacement;
    rb.max_plastic_strain = st.max_plastic_strain;
}

/// Rebuilds a running simulation from checkpoint bytes written by the rank of `comm` that reads
/// them, on as many ranks; `threads` as for a new handle (results do not depend on it).
pub fn decode(
    bytes: &[u8],
    path: &Path,
    threads: usize,
    memory_limit: usize,
    comm: std::sync::Arc<crate::comm::Comm>,
) -> Result<Simulation> {
    let mut clock = parse(bytes, path)?;
    let (ranks, rank) = (clock.ranks, clock.rank);
    if ranks != comm.size() || rank != comm.rank() {
        return Err(CelError::new(
            Status::ErrMpi,
            format!(
                "{}: written by rank {rank} of {ranks}, read by rank {} of {} (`read_on` redistributes a \
                 checkpoint written on another rank count)",
                path.display(),
                comm.rank(),
                comm.size()
            ),
        ));
    }
    let (mut sim, carried) = describe(&clock.description, threads, memory_limit, comm)?;
    sim.decomposition = Some(clock.dims);
    let mats = std::mem::take(&mut clock.mats);
    let (velocity0, velocity1) = (std::mem::take(&mut clock.velocity0), std::mem::take(&mut clock.velocity1));
    let (projectile, rebar) = (clock.projectile.take(), clock.rebar.take());
    sim.restore(|solver| {
        for (m, (mf, st)) in solver.fields.mats.iter_mut().zip(mats).enumerate() {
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
        for (d, (a, b)) in velocity0.into_iter().zip(velocity1).enumerate() {
            fit(&mut solver.fields.velocity0[d], a, "nodes", "velocity")?;
            fit(&mut solver.fields.velocity1[d], b, "nodes", "velocity")?;
        }
        if projectile.is_some() != solver.projectile.is_some() {
            return Err(corrupt("projectile state does not match the declaration".into()));
        }
        if let Some(pc) = &projectile
            && pc.fraction.len() != solver.grid.cell_len()
        {
            return Err(corrupt("projectile occupancy has the wrong length".into()));
        }
        solver.projectile = projectile;
        match (rebar, carried) {
            (Some(st), Some((fixed, void))) => {
                check_rebar(&st, &fixed)?;
                load_rebar(solver, st, fixed, void);
            }
            (None, None) => {}
            _ => return Err(corrupt("rebar state does not match the declaration".into())),
        }
        load_clock(solver, &clock);
        solver.energy_unbalanced = clock.energy_unbalanced.clone();
        solver.energy_absorbed = clock.energy_absorbed.clone();
        solver.crossing = clock.crossing.clone();
        Ok(())
    })?;
    (sim.history, sim.outputs, sim.wall_seconds) = (clock.history, clock.outputs, clock.wall_seconds);
    Ok(sim)
}

/// The padded index ranges, per axis, of a box's array that the box owns in the whole domain:
/// its interior plus, at a face of the domain, the ghost layers beyond it (`extra` 1 for node
/// arrays: the high face's nodes belong to the box across it, or at the domain's face to this
/// one). Returned as global padded indices (box offset + padded index).
fn owned_global(
    offset: [usize; 3],
    cells: [usize; 3],
    global: [usize; 3],
    extra: usize,
) -> [std::ops::Range<usize>; 3] {
    use crate::mesh::GHOST;
    std::array::from_fn(|d| {
        let lo = if offset[d] == 0 { 0 } else { offset[d] + GHOST };
        let top = offset[d] + cells[d] == global[d];
        let hi = if top { global[d] + 2 * GHOST + extra } else { offset[d] + GHOST + cells[d] };
        lo..hi
    })
}

/// Copies the part of array `src` (padded box at global `src_offset` with `src_dims` padded
/// points per axis) that the source box owns (`owned`, global padded indices) into `dst` (padded
/// box at `dst_offset`, `dst_dims`), where the two overlap.
fn copy_owned(
    src: &[f64],
    src_offset: [usize; 3],
    src_dims: [usize; 3],
    owned: &[std::ops::Range<usize>; 3],
    dst: &mut [f64],
    dst_offset: [usize; 3],
    dst_dims: [usize; 3],
) {
    let range: [std::ops::Range<usize>; 3] = std::array::from_fn(|d| {
        let lo = owned[d].start.max(dst_offset[d]);
        let hi = owned[d].end.min(dst_offset[d] + dst_dims[d]);
        lo..hi.max(lo)
    });
    if range.iter().any(|r| r.is_empty()) {
        return;
    }
    let (nx, sx) = (range[0].len(), range[0].start);
    for k in range[2].clone() {
        for j in range[1].clone() {
            let at = |o: [usize; 3], n: [usize; 3]| (sx - o[0]) + n[0] * ((j - o[1]) + n[1] * (k - o[2]));
            let (a, b) = (at(src_offset, src_dims), at(dst_offset, dst_dims));
            dst[b..b + nx].copy_from_slice(&src[a..a + nx]);
        }
    }
}

/// Rebuilds a running simulation on the ranks of `comm` from a checkpoint that `writers` ranks
/// wrote (files `path.rank<r>of<writers>`, or `path` itself for one), on the decomposition
/// `requested` (None: automatic). Every rank reads every file in turn (one file in memory at a
/// time) and keeps the cells, nodes and particles of its new box; the projectile's occupancy is
/// recomputed from its geometry. Collective.
fn read_redistributed(
    path: &Path,
    writers: usize,
    threads: usize,
    memory_limit: usize,
    comm: std::sync::Arc<crate::comm::Comm>,
    requested: Option<[usize; 3]>,
) -> Result<Simulation> {
    let file = |r: usize| if writers == 1 { path.to_path_buf() } else { rank_file(path, r, writers) };
    let load = |r: usize| -> Result<Snapshot> {
        let f = file(r);
        let snap = parse(&read_bytes(&f)?, &f)?;
        if snap.ranks != writers || snap.rank != r {
            return Err(corrupt(format!("{}: holds rank {} of {}", f.display(), snap.rank, snap.ranks)));
        }
        Ok(snap)
    };
    let first = load(0)?;
    let (mut sim, carried) = describe(&first.description, threads, memory_limit, comm)?;
    sim.decomposition = requested;
    let old_dims = first.dims;
    let mut first = Some(first);
    let mut history = (Vec::new(), Vec::new(), 0.0);
    sim.restore(|solver| {
        let global = solver.global_grid.cells;
        let old = crate::comm::Decomposition::new(writers, global, Some(old_dims))?;
        let g = &solver.grid;
        let (cell_dims, node_dims) = (g.cdim(), g.ndim());
        let new_offset = g.offset;
        let mut energy = crate::exact::ExactSum::new();
        let mut absorbed = crate::exact::ExactSum::new();
        let mut crossing = crate::kernels::crossing::none();
        let mut particles: Vec<f64> = Vec::new();
        let new_faces = solver.owned_faces();
        let new_region = solver.box_regions().get(solver.edges.comm.rank()).copied();
        let mut rebar_total: Option<RebarState> = None;
        let mut projectile = None;
        for r in 0..writers {
            let snap = match first.take() {
                Some(s) => s,
                None => load(r)?,
            };
            if snap.dims != old_dims {
                return Err(corrupt(format!("rank {r}'s file has boxes {:?}, rank 0's {old_dims:?}", snap.dims)));
            }
            let (off, n) = old.box_of(r);
            let src_cells =
                [n[0] + 2 * crate::mesh::GHOST, n[1] + 2 * crate::mesh::GHOST, n[2] + 2 * crate::mesh::GHOST];
            let src_nodes = [src_cells[0] + 1, src_cells[1] + 1, src_cells[2] + 1];
            let cell_owned = owned_global(off, n, global, 0);
            let node_owned = owned_global(off, n, global, 1);
            let cells_len = src_cells.iter().product::<usize>();
            let nodes_len = src_nodes.iter().product::<usize>();
            let solver_mats = &mut solver.fields.mats;
            for (m, (mf, st)) in solver_mats.iter_mut().zip(&snap.mats).enumerate() {
                let arrays = [(&mut mf.vf, &st.vf), (&mut mf.density, &st.density), (&mut mf.sie, &st.sie)];
                if st.extra.len() != mf.extra.len() {
                    return Err(corrupt(format!(
                        "material {m}: {} strength arrays in rank {r}'s file",
                        st.extra.len()
                    )));
                }
                let extra = mf.extra.iter_mut().zip(&st.extra);
                for (dst, src) in arrays.into_iter().chain(extra) {
                    if src.is_empty() && dst.is_empty() {
                        continue; // not stored for this material
                    }
                    if src.len() != cells_len {
                        return Err(corrupt(format!(
                            "material {m}: {} cells in rank {r}'s file, its box has {cells_len}",
                            src.len()
                        )));
                    }
                    copy_owned(src, off, src_cells, &cell_owned, dst, new_offset, cell_dims);
                }
            }
            let v = &mut solver.fields;
            for d in 0..3 {
                for (dst, src) in [(&mut v.velocity0[d], &snap.velocity0[d]), (&mut v.velocity1[d], &snap.velocity1[d])]
                {
                    if src.len() != nodes_len {
                        return Err(corrupt(format!(
                            "{} nodes in rank {r}'s file, its box has {nodes_len}",
                            src.len()
                        )));
                    }
                    copy_owned(src, off, src_nodes, &node_owned, dst, new_offset, node_dims);
                }
            }
            energy.merge(&snap.energy_unbalanced);
            absorbed.merge(&snap.energy_absorbed);
            crate::kernels::crossing::merge(&mut crossing, &snap.crossing);
            if let Some(st) = &snap.rebar {
                let fixed = &carried.as_ref().ok_or_else(|| corrupt("rebar state without bars".into()))?.0;
                check_rebar(st, fixed)?;
                // the particles rank r updated (owned by their start-of-step centre), each once,
                // of those the new box updates or reaches (what the migration would leave it)
                use crate::kernels::particles::{owns, pack_particle, touches};
                let gg = &solver.global_grid;
                let faces: [[f64; 2]; 3] = std::array::from_fn(|d| {
                    let at = |c: usize| gg.nodes[d][crate::mesh::GHOST + c];
                    [at(off[d]), at(off[d] + n[d])]
                });
                let lim = crate::kernels::particles::limits(gg);
                let p = &st.particles;
                for k in 0..p.len() {
                    let before = [st.before[0][k], st.before[1][k], st.before[2][k]];
                    let size = [p.size[0][k], p.size[1][k], p.size[2][k]];
                    let wanted = new_region.is_none_or(|reg| {
                        owns(before, &new_faces, &lim)
                            || touches(before, size, &reg)
                            || touches(p.centre(k), size, &reg)
                    });
                    if owns(before, &faces, &lim) && wanted {
                        pack_particle(p, &st.before, k, &mut particles);
                    }
                }
            }
            if r == 0 {
                load_clock(solver, &snap);
                projectile = snap.projectile.clone();
                rebar_total = snap.rebar.as_ref().map(|st| RebarState {
                    particles: Default::default(),
                    before: Default::default(),
                    total: st.total,
                    exclusion_work: st.exclusion_work,
                    max_displacement: st.max_displacement,
                    max_plastic_strain: st.max_plastic_strain,
                });
                history = (snap.history.clone(), snap.outputs.clone(), snap.wall_seconds);
            } else if snap.cycle != solver.cycle || snap.time != solver.time {
                return Err(corrupt(format!(
                    "rank {r}'s file is of cycle {}, rank 0's of {}",
                    snap.cycle, solver.cycle
                )));
            }
        }
        // the exact accumulator's sum over the ranks: on this rank 0, nothing on the others
        solver.energy_unbalanced = if solver.edges.comm.is_root() { energy } else { crate::exact::ExactSum::new() };
        solver.energy_absorbed = if solver.edges.comm.is_root() { absorbed } else { crate::exact::ExactSum::new() };
        solver.crossing = if solver.edges.comm.is_root() { crossing } else { crate::kernels::crossing::none() };
        if projectile.is_some() != solver.projectile.is_some() {
            return Err(corrupt("projectile state does not match the declaration".into()));
        }
        if let Some(mut pc) = projectile {
            // the occupancy of the new box, from the body's geometry as each step computes it
            let g = &solver.grid;
            pc.block = crate::kernels::couple::block(g, &pc.body);
            pc.fraction = vec![0.0; g.cell_len()];
            let wide = crate::kernels::couple::occupancy_block(g, &pc.block);
            crate::kernels::couple::occupancy(g, &pc.body, pc.samples, &wide, &wide, &mut pc.fraction);
            if !pc.cell_work.is_empty() {
                pc.cell_work = vec![0.0; g.cell_len()];
                pc.pay_rate = std::array::from_fn(|_| vec![0.0; g.cell_len()]);
            }
            solver.projectile = Some(pc);
        }
        match (rebar_total, carried) {
            (Some(mut st), Some((fixed, void))) => {
                // then the migration hands each box the particles of the others that reach it,
                // and the census checks that every particle came back exactly once
                (st.particles, st.before) = crate::kernels::particles::unpack_sorted(&particles);
                load_rebar(solver, st, fixed, void);
                solver.migrate_particles();
                solver.census()?;
            }
            (None, None) => {}
            _ => return Err(corrupt("rebar state does not match the declaration".into())),
        }
        Ok(())
    })?;
    (sim.history, sim.outputs, sim.wall_seconds) = history;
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
    rank_file(path, comm.rank(), comm.size())
}

/// `path` with `.rank<rank>of<ranks>` appended.
fn rank_file(path: &Path, rank: usize, ranks: usize) -> std::path::PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(format!(".rank{rank}of{ranks}"));
    path.with_file_name(name)
}

/// Reads and rebuilds a checkpoint file.
pub fn read(path: &Path, threads: usize, memory_limit: usize) -> Result<Simulation> {
    read_on(path, threads, memory_limit, std::sync::Arc::new(crate::comm::Comm::serial()))
}

/// Reads and rebuilds checkpoint `path` on the ranks of `comm` (collective): on the rank count
/// that wrote it, each rank reads its own file (see [`rank_path`]) and keeps its box; on another
/// rank count, see [`read_on_boxes`].
pub fn read_on(
    path: &Path,
    threads: usize,
    memory_limit: usize,
    comm: std::sync::Arc<crate::comm::Comm>,
) -> Result<Simulation> {
    read_on_boxes(path, threads, memory_limit, comm, None)
}

/// As [`read_on`], on the decomposition `requested` (None: the writer's on its rank count, else
/// automatic). A checkpoint written on another rank count or decomposition is redistributed:
/// every rank reads every file of it in turn and keeps its new box's cells, nodes and
/// particles, so the run continues bit for bit as the uninterrupted run on the new layout
/// would (results do not depend on the layout). Costs each rank one pass over all the files.
pub fn read_on_boxes(
    path: &Path,
    threads: usize,
    memory_limit: usize,
    comm: std::sync::Arc<crate::comm::Comm>,
    requested: Option<[usize; 3]>,
) -> Result<Simulation> {
    let c = comm.clone();
    let writers = c.agree(writers_of(path, c.size()))?;
    if writers == c.size() {
        let sim = c.agree(read_rank(&rank_path(path, &c), threads, memory_limit, comm.clone()))?;
        if requested.is_none() || requested == sim.decomposition {
            return Ok(sim);
        }
    }
    let root = c.is_root();
    let sim = c.agree(read_redistributed(path, writers, threads, memory_limit, comm, requested))?;
    let s = sim.running("cel_sim_restart")?;
    if root {
        log::info!(
            "restarted from {} written on {writers} rank(s), redistributed to {}: cycle {}, t = {:e} s",
            path.display(),
            c.size(),
            s.cycle,
            s.time
        );
    }
    Ok(sim)
}

/// How many ranks wrote checkpoint `path`: `ranks` if this rank count's files exist, 1 if
/// `path` itself does, else the n of the `path.rank0of<n>` file beside it (an error if there is
/// none or more than one).
fn writers_of(path: &Path, ranks: usize) -> Result<usize> {
    let own = if ranks == 1 { path.to_path_buf() } else { rank_file(path, 0, ranks) };
    if own.is_file() {
        return Ok(ranks);
    }
    if path.is_file() {
        return Ok(1);
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let prefix = format!("{name}.rank0of");
    let mut counts: Vec<usize> = std::fs::read_dir(&dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.strip_prefix(&prefix)?.parse().ok())
        .filter(|&n: &usize| n > 0)
        .collect();
    counts.sort_unstable();
    match counts[..] {
        [n] => Ok(n),
        [] => Err(CelError::new(
            Status::ErrIo,
            format!(
                "{}: no such checkpoint (neither the file nor its per-rank files {name}.rank<r>of<n>)",
                path.display()
            ),
        )),
        _ => Err(CelError::new(
            Status::ErrIo,
            format!(
                "{}: per-rank files of several rank counts {counts:?} lie beside it; remove the stale ones",
                path.display()
            ),
        )),
    }
}

/// The bytes of a file, with a clear error when memory for them is short.
fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    use std::io::Read;
    let mut f = std::fs::File::open(path).map_err(|e| CelError::io(path, e))?;
    let len = f.metadata().map_err(|e| CelError::io(path, e))?.len() as usize;
    let mut bytes = Vec::new();
    bytes.try_reserve_exact(len).map_err(|_| {
        CelError::new(Status::ErrMemory, format!("{}: cannot allocate {} MiB to read it", path.display(), len >> 20))
    })?;
    f.read_to_end(&mut bytes).map_err(|e| CelError::io(path, e))?;
    Ok(bytes)
}

fn read_rank(
    path: &Path,
    threads: usize,
    memory_limit: usize,
    comm: std::sync::Arc<crate::comm::Comm>,
) -> Result<Simulation> {
    let bytes = read_bytes(path)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The writer count comes from the files beside the path: this rank count's own, the
    /// single-rank file, or the one `.rank0of<n>` family; several families are an error.
    #[test]
    fn writers_are_found_from_the_files() {
        let dir = std::env::temp_dir().join(format!("cel3d_writers_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("ck.cel3d");
        let touch = |name: &str| std::fs::write(dir.join(name), b"").unwrap();
        let err = writers_of(&path, 2).unwrap_err();
        assert!(err.message.contains("no such checkpoint"), "{}", err.message);
        touch("ck.cel3d.rank0of4");
        touch("ck.cel3d.rank1of4");
        assert_eq!(writers_of(&path, 1).unwrap(), 4);
        assert_eq!(writers_of(&path, 3).unwrap(), 4);
        assert_eq!(writers_of(&path, 4).unwrap(), 4);
        touch("ck.cel3d.rank0of2");
        assert_eq!(writers_of(&path, 2).unwrap(), 2, "this rank count's files come first");
        let err = writers_of(&path, 3).unwrap_err();
        assert!(err.message.contains("several rank counts [2, 4]"), "{}", err.message);
        touch("ck.cel3d");
        assert_eq!(writers_of(&path, 3).unwrap(), 1);
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A box's owned range: interior, plus the ghost layers at the domain's faces; node arrays
    /// also own the high face's nodes there.
    #[test]
    fn owned_ranges_tile_the_padded_domain() {
        use crate::mesh::GHOST;
        let global = [13, 8, 6];
        for extra in [0, 1] {
            for split in [2usize, 3] {
                let d = crate::comm::Decomposition::new(split, global, Some([split, 1, 1])).unwrap();
                let mut covered = vec![0u32; global[0] + 2 * GHOST + extra];
                for r in 0..split {
                    let (off, n) = d.box_of(r);
                    let owned = owned_global(off, n, global, extra);
                    for i in owned[0].clone() {
                        covered[i] += 1;
                    }
                    assert_eq!(owned[1], 0..global[1] + 2 * GHOST + extra);
                }
                assert!(covered.iter().all(|&c| c == 1), "extra {extra}, {split} boxes: {covered:?}");
            }
        }
    }
}
