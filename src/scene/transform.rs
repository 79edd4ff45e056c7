//! An object's placement (docs/model.md §3.9): scale, then rotate about x,
//! then y, then z (degrees), then translate.

use glam::{DMat3, DVec3};

/// `p -> translate + R (scale * p)` with `R = Rz Ry Rx`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub scale: DVec3,
    pub rotation: DMat3,
    pub translate: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            scale: DVec3::ONE,
            rotation: DMat3::IDENTITY,
            translate: DVec3::ZERO,
        }
    }
}

/// `(sin, cos)` of an angle in degrees, exact at multiples of 90 degrees
/// (so that `rotate = [90, 0, 0]` swaps axes without a 6e-17 residue).
fn sin_cos_degrees(deg: f64) -> (f64, f64) {
    let r = deg.rem_euclid(360.0);
    match r {
        0.0 => (0.0, 1.0),
        90.0 => (1.0, 0.0),
        180.0 => (0.0, -1.0),
        270.0 => (-1.0, 0.0),
        _ => r.to_radians().sin_cos(),
    }
}

impl Transform {
    /// The rotation about x, then y, then z by `degrees`.
    pub fn rotation_degrees(degrees: DVec3) -> DMat3 {
        let (sx, cx) = sin_cos_degrees(degrees.x);
        let (sy, cy) = sin_cos_degrees(degrees.y);
        let (sz, cz) = sin_cos_degrees(degrees.z);
        let rx = DMat3::from_cols(DVec3::X, DVec3::new(0.0, cx, sx), DVec3::new(0.0, -sx, cx));
        let ry = DMat3::from_cols(DVec3::new(cy, 0.0, -sy), DVec3::Y, DVec3::new(sy, 0.0, cy));
        let rz = DMat3::from_cols(DVec3::new(cz, sz, 0.0), DVec3::new(-sz, cz, 0.0), DVec3::Z);
        rz * ry * rx
    }

    pub fn is_identity(&self) -> bool {
        *self == Self::default()
    }

    /// A point of the object's own frame in world coordinates.
    pub fn point(&self, p: DVec3) -> DVec3 {
        if self.is_identity() {
            return p;
        }
        self.translate + self.rotation.mul_vec3(self.scale * p)
    }

    /// A normal of the object's own frame in world coordinates (the inverse
    /// transpose), unit length.
    pub fn normal(&self, n: DVec3) -> DVec3 {
        if self.is_identity() {
            return n;
        }
        self.rotation.mul_vec3(n / self.scale).normalize_or_zero()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_follow_x_then_y_then_z_and_are_exact_at_right_angles() {
        let r = Transform::rotation_degrees(DVec3::new(90.0, 0.0, 0.0));
        assert_eq!(r.mul_vec3(DVec3::Y), DVec3::Z);
        let r = Transform::rotation_degrees(DVec3::new(0.0, 90.0, 0.0));
        assert_eq!(r.mul_vec3(DVec3::Z), DVec3::X);
        let r = Transform::rotation_degrees(DVec3::new(0.0, 0.0, 90.0));
        assert_eq!(r.mul_vec3(DVec3::X), DVec3::Y);
        // x first: x maps y to z, then z maps z to z; z first would give -x.
        let r = Transform::rotation_degrees(DVec3::new(90.0, 0.0, 90.0));
        assert_eq!(r.mul_vec3(DVec3::Y), DVec3::Z);
        assert_eq!(r.mul_vec3(DVec3::X), DVec3::Y);
    }

    #[test]
    fn a_transform_scales_rotates_then_translates() {
        let t = Transform {
            scale: DVec3::new(2.0, 1.0, 1.0),
            rotation: Transform::rotation_degrees(DVec3::new(0.0, 0.0, 90.0)),
            translate: DVec3::new(0.0, 0.0, 5.0),
        };
        assert_eq!(t.point(DVec3::X), DVec3::new(0.0, 2.0, 5.0));
        // A normal scales by the inverse: the plane x = y stretched in x.
        let n = t.normal(DVec3::new(1.0, -1.0, 0.0));
        let want = DVec3::new(1.0, 0.5, 0.0).normalize();
        assert!((n - want).length() < 1e-15, "{n}");
    }
}
