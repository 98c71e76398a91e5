//! Parallel loops over z-planes of the local box, and the disjoint-write view kernels use.
//!
//! Every kernel is a *gather*: the task for plane `k` writes only entries of plane `k` (or
//! entries derived from `k` that no other task touches), and reads anything. Results therefore
//! do not depend on the thread count or scheduling. Reductions go through [`plane_sums`], which
//! adds per-plane partial sums in plane order, so sums are bitwise reproducible too.

use crate::exact::ExactSum;
use rayon::prelude::*;
use std::marker::PhantomData;

/// A slice that parallel plane tasks may write to at disjoint indices.
pub struct Out<'a> {
    ptr: *mut f64,
    len: usize,
    _life: PhantomData<&'a mut [f64]>,
}

// SAFETY: tasks write disjoint indices only (the gather rule above), so no two threads ever
// touch the same element; reads of written elements happen only after the loop ends.
unsafe impl Send for Out<'_> {}
unsafe impl Sync for Out<'_> {}

impl<'a> Out<'a> {
    /// Wraps a mutable slice.
    pub fn new(s: &'a mut [f64]) -> Out<'a> {
        Out { ptr: s.as_mut_ptr(), len: s.len(), _life: PhantomData }
    }
    /// Wraps a slice unless it is empty (an array the scene did not allocate).
    pub fn opt(s: &'a mut [f64]) -> Option<Out<'a>> {
        if s.is_empty() { None } else { Some(Out::new(s)) }
    }
    /// Writes element `i`. Callers guarantee no other task writes `i` during the loop.
    #[inline(always)]
    pub fn set(&self, i: usize, v: f64) {
        debug_assert!(i < self.len);
        if i >= self.len {
            out_of_bounds(i, self.len);
        }
        // SAFETY: bounds checked above; disjointness is the loop's contract (module docs).
        unsafe { *self.ptr.add(i) = v }
    }
    /// Elements `start..start + len` as a slice to write.
    ///
    /// # Safety
    /// No other task reads or writes these elements while the slice lives (the gather rule of
    /// the module docs), and the caller holds only one such slice over them at a time.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn slice(&self, start: usize, len: usize) -> &mut [f64] {
        if start.checked_add(len).is_none_or(|end| end > self.len) {
            out_of_bounds(start.saturating_add(len), self.len);
        }
        // SAFETY: in bounds (checked above); exclusive access is the caller's contract.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), len) }
    }
    /// Reads element `i` that this task itself owns.
    #[inline(always)]
    pub fn get(&self, i: usize) -> f64 {
        if i >= self.len {
            out_of_bounds(i, self.len);
        }
        // SAFETY: bounds checked above; only the owning task reads an element it writes.
        unsafe { *self.ptr.add(i) }
    }
}

#[cold]
#[inline(never)]
fn out_of_bounds(i: usize, len: usize) -> ! {
    panic!("kernel write out of bounds: index {i}, length {len}")
}

/// Runs `f(k)` for every plane `k` in `range`, in parallel on the current rayon pool.
pub fn for_planes<F>(range: std::ops::Range<usize>, f: F)
where
    F: Fn(usize) + Sync + Send,
{
    range.into_par_iter().for_each(f);
}

/// Sums `N` quantities per plane, then adds the planes in order: reproducible whatever the
/// thread count.
pub fn plane_sums<const N: usize, F>(range: std::ops::Range<usize>, f: F) -> [f64; N]
where
    F: Fn(usize) -> [f64; N] + Sync + Send,
{
    let partial: Vec<[f64; N]> = range.into_par_iter().map(f).collect();
    let mut total = [0.0; N];
    for p in partial {
        for (t, v) in total.iter_mut().zip(p) {
            *t += v;
        }
    }
    total
}

/// Exact sums of `N` quantities: `f(k, acc)` adds plane `k`'s terms to `acc`. The result does
/// not depend on the thread count or on how the domain is split (`exact`).
pub fn plane_exact_sums<const N: usize, F>(range: std::ops::Range<usize>, f: F) -> [ExactSum; N]
where
    F: Fn(usize, &mut [ExactSum; N]) + Sync + Send,
{
    range
        .into_par_iter()
        .fold(
            || std::array::from_fn(|_| ExactSum::new()),
            |mut acc, k| {
                f(k, &mut acc);
                acc
            },
        )
        .reduce(
            || std::array::from_fn(|_| ExactSum::new()),
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(&b) {
                    x.merge(y);
                }
                a
            },
        )
}

/// Minimum over planes of a per-plane minimum (order-independent, so reproducible).
pub fn plane_min<F>(range: std::ops::Range<usize>, f: F) -> f64
where
    F: Fn(usize) -> f64 + Sync + Send,
{
    range.into_par_iter().map(f).reduce(|| f64::INFINITY, f64::min)
}
