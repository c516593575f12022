//! A real window under Xvfb for the window tests: the virtual X server, real key events
//! (xdotool), screenshots (ImageMagick's `import`) and what to look for in them.
//!
//! `.ci/run` installs the tools and sets `CARSIM_REQUIRE_WINDOW=1`, which turns their absence
//! into a failure instead of a skip.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Whether a missing tool fails the test (CI) instead of skipping it.
pub fn required() -> bool {
    std::env::var("CARSIM_REQUIRE_WINDOW").as_deref() == Ok("1")
}

/// Waits for the game to end with status 0, then reads its `--report` JSON.
pub fn report_of(
    game: &mut std::process::Child,
    report: &Path,
    log: &dyn Fn() -> String,
) -> serde_json::Value {
    let start = Instant::now();
    let status = loop {
        if let Some(s) = game.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the game did not quit: {}",
            log()
        );
        std::thread::sleep(Duration::from_millis(200));
    };
    assert!(status.success(), "exit {status}: {}", log());
    serde_json::from_str(&std::fs::read_to_string(report).unwrap()).unwrap()
}

/// Whether the window tools are missing, said as a skip (`test` names the test); with
/// `CARSIM_REQUIRE_WINDOW=1`, their absence fails instead.
pub fn skipped_without_tools(test: &str) -> bool {
    let missing: Vec<&str> = ["Xvfb", "xdotool", "import"]
        .into_iter()
        .filter(|t| !have(t))
        .collect();
    if missing.is_empty() {
        return false;
    }
    assert!(
        !required(),
        "CARSIM_REQUIRE_WINDOW=1 but {missing:?} missing (apt-get install xvfb xdotool imagemagick)"
    );
    eprintln!("SKIPPED: {test} needs {missing:?}");
    true
}

/// Whether `tool` is on the PATH.
pub fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// A virtual X server, stopped when dropped.
pub struct Xvfb {
    child: Child,
    /// The display's name, `:N`.
    pub display: String,
}

impl Xvfb {
    /// Starts one on a free display, 1280×720, and waits until a client can connect.
    pub fn start() -> Xvfb {
        // -displayfd: Xvfb picks a free display and writes its number once it is ready.
        let mut child = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1280x720x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb starts");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .expect("Xvfb says its display");
        let display = format!(":{}", line.trim());
        assert!(line.trim().parse::<u32>().is_ok(), "Xvfb said {line:?}");
        let x = Xvfb { child, display };
        // Xvfb names its display when it is ready, but once in CI the game still found no X
        // server there: wait until a client has connected.
        let ready = Instant::now();
        while !x.run("xdotool", &["getdisplaygeometry"]).status.success() {
            assert!(
                ready.elapsed() < Duration::from_secs(10),
                "no X client could connect to Xvfb on {}",
                x.display
            );
            std::thread::sleep(Duration::from_millis(100));
        }
        x
    }

    /// Runs `program` on this display.
    pub fn run(&self, program: &str, args: &[&str]) -> std::process::Output {
        Command::new(program)
            .args(args)
            .env("DISPLAY", &self.display)
            .output()
            .unwrap_or_else(|e| panic!("{program}: {e}"))
    }

    /// Real key events (XTEST) to the focused window.
    pub fn keys(&self, action: &str, keys: &[&str]) {
        for k in keys {
            let out = self.run("xdotool", &[action, k]);
            assert!(out.status.success(), "xdotool {action} {k}: {out:?}");
            std::thread::sleep(Duration::from_millis(250));
        }
    }

    /// The whole screen, saved to `path`.
    pub fn screenshot(&self, path: &Path) -> image::RgbImage {
        let out = self.run("import", &["-window", "root", path.to_str().unwrap()]);
        assert!(out.status.success(), "import: {out:?}");
        image::open(path).unwrap().to_rgb8()
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The share of pixels in a rectangle that pass `test`.
pub fn share(
    img: &image::RgbImage,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    test: impl Fn([u8; 3]) -> bool,
) -> f64 {
    let mut n = 0;
    let mut hit = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            n += 1;
            if test(img.get_pixel(x, y).0) {
                hit += 1;
            }
        }
    }
    f64::from(hit) / f64::from(n)
}

/// A pixel's (x, y).
pub type Pixel = (u32, u32);

/// Share of the pixel pairs across a translucent dark plate's top and left edges (`inside`,
/// `outside`) whose inside pixel is clearly darker than its outside neighbour: the plate
/// darkens whatever lies behind it, and the two pixels of a pair have the same background.
pub fn darkened_edge(img: &image::RgbImage, pairs: &[(Pixel, Pixel)]) -> f64 {
    let brightness = |(x, y): Pixel| {
        img.get_pixel(x, y)
            .0
            .iter()
            .map(|&c| f64::from(c))
            .sum::<f64>()
            / 3.0
    };
    let darker = pairs
        .iter()
        .filter(|&&(inside, outside)| brightness(inside) < 0.75 * brightness(outside))
        .count();
    darker as f64 / pairs.len() as f64
}

/// The menu's highlight colour (the selected item's frame and text).
pub fn accent([r, g, b]: [u8; 3]) -> bool {
    r > 230 && (170..220).contains(&g) && b < 80
}

/// Waits until `done`, failing after `limit`.
pub fn wait_for(what: &str, limit: Duration, mut done: impl FnMut() -> bool) {
    let start = Instant::now();
    while !done() {
        assert!(start.elapsed() < limit, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(300));
    }
}

/// `carsim` started with `args` in the window server `x`, in a home of its own under `dir`
/// (its data folder `dir/data`, a private runtime folder), its standard error going to
/// `dir/stderr.txt` (read it with [`log_of`]).
pub fn play(x: &Xvfb, dir: &Path, args: &[&std::ffi::OsStr]) -> Child {
    let runtime = dir.join("run");
    std::fs::create_dir_all(&runtime).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&runtime, std::fs::Permissions::from_mode(0o700)).unwrap();
    }
    let stderr = std::fs::File::create(dir.join("stderr.txt")).unwrap();
    Command::new(env!("CARGO_BIN_EXE_carsim"))
        .args(args)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .env("HOME", dir.as_os_str())
        .env("XDG_DATA_HOME", dir.join("data"))
        .env("XDG_RUNTIME_DIR", &runtime)
        .stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .unwrap()
}

/// What a game started by [`play`] in `dir` has written to its standard error so far.
pub fn log_of(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("stderr.txt")).unwrap_or_default()
}

/// Waits for the game's window to appear (failing if the game exits first, with its log);
/// the window's id.
pub fn window_of(x: &Xvfb, game: &mut Child, dir: &Path) -> String {
    let mut id = String::new();
    wait_for("the window", Duration::from_secs(120), || {
        assert!(
            game.try_wait().unwrap().is_none(),
            "carsim play exited: {}",
            log_of(dir)
        );
        let out = x.run("xdotool", &["search", "--name", "^carsim$"]);
        id = String::from_utf8_lossy(&out.stdout)
            .lines()
            .next()
            .unwrap_or("")
            .to_owned();
        out.status.success() && !id.is_empty()
    });
    id
}
