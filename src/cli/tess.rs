//! `portloss tess`: accuracy against cost of PN tessellation, one row per profile, mode and
//! level; the table is measured by [`crate::rig::tess_table`], printed here.

use super::args;
use crate::passes::FrameParams;
use crate::profile::{ProfileChoice, Tier};
use crate::render::Spacing;
pub use crate::rig::tess_table::{tess_table, TessPath, TessPlan, TessRow};
use crate::rig::Under;
use crate::scene::{Scene, Size, TessNeeds};
use anyhow::Result;
use clap::builder::PossibleValue;
use std::process::ExitCode;

#[derive(Debug, Clone, clap::Args)]
pub struct TessArgs {
    /// A built-in scene, a scene TOML file or an OBJ mesh: its mesh (welded, with area-weighted
    /// normals, as PN needs) and its camera.
    #[arg(long, default_value = "blob", value_parser = Scene::resolve)]
    pub scene: Scene,
    /// Levels (repeatable). Default: webgl1 0-3, gl4 1,2,3,4,6,8,16.
    #[arg(long = "level")]
    pub level: Vec<f32>,
    /// The profiles to render under.
    #[arg(long, value_enum, default_value_t = ProfileChoice::Both)]
    pub profile: ProfileChoice,
    /// The webgl1 path (gl4 rows are always the hardware path).
    #[arg(long = "tess-mode", value_enum, default_value_t = TessPath::Oneshot)]
    pub tess_mode: TessPath,
    /// gl4 spacing.
    #[arg(long, value_enum, default_value_t = Spacing::EqualSpacing)]
    pub spacing: Spacing,
    /// WebGL 1 tier: min, desktop, mobile, or a tier TOML file.
    #[arg(long, default_value = "desktop", value_parser = args::webgl1_tier)]
    pub tier: Tier,
    /// WebGL 2 tier (with --profile webgl2 or all): desktop, min, or a tier TOML file.
    #[arg(long, default_value = "desktop", value_parser = args::webgl2_tier)]
    pub webgl2_tier: crate::webgl2::Webgl2Tier,
    /// WebGPU tier (with --profile webgpu or all): default, or a tier TOML file.
    #[arg(long, default_value = "default", value_parser = args::webgpu_tier)]
    pub webgpu_tier: crate::webgpu::tier::WebgpuTier,
    /// Render size WxH.
    #[arg(long, default_value = "1280x720", value_name = "WxH")]
    pub size: Size,
    /// Measured frames per row (the median is reported; one warm-up frame before).
    #[arg(long, default_value_t = 5)]
    pub frames: usize,
    /// Print the rows as a JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
}

impl TessArgs {
    /// The table these flags ask for.
    pub fn plan(&self) -> TessPlan {
        TessPlan {
            levels: self.level.clone(),
            unders: Under::each(
                &self.profile.profiles(),
                std::slice::from_ref(&self.tier),
                std::slice::from_ref(&self.webgl2_tier),
                std::slice::from_ref(&self.webgpu_tier),
            ),
            tess_mode: self.tess_mode,
            spacing: self.spacing,
            frames: self.frames,
        }
    }
}

/// `--tess-mode`.
impl clap::ValueEnum for TessPath {
    fn value_variants<'a>() -> &'a [Self] {
        &[
            TessPath::Oneshot,
            TessPath::Recursive,
            TessPath::VertexShader,
        ]
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(match self {
            TessPath::Oneshot => PossibleValue::new("oneshot")
                .help("the CPU lattice of the original patch (what the GPU renders)"),
            TessPath::Recursive => PossibleValue::new("recursive").help(
                "the thesis' re-fit of a new patch to every sub-triangle (a different surface)",
            ),
            TessPath::VertexShader => PossibleValue::new("vertex-shader").help(
                "the original patch evaluated in the WebGL 1 vertex shader over the same lattice",
            ),
        })
    }
}

/// `--spacing`: the gl4 TES spacing, by its short name.
impl clap::ValueEnum for Spacing {
    fn value_variants<'a>() -> &'a [Self] {
        &[
            Spacing::EqualSpacing,
            Spacing::FractionalOdd,
            Spacing::FractionalEven,
        ]
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(match self {
            Spacing::EqualSpacing => "equal",
            Spacing::FractionalOdd => "fractional-odd",
            Spacing::FractionalEven => "fractional-even",
        }))
    }
}

pub fn execute(args: &TessArgs) -> Result<ExitCode> {
    let mut scene = args.scene.clone();
    // Every scene is tessellated here, so its mesh is prepared as a tessellating scene's
    // (welded, one normal per position); the levels measured are the command's.
    scene.needs.tessellation.get_or_insert(TessNeeds {
        levels: vec![1, 2, 3],
    });
    let prepared = scene.load_mesh()?;
    let frame = FrameParams::from_camera(&prepared.camera, args.size.width, args.size.height);
    let rows = tess_table(&prepared.mesh, &frame, &args.plan())?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        eprintln!(
            "portloss: {} ({} triangles); errors relative to the bounding-box diagonal; times are medians of {} frames at {}",
            prepared.source,
            prepared.mesh.triangle_count(),
            args.frames,
            args.size
        );
        print!("{}", format_table(&rows));
    }
    Ok(ExitCode::SUCCESS)
}

pub fn format_table(rows: &[TessRow]) -> String {
    let opt = |v: Option<f64>, prec: usize| {
        v.map(|x| format!("{x:.prec$e}"))
            .unwrap_or_else(|| "-".into())
    };
    let mut s = format!(
        "{:<7} {:<26} {:>5} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>10} {:>10} {:>10} {:>10} {:>8}\n",
        "profile", "mode", "level", "triangles", "vertices", "time_ms", "cpu_ms", "upload", "draw_ms",
        "err_max", "err_rms", "agree_max", "agree_rms", "agree_deg"
    );
    for r in rows {
        let mode: String = r.mode.chars().take(26).collect();
        s.push_str(&format!(
            "{:<7} {:<26} {:>5} {:>9} {:>9} {:>9.3} {:>8} {:>8} {:>8.3} {:>10.3e} {:>10.3e} {:>10} {:>10} {:>8}\n",
            r.profile,
            mode,
            r.level,
            r.triangles,
            r.vertices,
            r.time_ms,
            r.cpu_ms.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into()),
            r.upload_ms.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into()),
            r.draw_ms,
            r.err_max_rel,
            r.err_rms_rel,
            opt(r.agree_pos_max_rel, 2),
            opt(r.agree_pos_rms_rel, 2),
            r.agree_normal_max_deg.map(|v| format!("{v:.4}")).unwrap_or_else(|| "-".into()),
        ));
        if let Some(note) = &r.note {
            s.push_str(&format!("        note: {note}\n"));
        }
    }
    s
}
