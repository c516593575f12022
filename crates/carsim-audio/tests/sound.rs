//! The sound, tested on rendered buffers (no device): the engine's pitch follows the rpm,
//! nothing clicks, the loop repeats to the sample, loudness follows impact speed, slip and
//! distance, the volumes and mute work, and an offline render is deterministic.

// Reference values (the FFT's window) come from the platform's own functions.
#![allow(clippy::disallowed_methods)]

use std::sync::Arc;

use carsim_audio::{
    CarSound, Listener, Mixer, SAMPLE_RATE,
    music::{MUSIC_BANDWIDTH, MusicPlayer, Score, Theme},
    voices::{ENGINE_BANDWIDTH, EngineVoice, TyreVoice, squeal_level},
};
use nalgebra::Vector3;
use rustfft::{FftPlanner, num_complex::Complex};

const FS: f64 = SAMPLE_RATE as f64;

fn render_engine(voice: &mut EngineVoice, samples: usize) -> Vec<f64> {
    (0..samples).map(|_| voice.sample()).collect()
}

/// The frequency of the strongest component of `signal` (Hann window, zero-padded to 2¹⁶
/// points: bins of 0.73 Hz), Hz.
fn peak_frequency(signal: &[f64]) -> f64 {
    let n = 1 << 16;
    let mut buffer: Vec<Complex<f64>> = (0..n)
        .map(|k| {
            let x = signal.get(k).copied().unwrap_or(0.0);
            let w = if k < signal.len() {
                0.5 - 0.5 * (std::f64::consts::TAU * k as f64 / signal.len() as f64).cos()
            } else {
                0.0
            };
            Complex::new(x * w, 0.0)
        })
        .collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buffer);
    let (bin, _) = buffer[1..n / 2]
        .iter()
        .enumerate()
        .map(|(k, c)| (k + 1, c.norm()))
        .fold((0, 0.0), |best, b| if b.1 > best.1 { b } else { best });
    bin as f64 * FS / n as f64
}

fn rms(signal: &[f64]) -> f64 {
    (signal.iter().map(|x| x * x).sum::<f64>() / signal.len() as f64).sqrt()
}

#[test]
fn the_engine_sounds_at_its_firing_frequency_from_idle_to_redline() {
    for rpm in [800.0, 1_500.0, 3_000.0, 4_500.0, 6_000.0, 7_200.0] {
        for throttle in [0.0, 1.0] {
            let mut engine = EngineVoice::new(rpm, 1);
            engine.set(rpm, throttle);
            render_engine(&mut engine, 9_600); // settle 0.2 s
            let window = render_engine(&mut engine, 4_800); // 0.1 s
            let found = peak_frequency(&window);
            let expected = rpm / 20.0;
            assert!(
                (found - expected).abs() <= 0.03 * expected,
                "{rpm} rpm, throttle {throttle}: peak at {found:.1} Hz, expected {expected:.1}"
            );
        }
    }
}

/// The largest second difference |x[n+1] − 2x[n] + x[n−1]| a signal band-limited to
/// `bandwidth` Hz can have. For x = Σ aₖ sin(2π fₖ t + φₖ) the second difference of each part
/// is at most aₖ·(2π fₖ/fs)², so the whole is at most (2π B/fs)²·Σaₖ; Σaₖ is taken as twice
/// the signal's peak (a sum of harmonics and filtered noise is never more than that much
/// below its parts' total here). A click, a signal stopping or jumping from one sample to the
/// next by h, has a second difference of about h: at 3 kHz the bound is 0.31× the peak, at
/// 4 kHz 0.55×, so a cut at a loud sample breaks it.
fn click_bound(bandwidth: f64, peak: f64) -> f64 {
    let w = std::f64::consts::TAU * bandwidth / FS;
    w * w * 2.0 * peak
}

fn largest_step(signal: &[f64]) -> (usize, f64) {
    signal
        .windows(3)
        .enumerate()
        .map(|(k, w)| (k + 1, (w[2] - 2.0 * w[1] + w[0]).abs()))
        .fold((0, 0.0), |best, s| if s.1 > best.1 { s } else { best })
}

fn peak(signal: &[f64]) -> f64 {
    signal.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// The signal stopped dead (no fade) at its loudest sample in `region`: the cut a mixer
/// without crossfades would make.
fn cut_at_loudest(signal: &[f64], region: std::ops::Range<usize>) -> Vec<f64> {
    let at = region
        .clone()
        .max_by(|&a, &b| signal[a].abs().total_cmp(&signal[b].abs()))
        .unwrap_or(region.start);
    let mut cut = signal[..=at].to_vec();
    cut.extend(std::iter::repeat_n(0.0, 100));
    cut
}

#[test]
fn an_rpm_sweep_and_a_gear_shift_do_not_click_and_a_hard_cut_would() {
    let mut engine = EngineVoice::new(800.0, 3);
    let mut signal = Vec::new();
    // 3 s from idle to 7500 rpm at full throttle, the rpm set every 10 ms as the physics does.
    for k in 0..300 {
        engine.set(800.0 + 6_700.0 * k as f64 / 300.0, 1.0);
        signal.extend(render_engine(&mut engine, 480));
    }
    // A shift: the rpm drops from 7500 to 5100 in one step, the load dips.
    engine.shift();
    engine.set(5_100.0, 1.0);
    signal.extend(render_engine(&mut engine, 48_000));
    let bound = click_bound(ENGINE_BANDWIDTH, peak(&signal));
    let (at, step) = largest_step(&signal);
    assert!(
        step <= bound,
        "a step of {step:.4} at sample {at} (bound {bound:.4})"
    );
    // The detector catches a cut: the engine stopped dead.
    let cut = cut_at_loudest(&signal, signal.len() - 2_000..signal.len());
    let (_, cut_step) = largest_step(&cut[cut.len() - 200..]);
    assert!(
        cut_step > bound,
        "a hard cut ({cut_step:.4}) must break the bound ({bound:.4})"
    );
}

fn play(score: Arc<Score>, samples: u64) -> Vec<f64> {
    let mut player = MusicPlayer::new(score);
    (0..samples).map(|_| player.sample().0).collect()
}

#[test]
fn the_music_runs_from_the_intro_into_the_loop_and_round_it_without_a_click() {
    for theme in [Theme::Race, Theme::Menu] {
        let score = Arc::new(theme.score().unwrap());
        let (intro, looped) = (score.intro.length, score.looped.length);
        let signal = play(Arc::clone(&score), intro + 2 * looped + 1_000);
        let bound = click_bound(MUSIC_BANDWIDTH, peak(&signal));
        for seam in [intro, intro + looped, intro + 2 * looped] {
            let s = seam as usize;
            let (_, step) = largest_step(&signal[s - 200..s + 200]);
            assert!(
                step <= bound,
                "{theme:?}: a step of {step:.4} at the seam {seam} (bound {bound:.4})"
            );
        }
        let (at, step) = largest_step(&signal);
        assert!(
            step <= bound,
            "{theme:?}: a step of {step:.4} at {at} (bound {bound:.4})"
        );
        // A loop that stopped (or restarted) without a crossfade at a loud moment is caught.
        let end = (intro + looped) as usize;
        let cut = cut_at_loudest(&signal, intro as usize..end);
        assert!(
            largest_step(&cut[cut.len() - 300..]).1 > bound,
            "{theme:?}: the cut must be caught"
        );
    }
}

#[test]
fn the_loop_repeats_to_the_sample_and_chunks_render_as_one() {
    let score = Arc::new(Theme::Race.score().unwrap());
    let (intro, looped) = (score.intro.length as usize, score.looped.length as usize);
    let whole = play(Arc::clone(&score), (intro + 3 * looped) as u64);
    // Each pass of the loop after the first follows a pass of the loop: they are identical.
    let second = &whole[intro + looped..intro + 2 * looped];
    let third = &whole[intro + 2 * looped..intro + 3 * looped];
    assert!(
        second
            .iter()
            .zip(third)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    assert!(rms(second) > 0.02, "the loop is not silent");
    // Rendering in uneven chunks gives the same samples as rendering in one go.
    let mut mixer_whole = Mixer::new();
    mixer_whole.play_music(Some(Arc::clone(&score)));
    let mut mixer_chunks = mixer_whole.clone();
    let total = 2 * (intro + looped + 5_000);
    let mut one = vec![0.0f32; total];
    mixer_whole.render(&mut one);
    let mut chunked = Vec::with_capacity(total);
    let mut left = total;
    for size in [2, 1_000, 7_778, 96_000].into_iter().cycle() {
        if left == 0 {
            break;
        }
        let n = size.min(left);
        let mut chunk = vec![0.0f32; n];
        mixer_chunks.render(&mut chunk);
        chunked.extend(chunk);
        left -= n;
    }
    assert!(
        one.iter()
            .zip(&chunked)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

fn car_at(position: Vector3<f64>, rpm: f64) -> CarSound {
    CarSound {
        position,
        velocity: Vector3::zeros(),
        rpm,
        throttle: 1.0,
        lateral_slip: 0.0,
        wheelspin: false,
    }
}

fn mixed(mixer: &mut Mixer, seconds: f64) -> Vec<f64> {
    let mut out = vec![0.0f32; 2 * (seconds * FS) as usize];
    mixer.render(&mut out);
    out.iter().map(|&s| f64::from(s)).collect()
}

#[test]
fn crashes_are_louder_the_harder_the_hit() {
    let loudness = |speed: f64| {
        let mut mixer = Mixer::new();
        mixer.update(&[], Listener::default());
        mixer.crash(0, speed, Vector3::new(3.0, 0.0, 0.0));
        let sound = mixed(&mut mixer, 2.0);
        (rms(&sound), peak(&sound))
    };
    let speeds = [1.0, 3.0, 6.0, 11.0, 16.0, 28.0];
    let levels: Vec<(f64, f64)> = speeds.iter().map(|&s| loudness(s)).collect();
    for (pair, speed) in levels.windows(2).zip(&speeds[1..]) {
        assert!(pair[1].0 > pair[0].0, "RMS at {speed} m/s: {:?}", levels);
    }
    assert!(levels[0].0 > 0.0);
    assert_eq!(loudness(0.2), (0.0, 0.0), "a touch makes no sound");
}

#[test]
fn the_squeal_rises_with_slip_and_wheelspin() {
    let loudness = |level: f64| {
        let mut tyres = TyreVoice::new(5);
        tyres.set(level);
        let signal: Vec<f64> = (0..48_000).map(|_| tyres.sample()).collect();
        rms(&signal[12_000..])
    };
    let slips = [0.0, 0.5, 1.0, 2.0, 3.0, 4.0];
    let levels: Vec<f64> = slips
        .iter()
        .map(|&s| loudness(squeal_level(s, false)))
        .collect();
    assert_eq!(levels[0], 0.0, "no slip, no squeal");
    for pair in levels[1..].windows(2) {
        assert!(pair[1] > pair[0], "{levels:?}");
    }
    assert!(
        loudness(squeal_level(0.0, true)) > levels[2],
        "wheelspin squeals"
    );
}

#[test]
fn a_car_200_m_away_is_quieter_than_the_players() {
    let loudness = |distance: f64| {
        let mut mixer = Mixer::new();
        mixer.update(
            &[car_at(Vector3::new(distance, 0.0, 0.0), 4_000.0)],
            Listener::default(),
        );
        rms(&mixed(&mut mixer, 1.0)[48_000..])
    };
    let (near, far) = (loudness(6.0), loudness(200.0));
    assert!(far < 0.1 * near, "near {near}, far {far}");
}

#[test]
fn the_volumes_scale_the_output_and_mute_silences_it() {
    let score = Arc::new(Theme::Race.score().unwrap());
    let setup = |music: f64, effects: f64| {
        let mut mixer = Mixer::new();
        mixer.set_music_volume(music);
        mixer.set_effects_volume(effects);
        mixer.play_music(Some(Arc::clone(&score)));
        mixer.update(
            &[car_at(Vector3::new(6.0, 0.0, 0.0), 3_000.0)],
            Listener::default(),
        );
        mixer
    };
    let level = |mut mixer: Mixer| rms(&mixed(&mut mixer, 3.0)[192_000..]);
    let both = level(setup(1.0, 1.0));
    let music_only = level(setup(1.0, 0.0));
    let effects_only = level(setup(0.0, 1.0));
    let half = level(setup(0.5, 0.5));
    assert!(music_only > 0.0 && effects_only > 0.0);
    assert!(
        (half / both - 0.5).abs() < 0.02,
        "half volume: {half} of {both}"
    );
    assert_eq!(level(setup(0.0, 0.0)), 0.0);
    let mut muted = setup(1.0, 1.0);
    muted.set_muted(true);
    let sound = mixed(&mut muted, 1.0);
    assert!(
        sound[48_000..].iter().all(|&s| s == 0.0),
        "mute is silence after its fade"
    );
}

#[test]
fn an_offline_render_is_the_same_every_time() {
    let a = carsim_audio::render_demo().unwrap();
    let b = carsim_audio::render_demo().unwrap();
    assert_eq!(a.len(), b.len());
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
    let seconds = a.len() as f64 / 2.0 / FS;
    assert!((60.0..70.0).contains(&seconds), "{seconds} s");
    assert!(a.iter().all(|s| s.abs() <= 1.0), "no clipping");
}

#[test]
fn scores_are_checked_and_errors_name_the_file() {
    for theme in [Theme::Menu, Theme::Race] {
        let score = theme.score().unwrap();
        assert!(score.looped.length > 0 && !score.looped.notes.is_empty());
    }
    let base = "title = \"t\"\ntempo = 120\n[instruments.a]\nwave = \"saw\"\ngain = 0.5\nattack = 0.01\ndecay = 0.1\nsustain = 0.5\nrelease = 0.1\n";
    for (extra, expected) in [
        (
            "[[loop]]\ninstrument = \"b\"\npattern = \"C4\"\n",
            "no instrument named \"b\"",
        ),
        (
            "[[loop]]\ninstrument = \"a\"\npattern = \"H4\"\n",
            "\"H4\" is not a note",
        ),
        (
            "[[loop]]\ninstrument = \"a\"\npattern = \"- C4\"\n",
            "'-' holds nothing",
        ),
        (
            "[[loop]]\ninstrument = \"a\"\npattern = \"C4 .\"\n[[loop]]\ninstrument = \"a\"\npattern = \"C4\"\n",
            "1 steps where the section's other parts have 2",
        ),
    ] {
        let err = Score::parse(&format!("{base}{extra}"), "x.toml")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("x.toml: invalid score:") && err.contains(expected),
            "{err}"
        );
    }
    let odd = base.replace("tempo = 120", "tempo = 123")
        + "[[loop]]\ninstrument = \"a\"\npattern = \"C4\"\n";
    let err = Score::parse(&odd, "x.toml").unwrap_err().to_string();
    assert!(err.contains("whole number"), "{err}");
}

#[test]
fn the_tyre_models_squeal_follows_its_tyres_slip() {
    use carsim_audio::car_sound;
    // The tyre model's car on the oval: quiet rolling straight, squealing when the steering
    // asks more than the grip and when the wheels lock.
    let params = carsim_core::CarParams {
        model: carsim_core::CarModel::Std,
        ..carsim_core::CarParams::boxster_s()
    };
    let track = carsim_world::bundled_track("oval").unwrap();
    let config = carsim_race::RaceConfig::default()
        .with_opponents(0)
        .with_countdown(0.0)
        .with_player(carsim_race::PlayerDriver::External);
    let mut race = carsim_race::Race::new(track, params, config).unwrap();
    let player = race.player();
    let drive = |race: &mut carsim_race::Race, controls: carsim_core::Controls, steps| {
        let mut loudest: f64 = 0.0;
        for _ in 0..steps {
            race.set_controls(player, controls).unwrap();
            race.step();
            let car = race.world().car(player).unwrap();
            let sound = car_sound(car);
            loudest = loudest.max(squeal_level(sound.lateral_slip, sound.wheelspin));
        }
        (loudest, race.world().car(player).unwrap().state().speed)
    };
    let gentle = carsim_core::Controls {
        throttle: 0.5,
        analog: true,
        ..Default::default()
    };
    let (rolling, speed) = drive(&mut race, gentle, 600);
    assert!(
        speed > 15.0 && rolling < 0.05,
        "rolling at {speed:.1} m/s squeals {rolling}"
    );
    let hard = carsim_core::Controls {
        throttle: 0.5,
        steer: 1.0,
        analog: true,
        ..Default::default()
    };
    let (sliding, _) = drive(&mut race, hard, 80);
    assert!(sliding > 0.5, "a slide squeals only {sliding}");
    // Locking the wheels squeals too.
    let (rolled, _) = drive(&mut race, gentle, 400);
    assert!(rolled >= 0.0);
    let stop = carsim_core::Controls {
        brake: 1.0,
        analog: true,
        ..Default::default()
    };
    let (locked, _) = drive(&mut race, stop, 60);
    assert!(locked >= 0.35, "locked wheels squeal only {locked}");
}
