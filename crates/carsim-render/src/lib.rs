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

pub use camera::{Camera, CameraKind, chase as chase_camera, top as top_camera, top_extent};
pub use gpu::{LIGHT, RenderError};
pub use hud::{Hud, HudMode, draw as draw_hud};
pub use scene::{CarView, colours};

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
        CameraKind::Chase => 1.0,
        CameraKind::Top => {
            let pixels_per_metre = f64::from(height) / (2.0 * camera::top_extent(track, aspect));
            (TOP_VIEW_CAR_PIXELS / (length * pixels_per_metre)).clamp(1.0, 8.0)
        }
    }
}

/// A renderer for one world's track.
pub struct Renderer {
    gpu: gpu::Gpu,
    track: wgpu::Buffer,
    track_vertices: u32,
    skirts_start: u32,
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
    /// Opens a device and uploads the world's track.
    ///
    /// # Errors
    /// [`RenderError::NoAdapter`] without any graphics adapter (it names the package to
    /// install); [`RenderError::Device`] when the device cannot be opened.
    pub fn new(statics: &TrackStatics) -> Result<Self, RenderError> {
        let gpu = gpu::Gpu::new()?;
        let mesh = scene::track_vertices(statics);
        let track = gpu.upload(&mesh.vertices);
        Ok(Renderer {
            gpu,
            track,
            track_vertices: mesh.vertices.len() as u32,
            skirts_start: mesh.skirts_start,
        })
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
        let aspect = width as f64 / height.max(1) as f64;
        let cam = match camera {
            CameraKind::Chase => camera::chase(&chase.0, chase.1, aspect),
            CameraKind::Top => camera::top(track, aspect),
        };
        // From above, a car true to size is a few pixels: it is drawn larger, as a marker
        // about `TOP_VIEW_CAR_PIXELS` long.
        let marker = views
            .first()
            .map_or(1.0, |v| car_scale(camera, track, v.size[0], height, aspect));
        let (mut cars, mut shadows) = (Vec::new(), Vec::new());
        for view in views {
            let view = view.scaled(marker);
            scene::car_vertices(&view, &mut cars);
            scene::shadow_vertices(&view, gpu::LIGHT, &mut shadows);
        }
        let car_buffer = self.gpu.upload(&cars);
        let shadow_buffer = self.gpu.upload(&shadows);
        // Seen from above, the hillside skirts cannot be told from the plain: leave them out.
        let track_end = match camera {
            CameraKind::Chase => self.track_vertices,
            CameraKind::Top => self.skirts_start,
        };
        let mut image = self.gpu.render(
            &cam,
            &[
                (&self.track, 0..track_end),
                (&car_buffer, 0..cars.len() as u32),
            ],
            Some((&shadow_buffer, shadows.len() as u32)),
            width,
            height,
        )?;
        if let Some(hud) = hud {
            hud::draw(&mut image, hud);
        }
        Ok(image)
    }
}
