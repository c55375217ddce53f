// plm-serve client: the 2x2 grid of walkers in WebGL2, drawn as the lab
// draws it (experiment/gl/mannequin_renderer.cpp, screen_painter.cpp). The
// server sends the lab's wooden mannequin as data (GET /api/v1/stimuli,
// serve/stimulus_payload.h): its unit meshes, its parts (tapered limb
// segments, ellipsoids on joints), the light and the lab's own GLSL shaders;
// this file only places the parts on each frame's joint poses, as
// build_mannequin_instances() in experiment/mannequin_model.cpp does, and
// draws them through the study's camera. No second build toolchain: the
// figure is the same by construction, and tests/serve/browser_test compares
// the two renderers' images.
'use strict';

const PlmRender = (() => {
  const INSTANCE_FLOATS = 20;  // kInstanceFloats (experiment/mannequin_model.h)

  function decode(b64, Type) {
    const bin = atob(b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; ++i) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  // The lab's shaders are GLSL 3.30; GLSL ES 3.00 differs only in the
  // version line and needs a default float precision in fragment shaders.
  function compile(gl, type, src) {
    const s = gl.createShader(type);
    gl.shaderSource(s, src.replace(/^#version 330 core\n/, '#version 300 es\nprecision highp float;\n'));
    gl.compileShader(s);
    if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(s));
    return s;
  }

  function program(gl, vs, fs) {
    const p = gl.createProgram();
    gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vs));
    gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fs));
    gl.linkProgram(p);
    if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(p));
    return p;
  }

  // ---- small vector maths (arrays of 3; quaternions [w, x, y, z]) ----
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const norm = (a) => Math.hypot(a[0], a[1], a[2]);
  const unit = (a) => { const l = norm(a); return [a[0] / l, a[1] / l, a[2] / l]; };
  // Rotation matrix columns of a unit quaternion.
  function quatColumns(q) {
    const [w, x, y, z] = q;
    return [[1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)],
            [2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)],
            [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)]];
  }
  const apply = (R, v) => [R[0][0] * v[0] + R[1][0] * v[1] + R[2][0] * v[2],
                           R[0][1] * v[0] + R[1][1] * v[1] + R[2][1] * v[2],
                           R[0][2] * v[0] + R[1][2] * v[1] + R[2][2] * v[2]];
  // Eigen's unitOrthogonal() for 3-vectors.
  function unitOrthogonal(v) {
    const small = (a, b) => Math.abs(a) <= Math.abs(b) * 1e-5;
    if (!small(v[0], v[2]) || !small(v[1], v[2])) { const n = Math.hypot(v[0], v[1]); return [-v[1] / n, v[0] / n, 0]; }
    const n = Math.hypot(v[2], v[1]);
    return [0, -v[2] / n, v[1] / n];
  }

  function lookAt(eye, target) {
    const f = unit(sub(target, eye)), s = unit(cross(f, [0, 1, 0])), u = cross(s, f);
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
  const rotate3 = (m, v) => [m[0] * v[0] + m[4] * v[1] + m[8] * v[2], m[1] * v[0] + m[5] * v[1] + m[9] * v[2],
                             m[2] * v[0] + m[6] * v[1] + m[10] * v[2]];

  // ---- the instances of one pose (build_mannequin_instances) ----
  function putInstance(o, at, R, t, sx, sy, sz, taper, seed, shade) {
    for (let c = 0; c < 3; ++c) {
      o[at + 4 * c] = R[c][0]; o[at + 4 * c + 1] = R[c][1]; o[at + 4 * c + 2] = R[c][2]; o[at + 4 * c + 3] = t[c];
    }
    o[at + 12] = sx; o[at + 13] = sy; o[at + 14] = sz; o[at + 15] = taper;
    o[at + 16] = seed; o[at + 17] = shade; o[at + 18] = 0; o[at + 19] = 0;
  }

  function buildInstances(m, P, Q, floorColour, out) {
    m.segments.forEach(([from, to, r0, r1, shade], i) => {
      const d = sub(P[to], P[from]);
      const len = norm(d);
      const y = len > 1e-9 ? [d[0] / len, d[1] / len, d[2] / len] : [0, 1, 0];
      let x = quatColumns(Q[from])[0];
      const k = dot(x, y);
      x = [x[0] - k * y[0], x[1] - k * y[1], x[2] - k * y[2]];
      x = norm(x) < 1e-6 ? unitOrthogonal(y) : unit(x);
      putInstance(out.cylinder, i * INSTANCE_FLOATS, [x, y, cross(x, y)], P[from], r0, len, r0, r1 / r0, i * 0.61, shade);
    });
    m.blobs.forEach(([joint, cx, cy, cz, rx, ry, rz, shade], i) => {
      const R = quatColumns(Q[joint]);
      const o = apply(R, [cx, cy, cz]);
      const c = [P[joint][0] + o[0], P[joint][1] + o[1], P[joint][2] + o[2]];
      const big = i < m.big_blobs;
      putInstance(big ? out.sphere : out.ball, (big ? i : i - m.big_blobs) * INSTANCE_FLOATS, R, c, rx, ry, rz, 1,
                  i * 0.43, shade);
    });
    // Floor: the faint disc, a soft shadow under the pelvis and one under each foot that fades as it lifts.
    let n = 0;
    const putFloor = (cx, cz, rx, rz, rgb, a, hard) => {
      const o = out.floor, at = (n++) * INSTANCE_FLOATS;
      o[at] = cx; o[at + 1] = cz; o[at + 2] = rx; o[at + 3] = rz;
      o[at + 4] = rgb[0]; o[at + 5] = rgb[1]; o[at + 6] = rgb[2]; o[at + 7] = a; o[at + 8] = hard;
    };
    putFloor(0, 0, 0.62, 0.62, floorColour, 0.6, 0.85);
    const pelvis = P[m.joint.pelvis];
    putFloor(pelvis[0], pelvis[2], 0.28, 0.24, [0, 0, 0], 0.22, 0);
    for (const f of [m.joint.foot_l, m.joint.foot_r]) {
      const o = apply(quatColumns(Q[f]), [0, 0, 0.06]);
      const lift = Math.min(Math.max(P[f][1] - 0.08, 0), 0.3) / 0.3;
      putFloor(P[f][0] + o[0], P[f][2] + o[2], 0.09, 0.15, [0, 0, 0], 0.45 * (1 - lift), 0);
    }
  }

  function create(canvas) {
    // No multisampling: the lab's window has none either.
    const gl = canvas.getContext('webgl2', { antialias: false, alpha: false });
    if (!gl) return null;
    let set = null, look = null;

    // The study's set and look (the server's stimulus payload).
    function load(payload) {
      const m = payload.mannequin;
      const sh = m.shaders;
      const body = program(gl, sh.body_vertex, sh.body_fragment), floor = program(gl, sh.floor_vertex, sh.floor_fragment);
      const uniforms = (p, names) => Object.fromEntries(names.map((n) => [n, gl.getUniformLocation(p, n)]));
      const u = uniforms(body, ['u_view_proj', 'u_view', 'u_key', 'u_fill', 'u_up', 'u_half', 'u_wood_light', 'u_wood_dark']);
      const light = m.light;
      gl.useProgram(body);
      for (const [name, value] of [['u_key_colour', light.key_colour], ['u_fill_colour', light.fill_colour],
                                   ['u_sky', light.sky], ['u_ground', light.ground]])
        gl.uniform3fv(gl.getUniformLocation(body, name), value);
      const mesh = (data, maxInstances) => {
        const vao = gl.createVertexArray();
        gl.bindVertexArray(vao);
        gl.bindBuffer(gl.ARRAY_BUFFER, gl.createBuffer());
        gl.bufferData(gl.ARRAY_BUFFER, decode(data.vertices, Float32Array), gl.STATIC_DRAW);
        gl.enableVertexAttribArray(0);
        gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 24, 0);
        gl.enableVertexAttribArray(1);
        gl.vertexAttribPointer(1, 3, gl.FLOAT, false, 24, 12);
        const indices = decode(data.indices, Uint32Array);
        gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gl.createBuffer());
        gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, indices, gl.STATIC_DRAW);
        const instances = gl.createBuffer();
        gl.bindBuffer(gl.ARRAY_BUFFER, instances);
        for (let a = 0; a < 5; ++a) {
          gl.enableVertexAttribArray(2 + a);
          gl.vertexAttribPointer(2 + a, 4, gl.FLOAT, false, INSTANCE_FLOATS * 4, a * 16);
          gl.vertexAttribDivisor(2 + a, 1);
        }
        gl.bindVertexArray(null);
        return { vao, instances, count: indices.length, data: new Float32Array(maxInstances * INSTANCE_FLOATS),
                 maxInstances };
      };
      const nb = m.blobs.length;
      const meshes = { sphere: mesh(m.meshes.sphere, m.big_blobs), ball: mesh(m.meshes.ball, nb - m.big_blobs),
                       cylinder: mesh(m.meshes.cylinder, m.segments.length), floor: mesh(m.meshes.quad, 4) };
      const joint = {};
      m.joint_names.forEach((n, i) => { joint[n] = i; });
      const walkers = new Map();
      for (const w of payload.walkers) walkers.set(w.id, { ...w, pose: decode(w.pose, Float32Array) });
      set = { ...payload, walkers, mannequin: { ...m, joint } };
      look = { body, floor, u, uFloorViewProj: gl.getUniformLocation(floor, 'u_view_proj'), meshes };
    }

    // Joint positions and rotations of walker `id` at `t` seconds into the
    // trial from start `phase` (fraction of a cycle), between the two loop
    // frames around it (as sample_loop() in stimuli/clip.cpp).
    function pose(id, phase, t) {
      const w = set.walkers.get(id);
      const J = set.mannequin.joints, F = w.frames;
      const f = (((phase * F + t * w.frame_rate) % F) + F) % F;
      const i0 = Math.floor(f) % F, i1 = (i0 + 1) % F, a = f - Math.floor(f);
      const P = [], Q = [];
      for (let j = 0; j < J; ++j) {
        const p0 = (i0 * J + j) * 7, p1 = (i1 * J + j) * 7, x = w.pose;
        P.push([0, 1, 2].map((k) => (1 - a) * x[p0 + k] + a * x[p1 + k]));
        // Normalised lerp on the shorter arc: frames are 1/120 s apart, where it matches slerp.
        const s = x[p0 + 3] * x[p1 + 3] + x[p0 + 4] * x[p1 + 4] + x[p0 + 5] * x[p1 + 5] + x[p0 + 6] * x[p1 + 6] < 0 ? -1 : 1;
        const q = [3, 4, 5, 6].map((k) => (1 - a) * x[p0 + k] + a * s * x[p1 + k]);
        const l = Math.hypot(...q);
        Q.push(q.map((c) => c / l));
      }
      return { P, Q };
    }

    function drawMesh(mesh, count) {
      gl.bindVertexArray(mesh.vao);
      gl.bindBuffer(gl.ARRAY_BUFFER, mesh.instances);
      gl.bufferData(gl.ARRAY_BUFFER, mesh.data, gl.STREAM_DRAW);
      gl.drawElementsInstanced(gl.TRIANGLES, mesh.count, gl.UNSIGNED_INT, 0, count);
    }

    // One walker in viewport (x, y, w, h) as MannequinRenderer::draw().
    function drawWalker(p, x, y, w, h) {
      const c = set.colours, cam = set.camera, L = look, m = set.mannequin;
      buildInstances(m, p.P, p.Q, c.floor, { sphere: L.meshes.sphere.data, ball: L.meshes.ball.data,
                                             cylinder: L.meshes.cylinder.data, floor: L.meshes.floor.data });
      gl.viewport(x, y, w, h);
      const yaw = (cam.yaw_deg * Math.PI) / 180;
      const eye = [cam.distance_m * Math.sin(yaw), cam.height_m, cam.distance_m * Math.cos(yaw)];
      const view = lookAt(eye, [0, cam.target_height_m, 0]);
      const viewProj = multiply(perspective(cam.fov_deg, w / h, 0.1, 50), view);
      // Key light high in front of the figure, from the camera's left; fill low from the right.
      const key = unit(rotate3(view, unit(m.light.key_direction)));
      const fill = unit(rotate3(view, unit(m.light.fill_direction)));
      const up = rotate3(view, [0, 1, 0]);
      const half = unit([key[0], key[1], key[2] + 1]);

      // Floor first, blended, without depth writes, so feet always stand on it.
      gl.disable(gl.DEPTH_TEST);
      gl.disable(gl.CULL_FACE);
      gl.enable(gl.BLEND);
      gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
      gl.useProgram(L.floor);
      gl.uniformMatrix4fv(L.uFloorViewProj, false, viewProj);
      drawMesh(L.meshes.floor, 4);
      gl.disable(gl.BLEND);

      gl.enable(gl.DEPTH_TEST);
      gl.depthFunc(gl.LESS);
      gl.enable(gl.CULL_FACE);
      gl.cullFace(gl.BACK);
      gl.frontFace(gl.CCW);
      gl.useProgram(L.body);
      gl.uniformMatrix4fv(L.u.u_view_proj, false, viewProj);
      gl.uniformMatrix4fv(L.u.u_view, false, new Float32Array(view));
      gl.uniform3fv(L.u.u_key, key);
      gl.uniform3fv(L.u.u_fill, fill);
      gl.uniform3fv(L.u.u_up, up);
      gl.uniform3fv(L.u.u_half, half);
      gl.uniform3fv(L.u.u_wood_light, c.wood_light);
      gl.uniform3fv(L.u.u_wood_dark, c.wood_dark);
      // Big torso parts first: early depth testing then skips what they hide.
      drawMesh(L.meshes.sphere, L.meshes.sphere.maxInstances);
      drawMesh(L.meshes.cylinder, L.meshes.cylinder.maxInstances);
      drawMesh(L.meshes.ball, L.meshes.ball.maxInstances);
      gl.bindVertexArray(null);
      gl.disable(gl.CULL_FACE);
      gl.disable(gl.DEPTH_TEST);
    }

    function clearRect(x, y, w, h, rgb) {
      gl.scissor(x, y, w, h);
      gl.clearColor(rgb[0], rgb[1], rgb[2], 1);
      gl.clear(gl.COLOR_BUFFER_BIT);
    }

    // One frame of a trial: the four walkers `t` seconds after onset,
    // selected quadrants framed (ScreenPainter::draw_grid).
    function draw(trial, t, selected) {
      const dpr = window.devicePixelRatio || 1;
      const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
      if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
      const c = set.colours;
      gl.disable(gl.SCISSOR_TEST);
      gl.viewport(0, 0, w, h);
      gl.clearColor(c.background[0], c.background[1], c.background[2], 1);
      gl.clearDepth(1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      const border = Math.max(4, Math.floor(h / 120));
      const qw = Math.floor(w / 2), qh = Math.floor(h / 2);
      const rects = [0, 1, 2, 3].map((pos) => {
        // GL's origin is bottom-left, position 0 is top-left; odd sizes leave no gap between quadrants.
        const col = pos % 2, top = pos < 2;
        return [col ? qw : 0, top ? qh : 0, col ? w - qw : qw, top ? h - qh : qh];
      });
      gl.enable(gl.SCISSOR_TEST);
      rects.forEach(([x, y, rw, rh], pos) => {
        if (!selected[pos]) return;
        clearRect(x, y, rw, border, c.selection);
        clearRect(x, y + rh - border, rw, border, c.selection);
        clearRect(x, y + border, border, rh - 2 * border, c.selection);
        clearRect(x + rw - border, y + border, border, rh - 2 * border, c.selection);
      });
      gl.disable(gl.SCISSOR_TEST);
      rects.forEach(([x, y, rw, rh], pos) => {
        const p = pose(trial.walkers[pos], trial.phases[pos], t);
        // A selected walker is drawn inside its frame, as in the lab.
        if (selected[pos]) drawWalker(p, x + border, y + border, rw - 2 * border, rh - 2 * border);
        else drawWalker(p, x, y, rw, rh);
      });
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
