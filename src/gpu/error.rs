//! What can go wrong on the GPU path, each with what a user needs to act.

use std::path::PathBuf;

/// A failure of the GPU path.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter at all: nothing to render on.
    #[error("{}", super::NO_ADAPTER_HELP)]
    NoAdapter,
    /// `--adapter` matched none of the adapters.
    #[error("no adapter matches --adapter {choice:?}; adapters: {adapters}")]
    UnknownAdapter { choice: String, adapters: String },
    /// The render needs more of a device limit than the adapter offers.
    #[error(
        "adapter {adapter:?} cannot hold this render: it needs {limit} >= {needed} for {what}, \
         the adapter offers {offered} ({advice}, or use --backend cpu)"
    )]
    Limit {
        adapter: String,
        limit: &'static str,
        needed: u64,
        offered: u64,
        /// What needs it (the buffer or the dispatch).
        what: &'static str,
        /// What would make the render fit.
        advice: &'static str,
    },
    /// `--accel rayquery` on an adapter without ray queries.
    #[error(
        "adapter {adapter:?} does not offer ray queries (Vulkan's VK_KHR_ray_query and \
         VK_KHR_acceleration_structure), which --accel rayquery needs; use --accel auto or bvh"
    )]
    NoRayQuery { adapter: String },
    /// The adapter refused a device.
    #[error("cannot open a device on {adapter:?}: {message}")]
    Device { adapter: String, message: String },
    /// The composed shader did not compile; its source is kept for a bug
    /// report.
    #[error("the shader failed to compile: {message} (the composed WGSL is in {})", source_file.display())]
    Compile {
        message: String,
        source_file: PathBuf,
    },
    /// The device went away (a driver reset, a watchdog).
    #[error("the GPU device was lost ({reason}): {message}")]
    DeviceLost { reason: String, message: String },
    /// wgpu reported a validation or out-of-memory error.
    #[error("{0}")]
    Reported(String),
    /// Waiting for the GPU or mapping a buffer back failed.
    #[error("reading back from the GPU failed: {0}")]
    Readback(String),
}
