#version 450
// Vertex-lit pipeline: picks the interpolated front or back colour.

// Set for flat shading. The three vertices of a flat triangle carry one
// colour already; reading the un-interpolated copy makes every pixel of the
// triangle bit-identical on any rasteriser.
layout(constant_id = 0) const bool FLAT_COLOUR = false;

layout(location = 0) in vec4 in_front;
layout(location = 1) in vec4 in_back;
layout(location = 2) flat in vec4 in_front_flat;
layout(location = 3) flat in vec4 in_back_flat;

layout(location = 0) out vec4 out_colour;

void main() {
    if (FLAT_COLOUR) {
        out_colour = gl_FrontFacing ? in_front_flat : in_back_flat;
    } else {
        out_colour = gl_FrontFacing ? in_front : in_back;
    }
}
