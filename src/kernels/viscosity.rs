//! Artificial viscosity: a directional (per-axis, "edge") monotonic limited viscosity. On each
//! axis the velocity jump across the cell, du = u(face+) - u(face-), gives in compression
//! q_d = rho (c2 du^2 + c1 c |du|) (1 - psi), where psi is Christensen's (1990) monotonic
//! limiter on the jumps of the neighbouring cells along that axis (psi -> 1 in smooth
//! compression, so smooth flow is not damped; psi -> 0 at a shock). q_d acts only on the
//! d-faces (a tensor viscosity on the Cartesian grid), so a 1D problem gives bitwise the same
//! numbers along x, y and z. A shock-aligned scalar viscosity was tried and rejected: on the
//! Sedov octant it smeared the diagonal shock more without making the axis shock sharper
//! (docs/DESIGN.md).

use super::{face_velocity, interior_plane};
use crate::mesh::Grid;
use crate::par::{Out, for_planes};

/// Viscosity coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscosityCoefficients {
    /// Quadratic coefficient.
    pub quadratic: f64,
    /// Linear coefficient (multiplies the sound speed).
    pub linear: f64,
}

impl Default for ViscosityCoefficients {
    fn default() -> Self {
        ViscosityCoefficients { quadratic: 1.0, linear: 0.5 }
    }
}

#[inline(always)]
fn jump(grid: &Grid, vel: &[f64], d: usize, i: usize, j: usize, k: usize) -> f64 {
    let (mut ip, mut jp, mut kp) = (i, j, k);
    match d {
        0 => ip += 1,
        1 => jp += 1,
        _ => kp += 1,
    }
    face_velocity(grid, vel, d, ip, jp, kp) - face_velocity(grid, vel, d, i, j, k)
}

/// Christensen (1990) monotonic limiter on the ratios of neighbouring jumps. (`min`/`max`, not
/// `clamp`: they drop a NaN operand, so the result stays in [0, 1], where `clamp` would pass a
/// NaN on.)
#[inline(always)]
#[allow(clippy::manual_clamp)]
fn limiter(du: f64, du_minus: f64, du_plus: f64) -> f64 {
    let rl = du_minus / du;
    let rr = du_plus / du;
    (0.5 * (rl + rr)).min(2.0 * rl).min(2.0 * rr).min(1.0).max(0.0)
}

/// Computes the viscosity (Pa) of the interior cells from node velocities `vel` (ghosts valid).
pub fn update(
    grid: &Grid,
    coeff: ViscosityCoefficients,
    mats: &[crate::fields::MaterialFields],
    density: &[f64],
    sound_speed: &[f64],
    vel: &[Vec<f64>; 3],
    q: &mut [Vec<f64>; 3],
) {
    let [q0, q1, q2] = q;
    let outs = [Out::new(q0), Out::new(q1), Out::new(q2)];
    for_planes(grid.irange(2), |k| {
        interior_plane(grid, k, |i, j, k| {
            let c = grid.c(i, j, k);
            let matter: f64 = mats.iter().filter(|m| !m.is_void()).map(|m| m.vf_at(c)).sum();
            // no viscosity in a cell holding only dust (materials::VF_DUST)
            let rho = if matter < crate::materials::VF_DUST { 0.0 } else { density[c] };
            for d in 0..3 {
                let v = &vel[d];
                let du = jump(grid, v, d, i, j, k);
                let mut qd = 0.0;
                if du < 0.0 && rho > 0.0 {
                    let (dm, dp) = match d {
                        0 => (jump(grid, v, 0, i - 1, j, k), jump(grid, v, 0, i + 1, j, k)),
                        1 => (jump(grid, v, 1, i, j - 1, k), jump(grid, v, 1, i, j + 1, k)),
                        _ => (jump(grid, v, 2, i, j, k - 1), jump(grid, v, 2, i, j, k + 1)),
                    };
                    let psi = limiter(du, dm, dp);
                    qd = rho * (coeff.quadratic * du * du + coeff.linear * sound_speed[c] * du.abs()) * (1.0 - psi);
                }
                outs[d].set(c, qd);
            }
        });
    });
}

#[cfg(test)]
mod tests {
    use super::limiter;
    #[test]
    fn limiter_is_one_in_uniform_compression_and_zero_at_a_shock() {
        assert_eq!(limiter(-1.0, -1.0, -1.0), 1.0);
        assert_eq!(limiter(-1.0, 0.0, 0.0), 0.0);
        assert_eq!(limiter(-1.0, 0.5, -1.0), 0.0);
    }
}
