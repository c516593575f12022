//! Feeding the mixer from a race: each car's sound from its physics, the listener behind the
//! player's car where the chase camera is, and the shifts and wall hits of the last step.

use carsim_race::{Race, RaceEvent};
use carsim_world::{CarId, WorldCar, WorldEventKind};
use nalgebra::{Vector2, Vector3};

use crate::mixer::{CarSound, Listener, Mixer};

/// The listener rides with the chase camera: this far behind the car and this high, m.
const BEHIND: f64 = 6.0;
const ABOVE: f64 = 2.0;

/// A world car's sound. The seed's model squeals with its sideways slide; the tyre model with
/// its tyres' own slip: how fast the contact patches slide beyond the grip's linear range, and a
/// wheel spinning or locked.
pub fn car_sound(car: &WorldCar) -> CarSound {
    let s = car.state();
    let v = s.world_velocity();
    let (lateral_slip, wheelspin) = match car.car().tyres() {
        Some(tyres) => {
            let locked = s.speed.abs() > 1.0
                && tyres.front.slip_ratio.max(tyres.rear.slip_ratio) > LOCKING_SLIP;
            (tyre_slide(tyres, s.speed), s.wheelspin || locked)
        }
        None => (s.lateral_slip, s.wheelspin),
    };
    CarSound {
        position: car.position(),
        velocity: Vector3::new(v.x, v.y, car.vertical_speed()),
        rpm: s.rpm,
        throttle: s.throttle,
        lateral_slip,
        wheelspin,
    }
}

/// Slip angle up to which a tyre grips nearly in proportion (CommonRoad's set: its force is
/// within a tenth of the linear one to about 0.05 rad), and slip ratio beyond which a braked
/// wheel counts as locking (the set peaks near 0.15).
const LINEAR_SLIP_ANGLE: f64 = 0.05;
const LOCKING_SLIP: f64 = 0.15;

/// How fast the tyres' contact patches slide sideways beyond their linear range, m/s: the
/// forward speed times the larger axle's slip angle past [`LINEAR_SLIP_ANGLE`].
fn tyre_slide(tyres: &carsim_core::drift::TyreState, speed: f64) -> f64 {
    let angle = tyres
        .front
        .slip_angle
        .abs()
        .max(tyres.rear.slip_angle.abs());
    speed.abs() * (angle - LINEAR_SLIP_ANGLE).max(0.0)
}

/// The listener behind a car heading `heading` at `position`, moving at `velocity`.
pub fn chase_listener(position: Vector3<f64>, heading: f64, velocity: Vector3<f64>) -> Listener {
    let (s, c) = carsim_core::math::sin_cos(heading);
    Listener {
        position: position - Vector3::new(c, s, 0.0) * BEHIND + Vector3::new(0.0, 0.0, ABOVE),
        velocity,
        right: Vector2::new(s, -c),
    }
}

/// Brings the mixer up to date with the race after a step: every car's sound, heard from
/// behind `listener_car`, and the shifts and wall hits of the step. `sounds` is a buffer kept
/// by the caller so that nothing is allocated per step.
pub fn feed(mixer: &mut Mixer, race: &Race, listener_car: CarId, sounds: &mut Vec<CarSound>) {
    sounds.clear();
    sounds.extend(race.world().cars().iter().map(car_sound));
    let listener = race
        .world()
        .car(listener_car)
        .map(|car| {
            let sound = car_sound(car);
            chase_listener(sound.position, car.state().heading, sound.velocity)
        })
        .unwrap_or_default();
    mixer.update(sounds, listener);
    for event in race.events() {
        if let RaceEvent::World(e) = event {
            match e.kind {
                WorldEventKind::Shift(_) => mixer.shift(e.car.index()),
                WorldEventKind::WallHit { impact_speed } => {
                    let at = sounds
                        .get(e.car.index())
                        .map_or(listener.position, |s| s.position);
                    mixer.crash(e.car.index(), impact_speed, at);
                }
                _ => {}
            }
        }
    }
}
