//! The pass list, built from what a scene needs and nothing more (docs/DESIGN.md §2), and the passes.
//!
//! Each pass is written once against [`crate::render::Gpu`]; where a profile lacks a feature the
//! pass picks its documented fallback and says so in [`PassRecord::fallbacks`] (as data:
//! [`port`]).

pub mod ao;
pub mod geometry;
pub mod port;
pub mod shade;
pub mod tess_compute;
pub mod tess_instanced;
pub mod tess_vs;
pub mod tessellate;

use crate::scene::AoMethod;
use glam::{Mat3, Mat4};
use port::Fallback;
use serde::Serialize;

pub use crate::scene::PassId;

/// What the scene asks for, as far as the pass list is concerned.
#[derive(Debug, Clone, Default)]
pub struct PassNeeds {
    /// Tessellation levels the scene asks for (empty: none).
    pub tessellation_levels: Vec<i32>,
    pub ao: Vec<AoMethod>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LeftOut {
    pub pass: PassId,
    pub reason: String,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PassPlan {
    pub run: Vec<PassId>,
    pub left_out: Vec<LeftOut>,
}

/// Passes this build can run; a pass a scene asks for that is not here would be listed as left
/// out with that reason, never faked.
fn implemented(pass: PassId) -> bool {
    matches!(
        pass,
        PassId::Tessellate
            | PassId::Geometry
            | PassId::LinearizeDepth
            | PassId::Ssao
            | PassId::Hbao
            | PassId::HbaoPlus
            | PassId::Blur
            | PassId::Composite
            | PassId::Shade
    )
}

/// Build the pass list from the scene's needs.
pub fn plan(needs: &PassNeeds) -> PassPlan {
    let mut run = Vec::new();
    let mut left_out = Vec::new();
    let wants_ao = !needs.ao.is_empty();
    for pass in PassId::ALL {
        let needed: Result<(), String> = match pass {
            PassId::Tessellate if needs.tessellation_levels.is_empty() => {
                Err("the scene asks for no tessellation".into())
            }
            PassId::LinearizeDepth | PassId::Blur | PassId::Composite if !wants_ao => {
                Err("only AO passes read it and the scene asks for no AO".into())
            }
            PassId::Ssao | PassId::Hbao | PassId::HbaoPlus
                if !needs.ao.iter().any(|&m| PassId::from(m) == pass) =>
            {
                Err(format!("the scene does not ask for {pass}"))
            }
            PassId::Shade if wants_ao && implemented(PassId::Composite) => {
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
    pub pass: PassId,
    /// The changes this profile needed, each with what forced it; empty when the pass ran as
    /// designed.
    pub fallbacks: Vec<Fallback>,
    pub params: serde_json::Value,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_scene_runs_geometry_and_shade_and_says_why_the_rest_is_out() {
        let p = plan(&PassNeeds::default());
        assert_eq!(p.run, vec![PassId::Geometry, PassId::Shade]);
        assert_eq!(p.left_out.len(), PassId::ALL.len() - 2);
        let tess = p
            .left_out
            .iter()
            .find(|l| l.pass == PassId::Tessellate)
            .unwrap();
        assert!(tess.reason.contains("no tessellation"));
    }

    #[test]
    fn pass_ids_serialize_to_the_pass_names() {
        for pass in PassId::ALL {
            assert_eq!(
                serde_json::to_value(pass).unwrap(),
                serde_json::Value::from(pass.name())
            );
        }
        assert_eq!(PassId::from(AoMethod::HbaoPlus).name(), "hbao+");
    }

    #[test]
    fn ao_scenes_run_their_methods_and_end_in_the_composite() {
        let p = plan(&PassNeeds {
            tessellation_levels: vec![2],
            ao: vec![AoMethod::Hbao],
        });
        assert_eq!(
            p.run,
            vec![
                PassId::Tessellate,
                PassId::Geometry,
                PassId::LinearizeDepth,
                PassId::Hbao,
                PassId::Blur,
                PassId::Composite
            ]
        );
        let find = |pass| p.left_out.iter().find(|l| l.pass == pass).unwrap();
        let shade = find(PassId::Shade);
        assert!(shade.reason.contains("AO scenes end in the composite pass"));
        let ssao = find(PassId::Ssao);
        assert!(ssao.reason.contains("does not ask for ssao"));
    }
}
