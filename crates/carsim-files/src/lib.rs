//! # carsim-files
//!
//! carsim's one rule for the files a user points it at, in one place, so that every command and
//! the Python package keep it alike:
//!
//! * **inputs** are regular files, read whole with a bound ([`read_bounded`]): a device, a FIFO
//!   or a folder is refused at once, and `/dev/zero` cannot fill memory;
//! * **outputs** are claimed before any work ([`Outputs::claim`]): the extension of their
//!   [`Kind`], never an input of the same command nor another of its outputs, never a file of
//!   another kind nor a device, FIFO, socket or folder, and a file of their own kind only when
//!   forced;
//! * **writes** are whole or absent ([`write_atomically`]): a temporary file beside the target
//!   ([`temporary_beside`]), synced, renamed over it.
#![forbid(unsafe_code)]

mod atomic;
mod bounded;
mod guard;
mod names;

pub use atomic::{temporary_beside, write_atomically, write_atomically_with};
pub use bounded::read_bounded;
pub use guard::{Forcing, Kind, OutputError, Outputs, identity, next_free, non_regular};
pub use names::slug;
