//! The WGSL PN compute pass (wgsl/pn_compute.wgsl) against the CPU PN module at the same
//! barycentrics: through naga's GLSL output on the gl4 context, and in Chromium's WebGPU.

use glam::Vec3;
use portloss::passes::tess_vs::lattice_coords;
use portloss::passes::tessellate::patch_mesh;
use portloss::pn::{PnBasis, PnPatch};
use portloss::rig::{Rig, Under};
use portloss::scene::Scene;

/// The issue's bound on positions, as a share of the bounding-box diagonal, and the normals'
/// bound the vertex-shader lattice's test uses. Measured here: see the test's printed line.
const POSITION_REL: f64 = 1e-6;
const NORMAL_DEG: f64 = 1e-3;

#[test]
fn the_wgsl_compute_pn_agrees_with_the_cpu_pn_module() {
    let mesh = Scene::builtin("blob").unwrap().load_mesh().unwrap().mesh;
    let pm = patch_mesh(&mesh);
    let (lo, hi) = mesh.bounds();
    let diag = (hi - lo).as_dvec3().length();
    let patches: Vec<([Vec3; 3], [Vec3; 3])> = pm
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| t[k] as usize);
            (
                [pm.positions[a], pm.positions[b], pm.positions[c]],
                [pm.normals[a], pm.normals[b], pm.normals[c]],
            )
        })
        .collect();
    let mut rig = Rig::open_one(Under::Gl4).unwrap();
    let gpu = rig.gl4().unwrap();
    for level in [0, 1, 3] {
        let coords = lattice_coords(level);
        let cap = portloss::passes::tess_compute::evaluate(gpu, &patches, &coords).unwrap();
        assert_eq!(cap.positions.len(), patches.len() * coords.len());
        let (mut pos_max, mut deg_max, mut identical) = (0f64, 0f64, 0usize);
        for (t, (p, n)) in patches.iter().enumerate() {
            let patch = PnPatch::new(*p, *n);
            for (id, w) in coords.iter().enumerate() {
                let (cp, cn) = patch.eval_basis(&PnBasis::new(w.x, w.y, w.z));
                let s = t * coords.len() + id;
                let (gp, gn) = (cap.positions[s], cap.normals[s]);
                pos_max = pos_max.max((gp.as_dvec3() - cp.as_dvec3()).length() / diag);
                let cos = gn
                    .as_dvec3()
                    .normalize_or_zero()
                    .dot(cn.as_dvec3().normalize_or_zero());
                deg_max = deg_max.max(cos.clamp(-1.0, 1.0).acos().to_degrees());
                identical += usize::from(gp == cp && gn == cn);
            }
        }
        println!(
            "L{level}: {} points, positions up to {pos_max:.3e} of the diagonal, normals up to \
             {deg_max:.3e} deg, {identical} bit-identical",
            cap.positions.len()
        );
        assert!(
            pos_max <= POSITION_REL,
            "L{level}: positions differ by {pos_max:e}"
        );
        assert!(
            deg_max <= NORMAL_DEG,
            "L{level}: normals differ by {deg_max:e} deg"
        );
    }
}

#[test]
fn the_pn_compute_pass_is_valid_webgpu_wgsl() {
    let m = portloss::webgpu::wgsl::check_source(
        portloss::passes::tess_compute::LABEL,
        portloss::passes::tess_compute::SOURCE,
    )
    .unwrap();
    assert_eq!(m.entry_points, ["compute main"]);
    let glsl = portloss::passes::tess_compute::glsl().unwrap();
    assert!(glsl.starts_with("#version 430 core"), "{glsl}");
    assert!(glsl.contains("layout(std430, binding = 2)"), "{glsl}");
}

/// The page: run `DATA.code` as a WebGPU compute pass over `DATA.corners` and `DATA.lattice`,
/// compare what it wrote with `DATA.expected` (the CPU PN module's, as f32) and log the figures.
const PAGE_SCRIPT: &str = r#"
(async () => {
  const r = {};
  try {
    const adapter = await navigator.gpu.requestAdapter();
    r.adapter = adapter.info ? `${adapter.info.vendor} ${adapter.info.architecture}` : 'no info';
    const device = await adapter.requestDevice();
    const module = device.createShaderModule({code: DATA.code});
    r.messages = (await module.getCompilationInfo()).messages
      .map(m => `${m.type} ${m.lineNum}:${m.linePos} ${m.message}`);
    const storage = data => {
      const b = device.createBuffer({size: data.byteLength, usage: GPUBufferUsage.STORAGE,
        mappedAtCreation: true});
      new Float32Array(b.getMappedRange()).set(data);
      b.unmap();
      return b;
    };
    const expected = new Float32Array(DATA.expected);
    const bytes = expected.byteLength;
    const out = device.createBuffer({size: bytes,
      usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC});
    const read = device.createBuffer({size: bytes,
      usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST});
    const pipeline = device.createComputePipeline({layout: 'auto',
      compute: {module, entryPoint: 'main'}});
    const group = device.createBindGroup({layout: pipeline.getBindGroupLayout(0), entries: [
      {binding: 0, resource: {buffer: storage(new Float32Array(DATA.corners))}},
      {binding: 1, resource: {buffer: storage(new Float32Array(DATA.lattice))}},
      {binding: 2, resource: {buffer: out}}]});
    const enc = device.createCommandEncoder();
    const pass = enc.beginComputePass();
    pass.setPipeline(pipeline);
    pass.setBindGroup(0, group);
    pass.dispatchWorkgroups(Math.ceil(expected.length / 6 / 64));
    pass.end();
    enc.copyBufferToBuffer(out, 0, read, 0, bytes);
    device.queue.submit([enc.finish()]);
    await read.mapAsync(GPUMapMode.READ);
    const got = new Float32Array(read.getMappedRange());
    let posMax = 0, degMax = 0, identical = 0;
    for (let i = 0; i < expected.length; i += 6) {
      const d = [0, 1, 2].map(k => got[i + k] - expected[i + k]);
      posMax = Math.max(posMax, Math.hypot(...d) / DATA.diagonal);
      const a = [3, 4, 5].map(k => got[i + k]), b = [3, 4, 5].map(k => expected[i + k]);
      const cos = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (Math.hypot(...a) * Math.hypot(...b));
      degMax = Math.max(degMax, Math.acos(Math.min(1, Math.max(-1, cos))) * 180 / Math.PI);
      if ([0, 1, 2, 3, 4, 5].every(k => got[i + k] === expected[i + k])) identical++;
    }
    Object.assign(r, {points: expected.length / 6, pos_max_rel: posMax, normal_max_deg: degMax,
      identical});
  } catch (e) { r.error = String(e); }
  console.log('PORTLOSS_RESULT ' + JSON.stringify(r));
})();
"#;

/// The same pass in Chromium's WebGPU (Tint, on SwiftShader's Vulkan), headless: a browser's own
/// WGSL compiler and runtime, against the CPU PN module. Measured here (Chromium 156, blob L3):
/// every one of the 44 100 points bit-identical to the CPU's (the angle reads 2e-6° only from
/// the f64 arithmetic of the check).
#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn the_wgsl_compute_pn_in_chromiums_webgpu_agrees_with_the_cpu_pn_module() {
    let mesh = Scene::builtin("blob").unwrap().load_mesh().unwrap().mesh;
    let pm = patch_mesh(&mesh);
    let (lo, hi) = mesh.bounds();
    let diagonal = (hi - lo).as_dvec3().length();
    let coords = lattice_coords(3);
    let (mut corners, mut expected) = (Vec::new(), Vec::new());
    for t in pm.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| t[k] as usize);
        let p = [pm.positions[a], pm.positions[b], pm.positions[c]];
        let n = [pm.normals[a], pm.normals[b], pm.normals[c]];
        corners.extend(p.iter().chain(&n).flat_map(|v| v.to_array()));
        let patch = PnPatch::new(p, n);
        for w in &coords {
            let (pos, nor) = patch.eval_basis(&PnBasis::new(w.x, w.y, w.z));
            expected.extend(pos.to_array().into_iter().chain(nor.to_array()));
        }
    }
    let data = serde_json::json!({
        "code": portloss::passes::tess_compute::SOURCE,
        "corners": corners,
        "lattice": coords.iter().flat_map(|v| v.to_array()).collect::<Vec<f32>>(),
        "expected": expected,
        "diagonal": diagonal,
    });
    let result = in_chromiums_webgpu(&format!("const DATA = {data};\n{PAGE_SCRIPT}"));
    println!("Chromium WebGPU, blob L3: {result}");
    assert!(result.get("error").is_none(), "{result}");
    assert_eq!(result["messages"], serde_json::json!([]), "{result}");
    assert_eq!(
        result["points"],
        (pm.indices.len() / 3 * coords.len()) as u64
    );
    assert!(
        result["pos_max_rel"].as_f64().unwrap() <= POSITION_REL,
        "{result}"
    );
    assert!(
        result["normal_max_deg"].as_f64().unwrap() <= NORMAL_DEG,
        "{result}"
    );
}

/// The flags that start Chromium's WebGPU headless here: SwiftShader's Vulkan adapter.
const WEBGPU_FLAGS: [&str; 3] = [
    "--enable-unsafe-webgpu",
    "--use-webgpu-adapter=swiftshader",
    "--enable-unsafe-swiftshader",
];

/// What `script` logged in headless Chromium with WebGPU on SwiftShader.
pub(crate) fn in_chromiums_webgpu(script: &str) -> serde_json::Value {
    use crate::support::browser_page::{script_result, COMPARE_JS};
    script_result(&format!("{COMPARE_JS}\n{script}"), &WEBGPU_FLAGS)
}

/// The page for [`every_wgsl_pass_compiles_in_chromiums_webgpu`]: each module through
/// `createShaderModule` (its compilation messages), then each pass's render pipeline (vertex and
/// fragment module, the pass's target formats) through `createRenderPipelineAsync`, which makes
/// Tint and SwiftShader compile the stages; every validation error is logged.
const PIPELINES_SCRIPT: &str = r#"
(async () => {
  const r = {modules: 0, pipelines: 0, errors: []};
  try {
    const adapter = await navigator.gpu.requestAdapter();
    const device = await adapter.requestDevice();
    const modules = {};
    for (const [label, code] of Object.entries(DATA.modules)) {
      device.pushErrorScope('validation');
      const m = device.createShaderModule({label, code});
      for (const msg of (await m.getCompilationInfo()).messages) {
        r.errors.push(`${label}:${msg.lineNum}:${msg.linePos}: ${msg.type}: ${msg.message}`);
      }
      const e = await device.popErrorScope();
      if (e) r.errors.push(`${label}: ${e.message}`);
      modules[label] = m;
      r.modules++;
    }
    for (const p of DATA.pipelines) {
      device.pushErrorScope('validation');
      try {
        await device.createRenderPipelineAsync({layout: 'auto',
          vertex: {module: modules[p.vertex], entryPoint: 'vs_main', buffers: p.buffers},
          fragment: {module: modules[p.fragment], entryPoint: 'fs_main',
            targets: p.targets.map(format => ({format}))},
          depthStencil: p.depth ? {format: 'depth24plus', depthWriteEnabled: true,
            depthCompare: 'less'} : undefined});
        r.pipelines++;
      } catch (e) { r.errors.push(`${p.vertex} + ${p.fragment}: ${e.message}`); }
      const e = await device.popErrorScope();
      if (e) r.errors.push(`${p.vertex} + ${p.fragment}: ${e.message}`);
    }
  } catch (e) { r.errors.push(String(e)); }
  console.log('PORTLOSS_RESULT ' + JSON.stringify(r));
})();
"#;

/// Every WGSL entry file, as portloss expands it, is a module Chromium's WebGPU (Tint) accepts,
/// and every pass's pipeline (its two modules, its target formats, at the overrides' defaults)
/// is created without a validation error: the passes are WebGPU's, not only naga's. Measured
/// here (Chromium 156, SwiftShader): 14 modules, 13 pipelines, no message.
#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn every_wgsl_pass_compiles_in_chromiums_webgpu() {
    let modules = crate::support::entry_sources(portloss::profile::ProfileKind::Webgpu);
    let mesh_buffers = serde_json::json!([{"arrayStride": 24, "attributes": [
        {"shaderLocation": 0, "offset": 0, "format": "float32x3"},
        {"shaderLocation": 1, "offset": 12, "format": "float32x3"}]}]);
    let fullscreen = |fragment: &str, targets: &[&str]| {
        serde_json::json!({"vertex": "fullscreen.vert", "fragment": fragment, "buffers": [],
            "targets": targets, "depth": false})
    };
    let r32 = ["r32float"];
    let pipelines = serde_json::json!([
        {"vertex": "geometry.vert", "fragment": "geometry.frag", "buffers": mesh_buffers,
         "targets": ["rgba32float"], "depth": true},
        fullscreen("shade.frag", &["rgba8unorm"]),
        fullscreen("linearize.frag", &r32),
        fullscreen("ssao.frag", &r32),
        fullscreen("hbao.frag", &r32),
        fullscreen("hbao_deinterleave.frag", &["r32float"; 8]),
        fullscreen("hbao_layer.frag", &r32),
        fullscreen("hbao_reinterleave.frag", &r32),
        fullscreen("blur.frag", &r32),
        fullscreen("composite.frag", &["rgba8unorm"]),
        fullscreen("slice_ids.frag", &r32),
        fullscreen("slice_check.frag", &r32),
        fullscreen("composite.frag", &["rgba8unorm"]),
    ]);
    let data = serde_json::json!({"modules": modules, "pipelines": pipelines});
    let result = in_chromiums_webgpu(&format!("const DATA = {data};\n{PIPELINES_SCRIPT}"));
    println!("Chromium WebGPU, the WGSL passes: {result}");
    assert_eq!(result["errors"], serde_json::json!([]), "{result}");
    assert_eq!(result["modules"], 14, "{result}");
    assert_eq!(result["pipelines"], 13, "{result}");
}

/// `tess --profile webgpu`: rows from the compute pass, the lattice's triangles, the computed
/// points within the issue's 1e-6 of the diagonal of the CPU PN module.
#[test]
fn tess_gives_webgpu_rows_from_the_compute_pass() {
    let rows = crate::support::tess_blob_rows("webgpu");
    let row = &rows[0];
    assert_eq!(row["profile"], "webgpu", "{rows}");
    assert_eq!(row["tier"], "default");
    assert_eq!(row["mode"], "compute (WGSL, storage buffer)");
    // 980 patches, 16 triangles each at L2.
    assert_eq!(row["triangles"], 980 * 16);
    assert!(
        row["agree_pos_max_rel"].as_f64().unwrap() < POSITION_REL,
        "{row}"
    );
    assert!(
        row["agree_normal_max_deg"].as_f64().unwrap() < NORMAL_DEG,
        "{row}"
    );
}

/// The webgpu backend refuses what the tier's limits do not allow, naming the limit and the
/// rule, and a run stops with that message and a non-zero exit.
#[test]
fn the_webgpu_backend_refuses_past_its_tiers_limits_with_the_rule() {
    let dir = tempfile::tempdir().unwrap();
    let default = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tiers/webgpu/default.toml"),
    )
    .unwrap();
    let tier = |name: &str, field: &str, value: u32| {
        let text: String = default
            .lines()
            .map(|l| match l.split_once(" = ") {
                Some(("name", _)) => format!("name = \"{name}\""),
                Some((k, _)) if k == field => format!("{k} = {value}"),
                _ => l.to_string(),
            })
            .collect::<Vec<_>>()
            .join("\n");
        let path = dir.path().join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        path
    };
    for (path, ao, expected) in [
        (
            tier("four", "max_color_attachments", 4),
            "hbao+",
            "maxColorAttachments is 4",
        ),
        (
            tier("narrow", "max_color_attachment_bytes_per_sample", 16),
            "hbao+",
            "maxColorAttachmentBytesPerSample is 16",
        ),
        (
            tier("small", "max_texture_dimension_2d", 256),
            "ssao",
            "maxTextureDimension2D 256",
        ),
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_portloss"))
            .args([
                "run",
                "--profile",
                "webgpu",
                "--scene",
                "hall",
                "--size",
                "320x180",
            ])
            .args(["--ao", ao, "--no-truth", "--frames", "1", "--warmup", "0"])
            .arg("--webgpu-tier")
            .arg(&path)
            .arg("--out")
            .arg(dir.path().join("out"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{}: {stderr}", path.display());
        assert!(stderr.contains(expected), "{stderr}");
        assert!(stderr.contains("webgpu-limit"), "{stderr}");
    }
}

/// A pass constant no stage declares is refused with WebGPU's rule; the default tier runs.
#[test]
fn a_pass_constant_no_wgsl_stage_declares_is_refused() {
    let mut rig = Rig::open_one(Under::Webgpu(
        portloss::webgpu::tier::WebgpuTier::default_tier(),
    ))
    .unwrap();
    let gpu = rig.gpu();
    let ok = gpu
        .program_with_defines(
            "fullscreen.vert",
            "ssao.frag",
            &[],
            &[("SAMPLES", "8".to_string())],
        )
        .unwrap();
    gpu.delete_program(ok);
    let e = gpu
        .program_with_defines(
            "fullscreen.vert",
            "ssao.frag",
            &[],
            &[("SAMPLE_COUNT", "8".to_string())],
        )
        .unwrap_err();
    let text = format!("{e:#}");
    assert!(text.contains("declares `override SAMPLE_COUNT`"), "{text}");
    assert!(text.contains("WebGPU § 10.1.2"), "{text}");
}

/// `portloss check` on a WGSL entry file expands its `#include`s from its folder, and an error
/// in the included library names that file and its line, with the rule.
#[test]
fn check_names_the_library_file_and_line_of_a_wgsl_error() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("lib.wgsl"),
        "fn f() -> f32 {\n    return 1.0 +;\n}\n",
    )
    .unwrap();
    let entry = dir.path().join("entry.frag.wgsl");
    std::fs::write(
        &entry,
        "#include \"lib.wgsl\"\n@fragment fn fs_main() -> @location(0) vec4f {\n    return vec4f(f());\n}\n",
    )
    .unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_portloss"))
        .arg("check")
        .arg(&entry)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    let lib = dir.path().join("lib.wgsl");
    assert!(
        stdout.contains(&format!("line 2 of {}", lib.display())),
        "{stdout}"
    );
    assert!(stdout.contains("[rule: WGSL grammar"), "{stdout}");
}

/// What the AO pages below share: a device (validation errors caught), a command encoder, a
/// full-screen r32float pipeline from fullscreen.vert and a fragment source, a render pass of
/// one draw, and the read-back of the `DATA.width` × `DATA.height` r32float target `draw`
/// returns, compared with `DATA.expected`; the result (or the error) is logged.
const AO_PAGE_JS: &str = r#"
const T = GPUTextureUsage;
async function aoPage(draw) {
  const r = {};
  try {
    const adapter = await navigator.gpu.requestAdapter();
    const device = await adapter.requestDevice();
    device.pushErrorScope('validation');
    const [w, h] = [DATA.width, DATA.height];
    const enc = device.createCommandEncoder();
    const vertex = {module: device.createShaderModule({code: DATA.vertex}), entryPoint: 'vs_main'};
    const gpu = {
      device,
      pipeline: (code, targets, constants) => device.createRenderPipeline({layout: 'auto',
        vertex, fragment: {module: device.createShaderModule({code}), entryPoint: 'fs_main',
          constants, targets: Array(targets).fill({format: 'r32float'})}}),
      // One pass drawing the full-screen triangle into `views`, group 1 = `entries` by binding.
      draw: (p, views, entries) => {
        const pass = enc.beginRenderPass({colorAttachments: views.map(view => ({view,
          loadOp: 'clear', storeOp: 'store', clearValue: [0, 0, 0, 0]}))});
        pass.setPipeline(p);
        pass.setBindGroup(0, device.createBindGroup({layout: p.getBindGroupLayout(0),
          entries: []}));
        pass.setBindGroup(1, device.createBindGroup({layout: p.getBindGroupLayout(1),
          entries: entries.map((resource, binding) => ({binding, resource}))}));
        pass.draw(3);
        pass.end();
      },
      uniforms: floats => {
        const b = device.createBuffer({size: floats.length * 4,
          usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST});
        device.queue.writeBuffer(b, 0, new Float32Array(floats));
        return {buffer: b};
      },
      texture: (width, height, format, channels, data) => {
        const t = device.createTexture({size: [width, height], format,
          usage: T.TEXTURE_BINDING | T.COPY_DST});
        device.queue.writeTexture({texture: t}, new Float32Array(data),
          {bytesPerRow: width * channels * 4}, [width, height]);
        return t;
      },
      target: () => device.createTexture({size: [w, h], format: 'r32float',
        usage: T.RENDER_ATTACHMENT | T.COPY_SRC}),
    };
    const target = draw(gpu);
    const read = device.createBuffer({size: w * h * 4,
      usage: GPUBufferUsage.MAP_READ | GPUBufferUsage.COPY_DST});
    enc.copyTextureToBuffer({texture: target}, {buffer: read, bytesPerRow: w * 4}, [w, h]);
    device.queue.submit([enc.finish()]);
    await read.mapAsync(GPUMapMode.READ);
    Object.assign(r, compareAo(new Float32Array(read.getMappedRange()), DATA.expected, 1));
    const e = await device.popErrorScope();
    if (e) r.error = e.message;
  } catch (e) { r.error = String(e); }
  console.log('PORTLOSS_RESULT ' + JSON.stringify(r));
}
"#;

/// The page for [`the_wgsl_ao_passes_in_chromiums_webgpu_give_portloss_webgpu_images`]: one
/// full-screen pass (`DATA.fragment`, `DATA.constants` as pipeline constants) drawn into an
/// r32float target from the inputs portloss's webgpu rig gave it (`DATA.textures` at their
/// bindings of group 1, `DATA.uniforms` its uniform buffer at binding 0).
const PASS_SCRIPT: &str = r#"
aoPage(gpu => {
  const entries = [gpu.uniforms(DATA.uniforms)];
  for (const t of DATA.textures)
    entries[t.binding] = gpu.texture(t.width, t.height, t.format, t.channels, t.data).createView();
  const target = gpu.target();
  gpu.draw(gpu.pipeline(DATA.fragment, 1, DATA.constants), [target.createView()], entries);
  return target;
});
"#;

/// The raw AO image of a real browser's WebGPU against portloss's webgpu profile: the same WGSL
/// and the same inputs, Tint on SwiftShader against naga's GLSL on llvmpipe. Measured here
/// (Chromium 156, hall at 320x180, the default parameters): SSAO all 57 600 pixels equal to the
/// bit; HBAO 34 389 pixels differ, by 2.6e-5 on average: 20 by more than 1e-3, 5 by more than
/// 0.01, the largest by 0.30 (its cos, sin and atan2 round differently on the two, within
/// WGSL's error bounds, and a sample at the angle bias flips). The bounds:
/// [`crate::support::browser_page::assert_browser_ao_agrees`].
#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn the_wgsl_ao_passes_in_chromiums_webgpu_give_portloss_webgpu_images() {
    use portloss::passes::ao::hbao::horizon_defines;
    use portloss::profile::ProfileKind;
    use portloss::render::shaders;
    use portloss::scene::AoMethod;
    let case = crate::support::ao::BrowserAo::hall();
    let ((w, h), params, tables, view) = (case.size, &case.params, &case.tables, &case.view);
    let source = |file| shaders::load(ProfileKind::Webgpu, file, &[]).unwrap().text;
    let table = |binding: u32, (tw, th, data): (u32, u32, Vec<f32>)| {
        serde_json::json!({"binding": binding, "width": tw, "height": th,
            "format": "rgba32float", "channels": 4, "data": data})
    };
    for method in [AoMethod::Ssao, AoMethod::Hbao] {
        let run = case.run(
            &Under::Webgpu(portloss::webgpu::tier::WebgpuTier::default_tier()),
            method,
        );
        // Rows top-down, as WebGPU stores them.
        let depth = serde_json::json!({"binding": 1, "width": w, "height": h,
            "format": "r32float", "channels": 1, "data": run.depth});
        let size_proj = view.size.iter().chain(&view.proj_info).copied();
        let (fragment, textures, uniforms, constants): (_, _, Vec<f32>, serde_json::Value) =
            match method {
                AoMethod::Ssao => {
                    // The G-buffer texel: view normal, linear depth.
                    let gbuffer: Vec<f32> = run
                        .gbuffer
                        .normals
                        .iter()
                        .zip(&run.gbuffer.depth)
                        .flat_map(|(n, d)| [n.x, n.y, n.z, *d])
                        .collect();
                    let gbuffer = serde_json::json!({"binding": 2, "width": w, "height": h,
                        "format": "rgba32float", "channels": 4, "data": gbuffer});
                    (
                        "ssao.frag",
                        vec![
                            depth,
                            gbuffer,
                            table(3, tables.kernel_f32()),
                            table(4, tables.noise_f32()),
                        ],
                        size_proj
                            .chain([params.radius, params.ssao_bias_px, params.intensity])
                            .chain([view.far])
                            .collect(),
                        serde_json::json!({"SAMPLES": params.ssao_samples}),
                    )
                }
                _ => (
                    "hbao.frag",
                    vec![depth, table(2, tables.jitter_f32())],
                    size_proj
                        .chain([params.radius, params.bias, params.intensity, view.far])
                        .chain([view.radius_to_screen, 0.0, 0.0, 0.0])
                        .collect(),
                    horizon_defines(params, false)
                        .iter()
                        .map(|(k, v)| (k.to_string(), v.parse::<f64>().unwrap().into()))
                        .collect::<serde_json::Map<_, _>>()
                        .into(),
                ),
            };
        let data = serde_json::json!({
            "width": w, "height": h, "textures": textures, "uniforms": uniforms,
            "constants": constants, "vertex": source("fullscreen.vert"),
            "fragment": source(fragment), "expected": run.unblurred,
        });
        let result = in_chromiums_webgpu(&format!(
            "const DATA = {data};\n{AO_PAGE_JS}\n{PASS_SCRIPT}"
        ));
        println!("Chromium WebGPU vs portloss webgpu, raw {method}, hall {w}x{h}: {result}");
        crate::support::browser_page::assert_browser_ao_agrees(method, &result, w * h);
    }
}

/// HBAO+ as portloss's webgpu profile runs it, in Chromium's WebGPU: the depth deinterleaved
/// into a 16-layer r32float array by two render passes of 8 attachments (one layer view each),
/// AO on each slice into a layer of a second array (16 passes, one uniform buffer each: the
/// slice's jitter and offset), the reinterleave into a full-resolution r32float target. The
/// uniform buffers come laid out as WGSL lays out each pass's struct (vec4f at 16 bytes).
const HBAO_PLUS_SCRIPT: &str = r#"
aoPage(gpu => {
  const [w, h, qw, qh] = [DATA.width, DATA.height, DATA.quarter[0], DATA.quarter[1]];
  const depth = gpu.texture(w, h, 'r32float', 1, DATA.depth).createView();
  const array = () => gpu.device.createTexture({size: [qw, qh, 16], format: 'r32float',
    usage: T.RENDER_ATTACHMENT | T.TEXTURE_BINDING});
  const [slices, results] = [array(), array()];
  const layer = (t, k) => t.createView({dimension: '2d', baseArrayLayer: k, arrayLayerCount: 1});
  const de = gpu.pipeline(DATA.deinterleave, 8, {});
  for (const first of [0, 8]) {
    const views = [...Array(8).keys()].map(i => layer(slices, first + i));
    gpu.draw(de, views, [gpu.uniforms(DATA.deinterleave_uniforms[first / 8]), depth]);
  }
  const ao = gpu.pipeline(DATA.layer, 1, DATA.layer_constants);
  const sliceArray = slices.createView({dimension: '2d-array'});
  DATA.layer_uniforms.forEach((u, k) =>
    gpu.draw(ao, [layer(results, k)], [gpu.uniforms(u), sliceArray, depth]));
  const target = gpu.target();
  gpu.draw(gpu.pipeline(DATA.reinterleave, 1, {}), [target.createView()],
    [gpu.uniforms(DATA.reinterleave_uniforms), results.createView({dimension: '2d-array'})]);
  return target;
});
"#;

/// portloss webgpu's HBAO+ against Chromium's WebGPU running the same three WGSL passes on the
/// same depth: the texture-array path (`texture_2d_array`, `textureLoad`, render passes into
/// layer views) as a WebGPU page runs it. Measured here (Chromium 156, SwiftShader; hall at
/// 320x180, the defaults): 34 010 of 57 600 pixels differ, by 1.8e-5 on average, 5 by more
/// than 1e-3, 2 by more than 0.01, the largest by 0.11 (as HBAO's: the transcendentals' last
/// bits). The bounds:
/// [`crate::support::browser_page::assert_browser_ao_agrees`].
#[test]
#[cfg_attr(
    portloss_no_chromium,
    ignore = "Chromium is not installed: bash scripts/setup.sh installs it"
)]
fn hbao_plus_in_chromiums_webgpu_gives_portloss_webgpus_image() {
    use portloss::passes::ao::hbao::horizon_defines;
    use portloss::passes::ao::hbao_plus::{slice_offset, SLICES};
    use portloss::profile::ProfileKind;
    use portloss::render::shaders;
    use portloss::scene::AoMethod;
    let case = crate::support::ao::BrowserAo::hall();
    let ((w, h), params, tables, view) = (case.size, &case.params, &case.tables, &case.view);
    let (qw, qh) = (w.div_ceil(4), h.div_ceil(4));
    let run = case.run(
        &Under::Webgpu(portloss::webgpu::tier::WebgpuTier::default_tier()),
        AoMethod::HbaoPlus,
    );
    let quarter = [qw as f32, qh as f32, 1.0 / qw as f32, 1.0 / qh as f32];
    let params4 = [params.radius, params.bias, params.intensity, view.far];
    // Each pass's FragmentUniforms as WGSL lays it out: a scalar before a vec4f takes 16 bytes.
    let pad = |x: f32| [x, 0.0, 0.0, 0.0];
    let deinterleave: Vec<Vec<f32>> = [0.0, 8.0]
        .iter()
        .map(|&first| [view.size, pad(first)].concat())
        .collect();
    let layers: Vec<Vec<f32>> = (0..SLICES)
        .map(|k| {
            let j = tables.hbao_jitter[k as usize];
            let (ox, oy) = slice_offset(k);
            [
                pad(k as f32),
                view.size,
                quarter,
                view.proj_info,
                params4,
                pad(view.radius_to_screen),
                [j[0], j[1], j[2], 0.0],
                [ox as f32, oy as f32, 0.0, 0.0],
            ]
            .concat()
        })
        .collect();
    let reinterleave = [quarter, pad(0.0), view.size].concat();
    let constants: serde_json::Map<String, serde_json::Value> = horizon_defines(params, true)
        .iter()
        .map(|(k, v)| (k.to_string(), v.parse::<f64>().unwrap().into()))
        .collect();
    let source = |file| shaders::load(ProfileKind::Webgpu, file, &[]).unwrap().text;
    let data = serde_json::json!({
        "width": w, "height": h, "quarter": [qw, qh],
        // Rows top-down, as WebGPU stores them (and portloss reads them back).
        "depth": run.depth, "expected": run.unblurred,
        "vertex": source("fullscreen.vert"),
        "deinterleave": source("hbao_deinterleave.frag"),
        "layer": source("hbao_layer.frag"),
        "reinterleave": source("hbao_reinterleave.frag"),
        "deinterleave_uniforms": deinterleave, "layer_uniforms": layers,
        "reinterleave_uniforms": reinterleave, "layer_constants": constants,
    });
    let result = in_chromiums_webgpu(&format!(
        "const DATA = {data};\n{AO_PAGE_JS}\n{HBAO_PLUS_SCRIPT}"
    ));
    println!("Chromium WebGPU vs portloss webgpu, raw hbao+, hall {w}x{h}: {result}");
    crate::support::browser_page::assert_browser_ao_agrees(AoMethod::HbaoPlus, &result, w * h);
}
