//! cel3d: a 3D coupled Eulerian-Lagrangian hydrocode (Ning, Meng, Ma & Xu, Int J Impact Eng
//! 2020) with a stable C ABI. The solver core (`mesh`, `fields`, `kernels`, `driver`, `sim`) is
//! independent of the C layer in `ffi`; the runner and the C API share `sim` and `scene`.
#![warn(missing_docs)]
// Conventions of this numerical code that clippy's defaults flag: `!(x > 0.0)` and `!(a && b)`
// are how the checks reject NaN together with out-of-range values (the "simpler" forms let NaN
// through or read worse); index loops over the three axes or over parallel arrays read as the
// formulas they implement; kernels take their fields as separate slices (structure of arrays).
#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    clippy::nonminimal_bool,
    clippy::needless_range_loop,
    clippy::too_many_arguments
)]

pub mod bench;
pub mod cavity;
pub mod checkpoint;
pub mod comm;
pub mod driver;
pub mod error;
pub mod exact;
pub mod ffi;
pub mod fields;
pub mod fuzzing;
pub mod hjc;
pub mod io;
pub mod kernels;
pub mod material_point;
pub mod materials;
pub mod mesh;
pub mod par;
pub mod presets;
pub mod projectile;
pub mod rebar;
pub mod regions;
pub mod scene;
pub mod sim;
pub mod simd;
pub mod stl;
pub mod verify;

/// Library version (from Cargo.toml).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The C header as generated from `src/ffi` by this build (the drift test compares it with the
/// committed `include/cel3d.h`).
#[doc(hidden)]
pub const GENERATED_HEADER: &str = include_str!(concat!(env!("OUT_DIR"), "/cel3d.h"));
