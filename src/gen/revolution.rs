//! Surfaces of revolution: a profile turned about the z axis into a closed
//! triangle mesh, with one pole vertex and a fan where the profile meets
//! the axis, so the mesh is a 2-manifold there too.

use std::f64::consts::TAU;

use glam::{DVec2, DVec3};

use super::profile::Profile;

/// The fewest angular segments (45 degrees each).
pub(crate) const MIN_SEGMENTS: usize = 8;

/// Triangles of a profile cut into `intervals` turned in `segments`: a fan
/// at each pole and two per quad in between.
fn count(segments: usize, intervals: usize) -> usize {
    2 * segments * (intervals - 1)
}

pub(crate) fn min_triangles(profile: &Profile) -> usize {
    count(MIN_SEGMENTS, profile.min_intervals())
}

/// Angular segments and profile intervals whose triangle count is nearest
/// `triangles`, with quads near square (within 25 % of the ideal aspect).
pub(crate) fn plan(profile: &Profile, triangles: usize) -> (usize, usize) {
    let aspect = profile.aspect();
    let min_intervals = profile.min_intervals();
    let ideal = (triangles as f64 / 2.0 * aspect).sqrt();
    let lo = ((ideal / 1.25) as usize).max(MIN_SEGMENTS);
    let hi = ((ideal * 1.25).ceil() as usize).max(lo);
    let mut best = (usize::MAX, 0, 0);
    for segments in lo..=hi {
        let intervals = (triangles as f64 / (2 * segments) as f64).round() as usize + 1;
        let intervals = intervals.max(min_intervals);
        let miss = count(segments, intervals).abs_diff(triangles);
        if miss < best.0 {
            best = (miss, segments, intervals);
        }
    }
    (best.1, best.2)
}

/// The profile's points turned in `segments` steps: pole, rings, pole.
/// Triangles wind counter-clockwise seen from the side the profile's left
/// faces, which [`Profile`]'s order makes the outside.
pub(crate) fn revolve(profile: &[DVec2], segments: usize) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let rings = profile.len() - 2;
    let n = segments;
    let angles: Vec<(f64, f64)> = (0..n)
        .map(|j| (TAU * j as f64 / n as f64).sin_cos())
        .collect();
    let mut positions = Vec::with_capacity(rings * n + 2);
    positions.push(DVec3::new(0.0, 0.0, profile[0].y));
    for p in &profile[1..=rings] {
        positions.extend(
            angles
                .iter()
                .map(|&(s, c)| DVec3::new(p.x * c, p.x * s, p.y)),
        );
    }
    positions.push(DVec3::new(0.0, 0.0, profile[rings + 1].y));
    let index = |u: usize| u32::try_from(u).expect("at most 20 million triangles");
    let ring = |i: usize, j: usize| index(1 + (i - 1) * n + j % n);
    let (bottom, top) = (0, index(rings * n + 1));
    let mut triangles = Vec::with_capacity(count(n, rings + 1));
    for j in 0..n {
        triangles.push([bottom, ring(1, j + 1), ring(1, j)]);
    }
    for i in 1..rings {
        for j in 0..n {
            let (a, b) = (ring(i, j), ring(i, j + 1));
            let (c, d) = (ring(i + 1, j + 1), ring(i + 1, j));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    for j in 0..n {
        triangles.push([ring(rings, j), ring(rings, j + 1), top]);
    }
    (positions, triangles)
}
