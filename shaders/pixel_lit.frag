#version 450
// Pixel-lit pipeline: the lighting equation per fragment on the
// interpolated, renormalised normal.
#include "lighting.glsl"

layout(location = 0) in vec3 in_eye_position;
layout(location = 1) in vec3 in_eye_normal;
layout(location = 2) in vec3 in_colour;

layout(location = 0) out vec4 out_colour;

void main() {
    vec3 n = normalize(in_eye_normal);
    if ((FLAGS & FLAG_TWO_SIDED) != 0u && !gl_FrontFacing) {
        out_colour = shade(in_eye_position, -n, tinted(object.back, in_colour));
    } else {
        out_colour = shade(in_eye_position, n, tinted(object.front, in_colour));
    }
}
