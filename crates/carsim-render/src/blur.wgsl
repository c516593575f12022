// Motion blur: each pixel averages the scene along its own screen motion since the previous
// frame (the camera's and its object's), scaled by the shutter (the fraction of the frame
// interval the virtual shutter is open) and capped. A pixel that did not move is copied
// exactly (and one that moved under a pixel), so a still scene is unchanged. Where the scene
// was drawn smaller than the target (a lower render scale), the pass also scales it up, with a
// bilinear filter, into the full-size target the HUD is drawn on afterwards.
struct Blur {
    size: vec2<f32>,
    shutter: f32,
    max_pixels: f32,
    // The scene's pixels per pixel of the target (1 when they are the same size).
    scale: vec2<f32>,
    // The most samples along a trail (2 to 6): fewer on a slow machine.
    most_samples: f32,
    padding: f32,
};
@group(0) @binding(0) var scene: texture_2d<f32>;
@group(0) @binding(1) var motion: texture_2d<f32>;
@group(0) @binding(2) var<uniform> blur: Blur;

@vertex
fn vs_blur(@builtin(vertex_index) k: u32) -> @builtin(position) vec4<f32> {
    // One triangle that covers the screen.
    let x = f32((k << 1u) & 2u);
    let y = f32(k & 2u);
    return vec4<f32>(2.0 * x - 1.0, 1.0 - 2.0 * y, 0.0, 1.0);
}

fn texel(p: vec2<i32>) -> vec4<f32> {
    return textureLoad(scene, clamp(p, vec2<i32>(0, 0), vec2<i32>(blur.size) - vec2<i32>(1, 1)), 0);
}

// The scene at a point between its pixels' centres, weighing the four nearest.
fn bilinear(p: vec2<f32>) -> vec4<f32> {
    let q = p - vec2<f32>(0.5, 0.5);
    let base = floor(q);
    let f = q - base;
    let i = vec2<i32>(base);
    let top = mix(texel(i), texel(i + vec2<i32>(1, 0)), f.x);
    let bottom = mix(texel(i + vec2<i32>(0, 1)), texel(i + vec2<i32>(1, 1)), f.x);
    return mix(top, bottom, f.y);
}

@fragment
fn fs_blur(@builtin(position) target_at: vec4<f32>) -> @location(0) vec4<f32> {
    // Where this pixel of the target lies in the scene.
    let at = target_at.xy * blur.scale;
    let pixel = vec2<i32>(at);
    var centre = textureLoad(scene, pixel, 0);
    if (blur.scale.x != 1.0 || blur.scale.y != 1.0) {
        centre = bilinear(at);
    }
    var trail = textureLoad(motion, pixel, 0).xy * blur.size * blur.shutter;
    let length_px = length(trail);
    if (length_px < 1.0) {
        return centre;
    }
    if (length_px > blur.max_pixels) {
        trail = trail * (blur.max_pixels / length_px);
    }
    // A sample every 5 pixels or so, at most 6 (fewer at a lower quality): on a software
    // renderer the texture reads are most of the pass.
    let samples = i32(clamp(ceil(min(length_px, blur.max_pixels) / 5.0), 2.0, blur.most_samples));
    let last = vec2<i32>(blur.size) - vec2<i32>(1, 1);
    // The pixel itself, then samples from half the trail behind to half ahead of it. The
    // scene's alpha holds how far each pixel moved (1 − trail / 64 px): a sample that moved
    // much less than this pixel (the followed car, over the road flowing past) is left out,
    // so it does not bleed into its surroundings.
    let reach = 0.5 * min(length_px, 64.0) / 64.0;
    var sum = centre.rgb;
    var weight = 1.0;
    for (var k = 0; k < samples; k = k + 1) {
        let t = (f32(k) + 0.5) / f32(samples) - 0.5;
        let p = clamp(vec2<i32>(floor(at + trail * t)), vec2<i32>(0, 0), last);
        let sample = textureLoad(scene, p, 0);
        if (1.0 - sample.a >= reach - 0.01) {
            sum = sum + sample.rgb;
            weight = weight + 1.0;
        }
    }
    return vec4<f32>(sum / weight, 1.0);
}
