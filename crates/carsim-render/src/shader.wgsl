// One directional light, a constant ambient term, and exponential fog toward the sky colour.
// Each fragment also writes how far it moved on screen since the previous frame (in texture
// coordinates), for the motion blur.
struct Uniforms {
    view_proj: mat4x4<f32>,
    previous_view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light: vec4<f32>,
    fog: vec4<f32>, // rgb: fog colour, a: density per metre
    // xy: the frame's size in pixels; z: the motion blur's shutter (0: off).
    screen: vec4<f32>,
    // World from clip: the sky's rays.
    inverse_view_proj: mat4x4<f32>,
    // The sun's clip-from-world, for its shadow map.
    sun_view_proj: mat4x4<f32>,
    // x: 1 where the sun's shadow map was drawn this frame; y: its test's depth bias; z: 1
    // where the ground is textured (the pipeline drawing it is chosen by it).
    features: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;
// The cars' depth seen from the sun, and the sampler that compares against it.
@group(0) @binding(1) var sun_map: texture_depth_2d;
@group(0) @binding(2) var sun_test: sampler_comparison;
// The ground's procedural texture: red a fine grain, green blotches, both about 0.5 on
// average; repeated, with mipmaps.
@group(0) @binding(3) var detail: texture_2d<f32>;
@group(0) @binding(4) var detail_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec3<f32>,
    @location(3) previous: vec3<f32>,
    @location(4) surface: f32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) world: vec3<f32>,
    @location(3) now: vec4<f32>,
    @location(4) before: vec4<f32>,
};

// The scene with the sun's shadows and the ground's texture: a separate pair of entry points,
// because on a software renderer (llvmpipe) a shader that holds texture reads pays for them
// even where a branch skips them, and the plain scene must stay as cheap as it was.
struct DetailedOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) world: vec3<f32>,
    @location(3) now: vec4<f32>,
    @location(4) before: vec4<f32>,
    // Where it is in the sun's shadow map (an orthographic view: it interpolates linearly).
    @location(5) sun: vec3<f32>,
    // 0 untextured, 1 asphalt, 2 grass, 3 gravel (the same for a whole triangle).
    @location(6) @interpolate(flat) surface: f32,
};

// How far a trail can reach, pixels: the scene's alpha says how far each pixel moved, as a
// fraction of it, counted down from 1 (still) so that a frame drawn without blur is opaque.
const TRAIL_SCALE: f32 = 64.0;

struct FragmentOut {
    @location(0) colour: vec4<f32>,
    @location(1) motion: vec2<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    return project(v);
}

// A vertex to clip space, with what the fragments need: its colour, normal and place, and its
// clip position now and a frame before (the motion blur's).
fn project(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = u.view_proj * vec4<f32>(v.position, 1.0);
    out.colour = v.colour;
    out.normal = v.normal;
    out.world = v.position;
    out.now = out.clip;
    out.before = u.previous_view_proj * vec4<f32>(v.previous, 1.0);
    return out;
}

@vertex
fn vs_detailed(v: VertexIn) -> DetailedOut {
    let plain = project(v);
    var out: DetailedOut;
    out.clip = plain.clip;
    out.colour = plain.colour;
    out.normal = plain.normal;
    out.world = plain.world;
    out.now = plain.now;
    out.before = plain.before;
    out.sun = (u.sun_view_proj * vec4<f32>(v.position, 1.0)).xyz;
    out.surface = v.surface;
    return out;
}

// The cars' depth from the sun: the shadow map.
@vertex
fn vs_sun(v: VertexIn) -> @builtin(position) vec4<f32> {
    return u.sun_view_proj * vec4<f32>(v.position, 1.0);
}

// How much of the sun reaches a point: 0 in a car's shadow, 1 in the open or outside the map
// (the linear comparison sampler averages four texels' tests at a shadow's edge).
fn sunlit(p: vec3<f32>) -> f32 {
    if (u.features.x == 0.0) {
        return 1.0;
    }
    let uv = vec2<f32>(0.5 * p.x + 0.5, 0.5 - 0.5 * p.y);
    if (uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0 || p.z > 1.0) {
        return 1.0;
    }
    return textureSampleCompareLevel(sun_map, sun_test, uv, p.z - u.features.y);
}

// Screen motion since the previous frame, in texture coordinates (y down), from the clip
// position now and a frame before.
fn motion(now: vec4<f32>, before: vec4<f32>) -> vec2<f32> {
    if (before.w <= 0.0) {
        return vec2<f32>(0.0, 0.0); // it was behind the camera: no trail to draw
    }
    let d = now.xy / now.w - before.xy / before.w;
    return vec2<f32>(0.5 * d.x, -0.5 * d.y);
}

// Broad patches, tens of metres across, 0 to 1 (0.5 on average): two waves, each bent by
// another, so the pattern does not read as a grid. Worked out rather than sampled: on a
// software renderer a second texture fetch per pixel cost more than these few operations.
fn patches(p: vec2<f32>) -> f32 {
    let a = sin(0.19 * p.x + 1.7 * sin(0.11 * p.y));
    let b = sin(0.23 * p.y + 1.3 * sin(0.13 * p.x));
    return 0.5 + 0.25 * (a + b);
}

// The ground's texture as a factor on its colour, 1 on average: the asphalt's grain and
// patches, the grass's mottling in metres and tens of metres, the gravel's stones. `near`
// is the texture at 4 m a tile.
fn surface_detail(surface: f32, near: vec4<f32>, world: vec2<f32>) -> f32 {
    if (surface < 0.5) {
        return 1.0;
    }
    if (surface < 1.5) {
        return 0.525 + 0.4 * near.r + 0.25 * near.g + 0.3 * patches(world);
    }
    if (surface < 2.5) {
        return 0.45 + 0.3 * near.r + 0.3 * near.g + 0.5 * patches(world);
    }
    return 0.4 + 0.9 * near.r + 0.3 * near.g;
}

// A lit, fogged fragment and its motion: `sunlit` is the share of the sun reaching it,
// `detail` the ground's texture on its colour.
fn shade(v: VertexOut, sunlit: f32, detail: f32) -> FragmentOut {
    let n = normalize(v.normal);
    let diffuse = max(dot(n, normalize(u.light.xyz)), 0.0) * sunlit;
    var colour = v.colour * detail * (0.4 + 0.6 * diffuse);
    let fog = 1.0 - exp(-u.fog.a * distance(v.world, u.eye.xyz));
    colour = mix(colour, u.fog.rgb, clamp(fog, 0.0, 1.0));
    var out: FragmentOut;
    out.motion = motion(v.now, v.before);
    let moved = length(out.motion * u.screen.xy) * u.screen.z;
    out.colour = vec4<f32>(colour, 1.0 - clamp(moved / TRAIL_SCALE, 0.0, 1.0));
    return out;
}

@fragment
fn fs_main(v: VertexOut) -> FragmentOut {
    return shade(v, 1.0, 1.0);
}

// The plain part of a detailed vertex's output.
fn plain_of(v: DetailedOut) -> VertexOut {
    var plain: VertexOut;
    plain.clip = v.clip;
    plain.colour = v.colour;
    plain.normal = v.normal;
    plain.world = v.world;
    plain.now = v.now;
    plain.before = v.before;
    return plain;
}

// The sun's shadows and the ground's texture.
@fragment
fn fs_detailed(v: DetailedOut) -> FragmentOut {
    // Sampled in uniform control flow: the mipmap level comes from the neighbouring pixels.
    let near = textureSample(detail, detail_sampler, v.world.xy * 0.25);
    return shade(plain_of(v), sunlit(v.sun), surface_detail(v.surface, near, v.world.xy));
}

// The sun's shadows on untextured ground: without the texture's read, which a software
// renderer pays for even where it is skipped.
@fragment
fn fs_sunlit(v: DetailedOut) -> FragmentOut {
    return shade(plain_of(v), sunlit(v.sun), 1.0);
}

// The sky: one triangle over the whole frame at the far plane, drawn where nothing else was,
// its colour from the height of
// each pixel's ray: the fog's colour at the horizon (so the distance fades into it), a deeper
// blue toward the zenith, a little darker below the horizon. It does not move.
struct SkyOut {
    @builtin(position) clip: vec4<f32>,
    // The ray toward this pixel's point on the far plane; those points lie on a plane, so
    // they interpolate linearly, and a pixel only normalises.
    @location(0) ray: vec3<f32>,
};

@vertex
fn vs_sky(@builtin(vertex_index) k: u32) -> SkyOut {
    let x = f32((k << 1u) & 2u);
    let y = f32(k & 2u);
    let ndc = vec2<f32>(2.0 * x - 1.0, 1.0 - 2.0 * y);
    let far = u.inverse_view_proj * vec4<f32>(ndc, 1.0, 1.0);
    var out: SkyOut;
    out.clip = vec4<f32>(ndc, 1.0, 1.0);
    out.ray = far.xyz / far.w - u.eye.xyz;
    return out;
}

@fragment
fn fs_sky(v: SkyOut) -> FragmentOut {
    let ray = normalize(v.ray);
    let up = clamp(ray.z, -1.0, 1.0);
    let zenith = vec3<f32>(0.09, 0.24, 0.72);
    var colour = mix(u.fog.rgb, zenith, pow(max(up, 0.0), 0.5));
    if (up < 0.0) {
        colour = u.fog.rgb * (1.0 + 0.5 * up);
    }
    var out: FragmentOut;
    out.colour = vec4<f32>(colour, 1.0);
    out.motion = vec2<f32>(0.0, 0.0);
    return out;
}

// Blob shadows, skid marks and tyre smoke: the alpha the vertex carries in its colour's first
// channel, the grey in its second (0, black, for shadows and marks). Their
// motion is not written (the pipeline masks it): the ground's stays.
@fragment
fn fs_shadow(v: VertexOut) -> FragmentOut {
    var out: FragmentOut;
    out.colour = vec4<f32>(vec3<f32>(v.colour.y), v.colour.x);
    out.motion = vec2<f32>(0.0, 0.0);
    return out;
}
