//! Ghosts: a time trial's player inputs from the start to the end of its best lap, kept as an
//! MCAP recording beside the records file, and raced against as a car with no presence.

use std::path::{Path, PathBuf};

use carsim_world::CarInput;

use crate::error::TelemetryError;
use crate::mcap_out::{CHUNK_BYTES, Chunk};
use crate::messages::{self, InputMessage};
use crate::meta::RecordingMeta;
use crate::recorder::inputs_topic;
use crate::replay::Recording;

/// Where the ghost of a track and car lives, beside the records file.
pub fn ghost_path(records_file: &Path, track: &str, car: &str) -> PathBuf {
    let slug = |s: &str| {
        s.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '-'
                }
            })
            .collect::<String>()
    };
    let dir = records_file.parent().unwrap_or(Path::new("."));
    dir.join("ghosts")
        .join(format!("{}--{}.mcap", slug(track), slug(car)))
}

/// Writes a ghost atomically (temporary file, then rename).
pub fn write_ghost(
    path: &Path,
    meta: &RecordingMeta,
    track_toml: &str,
    car_toml: &str,
    inputs: &[CarInput],
) -> Result<(), TelemetryError> {
    let fail = |m: String| TelemetryError::Write {
        path: path.display().to_string(),
        message: m,
    };
    let origin = path.display().to_string();
    let mut w = crate::recorder::start_writer(Vec::new(), &origin, meta, track_toml, car_toml)?;
    let schema = w
        .schema(
            "carsim.Inputs",
            "jsonschema",
            messages::input_schema().as_bytes(),
        )
        .map_err(|e| fail(e.to_string()))?;
    let channel = w
        .channel(schema, &inputs_topic(0), "json", &Default::default())
        .map_err(|e| fail(e.to_string()))?;
    let mut chunk = Chunk::default();
    for (step, input) in inputs.iter().enumerate() {
        let m = InputMessage::new(step as u64, input);
        let t = (step as f64 * meta.dt * 1e9).round() as u64;
        // Writing JSON into a Vec cannot fail.
        chunk.message(channel, step as u32 + 1, t, |out| {
            let _ = serde_json::to_writer(out, &m);
        });
        if chunk.len() >= CHUNK_BYTES {
            w.chunk(&chunk).map_err(|e| fail(e.to_string()))?;
            chunk.clear();
        }
    }
    w.chunk(&chunk).map_err(|e| fail(e.to_string()))?;
    let bytes = w.finish().map_err(|e| fail(e.to_string()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    let tmp = path.with_extension(format!("mcap.tmp-{}", std::process::id()));
    // Written and synced in full before it replaces the old ghost; never left half-written.
    let written = (|| {
        use std::io::Write;
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(&bytes)?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(e.to_string()));
    }
    Ok(())
}

/// Reads a ghost: its metadata and the player's inputs.
pub fn read_ghost(path: &Path) -> Result<(RecordingMeta, Vec<CarInput>), TelemetryError> {
    let rec = Recording::load(path)?;
    let inputs = rec.inputs.into_iter().next().flatten().unwrap_or_default();
    Ok((rec.meta, inputs))
}
