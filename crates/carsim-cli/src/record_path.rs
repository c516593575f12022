//! A recording written safely: into a temporary file beside its final path, renamed into place
//! at the end, so a failed or interrupted recording leaves the old file (if any) untouched and
//! no stray temporary behind. Which paths may be recorded to is `crate::outputs`'s rule.

use std::path::PathBuf;

use anyhow::{Context, Result};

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
        let temporary = carsim_files::temporary_beside(&path);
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
