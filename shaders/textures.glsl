// The textures of an object, for the fragment stages of the lit pipelines
// (docs/textures.md): declared only by the variant that samples them, so an
// untextured pipeline has no descriptor in set TEXTURE_SET at all.
// Coordinates are always interpolated (never flat): GL's flat shading
// affects colours only, so a flat-shaded model shows its texture at full
// resolution. src/gpu/textures.rs uploads the images and makes the samplers.

#ifndef SHADELAB_TEXTURES_GLSL
#define SHADELAB_TEXTURES_GLSL

#include "lighting.glsl"

#ifdef BASE_TEXTURE
layout(set = TEXTURE_SET, binding = BINDING_BASE_COLOUR_TEXTURE) uniform sampler2D base_colour_texture;
#endif
#ifdef EMISSIVE_TEXTURE
layout(set = TEXTURE_SET, binding = BINDING_EMISSIVE_TEXTURE) uniform sampler2D emissive_texture;
#endif

// T: the base-colour texel at uv, or white (GL_MODULATE's identity)
// without a base-colour texture.
vec4 base_texel(vec2 uv) {
#ifdef BASE_TEXTURE
    return texture(base_colour_texture, uv);
#else
    return vec4(1.0);
#endif
}

// Ke * E: the emission `ke` scaled by the emissive texel at uv, or black
// without an emissive texture (Ke is then part of the primary colour).
vec3 emissive_term(vec3 ke, vec2 uv) {
#ifdef EMISSIVE_TEXTURE
    return ke * texture(emissive_texture, uv).rgb;
#else
    return vec3(0.0);
#endif
}

#endif
