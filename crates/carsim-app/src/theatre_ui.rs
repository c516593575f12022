//! What egui draws over the replay theatre: the followed car's instruments and lap panel, the
//! standings at the playhead, the countdown, and the timeline with the keys.

use carsim_render::HudMode;
use egui::{Align2, Color32, FontId, RichText, Sense, Stroke};

use crate::replay::Theatre;
use crate::session::lap_time;
use crate::ui::{ACCENT, Instruments, PANEL, big, countdown, instruments, top_right_panel};

/// The timeline's size, points.
const TIMELINE: [f32; 2] = [640.0, 14.0];

/// The keys of the theatre, a phrase a line.
const KEYS: &[&str] = &[
    "Space play/pause · Left/Right 5 s · , . one step · Home/End start/end",
    "Up/Down speed · C camera · Tab, Q/E car · free camera: I J K L turn, +/− zoom · Esc back",
];

/// Race time as the timeline shows it: m:ss.ss, and in the countdown seconds before GO.
fn clock(t: f64) -> String {
    if t < 0.0 {
        format!("−{:.1} s", -t)
    } else {
        lap_time(t)
    }
}

/// Draws the theatre's overlay; returns the share of the recording the timeline was clicked or
/// dragged to.
pub fn draw(ctx: &egui::Context, theatre: &Theatre) -> Option<f64> {
    let scene = theatre.scene();
    let followed = theatre.followed();
    let hud = scene.hud(followed, theatre.time());
    instruments(
        ctx,
        Instruments {
            speed_kmh: hud.speed_kmh.abs(),
            gear: &hud.gear,
            rpm: hud.rpm,
            redline: scene.params().engine.redline_rpm,
            throttle: hud.throttle,
        },
    );
    lap_panel(ctx, theatre, &hud.mode);
    if let Some(text) = hud.banner.clone() {
        countdown(ctx, text);
    }
    timeline(ctx, theatre)
}

/// Top right: the followed car, its lap and place (or its lap clock), and the standings.
fn lap_panel(ctx: &egui::Context, theatre: &Theatre, mode: &HudMode) {
    let scene = theatre.scene();
    let followed = theatre.followed();
    top_right_panel(ctx, "theatre-mode", |ui| {
        ui.label(
            RichText::new(format!("REPLAY · {}", car_name(followed)))
                .size(15.0)
                .strong()
                .color(ACCENT),
        );
        match *mode {
            HudMode::Race {
                lap,
                laps,
                position,
                cars,
            } => {
                ui.label(big(format!("Lap {lap}/{laps}")));
                ui.label(big(format!("Pos {position}/{cars}")));
            }
            HudMode::Trial { current, best } => {
                ui.label(big(format!("Time {}", lap_time(current))));
                let best = best.map_or("—".to_owned(), lap_time);
                ui.label(big(format!("Best {best}")));
            }
        }
        if scene.cars() > 1 {
            ui.add_space(6.0);
            for standing in scene.standings(theatre.step()) {
                let colour = if standing.car == followed {
                    ACCENT
                } else {
                    Color32::LIGHT_GRAY
                };
                ui.label(
                    RichText::new(format!("{}. {}", standing.position, car_name(standing.car)))
                        .font(FontId::monospace(15.0))
                        .color(colour),
                );
            }
        }
    });
}

/// A car's name: the player's, or an AI car's number.
fn car_name(car: usize) -> String {
    if car == 0 {
        "you".to_owned()
    } else {
        format!("car {}", car + 1)
    }
}

/// Bottom middle: the playhead on the timeline (click or drag to seek), what plays, and the
/// keys. At the end of a recording that was cut off, it says so.
fn timeline(ctx: &egui::Context, theatre: &Theatre) -> Option<f64> {
    let scene = theatre.scene();
    let (start, end) = theatre.span();
    let share = ((theatre.time() - start) / (end - start).max(1e-9)).clamp(0.0, 1.0);
    let mut seek = None;
    egui::Area::new(egui::Id::unique("theatre-timeline"))
        .anchor(Align2::CENTER_BOTTOM, [0.0, -16.0])
        .show(ctx, |ui| {
            egui::Frame::new()
                .fill(PANEL)
                .corner_radius(8.0)
                .inner_margin(10.0)
                .show(ui, |ui| {
                    if theatre.at_end()
                        && let Some(cut) = scene.cut_off()
                    {
                        ui.label(
                            RichText::new(format!("The recording ends here: {cut}"))
                                .size(15.0)
                                .color(Color32::LIGHT_RED),
                        );
                    }
                    let state = if theatre.paused() { "paused" } else { "▶" };
                    ui.label(
                        RichText::new(format!(
                            "{state} {}×   {} / {}   step {}   camera: {}",
                            theatre.speed(),
                            clock(theatre.time()),
                            clock(end),
                            theatre.recorded_step(),
                            theatre.camera().name()
                        ))
                        .font(FontId::monospace(15.0))
                        .color(Color32::WHITE),
                    );
                    let (rect, response) =
                        ui.allocate_exact_size(TIMELINE.into(), Sense::click_and_drag());
                    let painter = ui.painter();
                    painter.rect_filled(rect, 4.0, Color32::from_gray(50));
                    let mut played = rect;
                    played.set_width(rect.width() * share as f32);
                    painter.rect_filled(played, 4.0, ACCENT);
                    // GO, where the countdown ends.
                    if start < 0.0 {
                        let x = rect.left() + rect.width() * (-start / (end - start)) as f32;
                        painter.line_segment(
                            [[x, rect.top()].into(), [x, rect.bottom()].into()],
                            Stroke::new(2.0, Color32::WHITE),
                        );
                    }
                    if (response.clicked() || response.dragged())
                        && let Some(at) = response.interact_pointer_pos()
                    {
                        seek = Some(f64::from((at.x - rect.left()) / rect.width()).clamp(0.0, 1.0));
                    }
                    for line in KEYS {
                        ui.add(
                            egui::Label::new(RichText::new(*line).size(12.0).color(Color32::GRAY))
                                .extend(),
                        );
                    }
                });
        });
    seek
}
