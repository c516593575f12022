//! Music: scores as data, played by carsim's synthesiser with an intro and a seamless loop.

mod player;
mod score;

pub use player::{MusicPlayer, Part};
pub use score::{
    Instrument, MAX_SCORE_BYTES, MUSIC_BANDWIDTH, Note, Score, Section, Wave, note_frequency,
};

/// The bundled scores: (name, file text).
pub const BUNDLED_SCORES: [(&str, &str); 2] = carsim_assets::SCORES;

/// The music of a mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Theme {
    /// The main menu's theme.
    Menu,
    /// Races and time trials: it starts with the countdown.
    Race,
}

impl Theme {
    /// The theme's bundled score.
    ///
    /// # Errors
    /// Only if a bundled score is broken (a test checks that none is).
    pub fn score(self) -> Result<Score, crate::AudioError> {
        let name = match self {
            Theme::Menu => "menu",
            Theme::Race => "race",
        };
        let text = BUNDLED_SCORES
            .iter()
            .find(|(n, _)| *n == name)
            .map_or("", |(_, t)| t);
        Score::parse(text, &format!("assets/music/{name}.toml"))
    }
}
