//! Exact solutions used by the verification problems: the Riemann problem for ideal gases, with
//! one gamma or a different gamma on each side of the contact (Toro, "Riemann Solvers and
//! Numerical Methods for Fluid Dynamics", ch. 4: each side's wave depends on its own gamma), and profile
//! measurements (shock position as the half-height of a density jump).

/// A primitive state (density kg/m^3, velocity m/s, pressure Pa).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    /// Density.
    pub rho: f64,
    /// Velocity.
    pub u: f64,
    /// Pressure.
    pub p: f64,
}

fn f_k(p: f64, s: Primitive, gamma: f64) -> (f64, f64) {
    let c = (gamma * s.p / s.rho).sqrt();
    if p > s.p {
        let a = 2.0 / ((gamma + 1.0) * s.rho);
        let b = (gamma - 1.0) / (gamma + 1.0) * s.p;
        let q = (a / (p + b)).sqrt();
        ((p - s.p) * q, q * (1.0 - 0.5 * (p - s.p) / (b + p)))
    } else {
        let pr = p / s.p;
        let e = (gamma - 1.0) / (2.0 * gamma);
        (2.0 * c / (gamma - 1.0) * (pr.powf(e) - 1.0), 1.0 / (s.rho * c) * pr.powf(-(gamma + 1.0) / (2.0 * gamma)))
    }
}

/// Star-region pressure and velocity (Newton iteration to 1e-14 relative).
pub fn star(l: Primitive, r: Primitive, gamma: f64) -> (f64, f64) {
    star_two(l, gamma, r, gamma)
}

/// Star-region pressure and velocity with gamma `gl` left of the contact and `gr` right of it.
pub fn star_two(l: Primitive, gl: f64, r: Primitive, gr: f64) -> (f64, f64) {
    let mut p = 0.5 * (l.p + r.p).max(1e-12);
    for _ in 0..100 {
        let (fl, dl) = f_k(p, l, gl);
        let (fr, dr) = f_k(p, r, gr);
        let f = fl + fr + (r.u - l.u);
        let mut pn = p - f / (dl + dr);
        if pn <= 0.0 {
            pn = 0.5 * p;
        }
        let done = (pn - p).abs() <= 1e-14 * (pn + p);
        p = pn;
        if done {
            break;
        }
    }
    let (fl, _) = f_k(p, l, gl);
    let (fr, _) = f_k(p, r, gr);
    (p, 0.5 * (l.u + r.u) + 0.5 * (fr - fl))
}

/// Exact solution at similarity coordinate `s = (x - x0) / t`.
pub fn sample(l: Primitive, r: Primitive, gamma: f64, s: f64) -> Primitive {
    sample_two(l, gamma, r, gamma, s)
}

/// Exact solution at `s = (x - x0) / t` with gamma `gl` left of the contact and `gr` right.
pub fn sample_two(l: Primitive, gl: f64, r: Primitive, gr: f64, s: f64) -> Primitive {
    let (ps, us) = star_two(l, gl, r, gr);
    if s <= us {
        let g = gl;
        let gm = (g - 1.0) / (g + 1.0);
        let c = (g * l.p / l.rho).sqrt();
        if ps > l.p {
            let sl = l.u - c * ((g + 1.0) / (2.0 * g) * ps / l.p + (g - 1.0) / (2.0 * g)).sqrt();
            if s <= sl { l } else { Primitive { rho: l.rho * (ps / l.p + gm) / (gm * ps / l.p + 1.0), u: us, p: ps } }
        } else {
            let cs = c * (ps / l.p).powf((g - 1.0) / (2.0 * g));
            if s <= l.u - c {
                l
            } else if s >= us - cs {
                Primitive { rho: l.rho * (ps / l.p).powf(1.0 / g), u: us, p: ps }
            } else {
                let u = 2.0 / (g + 1.0) * (c + (g - 1.0) / 2.0 * l.u + s);
                let cf = 2.0 / (g + 1.0) * (c + (g - 1.0) / 2.0 * (l.u - s));
                let rho = l.rho * (cf / c).powf(2.0 / (g - 1.0));
                Primitive { rho, u, p: l.p * (cf / c).powf(2.0 * g / (g - 1.0)) }
            }
        }
    } else {
        let g = gr;
        let gm = (g - 1.0) / (g + 1.0);
        let c = (g * r.p / r.rho).sqrt();
        if ps > r.p {
            let sr = r.u + c * ((g + 1.0) / (2.0 * g) * ps / r.p + (g - 1.0) / (2.0 * g)).sqrt();
            if s >= sr { r } else { Primitive { rho: r.rho * (ps / r.p + gm) / (gm * ps / r.p + 1.0), u: us, p: ps } }
        } else {
            let cs = c * (ps / r.p).powf((g - 1.0) / (2.0 * g));
            if s >= r.u + c {
                r
            } else if s <= us + cs {
                Primitive { rho: r.rho * (ps / r.p).powf(1.0 / g), u: us, p: ps }
            } else {
                let u = 2.0 / (g + 1.0) * (-c + (g - 1.0) / 2.0 * r.u + s);
                let cf = 2.0 / (g + 1.0) * (c - (g - 1.0) / 2.0 * (r.u - s));
                let rho = r.rho * (cf / c).powf(2.0 / (g - 1.0));
                Primitive { rho, u, p: r.p * (cf / c).powf(2.0 * g / (g - 1.0)) }
            }
        }
    }
}

/// Cell average of the exact density over `[a, b]` at time `t` (Gauss-Legendre, 8 points on
/// 16 sub-intervals: the discontinuities make a point value a poor reference for the cell).
pub fn cell_average_density(l: Primitive, r: Primitive, gamma: f64, x0: f64, t: f64, a: f64, b: f64) -> f64 {
    cell_average(|x| sample(l, r, gamma, (x - x0) / t).rho, a, b)
}

/// Average of `f` over `[a, b]` by the rule of [`cell_average_density`].
pub fn cell_average(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const X: [f64; 4] =
        [0.183_434_642_495_649_8, 0.525_532_409_916_329, 0.796_666_477_413_626_7, 0.960_289_856_497_536_3];
    const W: [f64; 4] =
        [0.362_683_783_378_362, 0.313_706_645_877_887_3, 0.222_381_034_453_374_5, 0.101_228_536_290_376_3];
    let sub = 16;
    let h = (b - a) / sub as f64;
    let mut s = 0.0;
    for q in 0..sub {
        let m = a + (q as f64 + 0.5) * h;
        for (x, w) in X.iter().zip(W) {
            for sign in [-1.0, 1.0] {
                let xx = m + sign * x * 0.5 * h;
                s += w * 0.5 * h * f(xx);
            }
        }
    }
    s / (b - a)
}

/// Position of the outermost crossing of `(peak + ambient) / 2` by a profile `values` at
/// positions `x` (increasing), searching outward from the peak: the half-height shock radius.
pub fn half_height_position(x: &[f64], values: &[f64], ambient: f64) -> Option<f64> {
    let (ipk, &peak) = values.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1))?;
    let half = 0.5 * (peak + ambient);
    for i in ipk..values.len() - 1 {
        if values[i] >= half && values[i + 1] < half {
            let t = (values[i] - half) / (values[i] - values[i + 1]);
            return Some(x[i] + t * (x[i + 1] - x[i]));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn sod_star_state_matches_toro() {
        // Toro Table 4.2, test 1: p* = 0.30313, u* = 0.92745
        let l = Primitive { rho: 1.0, u: 0.0, p: 1.0 };
        let r = Primitive { rho: 0.125, u: 0.0, p: 0.1 };
        let (p, u) = star(l, r, 1.4);
        assert!((p - 0.30313).abs() < 1e-5, "{p}");
        assert!((u - 0.92745).abs() < 1e-5, "{u}");
    }

    /// The two-gamma star state of issue 3's tube satisfies the jump conditions on each side
    /// with that side's gamma: across the right shock mass, momentum and energy (Rankine-
    /// Hugoniot, with the shock speed from the mass flux), across the left rarefaction the
    /// isentrope and the Riemann invariant u + 2c/(gamma - 1).
    #[test]
    fn two_gamma_star_state_satisfies_the_jump_conditions() {
        let (gl, gr) = (1.4, 1.667);
        let l = Primitive { rho: 1.0, u: 0.0, p: 1.0 };
        let r = Primitive { rho: 0.01, u: 0.0, p: 0.01 };
        let (ps, us) = star_two(l, gl, r, gr);
        // right shock: post-shock state from the sampler, shock speed from the mass flux
        let post = sample_two(l, gl, r, gr, us + 1e-9);
        let speed = (post.rho * post.u - r.rho * r.u) / (post.rho - r.rho);
        let m = r.rho * (r.u - speed);
        let momentum = (post.p + m * post.u) - (r.p + m * r.u);
        let e = |q: Primitive| q.p / ((gr - 1.0) * q.rho) + 0.5 * q.u * q.u;
        let energy = (m * e(post) + post.p * post.u) - (m * e(r) + r.p * r.u);
        assert!(momentum.abs() <= 1e-12 * ps && energy.abs() <= 1e-12 * ps * speed.abs(), "{momentum} {energy}");
        // left rarefaction: isentrope and the left-running invariant
        let tail = sample_two(l, gl, r, gr, us - 1e-9);
        assert!((tail.rho / (l.rho * (ps / l.p).powf(1.0 / gl)) - 1.0).abs() <= 1e-13);
        let inv = |q: Primitive| q.u + 2.0 * (gl * q.p / q.rho).sqrt() / (gl - 1.0);
        assert!((inv(tail) - inv(l)).abs() <= 1e-12);
        assert_eq!((tail.p, tail.u, post.p, post.u), (ps, us, ps, us));
    }
}
