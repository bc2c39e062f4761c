//! What the commands' arguments share: the flag groups several commands flatten (frames, the
//! ground truth), the value parsers of tiers, and the command-line names of library enums. The
//! library below takes plain option structs ([`crate::rig::frames::FrameOptions`], …); the
//! groups here parse into them, with the library's defaults, so the two cannot drift apart.

use crate::browser::chromium::Backend;
use crate::profile::{ProfileChoice, Tier};
use crate::rig::frames::FrameOptions;
use crate::rig::truth::TruthOptions;
use crate::scene::AoMethod;
use crate::webgl1::precision::PrecisionSwitch;
use crate::webgl2::tier::Webgl2Tier;
use crate::webgpu::tier::WebgpuTier;
use clap::builder::PossibleValue;
use std::path::PathBuf;

/// `--frames`, `--warmup`: shared by `run` and `sweep`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::Args)]
pub struct FrameArgs {
    /// Measured frames (the median is reported).
    #[arg(long, default_value_t = FrameOptions::default().frames)]
    pub frames: usize,
    /// Frames rendered before measuring.
    #[arg(long, default_value_t = FrameOptions::default().warmup)]
    pub warmup: usize,
}

impl FrameArgs {
    pub fn options(&self) -> FrameOptions {
        FrameOptions {
            frames: self.frames,
            warmup: self.warmup,
        }
    }
}

/// The AO ground truth's flags, shared by `run`, `sweep` and `thesis`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct TruthArgs {
    /// Most rays a pixel of the AO ground truth gets (the cap; pixels that reach it before
    /// --truth-error are counted and reported).
    #[arg(long = "truth-rays", default_value_t = TruthOptions::default().truth_rays)]
    pub truth_rays: u32,
    /// Target standard error of each pixel's shaded AO in the ground truth: rays are added
    /// until it is reached (at least 256 a pixel, at most --truth-rays). 0: --truth-rays rays
    /// at every pixel.
    #[arg(long = "truth-error", default_value_t = TruthOptions::default().truth_error)]
    pub truth_error: f32,
    /// Skip the AO ground truth (no metrics against it).
    #[arg(long = "no-truth")]
    pub no_truth: bool,
    /// Ground-truth cache folder. Default: $XDG_CACHE_HOME/portloss if set, else
    /// .portloss-cache beside the output folder.
    #[arg(long = "cache-dir")]
    pub cache_dir: Option<PathBuf>,
}

impl TruthArgs {
    pub fn options(&self) -> TruthOptions {
        TruthOptions {
            truth_rays: self.truth_rays,
            truth_error: self.truth_error,
            no_truth: self.no_truth,
            cache_dir: self.cache_dir.clone(),
        }
    }
}

/// A command's flags as clap parses `argv` (no command name): what the commands' `Default`s
/// use, so that a default built in code is the command line's.
pub fn args_from<A: clap::Args + clap::FromArgMatches>(argv: &[&str]) -> Result<A, clap::Error> {
    let command = A::augment_args(clap::Command::new("portloss"));
    let matches =
        command.try_get_matches_from(std::iter::once("portloss").chain(argv.iter().copied()))?;
    A::from_arg_matches(&matches)
}

/// `--tier`'s value parser: [`Tier::resolve`], its whole error chain in clap's message.
pub fn webgl1_tier(name_or_file: &str) -> Result<Tier, String> {
    Tier::resolve(name_or_file).map_err(|e| format!("{e:#}"))
}

/// `--webgl2-tier`'s value parser: [`Webgl2Tier::resolve`], its whole error chain.
pub fn webgl2_tier(name_or_file: &str) -> Result<Webgl2Tier, String> {
    Webgl2Tier::resolve(name_or_file).map_err(|e| format!("{e:#}"))
}

/// `--webgpu-tier`'s value parser: [`WebgpuTier::resolve`], its whole error chain.
pub fn webgpu_tier(name_or_file: &str) -> Result<WebgpuTier, String> {
    WebgpuTier::resolve(name_or_file).map_err(|e| format!("{e:#}"))
}

/// `--profile`.
impl clap::ValueEnum for ProfileChoice {
    fn value_variants<'a>() -> &'a [Self] {
        &ProfileChoice::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        let value = PossibleValue::new(self.name());
        Some(match self {
            ProfileChoice::Both => value.help("gl4 and webgl1: the thesis' pair"),
            ProfileChoice::All => value.help("every profile: gl4, webgl1, webgl2, webgpu"),
            _ => value,
        })
    }
}

/// `--ao`: the methods by their names in scene descriptions.
impl clap::ValueEnum for AoMethod {
    fn value_variants<'a>() -> &'a [Self] {
        &AoMethod::ALL
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        let value = PossibleValue::new(self.name());
        Some(match self {
            AoMethod::HbaoPlus => value.alias("hbao-plus").alias("hbao_plus"),
            AoMethod::Ssao | AoMethod::Hbao => value,
        })
    }
}

/// `--precision`.
impl clap::ValueEnum for PrecisionSwitch {
    fn value_variants<'a>() -> &'a [Self] {
        &[PrecisionSwitch::Tier, PrecisionSwitch::Fp32]
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(match self {
            PrecisionSwitch::Tier => PossibleValue::new("tier")
                .help("the tier's formats: fp16 where a qualifier's precision is 10 bits or fewer"),
            PrecisionSwitch::Fp32 => PossibleValue::new("fp32")
                .help("fp32 for every qualifier in both stages, whatever the tier says"),
        })
    }
}

/// `--backend` of `browser-check`.
impl clap::ValueEnum for Backend {
    fn value_variants<'a>() -> &'a [Self] {
        &[Backend::Swiftshader, Backend::GlesEgl]
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.name()).help(match self {
            Backend::Swiftshader => {
                "ANGLE on SwiftShader (Vulkan on the CPU): fp32 for every precision qualifier"
            }
            Backend::GlesEgl => "ANGLE on the system's EGL/GLES driver (Mesa llvmpipe here)",
        }))
    }
}
