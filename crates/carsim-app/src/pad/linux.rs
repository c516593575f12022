//! The gamepads of Linux: the evdev nodes in `/dev/input`, opened non-blocking with the `evdev`
//! crate (capabilities, ranges, force feedback), read as raw `struct input_event` records and
//! decoded by [`super::decode`].
//!
//! `/dev/input` is scanned at open and about once a second after (hot-plug); a node that is not
//! a gamepad, or was refused, is not opened again until it changes (a new device on the node,
//! or new permissions: its inode or ctime). A node that cannot be read for its permissions is skipped; if no pad is open
//! and one of those is a gamepad (sysfs, readable by anyone, says so), it is said once.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read};
use std::os::fd::OwnedFd;
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use evdev::raw_stream::RawDevice;
use evdev::{FFEffect, FFEffectCode, FFEffectData, FFEffectKind, FFReplay, FFTrigger};

use super::decode::{self, AbsInfo, Capabilities, PadDecoder, PadEvent, RecordFormat, Truncated};
use crate::input::{Command, Pad};

/// Where the kernel's input nodes are.
const DIR: &str = "/dev/input";
/// How often `/dev/input` is looked at again.
const RESCAN: Duration = Duration::from_secs(1);
/// How long a hot-plugged node may stay unreadable before it is said (udev gives the seat's
/// user access a moment after the node appears).
const DENIED_GRACE: Duration = Duration::from_secs(3);
/// Records per read.
const READ_RECORDS: usize = 64;
/// Reads per pad per frame at most, so that a pad flooding events cannot stall a frame.
const MAX_READS: usize = 64;

/// Which file a node is: another device on the same node, or new permissions, is another stamp.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Stamp {
    ino: u64,
    ctime: i64,
    ctime_nsec: i64,
}

fn stamp(path: &Path) -> Option<Stamp> {
    let m = fs::metadata(path).ok()?;
    Some(Stamp {
        ino: m.ino(),
        ctime: m.ctime(),
        ctime_nsec: m.ctime_nsec(),
    })
}

/// A node that could not be opened for its permissions.
struct Denied {
    since: Instant,
    /// What sysfs says it is: `Some(Some(name))` a gamepad, `Some(None)` not, `None` unknown.
    pad: Option<Option<String>>,
    /// The node when it was refused: tried again when its permissions (or device) change.
    stamp: Option<Stamp>,
}

/// Force feedback on one pad.
enum Rumble {
    /// No FF_RUMBLE, or the node is read-only, or an upload failed.
    Unable,
    /// The effect, once uploaded (it is removed from the device when dropped).
    Able(Option<FFEffect>),
}

struct OpenPad {
    path: PathBuf,
    name: String,
    /// The node, non-blocking, for reading records.
    file: File,
    /// The same open file, for the ioctls (state, force feedback).
    device: RawDevice,
    decoder: PadDecoder,
    rumble: Rumble,
    told_truncated: bool,
}

impl OpenPad {
    /// Opens `path`: `Ok(None)` if it is not a gamepad.
    fn open(path: &Path) -> io::Result<Option<OpenPad>> {
        let node = |write| {
            OpenOptions::new()
                .read(true)
                .write(write)
                .custom_flags(libc::O_NONBLOCK)
                .open(path)
        };
        // Writing is for force feedback; a pad that can only be read still drives.
        let (file, writable) = match node(true) {
            Ok(f) => (f, true),
            Err(_) => (node(false)?, false),
        };
        let device = RawDevice::from_fd(OwnedFd::from(file.try_clone()?))?;
        let Ok(layout) = decode::classify(&capabilities(&device, path)) else {
            return Ok(None);
        };
        let can_rumble = writable
            && device
                .supported_ff()
                .is_some_and(|ff| ff.contains(FFEffectCode::FF_RUMBLE));
        let name = device
            .name()
            .map(str::trim)
            .filter(|n| !n.is_empty())
            .unwrap_or("a gamepad")
            .to_owned();
        Ok(Some(OpenPad {
            path: path.to_owned(),
            name,
            file,
            device,
            decoder: PadDecoder::new(layout),
            rumble: if can_rumble {
                Rumble::Able(None)
            } else {
                Rumble::Unable
            },
            told_truncated: false,
        }))
    }

    /// The pad's state read afresh (at open, after a drop).
    fn sync(&mut self, out: &mut Vec<PadEvent>) {
        let abs: Vec<(u16, i32)> = match self.device.get_absinfo() {
            Ok(axes) => axes.map(|(code, info)| (code.0, info.value())).collect(),
            Err(_) => Vec::new(),
        };
        let keys: BTreeSet<u16> = match self.device.get_key_state() {
            Ok(keys) => keys.iter().map(|k| k.code()).collect(),
            Err(_) => BTreeSet::new(),
        };
        self.decoder.resync(&abs, &keys, out);
    }

    /// Reads what the node has, decoded into `out`. An error is the pad gone (or broken).
    fn read(&mut self, buf: &mut [u8], out: &mut Vec<PadEvent>) -> io::Result<Option<Truncated>> {
        let mut truncated = None;
        for _ in 0..MAX_READS {
            match self.file.read(buf) {
                Ok(0) => break,
                Ok(n) => {
                    let bytes = buf.get(..n).unwrap_or(buf);
                    if let Err(t) = self.decoder.feed_bytes(bytes, RecordFormat::NATIVE, out) {
                        truncated = Some(t);
                    }
                    if n < buf.len() {
                        break;
                    }
                }
                Err(e) if e.kind() == io::ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
        if self.decoder.take_resync() {
            self.sync(out);
        }
        Ok(truncated)
    }

    /// Plays a rumble of the strong motor at `magnitude` for `ms`; a pad that cannot, doesn't.
    fn rumble(&mut self, magnitude: u16, ms: u16) {
        let Rumble::Able(effect) = &mut self.rumble else {
            return;
        };
        let data = FFEffectData {
            direction: 0,
            trigger: FFTrigger::default(),
            replay: FFReplay {
                length: ms,
                delay: 0,
            },
            kind: FFEffectKind::Rumble {
                strong_magnitude: magnitude,
                weak_magnitude: 0,
            },
        };
        if let Some(e) = effect {
            if e.update(data).is_ok() {
                let _ = e.play(1);
                return;
            }
            // Uploaded again below.
            *effect = None;
        }
        match self.device.upload_ff_effect(data) {
            Ok(mut e) => {
                let _ = e.play(1);
                *effect = Some(e);
            }
            Err(_) => self.rumble = Rumble::Unable,
        }
    }
}

/// What the device has, for [`decode::classify`].
fn capabilities(device: &RawDevice, path: &Path) -> Capabilities {
    Capabilities {
        keys: device
            .supported_keys()
            .map(|keys| keys.iter().map(|k| k.code()).collect())
            .unwrap_or_default(),
        abs: match device.get_absinfo() {
            Ok(axes) => axes
                .map(|(code, i)| (code.0, AbsInfo::new(i.minimum(), i.maximum(), i.flat())))
                .collect(),
            Err(_) => BTreeMap::new(),
        },
        props: device.properties().iter().map(|p| p.0).collect(),
        vendor: device.input_id().vendor(),
        driver: driver(path),
    }
}

/// The node's name in sysfs (`event7`).
fn node_name(path: &Path) -> Option<&str> {
    path.file_name()?.to_str()
}

/// The driver bound to the device of a node: the input device's parent's (`xpad` for an Xbox
/// pad on USB, `playstation` for a DualShock 4).
fn driver(path: &Path) -> Option<String> {
    let link = fs::read_link(format!(
        "/sys/class/input/{}/device/device/driver",
        node_name(path)?
    ))
    .ok()?;
    Some(link.file_name()?.to_string_lossy().into_owned())
}

/// What sysfs (readable by anyone) says a node is: `Some(name)` if a gamepad, `None` if not;
/// `Err(())` if it cannot tell.
fn sysfs_pad(path: &Path) -> Result<Option<String>, ()> {
    let node = node_name(path).ok_or(())?;
    let dir = format!("/sys/class/input/{node}/device");
    let read = |file: &str| fs::read_to_string(format!("{dir}/{file}")).map_err(|_| ());
    let bits = |file: &str| decode::parse_bitmask(&read(file)?, usize::BITS).ok_or(());
    let caps = Capabilities {
        keys: bits("capabilities/key")?,
        abs: bits("capabilities/abs")?
            .into_iter()
            .map(|code| (code, AbsInfo::default()))
            .collect(),
        props: bits("properties")?,
        ..Capabilities::default()
    };
    Ok(decode::classify(&caps).ok().map(|_| {
        read("name")
            .map(|n| n.trim().to_owned())
            .unwrap_or_else(|()| node.to_owned())
    }))
}

fn is_event_node(path: &Path) -> bool {
    node_name(path).is_some_and(|n| n.starts_with("event"))
}

/// The gamepads of `/dev/input`.
pub(super) struct Backend {
    pads: Vec<OpenPad>,
    /// Nodes that are not gamepads (or would not open), as they were then.
    not_pads: HashMap<PathBuf, Stamp>,
    /// Nodes that could not be opened for their permissions.
    denied: BTreeMap<PathBuf, Denied>,
    told_denied: bool,
    last_scan: Instant,
    buf: Vec<u8>,
    events: Vec<PadEvent>,
}

impl Backend {
    /// Opens the pads there are now.
    pub(super) fn open(notice: &mut impl FnMut(String), state: &mut Pad) -> Backend {
        let mut backend = Backend {
            pads: Vec::new(),
            not_pads: HashMap::new(),
            denied: BTreeMap::new(),
            told_denied: false,
            last_scan: Instant::now(),
            buf: vec![0; READ_RECORDS * RecordFormat::NATIVE.size()],
            events: Vec::new(),
        };
        backend.scan(notice, state, true);
        backend
    }

    /// Reads every pad, and looks at `/dev/input` again when it is time.
    pub(super) fn poll(
        &mut self,
        notice: &mut impl FnMut(String),
        state: &mut Pad,
        commands: &mut Vec<Command>,
    ) {
        let mut gone = Vec::new();
        for (i, pad) in self.pads.iter_mut().enumerate() {
            self.events.clear();
            match pad.read(&mut self.buf, &mut self.events) {
                Ok(Some(t)) if !pad.told_truncated => {
                    pad.told_truncated = true;
                    notice(format!("gamepad {}: {t}", pad.name));
                }
                Ok(_) => {}
                Err(e) => gone.push((i, e)),
            }
            for event in self.events.drain(..) {
                event.apply(state, commands);
            }
        }
        for (i, e) in gone.into_iter().rev() {
            let pad = self.pads.remove(i);
            if e.raw_os_error() == Some(libc::ENODEV) {
                notice(format!("gamepad disconnected: {}", pad.name));
            } else {
                notice(format!("gamepad disconnected: {} ({e})", pad.name));
                // Not opened again until the node changes: a pad failing every read would
                // otherwise come back each second.
                if let Some(s) = stamp(&pad.path) {
                    self.not_pads.insert(pad.path.clone(), s);
                }
            }
            *state = Pad::default();
        }
        if self.last_scan.elapsed() >= RESCAN {
            self.scan(notice, state, false);
        }
    }

    /// A rumble on every pad that can.
    pub(super) fn rumble(&mut self, magnitude: u16, ms: u16) {
        for pad in &mut self.pads {
            pad.rumble(magnitude, ms);
        }
    }

    /// Opens the gamepads plugged in since the last scan, drops those pulled out.
    fn scan(&mut self, notice: &mut impl FnMut(String), state: &mut Pad, at_open: bool) {
        let now = Instant::now();
        self.last_scan = now;
        let mut present: Vec<PathBuf> = match fs::read_dir(DIR) {
            Ok(dir) => dir
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| is_event_node(p))
                .collect(),
            Err(_) => Vec::new(),
        };
        present.sort();
        for path in &present {
            if self.pads.iter().any(|p| &p.path == path) {
                continue;
            }
            let stamp = stamp(path);
            let unchanged = stamp.is_some()
                && (self.not_pads.get(path) == stamp.as_ref()
                    || self.denied.get(path).is_some_and(|d| d.stamp == stamp));
            if unchanged {
                continue;
            }
            match OpenPad::open(path) {
                Ok(Some(mut pad)) => {
                    self.denied.remove(path);
                    self.not_pads.remove(path);
                    notice(if at_open {
                        format!("gamepad: {}", pad.name)
                    } else {
                        format!("gamepad connected: {}", pad.name)
                    });
                    self.events.clear();
                    pad.sync(&mut self.events);
                    let mut none = Vec::new();
                    for event in self.events.drain(..) {
                        event.apply(state, &mut none);
                    }
                    self.pads.push(pad);
                }
                Err(e) if e.kind() == io::ErrorKind::PermissionDenied => {
                    self.denied
                        .entry(path.clone())
                        .or_insert_with(|| Denied {
                            since: now,
                            pad: sysfs_pad(path).ok(),
                            stamp,
                        })
                        .stamp = stamp;
                }
                // Not a gamepad, or not an input device that opens.
                Ok(None) | Err(_) => {
                    self.denied.remove(path);
                    if let Some(s) = stamp {
                        self.not_pads.insert(path.clone(), s);
                    }
                }
            }
        }
        // Pulled out: its node is gone (its reads say so too, where they come first).
        let mut i = 0;
        while i < self.pads.len() {
            if present.binary_search(&self.pads[i].path).is_ok() {
                i += 1;
            } else {
                let pad = self.pads.remove(i);
                notice(format!("gamepad disconnected: {}", pad.name));
                *state = Pad::default();
            }
        }
        self.not_pads
            .retain(|p, _| present.binary_search(p).is_ok());
        self.denied.retain(|p, _| present.binary_search(p).is_ok());
        self.tell_denied(notice, now, at_open);
    }

    /// Says once, when no pad is open, that a gamepad (or a device sysfs cannot tell) could
    /// not be opened for its permissions.
    fn tell_denied(&mut self, notice: &mut impl FnMut(String), now: Instant, at_open: bool) {
        if self.told_denied || !self.pads.is_empty() {
            return;
        }
        let settled: Vec<(&PathBuf, &Denied)> = self
            .denied
            .iter()
            .filter(|(_, d)| at_open || now.duration_since(d.since) >= DENIED_GRACE)
            .collect();
        let pads: Vec<String> = settled
            .iter()
            .filter_map(|(p, d)| match &d.pad {
                Some(Some(name)) => Some(format!("{name} ({})", p.display())),
                _ => None,
            })
            .collect();
        let unknown = settled.iter().filter(|(_, d)| d.pad.is_none()).count();
        let help = "the user needs read and write access to them: the `input` group, or a udev \
                    rule with TAG+=\"uaccess\"";
        if !pads.is_empty() {
            notice(format!(
                "gamepad {} cannot be opened: permission denied in {DIR}; keyboard only ({help})",
                pads.join(", ")
            ));
            self.told_denied = true;
        } else if unknown > 0 {
            notice(format!(
                "no gamepad could be opened: {unknown} input device(s) in {DIR} cannot be read \
                 (permission denied) and a gamepad may be among them; keyboard only ({help})"
            ));
            self.told_denied = true;
        }
    }
}
