#version 450
// Teaching overlay: each light of the scene block the equation reads (eye
// space), drawn as lines made here from the vertex index, one instance per
// light. A positional light gets a ring and a cross of fixed pixel size on
// its position; a spot light also its cone: 8 lines from the light at the
// cutoff angle round the spot direction and a rim circle, where the axis
// reaches the plane through the scene's centre. A directional or point light
// gets an arrow from the scene's bounding sphere halfway to its centre,
// pointing the way its light travels. Segments a light's kind does not use are
// moved outside the clip volume, where they are clipped away.
// LIGHT_VERTICES in src/gpu/overlay.rs is twice the segment count below.

#include "overlay.glsl"
#define INSTANCED
#define OBJECT_INDEX overlay.object_index
#include "lighting.glsl"

const int RING = 12;
const int CROSS = 2;
const int GENERATORS = 8;
const int RIM = 24;
const int ARROW = 5;
const float PI = 3.14159265358979;
// GL allows a cutoff up to 90 degrees, a cone flattened into a plane; the
// drawing stops at 80 so that the rim stays at a finite distance.
const float WIDEST = 1.3962634;
const vec4 NOWHERE = vec4(2.0, 2.0, 0.5, 1.0);

// A unit vector perpendicular to `a`, in the eye's x-y plane where `a`
// allows: a cone whose axis lies across the view then has two of its lines
// at exactly the cutoff angle on screen.
vec3 perpendicular(vec3 a) {
    vec3 u = cross(a, vec3(0.0, 0.0, 1.0));
    return dot(u, u) > 1.0e-8 ? normalize(u) : vec3(1.0, 0.0, 0.0);
}

vec3 around(vec3 a, float phi) {
    vec3 u = perpendicular(a);
    vec3 v = cross(a, u);
    return cos(phi) * u + sin(phi) * v;
}

void main() {
    Light light = scene.lights[gl_InstanceIndex];
    int segment = gl_VertexIndex / 2;
    int end = gl_VertexIndex % 2;
    vec3 centre = overlay.centre_radius.xyz;
    float radius = max(overlay.centre_radius.w, 1.0e-3);
    bool positional = light.position.w != 0.0;
    // NOT_A_SPOT (src/gpu/uniforms.rs) is -2; a real cutoff's cosine is >= 0.
    bool spot = positional && light.spot_cos_cutoff > -1.5;
    vec3 p = positional ? light.position.xyz / light.position.w : vec3(0.0);

    if (segment < RING + CROSS) {
        if (!positional) {
            gl_Position = NOWHERE;
            return;
        }
        vec4 clip = scene.projection * vec4(p, 1.0);
        vec2 offset;
        if (segment < RING) {
            float angle = 2.0 * PI * float(segment + end) / float(RING);
            offset = vec2(cos(angle), sin(angle));
        } else {
            vec2 axis = segment == RING ? vec2(1.0, 0.0) : vec2(0.0, 1.0);
            offset = (end == 0 ? -1.6 : 1.6) * axis;
        }
        clip.xy += offset * overlay.marker_radius * overlay.pixel * clip.w;
        gl_Position = clip;
        return;
    }
    segment -= RING + CROSS;

    if (segment < GENERATORS + RIM) {
        if (!spot) {
            gl_Position = NOWHERE;
            return;
        }
        vec3 a = normalize(light.spot_direction);
        float reach = max(dot(centre - p, a), 0.5 * radius);
        float half_angle = min(acos(clamp(light.spot_cos_cutoff, 0.0, 1.0)), WIDEST);
        float rim = reach * tan(half_angle);
        vec3 q;
        if (segment < GENERATORS) {
            float phi = 2.0 * PI * float(segment) / float(GENERATORS);
            q = end == 0 ? p : p + reach * a + rim * around(a, phi);
        } else {
            float phi = 2.0 * PI * float(segment - GENERATORS + end) / float(RIM);
            q = p + reach * a + rim * around(a, phi);
        }
        gl_Position = scene.projection * vec4(q, 1.0);
        return;
    }
    segment -= GENERATORS + RIM;

    // Towards the light (for a positional light, from the scene's centre):
    // the arrow's tail is on the bounding sphere on the light's side, its
    // head halfway to the centre, and the head's four barbs point back
    // along it. Inside the sphere rather than beyond it: a framed scene
    // fills the image, so a light from the side would put an arrow outside
    // the sphere outside the image too. A point light often stands behind
    // the viewer or off the image (the default scene's does), and then the
    // arrow is all that shows where it is; a spot's cone shows its own way.
    vec3 towards = positional ? p - centre : light.position.xyz;
    if (spot || dot(towards, towards) == 0.0) {
        gl_Position = NOWHERE;
        return;
    }
    vec3 d = normalize(towards);
    vec3 tip = centre + 0.5 * radius * d;
    vec3 q;
    if (segment == 0) {
        q = end == 0 ? centre + radius * d : tip;
    } else {
        vec3 side = around(d, 0.5 * PI * float(segment - 1));
        q = end == 0 ? tip : tip + 0.15 * radius * (0.9 * d + 0.42 * side);
    }
    gl_Position = scene.projection * vec4(q, 1.0);
}
