//! Gamepads through gilrs: hot-plugged, read each frame, and rumbling on wall hits (scaled by
//! the speed into the wall) where the pad has force feedback.

use gilrs::ff::{BaseEffect, BaseEffectType, EffectBuilder, Replay, Ticks};
use gilrs::{EventType, Gilrs};

use crate::input::{Command, Pad};

/// The gamepads.
pub struct Pads {
    gilrs: Option<Gilrs>,
    /// The rumble playing: gilrs stops an effect when its last handle drops.
    rumbling: Option<gilrs::ff::Effect>,
    /// The analogue state of the last pad moved.
    pub state: Pad,
}

impl Pads {
    /// Opens the gamepad system; `notice` hears what is found or missing.
    pub fn open(mut notice: impl FnMut(String)) -> Pads {
        let gilrs = match Gilrs::new() {
            Ok(g) => Some(g),
            Err(gilrs::Error::NotImplemented(g)) => {
                notice("no gamepad support on this system: keyboard only".to_owned());
                Some(g)
            }
            Err(e) => {
                notice(format!("no gamepads ({e}): keyboard only"));
                None
            }
        };
        if let Some(g) = &gilrs {
            for (_, pad) in g.gamepads() {
                notice(format!("gamepad: {}", pad.name()));
            }
        }
        Pads {
            gilrs,
            rumbling: None,
            state: Pad::default(),
        }
    }

    /// Reads the events since the last frame; returns the commands of pressed buttons.
    pub fn poll(&mut self, mut notice: impl FnMut(String), commands: &mut Vec<Command>) {
        let Some(gilrs) = &mut self.gilrs else {
            return;
        };
        while let Some(event) = gilrs.next_event() {
            match event.event {
                EventType::Connected => {
                    let name = gilrs.gamepad(event.id).name().to_owned();
                    notice(format!("gamepad connected: {name}"));
                }
                EventType::Disconnected => {
                    notice("gamepad disconnected".to_owned());
                    self.state = Pad::default();
                }
                EventType::ButtonPressed(b, _) => {
                    if let Some(c) = crate::input::button(b) {
                        commands.push(c);
                    }
                }
                EventType::ButtonChanged(b, value, _) => self.state.trigger(b, f64::from(value)),
                EventType::AxisChanged(axis, value, _) => self.state.axis(axis, f64::from(value)),
                _ => {}
            }
        }
    }

    /// A rumble for a wall hit at `impact_speed` m/s: stronger and longer the harder the hit,
    /// on every pad that can.
    pub fn rumble(&mut self, impact_speed: f64) {
        let Some(gilrs) = &mut self.gilrs else {
            return;
        };
        let Some(crate::input::Rumble { strength, ms }) = crate::input::rumble_for(impact_speed)
        else {
            return;
        };
        let mut builder = EffectBuilder::new();
        builder.add_effect(BaseEffect {
            kind: BaseEffectType::Strong {
                magnitude: (strength * f64::from(u16::MAX)) as u16,
            },
            scheduling: Replay {
                play_for: Ticks::from_ms(ms),
                ..Default::default()
            },
            envelope: Default::default(),
        });
        let mut any = false;
        let ids: Vec<_> = gilrs
            .gamepads()
            .filter(|(_, p)| p.is_ff_supported())
            .map(|(id, _)| id)
            .collect();
        for id in ids {
            builder.add_gamepad(&gilrs.gamepad(id));
            any = true;
        }
        if any && let Ok(effect) = builder.finish(gilrs) {
            let _ = effect.play();
            self.rumbling = Some(effect);
        }
    }
}
