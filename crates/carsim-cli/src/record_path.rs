//! Where `--record` writes, safely: never over an input of the same command (its track, car,
//! script, records file or ghost), never over a file that is not a carsim recording unless
//! `--force`, never over an earlier recording under a default name; and through a temporary
//! file renamed into place at the end, so a failed or interrupted recording leaves the old
//! file (if any) untouched and no stray temporary behind.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::status::Usage;

/// The first bytes of every MCAP file.
const MCAP_MAGIC: &[u8] = b"\x89MCAP0\r\n";

/// `path` made absolute and free of `..` and links where it exists (its folder where it
/// does not), so two spellings of one file compare equal.
fn identity(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.canonicalize().ok()?,
        _ => std::env::current_dir().ok()?,
    };
    Some(dir.join(path.file_name()?))
}

fn is_recording(path: &Path) -> bool {
    use std::io::Read;
    let mut head = [0u8; 8];
    std::fs::File::open(path)
        .and_then(|mut f| f.read_exact(&mut head))
        .is_ok_and(|()| head == MCAP_MAGIC)
}

/// Checks an explicit `--record FILE` against the command's `inputs`.
///
/// # Errors
/// [`Usage`] for an input of the command, or for a file that is not a carsim recording
/// without `force`.
pub fn check_explicit(path: &Path, inputs: &[&Path], force: bool) -> Result<()> {
    let target = identity(path);
    for input in inputs {
        if target.is_some() && identity(input) == target {
            return Err(Usage(format!(
                "--record {}: that is an input of this command ({}); choose another file",
                path.display(),
                input.display()
            ))
            .into());
        }
    }
    if path.is_dir() {
        return Err(Usage(format!("--record {}: that is a folder", path.display())).into());
    }
    // A device or a FIFO: the recording goes through a temporary file renamed over its path,
    // which must never replace such a node.
    if path.exists() && !path.is_file() {
        return Err(Usage(format!(
            "--record {}: not a regular file; recordings are written to files",
            path.display()
        ))
        .into());
    }
    if path.exists() && !force && !is_recording(path) {
        return Err(Usage(format!(
            "--record {}: the file exists and is not a carsim recording; \
             add --force to replace it",
            path.display()
        ))
        .into());
    }
    Ok(())
}

/// A default name that replaces nothing: `name.mcap`, else `name-2.mcap`, `name-3.mcap`…
pub fn unused(path: PathBuf) -> PathBuf {
    if !path.exists() {
        return path;
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    (2u32..)
        .map(|n| path.with_file_name(format!("{stem}-{n}.mcap")))
        .find(|p| !p.exists())
        .unwrap_or(path)
}

/// A recording being written to a temporary file beside its final path.
pub struct Pending {
    /// Where it goes when finished.
    pub path: PathBuf,
    /// Where it is written meanwhile.
    pub temporary: PathBuf,
}

impl Pending {
    /// Creates the temporary file.
    ///
    /// # Errors
    /// When the folder or the file cannot be created.
    pub fn create(path: PathBuf) -> Result<(Self, std::fs::File)> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        let temporary = carsim_race::temporary_beside(&path);
        let file = std::fs::File::create(&temporary)
            .with_context(|| format!("cannot create the recording {}", path.display()))?;
        Ok((Pending { path, temporary }, file))
    }

    /// Moves the finished recording into place.
    ///
    /// # Errors
    /// When the rename fails (the temporary file is removed).
    pub fn commit(self) -> Result<PathBuf> {
        if let Err(e) = std::fs::rename(&self.temporary, &self.path) {
            let _ = std::fs::remove_file(&self.temporary);
            return Err(e)
                .with_context(|| format!("cannot write the recording {}", self.path.display()));
        }
        Ok(self.path)
    }

    /// Gives up: removes the temporary file.
    pub fn abandon(self) {
        let _ = std::fs::remove_file(&self.temporary);
    }
}
