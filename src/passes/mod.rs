//! The pass list, built from what a scene needs and nothing more (DESIGN.md §2), and the passes.
//!
//! Each pass is written once against [`crate::render::Gpu`]; where a profile lacks a feature the
//! pass picks its documented fallback and says so in [`PassRecord::fallback`].

pub mod ao;
pub mod geometry;
pub mod shade;
pub mod tess_vs;
pub mod tessellate;

use glam::{Mat3, Mat4};
use serde::Serialize;

/// Every pass portloss knows, in pipeline order.
pub const ALL_PASSES: [&str; 9] = [
    "tessellate",
    "geometry",
    "linearize-depth",
    "ssao",
    "hbao",
    "hbao+",
    "blur",
    "composite",
    "shade",
];

/// What the scene asks for, as far as the pass list is concerned.
#[derive(Debug, Clone, Default)]
pub struct PassNeeds {
    /// Tessellation levels the scene asks for (empty: none).
    pub tessellation_levels: Vec<i32>,
    /// AO methods by name ("ssao", "hbao", "hbao+").
    pub ao: Vec<String>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LeftOut {
    pub pass: &'static str,
    pub reason: String,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PassPlan {
    pub run: Vec<&'static str>,
    pub left_out: Vec<LeftOut>,
}

/// Passes this build can run; a pass a scene asks for that is not here would be listed as left
/// out with that reason, never faked.
fn implemented(pass: &str) -> bool {
    matches!(
        pass,
        "tessellate"
            | "geometry"
            | "linearize-depth"
            | "ssao"
            | "hbao"
            | "hbao+"
            | "blur"
            | "composite"
            | "shade"
    )
}

/// Build the pass list from the scene's needs.
pub fn plan(needs: &PassNeeds) -> PassPlan {
    let mut run = Vec::new();
    let mut left_out = Vec::new();
    let wants_ao = !needs.ao.is_empty();
    for pass in ALL_PASSES {
        let needed: Result<(), String> = match pass {
            "tessellate" if needs.tessellation_levels.is_empty() => {
                Err("the scene asks for no tessellation".into())
            }
            "linearize-depth" | "blur" | "composite" if !wants_ao => {
                Err("only AO passes read it and the scene asks for no AO".into())
            }
            "ssao" | "hbao" | "hbao+" if !needs.ao.iter().any(|m| m == pass) => {
                Err(format!("the scene does not ask for {pass}"))
            }
            "shade" if wants_ao && implemented("composite") => {
                Err("AO scenes end in the composite pass".into())
            }
            _ => Ok(()),
        };
        match needed {
            Err(reason) => left_out.push(LeftOut { pass, reason }),
            Ok(()) if !implemented(pass) => left_out.push(LeftOut {
                pass,
                reason:
                    "the scene asks for it but this build of portloss does not implement it yet"
                        .into(),
            }),
            Ok(()) => run.push(pass),
        }
    }
    PassPlan { run, left_out }
}

/// One frame's camera and target size, shared by every pass.
#[derive(Debug, Clone, Copy)]
pub struct FrameParams {
    pub model_view: Mat4,
    pub projection: Mat4,
    pub normal_matrix: Mat3,
    pub near: f32,
    pub far: f32,
    pub width: u32,
    pub height: u32,
}

impl FrameParams {
    /// The frame a camera gives at `width`×`height` (the model matrix is the identity).
    pub fn from_camera(camera: &crate::scene::CameraDesc, width: u32, height: u32) -> FrameParams {
        let view = camera.view_matrix();
        FrameParams {
            model_view: view,
            projection: camera.projection_matrix(width as f32 / height as f32),
            normal_matrix: Mat3::from_mat4(view).inverse().transpose(),
            near: camera.near,
            far: camera.far,
            width,
            height,
        }
    }
}

/// What ran in a pass, for the run record.
#[derive(Debug, Clone, Serialize)]
pub struct PassRecord {
    pub pass: &'static str,
    /// The fallback this profile needed, and why; None when the pass ran as designed.
    pub fallback: Option<String>,
    pub params: serde_json::Value,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_scene_runs_geometry_and_shade_and_says_why_the_rest_is_out() {
        let p = plan(&PassNeeds::default());
        assert_eq!(p.run, vec!["geometry", "shade"]);
        assert_eq!(p.left_out.len(), ALL_PASSES.len() - 2);
        let tess = p.left_out.iter().find(|l| l.pass == "tessellate").unwrap();
        assert!(tess.reason.contains("no tessellation"));
    }

    #[test]
    fn ao_scenes_run_their_methods_and_end_in_the_composite() {
        let p = plan(&PassNeeds {
            tessellation_levels: vec![2],
            ao: vec!["hbao".into()],
        });
        assert_eq!(
            p.run,
            vec![
                "tessellate",
                "geometry",
                "linearize-depth",
                "hbao",
                "blur",
                "composite"
            ]
        );
        let shade = p.left_out.iter().find(|l| l.pass == "shade").unwrap();
        assert!(shade.reason.contains("AO scenes end in the composite pass"));
        let ssao = p.left_out.iter().find(|l| l.pass == "ssao").unwrap();
        assert!(ssao.reason.contains("does not ask for ssao"));
    }
}
