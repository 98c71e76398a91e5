//! Strength kernel: deviatoric stress of the materials that have strength.
//!
//! Hypoelastic update with the Jaumann (objective) rate, s' = s + dt (2 G D' + W s - s W),
//! then von Mises radial return to the flow stress Y of the material's model, with the
//! equivalent plastic strain increment (sigma_eq - Y) / (3 G). D and W are the symmetric and
//! skew parts of the velocity gradient, built from the time-centred node velocities with the
//! same face-average stencil the nodal forces use (`accelerate`), so the deviatoric work
//! dt V s:D that goes into internal energy equals the work of those forces exactly.
//!
//! Small-fraction rule: a material with volume fraction below `VF_STRENGTH` in a cell carries
//! no deviatoric stress there (its stress is zeroed and it adds nothing to the cell's stress),
//! so fragments in mixed cells cannot produce spurious forces.

use super::interior_plane;
use crate::fields::MaterialFields;
use crate::materials::Strength;
use crate::mesh::Grid;
use crate::par::{Out, for_planes};

/// Number of mass-specific quantities carried per strength material.
pub const EXTRA: usize = 7;
/// Index of the equivalent plastic strain among them (0..6 are s_xx, s_yy, s_zz, s_xy, s_yz, s_zx).
pub const PLASTIC_STRAIN: usize = 6;
/// Number of quantities of an HJC material: the 7 above plus mu_max and damage.
pub const HJC_EXTRA: usize = 9;
/// Index of the historical maximum volumetric strain (HJC).
pub const MU_MAX: usize = 7;
/// Index of the damage (HJC).
pub const DAMAGE: usize = 8;
/// Volume fraction below which a material carries no deviatoric stress.
pub const VF_STRENGTH: f64 = 0.01;

/// Tensor indices (a, b) of the six stored components.
pub const COMPONENTS: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)];

/// Storage index of tensor component (a, b) (symmetric).
#[inline(always)]
pub fn component(a: usize, b: usize) -> usize {
    match (a.min(b), a.max(b)) {
        (0, 0) => 0,
        (1, 1) => 1,
        (2, 2) => 2,
        (0, 1) => 3,
        (1, 2) => 4,
        _ => 5,
    }
}

/// The two velocity gradients G[a][b] = d u_a / d x_b of cell (i, j, k) that the stress
/// update uses, from one evaluation of each face velocity: the time-centred one (from the
/// mean of `v0` and `v1`) and the end-of-step one (from `v1`). The end-of-step one is written
/// as the time-centred form with v1 in both places, so it has the same bits as that form.
/// Each component's 8 corner values are read once and each face's average is formed from them
/// in `face_velocity`'s order (the same bits as 36 calls of it).
#[inline(always)]
pub fn gradients(
    grid: &Grid,
    v0: &[Vec<f64>; 3],
    v1: &[Vec<f64>; 3],
    i: usize,
    j: usize,
    k: usize,
) -> ([[f64; 3]; 3], [[f64; 3]; 3]) {
    let (mut mid, mut end) = ([[0.0; 3]; 3], [[0.0; 3]; 3]);
    let w = [grid.width[0][i], grid.width[1][j], grid.width[2][k]];
    // `face_velocity` of the cell's face normal to b on side 0 (low) or 1 (high): its nodes in
    // the order n, n + (lower other axis), n + (higher other axis), n + both
    let face = |u: &[f64; 8], b: usize, side: usize| {
        let (p, q) = match b {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let c = side << b;
        0.25 * (u[c] + u[c | 1 << p] + u[c | 1 << q] + u[c | 1 << p | 1 << q])
    };
    for a in 0..3 {
        let corners = |v: &[f64]| super::cell_corners(grid, v, i, j, k);
        let (u0, u1) = (corners(&v0[a]), corners(&v1[a]));
        for b in 0..3 {
            let (hi0, hi1) = (face(&u0, b, 1), face(&u1, b, 1));
            let (lo0, lo1) = (face(&u0, b, 0), face(&u1, b, 0));
            mid[a][b] = 0.5 * ((hi0 + hi1) - (lo0 + lo1)) / w[b];
            end[a][b] = 0.5 * ((hi1 + hi1) - (lo1 + lo1)) / w[b];
        }
    }
    (mid, end)
}

#[inline(always)]
fn full(s: [f64; 6]) -> [[f64; 3]; 3] {
    [[s[0], s[3], s[5]], [s[3], s[1], s[4]], [s[5], s[4], s[2]]]
}

/// Mixture deviatoric stress of the interior cells, sum over materials of f s.
pub fn mix(grid: &Grid, mats: &[MaterialFields], stress: &mut [Vec<f64>]) {
    let outs: Vec<Out> = stress.iter_mut().map(|v| Out::new(v)).collect();
    for_planes(grid.irange(2), |k| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let mut s = [0.0; 6];
            for mf in mats.iter().filter(|m| !m.extra.is_empty()) {
                let f = mf.vf_at(c);
                if f >= VF_STRENGTH {
                    for (q, sq) in s.iter_mut().enumerate() {
                        *sq += f * mf.extra[q][c];
                    }
                }
            }
            for (q, o) in outs.iter().enumerate() {
                o.set(c, s[q]);
            }
        });
    });
}

/// Jaumann trial stress s + dt (2 G D' + W s - s W) from the velocity gradient `g`, kept
/// deviatoric against round-off, and the equivalent strain rate sqrt(2/3 D':D') (1/s).
#[inline]
pub fn trial_stress(s: [f64; 6], g: &[[f64; 3]; 3], dt: f64, shear_modulus: f64) -> ([f64; 6], f64) {
    let sf = full(s);
    let tr = (g[0][0] + g[1][1] + g[2][2]) / 3.0;
    let mut d = [[0.0; 3]; 3];
    let mut w = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            d[a][b] = 0.5 * (g[a][b] + g[b][a]) - if a == b { tr } else { 0.0 };
            w[a][b] = 0.5 * (g[a][b] - g[b][a]);
        }
    }
    let mut t = [0.0; 6];
    for (q, &(a, b)) in COMPONENTS.iter().enumerate() {
        let mut rot = 0.0;
        for cc in 0..3 {
            rot += w[a][cc] * sf[cc][b] - sf[a][cc] * w[cc][b];
        }
        t[q] = s[q] + dt * (2.0 * shear_modulus * d[a][b] + rot);
    }
    let mut dd = 0.0;
    for row in &d {
        for v in row {
            dd += v * v;
        }
    }
    let mean = (t[0] + t[1] + t[2]) / 3.0;
    for v in &mut t[..3] {
        *v -= mean;
    }
    (t, (2.0 / 3.0 * dd).sqrt())
}

/// Von Mises equivalent stress sqrt(3 J2) of a deviator.
#[inline]
pub fn von_mises(t: &[f64; 6]) -> f64 {
    let j2 = 0.5 * (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]) + t[3] * t[3] + t[4] * t[4] + t[5] * t[5];
    (3.0 * j2).sqrt()
}

/// Von Mises radial return of the trial deviator to the flow stress `y`: the returned stress
/// and the equivalent plastic strain increment (sigma_eq - y) / (3 G) (0 if elastic).
#[inline]
pub fn radial_return(mut t: [f64; 6], y: f64, shear_modulus: f64) -> ([f64; 6], f64) {
    let seq = von_mises(&t);
    if seq > y {
        let scale = if seq > 0.0 { y / seq } else { 0.0 };
        for v in &mut t {
            *v *= scale;
        }
        (t, (seq - y) / (3.0 * shear_modulus))
    } else {
        (t, 0.0)
    }
}

/// Deviatoric work with the old stress, then the stress update and radial return, for every
/// strength material in the interior cells. HJC materials take their flow stress from the
/// pressure at the start of the step and their damage, and accumulate the shear part of the
/// damage (Eq. 10).
pub fn update(
    grid: &Grid,
    dt: f64,
    strengths: &[Strength],
    mats: &mut [MaterialFields],
    v0: &[Vec<f64>; 3],
    v1: &[Vec<f64>; 3],
) {
    for (m, mf) in mats.iter_mut().enumerate() {
        if mf.extra.is_empty() {
            continue;
        }
        let model = strengths[m];
        let g_mod = model.shear_modulus();
        let MaterialFields { vf, density, sie, extra, .. } = mf;
        let vf: &[f64] = vf;
        let density: &[f64] = density;
        let sie_o = Out::new(sie);
        let ex: Vec<Out> = extra.iter_mut().map(|v| Out::new(v)).collect();
        for_planes(grid.irange(2), |k| {
            interior_plane(grid, k, |i, j, k| {
                let c = grid.c(i, j, k);
                let f = if vf.is_empty() { 1.0 } else { vf[c] };
                if f < VF_STRENGTH {
                    for o in &ex[..6] {
                        o.set(c, 0.0);
                    }
                    return;
                }
                let (g, g_end) = gradients(grid, v0, v1, i, j, k);
                let mut s = [0.0; 6];
                for (q, o) in ex[..6].iter().enumerate() {
                    s[q] = o.get(c);
                }
                let sf = full(s);
                // deviatoric work of the old stress (the stress the forces used)
                let mut work = 0.0;
                for a in 0..3 {
                    for b in 0..3 {
                        work += sf[a][b] * g[a][b];
                    }
                }
                let e = sie_o.get(c) + dt * work / density[c];
                sie_o.set(c, e);
                // the stress rate from the end-of-step velocity: the forces of this step used
                // the old stress, so a time-centred rate would make the velocity-stress update
                // amplify every elastic mode by sqrt(1 + (omega dt)^2 / 2) per step (measured:
                // a steel block at rest grew round-off to 10 m/s in 600 steps); with the
                // end-of-step rate it is the symplectic Euler pair, neutrally stable under CFL
                let (trial, rate) = trial_stress(s, &g_end, dt, g_mod);
                let ep = ex[PLASTIC_STRAIN].get(c);
                let (t, dep) = if let Strength::Hjc(h) = &model {
                    let damage = ex[DAMAGE].get(c);
                    let p = h.eos(density[c], ex[MU_MAX].get(c), damage).0;
                    let (t, dep) = radial_return(trial, h.yield_stress(p, damage, rate), g_mod);
                    ex[DAMAGE].set(c, h.damage_after(damage, dep, 0.0, p));
                    (t, dep)
                } else {
                    radial_return(trial, model.yield_stress(ep, rate, e), g_mod)
                };
                if dep > 0.0 {
                    ex[PLASTIC_STRAIN].set(c, ep + dep);
                }
                for (q, o) in ex[..6].iter().enumerate() {
                    o.set(c, t[q]);
                }
            });
        });
    }
}

/// Records compaction after the Lagrangian volume change (HJC materials): mu_max grows to the
/// current volumetric strain and the volumetric part of the damage accumulates (Eq. 10), with
/// `Hjc::compact`.
pub fn compaction(grid: &Grid, strengths: &[Strength], mats: &mut [MaterialFields]) {
    for (m, mf) in mats.iter_mut().enumerate() {
        let Strength::Hjc(h) = strengths[m] else { continue };
        let MaterialFields { vf, density, extra, .. } = mf;
        let vf: &[f64] = vf;
        let density: &[f64] = density;
        let (mu_o, d_o) = {
            let (lo, hi) = extra.split_at_mut(DAMAGE);
            (Out::new(&mut lo[MU_MAX]), Out::new(&mut hi[0]))
        };
        for_planes(grid.irange(2), |k| {
            interior_plane(grid, k, |i, j, k| {
                let c = grid.c(i, j, k);
                if (if vf.is_empty() { 1.0 } else { vf[c] }) <= 0.0 {
                    return;
                }
                let mu = density[c] / h.p.density - 1.0;
                let (mm, d) = h.compact(mu, mu_o.get(c), d_o.get(c));
                mu_o.set(c, mm);
                d_o.set(c, d);
            });
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Axis, GradedSegment};
    use crate::simd::samples;

    /// The gradients from each component's 8 corners give the bits of the form that calls
    /// `face_velocity` for every face (pseudo-random velocities with special values, a graded
    /// grid, every cell).
    #[test]
    fn gradients_give_the_face_velocity_forms_bits() {
        let x = Axis::uniform(0.0, 1.0, 5).unwrap();
        let y = Axis::graded(&[GradedSegment { start: 0.0, end: 1.0, size_start: 0.1, size_end: 0.3 }]).unwrap();
        let z = Axis::uniform(-0.5, 0.7, 4).unwrap();
        let g = Grid::new([&x, &y, &z]);
        let nn = g.node_len();
        let v0: [Vec<f64>; 3] = std::array::from_fn(|d| samples(nn, 10 + d as u64));
        let v1: [Vec<f64>; 3] = std::array::from_fn(|d| samples(nn, 20 + d as u64));
        for k in g.irange(2) {
            for j in g.irange(1) {
                for i in g.irange(0) {
                    let (mid, end) = gradients(&g, &v0, &v1, i, j, k);
                    let w = [g.width[0][i], g.width[1][j], g.width[2][k]];
                    for a in 0..3 {
                        for b in 0..3 {
                            let (ip, jp, kp) =
                                (i + usize::from(b == 0), j + usize::from(b == 1), k + usize::from(b == 2));
                            let fv = |v: &[f64], i, j, k| super::super::face_velocity(&g, v, b, i, j, k);
                            let (hi0, hi1) = (fv(&v0[a], ip, jp, kp), fv(&v1[a], ip, jp, kp));
                            let (lo0, lo1) = (fv(&v0[a], i, j, k), fv(&v1[a], i, j, k));
                            let want_mid = 0.5 * ((hi0 + hi1) - (lo0 + lo1)) / w[b];
                            let want_end = 0.5 * ((hi1 + hi1) - (lo1 + lo1)) / w[b];
                            assert_eq!(mid[a][b].to_bits(), want_mid.to_bits(), "cell ({i}, {j}, {k}) G[{a}][{b}]");
                            assert_eq!(end[a][b].to_bits(), want_end.to_bits(), "cell ({i}, {j}, {k}) G[{a}][{b}]");
                        }
                    }
                }
            }
        }
    }
}
