//! The wgpu side: a headless device (any adapter, the software Vulkan driver included), the
//! scene's pipelines and the motion blur's, and a frame rendered into a texture and read back.
//!
//! The scene pass writes each pixel's colour and its screen motion since the previous frame;
//! with motion blur on, it draws into an offscreen texture and the blur pass averages that
//! along each pixel's motion into the target. The HUD is drawn afterwards, never blurred.

use image::RgbaImage;
use wgpu::util::DeviceExt;

use crate::camera::Camera;
use crate::scene::{Vertex, colours};

/// Why rendering is impossible.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter at all.
    #[error(
        "no graphics adapter found ({0}); install a Vulkan driver (on Debian or Ubuntu: \
         apt-get install mesa-vulkan-drivers for the software renderer lavapipe)"
    )]
    NoAdapter(String),
    /// The device could not be created or failed.
    #[error("the graphics device failed: {0}")]
    Device(String),
    /// The scene asked for cannot be drawn (a car that does not exist).
    #[error("cannot draw the scene: {0}")]
    Scene(String),
    /// A frame larger than the graphics device draws, or empty.
    #[error(
        "cannot draw a frame of {width}×{height} pixels on {adapter}: it draws {most}×{most} at \
         most"
    )]
    Size {
        /// The frame asked for, pixels.
        width: u32,
        /// The frame asked for, pixels.
        height: u32,
        /// The device's largest texture side, pixels.
        most: u32,
        /// The adapter's name.
        adapter: String,
    },
}

#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Uniforms {
    view_proj: [[f32; 4]; 4],
    previous_view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    light: [f32; 4],
    fog: [f32; 4],
    screen: [f32; 4],
    inverse_view_proj: [[f32; 4]; 4],
    sun_view_proj: [[f32; 4]; 4],
    /// x: 1 where the sun's shadow map is drawn this frame (0: none); y: the depth bias of
    /// its test; z: 1 where the ground is textured.
    features: [f32; 4],
}

/// What the blur pass reads besides the scene: the scene's size, the shutter, the cap, and the
/// scene's pixels per pixel of the target (below 1 where the scene is drawn smaller and the
/// pass scales it up).
#[repr(C)]
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct BlurUniforms {
    size: [f32; 2],
    shutter: f32,
    max_pixels: f32,
    scale: [f32; 2],
    most_samples: f32,
    padding: f32,
}

pub(crate) const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Screen motion per pixel, in texture coordinates.
const MOTION_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rg16Float;
/// The longest trail drawn, pixels: beyond it (a camera cut, a reset) motion is capped.
const MAX_BLUR_PIXELS: f32 = 40.0;
/// The most samples the blur takes along a trail, at full quality.
pub(crate) const MOST_BLUR_SAMPLES: u8 = 6;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// The sun's shadow map's side, texels: over the 60 m square it covers, 6 cm a texel, finer
/// than a car's details at the distance a chase camera sees them.
pub(crate) const SUN_MAP_TEXELS: u32 = 1024;
/// How much nearer the sun a point must be than the nearest caster to be lit, in the map's
/// depth (its 200 m span): 4 cm, so that a car's own faces do not shade themselves in stripes.
const SUN_DEPTH_BIAS: f32 = 0.0002;

/// Toward the sun (not normalised; the shader normalises it).
pub(crate) const LIGHT: [f32; 3] = [0.35, -0.45, 0.82];

/// A device and its queue: opened headless by [`Gpu::headless`], or a window's.
pub(crate) struct Gpu {
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    /// The adapter's name and backend, for reports.
    pub(crate) adapter: String,
}

/// The pipelines for one colour format, and their uniforms.
pub(crate) struct Pipelines {
    pipeline: wgpu::RenderPipeline,
    /// The scene with the sun's shadows and the ground's texture.
    detailed_pipeline: wgpu::RenderPipeline,
    /// The scene with the sun's shadows on untextured ground.
    sunlit_pipeline: wgpu::RenderPipeline,
    /// The cars' depth seen from the sun, and the pipeline and bind group that draw it.
    sun_map: wgpu::TextureView,
    sun_pipeline: wgpu::RenderPipeline,
    sun_bind_group: wgpu::BindGroup,
    shadow_pipeline: wgpu::RenderPipeline,
    sky_pipeline: wgpu::RenderPipeline,
    uniforms: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    blur_pipeline: wgpu::RenderPipeline,
    blur_layout: wgpu::BindGroupLayout,
    blur_uniforms: wgpu::Buffer,
    format: wgpu::TextureFormat,
}

/// The offscreen textures of the scene pass at one size: its colour (read by the blur pass)
/// and its motion.
pub(crate) struct SceneTargets {
    size: (u32, u32),
    colour: wgpu::TextureView,
    motion: wgpu::TextureView,
}

/// The textures and buffer a headless frame of one size needs.
struct Targets {
    size: (u32, u32),
    colour: wgpu::Texture,
    colour_view: wgpu::TextureView,
    scene: SceneTargets,
    readback: wgpu::Buffer,
    row: u32,
}

/// A depth buffer of one size, reused while the size stays.
pub(crate) struct Depth {
    size: (u32, u32),
    view: wgpu::TextureView,
}

/// What a frame draws: the camera, the buffers with their ranges, the shadows.
pub(crate) struct Draw<'a> {
    pub(crate) camera: &'a Camera,
    /// The camera's clip-from-world a frame before (its own for a still frame).
    pub(crate) previous_view_proj: nalgebra::Matrix4<f64>,
    /// The fraction of the frame interval that motion is blurred over (0: no blur).
    pub(crate) shutter: f64,
    /// The frame's size, pixels.
    pub(crate) size: (u32, u32),
    /// Whether the sky can be seen (not from above, where the plain covers everything).
    pub(crate) sky: bool,
    pub(crate) buffers: &'a [(&'a wgpu::Buffer, std::ops::Range<u32>)],
    pub(crate) shadows: Option<(&'a wgpu::Buffer, u32)>,
    /// The sun's shadow map: its clip-from-world and what casts into it (the cars' vertices).
    pub(crate) sun: Option<SunShadows<'a>>,
    /// Whether the ground is textured.
    pub(crate) surface_detail: bool,
    /// The most samples the motion blur takes along a trail.
    pub(crate) blur_samples: u8,
}

/// The cars seen from the sun, for their shadows.
pub(crate) struct SunShadows<'a> {
    /// The sun's clip-from-world ([`crate::camera::sun`]).
    pub(crate) view_proj: nalgebra::Matrix4<f64>,
    /// The vertices that cast shadows, and how many.
    pub(crate) casters: (&'a wgpu::Buffer, u32),
}

impl Gpu {
    /// Finds an adapter (a real GPU first, a software one otherwise) and opens a device.
    pub(crate) fn headless() -> Result<Self, RenderError> {
        // Vulkan first, GL (through EGL) where Vulkan is missing; `WGPU_BACKEND` (wgpu's own
        // variable, e.g. `gl` or `vulkan`) narrows the choice.
        let backends = std::env::var("WGPU_BACKEND")
            .map_or(wgpu::Backends::VULKAN | wgpu::Backends::GL, |names| {
                wgpu::Backends::from_comma_list(&names)
            });
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            ..Default::default()
        }))
        .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("carsim"),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Gpu {
            device,
            queue,
            adapter: format!("{} ({:?})", info.name, info.backend),
        })
    }

    /// Uploads vertices once (the static track).
    pub(crate) fn upload(&self, vertices: &[Vertex]) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("vertices"),
                contents: bytemuck::cast_slice(vertices),
                usage: wgpu::BufferUsages::VERTEX,
            })
    }
}

impl Pipelines {
    /// The scene's pipelines drawing into `format`, with the ground's texture uploaded
    /// through `queue`.
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
    ) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("carsim shader"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("uniforms"),
            size: std::mem::size_of::<Uniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("uniforms"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::VERTEX_FRAGMENT),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 3,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 4,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let (detail, detail_sampler) = ground_detail(device, queue);
        let sun_map = device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some("sun's shadow map"),
                size: wgpu::Extent3d {
                    width: SUN_MAP_TEXELS,
                    height: SUN_MAP_TEXELS,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
            .create_view(&Default::default());
        // Linear filtering of the comparisons: each pixel averages four texels' tests, a
        // shadow's edge a texel soft instead of stair-stepped.
        let sun_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("sun's shadow map"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("uniforms"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&sun_map),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&sun_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&detail),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&detail_sampler),
                },
            ],
        });
        // The sun's pass binds the uniforms alone: the map it draws into cannot be bound too.
        let sun_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("sun"),
            entries: &[uniform_entry(0, wgpu::ShaderStages::VERTEX)],
        });
        let sun_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("sun"),
            layout: &sun_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("carsim"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32x3, 2 => Float32x3, 3 => Float32x3, 4 => Float32
        ];
        // The scene is opaque; shadows are blended over it, tested against its depth but not
        // writing any, so the road under them still decides what is in front.
        let make_pipeline = |(vertex, fragment): (&str, &str),
                             blend: Option<wgpu::BlendState>,
                             write_depth: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(fragment),
                layout: Some(&pipeline_layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vertex),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(write_depth),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fragment),
                    compilation_options: Default::default(),
                    targets: &[
                        // Shadows darken the colour and leave the alpha (how far the ground
                        // under them moved) as it is.
                        Some(wgpu::ColorTargetState {
                            format,
                            blend,
                            write_mask: if write_depth {
                                wgpu::ColorWrites::ALL
                            } else {
                                wgpu::ColorWrites::COLOR
                            },
                        }),
                        // Shadows leave the motion of the ground under them.
                        Some(wgpu::ColorTargetState {
                            format: MOTION_FORMAT,
                            blend: None,
                            write_mask: if write_depth {
                                wgpu::ColorWrites::ALL
                            } else {
                                wgpu::ColorWrites::empty()
                            },
                        }),
                    ],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let pipeline = make_pipeline(("vs_main", "fs_main"), None, true);
        let detailed_pipeline = make_pipeline(("vs_detailed", "fs_detailed"), None, true);
        let sunlit_pipeline = make_pipeline(("vs_detailed", "fs_sunlit"), None, true);
        let sun_pipeline = sun_pipeline(device, &shader, &sun_layout, &attributes);
        let shadow_pipeline = make_pipeline(
            ("vs_main", "fs_shadow"),
            Some(wgpu::BlendState::ALPHA_BLENDING),
            false,
        );
        // The sky: drawn after the scene at the far plane, where nothing was drawn (the depth
        // still as cleared), so only the pixels that show it are shaded.
        let sky_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("sky"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_sky"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: Default::default(),
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(false),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_sky"),
                compilation_options: Default::default(),
                targets: &[
                    Some(wgpu::ColorTargetState {
                        format,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    }),
                    Some(wgpu::ColorTargetState {
                        format: MOTION_FORMAT,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    }),
                ],
            }),
            multiview_mask: None,
            cache: None,
        });
        let (blur_pipeline, blur_layout, blur_uniforms) = blur_pipeline(device, format);
        Pipelines {
            pipeline,
            detailed_pipeline,
            sunlit_pipeline,
            sun_map,
            sun_pipeline,
            sun_bind_group,
            shadow_pipeline,
            sky_pipeline,
            uniforms,
            bind_group,
            blur_pipeline,
            blur_layout,
            blur_uniforms,
            format,
        }
    }

    /// Blurs the scene pass's `scene` along its motion into `target` (`target_size` pixels,
    /// scaling the scene up where it is smaller).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn blur(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        scene: &SceneTargets,
        target: &wgpu::TextureView,
        target_size: (u32, u32),
        (shutter, samples): (f64, u8),
    ) {
        let per_pixel = |scene: u32, target: u32| scene as f32 / target.max(1) as f32;
        let uniforms = BlurUniforms {
            size: [scene.size.0 as f32, scene.size.1 as f32],
            shutter: shutter as f32,
            max_pixels: MAX_BLUR_PIXELS,
            scale: [
                per_pixel(scene.size.0, target_size.0),
                per_pixel(scene.size.1, target_size.1),
            ],
            most_samples: f32::from(samples.clamp(2, MOST_BLUR_SAMPLES)),
            padding: 0.0,
        };
        queue.write_buffer(&self.blur_uniforms, 0, bytemuck::bytes_of(&uniforms));
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blur"),
            layout: &self.blur_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&scene.colour),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&scene.motion),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: self.blur_uniforms.as_entire_binding(),
                },
            ],
        });
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("motion blur"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.blur_pipeline);
        pass.set_bind_group(0, &bind_group, &[]);
        pass.draw(0..3, 0..1);
    }

    /// Draws `draw` into `target` (`target_size` pixels): through the offscreen `scene` (and
    /// `depth`, both of the draw's size) and the blur pass when the shutter is open or the scene
    /// is drawn smaller than the target (the pass scales it up), straight into it otherwise.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn render(
        &self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        scene: &SceneTargets,
        target: &wgpu::TextureView,
        target_size: (u32, u32),
        depth: &wgpu::TextureView,
        draw: &Draw<'_>,
    ) {
        if draw.shutter > 0.0 || draw.size != target_size {
            self.encode(
                &gpu.queue,
                encoder,
                &scene.colour,
                &scene.motion,
                depth,
                draw,
            );
            self.blur(
                &gpu.device,
                &gpu.queue,
                encoder,
                scene,
                target,
                target_size,
                (draw.shutter, draw.blur_samples),
            );
        } else {
            self.encode(&gpu.queue, encoder, target, &scene.motion, depth, draw);
        }
    }

    /// Records the scene into `encoder`: the buffers, then the shadows blended over them,
    /// into `colour` (cleared to the sky) with `depth`.
    pub(crate) fn encode(
        &self,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        colour: &wgpu::TextureView,
        motion: &wgpu::TextureView,
        depth: &wgpu::TextureView,
        draw: &Draw<'_>,
    ) {
        let camera = draw.camera;
        let columns = |m: &nalgebra::Matrix4<f64>| {
            let m = m.cast::<f32>();
            let mut out = [[0.0f32; 4]; 4];
            for (c, col) in out.iter_mut().enumerate() {
                for (r, v) in col.iter_mut().enumerate() {
                    *v = m[(r, c)];
                }
            }
            out
        };
        let sky = colours::SKY;
        let uniforms = Uniforms {
            view_proj: columns(&camera.view_proj),
            previous_view_proj: columns(&draw.previous_view_proj),
            eye: [
                camera.eye.x as f32,
                camera.eye.y as f32,
                camera.eye.z as f32,
                1.0,
            ],
            light: [LIGHT[0], LIGHT[1], LIGHT[2], 0.0],
            fog: [sky[0], sky[1], sky[2], camera.fog as f32],
            screen: [
                draw.size.0 as f32,
                draw.size.1 as f32,
                draw.shutter as f32,
                0.0,
            ],
            inverse_view_proj: columns(
                &camera
                    .view_proj
                    .try_inverse()
                    .unwrap_or_else(nalgebra::Matrix4::identity),
            ),
            sun_view_proj: columns(
                &draw
                    .sun
                    .as_ref()
                    .map_or_else(nalgebra::Matrix4::identity, |s| s.view_proj),
            ),
            features: [
                if draw.sun.is_some() { 1.0 } else { 0.0 },
                SUN_DEPTH_BIAS,
                if draw.surface_detail { 1.0 } else { 0.0 },
                0.0,
            ],
        };
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&uniforms));
        if let Some(sun) = &draw.sun {
            self.draw_sun_map(encoder, sun);
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("scene"),
            color_attachments: &[
                Some(wgpu::RenderPassColorAttachment {
                    view: colour,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: sky[0] as f64,
                            g: sky[1] as f64,
                            b: sky[2] as f64,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                }),
                // The sky does not move with the camera's travel: no motion where nothing is.
                Some(wgpu::RenderPassColorAttachment {
                    view: motion,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                }),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_pipeline(match (draw.surface_detail, draw.sun.is_some()) {
            (true, _) => &self.detailed_pipeline,
            (false, true) => &self.sunlit_pipeline,
            (false, false) => &self.pipeline,
        });
        for (buffer, range) in draw.buffers {
            if !range.is_empty() {
                pass.set_vertex_buffer(0, buffer.slice(..));
                pass.draw(range.clone(), 0..1);
            }
        }
        if draw.sky {
            pass.set_pipeline(&self.sky_pipeline);
            pass.draw(0..3, 0..1);
        }
        if let Some((buffer, count)) = draw.shadows.filter(|s| s.1 > 0) {
            pass.set_pipeline(&self.shadow_pipeline);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..count, 0..1);
        }
    }
}

impl Pipelines {
    /// Draws the casters' depth seen from the sun into the shadow map.
    fn draw_sun_map(&self, encoder: &mut wgpu::CommandEncoder, sun: &SunShadows<'_>) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sun's shadow map"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.sun_map,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let (buffer, count) = sun.casters;
        if count > 0 {
            pass.set_pipeline(&self.sun_pipeline);
            pass.set_bind_group(0, &self.sun_bind_group, &[]);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..count, 0..1);
        }
    }
}

/// The ground's procedural texture (all its mipmaps) and the sampler that repeats it.
fn ground_detail(device: &wgpu::Device, queue: &wgpu::Queue) -> (wgpu::TextureView, wgpu::Sampler) {
    let levels = crate::ground_detail::levels();
    let side = crate::ground_detail::DETAIL_TEXELS;
    let texture = device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some("ground detail"),
            size: wgpu::Extent3d {
                width: side,
                height: side,
                depth_or_array_layers: 1,
            },
            mip_level_count: levels.len() as u32,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::MipMajor,
        &levels.concat(),
    );
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("ground detail"),
        address_mode_u: wgpu::AddressMode::Repeat,
        address_mode_v: wgpu::AddressMode::Repeat,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        // The nearest mipmap, not a blend of two: half the texel reads on a software
        // renderer, and the noise hides the step between levels.
        mipmap_filter: wgpu::MipmapFilterMode::Nearest,
        ..Default::default()
    });
    (texture.create_view(&Default::default()), sampler)
}

/// The depth-only pipeline that draws the casters into the sun's shadow map, with a depth
/// bias that grows with a face's slope to the sun (where a texel spans the most depth).
fn sun_pipeline(
    device: &wgpu::Device,
    shader: &wgpu::ShaderModule,
    layout: &wgpu::BindGroupLayout,
    attributes: &[wgpu::VertexAttribute],
) -> wgpu::RenderPipeline {
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("sun"),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("sun"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("vs_sun"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes,
            })],
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: wgpu::DepthBiasState {
                constant: 2,
                slope_scale: 2.0,
                clamp: 0.0,
            },
        }),
        multisample: Default::default(),
        fragment: None,
        multiview_mask: None,
        cache: None,
    })
}

/// A uniform buffer at `binding`, seen by the shader stages `visibility`.
fn uniform_entry(binding: u32, visibility: wgpu::ShaderStages) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The blur pass's pipeline drawing into `format`, its bind group layout and its uniforms.
fn blur_pipeline(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
) -> (wgpu::RenderPipeline, wgpu::BindGroupLayout, wgpu::Buffer) {
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("motion blur"),
        source: wgpu::ShaderSource::Wgsl(include_str!("blur.wgsl").into()),
    });
    let texture = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: false },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("motion blur"),
        entries: &[
            texture(0),
            texture(1),
            uniform_entry(2, wgpu::ShaderStages::FRAGMENT),
        ],
    });
    let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("motion blur"),
        size: std::mem::size_of::<BlurUniforms>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("motion blur"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("motion blur"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("vs_blur"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some("fs_blur"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    (pipeline, layout, uniforms)
}

impl SceneTargets {
    /// The scene pass's textures for frames of `size` in `format` (kept in `slot`, made anew
    /// when the size changes).
    pub(crate) fn view<'a>(
        slot: &'a mut Option<SceneTargets>,
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        size: (u32, u32),
    ) -> &'a SceneTargets {
        if slot.as_ref().is_none_or(|t| t.size != size) {
            *slot = Some(SceneTargets::new(device, format, size));
        }
        match slot {
            Some(targets) => targets,
            None => unreachable!("the slot was just filled"),
        }
    }

    fn new(device: &wgpu::Device, format: wgpu::TextureFormat, size: (u32, u32)) -> Self {
        let texture = |label, format| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size.0.max(1),
                        height: size.1.max(1),
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                        | wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        SceneTargets {
            size,
            colour: texture("scene", format),
            motion: texture("motion", MOTION_FORMAT),
        }
    }
}

impl Pipelines {
    /// The colour format it draws into.
    pub(crate) fn format(&self) -> wgpu::TextureFormat {
        self.format
    }
}

impl Depth {
    /// A depth buffer for frames of `size` (kept in `slot`, made anew when the size changes).
    pub(crate) fn view<'a>(
        slot: &'a mut Option<Depth>,
        device: &wgpu::Device,
        size: (u32, u32),
    ) -> &'a wgpu::TextureView {
        if slot.as_ref().is_none_or(|d| d.size != size) {
            let texture = device.create_texture(&wgpu::TextureDescriptor {
                label: Some("depth"),
                size: wgpu::Extent3d {
                    width: size.0.max(1),
                    height: size.1.max(1),
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: DEPTH_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            });
            *slot = Some(Depth {
                size,
                view: texture.create_view(&Default::default()),
            });
        }
        match slot {
            Some(depth) => &depth.view,
            None => unreachable!("the slot was just filled"),
        }
    }
}

/// A headless frame: the scene drawn into a texture and read back.
pub(crate) struct Headless {
    targets: std::cell::RefCell<Option<Targets>>,
    depth: std::cell::RefCell<Option<Depth>>,
    /// The scene's textures where it is drawn smaller than the frame.
    scaled_scene: std::cell::RefCell<Option<SceneTargets>>,
}

impl Headless {
    pub(crate) fn new() -> Self {
        Headless {
            targets: std::cell::RefCell::new(None),
            depth: std::cell::RefCell::new(None),
            scaled_scene: std::cell::RefCell::new(None),
        }
    }

    /// Draws and reads back a `width`×`height` image.
    pub(crate) fn render(
        &self,
        gpu: &Gpu,
        pipelines: &Pipelines,
        draw: &Draw<'_>,
        width: u32,
        height: u32,
    ) -> Result<RgbaImage, RenderError> {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let mut cache = self.targets.borrow_mut();
        if cache.as_ref().is_none_or(|t| t.size != (width, height)) {
            *cache = Some(targets(&gpu.device, width, height));
        }
        let Some(targets) = cache.as_ref() else {
            return Err(RenderError::Device("no render targets".to_owned()));
        };
        let mut depth = self.depth.borrow_mut();
        let depth_view = Depth::view(&mut depth, &gpu.device, draw.size);
        let mut scaled = self.scaled_scene.borrow_mut();
        let scene = if draw.size == (width, height) {
            &targets.scene
        } else {
            SceneTargets::view(&mut scaled, &gpu.device, COLOUR_FORMAT, draw.size)
        };
        let (readback, row) = (&targets.readback, targets.row);
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        pipelines.render(
            gpu,
            &mut encoder,
            scene,
            &targets.colour_view,
            (width, height),
            depth_view,
            draw,
        );
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &targets.colour,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row),
                    rows_per_image: Some(height),
                },
            },
            size,
        );
        gpu.queue.submit([encoder.finish()]);
        let (done, wait) = std::sync::mpsc::channel();
        readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = done.send(r);
        });
        gpu.device
            .poll(wgpu::PollType::Wait {
                submission_index: None,
                timeout: None,
            })
            .map_err(|e| RenderError::Device(e.to_string()))?;
        wait.recv()
            .map_err(|e| RenderError::Device(e.to_string()))?
            .map_err(|e| RenderError::Device(e.to_string()))?;
        let data = readback
            .get_mapped_range(..)
            .map_err(|e| RenderError::Device(e.to_string()))?;
        let mut image = RgbaImage::new(width, height);
        for y in 0..height as usize {
            let start = y * row as usize;
            let line = &data[start..start + width as usize * 4];
            image.as_flat_samples_mut().samples
                [y * width as usize * 4..(y + 1) * width as usize * 4]
                .copy_from_slice(line);
        }
        drop(data);
        readback.unmap();
        Ok(image)
    }
}

fn targets(device: &wgpu::Device, width: u32, height: u32) -> Targets {
    let colour = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("frame"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: COLOUR_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let row = (width * 4).div_ceil(256) * 256;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(row) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    Targets {
        size: (width, height),
        colour_view: colour.create_view(&Default::default()),
        colour,
        scene: SceneTargets::new(device, COLOUR_FORMAT, (width, height)),
        readback,
        row,
    }
}
