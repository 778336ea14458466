// The switches of vkshade's shader variants ("each scene runs only the effects it calls for").
// build.rs compiles every stage once per useful combination, defining each switch as 0 or 1;
// compiled without them, a shader gets every feature: the "uber shader" (--all-effects).
// The Rust side of these switches is src/shading/feature_bits.rs.

#ifndef WITH_DIRECTIONAL
#define WITH_DIRECTIONAL 1    // directional lights
#endif
#ifndef WITH_POSITIONAL
#define WITH_POSITIONAL 1     // point and spot lights (a position, a distance)
#endif
#ifndef WITH_SPOT
#define WITH_SPOT 1           // spot lights' angular attenuation
#endif
#ifndef WITH_ATTENUATION
#define WITH_ATTENUATION 1    // radial attenuation other than 1 / (1 + 0 d + 0 d^2)
#endif
#ifndef WITH_PHONG_SPECULAR
#define WITH_PHONG_SPECULAR 1 // a specular term with R.V
#endif
#ifndef WITH_BLINN_SPECULAR
#define WITH_BLINN_SPECULAR 1 // a specular term with N.H
#endif
#ifndef WITH_EMISSION
#define WITH_EMISSION 1       // I_emit other than 0
#endif
#ifndef WITH_TWO_SIDED
#define WITH_TWO_SIDED 1      // two-sided lighting
#endif
