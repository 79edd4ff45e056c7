//! The GPU path: the scene encoded into storage buffers, a WGSL compute
//! tracer specialised per scene, tiled dispatch and readback through wgpu.

mod device;
mod encode;
mod error;
pub mod layout;
pub mod lists;
mod photon;
mod precision;
mod probe;
pub use probe::ProbeRay;
mod ray_query;
mod render;
mod setup;
pub mod shader;

pub use device::{
    AdapterSummary, ColdCompile, Gpu, NO_ADAPTER_HELP, Needs, adapters, check_limits,
    select_adapter, set_cold_compile_notice, summaries,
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

/// Whether the value of the `CI` variable says that CI is running, so a
/// missing GPU adapter must fail a GPU test instead of skipping it. CI
/// services set `CI=true` (GitLab, GitHub, Buildkite), some `CI=1` or a
/// name; so every non-empty value counts except the false ones (`false`,
/// `0`, `no`, `off`, any case): a typo fails towards running the GPU tests.
/// Unset or empty is not CI. (build.rs applies the same rule; a build script
/// cannot call the crate it builds.)
pub fn ci_requires_gpu(value: Option<&str>) -> bool {
    let Some(v) = value.map(str::trim) else {
        return false;
    };
    !v.is_empty()
        && !["false", "0", "no", "off"]
            .iter()
            .any(|f| v.eq_ignore_ascii_case(f))
}
