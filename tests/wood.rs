//! The wood scene: its file texture is really read, looked up by docs/model.md §8's
//! nearest-texel formula, and shows on the table under the glass.

use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3};
use vitrum::scene::{Shape, Texture};
use vitrum::{Image, Scene, cpu};

fn scene_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/wood.toml")
}

fn load() -> Scene {
    Scene::load(scene_path()).unwrap()
}

/// Index of the table's material.
fn wood_index(scene: &Scene) -> usize {
    scene
        .materials
        .iter()
        .position(|m| m.name == "wood")
        .expect("the wood scene has a material named wood")
}

/// scenes/wood.png decoded independently of vitrum.
fn png() -> image::RgbImage {
    image::open(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/wood.png"))
        .unwrap()
        .to_rgb8()
}

fn render(scene: &Scene) -> Image {
    cpu::render(scene, &cpu::CpuOptions::default())
        .unwrap()
        .image
}

/// docs/model.md §8, written out again: nearest texel of a `w x h` image with repeat `r`.
fn spec_texel(uv: DVec2, repeat: DVec2, w: u32, h: u32) -> (u32, u32) {
    let fract = |x: f64| x - x.floor();
    let (u, v) = (fract(uv.x * repeat.x), fract(uv.y * repeat.y));
    let x = ((u * f64::from(w)).floor() as u32).min(w - 1);
    let y = (((1.0 - v) * f64::from(h)).floor() as u32).min(h - 1);
    (x, y)
}

fn texel_color(img: &image::RgbImage, x: u32, y: u32) -> DVec3 {
    let p = img.get_pixel(x, y).0;
    DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])) / 255.0
}

#[test]
fn texture_file_is_read() {
    let scene = load();
    let png = png();
    let texture = scene.materials[wood_index(&scene)]
        .texture
        .as_ref()
        .expect("the table is textured");
    let Texture::Image {
        path,
        image,
        repeat,
    } = texture
    else {
        panic!("the table's texture should be a file texture, got {texture:?}");
    };
    assert!(path.ends_with("scenes/wood.png"), "{}", path.display());
    assert_eq!(*repeat, DVec2::new(2.0, 2.0));
    assert_eq!((image.width, image.height), png.dimensions());
    let texels: Vec<[u8; 3]> = png.pixels().map(|p| p.0).collect();
    assert!(
        image.texels == texels,
        "texels differ from the PNG's pixels"
    );
    // Wood, not a placeholder: many distinct browns (red > green > blue).
    let mut distinct = texels.clone();
    distinct.sort();
    distinct.dedup();
    assert!(distinct.len() > 100, "only {} colours", distinct.len());
    assert!(texels.iter().all(|t| t[0] > t[1] && t[1] > t[2]));
}

#[test]
fn texel_lookup_follows_spec() {
    let scene = load();
    let texture = scene.materials[wood_index(&scene)].texture.clone().unwrap();
    let png = png();
    let (w, h) = png.dimensions();
    let repeat = texture.repeat();

    // By hand, for repeat 2 on 128x128: u' = fract(0.6) = 0.6, v' = fract(1.4)
    // = 0.4, x = floor(0.6 * 128) = 76, y = floor((1 - 0.4) * 128) = 76.
    assert_eq!((w, h, repeat), (128, 128, DVec2::splat(2.0)));
    assert_eq!(
        texture.color_at(DVec2::new(0.3, 0.7)),
        texel_color(&png, 76, 76)
    );
    // v' = 0 is the bottom row, u' = 0 the left column; u = 1 wraps to 0.
    assert_eq!(
        texture.color_at(DVec2::new(0.0, 0.0)),
        texel_color(&png, 0, 127)
    );
    assert_eq!(
        texture.color_at(DVec2::new(1.0, 0.5)),
        texel_color(&png, 0, 127)
    );
    // Just below a whole tile: the last column and the top row.
    assert_eq!(
        texture.color_at(DVec2::new(0.4999999, 0.4999999)),
        texel_color(&png, 127, 0)
    );

    // And the formula over a spread of coordinates, negative ones included.
    let mut checked = 0;
    for i in -40..80 {
        for j in -40..80 {
            let uv = DVec2::new(
                f64::from(i) * 0.0173 + 0.001,
                f64::from(j) * 0.0291 - 0.0005,
            );
            let (x, y) = spec_texel(uv, repeat, w, h);
            assert_eq!(
                texture.color_at(uv),
                texel_color(&png, x, y),
                "uv {uv} -> texel ({x}, {y})"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 120 * 120);
}

/// The nearest ray parameter and uv where `origin + t dir` hits a triangle.
fn hit_triangle(
    origin: DVec3,
    dir: DVec3,
    v: &[DVec3; 3],
    uv: &[DVec2; 3],
) -> Option<(f64, DVec2)> {
    // Möller–Trumbore.
    let (e1, e2) = (v[1] - v[0], v[2] - v[0]);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = origin - v[0];
    let b1 = s.dot(p) / det;
    let q = s.cross(e1);
    let b2 = dir.dot(q) / det;
    let t = e2.dot(q) / det;
    if b1 < 0.0 || b2 < 0.0 || b1 + b2 > 1.0 || t <= 0.0 {
        return None;
    }
    Some((t, (1.0 - b1 - b2) * uv[0] + b1 * uv[1] + b2 * uv[2]))
}

/// Whether the ray meets the sphere around `center` of radius `r` at all.
fn meets_sphere(origin: DVec3, dir: DVec3, center: DVec3, r: f64) -> bool {
    let oc = origin - center;
    let b = oc.dot(dir);
    let c = oc.length_squared() - r * r;
    let disc = b * b - c;
    disc >= 0.0 && (-b + disc.sqrt()) > 0.0
}

/// For each pixel whose centre ray hits the table directly (no glass in the
/// way), that pixel and the texture's uv there.
fn direct_table_pixels(scene: &Scene, table: usize) -> Vec<(u32, u32, DVec2)> {
    let (w, h) = (scene.render.width, scene.render.height);
    let eye = scene.camera.eye;
    let mut out = Vec::new();
    for j in 0..h {
        for i in 0..w {
            let dir = scene
                .camera
                .direction(w, h, f64::from(i) + 0.5, f64::from(j) + 0.5);
            let hit = scene.objects.iter().find_map(|o| match &o.shape {
                Shape::Triangle { vertices, uv } if o.material == table => {
                    hit_triangle(eye, dir, vertices, uv)
                }
                _ => None,
            });
            let blocked = scene.objects.iter().any(|o| match &o.shape {
                Shape::Ellipsoid { center, axes, .. } => {
                    meets_sphere(eye, dir, *center, axes.max_element() * 1.01)
                }
                Shape::Triangle { .. } => false,
                other => panic!("the wood scene has no {}", other.kind_name()),
            });
            if let (Some((_, uv)), false) = (hit, blocked) {
                out.push((i, j, uv));
            }
        }
    }
    out
}

#[test]
fn table_pixels_carry_the_texture() {
    // With kd = 1 and ks = 0 the table's intensity is C times its lighting
    // (docs/model.md §5), so the textured render must equal the render with a white
    // table times the texel, up to quantisation.
    let mut scene = load();
    scene.render.width = 96;
    scene.render.height = 72;
    scene.render.samples = 1;
    let table = wood_index(&scene);
    scene.materials[table].kd = 1.0;
    scene.materials[table].ks = 0.0;
    let texture = scene.materials[table].texture.clone().unwrap();
    let textured = render(&scene);

    let mut white = scene.clone();
    white.materials[table].texture = None;
    white.materials[table].color = DVec3::ONE;
    let flat = render(&white);

    let mut compared = 0;
    let mut shades = Vec::new();
    for (i, j, uv) in direct_table_pixels(&scene, table) {
        let c = texture.color_at(uv);
        // Skip pixels whose centre lies on a texel edge: the tracer's uv may
        // round to the neighbour.
        let eps = 1e-7;
        let steady = [(eps, 0.0), (-eps, 0.0), (0.0, eps), (0.0, -eps)]
            .iter()
            .all(|&(du, dv)| texture.color_at(uv + DVec2::new(du, dv)) == c);
        let lit = flat.pixel(i, j);
        // A saturated white pixel hides its lighting.
        if !steady || lit.contains(&255) {
            continue;
        }
        let got = textured.pixel(i, j);
        for k in 0..3 {
            // |round(255 c x) - c round(255 x)| <= 0.5 c + 0.5 <= 1.
            let expected = c[k] * f64::from(lit[k]);
            assert!(
                (f64::from(got[k]) - expected).abs() <= 1.0 + 1e-9,
                "pixel ({i}, {j}) channel {k}: {got:?} vs texel {c} x lighting {lit:?}"
            );
        }
        shades.push(got);
        compared += 1;
    }
    let total = (scene.render.width * scene.render.height) as usize;
    assert!(
        compared > total / 3,
        "only {compared} of {total} pixels see the table directly"
    );
    // The table is not a flat fill: its pixels vary as the wood does.
    shades.sort();
    shades.dedup();
    assert!(
        shades.len() > 50,
        "only {} distinct table shades",
        shades.len()
    );
}

#[test]
fn wood_scene_renders_wood_under_glass() {
    let mut scene = load();
    assert_eq!(scene.objects.len(), 5);
    scene.render.width = 200;
    scene.render.height = 150;
    let img = render(&scene);
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("wood.png");
    img.save(&out).unwrap();
    println!("wood scene render: {}", out.display());

    // Brown dominates the direct table pixels.
    let table = wood_index(&scene);
    let pixels = direct_table_pixels(&scene, table);
    let brown = pixels
        .iter()
        .filter(|&&(i, j, _)| {
            let p = img.pixel(i, j);
            p[0] > p[1] && p[1] > p[2]
        })
        .count();
    assert!(
        brown * 10 > pixels.len() * 9,
        "{brown} of {} table pixels are brown",
        pixels.len()
    );

    // The glass changes what is seen through it: without the balls the
    // pixels they cover differ.
    let mut bare = scene.clone();
    bare.objects
        .retain(|o| matches!(o.shape, Shape::Triangle { .. }));
    let without = render(&bare);
    let covered: Vec<(u32, u32)> = (0..scene.render.height)
        .flat_map(|j| (0..scene.render.width).map(move |i| (i, j)))
        .filter(|&(i, j)| {
            let d = scene.camera.direction(
                scene.render.width,
                scene.render.height,
                f64::from(i) + 0.5,
                f64::from(j) + 0.5,
            );
            scene.objects.iter().any(|o| match &o.shape {
                Shape::Ellipsoid { center, axes, .. } => {
                    meets_sphere(scene.camera.eye, d, *center, axes.max_element() * 0.9)
                }
                _ => false,
            })
        })
        .collect();
    assert!(
        covered.len() > 500,
        "{} pixels under the glass",
        covered.len()
    );
    let changed = covered
        .iter()
        .filter(|&&(i, j)| img.pixel(i, j) != without.pixel(i, j))
        .count();
    assert!(
        changed * 10 > covered.len() * 9,
        "only {changed} of {} pixels change under the glass",
        covered.len()
    );
}
