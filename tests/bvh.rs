//! The BVH against brute force: random triangle soups (written as OBJ
//! meshes) with random spheres give every ray the same nearest hit and the
//! same crossings through the tree as with each triangle its own object and
//! every object tested (proptest on the CPU, fixed seeds on the GPU); and
//! the tree `SceneBvh` builds over a 10^4-triangle mesh keeps its invariants.

mod support;

use glam::{DVec2, DVec3};
use proptest::prelude::*;
use support::cli::TempDir;
use support::gpu::{SHARE_OVER_2, gpu_available, gpu_render_with};
use support::mesh::{Tessellation, grid, v3};
use vitrum::Scene;
use vitrum::accel::{Accel, MAX_DEPTH, MAX_LEAF, Prim, SceneBvh};
use vitrum::cpu::{Geometry, Ray};
use vitrum::gpu::GpuOptions;
use vitrum::image::difference;
use vitrum::scene::{Object, Shape};

/// Camera, lights and materials around the soup's box [-1, 1]^3.
fn head(size: u32, depth: u32) -> String {
    format!(
        "ambient = [0.1, 0.1, 0.1]\nbackground = [0.3, 0.45, 0.7]\n\
         [render]\nwidth = {size}\nheight = {size}\nmax_depth = {depth}\n\
         [camera]\nlook_at = [0, 0, 0]\nradius = 5\nazimuth = -70\nelevation = 25\nfov = 40\n\
         [[lights]]\nposition = [3, -4, 6]\nintensity = [0.8, 0.8, 0.75]\n\
         [materials.shiny]\ncolor = [0.9, 0.5, 0.3]\nkd = 0.7\nks = 0.3\np = 20\n\
         [materials.glass]\ncolor = [0.95, 0.97, 1.0]\nkd = 0.05\nks = 0.8\np = 60\nior = 1.5\n"
    )
}

/// The soup as one mesh (object 0), then the spheres, a tilted ring below
/// and an unclipped hyperboloid (no box: beside the tree), from `dir`.
fn soup_scene(dir: &TempDir, soup: &Tessellation, spheres: &[(DVec3, f64)], size: u32) -> Scene {
    soup.write(dir, "soup.obj");
    let mut toml = head(size, 2);
    toml += "[[objects]]\ntype = \"mesh\"\nfile = \"soup.obj\"\nmaterial = \"shiny\"\n";
    for (c, r) in spheres {
        toml += &format!(
            "[[objects]]\ntype = \"sphere\"\ncenter = {}\nradius = {r:?}\nmaterial = \"glass\"\n",
            v3(*c)
        );
    }
    toml += "[[objects]]\ntype = \"disk\"\ncenter = [0, 0, -1.2]\nradius = 2\ninner_radius = 0.3\n\
             rotate = [10, -5, 0]\nmaterial = \"shiny\"\n\
             [[objects]]\ntype = \"hyperboloid\"\ncenter = [1.5, 2.5, 0]\naxes = [0.3, 0.3, 0.6]\n\
             material = \"shiny\"\n";
    support::scene_in(&toml, dir.path().to_str().unwrap())
}

/// The same scene with each mesh triangle its own `triangle` object (the
/// same vertices, the uv a triangle has without `uv`), in the mesh's order,
/// then the other objects: object `k < n` is triangle `k`.
fn one_by_one(scene: &Scene) -> Scene {
    let mut out = scene.clone();
    out.objects.clear();
    for o in &scene.objects {
        match &o.shape {
            Shape::Mesh { mesh } => out
                .objects
                .extend((0..mesh.triangles.len()).map(|k| Object {
                    shape: Shape::Triangle {
                        vertices: mesh.vertices(k),
                        uv: [DVec2::ZERO, DVec2::X, DVec2::Y],
                    },
                    ..o.clone()
                })),
            _ => out.objects.push(o.clone()),
        }
    }
    out.object_sources = (0..out.objects.len()).collect();
    out.warnings.clear();
    out
}

/// Independent triangles from `corners` and edge vectors scaled by `s`.
fn soup(tris: &[(DVec3, DVec3, DVec3, f64)]) -> Tessellation {
    let mut t = Tessellation::default();
    for (k, &(a, e, f, s)) in tris.iter().enumerate() {
        t.positions.extend([a, a + s * e, a + s * f]);
        let i = 3 * k as u32;
        t.triangles.push([i, i + 1, i + 2]);
    }
    t
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

/// Nearest hit and crossings of one ray through the tree (`bvh`, over the
/// mesh scene) and through every object (`list`, over `one_by_one`).
fn check_ray(bvh: &Geometry, list: &Geometry, n: usize, ray: &Ray) -> Result<(), TestCaseError> {
    // The brute-force object a mesh-scene hit stands for.
    let flat = |object: usize, prim: u32| match object {
        0 => prim as usize,
        i => n + i - 1,
    };
    match (bvh.nearest(ray), list.nearest(ray)) {
        (None, None) => {}
        (Some(a), Some(b)) => {
            prop_assert!(
                relative(a.t, b.t) <= 1e-12,
                "t {} vs {} for {ray:?}",
                a.t,
                b.t
            );
            let scale = a.point.p.abs().max_element().max(1.0);
            prop_assert!(
                (a.point.p - b.point.p).abs().max_element() <= 1e-12 * scale,
                "point {} vs {} for {ray:?}",
                a.point.p,
                b.point.p
            );
            // Where two surfaces cross at the same t, either is right.
            let mut near = Vec::new();
            list.all_crossings(ray, f64::INFINITY, |t, o, _| {
                if relative(t, b.t) <= 1e-9 {
                    near.push(o);
                }
                true
            });
            near.sort_unstable();
            near.dedup();
            if near.len() <= 1 {
                prop_assert_eq!(flat(a.object, a.prim), b.object, "object for {:?}", ray);
            }
        }
        (a, b) => prop_assert!(
            false,
            "tree hit {:?}, brute force {:?} for {ray:?}",
            a.map(|h| h.t),
            b.map(|h| h.t)
        ),
    }
    let crossings = |g: &Geometry| {
        let mut ts = Vec::new();
        g.all_crossings(ray, f64::INFINITY, |t, _, _| {
            ts.push(t);
            true
        });
        ts.sort_by(f64::total_cmp);
        ts
    };
    let (a, b) = (crossings(bvh), crossings(list));
    prop_assert_eq!(
        a.len(),
        b.len(),
        "crossings {:?} vs {:?} for {:?}",
        a,
        b,
        ray
    );
    for (x, y) in a.iter().zip(&b) {
        prop_assert!(
            relative(*x, *y) <= 1e-12,
            "crossings {a:?} vs {b:?} for {ray:?}"
        );
    }
    Ok(())
}

fn point(r: f64) -> impl Strategy<Value = DVec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// A triangle's corner, edge directions and size, its area kept away from
/// zero (the loader drops zero-area faces, and shrinking heads there).
fn triangle() -> impl Strategy<Value = (DVec3, DVec3, DVec3, f64)> {
    (point(1.0), point(1.0), point(1.0), 0.01..1.0f64)
        .prop_filter("a triangle with an area", |(_, e, f, _)| {
            e.cross(*f).length() > 1e-3
        })
}

/// A ray's recipe: origin, a triangle and barycentrics to aim at, a random
/// direction, and the mode (0 random direction, 1 at the triangle's
/// interior, 2 at its first vertex, 3 along an axis through the interior).
type RaySpec = (DVec3, prop::sample::Index, f64, f64, DVec3, u8);

/// The ray, and whether it must hit something: aimed at a point of a
/// triangle at least 1e-6 (in barycentrics) inside its edges.
fn make_ray(soup: &Tessellation, (o, k, b, c, d, mode): &RaySpec) -> Option<(Ray, bool)> {
    let [p0, p1, p2] = soup.vertices(k.index(soup.triangles.len()));
    let (b, c) = if b + c > 1.0 {
        (1.0 - b, 1.0 - c)
    } else {
        (*b, *c)
    };
    let inside = p0 + b * (p1 - p0) + c * (p2 - p0);
    let interior = b.min(c).min(1.0 - b - c) > 1e-6;
    let (origin, dir, must) = match mode {
        0 => (*o, *d, false),
        1 => (*o, inside - *o, interior),
        2 => (*o, p0 - *o, false),
        _ => {
            let axis = DVec3::AXES[(o.x.abs() * 3.0) as usize % 3] * o.y.signum();
            (inside - 3.0 * axis, axis, interior)
        }
    };
    let dir = dir.try_normalize()?;
    Some((Ray { origin, dir }, must))
}

proptest! {
    // 64 cases unless PROPTEST_CASES says otherwise; a failing case is
    // printed (shrunk), not stored.
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|n| n.parse().ok())
            .unwrap_or(64),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn the_bvh_finds_what_brute_force_finds_on_the_cpu(
        tris in prop::collection::vec(triangle(), 1..300),
        spheres in prop::collection::vec((point(1.0), 0.05..0.5f64), 0..4),
        rays in prop::collection::vec(
            (point(3.0), any::<prop::sample::Index>(), 0.0..1.0f64, 0.0..1.0f64, point(1.0), 0..4u8),
            64,
        ),
    ) {
        let dir = TempDir::new("bvh-vs-brute-force");
        let soup = soup(&tris);
        let scene = soup_scene(&dir, &soup, &spheres, 16);
        let Shape::Mesh { mesh } = &scene.objects[0].shape else { panic!("object 0 is the mesh") };
        // The OBJ reader gives back every triangle, digit for digit.
        prop_assert_eq!(mesh.triangles.len(), soup.triangles.len());
        for k in 0..soup.triangles.len() {
            prop_assert_eq!(mesh.vertices(k), soup.vertices(k));
        }
        let flat = one_by_one(&scene);
        let bvh = Geometry::with_accel(&scene, Accel::Bvh);
        let list = Geometry::with_accel(&flat, Accel::List);
        prop_assert!(bvh.has_bvh() && !list.has_bvh());
        for spec in &rays {
            let Some((ray, must)) = make_ray(&soup, spec) else { continue };
            // A ray aimed inside a triangle meets it or something before.
            prop_assert!(!must || list.nearest(&ray).is_some(), "{:?} misses", ray);
            check_ray(&bvh, &list, soup.triangles.len(), &ray)?;
        }
    }
}

/// A small deterministic generator (splitmix64) for the fixed-seed scenes.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn point(&mut self, r: f64) -> DVec3 {
        DVec3::new(self.unit(), self.unit(), self.unit()) * (2.0 * r) - r
    }
}

/// GPU: the soup through the tree against every triangle in the loops.
fn gpu_bvh_against_lists(seed: u64) {
    let name = format!("bvh_gpu_seed_{seed}");
    if !gpu_available(&name) {
        return;
    }
    let mut rng = Rng(seed);
    let tris: Vec<_> = (0..200)
        .map(|_| {
            (
                rng.point(1.0),
                rng.point(1.0),
                rng.point(1.0),
                0.05 + 0.5 * rng.unit(),
            )
        })
        .collect();
    let spheres: Vec<_> = (0..3)
        .map(|_| (rng.point(0.8), 0.15 + 0.3 * rng.unit()))
        .collect();
    let dir = TempDir::new(&name);
    let scene = soup_scene(&dir, &soup(&tris), &spheres, 48);
    let flat = one_by_one(&scene);
    assert!(flat.objects.len() > vitrum::gpu::MAX_LIST_OBJECTS);
    let bvh = gpu_render_with(
        &scene,
        &GpuOptions {
            accel: Accel::Bvh,
            ..Default::default()
        },
    );
    // More objects than the unrolled lists take: the loops test them all.
    let list = gpu_render_with(
        &flat,
        &GpuOptions {
            accel: Accel::List,
            loops: true,
            ..Default::default()
        },
    );
    let d = difference(&list.image, &bvh.image).unwrap();
    let differ = (list.image.rgb8.chunks_exact(3))
        .zip(bvh.image.rgb8.chunks_exact(3))
        .filter(|(a, b)| a != b)
        .count();
    eprintln!(
        "{name}: {differ} pixels differ, {:.3}% over 2/255, max {}; gpu bvh {:.2} s, list {:.2} s",
        100.0 * d.share_over(2),
        d.max_abs,
        bvh.seconds,
        list.seconds
    );
    // Both sides are the GPU's f32 with the same triangle test, so only a
    // tie between two surfaces can part them, by a surface's contrast
    // against another. None did: measured 0 pixels differing (max 0) for
    // both seeds on lavapipe (Mesa 25.0.7); limit 2 levels, a margin for
    // another compiler's scheduling of the same arithmetic.
    assert!(
        d.share_over(2) <= SHARE_OVER_2 && d.max_abs <= 2,
        "{name}: the tree and the loops differ: {:.3}% over 2/255, max {}",
        100.0 * d.share_over(2),
        d.max_abs
    );
    // A real picture: the soup covers a good part of the image.
    let background = [0.3, 0.45, 0.7].map(vitrum::cpu::quantize);
    let covered = (list.image.rgb8.chunks_exact(3))
        .filter(|p| **p != background)
        .count();
    assert!(covered > 48 * 48 / 8, "{covered} pixels show the soup");
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn the_bvh_finds_what_the_loops_find_on_the_gpu_seed_1() {
    gpu_bvh_against_lists(1);
}

#[cfg_attr(
    vitrum_no_gpu,
    ignore = "no Vulkan driver: install mesa-vulkan-drivers"
)]
#[test]
fn the_bvh_finds_what_the_loops_find_on_the_gpu_seed_2() {
    gpu_bvh_against_lists(2);
}

/// Walks the tree from node `k`: checks that children follow their parent
/// and lie in its box and that a leaf's box holds its primitives' boxes;
/// collects the primitives; returns the deepest level below.
fn walk(
    t: &SceneBvh,
    boxes: &dyn Fn(Prim) -> (DVec3, DVec3),
    k: usize,
    depth: usize,
    seen: &mut Vec<Prim>,
) -> usize {
    let nodes = &t.bvh.nodes;
    let n = &nodes[k];
    let inside = |lo: DVec3, hi: DVec3| n.lo.cmple(lo).all() && n.hi.cmpge(hi).all();
    if n.count > 0 {
        for &p in &t.prims[n.offset as usize..(n.offset + n.count) as usize] {
            let (lo, hi) = boxes(p);
            assert!(inside(lo, hi), "leaf {k} does not hold {p:?}");
            seen.push(p);
        }
        return depth;
    }
    let mut deepest = depth;
    for child in [k + 1, n.offset as usize] {
        assert!(child > k && child < nodes.len(), "node {k}: child {child}");
        let c = &nodes[child];
        assert!(
            inside(c.lo, c.hi),
            "node {child} sticks out of its parent {k}"
        );
        deepest = deepest.max(walk(t, boxes, child, depth + 1, seen));
    }
    deepest
}

#[test]
fn the_scene_bvh_over_a_large_mesh_keeps_its_invariants() {
    // A wavy sheet of 100 x 50 quads: 10^4 triangles, with two spheres and
    // an unclipped hyperboloid (no box: tested beside the tree).
    let sheet = grid(100, 50, false, |u, v| {
        DVec3::new(
            4.0 * u - 2.0,
            2.0 * v - 1.0,
            0.2 * (9.0 * u).sin() * (7.0 * v).cos(),
        )
    });
    assert_eq!(sheet.triangles.len(), 10_000);
    let dir = TempDir::new("bvh-invariants");
    sheet.write(&dir, "sheet.obj");
    let toml = head(16, 2)
        + "[[objects]]\ntype = \"mesh\"\nfile = \"sheet.obj\"\nmaterial = \"shiny\"\n\
           [[objects]]\ntype = \"sphere\"\ncenter = [0, 0, 0.5]\nradius = 0.3\nmaterial = \"glass\"\n\
           [[objects]]\ntype = \"hyperboloid\"\ncenter = [5, 5, 0]\naxes = [0.2, 0.2, 0.5]\nmaterial = \"shiny\"\n\
           [[objects]]\ntype = \"sphere\"\ncenter = [1, 0.5, 0.4]\nradius = 0.2\nmaterial = \"glass\"\n";
    let scene = support::scene_in(&toml, dir.path().to_str().unwrap());
    let tree = SceneBvh::new(&scene, &|_, _| {});
    assert_eq!(tree.unbounded, [2]);

    let boxes = |p: Prim| match &scene.objects[p.object as usize].shape {
        Shape::Mesh { mesh } => {
            let v = mesh.vertices(p.index as usize);
            (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
        }
        s => s.culling_box().expect("a bounded primitive"),
    };
    let mut seen = Vec::new();
    let depth = walk(&tree, &boxes, 0, 0, &mut seen);
    assert!(depth < MAX_DEPTH, "depth {depth}");

    // Every primitive exactly once: the 10^4 triangles and the two spheres.
    let key = |p: &Prim| (p.object, p.index);
    seen.sort_by_key(key);
    let mut want: Vec<Prim> = (0..10_000).map(|index| Prim { object: 0, index }).collect();
    want.extend([1, 3].map(|object| Prim { object, index: 0 }));
    assert_eq!(seen, want);
    assert_eq!(tree.prims.len(), want.len());

    // A binary tree: 2 leaves - 1 nodes. Nothing here forces a leaf past
    // MAX_LEAF (no coincident centroids, far from the depth limit).
    let leaves: Vec<_> = tree.bvh.nodes.iter().filter(|n| n.count > 0).collect();
    assert_eq!(tree.bvh.nodes.len(), 2 * leaves.len() - 1);
    assert!(leaves.iter().all(|n| n.count as usize <= MAX_LEAF));
    eprintln!(
        "bvh: {} nodes, {} leaves, depth {depth}",
        tree.bvh.nodes.len(),
        leaves.len()
    );
}

#[test]
fn a_bvh_of_only_unbounded_objects_renders() {
    // Four unclipped hyperboloids: more objects than the CPU's lists take,
    // so it builds a BVH, but none is bounded, so the tree is empty and
    // every one is tested on every ray (found by random_scenes).
    let mut text = String::from(
        "[render]\nwidth = 16\nheight = 12\n\
         [camera]\nlook_at = [0.0, 0.0, 0.0]\nradius = 12.0\nazimuth = -90.0\nelevation = 10.0\nfov = 40.0\n\
         [[lights]]\nposition = [0.0, -10.0, 5.0]\nintensity = [1.0, 1.0, 1.0]\n\
         [materials.m]\nkd = 0.8\n",
    );
    for x in [-3.0, -1.0, 1.0, 3.0] {
        text += &format!(
            "[[objects]]\ntype = \"hyperboloid\"\ncenter = [{x:?}, 0.0, 0.0]\naxes = [0.3, 0.3, 1.0]\nmaterial = \"m\"\n"
        );
    }
    let s = vitrum::Scene::from_toml_str(&text, ".").unwrap();
    let bvh = vitrum::cpu::render(
        &s,
        &vitrum::cpu::CpuOptions {
            accel: vitrum::accel::Accel::Bvh,
            ..Default::default()
        },
    )
    .unwrap();
    let lists = vitrum::cpu::render(
        &s,
        &vitrum::cpu::CpuOptions {
            accel: vitrum::accel::Accel::List,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(bvh.image, lists.image);
    assert!(
        bvh.image.rgb8.iter().any(|&b| b > 0),
        "the hyperboloids are seen"
    );
}
