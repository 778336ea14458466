//! Which pipeline each object is drawn with: the shader modules build.rs compiled, the one that
//! covers what an object needs (its [`VariantKey`]), and the key of the pipelines the renderer
//! keeps, with the stage files, vertex layout, culling and winding they stand for.

use crate::gpu::shaders::{CompiledShader, ShaderStage};
use crate::gpu::{Cull, FrontFace};
use crate::mesh::VertexLayout;
use crate::scene::{Object, Scene};
use crate::shading::ShadingMethod;
use crate::shading::features::{self, FrameLights, LightOrder, specular_effect};
use crate::shading::variant::{Effect, Effects, Relevance, VariantKey};
use crate::user_shader::StageOverrides;

use super::{RenderError, RenderOptions, TargetFormat};

/// A module build.rs compiled: the shader, the key it was compiled with (as its stage sees it:
/// [`VariantKey::restricted_to`] its relevance) and the parts of a key that change the stage.
#[derive(Clone, Copy, Debug)]
pub struct VariantModule {
    pub shader: CompiledShader,
    /// [`VariantKey::code`] of the key.
    pub key: u32,
    /// [`Relevance::code`] of the stage's relevance.
    pub relevant: u32,
}

impl VariantModule {
    pub fn key(&self) -> VariantKey {
        VariantKey::from_code(self.key)
    }

    pub fn relevance(&self) -> Relevance {
        Relevance::from_code(self.relevant)
    }
}

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// The module of `shaders/<name>` for `wanted`: the one compiled with `wanted` as the stage sees
/// it. Every key the scene analysis makes is compiled (a test holds it), so this is the
/// module; for any other key, the stage's uber module, which covers everything.
pub fn select(name: &str, wanted: VariantKey) -> Option<&'static VariantModule> {
    let mut modules = SHADERS.iter().filter(|m| m.shader.name == name);
    let first = modules.clone().next()?;
    let exact = wanted.restricted_to(first.relevance()).code();
    let uber = VariantKey::UBER.restricted_to(first.relevance()).code();
    modules
        .clone()
        .find(|m| m.key == exact)
        .or_else(|| modules.find(|m| m.key == uber))
}

/// The uber module of `shaders/<name>`: every effect compiled in.
pub fn find(name: &str) -> Option<&'static CompiledShader> {
    select(name, VariantKey::UBER).map(|m| &m.shader)
}

/// What an object needs: the union over the materials of its parts. Toon shading's highlight
/// needs the specular cosine whatever k_s is.
pub(crate) fn object_effects(scene: &Scene, object: &Object) -> Effects {
    object
        .part_materials()
        .iter()
        .fold(Effects::NONE, |all, material| {
            let mut needed = features::effects_of(&scene.lights, material, object.two_sided);
            if object.shading == ShadingMethod::Toon {
                needed = needed.union(specular_effect(material.specular));
            }
            all.union(needed)
        })
}

/// The order of the frame's lights under `options`: directional first, unless the per-term
/// images need the scene's order (their N·L image is of the scene's first light).
pub(crate) fn light_order(options: RenderOptions) -> LightOrder {
    if options.aovs {
        LightOrder::Scene
    } else {
        LightOrder::DirectionalFirst
    }
}

/// A pipeline as the renderer keeps it: which stages, and for which attachments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) struct PipelineKey {
    pub method: ShadingMethod,
    pub format: TargetFormat,
    pub aovs: bool,
    pub variant: VariantKey,
    /// Samples per pixel.
    pub samples: u32,
    /// Lit before the draw in a compute pass: Gouraud shading once per vertex, by
    /// `vertex_lighting.comp` (the draw then interpolates the shades like the vertex-colors
    /// pipeline), flat shading once per triangle, by `face_lighting.comp` (which writes the
    /// shade into the triangle's first vertex; the draw's flat varyings take it from there).
    pub prelit: bool,
    /// The silhouette outline pass (inverted hull) instead of the object's own shading.
    pub outline: bool,
    /// The outline's hull pushed before the draw, once per vertex, by `outline_push.comp`, and
    /// its triangles that can show chosen by `outline_cull.comp` (single-sampled images): the
    /// draw's vertex stage only passes the pushed vertices on.
    pub pushed: bool,
    pub cull: Cull,
    /// The object's transform mirrors it (negative determinant): its counter-clockwise triangles
    /// appear clockwise on screen, so clockwise is its front (for culling and `gl_FrontFacing`).
    pub mirrored: bool,
    /// A student's stages, when they replace this pipeline's.
    pub user: Option<StageOverrides>,
    /// Which of the frame's passes the pipeline draws.
    pub role: PipelineRole,
}

/// Which of a frame's passes a pipeline draws (render/per_pixel.rs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum PipelineRole {
    /// The object lit in its own draw (forward), or its outline.
    Forward,
    /// The object's surface written into the surface images, to be lit per pixel.
    Surface,
    /// The full-screen pass that lights one part's pixels from the surface images.
    Lighting,
}

/// The compute stage that lights Gouraud objects' vertices before the draw.
pub(crate) const PRELIGHT_SHADER: &str = "vertex_lighting.comp";
/// The compute stage that lights flat objects' triangles before the draw.
pub(crate) const FACE_LIGHTING_SHADER: &str = "face_lighting.comp";
/// The compute stage that pushes the outline's hull, once per vertex, before the draw.
pub(crate) const OUTLINE_PUSH_SHADER: &str = "outline_push.comp";
/// The compute stage that chooses the outline's triangles that can show.
pub(crate) const OUTLINE_CULL_SHADER: &str = "outline_cull.comp";
/// The compute stage that finds the farthest depth of each block of pixels, for the culling.
pub(crate) const OUTLINE_TILES_SHADER: &str = "outline_depth_tiles.comp";
/// The compute stage that packs them for the outline's draw.
pub(crate) const OUTLINE_PACK_SHADER: &str = "outline_pack.comp";

impl PipelineKey {
    /// The key of `object`'s own pipeline in a frame whose lights are `lights`.
    pub fn new(
        scene: &Scene,
        object: &Object,
        lights: &FrameLights,
        options: RenderOptions,
    ) -> PipelineKey {
        let user = options
            .user_stages
            .filter(|stages| stages.method == object.shading);
        // The per-term images come from the uber shaders only; a student's stage is compiled
        // with every switch on, so vkshade's other stage is the uber one too (the interface of
        // docs/shader-interface.md, every varying included).
        let variant = if options.all_effects || options.aovs || user.is_some() {
            VariantKey::UBER
        } else {
            lights.key(object_effects(scene, object))
        };
        PipelineKey {
            method: object.shading,
            format: options.format,
            aovs: options.aovs,
            variant,
            samples: scene.image.msaa,
            prelit: matches!(object.shading, ShadingMethod::Gouraud | ShadingMethod::Flat)
                && !options.aovs
                && !options.vertex_shader_lighting
                && user.is_none(),
            outline: false,
            pushed: false,
            cull: Cull::None,
            mirrored: object.transform.matrix().determinant() < 0.0,
            user,
            role: PipelineRole::Forward,
        }
    }

    /// The pipeline that writes the object's surface for the per-pixel lighting.
    pub fn surface(self) -> PipelineKey {
        PipelineKey {
            role: PipelineRole::Surface,
            ..self
        }
    }

    /// The full-screen pass that lights the object's pixels from the surface images (no faces
    /// to cull, no winding).
    pub fn lighting(self) -> PipelineKey {
        PipelineKey {
            role: PipelineRole::Lighting,
            cull: Cull::None,
            mirrored: false,
            ..self
        }
    }

    /// Whether the compute pass lights triangles, not vertices: flat shading lit before the
    /// draw.
    pub fn lights_faces(self) -> bool {
        self.prelit && self.method == ShadingMethod::Flat
    }

    pub fn with_cull(self, cull: Cull) -> PipelineKey {
        PipelineKey { cull, ..self }
    }

    /// The object's silhouette outline pass (`options`: whether its hull is pushed before the
    /// draw).
    pub fn outline(self, options: RenderOptions) -> PipelineKey {
        PipelineKey {
            outline: true,
            pushed: super::outline::is_culled(self.samples, options),
            prelit: false,
            ..self
        }
    }

    pub fn front_face(self) -> FrontFace {
        if self.mirrored {
            FrontFace::Clockwise
        } else {
            FrontFace::CounterClockwise
        }
    }

    /// The compute module that lights a prelit object's vertices (or triangles).
    pub fn prelight_module(self) -> Option<Result<&'static VariantModule, RenderError>> {
        let name = if self.method == ShadingMethod::Flat {
            FACE_LIGHTING_SHADER
        } else {
            PRELIGHT_SHADER
        };
        self.prelit
            .then(|| select(name, self.variant).ok_or(RenderError::MissingModule(name)))
    }

    /// The module that lights the object (the compute pass's, for a prelit one) and the
    /// fragment module.
    pub fn lighting_modules(
        self,
        object: &str,
    ) -> Result<(&'static CompiledShader, &'static CompiledShader), RenderError> {
        let (vertex, fragment) = self.modules(object)?;
        match self.prelight_module() {
            Some(compute) => Ok((&compute?.shader, fragment)),
            None => Ok((vertex, fragment)),
        }
    }

    /// Whether the variant is two-sided: vertex-lit pipelines then pass a back shade too.
    pub fn has_back_shades(self) -> bool {
        self.variant.effects.contains(Effect::TwoSided)
    }

    /// The compiled vertex and fragment modules of the pipeline: the smallest variants that
    /// cover the object's needs, or a student's stages in place of vkshade's.
    pub fn modules(
        self,
        object: &str,
    ) -> Result<(&'static CompiledShader, &'static CompiledShader), RenderError> {
        let (vert, frag) = self
            .stage_files()
            .ok_or_else(|| RenderError::AovUnsupported {
                object: object.to_string(),
                method: self.method,
            })?;
        let pick = |name: &'static str| {
            select(name, self.variant)
                .map(|m| &m.shader)
                .ok_or(RenderError::MissingModule(name))
        };
        let (mut vertex, mut fragment) = (pick(vert)?, pick(frag)?);
        if let Some(user) = self.user.filter(|_| !self.outline) {
            if self.aovs {
                return Err(RenderError::AovWithUserShader(object.to_string()));
            }
            if let Some(stage) = user.vertex {
                vertex = stage.0;
            }
            if let Some(stage) = user.fragment {
                fragment = stage.0;
            }
        }
        debug_assert!(
            vertex.stage == ShaderStage::Vertex && fragment.stage == ShaderStage::Fragment
        );
        Ok((vertex, fragment))
    }

    /// The stage files (`shaders/`) of the pipeline, or `None` for a combination that has none.
    fn stage_files(self) -> Option<(&'static str, &'static str)> {
        match (self.role, self.method, self.aovs) {
            (PipelineRole::Forward, ..) => {}
            (PipelineRole::Surface, ..) => return Some(("fragment_lit.vert", "surface.frag")),
            (PipelineRole::Lighting, ShadingMethod::Toon, false) => {
                return Some(("full_screen.vert", "per_pixel_toon.frag"));
            }
            (PipelineRole::Lighting, ShadingMethod::Toon, true) => {
                return Some(("full_screen.vert", "per_pixel_toon_aov.frag"));
            }
            (PipelineRole::Lighting, _, false) => {
                return Some(("full_screen.vert", "per_pixel_lit.frag"));
            }
            (PipelineRole::Lighting, _, true) => {
                return Some(("full_screen.vert", "per_pixel_lit_aov.frag"));
            }
        }
        if self.outline {
            return Some((
                if self.pushed {
                    "outline_pushed.vert"
                } else {
                    "outline.vert"
                },
                if self.aovs {
                    "outline_aov.frag"
                } else {
                    "outline.frag"
                },
            ));
        }
        Some(match (self.method, self.aovs) {
            (ShadingMethod::Gouraud, false) if self.prelit => {
                ("vertex_colors.vert", "vertex_lit.frag")
            }
            (ShadingMethod::Gouraud, false) => ("vertex_lit.vert", "vertex_lit.frag"),
            (ShadingMethod::Gouraud, true) => ("vertex_lit_aov.vert", "vertex_lit_aov.frag"),
            (ShadingMethod::Phong, false) => ("fragment_lit.vert", "fragment_lit.frag"),
            (ShadingMethod::Phong, true) => ("fragment_lit.vert", "fragment_lit_aov.frag"),
            (ShadingMethod::VertexColors, false) => ("vertex_colors.vert", "vertex_lit.frag"),
            (ShadingMethod::VertexColors, true) => return None,
            (ShadingMethod::Flat, false) if self.prelit => ("flat_faces.vert", "flat.frag"),
            (ShadingMethod::Flat, false) => ("flat.vert", "flat.frag"),
            (ShadingMethod::Flat, true) => return None,
            (ShadingMethod::Toon, false) => ("fragment_lit.vert", "toon.frag"),
            (ShadingMethod::Toon, true) => ("fragment_lit.vert", "toon_aov.frag"),
            (ShadingMethod::Unlit, false) => ("unlit.vert", "unlit.frag"),
            (ShadingMethod::Unlit, true) => return None,
        })
    }

    /// The vertex layout the pipeline's vertex shader reads (`docs/shader-interface.md`).
    pub fn vertex_layout(self) -> VertexLayout {
        if self.outline {
            return if self.pushed {
                VertexLayout::ClipPosition
            } else {
                VertexLayout::Outline
            };
        }
        if self.method == ShadingMethod::VertexColors || self.prelit {
            return VertexLayout::shaded(self.has_back_shades());
        }
        match self.method {
            ShadingMethod::Flat => VertexLayout::Flat,
            ShadingMethod::Unlit => VertexLayout::Position,
            _ => VertexLayout::PositionNormal,
        }
    }
}

/// The key of each object's own pipeline in `scene` under `options`.
fn object_keys(scene: &Scene, options: RenderOptions) -> Vec<PipelineKey> {
    let lights = FrameLights::new(&scene.lights, &scene.camera.view(), light_order(options));
    scene
        .objects
        .iter()
        .map(|object| PipelineKey::new(scene, object, &lights, options))
        .collect()
}

/// The vertex and fragment modules each object of `scene` gets under `options` (for a Gouraud
/// object lit in the compute pass, the compute module in place of the vertex one).
pub fn chosen_modules(
    scene: &Scene,
    options: RenderOptions,
) -> Result<Vec<(&'static CompiledShader, &'static CompiledShader)>, RenderError> {
    object_keys(scene, options)
        .into_iter()
        .zip(&scene.objects)
        .map(|(key, object)| key.lighting_modules(&object.name))
        .collect()
}

/// The variant key each object of `scene` gets under `options`.
pub fn chosen_keys(scene: &Scene, options: RenderOptions) -> Vec<VariantKey> {
    object_keys(scene, options)
        .into_iter()
        .map(|key| key.variant)
        .collect()
}

/// Why an object gets the uber shaders, in words, when it does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UberReason {
    /// The per-term images come from the uber shaders.
    PerTermImages,
    /// Asked for (`RenderOptions::all_effects`).
    AllEffects,
}

/// What the renderer will run for each object of `scene`, in words a student understands:
/// "ball: fragment-lit (Phong shading), 1 directional light, no attenuation, no spot,
/// specular: phong, no emission, one-sided; modules fragment_lit.vert […] + fragment_lit.frag
/// […]". With the uber shaders, the line ends with why.
pub fn explain(scene: &Scene, options: RenderOptions) -> Vec<String> {
    explain_with(scene, options, |reason| {
        match reason {
            UberReason::PerTermImages => "the uber shaders, for the per-term images",
            UberReason::AllEffects => "the uber shaders, as asked",
        }
        .to_string()
    })
}

/// [`explain`], with `uber` wording why an object gets the uber shaders (the command line names
/// the flag that asked for them).
pub fn explain_with(
    scene: &Scene,
    options: RenderOptions,
    uber: impl Fn(UberReason) -> String,
) -> Vec<String> {
    let lights = FrameLights::new(&scene.lights, &scene.camera.view(), light_order(options));
    let path = super::per_pixel::choose(scene, options);
    scene
        .objects
        .iter()
        .map(|object| {
            let key = PipelineKey::new(scene, object, &lights, options);
            let lit = match (&path, super::per_pixel::can_light_per_pixel(object, options)) {
                (_, false) => String::new(),
                (Ok((true, why)), true) => {
                    let lighting = key.lighting().stage_files().map_or("", |(_, f)| f);
                    format!(
                        ", lit once per pixel: {why} (its draw writes the surface, surface.frag, \
                         then full_screen.vert + {lighting} light each pixel)"
                    )
                }
                (Ok((false, why)), true) => format!(", lit in its draw: {why}"),
                (Err(e), true) => format!(", {e}"),
            };
            let pipeline = match object.shading {
                ShadingMethod::Phong => "fragment-lit (Phong shading)",
                ShadingMethod::Gouraud => "vertex-lit (Gouraud shading)",
                ShadingMethod::VertexColors => "vertex colours lit on the CPU",
                ShadingMethod::Flat => "flat (one shade per triangle, at its centroid)",
                ShadingMethod::Toon => "toon (two tones and a highlight)",
                ShadingMethod::Unlit => "unlit (k_d, no lighting)",
            };
            let code = |m: &CompiledShader| {
                select(m.name, key.variant).map_or(0, |module| module.key)
            };
            let modules = match (key.modules(&object.name), key.prelight_module()) {
                (Ok((v, f)), Some(Ok(c))) => format!(
                    "lit once per {} by {} [{:03x}] before the draw, then modules {} [{:03x}] + {} [{:03x}]",
                    if key.lights_faces() {
                        "triangle"
                    } else {
                        "vertex"
                    },
                    c.shader.name,
                    c.key,
                    v.name,
                    code(v),
                    f.name,
                    code(f)
                ),
                (Ok((v, f)), _) => format!(
                    "modules {} [{:03x}] + {} [{:03x}]",
                    v.name,
                    code(v),
                    f.name,
                    code(f)
                ),
                (Err(e), _) => e.to_string(),
            };
            let needed = lights.key(object_effects(scene, object));
            let why = if options.aovs {
                format!(" ({})", uber(UberReason::PerTermImages))
            } else if options.all_effects {
                format!(" ({})", uber(UberReason::AllEffects))
            } else {
                String::new()
            };
            let outline = match &object.outline {
                Some(o) if key.outline(options).pushed => format!(
                    ", with a {} px outline pass (its hull pushed by {OUTLINE_PUSH_SHADER}, the \
                     triangles that can show chosen by {OUTLINE_CULL_SHADER})",
                    o.width_px
                ),
                Some(o) => format!(", with a {} px outline pass", o.width_px),
                None => String::new(),
            };
            format!(
                "{}: {pipeline}{lit}{outline}, {}; {modules}{why}",
                object.name,
                features::describe(&needed, &scene.lights)
            )
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_compiled_key_has_its_module_and_the_uber_module_exists() {
        for name in [
            "fragment_lit.frag",
            "vertex_lit.vert",
            "flat.vert",
            PRELIGHT_SHADER,
            FACE_LIGHTING_SHADER,
            "flat_faces.vert",
        ] {
            let uber = select(name, VariantKey::UBER).expect(name);
            assert_eq!(uber.key(), VariantKey::UBER.restricted_to(uber.relevance()));
            for key in VariantKey::compiled() {
                let module = select(name, key).expect(name);
                assert_eq!(
                    module.key(),
                    key.restricted_to(module.relevance()),
                    "{name}: {key:?}"
                );
            }
        }
    }
}
