//! Reading a user's file whole, with a bound: a device, a FIFO or a folder is refused without
//! being opened (opening a FIFO would wait for a writer), and nothing past the bound is read.

use std::path::Path;

/// Reads a whole regular file of at most `max` bytes, reading no more than that: a device
/// (`/dev/zero`), a FIFO or a folder is refused at once, and a file that grows past `max`
/// while being read is refused without being read whole.
///
/// # Errors
/// The system's error, or `InvalidInput` ("not a regular file", "larger than N bytes").
pub fn read_bounded(path: &Path, max: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    // Opening a FIFO for reading would block until a writer comes: look first.
    let meta = std::fs::metadata(path)?;
    if let Some(what) = crate::guard::non_regular(&meta) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{what}, not a regular file"),
        ));
    }
    if meta.len() > max {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("the file is {} bytes; at most {max} are read", meta.len()),
        ));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::fs::File::open(path)?
        .take(max + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("the file is larger than {max} bytes"),
        ));
    }
    Ok(bytes)
}
