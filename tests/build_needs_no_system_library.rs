//! Building carsim needs no system development package: no crate in the dependency graph (for
//! this platform) declares a native library it links at build time, except those on the short
//! list below, each with the reason it needs nothing installed.
//!
//! A crate's `links` key is how Cargo marks a crate that links a native library; a new one in
//! the graph (say, a sound or input crate that wants ALSA's or udev's headers) fails here with
//! its name and the chain that pulls it in, long before a user's build fails on it.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

/// The crates allowed a `links` key, and why each needs no system package.
const ALLOWED: &[(&str, &str)] = &[
    (
        "lz4-sys",
        "builds liblz4 from the source bundled in the crate (gcc only)",
    ),
    (
        "zstd-sys",
        "builds libzstd from the source bundled in the crate (gcc only)",
    ),
    (
        "fdk-aac-sys",
        "builds FDK AAC from the source bundled in the crate (gcc only)",
    ),
    (
        "openh264-sys2",
        "builds OpenH264 from the source bundled in the crate (gcc only)",
    ),
    (
        "pyo3-ffi",
        "the Python extension links no libpython; it needs only the interpreter, found at build time",
    ),
    (
        "pyo3",
        "marks the one pyo3 in the graph; links nothing itself",
    ),
    (
        "rayon-core",
        "marks the one rayon thread pool in the graph; links nothing",
    ),
    (
        "wasm-bindgen-shared",
        "marks the one wasm-bindgen in the graph; links nothing",
    ),
];

fn host() -> String {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_owned());
    let out = Command::new(rustc)
        .arg("-vV")
        .output()
        .expect("rustc -vV runs");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: ").map(str::to_owned))
        .expect("rustc -vV names the host")
}

#[test]
fn no_crate_links_a_system_library_that_needs_a_dev_package() {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_owned());
    let out = Command::new(cargo)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--locked",
            "--filter-platform",
        ])
        .arg(host())
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("cargo metadata runs");
    assert!(
        out.status.success(),
        "cargo metadata: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let metadata: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let packages = metadata["packages"].as_array().expect("packages");
    // Only the crates this platform's build actually uses (the resolved graph).
    let resolved: BTreeSet<&str> = metadata["resolve"]["nodes"]
        .as_array()
        .expect("resolve nodes")
        .iter()
        .filter_map(|n| n["id"].as_str())
        .collect();
    let mut linking = BTreeMap::new();
    for package in packages {
        let id = package["id"].as_str().unwrap_or_default();
        if let Some(links) = package["links"].as_str()
            && resolved.contains(id)
        {
            let name = package["name"].as_str().unwrap_or_default();
            linking.insert(name.to_owned(), links.to_owned());
        }
    }
    // The check must see the graph at all: the bundled encoders are always in it.
    assert!(
        linking.contains_key("zstd-sys"),
        "zstd-sys (the recordings' compression) should be found: {linking:?}"
    );
    let unexpected: Vec<String> = linking
        .iter()
        .filter(|(name, _)| !ALLOWED.iter().any(|(allowed, _)| allowed == name))
        .map(|(name, links)| format!("{name} (links = {links:?})"))
        .collect();
    assert!(
        unexpected.is_empty(),
        "these crates link a native library at build time, which may need a -dev package on a \
         user's machine; load it at run time instead, or add it to ALLOWED with the reason it \
         needs nothing installed: {unexpected:?} (`cargo tree -i NAME` shows who pulls it in)"
    );
    for (name, why) in ALLOWED {
        assert!(!why.is_empty(), "{name} needs a reason");
    }
}
