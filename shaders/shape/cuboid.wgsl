// type = "box": a cuboid (docs/model.md §3.12), in its own frame
// l = R^T (p - center) the box |l_a| <= half_a; face 2a is the side
// l_a = -half_a, face 2a + 1 the side +half_a. The same functions, in the
// same order, are in src/shape/cuboid.rs.

// Box, basic intersection: where the line is inside the three slabs.
fn cuboid_basic(half: vec3<f32>, ol: vec3<f32>, dl: vec3<f32>) -> Span {
    var s = span_clip(span_all(), ol.x, dl.x, -half.x, half.x, vec2<u32>(0u, 1u));
    s = span_clip(s, ol.y, dl.y, -half.y, half.y, vec2<u32>(2u, 3u));
    return span_clip(s, ol.z, dl.z, -half.z, half.z, vec2<u32>(4u, 5u));
}

// Box, the outward normal of `face` in its frame.
fn cuboid_normal(face: u32) -> vec3<f32> {
    let a = face / 2u;
    let s = select(-1.0, 1.0, face % 2u == 1u);
    return vec3<f32>(select(0.0, s, a == 0u), select(0.0, s, a == 1u), select(0.0, s, a == 2u));
}

// Box, the tie window of a crossing at t through `face` (flat: a disk's).
fn cuboid_tolerance(half: vec3<f32>, dl: vec3<f32>, t: f32, face: u32, rel: vec3<f32>) -> f32 {
    let a = face / 2u;
    return face_tolerance(t, half[a], dl[a], rel);
}

// Box, interaction at t through `face`: the hit put on the face exactly and
// inside its edges.
fn cuboid_interaction(half: vec3<f32>, ol: vec3<f32>, dl: vec3<f32>, t: f32, face: u32) -> SolidPoint {
    let a = face / 2u;
    var l = clamp(ol + t * dl, -half, half);
    l[a] = select(-half[a], half[a], face % 2u == 1u);
    var err = gamma(12.0) * (abs(ol) + abs(t * dl));
    err[a] = 0.0;
    return SolidPoint(l, err, face_extra(l, half[a]));
}

// Box, texture coordinates at l on `face`: its other two axes in cyclic
// order, 0 at the face's lower edge to 1 at its upper.
fn cuboid_uv(half: vec3<f32>, l: vec3<f32>, face: u32) -> vec2<f32> {
    let a = face / 2u;
    let b = (a + 1u) % 3u;
    let c = (a + 2u) % 3u;
    return vec2<f32>((l[b] / half[b] + 1.0) / 2.0, (l[c] / half[c] + 1.0) / 2.0);
}
