//! Every refusal of docs/model.md §1, §7 and §8: each invalid scene names its key
//! path, says what is wrong and, where the parser knows it, gives the line.

use std::path::{Path, PathBuf};

use vitrum::{Scene, SceneError};

/// A valid orbit-form camera.
const CAMERA: &str = "\
[camera]
look_at = [0, 0, 0]
radius = 5
azimuth = -90
elevation = 20
fov = 40
";

/// A valid light.
const LIGHT: &str = "\
[[lights]]
position = [4, -4, 7]
intensity = [0.8, 0.8, 0.8]
";

/// A valid opaque material `m` and a valid glass material `glass`.
const MATERIALS: &str = "\
[materials.m]
color = [0.5, 0.5, 0.5]
kd = 0.8

[materials.glass]
kd = 0.05
ks = 0.9
ior = 1.5
";

/// A valid ellipsoid.
const BALL: &str = "\
[[objects]]
type = \"ellipsoid\"
center = [0, 0, 1]
axes = [1, 1, 1]
material = \"glass\"
";

/// A valid triangle.
const TRIANGLE: &str = "\
[[objects]]
type = \"triangle\"
vertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
material = \"m\"
";

/// The look-at/orbit mixing message.
const MIXED: &str =
    "the look-at form (eye, up) and the orbit form (radius, azimuth, elevation) cannot be mixed";

/// Joins scene fragments with blank lines between them.
fn scene(parts: &[&str]) -> String {
    parts.join("\n")
}

/// A scene of the standard camera and materials plus `object`.
fn with_object(object: &str) -> String {
    scene(&[CAMERA, MATERIALS, object])
}

/// The 1-based line of the only line of `text` that contains `marker`.
#[track_caller]
fn line_of(text: &str, marker: &str) -> usize {
    let hits: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| l.contains(marker))
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(
        hits.len(),
        1,
        "marker `{marker}` must be on exactly one line of:\n{text}"
    );
    hits[0]
}

/// Loads `text`, expecting a refusal at `path` whose message contains
/// `message`, on the line holding `marker` when one is given.
#[track_caller]
fn refuse(text: &str, path: &str, message: &str, marker: Option<&str>) -> SceneError {
    let err = match Scene::from_toml_str(text, ".") {
        Ok(_) => panic!("scene should be refused ({path}: {message}):\n{text}"),
        Err(e) => e,
    };
    let shown = err.to_string();
    let expected = format!("{path}: {message}");
    assert!(
        shown.contains(&expected),
        "error `{shown}` should contain `{expected}`; scene:\n{text}"
    );
    assert_eq!(err.path, path, "key path of `{shown}`");
    if let Some(marker) = marker {
        let line = line_of(text, marker);
        assert_eq!(err.line, Some(line), "line of `{shown}`; scene:\n{text}");
        assert!(
            shown.ends_with(&format!("(line {line})")),
            "`{shown}` should show its line"
        );
    }
    err
}

/// One test function per refusal:
/// `name: scene text => "key path", "message", line marker;`
/// where the marker is text found only on the offending line, or `None`.
macro_rules! refusals {
    ($($name:ident: $text:expr => $path:literal, $message:expr, $marker:expr;)*) => {
        $(
            #[test]
            fn $name() {
                refuse(&$text, $path, $message, $marker);
            }
        )*
    };
}

#[test]
fn base_scene_is_valid() {
    // Every refusal below breaks these fragments in one place.
    let text = scene(&[CAMERA, LIGHT, MATERIALS, BALL, TRIANGLE]);
    let s = Scene::from_toml_str(&text, ".").unwrap();
    assert_eq!(
        (s.lights.len(), s.materials.len(), s.objects.len()),
        (1, 2, 2)
    );
}

// Unknown keys, in every kind of table.
refusals! {
    unknown_top_level_key: scene(&["colour = [1, 1, 1]\n", CAMERA])
        => "colour", "unknown key", Some("colour =");
    unknown_render_key: scene(&["[render]\nwidth = 40\nwidht = 40\n", CAMERA])
        => "render.widht", "unknown key", Some("widht");
    unknown_camera_key: scene(&[CAMERA, "zoom = 2\n"])
        => "camera.zoom", "unknown key", Some("zoom");
    unknown_material_key: scene(&[CAMERA, "[materials.m]\nkd = 0.5\ncolour = [1, 0, 0]\n"])
        => "materials.m.colour", "unknown key", Some("colour");
    // The second light is lights[1]: indices are 0-based (docs/model.md §8).
    unknown_light_key: scene(&[CAMERA, LIGHT, LIGHT, "color = [1, 1, 1]\n"])
        => "lights[1].color", "unknown key", Some("color =");
    unknown_object_key: scene(&[CAMERA, MATERIALS, BALL, BALL, BALL, "centre = [0, 0, 0]\n"])
        => "objects[2].centre", "unknown key", Some("centre");
    // z_range belongs to quadrics only.
    z_range_on_a_triangle: with_object(&format!("{TRIANGLE}z_range = [0, 1]\n"))
        => "objects[0].z_range", "unknown key", Some("z_range");
    unknown_inline_texture_key: scene(&[
        CAMERA,
        "[materials.m]\ntexture = { checker = [[1, 1, 1], [0, 0, 0]], repeats = [2, 2] }\n",
    ]) => "materials.m.texture.repeats", "unknown key", Some("repeats");
    unknown_texture_table_key: scene(&[
        CAMERA,
        "[materials.m.texture]\nchecker = [[1, 1, 1], [0, 0, 0]]\nscale = 2\n",
    ]) => "materials.m.texture.scale", "unknown key", Some("scale");
}

// An unknown key or value suggests the nearest valid one: by spelling, or
// by the name other tools give it (the Phong exponent is `p`).
refusals! {
    phong_suggests_p: scene(&[CAMERA, "[materials.m]\nkd = 0.5\nphong = 20\n"])
        => "materials.m.phong", "unknown key; did you mean `p`?", Some("phong");
    misspelt_material_key_suggests_the_key: scene(&[CAMERA, "[materials.m]\natenuation = 2\n"])
        => "materials.m.atenuation", "unknown key; did you mean `attenuation`?", Some("atenuation");
    centre_suggests_center: scene(&[CAMERA, MATERIALS, BALL, "centre = [0, 0, 0]\n"])
        => "objects[0].centre", "unknown key; did you mean `center`?", Some("centre");
    elipsoid_suggests_ellipsoid: with_object(&BALL.replace("\"ellipsoid\"", "\"elipsoid\""))
        => "objects[0].type",
           // The types listed are the registration table's (crate::shape).
           &format!("unknown object type \"elipsoid\" (expected {}); did you mean `ellipsoid`?", vitrum::shape::expected_types()),
           Some("elipsoid");
    misspelt_material_name_suggests_the_material: with_object(&BALL.replace("\"glass\"", "\"glas\""))
        => "objects[0].material", "unknown material \"glas\"; did you mean `glass`?", Some("\"glas\"");
    misspelt_shadow_mode_suggests_the_mode: scene(&["[render]\nshadows = \"realistc\"\n", CAMERA])
        => "render.shadows",
           "unknown shadow mode \"realistc\" (expected \"none\", \"solid\", \"realistic\" or \"caustics\"); did you mean `realistic`?",
           Some("realistc");
    // No valid key is near: the message lists the table's keys instead.
    far_unknown_key_lists_the_known_keys: scene(&[CAMERA, "[materials.m]\nroughness = 0.2\n"])
        => "materials.m.roughness",
           "unknown key (known keys here: abbe, absorption, attenuation, caustics, color, ior, kd, ks, p, texture)",
           Some("roughness");
    // A misspelt required key is reported as that key, not as the missing one.
    look_ad_is_reported_before_the_missing_look_at:
        scene(&[&CAMERA.replace("look_at", "look_ad")])
        => "camera.look_ad", "unknown key; did you mean `look_at`?", Some("look_ad");
    // Unknown top-level keys come first: not "camera: required key is missing".
    include_is_unknown_before_the_missing_camera: "include = \"other.toml\"\n"
        => "include", "unknown key (known keys here: ambient, background, render", Some("include");
    camra_suggests_camera: CAMERA.replace("[camera]", "[camra]")
        => "camra", "unknown key; did you mean `camera`?", Some("camra");
}

// References to materials, and media that must be transparent.
refusals! {
    unknown_material_name: with_object(&BALL.replace("\"glass\"", "\"glas\""))
        => "objects[0].material", "unknown material \"glas\"", Some("\"glas\"");
    unknown_outside_material: with_object(&format!("{BALL}outside = \"water\"\n"))
        => "objects[0].outside", "unknown material \"water\"", Some("water");
    outside_material_without_ior: with_object(&format!("{BALL}outside = \"m\"\n"))
        => "objects[0].outside",
        "material \"m\" has no ior: a medium must be transparent", Some("outside");
    camera_medium_without_ior: scene(&[CAMERA, "medium = \"m\"\n", MATERIALS])
        => "camera.medium",
        "material \"m\" has no ior: a medium must be transparent", Some("medium");
    camera_medium_unknown: scene(&[CAMERA, "medium = \"water\"\n", MATERIALS])
        => "camera.medium", "unknown material \"water\"", Some("medium");
}

// Non-finite numbers: TOML's nan and inf, wherever a number goes.
refusals! {
    nan_in_a_vector: with_object(&BALL.replace("center = [0, 0, 1]", "center = [0, nan, 1]"))
        => "objects[0].center[1]", "must be a finite number", Some("nan");
    inf_in_ambient: scene(&["ambient = [inf, 0, 0]\n", CAMERA])
        => "ambient[0]", "must be a finite number", Some("inf");
    negative_inf_fov: CAMERA.replace("fov = 40", "fov = -inf")
        => "camera.fov", "must be a finite number", Some("fov");
    nan_cutoff: scene(&["[render]\ncutoff = nan\n", CAMERA])
        => "render.cutoff", "must be a finite number", Some("cutoff");
    nan_light_intensity: scene(&[CAMERA, &LIGHT.replace("0.8]", "+nan]")])
        => "lights[0].intensity[2]", "must be a finite number", Some("intensity");
    inf_ior: scene(&[CAMERA, "[materials.m]\nior = inf\n"])
        => "materials.m.ior", "must be a finite number", Some("ior");
    nan_repeat: scene(&[
        CAMERA,
        "[materials.m]\ntexture = { checker = [[1, 1, 1], [0, 0, 0]], repeat = [nan, 1] }\n",
    ]) => "materials.m.texture.repeat[0]", "must be a finite number", Some("repeat");
}

// Material ranges.
refusals! {
    kd_above_one: scene(&[CAMERA, "[materials.m]\nkd = 1.5\n"])
        => "materials.m.kd", "kd must be in [0, 1], got 1.5", Some("kd");
    kd_below_zero: scene(&[CAMERA, "[materials.m]\nkd = -0.25\n"])
        => "materials.m.kd", "kd must be in [0, 1], got -0.25", Some("kd");
    ks_above_one: scene(&[CAMERA, "[materials.m]\nks = 2\n"])
        => "materials.m.ks", "ks must be in [0, 1], got 2", Some("ks");
    ks_below_zero: scene(&[CAMERA, "[materials.m]\nks = -0.01\n"])
        => "materials.m.ks", "ks must be in [0, 1], got -0.01", Some("ks");
    negative_phong_exponent: scene(&[CAMERA, "[materials.m]\np = -1\n"])
        => "materials.m.p", "the Phong exponent p must be >= 0", Some("p =");
    ior_not_positive: scene(&[CAMERA, "[materials.m]\nior = 0\n"])
        => "materials.m.ior", "ior must be > 0, got 0", Some("ior");
    attenuation_not_positive: scene(&[CAMERA, "[materials.m]\nior = 1.5\nattenuation = -2\n"])
        => "materials.m.attenuation", "attenuation must be > 0, got -2", Some("attenuation");
}

// Geometry.
refusals! {
    zero_semi_axis: with_object(&BALL.replace("[1, 1, 1]", "[0.5, 0, 0.5]"))
        => "objects[0].axes", "semi-axes must be > 0", Some("axes");
    negative_hyperboloid_axis: with_object(
        "[[objects]]\ntype = \"hyperboloid\"\ncenter = [0, 0, 0]\naxes = [1, 1, -3]\nmaterial = \"m\"\n",
    ) => "objects[0].axes", "semi-axes must be > 0", Some("axes");
    z_range_reversed: with_object(&format!("{BALL}z_range = [1, 0.5]\n"))
        => "objects[0].z_range", "zmin must be <= zmax, got [1, 0.5]", Some("z_range");
    zero_area_triangle_collinear: with_object(
        &TRIANGLE.replace("[[0, 0, 0], [1, 0, 0], [0, 1, 0]]", "[[0, 0, 0], [1, 1, 1], [2, 2, 2]]"),
    ) => "objects[0].vertices", "triangle has zero area", Some("vertices");
    zero_area_triangle_repeated_vertex: scene(&[
        CAMERA,
        MATERIALS,
        TRIANGLE,
        &TRIANGLE.replace("[[0, 0, 0], [1, 0, 0], [0, 1, 0]]", "[[3, 3, 3], [3, 3, 3], [0, 1, 0]]"),
    ]) => "objects[1].vertices", "triangle has zero area", Some("[3, 3, 3]");
    triangle_with_two_vertices: with_object(
        &TRIANGLE.replace("[[0, 0, 0], [1, 0, 0], [0, 1, 0]]", "[[0, 0, 0], [1, 0, 0]]"),
    ) => "objects[0].vertices", "expected 3 vertices, found 2", Some("vertices");
    triangle_with_two_uv_pairs: with_object(&format!("{TRIANGLE}uv = [[0, 0], [1, 0]]\n"))
        => "objects[0].uv", "expected 3 uv pairs, found 2", Some("uv");
    disk_radius_zero: with_object(
        "[[objects]]\ntype = \"disk\"\ncenter = [0, 0, 0]\nradius = 0\nmaterial = \"m\"\n",
    ) => "objects[0].radius", "radius must be > 0, got 0", Some("radius = 0");
    disk_inner_radius_not_below_radius: with_object(
        "[[objects]]\ntype = \"disk\"\ncenter = [0, 0, 0]\nradius = 1\ninner_radius = 1\nmaterial = \"m\"\n",
    ) => "objects[0].inner_radius", "inner_radius must be in [0, radius), got 1", Some("inner_radius");
    disk_negative_inner_radius: with_object(
        "[[objects]]\ntype = \"disk\"\ncenter = [0, 0, 0]\nradius = 1\ninner_radius = -0.5\nmaterial = \"m\"\n",
    ) => "objects[0].inner_radius", "inner_radius must be in [0, radius), got -0.5", Some("inner_radius");
}

// [render] and its limits (docs/model.md §7).
refusals! {
    width_zero: scene(&["[render]\nwidth = 0\n", CAMERA])
        => "render.width", "image size must be > 0", Some("width");
    height_zero: scene(&["[render]\nheight = 0\n", CAMERA])
        => "render.height", "image size must be > 0", Some("height");
    width_16385: scene(&["[render]\nwidth = 16385\n", CAMERA])
        => "render.width", "image size must be at most 16384, got 16385", Some("width");
    height_16385: scene(&["[render]\nheight = 16385\n", CAMERA])
        => "render.height", "image size must be at most 16384, got 16385", Some("height");
    negative_width: scene(&["[render]\nwidth = -4\n", CAMERA])
        => "render.width", "must be >= 0", Some("width");
    max_depth_17: scene(&["[render]\nmax_depth = 17\n", CAMERA])
        => "render.max_depth", "max_depth must be in 0..=16, got 17", Some("max_depth");
    samples_17: scene(&["[render]\nsamples = 17\n", CAMERA])
        => "render.samples", "samples must be in 1..=16, got 17", Some("samples");
    samples_0: scene(&["[render]\nsamples = 0\n", CAMERA])
        => "render.samples", "samples must be in 1..=16, got 0", Some("samples");
    negative_cutoff: scene(&["[render]\ncutoff = -0.5\n", CAMERA])
        => "render.cutoff", "cutoff must be >= 0", Some("cutoff");
    unknown_shadow_mode: scene(&["[render]\nshadows = \"soft\"\n", CAMERA])
        => "render.shadows",
        "unknown shadow mode \"soft\" (expected \"none\", \"solid\", \"realistic\" or \"caustics\")",
        Some("shadows");
}

#[test]
fn largest_limits_are_accepted() {
    let render = "[render]\nwidth = 16384\nheight = 16384\nmax_depth = 16\nsamples = 16\n";
    let s = Scene::from_toml_str(&scene(&[render, CAMERA]), ".").unwrap();
    assert_eq!((s.render.width, s.render.height), (16384, 16384));
    assert_eq!((s.render.max_depth, s.render.samples), (16, 16));
}

// The camera.
refusals! {
    elevation_90: CAMERA.replace("elevation = 20", "elevation = 90")
        => "camera.elevation", "|elevation| must be < 90 degrees", Some("elevation");
    elevation_minus_90: CAMERA.replace("elevation = 20", "elevation = -90.0")
        => "camera.elevation", "|elevation| must be < 90 degrees", Some("elevation");
    fov_0: CAMERA.replace("fov = 40", "fov = 0")
        => "camera.fov", "fov must be in (0, 180) degrees", Some("fov");
    fov_180: CAMERA.replace("fov = 40", "fov = 180.0")
        => "camera.fov", "fov must be in (0, 180) degrees", Some("fov");
    camera_radius_zero: CAMERA.replace("radius = 5", "radius = 0")
        => "camera.radius", "radius must be > 0", Some("radius");
    camera_radius_negative: CAMERA.replace("radius = 5", "radius = -2.5")
        => "camera.radius", "radius must be > 0", Some("radius");
    look_at_form_with_orbit_key:
        "[camera]\neye = [0, -5, 1]\nlook_at = [0, 0, 0]\nfov = 40\nradius = 5\n"
        => "camera.radius", MIXED, Some("radius");
    look_at_form_with_azimuth:
        "[camera]\neye = [0, -5, 1]\nup = [0, 0, 1]\nlook_at = [0, 0, 0]\nfov = 40\nazimuth = 3\n"
        => "camera.azimuth", MIXED, Some("azimuth");
    orbit_form_with_up: CAMERA.replace("fov = 40", "fov = 40\nup = [0, 0, 1]")
        => "camera.up", MIXED, Some("up =");
    // `up` with no orbit key: the look-at form was meant and `eye` is missing;
    // nothing is mixed.
    look_at_form_without_eye: "[camera]\nlook_at = [0, 0, 0]\nup = [0, 0, 1]\nfov = 40\n"
        => "camera.eye", "required key is missing", Some("[camera]");
    look_at_form_eye_equals_target: "[camera]\neye = [1, 2, 3]\nlook_at = [1, 2, 3]\nfov = 40\n"
        => "camera.eye", "eye and look_at must differ", Some("eye");
    look_at_form_up_parallel_to_view:
        "[camera]\neye = [0, 0, 5]\nlook_at = [0, 0, 0]\nup = [0, 0, 2]\nfov = 40\n"
        => "camera.up", "up must not be zero or parallel to the view direction", Some("up");
}

#[test]
fn elevation_just_below_90_is_accepted() {
    let text = CAMERA.replace("elevation = 20", "elevation = 89.9");
    assert!(Scene::from_toml_str(&text, ".").is_ok());
}

// Colours and intensities must be >= 0.
refusals! {
    negative_material_colour: scene(&[CAMERA, "[materials.m]\ncolor = [0.5, -0.1, 0.5]\n"])
        => "materials.m.color", "colour components must be >= 0", Some("color");
    negative_background: scene(&["background = [0, 0, -1]\n", CAMERA])
        => "background", "colour components must be >= 0", Some("background");
    negative_ambient: scene(&["ambient = [-0.1, 0, 0]\n", CAMERA])
        => "ambient", "colour components must be >= 0", Some("ambient");
    negative_checker_colour: scene(&[
        CAMERA,
        "[materials.m]\ntexture = { checker = [[1, 1, 1], [0, -2, 0]] }\n",
    ]) => "materials.m.texture.checker[1]", "colour components must be >= 0", Some("checker");
    negative_light_intensity: scene(&[CAMERA, &LIGHT.replace("[0.8, 0.8, 0.8]", "[0.8, -0.8, 0.8]")])
        => "lights[0].intensity", "intensity components must be >= 0", Some("intensity");
}

// Texture tables.
refusals! {
    repeat_zero: scene(&[
        CAMERA,
        "[materials.m]\ntexture = { checker = [[1, 1, 1], [0, 0, 0]], repeat = [0, 4] }\n",
    ]) => "materials.m.texture.repeat", "repeat must be > 0", Some("repeat");
    repeat_negative: scene(&[
        CAMERA,
        "[materials.m]\ntexture = { checker = [[1, 1, 1], [0, 0, 0]], repeat = [4, -1] }\n",
    ]) => "materials.m.texture.repeat", "repeat must be > 0", Some("repeat");
    texture_with_neither_checker_nor_file: scene(&[CAMERA, "[materials.m]\ntexture = { repeat = [2, 2] }\n"])
        => "materials.m.texture",
        "a texture needs checker = [[..], [..]] or file = \"..\"", Some("texture");
    texture_with_checker_and_file: scene(&[
        CAMERA,
        "[materials.m]\ntexture = { checker = [[1, 1, 1], [0, 0, 0]], file = \"wood.png\" }\n",
    ]) => "materials.m.texture.checker", "give either checker or file, not both", Some("texture");
    checker_with_three_colours: scene(&[
        CAMERA,
        "[materials.m]\ntexture = { checker = [[1, 1, 1], [0, 0, 0], [1, 0, 0]] }\n",
    ]) => "materials.m.texture.checker", "expected 2 colours, found 3", Some("texture");
}

// Wrong types.
refusals! {
    string_for_a_number: scene(&[CAMERA, "[materials.m]\nkd = \"0.5\"\n"])
        => "materials.m.kd", "expected a number, found a string", Some("kd");
    string_for_an_integer: scene(&["[render]\nwidth = \"400\"\n", CAMERA])
        => "render.width", "expected an integer, found a string", Some("width");
    float_for_an_integer: scene(&["[render]\nsamples = 2.5\n", CAMERA])
        => "render.samples", "expected an integer, found a float", Some("samples");
    number_for_a_vector: CAMERA.replace("look_at = [0, 0, 0]", "look_at = 3")
        => "camera.look_at", "expected an array, found an integer", Some("look_at");
    vector_of_two: CAMERA.replace("look_at = [0, 0, 0]", "look_at = [0, 0]")
        => "camera.look_at", "expected 3 numbers, found 2", Some("look_at");
    string_for_a_boolean: with_object(&format!("{BALL}flip_normal = \"yes\"\n"))
        => "objects[0].flip_normal", "expected a boolean, found a string", Some("flip_normal");
    number_for_a_material_name: with_object(&BALL.replace("\"glass\"", "7"))
        => "objects[0].material", "expected a string, found an integer", Some("material = 7");
    number_for_a_table: scene(&["render = 5\n", CAMERA])
        => "render", "expected a table, found an integer", Some("render");
    number_for_lights: scene(&["lights = 5\n", CAMERA])
        => "lights", "expected an array, found an integer", Some("lights");
    number_for_a_material: scene(&[CAMERA, "[materials]\nm = 5\n"])
        => "materials.m", "expected a table, found an integer", Some("m = 5");
}

// Missing required keys, and object types.
refusals! {
    missing_camera: scene(&[LIGHT, MATERIALS, BALL])
        => "camera", "required key is missing", None;
    missing_camera_fov: CAMERA.replace("fov = 40\n", "")
        => "camera.fov", "required key is missing", Some("[camera]");
    missing_object_material: with_object(&BALL.replace("material = \"glass\"\n", ""))
        => "objects[0].material", "required key is missing", Some("[[objects]]");
    missing_object_type: with_object(&BALL.replace("type = \"ellipsoid\"\n", ""))
        => "objects[0].type", "required key is missing", Some("[[objects]]");
    missing_light_position: scene(&[CAMERA, "[[lights]]\nintensity = [1, 1, 1]\n"])
        => "lights[0].position", "required key is missing", Some("[[lights]]");
    missing_mesh_file: with_object(
        "[[objects]]\ntype = \"mesh\"\nfile = \"bunny.obj\"\nmaterial = \"glass\"\n",
    ) => "objects[0].file", "./bunny.obj: cannot read", Some("bunny.obj");
    // (`sphere` was this test's unknown type until it became a shorthand.)
    unknown_object_type: with_object(&BALL.replace("ellipsoid", "cube"))
        => "objects[0].type", "unknown object type \"cube\"", Some("cube");
}

#[test]
fn missing_light_intensity() {
    let text = scene(&[CAMERA, LIGHT, "[[lights]]\nposition = [1, 2, 3]\n"]);
    let err = refuse(
        &text,
        "lights[1].intensity",
        "required key is missing",
        None,
    );
    // The line is the header of the light that lacks the key, not the first one's.
    let start = text.rfind("[[lights]]").unwrap();
    let header = text[..start].lines().count() + 1;
    assert_eq!(err.line, Some(header), "got `{err}`");
}

#[test]
fn outside_and_flip_normal_are_allowed_on_every_type() {
    // docs/model.md §8: these two keys are not "unknown" on any object type.
    let extra = "outside = \"glass\"\nflip_normal = true\n";
    let objects = [
        TRIANGLE.to_string(),
        BALL.to_string(),
        BALL.replace("ellipsoid", "hyperboloid"),
        "[[objects]]\ntype = \"disk\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n".into(),
    ]
    .map(|o| o + extra);
    let mut parts = vec![CAMERA, MATERIALS];
    parts.extend(objects.iter().map(String::as_str));
    let s = Scene::from_toml_str(&scene(&parts), ".").unwrap();
    assert_eq!(s.objects.len(), 4);
    let glass = s.materials.iter().position(|m| m.name == "glass");
    assert!(glass.is_some());
    assert!(
        s.objects
            .iter()
            .all(|o| o.flip_normal && o.outside == glass)
    );
}

#[test]
fn z_range_equal_bounds_are_allowed() {
    // Inclusive bounds (docs/model.md §8): zmin == zmax is a valid, if thin, range.
    let text = with_object(&format!("{BALL}z_range = [1, 1]\n"));
    assert!(Scene::from_toml_str(&text, ".").is_ok());
}

// ---- malformed TOML -----------------------------------------------------

#[test]
fn toml_syntax_error_names_its_line() {
    let text = scene(&[CAMERA, "[materials.m]\nkd = 0.5\nks = = 0.2\n"]);
    let err = Scene::from_toml_str(&text, ".").unwrap_err();
    assert!(
        err.path.is_empty(),
        "a syntax error concerns the whole file"
    );
    assert!(err.to_string().starts_with("invalid TOML: "), "got `{err}`");
    assert_eq!(err.line, Some(line_of(&text, "ks = =")), "got `{err}`");
}

#[test]
fn toml_unclosed_table_header() {
    let text = "ambient = [0, 0, 0]\n[camera\nfov = 40\n";
    let err = Scene::from_toml_str(text, ".").unwrap_err();
    assert!(err.to_string().contains("invalid TOML"), "got `{err}`");
    assert_eq!(err.line, Some(2), "got `{err}`");
}

#[test]
fn toml_duplicate_key() {
    let text = scene(&[CAMERA, "[materials.m]\nkd = 0.5\nkd = 0.6\n"]);
    let err = Scene::from_toml_str(&text, ".").unwrap_err();
    assert!(err.to_string().contains("invalid TOML"), "got `{err}`");
    assert_eq!(err.line, Some(line_of(&text, "kd = 0.6")), "got `{err}`");
}

// ---- texture files (through Scene::load) --------------------------------

/// A fresh, empty folder under the system temp folder, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("vitrum-scene-errors-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    fn write(&self, name: &str, contents: impl AsRef<[u8]>) {
        std::fs::write(self.0.join(name), contents).unwrap();
    }

    /// Writes a scene using `file` as its texture, and loads it.
    fn load_with_texture(&self, file: &str) -> Result<Scene, SceneError> {
        let material =
            format!("[materials.m]\ntexture = {{ file = \"{file}\", repeat = [2, 2] }}\n");
        self.write("scene.toml", scene(&[CAMERA, &material]));
        Scene::load(self.0.join("scene.toml"))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The texture's line in the scene `load_with_texture` writes.
const TEXTURE_LINE: usize = 9;

/// An 8x8 PNG, encoded in memory.
fn png_bytes() -> Vec<u8> {
    let img = image::RgbImage::from_fn(8, 8, |x, y| image::Rgb([x as u8 * 30, y as u8 * 30, 7]));
    let mut bytes = std::io::Cursor::new(Vec::new());
    img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
    bytes.into_inner()
}

/// Asserts a texture file error: key path, message, file name, scene file and line.
#[track_caller]
fn assert_texture_error(dir: &TempDir, err: &SceneError, message: &str, file: &str) {
    let shown = err.to_string();
    assert_eq!(err.path, "materials.m.texture.file", "got `{shown}`");
    assert!(
        shown.contains(&format!("materials.m.texture.file: {message}")),
        "`{shown}` should say `{message}`"
    );
    assert!(shown.contains(file), "`{shown}` should name {file}");
    assert_eq!(
        err.file.as_deref(),
        Some(dir.0.join("scene.toml").as_path())
    );
    assert_eq!(err.line, Some(TEXTURE_LINE), "got `{shown}`");
}

#[test]
fn texture_file_missing() {
    let dir = TempDir::new("missing");
    let err = dir.load_with_texture("nowhere.png").unwrap_err();
    assert_texture_error(&dir, &err, "cannot open texture file", "nowhere.png");
}

#[test]
fn texture_file_is_text() {
    let dir = TempDir::new("text");
    dir.write("notes.png", "this is not a picture\n");
    let err = dir.load_with_texture("notes.png").unwrap_err();
    // The .png extension makes the decoder try PNG, which fails.
    assert_texture_error(&dir, &err, "cannot decode texture file", "notes.png");
}

#[test]
fn texture_file_is_text_without_image_extension() {
    let dir = TempDir::new("text-txt");
    dir.write("notes.txt", "still not a picture\n");
    let err = dir.load_with_texture("notes.txt").unwrap_err();
    assert_texture_error(&dir, &err, "texture file", "notes.txt");
    assert!(
        err.to_string().contains("is not an image vitrum can read"),
        "got `{err}`"
    );
}

#[test]
fn texture_file_truncated_png() {
    let dir = TempDir::new("truncated");
    let full = png_bytes();
    dir.write("full.png", &full);
    dir.write("cut.png", &full[..full.len() / 2]);
    // The whole file loads: what fails below is the truncation.
    let loaded = dir.load_with_texture("full.png").unwrap();
    assert!(loaded.materials[0].texture.is_some());
    let err = dir.load_with_texture("cut.png").unwrap_err();
    assert_texture_error(&dir, &err, "cannot decode texture file", "cut.png");
}

#[test]
fn texture_file_png_signature_only() {
    let dir = TempDir::new("signature");
    // The 8-byte signature alone: no image header at all.
    dir.write("sig.png", &png_bytes()[..8]);
    let err = dir.load_with_texture("sig.png").unwrap_err();
    assert_texture_error(&dir, &err, "cannot decode texture file", "sig.png");
}

#[test]
fn missing_scene_file() {
    let dir = TempDir::new("no-scene");
    let err = Scene::load(dir.0.join("absent.toml")).unwrap_err();
    let shown = err.to_string();
    assert!(shown.starts_with("cannot read scene file"), "got `{shown}`");
    assert!(shown.contains("absent.toml"), "got `{shown}`");
}

#[test]
fn texture_paths_resolve_against_the_scene_folder() {
    // from_toml_str's base folder, not the working folder, anchors the path.
    let dir = TempDir::new("base");
    dir.write("t.png", png_bytes());
    let material = "[materials.m]\ntexture = { file = \"t.png\" }\n";
    let text = scene(&[CAMERA, material]);
    assert!(Scene::from_toml_str(&text, &dir.0).is_ok());
    let err = Scene::from_toml_str(&text, Path::new("/nonexistent-vitrum-folder")).unwrap_err();
    assert!(
        err.to_string().contains("cannot open texture file"),
        "got `{err}`"
    );
}
