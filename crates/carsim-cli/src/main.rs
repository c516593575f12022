//! The `carsim` command: a thin layer that parses flags, calls the carsim crates and prints.
//!
//! This file holds the flags (clap) and sends each command to its file: `race_cmd.rs`
//! (`race`, `trial`), `replay_cmd.rs` (`replay`, `plot`, `compare`), `render_cmd.rs`
//! (`render`: frames, videos, their sound in `soundtrack.rs`), `snapshot.rs`, `play_cmd.rs`,
//! `tracks.rs` (`tracks`, `track import`), `car_report.rs` (`car`), `laptime_cmd.rs`, `bench.rs`.
//! What every command shares: `status.rs` (exit codes and messages, cargo's conventions),
//! `outputs.rs` and `record_path.rs` (the paths it writes), `json_out.rs`, `interrupt.rs`
//! (Ctrl-C ends a recording cleanly).

// Off the physics step path: the platform's floating-point functions are fine here.
#![allow(clippy::disallowed_methods)]

mod bench;
mod car_report;
mod interrupt;
mod json_out;
mod laptime_cmd;
mod outputs;
mod play_cmd;
mod race_cmd;
mod record_path;
mod render_cmd;
mod replay_cmd;
mod snapshot;
mod soundtrack;
mod status;
mod tracks;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Result;
use carsim_files::Kind;
use clap::{Args, Parser, Subcommand};

/// carsim: a 3D driving simulator with real car physics. With no command it runs a 3-lap race
/// on the default track against three AI ghost racers and prints the results.
#[derive(Debug, Parser)]
#[command(name = "carsim", version, about, long_about = None)]
#[command(after_long_help = EXIT_CODES)]
struct Cli {
    /// No status lines on stderr (results and errors are still printed).
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Option<Command>,
}

const EXIT_CODES: &str = "Exit codes: 0 success; 1 failure (a file that cannot be read or \
written, a recording that does not verify); 2 usage (an unknown flag, a value out of range, \
contradicting flags); 3 replay --verify of a recording from another physics version.";

/// The laps a race may have: the race crate's range, the same for the CLI, the game and Python.
fn laps_parser() -> clap::builder::RangedI64ValueParser<u32> {
    let (low, high) = carsim_race::LAPS_RANGE;
    clap::value_parser!(u32).range(i64::from(low)..=i64::from(high))
}

/// Options shared by `race` and `trial`.
#[derive(Debug, Clone, Args)]
pub struct SessionArgs {
    /// A bundled track name (see `carsim tracks`) or a track file.
    #[arg(long, default_value = carsim_world::DEFAULT_TRACK, value_name = "NAME|FILE")]
    pub track: String,
    /// A car parameter file (TOML); the bundled Boxster S when omitted.
    #[arg(long, value_name = "FILE")]
    pub car: Option<PathBuf>,
    /// The car model for every car, instead of the car file's `model`: `seed` (the seed's
    /// traction limit and slide) or `std` (the single-track drift model with Pacejka tyres).
    #[arg(long, value_enum)]
    pub model: Option<ModelArg>,
    /// Laps to drive.
    #[arg(long, default_value_t = 3, value_parser = laps_parser())]
    pub laps: u32,
    /// Seed of all randomness: the same seed and inputs give the same run to the last bit.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Who drives the player's car: `autopilot` (the default), or `script` (implied by
    /// --script FILE).
    #[arg(long, value_enum)]
    pub player: Option<PlayerKind>,
    /// The controls script (CSV: time,throttle,brake,steer) that drives the player's car.
    #[arg(long, value_name = "FILE")]
    pub script: Option<PathBuf>,
    /// Skill of the autopilot, 0.1 to 1.
    #[arg(long, default_value_t = 0.8)]
    pub skill: f64,
    /// Physics step, s.
    #[arg(long, default_value_t = 0.01)]
    pub dt: f64,
    /// Print JSON instead of tables.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print the results as CSV (one row per car in a race, per lap in a trial).
    #[arg(long)]
    pub csv: bool,
    /// Serve the run live on the Foxglove WebSocket protocol on 127.0.0.1:PORT (8765 when no
    /// port is given; 0 picks a free one), paced to real time (see --live-speed). Watch it in
    /// Foxglove: Open connection → Foxglove WebSocket → ws://127.0.0.1:PORT.
    #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "8765")]
    pub live: Option<u16>,
    /// The pace of a --live run: 1 is real time, 4 four times as fast (0.1 to 1000).
    #[arg(long, value_name = "FACTOR", default_value_t = 1.0, requires = "live")]
    pub live_speed: f64,
    /// How --record encodes each step's states and inputs: `protobuf` (the default; compact
    /// and cheap to write) or `json` (text, for tools that want it). Both replay and verify.
    #[arg(long, value_enum, value_name = "FORMAT", default_value_t = RecordFormatArg::Protobuf, requires = "record")]
    pub record_format: RecordFormatArg,
}

/// `carsim track …`.
#[derive(Debug, Subcommand)]
enum TrackCommand {
    /// Convert a circuit in the TUM racetrack database's CSV (x_m,y_m,w_tr_right_m,w_tr_left_m)
    /// into a carsim track file, saying what it changed.
    #[command(
        after_long_help = "Examples:\n  carsim track import Monza.csv -o monza.toml\n  carsim track import tracks/Monza.csv --raceline racelines/Monza.csv -o monza.toml\n  carsim track import Monza.csv --name \"Monza\" --elevation monza-heights.csv -o monza.toml"
    )]
    Import {
        /// The TUM CSV.
        #[arg(value_name = "FILE.csv")]
        file: PathBuf,
        /// The track's name (the file's name when omitted).
        #[arg(long)]
        name: Option<String>,
        /// An elevation profile: `distance,height` lines, metres along the centre line from
        /// the first point and metres up (flat without one).
        #[arg(long, value_name = "FILE.csv")]
        elevation: Option<PathBuf>,
        /// A racing line (`x_m,y_m` lines, the TUM database's `racelines/`), which the AI
        /// drives: kept as where it crosses the road at each point.
        #[arg(long, value_name = "FILE.csv")]
        raceline: Option<PathBuf>,
        /// Run-off between each road edge and its wall, m (0: walls at the edges).
        #[arg(long, value_name = "M", default_value_t = 0.0)]
        runoff: f64,
        /// What the run-off is.
        #[arg(long, value_enum, default_value_t = RunoffArg::Grass)]
        runoff_surface: RunoffArg,
        /// The carsim track file to write.
        #[arg(short = 'o', long = "out", value_name = "NAME.toml")]
        out: PathBuf,
        /// Replace the output if it exists and is a track file (a file of another kind is
        /// never replaced).
        #[arg(long)]
        force: bool,
    },
}

/// `--record-format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RecordFormatArg {
    /// Protobuf, with its descriptor in the file.
    Protobuf,
    /// JSON, with a JSON Schema per channel.
    Json,
}

impl RecordFormatArg {
    /// The recording format it names.
    pub fn format(self) -> carsim_telemetry::RecordFormat {
        match self {
            RecordFormatArg::Protobuf => carsim_telemetry::RecordFormat::Protobuf,
            RecordFormatArg::Json => carsim_telemetry::RecordFormat::Json,
        }
    }
}

/// The car models `--model` chooses between.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    /// The seed's model ("arcade"): a traction limit and a predictable slide.
    Seed,
    /// The single-track drift model ("simulation"): Pacejka tyres, wheel speeds, yaw inertia
    /// and load transfer.
    Std,
}

impl From<ModelArg> for carsim_core::CarModel {
    fn from(m: ModelArg) -> Self {
        match m {
            ModelArg::Seed => carsim_core::CarModel::Seed,
            ModelArg::Std => carsim_core::CarModel::Std,
        }
    }
}

/// Who drives the player's car.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PlayerKind {
    /// carsim's autopilot, at --skill.
    Autopilot,
    /// A controls script, --script FILE.
    Script,
}

/// What a track's run-off is made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum RunoffArg {
    /// Grass.
    Grass,
    /// A gravel trap.
    Gravel,
}

impl From<RunoffArg> for carsim_world::track::RunoffSurface {
    fn from(arg: RunoffArg) -> Self {
        match arg {
            RunoffArg::Grass => carsim_world::track::RunoffSurface::Grass,
            RunoffArg::Gravel => carsim_world::track::RunoffSurface::Gravel,
        }
    }
}

/// A mode of the game.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ModeArg {
    /// A race against AI cars.
    Race,
    /// A time trial.
    Trial,
}

/// A camera of the headless renderer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum CameraArg {
    /// Behind the player's car.
    Chase,
    /// The whole track from above.
    Top,
}

impl From<CameraArg> for carsim_render::CameraKind {
    fn from(c: CameraArg) -> Self {
        match c {
            CameraArg::Chase => carsim_render::CameraKind::Chase,
            CameraArg::Top => carsim_render::CameraKind::Top,
        }
    }
}

/// A camera of `carsim render`: the replay theatre's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum RenderCameraArg {
    /// Behind the player's car.
    Chase,
    /// On its front bumper.
    Bumper,
    /// The whole track from above.
    Top,
    /// Circling the car, from behind and to its left.
    Free,
    /// Television cameras beside the track, cutting to the next as the car passes.
    Trackside,
}

impl From<RenderCameraArg> for carsim_app::replay::TheatreCamera {
    fn from(c: RenderCameraArg) -> Self {
        use carsim_app::replay::TheatreCamera;
        match c {
            RenderCameraArg::Chase => TheatreCamera::Chase,
            RenderCameraArg::Bumper => TheatreCamera::Bumper,
            RenderCameraArg::Top => TheatreCamera::Top,
            RenderCameraArg::Free => TheatreCamera::Free,
            RenderCameraArg::Trackside => TheatreCamera::Trackside,
        }
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Drive in a window: race three AI cars or a time trial with the keyboard or a gamepad.
    Play(PlayFlags),

    /// Run a race headless against AI ghost racers and print the results.
    #[command(
        after_long_help = "Examples:\n  carsim race                                  3 laps of the hill against 3 AI cars\n  carsim race --track oval --laps 5 --seed 7   another track, laps and grid\n  carsim race --script drive.csv --opponents 0 your own controls (CSV: time,throttle,brake,steer)\n  carsim race --record --json | jq .rows       record to MCAP, results as JSON"
    )]
    Race {
        #[command(flatten)]
        session: SessionArgs,
        /// Number of AI opponents, 0 to 7.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(0..=7))]
        opponents: u8,
        /// Turn rubber-banding off (opponents ignore the player's speed).
        #[arg(long)]
        no_rubber_band: bool,
        /// Record every physics step to an MCAP file (default: a new file in carsim/recordings/
        /// in the user's data directory). It never replaces an input of the command nor a file
        /// that is not a carsim recording, and an existing recording only with --force.
        #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "")]
        record: Option<String>,
        /// Let --record FILE replace an existing carsim recording.
        #[arg(long, requires = "record")]
        force: bool,
    },
    /// Drive a time trial headless: laps, the best lap, and the track record.
    #[command(
        after_long_help = "Examples:\n  carsim trial --track oval --laps 3        the best lap is kept as the track record\n  carsim trial --ghost                      race the ghost of the record\n  carsim trial --records my-records.json    another records file"
    )]
    Trial {
        #[command(flatten)]
        session: SessionArgs,
        /// The records file (default: carsim/records.json in the user's data directory).
        #[arg(long, value_name = "PATH")]
        records: Option<PathBuf>,
        /// Race against the ghost of the best lap kept beside the records file.
        #[arg(long)]
        ghost: bool,
        /// Record every physics step to an MCAP file (default: a new file in carsim/recordings/
        /// in the user's data directory). It never replaces an input of the command nor a file
        /// that is not a carsim recording, and an existing recording only with --force.
        #[arg(long, value_name = "FILE", num_args = 0..=1, default_missing_value = "")]
        record: Option<String>,
        /// Let --record FILE replace an existing carsim recording.
        #[arg(long, requires = "record")]
        force: bool,
    },
    /// Summarise a recording; with --verify, re-simulate it and check it bit for bit.
    #[command(
        after_long_help = "Examples:\n  carsim replay race.mcap             what the recording holds\n  carsim replay race.mcap --verify    re-simulate it (exit 1 if it differs, 3 if made by another physics version)"
    )]
    Replay {
        /// The MCAP recording.
        file: PathBuf,
        /// Re-simulate and compare every state and lap time.
        #[arg(long)]
        verify: bool,
        /// Print the verdict as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Plot speed, rpm, gear, pedals and the driven line of a recorded car to a PNG.
    #[command(
        after_long_help = "Example:\n  carsim plot race.mcap --car 1 -o blue.png    car 1 is the first AI car, Blue"
    )]
    Plot {
        /// The MCAP recording.
        file: PathBuf,
        /// The car to plot (0 is the player).
        #[arg(long, default_value_t = 0)]
        car: usize,
        /// The PNG to write.
        #[arg(
            short = 'o',
            long = "out",
            value_name = "PNG",
            default_value = "plot.png"
        )]
        out: PathBuf,
        /// Replace the output if it exists and is of its kind (a file of another kind, a
        /// device or a folder is never replaced).
        #[arg(long)]
        force: bool,
    },
    /// Compare two laps: speed, pedals, gear and the running time delta against the distance
    /// along the lap, and both driven lines on the map, in one PNG.
    #[command(
        after_long_help = "Each lap is FILE[:CAR[:LAP]]: car 0 (the player) and its \
fastest lap unless given. The second lap's time delta is against the first.\n\n\
Examples:\n  carsim compare race.mcap:0:2 race.mcap:1:2 -o duel.png\n  \
carsim compare monday.mcap tuesday.mcap -o progress.png"
    )]
    Compare {
        /// The reference lap: FILE, FILE:CAR or FILE:CAR:LAP.
        #[arg(value_name = "A")]
        a: String,
        /// The lap compared with it: FILE, FILE:CAR or FILE:CAR:LAP.
        #[arg(value_name = "B")]
        b: String,
        /// The PNG to write.
        #[arg(
            short = 'o',
            long = "out",
            value_name = "PNG",
            default_value = "compare.png"
        )]
        out: PathBuf,
        /// Replace the output if it exists and is of its kind (a file of another kind, a
        /// device or a folder is never replaced).
        #[arg(long)]
        force: bool,
    },
    /// Render one frame of the start grid (headless wgpu; any GPU or the software Vulkan driver).
    Snapshot {
        /// A bundled track name or a track file.
        #[arg(long, default_value = carsim_world::DEFAULT_TRACK, value_name = "NAME|FILE")]
        track: String,
        /// The camera: chase (behind the player) or top (the whole track).
        #[arg(long, value_enum, default_value_t = CameraArg::Chase)]
        camera: CameraArg,
        /// Image size, WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720", value_name = "WxH")]
        size: String,
        /// The scene alone, without the HUD (for a picture of the track).
        #[arg(long)]
        no_hud: bool,
        /// The PNG to write.
        #[arg(
            short = 'o',
            long = "out",
            value_name = "PNG",
            default_value = "shot.png"
        )]
        out: PathBuf,
        /// Replace the output if it exists and is of its kind (a file of another kind, a
        /// device or a folder is never replaced).
        #[arg(long)]
        force: bool,
    },
    /// Render a recorded run: a video (MP4 or GIF), its frames as PNGs, its soundtrack as a
    /// WAV, or any of them at once.
    #[command(
        after_long_help = "Examples:\n  carsim render race.mcap --video race.mp4             \
H.264, plays in a browser\n  carsim render race.mcap --gif start.gif --to 15 --size 640x360\n  \
carsim render race.mcap --out frames --audio race.wav --from 60 --to 90"
    )]
    #[command(group(clap::ArgGroup::new("output").required(true).multiple(true).args(["out", "audio", "video", "gif"])))]
    Render(RenderFlags),

    /// Write carsim's sounds: `--demo` renders the engine through the gears, a passing car,
    /// crashes, tyres and the race theme.
    Audio {
        /// Render the demo to this WAV file.
        #[arg(long, value_name = "WAV")]
        demo: PathBuf,
        /// Replace the output if it exists and is of its kind (a file of another kind, a
        /// device or a folder is never replaced).
        #[arg(long)]
        force: bool,
    },
    /// List the bundled tracks with their length and elevation range, or describe track files.
    #[command(
        after_long_help = "Examples:\n  carsim tracks                          the bundled tracks\n  carsim tracks my-track.toml Monza.csv  track files (TOML, or TUM CSV) described the same way"
    )]
    Tracks {
        /// Track files to describe instead (carsim TOML, or a TUM racetrack CSV).
        #[arg(value_name = "FILE")]
        files: Vec<PathBuf>,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// The autopilot's best flying lap beside a quasi-steady-state estimate of the car's lap.
    #[command(
        after_long_help = "Examples:\n  carsim laptime --track hill\n  carsim laptime --track tum/tracks/Hockenheim.csv --raceline tum/racelines/Hockenheim.csv"
    )]
    Laptime {
        /// A bundled track name or a track file (TOML or TUM CSV).
        #[arg(long, default_value = carsim_world::DEFAULT_TRACK, value_name = "NAME|FILE")]
        track: String,
        /// A car parameter file (TOML); the bundled Boxster S when omitted.
        #[arg(long, value_name = "FILE")]
        car: Option<PathBuf>,
        /// Estimate along this racing line (a TUM racing line CSV: `x_m,y_m` lines) instead of
        /// the track's centre line.
        #[arg(long, value_name = "FILE.csv")]
        raceline: Option<PathBuf>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Work with track files: import a real circuit.
    Track {
        #[command(subcommand)]
        command: TrackCommand,
    },
    /// Print the car's specification and a dyno report simulated on flat ground.
    Car {
        /// A car parameter file (TOML); the bundled Boxster S when omitted.
        #[arg(long, value_name = "FILE")]
        params: Option<PathBuf>,
        /// Report on this model instead of the car file's: `seed` runs the dyno, `std` the
        /// tyre model's road test (launch, top speed, braking, skidpad).
        #[arg(long, value_enum)]
        model: Option<ModelArg>,
        /// Print JSON instead of tables.
        #[arg(long)]
        json: bool,
    },
    /// Print a shell's completion script for carsim (bash, zsh, fish, elvish, powershell).
    #[command(
        after_long_help = "Example:\n  carsim completions bash > ~/.local/share/bash-completion/completions/carsim"
    )]
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Measure simulation speed: core and world car-steps/s and a race's real-time factor.
    Bench {
        /// Runs of each measurement.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=100))]
        runs: u32,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
}

/// The flags of `carsim play`.
#[derive(Debug, Args)]
struct PlayFlags {
    /// Start on this track: a bundled name (see `carsim tracks`) or a track file.
    #[arg(long, value_name = "NAME|FILE")]
    track: Option<String>,
    /// Start this mode at once instead of the main menu.
    #[arg(long, value_enum)]
    mode: Option<ModeArg>,
    /// Laps of a race.
    #[arg(long, default_value_t = 3, value_parser = laps_parser())]
    laps: u32,
    /// AI opponents of a race, 0 to 7.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u8).range(0..=7))]
    opponents: u8,
    /// Turn rubber-banding off.
    #[arg(long)]
    no_rubber_band: bool,
    /// Window size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_name = "WxH")]
    size: String,
    /// Full screen (borderless, on the current monitor).
    #[arg(long)]
    fullscreen: bool,
    /// Do not record sessions (they go to carsim/recordings/ in the user's data directory).
    #[arg(long)]
    no_record: bool,
    /// The folder for recordings.
    #[arg(long, value_name = "DIR")]
    recordings: Option<PathBuf>,
    /// The records file of time trials (default: carsim/records.json in the user's data directory).
    #[arg(long, value_name = "PATH")]
    records: Option<PathBuf>,
    /// The settings file (default: carsim/settings.json in the user's data directory).
    #[arg(long, value_name = "PATH", conflicts_with = "no_settings")]
    settings: Option<PathBuf>,
    /// Serve each race or trial live on the Foxglove WebSocket protocol on 127.0.0.1:PORT
    /// (8765 when no port is given). Watch it in Foxglove: Open connection → Foxglove
    /// WebSocket → ws://127.0.0.1:PORT.
    #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "8765")]
    live: Option<u16>,
    /// Draw without motion blur (it is on by default).
    #[arg(long)]
    no_motion_blur: bool,
    /// The picture's quality: auto (while frames come slower than 30 a second, the motion
    /// blur's samples halve and then the blur goes, then the ground's texture, then the cars'
    /// shadows from the sun, then the render scale comes down to half the window's width and
    /// height, and last only the 600 m nearest the camera are drawn, in a thicker fog), high
    /// (full scale, texture, shadows and blur) or low (half scale, none of them). The settings'
    /// choice (auto by default) when not given.
    #[arg(long, value_name = "QUALITY", value_parser = ["auto", "high", "low"])]
    quality: Option<String>,
    /// The car model for this run: `seed` (arcade: the seed's traction limit and slide) or
    /// `std` (simulation: Pacejka tyres, wheel speeds, weight transfer). The settings' choice
    /// (arcade by default) when not given.
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Neither read nor write a settings file.
    #[arg(long)]
    no_settings: bool,
    /// Benchmark and demo: the autopilot drives the player's car for this many seconds of
    /// racing, without vsync, then the game ends (use with --mode).
    #[arg(long, value_name = "SECONDS")]
    autodrive: Option<f64>,
    /// Write what the game did (sessions, laps, frame rate) as JSON to FILE when it ends.
    #[arg(long, value_name = "FILE")]
    report: Option<PathBuf>,
    /// Watch this recording in the replay theatre (also in the main menu: Replays): play and
    /// pause, scrub, half to 4× speed, frame steps, any car in the chase, bumper, top, free
    /// and trackside cameras, with its HUD, standings and sound.
    #[arg(long, value_name = "FILE.mcap", conflicts_with_all = ["mode", "autodrive"])]
    replay: Option<PathBuf>,
}

impl PlayFlags {
    /// The game's options, the window size checked.
    fn into_args(self) -> Result<play_cmd::PlayArgs> {
        Ok(play_cmd::PlayArgs {
            options: carsim_app::PlayOptions {
                track: self.track,
                mode: self.mode.map(|m| match m {
                    ModeArg::Race => carsim_app::Mode::Race,
                    ModeArg::Trial => carsim_app::Mode::Trial,
                }),
                laps: self.laps,
                opponents: usize::from(self.opponents),
                rubber_band: !self.no_rubber_band,
                size: snapshot::window_size(&self.size)?,
                fullscreen: self.fullscreen,
                record: !self.no_record,
                records: self.records,
                recordings: self.recordings,
                settings: self.settings,
                no_settings: self.no_settings,
                live: self.live,
                motion_blur: !self.no_motion_blur,
                quality: self.quality.as_deref().and_then(carsim_app::Quality::parse),
                autodrive: self.autodrive,
                replay: self.replay,
                model: self.model.map(Into::into),
            },
            report: self.report,
        })
    }
}

/// The flags of `carsim render`.
#[derive(Debug, Args)]
struct RenderFlags {
    /// The MCAP recording.
    file: PathBuf,
    /// The folder for the frames (frame-NNNNN.png; earlier frames there are removed).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// A video: H.264 in MP4 with the soundtrack in AAC, encoded as the frames are drawn
    /// (nothing else to install).
    #[arg(long, value_name = "MP4")]
    video: Option<PathBuf>,
    /// An animated GIF, for short clips (see --from and --to).
    #[arg(long, value_name = "GIF")]
    gif: Option<PathBuf>,
    /// Begin at this race time, s: 0 is GO, as on the plot's time axis; below 0 the
    /// countdown (from -3 in a race), its numbers drawn big.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    from: Option<f64>,
    /// End at this race time, s.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    to: Option<f64>,
    /// The soundtrack: engines, tyres, crashes and the race theme (16-bit stereo WAV, 48 kHz):
    /// the whole run with its countdown, or with --from/--to the range the video shows.
    #[arg(long, value_name = "WAV")]
    audio: Option<PathBuf>,
    /// Frames per second of race time.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", value_name = "WxH")]
    size: String,
    /// The camera, as in the replay theatre (`carsim play --replay`).
    #[arg(long, value_enum, default_value_t = RenderCameraArg::Chase)]
    camera: RenderCameraArg,
    /// The car the camera follows, whose instruments the HUD shows and from behind which the
    /// sound is heard: its place in the recording, 0 (the player, in a race) first.
    #[arg(long, default_value_t = 0, value_name = "N")]
    car: usize,
    /// Draw without motion blur (it is on by default: each frame is blurred along the
    /// motion since the one before, as a film camera's half-open shutter would).
    #[arg(long)]
    no_motion_blur: bool,
    /// A video without its soundtrack.
    #[arg(long, requires = "video")]
    no_sound: bool,
    /// Replace each output (video, GIF, WAV) if it exists and is of its kind (a file of another kind, a
    /// device or a folder is never replaced).
    #[arg(long)]
    force: bool,
}

impl RenderFlags {
    /// Renders what the flags ask for.
    fn run(&self) -> Result<()> {
        render_cmd::run(&render_cmd::RenderArgs {
            file: &self.file,
            out: self.out.as_deref(),
            video: self.video.as_deref(),
            gif: self.gif.as_deref(),
            range: (self.from, self.to),
            audio: self.audio.as_deref(),
            fps: self.fps,
            size: snapshot::size(&self.size)?,
            camera: self.camera.into(),
            car: self.car,
            motion_blur: !self.no_motion_blur,
            video_sound: !self.no_sound,
            force: self.force,
        })
    }
}

fn main() -> ExitCode {
    status::die_quietly_on_closed_pipe();
    status::give_graphics_a_runtime_dir();
    // With no command, carsim runs `carsim race` with its defaults.
    let cli = match Cli::parse() {
        Cli {
            command: None,
            quiet,
        } => {
            let mut cli = Cli::parse_from(["carsim", "race"]);
            cli.quiet = quiet;
            cli
        }
        cli => cli,
    };
    status::set_quiet(cli.quiet);
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => status::report(&error),
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Some(Command::Play(flags)) => play_cmd::run(flags.into_args()?),
        Some(Command::Race {
            session,
            opponents,
            no_rubber_band,
            record,
            force,
        }) => race_cmd::race(
            &session,
            usize::from(opponents),
            !no_rubber_band,
            &record,
            force,
        ),
        Some(Command::Trial {
            session,
            records,
            ghost,
            record,
            force,
        }) => race_cmd::trial(&session, records, ghost, &record, force),
        Some(Command::Replay { file, verify, json }) => replay_cmd::replay(&file, verify, json),
        Some(Command::Plot {
            file,
            car,
            out,
            force,
        }) => {
            outputs::CommandOutputs::new(&[&file], force).claim("-o", &out, Kind::Png)?;
            replay_cmd::plot(&file, car, &out)
        }
        Some(Command::Compare { a, b, out, force }) => {
            let files = [replay_cmd::lap_file(&a), replay_cmd::lap_file(&b)];
            let inputs: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
            outputs::CommandOutputs::new(&inputs, force).claim("-o", &out, Kind::Png)?;
            replay_cmd::compare(&a, &b, &out)
        }
        Some(Command::Snapshot {
            track,
            camera,
            size,
            no_hud,
            out,
            force,
        }) => {
            outputs::CommandOutputs::new(&[Path::new(&track)], force).claim(
                "-o",
                &out,
                Kind::Png,
            )?;
            snapshot::run(&track, camera.into(), &size, !no_hud, &out)
        }
        Some(Command::Render(flags)) => flags.run(),
        Some(Command::Audio { demo, force }) => {
            outputs::CommandOutputs::new(&[], force).claim("--demo", &demo, Kind::Wav)?;
            let samples = carsim_audio::render_demo()?;
            carsim_audio::write_wav(&demo, &samples)?;
            status!(
                "{:.1} s of sound written to {}",
                samples.len() as f64 / 2.0 / f64::from(carsim_audio::SAMPLE_RATE),
                demo.display()
            );
            Ok(())
        }
        Some(Command::Tracks { files, json }) => tracks::list(&files, json),
        Some(Command::Laptime {
            track,
            car,
            raceline,
            json,
        }) => laptime_cmd::run(&track, car.as_deref(), raceline.as_deref(), json),
        Some(Command::Track {
            command:
                TrackCommand::Import {
                    file,
                    name,
                    elevation,
                    raceline,
                    runoff,
                    runoff_surface,
                    out,
                    force,
                },
        }) => {
            let mut inputs: Vec<&Path> = vec![&file];
            inputs.extend(elevation.as_deref());
            inputs.extend(raceline.as_deref());
            outputs::CommandOutputs::new(&inputs, force).claim("-o", &out, Kind::Track)?;
            tracks::import(
                &file,
                name.as_deref(),
                elevation.as_deref(),
                raceline.as_deref(),
                (runoff, runoff_surface.into()),
                &out,
            )
        }
        Some(Command::Car {
            params,
            model,
            json,
        }) => car_report::run(params.as_deref(), model.map(Into::into), json),
        Some(Command::Bench { runs, json }) => bench::run(runs, json),
        Some(Command::Completions { shell }) => {
            use clap::CommandFactory;
            clap_complete::generate(shell, &mut Cli::command(), "carsim", &mut std::io::stdout());
            Ok(())
        }
        None => Ok(()),
    }
}
