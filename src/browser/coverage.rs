//! Coverage apart from shading in `browser-check`: which pixels the browser and the emulator
//! cover with different surfaces (from the geometry pass's G-buffers of the traced frame,
//! [`crate::measure::coverage`]) and which pixels of every later pass such a pixel reaches
//! (each pass's [`Footprint`], with the settings the trace gave it: its uniforms and the
//! `#define`s of its shaders).

use crate::measure::coverage::{self, Mask, Surface};
use crate::passes::ao::footprint::Footprint;
use crate::passes::geometry::unpack_depth;
use crate::scene::PassId;
use crate::webgl1::trace::{Call, TraceFile};
use anyhow::{anyhow, bail, Context, Result};
use std::collections::HashMap;
use std::path::Path;

/// What the programs a mark's pass used were given: uniform values by name (the last set before
/// the mark) and the `#define NAME VALUE` lines of their shaders.
#[derive(Debug, Default)]
pub struct PassSettings {
    uniforms: HashMap<String, Vec<f64>>,
    defines: HashMap<String, String>,
}

impl PassSettings {
    fn uniform(&self, name: &str) -> Result<&[f64]> {
        self.uniforms
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| anyhow!("its programs were given no {name}"))
    }

    /// A float uniform's value (the first component).
    pub fn uniform_f32(&self, name: &str) -> Result<f32> {
        Ok(self.uniform(name)?[0] as f32)
    }

    fn define(&self, name: &str) -> Result<u32> {
        let v = self
            .defines
            .get(name)
            .ok_or_else(|| anyhow!("its shaders define no {name}"))?;
        v.parse()
            .map_err(|_| anyhow!("its shaders define {name} as {v:?}, not a count"))
    }
}

/// The settings of every mark, in the order of [`TraceFile::marks`].
pub fn pass_settings(trace_dir: &Path, trace: &TraceFile) -> Result<Vec<PassSettings>> {
    let mut sources: HashMap<u32, String> = HashMap::new();
    let mut attached: HashMap<u32, Vec<u32>> = HashMap::new();
    let mut locations: HashMap<u32, (u32, String)> = HashMap::new();
    let mut values: HashMap<(u32, String), Vec<f64>> = HashMap::new();
    let mut used: Vec<u32> = Vec::new();
    let mut out = Vec::new();
    for e in &trace.calls {
        let mut set = |location: &Option<u32>, v: &[f64]| {
            if let Some(key) = location.and_then(|l| locations.get(&l)) {
                values.insert(key.clone(), v.to_vec());
            }
        };
        match &e.call {
            Call::ShaderSource { shader, source, .. } => {
                let path = trace_dir.join(&source.file);
                let text = std::fs::read_to_string(&path)
                    .with_context(|| format!("cannot read {}", path.display()))?;
                sources.insert(*shader, text);
            }
            Call::AttachShader { program, shader } => {
                attached.entry(*program).or_default().push(*shader)
            }
            Call::GetUniformLocation { program, name, ret } => {
                locations.insert(*ret, (*program, name.clone()));
            }
            Call::Uniform1f { location, value } => set(location, &[*value]),
            Call::Uniform4f { location, value } => set(location, value),
            Call::UseProgram { program: Some(p) } if !used.contains(p) => used.push(*p),
            Call::PassEnd { .. } => {
                let mut s = PassSettings::default();
                for p in used.drain(..) {
                    for ((program, name), v) in &values {
                        if *program == p {
                            s.uniforms.insert(name.clone(), v.clone());
                        }
                    }
                    for shader in attached.get(&p).into_iter().flatten() {
                        for line in sources.get(shader).into_iter().flat_map(|t| t.lines()) {
                            let mut words = line.split_whitespace();
                            if let (Some("#define"), Some(name), Some(value)) =
                                (words.next(), words.next(), words.next())
                            {
                                s.defines.insert(name.to_string(), value.to_string());
                            }
                        }
                    }
                }
                out.push(s);
            }
            _ => {}
        }
    }
    Ok(out)
}

/// The footprint of `pass`, from its settings; `i` is its mark's call index (for errors).
pub fn footprint(pass: PassId, settings: &PassSettings, i: usize) -> Result<Footprint> {
    let f = |v: f64| v as f32;
    let found = match pass {
        PassId::Geometry
        | PassId::LinearizeDepth
        | PassId::Composite
        | PassId::Shade
        | PassId::Tessellate => Ok(Footprint::Pixel),
        PassId::Ssao => settings.uniform("uProjInfo").and_then(|p| {
            let radius = settings.uniform("uParams")?[0];
            let p: [f64; 4] = p
                .try_into()
                .map_err(|_| anyhow!("uProjInfo is not a vec4"))?;
            Ok(Footprint::Ssao {
                proj_info: p.map(f),
                radius: f(radius),
            })
        }),
        PassId::Hbao | PassId::HbaoPlus => settings.uniform("uRadiusToScreen").and_then(|r| {
            Ok(Footprint::Horizon {
                radius_to_screen: f(r[0]),
                steps: settings.define("STEPS")?,
                cell: if pass == PassId::Hbao { 1 } else { 4 },
            })
        }),
        PassId::Blur => settings
            .define("BLUR_RADIUS")
            .map(|radius| Footprint::Blur { radius }),
    };
    found.with_context(|| format!("the trace's {pass} pass at call {i}: no footprint"))
}

/// The pixels of the traced frame that the emulator (`reference`) and the browser cover with
/// different surfaces, from the geometry mark's read-backs (RGBA values as
/// [`super::compare::decode`] gives them): the float G-buffer (output 0), or the RGBA8 one
/// (normals in output 0, depth/`far` packed in output 1). Also the emulator's linear depth.
pub fn surfaces_differ(
    width: u32,
    height: u32,
    reference: &[&[f32]],
    browser: &[&[f32]],
    float: bool,
    far: f32,
) -> Result<(Mask, Vec<f32>)> {
    let surfaces = |outputs: &[&[f32]]| -> Result<Vec<Surface>> {
        Ok(match outputs {
            [g] if float => g
                .chunks_exact(4)
                .map(|p| Surface {
                    normal: [p[0], p[1], p[2]],
                    depth: p[3],
                })
                .collect(),
            [n, d] if !float => n
                .chunks_exact(4)
                .zip(d.chunks_exact(4))
                .map(|(n, d)| {
                    if n[3] > 0.5 {
                        Surface {
                            normal: [n[0] * 2.0 - 1.0, n[1] * 2.0 - 1.0, n[2] * 2.0 - 1.0],
                            depth: unpack_depth([d[0], d[1], d[2], d[3]]) * far,
                        }
                    } else {
                        Surface {
                            normal: [0.0; 3],
                            depth: 0.0,
                        }
                    }
                })
                .collect(),
            _ => bail!(
                "the geometry mark has {} outputs, not the {} of its G-buffer",
                outputs.len(),
                if float { 1 } else { 2 }
            ),
        })
    };
    let precision = if float {
        coverage::FLOAT_GBUFFER
    } else {
        coverage::PACKED_GBUFFER
    };
    let (a, b) = (surfaces(reference)?, surfaces(browser)?);
    let mask = coverage::surfaces_differ(width, height, &a, &b, precision)?;
    Ok((mask, a.iter().map(|s| s.depth).collect()))
}
