use vitrum::cpu::{Geometry, Ray, fresnel};
use vitrum::scene::builtin;

fn path(
    g: &Geometry,
    s: &vitrum::Scene,
    ray: Ray,
    medium: Option<usize>,
    g_n: u32,
    w: f64,
    depth: usize,
) {
    let Some(h) = g.nearest(&ray) else {
        println!("{:indent$}miss", "", indent = depth * 2);
        return;
    };
    let o = &s.objects[h.object];
    let m = &s.materials[o.material];
    let entering = ray.dir.dot(h.n_out) < 0.0;
    let n = if entering { h.n_out } else { -h.n_out };
    println!(
        "{:indent$}g_n {g_n} obj {} t {:.17e} p {:?} off {:e} entering {entering} w {w:.4}",
        "",
        h.object,
        h.t,
        h.p,
        h.offset,
        indent = depth * 2
    );
    if m.kd < 1.0 && g_n < s.render.max_depth {
        let share = 1.0 - m.kd;
        let (r, t) = match m.ior {
            None => (1.0, None),
            Some(ior) => {
                let out = s.ior_of(o.outside);
                fresnel(ray.dir, n, if entering { ior / out } else { out / ior })
            }
        };
        let refl = ray.dir - 2.0 * ray.dir.dot(n) * n;
        if w * share * r >= s.render.cutoff {
            path(
                g,
                s,
                Ray {
                    origin: h.spawn_point(n),
                    dir: refl.normalize(),
                },
                medium,
                g_n + 1,
                w * share * r,
                depth + 1,
            );
        }
        if let Some(t) = t {
            if w * share * (1.0 - r) >= s.render.cutoff {
                let into = if entering {
                    Some(o.material)
                } else {
                    o.outside
                };
                path(
                    g,
                    s,
                    Ray {
                        origin: h.spawn_point(-n),
                        dir: t,
                    },
                    into,
                    g_n + 1,
                    w * share * (1.0 - r),
                    depth + 1,
                );
            }
        }
    }
}

#[test]
#[ignore]
fn probe() {
    let s = builtin("glass").unwrap().load().unwrap();
    let g = Geometry::new(&s);
    for (i, j) in [(139u32, 338u32), (231, 341)] {
        println!("pixel {i} {j}");
        let dir = s.camera.direction(400, 400, i as f64 + 0.5, j as f64 + 0.5);
        path(
            &g,
            &s,
            Ray {
                origin: s.camera.eye,
                dir,
            },
            None,
            0,
            1.0,
            0,
        );
    }
}
