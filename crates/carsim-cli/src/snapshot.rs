//! `carsim snapshot`: one frame of a start grid.

use std::path::Path;

use anyhow::Result;
use carsim_core::CarParams;
use carsim_render::{CameraKind, Hud, HudMode, Renderer};
use carsim_world::{CarOptions, World};

/// Parses "WIDTHxHEIGHT".
pub fn size(text: &str) -> Result<(u32, u32)> {
    let parsed = text
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some((w.trim().parse::<u32>().ok()?, h.trim().parse::<u32>().ok()?)));
    match parsed {
        Some((w, h)) if (16..=8192).contains(&w) && (16..=8192).contains(&h) => Ok((w, h)),
        _ => Err(crate::status::Usage(format!(
            "--size {text:?} is not WIDTHxHEIGHT with both between 16 and 8192 (say 1280x720)"
        ))
        .into()),
    }
}

/// A window size: as [`size`], and at most 4K UHD (3840x2160): a larger window is more than
/// any screen shows, and drawing it would take the game seconds a frame.
pub fn window_size(text: &str) -> Result<(u32, u32)> {
    let (w, h) = size(text)?;
    let (most_w, most_h) = carsim_render::MAX_VIDEO_SIZE;
    if w > most_w || h > most_h {
        return Err(crate::status::Usage(format!(
            "--size {w}x{h}: a window is at most {most_w}x{most_h}"
        ))
        .into());
    }
    Ok((w, h))
}

/// Renders the start grid of a race (the player and three opponents), with the HUD if `hud`.
pub fn run(track: &str, camera: CameraKind, size_text: &str, hud: bool, out: &Path) -> Result<()> {
    let (width, height) = size(size_text)?;
    let track = crate::tracks::load(track)?;
    let mut world = World::new(track);
    let params = std::sync::Arc::new(CarParams::boxster_s());
    let player_car = world.add_car(std::sync::Arc::clone(&params), 0, CarOptions::default())?;
    for slot in 1..4 {
        world.add_car(std::sync::Arc::clone(&params), slot, CarOptions::default())?;
    }
    let renderer = Renderer::new(world.statics())?;
    let player = world.car(player_car)?.state();
    let overlay = Hud {
        banner: None,
        speed_kmh: player.speed * 3.6,
        rpm: player.rpm,
        gear: player.gear.to_string(),
        throttle: player.throttle,
        mode: HudMode::Race {
            lap: 1,
            laps: 3,
            position: 1,
            cars: 4,
        },
    };
    let image = if camera == CameraKind::Top && !hud {
        // No HUD to make room for: the track fills the frame.
        renderer.top_view(&world, width, height)?
    } else {
        renderer.frame(
            &world,
            camera,
            player_car,
            width,
            height,
            hud.then_some(&overlay),
        )?
    };
    crate::status::save_png(&image, out, true)?;
    crate::status!(
        "{}: {width}×{height} on {}",
        out.display(),
        renderer.adapter()
    );
    Ok(())
}
