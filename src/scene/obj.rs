//! OBJ loading through `tobj`, with errors and warnings that say what and where.
//!
//! `tobj` reports neither lines nor all problems (and panics on some malformed input), so the
//! text is checked here first, line by line: `v` and `vn` lines must hold finite numbers, every
//! face index must be non-zero and in range (relative indices too). Errors name `file:line`.
//! The checked statements are handed to `tobj` as a normalized text (`v x y z`, `vn x y z`,
//! `f v//vn ...` with absolute indices), which triangulates (quads and polygons as fans) and
//! unifies the indices (`single_index`). Texture coordinates, groups, objects, smoothing groups
//! and materials are not used by portloss and are dropped (texture-coordinate indices are still
//! range-checked). A missing `.mtl` is a warning, never an error; `.mtl` files are not parsed.
//!
//! The result is welded losslessly ([`Mesh::weld_identical`]: vertices with the same position
//! and normal merge), so split normals at seams stay as the file has them. If the file has no
//! normals, or has them on only some face corners, `had_normals` is false and the mesh is welded
//! by position with area-weighted normals, so that it is complete either way.

use std::path::Path;

use glam::Vec3;

use super::error::SceneError;
use super::mesh::Mesh;

/// A mesh read from an OBJ file.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadedMesh {
    pub mesh: Mesh,
    /// Whether every face corner had a normal in the file (and `mesh.normals` are the file's,
    /// normalized).
    pub had_normals: bool,
    /// Things that did not stop loading, each starting with `file` or `file:line`.
    pub warnings: Vec<String>,
    /// The file, as given.
    pub source: String,
}

/// Loads an OBJ file. Errors: the file is missing ([`SceneError::NotFound`]) or unreadable
/// ([`SceneError::Io`]); a malformed line ([`SceneError::Parse`] with the line); no faces.
pub fn load_obj(path: impl AsRef<Path>) -> Result<LoadedMesh, SceneError> {
    let path = path.as_ref();
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(SceneError::NotFound {
                path: path.to_owned(),
                what: "OBJ file",
                referenced_by: None,
            })
        }
        Err(e) => {
            return Err(SceneError::Io {
                path: path.to_owned(),
                what: "cannot read OBJ file",
                source: e,
            })
        }
    };
    let dir = path.parent().map(|p| {
        if p.as_os_str().is_empty() {
            Path::new(".")
        } else {
            p
        }
    });
    load_obj_bytes(&bytes, &path.display().to_string(), dir)
}

/// Loads OBJ text from memory. `label` names it in messages; `mtl_dir` is where `mtllib` files
/// are looked for (`None`: not checked, no warning).
pub fn load_obj_bytes(
    bytes: &[u8],
    label: &str,
    mtl_dir: Option<&Path>,
) -> Result<LoadedMesh, SceneError> {
    let text = match std::str::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
            let col = good.len() - good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) + 1;
            return Err(SceneError::parse(
                label,
                Some(line),
                format!(
                    "not UTF-8 text (byte 0x{:02x} at column {col})",
                    bytes[e.valid_up_to()]
                ),
            ));
        }
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let scan = prescan(text, label, mtl_dir)?;
    let mut warnings = scan.warnings;
    if scan.faces.is_empty() {
        return Err(SceneError::invalid(
            label,
            format!(
                "empty mesh: no faces ({} vertices{})",
                scan.positions,
                if scan.skipped_faces > 0 {
                    format!(
                        ", {} faces with fewer than 3 vertices skipped",
                        scan.skipped_faces
                    )
                } else {
                    String::new()
                }
            ),
        ));
    }

    // Normals on every corner, on none, or on some (then ignored).
    let corners: usize = scan.faces.iter().map(|f| f.len()).sum();
    let with_normal: usize = scan
        .faces
        .iter()
        .flatten()
        .filter(|r| r.vn.is_some())
        .count();
    let had_normals = with_normal == corners;
    if with_normal > 0 && !had_normals {
        warnings.push(format!(
            "{label}: only {with_normal} of {corners} face corners have a normal; the file's \
             normals are ignored and rebuilt per position"
        ));
    }

    // The normalized text for tobj.
    let mut clean = String::with_capacity(text.len() / 2);
    for p in &scan.v_lines {
        clean.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    if had_normals {
        for n in &scan.vn_lines {
            clean.push_str(&format!("vn {} {} {}\n", n.x, n.y, n.z));
        }
    }
    for face in &scan.faces {
        clean.push('f');
        for r in face {
            match (had_normals, r.vn) {
                (true, Some(vn)) => clean.push_str(&format!(" {}//{}", r.v + 1, vn + 1)),
                _ => clean.push_str(&format!(" {}", r.v + 1)),
            }
        }
        clean.push('\n');
    }
    // `..Default::default()`: tobj features enabled elsewhere in the build add fields.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..Default::default()
    };
    let parsed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut clean.as_bytes(), &options, |_| {
            Ok((Vec::new(), Default::default()))
        })
    }));
    let models = match parsed {
        Ok(Ok((models, _materials))) => models,
        Ok(Err(e)) => return Err(SceneError::parse(label, None, format!("tobj: {e}"))),
        Err(_) => {
            return Err(SceneError::parse(
                label,
                None,
                "tobj panicked on this file (after the line checks passed)",
            ))
        }
    };

    let mut mesh = Mesh::default();
    for m in &models {
        let base = mesh.positions.len() as u32;
        let tm = &m.mesh;
        let count = tm.positions.len() / 3;
        mesh.positions.extend(
            tm.positions
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2])),
        );
        if had_normals && tm.normals.len() == tm.positions.len() {
            mesh.normals.extend(
                tm.normals
                    .chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2])),
            );
        } else {
            mesh.normals.extend(std::iter::repeat_n(Vec3::ZERO, count));
        }
        mesh.indices.extend(tm.indices.iter().map(|&i| base + i));
    }
    if mesh.triangle_count() == 0 {
        return Err(SceneError::invalid(label, "empty mesh: no triangles"));
    }

    let mesh = if had_normals {
        normalize_file_normals(&mut mesh, label, &mut warnings);
        mesh.weld_identical()
    } else {
        let mut m = mesh.weld_by_position();
        m.rebuild_normals_area_weighted();
        m
    };
    mesh.validate(label)?;
    Ok(LoadedMesh {
        mesh,
        had_normals,
        warnings,
        source: label.to_owned(),
    })
}

/// Normalizes the file's normals; zero ones get the area-weighted normal of their position.
fn normalize_file_normals(mesh: &mut Mesh, label: &str, warnings: &mut Vec<String>) {
    let mut rebuilt: Option<Mesh> = None;
    let (mut zero, mut off_unit) = (0usize, 0usize);
    for i in 0..mesh.normals.len() {
        let n = mesh.normals[i];
        let len = n.as_dvec3().length();
        if len > 0.0 && len.is_finite() {
            if (len - 1.0).abs() > 1e-3 {
                off_unit += 1;
            }
            mesh.normals[i] = (n.as_dvec3() / len).as_vec3();
        } else {
            zero += 1;
            let r = rebuilt.get_or_insert_with(|| {
                let mut r = mesh.clone();
                r.rebuild_normals_area_weighted();
                r
            });
            mesh.normals[i] = r.normals[i];
        }
    }
    if off_unit > 0 {
        warnings.push(format!(
            "{label}: {off_unit} normals were not unit length; normalized"
        ));
    }
    if zero > 0 {
        warnings.push(format!(
            "{label}: {zero} normals of zero length replaced by area-weighted normals"
        ));
    }
}

/// A face corner: 0-based indices.
#[derive(Debug, Clone, Copy)]
struct Corner {
    v: usize,
    vn: Option<usize>,
}

#[derive(Default)]
struct Scan {
    v_lines: Vec<Vec3>,
    vn_lines: Vec<Vec3>,
    faces: Vec<Vec<Corner>>,
    positions: usize,
    skipped_faces: usize,
    warnings: Vec<String>,
}

/// Index reference as written, with the line and the counts at that point (relative indices
/// count back from there).
struct RawFace<'a> {
    line: usize,
    refs: Vec<&'a str>,
    counts: [usize; 3],
}

fn prescan(text: &str, label: &str, mtl_dir: Option<&Path>) -> Result<Scan, SceneError> {
    let err = |line: usize, msg: String| SceneError::parse(label, Some(line), msg);
    let mut scan = Scan::default();
    let mut vt_count = 0usize;
    let mut raw_faces: Vec<RawFace> = Vec::new();
    let (mut ignored_elements, mut unknown): (usize, Vec<(String, usize)>) = (0, Vec::new());

    for (i, raw) in text.split('\n').enumerate() {
        let line_no = i + 1;
        let line = raw.split('#').next().unwrap_or("");
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        match keyword {
            "v" => {
                let vals = numbers(words, line_no, "vertex", label)?;
                let p = match vals.len() {
                    3 | 6 => Vec3::new(vals[0], vals[1], vals[2]),
                    4 => {
                        let w = vals[3];
                        if w == 0.0 {
                            return Err(err(line_no, "vertex has w = 0".into()));
                        }
                        Vec3::new(vals[0] / w, vals[1] / w, vals[2] / w)
                    }
                    n => {
                        return Err(err(
                            line_no,
                            format!(
                                "vertex has {n} numbers; expected 3 (x y z), 4 (x y z w) or 6 \
                                 (x y z r g b)"
                            ),
                        ))
                    }
                };
                if !p.is_finite() {
                    return Err(err(
                        line_no,
                        format!(
                            "vertex {} is not finite after dividing by w: {p}",
                            scan.v_lines.len() + 1
                        ),
                    ));
                }
                scan.v_lines.push(p);
            }
            "vn" => {
                let vals = numbers(words, line_no, "normal", label)?;
                if vals.len() != 3 {
                    return Err(err(
                        line_no,
                        format!("normal has {} numbers; expected 3", vals.len()),
                    ));
                }
                scan.vn_lines.push(Vec3::new(vals[0], vals[1], vals[2]));
            }
            "vt" => {
                // Not used; only counted so that face indices can be checked.
                let n = words.count();
                if !(1..=3).contains(&n) {
                    return Err(err(
                        line_no,
                        format!("texture coordinate has {n} numbers; expected 1 to 3"),
                    ));
                }
                vt_count += 1;
            }
            "f" => {
                raw_faces.push(RawFace {
                    line: line_no,
                    refs: words.collect(),
                    counts: [scan.v_lines.len(), vt_count, scan.vn_lines.len()],
                });
            }
            "l" | "p" => ignored_elements += 1,
            "mtllib" => {
                let name = line.trim_start()["mtllib".len()..].trim();
                if name.is_empty() {
                    scan.warnings
                        .push(format!("{label}:{line_no}: 'mtllib' without a file name"));
                } else if let Some(dir) = mtl_dir {
                    let exists = dir.join(name).is_file()
                        || name.split_whitespace().all(|n| dir.join(n).is_file());
                    if !exists {
                        scan.warnings.push(format!(
                            "{label}:{line_no}: material library '{name}' not found in {}; \
                             materials are not used, loading goes on",
                            dir.display()
                        ));
                    }
                }
            }
            "o" | "g" | "s" | "usemtl" | "vp" | "mg" => {}
            other => match unknown.iter_mut().find(|(k, _)| k == other) {
                Some((_, n)) => *n += 1,
                None => {
                    let k: String = other.chars().take(24).collect();
                    if unknown.len() < 8 {
                        unknown.push((k, 1));
                    }
                }
            },
        }
    }
    scan.positions = scan.v_lines.len();

    let totals = [scan.v_lines.len(), vt_count, scan.vn_lines.len()];
    const KINDS: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    for f in &raw_faces {
        let mut face = Vec::with_capacity(f.refs.len());
        for r in &f.refs {
            let parts: Vec<&str> = r.split('/').collect();
            if parts.len() > 3 || parts[0].is_empty() {
                return Err(err(
                    f.line,
                    format!(
                        "face corner '{}' is not v, v/vt, v//vn or v/vt/vn",
                        short(r)
                    ),
                ));
            }
            let mut idx = [None; 3];
            for (k, part) in parts.iter().enumerate() {
                if part.is_empty() {
                    continue;
                }
                let Ok(x) = part.parse::<i64>() else {
                    return Err(err(
                        f.line,
                        format!(
                            "face corner '{}': {} index '{}' is not an integer",
                            short(r),
                            KINDS[k],
                            short(part)
                        ),
                    ));
                };
                let resolved = if x > 0 {
                    let x = x as u64;
                    (x <= totals[k] as u64)
                        .then(|| x as usize - 1)
                        .ok_or_else(|| {
                            err(
                                f.line,
                                format!(
                                    "face refers to {} {x}, but the file has {} {}",
                                    KINDS[k],
                                    totals[k],
                                    plural(KINDS[k], totals[k])
                                ),
                            )
                        })?
                } else if x < 0 {
                    let back = x.unsigned_abs();
                    (back <= f.counts[k] as u64)
                        .then(|| f.counts[k] - back as usize)
                        .ok_or_else(|| {
                            err(
                                f.line,
                                format!(
                                    "face refers to {} {x} (relative), but only {} {} precede \
                                     this line",
                                    KINDS[k],
                                    f.counts[k],
                                    plural(KINDS[k], f.counts[k])
                                ),
                            )
                        })?
                } else {
                    return Err(err(
                        f.line,
                        format!("face refers to {} 0 (OBJ indices start at 1)", KINDS[k]),
                    ));
                };
                idx[k] = Some(resolved);
            }
            face.push(Corner {
                v: idx[0].unwrap_or(0),
                vn: idx[2],
            });
        }
        if face.len() < 3 {
            scan.skipped_faces += 1;
            scan.warnings.push(format!(
                "{label}:{}: face with {} {} skipped",
                f.line,
                face.len(),
                plural("vertex", face.len())
            ));
            continue;
        }
        if let Some(c) = face
            .iter()
            .find(|c| c.vn.is_some_and(|n| !scan.vn_lines[n].is_finite()))
        {
            let n = c.vn.unwrap_or(0);
            return Err(err(
                f.line,
                format!(
                    "face uses normal {} which is not finite: {}",
                    n + 1,
                    scan.vn_lines[n]
                ),
            ));
        }
        scan.faces.push(face);
    }
    if ignored_elements > 0 {
        scan.warnings.push(format!(
            "{label}: {ignored_elements} line/point elements ('l', 'p') ignored"
        ));
    }
    for (k, n) in unknown {
        scan.warnings.push(format!(
            "{label}: unsupported statement '{k}' ignored ({n} {})",
            if n == 1 { "time" } else { "times" }
        ));
    }
    Ok(scan)
}

/// Parses the numbers of a `v`/`vn` line; each must be a finite f32.
fn numbers<'a>(
    words: impl Iterator<Item = &'a str>,
    line: usize,
    what: &str,
    label: &str,
) -> Result<Vec<f32>, SceneError> {
    words
        .map(|w| match w.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(SceneError::parse(
                label,
                Some(line),
                format!("{what} has a non-finite coordinate '{}'", short(w)),
            )),
            Err(_) => Err(SceneError::parse(
                label,
                Some(line),
                format!(
                    "{what} has a coordinate that is not a number: '{}'",
                    short(w)
                ),
            )),
        })
        .collect()
}

fn plural(kind: &str, n: usize) -> String {
    match (kind, n) {
        (_, 1) => kind.to_owned(),
        ("vertex", _) => "vertices".to_owned(),
        _ => format!("{kind}s"),
    }
}

/// A token cut to a readable length for messages.
fn short(s: &str) -> String {
    if s.chars().count() > 40 {
        format!("{}...", s.chars().take(40).collect::<String>())
    } else {
        s.to_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn load(text: &str) -> Result<LoadedMesh, SceneError> {
        load_obj_bytes(text.as_bytes(), "t.obj", None)
    }

    #[test]
    fn quad_is_triangulated() {
        let m = load("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap();
        assert_eq!(m.mesh.triangle_count(), 2);
        assert_eq!(m.mesh.vertex_count(), 4);
        assert!(!m.had_normals);
        assert!(m
            .mesh
            .normals
            .iter()
            .all(|n| (*n - Vec3::Z).length() < 1e-6));
    }

    #[test]
    fn relative_indices_and_comments() {
        let m =
            load("v 0 0 0 # a\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nf -3//-1 -2//-1 -1//-1 # c\n").unwrap();
        assert_eq!(m.mesh.triangle_count(), 1);
        assert!(m.had_normals);
        assert_eq!(m.mesh.normals[0], Vec3::Z);
        assert!(m.warnings.iter().any(|w| w.contains("not unit length")));
    }

    #[test]
    fn errors_name_the_line() {
        let cases = [
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "vertex 4"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "vertex 0"),
            ("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", 2, "non-finite"),
            ("v 0 0 0\nv 1e39 0 0\n", 2, "non-finite"),
            ("v 0 0 0\nv 1 x 0\n", 2, "not a number"),
            ("v 0 0\n", 1, "2 numbers"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", 4, "relative"),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//1 2//1 3//1\n",
                4,
                "normal 1",
            ),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/5 2 3\n",
                4,
                "texture coordinate 5",
            ),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3x\n", 4, "not an integer"),
            ("v 0 0 0\nv 1 0 0 0\n", 2, "w = 0"),
        ];
        for (text, line, what) in cases {
            let e = load(text).unwrap_err();
            assert_eq!(e.line(), Some(line), "{text:?}: {e}");
            let msg = e.to_string();
            assert!(msg.starts_with(&format!("t.obj:{line}: ")), "{msg}");
            assert!(msg.contains(what), "{text:?}: {msg}");
        }
    }

    #[test]
    fn empty_is_an_error() {
        for text in [
            "",
            "# nothing\n",
            "v 0 0 0\nv 1 0 0\n",
            "v 0 0 0\nv 1 0 0\nf 1 2\n",
        ] {
            let e = load(text).unwrap_err().to_string();
            assert!(e.contains("empty mesh"), "{text:?}: {e}");
        }
    }

    #[test]
    fn garbage_never_panics() {
        // A fixed pseudo-random stream (xorshift), biased towards OBJ-ish characters.
        let alphabet = b"vfnt/ -0123456789.e#\n\r\tlpogs\xff\x00nanif";
        let mut s = 0x9e37_79b9_7f4a_7c15u64;
        for len in [0usize, 1, 7, 64, 300, 2000] {
            for _ in 0..40 {
                let bytes: Vec<u8> = (0..len)
                    .map(|_| {
                        s ^= s << 13;
                        s ^= s >> 7;
                        s ^= s << 17;
                        alphabet[(s % alphabet.len() as u64) as usize]
                    })
                    .collect();
                let _ = load_obj_bytes(&bytes, "g.obj", None);
            }
        }
        let good =
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 3//1 4//1\n";
        for cut in 0..good.len() {
            let _ = load(&good[..cut]);
        }
        for nasty in [
            "f -9223372036854775808 1 2\n",
            "v 0 0 0\nf 99999999999999999999 1 1\n",
            "v 0 0 0\nf 1/-99999/1 1 1\n",
            "v 0 0 0\nf 1//// 1 1\n",
            "mtllib\nusemtl\no\ng\n",
            "v 0 0 0 1 2\n",
        ] {
            let _ = load(nasty);
        }
    }
}
