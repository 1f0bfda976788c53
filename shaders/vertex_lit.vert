#version 450
// Vertex-lit pipeline (flat, interpolation, gouraud): the equation runs here,
// once per vertex, and the rasteriser interpolates the clamped colours.
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
// Where the equation is evaluated: the vertex itself, or for flat shading
// the centroid of its triangle (all three vertices then get one colour).
layout(location = 2) in vec3 in_lit_at;
// Vertex colour: a factor on Kd and Ka (the triangle's mean for flat shading).
layout(location = 3) in vec3 in_colour;

// Front and back colours, both computed because the facing of the triangle
// is only known after rasterisation (GL's two-sided lighting does the same).
layout(location = 0) out vec4 out_front;
layout(location = 1) out vec4 out_back;
layout(location = 2) flat out vec4 out_front_flat;
layout(location = 3) flat out vec4 out_back_flat;

void main() {
    gl_Position = scene.projection * (object.model_view * vec4(in_position, 1.0));
    vec3 p = (object.model_view * vec4(in_lit_at, 1.0)).xyz;
    vec3 n = normalize(mat3(object.normal_matrix) * in_normal);
    vec4 front = shade(p, n, tinted(object.front, in_colour));
    vec4 back = (FLAGS & FLAG_TWO_SIDED) != 0u
        ? shade(p, -n, tinted(object.back, in_colour))
        : front;
    out_front = front;
    out_back = back;
    out_front_flat = front;
    out_back_flat = back;
}
