//! The rule for a command's outputs, checked before any work is done.
//!
//! An output:
//! * has the extension its kind needs (`.mcap`, `.wav`, `.png`…);
//! * never replaces an input of the same command, nor another output of it;
//! * never replaces a file that is not of its own kind (a recording is not a WAV), nor anything
//!   that is not a regular file: a device, a FIFO, a socket or a folder is refused without being
//!   opened, so refusing it never touches it;
//! * replaces a file of its own kind only when forced (`--force`, or `force=True` in Python).
//!
//! Paths are compared as the files they name (absolute, links resolved), so two spellings of one
//! file are one file.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// What an output holds, which decides its extension and how an existing file of the same kind
/// is recognised.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum Kind {
    /// An MCAP recording (`.mcap`).
    Recording,
    /// A 16-bit PCM WAV (`.wav`).
    Wav,
    /// A PNG picture (`.png`).
    Png,
    /// An MP4 video (`.mp4`).
    Mp4,
    /// An animated GIF (`.gif`).
    Gif,
    /// A carsim records file (`.json`).
    Records,
    /// A carsim settings file (`.json`).
    Settings,
    /// A carsim track file (`.toml`).
    Track,
}

impl Kind {
    /// The extension an output of this kind must have, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Kind::Recording => "mcap",
            Kind::Wav => "wav",
            Kind::Png => "png",
            Kind::Mp4 => "mp4",
            Kind::Gif => "gif",
            Kind::Records | Kind::Settings => "json",
            Kind::Track => "toml",
        }
    }

    /// The kind in a user's words, for messages.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Recording => "carsim recording",
            Kind::Wav => "WAV file",
            Kind::Png => "PNG picture",
            Kind::Mp4 => "MP4 video",
            Kind::Gif => "GIF",
            Kind::Records => "carsim records file",
            Kind::Settings => "carsim settings file",
            Kind::Track => "carsim track file",
        }
    }

    /// Whether `head`, the first bytes of a file, are those of this kind.
    pub fn recognises(self, head: &[u8]) -> bool {
        match self {
            Kind::Recording => head.starts_with(b"\x89MCAP0\r\n"),
            Kind::Wav => head.len() >= 12 && &head[..4] == b"RIFF" && &head[8..12] == b"WAVE",
            Kind::Png => head.starts_with(b"\x89PNG\r\n\x1a\n"),
            Kind::Mp4 => head.len() >= 8 && &head[4..8] == b"ftyp",
            Kind::Gif => head.starts_with(b"GIF87a") || head.starts_with(b"GIF89a"),
            Kind::Records => json_with_format(head, "carsim-records"),
            Kind::Settings => json_with_format(head, "carsim-settings"),
            Kind::Track => track_file(head),
        }
    }

    /// Whether the regular file at `path` is of this kind, by its first bytes (false for what
    /// cannot be read). Only call it on a regular file: opening a FIFO would wait for a writer.
    pub fn holds(self, path: &Path) -> bool {
        self.recognises(&head(path))
    }
}

/// A track file's TOML: after its comments, `name = …` first (as carsim writes them, and as the
/// bundled ones begin).
fn track_file(head: &[u8]) -> bool {
    let text = String::from_utf8_lossy(head);
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .is_some_and(|l| {
            l.strip_prefix("name")
                .is_some_and(|rest| rest.trim_start().starts_with('='))
        })
}

/// A JSON object whose `"format"` field (within the first bytes) names `format`.
fn json_with_format(head: &[u8], format: &str) -> bool {
    let text = String::from_utf8_lossy(head);
    let text = text.trim_start_matches('\u{feff}').trim_start();
    text.starts_with('{') && text.contains("\"format\"") && text.contains(&format!("\"{format}\""))
}

/// Why an output was refused.
#[derive(Debug, Error, PartialEq, Eq)]
#[non_exhaustive]
pub enum OutputError {
    /// The path does not end in the kind's extension.
    #[error("{flag} {path}: a {kind} must end in .{extension}")]
    Extension {
        /// The option that named it (`--audio`, `-o`, `record=`).
        flag: String,
        /// The path as given.
        path: PathBuf,
        /// The kind, in words.
        kind: &'static str,
        /// The extension it needs.
        extension: &'static str,
    },
    /// The path is an input of the same command.
    #[error("{flag} {path}: that is an input of this command ({input}); choose another file")]
    Input {
        /// The option.
        flag: String,
        /// The path as given.
        path: PathBuf,
        /// The input, as the command named it.
        input: PathBuf,
    },
    /// Two outputs of the command name one file.
    #[error("{flag} {path}: {other} writes that file too; give each output its own file")]
    Twice {
        /// The option.
        flag: String,
        /// The path as given.
        path: PathBuf,
        /// The other option.
        other: String,
    },
    /// The path is a device, FIFO, socket or folder.
    #[error("{flag} {path}: that is {what}, not a regular file; outputs are written to files")]
    NotRegular {
        /// The option.
        flag: String,
        /// The path as given.
        path: PathBuf,
        /// What it is ("a folder", "a device"…).
        what: &'static str,
    },
    /// The file exists and is not of the output's kind.
    #[error("{flag} {path}: the file exists and is not a {kind}; it is left as it is")]
    OtherKind {
        /// The option.
        flag: String,
        /// The path as given.
        path: PathBuf,
        /// The output's kind, in words.
        kind: &'static str,
    },
    /// The file exists, of the output's kind, and nothing said to replace it.
    #[error("{flag} {path}: the {kind} exists; {how} to replace it{suggestion}")]
    Exists {
        /// The option.
        flag: String,
        /// The path as given.
        path: PathBuf,
        /// The output's kind, in words.
        kind: &'static str,
        /// How to force it here ("add --force", "pass force=True").
        how: &'static str,
        /// A free name to use instead, as ", or use NAME", or nothing.
        suggestion: String,
    },
}

/// What a non-regular file system entry is, in words; `None` for a regular file.
pub fn non_regular(meta: &std::fs::Metadata) -> Option<&'static str> {
    let kind = meta.file_type();
    if kind.is_file() {
        return None;
    }
    if kind.is_dir() {
        return Some("a folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return Some("a FIFO");
        }
        if kind.is_socket() {
            return Some("a socket");
        }
        if kind.is_block_device() || kind.is_char_device() {
            return Some("a device");
        }
    }
    Some("not a regular file")
}

/// `path` made absolute and free of `..` and links as far as it exists (the part that does not
/// exist yet is appended as written), so two spellings of one file compare equal.
pub fn identity(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let absolute = if path.is_absolute() {
        path.to_owned()
    } else {
        std::env::current_dir().ok()?.join(path)
    };
    // The nearest ancestor that exists, resolved, with the rest appended.
    let mut rest = Vec::new();
    let mut at = absolute.as_path();
    loop {
        if let Ok(resolved) = at.canonicalize() {
            return Some(rest.iter().rev().fold(resolved, |p, part| p.join(part)));
        }
        rest.push(at.file_name()?.to_owned());
        at = at.parent()?;
    }
}

/// The first bytes of a regular file (at most 256, enough for a JSON file's `format`), or
/// nothing where it cannot be read.
fn head(path: &Path) -> Vec<u8> {
    use std::io::Read;
    let mut bytes = Vec::with_capacity(256);
    if let Ok(file) = std::fs::File::open(path) {
        let _ = file.take(256).read_to_end(&mut bytes);
    }
    bytes
}

/// How the caller's users force a replacement, for the message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Forcing {
    /// A command-line flag: "add --force".
    Flag,
    /// A Python keyword: "pass force=True".
    Keyword,
}

/// The outputs of one command, checked against its inputs and each other as they are claimed.
#[derive(Debug)]
pub struct Outputs {
    inputs: Vec<(PathBuf, PathBuf)>,
    claimed: Vec<(PathBuf, String)>,
    force: bool,
    forcing: Forcing,
}

impl Outputs {
    /// The outputs of a command whose inputs are `inputs` (files it reads: its recording, track,
    /// car, script, records, ghost); `force` lets an output replace a file of its own kind.
    pub fn new<'a>(
        inputs: impl IntoIterator<Item = &'a Path>,
        force: bool,
        forcing: Forcing,
    ) -> Outputs {
        let inputs = inputs
            .into_iter()
            .filter_map(|p| identity(p).map(|id| (id, p.to_owned())))
            .collect();
        Outputs {
            inputs,
            claimed: Vec::new(),
            force,
            forcing,
        }
    }

    /// Claims `path`, named by the option `flag`, as an output of `kind`.
    ///
    /// # Errors
    /// An [`OutputError`] saying which part of the rule the path breaks.
    pub fn claim(&mut self, flag: &str, path: &Path, kind: Kind) -> Result<(), OutputError> {
        self.claim_as(flag, path, kind, None)
    }

    /// As [`Outputs::claim`], naming `free` (a name that replaces nothing) in the message when
    /// the file exists.
    ///
    /// # Errors
    /// As [`Outputs::claim`].
    pub fn claim_as(
        &mut self,
        flag: &str,
        path: &Path,
        kind: Kind,
        free: Option<&Path>,
    ) -> Result<(), OutputError> {
        let fail_path = path.to_owned();
        // A path that cannot be made absolute (no current folder) is compared as written.
        let id = identity(path).unwrap_or_else(|| path.to_owned());
        if let Some((_, input)) = self.inputs.iter().find(|(i, _)| *i == id) {
            return Err(OutputError::Input {
                flag: flag.to_owned(),
                path: fail_path,
                input: input.clone(),
            });
        }
        if let Some((_, other)) = self.claimed.iter().find(|(c, _)| *c == id) {
            return Err(OutputError::Twice {
                flag: flag.to_owned(),
                path: fail_path,
                other: other.clone(),
            });
        }
        let has_extension = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case(kind.extension()));
        if !has_extension {
            return Err(OutputError::Extension {
                flag: flag.to_owned(),
                path: fail_path,
                kind: kind.name(),
                extension: kind.extension(),
            });
        }
        // A link is judged by what it points to: a link to a device is a device.
        // Nothing there yet (a missing folder is made when the output is written), or
        // unreadable metadata (a folder without permission): the write will say why.
        if let Ok(meta) = std::fs::symlink_metadata(path) {
            let meta = if meta.file_type().is_symlink() {
                std::fs::metadata(path).unwrap_or(meta)
            } else {
                meta
            };
            if let Some(what) = non_regular(&meta) {
                return Err(OutputError::NotRegular {
                    flag: flag.to_owned(),
                    path: fail_path,
                    what,
                });
            }
            if !kind.holds(path) {
                return Err(OutputError::OtherKind {
                    flag: flag.to_owned(),
                    path: fail_path,
                    kind: kind.name(),
                });
            }
            if !self.force {
                return Err(OutputError::Exists {
                    flag: flag.to_owned(),
                    path: fail_path,
                    kind: kind.name(),
                    how: match self.forcing {
                        Forcing::Flag => "add --force",
                        Forcing::Keyword => "pass force=True",
                    },
                    suggestion: free
                        .map(|f| format!(", or use {}", f.display()))
                        .unwrap_or_default(),
                });
            }
        }
        self.claimed.push((id, flag.to_owned()));
        Ok(())
    }
}

/// The first free name beside `path`: `path` itself, else `stem-2.ext`, `stem-3.ext`…
pub fn next_free(path: &Path) -> PathBuf {
    if std::fs::symlink_metadata(path).is_err() {
        return path.to_owned();
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let extension = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    (2u32..10_000)
        .map(|n| path.with_file_name(format!("{stem}-{n}{extension}")))
        .find(|p| std::fs::symlink_metadata(p).is_err())
        .unwrap_or_else(|| path.to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_kind_knows_its_own_first_bytes_and_no_other() {
        let heads: [(Kind, &[u8]); 7] = [
            (Kind::Recording, b"\x89MCAP0\r\n...."),
            (Kind::Wav, b"RIFF\x24\x00\x00\x00WAVEfmt "),
            (Kind::Png, b"\x89PNG\r\n\x1a\n...."),
            (Kind::Mp4, b"\x00\x00\x00\x20ftypisom"),
            (Kind::Gif, b"GIF89a.."),
            (Kind::Records, b"{\n  \"format\": \"carsim-records\""),
            (
                Kind::Settings,
                b"{\"format\":\"carsim-settings\",\"version\":1}",
            ),
        ];
        for (kind, bytes) in heads {
            for (other, other_bytes) in heads {
                assert_eq!(
                    kind.recognises(other_bytes),
                    kind == other,
                    "{kind:?} on the head of a {other:?}: {bytes:?}"
                );
            }
            assert!(!kind.recognises(b""), "{kind:?} on an empty file");
        }
    }

    #[test]
    fn the_next_free_name_counts_up_beside_the_file() {
        let dir = std::env::temp_dir().join(format!("carsim-files-free-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        let first = dir.join("race.mcap");
        assert_eq!(next_free(&first), first);
        std::fs::write(&first, b"x").expect("written");
        std::fs::write(dir.join("race-2.mcap"), b"x").expect("written");
        assert_eq!(next_free(&first), dir.join("race-3.mcap"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
