//! The records file: atomic saves that survive a crash, and corrupt files kept aside.

use carsim_race::records::Records;

/// A temporary folder, removed when dropped (also when a test fails).
fn dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix(&format!("carsim-records-{name}-"))
        .tempdir()
        .unwrap()
}

#[test]
fn records_survive_a_crash_during_save() {
    let folder = dir("crash");
    let d = folder.path();
    let path = d.join("records.json");
    let mut records = Records::default();
    assert!(records.submit("Hill Circuit", "Boxster", "k", 70.0, &[7.0; 10]));
    records.save(&path).unwrap();
    // A faster lap, and the process dies half-way through writing it.
    assert!(records.submit("Hill Circuit", "Boxster", "k", 65.0, &[6.5; 10]));
    let full = serde_json::to_vec_pretty(&records).unwrap().len();
    records.save_interrupted(&path, full / 2).unwrap();
    let loaded = Records::load(&path).unwrap();
    assert!(loaded.warning.is_none());
    assert_eq!(
        loaded
            .records
            .best("Hill Circuit", "Boxster", "k")
            .unwrap()
            .best_lap,
        70.0,
        "the old record is intact"
    );
    // The next save goes through and replaces the leftover.
    records.save(&path).unwrap();
    assert_eq!(
        Records::load(&path)
            .unwrap()
            .records
            .best("Hill Circuit", "Boxster", "k")
            .unwrap()
            .best_lap,
        65.0
    );
}

#[test]
fn a_corrupt_records_file_is_backed_up_and_reported() {
    let folder = dir("corrupt");
    let d = folder.path();
    let path = d.join("records.json");
    std::fs::write(&path, b"{ this is not json").unwrap();
    let loaded = Records::load(&path).unwrap();
    let warning = loaded.warning.expect("reported");
    assert!(
        warning.contains("records.json") && warning.contains("corrupt-1"),
        "{warning}"
    );
    assert!(loaded.records.best("x", "y", "k").is_none());
    assert_eq!(
        std::fs::read(d.join("records.json.corrupt-1")).unwrap(),
        b"{ this is not json",
        "kept byte for byte"
    );
    // A second corrupt file gets its own backup, the first is not overwritten.
    std::fs::write(&path, b"[]").unwrap();
    Records::load(&path).unwrap();
    assert!(d.join("records.json.corrupt-2").exists());
}

#[test]
fn only_a_faster_lap_replaces_a_record() {
    let mut records = Records::default();
    assert!(records.submit("T", "C", "k", 60.0, &[]));
    assert!(!records.submit("T", "C", "k", 61.0, &[]));
    assert!(!records.submit("T", "C", "k", f64::NAN, &[]));
    assert!(records.submit("T", "C", "k", 59.5, &[]));
    assert!(records.submit("T", "Other car", "k", 80.0, &[]));
    assert_eq!(records.best("T", "C", "k").unwrap().best_lap, 59.5);
}

#[test]
fn records_are_kept_per_content_not_per_name() {
    let mut records = Records::default();
    assert!(records.submit("T", "C", "old", 60.0, &[]));
    // The same names with other files: a record of its own, even if slower.
    assert!(records.submit("T", "C", "new", 70.0, &[]));
    assert_eq!(records.best("T", "C", "old").unwrap().best_lap, 60.0);
    assert_eq!(records.best("T", "C", "new").unwrap().best_lap, 70.0);
    assert_eq!(records.other_version("T", "C", "new").unwrap().key, "old");
    // Records saved before keys were kept read back with an empty key.
    let old_file: Records = serde_json::from_str(
        r#"{"format":"carsim-records","version":1,"records":[{"track":"T","car":"C","best_lap":60.0,"splits":[]}]}"#,
    )
    .unwrap();
    assert_eq!(old_file.best("T", "C", "").unwrap().best_lap, 60.0);
    assert!(old_file.other_version("T", "C", "k").is_some());
}

#[test]
fn a_records_file_with_an_impossible_lap_time_is_kept_aside() {
    let folder = dir("impossible-lap");
    let d = folder.path();
    let path = d.join("records.json");
    let text = r#"{"format": "carsim-records", "version": 1, "records": [{"track": "Oval", "car": "C", "key": "k", "best_lap": 1e308, "splits": []}]}"#;
    std::fs::write(&path, text).unwrap();
    let loaded = Records::load(&path).unwrap();
    let warning = loaded.warning.expect("reported");
    assert!(warning.contains("impossible lap time"), "{warning}");
    assert!(loaded.records.records().is_empty());
    assert_eq!(
        std::fs::read_to_string(d.join("records.json.corrupt-1")).unwrap(),
        text
    );
}

#[test]
fn a_device_or_a_folder_is_refused_as_a_records_file_and_left_alone() {
    let folder = dir("not-regular");
    let d = folder.path();
    let folder = d.join("records.json");
    std::fs::create_dir_all(&folder).unwrap();
    for result in [
        Records::load(&folder).map(|_| ()),
        Records::lock(&folder, std::time::Duration::from_millis(10)).map(|_| ()),
    ] {
        let error = result.expect_err("a folder is no records file");
        assert!(error.to_string().contains("a folder"), "{error}");
    }
    assert!(folder.is_dir());
    assert!(!d.join("records.json.lock").exists());
    assert!(!d.join("records.json.corrupt-1").exists());
}

#[test]
fn the_lock_file_goes_when_the_lock_is_released_and_a_waiter_still_waits() {
    let folder = dir("lock-file");
    let d = folder.path();
    let path = d.join("records.json");
    let lock = d.join("records.json.lock");
    let held = Records::lock(&path, std::time::Duration::from_secs(1)).unwrap();
    assert!(lock.exists());
    // A second session waits while the first holds it.
    let busy = Records::lock(&path, std::time::Duration::from_millis(50));
    assert!(matches!(
        busy,
        Err(carsim_race::records::RecordsError::Busy { .. })
    ));
    drop(held);
    assert!(!lock.exists(), "removed on release");
    let again = Records::lock(&path, std::time::Duration::from_secs(1)).unwrap();
    assert!(lock.exists());
    drop(again);
    assert!(!lock.exists());
}
