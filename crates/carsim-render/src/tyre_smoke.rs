//! Tyre smoke: soft grey puffs that rise and spread from a wheel whose tyre spins or slides
//! hard, and thin out within a second and a half. They are drawn with the cars' blob shadows'
//! pipeline (its colour's second channel makes them grey rather than black), as round fans
//! turned to face the camera.

use nalgebra::Vector3;

use crate::scene::{CarView, Vertex};

/// A tyre marking the road at least this strongly (see [`crate::tyre_marks`]) smokes.
const SMOKES_FROM: f64 = 0.5;
/// How long a puff lasts, s.
const LIFE: f64 = 1.4;
/// A wheel gives a puff each time it has rolled this far since its last one, m.
const PUFF_EVERY: f64 = 0.4;
/// Radius of a new puff and how fast it spreads, m and m/s.
const RADIUS: (f64, f64) = (0.3, 1.1);
/// How fast a puff rises, m/s.
const RISE: f64 = 0.5;
/// How opaque a new puff of a fully smoking tyre is, at its middle.
const PUFF_ALPHA: f32 = 0.45;
/// Its grey (the share of white).
const GREY: f32 = 0.82;
/// Puffs kept at most: the oldest go first.
const MAX_PUFFS: usize = 1024;
/// Segments round a puff.
const SEGMENTS: usize = 8;
/// How much time a frame counts for when the caller gives none, s.
pub(crate) const FRAME_TIME: f64 = 1.0 / 30.0;
/// More time than this between two frames is a jump (a cut, a pause ended): nothing ages past it.
const MAX_FRAME_TIME: f64 = 0.25;

#[derive(Debug, Clone, Copy)]
struct Puff {
    at: Vector3<f64>,
    age: f64,
    strength: f32,
}

/// The puffs in the air and where each wheel gave its last one.
#[derive(Debug, Default)]
pub(crate) struct TyreSmoke {
    puffs: Vec<Puff>,
    /// Per car, per wheel (front left, front right, rear left, rear right).
    last: Vec<[Option<Vector3<f64>>; 4]>,
}

impl TyreSmoke {
    /// Ages the puffs by `dt` seconds (none when 0: a paused game) and gives new ones where
    /// the cars' tyres smoke.
    pub(crate) fn advance(&mut self, cars: &[CarView], dt: f64) {
        let dt = if dt.is_finite() {
            dt.clamp(0.0, MAX_FRAME_TIME)
        } else {
            0.0
        };
        for puff in &mut self.puffs {
            puff.age += dt;
        }
        self.puffs.retain(|p| p.age < LIFE);
        self.last.resize(cars.len(), [None; 4]);
        for (car, last) in cars.iter().zip(&mut self.last) {
            let hubs = car.wheels_at(car.wheel_radius);
            for ((at, strength), last) in hubs.into_iter().zip(last.iter_mut()) {
                if strength.is_nan() || strength < SMOKES_FROM {
                    *last = None;
                    continue;
                }
                let due = last.is_none_or(|l| (at - l).norm() >= PUFF_EVERY);
                if due && dt > 0.0 {
                    self.puffs.push(Puff {
                        at,
                        age: 0.0,
                        strength: strength.min(1.0) as f32,
                    });
                    *last = Some(at);
                }
            }
        }
        if self.puffs.len() > MAX_PUFFS {
            let extra = self.puffs.len() - MAX_PUFFS;
            self.puffs.drain(..extra);
        }
    }

    /// Removes every puff.
    pub(crate) fn clear(&mut self) {
        self.puffs.clear();
        self.last.clear();
    }

    /// How many puffs are in the air.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.puffs.len()
    }

    /// The puffs' triangles seen from `eye`: each a fan, opaque in the middle and clear at its
    /// rim, thinning as it ages.
    pub(crate) fn vertices(&self, eye: &Vector3<f64>, out: &mut Vec<Vertex>) {
        for puff in &self.puffs {
            let life = (1.0 - puff.age / LIFE) as f32;
            let alpha = PUFF_ALPHA * puff.strength * life * life;
            let centre = puff.at + Vector3::z() * (RISE * puff.age);
            let radius = RADIUS.0 + RADIUS.1 * puff.age;
            let towards = (centre - eye).try_normalize(1e-9).unwrap_or(Vector3::x());
            let right = towards
                .cross(&Vector3::z())
                .try_normalize(1e-9)
                .unwrap_or(Vector3::y());
            let up = right.cross(&towards);
            let vertex = |p: Vector3<f64>, alpha: f32| {
                let p = p.map(|v| v as f32);
                Vertex {
                    position: p.into(),
                    normal: [0.0, 0.0, 1.0],
                    colour: [alpha, GREY, 0.0],
                    previous: p.into(),
                    surface: 0.0,
                }
            };
            let middle = vertex(centre, alpha);
            let rim = |k: usize| {
                let angle = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
                vertex(
                    centre + (right * angle.cos() + up * angle.sin()) * radius,
                    0.0,
                )
            };
            for k in 0..SEGMENTS {
                out.extend([middle, rim(k), rim(k + 1)]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use carsim_core::CarParams;
    use carsim_world::Pose3;

    fn car_at(x: f64, marks: [f64; 2]) -> CarView {
        let pose = Pose3::from_angles(Vector3::new(x, 0.0, 0.0), 0.0, 0.0, 0.0);
        CarView::new(&CarParams::boxster_s(), pose, [0.1, 0.2, 0.8], 0.0, x).marking(marks)
    }

    #[test]
    fn spinning_rear_tyres_smoke_the_puffs_rise_spread_and_clear() {
        let mut smoke = TyreSmoke::default();
        // Wheelspin: the rear pair, a puff each per 0.4 m rolled.
        for k in 0..5 {
            smoke.advance(&[car_at(0.5 * f64::from(k), [0.0, 0.7])], FRAME_TIME);
        }
        assert_eq!(smoke.len(), 10);
        let mut out = Vec::new();
        smoke.vertices(&Vector3::new(-10.0, 0.0, 3.0), &mut out);
        assert_eq!(out.len(), 10 * SEGMENTS * 3);
        // From behind the car, over the rear axle: x at most the axle's, a wheel's height up
        // at least.
        let axle = -0.5 * CarParams::boxster_s().body.wheelbase;
        assert!(
            out.iter()
                .all(|v| f64::from(v.position[0]) < 2.0 + axle + 1.5)
        );
        assert!(
            out.iter()
                .filter(|v| v.colour[0] > 0.0)
                .all(|v| v.position[2] > 0.3)
        );
        // Paused (no time passes): nothing ages and nothing new is given.
        smoke.advance(&[car_at(3.0, [0.0, 0.7])], 0.0);
        assert_eq!(smoke.len(), 10);
        // The tyres grip again: within LIFE every puff has cleared.
        for k in 0..50 {
            smoke.advance(&[car_at(3.0 + f64::from(k), [0.0, 0.0])], FRAME_TIME);
        }
        assert_eq!(smoke.len(), 0);
    }

    #[test]
    fn a_gentle_slide_marks_the_road_but_does_not_smoke() {
        let mut smoke = TyreSmoke::default();
        for k in 0..5 {
            smoke.advance(&[car_at(f64::from(k), [0.3, 0.3])], FRAME_TIME);
        }
        assert_eq!(smoke.len(), 0);
        for k in 0..5 {
            smoke.advance(&[car_at(f64::from(k), [1.0, 1.0])], FRAME_TIME);
        }
        assert_eq!(smoke.len(), 20, "all four tyres of a hard slide");
    }
}
