//! Wide vector code for the hot loops, chosen at run time.
//!
//! The crate is built for the baseline x86-64 (SSE2, two doubles per instruction), so that one
//! library runs on any x86-64 machine. A few branch-free loops (written as selects, see the
//! kernels that use [`wide_kernel!`]) are also compiled for AVX2 (four doubles), and the AVX2
//! copy runs where the CPU has it. Both copies give the same bits: they perform the same IEEE
//! operations in the same order per element (Rust never contracts a * b + c into a fused
//! multiply-add, and FMA is not enabled), only several elements at a time.
//!
//! `CEL3D_NO_AVX2=1` in the environment forces the baseline copies (to compare the two, or on
//! a machine whose AVX2 is unreliable).

use std::sync::OnceLock;

/// Whether the AVX2 copies run: the CPU has AVX2 and `CEL3D_NO_AVX2` is unset or `0`.
#[inline]
pub fn avx2() -> bool {
    static WIDE: OnceLock<bool> = OnceLock::new();
    *WIDE.get_or_init(|| {
        let off = std::env::var("CEL3D_NO_AVX2").is_ok_and(|v| !v.is_empty() && v != "0");
        detected() && !off
    })
}

#[cfg(target_arch = "x86_64")]
fn detected() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

#[cfg(not(target_arch = "x86_64"))]
fn detected() -> bool {
    false
}

/// Defines `fn $name(allow_wide: bool, args) { body }`: the body (branch-free loops) compiled
/// twice, for AVX2 and for the baseline; the AVX2 copy runs where `allow_wide` and [`avx2`]
/// both say so (callers pass `true`; tests pass `false` too, to compare the copies' bits).
macro_rules! wide_kernel {
    ($(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $body:block) => {
        $(#[$meta])*
        $vis fn $name(allow_wide: bool, $($arg: $ty),*) {
            #[inline(always)]
            fn body($($arg: $ty),*) $body
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx2")]
                fn wide($($arg: $ty),*) {
                    body($($arg),*)
                }
                if allow_wide && $crate::simd::avx2() {
                    // SAFETY: the CPU has AVX2 (detected at run time by `simd::avx2`).
                    return unsafe { wide($($arg),*) };
                }
            }
            #[cfg(not(target_arch = "x86_64"))]
            let _ = allow_wide;
            body($($arg),*)
        }
    };
}
pub(crate) use wide_kernel;

/// Test inputs for comparing a loop's copies and forms bit for bit: `n` values mixing the
/// special ones (signed zeros, infinities, NaN, subnormal, equal neighbours) with a
/// deterministic spread of magnitudes and signs.
#[cfg(test)]
pub(crate) fn samples(n: usize, seed: u64) -> Vec<f64> {
    const SPECIAL: [f64; 8] = [0.0, -0.0, 1.0, -1.0, f64::INFINITY, f64::NAN, 5e-324, 0.5];
    let mut state = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let r = state >> 11;
            if r.is_multiple_of(5) {
                SPECIAL[(r >> 3) as usize % SPECIAL.len()]
            } else {
                let mag = 10f64.powi((r >> 8) as i32 % 7 - 3);
                let frac = (r & 0xff) as f64 / 256.0;
                if r & (1 << 20) != 0 { -mag * frac } else { mag * frac }
            }
        })
        .collect()
}
