//! # carsim-render
//!
//! A headless wgpu renderer for carsim: the track (road with markings, terrain, walls, the
//! start line, a sky with fog toward the horizon), the cars as low-poly models posed from the
//! simulation with wheels that spin and steer, chase and top-down cameras, and the HUD. It runs
//! on any adapter, Mesa's software Vulkan driver (lavapipe) included, and reads frames back as
//! images, or draws into a window's surface.
//!
//! ## Where to start
//!
//! | you want | look at |
//! |---|---|
//! | a frame of a world | [`Renderer::new`] on the track, then [`Renderer::frame`] with a [`CameraKind`] and a [`Hud`] |
//! | frames at a frame rate, blurred | [`Renderer::set_motion_blur`], [`View`] |
//! | a video with its sound | [`VideoWriter`] (feature `video`) |
//! | the cars as the renderer sees them | [`car_views`], [`CarView`], [`livery`], [`colours`], [`tyre_marks`] |
//! | a camera of your own | [`cameras`], or a [`Shot`] in a [`View`] (free and trackside cameras, [`TrackCameras`]) |
#![cfg_attr(docsrs, feature(doc_cfg))]
#![forbid(unsafe_code)]
// Off the physics step path: the platform's floating-point functions are fine here.
#![allow(clippy::disallowed_methods)]

mod camera;
mod car_model;
mod culling;
mod gpu;
mod ground_detail;
mod hud;
mod scene;
mod skid_marks;
mod trackside;
mod tyre_smoke;
#[cfg(feature = "video")]
mod video;
#[cfg(feature = "video")]
mod video_sound;

pub use camera::{CameraKind, Shot};
pub use gpu::RenderError;
pub use hud::{Hud, HudMode, countdown_banner, draw as draw_hud};
pub use scene::{BRAKE_LIGHT_PEDAL, CarView, colours};
pub use skid_marks::tyre_marks;
pub use trackside::{TRACKSIDE_SPACING, TrackCameras};
#[cfg(feature = "video")]
#[cfg_attr(docsrs, doc(cfg(feature = "video")))]
pub use video::{MAX_VIDEO_SIZE, Soundtrack, VideoError, VideoFormat, VideoWriter};

/// The types nearly every user of the crate names: `use carsim_render::prelude::*;`.
pub mod prelude {
    pub use crate::{CameraKind, Hud, HudMode, RenderError, Renderer};
}

/// The cameras themselves, for drawing from a pose of your own: [`View`] takes one.
pub mod cameras {
    pub use crate::camera::{
        AROUND_DISTANCE, AROUND_PITCH, Camera, Occluder, around, bumper, chase, chase_clear,
        chase_inside, orbit, top, top_extent, trackside,
    };
}

use camera::Camera;
use carsim_world::{CarId, TrackStatics, World};
use image::RgbaImage;
use nalgebra::Vector3;

/// How long a car is drawn in the top view, in pixels, where its true size would be less.
pub(crate) const TOP_VIEW_CAR_PIXELS: f64 = 14.0;

/// How many times its size a car `length` metres long is drawn by `camera` in an image
/// `height` pixels high: 1 in the chase view; from above, enough to make it
/// [`TOP_VIEW_CAR_PIXELS`] long, at most 12.
pub(crate) fn car_scale(
    camera: CameraKind,
    track: &carsim_world::Track,
    length: f64,
    height: u32,
    aspect: f64,
    room_for_hud: bool,
) -> f64 {
    match camera {
        CameraKind::Chase | CameraKind::Bumper => 1.0,
        CameraKind::Top => {
            let extent = camera::top_extent(track, aspect, room_for_hud);
            let pixels_per_metre = f64::from(height) / (2.0 * extent);
            (TOP_VIEW_CAR_PIXELS / (length * pixels_per_metre)).clamp(1.0, 12.0)
        }
    }
}

/// A renderer for one track: headless (frames read back as images) or drawing into a window's
/// surface on the window's device.
pub struct Renderer {
    gpu: gpu::Gpu,
    pipelines: gpu::Pipelines,
    headless: gpu::Headless,
    depth: std::cell::RefCell<Option<gpu::Depth>>,
    /// The window's offscreen scene textures (for the motion blur and the render scale).
    window_scene: std::cell::RefCell<Option<gpu::SceneTargets>>,
    /// The scene's size as a fraction of the frame's (1: full size).
    render_scale: std::cell::Cell<f64>,
    motion: std::cell::RefCell<Motion>,
    /// Whether the cars cast shadows through the sun's shadow map (on by default).
    sun_shadows: std::cell::Cell<bool>,
    /// Whether the ground is textured (on by default).
    surface_detail: std::cell::Cell<bool>,
    /// The most samples the motion blur takes along a trail.
    blur_samples: std::cell::Cell<u8>,
    /// How far the track is drawn, m (`None`: all of it in view).
    draw_distance: std::cell::Cell<Option<f64>>,
    /// The skid marks laid frame after frame.
    skid_marks: std::cell::RefCell<skid_marks::SkidMarks>,
    /// The tyre smoke in the air.
    smoke: std::cell::RefCell<tyre_smoke::TyreSmoke>,
    /// The scene's time the caller set for the next frame, and the last frame's, s.
    time: std::cell::Cell<Option<f64>>,
    drawn_time: std::cell::Cell<Option<f64>>,
    track: wgpu::Buffer,
    track_vertices: u32,
    skirts_start: u32,
    cells: Vec<culling::Cell>,
    /// The track's walls, which the chase camera stays inside.
    statics: std::sync::Arc<TrackStatics>,
}

/// The fraction of the frame interval the motion blur's virtual shutter is open: half, as a
/// film camera's 180° shutter, which reads as motion without smearing the picture.
pub(crate) const MOTION_BLUR_SHUTTER: f64 = 0.5;

/// What the motion blur remembers of the last frame drawn: the camera's clip-from-world and
/// each car's pose.
#[derive(Default)]
struct Motion {
    shutter: f64,
    previous: Option<(nalgebra::Matrix4<f64>, Vec<carsim_world::Pose3>)>,
    /// Where the camera was.
    eye: nalgebra::Vector3<f64>,
}

/// A frame's vertices uploaded and its cameras: what [`Renderer::prepare`] gives.
struct Prepared {
    /// The cars' vertices.
    cars: wgpu::Buffer,
    /// The blob shadows', skid marks' and smoke's.
    shadows: wgpu::Buffer,
    /// The camera.
    camera: Camera,
    /// How many vertices each buffer holds.
    counts: (u32, u32),
    /// The sun's clip-from-world, where its shadow map is drawn.
    sun: Option<nalgebra::Matrix4<f64>>,
}

impl Prepared {
    /// The sun's shadow map of this frame, if drawn: the cars cast into it.
    fn sun(&self) -> Option<gpu::SunShadows<'_>> {
        self.sun.map(|view_proj| gpu::SunShadows {
            view_proj,
            casters: (&self.cars, self.counts.0),
        })
    }
}

/// The least draw distance [`Renderer::set_draw_distance`] takes, m.
const MIN_DRAW_DISTANCE: f64 = 100.0;
/// The fog's optical depth at the draw distance: e^−3, 5 % of a colour left.
const FOG_AT_DRAW_DISTANCE: f64 = 3.0;

/// How dark the blob under a car is where the sun's shadow map also shades it, as a share of
/// the blob alone.
const CONTACT_SHADOW: f32 = 0.5;

/// The most a car or the camera moves between two frames, m; more is a jump (a reset, a cut),
/// drawn sharp.
const MAX_MOTION: f64 = 10.0;

/// What a frame shows: the cars, the camera, and the pose the camera follows with its eased
/// heading (a chase camera lags the car's turns).
#[derive(Debug, Clone, Copy)]
pub struct View<'a> {
    /// The cars.
    pub cars: &'a [CarView],
    /// The camera.
    pub camera: CameraKind,
    /// The followed car's pose and the camera's heading, rad.
    pub follow: (carsim_world::Pose3, f64),
    /// Instead of the camera: circle the track, this angle round it, rad (a menu's background).
    pub orbit: Option<f64>,
    /// Instead of the camera: one placed by the caller, looking at the followed car (a
    /// replay's free and trackside cameras).
    pub shot: Option<Shot>,
    /// Whether a HUD will be drawn over the frame: the top view then fits the track into the
    /// part the HUD leaves free.
    pub room_for_hud: bool,
}

impl View<'_> {
    /// Whether this is the view from above: the top camera, with neither an orbit nor a
    /// placed shot instead of it.
    fn seen_from_above(&self) -> bool {
        self.camera == CameraKind::Top && self.orbit.is_none() && self.shot.is_none()
    }
}

/// The cars of a view other than the followed one, as the chase camera sees over them.
fn occluders(view: &View<'_>) -> Vec<camera::Occluder> {
    let followed = view.follow.0.position;
    view.cars
        .iter()
        .filter(|c| (c.pose.position - followed).norm() > 0.01)
        .map(|c| {
            let [forward, _, up] = c.pose.axes;
            let flat = Vector3::new(forward.x, forward.y, 0.0);
            let flat = if flat.norm() > 1e-9 {
                flat.normalize()
            } else {
                Vector3::x()
            };
            camera::Occluder {
                centre: c.pose.position,
                forward: flat,
                half: (0.5 * c.size[0], 0.5 * c.size[1]),
                top: (c.pose.position + up * c.size[2]).z,
            }
        })
        .collect()
}

/// The colour of livery `k` (0 the player's red, then blue, green, yellow… as in the seed).
pub fn livery(k: usize) -> [f32; 3] {
    scene::colours::CARS[k % scene::colours::CARS.len()]
}

/// How each car of a world looks: colours by grid order (the player red, then blue, green,
/// yellow as in the seed), wheels turned and spun, brake lights lit and tyres marking the road
/// from the state.
pub fn car_views(world: &World) -> Vec<CarView> {
    world
        .cars()
        .iter()
        .enumerate()
        .map(|(k, car)| {
            let s = car.state();
            CarView::new(
                car.car().params(),
                car.pose(),
                livery(k),
                s.wheel_angle,
                s.distance,
            )
            .braking(s.brake)
            .marking(tyre_marks(s.lateral_slip, s.wheelspin, s.grounded))
        })
        .collect()
}

impl Renderer {
    /// Opens a device of its own (headless) and uploads the track.
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] without any graphics adapter (it names the package to
    /// install); [`RenderError::Device`] when the device cannot be opened.
    pub fn new(statics: &std::sync::Arc<TrackStatics>) -> Result<Self, RenderError> {
        Ok(Renderer::build(
            gpu::Gpu::headless()?,
            gpu::COLOUR_FORMAT,
            statics,
        ))
    }

    /// A renderer on a window's device, drawing into surfaces of `format`; `adapter` names the
    /// adapter for reports.
    pub fn on_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        format: wgpu::TextureFormat,
        adapter: String,
        statics: &std::sync::Arc<TrackStatics>,
    ) -> Self {
        let gpu = gpu::Gpu {
            device,
            queue,
            adapter,
        };
        Renderer::build(gpu, format, statics)
    }

    fn build(
        gpu: gpu::Gpu,
        format: wgpu::TextureFormat,
        statics: &std::sync::Arc<TrackStatics>,
    ) -> Self {
        let mesh = scene::track_vertices(statics);
        let pipelines = gpu::Pipelines::new(&gpu.device, &gpu.queue, format);
        let track = gpu.upload(&mesh.vertices);
        Renderer {
            pipelines,
            headless: gpu::Headless::new(),
            depth: std::cell::RefCell::new(None),
            window_scene: std::cell::RefCell::new(None),
            render_scale: std::cell::Cell::new(1.0),
            motion: std::cell::RefCell::new(Motion::default()),
            sun_shadows: std::cell::Cell::new(true),
            surface_detail: std::cell::Cell::new(true),
            blur_samples: std::cell::Cell::new(gpu::MOST_BLUR_SAMPLES),
            draw_distance: std::cell::Cell::new(None),
            skid_marks: std::cell::RefCell::new(skid_marks::SkidMarks::default()),
            smoke: std::cell::RefCell::new(tyre_smoke::TyreSmoke::default()),
            time: std::cell::Cell::new(None),
            drawn_time: std::cell::Cell::new(None),
            track,
            track_vertices: mesh.vertices.len() as u32,
            skirts_start: mesh.skirts_start,
            cells: mesh.cells,
            statics: std::sync::Arc::clone(statics),
            gpu,
        }
    }

    /// Turns the motion blur on (each frame blurred along the motion since the frame drawn
    /// before it: the camera's and each car's) or off. Off by default; the first frame after
    /// turning it on is sharp.
    pub fn set_motion_blur(&self, on: bool) {
        let mut motion = self.motion.borrow_mut();
        motion.shutter = if on { MOTION_BLUR_SHUTTER } else { 0.0 };
        motion.previous = None;
    }

    /// Turns the cars' shadows from the sun on (a shadow map around the followed car: the
    /// shadows have the cars' shapes and fall on the road and on the other cars) or off (each
    /// car then has a soft blob under it). On by default; the view from above has blobs.
    pub fn set_sun_shadows(&self, on: bool) {
        self.sun_shadows.set(on);
    }

    /// The most samples the motion blur takes along each pixel's trail: 2 to 6 (the default,
    /// and the most), one every 5 pixels of trail up to it. Fewer cost a slow device less and
    /// leave a long trail in steps.
    pub fn set_motion_blur_samples(&self, samples: u8) {
        self.blur_samples
            .set(samples.clamp(2, gpu::MOST_BLUR_SAMPLES));
    }

    /// Draws the track's cells only within `metres` of the camera (at least 100), with the fog
    /// thickened so that 5 % of a colour is left at that distance and the cut is lost in it;
    /// `None` (the default) draws everything in view. The view from above and the menu's orbit
    /// always show the whole track.
    pub fn set_draw_distance(&self, metres: Option<f64>) {
        self.draw_distance.set(
            metres
                .filter(|m| m.is_finite())
                .map(|m| m.max(MIN_DRAW_DISTANCE)),
        );
    }

    /// Textures the ground (a procedural grain and mottling on the asphalt, grass and gravel)
    /// or leaves it in plain colours. On by default.
    pub fn set_surface_detail(&self, on: bool) {
        self.surface_detail.set(on);
    }

    /// Draws the scene at `scale` (0.25 to 1) of the frame's width and height and scales it up
    /// to the frame, bilinearly, in the pass that blurs it: a slow device draws a quarter of
    /// the pixels at 0.5. The HUD a caller draws over the frame stays sharp. 1 by default.
    pub fn set_render_scale(&self, scale: f64) {
        let scale = if scale.is_finite() { scale } else { 1.0 };
        self.render_scale.set(scale.clamp(0.25, 1.0));
    }

    /// The scene's size as a fraction of the frame's.
    pub fn render_scale(&self) -> f64 {
        self.render_scale.get()
    }

    /// The size the scene is drawn at for a frame of `size`.
    fn scene_size(&self, size: (u32, u32)) -> (u32, u32) {
        let scale = self.render_scale.get();
        let side = |n: u32| ((f64::from(n) * scale).round() as u32).clamp(1, n.max(1));
        (side(size.0), side(size.1))
    }

    /// Sets the time of the scene the next frames show, s (a race's clock): what evolves
    /// over time, the tyre smoke, ages by it, and stands still while it does (a paused game).
    /// Until it is set, each frame counts as 1/30 s.
    pub fn set_time(&self, seconds: f64) {
        self.time.set(seconds.is_finite().then_some(seconds));
    }

    /// How much time the frame being prepared shows since the last one, s.
    fn frame_time(&self) -> f64 {
        let now = self.time.get();
        match (now, self.drawn_time.replace(now)) {
            (Some(now), Some(before)) => now - before,
            _ => tyre_smoke::FRAME_TIME,
        }
    }

    /// Whether the motion blur is on.
    pub fn motion_blur(&self) -> bool {
        self.motion.borrow().shutter > 0.0
    }

    /// Forgets the last frame, so the next is sharp: call it at a cut (a jump in time, another
    /// camera), where the motion since the last frame is not motion.
    pub fn forget_motion(&self) {
        self.motion.borrow_mut().previous = None;
        self.skid_marks.borrow_mut().break_lines();
    }

    /// Starts the picture afresh at another moment (a replay that jumped): no motion blur
    /// from the last frame, and no skid marks or tyre smoke, which belong to the moment left.
    pub fn cut_to_another_moment(&self) {
        self.forget_motion();
        self.skid_marks.borrow_mut().clear();
        self.smoke.borrow_mut().clear();
        self.drawn_time.set(None);
    }

    /// The adapter in use.
    pub fn adapter(&self) -> &str {
        &self.gpu.adapter
    }

    /// Triangles of the static track.
    pub fn track_triangles(&self) -> u32 {
        self.track_vertices / 3
    }

    /// One frame of `world` seen by `camera` (following car `follow` for the chase camera),
    /// with the HUD if given.
    ///
    /// # Errors
    /// [`RenderError::Scene`] for a car the world does not have; [`RenderError::Device`] when
    /// the device fails.
    pub fn frame(
        &self,
        world: &World,
        camera: CameraKind,
        follow: CarId,
        width: u32,
        height: u32,
        hud: Option<&Hud>,
    ) -> Result<RgbaImage, RenderError> {
        let views = car_views(world);
        let pose = world
            .car(follow)
            .map_err(|e| RenderError::Scene(e.to_string()))?
            .pose();
        self.frame_of(
            world.track(),
            &views,
            camera,
            (pose, pose.heading),
            width,
            height,
            hud,
        )
    }

    /// The largest side of a frame the graphics device draws, pixels (its largest texture).
    pub fn max_frame_side(&self) -> u32 {
        self.gpu.device.limits().max_texture_dimension_2d
    }

    /// One frame of cars given as views (a replay): the chase camera follows `chase.0` from the
    /// direction `chase.1` (eased by the caller, so the camera lags the car's turns). The top
    /// view leaves the HUD's corners free, drawn or not, so that frames with and without it
    /// show the track alike.
    ///
    /// # Errors
    /// [`RenderError::Size`] for a frame larger than the device draws (or empty);
    /// [`RenderError::Device`] when the device fails.
    #[allow(clippy::too_many_arguments)]
    pub fn frame_of(
        &self,
        track: &carsim_world::Track,
        views: &[CarView],
        camera: CameraKind,
        chase: (carsim_world::Pose3, f64),
        width: u32,
        height: u32,
        hud: Option<&Hud>,
    ) -> Result<RgbaImage, RenderError> {
        let view = View {
            cars: views,
            camera,
            follow: chase,
            orbit: None,
            shot: None,
            room_for_hud: true,
        };
        self.frame_of_view(track, &view, width, height, hud)
    }

    /// The whole track and its cars from above, filling the frame, with no HUD: a picture of
    /// the race for a report, or for a learning environment's `render()`.
    ///
    /// # Errors
    /// As [`Renderer::frame_of`].
    pub fn top_view(
        &self,
        world: &World,
        width: u32,
        height: u32,
    ) -> Result<RgbaImage, RenderError> {
        let views = car_views(world);
        let origin =
            carsim_world::Pose3::from_angles(world.track().samples()[0].position, 0.0, 0.0, 0.0);
        let view = View {
            cars: &views,
            camera: CameraKind::Top,
            follow: (origin, 0.0),
            orbit: None,
            shot: None,
            room_for_hud: false,
        };
        self.frame_of_view(world.track(), &view, width, height, None)
    }

    /// A frame of `view` drawn off screen and read back, the HUD drawn over it if given.
    ///
    /// # Errors
    /// As [`Renderer::frame_of`].
    pub fn frame_of_view(
        &self,
        track: &carsim_world::Track,
        view: &View<'_>,
        width: u32,
        height: u32,
        hud: Option<&Hud>,
    ) -> Result<RgbaImage, RenderError> {
        let most = self.max_frame_side();
        if width == 0 || height == 0 || width > most || height > most {
            return Err(RenderError::Size {
                width,
                height,
                most,
                adapter: self.adapter().to_owned(),
            });
        }
        let mut image = self.with_frame(track, view, (width, height), |draw| {
            self.headless
                .render(&self.gpu, &self.pipelines, draw, width, height)
        })?;
        if let Some(hud) = hud {
            hud::draw(&mut image, hud);
        }
        Ok(image)
    }

    /// Records a frame into `encoder`, drawing into `target` (a window's surface texture, of
    /// the format given to [`Renderer::on_device`]) of `size` pixels. The caller submits it
    /// (after drawing its own overlay, a HUD or a menu, over it).
    pub fn draw(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: (u32, u32),
        track: &carsim_world::Track,
        view: &View<'_>,
    ) {
        self.with_frame(track, view, size, |draw| {
            let mut depth = self.depth.borrow_mut();
            let depth_view = gpu::Depth::view(&mut depth, &self.gpu.device, draw.size);
            let mut scene = self.window_scene.borrow_mut();
            let scene = gpu::SceneTargets::view(
                &mut scene,
                &self.gpu.device,
                self.pipelines.format(),
                draw.size,
            );
            self.pipelines
                .render(&self.gpu, encoder, scene, target, size, depth_view, draw);
        });
    }

    /// Makes ready a frame of `view` for an output of `size` pixels (its camera, its cars,
    /// shadows and buffers, the motion blur's memory of the frame before) and hands what to
    /// draw to `render`: the one sequence a headless frame and a window's frame share.
    fn with_frame<R>(
        &self,
        track: &carsim_world::Track,
        view: &View<'_>,
        size: (u32, u32),
        render: impl FnOnce(&gpu::Draw<'_>) -> R,
    ) -> R {
        let prepared = self.prepare(track, view, size.0, size.1);
        let cam = prepared.camera;
        let buffers = self.buffers(
            (view.seen_from_above(), self.reach(view)),
            &cam,
            &prepared.cars,
            prepared.counts.0,
        );
        let (previous_view_proj, shutter) = self.remember(&cam, view);
        render(&gpu::Draw {
            camera: &cam,
            previous_view_proj,
            shutter,
            size: self.scene_size(size),
            sky: !view.seen_from_above(),
            buffers: &buffers,
            shadows: Some((&prepared.shadows, prepared.counts.1)),
            sun: prepared.sun(),
            surface_detail: self.surface_detail.get(),
            blur_samples: self.blur_samples.get(),
        })
    }

    /// The camera a frame before and the shutter for this frame; remembers this frame's
    /// camera and cars for the next.
    fn remember(&self, cam: &Camera, view: &View<'_>) -> (nalgebra::Matrix4<f64>, f64) {
        let mut motion = self.motion.borrow_mut();
        if motion.shutter <= 0.0 {
            return (cam.view_proj, 0.0);
        }
        let jumped = (cam.eye - motion.eye).norm() > MAX_MOTION;
        let previous = match &motion.previous {
            Some((view_proj, _)) if !jumped => *view_proj,
            _ => cam.view_proj,
        };
        motion.previous = Some((cam.view_proj, view.cars.iter().map(|c| c.pose).collect()));
        motion.eye = cam.eye;
        (previous, motion.shutter)
    }

    /// Each car's pose at the last frame, when the motion blur is on.
    fn previous_poses(&self) -> Vec<carsim_world::Pose3> {
        let motion = self.motion.borrow();
        match &motion.previous {
            Some((_, poses)) if motion.shutter > 0.0 => poses.clone(),
            _ => Vec::new(),
        }
    }

    /// How far the track is drawn in `view`, m: the draw distance set, except from above and
    /// round the menu's orbit, which show the whole track.
    fn reach(&self, view: &View<'_>) -> Option<f64> {
        self.draw_distance
            .get()
            .filter(|_| !view.seen_from_above() && view.orbit.is_none())
    }

    /// The cars' and shadows' vertices uploaded, the camera, and their vertex counts.
    fn prepare(
        &self,
        track: &carsim_world::Track,
        view: &View<'_>,
        width: u32,
        height: u32,
    ) -> Prepared {
        let aspect = width as f64 / height.max(1) as f64;
        let cam = match (view.orbit, view.shot, view.camera) {
            (Some(angle), _, _) => camera::orbit(track, angle, aspect),
            (
                None,
                Some(Shot::Around {
                    yaw,
                    pitch,
                    distance,
                }),
                _,
            ) => camera::around(
                &view.follow.0,
                view.follow.1,
                (yaw, pitch, distance),
                aspect,
            ),
            (None, Some(Shot::Trackside { eye }), _) => {
                camera::trackside(eye, &view.follow.0, aspect)
            }
            (None, None, CameraKind::Chase) => camera::chase_clear(
                &view.follow.0,
                view.follow.1,
                aspect,
                self.statics.walls(),
                &occluders(view),
            ),
            (None, None, CameraKind::Bumper) => camera::bumper(&view.follow.0, aspect),
            (None, None, CameraKind::Top) => camera::top(track, aspect, view.room_for_hud),
        };
        let mut cam = cam;
        if let Some(reach) = self.reach(view) {
            cam.fog = cam.fog.max(FOG_AT_DRAW_DISTANCE / reach);
        }
        // From above, a car true to size is a few pixels: it is drawn larger, as a marker
        // about `TOP_VIEW_CAR_PIXELS` long.
        let marker = view.cars.first().map_or(1.0, |v| {
            car_scale(
                if view.seen_from_above() {
                    CameraKind::Top
                } else {
                    CameraKind::Chase
                },
                track,
                v.size[0],
                height,
                aspect,
                view.room_for_hud,
            )
        });
        let (mut cars, mut shadows) = (Vec::new(), Vec::new());
        // From above cars are markers, larger than life: their tyres lay no marks there.
        if !view.seen_from_above() {
            let mut marks = self.skid_marks.borrow_mut();
            marks.lay(view.cars);
            marks.vertices(&mut shadows);
            let mut smoke = self.smoke.borrow_mut();
            smoke.advance(view.cars, self.frame_time());
            smoke.vertices(&cam.eye, &mut shadows);
        }
        // The sun's shadow map covers the square around the followed car; a car beyond it
        // (or every car, with the map off) has a blob under it instead.
        let sun = (self.sun_shadows.get() && !view.seen_from_above() && view.orbit.is_none())
            .then(|| camera::sun(view.follow.0.position, gpu::LIGHT, gpu::SUN_MAP_TEXELS));
        let in_sun_map = |car: &CarView| {
            let d = car.pose.position - view.follow.0.position;
            sun.is_some() && d.x.abs().max(d.y.abs()) < 0.8 * camera::SUN_REACH
        };
        let before = self.previous_poses();
        for (k, car) in view.cars.iter().enumerate() {
            let car = car.scaled(marker);
            let (from, shadows_from) = (cars.len(), shadows.len());
            if view.seen_from_above() {
                // From above, an arrow in its colour shows where a car is and where it heads.
                // The player's on top where they overlap (on the grid).
                let above = (view.cars.len() - k) as f64 * 0.1;
                scene::arrow_vertices(&car, above, &mut cars);
            } else {
                scene::car_vertices(&car, &mut cars);
                // Under a car whose sun shadow is drawn, a fainter blob still darkens the road
                // where the body hides the sky (the contact shadow that seats it on the road).
                let blob = if in_sun_map(&car) {
                    CONTACT_SHADOW
                } else {
                    1.0
                };
                scene::shadow_vertices(&car, gpu::LIGHT, blob, &mut shadows);
            }
            // A car's own motion: where the same points of it were a frame before.
            let previous = car.previous.or_else(|| before.get(k).copied());
            // A jump (a car reset onto the track) is not motion.
            let previous =
                previous.filter(|p| (p.position - car.pose.position).norm() < MAX_MOTION);
            if let Some(previous) = previous {
                scene::carry_back(&mut cars[from..], &car.pose, &previous);
                scene::carry_back(&mut shadows[shadows_from..], &car.pose, &previous);
            }
        }
        Prepared {
            cars: self.gpu.upload(&cars),
            shadows: self.gpu.upload(&shadows),
            camera: cam,
            counts: (cars.len() as u32, shadows.len() as u32),
            sun,
        }
    }

    /// The track's cells in view of `cam` (from above, all but the hillside skirts) and the
    /// cars.
    fn buffers<'a>(
        &'a self,
        (from_above, reach): (bool, Option<f64>),
        cam: &Camera,
        cars: &'a wgpu::Buffer,
        car_vertices: u32,
    ) -> Vec<(&'a wgpu::Buffer, std::ops::Range<u32>)> {
        // Seen from above, the hillside skirts cannot be told from the plain: leave them out.
        let mut buffers: Vec<_> = if from_above {
            vec![(&self.track, 0..self.skirts_start)]
        } else {
            culling::visible(&self.cells, &cam.view_proj, &cam.eye, reach)
                .into_iter()
                .map(|r| (&self.track, r))
                .collect()
        };
        buffers.push((cars, 0..car_vertices));
        buffers
    }
}
