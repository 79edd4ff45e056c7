//! Ray–surface intersection in f64 (docs/model.md §3): watertight triangles, z-clipped
//! quadrics with the far-root rule, and disks, each behind a bounding box; and
//! where a ray spawned from a hit starts, from the hit point's error bound.
//! The walk over the BVH and the lists that every search goes through is in
//! `walk.rs`.

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DMat3, DVec2, DVec3};

use crate::accel::{Accel, CPU_LIST_MAX, SceneBvh};
use crate::scene::{Mesh, Placement, Scene, Shape};
use crate::shape::disk::{disk_basic, disk_interaction};
use crate::shape::quadric::{
    quadric_gradient, quadric_in_segment, quadric_interaction, quadric_roots, quadric_tolerance,
};
use crate::shape::triangle::{Sheared, shear_ray, triangle_interaction, triangle_near};
use crate::shape::{BoundedPoint, Frame, Ray, Span, cuboid, cylinder, gamma};

mod walk;
use walk::{Tree, hits_box, walk_tree};

/// The nearest hit of a ray: which object, where, and its outward normal.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    pub t: f64,
    pub object: usize,
    /// Outward unit normal, after `flip_normal`.
    pub n_out: DVec3,
    /// Barycentric (b, c) weights on a triangle; unused elsewhere.
    pub bary: DVec2,
    /// The triangle of a mesh, the face of a solid (its kind's code in
    /// crate::shape); 0 elsewhere.
    pub prim: u32,
    /// The shading normal: outward, unit, on `n_out`'s side; interpolated
    /// on a smooth mesh, `n_out` everywhere else (docs/model.md §3.10).
    pub n_shade: DVec3,
    /// The hit point with its error bound, refined per kind: from the
    /// barycentrics on a triangle, reprojected onto the surface on a
    /// quadric, in the plane on a disk. (The WGSL's `Hit` keeps only the
    /// point and the offset: a vec3 more per live hit costs registers in
    /// its trace loop.)
    pub point: BoundedPoint,
    /// How far a spawned ray's origin moves off the surface along `±n_out`:
    /// beyond `point`'s error (see [`Hit::spawn_point`]).
    pub offset: f64,
}

impl Hit {
    /// The origin of a ray that leaves the surface towards the side `towards`
    /// points to (`towards . n_out = 0` counts as the outward side): `p` moved
    /// along the geometric normal by `offset`.
    pub fn spawn_point(&self, towards: DVec3) -> DVec3 {
        let side = if towards.dot(self.n_out) < 0.0 {
            -1.0
        } else {
            1.0
        };
        self.point.p + (side * self.offset) * self.n_out
    }

    /// A ray from the hit in direction `dir`, starting on `dir`'s side.
    pub fn spawn_ray(&self, dir: DVec3) -> Ray {
        Ray {
            origin: self.spawn_point(dir),
            dir,
        }
    }

    /// A secondary ray from the hit and the medium it travels in, as
    /// pbrt-v4's `SpawnRay` (the WGSL's `spawn`). `n` is the normal facing
    /// the arriving ray, which travelled in `here`. A reflection (`across`
    /// false) leaves on `n`'s side and stays in `here`; a refraction leaves
    /// on the other side, into `beyond`.
    pub fn spawn(
        &self,
        n: DVec3,
        across: bool,
        dir: DVec3,
        here: Option<usize>,
        beyond: Option<usize>,
    ) -> (Ray, Option<usize>) {
        let side = if across { -n } else { n };
        let ray = Ray {
            origin: self.spawn_point(side),
            dir,
        };
        (ray, if across { beyond } else { here })
    }
}

/// Safety factor on the spawn offset. The bounds below are first-order (they
/// drop O(u^2) terms and the surface's curvature across the error box) and
/// the offset is itself computed in floating point; a factor 2 covers that
/// and leaves a factor 4 over the first failure measured (docs/accuracy.md,
/// "Spawn offsets").
pub const SPAWN_SAFETY: f64 = 2.0;

/// The spawn offset for a hit at `p` with componentwise error bound `err`
/// (after any refinement) and unit normal `n`: `dot(|n|, err)`, plus the
/// rounding of `p + offset n` itself (`u |p|` per component), plus `extra`,
/// a distance along `n` the next intersection test needs (its own rounding).
fn spawn_offset(n: DVec3, p: DVec3, err: DVec3, extra: f64) -> f64 {
    SPAWN_SAFETY * (n.abs().dot(err + gamma(1) * p.abs()) + extra)
}

/// A primitive's shape. A triangle is kept inline and its normal is made
/// when a ray hits it, so that a mesh's primitive is 96 bytes in the leaf
/// order the walk reads them (BENCHMARKS.md, "Meshes"); the rarer quadrics
/// and disks, with their frames and culling boxes, are boxed.
#[derive(Clone, Debug)]
enum Prim {
    /// Vertices as given, not edges: a vertex shared by two triangles is then
    /// the same number in both, which watertightness needs.
    Triangle {
        p: [DVec3; 3],
    },
    Quadric(Box<Quadric>),
    Disk(Box<Disk>),
    /// A convex solid, entered and left once by a line (crate::shape).
    Solid(Box<Solid>),
    /// A shared mesh, placed.
    Instance(Box<Instance>),
}

/// An instance of a shared mesh (docs/model.md §3.10, "Instances"): the
/// tree over the mesh's triangles in its own frame, walked by the ray mapped
/// into that frame; each triangle it lets through is tested in world space
/// on its vertices placed as a plain mesh stores them, so the hit is the
/// same to the bit.
#[derive(Clone, Debug)]
struct Instance {
    mesh: Arc<Mesh>,
    place: Arc<Placement>,
    bottom: Arc<Bottom>,
    /// `l = to_local (p - origin)`: the placement undone, for the box
    /// tests only.
    to_local: DMat3,
    origin: DVec3,
    /// The placed vertices' box.
    bounds: (DVec3, DVec3),
}

/// The tree over one shared mesh's triangles, in the mesh's frame.
#[derive(Debug)]
struct Bottom {
    tree: Tree,
    /// The triangles in the tree's leaf order.
    order: Vec<u32>,
    /// The mesh's [`Mesh::reach`].
    reach: f64,
}

impl Bottom {
    fn new(mesh: &Mesh) -> Self {
        let bvh = crate::accel::mesh_bvh(mesh);
        Self {
            tree: Tree::new(&bvh.nodes),
            order: bvh.order,
            reach: mesh.reach(),
        }
    }
}

/// The trees of a scene's shared meshes, one per mesh.
type Bottoms = HashMap<usize, Arc<Bottom>>;

fn bottoms(scene: &Scene) -> Bottoms {
    let mut out = Bottoms::new();
    for o in &scene.objects {
        if let Shape::Instance { mesh, .. } = &o.shape {
            out.entry(Arc::as_ptr(mesh) as usize)
                .or_insert_with(|| Arc::new(Bottom::new(mesh)));
        }
    }
    out
}

impl Instance {
    /// Calls `visit(k, vertices, t_max)` for every triangle `k` whose box
    /// the ray may meet before `t_max`, with its placed vertices; `visit`
    /// may shrink `t_max` and returns `false` to stop, as then does this.
    #[inline]
    fn walk(
        &self,
        ray: &Ray,
        t_max: &mut f64,
        visit: &mut impl FnMut(u32, &[DVec3; 3], &mut f64) -> bool,
    ) -> bool {
        let local = Ray {
            origin: self.to_local * (ray.origin - self.origin),
            dir: self.to_local * ray.dir,
        };
        // The same line in the mesh's frame, with the same parameter t. The
        // mapping rounds by a few ulps of the coordinates involved; boxes
        // grown by a billionth of them cull nothing the exact mapping would
        // keep (the triangles themselves are tested in world space).
        let pad = 1e-9 * (local.origin.abs().max_element() + self.bottom.reach);
        let inv = local.dir.recip();
        walk_tree::<true>(
            &self.bottom.tree,
            &local,
            inv,
            pad,
            t_max,
            &mut |slot, t_max| {
                let k = self.bottom.order[slot];
                visit(k, &self.place.vertices(&self.mesh, k as usize), t_max)
            },
        )
    }
}

/// `sign` is `(1, 1, 1)` for an ellipsoid, `(1, 1, -1)` for a hyperboloid.
#[derive(Clone, Copy, Debug)]
struct Quadric {
    center: DVec3,
    inv_axes: DVec3,
    sign: DVec3,
    z_range: [f64; 2],
    frame: Frame,
    /// The padded culling box, if the surface is bounded.
    bounds: Option<(DVec3, DVec3)>,
}

#[derive(Clone, Copy, Debug)]
struct Disk {
    center: DVec3,
    r2: f64,
    inner2: f64,
    frame: Frame,
    bounds: Option<(DVec3, DVec3)>,
}

/// A box or a cylinder, intersected in its own frame by its kind's file.
#[derive(Clone, Copy, Debug)]
struct Solid {
    form: Form,
    center: DVec3,
    frame: Frame,
    bounds: Option<(DVec3, DVec3)>,
}

#[derive(Clone, Copy, Debug)]
enum Form {
    Cuboid { half: DVec3 },
    Cylinder { radius: f64, height: f64 },
}

impl Form {
    #[inline]
    fn basic(&self, local: &Ray) -> Option<Span> {
        match *self {
            Form::Cuboid { half } => cuboid::cuboid_basic(half, local),
            Form::Cylinder { radius, height } => cylinder::cylinder_basic(radius, height, local),
        }
    }

    fn normal(&self, face: u32, l: DVec3) -> DVec3 {
        match *self {
            Form::Cuboid { .. } => cuboid::cuboid_normal(face),
            Form::Cylinder { .. } => cylinder::cylinder_normal(face, l),
        }
    }

    fn tolerance(&self, local: &Ray, t: f64, face: u32, rel: f64) -> f64 {
        match *self {
            Form::Cuboid { half } => cuboid::cuboid_tolerance(half, local, t, face, rel),
            Form::Cylinder { height, .. } => {
                cylinder::cylinder_tolerance(height, local, t, face, rel)
            }
        }
    }

    fn interaction(&self, local: &Ray, t: f64, face: u32) -> (DVec3, DVec3, f64) {
        match *self {
            Form::Cuboid { half } => cuboid::cuboid_interaction(half, local, t, face),
            Form::Cylinder { radius, height } => {
                cylinder::cylinder_interaction(radius, height, local, t, face)
            }
        }
    }
}

/// A surface prepared for intersection: its primitive, bounding box and
/// where it came from.
#[derive(Clone, Debug)]
struct Prepared {
    prim: Prim,
    flip: f64,
    /// The scene object, and for a mesh which triangle.
    object: u32,
    index: u32,
    /// Whether its material is opaque: an opaque surface wins a tie
    /// (docs/model.md §3.11).
    opaque: bool,
}

/// The scene's surfaces in a form made for fast intersection, with the
/// BVH over them when the scene takes one (docs/gpu.md, "BVH").
#[derive(Clone, Debug)]
pub struct Geometry {
    /// Every surface, in the tree's leaf order when there is a tree.
    prims: Vec<Prepared>,
    /// The tree; `None` for the lists.
    tree: Option<Tree>,
    /// Surfaces tested on every ray: all of them without a tree, the
    /// unbounded ones with one.
    always: Vec<u32>,
    /// Per object: its mesh, for smooth normals.
    meshes: Vec<Option<Arc<Mesh>>>,
}

fn prepare(scene: &Scene, bottoms: &Bottoms, object: u32, index: u32) -> Prepared {
    let o = &scene.objects[object as usize];
    let opaque = scene.materials[o.material].ior.is_none();
    let flip = if o.flip_normal { -1.0 } else { 1.0 };
    let bounds = o.shape.culling_box();
    let prim = match o.shape {
        Shape::Triangle { vertices: v, .. } => Prim::Triangle { p: v },
        Shape::Mesh { ref mesh } => Prim::Triangle {
            p: mesh.vertices(index as usize),
        },
        Shape::Instance {
            ref mesh,
            ref place,
        } => {
            let (m, origin) = place.affine();
            Prim::Instance(Box::new(Instance {
                mesh: mesh.clone(),
                place: place.clone(),
                bottom: bottoms[&(Arc::as_ptr(mesh) as usize)].clone(),
                to_local: m.inverse(),
                origin,
                bounds: (place.lo, place.hi),
            }))
        }
        Shape::Ellipsoid {
            center,
            axes,
            z_range,
            rotation,
        } => Prim::Quadric(Box::new(Quadric {
            center,
            inv_axes: axes.recip(),
            sign: DVec3::ONE,
            z_range,
            frame: Frame::new(rotation),
            bounds,
        })),
        Shape::Hyperboloid {
            center,
            axes,
            z_range,
            rotation,
        } => Prim::Quadric(Box::new(Quadric {
            center,
            inv_axes: axes.recip(),
            sign: DVec3::new(1.0, 1.0, -1.0),
            z_range,
            frame: Frame::new(rotation),
            bounds,
        })),
        Shape::Disk {
            center,
            radius,
            inner_radius,
            rotation,
        } => Prim::Disk(Box::new(Disk {
            center,
            r2: radius * radius,
            inner2: inner_radius * inner_radius,
            frame: Frame::new(rotation),
            bounds,
        })),
        Shape::Cuboid {
            center,
            half,
            rotation,
        } => Prim::Solid(Box::new(Solid {
            form: Form::Cuboid { half },
            center,
            frame: Frame::new(rotation),
            bounds,
        })),
        Shape::Cylinder {
            center,
            radius,
            height,
            rotation,
        } => Prim::Solid(Box::new(Solid {
            form: Form::Cylinder { radius, height },
            center,
            frame: Frame::new(rotation),
            bounds,
        })),
    };
    Prepared {
        prim,
        flip,
        object,
        index,
        opaque,
    }
}

impl Prepared {
    /// The culling box tested before the surface (none for a triangle:
    /// its test is as cheap).
    #[inline]
    fn culling(&self) -> Option<(DVec3, DVec3)> {
        match &self.prim {
            Prim::Triangle { .. } => None,
            Prim::Quadric(q) => q.bounds,
            Prim::Disk(d) => d.bounds,
            Prim::Solid(s) => s.bounds,
            Prim::Instance(i) => Some(i.bounds),
        }
    }

    /// Calls `f(t, tol, n_out, bary)` for every crossing with `0 < t < t_max`,
    /// nearest first; `tol` bounds the error of `t` (the tie window of
    /// docs/model.md §3.11) and `bary` holds a triangle's three barycentric
    /// weights. With `slack` a crossing is taken up to `t_max + tol` (the
    /// nearest search, which must see a crossing that ties with its best so
    /// far). `f` returns `false` to stop.
    #[inline]
    fn crossings(
        &self,
        ray: &Ray,
        sh: &Sheared,
        t_max: f64,
        slack: bool,
        f: &mut impl FnMut(f64, f64, DVec3, DVec3) -> bool,
    ) {
        match &self.prim {
            Prim::Triangle { p } => {
                if let Some((t, b, tol)) = triangle_near(p, ray, sh, t_max, slack) {
                    let n = self.flip * (p[1] - p[0]).cross(p[2] - p[0]).normalize();
                    f(t, tol, n, b);
                }
            }
            // Every crossing of every triangle (the crossings search; the
            // nearest one walks an instance itself, see Geometry::nearest).
            Prim::Instance(inst) => {
                let mut limit = t_max;
                inst.walk(ray, &mut limit, &mut |_, p, _| match triangle_near(
                    p, ray, sh, t_max, slack,
                ) {
                    Some((t, b, tol)) => {
                        let n = self.flip * (p[1] - p[0]).cross(p[2] - p[0]).normalize();
                        f(t, tol, n, b)
                    }
                    None => true,
                });
            }
            Prim::Quadric(q) => {
                let Quadric {
                    center,
                    inv_axes,
                    sign,
                    z_range,
                    frame,
                    ..
                } = **q;
                // In the quadric's own frame, relative to its centre.
                let local = frame.ray(ray, center);
                // The quadric's crossings, nearest first (a double root once).
                let Some((t0, t1)) = quadric_roots(DVec3::ZERO, inv_axes, sign, &local) else {
                    return;
                };
                for (k, t) in [t0, t1].into_iter().enumerate() {
                    if k == 1 && t1 == t0 {
                        break;
                    }
                    let tol = quadric_tolerance(t);
                    let limit = if slack { t_max + tol } else { t_max };
                    let p = ray.at(t);
                    if !quadric_in_segment(t, frame.clip_z(p), z_range, limit) {
                        continue;
                    }
                    let n = match frame.rotation {
                        None => quadric_gradient(p - center, inv_axes, sign),
                        Some(_) => frame.to_world(quadric_gradient(local.at(t), inv_axes, sign)),
                    };
                    if !f(t, tol, self.flip * n.normalize(), DVec3::ZERO) {
                        return;
                    }
                }
            }
            Prim::Disk(d) => {
                let Disk {
                    center,
                    r2,
                    inner2,
                    frame,
                    ..
                } = **d;
                let hit = match frame.rotation {
                    None => disk_basic(center, r2, inner2, ray, t_max, slack),
                    Some(_) => disk_basic(
                        DVec3::ZERO,
                        r2,
                        inner2,
                        &frame.ray(ray, center),
                        t_max,
                        slack,
                    ),
                };
                if let Some((t, tol)) = hit {
                    f(t, tol, self.flip * frame.to_world(DVec3::Z), DVec3::ZERO);
                }
            }
            Prim::Solid(s) => {
                let local = s.frame.ray(ray, s.center);
                let Some(span) = s.form.basic(&local) else {
                    return;
                };
                let rel = (ray.origin - s.center).abs().element_sum();
                // Entering, then leaving; the face travels in the weights' x.
                for k in 0..2 {
                    let (t, face) = (span.t[k], span.face[k]);
                    let tol = s.form.tolerance(&local, t, face, rel);
                    let limit = if slack { t_max + tol } else { t_max };
                    if !(t > 0.0 && t < limit) {
                        continue;
                    }
                    let n = s.frame.to_world(s.form.normal(face, local.at(t)));
                    if !f(t, tol, self.flip * n, DVec3::new(face as f64, 0.0, 0.0)) {
                        return;
                    }
                }
            }
        }
    }

    /// The interaction step (the WGSL's `interaction`): the hit of `ray` at
    /// `t` found by `crossings` (normal `n`, weights `b`), with its point
    /// refined by the kind's interaction function and that point's spawn
    /// offset.
    /// `sub` is an instance's triangle.
    fn interaction(
        &self,
        ray: &Ray,
        t: f64,
        n: DVec3,
        b: DVec3,
        sub: u32,
        mesh: Option<&Mesh>,
    ) -> Hit {
        let (point, n, extra) = match &self.prim {
            Prim::Triangle { p: v } => (triangle_interaction(v, b), n, 0.0),
            Prim::Instance(inst) => (
                triangle_interaction(&inst.place.vertices(&inst.mesh, sub as usize), b),
                n,
                0.0,
            ),
            Prim::Quadric(q) => {
                quadric_interaction(q.center, q.inv_axes, q.sign, &q.frame, self.flip, ray, t, n)
            }
            Prim::Disk(d) => match d.frame.rotation {
                None => (disk_interaction(d.center, ray, t), n, 0.0),
                Some(_) => {
                    let mut l = d.frame.ray(ray, d.center).at(t);
                    l.z = 0.0;
                    (d.frame.world_point(d.center, l, DVec3::ZERO), n, 0.0)
                }
            },
            Prim::Solid(s) => {
                let face = b.x as u32;
                let local = s.frame.ray(ray, s.center);
                let (l, err, extra) = s.form.interaction(&local, t, face);
                let n = self.flip * s.frame.to_world(s.form.normal(face, l));
                (s.frame.world_point(s.center, l, err), n, extra)
            }
        };
        let offset = spawn_offset(n, point.p, point.err, extra);
        let n_shade = match &self.prim {
            Prim::Instance(inst) if inst.mesh.normals.is_some() => {
                let tri = inst.mesh.triangles[sub as usize];
                smooth_normal(tri.map(|i| inst.place.normal(&inst.mesh, i)), b, n)
            }
            _ => match mesh.and_then(|m| m.normals.as_ref().map(|ns| (m, ns))) {
                Some((m, ns)) => smooth_normal(
                    m.triangles[self.index as usize].map(|i| ns[i as usize]),
                    b,
                    n,
                ),
                None => n,
            },
        };
        let prim = match &self.prim {
            Prim::Solid(_) => b.x as u32,
            Prim::Instance(_) => sub,
            _ => self.index,
        };
        Hit {
            t,
            object: self.object as usize,
            n_out: n,
            bary: DVec2::new(b.y, b.z),
            prim,
            n_shade,
            point,
            offset,
        }
    }
}

/// A smooth mesh's shading normal at barycentric weights `b`: the vertex
/// normals interpolated, normalised, and turned to the side of the
/// geometric normal `n` (after `flip_normal`), so that a file whose normals
/// disagree with its winding shades the way its winding says
/// (docs/model.md §3.10). `n` itself where the interpolation vanishes.
fn smooth_normal(ns: [DVec3; 3], b: DVec3, n: DVec3) -> DVec3 {
    let s = b.x * ns[0] + b.y * ns[1] + b.z * ns[2];
    match s.try_normalize() {
        Some(s) if s.dot(n) < 0.0 => -s,
        Some(s) => s,
        None => n,
    }
}

/// A crossing the nearest search holds: prim `k` at `t` (within `tol`), its
/// normal and weights, and its rank in a tie: opaque before transparent,
/// then the lower object index.
struct Candidate {
    k: usize,
    /// An instance's triangle.
    sub: u32,
    t: f64,
    tol: f64,
    n: DVec3,
    b: DVec3,
    rank: (bool, u32),
}

impl Candidate {
    /// Whether this crossing replaces `best`: in a tie of two objects by
    /// rank, otherwise by distance (so the triangles of one mesh keep the
    /// first found at an exact tie). Two flat crossings tie when their
    /// distances lie within the sum of their bounds; a quadric's (bound 0)
    /// only at exactly the same distance.
    #[inline]
    fn beats(&self, best: &Candidate) -> bool {
        let window = if self.tol > 0.0 && best.tol > 0.0 {
            self.tol + best.tol
        } else {
            0.0
        };
        if self.rank != best.rank && (self.t - best.t).abs() <= window {
            self.rank < best.rank
        } else {
            self.t < best.t
        }
    }
}

impl Geometry {
    /// The scene prepared, with a BVH where [`Accel::Auto`] picks one.
    pub fn new(scene: &Scene) -> Self {
        Self::with_accel(scene, Accel::Auto)
    }

    /// The scene prepared for the lists or the BVH, as `accel` says.
    pub fn with_accel(scene: &Scene, accel: Accel) -> Self {
        Self::build(scene, accel, &|_, _| {})
    }

    /// As [`Geometry::with_accel`], telling `progress` how the BVH build goes
    /// (primitives placed, total).
    pub fn build(scene: &Scene, accel: Accel, progress: &(dyn Fn(usize, usize) + Sync)) -> Self {
        let meshes = scene
            .objects
            .iter()
            .map(|o| match &o.shape {
                Shape::Mesh { mesh } => Some(mesh.clone()),
                _ => None,
            })
            .collect();
        let bottoms = bottoms(scene);
        if !accel.use_bvh(scene, CPU_LIST_MAX) {
            let prims: Vec<Prepared> = scene
                .objects
                .iter()
                .enumerate()
                .map(|(i, _)| prepare(scene, &bottoms, i as u32, 0))
                .collect();
            return Self {
                always: (0..prims.len() as u32).collect(),
                prims,
                tree: None,
                meshes,
            };
        }
        let tree = SceneBvh::new(scene, progress);
        use rayon::prelude::*;
        let mut prims: Vec<Prepared> = tree
            .prims
            .par_iter()
            .map(|p| prepare(scene, &bottoms, p.object, p.index))
            .collect();
        let first = prims.len() as u32;
        prims.extend(
            tree.unbounded
                .iter()
                .map(|&i| prepare(scene, &bottoms, i, 0)),
        );
        Self {
            always: (first..prims.len() as u32).collect(),
            prims,
            tree: Some(Tree::new(&tree.bvh.nodes)),
            meshes,
        }
    }

    /// Whether the BVH serves this geometry.
    pub fn has_bvh(&self) -> bool {
        self.tree.is_some()
    }

    /// The padded bounding box of object `i` (of a scene traced with the
    /// lists), if it has a finite one worth testing.
    pub fn bounds(&self, i: usize) -> Option<(DVec3, DVec3)> {
        let o = &self.prims[i];
        o.culling()
    }

    /// The nearest hit with `t > 0`. Two crossings whose distances lie
    /// within each other's error bounds are a tie, which the opaque surface
    /// wins, then the lower object index (docs/model.md §3.11); the WGSL's
    /// `try_*` functions decide the same way. The walk's nearest mode (the
    /// WGSL's `search_after`).
    pub fn nearest(&self, ray: &Ray) -> Option<Hit> {
        let inv = ray.dir.recip();
        let sh = shear_ray(ray.dir);
        let mut best: Option<Candidate> = None;
        self.bvh_walk(ray, inv, f64::INFINITY, &mut |i, t_max| {
            let o = &self.prims[i];
            if let Some((lo, hi)) = o.culling()
                && !hits_box(lo, hi, ray, inv, *t_max)
            {
                return true;
            }
            let rank = (!o.opaque, o.object);
            // A crossing offered as the nearest; `sub` is an instance's
            // triangle.
            let mut offer = |sub, t, tol, n, b, t_max: &mut f64| {
                let c = Candidate {
                    k: i,
                    sub,
                    t,
                    tol,
                    n,
                    b,
                    rank,
                };
                if best.as_ref().is_none_or(|b| c.beats(b)) {
                    // The walk goes on up to where a tie is still possible:
                    // a surface that coincides with this one meets the ray
                    // within this crossing's own bound.
                    *t_max = t + tol;
                    best = Some(c);
                }
            };
            if let Prim::Instance(inst) = &o.prim {
                // Each triangle as a mesh's own primitive would be offered.
                inst.walk(ray, t_max, &mut |sub, p, t_max| {
                    if let Some((t, b, tol)) = triangle_near(p, ray, &sh, *t_max, true) {
                        let n = o.flip * (p[1] - p[0]).cross(p[2] - p[0]).normalize();
                        offer(sub, t, tol, n, b, t_max);
                    }
                    true
                });
                return true;
            }
            o.crossings(ray, &sh, *t_max, true, &mut |t, tol, n, b| {
                offer(0, t, tol, n, b, t_max);
                false
            });
            true
        });
        best.map(|c| {
            let o = &self.prims[c.k];
            o.interaction(
                ray,
                c.t,
                c.n,
                c.b,
                c.sub,
                self.meshes[o.object as usize].as_deref(),
            )
        })
    }

    /// Whether anything at all lies in `(0, t_max)` along the ray: the
    /// walk's any-hit mode, for solid shadows (the WGSL's `blocked`).
    pub fn blocked(&self, ray: &Ray, t_max: f64) -> bool {
        let mut found = false;
        self.all_crossings(ray, t_max, |_, _, _| {
            found = true;
            false
        });
        found
    }

    /// Calls `f(t, object, n_out)` for every crossing in `(0, t_max)`, in no
    /// particular order; `f` returns `false` to stop the search: the walk's
    /// crossings mode, for realistic shadows (the WGSL's
    /// `collect_crossings`).
    pub fn all_crossings(
        &self,
        ray: &Ray,
        t_max: f64,
        mut f: impl FnMut(f64, usize, DVec3) -> bool,
    ) {
        let inv = ray.dir.recip();
        let sh = shear_ray(ray.dir);
        self.bvh_walk(ray, inv, t_max, &mut |i, _| {
            let o = &self.prims[i];
            if let Some((lo, hi)) = o.culling()
                && !hits_box(lo, hi, ray, inv, t_max)
            {
                return true;
            }
            let mut go = true;
            o.crossings(ray, &sh, t_max, false, &mut |t, _, n, _| {
                go = f(t, o.object as usize, n);
                go
            });
            go
        });
    }
}
