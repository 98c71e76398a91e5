//! Geometry from the host (issue 9): STL surfaces (ASCII and binary) and host inside-functions
//! as region fills. References: the exact volumes of a sphere and a cylinder, the faceted
//! solids' own volumes (divergence theorem, exact for the triangles), and the analytic sphere
//! fill of the same Sedov problem.

mod common;

use cel3d::regions::Shape;
use cel3d::sim::{Region, Simulation, Thermo};
use cel3d::stl::{self, Triangle};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// UV sphere of `n` latitude bands and 2n longitudes, outward facing.
fn sphere(c: [f64; 3], r: f64, n: usize) -> Vec<Triangle> {
    let m = 2 * n;
    let v = |i: usize, j: usize| -> [f64; 3] {
        if i == 0 {
            return [c[0], c[1], c[2] + r];
        }
        if i == n {
            return [c[0], c[1], c[2] - r];
        }
        let (th, ph) = (PI * i as f64 / n as f64, 2.0 * PI * (j % m) as f64 / m as f64);
        [c[0] + r * th.sin() * ph.cos(), c[1] + r * th.sin() * ph.sin(), c[2] + r * th.cos()]
    };
    let mut t = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let (a, b, cc, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
            if i > 0 {
                t.push([a, b, d]);
            }
            if i + 1 < n {
                t.push([b, cc, d]);
            }
        }
    }
    outward(t, c)
}

/// Closed cylinder along z from `z0`, height `h`, `n` sides.
fn cylinder(c: [f64; 2], z0: f64, h: f64, r: f64, n: usize) -> Vec<Triangle> {
    let p = |j: usize, z: f64| {
        let a = 2.0 * PI * (j % n) as f64 / n as f64;
        [c[0] + r * a.cos(), c[1] + r * a.sin(), z]
    };
    let (bot, top) = ([c[0], c[1], z0], [c[0], c[1], z0 + h]);
    let mut t = Vec::new();
    for j in 0..n {
        let (a, b, cc, d) = (p(j, z0), p(j + 1, z0), p(j + 1, z0 + h), p(j, z0 + h));
        t.push([a, b, cc]);
        t.push([a, cc, d]);
        t.push([bot, b, a]);
        t.push([top, d, cc]);
    }
    outward(t, [c[0], c[1], z0 + 0.5 * h])
}

/// Orients every triangle away from `c` (the solids here are star-shaped about it).
fn outward(t: Vec<Triangle>, c: [f64; 3]) -> Vec<Triangle> {
    t.into_iter()
        .map(|[a, b, d]| {
            let (u, w) = ([b[0] - a[0], b[1] - a[1], b[2] - a[2]], [d[0] - a[0], d[1] - a[1], d[2] - a[2]]);
            let nrm = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
            let g = [
                (a[0] + b[0] + d[0]) / 3.0 - c[0],
                (a[1] + b[1] + d[1]) / 3.0 - c[1],
                (a[2] + b[2] + d[2]) / 3.0 - c[2],
            ];
            if nrm[0] * g[0] + nrm[1] * g[1] + nrm[2] * g[2] >= 0.0 { [a, b, d] } else { [a, d, b] }
        })
        .collect()
}

fn write_binary(path: &Path, t: &[Triangle]) {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(t.len() as u32).to_le_bytes());
    for tri in t {
        b.extend_from_slice(&[0u8; 12]);
        for v in tri {
            for x in v {
                b.extend_from_slice(&(*x as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    std::fs::write(path, b).unwrap();
}

/// ASCII with the binary file's f32 values, so both describe the same triangles.
fn write_ascii(path: &Path, t: &[Triangle]) {
    let mut s = String::from("solid test\n");
    for tri in t {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for v in tri {
            let f = |x: f64| x as f32 as f64; // the f32 value, printed exactly
            s += &format!("      vertex {:?} {:?} {:?}\n", f(v[0]), f(v[1]), f(v[2]));
        }
        s += "    endloop\n  endfacet\n";
    }
    s += "endsolid test\n";
    std::fs::write(path, s).unwrap();
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cel3d_stl_{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// A described simulation on [0, l]^3 with `n` cells per axis and one cold gas.
fn described(n: usize, l: f64) -> Simulation {
    common::gas_cube(n, l, 0.0)
}

/// Volume the last region's fractions cover on a uniform grid of cell volume `dv`.
fn filled_volume(sim: &Simulation, dv: f64) -> f64 {
    match &sim.regions.last().unwrap().shape {
        Shape::Fractions(f) => f.iter().sum::<f64>() * dv,
        _ => unreachable!(),
    }
}

#[test]
fn stl_sphere_and_cylinder_volume_error_at_three_resolutions() {
    let (c, r) = ([0.5, 0.5, 0.5], 0.3);
    let solids = [
        ("sphere", sphere(c, r, 48), 4.0 / 3.0 * PI * r.powi(3)),
        ("cylinder", cylinder([0.5, 0.5], 0.2, 0.6, 0.25, 96), PI * 0.25 * 0.25 * 0.6),
    ];
    println!("solid     cells  triangles  V_fill/V_facets-1  V_fill/V_exact-1  (V_facets/V_exact-1)");
    for (name, tris, exact) in solids {
        let file = tmp(&format!("{name}.stl"));
        write_binary(&file, &tris);
        let (surface, notes) = stl::read(&file, 1.0).unwrap();
        assert_eq!(notes.degenerate, 0);
        let facets = surface.volume();
        let area: f64 = surface
            .triangles
            .iter()
            .map(|t| {
                let (u, w) = ([0, 1, 2].map(|d| t[1][d] - t[0][d]), [0, 1, 2].map(|d| t[2][d] - t[0][d]));
                let c = [u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]];
                0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
            })
            .sum();
        let mut errors = Vec::new();
        for n in [16, 32, 64] {
            let mut sim = described(n, 1.0);
            sim.add_surface_region(0, &surface, 2.0, Thermo::Sie(1.0), [0.0; 3]).unwrap();
            let v = filled_volume(&sim, (1.0 / n as f64).powi(3));
            let (e_f, e_x) = (v / facets - 1.0, v / exact - 1.0);
            println!(
                "{name:<9} {n:>3}^3  {:>9}  {e_f:>+17.3e}  {e_x:>+16.3e}  ({:+.3e})",
                tris.len(),
                facets / exact - 1.0
            );
            // Sampling bound: with s samples per axis at sub-cell centres, the classification of
            // each sample is off only within h/(2s) of the surface, so |V_fill - V| <= A h/(2s).
            let bound = area * (1.0 / n as f64) / (2.0 * 4.0) / facets;
            assert!(e_f.abs() <= bound, "{name} {n}^3: error {e_f:.3e} above the sampling bound {bound:.3e}");
            errors.push(e_f.abs());
        }
        // a curved surface's sampling errors cancel on average: the sphere converges
        if name == "sphere" {
            assert!(errors[2] < errors[1] && errors[1] < errors[0], "{name}: no convergence {errors:?}");
        }
    }
}

#[test]
fn ascii_and_binary_stl_fill_the_same_cells() {
    let tris = sphere([0.5, 0.5, 0.5], 0.3, 16);
    let (a, b) = (tmp("s_ascii.stl"), tmp("s_bin.stl"));
    write_ascii(&a, &tris);
    write_binary(&b, &tris);
    let (sa, _) = stl::read(&a, 1.0).unwrap();
    let (sb, _) = stl::read(&b, 1.0).unwrap();
    assert_eq!(sa, sb);
    let mut sim = described(16, 1.0);
    sim.add_surface_region(0, &sa, 2.0, Thermo::Sie(1.0), [0.0; 3]).unwrap();
    sim.add_surface_region(0, &sb, 2.0, Thermo::Sie(1.0), [0.0; 3]).unwrap();
    assert_eq!(sim.regions[1].shape, sim.regions[2].shape);
}

#[test]
fn bad_stl_files_are_refused_or_warned() {
    let tris = sphere([0.5, 0.5, 0.5], 0.3, 12);
    // open: one triangle missing
    let open = tmp("open.stl");
    write_binary(&open, &tris[1..]);
    let e = stl::read(&open, 1.0).unwrap_err();
    assert!(e.message.contains("not closed"), "{e}");
    // a zero-area triangle is dropped and counted, the rest is still closed
    let mut with_degenerate = tris.clone();
    let p = tris[0][0];
    with_degenerate.push([p, p, tris[0][1]]);
    let deg = tmp("degenerate.stl");
    write_binary(&deg, &with_degenerate);
    let (_, notes) = stl::read(&deg, 1.0).unwrap();
    assert_eq!(notes.degenerate, 1);
    // a part drawn in mm read as metres misses the 1 m grid: refused, naming the scale
    let mm: Vec<Triangle> = tris.iter().map(|t| t.map(|v| v.map(|x| 1000.0 * x))).collect();
    let mm_file = tmp("mm.stl");
    write_binary(&mm_file, &mm);
    let (surface, _) = stl::read(&mm_file, 1.0).unwrap();
    let e = described(8, 1.0).add_surface_region(0, &surface, 2.0, Thermo::Sie(1.0), [0.0; 3]).unwrap_err();
    assert!(e.message.contains("scale"), "{e}");
    let (surface, _) = stl::read(&mm_file, 1e-3).unwrap();
    described(8, 1.0).add_surface_region(0, &surface, 2.0, Thermo::Sie(1.0), [0.0; 3]).unwrap();
    // not STL at all, empty, bad scale
    let junk = tmp("junk.stl");
    std::fs::write(&junk, "hello").unwrap();
    assert!(stl::read(&junk, 1.0).unwrap_err().message.contains("not an STL"));
    assert!(stl::read(&junk, -1.0).unwrap_err().message.contains("scale"));
}

/// Shock radius along the x axis: the outermost cell centre where the density exceeds 1.5
/// (ambient 1), interpolated.
fn shock_radius(sim: &Simulation, n: usize, h: f64) -> f64 {
    let rho = common::field(sim, "density");
    let row: Vec<f64> = (0..n).map(|i| rho[i]).collect();
    let i = (0..n - 1).rev().find(|&i| row[i] > 1.5).unwrap();
    let x0 = (i as f64 + 0.5) * h;
    x0 + (row[i] - 1.5) / (row[i] - row[i + 1]) * h
}

#[test]
fn stl_sphere_gives_the_sedov_result_of_the_analytic_sphere() {
    // a hot sphere (radius 0.15 m, sie 50 J/kg) in unit-density gas, as an octant with symmetry
    // planes: the blast from the STL sphere against the same blast from the analytic sphere
    let (n, l, r0) = (32, 1.2, 0.15);
    let h = l / n as f64;
    let stl_file = tmp("hot.stl");
    write_binary(&stl_file, &sphere([0.0, 0.0, 0.0], r0, 48));
    let (surface, _) = stl::read(&stl_file, 1.0).unwrap();
    let mut results = Vec::new();
    for use_stl in [false, true] {
        let mut sim = described(n, l);
        if use_stl {
            sim.add_surface_region(0, &surface, 1.0, Thermo::Sie(50.0), [0.0; 3]).unwrap();
        } else {
            sim.add_region(Region {
                material: 0,
                shape: Shape::Sphere { centre: [0.0; 3], radius: r0 },
                density: 1.0,
                thermo: Thermo::Sie(50.0),
                velocity: [0.0; 3],
            })
            .unwrap();
        }
        sim.initialize().unwrap();
        let e0 = sim.running("t").unwrap().initial.total_energy();
        sim.advance_to(0.12, |_, _| true).unwrap();
        results.push((e0, shock_radius(&sim, n, h)));
    }
    let ((e_a, r_a), (e_s, r_s)) = (results[0], results[1]);
    println!(
        "analytic sphere: E = {e_a:.6} J, shock radius {r_a:.5} m; STL sphere: E = {e_s:.6} J, shock radius {r_s:.5} m"
    );
    assert!(r_a > 3.0 * r0, "the blast must have travelled (shock at {r_a} m)");
    assert!((e_s / e_a - 1.0).abs() < 0.01, "energy {e_s} vs {e_a}");
    assert!((r_s / r_a - 1.0).abs() < 0.01, "shock radius {r_s} vs {r_a}");
}

#[test]
fn host_inside_function_fills_like_the_analytic_sphere() {
    let (c, r) = ([0.5, 0.5, 0.5], 0.3);
    let mut sim = described(24, 1.0);
    sim.add_function_region(
        0,
        |x| (0..3).map(|d| (x[d] - c[d]).powi(2)).sum::<f64>() <= r * r,
        2.0,
        Thermo::Sie(1.0),
        [0.0; 3],
    )
    .unwrap();
    let v = filled_volume(&sim, (1.0 / 24.0f64).powi(3));
    let exact = 4.0 / 3.0 * PI * r.powi(3);
    println!("inside-function sphere at 24^3: volume error {:+.3e}", v / exact - 1.0);
    assert!((v / exact - 1.0).abs() < 0.01);
}

#[test]
fn scene_stl_region_matches_the_api_fill() {
    let tris = sphere([0.5, 0.5, 0.5], 0.3, 16);
    let file = tmp("scene_part_mm.stl");
    let mm: Vec<Triangle> = tris.iter().map(|t| t.map(|v| v.map(|x| 1000.0 * x))).collect();
    write_binary(&file, &mm);
    let scene = format!(
        "[grid]\nx = {{ lo = 0.0, hi = 1.0, cells = 12 }}\ny = {{ lo = 0.0, hi = 1.0, cells = 12 }}\nz = {{ lo = 0.0, hi = 1.0, cells = 12 }}\n\
         [[materials]]\nname = \"gas\"\nmodel = \"ideal_gas\"\ngamma = 1.4\n\
         [[regions]]\nmaterial = \"gas\"\nshape = \"all\"\ndensity = 1.0\n\
         [[regions]]\nmaterial = \"gas\"\nshape = \"stl\"\nfile = \"{}\"\nscale = 0.001\ndensity = 2.0\n\
         [run]\nend_time = 1.0\n",
        file.file_name().unwrap().to_str().unwrap()
    );
    let scene_path = file.with_file_name("part.toml");
    let (sim, _) = cel3d::scene::parse(&scene, &scene_path).unwrap();
    let mut api = described(12, 1.0);
    let (surface, _) = stl::read(&file, 1e-3).unwrap();
    api.add_surface_region(0, &surface, 2.0, Thermo::Sie(0.0), [0.0; 3]).unwrap();
    assert_eq!(sim.regions[1].shape, api.regions[1].shape);
    // without the scale the part (in mm) misses the grid: refused with file, line and key
    let e = cel3d::scene::parse(&scene.replace("scale = 0.001\n", ""), &scene_path).err().unwrap();
    assert!(e.message.contains("part.toml:") && e.message.contains("scale"), "{e}");
}
