//! Profiles: the curves in the (r, z) half-plane that a surface of
//! revolution turns about the z axis, built from lines, arcs and parametric
//! curves, and sampled densest where they bend.

use std::f64::consts::{FRAC_PI_4, PI};

use glam::DVec2;

/// Sub-samples per piece for its length and bending; every output point is
/// then evaluated on the exact curve, so this only steers the spacing.
const FINE: usize = 512;

/// At most this much bending between two profile samples (so a minimum
/// mesh still shows each rounded edge as a curve).
const MAX_TURN: f64 = FRAC_PI_4;

/// One smooth piece of a profile: a point `(r, z)` for each `t` in [0, 1].
pub(crate) struct Piece(Box<dyn Fn(f64) -> DVec2 + Send + Sync>);

impl Piece {
    pub fn line(a: DVec2, b: DVec2) -> Piece {
        Piece(Box::new(move |t| a.lerp(b, t)))
    }

    /// The arc of the circle (`centre`, `radius`) from angle `a0` to `a1`
    /// (counter-clockwise where `a1 > a0`).
    pub fn arc(centre: DVec2, radius: f64, a0: f64, a1: f64) -> Piece {
        Piece(Box::new(move |t| {
            centre + radius * DVec2::from_angle(a0 + (a1 - a0) * t)
        }))
    }

    /// Any curve, such as an ellipse or its offset.
    pub fn curve(f: impl Fn(f64) -> DVec2 + Send + Sync + 'static) -> Piece {
        Piece(Box::new(f))
    }

    pub fn at(&self, t: f64) -> DVec2 {
        (self.0)(t)
    }

    /// The unit tangent at `t`, by central differences (one-sided at the
    /// ends); only used to measure bending.
    fn tangent(&self, t: f64) -> DVec2 {
        const H: f64 = 1e-6;
        let (t0, t1) = ((t - H).max(0.0), (t + H).min(1.0));
        (self.at(t1) - self.at(t0)).normalize_or_zero()
    }
}

/// A polyline through `points` with each interior corner `i` rounded by a
/// tangent arc of radius `radii[i]` (0 leaves it sharp; the radii of the two
/// ends are not used).
///
/// Panics when two roundings overlap on a segment: the shapes are fixed, so
/// that is a mistake in their numbers, found by the tests.
pub(crate) fn rounded(points: &[DVec2], radii: &[f64]) -> Vec<Piece> {
    assert_eq!(points.len(), radii.len(), "one radius per point");
    let mut pieces = Vec::new();
    let mut from = points[0];
    for i in 1..points.len() - 1 {
        let (p, radius) = (points[i], radii[i]);
        let u = (p - points[i - 1]).normalize();
        let v = (points[i + 1] - p).normalize();
        let turn = u.perp_dot(v).atan2(u.dot(v));
        let d = radius * (turn.abs() / 2.0).tan();
        let (t1, t2) = (p - u * d, p + v * d);
        assert!(
            (t1 - from).dot(u) >= 0.0,
            "the rounding at {p} overlaps the one before it"
        );
        push_line(&mut pieces, from, t1);
        if d > 0.0 {
            // The centre is on the inside of the turn, `radius` from both lines.
            let centre = t1 + u.perp() * radius * turn.signum();
            let a0 = (t1 - centre).to_angle();
            pieces.push(Piece::arc(centre, radius, a0, a0 + turn));
        }
        from = t2;
    }
    let end = points[points.len() - 1];
    assert!(
        (end - from).dot(end - points[points.len() - 2]) >= 0.0,
        "the last rounding overshoots {end}"
    );
    push_line(&mut pieces, from, end);
    pieces
}

/// A line, unless it is too short to carry a sample of its own.
fn push_line(pieces: &mut Vec<Piece>, a: DVec2, b: DVec2) {
    if a.distance(b) > 1e-9 {
        pieces.push(Piece::line(a, b));
    }
}

/// `points` with segment `i` moved `dists[i]` to its left (for a wall
/// climbing in +z, towards the axis), the corners where the moved segments
/// meet.
pub(crate) fn offset(points: &[DVec2], dists: &[f64]) -> Vec<DVec2> {
    let n = points.len() - 1;
    assert_eq!(dists.len(), n, "one distance per segment");
    let dir = |i: usize| (points[i + 1] - points[i]).normalize();
    let mut out = vec![points[0] + dir(0).perp() * dists[0]];
    for i in 1..n {
        let (u, v) = (dir(i - 1), dir(i));
        let p = points[i - 1] + u.perp() * dists[i - 1];
        let q = points[i] + v.perp() * dists[i];
        let s = (q - p).perp_dot(v) / u.perp_dot(v);
        out.push(p + u * s);
    }
    out.push(points[n] + dir(n - 1).perp() * dists[n - 1]);
    out
}

/// The half circle over the top of a wall of thickness `wall` whose outer
/// face ends at `top` climbing in direction `up`: it comes down on the inner
/// face, `wall` to the left, with the tangent of both faces.
pub(crate) fn rim(top: DVec2, up: DVec2, wall: f64) -> Piece {
    let left = up.normalize().perp();
    let a0 = (-left).to_angle();
    Piece::arc(top + left * wall / 2.0, wall / 2.0, a0, a0 + PI)
}

/// A piece measured: its fine samples' parameters, and the length and the
/// bending (radians) from its start to each.
struct Measured {
    ts: Vec<f64>,
    length: Vec<f64>,
    turn: Vec<f64>,
}

/// A closed profile: pieces joined end to start, from a point on the axis
/// (r = 0) to another, in the order that makes the revolved surface face
/// outward (up the outside, down the inside: the solid on the left).
pub(crate) struct Profile {
    pieces: Vec<Piece>,
    measured: Vec<Measured>,
    /// Length per radian of bending, so bending draws a third of the samples.
    bend_weight: f64,
}

impl Profile {
    pub fn new(pieces: Vec<Piece>) -> Profile {
        for w in pieces.windows(2) {
            let (end, start) = (w[0].at(1.0), w[1].at(0.0));
            assert!(end.distance(start) < 1e-9, "a gap from {end} to {start}");
        }
        let measured: Vec<Measured> = pieces.iter().map(measure).collect();
        let length: f64 = measured.iter().map(|m| m.length[FINE]).sum();
        let turn: f64 = measured.iter().map(|m| m.turn[FINE]).sum();
        let bend_weight = if turn > 0.0 { 0.5 * length / turn } else { 0.0 };
        Profile {
            pieces,
            measured,
            bend_weight,
        }
    }

    /// The fewest intervals the profile may be cut into: one per piece, and
    /// enough that no interval bends more than [`MAX_TURN`].
    pub fn min_intervals(&self) -> usize {
        self.measured.iter().map(min_intervals).sum()
    }

    /// Circumference at the profile's mean radius over its weighted length:
    /// the number of angular segments per profile interval that makes the
    /// quads roughly square.
    pub fn aspect(&self) -> f64 {
        let mut moment = 0.0;
        let mut length = 0.0;
        for (piece, m) in self.pieces.iter().zip(&self.measured) {
            for i in 0..FINE {
                let dl = m.length[i + 1] - m.length[i];
                moment += dl * piece.at((m.ts[i] + m.ts[i + 1]) / 2.0).x;
                length += dl;
            }
        }
        let weighted: f64 = self.measured.iter().map(|m| self.weight(m, FINE)).sum();
        2.0 * PI * (moment / length) / weighted
    }

    fn weight(&self, m: &Measured, i: usize) -> f64 {
        m.length[i] + self.bend_weight * m.turn[i]
    }

    /// `intervals + 1` points along the profile (at least
    /// [`Profile::min_intervals`]), spaced evenly in length plus bending,
    /// with every piece's ends among them; the first and last exactly on the
    /// axis.
    pub fn sample(&self, intervals: usize) -> Vec<DVec2> {
        let counts = self.allocate(intervals);
        let mut out = Vec::with_capacity(intervals + 1);
        for ((piece, m), &count) in self.pieces.iter().zip(&self.measured).zip(&counts) {
            let total = self.weight(m, FINE);
            let mut i = 0;
            for k in 0..count {
                let target = total * k as f64 / count as f64;
                while self.weight(m, i + 1) < target {
                    i += 1;
                }
                let (w0, w1) = (self.weight(m, i), self.weight(m, i + 1));
                let f = if w1 > w0 {
                    (target - w0) / (w1 - w0)
                } else {
                    0.0
                };
                out.push(piece.at(m.ts[i] + f * (m.ts[i + 1] - m.ts[i])));
            }
        }
        let last = self.pieces.last().expect("a profile has pieces").at(1.0);
        out.push(last);
        for end in [0, out.len() - 1] {
            assert!(out[end].x.abs() < 1e-9, "profile ends off the axis");
            out[end].x = 0.0;
        }
        out
    }

    /// Intervals per piece: proportional to its weighted length, never
    /// under its minimum, summing to `intervals`.
    fn allocate(&self, intervals: usize) -> Vec<usize> {
        let weights: Vec<f64> = self.measured.iter().map(|m| self.weight(m, FINE)).collect();
        let mins: Vec<usize> = self.measured.iter().map(min_intervals).collect();
        let intervals = intervals.max(mins.iter().sum());
        // Pieces whose share would fall under their minimum get the minimum;
        // the rest share what is left, until no share falls short.
        let mut fixed = vec![false; weights.len()];
        let shares = loop {
            let left = intervals
                - (0..mins.len())
                    .filter(|&k| fixed[k])
                    .map(|k| mins[k])
                    .sum::<usize>();
            let free: f64 = (0..weights.len())
                .filter(|&k| !fixed[k])
                .map(|k| weights[k])
                .sum();
            let shares: Vec<f64> = (0..weights.len())
                .map(|k| {
                    if fixed[k] {
                        mins[k] as f64
                    } else {
                        left as f64 * weights[k] / free
                    }
                })
                .collect();
            let short: Vec<usize> = (0..weights.len())
                .filter(|&k| !fixed[k] && shares[k] < mins[k] as f64)
                .collect();
            if short.is_empty() {
                break shares;
            }
            for k in short {
                fixed[k] = true;
            }
        };
        // Largest remainders: floors first, then one more for the pieces
        // that lost the most to rounding.
        let mut counts: Vec<usize> = shares.iter().map(|s| s.floor() as usize).collect();
        let mut order: Vec<usize> = (0..counts.len()).collect();
        order.sort_by(|&a, &b| {
            (shares[b] - shares[b].floor()).total_cmp(&(shares[a] - shares[a].floor()))
        });
        let missing = intervals - counts.iter().sum::<usize>();
        for &k in order.iter().take(missing) {
            counts[k] += 1;
        }
        counts
    }
}

fn measure(piece: &Piece) -> Measured {
    let ts: Vec<f64> = (0..=FINE).map(|i| i as f64 / FINE as f64).collect();
    let points: Vec<DVec2> = ts.iter().map(|&t| piece.at(t)).collect();
    let tangents: Vec<DVec2> = ts.iter().map(|&t| piece.tangent(t)).collect();
    let mut length = vec![0.0; FINE + 1];
    let mut turn = vec![0.0; FINE + 1];
    for i in 0..FINE {
        let (a, b) = (tangents[i], tangents[i + 1]);
        length[i + 1] = length[i] + points[i].distance(points[i + 1]);
        turn[i + 1] = turn[i] + a.perp_dot(b).atan2(a.dot(b)).abs();
    }
    Measured { ts, length, turn }
}

fn min_intervals(m: &Measured) -> usize {
    ((m.turn[FINE] / MAX_TURN).ceil() as usize).max(1)
}
