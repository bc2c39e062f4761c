//! `--thesis-fault NAME` changes exactly what it names: each fault's run against the same run
//! without it, every output compared bit for bit (each profile's G-buffer, and per AO method its
//! AO before and after the blur and its final image); the set of outputs that changed must be
//! the set the fault names, on the profile the thesis had it on, and nothing else.

use portloss::cli::run::{run, RunOptions, RunSummary};
use portloss::faults::ThesisFaults;
use portloss::profile::Tier;
use portloss::rig::frames::FrameOptions;
use portloss::scene::{AoMethod, Scene, Size};
use std::collections::BTreeSet;

/// A run of `scene` under both profiles at 160×90, one frame, no truth.
fn render(scene: &str, tier: &str, ao: &[AoMethod], faults: &str) -> RunSummary {
    let dir = tempfile::tempdir().unwrap();
    let mut args = RunOptions {
        scene: Some(Scene::resolve(scene).unwrap()),
        tier: Tier::resolve(tier).unwrap(),
        size: Some(Size::new(160, 90).unwrap()),
        out: dir.path().join("run"),
        frames: FrameOptions {
            frames: 1,
            warmup: 0,
        },
        quiet: true,
        ao: Some(ao.to_vec()),
        thesis_faults: if faults.is_empty() {
            vec![]
        } else {
            vec![ThesisFaults::parse_arg(faults).unwrap()]
        },
        ..RunOptions::default()
    };
    args.truth.no_truth = true;
    run(&args).unwrap()
}

/// Every output of a run by name: "gl4 gbuffer", "webgl1 hbao ao", "gl4 ssao final", …, with
/// its bits.
fn outputs(s: &RunSummary) -> Vec<(String, Vec<u32>)> {
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<u32>>();
    let mut out = Vec::new();
    for p in &s.profiles {
        let name = p.under.profile().name();
        let g = &p.gbuffer;
        let mut gb = bits(&g.depth);
        gb.extend(g.normals.iter().flat_map(|n| bits(&n.to_array())));
        out.push((format!("{name} gbuffer"), gb));
        for m in &p.ao {
            let mut ao = bits(&m.raw_ao);
            ao.extend(bits(&m.ao));
            out.push((format!("{name} {} ao", m.method), ao));
            out.push((
                format!("{name} {} final", m.method),
                bits(&m.final_image.rgba),
            ));
        }
    }
    out
}

/// The outputs `faults` changes on `scene` at `tier`.
fn changed(scene: &str, tier: &str, ao: &[AoMethod], faults: &str) -> BTreeSet<String> {
    let clean = outputs(&render(scene, tier, ao, ""));
    let faulty = outputs(&render(scene, tier, ao, faults));
    assert_eq!(clean.len(), faulty.len());
    clean
        .iter()
        .zip(&faulty)
        .filter(|(a, b)| a.1 != b.1)
        .map(|(a, _)| a.0.clone())
        .collect()
}

fn set(items: &[&str]) -> BTreeSet<String> {
    items.iter().map(|s| s.to_string()).collect()
}

/// `what` for each method.
fn per_method(profile: &str, methods: &[AoMethod], what: &[&str]) -> Vec<String> {
    methods
        .iter()
        .flat_map(|m| what.iter().map(move |w| format!("{profile} {m} {w}")))
        .collect()
}

const ALL: [AoMethod; 3] = AoMethod::ALL;

#[test]
fn doubled_passes_change_only_gl4s_final_images_and_say_so() {
    let expected: BTreeSet<String> = per_method("gl4", &ALL, &["final"]).into_iter().collect();
    assert_eq!(
        changed("showcase", "desktop", &ALL, "doubled-passes"),
        expected
    );
    // The AO passes' records name the fault (their times double: two draws a pass).
    let s = render("showcase", "desktop", &[AoMethod::Ssao], "doubled-passes");
    let records = serde_json::to_string(&s.profiles[0].ao[0].passes).unwrap();
    assert!(records.contains("doubled-passes"), "{records}");
    let records = serde_json::to_string(&s.profiles[1].ao[0].passes).unwrap();
    assert!(!records.contains("doubled-passes"), "{records}");
}

#[test]
fn the_radius_faults_change_only_webgl1s_ao() {
    let expected: BTreeSet<String> = per_method("webgl1", &ALL, &["ao", "final"])
        .into_iter()
        .collect();
    for fault in ["radius-x4", "flipped-view-ray"] {
        assert_eq!(
            changed("showcase", "desktop", &ALL, fault),
            expected,
            "{fault}"
        );
    }
}

#[test]
fn floor_for_round_changes_only_webgl1s_horizon_methods() {
    let expected: BTreeSet<String> = per_method(
        "webgl1",
        &[AoMethod::Hbao, AoMethod::HbaoPlus],
        &["ao", "final"],
    )
    .into_iter()
    .collect();
    assert_eq!(
        changed("showcase", "desktop", &ALL, "floor-for-round"),
        expected
    );
}

#[test]
fn the_reinterleave_fault_changes_only_webgl1s_hbao_plus() {
    assert_eq!(
        changed("showcase", "desktop", &ALL, "reinterleave-off-by-two"),
        set(&["webgl1 hbao+ ao", "webgl1 hbao+ final"])
    );
}

#[test]
fn linear_packed_depth_changes_webgl1s_ao_only_where_depth_is_packed() {
    let expected: BTreeSet<String> = per_method("webgl1", &ALL, &["ao", "final"])
        .into_iter()
        .collect();
    assert_eq!(
        changed("showcase", "min", &ALL, "linear-packed-depth"),
        expected
    );
    // The desktop tier stores depth as floats: no bytes to blend, nothing changes.
    assert_eq!(
        changed("showcase", "desktop", &ALL, "linear-packed-depth"),
        set(&[])
    );
}

#[test]
fn index_wrap_changes_webgl1s_geometry_only_past_65535_vertices() {
    let ssao = [AoMethod::Ssao];
    // The hall has 134592 vertices.
    assert_eq!(
        changed("hall", "desktop", &ssao, "index-wrap"),
        set(&["webgl1 gbuffer", "webgl1 ssao ao", "webgl1 ssao final"])
    );
    assert_eq!(
        changed("showcase", "desktop", &ssao, "index-wrap"),
        set(&[])
    );
}

#[test]
fn vvtvn_split_changes_webgl1s_geometry_of_obj_scenes_only() {
    let ssao = [AoMethod::Ssao];
    let suzanne = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/suzanne-tess.toml");
    assert_eq!(
        changed(suzanne, "desktop", &ssao, "vvtvn-split"),
        set(&["webgl1 gbuffer", "webgl1 ssao ao", "webgl1 ssao final"])
    );
    // A built-in scene has no v/vt/vn strings to split by.
    assert_eq!(
        changed("showcase", "desktop", &ssao, "vvtvn-split"),
        set(&[])
    );
}

#[test]
fn the_quadratic_edge_search_changes_no_image_and_its_record_says_linear_scan() {
    let ssao = [AoMethod::Ssao];
    assert_eq!(
        changed("showcase", "desktop", &ssao, "quadratic-edge-search"),
        set(&[])
    );
    let s = render("showcase", "desktop", &ssao, "quadratic-edge-search");
    let tess = serde_json::to_string(&s.profiles[1].passes).unwrap();
    assert!(tess.contains("linear scan"), "{tess}");
}

#[test]
fn all_is_every_fault_and_an_unknown_name_lists_them() {
    let all = ThesisFaults::parse_arg("all").unwrap();
    assert_eq!(all.names().len(), 9);
    let e = ThesisFaults::parse_arg("radius-x8").unwrap_err();
    assert!(
        e.contains("radius-x4") && e.contains("docs/DESIGN.md"),
        "{e}"
    );
}
