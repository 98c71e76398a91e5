//! Domain decomposition and the communicator: which box of the grid each MPI rank owns, the
//! halo exchange between neighbouring boxes, and the reductions (minimum step, exact sums,
//! first error) that make a decomposed run give the bits of a single-rank run.
//!
//! Without the `mpi` feature, or without a communicator, [`Comm::serial`] is a single rank and
//! every operation is the identity, so the serial solver pays nothing for this layer.
//!
//! Threading: MPI is called only from the thread that runs the driver (never from inside a
//! parallel kernel loop), but that thread may be a worker of the handle's pool, so the host must
//! initialise MPI with at least `MPI_THREAD_SERIALIZED` (the runner does).

#[cfg(feature = "mpi")]
use crate::error::Status;
use crate::error::{CelError, Result};
#[cfg(feature = "mpi")]
use crate::exact::BINS;
use crate::exact::ExactSum;
use crate::kernels::halo::Loc;
use crate::mesh::{GHOST, Grid};

/// A 3D block decomposition: `dims[d]` boxes along axis d, ranks numbered x fastest.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Decomposition {
    /// Boxes per axis.
    pub dims: [usize; 3],
    /// Cells of the whole domain per axis.
    pub global: [usize; 3],
}

/// Fewest cells a box may have along an axis: the exchange sends `GHOST` layers, which must be
/// the sender's own cells.
pub const MIN_BOX_CELLS: usize = 2 * GHOST;

impl Decomposition {
    /// The factorisation of `ranks` into boxes with the smallest internal face area (so the
    /// least halo traffic), each box at least [`MIN_BOX_CELLS`] wide; `requested` overrides it
    /// (its product must be `ranks`).
    pub fn new(ranks: usize, global: [usize; 3], requested: Option<[usize; 3]>) -> Result<Decomposition> {
        let fits = |p: [usize; 3]| (0..3).all(|d| global[d] / p[d] >= MIN_BOX_CELLS || p[d] == 1);
        if let Some(p) = requested {
            if p.iter().product::<usize>() != ranks || p.contains(&0) {
                return Err(CelError::arg(
                    "decomposition",
                    format!(
                        "{}x{}x{} boxes for {ranks} ranks: the product must equal the rank count",
                        p[0], p[1], p[2]
                    ),
                ));
            }
            if !fits(p) {
                return Err(CelError::arg(
                    "decomposition",
                    format!(
                        "{}x{}x{} boxes on {}x{}x{} cells: every box needs at least {MIN_BOX_CELLS} cells per axis",
                        p[0], p[1], p[2], global[0], global[1], global[2]
                    ),
                ));
            }
            return Ok(Decomposition { dims: p, global });
        }
        let mut best: Option<([usize; 3], u128)> = None;
        for pz in (1..=ranks).rev().filter(|p| ranks.is_multiple_of(*p)) {
            for py in (1..=ranks / pz).rev().filter(|p| (ranks / pz).is_multiple_of(*p)) {
                let p = [ranks / pz / py, py, pz];
                if !fits(p) {
                    continue;
                }
                let area: u128 =
                    (0..3).map(|d| (p[d] as u128 - 1) * (global[(d + 1) % 3] * global[(d + 2) % 3]) as u128).sum();
                if best.is_none_or(|(_, a)| area < a) {
                    best = Some((p, area));
                }
            }
        }
        best.map(|(dims, _)| Decomposition { dims, global }).ok_or_else(|| {
            CelError::arg(
                "decomposition",
                format!(
                    "{ranks} ranks cannot share {}x{}x{} cells with at least {MIN_BOX_CELLS} cells per box and axis",
                    global[0], global[1], global[2]
                ),
            )
        })
    }

    /// Number of boxes.
    pub fn ranks(&self) -> usize {
        self.dims.iter().product()
    }

    /// Box coordinates of `rank`.
    pub fn coords(&self, rank: usize) -> [usize; 3] {
        let p = self.dims;
        [rank % p[0], (rank / p[0]) % p[1], rank / (p[0] * p[1])]
    }

    /// Rank of box `c`.
    pub fn rank_of(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Global cell offset and cell counts of `rank`'s box (the first `global % dims` boxes of an
    /// axis get one cell more).
    pub fn box_of(&self, rank: usize) -> ([usize; 3], [usize; 3]) {
        let c = self.coords(rank);
        let mut off = [0; 3];
        let mut n = [0; 3];
        for d in 0..3 {
            let (base, extra) = (self.global[d] / self.dims[d], self.global[d] % self.dims[d]);
            n[d] = base + usize::from(c[d] < extra);
            off[d] = c[d] * base + c[d].min(extra);
        }
        (off, n)
    }

    /// The rank across side `side` (0 low, 1 high) of axis `d` of `rank`'s box, if any.
    pub fn neighbour(&self, rank: usize, d: usize, side: usize) -> Option<usize> {
        let mut c = self.coords(rank);
        if side == 0 {
            c[d] = c[d].checked_sub(1)?;
        } else {
            c[d] += 1;
            if c[d] == self.dims[d] {
                return None;
            }
        }
        Some(self.rank_of(c))
    }
}

/// The handle's communicator: a duplicate of the host's (freed at drop, unless MPI is already
/// finalised), or a single serial rank.
pub struct Comm {
    #[cfg(feature = "mpi")]
    mpi: Option<std::mem::ManuallyDrop<mpi::topology::SimpleCommunicator>>,
    rank: usize,
    size: usize,
    /// Bytes this rank has sent in halo exchanges.
    halo_bytes: std::sync::atomic::AtomicU64,
}

// SAFETY: MPI is called from one thread at a time only (the driver's; see the module docs),
// and the library requires MPI_THREAD_SERIALIZED when a communicator is attached.
unsafe impl Send for Comm {}
unsafe impl Sync for Comm {}

impl std::fmt::Debug for Comm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Comm(rank {} of {})", self.rank, self.size)
    }
}

impl Drop for Comm {
    fn drop(&mut self) {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi.take()
            && !mpi::environment::is_finalized()
        {
            drop(std::mem::ManuallyDrop::into_inner(c));
        }
    }
}

/// Completes the requests, yielding the core between polls instead of spinning inside
/// MPI_Wait: with more ranks than cores (a 2-core test machine running 4 ranks) a spinning rank
/// holds the core its partner needs, and each exchange then costs a scheduler time slice.
#[cfg(feature = "mpi")]
fn wait_all<'a, D: ?Sized, S: mpi::request::Scope<'a>>(mut reqs: Vec<mpi::request::Request<'a, D, S>>) {
    while !reqs.is_empty() {
        let mut pending = Vec::with_capacity(reqs.len());
        for r in reqs {
            if let Err(r) = r.test() {
                pending.push(r);
            }
        }
        reqs = pending;
        if !reqs.is_empty() {
            std::thread::yield_now();
        }
    }
}

/// `MPI_Allreduce` through its non-blocking form, completed by [`wait_all`].
#[cfg(feature = "mpi")]
fn all_reduce<T: mpi::datatype::Equivalence>(
    c: &mpi::topology::SimpleCommunicator,
    send: &[T],
    recv: &mut [T],
    op: mpi::collective::SystemOperation,
) {
    use mpi::collective::CommunicatorCollectives;
    mpi::request::scope(|scope| {
        let r = c.immediate_all_reduce_into(scope, send, recv, op);
        wait_all(vec![r]);
    });
}

/// Tag of a halo message along axis `ax` travelling towards the high (`up`) or low side.
#[cfg(feature = "mpi")]
fn halo_tag(ax: usize, up: bool) -> i32 {
    100 + 2 * ax as i32 + i32::from(!up)
}

#[cfg_attr(not(feature = "mpi"), allow(dead_code))]
/// Planes along an axis of `n` cells that a box sends across, or receives into, side `side`.
fn planes(loc: Loc, n: usize, side: usize, send: bool) -> std::ops::Range<usize> {
    let g = GHOST;
    match (side, send) {
        (0, true) => match loc {
            Loc::Cell => g..2 * g,
            Loc::Node => g + 1..2 * g + 1,
        },
        (0, false) => 0..g,
        (_, true) => n..n + g,
        (_, false) => match loc {
            Loc::Cell => g + n..2 * g + n,
            Loc::Node => g + n + 1..2 * g + n + 1,
        },
    }
}

#[cfg_attr(not(feature = "mpi"), allow(dead_code))]
/// Copies planes `range` of axis `ax` (all of the other two axes, ghosts included) out of `a`.
fn pack(a: &[f64], dims: [usize; 3], stride: [usize; 3], ax: usize, range: std::ops::Range<usize>, out: &mut Vec<f64>) {
    let (o1, o2) = ((ax + 1) % 3, (ax + 2) % 3);
    out.clear();
    for p in range {
        for b in 0..dims[o2] {
            for c in 0..dims[o1] {
                out.push(a[p * stride[ax] + b * stride[o2] + c * stride[o1]]);
            }
        }
    }
}

#[cfg_attr(not(feature = "mpi"), allow(dead_code))]
/// The inverse of [`pack`].
fn unpack(a: &mut [f64], dims: [usize; 3], stride: [usize; 3], ax: usize, range: std::ops::Range<usize>, v: &[f64]) {
    let (o1, o2) = ((ax + 1) % 3, (ax + 2) % 3);
    let mut i = 0;
    for p in range {
        for b in 0..dims[o2] {
            for c in 0..dims[o1] {
                a[p * stride[ax] + b * stride[o2] + c * stride[o1]] = v[i];
                i += 1;
            }
        }
    }
}

impl Comm {
    /// One rank, no MPI.
    pub fn serial() -> Comm {
        Comm {
            #[cfg(feature = "mpi")]
            mpi: None,
            rank: 0,
            size: 1,
            halo_bytes: Default::default(),
        }
    }

    /// Duplicates the host's communicator `raw` (the host keeps and frees its own).
    ///
    /// # Safety
    /// `raw` must be a valid intra-communicator of an initialised MPI.
    #[cfg(feature = "mpi")]
    pub unsafe fn duplicate(raw: mpi::ffi::MPI_Comm) -> Result<Comm> {
        use mpi::raw::FromRaw;
        use mpi::topology::Communicator;
        if !mpi::environment::is_initialized() || mpi::environment::is_finalized() {
            return Err(CelError::state("MPI is not initialised (call MPI_Init before cel_sim_create_mpi)"));
        }
        let mut level = 0;
        // SAFETY: plain query of an initialised MPI.
        unsafe { mpi::ffi::MPI_Query_thread(&mut level) };
        // SAFETY: reading MPI's constant.
        if level < unsafe { mpi::ffi::RSMPI_THREAD_SERIALIZED } {
            log::warn!(
                "MPI was initialised below MPI_THREAD_SERIALIZED: cel3d calls MPI from its pool's driver thread; \
                 initialise with MPI_Init_thread(..., MPI_THREAD_SERIALIZED, ...)"
            );
        }
        // SAFETY: reading MPI's null-handle constant.
        let mut dup = unsafe { mpi::ffi::RSMPI_COMM_NULL };
        // SAFETY: `raw` is valid per the contract; `dup` receives a new handle.
        if unsafe { mpi::ffi::MPI_Comm_dup(raw, &mut dup) } != 0 {
            return Err(CelError::new(Status::ErrMpi, "MPI_Comm_dup failed on the host's communicator"));
        }
        // SAFETY: `dup` is our own new communicator; from_raw takes ownership of it only.
        let c = unsafe { mpi::topology::SimpleCommunicator::from_raw(dup) };
        let (rank, size) = (c.rank() as usize, c.size() as usize);
        Ok(Comm { mpi: Some(std::mem::ManuallyDrop::new(c)), rank, size, halo_bytes: Default::default() })
    }

    /// This rank.
    pub fn rank(&self) -> usize {
        self.rank
    }
    /// Number of ranks.
    pub fn size(&self) -> usize {
        self.size
    }
    /// Bytes this rank has sent in halo exchanges so far.
    pub fn halo_bytes(&self) -> u64 {
        self.halo_bytes.load(std::sync::atomic::Ordering::Relaxed)
    }
    /// True on rank 0 (which writes files and logs).
    pub fn is_root(&self) -> bool {
        self.rank == 0
    }

    #[cfg(feature = "mpi")]
    fn mpi(&self) -> Option<&mpi::topology::SimpleCommunicator> {
        self.mpi.as_deref().filter(|_| self.size > 1)
    }

    /// Global minimum (exact, so order-independent).
    pub fn min(&self, x: f64) -> f64 {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi() {
            let mut y = [0.0];
            all_reduce(c, &[x], &mut y, mpi::collective::SystemOperation::min());
            return y[0];
        }
        x
    }

    /// Global maximum.
    pub fn max(&self, x: f64) -> f64 {
        -self.min(-x)
    }

    /// Element-wise bitwise OR over the ranks (every rank passes the same length): with one
    /// rank holding a value's bits and the others zero, every rank gets that value exactly.
    pub fn or_bits(&self, v: &mut [u64]) {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi() {
            let mine = v.to_vec();
            all_reduce(c, &mine, v, mpi::collective::SystemOperation::bitwise_or());
        }
        let _ = v;
    }

    /// Element-wise global maximum (every rank passes the same length).
    pub fn max_each(&self, v: &mut [f64]) {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi() {
            let mine = v.to_vec();
            all_reduce(c, &mine, v, mpi::collective::SystemOperation::max());
        }
        let _ = v;
    }

    /// Global sum of integers.
    pub fn sum_u64(&self, x: u64) -> u64 {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi() {
            let mut y = [0u64];
            all_reduce(c, &[x], &mut y, mpi::collective::SystemOperation::sum());
            return y[0];
        }
        x
    }

    /// Replaces every accumulator by its sum over the ranks (exact).
    pub fn sum_exact(&self, sums: &mut [ExactSum]) {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi() {
            use mpi::collective::SystemOperation;
            let mut local: Vec<i64> = Vec::with_capacity(sums.len() * (BINS + 1));
            for s in sums.iter() {
                local.extend(s.limbs());
            }
            let mut global = vec![0i64; local.len()];
            all_reduce(c, &local, &mut global, SystemOperation::sum());
            // non-finite parts: any NaN/Inf anywhere makes the sum non-finite everywhere
            let nf: Vec<f64> = sums.iter().map(ExactSum::nonfinite).collect();
            let mut nf_all = vec![0.0; nf.len()];
            all_reduce(c, &nf, &mut nf_all, SystemOperation::sum());
            for (q, s) in sums.iter_mut().enumerate() {
                *s = ExactSum::from_limbs(&global[q * (BINS + 1)..(q + 1) * (BINS + 1)], nf_all[q]);
            }
        }
        let _ = sums;
    }

    /// The same result on every rank: `Ok` when all ranks succeeded, otherwise the error of the
    /// lowest failing rank (its message, with the rank named when there are several).
    pub fn agree<T>(&self, r: Result<T>) -> Result<T> {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi() {
            use mpi::collective::{Root, SystemOperation};
            use mpi::topology::Communicator;
            let mine = if r.is_err() { self.rank as u64 } else { u64::MAX };
            let mut first = [0u64];
            all_reduce(c, &[mine], &mut first, SystemOperation::min());
            let first = first[0];
            if first == u64::MAX {
                return r;
            }
            let root = c.process_at_rank(first as i32);
            let (mut status, mut msg) = match &r {
                Err(e) if first == self.rank as u64 => (e.status as i32, e.message.clone().into_bytes()),
                _ => (0, Vec::new()),
            };
            let mut len = msg.len() as u64;
            root.broadcast_into(&mut status);
            root.broadcast_into(&mut len);
            msg.resize(len as usize, 0);
            root.broadcast_into(&mut msg[..]);
            let text = String::from_utf8_lossy(&msg).into_owned();
            let status = Status::from_code(status).unwrap_or(Status::ErrMpi);
            return Err(CelError::new(status, format!("rank {first}: {text}")));
        }
        r
    }

    /// Fills the ghost planes of axis `ax` across internal faces (`neighbours[ax][side]`) with the
    /// neighbouring boxes' cells or nodes. `loc` and the array layout as in `halo::fill`.
    pub fn exchange(&self, grid: &Grid, neighbours: &[[Option<usize>; 2]; 3], a: &mut [f64], loc: [Loc; 3], ax: usize) {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi() {
            use mpi::point_to_point::{Destination, Source};
            use mpi::topology::Communicator;
            let node_layout = loc.contains(&Loc::Node);
            let (dims, stride) =
                if node_layout { (grid.ndim(), grid.nstride()) } else { (grid.cdim(), grid.cstride()) };
            let n = grid.cells[ax];
            let nb = neighbours[ax];
            let mut send: [Vec<f64>; 2] = Default::default();
            let mut recv: [Vec<f64>; 2] = Default::default();
            for side in 0..2 {
                if nb[side].is_some() {
                    pack(a, dims, stride, ax, planes(loc[ax], n, side, true), &mut send[side]);
                    recv[side] = vec![0.0; send[side].len()];
                    self.halo_bytes.fetch_add(8 * send[side].len() as u64, std::sync::atomic::Ordering::Relaxed);
                }
            }
            mpi::request::scope(|scope| {
                let mut reqs = Vec::with_capacity(4);
                let [r0, r1] = &mut recv;
                for (side, buf) in [(0usize, r0), (1, r1)] {
                    if let Some(r) = nb[side] {
                        // a message from my low neighbour travelled up
                        let tag = halo_tag(ax, side == 0);
                        reqs.push(c.process_at_rank(r as i32).immediate_receive_into_with_tag(
                            scope,
                            &mut buf[..],
                            tag,
                        ));
                    }
                }
                for side in 0..2 {
                    if let Some(r) = nb[side] {
                        let tag = halo_tag(ax, side == 1);
                        reqs.push(c.process_at_rank(r as i32).immediate_send_with_tag(scope, &send[side][..], tag));
                    }
                }
                wait_all(reqs);
            });
            for side in 0..2 {
                if nb[side].is_some() {
                    unpack(a, dims, stride, ax, planes(loc[ax], n, side, false), &recv[side]);
                }
            }
        }
        let _ = (grid, neighbours, a, loc, ax);
    }

    /// Sends `sends[r]` to rank `r` (every rank passes one vector per rank; its own is kept
    /// as it is) and returns what the ranks sent to this one, concatenated in rank order (this
    /// rank's own entry in its place). Serial: `sends[0]`.
    pub fn all_to_all_varcount(&self, sends: &[Vec<f64>]) -> Vec<f64> {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi() {
            use mpi::collective::CommunicatorCollectives;
            use mpi::datatype::{Partition, PartitionMut};
            let counts: Vec<i32> = sends.iter().map(|v| v.len() as i32).collect();
            let mut recv_counts = vec![0i32; self.size];
            mpi::request::scope(|scope| {
                let r = c.immediate_all_to_all_into(scope, &counts[..], &mut recv_counts[..]);
                wait_all(vec![r]);
            });
            let displs =
                |n: &[i32]| -> Vec<i32> { n.iter().scan(0, |s, &k| Some(std::mem::replace(s, *s + k))).collect() };
            let send: Vec<f64> = sends.concat();
            let (sd, rd) = (displs(&counts), displs(&recv_counts));
            let mut recv = vec![0.0; recv_counts.iter().map(|&k| k as usize).sum()];
            self.halo_bytes.fetch_add(8 * send.len() as u64, std::sync::atomic::Ordering::Relaxed);
            let sp = Partition::new(&send[..], &counts[..], &sd[..]);
            let mut rp = PartitionMut::new(&mut recv[..], &recv_counts[..], &rd[..]);
            mpi::request::scope(|scope| {
                let r = c.immediate_all_to_all_varcount_into(scope, &sp, &mut rp);
                wait_all(vec![r]);
            });
            return recv;
        }
        sends[0].clone()
    }

    /// Every rank's `local` concatenated in rank order on rank 0 (None on the others).
    pub fn gather_varcount(&self, local: &[f64]) -> Option<Vec<f64>> {
        let sends: Vec<Vec<f64>> = (0..self.size).map(|r| if r == 0 { local.to_vec() } else { Vec::new() }).collect();
        let all = self.all_to_all_varcount(&sends);
        if self.is_root() { Some(all) } else { None }
    }

    /// Gathers every rank's interior box of a cell field (x fastest within the box) into the
    /// whole-domain array on rank 0 (None on the other ranks). Serial: the box is the domain.
    pub fn gather_cells(&self, decomposition: &Decomposition, local: Vec<f64>) -> Option<Vec<f64>> {
        #[cfg(feature = "mpi")]
        if let Some(c) = self.mpi() {
            use mpi::datatype::PartitionMut;
            use mpi::topology::Communicator;
            use mpi::traits::Root;
            let root = c.process_at_rank(0);
            if !self.is_root() {
                root.gather_varcount_into(&local[..]);
                return None;
            }
            let boxes: Vec<([usize; 3], [usize; 3])> = (0..self.size).map(|r| decomposition.box_of(r)).collect();
            let counts: Vec<i32> = boxes.iter().map(|(_, n)| (n[0] * n[1] * n[2]) as i32).collect();
            let displs: Vec<i32> = counts.iter().scan(0, |s, &n| Some(std::mem::replace(s, *s + n))).collect();
            let total: usize = counts.iter().map(|&n| n as usize).sum();
            let mut all = vec![0.0; total];
            root.gather_varcount_into_root(&local[..], &mut PartitionMut::new(&mut all[..], &counts[..], &displs[..]));
            let g = decomposition.global;
            let mut out = vec![0.0; g[0] * g[1] * g[2]];
            for (r, (off, n)) in boxes.iter().enumerate() {
                let mut i = displs[r] as usize;
                for k in 0..n[2] {
                    for j in 0..n[1] {
                        let row = off[0] + g[0] * ((off[1] + j) + g[1] * (off[2] + k));
                        out[row..row + n[0]].copy_from_slice(&all[i..i + n[0]]);
                        i += n[0];
                    }
                }
            }
            return Some(out);
        }
        let _ = decomposition;
        Some(local)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_tile_the_domain_once() {
        for ranks in 1..=12 {
            let d = Decomposition::new(ranks, [30, 17, 44], None).unwrap();
            let mut count = vec![0u8; 30 * 17 * 44];
            for r in 0..ranks {
                let (o, n) = d.box_of(r);
                assert!(n.iter().all(|&c| c >= MIN_BOX_CELLS));
                for k in o[2]..o[2] + n[2] {
                    for j in o[1]..o[1] + n[1] {
                        for i in o[0]..o[0] + n[0] {
                            count[i + 30 * (j + 17 * k)] += 1;
                        }
                    }
                }
                for ax in 0..3 {
                    if let Some(h) = d.neighbour(r, ax, 1) {
                        assert_eq!(d.neighbour(h, ax, 0), Some(r));
                        assert_eq!(d.box_of(h).0[ax], o[ax] + n[ax]);
                    }
                }
            }
            assert!(count.iter().all(|&c| c == 1), "{ranks} ranks");
        }
        // the least internal area: 4 ranks on a tall column split the long axis
        assert_eq!(Decomposition::new(4, [10, 10, 80], None).unwrap().dims, [1, 1, 4]);
        assert_eq!(Decomposition::new(4, [40, 40, 40], None).unwrap().dims, [1, 2, 2]);
        assert!(Decomposition::new(4, [3, 3, 6], None).is_err());
        assert!(Decomposition::new(4, [40, 40, 40], Some([3, 1, 1])).is_err());
    }

    #[test]
    fn planes_pair_up_across_a_face() {
        // a low box of n cells receives across its high face what the high box sends from its low
        // face, and vice versa: node n of the low box is node 0 of the high box
        let (nl, g) = (7usize, GHOST as isize);
        for loc in [Loc::Cell, Loc::Node] {
            let to_global_low = |p: usize| p as isize - g; // low box starts at global 0
            let to_global_high = |p: usize| p as isize - g + nl as isize;
            let recv_hi: Vec<isize> = planes(loc, nl, 1, false).map(to_global_low).collect();
            let send_lo: Vec<isize> = planes(loc, 5, 0, true).map(to_global_high).collect();
            assert_eq!(recv_hi, send_lo, "{loc:?}");
            let recv_lo: Vec<isize> = planes(loc, 5, 0, false).map(to_global_high).collect();
            let send_hi: Vec<isize> = planes(loc, nl, 1, true).map(to_global_low).collect();
            assert_eq!(recv_lo, send_hi, "{loc:?}");
        }
    }
}
