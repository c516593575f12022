//! Whole races: every car finishes on every track, the countdown holds everyone, the
//! personalities keep their order, rubber-banding closes the gap to a slow player, and the
//! same seed gives the same race to the last bit.

use carsim_core::{CarModel, CarParams};
use carsim_race::{
    Phase, PlayerDriver, Race, RaceConfig, RaceEvent, RaceResults, drivers::ControlsScript,
};

fn race(track: &str, config: RaceConfig) -> RaceResults {
    let track = carsim_world::bundled_track(track).unwrap();
    Race::new(track, CarParams::boxster_s(), config)
        .unwrap()
        .run(|_| {})
}

fn total(results: &RaceResults, driver: &str) -> f64 {
    let row = results.rows.iter().find(|r| r.driver == driver).unwrap();
    row.total_time
        .unwrap_or_else(|| panic!("{driver} did not finish"))
}

/// Runs a race, counting each car's wall touches: a touch is a run of wall hits with no gap
/// of half a second.
fn race_counting_wall_touches(track: &str, config: RaceConfig) -> (RaceResults, Vec<u32>) {
    race_of_model_counting_wall_touches(track, CarModel::Seed, config)
}

/// The same with the car driven by `model`.
fn race_of_model_counting_wall_touches(
    track: &str,
    model: CarModel,
    config: RaceConfig,
) -> (RaceResults, Vec<u32>) {
    let track = carsim_world::bundled_track(track).unwrap();
    let params = CarParams {
        model,
        ..CarParams::boxster_s()
    };
    let mut race = Race::new(track, params, config).unwrap();
    let cars = race.world().cars().len();
    let (mut touches, mut last_hit) = (vec![0u32; cars], vec![f64::NEG_INFINITY; cars]);
    let results = race.run(|race| {
        for event in race.events() {
            if let RaceEvent::World(e) = event
                && matches!(e.kind, carsim_world::WorldEventKind::WallHit { .. })
            {
                let car = e.car.index();
                if e.time - last_hit[car] > 0.5 {
                    touches[car] += 1;
                }
                last_hit[car] = e.time;
            }
        }
    });
    (results, touches)
}

#[test]
fn wall_touches_are_counted_once_each() {
    // The player steers full left from the start: into the oval's inside wall, where it
    // scrapes along, then turns away and back. Each scrape is one touch, however many steps
    // it lasts.
    let script = ControlsScript::parse(
        "time,throttle,brake,steer\n0,1,0,1\n4.5,0.5,0,-1\n6,1,0,1\n",
        "into-the-wall.csv",
    )
    .unwrap();
    let config = RaceConfig::default()
        .with_opponents(0)
        .with_player(PlayerDriver::Script(std::sync::Arc::new(script)))
        .with_time_limit(Some(12.0));
    let (_, touches) = race_counting_wall_touches("oval", config);
    assert!((1..=4).contains(&touches[0]), "{touches:?} touches counted");
}

#[test]
fn a_three_lap_race_finishes_on_every_track() {
    three_lap_races_finish_on_every_track(CarModel::Seed);
}

#[test]
fn a_three_lap_race_of_the_tyre_model_finishes_on_every_track() {
    // The autopilot and the AI drive the tyre model with a driver's feel for its grip: no
    // spin, no wheel locked into the gravel, no reset.
    three_lap_races_finish_on_every_track(CarModel::Std);
}

fn three_lap_races_finish_on_every_track(model: CarModel) {
    for name in carsim_world::bundled_names() {
        let (r, touches) = race_of_model_counting_wall_touches(name, model, RaceConfig::default());
        // The invented tracks have their walls at the road's edge; the circuits' walls stand
        // behind 6–12 m of run-off, narrower inside tight turns.
        println!("{name}: wall touches {touches:?}, player first");
        assert!(
            touches.iter().all(|&t| t <= 2),
            "{name}: walls touched {touches:?} times (player first)"
        );
        assert_eq!(r.rows.len(), 4);
        for row in &r.rows {
            assert!(row.finished, "{name}: {} did not finish", row.driver);
            assert_eq!(row.lap_times.len(), 3, "{name}: {}", row.driver);
            assert_eq!(
                row.resets, 0,
                "{name}: {} was reset (stuck or off the world)",
                row.driver
            );
            let sum: f64 = row.lap_times.iter().sum();
            // Total time runs from GO; lap 1 is timed from the first crossing of the line, at
            // most 20 m ahead of the grid: a few seconds from a standing start.
            let to_line = row.total_time.unwrap() - sum;
            assert!(
                (0.5..5.0).contains(&to_line),
                "{name}: {} reached the line {to_line:.2} s after GO",
                row.driver
            );
        }
        for pair in r.rows.windows(2) {
            assert!(
                pair[0].total_time <= pair[1].total_time,
                "{name}: results out of order"
            );
        }
        assert_eq!(r.rows[0].gap, Some(0.0));
    }
}

#[test]
fn nothing_moves_before_go() {
    let track = carsim_world::bundled_track("oval").unwrap();
    let mut race = Race::new(track, CarParams::boxster_s(), RaceConfig::default()).unwrap();
    let start: Vec<_> = race
        .world()
        .cars()
        .iter()
        .map(|c| c.pose().position)
        .collect();
    let mut counted = Vec::new();
    while !matches!(race.phase(), Phase::Running) {
        race.step();
        for e in race.events() {
            match e {
                RaceEvent::Countdown(n) => counted.push(*n),
                RaceEvent::Go => counted.push(0),
                _ => {}
            }
        }
        let now: Vec<_> = race
            .world()
            .cars()
            .iter()
            .map(|c| c.pose().position)
            .collect();
        assert_eq!(now, start, "a car moved at {:.2} s", race.time());
    }
    assert_eq!(counted, vec![3, 2, 1, 0]);
    assert_eq!(race.time(), 0.0);
    for _ in 0..100 {
        race.step();
    }
    assert!(
        race.world()
            .cars()
            .iter()
            .zip(&start)
            .all(|(c, s)| (c.pose().position - s).norm() > 1.0),
        "everyone moves after GO"
    );
}

#[test]
fn without_rubber_banding_blue_is_slowest_and_green_and_yellow_close() {
    for name in ["oval", "hill"] {
        let r = race(name, RaceConfig::default().with_rubber_band(false));
        let (blue, green, yellow) = (total(&r, "Blue"), total(&r, "Green"), total(&r, "Yellow"));
        assert!(
            blue > green + 2.0 && blue > yellow + 2.0,
            "{name}: blue {blue}, green {green}, yellow {yellow}"
        );
        assert!(
            (green - yellow).abs() < 0.02 * green,
            "{name}: green {green} and yellow {yellow} should be close"
        );
    }
}

#[test]
fn rubber_banding_shrinks_the_gap_to_a_slow_player() {
    let slow = PlayerDriver::Autopilot { skill: 0.1 };
    let config = |rubber_band| {
        RaceConfig::default()
            .with_player(slow.clone())
            .with_rubber_band(rubber_band)
            .with_laps(2)
    };
    let gap = |r: &RaceResults| {
        let player = total(r, "Player");
        let others: Vec<f64> = ["Blue", "Green", "Yellow"]
            .iter()
            .map(|d| total(r, d))
            .collect();
        player - others.iter().sum::<f64>() / others.len() as f64
    };
    // On an invented track and a real circuit alike.
    for name in ["hill", "hockenheim"] {
        let (with, without) = (race(name, config(true)), race(name, config(false)));
        let (g_with, g_without) = (gap(&with), gap(&without));
        assert!(
            g_without > 5.0,
            "{name}: the slow player is well behind without help: {g_without}"
        );
        assert!(
            g_with < 0.85 * g_without,
            "{name}: rubber-banding: gap {g_with:.2} s vs {g_without:.2} s without"
        );
        // Yellow reacts most: it gives up the most time.
        let slowed = |d: &str| total(&with, d) - total(&without, d);
        assert!(
            slowed("Yellow") > slowed("Green"),
            "{name}: yellow {:.2} vs green {:.2}",
            slowed("Yellow"),
            slowed("Green")
        );
    }
}

#[test]
fn the_rubber_band_effect_is_part_of_each_ai_cars_state() {
    let track = carsim_world::bundled_track("hill").unwrap();
    let config = RaceConfig::default().with_player(PlayerDriver::Autopilot { skill: 0.1 });
    let mut race = Race::new(track, CarParams::boxster_s(), config).unwrap();
    for _ in 0..6000 {
        race.step();
    }
    for car in 1..4 {
        let factor = race
            .ai_state(race.world().car_id(car).unwrap())
            .unwrap()
            .rubber_band;
        assert!(
            factor < 1.0,
            "car {car}: factor {factor} with a slow player"
        );
    }
    assert_eq!(
        race.ai_state(race.world().car_id(0).unwrap())
            .unwrap()
            .rubber_band,
        1.0,
        "the player's autopilot ignores itself"
    );
}

#[test]
fn the_same_seed_gives_the_same_race_and_another_seed_another() {
    let a = race("figure8", RaceConfig::default().with_laps(1).with_seed(42));
    let b = race("figure8", RaceConfig::default().with_laps(1).with_seed(42));
    let c = race("figure8", RaceConfig::default().with_laps(1).with_seed(43));
    assert_eq!(a, b);
    assert_ne!(a.state_digest, c.state_digest);
}

#[test]
fn more_opponents_get_their_own_settings() {
    let r = race("oval", RaceConfig::default().with_opponents(7).with_laps(1));
    assert_eq!(r.rows.len(), 8);
    let mut totals: Vec<f64> = r.rows.iter().map(|row| row.total_time.unwrap()).collect();
    totals.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    assert_eq!(totals.len(), 8, "no two cars identical");
}

#[test]
fn a_scripted_player_drives_through_the_same_input_shaping() {
    let script =
        ControlsScript::parse("time,throttle,brake,steer\n0,1,0,0\n3,0,1,0\n", "test.csv").unwrap();
    let track = carsim_world::bundled_track("oval").unwrap();
    let config = RaceConfig::default()
        .with_player(PlayerDriver::Script(script.into()))
        .with_laps(1)
        .with_opponents(0)
        .with_time_limit(Some(8.0));
    let mut race = Race::new(track, CarParams::boxster_s(), config).unwrap();
    while race.time() < 0.1 {
        race.step();
    }
    // About 0.1 s after GO with the pedal floored, the shaped throttle has only reached 3/s × t.
    let steps = (race.time() / 0.01).round();
    let shaped = race.world().car(race.player()).unwrap().state().throttle;
    assert!(
        (shaped - 0.03 * steps).abs() < 1e-9,
        "shaped throttle {shaped} after {steps} steps"
    );
    let results = race.run(|_| {});
    assert!(!results.rows[0].finished, "8 s are not a lap: DNF");
}

#[test]
fn script_errors_name_the_file_and_line() {
    for (text, expected) in [
        ("", "test.csv:1: the script is empty"),
        ("t,a,b,c\n", "test.csv:1: the header"),
        ("time,throttle,brake,steer\n0,1,0\n", "test.csv:2: 3 fields"),
        (
            "time,throttle,brake,steer\n0,1,0,0\n1,x,0,0\n",
            "test.csv:3: throttle \"x\" is not a number",
        ),
        (
            "time,throttle,brake,steer\n0,2,0,0\n",
            "test.csv:2: throttle and brake must lie in 0..1",
        ),
        (
            "time,throttle,brake,steer\n5,1,0,0\n4,1,0,0\n",
            "test.csv:3: time 4 goes back",
        ),
    ] {
        let err = ControlsScript::parse(text, "test.csv")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with(expected),
            "{err:?} should start with {expected:?}"
        );
    }
}

#[test]
fn a_recorded_set_up_rebuilds_the_same_config() {
    use carsim_race::config::{FinishGrace, RecordedConfig};
    use std::sync::Arc;
    let inputs: Arc<[carsim_world::CarInput]> =
        Arc::from(vec![carsim_world::CarInput::default(); 3]);
    let configs = [
        RaceConfig::default(),
        RaceConfig::default()
            .with_laps(7)
            .with_opponents(5)
            .with_seed(99)
            .with_rubber_band(false)
            .with_dt(0.02)
            .with_countdown(0.0)
            .with_time_limit(Some(123.0))
            .with_finish_grace(None)
            .with_player(PlayerDriver::Autopilot { skill: 0.3 })
            .with_player_transmission(carsim_core::Transmission::Manual),
        RaceConfig::default()
            .with_player(PlayerDriver::Recorded(Arc::clone(&inputs)))
            .with_ghost(Some(Arc::clone(&inputs)))
            .with_finish_grace(Some(FinishGrace {
                share: 0.5,
                seconds: 10.0,
            })),
    ];
    for config in configs {
        // Through JSON, as the recording's metadata keeps it.
        let text = serde_json::to_string(&config.recorded()).unwrap();
        let recorded: RecordedConfig = serde_json::from_str(&text).unwrap();
        let rebuilt = RaceConfig::from_recorded(
            &recorded,
            Some(Arc::clone(&inputs)),
            Some(Arc::clone(&inputs)),
        );
        assert_eq!(rebuilt, config);
    }
}

/// What spreadsheets write: a byte-order mark, quoted headers, `;` with decimal commas, tabs,
/// columns in another order. Each gives the same script as the plain file.
#[test]
fn scripts_from_spreadsheets_are_read() {
    let plain = ControlsScript::parse(
        "time,throttle,brake,steer\n0,1,0,0\n2.5,0,0.5,-0.25\n",
        "a.csv",
    )
    .unwrap();
    for text in [
        "\u{feff}time,throttle,brake,steer\n0,1,0,0\n2.5,0,0.5,-0.25\n",
        "\"time\",\"throttle\",\"brake\",\"steer\"\r\n\"0\",\"1\",\"0\",\"0\"\r\n2.5,0,0.5,-0.25\r\n",
        "time;throttle;brake;steer\n0;1;0;0\n2,5;0;0,5;-0,25\n",
        "time\tthrottle\tbrake\tsteer\n0\t1\t0\t0\n2.5\t0\t0.5\t-0.25\n",
        "# made by hand\nsteer,time,brake,throttle\n0,0,0,1\n\n-0.25,2.5,0.5,0\n",
        "Time, Throttle, Brake, Steer\n0, 1, 0, 0\n2.5, 0, 0.5, -0.25\n",
    ] {
        let parsed =
            ControlsScript::parse(text, "b.csv").unwrap_or_else(|e| panic!("{text:?}: {e}"));
        assert_eq!(parsed, plain, "{text:?}");
    }
    let err = ControlsScript::parse("time;throttle;brake;steer\n0;1;0\n", "c.csv").unwrap_err();
    assert!(err.to_string().starts_with("c.csv:2: 3 fields"), "{err}");
}

/// A paperclip at the track format's limits: two 120 m straights joined by hairpins of
/// `radius` m (centreline), the narrowest road, the lowest friction, `bank` degrees everywhere.
fn paperclip(radius: f64, width: f64, friction: f64, bank: f64) -> String {
    let mut text = format!(
        "name = \"Paperclip\"\nwidth = {width}\nfriction = {friction}\nterrain_width = 10.0\n"
    );
    let half = 60.0;
    for (centre, from) in [(half, -90.0_f64), (-half, 90.0)] {
        // Each hairpin in 30° steps, then a point halfway down the straight after it.
        for k in 0..=6 {
            let a = (from + 30.0 * k as f64).to_radians();
            text += &format!(
                "[[points]]\nx = {}\ny = {}\nbank = {bank}\n",
                centre + radius * carsim_core::math::cos(a),
                radius * carsim_core::math::sin(a)
            );
        }
        let y = if centre > 0.0 { radius } else { -radius };
        text += &format!("[[points]]\nx = 0.0\ny = {y}\nbank = {bank}\n");
    }
    text
}

#[test]
fn every_car_finishes_on_a_track_at_the_limits_of_the_format() {
    // The tightest hairpins, the narrowest road and the lowest grip the format accepts, flat
    // and banked to the limit either way (the most bank a friction allows, atan 0.3 = 16.7°
    // on snow): the format's ranges are what keeps tracks drivable (assets/tracks/README.md),
    // so the AI and the autopilot must finish here.
    for (bank, friction) in [
        (0.0, 0.3),
        (16.5, 0.3),
        (-16.5, 0.3),
        (30.0, 0.6),
        (-30.0, 0.6),
    ] {
        let text = paperclip(10.5, 4.0, friction, bank);
        let track = carsim_world::Track::from_toml_str(&text, "paperclip.toml")
            .unwrap_or_else(|e| panic!("bank {bank}: {e}"));
        let mut config = RaceConfig::default();
        config.laps = 2;
        let r = Race::new(track, CarParams::boxster_s(), config)
            .unwrap()
            .run(|_| {});
        for row in &r.rows {
            assert!(row.finished, "bank {bank}: {} did not finish", row.driver);
            assert_eq!(row.resets, 0, "bank {bank}: {} was reset", row.driver);
        }
    }
}

/// Full throttle and never a steer: on the invented tracks the car rides the outer walls round
/// every turn. Scraping them must cost what a real barrier costs, so that this is no way to
/// win: each of its laps is at least 15 % slower than the autopilot's flying lap, and it loses
/// the race to the AI.
#[test]
fn riding_the_walls_at_full_throttle_loses_the_race() {
    riding_the_walls_loses(CarModel::Seed);
}

/// The walls cost the tyre model's car what they cost the seed's.
#[test]
fn riding_the_walls_at_full_throttle_loses_the_race_with_the_tyre_model() {
    riding_the_walls_loses(CarModel::Std);
}

fn riding_the_walls_loses(model: CarModel) {
    let script = ControlsScript::parse("time,throttle,brake,steer\n0,1,0,0\n", "no-steer.csv")
        .expect("a script");
    for name in ["oval", "hill", "figure8"] {
        let (autopilot, _) = race_of_model_counting_wall_touches(
            name,
            model,
            RaceConfig::default()
                .with_opponents(0)
                .with_player(PlayerDriver::Autopilot { skill: 1.0 }),
        );
        let flying = autopilot.rows[0].best_lap.expect("the autopilot laps");
        let (r, touches) = race_of_model_counting_wall_touches(
            name,
            model,
            RaceConfig::default().with_player(PlayerDriver::Script(script.clone().into())),
        );
        let player = r.rows.iter().find(|row| row.driver == "Player").unwrap();
        println!(
            "{name}: wall-riding laps {:?} against the autopilot's {flying:.3} s",
            player.lap_times
        );
        // The precondition: it does ride the walls.
        assert!(touches[0] >= 3, "{name}: only {} wall touches", touches[0]);
        for lap in &player.lap_times {
            assert!(
                *lap >= 1.15 * flying,
                "{name}: a wall-riding lap of {lap:.3} s against the autopilot's {flying:.3} s"
            );
        }
        assert_ne!(
            r.rows[0].driver, "Player",
            "{name}: riding the walls won the race"
        );
    }
}
