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

pub mod cpu;
mod error;
pub mod gpu;
pub mod image;
pub mod scene;

pub use error::Error;
pub use image::Image;
pub use scene::{Scene, SceneError};
