// facerig studio page: the rig in three.js, and the studio server's API (/api) for
// everything computed (speech, caricature, transfer, landmark files).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { PLYLoader } from 'three/addons/loaders/PLYLoader.js';
import { OBJLoader } from 'three/addons/loaders/OBJLoader.js';

const $ = (id) => document.getElementById(id);
const BACKGROUND = 0x30343c;

const state = {
  ready: false, busy: false, root: null, meshes: [], dictionary: {}, clip: null, mixer: null,
  baseRef: null, rigRef: null,                     // the face chosen, and the rig on screen
  speech: null,                                     // {audio, action, started, samples}
  landmark: { names: [], scan: null, scanRef: null, points: [], markers: [], saved: null, guide: null },
};

// --- the view -----------------------------------------------------------------------------
const view = $('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setClearColor(BACKGROUND);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(30, 1, 0.001, 100);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 1.2));
const key = new THREE.DirectionalLight(0xffffff, 1.6);
camera.add(key);
key.position.set(0.3, 0.4, 1);
scene.add(camera);
const clock = new THREE.Clock();

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h, false);
  renderer.domElement.style.width = w + 'px';
  renderer.domElement.style.height = h + 'px';
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();

// Frames a Box3, or an object's bounds.
function frame(what) {
  const box = what.isBox3 ? what : new THREE.Box3().setFromObject(what);
  const size = box.getSize(new THREE.Vector3()), centre = box.getCenter(new THREE.Vector3());
  const radius = Math.max(size.x, size.y, size.z);
  controls.target.copy(centre);
  camera.position.set(centre.x, centre.y, centre.z + radius * 2.2);
  camera.near = radius / 100;
  camera.far = radius * 100;
  camera.updateProjectionMatrix();
  controls.update();
}

function status(text, error = false) {
  const s = $('status');
  s.textContent = text;
  s.className = error ? 'error' : '';
}

async function api(path, options = {}) {
  const r = await fetch(path, options);
  let body = null;
  try { body = await r.json(); } catch (e) { body = { error: `HTTP ${r.status}` }; }
  if (!r.ok) throw new Error(body.error || `HTTP ${r.status}`);
  return body;
}
const post = (path, json) => api(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(json) });

async function upload(file) {
  const form = new FormData();
  form.append('file', file, file.name);
  return api('/api/upload', { method: 'POST', body: form });
}

// --- rigs and sliders ---------------------------------------------------------------------
function clearView() {
  if (state.root) scene.remove(state.root);
  if (state.landmark.scan) scene.remove(state.landmark.scan);
  if (state.landmark.guide) scene.remove(state.landmark.guide);
  for (const m of state.landmark.markers) scene.remove(m);
  state.landmark.markers = [];
  state.landmark.scan = null;
  state.landmark.guide = null;
}

async function loadRig(url, ref) {
  const gltf = await new GLTFLoader().loadAsync(url);
  stopSpeech();
  clearView();
  state.root = gltf.scene;
  state.meshes = [];
  gltf.scene.traverse((o) => { if (o.isMesh && o.morphTargetDictionary) state.meshes.push(o); });
  state.dictionary = state.meshes.length ? state.meshes[0].morphTargetDictionary : {};
  state.clip = gltf.animations.length ? gltf.animations[0] : null;
  state.mixer = new THREE.AnimationMixer(gltf.scene);
  state.rigRef = ref;
  scene.add(gltf.scene);
  frame(gltf.scene);
  buildSliders();
  $('play').disabled = !state.clip;
}

function setWeight(name, value) {
  const i = state.dictionary[name];
  if (i === undefined) return;
  for (const m of state.meshes) m.morphTargetInfluences[i] = value;
}

function weights() {
  const out = {};
  if (!state.meshes.length) return out;
  for (const [name, i] of Object.entries(state.dictionary)) out[name] = state.meshes[0].morphTargetInfluences[i];
  return out;
}

function buildSliders() {
  const box = $('sliders');
  box.innerHTML = '';
  // Expressions first; visemes and the rest after them.
  const names = Object.keys(state.dictionary).sort((a, b) => (a.startsWith('viseme_') - b.startsWith('viseme_')) || (state.dictionary[a] - state.dictionary[b]));
  for (const name of names) {
    const row = document.createElement('div');
    row.className = 'slider';
    const label = document.createElement('span');
    label.textContent = name;
    const input = document.createElement('input');
    Object.assign(input, { type: 'range', min: 0, max: 1, step: 0.01, value: 0 });
    input.dataset.shape = name;
    input.id = 'slider-' + name;
    const value = document.createElement('span');
    value.textContent = '0.00';
    input.addEventListener('input', () => {
      stopSpeech();
      setWeight(name, Number(input.value));
      value.textContent = Number(input.value).toFixed(2);
    });
    row.append(label, input, value);
    box.appendChild(row);
  }
}

function resetSliders() {
  for (const input of document.querySelectorAll('#sliders input')) {
    input.value = 0;
    input.dispatchEvent(new Event('input'));
  }
}

async function refreshRigs(select) {
  const info = await api('/api/rigs');
  const sel = $('rig');
  sel.innerHTML = '';
  for (const r of info.rigs) {
    const o = document.createElement('option');
    o.value = r.ref;
    o.textContent = r.ref;
    o.dataset.url = r.url;
    sel.appendChild(o);
  }
  if (select) sel.value = select;
  $('caricature').disabled = !info.average;
  $('caricature-hint').textContent = info.average ? 'pushes the face away from the average (> 1) or towards it (< 1)'
    : 'start the studio with --average AVG.glb to use this';
  return info;
}

async function chooseRig(ref) {
  const o = [...$('rig').options].find((x) => x.value === ref);
  if (!o) return;
  state.baseRef = ref;
  await loadRig(o.dataset.url, ref);
  status(`${ref}: ${Object.keys(state.dictionary).length} shapes`);
}

// --- animation and speech -----------------------------------------------------------------
function playAnimation() {
  if (!state.clip) return;
  stopSpeech();
  state.mixer.stopAllAction();
  state.mixer.clipAction(state.clip).reset().play();
}

function stopSpeech() {
  if (!state.speech) return;
  state.speech.audio.pause();
  state.speech = null;
}

async function speak() {
  if (!state.rigRef) return;
  status('speaking…');
  const res = await post('/api/speak', { rig: state.baseRef, text: $('text').value, lang: $('lang').value });
  await loadRig(res.rig, state.baseRef);
  const audio = new Audio(res.audio);
  const action = state.mixer.clipAction(state.clip);
  action.reset().play();
  state.speech = { audio, action, started: performance.now(), duration: res.duration, samples: [], audioClock: false };
  try { await audio.play(); } catch (e) { /* no sound device or autoplay refused: the wall clock drives the face */ }
  status(`speaking: ${res.duration.toFixed(2)} s`);
}

function speechTime(s) {
  // The sound is the clock where it plays; the wall clock stands in where it cannot.
  if (s.audio.currentTime > 0) s.audioClock = true;
  return s.audioClock ? s.audio.currentTime : (performance.now() - s.started) / 1000;
}

// --- caricature and transfer --------------------------------------------------------------
async function caricature() {
  const f = Number($('caricature').value);
  $('factor').textContent = f.toFixed(1);
  status(`caricature ${f.toFixed(1)}…`);
  const res = await post('/api/caricature', { rig: state.baseRef, factor: f });
  await loadRig(res.rig, state.baseRef);
  status(`caricature at factor ${f.toFixed(1)}`);
}

async function transfer() {
  const scan = $('transfer-scan').files[0], lm = $('transfer-landmarks').files[0];
  if (!scan) throw new Error('choose a neutral scan first');
  status('uploading…');
  const s = await upload(scan);
  const body = { rig: state.baseRef, scan: s.ref };
  if (lm) body.landmarks = (await upload(lm)).ref;
  status('transferring…');
  const res = await post('/api/transfer', body);
  await refreshRigs();
  $('rig').value = res.ref;
  await chooseRig(res.ref);
  status(`transferred onto ${scan.name}: ${res.ref}`);
}

// --- the landmark tool --------------------------------------------------------------------
async function startLandmarks(file) {
  status('uploading the scan…');
  const up = await upload(file);
  const buffer = await file.arrayBuffer();
  let geometry;
  if (file.name.toLowerCase().endsWith('.ply')) geometry = new PLYLoader().parse(buffer);
  else {
    const obj = new OBJLoader().parse(new TextDecoder().decode(buffer));
    obj.traverse((o) => { if (o.isMesh && !geometry) geometry = o.geometry; });
  }
  // WebGL takes 32-bit floats; PLY files may hold doubles.
  for (const [name, attr] of Object.entries(geometry.attributes))
    if (attr.array instanceof Float64Array) geometry.setAttribute(name, new THREE.BufferAttribute(new Float32Array(attr.array), attr.itemSize));
  geometry.computeVertexNormals();
  const scan = new THREE.Mesh(geometry, new THREE.MeshStandardMaterial({ color: 0xd8c3b0, roughness: 0.8, side: THREE.DoubleSide }));
  stopSpeech();
  clearView();
  const lm = state.landmark;
  lm.scan = scan;
  lm.scanRef = up.ref;
  lm.points = [];
  lm.saved = null;
  scene.add(scan);
  // The guide: the current rig beside the scan at the scan's size, its landmark vertex marked.
  if (state.root) {
    const guide = state.root.clone(true);
    const sb = new THREE.Box3().setFromObject(scan), gb = new THREE.Box3().setFromObject(guide);
    const s = sb.getSize(new THREE.Vector3()).y / Math.max(1e-9, gb.getSize(new THREE.Vector3()).y);
    guide.scale.setScalar(s);
    const gb2 = new THREE.Box3().setFromObject(guide);
    guide.position.add(new THREE.Vector3(sb.max.x - gb2.min.x + 0.15 * (sb.max.x - sb.min.x), sb.getCenter(new THREE.Vector3()).y - gb2.getCenter(new THREE.Vector3()).y, 0));
    lm.guide = guide;
    scene.add(guide);
  }
  const bounds = new THREE.Box3().setFromObject(scan);
  if (lm.guide) bounds.union(new THREE.Box3().setFromObject(lm.guide));
  frame(bounds);
  showNextLandmark();
  status(`mark the 48 points on ${file.name}`);
}

function markerSize() {
  const b = new THREE.Box3().setFromObject(state.landmark.scan);
  return b.getSize(new THREE.Vector3()).y * 0.008;
}

function showNextLandmark() {
  const lm = state.landmark;
  const k = lm.points.length;
  $('landmark-undo').disabled = k === 0;
  if (lm.guideMarker) { lm.guideMarker.removeFromParent(); lm.guideMarker = null; }  // (it hangs on the guide's mesh)
  if (k >= lm.names.length) { $('landmark-next').textContent = lm.saved ? `saved ${lm.saved}` : 'saving…'; return; }
  $('landmark-next').textContent = `next: ${k + 1}/48 ${lm.names[k]}`;
  if (lm.guide) {
    let mesh = null;
    lm.guide.traverse((o) => { if (o.isMesh && !mesh) mesh = o; });
    if (mesh) {
      const p = new THREE.Vector3().fromBufferAttribute(mesh.geometry.attributes.position, k);
      const dot = new THREE.Mesh(new THREE.SphereGeometry(markerSize() / lm.guide.scale.x, 12, 8), new THREE.MeshBasicMaterial({ color: 0xff3030 }));
      dot.position.copy(p);
      mesh.add(dot);
      lm.guideMarker = dot;
    }
  }
}

function pickOnScan(clientX, clientY) {
  const lm = state.landmark;
  const rect = renderer.domElement.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
  const ray = new THREE.Raycaster();
  ray.setFromCamera(ndc, camera);
  const hit = ray.intersectObject(lm.scan, false)[0];
  if (hit) return hit.point.clone();
  // At the scan's edge a click may just miss: take the vertex nearest on screen (15 px).
  const pos = lm.scan.geometry.attributes.position;
  let best = null, bestD = 15 * 15;
  const v = new THREE.Vector3();
  for (let i = 0; i < pos.count; i += 1) {
    v.fromBufferAttribute(pos, i).project(camera);
    const dx = (v.x + 1) / 2 * rect.width + rect.left - clientX, dy = (1 - v.y) / 2 * rect.height + rect.top - clientY;
    const d = dx * dx + dy * dy;
    if (d < bestD) { bestD = d; best = i; }
  }
  return best === null ? null : new THREE.Vector3().fromBufferAttribute(pos, best);
}

async function placeLandmark(p) {
  const lm = state.landmark;
  lm.points.push([p.x, p.y, p.z]);
  const dot = new THREE.Mesh(new THREE.SphereGeometry(markerSize(), 12, 8), new THREE.MeshBasicMaterial({ color: 0xffd000 }));
  dot.position.copy(p);
  scene.add(dot);
  lm.markers.push(dot);
  showNextLandmark();
  if (lm.points.length === lm.names.length) {
    const points = {};
    lm.names.forEach((n, i) => { points[n] = lm.points[i]; });
    try {
      const res = await post('/api/landmarks', { scan: lm.scanRef, points });
      lm.saved = res.ref;
      status(`saved ${res.ref}`);
    } catch (e) {
      lm.error = e.message;
      status(e.message, true);
    }
    showNextLandmark();
  }
}

function undoLandmark() {
  const lm = state.landmark;
  if (!lm.points.length) return;
  lm.points.pop();
  scene.remove(lm.markers.pop());
  lm.saved = null;
  showNextLandmark();
}

let down = null;
renderer.domElement.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
renderer.domElement.addEventListener('pointerup', (e) => {
  const lm = state.landmark;
  if (!down || !lm.scan || lm.points.length >= lm.names.length) return;
  const moved = Math.hypot(e.clientX - down[0], e.clientY - down[1]);
  down = null;
  if (moved > 4) return;  // that was an orbit, not a click
  const p = pickOnScan(e.clientX, e.clientY);
  if (p) placeLandmark(p);
});

// --- wiring -------------------------------------------------------------------------------
function guard(f) {
  return async (...args) => {
    state.busy = true;
    try { await f(...args); } catch (e) { status(e.message, true); } finally { state.busy = false; }
  };
}
$('rig').addEventListener('change', guard(() => chooseRig($('rig').value)));
$('reset').addEventListener('click', resetSliders);
$('play').addEventListener('click', playAnimation);
$('speak').addEventListener('click', guard(speak));
$('caricature').addEventListener('change', guard(caricature));
$('caricature').addEventListener('input', () => { $('factor').textContent = Number($('caricature').value).toFixed(1); });
$('transfer').addEventListener('click', guard(transfer));
$('landmark-scan').addEventListener('change', guard(() => startLandmarks($('landmark-scan').files[0])));
$('landmark-undo').addEventListener('click', undoLandmark);

function animate() {
  requestAnimationFrame(animate);
  const dt = clock.getDelta();
  const s = state.speech;
  if (s) {
    const t = speechTime(s);
    state.mixer.setTime(Math.min(t, s.duration));
    s.samples.push({ t, w: weights() });
    if (s.samples.length > 600) s.samples.shift();
    if (t >= s.duration || s.audio.ended) { s.done = true; state.lastSpeech = s; state.speech = null; }
  } else if (state.mixer) {
    state.mixer.update(dt);
  }
  controls.update();
  renderer.render(scene, camera);
}

// For people: nothing. For the end-to-end tests: what the page shows, in numbers.
window.studio = {
  get ready() { return state.ready; },
  get busy() { return state.busy; },
  weights,
  get speaking() { return !!state.speech; },
  get speech() { const s = state.speech || state.lastSpeech; return s ? { duration: s.duration, samples: s.samples, audioClock: s.audioClock, done: !!s.done } : null; },
  get landmarks() { const l = state.landmark; return { placed: l.points.length, saved: l.saved, error: l.error || null, scanLoaded: !!l.scan }; },
  screenOf([x, y, z]) {
    const rect = renderer.domElement.getBoundingClientRect();
    const v = new THREE.Vector3(x, y, z).project(camera);
    return { x: rect.left + (v.x + 1) / 2 * rect.width, y: rect.top + (1 - v.y) / 2 * rect.height };
  },
  nonBackgroundPixels() {
    const gl = renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const px = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
    // The background as drawn (colour management may shift it): the corner pixel.
    const br = px[0], bgG = px[1], bb = px[2];
    let n = 0;
    for (let i = 0; i < px.length; i += 4) if (Math.abs(px[i] - br) + Math.abs(px[i + 1] - bgG) + Math.abs(px[i + 2] - bb) > 24) n += 1;
    return n / (w * h);
  },
};

(async () => {
  animate();
  try {
    state.landmark.names = (await api('/api/template')).names;
    const info = await refreshRigs();
    if (info.rigs.length) await chooseRig(info.rigs[0].ref);
    else status('no rigs yet: start facerig studio RIG.glb, or transfer one onto a scan');
  } catch (e) {
    status(e.message, true);
  }
  state.ready = true;
})();
