// End-to-end test of facerig studio in a real headless Chromium (Debian's, driven by
// playwright-core), as a person uses it, at 1280x800 and at 800x900:
// - the page is ready with three rigs; a slider mixes a shape; the caricature slider answers
//   in the page (ms, no request);
// - features combine: speech keeps the caricature and the sliders, and leaves a landmark
//   session as it was; Stop stops; speech ends by itself unless Loop is on;
// - the landmark tool: the scan framed in a narrow window, the next point explained with a
//   picture, Ctrl+Z, 48 clicks that save a file `facerig landmarks check` accepts, a download;
//   a .glb scan shown, a broken PLY refused in plain words;
// - transfer onto a scan by its landmarks; errors beside the control, without server paths or
//   command-line options; uploads of one name kept apart; speech results not in the face list.
// Screenshots go to OUT (each must show something).
// usage: node studio_e2e.mjs FACERIG_CLI INPUTS_DIR OUT_DIR
//   INPUTS_DIR: r1.glb r2.glb r3.glb avg.glb, subject/ (neutral.ply .png .landmarks.json),
//               neutral.glb (the same scan as GLB), broken.ply, voice.wav (another voice saying
//               "Hello world, this is a talking face." more slowly)
import { spawn, execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../../tools/js/package.json'));
const { chromium } = require('playwright-core');

const [cli, inputs, out] = process.argv.slice(2);
fs.mkdirSync(out, { recursive: true });
const workspace = fs.mkdtempSync(path.join(os.tmpdir(), 'facerig-studio-e2e-'));
const input = (f) => path.join(inputs, f);
const scan = input('subject/neutral.ply'), texture = input('subject/neutral.png'), truthFile = input('subject/neutral.landmarks.json');
const failures = [];
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures.push(what); return ok; };

const server = spawn(cli, ['studio', input('r1.glb'), input('r2.glb'), input('r3.glb'), '--average', input('avg.glb'),
  '--port', '0', '--workspace', workspace], { stdio: ['ignore', 'pipe', 'inherit'] });
const url = await new Promise((resolve, reject) => {
  let text = '';
  server.stdout.on('data', (d) => { text += d; const m = text.match(/http:\/\/[\d.]+:\d+\//); if (m) resolve(m[0]); });
  server.on('exit', (code) => reject(new Error(`facerig studio exited with ${code}: ${text}`)));
  setTimeout(() => reject(new Error('facerig studio did not start in 20 s')), 20000);
});
console.log('studio at', url);
process.on('exit', () => server.kill());  // whatever happens below

const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--no-first-run', '--autoplay-policy=no-user-gesture-required',
    '--use-fake-device-for-media-stream', '--use-fake-ui-for-media-stream'],  // a microphone that beeps
});
const shot = async (page, name, what = 'the view') => {
  const file = path.join(out, `studio-${name}.png`);
  await page.screenshot({ path: file });
  const covered = await page.evaluate(() => window.studio.nonBackgroundPixels());
  check(covered > 0.02, `${name}: screenshot ${path.basename(file)} shows ${what} (${(100 * covered).toFixed(1)} % of the view)`);
};
const truth = JSON.parse(fs.readFileSync(truthFile, 'utf8')).landmarks;
const names = (await (await fetch(url + 'api/template')).json()).names;
const studio = (page, f, arg) => page.evaluate(f, arg);
const wait = (page, f, arg, timeout = 120000) => page.waitForFunction(f, arg, { timeout });
const msg = async (page, id) => page.evaluate((i) => ({ text: document.getElementById(i).textContent, error: document.getElementById(i).classList.contains('error') }), id);
const idle = (page) => wait(page, () => !window.studio.busy);
const plainWords = (text) => !/\/(tmp|home|work|usr|root)\//.test(text) && !/(^|\s)--[a-z]/.test(text) && !/DataView|TypeError|undefined|NaN/.test(text);
const clickPoint = async (page, n) => {
  const p = await studio(page, (q) => window.studio.screenOf(q), truth[n]);
  await page.mouse.click(p.x, p.y);
  return p;
};
const visemeSum = (w) => Object.entries(w).filter(([n]) => n.startsWith('viseme_')).reduce((a, [, v]) => a + v, 0);

async function openPage(width, height) {
  const page = await browser.newPage({ viewport: { width, height } });
  page.setDefaultTimeout(120000);  // (a loaded machine: SwiftShader and the server share 2 cores)
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message.slice(0, 200)));
  page.on('console', (m) => { if (m.type() === 'error' && !m.text().startsWith('Failed to load resource')) errors.push(m.text().slice(0, 200)); });
  page.on('console', (m) => { if (m.type() === 'warning') errors.warnings = (errors.warnings || 0) + 1; });
  const t0 = Date.now();
  await page.goto(url);
  await wait(page, () => window.studio && window.studio.ready);
  return { page, errors, readyS: (Date.now() - t0) / 1000 };
}

async function startSession(page, files) {
  await page.locator('#landmark-scan').setInputFiles(files);
  await wait(page, () => window.studio.landmarks.scanLoaded || document.getElementById('landmark-msg').classList.contains('error'));
  await idle(page);
  await page.waitForTimeout(300);
}

try {
  // ---------------------------------------------------------------- 1280 x 800
  const { page, errors, readyS } = await openPage(1280, 800);
  const readyMs = await studio(page, () => window.studio.readyMs);
  const rigs = await studio(page, () => [...document.getElementById('rig').options].map((o) => o.value));
  // (Times are reported, not asserted: a loaded machine makes them what it likes.)
  check(rigs.length === 3, `ready with ${rigs.length} rigs`);
  console.log(`time ready in ${readyS.toFixed(2)} s from navigation (${(readyMs / 1000).toFixed(2)} s in the page; goal <= 3 s)`);
  const shapes = Object.keys(await studio(page, () => window.studio.weights()));
  check(shapes.includes('joy') && shapes.length >= 6, `the rig loads with its shapes (${shapes.join(', ')})`);
  await shot(page, 'loaded', 'the face');

  // The open mouth shows a dark mouth interior, not the background through the hole.
  const mouth = await studio(page, () => window.studio.mouth);
  check(mouth && mouth.vertices > 100 && mouth.shapes === shapes.length, `a mouth interior of ${mouth?.vertices} vertices rides on the face's ${mouth?.shapes} shapes`);
  await page.locator('#slider-surprise').fill('1');
  await page.waitForTimeout(300);
  const open = await studio(page, () => window.studio.mouthCentre());
  const dist = (a, b) => a.reduce((t, v, i) => t + Math.abs(v - b[i]), 0);
  check(open.gap > 0.004 && dist(open.rgb, open.background) > 24 && Math.max(...open.rgb) < 110 && open.rgb[0] > open.rgb[2],
    `the open mouth (lips ${(open.gap * 1000).toFixed(1)} mm apart) shows a dark interior: rgb ${open.rgb} where the background is ${open.background}`);
  await shot(page, 'mouth-open', 'the open mouth');
  await page.locator('#slider-surprise').fill('0');

  await page.locator('#slider-joy').fill('0.8');
  const joy = (await studio(page, () => window.studio.weights())).joy;
  check(Math.abs(joy - 0.8) < 1e-6, `the joy slider sets the mesh's morph weight (${joy})`);

  // Caricature in the page: no request, and fast.
  let requests = 0;
  const count = (r) => { if (r.url().includes('/api/caricature')) requests += 1; };  // (any caricature request)
  page.on('request', count);
  const times = [];
  for (const f of ['1.5', '0.5', '2']) {
    await page.locator('#caricature').fill(f);
    times.push(await studio(page, () => window.studio.caricature.ms));
  }
  page.off('request', count);
  const offset = await studio(page, () => window.studio.caricatureOffset());
  check(requests === 0 && offset > 1e-4, `caricature 2.0 in the page, no request: the face moved ${(offset * 1000).toFixed(2)} mm on average`);
  console.log(`time caricature ${times.map((t) => t.toFixed(1)).join(', ')} ms per change (goal <= 50)`);
  await shot(page, 'caricature', 'the caricature');

  // Speech keeps the caricature and the slider, and stops by itself.
  await page.locator('#text').fill('Hello world, this is a talking face.');
  await page.locator('#speak').click();
  await wait(page, () => (window.studio.speaking && window.studio.speech.samples.length > 2) || document.getElementById('speak-msg').classList.contains('error'));
  const during = await studio(page, () => ({ offset: window.studio.caricatureOffset(), factor: window.studio.caricature.factor, w: window.studio.weights(), slider: document.getElementById('caricature').value }));
  check(Math.abs(during.offset - offset) < 1e-6 && during.factor === 2 && during.slider === '2',
    `the caricature survives speech (offset ${(during.offset * 1000).toFixed(2)} mm, slider ${during.slider})`);
  check(during.w.joy >= 0.8 - 1e-6, `the joy slider's 0.8 stays on while the face speaks (${during.w.joy.toFixed(2)})`);
  await shot(page, 'speaking', 'the speaking face');
  await wait(page, () => window.studio.speech && window.studio.speech.done);
  const sp = await studio(page, () => window.studio.speech);
  const sums = sp.samples.map((s) => visemeSum(s.w));
  check(sp.duration > 1 && Math.max(...sums) - Math.min(...sums) > 0.3,
    `speech of ${sp.duration.toFixed(2)} s moves the visemes (${(Math.max(...sums) - Math.min(...sums)).toFixed(2)}; ${sp.audioClock ? 'audio' : 'wall'} clock)`);
  await page.waitForTimeout(500);
  const after = await studio(page, () => ({ playing: window.studio.playing, w: window.studio.weights() }));
  check(!after.playing && visemeSum(after.w) < 1e-6 && Math.abs(after.w.joy - 0.8) < 1e-6,
    `after speech the mouth is still (visemes ${visemeSum(after.w).toFixed(3)}), the sliders as they were (joy ${after.w.joy.toFixed(2)})`);

  // A recorded voice: uploaded with its transcript, the face speaks in it, for its length.
  await page.locator('#speak-audio').setInputFiles(input('voice.wav'));
  await wait(page, () => window.studio.recording || document.getElementById('speak-msg').classList.contains('error'));
  const voice = await studio(page, () => window.studio.recording);
  await page.locator('#speak').click();
  await wait(page, () => (window.studio.speaking && window.studio.speech.samples.length > 2) || document.getElementById('speak-msg').classList.contains('error'));
  const spoke = await studio(page, () => window.studio.speech);
  check(voice && Math.abs(spoke.duration - voice.seconds) < 0.05, `a recorded voice (${voice?.seconds.toFixed(2)} s) drives the face for its length (${spoke.duration.toFixed(2)} s): ${(await msg(page, 'speak-msg')).text}`);
  await wait(page, () => window.studio.speech && window.studio.speech.done);
  const spokeAll = await studio(page, () => window.studio.speech);
  const vs = spokeAll.samples.map((x) => visemeSum(x.w));
  check(Math.max(...vs) - Math.min(...vs) > 0.3, `the visemes move with the recording (${(Math.max(...vs) - Math.min(...vs)).toFixed(2)})`);
  // The microphone (Chromium's fake one): recorded, decoded and uploaded as WAV.
  await page.locator('#record').click();
  await page.waitForTimeout(1500);
  await page.locator('#record').click();
  await wait(page, () => (window.studio.recording && window.studio.recording.ref.includes('recording')) || document.getElementById('speak-msg').classList.contains('error'));
  const mic = await studio(page, () => window.studio.recording);
  check(mic && /recording/.test(mic.ref) && mic.seconds > 0.8 && mic.seconds < 3, `the microphone records into ${mic?.ref} (${mic?.seconds?.toFixed(2)} s)`);
  await page.locator('#recording-forget').click();

  // Stop, and Loop.
  await page.locator('#loop').check();
  await page.locator('#speak').click();
  await wait(page, () => window.studio.speaking && window.studio.speech.samples.length > 2);
  await page.waitForTimeout(Math.ceil(sp.duration * 1000) + 800);
  const looping = await studio(page, () => window.studio.playing);
  check(looping, 'with Loop on, speech plays again after its end');
  await page.locator('#stop').click();
  await page.waitForTimeout(300);
  const stopped = await studio(page, () => ({ playing: window.studio.playing, w: window.studio.weights() }));
  check(!stopped.playing && visemeSum(stopped.w) < 1e-6, 'Stop stops it: the mouth is still');
  await page.locator('#loop').uncheck();

  // Results say what they are; speech is not a face of the list.
  await page.locator('#caricature-save').click();
  await idle(page);
  const listed = await studio(page, () => [...document.getElementById('rig').options].map((o) => o.value));
  check(listed.includes('out/r1-caricature-2.00.glb') && !listed.some((r) => /speak|says/.test(r)),
    `the face list: ${listed.join(', ')} (a saved caricature named by face and factor; no speech results)`);

  // Landmark session: speech and caricature leave it as it was; Ctrl+Z undoes.
  await startSession(page, [scan, texture]);
  const lm0 = await studio(page, () => window.studio.landmarks);
  check(lm0.active && lm0.scanLoaded, `a scan with its texture opens in the landmark tool (${(await msg(page, 'landmark-msg')).text})`);
  const height = await studio(page, () => window.studio.shownHeightPx());
  check(height > 400, `the scan fills the view: ${height.toFixed(0)} px tall of 800`);
  const guidePx = await studio(page, () => window.studio.guidePixels());
  const where = await page.locator('#landmark-where').textContent();
  check(guidePx > 0.05 && where.length > 20, `the next point is shown on the face (${(100 * guidePx).toFixed(0)} % of the guide) and said in words: "${where}"`);
  for (const n of names.slice(0, 5)) await clickPoint(page, n);
  await page.locator('#caricature').fill('1.5');
  await page.locator('#speak').click();
  await wait(page, () => window.studio.speaking);
  await wait(page, () => window.studio.speech && window.studio.speech.done);  // (it may end before a click could stop it)
  await idle(page);
  const lm5 = await studio(page, () => window.studio.landmarks);
  check(lm5.active && lm5.placed === 5 && lm5.next === names[5], `after caricature and speech the session still has its 5 points, next ${lm5.next}`);
  await page.keyboard.press('Control+z');
  const lm4 = await studio(page, () => window.studio.landmarks);
  check(lm4.placed === 4, `Ctrl+Z takes back the last point (${lm4.placed} left)`);
  const undo = await page.locator('#landmark-undo').boundingBox();
  const nextBox = await page.locator('#landmark-next').boundingBox();
  check(undo && undo.y + undo.height <= 800 && nextBox.y + nextBox.height <= 800, `the next point's name (y ${nextBox.y.toFixed(0)}) and Undo (y ${undo.y.toFixed(0)}) are in sight at 1280x800`);
  await shot(page, 'landmarks-1280', 'the scan being marked');
  for (const n of names.slice(4)) await clickPoint(page, n);
  await wait(page, () => window.studio.landmarks.saved || window.studio.landmarks.error);
  const lm = await studio(page, () => window.studio.landmarks);
  check(lm.placed === 48 && !!lm.saved, `48 clicks save ${lm.saved || lm.error}`);
  if (lm.saved) {
    const file = path.join(workspace, lm.saved);
    const placed = JSON.parse(fs.readFileSync(file, 'utf8')).landmarks;
    let worst = 0;
    for (const n of names) worst = Math.max(worst, Math.hypot(...placed[n].map((c, i) => c - truth[n][i])));
    check(worst < 3, `every placed point within 3 mm of the true one (worst ${worst.toFixed(2)} mm)`);
    let valid = true;
    try { execFileSync(cli, ['landmarks', 'check', file, scan], { stdio: 'pipe' }); } catch (e) { valid = false; }
    check(valid, `facerig landmarks check accepts ${lm.saved} on the scan`);
    const dl = await fetch(new URL(lm.download, url));
    check(dl.ok && /attachment/.test(dl.headers.get('content-disposition') || '') && (await page.locator('#landmark-download').isVisible()),
      `the file can be downloaded (${dl.headers.get('content-disposition')})`);
  }

  // Transfer onto that scan, by the landmarks just placed; the result keeps the scan's texture.
  await page.locator('#landmark-finish').click();
  const scanRef = lm0 && (await studio(page, () => [...document.getElementById('transfer-scan-list').options].map((o) => o.value).filter(Boolean)))[0];
  await page.locator('#transfer-scan-list').selectOption(scanRef);
  await page.locator('#transfer').click();
  await idle(page);
  const tr = await msg(page, 'transfer-msg');
  const face = await studio(page, () => window.studio.face);
  check(!tr.error && /^out\/r1-on-neutral(-\d+)?\.glb$/.test(face || ''), `transfer onto ${scanRef}: ${tr.text}`);
  await shot(page, 'transfer', 'the transferred face');

  // Errors beside the control, in plain words.
  await page.locator('#transfer-files').setInputFiles([scan]);  // no landmarks: a second neutral.ply
  await page.locator('#transfer').click();
  await idle(page);
  const noLm = await msg(page, 'transfer-msg');
  check(noLm.error && plainWords(noLm.text) && /landmark/i.test(noLm.text), `transfer without landmarks, beside its button: "${noLm.text}"`);
  const scans = await (await fetch(url + 'api/scans')).json();
  const stems = scans.scans.map((s) => s.ref);
  check(stems.includes('uploads/neutral.glb') && stems.includes('uploads/neutral-2.glb'), `two uploads named neutral.ply kept apart: ${stems.join(', ')}`);
  await startSession(page, [input('broken.ply')]);
  const broken = await msg(page, 'landmark-msg');
  check(broken.error && plainWords(broken.text) && /broken\.ply/.test(broken.text), `a broken PLY is refused beside the landmark tool: "${broken.text}"`);
  await startSession(page, [input('neutral.glb')]);
  const glb = await studio(page, () => window.studio.landmarks);
  const glbPx = await studio(page, () => window.studio.nonBackgroundPixels());
  check(glb.scanLoaded && glbPx > 0.05, `a .glb scan is shown in the landmark tool (${(100 * glbPx).toFixed(0)} % of the view)`);
  await page.locator('#landmark-finish').click();
  check(errors.length === 0, `no errors in the page at 1280x800 (${errors.join('; ')})`);
  check(!(errors.warnings > 50), `no flood of console warnings (${errors.warnings || 0})`);
  await page.close();

  // ---------------------------------------------------------------- 800 x 900
  const narrow = await openPage(800, 900);
  await shot(narrow.page, 'narrow', 'the face at 800 px wide');
  await startSession(narrow.page, [scan]);
  const h = await studio(narrow.page, () => window.studio.shownHeightPx());
  const rect = await narrow.page.locator('#view canvas').boundingBox();
  let inside = 0;
  for (const n of names) {
    const p = await studio(narrow.page, (q) => window.studio.screenOf(q), truth[n]);
    if (p.visible && p.x >= rect.x && p.x <= rect.x + rect.width && p.y >= rect.y && p.y <= rect.y + rect.height) inside += 1;
  }
  check(inside === 48 && h > 250, `at 800x900 all 48 points are in the view (${inside}) and the scan is ${h.toFixed(0)} px tall`);
  const undoN = await narrow.page.locator('#landmark-undo').boundingBox();
  check(undoN && undoN.y + undoN.height <= 900, `Undo in sight at 800x900 (y ${undoN ? undoN.y.toFixed(0) : '-'})`);
  await shot(narrow.page, 'landmarks-800', 'the scan being marked at 800 px wide');
  for (const n of names) await clickPoint(narrow.page, n);
  await wait(narrow.page, () => window.studio.landmarks.saved || window.studio.landmarks.error);
  const lmN = await studio(narrow.page, () => window.studio.landmarks);
  check(lmN.placed === 48 && !!lmN.saved, `48 clicks at 800 px wide save ${lmN.saved || lmN.error}`);
  check(narrow.errors.length === 0, `no errors in the page at 800x900 (${narrow.errors.join('; ')})`);
} finally {
  await browser.close();
  await fetch(url + 'api/shutdown', { method: 'POST' }).catch(() => {});
  setTimeout(() => server.kill(), 500);
}
console.log(failures.length ? `${failures.length} FAILED` : 'all passed');
process.exitCode = failures.length ? 1 : 0;
