//! The GPU path: the scene encoded into storage buffers, a WGSL compute
//! tracer specialised per scene, tiled dispatch and readback through wgpu.

mod device;
mod encode;
pub mod layout;
pub mod lists;
mod precision;
mod render;
pub mod shader;

pub use device::{
    AdapterSummary, Gpu, NO_ADAPTER_HELP, Needs, adapters, select_adapter, summaries,
};
pub use encode::{Encoded, encode, object_order};
pub use precision::{MIN_RESOLVED_RATIO, Unresolved, unresolved};
pub use render::{DEFAULT_TILE, GpuOptions, GpuRenderer, MAX_SAMPLES_PER_DISPATCH, render};
pub use shader::Variant;
