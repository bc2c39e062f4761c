//! A WGSL stage made ready for the gl4 context: validated by naga with WebGPU's baseline, its
//! `override`s set to the pass's constants (WebGPU's pipeline-overridable constants, what a page
//! passes as `GPUProgrammableStage.constants`), translated by naga's GLSL back end to GLSL 4.30,
//! and what the backend needs to bind it: its uniform buffers (one `var<uniform>` a bind group,
//! the struct's members by name and offset) and its textures (WGSL name → the GLSL sampler naga
//! made of it).
//!
//! naga writes WebGPU's coordinate conventions into the GLSL (`ADJUST_COORDINATE_SPACE`: clip y
//! negated and clip depth [0, w] mapped to GL's [−w, w] in vertex stages), so a WGSL pass renders
//! as WebGPU would: texture row 0 is the image's top, `@builtin(position)` counts y down from it.
//! The backend reads images back and uploads data textures with their rows reversed, so that its
//! callers see GL's bottom-up rows as from the other backends.

use anyhow::{anyhow, bail, Result};
use naga::back::glsl;

use super::wgsl::validated_expanded;
use crate::shaders::{ShaderSource, Uniform};

/// A uniform buffer's member: its name, byte offset and type.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    pub name: String,
    pub offset: u32,
    pub ty: MemberType,
}

/// The member types a pass can set ([`Uniform`]'s kinds), with WGSL's uniform layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MemberType {
    I32,
    F32,
    Vec2,
    Vec3,
    Vec4,
    /// mat3x3f: three columns, each padded to 16 bytes.
    Mat3,
    Mat4,
}

impl MemberType {
    fn wgsl(self) -> &'static str {
        match self {
            MemberType::I32 => "i32",
            MemberType::F32 => "f32",
            MemberType::Vec2 => "vec2f",
            MemberType::Vec3 => "vec3f",
            MemberType::Vec4 => "vec4f",
            MemberType::Mat3 => "mat3x3f",
            MemberType::Mat4 => "mat4x4f",
        }
    }

    /// `value` in this member's layout, or None when the kinds differ.
    pub fn bytes(self, value: Uniform) -> Option<Vec<u8>> {
        let floats = |v: &[f32]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        Some(match (self, value) {
            (MemberType::I32, Uniform::Int(v)) => v.to_le_bytes().to_vec(),
            (MemberType::F32, Uniform::Float(v)) => v.to_le_bytes().to_vec(),
            (MemberType::Vec2, Uniform::Vec2(v)) => floats(&v),
            (MemberType::Vec3, Uniform::Vec3(v)) => floats(&v),
            (MemberType::Vec4, Uniform::Vec4(v)) => floats(&v),
            (MemberType::Mat3, Uniform::Mat3(m)) => {
                let mut padded = Vec::with_capacity(48);
                for column in m.chunks(3) {
                    padded.extend(floats(column));
                    padded.extend(0f32.to_le_bytes());
                }
                padded
            }
            (MemberType::Mat4, Uniform::Mat4(m)) => floats(&m),
            _ => return None,
        })
    }
}

/// The name of a [`Uniform`]'s kind, for errors.
pub fn uniform_kind(value: &Uniform) -> &'static str {
    match value {
        Uniform::Int(_) => "an int",
        Uniform::Float(_) => "a float",
        Uniform::Vec2(_) => "a vec2",
        Uniform::Vec3(_) => "a vec3",
        Uniform::Vec4(_) => "a vec4",
        Uniform::Mat3(_) => "a mat3",
        Uniform::Mat4(_) => "a mat4",
    }
}

/// One `var<uniform>` of a stage: its bind group (the GL uniform-buffer binding it gets), its
/// size and its members.
#[derive(Debug, Clone, PartialEq)]
pub struct UniformBuffer {
    pub wgsl_name: String,
    pub group: u32,
    pub size: u32,
    pub members: Vec<Member>,
}

/// A translated stage.
#[derive(Debug, Clone)]
pub struct StageGlsl {
    /// naga's GLSL, labelled `LABEL (naga GLSL)`.
    pub source: ShaderSource,
    pub uniform_buffers: Vec<UniformBuffer>,
    /// (WGSL texture name, GLSL sampler name).
    pub textures: Vec<(String, String)>,
    /// Bind groups the stage uses (for the tier's limits).
    pub groups: Vec<u32>,
    /// The constants it declares as overrides and got.
    pub constants: Vec<String>,
}

/// The most textures a stage binds: its `@binding` numbers are GL texture units.
const MAX_TEXTURE_BINDING: u32 = 16;

/// Validate `wgsl` (an expanded entry file), set its overrides from those of `constants` it
/// declares (the caller checks that every constant is some stage's: [`StageGlsl::constants`]),
/// and translate its entry point `entry` of `stage` to GLSL 4.30.
pub fn translate(
    wgsl: &ShaderSource,
    stage: naga::ShaderStage,
    entry: &str,
    constants: &[(&str, String)],
) -> Result<StageGlsl> {
    let label = &wgsl.label;
    let (module, info) = validated_expanded(wgsl).map_err(|e| anyhow!("{e}"))?;
    let mut pipeline_constants = naga::back::PipelineConstants::default();
    let mut applied = Vec::new();
    for (name, value) in constants {
        let declared = module
            .overrides
            .iter()
            .any(|(_, o)| o.name.as_deref() == Some(*name));
        if !declared {
            continue;
        }
        let number: f64 = value.parse().map_err(|_| {
            anyhow!("{label}: constant {name} = {value}: a pipeline constant is a number")
        })?;
        pipeline_constants.insert(name.to_string(), number);
        applied.push(name.to_string());
    }
    let (module, info) = naga::back::pipeline_constants::process_overrides(
        &module,
        &info,
        Some((stage, entry)),
        &pipeline_constants,
    )
    .map_err(|e| anyhow!("{label}: the pipeline constants: {e}"))?;

    let mut binding_map = glsl::BindingMap::default();
    let mut uniform_buffers = Vec::new();
    let mut groups = Vec::new();
    for (_, global) in module.global_variables.iter() {
        let Some(binding) = global.binding else {
            continue;
        };
        let name = global.name.clone().unwrap_or_default();
        if !groups.contains(&binding.group) {
            groups.push(binding.group);
        }
        match global.space {
            naga::AddressSpace::Uniform => {
                if uniform_buffers
                    .iter()
                    .any(|u: &UniformBuffer| u.group == binding.group)
                {
                    bail!(
                        "{label}: `{name}` is a second uniform buffer in @group({}): portloss's \
                         WGSL passes hold a stage's uniforms in one struct a group",
                        binding.group
                    );
                }
                binding_map.insert(binding, binding.group as u8);
                uniform_buffers.push(uniform_buffer(&module, &name, binding.group, global.ty)?);
            }
            naga::AddressSpace::Handle => {
                if binding.binding >= MAX_TEXTURE_BINDING {
                    bail!(
                        "{label}: texture `{name}` at @binding({}): the texture bindings are GL \
                         texture units, below {MAX_TEXTURE_BINDING}",
                        binding.binding
                    );
                }
                binding_map.insert(binding, binding.binding as u8);
            }
            _ => {
                binding_map.insert(binding, binding.binding as u8);
            }
        }
    }

    let options = glsl::Options {
        version: glsl::Version::Desktop(430),
        writer_flags: glsl::WriterFlags::ADJUST_COORDINATE_SPACE,
        binding_map,
        zero_initialize_workgroup_memory: true,
    };
    let pipeline = glsl::PipelineOptions {
        shader_stage: stage,
        entry_point: entry.into(),
        multiview: None,
    };
    let mut text = String::new();
    let reflection = glsl::Writer::new(
        &mut text,
        &module,
        &info,
        &options,
        &pipeline,
        naga::proc::BoundsCheckPolicies::default(),
    )
    .and_then(|mut w| w.write())
    .map_err(|e| anyhow!("{label}: naga's GLSL back end: {e}"))?;
    let mut textures: Vec<(String, String)> = reflection
        .texture_mapping
        .iter()
        .map(|(glsl_name, mapping)| {
            let wgsl_name = module.global_variables[mapping.texture]
                .name
                .clone()
                .unwrap_or_default();
            (wgsl_name, glsl_name.clone())
        })
        .collect();
    textures.sort();
    let source = ShaderSource::expand(&format!("{label} (naga GLSL)"), &text, &|_, _| None)?;
    Ok(StageGlsl {
        source,
        uniform_buffers,
        textures,
        groups,
        constants: applied,
    })
}

/// The layout of a `var<uniform>` of struct type `ty`.
fn uniform_buffer(
    module: &naga::Module,
    name: &str,
    group: u32,
    ty: naga::Handle<naga::Type>,
) -> Result<UniformBuffer> {
    let naga::TypeInner::Struct { members, span } = &module.types[ty].inner else {
        bail!("uniform `{name}`: portloss's WGSL passes hold their uniforms in a struct");
    };
    let members = members
        .iter()
        .map(|m| {
            let member = m.name.clone().unwrap_or_default();
            let ty = member_type(&module.types[m.ty].inner).ok_or_else(|| {
                anyhow!(
                    "uniform `{name}.{member}`: a type the passes cannot set (i32, f32, vec2f, \
                     vec3f, vec4f, mat3x3f, mat4x4f)"
                )
            })?;
            Ok(Member {
                name: member,
                offset: m.offset,
                ty,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(UniformBuffer {
        wgsl_name: name.to_string(),
        group,
        size: *span,
        members,
    })
}

fn member_type(inner: &naga::TypeInner) -> Option<MemberType> {
    use naga::{ScalarKind, TypeInner, VectorSize};
    let f32_scalar = |s: &naga::Scalar| s.kind == ScalarKind::Float && s.width == 4;
    match inner {
        TypeInner::Scalar(s) if s.kind == ScalarKind::Sint && s.width == 4 => Some(MemberType::I32),
        TypeInner::Scalar(s) if f32_scalar(s) => Some(MemberType::F32),
        TypeInner::Vector { size, scalar } if f32_scalar(scalar) => Some(match size {
            VectorSize::Bi => MemberType::Vec2,
            VectorSize::Tri => MemberType::Vec3,
            VectorSize::Quad => MemberType::Vec4,
        }),
        TypeInner::Matrix {
            columns: VectorSize::Tri,
            rows: VectorSize::Tri,
            scalar,
        } if f32_scalar(scalar) => Some(MemberType::Mat3),
        TypeInner::Matrix {
            columns: VectorSize::Quad,
            rows: VectorSize::Quad,
            scalar,
        } if f32_scalar(scalar) => Some(MemberType::Mat4),
        _ => None,
    }
}

/// What a linked WGSL program binds: every stage's uniform buffers (with their CPU copies) and
/// textures.
#[derive(Debug, Clone)]
pub struct Bindings {
    pub buffers: Vec<UniformBuffer>,
    /// The buffers' contents, uploaded before a draw when changed.
    pub data: Vec<Vec<u8>>,
    pub dirty: Vec<bool>,
    pub textures: Vec<(String, String)>,
}

impl Bindings {
    pub fn of(stages: &[&StageGlsl]) -> Result<Bindings> {
        let mut buffers: Vec<UniformBuffer> = Vec::new();
        let mut textures = Vec::new();
        for s in stages {
            for b in &s.uniform_buffers {
                if buffers.iter().any(|o| o.group == b.group) {
                    bail!(
                        "uniform buffer `{}` in @group({}): another stage of the program uses \
                         that group (vertex stages use @group(0), fragment stages @group(1))",
                        b.wgsl_name,
                        b.group
                    );
                }
                buffers.push(b.clone());
            }
            textures.extend(s.textures.iter().cloned());
        }
        Ok(Bindings {
            data: buffers.iter().map(|b| vec![0; b.size as usize]).collect(),
            dirty: vec![true; buffers.len()],
            buffers,
            textures,
        })
    }

    /// Set `name` as a pass's `set_uniform` does: a texture's unit (the GLSL sampler's name is
    /// returned, for `glUniform1i`), or every uniform-buffer member of that name (a name in
    /// both stages is one uniform, as in GLSL). An error when no stage declares it or when the
    /// kinds differ.
    pub fn set(&mut self, name: &str, value: Uniform) -> Result<Option<&str>> {
        if let Some((_, glsl_name)) = self.textures.iter().find(|(w, _)| w == name) {
            if !matches!(value, Uniform::Int(_)) {
                bail!(
                    "`{name}` is a texture in the WGSL, the pass set {}",
                    uniform_kind(&value)
                );
            }
            return Ok(Some(glsl_name));
        }
        let mut found = false;
        for (b, buffer) in self.buffers.iter().enumerate() {
            for member in buffer.members.iter().filter(|m| m.name == name) {
                let bytes = member.ty.bytes(value).ok_or_else(|| {
                    anyhow!(
                        "uniform `{name}` is {} in the WGSL, the pass set {}",
                        member.ty.wgsl(),
                        uniform_kind(&value)
                    )
                })?;
                let at = member.offset as usize;
                self.data[b][at..at + bytes.len()].copy_from_slice(&bytes);
                self.dirty[b] = true;
                found = true;
            }
        }
        if !found {
            bail!("uniform `{name}` is not declared in the program's WGSL");
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::ProfileKind;
    use crate::shaders;

    fn stage_of(file: &str) -> (naga::ShaderStage, &'static str) {
        if file.ends_with(".vert") {
            (naga::ShaderStage::Vertex, "vs_main")
        } else {
            (naga::ShaderStage::Fragment, "fs_main")
        }
    }

    #[test]
    fn every_wgsl_entry_validates_and_translates_to_glsl_430() {
        let mut n = 0;
        let webgpu = ProfileKind::Webgpu;
        for (file, label) in shaders::entries(webgpu) {
            let source = shaders::load(webgpu, file, &[]).unwrap();
            let (stage, entry) = stage_of(file);
            let glsl =
                translate(&source, stage, entry, &[]).unwrap_or_else(|e| panic!("{label}: {e:#}"));
            assert!(glsl.source.text.starts_with("#version 430 core"), "{label}");
            // The convention the backend relies on: vertex uniforms in group 0, fragment ones
            // in group 1, one struct a group.
            let want = if stage == naga::ShaderStage::Vertex {
                0
            } else {
                1
            };
            for b in &glsl.uniform_buffers {
                assert_eq!(b.group, want, "{label}: {}", b.wgsl_name);
            }
            n += 1;
        }
        assert_eq!(n, 14);
    }

    #[test]
    fn a_pass_constant_sets_the_override_and_a_uniform_of_the_wrong_kind_is_refused() {
        let source = shaders::load(ProfileKind::Webgpu, "ssao.frag", &[]).unwrap();
        let (stage, entry) = stage_of("ssao.frag");
        let s = translate(&source, stage, entry, &[("SAMPLES", "32".into())]).unwrap();
        assert_eq!(s.constants, ["SAMPLES"]);
        // Not declared here: left for the other stage (the program checks it is someone's).
        let other = translate(&source, stage, entry, &[("NOPE", "1".into())]).unwrap();
        assert!(other.constants.is_empty());
        let names: Vec<&str> = s.textures.iter().map(|(w, _)| w.as_str()).collect();
        assert_eq!(names, ["uDepth", "uKernel", "uNoise", "uNormals"]);
        let mut b = Bindings::of(&[&s]).unwrap();
        assert!(b.set("uSize", Uniform::Vec4([1.0; 4])).unwrap().is_none());
        assert!(b.set("uDepth", Uniform::Int(0)).unwrap().is_some());
        let e = b.set("uSize", Uniform::Float(1.0)).unwrap_err();
        assert!(
            format!("{e}").contains("is vec4f in the WGSL, the pass set a float"),
            "{e}"
        );
        let e = b.set("uNope", Uniform::Float(1.0)).unwrap_err();
        assert!(format!("{e}").contains("not declared"), "{e}");
        let e = translate(&source, stage, entry, &[("SAMPLES", "many".into())]).unwrap_err();
        assert!(
            format!("{e}").contains("a pipeline constant is a number"),
            "{e}"
        );
    }

    #[test]
    fn a_mat3_member_is_written_with_its_columns_padded() {
        let bytes = MemberType::Mat3
            .bytes(Uniform::Mat3([1., 2., 3., 4., 5., 6., 7., 8., 9.]))
            .unwrap();
        let floats: Vec<f32> = bytes
            .chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(floats, [1., 2., 3., 0., 4., 5., 6., 0., 7., 8., 9., 0.]);
        assert!(MemberType::Vec3.bytes(Uniform::Vec4([0.0; 4])).is_none());
    }
}
