//! "What the port changes": a row per change a pass made under a web profile and what forced
//! it, what each profile did not need, and which of the first profile's changes vanish under
//! the later ones. Built from the kinds and causes of the records, never their sentences.

use crate::passes::port::{Capability, Cause, PortChange};
use crate::profile::ProfileKind;
use crate::report::html::{para, Cell, Table};
use crate::report::model::{RunChanges, Section};
use crate::webgl1::rules;

/// What every pass changes under webgpu, beside the fallbacks the table lists.
const WEBGPU_CHANGES: &str = "Under webgpu every pass is its WGSL port (wgsl/, the same math as \
    glsl_shared/, validated by naga with WebGPU's rules and run here through naga's GLSL on the \
    OpenGL 4.5 context): texelFetch → textureLoad; loose uniforms → one uniform buffer a stage \
    (a bind group); #define constants → pipeline-overridable constants; WebGPU's framebuffer and \
    textures count rows from the top, so each entry file turns @builtin(position) into gl4's y-up \
    pixel and reads textures at flipped rows (wgsl/texel.wgsl); clip-space depth is [0, w], so \
    the geometry pass's vertex stage maps gl4's projection onto it. The timings are naga's GLSL on \
    this machine's driver, not a browser's WebGPU.";

/// The table's words for a change.
pub fn change_text(change: PortChange) -> &'static str {
    match change {
        PortChange::TexelFetchToTexture2D => {
            "texelFetch → texture2D at texel centres (UV sampling, NEAREST)"
        }
        PortChange::ArrayToTexturesAndIfChain => {
            "texture array layer → separate textures, the slice chosen by an if-else chain"
        }
        PortChange::SamplersOverPasses => {
            "one pass reading every slice → several passes, fewer samplers each"
        }
        PortChange::TargetsToRepeatedDraws => "multiple render targets → repeated draws",
        PortChange::GeometryDrawnTwice => {
            "one float G-buffer target → two RGBA8 targets, the geometry drawn twice"
        }
        PortChange::FloatTargetsToRgba8Packing => "float targets → values packed into RGBA8",
        PortChange::FloatTablesToRgba8 => "float data textures → two RGBA8 bytes a value",
        PortChange::R32fToRgbaFloat => "one-channel R32F → four-channel RGBA float",
        PortChange::LoopBoundsToDefines => "loop bounds → constants (#define)",
        PortChange::TessellationOnCpu => "tessellation shaders → PN evaluated on the CPU",
        PortChange::TessellationInVertexShader => {
            "tessellation shaders → PN evaluated in the vertex shader"
        }
        PortChange::TessellationInComputePass => {
            "tessellation shaders → PN evaluated in a compute pass"
        }
        PortChange::InstancingToReplicatedVertices => {
            "one instance a patch → the patch replicated into every vertex"
        }
    }
}

/// What a profile lacks, in words.
fn lacking(capability: Capability) -> &'static str {
    match capability {
        Capability::TexelFetch => "no texelFetch",
        Capability::DynamicLoopBounds => "loop bounds must be constant expressions",
        Capability::TextureArrays => "no texture arrays",
        Capability::DynamicSamplerIndexing => "samplers may be indexed by constants only",
        Capability::OneChannelFloatTargets => "no one-channel float colour targets",
        Capability::FloatColourTargets => "no float colour targets",
        Capability::FloatTextures => "no float textures",
        Capability::DrawBuffers => "fewer than 8 draw buffers",
        Capability::TextureUnits => "fewer than 16 fragment texture units",
        Capability::Instancing => "no instancing",
        Capability::TessellationShaders => "no tessellation shaders",
    }
}

/// What forced a change under `profile` at `tier`, said plainly.
pub fn cause_text(cause: &Cause, profile: ProfileKind, tier: &str) -> String {
    match cause {
        Cause::Api { lacks, rule } => {
            let rule = rule
                .as_deref()
                .map_or(String::new(), |id| format!(" (rule {id})"));
            format!("{profile} itself, at every tier: {}{rule}", lacking(*lacks))
        }
        Cause::Tier { lacks } => format!("tier {tier}: {}", lacking(*lacks)),
        Cause::Asked => "the command asked for it".into(),
    }
}

/// The rule a cause cites, as the rule table says it (shown on hovering the cause).
fn rule_title(cause: &Cause) -> Option<String> {
    let Cause::Api { rule: Some(id), .. } = cause else {
        return None;
    };
    let webgl2 = [
        &crate::webgl2::SHADER,
        &crate::webgl2::NO_TESSELLATION,
        &crate::webgl2::FLOAT_RENDER_TARGET,
        &crate::webgl2::LIMIT,
    ];
    rules::ALL
        .iter()
        .chain(webgl2.iter())
        .find(|r| r.id == id.as_str())
        .map(|r| r.to_string())
}

fn section_name(section: Section) -> String {
    section.map_or("—".into(), |m| m.to_string())
}

fn list(changes: &[PortChange]) -> String {
    if changes.is_empty() {
        return "none".into();
    }
    changes
        .iter()
        .map(|&c| change_text(c))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The section's body: the table, then per run what was not needed and what the later
/// profiles carry; `webgpu` adds what every pass changes under webgpu.
pub fn html(runs: &[RunChanges], webgpu: bool) -> String {
    let mut t = Table::new(
        "changes",
        &[
            "what the port changes",
            "profile",
            "pass",
            "AO method",
            "tier",
            "why (from the record)",
        ],
    );
    let mut s = String::new();
    for run in runs {
        for row in &run.rows {
            let why: Vec<String> = row
                .causes
                .iter()
                .map(|c| cause_text(c, row.profile, row.tier))
                .collect();
            let titles: Vec<String> = row.causes.iter().filter_map(|c| rule_title(c)).collect();
            t.row(vec![
                change_text(row.change).into(),
                row.profile.name().into(),
                row.pass.name().into(),
                section_name(row.section).into(),
                row.tier.into(),
                Cell {
                    text: why.join("; "),
                    title: (!titles.is_empty()).then(|| titles.join("\n")),
                },
            ]);
        }
        for p in &run.profiles {
            let not_needed = p.not_needed();
            if !not_needed.is_empty() {
                s += &para(&format!(
                    "Not needed under {} at tier {} in this scene: {}.",
                    p.profile,
                    p.tier,
                    list(&not_needed)
                ));
            }
        }
        for c in &run.carried {
            s += &para(&format!(
                "{}'s changes under {}: {} vanish ({}); {} remain ({}).",
                c.from,
                c.to,
                c.vanish.len(),
                list(&c.vanish),
                c.remain.len(),
                list(&c.remain)
            ));
        }
    }
    if webgpu {
        s += &para(WEBGPU_CHANGES);
    }
    if t.is_empty() {
        return para("Every web profile ran every pass as gl4 does: no fallback was needed.") + &s;
    }
    t.html() + &s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::passes::PassId;
    use crate::profile::ProfileKind::{Webgl1, Webgl2};
    use crate::report::data::PassRecordData;
    use crate::report::model::tests::record;
    use crate::report::model::{port_changes, ProfileRecords};
    use crate::scene::AoMethod;

    /// Every change once, each with a cause of every kind, over two profiles.
    fn records() -> (Vec<PassRecordData>, Vec<PassRecordData>) {
        let causes = [
            Cause::api(Capability::TexelFetch, rules::NO_TEXEL_FETCH.id),
            Cause::tier(Capability::FloatColourTargets),
            Cause::Asked,
        ];
        let all: Vec<(PortChange, Cause)> = PortChange::ALL
            .iter()
            .enumerate()
            .map(|(i, &c)| (c, causes[i % causes.len()].clone()))
            .collect();
        let (a, b) = all.split_at(5);
        (
            vec![record(PassId::Geometry, a), record(PassId::Tessellate, b)],
            vec![record(PassId::Ssao, &all[2..4])],
        )
    }

    fn page(shared: &[PassRecordData], ssao: &[PassRecordData]) -> String {
        let run = port_changes(&[
            ProfileRecords {
                profile: Webgl1,
                tier: "min",
                sections: vec![(None, shared), (Some(AoMethod::Ssao), ssao)],
            },
            ProfileRecords {
                profile: Webgl2,
                tier: "desktop",
                sections: vec![(Some(AoMethod::Ssao), ssao)],
            },
        ]);
        html(&[run], false)
    }

    #[test]
    fn the_table_names_every_change_and_cause_and_reads_no_detail() {
        let (mut shared, mut ssao) = records();
        let before = page(&shared, &ssao);
        for c in PortChange::ALL {
            assert!(before.contains(change_text(c)), "{c:?} has no row");
        }
        assert!(
            before.contains("webgl1 itself, at every tier: no texelFetch (rule no-texel-fetch)")
        );
        assert!(before.contains("title=\"no-texel-fetch (WebGL 1.0 §4.3"));
        assert!(before.contains("tier min: no float colour targets"));
        assert!(before.contains("the command asked for it"));
        assert!(before.contains("webgl1&#39;s changes under webgl2: 11 vanish"));
        // Every sentence reworded: the same page.
        for rec in shared.iter_mut().chain(ssao.iter_mut()) {
            for f in &mut rec.fallbacks {
                f.detail = format!("reworded: {}", f.detail.to_uppercase());
            }
        }
        assert_eq!(page(&shared, &ssao), before);
    }

    #[test]
    fn no_change_anywhere_says_so() {
        let none = [record(PassId::Geometry, &[])];
        let run = port_changes(&[ProfileRecords {
            profile: Webgl2,
            tier: "desktop",
            sections: vec![(None, &none)],
        }]);
        let page = html(&[run], false);
        assert!(page.starts_with("<p>Every web profile ran every pass as gl4 does"));
        assert!(page.contains("Not needed under webgl2 at tier desktop"));
    }
}
