//! `cel3d bench`: fixed cases timed for a fixed number of cycles (docs/PERFORMANCE.md).
//!
//! Cases: `gas` (the CloverLeaf benchmark problem: ideal gas gamma 1.4 in [0, 10]^3 with
//! reflecting walls, density 0.2 and specific energy 1.0 except density 1.0 and energy 2.5 in
//! [0, 5] x [0, 2] x [0, 4]; 128^3 cells, 100 cycles), `solid` (the 3D Taylor bar of
//! scenes/validation), `concrete` (the coarsest Forrestal scene, 16 mm, with its projectile),
//! `void` (the concrete grid with every cell void), `rebar` (the reinforced slab of
//! scenes/rc-slab/v1500.toml, 20 mm, its 12,000 rebar particles, with particle-updates per
//! second) and `plain_slab` (the same grid and projectile without the bars: the particles' cost
//! is the difference). `quick` shrinks every case to a fraction of a second.
//! Alongside, the machine's memory bandwidth is measured in the same run with a STREAM-style
//! triad (a = b + s c over three arrays far larger than the caches), so that every case is also
//! given as effective bandwidth against it. Bytes counted per cell-update: every field array
//! the case allocates read once and written once per cycle, 2 x `fields::bytes_per_cell` - the
//! least traffic a cycle can make, so the effective bandwidth is a lower bound on the real one.
//! The repeats run in rounds (every case once per round), and the `concrete` / `gas` ratio is
//! given per round and as their median.

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

use crate::driver::KERNELS;
use crate::error::Result;
use crate::scene;

/// One timed case.
#[derive(Clone, Debug, serde::Serialize)]
pub struct CaseResult {
    /// Case name.
    pub name: String,
    /// Cells of the grid.
    pub cells: usize,
    /// Cycles timed.
    pub steps: u64,
    /// Wall seconds of the timed cycles (median of the repeats).
    pub wall_seconds: f64,
    /// Cell-updates per second, total.
    pub cell_updates_per_second: f64,
    /// Cell-updates per second per thread.
    pub cell_updates_per_second_per_thread: f64,
    /// Share of stepping time per kernel.
    pub kernel_share: std::collections::BTreeMap<String, f64>,
    /// Bytes of field storage per cell (padded box).
    pub bytes_per_cell: usize,
    /// Bytes counted per cell-update (2 x bytes_per_cell).
    pub bytes_per_cell_update: usize,
    /// Effective bandwidth, bytes/s (cell-updates/s x bytes per cell-update).
    pub effective_bandwidth_bytes_per_second: f64,
    /// Effective over measured triad bandwidth.
    pub fraction_of_triad_bandwidth: f64,
    /// Peak resident memory of the process after the case, bytes (Linux VmHWM; 0 elsewhere).
    pub peak_memory_bytes: u64,
    /// Threads.
    pub threads: usize,
    /// Repeats (the median is reported).
    pub repeats: usize,
    /// Wall seconds of every repeat.
    pub wall_seconds_each: Vec<f64>,
    /// Rebar particles (0 without rebar).
    pub particles: usize,
    /// Particle-updates per second of the rebar kernel (particles x steps / its time; 0
    /// without rebar).
    pub particle_updates_per_second: f64,
}

/// A case that was not run, and why.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Skipped {
    /// Case name.
    pub name: String,
    /// Why.
    pub reason: String,
}

/// The whole benchmark report.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    /// Crate version.
    pub version: String,
    /// Quick mode (sizes shrunk; the figures only show that the command works).
    pub quick: bool,
    /// Threads.
    pub threads: usize,
    /// Triad bandwidth (best of the repeats), bytes/s, with `threads` threads.
    pub triad_bytes_per_second: f64,
    /// Elements per triad array.
    pub triad_elements: usize,
    /// The timed cases.
    pub cases: Vec<CaseResult>,
    /// The `concrete` case's cell-updates per second over the `gas` case's, per round of the
    /// repeats (each round runs every case once, the two about a minute apart).
    pub concrete_to_gas_each: Vec<f64>,
    /// The median of `concrete_to_gas_each`.
    pub concrete_to_gas: f64,
    /// Cases not run.
    pub skipped: Vec<Skipped>,
}

const TAYLOR: &str = include_str!("../scenes/validation/taylor_42crmo4.toml");
const FORRESTAL: &str = include_str!("../scenes/forrestal2003/v378.6.toml");
const RC_SLAB: &str = include_str!("../scenes/rc-slab/v1500.toml");
const PLAIN_SLAB: &str = include_str!("../scenes/rc-slab/plain-v1500.toml");

fn gas_scene(n: usize) -> String {
    format!(
        r#"title = "CloverLeaf benchmark problem, {n}^3"
[grid]
x = {{ lo = 0.0, hi = 10.0, cells = {n} }}
y = {{ lo = 0.0, hi = 10.0, cells = {n} }}
z = {{ lo = 0.0, hi = 10.0, cells = {n} }}
[boundaries]
default = "symmetry"
[[materials]]
name = "gas"
model = "ideal_gas"
gamma = 1.4
[[regions]]
material = "gas"
shape = "all"
density = 0.2
sie = 1.0
[[regions]]
material = "gas"
shape = "box"
lo = [0.0, 0.0, 0.0]
hi = [5.0, 2.0, 4.0]
density = 1.0
sie = 2.5
[run]
end_time = 1.0e9
"#
    )
}

/// The Forrestal grid with every cell void: the concrete scene without its concrete, its
/// projectile and their tables.
fn void_scene() -> String {
    let mut out = String::new();
    let mut skip = false;
    for line in FORRESTAL.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            skip = !(t == "[grid]" || t == "[boundaries]" || t == "[run]");
        }
        if !skip {
            out.push_str(line);
            out.push('\n');
        }
    }
    out.push_str(
        "[[materials]]\nname = \"vacuum\"\nmodel = \"void\"\n[[regions]]\nmaterial = \"vacuum\"\nshape = \"all\"\n",
    );
    out
}

fn peak_memory() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<u64>().ok()).map(|kb| kb * 1024))
        })
        .unwrap_or(0)
}

/// STREAM-style triad a = b + s c with `threads` threads over `n` elements per array, best of
/// `repeats`: bytes/s counted as 24 bytes per element (two reads, one write), as STREAM does.
pub fn triad(n: usize, threads: usize, repeats: usize) -> f64 {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
    pool.install(|| {
        let mut a = vec![0.0f64; n];
        let b = vec![1.0f64; n];
        let c = vec![2.0f64; n];
        let chunk = n.div_ceil(threads * 4).max(1 << 12);
        let mut best = f64::INFINITY;
        for _ in 0..repeats {
            let t0 = Instant::now();
            a.par_chunks_mut(chunk).zip(b.par_chunks(chunk)).zip(c.par_chunks(chunk)).for_each(|((a, b), c)| {
                for ((x, y), z) in a.iter_mut().zip(b).zip(c) {
                    *x = y + 3.0 * z;
                }
            });
            best = best.min(t0.elapsed().as_secs_f64());
        }
        std::hint::black_box(&a);
        24.0 * n as f64 / best
    })
}

/// One timed run of a case.
struct Run {
    wall: f64,
    timers: [f64; KERNELS.len()],
    cells: usize,
    bytes: usize,
    particles: usize,
    peak_memory: u64,
}

/// A case as the benchmark runs it: scene text, optional cell size, cycles, step cap.
struct Case<'a> {
    name: &'a str,
    text: &'a str,
    cell: Option<f64>,
    steps: u64,
    cap: f64,
}

fn time_once(case: &Case, threads: usize) -> Result<Run> {
    let (mut sim, _) = scene::parse_scaled(case.text, Path::new("bench.toml"), case.cell)?;
    sim.threads = threads;
    sim.set_control("history_every", 1e9)?;
    sim.initialize()?;
    let t0 = Instant::now();
    for _ in 0..case.steps {
        sim.step(case.cap)?;
    }
    let wall = t0.elapsed().as_secs_f64();
    let solver = sim.running("bench")?;
    Ok(Run {
        wall,
        timers: solver.timers,
        cells: solver.grid.cells.iter().product(),
        bytes: crate::fields::bytes_per_cell(&sim.materials),
        particles: solver.rebar.as_ref().map_or(0, |r| r.total),
        peak_memory: peak_memory(),
    })
}

fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    sorted[sorted.len() / 2]
}

/// The case's figures from its runs (the median wall time; the kernel shares, particle rate and
/// peak memory of the last run).
fn summarise(case: &Case, runs: &[Run], threads: usize, triad_bw: f64) -> CaseResult {
    let last = runs.last().expect("a case runs at least once");
    let walls: Vec<f64> = runs.iter().map(|r| r.wall).collect();
    let (cells, steps, bytes, timers) = (last.cells, case.steps, last.bytes, last.timers);
    let wall = median(&walls);
    let rate = cells as f64 * steps as f64 / wall;
    let total: f64 = timers.iter().sum();
    let kernel_share =
        KERNELS.iter().zip(timers).map(|(k, t)| (k.to_string(), if total > 0.0 { t / total } else { 0.0 })).collect();
    // a cycle that ran no kernel (a grid of void: nothing to update) moves no field data
    let per_update = if total > 0.0 { 2 * bytes } else { 0 };
    let eff = rate * per_update as f64;
    let rebar_seconds = KERNELS.iter().position(|k| *k == "rebar").map_or(0.0, |i| timers[i]);
    let particles = last.particles;
    let particle_rate =
        if particles > 0 && rebar_seconds > 0.0 { particles as f64 * steps as f64 / rebar_seconds } else { 0.0 };
    CaseResult {
        name: case.name.to_string(),
        cells,
        steps,
        wall_seconds: wall,
        cell_updates_per_second: rate,
        cell_updates_per_second_per_thread: rate / threads as f64,
        kernel_share,
        bytes_per_cell: bytes,
        bytes_per_cell_update: per_update,
        effective_bandwidth_bytes_per_second: eff,
        fraction_of_triad_bandwidth: eff / triad_bw,
        peak_memory_bytes: last.peak_memory,
        threads,
        repeats: runs.len(),
        wall_seconds_each: walls,
        particles,
        particle_updates_per_second: particle_rate,
    }
}

/// Runs the benchmark: every case with `threads` threads (median of 5 repeats, run in rounds
/// over the cases; 1 in quick mode); `progress` is told each case's name and round before it
/// runs. Five, not three, since 2026-12-22: the 2-thread `concrete` repeats (3 s each on a
/// shared machine) spread by 30%, and a median of three could not tell 34% of the gas rate
/// from 37% (docs/PERFORMANCE.md).
pub fn run(quick: bool, threads: usize, mut progress: impl FnMut(&str)) -> Result<Report> {
    let threads = threads.max(1);
    let repeats = if quick { 1 } else { 5 };
    progress("triad");
    let triad_elements = if quick { 1 << 20 } else { 1 << 25 };
    let triad_bw = triad(triad_elements, threads, if quick { 3 } else { 10 });
    let gas_n = if quick { 16 } else { 128 };
    let (gas_steps, other_steps) = if quick { (5, 5) } else { (100, 200) };
    let void = void_scene();
    let gas = gas_scene(gas_n);
    // a grid of void has no stable step of its own: it is stepped at 1 us
    let inf = f64::INFINITY;
    let slab_cell = if quick { 0.08 } else { 0.02 };
    let cases = [
        Case { name: "gas", text: &gas, cell: None, steps: gas_steps, cap: inf },
        Case { name: "solid", text: TAYLOR, cell: None, steps: other_steps, cap: inf },
        Case { name: "concrete", text: FORRESTAL, cell: Some(0.016), steps: other_steps, cap: inf },
        Case { name: "void", text: &void, cell: Some(0.016), steps: other_steps, cap: 1e-6 },
        Case { name: "rebar", text: RC_SLAB, cell: Some(slab_cell), steps: other_steps, cap: inf },
        Case { name: "plain_slab", text: PLAIN_SLAB, cell: Some(slab_cell), steps: other_steps, cap: inf },
    ];
    // The repeats go in rounds over all the cases, so that each round's ratios between cases
    // (concrete against gas) are measured minutes apart at most, on a machine whose speed
    // drifts by more than the changes measured (docs/PERFORMANCE.md)
    let mut runs: Vec<Vec<Run>> = cases.iter().map(|_| Vec::new()).collect();
    for round in 0..repeats {
        for (case, case_runs) in cases.iter().zip(&mut runs) {
            progress(&format!("{} (round {} of {repeats})", case.name, round + 1));
            case_runs.push(time_once(case, threads)?);
        }
    }
    // cell-updates per second of the case named `name` in round `r`
    let rate = |name: &str, r: usize| {
        let c = cases.iter().position(|case| case.name == name).expect("a case of the list");
        (runs[c][r].cells as u64 * cases[c].steps) as f64 / runs[c][r].wall
    };
    let concrete_to_gas_each: Vec<f64> = (0..repeats).map(|r| rate("concrete", r) / rate("gas", r)).collect();
    let out = cases.iter().zip(&runs).map(|(case, r)| summarise(case, r, threads, triad_bw)).collect();
    Ok(Report {
        version: env!("CARGO_PKG_VERSION").to_string(),
        quick,
        threads,
        triad_bytes_per_second: triad_bw,
        triad_elements,
        cases: out,
        concrete_to_gas: median(&concrete_to_gas_each),
        concrete_to_gas_each,
        skipped: Vec::new(),
    })
}
