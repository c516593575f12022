//! The gearbox: six forward gears, neutral and reverse; automatic by the seed's shift reference
//! value, or manual by shift commands.

use serde::{Deserialize, Serialize};

use crate::engine::rpm_after_shift;
use crate::params::{DrivetrainParams, GearboxParams};

/// A gear position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Gear {
    /// Reverse.
    Reverse,
    /// Neutral: the engine is disconnected.
    Neutral,
    /// A forward gear, 1-based.
    Forward(u8),
}

impl Gear {
    /// The gear's ratio g_k (0 in neutral).
    pub fn ratio(self, drivetrain: &DrivetrainParams) -> f64 {
        match self {
            Gear::Reverse => drivetrain.reverse_ratio,
            Gear::Neutral => 0.0,
            Gear::Forward(n) => drivetrain.gear_ratios[usize::from(n) - 1],
        }
    }

    /// +1 for forward gears, −1 for reverse, 0 in neutral: the direction the engine pushes.
    pub fn direction(self) -> f64 {
        match self {
            Gear::Reverse => -1.0,
            Gear::Neutral => 0.0,
            Gear::Forward(_) => 1.0,
        }
    }
}

impl std::fmt::Display for Gear {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Gear::Reverse => f.write_str("R"),
            Gear::Neutral => f.write_str("N"),
            Gear::Forward(n) => write!(f, "{n}"),
        }
    }
}

/// Who chooses the gear.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Transmission {
    /// The shift reference value chooses forward gears; holding the brake at standstill
    /// engages reverse, holding the throttle in reverse engages 1st.
    #[default]
    Automatic,
    /// Only `shift_up` / `shift_down` commands change gear.
    Manual,
}

/// A completed gear change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Shift {
    /// The gear before.
    pub from: Gear,
    /// The gear after.
    pub to: Gear,
    /// Engine speed just before, rpm.
    pub rpm_before: f64,
    /// Engine speed just after, rescaled by the ratio change, rpm.
    pub rpm_after: f64,
}

/// What the automatic gearbox looks at each step.
#[derive(Debug, Clone, Copy)]
pub struct ShiftInputs {
    /// Engine speed, rpm.
    pub rpm: f64,
    /// Forward speed V_x, m/s.
    pub speed: f64,
    /// Forward acceleration α, m/s².
    pub acceleration: f64,
    /// Gravity along the slope F_gp, N (positive uphill).
    pub gravity_parallel: f64,
    /// Shaped throttle, 0..1.
    pub throttle: f64,
}

/// The seed's shift reference value `SRV = rpm + w_v·V_x + w_a·α − w_g·F_gp`.
pub fn shift_reference_value(p: &GearboxParams, inputs: &ShiftInputs) -> f64 {
    inputs.rpm + p.srv_speed_weight * inputs.speed + p.srv_accel_weight * inputs.acceleration
        - p.srv_slope_weight * inputs.gravity_parallel
}

/// The upshift and downshift bounds at a throttle position: linear from the light-throttle
/// to the full-throttle values, as a real gearbox's shift map holds gears longer when the
/// driver asks for more power.
pub fn shift_bounds(p: &GearboxParams, throttle: f64) -> (f64, f64) {
    let t = throttle.clamp(0.0, 1.0);
    let up = p.upshift_light + t * (p.upshift_full - p.upshift_light);
    let down = p.downshift_light + t * (p.downshift_full - p.downshift_light);
    (down, up)
}

/// The automatic gearbox's choice for the next forward gear, or `None` to stay.
/// It also upshifts at the redline whatever the SRV says, so a gear is never held against
/// the fuel cut; a downshift is refused if the SRV after it would already call for an upshift
/// or the engine would pass the redline (no hunting).
pub fn automatic_choice(
    gearbox: &GearboxParams,
    drivetrain: &DrivetrainParams,
    redline_rpm: f64,
    current: u8,
    inputs: &ShiftInputs,
) -> Option<u8> {
    let srv = shift_reference_value(gearbox, inputs);
    let (down, up) = shift_bounds(gearbox, inputs.throttle);
    let top = drivetrain.gear_ratios.len() as u8;
    let ratio = |g: u8| drivetrain.gear_ratios[usize::from(g) - 1];
    if current < top && (srv > up || inputs.rpm >= redline_rpm) {
        return Some(current + 1);
    }
    if current > 1 && srv < down {
        let rpm_low = rpm_after_shift(inputs.rpm, ratio(current), ratio(current - 1));
        let srv_low = srv - inputs.rpm + rpm_low;
        if srv_low < up && rpm_low < redline_rpm {
            return Some(current - 1);
        }
    }
    None
}

/// The next gear up in manual mode (reverse → neutral → 1st → …).
pub fn manual_up(gear: Gear, top: u8) -> Option<Gear> {
    match gear {
        Gear::Reverse => Some(Gear::Neutral),
        Gear::Neutral => Some(Gear::Forward(1)),
        Gear::Forward(n) if n < top => Some(Gear::Forward(n + 1)),
        Gear::Forward(_) => None,
    }
}

/// The next gear down in manual mode (… → 1st → neutral → reverse).
pub fn manual_down(gear: Gear) -> Option<Gear> {
    match gear {
        Gear::Reverse => None,
        Gear::Neutral => Some(Gear::Reverse),
        Gear::Forward(1) => Some(Gear::Neutral),
        Gear::Forward(n) => Some(Gear::Forward(n - 1)),
    }
}
