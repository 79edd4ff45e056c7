//! Meshes made here for the tracer to load: glassware turned from a profile
//! about the z axis and a geodesic sphere, each a closed, consistently wound
//! (counter-clockwise seen from outside) 2-manifold triangle mesh at about
//! the triangle count asked for, written as Wavefront OBJ; and the studio
//! environment's texels ([`studio`]).
//!
//! The dependency runs one way, scene -> gen: the scene loader calls this
//! module for `generate = "..."` meshes and the studio environment and turns
//! what it returns (a [`Mesh`], texels) into scene types; nothing here reads
//! `crate::scene`, so `vitrum gen` and the tests use it without a scene.
//!
//! ```
//! use vitrum::r#gen::{Model, generate, write_obj};
//!
//! let mesh = generate(Model::Wineglass, 2000);
//! let mut obj = Vec::new();
//! write_obj(&mesh, &mut obj)?;
//! assert!((1800..=2200).contains(&mesh.triangles.len()));
//! # Ok::<(), std::io::Error>(())
//! ```

mod geodesic;
mod obj;
mod profile;
mod revolution;
mod shapes;
pub mod studio;

use glam::{DVec2, DVec3};

pub use obj::write_obj;
pub use shapes::{LIQUID_GAP, liquid_level, wineglass_cavity_radius};

/// The most triangles a mesh may have (20 million: about 1 GB of OBJ).
pub const MAX_TRIANGLES: usize = 20_000_000;

/// The meshes `vitrum gen` makes (a model, so as not to be confused with
/// `scene::Shape`, the kinds of surface a scene's objects are).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Model {
    /// Foot, stem and an ellipsoidal bowl, 2.6 tall.
    Wineglass,
    /// A straight cup with a thick bottom, 2 tall.
    Tumbler,
    /// Body, shoulder, neck and lip, hollow and open at the mouth.
    Bottle,
    /// What fills the wineglass's bowl to 60 % of its depth, 0.002 inside
    /// its walls.
    Liquid,
    /// An icosphere of radius 1 at the origin: 20 k^2 triangles.
    Geodesic,
}

impl Model {
    pub const ALL: [Model; 5] = [
        Model::Wineglass,
        Model::Tumbler,
        Model::Bottle,
        Model::Liquid,
        Model::Geodesic,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Model::Wineglass => "wineglass",
            Model::Tumbler => "tumbler",
            Model::Bottle => "bottle",
            Model::Liquid => "liquid",
            Model::Geodesic => "geodesic",
        }
    }

    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }

    /// The profile a surface of revolution turns; None for the sphere.
    fn profile(self) -> Option<profile::Profile> {
        match self {
            Model::Wineglass => Some(shapes::wineglass()),
            Model::Tumbler => Some(shapes::tumbler()),
            Model::Bottle => Some(shapes::bottle()),
            Model::Liquid => Some(shapes::liquid()),
            Model::Geodesic => None,
        }
    }
}

impl std::fmt::Display for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An indexed triangle mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// What it is, for the file's header.
    pub model: Model,
    pub positions: Vec<DVec3>,
    /// Vertex indices, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// The fewest triangles `model` is made with: 20 for the sphere; for the
/// glassware, 8 segments around and enough profile points that each
/// rounded edge bends at most 45 degrees between two.
pub fn min_triangles(model: Model) -> usize {
    match model.profile() {
        Some(p) => revolution::min_triangles(&p),
        None => 20,
    }
}

/// The points `(r, z)` that `generate(model, triangles)` turns about the z
/// axis, from the bottom pole up the outside and back to the axis; None for
/// the sphere.
pub fn profile(model: Model, triangles: usize) -> Option<Vec<DVec2>> {
    let p = model.profile()?;
    let (_, intervals) = revolution::plan(&p, clamp(model, triangles));
    Some(p.sample(intervals))
}

fn clamp(model: Model, triangles: usize) -> usize {
    triangles.clamp(min_triangles(model), MAX_TRIANGLES)
}

/// `model` with about `triangles` triangles (clamped to
/// [`min_triangles`]..=[`MAX_TRIANGLES`]). The glassware comes within a
/// few percent of the count; the sphere has the nearest `20 k^2`.
pub fn generate(model: Model, triangles: usize) -> Mesh {
    let triangles = clamp(model, triangles);
    let (positions, triangles) = match model.profile() {
        Some(p) => {
            let (segments, intervals) = revolution::plan(&p, triangles);
            revolution::revolve(&p.sample(intervals), segments)
        }
        None => geodesic::geodesic(geodesic::frequency(triangles)),
    };
    Mesh {
        model,
        positions,
        triangles,
    }
}
