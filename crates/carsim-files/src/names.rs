//! Names for files carsim makes.

/// A name as a file-name part: ASCII letters and digits kept (lower-cased), anything else a
/// hyphen ("Hill Circuit" → "hill-circuit").
pub fn slug(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '-'
            }
        })
        .collect()
}
