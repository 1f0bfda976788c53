#version 450
// Vertex-lit pipeline: the interpolated (or, for FLAT, the provoking
// vertex's) colour; under TWO_SIDED the back colour on back faces.
// variants: TWO_SIDED FLAT

#ifdef FLAT
#define VARYING flat
#else
#define VARYING
#endif

layout(location = 0) VARYING in vec4 in_front;
#ifdef TWO_SIDED
layout(location = 1) VARYING in vec4 in_back;
#endif

layout(location = 0) out vec4 out_colour;

void main() {
#ifdef TWO_SIDED
    out_colour = gl_FrontFacing ? in_front : in_back;
#else
    out_colour = in_front;
#endif
}
