//! The pixel probe: the lighting equation at one pixel, term by term, from the f64 reference
//! (`shading::reference`) at the pixel's own surface point, beside what the GPU computed there.
//!
//! The surface point is the one Phong shading lights at that pixel: the interpolated view-space
//! position and the interpolated, renormalized normal, read back from a float render with the
//! per-term images (AOVs) and every object Phong-shaded. For Phong objects the reference then
//! evaluates exactly what the GPU evaluated, so the terms sum to the GPU's pixel (within float
//! rounding, ~1e-6); for Gouraud, flat and toon objects the difference is what the method does
//! differently (shades interpolated from the vertices, one shade per triangle, hard steps).
//! The probe renders without MSAA, whose resolve would average several surfaces, and renders only
//! the probed pixel: a 1 × 1 tile of the image's own projection, whose pixel centre is exactly
//! where the full image's is (`scene::Region`), so that it costs a few milliseconds however
//! large the image.

use glam::DVec3;
use serde_json::{Value, json};

use super::ApiError;
use super::engine::Engine;
use crate::image::{FloatImage, Rendered};
use crate::render::{AovImages, Frame, RenderOptions, TargetFormat};
use crate::scene::{Region, Scene};
use crate::shading::{LightKind, Material, ShadingMethod, SpecularModel, ViewLight, reference};
use crate::user_shader::StageOverrides;

/// The terms at pixel (`x`, `y`) of `scene` (drawn with `stages` when a student's shader shades it).
pub fn probe(
    engine: &mut Engine,
    scene: &Scene,
    (x, y): (u32, u32),
    stages: Option<StageOverrides>,
) -> Result<Value, ApiError> {
    let (width, height) = (scene.image.width, scene.image.height);
    if x >= width || y >= height {
        return Err(ApiError::bad_request(format!(
            "x, y: ({x}, {y}) is outside the {width}x{height} image"
        )));
    }
    let mut scene = scene.clone();
    scene.image.msaa = 1;
    let with_terms = stages.is_none()
        && scene.objects.iter().all(|o| {
            matches!(
                o.shading,
                ShadingMethod::Phong | ShadingMethod::Gouraud | ShadingMethod::Toon
            )
        });
    let float = RenderOptions::new(TargetFormat::Float32);
    let pixel = Region {
        x,
        y,
        width: 1,
        height: 1,
        full_width: width,
        full_height: height,
    };
    let mut render = |scene: &Scene, options: RenderOptions| -> Result<Frame, ApiError> {
        engine.with_renderer(options.user_stages, |renderer| {
            let frame = renderer.prepare_region(scene, options, Some(pixel))?;
            renderer.draw(&frame)?;
            Ok(frame.read())
        })
    };
    let shown = render(
        &scene,
        RenderOptions {
            aovs: with_terms,
            user_stages: stages,
            ..float
        },
    )?;
    let shown_color = float_image(shown.color);
    let all_phong = scene
        .objects
        .iter()
        .all(|o| o.shading == ShadingMethod::Phong);
    // The surface point and normal Phong shading lights at each pixel.
    let (geometry, geometry_color) = match (&shown.aovs, stages) {
        (Some(aovs), None) if all_phong => (aovs.clone(), shown_color.clone()),
        _ => {
            let mut phong = scene.clone();
            phong.override_with(Some(ShadingMethod::Phong), None, None);
            let frame = render(
                &phong,
                RenderOptions {
                    aovs: true,
                    ..float
                },
            )?;
            let aovs = frame.aovs.expect("AOVs were asked for");
            (aovs, float_image(frame.color))
        }
    };
    // The 1 × 1 frame's only pixel.
    let at = |image: &FloatImage| image.at(0, 0);
    let gpu_color = rgb(at(&shown_color));
    let mut result = json!({
        "x": x,
        "y": y,
        "gpu": { "color": gpu_color.to_array() },
    });
    let position = at(&geometry.position);
    if position[3] == 0.0 {
        result["covered"] = json!(false);
        result["notes"] = json!([
            "no surface at this pixel: the background or an outline (the equation is not evaluated there)"
        ]);
        return Ok(result);
    }
    let p = rgb(position);
    let n = rgb(at(&geometry.normal));
    let index = at(&geometry.cosines)[2].round() as usize;
    let Some(object) = scene.objects.get(index) else {
        return Err(ApiError::internal(format!(
            "the object id image names object {index}, and the scene has {}",
            scene.objects.len()
        )));
    };
    let view = scene.camera.view();
    let lights: Vec<ViewLight> = scene.lights.iter().map(|l| l.to_view(&view)).collect();
    let v = if scene.camera.is_orthographic() {
        DVec3::Z
    } else {
        reference::view_vector(p)
    };
    // An OBJ part's material: the one whose equation gives the Phong render's value here.
    let phong_value = rgb(at(&geometry_color));
    let material = object
        .part_materials()
        .into_iter()
        .min_by(|a, b| {
            let error = |m: &Material| {
                let t = reference::phong_terms_seen_from(m, scene.ambient, &lights, p, n, v);
                (t.total() - phong_value).abs().max_element()
            };
            error(a).total_cmp(&error(b))
        })
        .unwrap_or(object.material);
    let terms = reference::phong_terms_seen_from(&material, scene.ambient, &lights, p, n, v);
    let per_light: Vec<Value> = lights
        .iter()
        .enumerate()
        .map(|(i, light)| light_terms(i, light, &material, p, n, v))
        .collect();
    let method = match stages {
        Some(s) => format!("your shader ({} pipeline)", s.method.name()),
        None => object.shading.name().to_string(),
    };
    let mut notes = vec![note(object.shading, stages.is_some())];
    if scene.image.msaa != 1 {
        notes.push("probed without MSAA".to_string());
    }
    notes.retain(|n| !n.is_empty());
    let sum = terms.total();
    result["covered"] = json!(true);
    result["object"] = json!({ "index": index, "name": object.name, "shading": method });
    result["material"] = material_json(&material);
    result["P"] = vec3(p);
    result["N"] = vec3(n);
    result["V"] = vec3(v);
    result["ambient_intensity"] = vec3(scene.ambient);
    result["lights"] = Value::Array(per_light);
    result["reference"] = json!({
        "emission": terms.emission.to_array(),
        "ambient": terms.ambient.to_array(),
        "diffuse": terms.diffuse.to_array(),
        "specular": terms.specular.to_array(),
        "sum": sum.to_array(),
    });
    result["difference"] = json!({ "color": (gpu_color - sum).to_array() });
    if let Some(aovs) = shown.aovs.as_ref().filter(|_| with_terms) {
        add_gpu_terms(&mut result, aovs, &terms);
    }
    if object.shading == ShadingMethod::Toon && stages.is_none() {
        result["toon"] = toon(&material, &lights, p, n, v);
    }
    result["notes"] = json!(notes);
    Ok(result)
}

/// The GPU's own terms at the pixel (from the render as shown), and their differences.
fn add_gpu_terms(result: &mut Value, aovs: &AovImages, terms: &reference::PhongTerms) {
    let term = |image: &FloatImage| rgb(image.at(0, 0));
    let cosines = aovs.cosines.at(0, 0);
    let gpu = [
        ("emission", term(&aovs.emission), terms.emission),
        ("ambient", term(&aovs.ambient), terms.ambient),
        ("diffuse", term(&aovs.diffuse), terms.diffuse),
        ("specular", term(&aovs.specular), terms.specular),
    ];
    for (name, value, reference) in gpu {
        result["gpu"][name] = json!(value.to_array());
        result["difference"][name] = json!((value - reference).to_array());
    }
    result["gpu"]["first_light"] = json!({
        "n_dot_l": cosines[0],
        "r_dot_v": cosines[1],
    });
}

/// One light's part of the equation at `p`: the vectors, cosines, attenuations and terms.
fn light_terms(
    index: usize,
    light: &ViewLight,
    material: &Material,
    p: DVec3,
    n: DVec3,
    v: DVec3,
) -> Value {
    let (l, distance) = reference::light_vector(light, p);
    let n_dot_l = n.dot(l);
    let lit = n_dot_l > 0.0;
    let f_rad = reference::radial_attenuation(light, distance);
    let f_ang = reference::angular_attenuation(light, l);
    let cosine = reference::specular_cosine(material, n, l, v);
    let diffuse = reference::diffuse_term(material, light.intensity, n_dot_l);
    let specular = reference::specular_term(material, light.intensity, n, l, v, n_dot_l);
    // What the sum adds: nothing where the surface faces away (N·L ≤ 0).
    let contribution = if lit {
        f_rad * f_ang * (diffuse + specular)
    } else {
        DVec3::ZERO
    };
    let mut terms = json!({
        "index": index,
        "kind": light.kind.name(),
        "intensity": light.intensity.to_array(),
        "L": vec3(l),
        "n_dot_l": n_dot_l,
        "lit": lit,
        "f_rad": f_rad,
        "f_ang": f_ang,
        "specular_model": match material.specular {
            SpecularModel::Phong => "phong",
            SpecularModel::Blinn => "blinn",
        },
        "kd_il_n_dot_l": diffuse.to_array(),
        "ks_il_cos_n": specular.to_array(),
        "contribution": contribution.to_array(),
    });
    if light.kind != LightKind::Directional {
        terms["distance"] = json!(distance);
        terms["attenuation"] = json!(light.attenuation.to_array());
    }
    match material.specular {
        SpecularModel::Phong => {
            terms["R"] = vec3(reference::reflect(-l, n));
            terms["r_dot_v"] = json!(cosine);
        }
        SpecularModel::Blinn => {
            let h = l + v;
            terms["H"] = vec3(if h.length() == 0.0 {
                DVec3::ZERO
            } else {
                h.normalize()
            });
            terms["n_dot_h"] = json!(cosine);
        }
    }
    terms
}

/// Toon shading's amounts at `p` and the tone they pick (`shaders/toon.frag`).
fn toon(material: &Material, lights: &[ViewLight], p: DVec3, n: DVec3, v: DVec3) -> Value {
    let luminance = |c: DVec3| c.dot(DVec3::new(0.2126, 0.7152, 0.0722));
    let (mut diffuse, mut highlight) = (0.0, 0.0);
    for light in lights {
        let (l, d) = reference::light_vector(light, p);
        let n_dot_l = n.dot(l);
        if n_dot_l <= 0.0 {
            continue;
        }
        let a = luminance(light.intensity)
            * reference::radial_attenuation(light, d)
            * reference::angular_attenuation(light, l);
        diffuse += a * n_dot_l;
        highlight += a * reference::specular_power(
            reference::specular_cosine(material, n, l, v),
            material.shininess,
        );
    }
    let t = &material.toon;
    let (tone, color) = if highlight > t.highlight_threshold {
        ("highlight", t.highlight)
    } else if diffuse > t.threshold {
        ("light", t.light)
    } else {
        ("dark", t.dark)
    };
    json!({
        "diffuse_amount": diffuse,
        "highlight_amount": highlight,
        "threshold": t.threshold,
        "highlight_threshold": t.highlight_threshold,
        "tone": tone,
        "color": color.to_array(),
    })
}

/// What the difference between the GPU and the reference means for a method.
fn note(method: ShadingMethod, user_shader: bool) -> String {
    if user_shader {
        return "your shader's value beside the reference at this pixel's point".to_string();
    }
    match method {
        ShadingMethod::Phong => String::new(),
        ShadingMethod::Gouraud => "gouraud: the GPU interpolates the shades of the triangle's \
             vertices; the reference evaluates the equation at this pixel's own point"
            .to_string(),
        ShadingMethod::VertexColors => "vertex-colors: the shades of the triangle's vertices, \
             interpolated; the reference evaluates the equation at this pixel's own point"
            .to_string(),
        ShadingMethod::Flat => "flat: the GPU lights each triangle once, at its centroid with \
             its face normal; the reference is at this pixel's point with the interpolated normal"
            .to_string(),
        ShadingMethod::Toon => "toon: the GPU shows one of three colours chosen by the amounts \
             below; the equation's terms are shown for comparison"
            .to_string(),
        ShadingMethod::Unlit => "unlit: k_d as a flat colour".to_string(),
    }
}

/// A material's values as the page shows them (and the probe reports them).
pub(super) fn material_json(m: &Material) -> Value {
    json!({
        "ka": m.ka.to_array(),
        "kd": m.kd.to_array(),
        "ks": m.ks.to_array(),
        "emission": m.emission.to_array(),
        "shininess": m.shininess,
        "specular": match m.specular {
            SpecularModel::Phong => "phong",
            SpecularModel::Blinn => "blinn",
        },
    })
}

fn vec3(v: DVec3) -> Value {
    json!(v.to_array())
}

fn rgb(p: [f32; 4]) -> DVec3 {
    DVec3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]))
}

fn float_image(color: Rendered) -> FloatImage {
    match color {
        Rendered::Float(image) => image,
        Rendered::Srgb8(_) => unreachable!("a float target reads back floats"),
    }
}
