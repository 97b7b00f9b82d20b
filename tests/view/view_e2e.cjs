// hdm view end to end (docs/view.md): Playwright (playwright-core from web/node_modules) drives
// Debian's chromium, headless, against `hdm view` serving an hdm analyze folder of CMU 02_01.
// Usage: node view_e2e.cjs HDM_EXE CMU_C3D WORK_DIR WEB_DIR (analyses the trial into WORK_DIR/analysis,
// screenshots into WORK_DIR/screenshots; exits 77, a skip, only when the shared trial is absent)
// Checks: the page loads the session; the scene has the model's 21 segments; scrubbing to a frame
// moves a marker on screen, and the pixel there is the marker's colour; clicking the plot seeks; a
// re-fit without a marker changes the plot; bad CFM and joint-limit values are refused with the
// library's messages; "update anchor" puts a model marker on the measured one; an ID run from the page
// shows progress and the two runs side by side; a cancelled calibration changes nothing; the saved model
// is the library's file; a second page is read-only; the token is enforced when serving beyond loopback. It prints playback frames per second (a measurement,
// not an assertion) and saves screenshots.
'use strict';
const { spawn } = require('child_process');
const path = require('path');
const fs = require('fs');

const [hdm, trial, work, webDir] = process.argv.slice(2);
if (!fs.existsSync(trial)) {
  console.log(`shared data ${trial} is absent; this test needs it`);
  process.exit(77);
}
const results = path.join(work, 'analysis'), shots = path.join(work, 'screenshots');
let fs_subject = null;
{
  const { spawnSync } = require('child_process');
  fs.rmSync(results, { recursive: true, force: true });
  fs.rmSync(`${results}_view_runs`, { recursive: true, force: true });
  const r = spawnSync(hdm, ['analyze', trial, '-o', results], { encoding: 'utf8' });
  if (r.status !== 0) {
    console.error(`hdm analyze ${trial} failed: ${r.stdout}${r.stderr}`);
    process.exit(1);
  }
}
const { chromium } = require(path.resolve(webDir, 'node_modules', 'playwright-core'));
const failures = [];
function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`);
  if (!ok) failures.push(what);
}

function serve(args) {
  return new Promise((resolve, reject) => {
    const p = spawn(hdm, ['view', results, '--port', '0', ...args], { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    const timer = setTimeout(() => reject(new Error(`hdm view printed no URL: ${out}`)), 20000);
    p.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/\S+/);
      if (m) {
        clearTimeout(timer);
        resolve({ proc: p, url: m[0], out });
      }
    });
    p.stderr.on('data', (d) => (out += d));
    p.on('exit', (code) => reject(new Error(`hdm view exited ${code}: ${out}`)));
  });
}

(async () => {
  fs.mkdirSync(shots, { recursive: true });
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--use-gl=swiftshader', '--enable-unsafe-swiftshader'],
  });
  fs_subject = fs.readFileSync(path.join(results, 'subject.toml'), 'utf8');
  const server = await serve([]);
  try {
    const page = await browser.newPage({ viewport: { width: 1400, height: 800 } });
    const errors = [];
    page.on('pageerror', (e) => errors.push(String(e)));
    const t0 = Date.now();
    await page.goto(server.url);
    await page.waitForFunction(() => window.hdmView && window.hdmView.ready, null, { timeout: 20000 });
    const openMs = Date.now() - t0;
    const t = await page.evaluate(() => window.hdmView.timings);
    console.log(`first frame shown ${openMs} ms after the page was asked for (in the page: script start ${t.start.toFixed(0)} ms, data in ${(t.fetched - t.start).toFixed(0)} ms, scene drawn ${(t.ready - t.fetched).toFixed(0)} ms later)`);
    const t1 = Date.now();
    await page.reload();
    await page.waitForFunction(() => window.hdmView && window.hdmView.ready, null, { timeout: 20000 });
    console.log(`reloaded, the first frame shown after ${Date.now() - t1} ms`);
    check(errors.length === 0, `no page errors (${errors.join('; ')})`);
    check(await page.evaluate(() => window.hdmView.segmentCount) === 21, 'the scene has the 21 segments of the model');
    check(await page.evaluate(() => window.hdmView.frames) === 343, 'the session has the 343 frames of CMU 02_01');
    await page.screenshot({ path: path.join(shots, 'view-frame1.png') });

    // Scrub with the slider to frame 200 and look at a marker there.
    await page.evaluate(() => {
      const s = document.getElementById('scrub');
      s.value = 199;
      s.dispatchEvent(new Event('input'));
    });
    check(await page.evaluate(() => window.hdmView.frame()) === 199, 'the slider takes the view to frame 200');
    const before = await page.evaluate(() => { window.hdmView.setFrame(0); return window.hdmView.markerOnScreen('LFHD', 'model'); });
    const after = await page.evaluate(() => { window.hdmView.setFrame(199); return window.hdmView.markerOnScreen('LFHD', 'model'); });
    const canvas = await page.$('#scene canvas');
    const box = await canvas.boundingBox();
    check(after.x > box.x && after.x < box.x + box.width && after.y > box.y && after.y < box.y + box.height, `LFHD is on the canvas at frame 200 (${after.x.toFixed(0)}, ${after.y.toFixed(0)})`);
    check(Math.hypot(after.x - before.x, after.y - before.y) > 2, 'LFHD moved on screen between frames 1 and 200');
    // The pixel at the model marker's projection is its blue (with follow on, the camera tracks the pelvis).
    const png = await page.screenshot({ path: path.join(shots, 'view-frame200.png') });
    const pixel = await page.evaluate(async ({ x, y }) => {
      const c = document.querySelector('#scene canvas');
      const r = c.getBoundingClientRect();
      const gl = c.getContext('webgl2') || c.getContext('webgl');
      const px = new Uint8Array(4);
      const sx = Math.round((x - r.left) * c.width / r.width), sy = Math.round(c.height - (y - r.top) * c.height / r.height);
      gl.readPixels(sx, sy, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
      return Array.from(px);
    }, after);
    // A marker's colour: the model's blue, or the measured marker's red drawn over it (they are millimetres apart).
    const blue = pixel[2] > pixel[1] + 60 && pixel[2] > pixel[0] + 60, red = pixel[0] > pixel[1] + 60 && pixel[0] > pixel[2] + 60;
    check(blue || red, `the pixel under LFHD is a marker's colour, not the body's or the background's (rgba ${pixel.join(',')})`);

    // Click the plot at its middle: the view seeks there.
    await page.waitForFunction(() => window.hdmView.plotReady, null, { timeout: 20000 });
    const plot = await page.$('#plot .u-over');
    const pb = await plot.boundingBox();
    await page.mouse.click(pb.x + pb.width / 2, pb.y + pb.height / 2);
    const seeked = await page.evaluate(() => window.hdmView.frame());
    check(Math.abs(seeked - 171) < 20, `clicking the plot's middle seeks to the middle of the trial (frame ${seeked + 1})`);
    await page.screenshot({ path: path.join(shots, 'view-plot-seek.png') });

    // The knee over the gait cycle: each side's mean and mean ± SD from gait_cycle.csv.
    await page.selectOption('#series', 'gait:knee_flexion_angle');
    await page.waitForFunction(() => window.hdmView.plotSeriesCount() === 6, null, { timeout: 10000 });
    check(true, 'the knee over the gait cycle plots both sides\' mean and SD band');
    await page.screenshot({ path: path.join(shots, 'view-gait-cycle.png') });
    await page.selectOption('#series', 'angle_deg:knee_flexion_r');
    await page.waitForFunction(() => window.hdmView.plotSeriesCount() === 1, null, { timeout: 10000 });

    // Detach a marker, fit again on the server, and the plot changes (the run before drawn beside it).
    const plotted = await page.evaluate(() => window.hdmView.seriesValues());
    await page.locator('#markers tr[data-name="RKNE"] input').uncheck();
    const t2 = Date.now();
    await page.click('#refit');
    await page.waitForFunction(() => window.hdmView.run() === 1, null, { timeout: 60000 });
    await page.waitForFunction(() => /fit run 1/.test(document.getElementById('status').textContent), null, { timeout: 20000 });
    console.log(`re-fit without RKNE: ${await page.textContent('#status')} (${Date.now() - t2} ms from the click to the new plot)`);
    const refitted = await page.evaluate(() => window.hdmView.seriesValues());
    const change = Math.max(...refitted.map((v, i) => Math.abs(v - plotted[i])));
    check(change > 0.05, `the knee angle plot changed after the re-fit without RKNE (largest change ${change.toFixed(2)} deg)`);
    check(await page.evaluate(() => window.hdmView.plotSeriesCount()) === 2, 'the plot shows the new run beside the run before');
    check(/detached/.test(await page.getAttribute('#markers tr[data-name="RKNE"]', 'class')), 'the markers panel shows RKNE detached');
    await page.screenshot({ path: path.join(shots, 'view-refit.png') });

    // An invalid CFM is refused with the library's message, shown beside the field.
    await page.click('#params-panel summary');
    const cfm = page.locator('#params tr[data-key="fit.marker_cfm"] input');
    await cfm.fill('-1');
    await cfm.press('Enter');
    await page.waitForFunction(() => document.querySelector('#params tr[data-key="fit.marker_cfm"] .message').textContent.length > 0, null, { timeout: 10000 });
    const message = await page.textContent('#params tr[data-key="fit.marker_cfm"] .message');
    console.log(`fit.marker_cfm = -1: "${message}"`);
    check(/marker_cfm/.test(message), 'an invalid CFM is refused with the library\'s message naming it');
    await page.screenshot({ path: path.join(shots, 'view-params.png') });
    // The model saved from the page is the library's file.
    const saved = await page.evaluate(async () => (await fetch('api/model.toml')).text());
    check(saved === fs_subject, 'the model saved from the page, before any edit, is the subject.toml hdm analyze wrote');

    // A joint limit beyond the model's checks is refused with the library's message beside it.
    await page.click('#joints-panel summary');
    const hi = page.locator('#joints tr[data-dof="knee_flexion_r"] input.hi');
    await hi.fill('270');
    await hi.press('Enter');
    await page.waitForFunction(() => document.querySelector('#joints tr[data-dof="knee_flexion_r"] .message').textContent.length > 0, null, { timeout: 10000 });
    const limitMessage = await page.textContent('#joints tr[data-dof="knee_flexion_r"] .message');
    console.log(`knee_flexion_r up to 270 deg: "${limitMessage}"`);
    check(/180/.test(limitMessage), 'a knee limit of 270 deg is refused with the model\'s message');

    // Update anchor: at frame 100, LKNE's model point onto the measured marker; on screen they meet.
    await page.evaluate(() => window.hdmView.setFrame(99));
    await page.click('#markers tr[data-name="LKNE"] td:nth-child(2)');
    await page.waitForSelector('#marker-editor:not([hidden])');
    const apart = await page.evaluate(() => {
      const a = window.hdmView.markerOnScreen('LKNE', 'model'), b = window.hdmView.markerOnScreen('LKNE', 'measured');
      return Math.hypot(a.x - b.x, a.y - b.y);
    });
    await page.click('#anchor-one');
    await page.waitForFunction(() => /model edited/.test(document.getElementById('status').textContent), null, { timeout: 20000 });
    const met = await page.evaluate(() => {
      const a = window.hdmView.markerOnScreen('LKNE', 'model'), b = window.hdmView.markerOnScreen('LKNE', 'measured');
      return Math.hypot(a.x - b.x, a.y - b.y);
    });
    check(met < 1.0 && apart > met, `after "update anchor" LKNE's model point is on the measured marker at frame 100 (${apart.toFixed(1)} px apart before, ${met.toFixed(2)} px after)`);
    await page.screenshot({ path: path.join(shots, 'view-marker-editor.png') });

    // Inverse dynamics run again on the server: its progress, the new run, the two runs side by side.
    const t3 = Date.now();
    await page.click('#run-id');
    await page.waitForFunction(() => window.hdmView.run() === 2, null, { timeout: 120000 });
    await page.waitForFunction(() => document.querySelectorAll('#compare tr').length > 0, null, { timeout: 20000 });
    console.log(`ID run from the page: ${await page.textContent('#status')} (${Date.now() - t3} ms from the click)`);
    check(await page.evaluate(() => document.getElementById('run-progress').value) === 100, 'the run\'s progress bar reached its end');
    const columns = await page.evaluate(() => document.querySelector('#compare tr').children.length);
    check(columns === 3, `the last two runs are compared side by side (${columns - 1} columns)`);
    check(await page.evaluate(() => window.hdmView.plotSeriesCount()) === 2, 'the plot shows the new run beside the run before');
    await page.screenshot({ path: path.join(shots, 'view-run-id.png') });

    // A calibration started and cancelled leaves the session as it was.
    await page.click('#run-calibrate');
    await page.waitForFunction(() => !document.getElementById('run-cancel').disabled, null, { timeout: 10000 });
    await page.click('#run-cancel');
    await page.waitForFunction(() => /cancelled/.test(document.getElementById('run-status').textContent), null, { timeout: 60000 });
    check(await page.evaluate(() => window.hdmView.run()) === 2, 'a cancelled calibration leaves run 2 shown');

    // The model saved now is the edited one the run used and wrote.
    const edited = await page.evaluate(async () => (await fetch('api/model.toml')).text());
    const runModel = fs.readFileSync(path.join(`${results}_view_runs`, 'run-2', 'subject.toml'), 'utf8');
    check(edited === runModel && edited !== fs_subject, 'the model saved after the edit is the subject.toml the ID run wrote, not the first one');

    // A second page sees the same session, read-only.
    const other = await (await browser.newContext({ viewport: { width: 1400, height: 800 } })).newPage();
    await other.goto(server.url);
    await other.waitForFunction(() => window.hdmView && window.hdmView.ready && window.hdmView.readOnly(), null, { timeout: 20000 });
    check(await other.evaluate(() => window.hdmView.run()) === 2, 'a second page shows the same run');
    check(await other.isVisible('#role'), 'a second page says it is read-only');
    check(await other.isDisabled('#run-id') && await other.isDisabled('#refit'), 'a second page cannot start a run');
    const refused = await other.evaluate(async () => (await fetch('api/params', { method: 'POST', body: JSON.stringify({ set: 'contact.cfm=1e-5' }) })).status);
    check(refused === 403, `a second page's change is refused (HTTP ${refused})`);
    await other.screenshot({ path: path.join(shots, 'view-second-page.png') });

    const fps = await page.evaluate(() => window.hdmView.measureFps(3));
    console.log(`playback: ${fps.toFixed(1)} frames drawn per second in headless chromium (software GL), full scene`);
  } finally {
    server.proc.kill('SIGTERM');
  }

  // Beyond loopback a token is printed and required.
  const open = await serve(['--host', '0.0.0.0']);
  try {
    const token = (open.out.match(/access token: ([0-9a-f]+)/) || [])[1];
    check(!!token, 'serving on 0.0.0.0 prints an access token');
    const bare = open.url.replace(/\?token=.*/, '');
    const page = await browser.newPage();
    const denied = await page.goto(bare + 'api/session');
    check(denied.status() === 401, `without the token the API answers 401 (got ${denied.status()})`);
    await page.goto(open.url);
    await page.waitForFunction(() => window.hdmView && window.hdmView.ready, null, { timeout: 20000 });
    check(true, 'with the token the page loads (its assets and API calls carry the cookie it was given)');
  } finally {
    open.proc.kill('SIGTERM');
  }
  await browser.close();
  if (failures.length) {
    console.log(`${failures.length} check(s) failed`);
    process.exit(1);
  }
  console.log('all checks passed');
})().catch((e) => {
  console.error(e);
  process.exit(1);
});
