#version 120
// The vertex half of the per-fragment reference: GL's own transforms
// (ftransform() is invariant with the fixed function, so coverage and depth
// are those of the fixed-function draws), eye-space position and normal
// handed to the rasteriser. Not compiled for Vulkan: src/opengl/ gives it
// to OpenGL as it is.

// GL_NORMALIZE (0), GL_RESCALE_NORMAL (1) or neither (2).
uniform int normal_mode;

varying vec3 eye_position;
varying vec3 eye_normal;

void main() {
    vec4 eye = gl_ModelViewMatrix * gl_Vertex;
    eye_position = eye.xyz / eye.w;
    // GL_NORMALIZE: the transformed normal made unit length per vertex (the
    // fragment shader normalises the interpolated one again);
    // GL_RESCALE_NORMAL: scaled by GL's own gl_NormalScale; neither: as GL
    // transformed it.
    vec3 n = gl_NormalMatrix * gl_Normal;
    if (normal_mode == 0) {
        n = normalize(n);
    } else if (normal_mode == 1) {
        n *= gl_NormalScale;
    }
    eye_normal = n;
    gl_FrontColor = gl_Color;
    // The texture coordinates as the fixed function hands them on: each
    // unit's coordinate array through that unit's texture matrix.
    gl_TexCoord[0] = gl_TextureMatrix[0] * gl_MultiTexCoord0;
    gl_TexCoord[1] = gl_TextureMatrix[1] * gl_MultiTexCoord1;
    gl_Position = ftransform();
}
