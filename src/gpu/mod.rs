//! The GPU path: the scene encoded into storage buffers, a WGSL compute
//! tracer specialised per scene, tiled dispatch and readback through wgpu.

mod device;
mod encode;
mod error;
pub mod layout;
pub mod lists;
mod precision;
mod probe;
pub use probe::ProbeRay;
mod render;
mod setup;
pub mod shader;

pub use device::{
    AdapterSummary, ColdCompile, Gpu, NO_ADAPTER_HELP, Needs, adapters, select_adapter,
    set_cold_compile_notice, summaries,
};
pub use encode::{Encoded, encode, object_order};
pub use error::GpuError;
pub use lists::MAX_LIST_OBJECTS;
pub use precision::{MIN_RESOLVED_RATIO, Unresolved, unresolved};
pub use render::{
    DEFAULT_TILE, GpuOptions, GpuRenderer, HARDWARE_MAX_SAMPLES_PER_DISPATCH, HARDWARE_TILE,
    MAX_SAMPLES_PER_DISPATCH, render, tile_defaults,
};
pub use setup::scene_source;
pub use shader::Variant;
