//! Conversions between nalgebra (carsim's types) and glam (rapier's math types).

use nalgebra::Vector3;
use rapier3d::math::Vector;

pub(crate) fn to_glam(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub(crate) fn to_na(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}
