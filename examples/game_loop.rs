//! A game loop: the physics steps at a fixed 100 Hz from an accumulator while the frames come
//! as they come, the player's car is fed keyboard-like controls, and each frame "draws" the
//! pose interpolated between the last two steps. Run with
//! `cargo run -p carsim --release --example game_loop`.
//!
//! A real game replaces `keys_at` with its window's key events and `draw` with its renderer;
//! nothing else changes (`carsim play` is this loop with a window).

use std::time::{Duration, Instant};

use carsim::prelude::*;

/// Which keys are held `t` seconds into the game: throttle for 4 s, then a left curve with
/// a lift, then throttle again.
fn keys_at(t: f64) -> Controls {
    let mut c = Controls::default();
    if !(4.0..=6.0).contains(&t) {
        c.throttle = 1.0;
    }
    if (4.0..5.5).contains(&t) {
        c.steer = 0.6;
    }
    c
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let track = carsim::world::bundled_track("oval")?;
    let config = RaceConfig::default()
        .with_player(PlayerDriver::External)
        .with_countdown(1.0)
        .with_laps(1);
    let mut race = Race::new(track, CarParams::boxster_s(), config)?;
    let player = race.player();
    // At most 25 steps (a quarter second) per frame: a frame that took longer drops the rest.
    let mut clock = FixedStep::new(race.config().dt, 25)?;
    let mut previous = race.world().car(player)?.pose();
    let started = Instant::now();
    let mut last_frame = started;
    let mut next_report = 0.0;
    while started.elapsed() < Duration::from_secs(9) && race.phase() != Phase::Finished {
        // Frames of uneven length, as a real display gives them.
        std::thread::sleep(Duration::from_millis(12 + (race.steps() % 9)));
        let now = Instant::now();
        let tick = clock.advance(now - last_frame);
        last_frame = now;
        // Input read before the steps affects the very next step.
        race.set_controls(player, keys_at(race.time()))?;
        for _ in 0..tick.steps {
            previous = race.world().car(player)?.pose();
            race.step();
            for event in race.events() {
                if let RaceEvent::Go = event {
                    println!("GO!");
                }
            }
        }
        let current = race.world().car(player)?.pose();
        let drawn = previous.lerp(&current, tick.alpha);
        if race.time() >= next_report {
            next_report += 1.0;
            let s = race.world().car(player)?.state();
            println!(
                "t = {:5.2} s  {:5.1} km/h  gear {}  drawn at ({:7.2}, {:7.2})  α = {:.2}",
                race.time(),
                s.speed * 3.6,
                s.gear,
                drawn.position.x,
                drawn.position.y,
                tick.alpha
            );
        }
    }
    println!(
        "{} physics steps in {:.2} s of wall time",
        clock.total_steps(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
