// plm-serve client: the 2x2 grid of walkers in WebGL2. Each walker is a
// capsule figure (a cylinder and two spheres per bone) posed from the loop
// frames the server computed (GET /api/v1/stimuli: joint and end-site
// positions in metres, Y up, the figure facing +Z), lit as wood under a key
// and a fill light, on a floor disc, seen through the study's camera.
'use strict';

const PlmRender = (() => {
  const VS = `#version 300 es
in vec3 a_pos;
in vec3 a_nrm;
uniform mat4 u_vp;
uniform vec3 u_a, u_b;
uniform float u_r;
uniform int u_kind;  // 0 cylinder from u_a to u_b, 1 sphere at u_a, 2 floor disc under u_a
out vec3 v_n, v_w;
void main() {
  vec3 p, n;
  if (u_kind == 0) {
    vec3 d = u_b - u_a;
    float len = max(length(d), 1e-6);
    vec3 y = d / len;
    vec3 t = abs(y.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 x = normalize(cross(t, y));
    vec3 z = cross(x, y);
    p = u_a + x * (a_pos.x * u_r) + y * (a_pos.y * len) + z * (a_pos.z * u_r);
    n = x * a_nrm.x + y * a_nrm.y + z * a_nrm.z;
  } else if (u_kind == 1) {
    p = u_a + a_pos * u_r;
    n = a_nrm;
  } else {
    p = vec3(u_a.x + a_pos.x * u_r, 0.0, u_a.z + a_pos.z * u_r);
    n = vec3(0.0, 1.0, 0.0);
  }
  v_n = n;
  v_w = p;
  gl_Position = u_vp * vec4(p, 1.0);
}`;
  const FS = `#version 300 es
precision mediump float;
precision highp int;  // u_kind is shared with the vertex shader (highp there)
in vec3 v_n, v_w;
uniform vec3 u_color, u_eye;
uniform int u_kind;
out vec4 o;
void main() {
  if (u_kind == 2) { o = vec4(u_color, 1.0); return; }
  vec3 n = normalize(v_n);
  vec3 key = normalize(vec3(0.45, 0.8, 0.55)), fill = normalize(vec3(-0.6, 0.35, -0.3));
  float d = 0.28 + 0.62 * max(dot(n, key), 0.0) + 0.22 * max(dot(n, fill), 0.0);
  vec3 h = normalize(key + normalize(u_eye - v_w));
  float s = 0.18 * pow(max(dot(n, h), 0.0), 28.0);
  o = vec4(min(u_color * d + vec3(s), vec3(1.0)), 1.0);
}`;

  function compile(gl, type, src) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src);
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }

  // Unit meshes: cylinder (radius 1, y from 0 to 1), sphere (radius 1), disc (radius 1, in xz).
  function cylinder(n) {
    const v = [];
    for (let i = 0; i < n; ++i) {
      const a0 = (2 * Math.PI * i) / n, a1 = (2 * Math.PI * (i + 1)) / n;
      const c0 = Math.cos(a0), s0 = Math.sin(a0), c1 = Math.cos(a1), s1 = Math.sin(a1);
      const quad = [[c0, 0, s0], [c1, 0, s1], [c1, 1, s1], [c0, 0, s0], [c1, 1, s1], [c0, 1, s0]];
      for (const [x, y, z] of quad) v.push(x, y, z, x, 0, z);
    }
    return new Float32Array(v);
  }
  function sphere(rings, segs) {
    const v = [];
    const at = (r, s) => {
      const th = (Math.PI * r) / rings, ph = (2 * Math.PI * s) / segs;
      return [Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph)];
    };
    for (let r = 0; r < rings; ++r)
      for (let s = 0; s < segs; ++s)
        for (const p of [at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s), at(r + 1, s + 1), at(r, s + 1)])
          v.push(p[0], p[1], p[2], p[0], p[1], p[2]);
    return new Float32Array(v);
  }
  function disc(n) {
    const v = [];
    for (let i = 0; i < n; ++i) {
      const a0 = (2 * Math.PI * i) / n, a1 = (2 * Math.PI * (i + 1)) / n;
      v.push(0, 0, 0, 0, 1, 0, Math.cos(a0), 0, Math.sin(a0), 0, 1, 0, Math.cos(a1), 0, Math.sin(a1), 0, 1, 0);
    }
    return new Float32Array(v);
  }

  function lookAt(eye, target) {
    const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    const norm = (a) => { const l = Math.hypot(a[0], a[1], a[2]); return [a[0] / l, a[1] / l, a[2] / l]; };
    const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const f = norm(sub(target, eye)), s = norm(cross(f, [0, 1, 0])), u = cross(s, f);
    return [s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, -dot(s, eye), -dot(u, eye), dot(f, eye), 1];
  }
  function perspective(fovDeg, aspect, near, far) {
    const f = 1 / Math.tan((fovDeg * Math.PI) / 360);
    return [f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) / (near - far), -1, 0, 0, (2 * far * near) / (near - far), 0];
  }
  function multiply(a, b) {  // column-major a * b
    const o = new Array(16).fill(0);
    for (let c = 0; c < 4; ++c) for (let r = 0; r < 4; ++r) for (let k = 0; k < 4; ++k) o[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
    return new Float32Array(o);
  }

  function decodePositions(b64) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }

  function create(canvas) {
    const gl = canvas.getContext('webgl2', { antialias: true, alpha: false });
    if (!gl) return null;
    const prog = gl.createProgram();
    gl.attachShader(prog, compile(gl, gl.VERTEX_SHADER, VS));
    gl.attachShader(prog, compile(gl, gl.FRAGMENT_SHADER, FS));
    gl.linkProgram(prog);
    if (!gl.getProgramParameter(prog, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(prog));
    const u = {};
    for (const n of ['u_vp', 'u_a', 'u_b', 'u_r', 'u_kind', 'u_color', 'u_eye']) u[n] = gl.getUniformLocation(prog, n);
    const mesh = (data) => {
      const vao = gl.createVertexArray();
      gl.bindVertexArray(vao);
      const buf = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buf);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
      const pos = gl.getAttribLocation(prog, 'a_pos'), nrm = gl.getAttribLocation(prog, 'a_nrm');
      gl.enableVertexAttribArray(pos);
      gl.vertexAttribPointer(pos, 3, gl.FLOAT, false, 24, 0);
      gl.enableVertexAttribArray(nrm);
      gl.vertexAttribPointer(nrm, 3, gl.FLOAT, false, 24, 12);
      return { vao, count: data.length / 6 };
    };
    const meshes = { cylinder: mesh(cylinder(20)), sphere: mesh(sphere(10, 16)), disc: mesh(disc(40)) };
    let set = null;

    // The study's set and look (the server's stimulus payload).
    function load(payload) {
      const walkers = new Map();
      for (const w of payload.walkers) walkers.set(w.id, { ...w, xyz: decodePositions(w.positions) });
      set = { ...payload, walkers };
    }

    // Point positions of walker `id` at `t` seconds into the trial from start `phase` (fraction of a cycle).
    function pose(id, phase, t) {
      const w = set.walkers.get(id);
      const n = set.points * 3;
      const x = (((phase * w.frames + t * w.frame_rate) % w.frames) + w.frames) % w.frames;
      const i0 = Math.floor(x) % w.frames, i1 = (i0 + 1) % w.frames, a = x - Math.floor(x);
      const out = new Float32Array(n);
      for (let k = 0; k < n; ++k) out[k] = (1 - a) * w.xyz[i0 * n + k] + a * w.xyz[i1 * n + k];
      return out;
    }

    function drawWalker(p, vp) {
      const c = set.colours;
      gl.uniform1i(u.u_kind, 2);
      gl.uniform3f(u.u_a, p[0], 0, p[2]);
      gl.uniform1f(u.u_r, 0.45);
      gl.uniform3fv(u.u_color, c.floor);
      gl.bindVertexArray(meshes.disc.vao);
      gl.drawArrays(gl.TRIANGLES, 0, meshes.disc.count);
      gl.uniform3fv(u.u_color, c.wood);
      for (const [a, b, r] of set.capsules) {
        gl.uniform3f(u.u_a, p[a * 3], p[a * 3 + 1], p[a * 3 + 2]);
        gl.uniform3f(u.u_b, p[b * 3], p[b * 3 + 1], p[b * 3 + 2]);
        gl.uniform1f(u.u_r, r);
        gl.uniform1i(u.u_kind, 0);
        gl.bindVertexArray(meshes.cylinder.vao);
        gl.drawArrays(gl.TRIANGLES, 0, meshes.cylinder.count);
        gl.uniform1i(u.u_kind, 1);
        gl.bindVertexArray(meshes.sphere.vao);
        for (const q of [a, b]) {
          gl.uniform3f(u.u_a, p[q * 3], p[q * 3 + 1], p[q * 3 + 2]);
          gl.drawArrays(gl.TRIANGLES, 0, meshes.sphere.count);
        }
      }
    }

    // One frame of a trial: the four walkers `t` seconds after onset, selected quadrants framed.
    function draw(trial, t, selected) {
      const dpr = window.devicePixelRatio || 1;
      const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
      if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
      const c = set.colours, cam = set.camera;
      gl.useProgram(prog);
      gl.enable(gl.SCISSOR_TEST);
      gl.enable(gl.DEPTH_TEST);
      gl.disable(gl.CULL_FACE);  // depth testing alone hides the far sides; the meshes are tiny
      const yaw = (cam.yaw_deg * Math.PI) / 180;
      const eye = [cam.distance_m * Math.sin(yaw), cam.height_m, cam.distance_m * Math.cos(yaw)];
      gl.uniform3fv(u.u_eye, eye);
      const qw = Math.floor(w / 2), qh = Math.floor(h / 2), border = Math.max(4, Math.round(6 * dpr));
      for (let pos = 0; pos < 4; ++pos) {
        // GL's origin is bottom-left, position 0 is top-left; odd sizes leave no gap between quadrants.
        const x = pos % 2 ? qw : 0, y = pos < 2 ? qh : 0;
        const vw = pos % 2 ? w - qw : qw, vh = pos < 2 ? h - qh : qh;
        gl.scissor(x, y, vw, vh);
        gl.clearColor(...(selected[pos] ? c.selection : c.background), 1);
        gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
        if (selected[pos]) {
          gl.scissor(x + border, y + border, vw - 2 * border, vh - 2 * border);
          gl.clearColor(...c.background, 1);
          gl.clear(gl.COLOR_BUFFER_BIT);
        }
        gl.viewport(x, y, vw, vh);
        const p = pose(trial.walkers[pos], trial.phases[pos], t);
        // The camera looks at the walker's own vertical axis (walk in place: near the origin).
        const vp = multiply(perspective(cam.fov_deg, vw / vh, 0.05, 50), lookAt(eye, [0, cam.target_height_m, 0]));
        gl.uniformMatrix4fv(u.u_vp, false, vp);
        drawWalker(p, vp);
      }
    }

    // Screen position (0..3) under a point in CSS pixels of the canvas.
    function quadrantAt(x, y) {
      const w = canvas.clientWidth, h = canvas.clientHeight;
      if (x < 0 || y < 0 || x >= w || y >= h) return -1;
      return (y < h / 2 ? 0 : 2) + (x < w / 2 ? 0 : 1);
    }

    return { load, draw, quadrantAt, renderer: gl.getParameter(gl.RENDERER) };
  }

  return { create };
})();
