// g1cc's interactive viewer. The page carries the patches (crates/g1cc/src/export/viewer_data.rs):
// mesh vertices with the 4×4 grids of the B-spline patches, and the Bézier nets of the others.
// A WebGL2 vertex shader evaluates every patch over an instanced (u, v) grid whose density is a
// slider: positions, exact normals, Gauss and mean curvature, for the modes of `g1cc render`.
// Patch boundaries and creases (orange) are evaluated the same way; a click reads patch and (u, v) back from a pick
// pass and evaluates K and H there. Served by `g1cc view`, cage vertices can be dragged: the
// server updates the surface and sends back the vertices and nets only.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const MODES = ["shaded", "isophotes", "zebra", "gauss", "mean", "patches"];
// The base 85 alphabet of python/g1cc/viewer.py: printable ASCII less " ' \ < > & and `.
const ALPHABET = Array.from({ length: 94 }, (_, i) => String.fromCharCode(33 + i)).filter((c) => !"\"'\\<>&`".includes(c)).slice(0, 85);
const WIDTH = 2048; // texels per row of every data texture

function fromBase85(text, length) {
  const digit = new Int32Array(128).fill(-1);
  ALPHABET.forEach((c, i) => { digit[c.charCodeAt(0)] = i; });
  const bytes = new Uint8Array((text.length / 5) * 4);
  for (let g = 0, k = 0; g < text.length; g += 5, k += 4) {
    let n = 0;
    for (let i = 0; i < 5; i++) n = n * 85 + digit[text.charCodeAt(g + i)];
    bytes[k] = n >>> 24; bytes[k + 1] = (n >>> 16) & 255; bytes[k + 2] = (n >>> 8) & 255; bytes[k + 3] = n & 255;
  }
  return bytes.subarray(0, length);
}

async function inflate(bytes) {
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
  return new Response(stream).arrayBuffer();
}

async function loadBytes() {
  if (window.G1CC_DATA) return inflate(fromBase85(window.G1CC_DATA, window.G1CC_DATA_LENGTH));
  const response = await fetch("surface.bin");
  if (!response.ok) throw new Error(`surface.bin: ${response.status}`);
  return inflate(await response.arrayBuffer());
}

// The part of the data an update re-sends: vertices, explicit nets, EV points.
function parseNets(buffer, offset, counts) {
  const take = (count) => { const a = new Float32Array(buffer.slice(offset, offset + 4 * count)); offset += 4 * count; return a; };
  return { vertices: take(3 * counts.vertices), nets3: take(48 * counts.cubic), nets5: take(108 * counts.quintic), evs: take(3 * counts.evs) };
}

function parse(buffer) {
  if (new TextDecoder().decode(new Uint8Array(buffer, 0, 8)) !== "G1CCVIEW") throw new Error("not g1cc viewer data");
  const view = new DataView(buffer);
  const u32 = (k) => view.getUint32(8 + 4 * k, true);
  if (u32(0) !== 2) throw new Error(`unknown viewer data version ${u32(0)}`);
  const counts = { vertices: u32(1), patches: u32(2), bspline: u32(3), cubic: u32(4), quintic: u32(5), evs: u32(6) };
  const centre = [0, 1, 2].map((c) => view.getFloat64(36 + 8 * c, true));
  const ranges = [view.getFloat32(60, true), view.getFloat32(64, true)];
  let offset = 68;
  const kinds = new Uint8Array(buffer.slice(offset, offset + counts.patches));
  offset += Math.ceil(counts.patches / 4) * 4;
  const grids = new Uint32Array(buffer.slice(offset, offset + 64 * counts.bspline));
  offset += 64 * counts.bspline;
  for (let g = 0; g < grids.length; g += 16) for (let k = 1; k < 16; k++) grids[g + k] = (grids[g + k] + grids[g]) >>> 0;
  return { counts, centre, ranges, kinds, grids, ...parseNets(buffer, offset, counts) };
}

function dataTexture(values, channels, integer) {
  const texels = Math.max(1, Math.ceil(values.length / channels));
  const rows = Math.ceil(texels / WIDTH);
  const array = integer ? new Uint32Array(WIDTH * rows * 4) : new Float32Array(WIDTH * rows * 4);
  for (let t = 0; t < values.length / channels; t++) for (let c = 0; c < channels; c++) array[4 * t + c] = values[channels * t + c];
  const texture = new THREE.DataTexture(array, WIDTH, rows, integer ? THREE.RGBAIntegerFormat : THREE.RGBAFormat,
    integer ? THREE.UnsignedIntType : THREE.FloatType);
  if (integer) texture.internalFormat = "RGBA32UI";
  texture.minFilter = texture.magFilter = THREE.NearestFilter;
  texture.generateMipmaps = false;
  texture.needsUpdate = true;
  return texture;
}

// Per patch: kind (0 B-spline, 3 or 5 Bézier; the high nibble: its crease sides) and where its
// grid (in texels of 4 indices) or net (in points) starts.
function patchTable(data) {
  const table = new Uint32Array(2 * data.counts.patches);
  let grid = 0, cubic = 0, quintic = 16 * data.counts.cubic;
  data.kinds.forEach((flags, p) => {
    const kind = flags & 15;
    table[2 * p] = flags;
    if (kind === 0) { table[2 * p + 1] = 4 * grid; grid++; }
    else if (kind === 3) { table[2 * p + 1] = cubic; cubic += 16; }
    else { table[2 * p + 1] = quintic; quintic += 36; }
  });
  return table;
}

// The evaluation, shared by the drawing shaders and the transform-feedback check.
const EVALUATE = `
  precision highp float; precision highp int; precision highp usampler2D;
  uniform highp sampler2D vertexTex; uniform highp sampler2D netTex;
  uniform usampler2D gridTex; uniform usampler2D patchTex;
  ivec2 at(int i) { return ivec2(i % ${WIDTH}, i / ${WIDTH}); }
  void bernstein(int d, float t, out float b[6], out float db[6], out float ddb[6]) {
    float row[6] = float[6](1.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    float m1[6] = float[6](0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    float m2[6] = m1;
    float s = 1.0 - t;
    for (int degree = 1; degree <= 5; degree++) {
      if (degree > d) break;
      m2 = m1; m1 = row;
      float next[6];
      for (int i = 0; i < 6; i++) next[i] = (i < degree ? s * row[i] : 0.0) + (i > 0 ? t * row[i - 1] : 0.0);
      row = next;
    }
    float fd = float(d);
    for (int i = 0; i < 6; i++) {
      b[i] = i <= d ? row[i] : 0.0;
      db[i] = i <= d ? fd * ((i >= 1 ? m1[i - 1] : 0.0) - m1[i]) : 0.0;
      ddb[i] = i <= d ? fd * (fd - 1.0) * ((i >= 2 ? m2[i - 2] : 0.0) - 2.0 * (i >= 1 ? m2[i - 1] : 0.0) + m2[i]) : 0.0;
    }
  }
  void bspline(float t, out float b[6], out float db[6], out float ddb[6]) {
    float s = 1.0 - t, t2 = t * t, s2 = s * s;
    b = float[6](s2 * s / 6.0, (3.0 * t2 * t - 6.0 * t2 + 4.0) / 6.0, (3.0 * s2 * s - 6.0 * s2 + 4.0) / 6.0, t2 * t / 6.0, 0.0, 0.0);
    db = float[6](-0.5 * s2, 1.5 * t2 - 2.0 * t, 2.0 * s - 1.5 * s2, 0.5 * t2, 0.0, 0.0);
    ddb = float[6](s, 3.0 * t - 2.0, 3.0 * s - 2.0, t, 0.0, 0.0);
  }
  struct Derivatives { vec3 p; vec3 pu; vec3 pv; vec3 puu; vec3 puv; vec3 pvv; };
  uvec2 patchInfo(int patchId) {
    uvec4 info = texelFetch(patchTex, at(patchId / 2), 0);
    return (patchId % 2 == 0) ? info.xy : info.zw;
  }
  Derivatives evaluate(int patchId, vec2 uv) {
    uvec2 info = patchInfo(patchId);
    uint kind = info.x & 15u;
    int start = int(info.y);
    float bu[6], dbu[6], ddbu[6], bv[6], dbv[6], ddbv[6];
    int n = kind == 0u ? 4 : int(kind) + 1;
    if (kind == 0u) { bspline(uv.x, bu, dbu, ddbu); bspline(uv.y, bv, dbv, ddbv); }
    else { bernstein(int(kind), uv.x, bu, dbu, ddbu); bernstein(int(kind), uv.y, bv, dbv, ddbv); }
    Derivatives e = Derivatives(vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0));
    for (int i = 0; i < 6; i++) {
      if (i >= n) break;
      vec3 q = vec3(0.0), qv = vec3(0.0), qvv = vec3(0.0);
      for (int j = 0; j < 6; j++) {
        if (j >= n) break;
        vec3 point;
        if (kind == 0u) {
          int k = 4 * i + j;
          uvec4 g = texelFetch(gridTex, at(start + k / 4), 0);
          point = texelFetch(vertexTex, at(int(g[k % 4])), 0).xyz;
        } else {
          point = texelFetch(netTex, at(start + i * n + j), 0).xyz;
        }
        q += bv[j] * point; qv += dbv[j] * point; qvv += ddbv[j] * point;
      }
      e.p += bu[i] * q; e.pu += dbu[i] * q; e.pv += bu[i] * qv;
      e.puu += ddbu[i] * q; e.puv += dbu[i] * qv; e.pvv += bu[i] * qvv;
    }
    return e;
  }
`;

// The (u, v) of a grid point arrive as three.js's "position" attribute (its x and y): three.js
// counts the vertices of an unindexed draw (the boundary segments) from that attribute.
const vertexShader = `${EVALUATE}
  uniform float lift;
  out vec3 vNormal; out vec3 vView; out float vGauss; out float vMean; out vec2 vUV; flat out int vPatch; flat out int vCrease;
  void main() {
    vec2 gridUV = position.xy;
    // Boundary segments carry their side in z: whether it lies on a crease.
    vCrease = int((patchInfo(gl_InstanceID).x >> (4u + uint(position.z))) & 1u);
    Derivatives e = evaluate(gl_InstanceID, gridUV);
    vec3 n = cross(e.pu, e.pv);
    if (length(n) <= 1e-7 * length(e.pu) * length(e.pv)) {
      // A corner where the tangents are parallel (a mesh corner's patch): the normal just inside.
      Derivatives f = evaluate(gl_InstanceID, mix(gridUV, vec2(0.5), 1e-3));
      n = cross(f.pu, f.pv);
    }
    n = normalize(n);
    float E = dot(e.pu, e.pu), F = dot(e.pu, e.pv), G = dot(e.pv, e.pv);
    float L = dot(e.puu, n), M = dot(e.puv, n), N = dot(e.pvv, n), det = E * G - F * F;
    vGauss = (L * N - M * M) / det;
    vMean = (E * N - 2.0 * F * M + G * L) / (2.0 * det);
    vNormal = n; vUV = gridUV; vPatch = gl_InstanceID;
    vec4 world = modelMatrix * vec4(e.p, 1.0);
    vView = normalize(cameraPosition - world.xyz);
    gl_Position = projectionMatrix * viewMatrix * world;
    gl_Position.z -= lift * gl_Position.w;
  }`;

const fragmentShader = `
  precision highp float; precision highp int;
  uniform int mode; uniform float stripes; uniform vec3 light; uniform float gaussRange; uniform float meanRange;
  in vec3 vNormal; in vec3 vView; in float vGauss; in float vMean; in vec2 vUV; flat in int vPatch; flat in int vCrease;
  out vec4 colour;
  float bands(float s) {
    float x = (s + 1.0) * stripes;
    float w = fwidth(x);
    float f = fract(x);
    return smoothstep(0.5 - w, 0.5 + w, f) - smoothstep(1.0 - w, 1.0, f) + (1.0 - smoothstep(0.0, w, f));
  }
  vec3 coolwarm(float t) {
    t = clamp(t, -1.0, 1.0);
    vec3 cold = vec3(0.23, 0.30, 0.75), warm = vec3(0.71, 0.02, 0.15), white = vec3(0.87);
    return t < 0.0 ? mix(white, cold, -t) : mix(white, warm, t);
  }
  vec3 hue(float h) {
    vec3 k = clamp(abs(mod(h * 6.0 + vec3(0.0, 4.0, 2.0), 6.0) - 3.0) - 1.0, 0.0, 1.0);
    return 0.35 + 0.55 * k;
  }
  void main() {
    if (mode == 100) { colour = vec4(float(vPatch) + 1.0, vUV, 1.0); return; }  // the pick pass
    if (mode == 101) { colour = vec4(0.0, 0.0, 0.0, 1.0); return; }  // patch boundaries
    if (mode == 102) { if (vCrease == 0) discard; colour = vec4(1.0, 0.45, 0.0, 1.0); return; }  // creases
    vec3 n = normalize(vNormal);
    if (!gl_FrontFacing) n = -n;
    float diffuse = 0.25 + 0.75 * max(dot(n, normalize(light)), 0.0);
    vec3 c;
    if (mode == 1) c = vec3(mix(0.07, 0.96, bands(dot(n, normalize(light)))));
    else if (mode == 2) c = vec3(mix(0.07, 0.96, bands(reflect(-vView, n).z)));
    else if (mode == 3) c = coolwarm(vGauss / gaussRange) * diffuse;
    else if (mode == 4) c = coolwarm(vMean / meanRange) * diffuse;
    else if (mode == 5) c = hue(fract(sin(float(vPatch) * 12.9898) * 43758.5453)) * diffuse;
    else c = vec3(0.85, 0.87, 0.9) * diffuse;
    colour = vec4(c, 1.0);
  }`;

// The (u, v) grid of one patch (k×k points, two triangles a cell) and its four sides as segments.
function gridGeometry(k, count) {
  const uv = new Float32Array(3 * k * k);
  for (let a = 0; a < k; a++) for (let b = 0; b < k; b++) { uv[3 * (a * k + b)] = a / (k - 1); uv[3 * (a * k + b) + 1] = b / (k - 1); }
  const index = [];
  for (let a = 0; a < k - 1; a++) for (let b = 0; b < k - 1; b++) {
    const p = a * k + b;
    index.push(p, p + k, p + k + 1, p, p + k + 1, p + 1);
  }
  const surface = new THREE.InstancedBufferGeometry();
  surface.setAttribute("position", new THREE.BufferAttribute(uv, 3));
  surface.setIndex(index);
  surface.instanceCount = count;
  const sides = [];
  for (let s = 0; s < k - 1; s++) {
    const [t0, t1] = [s / (k - 1), (s + 1) / (k - 1)];
    // (u, v, side): v = 0 is side 0, v = 1 side 2, u = 0 side 3, u = 1 side 1.
    sides.push(t0, 0, 0, t1, 0, 0, t0, 1, 2, t1, 1, 2, 0, t0, 3, 0, t1, 3, 1, t0, 1, 1, t1, 1);
  }
  const lines = new THREE.InstancedBufferGeometry();
  lines.setAttribute("position", new THREE.BufferAttribute(new Float32Array(sides), 3));
  lines.instanceCount = count;
  return { surface, lines };
}

// K and H at (u, v) of a patch, from the same data on the CPU (for the picked point).
function curvatureAt(data, table, patch, u, v) {
  const kind = table[2 * patch] & 15, start = table[2 * patch + 1];
  const basis = (t) => {
    if (kind === 0) {
      const s = 1 - t;
      return [[s ** 3 / 6, (3 * t ** 3 - 6 * t * t + 4) / 6, (3 * s ** 3 - 6 * s * s + 4) / 6, t ** 3 / 6],
        [-0.5 * s * s, 1.5 * t * t - 2 * t, 2 * s - 1.5 * s * s, 0.5 * t * t], [s, 3 * t - 2, 3 * s - 2, t]];
    }
    const d = kind, choose = (n, k) => { let c = 1; for (let i = 1; i <= k; i++) c = (c * (n - k + i)) / i; return c; };
    const b = (n, i, x) => (i < 0 || i > n ? 0 : choose(n, i) * x ** i * (1 - x) ** (n - i));
    const rows = [[], [], []];
    for (let i = 0; i <= d; i++) {
      rows[0].push(b(d, i, t));
      rows[1].push(d * (b(d - 1, i - 1, t) - b(d - 1, i, t)));
      rows[2].push(d * (d - 1) * (b(d - 2, i - 2, t) - 2 * b(d - 2, i - 1, t) + b(d - 2, i, t)));
    }
    return rows;
  };
  const [bu, bv] = [basis(u), basis(v)];
  const n = bu[0].length;
  const point = (i, j) => {
    if (kind === 0) { const q = data.grids[start * 4 + 4 * i + j]; return data.vertices.subarray(3 * q, 3 * q + 3); }
    const k = start + i * n + j;
    const nets = k < 16 * data.counts.cubic ? data.nets3 : data.nets5;
    const at = k < 16 * data.counts.cubic ? k : k - 16 * data.counts.cubic;
    return nets.subarray(3 * at, 3 * at + 3);
  };
  const sum = (du, dv) => [0, 1, 2].map((c) => { let s = 0; for (let i = 0; i < n; i++) for (let j = 0; j < n; j++) s += bu[du][i] * bv[dv][j] * point(i, j)[c]; return s; });
  const [pu, pv, puu, puv, pvv] = [sum(1, 0), sum(0, 1), sum(2, 0), sum(1, 1), sum(0, 2)];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = [pu[1] * pv[2] - pu[2] * pv[1], pu[2] * pv[0] - pu[0] * pv[2], pu[0] * pv[1] - pu[1] * pv[0]];
  const length = Math.hypot(...cross);
  const normal = cross.map((x) => x / length);
  const [E, F, G] = [dot(pu, pu), dot(pu, pv), dot(pv, pv)];
  const [L, M, N] = [dot(puu, normal), dot(puv, normal), dot(pvv, normal)];
  const det = E * G - F * F;
  return { gauss: (L * N - M * M) / det, mean: (E * N - 2 * F * M + G * L) / (2 * det) };
}

// Positions at every patch's k×k grid by transform feedback through the same evaluation: what
// the vertex shader computes, read back for the browser test to compare with Surface.evaluate.
function gpuPositions(renderer, textures, count, k) {
  const gl = renderer.getContext();
  const compile = (type, source) => {
    const shader = gl.createShader(type);
    gl.shaderSource(shader, source);
    gl.compileShader(shader);
    if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) throw new Error(gl.getShaderInfoLog(shader));
    return shader;
  };
  const program = gl.createProgram();
  gl.attachShader(program, compile(gl.VERTEX_SHADER, `#version 300 es\n${EVALUATE}
    uniform int k; out vec3 position;
    void main() {
      int local = gl_VertexID % (k * k);
      position = evaluate(gl_VertexID / (k * k), vec2(float(local / k), float(local % k)) / float(k - 1)).p;
      gl_Position = vec4(0.0, 0.0, 0.0, 1.0);
    }`));
  gl.attachShader(program, compile(gl.FRAGMENT_SHADER, "#version 300 es\nprecision highp float; out vec4 c; void main() { c = vec4(0.0); }"));
  gl.transformFeedbackVaryings(program, ["position"], gl.SEPARATE_ATTRIBS);
  gl.linkProgram(program);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(gl.getProgramInfoLog(program));
  gl.useProgram(program);
  Object.entries(textures).forEach(([name, texture], unit) => {
    gl.activeTexture(gl.TEXTURE0 + unit);
    gl.bindTexture(gl.TEXTURE_2D, renderer.properties.get(texture).__webglTexture);
    gl.uniform1i(gl.getUniformLocation(program, name), unit);
  });
  gl.uniform1i(gl.getUniformLocation(program, "k"), k);
  const points = count * k * k;
  const buffer = gl.createBuffer();
  gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, buffer);
  gl.bufferData(gl.TRANSFORM_FEEDBACK_BUFFER, 12 * points, gl.STATIC_READ);
  const feedback = gl.createTransformFeedback();
  gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, feedback);
  gl.bindBufferBase(gl.TRANSFORM_FEEDBACK_BUFFER, 0, buffer);
  gl.bindVertexArray(gl.createVertexArray());
  gl.enable(gl.RASTERIZER_DISCARD);
  gl.beginTransformFeedback(gl.POINTS);
  gl.drawArrays(gl.POINTS, 0, points);
  gl.endTransformFeedback();
  gl.disable(gl.RASTERIZER_DISCARD);
  gl.bindTransformFeedback(gl.TRANSFORM_FEEDBACK, null);
  const result = new Float32Array(3 * points);
  gl.bindBuffer(gl.TRANSFORM_FEEDBACK_BUFFER, buffer);
  gl.getBufferSubData(gl.TRANSFORM_FEEDBACK_BUFFER, 0, result);
  gl.deleteBuffer(buffer);
  gl.deleteTransformFeedback(feedback);
  gl.deleteProgram(program);
  renderer.resetState();
  return result;
}

async function main() {
  const started = performance.now();
  const data = parse(await loadBytes());
  const table = patchTable(data);
  const canvas = document.getElementById("view");
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  if (!renderer.capabilities.isWebGL2) throw new Error("the viewer needs WebGL2");
  renderer.setPixelRatio(window.devicePixelRatio);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xffffff);
  const textures = {
    vertexTex: dataTexture(data.vertices, 3, false),
    netTex: dataTexture(concatenate(data.nets3, data.nets5), 3, false),
    gridTex: dataTexture(data.grids, 4, true),
    patchTex: dataTexture(table, 4, true),
  };
  const uniforms = {
    mode: { value: 1 }, stripes: { value: 12 }, light: { value: new THREE.Vector3(0.4, -0.6, 0.7) },
    gaussRange: { value: data.ranges[0] }, meanRange: { value: data.ranges[1] }, lift: { value: 0 },
    ...Object.fromEntries(Object.entries(textures).map(([name, texture]) => [name, { value: texture }])),
  };
  const material = new THREE.ShaderMaterial({ uniforms, vertexShader, fragmentShader, side: THREE.DoubleSide, glslVersion: THREE.GLSL3 });
  const lineUniforms = { ...uniforms, mode: { value: 101 }, lift: { value: 2e-4 } };
  const lineMaterial = new THREE.ShaderMaterial({ uniforms: lineUniforms, vertexShader, fragmentShader, glslVersion: THREE.GLSL3 });
  const creaseMaterial = new THREE.ShaderMaterial({ uniforms: { ...uniforms, mode: { value: 102 }, lift: { value: 4e-4 } },
    vertexShader, fragmentShader, glslVersion: THREE.GLSL3 });
  const surface = new THREE.Mesh(undefined, material);
  const boundaries = new THREE.LineSegments(undefined, lineMaterial);
  const creases = new THREE.LineSegments(undefined, creaseMaterial);
  creases.visible = data.kinds.some((flags) => flags >= 16);
  for (const object of [surface, boundaries, creases]) { object.frustumCulled = false; scene.add(object); }
  let samples = window.G1CC_SAMPLES || 8;
  const setSamples = (k) => {
    samples = Math.max(2, Math.min(64, Math.round(k)));
    const { surface: s, lines } = gridGeometry(samples, data.counts.patches);
    surface.geometry.dispose(); boundaries.geometry.dispose();
    surface.geometry = s; boundaries.geometry = lines; creases.geometry = lines;
    document.getElementById("samples").value = String(samples);
    document.getElementById("samplesLabel").textContent = `${samples}×${samples}`;
  };
  const evGeometry = new THREE.BufferGeometry();
  evGeometry.setAttribute("position", new THREE.BufferAttribute(data.evs, 3));
  const evs = new THREE.Points(evGeometry, new THREE.PointsMaterial({ color: 0xff0000, size: 6, sizeAttenuation: false }));
  scene.add(evs);

  // The view: the bounding sphere of the vertices (of the nets without them).
  const points = data.vertices.length ? data.vertices : concatenate(data.nets3, data.nets5);
  const box = new THREE.Box3().setFromBufferAttribute(new THREE.BufferAttribute(points, 3));
  const sphere = box.getBoundingSphere(new THREE.Sphere());
  const { center, radius } = sphere;
  const camera = new THREE.PerspectiveCamera(35, 1, radius / 100, radius * 100);
  camera.position.set(center.x + 1.6 * radius, center.y - 2.2 * radius, center.z + 1.3 * radius);
  camera.up.set(0, 0, 1);
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(center);
  controls.update();

  const draw = () => {
    const { clientWidth: w, clientHeight: h } = canvas;
    if (canvas.width !== Math.floor(w * devicePixelRatio) || canvas.height !== Math.floor(h * devicePixelRatio)) {
      renderer.setSize(w, h, false);
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
    }
    renderer.render(scene, camera);
  };
  controls.addEventListener("change", draw);
  window.addEventListener("resize", draw);

  const select = document.getElementById("mode");
  MODES.forEach((m, i) => select.add(new Option(m, String(i))));
  select.value = "1";
  select.addEventListener("change", () => { uniforms.mode.value = Number(select.value); draw(); });
  document.getElementById("samples").addEventListener("input", (e) => { setSamples(Number(e.target.value)); draw(); });
  document.getElementById("stripes").addEventListener("input", (e) => { uniforms.stripes.value = Number(e.target.value); draw(); });
  const setLight = () => {
    const az = (Number(document.getElementById("azimuth").value) * Math.PI) / 180;
    const el = (Number(document.getElementById("elevation").value) * Math.PI) / 180;
    uniforms.light.value.set(Math.cos(el) * Math.cos(az), Math.cos(el) * Math.sin(az), Math.sin(el));
    draw();
  };
  document.getElementById("azimuth").addEventListener("input", setLight);
  document.getElementById("elevation").addEventListener("input", setLight);
  document.getElementById("boundaries").addEventListener("change", (e) => { boundaries.visible = e.target.checked; draw(); });
  const creaseBox = document.getElementById("creases");
  creaseBox.checked = creases.visible;
  creaseBox.disabled = !creases.visible;
  creaseBox.addEventListener("change", (e) => { creases.visible = e.target.checked; draw(); });
  document.getElementById("evs").addEventListener("change", (e) => { evs.visible = e.target.checked; draw(); });

  // Picking: a pass that writes patch + 1 and (u, v) into a float target, read at the pixel.
  const pickTarget = new THREE.WebGLRenderTarget(1, 1, { type: THREE.FloatType, format: THREE.RGBAFormat });
  const pick = (clientX, clientY) => {
    const rect = canvas.getBoundingClientRect();
    const [x, y] = [Math.floor((clientX - rect.left) * devicePixelRatio), Math.floor((rect.bottom - clientY) * devicePixelRatio)];
    pickTarget.setSize(canvas.width, canvas.height);
    const [mode, background, wasVisible] = [uniforms.mode.value, scene.background, [boundaries.visible, evs.visible, creases.visible]];
    uniforms.mode.value = 100; scene.background = null; boundaries.visible = evs.visible = creases.visible = false;
    renderer.setRenderTarget(pickTarget);
    renderer.setClearColor(0x000000, 0);
    renderer.clear();
    renderer.render(scene, camera);
    const pixel = new Float32Array(4);
    renderer.readRenderTargetPixels(pickTarget, x, y, 1, 1, pixel);
    renderer.setRenderTarget(null);
    uniforms.mode.value = mode; scene.background = background; [boundaries.visible, evs.visible, creases.visible] = wasVisible;
    draw();
    if (pixel[0] < 0.5) return null;
    return { patch: Math.round(pixel[0]) - 1, u: pixel[1], v: pixel[2] };
  };
  const panel = document.getElementById("pick");
  const describe = (hit) => {
    if (!hit) return "no surface here";
    const { gauss, mean } = curvatureAt(data, table, hit.patch, hit.u, hit.v);
    return `patch ${hit.patch}  (u, v) = (${hit.u.toFixed(3)}, ${hit.v.toFixed(3)})  K = ${gauss.toExponential(3)}  H = ${mean.toExponential(3)}`;
  };

  // New vertices, nets and EV points (an update's answer) into the textures.
  const refresh = (nets) => {
    const fill = (texture, values) => {
      const array = texture.image.data;
      for (let t = 0; t < values.length / 3; t++) for (let c = 0; c < 3; c++) array[4 * t + c] = values[3 * t + c];
      texture.needsUpdate = true;
    };
    Object.assign(data, nets);
    fill(textures.vertexTex, nets.vertices);
    fill(textures.netTex, concatenate(nets.nets3, nets.nets5));
    evGeometry.setAttribute("position", new THREE.BufferAttribute(nets.evs, 3));
    draw();
  };
  const reload = async () => {
    const response = await fetch("nets.bin");
    if (!response.ok) throw new Error(`nets.bin: ${response.status}`);
    refresh(parseNets(await inflate(await response.arrayBuffer()), 0, data.counts));
  };
  const move = async (vertex, position) => {
    const response = await fetch("update", { method: "POST", body: JSON.stringify({ vertex, position }) });
    if (!response.ok) throw new Error(`update: ${response.status} ${await response.text()}`);
    refresh(parseNets(await inflate(await response.arrayBuffer()), 0, data.counts));
  };

  let cage = null;
  if (window.G1CC_EDITABLE) {
    const response = await fetch("cage.bin");
    if (!response.ok) throw new Error(`cage.bin: ${response.status}`);
    const positions = new Float32Array(await response.arrayBuffer());
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute("position", new THREE.BufferAttribute(positions, 3));
    cage = new THREE.Points(geometry, new THREE.PointsMaterial({ color: 0x1060ff, size: 7, sizeAttenuation: false }));
    scene.add(cage);
    document.getElementById("cageControl").hidden = false;
    document.getElementById("reload").addEventListener("click", () => reload().catch((error) => { panel.textContent = `error: ${error.message}`; }));
    document.getElementById("cage").addEventListener("change", (e) => { cage.visible = e.target.checked; draw(); });
  }
  // Dragging a cage vertex (served page): within 8 pixels of one, it follows the pointer in the
  // plane facing the camera; released, the server moves it and the surface follows.
  let dragging = null;
  const toScreen = (p) => { const q = p.clone().project(camera); const r = canvas.getBoundingClientRect(); return [(q.x + 1) / 2 * r.width + r.left, (1 - q.y) / 2 * r.height + r.top]; };
  canvas.addEventListener("pointerdown", (event) => {
    if (!cage || !cage.visible) return;
    const array = cage.geometry.attributes.position.array;
    let best = null, distance = 8;
    for (let i = 0; i < array.length / 3; i++) {
      const [x, y] = toScreen(new THREE.Vector3().fromArray(array, 3 * i));
      const d = Math.hypot(x - event.clientX, y - event.clientY);
      if (d < distance) { best = i; distance = d; }
    }
    if (best === null) return;
    const origin = new THREE.Vector3().fromArray(array, 3 * best);
    dragging = { vertex: best, plane: new THREE.Plane().setFromNormalAndCoplanarPoint(camera.getWorldDirection(new THREE.Vector3()), origin) };
    controls.enabled = false;
    canvas.setPointerCapture(event.pointerId);
  });
  canvas.addEventListener("pointermove", (event) => {
    if (!dragging) return;
    const rect = canvas.getBoundingClientRect();
    const ray = new THREE.Raycaster();
    ray.setFromCamera(new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1, -((event.clientY - rect.top) / rect.height) * 2 + 1), camera);
    const hit = ray.ray.intersectPlane(dragging.plane, new THREE.Vector3());
    if (hit) { cage.geometry.attributes.position.setXYZ(dragging.vertex, hit.x, hit.y, hit.z); cage.geometry.attributes.position.needsUpdate = true; draw(); }
  });
  let edits = Promise.resolve();
  canvas.addEventListener("pointerup", () => {
    if (!dragging) return;
    const { vertex } = dragging;
    dragging = null;
    controls.enabled = true;
    const local = new THREE.Vector3().fromBufferAttribute(cage.geometry.attributes.position, vertex);
    edits = move(vertex, [local.x + data.centre[0], local.y + data.centre[1], local.z + data.centre[2]])
      .catch((error) => { panel.textContent = `error: ${error.message}`; });
  });
  canvas.addEventListener("click", (event) => { if (controls.enabled) panel.textContent = describe(pick(event.clientX, event.clientY)); });

  setSamples(samples);
  draw();
  renderer.getContext().readPixels(0, 0, 1, 1, renderer.getContext().RGBA, renderer.getContext().UNSIGNED_BYTE, new Uint8Array(4));
  // What the browser tests read.
  window.G1CC_FIRST_FRAME_MS = performance.now() - started;
  window.G1CC_VIEWER = {
    samples: () => samples,
    setSamples: (k) => { setSamples(k); draw(); },
    pick: (clientX, clientY) => pick(clientX, clientY),
    describe: (clientX, clientY) => describe(pick(clientX, clientY)),
    // Positions (with the centre added back) at each patch's k×k grid, computed by the GPU.
    positions: (k) => Array.from(gpuPositions(renderer, textures, data.counts.patches, k), (x, i) => x + data.centre[i % 3]),
    move: (vertex, position) => move(vertex, position),
    reload: () => reload(),
    // A cage vertex: where it is drawn on the screen (client pixels), and where it is.
    cageVertex: (vertex) => {
      const local = new THREE.Vector3().fromBufferAttribute(cage.geometry.attributes.position, vertex);
      return { screen: toScreen(local), position: [local.x + data.centre[0], local.y + data.centre[1], local.z + data.centre[2]] };
    },
    // Resolves when the last drag's update has been applied.
    edited: () => edits,
    // Milliseconds a frame, over `frames` draws, each waited for by reading a pixel back.
    frameTime: (frames) => {
      const gl = renderer.getContext(), pixel = new Uint8Array(4), start = performance.now();
      for (let f = 0; f < frames; f++) { draw(); gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel); }
      return (performance.now() - start) / frames;
    },
  };
  window.G1CC_READY = true;
}

function concatenate(a, b) {
  const out = new Float32Array(a.length + b.length);
  out.set(a);
  out.set(b, a.length);
  return out;
}

main().catch((error) => {
  document.getElementById("pick").textContent = `error: ${error.message}`;
  console.error(error);
});
