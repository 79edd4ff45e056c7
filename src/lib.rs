//! vitrum: a Whitted ray tracer for realistic glass, with a CPU reference
//! tracer in f64.
//!
//! The data flows one way: a scene file becomes a validated [`Scene`], a
//! tracer turns it into an [`Image`], and the image is written or compared.
//!
//! ```no_run
//! use vitrum::{Scene, cpu};
//!
//! let scene = Scene::load("scenes/glass.toml")?;
//! let render = cpu::render(&scene, &cpu::CpuOptions::default())?;
//! render.image.save("glass.png")?;
//! # Ok::<(), vitrum::Error>(())
//! ```

pub mod accel;
pub mod cpu;
mod error;
// `gen` is a reserved word from edition 2024 on, hence the raw name.
pub mod r#gen;
pub mod gpu;
pub mod image;
pub mod io;
pub mod photon;
pub mod render;
pub mod scene;
pub mod shape;
pub mod tiles;

pub use error::Error;

/// The README's code, compiled as doc tests so its library example stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
pub use image::Image;
pub use render::{PixelData, Progress, RayCounts, Region, Render, Tick};
pub use scene::{Scene, SceneError};
