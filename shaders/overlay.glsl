// The overlays' push constants, mirrored by OverlayPush in
// src/gpu/overlay.rs. One block for every overlay shader, so that one
// pipeline layout serves them all.

#ifndef SHADELAB_OVERLAY_GLSL
#define SHADELAB_OVERLAY_GLSL

layout(push_constant) uniform OverlayBlock {
    vec4 colour;
    // The scene's bounding sphere in eye space: centre, radius.
    vec4 centre_radius;
    // One pixel in normalised device coordinates: (2 / width, 2 / height).
    vec2 pixel;
    float point_size;
    // The drawn object's normal length, in its object space.
    float normal_length;
    // The drawn object's block in the storage buffer.
    uint object_index;
    // The ring round a positional light, in pixels.
    float marker_radius;
} overlay;

#endif
