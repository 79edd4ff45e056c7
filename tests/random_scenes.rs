//! No NaN, ever, and the GPU agrees with the CPU reference on scenes nobody
//! designed: a property test over random small valid scenes (random
//! triangles, ellipsoids, hyperboloids and disks, opaque and glass materials
//! with and without attenuation, `outside` media, flipped normals, lights,
//! cameras, sometimes inside a glass material), rendered at 16x16 to 32x32 on
//! both backends.
//!
//! The agreement bound: random glass has silhouettes and refracted edges
//! everywhere, and at an edge f32 and f64 may pick different surfaces, so a
//! per-pixel level bound cannot hold. What must hold is that every such
//! difference is an edge moved by less than a pixel: each GPU pixel lies
//! within the range the CPU image spans over that pixel's 3x3 neighbourhood,
//! widened by 2 levels, except for at most `MAX_BEYOND` pixels (where a
//! refracting body magnifies the sub-pixel shift, or a ray meets a surface
//! near the critical angle and the two precisions branch apart).
//!
//! Cases: 32 by default (about half a minute on lavapipe); set
//! `PROPTEST_CASES` for more. Without a GPU adapter the CPU half still runs
//! and the GPU half is skipped with a printed SKIP line (a failure when
//! `CI=true`).

mod support;

use std::fmt::Write as _;

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

/// GPU pixels allowed beyond the CPU's 3x3 range (plus 2 levels) in one
/// image, as a share of its pixels, and at least this many.
const MAX_BEYOND_SHARE: f64 = 0.03;
const MAX_BEYOND: usize = 3;

/// A random material.
#[derive(Clone, Debug)]
struct Mat {
    color: [f64; 3],
    kd: f64,
    ks: f64,
    p: f64,
    ior: Option<f64>,
    attenuation: Option<f64>,
}

/// A random object: its shape, material index, optional outside medium
/// (an index among the materials with an ior) and flip.
#[derive(Clone, Debug)]
struct Obj {
    shape: Shape,
    material: usize,
    outside: Option<usize>,
    flip: bool,
}

#[derive(Clone, Debug)]
enum Shape {
    Triangle([[f64; 3]; 3]),
    Ellipsoid {
        center: [f64; 3],
        axes: [f64; 3],
        z_range: Option<[f64; 2]>,
    },
    Hyperboloid {
        center: [f64; 3],
        axes: [f64; 3],
        z_range: Option<[f64; 2]>,
    },
    Disk {
        center: [f64; 3],
        radius: f64,
        inner: f64,
    },
}

#[derive(Clone, Debug)]
struct RandomScene {
    size: (u32, u32),
    ambient: [f64; 3],
    background: [f64; 3],
    max_depth: u32,
    samples: u32,
    shadows: &'static str,
    cutoff: f64,
    /// look_at, radius, azimuth, elevation, fov.
    camera: ([f64; 3], f64, f64, f64, f64),
    /// Index among the materials with an ior.
    camera_medium: Option<usize>,
    lights: Vec<([f64; 3], [f64; 3])>,
    materials: Vec<Mat>,
    objects: Vec<Obj>,
}

fn vec3(lo: f64, hi: f64) -> impl Strategy<Value = [f64; 3]> {
    [lo..hi, lo..hi, lo..hi]
}

fn material() -> impl Strategy<Value = Mat> {
    (
        vec3(0.0, 1.0),
        0.0..=1.0f64,
        0.0..=1.0f64,
        0.0..200.0f64,
        proptest::option::of(1.0..2.5f64),
        proptest::option::of(0.3..20.0f64),
    )
        .prop_map(|(color, kd, ks, p, ior, attenuation)| Mat {
            color,
            kd,
            ks,
            p,
            ior,
            attenuation,
        })
}

/// An optional z range around `z`: both ends within `reach` of it.
fn z_range(z: f64, reach: f64) -> impl Strategy<Value = Option<[f64; 2]>> {
    proptest::option::of((-1.0..1.0f64, 0.0..1.0f64)).prop_map(move |r| {
        r.map(|(a, w)| {
            let lo = z + a * reach;
            [lo, lo + w * reach]
        })
    })
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        // Triangles with vertices at least a little apart (zero area is an
        // error the loader reports; near-degenerate ones are fair game).
        [vec3(-2.5, 2.5), vec3(-2.5, 2.5), vec3(-2.5, 2.5)]
            .prop_filter("a triangle needs area", |v| {
                let e1 = [0, 1, 2].map(|k| v[1][k] - v[0][k]);
                let e2 = [0, 1, 2].map(|k| v[2][k] - v[0][k]);
                let c = [
                    e1[1] * e2[2] - e1[2] * e2[1],
                    e1[2] * e2[0] - e1[0] * e2[2],
                    e1[0] * e2[1] - e1[1] * e2[0],
                ];
                c.iter().map(|x| x * x).sum::<f64>() > 1e-6
            })
            .prop_map(Shape::Triangle),
        (vec3(-1.5, 1.5), vec3(0.05, 1.5))
            .prop_flat_map(|(center, axes)| (Just(center), Just(axes), z_range(center[2], axes[2])))
            .prop_map(|(center, axes, z_range)| Shape::Ellipsoid {
                center,
                axes,
                z_range
            }),
        (vec3(-1.5, 1.5), vec3(0.05, 1.5))
            .prop_flat_map(|(center, axes)| (Just(center), Just(axes), z_range(center[2], 2.0)))
            .prop_map(|(center, axes, z_range)| Shape::Hyperboloid {
                center,
                axes,
                z_range
            }),
        (vec3(-1.5, 1.5), 0.05..2.5f64, 0.0..1.0f64).prop_map(|(center, radius, f)| {
            Shape::Disk {
                center,
                radius,
                inner: f * f * radius * 0.9,
            }
        }),
    ]
}

fn object(materials: usize) -> impl Strategy<Value = Obj> {
    (
        shape(),
        0..materials,
        proptest::option::of(0..materials),
        any::<bool>(),
    )
        .prop_map(|(shape, material, outside, flip)| Obj {
            shape,
            material,
            outside,
            flip,
        })
}

fn random_scene() -> impl Strategy<Value = RandomScene> {
    let head = (
        (16..=32u32, 16..=32u32),
        vec3(0.0, 0.3),
        vec3(0.0, 1.0),
        0..=8u32,
        prop_oneof![4 => Just(1u32), 1 => Just(2u32)],
        prop_oneof![Just("none"), Just("solid"), Just("realistic")],
        prop_oneof![Just(0.0), 0.0..0.01f64],
    );
    let camera = (
        vec3(-0.5, 0.5),
        3.0..8.0f64,
        -180.0..180.0f64,
        -60.0..80.0f64,
        20.0..70.0f64,
    );
    let lights = proptest::collection::vec((vec3(-6.0, 6.0), vec3(0.0, 1.0)), 0..=3);
    let materials = proptest::collection::vec(material(), 1..=4);
    (head, camera, lights, materials)
        .prop_flat_map(|(head, camera, lights, materials)| {
            let n = materials.len();
            (
                Just(head),
                Just(camera),
                Just(lights),
                Just(materials),
                proptest::collection::vec(object(n), 2..=6),
                proptest::option::weighted(0.15, 0..n),
            )
        })
        .prop_map(|(head, camera, lights, materials, objects, medium)| {
            let (size, ambient, background, max_depth, samples, shadows, cutoff) = head;
            let with_ior: Vec<usize> = (0..materials.len())
                .filter(|&i| materials[i].ior.is_some())
                .collect();
            // `outside` and camera.medium must name a material with an ior.
            let pick = |i: Option<usize>| {
                i.and_then(|i| (!with_ior.is_empty()).then(|| with_ior[i % with_ior.len()]))
            };
            let objects = objects
                .into_iter()
                .map(|o| Obj {
                    outside: pick(o.outside),
                    ..o
                })
                .collect();
            RandomScene {
                size,
                ambient,
                background,
                max_depth,
                samples,
                shadows,
                cutoff,
                camera,
                camera_medium: pick(medium),
                lights,
                materials,
                objects,
            }
        })
}

fn v(p: [f64; 3]) -> String {
    format!("[{:?}, {:?}, {:?}]", p[0], p[1], p[2])
}

impl RandomScene {
    fn toml(&self) -> String {
        let mut s = String::new();
        let (look_at, radius, azimuth, elevation, fov) = self.camera;
        let _ = write!(
            s,
            "ambient = {}\nbackground = {}\n\n[render]\nwidth = {}\nheight = {}\nmax_depth = {}\nsamples = {}\nshadows = \"{}\"\ncutoff = {:?}\n\n[camera]\nlook_at = {}\nradius = {radius:?}\nazimuth = {azimuth:?}\nelevation = {elevation:?}\nfov = {fov:?}\n",
            v(self.ambient),
            v(self.background),
            self.size.0,
            self.size.1,
            self.max_depth,
            self.samples,
            self.shadows,
            self.cutoff,
            v(look_at),
        );
        if let Some(m) = self.camera_medium {
            let _ = writeln!(s, "medium = \"m{m}\"");
        }
        for (position, intensity) in &self.lights {
            let _ = write!(
                s,
                "\n[[lights]]\nposition = {}\nintensity = {}\n",
                v(*position),
                v(*intensity)
            );
        }
        for (i, m) in self.materials.iter().enumerate() {
            let _ = write!(
                s,
                "\n[materials.m{i}]\ncolor = {}\nkd = {:?}\nks = {:?}\np = {:?}\n",
                v(m.color),
                m.kd,
                m.ks,
                m.p
            );
            if let Some(ior) = m.ior {
                let _ = writeln!(s, "ior = {ior:?}");
            }
            if let Some(d) = m.attenuation {
                let _ = writeln!(s, "attenuation = {d:?}");
            }
        }
        for o in &self.objects {
            s += "\n[[objects]]\n";
            let z = |r: &Option<[f64; 2]>| {
                r.map_or(String::new(), |r| {
                    format!("z_range = [{:?}, {:?}]\n", r[0], r[1])
                })
            };
            match &o.shape {
                Shape::Triangle(vs) => {
                    let _ = write!(
                        s,
                        "type = \"triangle\"\nvertices = [{}, {}, {}]\n",
                        v(vs[0]),
                        v(vs[1]),
                        v(vs[2])
                    );
                }
                Shape::Ellipsoid {
                    center,
                    axes,
                    z_range,
                } => {
                    let _ = write!(
                        s,
                        "type = \"ellipsoid\"\ncenter = {}\naxes = {}\n{}",
                        v(*center),
                        v(*axes),
                        z(z_range)
                    );
                }
                Shape::Hyperboloid {
                    center,
                    axes,
                    z_range,
                } => {
                    let _ = write!(
                        s,
                        "type = \"hyperboloid\"\ncenter = {}\naxes = {}\n{}",
                        v(*center),
                        v(*axes),
                        z(z_range)
                    );
                }
                Shape::Disk {
                    center,
                    radius,
                    inner,
                } => {
                    let _ = write!(
                        s,
                        "type = \"disk\"\ncenter = {}\nradius = {radius:?}\ninner_radius = {inner:?}\n",
                        v(*center)
                    );
                }
            }
            let _ = writeln!(s, "material = \"m{}\"", o.material);
            if let Some(m) = o.outside {
                let _ = writeln!(s, "outside = \"m{m}\"");
            }
            if o.flip {
                s += "flip_normal = true\n";
            }
        }
        s
    }
}

/// Whether the GPU half runs: asked once, so the SKIP line prints once.
fn gpu_on() -> bool {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *ON.get_or_init(|| support::gpu::gpu_available("random_scenes"))
}

fn check(scene: &RandomScene) -> Result<(), TestCaseError> {
    let text = scene.toml();
    let s = vitrum::Scene::from_toml_str(&text, ".")
        .map_err(|e| TestCaseError::fail(format!("the generator made an invalid scene: {e}")))?;
    let c = support::hard::cpu(&s);
    support::hard::assert_finite("random scene", "cpu", &c);
    if !gpu_on() {
        return Ok(());
    }
    let g = support::hard::gpu(&s);
    support::hard::assert_finite("random scene", "gpu", &g);
    let beyond = support::hard::beyond_neighbourhood(&c.image, &g.image, 2);
    let pixels = (s.render.width * s.render.height) as usize;
    let allowed = MAX_BEYOND.max((MAX_BEYOND_SHARE * pixels as f64) as usize);
    let d = vitrum::image::difference(&c.image, &g.image).expect("same size");
    println!(
        "random scene {}x{}, {} objects: {} pixel(s) beyond the CPU's 3x3 range (allowed {allowed}), {} over 2/255, max {}, FLIP mean {:.5}",
        s.render.width,
        s.render.height,
        s.objects.len(),
        beyond.len(),
        d.over_2,
        d.max_abs,
        d.flip_mean
    );
    if beyond.len() > allowed {
        let n = support::hard::save(&c.image, "random-cpu");
        support::hard::save(&g.image, "random-gpu");
        return Err(TestCaseError::fail(format!(
            "{} of {pixels} GPU pixels lie beyond the CPU's 3x3 range (allowed {allowed}), e.g. {:?}; images next to {}",
            beyond.len(),
            &beyond[..beyond.len().min(8)],
            n.display()
        )));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|n| n.parse().ok())
            .unwrap_or(32),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn random_scenes_are_finite_and_agree(scene in random_scene()) {
        check(&scene)?;
    }
}
