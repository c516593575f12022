//! One rule for every path: each command that writes a file is pointed at each kind of path a
//! user might give by mistake, and must refuse it, leave it exactly as it was, and not hang.
//!
//! The paths: a device node (made with mknod in a private folder, the same device as
//! /dev/null), a FIFO, a folder, the command's own input, and a file of another kind. A path
//! whose folder is missing is not a mistake: the folder is made. A read-only folder (a
//! read-only tmpfs in a private mount namespace) is refused in the system's words. `carsim
//! play` reads only a regular settings file and changes none that is not one.
//!
//! Device nodes need root (CI runs as root); elsewhere that part says SKIPPED, unless
//! `CARSIM_REQUIRE_MKNOD=1` makes it a failure, and the same for mounts with
//! `CARSIM_REQUIRE_MOUNT=1`.

#![allow(unsafe_code)] // waiting for a child with its resource usage needs libc

mod common;

use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{dir, recorded_oval_race};

/// What a path is, to compare before and after: its type and, for a file, its bytes.
#[derive(Debug, PartialEq)]
enum Seen {
    Missing,
    File(Vec<u8>),
    Folder(Vec<String>),
    Fifo,
    Device(u64),
    Other,
}

fn seen(path: &Path) -> Seen {
    let Ok(meta) = std::fs::symlink_metadata(path) else {
        return Seen::Missing;
    };
    let kind = meta.file_type();
    if kind.is_file() {
        Seen::File(std::fs::read(path).unwrap_or_default())
    } else if kind.is_dir() {
        let mut names: Vec<String> = std::fs::read_dir(path)
            .map(|d| {
                d.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        names.sort();
        Seen::Folder(names)
    } else if kind.is_fifo() {
        Seen::Fifo
    } else if kind.is_char_device() || kind.is_block_device() {
        use std::os::unix::fs::MetadataExt;
        Seen::Device(meta.rdev())
    } else {
        Seen::Other
    }
}

/// Runs carsim with `args`, killing it after 60 s (a hang is a failure); (exit code, stderr).
fn run(args: &[String]) -> (Option<i32>, String) {
    run_in(Command::new(env!("CARGO_BIN_EXE_carsim")).args(args), args)
}

/// `carsim play` with no display: it reads its files, then stops for want of a window.
fn play_without_display(args: &[String]) -> (Option<i32>, String) {
    let mut command = Command::new(env!("CARGO_BIN_EXE_carsim"));
    command
        .arg("play")
        .args(args)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET");
    run_in(&mut command, args)
}

/// The most memory a refused command may take (resident, at its peak): a read of /dev/zero
/// until memory runs out, or frames drawn for an encoder that will refuse them, go far past it.
const MAX_RESIDENT_BYTES: i64 = 768 << 20;

/// Runs `command`, killing it after 60 s (a hang is a failure) and failing if its peak
/// resident memory passes [`MAX_RESIDENT_BYTES`]; (exit code, stderr).
// The child is reaped by wait4 (for its resource usage), not by `Child::wait`.
#[allow(clippy::zombie_processes)]
fn run_in(command: &mut Command, args: &[String]) -> (Option<i32>, String) {
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("carsim starts");
    // Read as it comes, so a chatty command never blocks on a full pipe.
    let mut pipe = child.stderr.take().expect("piped");
    let reader = std::thread::spawn(move || {
        let mut stderr = String::new();
        let _ = std::io::Read::read_to_string(&mut pipe, &mut stderr);
        stderr
    });
    let pid = child.id() as libc::pid_t;
    let started = Instant::now();
    loop {
        let mut status = 0;
        // SAFETY: an all-zero rusage is a valid value for wait4 to fill in.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        // SAFETY: wait4 on our own child's pid, with valid pointers to locals.
        let reaped = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if reaped == pid {
            let stderr = reader.join().unwrap_or_default();
            let peak = usage.ru_maxrss * 1024;
            // Measured at all: the program itself takes more than a megabyte.
            assert!(peak > 1 << 20, "no resource usage for carsim {args:?}");
            assert!(
                peak < MAX_RESIDENT_BYTES,
                "carsim {args:?} took {} MiB: {stderr}",
                peak >> 20
            );
            let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
            return (code, stderr);
        }
        if started.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("carsim {args:?} hung for 60 s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn make_fifo(path: &Path) -> bool {
    Command::new("mkfifo")
        .arg(path)
        .status()
        .is_ok_and(|s| s.success())
}

/// A private device node with /dev/null's numbers (1, 3), or false where mknod is refused.
fn make_device(path: &Path) -> bool {
    Command::new("mknod")
        .arg(path)
        .args(["c", "1", "3"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// A command that writes one output: its arguments with `OUT` where the output goes.
struct Writer {
    name: &'static str,
    /// The arguments; "OUT" is replaced by the path under test, "REC" by a recording.
    args: &'static [&'static str],
    /// The output's extension, for the paths named after it.
    extension: &'static str,
    /// An input of the command with the output's extension, as "own input" (where the command
    /// has one).
    own_input: Option<&'static str>,
}

const WRITERS: &[Writer] = &[
    Writer {
        name: "race --record",
        args: &["race", "--laps", "1", "--opponents", "0", "--record", "OUT"],
        extension: "mcap",
        own_input: None,
    },
    Writer {
        name: "trial --record",
        args: &[
            "trial",
            "--laps",
            "1",
            "--track",
            "oval",
            "--records",
            "RECORDS",
            "--record",
            "OUT",
        ],
        extension: "mcap",
        own_input: None,
    },
    Writer {
        name: "trial --records",
        args: &[
            "trial",
            "--laps",
            "1",
            "--track",
            "oval",
            "--records",
            "OUT",
        ],
        extension: "json",
        own_input: None,
    },
    Writer {
        name: "render --audio",
        args: &["render", "REC", "--audio", "OUT"],
        extension: "wav",
        own_input: Some("REC"),
    },
    Writer {
        name: "render --video",
        args: &["render", "REC", "--video", "OUT"],
        extension: "mp4",
        own_input: Some("REC"),
    },
    Writer {
        name: "render --gif",
        args: &["render", "REC", "--gif", "OUT"],
        extension: "gif",
        own_input: Some("REC"),
    },
    Writer {
        name: "audio --demo",
        args: &["audio", "--demo", "OUT"],
        extension: "wav",
        own_input: None,
    },
    Writer {
        name: "snapshot -o",
        args: &["snapshot", "--size", "64x36", "-o", "OUT"],
        extension: "png",
        own_input: None,
    },
    Writer {
        name: "plot -o",
        args: &["plot", "REC", "-o", "OUT"],
        extension: "png",
        own_input: Some("REC"),
    },
    Writer {
        name: "compare -o",
        args: &["compare", "REC", "REC", "-o", "OUT"],
        extension: "png",
        own_input: Some("REC"),
    },
];

fn required(what: &str) -> bool {
    std::env::var(format!("CARSIM_REQUIRE_{what}")).as_deref() == Ok("1")
}

#[test]
fn no_output_replaces_a_device_a_fifo_a_folder_an_input_or_a_file_of_another_kind() {
    let base = dir("outputs");
    let recording = PathBuf::from(recorded_oval_race(&base));
    let mut devices_tested = false;
    let mut refused = 0;
    for writer in WRITERS {
        let d = base.join(writer.name.replace([' ', '-'], "_"));
        std::fs::create_dir_all(&d).unwrap();
        let ext = writer.extension;
        // (what it is, the path) of every case.
        let mut cases: Vec<(&str, PathBuf)> = Vec::new();
        let fifo = d.join(format!("fifo.{ext}"));
        assert!(make_fifo(&fifo), "mkfifo works here");
        cases.push(("a FIFO", fifo));
        let device = d.join(format!("device.{ext}"));
        if make_device(&device) {
            devices_tested = true;
            cases.push(("a device node", device));
        }
        let folder = d.join(format!("folder.{ext}"));
        std::fs::create_dir_all(&folder).unwrap();
        std::fs::write(folder.join("inside.txt"), "kept").unwrap();
        cases.push(("a folder", folder));
        let other = d.join(format!("notes.{ext}"));
        std::fs::write(&other, "a file of another kind, written by hand").unwrap();
        cases.push(("a file of another kind", other));
        if writer.own_input.is_some() {
            cases.push(("the command's own input", recording.clone()));
        }
        let records = d.join("records.json");
        for (what, path) in &cases {
            let before = seen(path);
            let args: Vec<String> = writer
                .args
                .iter()
                .map(|a| match *a {
                    "OUT" => path.display().to_string(),
                    "REC" => recording.display().to_string(),
                    "RECORDS" => records.display().to_string(),
                    other => (*other).to_owned(),
                })
                .collect();
            let (code, stderr) = run(&args);
            assert_ne!(
                code,
                Some(0),
                "{} over {what} ({}) succeeded",
                writer.name,
                path.display()
            );
            assert!(
                stderr.contains(&path.display().to_string())
                    || stderr.contains(path.file_name().unwrap().to_str().unwrap()),
                "{} over {what}: the message names the path: {stderr}",
                writer.name
            );
            assert_eq!(
                seen(path),
                before,
                "{} over {what} ({}) changed it: {stderr}",
                writer.name,
                path.display()
            );
            refused += 1;
        }
        // No lock file or temporary left beside what was refused.
        let leftovers: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".lock") || n.contains(".tmp-") || n.contains(".corrupt"))
            .collect();
        assert!(leftovers.is_empty(), "{}: left {leftovers:?}", writer.name);
    }
    assert!(refused >= 40, "only {refused} cases ran");
    if !devices_tested {
        assert!(
            !required("MKNOD"),
            "CARSIM_REQUIRE_MKNOD=1 but mknod was refused"
        );
        eprintln!("SKIPPED the device-node cases: mknod is refused here (not root)");
    }
    assert!(
        matches!(seen(&recording), Seen::File(_)),
        "the recording is kept"
    );
}

#[test]
fn play_reads_only_a_regular_settings_file_and_changes_no_other() {
    let d = dir("play-settings");
    let mut cases: Vec<(&str, PathBuf)> = Vec::new();
    let fifo = d.join("fifo.json");
    assert!(make_fifo(&fifo), "mkfifo works here");
    cases.push(("a FIFO", fifo));
    // A device like /dev/zero (1, 5): read, it would never end.
    let zero = d.join("zero.json");
    let made = Command::new("mknod")
        .arg(&zero)
        .args(["c", "1", "5"])
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if made {
        cases.push(("a device node", zero));
    } else {
        assert!(
            !required("MKNOD"),
            "CARSIM_REQUIRE_MKNOD=1 but mknod was refused"
        );
        eprintln!("SKIPPED the device-node case: mknod is refused here (not root)");
    }
    let folder = d.join("folder.json");
    std::fs::create_dir_all(&folder).unwrap();
    cases.push(("a folder", folder));
    let notes = d.join("notes.json");
    std::fs::write(&notes, "[\"not settings\"]").unwrap();
    cases.push(("a file of another kind", notes));
    for (what, path) in &cases {
        let before = seen(path);
        let (code, stderr) =
            play_without_display(&["--settings".into(), path.display().to_string()]);
        // The settings are read (and refused) before the display is looked for.
        assert_eq!(code, Some(1), "{what}: {stderr}");
        assert!(
            stderr.contains(&format!("carsim play: {}", path.display()))
                && stderr.contains("using the defaults"),
            "{what}: {stderr}"
        );
        assert!(stderr.contains("needs a display"), "{what}: {stderr}");
        assert_eq!(seen(path), before, "{what} changed");
    }
}

/// Runs carsim with `args` (where "RO" is replaced by a folder) with a read-only tmpfs mounted
/// on that folder in a private mount namespace. Returns (exit code, stderr), or `None` where
/// no tmpfs can be mounted here.
fn in_a_read_only_folder(base: &Path, args: &[&str]) -> Option<(i32, String)> {
    let mount = base.join("ro");
    std::fs::create_dir_all(&mount).unwrap();
    let log = base.join("log");
    // Exit 97: the mount was refused (a reason to skip).
    let script = r#"mount -t tmpfs -o ro tmpfs "$MNT" || exit 97
"$@" >/dev/null 2>"$LOG.err"
echo $? >"$LOG.code"
"#;
    let args: Vec<String> = args
        .iter()
        .map(|a| a.replace("RO", &mount.display().to_string()))
        .collect();
    let root = Command::new("id").arg("-u").output().ok()?.stdout == b"0\n";
    let status = Command::new("unshare")
        .arg(if root { "-m" } else { "-rm" })
        .args(["sh", "-c", script, "sh", env!("CARGO_BIN_EXE_carsim")])
        .args(&args)
        .env("MNT", &mount)
        .env("LOG", &log)
        .status();
    if !status.as_ref().is_ok_and(|s| s.success()) {
        assert!(
            !required("MOUNT"),
            "CARSIM_REQUIRE_MOUNT=1 but no read-only tmpfs could be mounted ({status:?})"
        );
        return None;
    }
    let read = |ext: &str| std::fs::read_to_string(format!("{}.{ext}", log.display())).unwrap();
    Some((read("code").trim().parse().unwrap(), read("err")))
}

#[test]
fn an_output_in_a_read_only_folder_is_refused_in_the_systems_words() {
    let base = dir("read-only");
    let recording = recorded_oval_race(&base);
    let cases: [(&str, Vec<&str>); 7] = [
        (
            "race --record",
            vec![
                "race",
                "--laps",
                "1",
                "--opponents",
                "0",
                "--record",
                "RO/x.mcap",
            ],
        ),
        (
            "a missing folder inside",
            vec!["race", "--laps", "1", "--record", "RO/new/x.mcap"],
        ),
        (
            "trial --records",
            vec![
                "trial",
                "--laps",
                "1",
                "--track",
                "oval",
                "--records",
                "RO/r.json",
            ],
        ),
        ("audio --demo", vec!["audio", "--demo", "RO/x.wav"]),
        (
            "snapshot -o",
            vec!["snapshot", "--size", "64x36", "-o", "RO/x.png"],
        ),
        (
            "render --audio",
            vec!["render", &recording, "--audio", "RO/x.wav"],
        ),
        ("plot -o", vec!["plot", &recording, "-o", "RO/x.png"]),
    ];
    for (what, args) in cases {
        let Some((code, stderr)) = in_a_read_only_folder(&base, &args) else {
            eprintln!("SKIPPED the read-only folder cases: no tmpfs can be mounted here");
            return;
        };
        assert_eq!(code, 1, "{what}: {stderr}");
        assert!(
            stderr.contains("/ro/"),
            "{what}: the path is named: {stderr}"
        );
        assert!(
            stderr.contains("Read-only file system"),
            "{what}: in the system's words: {stderr}"
        );
        assert!(
            !stderr.contains("Error(") && !stderr.contains("Os {"),
            "{what}: {stderr}"
        );
    }
}

#[test]
fn two_outputs_of_one_command_may_not_share_a_file() {
    let base = dir("twice");
    let recording = recorded_oval_race(&base);
    let out = base.join("x.wav");
    let (code, stderr) = run(&[
        "render".to_owned(),
        recording,
        "--audio".to_owned(),
        out.display().to_string(),
        "--video".to_owned(),
        out.display().to_string(),
    ]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(!out.exists(), "{stderr}");
}

#[test]
fn an_output_of_its_own_kind_is_replaced_only_with_force() {
    let base = dir("own-kind");
    let wav = base.join("demo.wav");
    let wav_s = wav.display().to_string();
    let (code, stderr) = run(&["audio".into(), "--demo".into(), wav_s.clone()]);
    assert_eq!(code, Some(0), "{stderr}");
    let first = std::fs::read(&wav).unwrap();
    std::fs::write(&wav, [&first[..44], &[1, 2, 3, 4]].concat()).unwrap();
    let edited = std::fs::read(&wav).unwrap();
    let (code, stderr) = run(&["audio".into(), "--demo".into(), wav_s.clone()]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("add --force"), "{stderr}");
    assert_eq!(std::fs::read(&wav).unwrap(), edited);
    let (code, stderr) = run(&["audio".into(), "--demo".into(), wav_s, "--force".into()]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(std::fs::read(&wav).unwrap(), first);
}

#[test]
fn an_output_in_a_missing_folder_makes_the_folder() {
    let base = dir("missing-folder");
    let wav = base.join("new/folder/demo.wav");
    let (code, stderr) = run(&["audio".into(), "--demo".into(), wav.display().to_string()]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(std::fs::read(&wav).unwrap().starts_with(b"RIFF"));
}
