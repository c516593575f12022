//! The AI driver: a route follower in the spirit of Unity's standard car AI, driving the same
//! car physics as the player through the same controls.
//!
//! * Steering: pure pursuit toward a point ahead on the route, the look-ahead growing with
//!   speed, the route shifted across the road by a smooth seeded wander.
//! * Speed: a profile along the lap, computed once per track, of the highest speed from which it
//!   can still brake in time for every curve ahead (`v² = v_curve² + 2·b·d`, with
//!   `v_curve = √(grip_use·μ_k·g / κ)`), capped by its maximum speed. Rubber-banding scales
//!   this whole pace toward the player's.
//! * Recovery: a car that makes no headway reverses out with opposite lock; one off the route
//!   or facing the wrong way slows down while it steers back.

use carsim_core::{Controls, math};
use carsim_world::{
    Track, WorldCar,
    follower::{Pursuit, pure_pursuit},
};
use nalgebra::Vector2;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::feel::Feel;
use crate::personality::Personality;
use crate::rng::SplitMix64;

/// Time constant of the speed averages rubber-banding compares, s.
const SPEED_AVERAGE_TIME: f64 = 3.0;
/// The least share of its planned braking a driver counts on at a curve's apex (the friction
/// circle leaves none there in theory, which would have it brake from infinitely far).
const MIN_BRAKING_SHARE: f64 = 0.3;
/// Rubber-banding keeps the pace within these factors of the driver's own.
const RUBBER_BAND_RANGE: (f64, f64) = (0.5, 1.1);

/// What the AI is doing, for telemetry.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AiState {
    /// Speed it aims for now, m/s.
    pub target_speed: f64,
    /// Its maximum speed after rubber-banding, m/s.
    pub max_speed: f64,
    /// The rubber-band factor on its pace (1 = no effect).
    pub rubber_band: f64,
    /// Its wander offset from the centreline, m.
    pub lane: f64,
    /// Seconds of recovery manoeuvre left.
    pub recovering: f64,
}

/// An AI driver.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AiDriver {
    personality: Personality,
    rubber_band: bool,
    player_speed: f64,
    own_speed: f64,
    no_headway: f64,
    state: AiState,
    /// Highest speed at each track sample that its grip allows, braking for the curves ahead
    /// (neither its top speed nor rubber-banding applied); shared, as it depends only on the
    /// track and the personality.
    profile: Arc<[f64]>,
    /// Its wander across the road at each track sample, m (see [`wander_table`]).
    wander: Arc<[f64]>,
    /// Its feel for a car with tyres (unused with the seed's model).
    #[serde(default)]
    feel: Feel,
}

/// The speed profile of a driver on a track: at each sample the curve speed
/// `√(grip / |κ|)`, lowered wherever a later curve needs braking (`v_i ≤ √(v_{i+1}² + 2·b·Δs)`),
/// found by sweeping backward twice around the closed lap.
fn speed_profile(track: &Track, grip: f64, braking: f64, max_speed: f64) -> Vec<f64> {
    let n = track.samples().len();
    let curvature = path_curvature(track);
    let mut v: Vec<f64> = curvature
        .iter()
        .map(|k| (grip / k.max(1e-5)).sqrt().min(max_speed))
        .collect();
    // Braking into a curve shares the tyres with cornering (the friction circle): where the
    // curve already takes a share of the grip, less is left to slow the car.
    let spacing = track.spacing();
    for k in (0..2 * n).rev() {
        let i = k % n;
        let next = v[(i + 1) % n];
        let lateral = next * next * curvature[(i + 1) % n] / grip;
        let share = (1.0 - lateral * lateral)
            .max(0.0)
            .sqrt()
            .max(MIN_BRAKING_SHARE);
        v[i] = v[i].min((next * next + 2.0 * braking * share * spacing).sqrt());
    }
    v
}

/// How much of the racing line's swing across the road a driver takes: all of it left no
/// room for its pursuit's lag through the circuits' chicanes.
const RACING_LINE_SHARE: f64 = 0.6;

/// Half the chord over which a driver sees a curve, m: about a car's length and a half, as far
/// as its pursuit looks ahead at a corner's speed.
const CURVE_CHORD: f64 = 9.0;

/// The curvature of the path a car drives at each sample, 1/m: that of the circle through the
/// racing line (the road's middle on a track without one) [`CURVE_CHORD`] m before and after
/// it. On a true arc it is the arc's; where a centre line made from GPS points kinks every few
/// metres (the real circuits'), it is what a car following it can take, not the kink's, which
/// set 35 km/h corners on straights.
fn path_curvature(track: &Track) -> Vec<f64> {
    let n = track.samples().len();
    let k = ((CURVE_CHORD / track.spacing()).round() as usize).clamp(1, n / 3);
    let on_line = |i: usize| {
        let s = &track.samples()[i % n];
        s.position.xy() + s.left * (RACING_LINE_SHARE * s.racing_line)
    };
    (0..n)
        .map(|i| {
            let (a, b, c) = (on_line(i + n - k), on_line(i), on_line(i + k));
            let cross = (b - a).perp(&(c - a));
            let sides = (b - a).norm() * (c - b).norm() * (a - c).norm();
            if sides > 0.0 {
                2.0 * cross.abs() / sides
            } else {
                0.0
            }
        })
        .collect()
}

/// A driver's seeded wander across the road at each track sample, m: two waves of about 310 m
/// and 137 m, each a whole number of times round the lap so the line has no jump at the start
/// line, tabulated once (two sines a step were a tenth of the AI's time).
fn wander_table(track: &Track, amplitude: f64, phases: [f64; 2]) -> Vec<f64> {
    let waves = |wavelength: f64| (track.length() / wavelength).round().max(1.0);
    let (k0, k1) = (waves(310.0), waves(137.0));
    let tau = std::f64::consts::TAU;
    track
        .samples()
        .iter()
        .map(|s| {
            let x = s.distance / track.length();
            amplitude
                * (0.6 * math::sin(tau * k0 * x + phases[0])
                    + 0.4 * math::sin(tau * k1 * x + phases[1]))
        })
        .collect()
}

/// The racing line's offset from the centreline at a distance along the lap, m.
fn racing_line_at(track: &Track, distance: f64) -> f64 {
    interpolated(track, distance, |i| track.samples()[i].racing_line)
}

/// A value tabulated at the track's samples, interpolated at a distance along the lap.
fn along_lap(table: &[f64], track: &Track, distance: f64) -> f64 {
    interpolated(track, distance, |i| table[i])
}

/// A value known at each of the track's samples (`at(i)`), interpolated at a distance along
/// the lap.
fn interpolated(track: &Track, distance: f64, at: impl Fn(usize) -> f64) -> f64 {
    let n = track.samples().len();
    let f = track.wrap(distance) / track.spacing();
    let i = (f as usize).min(n - 1);
    let u = f - i as f64;
    at(i) * (1.0 - u) + at((i + 1) % n) * u
}

impl AiDriver {
    /// A driver with a personality for a track and car; `rng` seeds its wander.
    pub fn new(
        personality: Personality,
        rubber_band: bool,
        rng: &mut SplitMix64,
        track: &Track,
        car: &carsim_core::CarParams,
    ) -> Self {
        let phases = [
            rng.next_f64() * std::f64::consts::TAU,
            rng.next_f64() * std::f64::consts::TAU,
        ];
        let grip = personality.grip_use
            * car.tyres.kinetic_friction
            * track.friction()
            * carsim_core::forces::G;
        let profile = speed_profile(track, grip, personality.braking, f64::INFINITY).into();
        let wander = wander_table(track, personality.wander, phases).into();
        let max_speed = personality.max_speed;
        AiDriver {
            personality,
            rubber_band,
            player_speed: 0.0,
            own_speed: 0.0,
            no_headway: 0.0,
            state: AiState {
                target_speed: 0.0,
                max_speed,
                rubber_band: 1.0,
                lane: 0.0,
                recovering: 0.0,
            },
            profile,
            wander,
            feel: Feel::default(),
        }
    }

    /// Its personality.
    pub fn personality(&self) -> &Personality {
        &self.personality
    }

    /// What it is doing.
    pub fn state(&self) -> &AiState {
        &self.state
    }

    /// The rubber-band factor for the player's and its own averaged speeds:
    /// `1 + gain · (v_player − v_own) / v_own`, within [0.5, 1.15].
    pub fn rubber_band_factor(gain: f64, player_speed: f64, own_speed: f64) -> f64 {
        let reference = own_speed.max(10.0);
        (1.0 + gain * (player_speed - own_speed) / reference)
            .clamp(RUBBER_BAND_RANGE.0, RUBBER_BAND_RANGE.1)
    }

    /// Controls for the next step of `dt`, seeing its car and the player's current speed.
    pub fn drive(&mut self, track: &Track, car: &WorldCar, player_speed: f64, dt: f64) -> Controls {
        let s = car.state();
        let tp = car.track_point();
        let p = &self.personality;
        let v = s.speed;
        let blend = (dt / SPEED_AVERAGE_TIME).min(1.0);
        self.player_speed += (player_speed - self.player_speed) * blend;
        self.own_speed += (v.max(0.0) - self.own_speed) * blend;
        self.state.rubber_band = if self.rubber_band && p.rubber_band_gain > 0.0 {
            Self::rubber_band_factor(p.rubber_band_gain, self.player_speed, self.own_speed)
        } else {
            1.0
        };
        self.state.max_speed = p.max_speed * self.state.rubber_band;

        // Recovery: pressing on without headway for a second means something is in the way.
        if self.state.recovering > 0.0 {
            self.state.recovering -= dt;
            let steer = if tp.lateral > 0.0 { 1.0 } else { -1.0 };
            return Controls {
                brake: 1.0,
                steer,
                ..Controls::default()
            };
        }
        if v.abs() < 1.0 && s.throttle > 0.5 {
            self.no_headway += dt;
            if self.no_headway > 1.0 {
                self.no_headway = 0.0;
                self.state.recovering = 1.5;
            }
        } else {
            self.no_headway = 0.0;
        }

        // The route: the racing line (the centreline on a track without one) shifted by a
        // smooth wander, kept clear of the walls.
        let look = 5.0 + 0.45 * v.max(0.0);
        let (centre, direction, width) = track.at_distance(tp.distance + look);
        let room = (0.5 * width - 2.0).max(0.0);
        let lane = (RACING_LINE_SHARE * racing_line_at(track, tp.distance + look)
            + along_lap(&self.wander, track, tp.distance + look))
        .clamp(-room, room);
        self.state.lane = lane;
        let left = Vector2::new(-direction.y, direction.x);
        let Pursuit { steer, behind } = pure_pursuit(car, centre.xy() + left * lane);

        // Speed: the profile here under its top speed, both scaled by the rubber band, except
        // that a faster pace raises only the top speed: a curve taken faster than the grip
        // allows ends in the wall.
        let band = self.state.rubber_band;
        let mut target = (along_lap(&self.profile, track, tp.distance) * band.min(1.0))
            .min(self.state.max_speed);
        let off_route = tp.lateral.abs() > tp.half_width + 1.0;
        if off_route || behind {
            target = target.min(10.0);
        }
        self.state.target_speed = target;
        // Speed control with a dead band: part throttle around the target and the brake only
        // well above it, so the pedals do not flap between throttle and brake.
        let error = target - v;
        let (throttle, brake) = if error > -2.0 {
            ((0.3 + 0.35 * error).clamp(0.0, 1.0), 0.0)
        } else {
            (0.0, (0.3 * (-error - 2.0) + 0.1).min(1.0))
        };
        let controls = Controls {
            throttle,
            brake,
            steer,
            ..Controls::default()
        };
        match car.car().tyres() {
            Some(tyres) => {
                let params = car.car().params();
                self.feel.apply(
                    controls,
                    tyres,
                    v,
                    s.acceleration,
                    params.steering.max_wheel_angle_deg.to_radians(),
                    params.body.wheelbase,
                    dt,
                )
            }
            None => controls,
        }
    }
}
