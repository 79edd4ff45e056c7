//! Whether a scene is within what the GPU's f32 can resolve.
//!
//! The GPU path works in f32 relative to the camera: a position at distance
//! D from the eye is known to about D * 2^-24, and a primary ray's direction
//! to about 2^-24 rad. An object much smaller than that at its distance
//! cannot be traced faithfully however the arithmetic is arranged (the
//! 1e-3 ball seen from 1e4 of the hard-case suite: an f32 step there is a
//! third of its radius). The CPU reference works in f64 and has no such limit.

use glam::DVec3;

use crate::scene::{Scene, Shape};

/// The smallest size / distance ratio the GPU path is trusted with: 2^-20, a
/// feature 16 f32 steps across at its distance from the camera. Every scene
/// of the hard-case suite and the GPU accuracy tests that the GPU renders
/// like the CPU is above 2^-16 (they pass with the threshold set there).
pub const MIN_RESOLVED_RATIO: f64 = 1.0 / (1u64 << 20) as f64;

/// An object too small for f32 at its distance from the camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Unresolved {
    /// Index into `scene.objects` (the scene file's order).
    pub object: usize,
    pub kind: &'static str,
    /// The object's smallest extent.
    pub size: f64,
    /// Its distance from the eye.
    pub distance: f64,
}

impl std::fmt::Display for Unresolved {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "objects[{}] ({}) is {:.3e} across at {:.3e} from the camera, finer than the GPU's f32 resolves there (ratio {:.1e} < {:.1e})",
            self.object,
            self.kind,
            self.size,
            self.distance,
            self.size / self.distance,
            MIN_RESOLVED_RATIO
        )
    }
}

/// The smallest extent of a shape and a point on it to measure the distance
/// to (its centre, or a triangle's centroid).
fn extent(shape: &Shape) -> (f64, DVec3) {
    match *shape {
        Shape::Triangle { ref vertices, .. } => crate::shape::triangle::extent(vertices),
        Shape::Ellipsoid { center, axes, .. } | Shape::Hyperboloid { center, axes, .. } => {
            crate::shape::quadric::extent(center, axes)
        }
        Shape::Disk {
            center,
            radius,
            inner_radius,
            ..
        } => crate::shape::disk::extent(center, radius, inner_radius),
        Shape::Cuboid { center, half, .. } => crate::shape::cuboid::extent(center, half),
        Shape::Cylinder {
            center,
            radius,
            height,
            rotation,
        } => crate::shape::cylinder::extent(center, radius, height, rotation),
        // The whole mesh's box: small triangles of a large mesh are a surface
        // f32 resolves as well as the mesh.
        Shape::Mesh { .. } | Shape::Instance { .. } => {
            let (lo, hi) = shape.bounds();
            ((hi - lo).min_element(), (lo + hi) / 2.0)
        }
    }
}

/// The first object (in scene order) the GPU's f32 cannot resolve, if any.
pub fn unresolved(scene: &Scene) -> Option<Unresolved> {
    let eye = scene.camera.eye;
    scene.objects.iter().enumerate().find_map(|(i, o)| {
        let (size, at) = extent(&o.shape);
        let distance = (at - eye).length();
        // A degenerate object (zero extent) is missed by both tracers alike.
        (size > 0.0 && size < MIN_RESOLVED_RATIO * distance).then(|| Unresolved {
            // As the scene file numbers it (a quad is two triangles here).
            object: scene.object_sources.get(i).copied().unwrap_or(i),
            kind: o.shape.kind_name(),
            size,
            distance,
        })
    })
}
