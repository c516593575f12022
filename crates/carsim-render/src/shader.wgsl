// One directional light, a constant ambient term, and exponential fog toward the sky colour.
struct Uniforms {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light: vec4<f32>,
    fog: vec4<f32>, // rgb: fog colour, a: density per metre
};
@group(0) @binding(0) var<uniform> u: Uniforms;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) colour: vec3<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) world: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = u.view_proj * vec4<f32>(v.position, 1.0);
    out.colour = v.colour;
    out.normal = v.normal;
    out.world = v.position;
    return out;
}

@fragment
fn fs_main(v: VertexOut) -> @location(0) vec4<f32> {
    let n = normalize(v.normal);
    let diffuse = max(dot(n, normalize(u.light.xyz)), 0.0);
    var colour = v.colour * (0.4 + 0.6 * diffuse);
    let fog = 1.0 - exp(-u.fog.a * distance(v.world, u.eye.xyz));
    colour = mix(colour, u.fog.rgb, clamp(fog, 0.0, 1.0));
    return vec4<f32>(colour, 1.0);
}

// Blob shadows: black, with the alpha the vertex carries in its colour's first channel.
@fragment
fn fs_shadow(v: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(0.0, 0.0, 0.0, v.colour.x);
}
