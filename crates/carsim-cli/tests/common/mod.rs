//! Running the `carsim` binary as a user would, shared by the CLI tests.
// Each test file uses only some of these.
#![allow(dead_code)]

use std::process::{Command, Output};

/// Runs `carsim` with `args`.
pub fn carsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(args)
        .output()
        .expect("the carsim binary runs")
}

/// A 1-lap race on the oval against one opponent, recorded into `d`; the file's path.
pub fn recorded_oval_race(d: &std::path::Path) -> String {
    let file = d.join("r.mcap");
    let file_s = file.to_str().unwrap().to_owned();
    ok(&carsim(&[
        "race",
        "--laps",
        "1",
        "--opponents",
        "1",
        "--track",
        "oval",
        "--record",
        &file_s,
    ]));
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
