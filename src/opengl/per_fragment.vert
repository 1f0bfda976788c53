#version 120
// The vertex half of the per-fragment reference: GL's own transforms
// (ftransform() is invariant with the fixed function, so coverage and depth
// are those of the fixed-function draws), eye-space position and normal
// handed to the rasteriser. Not compiled for Vulkan: src/opengl/ gives it
// to OpenGL as it is.

varying vec3 eye_position;
varying vec3 eye_normal;

void main() {
    vec4 eye = gl_ModelViewMatrix * gl_Vertex;
    eye_position = eye.xyz / eye.w;
    // GL_NORMALIZE: the transformed normal made unit length per vertex; the
    // fragment shader normalises the interpolated one again.
    eye_normal = normalize(gl_NormalMatrix * gl_Normal);
    gl_FrontColor = gl_Color;
    gl_Position = ftransform();
}
