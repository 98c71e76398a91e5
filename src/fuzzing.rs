//! Drivers for random-input testing (issue 8), shared by the `cargo fuzz` targets in `fuzz/`
//! (libFuzzer, coverage-guided) and the seeded stable-toolchain runner `examples/fuzz.rs`:
//!
//! * [`scene_text`]: parses a scene; one that parses is initialised under an 8 MiB memory
//!   budget and stepped up to 3 cycles. [`mutate`] makes hostile variants of shipped scenes.
//! * [`api_sequence`]: a sequence of C API calls on up to two handles driven by a [`Choices`]
//!   source, with NULL pointers, NaN/Inf, negative and huge numbers, wrong lengths, random
//!   names, checkpoints, restarts and steps.
//!
//! A finding is any panic (caught by the C boundary as `CEL_ERR_PANIC`, or escaping the
//! parser) or a status outside the documented set; the drivers return it as `Err`.
#![doc(hidden)]

use std::ffi::{CString, c_char};

use crate::ffi::describe::*;
use crate::ffi::field::*;
use crate::ffi::projectile::*;
use crate::ffi::sim::*;
use crate::ffi::{CEL_ERR_PANIC, cel_sim};

/// A source of decisions: random numbers or the bytes of a fuzzer input.
pub trait Choices {
    /// Next 64 raw bits.
    fn next(&mut self) -> u64;
    /// A value in 0..n.
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    /// One of `v`.
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T
    where
        Self: Sized,
    {
        &v[self.below(v.len())]
    }
    /// A number that is usually sensible and often hostile.
    fn num(&mut self) -> f64 {
        match self.below(12) {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1.0,
            3 => 0.0,
            4 => 1e300,
            5 => -1e-300,
            _ => (self.next() % 10_000) as f64 / 1000.0,
        }
    }
    /// A count or index, usually small, sometimes hostile.
    fn int(&mut self) -> i64 {
        match self.below(8) {
            0 => -1,
            1 => i64::MAX,
            2 => 0,
            _ => self.below(6) as i64,
        }
    }
}

/// xorshift64* random source.
pub struct Rng(pub u64);

impl Choices for Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
}

/// The bytes of a fuzzer input as decisions (zeros once exhausted).
pub struct Bytes<'a>(pub &'a [u8]);

impl Choices for Bytes<'_> {
    fn next(&mut self) -> u64 {
        let n = self.0.len().min(2);
        let mut v = 0u64;
        for &b in &self.0[..n] {
            v = (v << 8) | u64::from(b);
        }
        self.0 = &self.0[n..];
        v
    }
}

/// Shipped scenes the scene mutator starts from.
pub const SCENES: [&str; 9] = [
    include_str!("../scenes/verification/sod.toml"),
    include_str!("../scenes/verification/sedov.toml"),
    include_str!("../scenes/verification/noh.toml"),
    include_str!("../scenes/verification/elastic_wave.toml"),
    include_str!("../scenes/verification/hjc_plate_impact.toml"),
    include_str!("../scenes/validation/taylor_42crmo4.toml"),
    include_str!("../scenes/forrestal2003/v139.3.toml"),
    include_str!("../scenes/hard_cases/yaw5.toml"),
    include_str!("../scenes/hard_cases/unstable_cfl5.toml"),
];

/// A hostile variant of `text`: deleted, duplicated or swapped lines, values replaced by NaN,
/// inf, huge, negative, zero or wrong types, keys renamed, bytes changed, regions added.
pub fn mutate(rng: &mut impl Choices, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for _ in 0..1 + rng.below(4) {
        let n = lines.len().max(1);
        let i = rng.below(n);
        match rng.below(7) {
            0 if !lines.is_empty() => {
                lines.remove(i);
            }
            1 if !lines.is_empty() => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            2 if !lines.is_empty() => {
                // replace a value
                if let Some(p) = lines[i].find('=') {
                    let v = rng
                        .pick(&["nan", "inf", "-1.0", "0", "1e308", "\"x\"", "[]", "[1, 2]", "-5", "true", "{ a = 1 }"])
                        .to_string();
                    lines[i] = format!("{} {}", &lines[i][..=p], v);
                }
            }
            3 if !lines.is_empty() => {
                // rename a key
                if let Some(p) = lines[i].find('=') {
                    lines[i] = format!("zz{}", &lines[i][p.min(lines[i].len())..]);
                }
            }
            4 if !lines.is_empty() => {
                let mut b = lines[i].clone().into_bytes();
                if !b.is_empty() {
                    let j = rng.below(b.len());
                    b[j] = b[j].wrapping_add(1 + rng.below(3) as u8);
                }
                lines[i] = String::from_utf8_lossy(&b).into_owned();
            }
            5 => {
                let shape = rng.pick(&["all", "box", "sphere", "cylinder", "pyramid"]);
                lines.push(format!("[[regions]]\nmaterial = \"gas\"\nshape = \"{shape}\"\ndensity = {}", rng.num()));
            }
            _ => {
                let a = rng.below(n);
                let b = rng.below(n);
                if a < lines.len() && b < lines.len() {
                    lines.swap(a, b);
                }
            }
        }
    }
    lines.join("\n")
}

/// A mutated shipped scene through [`scene_text`].
pub fn scene_case(rng: &mut impl Choices) -> Result<(), String> {
    let base = SCENES[rng.below(SCENES.len())];
    scene_text(&mutate(rng, base))
}

/// Parses `text` as a scene; if it parses, initialises it (8 MiB budget) and steps it.
pub fn scene_text(text: &str) -> Result<(), String> {
    let r = std::panic::catch_unwind(|| {
        let path = std::path::Path::new("fuzz.toml");
        match crate::scene::parse(text, path) {
            Err(e) => {
                if e.message.is_empty() {
                    return Err("empty error message".to_string());
                }
                Ok(())
            }
            Ok((mut sim, _)) => {
                sim.threads = 1;
                sim.memory_limit = 8 << 20;
                if sim.initialize().is_ok() {
                    for _ in 0..3 {
                        if sim.step(f64::INFINITY).is_err() {
                            break;
                        }
                    }
                }
                Ok(())
            }
        }
    });
    match r {
        Ok(x) => x,
        Err(p) => Err(panic_text(&p)),
    }
}

/// The message of a caught panic.
pub fn panic_text(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<String>()
        .cloned()
        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "panic".into())
}

/// Statuses the header documents.
fn documented(st: i32) -> bool {
    (-13..=1).contains(&st)
}

/// One random sequence of C API calls; files (checkpoints, outputs) go to `dir`.
pub fn api_sequence<C: Choices>(rng: &mut C, dir: &std::path::Path) -> Result<(), String> {
    let mut sims: [*mut cel_sim; 2] = [std::ptr::null_mut(); 2];
    let names: Vec<CString> = ["gas", "void", "steel", "c", "density", "pressure", "velocity_x", "", "a b", "x"]
        .iter()
        .map(|s| CString::new(*s).unwrap())
        .collect();
    let presets: Vec<CString> =
        ["rebar-steel", "hjc-23mpa", "hjc-48mpa", "air", "nope"].iter().map(|s| CString::new(*s).unwrap()).collect();
    let kinds: Vec<CString> =
        ["symmetry", "outflow", "wall", "sticky"].iter().map(|s| CString::new(*s).unwrap()).collect();
    let controls: Vec<CString> =
        ["cfl", "cfl_unchecked", "hourglass", "dt_max", "history_every", "fill_samples", "warp"]
            .iter()
            .map(|s| CString::new(*s).unwrap())
            .collect();
    let ck = CString::new(dir.join("fuzz.cel3d").to_str().unwrap()).unwrap();
    let out = CString::new(dir.join("out").to_str().unwrap()).unwrap();
    let mut buf = vec![0.0f64; 300];
    let mut id = 0i32;
    let mut shape = [0i64; 3];
    let cfg =
        cel_config { struct_size: std::mem::size_of::<cel_config>() as i64, threads: 1, memory_limit_bytes: 64 << 20 };
    let mut found = None;
    // half the sequences start from a valid small description (so that running-state calls,
    // steps, checkpoints and restarts are reached), initialised or not
    if rng.below(2) == 0 {
        // SAFETY: valid pointers throughout.
        unsafe {
            cel_sim_create(&cfg, &mut sims[0]);
            for d in 0..3 {
                cel_grid_set_uniform(sims[0], d, 0.0, 1.0, 1 + rng.below(4) as i64);
            }
            cel_material_add_ideal_gas(sims[0], c"gas".as_ptr(), 1.4, &mut id);
            if rng.below(2) == 0 {
                cel_material_add_void(sims[0], c"void".as_ptr(), &mut id);
            }
            let lo = [0.0, 0.0, 0.0];
            let hi = [0.5, 1.0, 1.0];
            cel_region_fill_box(sims[0], 0, lo.as_ptr(), hi.as_ptr(), 1.0, 2.5, std::ptr::null());
            cel_region_fill_all(sims[0], 0, 0.125, 2.0, std::ptr::null());
            if rng.below(2) == 0 {
                cel_sim_initialize(sims[0]);
            }
        }
    }
    for _ in 0..1 + rng.below(40) {
        let h = rng.below(2);
        let s = if rng.below(10) == 0 { std::ptr::null_mut() } else { sims[h] };
        let name = |rng: &mut C| -> *const c_char {
            if rng.below(12) == 0 { std::ptr::null() } else { names[rng.below(names.len())].as_ptr() }
        };
        let arr = |rng: &mut C, b: &mut Vec<f64>| -> *const f64 {
            if rng.below(12) == 0 {
                return std::ptr::null();
            }
            for x in b.iter_mut().take(8) {
                *x = rng.num();
            }
            b.as_ptr()
        };
        let m = (rng.int() as i32).min(5);
        // SAFETY: every pointer is NULL or valid for what the header says the call reads/writes
        // (buf holds 300 doubles; lengths beyond that are only passed with NULL or as `len`
        // arguments the library must reject).
        let st = unsafe {
            match rng.below(26) {
                0 => {
                    cel_sim_destroy(&mut sims[h]);
                    cel_sim_create(&cfg, &mut sims[h])
                }
                1 => cel_grid_set_uniform(s, m, rng.num() - 1.0, rng.num(), rng.int().min(6)),
                2 => cel_grid_set_nodes(s, m, arr(rng, &mut buf), rng.int().min(8)),
                3 => cel_grid_set_graded(s, m, arr(rng, &mut buf), rng.int().min(2)),
                4 => cel_boundary_set(s, m, rng.int() as i32, kinds[rng.below(kinds.len())].as_ptr()),
                5 => cel_material_add_ideal_gas(s, name(rng), rng.num(), &mut id),
                6 => cel_material_add_void(s, name(rng), &mut id),
                7 => cel_material_add_preset(s, presets[rng.below(presets.len())].as_ptr(), name(rng), &mut id),
                8 => {
                    let mut p = [0.0; 20];
                    cel_hjc_preset_parameters(c"hjc-23mpa".as_ptr(), p.as_mut_ptr(), 20);
                    let k = rng.below(20);
                    p[k] = rng.num();
                    cel_material_add_hjc(s, name(rng), p.as_ptr(), if rng.below(5) == 0 { 19 } else { 20 }, &mut id)
                }
                9 => cel_material_set_elastic_plastic(s, m, rng.num() * 1e10, rng.num() * 1e8),
                10 => cel_material_set_priority(s, m, rng.int() as i32),
                11 => cel_region_fill_all(s, m, rng.num(), rng.num(), arr(rng, &mut buf)),
                12 => {
                    let lo = [0.0, 0.0, 0.0];
                    cel_region_fill_box(s, m, lo.as_ptr(), arr(rng, &mut buf), rng.num(), rng.num(), std::ptr::null())
                }
                13 => {
                    cel_region_fill_sphere(s, m, arr(rng, &mut buf), rng.num(), rng.num(), rng.num(), std::ptr::null())
                }
                14 => {
                    let n = rng.int().min(300);
                    cel_region_fill_fractions(s, m, arr(rng, &mut buf), n, rng.num(), rng.num(), std::ptr::null())
                }
                15 => cel_region_deposit_energy(s, arr(rng, &mut buf), rng.num(), rng.num()),
                16 => cel_sim_set_control(s, controls[rng.below(controls.len())].as_ptr(), rng.num()),
                17 | 18 => cel_sim_initialize(s),
                19 | 20 => cel_sim_step(s, std::ptr::null_mut()),
                21 => {
                    let n = rng.int().min(300);
                    cel_field_read(s, name(rng), buf.as_mut_ptr(), n)
                }
                22 => cel_field_shape(s, name(rng), shape.as_mut_ptr()),
                23 => cel_sim_checkpoint(s, ck.as_ptr()),
                24 => {
                    cel_sim_destroy(&mut sims[h]);
                    cel_sim_restart(ck.as_ptr(), &cfg, &mut sims[h])
                }
                _ => {
                    let tip = [0.5, 0.5, 0.1];
                    let ax = [0.0, 0.0, 1.0];
                    let v = arr(rng, &mut buf);
                    let st = cel_projectile_set(
                        s,
                        name(rng),
                        rng.num(),
                        rng.num() * 0.1,
                        rng.num(),
                        rng.num(),
                        tip.as_ptr(),
                        ax.as_ptr(),
                        v,
                    );
                    if rng.below(2) == 0 { cel_output_write(s, out.as_ptr()) } else { st }
                }
            }
        };
        if st == CEL_ERR_PANIC {
            // SAFETY: the thread's message string.
            let msg = unsafe { std::ffi::CStr::from_ptr(crate::ffi::cel_last_error()) }.to_string_lossy().into_owned();
            found = Some(format!("panic: {msg}"));
            break;
        }
        if !documented(st) {
            found = Some(format!("undocumented status {st}"));
            break;
        }
    }
    for s in &mut sims {
        // SAFETY: handles from cel_sim_create/restart or NULL.
        unsafe { cel_sim_destroy(s) };
    }
    found.map_or(Ok(()), Err)
}
