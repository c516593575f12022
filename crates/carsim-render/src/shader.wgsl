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
    // x: 1 where the shadow map was drawn this frame; y: its test's depth bias.
    sun: vec4<f32>,
};

@group(0) @binding(0) var<uniform> u: Uniforms;
// The cars' depth seen from the sun, and the sampler that compares against it.
@group(0) @binding(1) var sun_map: texture_depth_2d;
@group(0) @binding(2) var sun_test: sampler_comparison;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec3<f32>,
    @location(3) previous: vec3<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) world: vec3<f32>,
    @location(3) now: vec4<f32>,
    @location(4) before: vec4<f32>,
    // Where it is in the sun's shadow map (an orthographic view: it interpolates linearly).
    @location(5) sun: vec3<f32>,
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
    var out: VertexOut;
    out.clip = u.view_proj * vec4<f32>(v.position, 1.0);
    out.colour = v.colour;
    out.normal = v.normal;
    out.world = v.position;
    out.now = out.clip;
    out.before = u.previous_view_proj * vec4<f32>(v.previous, 1.0);
    out.sun = (u.sun_view_proj * vec4<f32>(v.position, 1.0)).xyz;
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
    if (u.sun.x == 0.0) {
        return 1.0;
    }
    let uv = vec2<f32>(0.5 * p.x + 0.5, 0.5 - 0.5 * p.y);
    if (uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0 || p.z > 1.0) {
        return 1.0;
    }
    return textureSampleCompareLevel(sun_map, sun_test, uv, p.z - u.sun.y);
}

// Screen motion since the previous frame, in texture coordinates (y down).
fn motion(v: VertexOut) -> vec2<f32> {
    if (v.before.w <= 0.0) {
        return vec2<f32>(0.0, 0.0); // it was behind the camera: no trail to draw
    }
    let d = v.now.xy / v.now.w - v.before.xy / v.before.w;
    return vec2<f32>(0.5 * d.x, -0.5 * d.y);
}

@fragment
fn fs_main(v: VertexOut) -> FragmentOut {
    let n = normalize(v.normal);
    let diffuse = max(dot(n, normalize(u.light.xyz)), 0.0) * sunlit(v.sun);
    var colour = v.colour * (0.4 + 0.6 * diffuse);
    let fog = 1.0 - exp(-u.fog.a * distance(v.world, u.eye.xyz));
    colour = mix(colour, u.fog.rgb, clamp(fog, 0.0, 1.0));
    var out: FragmentOut;
    out.motion = motion(v);
    let moved = length(out.motion * u.screen.xy) * u.screen.z;
    out.colour = vec4<f32>(colour, 1.0 - clamp(moved / TRAIL_SCALE, 0.0, 1.0));
    return out;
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
