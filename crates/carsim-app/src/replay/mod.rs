//! Recordings played back: [`ReplayScene`] turns a recording into what a frame shows at any
//! step (the cars, the HUD of any car, the standings, what the mixer hears), and [`Theatre`]
//! is the window's replay player built on it (play, pause, speed, scrub, frame steps, the car
//! followed, and the chase, bumper, top, free and trackside cameras). `carsim render` draws
//! its frames from the same scene and cameras.

mod scene;
mod theatre;

pub use scene::{ReplayError, ReplayScene, Standing, car_sound, pose};
pub use theatre::{SCRUB_SECONDS, SPEEDS, Theatre, TheatreCamera, TheatreCommand, TheatreFrame};
