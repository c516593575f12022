//! Keeping a time trial's best lap: the record in the records file, and the ghost beside it.
//! `carsim trial` and `carsim play` both keep their laps this way.

use std::path::{Path, PathBuf};

use carsim_core::CarParams;
use carsim_race::{RaceConfig, TrialResults, records::Records};
use carsim_world::CarInput;

use crate::error::TelemetryError;
use crate::meta::RecordingMeta;
use crate::read::ghost::{ghost_path, write_ghost};

/// What keeping a trial's best lap did.
#[derive(Debug, Clone, PartialEq)]
pub struct KeptLap {
    /// The record before, s.
    pub previous: Option<f64>,
    /// Whether the trial set a new record (and its ghost was saved).
    pub improved: bool,
    /// The records file.
    pub records_file: PathBuf,
    /// The ghost's file.
    pub ghost_file: PathBuf,
    /// A problem with the old records file (kept aside as a backup), if there was one.
    pub warning: Option<String>,
    /// A record for the same names kept for another version of the track or car file.
    pub other_version: Option<String>,
}

/// The track and car a trial was driven on, as its ghost records them.
#[derive(Debug, Clone, Copy)]
pub struct TrialSetting<'a> {
    /// Track name.
    pub track_name: &'a str,
    /// The track file's text.
    pub track_text: &'a str,
    /// The car.
    pub params: &'a CarParams,
    /// The trial's set-up.
    pub config: &'a RaceConfig,
}

/// Removes what killed sessions left: `records.json.tmp-PID` beside the records file and
/// `*.mcap.tmp-PID` in its `ghosts/` folder. Only the holder of the records lock writes
/// these, and we hold it, so every one found is stale.
fn remove_stale_temporaries(records_file: &Path) {
    let Some(name) = records_file.file_name().and_then(|n| n.to_str()) else {
        return;
    };
    let dir = records_file
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let stale = |entry: &std::fs::DirEntry, prefix: &str| {
        entry.file_name().to_str().is_some_and(|n| {
            n.strip_prefix(prefix)
                .and_then(|rest| rest.strip_prefix(".tmp-"))
                .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
        })
    };
    if let Ok(entries) = std::fs::read_dir(dir) {
        for entry in entries.flatten() {
            if stale(&entry, name) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
    if let Ok(entries) = std::fs::read_dir(dir.join("ghosts")) {
        for entry in entries.flatten() {
            let ghost = entry.file_name().to_str().and_then(|n| {
                n.split_once(".mcap.tmp-")
                    .map(|(stem, _)| format!("{stem}.mcap"))
            });
            if let Some(ghost) = ghost
                && stale(&entry, &ghost)
            {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
}

/// Submits a trial's best lap to the records file; when it is a new record, keeps the player's
/// `inputs` up to the end of that lap as the ghost beside the records.
///
/// # Errors
/// [`TelemetryError::Records`] when the records file cannot be read or saved,
/// [`TelemetryError::WriteGhost`] when the ghost cannot be written; [`TelemetryError::Records`]
/// also when another session holds the records file for longer than
/// [`carsim_race::records::RECORDS_LOCK_WAIT`].
pub fn keep_best_lap(
    records_file: &Path,
    results: &TrialResults,
    inputs: &[CarInput],
    setting: TrialSetting<'_>,
) -> Result<KeptLap, TelemetryError> {
    // Held to the end: a session that ends at the same time merges its record with ours.
    let _lock = Records::lock(records_file, carsim_race::records::RECORDS_LOCK_WAIT)?;
    remove_stale_temporaries(records_file);
    let loaded = Records::load(records_file)?;
    let mut book = loaded.records;
    let key = crate::read::ghost::record_key(setting.track_text, setting.params);
    let ghost_file = ghost_path(records_file, &results.track, &results.car, &key);
    let previous = book
        .best(&results.track, &results.car, &key)
        .map(|r| r.best_lap);
    let other_version = book
        .other_version(&results.track, &results.car, &key)
        .filter(|_| previous.is_none())
        .map(|r| {
            format!(
                "the record of {:.3} s for {} with the {} was set with another version of the \
                 track or car file; it is kept, and this one has records of its own",
                r.best_lap, results.track, results.car
            )
        });
    let improved = results
        .best_lap
        .as_ref()
        .is_some_and(|lap| book.submit(&results.track, &results.car, &key, lap.time, &lap.splits));
    if improved {
        // The ghost first: a session killed between the two leaves the old record with a
        // faster ghost, never a record without its ghost.
        if let Some(end) = results.best_lap_end_step {
            let inputs = &inputs[..(end as usize).min(inputs.len())];
            let car_text = setting.params.to_toml_string();
            let meta = RecordingMeta::new(
                "ghost",
                setting.track_name,
                setting.track_text,
                setting.params,
                &car_text,
                setting.config,
            );
            write_ghost(&ghost_file, &meta, setting.track_text, &car_text, inputs)?;
        }
        book.save(records_file)?;
    }
    Ok(KeptLap {
        previous,
        improved,
        records_file: records_file.to_owned(),
        ghost_file,
        warning: loaded.warning,
        other_version,
    })
}
