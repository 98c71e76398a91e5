//! Benchmark (not a test): cell-updates per second of the Sedov octant at 128^3 (override with
//! CEL_BENCH_CELLS) for a fixed number of cycles (CEL_BENCH_CYCLES, default 20), with 1 and 2
//! threads, median of 3 runs, and the share of time per kernel.
//!
//!     cargo bench --bench sedov

use cel3d::driver::KERNELS;
use cel3d::scene;
use std::path::Path;

fn run(cells: usize, cycles: u64, threads: usize) -> (f64, [f64; cel3d::driver::KERNELS.len()]) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/verification/sedov.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace("cells = 64", &format!("cells = {cells}"));
    let (mut sim, _) = scene::parse(&text, &path).unwrap();
    sim.threads = threads;
    sim.set_control("history_every", 1e9).unwrap();
    sim.initialize().unwrap();
    let t0 = std::time::Instant::now();
    for _ in 0..cycles {
        sim.step(f64::INFINITY).unwrap();
    }
    let wall = t0.elapsed().as_secs_f64();
    let timers = sim.running("bench").unwrap().timers;
    ((cells * cells * cells) as f64 * cycles as f64 / wall, timers)
}

fn main() {
    let cells: usize = std::env::var("CEL_BENCH_CELLS").ok().and_then(|v| v.parse().ok()).unwrap_or(128);
    let cycles: u64 = std::env::var("CEL_BENCH_CYCLES").ok().and_then(|v| v.parse().ok()).unwrap_or(20);
    println!("Sedov octant {cells}^3 = {} cells, {cycles} cycles per run, median of 3 runs", cells * cells * cells);
    let mut base = 0.0;
    for threads in [1usize, 2] {
        let mut runs: Vec<(f64, [f64; cel3d::driver::KERNELS.len()])> =
            (0..3).map(|_| run(cells, cycles, threads)).collect();
        runs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (rate, timers) = runs[1];
        if threads == 1 {
            base = rate;
        }
        let total: f64 = timers.iter().sum();
        println!(
            "threads {threads}: {:.3e} cell-updates/s ({:.3e} per thread), speed-up {:.2}x, runs {:?}",
            rate,
            rate / threads as f64,
            rate / base,
            runs.iter().map(|r| format!("{:.3e}", r.0)).collect::<Vec<_>>()
        );
        let shares: Vec<String> =
            KERNELS.iter().zip(timers).map(|(k, t)| format!("{k} {:.1}%", 100.0 * t / total)).collect();
        println!("  kernel share: {}", shares.join(", "));
    }
}
