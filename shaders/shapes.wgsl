// Flat-coloured and textured 2D shapes for the replay renderer.
//
// Vertices are in world metres (x right, y up: the track's own frame);
// the camera maps its view rectangle onto clip space. Colours are
// straight-alpha RGBA, multiplied by the bound texture at the vertex's
// texture coordinate (the text atlas: white, alpha = glyph coverage, with
// a solid white block for flat shapes; or a moving view's track picture),
// and blended "over" in the target's space.

struct Camera {
    // Centre of the view, m.
    centre: vec2<f32>,
    // Half the view's width and height, m.
    half_extent: vec2<f32>,
};

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var picture: texture_2d<f32>;
@group(1) @binding(1) var picture_sampler: sampler;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) colour: vec4<f32>,
    @location(1) uv: vec2<f32>,
};

@vertex
fn vs_main(
    @location(0) position: vec2<f32>,
    @location(1) colour: vec4<f32>,
    @location(2) uv: vec2<f32>,
) -> VertexOut {
    var out: VertexOut;
    let ndc = (position - camera.centre) / camera.half_extent;
    out.clip = vec4<f32>(ndc, 0.0, 1.0);
    out.colour = colour;
    out.uv = uv;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return in.colour * textureSample(picture, picture_sampler, in.uv);
}
