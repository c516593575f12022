//! Skid marks: dark strips a tyre wide that the renderer lays on the road behind each wheel
//! while its tyre slides (the car slides sideways: all four wheels) or spins (wheelspin: the
//! driven rear pair), fading as newer ones are laid. They are drawn with the cars' blob
//! shadows (black, blended by the strength each vertex carries), so they cost one more run of
//! a pipeline that is drawn anyway.

use std::collections::VecDeque;

use nalgebra::Vector3;

use crate::scene::{CarView, Vertex};

/// How much of the road's light a fresh mark of full strength takes.
const MARK_ALPHA: f32 = 0.6;
/// A tyre's width, m.
const TYRE_WIDTH: f64 = 0.22;
/// Marks kept: as a new one is laid past this many, the oldest (faded out by then) goes.
/// A segment is a frame's travel or more, so four sliding tyres leave about 400 m of marks.
pub(crate) const MAX_MARKS: usize = 4096;
/// Height over the road, m: above it for the depth test, below the shadows (3 cm).
const LIFT: f64 = 0.02;
/// A wheel lays its next mark once it has rolled this far from the last one's end, m.
const MIN_STEP: f64 = 0.3;
/// A wheel further than this from the last mark's end jumped (a reset onto the road, a cut in
/// a video): it starts a new line instead of painting across, m.
const MAX_STEP: f64 = 8.0;

/// Sideways speed at which a slide starts to mark the road, m/s, and at which its marks are
/// at full strength: below it the tyres are working, not sliding.
const SLIDE_MARKS: (f64, f64) = (1.0, 3.0);
/// Strength of the rear tyres' marks when they spin.
const WHEELSPIN_MARK: f64 = 0.7;

/// How strongly a car's front and rear tyres mark the road (0 none, 1 full), from what its
/// state says: `lateral_slip` (its sideways speed, m/s) past 1 m/s for all four (full strength
/// from 3 m/s), `wheelspin` for the rear pair (0.7); an airborne car marks nothing.
pub fn tyre_marks(lateral_slip: f64, wheelspin: bool, grounded: bool) -> [f64; 2] {
    if !grounded || !lateral_slip.is_finite() {
        return [0.0; 2];
    }
    let (start, full) = SLIDE_MARKS;
    let slide = ((lateral_slip.abs() - start) / (full - start)).clamp(0.0, 1.0);
    let spin = if wheelspin { WHEELSPIN_MARK } else { 0.0 };
    [slide, slide.max(spin)]
}

/// One segment of a mark: a quad on the road and how strong it was laid.
#[derive(Debug, Clone, Copy)]
struct Mark {
    corners: [Vector3<f64>; 4],
    strength: f32,
}

/// The marks laid so far and where each wheel's line ends.
#[derive(Debug, Default)]
pub(crate) struct SkidMarks {
    /// Oldest first.
    marks: VecDeque<Mark>,
    /// Per car (in the order the views list them), per wheel: where its line ends, if it is
    /// marking.
    ends: Vec<[Option<Vector3<f64>>; 4]>,
}

impl SkidMarks {
    /// Lays what the cars' tyres mark since the last call.
    pub(crate) fn lay(&mut self, cars: &[CarView]) {
        self.ends.resize(cars.len(), [None; 4]);
        for (car, ends) in cars.iter().zip(&mut self.ends) {
            let up = car.pose.axes[2];
            for ((contact, strength), end) in car.wheels_at(LIFT).into_iter().zip(ends.iter_mut()) {
                // NaN marks nothing, as 0 does.
                if strength.is_nan() || strength <= 0.0 {
                    *end = None;
                    continue;
                }
                let Some(from) = *end else {
                    *end = Some(contact);
                    continue;
                };
                let along = contact - from;
                let step = along.norm();
                if step > MAX_STEP {
                    *end = Some(contact);
                } else if step >= MIN_STEP {
                    let across = up.cross(&along).normalize() * (0.5 * TYRE_WIDTH);
                    self.marks.push_back(Mark {
                        corners: [
                            from + across,
                            from - across,
                            contact - across,
                            contact + across,
                        ],
                        strength: strength.min(1.0) as f32,
                    });
                    *end = Some(contact);
                }
            }
        }
        while self.marks.len() > MAX_MARKS {
            self.marks.pop_front();
        }
    }

    /// Ends every line: the next marks start afresh (after a cut, where the cars' motion since
    /// the last frame is not motion).
    pub(crate) fn break_lines(&mut self) {
        self.ends.clear();
    }

    /// Removes every mark (a replay that jumped: the marks laid belong to another moment).
    pub(crate) fn clear(&mut self) {
        self.marks.clear();
        self.ends.clear();
    }

    /// How many segments are kept.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.marks.len()
    }

    /// The marks' triangles, for the shadows' pipeline: the newest quarter at full strength,
    /// older ones fading to nothing as they near the oldest kept.
    pub(crate) fn vertices(&self, out: &mut Vec<Vertex>) {
        let newest = self.marks.len();
        for (k, mark) in self.marks.iter().enumerate() {
            let age = (newest - 1 - k) as f32 / MAX_MARKS as f32;
            let fade = ((1.0 - age) / 0.75).clamp(0.0, 1.0);
            let alpha = MARK_ALPHA * mark.strength * fade;
            let [a, b, c, d] = mark.corners.map(|p| {
                let p = p.map(|v| v as f32);
                Vertex {
                    position: p.into(),
                    normal: [0.0, 0.0, 1.0],
                    colour: [alpha, 0.0, 0.0],
                    previous: p.into(),
                    surface: 0.0,
                }
            });
            out.extend([a, b, c, a, c, d]);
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
        let mut car = CarView::new(&CarParams::boxster_s(), pose, [0.1, 0.2, 0.8], 0.0, x);
        car.tyre_marks = marks;
        car
    }

    #[test]
    fn sliding_tyres_lay_a_line_each_and_a_jump_or_a_stop_breaks_it() {
        let mut marks = SkidMarks::default();
        // Four frames 1 m apart sliding: three segments for each of the four wheels.
        for k in 0..4 {
            marks.lay(&[car_at(f64::from(k), [1.0, 1.0])]);
        }
        assert_eq!(marks.len(), 12);
        let mut out = Vec::new();
        marks.vertices(&mut out);
        assert_eq!(out.len(), 12 * 6);
        // Each lies on the road under a wheel, a tyre wide, 2 cm up.
        let params = CarParams::boxster_s();
        for v in &out {
            let y = f64::from(v.position[1]).abs();
            let from_wheel = (y - 0.5 * params.body.track_width).abs();
            assert!(from_wheel <= 0.5 * TYRE_WIDTH + 1e-6, "{y}");
            assert!((f64::from(v.position[2]) - LIFT).abs() < 1e-6);
        }
        // The car jumps 20 m on: nothing is painted across the gap.
        marks.lay(&[car_at(24.0, [1.0, 1.0])]);
        assert_eq!(marks.len(), 12);
        // It grips again, rolls on and slides: the new line starts where it slid again.
        marks.lay(&[car_at(25.0, [0.0, 0.0])]);
        marks.lay(&[car_at(26.0, [1.0, 1.0])]);
        assert_eq!(marks.len(), 12);
        marks.lay(&[car_at(27.0, [1.0, 1.0])]);
        assert_eq!(marks.len(), 16);
        // Wheelspin marks the rear pair only.
        let mut spin = SkidMarks::default();
        spin.lay(&[car_at(0.0, tyre_marks(0.0, true, true))]);
        spin.lay(&[car_at(1.0, tyre_marks(0.0, true, true))]);
        assert_eq!(spin.len(), 2);
    }

    #[test]
    fn old_marks_fade_and_go() {
        let mut marks = SkidMarks::default();
        for k in 0..(MAX_MARKS / 4 + 100) {
            marks.lay(&[car_at(k as f64, [1.0, 1.0])]);
        }
        assert_eq!(marks.len(), MAX_MARKS, "the oldest went");
        let mut out = Vec::new();
        marks.vertices(&mut out);
        let (oldest, newest) = (out[0].colour[0], out[out.len() - 1].colour[0]);
        assert!((newest - MARK_ALPHA).abs() < 1e-6, "{newest}");
        assert!(oldest < 0.01 * MARK_ALPHA, "{oldest}");
    }

    #[test]
    fn only_a_real_slide_or_wheelspin_marks_the_road() {
        assert_eq!(tyre_marks(0.5, false, true), [0.0, 0.0], "cornering grip");
        assert_eq!(tyre_marks(-2.0, false, true), [0.5, 0.5]);
        assert_eq!(tyre_marks(5.0, false, true), [1.0, 1.0]);
        assert_eq!(tyre_marks(0.0, true, true), [0.0, WHEELSPIN_MARK]);
        assert_eq!(tyre_marks(5.0, true, false), [0.0, 0.0], "in the air");
        assert_eq!(tyre_marks(f64::NAN, false, true), [0.0, 0.0]);
    }
}
