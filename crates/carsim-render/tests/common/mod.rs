//! Helpers the frame tests share: a start grid, a renderer (or a skip where no adapter is
//! found and none is required), counting pixels, and where a world point lands in a frame.
#![allow(dead_code)]

use carsim_render::{RenderError, Renderer};
use carsim_world::{CarOptions, World};
use image::RgbaImage;

/// Four Boxsters on the grid of a bundled track.
pub fn grid(track: &str) -> World {
    let mut world = World::new(carsim_world::bundled_track(track).unwrap());
    for slot in 0..4 {
        world
            .add_car(
                carsim_core::CarParams::boxster_s(),
                slot,
                CarOptions::default(),
            )
            .unwrap();
    }
    world
}

/// A renderer, or `None` (with a message) when no adapter exists and none is required.
pub fn renderer(world: &World) -> Option<Renderer> {
    match Renderer::new(world.statics()) {
        Ok(r) => Some(r),
        Err(RenderError::NoAdapter(why))
            if std::env::var("CARSIM_REQUIRE_GPU").as_deref() != Ok("1") =>
        {
            eprintln!(
                "SKIPPED: no graphics adapter ({why}); install mesa-vulkan-drivers, or set CARSIM_REQUIRE_GPU=1 to fail instead"
            );
            None
        }
        Err(e) => panic!("rendering is required here: {e}"),
    }
}

/// How many pixels of the rectangle `x` × `y` pass `f`.
pub fn count(
    img: &RgbaImage,
    x: std::ops::Range<u32>,
    y: std::ops::Range<u32>,
    f: impl Fn([u8; 3]) -> bool,
) -> usize {
    let mut n = 0;
    for yy in y {
        for xx in x.clone() {
            let p = img.get_pixel(xx, yy).0;
            if f([p[0], p[1], p[2]]) {
                n += 1;
            }
        }
    }
    n
}

/// The pixel a world point lands on.
pub fn pixel_of(
    camera: &carsim_render::cameras::Camera,
    p: nalgebra::Vector3<f64>,
    w: u32,
    h: u32,
) -> (u32, u32) {
    let clip = camera.view_proj * nalgebra::Vector4::new(p.x, p.y, p.z, 1.0);
    let (x, y) = (clip.x / clip.w, clip.y / clip.w);
    (
        ((x + 1.0) * 0.5 * f64::from(w)) as u32,
        ((1.0 - y) * 0.5 * f64::from(h)) as u32,
    )
}

/// The chase camera a frame of `w` × `h` pixels shows a lone car at `pose` from (kept inside
/// the walls, as the renderer keeps it).
pub fn chase_camera(
    world: &World,
    pose: &carsim_world::Pose3,
    w: u32,
    h: u32,
) -> carsim_render::cameras::Camera {
    carsim_render::cameras::chase_clear(
        pose,
        pose.heading,
        f64::from(w) / f64::from(h),
        world.walls(),
        &[],
    )
}

/// A frame of `w` × `h` pixels of a lone car, from the chase camera behind it, without a HUD.
pub fn chase_frame(
    r: &Renderer,
    world: &World,
    car: carsim_render::CarView,
    w: u32,
    h: u32,
) -> RgbaImage {
    let follow = (car.pose, car.pose.heading);
    r.frame_of(
        world.track(),
        &[car],
        carsim_render::CameraKind::Chase,
        follow,
        w,
        h,
        None,
    )
    .expect("a frame")
}
