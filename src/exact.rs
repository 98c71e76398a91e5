//! Exact summation of f64 values: a fixed-point accumulator over the whole double range, so a
//! sum does not depend on the order of its terms. Totals, the projectile's exchange and the
//! energy deposit go through it, which makes them bitwise the same for any thread count and any
//! domain decomposition (the MPI ranks add their accumulators as integers).
//!
//! A finite double is `m 2^(s - 1074)` with an integer mantissa `m < 2^53` and a shift
//! `s` in `[0, 2046)`. The accumulator keeps the integer `sum m 2^s` in 32-bit bins held in
//! `i128` (each term spans at most 85 bits, so a bin takes 2^42 terms before it could
//! overflow). Normalised, the bins become 32-bit limbs plus a signed carry: a canonical form, so
//! equal sums give equal limbs, and the conversion back to f64 (correctly rounded from the top
//! 96 bits plus a sticky bit) gives equal doubles.

/// Bins of 32 bits covering shifts 0..2046 plus the 53-bit mantissa and carries.
pub const BINS: usize = 68;

/// An exact sum of f64 values.
#[derive(Clone, Debug)]
pub struct ExactSum {
    bins: [i128; BINS],
    /// Sum of the non-finite terms (NaN or infinite), kept apart so that they propagate.
    nonfinite: f64,
}

impl Default for ExactSum {
    fn default() -> Self {
        ExactSum::new()
    }
}

impl ExactSum {
    /// The empty sum.
    pub const fn new() -> ExactSum {
        ExactSum { bins: [0; BINS], nonfinite: 0.0 }
    }

    /// Adds `x` exactly.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let bits = x.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as i64;
        if exp == 0x7ff {
            self.nonfinite += x;
            return;
        }
        let mut mant = (bits & ((1u64 << 52) - 1)) as i128;
        if exp != 0 {
            mant |= 1i128 << 52;
        }
        if mant == 0 {
            return;
        }
        let s = (exp.max(1) - 1) as usize;
        let v = mant << (s & 31);
        let b = s >> 5;
        if bits >> 63 == 0 {
            self.bins[b] += v;
        } else {
            self.bins[b] -= v;
        }
    }

    /// Adds another accumulator (exactly).
    pub fn merge(&mut self, other: &ExactSum) {
        for (a, b) in self.bins.iter_mut().zip(&other.bins) {
            *a += b;
        }
        self.nonfinite += other.nonfinite;
    }

    /// Canonical limbs: `BINS` values in `[0, 2^32)` and a signed top carry, as i64, followed
    /// by the non-finite part's bits (what an MPI rank sends; see [`ExactSum::from_limbs`]).
    pub fn limbs(&self) -> Vec<i64> {
        let (l, carry) = normalise(&self.bins);
        let mut v: Vec<i64> = l.iter().map(|&x| x as i64).collect();
        v.push(carry as i64);
        v
    }

    /// The accumulator of element-wise summed [`ExactSum::limbs`] (sums of a few thousand
    /// ranks' limbs cannot overflow an i64).
    pub fn from_limbs(limbs: &[i64], nonfinite: f64) -> ExactSum {
        let mut s = ExactSum::new();
        for (b, &l) in s.bins.iter_mut().zip(limbs) {
            *b = l as i128;
        }
        // the carry of the top bin sits one bin above it
        let top = limbs[BINS] as i128;
        s.bins[BINS - 1] += top << 32;
        s.nonfinite = nonfinite;
        s
    }

    /// The non-finite part (0 when every term was finite).
    pub fn nonfinite(&self) -> f64 {
        self.nonfinite
    }

    /// The sum rounded to the nearest double.
    pub fn value(&self) -> f64 {
        if self.nonfinite != 0.0 || self.nonfinite.is_nan() {
            return self.nonfinite;
        }
        let (mut l, carry) = normalise(&self.bins);
        let negative = carry < 0;
        if negative {
            // two's complement of (limbs, carry) over BINS limbs: the magnitude
            let mut c = 1u64;
            for x in l.iter_mut() {
                let t = (!*x as u64 & 0xffff_ffff) + c;
                *x = (t & 0xffff_ffff) as u32;
                c = t >> 32;
            }
        }
        let Some(top) = l.iter().rposition(|&x| x != 0) else {
            return 0.0;
        };
        let lo = top.saturating_sub(2);
        let mut m: u128 = 0;
        for b in (lo..=top).rev() {
            m = (m << 32) | l[b] as u128;
        }
        if l[..lo].iter().any(|&x| x != 0) {
            m |= 1; // sticky: 96 kept bits leave room for correct rounding
        }
        let mag = ldexp(m as f64, 32 * lo as i32 - 1074);
        if negative { -mag } else { mag }
    }
}

/// Limbs in `[0, 2^32)` and the signed carry out of the top bin.
fn normalise(bins: &[i128; BINS]) -> ([u32; BINS], i128) {
    let mut out = [0u32; BINS];
    let mut carry: i128 = 0;
    for (o, &b) in out.iter_mut().zip(bins) {
        let t = b + carry;
        *o = (t & 0xffff_ffff) as u32;
        carry = t >> 32;
    }
    (out, carry)
}

/// `x 2^e` by steps that neither overflow nor lose bits before the last one.
fn ldexp(mut x: f64, mut e: i32) -> f64 {
    while e > 1000 {
        x *= 2f64.powi(1000);
        e -= 1000;
    }
    while e < -1000 {
        x *= 2f64.powi(-1000);
        e += 1000;
        if x == 0.0 {
            return 0.0;
        }
    }
    x * 2f64.powi(e)
}

/// The exact sum of a slice.
pub fn sum(values: &[f64]) -> f64 {
    let mut s = ExactSum::new();
    for &v in values {
        s.add(v);
    }
    s.value()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_does_not_matter_and_cancellation_is_exact() {
        // 1e16 + 1 - 1e16 is 0 in left-to-right f64 but exactly 1
        assert_eq!(sum(&[1e16, 1.0, -1e16]), 1.0);
        assert_eq!(sum(&[1e300, 1e-300, -1e300]), 1e-300);
        let mut v: Vec<f64> = (0..2000).map(|i| ((i * 7919) % 1000) as f64 * 1.37e-3 - 0.6).collect();
        let a = sum(&v);
        v.reverse();
        assert_eq!(a.to_bits(), sum(&v).to_bits());
        v.sort_by(|x, y| x.partial_cmp(y).unwrap());
        assert_eq!(a.to_bits(), sum(&v).to_bits());
    }

    #[test]
    fn rounding_matches_exact_rational_sums() {
        // sums whose exact value is representable are returned exactly
        assert_eq!(sum(&[0.1, 0.2]), 0.30000000000000004); // 0.1 + 0.2 rounds once, like f64
        assert_eq!(sum(&[-2.5, 1.25, -0.125]), -1.375);
        assert_eq!(sum(&[f64::MIN_POSITIVE / 4.0, f64::MIN_POSITIVE / 4.0]), f64::MIN_POSITIVE / 2.0);
        assert_eq!(sum(&[f64::MAX, -f64::MAX, 3.0]), 3.0);
        assert_eq!(sum(&[]), 0.0);
        assert!(sum(&[1.0, f64::NAN]).is_nan());
    }

    #[test]
    fn limbs_of_parts_add_to_the_whole() {
        let v: Vec<f64> = (0..300).map(|i| (i as f64 - 150.0) * 1.1e-7 + (i % 3) as f64 * 1e5).collect();
        let whole = sum(&v);
        let mut acc = vec![0i64; BINS + 1];
        for part in v.chunks(77) {
            let mut s = ExactSum::new();
            part.iter().for_each(|&x| s.add(x));
            for (a, l) in acc.iter_mut().zip(s.limbs()) {
                *a += l;
            }
        }
        assert_eq!(ExactSum::from_limbs(&acc, 0.0).value().to_bits(), whole.to_bits());
    }
}
