#version 450
// One flat colour for every overlay; POINTS rounds the square point sprites
// into dots.
// variants: POINTS

#include "overlay.glsl"

layout(location = 0) out vec4 out_colour;

void main() {
#ifdef POINTS
    vec2 d = gl_PointCoord - vec2(0.5);
    if (dot(d, d) > 0.25) {
        discard;
    }
#endif
    out_colour = overlay.colour;
}
