// The meshes' triangles through the driver's acceleration structure
// (Vulkan ray queries, `--accel rayquery`), composed only into the variant
// that uses it (it needs `enable wgpu_ray_query;`). The structure is only a
// finder: every triangle it reports is offered to walk_prim, the same
// watertight test with error bounds the BVH's walk runs, so the hits, their
// tie rule and the spawn offsets are the compute path's. The query forces
// every triangle to be reported as a candidate (RAY_FLAG_FORCE_NO_OPAQUE),
// so the driver's own, differently rounded test never decides a hit; a
// nearest search commits each triangle our test takes, which lets the
// driver cull what lies beyond it. Its extent starts at the nearest
// crossing the lists found, plus its tie window, widened for the driver's
// rounding of t. (Letting the driver pick the nearest triangle itself and
// testing only that one measured 1.6x faster on lavapipe but changed 14 of
// 30000 pixels of the wine glass, where it chose another triangle at an
// edge: BENCHMARKS.md, "Ray queries and the compute walk".)

// The driver's t may differ from ours by a few ulp: its extent is widened
// by this relative margin so that it never stops short of a triangle that
// our test takes (a wider extent only reports more candidates).
const QUERY_MARGIN: f32 = 1e-4;

fn query_walk(mode: u32, f: ptr<function, Found>, c: ptr<function, Crossings>, o: vec3<f32>, d: vec3<f32>, t_max: f32, after_t: f32, after_i: u32) -> bool {
    let inv = safe_inverse(d);
    let sh = shear_ray(d);
    let limit = select(t_max, search_limit(f), mode == WALK_NEAREST);
    var rq: ray_query;
    rayQueryInitialize(&rq, scene_accel, RayDesc(RAY_FLAG_FORCE_NO_OPAQUE, 0xffu, 0.0, min(limit * (1.0 + QUERY_MARGIN), 3.4028234e38), o, d));
    while rayQueryProceed(&rq) {
        let hit = rayQueryGetCandidateIntersection(&rq);
        let lim = select(t_max, search_limit(f), mode == WALK_NEAREST);
        let before = (*f).prim;
        let before_i = (*f).object;
        var k = hit.primitive_index;
        var stop: bool;
        // An instance's structure holds its mesh's triangles, which start
        // at the record's uv_ab.w in prims (the plain meshes' instance has
        // no record: custom index 0xffffff).
        let i = hit.instance_custom_data;
        if HAS_INSTANCES && i != 0xffffffu {
            k += bitcast<u32>(objects[i].uv_ab.w);
            stop = walk_placed(mode, f, c, k, i, o, d, sh, lim, after_t, after_i);
        } else {
            stop = walk_prim(mode, f, c, k, o, d, sh, inv, lim, after_t, after_i);
        }
        if stop {
            rayQueryTerminate(&rq);
            return true;
        }
        // A shared mesh's triangle k is every instance's: the object tells
        // which one our test took.
        if mode == WALK_NEAREST && (*f).prim == k && !(before == k && before_i == (*f).object) {
            rayQueryConfirmIntersection(&rq);
        }
    }
    return false;
}
