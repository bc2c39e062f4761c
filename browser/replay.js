// portloss replay page (replay.html): replays a portloss trace in a real WebGL 1 or WebGL 2
// context, as the trace says (?trace=URL), or shows this browser's WebGL 1 capabilities as JSON
// (?caps).
//
// With &report, results go back to the page's own server (portloss browser-check): each pass
// output's read-back as POST result/<mark>/<output> (raw bytes), then POST done (JSON), or
// POST caps (JSON). With &inputs=emulator, each output is set to the emulator's read-back after
// it is read, so that every pass runs on the emulator's inputs: what it differs by then is its
// own shading. Nothing from the trace is ever put into the page as HTML: text only.
'use strict';

(function () {
  const TRACE_FORMAT = 'portloss-webgl-trace';
  const TRACE_VERSION = 2;
  // A trace's `webgl` -> the context getContext is asked for.
  const CONTEXTS = { webgl1: 'webgl', webgl2: 'webgl2' };
  const CAPS_FORMAT = 'portloss-webgl1-caps';
  const CAPS_VERSION = 2;
  const params = new URLSearchParams(location.search);
  const reporting = params.has('report');
  const emulatorInputs = params.get('inputs') === 'emulator';

  function status(text) {
    document.getElementById('status').textContent = text;
  }

  function show(text) {
    document.getElementById('out').textContent = text;
  }

  async function post(path, body, type) {
    const r = await fetch(new URL(path, location.href), {
      method: 'POST',
      headers: { 'Content-Type': type },
      body: body,
    });
    if (!r.ok) throw new Error('POST ' + path + ': HTTP ' + r.status);
  }

  // ---- capabilities ---------------------------------------------------------------------

  const LIMITS = [
    'MAX_TEXTURE_IMAGE_UNITS', 'MAX_COMBINED_TEXTURE_IMAGE_UNITS',
    'MAX_VERTEX_TEXTURE_IMAGE_UNITS', 'MAX_FRAGMENT_UNIFORM_VECTORS',
    'MAX_VERTEX_UNIFORM_VECTORS', 'MAX_VARYING_VECTORS', 'MAX_VERTEX_ATTRIBS',
    'MAX_TEXTURE_SIZE', 'MAX_RENDERBUFFER_SIZE', 'MAX_VIEWPORT_DIMS',
    'MAX_CUBE_MAP_TEXTURE_SIZE',
  ];
  const STAGES = ['VERTEX_SHADER', 'FRAGMENT_SHADER'];
  const PRECISION_TYPES = ['HIGH_FLOAT', 'MEDIUM_FLOAT', 'LOW_FLOAT', 'HIGH_INT', 'MEDIUM_INT',
    'LOW_INT'];

  // getParameter's typed arrays as plain arrays, for JSON.
  function plain(v) {
    return (v !== null && typeof v === 'object' && 'length' in v) ? Array.from(v) : v;
  }

  function context(attributes, kind) {
    const canvas = document.createElement('canvas');
    canvas.width = 1;
    canvas.height = 1;
    const gl = canvas.getContext(kind, attributes);
    if (!gl) {
      throw new Error("getContext('" + kind + "') returned null: this browser gives no " +
        (kind === 'webgl2' ? 'WebGL 2' : 'WebGL 1') + ' context');
    }
    return gl;
  }

  function describe(gl) {
    const dbg = gl.getExtension('WEBGL_debug_renderer_info');
    return {
      VERSION: gl.getParameter(gl.VERSION),
      SHADING_LANGUAGE_VERSION: gl.getParameter(gl.SHADING_LANGUAGE_VERSION),
      VENDOR: gl.getParameter(gl.VENDOR),
      RENDERER: gl.getParameter(gl.RENDERER),
      UNMASKED_VENDOR_WEBGL: dbg ? gl.getParameter(dbg.UNMASKED_VENDOR_WEBGL) : null,
      UNMASKED_RENDERER_WEBGL: dbg ? gl.getParameter(dbg.UNMASKED_RENDERER_WEBGL) : null,
      fragment_highp: gl.getShaderPrecisionFormat(gl.FRAGMENT_SHADER, gl.HIGH_FLOAT).precision > 0,
    };
  }

  function capabilities() {
    const gl = context({}, 'webgl');
    const limits = {};
    for (const name of LIMITS) limits[name] = plain(gl.getParameter(gl[name]));
    const db = gl.getExtension('WEBGL_draw_buffers');
    limits.MAX_DRAW_BUFFERS_WEBGL = db ? gl.getParameter(db.MAX_DRAW_BUFFERS_WEBGL) : null;
    limits.MAX_COLOR_ATTACHMENTS_WEBGL = db ? gl.getParameter(db.MAX_COLOR_ATTACHMENTS_WEBGL) : null;
    const precision = {};
    for (const stage of STAGES) {
      precision[stage] = {};
      for (const type of PRECISION_TYPES) {
        const f = gl.getShaderPrecisionFormat(gl[stage], gl[type]);
        precision[stage][type] = f
          ? { rangeMin: f.rangeMin, rangeMax: f.rangeMax, precision: f.precision }
          : null;
      }
    }
    return {
      format: CAPS_FORMAT,
      version: CAPS_VERSION,
      userAgent: navigator.userAgent,
      context: describe(gl),
      limits: limits,
      extensions: gl.getSupportedExtensions(),
      precision: precision,
      measured_precision: measuredPrecision(gl),
    };
  }

  // ---- measured precision ---------------------------------------------------------------
  //
  // What a qualifier computes, which getShaderPrecisionFormat need not say (Chromium on
  // SwiftShader reports mediump as [15, 15, 10] and computes it at fp32): in the stage and at the
  // qualifier probed, c = a + b with a = 2^k and b = 1 from uniforms (so nothing folds at compile
  // time), and c - a drawn into the 1x1 canvas as 0 or 1. The precision in bits is the largest k
  // for which c - a is 1 for every k' <= k: 10 for binary16, 23 for binary32, as the format's
  // `precision` field counts them.

  const QUALIFIERS = { HIGH_FLOAT: 'highp', MEDIUM_FLOAT: 'mediump', LOW_FLOAT: 'lowp' };
  const MAX_PROBED_BITS = 24;

  function compile(gl, type, text) {
    const s = gl.createShader(type);
    gl.shaderSource(s, text);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) {
      throw new Error('precision probe did not compile: ' + gl.getShaderInfoLog(s));
    }
    return s;
  }

  function probeProgram(gl, stage, q) {
    const inVertex = stage === 'VERTEX_SHADER';
    const sum = `uniform ${q} float a; uniform ${q} float b;`;
    const vs = 'attribute vec2 pos; varying mediump float r; ' + (inVertex ? sum : '') +
      ' void main() { ' + (inVertex ? `${q} float c = a + b; r = c - a;` : 'r = 0.0;') +
      ' gl_Position = vec4(pos, 0.0, 1.0); }';
    const fs = 'precision mediump float; varying mediump float r; ' + (inVertex ? '' : sum) +
      ' void main() { ' + (inVertex ? 'mediump float d = r;' : `${q} float c = a + b; mediump float d = c - a;`) +
      ' gl_FragColor = vec4(d, 0.0, 0.0, 1.0); }';
    const p = gl.createProgram();
    gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vs));
    gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fs));
    gl.bindAttribLocation(p, 0, 'pos');
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) {
      throw new Error('precision probe did not link: ' + gl.getProgramInfoLog(p));
    }
    return p;
  }

  function measuredPrecision(gl) {
    const buffer = gl.createBuffer();
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 3, -1, -1, 3]), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 2, gl.FLOAT, false, 0, 0);
    gl.viewport(0, 0, 1, 1);
    const pixel = new Uint8Array(4);
    const out = {};
    for (const stage of STAGES) {
      out[stage] = {};
      for (const type of Object.keys(QUALIFIERS)) {
        const f = gl.getShaderPrecisionFormat(gl[stage], gl[type]);
        if (!f || f.precision === 0) { out[stage][type] = null; continue; }
        const p = probeProgram(gl, stage, QUALIFIERS[type]);
        gl.useProgram(p);
        let bits = 0;
        for (let k = 1; k <= MAX_PROBED_BITS; k++) {
          gl.uniform1f(gl.getUniformLocation(p, 'a'), Math.pow(2, k));
          gl.uniform1f(gl.getUniformLocation(p, 'b'), 1);
          gl.drawArrays(gl.TRIANGLES, 0, 3);
          gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
          if (pixel[0] !== 255) break;
          bits = k;
        }
        out[stage][type] = { precision: bits };
        gl.deleteProgram(p);
      }
    }
    gl.deleteBuffer(buffer);
    const error = gl.getError();
    if (error !== gl.NO_ERROR) throw new Error('precision probes: WebGL error 0x' + error.toString(16));
    return out;
  }

  async function showCapabilities() {
    const json = JSON.stringify(capabilities(), null, 2);
    show(json);
    const save = document.getElementById('save');
    save.href = URL.createObjectURL(new Blob([json], { type: 'application/json' }));
    save.hidden = false;
    status('This browser\'s WebGL 1 capabilities:');
    if (reporting) await post('caps', json, 'application/json');
  }

  // ---- replay ---------------------------------------------------------------------------

  const ERROR_NAMES = {
    0x0500: 'INVALID_ENUM', 0x0501: 'INVALID_VALUE', 0x0502: 'INVALID_OPERATION',
    0x0505: 'OUT_OF_MEMORY', 0x0506: 'INVALID_FRAMEBUFFER_OPERATION',
    0x9242: 'CONTEXT_LOST_WEBGL',
  };

  async function fetchOk(url) {
    const r = await fetch(url);
    if (!r.ok) throw new Error('GET ' + url + ': HTTP ' + r.status);
    return r;
  }

  function integer(v, what) {
    if (!Number.isInteger(v)) throw new Error(what + ' is not an integer: ' + JSON.stringify(v));
    return v;
  }

  // One replay: the context, the objects the trace made (by kind and id) and what went wrong.
  class Replay {
    constructor(trace, base) {
      this.trace = trace;
      this.base = base;
      this.webgl = trace.webgl;
      this.gl = context(trace.context_attributes || {}, CONTEXTS[trace.webgl]);
      this.ext = new Map();
      this.objects = {
        buffer: new Map(), texture: new Map(), framebuffer: new Map(),
        renderbuffer: new Map(), shader: new Map(), program: new Map(), location: new Map(),
        vertexArray: new Map(),
      };
      this.result = {
        context: describe(this.gl),
        calls: 0,
        webgl_errors: [],
        failures: [],
        outputs: [],
      };
      this.marks = 0;
      // Framebuffer id -> the texture id at its COLOR_ATTACHMENT0 (what readPixels reads).
      // Per framebuffer id: the texture id at its COLOR_ATTACHMENT0 and the layer (null: a 2D
      // texture); per texture object: its internal format. For setToReference.
      this.colorTexture = new Map();
      this.formats = new Map();
    }

    // The object of `kind` with trace id `id` (null stays null).
    get(kind, id) {
      if (id === null || id === undefined) return null;
      const o = this.objects[kind].get(integer(id, kind + ' id'));
      if (o === undefined) throw new Error(kind + ' ' + id + ' was never created');
      return o;
    }

    made(kind, id, object) {
      if (object === null) throw new Error('the browser returned null for a new ' + kind);
      this.objects[kind].set(integer(id, kind + ' id'), object);
    }

    extension(name) {
      const e = this.ext.get(name);
      if (!e) throw new Error('needs ' + name + ', which the trace did not get');
      return e;
    }

    async bytes(ref) {
      if (!ref || typeof ref.file !== 'string') throw new Error('no data file named');
      const r = await fetchOk(new URL(ref.file, this.base));
      const buffer = await r.arrayBuffer();
      if (buffer.byteLength !== ref.bytes) {
        throw new Error(ref.file + ' has ' + buffer.byteLength + ' bytes, the trace says ' + ref.bytes);
      }
      return buffer;
    }

    async text(ref) {
      if (!ref || typeof ref.file !== 'string') throw new Error('no source file named');
      return (await fetchOk(new URL(ref.file, this.base))).text();
    }

    // Texel data as the typed array texImage2D wants for `type`.
    static pixels(gl, type, buffer) {
      switch (type) {
        case gl.UNSIGNED_BYTE: return new Uint8Array(buffer);
        case gl.FLOAT: return new Float32Array(buffer);
        default: return new Uint16Array(buffer); // HALF_FLOAT_OES and the packed 16-bit types
      }
    }

    async run() {
      const gl = this.gl;
      const known = KNOWN[this.webgl];
      for (const c of this.trace.calls) {
        const fn = String(c.fn);
        // Own properties only: a trace's "fn" never reaches Object.prototype.
        const handler = Object.prototype.hasOwnProperty.call(CALLS, fn) ? CALLS[fn] : null;
        try {
          if (!handler) throw new Error('unknown call');
          if (!known.has(fn)) throw new Error('not a call of a ' + this.webgl + ' trace');
          await handler.call(this, gl, c);
        } catch (e) {
          this.result.failures.push({ i: c.i, fn: fn, message: String(e && e.message || e) });
        }
        for (let n = 0; n < 8; n++) {
          const err = gl.getError();
          if (err === gl.NO_ERROR) break;
          this.result.webgl_errors.push({ i: c.i, fn: fn, error: ERROR_NAMES[err] || ('0x' + err.toString(16)) });
        }
        this.result.calls += 1;
      }
      return this.result;
    }

    // A pass mark: read each output back, as the emulator did, and restore the binding.
    async passEnd(gl, c) {
      const mark = this.marks++;
      if (!Array.isArray(c.outputs)) throw new Error('a mark without a list of outputs');
      const bound = gl.getParameter(gl.FRAMEBUFFER_BINDING);
      for (let k = 0; k < c.outputs.length; k++) {
        const o = c.outputs[k];
        const w = integer(o.width, 'width'), h = integer(o.height, 'height');
        gl.bindFramebuffer(gl.FRAMEBUFFER, this.get('framebuffer', o.framebuffer));
        const px = o.type === gl.FLOAT ? new Float32Array(w * h * 4) : new Uint8Array(w * h * 4);
        gl.readPixels(0, 0, w, h, gl.RGBA, o.type === gl.FLOAT ? gl.FLOAT : gl.UNSIGNED_BYTE, px);
        this.result.outputs.push({ mark: mark, output: k, i: c.i, pass: c.pass, bytes: px.byteLength });
        if (reporting) await post('result/' + mark + '/' + k, px, 'application/octet-stream');
        if (emulatorInputs) await this.setToReference(gl, o, w, h, px.byteLength);
      }
      gl.bindFramebuffer(gl.FRAMEBUFFER, bound);
    }

    // Replace an output's texels with the emulator's read-back (rows bottom-up, as read), in
    // the texture (or array layer) at its COLOR_ATTACHMENT0, in that texture's own format.
    async setToReference(gl, o, w, h, bytes) {
      if (typeof o.reference !== 'string') throw new Error('an output without a reference');
      const a = this.colorTexture.get(integer(o.framebuffer, 'framebuffer id'));
      if (a === undefined) throw new Error('framebuffer ' + o.framebuffer + ' has no texture at COLOR_ATTACHMENT0');
      const texture = this.get('texture', a.texture);
      const channels = Replay.channels(gl, this.formats.get(texture));
      const float = o.type === gl.FLOAT;
      const rgba = float ? new Float32Array(await this.bytes({ file: o.reference, bytes: bytes }))
        : new Uint8Array(await this.bytes({ file: o.reference, bytes: bytes }));
      let data = rgba;
      if (channels < 4) {
        data = float ? new Float32Array(w * h * channels) : new Uint8Array(w * h * channels);
        for (let p = 0; p < w * h; p++) {
          for (let c = 0; c < channels; c++) data[p * channels + c] = rgba[p * 4 + c];
        }
      }
      const format = channels === 1 ? gl.RED : channels === 2 ? gl.RG : gl.RGBA;
      const type = float ? gl.FLOAT : gl.UNSIGNED_BYTE;
      if (a.layer === null) {
        const bound = gl.getParameter(gl.TEXTURE_BINDING_2D);
        gl.bindTexture(gl.TEXTURE_2D, texture);
        gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, w, h, format, type, data);
        gl.bindTexture(gl.TEXTURE_2D, bound);
      } else {
        const bound = gl.getParameter(gl.TEXTURE_BINDING_2D_ARRAY);
        gl.bindTexture(gl.TEXTURE_2D_ARRAY, texture);
        gl.texSubImage3D(gl.TEXTURE_2D_ARRAY, 0, 0, 0, a.layer, w, h, 1, format, type, data);
        gl.bindTexture(gl.TEXTURE_2D_ARRAY, bound);
      }
    }

    // Channels of a texture's internal format: WebGL 2's one- and two-channel formats, else 4
    // (WebGL 1's formats, and a texture whose format the page did not see).
    static channels(gl, internalformat) {
      if (gl.R32F === undefined) return 4;
      switch (internalformat) {
        case gl.R32F: case gl.R16F: case gl.R8: return 1;
        case gl.RG32F: case gl.RG16F: case gl.RG8: return 2;
        default: return 4;
      }
    }

    // Remember the internal format of the texture bound to `target` (2D or 2D array).
    noteFormat(gl, target, internalformat) {
      const binding = target === gl.TEXTURE_2D ? gl.TEXTURE_BINDING_2D
        : gl.TEXTURE_2D_ARRAY !== undefined && target === gl.TEXTURE_2D_ARRAY ? gl.TEXTURE_BINDING_2D_ARRAY
          : null;
      if (binding !== null) this.formats.set(gl.getParameter(binding), internalformat);
    }

    // Remember which texture (and layer) the bound framebuffer has at COLOR_ATTACHMENT0.
    noteColorAttachment(gl, attachment, texture, layer) {
      if (attachment !== gl.COLOR_ATTACHMENT0) return;
      const fb = gl.getParameter(gl.FRAMEBUFFER_BINDING);
      for (const [id, object] of this.objects.framebuffer) {
        if (object === fb) this.colorTexture.set(id, { texture: texture, layer: layer });
      }
    }
  }

  // One handler per trace call, `this` the Replay; argument names as in trace.json.
  const CALLS = {
    getExtension(gl, c) {
      // What the tier refused stays off in the browser too, so the browser validates alike.
      if (!c.granted) return;
      const e = gl.getExtension(String(c.name));
      if (!e) throw new Error('the browser does not offer ' + c.name);
      this.ext.set(String(c.name), e);
    },
    viewport(gl, c) { gl.viewport(c.x, c.y, c.width, c.height); },
    clearColor(gl, c) { gl.clearColor(c.red, c.green, c.blue, c.alpha); },
    clear(gl, c) { gl.clear(c.mask); },
    enable(gl, c) { gl.enable(c.cap); },
    disable(gl, c) { gl.disable(c.cap); },
    depthFunc(gl, c) { gl.depthFunc(c.func); },
    depthMask(gl, c) { gl.depthMask(c.flag); },
    cullFace(gl, c) { gl.cullFace(c.mode); },
    blendFunc(gl, c) { gl.blendFunc(c.sfactor, c.dfactor); },
    finish(gl) { gl.finish(); },
    createBuffer(gl, c) { this.made('buffer', c.ret, gl.createBuffer()); },
    bindBuffer(gl, c) { gl.bindBuffer(c.target, this.get('buffer', c.buffer)); },
    async bufferData(gl, c) { gl.bufferData(c.target, await this.bytes(c.data), c.usage); },
    deleteBuffer(gl, c) { gl.deleteBuffer(this.get('buffer', c.buffer)); },
    vertexAttribPointer(gl, c) {
      gl.vertexAttribPointer(c.index, c.size, c.type, c.normalized, c.stride, c.offset);
    },
    enableVertexAttribArray(gl, c) { gl.enableVertexAttribArray(c.index); },
    disableVertexAttribArray(gl, c) { gl.disableVertexAttribArray(c.index); },
    vertexAttribDivisorANGLE(gl, c) {
      this.extension('ANGLE_instanced_arrays').vertexAttribDivisorANGLE(c.index, c.divisor);
    },
    createTexture(gl, c) { this.made('texture', c.ret, gl.createTexture()); },
    activeTexture(gl, c) { gl.activeTexture(c.texture); },
    bindTexture(gl, c) { gl.bindTexture(c.target, this.get('texture', c.texture)); },
    async texImage2D(gl, c) {
      const data = c.pixels ? Replay.pixels(gl, c.type, await this.bytes(c.pixels)) : null;
      gl.texImage2D(c.target, c.level, c.internalformat, c.width, c.height, c.border, c.format,
        c.type, data);
      this.noteFormat(gl, c.target, c.internalformat);
    },
    texParameteri(gl, c) { gl.texParameteri(c.target, c.pname, c.param); },
    deleteTexture(gl, c) { gl.deleteTexture(this.get('texture', c.texture)); },
    createFramebuffer(gl, c) { this.made('framebuffer', c.ret, gl.createFramebuffer()); },
    bindFramebuffer(gl, c) { gl.bindFramebuffer(c.target, this.get('framebuffer', c.framebuffer)); },
    framebufferTexture2D(gl, c) {
      gl.framebufferTexture2D(c.target, c.attachment, c.textarget, this.get('texture', c.texture),
        c.level);
      this.noteColorAttachment(gl, c.attachment, c.texture, null);
    },
    checkFramebufferStatus(gl, c) {
      const s = gl.checkFramebufferStatus(c.target);
      if (s !== c.expect) {
        throw new Error('status 0x' + s.toString(16) + ', the emulator had 0x' + c.expect.toString(16));
      }
    },
    deleteFramebuffer(gl, c) { gl.deleteFramebuffer(this.get('framebuffer', c.framebuffer)); },
    createRenderbuffer(gl, c) { this.made('renderbuffer', c.ret, gl.createRenderbuffer()); },
    bindRenderbuffer(gl, c) { gl.bindRenderbuffer(c.target, this.get('renderbuffer', c.renderbuffer)); },
    renderbufferStorage(gl, c) {
      gl.renderbufferStorage(c.target, c.internalformat, c.width, c.height);
    },
    framebufferRenderbuffer(gl, c) {
      gl.framebufferRenderbuffer(c.target, c.attachment, c.renderbuffertarget,
        this.get('renderbuffer', c.renderbuffer));
    },
    deleteRenderbuffer(gl, c) { gl.deleteRenderbuffer(this.get('renderbuffer', c.renderbuffer)); },
    drawBuffersWEBGL(gl, c) { this.extension('WEBGL_draw_buffers').drawBuffersWEBGL(c.buffers); },
    // WebGL 2
    createVertexArray(gl, c) { this.made('vertexArray', c.ret, gl.createVertexArray()); },
    bindVertexArray(gl, c) { gl.bindVertexArray(this.get('vertexArray', c.array)); },
    texStorage2D(gl, c) {
      gl.texStorage2D(c.target, c.levels, c.internalformat, c.width, c.height);
      this.noteFormat(gl, c.target, c.internalformat);
    },
    texStorage3D(gl, c) {
      gl.texStorage3D(c.target, c.levels, c.internalformat, c.width, c.height, c.depth);
      this.noteFormat(gl, c.target, c.internalformat);
    },
    framebufferTextureLayer(gl, c) {
      gl.framebufferTextureLayer(c.target, c.attachment, this.get('texture', c.texture), c.level,
        c.layer);
      this.noteColorAttachment(gl, c.attachment, c.texture, c.layer);
    },
    drawBuffers(gl, c) {
      if (!Array.isArray(c.buffers)) throw new Error('buffers is not a list');
      gl.drawBuffers(c.buffers);
    },
    readBuffer(gl, c) { gl.readBuffer(c.src); },
    transformFeedbackVaryings(gl, c) {
      if (!Array.isArray(c.varyings)) throw new Error('varyings is not a list');
      gl.transformFeedbackVaryings(this.get('program', c.program), c.varyings.map(String),
        c.bufferMode);
    },
    drawElementsInstanced(gl, c) {
      gl.drawElementsInstanced(c.mode, c.count, c.type, c.offset, c.instanceCount);
    },
    // both
    clearDepth(gl, c) { gl.clearDepth(c.depth); },
    pixelStorei(gl, c) { gl.pixelStorei(c.pname, c.param); },
    createShader(gl, c) { this.made('shader', c.ret, gl.createShader(c.type)); },
    async shaderSource(gl, c) { gl.shaderSource(this.get('shader', c.shader), await this.text(c.source)); },
    compileShader(gl, c) {
      const s = this.get('shader', c.shader);
      gl.compileShader(s);
      if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) {
        throw new Error('the browser does not compile it: ' + gl.getShaderInfoLog(s));
      }
    },
    createProgram(gl, c) { this.made('program', c.ret, gl.createProgram()); },
    attachShader(gl, c) { gl.attachShader(this.get('program', c.program), this.get('shader', c.shader)); },
    bindAttribLocation(gl, c) {
      gl.bindAttribLocation(this.get('program', c.program), c.index, String(c.name));
    },
    linkProgram(gl, c) {
      const p = this.get('program', c.program);
      gl.linkProgram(p);
      if (!gl.getProgramParameter(p, gl.LINK_STATUS)) {
        throw new Error('the browser does not link it: ' + gl.getProgramInfoLog(p));
      }
    },
    deleteShader(gl, c) { gl.deleteShader(this.get('shader', c.shader)); },
    useProgram(gl, c) { gl.useProgram(this.get('program', c.program)); },
    deleteProgram(gl, c) { gl.deleteProgram(this.get('program', c.program)); },
    getUniformLocation(gl, c) {
      const loc = gl.getUniformLocation(this.get('program', c.program), String(c.name));
      if (loc === null) {
        throw new Error('uniform ' + c.name + ' is not active in the browser\'s program (it was in the emulator\'s)');
      }
      this.objects.location.set(integer(c.ret, 'location id'), loc);
    },
    uniform1i(gl, c) { gl.uniform1i(this.get('location', c.location), c.value); },
    uniform1f(gl, c) { gl.uniform1f(this.get('location', c.location), c.value); },
    uniform2f(gl, c) { gl.uniform2f(this.get('location', c.location), c.value[0], c.value[1]); },
    uniform3f(gl, c) {
      gl.uniform3f(this.get('location', c.location), c.value[0], c.value[1], c.value[2]);
    },
    uniform4f(gl, c) {
      gl.uniform4f(this.get('location', c.location), c.value[0], c.value[1], c.value[2], c.value[3]);
    },
    uniform3fv(gl, c) { gl.uniform3fv(this.get('location', c.location), new Float32Array(c.value)); },
    uniformMatrix3fv(gl, c) {
      gl.uniformMatrix3fv(this.get('location', c.location), c.transpose, new Float32Array(c.value));
    },
    uniformMatrix4fv(gl, c) {
      gl.uniformMatrix4fv(this.get('location', c.location), c.transpose, new Float32Array(c.value));
    },
    drawArrays(gl, c) { gl.drawArrays(c.mode, c.first, c.count); },
    drawElements(gl, c) { gl.drawElements(c.mode, c.count, c.type, c.offset); },
    drawArraysInstancedANGLE(gl, c) {
      this.extension('ANGLE_instanced_arrays').drawArraysInstancedANGLE(c.mode, c.first, c.count,
        c.primcount);
    },
    readPixels(gl, c) {
      const n = integer(c.width, 'width') * integer(c.height, 'height') * 4;
      gl.readPixels(c.x, c.y, c.width, c.height, c.format, c.type,
        c.type === gl.FLOAT ? new Float32Array(n) : new Uint8Array(n));
    },
    passEnd(gl, c) { return this.passEnd(gl, c); },
  };

  // The calls of each context's traces: a call of the other context's is refused, as an
  // unknown one is (WebGL 1's extension calls are not WebGL 2's; WebGL 2's calls are not WebGL
  // 1's).
  const COMMON_CALLS = [
    'getExtension', 'viewport', 'clearColor', 'clearDepth', 'clear', 'enable', 'disable',
    'depthFunc', 'depthMask', 'cullFace', 'blendFunc', 'finish', 'pixelStorei',
    'createBuffer', 'bindBuffer', 'bufferData', 'deleteBuffer', 'vertexAttribPointer',
    'enableVertexAttribArray', 'disableVertexAttribArray',
    'createTexture', 'activeTexture', 'bindTexture', 'texImage2D', 'texParameteri', 'deleteTexture',
    'createFramebuffer', 'bindFramebuffer', 'framebufferTexture2D', 'checkFramebufferStatus',
    'deleteFramebuffer', 'createRenderbuffer', 'bindRenderbuffer', 'renderbufferStorage',
    'framebufferRenderbuffer', 'deleteRenderbuffer',
    'createShader', 'shaderSource', 'compileShader', 'createProgram', 'attachShader',
    'bindAttribLocation', 'linkProgram', 'deleteShader', 'useProgram', 'deleteProgram',
    'getUniformLocation', 'uniform1i', 'uniform1f', 'uniform2f', 'uniform3f', 'uniform4f',
    'uniform3fv', 'uniformMatrix3fv', 'uniformMatrix4fv',
    'drawArrays', 'drawElements', 'readPixels', 'passEnd',
  ];
  const KNOWN = {
    webgl1: new Set(COMMON_CALLS.concat([
      'vertexAttribDivisorANGLE', 'drawBuffersWEBGL', 'drawArraysInstancedANGLE',
    ])),
    webgl2: new Set(COMMON_CALLS.concat([
      'createVertexArray', 'bindVertexArray', 'texStorage2D', 'texStorage3D',
      'framebufferTextureLayer', 'drawBuffers', 'readBuffer', 'transformFeedbackVaryings',
      'drawElementsInstanced',
    ])),
  };

  async function replay(url) {
    status('Replaying ' + url + ' …');
    const trace = await (await fetchOk(url)).json();
    if (trace === null || trace.format !== TRACE_FORMAT || trace.version !== TRACE_VERSION) {
      throw new Error(url + ' is not a ' + TRACE_FORMAT + ' trace of version ' + TRACE_VERSION);
    }
    if (!Object.prototype.hasOwnProperty.call(CONTEXTS, trace.webgl)) {
      throw new Error(url + ': webgl is ' + JSON.stringify(trace.webgl) +
        ', not "webgl1" or "webgl2"');
    }
    if (!Array.isArray(trace.calls)) throw new Error(url + ': no list of calls');
    const result = await new Replay(trace, url).run();
    const problems = result.webgl_errors.length + result.failures.length;
    status('Replayed ' + result.calls + ' calls: ' + (problems === 0
      ? 'no WebGL error.'
      : result.webgl_errors.length + ' WebGL errors, ' + result.failures.length + ' failed calls.'));
    show(JSON.stringify(result, null, 2));
    if (reporting) await post('done', JSON.stringify(result), 'application/json');
  }

  async function main() {
    if (params.has('caps')) return showCapabilities();
    const trace = params.get('trace');
    if (trace !== null) return replay(new URL(trace, location.href));
    status('Open this page as replay.html?caps (this browser\'s WebGL 1 capabilities) or ' +
      'replay.html?trace=URL (replay a portloss WebGL 1 or WebGL 2 trace).');
  }

  // The page cannot run (no WebGL, no trace, a broken trace): say so, and tell the server.
  async function fatal(e) {
    const message = String(e && e.message || e);
    status('The page could not run: ' + message);
    if (reporting) {
      try { await post('done', JSON.stringify({ fatal: message }), 'application/json'); } catch (_) { /* nobody to tell */ }
    }
  }

  window.addEventListener('unhandledrejection', (ev) => fatal(ev.reason));
  main().catch(fatal);
})();
