// type = "cylinder": a capped cylinder (docs/model.md §3.12), in its own
// frame l = R^T (p - center) the solid l_x^2 + l_y^2 <= r^2,
// 0 <= l_z <= height; faces 0 the wall, 1 the base, 2 the top. The same
// functions, in the same order, are in src/shape/cylinder.rs.

const CYLINDER_WALL: u32 = 0u;
const CYLINDER_BASE: u32 = 1u;
const CYLINDER_TOP: u32 = 2u;

// Cylinder, the wall's span: the stable roots, the discriminant by
// Lagrange's identity a r^2 - (o x d)_z^2 (f32 needs it for rays from far
// away, as quadric_roots).
fn cylinder_wall(r2: f32, ol: vec3<f32>, dl: vec3<f32>) -> Span {
    let a = dl.x * dl.x + dl.y * dl.y;
    var s = span_all();
    if a == 0.0 {
        s.hit = ol.x * ol.x + ol.y * ol.y <= r2;
        return s;
    }
    let b = ol.x * dl.x + ol.y * dl.y;
    let c = ol.x * ol.x + ol.y * ol.y - r2;
    let cr = ol.x * dl.y - ol.y * dl.x;
    let disc = a * r2 - cr * cr;
    if disc < 0.0 {
        s.hit = false;
        return s;
    }
    let q = -(b + select(-1.0, 1.0, b >= 0.0) * sqrt(disc));
    var t0 = 0.0;
    var t1 = 0.0;
    if q != 0.0 {
        t0 = q / a;
        t1 = c / q;
    }
    s.t = vec2<f32>(min(t0, t1), max(t0, t1));
    return s;
}

// Cylinder, basic intersection: the wall's span clipped to the caps' slab.
fn cylinder_basic(radius: f32, r2: f32, height: f32, ol: vec3<f32>, dl: vec3<f32>) -> Span {
    let s = cylinder_wall(r2, ol, dl);
    if !s.hit {
        return s;
    }
    return span_clip(s, ol.z, dl.z, 0.0, height, vec2<u32>(CYLINDER_BASE, CYLINDER_TOP));
}

// Cylinder, the outward normal of `face` at l, in its frame.
fn cylinder_normal(face: u32, l: vec3<f32>) -> vec3<f32> {
    if face == CYLINDER_WALL {
        let len = length(l.xy);
        if len > 0.0 {
            return vec3<f32>(l.xy / len, 0.0);
        }
        return vec3<f32>(0.0, 0.0, 1.0);
    }
    return vec3<f32>(0.0, 0.0, select(1.0, -1.0, face == CYLINDER_BASE));
}

// Cylinder, the tie window of a crossing at t: none on the curved wall, a
// flat face's on a cap.
fn cylinder_tolerance(height: f32, dl: vec3<f32>, t: f32, face: u32, rel: vec3<f32>) -> f32 {
    if face == CYLINDER_WALL {
        return 0.0;
    }
    return face_tolerance(t, select(height, 0.0, face == CYLINDER_BASE), dl.z, rel);
}

// Cylinder, interaction at t through `face`: radially onto the wall, into
// a cap's plane exactly.
fn cylinder_interaction(radius: f32, height: f32, ol: vec3<f32>, dl: vec3<f32>, t: f32, face: u32) -> SolidPoint {
    var l = ol + t * dl;
    let rho = length(l.xy);
    if face == CYLINDER_WALL {
        if rho > 0.0 {
            l = vec3<f32>(l.xy * (radius / rho), l.z);
        }
        l.z = clamp(l.z, 0.0, height);
        // The quadric's twenty roundings (quadric_interaction).
        return SolidPoint(l, gamma(20.0) * abs(l), face_extra(l, radius));
    }
    if rho > radius {
        l = vec3<f32>(l.xy * (radius / rho), l.z);
    }
    l.z = select(height, 0.0, face == CYLINDER_BASE);
    var err = gamma(12.0) * (abs(ol) + abs(t * dl));
    err.z = 0.0;
    return SolidPoint(l, err, face_extra(l, height));
}

// Cylinder, texture coordinates at l on `face`: the turn and the height
// on the wall, the turn and the distance from the axis on a cap.
fn cylinder_uv(radius: f32, height: f32, l: vec3<f32>, face: u32) -> vec2<f32> {
    if face == CYLINDER_WALL {
        return vec2<f32>(turn(l.x, l.y), l.z / height);
    }
    return vec2<f32>(turn(l.x, l.y), length(l.xy) / radius);
}
