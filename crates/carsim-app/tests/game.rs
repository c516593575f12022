//! The game's state machine without a window: menus, countdown, racing, pause, results,
//! restart from every state, and what a session keeps (recordings, records, the ghost).

use std::path::Path;
use std::sync::Arc;
use std::time::Duration;

use carsim_app::game::{Game, Item, Page, Services, State, items, theme_for};
use carsim_app::input::Command;
use carsim_app::{Mode, Settings, Storage};
use carsim_audio::music::Theme;
use carsim_core::{CarParams, Controls};
use carsim_world::follower::CentrelineFollower;

fn services(storage: Storage) -> Services {
    Services {
        tracks: vec!["oval".to_owned(), "hill".to_owned()],
        params: Arc::new(CarParams::boxster_s()),
        replays: storage.recordings.clone(),
        storage,
    }
}

fn game() -> Game {
    let mut game = Game::new(services(Storage::default()), Settings::default());
    game.setup.laps = 1;
    game.setup.opponents = 1;
    game
}

/// A frame of `ms` with nothing pressed.
fn idle(game: &mut Game, ms: u64) {
    game.frame(
        Duration::from_millis(ms),
        Controls::default(),
        false,
        |_| {},
    );
}

/// Frames of the autopilot driving the player, until `done` or `limit` seconds.
fn drive(game: &mut Game, limit: f64, done: impl Fn(&Game) -> bool) {
    let mut t = 0.0;
    while t < limit && !done(game) {
        let controls = game.session().map_or_else(Controls::default, |s| {
            let race = s.race();
            CentrelineFollower::default().drive(
                race.world().track(),
                &race.world().cars()[race.player().index()],
            )
        });
        game.frame(Duration::from_millis(50), controls, false, |_| {});
        t += 0.05;
    }
}

/// Chooses an item by moving the highlight to it with the keys, as a player does.
fn choose(game: &mut Game, item: Item) {
    let list = items(game.state());
    let target = list
        .iter()
        .position(|&i| i == item)
        .expect("item on this page");
    for _ in 0..list.len() {
        if game.selected() == Some(item) {
            break;
        }
        game.command(Command::Down);
    }
    assert_eq!(list[target], game.selected().unwrap());
    game.command(Command::Select);
}

fn start_race(game: &mut Game) {
    choose(game, Item::Race);
    assert_eq!(game.state(), State::Menu(Page::Race));
    choose(game, Item::Start);
}

#[test]
fn the_main_menu_opens_the_pages_and_escape_comes_back() {
    let mut game = game();
    assert_eq!(game.state(), State::Menu(Page::Main));
    assert_eq!(game.selected(), Some(Item::Race));
    for (item, page) in [
        (Item::Race, Page::Race),
        (Item::Trial, Page::Trial),
        (Item::Replays, Page::Replays),
        (Item::Settings, Page::Settings),
    ] {
        choose(&mut game, item);
        assert_eq!(game.state(), State::Menu(page));
        game.command(Command::Pause); // Esc
        assert_eq!(game.state(), State::Menu(Page::Main));
    }
    // Up from the top wraps to the bottom; Escape on the main page does nothing.
    game.command(Command::Up);
    assert_eq!(game.selected(), Some(Item::Quit));
    game.command(Command::Pause);
    assert_eq!(game.state(), State::Menu(Page::Main));
    assert!(!game.quitting());
    // Restart with no session is nothing to restart.
    game.command(Command::Restart);
    assert_eq!(game.state(), State::Menu(Page::Main));
    game.command(Command::Select);
    assert!(game.quitting());
}

#[test]
fn set_up_items_change_with_left_and_right_within_their_ranges() {
    let mut game = game();
    choose(&mut game, Item::Race);
    game.command(Command::Down); // laps
    assert_eq!(game.selected(), Some(Item::Laps));
    // The menu's range is the race's, the same as the CLI's and Python's.
    let (fewest, most) = carsim_race::LAPS_RANGE;
    for _ in 0..most + 10 {
        game.command(Command::Right);
    }
    assert_eq!(game.setup.laps, most);
    for _ in 0..most + 10 {
        game.command(Command::Left);
    }
    assert_eq!(game.setup.laps, fewest);
    game.command(Command::Down); // opponents
    for _ in 0..9 {
        game.command(Command::Right);
    }
    assert_eq!(game.setup.opponents, 7);
    game.command(Command::Down);
    assert!(game.setup.rubber_band);
    game.command(Command::Select);
    assert!(!game.setup.rubber_band);
    // The track wraps around the list.
    game.command(Command::Up);
    game.command(Command::Up);
    game.command(Command::Up);
    assert_eq!(game.selected(), Some(Item::Track));
    assert_eq!(game.track, 0);
    game.command(Command::Left);
    assert_eq!(game.track, 1);
    game.command(Command::Right);
    assert_eq!(game.track, 0);
}

#[test]
fn settings_change_and_ask_to_be_saved() {
    let mut game = game();
    choose(&mut game, Item::Settings);
    assert!(!game.take_settings_changed());
    assert_eq!(game.selected(), Some(Item::Music));
    let before = game.settings.music_volume;
    game.command(Command::Left);
    assert!((game.settings.music_volume - (before - 0.1)).abs() < 1e-12);
    assert!(game.take_settings_changed());
    for item in [Item::Mute, Item::Gearbox, Item::Record] {
        game.hover(item);
        game.command(Command::Select);
    }
    assert!(game.settings.muted && game.settings.manual_gearbox && !game.settings.record_sessions);
    let camera = game.settings.camera.clone();
    game.command(Command::Camera); // C works in menus too
    assert_ne!(game.settings.camera, camera);
    assert!(game.take_settings_changed());
}

#[test]
fn a_race_goes_countdown_racing_paused_racing_finished_menu() {
    let mut game = game();
    assert_eq!(theme_for(game.state()), Some(Theme::Menu));
    start_race(&mut game);
    assert_eq!(game.state(), State::Countdown);
    assert!(items(State::Countdown).is_empty());
    // The race theme starts with the countdown, and pausing keeps it.
    assert_eq!(theme_for(game.state()), Some(Theme::Race));
    assert_eq!(theme_for(State::Paused), None);
    // 3 s of countdown: still counting at 2.9 s, racing after 3 s.
    for _ in 0..29 {
        idle(&mut game, 100);
    }
    assert_eq!(game.state(), State::Countdown);
    idle(&mut game, 200);
    assert_eq!(game.state(), State::Racing);
    // Esc pauses: the race stands still whatever the frames.
    game.command(Command::Pause);
    assert_eq!(game.state(), State::Paused);
    assert_eq!(game.selected(), Some(Item::Resume));
    let time = game.session().unwrap().race().time();
    idle(&mut game, 5_000);
    assert_eq!(game.session().unwrap().race().time(), time);
    choose(&mut game, Item::Resume);
    assert_eq!(game.state(), State::Racing);
    // Esc twice resumes too.
    game.command(Command::Pause);
    game.command(Command::Pause);
    assert_eq!(game.state(), State::Racing);
    drive(&mut game, 300.0, |g| g.state() == State::Finished);
    assert_eq!(game.state(), State::Finished);
    assert_eq!(
        items(State::Finished),
        &[Item::Restart, Item::MainMenu, Item::Quit]
    );
    let results = game.session().unwrap().race().results();
    assert_eq!(results.rows.len(), 2);
    assert!(results.rows.iter().any(|r| r.total_time.is_some()));
    // The results' buttons stand in a row: Left and Right move along it, round its ends.
    assert_eq!(game.selected(), Some(Item::Restart));
    game.command(Command::Right);
    assert_eq!(game.selected(), Some(Item::MainMenu));
    game.command(Command::Left);
    game.command(Command::Left);
    assert_eq!(game.selected(), Some(Item::Quit));
    choose(&mut game, Item::MainMenu);
    assert_eq!(game.state(), State::Menu(Page::Main));
    assert_eq!(game.reports.len(), 1);
    assert_eq!(game.reports[0].laps, 1);
    assert_eq!(game.reports[0].mode, "race");
}

#[test]
fn restart_starts_the_mode_again_from_every_state() {
    let mut game = game();
    start_race(&mut game);
    let fresh = |game: &Game| {
        let s = game.session().unwrap();
        s.race().time() < 0.0 || s.race().steps() == 0
    };
    // From the countdown.
    for _ in 0..10 {
        idle(&mut game, 100);
    }
    game.command(Command::Restart);
    assert_eq!(game.state(), State::Countdown);
    assert!(fresh(&game));
    // From racing.
    for _ in 0..40 {
        idle(&mut game, 100);
    }
    assert_eq!(game.state(), State::Racing);
    game.command(Command::Restart);
    assert_eq!(game.state(), State::Countdown);
    assert!(fresh(&game));
    // From the pause menu, by Space and by its item.
    game.command(Command::Pause);
    game.command(Command::Restart);
    assert_eq!(game.state(), State::Countdown);
    game.command(Command::Pause);
    choose(&mut game, Item::Restart);
    assert_eq!(game.state(), State::Countdown);
    // From the results.
    drive(&mut game, 300.0, |g| g.state() == State::Finished);
    assert_eq!(game.state(), State::Finished);
    game.command(Command::Restart);
    assert_eq!(game.state(), State::Countdown);
    // Every restart ended a session and started another.
    assert_eq!(game.reports.len(), 5);
    // The pause menu's Main menu and Quit.
    game.command(Command::Pause);
    choose(&mut game, Item::MainMenu);
    assert_eq!(game.state(), State::Menu(Page::Main));
    start_race(&mut game);
    game.command(Command::Pause);
    choose(&mut game, Item::Quit);
    assert!(game.quitting());
    assert_eq!(game.reports.len(), 7);
}

#[test]
fn a_long_frame_runs_a_bounded_number_of_steps() {
    let mut game = game();
    start_race(&mut game);
    idle(&mut game, 3_500);
    let frames = game.session().unwrap().frames();
    assert_eq!(frames, u64::from(carsim_app::MAX_STEPS_PER_FRAME));
    idle(&mut game, 30);
    assert_eq!(game.session().unwrap().frames(), frames + 3);
}

/// A temporary folder, removed when dropped (also when a test fails).
fn temp_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("carsim-app-{name}-"))
        .tempdir()
        .unwrap()
}

fn trial_game(dir: &Path) -> Game {
    let storage = Storage {
        recordings: Some(dir.join("recordings")),
        records: Some(dir.join("records.json")),
        live: None,
    };
    Game::new(services(storage), Settings::default())
}

#[test]
fn a_trial_keeps_its_best_lap_and_the_next_one_races_its_ghost() {
    let folder = temp_dir("trial");
    let dir = folder.path();
    let mut game = trial_game(dir);
    choose(&mut game, Item::Trial);
    choose(&mut game, Item::Start);
    assert_eq!(game.session().unwrap().mode(), Mode::Trial);
    assert_eq!(game.session().unwrap().ghost(), None, "no ghost yet");
    assert!(
        game.session()
            .unwrap()
            .popups()
            .iter()
            .any(|p| p.text.contains("No ghost")),
        "racing the ghost where there is none is said"
    );
    // One lap and a bit.
    drive(&mut game, 200.0, |g| {
        let s = g.session().unwrap();
        s.race().world().cars()[0].gates().laps_completed() >= 1
    });
    let best = game.session().unwrap().best_lap().expect("a lap was timed");
    assert!((20.0..200.0).contains(&best), "{best}");
    assert!(
        game.session()
            .unwrap()
            .popups()
            .iter()
            .any(|p| p.text.contains(&carsim_app::lap_time(best))),
        "the lap's pop-up shows its time"
    );
    game.command(Command::Pause);
    choose(&mut game, Item::MainMenu);
    let report = &game.reports[0];
    let (records, improved) = report.record.clone().expect("the lap was kept");
    assert!(improved);
    assert!(Path::new(&records).exists());
    // The session was recorded, stopped mid-lap, and verifies.
    let recording = report.recording.clone().expect("recorded");
    let rec = carsim_telemetry::Recording::load(Path::new(&recording)).unwrap();
    assert!(matches!(
        carsim_telemetry::verify(&rec).unwrap(),
        carsim_telemetry::Verdict::Verified {
            finished: false,
            ..
        }
    ));
    // The next trial races the ghost of that lap.
    choose(&mut game, Item::Trial);
    choose(&mut game, Item::Start);
    assert!(game.session().unwrap().ghost().is_some());
    let notices = |game: &Game| {
        game.session()
            .unwrap()
            .popups()
            .iter()
            .filter(|p| p.text.contains("ghost"))
            .count()
    };
    assert_eq!(notices(&game), 0, "a ghost that races needs no notice");
    // With the ghost turned off, none.
    game.command(Command::Pause);
    choose(&mut game, Item::MainMenu);
    choose(&mut game, Item::Trial);
    game.command(Command::Down);
    assert_eq!(game.selected(), Some(Item::Ghost));
    game.command(Command::Select);
    choose(&mut game, Item::Start);
    assert_eq!(game.session().unwrap().ghost(), None);
    assert_eq!(notices(&game), 0, "nor does a trial without one asked for");
    game.shut_down();
}

#[test]
fn a_missing_track_file_is_a_message_not_a_crash() {
    let mut game = Game::new(
        Services {
            tracks: vec!["/no/such/track.toml".to_owned()],
            params: Arc::new(CarParams::boxster_s()),
            storage: Storage::default(),
            replays: None,
        },
        Settings::default(),
    );
    start_race(&mut game);
    assert_eq!(game.state(), State::Menu(Page::Race));
    let message = game.message.take().expect("a message");
    assert!(message.contains("/no/such/track.toml"), "{message}");
}

#[test]
fn recordings_that_cannot_be_written_are_a_problem_in_the_report() {
    let folder = temp_dir("unwritable");
    let dir = folder.path();
    let blocker = dir.join("file");
    std::fs::write(&blocker, b"not a folder").unwrap();
    let storage = Storage {
        recordings: Some(blocker.join("recordings")),
        records: None,
        live: None,
    };
    let mut game = Game::new(services(storage), Settings::default());
    start_race(&mut game);
    assert_eq!(game.state(), State::Countdown, "the race runs unrecorded");
    game.shut_down();
    let report = &game.reports[0];
    assert_eq!(report.recording, None);
    assert!(
        report.problems.iter().any(|p| p.contains("not recorded")),
        "{:?}",
        report.problems
    );
}

#[test]
fn a_live_session_on_a_port_in_use_runs_unserved_and_says_why() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    let storage = Storage {
        recordings: None,
        records: None,
        live: Some(port),
    };
    let mut game = Game::new(services(storage), Settings::default());
    start_race(&mut game);
    assert_eq!(game.state(), State::Countdown, "the race runs unserved");
    idle(&mut game, 200);
    game.shut_down();
    let problems = &game.reports[0].problems;
    assert!(
        problems.iter().any(|p| p.starts_with("not served live: ")
            && p.contains(&format!("127.0.0.1:{port}"))),
        "{problems:?}"
    );
    // On a free port the same session is served, and nothing goes wrong.
    drop(taken);
    let storage = Storage {
        recordings: None,
        records: None,
        live: Some(0),
    };
    let mut game = Game::new(services(storage), Settings::default());
    start_race(&mut game);
    // The port the system picked is named, and a viewer finds the race there.
    let picked = game.session().and_then(|s| s.live_port()).unwrap();
    assert_ne!(picked, 0);
    let message = game.message.clone().unwrap_or_default();
    assert!(
        message.contains(&format!("ws://127.0.0.1:{picked} ")),
        "{message}"
    );
    std::net::TcpStream::connect(("127.0.0.1", picked)).unwrap();
    idle(&mut game, 200);
    game.shut_down();
    assert!(
        game.reports[0].problems.is_empty(),
        "{:?}",
        game.reports[0].problems
    );
}

#[test]
fn the_replays_menu_lists_the_recordings_and_watches_one_in_the_theatre() {
    use carsim_app::replay::TheatreCamera;
    let folder = temp_dir("replays");
    let dir = folder.path();
    let mut game = trial_game(dir);
    // No recording yet: Watch says where they will be.
    choose(&mut game, Item::Replays);
    assert_eq!(game.state(), State::Menu(Page::Replays));
    assert!(game.recordings().is_empty());
    choose(&mut game, Item::Watch);
    let message = game.message.take().expect("a message");
    assert!(message.contains("No recordings"), "{message}");
    game.command(Command::Pause);
    // A race of a few seconds, recorded, then stopped from the pause menu.
    game.setup.laps = 1;
    game.setup.opponents = 1;
    start_race(&mut game);
    drive(&mut game, 6.0, |_| false);
    game.command(Command::Pause);
    choose(&mut game, Item::MainMenu);
    let recorded = game.reports[0]
        .recording
        .clone()
        .expect("the race was recorded");
    choose(&mut game, Item::Replays);
    assert_eq!(game.recordings().len(), 1);
    assert_eq!(
        game.chosen_recording().unwrap().to_string_lossy(),
        recorded,
        "the recording just made is listed"
    );
    choose(&mut game, Item::Watch);
    assert_eq!(game.state(), State::Theatre);
    assert_eq!(theme_for(State::Theatre), Some(Theme::Race));
    let start = game.theatre().unwrap().time();
    assert!(start < 0.0, "it starts with the countdown");
    // The menu keys play, pause, scrub, change the speed, the camera and the car followed.
    game.command(Command::Right);
    assert!((game.theatre().unwrap().time() - (start + 5.0)).abs() < 1e-9);
    game.command(Command::Restart); // Space
    assert!(game.theatre().unwrap().paused());
    game.command(Command::Up);
    assert_eq!(game.theatre().unwrap().speed(), 2.0);
    game.command(Command::Camera);
    assert_eq!(game.theatre().unwrap().camera(), TheatreCamera::Bumper);
    game.command(Command::ShiftUp);
    assert_eq!(game.theatre().unwrap().followed(), 1);
    // Esc leaves for the Replays menu, and the report says where the replay was left.
    game.command(Command::Pause);
    assert_eq!(game.state(), State::Menu(Page::Replays));
    let left = game.last_replay.clone().expect("a replay report");
    assert!(left.paused && left.camera == "bumper" && left.followed == 1);
    // A file that is not a recording is a message naming it, not a crash.
    let bogus = dir.join("recordings").join("bogus.mcap");
    std::fs::write(&bogus, b"not a recording").unwrap();
    let err = game.watch(&bogus).unwrap_err().to_string();
    assert!(err.contains("bogus.mcap"), "{err}");
    assert_eq!(game.state(), State::Menu(Page::Replays));
}

#[test]
fn the_settings_choose_the_car_model_and_the_next_race_drives_it() {
    let car = |game: &Game| {
        game.session().unwrap().race().world().cars()[0]
            .car()
            .model()
    };
    let mut arcade = game();
    assert_eq!(arcade.settings.model(), carsim_core::CarModel::Seed);
    arcade.start(Mode::Race).unwrap();
    assert_eq!(car(&arcade), carsim_core::CarModel::Seed);

    let mut game = game();
    choose(&mut game, Item::Settings);
    game.hover(Item::Model);
    game.command(Command::Select);
    assert_eq!(game.settings.model, "std");
    assert!(game.take_settings_changed());
    game.start(Mode::Race).unwrap();
    // Every car of the race, the AI's too, is driven by the tyre model.
    let cars = game.session().unwrap().race().world().cars();
    assert!(cars.iter().all(|c| c.car().tyres().is_some()));
    drive(&mut game, 10.0, |_| false);
    let speed = game.session().unwrap().race().world().cars()[0]
        .state()
        .speed;
    assert!(speed > 10.0, "the player's car moves on: {speed} m/s");
    // `--model` for one run wins over the settings until the player picks another.
    game.model_override = Some(carsim_core::CarModel::Seed);
    game.start(Mode::Race).unwrap();
    assert_eq!(car(&game), carsim_core::CarModel::Seed);
    assert_eq!(game.settings.model, "std");
}
