//! AI personalities: the seed's three opponents and settings for up to seven more.

use serde::{Deserialize, Serialize};

/// How an AI driver drives.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Personality {
    /// Name shown in the results (and the car's colour).
    pub name: String,
    /// Share of the tyres' lateral grip it dares to use in curves.
    pub grip_use: f64,
    /// Highest speed it aims for without rubber-banding, m/s.
    pub max_speed: f64,
    /// How strongly its maximum speed follows the player's speed (0 = not at all).
    pub rubber_band_gain: f64,
    /// Amplitude of its seeded wander across the road, m.
    pub wander: f64,
    /// Deceleration it plans its braking with, m/s².
    pub braking: f64,
}

impl Personality {
    fn new(name: &str, grip_use: f64, max_speed: f64, rubber_band_gain: f64, wander: f64) -> Self {
        Personality {
            name: name.to_owned(),
            grip_use,
            max_speed,
            rubber_band_gain,
            wander,
            braking: 7.0,
        }
    }

    /// The player's autopilot: a fast, clean driver that ignores everyone.
    pub fn autopilot(skill: f64) -> Self {
        let skill = skill.clamp(0.1, 1.0);
        Personality::new("Player", 0.55 + 0.27 * skill, 40.0 + 28.0 * skill, 0.0, 0.0)
    }
}

/// The opponents of a race, in grid order behind the player: blue is the slowest, green faster,
/// yellow about as fast as green but reacting most to the player (the seed's three), then four
/// more with settings of their own so a full field does not bunch up.
pub fn opponents(count: usize) -> Vec<Personality> {
    let all = [
        Personality::new("Blue", 0.70, 56.0, 0.35, 1.2),
        Personality::new("Green", 0.78, 63.0, 0.35, 1.0),
        Personality::new("Yellow", 0.78, 63.0, 0.75, 1.0),
        Personality::new("Orange", 0.74, 60.0, 0.5, 1.4),
        Personality::new("Purple", 0.72, 59.0, 0.55, 1.1),
        Personality::new("Cyan", 0.76, 62.0, 0.45, 0.9),
        Personality::new("White", 0.80, 65.0, 0.25, 0.8),
    ];
    all.into_iter().take(count).collect()
}
