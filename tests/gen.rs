//! `vitrum gen` and `vitrum::gen`: every mesh is a closed, consistently
//! and outwardly wound 2-manifold of about the triangle count asked for, the
//! glassware has the size of the glass scene, the liquid stays inside the
//! wineglass, the sphere converges on the unit ball, and the command writes
//! a whole OBJ file or refuses with a message and no file.

mod support;

use std::collections::HashMap;
use std::f64::consts::PI;

use glam::{DVec2, DVec3};
use vitrum::r#gen::{
    LIQUID_GAP, MAX_TRIANGLES, Mesh, Model, generate, liquid_level, min_triangles, profile,
    wineglass_cavity_radius, write_obj,
};

use support::cli::{TempDir, vitrum};

const SIZES: [usize; 3] = [2000, 20_000, 200_000];

const REVOLVED: [Model; 4] = [
    Model::Wineglass,
    Model::Tumbler,
    Model::Bottle,
    Model::Liquid,
];

/// The problems with `mesh` as a closed, consistently wound 2-manifold of
/// sphere topology, as messages (empty when there are none).
fn topology_problems(mesh: &Mesh) -> Vec<String> {
    let mut problems = Vec::new();
    let mut directed: HashMap<(u32, u32), usize> = HashMap::new();
    let v = mesh.positions.len() as u32;
    for (t, &[a, b, c]) in mesh.triangles.iter().enumerate() {
        if a >= v || b >= v || c >= v || a == b || b == c || c == a {
            problems.push(format!("triangle {t} has bad indices {a} {b} {c}"));
            continue;
        }
        for e in [(a, b), (b, c), (c, a)] {
            *directed.entry(e).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        let back = directed.get(&(b, a)).copied().unwrap_or(0);
        if n != 1 || back != 1 {
            problems.push(format!(
                "edge {a}-{b} is run {n} time(s) one way and {back} the other"
            ));
        }
    }
    let mut used = vec![false; mesh.positions.len()];
    for t in &mesh.triangles {
        for &i in t {
            used[i as usize] = true;
        }
    }
    if let Some(i) = used.iter().position(|u| !u) {
        problems.push(format!("vertex {i} is in no triangle"));
    }
    // Edges each used twice, so E = 3F/2; a sphere has V - E + F = 2, which
    // a pinched vertex (two fans meeting at one point) would break.
    let euler =
        mesh.positions.len() as i64 - directed.len() as i64 / 2 + mesh.triangles.len() as i64;
    if euler != 2 {
        problems.push(format!("Euler characteristic {euler}, not 2"));
    }
    let mut keys: Vec<[u64; 3]> = mesh
        .positions
        .iter()
        .map(|p| p.to_array().map(|x| (x + 0.0).to_bits()))
        .collect();
    keys.sort_unstable();
    keys.dedup();
    if keys.len() != mesh.positions.len() {
        problems.push(format!(
            "{} vertices share a position with another",
            mesh.positions.len() - keys.len()
        ));
    }
    problems.truncate(5);
    problems
}

fn corners(mesh: &Mesh, t: &[u32; 3]) -> [DVec3; 3] {
    t.map(|i| mesh.positions[i as usize])
}

fn signed_volume(mesh: &Mesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = corners(mesh, t);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

fn smallest_area(mesh: &Mesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = corners(mesh, t);
            (b - a).cross(c - a).length() / 2.0
        })
        .fold(f64::INFINITY, f64::min)
}

fn bounds(mesh: &Mesh) -> (DVec3, DVec3) {
    mesh.positions
        .iter()
        .fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        })
}

/// The volume of a closed (r, z) profile turned about the axis (Pappus, by
/// Green's theorem over its segments; the return along the axis adds 0).
fn turned_volume(profile: &[DVec2]) -> f64 {
    profile
        .windows(2)
        .map(|w| {
            let (p, q) = (w[0], w[1]);
            PI / 3.0 * (q.y - p.y) * (p.x * p.x + p.x * q.x + q.x * q.x)
        })
        .sum()
}

#[test]
fn every_mesh_is_closed_consistently_wound_and_outward() {
    for shape in Model::ALL {
        for n in [min_triangles(shape), SIZES[0], SIZES[1], SIZES[2]] {
            let mesh = generate(shape, n);
            let problems = topology_problems(&mesh);
            assert!(problems.is_empty(), "{shape} at {n}: {problems:#?}");
            let area = smallest_area(&mesh);
            assert!(area > 1e-9, "{shape} at {n}: a triangle of area {area}");
            let volume = signed_volume(&mesh);
            assert!(volume > 0.0, "{shape} at {n}: signed volume {volume}");
        }
    }
}

#[test]
fn triangle_counts_are_within_ten_percent_of_the_request() {
    for shape in Model::ALL {
        for n in SIZES {
            let got = generate(shape, n).triangles.len();
            let miss = got.abs_diff(n) as f64 / n as f64;
            assert!(miss <= 0.1, "{shape}: asked {n}, got {got}");
            if shape != Model::Geodesic {
                assert!(miss <= 0.02, "{shape}: asked {n}, got {got}");
            }
        }
    }
}

#[test]
fn counts_outside_the_range_are_clamped_by_the_library() {
    for shape in Model::ALL {
        let least = generate(shape, min_triangles(shape)).triangles.len();
        assert_eq!(generate(shape, 0).triangles.len(), least, "{shape}");
        assert!(least <= min_triangles(shape) * 11 / 10, "{shape}: {least}");
    }
    assert_eq!(MAX_TRIANGLES, 20_000_000);
}

#[test]
fn the_revolved_volume_matches_its_profile() {
    // The mesh's rings are regular polygons inscribed in the profile's
    // circles: at N = 200000 (250-odd segments) the volume is the profile's
    // turned volume less well under 0.1 %.
    for shape in REVOLVED {
        let mesh = generate(shape, SIZES[2]);
        let exact = turned_volume(&profile(shape, SIZES[2]).unwrap());
        let v = signed_volume(&mesh);
        assert!(
            v < exact && v > exact * 0.999,
            "{shape}: mesh {v}, profile {exact}"
        );
    }
}

/// Whether segments `a-b` and `c-d` cross or touch.
fn segments_meet(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    // `r`, on the line through `p` and `q`, between them.
    let within = |p: DVec2, q: DVec2, r: DVec2| r.cmpge(p.min(q)).all() && r.cmple(p.max(q)).all();
    let (d1, d2) = (side(c, d, a), side(c, d, b));
    let (d3, d4) = (side(a, b, c), side(a, b, d));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return true;
    }
    (d1 == 0.0 && within(c, d, a))
        || (d2 == 0.0 && within(c, d, b))
        || (d3 == 0.0 && within(a, b, c))
        || (d4 == 0.0 && within(a, b, d))
}

#[test]
fn profiles_are_simple_curves_off_the_axis() {
    for shape in REVOLVED {
        for n in [min_triangles(shape), SIZES[0], SIZES[1]] {
            let p = profile(shape, n).unwrap();
            let last = p.len() - 1;
            assert!(
                p[0].x == 0.0 && p[last].x == 0.0,
                "{shape} at {n}: ends off the axis"
            );
            assert!(
                p[1..last].iter().all(|q| q.x > 0.0),
                "{shape} at {n}: an inner point on the axis"
            );
            // Closed along the axis, no two non-adjacent edges meet.
            let mut edges: Vec<(DVec2, DVec2)> = p.windows(2).map(|w| (w[0], w[1])).collect();
            edges.push((p[last], p[0]));
            for i in 0..edges.len() {
                for j in i + 2..edges.len() {
                    if i == 0 && j == edges.len() - 1 {
                        continue;
                    }
                    let ((a, b), (c, d)) = (edges[i], edges[j]);
                    assert!(
                        !segments_meet(a, b, c, d),
                        "{shape} at {n}: profile edges {i} and {j} meet: {a}-{b}, {c}-{d}"
                    );
                }
            }
        }
    }
}

#[test]
fn glassware_is_sized_like_the_glass_scene_and_stands_on_the_table() {
    // (shape, largest radius, height): the wineglass's foot is 0.9 wide.
    for (shape, radius, height) in [
        (Model::Wineglass, 0.9, 2.6),
        (Model::Tumbler, 0.86, 2.0),
        (Model::Bottle, 0.7, 2.625),
    ] {
        for n in SIZES {
            let mesh = generate(shape, n);
            let (lo, hi) = bounds(&mesh);
            assert_eq!(lo.z, 0.0, "{shape} at {n}: lowest z {}", lo.z);
            assert!((hi.z - height).abs() < 0.01, "{shape} at {n}: top {}", hi.z);
            let widest = mesh
                .positions
                .iter()
                .map(|p| p.truncate().length())
                .fold(0.0, f64::max);
            assert!(
                widest <= radius + 1e-4 && widest > radius - 0.005,
                "{shape} at {n}: widest {widest}"
            );
            let centre = (lo + hi).truncate() / 2.0;
            assert!(
                centre.length() < 0.01,
                "{shape} at {n}: off-centre {centre}"
            );
        }
    }
    // The wineglass's bowl above the stem: at most 0.85 wide.
    let mesh = generate(Model::Wineglass, SIZES[1]);
    let bowl = mesh
        .positions
        .iter()
        .filter(|p| p.z > 1.5)
        .map(|p| p.truncate().length())
        .fold(0.0, f64::max);
    assert!(bowl <= 0.85 + 1e-12 && bowl > 0.84, "bowl radius {bowl}");
}

#[test]
fn the_wineglass_cavity_starts_above_the_stem() {
    for n in SIZES {
        let p = profile(Model::Wineglass, n).unwrap();
        let rim = (0..p.len())
            .max_by(|&a, &b| p[a].y.total_cmp(&p[b].y))
            .unwrap();
        let stem_top = p[..rim]
            .iter()
            .filter(|q| (q.x - 0.08).abs() < 1e-9)
            .map(|q| q.y)
            .fold(f64::NEG_INFINITY, f64::max);
        let cavity_bottom = p[p.len() - 1].y;
        assert!(stem_top > 0.9, "at {n}: stem top {stem_top}");
        assert!(
            cavity_bottom > stem_top + 0.1,
            "at {n}: cavity bottom {cavity_bottom}, stem top {stem_top}"
        );
        assert!(wineglass_cavity_radius(cavity_bottom).unwrap() < 1e-6);
        assert_eq!(wineglass_cavity_radius(cavity_bottom - 1e-6), None);
    }
}

#[test]
fn the_liquid_lies_inside_the_wineglass_cavity() {
    assert_eq!(LIQUID_GAP, 0.002);
    let level = liquid_level();
    for n in SIZES {
        let liquid = generate(Model::Liquid, n);
        let (lo, hi) = bounds(&liquid);
        assert!(
            (hi.z - level).abs() < 1e-12,
            "at {n}: top {} not {level}",
            hi.z
        );
        for p in &liquid.positions {
            let r = p.truncate().length();
            let cavity = wineglass_cavity_radius(p.z).unwrap_or_else(|| {
                panic!("at {n}: liquid vertex {p} outside the cavity's heights")
            });
            // A horizontal step to the cavity wall is at least the gap along
            // its normal.
            assert!(
                cavity - r >= 0.002 * 0.999,
                "at {n}: liquid vertex {p} at radius {r}, cavity {cavity}"
            );
        }
        assert!(
            lo.z > wineglass_cavity_radius_bottom(),
            "at {n}: bottom {}",
            lo.z
        );
    }
}

/// The lowest height of the cavity.
fn wineglass_cavity_radius_bottom() -> f64 {
    let p = profile(Model::Wineglass, SIZES[0]).unwrap();
    p[p.len() - 1].y
}

/// A closed mesh's triangles bucketed by the columns of a grid over xy, to
/// find those above a point quickly.
struct Columns<'a> {
    mesh: &'a Mesh,
    lo: DVec2,
    cell: f64,
    cells: Vec<Vec<u32>>,
}

const GRID: usize = 128;

impl<'a> Columns<'a> {
    fn new(mesh: &'a Mesh) -> Self {
        let (lo, hi) = bounds(mesh);
        let lo = lo.truncate() - 1e-6;
        let cell = (hi.truncate() + 1e-6 - lo).max_element() / GRID as f64;
        let mut cells = vec![Vec::new(); GRID * GRID];
        for (i, t) in mesh.triangles.iter().enumerate() {
            let [a, b, c] = corners(mesh, t).map(DVec3::truncate);
            let (tlo, thi) = (a.min(b).min(c), a.max(b).max(c));
            let (x0, y0) = ((tlo - lo) / cell).floor().as_uvec2().into();
            let (x1, y1) = ((thi - lo) / cell).floor().as_uvec2().into();
            for x in x0..=x1.min(GRID as u32 - 1) {
                for y in y0..=y1.min(GRID as u32 - 1) {
                    cells[y as usize * GRID + x as usize].push(i as u32);
                }
            }
        }
        Columns {
            mesh,
            lo,
            cell,
            cells,
        }
    }

    /// Whether `p` is inside the mesh: the parity of the triangles straight
    /// above it (moved off by a hair sideways so no ray grazes an edge).
    fn inside(&self, p: DVec3) -> bool {
        let q = p.truncate() + DVec2::new(1.1e-7, 1.7e-7);
        let g = ((q - self.lo) / self.cell).floor();
        if g.min_element() < 0.0 || g.max_element() >= GRID as f64 {
            return false;
        }
        let mut crossings = 0;
        for &t in &self.cells[g.y as usize * GRID + g.x as usize] {
            let [a, b, c] = corners(self.mesh, &self.mesh.triangles[t as usize]);
            let (a2, b2, c2) = (a.truncate(), b.truncate(), c.truncate());
            let area = (b2 - a2).perp_dot(c2 - a2);
            if area == 0.0 {
                continue;
            }
            let u = (c2 - b2).perp_dot(q - b2) / area;
            let v = (a2 - c2).perp_dot(q - c2) / area;
            let w = 1.0 - u - v;
            if u >= 0.0 && v >= 0.0 && w >= 0.0 && u * a.z + v * b.z + w * c.z > p.z {
                crossings += 1;
            }
        }
        crossings % 2 == 1
    }
}

#[test]
fn the_liquid_and_wineglass_meshes_do_not_overlap() {
    // The 0.002 gap outlasts the facets' sag (under 0.0015 at N = 20000);
    // at N = 2000 the facets sag more than the gap, so that size is left out.
    for n in [SIZES[1], SIZES[2]] {
        let glass = generate(Model::Wineglass, n);
        let liquid = generate(Model::Liquid, n);
        let (in_glass, in_liquid) = (Columns::new(&glass), Columns::new(&liquid));
        let (lo, hi) = bounds(&liquid);
        for p in &liquid.positions {
            assert!(
                !in_glass.inside(*p),
                "at {n}: liquid vertex {p} in the glass"
            );
        }
        for p in glass
            .positions
            .iter()
            .filter(|p| (lo.z..=hi.z).contains(&p.z))
        {
            assert!(
                !in_liquid.inside(*p),
                "at {n}: glass vertex {p} in the liquid"
            );
        }
        // The check can fail: the liquid's own centre is inside the liquid,
        // and a point in the bowl's wall is inside the glass.
        assert!(in_liquid.inside(DVec3::new(0.0, 0.0, 1.8)));
        let wall = wineglass_cavity_radius(1.8).unwrap() + 0.02;
        assert!(in_glass.inside(DVec3::new(wall, 0.0, 1.8)));
        assert!(!in_glass.inside(DVec3::new(0.0, 0.0, 1.8)));
    }
}

#[test]
fn geodesic_vertices_are_on_the_unit_sphere() {
    for n in [20, 80, SIZES[0], SIZES[1], SIZES[2]] {
        let mesh = generate(Model::Geodesic, n);
        let k = ((mesh.triangles.len() / 20) as f64).sqrt().round() as usize;
        assert_eq!(mesh.triangles.len(), 20 * k * k, "at {n}");
        assert_eq!(mesh.positions.len(), 10 * k * k + 2, "at {n}");
        for p in &mesh.positions {
            assert!(
                (p.length() - 1.0).abs() <= 1e-12,
                "at {n}: |{p}| = {}",
                p.length()
            );
        }
    }
}

#[test]
fn geodesic_volume_converges_to_the_ball_monotonically() {
    let ball = 4.0 / 3.0 * PI;
    let mut last = 0.0;
    // Every frequency k from 1 to 48 (20 k^2 triangles).
    for k in 1..=48usize {
        let v = signed_volume(&generate(Model::Geodesic, 20 * k * k));
        assert!(v > last && v < ball, "k = {k}: volume {v} after {last}");
        last = v;
    }
    // The inscribed polyhedron's error falls as 1/k^2.
    assert!((ball - last) / ball < 2e-3, "k = 48: volume {last}");
}

#[test]
fn obj_output_reads_back_exactly() {
    for shape in Model::ALL {
        let mesh = generate(shape, SIZES[0]);
        let mut obj = Vec::new();
        write_obj(&mesh, &mut obj).unwrap();
        let text = String::from_utf8(obj).unwrap();
        let first = text.lines().next().unwrap();
        assert!(
            first.starts_with('#')
                && first.contains(shape.name())
                && first.contains(&format!("{} triangles", mesh.triangles.len())),
            "{first}"
        );
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for line in text.lines() {
            let mut words = line.split_whitespace();
            match words.next() {
                Some("v") => {
                    let x: Vec<f64> = words.map(|w| w.parse().unwrap()).collect();
                    positions.push(DVec3::from_slice(&x));
                }
                Some("f") => {
                    let i: Vec<u32> = words.map(|w| w.parse::<u32>().unwrap() - 1).collect();
                    triangles.push([i[0], i[1], i[2]]);
                }
                Some("#") => {}
                other => panic!("{shape}: unexpected line start {other:?}"),
            }
        }
        assert_eq!(positions, mesh.positions, "{shape}");
        assert_eq!(triangles, mesh.triangles, "{shape}");
    }
}

#[test]
fn shape_names_parse_back() {
    for shape in Model::ALL {
        assert_eq!(Model::parse(shape.name()), Some(shape));
    }
    assert_eq!(Model::parse("cube"), None);
}

/// (v lines, f lines) of an OBJ file, checking each face's indices.
fn count_obj(text: &str) -> (usize, usize) {
    let v = text.lines().filter(|l| l.starts_with("v ")).count();
    let f: Vec<&str> = text.lines().filter(|l| l.starts_with("f ")).collect();
    for l in &f {
        let i: Vec<usize> = l[2..].split(' ').map(|w| w.parse().unwrap()).collect();
        assert!(
            i.len() == 3 && i.iter().all(|&i| (1..=v).contains(&i)),
            "{l}"
        );
    }
    (v, f.len())
}

#[test]
fn the_command_writes_the_file_it_names() {
    let dir = TempDir::new("gen-writes");
    let o = vitrum(
        &dir,
        &["gen", "tumbler", "--triangles", "5000", "-o", "cup.obj"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.path().join("cup.obj")).unwrap();
    let (v, f) = count_obj(&text);
    let line = String::from_utf8(o.stdout).unwrap();
    assert_eq!(line, format!("cup.obj: {f} triangles, {v} vertices\n"));
    assert!(f.abs_diff(5000) <= 500, "{f}");
    assert_eq!(dir.entries(), ["cup.obj"]);
    // Without -o, the shape's name.
    let o = vitrum(&dir, &["gen", "geodesic", "--triangles", "80"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.path().join("geodesic.obj")).unwrap();
    assert_eq!(count_obj(&text), (42, 80));
}

#[test]
fn the_command_refuses_bad_requests_and_leaves_no_file() {
    let dir = TempDir::new("gen-refuses");
    for (args, words) in [
        (
            &["gen", "cube", "-o", "x.obj"][..],
            &["cube", "wineglass, tumbler"][..],
        ),
        (
            &["gen", "wineglass", "--triangles", "0", "-o", "x.obj"],
            &["--triangles", "got 0"],
        ),
        (
            &["gen", "geodesic", "--triangles", "19", "-o", "x.obj"],
            &["--triangles", "20..="],
        ),
        (
            &["gen", "bottle", "--triangles", "20000001", "-o", "x.obj"],
            &["--triangles", "20000000"],
        ),
        (&["gen", "wineglass", "-o", "x.txt"], &["x.txt", ".obj"]),
        (
            &["gen", "wineglass", "-o", "missing/x.obj"],
            &["missing", "does not exist"],
        ),
    ] {
        let o = vitrum(&dir, args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        for w in words {
            assert!(err.contains(w), "{args:?}: {err}");
        }
        assert!(
            dir.entries().is_empty(),
            "{args:?} left {:?}",
            dir.entries()
        );
    }
}

#[test]
fn docs_cli_documents_every_gen_flag() {
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cli.md")).unwrap();
    let start = docs
        .find("## `vitrum gen")
        .expect("docs/cli.md has a gen section");
    let rest = &docs[start + 3..];
    let section = &rest[..rest.find("\n## ").unwrap_or(rest.len())];
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vitrum"))
        .args(["gen", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8(o.stdout).unwrap();
    let flags: Vec<&str> = help
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|w| w.starts_with("--") && *w != "--help")
        .collect();
    assert!(flags.contains(&"--triangles"), "{help}");
    for flag in flags {
        assert!(
            section.contains(&format!("`{flag}")),
            "gen section lacks {flag}"
        );
    }
    for shape in Model::ALL {
        assert!(
            section.contains(&format!("`{}`", shape.name())),
            "gen section lacks {shape}"
        );
    }
}
