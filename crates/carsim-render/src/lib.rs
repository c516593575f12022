//! # carsim-render
//!
//! A headless wgpu renderer for carsim: the track (road with markings, terrain, walls, the
//! start line, a sky with fog toward the horizon), the cars as low-poly models posed from the
//! simulation with wheels that spin and steer, chase and top-down cameras, and the HUD. It runs
//! on any adapter, Mesa's software Vulkan driver (lavapipe) included, and reads frames back as
//! images; a window can reuse it later.

// Off the physics step path: the platform's floating-point functions are fine here.
#![allow(clippy::disallowed_methods)]
#![deny(missing_docs)]
#![warn(clippy::missing_errors_doc, clippy::missing_panics_doc)]

mod camera;
mod gpu;
mod hud;
mod scene;

pub use camera::{
    Camera, CameraKind, bumper as bumper_camera, chase as chase_camera, top as top_camera,
    top_extent,
};
pub use gpu::{LIGHT, RenderError};
pub use hud::{Hud, HudMode, draw as draw_hud};
pub use scene::{CarView, colours};

/// The colour format of headless frames.
pub const FRAME_FORMAT: wgpu::TextureFormat = gpu::COLOUR_FORMAT;

use carsim_world::{CarId, TrackStatics, World};
use image::RgbaImage;

/// How long a car is drawn in the top view, in pixels, where its true size would be less.
pub const TOP_VIEW_CAR_PIXELS: f64 = 10.0;

/// How many times its size a car `length` metres long is drawn by `camera` in an image
/// `height` pixels high: 1 in the chase view; from above, enough to make it
/// [`TOP_VIEW_CAR_PIXELS`] long, at most 8.
pub fn car_scale(
    camera: CameraKind,
    track: &carsim_world::Track,
    length: f64,
    height: u32,
    aspect: f64,
) -> f64 {
    match camera {
        CameraKind::Chase | CameraKind::Bumper => 1.0,
        CameraKind::Top => {
            let pixels_per_metre = f64::from(height) / (2.0 * camera::top_extent(track, aspect));
            (TOP_VIEW_CAR_PIXELS / (length * pixels_per_metre)).clamp(1.0, 8.0)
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
    track: wgpu::Buffer,
    track_vertices: u32,
    skirts_start: u32,
}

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
}

/// The colour of livery `k` (0 the player's red, then blue, green, yellow… as in the seed).
pub fn livery(k: usize) -> [f32; 3] {
    scene::colours::CARS[k % scene::colours::CARS.len()]
}

/// How each car of a world looks: colours by grid order (the player red, then blue, green,
/// yellow as in the seed), wheels turned and spun from the state.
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
        })
        .collect()
}

impl Renderer {
    /// Opens a device of its own (headless) and uploads the track.
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] without any graphics adapter (it names the package to
    /// install); [`RenderError::Device`] when the device cannot be opened.
    pub fn new(statics: &TrackStatics) -> Result<Self, RenderError> {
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
        statics: &TrackStatics,
    ) -> Self {
        let gpu = gpu::Gpu {
            device,
            queue,
            adapter,
        };
        Renderer::build(gpu, format, statics)
    }

    fn build(gpu: gpu::Gpu, format: wgpu::TextureFormat, statics: &TrackStatics) -> Self {
        let mesh = scene::track_vertices(statics);
        let pipelines = gpu::Pipelines::new(&gpu.device, format);
        let track = gpu.upload(&mesh.vertices);
        Renderer {
            pipelines,
            headless: gpu::Headless::new(),
            depth: std::cell::RefCell::new(None),
            track,
            track_vertices: mesh.vertices.len() as u32,
            skirts_start: mesh.skirts_start,
            gpu,
        }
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

    /// One frame of cars given as views (a replay): the chase camera follows `chase.0` from the
    /// direction `chase.1` (eased by the caller, so the camera lags the car's turns).
    ///
    /// # Errors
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
        };
        let (car_buffer, shadow_buffer, cam, counts) = self.prepare(track, &view, width, height);
        let buffers = self.buffers(camera, &car_buffer, counts.0);
        let draw = gpu::Draw {
            camera: &cam,
            buffers: &buffers,
            shadows: Some((&shadow_buffer, counts.1)),
        };
        let mut image = self
            .headless
            .render(&self.gpu, &self.pipelines, &draw, width, height)?;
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
        let (car_buffer, shadow_buffer, cam, counts) = self.prepare(track, view, size.0, size.1);
        let buffers = self.buffers(view.camera, &car_buffer, counts.0);
        let draw = gpu::Draw {
            camera: &cam,
            buffers: &buffers,
            shadows: Some((&shadow_buffer, counts.1)),
        };
        let mut depth = self.depth.borrow_mut();
        let depth_view = gpu::Depth::view(&mut depth, &self.gpu.device, size);
        self.pipelines
            .encode(&self.gpu.queue, encoder, target, depth_view, &draw);
    }

    /// The cars' and shadows' vertices uploaded, the camera, and their vertex counts.
    fn prepare(
        &self,
        track: &carsim_world::Track,
        view: &View<'_>,
        width: u32,
        height: u32,
    ) -> (wgpu::Buffer, wgpu::Buffer, Camera, (u32, u32)) {
        let aspect = width as f64 / height.max(1) as f64;
        let cam = match (view.orbit, view.camera) {
            (Some(angle), _) => camera::orbit(track, angle, aspect),
            (None, CameraKind::Chase) => camera::chase(&view.follow.0, view.follow.1, aspect),
            (None, CameraKind::Bumper) => camera::bumper(&view.follow.0, aspect),
            (None, CameraKind::Top) => camera::top(track, aspect),
        };
        // From above, a car true to size is a few pixels: it is drawn larger, as a marker
        // about `TOP_VIEW_CAR_PIXELS` long.
        let marker = view.cars.first().map_or(1.0, |v| {
            car_scale(view.camera, track, v.size[0], height, aspect)
        });
        let (mut cars, mut shadows) = (Vec::new(), Vec::new());
        for car in view.cars {
            let car = car.scaled(marker);
            scene::car_vertices(&car, &mut cars);
            scene::shadow_vertices(&car, gpu::LIGHT, &mut shadows);
        }
        (
            self.gpu.upload(&cars),
            self.gpu.upload(&shadows),
            cam,
            (cars.len() as u32, shadows.len() as u32),
        )
    }

    /// The track (without the hillside skirts from above) and the cars.
    fn buffers<'a>(
        &'a self,
        camera: CameraKind,
        cars: &'a wgpu::Buffer,
        car_vertices: u32,
    ) -> [(&'a wgpu::Buffer, std::ops::Range<u32>); 2] {
        // Seen from above, the hillside skirts cannot be told from the plain: leave them out.
        let track_end = match camera {
            CameraKind::Top => self.skirts_start,
            _ => self.track_vertices,
        };
        [(&self.track, 0..track_end), (cars, 0..car_vertices)]
    }
}
