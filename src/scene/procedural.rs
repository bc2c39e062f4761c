//! Built-in procedural meshes (docs/DESIGN.md §7): deterministic, no files. Same output bit for bit
//! on the same machine (everything is computed in f64 from fixed constants, no randomness).
//!
//! - [`blob`]: a low-poly organic closed shape for PN tessellation, **980 triangles, 492
//!   vertices** (Suzanne has 968 / 507), one smooth normal per position.
//! - [`showcase`]: the blob resting on a floor in a wall corner, **986 triangles**: the blob
//!   smooth (for PN tessellation), the floor and the two walls flat (face normals, which PN
//!   leaves flat), so that one small scene shows tessellation and AO's contact and crease
//!   occlusion together.
//! - [`hall`]: an AO-heavy hall for ambient occlusion, **74 322 triangles** (Sibenik: 75 283
//!   faces in the thesis), flat-shaded: one face normal per face (vertices split where the
//!   normals differ), as hard-edged architecture should be.
//!
//! Both wind counter-clockwise seen from the front (outside for the blob, inside the hall for the
//! hall's walls), with normals on the front side.

use std::collections::HashMap;

use glam::DVec3;

use super::description::CameraDesc;
use super::mesh::Mesh;

/// Exact triangle count of [`blob`].
pub const BLOB_TRIANGLES: usize = 980;
/// Exact vertex count of [`blob`].
pub const BLOB_VERTICES: usize = 492;
/// Exact triangle count of [`hall`] (134 592 vertices: more than 16-bit indices address, so
/// webgl1 needs OES_element_index_uint or split draws).
pub const HALL_TRIANGLES: usize = 74_322;
/// Exact triangle count of [`showcase`]: the blob, the floor and two walls (two triangles each).
pub const SHOWCASE_TRIANGLES: usize = BLOB_TRIANGLES + 6;

/// The built-in meshes by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BuiltinMesh {
    Blob,
    Hall,
    Showcase,
}

impl BuiltinMesh {
    pub const ALL: [BuiltinMesh; 3] = [BuiltinMesh::Blob, BuiltinMesh::Hall, BuiltinMesh::Showcase];

    pub fn name(self) -> &'static str {
        match self {
            BuiltinMesh::Blob => "blob",
            BuiltinMesh::Hall => "hall",
            BuiltinMesh::Showcase => "showcase",
        }
    }

    pub fn from_name(name: &str) -> Option<BuiltinMesh> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }

    pub fn mesh(self) -> Mesh {
        match self {
            BuiltinMesh::Blob => blob(),
            BuiltinMesh::Hall => hall(),
            BuiltinMesh::Showcase => showcase(),
        }
    }

    /// The suggested camera for this mesh.
    pub fn camera(self) -> CameraDesc {
        match self {
            BuiltinMesh::Blob => blob_camera(),
            BuiltinMesh::Hall => hall_camera(),
            BuiltinMesh::Showcase => showcase_camera(),
        }
    }

    /// The part of the scene each triangle belongs to, in triangle order, for a mesh that
    /// defines parts (the hall); None for the others.
    pub fn regions(self) -> Option<Vec<Region>> {
        match self {
            BuiltinMesh::Blob | BuiltinMesh::Showcase => None,
            BuiltinMesh::Hall => Some(hall_parts().regions),
        }
    }

    /// What a newcomer is looking at, in a sentence or two (the report's scene section).
    pub fn about(self) -> &'static str {
        match self {
            BuiltinMesh::Blob => {
                "A low-poly organic shape (bulges, creases, pockets) for PN tessellation: gl4 \
                 tessellates it in hardware; webgl1, which has no tessellation shaders, on the CPU."
            }
            BuiltinMesh::Hall => {
                "An AO-heavy hall: fluted columns on plinths, arches, ribs and pews, whose \
                 contacts are where screen-space AO bleeds (the thesis' Figure 7)."
            }
            BuiltinMesh::Showcase => {
                "The whole pipeline on one small scene: a blob, rounded by PN tessellation (in \
                 hardware on gl4; on the lattice on the web profiles, which have no tessellation \
                 shaders), resting on a floor in a wall corner. Three ambient occlusion methods \
                 (SSAO, HBAO, HBAO+) darken the contact under the blob and the corner's creases. \
                 The verdict says, pass by pass, which fallback each web profile ran and what it \
                 cost; the images show each AO method under every profile."
            }
        }
    }

    /// What the mesh's own normals are.
    pub fn normals(self) -> BuiltinNormals {
        match self {
            BuiltinMesh::Blob => BuiltinNormals::Smooth,
            BuiltinMesh::Hall => BuiltinNormals::Flat,
            BuiltinMesh::Showcase => BuiltinNormals::SmoothAndFlat,
        }
    }
}

/// The normals a built-in mesh comes with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BuiltinNormals {
    /// One smooth normal per position (the blob): fit for PN as they are.
    Smooth,
    /// Face normals, vertices split where they differ (the hall): PN would need them rebuilt.
    Flat,
    /// Smooth per position on the curved part, face normals on the planar parts, which share
    /// no position with the curved one (the showcase): fit for PN as they are, and rebuilding
    /// them would round the floor's and walls' creases.
    SmoothAndFlat,
}

// ------------------------------------------------------------------------------------------
// blob
// ------------------------------------------------------------------------------------------

/// Frequency of the geodesic subdivision: each icosahedron face becomes `F * F` triangles.
const BLOB_FREQUENCY: u32 = 7;

/// A low-poly organic closed shape, Suzanne-sized (about 2.6 × 2.2 × 2.4 units, centred near the
/// origin): a frequency-7 geodesic icosphere (**980 triangles, 492 vertices**) displaced along
/// its radii by fixed gaussian bulges (a dome, two ears, a snout), two deep eye-socket pockets
/// and a chin dent (concave), a sharp V-shaped crease and a sharp ridge (|x| profiles), and a
/// low sinusoidal ripple. The displacement is radial and stays positive, so the surface is
/// star-shaped around the origin: closed, without self-intersection, every triangle facing
/// outward. Normals: area-weighted, one per position (the mesh is welded).
///
/// It faces +Z (the snout and the eye sockets), up is +Y.
pub fn blob() -> Mesh {
    let (dirs, indices) = geodesic_sphere(BLOB_FREQUENCY);
    let positions = dirs
        .iter()
        .map(|&d| (d * blob_radius(d)).as_vec3())
        .collect();
    let mut mesh = Mesh {
        positions,
        normals: Vec::new(),
        indices,
    };
    mesh.rebuild_normals_area_weighted();
    mesh
}

/// The unit geodesic icosphere of frequency `freq` (`20·freq²` triangles, welded), each normal
/// its position: the base of the stiff catalogue's large tessellations.
pub fn geodesic_sphere_mesh(freq: u32) -> Mesh {
    let (dirs, indices) = geodesic_sphere(freq);
    let positions: Vec<glam::Vec3> = dirs.iter().map(|d| d.as_vec3()).collect();
    Mesh {
        normals: positions.clone(),
        positions,
        indices,
    }
}

/// Suggested camera for [`blob`]: in front, slightly right and above, framing it at 45°.
pub fn blob_camera() -> CameraDesc {
    CameraDesc {
        eye: [1.0, 0.7, 3.5],
        target: [0.0, 0.05, 0.0],
        ..CameraDesc::default()
    }
}

/// Radius of the blob in unit direction `d`.
fn blob_radius(d: DVec3) -> f64 {
    // Gaussian in angular distance: amp * exp(-(1 - cos angle) / width).
    let bump = |c: [f64; 3], amp: f64, width: f64| {
        let c = DVec3::from(c).normalize();
        amp * (-(1.0 - d.dot(c)) / width).exp()
    };
    let mut r = 1.0;
    // Bulges.
    r += bump([0.15, 1.0, 0.1], 0.22, 0.35); // dome
    r += bump([0.9, 0.35, -0.2], 0.42, 0.05); // right ear
    r += bump([-0.85, 0.3, -0.25], 0.36, 0.06); // left ear
    r += bump([0.05, -0.3, 1.0], 0.30, 0.07); // snout
    r += bump([0.0, -0.6, -1.0], 0.12, 0.2); // back of the neck
                                             // Concave pockets.
    r -= bump([0.42, 0.28, 0.86], 0.34, 0.03); // right eye socket
    r -= bump([-0.38, 0.3, 0.87], 0.30, 0.035); // left eye socket
    r -= bump([0.0, -0.85, 0.45], 0.18, 0.04); // chin dent
                                               // A sharp V crease (concave) and a sharp ridge (convex): |x| profiles across great circles.
    let crease = DVec3::new(1.0, 0.0, 0.35).normalize();
    r -= 0.14 * (-d.dot(crease).abs() / 0.07).exp() * (0.5 + 0.5 * d.y).max(0.0);
    let ridge = DVec3::new(0.0, 1.0, -0.55).normalize();
    r += 0.07 * (-d.dot(ridge).abs() / 0.05).exp();
    // Low ripple.
    r += 0.035 * (5.0 * d.x + 3.0 * d.y).sin() * (4.0 * d.z + 0.5).cos();
    r
}

/// A geodesic sphere: the icosahedron with each face split into `freq * freq` triangles on its
/// barycentric lattice, projected to the unit sphere. Returns unit directions and CCW-outward
/// triangles. Lattice points shared by faces are computed from a canonical key (the sorted
/// corner/weight pairs), so a shared vertex is one vertex and is bit-identical from every face.
fn geodesic_sphere(freq: u32) -> (Vec<DVec3>, Vec<u32>) {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let corners: [DVec3; 12] = [
        DVec3::new(-1.0, phi, 0.0),
        DVec3::new(1.0, phi, 0.0),
        DVec3::new(-1.0, -phi, 0.0),
        DVec3::new(1.0, -phi, 0.0),
        DVec3::new(0.0, -1.0, phi),
        DVec3::new(0.0, 1.0, phi),
        DVec3::new(0.0, -1.0, -phi),
        DVec3::new(0.0, 1.0, -phi),
        DVec3::new(phi, 0.0, -1.0),
        DVec3::new(phi, 0.0, 1.0),
        DVec3::new(-phi, 0.0, -1.0),
        DVec3::new(-phi, 0.0, 1.0),
    ];
    let mut faces: [[u32; 3]; 20] = [
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    // Make every face CCW seen from outside (whatever the table's convention).
    for f in &mut faces {
        let [a, b, c] = f.map(|i| corners[i as usize]);
        if (b - a).cross(c - a).dot(a + b + c) < 0.0 {
            f.swap(1, 2);
        }
    }

    let n = freq;
    let mut key_to_index: HashMap<Vec<(u32, u32)>, u32> = HashMap::new();
    let mut dirs = Vec::new();
    let mut vertex = |face: [u32; 3], a: u32, b: u32| -> u32 {
        // Weights: corner 0 gets n-a-b, corner 1 gets a, corner 2 gets b.
        let mut key: Vec<(u32, u32)> = [(face[0], n - a - b), (face[1], a), (face[2], b)]
            .into_iter()
            .filter(|&(_, w)| w > 0)
            .collect();
        key.sort_unstable();
        *key_to_index.entry(key.clone()).or_insert_with(|| {
            let p = key.iter().fold(DVec3::ZERO, |s, &(c, w)| {
                s + corners[c as usize] * (w as f64 / n as f64)
            });
            dirs.push(p.normalize());
            (dirs.len() - 1) as u32
        })
    };
    let mut indices = Vec::with_capacity((20 * n * n * 3) as usize);
    for face in faces {
        for a in 0..n {
            for b in 0..n - a {
                let p00 = vertex(face, a, b);
                let p10 = vertex(face, a + 1, b);
                let p01 = vertex(face, a, b + 1);
                indices.extend([p00, p10, p01]);
                if a + b + 1 < n {
                    let p11 = vertex(face, a + 1, b + 1);
                    indices.extend([p10, p11, p01]);
                }
            }
        }
    }
    (dirs, indices)
}

// ------------------------------------------------------------------------------------------
// showcase
// ------------------------------------------------------------------------------------------

/// The showcase's planes, in the blob's units: the back wall is the plane z = BACK_Z (facing
/// +z), the left wall x = LEFT_X (facing +x); the floor runs from the walls to FAR_EDGE in x and
/// z, the walls up to WALL_HEIGHT above it. The blob sinks SINK into the floor (below its lowest
/// vertex), so that it rests on it with a contact crease rather than floating.
mod showcase_dims {
    pub const BACK_Z: f64 = -2.0;
    pub const LEFT_X: f64 = -2.2;
    pub const FAR_EDGE: f64 = 8.0;
    pub const WALL_HEIGHT: f64 = 5.0;
    pub const SINK: f64 = 0.04;
}

/// The [`blob`] resting on a floor in front of a wall corner, **986 triangles**: the blob as it
/// is (welded, smooth normals), then the floor and the back and left walls, two triangles each
/// with face normals and positions of their own. With the AO radius of 2 units the floor
/// darkens under the blob (contact occlusion), the walls behind it, and the three creases of the
/// corner; PN tessellation rounds the blob and leaves the planes flat (a triangle whose normals
/// are its face normal stays planar).
pub fn showcase() -> Mesh {
    use showcase_dims::*;
    let mut mesh = blob();
    let floor_y = mesh.bounds().0.y as f64 + SINK;
    let top = floor_y + WALL_HEIGHT;
    let mut planes = Builder::default();
    planes.quad_facing(
        [
            DVec3::new(LEFT_X, floor_y, BACK_Z),
            DVec3::new(FAR_EDGE, floor_y, BACK_Z),
            DVec3::new(FAR_EDGE, floor_y, FAR_EDGE),
            DVec3::new(LEFT_X, floor_y, FAR_EDGE),
        ],
        DVec3::Y,
    );
    planes.quad_facing(
        [
            DVec3::new(LEFT_X, floor_y, BACK_Z),
            DVec3::new(FAR_EDGE, floor_y, BACK_Z),
            DVec3::new(FAR_EDGE, top, BACK_Z),
            DVec3::new(LEFT_X, top, BACK_Z),
        ],
        DVec3::Z,
    );
    planes.quad_facing(
        [
            DVec3::new(LEFT_X, floor_y, BACK_Z),
            DVec3::new(LEFT_X, floor_y, FAR_EDGE),
            DVec3::new(LEFT_X, top, FAR_EDGE),
            DVec3::new(LEFT_X, top, BACK_Z),
        ],
        DVec3::X,
    );
    let base = mesh.positions.len() as u32;
    mesh.positions.extend(planes.mesh.positions);
    mesh.normals.extend(planes.mesh.normals);
    mesh.indices
        .extend(planes.mesh.indices.iter().map(|i| base + i));
    mesh
}

/// Suggested camera for [`showcase`]: in front of the blob, to the right and above, looking
/// into the corner so that the floor under the blob and both walls are in view.
pub fn showcase_camera() -> CameraDesc {
    CameraDesc {
        eye: [2.2, 1.4, 4.6],
        target: [-0.4, -0.3, -0.4],
        ..CameraDesc::default()
    }
}

// ------------------------------------------------------------------------------------------
// hall
// ------------------------------------------------------------------------------------------

/// Hall dimensions, in metres (1 unit = 1 m), Y up, floor at y = 0, centred on x and z.
pub mod hall_dims {
    /// Inner length (x), width (z) and height (y) of the hall.
    pub const LENGTH: f64 = 30.0;
    pub const WIDTH: f64 = 15.0;
    pub const HEIGHT: f64 = 15.0;
    /// The two arcades stand at z = ±ARCADE_Z; columns every COLUMN_SPACING along x.
    pub const ARCADE_Z: f64 = 4.0;
    pub const COLUMNS_PER_ROW: usize = 8;
    pub const COLUMN_SPACING: f64 = 3.6;
    /// Top of a column's capital: where the arches spring.
    pub const SPRING_Y: f64 = 6.6;
}

/// A part of a built-in scene, for error figures per region: the hall's floor (and dais),
/// walls (side and end walls, ceiling, pilasters, the arcades' spandrel walls and cornices),
/// columns (with plinths, mouldings and capitals), arches (the arcades' arches and the ribs)
/// and pews.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Region {
    #[default]
    Floor,
    Walls,
    Columns,
    Arches,
    Pews,
}

impl Region {
    pub const ALL: [Region; 5] = [
        Region::Floor,
        Region::Walls,
        Region::Columns,
        Region::Arches,
        Region::Pews,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Region::Floor => "floor",
            Region::Walls => "walls",
            Region::Columns => "columns",
            Region::Arches => "arches",
            Region::Pews => "pews",
        }
    }
}

/// An AO-heavy hall, **74 322 triangles**, in metres: a 30 × 15 m floor with 15 m high walls and
/// a flat ceiling (all seen from inside), a two-step dais at the +x end, two arcades of 8 fluted
/// columns (square stepped plinths, torus mouldings, flared capitals under square abaci) carrying
/// 7 semicircular extruded arches each under a solid spandrel wall with a cornice, transverse
/// arch ribs across the nave and over the aisles onto stepped wall pilasters, and 32 pews. The
/// plinth/floor, column/pew and rib/wall junctions are where the thesis' Figure 7 shows AO
/// bleeding.
///
/// Normals are face normals (flat shading): every planar facet has its own vertices; coplanar
/// neighbours with the same normal share them. The mesh is not closed (the walls are seen from
/// inside only).
pub fn hall() -> Mesh {
    hall_parts().mesh.weld_identical()
}

/// The hall's facets before welding (welding keeps the triangle order), each triangle tagged
/// with its [`Region`].
fn hall_parts() -> Builder {
    use hall_dims::*;
    let mut b = Builder::default();
    let (hx, hz) = (LENGTH / 2.0, WIDTH / 2.0);

    // Floor, walls and ceiling, 1 m grids, all facing into the hall.
    b.region = Region::Floor;
    b.grid(
        DVec3::new(-hx, 0.0, hz),
        DVec3::new(LENGTH, 0.0, 0.0),
        DVec3::new(0.0, 0.0, -WIDTH),
        30,
        15,
    );
    b.region = Region::Walls;
    b.grid(
        DVec3::new(-hx, HEIGHT, -hz),
        DVec3::new(LENGTH, 0.0, 0.0),
        DVec3::new(0.0, 0.0, WIDTH),
        30,
        15,
    );
    b.grid(
        DVec3::new(-hx, 0.0, -hz),
        DVec3::new(LENGTH, 0.0, 0.0),
        DVec3::new(0.0, HEIGHT, 0.0),
        30,
        15,
    );
    b.grid(
        DVec3::new(hx, 0.0, hz),
        DVec3::new(-LENGTH, 0.0, 0.0),
        DVec3::new(0.0, HEIGHT, 0.0),
        30,
        15,
    );
    b.grid(
        DVec3::new(-hx, 0.0, hz),
        DVec3::new(0.0, 0.0, -WIDTH),
        DVec3::new(0.0, HEIGHT, 0.0),
        15,
        15,
    );
    b.grid(
        DVec3::new(hx, 0.0, -hz),
        DVec3::new(0.0, 0.0, WIDTH),
        DVec3::new(0.0, HEIGHT, 0.0),
        15,
        15,
    );

    // Dais at the +x end of the nave, between the arcades: two steps.
    b.region = Region::Floor;
    b.box_(DVec3::new(9.5, 0.0, -3.3), DVec3::new(hx, 0.2, 3.3));
    b.box_(DVec3::new(10.5, 0.2, -3.0), DVec3::new(hx, 0.4, 3.0));

    let column_x = |i: usize| {
        -(COLUMNS_PER_ROW as f64 - 1.0) * COLUMN_SPACING / 2.0 + i as f64 * COLUMN_SPACING
    };
    for side in [-1.0, 1.0] {
        let z = side * ARCADE_Z;
        b.region = Region::Columns;
        for i in 0..COLUMNS_PER_ROW {
            b.column(column_x(i), z);
        }
        // Arcade: arches between neighbouring columns, under a spandrel wall.
        let x0 = column_x(0);
        let x1 = column_x(COLUMNS_PER_ROW - 1);
        b.region = Region::Arches;
        for i in 0..COLUMNS_PER_ROW - 1 {
            b.arcade_bay(column_x(i), COLUMN_SPACING, z);
        }
        b.region = Region::Walls;
        let top = SPRING_Y + COLUMN_SPACING / 2.0 + 1.0;
        // Ends of the arcade wall, and its top and cornice.
        b.quad_facing(
            [
                DVec3::new(x0, SPRING_Y, z - 0.4),
                DVec3::new(x0, SPRING_Y, z + 0.4),
                DVec3::new(x0, top, z + 0.4),
                DVec3::new(x0, top, z - 0.4),
            ],
            DVec3::NEG_X,
        );
        b.quad_facing(
            [
                DVec3::new(x1, SPRING_Y, z - 0.4),
                DVec3::new(x1, SPRING_Y, z + 0.4),
                DVec3::new(x1, top, z + 0.4),
                DVec3::new(x1, top, z - 0.4),
            ],
            DVec3::X,
        );
        b.box_(
            DVec3::new(x0 - 0.25, top, z - 0.55),
            DVec3::new(x1 + 0.25, top + 0.3, z + 0.55),
        );
        b.box_(
            DVec3::new(x0 - 0.1, top + 0.3, z - 0.45),
            DVec3::new(x1 + 0.1, top + 0.45, z + 0.45),
        );
        // Pilasters on the side wall opposite each column, and aisle ribs onto them.
        let wall_z = side * hz;
        for i in 0..COLUMNS_PER_ROW {
            let x = column_x(i);
            let zi = wall_z - side * 0.35;
            b.region = Region::Walls;
            b.box_sorted(
                DVec3::new(x - 0.6, 0.0, wall_z),
                DVec3::new(x + 0.6, 0.35, zi - side * 0.25),
            );
            b.box_sorted(
                DVec3::new(x - 0.45, 0.35, wall_z),
                DVec3::new(x + 0.45, SPRING_Y, zi),
            );
            b.box_sorted(
                DVec3::new(x - 0.6, SPRING_Y - 0.3, wall_z),
                DVec3::new(x + 0.6, SPRING_Y, zi - side * 0.35),
            );
            // Aisle rib from the column's abacus to the pilaster's capital: its feet are the
            // 0.3 m next to the outer ends za and zb.
            let (za, zb) = (z + side * 0.3, zi);
            b.region = Region::Arches;
            let (zc, span) = ((za + zb) / 2.0, (zb - za).abs());
            b.arch_rib(
                DVec3::new(x, SPRING_Y, zc),
                DVec3::Z,
                span / 2.0 - 0.3,
                0.3,
                0.25,
                32,
            );
        }
    }
    // Transverse ribs across the nave, one per column pair, standing on the cornices (their
    // feet span z = ±(ARCADE_Z - 0.4)..±ARCADE_Z).
    let cornice_top = SPRING_Y + COLUMN_SPACING / 2.0 + 1.0 + 0.45;
    b.region = Region::Arches;
    for i in 0..COLUMNS_PER_ROW {
        b.arch_rib(
            DVec3::new(column_x(i), cornice_top, 0.0),
            DVec3::Z,
            ARCADE_Z - 0.4,
            0.4,
            0.3,
            64,
        );
    }
    // Pews in the nave, two per row either side of a central aisle.
    b.region = Region::Pews;
    for row in 0..16 {
        let x = -11.0 + row as f64 * 1.2;
        for side in [-1.0, 1.0] {
            b.pew(x, side * 0.9, side * 3.2);
        }
    }
    b
}

/// Suggested camera for [`hall`]: standing in the central aisle behind the pews at the -x end,
/// eye height 1.7 m, looking down the nave and slightly up at the arches.
pub fn hall_camera() -> CameraDesc {
    CameraDesc {
        eye: [-13.5, 1.7, -0.4],
        target: [8.0, 4.5, 1.2],
        ..CameraDesc::default()
    }
}

/// A torus moulding: at height `y`, ring radius `big`, tube radius `small`, `segments` around
/// the axis and `tube` steps over the tube's outer half.
#[derive(Debug, Clone, Copy)]
struct Torus {
    y: f64,
    big: f64,
    small: f64,
    segments: u32,
    tube: u32,
}

/// Emits flat-shaded facets: each facet gets its own vertices and its face normal.
#[derive(Default)]
struct Builder {
    mesh: Mesh,
    /// The region of each triangle, and the one the next facets get.
    regions: Vec<Region>,
    region: Region,
}

impl Builder {
    /// A planar quad p0..p3, counter-clockwise seen from its front; normal from the diagonals
    /// (exact for axis-aligned quads, so coplanar neighbours weld).
    fn quad(&mut self, p: [DVec3; 4]) {
        let n = (p[2] - p[0]).cross(p[3] - p[1]);
        let len = n.length();
        if len.is_nan() || len <= 0.0 {
            return; // degenerate: nothing to see
        }
        let n = (n / len).as_vec3();
        let base = self.mesh.positions.len() as u32;
        for q in p {
            self.mesh.positions.push(q.as_vec3());
            self.mesh.normals.push(n);
        }
        self.mesh
            .indices
            .extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        self.regions.extend([self.region; 2]);
    }

    /// A planar quad whose front faces `toward` (its winding is reversed if needed).
    fn quad_facing(&mut self, mut p: [DVec3; 4], toward: DVec3) {
        if (p[2] - p[0]).cross(p[3] - p[1]).dot(toward) < 0.0 {
            p.reverse();
        }
        self.quad(p);
    }

    /// A `nu × nv` grid of quads over the parallelogram `o + s·u + t·v`, front side u × v.
    fn grid(&mut self, o: DVec3, u: DVec3, v: DVec3, nu: u32, nv: u32) {
        let at = |i: u32, j: u32| o + u * (i as f64 / nu as f64) + v * (j as f64 / nv as f64);
        for j in 0..nv {
            for i in 0..nu {
                self.quad([at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
            }
        }
    }

    /// An axis-aligned box from `lo` to `hi` (any corner order), six outward faces.
    fn box_sorted(&mut self, a: DVec3, b: DVec3) {
        self.box_(a.min(b), a.max(b));
    }

    /// An axis-aligned box `lo..hi`, six outward faces (five when it stands on the floor).
    fn box_(&mut self, lo: DVec3, hi: DVec3) {
        let c = |x: bool, y: bool, z: bool| {
            DVec3::new(
                if x { hi.x } else { lo.x },
                if y { hi.y } else { lo.y },
                if z { hi.z } else { lo.z },
            )
        };
        let (f, t) = (false, true);
        self.quad([c(t, f, f), c(t, t, f), c(t, t, t), c(t, f, t)]); // +x
        self.quad([c(f, f, f), c(f, f, t), c(f, t, t), c(f, t, f)]); // -x
        self.quad([c(f, t, f), c(f, t, t), c(t, t, t), c(t, t, f)]); // +y
        if lo.y != 0.0 {
            // A box standing on the floor has no bottom: it would only z-fight with the floor.
            self.quad([c(f, f, f), c(t, f, f), c(t, f, t), c(f, f, t)]); // -y
        }
        self.quad([c(f, f, t), c(t, f, t), c(t, t, t), c(f, t, t)]); // +z
        self.quad([c(f, f, f), c(f, t, f), c(t, t, f), c(t, f, f)]); // -z
    }

    /// A surface of revolution around the vertical axis through (cx, cz): `profile` lists
    /// (radius, y) from bottom to top, `segments` around; `radius_mod(k)` scales the radius at
    /// the k-th meridian (fluting). Faces outward (for a profile going up).
    fn lathe(
        &mut self,
        cx: f64,
        cz: f64,
        profile: &[(f64, f64)],
        segments: u32,
        radius_mod: impl Fn(u32) -> f64,
    ) {
        let at = |k: u32, (r, y): (f64, f64)| {
            let a = std::f64::consts::TAU * (k % segments) as f64 / segments as f64;
            let r = r * radius_mod(k % segments);
            DVec3::new(cx + r * a.cos(), y, cz - r * a.sin())
        };
        for w in profile.windows(2) {
            for k in 0..segments {
                let p = [at(k, w[0]), at(k + 1, w[0]), at(k + 1, w[1]), at(k, w[1])];
                let mid = (p[0] + p[1] + p[2] + p[3]) / 4.0;
                self.quad_facing(p, DVec3::new(mid.x - cx, 0.0, mid.z - cz));
            }
        }
    }

    /// A torus moulding around the vertical axis through (cx, cz).
    fn torus(&mut self, cx: f64, cz: f64, torus: Torus) {
        let Torus {
            y,
            big,
            small,
            segments: seg,
            tube,
        } = torus;
        // Only the outer, visible part: from straight down to straight up around the outside.
        let profile: Vec<(f64, f64)> = (0..=tube)
            .map(|j| {
                let a =
                    -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * j as f64 / tube as f64;
                (big + small * a.cos(), y + small * a.sin())
            })
            .collect();
        self.lathe(cx, cz, &profile, seg, |_| 1.0);
    }

    /// A column standing on the floor at (x, z): stepped plinth, base torus, fluted shaft,
    /// necking torus, flared capital, two-step abacus; its top is at [`hall_dims::SPRING_Y`].
    fn column(&mut self, x: f64, z: f64) {
        let sq =
            |h: f64, y0: f64, y1: f64| (DVec3::new(x - h, y0, z - h), DVec3::new(x + h, y1, z + h));
        for (h, y0, y1) in [(0.62, 0.0, 0.3), (0.52, 0.3, 0.5), (0.44, 0.5, 0.62)] {
            let (lo, hi) = sq(h, y0, y1);
            self.box_(lo, hi);
        }
        // Tube circles inside the flutes' grooves, so no gap shows the torus' inside.
        self.torus(
            x,
            z,
            Torus {
                y: 0.68,
                big: 0.27,
                small: 0.09,
                segments: 40,
                tube: 8,
            },
        );
        // Fluted shaft, slight entasis: 40 meridians alternating ridge/groove (20 flutes), 22 rings.
        let rings = 22;
        let profile: Vec<(f64, f64)> = (0..=rings)
            .map(|j| {
                let t = j as f64 / rings as f64;
                (0.3 * (1.0 - 0.08 * t * t), 0.62 + t * (5.5 - 0.62))
            })
            .collect();
        self.lathe(x, z, &profile, 40, |k| if k % 2 == 0 { 1.0 } else { 0.93 });
        self.torus(
            x,
            z,
            Torus {
                y: 5.54,
                big: 0.25,
                small: 0.05,
                segments: 40,
                tube: 6,
            },
        );
        // Flared capital (bell), then abacus.
        let bell: Vec<(f64, f64)> = (0..=6)
            .map(|j| {
                let t = j as f64 / 6.0;
                (0.28 + 0.24 * t * t, 5.5 + 0.6 * t)
            })
            .collect();
        self.lathe(x, z, &bell, 40, |_| 1.0);
        let (lo, hi) = sq(0.55, 6.1, 6.45);
        self.box_(lo, hi);
        let (lo, hi) = sq(0.6, 6.45, hall_dims::SPRING_Y);
        self.box_(lo, hi);
    }

    /// One bay of an arcade in the plane z = `z`: from the column at `x0` to the one at
    /// `x0 + span`, a semicircular arch (48 segments) springing at [`hall_dims::SPRING_Y`], its
    /// intrados, and the spandrel wall up to SPRING_Y + span/2 + 1 on both sides, 0.8 m thick.
    fn arcade_bay(&mut self, x0: f64, span: f64, z: f64) {
        const SEG: u32 = 48;
        let depth = 0.4;
        let xm = x0 + span / 2.0;
        let y0 = hall_dims::SPRING_Y;
        let ri = span / 2.0 - 0.45;
        let (half, height) = (span / 2.0, span / 2.0 + 1.0);
        let inner = |s: u32| {
            let a = std::f64::consts::PI * s as f64 / SEG as f64;
            (xm + ri * a.cos(), y0 + ri * a.sin())
        };
        // The outer boundary (right side up, top leftwards, left side down), 14 + 20 + 14
        // segments so that the rectangle's corners are segment ends.
        let outer = |s: u32| -> (f64, f64) {
            if s <= 14 {
                (xm + half, y0 + height * s as f64 / 14.0)
            } else if s <= 34 {
                (xm + half - 2.0 * half * (s - 14) as f64 / 20.0, y0 + height)
            } else {
                (xm - half, y0 + height * (1.0 - (s - 34) as f64 / 14.0))
            }
        };
        for s in 0..SEG {
            let (i0, i1, o0, o1) = (inner(s), inner(s + 1), outer(s), outer(s + 1));
            for zs in [-1.0, 1.0] {
                let zz = z + zs * depth;
                let p = |(x, y): (f64, f64)| DVec3::new(x, y, zz);
                self.quad_facing([p(i0), p(o0), p(o1), p(i1)], DVec3::new(0.0, 0.0, zs));
            }
            // Intrados, facing the arch's centre.
            let q = |(x, y): (f64, f64), zs: f64| DVec3::new(x, y, z + zs * depth);
            let mid = DVec3::new((i0.0 + i1.0) / 2.0, (i0.1 + i1.1) / 2.0, z);
            self.quad_facing(
                [q(i0, -1.0), q(i1, -1.0), q(i1, 1.0), q(i0, 1.0)],
                DVec3::new(xm, y0, z) - mid,
            );
            // Top of the wall.
            if (14..34).contains(&s) {
                self.quad_facing([q(o0, -1.0), q(o1, -1.0), q(o1, 1.0), q(o0, 1.0)], DVec3::Y);
            }
        }
    }

    /// A free-standing semicircular rib (an extruded annulus, all four sides) in the vertical
    /// plane through `centre` spanned by Y and `across` (unit, horizontal): intrados radius `r`,
    /// radial thickness `t`, half-depth `d` along the horizontal normal of the plane.
    fn arch_rib(&mut self, centre: DVec3, across: DVec3, r: f64, t: f64, d: f64, seg: u32) {
        let depth_dir = DVec3::Y.cross(across).normalize() * d;
        let ring = |s: u32, rad: f64| {
            let a = std::f64::consts::PI * s as f64 / seg as f64;
            centre + across * (rad * a.cos()) + DVec3::Y * (rad * a.sin())
        };
        for s in 0..seg {
            let (i0, i1) = (ring(s, r), ring(s + 1, r));
            let (o0, o1) = (ring(s, r + t), ring(s + 1, r + t));
            let mid = (i0 + i1) / 2.0;
            let radial = mid - centre;
            self.quad_facing(
                [
                    i0 - depth_dir,
                    i1 - depth_dir,
                    i1 + depth_dir,
                    i0 + depth_dir,
                ],
                -radial,
            );
            self.quad_facing(
                [
                    o0 - depth_dir,
                    o1 - depth_dir,
                    o1 + depth_dir,
                    o0 + depth_dir,
                ],
                radial,
            );
            self.quad_facing(
                [
                    i0 + depth_dir,
                    i1 + depth_dir,
                    o1 + depth_dir,
                    o0 + depth_dir,
                ],
                depth_dir,
            );
            self.quad_facing(
                [
                    i0 - depth_dir,
                    i1 - depth_dir,
                    o1 - depth_dir,
                    o0 - depth_dir,
                ],
                -depth_dir,
            );
        }
        // Feet of the rib (where it rests on a capital) are hidden; no caps.
    }

    /// A pew at x, from z = za to z = zb, facing +x (the dais): seat, back rest, two end
    /// panels, a kneeler in front.
    fn pew(&mut self, x: f64, za: f64, zb: f64) {
        let (z0, z1) = (za.min(zb), za.max(zb));
        self.box_(
            DVec3::new(x - 0.2, 0.42, z0 + 0.05),
            DVec3::new(x + 0.2, 0.47, z1 - 0.05),
        );
        self.box_(
            DVec3::new(x - 0.23, 0.47, z0 + 0.05),
            DVec3::new(x - 0.18, 0.95, z1 - 0.05),
        );
        for zp in [z0, z1 - 0.05] {
            self.box_(
                DVec3::new(x - 0.22, 0.0, zp),
                DVec3::new(x + 0.25, 0.9, zp + 0.05),
            );
        }
        self.box_(
            DVec3::new(x + 0.35, 0.0, z0 + 0.05),
            DVec3::new(x + 0.5, 0.15, z1 - 0.05),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn blob_counts() {
        let m = blob();
        assert_eq!(m.triangle_count(), BLOB_TRIANGLES);
        assert_eq!(m.vertex_count(), BLOB_VERTICES);
        assert_eq!(m.distinct_position_count(), BLOB_VERTICES);
        m.validate("blob").unwrap();
    }

    #[test]
    fn showcase_is_the_blob_on_flat_planes_that_share_no_position_with_it() {
        let m = showcase();
        assert_eq!(m.triangle_count(), SHOWCASE_TRIANGLES);
        m.validate("showcase").unwrap();
        let blob = blob();
        assert_eq!(m.positions[..BLOB_VERTICES], blob.positions[..]);
        assert_eq!(m.normals[..BLOB_VERTICES], blob.normals[..]);
        let floor_y = blob.bounds().0.y;
        let planar = &m.indices[3 * BLOB_TRIANGLES..];
        for t in planar.chunks_exact(3) {
            let [p, q, r] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
            let face = (q - p).cross(r - p).normalize();
            // Face normals (PN keeps such a triangle planar), and one of the three planes.
            for &i in t {
                assert!(i as usize >= BLOB_VERTICES);
                assert!((m.normals[i as usize] - face).length() < 1e-6, "{face}");
            }
            assert!([Vec3::Y, Vec3::Z, Vec3::X].contains(&face), "{face}");
        }
        // The blob sinks into the floor a little: it touches it, no gap.
        let floor = m.positions[BLOB_VERTICES].y;
        assert!(
            floor > floor_y && floor - floor_y < 0.1,
            "{floor} vs {floor_y}"
        );
        // The camera sees the blob from in front, the walls behind it.
        let cam = showcase_camera();
        cam.validate("showcase").unwrap();
        assert!(cam.eye[2] > blob.bounds().1.z && cam.eye[1] > floor);
    }

    #[test]
    fn hall_counts() {
        let m = hall();
        assert_eq!(m.triangle_count(), HALL_TRIANGLES);
        m.validate("hall").unwrap();
    }

    #[test]
    fn every_hall_triangle_has_a_region_and_every_region_triangles() {
        let regions = BuiltinMesh::Hall.regions().unwrap();
        assert_eq!(regions.len(), HALL_TRIANGLES);
        let m = hall();
        for r in Region::ALL {
            let tris: Vec<usize> = (0..regions.len()).filter(|&t| regions[t] == r).collect();
            assert!(!tris.is_empty(), "{} has no triangles", r.name());
            // Floor triangles lie at floor or dais height; pews' within a pew's height.
            let max_y = tris
                .iter()
                .flat_map(|&t| &m.indices[3 * t..3 * t + 3])
                .map(|&v| m.positions[v as usize].y)
                .fold(f32::MIN, f32::max);
            match r {
                Region::Floor => assert!(max_y <= 0.4 + 1e-5, "floor up to {max_y}"),
                Region::Pews => assert!(max_y < 1.2, "pews up to {max_y}"),
                _ => assert!(max_y > 5.0, "{} up to {max_y}", r.name()),
            }
        }
        assert!(BuiltinMesh::Blob.regions().is_none());
    }
}
