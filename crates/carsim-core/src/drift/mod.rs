//! The single-track drift model ("STD") of Althoff and Würsching, *CommonRoad: Vehicle
//! Models* (2020): a car as one front and one rear wheel whose Pacejka tyres give the forces,
//! with wheel speeds, yaw inertia, longitudinal load transfer through the centre of gravity's
//! height, and a blend into the kinematic model at low speed.
//!
//! [`drift_rhs`] is its right-hand side, checked against CommonRoad's own implementation
//! (`vehicle_dynamics_std` of the `commonroad-vehicle-models` package, 3.0.2, the current
//! function rather than its `vehicle_dynamics_std_old`, which that package's own derivative test
//! still expects): a Python test of carsim's package compares them on 10,000 random states to
//! 1e-12.
//!
//! [`DriftCar`] is that model driving a car: the seed's engine, gearbox, brakes, drag and
//! slopes, with the Pacejka tyres in place of the seed's traction limit and slide. A car file's
//! `model = "std"` chooses it ([`crate::Vehicle`]); the seed's car ([`crate::Car`]) stays the
//! default. [`drift_report`] is its road test against the real car.

mod car;
mod car_rhs;
mod report;
mod rhs;
mod tyre;

use serde::{Deserialize, Serialize};

pub use car::{DriftCar, TyreState};
pub use car_rhs::AxleForces;
pub use report::{DriftReport, SKIDPAD_RADIUS, drift_report};
pub use rhs::drift_rhs;
pub use tyre::PacejkaTyre;

/// The model's state: CommonRoad's x1…x9.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DriftState {
    /// Position of the centre of gravity, m.
    pub x: f64,
    /// Position of the centre of gravity, m.
    pub y: f64,
    /// Steering angle of the front wheels, rad.
    pub steer: f64,
    /// Speed at the centre of gravity, m/s.
    pub speed: f64,
    /// Yaw angle, rad.
    pub yaw: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
    /// Side-slip angle at the centre of gravity, rad.
    pub slip_angle: f64,
    /// Front wheel speed, rad/s.
    pub omega_front: f64,
    /// Rear wheel speed, rad/s.
    pub omega_rear: f64,
}

impl DriftState {
    /// As an array in CommonRoad's order.
    pub fn to_array(self) -> [f64; 9] {
        [
            self.x,
            self.y,
            self.steer,
            self.speed,
            self.yaw,
            self.yaw_rate,
            self.slip_angle,
            self.omega_front,
            self.omega_rear,
        ]
    }

    /// From an array in CommonRoad's order.
    pub fn from_array(x: [f64; 9]) -> Self {
        DriftState {
            x: x[0],
            y: x[1],
            steer: x[2],
            speed: x[3],
            yaw: x[4],
            yaw_rate: x[5],
            slip_angle: x[6],
            omega_front: x[7],
            omega_rear: x[8],
        }
    }
}

/// The model's inputs: CommonRoad's u1, u2.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DriftInputs {
    /// Steering angle velocity of the front wheels, rad/s.
    pub steer_rate: f64,
    /// Longitudinal acceleration, m/s² (negative brakes).
    pub acceleration: f64,
}

/// Limits on the steering (CommonRoad's `steering` parameters).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SteeringLimits {
    /// Smallest steering angle, rad.
    pub min: f64,
    /// Largest steering angle, rad.
    pub max: f64,
    /// Smallest steering velocity, rad/s.
    pub v_min: f64,
    /// Largest steering velocity, rad/s.
    pub v_max: f64,
}

/// Limits on the longitudinal motion (CommonRoad's `longitudinal` parameters).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LongitudinalLimits {
    /// Smallest speed, m/s.
    pub v_min: f64,
    /// Largest speed, m/s.
    pub v_max: f64,
    /// Speed above which the engine's power limits the acceleration, m/s.
    pub v_switch: f64,
    /// Largest acceleration, m/s².
    pub a_max: f64,
}

/// The parameters the drift model uses (CommonRoad's names in brackets).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DriftParams {
    /// Centre of gravity to front axle, m (`a`).
    pub a: f64,
    /// Centre of gravity to rear axle, m (`b`).
    pub b: f64,
    /// Mass, kg (`m`).
    pub m: f64,
    /// Yaw moment of inertia, kg m² (`I_z`).
    pub i_z: f64,
    /// Height of the centre of gravity (of the sprung mass), m (`h_s`).
    pub h_s: f64,
    /// Effective wheel radius, m (`R_w`).
    pub r_w: f64,
    /// Wheel inertia, kg m² (`I_y_w`).
    pub i_y_w: f64,
    /// Share of the braking torque on the front axle (`T_sb`).
    pub t_sb: f64,
    /// Share of the engine torque on the front axle (`T_se`; 0 for rear drive).
    pub t_se: f64,
    /// Steering limits.
    pub steering: SteeringLimits,
    /// Longitudinal limits.
    pub longitudinal: LongitudinalLimits,
    /// The tyres.
    pub tyre: PacejkaTyre,
}

impl DriftParams {
    /// CommonRoad's parameter set 2, a BMW 320i, with its tyre set.
    pub fn commonroad_bmw_320i() -> Self {
        DriftParams {
            a: 1.1561957064,
            b: 1.4227170936,
            m: 1093.2952334674046,
            i_z: 1791.5995300122856,
            h_s: 0.61373004,
            r_w: 0.344,
            i_y_w: 1.7,
            t_sb: 0.66,
            t_se: 0.0,
            steering: SteeringLimits {
                min: -1.066,
                max: 1.066,
                v_min: -0.4,
                v_max: 0.4,
            },
            longitudinal: LongitudinalLimits {
                v_min: -13.9,
                v_max: 50.8,
                v_switch: 7.319,
                a_max: 11.5,
            },
            tyre: PacejkaTyre::commonroad(),
        }
    }
}
