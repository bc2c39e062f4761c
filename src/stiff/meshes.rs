//! The catalogue's own small meshes: each holds one kind of bad geometry beside ordinary
//! triangles (so that something is drawn and the bad part is drawn among it), in the unit square
//! of the z = 0 plane facing +Z, unless said otherwise.

use crate::scene::procedural::geodesic_sphere_mesh;
use crate::scene::Mesh;
use glam::Vec3;
use serde::Deserialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StiffMesh {
    /// Slivers of height 1e-3, 1e-7, 1e-12 and 0 along one edge of a quad, and a needle.
    Sliver,
    /// A repeated index, a zero-area triangle and a triangle of three coincident corners.
    Degenerate,
    /// Coincident positions on different indices, with different normals.
    Coincident,
    /// A quad whose two triangles' shared edge has normals +Z on one side and -Z on the other.
    NormalsOpposite,
    /// A quad with zero normals at some corners.
    NormalsZero,
    /// A quad with normals of length 1e3 and 1e-3.
    NormalsUnnormalized,
    /// The unit icosphere of frequency 10: 2000 triangles, 1002 vertices (level 5 gives
    /// 2 048 000 triangles).
    #[serde(rename = "sphere-2000")]
    Sphere2000,
}

impl StiffMesh {
    pub fn name(self) -> &'static str {
        match self {
            StiffMesh::Sliver => "sliver",
            StiffMesh::Degenerate => "degenerate",
            StiffMesh::Coincident => "coincident",
            StiffMesh::NormalsOpposite => "normals-opposite",
            StiffMesh::NormalsZero => "normals-zero",
            StiffMesh::NormalsUnnormalized => "normals-unnormalized",
            StiffMesh::Sphere2000 => "sphere-2000",
        }
    }

    pub fn build(self) -> Mesh {
        match self {
            StiffMesh::Sliver => {
                let mut m = quad([Vec3::Z; 4]);
                // Along the quad's bottom edge (y = 0), below it: slivers of shrinking height.
                for (k, h) in [1e-3f32, 1e-7, 1e-12, 0.0].into_iter().enumerate() {
                    let x = 0.25 * k as f32;
                    push_triangle(
                        &mut m,
                        [
                            Vec3::new(x, 0.0, 0.0),
                            Vec3::new(x + 0.125, -h, 0.0),
                            Vec3::new(x + 0.25, 0.0, 0.0),
                        ],
                        [Vec3::Z, Vec3::new(0.0, -0.3, 1.0).normalize(), Vec3::Z],
                    );
                }
                // A needle: one long edge, the third corner next to a corner.
                push_triangle(
                    &mut m,
                    [
                        Vec3::ZERO,
                        Vec3::new(1.0, 1.0, 0.0),
                        Vec3::new(1e-6, 1e-7, 0.0),
                    ],
                    [Vec3::Z; 3],
                );
                m
            }
            StiffMesh::Degenerate => {
                let mut m = quad([Vec3::Z; 4]);
                let c = Vec3::new(0.5, 0.5, 0.1);
                push_triangle(&mut m, [c, c, c], [Vec3::Z, Vec3::X, Vec3::Y]);
                // A zero-area triangle: three collinear corners.
                push_triangle(
                    &mut m,
                    [Vec3::ZERO, Vec3::new(0.5, 0.5, 0.0), Vec3::ONE.with_z(0.0)],
                    [Vec3::Z; 3],
                );
                // A repeated index.
                m.indices.extend_from_slice(&[0, 0, 1]);
                m
            }
            StiffMesh::Coincident => {
                let mut m = quad([Vec3::Z; 4]);
                // The quad's corners again on new indices, with other normals, in a second quad
                // folded up out of the plane.
                let start = m.positions.len() as u32;
                m.positions.extend_from_slice(&[
                    Vec3::new(1.0, 0.0, 0.0),
                    Vec3::new(1.0, 1.0, 0.0),
                    Vec3::new(1.5, 1.0, 0.5),
                    Vec3::new(1.5, 0.0, 0.5),
                ]);
                m.normals
                    .extend_from_slice(&[Vec3::X, -Vec3::Z, Vec3::X, Vec3::Y]);
                m.indices.extend_from_slice(&[
                    start,
                    start + 2,
                    start + 1,
                    start,
                    start + 3,
                    start + 2,
                ]);
                m
            }
            StiffMesh::NormalsOpposite => quad([Vec3::Z, -Vec3::Z, Vec3::Z, -Vec3::Z]),
            StiffMesh::NormalsZero => quad([Vec3::ZERO, Vec3::Z, Vec3::ZERO, Vec3::ZERO]),
            StiffMesh::NormalsUnnormalized => quad([
                Vec3::new(0.2, 0.1, 1.0) * 1e3,
                Vec3::Z * 1e-3,
                Vec3::new(-0.1, 0.3, 1.0) * 1e3,
                Vec3::new(0.0, -0.2, 1.0) * 1e-3,
            ]),
            StiffMesh::Sphere2000 => geodesic_sphere_mesh(10),
        }
    }
}

/// The unit square in z = 0, counter-clockwise seen from +Z, corners (0,0), (1,0), (1,1), (0,1)
/// with the given normals.
fn quad(normals: [Vec3; 4]) -> Mesh {
    Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        normals: normals.to_vec(),
        indices: vec![0, 1, 2, 0, 2, 3],
    }
}

fn push_triangle(mesh: &mut Mesh, positions: [Vec3; 3], normals: [Vec3; 3]) {
    let start = mesh.positions.len() as u32;
    mesh.positions.extend_from_slice(&positions);
    mesh.normals.extend_from_slice(&normals);
    mesh.indices
        .extend_from_slice(&[start, start + 1, start + 2]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_stiff_mesh_is_a_valid_mesh() {
        for m in [
            StiffMesh::Sliver,
            StiffMesh::Degenerate,
            StiffMesh::Coincident,
            StiffMesh::NormalsOpposite,
            StiffMesh::NormalsZero,
            StiffMesh::NormalsUnnormalized,
            StiffMesh::Sphere2000,
        ] {
            m.build().validate(m.name()).unwrap();
        }
        let sphere = StiffMesh::Sphere2000.build();
        assert_eq!(sphere.triangle_count(), 2000);
        assert_eq!(sphere.vertex_count(), 1002);
    }
}
