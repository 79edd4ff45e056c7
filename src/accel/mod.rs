//! The bounding volume hierarchy both tracers traverse (docs/gpu.md, "BVH"):
//! which surfaces are its primitives, the binned-SAH build, and the choice
//! between it and the plain object lists.

mod build;

use glam::DVec3;

pub use build::{Bvh, MAX_DEPTH, MAX_LEAF, Node, build};

use crate::scene::{Mesh, Scene, Shape};

/// How the tracers find what a ray meets.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Accel {
    /// The BVH where the scene is large enough to gain from it (see
    /// [`Accel::resolve`]).
    #[default]
    Auto,
    /// Always the BVH (an unbounded quadric is still tested on every ray).
    Bvh,
    /// Every object tested for every ray (refused for a scene with meshes).
    List,
    /// The GPU hands the meshes' triangles to the driver's acceleration
    /// structure (Vulkan ray queries) and tests the other objects in its
    /// lists; the CPU, which has no such hardware, takes the BVH.
    RayQuery,
}

/// Objects up to which the lists stay at least as fast as the BVH, per
/// backend (BENCHMARKS.md, "Crossover"): on the CPU the tree already wins
/// at 4 glass spheres; on the GPU the unrolled lists win up to their limit
/// of 64 objects and the loops that serve larger scenes lose to the tree.
/// The GPU's limit is defined here and `gpu::lists` unrolls up to it, so
/// the choice of structure depends on no backend (gpu reads accel, never
/// the reverse).
pub const CPU_LIST_MAX: usize = 3;
pub const GPU_LIST_MAX: usize = 64;

impl Accel {
    pub const NAMES: [&'static str; 4] = ["auto", "bvh", "list", "rayquery"];

    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "auto" => Some(Accel::Auto),
            "bvh" => Some(Accel::Bvh),
            "list" => Some(Accel::List),
            "rayquery" => Some(Accel::RayQuery),
            _ => None,
        }
    }

    /// Whether a scene is traced with the BVH, for a backend whose lists
    /// win up to `list_max` primitives. A mesh always takes the BVH.
    pub fn use_bvh(self, scene: &Scene, list_max: usize) -> bool {
        let has_mesh = scene.has_mesh();
        match self {
            Accel::Bvh | Accel::RayQuery => true,
            Accel::List => has_mesh,
            Accel::Auto => has_mesh || scene.objects.len() > list_max,
        }
    }
}

/// One primitive of the BVH: an object, and for a mesh which triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Prim {
    pub object: u32,
    /// The triangle of a mesh; 0 for any other object.
    pub index: u32,
}

/// A scene's primitives and the tree over them.
#[derive(Clone, Debug)]
pub struct SceneBvh {
    pub bvh: Bvh,
    /// The primitives in the tree's leaf order.
    pub prims: Vec<Prim>,
    /// Objects without a finite box (unclipped hyperboloids), tested on
    /// every ray beside the tree.
    pub unbounded: Vec<u32>,
}

/// The box a primitive is filed under: a triangle's own box, a quadric's or
/// a disk's culling box (padded for rounding: docs/model.md §3).
fn prim_box(scene: &Scene, p: Prim) -> (DVec3, DVec3) {
    match &scene.objects[p.object as usize].shape {
        Shape::Mesh { mesh } => triangle_box(mesh, p.index as usize),
        s @ (Shape::Triangle { .. } | Shape::Instance { .. }) => s.bounds(),
        s => s
            .culling_box()
            .expect("only bounded objects are primitives"),
    }
}

/// Triangle `k` of `mesh`'s box.
fn triangle_box(mesh: &Mesh, k: usize) -> (DVec3, DVec3) {
    let v = mesh.vertices(k);
    (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
}

/// The tree over a shared mesh's triangles in the mesh's own frame (each
/// backend's bottom level under its instances: docs/gpu.md, "Instances").
pub fn mesh_bvh(mesh: &Mesh) -> Bvh {
    use rayon::prelude::*;
    let boxes: Vec<(DVec3, DVec3)> = (0..mesh.triangles.len())
        .into_par_iter()
        .map(|k| triangle_box(mesh, k))
        .collect();
    build(&boxes, &|_, _| {})
}

impl SceneBvh {
    /// Builds the tree over every bounded surface of `scene`; `progress`
    /// is told the primitives placed so far (see [`build`]).
    pub fn new(scene: &Scene, progress: &(dyn Fn(usize, usize) + Sync)) -> Self {
        let mut prims = Vec::new();
        let mut unbounded = Vec::new();
        for (i, o) in scene.objects.iter().enumerate() {
            let object = i as u32;
            match &o.shape {
                Shape::Mesh { mesh } => prims
                    .extend((0..mesh.triangles.len() as u32).map(|index| Prim { object, index })),
                // One primitive; its own tree is over its mesh.
                Shape::Instance { .. } => prims.push(Prim { object, index: 0 }),
                s if matches!(s, Shape::Triangle { .. }) || s.culling_box().is_some() => {
                    prims.push(Prim { object, index: 0 })
                }
                _ => unbounded.push(object),
            }
        }
        use rayon::prelude::*;
        let boxes: Vec<(DVec3, DVec3)> = prims.par_iter().map(|&p| prim_box(scene, p)).collect();
        let bvh = build(&boxes, progress);
        let prims = bvh.order.iter().map(|&k| prims[k as usize]).collect();
        Self {
            bvh,
            prims,
            unbounded,
        }
    }
}
