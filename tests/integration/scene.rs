//! Scene layer: OBJ loading (good, broken, empty files), welding and normals on Suzanne, the
//! built-in meshes, and scene descriptions.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::Vec3;
use portloss::scene::procedural::{
    self, BLOB_TRIANGLES, BLOB_VERTICES, HALL_TRIANGLES, SHOWCASE_TRIANGLES,
};
use portloss::scene::{
    load_obj, AoMethod, BuiltinMesh, Mesh, MeshSource, NormalSource, Scene, SceneError,
};
use portloss::tess::{TessMode, TessOptions};

/// The thesis' meshes: Suzanne ships in `assets/`; Sibenik does not (assets/README.md says why
/// and where to get it), so its test is ignored unless the file is put there.
const SUZANNE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/suzanne.obj");
const SIBENIK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/sibenik.obj");

/// Welded vertex count of Suzanne: the file has 507 `v` lines, but lines 153 and 154 repeat
/// the positions of lines 24 and 25 (vertices 149/150 = 20/21), and faces use both copies, so a
/// weld by OBJ index would leave those seams open. Welding by position gives 505.
const SUZANNE_WELDED_VERTICES: usize = 505;

/// A mesh of `assets/`; missing is a failure, not a skip.
fn asset(path: &str) -> &Path {
    let p = Path::new(path);
    assert!(p.is_file(), "{path} is missing (see assets/README.md)");
    p
}

fn write(dir: &Path, name: &str, text: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// A unit cube of 6 quads with per-face normals, as Blender writes it.
const CUBE: &str = "\
mtllib cube.mtl
o Cube
v 1 1 -1
v 1 -1 -1
v 1 1 1
v 1 -1 1
v -1 1 -1
v -1 -1 -1
v -1 1 1
v -1 -1 1
vn 0 1 0
vn 0 0 1
vn -1 0 0
vn 0 -1 0
vn 1 0 0
vn 0 0 -1
usemtl Material
s off
f 1//1 5//1 7//1 3//1
f 4//2 3//2 7//2 8//2
f 8//3 7//3 5//3 6//3
f 6//4 2//4 4//4 8//4
f 2//5 1//5 3//5 4//5
f 6//6 5//6 1//6 2//6
";

/// Number of positions (bit-identical) that carry more than one distinct normal.
fn positions_with_several_normals(m: &Mesh) -> usize {
    let mut by_pos: HashMap<[u32; 3], Vec<[u32; 3]>> = HashMap::new();
    for (p, n) in m.positions.iter().zip(&m.normals) {
        let key = p.to_array().map(f32::to_bits);
        let nk = n.to_array().map(f32::to_bits);
        let e = by_pos.entry(key).or_default();
        if !e.contains(&nk) {
            e.push(nk);
        }
    }
    by_pos.values().filter(|v| v.len() > 1).count()
}

#[test]
fn obj_good_file_quads_triangulated() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "cube.mtl", "newmtl Material\nKd 0.8 0.8 0.8\n");
    let p = write(dir.path(), "cube.obj", CUBE);
    let m = load_obj(&p).unwrap();
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    assert!(m.had_normals);
    assert_eq!(m.mesh.triangle_count(), 12);
    assert_eq!(
        m.mesh.vertex_count(),
        24,
        "split normals kept: 4 vertices a face"
    );
    assert_eq!(m.source, p.display().to_string());
    assert!((m.mesh.signed_volume() - 8.0).abs() < 1e-9);
    m.mesh.validate("cube").unwrap();
    // Welded and rebuilt: one normal per corner.
    let mut w = m.mesh.weld_by_position();
    w.rebuild_normals_area_weighted();
    assert_eq!(w.vertex_count(), 8);
}

#[test]
fn obj_missing_mtl_is_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "cube.obj", CUBE);
    let m = load_obj(&p).unwrap();
    assert_eq!(m.warnings.len(), 1, "{:?}", m.warnings);
    let w = &m.warnings[0];
    assert!(w.contains("cube.mtl") && w.contains("not found"), "{w}");
    assert!(w.starts_with(&format!("{}:1:", p.display())), "{w}");
}

#[test]
fn obj_bad_index_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let text = CUBE.replace("f 8//3 7//3 5//3 6//3", "f 8//3 7//3 5//3 9//3");
    let p = write(dir.path(), "bad.obj", text);
    let e = load_obj(&p).unwrap_err();
    let msg = e.to_string();
    assert_eq!(e.line(), Some(21), "{msg}");
    assert!(msg.starts_with(&format!("{}:21: ", p.display())), "{msg}");
    assert!(
        msg.contains("vertex 9") && msg.contains("8 vertices"),
        "{msg}"
    );

    let p = write(
        dir.path(),
        "zero.obj",
        CUBE.replace("f 2//5 1//5", "f 2//5 0//5"),
    );
    let msg = load_obj(&p).unwrap_err().to_string();
    assert!(msg.contains("zero.obj:23: "), "{msg}");
    assert!(msg.contains("vertex 0"), "{msg}");

    let p = write(
        dir.path(),
        "vn.obj",
        CUBE.replace("f 6//6 5//6", "f 6//7 5//6"),
    );
    let msg = load_obj(&p).unwrap_err().to_string();
    assert!(
        msg.contains("vn.obj:24: ") && msg.contains("normal 7"),
        "{msg}"
    );
}

#[test]
fn obj_nan_coordinate_names_file_and_line() {
    let dir = tempfile::tempdir().unwrap();
    for (bad, what) in [
        ("nan", "non-finite"),
        ("inf", "non-finite"),
        ("1.0.0", "not a number"),
    ] {
        let p = write(
            dir.path(),
            "nan.obj",
            CUBE.replace("v -1 1 1", &format!("v -1 {bad} 1")),
        );
        let e = load_obj(&p).unwrap_err();
        let msg = e.to_string();
        assert_eq!(e.line(), Some(9), "{msg}");
        assert!(msg.starts_with(&format!("{}:9: ", p.display())), "{msg}");
        assert!(msg.contains(what), "{msg}");
    }
    let p = write(
        dir.path(),
        "nvn.obj",
        CUBE.replace("vn -1 0 0", "vn NaN 0 0"),
    );
    let msg = load_obj(&p).unwrap_err().to_string();
    assert!(msg.contains("nvn.obj:13: "), "{msg}");
}

#[test]
fn obj_empty_missing_and_unreadable() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text) in [
        ("empty.obj", ""),
        ("comments.obj", "# just a comment\n\n"),
        ("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"),
    ] {
        let p = write(dir.path(), name, text);
        let msg = load_obj(&p).unwrap_err().to_string();
        assert!(msg.starts_with(&p.display().to_string()), "{msg}");
        assert!(msg.contains("empty mesh"), "{msg}");
    }
    let missing = dir.path().join("nope.obj");
    let e = load_obj(&missing).unwrap_err();
    assert!(matches!(e, SceneError::NotFound { .. }), "{e}");
    assert!(
        e.to_string().contains(&missing.display().to_string()),
        "{e}"
    );
    // A directory is not readable as an OBJ file.
    let e = load_obj(dir.path()).unwrap_err();
    assert!(
        e.to_string().contains(&dir.path().display().to_string()),
        "{e}"
    );
    // Not UTF-8.
    let p = write(dir.path(), "bin.obj", b"v 0 0 0\nv 1 \xff 0\n");
    let msg = load_obj(&p).unwrap_err().to_string();
    assert!(
        msg.contains("bin.obj:2: ") && msg.contains("UTF-8"),
        "{msg}"
    );
}

#[test]
fn obj_garbage_and_truncated_files_never_panic() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    for i in 0..60 {
        let len = (next() % 4096) as usize;
        let bytes: Vec<u8> = (0..len).map(|_| next() as u8).collect();
        let p = write(dir.path(), &format!("g{i}.obj"), bytes);
        let _ = load_obj(&p);
    }
    let source = std::fs::read(asset(SUZANNE)).unwrap();
    let mut cuts: Vec<usize> = (0..source.len()).step_by(source.len() / 97 + 1).collect();
    cuts.push(source.len() - 1);
    for cut in cuts {
        let p = write(dir.path(), "cut.obj", &source[..cut]);
        match load_obj(&p) {
            Ok(m) => m.mesh.validate("cut").unwrap(),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
    // Flip bytes of a good file.
    for i in 0..200 {
        let mut b = source.clone();
        let k = (next() as usize) % b.len();
        b[k] = next() as u8;
        let p = write(dir.path(), &format!("flip{}.obj", i % 4), b);
        if let Ok(m) = load_obj(&p) {
            m.mesh.validate("flip").unwrap();
        }
    }
}

#[test]
fn suzanne_welding_gives_one_normal_per_position() {
    let path = asset(SUZANNE);
    let loaded = load_obj(path).unwrap();
    assert!(loaded.had_normals);
    assert_eq!(loaded.mesh.triangle_count(), 968);
    // monkey.mtl is referenced but not there.
    assert!(
        loaded.warnings.iter().any(|w| w.contains("monkey.mtl")),
        "{:?}",
        loaded.warnings
    );
    // The file splits normals at (nearly) every position: flat normals per face.
    let seams = positions_with_several_normals(&loaded.mesh);
    assert!(seams > 400, "{seams} positions with several normals");
    assert!(loaded.mesh.vertex_count() > SUZANNE_WELDED_VERTICES);

    let mut w = loaded.mesh.weld_by_position();
    w.rebuild_normals_area_weighted();
    assert_eq!(w.vertex_count(), SUZANNE_WELDED_VERTICES);
    assert_eq!(
        w.distinct_position_count(),
        w.vertex_count(),
        "no two vertices share a position"
    );
    assert_eq!(w.normals.len(), w.positions.len());
    assert_eq!(positions_with_several_normals(&w), 0);
    assert_eq!(w.triangle_count(), 968);
    for n in &w.normals {
        assert!((n.length() - 1.0).abs() < 1e-5, "{n}");
    }
    w.validate("suzanne").unwrap();
    // Normals point outward on the whole: Suzanne is closed enough for a positive volume.
    assert!(w.signed_volume() > 0.0);

    // The same through a tessellating scene description.
    let dir = tempfile::tempdir().unwrap();
    let toml = format!(
        "[mesh]\nobj = {:?}\n[needs]\ntessellation = {{ levels = [1] }}\n",
        path.display().to_string()
    );
    let scene = Scene::from_toml_file(write(dir.path(), "suz.toml", toml)).unwrap();
    assert!(scene.frame_camera);
    let prep = scene.load_mesh().unwrap();
    assert_eq!(prep.normals, NormalSource::RebuiltAreaWeighted);
    assert_eq!(prep.mesh, w);
    assert!(prep.warnings.iter().any(|w| w.contains("monkey.mtl")));
    // Framed: the whole mesh is on screen.
    let vp = prep.camera.view_projection(scene.aspect());
    for p in &prep.mesh.positions {
        let ndc = vp.project_point3(*p);
        assert!(ndc.abs().max_element() <= 1.0, "{p} -> {ndc}");
    }
    // Without tessellation the file's split normals stay.
    let scene = Scene::from_toml_str(
        &format!("[mesh]\nobj = {:?}\n", path.display().to_string()),
        "inline",
        Path::new("/"),
        "suz",
    )
    .unwrap();
    let prep = scene.load_mesh().unwrap();
    assert_eq!(prep.normals, NormalSource::FromFile);
    assert_eq!(prep.mesh, loaded.mesh);
}

#[test]
#[ignore = "needs assets/sibenik.obj, which is not shipped (assets/README.md): put it there and run with --ignored"]
fn sibenik_quads_are_triangulated() {
    let path = asset(SIBENIK);
    let m = load_obj(path).unwrap();
    assert_eq!(m.mesh.triangle_count(), 33_964 + 2 * 570);
    assert!(
        m.warnings.iter().any(|w| w.contains("siben.mtl")),
        "{:?}",
        m.warnings
    );
    m.mesh.validate("sibenik").unwrap();
}

#[test]
fn blob_is_deterministic_closed_and_outward() {
    let a = procedural::blob();
    let b = procedural::blob();
    assert_eq!(a, b);
    assert_eq!(a.triangle_count(), BLOB_TRIANGLES);
    assert_eq!(a.vertex_count(), BLOB_VERTICES);
    assert!((900..=1100).contains(&a.triangle_count()));
    a.validate("blob").unwrap();
    // Welded, one normal per position.
    assert_eq!(a.distinct_position_count(), a.vertex_count());
    // Closed: every edge is used exactly twice, once in each direction.
    let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
    for t in a.triangles() {
        for k in 0..3 {
            let (u, v) = (t[k], t[(k + 1) % 3]);
            *edges.entry((u.min(v), u.max(v))).or_default() += if u < v { 1 } else { -1 };
        }
    }
    assert!(edges.values().all(|&s| s == 0));
    // Counter-clockwise outward: positive volume, normals away from the centroid.
    assert!(a.signed_volume() > 3.0, "{}", a.signed_volume());
    let centroid = a.positions.iter().sum::<Vec3>() / a.vertex_count() as f32;
    let mean: f32 = a
        .positions
        .iter()
        .zip(&a.normals)
        .map(|(p, n)| n.dot((*p - centroid).normalize()))
        .sum::<f32>()
        / a.vertex_count() as f32;
    assert!(mean > 0.7, "{mean}");
    for t in a.triangles() {
        let [p, q, r] = t.map(|i| a.positions[i as usize]);
        let face = (q - p).cross(r - p);
        let n: Vec3 = t.iter().map(|&i| a.normals[i as usize]).sum();
        assert!(
            face.dot(n) > 0.0,
            "a face disagrees with its vertex normals"
        );
    }
    // Not a sphere: bulges and pockets.
    let radii: Vec<f32> = a.positions.iter().map(|p| p.length()).collect();
    let (lo, hi) = radii
        .iter()
        .fold((f32::MAX, 0f32), |(l, h), &r| (l.min(r), h.max(r)));
    assert!(lo < 0.8 && hi > 1.25, "{lo} {hi}");
}

#[test]
fn hall_is_deterministic_flat_and_sized() {
    let a = procedural::hall();
    assert_eq!(a, procedural::hall());
    assert_eq!(a.triangle_count(), HALL_TRIANGLES);
    assert!((70_000..=80_000).contains(&a.triangle_count()));
    a.validate("hall").unwrap();
    let (lo, hi) = a.bounds();
    assert_eq!(lo, Vec3::new(-15.0, 0.0, -7.5));
    assert_eq!(hi, Vec3::new(15.0, 15.0, 7.5));
    // Flat shading: every corner carries its face's normal (front side = winding).
    for t in a.triangles() {
        let [p, q, r] = t.map(|i| a.positions[i as usize]);
        let face = (q - p).cross(r - p).normalize();
        for i in t {
            assert!((a.normals[i as usize] - face).length() < 1e-3);
        }
    }
    // Seen from inside: the floor faces up, the ceiling down.
    let up = a.normals.iter().filter(|n| **n == Vec3::Y).count();
    let down = a.normals.iter().filter(|n| **n == Vec3::NEG_Y).count();
    assert!(up > 0 && down > 0);
    // More than 16-bit indices can address: webgl1 needs OES_element_index_uint or split draws.
    assert!(a.vertex_count() > 65_535);
}

#[test]
fn load_mesh_normal_sources() {
    let src = |name: &str| Scene::builtin(name).unwrap().load_mesh().unwrap();
    let blob = src("blob");
    assert_eq!(blob.normals, NormalSource::RebuiltAreaWeighted);
    assert_eq!(blob.source, "builtin:blob");
    assert_eq!(blob.mesh.triangle_count(), BLOB_TRIANGLES);
    assert_eq!(src("hall").normals, NormalSource::Face);
    let mut s = Scene::builtin("blob").unwrap();
    s.needs.tessellation = None;
    assert_eq!(s.load_mesh().unwrap().normals, NormalSource::Procedural);

    let dir = tempfile::tempdir().unwrap();
    let no_normals = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1 2 3 4\nf 1 2 5\n";
    write(dir.path(), "plain.obj", no_normals);
    write(dir.path(), "cube.obj", CUBE);
    let scene = |obj: &str, tess: bool| {
        let t = format!(
            "[mesh]\nobj = \"{obj}\"\n{}",
            if tess {
                "[needs]\ntessellation = { levels = [2] }\n"
            } else {
                ""
            }
        );
        Scene::from_toml_file(write(dir.path(), "s.toml", t))
            .unwrap()
            .load_mesh()
            .unwrap()
    };
    let p = scene("plain.obj", false);
    assert_eq!(p.normals, NormalSource::Face);
    assert_eq!(p.mesh.vertex_count(), 9);
    assert_eq!(
        scene("plain.obj", true).normals,
        NormalSource::RebuiltAreaWeighted
    );
    assert_eq!(scene("cube.obj", false).normals, NormalSource::FromFile);
    let c = scene("cube.obj", true);
    assert_eq!(c.normals, NormalSource::RebuiltAreaWeighted);
    assert_eq!(c.mesh.vertex_count(), 8);
}

#[test]
fn toml_round_trip_and_errors() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "cube.obj", CUBE);
    let p = write(
        dir.path(),
        "cube.toml",
        r#"
name = "cube"
[mesh]
obj = "cube.obj"
[camera]
eye = [3, 2.5, 4]
target = [0, 0, 0]
fov_y_deg = 60
near = 0.1
far = 100
[output]
size = [640, 480]
[needs]
tessellation = { levels = [0, 1, 64, 65, -1] }
ao = ["hbao+", "ssao"]
"#,
    );
    let s = Scene::from_toml_file(&p).unwrap();
    assert_eq!(s.name, "cube");
    assert_eq!(s.size, (640, 480));
    assert_eq!(s.camera.eye, [3.0, 2.5, 4.0]);
    assert_eq!(s.camera.fov_y_deg, 60.0);
    assert!(!s.frame_camera);
    assert_eq!(s.needs.ao, vec![AoMethod::HbaoPlus, AoMethod::Ssao]);
    assert_eq!(
        s.needs.tessellation.as_ref().unwrap().levels,
        vec![0, 1, 64, 65, -1]
    );
    let MeshSource::Obj(obj) = &s.mesh_source else {
        panic!("{:?}", s.mesh_source)
    };
    assert!(obj.is_absolute() && obj.ends_with("cube.obj"));
    assert_eq!(s.file.as_deref(), Some(p.as_path()));
    // Round trip, written elsewhere.
    let other = tempfile::tempdir().unwrap();
    let q = write(other.path(), "copy.toml", s.to_toml_string());
    let back = Scene::from_toml_file(&q).unwrap();
    assert_eq!(
        back,
        Scene {
            file: Some(q.clone()),
            ..s.clone()
        }
    );
    // Every built-in scene round-trips too.
    for name in Scene::builtin_names() {
        let b = Scene::builtin(name).unwrap();
        let q = write(other.path(), "b.toml", b.to_toml_string());
        assert_eq!(
            Scene::from_toml_file(&q).unwrap(),
            Scene { file: Some(q), ..b }
        );
    }
    // resolve: a name or a file.
    assert_eq!(Scene::resolve(p.to_str().unwrap()).unwrap(), s);
    assert_eq!(
        Scene::resolve("hall").unwrap().mesh_source,
        MeshSource::Builtin(BuiltinMesh::Hall)
    );

    let err = |name: &str, text: &str| -> String {
        let p = write(dir.path(), name, text);
        Scene::from_toml_file(&p).unwrap_err().to_string()
    };
    let fname = |name: &str| dir.path().join(name).display().to_string();
    // Unknown key, with file and line.
    let e = err(
        "unknown.toml",
        "[mesh]\nbuiltin = \"blob\"\n[output]\nsize = [1, 1]\nfps = 60\n",
    );
    assert!(
        e.starts_with(&format!("{}:5: ", fname("unknown.toml"))),
        "{e}"
    );
    assert!(e.contains("unknown field `fps`"), "{e}");
    let e = err("top.toml", "nmae = \"x\"\n[mesh]\nbuiltin = \"blob\"\n");
    assert!(
        e.starts_with(&format!("{}:1: ", fname("top.toml"))) && e.contains("nmae"),
        "{e}"
    );
    // Both builtin and obj.
    let e = err(
        "both.toml",
        "[mesh]\nbuiltin = \"blob\"\nobj = \"cube.obj\"\n",
    );
    assert!(
        e.starts_with(&fname("both.toml")) && e.contains("both `builtin` and `obj`"),
        "{e}"
    );
    // Missing OBJ file: names the file looked for and the description that named it.
    let e = err("missing.toml", "[mesh]\nobj = \"meshes/gone.obj\"\n");
    assert!(e.contains("gone.obj: OBJ file not found"), "{e}");
    assert!(e.contains(&format!("{}:2", fname("missing.toml"))), "{e}");
    // An unknown AO method.
    let e = err(
        "ao.toml",
        "[mesh]\nbuiltin = \"blob\"\n[needs]\nao = [\"hbao\", \"gtao\"]\n",
    );
    assert!(e.contains("ao.toml:4: ") && e.contains("gtao"), "{e}");
    // A missing description.
    let e = Scene::from_toml_file(dir.path().join("nope.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("nope.toml: scene description not found"), "{e}");
}

/// The thesis' Chapter 5 scenes in `assets/` at its settings: 1920×1080, FOV 45°, near 1,
/// far 2000, all three AO methods; Suzanne with and without tessellation.
#[test]
fn the_thesis_scenes_in_assets_load_at_the_thesis_settings() {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    for (file, tessellates) in [("suzanne.toml", false), ("suzanne-tess.toml", true)] {
        let scene = Scene::from_toml_file(assets.join(file)).unwrap();
        assert_eq!(scene.size, (1920, 1080), "{file}");
        assert_eq!(scene.needs.ao, AoMethod::ALL.to_vec(), "{file}");
        assert_eq!(scene.needs.tessellation.is_some(), tessellates, "{file}");
        let prep = scene.load_mesh().unwrap();
        assert_eq!(prep.mesh.triangle_count(), 968, "{file}");
        let c = prep.camera;
        assert_eq!((c.fov_y_deg, c.near, c.far), (45.0, 1.0, 2000.0), "{file}");
        // The camera looks at the face (+Y) from outside the near plane.
        assert!(
            Vec3::from(c.eye).y - 1.0 > c.near,
            "{file}: eye {:?}",
            c.eye
        );
    }
    // sibenik.toml names a mesh that is not shipped: without it, a clear error naming the file
    // and the line of the scene file that asks for it.
    let dir = tempfile::tempdir().unwrap();
    let copy = write(
        dir.path(),
        "sibenik.toml",
        std::fs::read(assets.join("sibenik.toml")).unwrap(),
    );
    let err = Scene::from_toml_file(&copy).unwrap_err().to_string();
    assert!(
        err.contains("sibenik.obj") && err.contains("not found") && err.contains("sibenik.toml:"),
        "{err}"
    );
}

/// The showcase tessellates with its own normals: PN rounds the blob and leaves the floor and
/// the walls flat (their corners carry face normals), so the corner's creases stay sharp.
#[test]
fn the_showcase_keeps_its_normals_and_pn_leaves_its_planes_flat() {
    let prepared = Scene::builtin("showcase").unwrap().load_mesh().unwrap();
    assert_eq!(prepared.normals, NormalSource::ProceduralSmoothAndFace);
    assert_eq!(prepared.mesh, BuiltinMesh::Showcase.mesh());
    let mesh = &prepared.mesh;
    let options = TessOptions {
        level: 3,
        mode: TessMode::OneShot,
        threads: 1,
    };
    let tess = portloss::tess::tessellate(mesh, &options).unwrap();
    let mut planar_triangles = 0;
    for tri in 0..tess.triangle_count() {
        let patch = tess.patch_of_triangle(tri);
        if patch < BLOB_TRIANGLES {
            continue;
        }
        let corner = mesh.indices[3 * patch] as usize;
        let (on_plane, normal) = (mesh.positions[corner], mesh.normals[corner]);
        for &v in &tess.indices[3 * tri..3 * tri + 3] {
            let (p, n) = (tess.positions[v as usize], tess.normals[v as usize]);
            assert!(
                (p - on_plane).dot(normal).abs() < 1e-5,
                "patch {patch}: {p} off its plane"
            );
            assert!(
                (n - normal).length() < 1e-5,
                "patch {patch}: normal {n}, not {normal}"
            );
        }
        planar_triangles += 1;
    }
    assert_eq!(planar_triangles, (SHOWCASE_TRIANGLES - BLOB_TRIANGLES) * 64);
}
