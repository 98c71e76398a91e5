//! Volume swept through each face during the Lagrangian phase: dt * area * the face average of
//! the time-centred node velocity (u0 + u1) / 2. The same fluxes give the PdV corrector's volume
//! change and the remap's transported volume, which makes the two phases consistent.

use super::{face_area, face_velocity};
use crate::mesh::Grid;
use crate::par::{Out, for_planes};

/// Fills `vol_flux[d]` on every interior face (boundary faces included).
pub fn update(grid: &Grid, dt: f64, vel0: &[Vec<f64>; 3], vel1: &[Vec<f64>; 3], vol_flux: &mut [Vec<f64>; 3]) {
    let [a, b, c] = vol_flux;
    let outs = [Out::new(a), Out::new(b), Out::new(c)];
    let kr = grid.irange(2);
    for_planes(kr.start..kr.end + 1, |k| {
        for d in 0..3 {
            // faces normal to d span one more index along d
            let hi = |ax: usize| grid.irange(ax).end + usize::from(ax == d);
            if k >= hi(2) {
                continue;
            }
            for j in grid.irange(1).start..hi(1) {
                for i in grid.irange(0).start..hi(0) {
                    let area = face_area(grid, d, i, j, k);
                    let u =
                        0.5 * (face_velocity(grid, &vel0[d], d, i, j, k) + face_velocity(grid, &vel1[d], d, i, j, k));
                    outs[d].set(grid.n(i, j, k), dt * area * u);
                }
            }
        }
    });
}
