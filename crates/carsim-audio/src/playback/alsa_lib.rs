//! ALSA's `libasound.so.2`, opened when the program runs rather than linked when it builds.
//!
//! Linking ALSA would need its development headers on every machine that builds carsim; opening
//! the library at run time (as SDL and Firefox do) needs only the library itself, which every
//! Linux desktop has, PipeWire's and PulseAudio's ALSA plugins included. Where it is missing the
//! game says "no sound device" once and plays silently.
//!
//! This is the only place in carsim-audio that calls C: each call below is a plain function of
//! alsa-lib's documented API, made on a handle this module owns.
#![allow(unsafe_code)]

use std::ffi::{CStr, CString, c_char, c_int, c_long, c_uint, c_ulong, c_void};

use libloading::Library;

use super::pump::{Pcm, WriteError};

/// The library's file name (its stable ABI, the same since alsa-lib 1.0).
const LIBRARY: &str = "libasound.so.2";
/// `SND_PCM_STREAM_PLAYBACK`.
const STREAM_PLAYBACK: c_int = 0;
/// `SND_PCM_FORMAT_S16_LE`: 16-bit samples, which every device and plugin accepts.
const FORMAT_S16_LE: c_int = 2;
/// `SND_PCM_ACCESS_RW_INTERLEAVED`.
const ACCESS_RW_INTERLEAVED: c_int = 3;
/// `EPIPE`: the device ran dry (an under-run).
const EPIPE: c_int = 32;

type OpenFn = unsafe extern "C" fn(*mut *mut c_void, *const c_char, c_int, c_int) -> c_int;
type SetParamsFn =
    unsafe extern "C" fn(*mut c_void, c_int, c_int, c_uint, c_uint, c_int, c_uint) -> c_int;
type WriteiFn = unsafe extern "C" fn(*mut c_void, *const c_void, c_ulong) -> c_long;
type RecoverFn = unsafe extern "C" fn(*mut c_void, c_int, c_int) -> c_int;
type HandleFn = unsafe extern "C" fn(*mut c_void) -> c_int;
type StrerrorFn = unsafe extern "C" fn(c_int) -> *const c_char;

/// The functions carsim uses, looked up once.
struct Functions {
    open: OpenFn,
    set_params: SetParamsFn,
    writei: WriteiFn,
    recover: RecoverFn,
    drop: HandleFn,
    close: HandleFn,
    strerror: StrerrorFn,
    /// Keeps the functions above loaded; declared last so it is dropped last.
    _library: Library,
}

impl Functions {
    fn load() -> Result<Functions, String> {
        // SAFETY: loading alsa-lib runs only its ELF constructors, which have no preconditions.
        let library = unsafe { Library::new(LIBRARY) }
            .map_err(|e| format!("{LIBRARY} could not be loaded ({e}); is ALSA installed?"))?;
        // SAFETY: each symbol is looked up with the C signature alsa-lib documents for it
        // (alsa/pcm.h, alsa/error.h); the copies stay valid while `_library` lives.
        unsafe {
            let get = |name: &str| format!("{LIBRARY} lacks {name}");
            Ok(Functions {
                open: *library
                    .get::<OpenFn>(b"snd_pcm_open\0")
                    .map_err(|_| get("snd_pcm_open"))?,
                set_params: *library
                    .get::<SetParamsFn>(b"snd_pcm_set_params\0")
                    .map_err(|_| get("snd_pcm_set_params"))?,
                writei: *library
                    .get::<WriteiFn>(b"snd_pcm_writei\0")
                    .map_err(|_| get("snd_pcm_writei"))?,
                recover: *library
                    .get::<RecoverFn>(b"snd_pcm_recover\0")
                    .map_err(|_| get("snd_pcm_recover"))?,
                drop: *library
                    .get::<HandleFn>(b"snd_pcm_drop\0")
                    .map_err(|_| get("snd_pcm_drop"))?,
                close: *library
                    .get::<HandleFn>(b"snd_pcm_close\0")
                    .map_err(|_| get("snd_pcm_close"))?,
                strerror: *library
                    .get::<StrerrorFn>(b"snd_strerror\0")
                    .map_err(|_| get("snd_strerror"))?,
                _library: library,
            })
        }
    }

    fn describe(&self, code: c_int) -> String {
        // SAFETY: snd_strerror takes any code and returns a static NUL-terminated string (or
        // null, checked).
        let text = unsafe { (self.strerror)(code) };
        if text.is_null() {
            return format!("ALSA error {code}");
        }
        // SAFETY: non-null, NUL-terminated and static, as above.
        unsafe { CStr::from_ptr(text) }
            .to_string_lossy()
            .into_owned()
    }
}

/// An open ALSA playback device taking interleaved 16-bit stereo.
pub(super) struct AlsaPcm {
    functions: Functions,
    handle: *mut c_void,
}

// SAFETY: an ALSA PCM handle may be used from any one thread at a time; `AlsaPcm` is moved to
// the playback thread and used only there.
unsafe impl Send for AlsaPcm {}

impl AlsaPcm {
    /// Opens `device` ("default", "null", "hw:0"…) for `channels`-channel playback at `rate` Hz
    /// with about `latency_us` of buffering.
    pub(super) fn open(
        device: &str,
        channels: u32,
        rate: u32,
        latency_us: u32,
    ) -> Result<AlsaPcm, String> {
        let functions = Functions::load()?;
        let name = CString::new(device).map_err(|_| format!("{device:?}: not a device name"))?;
        let mut handle: *mut c_void = std::ptr::null_mut();
        // SAFETY: `handle` is a valid out-pointer and `name` a NUL-terminated string; mode 0
        // is blocking.
        let code = unsafe { (functions.open)(&mut handle, name.as_ptr(), STREAM_PLAYBACK, 0) };
        if code < 0 || handle.is_null() {
            return Err(format!("{device}: {}", functions.describe(code)));
        }
        let pcm = AlsaPcm { functions, handle };
        // SAFETY: the handle is open; soft_resample 1 lets ALSA convert where the device's
        // own rate differs.
        let code = unsafe {
            (pcm.functions.set_params)(
                pcm.handle,
                FORMAT_S16_LE,
                ACCESS_RW_INTERLEAVED,
                channels,
                rate,
                1,
                latency_us,
            )
        };
        if code < 0 {
            return Err(format!(
                "{device}: cannot play {channels} channels at {rate} Hz: {}",
                pcm.functions.describe(code)
            ));
        }
        Ok(pcm)
    }
}

impl Pcm for AlsaPcm {
    fn write(&mut self, interleaved: &[i16], channels: usize) -> Result<usize, WriteError> {
        let frames = (interleaved.len() / channels) as c_ulong;
        // SAFETY: the handle is open and `interleaved` holds `frames` whole frames.
        let written =
            unsafe { (self.functions.writei)(self.handle, interleaved.as_ptr().cast(), frames) };
        if written >= 0 {
            return Ok(written as usize);
        }
        let code = written as c_int;
        if code == -EPIPE {
            Err(WriteError::Underrun(code))
        } else {
            Err(WriteError::Device(code, self.functions.describe(code)))
        }
    }

    fn recover(&mut self, code: i32) -> Result<(), String> {
        // SAFETY: the handle is open; silent 1 keeps alsa-lib from printing the under-run.
        let result = unsafe { (self.functions.recover)(self.handle, code, 1) };
        if result < 0 {
            Err(self.functions.describe(result))
        } else {
            Ok(())
        }
    }
}

impl Drop for AlsaPcm {
    fn drop(&mut self) {
        // SAFETY: the handle is open and closed exactly once, here; what is still queued is
        // dropped rather than drained so that quitting is immediate.
        unsafe {
            (self.functions.drop)(self.handle);
            (self.functions.close)(self.handle);
        }
    }
}
