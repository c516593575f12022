//! What egui draws over the scene: the menus, the HUD (the seed's panel and the mode's
//! panel), the countdown, the lap pop-ups and the results.

use carsim_race::Phase;
use egui::{Align2, Color32, FontId, RichText, Stroke};

use crate::game::{Game, Item, Page, State, items};
use crate::session::{Mode, Session, lap_time};

pub(crate) const PANEL: Color32 = Color32::from_rgba_premultiplied(8, 10, 14, 225);
pub(crate) const ACCENT: Color32 = Color32::from_rgb(255, 196, 40);

/// The label of a menu item, with its current value.
fn label(game: &Game, item: Item) -> String {
    let on = |b: bool| if b { "on" } else { "off" };
    let percent = |v: f64| format!("{:.0} %", v * 100.0);
    let track = game.tracks().get(game.track).cloned().unwrap_or_default();
    // A bundled track by its title ("Red Bull Ring"), a file by its path.
    let track = carsim_world::track::bundled_title(&track).unwrap_or(track);
    match item {
        Item::Race => "Race".into(),
        Item::Trial => "Time trial".into(),
        Item::Settings => "Settings".into(),
        Item::Replays => "Replays".into(),
        Item::Recording => {
            let name = game
                .chosen_recording()
                .and_then(|p| p.file_name())
                .map_or_else(
                    || "none yet".to_owned(),
                    |n| n.to_string_lossy().into_owned(),
                );
            let count = game.recordings().len();
            if count > 1 {
                format!(
                    "Recording: ‹ {name} › ({} of {count})",
                    game_recording_number(game)
                )
            } else {
                format!("Recording: {name}")
            }
        }
        Item::Watch => "Watch".into(),
        Item::Quit => "Quit".into(),
        Item::Track => format!("Track: ‹ {track} ›"),
        Item::Laps => format!("Laps: ‹ {} ›", game.setup.laps),
        Item::Opponents => format!("Opponents: ‹ {} ›", game.setup.opponents),
        Item::RubberBand => format!("Rubber-banding: ‹ {} ›", on(game.setup.rubber_band)),
        Item::Ghost => format!(
            "Race the ghost of the best lap: ‹ {} ›",
            on(game.setup.ghost)
        ),
        Item::Start => "Start".into(),
        Item::Back => "Back".into(),
        Item::Music => format!("Music volume: ‹ {} ›", percent(game.settings.music_volume)),
        Item::Effects => format!(
            "Effects volume: ‹ {} ›",
            percent(game.settings.effects_volume)
        ),
        Item::Mute => format!("Mute: ‹ {} ›", on(game.settings.muted)),
        Item::Camera => format!("Camera: ‹ {} ›", game.settings.camera),
        Item::Gearbox => format!(
            "Gearbox: ‹ {} ›",
            if game.settings.manual_gearbox {
                "manual (Q/E)"
            } else {
                "automatic"
            }
        ),
        Item::Model => format!(
            "Car model: ‹ {} ›",
            match game.model_override.unwrap_or(game.settings.model()) {
                carsim_core::CarModel::Seed => "arcade (the seed's model)",
                carsim_core::CarModel::Std => "simulation (tyres)",
            }
        ),
        Item::Record => format!("Record sessions: ‹ {} ›", on(game.settings.record_sessions)),
        Item::Quality => format!("Quality: ‹ {} ›", game.settings.quality().name()),
        Item::Resume => "Resume".into(),
        Item::Restart => "Restart".into(),
        Item::MainMenu => "Main menu".into(),
    }
}

/// Which of the listed recordings is chosen, counting from 1.
fn game_recording_number(game: &Game) -> usize {
    let chosen = game.chosen_recording();
    game.recordings()
        .iter()
        .position(|r| Some(r.as_path()) == chosen)
        .map_or(1, |k| k + 1)
}

/// The keys and buttons, a phrase a line, so that no phrase is broken across lines.
const KEY_HELP: &[&str] = &[
    "Keys: W/Up throttle · S/Down brake, reverse at a standstill",
    "A/Left, D/Right steer · Q/E shift (manual gearbox)",
    "Space restart · Esc pause · C camera · R back on the road",
    "Gamepad: triggers pedals · left stick steer · shoulder buttons shift",
    "Start pause · Back restart · Y camera · X back on the road",
];

/// Buttons look the same under the mouse: the keyboard's selection (the accent) is the only
/// highlight, and a mouse that moves over a button selects it.
fn without_hover_highlight(ui: &mut egui::Ui) {
    let visuals = ui.visuals_mut();
    visuals.widgets.hovered = visuals.widgets.inactive;
    visuals.widgets.active = visuals.widgets.inactive;
}

/// Draws the menu of the current state; returns an item clicked.
fn menu(
    ctx: &egui::Context,
    game: &Game,
    title: &str,
    subtitle: Option<&str>,
) -> Option<(Item, bool)> {
    let state = game.state();
    let mut clicked = None;
    // One area a page: an area keeps last frame's size to place itself, so a shared one put
    // the main menu where the taller Settings page had been, for a frame.
    egui::Area::new(egui::Id::unique(title))
        .anchor(Align2::CENTER_CENTER, [0.0, 0.0])
        .show(ctx, |ui| {
            without_hover_highlight(ui);
            egui::Frame::new()
                .fill(PANEL)
                .corner_radius(10.0)
                .inner_margin(24.0)
                .show(ui, |ui| {
                    ui.vertical_centered(|ui| {
                        ui.label(
                            RichText::new(title)
                                .size(34.0)
                                .strong()
                                .color(Color32::WHITE),
                        );
                        if let Some(s) = subtitle {
                            ui.label(RichText::new(s).size(15.0).color(Color32::LIGHT_GRAY));
                        }
                        ui.add_space(14.0);
                        for &item in items(state) {
                            let selected = game.selected() == Some(item);
                            let text = RichText::new(label(game, item))
                                .size(20.0)
                                .color(if selected { ACCENT } else { Color32::WHITE });
                            let button = egui::Button::new(text)
                                .min_size([360.0, 34.0].into())
                                .stroke(if selected {
                                    Stroke::new(2.0, ACCENT)
                                } else {
                                    Stroke::NONE
                                });
                            let response = ui.add(button);
                            if response.hovered() && pointer_moved(ui) {
                                clicked = clicked.or(Some((item, false)));
                            }
                            if response.clicked() {
                                clicked = Some((item, true));
                            }
                        }
                        if state == State::Menu(Page::Settings) {
                            ui.add_space(10.0);
                            for line in KEY_HELP {
                                ui.add(
                                    egui::Label::new(
                                        RichText::new(*line).size(13.0).color(Color32::LIGHT_GRAY),
                                    )
                                    .extend(),
                                );
                            }
                        }
                        ui.add_space(8.0);
                        ui.label(
                            RichText::new(if state == State::Paused {
                                "Up/Down choose · Enter select · Esc resume"
                            } else if state == State::Menu(Page::Main) {
                                "Up/Down choose · Enter select"
                            } else {
                                "Up/Down choose · Left/Right change · Enter select · Esc back"
                            })
                            .size(13.0)
                            .color(Color32::GRAY),
                        );
                        if let Some(message) = &game.message {
                            ui.add_space(8.0);
                            ui.label(RichText::new(message).size(14.0).color(Color32::LIGHT_RED));
                        }
                    });
                });
        });
    clicked
}

/// Draws everything egui shows for the game's state; returns a menu item clicked (and whether
/// it was a click, or only the mouse over it), and in the theatre the share of the recording
/// its timeline was clicked or dragged to.
pub fn draw(
    ctx: &egui::Context,
    game: &Game,
    fps: f64,
    notices: &[String],
) -> (Option<(Item, bool)>, Option<f64>) {
    let state = game.state();
    let mut clicked = None;
    let mut seek = None;
    if let Some(session) = game.session() {
        hud(ctx, session, state, fps);
    }
    match state {
        State::Menu(Page::Main) => {
            clicked = menu(
                ctx,
                game,
                "carsim",
                Some("a 3D driving simulator with real car physics"),
            );
        }
        State::Menu(Page::Race) => {
            clicked = menu(
                ctx,
                game,
                "Race",
                Some("three laps against the AI, or as many as you like"),
            )
        }
        State::Menu(Page::Trial) => {
            clicked = menu(
                ctx,
                game,
                "Time trial",
                Some("laps until you stop; the best is kept"),
            )
        }
        State::Menu(Page::Settings) => clicked = menu(ctx, game, "Settings", None),
        State::Menu(Page::Replays) => {
            clicked = menu(
                ctx,
                game,
                "Replays",
                Some("every race and trial played, newest first"),
            )
        }
        State::Theatre => {
            if let Some(theatre) = game.theatre() {
                seek = crate::theatre_ui::draw(ctx, theatre);
            }
        }
        State::Paused => clicked = menu(ctx, game, "Paused", None),
        State::Finished => {
            if let Some(session) = game.session() {
                results(ctx, session);
            }
            clicked = bottom_menu(ctx, game);
        }
        State::Countdown | State::Racing => {}
    }
    if !notices.is_empty() {
        egui::Area::new(egui::Id::unique("notices"))
            .anchor(Align2::LEFT_TOP, [12.0, 12.0])
            .show(ctx, |ui| {
                egui::Frame::new()
                    .fill(PANEL)
                    .corner_radius(6.0)
                    .inner_margin(8.0)
                    .show(ui, |ui| {
                        for n in notices {
                            ui.label(RichText::new(n).size(14.0).color(Color32::WHITE));
                        }
                    });
            });
    }
    (clicked, seek)
}

fn bottom_menu(ctx: &egui::Context, game: &Game) -> Option<(Item, bool)> {
    let mut clicked = None;
    egui::Area::new(egui::Id::unique("after"))
        .anchor(Align2::CENTER_BOTTOM, [0.0, -30.0])
        .show(ctx, |ui| {
            without_hover_highlight(ui);
            ui.horizontal(|ui| {
                for &item in items(State::Finished) {
                    let selected = game.selected() == Some(item);
                    let text = RichText::new(label(game, item))
                        .size(20.0)
                        .color(if selected { ACCENT } else { Color32::WHITE });
                    let response = ui.add(egui::Button::new(text).min_size([160.0, 34.0].into()));
                    if response.hovered() && pointer_moved(ui) {
                        clicked = clicked.or(Some((item, false)));
                    }
                    if response.clicked() {
                        clicked = Some((item, true));
                    }
                }
            });
            ui.vertical_centered(|ui| {
                ui.label(
                    RichText::new("Left/Right choose · Enter select · Esc main menu")
                        .size(13.0)
                        .color(Color32::GRAY),
                );
            });
        });
    clicked
}

/// The seed's two panels, the countdown and the pop-ups.
fn hud(ctx: &egui::Context, session: &Session, state: State, fps: f64) {
    let race = session.race();
    let player = race.player();
    let car = &race.world().cars()[player.index()];
    let s = car.state();
    let gear = match s.gear {
        carsim_core::Gear::Reverse => "R".to_owned(),
        carsim_core::Gear::Neutral => "N".to_owned(),
        carsim_core::Gear::Forward(n) => n.to_string(),
    };
    instruments(
        ctx,
        Instruments {
            speed_kmh: s.speed.abs() * 3.6,
            gear: &gear,
            rpm: s.rpm,
            redline: car.car().params().engine.redline_rpm,
            throttle: s.throttle,
        },
    );
    // Top right: the mode's panel.
    top_right_panel(ctx, "mode", |ui| {
        let timer = race.timer(player);
        match session.mode() {
            Mode::Race => {
                let laps = race.config().laps;
                let lap = (car.gates().laps_completed() + 1).min(laps);
                ui.label(big(format!("Lap {lap}/{laps}")));
                let position = race.position(player).unwrap_or(1);
                ui.label(big(format!("Pos {position}/{}", race.entrants().len())));
            }
            Mode::Trial => {
                let current = timer
                    .and_then(|t| t.lap_start())
                    .map_or(0.0, |start| (race.time() - start).max(0.0));
                ui.label(big(format!("Time {}", lap_time(current))));
                let best = session.best_lap().map_or("—".to_owned(), lap_time);
                ui.label(big(format!("Best {best}")));
            }
        }
        if car.gates().wrong_way() {
            ui.label(
                RichText::new("WRONG WAY")
                    .size(18.0)
                    .strong()
                    .color(Color32::LIGHT_RED),
            );
        }
        ui.label(
            RichText::new(format!("{fps:.0} fps"))
                .size(11.0)
                .color(Color32::GRAY),
        );
    });
    // The countdown, big in the middle; GO for a second after the start (as rendered videos
    // show it).
    let shown = match race.phase() {
        Phase::Finished => None,
        _ => carsim_render::countdown_banner(race.time()),
    };
    if let Some(text) = shown.filter(|_| state != State::Paused) {
        countdown(ctx, text);
    }
    if !session.popups().is_empty() {
        egui::Area::new(egui::Id::unique("popups"))
            .anchor(Align2::CENTER_TOP, [0.0, 40.0])
            .show(ctx, |ui| {
                for p in session.popups() {
                    let colour = if p.good {
                        Color32::from_rgb(120, 230, 120)
                    } else {
                        Color32::WHITE
                    };
                    egui::Frame::new()
                        .fill(PANEL)
                        .corner_radius(6.0)
                        .inner_margin(8.0)
                        .show(ui, |ui| {
                            ui.label(
                                RichText::new(&p.text)
                                    .font(FontId::monospace(22.0))
                                    .color(colour),
                            );
                        });
                }
            });
    }
}

/// The large white figures of the top right panel (lap, position, times).
pub(crate) fn big(text: String) -> RichText {
    RichText::new(text)
        .font(FontId::monospace(22.0))
        .color(Color32::WHITE)
}

/// The panel top right (the mode's: lap and position, or the lap clock), its contents drawn by
/// `contents`; `id` names it among the areas.
pub(crate) fn top_right_panel(ctx: &egui::Context, id: &str, contents: impl FnOnce(&mut egui::Ui)) {
    egui::Area::new(egui::Id::unique(id))
        .anchor(Align2::RIGHT_TOP, [-16.0, 16.0])
        .show(ctx, |ui| {
            egui::Frame::new()
                .fill(PANEL)
                .corner_radius(8.0)
                .inner_margin(12.0)
                .show(ui, contents);
        });
}

/// What the instrument panel shows.
pub(crate) struct Instruments<'a> {
    pub(crate) speed_kmh: f64,
    pub(crate) gear: &'a str,
    pub(crate) rpm: f64,
    pub(crate) redline: f64,
    pub(crate) throttle: f64,
}

/// The seed's instrument panel, bottom left: speed, gear and rpm, the rpm and throttle bars,
/// and REVERSE in reverse.
pub(crate) fn instruments(ctx: &egui::Context, shown: Instruments<'_>) {
    egui::Area::new(egui::Id::unique("instruments"))
        .anchor(Align2::LEFT_BOTTOM, [16.0, -16.0])
        .show(ctx, |ui| {
            egui::Frame::new()
                .fill(PANEL)
                .corner_radius(8.0)
                .inner_margin(12.0)
                .show(ui, |ui| {
                    ui.label(
                        RichText::new(format!("{:>3.0} km/h", shown.speed_kmh))
                            .font(FontId::monospace(30.0))
                            .color(Color32::WHITE),
                    );
                    ui.label(
                        RichText::new(format!("gear {}   {:>5.0} rpm", shown.gear, shown.rpm))
                            .font(FontId::monospace(16.0))
                            .color(Color32::LIGHT_GRAY),
                    );
                    bar(
                        ui,
                        "rpm",
                        (shown.rpm / shown.redline) as f32,
                        Color32::from_rgb(240, 90, 60),
                    );
                    bar(
                        ui,
                        "throttle",
                        shown.throttle as f32,
                        Color32::from_rgb(80, 200, 90),
                    );
                    if shown.gear == "R" {
                        ui.label(RichText::new("REVERSE").size(16.0).strong().color(ACCENT));
                    }
                });
        });
}

fn bar(ui: &mut egui::Ui, name: &str, value: f32, colour: Color32) {
    let (rect, _) = ui.allocate_exact_size([220.0, 10.0].into(), egui::Sense::hover());
    let painter = ui.painter();
    painter.rect_filled(rect, 3.0, Color32::from_gray(40));
    let mut filled = rect;
    filled.set_width(rect.width() * value.clamp(0.0, 1.0));
    painter.rect_filled(filled, 3.0, colour);
    ui.label(RichText::new(name).size(12.0).color(Color32::LIGHT_GRAY));
}

/// The standings when the race is over: position, driver, total, best lap, gap.
fn results(ctx: &egui::Context, session: &Session) {
    let results = session.race().results();
    egui::Area::new(egui::Id::unique("results"))
        .anchor(Align2::CENTER_CENTER, [0.0, -20.0])
        .show(ctx, |ui| {
            egui::Frame::new()
                .fill(PANEL)
                .corner_radius(10.0)
                .inner_margin(20.0)
                .show(ui, |ui| {
                    let title = match session.mode() {
                        Mode::Race => format!("{}: results", results.track),
                        Mode::Trial => format!("{}: time trial", results.track),
                    };
                    ui.label(
                        RichText::new(title)
                            .size(28.0)
                            .strong()
                            .color(Color32::WHITE),
                    );
                    ui.add_space(8.0);
                    let mono = |t: String| {
                        RichText::new(t)
                            .font(FontId::monospace(17.0))
                            .color(Color32::WHITE)
                    };
                    ui.label(mono(format!(
                        "{:>3}  {:<8} {:>10} {:>10} {:>9}",
                        "pos", "driver", "total", "best lap", "gap"
                    )));
                    for row in &results.rows {
                        let total = row
                            .total_time
                            .map_or_else(|| format!("DNF ({})", row.laps), lap_time);
                        let best = row.best_lap.map_or("—".to_owned(), lap_time);
                        let gap = match (row.position, row.gap) {
                            (1, _) | (_, None) => "—".to_owned(),
                            (_, Some(g)) => format!("+{g:.3}"),
                        };
                        ui.label(mono(format!(
                            "{:>3}  {:<8} {:>10} {:>10} {:>9}",
                            row.position, row.driver, total, best, gap
                        )));
                    }
                });
        });
}

/// Whether the mouse moved this frame: only then does hovering choose an item, so that a
/// pointer resting over a button does not take the selection from the keys.
fn pointer_moved(ui: &egui::Ui) -> bool {
    ui.ctx().input(|i| i.pointer.delta() != egui::Vec2::ZERO)
}

/// The countdown's word, big in the middle of the screen, on one line; its rectangle.
pub(crate) fn countdown(ctx: &egui::Context, text: String) -> egui::Rect {
    egui::Area::new(egui::Id::unique("countdown"))
        .anchor(Align2::CENTER_CENTER, [0.0, -60.0])
        .show(ctx, |ui| {
            // An area is as wide as its content was last frame: without `extend`, a word wider
            // than the one before ("GO!" after "1") wrapped a letter to a line.
            ui.add(egui::Label::new(RichText::new(text).size(96.0).strong().color(ACCENT)).extend())
        })
        .inner
        .rect
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The countdown's rectangle on a 1280×720 screen, after `words` were shown one frame each.
    fn shown(words: &[&str]) -> egui::Rect {
        let ctx = egui::Context::default();
        let input = || egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1280.0, 720.0),
            )),
            ..egui::RawInput::default()
        };
        let mut rect = egui::Rect::NOTHING;
        for word in words {
            let mut output =
                ctx.run_ui(input(), |ui| rect = countdown(ui.ctx(), (*word).to_owned()));
            // No renderer here to take the font atlas.
            output.textures_delta.clear();
        }
        rect
    }

    #[test]
    fn go_is_written_on_one_line_after_the_narrower_numbers() {
        let go = shown(&["3", "2", "1", "GO!"]);
        let one = shown(&["1"]);
        // 96-point letters: one line is about 110 px high; "GO!" wrapped was three of them.
        assert!(go.height() < 1.5 * one.height(), "{go:?} against {one:?}");
        assert!(go.width() > 2.0 * one.width(), "{go:?} against {one:?}");
    }
}
