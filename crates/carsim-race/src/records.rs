//! Best-lap records per track and car, persisted in a JSON file.
//!
//! Saving writes a temporary file beside the target, flushes it to disk and renames it over the
//! target, so a crash or kill during a save leaves either the old file or the new one, never a
//! torn one. A file that cannot be read as records is reported, kept aside as a backup
//! (`NAME.corrupt-N`) and replaced, never silently lost and never a crash.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The largest records file read, bytes.
pub const MAX_RECORDS_BYTES: u64 = 16 << 20;
const FORMAT: &str = "carsim-records";
const VERSION: u32 = 1;

/// Why records could not be loaded or saved.
#[derive(Debug, Error)]
pub enum RecordsError {
    /// A file operation failed.
    #[error("{path}: {action}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done.
        action: &'static str,
        /// The system's error (in the message, and the error's `source()`).
        #[source]
        error: std::io::Error,
    },
    /// Another carsim session held the records file for longer than we waited.
    #[error(
        "{path}: another carsim session has been saving its records for {waited_s:.0} s; \
         try again when it has finished (or remove {path}.lock if no carsim is running)"
    )]
    Busy {
        /// The records file.
        path: PathBuf,
        /// How long we waited, s.
        waited_s: f64,
    },
    /// The path is a device, FIFO, socket or folder: nothing is read, locked or written there.
    #[error("{path}: that is {what}, not a records file; records are kept in a regular file")]
    NotRegular {
        /// The path.
        path: PathBuf,
        /// What it is ("a device"…).
        what: &'static str,
    },
}

/// What a path holds when it is not a regular file (`None` for a regular file or nothing).
fn refuse_non_regular(path: &Path) -> Result<(), RecordsError> {
    match std::fs::metadata(path) {
        Ok(meta) => match carsim_files::non_regular(&meta) {
            Some(what) => Err(RecordsError::NotRegular {
                path: path.to_owned(),
                what,
            }),
            None => Ok(()),
        },
        Err(_) => Ok(()),
    }
}

/// An exclusive hold on a records file between sessions: an advisory lock on `NAME.lock`
/// beside it, released (and the lock file removed) when dropped. Load, change and save under
/// it, so sessions that end at the same time merge their records instead of each writing over
/// the others'.
#[derive(Debug)]
pub struct RecordsLock {
    file: std::fs::File,
    path: PathBuf,
}

impl Drop for RecordsLock {
    fn drop(&mut self) {
        // Removed while still held, so a session waiting on this file finds, once it gets the
        // lock, that its file is no longer the lock file and takes the new one instead.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// Whether `file` is still the file at `path` (not removed or replaced since it was opened).
fn still_at(file: &std::fs::File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        path.exists()
    }
}

/// The default wait for [`Records::lock`].
pub const RECORDS_LOCK_WAIT: std::time::Duration = std::time::Duration::from_secs(10);

/// One record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// Track name.
    pub track: String,
    /// Car name.
    pub car: String,
    /// What the record belongs to beyond the names: a digest of the track file's and the car
    /// file's content, so that a file edited under the same name does not inherit it (empty
    /// in records saved before carsim kept it).
    #[serde(default)]
    pub key: String,
    /// Best lap, s.
    pub best_lap: f64,
    /// Its sector splits, s.
    pub splits: Vec<f64>,
}

/// All records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Records {
    format: String,
    version: u32,
    records: Vec<Record>,
}

impl Default for Records {
    fn default() -> Self {
        Records {
            format: FORMAT.to_owned(),
            version: VERSION,
            records: Vec::new(),
        }
    }
}

/// Records read from disk, with a warning if the file had to be set aside.
#[derive(Debug)]
pub struct Loaded {
    /// The records.
    pub records: Records,
    /// What went wrong with the old file, and where its backup is.
    pub warning: Option<String>,
}

/// A lap time a race can give: positive, and within the longest race time limit (1e6 s); a
/// file that says otherwise was edited, and is kept aside rather than shown as 309 digits.
fn plausible_lap(time: f64) -> bool {
    time.is_finite() && time > 0.0 && time <= 1e6
}

fn io<'a>(
    path: &'a Path,
    action: &'static str,
) -> impl FnOnce(std::io::Error) -> RecordsError + 'a {
    move |error| RecordsError::Io {
        path: path.to_owned(),
        action,
        error,
    }
}

impl Records {
    /// Loads records; a missing file is no records; a corrupt one is backed up and reported.
    ///
    /// # Errors
    /// A file that cannot be read (other than a missing one), or a corrupt one that cannot be
    /// moved aside.
    pub fn load(path: &Path) -> Result<Loaded, RecordsError> {
        refuse_non_regular(path)?;
        let meta = match std::fs::metadata(path) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                return Ok(Loaded {
                    records: Records::default(),
                    warning: None,
                });
            }
            Err(e) => return Err(io(path, "cannot read the records file")(e)),
        };
        let problem = if meta.len() > MAX_RECORDS_BYTES {
            Some(format!(
                "it is {} bytes, more than a records file can be",
                meta.len()
            ))
        } else {
            let bytes = carsim_files::read_bounded(path, MAX_RECORDS_BYTES)
                .map_err(io(path, "cannot read the records file"))?;
            match serde_json::from_slice::<Records>(&bytes) {
                Ok(r)
                    if r.format == FORMAT
                        && r.version == VERSION
                        && r.records.iter().all(|x| plausible_lap(x.best_lap)) =>
                {
                    return Ok(Loaded {
                        records: r,
                        warning: None,
                    });
                }
                Ok(r) if r.format != FORMAT => Some(format!(
                    "it is not a carsim records file (format {:?})",
                    r.format
                )),
                Ok(r) if r.version != VERSION => Some(format!(
                    "it has version {}, this carsim reads version {VERSION}",
                    r.version
                )),
                Ok(_) => Some("it holds an impossible lap time".to_owned()),
                Err(e) => Some(format!("it is not valid records JSON ({e})")),
            }
        };
        let backup = Self::backup_path(path);
        std::fs::rename(path, &backup)
            .map_err(io(path, "cannot set the corrupt records file aside"))?;
        let warning = format!(
            "{}: {}; kept it as {} and started new records",
            path.display(),
            problem.unwrap_or_default(),
            backup.display()
        );
        Ok(Loaded {
            records: Records::default(),
            warning: Some(warning),
        })
    }

    fn backup_path(path: &Path) -> PathBuf {
        (1..)
            .map(|n| {
                let mut name = path.as_os_str().to_owned();
                name.push(format!(".corrupt-{n}"));
                PathBuf::from(name)
            })
            .find(|p| !p.exists())
            .unwrap_or_else(|| path.with_extension("corrupt"))
    }

    /// The record for a track and car, with `key` the digest of their files ([`Record::key`]).
    pub fn best(&self, track: &str, car: &str, key: &str) -> Option<&Record> {
        self.records
            .iter()
            .find(|r| r.track == track && r.car == car && r.key == key)
    }

    /// Every record.
    pub fn records(&self) -> &[Record] {
        &self.records
    }

    /// A record for the same track and car names kept for other content (another version of
    /// the track or car file), if there is one: it is kept, and not compared with.
    pub fn other_version(&self, track: &str, car: &str, key: &str) -> Option<&Record> {
        self.records
            .iter()
            .find(|r| r.track == track && r.car == car && r.key != key)
    }

    /// Offers a lap; returns true if it is a new record.
    pub fn submit(
        &mut self,
        track: &str,
        car: &str,
        key: &str,
        lap_time: f64,
        splits: &[f64],
    ) -> bool {
        if !plausible_lap(lap_time) {
            return false;
        }
        let record = Record {
            track: track.to_owned(),
            car: car.to_owned(),
            key: key.to_owned(),
            best_lap: lap_time,
            splits: splits.to_vec(),
        };
        match self
            .records
            .iter_mut()
            .find(|r| r.track == track && r.car == car && r.key == key)
        {
            Some(old) if old.best_lap <= lap_time => false,
            Some(old) => {
                *old = record;
                true
            }
            None => {
                self.records.push(record);
                true
            }
        }
    }

    /// Takes the records file's lock, waiting up to `wait` for another session to release it.
    ///
    /// # Errors
    /// [`RecordsError::Io`] when the lock file cannot be opened, [`RecordsError::Busy`]
    /// when the wait runs out.
    pub fn lock(path: &Path, wait: std::time::Duration) -> Result<RecordsLock, RecordsError> {
        refuse_non_regular(path)?;
        let mut name = path.file_name().unwrap_or_default().to_owned();
        name.push(".lock");
        let lock_path = path.with_file_name(name);
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|error| RecordsError::Io {
                path: dir.to_owned(),
                action: "cannot create the folder",
                error,
            })?;
        }
        let started = std::time::Instant::now();
        loop {
            let file = std::fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&lock_path)
                .map_err(|error| RecordsError::Io {
                    path: lock_path.clone(),
                    action: "cannot open the lock file",
                    error,
                })?;
            match file.try_lock() {
                // The holder before us removes the lock file as it lets go: if ours is no longer
                // the one at the path, open the new one and queue again.
                Ok(()) if still_at(&file, &lock_path) => {
                    return Ok(RecordsLock {
                        file,
                        path: lock_path,
                    });
                }
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) if started.elapsed() < wait => {
                    std::thread::sleep(std::time::Duration::from_millis(20));
                }
                Err(std::fs::TryLockError::WouldBlock) => {
                    return Err(RecordsError::Busy {
                        path: path.to_owned(),
                        waited_s: started.elapsed().as_secs_f64(),
                    });
                }
                Err(std::fs::TryLockError::Error(error)) => {
                    return Err(RecordsError::Io {
                        path: lock_path,
                        action: "cannot lock",
                        error,
                    });
                }
            }
        }
    }

    /// Writes the records atomically (temporary file, flush, rename); hold [`Records::lock`]
    /// from the load to here when other sessions may save too.
    ///
    /// # Errors
    /// The system's error creating the directory or writing the file; the old file is then
    /// left as it was.
    pub fn save(&self, path: &Path) -> Result<(), RecordsError> {
        self.write(path, None)
    }

    /// Simulates a crash during a save: writes only `bytes` bytes of the temporary file and
    /// stops, as a killed process would. For tests of the atomic save.
    #[doc(hidden)]
    pub fn save_interrupted(&self, path: &Path, bytes: usize) -> Result<(), RecordsError> {
        self.write(path, Some(bytes))
    }

    fn write(&self, path: &Path, crash_after: Option<usize>) -> Result<(), RecordsError> {
        // Serialising plain structs of strings and numbers cannot fail.
        let text = serde_json::to_vec_pretty(self).unwrap_or_default();
        let Some(bytes) = crash_after else {
            return carsim_files::write_atomically(path, &text)
                .map_err(io(path, "cannot save the records"));
        };
        // A crash half way: the temporary file is left as a killed process leaves it.
        let tmp = carsim_files::temporary_beside(path);
        if let Some(dir) = tmp.parent() {
            std::fs::create_dir_all(dir).map_err(io(dir, "cannot create the records directory"))?;
        }
        std::fs::write(&tmp, &text[..bytes.min(text.len())])
            .map_err(io(&tmp, "cannot write the records"))
    }
}
