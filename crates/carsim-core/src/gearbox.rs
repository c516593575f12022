//! The gearbox: six forward gears, neutral and reverse; automatic by the seed's shift reference
//! value, or manual by shift commands.

use serde::{Deserialize, Serialize};

use crate::engine::rpm_after_shift;
use crate::forces::G;
use crate::params::{CarParams, DrivetrainParams, GearboxParams};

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
pub(crate) fn shift_bounds(p: &GearboxParams, throttle: f64) -> (f64, f64) {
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
pub(crate) fn manual_up(gear: Gear, top: u8) -> Option<Gear> {
    match gear {
        Gear::Reverse => Some(Gear::Neutral),
        Gear::Neutral => Some(Gear::Forward(1)),
        Gear::Forward(n) if n < top => Some(Gear::Forward(n + 1)),
        Gear::Forward(_) => None,
    }
}

/// The next gear down in manual mode (… → 1st → neutral → reverse).
pub(crate) fn manual_down(gear: Gear) -> Option<Gear> {
    match gear {
        Gear::Reverse => None,
        Gear::Neutral => Some(Gear::Reverse),
        Gear::Forward(1) => Some(Gear::Neutral),
        Gear::Forward(n) => Some(Gear::Forward(n - 1)),
    }
}

/// Panics for a forward gear the drivetrain does not have (0, or above its top gear): a
/// caller's mistake, as an index out of range is.
pub(crate) fn assert_gear_exists(gear: Gear, drivetrain: &DrivetrainParams) {
    if let Gear::Forward(n) = gear {
        assert!(
            n >= 1 && usize::from(n) <= drivetrain.gear_ratios.len(),
            "gear {n} does not exist"
        );
    }
}

/// Forward speed below which the automatic gearbox counts the car as stopped, m/s.
const STOPPED_SPEED: f64 = 0.1;

/// The time since the last shift of a car that has not shifted yet: longer than any interval
/// (and finite, so that a snapshot of it can be written as JSON).
const NEVER_SHIFTED: f64 = f64::MAX;

/// What the gear lever's logic reads at the start of a step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LeverInputs {
    /// The manual's shift commands, as held this step.
    pub(crate) shift_up: bool,
    pub(crate) shift_down: bool,
    /// The shaped pedal axis: throttle positive, brake negative.
    pub(crate) pedal_axis: f64,
    /// The throttle the engine gets from that axis in the current gear.
    pub(crate) throttle: f64,
    pub(crate) gear: Gear,
    /// Forward speed, m/s.
    pub(crate) speed: f64,
    pub(crate) rpm: f64,
    /// Forward acceleration, m/s².
    pub(crate) acceleration: f64,
    pub(crate) grounded: bool,
    /// sin θ of the slope along the heading (positive uphill).
    pub(crate) sin_slope: f64,
}

/// The gear lever's state machine: which gear to change to at the start of a step. The
/// automatic follows the shift map and changes direction when the "wrong" pedal is held at
/// standstill (reverse hold); the manual shifts once per press of a shift command, and into
/// or out of reverse only near standstill, as a real gate allows. Both wait
/// `min_shift_interval` between shifts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GearSelector {
    /// Seconds since the last shift.
    pub(crate) since_shift: f64,
    /// Seconds the pedal for the other direction has been held at standstill.
    pub(crate) direction_hold: f64,
    /// The shift commands of the last step, so that a held command shifts once.
    pub(crate) last_shift_up: bool,
    pub(crate) last_shift_down: bool,
}

impl Default for GearSelector {
    fn default() -> Self {
        GearSelector {
            since_shift: NEVER_SHIFTED,
            direction_hold: 0.0,
            last_shift_up: false,
            last_shift_down: false,
        }
    }
}

impl GearSelector {
    /// The gear to change to now, if any.
    pub(crate) fn target(
        &mut self,
        p: &CarParams,
        transmission: Transmission,
        lever: &LeverInputs,
        dt: f64,
    ) -> Option<Gear> {
        let gear = lever.gear;
        let ready = self.since_shift >= p.gearbox.min_shift_interval;
        match transmission {
            Transmission::Manual => {
                let up = lever.shift_up && !self.last_shift_up;
                let down = lever.shift_down && !self.last_shift_down;
                self.last_shift_up = lever.shift_up;
                self.last_shift_down = lever.shift_down;
                let top = p.drivetrain.gear_ratios.len() as u8;
                let wanted = if up {
                    manual_up(gear, top)
                } else if down {
                    manual_down(gear)
                } else {
                    None
                };
                // Reverse and 1st only engage near standstill, as a real gate would allow.
                wanted.filter(|&to| {
                    ready
                        && match (gear, to) {
                            (_, Gear::Reverse) | (Gear::Reverse, _) => lever.speed.abs() < 1.0,
                            _ => true,
                        }
                })
            }
            Transmission::Automatic => self.automatic_target(p, lever, ready, dt),
        }
    }

    fn automatic_target(
        &mut self,
        p: &CarParams,
        lever: &LeverInputs,
        ready: bool,
        dt: f64,
    ) -> Option<Gear> {
        let axis = lever.pedal_axis;
        let speed = lever.speed;
        // Holding the "wrong" pedal at standstill changes direction.
        let wants_other_way = match lever.gear {
            Gear::Reverse => axis > 0.0 && speed > -STOPPED_SPEED,
            _ => axis < 0.0 && speed < STOPPED_SPEED,
        };
        if wants_other_way && speed.abs() < STOPPED_SPEED {
            self.direction_hold += dt;
        } else {
            self.direction_hold = 0.0;
        }
        if self.direction_hold >= p.inputs.reverse_hold_time {
            self.direction_hold = 0.0;
            return Some(match lever.gear {
                Gear::Reverse => Gear::Forward(1),
                _ => Gear::Reverse,
            });
        }
        let Gear::Forward(current) = lever.gear else {
            return (lever.gear == Gear::Neutral).then_some(Gear::Forward(1));
        };
        if !ready || !lever.grounded {
            return None;
        }
        let inputs = ShiftInputs {
            rpm: lever.rpm,
            speed,
            acceleration: lever.acceleration,
            // F_gp = m·g·sinθ, positive uphill (the same as forces::gravity_parallel).
            gravity_parallel: p.body.mass * G * lever.sin_slope,
            throttle: lever.throttle,
        };
        automatic_choice(
            &p.gearbox,
            &p.drivetrain,
            p.engine.redline_rpm,
            current,
            &inputs,
        )
        .map(Gear::Forward)
    }
}
