//! The hard cases: scenes built to break a ray tracer's numerics, each run on
//! the CPU reference (f64) and the GPU (f32; lavapipe in CI), each asserting
//! the failure it exists to catch (a leak, a NaN, a wrong branch, flicker, a
//! wrong pixel) and the CPU-vs-GPU agreement within a stated bound. The
//! figures each comparison prints (`FIGURES | case | ...`) are recorded in
//! `docs/accuracy.md`; every comparison leaves its images in `target/hard/`.
//!
//! Without a GPU adapter the CPU half of each case still runs and the GPU
//! half is skipped with a printed SKIP line (a failure when `CI=true`).
//!
//! Where the bounds come from: f32 against f64 moves smooth shading by a
//! level at most; a pixel whose ray grazes a silhouette, an edge or a
//! checker border may pick a different surface in one precision than in the
//! other, and then differs by the contrast between the two, more when a
//! glass body magnifies it. So each bound allows a small share of pixels
//! over 2/255 and a maximum set by the scene's largest contrast.

mod hard;
mod support;
