//! WebGL 1 capability tiers. A tier is data: limits a page would read from `getParameter`,
//! whether fragment `highp` exists, what each precision qualifier is (`getShaderPrecisionFormat`)
//! and which extensions `getExtension` may grant.
//!
//! The built-in tiers are the TOML files in `tiers/` (`min`: the WebGL 1.0 / ES 2.0 minimums;
//! `desktop` and `mobile`: typical browsers, docs/DESIGN.md §1), embedded in the binary and read and
//! checked by the same code as a user's tier file ([`Tier::parse`]).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;

/// The WebGL 1 extensions portloss knows. Names are the ones a page passes to `getExtension`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
#[allow(non_camel_case_types)]
pub enum Extension {
    OES_texture_float,
    OES_texture_float_linear,
    OES_texture_half_float,
    OES_texture_half_float_linear,
    WEBGL_color_buffer_float,
    EXT_color_buffer_half_float,
    WEBGL_depth_texture,
    WEBGL_draw_buffers,
    OES_standard_derivatives,
    OES_element_index_uint,
    EXT_frag_depth,
    EXT_shader_texture_lod,
    ANGLE_instanced_arrays,
    OES_vertex_array_object,
}

impl Extension {
    pub const ALL: [Extension; 14] = [
        Extension::OES_texture_float,
        Extension::OES_texture_float_linear,
        Extension::OES_texture_half_float,
        Extension::OES_texture_half_float_linear,
        Extension::WEBGL_color_buffer_float,
        Extension::EXT_color_buffer_half_float,
        Extension::WEBGL_depth_texture,
        Extension::WEBGL_draw_buffers,
        Extension::OES_standard_derivatives,
        Extension::OES_element_index_uint,
        Extension::EXT_frag_depth,
        Extension::EXT_shader_texture_lod,
        Extension::ANGLE_instanced_arrays,
        Extension::OES_vertex_array_object,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Extension::OES_texture_float => "OES_texture_float",
            Extension::OES_texture_float_linear => "OES_texture_float_linear",
            Extension::OES_texture_half_float => "OES_texture_half_float",
            Extension::OES_texture_half_float_linear => "OES_texture_half_float_linear",
            Extension::WEBGL_color_buffer_float => "WEBGL_color_buffer_float",
            Extension::EXT_color_buffer_half_float => "EXT_color_buffer_half_float",
            Extension::WEBGL_depth_texture => "WEBGL_depth_texture",
            Extension::WEBGL_draw_buffers => "WEBGL_draw_buffers",
            Extension::OES_standard_derivatives => "OES_standard_derivatives",
            Extension::OES_element_index_uint => "OES_element_index_uint",
            Extension::EXT_frag_depth => "EXT_frag_depth",
            Extension::EXT_shader_texture_lod => "EXT_shader_texture_lod",
            Extension::ANGLE_instanced_arrays => "ANGLE_instanced_arrays",
            Extension::OES_vertex_array_object => "OES_vertex_array_object",
        }
    }

    pub fn from_name(name: &str) -> Option<Extension> {
        Extension::ALL.into_iter().find(|e| e.name() == name)
    }
}

/// A precision qualifier of GLSL ES 1.00.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    Lowp,
    Mediump,
    Highp,
}

impl Precision {
    pub const ALL: [Precision; 3] = [Precision::Lowp, Precision::Mediump, Precision::Highp];

    pub fn name(self) -> &'static str {
        match self {
            Precision::Lowp => "lowp",
            Precision::Mediump => "mediump",
            Precision::Highp => "highp",
        }
    }

    pub fn from_name(name: &str) -> Option<Precision> {
        Precision::ALL.into_iter().find(|p| p.name() == name)
    }
}

/// What `getShaderPrecisionFormat` reports for one qualifier and type: `[rangeMin, rangeMax,
/// precision]`, each a log2 (OpenGL ES 2.0.25 §6.1.8: the range is floor(log2) of the smallest
/// and largest magnitudes, the precision floor(-log2(eps)) where 1 + eps is the next value after
/// 1; integer formats have precision 0). `[0, 0, 0]` is a format the stage does not have (the
/// only one allowed to be missing is fragment highp).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(from = "[u8; 3]", into = "[u8; 3]")]
pub struct PrecisionFormat {
    pub range_min: u8,
    pub range_max: u8,
    pub precision: u8,
}

impl From<[u8; 3]> for PrecisionFormat {
    fn from([range_min, range_max, precision]: [u8; 3]) -> PrecisionFormat {
        PrecisionFormat {
            range_min,
            range_max,
            precision,
        }
    }
}

impl From<PrecisionFormat> for [u8; 3] {
    fn from(f: PrecisionFormat) -> [u8; 3] {
        [f.range_min, f.range_max, f.precision]
    }
}

impl fmt::Display for PrecisionFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{}, {}, {}]",
            self.range_min, self.range_max, self.precision
        )
    }
}

/// How portloss computes a float qualifier, derived from its format: IEEE binary32, or binary16
/// by deliberate rounding after each operation and at each store (see `webgl1::precision`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FloatModel {
    Fp32,
    Fp16,
}

impl FloatModel {
    pub fn name(self) -> &'static str {
        match self {
            FloatModel::Fp32 => "fp32",
            FloatModel::Fp16 => "fp16",
        }
    }
}

/// Float precision bits up to which a format is computed as fp16 (binary16 has 10).
const FP16_MAX_PRECISION: u8 = 10;
/// Float precision bits from which a format is computed as fp32: the GLSL ES 1.00 highp minimum
/// (16). No GPU has a highp between that and binary32's 23, so such a format runs at fp32.
const FP32_MIN_PRECISION: u8 = 16;

impl PrecisionFormat {
    pub const UNSUPPORTED: PrecisionFormat = PrecisionFormat {
        range_min: 0,
        range_max: 0,
        precision: 0,
    };

    pub fn is_supported(&self) -> bool {
        *self != PrecisionFormat::UNSUPPORTED
    }

    /// The model of a supported float format; `None` for `[0, 0, 0]`.
    pub fn float_model(&self) -> Option<FloatModel> {
        if !self.is_supported() {
            None
        } else if self.precision <= FP16_MAX_PRECISION {
            Some(FloatModel::Fp16)
        } else {
            Some(FloatModel::Fp32)
        }
    }
}

/// The six formats of one shader stage, named as `getShaderPrecisionFormat`'s `precisiontype`
/// (HIGH_FLOAT, MEDIUM_FLOAT, ...).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StagePrecision {
    pub high_float: PrecisionFormat,
    pub medium_float: PrecisionFormat,
    pub low_float: PrecisionFormat,
    pub high_int: PrecisionFormat,
    pub medium_int: PrecisionFormat,
    pub low_int: PrecisionFormat,
}

impl StagePrecision {
    pub fn float(&self, p: Precision) -> PrecisionFormat {
        match p {
            Precision::Highp => self.high_float,
            Precision::Mediump => self.medium_float,
            Precision::Lowp => self.low_float,
        }
    }

    pub fn int(&self, p: Precision) -> PrecisionFormat {
        match p {
            Precision::Highp => self.high_int,
            Precision::Mediump => self.medium_int,
            Precision::Lowp => self.low_int,
        }
    }

    /// How floats of qualifier `p` are computed in this stage; `None` where the stage lacks the
    /// qualifier (fragment highp without GL_FRAGMENT_PRECISION_HIGH).
    pub fn float_model(&self, p: Precision) -> Option<FloatModel> {
        self.float(p).float_model()
    }

    /// `(field, format)` of every format, in file order.
    fn fields(&self) -> [(&'static str, PrecisionFormat, bool); 6] {
        [
            ("high_float", self.high_float, true),
            ("medium_float", self.medium_float, true),
            ("low_float", self.low_float, true),
            ("high_int", self.high_int, false),
            ("medium_int", self.medium_int, false),
            ("low_int", self.low_int, false),
        ]
    }
}

/// Both stages' formats: the `[precision.vertex]` and `[precision.fragment]` tables of a tier,
/// and, where a device computes otherwise than it reports, `[precision.computed]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TierPrecision {
    pub vertex: StagePrecision,
    pub fragment: StagePrecision,
    /// How the device was measured to compute a float qualifier where that is not what its
    /// format implies (Chromium on SwiftShader reports mediump as `[15, 15, 10]` and computes it
    /// at fp32). Absent: the model follows the format.
    #[serde(default, skip_serializing_if = "ComputedPrecision::is_empty")]
    pub computed: ComputedPrecision,
}

/// Measured float models that override the formats' (`[precision.computed]`): per stage, per
/// float qualifier, `"fp32"` or `"fp16"`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComputedPrecision {
    #[serde(default, skip_serializing_if = "StageComputed::is_empty")]
    pub vertex: StageComputed,
    #[serde(default, skip_serializing_if = "StageComputed::is_empty")]
    pub fragment: StageComputed,
}

impl ComputedPrecision {
    pub fn is_empty(&self) -> bool {
        self.vertex.is_empty() && self.fragment.is_empty()
    }
}

/// One stage's measured float models; `None` where the format's model holds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageComputed {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub high_float: Option<FloatModel>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub medium_float: Option<FloatModel>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub low_float: Option<FloatModel>,
}

impl StageComputed {
    pub fn is_empty(&self) -> bool {
        *self == StageComputed::default()
    }

    pub fn float(&self, p: Precision) -> Option<FloatModel> {
        match p {
            Precision::Highp => self.high_float,
            Precision::Mediump => self.medium_float,
            Precision::Lowp => self.low_float,
        }
    }

    pub fn set(&mut self, p: Precision, model: FloatModel) {
        let slot = match p {
            Precision::Highp => &mut self.high_float,
            Precision::Mediump => &mut self.medium_float,
            Precision::Lowp => &mut self.low_float,
        };
        *slot = Some(model);
    }
}

/// The least each qualifier may be (GLSL ES 1.00.17 §4.5.2, "Precision Qualifiers": highp float
/// range (-2^62, 2^62) with relative precision 2^-16, mediump (-2^14, 2^14) and 2^-10, lowp
/// (-2, 2) and absolute 2^-8; highp int (-2^16, 2^16), mediump (-2^10, 2^10), lowp (-2^8, 2^8)),
/// as `getShaderPrecisionFormat` would report them.
const PRECISION_MINIMUMS: [(&str, [u8; 3]); 6] = [
    ("high_float", [62, 62, 16]),
    ("medium_float", [14, 14, 10]),
    ("low_float", [1, 1, 8]),
    ("high_int", [16, 16, 0]),
    ("medium_int", [10, 10, 0]),
    ("low_int", [8, 8, 0]),
];

impl TierPrecision {
    /// How portloss computes floats of qualifier `p` in the vertex (`fragment == false`) or
    /// fragment stage: the measured model of `[precision.computed]`, else the format's; `None`
    /// where the stage lacks the qualifier.
    pub fn float_model(&self, fragment: bool, p: Precision) -> Option<FloatModel> {
        let (formats, computed) = if fragment {
            (&self.fragment, &self.computed.fragment)
        } else {
            (&self.vertex, &self.computed.vertex)
        };
        let from_format = formats.float_model(p)?;
        Some(computed.float(p).unwrap_or(from_format))
    }

    /// What a tier's precision tables must satisfy: floats within binary32 (range <= 127,
    /// precision <= 23) and at fp16 (precision <= 10) or at least the highp minimum (>= 16), the
    /// only two models portloss computes; ints with precision 0 and range <= 31; lowp <= mediump
    /// <= highp in every field; every vertex format and fragment mediump/lowp present; fragment
    /// highp float and int both present or both `[0, 0, 0]`, as `fragment_precision_high` says;
    /// and, unless `below_spec_minimums`, every present format at least the GLSL ES minimum.
    fn check(
        &self,
        fragment_precision_high: bool,
        below_spec_minimums: bool,
    ) -> Result<(), String> {
        for (stage, formats) in [("vertex", &self.vertex), ("fragment", &self.fragment)] {
            let fields = formats.fields();
            for (field, f, is_float) in fields {
                let name = format!("precision.{stage}.{field}");
                let optional = stage == "fragment" && field.starts_with("high");
                if !f.is_supported() {
                    if optional {
                        continue;
                    }
                    return Err(format!(
                        "{name} is [0, 0, 0] (not supported), but only fragment highp may be missing"
                    ));
                }
                if is_float {
                    if f.range_min > 127 || f.range_max > 127 || f.precision > 23 {
                        return Err(format!(
                            "{name} is {f}: a float format has range <= 127 and precision <= 23 \
                             (binary32)"
                        ));
                    }
                    if f.precision > FP16_MAX_PRECISION && f.precision < FP32_MIN_PRECISION {
                        return Err(format!(
                            "{name} is {f}: portloss computes a float qualifier at fp16 \
                             (precision <= {FP16_MAX_PRECISION}) or fp32 (precision >= \
                             {FP32_MIN_PRECISION}, the highp minimum), nothing in between"
                        ));
                    }
                } else if f.precision != 0 || f.range_min > 31 || f.range_max > 31 {
                    return Err(format!(
                        "{name} is {f}: an integer format has precision 0 and range <= 31"
                    ));
                }
                if !below_spec_minimums {
                    let (_, min) = PRECISION_MINIMUMS
                        .iter()
                        .find(|(n, _)| *n == field)
                        .expect("every field has a minimum");
                    let min = PrecisionFormat::from(*min);
                    if f.range_min < min.range_min
                        || f.range_max < min.range_max
                        || f.precision < min.precision
                    {
                        return Err(format!(
                            "{name} is {f}, below the minimum {min} (GLSL ES 1.00 §4.5.2): no \
                             WebGL 1 device reports less; set below_spec_minimums = true to \
                             model one anyway"
                        ));
                    }
                }
            }
            // lowp <= mediump <= highp, field by field (a missing highp is not compared).
            for (kind, get) in [
                (
                    "float",
                    StagePrecision::float as fn(&StagePrecision, Precision) -> _,
                ),
                ("int", StagePrecision::int),
            ] {
                let [low, medium, high] = Precision::ALL.map(|p| get(formats, p));
                let mut pairs = vec![("low", low, "medium", medium)];
                if high.is_supported() {
                    pairs.push(("medium", medium, "high", high));
                }
                for (a, fa, b, fb) in pairs {
                    if fa.range_min > fb.range_min
                        || fa.range_max > fb.range_max
                        || fa.precision > fb.precision
                    {
                        return Err(format!(
                            "precision.{stage}.{a}_{kind} {fa} exceeds precision.{stage}.{b}_{kind} \
                             {fb}: a lower qualifier is never more precise than a higher one"
                        ));
                    }
                }
            }
        }
        if !self.fragment.high_float.is_supported() && self.computed.fragment.high_float.is_some() {
            return Err(
                "precision.computed.fragment.high_float is set, but the fragment stage has no \
                 highp to compute"
                    .into(),
            );
        }
        let high = [self.fragment.high_float, self.fragment.high_int].map(|f| f.is_supported());
        if high[0] != high[1] {
            return Err(
                "precision.fragment.high_float and high_int are either both supported or both \
                 [0, 0, 0] (GL_FRAGMENT_PRECISION_HIGH covers both)"
                    .into(),
            );
        }
        if high[0] != fragment_precision_high {
            return Err(format!(
                "fragment_precision_high is {fragment_precision_high} but \
                 precision.fragment.high_float is {}: a fragment stage has highp exactly when \
                 its highp formats are not [0, 0, 0]",
                self.fragment.high_float
            ));
        }
        Ok(())
    }
}

/// Limits and features of one WebGL 1 tier: the fields of a tier file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tier {
    pub name: String,
    pub max_texture_image_units: u32,
    pub max_combined_texture_image_units: u32,
    pub max_vertex_texture_image_units: u32,
    pub max_fragment_uniform_vectors: u32,
    pub max_vertex_uniform_vectors: u32,
    pub max_varying_vectors: u32,
    pub max_vertex_attribs: u32,
    pub max_texture_size: u32,
    pub max_renderbuffer_size: u32,
    /// MAX_DRAW_BUFFERS_WEBGL (and MAX_COLOR_ATTACHMENTS_WEBGL) when WEBGL_draw_buffers is
    /// granted; 1 otherwise.
    pub max_draw_buffers: u32,
    /// Whether fragment shaders get `highp` (GL_FRAGMENT_PRECISION_HIGH).
    pub fragment_precision_high: bool,
    pub extensions: Vec<Extension>,
    /// What each precision qualifier is, per stage (`getShaderPrecisionFormat`), and so how
    /// portloss computes it.
    pub precision: TierPrecision,
    /// A tier file sets this to model a device below the WebGL 1 / ES 2.0 minimums (to see what
    /// breaks there): its limits are then not checked against them. Not a WebGL 1 device.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub below_spec_minimums: bool,
}

/// The built-in tiers: name and the text of `tiers/NAME.toml`.
const BUILT_IN_FILES: [(&str, &str); 4] = [
    ("min", include_str!("../../tiers/min.toml")),
    ("desktop", include_str!("../../tiers/desktop.toml")),
    ("mobile", include_str!("../../tiers/mobile.toml")),
    (
        "chromium-swiftshader",
        include_str!("../../tiers/chromium-swiftshader.toml"),
    ),
];

/// The text of a built-in tier (`built_in`: name and text of `DIR/NAME.toml`) or of a tier file,
/// and its origin for errors; `kind` ("tier", "webgl2 tier") names what is unknown.
pub fn tier_text(
    name_or_file: &str,
    built_in: &[(&str, &str)],
    dir: &str,
    kind: &str,
) -> anyhow::Result<(String, String)> {
    if let Some((name, text)) = built_in.iter().find(|(n, _)| *n == name_or_file) {
        return Ok((text.to_string(), format!("{dir}/{name}.toml (built in)")));
    }
    let path = Path::new(name_or_file);
    if !path.exists() {
        let names: Vec<&str> = built_in.iter().map(|(n, _)| *n).collect();
        anyhow::bail!(
            "unknown {kind} '{name_or_file}': use one of {} or the path of a tier TOML file",
            names.join(", ")
        );
    }
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot read tier file: {e}", path.display()))?;
    Ok((text, path.display().to_string()))
}

/// A limit of a tier file: its field, its GL name, its value in a tier.
type Limit = (&'static str, &'static str, fn(&Tier) -> u32);

/// The least a WebGL 1 implementation reports (OpenGL ES 2.0.25 Tables 6.18-6.20; WebGL 1.0
/// raises none of them) for each limit.
const SPEC_MINIMUMS: [(Limit, u32); 9] = [
    (
        ("max_texture_image_units", "MAX_TEXTURE_IMAGE_UNITS", |t| {
            t.max_texture_image_units
        }),
        8,
    ),
    (
        (
            "max_combined_texture_image_units",
            "MAX_COMBINED_TEXTURE_IMAGE_UNITS",
            |t| t.max_combined_texture_image_units,
        ),
        8,
    ),
    (
        (
            "max_fragment_uniform_vectors",
            "MAX_FRAGMENT_UNIFORM_VECTORS",
            |t| t.max_fragment_uniform_vectors,
        ),
        16,
    ),
    (
        (
            "max_vertex_uniform_vectors",
            "MAX_VERTEX_UNIFORM_VECTORS",
            |t| t.max_vertex_uniform_vectors,
        ),
        128,
    ),
    (
        ("max_varying_vectors", "MAX_VARYING_VECTORS", |t| {
            t.max_varying_vectors
        }),
        8,
    ),
    (
        ("max_vertex_attribs", "MAX_VERTEX_ATTRIBS", |t| {
            t.max_vertex_attribs
        }),
        8,
    ),
    (
        ("max_texture_size", "MAX_TEXTURE_SIZE", |t| {
            t.max_texture_size
        }),
        64,
    ),
    (
        ("max_renderbuffer_size", "MAX_RENDERBUFFER_SIZE", |t| {
            t.max_renderbuffer_size
        }),
        1,
    ),
    (
        ("max_draw_buffers", "MAX_DRAW_BUFFERS", |t| {
            t.max_draw_buffers
        }),
        1,
    ),
];

/// Extensions that exist only on top of another (each one's specification requires the other).
const EXTENSION_NEEDS: [(Extension, Extension); 4] = [
    (
        Extension::OES_texture_float_linear,
        Extension::OES_texture_float,
    ),
    (
        Extension::WEBGL_color_buffer_float,
        Extension::OES_texture_float,
    ),
    (
        Extension::OES_texture_half_float_linear,
        Extension::OES_texture_half_float,
    ),
    (
        Extension::EXT_color_buffer_half_float,
        Extension::OES_texture_half_float,
    ),
];

/// WEBGL_draw_buffers guarantees at least 4 colour attachments; portloss's one
/// `max_draw_buffers` stands for MAX_COLOR_ATTACHMENTS_WEBGL too.
const DRAW_BUFFERS_MINIMUM: u32 = 4;

impl Tier {
    /// `chromium-swiftshader` is `portloss tier import` of this machine's Chromium 156 on
    /// SwiftShader (tests/data/caps/chromium-swiftshader.json): a tier from a real browser.
    pub const BUILT_IN: [&'static str; 4] = ["min", "desktop", "mobile", "chromium-swiftshader"];

    /// The spec's minimum features (ES 2.0 / WebGL 1.0), with a 4096 texture size:
    /// `tiers/min.toml`.
    pub fn min() -> Tier {
        Tier::built_in("min")
    }

    /// A typical desktop browser: `tiers/desktop.toml`.
    pub fn desktop() -> Tier {
        Tier::built_in("desktop")
    }

    /// A typical phone, mediump-only fragments, no float colour buffers, no draw buffers:
    /// `tiers/mobile.toml`.
    pub fn mobile() -> Tier {
        Tier::built_in("mobile")
    }

    /// A built-in tier by name. The embedded files are checked by the tests like any tier file,
    /// so one that does not read is a defect of the build, not of anyone's input.
    fn built_in(name: &str) -> Tier {
        Tier::resolve(name).unwrap_or_else(|e| panic!("built-in tier {name}: {e:#}"))
    }

    /// A built-in tier by name, or a TOML tier file (same fields as [`Tier`]); both are read and
    /// checked by [`Tier::parse`].
    pub fn resolve(name_or_file: &str) -> anyhow::Result<Tier> {
        let (text, origin) = tier_text(name_or_file, &BUILT_IN_FILES, "tiers", "tier")?;
        Tier::parse(&text, &origin)
    }

    /// Read and check the text of a tier file; `origin` (the file) starts every error. Unknown
    /// fields and extensions are refused by the parser, with their line; then [`Tier::check`].
    pub fn parse(text: &str, origin: &str) -> anyhow::Result<Tier> {
        let tier: Tier =
            toml::from_str(text).map_err(|e| anyhow::anyhow!("{origin}: bad tier file: {e}"))?;
        tier.check()
            .map_err(|e| anyhow::anyhow!("{origin}: bad tier file: {e}"))?;
        Ok(tier)
    }

    /// What a tier must satisfy to describe a WebGL 1 device: a name; each extension once and
    /// with the extensions it builds on; more than one draw buffer only with WEBGL_draw_buffers;
    /// no stage with more texture units than the combined total; precision formats that hold
    /// together and agree with `fragment_precision_high` ([`TierPrecision`]); and, unless
    /// `below_spec_minimums`, every limit and format at least the spec's minimum. The error names
    /// the field.
    pub fn check(&self) -> Result<(), String> {
        if self.name.trim().is_empty() {
            return Err("name is empty".into());
        }
        for (i, e) in self.extensions.iter().enumerate() {
            if self.extensions[..i].contains(e) {
                return Err(format!("extensions: {} is listed twice", e.name()));
            }
        }
        for (ext, needs) in EXTENSION_NEEDS {
            if self.has(ext) && !self.has(needs) {
                return Err(format!(
                    "extensions: {} is granted without {}, which it builds on",
                    ext.name(),
                    needs.name()
                ));
            }
        }
        let draw_buffers = self.has(Extension::WEBGL_draw_buffers);
        if self.max_draw_buffers > 1 && !draw_buffers {
            return Err(format!(
                "max_draw_buffers is {} but WEBGL_draw_buffers is not granted",
                self.max_draw_buffers
            ));
        }
        let combined = self.max_combined_texture_image_units;
        for (field, units) in [
            ("max_texture_image_units", self.max_texture_image_units),
            (
                "max_vertex_texture_image_units",
                self.max_vertex_texture_image_units,
            ),
        ] {
            if units > combined {
                return Err(format!(
                    "{field} is {units}, more than max_combined_texture_image_units {combined}"
                ));
            }
        }
        self.precision
            .check(self.fragment_precision_high, self.below_spec_minimums)?;
        if self.below_spec_minimums {
            return Ok(());
        }
        let below = |(field, gl, value): Limit, min: u32, source: &str| {
            format!(
                "{field} is {}, below the minimum {min} of {gl} ({source}): no WebGL 1 device \
                 reports less; set below_spec_minimums = true to model one anyway",
                value(self)
            )
        };
        for (limit, min) in SPEC_MINIMUMS {
            if (limit.2)(self) < min {
                return Err(below(limit, min, "OpenGL ES 2.0.25 Tables 6.18-6.20"));
            }
        }
        if draw_buffers && self.max_draw_buffers < DRAW_BUFFERS_MINIMUM {
            let limit: Limit = ("max_draw_buffers", "MAX_COLOR_ATTACHMENTS_WEBGL", |t| {
                t.max_draw_buffers
            });
            return Err(below(limit, DRAW_BUFFERS_MINIMUM, "WEBGL_draw_buffers"));
        }
        Ok(())
    }

    pub fn has(&self, ext: Extension) -> bool {
        self.extensions.contains(&ext)
    }

    /// This tier with extra extensions granted (`portloss check --ext NAME`).
    pub fn with_extensions(mut self, extra: &[Extension]) -> Tier {
        for e in extra {
            if !self.extensions.contains(e) {
                self.extensions.push(*e);
                if *e == Extension::WEBGL_draw_buffers
                    && self.max_draw_buffers < DRAW_BUFFERS_MINIMUM
                {
                    // 4 is all WEBGL_draw_buffers guarantees.
                    self.max_draw_buffers = DRAW_BUFFERS_MINIMUM;
                }
            }
        }
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    }

    #[test]
    fn built_in_tiers_resolve_and_unknown_names_explain_themselves() {
        for name in Tier::BUILT_IN {
            let tier = Tier::resolve(name).unwrap();
            assert_eq!(tier.name, name, "tiers/{name}.toml names itself");
            assert!(!tier.below_spec_minimums, "{name} is a WebGL 1 device");
        }
        assert_eq!(
            BUILT_IN_FILES.map(|(name, _)| name),
            Tier::BUILT_IN,
            "every built-in name has its file"
        );
        assert_eq!(Tier::min(), Tier::resolve("min").unwrap());
        let err = Tier::resolve("ultra").unwrap_err().to_string();
        assert!(err.contains("unknown tier 'ultra'"), "{err}");
    }

    #[test]
    fn tier_file_round_trips_and_is_checked() {
        let dir = tempfile::tempdir().unwrap();
        let mut tiny = Tier::min();
        tiny.name = "tiny".into();
        tiny.max_texture_size = 1024;
        let path = write(&dir, "tiny.toml", &toml::to_string(&tiny).unwrap());
        assert_eq!(Tier::resolve(&path).unwrap(), tiny);

        tiny.max_draw_buffers = 8;
        let path = write(&dir, "tiny.toml", &toml::to_string(&tiny).unwrap());
        let err = Tier::resolve(&path).unwrap_err().to_string();
        assert!(
            err.contains(&path) && err.contains("WEBGL_draw_buffers is not granted"),
            "{err}"
        );
    }

    #[test]
    fn unknown_fields_and_extensions_are_refused_with_file_and_name() {
        let dir = tempfile::tempdir().unwrap();
        let min = toml::to_string(&Tier::min()).unwrap();
        let path = write(&dir, "typo.toml", &format!("{min}max_texture_units = 8\n"));
        let err = Tier::resolve(&path).unwrap_err().to_string();
        assert!(
            err.contains(&path) && err.contains("unknown field `max_texture_units`"),
            "{err}"
        );
        let text = min.replace("extensions = []", "extensions = [\"OES_texture_floats\"]");
        let path = write(&dir, "ext.toml", &text);
        let err = Tier::resolve(&path).unwrap_err().to_string();
        assert!(
            err.contains(&path) && err.contains("OES_texture_floats"),
            "{err}"
        );
    }

    #[test]
    fn limits_below_the_spec_minimums_need_the_tier_to_say_so() {
        let dir = tempfile::tempdir().unwrap();
        let mut six = Tier::min();
        six.name = "six-attributes".into();
        six.max_vertex_attribs = 6;
        let path = write(&dir, "six.toml", &toml::to_string(&six).unwrap());
        let err = Tier::resolve(&path).unwrap_err().to_string();
        assert!(
            err.contains(&path)
                && err
                    .contains("max_vertex_attribs is 6, below the minimum 8 of MAX_VERTEX_ATTRIBS")
                && err.contains("below_spec_minimums"),
            "{err}"
        );
        six.below_spec_minimums = true;
        let path = write(&dir, "six.toml", &toml::to_string(&six).unwrap());
        assert_eq!(Tier::resolve(&path).unwrap(), six);

        // WEBGL_draw_buffers guarantees 4 colour attachments.
        let mut two = Tier::desktop();
        two.max_draw_buffers = 2;
        let err = two.check().unwrap_err();
        assert!(err.contains("MAX_COLOR_ATTACHMENTS_WEBGL"), "{err}");
    }

    #[test]
    fn extensions_come_with_what_they_build_on_and_units_fit_the_total() {
        let mut t = Tier::min();
        t.extensions = vec![Extension::OES_texture_float_linear];
        let err = t.check().unwrap_err();
        assert!(
            err.contains("OES_texture_float_linear is granted without OES_texture_float"),
            "{err}"
        );
        t.extensions = vec![Extension::OES_texture_float, Extension::OES_texture_float];
        assert!(t.check().unwrap_err().contains("listed twice"));
        let mut t = Tier::min();
        t.max_texture_image_units = 16;
        let err = t.check().unwrap_err();
        assert!(err.contains("max_texture_image_units is 16"), "{err}");
    }

    #[test]
    fn precision_formats_give_each_qualifier_its_model() {
        use FloatModel::{Fp16, Fp32};
        use Precision::{Highp, Lowp, Mediump};
        let d = Tier::desktop().precision;
        for stage in [d.vertex, d.fragment] {
            for p in Precision::ALL {
                assert_eq!(stage.float(p), PrecisionFormat::from([127, 127, 23]));
                assert_eq!(stage.int(p), PrecisionFormat::from([31, 30, 0]));
                assert_eq!(stage.float_model(p), Some(Fp32));
            }
        }
        let m = Tier::mobile().precision;
        assert_eq!(m.vertex.float_model(Highp), Some(Fp32));
        assert_eq!(m.vertex.float_model(Mediump), Some(Fp16));
        assert_eq!(m.fragment.float_model(Highp), None);
        assert_eq!(m.fragment.float(Highp), PrecisionFormat::UNSUPPORTED);
        assert_eq!(
            m.fragment.float(Mediump),
            PrecisionFormat::from([15, 15, 10])
        );
        assert_eq!(m.fragment.float_model(Lowp), Some(Fp16));
        // min: the GLSL ES 1.00 §4.5.2 minimums; its 16-bit highp runs at fp32.
        let n = Tier::min().precision;
        assert_eq!(n.vertex.float(Highp), PrecisionFormat::from([62, 62, 16]));
        assert_eq!(n.vertex.float_model(Highp), Some(Fp32));
        assert_eq!(
            n.fragment.float(Mediump),
            PrecisionFormat::from([14, 14, 10])
        );
        assert_eq!(n.fragment.float(Lowp), PrecisionFormat::from([1, 1, 8]));
        assert_eq!(n.fragment.float_model(Lowp), Some(Fp16));
        assert_eq!(
            [n.vertex.high_int, n.vertex.medium_int, n.vertex.low_int].map(<[u8; 3]>::from),
            [[16, 16, 0], [10, 10, 0], [8, 8, 0]]
        );
    }

    #[test]
    fn precision_tables_are_checked() {
        let check = |edit: &dyn Fn(&mut Tier)| {
            let mut t = Tier::min();
            edit(&mut t);
            t.check()
        };
        let err = check(&|t| t.fragment_precision_high = true).unwrap_err();
        assert!(err.contains("fragment_precision_high is true"), "{err}");
        let err = check(&|t| {
            t.precision.fragment.high_float = [62, 62, 16].into();
            t.precision.fragment.high_int = [16, 16, 0].into();
        })
        .unwrap_err();
        assert!(err.contains("fragment_precision_high is false"), "{err}");
        let err = check(&|t| t.precision.fragment.high_float = [62, 62, 16].into()).unwrap_err();
        assert!(err.contains("both supported or both"), "{err}");
        let err =
            check(&|t| t.precision.vertex.high_float = PrecisionFormat::UNSUPPORTED).unwrap_err();
        assert!(
            err.contains("precision.vertex.high_float is [0, 0, 0]"),
            "{err}"
        );
        let err = check(&|t| t.precision.fragment.medium_float = [14, 14, 12].into()).unwrap_err();
        assert!(
            err.contains("precision.fragment.medium_float is [14, 14, 12]") && err.contains("fp16"),
            "{err}"
        );
        let err = check(&|t| t.precision.vertex.low_float = [14, 14, 16].into()).unwrap_err();
        assert!(err.contains("low_float [14, 14, 16] exceeds"), "{err}");
        let err = check(&|t| t.precision.vertex.low_int = [8, 8, 1].into()).unwrap_err();
        assert!(err.contains("an integer format has precision 0"), "{err}");
        let err = check(&|t| t.precision.vertex.high_float = [128, 127, 23].into()).unwrap_err();
        assert!(err.contains("binary32"), "{err}");
        let err = check(&|t| t.precision.fragment.medium_float = [13, 13, 10].into()).unwrap_err();
        assert!(
            err.contains("below the minimum [14, 14, 10]") && err.contains("below_spec_minimums"),
            "{err}"
        );
        assert!(check(&|t| {
            t.precision.fragment.medium_float = [13, 13, 10].into();
            t.below_spec_minimums = true;
        })
        .is_ok());
        // A tier file without its precision tables is refused, naming them.
        let text = toml::to_string(&Tier::min()).unwrap();
        let cut = &text[..text.find("[precision").unwrap()];
        let err = Tier::parse(cut, "cut.toml").unwrap_err().to_string();
        assert!(
            err.contains("cut.toml") && err.contains("precision"),
            "{err}"
        );
    }

    /// The tier table of docs/profiles-and-tiers.md, rendered from the tiers: every field of every
    /// built-in tier.
    fn docs_table(tiers: &[Tier]) -> String {
        let row = |label: &str, cell: &dyn Fn(&Tier) -> String| {
            let cells: Vec<String> = tiers.iter().map(cell).collect();
            format!("| {label} | {} |\n", cells.join(" | "))
        };
        let names: Vec<String> = tiers.iter().map(|t| format!("`{}`", t.name)).collect();
        let mut table = format!(
            "| | {} |\n|---|{}\n",
            names.join(" | "),
            "---|".repeat(tiers.len())
        );
        table += &row("texture units (fragment / combined / vertex)", &|t| {
            format!(
                "{} / {} / {}",
                t.max_texture_image_units,
                t.max_combined_texture_image_units,
                t.max_vertex_texture_image_units
            )
        });
        table += &row("uniform vectors (fragment / vertex)", &|t| {
            format!(
                "{} / {}",
                t.max_fragment_uniform_vectors, t.max_vertex_uniform_vectors
            )
        });
        table += &row("varying vectors / vertex attributes", &|t| {
            format!("{} / {}", t.max_varying_vectors, t.max_vertex_attribs)
        });
        table += &row("texture / renderbuffer size", &|t| {
            format!("{} / {}", t.max_texture_size, t.max_renderbuffer_size)
        });
        table += &row("draw buffers", &|t| t.max_draw_buffers.to_string());
        table += &row("fragment highp", &|t| {
            if t.fragment_precision_high {
                "yes"
            } else {
                "no"
            }
            .to_string()
        });
        // Precision formats, highp / mediump / lowp; "none" for a format the stage lacks.
        let formats =
            |stage: &StagePrecision, get: fn(&StagePrecision, Precision) -> PrecisionFormat| {
                let cells: Vec<String> = [Precision::Highp, Precision::Mediump, Precision::Lowp]
                    .iter()
                    .map(|&p| {
                        let f = get(stage, p);
                        if f.is_supported() {
                            f.to_string()
                        } else {
                            "none".to_string()
                        }
                    })
                    .collect();
                cells.join(" / ")
            };
        let models = |precision: &TierPrecision, fragment: bool| {
            let cells: Vec<&str> = [Precision::Highp, Precision::Mediump, Precision::Lowp]
                .iter()
                .map(|&p| {
                    precision
                        .float_model(fragment, p)
                        .map_or("none", FloatModel::name)
                })
                .collect();
            cells.join(" / ")
        };
        table += &row("vertex float highp / mediump / lowp", &|t| {
            formats(&t.precision.vertex, StagePrecision::float)
        });
        table += &row("vertex int highp / mediump / lowp", &|t| {
            formats(&t.precision.vertex, StagePrecision::int)
        });
        table += &row("fragment float highp / mediump / lowp", &|t| {
            formats(&t.precision.fragment, StagePrecision::float)
        });
        table += &row("fragment int highp / mediump / lowp", &|t| {
            formats(&t.precision.fragment, StagePrecision::int)
        });
        table += &row("floats computed at, vertex", &|t| {
            models(&t.precision, false)
        });
        table += &row("floats computed at, fragment", &|t| {
            models(&t.precision, true)
        });
        table += &row("extensions", &|t| {
            if t.extensions.is_empty() {
                "none".to_string()
            } else {
                let names: Vec<String> = t
                    .extensions
                    .iter()
                    .map(|e| format!("`{}`", e.name()))
                    .collect();
                names.join(", ")
            }
        });
        table
    }

    #[test]
    fn docs_tier_table_is_the_tier_files() {
        let tiers: Vec<Tier> = Tier::BUILT_IN
            .iter()
            .map(|n| Tier::resolve(n).unwrap())
            .collect();
        let table = docs_table(&tiers);
        let docs = include_str!("../../docs/profiles-and-tiers.md");
        assert!(
            docs.contains(&table),
            "docs/profiles-and-tiers.md's WebGL 1 tiers section must hold the table rendered from \
             tiers/*.toml:\n{table}"
        );
    }
}
