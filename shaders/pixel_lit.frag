#version 450
// Pixel-lit pipeline: the lighting equation per fragment on the
// interpolated, renormalised normal.
// variants: VERTEX_COLOUR
#include "lighting.glsl"

layout(location = 0) in vec3 in_eye_position;
layout(location = 1) in vec3 in_eye_normal;
#ifdef VERTEX_COLOUR
layout(location = 2) in vec3 in_colour;
#endif

layout(location = 0) out vec4 out_colour;

void main() {
#ifdef VERTEX_COLOUR
    vec3 colour = in_colour;
#else
    vec3 colour = vec3(1.0);
#endif
    vec3 n = as_gl_normal(in_eye_normal);
    if ((FLAGS & FLAG_TWO_SIDED) != 0u && !gl_FrontFacing) {
        out_colour = shade(in_eye_position, -n, with_vertex_colour(object.back, colour));
    } else {
        out_colour = shade(in_eye_position, n, with_vertex_colour(object.front, colour));
    }
}
