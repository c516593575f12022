//! An agent loop: a learning agent tries policies from the same starting point many times,
//! rewinding the race with a snapshot instead of rebuilding it. The policy is a pure-pursuit
//! gain and a target speed; random search keeps the best. Run with
//! `cargo run -p carsim --release --example agent_loop`.

use carsim::prelude::*;
use carsim::race::drivers::SplitMix64;

/// A tiny policy: steer toward the centreline ahead, hold a speed.
#[derive(Debug, Clone, Copy)]
struct Policy {
    steer_gain: f64,
    speed: f64,
}

impl Policy {
    fn act(&self, race: &Race, player: CarId) -> Controls {
        let car = &race.world().cars()[player.index()];
        let tp = car.track_point();
        let s = car.state();
        let heading_error = carsim::world::pose::shortest_turn(
            s.heading,
            carsim::core::math::atan2(tp.direction.y, tp.direction.x),
        );
        let steer = (self.steer_gain * heading_error - 0.08 * tp.lateral).clamp(-1.0, 1.0);
        let throttle = ((self.speed - s.speed) * 0.3).clamp(0.0, 1.0);
        let brake = ((s.speed - self.speed - 2.0) * 0.2).clamp(0.0, 1.0);
        Controls {
            throttle,
            brake,
            steer,
            ..Controls::default()
        }
    }
}

/// Drives 20 s from the snapshot and returns the distance made good along the track, m.
fn episode(
    race: &mut Race,
    start: &RaceSnapshot,
    policy: Policy,
) -> Result<f64, Box<dyn std::error::Error>> {
    race.restore(start)?;
    let player = race.player();
    let from = race.world().car(player)?.progress();
    for _ in 0..2000 {
        let controls = policy.act(race, player);
        race.set_controls(player, controls)?;
        race.step();
    }
    Ok(race.world().car(player)?.progress() - from)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let track = carsim::world::bundled_track("hill")?;
    let config = RaceConfig::default()
        .with_player(PlayerDriver::External)
        .with_opponents(0)
        .with_countdown(0.0);
    let mut race = Race::new(track, CarParams::boxster_s(), config)?;
    let start = race.snapshot();
    let mut rng = SplitMix64::new(7);
    let mut best = (
        Policy {
            steer_gain: 1.0,
            speed: 20.0,
        },
        f64::NEG_INFINITY,
    );
    for round in 0..40 {
        let candidate = Policy {
            steer_gain: (best.0.steer_gain + (rng.next_f64() - 0.5) * 1.0).max(0.1),
            speed: (best.0.speed + (rng.next_f64() - 0.5) * 10.0).clamp(5.0, 60.0),
        };
        let score = episode(&mut race, &start, candidate)?;
        if score > best.1 {
            best = (candidate, score);
            println!("round {round:2}: {score:7.1} m with {candidate:?}");
        }
    }
    // The same policy from the same snapshot gives the same score, to the last bit.
    let again = episode(&mut race, &start, best.0)?;
    assert_eq!(again.to_bits(), best.1.to_bits());
    println!(
        "best: {:.1} m in 20 s ({:.1} km/h on average)",
        best.1,
        best.1 / 20.0 * 3.6
    );
    Ok(())
}
