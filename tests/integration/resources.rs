//! Resources: every GL object a run's frames or a sweep make is freed by their end. Counted by
//! the driver on each rig's own context ([`Rig::live_objects`]), before and after, under gl4 and
//! under webgl1 at the `desktop` and `min` tiers.

use portloss::cli::args::FrameArgs;
use portloss::cli::sweep::{configurations, sweep_rig, SweepArgs};
use portloss::context::LiveObjects;
use portloss::profile::Tier;
use portloss::render::ColorFormat;
use portloss::rig::frames::FrameOptions;
use portloss::rig::render::{render_profile, RenderOptions};
use portloss::rig::scene::SceneSetup;
use portloss::rig::{Progress, Rig, Under};
use portloss::scene::{AoMethod, Scene};

const QUIET: Progress = Progress { on: false };

fn unders() -> [Under; 3] {
    [
        Under::Gl4,
        Under::Webgl1(Tier::desktop()),
        Under::Webgl1(Tier::min()),
    ]
}

/// A built-in scene at 64×64 (small: the frame count is what matters).
fn small(scene: &str) -> SceneSetup {
    let mut scene = Scene::builtin(scene).unwrap();
    scene.size = (64, 64);
    SceneSetup::new(scene).unwrap()
}

/// The census counts what it should: a target made adds its framebuffer and texture (and
/// depth renderbuffer), freeing it takes them away.
#[test]
fn census_sees_a_target_made_and_freed() {
    for under in unders() {
        let mut rig = Rig::open_one(under).unwrap();
        let before = rig.live_objects().unwrap();
        let target = rig
            .gpu()
            .create_target(8, 8, &[ColorFormat::Rgba8], true)
            .unwrap();
        let with = rig.live_objects().unwrap();
        assert_eq!(
            (with.framebuffers, with.textures),
            (before.framebuffers + 1, before.textures + 1),
            "{}: {before:?} then {with:?}",
            rig.label()
        );
        // Depth is a renderbuffer or a depth texture, as the profile and tier allow.
        assert_eq!(
            with.renderbuffers + with.textures,
            before.renderbuffers + before.textures + 2,
            "{}: {before:?} then {with:?}",
            rig.label()
        );
        rig.gpu().delete_target(target);
        assert_eq!(rig.live_objects().unwrap(), before, "{}", rig.label());
    }
}

/// `after` holds what `before` held: the same objects of every kind not yet deleted. Programs
/// deleted but still held by GL (current, or otherwise referenced by the context) are GL's to
/// free and only reported.
fn assert_back_to(label: &str, what: &str, before: LiveObjects, after: LiveObjects) {
    println!("{label}: {what}: before {before:?}, after {after:?}");
    assert_eq!(
        LiveObjects {
            deleted_in_use: 0,
            ..after
        },
        LiveObjects {
            deleted_in_use: 0,
            ..before
        },
        "{label}: {what}"
    );
}

/// 1000 frames of the default scene (and 100 of `blob-ao`, all three AO methods: a leak in a
/// frame shows in any count of them, and these are the slow frames) leave the live
/// objects where they were before the first.
#[test]
fn a_thousand_frames_free_every_gl_object() {
    for (scene, frames) in [("blob", 1000), ("blob-ao", 100)] {
        let setup = small(scene);
        let ao_methods = &setup.scene.needs.ao.clone();
        let ao_params = Default::default();
        let opts = RenderOptions {
            frames: FrameOptions { frames, warmup: 0 },
            ao_methods,
            ao_params: &ao_params,
            progress: QUIET,
        };
        for under in unders() {
            let mut rig = Rig::open_one(under).unwrap();
            let before = rig.live_objects().unwrap();
            render_profile(&mut rig, &setup, &opts).unwrap();
            let after = rig.live_objects().unwrap();
            assert_back_to(
                &rig.label(),
                &format!("{frames} frames of {scene}"),
                before,
                after,
            );
        }
    }
}

/// A sweep of each AO method (every configuration, one frame each) leaves the live objects
/// where they were.
#[test]
fn a_sweep_frees_every_gl_object() {
    let setup = small("hall");
    for ao in [AoMethod::Ssao, AoMethod::Hbao, AoMethod::HbaoPlus] {
        let args = SweepArgs {
            ao,
            frames: FrameArgs {
                frames: 1,
                warmup: 0,
            },
            ..SweepArgs::default()
        };
        let configs = configurations(ao, &args.ao_params);
        for under in unders() {
            let mut rig = Rig::open_one(under).unwrap();
            let before = rig.live_objects().unwrap();
            sweep_rig(&mut rig, &setup, &configs, &args, QUIET).unwrap();
            let after = rig.live_objects().unwrap();
            assert_back_to(&rig.label(), &format!("sweep of {ao}"), before, after);
        }
    }
}
