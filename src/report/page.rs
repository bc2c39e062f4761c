//! The report's page: per scene a summary, the verdict table (per pass: quality lost against gl4
//! and against the truth, per web profile its time and ratio to gl4's, the fallback it ran and
//! what forced it, the passes left out), the images (gl4 | each web profile | difference, the AO
//! references beside the AO images), error against time and per-pass time plots, and what the
//! port changes under each web profile; then the machine the figures come from.

use super::data::{
    AoData, DiffData, MetricData, PassRecordData, ProfileData, RunData, StiffRowData, SweepData,
    TimeData,
};
use super::html::{esc, list, num, para, shown_image, Cell, Reduce, Shown, Table};
use super::model::{self, causes, fallbacks_of, ProfileRecords, Section};
use super::svg::{self, Point, Series};
use super::views;
use super::{Input, Record};
use crate::passes::port::{Fallback, PortChange};
use crate::profile::{FloatModel, Precision, ProfileKind, StagePrecision, Tier};
use crate::scene::AoMethod;
use crate::scene::PassId;
use anyhow::{bail, Result};
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

const STYLE: &str = "body{font:15px/1.45 system-ui,sans-serif;margin:1.5em auto;max-width:1500px;\
padding:0 1em;color:#222}h1{font-size:1.6em}h2{margin-top:2em;border-bottom:2px solid #444}\
table{border-collapse:collapse;margin:.6em 0;font-size:13px}th,td{border:1px solid #bbb;\
padding:3px 6px;text-align:left;vertical-align:top}th{background:#eee}td.n{text-align:right}\
.lead{max-width:70em}.note{color:#555;max-width:70em}.figs{display:flex;flex-wrap:wrap;gap:10px}\
figure{margin:0;width:360px}figure img{width:100%;height:auto;image-rendering:pixelated;\
border:1px solid #ccc}figcaption{font-size:12px}img[data-toggle]{cursor:pointer}\
svg.plot{font-size:12px;margin:.5em 0;display:block}svg .title{font-weight:bold;font-size:13px}\
svg .grid{stroke:#ddd}svg .frame{stroke:#888}svg .point{font-size:11px}";

/// Hold the pointer on a webgl1 image to see gl4's in its place (both are on the page already).
const SCRIPT: &str = "for (const img of document.querySelectorAll('img[data-toggle]')) {\n\
  const other = document.getElementById(img.dataset.toggle);\n\
  if (!other) continue;\n\
  const own = img.src;\n\
  img.addEventListener('pointerdown', () => { img.src = other.src; });\n\
  for (const e of ['pointerup', 'pointerleave']) img.addEventListener(e, () => { img.src = own; });\n\
}\n";

/// One run as the page uses it.
#[derive(Clone, Copy)]
struct Run<'a> {
    label: &'a str,
    dir: &'a Path,
    /// The folder as the page links it (relative to the page).
    link: &'a Path,
    data: &'a RunData,
}

impl<'a> Run<'a> {
    fn profile(&self, kind: ProfileKind) -> Option<&'a ProfileData> {
        self.data.profiles.iter().find(|p| p.profile == kind)
    }
    fn gl4(&self) -> Option<&'a ProfileData> {
        self.profile(crate::profile::REFERENCE)
    }
    /// The tiers of the profiles compared with gl4 (`desktop`, or `webgl1 min, webgl2
    /// desktop` when there are several).
    fn tier(&self) -> String {
        let tiers: Vec<(ProfileKind, &str)> = self
            .data
            .profiles
            .iter()
            .filter_map(|p| Some((p.profile, p.tier_name()?)))
            .collect();
        match tiers.as_slice() {
            [] => "—".into(),
            [(_, one)] => one.to_string(),
            _ => tiers
                .iter()
                .map(|(k, t)| format!("{k} {t}"))
                .collect::<Vec<_>>()
                .join(", "),
        }
    }
    /// The profiles compared with gl4, in profile order.
    fn compared(&self) -> Vec<ProfileKind> {
        let mut kinds: Vec<ProfileKind> = self
            .data
            .profiles
            .iter()
            .map(|p| p.profile)
            .filter(|k| !k.is_reference())
            .collect();
        kinds.sort();
        kinds.dedup();
        kinds
    }
    /// `kind` against gl4 (webgl1's also in older runs' `difference`).
    fn difference(&self, kind: ProfileKind) -> Option<&'a DiffData> {
        let d = self.data;
        d.differences.iter().find(|x| x.compared == kind).or(d
            .difference
            .as_ref()
            .filter(|_| kind == ProfileKind::Webgl1))
    }
    /// The AO methods, in the order they ran.
    fn methods(&self) -> Vec<AoMethod> {
        self.data
            .profiles
            .first()
            .map(|p| p.ao.iter().map(|a| a.method).collect())
            .unwrap_or_default()
    }
    fn image(&self, rel: &str, reduce: Reduce) -> Result<Shown> {
        shown_image(self.dir, self.link, rel, reduce, EMBED_WIDTH)
    }
}

#[derive(Clone, Copy)]
struct Sweep<'a> {
    label: &'a str,
    data: &'a SweepData,
}

/// The runs and sweeps of one scene at one size.
struct Scene<'a> {
    name: String,
    size: [u32; 2],
    runs: Vec<Run<'a>>,
    sweeps: Vec<Sweep<'a>>,
}

fn times(p: &ProfileData, section: Section) -> &[TimeData] {
    match section {
        None => &p.times,
        Some(m) => p.ao_of(m).map(|a| a.times.as_slice()).unwrap_or(&[]),
    }
}

fn records(p: &ProfileData, section: Section) -> &[PassRecordData] {
    match section {
        None => &p.passes_run,
        Some(m) => p.ao_of(m).map(|a| a.passes_run.as_slice()).unwrap_or(&[]),
    }
}

fn median(p: Option<&ProfileData>, section: Section, pass: PassId) -> Option<f64> {
    times(p?, section)
        .iter()
        .find(|t| t.pass == pass)
        .and_then(|t| t.median_ms)
}

/// What profile `p` changed in `pass` of `section`.
fn fallbacks(p: Option<&ProfileData>, section: Section, pass: PassId) -> &[Fallback] {
    p.map(|p| fallbacks_of(records(p, section), pass))
        .unwrap_or_default()
}

fn section_name(section: Section) -> String {
    section.map_or("—".into(), |m| m.to_string())
}

fn ratio(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) if a > 0.0 => Some(b / a),
        _ => None,
    }
}

fn n(v: Option<f64>, digits: usize) -> Cell {
    Cell::from(num(v, digits))
}

fn psnr(db: Option<f64>) -> String {
    db.map_or("identical".into(), |d| format!("{} dB", num(Some(d), 1)))
}

/// The page of `inputs`; `links[i]` is input i's folder as the page reaches it (relative to
/// where the page is written).
pub fn render(inputs: &[Input], links: &[PathBuf]) -> Result<String> {
    if inputs.is_empty() {
        bail!("nothing to report: no folders given");
    }
    let scenes = scenes(inputs, links);
    let stiff: Vec<&StiffRowData> = inputs
        .iter()
        .filter_map(|i| match &i.record {
            Record::Stiff(s) => Some(s.rows.iter()),
            _ => None,
        })
        .flatten()
        .collect();
    let unplaced: Vec<&StiffRowData> = stiff
        .iter()
        .copied()
        .filter(|r| !scenes.iter().any(|s| s.name == r.scene))
        .collect();
    let mut titled: Vec<&str> = scenes.iter().map(|s| s.name.as_str()).collect();
    if !unplaced.is_empty() {
        titled.push("stiff cases");
    }
    let title = format!("portloss report: {}", titled.join(", "));
    let mut body = format!("<h1>{}</h1>\n", esc(&title));
    body += &intro();
    body += "<nav><b>Contents</b><ul>\n";
    for (i, s) in scenes.iter().enumerate() {
        let _ = writeln!(
            body,
            "<li><a href=\"#scene-{i}\">scene {} ({}×{})</a></li>",
            esc(&s.name),
            s.size[0],
            s.size[1]
        );
    }
    if !unplaced.is_empty() {
        body += "<li><a href=\"#stiff\">stiff cases</a></li>\n";
    }
    body += "<li><a href=\"#machine\">the machine</a></li></ul></nav>\n";
    let mut ids = 0usize;
    for (i, s) in scenes.iter().enumerate() {
        body += &scene_section(i, s, &mut ids)?;
        let own: Vec<&StiffRowData> = stiff
            .iter()
            .copied()
            .filter(|r| r.scene == s.name)
            .collect();
        if !own.is_empty() {
            body += &format!(
                "<section class=\"stiff\">\n<h3>Stiff cases of {}</h3>\n",
                esc(&s.name)
            );
            body += &stiff_table(&own);
            body += "</section>\n";
        }
    }
    if !unplaced.is_empty() {
        body += "<section class=\"stiff\" id=\"stiff\">\n<h2>Stiff cases</h2>\n";
        body += &para("Cases of scenes and stiff meshes no run or sweep of this report draws.");
        body += &stiff_table(&unplaced);
        body += "</section>\n";
    }
    body += &machine_section(inputs);
    Ok(document(&title, &body))
}

/// A whole page: `body` under `title`, with the report's style and its image toggle script (the
/// thesis page uses it too).
pub fn document(title: &str, body: &str) -> String {
    format!(
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{body}\
         <script>\n{SCRIPT}</script>\n</body>\n</html>\n",
        esc(title)
    )
}

/// `portloss stiff`'s rows as its table has them (the why on hovering the case).
fn stiff_table(rows: &[&StiffRowData]) -> String {
    let mut t = Table::new(
        "stiff",
        &["case", "profile", "tier", "expected", "observed", "verdict"],
    );
    for r in rows {
        t.row(vec![
            Cell {
                text: r.case.clone(),
                title: Some(r.why.clone()),
            },
            r.profile.name().into(),
            r.tier.as_deref().unwrap_or("-").into(),
            r.expected.as_str().into(),
            r.observed.as_str().into(),
            if r.pass { "pass" } else { "FAIL" }.into(),
        ]);
    }
    let failed = rows.iter().filter(|r| !r.pass).count();
    let mut s = para(&format!(
        "{} rows of the stiff-case catalogue (`portloss stiff`: extreme inputs, each against its \
         stated expectation), {failed} failing. Hover a case for why it is expected.",
        rows.len()
    ));
    s += &t.html();
    s
}

fn intro() -> String {
    let mut s = String::from("<div class=\"lead\">\n");
    s += &para(
        "portloss rendered each scene through one pipeline under desktop OpenGL 4.5 (gl4, the \
         renderer as written) and under each web profile the run asked for: WebGL 1 as a web \
         page may use it (webgl1, at a capability tier: the limits of a class of devices, e.g. \
         desktop or min), and with `--profile all` WebGL 2 (webgl2) and WebGPU (webgpu, the \
         passes in WGSL). Where a web API lacks a feature, a pass runs a fallback; this page \
         shows, pass by pass, what each fallback costs in image quality and in time.",
    );
    s += &para(
        "Quality: FLIP is a perceptual image difference (0 = identical, 1 = as different as \
         can be; mean over pixels); PSNR is higher for closer images. Ambient occlusion (AO: \
         SSAO, HBAO, HBAO+) is also compared with a ray-traced ground truth, the occlusion the \
         screen-space methods approximate, and with the on-screen truth (only occluders inside \
         the view frustum: what a screen-space method could reach). Times are medians over the \
         measured frames of this machine: read the ratios (webgl1 / gl4, ...), not the \
         absolutes (see the machine, at the end).",
    );
    s += "</div>\n";
    s
}

/// Inputs grouped by scene name and size, in the order first given.
fn scenes<'a>(inputs: &'a [Input], links: &'a [PathBuf]) -> Vec<Scene<'a>> {
    let mut out: Vec<Scene> = Vec::new();
    for (input, link) in inputs.iter().zip(links) {
        let (name, size) = match &input.record {
            Record::Run(r) => (r.scene.name.clone(), r.scene.size),
            Record::Sweep(s) => (s.scene.clone(), s.size),
            Record::Stiff(_) => continue,
        };
        let i = match out.iter().position(|s| s.name == name && s.size == size) {
            Some(i) => i,
            None => {
                out.push(Scene {
                    name,
                    size,
                    runs: vec![],
                    sweeps: vec![],
                });
                out.len() - 1
            }
        };
        match &input.record {
            Record::Run(r) => out[i].runs.push(Run {
                label: &input.label,
                dir: &input.dir,
                link,
                data: r,
            }),
            Record::Sweep(s) => out[i].sweeps.push(Sweep {
                label: &input.label,
                data: s,
            }),
            Record::Stiff(_) => {}
        }
    }
    out
}

fn scene_section(index: usize, scene: &Scene, ids: &mut usize) -> Result<String> {
    let mut s = format!(
        "<section class=\"scene\" id=\"scene-{index}\">\n<h2>Scene {} ({}×{})</h2>\n",
        esc(&scene.name),
        scene.size[0],
        scene.size[1]
    );
    if let Some(r) = scene.runs.first() {
        let sc = &r.data.scene;
        if let Some(about) = &sc.about {
            s += &para(&format!("What you are looking at: {about}"));
        }
        let mut facts = vec![format!(
            "mesh: {}; {} triangles, {} vertices; normals: {}",
            sc.mesh, sc.triangles, sc.vertices, sc.normals
        )];
        if let Some(f) = &sc.description_file {
            facts.push(format!("scene file: {f}"));
        }
        facts.extend(sc.warnings.iter().map(|w| format!("warning: {w}")));
        s += &list(&facts);
    }
    for r in &scene.runs {
        s += &summary(r);
    }
    if !scene.runs.is_empty() {
        s += "<h3>Verdict, pass by pass</h3>\n";
        s += &verdict(&scene.runs).html();
        s += &para(
            "Times are this machine's (its driver's): compare the ratio, not the milliseconds. \
             \"Not measured alone\": the pass's output is only compared as part of the image \
             of a later pass (the AO image, after the blur; the final image).",
        );
        s += &left_out(&scene.runs);
        s += "<h3>Images</h3>\n";
        s += &para(
            "Hold the mouse button down on a web profile's image to see the gl4 image in its \
             place.",
        );
        s += &images(&scene.runs, ids)?;
    }
    s += "<h3>Error against time</h3>\n";
    s += &error_plots(index, scene);
    if !scene.runs.is_empty() {
        s += "<h3>Time per pass</h3>\n";
        s += &time_bars(index, &scene.runs);
        s += "<h3>What the port changes</h3>\n";
        s += &port_changes(&scene.runs);
    }
    s += "</section>\n";
    Ok(s)
}

/// A few sentences a newcomer can read first.
fn summary(r: &Run) -> String {
    let d = r.data;
    let mut lines = Vec::new();
    let profiles: Vec<String> = d.profiles.iter().map(ProfileData::label).collect();
    lines.push(format!(
        "Run `{}`: {}.",
        r.label,
        profiles.join(" against ")
    ));
    for kind in r.compared() {
        let Some(diff) = r.difference(kind) else {
            continue;
        };
        let f = &diff.final_image;
        lines.push(if f.pixels_differing == 0 {
            format!("The final image of {kind} is identical to gl4's.")
        } else {
            format!(
                "The final image of {kind} differs from gl4's in {} of {} pixels (PSNR {}, \
                 largest channel difference {} of 1).",
                f.pixels_differing,
                f.pixels,
                psnr(f.psnr_db),
                num(f.max_abs, 4)
            )
        });
    }
    let methods = r.methods();
    let frame = |p: Option<&ProfileData>| -> Option<f64> {
        let p = p?;
        match methods.first() {
            Some(&m) => p.ao_of(m).and_then(|a| a.frame_median_ms),
            None => p.frame_median_ms,
        }
    };
    let g = frame(r.gl4());
    for kind in r.compared() {
        if let (Some(g), Some(w)) = (g, frame(r.profile(kind))) {
            lines.push(format!(
                "A frame{} takes {} ms under gl4 and {} ms under {kind} here: ×{} (a ratio from \
                 this machine's driver).",
                methods
                    .first()
                    .map(|m| format!(" with {m}"))
                    .unwrap_or_default(),
                num(Some(g), 2),
                num(Some(w), 2),
                num(Some(w / g), 2)
            ));
        }
    }
    for kind in r.compared() {
        let worst = r.profile(kind).and_then(|w| {
            w.ao.iter()
                .filter_map(|a| Some((a.method, a.vs_gl4.as_ref()?.metrics.flip_mean?)))
                .max_by(|a, b| a.1.total_cmp(&b.1))
        });
        if let Some((m, flip)) = worst {
            lines.push(format!(
                "The AO method the port to {kind} changes most is {m}: FLIP {} between its \
                 {kind} and gl4 AO images.",
                num(Some(flip), 4)
            ));
        }
    }
    for kind in r.compared() {
        let Some(w) = r.profile(kind) else {
            continue;
        };
        let count = r
            .sections()
            .iter()
            .map(|&sec| {
                records(w, sec)
                    .iter()
                    .filter(|x| !x.fallbacks.is_empty())
                    .count()
            })
            .sum::<usize>();
        lines.push(format!(
            "At tier {} {kind} ran {count} fallback{} (the verdict names each and what forced \
             it).",
            w.tier_name().unwrap_or("—"),
            if count == 1 { "" } else { "s" }
        ));
    }
    para(&lines.join(" "))
}

impl Run<'_> {
    fn sections(&self) -> Vec<Section> {
        std::iter::once(None)
            .chain(self.methods().into_iter().map(Some))
            .collect()
    }

    /// The passes of a section that either profile ran or timed, in pipeline order.
    fn passes(&self, section: Section) -> Vec<PassId> {
        let mut set = BTreeSet::new();
        for p in &self.data.profiles {
            set.extend(times(p, section).iter().map(|t| t.pass));
            set.extend(records(p, section).iter().map(|r| r.pass));
        }
        set.into_iter().collect()
    }

    fn ao(&self, kind: ProfileKind, m: AoMethod) -> Option<&AoData> {
        self.profile(kind)?.ao_of(m)
    }
}

/// What a pass's output lost against gl4 under profile `kind`, where portloss measures it.
fn quality(r: &Run, kind: ProfileKind, section: Section, pass: PassId) -> String {
    let diff = r.difference(kind);
    let final_image = || {
        diff.map(|diff| {
            let f = &diff.final_image;
            format!(
                "final image: {} of {} px differ, PSNR {}, RMSE {}",
                f.pixels_differing,
                f.pixels,
                psnr(f.psnr_db),
                num(f.rmse, 5)
            )
        })
    };
    let text = match (section, pass) {
        (None, PassId::Geometry) => diff.map(|diff| {
            let g = &diff.geometry;
            // Where the profiles tessellate differently, the largest angles are at silhouettes
            // one profile's surface covers and the other's just misses: say so beside them.
            let why = if r.passes(None).contains(&PassId::Tessellate) {
                let on = tessellated_on(r.profile(kind));
                format!(
                    " (gl4 tessellates in hardware, {kind} {on}: the surfaces differ slightly, \
                     so at a silhouette a pixel can see the object under one profile and the \
                     floor behind it under the other; the mean says what the surface loses)"
                )
            } else {
                String::new()
            };
            format!(
                "G-buffer: normals up to {}° apart (mean {}°), depth up to {} relative, \
                 coverage differs at {} px{why}",
                num(g.normal_max_deg, 3),
                num(g.normal_mean_deg, 4),
                num(g.depth_max_rel, 6),
                g.coverage_mismatch
            )
        }),
        (None, PassId::Shade) => final_image(),
        (None, PassId::Tessellate) => {
            Some("drawn by the geometry pass: see its G-buffer row".into())
        }
        (Some(m), PassId::Composite) if r.methods().first() == Some(&m) => final_image(),
        (Some(m), p) if p == PassId::from(m) => r
            .ao(kind, m)
            .and_then(|a| a.vs_gl4.as_ref())
            .map(|v| format!("AO image (after the blur): {}", metric(v))),
        _ => None,
    };
    text.unwrap_or_else(|| "not measured alone".into())
}

/// Where profile `p` evaluated the PN surface, from its tessellate record.
fn tessellated_on(p: Option<&ProfileData>) -> &'static str {
    let changes = fallbacks(p, None, PassId::Tessellate);
    let path = changes.iter().find_map(|f| match f.kind {
        PortChange::TessellationOnCpu => Some("on the CPU lattice"),
        PortChange::TessellationInVertexShader => Some("in the vertex shader on the lattice"),
        PortChange::TessellationInComputePass => Some("in a compute pass on the lattice"),
        _ => None,
    });
    path.unwrap_or("on the lattice")
}

/// One cell for every profile compared with gl4: the text alone when there is one profile,
/// else each text once, prefixed by the profiles that have it ("webgl1: ...; webgl2, webgpu:
/// ..."); profiles with no text are left out.
fn per_profile(kinds: &[ProfileKind], text: impl Fn(ProfileKind) -> String) -> String {
    let mut groups: Vec<(String, Vec<ProfileKind>)> = Vec::new();
    for &k in kinds {
        let t = text(k);
        match groups.iter_mut().find(|(g, _)| *g == t) {
            Some((_, members)) => members.push(k),
            None => groups.push((t, vec![k])),
        }
    }
    groups.retain(|(t, _)| !t.is_empty());
    match kinds {
        [_] => groups.pop().map(|(t, _)| t).unwrap_or_default(),
        _ => groups
            .iter()
            .map(|(t, members)| {
                let names: Vec<&str> = members.iter().map(|k| k.name()).collect();
                format!("{}: {t}", names.join(", "))
            })
            .collect::<Vec<_>>()
            .join("; "),
    }
}

fn metric(v: &MetricData) -> String {
    let m = &v.metrics;
    format!(
        "FLIP {} (99th pct {}), PSNR {}{}",
        num(m.flip_mean, 4),
        num(m.flip_p99, 4),
        psnr(m.psnr_db),
        if m.nonfinite_test > 0 {
            format!(", {} NaN/Inf px", m.nonfinite_test)
        } else {
            String::new()
        }
    )
}

/// The AO image against the truths, under every profile of the run.
fn vs_truth(r: &Run, m: AoMethod) -> String {
    let flip = |kind, onscreen: bool| {
        let a = r.ao(kind, m)?;
        let v = if onscreen {
            a.vs_truth_onscreen.as_ref()
        } else {
            a.vs_truth.as_ref()
        };
        v?.metrics.flip_mean
    };
    if r.data.ao_truth.is_none() {
        return "no truth in this run".into();
    }
    let each = |onscreen| {
        r.data
            .profiles
            .iter()
            .map(|p| format!("{} {}", p.profile, num(flip(p.profile, onscreen), 4)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!("truth: {}; on-screen truth: {}", each(false), each(true))
}

/// The verdict, pass by pass: per profile compared with gl4 (webgl1, webgl2: whichever ran) its
/// quality lost, its time and ratio to gl4's, the fallback it ran and what forced it.
fn verdict(runs: &[Run]) -> Table {
    let many = runs.len() > 1;
    let mut kinds: Vec<ProfileKind> = Vec::new();
    for r in runs {
        for k in r.compared() {
            if !kinds.contains(&k) {
                kinds.push(k);
            }
        }
    }
    kinds.sort();
    let mut header: Vec<String> = vec![
        "pass".into(),
        "AO method".into(),
        "tier".into(),
        "quality lost against gl4".into(),
        "AO error against the ray-traced truth (FLIP mean)".into(),
        "gl4 ms".into(),
    ];
    for k in &kinds {
        header.push(format!("{k} ms"));
        header.push(format!("{k} / gl4"));
    }
    header.push(match kinds.as_slice() {
        [one] => format!("fallback {one} ran"),
        _ => "fallback each profile ran".into(),
    });
    header.push("forced by".into());
    if many {
        header.insert(0, "run".into());
    }
    // Rows are keyed (section, pass) and sorted stably, so that merged runs (e.g. one a tier)
    // sit side by side pass by pass.
    let mut sections: Vec<Section> = vec![None];
    for r in runs {
        for m in r.methods() {
            if !sections.contains(&Some(m)) {
                sections.push(Some(m));
            }
        }
    }
    const FRAME_ROW: usize = PassId::ALL.len();
    let mut rows: Vec<((usize, usize), Vec<Cell>)> = Vec::new();
    for r in runs {
        let g = r.gl4();
        let compared = r.compared();
        let mut push = |key: (usize, usize), mut cells: Vec<Cell>| {
            if many {
                cells.insert(0, r.label.into());
            }
            rows.push((key, cells));
        };
        // gl4's figure, then each profile's and its ratio to gl4's.
        let timed = |figure: &dyn Fn(Option<&ProfileData>) -> Option<f64>| {
            let gt = figure(g);
            let mut cells = vec![n(gt, 2)];
            for k in &kinds {
                let t = figure(r.profile(*k));
                cells.push(n(t, 2));
                cells.push(n(ratio(gt, t), 2));
            }
            cells
        };
        for section in r.sections() {
            let rank = sections.iter().position(|s| *s == section).unwrap_or(0);
            for pass in r.passes(section) {
                let any_fallback = compared
                    .iter()
                    .any(|&k| !fallbacks(r.profile(k), section, pass).is_empty());
                let truth = match section {
                    Some(m) if pass == PassId::from(m) => vs_truth(r, m),
                    _ => "—".into(),
                };
                let pass_rank = PassId::ALL.iter().position(|p| *p == pass).unwrap_or(0);
                let mut cells: Vec<Cell> = vec![
                    pass.name().into(),
                    section_name(section).into(),
                    r.tier().into(),
                    per_profile(&compared, |k| quality(r, k, section, pass)).into(),
                    truth.into(),
                ];
                cells.extend(timed(&|p| median(p, section, pass)));
                // What profile k ran instead (the records' words), and what forced it.
                let what = |k| {
                    let f = fallbacks(r.profile(k), section, pass);
                    if f.is_empty() {
                        return "none: as on gl4".to_string();
                    }
                    f.iter()
                        .map(|f| f.detail.as_str())
                        .collect::<Vec<_>>()
                        .join("; ")
                };
                let why = |k| {
                    let p = r.profile(k);
                    let tier = p.and_then(|p| p.tier_name()).unwrap_or("—");
                    causes(fallbacks(p, section, pass))
                        .into_iter()
                        .map(|c| views::changes::cause_text(c, k, tier))
                        .collect::<Vec<_>>()
                        .join("; ")
                };
                cells.push(per_profile(&compared, what).into());
                cells.push(if !any_fallback {
                    String::new().into()
                } else {
                    per_profile(&compared, why).into()
                });
                push((rank, pass_rank), cells);
            }
            let frame = |p: Option<&ProfileData>| match section {
                None => p?.frame_median_ms,
                Some(m) => p?.ao_of(m)?.frame_median_ms,
            };
            let mut cells: Vec<Cell> = vec![
                match section {
                    None if !r.methods().is_empty() => "frame up to the AO passes".into(),
                    None => "whole frame".into(),
                    Some(_) => "whole frame with this method".into(),
                },
                section_name(section).into(),
                r.tier().into(),
                "".into(),
                "".into(),
            ];
            cells.extend(timed(&frame));
            cells.extend(["".into(), "".into()]);
            push((rank, FRAME_ROW), cells);
        }
        // Costs outside the frame: upload, the CPU tessellation of the web profiles.
        let mut outside: Vec<&str> = Vec::new();
        for p in &r.data.profiles {
            for o in &p.outside_frame {
                if !outside.contains(&o.pass.as_str()) {
                    outside.push(&o.pass);
                }
            }
        }
        for (k, name) in outside.into_iter().enumerate() {
            let of = |p: Option<&ProfileData>| {
                p?.outside_frame
                    .iter()
                    .find(|o| o.pass == name)
                    .and_then(|o| o.median_ms)
            };
            let mut cells: Vec<Cell> = vec![
                format!("{name} (outside the frame)").into(),
                "—".into(),
                r.tier().into(),
                "".into(),
                "".into(),
            ];
            cells.extend(timed(&of));
            cells.extend(["".into(), "".into()]);
            push((sections.len(), k), cells);
        }
    }
    rows.sort_by_key(|(key, _)| *key);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = Table::new("verdict", &header);
    for (_, cells) in rows {
        t.row(cells);
    }
    t
}

/// The passes the plan left out and why (per run when the runs' plans differ).
fn left_out(runs: &[Run]) -> String {
    let mut s = String::from("<h3>Passes left out</h3>\n");
    let same = runs
        .windows(2)
        .all(|w| w[0].data.pass_plan.run == w[1].data.pass_plan.run);
    for r in if same { &runs[..1] } else { runs } {
        let items: Vec<String> = r
            .data
            .pass_plan
            .left_out
            .iter()
            .map(|l| format!("{}: {}", l.pass, l.reason))
            .collect();
        if !same {
            s += &para(&format!("run {}:", r.label));
        }
        if items.is_empty() {
            s += &para("none: every pass ran");
        } else {
            s += &list(&items);
        }
    }
    s
}

/// How wide a figure is shown, in CSS pixels (the style's `figure{width:360px}`).
pub const FIGURE_WIDTH: u32 = 360;

/// How wide a figure's image is embedded, in image pixels: one per CSS pixel, the size that
/// keeps a 1080p report with three AO methods and the truth under 8 MB (docs/outputs.md); the
/// full resolution is a click away.
pub const EMBED_WIDTH: u32 = FIGURE_WIDTH;

/// An image on the page.
struct Figure {
    image: Shown,
    caption: String,
    /// This image's id, when a webgl1 image toggles to it.
    id: Option<String>,
    /// The gl4 image this one shows while the pointer is held on it.
    toggle: Option<String>,
}

fn figure_row(title: &str, figures: &[Figure]) -> String {
    let mut s = format!("<h4>{}</h4>\n<div class=\"figs\">\n", esc(title));
    for f in figures {
        let mut attrs = String::new();
        if let Some(id) = &f.id {
            let _ = write!(attrs, " id=\"{}\"", esc(id));
        }
        if let Some(t) = &f.toggle {
            let _ = write!(attrs, " data-toggle=\"{}\"", esc(t));
        }
        let _ = writeln!(
            s,
            "<figure><a href=\"{}\"><img src=\"{}\" width=\"{}\" height=\"{}\" alt=\"{}\"{attrs}>\
             </a><figcaption>{}</figcaption></figure>",
            esc(&f.image.href),
            esc(&f.image.uri),
            f.image.width,
            f.image.height,
            esc(&f.caption),
            esc(&f.caption)
        );
    }
    s += "</div>\n";
    s
}

fn images(runs: &[Run], ids: &mut usize) -> Result<String> {
    let mut next_id = || {
        *ids += 1;
        format!("img-{ids}")
    };
    let base = runs.iter().find(|r| r.gl4().is_some()).unwrap_or(&runs[0]);
    let gl4_caption = |what: &str| {
        if runs.len() > 1 {
            format!("gl4 {what} (run {})", base.label)
        } else {
            format!("gl4 {what}")
        }
    };
    let mut s = String::new();
    // The profile-level images: final, normals, depth.
    let full_scale = base
        .data
        .difference
        .as_ref()
        .map(|d| d.heat_map_full_scale)
        .unwrap_or(0.125);
    for (title, file) in [
        ("Final image", "final.png"),
        ("G-buffer normals (geometry pass)", "normals.png"),
        (
            "G-buffer linear depth (geometry pass; one scale for both)",
            "depth.png",
        ),
    ] {
        let mut figs = Vec::new();
        let mut gl4_id = None;
        if let Some(rel) = base.gl4().and_then(|g| g.image(file)) {
            let id = next_id();
            figs.push(Figure {
                image: base.image(rel, Reduce::Mean)?,
                caption: gl4_caption(file),
                id: Some(id.clone()),
                toggle: None,
            });
            gl4_id = Some(id);
        }
        for (r, kind) in runs
            .iter()
            .flat_map(|r| r.compared().into_iter().map(move |k| (r, k)))
        {
            let Some(w) = r.profile(kind) else { continue };
            if let Some(rel) = w.image(file) {
                figs.push(Figure {
                    image: r.image(rel, Reduce::Mean)?,
                    caption: format!("{} {file}", w.label()),
                    id: None,
                    toggle: gl4_id.clone(),
                });
            }
            if let Some(d) = r.difference(kind) {
                let heat = match file {
                    "final.png" => &d.heat_map,
                    "normals.png" => &d.normals_heat_map,
                    _ => &d.depth_heat_map,
                };
                figs.push(Figure {
                    image: r.image(heat, Reduce::Max)?,
                    caption: format!(
                        "|{} − gl4|: black = equal, red, yellow, white = {} or more",
                        w.label(),
                        num(Some(full_scale as f64), 3)
                    ),
                    id: None,
                    toggle: None,
                });
            }
        }
        s += &figure_row(title, &figs);
    }
    // Per AO method: the references, each profile's AO image and its heat maps.
    let truth_run = runs.iter().find(|r| r.data.ao_truth.is_some());
    let mut methods: Vec<AoMethod> = Vec::new();
    for r in runs {
        for m in r.methods() {
            if !methods.contains(&m) {
                methods.push(m);
            }
        }
    }
    for m in methods {
        let mut figs = Vec::new();
        if let Some(tr) = truth_run {
            let t = tr.data.ao_truth.as_ref().expect("found with a truth");
            figs.push(Figure {
                image: tr.image(&t.image, Reduce::Mean)?,
                caption: "reference: ray-traced truth".into(),
                id: None,
                toggle: None,
            });
            figs.push(Figure {
                image: tr.image(&t.onscreen_image, Reduce::Mean)?,
                caption: "reference: on-screen truth (occluders inside the view frustum)".into(),
                id: None,
                toggle: None,
            });
        }
        let mut gl4_id = None;
        if let Some(a) = base.ao(crate::profile::REFERENCE, m) {
            let id = next_id();
            figs.push(Figure {
                image: base.image(&a.images[0], Reduce::Mean)?,
                caption: gl4_caption(&format!("{m} AO")),
                id: Some(id.clone()),
                toggle: None,
            });
            gl4_id = Some(id);
            if let Some(v) = &a.vs_truth {
                figs.push(heat_figure(base, v, "gl4 against the truth")?);
            }
        }
        for (r, kind) in runs
            .iter()
            .flat_map(|r| r.compared().into_iter().map(move |k| (r, k)))
        {
            let Some(w) = r.profile(kind) else { continue };
            let Some(a) = w.ao_of(m) else { continue };
            figs.push(Figure {
                image: r.image(&a.images[0], Reduce::Mean)?,
                caption: format!("{} {m} AO", w.label()),
                id: None,
                toggle: gl4_id.clone(),
            });
            if let Some(v) = &a.vs_gl4 {
                figs.push(heat_figure(r, v, &format!("{} against gl4", w.label()))?);
            }
            if let Some(v) = &a.vs_truth {
                figs.push(heat_figure(
                    r,
                    v,
                    &format!("{} against the truth", w.label()),
                )?);
            }
        }
        s += &figure_row(&format!("AO: {m} (blurred, the composite's input)"), &figs);
        // The composite of this method.
        let mut figs = Vec::new();
        let mut gl4_id = None;
        if let Some(rel) = base
            .ao(crate::profile::REFERENCE, m)
            .and_then(|a| a.composite())
        {
            let id = next_id();
            figs.push(Figure {
                image: base.image(rel, Reduce::Mean)?,
                caption: gl4_caption(&format!("composite with {m}")),
                id: Some(id.clone()),
                toggle: None,
            });
            gl4_id = Some(id);
        }
        for (r, kind) in runs
            .iter()
            .flat_map(|r| r.compared().into_iter().map(move |k| (r, k)))
        {
            if let (Some(w), Some(rel)) =
                (r.profile(kind), r.ao(kind, m).and_then(|a| a.composite()))
            {
                figs.push(Figure {
                    image: r.image(rel, Reduce::Mean)?,
                    caption: format!("{} composite with {m}", w.label()),
                    id: None,
                    toggle: gl4_id.clone(),
                });
            }
        }
        s += &figure_row(&format!("Composite with {m}"), &figs);
    }
    Ok(s)
}

fn heat_figure(r: &Run, v: &MetricData, what: &str) -> Result<Figure> {
    Ok(Figure {
        image: r.image(&v.heat_map, Reduce::Max)?,
        caption: format!(
            "FLIP map, {what}: mean {} (black = 0, yellow = 1)",
            num(v.metrics.flip_mean, 4)
        ),
        id: None,
        toggle: None,
    })
}

/// From runs: per profile, AO time against the error against the truth, a point per method;
/// from sweeps: per profile and tier, a point per configuration, the sweep's Pareto front.
fn error_plots(index: usize, scene: &Scene) -> String {
    let mut s = String::new();
    let many = scene.runs.len() > 1;
    let mut series = Vec::new();
    for r in &scene.runs {
        for p in &r.data.profiles {
            let pts: Vec<(f64, f64, AoMethod)> =
                p.ao.iter()
                    .filter_map(|a| {
                        Some((
                            a.ao_median_ms?,
                            a.vs_truth.as_ref()?.metrics.flip_mean?,
                            a.method,
                        ))
                    })
                    .collect();
            if pts.is_empty() {
                continue;
            }
            let front =
                crate::measure::pareto::front(&pts.iter().map(|p| (p.0, p.1)).collect::<Vec<_>>());
            series.push(Series {
                name: if many {
                    format!("{} ({})", p.label(), r.label)
                } else {
                    p.label()
                },
                points: pts
                    .iter()
                    .zip(front)
                    .map(|(&(x, y, m), front)| Point {
                        x,
                        y,
                        label: m.to_string(),
                        front,
                    })
                    .collect(),
            });
        }
    }
    if !series.is_empty() {
        s += &svg::scatter(
            &format!("plot-{index}-methods"),
            "AO methods: error against the truth against AO time (one point per method)",
            "AO time (linearize + method + blur + composite), ms, this machine",
            "FLIP mean against the ray-traced truth",
            &series,
        );
    } else if scene.runs.iter().any(|r| !r.methods().is_empty()) {
        s += &para(&format!(
            "No ground truth in this run, so no error against time: `portloss run --scene {}` \
             without --no-truth traces it (cached for the next run), or `portloss sweep --ao \
             METHOD --scene {}` sweeps a method's quality settings against it.",
            scene.name, scene.name
        ));
    } else {
        s += &para(&format!(
            "This scene runs no AO, so there is no error against time to plot: `portloss run \
             --scene {} --ao ssao,hbao,hbao+` adds the three methods.",
            scene.name
        ));
    }
    for (k, sw) in scene.sweeps.iter().enumerate() {
        let mut groups: Vec<(String, Vec<Point>)> = Vec::new();
        for row in &sw.data.rows {
            let (Some(x), Some(y)) = (row.ao_time_ms, row.mae_vs_truth_onscreen) else {
                continue;
            };
            let label = row.label();
            let point = Point {
                x,
                y,
                label: row.params.clone(),
                front: row.pareto,
            };
            match groups.iter_mut().find(|g| g.0 == label) {
                Some(g) => g.1.push(point),
                None => groups.push((label, vec![point])),
            }
        }
        if groups.is_empty() {
            s += &para(&format!(
                "sweep {}: no rows against the truth (swept with --no-truth)",
                sw.label
            ));
            continue;
        }
        let series: Vec<Series> = groups
            .into_iter()
            .map(|(name, points)| Series { name, points })
            .collect();
        s += &svg::scatter(
            &format!("plot-{index}-sweep-{k}"),
            &format!(
                "sweep {}: {} settings, error against the on-screen truth against AO time",
                sw.label, sw.data.method
            ),
            "AO time, ms (median), this machine",
            "MAE of occlusion against the on-screen truth",
            &series,
        );
    }
    s
}

/// One bar per profile (and run) for each pass of each section.
fn time_bars(index: usize, runs: &[Run]) -> String {
    let many = runs.len() > 1;
    let mut keys: Vec<(Section, PassId)> = Vec::new();
    for r in runs {
        for section in r.sections() {
            for pass in r.passes(section) {
                if !keys.contains(&(section, pass)) {
                    keys.push((section, pass));
                }
            }
        }
    }
    // Only the passes some profile timed (gl4's hardware tessellation runs inside geometry).
    let timed = |&(section, pass): &(Section, PassId)| {
        runs.iter()
            .flat_map(|r| &r.data.profiles)
            .any(|p| median(Some(p), section, pass).is_some())
    };
    keys.retain(timed);
    let series: Vec<(String, Vec<Option<f64>>)> = runs
        .iter()
        .flat_map(|r| r.data.profiles.iter().map(move |p| (r, p)))
        .map(|(r, p)| {
            let name = if many {
                format!("{} ({})", p.label(), r.label)
            } else {
                p.label()
            };
            let values = keys
                .iter()
                .map(|&(section, pass)| median(Some(p), section, pass))
                .collect();
            (name, values)
        })
        .collect();
    let categories: Vec<String> = keys
        .iter()
        .map(|&(section, pass)| match section {
            Some(m) if pass != PassId::from(m) => format!("{pass} ({m})"),
            _ => pass.to_string(),
        })
        .collect();
    if categories.is_empty() {
        return para("No pass times in the records.");
    }
    svg::bars(
        &format!("plot-{index}-times"),
        "Median time per pass (this machine's driver: compare profiles, not absolutes)",
        "ms",
        &categories,
        &series,
    )
}

/// The changes each web profile's fallbacks make, from their records' kinds and causes.
fn port_changes(runs: &[Run]) -> String {
    let changes: Vec<model::RunChanges> = runs
        .iter()
        .map(|r| {
            let profiles: Vec<ProfileRecords> = r
                .compared()
                .into_iter()
                .filter_map(|kind| {
                    let p = r.profile(kind)?;
                    Some(ProfileRecords {
                        profile: kind,
                        tier: p.tier_name().unwrap_or("—"),
                        sections: r
                            .sections()
                            .into_iter()
                            .map(|s| (s, records(p, s)))
                            .collect(),
                    })
                })
                .collect();
            model::port_changes(&profiles)
        })
        .collect();
    let webgpu = runs
        .iter()
        .any(|r| r.profile(ProfileKind::Webgpu).is_some());
    views::changes::html(&changes, webgpu)
}

/// Contexts, driver, clock, frames, tiers and what the times mean on this machine.
fn machine_section(inputs: &[Input]) -> String {
    let mut s = String::from("<section id=\"machine\">\n<h2>The machine</h2>\n");
    let runs: Vec<(&str, &RunData)> = inputs
        .iter()
        .filter_map(|i| match &i.record {
            Record::Run(r) => Some((i.label.as_str(), &**r)),
            Record::Sweep(_) | Record::Stiff(_) => None,
        })
        .collect();
    let mut t = Table::new(
        "contexts",
        &[
            "run",
            "profile",
            "GL context (driver)",
            "tier",
            "extensions the run enabled",
        ],
    );
    let mut llvmpipe = false;
    let mut tiers: Vec<&Tier> = Vec::new();
    for (label, r) in &runs {
        for p in &r.profiles {
            llvmpipe |= p.context.to_lowercase().contains("llvmpipe");
            if let Some(tier) = &p.tier {
                if !tiers.iter().any(|t| t.name == tier.name) {
                    tiers.push(tier);
                }
            }
            t.row(vec![
                (*label).into(),
                p.profile.name().into(),
                p.context.as_str().into(),
                p.tier
                    .as_ref()
                    .map_or("—".to_string(), |t| t.name.clone())
                    .into(),
                if p.extensions_enabled.is_empty() {
                    "none".to_string()
                } else {
                    p.extensions_enabled.join(", ")
                }
                .into(),
            ]);
        }
    }
    if !t.is_empty() {
        s += &t.html();
    }
    let mut clocks = Table::new(
        "clocks",
        &[
            "record",
            "portloss",
            "clock",
            "frames (warm-up + measured)",
            "statistic",
        ],
    );
    for i in inputs {
        let (version, timing) = match &i.record {
            Record::Run(r) => (&r.portloss_version, &r.timing),
            Record::Sweep(sw) => (&sw.portloss_version, &sw.timing),
            // Times nothing: one frame a row, judged, not timed.
            Record::Stiff(_) => continue,
        };
        clocks.row(vec![
            i.label.as_str().into(),
            version.as_str().into(),
            timing.clock.as_str().into(),
            format!("{} + {}", timing.warmup_frames, timing.measured_frames).into(),
            timing.statistic.as_str().into(),
        ]);
    }
    s += &clocks.html();
    let mut notes = Vec::new();
    if llvmpipe {
        notes.push(
            "The GL driver is Mesa's llvmpipe: it rasterizes on the CPU, so times are \
             CPU-rasterizer times. Read the ratios between profiles, not the absolutes; a GPU \
             gives other absolutes, and its ratios may differ too. On Mesa 22.3's llvmpipe a \
             texelFetch costs more than a texture2D at a texel centre (gl4's blur, 18 texel \
             reads a pixel, measured ~18 % slower than with texture()), so a gl4 pass can time \
             slower than its webgl1 port: the driver's cost, not a WebGL gain."
                .to_string(),
        );
    }
    notes.push(
        "Every time on this page is this machine's driver's, measured with the clock named \
         above; image differences come from what the profiles compute and do not depend on \
         the driver's speed."
            .to_string(),
    );
    for tier in &tiers {
        let fp16 = [Precision::Highp, Precision::Mediump, Precision::Lowp]
            .iter()
            .any(|&p| tier.precision.fragment.float_model(p) == Some(FloatModel::Fp16));
        if fp16 {
            notes.push(format!(
                "Tier {}: its fp16 fragment precision is emulated by rounding every value in \
                 the shaders (the driver computes at fp32), so its webgl1 shader times on this \
                 machine measure the emulation, not a WebGL cost; its images are what fp16 \
                 hardware computes.",
                tier.name
            ));
        }
    }
    s += &list(&notes);
    if !tiers.is_empty() {
        s += "<h3>Tiers</h3>\n";
        s += &tier_table(&tiers).html();
    }
    for (label, r) in &runs {
        let Some(truth) = &r.ao_truth else { continue };
        let _ = writeln!(s, "<h3>Ground truth of run {}</h3>", esc(label));
        s += &para(&format!("Traced on {}.", truth.gbuffer));
        if let Some(w) = &truth.cache_warning {
            s += &para(&format!("cache: {w}"));
        }
        let mut t = Table::new("truth", &["figure", "value"]);
        for (k, v) in &truth.summary {
            let text = match v {
                serde_json::Value::String(s) => s.clone(),
                serde_json::Value::Number(x) if !x.is_u64() && !x.is_i64() => {
                    let x = x.as_f64().unwrap_or(f64::NAN);
                    num(Some(x), if x.abs() >= 100.0 { 0 } else { 4 })
                }
                other => other.to_string(),
            };
            t.row(vec![k.as_str().into(), text.into()]);
        }
        s += &t.html();
    }
    s += "</section>\n";
    s
}

/// A row of the tier table: its label and how a tier's cell reads.
type TierRow<'a> = (&'a str, &'a dyn Fn(&Tier) -> String);

fn tier_table(tiers: &[&Tier]) -> Table {
    let mut header = vec!["".to_string()];
    header.extend(tiers.iter().map(|t| t.name.clone()));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = Table::new("tiers", &header);
    let formats = |stage: &StagePrecision| {
        [Precision::Highp, Precision::Mediump, Precision::Lowp]
            .iter()
            .map(|&p| {
                let f = stage.float(p);
                match stage.float_model(p) {
                    Some(m) => format!("{f} {}", m.name()),
                    None => "none".into(),
                }
            })
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let rows: [TierRow; 8] = [
        ("texture units (fragment / combined / vertex)", &|t| {
            format!(
                "{} / {} / {}",
                t.max_texture_image_units,
                t.max_combined_texture_image_units,
                t.max_vertex_texture_image_units
            )
        }),
        ("uniform vectors (fragment / vertex)", &|t| {
            format!(
                "{} / {}",
                t.max_fragment_uniform_vectors, t.max_vertex_uniform_vectors
            )
        }),
        ("varying vectors / vertex attributes", &|t| {
            format!("{} / {}", t.max_varying_vectors, t.max_vertex_attribs)
        }),
        ("texture / renderbuffer size", &|t| {
            format!("{} / {}", t.max_texture_size, t.max_renderbuffer_size)
        }),
        ("draw buffers", &|t| t.max_draw_buffers.to_string()),
        ("vertex float highp / mediump / lowp (computed at)", &|t| {
            formats(&t.precision.vertex)
        }),
        (
            "fragment float highp / mediump / lowp (computed at)",
            &|t| formats(&t.precision.fragment),
        ),
        ("extensions", &|t| {
            if t.extensions.is_empty() {
                "none".into()
            } else {
                t.extensions
                    .iter()
                    .map(|e| e.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        }),
    ];
    for (label, cell) in rows {
        let mut cells: Vec<Cell> = vec![label.into()];
        cells.extend(tiers.iter().map(|t| Cell::from(cell(t))));
        t.row(cells);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_per_profile_cell_names_each_text_once_with_its_profiles() {
        use ProfileKind::{Webgl1, Webgl2, Webgpu};
        let text = |k: ProfileKind| match k {
            Webgl1 => "texture2D".to_string(),
            Webgl2 | Webgpu => "none: as on gl4".to_string(),
            _ => String::new(),
        };
        assert_eq!(
            per_profile(&[Webgl1, Webgl2, Webgpu], text),
            "webgl1: texture2D; webgl2, webgpu: none: as on gl4"
        );
        assert_eq!(per_profile(&[Webgl2], text), "none: as on gl4");
        // A profile with nothing to say is left out, not shown as "webgl2: ".
        let forced = |k: ProfileKind| match k {
            Webgl1 => "no texelFetch".to_string(),
            _ => String::new(),
        };
        assert_eq!(
            per_profile(&[Webgl1, Webgl2, Webgpu], forced),
            "webgl1: no texelFetch"
        );
        assert_eq!(per_profile(&[Webgl2, Webgpu], forced), "");
    }

    #[test]
    fn the_style_shows_figures_as_wide_as_the_images_are_embedded_for() {
        assert!(STYLE.contains(&format!("figure{{margin:0;width:{FIGURE_WIDTH}px}}")));
    }
}
