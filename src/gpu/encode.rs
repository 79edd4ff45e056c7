//! Flattens a validated `Scene` into the `#[repr(C)]` structs of `layout`.
//! Positions are made relative to the camera in f64 before the cast to f32,
//! so a scene far from the origin keeps its precision on the GPU.

use glam::DVec3;

use super::layout::{GpuLight, GpuMaterial, GpuObject, GpuParams, GpuTexture, NONE};
use crate::scene::{Kind, Scene, Shape, Texture, TextureKind};

/// The scene as GPU buffers (the tile fields of `params` are filled per dispatch).
#[derive(Clone, Debug)]
pub struct Encoded {
    pub params: GpuParams,
    pub objects: Vec<GpuObject>,
    pub materials: Vec<GpuMaterial>,
    pub lights: Vec<GpuLight>,
    pub textures: Vec<GpuTexture>,
    pub texels: Vec<u32>,
}

fn v4(v: DVec3, w: f32) -> [f32; 4] {
    let v = v.as_vec3();
    [v.x, v.y, v.z, w]
}

/// An f64 clip bound relative to the eye, kept finite for the shader.
fn bound(z: f64) -> f32 {
    (z as f32).clamp(-f32::MAX, f32::MAX)
}

fn object(shape: &Shape, eye: DVec3) -> GpuObject {
    let mut g = GpuObject::default();
    match *shape {
        Shape::Triangle { vertices: v, uv } => {
            let n = (v[1] - v[0]).cross(v[2] - v[0]).normalize();
            g.origin = v4(v[0] - eye, 0.0);
            g.axis_u = v4(v[1] - eye, 0.0);
            g.axis_v = v4(v[2] - eye, 0.0);
            g.normal = v4(n, 0.0);
            let uv = uv.map(|t| t.as_vec2());
            g.uv_ab = [uv[0].x, uv[0].y, uv[1].x, uv[1].y];
            g.uv_c = [uv[2].x, uv[2].y, 0.0, 0.0];
        }
        Shape::Ellipsoid {
            center,
            axes,
            z_range,
        }
        | Shape::Hyperboloid {
            center,
            axes,
            z_range,
        } => {
            let hyper = matches!(shape, Shape::Hyperboloid { .. });
            g.origin = v4(center - eye, 0.0);
            g.axis_u = v4(axes.recip(), 0.0);
            g.axis_v = [
                bound(z_range[0] - eye.z),
                bound(z_range[1] - eye.z),
                axes.z as f32,
                0.0,
            ];
            g.normal = [1.0, 1.0, if hyper { -1.0 } else { 1.0 }, 0.0];
        }
        Shape::Disk {
            center,
            radius,
            inner_radius,
        } => {
            g.origin = v4(center - eye, 0.0);
            g.axis_u = [
                (radius * radius) as f32,
                (inner_radius * inner_radius) as f32,
                radius as f32,
                0.0,
            ];
        }
    }
    g
}

/// The shader's object order: sorted by kind, stable within a kind.
pub fn object_order(scene: &Scene) -> Vec<usize> {
    let mut order: Vec<usize> = (0..scene.objects.len()).collect();
    order.sort_by_key(|&i| scene.objects[i].shape.kind());
    order
}

pub fn encode(scene: &Scene) -> Encoded {
    let eye = scene.camera.eye;
    let medium = |m: Option<usize>| m.map_or(NONE, |m| m as u32);

    let order = object_order(scene);
    let mut first = [order.len() as u32; Kind::ALL.len()];
    let mut objects = Vec::with_capacity(order.len());
    for (slot, &i) in order.iter().enumerate() {
        let o = &scene.objects[i];
        let rank = o.shape.kind().code() as usize;
        first[rank] = first[rank].min(slot as u32);
        let mut g = object(&o.shape, eye);
        g.material = o.material as u32;
        g.outside = medium(o.outside);
        g.flip = if o.flip_normal { -1.0 } else { 1.0 };
        if let Some((lo, hi)) = o.shape.culling_box() {
            // Widen the box for f32 rounding in the shader's slab test.
            let (lo, hi) = (lo - eye, hi - eye);
            let pad = 1e-5 * ((hi - lo).max_element() + lo.abs().max(hi.abs()).max_element());
            g.lo = v4(lo - pad, 1.0);
            g.hi = v4(hi + pad, 0.0);
        }
        objects.push(g);
    }
    // A kind that is absent starts where the next present kind does.
    for k in (0..3).rev() {
        first[k] = first[k].min(first[k + 1]);
    }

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
            GpuMaterial {
                color: v4(m.color, 0.0),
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
        num_objects: order.len() as u32,
        first_ellipsoid: first[Kind::Ellipsoid.code() as usize],
        first_hyperboloid: first[Kind::Hyperboloid.code() as usize],
        first_disk: first[Kind::Disk.code() as usize],
        cutoff: r.cutoff as f32,
        half_height: (cam.fov.to_radians() / 2.0).tan() as f32,
        aspect: (f64::from(r.width) / f64::from(r.height)) as f32,
        num_materials: materials.len() as u32,
        num_textures: textures.len() as u32,
        ..Default::default()
    };
    for (g, &i) in objects.iter_mut().zip(&order) {
        let m: &GpuMaterial = &materials[scene.objects[i].material];
        g.texture = m.texture;
        g.color = m.color;
        g.surface = [m.kd, m.ks, m.p, m.ior];
    }
    Encoded {
        params,
        objects,
        materials,
        lights,
        textures,
        texels,
    }
}
