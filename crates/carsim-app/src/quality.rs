//! The picture's quality, adapted to the machine: at "auto", the frame times choose the motion
//! blur's samples and whether it is on, whether the scene has its detail (the sun's shadows,
//! the ground's texture), then the render scale (the share of the window's width and height
//! the scene is drawn at before it is scaled up; the HUD and menus stay sharp), and last the
//! draw distance. A
//! software renderer on two cores draws a 1280×720 frame with all of it at about 18 frames a
//! second, without the blur at about 27, and without the detail too at about 36.

use std::time::Duration;

/// What the player chose.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quality {
    /// The frame times choose (the default).
    Auto,
    /// Full scale, motion blur as set.
    High,
    /// The lowest step: half scale, no motion blur.
    Low,
}

impl Quality {
    /// From its name: "auto", "high" or "low".
    pub fn parse(name: &str) -> Option<Quality> {
        match name {
            "auto" => Some(Quality::Auto),
            "high" => Some(Quality::High),
            "low" => Some(Quality::Low),
            _ => None,
        }
    }

    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Quality::Auto => "auto",
            Quality::High => "high",
            Quality::Low => "low",
        }
    }

    /// The next choice, for the settings' ‹ › (`by` +1 or −1).
    pub fn step(self, by: i32) -> Quality {
        const ORDER: [Quality; 3] = [Quality::Auto, Quality::High, Quality::Low];
        let k = ORDER.iter().position(|q| *q == self).unwrap_or(0) as i32;
        ORDER[(k + by).rem_euclid(3) as usize]
    }
}

/// One step of quality: the render scale, whether the motion blur may be on and its samples,
/// and whether the scene has its detail (the cars' shadows from the sun and the ground's texture).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QualityLevel {
    /// The scene's share of the window's width and height.
    pub render_scale: f64,
    /// Whether the motion blur may be on (it still follows the player's own setting).
    pub motion_blur: bool,
    /// The most samples the motion blur takes along a trail (2 to 6).
    pub blur_samples: u8,
    /// Whether the cars cast shadows from the sun (otherwise a blob under each).
    pub sun_shadows: bool,
    /// Whether the ground is textured.
    pub ground_texture: bool,
    /// How far the scenery and the track are drawn, m (`None`: all in view), with the fog
    /// thickened to hide where they end.
    pub draw_distance: Option<f64>,
}

/// The steps, best first: the motion blur's samples halve, then the blur goes, at full scale,
/// then the ground's texture, then the sun's shadows, then the scale comes down, and last the
/// draw distance. Measured under Xvfb on lavapipe (1280×720, two cores), the blur took a
/// third of the frame (52.5 ms against 32.8 without), the shadows and the texture 10 ms of 24,
/// while half scale without blur (24–30 FPS) was no faster than full scale without it
/// (27–35 FPS): below full scale the scene is drawn offscreen and scaled up, which costs
/// about what the smaller scene saves there. The smaller scales stay for machines whose frame
/// is bound by the pixels it shades.
pub const LEVELS: [QualityLevel; 9] = [
    level(1.0, 6, DETAILED),
    level(1.0, 3, DETAILED),
    level(1.0, 0, DETAILED),
    level(1.0, 0, SHADOWS),
    level(1.0, 0, PLAIN),
    level(0.85, 0, PLAIN),
    level(0.7, 0, PLAIN),
    level(0.5, 0, PLAIN),
    QualityLevel {
        draw_distance: Some(LAST_DRAW_DISTANCE),
        ..level(0.5, 0, PLAIN)
    },
];

/// The scene's detail of a level: (the sun's shadows, the ground's texture).
const DETAILED: (bool, bool) = (true, true);
const SHADOWS: (bool, bool) = (true, false);
const PLAIN: (bool, bool) = (false, false);

/// The level [`Quality::Low`] holds: half scale, no blur, no detail, all the scenery.
const LOW: usize = 7;

/// The draw distance of the last step, m: a slow machine bound by the vertices it draws sees
/// the road ahead and what is near it, in a thicker fog.
const LAST_DRAW_DISTANCE: f64 = 600.0;

/// A level: its render scale, the motion blur's most samples (0: no blur) and the detail, with
/// everything in view drawn.
const fn level(
    render_scale: f64,
    blur_samples: u8,
    (sun_shadows, ground_texture): (bool, bool),
) -> QualityLevel {
    QualityLevel {
        render_scale,
        motion_blur: blur_samples > 0,
        blur_samples: if blur_samples > 0 { blur_samples } else { 6 },
        sun_shadows,
        ground_texture,
        draw_distance: None,
    }
}

/// The frame time aimed at: 30 frames a second.
pub const TARGET_FRAME: Duration = Duration::from_micros(33_333);

/// Frames judged together: the median of a window ignores a single slow frame (a shader
/// compiled, a file saved).
const WINDOW: usize = 15;
/// Frames left alone after a change, so a step is judged on frames drawn at it.
const SETTLE: usize = 10;
/// A step up is taken only if the frames, scaled by the pixels it adds, would take no more
/// than this share of the target: margin enough that the step is not taken back at once.
const HEADROOM: f64 = 0.75;
/// After a step up had to be taken back, that step is not tried again for this many windows.
const BACKOFF_WINDOWS: u32 = 40;
/// After a step up from the bottom showed that the step below pays, it is not tried again for
/// this many windows (about three minutes at 30 frames a second), nor a step below a level it
/// showed to be enough for as long.
const PROBE_BACKOFF_WINDOWS: u32 = 400;
/// A step down pays if the frames after it saved at least this share of what the level's cost
/// promised (a smaller scale that only adds the pass scaling it up saves nothing, and is taken
/// back; the blur's fewer samples promise little, and keep what they save).
const PAID: f64 = 0.5;

/// Chooses the quality level from frame times.
#[derive(Debug, Clone)]
pub struct QualityController {
    quality: Quality,
    level: usize,
    frames: Vec<Duration>,
    settle: usize,
    /// The last step taken up, while it might still prove too slow.
    last_raise: Option<usize>,
    /// Levels better than this one (lower indices) are not tried until `backoff` windows have
    /// passed.
    ceiling: usize,
    backoff: u32,
    /// The last step taken down, from which level and at what median (s), until the first
    /// window at the new level says whether it paid.
    last_drop: Option<(usize, f64)>,
    /// Levels worse than this one (higher indices) are not tried until `floor_backoff`
    /// windows have passed: going down to them made the frames no faster.
    floor: usize,
    floor_backoff: u32,
    /// A step up from the lowest level allowed, taken while even that was too slow to see
    /// whether the step below it pays on its own: the level it came from and its median (s).
    probe: Option<(usize, f64)>,
    /// No probe is taken until this many windows have passed.
    probe_backoff: u32,
    lowest: usize,
}

impl QualityController {
    /// A controller for the player's choice, starting at full quality (or at the lowest
    /// step for [`Quality::Low`]).
    pub fn new(quality: Quality) -> Self {
        let level = if quality == Quality::Low { LOW } else { 0 };
        QualityController {
            quality,
            level,
            frames: Vec::with_capacity(WINDOW),
            settle: SETTLE,
            last_raise: None,
            ceiling: 0,
            backoff: 0,
            last_drop: None,
            floor: LEVELS.len() - 1,
            floor_backoff: 0,
            probe: None,
            probe_backoff: 0,
            lowest: level,
        }
    }

    /// The player's choice.
    pub fn quality(&self) -> Quality {
        self.quality
    }

    /// The level to draw at now.
    pub fn level(&self) -> QualityLevel {
        LEVELS[self.level]
    }

    /// The lowest level drawn at so far.
    pub fn lowest(&self) -> QualityLevel {
        LEVELS[self.lowest]
    }

    /// Counts a frame that took `elapsed`; at "auto", steps down when a window's median is
    /// slower than 30 frames a second (to the first step whose pixels should fit), up one
    /// step when the step above would still be well within it, and, at the lowest step
    /// allowed with frames still too slow, up one step for a window to see whether the step
    /// below pays. Returns whether the level changed.
    pub fn frame(&mut self, elapsed: Duration) -> bool {
        if self.quality != Quality::Auto {
            return false;
        }
        if self.settle > 0 {
            self.settle -= 1;
            return false;
        }
        self.frames.push(elapsed);
        if self.frames.len() < WINDOW {
            return false;
        }
        self.frames.sort_unstable();
        let median = self.frames[WINDOW / 2].as_secs_f64();
        self.frames.clear();
        self.backoff = self.backoff.saturating_sub(1);
        if self.backoff == 0 {
            self.ceiling = 0;
        }
        self.floor_backoff = self.floor_backoff.saturating_sub(1);
        if self.floor_backoff == 0 {
            self.floor = LEVELS.len() - 1;
        }
        self.probe_backoff = self.probe_backoff.saturating_sub(1);
        let target = TARGET_FRAME.as_secs_f64();
        let before = self.level;
        // A drop of several steps pays as a whole even where its last step saves nothing (the
        // blur's share pays for it), and then nothing says to leave that step, since the
        // frames are too slow to step up: so one step up from the bottom is tried, and kept
        // if the frames grew by less than half what the step promised to save.
        if let Some((low, was)) = self.probe.take() {
            let up = self.level;
            if median <= was * (1.0 + PAID * (cost(up) / cost(low) - 1.0)) {
                self.floor = up;
                self.floor_backoff = PROBE_BACKOFF_WINDOWS;
            } else {
                self.level = low;
                self.probe_backoff = PROBE_BACKOFF_WINDOWS;
            }
            self.settle = SETTLE;
            return self.level != before;
        }
        // A step down that made the frames no faster (where the scene's pixels are not what
        // limits the frame, a smaller scale only adds the pass that scales it up) is taken
        // back, and nothing below it is tried for a while.
        if let Some((from, was)) = self.last_drop.take()
            && median >= was * (1.0 - PAID * (1.0 - cost(self.level) / cost(from)))
        {
            self.level = from;
            self.floor = from;
            self.floor_backoff = BACKOFF_WINDOWS;
            self.settle = SETTLE;
            return true;
        }
        if median > target && self.level < self.floor {
            // A step up that proves too slow is not tried again for a while: no see-saw.
            if self.last_raise == Some(self.level) {
                self.ceiling = self.level + 1;
                self.backoff = BACKOFF_WINDOWS;
            }
            // Straight to the first step that should fit, judged by the pixels it saves, so a
            // slow machine is not left slow for a step a second.
            let current = cost(self.level);
            let from = self.level;
            self.level = (self.level + 1..=self.floor)
                .find(|&l| median * cost(l) / current <= target)
                .unwrap_or(self.floor);
            self.last_raise = None;
            self.last_drop = Some((from, median));
        } else if median > target
            && self.level == self.floor
            && self.level > self.ceiling
            && self.probe_backoff == 0
        {
            self.probe = Some((self.level, median));
            self.level -= 1;
        } else if self.level > self.ceiling {
            let up = self.level - 1;
            if median * cost(up) / cost(self.level) < HEADROOM * target {
                self.level = up;
                self.last_raise = Some(up);
            }
        }
        if self.level != before {
            self.settle = SETTLE;
            self.lowest = self.lowest.max(self.level);
        }
        self.level != before
    }
}

/// A level's cost, from the frame's parts measured on lavapipe as shares of a frame with the
/// blur and without the detail: a fixed 30 % (the HUD, presenting, the CPU's work), 32 % that
/// scales with the pixels the scene shades, 38 % for the motion blur at six samples (a fifth
/// of it the samples, the rest the pass itself: the `frame` bench drew 51.7 ms a frame with
/// six, 49.7 with three), 12 % for the ground's texture and 8 % for the sun's shadows.
fn cost(level: usize) -> f64 {
    let l = LEVELS[level];
    let blur = if l.motion_blur {
        0.38 * (0.8 + 0.2 * f64::from(l.blur_samples) / 6.0)
    } else {
        0.0
    };
    let texture = if l.ground_texture { 0.12 } else { 0.0 };
    let shadows = if l.sun_shadows { 0.08 } else { 0.0 };
    let detail = texture + shadows;
    // Vertex work: not measured to pay on lavapipe (drawing 300 m of cells left the frame rate
    // as it was), so a small share, and a step to it that saves nothing is taken back.
    let everything = if l.draw_distance.is_none() { 0.05 } else { 0.0 };
    0.3 + 0.32 * l.render_scale * l.render_scale + blur + detail + everything
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fake machine: a frame's time is its pixels' cost at the level, times how slow the
    /// machine is (1: full quality just makes 30 frames a second).
    fn run(controller: &mut QualityController, slowness: f64, frames: usize) -> Vec<usize> {
        let mut levels = Vec::new();
        for _ in 0..frames {
            let level = LEVELS
                .iter()
                .position(|l| *l == controller.level())
                .unwrap();
            let ms = 33.0 * slowness * cost(level) / cost(0);
            controller.frame(Duration::from_secs_f64(ms / 1e3));
            levels.push(level);
        }
        levels
    }

    fn changes(levels: &[usize]) -> usize {
        levels.windows(2).filter(|w| w[0] != w[1]).count()
    }

    #[test]
    fn slow_frames_lower_the_scale_until_thirty_frames_a_second_fit_then_it_holds() {
        let mut controller = QualityController::new(Quality::Auto);
        // Three times too slow at full quality (about 10 frames a second, as on lavapipe).
        let levels = run(&mut controller, 3.0, 600);
        let settled = *levels.last().unwrap();
        assert!(settled > 0, "it stepped down");
        let ms = 33.0 * 3.0 * cost(settled) / cost(0);
        assert!(
            ms <= 33.4 || settled == LEVELS.len() - 1,
            "it settled where frames take {ms:.1} ms"
        );
        // Once settled, it stays: no oscillation over the last 400 frames.
        assert_eq!(changes(&levels[200..]), 0, "{levels:?}");
    }

    #[test]
    fn when_frames_get_fast_again_the_scale_rises_back_to_full() {
        let mut controller = QualityController::new(Quality::Auto);
        run(&mut controller, 3.0, 300);
        assert!(controller.level().render_scale < 1.0);
        // A lighter scene (or a faster machine): full quality takes 15 ms.
        let levels = run(&mut controller, 0.45, 600);
        assert_eq!(controller.level(), LEVELS[0], "{levels:?}");
        assert_eq!(changes(&levels[300..]), 0);
        assert!(
            controller.lowest().render_scale < 1.0,
            "it remembers how low it went"
        );
    }

    #[test]
    fn where_only_the_blur_is_too_much_the_blur_goes_and_full_scale_stays() {
        // 45 ms a frame at full quality (lavapipe's 18–22 FPS): without the blur 28 ms fit.
        let mut controller = QualityController::new(Quality::Auto);
        let levels = run(&mut controller, 1.35, 600);
        assert_eq!(controller.level(), LEVELS[2], "{levels:?}");
        assert_eq!(controller.level().render_scale, 1.0);
        assert!(!controller.level().motion_blur);
        assert_eq!(changes(&levels), 1, "one step, taken once");
    }

    #[test]
    fn where_a_little_too_slow_the_blur_keeps_half_its_samples() {
        // 34 ms a frame at full quality; with three samples a trail, 32.9.
        let mut controller = QualityController::new(Quality::Auto);
        let levels = run(&mut controller, 1.03, 600);
        let settled = controller.level();
        assert_eq!(settled, LEVELS[1], "{levels:?}");
        assert!(settled.motion_blur && settled.blur_samples == 3 && settled.ground_texture);
        assert_eq!(changes(&levels[200..]), 0);
    }

    #[test]
    fn where_the_blur_alone_is_not_enough_the_texture_goes_next_and_the_shadows_stay() {
        // Without the blur 38 ms a frame, too slow; without the texture too, 33.
        let mut controller = QualityController::new(Quality::Auto);
        let levels = run(&mut controller, 1.65, 600);
        let settled = controller.level();
        assert_eq!(settled, LEVELS[3], "{levels:?}");
        assert!(!settled.motion_blur && !settled.ground_texture && settled.sun_shadows);
        assert_eq!(settled.render_scale, 1.0);
        assert_eq!(changes(&levels[200..]), 0);
    }

    #[test]
    fn a_machine_too_slow_even_at_half_scale_draws_less_of_the_scenery_if_that_pays() {
        // At half scale still 45 ms a frame: the last step, the draw distance, is taken.
        let mut controller = QualityController::new(Quality::Auto);
        run(&mut controller, 4.0, 600);
        assert_eq!(controller.level(), LEVELS[LEVELS.len() - 1]);
        assert!(controller.level().draw_distance.is_some());
        // Where drawing less saves nothing (lavapipe: the vertices are not what limits the
        // frame), the step is taken back to half scale with everything drawn: a machine
        // settled at half scale, whose scene then grows heavier.
        let mut controller = QualityController::new(Quality::Auto);
        run(&mut controller, 2.7, 600);
        assert_eq!(controller.level(), LEVELS[LOW]);
        let mut levels = Vec::new();
        for _ in 0..1_000 {
            let l = controller.level();
            let k = LEVELS.iter().position(|x| *x == l).unwrap();
            let pixels = 33.0 * 4.0 * cost(k.min(LOW)) / cost(0);
            controller.frame(Duration::from_secs_f64(pixels / 1e3));
            levels.push(k);
        }
        let at_low = levels[500..].iter().filter(|&&k| k == LOW).count();
        assert!(at_low * 10 >= 500 * 9, "{:?}", &levels[500..600]);
    }

    #[test]
    fn a_machine_too_slow_for_every_step_keeps_the_scenery_where_drawing_less_saves_nothing() {
        // Six times too slow at full quality: no step's estimate fits, so it goes straight to
        // the last. There drawing less of the scenery saves nothing (the frame costs what half
        // scale with everything drawn costs): the step is taken back, though the drop as a
        // whole paid, and nothing flips after.
        let mut controller = QualityController::new(Quality::Auto);
        let mut levels = Vec::new();
        for _ in 0..2_000 {
            let k = LEVELS
                .iter()
                .position(|x| *x == controller.level())
                .unwrap();
            let ms = 33.0 * 6.0 * cost(k.min(LOW)) / cost(0);
            controller.frame(Duration::from_secs_f64(ms / 1e3));
            levels.push(k);
        }
        assert!(
            levels.contains(&(LEVELS.len() - 1)),
            "it went to the last step first: {:?}",
            &levels[..100]
        );
        let at_low = levels[300..].iter().filter(|&&k| k == LOW).count();
        assert!(
            at_low * 100 >= (levels.len() - 300) * 97,
            "{at_low} of {} frames at half scale with everything drawn: {:?}",
            levels.len() - 300,
            &levels[300..400]
        );
        // Where the last step does pay, the one step up tried from it is taken back, and not
        // tried again for minutes.
        let mut controller = QualityController::new(Quality::Auto);
        let levels = run(&mut controller, 6.0, 2_000);
        let at_last = levels[300..]
            .iter()
            .filter(|&&k| k == LEVELS.len() - 1)
            .count();
        assert!(
            at_last * 100 >= (levels.len() - 300) * 97,
            "{at_last} of {} frames at the last step: {:?}",
            levels.len() - 300,
            &levels[300..400]
        );
        assert!(changes(&levels[300..]) <= 2, "{:?}", &levels[300..]);
    }

    /// A machine whose frame is not bound by the scene's pixels (lavapipe under Xvfb: the
    /// blur costs, the scale does not pay): without the blur it is a little too slow at any
    /// scale, and a smaller one only adds the pass that scales it up.
    #[test]
    fn where_a_smaller_scale_does_not_pay_the_full_scale_is_kept() {
        let mut controller = QualityController::new(Quality::Auto);
        let mut levels = Vec::new();
        for _ in 0..3_000 {
            let l = controller.level();
            let ms = match (l.motion_blur, l.render_scale < 1.0) {
                (true, _) => 52.5,
                (false, false) => 34.0,
                (false, true) => 35.0,
            };
            controller.frame(Duration::from_secs_f64(ms / 1e3));
            levels.push(LEVELS.iter().position(|x| *x == l).unwrap());
        }
        // Full scale without the blur, with or without the detail (which this machine's
        // frames do not tell apart).
        let at_full = levels[500..]
            .iter()
            .filter(|&&l| LEVELS[l].render_scale == 1.0 && !LEVELS[l].motion_blur)
            .count();
        assert!(
            at_full * 10 >= (levels.len() - 500) * 9,
            "full scale without blur {at_full} of {} frames: {:?}",
            levels.len() - 500,
            &levels[500..700]
        );
    }

    #[test]
    fn a_machine_on_the_edge_of_a_step_does_not_see_saw() {
        // At 1.1× the budget full quality is too slow by a little, and every step below it is
        // fast enough but without the headroom to step back up: it must settle, not flip.
        for slowness in [1.05, 1.1, 1.3, 1.6, 2.0, 2.5] {
            let mut controller = QualityController::new(Quality::Auto);
            let levels = run(&mut controller, slowness, 2_000);
            assert!(
                changes(&levels[500..]) <= 2,
                "slowness {slowness}: {} changes after settling: {:?}",
                changes(&levels[500..]),
                &levels[500..600]
            );
        }
    }

    #[test]
    fn a_fast_machine_keeps_full_quality_and_high_and_low_never_change() {
        let mut controller = QualityController::new(Quality::Auto);
        let levels = run(&mut controller, 0.3, 600);
        assert!(levels.iter().all(|&l| l == 0));
        for (quality, level) in [(Quality::High, 0), (Quality::Low, LOW)] {
            let mut controller = QualityController::new(quality);
            let levels = run(&mut controller, 3.0, 300);
            assert!(levels.iter().all(|&l| l == level), "{quality:?}");
        }
    }

    #[test]
    fn quality_names_round_trip_and_step_both_ways() {
        for q in [Quality::Auto, Quality::High, Quality::Low] {
            assert_eq!(Quality::parse(q.name()), Some(q));
            assert_eq!(q.step(1).step(-1), q);
        }
        assert_eq!(Quality::parse("ultra"), None);
    }
}
