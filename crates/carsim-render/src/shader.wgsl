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
};

@group(0) @binding(0) var<uniform> u: Uniforms;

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
    return out;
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
    let diffuse = max(dot(n, normalize(u.light.xyz)), 0.0);
    var colour = v.colour * (0.4 + 0.6 * diffuse);
    let fog = 1.0 - exp(-u.fog.a * distance(v.world, u.eye.xyz));
    colour = mix(colour, u.fog.rgb, clamp(fog, 0.0, 1.0));
    var out: FragmentOut;
    out.motion = motion(v);
    let moved = length(out.motion * u.screen.xy) * u.screen.z;
    out.colour = vec4<f32>(colour, 1.0 - clamp(moved / TRAIL_SCALE, 0.0, 1.0));
    return out;
}

// Blob shadows: black, with the alpha the vertex carries in its colour's first channel. Their
// motion is not written (the pipeline masks it): the ground's stays.
@fragment
fn fs_shadow(v: VertexOut) -> FragmentOut {
    var out: FragmentOut;
    out.colour = vec4<f32>(0.0, 0.0, 0.0, v.colour.x);
    out.motion = vec2<f32>(0.0, 0.0);
    return out;
}
