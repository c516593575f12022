//! The replay theatre's controls, with no window: the playhead (play, pause, speed, scrub,
//! frame steps), the car followed and the camera, and what a frame shows.

use carsim_render::{CameraKind, CarView, Shot, TrackCameras, cameras};

use super::scene::{ReplayScene, pose};

/// The speeds a replay plays at, × real time.
pub const SPEEDS: [f64; 4] = [0.5, 1.0, 2.0, 4.0];

/// How far the arrow keys scrub, s of race time.
pub const SCRUB_SECONDS: f64 = 5.0;

/// A theatre camera.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TheatreCamera {
    /// Behind the followed car, as in the game.
    Chase,
    /// On its bumper.
    Bumper,
    /// The whole track from above.
    Top,
    /// Free, circling the followed car (the viewer turns, tilts and zooms it).
    Free,
    /// Television cameras beside the track, cutting from one to the next as the car passes.
    Trackside,
}

impl TheatreCamera {
    /// All of them, in the order the camera key steps through.
    pub const ALL: [TheatreCamera; 5] = [
        TheatreCamera::Chase,
        TheatreCamera::Bumper,
        TheatreCamera::Top,
        TheatreCamera::Free,
        TheatreCamera::Trackside,
    ];

    /// Its name, as the theatre shows it.
    pub fn name(self) -> &'static str {
        match self {
            TheatreCamera::Chase => "chase",
            TheatreCamera::Bumper => "bumper",
            TheatreCamera::Top => "top",
            TheatreCamera::Free => "free",
            TheatreCamera::Trackside => "trackside",
        }
    }

    /// The next in [`TheatreCamera::ALL`], round to the first.
    pub fn next(self) -> Self {
        let k = Self::ALL.iter().position(|&c| c == self).unwrap_or(0);
        Self::ALL[(k + 1) % Self::ALL.len()]
    }
}

/// What a viewer asks of the theatre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TheatreCommand {
    /// Play, or pause.
    PlayPause,
    /// Jump by this many seconds of race time (negative: back).
    Scrub(f64),
    /// Jump to this share of the recording, 0 (its start, the countdown) to 1 (its end).
    SeekShare(f64),
    /// Pause and show the next (+1) or previous (−1) step.
    Step(i32),
    /// The next speed up (+1) or down (−1).
    Speed(i32),
    /// The next camera.
    Camera,
    /// Follow the next car (+1) or the previous (−1).
    Follow(i32),
    /// Turn the free camera round the car and tilt it, rad.
    Turn(f64, f64),
    /// Bring the free camera nearer (below 1) or farther (above 1), by this factor.
    Zoom(f64),
}

/// The chase camera's heading lags the car's with this time constant, s (as in the game).
const CAMERA_LAG: f64 = 0.4;

/// The replay theatre: a recording, where it plays, and how it is watched.
pub struct Theatre {
    scene: ReplayScene,
    /// The playhead, s after GO (negative in the countdown).
    time: f64,
    speed: usize,
    paused: bool,
    followed: usize,
    camera: TheatreCamera,
    /// The free camera's turn from behind the car, tilt and distance.
    free: (f64, f64, f64),
    trackside: TrackCameras,
    /// The chase camera's eased heading; `None` after a jump, when it starts behind the car.
    heading: Option<f64>,
    /// The playhead at the last frame drawn, whose events have been heard.
    heard_to: f64,
    /// Whether the playhead jumped since the last frame (then nothing between is heard, and
    /// the picture starts afresh: no motion blur, skid marks or smoke from the moment left).
    jumped: bool,
    /// Whether the picture cut to another camera or car since the last frame (no motion blur
    /// across it).
    cut: bool,
    /// The trackside camera that filmed the last frame.
    filming: Option<usize>,
}

impl Theatre {
    /// The theatre at the start of `scene` (its countdown, if recorded), playing at 1×,
    /// following the player's car in the chase camera.
    pub fn new(scene: ReplayScene) -> Self {
        let trackside = TrackCameras::new(scene.statics().track());
        let start = -scene.countdown();
        Theatre {
            scene,
            time: start,
            speed: 1,
            paused: false,
            followed: 0,
            camera: TheatreCamera::Chase,
            free: (0.6, 0.35, 12.0),
            trackside,
            heading: None,
            heard_to: start,
            jumped: true,
            cut: true,
            filming: None,
        }
    }

    /// The recording shown.
    pub fn scene(&self) -> &ReplayScene {
        &self.scene
    }

    /// The playhead, s after GO.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Where the recording starts and ends, s after GO.
    pub fn span(&self) -> (f64, f64) {
        (-self.scene.countdown(), self.last_time())
    }

    fn last_time(&self) -> f64 {
        self.scene.time_of(self.scene.steps() - 1)
    }

    /// The speed, × real time.
    pub fn speed(&self) -> f64 {
        SPEEDS[self.speed]
    }

    /// Whether it is paused (it pauses itself at the end).
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Whether the playhead is at the recording's end.
    pub fn at_end(&self) -> bool {
        self.time >= self.last_time()
    }

    /// The car followed.
    pub fn followed(&self) -> usize {
        self.followed
    }

    /// Follows car `car` (its place in the recording, 0 the first), as a cut; false, and the
    /// same car followed, where the recording has no such car.
    pub fn follow(&mut self, car: usize) -> bool {
        if car >= self.scene.cars() {
            return false;
        }
        if car != self.followed {
            self.followed = car;
            self.heading = None;
            self.cut = true;
        }
        true
    }

    /// The camera.
    pub fn camera(&self) -> TheatreCamera {
        self.camera
    }

    /// The step shown (an index into the recorded states).
    pub fn step(&self) -> usize {
        self.scene.step_at(self.time)
    }

    /// The recorded step number shown (1 after the first physics step).
    pub fn recorded_step(&self) -> u64 {
        self.scene.state(0, self.step()).step
    }

    /// Moves the playhead on by `elapsed` s of real time at the speed, unless paused; at the
    /// end it stops and pauses.
    pub fn advance(&mut self, elapsed: f64) {
        if self.paused {
            return;
        }
        self.time += elapsed * self.speed();
        if self.time >= self.last_time() {
            self.time = self.last_time();
            self.paused = true;
        }
    }

    /// Chooses the camera.
    pub fn set_camera(&mut self, camera: TheatreCamera) {
        if camera != self.camera {
            self.camera = camera;
            self.cut = true;
        }
    }

    /// Moves the playhead to `time` s after GO as playing does, not as a jump: the chase
    /// camera keeps easing and the events passed are heard (a video's frames).
    pub fn play_to(&mut self, time: f64) {
        let (start, end) = self.span();
        self.time = time.clamp(start, end);
    }

    fn jump_to(&mut self, time: f64) {
        let (start, end) = self.span();
        self.time = time.clamp(start, end);
        // Nothing the playhead jumped over is heard.
        self.heard_to = self.time;
        self.jumped = true;
        self.heading = None;
    }

    /// Does what the viewer asked.
    pub fn command(&mut self, command: TheatreCommand) {
        match command {
            TheatreCommand::PlayPause => {
                // Play at the end starts again from the beginning, as a player does.
                if self.paused && self.at_end() {
                    self.jump_to(self.span().0);
                }
                self.paused = !self.paused;
            }
            TheatreCommand::Scrub(by) => self.jump_to(self.time + by),
            TheatreCommand::SeekShare(share) => {
                let (start, end) = self.span();
                self.jump_to(start + share.clamp(0.0, 1.0) * (end - start));
            }
            TheatreCommand::Step(by) => {
                self.paused = true;
                let step = self.step() as i64 + i64::from(by);
                let last = self.scene.steps() as i64 - 1;
                let step = step.clamp(0, last) as usize;
                // Before GO a step back from the first goes into the countdown.
                let time = if by < 0 && self.step() == 0 {
                    self.time - self.scene.dt()
                } else {
                    self.scene.time_of(step)
                };
                self.jump_to(time);
            }
            TheatreCommand::Speed(by) => {
                let k = self.speed as i64 + i64::from(by);
                self.speed = k.clamp(0, SPEEDS.len() as i64 - 1) as usize;
            }
            TheatreCommand::Camera => self.set_camera(self.camera.next()),
            TheatreCommand::Follow(by) => {
                let n = self.scene.cars() as i64;
                self.followed = (self.followed as i64 + i64::from(by)).rem_euclid(n) as usize;
                self.heading = None;
                self.cut = true;
            }
            TheatreCommand::Turn(yaw, pitch) => {
                let (lo, hi) = cameras::AROUND_PITCH;
                self.free.0 = (self.free.0 + yaw).rem_euclid(std::f64::consts::TAU);
                self.free.1 = (self.free.1 + pitch).clamp(lo, hi);
            }
            TheatreCommand::Zoom(factor) => {
                let (lo, hi) = cameras::AROUND_DISTANCE;
                if factor.is_finite() && factor > 0.0 {
                    self.free.2 = (self.free.2 * factor).clamp(lo, hi);
                }
            }
        }
    }

    /// What the next frame shows, `elapsed` s of real time after the last: the cars, the
    /// camera (a kind and, for the free and trackside cameras, the shot placed instead), the
    /// followed car's pose and the chase camera's eased heading, and whether the picture cut
    /// (a jump, another camera or car, a trackside camera's cut), so that no motion blur
    /// smears across it.
    pub fn frame(&mut self, elapsed: f64) -> TheatreFrame {
        let step = self.step();
        let followed = self.scene.state(self.followed, step);
        let car_pose = pose(followed);
        let eased = match self.heading {
            Some(h) => {
                let turn = (car_pose.heading - h + std::f64::consts::PI)
                    .rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                // Race time passed: none while paused, so the picture stands still.
                let passed = if self.paused {
                    0.0
                } else {
                    elapsed.max(0.0) * self.speed()
                };
                h + turn * (1.0 - (-passed / CAMERA_LAG).exp())
            }
            None => car_pose.heading,
        };
        self.heading = Some(eased);
        let filming = match self.camera {
            TheatreCamera::Trackside => self.trackside.filming(followed.distance),
            _ => None,
        };
        // A trackside camera's cut is a cut: no blur across it.
        if filming.map(|c| c.0) != self.filming {
            self.cut = true;
        }
        self.filming = filming.map(|c| c.0);
        let (camera, shot) = match self.camera {
            TheatreCamera::Chase => (CameraKind::Chase, None),
            TheatreCamera::Bumper => (CameraKind::Bumper, None),
            TheatreCamera::Top => (CameraKind::Top, None),
            TheatreCamera::Free => {
                let (yaw, pitch, distance) = self.free;
                (
                    CameraKind::Chase,
                    Some(Shot::Around {
                        yaw,
                        pitch,
                        distance,
                    }),
                )
            }
            TheatreCamera::Trackside => (
                CameraKind::Chase,
                filming.map(|(_, eye)| Shot::Trackside { eye }),
            ),
        };
        TheatreFrame {
            cars: self.scene.views(step),
            camera,
            shot,
            follow: (car_pose, eased),
            trackside: self.filming,
            jumped: std::mem::take(&mut self.jumped),
            cut: std::mem::take(&mut self.cut),
        }
    }

    /// The events the playhead passed since the last call (none after a jump, or going
    /// backward): the gear changes and crashes to hear.
    pub fn take_events(&mut self) -> Vec<carsim_telemetry::EventMessage> {
        let (from, to) = (self.heard_to, self.time);
        self.heard_to = self.time;
        if to <= from {
            return Vec::new();
        }
        self.scene.events_between(from, to).cloned().collect()
    }
}

/// What a frame of the theatre shows.
pub struct TheatreFrame {
    /// The cars.
    pub cars: Vec<CarView>,
    /// The camera's kind.
    pub camera: CameraKind,
    /// The free or trackside camera placed instead of the kind.
    pub shot: Option<Shot>,
    /// The followed car's pose and the chase camera's eased heading, rad.
    pub follow: (carsim_world::Pose3, f64),
    /// Which trackside camera films, with that camera.
    pub trackside: Option<usize>,
    /// Whether the playhead jumped since the last frame (a scrub): skid marks, smoke and
    /// motion blur belong to the moment left.
    pub jumped: bool,
    /// Whether the picture cut since the last frame (another camera or car, a trackside
    /// camera's cut): no motion blur across it.
    pub cut: bool,
}

#[cfg(test)]
#[path = "theatre_tests.rs"]
mod tests;
