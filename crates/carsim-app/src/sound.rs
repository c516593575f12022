//! The game's sound: the mixer on the sound card when there is one, silent otherwise (said
//! once), the music of the screen, and the mixer fed after every physics step.

use std::sync::{Arc, Mutex};

use carsim_audio::{
    CarSound, Mixer, Speaker,
    music::{Score, Theme},
};
use carsim_race::Race;

use crate::settings::Settings;

/// The game's sound.
pub struct Sound {
    mixer: Arc<Mutex<Mixer>>,
    speaker: Option<Speaker>,
    themes: [Option<Arc<Score>>; 2],
    playing: Option<Theme>,
    sounds: Vec<CarSound>,
}

impl Sound {
    /// Opens the default output; `notice` hears once what is missing.
    pub fn open(settings: &Settings, mut notice: impl FnMut(String)) -> Sound {
        let mixer = Arc::new(Mutex::new(Mixer::new()));
        let speaker = match quietly(|| Speaker::open(Arc::clone(&mixer))) {
            Ok(speaker) => Some(speaker),
            Err(e) => {
                notice(format!("{e}: playing silently"));
                None
            }
        };
        let mut score = |theme: Theme| match theme.score() {
            Ok(s) => Some(Arc::new(s)),
            Err(e) => {
                notice(format!("no music: {e}"));
                None
            }
        };
        let themes = [score(Theme::Menu), score(Theme::Race)];
        let mut sound = Sound {
            mixer,
            speaker,
            themes,
            playing: None,
            sounds: Vec::new(),
        };
        sound.apply(settings);
        sound
    }

    /// Whether sound reaches a device.
    pub fn audible(&self) -> bool {
        self.speaker.is_some()
    }

    fn with(&self, f: impl FnOnce(&mut Mixer)) {
        if let Ok(mut mixer) = self.mixer.lock() {
            f(&mut mixer);
        }
    }

    /// The volumes and mute of the settings.
    pub fn apply(&mut self, settings: &Settings) {
        self.with(|m| {
            m.set_music_volume(settings.music_volume);
            m.set_effects_volume(settings.effects_volume);
            m.set_muted(settings.muted);
        });
    }

    /// Plays a theme from its intro (unless it is already playing), or stops the music.
    pub fn play(&mut self, theme: Option<Theme>) {
        if theme == self.playing {
            return;
        }
        self.playing = theme;
        let score = theme.and_then(|t| self.themes[t as usize].clone());
        self.with(|m| m.play_music(score));
    }

    /// Starts the theme again from its intro (a restarted race).
    pub fn restart(&mut self, theme: Theme) {
        self.playing = None;
        self.play(Some(theme));
    }

    /// The cars after a physics step, heard from behind the player.
    pub fn step(&mut self, race: &Race) {
        let sounds = &mut self.sounds;
        if let Ok(mut mixer) = self.mixer.lock() {
            carsim_audio::feed(&mut mixer, race, race.player(), sounds);
        }
    }

    /// The recording watched at the theatre's playhead, heard from behind the followed car
    /// (silent while paused), with the gear changes and crashes the playhead passed.
    pub fn replay(
        &mut self,
        theatre: &crate::replay::Theatre,
        events: &[carsim_telemetry::EventMessage],
    ) {
        use carsim_telemetry::EventMessage;
        let scene = theatre.scene();
        let step = theatre.step();
        let cars = if theatre.paused() {
            Vec::new()
        } else {
            scene.sounds(step)
        };
        let followed = crate::replay::car_sound(scene.state(theatre.followed(), step));
        let heading = scene.state(theatre.followed(), step).heading;
        self.with(|m| {
            m.update(
                &cars,
                carsim_audio::chase_listener(followed.position, heading, followed.velocity),
            );
            for event in events {
                match *event {
                    EventMessage::Shift { car, .. } => m.shift(car),
                    EventMessage::WallHit { car, impact_speed } => {
                        let at = cars.get(car).map_or(followed.position, |c| c.position);
                        m.crash(car, impact_speed, at);
                    }
                    _ => {}
                }
            }
        });
    }

    /// No cars (the menus): their engines fall silent.
    pub fn no_cars(&mut self) {
        self.with(|m| m.update(&[], carsim_audio::Listener::default()));
    }
}

/// Runs `f` with the process's standard error sent to /dev/null: ALSA prints a dozen lines
/// about a missing sound card before it reports it as an error, which carsim says in one.
#[allow(unsafe_code)] // the descriptor calls, which the standard library does not wrap
fn quietly<T>(f: impl FnOnce() -> T) -> T {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: dup/open/dup2/close on the process's own descriptors; the saved descriptor
        // is restored before returning, and a failure anywhere leaves stderr as it was.
        unsafe {
            let saved = libc::dup(2);
            let null = libc::open(c"/dev/null".as_ptr(), libc::O_WRONLY);
            if saved >= 0 && null >= 0 {
                libc::dup2(null, 2);
                libc::close(null);
                let out = f();
                libc::dup2(saved, 2);
                libc::close(saved);
                return out;
            }
            if null >= 0 {
                libc::close(null);
            }
            if saved >= 0 {
                libc::close(saved);
            }
        }
    }
    f()
}
