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
    // scenes/hard/coincident_disk.toml: an opaque disk listed after the
    // opaque table, in its plane. Their hits tie and the first listed wins
    // (docs/model.md §3.11), so every pixel equals (within a level) the
    // table-only render of its backend: no disk pixel, no crack to the
    // background, no self-shadowed spot. And with the disk listed first,
    // the disk shows wherever it is. (Before the tie rule the last bit of
    // two formulas decided, pixel by pixel: 79 % of the disk's pixels showed
    // the table on the CPU, 53 % on the GPU.)
    let case = "disk_on_the_table_plane";
    let scene = load("coincident_disk");
    let is_disk = |s: &vitrum::scene::Shape| matches!(s, vitrum::scene::Shape::Disk { .. });
    let mut table_only = scene.clone();
    table_only.objects.retain(|o| !is_disk(&o.shape));
    table_only.object_sources.truncate(table_only.objects.len());
    let mut disk_first = scene.clone();
    disk_first.objects.sort_by_key(|o| !is_disk(&o.shape));
    let mut disk_only = scene.clone();
    disk_only.objects.retain(|o| is_disk(&o.shape));
    disk_only.object_sources.truncate(disk_only.objects.len());
    let check_against = |backend: &str, r: &Render, first: &Render, table: &Image, disk: &Image| {
        assert_no_background(case, backend, r);
        assert_no_background(case, backend, first);
        let mut on_disk = 0;
        for y in 0..r.image.height {
            for x in 0..r.image.width {
                let (p, t) = (r.image.pixel(x, y), table.pixel(x, y));
                assert!(
                    pixel_diff(p, t) <= 1,
                    "{case} ({backend}): pixel ({x}, {y}) is {p:?}, not the table's {t:?}"
                );
                let (q, k) = (first.image.pixel(x, y), disk.pixel(x, y));
                let want = if k == MAGENTA { t } else { k };
                on_disk += usize::from(k != MAGENTA);
                assert!(
                    pixel_diff(q, want) <= 1,
                    "{case} ({backend}, disk listed first): pixel ({x}, {y}) is {q:?}, not {want:?}"
                );
            }
        }
        assert!(on_disk > 1000, "{case}: the disk covers {on_disk} pixels");
    };
    let (c, g) = both(case, &scene, COINCIDENT, &no_check);
    check_against(
        "cpu",
        &c,
        &cpu(&disk_first),
        &cpu(&table_only).image,
        &cpu(&disk_only).image,
    );
    if let Some(g) = g {
        check_against(
            "gpu",
            &g,
            &gpu(&disk_first),
            &gpu(&table_only).image,
            &gpu(&disk_only).image,
        );
    }
}

/// Both backends show the table wherever the disk lies (the tie rule), so
/// they differ as on the table alone (`TABLE`).
const COINCIDENT: Bound = TABLE;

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
