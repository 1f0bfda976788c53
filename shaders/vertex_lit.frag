#version 450
// Vertex-lit pipeline: the interpolated (or, for FLAT, the provoking
// vertex's) colour; under TWO_SIDED the back colour on back faces; under
// SEPARATE_SPECULAR the interpolated secondary colour added to it.
// variants: TWO_SIDED FLAT SEPARATE_SPECULAR
#include "lighting.glsl"

#ifdef FLAT
#define VARYING flat
#else
#define VARYING
#endif

layout(location = 0) VARYING in vec4 in_front;
#ifdef TWO_SIDED
layout(location = 1) VARYING in vec4 in_back;
#endif
#ifdef SEPARATE_SPECULAR
layout(location = 2) VARYING in vec3 in_front_secondary;
#ifdef TWO_SIDED
layout(location = 3) VARYING in vec3 in_back_secondary;
#endif
#endif

layout(location = 0) out vec4 out_colour;

void main() {
    vec4 primary = in_front;
    vec3 secondary = vec3(0.0);
#ifdef SEPARATE_SPECULAR
    secondary = in_front_secondary;
#endif
#ifdef TWO_SIDED
    if (!gl_FrontFacing) {
        primary = in_back;
#ifdef SEPARATE_SPECULAR
        secondary = in_back_secondary;
#endif
    }
#endif
    // A texture's GL_MODULATE would multiply `primary` here, before the sum
    // (see colour_sum in lighting.glsl).
    out_colour = colour_sum(primary, secondary);
}
