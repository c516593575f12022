//! The engine: its three-segment torque curve and the link between engine and wheel speed.

use std::f64::consts::PI;

use crate::params::TorqueSegment;

/// The segment of the torque curve in force at `rpm`: the last one starting at or below it.
#[inline]
pub(crate) fn segment_at(curve: &[TorqueSegment], rpm: f64) -> TorqueSegment {
    let mut found = curve.first().copied().unwrap_or(TorqueSegment {
        from_rpm: 0.0,
        b: 0.0,
        d: 0.0,
    });
    for seg in curve {
        if seg.from_rpm <= rpm {
            found = *seg;
        } else {
            break;
        }
    }
    found
}

/// Engine torque T_e = b·Ω_e + d at `rpm`, N·m.
#[inline]
pub fn torque_at(curve: &[TorqueSegment], rpm: f64) -> f64 {
    let seg = segment_at(curve, rpm);
    seg.b * rpm + seg.d
}

/// Engine speed that turns the wheels at road speed `speed`:
/// Ω_e = 60 · g_k · G · v / (2π · r_w), rpm (`speed` in m/s, its sign ignored).
pub fn rpm_from_speed(speed: f64, gear_ratio: f64, final_drive: f64, wheel_radius: f64) -> f64 {
    60.0 * gear_ratio * final_drive * speed.abs() / (2.0 * PI * wheel_radius)
}

/// Road speed at which the engine turns at `rpm` in a gear, m/s (the inverse of [`rpm_from_speed`]).
pub fn speed_from_rpm(rpm: f64, gear_ratio: f64, final_drive: f64, wheel_radius: f64) -> f64 {
    rpm * 2.0 * PI * wheel_radius / (60.0 * gear_ratio * final_drive)
}

/// Engine speed after a shift: Ω_e(new) = Ω_e(old) · g_k(new) / g_k(old)
/// (Palmer's formula 8.14; the seed prints "=" for the "·").
pub fn rpm_after_shift(rpm: f64, old_ratio: f64, new_ratio: f64) -> f64 {
    rpm * new_ratio / old_ratio
}
