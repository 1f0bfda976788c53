#version 450
// Teaching overlay: the normals the shading used, as short lines. Drawn from
// the prepared mesh's own vertex buffer, read one element per instance
// (src/gpu/overlay.rs sets the bindings): a vertex and its normal for the
// smooth (indexed) meshes of Gouraud, Phong and GL_FLAT; with FACES, one
// triangle of an unwelded mesh (flat, interpolation), whose three corners
// all carry its face normal, drawn from its centroid. Vertex 0 of the line
// is the surface point, vertex 1 its tip.
// variants: FACES

#include "overlay.glsl"
#define INSTANCED
#define OBJECT_INDEX overlay.object_index
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec4 in_normal;
#ifdef FACES
layout(location = 2) in vec3 in_second;
layout(location = 3) in vec3 in_third;
#endif

// How far the line is pulled towards the viewer in normalised depth: a line
// is not depth-biased by Vulkan as a polygon is, and its foot lies on the
// surface, where it would lose half its pixels to the triangle's own depth.
// About a thousandth of a unit at the default camera's distance.
const float DEPTH_PULL = 2.0e-5;

void main() {
#ifdef FACES
    vec3 base = (in_position + in_second + in_third) / 3.0;
#else
    vec3 base = in_position;
#endif
    vec4 eye = object.model_view * vec4(base, 1.0);
    if (gl_VertexIndex == 1) {
        // The line shows the eye-space normal the equation is evaluated
        // with: the object-space normal through the inverse transpose
        // (normal_matrix), as GL transforms normals (OpenGL 2.1, section
        // 2.11.3). A line drawn in object space along the normal and moved
        // with the model-view matrix would be the normal transformed as a
        // direction instead: under a non-uniform scale it leans away from
        // the perpendicular of the drawn surface, and so would show a normal
        // the lighting never used. Its length scales with the object (the
        // cube root of the scale's volume), so a uniformly scaled object
        // looks the same as its unscaled mesh drawn nearer.
        vec3 n = mat3(object.normal_matrix) * in_normal.xyz;
        float scale = pow(abs(determinant(mat3(object.model_view))), 1.0 / 3.0);
        if (dot(n, n) > 0.0) {
            eye.xyz += overlay.normal_length * scale * normalize(n);
        }
    }
    gl_Position = scene.projection * eye;
    gl_Position.z -= DEPTH_PULL * gl_Position.w;
}
