//! A tier from a real device: the capability JSON of `browser/replay.html?caps` (opened in any
//! browser, or by `portloss browser-check --caps FILE`) turned into a tier file.
//!
//! Limits, extensions and precision formats are copied as the browser reported them. Where the
//! page also measured what a float qualifier computes (`measured_precision`, format version 2)
//! and that differs from what its format implies, the measurement wins and goes into
//! `[precision.computed]`: portloss then computes what the device computes, and still answers
//! `getShaderPrecisionFormat` with what the device reports.

use super::tier::{ComputedPrecision, FloatModel, Precision, PrecisionFormat};
use super::{Extension, StagePrecision, Tier, TierPrecision};
use anyhow::{bail, Context, Result};
use serde::Deserialize;
use std::collections::BTreeMap;

/// The capability page's `format` field.
const CAPS_FORMAT: &str = "portloss-webgl1-caps";

/// A tier built from a capability file, with what could not be carried over.
pub struct Imported {
    pub tier: Tier,
    /// Extensions the browser offers that portloss does not model (left out of the tier).
    pub unmodelled_extensions: Vec<String>,
    /// One line per qualifier whose measured model overrides its format's.
    pub overrides: Vec<String>,
    /// The browser, as the file names it (user agent and renderer).
    pub source: String,
}

#[derive(Deserialize)]
struct Caps {
    format: String,
    version: u32,
    #[serde(rename = "userAgent")]
    user_agent: String,
    context: CapsContext,
    limits: BTreeMap<String, Option<serde_json::Value>>,
    extensions: Vec<String>,
    precision: BTreeMap<String, BTreeMap<String, Option<CapsFormat>>>,
    #[serde(default)]
    measured_precision: Option<BTreeMap<String, BTreeMap<String, Option<Measured>>>>,
}

#[derive(Deserialize)]
struct CapsContext {
    #[serde(rename = "RENDERER")]
    renderer: String,
    #[serde(rename = "UNMASKED_RENDERER_WEBGL", default)]
    unmasked_renderer: Option<String>,
}

#[derive(Deserialize, Clone, Copy)]
struct CapsFormat {
    #[serde(rename = "rangeMin")]
    range_min: u8,
    #[serde(rename = "rangeMax")]
    range_max: u8,
    precision: u8,
}

#[derive(Deserialize, Clone, Copy)]
struct Measured {
    precision: u8,
}

/// The model a measured precision shows: binary32 from its 23 bits, binary16 at 10 or fewer
/// (lowp's tiny range may end the probe early); anything else is no model portloss has.
fn measured_model(bits: u8) -> Option<FloatModel> {
    match bits {
        23.. => Some(FloatModel::Fp32),
        0..=10 => Some(FloatModel::Fp16),
        _ => None,
    }
}

/// Read the capability JSON `text` (from `origin`, which starts every error) as a tier named
/// `name`, checked as any tier file is.
pub fn tier_from_caps(text: &str, origin: &str, name: &str) -> Result<Imported> {
    let caps: Caps = serde_json::from_str(text)
        .with_context(|| format!("{origin}: not a capability file of replay.html?caps"))?;
    if caps.format != CAPS_FORMAT {
        bail!(
            "{origin}: format is `{}`, not `{CAPS_FORMAT}` (open browser/replay.html?caps to make one)",
            caps.format
        );
    }
    if !(1..=2).contains(&caps.version) {
        bail!(
            "{origin}: capability format version {} is not one this portloss reads (1 or 2)",
            caps.version
        );
    }
    let limit = |gl_name: &str| -> Result<Option<u32>> {
        match caps.limits.get(gl_name) {
            None => bail!("{origin}: limits.{gl_name} is missing"),
            Some(None) => Ok(None),
            Some(Some(v)) => v
                .as_u64()
                .and_then(|n| u32::try_from(n).ok())
                .map(Some)
                .with_context(|| format!("{origin}: limits.{gl_name} is {v}, not a count")),
        }
    };
    let required = |gl_name: &str| -> Result<u32> {
        limit(gl_name)?.with_context(|| format!("{origin}: limits.{gl_name} is null"))
    };
    let stage = |stage: &str| -> Result<StagePrecision> {
        let formats = caps
            .precision
            .get(stage)
            .with_context(|| format!("{origin}: precision.{stage} is missing"))?;
        let format = |ty: &str| -> Result<PrecisionFormat> {
            Ok(match formats.get(ty) {
                None => bail!("{origin}: precision.{stage}.{ty} is missing"),
                Some(None) => PrecisionFormat::UNSUPPORTED,
                Some(Some(f)) => PrecisionFormat::from([f.range_min, f.range_max, f.precision]),
            })
        };
        Ok(StagePrecision {
            high_float: format("HIGH_FLOAT")?,
            medium_float: format("MEDIUM_FLOAT")?,
            low_float: format("LOW_FLOAT")?,
            high_int: format("HIGH_INT")?,
            medium_int: format("MEDIUM_INT")?,
            low_int: format("LOW_INT")?,
        })
    };
    let (vertex, fragment) = (stage("VERTEX_SHADER")?, stage("FRAGMENT_SHADER")?);

    let mut extensions = Vec::new();
    let mut unmodelled_extensions = Vec::new();
    for e in &caps.extensions {
        match Extension::from_name(e) {
            Some(x) => extensions.push(x),
            None => unmodelled_extensions.push(e.clone()),
        }
    }
    extensions.sort();
    let draw_buffers = if extensions.contains(&Extension::WEBGL_draw_buffers) {
        required("MAX_DRAW_BUFFERS_WEBGL")?
    } else {
        1
    };

    let mut overrides = Vec::new();
    let mut computed = ComputedPrecision::default();
    if let Some(measured) = &caps.measured_precision {
        for (stage_name, formats, out) in [
            ("VERTEX_SHADER", &vertex, &mut computed.vertex),
            ("FRAGMENT_SHADER", &fragment, &mut computed.fragment),
        ] {
            for (ty, p) in [
                ("HIGH_FLOAT", Precision::Highp),
                ("MEDIUM_FLOAT", Precision::Mediump),
                ("LOW_FLOAT", Precision::Lowp),
            ] {
                let Some(Some(m)) = measured.get(stage_name).and_then(|s| s.get(ty)) else {
                    continue;
                };
                let Some(reported) = formats.float_model(p) else {
                    continue;
                };
                let Some(model) = measured_model(m.precision) else {
                    bail!(
                        "{origin}: measured_precision.{stage_name}.{ty} is {} bits, neither \
                         binary16 (10) nor binary32 (23): portloss has no model for it",
                        m.precision
                    );
                };
                if model != reported {
                    out.set(p, model);
                    overrides.push(format!(
                        "{stage_name} {ty}: reported {} ({}), measured {} bits: computed at {}",
                        formats.float(p),
                        reported.name(),
                        m.precision,
                        model.name()
                    ));
                }
            }
        }
    }

    let tier = Tier {
        name: name.to_string(),
        max_texture_image_units: required("MAX_TEXTURE_IMAGE_UNITS")?,
        max_combined_texture_image_units: required("MAX_COMBINED_TEXTURE_IMAGE_UNITS")?,
        max_vertex_texture_image_units: required("MAX_VERTEX_TEXTURE_IMAGE_UNITS")?,
        max_fragment_uniform_vectors: required("MAX_FRAGMENT_UNIFORM_VECTORS")?,
        max_vertex_uniform_vectors: required("MAX_VERTEX_UNIFORM_VECTORS")?,
        max_varying_vectors: required("MAX_VARYING_VECTORS")?,
        max_vertex_attribs: required("MAX_VERTEX_ATTRIBS")?,
        max_texture_size: required("MAX_TEXTURE_SIZE")?,
        max_renderbuffer_size: required("MAX_RENDERBUFFER_SIZE")?,
        max_draw_buffers: draw_buffers,
        fragment_precision_high: fragment.high_float.is_supported(),
        extensions,
        precision: TierPrecision {
            vertex,
            fragment,
            computed,
        },
        below_spec_minimums: false,
    };
    tier.check().map_err(|e| {
        anyhow::anyhow!("{origin}: the browser's capabilities make no valid tier: {e}")
    })?;
    let renderer = caps
        .context
        .unmasked_renderer
        .unwrap_or(caps.context.renderer);
    Ok(Imported {
        tier,
        unmodelled_extensions,
        overrides,
        source: format!("{renderer}; {}", caps.user_agent),
    })
}

/// `text` as it may stand in a TOML comment, which allows no control character but tab (a
/// newline would end the comment): each other one written as its escape. The browser's strings
/// and extension names come from the capability file as they are.
fn comment_safe(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() && c != '\t' {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

impl Imported {
    /// The tier file: a header saying where it came from and what was left out, then the tier.
    pub fn to_toml(&self, origin: &str) -> Result<String> {
        let mut out = format!(
            "# Generated by `portloss tier import {}` from a browser's WebGL 1 capabilities\n\
             # (browser/replay.html?caps).\n# Browser: {}\n",
            comment_safe(origin),
            comment_safe(&self.source.replace('\n', " "))
        );
        if !self.overrides.is_empty() {
            out.push_str(
                "# [precision.computed]: this browser computes these qualifiers otherwise than it \
                 reports them\n# (measured by the page's probes); portloss computes what it \
                 computes:\n",
            );
            for o in &self.overrides {
                out.push_str(&format!("#   {}\n", comment_safe(o)));
            }
        }
        if !self.unmodelled_extensions.is_empty() {
            out.push_str("# Offered but not modelled by portloss (left out):\n");
            let mut line = String::from("#  ");
            for e in self.unmodelled_extensions.iter().map(|e| comment_safe(e)) {
                if line.len() + e.len() > 96 {
                    out.push_str(&line);
                    out.push('\n');
                    line = String::from("#  ");
                }
                line.push(' ');
                line.push_str(&e);
                line.push(',');
            }
            out.push_str(line.trim_end_matches(','));
            out.push('\n');
        }
        out.push('\n');
        out.push_str(&toml::to_string(&self.tier).context("writing the tier as TOML")?);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAPS_FILE: &str = "tests/data/caps/chromium-swiftshader.json";
    const CAPS: &str = include_str!("../../tests/data/caps/chromium-swiftshader.json");

    #[test]
    fn the_shipped_tier_is_the_import_of_the_shipped_capabilities() {
        let imported = tier_from_caps(CAPS, CAPS_FILE, "chromium-swiftshader").unwrap();
        assert_eq!(
            imported.to_toml(CAPS_FILE).unwrap(),
            include_str!("../../tiers/chromium-swiftshader.toml"),
            "regenerate with: portloss tier import {CAPS_FILE} --out tiers/chromium-swiftshader.toml"
        );
        // SwiftShader reports binary16 mediump and lowp and computes binary32: the tier
        // computes binary32 everywhere and still reports what the browser reports.
        for fragment in [false, true] {
            for p in Precision::ALL {
                assert_eq!(
                    imported.tier.precision.float_model(fragment, p),
                    Some(FloatModel::Fp32)
                );
            }
        }
        assert_eq!(imported.tier.precision.fragment.medium_float.precision, 10);
        assert_eq!(imported.overrides.len(), 4, "{:?}", imported.overrides);
        assert!(imported
            .unmodelled_extensions
            .contains(&"WEBGL_lose_context".to_string()));
    }

    /// Found by fuzzing (`tests/integration/fuzz.rs`): a DEL in an offered extension's name
    /// made the tier file's comment invalid TOML.
    #[test]
    fn control_characters_from_the_browser_stay_inside_the_header_comments() {
        let text = edited(|v| {
            v["userAgent"] = "Agent\r\nname = \"injected\"".into();
            v["extensions"]
                .as_array_mut()
                .unwrap()
                .push("EXT_\u{7f}odd\u{1}".into());
        });
        let imported = tier_from_caps(&text, "caps.json", "t").unwrap();
        let toml = imported.to_toml("caps.json").unwrap();
        let tier = Tier::parse(&toml, "imported").unwrap();
        assert_eq!(tier.name, "t");
        assert!(toml.contains("EXT_\\u{7f}odd\\u{1}"), "{toml}");
    }

    fn edited(edit: impl FnOnce(&mut serde_json::Value)) -> String {
        let mut v: serde_json::Value = serde_json::from_str(CAPS).unwrap();
        edit(&mut v);
        v.to_string()
    }

    fn error_of(text: &str) -> String {
        match tier_from_caps(text, "caps.json", "t") {
            Ok(_) => panic!("accepted"),
            Err(e) => format!("{e:#}"),
        }
    }

    #[test]
    fn bad_capability_files_are_refused_naming_the_field() {
        let e = error_of("{");
        assert!(e.starts_with("caps.json: not a capability file"), "{e}");
        let e = error_of(&edited(|v| v["format"] = "other".into()));
        assert!(e.contains("format is `other`"), "{e}");
        let e = error_of(&edited(|v| v["version"] = 9.into()));
        assert!(e.contains("version 9"), "{e}");
        let e = error_of(&edited(|v| {
            v["limits"]
                .as_object_mut()
                .unwrap()
                .remove("MAX_VARYING_VECTORS");
        }));
        assert!(e.contains("limits.MAX_VARYING_VECTORS is missing"), "{e}");
        let e = error_of(&edited(|v| v["limits"]["MAX_TEXTURE_SIZE"] = (-1).into()));
        assert!(
            e.contains("limits.MAX_TEXTURE_SIZE is -1, not a count"),
            "{e}"
        );
        let e = error_of(&edited(|v| {
            v["measured_precision"]["FRAGMENT_SHADER"]["MEDIUM_FLOAT"]["precision"] = 14.into()
        }));
        assert!(
            e.contains("measured_precision.FRAGMENT_SHADER.MEDIUM_FLOAT is 14 bits"),
            "{e}"
        );
        // A browser below the spec's minimums makes no WebGL 1 tier: the tier check says why.
        let e = error_of(&edited(|v| v["limits"]["MAX_VARYING_VECTORS"] = 4.into()));
        assert!(
            e.contains("make no valid tier: max_varying_vectors is 4"),
            "{e}"
        );
    }

    #[test]
    fn version_1_files_have_no_measurements_and_keep_the_reported_models() {
        let text = edited(|v| {
            v["version"] = 1.into();
            v.as_object_mut().unwrap().remove("measured_precision");
        });
        let imported = tier_from_caps(&text, "caps.json", "t").unwrap();
        assert!(imported.overrides.is_empty());
        assert_eq!(
            imported
                .tier
                .precision
                .float_model(true, Precision::Mediump),
            Some(FloatModel::Fp16)
        );
    }
}
