//! Every `carsim` command the documentation shows is one the program accepts: each command line
//! in a `sh` block of the README and of `docs/*.md` is given to the real argument parser (with
//! `--help` appended, so that nothing runs), and must be accepted. A renamed flag, a removed
//! option or a value out of range in the docs fails here, naming the file and line.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository's root (this crate sits in `crates/carsim-cli`).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("the repository root")
}

/// The Markdown files a user reads.
fn documents() -> Vec<PathBuf> {
    let root = root();
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    files
}

/// (file, line number, the arguments after `carsim`) of every carsim command in a `sh` block.
fn commands() -> Vec<(String, usize, Vec<String>)> {
    let mut found = Vec::new();
    for file in documents() {
        let text = std::fs::read_to_string(&file).expect("a readable doc");
        let name = file
            .strip_prefix(root())
            .unwrap_or(&file)
            .display()
            .to_string();
        let mut in_sh = false;
        for (number, line) in text.lines().enumerate() {
            let trimmed = line.trim();
            if let Some(fence) = trimmed.strip_prefix("```") {
                in_sh = !in_sh && matches!(fence.trim(), "sh" | "bash" | "shell" | "console");
                continue;
            }
            if !in_sh {
                continue;
            }
            // A comment after the command, a pipe or a redirect: only the command counts.
            let command = trimmed
                .split(" #")
                .next()
                .unwrap_or_default()
                .split(['|', '>'])
                .next()
                .unwrap_or_default()
                .trim();
            let args = if let Some(rest) = command.strip_prefix("carsim ") {
                rest
            } else if let Some(rest) = command.strip_prefix("cargo run --release -- ") {
                rest
            } else {
                continue;
            };
            let args: Vec<String> = args.split_whitespace().map(str::to_owned).collect();
            found.push((name.clone(), number + 1, args));
        }
    }
    found
}

#[test]
fn every_command_in_the_docs_is_accepted_by_the_program() {
    let commands = commands();
    // The docs show dozens of commands; finding few means the extraction broke.
    assert!(
        commands.len() >= 40,
        "only {} commands found in the docs",
        commands.len()
    );
    let mut refused = Vec::new();
    for (file, line, args) in &commands {
        let out = Command::new(env!("CARGO_BIN_EXE_carsim"))
            .args(args)
            .arg("--help")
            .output()
            .expect("the carsim binary runs");
        if !out.status.success() {
            refused.push(format!(
                "{file}:{line}: carsim {}: {}",
                args.join(" "),
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
    }
    assert!(refused.is_empty(), "{}", refused.join("\n"));
}

#[test]
fn a_wrong_flag_in_the_docs_would_be_caught() {
    // The positive control: the same check refuses what the program does not accept.
    for wrong in [
        &["race", "--lapz", "3"][..],
        &["race", "--laps", "0"],
        &["plot", "--colour", "red"],
        &["race", "--opponents", "9"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_carsim"))
            .args(wrong)
            .arg("--help")
            .output()
            .expect("the carsim binary runs");
        assert!(
            !out.status.success(),
            "carsim {wrong:?} --help was accepted"
        );
    }
}

#[test]
fn every_command_of_the_program_is_in_the_docs() {
    let help = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .arg("--help")
        .output()
        .expect("the carsim binary runs");
    let help = String::from_utf8_lossy(&help.stdout).into_owned();
    // Clap lists the commands under "Commands:", one per line, name first.
    let listed: Vec<&str> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|name| *name != "help")
        .collect();
    assert!(listed.len() >= 10, "{help}");
    let cli = std::fs::read_to_string(root().join("docs/cli.md")).expect("docs/cli.md");
    let missing: Vec<&&str> = listed
        .iter()
        .filter(|name| !cli.contains(&format!("carsim {name}")))
        .collect();
    assert!(missing.is_empty(), "docs/cli.md never shows {missing:?}");
}
