//! Seeded random testing of the scene parser and the C API (issue 8) on the stable toolchain:
//! the drivers of `cel3d::fuzzing` fed by a xorshift generator, deterministic for a seed. The
//! coverage-guided libFuzzer targets with the same drivers are in `fuzz/` (`cargo fuzz`).
//!
//!   cargo run --release --example fuzz -- scene  SECONDS [SEED]
//!   cargo run --release --example fuzz -- api    SECONDS [SEED]
//!
//! Prints executions, findings and the first message of each distinct finding; exit 1 if any.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use cel3d::fuzzing::{Rng, api_sequence, scene_case};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let target = args.get(1).map(String::as_str).unwrap_or("scene");
    let seconds: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10);
    let seed: u64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0x5eed);
    let mut rng = Rng(seed | 1);
    let dir = std::env::temp_dir().join(format!("cel3d_fuzz_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::panic::set_hook(Box::new(|_| {})); // findings are reported below, not as traces
    let t0 = Instant::now();
    let (mut runs, mut findings) = (0u64, 0u64);
    let mut distinct: BTreeMap<String, u64> = BTreeMap::new();
    while t0.elapsed() < Duration::from_secs(seconds) {
        let r = match target {
            "scene" => scene_case(&mut rng),
            "api" => api_sequence(&mut rng, &dir),
            other => {
                eprintln!("unknown target '{other}' (scene, api)");
                std::process::exit(2);
            }
        };
        runs += 1;
        if let Err(e) = r {
            findings += 1;
            let key: String = e.chars().take(160).collect();
            *distinct.entry(key).or_default() += 1;
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    println!(
        "fuzz {target}: {:.1} min, {runs} executions, {findings} findings ({} distinct), seed {seed}",
        t0.elapsed().as_secs_f64() / 60.0,
        distinct.len()
    );
    for (k, n) in &distinct {
        println!("  {n:>6} x {k}");
    }
    std::process::exit(i32::from(findings > 0));
}
