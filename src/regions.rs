//! Region fills: shapes, their volume fraction in each cell (exact for boxes, sub-cell
//! sampling otherwise), and point tests for node velocities.

use crate::error::{CelError, Result, check_finite, check_positive};
use crate::mesh::Grid;

/// A region shape (all coordinates in metres).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// The whole domain.
    All,
    /// Axis-aligned box `[lo, hi]`.
    Box {
        /// Lower corner.
        lo: [f64; 3],
        /// Upper corner.
        hi: [f64; 3],
    },
    /// Sphere.
    Sphere {
        /// Centre.
        centre: [f64; 3],
        /// Radius.
        radius: f64,
    },
    /// Finite cylinder from `base` along `axis` (any direction) of length `|axis|`.
    Cylinder {
        /// Centre of the base disc.
        base: [f64; 3],
        /// Axis vector: direction and length.
        axis: [f64; 3],
        /// Radius.
        radius: f64,
    },
    /// Caller-provided volume fraction per interior cell (x fastest), each in [0, 1].
    Fractions(Vec<f64>),
}

fn check_point(name: &str, p: [f64; 3]) -> Result<()> {
    for v in p {
        check_finite(name, v)?;
    }
    Ok(())
}

impl Shape {
    /// Axis-aligned bounds (a loose box for a cylinder); None for `All` and `Fractions`.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        match self {
            Shape::All | Shape::Fractions(_) => None,
            Shape::Box { lo, hi } => Some((*lo, *hi)),
            Shape::Sphere { centre, radius } => {
                Some((std::array::from_fn(|d| centre[d] - radius), std::array::from_fn(|d| centre[d] + radius)))
            }
            Shape::Cylinder { base, axis, radius } => Some((
                std::array::from_fn(|d| base[d].min(base[d] + axis[d]) - radius),
                std::array::from_fn(|d| base[d].max(base[d] + axis[d]) + radius),
            )),
        }
    }

    /// Validates the parameters (finite, positive sizes, non-empty box).
    pub fn validate(&self, interior_cells: Option<usize>) -> Result<()> {
        match self {
            Shape::All => Ok(()),
            Shape::Box { lo, hi } => {
                check_point("lo", *lo)?;
                check_point("hi", *hi)?;
                for d in 0..3 {
                    if hi[d] <= lo[d] {
                        return Err(CelError::arg(
                            "hi",
                            format!("box needs lo < hi on every axis (axis {d}: {} >= {})", lo[d], hi[d]),
                        ));
                    }
                }
                Ok(())
            }
            Shape::Sphere { centre, radius } => {
                check_point("centre", *centre)?;
                check_positive("radius", *radius).map(|_| ())
            }
            Shape::Cylinder { base, axis, radius } => {
                check_point("base", *base)?;
                check_point("axis", *axis)?;
                check_positive("radius", *radius)?;
                if axis.iter().map(|a| a * a).sum::<f64>() <= 0.0 {
                    return Err(CelError::arg("axis", "cylinder axis must have non-zero length"));
                }
                Ok(())
            }
            Shape::Fractions(f) => {
                if let Some(n) = interior_cells
                    && f.len() != n
                {
                    return Err(CelError::new(
                        crate::error::Status::ErrSize,
                        format!("argument 'fractions': length {} but the grid has {n} cells", f.len()),
                    ));
                }
                if let Some((i, v)) = f.iter().enumerate().find(|(_, v)| !(v.is_finite() && (0.0..=1.0).contains(*v))) {
                    return Err(CelError::arg("fractions", format!("entry {i} = {v} is not in [0, 1]")));
                }
                Ok(())
            }
        }
    }

    /// True if point `p` lies inside.
    pub fn contains(&self, p: [f64; 3]) -> bool {
        match self {
            Shape::All => true,
            Shape::Box { lo, hi } => (0..3).all(|d| p[d] >= lo[d] && p[d] <= hi[d]),
            Shape::Sphere { centre, radius } => {
                let r2: f64 = (0..3).map(|d| (p[d] - centre[d]).powi(2)).sum();
                r2 <= radius * radius
            }
            Shape::Cylinder { base, axis, radius } => {
                let len2: f64 = axis.iter().map(|a| a * a).sum();
                let rel = [p[0] - base[0], p[1] - base[1], p[2] - base[2]];
                let t = (rel[0] * axis[0] + rel[1] * axis[1] + rel[2] * axis[2]) / len2;
                if !(0.0..=1.0).contains(&t) {
                    return false;
                }
                let perp: f64 = (0..3).map(|d| (rel[d] - t * axis[d]).powi(2)).sum();
                perp <= radius * radius
            }
            Shape::Fractions(_) => false,
        }
    }

    /// Volume fraction of interior cell (i, j, k) (padded indices) covered by the shape, with
    /// `samples` points per axis for curved shapes.
    pub fn fraction(&self, grid: &Grid, i: usize, j: usize, k: usize, samples: usize) -> f64 {
        let lo = [grid.nodes[0][i], grid.nodes[1][j], grid.nodes[2][k]];
        let hi = [grid.nodes[0][i + 1], grid.nodes[1][j + 1], grid.nodes[2][k + 1]];
        match self {
            Shape::All => 1.0,
            Shape::Box { lo: blo, hi: bhi } => {
                let mut f = 1.0;
                for d in 0..3 {
                    let ov = (hi[d].min(bhi[d]) - lo[d].max(blo[d])).max(0.0);
                    f *= ov / (hi[d] - lo[d]);
                }
                f
            }
            Shape::Fractions(fr) => {
                // whole-domain fractions: global cell indices
                let g = crate::mesh::GHOST;
                let o = grid.offset;
                let (nx, ny) = (grid.global_cells[0], grid.global_cells[1]);
                fr[(i - g + o[0]) + nx * ((j - g + o[1]) + ny * (k - g + o[2]))]
            }
            _ => {
                // Corners first: a cell wholly inside or outside needs no sampling.
                let corners = (0..8).map(|c| {
                    [
                        if c & 1 == 0 { lo[0] } else { hi[0] },
                        if c & 2 == 0 { lo[1] } else { hi[1] },
                        if c & 4 == 0 { lo[2] } else { hi[2] },
                    ]
                });
                let inside = corners.filter(|p| self.contains(*p)).count();
                if inside == 8 && self.convex_cell_test() {
                    return 1.0;
                }
                if inside == 0 && !self.may_cut(lo, hi) {
                    return 0.0;
                }
                let n = samples.max(1);
                let mut hit = 0usize;
                for a in 0..n {
                    for b in 0..n {
                        for c in 0..n {
                            let t = |s: usize| (s as f64 + 0.5) / n as f64;
                            let p = [
                                lo[0] + t(a) * (hi[0] - lo[0]),
                                lo[1] + t(b) * (hi[1] - lo[1]),
                                lo[2] + t(c) * (hi[2] - lo[2]),
                            ];
                            if self.contains(p) {
                                hit += 1;
                            }
                        }
                    }
                }
                hit as f64 / (n * n * n) as f64
            }
        }
    }

    /// Sphere and cylinder are convex: 8 corners inside means the whole cell is inside.
    fn convex_cell_test(&self) -> bool {
        matches!(self, Shape::Sphere { .. } | Shape::Cylinder { .. })
    }

    /// Conservative test whether the shape may intersect the cell with no corner inside.
    fn may_cut(&self, lo: [f64; 3], hi: [f64; 3]) -> bool {
        let (c, r) = match self {
            Shape::Sphere { centre, radius } => (*centre, *radius),
            Shape::Cylinder { base, axis, radius } => {
                let half = [0.5 * axis[0], 0.5 * axis[1], 0.5 * axis[2]];
                let mid = [base[0] + half[0], base[1] + half[1], base[2] + half[2]];
                let hl = (half.iter().map(|a| a * a).sum::<f64>()).sqrt();
                (mid, (hl * hl + radius * radius).sqrt())
            }
            _ => return true,
        };
        // distance from the bounding sphere's centre to the box
        let d2: f64 = (0..3).map(|d| (c[d] - c[d].clamp(lo[d], hi[d])).powi(2)).sum();
        d2 <= r * r
    }
}

/// Volume fraction of every interior cell (x fastest) where `inside` holds, `samples` points
/// per axis at the sub-cell centres.
pub fn sampled_fractions(grid: &Grid, samples: usize, inside: impl Fn([f64; 3]) -> bool) -> Vec<f64> {
    use crate::mesh::GHOST;
    let s = samples.max(1);
    let [nx, ny, nz] = grid.cells;
    let mut out = Vec::with_capacity(nx * ny * nz);
    let at = |d: usize, c: usize, m: usize| {
        let (a, b) = (grid.nodes[d][GHOST + c], grid.nodes[d][GHOST + c + 1]);
        a + (m as f64 + 0.5) * (b - a) / s as f64
    };
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let mut n = 0usize;
                for mk in 0..s {
                    for mj in 0..s {
                        for mi in 0..s {
                            n += usize::from(inside([at(0, i, mi), at(1, j, mj), at(2, k, mk)]));
                        }
                    }
                }
                out.push(n as f64 / (s * s * s) as f64);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{Axis, GHOST};

    #[test]
    fn box_fraction_is_exact() {
        let a = Axis::uniform(0.0, 1.0, 4).unwrap();
        let g = Grid::new([&a, &a, &a]);
        let s = Shape::Box { lo: [0.0, 0.0, 0.0], hi: [0.375, 1.0, 1.0] };
        assert_eq!(s.fraction(&g, GHOST, GHOST, GHOST, 4), 1.0);
        assert_eq!(s.fraction(&g, GHOST + 1, GHOST, GHOST, 4), 0.5);
        assert_eq!(s.fraction(&g, GHOST + 2, GHOST, GHOST, 4), 0.0);
    }

    #[test]
    fn sphere_volume_converges() {
        // octant of a sphere r = 0.5 in [0,1]^3: exact volume pi r^3 / 6
        let a = Axis::uniform(0.0, 1.0, 16).unwrap();
        let g = Grid::new([&a, &a, &a]);
        let s = Shape::Sphere { centre: [0.0; 3], radius: 0.5 };
        let mut vol = 0.0;
        for k in g.irange(2) {
            for j in g.irange(1) {
                for i in g.irange(0) {
                    vol += s.fraction(&g, i, j, k, 8) * g.volume(i, j, k);
                }
            }
        }
        let exact = std::f64::consts::PI * 0.125 / 6.0;
        // sampling error of 8^3 points per cell on a 16^3 grid: well below 0.5 %
        assert!((vol / exact - 1.0).abs() < 5e-3, "vol {vol} exact {exact}");
    }
}
