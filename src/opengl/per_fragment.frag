#version 120
// OpenGL 2.1's lighting equation (section 2.14.1, equation 2.1) per
// fragment, written from the specification, reading GL's own built-in
// lighting state: the light positions and spot directions GL moved to eye
// space with the model-view matrix current at glLightfv time, the
// materials set with glMaterialfv, the light model. It shares no code with
// shadelab's shaders/lighting.glsl, which it exists to check.
//
// GL has no built-in state for what a program does not pass: how many
// lights are enabled, the viewer and two-side switches (GLSL 1.20 exposes
// only their effect on the fixed function), and the reflection-vector
// specular that the fixed function does not have. Those come as uniforms.

uniform int light_count;     // lights 0 .. light_count-1 are enabled
uniform bool local_viewer;   // GL_LIGHT_MODEL_LOCAL_VIEWER
uniform bool two_sided;      // GL_LIGHT_MODEL_TWO_SIDE
uniform bool phong_specular; // (r.v)^s instead of GL's (n.h)^s
// GL_LIGHT_MODEL_COLOR_CONTROL = GL_SEPARATE_SPECULAR_COLOR: the specular
// terms form the secondary colour, clamped on its own and added to the
// clamped primary (section 2.14.1 and the colour sum of 3.9).
uniform bool separate_specular;
// GL_NORMALIZE (0): the interpolated normal is made unit length again;
// otherwise it is used as interpolated, as the vertex stage left it.
uniform int normal_mode;

// Textures as the fixed function's units apply them (section 3.13):
// unit 0's base colour modulates the primary colour (GL_MODULATE), unit
// 1's texture (Ke * E, premultiplied on upload) is added (GL_ADD), then
// the secondary colour is summed (the colour sum of section 3.11).
uniform bool has_base;
uniform bool has_emissive;
uniform sampler2D base_texture;     // unit 0
uniform sampler2D emissive_texture; // unit 1

varying vec3 eye_position;
varying vec3 eye_normal;

// x^y with GL's conventions: the fixed function's 0^0 is 1 and a power of a
// non-positive base (clamped to 0 by the dot products' max) is 0.
float power_of(float x, float y) {
    if (y == 0.0) {
        return 1.0;
    }
    return x > 0.0 ? pow(x, y) : 0.0;
}

// The primary colour, clamped, returned; the secondary (clamped, black
// under GL_SINGLE_COLOR, where the specular terms are in the primary)
// written to `secondary_out`.
vec3 light_sum(vec3 V, vec3 n, gl_MaterialParameters m, vec4 scene_colour,
               out vec3 secondary_out) {
    // e_cm + a_cm * a_cs, as GL's own gl_*LightModelProduct.sceneColor.
    vec3 c = scene_colour.rgb;
    vec3 secondary = vec3(0.0);
    // VP_e: toward the eye (local viewer) or (0, 0, 1) (infinite viewer).
    vec3 to_eye = local_viewer ? normalize(-V) : vec3(0.0, 0.0, 1.0);
    for (int i = 0; i < gl_MaxLights; ++i) {
        if (i >= light_count) {
            break;
        }
        gl_LightSourceParameters light = gl_LightSource[i];
        vec3 VP;
        float attenuation = 1.0;
        if (light.position.w != 0.0) {
            // A positional light: the point P_pli / w (homogeneous positions
            // with w other than 1 included).
            vec3 P = light.position.xyz / light.position.w;
            float d = length(P - V);
            VP = (P - V) / d;
            attenuation = 1.0 / (light.constantAttenuation
                                 + light.linearAttenuation * d
                                 + light.quadraticAttenuation * d * d);
        } else {
            VP = normalize(light.position.xyz);
        }
        float spot = 1.0;
        if (light.spotCutoff != 180.0) {
            float cos_angle = dot(-VP, normalize(light.spotDirection));
            // Strict, as Mesa's fixed function decides it: a point exactly on
            // the cone (a 0-degree cone's own axis) is dark there, where GL
            // 2.1's text (spot_i for P_pli . s_dli >= cos c_rli) would light
            // it; tests/opengl_conformance.rs, spot_boundary, measures it.
            spot = cos_angle > light.spotCosCutoff
                ? power_of(cos_angle, light.spotExponent) : 0.0;
        }
        float n_dot_VP = max(dot(n, VP), 0.0);
        c += attenuation * spot * (m.ambient.rgb * light.ambient.rgb
                                   + n_dot_VP * m.diffuse.rgb * light.diffuse.rgb);
        // f_i: no specular where the surface faces away from the light.
        if (n_dot_VP != 0.0) {
            float base;
            if (phong_specular) {
                base = dot(reflect(-VP, n), to_eye);
            } else {
                base = dot(n, normalize(VP + to_eye));
            }
            secondary += attenuation * spot * power_of(max(base, 0.0), m.shininess)
                         * m.specular.rgb * light.specular.rgb;
        }
    }
    if (separate_specular) {
        secondary_out = clamp(secondary, 0.0, 1.0);
        return clamp(c, 0.0, 1.0);
    }
    secondary_out = vec3(0.0);
    return clamp(c + secondary, 0.0, 1.0);
}

void main() {
    vec3 n = normal_mode == 0 ? normalize(eye_normal) : eye_normal;
    vec3 primary;
    vec3 secondary;
    float alpha;
    if (two_sided && !gl_FrontFacing) {
        primary = light_sum(eye_position, -n, gl_BackMaterial,
                            gl_BackLightModelProduct.sceneColor, secondary);
        alpha = gl_BackMaterial.diffuse.a;
    } else {
        primary = light_sum(eye_position, n, gl_FrontMaterial,
                            gl_FrontLightModelProduct.sceneColor, secondary);
        alpha = gl_FrontMaterial.diffuse.a;
    }
    vec4 colour = vec4(primary, clamp(alpha, 0.0, 1.0));
    if (has_base) {
        colour *= texture2D(base_texture, gl_TexCoord[0].st);
    }
    if (has_emissive) {
        colour.rgb = clamp(colour.rgb + texture2D(emissive_texture, gl_TexCoord[1].st).rgb,
                           0.0, 1.0);
    }
    gl_FragColor = vec4(clamp(colour.rgb + secondary, 0.0, 1.0), colour.a);
}
