//! From a pixel and its linear view depth back to the view-space point, and forward again.
//!
//! Conventions (those of the geometry pass): rows top-down (row 0 is the top of the image), the
//! sample point of pixel (px, py) is its centre (px + ½, py + ½), NDC x grows to the right and NDC
//! y upwards, the camera looks down −Z of view space and the G-buffer's linear depth is
//! d = −z_view (> 0 in front of the camera). The projection is
//! [`CameraDesc::projection_matrix`] with aspect = width / height.
//!
//! For a perspective matrix P (glam, column-major: `P.z_axis.x` is the coefficient of z in
//! x_clip) the clip w is −z = d, so
//!
//! ```text
//! x_ndc = (P00·x + P20·z) / d   ⇒   x = (x_ndc + P20)·d / P00
//! y_ndc = (P11·y + P21·z) / d   ⇒   y = (y_ndc + P21)·d / P11
//! ```
//!
//! (P20 = P21 = 0 for the symmetric frustum portloss uses; kept for generality.)

use glam::{DVec3, Mat4, Vec2, Vec3};

use crate::scene::CameraDesc;

/// Turns pixels and depths into view-space points for one camera and image size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelUnprojector {
    pub width: u32,
    pub height: u32,
    p00: f64,
    p11: f64,
    p20: f64,
    p21: f64,
    projection: Mat4,
}

impl PixelUnprojector {
    pub fn new(camera: &CameraDesc, width: u32, height: u32) -> PixelUnprojector {
        let aspect = width as f32 / height.max(1) as f32;
        let projection = camera.projection_matrix(aspect);
        PixelUnprojector {
            width,
            height,
            p00: projection.x_axis.x as f64,
            p11: projection.y_axis.y as f64,
            p20: projection.z_axis.x as f64,
            p21: projection.z_axis.y as f64,
            projection,
        }
    }

    /// NDC of the centre of pixel (px, py), rows top-down.
    pub fn pixel_ndc(&self, px: u32, py: u32) -> (f64, f64) {
        (
            2.0 * (px as f64 + 0.5) / self.width as f64 - 1.0,
            1.0 - 2.0 * (py as f64 + 0.5) / self.height as f64,
        )
    }

    /// The view-space point seen at the centre of pixel (px, py) at linear depth `depth`.
    pub fn position(&self, px: u32, py: u32, depth: f32) -> Vec3 {
        self.position_f64(px, py, depth as f64).as_vec3()
    }

    /// [`position`](Self::position) in f64.
    pub fn position_f64(&self, px: u32, py: u32, depth: f64) -> DVec3 {
        let (nx, ny) = self.pixel_ndc(px, py);
        DVec3::new(
            (nx + self.p20) * depth / self.p00,
            (ny + self.p21) * depth / self.p11,
            -depth,
        )
    }

    /// Unit direction from the eye (the view-space origin) through the centre of pixel (px, py).
    pub fn direction(&self, px: u32, py: u32) -> Vec3 {
        self.position_f64(px, py, 1.0).normalize().as_vec3()
    }

    /// Where a view-space point lands: continuous pixel coordinates (the centre of pixel
    /// (px, py) is (px + ½, py + ½), rows top-down) and its linear depth. `None` behind the eye.
    pub fn project(&self, p: Vec3) -> Option<(Vec2, f32)> {
        let clip = self.projection * p.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let (nx, ny) = (clip.x / clip.w, clip.y / clip.w);
        Some((
            Vec2::new(
                (nx + 1.0) * 0.5 * self.width as f32,
                (1.0 - ny) * 0.5 * self.height as f32,
            ),
            -p.z,
        ))
    }
}

/// The view-space point at the centre of pixel (px, py) with linear depth `depth`.
pub fn view_position(
    camera: &CameraDesc,
    width: u32,
    height: u32,
    px: u32,
    py: u32,
    depth: f32,
) -> Vec3 {
    PixelUnprojector::new(camera, width, height).position(px, py, depth)
}

/// The world-space point at the centre of pixel (px, py) with linear depth `depth`.
pub fn world_position(
    camera: &CameraDesc,
    width: u32,
    height: u32,
    px: u32,
    py: u32,
    depth: f32,
) -> Vec3 {
    let p = PixelUnprojector::new(camera, width, height).position_f64(px, py, depth as f64);
    camera
        .view_matrix()
        .as_dmat4()
        .inverse()
        .transform_point3(p)
        .as_vec3()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> CameraDesc {
        CameraDesc {
            eye: [1.0, 2.0, 6.0],
            target: [0.0, 0.5, 0.0],
            ..CameraDesc::default()
        }
    }

    #[test]
    fn projecting_a_point_and_reading_it_back_round_trips() {
        let cam = camera();
        let (w, h) = (64u32, 48u32);
        let un = PixelUnprojector::new(&cam, w, h);
        let view = cam.view_matrix();
        for world in [
            Vec3::new(0.0, 0.5, 0.0),
            Vec3::new(-1.3, 0.2, 0.7),
            Vec3::new(0.9, 1.4, -2.0),
        ] {
            let pv = view.transform_point3(world);
            let (pix, depth) = un.project(pv).unwrap();
            assert!((depth + pv.z).abs() < 1e-6);
            // Read back at the pixel whose centre the point is nearest to: the error is at most
            // half a pixel's footprint at that depth.
            let (px, py) = (pix.x.floor() as u32, pix.y.floor() as u32);
            let back = un.position(px, py, depth);
            let pixel_size = 2.0 * depth * (cam.fov_y_deg.to_radians() * 0.5).tan() / h as f32;
            assert!((back - pv).length() <= pixel_size, "{back} vs {pv}");
            assert!((back.z - pv.z).abs() < 1e-5);
            // And at the exact continuous coordinate: a pixel centre reads back exactly.
            let centre = un.position(px, py, 3.0);
            let (c, d) = un.project(centre).unwrap();
            assert!((c - Vec2::new(px as f32 + 0.5, py as f32 + 0.5)).length() < 1e-3);
            assert!((d - 3.0).abs() < 1e-6);
        }
    }

    #[test]
    fn image_corners_and_rows_go_the_right_way() {
        let cam = CameraDesc::default();
        let un = PixelUnprojector::new(&cam, 20, 10);
        // Top-left pixel: left (x < 0) and up (y > 0).
        let tl = un.position(0, 0, 1.0);
        assert!(tl.x < 0.0 && tl.y > 0.0 && tl.z == -1.0);
        let br = un.position(19, 9, 1.0);
        assert!(br.x > 0.0 && br.y < 0.0);
        // The half-FOV: the top edge at depth 1 is at tan(fov/2).
        let top_edge = un.position_f64(0, 0, 1.0).y + 1.0 / 10.0 * (22.5f64.to_radians().tan());
        assert!((top_edge - 22.5f64.to_radians().tan()).abs() < 1e-6);
        // Aspect: the right edge is at aspect·tan(fov/2).
        let x_right = un.position_f64(19, 0, 1.0).x + 2.0 * 22.5f64.to_radians().tan() / 10.0 / 2.0;
        assert!((x_right - 2.0 * 22.5f64.to_radians().tan()).abs() < 1e-6);
        assert!((un.direction(3, 4).length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn world_position_inverts_the_view() {
        let cam = camera();
        let (w, h) = (32, 32);
        let un = PixelUnprojector::new(&cam, w, h);
        let pv = un.position(5, 7, 4.0);
        let world = world_position(&cam, w, h, 5, 7, 4.0);
        assert!((cam.view_matrix().transform_point3(world) - pv).length() < 1e-5);
    }
}
