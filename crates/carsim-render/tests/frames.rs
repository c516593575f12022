//! Frames of every bundled track's start grid: their content is checked, and they are compared
//! with a reference image with a tolerance that survives driver differences but not a black or
//! garbled frame.
//!
//! Without a graphics adapter these tests skip with a message, unless CARSIM_REQUIRE_GPU=1
//! (set by `.ci/run`, which installs Mesa's software Vulkan driver), when a missing adapter fails.

// Where pictures are checked, the platform's trigonometry is fine.
#![allow(clippy::disallowed_methods)]

mod common;

use carsim_render::{CameraKind, Hud, HudMode, RenderError, Renderer};
use carsim_world::track::RunoffSurface;
use carsim_world::{CarOptions, World};
use common::{count, grid, pixel_of, renderer};
use image::RgbaImage;

const SIZE: (u32, u32) = (320, 180);

fn hud() -> Hud {
    Hud {
        banner: None,
        speed_kmh: 0.0,
        rpm: 1000.0,
        gear: "1".into(),
        throttle: 0.0,
        mode: HudMode::Race {
            lap: 1,
            laps: 3,
            position: 1,
            cars: 4,
        },
    }
}

#[test]
fn the_start_grid_of_every_track_shows_sky_road_the_red_player_and_the_hud() {
    for name in carsim_world::bundled_names() {
        let world = grid(name);
        let Some(r) = renderer(&world) else { return };
        let img = r
            .frame(
                &world,
                CameraKind::Chase,
                world.car_id(0).unwrap(),
                SIZE.0,
                SIZE.1,
                Some(&hud()),
            )
            .unwrap();
        let (w, h) = SIZE;
        let sky = |p: [u8; 3]| p[2] > 180 && p[2] > p[0] + 30;
        assert!(
            count(&img, 0..w, 0..4, sky) > (w * 4 * 8 / 10) as usize,
            "{name}: no sky at the top"
        );
        let red = |p: [u8; 3]| p[0] > 140 && p[1] < 70 && p[2] < 70;
        let reds = count(&img, w / 3..2 * w / 3, h / 2..h, red);
        assert!(
            reds > 300,
            "{name}: only {reds} red pixels in the lower centre"
        );
        let road = |p: [u8; 3]| p[0] < 90 && p[1] < 90 && p[2] < 100 && p[0].abs_diff(p[1]) < 15;
        let below = count(&img, 2 * w / 5..3 * w / 5, h - 12..h, road);
        assert!(
            below > 100,
            "{name}: the road does not show under the player ({below})"
        );
        // A circuit's gravel traps show beside the road, pale brown; nowhere else is that
        // colour (grass is green, walls grey, kerbs red and white).
        let gravel = |p: [u8; 3]| {
            let [r, g, b] = p.map(i32::from);
            (110..240).contains(&r) && r > g && r - g < 40 && g > b + 10
        };
        let has_gravel = world.track().runoff_surface() == RunoffSurface::Gravel
            && world.track().samples()[0].runoff_right > 0.0;
        let gravels = count(&img, 0..w, h / 3..2 * h / 3, gravel);
        if has_gravel {
            assert!(gravels > 2000, "{name}: only {gravels} pixels of gravel");
        } else {
            assert!(
                gravels < 50,
                "{name}: {gravels} pixels of gravel on a track without"
            );
        }
        // Anti-aliased 9 px text at this size: count light pixels, not pure white ones.
        let text = |p: [u8; 3]| p[0] > 160 && p[1] > 160 && p[2] > 160;
        assert!(
            count(&img, 0..w / 3, h / 2..h, text) > 20,
            "{name}: the HUD is empty"
        );
        assert!(
            count(&img, 2 * w / 3..w, 0..h / 4, text) > 20,
            "{name}: the lap/position corner is empty"
        );
        compare_with_reference(name, &img);
    }
}

#[test]
fn the_top_view_shows_the_whole_track() {
    let world = grid("figure8");
    let Some(r) = renderer(&world) else { return };
    let img = r
        .frame(
            &world,
            CameraKind::Top,
            world.car_id(0).unwrap(),
            SIZE.0,
            SIZE.1,
            None,
        )
        .unwrap();
    let road = |p: [u8; 3]| p[0] < 90 && p[1] < 90 && p[2] < 100 && p[0].abs_diff(p[1]) < 15;
    let green = |p: [u8; 3]| {
        let [r, g, b] = p.map(i32::from);
        g > r + 20 && g > b + 20
    };
    let (w, h) = SIZE;
    assert!(
        count(&img, 0..w, 0..h, road) > 1000,
        "the road is not drawn from above"
    );
    assert!(
        count(&img, 0..w, 0..h, green) > (w * h / 2) as usize,
        "the ground is not drawn from above"
    );
    // Both lobes of the figure eight, side by side across the part of the frame right of the
    // instruments (from 0.29 of the width at 16:9): road near each end of it.
    assert!(
        count(&img, w * 29 / 100..w * 45 / 100, 0..h, road) > 150
            && count(&img, w * 85 / 100..w, 0..h, road) > 150
    );
}

/// Mean difference below 10 of 255 and under 6 % of pixels off by more than 60: driver and
/// rounding differences pass; a black, empty or garbled frame does not.
fn difference(img: &RgbaImage, reference: &RgbaImage) -> Option<String> {
    if reference.dimensions() != img.dimensions() {
        return Some(format!(
            "size {:?} vs {:?}",
            img.dimensions(),
            reference.dimensions()
        ));
    }
    let mut total = 0u64;
    let mut far = 0u64;
    for (a, b) in img.pixels().zip(reference.pixels()) {
        let d = (0..3)
            .map(|k| a.0[k].abs_diff(b.0[k]) as u64)
            .max()
            .unwrap_or(0);
        total += d;
        far += u64::from(d > 60);
    }
    let n = u64::from(img.width() * img.height());
    let mean = total as f64 / n as f64;
    (mean >= 10.0 || far as f64 >= 0.06 * n as f64)
        .then(|| format!("mean difference {mean:.1}, {far} pixels far off"))
}

/// Compares with `tests/reference/NAME.png`; CARSIM_UPDATE_REFERENCES=1 rewrites it instead.
fn compare_with_reference(name: &str, img: &RgbaImage) {
    let path = format!("{}/tests/reference/{name}.png", env!("CARGO_MANIFEST_DIR"));
    if std::env::var("CARSIM_UPDATE_REFERENCES").as_deref() == Ok("1") {
        img.save(&path).unwrap();
        return;
    }
    let reference = image::open(&path)
        .unwrap_or_else(|e| panic!("{path}: {e} (CARSIM_UPDATE_REFERENCES=1 writes it)"))
        .to_rgba8();
    if let Some(why) = difference(img, &reference) {
        panic!("{name}: the frame differs from {path}: {why}");
    }
}

#[test]
fn a_black_or_shifted_frame_fails_the_reference_comparison() {
    let path = format!("{}/tests/reference/oval.png", env!("CARGO_MANIFEST_DIR"));
    let reference = image::open(&path).unwrap().to_rgba8();
    let black = RgbaImage::from_pixel(SIZE.0, SIZE.1, image::Rgba([0, 0, 0, 255]));
    assert!(
        difference(&black, &reference).is_some(),
        "a black frame must not pass"
    );
    let mut flipped = reference.clone();
    image::imageops::flip_vertical_in_place(&mut flipped);
    assert!(
        difference(&flipped, &reference).is_some(),
        "an upside-down frame must not pass"
    );
    assert!(difference(&reference, &reference).is_none());
}

/// From above cars are arrows (no shadows): the shadow is checked from behind and from the
/// bumper.
#[test]
fn a_car_casts_a_soft_shadow_beside_it() {
    let world = grid("oval");
    let Some(r) = renderer(&world) else { return };
    let views = carsim_render::car_views(&world);
    let pose = world.car(world.car_id(0).unwrap()).unwrap().pose();
    let (w, h) = (640, 360);
    let aspect = f64::from(w) / f64::from(h);
    for (kind, camera, scale) in [(
        CameraKind::Chase,
        carsim_render::cameras::chase(&pose, pose.heading, aspect),
        1.0,
    )] {
        let shot = |views: &[carsim_render::CarView]| {
            r.frame_of(world.track(), views, kind, (pose, pose.heading), w, h, None)
                .unwrap()
        };
        let (with, without) = (shot(&views[..1]), shot(&[]));
        let luminance = |p: &image::Rgba<u8>| u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2]);
        // Beside the middle of the car, 15 cm (scaled with the car from above) out from its
        // body: road, darkened by the shadow but not covered by the car.
        let [_, left, _] = pose.axes;
        let half_width = 0.5 * views[0].size[1];
        for side in [1.0, -1.0] {
            let point = pose.position + left * (side * (half_width + 0.15) * scale);
            let (x, y) = pixel_of(&camera, point, w, h);
            let (lit, shaded) = (
                luminance(without.get_pixel(x, y)),
                luminance(with.get_pixel(x, y)),
            );
            assert!(
                shaded * 10 < lit * 9 && shaded * 10 > lit * 3,
                "{kind:?}, side {side}: pixel ({x}, {y}) is {shaded} with the car and {lit} without: no soft shadow"
            );
        }
        // Far from the car nothing changes.
        let far = pose.position + pose.axes[0] * 40.0;
        let (x, y) = pixel_of(&camera, far, w, h);
        if x < w && y < h && kind == CameraKind::Chase {
            assert_eq!(with.get_pixel(x, y), without.get_pixel(x, y));
        }
    }
}

#[test]
fn the_chase_camera_rises_over_a_car_close_behind_the_one_it_follows() {
    // The player on the oval's start straight, and a blue car 4.4 m behind it (its nose a
    // hand's width from the player's tail), in the same lane.
    let track = carsim_world::bundled_track("oval").unwrap();
    let sample = track.samples()[40];
    let forward = nalgebra::Vector3::new(sample.direction.x, sample.direction.y, 0.0);
    let heading = sample.direction.y.atan2(sample.direction.x);
    let mut world = World::new(track);
    let params = carsim_core::CarParams::boxster_s();
    let player = world
        .add_car_at(
            params.clone(),
            sample.position,
            heading,
            CarOptions::default(),
        )
        .unwrap();
    let behind = sample.position - forward * 4.4;
    world
        .add_car_at(params.clone(), behind, heading, CarOptions::default())
        .unwrap();
    // The precondition, worked out apart from the camera code: the plain chase camera's line of
    // sight to the middle of the player's body (0.5 m up) passes through the other car, below
    // its roof, over its nose.
    let pose = world.car(player).unwrap().pose();
    let walls = world.statics().walls();
    let plain = carsim_render::cameras::chase_inside(&pose, pose.heading, 16.0 / 9.0, walls);
    let middle = pose.position + nalgebra::Vector3::new(0.0, 0.0, 0.5);
    let reach = (plain.eye - middle).xy().norm();
    let nose = 4.4 - 0.5 * params.body.length;
    let sight_over_nose = middle.z + (plain.eye.z - middle.z) * nose / reach;
    assert!(
        sight_over_nose < params.body.height,
        "the line of sight passes {sight_over_nose:.2} m up over the other car's nose: not hidden"
    );
    // Raised, the camera sees over it; in the frame the red car shows, not only the blue one.
    let others = [carsim_render::cameras::Occluder {
        centre: behind,
        forward,
        half: (0.5 * params.body.length, 0.5 * params.body.width),
        top: params.body.height,
    }];
    let raised =
        carsim_render::cameras::chase_clear(&pose, pose.heading, 16.0 / 9.0, walls, &others);
    let reach = (raised.eye - middle).xy().norm();
    let raised_over_nose = middle.z + (raised.eye.z - middle.z) * nose / reach;
    assert!(
        raised_over_nose > params.body.height,
        "raised to {:.2} m, the line of sight still passes {raised_over_nose:.2} m up over the \
         other car's nose",
        raised.eye.z
    );
    let Some(r) = renderer(&world) else { return };
    let img = r
        .frame(&world, CameraKind::Chase, player, 320, 180, None)
        .unwrap();
    let red = |p: [u8; 3]| p[0] > 120 && p[1] < 60 && p[2] < 60;
    let reds = count(&img, 80..240, 40..180, red);
    assert!(reds > 400, "the player is hidden: {reds} red pixels");
}

#[test]
fn the_chase_camera_stays_inside_the_walls_when_the_car_backs_onto_one() {
    // A car 2 m from the oval's left wall on the start straight, its back to the wall.
    let track = carsim_world::bundled_track("oval").unwrap();
    let sample = track.samples()[40];
    let position = sample.position
        + nalgebra::Vector3::new(sample.left.x, sample.left.y, 0.0) * (0.5 * sample.width - 2.0);
    let away_from_wall = (-sample.left.y).atan2(-sample.left.x);
    let mut world = World::new(track);
    let car = world
        .add_car_at(
            carsim_core::CarParams::boxster_s(),
            position,
            away_from_wall,
            CarOptions::default(),
        )
        .unwrap();
    let pose = world.car(car).unwrap().pose();
    let walls = world.statics().walls();
    let left = |p: &nalgebra::Vector3<f64>| (p - sample.position).xy().dot(&sample.left);
    // 8.5 m behind the car is 6.5 m beyond the wall; kept inside, the camera is on the road.
    let free = carsim_render::cameras::chase(&pose, pose.heading, 16.0 / 9.0);
    let kept = carsim_render::cameras::chase_inside(&pose, pose.heading, 16.0 / 9.0, walls);
    let wall_at = 0.5 * sample.width;
    assert!(left(&free.eye) > wall_at + 5.0, "{}", left(&free.eye));
    assert!(
        left(&kept.eye) < wall_at && left(&kept.eye) > left(&pose.position),
        "the camera at {:.2} m, the wall at {wall_at:.2} m, the car at {:.2} m",
        left(&kept.eye),
        left(&pose.position)
    );
    // And in a frame: the red car, close in front of the camera, not the grey of a wall's back.
    let Some(r) = renderer(&world) else { return };
    let img = r
        .frame(&world, CameraKind::Chase, car, 320, 180, None)
        .unwrap();
    let red = |p: [u8; 3]| p[0] > 120 && p[1] < 60 && p[2] < 60;
    assert!(
        count(&img, 100..220, 90..180, red) > 600,
        "the car is hidden"
    );
}

#[test]
fn a_top_view_picture_fills_the_frame_where_a_hud_frame_leaves_its_corners_free() {
    let world = grid("oval");
    let Some(r) = renderer(&world) else { return };
    let road = |p: [u8; 3]| p[0] < 90 && p[1] < 90 && p[2] < 100 && p[0].abs_diff(p[1]) < 15;
    let red = |p: [u8; 3]| p[0] > 120 && p[1] < 60 && p[2] < 60;
    let n = 256;
    let picture = r.top_view(&world, n, n).unwrap();
    // The oval is 980 m long and 200 m wide: in a square frame it spans the width (its ends
    // within the outer tenths), and the middle of the frame is the infield, not road.
    let (tenth, last_tenth) = (0..n / 10, n - n / 10..n);
    assert!(
        count(&picture, tenth.clone(), 0..n, road) > 40,
        "the oval's west end is missing"
    );
    assert!(
        count(&picture, last_tenth, 0..n, road) > 40,
        "the oval's east end is missing"
    );
    assert!(
        count(&picture, 0..n, 0..n, red) > 4,
        "the player's car is missing"
    );
    // Framed to leave the HUD room (the replay frames), the left half of a square stays grass.
    let views = carsim_render::car_views(&world);
    let pose = world.car(world.car_id(0).unwrap()).unwrap().pose();
    let framed = r
        .frame_of(
            world.track(),
            &views,
            CameraKind::Top,
            (pose, 0.0),
            n,
            n,
            None,
        )
        .unwrap();
    assert_eq!(count(&framed, tenth, 0..n, road), 0);
    assert!(count(&framed, n / 2..n, 0..n, road) > 80);
}

#[test]
fn from_above_the_cars_show_as_arrows_in_their_colours_pointing_where_they_head() {
    let world = grid("hill");
    let Some(r) = renderer(&world) else { return };
    let img = r
        .frame(
            &world,
            CameraKind::Top,
            world.car_id(0).unwrap(),
            640,
            360,
            None,
        )
        .unwrap();
    let (w, h) = (640, 360);
    let red = |p: [u8; 3]| p[0] > 120 && p[1] < 60 && p[2] < 60;
    let blue = |p: [u8; 3]| p[2] > 120 && p[0] < 60 && p[1] < 110;
    // Around the grid only (the kerbs are red too).
    let pose = world.car(world.car_id(0).unwrap()).unwrap().pose();
    let camera = carsim_render::cameras::top(world.track(), f64::from(w) / f64::from(h), true);
    let (x, y) = pixel_of(&camera, pose.position, w, h);
    let near = |c: u32, n: u32| c.saturating_sub(30)..(c + 30).min(n);
    let (xs, ys) = (near(x, w), near(y, h));
    let (reds, blues) = (
        count(&img, xs.clone(), ys.clone(), red),
        count(&img, xs.clone(), ys.clone(), blue),
    );
    // True to size the player would be about 3 pixels; as a 14-pixel arrow, a few dozen.
    assert!(
        reds > 15 && blues > 8,
        "{reds} red and {blues} blue pixels from above"
    );
    // The player alone: its arrow's tip (the red pixel farthest from the red ones' middle)
    // lies ahead of it, along its heading as seen from above (east right, north up).
    let views = carsim_render::car_views(&world);
    let alone = r
        .frame_of(
            world.track(),
            &views[..1],
            CameraKind::Top,
            (pose, pose.heading),
            w,
            h,
            None,
        )
        .unwrap();
    // The arrow's own red pixels: red, and not there without the car (the kerbs are red).
    let empty = r
        .frame_of(
            world.track(),
            &[],
            CameraKind::Top,
            (pose, pose.heading),
            w,
            h,
            None,
        )
        .unwrap();
    let pixels: Vec<(f64, f64)> = alone
        .enumerate_pixels()
        .filter(|(px, py, p)| red([p[0], p[1], p[2]]) && empty.get_pixel(*px, *py) != *p)
        .map(|(x, y, _)| (f64::from(x), f64::from(y)))
        .collect();
    let n = pixels.len() as f64;
    let (cx, cy) = pixels
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let tip = pixels
        .iter()
        .max_by(|a, b| {
            let d = |p: &(f64, f64)| (p.0 - cx).hypot(p.1 - cy);
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    let pointing = (tip.1 - cy).atan2(tip.0 - cx);
    let heading_on_screen = (-pose.heading.sin()).atan2(pose.heading.cos());
    let off = (pointing - heading_on_screen + std::f64::consts::PI)
        .rem_euclid(std::f64::consts::TAU)
        - std::f64::consts::PI;
    assert!(
        off.abs() < 0.5,
        "the arrow points {pointing:.2} rad, the car heads {heading_on_screen:.2}"
    );
}

#[test]
fn from_above_the_hud_never_hides_the_track() {
    for name in ["oval", "hill", "figure8"] {
        let world = grid(name);
        let Some(r) = renderer(&world) else { return };
        for (w, h) in [(640, 360), (480, 360), (1280, 720)] {
            let shot = |hud: Option<&Hud>| {
                r.frame(&world, CameraKind::Top, world.car_id(0).unwrap(), w, h, hud)
                    .unwrap()
            };
            let (plain, with_hud) = (shot(None), shot(Some(&hud())));
            // Road, kerbs, walls, lines and cars: everything that is not grass.
            let grass = |p: &image::Rgba<u8>| {
                let [r, g, b] = [p[0], p[1], p[2]].map(i32::from);
                g > r + 20 && g > b + 20
            };
            let hidden = plain
                .pixels()
                .zip(with_hud.pixels())
                .filter(|(a, b)| !grass(a) && a != b)
                .count();
            assert_eq!(
                hidden, 0,
                "{name} at {w}×{h}: the HUD covers {hidden} pixels of track"
            );
        }
    }
}

#[test]
fn trees_and_posts_stand_where_the_track_file_puts_them() {
    let text = carsim_world::track::BUNDLED_TRACKS
        .iter()
        .find(|(n, _)| *n == "oval")
        .unwrap()
        .1;
    let world_of = |text: &str| {
        let mut world = World::new(carsim_world::Track::from_toml_str(text, "oval.toml").unwrap());
        world
            .add_car(
                carsim_core::CarParams::boxster_s(),
                0,
                CarOptions::default(),
            )
            .unwrap();
        world
    };
    let (with, without) = (
        world_of(text),
        world_of(&format!("{text}\n[scenery]\ntrees = 0\nposts = 0\n")),
    );
    let Some(r) = renderer(&with) else { return };
    let Some(r_bare) = renderer(&without) else {
        return;
    };
    let shot = |r: &Renderer, world: &World| {
        r.frame(
            world,
            CameraKind::Chase,
            world.car_id(0).unwrap(),
            640,
            360,
            None,
        )
        .unwrap()
    };
    let (trees, bare) = (shot(&r, &with), shot(&r_bare, &without));
    // Where the frames differ, the trees' greens stand against the sky (blue above all) and
    // the grass behind them (lighter).
    let green = |p: &image::Rgba<u8>| {
        let [r, g, b] = [p[0], p[1], p[2]].map(i32::from);
        g > r + 10 && g >= b
    };
    let changed: Vec<_> = trees
        .pixels()
        .zip(bare.pixels())
        .filter(|(t, b)| t != b)
        .collect();
    let leaves = changed.iter().filter(|(t, _)| green(t)).count();
    assert!(leaves > 300, "{leaves} pixels of trees");
    assert!(
        leaves * 10 > changed.len() * 6,
        "{leaves} of {} changed pixels are green",
        changed.len()
    );
}

#[test]
fn the_sky_deepens_from_the_horizon_to_the_zenith() {
    let world = grid("oval");
    let Some(r) = renderer(&world) else { return };
    let img = r
        .frame(
            &world,
            CameraKind::Chase,
            world.car_id(0).unwrap(),
            640,
            360,
            None,
        )
        .unwrap();
    // Blue over red along the middle column: at the top, and lower down, still above the
    // horizon (about 35 % down on the oval's straight).
    let blueness = |y: u32| {
        let p = img.get_pixel(320, y);
        i32::from(p[2]) - i32::from(p[0])
    };
    let (top, low) = (blueness(2), blueness(90));
    assert!(top > low + 10, "the top of the sky {top}, lower {low}");
    // Toward the horizon it meets the fog's colour, so the distance fades into it.
    let sky = carsim_render::colours::SKY.map(|c| (c.powf(1.0 / 2.2) * 255.0) as i32);
    let near_horizon = img.get_pixel(320, 118);
    for k in 0..3 {
        assert!(
            (i32::from(near_horizon[k]) - sky[k]).abs() < 25,
            "{near_horizon:?} against the fog {sky:?}"
        );
    }
}

#[test]
fn a_frame_larger_than_the_device_draws_is_refused_before_any_work() {
    let world = grid("oval");
    let Some(r) = renderer(&world) else { return };
    let most = r.max_frame_side();
    assert!(most >= 2048, "{most}");
    for (w, h) in [(most + 1, 16), (16, most + 1), (0, 16)] {
        match r.frame(
            &world,
            CameraKind::Chase,
            world.car_id(0).unwrap(),
            w,
            h,
            None,
        ) {
            Err(RenderError::Size { width, height, .. }) => assert_eq!((width, height), (w, h)),
            other => panic!("{w}×{h}: {:?}", other.map(|i| i.dimensions())),
        }
    }
    let m = r
        .frame(
            &world,
            CameraKind::Chase,
            world.car_id(0).unwrap(),
            most + 1,
            16,
            None,
        )
        .unwrap_err()
        .to_string();
    assert!(
        m.contains(&format!("it draws {most}×{most} at most")),
        "{m}"
    );
}

/// Where the red player's pixels are, on average, and how many there are.
fn red_centroid(img: &RgbaImage) -> (f64, f64, usize) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0usize);
    for (x, y, p) in img.enumerate_pixels() {
        let [r, g, b, _] = p.0;
        if r > 150 && g < 80 && b < 80 {
            sx += f64::from(x);
            sy += f64::from(y);
            n += 1;
        }
    }
    (sx / n.max(1) as f64, sy / n.max(1) as f64, n)
}

/// At a lower render scale the scene is drawn smaller and scaled up to the whole frame: the
/// frame keeps its size and shows the same picture (the player where it was, the same colours
/// overall), only softer. A scene scaled into a corner, or left at its small size, would move
/// the player's pixels or fail the comparison.
#[test]
fn a_lower_render_scale_draws_the_same_picture_softer() {
    let world = grid("oval");
    let Some(renderer) = renderer(&world) else {
        return;
    };
    let player = world.car_ids().next().unwrap();
    let (w, h) = (640, 360);
    let full = renderer
        .frame(&world, CameraKind::Chase, player, w, h, None)
        .unwrap();
    for scale in [0.5, 0.7] {
        renderer.set_render_scale(scale);
        let scaled = renderer
            .frame(&world, CameraKind::Chase, player, w, h, None)
            .unwrap();
        assert_eq!(scaled.dimensions(), (w, h));
        assert_ne!(
            scaled, full,
            "scale {scale}: the scene was not drawn smaller"
        );
        if let Some(why) = difference(&scaled, &full) {
            panic!("scale {scale}: not the same picture: {why}");
        }
        let (a, b) = (red_centroid(&full), red_centroid(&scaled));
        assert!(a.2 > 500, "the player shows: {} red pixels", a.2);
        assert!(
            (a.0 - b.0).abs() < 2.0 && (a.1 - b.1).abs() < 2.0,
            "scale {scale}: the player moved from {a:?} to {b:?}"
        );
        let share = b.2 as f64 / a.2 as f64;
        assert!(
            (0.85..1.15).contains(&share),
            "scale {scale}: {share} of the red pixels"
        );
    }
    renderer.set_render_scale(1.0);
    let again = renderer
        .frame(&world, CameraKind::Chase, player, w, h, None)
        .unwrap();
    assert_eq!(
        again, full,
        "back at full scale, the frame is the full-scale frame again"
    );
}
