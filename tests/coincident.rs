//! Coincident surfaces (docs/model.md §3.11): a glass standing on the table
//! shares the table's plane, and the two hits there are decided by the tie
//! rule — the opaque surface wins, then the lower object index — on both
//! backends and every search (the CPU's lists and BVH, the GPU's unrolled
//! lists, loops and BVH), not by rounding. The known answer: a box of clear
//! glass of index 1 (no Fresnel loss, no bending, no absorption) standing
//! on the table is invisible, so the image equals the table's alone. A
//! glass bottom that won the tie instead would send the ray out under the
//! table, into the background: dense speckle.

mod support;

use glam::DVec3;
use support::cli::TempDir;
use support::gpu::{compare, gpu_available};
use support::mesh::cube;
use vitrum::accel::Accel;
use vitrum::cpu::{self, CpuOptions};
use vitrum::gpu::{self, GpuOptions};
use vitrum::image::difference;
use vitrum::{Image, Scene};

/// The glass scene's table and wall, camera and lights, small.
const TABLE: &str = r#"
ambient = [0.12, 0.12, 0.14]
background = [0.9, 0.1, 0.9]
[render]
width = 96
height = 72
max_depth = 6
shadows = "realistic"
cutoff = 0.001
[camera]
look_at = [0.0, 0.0, 0.6]
radius = 5.0
azimuth = -70.0
elevation = 30.0
fov = 40.0
[[lights]]
position = [4.0, -4.0, 7.0]
intensity = [0.75, 0.75, 0.7]
[[lights]]
position = [-5.0, -2.0, 4.0]
intensity = [0.35, 0.35, 0.45]
[materials.clear]
color = [1.0, 1.0, 1.0]
kd = 0.0
ks = 0.0
p = 1
ior = 1.0
[materials.glass]
color = [0.92, 0.96, 1.0]
kd = 0.04
ks = 0.9
p = 150
ior = 1.5
attenuation = 4.0
[materials.table]
color = [1.0, 1.0, 1.0]
kd = 0.75
ks = 0.25
p = 30
texture = { checker = [[0.85, 0.78, 0.62], [0.35, 0.22, 0.12]], repeat = [10, 10] }
[materials.wall]
color = [0.55, 0.65, 0.85]
kd = 0.9
ks = 0.0
p = 1
[[objects]]
type = "triangle"
vertices = [[-5.0, -5.0, 0.0], [5.0, -5.0, 0.0], [5.0, 5.0, 0.0]]
uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]
material = "table"
[[objects]]
type = "triangle"
vertices = [[-5.0, -5.0, 0.0], [5.0, 5.0, 0.0], [-5.0, 5.0, 0.0]]
uv = [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
material = "table"
[[objects]]
type = "triangle"
vertices = [[-5.0, 5.0, 0.0], [5.0, 5.0, 0.0], [5.0, 5.0, 6.0]]
material = "wall"
[[objects]]
type = "triangle"
vertices = [[-5.0, 5.0, 0.0], [5.0, 5.0, 6.0], [-5.0, 5.0, 6.0]]
material = "wall"
"#;

/// The unit cube scaled to [-0.8, 0.8]^2 x [lift, lift + 1.2], as
/// `[[objects]]` triangles of `material`.
fn box_triangles(material: &str, lift: f64) -> String {
    let t = box_mesh(lift);
    (0..t.triangles.len())
        .map(|k| {
            let v = t.vertices(k).map(support::mesh::v3);
            format!(
                "[[objects]]\ntype = \"triangle\"\nvertices = [{}, {}, {}]\nmaterial = \"{material}\"\n",
                v[0], v[1], v[2]
            )
        })
        .collect()
}

fn box_mesh(lift: f64) -> support::mesh::Tessellation {
    cube().map(|p| DVec3::new(1.6 * p.x - 0.8, 1.6 * p.y - 0.8, 1.2 * p.z + lift))
}

fn cpu_image(scene: &Scene, accel: Accel) -> Image {
    let options = CpuOptions {
        accel,
        ..Default::default()
    };
    cpu::render(scene, &options)
        .unwrap_or_else(|e| panic!("CPU render failed: {e}"))
        .image
}

fn gpu_image(scene: &Scene, accel: Accel, loops: bool) -> Image {
    let options = GpuOptions {
        accel,
        loops,
        ..Default::default()
    };
    gpu::render(scene, &options)
        .unwrap_or_else(|e| panic!("GPU render failed: {e}"))
        .image
}

/// Asserts that every pixel of `got` is within `max` levels of `want`.
fn assert_same(what: &str, got: &Image, want: &Image, max: u8) {
    let d = difference(got, want).expect("same size");
    eprintln!(
        "{what}: max {} levels, {:.3}% of pixels over 1/255",
        d.max_abs,
        100.0 * d.share_over(1)
    );
    assert!(
        d.max_abs <= max,
        "{what}: differs from the table alone by up to {} levels ({:.3}% of pixels over \
         1/255; allowed {max})",
        d.max_abs,
        100.0 * d.share_over(1)
    );
}

/// The table alone, and the table with a clear box standing on it (made of
/// triangle objects, or of one mesh in `dir`).
fn scenes(dir: &TempDir, mesh: bool) -> (Scene, Scene) {
    let base = support::scene(TABLE);
    let extra = if mesh {
        box_mesh(0.0).write(dir, "box.obj");
        "[[objects]]\ntype = \"mesh\"\nfile = \"box.obj\"\nmaterial = \"clear\"\n".to_string()
    } else {
        box_triangles("clear", 0.0)
    };
    let with_box = support::scene_in(
        &format!("{TABLE}{extra}"),
        dir.path().to_str().expect("a UTF-8 temp path"),
    );
    (base, with_box)
}

// The CPU renders the ray through the box to the same table point, up to
// the box's spawn offsets (1e-15): the same bytes. One level where the
// shifted point crosses a checker edge or the pixel rounds differently.
const CPU_LEVELS: u8 = 1;

#[test]
fn a_clear_box_standing_on_the_table_is_invisible_on_the_cpu() {
    let dir = TempDir::new("coincident-cpu");
    for mesh in [false, true] {
        let (base, with_box) = scenes(&dir, mesh);
        let want = cpu_image(&base, Accel::List);
        for accel in [Accel::List, Accel::Bvh] {
            if mesh && accel == Accel::List {
                continue; // the lists refuse meshes
            }
            let got = cpu_image(&with_box, accel);
            assert_same(
                &format!(
                    "cpu, box of {}, {accel:?}",
                    if mesh { "one mesh" } else { "triangles" }
                ),
                &got,
                &want,
                CPU_LEVELS,
            );
        }
    }
}

// The GPU's f32 spawn offsets (1e-6) move the table point the box's rays
// reach by that much: the same texel but at a checker edge, and the shading
// within a level. Measured: at most 1 level.
const GPU_LEVELS: u8 = 1;

#[test]
#[cfg_attr(vitrum_no_gpu, ignore = "no Vulkan driver on this machine")]
fn a_clear_box_standing_on_the_table_is_invisible_on_the_gpu() {
    if !gpu_available("a_clear_box_standing_on_the_table_is_invisible_on_the_gpu") {
        return;
    }
    let dir = TempDir::new("coincident-gpu");
    let base = support::scene(TABLE);
    let disk = support::scene(&format!(
        "{TABLE}[[objects]]\ntype = \"disk\"\ncenter = [0.3, 0.2, 0.0]\nradius = 1.0\nmaterial = \"clear\"\n"
    ));
    assert_same(
        "gpu, clear disk",
        &gpu_image(&disk, Accel::List, false),
        &gpu_image(&base, Accel::List, false),
        GPU_LEVELS,
    );
    for mesh in [false, true] {
        let (base, with_box) = scenes(&dir, mesh);
        let want = gpu_image(&base, Accel::List, true);
        for (accel, loops) in [
            (Accel::List, false),
            (Accel::List, true),
            (Accel::Bvh, false),
        ] {
            if mesh && accel == Accel::List {
                continue;
            }
            let got = gpu_image(&with_box, accel, loops);
            assert_same(
                &format!(
                    "gpu, box of {}, {accel:?}{}",
                    if mesh { "one mesh" } else { "triangles" },
                    if loops { " loops" } else { "" }
                ),
                &got,
                &want,
                GPU_LEVELS,
            );
        }
    }
}

/// The glass scene's table with `vitrum gen tumbler` standing on it at
/// z = 0, as the generated meshes stand.
fn tumbler_on_the_table(dir: &TempDir) -> Scene {
    let out = support::cli::vitrum(
        dir,
        &["gen", "tumbler", "--triangles", "4000", "-o", "tumbler.obj"],
    );
    assert!(out.status.success(), "gen tumbler failed: {out:?}");
    support::scene_in(
        &format!(
            "{TABLE}[[objects]]\ntype = \"mesh\"\nfile = \"tumbler.obj\"\nmaterial = \"glass\"\n"
        ),
        dir.path().to_str().expect("a UTF-8 temp path"),
    )
}

#[test]
#[cfg_attr(vitrum_no_gpu, ignore = "no Vulkan driver on this machine")]
fn a_tumbler_standing_on_the_table_renders_alike_on_both_backends() {
    if !gpu_available("a_tumbler_standing_on_the_table_renders_alike_on_both_backends") {
        return;
    }
    let dir = TempDir::new("coincident-tumbler");
    let scene = tumbler_on_the_table(&dir);
    // At most 0.5 % of the pixels over 2 levels, the bound of every GPU
    // comparison: before the tie rule 4.46 % were (the issue's `check` of the
    // 200x200 scene), dense speckle on the base. Measured with it: 1 pixel of
    // 6912 (0.014 %), 53 levels off, where the rim's edge falls on different
    // sides of a sample in f32 and f64; the max bound is set above that.
    compare("tumbler-on-table", &scene, 64);
}

#[test]
fn the_loader_names_objects_whose_faces_overlap_in_one_plane() {
    let dir = TempDir::new("coincident-warn");
    let scene = tumbler_on_the_table(&dir);
    let named: Vec<&String> = scene
        .warnings
        .iter()
        .filter(|w| w.contains("overlapping faces in one plane"))
        .collect();
    assert_eq!(
        named.len(),
        2,
        "one line per table triangle: {:?}",
        scene.warnings
    );
    assert!(
        named[0].contains("objects[0] and objects[4] (tumbler.obj)"),
        "{named:?}"
    );
    assert!(
        named[1].contains("objects[1] and objects[4] (tumbler.obj)"),
        "{named:?}"
    );

    // Lifted off the table, or the table's two triangles alone (they share
    // an edge, not an area): no such warning.
    let lifted = support::scene(&format!("{TABLE}{}", box_triangles("glass", 1e-3)));
    let table = support::scene(TABLE);
    for s in [&lifted, &table] {
        assert!(
            !s.warnings.iter().any(|w| w.contains("one plane")),
            "{:?}",
            s.warnings
        );
    }
    // A disk lying on the table overlaps it too.
    let disk = support::scene(&format!(
        "{TABLE}[[objects]]\ntype = \"disk\"\ncenter = [0.5, 0.5, 0.0]\nradius = 0.5\nmaterial = \"glass\"\n"
    ));
    assert_eq!(
        disk.warnings
            .iter()
            .filter(|w| w.contains("one plane"))
            .count(),
        2,
        "{:?}",
        disk.warnings
    );
}

#[test]
fn a_clear_disk_on_the_table_is_invisible_on_the_cpu() {
    // A disk in the table's plane: the case docs/model.md once left to
    // z-fighting. The disk's and the triangles' formulas round differently,
    // so the tie window, not equality, decides it.
    let base = support::scene(TABLE);
    let disk = support::scene(&format!(
        "{TABLE}[[objects]]\ntype = \"disk\"\ncenter = [0.3, 0.2, 0.0]\nradius = 1.0\nmaterial = \"clear\"\n"
    ));
    assert_same(
        "cpu, clear disk",
        &cpu_image(&disk, Accel::List),
        &cpu_image(&base, Accel::List),
        CPU_LEVELS,
    );
}

/// A slab of absorbing glass of index 1 standing on a matte table, seen
/// from straight above, lit from above: under the slab the table shows the
/// line model by hand (docs/model.md §5.1, §5.6, §6.4), every pixel whose
/// paths stay inside the slab's top and footprint. The camera ray crosses
/// `h / |d_z|` of glass down to the table, `fade = 1 - that / D`; the shadow
/// ray from the contact starts inside the glass and leaves through the top,
/// `vis = 1 - (h / L_z) / D`; so `I = fade * C * (IA + IL * L_z * vis)`.
fn slab_known_answer(backend: support::known::Backend) {
    const H: f64 = 1.2;
    const D: f64 = 4.0;
    let (eye, light) = (DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.3, -0.2, 4.0));
    let (ia, il, c) = (0.2, 0.8, DVec3::new(0.8, 0.7, 0.6));
    let toml = format!(
        "ambient = [{ia:?}, {ia:?}, {ia:?}]\nbackground = [1.0, 0.0, 1.0]\n\
         [render]\nwidth = 41\nheight = 41\nmax_depth = 4\nshadows = \"realistic\"\n\
         [camera]\neye = {}\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov = 30.0\n\
         [[lights]]\nposition = {}\nintensity = [{il:?}, {il:?}, {il:?}]\n\
         [materials.absorb]\ncolor = [1.0, 1.0, 1.0]\nkd = 0.0\nks = 0.0\np = 1\nior = 1.0\nattenuation = {D:?}\n\
         [materials.table]\ncolor = {}\nkd = 1.0\nks = 0.0\np = 1\n\
         [[objects]]\ntype = \"triangle\"\nvertices = [[-5.0, -5.0, 0.0], [5.0, -5.0, 0.0], [5.0, 5.0, 0.0]]\nmaterial = \"table\"\n\
         [[objects]]\ntype = \"triangle\"\nvertices = [[-5.0, -5.0, 0.0], [5.0, 5.0, 0.0], [-5.0, 5.0, 0.0]]\nmaterial = \"table\"\n\
         {}",
        support::mesh::v3(eye),
        support::mesh::v3(light),
        support::mesh::v3(c),
        box_triangles("absorb", 0.0),
    );
    let scene = support::scene(&toml);
    let r = backend.render(&scene);
    let inside = |p: DVec3| p.x.abs() < 0.78 && p.y.abs() < 0.78;
    let mut checked = 0;
    for j in 0..41 {
        for i in 0..41 {
            let d = support::known::camera_ray(&scene, DVec3::Y, i, j, 0.5, 0.5);
            let top = eye + ((H - eye.z) / d.z) * d;
            let p = eye + (-eye.z / d.z) * d;
            let l = (light - p).normalize();
            if !(inside(top) && inside(p) && inside(p + (H / l.z) * l)) {
                continue;
            }
            let fade = 1.0 - (H / d.z.abs()) / D;
            let vis = 1.0 - (H / l.z) / D;
            let want = fade * c * (ia + il * l.z * vis);
            let got = r.image.pixel(i, j);
            for k in 0..3 {
                // Within half a level of 255 v: the rounding of §8.8 (plus
                // one level on the GPU, Backend::tolerance).
                let off = (f64::from(got[k]) - 255.0 * want[k]).abs();
                assert!(
                    off <= 0.5 + 1e-6 + f64::from(backend.tolerance()),
                    "{backend:?}: pixel ({i}, {j}) is {got:?}, by hand {:?}",
                    want * 255.0
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 300, "only {checked} pixels checked");
}

#[test]
fn an_absorbing_slab_on_the_table_dims_it_by_hand_on_the_cpu() {
    slab_known_answer(support::known::Backend::Cpu);
}

#[test]
#[cfg_attr(vitrum_no_gpu, ignore = "no Vulkan driver on this machine")]
fn an_absorbing_slab_on_the_table_dims_it_by_hand_on_the_gpu() {
    if !gpu_available("an_absorbing_slab_on_the_table_dims_it_by_hand_on_the_gpu") {
        return;
    }
    slab_known_answer(support::known::Backend::Gpu);
}
