//! Television-style cameras along a track: each stands beside the road, beyond the wall on
//! the outside of its stretch, and films a car from when it approaches until it has passed;
//! then the picture cuts to the next one down the road.

use carsim_world::Track;
use nalgebra::Vector3;

/// About how far apart the cameras stand along the lap, m.
pub const TRACKSIDE_SPACING: f64 = 150.0;
/// How far past its camera a car is followed before the picture cuts to the next, m.
const FOLLOWED_PAST: f64 = 30.0;
/// How far beyond the wall a camera stands, m, and how high above the road's edge.
const BEYOND_WALL: f64 = 4.0;
const HEIGHT: f64 = 5.0;
/// Over how much road either side of a camera the stretch's bend is judged, m.
const BEND_SPAN: f64 = 60.0;

/// The trackside cameras of a track.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackCameras {
    /// Each camera's distance along the lap, m (increasing), and where it stands.
    stations: Vec<(f64, Vector3<f64>)>,
    length: f64,
}

impl TrackCameras {
    /// Places the cameras of `track`: at least three, about [`TRACKSIDE_SPACING`] apart, each
    /// on the outside of its stretch's bend (where a car comes toward it), alternating sides
    /// on the straights.
    pub fn new(track: &Track) -> Self {
        let samples = track.samples();
        let length = track.length().max(1.0);
        let count = ((length / TRACKSIDE_SPACING).round() as usize).max(3);
        let spacing = length / count as f64;
        let mut stations = Vec::with_capacity(count);
        for k in 0..count {
            let distance = (k as f64 + 0.5) * spacing;
            let at = samples
                .partition_point(|s| s.distance < distance)
                .min(samples.len().saturating_sub(1));
            let Some(sample) = samples.get(at) else {
                break;
            };
            let bend: f64 = samples
                .iter()
                .filter(|s| (s.distance - distance).abs() < BEND_SPAN)
                .map(|s| s.curvature)
                .sum();
            // Curving left (positive) puts the outside on the right (−1).
            let side = if bend.abs() > 1e-3 {
                -bend.signum()
            } else if k % 2 == 0 {
                1.0
            } else {
                -1.0
            };
            let eye = sample.beyond_wall(side, BEYOND_WALL, 0.0) + Vector3::new(0.0, 0.0, HEIGHT);
            stations.push((distance, eye));
        }
        TrackCameras { stations, length }
    }

    /// How many cameras there are.
    pub fn len(&self) -> usize {
        self.stations.len()
    }

    /// Whether there are none (a track without samples).
    pub fn is_empty(&self) -> bool {
        self.stations.is_empty()
    }

    /// The camera filming a car `distance` m along the lap: its number and where it stands.
    /// It is the first one the car has not yet passed by 30 m.
    pub fn filming(&self, distance: f64) -> Option<(usize, Vector3<f64>)> {
        let d = distance.rem_euclid(self.length);
        let k = self
            .stations
            .iter()
            .position(|(at, _)| at + FOLLOWED_PAST >= d)
            .unwrap_or(0);
        self.stations.get(k).map(|&(_, eye)| (k, eye))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cameras_stand_off_the_road_and_cut_to_the_next_as_the_car_passes() {
        let track = carsim_world::bundled_track("silverstone").unwrap();
        let cameras = TrackCameras::new(&track);
        let expected = (track.length() / TRACKSIDE_SPACING).round() as usize;
        assert_eq!(cameras.len(), expected);
        // Every camera stands beyond the road: farther from the centre line's nearest sample
        // than half the road's width and the run-off there.
        for &(at, eye) in &cameras.stations {
            let nearest = track
                .samples()
                .iter()
                .min_by(|a, b| {
                    let da = (a.position.xy() - eye.xy()).norm();
                    let db = (b.position.xy() - eye.xy()).norm();
                    da.total_cmp(&db)
                })
                .unwrap();
            let off = (nearest.position.xy() - eye.xy()).norm();
            assert!(
                off > 0.5 * nearest.width + 3.0,
                "camera at {at:.0} m: {off:.1} m"
            );
            assert!(eye.z > nearest.position.z + 3.0);
        }
        // Along the lap the camera changes only forward, one at a time, and wraps at the line.
        let mut last = cameras.filming(0.0).unwrap().0;
        let mut cuts = 0;
        let mut d = 0.0;
        while d < track.length() {
            let (k, _) = cameras.filming(d).unwrap();
            if k != last {
                assert_eq!(k, (last + 1) % cameras.len(), "at {d:.0} m");
                cuts += 1;
                last = k;
            }
            d += 1.0;
        }
        // The last cut, across the line, is back to the first camera.
        assert_eq!(cuts, cameras.len());
        assert_eq!(cameras.filming(track.length() + 1.0).unwrap().0, 0);
        // A car 20 m past a camera is still filmed by it; 40 m past, by the next.
        let (first, _) = cameras.stations[1];
        assert_eq!(cameras.filming(first + 20.0).unwrap().0, 1);
        assert_eq!(cameras.filming(first + 40.0).unwrap().0, 2);
    }
}
