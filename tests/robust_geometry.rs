//! Robust geometry on both backends. (a) Watertight triangles: rays through
//! an edge or vertex shared by two triangles never pass between them — exact
//! rays through `Geometry::nearest` in f64, and GPU pixel rays that cross a
//! shared edge within f32 rounding. (b) pbrt-v4's re-intersection test: rays
//! spawned from hits on random primitives with log-uniform sizes 1e-4..1e4,
//! by the tracer's own `Hit::spawn_ray`, never find their own surface again
//! near t = 0, and rays into a closed ellipsoid first hit its far side.

mod support;

use glam::{DMat3, DVec3};
use support::gpu::{gpu_available, gpu_render};
use support::scene;
use vitrum::Scene;
use vitrum::cpu::{Geometry, Hit, Ray};
use vitrum::scene::{Object, Shape, builtin};

/// SplitMix64: a tiny deterministic generator, so every failure reproduces.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Log-uniform in [lo, hi).
    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi / lo).ln() * self.uniform()).exp()
    }

    /// An integer in `lo..=hi`.
    fn int(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next() % (hi - lo + 1) as u64) as i64
    }

    fn cube(&mut self) -> DVec3 {
        DVec3::new(
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
        )
    }

    /// Uniform on the unit sphere.
    fn unit(&mut self) -> DVec3 {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, std::f64::consts::TAU);
        let r = (1.0 - z * z).sqrt();
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
    }
}

/// The built-in `glass` scene with its objects replaced (material 0 for all).
fn scene_of(shapes: impl IntoIterator<Item = (Shape, bool)>) -> Scene {
    let mut s = builtin("glass").unwrap().load().unwrap();
    s.objects = shapes
        .into_iter()
        .map(|(shape, flip_normal)| Object {
            shape,
            material: 0,
            outside: None,
            flip_normal,
        })
        .collect();
    s
}

fn triangle(a: DVec3, b: DVec3, c: DVec3) -> Shape {
    Shape::Triangle {
        vertices: [a, b, c],
        uv: [glam::DVec2::ZERO, glam::DVec2::X, glam::DVec2::Y],
    }
}

// ---- (a) watertight triangles, CPU

/// The glass scene's table alone: two triangles sharing the diagonal from
/// (-5, -5, 0) to (5, 5, 0), and those two corners.
fn table() -> Scene {
    let mut s = builtin("glass").unwrap().load().unwrap();
    s.objects.truncate(2);
    let v = |i: usize| match s.objects[i].shape {
        Shape::Triangle { vertices, .. } => vertices,
        _ => panic!("the glass scene's first two objects are the table"),
    };
    let (a, b) = (DVec3::new(-5.0, -5.0, 0.0), DVec3::new(5.0, 5.0, 0.0));
    assert!(v(0).contains(&a) && v(0).contains(&b) && v(1).contains(&a) && v(1).contains(&b));
    s
}

/// A ray whose line passes exactly through `q`: a direction of multiples of
/// 1/64 whose largest component is +-1 (z here, so it crosses the table),
/// and an origin `q - 2^m dir`. Every step is exact in f64, the shear of the
/// watertight test too (its factors are ratios to a power of two).
fn exact_ray_through(q: DVec3, rng: &mut Rng) -> Ray {
    let side = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
    let dir = DVec3::new(
        rng.int(-64, 64) as f64 / 64.0,
        rng.int(-64, 64) as f64 / 64.0,
        side,
    );
    let s = 2f64.powi(rng.int(-3, 4) as i32);
    let origin = q - s * dir;
    assert_eq!(
        origin + s * dir,
        q,
        "the ray's line must pass exactly through q"
    );
    Ray { origin, dir }
}

fn assert_hits_table(g: &Geometry, ray: &Ray, what: &str) {
    let hit = g.nearest(ray);
    assert!(
        hit.is_some_and(|h| h.object < 2),
        "{what}: the ray {ray:?} passed between the table's triangles"
    );
}

#[test]
fn exact_rays_through_the_tables_shared_edge_never_miss() {
    let s = table();
    let g = Geometry::new(&s);
    let mut rng = Rng(1);
    for _ in 0..100_000 {
        // x = y = -5 + 10 k / 2^20: exactly on the diagonal, ends included.
        let k = rng.int(0, 1 << 20) as f64;
        let q =
            DVec3::new(-5.0, -5.0, 0.0) + DVec3::new(10.0, 10.0, 0.0) * (k / f64::from(1 << 20));
        assert_eq!(q.x, q.y);
        assert_hits_table(&g, &exact_ray_through(q, &mut rng), "shared edge");
    }
}

#[test]
fn unit_rays_at_points_of_the_tables_shared_edge_never_miss() {
    // Points on the diagonal rounded to f64 and unit directions: the ray
    // passes within rounding of the edge, where a non-watertight test leaks.
    let s = table();
    let g = Geometry::new(&s);
    let (a, b) = (DVec3::new(-5.0, -5.0, 0.0), DVec3::new(5.0, 5.0, 0.0));
    let mut rng = Rng(2);
    for _ in 0..100_000 {
        let q = a + (b - a) * rng.range(0.01, 0.99);
        let mut d = rng.unit();
        if d.z.abs() < 0.05 {
            continue;
        }
        if rng.uniform() < 0.5 {
            d = -d;
        }
        let ray = Ray {
            origin: q - rng.log_uniform(1e-3, 1e3) * d,
            dir: d,
        };
        assert_hits_table(&g, &ray, "near the shared edge");
    }
}

#[test]
fn exact_rays_through_the_tables_vertices_never_miss() {
    // The diagonal's ends are the vertices both triangles share; the other
    // two corners belong to one each. Edges are inclusive (docs/model.md §8), so a
    // ray exactly through a corner hits.
    let s = table();
    let g = Geometry::new(&s);
    let mut rng = Rng(3);
    for corner in [(-5.0, -5.0), (5.0, 5.0), (5.0, -5.0), (-5.0, 5.0)] {
        let q = DVec3::new(corner.0, corner.1, 0.0);
        for _ in 0..20_000 {
            assert_hits_table(&g, &exact_ray_through(q, &mut rng), "corner {corner:?}");
        }
    }
}

/// Möller–Trumbore with inclusive edges, the test vitrum used before, kept
/// only to show that the rays below do probe the edge: it lets some through.
fn moller_trumbore(v: [DVec3; 3], ray: &Ray) -> bool {
    let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 {
        return false;
    }
    let s = ray.origin - v[0];
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let w = ray.dir.dot(q) / det;
    u >= 0.0 && w >= 0.0 && u + w <= 1.0 && e2.dot(q) / det > 0.0
}

#[test]
fn rays_at_random_shared_edges_never_miss() {
    // Planar quads of two triangles with arbitrary (not dyadic) corners and
    // rays through rounded points of the shared edge, not grazing the plane.
    let mut rng = Rng(4);
    let (mut rays, mut mt_leaks) = (0, 0);
    for _ in 0..2000 {
        let size = rng.log_uniform(1e-3, 1e3);
        let center = rng.cube() * rng.log_uniform(1e-3, 1e3);
        let (u, w) = (rng.unit(), rng.unit());
        let n = u.cross(w).normalize();
        let (a, b) = (center + size * u, center - size * u);
        let side = n.cross(b - a);
        let (c, d) = (
            center + side * rng.range(0.3, 1.0),
            center - side * rng.range(0.3, 1.0),
        );
        let tris = [[a, b, c], [b, a, d]];
        let s = scene_of(tris.map(|t| (triangle(t[0], t[1], t[2]), false)));
        let g = Geometry::new(&s);
        for _ in 0..50 {
            let q = a + (b - a) * rng.range(0.05, 0.95);
            let dir = rng.unit();
            if dir.dot(n).abs() < 0.1 {
                continue;
            }
            let ray = Ray {
                origin: q - size * rng.log_uniform(1e-2, 1e2) * dir,
                dir,
            };
            rays += 1;
            if !tris.iter().any(|&t| moller_trumbore(t, &ray)) {
                mt_leaks += 1;
            }
            assert!(
                g.nearest(&ray).is_some(),
                "ray {ray:?} passed between the triangles {tris:?}"
            );
        }
    }
    println!(
        "{rays} rays through shared edges: none missed (Möller–Trumbore let {mt_leaks} through)"
    );
}

#[test]
fn rays_through_a_fans_centre_never_miss() {
    // Six to twelve triangles around one vertex, in a plane z = alpha x +
    // beta y with dyadic slopes; rays exactly through the centre (dyadic
    // directions) and unit rays aimed at it from all sides.
    let mut rng = Rng(5);
    for _ in 0..200 {
        let (alpha, beta) = (
            rng.int(-16, 16) as f64 / 16.0,
            rng.int(-16, 16) as f64 / 16.0,
        );
        let on_plane = |x: f64, y: f64| DVec3::new(x, y, alpha * x + beta * y);
        let center = on_plane(
            rng.int(-64, 64) as f64 / 32.0,
            rng.int(-64, 64) as f64 / 32.0,
        );
        let k = rng.int(6, 12) as usize;
        let rim: Vec<DVec3> = (0..k)
            .map(|i| {
                let phi = (i as f64 + rng.range(-0.3, 0.3)) * std::f64::consts::TAU / k as f64;
                let r = rng.range(0.5, 2.0);
                center + on_plane(r * phi.cos(), r * phi.sin())
            })
            .collect();
        let s = scene_of((0..k).map(|i| (triangle(center, rim[i], rim[(i + 1) % k]), false)));
        let g = Geometry::new(&s);
        let normal = DVec3::new(-alpha, -beta, 1.0).normalize();
        for _ in 0..200 {
            let ray = exact_ray_through(center, &mut rng);
            if ray.dir.normalize().dot(normal).abs() < 0.05 {
                continue;
            }
            assert!(
                g.nearest(&ray).is_some(),
                "exact ray {ray:?} missed the fan's centre"
            );
            let dir = rng.unit();
            if dir.dot(normal).abs() < 0.05 {
                continue;
            }
            let ray = Ray {
                origin: center - rng.log_uniform(1e-3, 1e3) * dir,
                dir,
            };
            assert!(
                g.nearest(&ray).is_some(),
                "ray {ray:?} missed the fan's centre"
            );
        }
    }
}

// ---- (a) watertight triangles, GPU

/// An unlit scene: the surface shows 0.5 grey (ambient 1, kd 1), a miss
/// shows magenta, so any pixel that is not grey saw through the geometry.
fn unlit(width: u32, height: u32, camera: &str, objects: &str) -> Scene {
    scene(&format!(
        r#"
ambient = [1.0, 1.0, 1.0]
background = [1.0, 0.0, 1.0]

[render]
width = {width}
height = {height}
max_depth = 0
shadows = "none"

[camera]
{camera}

[materials.plain]
color = [0.5, 0.5, 0.5]
kd = 1.0

{objects}
"#
    ))
}

fn v(p: DVec3) -> String {
    format!("[{:?}, {:?}, {:?}]", p.x, p.y, p.z)
}

fn triangle_toml(t: [DVec3; 3]) -> String {
    format!(
        "[[objects]]\ntype = \"triangle\"\nvertices = [{}, {}, {}]\nmaterial = \"plain\"\n",
        v(t[0]),
        v(t[1]),
        v(t[2])
    )
}

/// Pixels of `image` that are not the surface's grey.
fn leaks(image: &vitrum::Image) -> Vec<(u32, u32)> {
    let grey = [128, 128, 128];
    (0..image.height)
        .flat_map(|y| (0..image.width).map(move |x| (x, y)))
        .filter(|&(x, y)| image.pixel(x, y) != grey)
        .collect()
}

/// Renders on the CPU and, where an adapter exists, the GPU, and asserts no
/// pixel sees through the surface.
fn assert_no_leaks(name: &str, s: &Scene, gpu: bool) {
    let cpu = vitrum::cpu::render(s, &Default::default()).unwrap();
    let l = leaks(&cpu.image);
    assert!(l.is_empty(), "{name}: CPU sees through at {l:?}");
    if gpu {
        let l = leaks(&gpu_render(s, 0).image);
        assert!(l.is_empty(), "{name}: GPU sees through at {l:?}");
    }
}

#[test]
fn pixel_rays_across_shared_edges_never_leak() {
    // The middle column of an image of odd width has x = 0 exactly (docs/model.md §2),
    // so its rays lie in the plane of the view direction and the camera's
    // up vector. With `up` along a shared edge and `look_at` on it, every
    // ray of that column meets the edge within rounding: the rays where a
    // non-watertight test leaks (the previous Möller–Trumbore one let the
    // background through on 8 of the 24 quads below in f64 and on 10 on
    // lavapipe, up to the whole column).
    let gpu = gpu_available("pixel_rays_across_shared_edges_never_leak");
    let objects = |s: &Scene| -> String {
        s.objects
            .iter()
            .map(|o| match o.shape {
                Shape::Triangle { vertices, .. } => triangle_toml(vertices),
                _ => unreachable!(),
            })
            .collect()
    };
    // The glass scene's table, seen from above with the diagonal upright in
    // the image: eye and target have x = y, so the middle column's rays lie
    // exactly in the plane x = y of the diagonal (in f32 as in f64).
    let table = objects(&table());
    let views = [
        ("[0.0, 0.0, 4.0]", "[0.0, 0.0, 0.0]", "[1.0, 1.0, 0.0]"),
        ("[-2.5, -2.5, 3.0]", "[-2.0, -2.0, 0.0]", "[0.0, 0.0, 1.0]"),
        ("[1.0, 1.0, 2.0]", "[2.0, 2.0, 0.0]", "[0.0, 0.0, 1.0]"),
        ("[3.1, 3.1, 1.5]", "[2.3, 2.3, 0.0]", "[0.0, 0.0, 1.0]"),
    ];
    for (k, (eye, look_at, up)) in views.into_iter().enumerate() {
        let camera = format!("eye = {eye}\nlook_at = {look_at}\nup = {up}\nfov = 30.0");
        let s = unlit(101, 101, &camera, &table);
        let mid = s.camera.direction(101, 101, 50.5, 10.5);
        assert_eq!(
            mid.x, mid.y,
            "the middle column must lie in the plane x = y"
        );
        assert_no_leaks(&format!("table view {k}"), &s, gpu);
    }
    // Random quads of two triangles, gently folded along the shared edge,
    // seen from above with the edge upright.
    let mut rng = Rng(6);
    for k in 0..24 {
        let a = DVec3::new(
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
            rng.range(-0.5, 0.5),
        );
        let dir = DVec3::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-0.2, 0.2),
        );
        let b = a + dir.normalize() * rng.range(1.5, 4.0);
        let mid = (a + b) / 2.0;
        let across = DVec3::new(-(b - a).y, (b - a).x, 0.0).normalize();
        let c = mid + 1.5 * across + DVec3::Z * rng.range(-0.2, 0.2);
        let d = mid - 1.5 * across + DVec3::Z * rng.range(-0.2, 0.2);
        let eye = mid
            + DVec3::new(
                rng.range(-0.5, 0.5),
                rng.range(-0.5, 0.5),
                rng.range(2.0, 5.0),
            );
        let camera = format!(
            "eye = {}\nlook_at = {}\nup = {}\nfov = 4.0",
            v(eye),
            v(mid),
            v(b - a)
        );
        let quad = triangle_toml([a, b, c]) + &triangle_toml([b, a, d]);
        assert_no_leaks(&format!("quad {k}"), &unlit(21, 201, &camera, &quad), gpu);
    }
}

#[test]
fn pixel_rays_at_a_shared_vertex_never_leak() {
    // A fan of triangles around one vertex, looked at along a ray through it
    // (the centre pixel of an odd-sized image looks along `forward`).
    let gpu = gpu_available("pixel_rays_at_a_shared_vertex_never_leak");
    let mut rng = Rng(7);
    for k in 0..12 {
        let center = rng.cube() * 2.0;
        let n = DVec3::new(rng.range(-0.3, 0.3), rng.range(-0.3, 0.3), 1.0).normalize();
        let (e1, e2) = n.any_orthonormal_pair();
        let m = rng.int(5, 9) as usize;
        let rim: Vec<DVec3> = (0..m)
            .map(|i| {
                let phi = (i as f64 + rng.range(-0.3, 0.3)) * std::f64::consts::TAU / m as f64;
                center + rng.range(1.0, 2.0) * (phi.cos() * e1 + phi.sin() * e2)
            })
            .collect();
        let fan: String = (0..m)
            .map(|i| triangle_toml([center, rim[i], rim[(i + 1) % m]]))
            .collect();
        let eye = center + (n + 0.4 * rng.cube()).normalize() * rng.range(2.0, 6.0);
        let camera = format!(
            "eye = {}\nlook_at = {}\nup = [0.0, 0.0, 1.0]\nfov = 2.0",
            v(eye),
            v(center)
        );
        assert_no_leaks(&format!("fan {k}"), &unlit(21, 21, &camera, &fan), gpu);
    }
}

// ---- (b) re-intersection

/// The kinds of random primitive, with their share of the test.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    Triangle,
    Ellipsoid,
    ClippedEllipsoid,
    Hyperboloid,
    ClippedHyperboloid,
    Disk,
}

/// A random primitive of log-uniform size 1e-4..1e4 at a log-uniform offset
/// from the origin; returns the shape and its size.
fn random_shape(kind: Kind, rng: &mut Rng) -> (Shape, f64) {
    let size = rng.log_uniform(1e-4, 1e4);
    let center = rng.cube() * rng.log_uniform(1e-4, 1e4);
    let mut axes = DVec3::new(
        rng.log_uniform(0.1, 1.0),
        rng.log_uniform(0.1, 1.0),
        rng.log_uniform(0.1, 1.0),
    ) * size;
    let clip = |rng: &mut Rng, reach: f64| {
        let lo = center.z + reach * rng.range(-1.0, 0.5);
        [lo, lo + reach * rng.range(0.2, 1.5)]
    };
    let all = [f64::NEG_INFINITY, f64::INFINITY];
    let shape = match kind {
        Kind::Triangle => loop {
            let [a, b, c] = [rng.cube(), rng.cube(), rng.cube()].map(|p| center + size * p);
            if (b - a).cross(c - a).length() > 0.05 * size * size {
                break triangle(a, b, c);
            }
        },
        Kind::Ellipsoid => Shape::Ellipsoid {
            center,
            axes,
            z_range: all,
            rotation: DMat3::IDENTITY,
        },
        Kind::ClippedEllipsoid => Shape::Ellipsoid {
            center,
            axes,
            z_range: clip(rng, axes.z),
            rotation: DMat3::IDENTITY,
        },
        Kind::Hyperboloid | Kind::ClippedHyperboloid => {
            axes.z *= rng.log_uniform(0.3, 3.0);
            Shape::Hyperboloid {
                center,
                axes,
                z_range: if kind == Kind::Hyperboloid {
                    all
                } else {
                    clip(rng, 2.0 * size)
                },
                rotation: DMat3::IDENTITY,
            }
        }
        Kind::Disk => Shape::Disk {
            center,
            radius: size,
            inner_radius: if rng.uniform() < 0.5 {
                0.0
            } else {
                size * rng.range(0.1, 0.8)
            },
            rotation: DMat3::IDENTITY,
        },
    };
    (shape, size)
}

/// For a quadric, the other crossing of the line `p + t dir` (p on the
/// surface) with the unclipped surface: `F(p + t dir) = t (a t + 2 b)` since
/// `F(p) = 0`, so `t* = -2 b / a`. `None` for planar shapes.
fn other_crossing(shape: &Shape, p: DVec3, dir: DVec3) -> Option<f64> {
    let (center, axes, sign) = match *shape {
        Shape::Ellipsoid { center, axes, .. } => (center, axes, DVec3::ONE),
        Shape::Hyperboloid { center, axes, .. } => (center, axes, DVec3::new(1.0, 1.0, -1.0)),
        _ => return None,
    };
    let u = (p - center) / axes;
    let w = dir / axes;
    Some(-2.0 * (sign * u * w).element_sum() / (sign * w * w).element_sum())
}

fn z_range(shape: &Shape) -> [f64; 2] {
    match *shape {
        Shape::Ellipsoid { z_range, .. } | Shape::Hyperboloid { z_range, .. } => z_range,
        _ => [f64::NEG_INFINITY, f64::INFINITY],
    }
}

/// Tallies of the re-intersection test.
#[derive(Debug, Default)]
struct Tally {
    hits: usize,
    rays: usize,
    far_side: usize,
    legit_rehits: usize,
    failures: Vec<String>,
}

/// Spawns rays from `hit` on `shape` (alone in `g`) into both hemispheres
/// and checks each: a planar shape is never hit again; a quadric only at the
/// line's genuine other crossing `t*` (on a convex ellipsoid, none outward),
/// and where `t*` clearly lies on the surface, there.
fn check_spawns(
    g: &Geometry,
    shape: &Shape,
    size: f64,
    hit: &Hit,
    rng: &mut Rng,
    tally: &mut Tally,
) {
    let [zmin, zmax] = z_range(shape);
    for k in 0..16 {
        let mut dir = rng.unit();
        // Half outward, half inward (relative to n_out, after flip_normal).
        if (dir.dot(hit.n_out) > 0.0) != (k % 2 == 0) {
            dir = -dir;
        }
        let ray = hit.spawn_ray(dir);
        tally.rays += 1;
        let again = g.nearest(&ray);
        let star = other_crossing(shape, hit.point.p, dir).filter(|&t| t > 0.0);
        let what = || {
            format!(
                "{shape:?}: from p {:?} (offset {:e}, n_out {:?}) along {dir:?} ({}): again {again:?}, t* {star:?}",
                hit.point.p,
                hit.offset,
                hit.n_out,
                if k % 2 == 0 { "outward" } else { "inward" }
            )
        };
        let clear = |t: f64| {
            let z = hit.point.p.z + t * dir.z;
            t > 1e-3 * size && z > zmin + 1e-6 * size && z < zmax - 1e-6 * size
        };
        match again {
            None => {
                if star.is_some_and(clear) {
                    tally
                        .failures
                        .push(format!("missed the far side: {}", what()));
                }
            }
            // A hit is genuine only where the line does cross the surface
            // again, and not at the spawn point: rounding puts a false
            // crossing within about offset / |dir . n| of the origin, far
            // below 1e-6 of the size. (A grazing ray on a hyperboloid's
            // saddle may cross again legitimately at 1e-4 of the size.)
            Some(h) if star.is_none() || h.t < 1e-6 * size => {
                tally
                    .failures
                    .push(format!("re-hit its own surface: {}", what()));
            }
            Some(h) => {
                tally.legit_rehits += 1;
                let t = star.expect("checked above");
                // Where the other crossing is well conditioned (not a near
                // double root), the hit is there; and it is crossed the
                // other way round.
                if clear(t) && (h.t - t).abs() > 1e-3 * t {
                    tally
                        .failures
                        .push(format!("not at the far side: {}", what()));
                }
                if (dir.dot(h.n_out) > 0.0) == (dir.dot(hit.n_out) > 0.0) {
                    tally
                        .failures
                        .push(format!("far side crossed the wrong way: {}", what()));
                }
                if matches!(shape, Shape::Ellipsoid { .. }) {
                    tally.far_side += 1;
                }
            }
        }
    }
}

#[test]
fn spawned_rays_never_rehit_their_own_surface() {
    let kinds = [
        Kind::Triangle,
        Kind::Ellipsoid,
        Kind::ClippedEllipsoid,
        Kind::Hyperboloid,
        Kind::ClippedHyperboloid,
        Kind::Disk,
    ];
    let mut rng = Rng(8);
    for kind in kinds {
        let mut tally = Tally::default();
        for _ in 0..2000 {
            let (shape, size) = random_shape(kind, &mut rng);
            let flip = rng.uniform() < 0.3;
            let s = scene_of([(shape.clone(), flip)]);
            let g = Geometry::new(&s);
            let (lo, hi) = match shape {
                Shape::Triangle { vertices: v, .. } => {
                    (v[0].min(v[1]).min(v[2]), v[0].max(v[1]).max(v[2]))
                }
                Shape::Hyperboloid { center, .. } if g.bounds(0).is_none() => {
                    (center - 2.0 * size, center + 2.0 * size)
                }
                _ => g.bounds(0).expect("a bounded quadric or a disk has a box"),
            };
            let (lo, hi) = (lo.max(DVec3::splat(-1e30)), hi.min(DVec3::splat(1e30)));
            // Hit points from rays that start near or far (up to 1e4 sizes)
            // and aim at a random point of the bounding box.
            for _ in 0..4 {
                let target = lo + (hi - lo) * (rng.cube() + 1.0) / 2.0;
                let dir = rng.unit();
                let ray = Ray {
                    origin: target - size * rng.log_uniform(1.0, 1e4) * dir,
                    dir,
                };
                let Some(hit) = g.nearest(&ray) else {
                    continue;
                };
                tally.hits += 1;
                check_spawns(&g, &shape, size, &hit, &mut rng, &mut tally);
            }
        }
        println!(
            "{kind:?}: {} hits, {} spawned rays, {} legit re-hits ({} far sides of ellipsoids), {} failures",
            tally.hits,
            tally.rays,
            tally.legit_rehits,
            tally.far_side,
            tally.failures.len()
        );
        assert!(
            tally.hits > 1000,
            "{kind:?}: too few hits to test ({})",
            tally.hits
        );
        assert!(
            tally.failures.is_empty(),
            "{kind:?}: {} of {} spawned rays failed; first: {}",
            tally.failures.len(),
            tally.rays,
            tally.failures[0]
        );
    }
}
