//! Edges and contacts: rays along a shared triangle edge and through a
//! shared vertex, coincident surfaces, a quadric touching a plane, a point
//! exactly on a clip plane.

use super::*;

// ---- shared triangle edges and vertices: no crack

fn table_fan(size: u32) -> Scene {
    let mut s = load("table_fan");
    s.render.width = size;
    s.render.height = size;
    s
}

/// Asserts that the pixels of `line` (exactly on a shared edge) look like
/// their neighbours off the edge, `off` away on either side: the table is
/// plain, so across two pixels its shading moves by a level or two.
fn assert_continuous(
    case: &str,
    backend: &str,
    image: &Image,
    line: &[(u32, u32)],
    off: (i32, i32),
) {
    for &(x, y) in line {
        let a = (x as i32 - off.0, y as i32 - off.1);
        let b = (x as i32 + off.0, y as i32 + off.1);
        let inside = |p: (i32, i32)| {
            p.0 >= 0 && p.1 >= 0 && (p.0 as u32) < image.width && (p.1 as u32) < image.height
        };
        if !inside(a) || !inside(b) {
            continue;
        }
        let (pa, pb) = (
            image.pixel(a.0 as u32, a.1 as u32),
            image.pixel(b.0 as u32, b.1 as u32),
        );
        let here = image.pixel(x, y);
        let mean = mean_pixel(pa, pb);
        assert!(
            pixel_diff(here, mean) <= 3,
            "{case} ({backend}): edge pixel ({x}, {y}) is {here:?}, its neighbours {pa:?} and {pb:?}"
        );
    }
}

/// Triangles meet along edges, so both neighbours' edge tests must not
/// reject a ray on the edge at once: f32 and f64 give the same plain table.
const TABLE: Bound = Bound {
    share_over_2: 0.0,
    max: 2,
    flip_mean: 0.001,
};

#[test]
fn table_shared_diagonal_edge() {
    // Even size: pixel (i, i) has x = -y exactly and (i, n-1-i) has x = y
    // exactly, so those rays hit the diagonal edges x = y and x = -y.
    let case = "table_shared_diagonal_edge";
    let n = 128;
    let diag: Vec<(u32, u32)> = (0..n).map(|i| (i, i)).collect();
    let anti: Vec<(u32, u32)> = (0..n).map(|i| (i, n - 1 - i)).collect();
    let check = |backend: &str, r: &Render| {
        assert_no_background(case, backend, r);
        assert_continuous(case, backend, &r.image, &diag, (1, 0));
        assert_continuous(case, backend, &r.image, &anti, (1, 0));
    };
    both(case, &table_fan(n), TABLE, &check);
}

#[test]
fn table_shared_vertex() {
    // Odd size: the middle column and row have x = 0 and y = 0 exactly (the
    // edges along the axes), and the middle pixel's ray is the camera's
    // forward vector, straight down onto the vertex all eight share.
    let case = "table_shared_vertex";
    let n = 129;
    let scene = table_fan(n);
    let (mx, my) = middle(&scene);
    let column: Vec<(u32, u32)> = (0..n).map(|j| (mx, j)).collect();
    let row: Vec<(u32, u32)> = (0..n).map(|i| (i, my)).collect();
    let check = |backend: &str, r: &Render| {
        assert_no_background(case, backend, r);
        assert_continuous(case, backend, &r.image, &column, (1, 0));
        assert_continuous(case, backend, &r.image, &row, (0, 1));
    };
    both(case, &scene, TABLE, &check);
}

// ---- coincident surfaces and a quadric touching a plane

#[test]
fn disk_on_the_table_plane() {
    // scenes/hard/coincident_disk.toml: each pixel must show the table or
    // the disk, shaded as when the other is absent (within a level), and
    // never the background (no crack), never a self-shadowed spot (acne).
    let case = "disk_on_the_table_plane";
    let scene = load("coincident_disk");
    let without = |keep: &dyn Fn(&vitrum::scene::Shape) -> bool| {
        let mut s = scene.clone();
        s.objects.retain(|o| keep(&o.shape));
        s
    };
    let is_disk = |s: &vitrum::scene::Shape| matches!(s, vitrum::scene::Shape::Disk { .. });
    let table_only = without(&|s| !is_disk(s));
    let disk_only = without(&is_disk);
    let check_against = |backend: &str, r: &Render, table: &Image, disk: &Image| {
        assert_no_background(case, backend, r);
        let (mut on_disk, mut on_table_in_disk) = (0, 0);
        for y in 0..r.image.height {
            for x in 0..r.image.width {
                let (p, t, k) = (r.image.pixel(x, y), table.pixel(x, y), disk.pixel(x, y));
                let inside = k != MAGENTA;
                let as_disk = inside && pixel_diff(p, k) <= 1;
                let as_table = pixel_diff(p, t) <= 1;
                assert!(
                    as_disk || as_table,
                    "{case} ({backend}): pixel ({x}, {y}) is {p:?}: neither the table's {t:?} nor the disk's {k:?}"
                );
                if inside {
                    on_disk += usize::from(as_disk);
                    on_table_in_disk += usize::from(!as_disk);
                }
            }
        }
        println!(
            "{case} ({backend}): inside the disk {on_disk} pixel(s) show the disk, {on_table_in_disk} the table"
        );
    };
    let (c, g) = both(case, &scene, COINCIDENT, &no_check);
    check_against("cpu", &c, &cpu(&table_only).image, &cpu(&disk_only).image);
    if let Some(g) = g {
        check_against("gpu", &g, &gpu(&table_only).image, &gpu(&disk_only).image);
    }
}

/// Which of two coincident surfaces a ray sees is decided by the last bit
/// of two different intersection formulas, differently in f32 and f64, so
/// CPU and GPU may differ by the red/green contrast anywhere in the disk.
/// Reported, not bounded, beyond that contrast.
const COINCIDENT: Bound = Bound {
    share_over_2: 1.0,
    max: 255,
    flip_mean: 1.0,
};

/// The glass resting on the table: contact-point pixels where the two
/// precisions put a ray on the other side of the contact, and checker
/// borders seen through the glass.
const TOUCHING: Bound = Bound {
    share_over_2: 0.005,
    max: 160,
    flip_mean: 0.005,
};

#[test]
fn glass_bottom_touching_the_table() {
    // scenes/hard/touching.toml: an opaque dome closes the scene, so no ray
    // may end on the background; one that does slipped through the table
    // at the contact point.
    let case = "glass_bottom_touching_the_table";
    both(case, &load("touching"), TOUCHING, &|b, r| {
        assert_no_background(case, b, r)
    });
}

// ---- z clip planes

/// A bowl seen edge-on: silhouette pixels only.
const BOWL: Bound = Bound {
    share_over_2: 0.01,
    max: 255,
    flip_mean: 0.01,
};

#[test]
fn point_exactly_at_a_clip_plane() {
    // The lower half of a unit ball (z_range = [-1, 0]) seen edge-on from
    // the plane z = 0: the middle row's rays have d.z = 0 exactly, run
    // parallel to the clip plane inside it, and meet the ball at points with
    // z == zmax exactly, which count (docs/model.md §8: bounds are inclusive). The
    // rows above see only the clipped-away half: background.
    let case = "point_exactly_at_a_clip_plane";
    let n = 65;
    let toml = head(
        (n, n),
        DVec3::new(1.0, 0.0, 1.0),
        "max_depth = 2\nshadows = \"realistic\"",
        (DVec3::new(0.0, -4.0, 0.0), DVec3::ZERO, DVec3::Z, 40.0),
        "",
    ) + &light(DVec3::new(1.5, -3.0, -2.0), DVec3::splat(0.8))
        + MATTE
        + &ellipsoid(DVec3::ZERO, DVec3::ONE, "matte", "z_range = [-1.0, 0.0]");
    let scene = parse(&toml);
    let (_, row) = middle(&scene);
    // Columns whose rays pass the centre well inside the silhouette: the
    // impact parameter of a horizontal ray from (0, -4, 0) is 4 |d.x|.
    let columns: Vec<u32> = (0..n)
        .filter(|&i| {
            4.0 * support::known::camera_ray(&scene, DVec3::Z, i, row, 0.5, 0.5)
                .x
                .abs()
                < 0.95
        })
        .collect();
    assert!(columns.len() > 20, "the ball must span the middle row");
    let check = |backend: &str, r: &Render| {
        for &i in &columns {
            let on = r.image.pixel(i, row);
            let below = r.image.pixel(i, row + 1);
            assert!(
                on != MAGENTA,
                "{case} ({backend}): pixel ({i}, {row}) meets the ball at z == zmax but shows the background"
            );
            assert!(
                pixel_diff(on, below) <= 12,
                "{case} ({backend}): pixel ({i}, {row}) on the clip plane is {on:?}, the row below {below:?}"
            );
            assert_eq!(
                r.image.pixel(i, row - 1),
                MAGENTA,
                "{case} ({backend}): pixel ({i}, {}) above the clip plane must miss",
                row - 1
            );
        }
    };
    both(case, &scene, BOWL, &check);
}
