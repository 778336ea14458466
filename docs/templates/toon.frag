// The toon exercise: toon shading in the fragment stage. Start here.
//
//   vkshade render scenes/toon.toml -o mine.png --frag my.frag
//   vkshade grade --exercise toon --frag my.frag
//
// The notes' "Simple Non-Photorealistic Rendering": "only two colors for diffuse, one color for
// highlights" (docs/toon.md). The lighting is measured as for Phong shading, then thresholded into
// hard steps instead of being used as a colour. With lum(I_l) the light's luminance, one number
// (luminance() below), and f_rad f_ang its attenuation, summed over the lights where N·L > 0:
//
//   diffuse amount   d = sum_l f_rad f_ang lum(I_l) N·L
//   highlight amount h = sum_l f_rad f_ang lum(I_l) (R·V)^n   ((N·H)^n for a Blinn material)
//   colour = material.toon_highlight  if h > material.toon_thresholds.y
//            material.toon_light      else if d > material.toon_thresholds.x
//            material.toon_dark       otherwise
//
// The light vector and the attenuation are written for you; the amounts and the steps are yours.
// docs/exercises.md, section "Toon shading", says how this is graded (against shaders/toon.frag).
#include "interface.glsl"

layout(location = 0) in vec3 v_position; // view space
layout(location = 1) in vec3 v_normal;   // view space, interpolated: not unit length

layout(location = 0) out vec4 out_color;

// Rec. 709 luminance: how much light I is, as one number.
float luminance(vec3 I) {
    return dot(I, vec3(0.2126, 0.7152, 0.0722));
}

// c^n, with 0^0 = 1 (pow(0, 0) is undefined in GLSL) and a negative c counted as 0.
float power(float c, float n) {
    if (n == 0.0) {
        return 1.0;
    }
    return pow(max(c, 0.0), n);
}

void main() {
    vec3 P = v_position;
    vec3 N = normalize(v_normal);
    vec3 V = normalize(-P);
    if (object.two_sided != 0 && !gl_FrontFacing) {
        N = -N;
    }
    float diffuse_amount = 0.0;
    float highlight_amount = 0.0;
    for (int l = 0; l < frame.light_count; l++) {
        Light light = frame.lights[l];
        vec3 L;
        float d = 0.0;
        if (light.kind == LIGHT_DIRECTIONAL) {
            L = -light.direction.xyz;
        } else {
            vec3 to_light = light.position.xyz - P;
            d = length(to_light);
            L = to_light / d;
        }
        float attenuation = 1.0; // f_rad f_ang
        if (light.kind != LIGHT_DIRECTIONAL) {
            vec3 clq = light.attenuation.xyz;
            attenuation *= 1.0 / (clq.x + clq.y * d + clq.z * d * d);
        }
        if (light.kind == LIGHT_SPOT) {
            float cos_angle = dot(-L, light.direction.xyz);
            float f_ang = 0.0;
            if (cos_angle >= light.spot.x) {
                float edge = 1.0;
                if (light.spot.y > light.spot.x) {
                    edge = clamp((cos_angle - light.spot.x) / (light.spot.y - light.spot.x), 0.0, 1.0);
                }
                f_ang = power(cos_angle, light.spot.z) * edge;
            }
            attenuation *= f_ang;
        }
        // TODO: add this light's share to diffuse_amount and highlight_amount (see above).
    }
    // TODO: the steps: the highlight colour, the light tone or the dark tone.
    out_color = vec4(material.toon_dark.rgb, 1.0);
}
