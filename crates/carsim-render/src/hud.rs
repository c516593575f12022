//! The HUD, as the seed's "Menu & GUI" chapter: speed, rpm, gear, throttle and a reverse
//! indicator in one corner; lap and position (race) or current and best lap (time trial) in the
//! opposite one. Drawn onto the frame with DejaVu Sans so it is legible at 640×360.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont, point};
use image::RgbaImage;

const FONT: &[u8] = carsim_assets::FONT_DEJAVU_SANS;

/// What the top corner shows.
#[derive(Debug, Clone, PartialEq)]
pub enum HudMode {
    /// Lap x/N and position.
    Race {
        /// Current lap, 1-based.
        lap: u32,
        /// Laps in the race.
        laps: u32,
        /// Position, 1-based.
        position: usize,
        /// Cars in the race.
        cars: usize,
    },
    /// Current and best lap, s.
    Trial {
        /// The lap in progress, s.
        current: f64,
        /// The best lap so far.
        best: Option<f64>,
    },
}

/// The player's instruments.
#[derive(Debug, Clone, PartialEq)]
pub struct Hud {
    /// Speed, km/h.
    pub speed_kmh: f64,
    /// Engine speed, rpm.
    pub rpm: f64,
    /// Gear: R, N, 1–6.
    pub gear: String,
    /// Shaped throttle, 0..1.
    pub throttle: f64,
    /// The top corner.
    pub mode: HudMode,
    /// A word in large letters in the middle of the frame: the countdown's "3", "2", "1",
    /// then "GO!".
    pub banner: Option<String>,
}

/// What the middle of the frame says `time` seconds from GO (negative in the countdown): the
/// whole seconds left, then "GO!" for a second, then nothing.
pub fn countdown_banner(time: f64) -> Option<String> {
    if time < 0.0 {
        Some(format!("{}", (-time).ceil().max(1.0) as u32))
    } else if time < 1.0 {
        Some("GO!".to_owned())
    } else {
        None
    }
}

fn lap_time(t: f64) -> String {
    format!("{}:{:05.2}", (t / 60.0).floor() as u64, t % 60.0)
}

fn blend(img: &mut RgbaImage, x: i64, y: i64, colour: [u8; 3], alpha: f32) {
    if x < 0 || y < 0 || x >= img.width() as i64 || y >= img.height() as i64 || alpha <= 0.0 {
        return;
    }
    let p = img.get_pixel_mut(x as u32, y as u32);
    for (channel, &c) in p.0.iter_mut().zip(&colour) {
        *channel = (*channel as f32 * (1.0 - alpha) + c as f32 * alpha).round() as u8;
    }
}

fn panel(img: &mut RgbaImage, x0: i64, y0: i64, w: i64, h: i64) {
    for y in y0..y0 + h {
        for x in x0..x0 + w {
            blend(img, x, y, [10, 12, 16], 0.6);
        }
    }
}

/// The width `s` takes at `size`.
fn text_width(font: &FontRef<'_>, size: f32, s: &str) -> f32 {
    let scaled = font.as_scaled(PxScale::from(size));
    s.chars()
        .map(|ch| scaled.h_advance(scaled.glyph_id(ch)))
        .sum()
}

/// Draws `text` with its top-left at (x, y); returns its width.
fn text(
    img: &mut RgbaImage,
    font: &FontRef<'_>,
    size: f32,
    x: f32,
    y: f32,
    colour: [u8; 3],
    s: &str,
) -> f32 {
    let scaled = font.as_scaled(PxScale::from(size));
    let mut caret = x;
    for ch in s.chars() {
        let id = scaled.glyph_id(ch);
        let glyph = id.with_scale_and_position(size, point(caret, y + scaled.ascent()));
        caret += scaled.h_advance(id);
        if let Some(outline) = font.outline_glyph(glyph) {
            let bounds = outline.px_bounds();
            outline.draw(|gx, gy, coverage| {
                blend(
                    img,
                    bounds.min.x as i64 + gx as i64,
                    bounds.min.y as i64 + gy as i64,
                    colour,
                    coverage,
                );
            });
        }
    }
    caret - x
}

/// The part of a frame of `aspect` (width / height) that the HUD leaves free over its whole
/// height and width: right of the instrument panel and below the lap box, as fractions of the
/// frame's width (`left`) and height (`top`). The panels are sized by the frame's height
/// (see [`draw`]): the instruments end 0.51 heights from the left, the lap box 0.21 from the top.
pub(crate) fn free_from_above(aspect: f64) -> (f64, f64) {
    ((0.51 / aspect.max(0.1)).min(0.6), 0.21)
}

/// Draws the HUD onto a frame.
pub fn draw(img: &mut RgbaImage, hud: &Hud) {
    let Ok(font) = FontRef::try_from_slice(FONT) else {
        return;
    };
    let (w, h) = (img.width() as f32, img.height() as f32);
    let big = (h / 11.0).max(12.0);
    let small = (h / 20.0).max(9.0);
    let pad = (h / 40.0).max(3.0);
    // Bottom left: speed, rpm, gear, throttle bar, reverse indicator.
    let (pw, ph) = (big * 5.2, big + small * 3.0 + pad * 4.0);
    let (px, py) = (pad, h - ph - pad);
    panel(img, px as i64, py as i64, pw as i64, ph as i64);
    let white = [240, 240, 240];
    let speed = format!("{:.0}", hud.speed_kmh.abs());
    let sw = text(img, &font, big, px + pad, py + pad, white, &speed);
    text(
        img,
        &font,
        small,
        px + pad * 1.5 + sw,
        py + pad + big - small * 1.1,
        [200, 200, 200],
        "km/h",
    );
    let gear_colour = if hud.gear == "R" {
        [255, 90, 60]
    } else {
        [255, 210, 60]
    };
    text(
        img,
        &font,
        big,
        px + pw - pad - big * 0.8,
        py + pad,
        gear_colour,
        &hud.gear,
    );
    text(
        img,
        &font,
        small,
        px + pad,
        py + pad * 2.0 + big,
        white,
        &format!("{:.0} rpm", hud.rpm),
    );
    // Throttle bar.
    let (bx, by, bw, bh) = (
        px + pad,
        py + pad * 3.0 + big + small,
        pw - 2.0 * pad,
        small * 0.7,
    );
    for y in by as i64..(by + bh) as i64 {
        for x in bx as i64..(bx + bw) as i64 {
            let filled = (x as f32 - bx) < bw * hud.throttle.clamp(0.0, 1.0) as f32;
            blend(
                img,
                x,
                y,
                if filled { [60, 200, 90] } else { [60, 60, 60] },
                0.9,
            );
        }
    }
    let reverse = if hud.gear == "R" {
        "REVERSE"
    } else {
        "throttle"
    };
    text(
        img,
        &font,
        small * 0.9,
        bx,
        by + bh + pad * 0.5,
        if hud.gear == "R" {
            [255, 90, 60]
        } else {
            [180, 180, 180]
        },
        reverse,
    );
    // Top right: the mode's information.
    let lines = match &hud.mode {
        HudMode::Race {
            lap,
            laps,
            position,
            cars,
        } => vec![
            format!("Lap {lap}/{laps}"),
            format!("Pos {position}/{cars}"),
        ],
        HudMode::Trial { current, best } => vec![
            format!("Time {}", lap_time(*current)),
            format!("Best {}", best.map_or("—".to_owned(), lap_time)),
        ],
    };
    let (tw, th) = (small * 7.5, small * lines.len() as f32 * 1.3 + pad * 2.0);
    let (tx, ty) = (w - tw - pad, pad);
    panel(img, tx as i64, ty as i64, tw as i64, th as i64);
    for (k, line) in lines.iter().enumerate() {
        text(
            img,
            &font,
            small,
            tx + pad,
            ty + pad + k as f32 * small * 1.3,
            white,
            line,
        );
    }
    if let Some(banner) = &hud.banner {
        // Sized by the frame's height, centred, a third of the way down (over the road ahead).
        let size = h / 4.0;
        let width = text_width(&font, size, banner);
        let (bx, by) = (0.5 * (w - width), 0.33 * h - 0.5 * size);
        panel(
            img,
            (bx - pad * 2.0) as i64,
            (by - pad) as i64,
            (width + pad * 4.0) as i64,
            (size * 1.25 + pad * 2.0) as i64,
        );
        text(img, &font, size, bx, by, [255, 214, 64], banner);
    }
}
