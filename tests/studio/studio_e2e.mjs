// End-to-end test of facerig studio in a real headless Chromium (Debian's, driven by
// playwright-core): the page loads a rig, a slider changes its morph weights, speech returns
// audio and a track and the weights move while it plays, a landmark session of 48 clicks
// writes a valid file. A screenshot of each goes to OUT (and must not be blank).
// usage: node studio_e2e.mjs FACERIG_CLI RIG.glb SCAN.ply SCAN.landmarks.json OUT_DIR
import { spawn, execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '../../tools/js/package.json'));
const { chromium } = require('playwright-core');

const [cli, rig, scan, truthLandmarks, out] = process.argv.slice(2);
fs.mkdirSync(out, { recursive: true });
const workspace = fs.mkdtempSync(path.join(os.tmpdir(), 'facerig-studio-e2e-'));
const failures = [];
const check = (ok, what) => { console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); if (!ok) failures.push(what); };

const server = spawn(cli, ['studio', rig, '--port', '0', '--workspace', workspace], { stdio: ['ignore', 'pipe', 'inherit'] });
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
    '--disable-component-update', '--disable-sync', '--no-first-run', '--autoplay-policy=no-user-gesture-required'],
});
const shot = async (page, name) => {
  const file = path.join(out, `studio-${name}.png`);
  await page.screenshot({ path: file });
  const covered = await page.evaluate(() => window.studio.nonBackgroundPixels());
  check(covered > 0.02, `${name}: screenshot ${file} shows a face (${(100 * covered).toFixed(1)} % of the view)`);
};
try {
  const page = await browser.newPage({ viewport: { width: 1100, height: 700 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message.slice(0, 200)));
  page.on('response', (r) => { if (r.status() >= 400) errors.push(`${r.status()} ${r.url()}`); });
  page.on('console', (m) => { if (m.type() === 'error' && !m.text().startsWith('Failed to load resource')) errors.push(m.text().slice(0, 200)); });
  await page.goto(url);
  await page.waitForFunction(() => window.studio && window.studio.ready, null, { timeout: 120000 });
  const shapes = await page.evaluate(() => Object.keys(window.studio.weights()));
  check(shapes.includes('joy') && shapes.length >= 6, `the rig loads with its shapes (${shapes.join(', ')})`);
  await shot(page, 'loaded');

  // A slider mixes a shape live.
  await page.locator('#slider-joy').fill('0.8');
  const joy = await page.evaluate(() => window.studio.weights().joy);
  check(Math.abs(joy - 0.8) < 1e-6, `the joy slider sets the mesh's morph weight (${joy})`);
  await shot(page, 'slider');

  // Speech: the server synthesises; the weights move while the sound plays.
  await page.locator('#text').fill('Hello world, this is a talking face.');
  await page.locator('#speak').click();
  // (On a loaded machine SwiftShader may draw only a few frames a second: wait for the sound
  // to start, not for a number of frames.)
  await page.waitForFunction(() => (window.studio.speech && window.studio.speech.samples.length > 2) ||
    document.getElementById('status').className === 'error', null, { timeout: 120000 });
  const said = await page.evaluate(() => document.getElementById('status').textContent);
  check(!said.startsWith('error') && (await page.evaluate(() => !!window.studio.speech)), `speak answers (${said})`);
  await shot(page, 'speaking');
  await page.waitForFunction(() => window.studio.speech && window.studio.speech.done, null, { timeout: 120000 });
  const sp = await page.evaluate(() => window.studio.speech);
  check(sp.duration > 1, `speech returns audio of ${sp.duration.toFixed(2)} s and a viseme track`);
  const jaw = sp.samples.map((s) => Object.entries(s.w).filter(([n]) => n.startsWith('viseme_')).reduce((a, [, v]) => a + v, 0));
  const spread = Math.max(...jaw) - Math.min(...jaw);
  check(spread > 0.3, `viseme weights move while it plays (sum ranges over ${spread.toFixed(2)}; ${sp.audioClock ? 'audio' : 'wall'} clock)`);

  // Landmarks: 48 clicks on the scan at its true points.
  await page.locator('#landmark-scan').setInputFiles(scan);
  await page.waitForFunction(() => window.studio.landmarks.scanLoaded, null, { timeout: 120000 });
  await page.waitForTimeout(300);
  const truth = JSON.parse(fs.readFileSync(truthLandmarks, 'utf8')).landmarks;
  const names = (await (await fetch(url + 'api/template')).json()).names;
  for (const n of names) {
    const p = await page.evaluate((q) => window.studio.screenOf(q), truth[n]);
    await page.mouse.click(p.x, p.y);
  }
  await page.waitForFunction(() => window.studio.landmarks.saved || window.studio.landmarks.error, null, { timeout: 120000 });
  const lm = await page.evaluate(() => window.studio.landmarks);
  check(lm.placed === 48 && !!lm.saved, `48 clicks place the landmarks and save ${lm.saved || lm.error}`);
  await shot(page, 'landmarks');
  if (lm.saved) {
    const file = path.join(workspace, lm.saved);
    const placed = JSON.parse(fs.readFileSync(file, 'utf8')).landmarks;
    let worst = 0;
    for (const n of names) worst = Math.max(worst, Math.hypot(...placed[n].map((c, i) => c - truth[n][i])));
    check(worst < 3, `every placed point within 3 mm of the true one (worst ${worst.toFixed(2)} mm)`);
    let valid = true;
    try { execFileSync(cli, ['landmarks', 'check', file, scan], { stdio: 'pipe' }); } catch (e) { valid = false; }
    check(valid, `facerig landmarks check accepts ${lm.saved} on the scan`);
  }
  check(errors.length === 0, `no errors in the page (${errors.join('; ')})`);
} finally {
  await browser.close();
  await fetch(url + 'api/shutdown', { method: 'POST' }).catch(() => {});
  setTimeout(() => server.kill(), 500);
}
console.log(failures.length ? `${failures.length} FAILED` : 'all passed');
process.exitCode = failures.length ? 1 : 0;
