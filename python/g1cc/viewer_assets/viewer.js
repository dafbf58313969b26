// g1cc's interactive viewer: the tessellation (exact normals and curvatures) in one shader with
// the modes of `g1cc render`, patch boundaries and EVs toggleable, a click shows patch, (u, v),
// K and H. Data: the flat binary layout of crates/g1cc/src/export/viewer_data.rs, from
// window.G1CC_DATA (base64, self-contained page) or ./surface.bin (served page).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const MODES = ["shaded", "isophotes", "zebra", "gauss", "mean", "patches"];

async function loadBytes() {
  if (window.G1CC_DATA) {
    const text = atob(window.G1CC_DATA);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
    return bytes.buffer;
  }
  const response = await fetch("surface.bin");
  if (!response.ok) throw new Error(`surface.bin: ${response.status}`);
  return response.arrayBuffer();
}

function parse(buffer) {
  const magic = new TextDecoder().decode(new Uint8Array(buffer, 0, 8));
  if (magic !== "G1CCVIEW") throw new Error("not g1cc viewer data");
  const header = new Uint32Array(buffer, 8, 5);
  const [version, V, T, L, E] = header;
  if (version !== 1) throw new Error(`unknown viewer data version ${version}`);
  let offset = 28;
  const take = (Type, count) => {
    const array = new Type(buffer.slice(offset, offset + 4 * count));
    offset += 4 * count;
    return array;
  };
  return {
    positions: take(Float32Array, 3 * V), normals: take(Float32Array, 3 * V), gauss: take(Float32Array, V),
    mean: take(Float32Array, V), patch: take(Uint32Array, V), uv: take(Float32Array, 2 * V),
    indices: take(Uint32Array, 3 * T), lines: take(Float32Array, 3 * L), evs: take(Float32Array, 3 * E),
  };
}

function symmetricRange(values) {
  const sorted = Float32Array.from(values, Math.abs).sort();
  return Math.max(sorted[Math.floor(0.98 * (sorted.length - 1))] || 1, 1e-12);
}

const vertexShader = `
  attribute float gauss; attribute float mean; attribute float patchId;
  varying vec3 vNormal; varying vec3 vView; varying float vGauss; varying float vMean; varying float vPatch;
  void main() {
    vNormal = normalize(normal);
    vec4 world = modelMatrix * vec4(position, 1.0);
    vView = normalize(cameraPosition - world.xyz);
    vGauss = gauss; vMean = mean; vPatch = patchId;
    gl_Position = projectionMatrix * viewMatrix * world;
  }`;
const fragmentShader = `
  uniform int mode; uniform float stripes; uniform vec3 light; uniform float gaussRange; uniform float meanRange;
  varying vec3 vNormal; varying vec3 vView; varying float vGauss; varying float vMean; varying float vPatch;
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
    vec3 n = normalize(vNormal);
    if (!gl_FrontFacing) n = -n;
    float diffuse = 0.25 + 0.75 * max(dot(n, normalize(light)), 0.0);
    vec3 colour;
    if (mode == 1) colour = vec3(mix(0.07, 0.96, bands(dot(n, normalize(light)))));
    else if (mode == 2) colour = vec3(mix(0.07, 0.96, bands(reflect(-vView, n).z)));
    else if (mode == 3) colour = coolwarm(vGauss / gaussRange) * diffuse;
    else if (mode == 4) colour = coolwarm(vMean / meanRange) * diffuse;
    else if (mode == 5) colour = hue(fract(sin(vPatch * 12.9898) * 43758.5453)) * diffuse;
    else colour = vec3(0.85, 0.87, 0.9) * diffuse;
    gl_FragColor = vec4(colour, 1.0);
  }`;

async function main() {
  const data = parse(await loadBytes());
  const canvas = document.getElementById("view");
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xffffff);
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.BufferAttribute(data.positions, 3));
  geometry.setAttribute("normal", new THREE.BufferAttribute(data.normals, 3));
  geometry.setAttribute("gauss", new THREE.BufferAttribute(data.gauss, 1));
  geometry.setAttribute("mean", new THREE.BufferAttribute(data.mean, 1));
  geometry.setAttribute("patchId", new THREE.BufferAttribute(Float32Array.from(data.patch), 1));
  geometry.setIndex(new THREE.BufferAttribute(data.indices, 1));
  geometry.computeBoundingSphere();
  const uniforms = {
    mode: { value: 1 }, stripes: { value: 12 }, light: { value: new THREE.Vector3(0.4, -0.6, 0.7) },
    gaussRange: { value: symmetricRange(data.gauss) }, meanRange: { value: symmetricRange(data.mean) },
  };
  const material = new THREE.ShaderMaterial({ uniforms, vertexShader, fragmentShader, side: THREE.DoubleSide });
  const surface = new THREE.Mesh(geometry, material);
  scene.add(surface);
  const lineGeometry = new THREE.BufferGeometry();
  lineGeometry.setAttribute("position", new THREE.BufferAttribute(data.lines, 3));
  const boundaries = new THREE.LineSegments(lineGeometry, new THREE.LineBasicMaterial({ color: 0x000000 }));
  scene.add(boundaries);
  const evGeometry = new THREE.BufferGeometry();
  evGeometry.setAttribute("position", new THREE.BufferAttribute(data.evs, 3));
  const evs = new THREE.Points(evGeometry, new THREE.PointsMaterial({ color: 0xff0000, size: 6, sizeAttenuation: false }));
  scene.add(evs);

  const { center, radius } = geometry.boundingSphere;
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
  document.getElementById("evs").addEventListener("change", (e) => { evs.visible = e.target.checked; draw(); });

  const raycaster = new THREE.Raycaster();
  canvas.addEventListener("click", (event) => {
    const rect = canvas.getBoundingClientRect();
    const pointer = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1, -((event.clientY - rect.top) / rect.height) * 2 + 1);
    raycaster.setFromCamera(pointer, camera);
    const hit = raycaster.intersectObject(surface)[0];
    const panel = document.getElementById("pick");
    if (!hit) { panel.textContent = "no surface here"; return; }
    const { a, b, c } = hit.face;
    const bary = new THREE.Vector3();
    THREE.Triangle.getBarycoord(hit.point, ...[a, b, c].map((i) => new THREE.Vector3().fromArray(data.positions, 3 * i)), bary);
    const mix = (array, stride, k) => bary.x * array[stride * a + k] + bary.y * array[stride * b + k] + bary.z * array[stride * c + k];
    panel.textContent = `patch ${data.patch[a]}  (u, v) = (${mix(data.uv, 2, 0).toFixed(3)}, ${mix(data.uv, 2, 1).toFixed(3)})  ` +
      `K = ${mix(data.gauss, 1, 0).toExponential(3)}  H = ${mix(data.mean, 1, 0).toExponential(3)}`;
  });
  draw();
  window.G1CC_READY = true;
}

main().catch((error) => {
  document.getElementById("pick").textContent = `error: ${error.message}`;
  console.error(error);
});
