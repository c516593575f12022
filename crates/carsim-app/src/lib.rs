//! # carsim-app
//!
//! `carsim play`: the game in a window. A person races the AI or drives a time trial with the
//! keyboard or a gamepad, on the same deterministic physics as the headless runs: the player's
//! car is driven through the race's external-driver API from a fixed-step clock, and the
//! renderer draws the poses interpolated between the last two steps, so the physics is the
//! one a headless run of the same inputs gives (every session is recorded, and
//! `carsim replay FILE --verify` checks it bit for bit).
//!
//! * [`game`]: the state machine (menus, countdown, racing, pause, results), no window needed;
//! * [`input`]: keys and gamepad buttons to controls and commands;
//! * [`replay`]: recordings played back (the replay theatre, and what `carsim render` draws);
//! * [`pad`]: the gamepads, read from the Linux kernel's evdev devices (the `evdev` crate;
//!   [`pad::decode`] is what their bytes and bits mean, without I/O);
//! * `session`: a race or trial being played (stepping, recording, records and ghosts);
//! * `window`: winit, wgpu (carsim-render draws into the surface), egui, the pads, the sound.
// Off the physics step path (the drawing's easing and the menus): the platform's functions are
// fine here.
#![allow(clippy::disallowed_methods)]

mod frame_times;
pub mod game;
pub mod input;
pub mod pad;
mod quality;
pub mod replay;
mod session;
mod settings;
mod sound;
mod theatre_ui;
mod ui;
mod window;

use std::path::PathBuf;
use std::sync::Arc;

pub use frame_times::FrameTimeSummary;
pub use quality::{LEVELS, Quality, QualityController, QualityLevel};
pub use session::{
    MAX_STEPS_PER_FRAME, Mode, Popup, Session, SessionReport, Setup, Storage, TrackChoice, lap_time,
};
pub use settings::Settings;

/// Why the game could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum AppError {
    /// No display to open a window on.
    #[error(
        "carsim play needs a display, and none was found ({0}); `carsim race` and `carsim trial` \
         drive the same physics headless"
    )]
    NoDisplay(String),
    /// The window could not be opened or drawn into.
    #[error("the window failed: {0}")]
    Window(String),
    /// No graphics adapter or device.
    #[error(transparent)]
    Render(#[from] carsim_render::RenderError),
    /// A track would not load.
    #[error(transparent)]
    Track(#[from] carsim_world::TrackError),
    /// A race could not be set up.
    #[error(transparent)]
    Race(#[from] carsim_race::RaceError),
    /// The fixed-step clock refused the step.
    #[error(transparent)]
    Clock(#[from] carsim_world::StepError),
    /// A recording could not be started.
    #[error(transparent)]
    Recording(#[from] carsim_telemetry::TelemetryError),
    /// A recording could not be replayed.
    #[error(transparent)]
    Replay(#[from] replay::ReplayError),
    /// A file or folder could not be made.
    #[error("{0}: {1}")]
    Io(String, #[source] std::io::Error),
}

/// How `carsim play` starts.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayOptions {
    /// The track to start on (a bundled name or a file).
    pub track: Option<String>,
    /// Start this mode at once instead of the main menu.
    pub mode: Option<Mode>,
    /// Laps of a race.
    pub laps: u32,
    /// Opponents of a race.
    pub opponents: usize,
    /// Rubber-banding.
    pub rubber_band: bool,
    /// Window size, pixels.
    pub size: (u32, u32),
    /// Full screen.
    pub fullscreen: bool,
    /// Record sessions (when the settings also say so).
    pub record: bool,
    /// The records file (trials); the data directory's by default.
    pub records: Option<PathBuf>,
    /// Where recordings go; the data directory's by default.
    pub recordings: Option<PathBuf>,
    /// The settings file; the data directory's by default (`None` with `no_settings`).
    pub settings: Option<PathBuf>,
    /// Do not read or write a settings file.
    pub no_settings: bool,
    /// Serve each session live on the Foxglove WebSocket protocol on 127.0.0.1 at this port.
    pub live: Option<u16>,
    /// Blur what moves on screen, as a camera's shutter does (on by default).
    pub motion_blur: bool,
    /// The picture's quality; the settings' choice (auto by default) when `None`.
    pub quality: Option<Quality>,
    /// A benchmark: the autopilot drives the player for this many seconds of racing, without
    /// vsync, then the game ends.
    pub autodrive: Option<f64>,
    /// Open this recording in the replay theatre instead of the main menu.
    pub replay: Option<PathBuf>,
    /// The car model for this run, instead of the settings' (`--model`).
    pub model: Option<carsim_core::CarModel>,
}

impl Default for PlayOptions {
    fn default() -> Self {
        PlayOptions {
            track: None,
            mode: None,
            laps: 3,
            opponents: 3,
            rubber_band: true,
            size: (1280, 720),
            fullscreen: false,
            record: true,
            records: None,
            recordings: None,
            settings: None,
            no_settings: false,
            live: None,
            motion_blur: true,
            quality: None,
            autodrive: None,
            replay: None,
            model: None,
        }
    }
}

/// What a game did, for the report at its end.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlayReport {
    /// Frames drawn.
    pub frames: u64,
    /// Frames drawn while racing, and their mean rate.
    pub racing_frames: u64,
    /// Mean frames per second while racing.
    pub racing_fps: f64,
    /// How long the frames took while racing: median, 95th and 99th percentiles, the longest.
    pub racing_frame_times: Option<FrameTimeSummary>,
    /// The adapter drawing.
    pub adapter: Option<String>,
    /// The quality chosen: "auto", "high" or "low".
    pub quality: String,
    /// The render scale at the end: the share of the window's width and height the scene was
    /// drawn at.
    pub render_scale: f64,
    /// The lowest render scale drawn at.
    pub lowest_render_scale: f64,
    /// Whether the motion blur was on at the end (the player's choice, and the quality's).
    pub motion_blur: bool,
    /// Whether the cars cast shadows from the sun at the end (the quality's choice).
    pub sun_shadows: bool,
    /// Whether the ground was textured at the end (the quality's choice).
    pub ground_texture: bool,
    /// Whether sound reached a device.
    pub audible: bool,
    /// The sessions played.
    pub sessions: Vec<SessionReport>,
    /// What was said about missing devices and unsaved files.
    pub notices: Vec<String>,
    /// Where the last recording watched in the replay theatre was left.
    pub replay: Option<ReplayReport>,
}

/// Where a recording watched in the replay theatre was left when it closed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ReplayReport {
    /// The playhead, s after GO.
    pub time: f64,
    /// The recorded step shown (1 after the first physics step).
    pub step: u64,
    /// Whether it was paused.
    pub paused: bool,
    /// The speed, × real time.
    pub speed: f64,
    /// The camera.
    pub camera: String,
    /// The car followed (0 the player's).
    pub followed: usize,
    /// Whether the playhead was at the recording's end.
    pub at_end: bool,
    /// What the recording lost, when it was cut off.
    pub cut_off: Option<String>,
}

impl ReplayReport {
    fn of(theatre: &replay::Theatre) -> Self {
        ReplayReport {
            time: theatre.time(),
            step: theatre.recorded_step(),
            paused: theatre.paused(),
            speed: theatre.speed(),
            camera: theatre.camera().name().to_owned(),
            followed: theatre.followed(),
            at_end: theatre.at_end(),
            cut_off: theatre.scene().cut_off().map(str::to_owned),
        }
    }
}

/// Opens the window and plays until the player quits.
///
/// # Errors
/// [`AppError::NoDisplay`] without a display, [`AppError::Render`] without a graphics
/// adapter, and a track or race that cannot be set up.
pub fn run(options: PlayOptions) -> Result<PlayReport, AppError> {
    let data = dirs::data_dir().map(|d| d.join("carsim"));
    let settings_path = if options.no_settings {
        None
    } else {
        options
            .settings
            .clone()
            .or_else(|| data.as_ref().map(|d| d.join("settings.json")))
    };
    let (settings, warning) = window::load_settings(settings_path.as_deref());
    if let Some(w) = warning {
        eprintln!("carsim play: {w}");
    }
    // A recording to watch is read before the window opens: a file that is not one is said
    // at once, display or not.
    let replay = match &options.replay {
        Some(path) => Some((replay::ReplayScene::open(path)?, path.clone())),
        None => None,
    };
    // After the settings, so that what is wrong with the files given is said in any case.
    let event_loop = winit::event_loop::EventLoop::new()
        .map_err(|e| AppError::NoDisplay(without_source_location(&e.to_string())))?;
    let mut tracks: Vec<String> = carsim_world::bundled_names().map(str::to_owned).collect();
    let first = options
        .track
        .clone()
        .unwrap_or_else(|| carsim_world::DEFAULT_TRACK.to_owned());
    if !tracks.contains(&first) {
        tracks.insert(0, first.clone());
    }
    let replays = options
        .recordings
        .clone()
        .or_else(|| data.as_ref().map(|d| d.join("recordings")));
    let storage = Storage {
        recordings: if options.record {
            options
                .recordings
                .clone()
                .or_else(|| data.as_ref().map(|d| d.join("recordings")))
        } else {
            None
        },
        records: options
            .records
            .clone()
            .or_else(|| data.as_ref().map(|d| d.join("records.json"))),
        live: options.live,
    };
    let services = game::Services {
        tracks,
        params: Arc::new(carsim_core::CarParams::boxster_s()),
        storage,
        replays,
    };
    let mut game = game::Game::new(services, settings);
    if let Some((scene, path)) = replay {
        game.show_replay(scene, &path);
    }
    game.track = game.tracks().iter().position(|t| *t == first).unwrap_or(0);
    game.setup.laps = options.laps;
    game.setup.opponents = options.opponents;
    game.setup.rubber_band = options.rubber_band;
    game.model_override = options.model;
    let motion_blur = options.motion_blur;
    let mut app = window::App::new(options, game, settings_path);
    event_loop
        .run_app(&mut app)
        .map_err(|e| AppError::Window(e.to_string()))?;
    app.game.shut_down();
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    let racing = app.racing_time.as_secs_f64();
    Ok(PlayReport {
        frames: app.frames,
        racing_frames: app.racing_frames,
        racing_fps: if racing > 0.0 {
            app.racing_frames as f64 / racing
        } else {
            0.0
        },
        racing_frame_times: app.racing_frame_times.summary(),
        adapter: app.adapter.clone(),
        quality: app.quality.quality().name().to_owned(),
        render_scale: app.quality.level().render_scale,
        lowest_render_scale: app.quality.lowest().render_scale,
        motion_blur: motion_blur && app.quality.level().motion_blur,
        sun_shadows: app.quality.level().sun_shadows,
        ground_texture: app.quality.level().ground_texture,
        audible: app.audible,
        sessions: std::mem::take(&mut app.game.reports),
        notices: app.printed.clone(),
        replay: app.game.last_replay.clone(),
    })
}

/// A windowing error in a user's words: winit prefixes its OS errors with the place in its own
/// source that raised them ("os error at /…/registry/…/x11/mod.rs:793: …"), which tells a
/// player nothing.
fn without_source_location(message: &str) -> String {
    let Some(rest) = message.strip_prefix("os error at ") else {
        return message.to_owned();
    };
    // The location ends with ":LINE: "; the file name itself may hold colons.
    let bytes = rest.as_bytes();
    let mut at = 0;
    while let Some(colon) = rest[at..].find(':').map(|i| at + i) {
        let digits = bytes[colon + 1..]
            .iter()
            .take_while(|b| b.is_ascii_digit())
            .count();
        let after = colon + 1 + digits;
        if digits > 0 && rest[after..].starts_with(": ") {
            return rest[after + 2..].to_owned();
        }
        at = colon + 1;
    }
    message.to_owned()
}

#[cfg(test)]
mod tests {
    use super::without_source_location;

    #[test]
    fn windowing_errors_lose_the_source_location_of_the_library() {
        assert_eq!(
            without_source_location(
                "os error at /root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f/winit-0.30.13/src/platform_impl/linux/x11/mod.rs:793: neither WAYLAND_DISPLAY nor DISPLAY is set"
            ),
            "neither WAYLAND_DISPLAY nor DISPLAY is set"
        );
        assert_eq!(
            without_source_location("C:\\x:12: failed"),
            "C:\\x:12: failed",
            "only winit's own prefix is cut"
        );
        assert_eq!(
            without_source_location("the event loop can't be recreated"),
            "the event loop can't be recreated"
        );
    }
}
