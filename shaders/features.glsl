// The switches of vkshade's shader variants ("each scene runs only the effects it calls for").
// build.rs compiles every stage once per useful combination, defining each WITH_* switch as 0 or
// 1 and the two numbers below; compiled without them, a shader gets every feature: the "uber
// shader" (--all-effects). The Rust side of these switches is src/shading/variant_key.rs.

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

// How many times the light loops run: 1, 2 or 4, a constant, so that the shader compiler can
// unroll the loop (much faster on a CPU rasterizer such as lavapipe; the lights past
// frame.light_count are skipped), or 0: frame.light_count times, for any number of lights.
#ifndef LIGHT_LOOP_LENGTH
#define LIGHT_LOOP_LENGTH 0
#endif
#if LIGHT_LOOP_LENGTH > 0
#define LIGHT_LOOP_BOUND LIGHT_LOOP_LENGTH
#else
#define LIGHT_LOOP_BOUND frame.light_count
#endif

// Which lights are directional. vkshade puts a scene's directional lights first; a variant for a
// scene with both kinds and an unrolled light loop knows how many lead (1 to 3), so that no light's
// kind is tested at run time (a CPU rasterizer runs both sides of such a test). 0: the shader
// tests light.kind.
#ifndef DIRECTIONAL_SLOTS
#define DIRECTIONAL_SLOTS 0
#endif
