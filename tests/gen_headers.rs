//! The OBJ header `vitrum gen` writes says where the mesh lies: its stated z
//! extent is the vertices' own, for every shape (the geodesic sphere once
//! claimed to stand on z = 0 while spanning z -1..1).

use vitrum::r#gen::{Model, generate, min_triangles, write_obj};

/// The header's z extent: the numbers after "z from" and "to", and whether
/// it says the mesh stands on z = 0.
fn stated_extent(obj: &str) -> (f64, f64, bool) {
    let line = obj
        .lines()
        .take_while(|l| l.starts_with('#'))
        .find(|l| l.contains("z from "))
        .unwrap_or_else(|| panic!("no \"z from\" in the header:\n{}", header(obj)));
    let rest = &line[line.find("z from ").unwrap() + "z from ".len()..];
    let mut words = rest.split_whitespace();
    let low: f64 = words.next().unwrap().parse().unwrap();
    assert_eq!(words.next(), Some("to"), "{line}");
    let high: f64 = words.next().unwrap().parse().unwrap();
    (low, high, line.contains("standing on z = 0"))
}

fn header(obj: &str) -> String {
    obj.lines()
        .take_while(|l| l.starts_with('#'))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The least and greatest z of the file's `v` lines.
fn vertex_extent(obj: &str) -> (f64, f64) {
    let zs: Vec<f64> = obj
        .lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|v| v.split_whitespace().nth(2).unwrap().parse().unwrap())
        .collect();
    assert!(!zs.is_empty());
    let low = zs.iter().copied().fold(f64::INFINITY, f64::min);
    let high = zs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (low, high)
}

fn check(shape: Model, triangles: usize) {
    let mut bytes = Vec::new();
    write_obj(&generate(shape, triangles), &mut bytes).unwrap();
    let obj = String::from_utf8(bytes).unwrap();
    let (low, high, standing) = stated_extent(&obj);
    let (z0, z1) = vertex_extent(&obj);
    // The header gives 4 decimals.
    let close = |stated: f64, actual: f64| (stated - actual).abs() <= 0.5e-4 + 1e-12;
    assert!(
        close(low, z0) && close(high, z1),
        "{shape} ({triangles} triangles): the header says z from {low} to {high}, \
         the vertices span {z0} to {z1}:\n{}",
        header(&obj)
    );
    assert_eq!(
        standing,
        z0 == 0.0,
        "{shape}: \"standing on z = 0\" is said exactly when the lowest vertex is at 0 \
         (it is at {z0}):\n{}",
        header(&obj)
    );
}

#[test]
fn each_gen_header_states_the_meshes_z_extent() {
    for shape in Model::ALL {
        check(shape, 20000);
        check(shape, min_triangles(shape));
    }
}

#[test]
fn the_glassware_stands_on_the_table_and_the_rest_does_not_claim_to() {
    let standing = |shape: Model| {
        let mut bytes = Vec::new();
        write_obj(&generate(shape, 2000), &mut bytes).unwrap();
        stated_extent(&String::from_utf8(bytes).unwrap()).2
    };
    for shape in [Model::Wineglass, Model::Tumbler, Model::Bottle] {
        assert!(standing(shape), "{shape} should stand on z = 0");
    }
    for shape in [Model::Liquid, Model::Geodesic] {
        assert!(!standing(shape), "{shape} does not stand on z = 0");
    }
}

/// The command writes the header the library does.
#[test]
fn the_command_writes_the_extent_too() {
    let dir = std::env::temp_dir().join(format!("vitrum-gen-headers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("sphere.obj");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vitrum"))
        .args(["gen", "geodesic", "--triangles", "80", "-o"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let obj = std::fs::read_to_string(&out).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(stated_extent(&obj), (-1.0, 1.0, false), "{}", header(&obj));
}
