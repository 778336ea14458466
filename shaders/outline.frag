// The outline's colour, flat. (Its per-term images say "nothing here": alpha 0.)
#include "interface.glsl"

layout(location = 0) out vec4 out_color;

#ifdef VKSHADE_AOV
layout(location = 1) out vec4 out_position;
layout(location = 2) out vec4 out_normal;
layout(location = 3) out vec4 out_emission;
layout(location = 4) out vec4 out_ambient;
layout(location = 5) out vec4 out_diffuse;
layout(location = 6) out vec4 out_specular;
layout(location = 7) out vec4 out_cosines;
#endif

void main() {
    out_color = vec4(object.outline_color.rgb, 1.0);
#ifdef VKSHADE_AOV
    out_position = vec4(0.0);
    out_normal = vec4(0.0);
    out_emission = vec4(0.0);
    out_ambient = vec4(0.0);
    out_diffuse = vec4(0.0);
    out_specular = vec4(0.0);
    out_cosines = vec4(0.0);
#endif
}
