//! The shape kinds, one place each: the registration table every layer reads
//! (the loader, its "expected one of" message and suggestions, the GPU's
//! object order, `KIND_*` codes and shader switches), and one file per kind.
//! Each kind's file holds its TOML keys and validation, its bounds, its GPU
//! record, its precision extent, its f64 intersection in the order of its
//! WGSL twin `shaders/shape/<kind>.wgsl`, and its uv, with its tests beside
//! it (docs/architecture.md, "A shape").

pub mod cuboid;
pub mod cylinder;
pub mod disk;
mod frame;
pub mod quadric;
pub mod triangle;

pub use frame::{BoundedPoint, Ray};
pub(crate) use frame::{Frame, gamma};

use glam::DVec3;

use crate::scene::reader::Table;
use crate::scene::{SceneError, Shape, Transform};

/// The kinds of surface, one per [`Shape`] variant. Their order is the
/// GPU's object order (one range of objects per kind) and their index its
/// `KIND_*` code; [`KINDS`] registers each.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    Triangle,
    Ellipsoid,
    Hyperboloid,
    Disk,
    /// `type = "box"`: a cuboid (`box` is a Rust keyword).
    Cuboid,
    Cylinder,
    /// A whole mesh: on the GPU its record holds the material, and its
    /// triangles are primitives of the BVH.
    Mesh,
}

/// How the loader reads a kind's keys: its own file's reader, or the scene
/// loader's (the kinds that predate this table).
#[derive(Clone, Copy)]
pub enum Reader {
    Own(fn(&Table, &Transform) -> Result<Shape, SceneError>),
    Loader,
}

/// One kind's entry: what a scene file calls it and the shader switch that
/// compiles its code in.
#[derive(Clone, Copy)]
pub struct Registration {
    pub kind: Kind,
    /// The `type` a scene file gives it.
    pub name: &'static str,
    /// The WGSL constant that is true when a scene has the kind.
    pub flag: &'static str,
    pub reader: Reader,
}

/// The registration table: one line per kind, in [`Kind`]'s order.
pub const KINDS: [Registration; 7] = [
    Registration {
        kind: Kind::Triangle,
        name: "triangle",
        flag: "HAS_TRIANGLES",
        reader: Reader::Own(triangle::read),
    },
    Registration {
        kind: Kind::Ellipsoid,
        name: "ellipsoid",
        flag: "HAS_ELLIPSOIDS",
        reader: Reader::Own(quadric::read_ellipsoid),
    },
    Registration {
        kind: Kind::Hyperboloid,
        name: "hyperboloid",
        flag: "HAS_HYPERBOLOIDS",
        reader: Reader::Own(quadric::read_hyperboloid),
    },
    Registration {
        kind: Kind::Disk,
        name: "disk",
        flag: "HAS_DISKS",
        reader: Reader::Own(disk::read),
    },
    Registration {
        kind: Kind::Cuboid,
        name: "box",
        flag: "HAS_CUBOIDS",
        reader: Reader::Own(cuboid::read),
    },
    Registration {
        kind: Kind::Cylinder,
        name: "cylinder",
        flag: "HAS_CYLINDERS",
        reader: Reader::Own(cylinder::read),
    },
    Registration {
        kind: Kind::Mesh,
        name: "mesh",
        flag: "HAS_MESHES",
        reader: Reader::Loader,
    },
];

/// Object types that are not kinds: a glTF file's objects, and the
/// shorthands `sphere` (an ellipsoid) and `quad` (two triangles).
pub const SHORTHANDS: [&str; 3] = ["gltf", "sphere", "quad"];

/// Every `type` a scene file may give an object.
pub fn object_types() -> impl Iterator<Item = &'static str> + Clone {
    KINDS.iter().map(|r| r.name).chain(SHORTHANDS)
}

/// The object types as a message lists them: "a, b, ... or z".
pub fn expected_types() -> String {
    let names: Vec<&str> = object_types().collect();
    let (last, rest) = names.split_last().expect("the table is not empty");
    format!("{} or {last}", rest.join(", "))
}

impl Kind {
    pub const ALL: [Kind; KINDS.len()] = {
        let mut all = [Kind::Triangle; KINDS.len()];
        let mut i = 0;
        while i < KINDS.len() {
            all[i] = KINDS[i].kind;
            i += 1;
        }
        all
    };

    /// The kind's code on the GPU: its index in [`Kind::ALL`].
    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn registration(self) -> &'static Registration {
        &KINDS[self as usize]
    }

    /// The `type` a scene file gives it.
    pub fn name(self) -> &'static str {
        self.registration().name
    }

    /// Whether it is a convex closed solid: entered once and left once by a
    /// ray's line (a [`Span`]).
    pub fn is_solid(self) -> bool {
        matches!(self, Kind::Cuboid | Kind::Cylinder)
    }
}

/// Where a ray's line is inside a convex solid: it enters at `t[0]` through
/// face `face[0]` and leaves at `t[1]` through `face[1]` (`t[0] <= t[1]`,
/// either may be negative or infinite). The face codes are the kind's own.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    pub t: [f64; 2],
    pub face: [u32; 2],
}

impl Span {
    /// The whole line, for a solid that does not bound it.
    pub(crate) const ALL: Span = Span {
        t: [f64::NEG_INFINITY, f64::INFINITY],
        face: [0, 0],
    };

    /// The span narrowed to the slab where the line's coordinate
    /// `o + t d` lies in `[lo, hi]`, the slab's faces `faces` (lower,
    /// upper); `None` when nothing is left. A line parallel to the slab
    /// keeps its span when inside it (the boundary included).
    pub(crate) fn clip(self, o: f64, d: f64, lo: f64, hi: f64, faces: [u32; 2]) -> Option<Span> {
        let mut s = self;
        if d == 0.0 {
            return (o >= lo && o <= hi).then_some(s);
        }
        let t_lo = (lo - o) / d;
        let t_hi = (hi - o) / d;
        // Entering through the lower face when the coordinate grows.
        let (near, far, f_near, f_far) = if d > 0.0 {
            (t_lo, t_hi, faces[0], faces[1])
        } else {
            (t_hi, t_lo, faces[1], faces[0])
        };
        if near > s.t[0] {
            s.t[0] = near;
            s.face[0] = f_near;
        }
        if far < s.t[1] {
            s.t[1] = far;
            s.face[1] = f_far;
        }
        (s.t[0] <= s.t[1]).then_some(s)
    }
}

/// The tie window (docs/model.md §3.11) of a crossing at `t` of a flat face
/// at `h` along a frame axis, the ray's coordinate `o` and direction `d`
/// along that axis: `t = (h - o) / d` rounds in the subtraction and the
/// division, and `o` in the change of frame (three roundings of
/// `|origin - center|` per component, `rel` its 1-norm), as a disk's bound.
pub(crate) fn face_tolerance(t: f64, h: f64, d: f64, rel: f64) -> f64 {
    gamma(3) * t.abs() + gamma(4) * (rel + h.abs()) / d.abs()
}

/// The distance along a face's normal that the next ray's test of that face
/// needs to see its origin on the right side: the rounding of its origin
/// carried into the frame and compared with the face (`l` the hit in the
/// frame, `size` the face's distance from the frame's origin).
pub(crate) fn face_extra(l: DVec3, size: f64) -> f64 {
    gamma(6) * (2.0 * l.abs().element_sum() + size)
}

/// The fraction of a turn about z from +x, in `[0, 1)` (a value that
/// rounds to 1 is 0; docs/model.md §8.6).
pub(crate) fn turn(x: f64, y: f64) -> f64 {
    let u = y.atan2(x) / std::f64::consts::TAU;
    let u = if u < 0.0 { u + 1.0 } else { u };
    if u >= 1.0 { 0.0 } else { u }
}

/// The kinds' tests' helpers. Their literal regression rays run on both
/// backends: the CPU functions, and their WGSL twins through
/// `GpuRenderer::probe`. The cases are those the hard-case suite found
/// delicate: a ray on a disk's rims, through a shared triangle edge and a
/// vertex, in a triangle's plane, tangent to a sphere, from far away at a
/// small ball, from inside, and a root just on a clip plane.
#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::gpu::{GpuOptions, GpuRenderer, ProbeRay};
    use crate::scene::Scene;

    /// A ray from `o` along `d` (normalised), for the kinds' tests.
    pub(crate) fn ray(o: [f64; 3], d: [f64; 3]) -> Ray {
        Ray {
            origin: DVec3::from_array(o),
            dir: DVec3::from_array(d).normalize(),
        }
    }

    /// A scene of `objects` (TOML `[[objects]]` tables of material `m`).
    pub(crate) fn scene(objects: &str) -> Scene {
        let toml = format!(
            "[camera]\nlook_at = [0, 0, 0]\nradius = 5\nazimuth = -90\nelevation = 20\nfov = 40\n\
             [materials.m]\nkd = 1\n{objects}"
        );
        Scene::from_toml_str(&toml, ".").unwrap()
    }

    /// The far end of every test segment (finite: the GPU's f32 may be
    /// compiled without infinities).
    pub(crate) const FAR: f64 = 1e30;

    /// The scene's GPU twin, or `None` (with a printed skip) without an
    /// adapter; CI must have one.
    pub(crate) fn gpu(scene: &Scene) -> Option<GpuRenderer> {
        if crate::gpu::adapters().is_empty() {
            assert!(
                !crate::gpu::ci_requires_gpu(std::env::var("CI").ok().as_deref()),
                "CI requires a GPU adapter"
            );
            use std::io::Write;
            let _ = writeln!(std::io::stderr(), "SKIPPED (GPU part): no GPU adapter");
            return None;
        }
        Some(GpuRenderer::for_probes(scene, &GpuOptions::default()).unwrap())
    }

    /// The WGSL expression `expr` (of `o`, `d`, `t_max`) over `rays`, each
    /// to [`FAR`].
    pub(crate) fn probe(g: &GpuRenderer, expr: &str, rays: &[Ray]) -> Vec<[f32; 4]> {
        let rays: Vec<ProbeRay> = rays
            .iter()
            .map(|r| ProbeRay {
                origin: r.origin,
                dir: r.dir,
                t_max: FAR,
            })
            .collect();
        g.probe(expr, &rays).unwrap()
    }

    #[test]
    fn the_table_is_in_kind_order_and_names_each_type_once() {
        for (i, r) in KINDS.iter().enumerate() {
            assert_eq!(r.kind as usize, i, "{} out of order", r.name);
            assert_eq!(r.kind.name(), r.name);
        }
        let mut names: Vec<&str> = object_types().collect();
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n, "a type is listed twice");
        assert!(expected_types().ends_with(" or quad"));
        assert!(expected_types().contains("box, cylinder"));
    }

    #[test]
    fn a_span_clipped_by_slabs_enters_at_the_last_entry_and_leaves_at_the_first_exit() {
        // The unit square from (-2, 0.5) along +x: enters x = -1, leaves x = 1.
        let s = Span::ALL.clip(-2.0, 1.0, -1.0, 1.0, [0, 1]).unwrap();
        let s = s.clip(0.5, 0.0, -1.0, 1.0, [2, 3]).unwrap();
        assert_eq!(s.t, [1.0, 3.0]);
        assert_eq!(s.face, [0, 1]);
        // Parallel outside the second slab: nothing.
        assert!(Span::ALL.clip(1.5, 0.0, -1.0, 1.0, [2, 3]).is_none());
        // Going down, the upper face is the entry.
        let s = Span::ALL.clip(2.0, -1.0, -1.0, 1.0, [0, 1]).unwrap();
        assert_eq!((s.t, s.face), ([1.0, 3.0], [1, 0]));
    }
}
