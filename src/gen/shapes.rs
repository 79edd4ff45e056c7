//! The profiles of the glassware, sized like the glass of scenes/glass.toml:
//! standing on the table plane z = 0, centred on the z axis, about 2.5 units
//! tall and 1 in radius.

use std::f64::consts::{FRAC_PI_2, PI};

use glam::DVec2;

use super::profile::{Piece, Profile, offset, rim, rounded};

/// The gap between the liquid and the wineglass's cavity, along the cavity
/// wall's normal, so the two surfaces never coincide.
pub const LIQUID_GAP: f64 = 0.002;

/// Height of the liquid as a share of the cavity's depth (cavity bottom to
/// rim).
const LIQUID_LEVEL: f64 = 0.6;

// The wineglass: a foot, a stem, and a bowl whose outer face is a half
// ellipse and whose cavity is that ellipse moved in by the wall thickness.
const FOOT_RADIUS: f64 = 0.9;
const FOOT_EDGE: f64 = 0.06;
/// The foot's top rises towards the stem, to this height.
const FOOT_RISE: f64 = 0.14;
const STEM_RADIUS: f64 = 0.08;
const STEM_FOOT_FILLET: f64 = 0.12;
const STEM_BOWL_FILLET: f64 = 0.15;
const BOWL_A: f64 = 0.85;
const BOWL_B: f64 = 0.9;
const BOWL_CENTRE: f64 = 2.1;
const BOWL_WALL: f64 = 0.04;
const BOWL_TOP: f64 = 2.6;

/// A point of the bowl's outer ellipse and its outward unit normal.
fn bowl(theta: f64) -> (DVec2, DVec2) {
    let (s, c) = theta.sin_cos();
    let point = DVec2::new(BOWL_A * c, BOWL_CENTRE + BOWL_B * s);
    (point, DVec2::new(BOWL_B * c, BOWL_A * s).normalize())
}

/// The ellipse moved `inset` inward along its normal: the cavity wall for
/// the wall thickness, the liquid for a little more. It stays smooth and
/// climbs monotonically because `inset` is under the ellipse's smallest
/// radius of curvature (`BOWL_A^2 / BOWL_B` = 0.80).
fn inset_bowl(theta: f64, inset: f64) -> DVec2 {
    let (p, n) = bowl(theta);
    p - n * inset
}

/// `a` at 0, `b` at 1, each exactly, so a curve's ends are its angles'.
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a * (1.0 - t) + b * t
}

/// Smallest `x` in [lo, hi] with `f(x) >= 0`, for `f` rising through 0.
fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// Where the rim's half circle sits on the ellipse: its top at
/// [`BOWL_TOP`].
fn rim_angle() -> f64 {
    bisect(0.0, FRAC_PI_2, |t| {
        let (p, n) = bowl(t);
        p.y - n.y * BOWL_WALL / 2.0 + BOWL_WALL / 2.0 - BOWL_TOP
    })
}

pub(crate) fn wineglass() -> Profile {
    // The stem-to-bowl fillet: a circle right of the stem, touching the
    // ellipse from outside.
    let theta_f = bisect(-FRAC_PI_2, 0.0, |t| {
        let (p, n) = bowl(t);
        p.x + STEM_BOWL_FILLET * n.x - (STEM_RADIUS + STEM_BOWL_FILLET)
    });
    let (touch, normal) = bowl(theta_f);
    let centre = touch + normal * STEM_BOWL_FILLET;
    let stem_top = DVec2::new(STEM_RADIUS, centre.y);
    let mut pieces = rounded(
        &[
            DVec2::ZERO,
            DVec2::new(FOOT_RADIUS, 0.0),
            DVec2::new(FOOT_RADIUS, FOOT_EDGE),
            DVec2::new(STEM_RADIUS, FOOT_RISE),
            stem_top,
        ],
        &[0.0, 0.025, 0.025, STEM_FOOT_FILLET, 0.0],
    );
    pieces.push(Piece::arc(
        centre,
        STEM_BOWL_FILLET,
        PI,
        (-normal).to_angle(),
    ));
    let theta_r = rim_angle();
    pieces.push(Piece::curve(move |t| bowl(lerp(theta_f, theta_r, t)).0));
    let (top, n) = bowl(theta_r);
    pieces.push(rim(top, n.perp(), BOWL_WALL));
    pieces.push(Piece::curve(move |t| {
        inset_bowl(lerp(theta_r, -FRAC_PI_2, t), BOWL_WALL)
    }));
    Profile::new(pieces)
}

/// The wineglass cavity's radius at height `z` (the true surface, not a
/// mesh of it), or None below its bottom or above its rim.
pub fn wineglass_cavity_radius(z: f64) -> Option<f64> {
    let theta_r = rim_angle();
    let (bottom, top) = (
        inset_bowl(-FRAC_PI_2, BOWL_WALL).y,
        inset_bowl(theta_r, BOWL_WALL).y,
    );
    if !(bottom..=top).contains(&z) {
        return None;
    }
    let t = bisect(-FRAC_PI_2, theta_r, |t| inset_bowl(t, BOWL_WALL).y - z);
    Some(inset_bowl(t, BOWL_WALL).x.max(0.0))
}

/// The liquid's flat top: [`LIQUID_LEVEL`] of the way from the cavity's
/// bottom to the rim.
pub fn liquid_level() -> f64 {
    let bottom = inset_bowl(-FRAC_PI_2, BOWL_WALL).y;
    bottom + LIQUID_LEVEL * (BOWL_TOP - bottom)
}

/// The liquid in the wineglass: the cavity moved in by [`LIQUID_GAP`], up
/// to the level, closed by a flat disk.
pub(crate) fn liquid() -> Profile {
    let inset = BOWL_WALL + LIQUID_GAP;
    let level = liquid_level();
    let theta_l = bisect(-FRAC_PI_2, rim_angle(), |t| inset_bowl(t, inset).y - level);
    let edge = DVec2::new(inset_bowl(theta_l, inset).x, level);
    Profile::new(vec![
        Piece::curve(move |t| {
            let p = inset_bowl(lerp(-FRAC_PI_2, theta_l, t), inset);
            // Its last point on the level exactly, so the disk meets it.
            if t == 1.0 { edge } else { p }
        }),
        Piece::line(edge, DVec2::new(0.0, level)),
    ])
}

/// A corner of a vessel's outer face: where it is, and the radii that round
/// it outside and at the matching corner inside.
struct Corner {
    at: DVec2,
    outer: f64,
    inner: f64,
}

const fn corner(r: f64, z: f64, outer: f64, inner: f64) -> Corner {
    Corner {
        at: DVec2::new(r, z),
        outer,
        inner,
    }
}

/// A vessel: the outer face from the bottom's centre up to the rim along
/// `outer` (starting on the axis, first along the bottom), a half-round rim,
/// and the inner face `wall` inside (`bottom` above the base).
fn vessel(outer: &[Corner], bottom: f64, wall: f64) -> Profile {
    let points: Vec<DVec2> = outer.iter().map(|c| c.at).collect();
    assert!(
        points[0] == DVec2::ZERO && points[1].y == 0.0,
        "a vessel starts along its base from the axis"
    );
    let mut dists = vec![wall; points.len() - 1];
    dists[0] = bottom;
    let mut inner = offset(&points, &dists);
    let mut inner_radii: Vec<f64> = outer.iter().map(|c| c.inner).collect();
    inner.reverse();
    inner_radii.reverse();
    let n = points.len();
    let mut pieces = rounded(&points, &outer.iter().map(|c| c.outer).collect::<Vec<_>>());
    pieces.push(rim(points[n - 1], points[n - 1] - points[n - 2], wall));
    pieces.extend(rounded(&inner, &inner_radii));
    Profile::new(pieces)
}

/// A tumbler: a cup widening slightly upward, with a thick bottom.
pub(crate) fn tumbler() -> Profile {
    vessel(
        &[
            corner(0.0, 0.0, 0.0, 0.0),
            corner(0.78, 0.0, 0.08, 0.1),
            corner(0.86, 1.97, 0.0, 0.0),
        ],
        0.25,
        0.06,
    )
}

/// A bottle: body, shoulder, neck and a lip that flares a little.
pub(crate) fn bottle() -> Profile {
    vessel(
        &[
            corner(0.0, 0.0, 0.0, 0.0),
            corner(0.7, 0.0, 0.1, 0.06),
            corner(0.7, 1.45, 0.45, 0.4),
            corner(0.17, 2.05, 0.3, 0.35),
            corner(0.17, 2.42, 0.06, 0.11),
            corner(0.2, 2.5, 0.08, 0.03),
            corner(0.2, 2.6, 0.0, 0.0),
        ],
        0.12,
        0.05,
    )
}
