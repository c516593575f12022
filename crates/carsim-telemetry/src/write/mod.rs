//! Writing recordings: the recorder (`recorder`), its chunked MCAP writer (`mcap_out`), the
//! fast JSON of the per-step messages (`json_write`), Foxglove's scene, transforms and log
//! (`foxglove_out`), and a time trial's best lap kept with its ghost (`trial_record`).

pub(crate) mod foxglove_out;
pub(crate) mod json_write;
pub(crate) mod mcap_out;
pub(crate) mod recorder;
pub(crate) mod trial_record;
