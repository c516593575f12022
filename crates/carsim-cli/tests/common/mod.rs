//! Running the `carsim` binary as a user would, shared by the CLI tests.
// Each test file uses only some of these.
#![allow(dead_code)]

pub mod window;

use std::process::{Command, Output};

/// Runs `carsim` with `args`.
pub fn carsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(args)
        .output()
        .expect("the carsim binary runs")
}

/// A `carsim` command line built up in words, as a person types it:
/// `cli("race --laps 1 --record").arg(&file).words("--json").run()`.
pub struct Cli(Command);

/// A command line starting with the whitespace-separated `words`.
pub fn cli(words: &str) -> Cli {
    Cli(Command::new(env!("CARGO_BIN_EXE_carsim"))).words(words)
}

impl Cli {
    /// More arguments, separated by whitespace.
    pub fn words(mut self, words: &str) -> Cli {
        self.0.args(words.split_whitespace());
        self
    }

    /// One argument as it is (a path, or text with spaces).
    pub fn arg(mut self, arg: impl AsRef<std::ffi::OsStr>) -> Cli {
        self.0.arg(arg);
        self
    }

    /// Runs it to the end.
    pub fn run(mut self) -> Output {
        self.0.output().expect("the carsim binary runs")
    }
}

/// A 1-lap race on the oval against one opponent, recorded into `d`; the file's path.
pub fn recorded_oval_race(d: &std::path::Path) -> String {
    let file = d.join("r.mcap");
    let file_s = file.to_str().unwrap().to_owned();
    ok(&cli("race --laps 1 --opponents 1 --track oval --record")
        .arg(&file_s)
        .run());
    file_s
}

/// The standard output of a run that must have succeeded.
pub fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "carsim failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// An empty temporary folder for one test, removed when it goes out of scope, also when the
/// test fails. It derefs to its path, so `dir.join(…)` and `&dir` work as with a `Path`.
pub struct TempDir(tempfile::TempDir);

impl std::ops::Deref for TempDir {
    type Target = std::path::Path;

    fn deref(&self) -> &std::path::Path {
        self.0.path()
    }
}

impl AsRef<std::path::Path> for TempDir {
    fn as_ref(&self) -> &std::path::Path {
        self.0.path()
    }
}

/// A new [`TempDir`], named after the test.
pub fn dir(name: &str) -> TempDir {
    TempDir(
        tempfile::Builder::new()
            .prefix(&format!("carsim-cli-{name}-"))
            .tempdir()
            .expect("a temporary folder"),
    )
}
