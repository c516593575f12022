//! The window: winit's event loop, the wgpu surface drawn by carsim-render, egui over it, the
//! keyboard and gamepads in, the sound out, one frame at a time.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use carsim_audio::music::Theme;
use carsim_render::{CarView, Renderer, View, livery};
use carsim_world::follower::CentrelineFollower;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::keyboard::PhysicalKey;
use winit::window::{Fullscreen, Window, WindowId};

use crate::game::{Game, State};
use crate::input::{self, Command, Keyboard};
use crate::pad::Pads;
use crate::settings::Settings;
use crate::sound::Sound;
use crate::{AppError, PlayOptions};

/// How long a notice stays on screen, s.
const NOTICE_SECONDS: f64 = 8.0;

struct Graphics {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: String,
    /// The renderer of the track last drawn, and the track's name.
    renderer: Option<(String, Renderer)>,
    egui: egui::Context,
    egui_state: egui_winit::State,
    egui_renderer: egui_wgpu::Renderer,
}

/// The application.
pub(crate) struct App {
    options: PlayOptions,
    pub(crate) game: Game,
    keyboard: Keyboard,
    pads: Pads,
    sound: Sound,
    gfx: Option<Graphics>,
    last_frame: Instant,
    pub(crate) error: Option<AppError>,
    notices: Vec<(String, Instant)>,
    orbit: f64,
    shift: (bool, bool),
    reset: bool,
    sessions_seen: usize,
    /// What the last frame showed (a session and which, or the menu; the camera): when it
    /// changes, the motion blur starts afresh instead of smearing the cut.
    last_shot: Option<(usize, bool, carsim_render::CameraKind)>,
    racing_since: Option<Instant>,
    /// Frames drawn while racing, and over how long.
    pub(crate) racing_frames: u64,
    pub(crate) racing_time: Duration,
    pub(crate) racing_frame_times: crate::frame_times::FrameTimes,
    /// Chooses the render scale (and the motion blur) from the racing frames' times.
    pub(crate) quality: crate::quality::QualityController,
    pub(crate) frames: u64,
    fps: f64,
    settings_path: Option<PathBuf>,
    pub(crate) adapter: Option<String>,
    pub(crate) audible: bool,
    pub(crate) printed: Vec<String>,
}

impl App {
    pub(crate) fn new(options: PlayOptions, game: Game, settings_path: Option<PathBuf>) -> App {
        let mut printed = Vec::new();
        let mut note = |m: String| {
            eprintln!("carsim play: {m}");
            printed.push(m);
        };
        let sound = Sound::open(&game.settings, &mut note);
        let pads = Pads::open(&mut note);
        let audible = sound.audible();
        let now = Instant::now();
        let quality = crate::quality::QualityController::new(
            options.quality.unwrap_or(game.settings.quality()),
        );
        App {
            options,
            game,
            keyboard: Keyboard::default(),
            pads,
            notices: printed.iter().map(|m| (m.clone(), now)).collect(),
            sound,
            gfx: None,
            last_frame: now,
            error: None,
            orbit: 0.0,
            shift: (false, false),
            reset: false,
            sessions_seen: 0,
            last_shot: None,
            racing_since: None,
            racing_frames: 0,
            racing_time: Duration::ZERO,
            racing_frame_times: crate::frame_times::FrameTimes::new(),
            quality,
            frames: 0,
            fps: 0.0,
            settings_path,
            adapter: None,
            audible,
            printed,
        }
    }

    fn notice(&mut self, message: String) {
        eprintln!("carsim play: {message}");
        self.printed.push(message.clone());
        self.notices.push((message, Instant::now()));
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, error: AppError) {
        self.error = Some(error);
        self.game.shut_down();
        event_loop.exit();
    }

    fn open(&mut self, event_loop: &ActiveEventLoop) -> Result<Graphics, AppError> {
        let (w, h) = self.options.size;
        let mut attributes = Window::default_attributes()
            .with_title("carsim")
            .with_inner_size(PhysicalSize::new(w, h));
        if self.options.fullscreen {
            attributes = attributes.with_fullscreen(Some(Fullscreen::Borderless(None)));
        }
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| AppError::Window(e.to_string()))?,
        );
        let backends = std::env::var("WGPU_BACKEND")
            .map_or(wgpu::Backends::VULKAN | wgpu::Backends::GL, |names| {
                wgpu::Backends::from_comma_list(&names)
            });
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_with_display_handle(Box::new(
                event_loop.owned_display_handle(),
            ))
        });
        let surface = instance
            .create_surface(Arc::clone(&window))
            .map_err(|e| AppError::Window(format!("cannot draw into the window: {e}")))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            compatible_surface: Some(&surface),
            ..Default::default()
        }))
        .map_err(|e| AppError::Render(carsim_render::RenderError::NoAdapter(e.to_string())))?;
        let info = adapter.get_info();
        let adapter_name = format!("{} ({:?})", info.name, info.backend);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("carsim play"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| AppError::Render(carsim_render::RenderError::Device(e.to_string())))?;
        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(wgpu::TextureFormat::is_srgb)
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| AppError::Window("the window offers no surface format".to_owned()))?;
        // A benchmark measures what the machine can draw; a player gets vsync.
        let present_mode = if self.options.autodrive.is_some() {
            wgpu::PresentMode::AutoNoVsync
        } else {
            wgpu::PresentMode::AutoVsync
        };
        let size = window.inner_size();
        let most = device.limits().max_texture_dimension_2d;
        let config = wgpu::SurfaceConfiguration {
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            format,
            color_space: wgpu::SurfaceColorSpace::Auto,
            width: size.width.clamp(1, most),
            height: size.height.clamp(1, most),
            present_mode,
            desired_maximum_frame_latency: 2,
            alpha_mode: caps
                .alpha_modes
                .first()
                .copied()
                .unwrap_or(wgpu::CompositeAlphaMode::Auto),
            view_formats: vec![],
        };
        surface.configure(&device, &config);
        let egui_ctx = egui::Context::default();
        let egui_state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(device.limits().max_texture_dimension_2d as usize),
        );
        let egui_renderer =
            egui_wgpu::Renderer::new(&device, format, egui_wgpu::RendererOptions::default());
        self.adapter = Some(adapter_name.clone());
        eprintln!("carsim play: drawing on {adapter_name}");
        Ok(Graphics {
            window,
            surface,
            config,
            device,
            queue,
            adapter: adapter_name,
            renderer: None,
            egui: egui_ctx,
            egui_state,
            egui_renderer,
        })
    }

    /// Does a command, and what follows from it (saving settings, the sound).
    fn command(&mut self, command: Command) {
        match command {
            Command::ShiftUp => self.shift.0 = true,
            Command::ShiftDown => self.shift.1 = true,
            Command::Reset => self.reset = true,
            _ => {}
        }
        self.game.command(command);
        self.after_change();
    }

    fn after_change(&mut self) {
        if self.game.take_settings_changed() {
            self.sound.apply(&self.game.settings);
            if let Some(path) = &self.settings_path
                && let Err(e) = self.game.settings.save(path)
            {
                let message = format!("{}: the settings were not saved: {e}", path.display());
                self.notice(message);
            }
        }
        if let Some(message) = self.game.message.take() {
            self.notice(message);
        }
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        let elapsed = now - self.last_frame;
        self.last_frame = now;
        // Gamepads.
        let mut commands = Vec::new();
        let mut found = Vec::new();
        self.pads.poll(|m| found.push(m), &mut commands);
        for m in found {
            self.notice(m);
        }
        for c in commands {
            self.command(c);
        }
        // The player's controls: the autopilot in a benchmark, the keys and pads otherwise.
        let state = self.game.state();
        let mut controls = match (self.options.autodrive, self.game.session()) {
            (Some(_), Some(session)) => {
                let race = session.race();
                let car = &race.world().cars()[race.player().index()];
                CentrelineFollower::default().drive(race.world().track(), car)
            }
            _ => input::combine(&self.keyboard.controls(), &self.pads.state.controls()),
        };
        controls.shift_up = std::mem::take(&mut self.shift.0);
        controls.shift_down = std::mem::take(&mut self.shift.1);
        let reset = std::mem::take(&mut self.reset);
        let sound = &mut self.sound;
        let alpha = self
            .game
            .frame(elapsed, controls, reset, |race| sound.step(race));
        if let Some(session) = self.game.session() {
            let hits: Vec<f64> = session.player_hits().collect();
            for h in hits {
                self.pads.rumble(h);
            }
        }
        if let Some(theatre) = self.game.theatre_mut() {
            theatre.advance(elapsed.as_secs_f64());
            let events = theatre.take_events();
            self.sound.replay(theatre, &events);
        }
        self.music(state);
        // The quality adapts to the frames of a race and of a replay.
        if state == State::Theatre {
            self.quality.frame(elapsed);
        }
        // Frame rate, while racing.
        if state == State::Racing {
            self.racing_frames += 1;
            self.racing_time += elapsed;
            self.racing_frame_times.add(elapsed);
            self.quality.frame(elapsed);
            let since = *self.racing_since.get_or_insert(now);
            if let Some(limit) = self.options.autodrive
                && (now - since).as_secs_f64() >= limit
            {
                self.game.shut_down();
            }
        } else {
            self.racing_since = None;
        }
        // The player chose another quality in the settings (a flag given fixes it).
        let chosen = self.game.settings.quality();
        if self.options.quality.is_none() && chosen != self.quality.quality() {
            self.quality = crate::quality::QualityController::new(chosen);
        }
        self.fps += (1.0 / elapsed.as_secs_f64().max(1e-4) - self.fps) * 0.05;
        self.frames += 1;
        self.orbit += elapsed.as_secs_f64() * 0.05;
        self.draw(elapsed, alpha);
        if self.game.quitting() {
            event_loop.exit();
        }
    }

    /// The music of the screen: the menu's theme in menus, the race's from a session's start.
    fn music(&mut self, state: State) {
        let started = self.game.reports.len() + usize::from(self.game.session().is_some());
        if started != self.sessions_seen && self.game.session().is_some() {
            self.sound.restart(Theme::Race);
        }
        self.sessions_seen = started;
        if let Some(theme) = crate::game::theme_for(state) {
            self.sound.play(Some(theme));
        }
        if matches!(state, State::Menu(_) | State::Paused) {
            self.sound.no_cars();
        }
    }

    fn draw(&mut self, elapsed: Duration, alpha: f64) {
        let Some(gfx) = &mut self.gfx else {
            return;
        };
        let size = (gfx.config.width, gfx.config.height);
        if size.0 < 2 || size.1 < 2 {
            return; // minimised
        }
        let frame = match gfx.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                gfx.surface.configure(&gfx.device, &gfx.config);
                return;
            }
            _ => return,
        };
        let mut target = Target {
            view: frame.texture.create_view(&Default::default()),
            encoder: gfx.device.create_command_encoder(&Default::default()),
            size,
        };
        // The scene: the recording watched, the session's cars, or the chosen track circled
        // behind the menu.
        let track = match (self.game.theatre_track(), self.game.session()) {
            (Some(t), _) => Ok(t.clone()),
            (None, Some(s)) => Ok(s.track().clone()),
            (None, None) => self.game.track_choice(),
        };
        if let Ok(track) = track {
            let level = self.quality.level();
            let blur = self.options.motion_blur && level.motion_blur;
            renderer_for(gfx, &track, blur);
            if let Some((_, renderer)) = &gfx.renderer {
                renderer.set_render_scale(level.render_scale);
                renderer.set_sun_shadows(level.sun_shadows);
                renderer.set_surface_detail(level.ground_texture);
                renderer.set_motion_blur_samples(level.blur_samples);
                renderer.set_draw_distance(level.draw_distance);
                if renderer.motion_blur() != blur {
                    renderer.set_motion_blur(blur);
                }
                let camera = self.game.settings.camera();
                let shot = (
                    self.game.reports.len(),
                    self.game.session().is_some(),
                    camera,
                );
                // A new shot starts without the last one's motion blurred into it.
                if self.last_shot != Some(shot) {
                    renderer.forget_motion();
                }
                self.last_shot = Some(shot);
                if let Some(theatre) = self.game.theatre_mut() {
                    draw_theatre(renderer, theatre, &mut target, elapsed);
                } else if let Some(session) = self.game.session_mut() {
                    draw_session(renderer, session, camera, &mut target, (elapsed, alpha));
                } else {
                    draw_track_behind_menu(renderer, &track, camera, self.orbit, &mut target);
                }
            }
        }
        let now = Instant::now();
        self.notices
            .retain(|(_, at)| (now - *at).as_secs_f64() < NOTICE_SECONDS);
        let notices: Vec<String> = self.notices.iter().map(|(m, _)| m.clone()).collect();
        let (clicked, seek, extra) =
            draw_menus_and_hud(gfx, &self.game, self.fps, &notices, &mut target);
        gfx.queue
            .submit(extra.into_iter().chain([target.encoder.finish()]));
        gfx.queue.present(frame);
        if let Some(share) = seek {
            self.game
                .theatre_command(crate::replay::TheatreCommand::SeekShare(share));
        }
        if let Some((item, click)) = clicked {
            if click {
                self.game.activate(item);
                self.after_change();
            } else {
                self.game.hover(item);
            }
        }
    }
}

/// What a frame is drawn into: the window's texture, the commands recorded for it, its size.
struct Target {
    view: wgpu::TextureView,
    encoder: wgpu::CommandEncoder,
    size: (u32, u32),
}

/// Makes the renderer of `track` when the one kept is of another track (or none).
fn renderer_for(gfx: &mut Graphics, track: &crate::session::TrackChoice, motion_blur: bool) {
    if gfx
        .renderer
        .as_ref()
        .is_none_or(|(name, _)| *name != track.name)
    {
        let renderer = Renderer::on_device(
            gfx.device.clone(),
            gfx.queue.clone(),
            gfx.config.format,
            gfx.adapter.clone(),
            &track.statics,
        );
        renderer.set_motion_blur(motion_blur);
        gfx.renderer = Some((track.name.clone(), renderer));
    }
}

/// The session's cars, where they are between the last two physics steps (`alpha`), seen by
/// `camera`.
fn draw_session(
    renderer: &Renderer,
    session: &mut crate::session::Session,
    camera: carsim_render::CameraKind,
    target: &mut Target,
    (elapsed, alpha): (Duration, f64),
) {
    let (poses, heading) = session.drawn_poses(alpha, elapsed);
    let race = session.race();
    let views: Vec<CarView> = race
        .world()
        .cars()
        .iter()
        .zip(&poses)
        .zip(race.entrants())
        .map(|((car, pose), entrant)| {
            let s = car.state();
            let ghost = entrant.role == carsim_race::Role::Ghost;
            let colour = if ghost {
                livery(7)
            } else {
                livery(entrant.livery)
            };
            // A ghost is a lap driven before: it leaves no marks and no smoke.
            let marks = if ghost {
                [0.0; 2]
            } else {
                carsim_render::tyre_marks(s.lateral_slip, s.wheelspin, s.grounded)
            };
            CarView::new(car.car().params(), *pose, colour, s.wheel_angle, s.distance)
                .braking(s.brake)
                .marking(marks)
        })
        .collect();
    let view = View {
        cars: &views,
        camera,
        follow: (poses[race.player().index()], heading),
        orbit: None,
        shot: None,
        room_for_hud: true,
    };
    let track = race.world().track();
    renderer.set_time(race.world().time());
    renderer.draw(&mut target.encoder, &target.view, target.size, track, &view);
}

/// The recording watched, at the theatre's playhead, by the theatre's camera.
fn draw_theatre(
    renderer: &Renderer,
    theatre: &mut crate::replay::Theatre,
    target: &mut Target,
    elapsed: Duration,
) {
    let frame = theatre.frame(elapsed.as_secs_f64());
    if frame.jumped {
        renderer.cut_to_another_moment();
    } else if frame.cut {
        renderer.forget_motion();
    }
    let view = View {
        cars: &frame.cars,
        camera: frame.camera,
        follow: frame.follow,
        orbit: None,
        shot: frame.shot,
        room_for_hud: true,
    };
    renderer.set_time(theatre.time());
    let track = theatre.scene().statics().track();
    renderer.draw(&mut target.encoder, &target.view, target.size, track, &view);
}

/// The chosen track with no cars, the camera circling it (`orbit`), behind the menus.
fn draw_track_behind_menu(
    renderer: &Renderer,
    track: &crate::session::TrackChoice,
    camera: carsim_render::CameraKind,
    orbit: f64,
    target: &mut Target,
) {
    let track = track.statics.track();
    let centre = carsim_world::Pose3::from_angles(track.samples()[0].position, 0.0, 0.0, 0.0);
    let view = View {
        cars: &[],
        camera,
        follow: (centre, 0.0),
        orbit: Some(orbit),
        shot: None,
        room_for_hud: false,
    };
    renderer.draw(&mut target.encoder, &target.view, target.size, track, &view);
}

/// The menus, HUD and notices (egui) over the scene. Returns the item clicked or hovered, and
/// egui's own command buffers to submit before the frame's.
fn draw_menus_and_hud(
    gfx: &mut Graphics,
    game: &Game,
    fps: f64,
    notices: &[String],
    target: &mut Target,
) -> (
    Option<(crate::game::Item, bool)>,
    Option<f64>,
    Vec<wgpu::CommandBuffer>,
) {
    let raw = gfx.egui_state.take_egui_input(&gfx.window);
    let mut clicked = None;
    let mut seek = None;
    let output = gfx.egui.run_ui(raw, |ui| {
        (clicked, seek) = crate::ui::draw(ui.ctx(), game, fps, notices);
    });
    gfx.egui_state
        .handle_platform_output(&gfx.window, output.platform_output);
    let primitives = gfx.egui.tessellate(output.shapes, output.pixels_per_point);
    let mut textures = output.textures_delta;
    for (id, deltas) in &textures.set {
        for delta in deltas {
            gfx.egui_renderer
                .update_texture(&gfx.device, &gfx.queue, *id, delta);
        }
    }
    let screen = egui_wgpu::ScreenDescriptor {
        size_in_pixels: [target.size.0, target.size.1],
        pixels_per_point: output.pixels_per_point,
    };
    let extra = gfx.egui_renderer.update_buffers(
        &gfx.device,
        &gfx.queue,
        &mut target.encoder,
        &primitives,
        &screen,
    );
    {
        let pass = target
            .encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
        gfx.egui_renderer
            .render(&mut pass.forget_lifetime(), &primitives, &screen);
    }
    for id in &textures.free {
        gfx.egui_renderer.free_texture(id);
    }
    // Applied: egui checks (in debug builds) that no texture change is dropped unseen.
    textures.clear();
    (clicked, seek, extra)
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        event_loop.set_control_flow(ControlFlow::Poll);
        match self.open(event_loop) {
            Ok(gfx) => {
                self.gfx = Some(gfx);
                self.last_frame = Instant::now();
                if let Some(mode) = self.options.mode
                    && let Err(e) = self.game.start(mode)
                {
                    self.fail(event_loop, e);
                }
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if let Some(gfx) = &mut self.gfx {
            let _ = gfx.egui_state.on_window_event(&gfx.window, &event);
        }
        match event {
            WindowEvent::CloseRequested => {
                self.game.shut_down();
                event_loop.exit();
            }
            WindowEvent::Resized(size) => {
                if let Some(gfx) = &mut self.gfx
                    && size.width > 0
                    && size.height > 0
                {
                    // A window larger than the device draws (a wall of screens) is drawn at
                    // the device's largest size and stretched, rather than refused.
                    let most = gfx.device.limits().max_texture_dimension_2d;
                    gfx.config.width = size.width.min(most);
                    gfx.config.height = size.height.min(most);
                    gfx.surface.configure(&gfx.device, &gfx.config);
                }
            }
            WindowEvent::Focused(false) => self.keyboard.release_all(),
            WindowEvent::KeyboardInput { event, .. } => {
                let PhysicalKey::Code(code) = event.physical_key else {
                    return;
                };
                let down = event.state == ElementState::Pressed;
                if self.game.state() == State::Theatre
                    && let Some(asked) = input::theatre_key(code)
                {
                    if down {
                        self.game.theatre_command(asked);
                    }
                    return;
                }
                let (hold, command) = input::key(code);
                if let Some(h) = hold
                    && !event.repeat
                {
                    self.keyboard.set(h, down);
                }
                if let Some(c) = command
                    && down
                    && !event.repeat
                {
                    self.command(c);
                }
                if self.game.quitting() {
                    event_loop.exit();
                }
            }
            WindowEvent::RedrawRequested => self.frame(event_loop),
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(gfx) = &self.gfx {
            gfx.window.request_redraw();
        }
    }
}

/// The settings at start: from the settings file.
pub(crate) fn load_settings(path: Option<&std::path::Path>) -> (Settings, Option<String>) {
    match path {
        Some(p) => Settings::load(p),
        None => (Settings::default(), None),
    }
}
