//! Spherical cavity expansion in an HJC target: the resistance a penetrator meets, computed
//! from the material model alone, independently of the Eulerian solver and its coupling.
//!
//! A cavity of initial radius `a0` expands at a constant speed `V` in an infinite medium
//! (a one-dimensional Lagrangian code in the radius: staggered node velocities, zones that are
//! `hjc::MaterialPoint`s driven by the strain rates diag(du/dr, u/r, u/r), energy-consistent
//! nodal forces, a quadratic + linear artificial viscosity, an outer radius beyond the elastic
//! wave's reach). The radial stress on the cavity wall tends, once the cavity is several times
//! its initial radius, to the self-similar cavity-expansion pressure sigma_r(V). Fitting
//! sigma_r = R + B rho0 V^2 over several speeds gives the static resistance R, the quantity
//! the Forrestal penetration equation writes as S fc (Forrestal & Tzou 1997): it says what
//! depth the target model alone implies for a rigid projectile.

use crate::hjc::{Hjc, MaterialPoint};

/// The result of one expansion.
#[derive(Clone, Debug)]
pub struct Expansion {
    /// Cavity wall speed, m/s.
    pub speed: f64,
    /// Radial stress on the wall (compression positive, viscosity included), Pa, averaged over
    /// the last tenth of the expansion.
    pub wall_stress: f64,
    /// Radius of the damaged (D = 1) zone over the cavity radius at the end.
    pub comminuted_ratio: f64,
    /// Radius of the plastic zone over the cavity radius at the end.
    pub plastic_ratio: f64,
    /// Zones and steps used.
    pub zones: usize,
    /// Steps taken.
    pub steps: usize,
}

/// How one expansion is run.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    /// Initial cavity radius, m.
    pub a0: f64,
    /// Final over initial cavity radius (the wall stress is averaged over the last tenth).
    pub ratio: f64,
    /// Zones per initial radius next to the wall (they grow outward by 2% per zone).
    pub zones_per_a0: usize,
    /// Damage of the medium before the expansion (0: virgin; 1: comminuted everywhere).
    pub initial_damage: f64,
}

impl Default for Options {
    fn default() -> Options {
        Options { a0: 0.01, ratio: 4.0, zones_per_a0: 20, initial_damage: 0.0 }
    }
}

/// Expands a cavity from `opt.a0` to `opt.ratio * opt.a0` at `speed` (m/s).
pub fn expand(model: Hjc, speed: f64, opt: Options) -> Expansion {
    let Options { a0, ratio, zones_per_a0, initial_damage } = opt;
    let rho0 = model.p.density;
    // elastic longitudinal speed bound for the outer radius and the time step
    let k_el = model.p.p_crush / model.p.mu_crush;
    let c_el = ((k_el + 4.0 / 3.0 * model.p.shear_modulus) / rho0).sqrt();
    let t_end = (ratio - 1.0) * a0 / speed;
    let r_out = a0 * ratio + 1.2 * c_el * t_end + 10.0 * a0;
    let mut r = vec![a0];
    let mut dr = a0 / zones_per_a0 as f64;
    while *r.last().unwrap() < r_out {
        let last = *r.last().unwrap();
        r.push(last + dr);
        dr *= 1.02;
    }
    let nz = r.len() - 1;
    let vol = |r: &[f64], z: usize| 4.0 / 3.0 * std::f64::consts::PI * (r[z + 1].powi(3) - r[z].powi(3));
    let mass: Vec<f64> = (0..nz).map(|z| rho0 * vol(&r, z)).collect();
    let mut pts = vec![MaterialPoint { damage: initial_damage, ..MaterialPoint::new(model) }; nz];
    let mut u = vec![0.0; nz + 1];
    u[0] = speed;
    let mut q = vec![0.0; nz];
    let node_mass: Vec<f64> =
        (0..=nz).map(|i| 0.5 * (if i > 0 { mass[i - 1] } else { 0.0 } + if i < nz { mass[i] } else { 0.0 })).collect();
    let mut t = 0.0;
    let mut steps = 0;
    let mut tail_sum = 0.0;
    // radial stress (compression positive) extrapolated linearly from the first two zone
    // centres to the wall
    let wall = |pts: &[MaterialPoint], q: &[f64], r: &[f64]| {
        let s = |z: usize| pts[z].pressure() - pts[z].stress[0] + q[z];
        let (c0, c1) = (0.5 * (r[0] + r[1]), 0.5 * (r[1] + r[2]));
        s(0) + (s(0) - s(1)) * (c0 - r[0]) / (c1 - c0)
    };
    // longitudinal sound speed with the compaction stiffness bounded by the elastic stage's
    // and the dense K1 (for the time step and the linear viscosity)
    let k_long = k_el.max(model.p.k1) + 4.0 / 3.0 * model.p.shear_modulus;
    let c_long = |rho: f64| (k_long / rho).sqrt();
    while t < t_end {
        // time step: sound crossing of the thinnest zone
        let mut dt = f64::INFINITY;
        for z in 0..nz {
            let du = (u[z + 1] - u[z]).abs();
            dt = dt.min((r[z + 1] - r[z]) / (c_long(pts[z].density) + 2.0 * du));
        }
        dt = (0.5 * dt).min(t_end - t).max(1e-15);
        // forces from the zone stresses (tension positive): F_i = -d(power)/d(u_i)
        let mut f = vec![0.0; nz + 1];
        for z in 0..nz {
            let p = pts[z].pressure();
            let s_r = pts[z].stress[0] - p - q[z];
            let s_t = pts[z].stress[1] - p;
            let v = vol(&r, z);
            let w = r[z + 1] - r[z];
            let rs = r[z] + r[z + 1];
            // power = v (s_r (u1 - u0) / w + 2 s_t (u0 + u1) / rs)
            f[z] -= v * (-s_r / w + 2.0 * s_t / rs);
            f[z + 1] -= v * (s_r / w + 2.0 * s_t / rs);
        }
        let u_old = u.clone();
        for i in 1..nz {
            u[i] += dt * f[i] / node_mass[i];
        }
        u[nz] = 0.0;
        let r_old = r.clone();
        for i in 0..=nz {
            r[i] += dt * 0.5 * (u_old[i] + u[i]);
        }
        for z in 0..nz {
            let w0 = r_old[z + 1] - r_old[z];
            let w1 = r[z + 1] - r[z];
            let m0 = 0.5 * (r_old[z] + r_old[z + 1]);
            let m1 = 0.5 * (r[z] + r[z + 1]);
            let gr = (w1 / w0 - 1.0) / dt;
            let gt = (m1 / m0 - 1.0) / dt;
            let grad = [[gr, 0.0, 0.0], [0.0, gt, 0.0], [0.0, 0.0, gt]];
            pts[z].step(grad, dt);
            pts[z].density = mass[z] / vol(&r, z);
            let du = 0.5 * (u_old[z + 1] + u[z + 1]) - 0.5 * (u_old[z] + u[z]);
            q[z] = if du < 0.0 { pts[z].density * (du * du + 0.5 * c_long(pts[z].density) * -du) } else { 0.0 };
        }
        t += dt;
        steps += 1;
        let a = r[0] / a0;
        if a > 1.0 + 0.9 * (ratio - 1.0) {
            tail_sum += wall(&pts, &q, &r) * dt;
        }
    }
    let tail_t = 0.1 * t_end;
    let a = r[0];
    let comminuted = (0..nz).filter(|&z| pts[z].damage >= 1.0).map(|z| r[z + 1]).fold(a, f64::max);
    let plastic = (0..nz).filter(|&z| pts[z].plastic_strain > 0.0).map(|z| r[z + 1]).fold(a, f64::max);
    Expansion {
        speed,
        wall_stress: tail_sum / tail_t,
        comminuted_ratio: comminuted / a,
        plastic_ratio: plastic / a,
        zones: nz,
        steps,
    }
}

/// Forrestal's empirical resistance factor S = 82.6 fc^-0.544 (fc in MPa; Forrestal et al.
/// 1994): the static resistance is S fc.
pub fn forrestal_s(fc: f64) -> f64 {
    82.6 * (fc / 1e6).powf(-0.544)
}

/// Least-squares fit of sigma = R + B rho0 V^2 to the expansions: (R, B).
pub fn fit(rho0: f64, runs: &[Expansion]) -> (f64, f64) {
    let n = runs.len() as f64;
    let xs: Vec<f64> = runs.iter().map(|e| rho0 * e.speed * e.speed).collect();
    let ys: Vec<f64> = runs.iter().map(|e| e.wall_stress).collect();
    let (sx, sy) = (xs.iter().sum::<f64>(), ys.iter().sum::<f64>());
    let sxx = xs.iter().map(|x| x * x).sum::<f64>();
    let sxy = xs.iter().zip(&ys).map(|(x, y)| x * y).sum::<f64>();
    let b = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    ((sy - b * sx) / n, b)
}

/// Hill's quasi-static pressure to expand a spherical cavity from zero radius in an
/// elastic-perfectly plastic (von Mises, flow stress `y`) medium with bulk modulus `k` and shear
/// modulus `g` (R. Hill, The Mathematical Theory of Plasticity, 1950, ch. 5):
/// p = 2y/3 (1 + ln(E / (3 (1 - nu) y))).
pub fn hill_pressure(y: f64, k: f64, g: f64) -> f64 {
    let e = 9.0 * k * g / (3.0 * k + g);
    let nu = (3.0 * k - 2.0 * g) / (2.0 * (3.0 * k + g));
    2.0 * y / 3.0 * (1.0 + (e / (3.0 * (1.0 - nu) * y)).ln())
}

/// The static resistance R of a fit and the Forrestal equation's depth of penetration for a
/// rigid ogive (mass `m`, shank radius `a`, CRH `psi`) at striking speed `vs` into a target of
/// density `rho` whose resistance is `r` (Pa): the crater of depth 4a, then
/// P = m / (2 pi a^2 rho N) ln(1 + N rho V1^2 / R) + 4a (data/reference/penetration.md).
pub fn forrestal_depth(m: f64, a: f64, psi: f64, rho: f64, r: f64, vs: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let n = (8.0 * psi - 1.0) / (24.0 * psi * psi);
    let v1_sq = (m * vs * vs - 4.0 * pi * a.powi(3) * r) / (m + 4.0 * pi * a.powi(3) * n * rho);
    if v1_sq <= 0.0 {
        // stops inside the crater: the force rises linearly over 4a, c z; m vs^2 / 2 = c z^2 / 2
        let c = pi * a * a * r / (4.0 * a);
        return (m * vs * vs / c).sqrt();
    }
    m / (2.0 * pi * a * a * rho * n) * (1.0 + n * rho * v1_sq / r).ln() + 4.0 * a
}
