//! A trace of what a WebGL profile sends to its driver, for replay in a real browser (`portloss
//! browser-check`, the page in `browser/`): webgl1's calls through the WebGL 1 gate, or webgl2's
//! calls from the native backend behind the WebGL 2 checks (`crate::render::recorded_gl`). One
//! format for both; `webgl` says which context the replay makes.
//!
//! The webgl1 gate hands every call it forwards to a [`Recorder`] (when one is on) as the WebGL
//! call a page would make: `create_program` becomes createShader / shaderSource (the source *before*
//! ANGLE, the exact string a page gives `shaderSource`) / compileShader / createProgram /
//! attachShader / bindAttribLocation / linkProgram; uploads keep their bytes; uniform locations
//! are asked for by the page's names. At the end of each pass the backend adds a mark
//! ([`Call::PassEnd`]) naming the pass and its outputs, with the emulator's own read-back of each
//! output stored beside the trace as the reference the browser's read-back is compared with.
//!
//! # The trace folder (format [`FORMAT`], version [`VERSION`])
//!
//! ```text
//! trace.json                 {"format", "version", "webgl", "portloss_version", "tier",
//!                             "fragment_precision_high", "frame", "context_attributes",
//!                             "calls": [{"i": 0, "fn": "getExtension", ...}, ...]}
//! blobs/CCCCCC.bin           bytes of the bufferData / texImage2D upload of call CCCCCC
//! shaders/SSSSSS-CCCCCC.vert the source of shader SSSSSS as call CCCCCC gave it to shaderSource
//!                            (.frag for fragment shaders)
//! reference/MMM-K.bin        the emulator's read-back of output K of mark MMM
//! ```
//!
//! `webgl` is `"webgl1"` (a `webgl` context: WebGL 1 calls and its extensions' calls) or
//! `"webgl2"` (a `webgl2` context: the WebGL 2 calls, `texStorage3D`, `framebufferTextureLayer`,
//! `drawBuffers`, `drawElementsInstanced`, ...; WebGL 1's extension calls are not WebGL 2 calls).
//! Every call is a JSON object with its index `i`, its WebGL name `fn` and its arguments under
//! their WebGL IDL names; enums are numbers (GL values), objects are ids (the driver's object
//! names: an id is reused after a delete, as names are), `null` is a null object. Objects are
//! made by `createBuffer` / `createTexture` / ... whose `ret` is the new id; shaders are numbered
//! in the order made, and a uniform location is the `ret` of `getUniformLocation` (each its own
//! id space). Floats are written as the exact
//! decimal of their f32 value. Data is `{"file": "blobs/...", "bytes": N}`. Read-backs are raw
//! RGBA rows bottom-up as `readPixels` returns them: one byte a channel (`type` 5121,
//! UNSIGNED_BYTE) or a little-endian f32 (`type` 5126, FLOAT).
//!
//! A mark is `{"fn": "passEnd", "pass", "section", "outputs": [...]}`: not a WebGL call, a point
//! where the replay reads back. A pass's outputs are the framebuffers it drew into that no later
//! draw of the same pass sampled (what it leaves for later passes), in the order it last drew
//! them; each output is `{"framebuffer", "width", "height", "type", "reference"}` and is read
//! from COLOR_ATTACHMENT0. `section` names the part of the frame the pass belongs to (the AO
//! method), `null` outside one.
//!
//! What is recorded: every call from the context's creation to the end of the first frame (a
//! warm-up frame at the default `--warmup`): the set-up calls (extensions, programs, targets,
//! uploads) and one whole frame. The frames after it repeat the same calls with the same data;
//! the trace stops there so that it is complete and small.

use super::gate::{Gate, GateResult};
use crate::profile::ProfileKind;
use crate::scene::PassId;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;

/// The `format` field of every trace.json.
pub const FORMAT: &str = "portloss-webgl-trace";
/// The version of the trace format; a reader refuses any other.
pub const VERSION: u32 = 2;
/// The format of the traces portloss wrote before webgl2's (version 1, webgl1 only): refused with
/// what to do.
const FORMAT_WEBGL1_ONLY: &str = "portloss-webgl1-trace";

/// The context a trace replays in: what its calls are (the `webgl` field).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum WebglVersion {
    Webgl1,
    Webgl2,
}

impl WebglVersion {
    /// The profile whose calls the trace holds (its run folder's images are under its name).
    pub fn profile(self) -> ProfileKind {
        match self {
            WebglVersion::Webgl1 => ProfileKind::Webgl1,
            WebglVersion::Webgl2 => ProfileKind::Webgl2,
        }
    }
}

/// What the trace holds, for the `frame` field.
pub const FRAME_NOTE: &str = "every call from context creation to the end of the first frame \
    (set-up, then one frame); passEnd marks carry the emulator's read-back of each pass's outputs";

/// A file of the trace folder: where it is and how many bytes it holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileRef {
    pub file: String,
    pub bytes: usize,
}

/// One output of a pass, read back at its mark.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MarkedOutput {
    pub framebuffer: u32,
    pub width: u32,
    pub height: u32,
    /// 5121 (UNSIGNED_BYTE) or 5126 (FLOAT): the `readPixels` type, from the texture's type.
    #[serde(rename = "type")]
    pub ty: u32,
    /// The emulator's read-back, relative to the trace folder.
    pub reference: String,
}

/// A WebGL 1 call as a page makes it (names and arguments of the WebGL IDL), or a pass mark.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "fn", rename_all = "camelCase")]
pub enum Call {
    GetExtension {
        name: String,
        /// Whether the tier granted it (a replay needs the browser to grant it too).
        granted: bool,
    },
    Viewport {
        x: i32,
        y: i32,
        width: i32,
        height: i32,
    },
    ClearColor {
        red: f64,
        green: f64,
        blue: f64,
        alpha: f64,
    },
    Clear {
        mask: u32,
    },
    Enable {
        cap: u32,
    },
    Disable {
        cap: u32,
    },
    DepthFunc {
        func: u32,
    },
    DepthMask {
        flag: bool,
    },
    CullFace {
        mode: u32,
    },
    BlendFunc {
        sfactor: u32,
        dfactor: u32,
    },
    Finish,
    CreateBuffer {
        ret: u32,
    },
    BindBuffer {
        target: u32,
        buffer: Option<u32>,
    },
    BufferData {
        target: u32,
        data: FileRef,
        usage: u32,
    },
    DeleteBuffer {
        buffer: u32,
    },
    VertexAttribPointer {
        index: u32,
        size: i32,
        #[serde(rename = "type")]
        ty: u32,
        normalized: bool,
        stride: i32,
        offset: i32,
    },
    EnableVertexAttribArray {
        index: u32,
    },
    DisableVertexAttribArray {
        index: u32,
    },
    #[serde(rename = "vertexAttribDivisorANGLE")]
    VertexAttribDivisorAngle {
        index: u32,
        divisor: u32,
    },
    CreateTexture {
        ret: u32,
    },
    /// `texture` is the unit's enum, TEXTURE0 + unit, as a page passes it.
    ActiveTexture {
        texture: u32,
    },
    BindTexture {
        target: u32,
        texture: Option<u32>,
    },
    #[serde(rename = "texImage2D")]
    TexImage2d {
        target: u32,
        level: i32,
        internalformat: u32,
        width: u32,
        height: u32,
        border: i32,
        format: u32,
        #[serde(rename = "type")]
        ty: u32,
        /// None: `texImage2D(..., null)`, storage only.
        pixels: Option<FileRef>,
    },
    TexParameteri {
        target: u32,
        pname: u32,
        param: u32,
    },
    DeleteTexture {
        texture: u32,
    },
    CreateFramebuffer {
        ret: u32,
    },
    BindFramebuffer {
        target: u32,
        framebuffer: Option<u32>,
    },
    #[serde(rename = "framebufferTexture2D")]
    FramebufferTexture2d {
        target: u32,
        attachment: u32,
        textarget: u32,
        texture: Option<u32>,
        level: i32,
    },
    /// The gate found the framebuffer complete; the replay checks the browser does too.
    CheckFramebufferStatus {
        target: u32,
        expect: u32,
    },
    DeleteFramebuffer {
        framebuffer: u32,
    },
    CreateRenderbuffer {
        ret: u32,
    },
    BindRenderbuffer {
        target: u32,
        renderbuffer: Option<u32>,
    },
    RenderbufferStorage {
        target: u32,
        internalformat: u32,
        width: u32,
        height: u32,
    },
    FramebufferRenderbuffer {
        target: u32,
        attachment: u32,
        renderbuffertarget: u32,
        renderbuffer: Option<u32>,
    },
    DeleteRenderbuffer {
        renderbuffer: u32,
    },
    #[serde(rename = "drawBuffersWEBGL")]
    DrawBuffersWebgl {
        buffers: Vec<u32>,
    },
    // ---- WebGL 2 (webgl2 traces) ----
    CreateVertexArray {
        ret: u32,
    },
    BindVertexArray {
        array: Option<u32>,
    },
    #[serde(rename = "texStorage2D")]
    TexStorage2d {
        target: u32,
        levels: i32,
        internalformat: u32,
        width: u32,
        height: u32,
    },
    #[serde(rename = "texStorage3D")]
    TexStorage3d {
        target: u32,
        levels: i32,
        internalformat: u32,
        width: u32,
        height: u32,
        depth: u32,
    },
    FramebufferTextureLayer {
        target: u32,
        attachment: u32,
        texture: Option<u32>,
        level: i32,
        layer: i32,
    },
    DrawBuffers {
        buffers: Vec<u32>,
    },
    ReadBuffer {
        src: u32,
    },
    TransformFeedbackVaryings {
        program: u32,
        varyings: Vec<String>,
        #[serde(rename = "bufferMode")]
        buffer_mode: u32,
    },
    DrawElementsInstanced {
        mode: u32,
        count: i32,
        #[serde(rename = "type")]
        ty: u32,
        offset: i32,
        #[serde(rename = "instanceCount")]
        instance_count: i32,
    },
    // ---- both ----
    ClearDepth {
        depth: f64,
    },
    PixelStorei {
        pname: u32,
        param: i32,
    },
    CreateShader {
        #[serde(rename = "type")]
        ty: u32,
        ret: u32,
    },
    /// The source as the page gives it (before ANGLE), in `source.file`; `label` names where it
    /// came from.
    ShaderSource {
        shader: u32,
        label: String,
        source: FileRef,
    },
    CompileShader {
        shader: u32,
    },
    CreateProgram {
        ret: u32,
    },
    AttachShader {
        program: u32,
        shader: u32,
    },
    BindAttribLocation {
        program: u32,
        index: u32,
        name: String,
    },
    LinkProgram {
        program: u32,
    },
    DeleteShader {
        shader: u32,
    },
    UseProgram {
        program: Option<u32>,
    },
    DeleteProgram {
        program: u32,
    },
    /// `ret` is the location's id; the emulator found the uniform active.
    GetUniformLocation {
        program: u32,
        name: String,
        ret: u32,
    },
    Uniform1i {
        location: Option<u32>,
        value: i32,
    },
    Uniform1f {
        location: Option<u32>,
        value: f64,
    },
    Uniform2f {
        location: Option<u32>,
        value: [f64; 2],
    },
    Uniform3f {
        location: Option<u32>,
        value: [f64; 3],
    },
    Uniform4f {
        location: Option<u32>,
        value: [f64; 4],
    },
    Uniform3fv {
        location: Option<u32>,
        value: Vec<f64>,
    },
    UniformMatrix3fv {
        location: Option<u32>,
        transpose: bool,
        value: Vec<f64>,
    },
    UniformMatrix4fv {
        location: Option<u32>,
        transpose: bool,
        value: Vec<f64>,
    },
    DrawArrays {
        mode: u32,
        first: i32,
        count: i32,
    },
    DrawElements {
        mode: u32,
        count: i32,
        #[serde(rename = "type")]
        ty: u32,
        offset: i32,
    },
    #[serde(rename = "drawArraysInstancedANGLE")]
    DrawArraysInstancedAngle {
        mode: u32,
        first: i32,
        count: i32,
        primcount: i32,
    },
    ReadPixels {
        x: i32,
        y: i32,
        width: u32,
        height: u32,
        format: u32,
        #[serde(rename = "type")]
        ty: u32,
    },
    /// Not a WebGL call: the end of a pass, where the replay reads each output back.
    PassEnd {
        pass: PassId,
        section: Option<String>,
        outputs: Vec<MarkedOutput>,
    },
}

impl Call {
    /// The call's `fn` name, as trace.json and the replay's messages give it.
    pub fn name(&self) -> String {
        serde_json::to_value(self)
            .ok()
            .and_then(|v| v.get("fn").and_then(|f| f.as_str()).map(str::to_string))
            .unwrap_or_default()
    }
}

/// One entry of `calls`: its index and the call.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    pub i: usize,
    #[serde(flatten)]
    pub call: Call,
}

/// What the replay asks of `getContext('webgl', …)`: portloss draws only into framebuffer
/// objects, so the default framebuffer needs nothing.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContextAttributes {
    pub alpha: bool,
    pub depth: bool,
    pub stencil: bool,
    pub antialias: bool,
    #[serde(rename = "preserveDrawingBuffer")]
    pub preserve_drawing_buffer: bool,
}

/// trace.json.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TraceFile {
    pub format: String,
    pub version: u32,
    pub webgl: WebglVersion,
    pub portloss_version: String,
    pub tier: String,
    /// Whether the tier gives fragment shaders highp (a browser that does runs shaders choosing
    /// their precision by GL_FRAGMENT_PRECISION_HIGH at highp where the tier ran mediump).
    pub fragment_precision_high: bool,
    pub frame: String,
    pub context_attributes: ContextAttributes,
    pub calls: Vec<Entry>,
}

impl TraceFile {
    /// Read `dir/trace.json`, refusing another format or version.
    pub fn read(dir: &Path) -> anyhow::Result<TraceFile> {
        use anyhow::Context;
        let path = dir.join("trace.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read the trace {}", path.display()))?;
        let head: serde_json::Value =
            serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
        let (format, version) = (head.get("format"), head.get("version"));
        if format.and_then(|f| f.as_str()) == Some(FORMAT_WEBGL1_ONLY) {
            anyhow::bail!(
                "{}: a trace of an older portloss (format \"{FORMAT_WEBGL1_ONLY}\" version {}); \
                 this portloss reads format \"{FORMAT}\" version {VERSION}: record it again with \
                 `portloss run --trace`",
                path.display(),
                version.map(|v| v.to_string()).unwrap_or("(none)".into())
            );
        }
        if format.and_then(|f| f.as_str()) != Some(FORMAT)
            || version.and_then(|v| v.as_u64()) != Some(VERSION as u64)
        {
            anyhow::bail!(
                "{}: format {} version {}; this portloss reads format \"{FORMAT}\" version {VERSION}",
                path.display(),
                format.map(|f| f.to_string()).unwrap_or("(none)".into()),
                version.map(|v| v.to_string()).unwrap_or("(none)".into())
            );
        }
        let mut head = head;
        let calls = match head.get_mut("calls").map(serde_json::Value::take) {
            Some(serde_json::Value::Array(calls)) => calls,
            _ => anyhow::bail!("{}: no list of calls", path.display()),
        };
        // Each call on its own, so that an error names the call.
        let calls = calls
            .into_iter()
            .enumerate()
            .map(|(k, c)| {
                serde_json::from_value::<Entry>(c)
                    .with_context(|| format!("{}: call {k}", path.display()))
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        head["calls"] = serde_json::Value::Array(vec![]);
        let mut trace: TraceFile = serde_json::from_value(head)
            .with_context(|| format!("{}: not a trace", path.display()))?;
        trace.calls = calls;
        Ok(trace)
    }

    /// The marks, in order.
    pub fn marks(&self) -> impl Iterator<Item = (usize, &PassId, Option<&str>, &[MarkedOutput])> {
        self.calls.iter().filter_map(|e| match &e.call {
            Call::PassEnd {
                pass,
                section,
                outputs,
            } => Some((e.i, pass, section.as_deref(), outputs.as_slice())),
            _ => None,
        })
    }
}

/// A finished recording: the calls and the files they refer to.
#[derive(Debug, Clone)]
pub struct Trace {
    pub webgl: WebglVersion,
    pub tier: String,
    pub fragment_precision_high: bool,
    pub calls: Vec<Call>,
    /// Path inside the trace folder -> bytes (blobs, shader sources, references).
    pub files: Vec<(String, Vec<u8>)>,
}

impl Trace {
    pub fn trace_file(&self) -> TraceFile {
        TraceFile {
            format: FORMAT.into(),
            version: VERSION,
            webgl: self.webgl,
            portloss_version: env!("CARGO_PKG_VERSION").into(),
            tier: self.tier.clone(),
            fragment_precision_high: self.fragment_precision_high,
            frame: FRAME_NOTE.into(),
            context_attributes: ContextAttributes {
                alpha: true,
                depth: false,
                stencil: false,
                antialias: false,
                preserve_drawing_buffer: false,
            },
            calls: self
                .calls
                .iter()
                .enumerate()
                .map(|(i, call)| Entry {
                    i,
                    call: call.clone(),
                })
                .collect(),
        }
    }

    /// Write the folder through `write(relative path, bytes)` (the run's staged output).
    pub fn write_with(
        &self,
        mut write: impl FnMut(&str, &[u8]) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        for (path, bytes) in &self.files {
            write(path, bytes)?;
        }
        let json = serde_json::to_vec_pretty(&self.trace_file())?;
        write("trace.json", &json)
    }
}

/// The id a driver object has in a trace: its GL name.
pub trait TraceId {
    fn trace_id(&self) -> u32;
}

macro_rules! trace_id {
    ($($t:ty),*) => {$(
        impl TraceId for $t {
            fn trace_id(&self) -> u32 {
                self.0.get()
            }
        }
    )*};
}
trace_id!(
    glow::NativeBuffer,
    glow::NativeTexture,
    glow::NativeFramebuffer,
    glow::NativeRenderbuffer,
    glow::NativeProgram,
    glow::NativeVertexArray
);

/// The id of an optional object (None: null).
pub fn id_of<T: TraceId>(object: Option<T>) -> Option<u32> {
    object.map(|o| o.trace_id())
}

/// Floats as the exact decimal of their f32 value (a JS number that converts back exactly).
pub fn exact(values: &[f32]) -> Vec<f64> {
    values.iter().map(|&v| v as f64).collect()
}

/// Records the calls made while on; its owner (the gate, [`super::gate::Gate::start_recording`],
/// or the webgl2 backend's recorded GL) forwards them.
#[derive(Debug, Default)]
pub struct Recorder {
    calls: Vec<Call>,
    files: Vec<(String, Vec<u8>)>,
    paused: bool,
    section: Option<String>,
    /// (program, driver location) -> location id.
    locations: HashMap<(u32, u32), u32>,
    /// Framebuffers drawn since the last mark that no later draw sampled, with their colour
    /// textures, in the order last drawn.
    pass_outputs: Vec<(u32, Vec<u32>)>,
    marks: usize,
    shaders: u32,
}

impl Recorder {
    pub fn new() -> Recorder {
        Recorder::default()
    }

    /// Whether a call made now is recorded.
    pub fn is_on(&self) -> bool {
        !self.paused
    }

    pub fn push(&mut self, call: Call) {
        if !self.paused {
            self.calls.push(call);
        }
    }

    /// Stop or resume recording (the backend's own read-backs at a mark are not the page's).
    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
    }

    /// Name the part of the frame the next passes belong to (None: none).
    pub fn set_section(&mut self, section: Option<String>) {
        self.section = section;
    }

    /// Store an upload's bytes as a blob.
    pub fn blob(&mut self, bytes: &[u8]) -> FileRef {
        let file = format!("blobs/{:06}.bin", self.calls.len());
        self.add_file(file, bytes.to_vec())
    }

    /// Store a shader source given to shaderSource.
    pub fn shader_source(&mut self, shader: u32, fragment: bool, source: &str) -> FileRef {
        let ext = if fragment { "frag" } else { "vert" };
        let file = format!("shaders/{shader:06}-{:06}.{ext}", self.calls.len());
        self.add_file(file, source.as_bytes().to_vec())
    }

    fn add_file(&mut self, file: String, bytes: Vec<u8>) -> FileRef {
        let r = FileRef {
            file: file.clone(),
            bytes: bytes.len(),
        };
        self.files.push((file, bytes));
        r
    }

    /// A new shader's id (shaders live only while their program is made, so they are numbered
    /// here rather than named by the driver).
    pub fn new_shader_id(&mut self) -> u32 {
        self.shaders += 1;
        self.shaders
    }

    /// The id of `program`'s driver location `location`, made when first asked for.
    pub fn location_id(&mut self, program: u32, location: u32) -> u32 {
        let next = self.locations.len() as u32 + 1;
        *self.locations.entry((program, location)).or_insert(next)
    }

    /// A draw into `framebuffer` (with its colour textures) sampling `sampled`: the
    /// framebuffers whose textures it samples are no longer outputs of the pass; it is one.
    pub fn drawn(&mut self, framebuffer: Option<(u32, Vec<u32>)>, sampled: &[u32]) {
        if self.paused {
            return;
        }
        self.pass_outputs
            .retain(|(_, textures)| !textures.iter().any(|t| sampled.contains(t)));
        if let Some((fb, textures)) = framebuffer {
            self.pass_outputs.retain(|(f, _)| *f != fb);
            self.pass_outputs.push((fb, textures));
        }
    }

    /// The framebuffers the pass ending now leaves as outputs; the next pass starts with none.
    pub fn take_pass_outputs(&mut self) -> Vec<u32> {
        std::mem::take(&mut self.pass_outputs)
            .into_iter()
            .map(|(fb, _)| fb)
            .collect()
    }

    /// Add a pass mark with its outputs' read-backs (`(output, bytes)` without `reference`
    /// filled in: it is set here).
    pub fn mark(&mut self, pass: PassId, outputs: Vec<(MarkedOutput, Vec<u8>)>) {
        let index = self.marks;
        self.marks += 1;
        let outputs = outputs
            .into_iter()
            .enumerate()
            .map(|(k, (mut out, bytes))| {
                out.reference = format!("reference/{index:03}-{k}.bin");
                self.files.push((out.reference.clone(), bytes));
                out
            })
            .collect();
        self.calls.push(Call::PassEnd {
            pass,
            section: self.section.clone(),
            outputs,
        });
    }

    /// The trace of a `webgl` context under `tier` (its name), whose fragment shaders have highp
    /// or not.
    pub fn finish(self, webgl: WebglVersion, tier: &str, fragment_precision_high: bool) -> Trace {
        Trace {
            webgl,
            tier: tier.to_string(),
            fragment_precision_high,
            calls: self.calls,
            files: self.files,
        }
    }
}

/// Mark the end of `pass` in `gate`'s recording: read each of the pass's outputs back through
/// the gate (`readPixels` RGBA/UNSIGNED_BYTE, or RGBA/FLOAT for a FLOAT texture), unrecorded, and
/// restore the framebuffer binding. Nothing when the gate is not recording.
pub fn mark_pass_end(gate: &mut Gate, pass: PassId) -> GateResult<()> {
    let Some(recorder) = gate.recorder_mut() else {
        return Ok(());
    };
    let framebuffers = recorder.take_pass_outputs();
    recorder.set_paused(true);
    let bound = gate.bound_framebuffer();
    let read = read_outputs(gate, &framebuffers);
    gate.bind_framebuffer(bound);
    let recorder = gate.recorder_mut().expect("recording");
    recorder.set_paused(false);
    recorder.mark(pass, read?);
    Ok(())
}

fn read_outputs(gate: &mut Gate, framebuffers: &[u32]) -> GateResult<Vec<(MarkedOutput, Vec<u8>)>> {
    let mut out = Vec::new();
    for &id in framebuffers {
        // A framebuffer deleted within the pass has nothing left to compare.
        let Some((fb, width, height, ty)) = gate.color_attachment0(id) else {
            continue;
        };
        gate.bind_framebuffer(Some(fb));
        let (ty, bytes) = if ty == glow::FLOAT {
            let values = gate.read_pixels_rgba_f32(0, 0, width, height)?;
            (
                glow::FLOAT,
                values.iter().flat_map(|v| v.to_le_bytes()).collect(),
            )
        } else {
            (
                glow::UNSIGNED_BYTE,
                gate.read_pixels_rgba8(0, 0, width, height)?,
            )
        };
        out.push((
            MarkedOutput {
                framebuffer: id,
                width,
                height,
                ty,
                reference: String::new(),
            },
            bytes,
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calls_serialize_under_their_webgl_names_and_read_back() {
        let calls = vec![
            Call::GetExtension {
                name: "WEBGL_draw_buffers".into(),
                granted: true,
            },
            Call::TexImage2d {
                target: glow::TEXTURE_2D,
                level: 0,
                internalformat: glow::RGBA,
                width: 4,
                height: 2,
                border: 0,
                format: glow::RGBA,
                ty: glow::FLOAT,
                pixels: None,
            },
            Call::DrawBuffersWebgl {
                buffers: vec![glow::COLOR_ATTACHMENT0],
            },
            Call::Uniform1f {
                location: Some(3),
                value: exact(&[0.1])[0],
            },
            Call::PassEnd {
                pass: PassId::HbaoPlus,
                section: Some("hbao+".into()),
                outputs: vec![],
            },
        ];
        let names: Vec<String> = calls.iter().map(Call::name).collect();
        assert_eq!(
            names,
            [
                "getExtension",
                "texImage2D",
                "drawBuffersWEBGL",
                "uniform1f",
                "passEnd"
            ]
        );
        let trace = Trace {
            webgl: WebglVersion::Webgl1,
            tier: "desktop".into(),
            fragment_precision_high: true,
            calls: calls.clone(),
            files: vec![],
        };
        let json = serde_json::to_string(&trace.trace_file()).unwrap();
        assert!(json.contains(r#""type":5126"#), "{json}");
        assert!(json.contains(r#""pass":"hbao+""#), "{json}");
        let back: TraceFile = serde_json::from_str(&json).unwrap();
        assert_eq!(
            back.calls
                .iter()
                .map(|e| e.call.clone())
                .collect::<Vec<_>>(),
            calls
        );
        // The f32 0.1 travels as its exact value: converting the JSON number to f32 gives it.
        assert_eq!(
            match &back.calls[3].call {
                Call::Uniform1f { value, .. } => *value as f32,
                _ => unreachable!(),
            },
            0.1f32
        );
    }

    #[test]
    fn a_pass_output_is_what_no_later_draw_of_the_pass_sampled() {
        let mut r = Recorder::new();
        // Blur: draw A (texture 10) from the raw AO (texture 5), then B (11) from A.
        r.drawn(Some((1, vec![10])), &[5]);
        r.drawn(Some((2, vec![11])), &[10]);
        assert_eq!(r.take_pass_outputs(), vec![2]);
        // A two-target G-buffer: both drawn, neither sampled.
        r.drawn(Some((3, vec![12])), &[]);
        r.drawn(Some((4, vec![13])), &[]);
        assert_eq!(r.take_pass_outputs(), vec![3, 4]);
        // Drawn twice (two reinterleave draws into one output): listed once.
        r.drawn(Some((5, vec![14])), &[1]);
        r.drawn(Some((5, vec![14])), &[2]);
        assert_eq!(r.take_pass_outputs(), vec![5]);
    }

    #[test]
    fn a_broken_call_is_refused_with_its_index() {
        let dir = tempfile::tempdir().unwrap();
        let mut file = Trace {
            webgl: WebglVersion::Webgl1,
            tier: "min".into(),
            fragment_precision_high: false,
            calls: vec![Call::Finish],
            files: vec![],
        }
        .trace_file();
        file.calls[0].i = 0;
        let mut json = serde_json::to_value(&file).unwrap();
        json["calls"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({"i": 1, "fn": "__proto__"}));
        std::fs::write(dir.path().join("trace.json"), json.to_string()).unwrap();
        let e = format!("{:#}", TraceFile::read(dir.path()).unwrap_err());
        assert!(e.contains("call 1") && e.contains("__proto__"), "{e}");
    }

    #[test]
    fn a_trace_of_another_version_is_refused_with_what_is_read() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("trace.json"),
            format!(r#"{{"format": "{FORMAT}", "version": 99, "calls": []}}"#),
        )
        .unwrap();
        let e = TraceFile::read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("version 99") && e.contains("version 2"), "{e}");
        // A trace of the webgl1-only format: the file, what it is and what to do.
        std::fs::write(
            dir.path().join("trace.json"),
            r#"{"format": "portloss-webgl1-trace", "version": 1, "calls": []}"#,
        )
        .unwrap();
        let e = TraceFile::read(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("trace.json")
                && e.contains("older portloss")
                && e.contains("version 1")
                && e.contains("run --trace"),
            "{e}"
        );
    }

    #[test]
    fn webgl2_calls_serialize_under_their_webgl2_names_and_the_trace_says_webgl2() {
        let calls = vec![
            Call::TexStorage3d {
                target: glow::TEXTURE_2D_ARRAY,
                levels: 1,
                internalformat: glow::R32F,
                width: 8,
                height: 4,
                depth: 16,
            },
            Call::FramebufferTextureLayer {
                target: glow::FRAMEBUFFER,
                attachment: glow::COLOR_ATTACHMENT0,
                texture: Some(2),
                level: 0,
                layer: 3,
            },
            Call::DrawBuffers {
                buffers: vec![glow::COLOR_ATTACHMENT0],
            },
            Call::DrawElementsInstanced {
                mode: glow::TRIANGLES,
                count: 6,
                ty: glow::UNSIGNED_SHORT,
                offset: 0,
                instance_count: 4,
            },
        ];
        let names: Vec<String> = calls.iter().map(Call::name).collect();
        assert_eq!(
            names,
            [
                "texStorage3D",
                "framebufferTextureLayer",
                "drawBuffers",
                "drawElementsInstanced"
            ]
        );
        let file = Trace {
            webgl: WebglVersion::Webgl2,
            tier: "desktop".into(),
            fragment_precision_high: true,
            calls: calls.clone(),
            files: vec![],
        }
        .trace_file();
        let json = serde_json::to_value(&file).unwrap();
        assert_eq!(json["webgl"], "webgl2");
        assert_eq!(json["calls"][3]["instanceCount"], 4);
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("trace.json"), json.to_string()).unwrap();
        let back = TraceFile::read(dir.path()).unwrap();
        assert_eq!(back.webgl, WebglVersion::Webgl2);
        assert_eq!(
            back.calls.into_iter().map(|e| e.call).collect::<Vec<_>>(),
            calls
        );
    }
}
