//! The data files that ship with carsim, compiled in: every build can race, play music and draw
//! text without a data folder beside it, including a `carsim` put anywhere by `cargo install`.
//!
//! The files themselves sit beside this crate's `src/` (the repository's `assets/` folder), in
//! the formats their READMEs describe. The crates that read them (`carsim-world` the tracks,
//! `carsim-audio` the scores, `carsim-render` and `carsim-telemetry` the font) parse them; this
//! crate only holds the bytes.
#![forbid(unsafe_code)]

/// (name, file text) of every bundled track, in the order `carsim tracks` lists them.
pub const TRACKS: [(&str, &str); 3] = [
    ("oval", include_str!("../tracks/oval.toml")),
    ("hill", include_str!("../tracks/hill.toml")),
    ("figure8", include_str!("../tracks/figure8.toml")),
];

/// The bundled car, a Porsche Boxster S (986), as a car file.
pub const BOXSTER_S: &str = include_str!("../cars/boxster-s.toml");

/// (name, file text) of every bundled music score.
pub const SCORES: [(&str, &str); 2] = [
    ("menu", include_str!("../music/menu.toml")),
    ("race", include_str!("../music/race.toml")),
];

/// DejaVu Sans, the font of the HUD, the menus and the plots (its licence:
/// `fonts/DejaVuSans-LICENSE.txt`, a permissive font licence).
pub const FONT_DEJAVU_SANS: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");

/// The path a bundled file is named by in messages, as it lies in the repository.
pub fn origin(kind: &str, name: &str) -> String {
    format!("assets/{kind}/{name}.toml")
}
