//! Closed triangulated surfaces from STL files (ASCII and binary) as region fills: the volume
//! fraction of every cell by sub-cell sampling, each sample classified inside or outside by
//! the parity of a ray's crossings. Rays run along x through rows of samples, so one row costs
//! one pass over the triangles of its slab and the samples are then found by binary search.

use std::path::Path;

use crate::error::{CelError, Result, Status};
use crate::mesh::{GHOST, Grid};

/// A triangle's vertices, m.
pub type Triangle = [[f64; 3]; 3];

/// A closed surface in metres.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Non-degenerate triangles.
    pub triangles: Vec<Triangle>,
    /// Axis-aligned bounds (lo, hi), m.
    pub bounds: ([f64; 3], [f64; 3]),
}

/// What reading a file noticed without refusing it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Notes {
    /// Zero-area triangles dropped.
    pub degenerate: usize,
}

fn bad(path: &Path, why: impl std::fmt::Display) -> CelError {
    CelError::new(Status::ErrArg, format!("argument 'path': {}: {why}", path.display()))
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// Reads an STL file (binary or ASCII, detected from the content), scales it by `scale`
/// (metres per file unit: 1 for m, 0.001 for mm), drops zero-area triangles and checks that
/// the surface is closed (every edge shared by exactly two triangles).
pub fn read(path: &Path, scale: f64) -> Result<(Surface, Notes)> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(CelError::arg("scale", format!("must be finite and > 0 (metres per file unit), got {scale}")));
    }
    let bytes = std::fs::read(path).map_err(|e| CelError::io(path, e))?;
    let raw = if is_binary(&bytes) { parse_binary(&bytes, path)? } else { parse_ascii(&bytes, path)? };
    build(raw, scale).map_err(|why| bad(path, why))
}

/// A surface from raw triangles in file units (see [`read`]); `Err` says why it is refused.
pub fn build(raw: Vec<Triangle>, scale: f64) -> std::result::Result<(Surface, Notes), String> {
    if raw.is_empty() {
        return Err("no triangles".into());
    }
    let mut notes = Notes::default();
    let mut triangles = Vec::with_capacity(raw.len());
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for (n, t) in raw.iter().enumerate() {
        let t = t.map(|v| v.map(|x| x * scale));
        if t.iter().flatten().any(|x| !x.is_finite()) {
            return Err(format!("triangle {n} has a non-finite coordinate"));
        }
        for v in &t {
            for d in 0..3 {
                lo[d] = lo[d].min(v[d]);
                hi[d] = hi[d].max(v[d]);
            }
        }
        triangles.push(t);
    }
    let diag = (0..3).map(|d| (hi[d] - lo[d]).powi(2)).sum::<f64>().sqrt();
    triangles.retain(|t| {
        let n = cross(sub(t[1], t[0]), sub(t[2], t[0]));
        let area2 = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let keep = area2 > 1e-24 * diag * diag;
        notes.degenerate += usize::from(!keep);
        keep
    });
    if triangles.is_empty() {
        return Err("every triangle has zero area".into());
    }
    // closed: weld vertices on a grid of 1e-9 of the diagonal, count each undirected edge
    let key = |v: [f64; 3]| v.map(|x| ((x - 0.0) / (1e-9 * diag)).round() as i64);
    let mut edges: std::collections::HashMap<([i64; 3], [i64; 3]), u32> = std::collections::HashMap::new();
    for t in &triangles {
        for e in 0..3 {
            let (a, b) = (key(t[e]), key(t[(e + 1) % 3]));
            let k = if a < b { (a, b) } else { (b, a) };
            *edges.entry(k).or_default() += 1;
        }
    }
    let open = edges.values().filter(|&&c| c == 1).count();
    let over = edges.values().filter(|&&c| c > 2).count();
    if open > 0 || over > 0 {
        return Err(format!(
            "the surface is not closed: {open} edges belong to one triangle only, {over} to more than two \
             (a fill needs a watertight solid)"
        ));
    }
    Ok((Surface { triangles, bounds: (lo, hi) }, notes))
}

fn is_binary(b: &[u8]) -> bool {
    if b.len() < 84 {
        return false;
    }
    let n = u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as usize;
    // a binary file has exactly 84 + 50 n bytes (some ASCII files also start with "solid")
    b.len() == 84 + 50 * n
}

fn parse_binary(b: &[u8], path: &Path) -> Result<Vec<Triangle>> {
    let n = u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as usize;
    let f = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]) as f64;
    let mut out = Vec::new();
    out.try_reserve_exact(n).map_err(|_| bad(path, format!("cannot allocate {n} triangles")))?;
    for t in 0..n {
        let o = 84 + 50 * t + 12; // skip the normal
        out.push(std::array::from_fn(|v| std::array::from_fn(|d| f(o + 12 * v + 4 * d))));
    }
    Ok(out)
}

fn parse_ascii(b: &[u8], path: &Path) -> Result<Vec<Triangle>> {
    let text = std::str::from_utf8(b).map_err(|_| bad(path, "neither binary STL (size mismatch) nor UTF-8 text"))?;
    if !text.trim_start().starts_with("solid") {
        return Err(bad(path, "not an STL file (an ASCII STL starts with 'solid', a binary one is 84 + 50 n bytes)"));
    }
    let mut out = Vec::new();
    let mut verts: Vec<[f64; 3]> = Vec::new();
    for (ln, line) in text.lines().enumerate() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("vertex") => {
                let mut v = [0.0; 3];
                for x in &mut v {
                    *x = w
                        .next()
                        .and_then(|s| s.parse().ok())
                        .ok_or_else(|| bad(path, format!("line {}: a vertex needs three numbers", ln + 1)))?;
                }
                verts.push(v);
            }
            Some("endfacet") => {
                let [a, b, c] = verts[..] else {
                    return Err(bad(
                        path,
                        format!("line {}: a facet needs three vertices, got {}", ln + 1, verts.len()),
                    ));
                };
                out.push([a, b, c]);
                verts.clear();
            }
            _ => {}
        }
    }
    Ok(out)
}

impl Surface {
    /// Enclosed volume by the divergence theorem, m^3 (positive for outward normals; its
    /// magnitude is what a fill converges to).
    pub fn volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1])
                    + t[0][1] * (t[1][2] * t[2][0] - t[1][0] * t[2][2])
                    + t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0])
            })
            .sum::<f64>()
            / 6.0
    }

    /// Volume fraction of every interior cell (x fastest), `samples` points per axis per cell.
    pub fn fractions(&self, grid: &Grid, samples: usize) -> Vec<f64> {
        let s = samples.max(1);
        let [nx, ny, nz] = grid.cells;
        let mut out = vec![0.0; nx * ny * nz];
        let (lo, hi) = self.bounds;
        // sample coordinates along each axis (cell-major), nudged off any exact vertex or edge by a
        // tiny irrational fraction of the cell
        let axis_samples = |d: usize, nudge: f64| -> Vec<f64> {
            (0..grid.cells[d])
                .flat_map(|c| {
                    let (a, b) = (grid.nodes[d][GHOST + c], grid.nodes[d][GHOST + c + 1]);
                    (0..s).map(move |m| a + (m as f64 + 0.5 + nudge) * (b - a) / s as f64)
                })
                .collect()
        };
        let (xs, ys, zs) = (axis_samples(0, 0.0), axis_samples(1, 1.234_567e-7), axis_samples(2, 7.654_321e-7));
        let weight = 1.0 / (s * s * s) as f64;
        let mut crossings: Vec<f64> = Vec::new();
        for (kz, &z) in zs.iter().enumerate() {
            if z < lo[2] || z > hi[2] {
                continue;
            }
            let slab: Vec<&Triangle> = self
                .triangles
                .iter()
                .filter(|t| {
                    let (a, b) =
                        t.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v[2]), b.max(v[2])));
                    z >= a && z <= b
                })
                .collect();
            for (jy, &y) in ys.iter().enumerate() {
                if y < lo[1] || y > hi[1] {
                    continue;
                }
                crossings.clear();
                for t in &slab {
                    if let Some(x) = crossing(t, y, z) {
                        crossings.push(x);
                    }
                }
                if crossings.is_empty() {
                    continue;
                }
                crossings.sort_by(f64::total_cmp);
                let row = (kz / s) * nx * ny + (jy / s) * nx;
                for (ix, &x) in xs.iter().enumerate() {
                    if x < crossings[0] || x > crossings[crossings.len() - 1] {
                        continue;
                    }
                    if crossings.partition_point(|&c| c < x) % 2 == 1 {
                        out[row + ix / s] += weight;
                    }
                }
            }
        }
        for f in &mut out {
            *f = f.min(1.0);
        }
        out
    }
}

/// x where the line (·, y, z) crosses triangle `t`, if it does.
fn crossing(t: &Triangle, y: f64, z: f64) -> Option<f64> {
    let [a, b, c] = *t;
    // edge functions in the (y, z) plane
    let e = |p: [f64; 3], q: [f64; 3]| (q[1] - p[1]) * (z - p[2]) - (q[2] - p[2]) * (y - p[1]);
    let (w0, w1, w2) = (e(a, b), e(b, c), e(c, a));
    let inside = (w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0) || (w0 <= 0.0 && w1 <= 0.0 && w2 <= 0.0);
    let area = w0 + w1 + w2;
    if !inside || area == 0.0 {
        return None;
    }
    // barycentric interpolation of x (w0 is opposite c, w1 opposite a, w2 opposite b)
    Some((w1 * a[0] + w2 * b[0] + w0 * c[0]) / area)
}
