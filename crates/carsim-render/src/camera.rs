//! Cameras: a chase camera behind the player and a view of the whole track from above.

use carsim_world::walls::WallIndex;
use carsim_world::{Pose3, Track};
use nalgebra::{Matrix4, Perspective3, Point3, Vector3};

/// Which view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraKind {
    /// Behind and above the followed car.
    Chase,
    /// On the followed car's front bumper, looking ahead.
    Bumper,
    /// Straight down over the whole track.
    Top,
}

/// A camera ready to draw with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Where it is.
    pub eye: Vector3<f64>,
    /// Clip-from-world, with wgpu's 0..1 depth.
    pub view_proj: Matrix4<f64>,
    /// Fog density per metre (the view from above has none: it would wash out the track).
    pub fog: f64,
}

/// OpenGL-style clip depth (−1..1) to wgpu's (0..1).
fn depth_zero_to_one() -> Matrix4<f64> {
    Matrix4::new(
        1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0, 0.0, 1.0,
    )
}

fn look(
    eye: Vector3<f64>,
    target: Vector3<f64>,
    up: Vector3<f64>,
    aspect: f64,
    fovy: f64,
    (near, far): (f64, f64),
) -> Camera {
    let view = Matrix4::look_at_rh(&Point3::from(eye), &Point3::from(target), &up);
    let proj = Perspective3::new(aspect, fovy, near, far).to_homogeneous();
    Camera {
        eye,
        view_proj: depth_zero_to_one() * proj * view,
        fog: 0.0012,
    }
}

/// The chase camera for a car: 8.5 m behind and 3.2 m above, looking a little ahead.
/// `smoothed_heading` lets a moving camera lag the car's turns (the caller eases it).
pub fn chase(pose: &Pose3, smoothed_heading: f64, aspect: f64) -> Camera {
    let behind = Vector3::new(smoothed_heading.cos(), smoothed_heading.sin(), 0.0);
    let eye = pose.position - behind * 8.5 + Vector3::new(0.0, 0.0, 3.2);
    chase_from(eye, pose, smoothed_heading, aspect)
}

/// A chase camera at `eye`, looking a little ahead of the car at `pose`.
fn chase_from(eye: Vector3<f64>, pose: &Pose3, smoothed_heading: f64, aspect: f64) -> Camera {
    let behind = Vector3::new(smoothed_heading.cos(), smoothed_heading.sin(), 0.0);
    let target = pose.position + behind * 6.0 + Vector3::new(0.0, 0.0, 0.8);
    close_lens(eye, target, aspect)
}

/// The lens of the cameras that stay close to the car (chase, free): 55° tall, seeing from
/// 0.3 m to 3 km.
fn close_lens(eye: Vector3<f64>, target: Vector3<f64>, aspect: f64) -> Camera {
    look(
        eye,
        target,
        Vector3::z(),
        aspect,
        55_f64.to_radians(),
        (0.3, 3000.0),
    )
}

/// How near a wall the chase camera comes, m: its near plane (0.3 m) must not reach into it.
const WALL_CLEARANCE: f64 = 0.5;

/// The chase camera kept on the car's side of the walls: where a wall stands between the car
/// and the place behind it (after a crash, or with the car's back to a wall), the camera
/// comes forward to just in front of the wall, so it never looks at the car through one.
pub fn chase_inside(pose: &Pose3, smoothed_heading: f64, aspect: f64, walls: &WallIndex) -> Camera {
    let camera = chase(pose, smoothed_heading, aspect);
    // Level with the walls (half a metre up, lower than any), from the car toward the place
    // under the camera: a wall hit on the way means the camera would stand beyond it.
    let low = pose.position + Vector3::new(0.0, 0.0, 0.5);
    let across = Vector3::new(camera.eye.x - low.x, camera.eye.y - low.y, 0.0);
    let distance = across.norm();
    if distance < 1e-9 {
        return camera;
    }
    match walls.cast_ray(&low, &(across / distance), distance + WALL_CLEARANCE) {
        Some(hit) => {
            // Forward along the line from the car's roof to the camera, so the car stays in
            // view from the same angle, until the camera is this side of the wall.
            let roof = pose.position + Vector3::new(0.0, 0.0, 1.2);
            let share = ((hit - WALL_CLEARANCE) / distance).clamp(0.0, 1.0);
            chase_from(
                roof + (camera.eye - roof) * share,
                pose,
                smoothed_heading,
                aspect,
            )
        }
        None => camera,
    }
}

/// A car in the chase camera's way, as a box: its footprint's centre, forward axis, half
/// length and half width, and the height of its roof, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Occluder {
    /// The centre of its footprint.
    pub centre: Vector3<f64>,
    /// Its forward direction (horizontal unit vector).
    pub forward: Vector3<f64>,
    /// Half its length and half its width, m.
    pub half: (f64, f64),
    /// The height of its roof, m (world z).
    pub top: f64,
}

/// The most the chase camera rises to see over a car in its way, m.
const MAX_LIFT: f64 = 10.0;
/// A car this far beside the line of sight already lifts the camera a little, m, so that the
/// camera rises smoothly as a car moves into the way instead of jumping.
const SIGHT_MARGIN: f64 = 1.5;
/// Half the followed car's width, m: a car beside the line of sight by less still hides part
/// of it.
const FOLLOWED_HALF_WIDTH: f64 = 0.9;

/// [`chase_inside`], raised over the cars in `others` that would stand between the camera and
/// the followed car (in a pack, a car close behind hid the player from the chase camera): the
/// camera rises, still looking at the same point ahead, until the line from it to the middle
/// of the followed car's body passes over their roofs.
pub fn chase_clear(
    pose: &Pose3,
    smoothed_heading: f64,
    aspect: f64,
    walls: &WallIndex,
    others: &[Occluder],
) -> Camera {
    let camera = chase_inside(pose, smoothed_heading, aspect, walls);
    let lift = lift_over(camera.eye, pose, others);
    if lift <= 0.0 {
        return camera;
    }
    chase_from(
        camera.eye + Vector3::new(0.0, 0.0, lift),
        pose,
        smoothed_heading,
        aspect,
    )
}

/// How far a camera at `eye` must rise for its line of sight to the middle of the car at
/// `pose` (half a metre up, the middle of its body) to clear every occluder, m (0 where none is in the way; at most
/// [`MAX_LIFT`]).
fn lift_over(eye: Vector3<f64>, pose: &Pose3, others: &[Occluder]) -> f64 {
    let roof = pose.position + Vector3::new(0.0, 0.0, 0.5);
    let toward_eye = Vector3::new(eye.x - roof.x, eye.y - roof.y, 0.0);
    let reach = toward_eye.norm();
    if reach < 1.0 || eye.z <= roof.z {
        return 0.0;
    }
    let along = toward_eye / reach;
    let beside = Vector3::new(-along.y, along.x, 0.0);
    let mut lift: f64 = 0.0;
    for car in others {
        let side = Vector3::new(-car.forward.y, car.forward.x, 0.0);
        // Its footprint's corners, measured along the line of sight from the followed car
        // (t) and across it (s).
        let (mut t0, mut t1, mut s0, mut s1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (a, b) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            let corner = car.centre + car.forward * (a * car.half.0) + side * (b * car.half.1);
            let d = Vector3::new(corner.x - roof.x, corner.y - roof.y, 0.0);
            let (t, s) = (d.dot(&along), d.dot(&beside));
            (t0, t1, s0, s1) = (t0.min(t), t1.max(t), s0.min(s), s1.max(s));
        }
        // Only a car between the two hides anything: not one ahead of the followed car, nor
        // one behind the camera.
        if t1 <= 0.5 || t0 >= reach {
            continue;
        }
        let gap = if s0 > 0.0 {
            s0
        } else if s1 < 0.0 {
            -s1
        } else {
            0.0
        };
        let weight = (1.0 - (gap - FOLLOWED_HALF_WIDTH) / SIGHT_MARGIN).clamp(0.0, 1.0);
        if weight <= 0.0 {
            continue;
        }
        // The line rises from the followed car toward the camera, so its nearest point over
        // the other car (t0) decides: it must pass 0.2 m above that car's roof there.
        let near = t0.max(0.5);
        let needed = roof.z + (car.top + 0.2 - roof.z) * reach / near;
        lift = lift.max(weight * (needed - eye.z));
    }
    lift.clamp(0.0, MAX_LIFT)
}

/// The bumper camera: on the car's nose, a metre up, looking along its axes (the road's pitch
/// and roll included, as a driver sees them).
pub fn bumper(pose: &Pose3, aspect: f64) -> Camera {
    let [forward, _, up] = pose.axes;
    let eye = pose.position + forward * 1.6 + up * 1.0;
    look(
        eye,
        eye + forward * 30.0,
        up,
        aspect,
        60_f64.to_radians(),
        (0.1, 3000.0),
    )
}

/// A camera placed by the caller instead of one of the [`CameraKind`]s: a replay's free and
/// trackside cameras. Both look at the followed car.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shot {
    /// Circling the followed car: `yaw` rad round it from the chase camera's place behind
    /// it (positive: toward its left), `pitch` rad above the horizon, `distance` m from it.
    Around {
        /// Round the car from behind, rad.
        yaw: f64,
        /// Above the horizon, rad.
        pitch: f64,
        /// From the car, m.
        distance: f64,
    },
    /// Standing at `eye` beside the track, turned toward the car and zoomed so that the car
    /// fills about the same part of the frame near or far, as a television camera does.
    Trackside {
        /// Where the camera stands.
        eye: Vector3<f64>,
    },
}

/// The lowest and highest a free camera looks down on the car from, rad: from just above the
/// road to straight down (short of it, where "up" would be undefined).
pub const AROUND_PITCH: (f64, f64) = (0.03, 1.5);
/// The nearest and farthest a free camera stands from the car, m.
pub const AROUND_DISTANCE: (f64, f64) = (3.0, 80.0);

/// The free camera of [`Shot::Around`]: `smoothed_heading` is the chase camera's eased
/// heading, which yaw 0 stands behind.
pub fn around(
    pose: &Pose3,
    smoothed_heading: f64,
    (yaw, pitch, distance): (f64, f64, f64),
    aspect: f64,
) -> Camera {
    let pitch = pitch.clamp(AROUND_PITCH.0, AROUND_PITCH.1);
    let distance = distance.clamp(AROUND_DISTANCE.0, AROUND_DISTANCE.1);
    let target = pose.position + Vector3::new(0.0, 0.0, 0.8);
    // From the car toward the camera: behind it, turned by the yaw, raised by the pitch.
    let toward = smoothed_heading + std::f64::consts::PI + yaw;
    let flat = Vector3::new(toward.cos(), toward.sin(), 0.0) * pitch.cos();
    let eye = target + (flat + Vector3::new(0.0, 0.0, pitch.sin())) * distance;
    close_lens(eye, target, aspect)
}

/// How much of the frame's height a trackside camera gives the car's surroundings, m: the
/// zoom keeps this span at the car's distance in view, as a camera operator frames a car.
const TRACKSIDE_FRAMING: f64 = 14.0;

/// The trackside camera of [`Shot::Trackside`].
pub fn trackside(eye: Vector3<f64>, pose: &Pose3, aspect: f64) -> Camera {
    let target = pose.position + Vector3::new(0.0, 0.0, 0.8);
    let distance = (target - eye).norm().max(1.0);
    let fovy = (2.0 * (0.5 * TRACKSIDE_FRAMING / distance).atan())
        .clamp(4_f64.to_radians(), 60_f64.to_radians());
    look(eye, target, Vector3::z(), aspect, fovy, (0.5, 3000.0))
}

/// Half the side of the square around the followed car that the sun's shadow map covers, m:
/// the cars a chase camera shows near enough to see their shadows' shape.
pub(crate) const SUN_REACH: f64 = 30.0;

/// The sun's clip-from-world for the shadow map: an orthographic view along the light (toward
/// the sun, `light`) onto the square [`SUN_REACH`] around `centre`, its depth spanning 200 m
/// from 100 m sunward of it. The square is moved to whole texels of a map `texels` wide, so
/// that as the car moves its shadow's edges keep their pixels instead of crawling.
pub(crate) fn sun(centre: Vector3<f64>, light: [f32; 3], texels: u32) -> Matrix4<f64> {
    let toward = Vector3::new(
        f64::from(light[0]),
        f64::from(light[1]),
        f64::from(light[2]),
    )
    .normalize();
    let up = if toward.z.abs() > 0.99 {
        Vector3::y()
    } else {
        Vector3::z()
    };
    let right = toward.cross(&up).normalize();
    let above = right.cross(&toward);
    let texel = 2.0 * SUN_REACH / f64::from(texels.max(1));
    let snap = |v: f64| (v / texel).round() * texel - v;
    let centre = centre + right * snap(centre.dot(&right)) + above * snap(centre.dot(&above));
    let eye = centre + toward * 100.0;
    let view = Matrix4::look_at_rh(&Point3::from(eye), &Point3::from(centre), &up);
    let r = SUN_REACH;
    let proj = nalgebra::Orthographic3::new(-r, r, -r, r, 0.0, 200.0).to_homogeneous();
    depth_zero_to_one() * proj * view
}

/// How much of a colour the orbit camera's fog leaves at the track's centre: the chase
/// camera's density, seen from an orbit 0.4–3 km out, washed the menu's track into the sky.
pub(crate) const ORBIT_CLEARNESS: f64 = 0.8;

/// A camera circling the track, `angle` rad round its centre, looking down on it at 25°: the
/// menu's background. Its fog thins with its distance, so any track reads alike.
pub fn orbit(track: &Track, angle: f64, aspect: f64) -> Camera {
    let (lo, hi) = track.bounds();
    let centre = (lo + hi) * 0.5;
    let radius = 0.55 * (hi.x - lo.x).max(hi.y - lo.y) + 60.0;
    let eye = centre + Vector3::new(angle.cos() * radius, angle.sin() * radius, 0.45 * radius);
    let distance = (eye - centre).norm();
    let fog = -ORBIT_CLEARNESS.ln() / distance;
    // Far enough that the fog leaves 1 % of the ground there: no horizon line where the
    // drawing stops.
    let far = -(0.01_f64.ln()) / fog;
    let camera = look(
        eye,
        centre,
        Vector3::z(),
        aspect,
        50_f64.to_radians(),
        (1.0, far),
    );
    Camera { fog, ..camera }
}

/// The whole track from above, north up; with `room_for_hud`, in the part of the frame the HUD
/// leaves free.
pub fn top(track: &Track, aspect: f64, room_for_hud: bool) -> Camera {
    let (lo, hi) = track.bounds();
    let fovy = 50_f64.to_radians();
    let extent = top_extent(track, aspect, room_for_hud);
    let height = extent / (0.5 * fovy).tan();
    // The track's middle goes to the middle of the part of the frame the HUD leaves free.
    let (left, top) = free_part(aspect, room_for_hud);
    let middle = (lo + hi) * 0.5;
    let centre = Vector3::new(
        middle.x - left * extent * aspect,
        middle.y + top * extent,
        middle.z,
    );
    let eye = Vector3::new(centre.x, centre.y, hi.z + height);
    // Depth only has to span the track's heights, from a little above its highest point (cars
    // drawn large included) to just below the plain: with a near plane at 0.3 m a kilometre
    // up, 32-bit depth could not tell a shadow 3 cm above the road from the road.
    let depths = (height - 25.0, height + (hi.z - lo.z) + 10.0);
    Camera {
        fog: 0.0,
        ..look(
            eye,
            Vector3::new(centre.x, centre.y, centre.z),
            Vector3::y(),
            aspect,
            fovy,
            depths,
        )
    }
}

/// Half the height of the ground the top view shows, m: enough for the whole track and a
/// margin, with `room_for_hud` to fit in the part of the frame the HUD leaves free, so the HUD
/// never hides it.
pub fn top_extent(track: &Track, aspect: f64, room_for_hud: bool) -> f64 {
    let (lo, hi) = track.bounds();
    let (left, top) = free_part(aspect, room_for_hud);
    let half_x = 0.5 * (hi.x - lo.x) + 40.0;
    let half_y = 0.5 * (hi.y - lo.y) + 40.0;
    (half_x / (aspect * (1.0 - left))).max(half_y / (1.0 - top))
}

/// The fractions of the frame's width and height kept clear on the left and at the top.
fn free_part(aspect: f64, room_for_hud: bool) -> (f64, f64) {
    if room_for_hud {
        crate::hud::free_from_above(aspect)
    } else {
        (0.0, 0.0)
    }
}

impl CameraKind {
    /// Parses "chase", "bumper" or "top".
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "chase" => Some(CameraKind::Chase),
            "bumper" => Some(CameraKind::Bumper),
            "top" => Some(CameraKind::Top),
            _ => None,
        }
    }

    /// The next view in the order chase → bumper → top → chase (the C key).
    pub fn next(self) -> Self {
        match self {
            CameraKind::Chase => CameraKind::Bumper,
            CameraKind::Bumper => CameraKind::Top,
            CameraKind::Top => CameraKind::Chase,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_orbit_cameras_fog_leaves_the_same_share_at_the_centre_of_any_track() {
        for name in ["figure8", "hill", "silverstone"] {
            let track = carsim_world::bundled_track(name).unwrap();
            let (lo, hi) = track.bounds();
            let centre = (lo + hi) * 0.5;
            for angle in [0.0, 2.0] {
                let camera = orbit(&track, angle, 16.0 / 9.0);
                // The shader's fog: colour · e^(−density · distance).
                let left = (-camera.fog * (camera.eye - centre).norm()).exp();
                assert!((left - ORBIT_CLEARNESS).abs() < 1e-9, "{name}: {left}");
                // Thinner than the chase camera's, which is for hundreds of metres, not km.
                assert!(camera.fog < 0.0012, "{name}: {}", camera.fog);
            }
        }
    }
}
