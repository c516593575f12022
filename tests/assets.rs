//! The bundled data files agree with the code's built-in values.

use carsim::core::CarParams;

fn asset(path: &str) -> String {
    let full = format!("{}/assets/{path}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("cannot read {full}: {e}"))
}

#[test]
fn the_bundled_boxster_file_equals_the_built_in_parameters() {
    let text = asset("cars/boxster-s.toml");
    let from_file = CarParams::from_toml_str(&text, "assets/cars/boxster-s.toml").unwrap();
    assert_eq!(from_file, CarParams::boxster_s());
}
