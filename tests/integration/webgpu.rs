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
        let cap = portloss::webgpu::pn::evaluate(gpu, &patches, &coords).unwrap();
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
        portloss::webgpu::pn::LABEL,
        portloss::webgpu::pn::SOURCE,
    )
    .unwrap();
    assert_eq!(m.entry_points, ["compute main"]);
    let glsl = portloss::webgpu::pn::glsl().unwrap();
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
    use std::io::{BufRead, BufReader};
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
        "code": portloss::webgpu::pn::SOURCE,
        "corners": corners,
        "lattice": coords.iter().flat_map(|v| v.to_array()).collect::<Vec<f32>>(),
        "expected": expected,
        "diagonal": diagonal,
    });
    let dir = tempfile::tempdir().unwrap();
    let page = dir.path().join("webgpu-pn.html");
    std::fs::write(
        &page,
        format!("<!doctype html><script>const DATA = {data};\n{PAGE_SCRIPT}</script>"),
    )
    .unwrap();
    let mut child = std::process::Command::new(portloss::browser::chromium::locate(None).unwrap())
        .args(portloss::browser::chromium::COMMON_FLAGS)
        .args([
            "--enable-unsafe-webgpu",
            "--use-webgpu-adapter=swiftshader",
            "--enable-unsafe-swiftshader",
        ])
        .arg(format!(
            "--user-data-dir={}",
            dir.path().join("profile").display()
        ))
        .arg(format!("file://{}", page.display()))
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    let mut log = Vec::new();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    let result = loop {
        let left = deadline.saturating_duration_since(std::time::Instant::now());
        match rx.recv_timeout(left) {
            Ok(line) => {
                if let Some(at) = line.find("PORTLOSS_RESULT ") {
                    let json = &line[at + 16..];
                    let json = &json[..json.rfind("\", source:").unwrap_or(json.len())];
                    break serde_json::from_str::<serde_json::Value>(json).unwrap();
                }
                log.push(line);
            }
            Err(_) => {
                child.kill().ok();
                panic!("no result from the page:\n{}", log.join("\n"));
            }
        }
    };
    child.kill().ok();
    child.wait().ok();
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
