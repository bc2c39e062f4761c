//! The thesis' claims, each with portloss's measured verdict: the claim as the thesis words it,
//! where it says so, what portloss measured, and whether the claim holds here.

use super::grid::GridCell;
use super::ThesisRecord;
use crate::scene::AoMethod;
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    pub claim: &'static str,
    /// Where the thesis makes it.
    pub source: &'static str,
    /// What portloss measured, with the figures.
    pub measured: String,
    /// "holds", "does not hold", "holds in part".
    pub verdict: &'static str,
}

/// Mean of a cell figure over the cells of one profile and method (all scenes).
fn mean_of(
    cells: &[GridCell],
    profile: &str,
    method: AoMethod,
    f: impl Fn(&GridCell) -> Option<f64>,
) -> Option<f64> {
    let v: Vec<f64> = cells
        .iter()
        .filter(|c| c.profile == profile && c.method == method)
        .filter_map(f)
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn verdict(holds: usize, of: usize) -> &'static str {
    match holds {
        0 => "does not hold",
        n if n == of => "holds",
        _ => "holds in part",
    }
}

fn profiles(cells: &[GridCell]) -> Vec<String> {
    let mut p: Vec<String> = Vec::new();
    for c in cells {
        if !p.contains(&c.profile) {
            p.push(c.profile.clone());
        }
    }
    p
}

/// Times closer than this ratio count as equal: llvmpipe's frame-to-frame spread.
const SAME_TIME: f64 = 1.05;

/// "A is faster than B" per profile, from the AO times averaged over the scenes; it holds
/// where B takes more than [`SAME_TIME`] times A's time.
fn faster(cells: &[GridCell], a: AoMethod, b: AoMethod) -> (String, &'static str) {
    let mut parts = Vec::new();
    let mut holds = 0;
    let ps = profiles(cells);
    for p in &ps {
        let ta = mean_of(cells, p, a, |c| Some(c.ao_ms));
        let tb = mean_of(cells, p, b, |c| Some(c.ao_ms));
        if let (Some(ta), Some(tb)) = (ta, tb) {
            let ratio = tb / ta;
            if ratio > SAME_TIME {
                holds += 1;
            }
            let note = if (1.0 / SAME_TIME..=SAME_TIME).contains(&ratio) {
                ", equal within 5 %"
            } else {
                ""
            };
            parts.push(format!(
                "{p}: {a} {ta:.1} ms, {b} {tb:.1} ms ({ratio:.2}x{note})"
            ));
        }
    }
    (
        format!("AO passes, mean over the scenes: {}", parts.join("; ")),
        verdict(holds, ps.len()),
    )
}

pub fn claims(record: &ThesisRecord) -> Vec<Claim> {
    let cells = &record.cells;
    let mut out = Vec::new();
    let (m, v) = faster(cells, AoMethod::HbaoPlus, AoMethod::Hbao);
    out.push(Claim {
        claim: "HBAO+ is better [faster] than HBAO",
        source: "Chapter 5, Performance Analysis, pp. 40-41 (Tables 3, 5)",
        measured: m,
        verdict: v,
    });
    let (m, v) = faster(cells, AoMethod::Ssao, AoMethod::Hbao);
    out.push(Claim {
        claim: "SSAO has a better performance than HBAO",
        source: "Chapter 5, Performance Analysis, pp. 40-41",
        measured: m,
        verdict: v,
    });

    // HBAO+ on WebGL much worse: webgl1's loss against gl4 larger for HBAO+ than for the others.
    let mut parts = Vec::new();
    let mut holds = 0;
    let webgl: Vec<String> = profiles(cells).into_iter().filter(|p| p != "gl4").collect();
    for p in &webgl {
        let loss = |m| mean_of(cells, p, m, |c| c.flip_vs_gl4);
        if let (Some(s), Some(h), Some(hp)) = (
            loss(AoMethod::Ssao),
            loss(AoMethod::Hbao),
            loss(AoMethod::HbaoPlus),
        ) {
            if hp > 2.0 * s.max(h) {
                holds += 1;
            }
            parts.push(format!(
                "{p} against gl4, final image FLIP: ssao {s:.4}, hbao {h:.4}, hbao+ {hp:.4}"
            ));
        }
    }
    out.push(Claim {
        claim: "HBAO on both are very similar but HBAO+ [on WebGL] is much worse due to the \
                limitations and constraints on WebGL",
        source: "Chapter 5, OpenGL and WebGL, p. 37 (Table 2: HBAO+ scores 4.4-5.1 on WebGL, \
                 7.7-7.9 on OpenGL)",
        measured: format!(
            "{} (\"much worse\" read as more than twice the others' loss)",
            parts.join("; ")
        ),
        verdict: verdict(holds, webgl.len()),
    });

    // HBAO and HBAO+ better than SSAO: error against the truth.
    let mut parts = Vec::new();
    let mut holds = 0;
    let ps = profiles(cells);
    for p in &ps {
        let err = |m| mean_of(cells, p, m, |c| c.occlusion_mae);
        if let (Some(s), Some(h), Some(hp)) = (
            err(AoMethod::Ssao),
            err(AoMethod::Hbao),
            err(AoMethod::HbaoPlus),
        ) {
            if h < s && hp < s {
                holds += 1;
            }
            parts.push(format!(
                "{p}: occlusion MAE against the on-screen truth ssao {s:.4}, hbao {h:.4}, hbao+ {hp:.4}"
            ));
        }
    }
    out.push(Claim {
        claim: "HBAO and HBAO+ are better than SSAO",
        source: "Chapter 5, Quality Score, pp. 37-38 (Table 2)",
        measured: parts.join("; "),
        verdict: verdict(holds, ps.len()),
    });

    if let Some(s) = &record.ssao_samples {
        out.push(Claim {
            claim: "SSAO with 64 samples runs faster than 16 samples on OpenGL",
            source: "Chapter 6, Other Problems, p. 44",
            measured: format!(
                "gl4, scene `{}`: SSAO pass median {:.2} ms at 16 samples, {:.2} ms at 64",
                s.scene, s.ms_16, s.ms_64
            ),
            verdict: if s.ms_64 < s.ms_16 {
                "holds"
            } else {
                "does not hold"
            },
        });
    }

    if let Some(last) = record.tess_levels.last() {
        out.push(Claim {
            claim: "WebGL['s CPU tessellation] level is at most set to 7 or 8 on testing machine",
            source: "Chapter 6, Problems, Tessellation, p. 42",
            measured: format!(
                "the CPU lattice of Suzanne runs at every level asked (0-{}): level {} gives {} \
                 triangles and {} vertices in {:.0} ms; level L has 4^L triangles a patch, so \
                 level 7 uploads {:.1} M triangles and level 8 {:.1} M — the limit is memory \
                 and time, not WebGL (past 65535 vertices a tier without \
                 OES_element_index_uint needs split draws, which portloss makes)",
                last.level,
                last.level,
                last.triangles,
                last.vertices,
                last.cpu_ms,
                record.input_triangles as f64 * 4f64.powi(7) / 1e6,
                record.input_triangles as f64 * 4f64.powi(8) / 1e6
            ),
            verdict: "does not hold",
        });
    }

    // CPU tessellation slower than the hardware's.
    let tess: Vec<&GridCell> = cells
        .iter()
        .filter(|c| c.cpu_tessellation_ms.is_some() && c.method == AoMethod::Ssao)
        .collect();
    if !tess.is_empty() {
        let parts: Vec<String> = tess
            .iter()
            .map(|c| {
                format!(
                    "{} `{}`: {:.1} ms on the CPU per level change",
                    c.profile,
                    c.scene,
                    c.cpu_tessellation_ms.unwrap_or(f64::NAN)
                )
            })
            .collect();
        out.push(Claim {
            claim: "since WebGL cannot tessellate with GPU, the performance is much worse",
            source: "Chapter 6, Problems, Tessellation, p. 42",
            measured: format!(
                "{}; it is paid once per level change, not per frame (the frames draw the \
                 uploaded lattice; frame times in the grid)",
                parts.join("; ")
            ),
            verdict: "holds in part",
        });
    }

    out.push(Claim {
        claim: "[WebGL 2.0:] Multiple render targets, texels etc are in 2.0 version while array \
                texture is still missing",
        source: "Chapter 7, Future (WebGL and Web Applications), p. 50",
        measured: "not a measurement: the WebGL 2.0 specification (§3.7, from OpenGL ES 3.0 \
                   §3.8.3) has TEXTURE_2D_ARRAY, texImage3D and framebufferTextureLayer, which \
                   HBAO+'s slices need"
            .into(),
        verdict: "does not hold",
    });
    out
}
