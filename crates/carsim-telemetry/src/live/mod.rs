//! A race served live on the Foxglove WebSocket protocol, as it runs: the same channels as a
//! recording (every car's state at every step, the events, and Foxglove's scene, transforms
//! and log), so Foxglove (Open connection → Foxglove WebSocket) shows it as it happens. The
//! server is the `foxglove` crate's; it listens on 127.0.0.1 only, behind a front that also
//! lets in clients offering the protocol's first name (see `front`).

mod front;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use carsim_race::{Race, RaceResults};
use foxglove::schemas::{FrameTransform, Log, SceneUpdate};
use foxglove::websocket::{ChannelView, Client, ServerListener};
use foxglove::{Channel, Context, PartialMetadata, RawChannel, Schema, WebSocketServerHandle};

use self::front::Front;
use crate::error::TelemetryError;
use crate::messages::{self, CarStateMessage, EventMessage, RecordFormat};
use crate::write::foxglove_out::{
    self, LOG_TOPIC, SCENE_TOPIC, TRANSFORM_RATE_HZ, TRANSFORMS_TOPIC,
};
use crate::write::recorder::{EVENTS_TOPIC, state_topic, step_schemas};

/// Notes when a client subscribes to the scene, which is then sent again: a viewer that
/// connects mid-race still gets the track and the cars.
struct SceneWanted(Arc<AtomicBool>);

impl ServerListener for SceneWanted {
    fn on_subscribe(&self, _client: Client, channel: ChannelView) {
        if channel.topic() == SCENE_TOPIC {
            self.0.store(true, Ordering::Relaxed);
        }
    }
}

/// A race's live server. Call [`LiveServer::publish`] after every step and
/// [`LiveServer::finish`] at the end; dropping it stops the server too.
pub struct LiveServer {
    /// Where viewers connect; it passes them on to `server`.
    front: Option<Front>,
    server: Option<WebSocketServerHandle>,
    /// The channels' context: the server holds it weakly, so it lives here.
    _context: Arc<Context>,
    states: Vec<Arc<RawChannel>>,
    events: Arc<RawChannel>,
    scene: Channel<SceneUpdate>,
    transforms: Channel<FrameTransform>,
    log: Channel<Log>,
    scene_message: SceneUpdate,
    scene_wanted: Arc<AtomicBool>,
    names: Vec<String>,
    every: u64,
    last_steps: u64,
    frame: u64,
    dt: f64,
    /// The wall-clock time of the race's first frame, ns since the epoch: messages are stamped
    /// from it, so a live view's clock reads like the real one.
    epoch: u64,
    scratch: Vec<u8>,
}

fn live_error(port: u16, message: impl std::fmt::Display) -> TelemetryError {
    TelemetryError::Live(format!(
        "cannot serve the race live on 127.0.0.1:{port}: {message}"
    ))
}

impl LiveServer {
    /// Starts serving `race` (before its first step) on 127.0.0.1:`port` (0: any free port,
    /// see [`LiveServer::port`]).
    ///
    /// # Errors
    /// [`TelemetryError::Live`] when the port cannot be bound (in use, not permitted).
    pub fn start(race: &Race, port: u16) -> Result<Self, TelemetryError> {
        let context = Context::new();
        let raw = |topic: &str, encoding: &str, schema: Schema| {
            context
                .channel_builder(topic)
                .message_encoding(encoding)
                .schema(schema)
                .build_raw()
                .map_err(|e| live_error(port, e))
        };
        // The states as a protobuf recording has them.
        let [(name, encoding, data), _] = step_schemas(RecordFormat::Protobuf);
        let cars = race.world().cars().len();
        let states = (0..cars)
            .map(|car| {
                raw(
                    &state_topic(car),
                    RecordFormat::Protobuf.message_encoding(),
                    Schema::new(name, encoding, data.clone()),
                )
            })
            .collect::<Result<_, _>>()?;
        let event_schema = messages::event_schema().into_bytes();
        let events = raw(
            EVENTS_TOPIC,
            "json",
            Schema::new("carsim.Event", "jsonschema", event_schema),
        )?;
        let scene_wanted = Arc::new(AtomicBool::new(true));
        let server = context
            .websocket_server()
            .name(format!("carsim {}", env!("CARGO_PKG_VERSION")))
            .bind("127.0.0.1", 0)
            .listener(Arc::new(SceneWanted(Arc::clone(&scene_wanted))))
            .start_blocking()
            .map_err(|e| live_error(port, e))?;
        let inner = std::net::SocketAddr::from(([127, 0, 0, 1], server.port()));
        let front = match Front::start(port, inner).map_err(|e| live_error(port, e)) {
            Ok(front) => front,
            Err(e) => {
                server.stop().wait_blocking();
                return Err(e);
            }
        };
        let epoch = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX));
        let dt = race.config().dt;
        Ok(LiveServer {
            front: Some(front),
            server: Some(server),
            states,
            events,
            scene: context.channel_builder(SCENE_TOPIC).build(),
            transforms: context.channel_builder(TRANSFORMS_TOPIC).build(),
            log: context.channel_builder(LOG_TOPIC).build(),
            scene_message: foxglove_out::scene(race),
            scene_wanted,
            names: race.entrants().iter().map(|e| e.name.clone()).collect(),
            every: ((1.0 / (TRANSFORM_RATE_HZ * dt)).round() as u64).max(1),
            last_steps: 0,
            frame: 0,
            dt,
            epoch,
            scratch: Vec::with_capacity(1024),
            _context: context,
        })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.front.as_ref().map_or(0, Front::port)
    }

    /// Viewers connected now.
    pub fn clients(&self) -> usize {
        self.server
            .as_ref()
            .map_or(0, WebSocketServerHandle::client_count)
    }

    /// The log time of this frame, ns since the epoch.
    fn now(&self) -> u64 {
        self.epoch + (self.frame as f64 * self.dt * 1e9).round() as u64
    }

    /// Sends what the last step of `race` changed (call after every `race.step()`). Nothing is
    /// encoded for a channel no viewer subscribes to.
    pub fn publish(&mut self, race: &Race) {
        self.frame += 1;
        let now = self.now();
        let at = PartialMetadata::with_log_time(now);
        if self.scene_wanted.swap(false, Ordering::Relaxed) {
            let mut scene = self.scene_message.clone();
            for entity in &mut scene.entities {
                entity.timestamp = Some(foxglove_out::timestamp(now));
            }
            self.scene.log_with_meta(&scene, at);
        }
        if race.steps() > self.last_steps {
            self.last_steps = race.steps();
            for (car, channel) in race.world().car_ids().zip(&self.states) {
                if channel.has_sinks() {
                    self.scratch.clear();
                    CarStateMessage::of(race, car).write_protobuf(&mut self.scratch);
                    channel.log_with_meta(&self.scratch, at);
                }
            }
            if (race.steps() - 1).is_multiple_of(self.every) && self.transforms.has_sinks() {
                for (car, world_car) in race.world().cars().iter().enumerate() {
                    let transform = foxglove_out::transform(car, &world_car.pose(), now);
                    self.transforms.log_with_meta(&transform, at);
                }
            }
        }
        for event in race.events().iter().filter_map(EventMessage::of) {
            self.event(&event, now);
        }
    }

    fn event(&mut self, event: &EventMessage, now: u64) {
        let at = PartialMetadata::with_log_time(now);
        if self.events.has_sinks() {
            self.scratch.clear();
            // Plain structs of numbers and strings: writing JSON into a Vec cannot fail.
            let _ = serde_json::to_writer(&mut self.scratch, event);
            self.events.log_with_meta(&self.scratch, at);
        }
        self.log
            .log_with_meta(&foxglove_out::log(event, &self.names, now), at);
    }

    /// Sends the results and stops the server (viewers are disconnected).
    pub fn finish(mut self, results: &RaceResults) {
        let event = EventMessage::RaceFinished {
            results: Box::new(results.clone()),
        };
        let now = self.now();
        self.event(&event, now);
        self.stop();
    }

    fn stop(&mut self) {
        // The front first, so no viewer arrives as the server goes.
        self.front = None;
        if let Some(server) = self.server.take() {
            server.stop().wait_blocking();
        }
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        self.stop();
    }
}
