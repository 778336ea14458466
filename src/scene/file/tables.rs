//! Each table of a scene file checked into its scene value: `[shaders]`, `[camera]`, the lights,
//! an object's mesh, normals, outline, transform and material.

use std::ops::Range;
use std::path::Path;

use glam::DVec3;
use toml::Spanned;

use super::{
    CameraFile, LightFile, Locator, MaterialFile, MeshFile, NormalsFile, ObjectFile, OutlineFile,
    ProjectionFile, ShadersFile, TransformFile, color, vec3,
};
use crate::mesh::{NormalMode, NormalOptions};
use crate::scene::{
    Camera, MeshSource, Normals, Outline, Projection, SceneError, ShaderFiles, Transform, limits,
};
use crate::shading::{Light, LightKind, Material, Preset, ShadingMethod, SpecularModel, Toon};

/// `[shaders]`: paths relative to the scene's folder; at least one stage.
pub(super) fn parse_shaders(
    file: &Spanned<ShadersFile>,
    at: &Locator,
) -> Result<ShaderFiles, SceneError> {
    let shaders = file.get_ref();
    if shaders.frag.is_none() && shaders.vert.is_none() {
        return Err(at.error(
            Some(file.span()),
            "[shaders] names no stage: give frag = \"FILE.frag\" and/or vert = \"FILE.vert\"",
        ));
    }
    let base = at.file.parent().unwrap_or(Path::new(""));
    let pipeline = match &shaders.pipeline {
        None => None,
        Some(name) => Some(match name.get_ref().as_str() {
            "phong" => ShadingMethod::Phong,
            "gouraud" => ShadingMethod::Gouraud,
            other => {
                return Err(at.error(
                    Some(name.span()),
                    format!(
                        "pipeline must be \"phong\" or \"gouraud\" (the pipelines whose stages a shader may replace), not \"{other}\""
                    ),
                ));
            }
        }),
    };
    Ok(ShaderFiles {
        vertex: shaders.vert.as_ref().map(|p| base.join(p)),
        fragment: shaders.frag.as_ref().map(|p| base.join(p)),
        pipeline,
    })
}

pub(super) fn parse_camera(file: &CameraFile, at: &Locator) -> Result<Camera, SceneError> {
    let defaults = Camera::default();
    let camera = Camera {
        eye: file.eye.map_or(defaults.eye, vec3),
        target: file.target.map_or(defaults.target, vec3),
        up: file.up.map_or(defaults.up, vec3),
        fov_y_deg: file
            .fov_y_deg
            .as_ref()
            .map_or(defaults.fov_y_deg, |f| f.get_ref().0),
        near: file.near.as_ref().map_or(defaults.near, |n| n.get_ref().0),
        far: file.far.as_ref().map_or(defaults.far, |f| f.get_ref().0),
        projection: match file.projection {
            Some(ProjectionFile::Orthographic) => Projection::Orthographic {
                height: file.ortho_height.as_ref().map_or(2.0, |h| h.get_ref().0),
            },
            Some(ProjectionFile::Perspective) | None => {
                if let Some(h) = &file.ortho_height {
                    return Err(at.error(
                        Some(h.span()),
                        "ortho_height needs projection = \"orthographic\"",
                    ));
                }
                Projection::Perspective
            }
        },
    };
    if let Some(fov) = &file.fov_y_deg
        && !(fov.get_ref().0 > 0.0 && fov.get_ref().0 < 180.0)
    {
        return Err(at.error(
            Some(fov.span()),
            "fov_y_deg must be between 0 and 180 degrees",
        ));
    }
    // far > near, eye ≠ target, up, near / far and the magnification: `limits::check`.
    Ok(camera)
}

pub(super) fn parse_light(file: &LightFile, at: &Locator) -> Result<Light, SceneError> {
    let kind = *file.kind.get_ref();
    let name = kind.name();
    let kind_span = Some(file.kind.span());
    let mut light = Light::new(kind);
    if let Some(intensity) = file.intensity {
        light.intensity = color(intensity);
    }
    let refuse = |present: bool, span: Option<Range<usize>>, key: &str| -> Result<(), SceneError> {
        if present {
            Err(at.error(span, format!("a {name} light has no `{key}`")))
        } else {
            Ok(())
        }
    };

    let needs_position = kind != LightKind::Directional;
    let needs_direction = kind != LightKind::Point;
    match &file.position {
        Some(p) if needs_position => light.position = vec3(*p.get_ref()),
        Some(p) => refuse(true, Some(p.span()), "position")?,
        None if needs_position => {
            return Err(at.error(kind_span, format!("a {name} light needs a `position`")));
        }
        None => {}
    }
    match &file.direction {
        Some(d) if needs_direction => {
            // Normalized in f64, scaled first: a direction of length 1e300 is a direction.
            let Some(v) = limits::unit(vec3(*d.get_ref())) else {
                return Err(at.error(Some(d.span()), "direction must not be the zero vector"));
            };
            light.direction = v;
        }
        Some(d) => refuse(true, Some(d.span()), "direction")?,
        None if needs_direction => {
            return Err(at.error(kind_span, format!("a {name} light needs a `direction`")));
        }
        None => {}
    }
    if let Some(a) = &file.attenuation {
        refuse(
            kind == LightKind::Directional,
            Some(a.span()),
            "attenuation",
        )?;
        light.attenuation = vec3(*a.get_ref());
        if light.attenuation == DVec3::ZERO {
            return Err(at.error(Some(a.span()), "attenuation [c, l, q] must not be all zero"));
        }
    }
    let is_spot = kind == LightKind::Spot;
    if let Some(c) = &file.cutoff_deg {
        refuse(!is_spot, Some(c.span()), "cutoff_deg")?;
        if !(0.0..=90.0).contains(&c.get_ref().0) {
            return Err(at.error(
                Some(c.span()),
                "cutoff_deg must be between 0 and 90 degrees",
            ));
        }
        light.cutoff_deg = c.get_ref().0;
    }
    light.inner_deg = light.cutoff_deg;
    if let Some(i) = &file.inner_deg {
        refuse(!is_spot, Some(i.span()), "inner_deg")?;
        if !(0.0..=light.cutoff_deg).contains(&i.get_ref().0) {
            return Err(at.error(Some(i.span()), "inner_deg must be between 0 and cutoff_deg"));
        }
        light.inner_deg = i.get_ref().0;
    }
    if let Some(e) = file.exponent {
        refuse(!is_spot, kind_span, "exponent")?;
        light.exponent = e.0;
    }
    Ok(light)
}

pub(super) fn parse_mesh(
    file: &Spanned<MeshFile>,
    at: &Locator,
    warnings: &mut Vec<String>,
) -> Result<MeshSource, SceneError> {
    Ok(match file.get_ref() {
        MeshFile::Sphere(sphere) => {
            let segments = sphere.segments.map_or(64, |c| c.0);
            MeshSource::Sphere {
                segments,
                rings: sphere.rings.map_or((segments / 2).max(2), |c| c.0),
                radius: sphere.radius.map_or(1.0, |r| r.0),
            }
        }
        MeshFile::Cube(cube) => MeshSource::Cube {
            size: cube.size.map_or(1.0, |s| s.0),
        },
        MeshFile::Plane(plane) => MeshSource::Plane {
            size: plane.size.map_or(2.0, |s| s.0),
        },
        MeshFile::Torus(torus) => MeshSource::Torus {
            major: torus.major.map_or(1.0, |r| r.0),
            minor: torus.minor.map_or(0.3, |r| r.0),
            segments: torus.segments.map_or(48, |c| c.0),
            sides: torus.sides.map_or(24, |c| c.0),
        },
        MeshFile::Icosphere(ico) => {
            let subdivisions = ico.subdivisions.as_ref().map_or(3, |s| s.get_ref().0);
            if subdivisions > crate::mesh::ICOSPHERE_MAX_SUBDIVISIONS {
                let span = ico.subdivisions.as_ref().map(|s| s.span());
                return Err(at.error(
                    span,
                    format!(
                        "subdivisions must be at most {}",
                        crate::mesh::ICOSPHERE_MAX_SUBDIVISIONS
                    ),
                ));
            }
            MeshSource::Icosphere {
                subdivisions,
                radius: ico.radius.map_or(1.0, |r| r.0),
            }
        }
        MeshFile::Obj(relative) => {
            // Relative to the scene file's folder.
            let base = at.file.parent().unwrap_or(Path::new(""));
            let path = base.join(relative.get_ref());
            let model = crate::mesh::load_obj(&path).map_err(|e| {
                at.error(Some(relative.span()), format!("cannot load the mesh: {e}"))
            })?;
            warnings.extend(model.warnings.iter().cloned());
            MeshSource::Obj {
                path,
                model: std::sync::Arc::new(model),
            }
        }
    })
}

pub(super) fn parse_normals(object: &ObjectFile, at: &Locator) -> Result<Normals, SceneError> {
    let crease = match &object.crease_deg {
        Some(c) if !(0.0..=180.0).contains(&c.get_ref().0) => {
            return Err(at.error(
                Some(c.span()),
                "crease_deg must be between 0 and 180 degrees",
            ));
        }
        c => c.as_ref().map(|c| c.get_ref().0),
    };
    let computed = |mode| {
        Normals::Computed(NormalOptions {
            mode,
            crease_deg: crease,
            ..NormalOptions::default()
        })
    };
    Ok(
        match object.normals.as_ref().map(|n| (*n.get_ref(), n.span())) {
            None if crease.is_some() => computed(NormalMode::Average),
            None | Some((NormalsFile::File, _)) | Some((NormalsFile::Face, _))
                if crease.is_some() =>
            {
                let span = object.normals.as_ref().map(|n| n.span());
                return Err(at.error(
                    span,
                    "crease_deg applies to computed normals: average, area or angle",
                ));
            }
            None | Some((NormalsFile::File, _)) => Normals::File,
            Some((NormalsFile::Face, _)) => Normals::Face,
            Some((NormalsFile::Average, _)) => computed(NormalMode::Average),
            Some((NormalsFile::Area, _)) => computed(NormalMode::Area),
            Some((NormalsFile::Angle, _)) => computed(NormalMode::Angle),
        },
    )
}

pub(super) fn parse_outline(file: &OutlineFile, at: &Locator) -> Result<Outline, SceneError> {
    let defaults = Outline::default();
    let width_px = match &file.width_px {
        Some(w) if !(0.0..=64.0).contains(&w.get_ref().0) => {
            return Err(at.error(Some(w.span()), "width_px must be between 0 and 64 pixels"));
        }
        w => w.as_ref().map_or(defaults.width_px, |w| w.get_ref().0),
    };
    Ok(Outline {
        width_px,
        color: file.color.map_or(defaults.color, color),
    })
}

pub(super) fn parse_transform(
    file: Option<&TransformFile>,
    at: &Locator,
) -> Result<Transform, SceneError> {
    let mut transform = Transform::default();
    let Some(file) = file else {
        return Ok(transform);
    };
    transform.translate = file.translate.map_or(transform.translate, vec3);
    transform.rotate_deg = file.rotate_deg.map_or(transform.rotate_deg, vec3);
    if let Some(scale) = &file.scale {
        transform.scale = vec3(*scale.get_ref());
        if transform.scale.x * transform.scale.y * transform.scale.z == 0.0 {
            return Err(at.error(
                Some(scale.span()),
                "scale must not be zero on any axis (the object would be flat and its normals undefined)",
            ));
        }
    }
    Ok(transform)
}

/// A material: its preset (plastic by default) in its colour (white by default), then each field
/// the file gives overrides the preset's.
pub(super) fn parse_material(file: &MaterialFile) -> Material {
    let preset = file.preset.unwrap_or(Preset::Plastic);
    let defaults = preset.material(file.color.map_or(DVec3::ONE, color));
    let kd = file.kd.map_or(defaults.kd, color);
    let toon = Toon::from_kd(kd);
    Material {
        ka: file.ka.map_or(defaults.ka, color),
        kd,
        ks: file.ks.map_or(defaults.ks, color),
        emission: file.emission.map_or(defaults.emission, color),
        shininess: file.shininess.map_or(defaults.shininess, |n| n.0),
        specular: file.specular.unwrap_or(SpecularModel::Phong),
        toon: Toon {
            dark: file.toon_colors.map_or(toon.dark, |c| color(c.0[0])),
            light: file.toon_colors.map_or(toon.light, |c| color(c.0[1])),
            highlight: file.highlight_color.map_or(toon.highlight, color),
            threshold: file.toon_threshold.map_or(toon.threshold, |t| t.0),
            highlight_threshold: file
                .highlight_threshold
                .map_or(toon.highlight_threshold, |t| t.0),
        },
    }
}
