// nwaymorph studio: textured parts through WebGL. Plain JavaScript, no library, no build step.
//
// One offscreen WebGL canvas renders one textured part at a time: its triangle mesh plus a
// skirt 1.5 device pixels wide (as the renderer, src/nwaymorph_fmt/render/raster.py), every
// pose's texture sampled at its own rest uv and summed with the frame's texture weights in the
// fragment shader, premultiplied. studio.js then draws that canvas onto the 2D preview inside
// the part's anti-aliased outline clip, with the part's opacity, in the part's place in the
// draw order (vector parts stay canvas-2D paths), so mixed rigs composite as the renderer does.
//
// Per part, made once: the index buffer (triangles + skirt), one uv buffer per pose (rest uv
// normalised by the image's declared size; only the skirt's tail is rewritten per frame).
// Per frame: the positions (Float32, bufferSubData) and the skirt's uv tails. Per image, once:
// the texture (premultiplied on upload, sampled bilinear like the renderer).
"use strict";

const StudioGL = (() => {
  const SKIRT_PX = 1.5;

  function shaderSources(k) {
    const idx = [...Array(k).keys()];
    const vs = `
attribute vec2 a_pos;
${idx.map((i) => `attribute vec2 a_uv${i}; varying vec2 v_uv${i};`).join("\n")}
uniform vec3 u_row0, u_row1;   // canvas units -> device pixels: the 2D context's transform
uniform vec2 u_size;           // drawing buffer size in pixels
void main() {
  vec3 p = vec3(a_pos, 1.0);
  vec2 px = vec2(dot(u_row0, p), dot(u_row1, p));
  gl_Position = vec4(px.x / u_size.x * 2.0 - 1.0, 1.0 - px.y / u_size.y * 2.0, 0.0, 1.0);
${idx.map((i) => `  v_uv${i} = a_uv${i};`).join("\n")}
}`;
    const fs = `
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
${idx.map((i) => `uniform sampler2D u_tex${i}; varying vec2 v_uv${i};`).join("\n")}
uniform float u_w[${k}];
void main() {
  gl_FragColor = ${idx.map((i) => `u_w[${i}] * texture2D(u_tex${i}, v_uv${i})`).join(" + ")};
}`;
    return [vs, fs];
  }

  function compile(gl, type, src) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src); gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error("shader: " + gl.getShaderInfoLog(s));
    return s;
  }

  // boundary edges a -> b with the third vertex c of their triangle (render/raster.boundary_edges)
  function boundaryEdges(tris, loops) {
    const third = new Map(), key = (a, b) => a * 0x100000 + b;
    for (const [a, b, c] of tris) { third.set(key(a, b), c); third.set(key(b, c), a); third.set(key(c, a), b); }
    const out = [];
    for (const loop of loops || []) {
      for (let k = 0; k < loop.length; k++) {
        const a = loop[k], b = loop[(k + 1) % loop.length], c = third.get(key(a, b));
        if (c !== undefined) out.push(a, b, c);
      }
    }
    return Int32Array.from(out);
  }

  class Renderer {
    constructor(canvas, gl, webgl2) {
      this.canvas = canvas; this.gl = gl; this.webgl2 = webgl2;
      this.programs = new Map(); this.textures = new Map(); this.meshes = new WeakMap();
      this.uint32 = webgl2 || !!gl.getExtension("OES_element_index_uint");
      const units = gl.getParameter(gl.MAX_TEXTURE_IMAGE_UNITS), attribs = gl.getParameter(gl.MAX_VERTEX_ATTRIBS);
      const varyings = gl.getParameter(gl.MAX_VARYING_VECTORS);
      this.slots = Math.max(1, Math.min(8, units, attribs - 1, varyings));
      this.lost = false; this.profile = false; this.timing = null;
      canvas.addEventListener("webglcontextlost", (e) => { e.preventDefault(); this.lost = true; });
      gl.disable(gl.DEPTH_TEST);
      gl.enable(gl.BLEND); gl.blendFunc(gl.ONE, gl.ONE);   // passes add, like the renderer's kPlus
      gl.pixelStorei(gl.UNPACK_PREMULTIPLY_ALPHA_WEBGL, true);
      gl.pixelStorei(gl.UNPACK_COLORSPACE_CONVERSION_WEBGL, gl.NONE);
      this.program(1);   // fails here, not mid-frame, if the shaders cannot be built
    }

    program(k) {
      let p = this.programs.get(k);
      if (p) return p;
      const gl = this.gl, [vs, fs] = shaderSources(k), prog = gl.createProgram();
      gl.attachShader(prog, compile(gl, gl.VERTEX_SHADER, vs));
      gl.attachShader(prog, compile(gl, gl.FRAGMENT_SHADER, fs));
      gl.linkProgram(prog);
      if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error("program: " + gl.getProgramInfoLog(prog));
      p = { prog, pos: gl.getAttribLocation(prog, "a_pos"), uv: [], tex: [],
            w: gl.getUniformLocation(prog, "u_w"), row0: gl.getUniformLocation(prog, "u_row0"),
            row1: gl.getUniformLocation(prog, "u_row1"), size: gl.getUniformLocation(prog, "u_size") };
      for (let i = 0; i < k; i++) {
        p.uv.push(gl.getAttribLocation(prog, `a_uv${i}`)); p.tex.push(gl.getUniformLocation(prog, `u_tex${i}`));
      }
      this.programs.set(k, p);
      return p;
    }

    // the image's texture, uploaded on first use (and again only if the image object changes)
    texture(id, img) {
      const gl = this.gl;
      let t = this.textures.get(id);
      if (t && t.img === img) return t;
      if (!t) { t = { tex: gl.createTexture(), img: null }; this.textures.set(id, t); }
      t.img = img;
      gl.bindTexture(gl.TEXTURE_2D, t.tex);
      gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, gl.RGBA, gl.UNSIGNED_BYTE, img);
      // bilinear at every scale, no mipmaps: what the renderer's drawVertices samples (skia
      // ignores the mipmaps of an image shader under vertex texture coordinates; checked)
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      return t;
    }

    mesh(part, V) {
      let m = this.meshes.get(part);
      if (m && m.nv === V) return m;
      const gl = this.gl, tris = part.triangles;
      const nv = V;
      const edges = boundaryEdges(tris, part.boundary), E = edges.length / 3, total = nv + 2 * E;
      if (total > 65535 && !this.uint32) return null;
      const Index = total > 65535 ? Uint32Array : Uint16Array, idx = new Index(3 * tris.length + 6 * E);
      let o = 0;
      for (const t of tris) { idx[o++] = t[0]; idx[o++] = t[1]; idx[o++] = t[2]; }
      for (let e = 0; e < E; e++) {
        const a = edges[3 * e], b = edges[3 * e + 1], base = nv + 2 * e;
        idx[o++] = a; idx[o++] = b; idx[o++] = base + 1; idx[o++] = a; idx[o++] = base + 1; idx[o++] = base;
      }
      const index = gl.createBuffer();
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, index); gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, idx, gl.STATIC_DRAW);
      const position = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, position); gl.bufferData(gl.ARRAY_BUFFER, total * 8, gl.DYNAMIC_DRAW);
      m = { nv, E, edges, total, count: idx.length, type: Index === Uint32Array ? gl.UNSIGNED_INT : gl.UNSIGNED_SHORT,
            index, position, xy: new Float32Array(2 * total), lam: new Float64Array(4 * E), uvs: new Map() };
      this.meshes.set(part, m);
      return m;
    }

    // a pose's uv buffer: rest uv / the image's declared size (so [0, 1] whatever its file size)
    uvBuffer(m, pose, tex, asset) {
      let b = m.uvs.get(pose);
      if (b && b.tex === tex) return b;
      const gl = this.gl, data = new Float32Array(2 * m.total), sx = 1 / asset.width, sy = 1 / asset.height;
      tex.uv.forEach(([u, v], i) => { data[2 * i] = u * sx; data[2 * i + 1] = v * sy; });
      b = { tex, data, buffer: gl.createBuffer() };
      gl.bindBuffer(gl.ARRAY_BUFFER, b.buffer); gl.bufferData(gl.ARRAY_BUFFER, data, gl.DYNAMIC_DRAW);
      m.uvs.set(pose, b);
      return b;
    }

    // the skirt's points (appended to m.xy) and their barycentric (lambda_b, lambda_c) in their
    // edge's triangle, for this frame's vertices (render/raster.skirt)
    skirt(m, verts, width) {
      const xy = m.xy, lam = m.lam, edges = m.edges;
      for (let i = 0; i < m.nv; i++) { const p = verts[i]; xy[2 * i] = p[0]; xy[2 * i + 1] = p[1]; }
      for (let e = 0; e < m.E; e++) {
        const A = verts[edges[3 * e]], B = verts[edges[3 * e + 1]], C = verts[edges[3 * e + 2]];
        const dx = B[0] - A[0], dy = B[1] - A[1], cx = C[0] - A[0], cy = C[1] - A[1];
        const l = Math.hypot(dx, dy) || 1e-300;
        let nx = dy / l, ny = -dx / l;
        if (nx * cx + ny * cy > 0) { nx = -nx; ny = -ny; }
        const o = 2 * (m.nv + 2 * e), det = dx * cy - dy * cx;
        const ok = Math.abs(det) > 1e-12 * Math.max(dx * dx + dy * dy, 1e-300);
        for (let k = 0; k < 2; k++) {
          const px = (k ? B[0] : A[0]) + width * nx, py = (k ? B[1] : A[1]) + width * ny;
          xy[o + 2 * k] = px; xy[o + 2 * k + 1] = py;
          const rx = px - A[0], ry = py - A[1];
          lam[4 * e + 2 * k] = ok ? (rx * cy - ry * cx) / det : k;     // lambda_b
          lam[4 * e + 2 * k + 1] = ok ? (dx * ry - dy * rx) / det : 0;  // lambda_c
        }
      }
    }

    skirtUv(m, b) {
      const d = b.data, edges = m.edges, lam = m.lam, o = 2 * m.nv;
      for (let e = 0; e < m.E; e++) {
        const a = 2 * edges[3 * e], bb = 2 * edges[3 * e + 1], c = 2 * edges[3 * e + 2];
        for (let k = 0; k < 2; k++) {
          const lb = lam[4 * e + 2 * k], lc = lam[4 * e + 2 * k + 1], q = o + 4 * e + 2 * k;
          d[q] = d[a] + lb * (d[bb] - d[a]) + lc * (d[c] - d[a]);
          d[q + 1] = d[a + 1] + lb * (d[bb + 1] - d[a + 1]) + lc * (d[c + 1] - d[a + 1]);
        }
      }
      const gl = this.gl;
      gl.bindBuffer(gl.ARRAY_BUFFER, b.buffer);
      gl.bufferSubData(gl.ARRAY_BUFFER, 4 * o, d.subarray(o));
    }

    // Render a textured part's blended mesh into this canvas, sized W x H device pixels, under
    // the 2D transform m (canvas units -> device pixels). passes: [{pose, tex, asset, img, w}]
    // with weights already clipped and renormalised. Returns the device-pixel box drawn
    // ([x, y, w, h], integers, inside the canvas) or null when nothing was drawn.
    draw(part, pf, passes, W, H, m) {
      if (this.lost) return null;
      const t0 = this.profile ? performance.now() : 0;
      const gl = this.gl, mesh = this.mesh(part, pf.vertices.length);
      if (!mesh) return null;
      if (this.canvas.width !== W || this.canvas.height !== H) { this.canvas.width = W; this.canvas.height = H; }
      const scale = Math.hypot(m.a, m.b) || 1;
      this.skirt(mesh, pf.vertices, SKIRT_PX / scale);
      let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
      const xy = mesh.xy;
      for (let i = 0; i < xy.length; i += 2) {
        const x = m.a * xy[i] + m.c * xy[i + 1] + m.e, y = m.b * xy[i] + m.d * xy[i + 1] + m.f;
        if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y;
      }
      x0 = Math.max(0, Math.floor(x0)); y0 = Math.max(0, Math.floor(y0));
      x1 = Math.min(W, Math.ceil(x1)); y1 = Math.min(H, Math.ceil(y1));
      if (!(x1 > x0 && y1 > y0)) return null;
      gl.viewport(0, 0, W, H);
      gl.enable(gl.SCISSOR_TEST); gl.scissor(x0, H - y1, x1 - x0, y1 - y0);   // GL rows go up
      gl.clearColor(0, 0, 0, 0); gl.clear(gl.COLOR_BUFFER_BIT);
      gl.bindBuffer(gl.ARRAY_BUFFER, mesh.position); gl.bufferSubData(gl.ARRAY_BUFFER, 0, xy);
      gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, mesh.index);
      const used = passes.map((p) => ({ p, b: this.uvBuffer(mesh, p.pose, p.tex, p.asset), t: this.texture(p.tex.image, p.img) }));
      for (const u of used) this.skirtUv(mesh, u.b);
      const t1 = this.profile ? performance.now() : 0;
      for (let s = 0; s < used.length; s += this.slots) {   // more poses than texture slots: add passes
        const group = used.slice(s, s + this.slots), prog = this.program(group.length);
        gl.useProgram(prog.prog);
        gl.uniform3f(prog.row0, m.a, m.c, m.e); gl.uniform3f(prog.row1, m.b, m.d, m.f);
        gl.uniform2f(prog.size, W, H);
        gl.uniform1fv(prog.w, Float32Array.from(group, (u) => u.p.w));
        gl.bindBuffer(gl.ARRAY_BUFFER, mesh.position);
        gl.enableVertexAttribArray(prog.pos); gl.vertexAttribPointer(prog.pos, 2, gl.FLOAT, false, 0, 0);
        group.forEach((u, i) => {
          gl.activeTexture(gl.TEXTURE0 + i); gl.bindTexture(gl.TEXTURE_2D, u.t.tex); gl.uniform1i(prog.tex[i], i);
          gl.bindBuffer(gl.ARRAY_BUFFER, u.b.buffer);
          gl.enableVertexAttribArray(prog.uv[i]); gl.vertexAttribPointer(prog.uv[i], 2, gl.FLOAT, false, 0, 0);
        });
        gl.drawElements(gl.TRIANGLES, mesh.count, mesh.type, 0);
        group.forEach((u, i) => gl.disableVertexAttribArray(prog.uv[i]));
      }
      gl.disable(gl.SCISSOR_TEST);
      if (this.profile) {   // a 1-pixel read waits for the draw (gl.finish() does not, in Chromium)
        gl.readPixels(x0, H - y1, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
        const t2 = performance.now();
        this.timing = { prepare: t1 - t0, gl: t2 - t1 };
      }
      return [x0, y0, x1 - x0, y1 - y0];
    }
  }

  // A renderer on a new offscreen canvas, or null without WebGL. The page's URL can ask for
  // canvas 2D (?webgl=0) or WebGL 1 (?webgl=1), to compare or to test the fallbacks.
  function create() {
    const ask = (location.search.match(/[?&]webgl=([01])(&|$)/) || [])[1];
    if (ask === "0") return null;
    const canvas = document.createElement("canvas");
    const opts = { alpha: true, premultipliedAlpha: true, antialias: false, depth: false, stencil: false,
                   preserveDrawingBuffer: false };
    let gl = ask === "1" ? null : canvas.getContext("webgl2", opts), webgl2 = !!gl;
    if (!gl) gl = canvas.getContext("webgl", opts);
    if (!gl) return null;
    try { return new Renderer(canvas, gl, webgl2); } catch (e) { console.warn("WebGL unusable:", e); return null; }
  }

  return { create, boundaryEdges };
})();
