//! Writing the per-step messages' JSON fast, beside `json_read.rs` which reads it back: keys
//! copied as constants and numbers formatted in place (shortest round-trip floats, so equal
//! bytes mean equal bits).

/// Copies a number's text (at most 24 bytes) in 8-byte words: a `copy_from_slice` of a length
/// unknown at compile time calls `memmove`, and those calls were a tenth of a recording's time.
#[inline(always)]
fn copy_short(out: &mut [u8], text: &[u8]) {
    let mut words = text.chunks_exact(8);
    let mut at = 0;
    for word in &mut words {
        out[at..at + 8].copy_from_slice(word);
        at += 8;
    }
    for &byte in words.remainder() {
        out[at] = byte;
        at += 1;
    }
}

/// One state message's JSON, written into a slice: its keys are copied as constants and its
/// numbers formatted in place, with no capacity checks and no `memmove` calls per piece.
pub(crate) struct JsonLine<'a> {
    buf: &'a mut [u8],
    len: usize,
    floats: zmij::Buffer,
    ints: itoa::Buffer,
}

impl<'a> JsonLine<'a> {
    pub(crate) const ROOM: usize = 1024;

    /// Writes a message in place into `ROOM` bytes at the end of `out` (which hold the
    /// longest message, about 650 bytes, with room to spare), then cuts `out` to length.
    pub(crate) fn append(out: &mut Vec<u8>, write: impl FnOnce(&mut JsonLine<'_>)) {
        let start = out.len();
        out.resize(start + JsonLine::ROOM, 0);
        let mut json = JsonLine::new(&mut out[start..]);
        write(&mut json);
        let len = json.len;
        out.truncate(start + len);
    }

    pub(crate) fn new(buf: &'a mut [u8]) -> Self {
        JsonLine {
            buf,
            len: 0,
            floats: zmij::Buffer::new(),
            ints: itoa::Buffer::new(),
        }
    }

    #[inline(always)]
    pub(crate) fn put(&mut self, bytes: &[u8]) {
        self.buf[self.len..self.len + bytes.len()].copy_from_slice(bytes);
        self.len += bytes.len();
    }

    #[inline(always)]
    pub(crate) fn float(&mut self, key: &[u8], v: f64) {
        self.put(key);
        if v.is_finite() {
            let text = self.floats.format_finite(v).as_bytes();
            copy_short(&mut self.buf[self.len..], text);
            self.len += text.len();
        } else {
            self.put(b"null");
        }
    }

    #[inline(always)]
    pub(crate) fn int(&mut self, v: u64) {
        let text = self.ints.format(v).as_bytes();
        copy_short(&mut self.buf[self.len..], text);
        self.len += text.len();
    }

    /// An object whose `write` puts each member with a leading comma: the first comma becomes
    /// the opening brace, so that a message's fields can all be written the same way.
    #[inline(always)]
    pub(crate) fn object(&mut self, write: impl FnOnce(&mut JsonLine<'_>)) {
        let start = self.len;
        write(self);
        if self.len > start {
            self.buf[start] = b'{';
        } else {
            self.put(b"{");
        }
        self.put(b"}");
    }

    /// A short text as a JSON string. Recorded texts are gear labels (R, N or digits);
    /// anything else is escaped, and cut to [`JsonLine::MAX_TEXT`] bytes so that a message
    /// always fits its room.
    pub(crate) fn string(&mut self, text: &str) {
        self.put(b"\"");
        if text.len() <= Self::MAX_TEXT && text.bytes().all(|b| b.is_ascii_alphanumeric()) {
            self.put(text.as_bytes());
        } else {
            let mut end = text.len().min(Self::MAX_TEXT / 6);
            while !text.is_char_boundary(end) {
                end -= 1;
            }
            // serde's escaping, without the quotes it puts around the text.
            let escaped = serde_json::to_string(&text[..end]).unwrap_or_default();
            self.put(
                escaped
                    .as_bytes()
                    .get(1..escaped.len().saturating_sub(1))
                    .unwrap_or(b""),
            );
        }
        self.put(b"\"");
    }

    /// The longest text [`JsonLine::string`] writes, in bytes once escaped.
    pub(crate) const MAX_TEXT: usize = 96;
}
