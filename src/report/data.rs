//! The records the report reads: the parts of `run.json` ([`crate::rig::run_folder`]),
//! `sweep.json` (`portloss sweep`) and `stiff.json` (`portloss stiff --out`) that it shows, read back with serde. A run hands over the
//! text of its run.json, read the same way, so `portloss report DIR` and the
//! `report.html` a run writes are one code path. Figures are `Option<f64>`: a NaN is written to
//! JSON as null, and the report shows it as missing rather than refusing the file.

use crate::passes::port::Fallback;
use crate::profile::{ProfileKind, Tier};
use crate::scene::AoMethod;
use crate::scene::PassId;
use crate::webgl2::Webgl2Tier;
use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
pub struct RunData {
    pub portloss_version: String,
    pub scene: SceneData,
    pub timing: TimingData,
    pub pass_plan: PlanData,
    pub profiles: Vec<ProfileData>,
    /// webgl1 against gl4.
    pub difference: Option<DiffData>,
    /// Every other profile against gl4 (absent in runs before webgl2).
    #[serde(default)]
    pub differences: Vec<DiffData>,
    pub ao_truth: Option<TruthData>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct SceneData {
    pub name: String,
    /// What a built-in scene shows (absent in older runs and for files).
    #[serde(default)]
    pub about: Option<String>,
    pub description_file: Option<String>,
    pub mesh: String,
    pub triangles: usize,
    pub vertices: usize,
    pub normals: String,
    pub warnings: Vec<String>,
    pub size: [u32; 2],
}

#[derive(Debug, Clone, Deserialize)]
pub struct TimingData {
    pub clock: String,
    pub warmup_frames: u32,
    pub measured_frames: u32,
    pub statistic: String,
}

#[derive(Debug, Clone, Deserialize)]
pub struct PlanData {
    pub run: Vec<PassId>,
    pub left_out: Vec<LeftOutData>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct LeftOutData {
    pub pass: PassId,
    pub reason: String,
}

#[derive(Debug, Clone, Deserialize)]
pub struct ProfileData {
    pub profile: ProfileKind,
    pub context: String,
    pub tier: Option<Tier>,
    /// webgl2's tier.
    #[serde(default)]
    pub webgl2_tier: Option<Webgl2Tier>,
    /// webgpu's tier.
    #[serde(default)]
    pub webgpu_tier: Option<crate::webgpu::tier::WebgpuTier>,
    pub extensions_enabled: Vec<String>,
    pub passes_run: Vec<PassRecordData>,
    pub times: Vec<TimeData>,
    pub frame_median_ms: Option<f64>,
    pub outside_frame: Vec<OutsideFrameData>,
    pub images: Vec<String>,
    pub final_from: String,
    pub ao: Vec<AoData>,
}

impl ProfileData {
    /// "gl4" or "webgl1 (desktop)".
    pub fn label(&self) -> String {
        match self.tier_name() {
            Some(t) => format!("{} ({t})", self.profile),
            None => self.profile.to_string(),
        }
    }

    /// The name of the profile's tier (webgl1's, webgl2's or webgpu's; None for gl4).
    pub fn tier_name(&self) -> Option<&str> {
        let webgl2 = self.webgl2_tier.as_ref().map(|t| t.name.as_str());
        let webgpu = self.webgpu_tier.as_ref().map(|t| t.name.as_str());
        self.tier
            .as_ref()
            .map(|t| t.name.as_str())
            .or(webgl2)
            .or(webgpu)
    }

    /// The image of the profile named `name` ("final.png", "normals.png", "depth.png").
    pub fn image(&self, name: &str) -> Option<&str> {
        self.images
            .iter()
            .map(String::as_str)
            .find(|p| p.rsplit('/').next() == Some(name))
    }

    pub fn ao_of(&self, method: AoMethod) -> Option<&AoData> {
        self.ao.iter().find(|a| a.method == method)
    }
}

#[derive(Debug, Clone, Deserialize)]
pub struct PassRecordData {
    pub pass: PassId,
    /// What the port changed, as [`crate::passes::PassRecord`] writes it (absent in runs
    /// before the changes were typed: those show none).
    #[serde(default)]
    pub fallbacks: Vec<Fallback>,
    pub params: serde_json::Value,
}

#[derive(Debug, Clone, Deserialize)]
pub struct TimeData {
    pub pass: PassId,
    pub median_ms: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct OutsideFrameData {
    pub pass: String,
    pub median_ms: Option<f64>,
}

impl AoData {
    /// The method's final image (the composite with its AO): the last of `images`.
    pub fn composite(&self) -> Option<&str> {
        self.images
            .last()
            .filter(|_| self.images.len() > 1)
            .map(String::as_str)
    }
}

#[derive(Debug, Clone, Deserialize)]
pub struct AoData {
    pub method: AoMethod,
    pub passes_run: Vec<PassRecordData>,
    pub times: Vec<TimeData>,
    pub ao_median_ms: Option<f64>,
    pub frame_median_ms: Option<f64>,
    /// The AO image, then (in records since the unblurred AO is written) the AO before the
    /// blur, then the method's final image.
    pub images: Vec<String>,
    pub vs_gl4: Option<MetricData>,
    pub vs_truth: Option<MetricData>,
    pub vs_truth_onscreen: Option<MetricData>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct MetricData {
    pub reference: String,
    pub metrics: Metrics,
    pub heat_map: String,
}

#[derive(Debug, Clone, Deserialize)]
pub struct Metrics {
    pub flip_mean: Option<f64>,
    pub flip_p99: Option<f64>,
    pub ssim: Option<f64>,
    pub psnr_db: Option<f64>,
    pub max_abs: Option<f64>,
    pub nonfinite_ref: usize,
    pub nonfinite_test: usize,
}

#[derive(Debug, Clone, Deserialize)]
pub struct DiffData {
    pub compared: ProfileKind,
    #[serde(rename = "final")]
    pub final_image: ImageDiffData,
    pub geometry: GBufferDiffData,
    pub heat_map: String,
    pub heat_map_full_scale: f32,
    /// The G-buffer's heat maps (normals, depth), on the same scale as `heat_map`.
    pub normals_heat_map: String,
    pub depth_heat_map: String,
}

#[derive(Debug, Clone, Deserialize)]
pub struct ImageDiffData {
    pub rmse: Option<f64>,
    pub psnr_db: Option<f64>,
    pub max_abs: Option<f64>,
    pub pixels_differing: usize,
    pub pixels: usize,
    pub nonfinite_a: usize,
    pub nonfinite_b: usize,
}

#[derive(Debug, Clone, Deserialize)]
pub struct GBufferDiffData {
    pub coverage_mismatch: usize,
    pub normal_max_deg: Option<f64>,
    pub normal_mean_deg: Option<f64>,
    pub depth_max_rel: Option<f64>,
    pub nonfinite_a: usize,
    pub nonfinite_b: usize,
}

#[derive(Debug, Clone, Deserialize)]
pub struct TruthData {
    /// The truth's summary (`crate::truth::TruthSummary`), shown field by field.
    pub summary: serde_json::Map<String, serde_json::Value>,
    pub image: String,
    pub onscreen_image: String,
    pub gbuffer: String,
    pub cache_warning: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct SweepData {
    pub portloss_version: String,
    pub scene: String,
    pub size: [u32; 2],
    pub method: AoMethod,
    pub timing: TimingData,
    pub truth: Option<serde_json::Map<String, serde_json::Value>>,
    pub rows: Vec<SweepRowData>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct SweepRowData {
    pub profile: ProfileKind,
    pub tier: Option<String>,
    pub params: String,
    pub ao_time_ms: Option<f64>,
    pub flip_vs_gl4: Option<f64>,
    pub flip_vs_truth: Option<f64>,
    /// The sweep's error measure (its Pareto front's): MAE of occlusion against the on-screen
    /// truth.
    pub mae_vs_truth_onscreen: Option<f64>,
    pub pareto: bool,
}

impl SweepRowData {
    pub fn label(&self) -> String {
        match &self.tier {
            Some(t) => format!("{} ({t})", self.profile),
            None => self.profile.to_string(),
        }
    }
}

/// `stiff.json` (`portloss stiff --out DIR`): the stiff cases as judged.
#[derive(Debug, Clone, Deserialize)]
pub struct StiffData {
    pub format: String,
    pub portloss_version: String,
    pub catalogue: String,
    pub rows: Vec<StiffRowData>,
}

#[derive(Debug, Clone, Deserialize)]
pub struct StiffRowData {
    pub case: String,
    /// The built-in scene or stiff mesh the case draws.
    pub scene: String,
    pub profile: ProfileKind,
    pub tier: Option<String>,
    pub expected: String,
    pub observed: String,
    pub pass: bool,
    pub why: String,
}
