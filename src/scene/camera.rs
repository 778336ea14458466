//! The camera: a right-handed look-at view and a reversed-Z perspective projection.

use glam::{DMat4, DVec3, DVec4};

use crate::mesh::Bounds;

/// How the camera projects: with perspective (the default), or orthographically (parallel rays).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Rays from the eye; `fov_y_deg` is the vertical field of view.
    Perspective,
    /// Parallel rays along the view direction; the view volume is `height` tall (and as wide as
    /// the image's aspect makes it). The eye is infinitely far away, so V = +z in view space.
    Orthographic { height: f64 },
}

/// Where the eye is and how it sees. Angles in degrees; the image aspect comes from the image size.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    pub fov_y_deg: f64,
    pub near: f64,
    pub far: f64,
    pub projection: Projection,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: DVec3::new(0.0, 0.0, 3.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y_deg: 45.0,
            near: 0.1,
            far: 100.0,
            projection: Projection::Perspective,
        }
    }
}

impl Camera {
    /// World → view: the eye at the origin looking down −z, `up` towards +y (right-handed).
    pub fn view(&self) -> DMat4 {
        // `up` normalized without overflow: its length does not matter.
        let up = super::limits::unit(self.up).unwrap_or(DVec3::Y);
        glam::dcamera::rh::view::look_at_mat4(self.eye, self.target, up)
    }

    /// View → clip for Vulkan: y flipped (row 0 of the image is the top), depth reversed
    /// (near → 1, far → 0) for precision. Otherwise the standard right-handed perspective or
    /// orthographic projection.
    pub fn projection(&self, aspect: f64) -> DMat4 {
        let (n, far) = (self.near, self.far);
        match self.projection {
            Projection::Perspective => {
                let f = 1.0 / (self.fov_y_deg.to_radians() / 2.0).tan();
                DMat4::from_cols(
                    DVec4::new(f / aspect, 0.0, 0.0, 0.0),
                    DVec4::new(0.0, -f, 0.0, 0.0),
                    DVec4::new(0.0, 0.0, n / (far - n), -1.0),
                    DVec4::new(0.0, 0.0, far * n / (far - n), 0.0),
                )
            }
            Projection::Orthographic { height } => DMat4::from_cols(
                DVec4::new(2.0 / (height * aspect), 0.0, 0.0, 0.0),
                DVec4::new(0.0, -2.0 / height, 0.0, 0.0),
                DVec4::new(0.0, 0.0, 1.0 / (far - n), 0.0),
                DVec4::new(0.0, 0.0, far / (far - n), 1.0),
            ),
        }
    }

    pub fn is_orthographic(&self) -> bool {
        matches!(self.projection, Projection::Orthographic { .. })
    }

    /// The view-space ray through the centre (px + 0.5, py + 0.5) of pixel (px, py) of a
    /// `width` × `height` image, row 0 at the top: its origin (on the near plane for an
    /// orthographic camera, the eye otherwise) and unit direction.
    pub fn ray(&self, px: u32, py: u32, width: u32, height: u32) -> (DVec3, DVec3) {
        let aspect = f64::from(width) / f64::from(height);
        let ndc_x = 2.0 * (f64::from(px) + 0.5) / f64::from(width) - 1.0;
        let ndc_y = 2.0 * (f64::from(py) + 0.5) / f64::from(height) - 1.0;
        match self.projection {
            Projection::Perspective => {
                let tan_half = (self.fov_y_deg.to_radians() / 2.0).tan();
                let d = DVec3::new(ndc_x * aspect * tan_half, -ndc_y * tan_half, -1.0);
                (DVec3::ZERO, d.normalize())
            }
            Projection::Orthographic { height } => {
                let origin = DVec3::new(
                    ndc_x * aspect * height / 2.0,
                    -ndc_y * height / 2.0,
                    -self.near,
                );
                (origin, DVec3::NEG_Z)
            }
        }
    }

    /// The unit direction of [`Camera::ray`].
    pub fn pixel_ray(&self, px: u32, py: u32, width: u32, height: u32) -> DVec3 {
        self.ray(px, py, width, height).1
    }
}

/// A rectangle of a `full_width` × `full_height` image, in pixels (row 0 at the top).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    pub x: u32,
    pub y: u32,
    pub width: u32,
    pub height: u32,
    pub full_width: u32,
    pub full_height: u32,
}

/// Whether all of a mesh with `bounds` lies beyond the near plane `near` (its bounding sphere,
/// in view space, through `model_view`). Then the eye is outside it and no clipping opens it up:
/// a closed mesh shows front faces only.
pub fn beyond_near_plane(bounds: Bounds, model_view: &DMat4, near: f64) -> bool {
    let centre = model_view.transform_point3((bounds.min + bounds.max) / 2.0);
    let scale = [model_view.x_axis, model_view.y_axis, model_view.z_axis]
        .iter()
        .map(|c| c.truncate().length())
        .fold(0.0, f64::max);
    let radius = (bounds.max - bounds.min).length() / 2.0 * scale;
    centre.z + radius < -near
}

impl Camera {
    /// The projection of a frame: the camera's for a `width` × `height` image, or with `region`
    /// the projection of the region's full image restricted to the region (a tile: `width` and
    /// `height` are then ignored). The tile's pixel (i, j) samples exactly where the full image's
    /// pixel (x₀ + i, y₀ + j) does, so that stitched tiles make the direct render.
    pub fn frame_projection(&self, width: u32, height: u32, region: Option<Region>) -> DMat4 {
        let Some(r) = region else {
            return self.projection(f64::from(width) / f64::from(height));
        };
        let (fw, fh) = (f64::from(r.full_width), f64::from(r.full_height));
        let (w, h) = (f64::from(r.width), f64::from(r.height));
        // Framebuffer x of the full image: (ndc + 1) W / 2; of the tile: (ndc' + 1) w / 2 = that
        // − x₀. So ndc' = ndc · W/w + (W − 2x₀ − w)/w, and the same in y; in clip space × w_clip.
        let sx = fw / w;
        let sy = fh / h;
        let tx = (fw - 2.0 * f64::from(r.x) - w) / w;
        let ty = (fh - 2.0 * f64::from(r.y) - h) / h;
        let select = DMat4::from_cols(
            DVec4::new(sx, 0.0, 0.0, 0.0),
            DVec4::new(0.0, sy, 0.0, 0.0),
            DVec4::new(0.0, 0.0, 1.0, 0.0),
            DVec4::new(tx, ty, 0.0, 1.0),
        );
        select * self.projection(fw / fh)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_maps_near_to_one_and_far_to_zero() {
        let camera = Camera::default();
        let p = camera.projection(1.0);
        let near = p * DVec4::new(0.0, 0.0, -camera.near, 1.0);
        let far = p * DVec4::new(0.0, 0.0, -camera.far, 1.0);
        assert!((near.z / near.w - 1.0).abs() < 1e-12);
        assert!((far.z / far.w).abs() < 1e-12);
    }

    #[test]
    fn orthographic_rays_are_parallel_and_land_on_their_pixels() {
        let camera = Camera {
            projection: Projection::Orthographic { height: 3.0 },
            ..Camera::default()
        };
        let (w, h) = (40, 20);
        let p = camera.projection(2.0);
        for (px, py) in [(0, 0), (39, 19), (7, 11)] {
            let (origin, d) = camera.ray(px, py, w, h);
            assert_eq!(d, DVec3::NEG_Z);
            let clip = p * (origin + 2.0 * d).extend(1.0);
            let x = (clip.x / clip.w + 1.0) / 2.0 * f64::from(w);
            let y = (clip.y / clip.w + 1.0) / 2.0 * f64::from(h);
            assert!(
                (x - (f64::from(px) + 0.5)).abs() < 1e-9
                    && (y - (f64::from(py) + 0.5)).abs() < 1e-9
            );
        }
        let near = p * DVec4::new(0.0, 0.0, -camera.near, 1.0);
        let far = p * DVec4::new(0.0, 0.0, -camera.far, 1.0);
        assert!((near.z - 1.0).abs() < 1e-12 && far.z.abs() < 1e-12);
    }

    #[test]
    fn pixel_ray_projects_back_onto_its_pixel_centre() {
        let camera = Camera {
            fov_y_deg: 60.0,
            ..Camera::default()
        };
        let (w, h) = (40, 30);
        let p = camera.projection(f64::from(w) / f64::from(h));
        for (px, py) in [(0, 0), (39, 29), (10, 20)] {
            let d = camera.pixel_ray(px, py, w, h) * 5.0;
            let clip = p * d.extend(1.0);
            let x = (clip.x / clip.w + 1.0) / 2.0 * f64::from(w);
            let y = (clip.y / clip.w + 1.0) / 2.0 * f64::from(h);
            assert!(
                (x - (f64::from(px) + 0.5)).abs() < 1e-9
                    && (y - (f64::from(py) + 0.5)).abs() < 1e-9
            );
        }
    }
}
