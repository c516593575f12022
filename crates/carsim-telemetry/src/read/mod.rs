//! Reading recordings: the streaming MCAP reader (`reader`), the fast JSON reader of the
//! per-step messages (`json_read`), a recording read into memory (`replay`), and ghosts
//! (`ghost`).

pub(crate) mod ghost;
pub(crate) mod json_read;
pub(crate) mod reader;
pub(crate) mod replay;
