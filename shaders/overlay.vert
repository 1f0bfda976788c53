#version 450
// Teaching overlay (wireframe, vertex dots): the prepared mesh's own vertex
// stream, drawn again over the shaded image with a line or point polygon
// mode. The position is transformed exactly as the shading pipelines do, so
// the lines lie on the rasterised triangles' edges.
// Overlays draw the shading's batches again, reading each instance's
// object from the storage buffer even for a batch of one.
#define INSTANCED
#define OBJECT_INDEX gl_InstanceIndex
#include "lighting.glsl"
#include "overlay.glsl"

layout(location = 0) in vec3 in_position;

void main() {
    gl_Position = scene.projection * (object.model_view * vec4(in_position, 1.0));
    // Read only when the polygon mode is POINT; lines ignore it.
    gl_PointSize = overlay.point_size;
}
