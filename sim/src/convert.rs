//! Conversions between rapier's math types (glam, via `glamx`) and nalgebra.
//!
//! The vehicle code names rapier's math types only here (`bench`, the rapier-only benchmark scene, has its own);
//! everything public in quadest-sim uses nalgebra.

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use rapier3d::math::{Rotation, Vector};

/// nalgebra vector → rapier vector (same components, same frame).
#[inline]
pub(crate) fn to_rapier_vec(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// rapier vector → nalgebra vector (same components, same frame).
#[inline]
pub(crate) fn from_rapier_vec(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra unit quaternion → rapier rotation (same rotation).
#[inline]
pub(crate) fn to_rapier_rot(q: &UnitQuaternion<f64>) -> Rotation {
    let c = q.quaternion().coords; // (i, j, k, w)
    Rotation::from_xyzw(c.x, c.y, c.z, c.w)
}

/// rapier rotation → nalgebra unit quaternion (renormalised, so rapier's round-off never leaks a non-unit
/// quaternion into the public types).
#[inline]
pub(crate) fn from_rapier_rot(r: Rotation) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(r.w, r.x, r.y, r.z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn round_trips_preserve_vectors_and_rotations() {
        let v = Vector3::new(1.5, -2.25, 3.125);
        assert_eq!(from_rapier_vec(to_rapier_vec(&v)), v);
        let q = UnitQuaternion::from_euler_angles(0.3, -0.7, 2.1);
        let back = from_rapier_rot(to_rapier_rot(&q));
        assert_relative_eq!(back.angle_to(&q), 0.0, epsilon = 1e-12);
        // Both libraries rotate a vector the same way.
        let rotated_rapier = from_rapier_vec(to_rapier_rot(&q) * to_rapier_vec(&v));
        assert_relative_eq!(rotated_rapier, q * v, epsilon = 1e-12);
    }
}
