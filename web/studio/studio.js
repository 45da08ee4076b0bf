// facerig studio page: the rig in three.js, and the studio server's API (/api) for
// everything computed (speech, transfer, landmark files, scans converted to GLB).
//
// One state for the page (`state`): the face chosen, the slider weights, the caricature
// factor, what is playing and the landmark session. Every feature reads it and none resets
// it: loading a rig (a face, or the same face with speech's visemes) re-applies the weights
// and the caricature; speech and caricature never touch the landmark session.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const $ = (id) => document.getElementById(id);
const BACKGROUND = 0x30343c;
const METRES_PER_UNIT = { mm: 0.001, cm: 0.01, dm: 0.1, m: 1 };

const state = {
  ready: false, busy: false,
  face: null,                 // {ref, url}: the face chosen in the list
  shown: null,                // what is on screen: {ref, root, meshes, dictionary, clip, mixer}
  weights: {},                // slider values by shape name; they survive every reload
  caricature: { factor: 1, basis: null, forRef: null, lastMs: 0 },
  playback: null,             // {kind: 'speech'|'animation', action, duration, audio?, started, samples, audioClock}
  recording: null,            // a recorded voice uploaded for speech: {ref, seconds}
  lastPlayback: null,
  landmark: { names: [], where: {}, active: false, root: null, scanRef: null, scanName: null, toFile: 1000,
    points: [], markers: [], saved: null, download: null, error: null },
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
function addLights(s, cam) {
  s.add(new THREE.HemisphereLight(0xffffff, 0x404040, 1.2));
  const key = new THREE.DirectionalLight(0xffffff, 1.6);
  cam.add(key);
  key.position.set(0.3, 0.4, 1);
  s.add(cam);
}
addLights(scene, camera);
// Each shown mesh's rest positions (for the caricature) and the vertex each glTF vertex came
// from (facerig splits UV seams and records _VERTEX_ID). Kept beside the mesh, not in its
// userData, which three.js copies through JSON on every clone.
const restOf = new WeakMap();
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function resize() {
  const w = view.clientWidth, h = view.clientHeight;
  renderer.setSize(w, h, false);
  renderer.domElement.style.width = w + 'px';
  renderer.domElement.style.height = h + 'px';
  camera.aspect = w / Math.max(1, h);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', () => { resize(); if (state.framed) frame(state.framed, camera, controls); });
resize();

// Frames a Box3 in `cam` so that it fits both the height and the width of the view.
function frame(box, cam = camera, ctl = controls, margin = 1.12) {
  if (cam === camera) state.framed = box.clone();
  const size = box.getSize(new THREE.Vector3()), centre = box.getCenter(new THREE.Vector3());
  const tanHalf = Math.tan(THREE.MathUtils.degToRad(cam.fov / 2));
  const fitH = (size.y / 2) / tanHalf, fitW = (size.x / 2) / (tanHalf * cam.aspect);
  const distance = Math.max(fitH, fitW) * margin + size.z / 2;
  const radius = Math.max(size.x, size.y, size.z);
  if (ctl) ctl.target.copy(centre);
  cam.position.set(centre.x, centre.y, centre.z + distance);
  cam.lookAt(centre);
  cam.near = radius / 100;
  cam.far = distance + radius * 10;
  cam.updateProjectionMatrix();
  if (ctl) ctl.update();
}

// --- messages beside the control that caused them -------------------------------------------
function say(where, text, kind = '') {
  const m = $(where);
  m.textContent = text;
  m.className = 'msg' + (kind ? ' ' + kind : '');
}

// Errors in plain words: the server's are already; the browser's are said as what failed.
function plain(e) {
  const text = (e && e.message) || String(e);
  if (e instanceof TypeError && /fetch|network/i.test(text)) return 'the studio server does not answer: is it still running?';
  return text;
}

async function api(path, options = {}) {
  let r;
  try { r = await fetch(path, options); } catch (e) { throw new Error('the studio server does not answer: is it still running?'); }
  let body = null;
  try { body = await r.json(); } catch (e) { body = { error: `the server answered ${r.status} without a message` }; }
  if (!r.ok) throw new Error(body.error || `the server refused (HTTP ${r.status})`);
  return body;
}
const post = (path, json) => api(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(json) });

const ext = (name) => { const i = name.lastIndexOf('.'); return i < 0 ? '' : name.slice(i).toLowerCase(); };
const isMesh = (f) => ['.ply', '.obj', '.glb'].includes(ext(f.name));
const isImage = (f) => ['.png', '.jpg', '.jpeg'].includes(ext(f.name));

// One scan upload: the mesh, with its texture and landmark file when chosen with it.
async function uploadScan(files) {
  files = [...files];
  const mesh = files.filter(isMesh), images = files.filter(isImage), marks = files.filter((f) => ext(f.name) === '.json');
  const others = files.filter((f) => !isMesh(f) && !isImage(f) && ext(f.name) !== '.json');
  if (others.length) throw new Error(`${others[0].name}: the studio takes scans (.ply .obj .glb), textures (.png .jpg) and landmark files (.json)`);
  if (mesh.length !== 1) throw new Error(mesh.length ? 'choose one scan at a time (with its texture and landmark file)' : 'choose a scan file (.ply .obj .glb)');
  if (images.length > 1 || marks.length > 1) throw new Error('choose at most one texture and one landmark file with the scan');
  const limit = state.maxUploadMb * 1024 * 1024;
  for (const f of files) if (f.size > limit) throw new Error(`${f.name} is ${(f.size / 1048576).toFixed(0)} MB: this studio takes files up to ${state.maxUploadMb} MB`);
  const form = new FormData();
  form.append('file', mesh[0], mesh[0].name);
  if (images.length) form.append('texture', images[0], images[0].name);
  if (marks.length) form.append('landmarks', marks[0], marks[0].name);
  return api('/api/upload', { method: 'POST', body: form });
}

// Runs one job of the page: buttons off meanwhile, progress beside the control, errors there.
async function job(where, label, f) {
  if (state.busy) return;
  state.busy = true;
  for (const c of document.querySelectorAll('.action')) c.disabled = true;
  const t0 = performance.now();
  say(where, label + '…', 'busy');
  const tick = setInterval(async () => {
    let server = '';
    try { const p = await api('/api/progress'); server = p.job ? ` (server: ${p.job})` : ''; } catch (e) { /* shown when the job fails */ }
    if (state.busy) say(where, `${label}… ${((performance.now() - t0) / 1000).toFixed(0)} s${server}`, 'busy');
  }, 1000);
  try {
    const done = await f();
    say(where, done || '');
  } catch (e) {
    say(where, plain(e), 'error');
  } finally {
    clearInterval(tick);
    state.busy = false;
    for (const c of document.querySelectorAll('.action')) c.disabled = false;
    updateControls();
  }
}

// --- rigs, weights and the caricature -----------------------------------------------------------
// A rig on screen, with every mesh's rest positions kept (restOf).
async function showRig(url, ref) {
  const gltf = await new GLTFLoader().loadAsync(url);
  const meshes = [];
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    const g = o.geometry;
    restOf.set(g, { rest: g.attributes.position.array.slice(), source: g.attributes._vertex_id ? g.attributes._vertex_id.array : null });
    if (o.morphTargetDictionary) meshes.push(o);
  });
  if (state.shown) scene.remove(state.shown.root);
  state.shown = { ref, root: gltf.scene, meshes, dictionary: meshes.length ? meshes[0].morphTargetDictionary : {},
    clip: gltf.animations.length ? gltf.animations[0] : null, mixer: new THREE.AnimationMixer(gltf.scene) };
  gltf.scene.visible = !state.landmark.active;
  scene.add(gltf.scene);
  buildSliders();
  applyWeights();
  if (state.mouth && state.mouth.forRef === state.face?.ref) addMouth(state.shown);
  applyCaricature();
  refreshGuideFace();
  return gltf;
}

// --- the mouth interior ------------------------------------------------------------------------
// A dark pocket behind the lips (rig/mouth_interior.h; the server sends it): each of its
// vertices is B * (the lip line's vertices) + D, so its morph targets are B times the lips'
// and it shares the face's weights array: it moves with every shape, speech and caricature.
async function loadMouth(ref) {
  const r = await fetch('/api/mouth?rig=' + encodeURIComponent(ref));
  if (!r.ok) return null;  // not template topology: no pocket, the face still shows
  const buf = await r.arrayBuffer();
  const [L, C, T] = new Int32Array(buf, 0, 3);
  let at = 12;
  const take = (Type, n) => { const a = new Type(buf, at, n); at += n * 4; return a; };
  const loop = take(Int32Array, L), B = take(Float32Array, C * L), D = take(Float32Array, C * 3), F = take(Int32Array, T * 3);
  const colour = take(Float32Array, 3);
  return { forRef: ref, L, C, loop, B, D, F, colour };
}

// B (C by L) times the lip vertices of `array` (a position or morph attribute's array).
function blendLips(m, lipIndex, array, out, offset) {
  for (let c = 0; c < m.C; c += 1) {
    let x = 0, y = 0, z = 0;
    for (let l = 0; l < m.L; l += 1) {
      const w = m.B[c * m.L + l];
      if (!w) continue;
      const v = lipIndex[l] * 3;
      x += w * array[v]; y += w * array[v + 1]; z += w * array[v + 2];
    }
    out[c * 3] = x + (offset ? offset[c * 3] : 0);
    out[c * 3 + 1] = y + (offset ? offset[c * 3 + 1] : 0);
    out[c * 3 + 2] = z + (offset ? offset[c * 3 + 2] : 0);
  }
}

function addMouth(shown) {
  const m = state.mouth, face = shown.meshes[0];
  if (!m || !face) return;
  const g = face.geometry, src = g.attributes._vertex_id ? g.attributes._vertex_id.array : null;
  const glIndex = new Map();
  for (let j = 0; j < g.attributes.position.count; j += 1) { const v = src ? src[j] : j; if (!glIndex.has(v)) glIndex.set(v, j); }
  const lipIndex = Array.from(m.loop, (v) => glIndex.get(v));
  if (lipIndex.some((j) => j === undefined)) return;
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(m.C * 3), 3));
  geometry.setIndex(new THREE.BufferAttribute(new Uint32Array(m.F), 1));
  geometry.morphTargetsRelative = true;
  geometry.morphAttributes.position = (g.morphAttributes.position || []).map((attr) => {
    const d = new Float32Array(m.C * 3);
    blendLips(m, lipIndex, attr.array, d, null);
    return new THREE.BufferAttribute(d, 3);
  });
  const material = new THREE.MeshStandardMaterial({ color: new THREE.Color().setRGB(m.colour[0], m.colour[1], m.colour[2], THREE.LinearSRGBColorSpace), roughness: 1, metalness: 0, side: THREE.DoubleSide });
  const pocket = new THREE.Mesh(geometry, material);
  pocket.name = 'mouth interior';
  pocket.morphTargetInfluences = face.morphTargetInfluences;  // the same array: the same weights
  pocket.morphTargetDictionary = face.morphTargetDictionary;
  pocket.userData.update = () => {
    blendLips(m, lipIndex, g.attributes.position.array, geometry.attributes.position.array, m.D);
    geometry.attributes.position.needsUpdate = true;
    geometry.computeVertexNormals();
    geometry.computeBoundingSphere();
  };
  face.add(pocket);
  shown.mouth = pocket;
}

function setInfluences(w) {
  const s = state.shown;
  if (!s) return;
  for (const [name, i] of Object.entries(s.dictionary)) for (const m of s.meshes) m.morphTargetInfluences[i] = w(name);
}
const applyWeights = () => setInfluences((name) => state.weights[name] || 0);

function weights() {
  const out = {}, s = state.shown;
  if (!s || !s.meshes.length) return out;
  for (const [name, i] of Object.entries(s.dictionary)) out[name] = s.meshes[0].morphTargetInfluences[i];
  return out;
}

// P' = P + (F - 1) E on every vertex: the library's caricature (the server sends E, the
// face minus the average carried into its frame), done here so the slider answers at once.
function applyCaricature() {
  const t0 = performance.now();
  const s = state.shown, c = state.caricature;
  if (!s) return;
  const F = c.factor, E = c.basis && c.forRef === state.face?.ref ? c.basis : null;
  s.root.traverse((o) => {
    const kept = o.isMesh && restOf.get(o.geometry);
    if (!kept) return;
    const pos = o.geometry.attributes.position, rest = kept.rest, src = kept.source;
    const n = pos.count;
    if (!E || (!src && n * 3 !== E.length) || F === 1) {
      pos.array.set(rest);
    } else {
      for (let j = 0; j < n; j += 1) {
        const v = (src ? src[j] : j) * 3;
        for (let k = 0; k < 3; k += 1) pos.array[j * 3 + k] = rest[j * 3 + k] + (F - 1) * E[v + k];
      }
    }
    pos.needsUpdate = true;
    o.geometry.computeVertexNormals();
    o.geometry.computeBoundingSphere();
  });
  if (s.mouth) s.mouth.userData.update();
  c.lastMs = performance.now() - t0;
}

// The same shapes as sliders: expressions first, visemes and the rest after them.
function buildSliders() {
  const box = $('sliders'), s = state.shown;
  box.innerHTML = '';
  const dict = s ? s.dictionary : {};
  const rank = (n) => (n.startsWith('viseme_') ? 2 : n === 'eyes_closed' || n.startsWith('blink') ? 1 : 0);
  const names = Object.keys(dict).sort((a, b) => (rank(a) - rank(b)) || (dict[a] - dict[b]));
  // Visemes and blinks (speech drives them) folded away under the expressions.
  const more = document.createElement('details');
  more.id = 'more-shapes';
  more.open = state.moreOpen || false;
  more.addEventListener('toggle', () => { state.moreOpen = more.open; });
  const summary = document.createElement('summary');
  more.appendChild(summary);
  for (const name of names) {
    const row = document.createElement('div');
    row.className = 'slider';
    const label = document.createElement('span');
    label.textContent = name;
    const input = document.createElement('input');
    Object.assign(input, { type: 'range', min: 0, max: 1, step: 0.01, value: state.weights[name] || 0 });
    input.dataset.shape = name;
    input.id = 'slider-' + name;
    input.setAttribute('aria-label', name);
    const value = document.createElement('span');
    value.textContent = Number(input.value).toFixed(2);
    input.addEventListener('input', () => {
      state.weights[name] = Number(input.value);
      value.textContent = Number(input.value).toFixed(2);
      if (!state.playback) applyWeights();
    });
    row.append(label, input, value);
    (rank(name) ? more : box).appendChild(row);
  }
  const folded = names.filter(rank).length;
  summary.textContent = `blinks and visemes (${folded})`;
  if (folded) box.appendChild(more);
}

function resetSliders() {
  state.weights = {};
  for (const input of document.querySelectorAll('#sliders input')) {
    input.value = 0;
    input.nextSibling.textContent = '0.00';
  }
  if (!state.playback) applyWeights();
}

async function refreshRigs() {
  const info = await api('/api/rigs');
  state.maxUploadMb = info.max_upload_mb;
  state.hasAverage = info.average;
  const sel = $('rig'), keep = sel.value;
  sel.innerHTML = '';
  for (const r of info.rigs) {
    const o = document.createElement('option');
    o.value = r.ref;
    o.textContent = r.made_here ? `${r.name} (made here)` : r.name;
    o.dataset.url = r.url;
    sel.appendChild(o);
  }
  if (keep) sel.value = keep;
  $('caricature').disabled = !info.average;
  $('caricature-save').hidden = !info.average;
  $('caricature-hint').textContent = info.average ? 'pushes the face away from the average (above 1) or towards it (below 1)'
    : 'start the studio with an average face (facerig studio RIG.glb --average AVG.glb) to use this';
  return info;
}

async function refreshScans(select = {}) {
  const { scans } = await api('/api/scans');
  for (const id of ['transfer-scan-list', 'landmark-scan-list']) {
    const sel = $(id), keep = select[id] || sel.value;
    while (sel.options.length > 1) sel.remove(1);
    for (const s of scans) {
      const o = document.createElement('option');
      o.value = s.ref;
      o.textContent = s.name + (s.landmarks ? ' (has landmarks)' : '');
      o.dataset.url = s.url;
      sel.appendChild(o);
    }
    sel.value = keep && [...sel.options].some((o) => o.value === keep) ? keep : '';
  }
  return scans;
}

async function chooseFace(ref) {
  const o = [...$('rig').options].find((x) => x.value === ref);
  if (!o) return '';
  stopPlayback();
  state.face = { ref, url: o.dataset.url };
  $('rig').value = ref;
  state.mouth = await loadMouth(ref);
  await showRig(o.dataset.url, ref);
  if (state.hasAverage) {
    const r = await fetch('/api/caricature-direction?rig=' + encodeURIComponent(ref));
    if (!r.ok) throw new Error((await r.json().catch(() => ({}))).error || `the caricature could not be prepared (HTTP ${r.status})`);
    state.caricature.basis = new Float32Array(await r.arrayBuffer());
    state.caricature.forRef = ref;
    applyCaricature();
  }
  if (!state.landmark.active) frame(new THREE.Box3().setFromObject(state.shown.root));
  return `${o.textContent}: ${Object.keys(state.shown.dictionary).length} shapes`;
}

// --- playing: an animation or speech, once or in a loop, and Stop --------------------------------
function playAnimation() {
  if (!state.shown?.clip) return;
  stopPlayback();
  const action = state.shown.mixer.clipAction(state.shown.clip);
  action.reset().play();
  state.playback = { kind: 'animation', action, duration: state.shown.clip.duration, started: performance.now(), samples: [] };
  updateControls();
}

function stopPlayback() {
  const p = state.playback;
  if (!p) return;
  if (p.audio) p.audio.pause();
  if (state.shown) state.shown.mixer.stopAllAction();
  p.done = true;
  state.lastPlayback = p;
  state.playback = null;
  applyWeights();
  updateControls();
}

// --- a recorded voice: uploaded, or recorded here (decoded by the browser, sent as WAV) -----------
async function uploadFile(file, name = file.name) {
  const limit = state.maxUploadMb * 1024 * 1024;
  if (file.size > limit) throw new Error(`${name} is ${(file.size / 1048576).toFixed(0)} MB: this studio takes files up to ${state.maxUploadMb} MB`);
  const form = new FormData();
  form.append('file', file, name);
  return api('/api/upload', { method: 'POST', body: form });
}

function showRecording() {
  const r = state.recording;
  $('recording-forget').hidden = !r;
  $('recording-state').textContent = r ? `your voice: ${r.ref.split('/')[1]} (${r.seconds.toFixed(1)} s); the text above must be what it says`
    : 'with a recording, the text above is what it says: the face speaks in that voice';
}

async function useRecordingFile(file) {
  if (!['.wav', '.flac', '.ogg'].includes(ext(file.name))) throw new Error(`${file.name}: a recording must be .wav, .flac or .ogg`);
  state.recording = await uploadFile(file);
  $('speak-audio').value = '';
  showRecording();
  return 'recording ready: press Speak';
}

// 16-bit mono PCM WAV of an AudioBuffer (its channels averaged).
function wavOf(buffer) {
  const n = buffer.length, rate = buffer.sampleRate, out = new DataView(new ArrayBuffer(44 + 2 * n));
  const text = (at, s) => { for (let i = 0; i < s.length; i += 1) out.setUint8(at + i, s.charCodeAt(i)); };
  text(0, 'RIFF'); out.setUint32(4, 36 + 2 * n, true); text(8, 'WAVEfmt '); out.setUint32(16, 16, true);
  out.setUint16(20, 1, true); out.setUint16(22, 1, true); out.setUint32(24, rate, true); out.setUint32(28, 2 * rate, true);
  out.setUint16(32, 2, true); out.setUint16(34, 16, true); text(36, 'data'); out.setUint32(40, 2 * n, true);
  const channels = Array.from({ length: buffer.numberOfChannels }, (_, c) => buffer.getChannelData(c));
  for (let i = 0; i < n; i += 1) {
    let v = 0;
    for (const ch of channels) v += ch[i] / channels.length;
    out.setInt16(44 + 2 * i, Math.max(-1, Math.min(1, v)) * 32767, true);
  }
  return new Blob([out], { type: 'audio/wav' });
}

async function toggleRecord() {
  if (state.recorder) { state.recorder.stop(); return ''; }
  if (!navigator.mediaDevices?.getUserMedia) throw new Error('this browser gives the page no microphone (open the studio at http://127.0.0.1, or upload a file)');
  let stream;
  try { stream = await navigator.mediaDevices.getUserMedia({ audio: true }); } catch (e) { throw new Error('the microphone was not allowed, or there is none: upload a recording instead'); }
  const chunks = [];
  const rec = new MediaRecorder(stream);
  state.recorder = rec;
  rec.ondataavailable = (e) => chunks.push(e.data);
  rec.onstop = () => {
    stream.getTracks().forEach((t) => t.stop());
    state.recorder = null;
    $('record').textContent = 'Record';
    job('speak-msg', 'reading the recording', async () => {
      const ctx = new AudioContext();
      const decoded = await ctx.decodeAudioData(await new Blob(chunks).arrayBuffer());
      ctx.close();
      return useRecordingFile(new File([wavOf(decoded)], 'recording.wav', { type: 'audio/wav' }));
    });
  };
  rec.start();
  $('record').textContent = 'Stop recording';
  $('record').disabled = false;
  say('speak-msg', 'recording… say the text above, then press Stop recording', 'busy');
  return '';
}

async function speak() {
  if (!state.face) throw new Error('choose a face first');
  const text = $('text').value.trim();
  if (!text) throw new Error(state.recording ? 'type what the recording says' : 'type something for the face to say');
  const body = { rig: state.face.ref, text, lang: $('lang').value };
  if (state.recording) body.audio = state.recording.ref;
  const res = await post('/api/speak', body);
  stopPlayback();
  await showRig(res.rig, res.ref);  // the same face with its visemes and the utterance's animation
  const audio = new Audio(res.audio);
  const action = state.shown.mixer.clipAction(state.shown.clip);
  action.reset().play();
  state.playback = { kind: 'speech', audio, action, started: performance.now(), duration: res.duration, samples: [], audioClock: false };
  try { await audio.play(); } catch (e) { /* no sound device or autoplay refused: the wall clock drives the face */ }
  updateControls();
  return `speaking: ${res.duration.toFixed(1)} s`;
}

// The sound is the clock where it plays; the wall clock stands in where it cannot.
function playbackTime(p) {
  if (p.audio) {
    if (p.audio.currentTime > 0) p.audioClock = true;
    if (p.audioClock) return p.audio.currentTime;
  }
  return (performance.now() - p.started) / 1000;
}

function restart(p) {
  p.started = performance.now();
  if (p.audio) { p.audio.currentTime = 0; p.audio.play().catch(() => {}); p.audioClock = false; }
}

function updateControls() {
  $('play').disabled = !state.shown?.clip || state.shown.ref !== state.face?.ref;
  $('stop').disabled = !state.playback;
  $('landmark-undo').disabled = !state.landmark.points.length;
}

// --- caricature and transfer --------------------------------------------------------------
function caricatureInput() {
  state.caricature.factor = Number($('caricature').value);
  $('factor').textContent = state.caricature.factor.toFixed(2);
  applyCaricature();
}

async function saveCaricature() {
  if (!state.face) throw new Error('choose a face first');
  const res = await post('/api/caricature', { rig: state.face.ref, factor: state.caricature.factor });
  await refreshRigs();
  return `saved as ${res.ref.split('/')[1]} in the face list`;
}

async function transfer() {
  if (!state.face) throw new Error('choose a face first');
  const files = $('transfer-files').files;
  let scan = $('transfer-scan-list').value;
  if (files.length) {
    const up = await uploadScan(files);
    scan = up.ref;
    await refreshScans({ 'transfer-scan-list': scan });
    $('transfer-files').value = '';
  }
  if (!scan) throw new Error('choose a scan from the list, or upload one');
  const res = await post('/api/transfer', { rig: state.face.ref, scan });
  await refreshRigs();
  await chooseFace(res.ref);
  return `the face's shapes moved onto ${scan.split('/')[1]}: now showing ${res.ref.split('/')[1]}`;
}

// --- the landmark tool --------------------------------------------------------------------
// The guide: the current face, from the front, with the next point marked; in its own canvas.
const guide = { renderer: null, scene: new THREE.Scene(), camera: new THREE.PerspectiveCamera(24, 300 / 240, 0.001, 100), face: null, dot: null };
addLights(guide.scene, guide.camera);

function refreshGuideFace() {
  if (!guide.renderer || !state.shown) return;
  if (guide.face) guide.scene.remove(guide.face);
  guide.face = state.shown.root.clone(true);
  guide.face.visible = true;
  guide.face.traverse((o) => { if (o.morphTargetInfluences) o.morphTargetInfluences.fill(0); });  // the guide is neutral
  guide.scene.add(guide.face);
  frame(new THREE.Box3().setFromObject(guide.face), guide.camera, null, 1.05);
  showNextLandmark();
}

function drawGuide() {
  if (guide.renderer && state.landmark.active) guide.renderer.render(guide.scene, guide.camera);
}

function scanBox() { return new THREE.Box3().setFromObject(state.landmark.root); }
function markerSize() { return scanBox().getSize(new THREE.Vector3()).y * 0.01; }

async function startLandmarks(ref, url, name) {
  const gltf = await new GLTFLoader().loadAsync(url);
  const units = gltf.asset?.extras?.facerig?.units || 'm';
  const lm = state.landmark;
  endLandmarks();
  lm.root = gltf.scene;
  lm.root.traverse((o) => {
    if (!o.isMesh) return;
    o.material.side = THREE.DoubleSide;
    if (!o.material.map) o.material.color = new THREE.Color(0xd8c3b0);
  });
  lm.scanRef = ref;
  lm.scanName = name;
  lm.toFile = 1 / (METRES_PER_UNIT[units] || 1);
  Object.assign(lm, { points: [], markers: [], saved: null, download: null, error: null, active: true });
  scene.add(lm.root);
  if (state.shown) state.shown.root.visible = false;
  if (!guide.renderer) {
    guide.renderer = new THREE.WebGLRenderer({ canvas: $('landmark-guide'), antialias: true, preserveDrawingBuffer: true });
    guide.renderer.setPixelRatio(1);
    guide.renderer.setClearColor(BACKGROUND);
  }
  $('landmark-idle').hidden = true;
  $('landmark-session').hidden = false;
  $('landmark-download').hidden = true;
  $('landmark-section').classList.add('active');
  $('landmark-section').scrollIntoView({ block: 'start' });  // the next point and Undo in sight
  refreshGuideFace();
  frame(scanBox());
  showNextLandmark();
  updateControls();
  return `mark the 48 points on ${name}`;
}

function endLandmarks() {
  const lm = state.landmark;
  if (lm.root) scene.remove(lm.root);
  for (const m of lm.markers) scene.remove(m);
  Object.assign(lm, { active: false, root: null, markers: [], points: [] });
  $('landmark-idle').hidden = false;
  $('landmark-session').hidden = true;
  $('landmark-section').classList.remove('active');
  if (state.shown) {
    state.shown.root.visible = true;
    frame(new THREE.Box3().setFromObject(state.shown.root));
  }
  updateControls();
}

function showNextLandmark() {
  const lm = state.landmark;
  const k = lm.points.length;
  updateControls();
  if (lm.active) $('landmark-session').scrollIntoView({ block: 'nearest' });  // the next point and Undo in sight
  if (guide.dot) { guide.dot.removeFromParent(); guide.dot = null; }
  if (k >= lm.names.length) {
    $('landmark-next').textContent = lm.saved ? 'all 48 placed and saved' : 'all 48 placed';
    $('landmark-where').textContent = lm.saved ? `saved as ${lm.saved.split('/')[1]}: the transfer uses it for this scan` : 'checking them…';
    return;
  }
  $('landmark-next').textContent = `next: ${k + 1} of 48 — ${lm.names[k].replaceAll('_', ' ')}`;
  $('landmark-where').textContent = lm.where[lm.names[k]] || '';
  if (guide.face) {
    let mesh = null;
    guide.face.traverse((o) => { if (o.isMesh && !mesh) mesh = o; });
    if (mesh) {  // vertex k of every facerig rig is landmark k
      const p = new THREE.Vector3().fromBufferAttribute(mesh.geometry.attributes.position, k);
      mesh.localToWorld(p);
      const r = new THREE.Box3().setFromObject(guide.face).getSize(new THREE.Vector3()).y * 0.03;
      const dot = new THREE.Group();
      dot.add(new THREE.Mesh(new THREE.SphereGeometry(r, 16, 12), new THREE.MeshBasicMaterial({ color: 0xff2020, depthTest: false })));
      const ring = new THREE.Mesh(new THREE.RingGeometry(r * 1.8, r * 2.4, 32), new THREE.MeshBasicMaterial({ color: 0xffff40, depthTest: false }));
      dot.add(ring);
      dot.position.copy(p);
      dot.renderOrder = 10;
      for (const c of dot.children) c.renderOrder = 10;
      guide.scene.add(dot);
      guide.dot = dot;
    }
  }
}

function pickOnScan(clientX, clientY) {
  const lm = state.landmark;
  const rect = renderer.domElement.getBoundingClientRect();
  const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
  const ray = new THREE.Raycaster();
  ray.setFromCamera(ndc, camera);
  const hit = ray.intersectObject(lm.root, true)[0];
  if (hit) return hit.point.clone();
  // At the scan's edge a click may just miss: take the vertex nearest on screen (15 px).
  let best = null, bestD = 15 * 15;
  const v = new THREE.Vector3();
  lm.root.traverse((o) => {
    if (!o.isMesh) return;
    const pos = o.geometry.attributes.position;
    for (let i = 0; i < pos.count; i += 1) {
      v.fromBufferAttribute(pos, i);
      o.localToWorld(v);
      const w = v.clone();
      v.project(camera);
      const dx = (v.x + 1) / 2 * rect.width + rect.left - clientX, dy = (1 - v.y) / 2 * rect.height + rect.top - clientY;
      const d = dx * dx + dy * dy;
      if (d < bestD) { bestD = d; best = w; }
    }
  });
  return best;
}

async function placeLandmark(p) {
  const lm = state.landmark;
  lm.points.push([p.x * lm.toFile, p.y * lm.toFile, p.z * lm.toFile]);
  const dot = new THREE.Mesh(new THREE.SphereGeometry(markerSize(), 12, 8), new THREE.MeshBasicMaterial({ color: 0xffd000 }));
  dot.position.copy(p);
  scene.add(dot);
  lm.markers.push(dot);
  showNextLandmark();
  if (lm.points.length === lm.names.length) {
    const points = {};
    lm.names.forEach((n, i) => { points[n] = lm.points[i]; });
    while (state.busy) await sleep(100);  // another job (speech, say) finishes first
    await job('landmark-msg', 'checking and saving the 48 points', async () => {
      try {
        const res = await post('/api/landmarks', { scan: lm.scanRef, points });
        lm.saved = res.ref;
        lm.download = res.download;
        lm.error = null;
        const a = $('landmark-download');
        a.href = res.download;
        a.textContent = `Download ${res.ref.split('/')[1]}`;
        a.hidden = false;
        await refreshScans();
        return `saved ${res.ref.split('/')[1]}`;
      } catch (e) {
        lm.error = e.message;
        throw new Error(`${e.message} — undo the points that are off and place them again`);
      }
    });
    showNextLandmark();
  }
}

function undoLandmark() {
  const lm = state.landmark;
  if (!lm.active || !lm.points.length) return;
  lm.points.pop();
  scene.remove(lm.markers.pop());
  lm.saved = null;
  lm.error = null;
  $('landmark-download').hidden = true;
  say('landmark-msg', '');
  showNextLandmark();
}

let down = null;
renderer.domElement.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
renderer.domElement.addEventListener('pointerup', (e) => {
  const lm = state.landmark;
  if (!down || !lm.active || lm.points.length >= lm.names.length) return;
  const moved = Math.hypot(e.clientX - down[0], e.clientY - down[1]);
  down = null;
  if (moved > 4) return;  // that was an orbit, not a click
  const p = pickOnScan(e.clientX, e.clientY);
  if (p) placeLandmark(p);
  else say('landmark-msg', 'that click was not on the scan: click on its surface', 'error');
});
window.addEventListener('keydown', (e) => {
  const a = document.activeElement;
  const typing = a && (a.tagName === 'TEXTAREA' || (a.tagName === 'INPUT' && ['text', 'search', 'number'].includes(a.type)));
  if (typing || !state.landmark.active) return;
  if ((e.key === 'z' && (e.ctrlKey || e.metaKey)) || e.key === 'Backspace') { e.preventDefault(); undoLandmark(); }
});

async function landmarkFromFiles(files) {
  const up = await uploadScan(files);
  $('landmark-scan').value = '';
  await refreshScans();
  return startLandmarks(up.ref, up.url, up.ref.split('/')[1]);
}

// --- wiring -------------------------------------------------------------------------------
$('rig').addEventListener('change', () => job('face-msg', 'loading the face', () => chooseFace($('rig').value)));
$('reset').addEventListener('click', resetSliders);
$('play').addEventListener('click', playAnimation);
$('stop').addEventListener('click', stopPlayback);
$('speak').addEventListener('click', () => job('speak-msg', state.recording ? 'timing the face to the recording' : 'making the speech', speak));
$('speak-audio').addEventListener('change', () => job('speak-msg', 'uploading the recording', () => useRecordingFile($('speak-audio').files[0])));
$('record').addEventListener('click', () => { if (state.recorder) state.recorder.stop(); else toggleRecord().catch((e) => say('speak-msg', plain(e), 'error')); });
$('recording-forget').addEventListener('click', () => { state.recording = null; showRecording(); say('speak-msg', ''); });
$('caricature').addEventListener('input', caricatureInput);
$('caricature-save').addEventListener('click', () => job('caricature-msg', 'saving the caricature', saveCaricature));
$('transfer').addEventListener('click', () => job('transfer-msg', 'transferring', transfer));
$('landmark-scan').addEventListener('change', () => job('landmark-msg', 'reading the scan', () => landmarkFromFiles($('landmark-scan').files)));
$('landmark-scan-list').addEventListener('change', () => {
  const o = $('landmark-scan-list').selectedOptions[0];
  if (o && o.value) job('landmark-msg', 'loading the scan', () => startLandmarks(o.value, o.dataset.url, o.value.split('/')[1]));
});
$('landmark-undo').addEventListener('click', undoLandmark);
$('landmark-finish').addEventListener('click', () => { endLandmarks(); say('landmark-msg', ''); $('landmark-scan-list').value = ''; });

function animate() {
  requestAnimationFrame(animate);
  const p = state.playback;
  if (p && state.shown) {
    let t = playbackTime(p);
    const ended = t >= p.duration || (p.audio && p.audio.ended);
    if (ended && $('loop').checked) { restart(p); t = 0; }
    state.shown.mixer.setTime(Math.min(t, p.duration));
    // The sliders' expressions stay on top of what plays (speech animates the visemes).
    for (const [name, w] of Object.entries(state.weights)) {
      const i = state.shown.dictionary[name];
      if (i === undefined || !w) continue;
      for (const m of state.shown.meshes) m.morphTargetInfluences[i] = Math.min(1, m.morphTargetInfluences[i] + w);
    }
    p.samples.push({ t, w: weights() });
    if (p.samples.length > 600) p.samples.shift();
    if (ended && !$('loop').checked) stopPlayback();
  }
  controls.update();
  renderer.render(scene, camera);
  drawGuide();
}

// For people: nothing. For the end-to-end tests: what the page shows, in numbers.
function nonBackground(gl) {
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const br = px[0], bg = px[1], bb = px[2];  // the background as drawn: the corner pixel
  let n = 0;
  for (let i = 0; i < px.length; i += 4) if (Math.abs(px[i] - br) + Math.abs(px[i + 1] - bg) + Math.abs(px[i + 2] - bb) > 24) n += 1;
  return n / (w * h);
}
window.studio = {
  get ready() { return state.ready; },
  get busy() { return state.busy; },
  weights,
  get face() { return state.face?.ref || null; },
  get shown() { return state.shown?.ref || null; },
  get caricature() { return { factor: state.caricature.factor, ms: state.caricature.lastMs, loaded: !!state.caricature.basis }; },
  // Mean distance (metres) of the shown face from its rest shape: 0 at factor 1.
  caricatureOffset() {
    const m = state.shown?.meshes[0];
    if (!m) return 0;
    const pos = m.geometry.attributes.position.array, rest = restOf.get(m.geometry).rest;
    let s = 0;
    for (let i = 0; i < pos.length; i += 3) s += Math.hypot(pos[i] - rest[i], pos[i + 1] - rest[i + 1], pos[i + 2] - rest[i + 2]);
    return s / (pos.length / 3);
  },
  get playing() { return !!state.playback; },
  get speaking() { return state.playback?.kind === 'speech'; },
  get recording() { return state.recording || null; },
  get speech() { const s = state.playback || state.lastPlayback; return s ? { kind: s.kind, duration: s.duration, samples: s.samples, audioClock: !!s.audioClock, done: !!s.done } : null; },
  get landmarks() { const l = state.landmark; return { active: l.active, placed: l.points.length, saved: l.saved, download: l.download, error: l.error, scanLoaded: !!l.root, next: l.names[l.points.length] || null }; },
  // A point in the landmark scan's file coordinates -> where it is on the screen.
  screenOf([x, y, z]) {
    const rect = renderer.domElement.getBoundingClientRect();
    const s = state.landmark.active ? 1 / state.landmark.toFile : 1;
    const v = new THREE.Vector3(x * s, y * s, z * s).project(camera);
    return { x: rect.left + (v.x + 1) / 2 * rect.width, y: rect.top + (1 - v.y) / 2 * rect.height, visible: Math.abs(v.x) <= 1 && Math.abs(v.y) <= 1 };
  },
  // The on-screen height of the landmark scan (or the face), in CSS pixels.
  shownHeightPx() {
    const root = state.landmark.active ? state.landmark.root : state.shown?.root;
    if (!root) return 0;
    const b = new THREE.Box3().setFromObject(root);
    const rect = renderer.domElement.getBoundingClientRect();
    const ys = [];
    for (const x of [b.min.x, b.max.x]) for (const y of [b.min.y, b.max.y]) for (const z of [b.min.z, b.max.z]) ys.push(new THREE.Vector3(x, y, z).project(camera).y);
    return (Math.max(...ys) - Math.min(...ys)) / 2 * rect.height;
  },
  nonBackgroundPixels() { return nonBackground(renderer.getContext()); },
  // Where the middle of the open mouth is on screen (between vertices 16 and 20, the inner lip
  // centres, posed as the weights pose them) and the colour drawn there.
  mouthCentre() {
    const face = state.shown?.meshes[0];
    if (!face) return null;
    const g = face.geometry, src = g.attributes._vertex_id?.array;
    const find = (v) => { if (!src) return v; for (let j = 0; j < src.length; j += 1) if (src[j] === v) return j; return -1; };
    const posed = (v) => {
      const j = find(v), p = new THREE.Vector3().fromBufferAttribute(g.attributes.position, j);
      (g.morphAttributes.position || []).forEach((a, k) => p.addScaledVector(new THREE.Vector3().fromBufferAttribute(a, j), face.morphTargetInfluences[k]));
      return face.localToWorld(p);
    };
    const mid = posed(16).add(posed(20)).multiplyScalar(0.5);
    const rect = renderer.domElement.getBoundingClientRect();
    const v = mid.clone().project(camera);
    const x = Math.round((v.x + 1) / 2 * rect.width), y = Math.round((1 - v.y) / 2 * rect.height);
    const gl = renderer.getContext(), px = new Uint8Array(4);
    gl.readPixels(x, gl.drawingBufferHeight - 1 - y, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
    const bg = new Uint8Array(4);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, bg);
    return { x: rect.left + x, y: rect.top + y, rgb: [px[0], px[1], px[2]], background: [bg[0], bg[1], bg[2]], gap: posed(16).distanceTo(posed(20)) };
  },
  get mouth() { const p = state.shown?.mouth; return p ? { vertices: p.geometry.attributes.position.count, shapes: p.geometry.morphAttributes.position.length } : null; },
  guidePixels() { return guide.renderer ? nonBackground(guide.renderer.getContext()) : 0; },
};

(async () => {
  animate();
  try {
    const [template, where] = await Promise.all([api('/api/template'), fetch('/landmark-guide.json').then((r) => r.json()).catch(() => ({ points: {} }))]);
    state.landmark.names = template.names;
    state.landmark.where = where.points || {};
    const info = await refreshRigs();
    await refreshScans();
    if (info.rigs.length) say('face-msg', await chooseFace(info.rigs[0].ref));
    else say('face-msg', 'no faces yet: start the studio with a rig (facerig studio RIG.glb), or transfer one onto a scan below');
  } catch (e) {
    say('face-msg', plain(e), 'error');
  }
  state.readyMs = performance.now();  // from the start of navigation
  state.ready = true;
  updateControls();
})();
Object.defineProperty(window.studio, 'readyMs', { get: () => state.readyMs });
