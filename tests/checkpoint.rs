//! Checkpoint/restart (issue 8): a run stopped at a checkpoint and restarted continues bit for
//! bit. The reference is the uninterrupted run itself, so the tolerance is zero: every state
//! array, the projectile, the controller, the history and the output list are compared as
//! bytes (the checkpoint encoding of the final state, with the wall-clock timers cleared, since
//! those are the only things that legitimately differ).

mod common;

use cel3d::checkpoint;
use cel3d::sim::Simulation;
use common::scene_sim;

/// Steps `n` cycles, uncapped, as the runner does between outputs.
fn steps(sim: &mut Simulation, n: u64) {
    for _ in 0..n {
        sim.step(f64::INFINITY).unwrap();
    }
}

/// The checkpoint bytes with the wall-clock timers zeroed.
fn state_bytes(sim: &mut Simulation) -> Vec<u8> {
    sim.wall_seconds = 0.0;
    sim.solver.as_mut().unwrap().timers = [0.0; cel3d::driver::KERNELS.len()];
    checkpoint::encode(sim).unwrap()
}

/// Uninterrupted `total` cycles against `first` cycles + checkpoint file + restart (with a
/// different thread count) + the rest.
fn restart_is_bitwise(scene: &str, cell: Option<f64>, first: u64, total: u64) -> Simulation {
    let load = || {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(scene);
        let (mut sim, _) = cel3d::scene::load_scaled(&path, cell).unwrap();
        sim.threads = 2;
        sim.initialize().unwrap();
        sim
    };
    let mut a = load();
    steps(&mut a, total);
    let mut b = load();
    steps(&mut b, first);
    let dir = std::env::temp_dir().join(format!("cel3d_ckpt_{}_{}", std::process::id(), first));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("checkpoint_test.cel3d");
    checkpoint::write(&b, &file).unwrap();
    drop(b);
    let mut c = checkpoint::read(&file, 1, 0).unwrap();
    assert_eq!(c.running("t").unwrap().cycle, first);
    steps(&mut c, total - first);
    let (sa, sc) = (state_bytes(&mut a), state_bytes(&mut c));
    assert_eq!(sa.len(), sc.len(), "{scene}: checkpoint sizes differ");
    let diff = sa.iter().zip(&sc).position(|(x, y)| x != y);
    assert!(diff.is_none(), "{scene}: restarted state differs from the uninterrupted one at byte {diff:?}");
    assert_eq!(cel3d::io::history_csv(&a.history), cel3d::io::history_csv(&c.history));
    std::fs::remove_dir_all(&dir).ok();
    a
}

#[test]
fn sedov_restart_is_bitwise() {
    restart_is_bitwise("scenes/verification/sedov.toml", None, 17, 40);
}

#[test]
fn taylor_bar_restart_is_bitwise() {
    restart_is_bitwise("scenes/validation/taylor_42crmo4.toml", None, 31, 80);
}

#[test]
fn forrestal_restart_is_bitwise() {
    // coarsest Forrestal scene (16 mm), past contact (HJC damage, projectile flight and filter)
    let a = restart_is_bitwise("scenes/forrestal2003/v378.6.toml", Some(0.016), 60, 120);
    let depth = a.running("t").unwrap().projectile.as_ref().unwrap().flight.depth_max;
    assert!(depth > 0.01, "the restart must happen after contact (depth {depth} m)");
}

#[test]
fn rebar_strike_restart_is_bitwise() {
    // the projectile-strikes-bar scene at 10 mm, restarted after the nose reached the bar
    // (particles, their start-of-step centres, the fill's work and the maxima are in the file)
    let a = restart_is_bitwise("scenes/rebar/projectile_strikes_bar.toml", Some(0.01), 240, 300);
    let moved = a.running("t").unwrap().rebar.as_ref().unwrap().max_displacement;
    assert!(moved > 1e-4, "the restart must happen after the bar is struck (bar moved {moved} m)");
}

#[test]
fn damaged_checkpoints_are_rejected() {
    let (mut sim, _) = scene_sim("scenes/verification/sedov.toml", 1, |s| s);
    steps(&mut sim, 3);
    let bytes = checkpoint::encode(&sim).unwrap();
    let dir = std::env::temp_dir().join(format!("cel3d_ckpt_bad_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let try_load = |name: &str, b: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, b).unwrap();
        let e = checkpoint::read(&p, 1, 0).err().unwrap_or_else(|| panic!("{name} was accepted"));
        assert_eq!(e.status, cel3d::error::Status::ErrIo, "{name}: {e}");
        e.message
    };
    let m = try_load("truncated", &bytes[..bytes.len() / 2]);
    assert!(m.contains("truncated"), "{m}");
    let m = try_load("empty", &[]);
    assert!(m.contains("shorter"), "{m}");
    let mut flipped = bytes.clone();
    let mid = flipped.len() / 3;
    flipped[mid] ^= 0x10;
    let m = try_load("flipped", &flipped);
    assert!(m.contains("checksum"), "{m}");
    let mut version = bytes.clone();
    version[8] = 99;
    let m = try_load("version", &version);
    assert!(m.contains("version 99"), "{m}");
    let m = try_load("foreign", b"HDF5 is not a checkpoint, but it is long enough to have a frame");
    assert!(m.contains("magic"), "{m}");
    let e = checkpoint::read(&dir.join("missing"), 1, 0).err().unwrap();
    assert_eq!(e.status, cel3d::error::Status::ErrIo);
    std::fs::remove_dir_all(&dir).ok();
}
