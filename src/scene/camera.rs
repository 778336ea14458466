//! The camera: a right-handed look-at view and a reversed-Z perspective projection.

use glam::{DMat4, DVec3, DVec4};

/// Where the eye is and how it sees. Angles in degrees; the image aspect comes from the image size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    pub fov_y_deg: f64,
    pub near: f64,
    pub far: f64,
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
        }
    }
}

impl Camera {
    /// World → view: the eye at the origin looking down −z, `up` towards +y (right-handed).
    pub fn view(&self) -> DMat4 {
        glam::dcamera::rh::view::look_at_mat4(self.eye, self.target, self.up.normalize())
    }

    /// View → clip for Vulkan: y flipped (row 0 of the image is the top), depth reversed
    /// (near → 1, far → 0) for precision. Otherwise the standard right-handed perspective.
    pub fn projection(&self, aspect: f64) -> DMat4 {
        let f = 1.0 / (self.fov_y_deg.to_radians() / 2.0).tan();
        let (n, far) = (self.near, self.far);
        DMat4::from_cols(
            DVec4::new(f / aspect, 0.0, 0.0, 0.0),
            DVec4::new(0.0, -f, 0.0, 0.0),
            DVec4::new(0.0, 0.0, n / (far - n), -1.0),
            DVec4::new(0.0, 0.0, far * n / (far - n), 0.0),
        )
    }

    /// The unit view-space direction of the ray through the centre (px + 0.5, py + 0.5) of
    /// pixel (px, py) of a `width` × `height` image, row 0 at the top.
    pub fn pixel_ray(&self, px: u32, py: u32, width: u32, height: u32) -> DVec3 {
        let aspect = f64::from(width) / f64::from(height);
        let tan_half = (self.fov_y_deg.to_radians() / 2.0).tan();
        let ndc_x = 2.0 * (f64::from(px) + 0.5) / f64::from(width) - 1.0;
        let ndc_y = 2.0 * (f64::from(py) + 0.5) / f64::from(height) - 1.0;
        DVec3::new(ndc_x * aspect * tan_half, -ndc_y * tan_half, -1.0).normalize()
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
