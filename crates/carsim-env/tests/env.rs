//! The environment against numbers from the oval's geometry (two 400 m straights joined by
//! 90 m-radius turns, 16 m wide, walls at the road's edges, driven counter-clockwise), and
//! its determinism.

use carsim_env::{
    Env, EnvConfig, EnvError, EnvMode, OBS_FIELDS, OBS_LEN, Shaping, VecEnv, obs_bounds,
};

fn oval() -> EnvConfig {
    EnvConfig::on(carsim_world::bundled_track("oval").unwrap())
}

/// A driver from the observation alone: back to the centreline, a speed the curvature ahead
/// allows (v² κ ≤ 5 m/s², a margin for braking late).
fn driver(obs: &[f32; OBS_LEN]) -> [f32; 3] {
    let (speed, lateral, heading, curvature) = (obs[0], obs[3], obs[4], obs[6]);
    let steer = -0.2 * lateral - 2.0 * heading + 6.0 * curvature;
    let sharpest = obs[5..9].iter().fold(0.0f32, |m, c| m.max(c.abs()));
    let target = if sharpest > 1e-4 {
        (5.0 / sharpest).sqrt()
    } else {
        80.0
    };
    let (throttle, brake) = if speed < target {
        (1.0, 0.0)
    } else {
        (0.0, 0.5)
    };
    [steer.clamp(-1.0, 1.0), throttle, brake]
}

#[test]
fn the_fields_and_bounds_agree() {
    let (low, high) = obs_bounds(100.0);
    assert_eq!(OBS_FIELDS.len(), OBS_LEN);
    assert!(low.iter().zip(&high).all(|(l, h)| l < h));
    let env = Env::new(oval()).unwrap();
    let obs = env.obs();
    assert!(
        obs.iter()
            .zip(&low)
            .zip(&high)
            .all(|((v, l), h)| l <= v && v <= h)
    );
}

#[test]
fn on_the_grid_the_walls_are_where_the_road_width_puts_them() {
    let env = Env::new(oval()).unwrap();
    let obs = env.obs();
    let (lateral, right, left) = (obs[3], obs[9], obs[15]);
    // Heading along the straight: 8 m to each wall from the centreline, less the offset.
    assert!(obs[4].abs() < 0.01, "heading error {}", obs[4]);
    assert!(
        (left - (8.0 - lateral)).abs() < 0.1,
        "left {left}, offset {lateral}"
    );
    assert!(
        (right - (8.0 + lateral)).abs() < 0.1,
        "right {right}, offset {lateral}"
    );
    // At 45° the same walls, 1/sin 45° farther.
    let sqrt2 = std::f32::consts::SQRT_2;
    assert!((obs[14] - left * sqrt2).abs() < 0.2, "45° left {}", obs[14]);
    assert!(
        (obs[10] - right * sqrt2).abs() < 0.2,
        "45° right {}",
        obs[10]
    );
    assert_eq!(obs[2], 1.0, "first gear");
    assert_eq!(obs[0], 0.0, "standing");
}

/// A closed loop driven counter-clockwise turns through 2π: the curvature seen ahead,
/// summed over the metres driven, must add up to it; and the turns' is near 1/90 m.
#[test]
fn the_curvature_ahead_adds_up_to_one_turn_a_lap() {
    let mut env = Env::new(oval()).unwrap();
    let (mut turned, mut in_turns) = (0.0, Vec::new());
    for _ in 0..10_000 {
        let before = *env.obs();
        let step = env.step(driver(&before));
        turned += f64::from(before[5]) * step.info.progress;
        if before[5] > 0.005 {
            in_turns.push(f64::from(before[5]));
        }
        if step.terminated || step.truncated {
            break;
        }
    }
    let tau = 2.0 * std::f64::consts::PI;
    assert!((turned - tau).abs() < 0.02, "turned {turned} rad in a lap");
    in_turns.sort_by(f64::total_cmp);
    let median = in_turns[in_turns.len() / 2];
    assert!(
        (median - 1.0 / 90.0).abs() < 0.001,
        "median curvature {median}"
    );
}

#[test]
fn progress_is_rewarded_metre_by_metre_and_a_lap_ends_the_episode() {
    let mut env = Env::new(oval()).unwrap();
    let mut total_progress = 0.0;
    let mut total_reward = 0.0;
    let mut last = None;
    let mut time = 0.0;
    for _ in 0..10_000 {
        let step = env.step(driver(env.obs()));
        let took = step.info.time - std::mem::replace(&mut time, step.info.time);
        assert_eq!(step.info.wall_hits, 0, "the driver keeps off the walls");
        total_progress += step.info.progress;
        total_reward += step.reward;
        let expected = 0.1 * step.info.progress - took + if step.terminated { 100.0 } else { 0.0 };
        assert!((step.reward - expected).abs() < 1e-9, "{step:?}");
        if step.terminated || step.truncated {
            last = Some(step);
            break;
        }
    }
    let last = last.expect("the episode ended");
    assert!(last.terminated && !last.truncated, "{last:?}");
    assert_eq!(last.info.laps, 1);
    // A lap of the oval: 2 × 400 m + 2π × 90 m = 1365.5 m (and the grid is behind the line).
    let lap = 800.0 + 2.0 * std::f64::consts::PI * 90.0;
    assert!(
        total_progress > lap - 5.0 && total_progress < lap + 40.0,
        "{total_progress} m"
    );
    let time = last.info.finish_time.unwrap();
    assert!((total_reward - (0.1 * total_progress - time + 100.0)).abs() < 0.011);
    assert!(last.obs[16] > 0.99, "progress {}", last.obs[16]);
    assert!(time > 30.0 && time < 60.0, "lap time {time}");
    // After the end, a step changes nothing.
    let after = env.step([0.0, 1.0, 0.0]);
    assert_eq!(after.reward, 0.0);
    assert_eq!(after.obs, last.obs);
}

#[test]
fn a_wall_hit_costs_its_impact_speed_and_the_time_limit_truncates() {
    let mut config = oval();
    config.max_time = Some(8.0);
    let mut env = Env::new(config).unwrap();
    let (mut hits, mut penalty) = (0, 0.0);
    let mut end = None;
    for _ in 0..1000 {
        // Full throttle and full left: into the inner wall.
        let step = env.step([1.0, 1.0, 0.0]);
        if step.info.wall_hits > 0 {
            hits += step.info.wall_hits;
            penalty +=
                step.reward - 0.1 * step.info.progress + 0.02 + 10.0 * f64::from(step.info.resets);
            assert!(step.info.impact_speed > 0.0);
        }
        if step.truncated {
            end = Some(step);
            break;
        }
    }
    assert!(hits > 0, "it hit the wall");
    assert!(penalty < 0.0, "the hits cost {penalty}");
    let end = end.expect("truncated");
    assert!(!end.terminated);
    assert!((end.info.time - 8.0).abs() < 0.03, "{}", end.info.time);
}

#[test]
fn analogue_pedals_act_at_once_and_keys_ramp() {
    let mut analog = Env::new(oval()).unwrap();
    analog.step([0.0, 1.0, 0.0]);
    let state = analog
        .race()
        .world()
        .car(analog.race().player())
        .unwrap()
        .state();
    assert_eq!(state.throttle, 1.0);
    let mut config = oval();
    config.shaping = Shaping::Keys;
    let mut keys = Env::new(config).unwrap();
    keys.step([0.0, 1.0, 0.0]);
    let state = keys
        .race()
        .world()
        .car(keys.race().player())
        .unwrap()
        .state();
    // The Boxster's pedal rises at 3/s: 0.06 after two 0.01 s steps.
    assert!((state.throttle - 0.06).abs() < 1e-9, "{}", state.throttle);
}

fn run(env: &mut Env, seed: u64, steps: usize) -> Vec<[f32; OBS_LEN]> {
    let mut out = vec![env.reset(seed).unwrap()];
    for k in 0..steps {
        let a = driver(env.obs());
        let wobble = ((k % 37) as f32 - 18.0) / 60.0;
        out.push(env.step([a[0] + wobble, a[1], a[2]]).obs);
    }
    out
}

#[test]
fn the_same_seed_and_actions_give_the_same_observations_bit_for_bit() {
    let mut config = oval();
    config.mode = EnvMode::Race;
    config.opponents = 3;
    let mut a = Env::new(config.clone()).unwrap();
    let mut b = Env::new(config).unwrap();
    let bits =
        |v: Vec<[f32; OBS_LEN]>| -> Vec<u32> { v.iter().flatten().map(|x| x.to_bits()).collect() };
    let first = bits(run(&mut a, 11, 600));
    // b runs another episode first: nothing carries over.
    run(&mut b, 5, 300);
    assert_eq!(first, bits(run(&mut b, 11, 600)));
    // The seed draws the opponents: another seed, another race around the player.
    let pos = |e: &Env| e.race().world().cars()[1].position();
    run(&mut a, 11, 600);
    let p11 = pos(&a);
    run(&mut a, 12, 600);
    assert_ne!(p11, pos(&a));
}

#[test]
fn a_vector_of_environments_equals_the_same_environments_stepped_one_by_one() {
    let mut config = oval();
    config.max_time = Some(3.0); // short episodes, so autoresets happen
    config.opponents = 1;
    let n = 5;
    let mut vector = VecEnv::new(&config, n).unwrap();
    let mut obs = vec![0.0f32; n * OBS_LEN];
    vector.reset(100, &mut obs).unwrap();
    let mut serial: Vec<Env> = (0..n).map(|_| Env::new(config.clone()).unwrap()).collect();
    for (i, env) in serial.iter_mut().enumerate() {
        assert_eq!(
            &obs[i * OBS_LEN..(i + 1) * OBS_LEN],
            &env.reset(100 + i as u64).unwrap()
        );
    }
    let (mut rewards, mut term, mut trunc) = (vec![0.0; n], vec![false; n], vec![false; n]);
    let mut resets = 0;
    let mut pending = vec![false; n];
    for k in 0..400 {
        let actions: Vec<f32> = (0..n)
            .flat_map(|i| [((i + k) % 7) as f32 / 7.0 - 0.4, 1.0, 0.0])
            .collect();
        vector
            .step(&actions, &mut obs, &mut rewards, &mut term, &mut trunc)
            .unwrap();
        for (i, env) in serial.iter_mut().enumerate() {
            if pending[i] {
                // The vector reset this one with a seed of its own; follow it.
                resets += 1;
                let seed = vector.seeds().nth(i).unwrap();
                assert_eq!(seed, vector.envs().nth(i).unwrap().race().config().seed);
                let fresh = env.reset(seed).unwrap();
                assert_eq!(&obs[i * OBS_LEN..(i + 1) * OBS_LEN], &fresh);
                assert_eq!((rewards[i], term[i], trunc[i]), (0.0, false, false));
                pending[i] = false;
                continue;
            }
            let step = env.step([actions[3 * i], actions[3 * i + 1], actions[3 * i + 2]]);
            assert_eq!(
                &obs[i * OBS_LEN..(i + 1) * OBS_LEN],
                &step.obs,
                "env {i} step {k}"
            );
            assert_eq!(rewards[i].to_bits(), step.reward.to_bits());
            assert_eq!((term[i], trunc[i]), (step.terminated, step.truncated));
            pending[i] = step.terminated || step.truncated;
        }
    }
    assert!(
        resets >= n,
        "episodes of 3 s end and restart: {resets} resets"
    );
    // The wrong number of actions is an error, not a panic.
    let err = vector.step(&[0.0; 3], &mut obs, &mut rewards, &mut term, &mut trunc);
    assert!(
        matches!(
            err,
            Err(EnvError::Shape {
                expected: 15,
                got: 3,
                ..
            })
        ),
        "{err:?}"
    );
}

#[test]
fn impossible_settings_are_refused_by_name() {
    let mut config = oval();
    config.frame_skip = 0;
    let err = Env::new(config).unwrap_err().to_string();
    assert!(err.contains("frame_skip"), "{err}");
    let mut config = oval();
    config.mode = EnvMode::Trial;
    config.opponents = 2;
    assert!(
        Env::new(config)
            .unwrap_err()
            .to_string()
            .contains("opponents")
    );
    let mut config = oval();
    config.laps = 0;
    assert!(Env::new(config).unwrap_err().to_string().contains("laps"));
    let mut config = oval();
    config.ray_range = f64::NAN;
    assert!(
        Env::new(config)
            .unwrap_err()
            .to_string()
            .contains("ray_range")
    );
    assert!(VecEnv::new(&oval(), 0).is_err());
}

/// The total reward and the time of one lap driven by `policy` in the environment `config`.
fn one_lap_of(config: EnvConfig, policy: impl Fn(&[f32; OBS_LEN]) -> [f32; 3]) -> (f64, f64) {
    let mut env = Env::new(config).unwrap();
    let mut total = 0.0;
    for _ in 0..20_000 {
        let step = env.step(policy(env.obs()));
        total += step.reward;
        if step.terminated || step.truncated {
            assert!(step.terminated, "the lap was not finished: {step:?}");
            return (total, step.info.finish_time.unwrap());
        }
    }
    panic!("the episode never ended");
}

#[test]
fn holding_the_wall_scores_less_per_lap_than_driving_the_line() {
    holding_the_wall_scores_less(oval());
}

#[test]
fn holding_the_wall_scores_less_per_lap_than_driving_the_line_with_the_tyre_model() {
    let mut config = oval();
    config.params = std::sync::Arc::new(carsim_core::CarParams {
        model: carsim_core::CarModel::Std,
        ..carsim_core::CarParams::boxster_s()
    });
    holding_the_wall_scores_less(config);
}

fn holding_the_wall_scores_less(config: EnvConfig) {
    // Full throttle and no steering: the car rides the outer wall round both turns, which
    // scraping makes slower than the road (it was the best policy when walls cost nothing).
    let (wall, wall_time) = one_lap_of(config.clone(), |_| [0.0, 1.0, 0.0]);
    let (line, line_time) = one_lap_of(config, driver);
    println!(
        "holding the wall: {wall:.1} in {wall_time:.1} s; the line: {line:.1} in {line_time:.1} s"
    );
    assert!(
        wall < line && wall_time > line_time,
        "holding the wall: {wall:.1} in {wall_time:.1} s; driving the line: {line:.1} in \
         {line_time:.1} s"
    );
}
