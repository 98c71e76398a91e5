//! `cel_verify_*`: exact solutions for host codes that check their own runs (the C Sod
//! example uses this rather than carrying a second Riemann solver).

use super::{CEL_OK, arg_array, guard_free};
use crate::error::{CelError, check_positive};
use crate::verify::{Primitive, cell_average_density};

/// Exact Riemann solution of an ideal gas (`gamma`): left state `left = {rho, u, p}` for
/// x < `x0`, right state `right` for x > `x0`, at time `t` (s). Writes into `density` the exact
/// cell averages over the `n` uniform cells of [`lo`, `hi`] (m).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cel_verify_riemann_density(
    gamma: f64,
    left: *const f64,
    right: *const f64,
    x0: f64,
    t: f64,
    lo: f64,
    hi: f64,
    n: i64,
    density: *mut f64,
) -> i32 {
    guard_free("cel_verify_riemann_density", || {
        check_positive("gamma - 1", gamma - 1.0)?;
        check_positive("t", t)?;
        let l = arg_array::<3>("left", left)?;
        let r = arg_array::<3>("right", right)?;
        for (name, v) in
            [("left density", l[0]), ("left pressure", l[2]), ("right density", r[0]), ("right pressure", r[2])]
        {
            check_positive(name, v)?;
        }
        if !(hi > lo) || !lo.is_finite() || !hi.is_finite() {
            return Err(CelError::arg("hi", format!("need finite lo < hi, got [{lo}, {hi}]")));
        }
        if n < 1 {
            return Err(CelError::arg("n", format!("must be >= 1, got {n}")));
        }
        super::out_ptr("density", density)?;
        let (lp, rp) = (Primitive { rho: l[0], u: l[1], p: l[2] }, Primitive { rho: r[0], u: r[1], p: r[2] });
        // SAFETY: the caller promises n writable doubles.
        let out = unsafe { std::slice::from_raw_parts_mut(density, n as usize) };
        let h = (hi - lo) / n as f64;
        for (i, o) in out.iter_mut().enumerate() {
            *o = cell_average_density(lp, rp, gamma, x0, t, lo + i as f64 * h, lo + (i + 1) as f64 * h);
        }
        Ok(CEL_OK)
    })
}
