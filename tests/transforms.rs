//! Placement on every object (docs/model.md §3.9): a rotated ellipsoid,
//! hyperboloid and disk render like the same shape tessellated finely and
//! placed vertex by vertex; placement keys that change nothing change no
//! pixel; scale is a scale; and the GPU renders the rotated shapes as the
//! CPU does.

mod support;

use glam::DVec3;
use support::cli::TempDir;
use support::gpu::{compare, gpu_available};
use support::mesh::{Tessellation, cube, fan, grid, icosphere, v3};
use vitrum::cpu::{self, CpuOptions};
use vitrum::image::difference;
use vitrum::scene::{Shape, Transform};
use vitrum::{Image, Scene};

const SIZE: u32 = 64;

/// Camera, lights, materials and a matte floor.
fn head() -> String {
    format!(
        "ambient = [0.1, 0.1, 0.12]\nbackground = [0.3, 0.45, 0.7]\n\
         [render]\nwidth = {SIZE}\nheight = {SIZE}\nmax_depth = 3\n\
         [camera]\nlook_at = [0, 0, 1]\nradius = 5\nazimuth = -80\nelevation = 22\nfov = 40\n\
         [[lights]]\nposition = [3, -4, 6]\nintensity = [0.75, 0.75, 0.7]\n\
         [[lights]]\nposition = [-4, -2.5, 3]\nintensity = [0.3, 0.3, 0.38]\n\
         [materials.floor]\ncolor = [0.8, 0.75, 0.65]\nkd = 1.0\n\
         [materials.shiny]\ncolor = [0.2, 0.45, 0.9]\nkd = 0.85\nks = 0.4\np = 30\n\
         [[objects]]\ntype = \"quad\"\ncorner = [-3, -3, 0]\nedge_u = [6, 0, 0]\nedge_v = [0, 6, 0]\nmaterial = \"floor\"\n"
    )
}

fn cpu_image(scene: &Scene) -> Image {
    cpu::render(scene, &CpuOptions::default()).unwrap().image
}

/// One placed shape: its `[[objects]]` keys and placement, and the same
/// surface tessellated in its own frame (before placement) with whether to
/// shade the mesh smooth.
struct Rotated {
    name: &'static str,
    keys: &'static str,
    scale: DVec3,
    rotate: DVec3,
    translate: DVec3,
    own_frame: fn() -> Tessellation,
    smooth: bool,
}

const ELLIPSOID: Rotated = Rotated {
    name: "ellipsoid",
    keys: "type = \"ellipsoid\"\ncenter = [0, 0, 0]\naxes = [1, 0.5, 0.3]\n",
    scale: DVec3::ONE,
    rotate: DVec3::new(30.0, 45.0, 60.0),
    translate: DVec3::new(0.0, 0.0, 1.2),
    // 81920 triangles, every vertex on the ellipsoid.
    own_frame: || icosphere(6).map(|p| p * DVec3::new(1.0, 0.5, 0.3)),
    smooth: true,
};

const HYPERBOLOID: Rotated = Rotated {
    name: "hyperboloid",
    // Off-centre in its own frame and clipped there; scaled, so the clip
    // planes move and the semi-axes grow with the scale.
    keys: "type = \"hyperboloid\"\ncenter = [0, 0, 0.1]\naxes = [0.4, 0.4, 0.5]\nz_range = [-0.5, 0.7]\n",
    scale: DVec3::new(1.25, 1.25, 0.8),
    rotate: DVec3::new(60.0, 0.0, 30.0),
    translate: DVec3::new(0.0, 0.0, 1.0),
    // 512 x 96 quads between the clip planes of its own frame.
    own_frame: || {
        grid(512, 96, true, |u, v| {
            let (s, c) = (std::f64::consts::TAU * u).sin_cos();
            let z = -0.5 + 1.2 * v;
            let r = (1.0 + ((z - 0.1) / 0.5).powi(2)).sqrt();
            DVec3::new(0.4 * r * c, 0.4 * r * s, z)
        })
    },
    smooth: true,
};

const DISK: Rotated = Rotated {
    name: "disk",
    keys: "type = \"disk\"\ncenter = [0, 0, 0]\nradius = 0.4\n",
    scale: DVec3::splat(2.0),
    // Its normal +z turns to -y: it faces the camera.
    rotate: DVec3::new(90.0, 0.0, 0.0),
    translate: DVec3::new(0.0, 0.0, 1.0),
    own_frame: || fan(2048).map(|p| 0.4 * p),
    smooth: false,
};

impl Rotated {
    fn transform(&self) -> Transform {
        Transform {
            scale: self.scale,
            rotation: Transform::rotation_degrees(self.rotate),
            translate: self.translate,
        }
    }

    /// The analytic shape, placed by its keys.
    fn scene(&self) -> Scene {
        support::scene(&format!(
            "{}[[objects]]\n{}scale = {}\nrotate = {}\ntranslate = {}\nmaterial = \"shiny\"\n",
            head(),
            self.keys,
            v3(self.scale),
            v3(self.rotate),
            v3(self.translate)
        ))
    }

    /// The fine mesh, its vertices placed by `Transform` in the test and
    /// written in world coordinates.
    fn mesh_scene(&self, dir: &TempDir) -> Scene {
        let tf = self.transform();
        (self.own_frame)()
            .map(|p| tf.point(p))
            .write(dir, "fine.obj");
        let text = format!(
            "{}[[objects]]\ntype = \"mesh\"\nfile = \"fine.obj\"\nsmooth = {}\nmaterial = \"shiny\"\n",
            head(),
            self.smooth
        );
        support::scene_in(&text, dir.path().to_str().unwrap())
    }

    /// Analytic against fine mesh on the CPU.
    fn check_against_mesh(&self) {
        let dir = TempDir::new(&format!("rotated-{}", self.name));
        let analytic = cpu_image(&self.scene());
        let mesh = cpu_image(&self.mesh_scene(&dir));
        let d = difference(&analytic, &mesh).unwrap();
        eprintln!(
            "{}: against the fine mesh {:.3}% of pixels over 2/255, {:.3}% over 4/255, max {}, FLIP mean {:.4}",
            self.name,
            100.0 * d.share_over(2),
            100.0 * d.share_over(4),
            d.max_abs,
            d.flip_mean
        );
        // The mesh's chords lie within 1e-3 of the surface (a few
        // hundredths of a pixel here) and its interpolated normals within a
        // fraction of a degree: what may differ is a pixel whose ray grazes
        // the silhouette or a clip rim, where inscribed facets miss what the
        // surface hits, so a few such pixels (0.1% is 4 of 4096), and a FLIP
        // mean an order below what 0.2 degrees of rotation off gives
        // (measured 0.002 to 0.005; every shape here measures 0.0002 or
        // less). A wrong order of rotations moves the whole shape.
        assert!(d.share_over(2) <= 0.001, "{}: {d:?}", self.name);
        assert!(d.flip_mean <= 0.001, "{}: {d:?}", self.name);
        // The shape is in the picture: it differs from the floor alone.
        let floor = cpu_image(&support::scene(&head()));
        let shown = difference(&floor, &analytic).unwrap().share_over(4);
        assert!(
            shown > 0.05,
            "{}: {:.3} of the image shows it",
            self.name,
            shown
        );
    }
}

#[test]
fn a_rotated_ellipsoid_renders_like_its_fine_mesh() {
    ELLIPSOID.check_against_mesh();
}

#[test]
fn a_rotated_clipped_hyperboloid_renders_like_its_fine_mesh() {
    HYPERBOLOID.check_against_mesh();
}

#[test]
fn a_rotated_disk_renders_like_its_fine_mesh() {
    DISK.check_against_mesh();
}

#[test]
fn a_mesh_is_placed_by_its_keys_as_by_transform() {
    // A fan in its own frame with a shape's placement keys on the mesh
    // object: the loader places every vertex as the test does.
    let dir = TempDir::new("mesh-keys");
    fan(64).write(&dir, "fan.obj");
    for shape in [&HYPERBOLOID, &DISK] {
        let text = format!(
            "{}[[objects]]\ntype = \"mesh\"\nfile = \"fan.obj\"\nscale = {}\nrotate = {}\ntranslate = {}\nmaterial = \"shiny\"\n",
            head(),
            v3(shape.scale),
            v3(shape.rotate),
            v3(shape.translate)
        );
        let scene = support::scene_in(&text, dir.path().to_str().unwrap());
        let Shape::Mesh { mesh } = &scene.objects[2].shape else {
            panic!("object 2 is the mesh")
        };
        let tf = shape.transform();
        let want: Vec<DVec3> = fan(64).positions.iter().map(|&p| tf.point(p)).collect();
        assert_eq!(mesh.positions, want, "{}", shape.name);
    }
    // The disk's placement turns +z to -y exactly (right angles are exact).
    let [a, b, c] = fan(64).map(|p| DISK.transform().point(p)).vertices(0);
    let n = (b - a).cross(c - a);
    assert!(n.x == 0.0 && n.z == 0.0 && n.y < 0.0, "{n}");
}

/// Every kind once: triangle, quad, sphere, clipped ellipsoid and
/// hyperboloid, ring, mesh; `extra` goes into each object.
fn every_kind(dir: &TempDir, extra: &str) -> Scene {
    cube()
        .map(|p| 0.5 * p + DVec3::new(0.8, 0.6, 0.0))
        .write(dir, "cube.obj");
    let objects = [
        "type = \"triangle\"\nvertices = [[-1.5, 1, 0.1], [-0.5, 1.2, 0.3], [-1, 1, 1.2]]\n",
        "type = \"quad\"\ncorner = [-1.5, -1.2, 0.05]\nedge_u = [0.8, 0, 0]\nedge_v = [0, 0.6, 0.3]\n",
        "type = \"sphere\"\ncenter = [0, 0, 0.5]\nradius = 0.4\n",
        "type = \"ellipsoid\"\ncenter = [0.9, -0.8, 0.4]\naxes = [0.3, 0.5, 0.4]\nz_range = [0.2, 0.6]\n",
        "type = \"hyperboloid\"\ncenter = [-0.9, 0.2, 0.6]\naxes = [0.2, 0.2, 0.4]\nz_range = [0.1, 1.1]\n",
        "type = \"disk\"\ncenter = [0.3, 1.2, 0.9]\nradius = 0.4\ninner_radius = 0.1\n",
        "type = \"mesh\"\nfile = \"cube.obj\"\n",
    ];
    let mut text = head();
    for o in objects {
        text += &format!("[[objects]]\n{o}material = \"shiny\"\n{extra}\n");
    }
    support::scene_in(&text, dir.path().to_str().unwrap())
}

#[test]
fn placement_keys_that_change_nothing_change_no_pixel() {
    let dir = TempDir::new("identity-placement");
    let plain = every_kind(&dir, "");
    let keyed = every_kind(&dir, "rotate = [0, 0, 0]\ntranslate = [0, 0, 0]\nscale = 1");
    assert_eq!(plain.objects, keyed.objects);
    let image = cpu_image(&plain);
    assert_eq!(image, cpu_image(&keyed));
    let keyed = every_kind(&dir, "rotate = [360, -360, 0]\nscale = [1, 1, 1]");
    assert_eq!(image, cpu_image(&keyed), "whole turns are exact");
}

fn gpu_check(r: &Rotated, max_bound: u8) {
    let name = format!("rotated_{}", r.name);
    if !gpu_available(&name) {
        return;
    }
    compare(&name, &r.scene(), max_bound);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_rotated_ellipsoid_renders_on_the_gpu_as_on_the_cpu() {
    // Max: rim pixels, where a grazing ray hits or misses in f32 (as
    // `gpu_accuracy::ellipsoids_only`); at 64x64 none do: measured 0 on
    // lavapipe (Mesa 25.0.7), limit 2 (f32 shading and a margin).
    gpu_check(&ELLIPSOID, 2);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_rotated_clipped_hyperboloid_renders_on_the_gpu_as_on_the_cpu() {
    // Max: pixels at the clip rims, where one backend takes the far root
    // (as `gpu_accuracy::hyperboloids_only`); at 64x64 none do: measured 0
    // on lavapipe (Mesa 25.0.7), limit 2 (f32 shading and a margin).
    gpu_check(&HYPERBOLOID, 2);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_rotated_disk_renders_on_the_gpu_as_on_the_cpu() {
    // Max: pixels on the rim, disk against floor (as
    // `gpu_accuracy::disks_only`); at 64x64 none do: measured 0 on
    // lavapipe (Mesa 25.0.7), limit 2 (f32 shading and a margin).
    gpu_check(&DISK, 2);
}

#[test]
fn scaling_a_sphere_is_a_larger_sphere() {
    let sphere = |keys: &str| {
        support::scene(&format!(
            "{}[[objects]]\ntype = \"sphere\"\n{keys}\nmaterial = \"shiny\"\n",
            head()
        ))
    };
    // The centre is scaled too: [0, 0, 0.5] * 2 is the larger one's centre.
    let scaled = sphere("center = [0, 0, 0.5]\nradius = 1\nscale = 2");
    let larger = sphere("center = [0, 0, 1]\nradius = 2");
    let d = difference(&cpu_image(&scaled), &cpu_image(&larger)).unwrap();
    assert!(d.max_abs <= 1, "{d:?}");
}

#[track_caller]
fn refused(object: &str, path: &str, message: &str) {
    let text = format!("{}[[objects]]\n{object}\nmaterial = \"shiny\"\n", head());
    let err = Scene::from_toml_str(&text, ".").unwrap_err().to_string();
    assert!(err.contains(&format!("{path}: {message}")), "{err}");
}

#[test]
fn bad_scales_are_refused_by_name() {
    let disk = "type = \"disk\"\ncenter = [0, 0, 1]\nradius = 0.5\n";
    refused(
        &format!("{disk}scale = [2, 1, 1]"),
        "objects[1].scale",
        "a disk scales by the same factor in x and y",
    );
    let ball = "type = \"sphere\"\ncenter = [0, 0, 1]\nradius = 0.5\n";
    for bad in ["0", "-1", "[1, 0, 1]", "[1, 1, -2]"] {
        refused(
            &format!("{ball}scale = {bad}"),
            "objects[1].scale",
            "scale must be > 0",
        );
    }
}
