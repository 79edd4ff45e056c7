//! glTF 2.0 input (docs/model.md §10): a glass cube in a glTF file loads as
//! the TOML scene the mapping table describes and renders byte-identically
//! on the CPU (and as the CPU does on the GPU), in .gltf and .glb alike;
//! node transforms compose; cameras are chosen by name; unsupported
//! extensions and features are refused or named; malformed files are
//! refused with the file and the glTF path, never a panic.
//!
//! The files are written by the tests themselves. With `VITRUM_GLTF_KEEP`
//! set to a folder, the valid ones are also copied there, for the Khronos
//! validator (`tests/gltf/validate.mjs` says how to run it).

mod support;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3};
use serde_json::{Value, json};
use support::cli::{TempDir, vitrum};
use support::gpu::{compare, gpu_available};
use support::mesh::{Tessellation, cube};
use vitrum::Scene;
use vitrum::cpu::{self, CpuOptions};
use vitrum::scene::{Shape, Texture, Transform, load_gltf, place_gltf};

// ------------------------------------------------------------ writing glTF

/// Buffer views and accessors over one binary buffer.
#[derive(Default)]
struct Bin {
    bytes: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Bin {
    fn view(&mut self, data: &[u8], target: Option<u32>) -> usize {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bytes.len(), "byteLength": data.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bytes.extend_from_slice(data);
        self.views.push(v);
        self.views.len() - 1
    }

    /// An accessor of f32 `items`; `vertices` marks its view as vertex data
    /// (not for animation samplers).
    fn floats<const N: usize>(
        &mut self,
        items: &[[f32; N]],
        kind: &str,
        bounds: bool,
        vertices: bool,
    ) -> usize {
        let data: Vec<u8> = items
            .iter()
            .flatten()
            .flat_map(|x| x.to_le_bytes())
            .collect();
        let view = self.view(&data, vertices.then_some(34962));
        let mut a =
            json!({"bufferView": view, "componentType": 5126, "count": items.len(), "type": kind});
        if bounds {
            let lo: Vec<f32> = (0..N)
                .map(|k| items.iter().map(|p| p[k]).fold(f32::INFINITY, f32::min))
                .collect();
            let hi: Vec<f32> = (0..N)
                .map(|k| items.iter().map(|p| p[k]).fold(f32::NEG_INFINITY, f32::max))
                .collect();
            a["min"] = json!(lo);
            a["max"] = json!(hi);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// POSITION: VEC3 with the min and max glTF requires.
    fn positions(&mut self, p: &[[f32; 3]]) -> usize {
        self.floats(p, "VEC3", true, true)
    }

    fn indices(&mut self, triangles: &[[u32; 3]]) -> usize {
        let data: Vec<u8> = triangles
            .iter()
            .flatten()
            .flat_map(|&i| (i as u16).to_le_bytes())
            .collect();
        let view = self.view(&data, Some(34963));
        self.accessors.push(json!({"bufferView": view, "componentType": 5123, "count": triangles.len() * 3, "type": "SCALAR"}));
        self.accessors.len() - 1
    }

    /// The root with `asset`, the buffer views and the accessors added.
    fn root(&self, mut root: Value) -> Value {
        root["asset"] = json!({"version": "2.0", "generator": "vitrum tests"});
        if !self.views.is_empty() {
            root["bufferViews"] = json!(self.views);
            root["accessors"] = json!(self.accessors);
        }
        root
    }
}

fn base64(bytes: &[u8]) -> String {
    const A: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::new();
    for c in bytes.chunks(3) {
        let n = (u32::from(c[0]) << 16)
            | (u32::from(*c.get(1).unwrap_or(&0)) << 8)
            | u32::from(*c.get(2).unwrap_or(&0));
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k)) as usize & 63] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// Copies a valid file for the validator when `VITRUM_GLTF_KEEP` names a folder.
fn keep(path: &Path) {
    if let Some(dir) = std::env::var_os("VITRUM_GLTF_KEEP") {
        let dir = PathBuf::from(dir);
        std::fs::create_dir_all(&dir).unwrap();
        // The test's folder is `vitrum-cli-PID-NAME`: NAME-FILE.
        let folder = path
            .parent()
            .unwrap()
            .file_name()
            .unwrap()
            .to_string_lossy();
        let test = folder.splitn(4, '-').last().unwrap_or(&folder).to_string();
        let dest = dir.join(format!(
            "{test}-{}",
            path.file_name().unwrap().to_string_lossy()
        ));
        std::fs::copy(path, dest).unwrap();
    }
}

/// Writes a .gltf whose buffer is a base64 data URI.
fn write_gltf(dir: &TempDir, name: &str, bin: &Bin, root: Value) -> PathBuf {
    let mut root = bin.root(root);
    if !bin.bytes.is_empty() {
        root["buffers"] = json!([{
            "byteLength": bin.bytes.len(),
            "uri": format!("data:application/octet-stream;base64,{}", base64(&bin.bytes)),
        }]);
    }
    dir.write(name, serde_json::to_string_pretty(&root).unwrap());
    let path = dir.path().join(name);
    keep(&path);
    path
}

/// Writes a .glb: the JSON chunk (padded with spaces), the BIN chunk.
fn write_glb(dir: &TempDir, name: &str, bin: &Bin, root: Value) -> PathBuf {
    let mut root = bin.root(root);
    root["buffers"] = json!([{"byteLength": bin.bytes.len()}]);
    let mut text = serde_json::to_vec(&root).unwrap();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let mut data = bin.bytes.clone();
    while !data.len().is_multiple_of(4) {
        data.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + data.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&data);
    dir.write(name, out);
    let path = dir.path().join(name);
    keep(&path);
    path
}

/// vitrum's +Z up back to glTF's +Y up: the inverse of `(x, y, z) -> (x, -z, y)`.
fn to_gltf(p: DVec3) -> [f32; 3] {
    [p.x as f32, p.z as f32, -p.y as f32]
}

fn v3(p: DVec3) -> String {
    format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z)
}

// --------------------------------------------------- the glass cube scene

/// The unit cube about the origin (vitrum coordinates), outward wound.
fn unit_cube() -> Tessellation {
    cube().map(|p| p - DVec3::splat(0.5))
}

/// The floor: the square [-2, 2]^2 at z = 0, facing +z.
fn floor() -> Tessellation {
    Tessellation {
        positions: vec![
            DVec3::new(-2.0, -2.0, 0.0),
            DVec3::new(2.0, -2.0, 0.0),
            DVec3::new(2.0, 2.0, 0.0),
            DVec3::new(-2.0, 2.0, 0.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

const YFOV: f64 = 0.8;
const EYE: DVec3 = DVec3::new(0.0, -4.0, 1.0);
const LIGHT: DVec3 = DVec3::new(1.5, -2.0, 3.0);
const LIGHT_COLOR: [f64; 3] = [1.0, 0.9, 0.8];
const CANDELA: f64 = 40.0;
/// The cube's centre height: its bottom face clear of the floor (coplanar
/// surfaces z-fight, docs/model.md §9).
const CUBE_LIFT: f64 = 0.625;

/// The glass cube on the floor: a camera, a point light, a transmissive,
/// IOR 1.5, volume-absorbing glass and a rough opaque floor.
fn glass_cube_doc() -> (Bin, Value) {
    let mut bin = Bin::default();
    let mut meshes = Vec::new();
    for t in [floor(), unit_cube()] {
        let p: Vec<[f32; 3]> = t.positions.iter().map(|&p| to_gltf(p)).collect();
        let pos = bin.positions(&p);
        let ind = bin.indices(&t.triangles);
        meshes.push((pos, ind));
    }
    let root = json!({
        "scene": 0,
        "scenes": [{"nodes": [0, 1, 2, 3]}],
        "nodes": [
            {"name": "floor", "mesh": 0},
            {"name": "cube", "mesh": 1, "translation": [0.0, CUBE_LIFT, 0.0]},
            {"name": "eye", "camera": 0, "translation": to_gltf(EYE)},
            {"name": "lamp", "translation": to_gltf(LIGHT), "extensions": {"KHR_lights_punctual": {"light": 0}}},
        ],
        "meshes": [
            {"name": "floor", "primitives": [{"attributes": {"POSITION": meshes[0].0}, "indices": meshes[0].1, "material": 0}]},
            {"name": "cube", "primitives": [{"attributes": {"POSITION": meshes[1].0}, "indices": meshes[1].1, "material": 1}]},
        ],
        "materials": [
            {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.4, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}},
            {"name": "glass",
             "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0},
             "extensions": {
                "KHR_materials_transmission": {"transmissionFactor": 1.0},
                "KHR_materials_ior": {"ior": 1.5},
                "KHR_materials_volume": {"thicknessFactor": 1.0, "attenuationDistance": 2.0, "attenuationColor": [0.5, 0.75, 0.25]},
             }},
        ],
        "cameras": [{"name": "eye", "type": "perspective", "perspective": {"yfov": YFOV, "aspectRatio": 1.5, "znear": 0.01}}],
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_transmission", "KHR_materials_ior", "KHR_materials_volume"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "lamp", "type": "point", "color": LIGHT_COLOR, "intensity": CANDELA},
        ]}},
    });
    (bin, root)
}

/// The same scene written as TOML from docs/model.md §10's table, with the
/// meshes as OBJ files.
fn glass_cube_toml(dir: &TempDir) -> Scene {
    floor().write(dir, "floor.obj");
    unit_cube()
        .map(|p| p + DVec3::new(0.0, 0.0, CUBE_LIFT))
        .write(dir, "cube.obj");
    // The box of both meshes, its centre, and what the camera and the light
    // take from it (§10.4, §10.6).
    let centre = (DVec3::new(-2.0, -2.0, 0.0) + DVec3::new(2.0, 2.0, CUBE_LIFT + 0.5)) / 2.0;
    let forward = DVec3::Y;
    let look_at = EYE + (centre - EYE).length() * forward;
    let d = (LIGHT - centre).length();
    let intensity = DVec3::from_array(LIGHT_COLOR) * CANDELA / (PI * d * d);
    // §10.3: the glass (t = 1, metallic 0, roughness 0, ior 1.5) and the floor
    // (metallic 0, roughness 0.5, no ior: the core's f0 = 0.04).
    let f0_glass = ((1.5f64 - 1.0) / (1.5 + 1.0)).powi(2);
    let (r, f0) = (0.5f64, 0.04);
    let toml = format!(
        "[render]\nwidth = 64\nheight = 48\nencoding = \"srgb\"\n\
         [camera]\neye = {}\nlook_at = {}\nup = [0.0, 0.0, 1.0]\nfov = {:?}\n\
         [[lights]]\nposition = {}\nintensity = {}\n\
         [materials.floor]\ncolor = [0.8, 0.6, 0.4]\nkd = {:?}\nks = {:?}\np = {:?}\n\
         [materials.glass]\ncolor = [1.0, 1.0, 1.0]\nkd = 0.0\nks = {f0_glass:?}\np = 10000.0\nior = 1.5\n\
         absorption = {{ color = [0.5, 0.75, 0.25], distance = 2.0 }}\n\
         [[objects]]\ntype = \"mesh\"\nfile = \"floor.obj\"\nmaterial = \"floor\"\n\
         [[objects]]\ntype = \"mesh\"\nfile = \"cube.obj\"\nmaterial = \"glass\"\n",
        v3(EYE),
        v3(look_at),
        YFOV.to_degrees(),
        v3(LIGHT),
        v3(intensity),
        1.0 - (1.0 - r).powi(2) * f0,
        (1.0 - r) * f0,
        (2.0 / (r * r).powi(2) - 2.0).clamp(1.0, 10000.0),
    );
    support::scene_in(&toml, dir.path().to_str().unwrap())
}

fn small(mut s: Scene) -> Scene {
    s.render.width = 64;
    s.render.height = 48;
    s
}

fn close(a: DVec3, b: DVec3, what: &str) {
    assert!((a - b).length() <= 1e-12, "{what}: {a} vs {b}");
}

/// Asserts that two scenes hold the same camera, lights, materials (by
/// name) and meshes.
fn assert_same_scene(g: &Scene, t: &Scene) {
    let (c, d) = (&g.camera, &t.camera);
    close(c.eye, d.eye, "eye");
    close(c.look_at, d.look_at, "look_at");
    close(c.forward, d.forward, "forward");
    close(c.right, d.right, "right");
    close(c.up, d.up, "up");
    assert!((c.fov - d.fov).abs() <= 1e-12, "fov {} vs {}", c.fov, d.fov);
    assert_eq!(g.lights.len(), t.lights.len());
    for (a, b) in g.lights.iter().zip(&t.lights) {
        close(a.position, b.position, "light position");
        close(a.intensity, b.intensity, "light intensity");
    }
    assert_eq!(g.render, t.render);
    assert_eq!((g.ambient, g.background), (t.ambient, t.background));
    assert_eq!(g.objects.len(), t.objects.len());
    for (k, (a, b)) in g.objects.iter().zip(&t.objects).enumerate() {
        assert_eq!(
            g.materials[a.material], t.materials[b.material],
            "objects[{k}]'s material"
        );
        let (Shape::Mesh { mesh: ma }, Shape::Mesh { mesh: mb }) = (&a.shape, &b.shape) else {
            panic!("objects[{k}] are not both meshes");
        };
        // The OBJ reader numbers vertices its own way: the triangles are
        // compared by their corners.
        assert_eq!(
            ma.triangles.len(),
            mb.triangles.len(),
            "objects[{k}] triangles"
        );
        for t in 0..ma.triangles.len() {
            for (p, q) in ma.vertices(t).iter().zip(mb.vertices(t)) {
                close(*p, q, &format!("objects[{k}] triangle {t}"));
            }
        }
        assert_eq!((&ma.normals, &ma.uvs), (&mb.normals, &mb.uvs));
        assert_eq!((a.outside, a.flip_normal), (b.outside, b.flip_normal));
    }
}

fn cpu_image(scene: &Scene) -> vitrum::Image {
    cpu::render(scene, &CpuOptions::default()).unwrap().image
}

#[test]
fn a_glass_cube_in_gltf_is_the_toml_scene_of_the_mapping_table() {
    let dir = TempDir::new("gltf-cube");
    let (bin, root) = glass_cube_doc();
    let path = write_gltf(&dir, "cube.gltf", &bin, root);
    let loaded = load_gltf(&path, None).unwrap();
    // 800 wide, 800 / 1.5 high, sRGB, black surroundings (§10.5).
    assert_eq!((loaded.render.width, loaded.render.height), (800, 533));
    assert_eq!(loaded.render.encoding, vitrum::scene::Encoding::Srgb);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
    let gltf = small(loaded);
    let toml = glass_cube_toml(&dir);
    assert_same_scene(&gltf, &toml);
    assert_eq!(cpu_image(&gltf), cpu_image(&toml), "CPU renders differ");
}

#[test]
fn a_glb_loads_as_the_same_scene_as_its_gltf() {
    let dir = TempDir::new("gltf-glb");
    let (bin, root) = glass_cube_doc();
    let a = load_gltf(&write_gltf(&dir, "cube.gltf", &bin, root.clone()), None).unwrap();
    let b = load_gltf(&write_glb(&dir, "cube.glb", &bin, root), None).unwrap();
    assert_eq!(a.materials, b.materials);
    assert_eq!(a.lights, b.lights);
    assert_eq!(a.camera, b.camera);
    for (x, y) in a.objects.iter().zip(&b.objects) {
        let (Shape::Mesh { mesh: p }, Shape::Mesh { mesh: q }) = (&x.shape, &y.shape) else {
            panic!("meshes expected");
        };
        assert_eq!((&p.positions, &p.triangles), (&q.positions, &q.triangles));
    }
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn the_gltf_glass_cube_renders_on_the_gpu_as_on_the_cpu() {
    if !gpu_available("the_gltf_glass_cube_renders_on_the_gpu_as_on_the_cpu") {
        return;
    }
    let dir = TempDir::new("gltf-cube-gpu");
    let (bin, root) = glass_cube_doc();
    let scene = small(load_gltf(&write_gltf(&dir, "cube.gltf", &bin, root), None).unwrap());
    // As the glass meshes of tests/meshes.rs: edges of the cube and of its
    // refracted image may land a pixel apart in f32; at this size none do.
    // Max: measured 0 on lavapipe (Mesa 25.0.7), limit 2 (f32 shading and a
    // margin).
    compare("gltf_glass_cube", &scene, 2);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn a_gltf_glass_cube_standing_on_its_floor_renders_alike_on_both_backends() {
    if !gpu_available("a_gltf_glass_cube_standing_on_its_floor_renders_alike_on_both_backends") {
        return;
    }
    // The cube's bottom face in the floor's plane (y = 0), as files from
    // modelling tools arrive: the coincident hits tie and the floor wins
    // (docs/model.md §3.11), on both backends. Before the tie rule the top
    // face and the lower third speckled black and white, differently on each
    // backend (94 % of the pixels within 2 levels).
    let dir = TempDir::new("gltf-cube-standing");
    let (bin, mut root) = glass_cube_doc();
    root["nodes"][1]["translation"] = json!([0.0, 0.5, 0.0]);
    let mut scene = load_gltf(&write_gltf(&dir, "cube.gltf", &bin, root), None).unwrap();
    (scene.render.width, scene.render.height) = (160, 120);
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("overlapping faces in one plane")),
        "the contact is named: {:?}",
        scene.warnings
    );
    // As the lifted cube's comparison above: measured 0 levels at 64x48
    // there, and here at 160x120 with the rule.
    compare("gltf_glass_cube_standing", &scene, 2);
}

// ------------------------------------------------------------ transforms

/// One triangle (glTF coordinates) under the given nodes; node 0 is the root.
fn triangle_doc(nodes: Value) -> (Bin, Value) {
    let mut bin = Bin::default();
    let pos = bin.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let root = json!({
        "scenes": [{"nodes": [0]}],
        "nodes": nodes,
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos}}]}],
    });
    (bin, root)
}

fn only_mesh(s: &Scene) -> &vitrum::scene::Mesh {
    assert_eq!(s.objects.len(), 1);
    let Shape::Mesh { mesh } = &s.objects[0].shape else {
        panic!("a mesh expected");
    };
    mesh
}

/// glTF's +Y up as vitrum's +Z up.
fn z_up(p: [f64; 3]) -> DVec3 {
    DVec3::new(p[0], -p[2], p[1])
}

#[test]
fn node_transforms_compose_parent_times_child_then_turn_y_up_to_z_up() {
    let dir = TempDir::new("gltf-nodes");
    // Parent: a column-major matrix, 90 degrees about +y ((x, y, z) ->
    // (z, y, -x)) after a non-uniform scale (2, 1, 3), then a translation.
    // Child: a translation by (1, 0, 0) and a 90 degree turn about +z.
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let (bin, root) = triangle_doc(json!([
        {"children": [1], "matrix": [0, 0, -2, 0,  0, 1, 0, 0,  3, 0, 0, 0,  5, 6, 7, 1]},
        {"mesh": 0, "translation": [1, 0, 0], "rotation": [0, 0, s, s]},
    ]));
    let path = write_gltf(&dir, "nodes.gltf", &bin, root);
    let scene = load_gltf(&path, None).unwrap();
    let mesh = only_mesh(&scene);
    // By hand: child (rotate about z, then translate), then parent.
    let child = |p: [f64; 3]| [-p[1] + 1.0, p[0], p[2]];
    let parent = |p: [f64; 3]| {
        let q = [2.0 * p[0], p[1], 3.0 * p[2]];
        [q[2] + 5.0, q[1] + 6.0, -q[0] + 7.0]
    };
    for (k, p) in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        .into_iter()
        .enumerate()
    {
        let want = z_up(parent(child(p)));
        let got = mesh.positions[k];
        // f32 quaternion components: about 1e-7.
        assert!((got - want).length() < 1e-6, "vertex {k}: {got} vs {want}");
    }
    assert_eq!(mesh.triangles, [[0, 1, 2]]);
}

#[test]
fn a_mirroring_node_turns_the_winding_round_so_the_normal_stays_outward() {
    let dir = TempDir::new("gltf-mirror");
    let (bin, root) = triangle_doc(json!([{"mesh": 0, "scale": [-1, 1, 1]}]));
    let scene = load_gltf(&write_gltf(&dir, "mirror.gltf", &bin, root), None).unwrap();
    let mesh = only_mesh(&scene);
    // Counter-clockwise about glTF +z, the triangle faces +z (vitrum -y);
    // mirrored in x it still faces that way once the winding is turned.
    let [a, b, c] = mesh.vertices(0);
    let n = (b - a).cross(c - a).normalize();
    assert!((n - DVec3::NEG_Y).length() < 1e-12, "{n}");
    assert_eq!(mesh.triangles, [[0, 2, 1]]);
}

#[test]
fn place_gltf_puts_the_file_under_a_toml_transform_with_prefixed_materials() {
    let dir = TempDir::new("gltf-place");
    let (bin, mut root) = triangle_doc(json!([{"mesh": 0}]));
    root["materials"] =
        json!([{"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}}]);
    root["meshes"][0]["primitives"][0]["material"] = json!(0);
    let path = write_gltf(&dir, "tri.gltf", &bin, root);
    let tf = Transform {
        scale: DVec3::splat(2.0),
        rotation: Transform::rotation_degrees(DVec3::new(0.0, 0.0, 90.0)),
        translate: DVec3::new(0.0, 0.0, 1.0),
    };
    let (mut materials, mut warnings) = (Vec::new(), Vec::new());
    let objects = place_gltf(&path, &tf, &mut materials, &mut warnings).unwrap();
    assert_eq!(materials.len(), 1);
    assert_eq!(materials[0].name, "tri.gltf#red");
    assert_eq!(objects.len(), 1);
    let Shape::Mesh { mesh } = &objects[0].shape else {
        panic!("a mesh expected");
    };
    for (k, p) in [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        .into_iter()
        .enumerate()
    {
        let want = tf.point(z_up(p));
        assert!((mesh.positions[k] - want).length() < 1e-12);
    }
    // Placed twice, the file shares its material.
    place_gltf(&path, &tf, &mut materials, &mut warnings).unwrap();
    assert_eq!(materials.len(), 1);
}

#[test]
fn a_toml_scene_places_a_gltf_file_as_an_object() {
    let dir = TempDir::new("gltf-toml-object");
    let (bin, root) = glass_cube_doc();
    write_gltf(&dir, "cube.gltf", &bin, root);
    let text = |extra: &str| {
        format!(
            "[camera]\nlook_at = [0.0, 0.0, 0.5]\nradius = 6.0\nazimuth = -90.0\nelevation = 20.0\nfov = 40.0\n\
             [materials.red]\ncolor = [1.0, 0.0, 0.0]\n\
             [materials.water]\nior = 1.33\n\
             [[objects]]\ntype = \"gltf\"\nfile = \"cube.gltf\"\ntranslate = [1.0, 2.0, 3.0]\n{extra}"
        )
    };
    let s = support::scene_in(&text(""), dir.path().to_str().unwrap());
    // The TOML's two materials, then the file's floor and glass.
    let names: Vec<&str> = s.materials.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(
        names,
        ["red", "water", "cube.gltf#floor", "cube.gltf#glass"]
    );
    assert_eq!(s.objects.len(), 2);
    let glass = &s.materials[s.objects[1].material];
    assert_eq!(glass.ior, Some(1.5));
    assert!(glass.absorption.is_some());
    // The file's cube (centre at CUBE_LIFT after the axis change) moved by
    // the object's translate; its cameras and lights are not used.
    let Shape::Mesh { mesh } = &s.objects[1].shape else {
        panic!("a mesh expected");
    };
    let (lo, hi) = mesh
        .positions
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(l, h), &p| {
            (l.min(p), h.max(p))
        });
    close(
        (lo + hi) / 2.0,
        DVec3::new(1.0, 2.0, 3.0 + CUBE_LIFT),
        "the cube's centre",
    );
    assert!(s.lights.is_empty());
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("cameras and lights are not used")),
        "{:?}",
        s.warnings
    );
    // `material` replaces the file's materials, `outside` sets the medium.
    let s = support::scene_in(
        &text("material = \"red\"\noutside = \"water\"\n"),
        dir.path().to_str().unwrap(),
    );
    assert_eq!(s.materials.len(), 2);
    assert!(
        s.objects
            .iter()
            .all(|o| o.material == 0 && o.outside == Some(1))
    );
    // A missing file is refused by key and name; an unknown key too.
    let bad = |extra: &str, file: &str| {
        Scene::from_toml_str(&text(extra).replace("cube.gltf", file), dir.path())
            .unwrap_err()
            .to_string()
    };
    let e = bad("", "nothere.glb");
    assert!(
        e.contains("objects[0].file") && e.contains("nothere.glb"),
        "{e}"
    );
    let e = bad("smooth = true\n", "cube.gltf");
    assert!(e.contains("objects[0].smooth"), "{e}");
}

// --------------------------------------------------------------- cameras

fn two_cameras(dir: &TempDir) -> PathBuf {
    let (bin, mut root) = triangle_doc(json!([
        {"mesh": 0, "children": [1, 2]},
        {"camera": 0, "translation": [0, 0, 5]},
        {"camera": 1, "translation": [5, 0, 0], "rotation": [0, std::f64::consts::FRAC_1_SQRT_2, 0, std::f64::consts::FRAC_1_SQRT_2]},
    ]));
    root["cameras"] = json!([
        {"name": "Front", "type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}},
        {"name": "Side", "type": "perspective", "perspective": {"yfov": 0.6, "aspectRatio": 2.0, "znear": 0.1}},
    ]);
    write_gltf(dir, "cameras.gltf", &bin, root)
}

#[test]
fn the_first_camera_in_node_order_is_used_and_another_is_chosen_by_name() {
    let dir = TempDir::new("gltf-cameras");
    let path = two_cameras(&dir);
    let front = load_gltf(&path, None).unwrap();
    close(front.camera.eye, z_up([0.0, 0.0, 5.0]), "Front eye");
    close(front.camera.forward, DVec3::Y, "Front looks along glTF -z");
    assert_eq!((front.render.width, front.render.height), (800, 600));
    let side = load_gltf(&path, Some("Side")).unwrap();
    close(side.camera.eye, z_up([5.0, 0.0, 0.0]), "Side eye");
    // Turned 90 degrees about +y, the camera looks along glTF -x.
    assert!((side.camera.forward - DVec3::NEG_X).length() < 1e-6);
    assert!((side.camera.fov - 0.6f64.to_degrees()).abs() < 1e-12);
    assert_eq!((side.render.width, side.render.height), (800, 400));
}

#[test]
fn an_unknown_camera_is_refused_with_the_names_there_are() {
    let dir = TempDir::new("gltf-camera-unknown");
    let path = two_cameras(&dir);
    let e = load_gltf(&path, Some("Top")).unwrap_err().to_string();
    assert!(
        e.contains("\"Top\"") && e.contains("\"Front\", \"Side\""),
        "{e}"
    );
    assert!(e.contains("cameras.gltf"), "{e}");
}

#[test]
fn without_a_camera_one_frames_the_scene_from_the_front_with_a_warning() {
    let dir = TempDir::new("gltf-no-camera");
    let (bin, root) = triangle_doc(json!([{"mesh": 0}]));
    let s = load_gltf(&write_gltf(&dir, "bare.gltf", &bin, root), None).unwrap();
    // From azimuth -60, elevation 25 (docs/model.md §10.4), at the box.
    let (az, el) = (-60f64.to_radians(), 25f64.to_radians());
    let back = -DVec3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    close(
        s.camera.forward,
        back,
        "looks at the box from the front-right, above",
    );
    assert!(
        s.camera.up.z > 0.0 && s.camera.right.z.abs() < 1e-12,
        "upright"
    );
    assert_eq!(s.camera.fov, 40.0);
    // No light in the file: a headlight at the eye.
    assert_eq!(s.lights.len(), 1);
    close(s.lights[0].position, s.camera.eye, "the headlight");
    assert!(
        s.warnings.iter().any(|w| w.contains("headlight")),
        "{:?}",
        s.warnings
    );
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("no perspective camera")),
        "{:?}",
        s.warnings
    );
}

// ------------------------------------------------ materials and textures

#[test]
fn dispersion_sets_the_abbe_number_and_a_texture_is_baked_linear_times_the_factor() {
    let dir = TempDir::new("gltf-texture");
    let mut bin = Bin::default();
    let pos = bin.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let uv = bin.floats(&[[0.0, 0.0], [1.0, 0.25], [0.5, 1.0]], "VEC2", false, true);
    let texels: [[u8; 3]; 4] = [[255, 128, 0], [10, 20, 30], [200, 100, 50], [0, 0, 255]];
    let mut png = Vec::new();
    {
        let mut e = png::Encoder::new(&mut png, 2, 2);
        e.set_color(png::ColorType::Rgb);
        let mut w = e.write_header().unwrap();
        w.write_image_data(texels.as_flattened()).unwrap();
    }
    let image_view = bin.view(&png, None);
    let root = json!({
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"mesh": 1}],
        "meshes": [
            {"primitives": [{"attributes": {"POSITION": pos, "TEXCOORD_0": uv}, "material": 0}]},
            {"primitives": [{"attributes": {"POSITION": pos}, "material": 1}]},
        ],
        "materials": [
            {"name": "print", "pbrMetallicRoughness": {"baseColorFactor": [0.5, 1, 1, 1], "baseColorTexture": {"index": 0}}},
            {"name": "flint", "pbrMetallicRoughness": {"metallicFactor": 0}, "extensions": {
                "KHR_materials_transmission": {"transmissionFactor": 1},
                "KHR_materials_volume": {"thicknessFactor": 1},
                "KHR_materials_dispersion": {"dispersion": 0.5}}},
        ],
        "textures": [{"source": 0}],
        "images": [{"bufferView": image_view, "mimeType": "image/png"}],
        "extensionsUsed": ["KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_dispersion"],
    });
    let path = write_gltf(&dir, "print.gltf", &bin, root);
    let s = load_gltf(&path, None).unwrap();
    let print = &s.materials[s.objects[0].material];
    let Some(Texture::Image {
        path: tp,
        image,
        repeat,
    }) = &print.texture
    else {
        panic!("an image texture expected: {print:?}");
    };
    assert!(
        tp.to_string_lossy().ends_with("print.gltf#images[0]"),
        "{tp:?}"
    );
    assert_eq!(*repeat, DVec2::ONE);
    let bake = |b: u8, f: f64| {
        let c = f64::from(b) / 255.0;
        let lin = if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        };
        (255.0 * (lin * f).clamp(0.0, 1.0) + 0.5).floor() as u8
    };
    let want: Vec<[u8; 3]> = texels
        .iter()
        .map(|t| [bake(t[0], 0.5), bake(t[1], 1.0), bake(t[2], 1.0)])
        .collect();
    assert_eq!(image.texels, want);
    let Shape::Mesh { mesh } = &s.objects[0].shape else {
        panic!("a mesh expected");
    };
    // (u, 1 - v): vitrum's v points up the image.
    assert_eq!(
        mesh.uvs.as_deref(),
        Some(
            &[
                DVec2::new(0.0, 1.0),
                DVec2::new(1.0, 0.75),
                DVec2::new(0.5, 0.0)
            ][..]
        )
    );
    let flint = &s.materials[s.objects[1].material];
    assert_eq!(
        (flint.ior, flint.abbe, flint.kd),
        (Some(1.5), Some(40.0), 0.0)
    );
    // glTF's default roughness is 1: a highlight of weight 0.
    assert_eq!((flint.ks, flint.p), (0.0, 1.0));
}

#[test]
fn khr_texture_transform_moves_the_base_colour_uv() {
    let dir = TempDir::new("gltf-texture-transform");
    let mut bin = Bin::default();
    let pos = bin.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let uv0 = bin.floats(&[[0.0, 0.0], [1.0, 0.25], [0.5, 1.0]], "VEC2", false, true);
    let uv1 = bin.floats(&[[0.25, 0.5], [0.75, 0.0], [1.0, 1.0]], "VEC2", false, true);
    let mut png = Vec::new();
    {
        let mut e = png::Encoder::new(&mut png, 1, 1);
        e.set_color(png::ColorType::Rgb);
        let mut w = e.write_header().unwrap();
        w.write_image_data(&[200, 100, 50]).unwrap();
    }
    let image_view = bin.view(&png, None);
    let (offset, rotation, scale) = ([0.5, -0.25], 0.3, [2.0, 3.0]);
    let root = json!({
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos, "TEXCOORD_0": uv0, "TEXCOORD_1": uv1}, "material": 0}]}],
        "materials": [{"name": "atlas", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
            "extensions": {"KHR_texture_transform": {"offset": offset, "rotation": rotation, "scale": scale, "texCoord": 1}}}}}],
        "textures": [{"source": 0}],
        "images": [{"bufferView": image_view, "mimeType": "image/png"}],
        "extensionsUsed": ["KHR_texture_transform"],
        "extensionsRequired": ["KHR_texture_transform"],
    });
    let path = write_gltf(&dir, "atlas.gltf", &bin, root);
    let s = load_gltf(&path, None).unwrap();
    let Shape::Mesh { mesh } = &s.objects[0].shape else {
        panic!("a mesh expected");
    };
    // The extension's texCoord picks TEXCOORD_1; then offset + R (scale uv)
    // in glTF's uv space, then (u, 1 - v).
    let (sin, cos) = f64::from(rotation as f32).sin_cos();
    let want: Vec<DVec2> = [[0.25, 0.5], [0.75, 0.0], [1.0, 1.0]]
        .iter()
        .map(|&[u, v]: &[f64; 2]| {
            let (x, y) = (scale[0] * u, scale[1] * v);
            DVec2::new(
                offset[0] + x * cos + y * sin,
                1.0 - (offset[1] - x * sin + y * cos),
            )
        })
        .collect();
    let got = mesh.uvs.as_ref().expect("the mesh has uv");
    for (g, w) in got.iter().zip(&want) {
        assert!((*g - *w).length() < 1e-6, "{got:?} against {want:?}");
    }
    assert!(
        !s.warnings
            .iter()
            .any(|w| w.contains("KHR_texture_transform")),
        "{:?}",
        s.warnings
    );
    // The extension's own example: offset (0, 1), rotation pi/2, scale 1/2
    // uses the lower left quadrant of the image (glTF's v runs down), turned
    // clockwise: uv (0, 0), (1, 0), (0, 1) go to (0, 1), (0, 0.5), (0.5, 1),
    // which vitrum stores as (u, 1 - v).
    let mut bin = Bin::default();
    let pos = bin.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let uv = bin.floats(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], "VEC2", false, true);
    let image_view = bin.view(&png, None);
    let root = json!({
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos, "TEXCOORD_0": uv}, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
            "extensions": {"KHR_texture_transform": {"offset": [0, 1], "rotation": std::f64::consts::FRAC_PI_2, "scale": [0.5, 0.5]}}}}}],
        "textures": [{"source": 0}],
        "images": [{"bufferView": image_view, "mimeType": "image/png"}],
        "extensionsUsed": ["KHR_texture_transform"],
    });
    let s = load_gltf(&write_gltf(&dir, "example.gltf", &bin, root), None).unwrap();
    let Shape::Mesh { mesh } = &s.objects[0].shape else {
        panic!("a mesh expected");
    };
    let got = mesh.uvs.as_ref().expect("the mesh has uv");
    for (g, w) in got.iter().zip([[0.0, 0.0], [0.0, 0.5], [0.5, 0.0]]) {
        assert!((*g - DVec2::from_array(w)).length() < 1e-6, "{got:?}");
    }
}

// ------------------------------------------ unsupported features and errors

#[test]
fn a_required_extension_vitrum_lacks_is_refused_by_name() {
    let dir = TempDir::new("gltf-required");
    let (bin, mut root) = triangle_doc(json!([{"mesh": 0}]));
    // Draco-compressed meshes: vitrum cannot read their vertices.
    root["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
    root["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    let path = write_gltf(&dir, "required.gltf", &bin, root);
    let e = load_gltf(&path, None).unwrap_err().to_string();
    assert!(
        e.contains("extensionsRequired[0]") && e.contains("KHR_draco_mesh_compression"),
        "{e}"
    );
}

#[test]
fn skins_animations_spot_lights_and_unknown_extensions_are_named_in_warnings() {
    let dir = TempDir::new("gltf-unsupported");
    let mut bin = Bin::default();
    let pos = bin.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
    let times = bin.floats(&[[0.0], [1.0]], "SCALAR", true, false);
    let moves = bin.floats(&[[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]], "VEC3", false, false);
    let root = json!({
        "scenes": [{"nodes": [0, 1, 2]}],
        "nodes": [{"mesh": 0, "name": "tri"}, {"name": "bone"},
                  {"name": "spot", "extensions": {"KHR_lights_punctual": {"light": 0}}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": pos}, "material": 0}]}],
        "materials": [{"name": "shiny", "emissiveFactor": [1, 0, 0], "extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1}}}],
        "skins": [{"name": "Armature", "joints": [1]}],
        "animations": [{"name": "Wave",
            "samplers": [{"input": times, "output": moves}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}],
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_clearcoat"],
        "extensions": {"KHR_lights_punctual": {"lights": [{"name": "Key", "type": "spot", "spot": {}}]}},
    });
    let s = load_gltf(&write_gltf(&dir, "rig.gltf", &bin, root), None).unwrap();
    let all = s.warnings.join("\n");
    for words in [
        "skins are not supported: \"Armature\"",
        "animations are not supported: \"Wave\"",
        "light \"Key\"",
        "spot light",
        "extension KHR_materials_clearcoat is not supported",
        "emission is not modelled",
    ] {
        assert!(all.contains(words), "no \"{words}\" in:\n{all}");
    }
    assert!(
        all.lines()
            .all(|l| l.starts_with(&format!("{}", dir.path().join("rig.gltf").display())))
    );
    // The spot light is skipped; with no point light left, the headlight.
    assert_eq!(s.lights.len(), 1);
    assert_eq!(s.lights[0].position, s.camera.eye);
}

/// `load_gltf` on `text` fails naming the file and every one of `words`.
fn refused(dir: &TempDir, name: &str, bytes: impl AsRef<[u8]>, words: &[&str]) {
    dir.write(name, bytes);
    let e = load_gltf(&dir.path().join(name), None)
        .expect_err("a malformed file must be refused")
        .to_string();
    assert!(
        e.contains(name),
        "{name}: the error does not name the file: {e}"
    );
    for w in words {
        assert!(e.contains(w), "{name}: no \"{w}\" in: {e}");
    }
}

/// A triangle document with `edit` applied to its JSON, as text.
fn edited(edit: impl FnOnce(&mut Bin, &mut Value)) -> String {
    let (mut bin, mut root) = triangle_doc(json!([{"mesh": 0}]));
    edit(&mut bin, &mut root);
    let mut root = bin.root(root);
    if root.get("buffers").is_none() {
        root["buffers"] = json!([{
            "byteLength": bin.bytes.len(),
            "uri": format!("data:application/octet-stream;base64,{}", base64(&bin.bytes)),
        }]);
    }
    serde_json::to_string(&root).unwrap()
}

#[test]
fn malformed_files_are_refused_with_the_file_and_the_gltf_path() {
    let dir = TempDir::new("gltf-malformed");
    let e = load_gltf(&dir.path().join("absent.gltf"), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("absent.gltf"), "{e}");
    refused(
        &dir,
        "syntax.gltf",
        "{\n  \"asset\": {\"version\": \"2.0\"},\n  oops\n}",
        &["malformed glTF JSON", "line 3"],
    );
    refused(&dir, "short.glb", b"glTF\x02\0\0\0\x08\0\0\0", &["GLB"]);
    refused(
        &dir,
        "version.gltf",
        r#"{"asset": {"version": "1.0"}}"#,
        &["asset.version"],
    );
    refused(
        &dir,
        "buffer.gltf",
        edited(|_, r| r["buffers"] = json!([{"byteLength": 36, "uri": "missing.bin"}])),
        &["buffers[0]", "missing.bin"],
    );
    refused(
        &dir,
        "position.gltf",
        edited(|_, r| r["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(7)),
        &["meshes[0].primitives[0].attributes.POSITION", "accessor 7"],
    );
    refused(
        &dir,
        "count.gltf",
        edited(|b, _| b.accessors[0]["count"] = json!(1000)),
        &["meshes[0].primitives[0].attributes.POSITION", "do not fit"],
    );
    refused(
        &dir,
        "huge.gltf",
        edited(|b, _| b.accessors[0]["count"] = json!(4_000_000_000u64)),
        // Refused from the accessors' counts, before any data is read: the
        // triangles such a count would make pass the mesh limit.
        &[
            "meshes[0].primitives[0]",
            "1333333333 triangles",
            "at most 20000000",
        ],
    );
    refused(
        &dir,
        "indices.gltf",
        edited(|b, r| {
            let i = b.indices(&[[0, 1, 99]]);
            r["meshes"][0]["primitives"][0]["indices"] = json!(i);
        }),
        &["meshes[0].primitives[0].indices", "99"],
    );
    refused(
        &dir,
        "nan.gltf",
        edited(|b, r| {
            let p = b.positions(&[[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]]);
            b.accessors[p]["min"] = json!([0, 0, 0]);
            b.accessors[p]["max"] = json!([1, 1, 0]);
            r["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(p);
        }),
        &[
            "meshes[0].primitives[0].attributes.POSITION",
            "vertex 1 is not finite",
        ],
    );
    refused(
        &dir,
        "cycle.gltf",
        edited(|_, r| r["nodes"] = json!([{"mesh": 0, "children": [1]}, {"children": [0]}])),
        &["nodes[0]", "reached twice"],
    );
    refused(
        &dir,
        "camera.gltf",
        edited(|_, r| {
            r["cameras"] = json!([{"type": "perspective", "orthographic": {"xmag": 1, "ymag": 1, "zfar": 2, "znear": 1}}]);
            r["nodes"][0]["camera"] = json!(0);
        }),
        &["cameras[0]", "\"perspective\" object"],
    );
    refused(
        &dir,
        "image.gltf",
        edited(|_, r| r["images"] = json!([{"bufferView": 0}])),
        &["images[0]", "mimeType"],
    );
    refused(
        &dir,
        "material.gltf",
        edited(|_, r| {
            r["materials"] = json!([{"pbrMetallicRoughness": {"roughnessFactor": 2}}]);
            r["meshes"][0]["primitives"][0]["material"] = json!(0);
        }),
        &[
            "materials[0].pbrMetallicRoughness.roughnessFactor",
            "[0, 1]",
        ],
    );
    refused(
        &dir,
        "ior.gltf",
        edited(|_, r| {
            r["materials"] = json!([{"extensions": {"KHR_materials_ior": {"ior": 0.5}}}]);
            r["meshes"][0]["primitives"][0]["material"] = json!(0);
        }),
        &["KHR_materials_ior.ior", "0 or"],
    );
}

// ------------------------------------------------------------ the CLI

#[test]
fn vitrum_render_reads_gltf_and_takes_camera_only_for_it() {
    let dir = TempDir::new("gltf-cli");
    two_cameras(&dir);
    let o = vitrum(
        &dir,
        &[
            "render",
            "cameras.gltf",
            "--camera",
            "Side",
            "--backend",
            "cpu",
            "--width",
            "16",
            "--height",
            "8",
            "-o",
            "side.png",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("side.png").exists());
    let o = vitrum(
        &dir,
        &[
            "render",
            "cameras.gltf",
            "--camera",
            "Top",
            "--backend",
            "cpu",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("\"Front\", \"Side\""));
    dir.write(
        "s.toml",
        "[camera]\neye = [0, -5, 0]\nlook_at = [0, 0, 0]\n",
    );
    let o = vitrum(
        &dir,
        &["render", "s.toml", "--camera", "Side", "--backend", "cpu"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--camera"));
}

#[test]
fn no_truncation_or_flipped_byte_of_a_glb_makes_the_loader_panic() {
    let dir = TempDir::new("gltf-fuzz");
    let (bin, root) = glass_cube_doc();
    let bytes = std::fs::read(write_glb(&dir, "cube.glb", &bin, root)).unwrap();
    let path = dir.path().join("bad.glb");
    let mut refused = 0;
    for k in 0..bytes.len() {
        for bad in [bytes[..k].to_vec(), {
            let mut b = bytes.clone();
            b[k] ^= 0xff;
            b
        }] {
            std::fs::write(&path, bad).unwrap();
            // Each is loaded or refused; a panic fails the test.
            if load_gltf(&path, None).is_err() {
                refused += 1;
            }
        }
    }
    // Every truncation is refused, and most flips.
    assert!(
        refused > bytes.len(),
        "{refused} of {} refused",
        2 * bytes.len()
    );
}

// ------------------------------------------------------------ instances

/// Five nodes drawing the glass cube (with vertex normals, so it is shaded
/// smooth) under different transforms, a mirror among them, over the
/// floor; `shared` draws one mesh from every node, otherwise each node has
/// its own mesh with its own copy of the data.
fn five_cubes_doc(shared: bool) -> (Bin, Value) {
    let mut bin = Bin::default();
    let f = floor();
    let fp: Vec<[f32; 3]> = f.positions.iter().map(|&p| to_gltf(p)).collect();
    let floor_pos = bin.positions(&fp);
    let floor_ind = bin.indices(&f.triangles);
    let cube = unit_cube();
    let cp: Vec<[f32; 3]> = cube.positions.iter().map(|&p| to_gltf(p)).collect();
    let cn: Vec<[f32; 3]> = cube
        .positions
        .iter()
        .map(|&p| to_gltf(p.normalize()))
        .collect();
    let mut meshes = vec![
        json!({"primitives": [{"attributes": {"POSITION": floor_pos}, "indices": floor_ind, "material": 0}]}),
    ];
    for _ in 0..if shared { 1 } else { 5 } {
        let pos = bin.positions(&cp);
        let nor = bin.floats(&cn, "VEC3", false, true);
        let ind = bin.indices(&cube.triangles);
        meshes.push(json!({"primitives": [{"attributes": {"POSITION": pos, "NORMAL": nor}, "indices": ind, "material": 1}]}));
    }
    let s = std::f64::consts::FRAC_1_SQRT_2 as f32;
    let places = [
        json!({"translation": [-1.2, 0.4, 0.3], "scale": [0.4, 0.4, 0.4]}),
        json!({"translation": [0.0, 0.5, 0.0], "scale": [0.5, 0.8, 0.3], "rotation": [0.0, s, 0.0, s]}),
        json!({"translation": [1.2, 0.45, 0.2], "scale": [-0.45, 0.45, 0.45]}),
        json!({"translation": [-0.6, 0.3, -0.9], "rotation": [0.2, 0.1, 0.3, 0.927]}),
        json!({"matrix": [0.3, 0.1, 0.0, 0.0,  0.0, 0.35, 0.05, 0.0,  0.0, 0.0, 0.3, 0.0,  0.7, 0.3, -0.8, 1.0]}),
    ];
    let mut nodes = vec![json!({"mesh": 0})];
    for (k, p) in places.iter().enumerate() {
        let mut n = p.clone();
        n["mesh"] = json!(if shared { 1 } else { 1 + k });
        nodes.push(n);
    }
    nodes.push(json!({"name": "eye", "camera": 0, "translation": to_gltf(EYE)}));
    nodes.push(json!({"name": "lamp", "translation": to_gltf(LIGHT), "extensions": {"KHR_lights_punctual": {"light": 0}}}));
    let root = json!({
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [
            {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.4, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.5}},
            {"name": "glass",
             "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.0},
             "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1.0}, "KHR_materials_ior": {"ior": 1.5}}},
        ],
        "cameras": [{"name": "eye", "type": "perspective", "perspective": {"yfov": YFOV, "aspectRatio": 1.5, "znear": 0.01}}],
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_transmission", "KHR_materials_ior"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"name": "lamp", "type": "point", "color": LIGHT_COLOR, "intensity": CANDELA},
        ]}},
    });
    (bin, root)
}

#[test]
fn nodes_drawing_one_mesh_are_instances_that_render_as_copies_to_the_bit() {
    let dir = TempDir::new("gltf-instances");
    let (bin, root) = five_cubes_doc(true);
    let shared = small(load_gltf(&write_gltf(&dir, "shared.gltf", &bin, root), None).unwrap());
    let (bin, root) = five_cubes_doc(false);
    let copies = small(load_gltf(&write_gltf(&dir, "copies.gltf", &bin, root), None).unwrap());
    let instances = |s: &Scene| {
        s.objects
            .iter()
            .filter(|o| matches!(o.shape, Shape::Instance { .. }))
            .count()
    };
    // The mirrored node is an instance of the mirrored winding, alone with
    // it: a plain mesh; the other four share the mesh.
    assert_eq!(instances(&shared), 4);
    assert_eq!(instances(&copies), 0);
    assert_eq!(shared.mesh_triangles(), 2 + 2 * 12);
    assert_eq!(copies.mesh_triangles(), 2 + 5 * 12);
    assert_eq!(shared.placed_triangles(), copies.placed_triangles());
    let a = cpu_image(&shared);
    let b = cpu_image(&copies);
    assert!(a.rgb8 == b.rgb8, "instances and copies render differently");
    let mut bare = shared.clone();
    bare.objects.truncate(1);
    assert!(
        cpu_image(&bare).rgb8 != a.rgb8,
        "the cubes are in the picture"
    );
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn gltf_instances_render_on_the_gpu_as_on_the_cpu() {
    if !gpu_available("gltf_instances_render_on_the_gpu_as_on_the_cpu") {
        return;
    }
    let dir = TempDir::new("gltf-instances-gpu");
    let (bin, root) = five_cubes_doc(true);
    let scene = small(load_gltf(&write_gltf(&dir, "shared.gltf", &bin, root), None).unwrap());
    compare("gltf_instances", &scene, 4);
}
