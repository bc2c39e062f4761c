//! The thesis' claims, each with portloss's measured verdict: the claim as the thesis words it,
//! where it says so, what portloss measured, and whether the claim holds here.
//!
//! Every verdict follows from the record's figures by the rule in its function's comment; a
//! claim read per profile (or per part) holds where every part holds, holds in part where some
//! do, and does not hold where none does ([`Verdict::of_parts`]). A claim whose figures were not
//! measured is left out rather than judged.

use super::grid::GridCell;
use super::{figures, SsaoSamples, TessLevel, ThesisRecord, Webgl2HbaoPlus};
use crate::scene::AoMethod;
use serde::Serialize;

/// Whether a claim holds on the figures measured here.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Holds,
    HoldsInPart,
    DoesNotHold,
}

impl Verdict {
    /// The verdict of a claim read in `of` parts, `held` of which hold.
    pub fn of_parts(held: usize, of: usize) -> Verdict {
        match held {
            0 => Verdict::DoesNotHold,
            n if n >= of => Verdict::Holds,
            _ => Verdict::HoldsInPart,
        }
    }

    /// The verdict as the page and the summary print it.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::HoldsInPart => "holds in part",
            Verdict::DoesNotHold => "does not hold",
        }
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.text())
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Claim {
    /// A short name that stays the same from run to run (for readers of thesis.json).
    pub id: &'static str,
    pub claim: &'static str,
    /// Where the thesis makes it.
    pub source: &'static str,
    /// What portloss measured, with the figures.
    pub measured: String,
    pub verdict: Verdict,
}

/// Times closer than this ratio count as equal: llvmpipe's frame-to-frame spread (about 5 %
/// between runs of the same frames on a quiet machine).
pub const SAME_TIME: f64 = 1.05;

/// "Much worse": more than this many times the other's figure (the thesis gives no number;
/// its Table 2 has HBAO+ on WebGL at about half its OpenGL score, so twice the loss).
pub const MUCH_WORSE: f64 = 2.0;

/// One frame at the 60 Hz the thesis' browsers were capped to (Table 3), ms.
pub const FRAME_AT_60_HZ_MS: f64 = 1000.0 / 60.0;

/// The longest a script may run before the browser offers to stop the page: Firefox's
/// `dom.max_script_run_time`, 10 s (the thesis ran Firefox and Chrome). A level whose one-shot
/// CPU lattice takes longer cannot be set from a page.
pub const SCRIPT_BUDGET_MS: f64 = 10_000.0;

/// The levels the thesis gives as WebGL's highest: "at most set to 7 or 8".
pub const THESIS_LEVEL_CAP: [u32; 2] = [7, 8];

/// Mean of a cell figure over the cells of one scene (None: all scenes), profile and method.
fn mean_of(
    cells: &[GridCell],
    scene: Option<&str>,
    profile: &str,
    method: Option<AoMethod>,
    f: impl Fn(&GridCell) -> Option<f64>,
) -> Option<f64> {
    let v: Vec<f64> = cells
        .iter()
        .filter(|c| c.profile == profile && method.is_none_or(|m| c.method == m))
        .filter(|c| scene.is_none_or(|s| c.scene == s))
        .filter_map(f)
        .collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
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

/// A claim judged in parts, None where no part was measured.
fn judged(
    id: &'static str,
    claim: &'static str,
    source: &'static str,
    measured: String,
    (held, of): (usize, usize),
) -> Option<Claim> {
    (of > 0).then(|| Claim {
        id,
        claim,
        source,
        measured,
        verdict: Verdict::of_parts(held, of),
    })
}

/// "A is faster than B", per profile, from the AO times (linearize-depth to composite) averaged
/// over the scenes: a profile holds where B takes more than [`SAME_TIME`] times A's time. The
/// thesis timed whole frames (Tables 3, 5); the AO passes are what differs between its columns.
fn faster(
    cells: &[GridCell],
    a: AoMethod,
    b: AoMethod,
    id: &'static str,
    claim: &'static str,
    source: &'static str,
) -> Option<Claim> {
    let mut parts = Vec::new();
    let (mut held, mut of) = (0, 0);
    for p in &profiles(cells) {
        let ta = mean_of(cells, None, p, Some(a), |c| Some(c.ao_ms));
        let tb = mean_of(cells, None, p, Some(b), |c| Some(c.ao_ms));
        if let (Some(ta), Some(tb)) = (ta, tb) {
            let ratio = tb / ta;
            of += 1;
            if ratio > SAME_TIME {
                held += 1;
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
    judged(
        id,
        claim,
        source,
        format!("AO passes, mean over the scenes: {}", parts.join("; ")),
        (held, of),
    )
}

/// "HBAO+ is faster than HBAO": [`faster`].
pub fn hbao_plus_faster(cells: &[GridCell]) -> Option<Claim> {
    faster(
        cells,
        AoMethod::HbaoPlus,
        AoMethod::Hbao,
        "hbao-plus-faster-than-hbao",
        "HBAO+ is better [faster] than HBAO",
        "Chapter 5, Performance Analysis, pp. 40-41 (Tables 3, 5)",
    )
}

/// "SSAO is faster than HBAO": [`faster`].
pub fn ssao_faster(cells: &[GridCell]) -> Option<Claim> {
    faster(
        cells,
        AoMethod::Ssao,
        AoMethod::Hbao,
        "ssao-faster-than-hbao",
        "SSAO has a better performance than HBAO",
        "Chapter 5, Performance Analysis, pp. 40-41",
    )
}

/// "HBAO+ on WebGL is much worse", per web profile: its final image's loss against gl4's (FLIP
/// mean, over the scenes) is more than [`MUCH_WORSE`] times the larger of SSAO's and HBAO's loss.
/// The thesis' survey scores (Table 2) stand for image quality; the loss against gl4 is what
/// the port changed.
pub fn hbao_plus_worse_on_webgl(cells: &[GridCell]) -> Option<Claim> {
    let mut parts = Vec::new();
    let (mut held, mut of) = (0, 0);
    for p in profiles(cells).iter().filter(|p| *p != "gl4") {
        let loss = |m| mean_of(cells, None, p, Some(m), |c| c.flip_vs_gl4);
        if let (Some(s), Some(h), Some(hp)) = (
            loss(AoMethod::Ssao),
            loss(AoMethod::Hbao),
            loss(AoMethod::HbaoPlus),
        ) {
            of += 1;
            if hp > MUCH_WORSE * s.max(h) {
                held += 1;
            }
            parts.push(format!(
                "{p} against gl4, final image FLIP: ssao {s:.4}, hbao {h:.4}, hbao+ {hp:.4}"
            ));
        }
    }
    judged(
        "hbao-plus-much-worse-on-webgl",
        "HBAO on both are very similar but HBAO+ [on WebGL] is much worse due to the \
         limitations and constraints on WebGL",
        "Chapter 5, OpenGL and WebGL, p. 37 (Table 2: HBAO+ scores 4.4-5.1 on WebGL, \
         7.7-7.9 on OpenGL)",
        format!(
            "{} (\"much worse\" read as more than twice the others' loss)",
            parts.join("; ")
        ),
        (held, of),
    )
}

/// "HBAO and HBAO+ are better than SSAO", per profile: both have a smaller occlusion error
/// (MAE against the on-screen truth, mean over the scenes) than SSAO. The truth stands for the
/// survey's judgement of Table 2.
pub fn hbao_better_than_ssao(cells: &[GridCell]) -> Option<Claim> {
    let mut parts = Vec::new();
    let (mut held, mut of) = (0, 0);
    for p in &profiles(cells) {
        let err = |m| mean_of(cells, None, p, Some(m), |c| c.occlusion_mae);
        if let (Some(s), Some(h), Some(hp)) = (
            err(AoMethod::Ssao),
            err(AoMethod::Hbao),
            err(AoMethod::HbaoPlus),
        ) {
            of += 1;
            if h < s && hp < s {
                held += 1;
            }
            parts.push(format!(
                "{p}: occlusion MAE against the on-screen truth ssao {s:.4}, hbao {h:.4}, hbao+ {hp:.4}"
            ));
        }
    }
    judged(
        "hbao-better-than-ssao",
        "HBAO and HBAO+ are better than SSAO",
        "Chapter 5, Quality Score, pp. 37-38 (Table 2)",
        parts.join("; "),
        (held, of),
    )
}

/// "SSAO with 64 samples runs faster than with 16" (gl4): holds where the pass at 16 samples
/// takes more than [`SAME_TIME`] times its time at 64; one comparison, so it holds or not.
pub fn ssao_64_faster(s: &SsaoSamples) -> Claim {
    Claim {
        id: "ssao-64-samples-faster",
        claim: "SSAO with 64 samples runs faster than 16 samples on OpenGL",
        source: "Chapter 6, Other Problems, p. 44",
        measured: format!(
            "gl4, scene `{}`: SSAO pass median {:.2} ms at 16 samples, {:.2} ms at 64 ({:.2}x)",
            s.scene,
            s.ms_16,
            s.ms_64,
            s.ms_64 / s.ms_16
        ),
        verdict: if s.ms_16 > SAME_TIME * s.ms_64 {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        },
    }
}

/// The one-shot CPU lattice's time at `level`: measured where the table has it, else the
/// highest measured level's time scaled by the triangles (4× a level: the lattice's work is
/// linear in the triangles it makes).
pub fn lattice_ms(levels: &[TessLevel], level: u32) -> Option<f64> {
    if let Some(l) = levels.iter().find(|l| l.level == level) {
        return Some(l.cpu_ms);
    }
    let last = levels.iter().max_by_key(|l| l.level)?;
    (level > last.level).then(|| last.cpu_ms * 4f64.powi((level - last.level) as i32))
}

/// The highest level (up to one past the thesis' cap) whose lattice, and every lower level's,
/// fits [`SCRIPT_BUDGET_MS`]; None where level 0 does not.
pub fn highest_level_in_budget(levels: &[TessLevel]) -> Option<u32> {
    let past_cap = THESIS_LEVEL_CAP[1] + 1;
    (0..=past_cap)
        .take_while(|&l| lattice_ms(levels, l).is_some_and(|ms| ms <= SCRIPT_BUDGET_MS))
        .last()
}

/// "WebGL's CPU tessellation level is at most 7 or 8": the highest level a page can set is the
/// highest whose one-shot CPU lattice of Suzanne stays within the browser's script budget
/// ([`SCRIPT_BUDGET_MS`]; levels past the table's by [`lattice_ms`]). Holds where that level is
/// 7 or 8 ([`THESIS_LEVEL_CAP`]); holds in part where it is lower (a cap, below the thesis'); does
/// not hold where level 9 fits too.
pub fn cpu_level_cap(levels: &[TessLevel], input_triangles: usize) -> Option<Claim> {
    let last = levels.iter().max_by_key(|l| l.level)?;
    let highest = highest_level_in_budget(levels);
    let verdict = match highest {
        Some(l) if THESIS_LEVEL_CAP.contains(&l) => Verdict::Holds,
        Some(l) if l > THESIS_LEVEL_CAP[1] => Verdict::DoesNotHold,
        _ => Verdict::HoldsInPart,
    };
    let at = |l: u32| lattice_ms(levels, l).unwrap_or(f64::NAN) / 1e3;
    let reach = match highest {
        Some(l) if l > THESIS_LEVEL_CAP[1] => format!("level {l} and beyond fit"),
        Some(l) => format!("the highest level that fits is {l}"),
        None => "no level fits".into(),
    };
    Some(Claim {
        id: "cpu-tessellation-level-cap",
        claim: "WebGL['s CPU tessellation] level is at most set to 7 or 8 on testing machine",
        source: "Chapter 6, Problems, Tessellation, p. 42",
        measured: format!(
            "the CPU lattice of Suzanne (one-shot, one thread): level {} gives {} triangles and {} \
             vertices in {:.0} ms; scaled by its triangles (4^L a patch: level 7 is {:.1} M, \
             level 8 {:.1} M) level 7 takes {:.1} s, level 8 {:.1} s, level 9 {:.1} s; within the \
             browser's {:.0} s script budget {reach} — the cap is the CPU's time, not a WebGL \
             limit (past 65535 vertices a tier without OES_element_index_uint needs split draws, \
             which portloss makes)",
            last.level,
            last.triangles,
            last.vertices,
            last.cpu_ms,
            input_triangles as f64 * 4f64.powi(7) / 1e6,
            input_triangles as f64 * 4f64.powi(8) / 1e6,
            at(7),
            at(8),
            at(9),
            SCRIPT_BUDGET_MS / 1e3,
        ),
        verdict,
    })
}

/// The grid's tessellated scene and the same mesh without tessellation (Table 1's two Monkey
/// rows).
const TESSELLATED: &str = figures::SCENES[1].1;
const UNTESSELLATED: &str = figures::SCENES[2].1;

/// "Without GPU tessellation WebGL's performance is much worse", per web profile that
/// tessellates on the CPU, in two parts:
/// - a level change: the CPU lattice costs more than one frame at 60 Hz
///   ([`FRAME_AT_60_HZ_MS`]; gl4 changes its hardware level with a uniform);
/// - every frame: the tessellation's frame cost (the tessellated scene's frame time less the
///   untessellated one's, means over the methods: same mesh, same AO) is more than
///   [`MUCH_WORSE`] times gl4's, and more than the frame spread ([`SAME_TIME`]) of the
///   untessellated frame.
pub fn tessellation_cost(cells: &[GridCell]) -> Option<Claim> {
    let frame = |scene, p: &str| mean_of(cells, Some(scene), p, None, |c| Some(c.frame_ms));
    let extra = |p: &str| Some(frame(TESSELLATED, p)? - frame(UNTESSELLATED, p)?);
    let gl4_extra = extra("gl4")?;
    let mut parts = Vec::new();
    let (mut held, mut of) = (0, 0);
    for p in &profiles(cells) {
        let cpu = cells
            .iter()
            .filter(|c| &c.profile == p && c.scene == TESSELLATED)
            .find_map(|c| c.cpu_tessellation_ms);
        let (Some(cpu), Some(webgl_extra), Some(plain)) = (cpu, extra(p), frame(UNTESSELLATED, p))
        else {
            continue;
        };
        of += 2;
        let level_change = cpu > FRAME_AT_60_HZ_MS;
        let per_frame = webgl_extra > MUCH_WORSE * gl4_extra.max(0.0)
            && webgl_extra > (SAME_TIME - 1.0) * plain;
        held += level_change as usize + per_frame as usize;
        parts.push(format!(
            "{p}: {cpu:.1} ms on the CPU per level change ({} a 60 Hz frame); the tessellation \
             adds {webgl_extra:.1} ms to a frame against gl4's {gl4_extra:.1} ms ({})",
            if level_change { "more than" } else { "within" },
            if per_frame {
                "much worse"
            } else {
                "not much worse"
            }
        ));
    }
    judged(
        "cpu-tessellation-much-worse",
        "since WebGL cannot tessellate with GPU, the performance is much worse",
        "Chapter 6, Problems, Tessellation, p. 42",
        format!(
            "{} (a frame's tessellation cost: `{TESSELLATED}` less `{UNTESSELLATED}`, means over \
             the methods; \"much worse\" read as more than twice gl4's)",
            parts.join("; ")
        ),
        (held, of),
    )
}

/// "WebGL 2 still lacks array textures", answered by the webgl2 profile's HBAO+, which asks for
/// 16-layer texture arrays (written a layer per attachment through `framebufferTextureLayer`):
/// holds where it could not have them (its pass fell back to separate textures); does not hold
/// where it ran on arrays and its final image agrees with gl4's (FLIP mean at most
/// [`crate::browser::FLIP_MEAN_BAR`], portloss's bar for agreeing images); holds in part where
/// it ran on arrays but its image does not agree (they exist, but do not serve HBAO+ as gl4's).
pub fn webgl2_arrays(w: &Webgl2HbaoPlus) -> Claim {
    let bar = crate::browser::FLIP_MEAN_BAR;
    let verdict = match (w.texture_arrays, w.flip_vs_gl4 <= bar) {
        (false, _) => Verdict::Holds,
        (true, true) => Verdict::DoesNotHold,
        (true, false) => Verdict::HoldsInPart,
    };
    let ran = if w.texture_arrays {
        "on 16-layer texture arrays (TEXTURE_2D_ARRAY, texStorage3D, framebufferTextureLayer, \
         sampler2DArray: WebGL 2.0 §3.7 from OpenGL ES 3.0 §3.8.3)"
            .to_string()
    } else {
        format!(
            "without texture arrays ({})",
            w.fallback.as_deref().unwrap_or("no fallback named")
        )
    };
    Claim {
        id: "webgl2-lacks-array-textures",
        claim: "[WebGL 2.0:] Multiple render targets, texels etc are in 2.0 version while array \
                texture is still missing",
        source: "Chapter 7, Future (WebGL and Web Applications), p. 50",
        measured: format!(
            "webgl2's HBAO+ on `{}` ran {ran}; its final image against gl4's: FLIP {:.4} \
             ({} the {bar} bar)",
            w.scene,
            w.flip_vs_gl4,
            if w.flip_vs_gl4 <= bar {
                "within"
            } else {
                "over"
            }
        ),
        verdict,
    }
}

/// Every claim the record's figures answer, in the thesis' order.
pub fn claims(record: &ThesisRecord) -> Vec<Claim> {
    let cells = &record.cells;
    [
        hbao_plus_faster(cells),
        ssao_faster(cells),
        hbao_plus_worse_on_webgl(cells),
        hbao_better_than_ssao(cells),
        record.ssao_samples.as_ref().map(ssao_64_faster),
        cpu_level_cap(&record.tess_levels, record.input_triangles),
        tessellation_cost(cells),
        record.webgl2_hbao_plus.as_ref().map(webgl2_arrays),
    ]
    .into_iter()
    .flatten()
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use AoMethod::{Hbao, HbaoPlus, Ssao};

    const WEB: &str = "webgl1 (desktop)";
    const MIN: &str = "webgl1 (min)";

    fn cell(scene: &str, profile: &str, method: AoMethod) -> GridCell {
        GridCell {
            thesis_row: "",
            scene: scene.into(),
            profile: profile.into(),
            method,
            image: String::new(),
            run: String::new(),
            frame_ms: 10.0,
            ao_ms: 5.0,
            cpu_tessellation_ms: None,
            flip_vs_truth: None,
            occlusion_bias: None,
            occlusion_mae: None,
            occlusion_found: None,
            flip_vs_gl4: None,
        }
    }

    /// One cell a profile and method on one scene, `set` filling in the figures.
    fn grid(profiles: &[&str], set: impl Fn(&str, AoMethod, &mut GridCell)) -> Vec<GridCell> {
        let mut cells = Vec::new();
        for p in profiles {
            for m in AoMethod::ALL {
                let mut c = cell("hall", p, m);
                set(p, m, &mut c);
                cells.push(c);
            }
        }
        cells
    }

    fn verdict(claim: Option<Claim>) -> Verdict {
        claim.expect("the claim is judged").verdict
    }

    #[test]
    fn parts_make_the_verdict() {
        assert_eq!(Verdict::of_parts(0, 2), Verdict::DoesNotHold);
        assert_eq!(Verdict::of_parts(1, 2), Verdict::HoldsInPart);
        assert_eq!(Verdict::of_parts(2, 2), Verdict::Holds);
        assert_eq!(Verdict::HoldsInPart.to_string(), "holds in part");
        assert_eq!(
            serde_json::to_value(Verdict::DoesNotHold).unwrap(),
            "does_not_hold"
        );
    }

    #[test]
    fn faster_follows_the_ao_times_beyond_the_frame_spread() {
        // HBAO's time per profile; HBAO+ takes 10 ms everywhere.
        let claim = |gl4: f64, web: f64| {
            let cells = grid(&["gl4", WEB], |p, m, c| {
                c.ao_ms = match m {
                    Hbao if p == "gl4" => gl4,
                    Hbao => web,
                    _ => 10.0,
                }
            });
            verdict(hbao_plus_faster(&cells))
        };
        assert_eq!(claim(20.0, 20.0), Verdict::Holds);
        assert_eq!(claim(20.0, 10.2), Verdict::HoldsInPart);
        assert_eq!(claim(10.2, 9.0), Verdict::DoesNotHold);
        // SSAO against HBAO reads the same figures the other way round.
        let cells = grid(&["gl4"], |_, m, c| {
            c.ao_ms = if m == Ssao { 5.0 } else { 9.0 }
        });
        assert_eq!(verdict(ssao_faster(&cells)), Verdict::Holds);
        assert!(hbao_plus_faster(&[]).is_none(), "nothing measured");
    }

    #[test]
    fn hbao_plus_is_much_worse_on_webgl_only_past_twice_the_others_loss() {
        let claim = |web: f64, min: f64| {
            let cells = grid(&["gl4", WEB, MIN], |p, m, c| {
                if p != "gl4" {
                    c.flip_vs_gl4 = Some(match (p, m) {
                        (WEB, HbaoPlus) => web,
                        (_, HbaoPlus) => min,
                        _ => 0.01,
                    });
                }
            });
            verdict(hbao_plus_worse_on_webgl(&cells))
        };
        assert_eq!(claim(0.05, 0.03), Verdict::Holds);
        assert_eq!(claim(0.05, 0.015), Verdict::HoldsInPart);
        assert_eq!(claim(0.02, 0.01), Verdict::DoesNotHold);
    }

    #[test]
    fn hbao_is_better_than_ssao_where_both_horizon_methods_err_less() {
        let claim = |web_hbao_plus: f64| {
            let cells = grid(&["gl4", WEB], |p, m, c| {
                c.occlusion_mae = Some(match (p, m) {
                    (_, Ssao) => 0.09,
                    (WEB, HbaoPlus) => web_hbao_plus,
                    _ => 0.04,
                })
            });
            verdict(hbao_better_than_ssao(&cells))
        };
        assert_eq!(claim(0.05), Verdict::Holds);
        assert_eq!(claim(0.10), Verdict::HoldsInPart);
        let cells = grid(&["gl4"], |_, m, c| {
            c.occlusion_mae = Some(if m == Ssao { 0.03 } else { 0.04 })
        });
        assert_eq!(verdict(hbao_better_than_ssao(&cells)), Verdict::DoesNotHold);
    }

    #[test]
    fn sixty_four_ssao_samples_are_faster_only_beyond_the_frame_spread() {
        let claim = |ms_16, ms_64| {
            ssao_64_faster(&SsaoSamples {
                scene: "hall".into(),
                ms_16,
                ms_64,
            })
            .verdict
        };
        assert_eq!(claim(10.0, 5.0), Verdict::Holds);
        assert_eq!(claim(10.0, 9.8), Verdict::DoesNotHold);
        assert_eq!(claim(5.0, 10.0), Verdict::DoesNotHold);
    }

    /// Levels 0 to 6, level 6 taking `ms_6` and each lower a quarter of the next.
    fn levels(ms_6: f64) -> Vec<TessLevel> {
        (0..=6)
            .map(|level| TessLevel {
                level,
                triangles: 968 << (2 * level),
                vertices: 500 << (2 * level),
                cpu_ms: ms_6 / 4f64.powi(6 - level as i32),
            })
            .collect()
    }

    #[test]
    fn the_level_cap_is_the_highest_lattice_within_the_script_budget() {
        let claim = |ms_6| verdict(cpu_level_cap(&levels(ms_6), 968));
        // 537 ms at level 6 (README's machine): level 8 takes 8.6 s, level 9 34 s.
        assert_eq!(highest_level_in_budget(&levels(537.0)), Some(8));
        assert_eq!(claim(537.0), Verdict::Holds);
        // 2 s: level 7 takes 8 s, level 8 32 s.
        assert_eq!(claim(2000.0), Verdict::Holds);
        // A fast machine reaches level 9: no cap at 7 or 8.
        assert_eq!(highest_level_in_budget(&levels(100.0)), Some(9));
        assert_eq!(claim(100.0), Verdict::DoesNotHold);
        // A slow one caps lower than the thesis.
        assert_eq!(highest_level_in_budget(&levels(5000.0)), Some(6));
        assert_eq!(claim(5000.0), Verdict::HoldsInPart);
        assert_eq!(highest_level_in_budget(&levels(1e9)), None);
        assert_eq!(claim(1e9), Verdict::HoldsInPart);
        assert!(cpu_level_cap(&[], 968).is_none());
    }

    #[test]
    fn lattice_time_is_measured_or_scaled_by_the_triangles() {
        let l = levels(100.0);
        assert_eq!(lattice_ms(&l, 6), Some(100.0));
        assert_eq!(lattice_ms(&l, 5), Some(25.0));
        assert_eq!(lattice_ms(&l, 8), Some(1600.0));
        assert_eq!(lattice_ms(&[], 8), None);
    }

    /// gl4 and webgl1 (desktop) on both Monkey scenes: gl4's frames 10 ms untessellated, 12 ms
    /// tessellated; webgl1's untessellated 10 ms, tessellated `web_tess`, `cpu` ms a level change.
    fn tess_cells(web_tess: f64, cpu: f64) -> Vec<GridCell> {
        let mut cells = Vec::new();
        for (scene, gl4, web) in [(UNTESSELLATED, 10.0, 10.0), (TESSELLATED, 12.0, web_tess)] {
            for m in AoMethod::ALL {
                let mut c = cell(scene, "gl4", m);
                c.frame_ms = gl4;
                cells.push(c);
                let mut c = cell(scene, WEB, m);
                c.frame_ms = web;
                c.cpu_tessellation_ms = (scene == TESSELLATED).then_some(cpu);
                cells.push(c);
            }
        }
        cells
    }

    #[test]
    fn cpu_tessellation_is_much_worse_per_level_change_and_per_frame_apart() {
        let claim = |web_tess, cpu| verdict(tessellation_cost(&tess_cells(web_tess, cpu)));
        // Adds 8 ms a frame (gl4: 2) and 40 ms a level change.
        assert_eq!(claim(18.0, 40.0), Verdict::Holds);
        // Adds 3 ms a frame: not twice gl4's 2.
        assert_eq!(claim(13.0, 40.0), Verdict::HoldsInPart);
        assert_eq!(claim(18.0, 5.0), Verdict::HoldsInPart);
        assert_eq!(claim(11.0, 5.0), Verdict::DoesNotHold);
        // gl4's tessellation free (within noise, even below zero): webgl1's must still pass the
        // frame spread to count.
        let mut cells = tess_cells(10.3, 5.0);
        for c in cells.iter_mut().filter(|c| c.profile == "gl4") {
            c.frame_ms = 10.0;
        }
        assert_eq!(verdict(tessellation_cost(&cells)), Verdict::DoesNotHold);
        assert!(tessellation_cost(&grid(&["gl4", WEB], |_, _, _| {})).is_none());
    }

    #[test]
    fn webgl2_arrays_answer_the_array_claim_with_the_image_against_gl4() {
        let claim = |texture_arrays, flip_vs_gl4| {
            webgl2_arrays(&Webgl2HbaoPlus {
                scene: "hall".into(),
                run: "runs/hall-webgl2".into(),
                texture_arrays,
                fallback: (!texture_arrays).then(|| "16 separate textures".into()),
                flip_vs_gl4,
            })
            .verdict
        };
        assert_eq!(claim(true, 0.0), Verdict::DoesNotHold);
        assert_eq!(claim(true, 0.2), Verdict::HoldsInPart);
        assert_eq!(claim(false, 0.0), Verdict::Holds);
    }
}
