//! `carsim snapshot`, run as a user would.

use std::process::Command;

#[test]
fn a_snapshot_of_the_start_grid_is_written_or_the_missing_driver_explained() {
    let out = std::env::temp_dir().join(format!("carsim-shot-{}.png", std::process::id()));
    let run = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args([
            "snapshot",
            "--track",
            "oval",
            "--size",
            "320x180",
            "-o",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    if !run.status.success()
        && err.contains("no graphics adapter")
        && std::env::var("CARSIM_REQUIRE_GPU").as_deref() != Ok("1")
    {
        assert!(
            err.contains("mesa-vulkan-drivers"),
            "the error suggests a driver: {err}"
        );
        eprintln!("SKIPPED: no graphics adapter");
        return;
    }
    assert!(run.status.success(), "{err}");
    let image = image::open(&out).unwrap();
    assert_eq!((image.width(), image.height()), (320, 180));
    std::fs::remove_file(&out).ok();
    let bad = Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(["snapshot", "--size", "wide"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&bad.stderr).contains("is not WIDTHxHEIGHT"));
}
