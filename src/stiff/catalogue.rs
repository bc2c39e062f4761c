//! The stiff-case catalogue as data: `assets/stiff.toml` (built into the binary) or a file given
//! with `portloss stiff --catalogue FILE`. Reading checks every case and names the file, the case
//! and the field of whatever is wrong.

use super::meshes::StiffMesh;
use crate::profile::{ProfileKind, Tier};
use crate::scene::{AoMethod, Scene};
use crate::webgl2::Webgl2Tier;
use crate::webgpu::tier::WebgpuTier;
use anyhow::{anyhow, bail, Context, Result};
use serde::Deserialize;
use std::path::Path;

/// The catalogue shipped with portloss.
pub const BUILT_IN: &str = include_str!("../../assets/stiff.toml");
/// How the built-in catalogue is named in messages.
pub const BUILT_IN_LABEL: &str = "assets/stiff.toml (built in)";

/// Every case of one catalogue file.
#[derive(Debug, Clone)]
pub struct Catalogue {
    /// The file, as messages name it.
    pub label: String,
    pub cases: Vec<Case>,
}

/// One stiff case: what it renders, what it varies, under which profiles and tiers, and what it
/// must give.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub source: CaseSource,
    pub test: CaseTest,
    /// Added to every position after `scale`.
    pub offset: [f32; 3],
    /// Multiplies every position.
    pub scale: f32,
    pub camera: CameraChanges,
    pub size: CaseSize,
    /// `render`: the webgl1 lattice level of the scene (gl4 pairs it by triangle count);
    /// `tess`: the level of the `tess` table (gl4 hardware level, webgl1 lattice level).
    pub level: Option<f32>,
    /// AO methods to run after the geometry pass (None: the scene's own).
    pub ao: Option<Vec<AoMethod>>,
    /// AO radius R in world units (None: the default).
    pub ao_radius: Option<f32>,
    pub profiles: Vec<ProfileKind>,
    /// webgl1's tiers.
    pub tiers: Vec<Tier>,
    pub webgl2_tiers: Vec<Webgl2Tier>,
    pub webgpu_tiers: Vec<WebgpuTier>,
    pub expect: Expect,
    /// Why this is the expected behaviour (shown with `--json`).
    pub why: String,
}

/// What a case draws.
#[derive(Debug, Clone)]
pub enum CaseSource {
    /// A built-in scene by name (`blob`, `blob-ao`, `hall`), with its needs.
    Scene(String),
    /// One of the catalogue's own small meshes ([`StiffMesh`]).
    Mesh(StiffMesh),
}

impl CaseSource {
    /// The scene or mesh name (what `--scene` selects).
    pub fn name(&self) -> &str {
        match self {
            CaseSource::Scene(s) => s,
            CaseSource::Mesh(m) => m.name(),
        }
    }
}

/// Which pipeline a case goes through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CaseTest {
    /// `portloss run`'s frame: geometry, then shade or the AO methods.
    Render,
    /// `portloss tess`'s row at one level: the tessellated mesh against the exact PN surface.
    Tess,
}

/// Changes to the camera; a case with any of them (or a moved, scaled or own mesh) is framed
/// anew around its mesh.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraChanges {
    pub fov_y_deg: Option<f32>,
    pub near: Option<f32>,
    pub far: Option<f32>,
}

impl CameraChanges {
    pub fn any(&self) -> bool {
        *self != CameraChanges::default()
    }
}

/// The image size of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CaseSize {
    Fixed(u32, u32),
    /// One pixel wider than the largest 2D texture (the tier's; gl4's context's), one high.
    OverMaxTextureSize,
}

/// What a case must give.
#[derive(Debug, Clone, PartialEq)]
pub enum Expect {
    /// No error, and no NaN or infinite value in any output.
    Finite,
    /// An error whose message contains this text.
    Error(String),
    /// Finite, and the metric within the bound.
    Bounded { metric: Metric, bound: Bound },
}

/// A bound on a metric.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// At most this: the error the case allows.
    AtMost(f64),
    /// At least this: a loss the port is known to have (the row fails once it is gone, so the
    /// catalogue is corrected with it).
    AtLeast(f64),
}

impl Bound {
    pub fn holds(self, value: f64) -> bool {
        match self {
            Bound::AtMost(max) => value <= max,
            Bound::AtLeast(min) => value >= min,
        }
    }
}

impl std::fmt::Display for Expect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Expect::Finite => write!(f, "finite"),
            Expect::Error(text) => write!(f, "error \"{text}\""),
            Expect::Bounded {
                metric,
                bound: Bound::AtMost(max),
            } => write!(f, "finite, {} <= {max:e}", metric.name()),
            Expect::Bounded {
                metric,
                bound: Bound::AtLeast(min),
            } => write!(f, "finite, {} >= {min:e} (known loss)", metric.name()),
        }
    }
}

/// A measured error a case can bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// `tess`: the largest distance of the tessellated triangles from the exact (f64) PN
    /// surface, relative to the bounding-box diagonal.
    PnErrMaxRel,
    /// `render`, webgl1: the mean relative difference of webgl1's linear view depth from
    /// gl4's, over the pixels both cover.
    DepthRelVsGl4,
}

impl Metric {
    const ALL: [Metric; 2] = [Metric::PnErrMaxRel, Metric::DepthRelVsGl4];

    pub fn name(self) -> &'static str {
        match self {
            Metric::PnErrMaxRel => "pn_err_max_rel",
            Metric::DepthRelVsGl4 => "depth_rel_vs_gl4",
        }
    }

    /// The test the metric is measured by.
    fn test(self) -> CaseTest {
        match self {
            Metric::PnErrMaxRel => CaseTest::Tess,
            Metric::DepthRelVsGl4 => CaseTest::Render,
        }
    }
}

// The file format.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DefaultsToml {
    size: [u32; 2],
    profiles: Vec<ProfileKind>,
    tiers: Vec<String>,
    #[serde(default = "default_webgl2_tiers")]
    webgl2_tiers: Vec<String>,
    #[serde(default = "default_webgpu_tiers")]
    webgpu_tiers: Vec<String>,
}

fn default_webgl2_tiers() -> Vec<String> {
    vec!["desktop".into()]
}

fn default_webgpu_tiers() -> Vec<String> {
    vec!["default".into()]
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseToml {
    name: String,
    scene: Option<String>,
    mesh: Option<StiffMesh>,
    test: Option<CaseTest>,
    offset: Option<[f32; 3]>,
    scale: Option<f32>,
    camera: Option<CameraChanges>,
    size: Option<[u32; 2]>,
    size_over_max_texture: Option<bool>,
    level: Option<f32>,
    ao: Option<Vec<AoMethod>>,
    ao_radius: Option<f32>,
    profiles: Option<Vec<ProfileKind>>,
    tiers: Option<Vec<String>>,
    webgl2_tiers: Option<Vec<String>>,
    webgpu_tiers: Option<Vec<String>>,
    expect: toml::Value,
    why: String,
}

impl Catalogue {
    /// The built-in catalogue.
    pub fn built_in() -> Result<Catalogue> {
        Catalogue::parse(BUILT_IN, BUILT_IN_LABEL)
    }

    /// A catalogue file.
    pub fn from_file(path: &Path) -> Result<Catalogue> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("stiff catalogue {}: cannot read it", path.display()))?;
        Catalogue::parse(&text, &path.display().to_string())
    }

    /// Reads a catalogue's text; `label` names it in every message.
    pub fn parse(text: &str, label: &str) -> Result<Catalogue> {
        let at = |what: String| anyhow!("stiff catalogue {label}: {what}");
        let mut table: toml::Table =
            toml::from_str(text).map_err(|e| at(format!("not TOML: {}", e.to_string().trim())))?;
        let defaults: DefaultsToml = table
            .remove("defaults")
            .ok_or_else(|| at("no [defaults] table (size, profiles, tiers)".into()))?
            .try_into()
            .map_err(|e: toml::de::Error| at(format!("[defaults]: {}", e.message())))?;
        let cases = match table.remove("case") {
            Some(toml::Value::Array(cases)) => cases,
            Some(_) => return Err(at("`case` must be an array of tables ([[case]])".into())),
            None => return Err(at("no [[case]] entries".into())),
        };
        if let Some(key) = table.keys().next() {
            return Err(at(format!(
                "unknown top-level key `{key}` (expected `defaults` and `case`)"
            )));
        }
        let mut out: Vec<Case> = Vec::new();
        for (index, value) in cases.into_iter().enumerate() {
            let named = value
                .get("name")
                .and_then(|n| n.as_str())
                .map_or(format!("case {}", index + 1), |n| format!("case `{n}`"));
            let raw: CaseToml = value
                .try_into()
                .map_err(|e: toml::de::Error| at(format!("{named}: {}", e.message())))?;
            let case = raw
                .into_case(&defaults)
                .map_err(|e| at(format!("{named}: {e:#}")))?;
            if out.iter().any(|c| c.name == case.name) {
                return Err(at(format!("{named}: the name is used twice")));
            }
            out.push(case);
        }
        Ok(Catalogue {
            label: label.to_owned(),
            cases: out,
        })
    }
}

impl CaseToml {
    fn into_case(self, defaults: &DefaultsToml) -> Result<Case> {
        if self.name.trim().is_empty() {
            bail!("name is empty");
        }
        let source = match (self.scene, self.mesh) {
            (Some(s), None) => {
                if Scene::builtin(&s).is_none() {
                    bail!(
                        "scene = \"{s}\" is not a built-in scene (known: {})",
                        Scene::builtin_names().join(", ")
                    );
                }
                CaseSource::Scene(s)
            }
            (None, Some(m)) => CaseSource::Mesh(m),
            _ => bail!("needs exactly one of `scene` (a built-in scene) or `mesh` (a stiff mesh)"),
        };
        let test = self.test.unwrap_or(CaseTest::Render);
        let size = match (self.size, self.size_over_max_texture) {
            (Some(_), Some(true)) => bail!("`size` and `size_over_max_texture` exclude each other"),
            (_, Some(true)) => CaseSize::OverMaxTextureSize,
            (Some([w, h]), _) => CaseSize::Fixed(w, h),
            (None, _) => CaseSize::Fixed(defaults.size[0], defaults.size[1]),
        };
        let scale = self.scale.unwrap_or(1.0);
        if !(scale.is_finite() && scale > 0.0) {
            bail!("scale = {scale}: must be finite and positive");
        }
        let offset = self.offset.unwrap_or([0.0; 3]);
        if offset.iter().any(|v| !v.is_finite()) {
            bail!("offset = {offset:?}: must be finite");
        }
        if test == CaseTest::Tess && (self.ao.is_some() || self.ao_radius.is_some()) {
            bail!("`ao` and `ao_radius` belong to test = \"render\"; a tess case draws no AO");
        }
        if test == CaseTest::Tess && self.level.is_none() {
            bail!("test = \"tess\" needs a `level`");
        }
        let profiles = self.profiles.unwrap_or_else(|| defaults.profiles.clone());
        if profiles.is_empty() {
            bail!("profiles is empty");
        }
        // One profile's tiers: the case's names, else the defaults', each resolved, and at
        // least one when the case runs under that profile.
        fn tiers_of<T>(
            names: Option<Vec<String>>,
            default: &[String],
            (field, profile): (&str, ProfileKind),
            profiles: &[ProfileKind],
            resolve: fn(&str) -> Result<T>,
        ) -> Result<Vec<T>> {
            let tiers = names
                .unwrap_or_else(|| default.to_vec())
                .iter()
                .map(|t| resolve(t).with_context(|| format!("{field}: `{t}`")))
                .collect::<Result<Vec<_>>>()?;
            if profiles.contains(&profile) && tiers.is_empty() {
                bail!(
                    "{field} is empty but the case runs under {}",
                    profile.name()
                );
            }
            Ok(tiers)
        }
        let tiers = tiers_of(
            self.tiers,
            &defaults.tiers,
            ("tiers", ProfileKind::Webgl1),
            &profiles,
            Tier::resolve,
        )?;
        let webgl2_tiers = tiers_of(
            self.webgl2_tiers,
            &defaults.webgl2_tiers,
            ("webgl2_tiers", ProfileKind::Webgl2),
            &profiles,
            Webgl2Tier::resolve,
        )?;
        let webgpu_tiers = tiers_of(
            self.webgpu_tiers,
            &defaults.webgpu_tiers,
            ("webgpu_tiers", ProfileKind::Webgpu),
            &profiles,
            WebgpuTier::resolve,
        )?;
        let expect = parse_expect(&self.expect)?;
        if let Expect::Bounded { metric, .. } = expect {
            if metric == Metric::DepthRelVsGl4 && profiles != [ProfileKind::Webgl1] {
                bail!("expect: metric `depth_rel_vs_gl4` compares webgl1 with gl4: it needs profiles = [\"webgl1\"]");
            }
            if metric.test() != test {
                bail!(
                    "expect: metric `{}` is measured by test = \"{}\"",
                    metric.name(),
                    match metric.test() {
                        CaseTest::Render => "render",
                        CaseTest::Tess => "tess",
                    }
                );
            }
        }
        if self.why.trim().is_empty() {
            bail!("why is empty: say why this is the expected behaviour");
        }
        Ok(Case {
            name: self.name,
            source,
            test,
            offset,
            scale,
            camera: self.camera.unwrap_or_default(),
            size,
            level: self.level,
            ao: self.ao,
            ao_radius: self.ao_radius,
            profiles,
            tiers,
            webgl2_tiers,
            webgpu_tiers,
            expect,
            why: self.why,
        })
    }
}

/// `expect = "finite"`, `expect = { error = "text" }`,
/// `expect = { metric = "pn_err_max_rel", max = 1e-3 }` or (a known loss)
/// `expect = { metric = "depth_rel_vs_gl4", min = 0.1 }`.
fn parse_expect(value: &toml::Value) -> Result<Expect> {
    const FORMS: &str = "expect must be \"finite\", { error = \"text the message contains\" } \
                         or { metric = \"NAME\", max = BOUND } (or min = BOUND, a known loss)";
    match value {
        toml::Value::String(s) if s == "finite" => Ok(Expect::Finite),
        toml::Value::Table(t) => {
            let keys: Vec<&str> = t.keys().map(String::as_str).collect();
            match keys.as_slice() {
                ["error"] => match &t["error"] {
                    toml::Value::String(s) if !s.is_empty() => Ok(Expect::Error(s.clone())),
                    _ => bail!("expect: error must be a non-empty string"),
                },
                [a, b] if [*a, *b].contains(&"metric") => {
                    let name = t["metric"]
                        .as_str()
                        .ok_or_else(|| anyhow!("expect: metric must be a string"))?;
                    let metric = Metric::ALL
                        .into_iter()
                        .find(|m| m.name() == name)
                        .ok_or_else(|| {
                            anyhow!(
                                "expect: metric `{name}` is not one of {}",
                                Metric::ALL.map(Metric::name).join(", ")
                            )
                        })?;
                    let key = if *a == "metric" { *b } else { *a };
                    let value = t[key]
                        .as_float()
                        .or_else(|| t[key].as_integer().map(|i| i as f64))
                        .filter(|m| m.is_finite() && *m >= 0.0)
                        .ok_or_else(|| anyhow!("expect: {key} must be a finite number >= 0"))?;
                    let bound = match key {
                        "max" => Bound::AtMost(value),
                        "min" => Bound::AtLeast(value),
                        _ => bail!("expect: `{key}` beside metric; the bound is max or min"),
                    };
                    Ok(Expect::Bounded { metric, bound })
                }
                _ => bail!("{FORMS}"),
            }
        }
        _ => bail!("{FORMS}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_built_in_catalogue_reads_and_covers_the_design_list() {
        let c = Catalogue::built_in().unwrap();
        let has = |name: &str| c.cases.iter().any(|k| k.name == name);
        for name in [
            "sliver-triangles",
            "degenerate-triangles",
            "coincident-vertices",
            "normals-opposite",
            "normals-zero",
            "normals-unnormalized",
            "offset-1e6",
            "scale-1e-6",
            "near-1e-3-far-1e6",
            "fov-1",
            "fov-170",
            "ao-radius-0",
            "ao-radius-tiny",
            "ao-radius-enormous",
            "tess-level-0-gl4",
            "tess-level-64-gl4",
            "tess-level-65-gl4",
            "tess-level-negative",
            "tess-level-nan",
            "size-1x1",
            "size-over-max-texture",
            "mediump-packed-depth-far-1e6",
            "two-million-triangles-min",
        ] {
            assert!(has(name), "{name} missing from {BUILT_IN_LABEL}");
        }
    }

    #[test]
    fn a_nan_metric_meets_no_bound() {
        assert!(Bound::AtMost(1.0).holds(1.0) && !Bound::AtMost(1.0).holds(1.5));
        assert!(Bound::AtLeast(1.0).holds(14.0) && !Bound::AtLeast(1.0).holds(0.5));
        assert!(!Bound::AtMost(1.0).holds(f64::NAN) && !Bound::AtLeast(0.0).holds(f64::NAN));
    }

    #[test]
    fn expectations_read_in_each_form() {
        let read = |s: &str| parse_expect(&toml::from_str::<toml::Table>(s).unwrap()["expect"]);
        assert_eq!(read("expect = \"finite\"").unwrap(), Expect::Finite);
        assert_eq!(
            read("expect = { error = \"MAX\" }").unwrap(),
            Expect::Error("MAX".into())
        );
        assert_eq!(
            read("expect = { metric = \"pn_err_max_rel\", max = 1e-3 }").unwrap(),
            Expect::Bounded {
                metric: Metric::PnErrMaxRel,
                bound: Bound::AtMost(1e-3)
            }
        );
        assert_eq!(
            read("expect = { min = 2, metric = \"depth_rel_vs_gl4\" }").unwrap(),
            Expect::Bounded {
                metric: Metric::DepthRelVsGl4,
                bound: Bound::AtLeast(2.0)
            }
        );
        for bad in [
            "expect = \"fine\"",
            "expect = { error = \"\" }",
            "expect = { metric = \"pn_err_max_rel\", max = -1 }",
            "expect = { metric = \"pn_err_max_rel\", max = nan }",
            "expect = { metric = \"pn_err_max_rel\", below = 1 }",
            "expect = { metric = \"pn_err_max_rel\" }",
        ] {
            assert!(read(bad).is_err(), "{bad} read");
        }
    }
}
