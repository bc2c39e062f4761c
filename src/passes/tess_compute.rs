//! PN tessellation as a WGSL compute pass (`wgsl/pn_compute.wgsl`): what a WebGPU port does
//! without tessellation stages. One invocation per (patch, lattice point) writes the position
//! and normal of the original PN patch there into a storage buffer (the vertex buffer a draw
//! would read).
//!
//! The WGSL is validated by naga with WebGPU's baseline ([`crate::webgpu::wgsl::validated`]) and run
//! through naga's GLSL back end (GLSL 4.30 compute, its three storage buffers at bindings 0-2) on
//! the gl4 context. This is naga's translation on this machine's driver, not a WebGPU runtime:
//! portloss does not build wgpu (Vulkan on lavapipe, or its GL back end, would be the other way
//! to run it), so what a browser's WebGPU adds (its bounds-check policies, its shader compiler)
//! is not in these figures.

use anyhow::{anyhow, bail, Context, Result};
use glam::Vec3;
use glow::HasContext;

use crate::render::native::NativeGpu;
use crate::render::webgpu_native::check_compute;
use crate::render::{Gpu, ShaderSource};
use crate::webgpu::tier::WebgpuTier;

/// The pass's source, embedded, and its label.
pub const SOURCE: &str = include_str!("../../wgsl/pn_compute.wgsl");
pub const LABEL: &str = "wgsl/pn_compute.wgsl";
/// `@workgroup_size` of its entry point.
const WORKGROUP: u32 = 64;
/// Floats of one patch's corners (p0 p1 p2 n0 n1 n2) and of one output (position, normal).
const CORNER_FLOATS: usize = 18;
const OUTPUT_FLOATS: usize = 6;

/// The WGSL translated by naga into GLSL 4.30 for its compute entry point `main` (its three
/// storage buffers at bindings 0-2), labelled `LABEL (naga GLSL)`.
fn compute_stage() -> Result<ShaderSource> {
    let source = ShaderSource::expand(LABEL, SOURCE, &|_, _| None)?;
    Ok(crate::webgpu::program::translate(&source, naga::ShaderStage::Compute, "main", &[])?.source)
}

/// [`compute_stage`]'s GLSL text.
pub fn glsl() -> Result<String> {
    Ok(compute_stage()?.text)
}

/// The patches of a patch mesh ([`crate::passes::tessellate::patch_mesh`]: one patch a
/// triangle, sanitized unit normals) as the pass takes them: corners and normals.
pub fn patches(patch_mesh: &crate::scene::Mesh) -> Vec<([Vec3; 3], [Vec3; 3])> {
    patch_mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| t[k] as usize);
            let (p, n) = (&patch_mesh.positions, &patch_mesh.normals);
            ([p[a], p[b], p[c]], [n[a], n[b], n[c]])
        })
        .collect()
}

/// The tessellated mesh of `mesh` at lattice level `level`, evaluated by the pass on `gpu`:
/// every patch's lattice points (in [`crate::tess::cpu::Lattice`] order, the barycentrics of
/// [`crate::passes::tess_vs::lattice_coords`]) and the lattice's triangles over them.
pub fn tessellated_mesh(
    gpu: &mut NativeGpu,
    mesh: &crate::scene::Mesh,
    level: u32,
) -> Result<crate::scene::Mesh> {
    let patches = patches(&crate::passes::tessellate::patch_mesh(mesh));
    let coords = crate::passes::tess_vs::lattice_coords(level);
    let capture = evaluate(gpu, &patches, &coords)?;
    let lattice = crate::tess::cpu::Lattice::new(level);
    let per = capture.points_per_patch as u32;
    let indices = (0..patches.len() as u32)
        .flat_map(|p| {
            lattice
                .triangles
                .iter()
                .flat_map(move |t| t.map(|id| p * per + id as u32))
        })
        .collect();
    Ok(crate::scene::Mesh {
        positions: capture.positions,
        normals: capture.normals,
        indices,
    })
}

/// What the pass wrote: slot `patch · points_per_patch + point`.
#[derive(Debug, Clone)]
pub struct ComputeCapture {
    pub points_per_patch: usize,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
}

/// Evaluate every patch (world corners, sanitized unit normals) at every barycentric of
/// `lattice` (u weighting corner 0) on the native backend `gpu`, and read the storage buffer
/// back. The dispatch is checked first against the WebGPU tier `gpu` runs under (the
/// specification's defaults on a gl4 backend), as a WebGPU device would refuse it, then against
/// this driver's own workgroup count.
pub fn evaluate(
    gpu: &mut NativeGpu,
    patches: &[([Vec3; 3], [Vec3; 3])],
    lattice: &[Vec3],
) -> Result<ComputeCapture> {
    let invocations = patches.len() * lattice.len();
    let groups = invocations.div_ceil(WORKGROUP as usize);
    let bytes = |floats: usize| (floats * 4) as u64;
    let storage = [
        bytes(patches.len() * CORNER_FLOATS),
        bytes(lattice.len() * 3),
        bytes(invocations * OUTPUT_FLOATS),
    ];
    let tier = gpu
        .webgpu_tier()
        .cloned()
        .unwrap_or_else(WebgpuTier::default_tier);
    check_compute(&tier, WORKGROUP, groups as u64, &storage).with_context(|| {
        format!(
            "{LABEL}: {invocations} invocations ({} patches × {} points)",
            patches.len(),
            lattice.len()
        )
    })?;
    let max_groups = unsafe {
        gpu.gl()
            .get_parameter_indexed_i32(glow::MAX_COMPUTE_WORK_GROUP_COUNT, 0)
    }
    .max(0) as usize;
    if groups > max_groups {
        bail!(
            "{LABEL}: {invocations} invocations need {groups} workgroups of {WORKGROUP}; this \
             driver's dispatch has 1..={max_groups}"
        );
    }
    let source = compute_stage()?;
    let program = gpu
        .link(&[(glow::COMPUTE_SHADER, &source)], &[], &[])
        .context("the PN compute pass")?;
    let corners: Vec<f32> = patches
        .iter()
        .flat_map(|(p, n)| p.iter().chain(n).flat_map(|v| v.to_array()))
        .collect();
    let coords: Vec<f32> = lattice.iter().flat_map(|v| v.to_array()).collect();
    debug_assert_eq!(corners.len(), patches.len() * CORNER_FLOATS);
    let mut out = vec![0f32; invocations * OUTPUT_FLOATS];
    let gl = gpu.gl();
    unsafe {
        let mut buffers = Vec::new();
        for data in [Some(&corners), Some(&coords), None] {
            let buffer = gl
                .create_buffer()
                .map_err(|e| anyhow!("glGenBuffers: {e}"))?;
            gl.bind_buffer(glow::SHADER_STORAGE_BUFFER, Some(buffer));
            match data {
                Some(v) => gl.buffer_data_u8_slice(
                    glow::SHADER_STORAGE_BUFFER,
                    &crate::render::f32_bytes(v),
                    glow::STATIC_DRAW,
                ),
                None => gl.buffer_data_size(
                    glow::SHADER_STORAGE_BUFFER,
                    (out.len() * 4) as i32,
                    glow::DYNAMIC_READ,
                ),
            }
            gl.bind_buffer_base(
                glow::SHADER_STORAGE_BUFFER,
                buffers.len() as u32,
                Some(buffer),
            );
            buffers.push(buffer);
        }
        gl.use_program(Some(program.raw));
        gl.dispatch_compute(groups as u32, 1, 1);
        gl.memory_barrier(glow::BUFFER_UPDATE_BARRIER_BIT);
        gl.bind_buffer(glow::SHADER_STORAGE_BUFFER, Some(buffers[2]));
        gl.get_buffer_sub_data(
            glow::SHADER_STORAGE_BUFFER,
            0,
            crate::webgl1::gate::bytemuck_f32(&mut out),
        );
        for (i, b) in buffers.into_iter().enumerate() {
            gl.bind_buffer_base(glow::SHADER_STORAGE_BUFFER, i as u32, None);
            gl.delete_buffer(b);
        }
    }
    gpu.delete_program(program);
    let error = unsafe { gpu.gl().get_error() };
    if error != glow::NO_ERROR {
        bail!("{LABEL}: the dispatch raised GL error 0x{error:04X}");
    }
    let at = |i: usize, k: usize| Vec3::from_slice(&out[OUTPUT_FLOATS * i + k..][..3]);
    Ok(ComputeCapture {
        points_per_patch: lattice.len(),
        positions: (0..invocations).map(|i| at(i, 0)).collect(),
        normals: (0..invocations).map(|i| at(i, 3)).collect(),
    })
}
