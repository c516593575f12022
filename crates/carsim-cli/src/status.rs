//! How the program ends and what it says on the way, as cargo does: results on stdout, status
//! lines on stderr (silenced by `--quiet`), errors as one `error:` line with their causes and
//! no backtrace, and these exit codes:
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success |
//! | 1 | failure: a file that cannot be read or written, a recording that does not verify… |
//! | 2 | usage: an unknown flag, a value out of range, flags that contradict each other |
//! | 3 | `replay --verify`: recorded by another physics version, so not re-simulated here |
//!
//! A closed pipe (`carsim race --json | head -1`) ends the program quietly.
// Signal dispositions, the user id and the environment at start-up are libc calls (or
// unsafe std ones) with no safe wrapper; each block says why it is sound.
#![allow(unsafe_code)]

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

static QUIET: AtomicBool = AtomicBool::new(false);

/// Silences status lines from now on.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, Ordering::Relaxed);
}

/// Whether status lines are silenced.
pub fn quiet() -> bool {
    QUIET.load(Ordering::Relaxed)
}

/// A status line on stderr, unless `--quiet`.
#[macro_export]
macro_rules! status {
    ($($arg:tt)*) => {
        if !$crate::status::quiet() {
            eprintln!($($arg)*);
        }
    };
}

/// `text` (a name from a file) safe to print on a terminal: control characters (escape
/// sequences, `\r`, `\n`…) are shown escaped instead of acting on the terminal.
pub fn shown(text: &str) -> std::borrow::Cow<'_, str> {
    if text.chars().any(char::is_control) {
        text.chars()
            .map(|c| {
                if c.is_control() {
                    c.escape_default().to_string()
                } else {
                    c.to_string()
                }
            })
            .collect::<String>()
            .into()
    } else {
        text.into()
    }
}

/// `n` and the noun, singular for one: "1 lap", "3 laps".
pub fn count(n: impl Into<u64>, one: &str, many: &str) -> String {
    let n = n.into();
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Writes `image` as a PNG at `path` whole or not at all: encoded in memory, written to a
/// temporary file beside it and renamed over it, so a full disk never leaves an empty or torn
/// PNG. `sync` also flushes it to disk first (one snapshot; not every frame of a video).
pub fn save_png(
    image: &image::RgbaImage,
    path: &std::path::Path,
    sync: bool,
) -> anyhow::Result<()> {
    use anyhow::Context;
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .with_context(|| format!("cannot encode {}", path.display()))?;
    if sync {
        return carsim_files::write_atomically(path, &bytes)
            .with_context(|| format!("cannot write {}", path.display()));
    }
    let temporary = carsim_files::temporary_beside(path);
    let written =
        std::fs::write(&temporary, &bytes).and_then(|()| std::fs::rename(&temporary, path));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&temporary);
        return Err(e).with_context(|| format!("cannot write {}", path.display()));
    }
    Ok(())
}

/// A mistake in how the command was called (exit code 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct Usage(pub String);

/// A recording made by another physics version (exit code 3).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct OtherPhysicsVersion(pub String);

/// `error` and its causes on one line, after colons. A cause that the message before it already
/// ends with is not repeated: carsim's errors name the system's error in their message and also
/// keep it as their `source()`, and a plain chain printed "No space left on device (os error
/// 28): No space left on device (os error 28)".
pub fn one_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if line.ends_with(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// Prints `error` as one line (its causes after colons, no backtrace whatever
/// `RUST_BACKTRACE` says) and gives its exit code; a broken pipe ends quietly with 0.
pub fn report(error: &anyhow::Error) -> ExitCode {
    let broken_pipe = error.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
    });
    if broken_pipe {
        return ExitCode::SUCCESS;
    }
    if let Some(stopped) = error.downcast_ref::<crate::interrupt::Interrupted>() {
        eprintln!("{stopped}");
        return ExitCode::from(130);
    }
    eprintln!("error: {}", one_line(error));
    if error.downcast_ref::<Usage>().is_some() {
        ExitCode::from(2)
    } else if error.downcast_ref::<OtherPhysicsVersion>().is_some() {
        ExitCode::from(3)
    } else {
        ExitCode::FAILURE
    }
}

/// Restores the default action of SIGPIPE (Rust ignores it, so a write to a closed pipe
/// became a panic in `println!`): the program then ends quietly when its reader goes away,
/// as `cat` and cargo do.
pub fn die_quietly_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in `main`, before any thread exists; SIG_DFL is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Gives the graphics stack a private runtime directory where the environment has none:
/// without one, Mesa's Wayland probing printed "error: XDG_RUNTIME_DIR is invalid or not set"
/// twice on every headless render (a server, CI), though nothing had failed.
pub fn give_graphics_a_runtime_dir() {
    let usable = std::env::var_os("XDG_RUNTIME_DIR")
        .map(std::path::PathBuf::from)
        .is_some_and(|dir| dir.is_absolute() && dir.is_dir());
    if usable {
        return;
    }
    // One directory per user, reused: nothing is left behind per run.
    #[cfg(unix)]
    // SAFETY: getuid has no preconditions and cannot fail.
    let user = unsafe { libc::getuid() }.to_string();
    #[cfg(not(unix))]
    let user = String::from("user");
    let dir = std::env::temp_dir().join(format!("carsim-runtime-{user}"));
    if std::fs::create_dir_all(&dir).is_err() {
        return;
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
    }
    // SAFETY: called in `main` before any thread exists (nothing reads the environment
    // concurrently).
    unsafe {
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

/// Warns (even with `--quiet`: it is about the data) that a recording was cut off and only
/// its first part is used.
pub fn warn_cut_off(path: &std::path::Path, rec: &carsim_telemetry::Recording) {
    if let Some(cut_off) = &rec.cut_off {
        eprintln!("warning: {}: {cut_off}", path.display());
    }
}
