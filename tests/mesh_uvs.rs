//! Meshes whose vertices carry texture coordinates (a glTF mesh's
//! `TEXCOORD_0`; docs/model.md §8.6): the texture follows the vertices' uv
//! on both backends, exactly as on the same quad made of triangle objects.

mod support;

use std::sync::Arc;

use glam::DVec2;
use support::cli::TempDir;
use support::gpu::{compare, gpu_available};
use support::known::render;
use vitrum::scene::Shape;

/// A checkered square seen at an angle, as a `quad` (two triangle objects
/// with uv) or as an OBJ mesh of the same two triangles.
fn scene(dir: &TempDir, as_mesh: bool) -> vitrum::Scene {
    dir.write(
        "square.obj",
        "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nf 1 2 3\nf 1 3 4\n",
    );
    let object = if as_mesh {
        "type = \"mesh\"\nfile = \"square.obj\"\n"
    } else {
        "type = \"quad\"\ncorner = [-1.0, -1.0, 0.0]\nedge_u = [2.0, 0.0, 0.0]\nedge_v = [0.0, 2.0, 0.0]\n"
    };
    let text = format!(
        "ambient = [1.0, 1.0, 1.0]\n[render]\nwidth = 64\nheight = 48\n\
         [camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 4.0\nazimuth = -70.0\nelevation = 50.0\nfov = 40.0\n\
         [materials.board]\nkd = 1.0\ntexture = {{ checker = [[0.9, 0.8, 0.1], [0.1, 0.2, 0.7]], repeat = [5.0, 3.0] }}\n\
         [[objects]]\n{object}material = \"board\"\n"
    );
    support::scene_in(&text, dir.path().to_str().unwrap())
}

/// The mesh's vertices given the quad's uv: (0,0), (1,0), (1,1), (0,1).
fn with_uvs(mut s: vitrum::Scene) -> vitrum::Scene {
    let Shape::Mesh { mesh } = &mut s.objects[0].shape else {
        panic!("the scene's object is a mesh");
    };
    let mut m = (**mesh).clone();
    m.uvs = Some(vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y]);
    *mesh = Arc::new(m);
    s
}

#[test]
fn vertex_uvs_map_the_texture_like_the_quads_uv() {
    let dir = TempDir::new("mesh-uvs");
    let quad = render(&scene(&dir, false)).image;
    let plain = render(&scene(&dir, true)).image;
    let mesh = render(&with_uvs(scene(&dir, true))).image;
    let same = |a: &vitrum::Image, b: &vitrum::Image| {
        (0..48)
            .flat_map(|y| (0..64).map(move |x| (x, y)))
            .filter(|&(x, y)| a.pixel(x, y) == b.pixel(x, y))
            .count()
    };
    let all = 64 * 48;
    assert!(
        same(&quad, &mesh) >= all * 995 / 1000,
        "{} of {all} pixels agree with the quad",
        same(&quad, &mesh)
    );
    // Without uv the mesh maps by barycentrics, which differ from the
    // quad's uv on its second triangle.
    assert!(
        same(&quad, &plain) < all * 9 / 10,
        "the barycentric mapping should not match the quad's uv"
    );
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn vertex_uvs_agree_on_the_gpu() {
    if !gpu_available("vertex_uvs_agree_on_the_gpu") {
        return;
    }
    let dir = TempDir::new("mesh-uvs-gpu");
    let s = with_uvs(scene(&dir, true));
    assert!(vitrum::gpu::Variant::for_scene(&s).mesh_uvs);
    // Max: measured 0 on lavapipe (Mesa 25.0.7), limit 2: a texel lookup
    // by interpolated vertex uvs, the same on both; f32 may move a value
    // by a level, one more for margin. (255 could not fail.)
    compare("mesh-uvs", &s, 2);
}
