//! Ghosts: a time trial's player inputs from the start to the end of its best lap, kept as an
//! MCAP recording beside the records file, and raced against as a car with no presence.

use std::path::{Path, PathBuf};

use carsim_world::CarInput;

use crate::error::{TelemetryError, read_error};
use crate::messages::{InputMessage, RecordFormat};
use crate::meta::RecordingMeta;
use crate::read::replay::Recording;
use crate::write::mcap_out::{CHUNK_BYTES, Chunk};
use crate::write::recorder::inputs_topic;
use crate::write::recorder::werr;

/// What a record and its ghost belong to: the track file's and the car's content, digested
/// (so an edited file under the same name, or a car called "Porsche Boxster S" with another
/// engine, keeps records of its own).
pub fn record_key(track_text: &str, params: &carsim_core::CarParams) -> String {
    let track = crate::meta::content_hash(track_text.as_bytes());
    let car = crate::meta::content_hash(params.as_driven().to_toml_string().as_bytes());
    format!(
        "{}-{}",
        &track[..8.min(track.len())],
        &car[..8.min(car.len())]
    )
}

/// Where the ghost of a track and car (of the content `key`, [`record_key`]) lives, beside
/// the records file.
pub fn ghost_path(records_file: &Path, track: &str, car: &str, key: &str) -> PathBuf {
    use carsim_files::slug;
    let dir = records_file.parent().unwrap_or(Path::new("."));
    dir.join("ghosts")
        .join(format!("{}--{}--{key}.mcap", slug(track), slug(car)))
}

/// Writes a ghost atomically (temporary file, then rename).
///
/// # Errors
/// [`TelemetryError::WriteGhost`] naming the file, when it cannot be written; an old ghost is
/// then kept.
pub fn write_ghost(
    path: &Path,
    meta: &RecordingMeta,
    track_toml: &str,
    car_toml: &str,
    inputs: &[CarInput],
) -> Result<(), TelemetryError> {
    write_ghost_file(path, meta, track_toml, car_toml, inputs).map_err(|e| match e {
        TelemetryError::Write { path, error } => TelemetryError::WriteGhost { path, error },
        other => other,
    })
}

fn write_ghost_file(
    path: &Path,
    meta: &RecordingMeta,
    track_toml: &str,
    car_toml: &str,
    inputs: &[CarInput],
) -> Result<(), TelemetryError> {
    check_inputs(path, inputs)?;
    let origin = path.display().to_string();
    let mut w =
        crate::write::recorder::start_writer(Vec::new(), &origin, meta, track_toml, car_toml)?;
    // In protobuf, as recordings are by default.
    let format = RecordFormat::Protobuf;
    let [_, (name, encoding, data)] = crate::write::recorder::step_schemas(format);
    let schema = w.schema(name, encoding, &data).map_err(werr(&origin))?;
    let channel = w
        .channel(
            schema,
            &inputs_topic(0),
            format.message_encoding(),
            &Default::default(),
        )
        .map_err(werr(&origin))?;
    let mut chunk = Chunk::default();
    for (step, input) in inputs.iter().enumerate() {
        let m = InputMessage::of(step as u64, input);
        let t = (step as f64 * meta.dt * 1e9).round() as u64;
        chunk.message(channel, step as u32 + 1, t, |out| m.encode(format, out));
        if chunk.len() >= CHUNK_BYTES {
            w.chunk(&chunk).map_err(werr(&origin))?;
            chunk.clear();
        }
    }
    w.chunk(&chunk).map_err(werr(&origin))?;
    let bytes = w.finish().map_err(werr(&origin))?;
    // Written and synced in full before it replaces the old ghost; never left half-written.
    carsim_files::write_atomically(path, &bytes).map_err(werr(&origin))
}

/// Reads a ghost: its metadata and the player's inputs.
///
/// # Errors
/// As [`crate::Recording::load`].
pub fn read_ghost(path: &Path) -> Result<(RecordingMeta, Vec<CarInput>), TelemetryError> {
    let rec = Recording::load(path)?;
    let inputs = rec.inputs.into_iter().next().flatten().unwrap_or_default();
    check_inputs(path, &inputs)?;
    Ok((rec.meta, inputs))
}

/// Reads the ghost of a trial whose track and car files have the content `key`
/// ([`record_key`]): the player's inputs, and why the ghost does not belong to them, if it does
/// not (it was driven on another version of the files, or the set-up it carries is unreadable).
/// The file is read once.
///
/// # Errors
/// As [`read_ghost`].
pub fn read_ghost_for(
    path: &Path,
    key: &str,
) -> Result<(Vec<CarInput>, Option<String>), TelemetryError> {
    let rec = Recording::load(path)?;
    let origin = format!("{}:car.toml", path.display());
    let mismatch = match carsim_core::CarParams::from_toml_str(&rec.car_toml, &origin) {
        Err(e) => Some(format!("the car it carries cannot be read ({e})")),
        Ok(params) => {
            let theirs = record_key(&rec.track_toml, &params);
            (theirs != key).then(|| {
                format!(
                    "it was driven on another version of the track or car (key {theirs}, this \
                     trial's {key})"
                )
            })
        }
    };
    let inputs = rec.inputs.into_iter().next().flatten().unwrap_or_default();
    check_inputs(path, &inputs)?;
    Ok((inputs, mismatch))
}

/// A ghost drives a car: its inputs must be controls a driver could give, as a script's are
/// (NaN included: it is neither in range nor writable as a JSON number).
fn check_inputs(path: &Path, inputs: &[CarInput]) -> Result<(), TelemetryError> {
    for (step, input) in inputs.iter().enumerate() {
        let c = &input.controls;
        let pedal = |v: f64| (0.0..=1.0).contains(&v);
        if !(pedal(c.throttle) && pedal(c.brake) && (-1.0..=1.0).contains(&c.steer)) {
            return Err(read_error(
                &path.display().to_string(),
                format!(
                    "the ghost's input at step {step} is out of range (throttle {}, brake {}, \
                     steer {}): pedals must lie in 0..1 and steering in −1..1",
                    c.throttle, c.brake, c.steer
                ),
            ));
        }
    }
    Ok(())
}
