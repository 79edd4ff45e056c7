//! Every shader variant composes to WGSL that naga accepts, and a scene asks
//! for exactly the features it uses. Needs no GPU.

use vitrum::gpu::{Variant, shader};
use vitrum::scene::ShadowMode;

const SHADOWS: [Option<ShadowMode>; 5] = [
    None,
    Some(ShadowMode::None),
    Some(ShadowMode::Solid),
    Some(ShadowMode::Realistic),
    Some(ShadowMode::Caustics),
];

/// Stack sizes: the smallest, the default scene's (`max_depth` 8 + 1) and
/// the largest (`MAX_DEPTH` 16 + 1).
const STACK_SIZES: [u32; 3] = [1, 9, 17];

/// The variant whose nine feature flags are the bits of `bits`.
fn variant(bits: u32, shadows: Option<ShadowMode>, stack_size: u32) -> Variant {
    let bit = |k: u32| bits & (1 << k) != 0;
    Variant {
        // Triangles, ellipsoids, hyperboloids, disks; the solids (off here,
        // see `every_solid_variant_validates`); meshes.
        kinds: [bit(0), bit(1), bit(2), bit(3), false, false, bit(6)],
        checker: bit(4),
        image_textures: bit(5),
        smooth: bit(7),
        mesh_uvs: bit(7),
        // Instances of shared meshes come with meshes and their BVH.
        instances: bit(6) && bit(8),
        bvh: bit(8),
        ray_query: false,
        absorption: false,
        dispersion: false,
        environment: false,
        // With the gather (and the photon map bindings it reads) exactly
        // when the shadows are caustics, as `Variant::for_scene` sets it.
        caustics: shadows == Some(ShadowMode::Caustics),
        shadows,
        stack_size,
    }
}

fn glass() -> vitrum::Scene {
    vitrum::scene::builtin("glass").unwrap().load().unwrap()
}

#[test]
fn every_variant_validates() {
    let mut failures = Vec::new();
    let mut count = 0;
    for bits in 0..(1 << 9) {
        for shadows in SHADOWS {
            // Every stack size for the first six flags; the mesh and BVH
            // flags (bits 6-8) with the default scene's, to bound the time.
            let sizes: &[u32] = if bits < 1 << 6 { &STACK_SIZES } else { &[9] };
            for &stack_size in sizes {
                let v = variant(bits, shadows, stack_size);
                count += 1;
                if let Err(e) = shader::validate(&v.source()) {
                    failures.push(format!("{v:?}:\n{e}"));
                }
            }
        }
    }
    assert_eq!(count, 64 * SHADOWS.len() * 3 + (512 - 64) * SHADOWS.len());
    assert!(
        failures.is_empty(),
        "{} of {count} shader variants fail naga validation; the first:\n{}",
        failures.len(),
        failures[0]
    );
}

/// The solids (box, cylinder) in each combination, over every other
/// feature off, on, and the quadric/disk/mesh/BVH mixes, each shadow mode.
#[test]
fn every_solid_variant_validates() {
    let mut failures = Vec::new();
    let mut count = 0;
    for base in [0, (1 << 9) - 1, 0b1_0000_1110, 0b1_0100_0001, 0b0_0000_1000] {
        for solids in 0..4 {
            for shadows in SHADOWS {
                let mut v = variant(base, shadows, 9);
                v.kinds[4] = solids & 1 != 0;
                v.kinds[5] = solids & 2 != 0;
                count += 1;
                if let Err(e) = shader::validate(&v.source()) {
                    failures.push(format!("{v:?}:\n{e}"));
                }
            }
        }
    }
    assert_eq!(count, 5 * SHADOWS.len() * 4);
    assert!(
        failures.is_empty(),
        "{} of {count} fail; the first:\n{}",
        failures.len(),
        failures[0]
    );
}

/// Coloured absorption, dispersion and the environment (docs/model.md
/// §5.10–§5.12), in every combination, over a few bases: none, all, the
/// mesh and BVH ones, each shadow mode.
#[test]
fn every_media_variant_validates() {
    let mut failures = Vec::new();
    let mut count = 0;
    for base in [0, (1 << 9) - 1, 0b1_1100_0000, 0b0_0000_1111] {
        for media in 0..8 {
            for shadows in SHADOWS {
                let mut v = variant(base, shadows, 9);
                v.absorption = media & 1 != 0;
                v.dispersion = media & 2 != 0;
                v.environment = media & 4 != 0;
                v.stack_size = if v.dispersion { 12 } else { 9 };
                count += 1;
                if let Err(e) = shader::validate(&v.source()) {
                    failures.push(format!("{v:?}:\n{e}"));
                }
            }
        }
    }
    assert_eq!(count, 4 * 8 * SHADOWS.len());
    assert!(
        failures.is_empty(),
        "{} of {count} media variants fail naga validation; the first:\n{}",
        failures.len(),
        failures[0]
    );
}

/// The ray-query variant (meshes through the driver's acceleration
/// structure, the other kinds in the loops) with each kind mix, each shadow
/// mode, smooth or not: the only one that enables the WGSL extension.
#[test]
fn every_ray_query_variant_validates() {
    let mut failures = Vec::new();
    let mut count = 0;
    for bits in 0..(1 << 8) {
        for shadows in SHADOWS {
            let mut v = variant(bits | 1 << 6, shadows, 9);
            v.ray_query = true;
            v.kinds[4] = bits & 1 != 0;
            v.kinds[5] = bits & 2 != 0;
            count += 1;
            let source = v.source();
            assert!(source.starts_with("enable wgpu_ray_query;"));
            if let Err(e) = shader::validate(&source) {
                failures.push(format!("{v:?}:\n{e}"));
            }
        }
    }
    assert_eq!(count, 256 * SHADOWS.len());
    assert!(
        failures.is_empty(),
        "{} of {count} ray-query variants fail naga validation; the first:\n{}",
        failures.len(),
        failures[0]
    );
    // Every other variant neither enables it nor declares the structure.
    let plain = variant(1 << 6 | 1 << 8, Some(ShadowMode::Solid), 9).source();
    assert!(!plain.contains("wgpu_ray_query") && !plain.contains("acceleration_structure"));
}

#[test]
fn generic_variant_validates() {
    if let Err(e) = shader::validate(&Variant::generic().source()) {
        panic!("the generic variant fails naga validation:\n{e}");
    }
}

#[test]
fn glass_scene_asks_for_exactly_its_features() {
    let v = Variant::for_scene(&glass());
    let features = (v.kinds, v.checker, v.image_textures);
    assert_eq!(
        features,
        ([true, true, true, true, false, false, false], true, false),
        "(kinds, checker, image_textures) of {v:?}"
    );
    assert_eq!(v.shadows, Some(ShadowMode::Realistic), "shadows of {v:?}");
    assert_eq!(v.stack_size, 9, "stack size (max_depth 8 + 1) of {v:?}");
}
