//! Flattens a validated `Scene` into the `#[repr(C)]` structs of `layout`.
//! Positions are made relative to the camera in f64 before the cast to f32,
//! so a scene far from the origin keeps its precision on the GPU.

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DMat3, DVec3};

use super::layout::{
    GpuLight, GpuMaterial, GpuNode, GpuObject, GpuParams, GpuPrim, GpuTexture, INSTANCE, NONE,
};
use crate::accel::{Accel, GPU_LIST_MAX, SceneBvh};
use crate::scene::{Kind, Mesh, Scene, Shape, Texture, TextureKind};

/// The scene as GPU buffers (the tile fields of `params` are filled per dispatch).
#[derive(Clone, Debug)]
pub struct Encoded {
    pub params: GpuParams,
    pub objects: Vec<GpuObject>,
    /// The kind of each object record (what the unrolled lists emit a test
    /// for), in the records' order.
    pub kinds: Vec<Kind>,
    pub materials: Vec<GpuMaterial>,
    pub lights: Vec<GpuLight>,
    pub textures: Vec<GpuTexture>,
    pub texels: Vec<u32>,
    /// The BVH, when the scene is traced with one (else all empty).
    pub nodes: Vec<GpuNode>,
    pub prims: Vec<GpuPrim>,
    /// Mesh vertices, and their normals where a mesh is smooth (else empty).
    pub vertices: Vec<[f32; 4]>,
    pub normals: Vec<[f32; 4]>,
    /// Whether the scene is traced with the BVH.
    pub bvh: bool,
    /// Whether the meshes go to the driver's acceleration structure (ray
    /// queries): `prims` then holds every plain mesh's triangles in scene
    /// order, then each shared mesh's, and `nodes` is empty.
    pub ray_query: bool,
    /// With ray queries: each bottom-level structure's run of `prims`
    /// (first, count), the plain meshes' first where there are any.
    pub blas: Vec<[u32; 2]>,
    /// With ray queries: the top-level instances.
    pub placements: Vec<Placed>,
    /// The photon map (`shadows = "caustics"`), cell by cell, and where
    /// each cell starts; empty until the photon pass has run.
    pub photons: Vec<super::layout::GpuPhoton>,
    pub cells: Vec<u32>,
}

/// One top-level instance of the ray-query path: which of
/// [`Encoded::blas`], its 3x4 row-major transform (relative to the eye),
/// and the instance's object record (`NONE` for the plain meshes, whose
/// vertices are already placed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    pub blas: u32,
    pub transform: [f32; 12],
    pub object: u32,
}

fn v4(v: DVec3, w: f32) -> [f32; 4] {
    let v = v.as_vec3();
    [v.x, v.y, v.z, w]
}

/// The nearest f32 at or below `x`.
fn down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) > x { f.next_down() } else { f }
}

/// The nearest f32 at or above `x`.
fn up(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) < x { f.next_up() } else { f }
}

/// A box relative to the eye, widened for f32 rounding in the shader's slab
/// test and rounded outward.
fn gpu_box(lo: DVec3, hi: DVec3, eye: DVec3) -> ([f32; 3], [f32; 3]) {
    let (lo, hi) = (lo - eye, hi - eye);
    let pad = 1e-5 * ((hi - lo).max_element() + lo.abs().max(hi.abs()).max_element());
    let (lo, hi) = (lo - pad, hi + pad);
    (
        [down(lo.x), down(lo.y), down(lo.z)],
        [up(hi.x), up(hi.y), up(hi.z)],
    )
}

/// A rotation's columns as the `frame_*` fields, `frame_z.w` = 1 when it
/// is not the identity.
fn frame(g: &mut GpuObject, r: DMat3) {
    let rotated = if r == DMat3::IDENTITY { 0.0 } else { 1.0 };
    g.frame_x = v4(r.x_axis, 0.0);
    g.frame_y = v4(r.y_axis, 0.0);
    g.frame_z = v4(r.z_axis, rotated);
}

fn object(shape: &Shape, eye: DVec3) -> GpuObject {
    let mut g = GpuObject::default();
    frame(&mut g, DMat3::IDENTITY);
    match *shape {
        Shape::Triangle {
            ref vertices,
            ref uv,
        } => crate::shape::triangle::record(&mut g, vertices, uv, eye),
        Shape::Ellipsoid {
            center,
            axes,
            z_range,
            rotation,
        }
        | Shape::Hyperboloid {
            center,
            axes,
            z_range,
            rotation,
        } => {
            let hyperboloid = matches!(shape, Shape::Hyperboloid { .. });
            frame(&mut g, rotation);
            crate::shape::quadric::record(
                &mut g,
                center,
                axes,
                z_range,
                rotation,
                hyperboloid,
                eye,
            );
        }
        Shape::Mesh { ref mesh } => {
            // Barycentric uv, as a triangle without uv (docs/model.md §8);
            // `uv_c.z` is 1 when the vertices carry their own.
            g.uv_ab = [0.0, 0.0, 1.0, 0.0];
            g.uv_c = [0.0, 1.0, if mesh.uvs.is_some() { 1.0 } else { 0.0 }, 0.0];
            g.normal = [
                0.0,
                0.0,
                0.0,
                if mesh.normals.is_some() { 1.0 } else { 0.0 },
            ];
        }
        // An instance (intersect.wgsl, "Instances"): M's columns in the
        // frame, the eye-relative translation in `origin`, M^-1's columns
        // in `axis_u`, `axis_v`, `normal`; `uv_c.w` = 1 marks it. The
        // mesh's reach (`origin.w`) and `uv_ab.w` are set once per mesh
        // with the primitives.
        Shape::Instance {
            ref mesh,
            ref place,
        } => {
            let (m, t) = place.affine();
            let inv = m.inverse();
            g.frame_x = v4(m.x_axis, 0.0);
            g.frame_y = v4(m.y_axis, 0.0);
            g.frame_z = v4(m.z_axis, 0.0);
            g.origin = v4(t - eye, 0.0);
            g.axis_u = v4(inv.x_axis, 0.0);
            g.axis_v = v4(inv.y_axis, 0.0);
            let smooth = if mesh.normals.is_some() { 1.0 } else { 0.0 };
            g.normal = v4(inv.z_axis, smooth);
            g.uv_ab = [0.0, 0.0, 1.0, 0.0];
            g.uv_c = [0.0, 1.0, if mesh.uvs.is_some() { 1.0 } else { 0.0 }, 1.0];
        }
        Shape::Cuboid {
            center,
            half,
            rotation,
        } => {
            frame(&mut g, rotation);
            crate::shape::cuboid::record(&mut g, center, half, eye);
        }
        Shape::Cylinder {
            center,
            radius,
            height,
            rotation,
        } => {
            frame(&mut g, rotation);
            crate::shape::cylinder::record(&mut g, center, radius, height, eye);
        }
        Shape::Disk {
            center,
            radius,
            inner_radius,
            rotation,
        } => {
            frame(&mut g, rotation);
            crate::shape::disk::record(&mut g, center, radius, inner_radius, eye);
        }
    }
    g
}

/// The shader's object order: sorted by kind, unbounded hyperboloids first
/// among the hyperboloids, stable otherwise.
pub fn object_order(scene: &Scene) -> Vec<usize> {
    let mut order: Vec<usize> = (0..scene.objects.len()).collect();
    order.sort_by_key(|&i| {
        let s = &scene.objects[i].shape;
        let bounded = !matches!(s, Shape::Hyperboloid { .. }) || s.culling_box().is_some();
        (s.kind(), bounded)
    });
    order
}

/// The scene encoded with the BVH or the lists, as [`Accel::Auto`] picks.
pub fn encode(scene: &Scene) -> Encoded {
    encode_with(scene, Accel::Auto, &|_, _| {})
}

/// The scene encoded for the lists or the BVH, as `accel` says; `progress`
/// follows the BVH build.
pub fn encode_with(
    scene: &Scene,
    accel: Accel,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Encoded {
    let eye = scene.camera.eye;
    let medium = |m: Option<usize>| m.map_or(NONE, |m| m as u32);

    let order = object_order(scene);
    let mut slot_of = vec![0u32; order.len()];
    let mut first = [order.len() as u32; Kind::ALL.len()];
    let mut objects = Vec::with_capacity(order.len());
    let mut kinds = Vec::with_capacity(order.len());
    let mut num_unbounded = 0;
    for (slot, &i) in order.iter().enumerate() {
        slot_of[i] = slot as u32;
        let o = &scene.objects[i];
        let rank = o.shape.kind().code() as usize;
        first[rank] = first[rank].min(slot as u32);
        kinds.push(o.shape.kind());
        let mut g = object(&o.shape, eye);
        g.material = o.material as u32;
        g.outside = medium(o.outside);
        g.flip = if o.flip_normal { -1.0 } else { 1.0 };
        if let Some((lo, hi)) = o.shape.culling_box() {
            let (lo, hi) = gpu_box(lo, hi, eye);
            g.lo = [lo[0], lo[1], lo[2], 1.0];
            g.hi = [hi[0], hi[1], hi[2], 0.0];
        } else if matches!(o.shape, Shape::Hyperboloid { .. }) {
            num_unbounded += 1;
        }
        // The scene index ranks the object in a tie (docs/model.md §3.11);
        // f32 holds it exactly (MAX_OBJECTS is 2^20).
        g.hi[3] = i as f32;
        objects.push(g);
    }
    // A kind that is absent starts where the next present kind does.
    for k in (0..Kind::ALL.len() - 1).rev() {
        first[k] = first[k].min(first[k + 1]);
    }

    // The meshes' vertices, one run per mesh; normals beside them where a
    // mesh is smooth.
    let mut vertices = Vec::new();
    let mut normals = Vec::new();
    let any_smooth = scene.objects.iter().any(|o| {
        matches!(&o.shape, Shape::Mesh { mesh } | Shape::Instance { mesh, .. } if mesh.normals.is_some())
    });
    // A mesh's per-vertex uv travel in the `w` of its vertices (u) and
    // normals (v), so the normals are there when any mesh has uv.
    let any_uvs = scene.objects.iter().any(|o| {
        matches!(&o.shape, Shape::Mesh { mesh } | Shape::Instance { mesh, .. } if mesh.uvs.is_some())
    });
    let mut base = vec![0u32; scene.objects.len()];
    // A mesh's vertices (each moved by `shift`) with its uv in their w, and
    // its normals beside them where any mesh needs them.
    let mut push = |mesh: &Mesh, shift: DVec3| {
        let first = vertices.len() as u32;
        let uv = |k: usize| {
            mesh.uvs
                .as_ref()
                .map_or([0.0; 2], |uvs| uvs[k].as_vec2().to_array())
        };
        vertices.extend(
            mesh.positions
                .iter()
                .enumerate()
                .map(|(k, &p)| v4(p - shift, uv(k)[0])),
        );
        if any_smooth || any_uvs {
            match &mesh.normals {
                Some(ns) => normals.extend(ns.iter().enumerate().map(|(k, &n)| v4(n, uv(k)[1]))),
                None => {
                    normals.extend((0..mesh.positions.len()).map(|k| [0.0, 0.0, 0.0, uv(k)[1]]))
                }
            }
        }
        first
    };
    // A shared mesh's vertices once, in its own frame, by the mesh; a plain
    // mesh's placed, relative to the eye.
    let mut shared: HashMap<usize, u32> = HashMap::new();
    // Each shared mesh's reach, by the mesh.
    let mut reach: HashMap<usize, f32> = HashMap::new();
    // The shared meshes in the order of their first instance.
    let mut shared_meshes: Vec<&Arc<Mesh>> = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        match &o.shape {
            Shape::Instance { mesh, .. } => {
                let key = Arc::as_ptr(mesh) as usize;
                base[i] = match shared.get(&key) {
                    Some(&b) => b,
                    None => {
                        shared_meshes.push(mesh);
                        reach.insert(key, mesh.reach() as f32);
                        let b = push(mesh, DVec3::ZERO);
                        shared.insert(key, b);
                        b
                    }
                };
            }
            Shape::Mesh { mesh } => base[i] = push(mesh, eye),
            _ => {}
        }
    }

    // Triangle t of the mesh that is object i, by its vertices' indices in
    // the shared vertex buffer.
    let mesh_prim = |i: usize, t: [u32; 3]| GpuPrim {
        a: base[i] + t[0],
        b: base[i] + t[1],
        c: base[i] + t[2],
        object: slot_of[i],
    };
    // Without a mesh there is nothing to give the driver: the lists serve.
    let ray_query = accel == Accel::RayQuery && scene.has_mesh();
    let bvh = !ray_query && accel.use_bvh(scene, GPU_LIST_MAX);
    // A shared mesh's triangle, by its vertices' indices (the object field
    // is unused: the instance being walked is the object).
    let shared_prim = |m: &Arc<Mesh>, t: [u32; 3]| {
        let b = shared[&(Arc::as_ptr(m) as usize)];
        GpuPrim {
            a: b + t[0],
            b: b + t[1],
            c: b + t[2],
            object: NONE,
        }
    };
    // Where each shared mesh's triangles start in `prims`, by the mesh.
    let mut first_prim: HashMap<usize, u32> = HashMap::new();
    let mut blas = Vec::new();
    let mut placements = Vec::new();
    let (nodes, prims) = if ray_query {
        let mut prims = Vec::new();
        for (i, o) in scene.objects.iter().enumerate() {
            if let Shape::Mesh { mesh } = &o.shape {
                prims.extend(mesh.triangles.iter().map(|&t| mesh_prim(i, t)));
            }
        }
        if !prims.is_empty() {
            blas.push([0, prims.len() as u32]);
            placements.push(Placed {
                blas: 0,
                transform: [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
                object: NONE,
            });
        }
        let mut blas_of: HashMap<usize, u32> = HashMap::new();
        for m in &shared_meshes {
            let key = Arc::as_ptr(m) as usize;
            first_prim.insert(key, prims.len() as u32);
            blas_of.insert(key, blas.len() as u32);
            blas.push([prims.len() as u32, m.triangles.len() as u32]);
            prims.extend(m.triangles.iter().map(|&t| shared_prim(m, t)));
        }
        for (i, o) in scene.objects.iter().enumerate() {
            if let Shape::Instance { mesh, place } = &o.shape {
                let (m, t) = place.affine();
                let (m, t) = (m.as_mat3(), (t - eye).as_vec3());
                placements.push(Placed {
                    blas: blas_of[&(Arc::as_ptr(mesh) as usize)],
                    transform: [
                        m.x_axis.x, m.y_axis.x, m.z_axis.x, t.x, m.x_axis.y, m.y_axis.y,
                        m.z_axis.y, t.y, m.x_axis.z, m.y_axis.z, m.z_axis.z, t.z,
                    ],
                    object: slot_of[i],
                });
            }
        }
        (Vec::new(), prims)
    } else if bvh {
        let tree = SceneBvh::new(scene, progress);
        let nodes = tree
            .bvh
            .nodes
            .iter()
            .map(|n| {
                let (lo, hi) = gpu_box(n.lo, n.hi, eye);
                GpuNode {
                    lo,
                    offset: n.offset,
                    hi,
                    info: n.count | u32::from(n.axis) << 30,
                }
            })
            .collect();
        let mut nodes: Vec<GpuNode> = nodes;
        let mut prims: Vec<GpuPrim> = Vec::with_capacity(tree.prims.len());
        // Each shared mesh's own tree, in its frame, after the scene's:
        // its root by the mesh.
        let mut root: HashMap<usize, u32> = HashMap::new();
        let mut bottoms: Vec<(GpuNode, bool)> = Vec::new();
        let mut bottom_prims: Vec<GpuPrim> = Vec::new();
        let node_base = nodes.len() as u32;
        let prim_base = tree.prims.len() as u32;
        for m in &shared_meshes {
            let b = crate::accel::mesh_bvh(m);
            root.insert(Arc::as_ptr(m) as usize, node_base + bottoms.len() as u32);
            let (n0, p0) = (bottoms.len() as u32, bottom_prims.len() as u32);
            for n in &b.nodes {
                let (lo, hi) = gpu_box(n.lo, n.hi, DVec3::ZERO);
                let leaf = n.count > 0;
                let offset = if leaf { n.offset + p0 } else { n.offset + n0 };
                bottoms.push((
                    GpuNode {
                        lo,
                        offset,
                        hi,
                        info: n.count | u32::from(n.axis) << 30,
                    },
                    leaf,
                ));
            }
            bottom_prims.extend(
                b.order
                    .iter()
                    .map(|&k| shared_prim(m, m.triangles[k as usize])),
            );
        }
        for p in &tree.prims {
            prims.push(match &scene.objects[p.object as usize].shape {
                Shape::Mesh { mesh } => {
                    mesh_prim(p.object as usize, mesh.triangles[p.index as usize])
                }
                Shape::Instance { mesh, .. } => GpuPrim {
                    a: INSTANCE,
                    b: root[&(Arc::as_ptr(mesh) as usize)],
                    c: 0,
                    object: slot_of[p.object as usize],
                },
                _ => GpuPrim {
                    a: NONE,
                    b: 0,
                    c: 0,
                    object: slot_of[p.object as usize],
                },
            });
        }
        nodes.extend(bottoms.into_iter().map(|(mut n, leaf)| {
            if leaf {
                n.offset += prim_base;
            } else {
                n.offset += node_base;
            }
            n
        }));
        prims.extend(bottom_prims);
        (nodes, prims)
    } else {
        (Vec::new(), Vec::new())
    };

    let mut textures = Vec::new();
    let mut texels = Vec::new();
    let materials: Vec<GpuMaterial> = scene
        .materials
        .iter()
        .map(|m| {
            let texture = match &m.texture {
                None => NONE,
                Some(t) => {
                    let mut g = GpuTexture {
                        repeat: t.repeat().as_vec2().to_array(),
                        ..Default::default()
                    };
                    match t {
                        Texture::Checker { colors, .. } => {
                            g.kind = TextureKind::Checker.code();
                            g.color0 = v4(colors[0], 0.0);
                            g.color1 = v4(colors[1], 0.0);
                        }
                        Texture::Image { image, .. } => {
                            g.kind = TextureKind::Image.code();
                            g.width = image.width;
                            g.height = image.height;
                            g.offset = texels.len() as u32;
                            texels.extend(image.texels.iter().map(|t| {
                                u32::from(t[0]) | u32::from(t[1]) << 8 | u32::from(t[2]) << 16
                            }));
                        }
                    }
                    textures.push(g);
                    (textures.len() - 1) as u32
                }
            };
            let absorb = match m.absorption {
                Some(a) => v4(a.sigma(), 1.0),
                None => [0.0; 4],
            };
            let ior = m.ior.unwrap_or(0.0);
            let ior_rgb = match (m.abbe, m.ior_rgb()) {
                (Some(_), Some(n)) => v4(n, 1.0),
                _ => [ior as f32, ior as f32, ior as f32, 0.0],
            };
            GpuMaterial {
                color: v4(m.color, 0.0),
                absorb,
                ior_rgb,
                kd: m.kd as f32,
                ks: m.ks as f32,
                p: m.p as f32,
                ior: m.ior.unwrap_or(0.0) as f32,
                attenuation: m.attenuation.unwrap_or(0.0) as f32,
                texture,
                ..Default::default()
            }
        })
        .collect();

    // The environment's texels follow the textures', as f32 bit patterns.
    let (env_width, env_height, env_offset, env_rotate, env_intensity) = match &scene.environment {
        Some(env) => {
            let offset = texels.len() as u32;
            texels.extend(env.image.texels.iter().flat_map(|t| t.map(f32::to_bits)));
            (
                env.image.width,
                env.image.height,
                offset,
                env.rotate.to_radians() as f32,
                env.intensity as f32,
            )
        }
        None => (0, 0, 0, 0.0, 0.0),
    };

    let lights = scene
        .lights
        .iter()
        .map(|l| GpuLight {
            position: v4(l.position - eye, 0.0),
            intensity: v4(l.intensity, 0.0),
        })
        .collect();

    let r = &scene.render;
    let cam = &scene.camera;
    let params = GpuParams {
        forward: v4(cam.forward, 0.0),
        right: v4(cam.right, 0.0),
        up: v4(cam.up, 0.0),
        ambient: v4(scene.ambient, 0.0),
        background: v4(scene.background, 0.0),
        width: r.width,
        height: r.height,
        samples: r.samples,
        max_depth: r.max_depth,
        camera_medium: medium(cam.medium),
        num_lights: scene.lights.len() as u32,
        shadows: r.shadows.code(),
        num_objects: first[Kind::Mesh.code() as usize],
        first_ellipsoid: first[Kind::Ellipsoid.code() as usize],
        first_hyperboloid: first[Kind::Hyperboloid.code() as usize],
        first_disk: first[Kind::Disk.code() as usize],
        first_mesh: first[Kind::Mesh.code() as usize],
        first_cuboid: first[Kind::Cuboid.code() as usize],
        first_cylinder: first[Kind::Cylinder.code() as usize],
        num_nodes: nodes.len() as u32,
        num_unbounded: if bvh { num_unbounded } else { 0 },
        // Rounded up, not to nearest: a ray traced when its weight is at
        // least the cutoff must not be traced in f32 where f64 would not (a
        // cutoff just above 0.25 rounds to nearest onto 0.25 itself).
        cutoff: up(r.cutoff),
        exposure: r.exposure.exp2() as f32,
        tone: r.tone.code(),
        encoding: r.encoding.code(),
        env_width,
        env_height,
        env_offset,
        env_rotate,
        env_intensity,
        half_height: (cam.fov.to_radians() / 2.0).tan() as f32,
        aspect: (f64::from(r.width) / f64::from(r.height)) as f32,
        num_materials: materials.len() as u32,
        num_textures: textures.len() as u32,
        ..Default::default()
    };
    for (g, &i) in objects.iter_mut().zip(&order) {
        if let Shape::Instance { mesh, .. } = &scene.objects[i].shape {
            let key = Arc::as_ptr(mesh) as usize;
            g.origin[3] = reach[&key];
            // Where its mesh's triangles start (ray queries).
            if let Some(&first) = first_prim.get(&key) {
                g.uv_ab[3] = f32::from_bits(first);
            }
        }
        let m: &GpuMaterial = &materials[scene.objects[i].material];
        g.texture = m.texture;
        g.color = m.color;
        g.surface = [m.kd, m.ks, m.p, m.ior];
    }
    Encoded {
        params,
        objects,
        kinds,
        materials,
        lights,
        textures,
        texels,
        nodes,
        prims,
        vertices,
        normals,
        bvh,
        ray_query,
        blas,
        placements,
        photons: Vec::new(),
        cells: Vec::new(),
    }
}
