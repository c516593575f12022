//! How steep a track's road gets, and the two checks that keep it drivable: no grade steeper
//! than any car can stand on (the track alone, when it is loaded), and none steeper than the
//! car racing on it can climb from rest or hold still on (the track and the car, when the car
//! is added). A car that stops, or is reset, on a steeper stretch would be stuck there.

use carsim_core::{CarParams, math, util::Short};

use crate::error::{TrackError, invalid};
use crate::track::Track;

/// The steepest stretch of road in one direction of travel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steepest {
    /// Its angle to the level, rad (positive).
    pub angle: f64,
    /// Where it is, m after the start line.
    pub distance: f64,
}

/// A track's steepest climb and steepest descent, in the direction of the race.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteepestGrades {
    /// The steepest uphill stretch.
    pub uphill: Steepest,
    /// The steepest downhill stretch.
    pub downhill: Steepest,
}

/// An angle as a driver reads it: degrees and percent grade.
fn angle_words(angle: f64) -> String {
    format!(
        "{:.1}° (a {:.0} % grade)",
        angle.to_degrees(),
        100.0 * math::tan(angle)
    )
}

impl Track {
    /// The steepest climb and descent along the centreline.
    pub fn steepest_grades(&self) -> SteepestGrades {
        let flat = Steepest {
            angle: 0.0,
            distance: 0.0,
        };
        let mut grades = SteepestGrades {
            uphill: flat,
            downhill: flat,
        };
        for sample in &self.samples {
            let (steepest, angle) = if sample.slope >= 0.0 {
                (&mut grades.uphill, sample.slope)
            } else {
                (&mut grades.downhill, -sample.slope)
            };
            if angle > steepest.angle {
                *steepest = Steepest {
                    angle,
                    distance: sample.distance,
                };
            }
        }
        grades
    }

    /// Refuses a road steeper than any car can stand on: tan θ above the surface friction
    /// (the same rule as for banking).
    pub(crate) fn check_grades(&self, origin: &str) -> Result<(), TrackError> {
        let most = math::atan(self.friction);
        let grades = self.steepest_grades();
        for (steepest, way) in [(grades.uphill, "rises"), (grades.downhill, "falls")] {
            if steepest.angle > most {
                return Err(invalid(
                    origin,
                    format!(
                        "the road {way} at {} {:.0} m after the start line, steeper than any car \
                         can stand on with friction {} (at most {}, where tan θ equals the \
                         friction); lower the elevations there or lengthen the slope",
                        angle_words(steepest.angle),
                        steepest.distance,
                        Short(self.friction),
                        angle_words(most),
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Whether a car with `params` can drive the whole lap: climb every uphill from rest and
    /// hold still on every downhill. The error says where, how steep, and the car's limit.
    pub(crate) fn check_drivable_by(&self, params: &CarParams) -> Result<(), String> {
        let limits = params.grade_limits(self.friction);
        let grades = self.steepest_grades();
        let checks = [
            (
                grades.uphill,
                limits.climb,
                "rises",
                "starts from rest uphill",
            ),
            (
                grades.downhill,
                limits.descent,
                "falls",
                "holds still downhill",
            ),
        ];
        for (steepest, most, way, what) in checks {
            if steepest.angle > most {
                return Err(format!(
                    "the {} cannot drive track \"{}\": the road {way} at {} {:.0} m after the \
                     start line, and this car {what} on at most {} with friction {}",
                    params.name,
                    self.name,
                    angle_words(steepest.angle),
                    steepest.distance,
                    angle_words(most),
                    Short(self.friction),
                ));
            }
        }
        Ok(())
    }
}
