//! The game's state machine, with no window: the menus, a session's countdown, racing, pause
//! and results, and what every command does in each. The window (and the tests) drive it.
//!
//! ```text
//! Menu ──start──▶ Countdown ──GO──▶ Racing ──last lap──▶ Finished ──▶ Menu
//!                     ▲  ╲            │ ▲                   │
//!                     │   Esc         Esc│Esc/Resume        Restart
//!                     │    ╲          ▼ │                   │
//!                     └─────── Paused ──┘ ◀─────────────────┘
//! Space (restart) starts the current mode again from any of them.
//!
//! Menu ──Replays──▶ (a recording) ──Watch──▶ Theatre ──Esc──▶ Menu
//! ```

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use carsim_core::{CarParams, Controls};
use carsim_race::Phase;
use carsim_render::CameraKind;
use carsim_world::{CarInput, TrackStatics};

use crate::AppError;
use crate::input::Command;
use crate::replay::{ReplayScene, Theatre, TheatreCommand};
use crate::session::{Mode, Session, SessionReport, Setup, Storage, TrackChoice};
use crate::settings::Settings;

/// What the player sees.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// A menu page.
    Menu(Page),
    /// 3-2-1 before GO.
    Countdown,
    /// Driving.
    Racing,
    /// Stopped, with the pause menu.
    Paused,
    /// The race is over: the standings.
    Finished,
    /// Watching a recording in the replay theatre.
    Theatre,
}

/// The music of a screen: the menu's theme in the menus, the race's from the countdown on
/// (the countdown starts it from its intro), and while paused whatever played before.
pub fn theme_for(state: State) -> Option<carsim_audio::music::Theme> {
    match state {
        State::Menu(_) => Some(carsim_audio::music::Theme::Menu),
        State::Paused => None,
        State::Countdown | State::Racing | State::Finished | State::Theatre => {
            Some(carsim_audio::music::Theme::Race)
        }
    }
}

/// A page of the main menu.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Page {
    /// Race, Time trial, Settings, Quit.
    Main,
    /// A race's set-up.
    Race,
    /// A time trial's set-up.
    Trial,
    /// The recordings to watch.
    Replays,
    /// Sound, camera, gearbox, recording, the keys.
    Settings,
}

/// An item of a menu.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Item {
    /// Main: open the race page.
    Race,
    /// Main: open the trial page.
    Trial,
    /// Main: open the recordings to watch.
    Replays,
    /// Main: open the settings.
    Settings,
    /// Quit the game.
    Quit,
    /// Set-up: the track.
    Track,
    /// Race: laps.
    Laps,
    /// Race: opponents.
    Opponents,
    /// Race: rubber-banding.
    RubberBand,
    /// Trial: race the ghost.
    Ghost,
    /// Replays: the recording.
    Recording,
    /// Replays: watch it.
    Watch,
    /// Set-up: go.
    Start,
    /// Back to the main page.
    Back,
    /// Settings: music volume.
    Music,
    /// Settings: effects volume.
    Effects,
    /// Settings: mute.
    Mute,
    /// Settings: camera.
    Camera,
    /// Settings: gearbox.
    Gearbox,
    /// Settings: the car model (arcade or simulation).
    Model,
    /// Settings: record sessions.
    Record,
    /// Settings: the picture's quality.
    Quality,
    /// Pause: go on.
    Resume,
    /// Pause and results: start the mode again.
    Restart,
    /// Pause and results: back to the main menu.
    MainMenu,
}

/// The items of a state's menu, top to bottom.
pub fn items(state: State) -> &'static [Item] {
    use Item::*;
    match state {
        State::Menu(Page::Main) => &[Race, Trial, Replays, Settings, Quit],
        State::Menu(Page::Race) => &[Track, Laps, Opponents, RubberBand, Start, Back],
        State::Menu(Page::Trial) => &[Track, Ghost, Start, Back],
        State::Menu(Page::Replays) => &[Recording, Watch, Back],
        State::Menu(Page::Settings) => &[
            Music, Effects, Mute, Camera, Gearbox, Model, Record, Quality, Back,
        ],
        State::Paused => &[Resume, Restart, MainMenu, Quit],
        State::Finished => &[Restart, MainMenu, Quit],
        State::Countdown | State::Racing | State::Theatre => &[],
    }
}

/// What the game needs from the outside world, so that the tests can run it without one.
pub struct Services {
    /// The tracks to choose from: (name, loader of the statics and the file's text).
    pub tracks: Vec<String>,
    /// The car.
    pub params: Arc<CarParams>,
    /// Where sessions keep things.
    pub storage: Storage,
    /// The folder whose recordings the Replays menu lists (recording on or off).
    pub replays: Option<PathBuf>,
}

/// The game.
pub struct Game {
    menu: Page,
    paused: bool,
    selected: usize,
    /// The settings (the window saves them when they change).
    pub settings: Settings,
    /// The next session's set-up.
    pub setup: Setup,
    /// The track chosen (index into the services' tracks).
    pub track: usize,
    services: Services,
    statics: HashMap<String, TrackChoice>,
    session: Option<Session>,
    quit: bool,
    /// Reports of the sessions ended so far.
    pub reports: Vec<SessionReport>,
    /// What went wrong and should be shown (a track that would not load).
    pub message: Option<String>,
    settings_changed: bool,
    /// The recording being watched, with its track as the renderer knows tracks.
    theatre: Option<(Theatre, TrackChoice)>,
    /// The recordings the Replays menu lists (newest first), and the one chosen.
    recordings: Vec<PathBuf>,
    recording: usize,
    /// Where the last recording watched was left, for the report.
    pub last_replay: Option<crate::ReplayReport>,
    /// The car model `--model` chose for this run, until the player picks one in the
    /// settings.
    pub model_override: Option<carsim_core::CarModel>,
}

/// The most recordings the Replays menu lists (the newest).
const MAX_LISTED_RECORDINGS: usize = 500;

impl Game {
    /// The game on its main menu.
    pub fn new(services: Services, settings: Settings) -> Self {
        let setup = Setup {
            mode: Mode::Race,
            laps: 3,
            opponents: 3,
            rubber_band: true,
            ghost: true,
            manual: settings.manual_gearbox,
            model: settings.model(),
        };
        Game {
            menu: Page::Main,
            paused: false,
            selected: 0,
            settings,
            setup,
            track: 0,
            services,
            statics: HashMap::new(),
            session: None,
            quit: false,
            reports: Vec::new(),
            message: None,
            settings_changed: false,
            theatre: None,
            recordings: Vec::new(),
            recording: 0,
            last_replay: None,
            model_override: None,
        }
    }

    /// What the player sees now.
    pub fn state(&self) -> State {
        if self.theatre.is_some() {
            return State::Theatre;
        }
        match &self.session {
            None => State::Menu(self.menu),
            Some(_) if self.paused => State::Paused,
            Some(s) if s.finished() => State::Finished,
            Some(s) => match s.race().phase() {
                Phase::Countdown(_) => State::Countdown,
                Phase::Running => State::Racing,
                Phase::Finished => State::Finished,
            },
        }
    }

    /// The menu item highlighted.
    pub fn selected(&self) -> Option<Item> {
        items(self.state()).get(self.selected).copied()
    }

    /// The session playing, if any.
    pub fn session(&self) -> Option<&Session> {
        self.session.as_ref()
    }

    /// The session playing, to draw it.
    pub fn session_mut(&mut self) -> Option<&mut Session> {
        self.session.as_mut()
    }

    /// The replay theatre, while a recording is watched.
    pub fn theatre(&self) -> Option<&Theatre> {
        self.theatre.as_ref().map(|(t, _)| t)
    }

    /// The replay theatre, to play it on and draw it.
    pub fn theatre_mut(&mut self) -> Option<&mut Theatre> {
        self.theatre.as_mut().map(|(t, _)| t)
    }

    /// The track of the recording watched.
    pub fn theatre_track(&self) -> Option<&TrackChoice> {
        self.theatre.as_ref().map(|(_, t)| t)
    }

    /// The recordings the Replays menu lists, newest first.
    pub fn recordings(&self) -> &[PathBuf] {
        &self.recordings
    }

    /// The recording chosen in the Replays menu.
    pub fn chosen_recording(&self) -> Option<&Path> {
        self.recordings.get(self.recording).map(PathBuf::as_path)
    }

    /// Opens a recording in the replay theatre (ending any session).
    ///
    /// # Errors
    /// The file is not a recording carsim can show.
    pub fn watch(&mut self, path: &Path) -> Result<(), AppError> {
        let scene = ReplayScene::open(path)?;
        self.show_replay(scene, path);
        Ok(())
    }

    /// Shows a recording read already (from `path`) in the replay theatre, ending any session.
    pub fn show_replay(&mut self, scene: ReplayScene, path: &Path) {
        if let Some(cut_off) = scene.cut_off() {
            self.message = Some(format!(
                "{}: {cut_off}; it plays up to the cut",
                path.display()
            ));
        }
        self.end_session();
        self.close_theatre();
        let track = TrackChoice {
            // Its own name: the renderer is made for this recording's track, which may differ
            // from a bundled track of the same name.
            name: format!("{} (replay)", path.display()),
            statics: std::sync::Arc::clone(scene.statics()),
            text: scene.recording().track_toml.clone(),
        };
        self.theatre = Some((Theatre::new(scene), track));
        self.last_replay = None;
        self.paused = false;
        self.selected = 0;
    }

    /// Does what a viewer asks of the theatre.
    pub fn theatre_command(&mut self, command: TheatreCommand) {
        if let Some(theatre) = self.theatre_mut() {
            theatre.command(command);
        }
    }

    fn close_theatre(&mut self) {
        if let Some((theatre, _)) = self.theatre.take() {
            self.last_replay = Some(crate::ReplayReport::of(&theatre));
        }
    }

    /// Lists the recordings folder for the Replays menu, newest first.
    fn list_recordings(&mut self) {
        let chosen = self.chosen_recording().map(Path::to_path_buf);
        self.recordings = self
            .services
            .replays
            .as_deref()
            .map(list_recordings)
            .unwrap_or_default();
        self.recording = chosen
            .and_then(|c| self.recordings.iter().position(|r| *r == c))
            .unwrap_or(0);
    }

    /// Whether the player asked to quit.
    pub fn quitting(&self) -> bool {
        self.quit
    }

    /// The names of the tracks to choose from.
    pub fn tracks(&self) -> &[String] {
        &self.services.tracks
    }

    /// Whether the settings changed since the last call (then they should be saved).
    pub fn take_settings_changed(&mut self) -> bool {
        std::mem::take(&mut self.settings_changed)
    }

    /// The chosen track, loaded once and kept (a restart does not rebuild it).
    ///
    /// # Errors
    /// The track cannot be loaded.
    pub fn track_choice(&mut self) -> Result<TrackChoice, AppError> {
        let name = self
            .services
            .tracks
            .get(self.track)
            .cloned()
            .unwrap_or_else(|| carsim_world::DEFAULT_TRACK.to_owned());
        if let Some(choice) = self.statics.get(&name) {
            return Ok(choice.clone());
        }
        let (track, text) = carsim_world::load_track(&name)?;
        let choice = TrackChoice {
            name: name.clone(),
            statics: TrackStatics::new(track),
            text,
        };
        self.statics.insert(name, choice.clone());
        Ok(choice)
    }

    /// Starts a session of `mode` with the current set-up.
    ///
    /// # Errors
    /// The track or the session cannot be set up.
    pub fn start(&mut self, mode: Mode) -> Result<(), AppError> {
        self.end_session();
        self.setup.mode = mode;
        self.setup.manual = self.settings.manual_gearbox;
        self.setup.model = self.model_override.unwrap_or(self.settings.model());
        let track = self.track_choice()?;
        let (ghost, ghost_notice) = match mode {
            Mode::Trial if self.setup.ghost => match self.ghost_for(&track) {
                Ok(Some(ghost)) => (Some(ghost), None),
                Ok(None) => (
                    None,
                    Some("No ghost on this track yet: your best lap becomes one".to_owned()),
                ),
                Err(why) => (None, Some(format!("The ghost could not be read: {why}"))),
            },
            _ => (None, None),
        };
        let storage = Storage {
            recordings: self
                .services
                .storage
                .recordings
                .clone()
                .filter(|_| self.settings.record_sessions),
            records: self.services.storage.records.clone(),
            live: self.services.storage.live,
        };
        let mut session = Session::new(
            &self.setup,
            track,
            Arc::clone(&self.services.params),
            storage,
            ghost,
        )?;
        if let Some(notice) = ghost_notice {
            session.announce(notice);
        }
        // With port 0 the system picked a free port: say which, or no viewer can find it.
        if self.services.storage.live == Some(0)
            && let Some(port) = session.live_port()
        {
            self.message = Some(format!(
                "served live on ws://127.0.0.1:{port} (Foxglove: Open connection → Foxglove \
                 WebSocket)"
            ));
        }
        self.session = Some(session);
        self.paused = false;
        self.selected = 0;
        Ok(())
    }

    /// The ghost of the best lap on a track, if one is kept; why not, if it cannot be read.
    fn ghost_for(&self, track: &TrackChoice) -> Result<Option<Arc<[CarInput]>>, String> {
        let Some(records) = self.services.storage.records.as_ref() else {
            return Ok(None);
        };
        let key = carsim_telemetry::ghost::record_key(&track.text, &self.services.params);
        let file = carsim_telemetry::ghost::ghost_path(
            records,
            track.statics.track().name(),
            &self.services.params.name,
            &key,
        );
        if !file.exists() {
            return Ok(None);
        }
        carsim_telemetry::ghost::read_ghost(&file)
            .map(|(_, inputs)| Some(Arc::from(inputs)))
            .map_err(|e| e.to_string())
    }

    fn end_session(&mut self) {
        if let Some(session) = self.session.take() {
            self.reports.push(session.end());
        }
    }

    /// Ends the session playing (the window closes): its recording and records are kept.
    pub fn shut_down(&mut self) {
        self.end_session();
        self.close_theatre();
        self.quit = true;
    }

    /// Starts the current mode again.
    fn restart(&mut self) {
        let mode = self.session.as_ref().map_or(self.setup.mode, |s| s.mode());
        if let Err(e) = self.start(mode) {
            self.message = Some(e.to_string());
        }
    }

    /// Does what a key or button asks.
    pub fn command(&mut self, command: Command) {
        let state = self.state();
        if state == State::Theatre {
            self.command_in_theatre(command);
            return;
        }
        let count = items(state).len();
        match command {
            Command::Restart if self.session.is_some() => self.restart(),
            Command::Pause => match state {
                State::Countdown | State::Racing => {
                    self.paused = true;
                    self.selected = 0;
                }
                State::Paused => self.resume(),
                State::Menu(Page::Main) => {}
                State::Menu(_) => self.open(Page::Main),
                State::Finished => self.open_main_menu(),
                State::Theatre => {}
            },
            Command::Back => match state {
                State::Menu(Page::Main) => {}
                State::Menu(_) => self.open(Page::Main),
                State::Paused => self.resume(),
                _ => {}
            },
            // The results' buttons stand in a row: Left and Right move along it too.
            Command::Up if count > 0 => self.selected = (self.selected + count - 1) % count,
            Command::Left if state == State::Finished && count > 0 => {
                self.selected = (self.selected + count - 1) % count;
            }
            Command::Down if count > 0 => self.selected = (self.selected + 1) % count,
            Command::Right if state == State::Finished && count > 0 => {
                self.selected = (self.selected + 1) % count;
            }
            Command::Left => self.change(-1),
            Command::Right => self.change(1),
            Command::Select => {
                if let Some(item) = self.selected() {
                    self.activate(item);
                }
            }
            Command::Camera => {
                self.settings.camera = match self.settings.camera().next() {
                    CameraKind::Chase => "chase",
                    CameraKind::Bumper => "bumper",
                    CameraKind::Top => "top",
                }
                .to_owned();
                self.settings_changed = true;
            }
            _ => {}
        }
    }

    /// A key or button in the theatre: Esc or Back leave it for the Replays menu; the menu
    /// keys and buttons play, pause, scrub and change the speed, so that a gamepad works too.
    fn command_in_theatre(&mut self, command: Command) {
        let asked = match command {
            Command::Pause | Command::Back => {
                self.close_theatre();
                self.open(Page::Replays);
                return;
            }
            Command::Restart | Command::Select => TheatreCommand::PlayPause,
            Command::Left => TheatreCommand::Scrub(-crate::replay::SCRUB_SECONDS),
            Command::Right => TheatreCommand::Scrub(crate::replay::SCRUB_SECONDS),
            Command::Up => TheatreCommand::Speed(1),
            Command::Down => TheatreCommand::Speed(-1),
            Command::Camera => TheatreCommand::Camera,
            Command::ShiftUp => TheatreCommand::Follow(1),
            Command::ShiftDown => TheatreCommand::Follow(-1),
            Command::Reset => return,
        };
        self.theatre_command(asked);
    }

    fn open(&mut self, page: Page) {
        if page == Page::Replays {
            self.list_recordings();
        }
        self.menu = page;
        self.selected = 0;
    }

    fn resume(&mut self) {
        self.paused = false;
        if let Some(s) = &mut self.session {
            s.resume();
        }
        self.selected = 0;
    }

    fn open_main_menu(&mut self) {
        self.end_session();
        self.paused = false;
        self.open(Page::Main);
    }

    /// Chooses a menu item (Enter, A, or a click).
    pub fn activate(&mut self, item: Item) {
        let start = |game: &mut Game, mode| {
            if let Err(e) = game.start(mode) {
                game.message = Some(e.to_string());
            }
        };
        match item {
            Item::Race => self.open(Page::Race),
            Item::Trial => self.open(Page::Trial),
            Item::Settings => self.open(Page::Settings),
            Item::Replays => self.open(Page::Replays),
            Item::Watch => match self.chosen_recording().map(Path::to_path_buf) {
                Some(path) => {
                    if let Err(e) = self.watch(&path) {
                        self.message = Some(e.to_string());
                    }
                }
                None => {
                    self.message = Some(match &self.services.replays {
                        Some(folder) => format!(
                            "No recordings in {} yet: every race and trial played is recorded \
                             there",
                            folder.display()
                        ),
                        None => "No recordings folder (no data directory was found)".to_owned(),
                    })
                }
            },
            Item::Quit => self.shut_down(),
            Item::Start => {
                let mode = if self.menu == Page::Trial {
                    Mode::Trial
                } else {
                    Mode::Race
                };
                start(self, mode);
            }
            Item::Back => self.open(Page::Main),
            Item::Resume => self.resume(),
            Item::Restart => self.restart(),
            Item::MainMenu => self.open_main_menu(),
            // Settings and set-up items step forward when chosen.
            _ => self.change_item(item, 1),
        }
    }

    /// Steps the highlighted setting up or down.
    fn change(&mut self, by: i32) {
        if let Some(item) = self.selected() {
            self.change_item(item, by);
        }
    }

    /// Steps a setting up or down.
    pub fn change_item(&mut self, item: Item, by: i32) {
        let step = |v: u32, lo: u32, hi: u32| {
            (i64::from(v) + i64::from(by)).clamp(i64::from(lo), i64::from(hi)) as u32
        };
        let volume = |v: f64| ((v * 10.0).round() + f64::from(by)).clamp(0.0, 10.0) / 10.0;
        match item {
            Item::Track => {
                let n = self.services.tracks.len().max(1);
                self.track = (self.track as i64 + i64::from(by)).rem_euclid(n as i64) as usize;
            }
            Item::Laps => {
                let (low, high) = carsim_race::LAPS_RANGE;
                self.setup.laps = step(self.setup.laps, low, high);
            }
            Item::Opponents => {
                self.setup.opponents = step(self.setup.opponents as u32, 0, 7) as usize
            }
            Item::RubberBand => self.setup.rubber_band = !self.setup.rubber_band,
            Item::Recording => {
                let n = self.recordings.len().max(1) as i64;
                self.recording = (self.recording as i64 + i64::from(by)).rem_euclid(n) as usize;
            }
            Item::Ghost => self.setup.ghost = !self.setup.ghost,
            Item::Music => self.settings.music_volume = volume(self.settings.music_volume),
            Item::Effects => self.settings.effects_volume = volume(self.settings.effects_volume),
            Item::Mute => self.settings.muted = !self.settings.muted,
            Item::Camera => {
                let k = self.settings.camera();
                let next = if by > 0 { k.next() } else { k.next().next() };
                self.settings.camera = match next {
                    CameraKind::Chase => "chase",
                    CameraKind::Bumper => "bumper",
                    CameraKind::Top => "top",
                }
                .to_owned();
            }
            Item::Gearbox => self.settings.manual_gearbox = !self.settings.manual_gearbox,
            Item::Model => {
                let now = self.model_override.take().unwrap_or(self.settings.model());
                let next = match now {
                    carsim_core::CarModel::Seed => carsim_core::CarModel::Std,
                    carsim_core::CarModel::Std => carsim_core::CarModel::Seed,
                };
                self.settings.model = next.name().to_owned();
            }
            Item::Record => self.settings.record_sessions = !self.settings.record_sessions,
            Item::Quality => {
                self.settings.quality = self.settings.quality().step(by).name().to_owned()
            }
            _ => return,
        }
        if matches!(
            item,
            Item::Music
                | Item::Effects
                | Item::Mute
                | Item::Camera
                | Item::Gearbox
                | Item::Model
                | Item::Record
                | Item::Quality
        ) {
            self.settings_changed = true;
        }
    }

    /// Highlights an item (the mouse is over it).
    pub fn hover(&mut self, item: Item) {
        if let Some(k) = items(self.state()).iter().position(|&i| i == item) {
            self.selected = k;
        }
    }

    /// Runs a frame of `elapsed` wall time: the physics, when a session is on and not paused.
    /// Returns the interpolation factor for drawing (1 when nothing runs).
    pub fn frame(
        &mut self,
        elapsed: Duration,
        controls: Controls,
        reset: bool,
        each_step: impl FnMut(&carsim_race::Race),
    ) -> f64 {
        match (&mut self.session, self.paused) {
            (Some(s), false) if !s.finished() => {
                let tick = s.advance(elapsed, controls, reset, each_step);
                if s.finished() {
                    self.selected = 0;
                }
                tick.alpha
            }
            _ => 1.0,
        }
    }
}

/// The recordings (`.mcap`) in `folder`, newest first, at most [`MAX_LISTED_RECORDINGS`]; none
/// when the folder cannot be read (it does not exist before the first recording).
fn list_recordings(folder: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(folder) else {
        return Vec::new();
    };
    let mut found: Vec<(std::time::SystemTime, PathBuf)> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "mcap") && p.is_file())
        .map(|p| {
            let modified = p
                .metadata()
                .and_then(|m| m.modified())
                .unwrap_or(std::time::UNIX_EPOCH);
            (modified, p)
        })
        .collect();
    // Newest first; the same time by name, so the order is stable.
    found.sort_by(|a, b| b.0.cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
    found.truncate(MAX_LISTED_RECORDINGS);
    found.into_iter().map(|(_, p)| p).collect()
}
