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
#ifndef WITH_2_LIGHTS
#define WITH_2_LIGHTS 1       // room for a second light
#endif
#ifndef WITH_4_LIGHTS
#define WITH_4_LIGHTS 1       // room for a third and fourth light
#endif
#ifndef WITH_16_LIGHTS
#define WITH_16_LIGHTS 1      // room for any number of lights, up to MAX_LIGHTS
#endif
#ifndef WITH_KIND_CHECK_LO
#define WITH_KIND_CHECK_LO 1  // with WITH_KIND_CHECK_HI: test each light's kind at run time
#endif
#ifndef WITH_KIND_CHECK_HI
#define WITH_KIND_CHECK_HI 1
#endif

// How many times the light loops run: frame.light_count itself, or, for a scene of at most 1, 2 or
// 4 lights, that number as a constant, so that the shader compiler can unroll the loop (much
// faster on a CPU rasterizer such as lavapipe; the lights past frame.light_count are skipped).
#if WITH_16_LIGHTS
#define LIGHT_LOOP_BOUND frame.light_count
#elif WITH_4_LIGHTS
#define LIGHT_LOOP_BOUND 4
#elif WITH_2_LIGHTS
#define LIGHT_LOOP_BOUND 2
#else
#define LIGHT_LOOP_BOUND 1
#endif

// Which lights are directional. vkshade puts a scene's directional lights first; a variant for a
// scene with both kinds and an unrolled light loop knows how many lead (1 to 3), so that no light's
// kind is tested at run time (a CPU rasterizer runs both sides of such a test). 0: the shader
// tests light.kind.
#if WITH_KIND_CHECK_LO && WITH_KIND_CHECK_HI
#define DIRECTIONAL_SLOTS 0
#else
#define DIRECTIONAL_SLOTS (3 - 2 * WITH_KIND_CHECK_HI - WITH_KIND_CHECK_LO)
#endif
