//! The fixed Eulerian grid: per-axis node coordinates (uniform or graded) and the padded local
//! box (interior cells plus `GHOST` layers on every face) that every field array is laid on.
//!
//! Layout: cell arrays have `(nx+2g) * (ny+2g) * (nz+2g)` entries, x fastest. Node and face
//! arrays have one more entry per axis. Node `(i,j,k)` is the lower corner of cell `(i,j,k)`;
//! the x-face stored at node index `(i,j,k)` is the face of cell `(i,j,k)` at `x = x_nodes[i]`.

use crate::error::{CelError, Result};

/// Ghost layers on every face of the local box (second-order remap needs two).
pub const GHOST: usize = 2;

/// One axis: node coordinates of the interior (length `n + 1`), strictly increasing, metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Interior node coordinates, length `cells + 1`.
    pub nodes: Vec<f64>,
}

/// A segment of a graded axis: from `start` to `end` with the cell size varying geometrically
/// from `size_start` to `size_end`.
#[derive(Clone, Copy, Debug)]
pub struct GradedSegment {
    /// Segment start coordinate (m).
    pub start: f64,
    /// Segment end coordinate (m).
    pub end: f64,
    /// Cell size at the start (m).
    pub size_start: f64,
    /// Cell size at the end (m).
    pub size_end: f64,
}

/// Most cells one axis may have (2^24; a grid's total is bounded by the memory check).
pub const MAX_CELLS_PER_AXIS: usize = 1 << 24;

impl Axis {
    /// `cells` equal cells on `[lo, hi]`.
    pub fn uniform(lo: f64, hi: f64, cells: usize) -> Result<Axis> {
        if cells == 0 {
            return Err(CelError::arg("cells", "must be at least 1"));
        }
        if cells > MAX_CELLS_PER_AXIS {
            return Err(CelError::arg("cells", format!("at most {MAX_CELLS_PER_AXIS} per axis, got {cells}")));
        }
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Err(CelError::arg("axis bounds", format!("need finite lo < hi, got [{lo}, {hi}]")));
        }
        let h = (hi - lo) / cells as f64;
        let mut nodes: Vec<f64> = (0..=cells).map(|i| lo + h * i as f64).collect();
        nodes[cells] = hi;
        Ok(Axis { nodes })
    }

    /// Graded axis from consecutive segments; in each segment the cell count is the nearest
    /// integer that fits the mean size, and sizes vary geometrically between the two end sizes.
    pub fn graded(segments: &[GradedSegment]) -> Result<Axis> {
        if segments.is_empty() {
            return Err(CelError::arg("segments", "need at least one segment"));
        }
        let mut nodes = vec![segments[0].start];
        for (s_idx, s) in segments.iter().enumerate() {
            let ok = s.start.is_finite()
                && s.end.is_finite()
                && s.end > s.start
                && s.size_start > 0.0
                && s.size_end > 0.0
                && s.size_start.is_finite()
                && s.size_end.is_finite();
            if !ok {
                return Err(CelError::arg(
                    "segments",
                    format!("segment {s_idx}: need start < end and positive finite cell sizes"),
                ));
            }
            if (s.start - *nodes.last().unwrap()).abs() > 1e-12 * (1.0 + s.start.abs()) {
                return Err(CelError::arg(
                    "segments",
                    format!(
                        "segment {s_idx} starts at {} but the previous one ends at {}",
                        s.start,
                        nodes.last().unwrap()
                    ),
                ));
            }
            let len = s.end - s.start;
            // Geometric sizes h_i = h0 r^i; choose n from the mean size, then fit r exactly.
            let n_real = (2.0 * len / (s.size_start + s.size_end)).round();
            if !(n_real <= (MAX_CELLS_PER_AXIS - (nodes.len() - 1)) as f64) {
                return Err(CelError::arg(
                    "segments",
                    format!("segment {s_idx}: {n_real:e} cells would exceed {MAX_CELLS_PER_AXIS} on the axis"),
                ));
            }
            let n = (n_real as usize).max(1);
            let sizes = geometric_sizes(len, n, s.size_end / s.size_start);
            let mut x = s.start;
            for (i, h) in sizes.iter().enumerate() {
                x += h;
                nodes.push(if i + 1 == n { s.end } else { x });
            }
        }
        Ok(Axis { nodes })
    }

    /// Number of interior cells.
    pub fn cells(&self) -> usize {
        self.nodes.len() - 1
    }
}

/// `n` sizes in geometric progression with overall ratio `last/first = ratio` summing to `len`.
fn geometric_sizes(len: f64, n: usize, ratio: f64) -> Vec<f64> {
    if n == 1 {
        return vec![len];
    }
    let r = ratio.powf(1.0 / (n - 1) as f64);
    let raw: Vec<f64> = (0..n).map(|i| r.powi(i as i32)).collect();
    let sum: f64 = raw.iter().sum();
    raw.iter().map(|w| w * len / sum).collect()
}

/// The padded local box: interior size, ghost-padded coordinates, widths and strides.
#[derive(Clone, Debug)]
pub struct Grid {
    /// Interior cells per axis.
    pub cells: [usize; 3],
    /// Padded node coordinates per axis (ghost nodes mirror the interior spacing).
    pub nodes: [Vec<f64>; 3],
    /// Padded cell widths per axis.
    pub width: [Vec<f64>; 3],
    /// Padded cell widths to the power 2/3 per axis: their product is V^(2/3), the face-area
    /// scale of the hourglass viscosity (`kernels::hourglass`), kept so the kernel needs no
    /// cube root per cell and node.
    pub width_pow_2_3: [Vec<f64>; 3],
    /// Global cell index of the first interior cell per axis: 0 for the whole domain, the
    /// rank's box corner under a domain decomposition (`comm`).
    pub offset: [usize; 3],
    /// Interior cells of the whole domain per axis (equal to `cells` without decomposition).
    pub global_cells: [usize; 3],
}

impl Grid {
    /// Builds the padded box from three axes.
    pub fn new(axes: [&Axis; 3]) -> Grid {
        let g = GHOST;
        let mut nodes: [Vec<f64>; 3] = Default::default();
        let mut width: [Vec<f64>; 3] = Default::default();
        let mut cells = [0; 3];
        for d in 0..3 {
            let a = &axes[d].nodes;
            let n = a.len() - 1;
            cells[d] = n;
            let mut w_int: Vec<f64> = (0..n).map(|i| a[i + 1] - a[i]).collect();
            // Ghost widths mirror the interior (what a symmetry plane sees).
            let mut w = Vec::with_capacity(n + 2 * g);
            for i in (0..g).rev() {
                w.push(w_int[i.min(n - 1)]);
            }
            w.append(&mut w_int);
            for i in 0..g {
                w.push(w[g + n - 1 - i.min(n - 1)]);
            }
            let mut x = Vec::with_capacity(n + 2 * g + 1);
            let mut pos = a[0];
            for i in (0..g).rev() {
                pos -= w[i];
            }
            x.push(pos);
            for wi in &w {
                pos += wi;
                x.push(pos);
            }
            // Keep the interior nodes exactly as given.
            x[g..(g + n + 1)].copy_from_slice(a);
            nodes[d] = x;
            width[d] = w;
        }
        let width_pow_2_3 = std::array::from_fn(|d| width[d].iter().map(|w: &f64| w.powf(2.0 / 3.0)).collect());
        Grid { cells, nodes, width, width_pow_2_3, offset: [0; 3], global_cells: cells }
    }

    /// The box of `cells` interior cells starting at global cell `offset` of this (whole-domain)
    /// grid, with its ghost layers: the padded arrays are slices of this grid's, so a ghost
    /// layer across an internal face has the neighbouring box's coordinates exactly.
    pub fn sub(&self, offset: [usize; 3], cells: [usize; 3]) -> Grid {
        let slice = |a: &[f64], d: usize, extra: usize| a[offset[d]..offset[d] + cells[d] + 2 * GHOST + extra].to_vec();
        Grid {
            cells,
            nodes: std::array::from_fn(|d| slice(&self.nodes[d], d, 1)),
            width: std::array::from_fn(|d| slice(&self.width[d], d, 0)),
            width_pow_2_3: std::array::from_fn(|d| slice(&self.width_pow_2_3[d], d, 0)),
            offset: std::array::from_fn(|d| self.offset[d] + offset[d]),
            global_cells: self.global_cells,
        }
    }

    /// True when side `side` (0 low, 1 high) of axis `d` is a face of the whole domain, false
    /// when a neighbouring box lies across it.
    #[inline]
    pub fn at_domain_face(&self, d: usize, side: usize) -> bool {
        if side == 0 { self.offset[d] == 0 } else { self.offset[d] + self.cells[d] == self.global_cells[d] }
    }

    /// Padded cell indices on axis `d` of the cells inside the whole domain: the interior plus
    /// the ghost layers across internal faces (they hold the neighbour's cells).
    #[inline]
    pub fn domain_cells(&self, d: usize) -> std::ops::Range<usize> {
        let lo = if self.at_domain_face(d, 0) { GHOST } else { 0 };
        let hi = if self.at_domain_face(d, 1) { GHOST + self.cells[d] } else { 2 * GHOST + self.cells[d] };
        lo..hi
    }

    /// Padded node indices on axis `d` that this box owns: the interior nodes, except the high
    /// face's when a neighbouring box lies across it (that box owns it), so every node of the
    /// domain is owned exactly once.
    #[inline]
    pub fn owned_nodes(&self, d: usize) -> std::ops::Range<usize> {
        let hi = if self.at_domain_face(d, 1) { GHOST + self.cells[d] + 1 } else { GHOST + self.cells[d] };
        GHOST..hi
    }

    /// Padded cell counts per axis.
    #[inline]
    pub fn cdim(&self) -> [usize; 3] {
        [self.cells[0] + 2 * GHOST, self.cells[1] + 2 * GHOST, self.cells[2] + 2 * GHOST]
    }
    /// Padded node counts per axis.
    #[inline]
    pub fn ndim(&self) -> [usize; 3] {
        let c = self.cdim();
        [c[0] + 1, c[1] + 1, c[2] + 1]
    }
    /// Length of a cell array.
    pub fn cell_len(&self) -> usize {
        let c = self.cdim();
        c[0] * c[1] * c[2]
    }
    /// Length of a node (or face) array.
    pub fn node_len(&self) -> usize {
        let n = self.ndim();
        n[0] * n[1] * n[2]
    }
    /// Cell strides (x, y, z).
    #[inline]
    pub fn cstride(&self) -> [usize; 3] {
        let c = self.cdim();
        [1, c[0], c[0] * c[1]]
    }
    /// Node strides (x, y, z).
    #[inline]
    pub fn nstride(&self) -> [usize; 3] {
        let n = self.ndim();
        [1, n[0], n[0] * n[1]]
    }
    /// Padded cell index.
    #[inline]
    pub fn c(&self, i: usize, j: usize, k: usize) -> usize {
        let s = self.cstride();
        i + j * s[1] + k * s[2]
    }
    /// Padded node index.
    #[inline]
    pub fn n(&self, i: usize, j: usize, k: usize) -> usize {
        let s = self.nstride();
        i + j * s[1] + k * s[2]
    }
    /// Cell centre coordinate along axis `d` of padded index `i`.
    #[inline]
    pub fn centre(&self, d: usize, i: usize) -> f64 {
        0.5 * (self.nodes[d][i] + self.nodes[d][i + 1])
    }
    /// Total interior cells.
    pub fn interior_cells(&self) -> usize {
        self.cells[0] * self.cells[1] * self.cells[2]
    }
    /// Volume of padded cell (i,j,k).
    #[inline]
    pub fn volume(&self, i: usize, j: usize, k: usize) -> f64 {
        self.width[0][i] * self.width[1][j] * self.width[2][k]
    }
    /// Range of interior padded cell indices on axis `d`.
    #[inline]
    pub fn irange(&self, d: usize) -> std::ops::Range<usize> {
        GHOST..GHOST + self.cells[d]
    }
    /// Range of interior padded node indices on axis `d` (boundary nodes included).
    #[inline]
    pub fn nrange(&self, d: usize) -> std::ops::Range<usize> {
        GHOST..GHOST + self.cells[d] + 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_axis_has_exact_ends() {
        let a = Axis::uniform(0.0, 1.2, 64).unwrap();
        assert_eq!(a.cells(), 64);
        assert_eq!(a.nodes[0], 0.0);
        assert_eq!(a.nodes[64], 1.2);
    }

    #[test]
    fn graded_axis_meets_end_sizes() {
        let s = GradedSegment { start: 0.0, end: 1.0, size_start: 0.01, size_end: 0.04 };
        let a = Axis::graded(&[s]).unwrap();
        let n = a.cells();
        assert_eq!(n, 40);
        let h0 = a.nodes[1] - a.nodes[0];
        let h1 = a.nodes[n] - a.nodes[n - 1];
        // geometric sizes summing exactly to the length: end sizes within 10% of requested
        assert!((h1 / h0 - 4.0).abs() < 1e-9, "ratio {}", h1 / h0);
        assert!((h0 - 0.01).abs() < 0.002, "h0 {h0}");
        assert_eq!(a.nodes[n], 1.0);
    }

    #[test]
    fn ghost_widths_mirror() {
        let a = Axis::uniform(0.0, 1.0, 4).unwrap();
        let g = Grid::new([&a, &a, &a]);
        assert_eq!(g.nodes[0].len(), 4 + 2 * GHOST + 1);
        assert!((g.nodes[0][0] + 0.5).abs() < 1e-15);
        assert_eq!(g.nodes[0][GHOST], 0.0);
    }
}
