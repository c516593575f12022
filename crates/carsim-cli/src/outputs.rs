//! The outputs of a command, held to carsim's one rule for paths (`carsim_files`) before any
//! work is done: each has its kind's extension, none replaces an input of the command, another
//! of its outputs, a file of another kind or a device, FIFO, socket or folder, and a file of its
//! own kind is replaced only with `--force`. A refusal is a usage error (exit code 2), and the
//! path is left exactly as it was.

use std::path::Path;

use anyhow::Result;
use carsim_files::{Forcing, Kind, Outputs};

use crate::status::Usage;

/// The outputs one command claims.
pub struct CommandOutputs {
    outputs: Outputs,
}

impl CommandOutputs {
    /// The outputs of a command that reads `inputs`; `force` is its `--force`.
    pub fn new(inputs: &[&Path], force: bool) -> CommandOutputs {
        CommandOutputs {
            outputs: Outputs::new(inputs.iter().copied(), force, Forcing::Flag),
        }
    }

    /// Claims the file `path`, named by `flag`, as an output of `kind`.
    ///
    /// # Errors
    /// [`Usage`] naming the path and the part of the rule it breaks.
    pub fn claim(&mut self, flag: &str, path: &Path, kind: Kind) -> Result<()> {
        self.outputs
            .claim(flag, path, kind)
            .map_err(|e| Usage(e.to_string()).into())
    }

    /// As [`CommandOutputs::claim`], and naming the next free name when the file exists.
    ///
    /// # Errors
    /// As [`CommandOutputs::claim`].
    pub fn claim_suggesting(&mut self, flag: &str, path: &Path, kind: Kind) -> Result<()> {
        let free = carsim_files::next_free(path);
        let free = (free != path).then_some(free);
        self.outputs
            .claim_as(flag, path, kind, free.as_deref())
            .map_err(|e| Usage(e.to_string()).into())
    }
}

/// Checks a folder a command writes into (`render --out DIR`): a folder or nothing yet, never a
/// file or a device.
///
/// # Errors
/// [`Usage`] when the path exists and is not a folder.
pub fn check_folder(flag: &str, path: &Path) -> Result<()> {
    match std::fs::metadata(path) {
        Ok(meta) if !meta.is_dir() => {
            let what = carsim_files::non_regular(&meta).unwrap_or("a file");
            Err(Usage(format!(
                "{flag} {}: that is {what}, not a folder; frames go into a folder",
                path.display()
            ))
            .into())
        }
        _ => Ok(()),
    }
}
