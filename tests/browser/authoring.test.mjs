// Browser test of the authoring tool: starts `mib serve` (the shipped model, examples/) on a free
// port, drives the page in headless Chromium the way a user would, and checks that it composes,
// in-betweens, plays, exports, saves and loads, shows errors, and asks nothing of other hosts.
//
//   MIB_BIN=build/tools/mib node tests/browser/authoring.test.mjs   (run.sh sets it up)
// Environment: MIB_BIN (required), MIB_CHROMIUM (default /usr/bin/chromium), MIB_KEEP_OUTPUT=1
// keeps the temporary folder with the downloads and the screenshot.
import assert from 'node:assert/strict';
import { execFileSync, spawn } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { countPixels, createChecks, launchChromium } from './harness.mjs';

const sourceDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
assert.ok(process.env.MIB_BIN, 'set MIB_BIN to the built mib binary');
// The server runs in a scratch folder: a relative path must still find the binary.
const mib = process.env.MIB_BIN.includes('/') ? path.resolve(process.env.MIB_BIN) : process.env.MIB_BIN;
const model = path.join(sourceDir, 'models/bandai-namco.mib');
const examples = path.join(sourceDir, 'examples');
const background = [0xf2, 0xf3, 0xf5];  // the stage's clear colour (web/player/motion_view.js)

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'mib-authoring-'));
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

// What the data folder holds, to check that the server wrote nothing there.
function snapshot(folder) {
  return fs.readdirSync(folder).sort().map((name) => {
    const stat = fs.statSync(path.join(folder, name));
    return `${name} ${stat.size} ${stat.mtimeMs}`;
  });
}
const examplesBefore = snapshot(examples);

// --- The server ----------------------------------------------------------------------------------
const server = spawn(mib, ['serve', '--model', model, '--data', examples, '--port', '0'],
                     { cwd: tmp, stdio: ['ignore', 'pipe', 'pipe'] });
let serverOutput = '';
server.stdout.on('data', (chunk) => { serverOutput += chunk; });
server.stderr.on('data', (chunk) => { serverOutput += chunk; });
const serverExit = new Promise((resolve) => server.on('exit', (code, signal) => resolve({ code, signal })));
const base = await Promise.race([
  (async () => {
    for (;;) {
      const match = serverOutput.match(/open (http:\/\/127\.0\.0\.1:\d+)\//);
      if (match) return match[1];
      await sleep(50);
    }
  })(),
  serverExit.then(() => { throw new Error(`mib serve exited: ${serverOutput}`); }),
  sleep(30000).then(() => { throw new Error(`mib serve did not start: ${serverOutput}`); }),
]);

const browser = await launchChromium();

const errors = [];
const remote = [];
const { check, failed } = createChecks();

function bvhFrames(text) {
  assert.match(text, /^HIERARCHY/);
  const match = text.match(/^Frames:\s*(\d+)/m);
  assert.ok(match, 'no "Frames:" line');
  return Number(match[1]);
}

try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 860 }, acceptDownloads: true });
  // The server generates every answer (the exports too) with the shipped model; in the sanitizer
  // build on a loaded 2-core machine one GLB export took over Playwright's default 30 s. The
  // waits that bound a specific step keep their own, shorter limits.
  page.setDefaultTimeout(120000);
  page.on('pageerror', (error) => errors.push(`page error: ${error.message}`));
  page.on('console', (message) => {
    // Chromium logs each 400 answer; the bad requests below are deliberate.
    const deliberate = /Failed to load resource: .* status of 400/.test(message.text());
    if (message.type() === 'error' && !deliberate) errors.push(`console error: ${message.text()}`);
  });
  page.on('request', (request) => {
    if (!request.url().startsWith(base) && !/^(data|blob):/.test(request.url())) {
      remote.push(request.url());
    }
  });
  const app = () => page.evaluate(() => ({ ...window.mibAuthoring }));
  // Waits for the answer to the latest edit.
  const generated = async (after) => {
    await page.waitForFunction((n) => window.mibAuthoring.generation > n &&
                                      !window.mibAuthoring.generating, after, { timeout: 20000 });
    return app();
  };
  async function pickPose(clip, frame) {
    await page.click(`#clip-list li[data-clip="${clip}"]`);
    await page.waitForFunction((c) => document.getElementById('preview-info').textContent.startsWith(c),
                               clip, { timeout: 10000 });
    await page.fill('#preview-frame', String(frame));
    await page.press('#preview-frame', 'Enter');
  }
  const keyField = (key, field) => page.locator('#key-list > li').nth(key).locator(`[data-field="${field}"]`);

  await page.goto(`${base}/`);
  await page.waitForFunction(() => window.mibAuthoring && window.mibAuthoring.ready, null,
                             { timeout: 15000 });

  await check('the clip browser lists the example clips', async () => {
    const clips = await page.$$eval('#clip-list li', (items) => items.map((i) => i.textContent));
    assert.deepEqual(clips, ['run_normal.bvh', 'walk_elderly.bvh', 'walk_normal.bvh']);
  });

  let state = await app();
  await check('two keyframes from clips, 60 frames apart, are in-betweened', async () => {
    await pickPose('walk_normal.bvh', 45);
    await page.click('#set-start');
    await pickPose('run_normal.bvh', 30);
    await page.click('#add-key');
    await page.waitForFunction(() => window.mibAuthoring.keys === 2);
    state = await generated(state.generation);
    await keyField(1, 'frames').fill('60');
    await keyField(1, 'frames').press('Enter');
    state = await generated(state.generation);
    assert.equal(state.error, null);
    assert.equal(state.frames, 10 + 60 + 1, 'context, the start and 60 frames');
    assert.match(await page.textContent('#key-list'), /walk_normal\.bvh:45.*run_normal\.bvh:30/s);
  });

  await check('the motion plays: the frame counter advances', async () => {
    const first = (await app()).frame;
    await sleep(1000);
    const second = (await app()).frame;
    const advanced = (second - first + state.frames) % state.frames;
    assert.ok(advanced >= 5, `frame went from ${first} to ${second} in 1 s (30 fps)`);
    assert.match(await page.textContent('#counter'), /^frame \d+ \/ 71$/);
  });

  await check('the stage shows the skeleton', async () => {
    // Paused (the slider pauses) on an in-betweened frame: not the context (grey) nor a key.
    await page.$eval('#slider', (slider) => {
      slider.value = '40';
      slider.dispatchEvent(new Event('input'));
    });
    await page.waitForFunction(() => window.mibAuthoring.frame === 40 &&
                                     !window.mibAuthoring.playing);
    const png = await page.locator('#stage').screenshot();
    await page.click('#play');
    await page.waitForFunction(() => window.mibAuthoring.playing);
    fs.writeFileSync(path.join(tmp, 'stage.png'), png);
    const { total, differing, body } = await countPixels(browser, png, background);
    assert.ok(differing > total * 0.02, `only ${differing} of ${total} pixels differ from the background`);
    assert.ok(body > 300, `only ${body} pixels have the skeleton's colour`);
  });

  let exported = '';
  await check('Export BVH downloads the motion (71 frames, mib inspect reads it)', async () => {
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-bvh')]);
    const file = path.join(tmp, 'exported.bvh');
    await download.saveAs(file);
    exported = fs.readFileSync(file, 'utf8');
    assert.equal(bvhFrames(exported), 71);
    assert.match(execFileSync(mib, ['inspect', file], { encoding: 'utf8' }), /frames: 71 /);
  });

  await check('Export GLB downloads a binary glTF', async () => {
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-glb')]);
    const file = path.join(tmp, 'exported.glb');
    await download.saveAs(file);
    assert.equal(fs.readFileSync(file).subarray(0, 4).toString('latin1'), 'glTF');
  });

  const keysFile = path.join(tmp, 'saved.json');
  await check('a saved keys.json runs in mib generate --data to the same motion', async () => {
    const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save')]);
    await download.saveAs(keysFile);
    const doc = JSON.parse(fs.readFileSync(keysFile, 'utf8'));
    assert.equal(doc.start.clip, 'walk_normal.bvh');
    assert.equal(doc.keys[0].clip, 'run_normal.bvh');
    assert.equal(doc.keys[0].time, 2);
    const out = path.join(tmp, 'generated.bvh');
    execFileSync(mib, ['generate', '--model', model, '--keys', keysFile, '--data', examples, '-o', out, '-q']);
    assert.ok(fs.readFileSync(out, 'utf8') === exported, 'mib generate wrote another motion');
  });

  await check('clicking the ground adds a keyframe, dragging moves it; undo and redo', async () => {
    await page.click('[data-mode="add-key"]');
    const box = await page.locator('#stage').boundingBox();
    const at = { x: box.x + box.width * 0.5, y: box.y + box.height * 0.6 };
    await page.mouse.click(at.x, at.y);
    await page.waitForFunction(() => window.mibAuthoring.keys === 3);
    state = await generated(state.generation);
    assert.equal(state.frames, 71 + 30);
    // The new key's marker is where the ground was clicked: drag it 80 px to the right.
    await page.click('[data-mode="select"]');
    const place = async () => [await keyField(2, 'x').inputValue(), await keyField(2, 'z').inputValue()];
    const before = await place();
    await page.mouse.move(at.x, at.y);
    await page.mouse.down();
    await page.mouse.move(at.x + 40, at.y, { steps: 4 });
    await page.mouse.move(at.x + 80, at.y, { steps: 4 });
    await page.mouse.up();
    state = await generated(state.generation);
    const moved = await place();
    assert.notDeepEqual(moved, before, 'the drag did not move the key');
    await keyField(2, 'facing').fill('45');
    await keyField(2, 'facing').press('Enter');
    state = await generated(state.generation);
    assert.equal(await keyField(2, 'facing').inputValue(), '45.0');
    await page.click('#undo');  // the facing
    state = await generated(state.generation);
    await page.click('#undo');  // the drag
    state = await generated(state.generation);
    assert.deepEqual(await place(), before);
    await page.click('#undo');  // the key
    state = await generated(state.generation);
    assert.equal(state.keys, 2);
    assert.equal(state.frames, 71);
    await page.click('#redo');
    state = await generated(state.generation);
    assert.equal(state.keys, 3);
    await page.mouse.click(box.x + 5, box.y + box.height - 5);  // focus off the buttons
    await page.keyboard.press('Control+z');
    state = await generated(state.generation);
    assert.equal(state.keys, 2);
  });

  await check('a saved keys.json loads back', async () => {
    await page.locator('#key-list > li').nth(1).locator('[data-action="delete"]').click();
    await page.waitForFunction(() => window.mibAuthoring.keys === 1);
    await page.setInputFiles('#load', keysFile);
    await page.waitForFunction(() => window.mibAuthoring.keys === 2);
    state = await generated(state.generation);
    assert.equal(state.frames, 71);
    assert.equal(state.error, null);
  });

  await check('a bad request shows the server\'s message, and the server stays up', async () => {
    await page.setInputFiles('#load', {
      name: 'bad.json', mimeType: 'application/json',
      buffer: Buffer.from('{"start": {"clip": "../../etc/passwd.bvh", "frame": 0},\n' +
                          ' "keys": [{"clip": "run_normal.bvh", "frame": 1, "time": 1}]}'),
    });
    await page.waitForSelector('#error:not([hidden])', { timeout: 10000 });
    assert.match(await page.textContent('#error-text'),
                 /bad\.json: start\.clip: "\.\.\/\.\.\/etc\/passwd\.bvh" contains "\.\."/);
    const syntax = await page.evaluate(async () => {
      const response = await fetch('/api/generate', { method: 'POST', body: '{"start": ' });
      return { status: response.status, body: await response.json() };
    });
    assert.equal(syntax.status, 400);
    assert.match(syntax.body.error, /^composition:1:\d+: /);
    // The composition is untouched and still in-betweens.
    await keyField(1, 'frames').fill('61');
    await keyField(1, 'frames').press('Enter');
    state = await generated(state.generation);
    assert.equal(state.frames, 72);
    assert.equal(state.error, null);
    assert.equal(await page.isHidden('#error'), true);
  });

  await check('examples/keys.json loads, plays and saves back the same; a path point is added',
              async () => {
    const original = JSON.parse(fs.readFileSync(path.join(examples, 'keys.json'), 'utf8'));
    await page.setInputFiles('#load', path.join(examples, 'keys.json'));
    await page.waitForFunction(() => window.mibAuthoring.keys === 4);
    state = await generated(state.generation);
    assert.equal(state.frames, 191);
    const save = async (name) => {
      const [download] = await Promise.all([page.waitForEvent('download'), page.click('#save')]);
      const file = path.join(tmp, name);
      await download.saveAs(file);
      return JSON.parse(fs.readFileSync(file, 'utf8'));
    };
    assert.deepEqual(await save('examples_resaved.json'), original);
    await page.click('[data-mode="add-via"]');
    const box = await page.locator('#stage').boundingBox();
    await page.mouse.click(box.x + box.width * 0.5, box.y + box.height * 0.5);
    await page.waitForFunction(() => document.querySelectorAll('#via-list li').length === 1);
    state = await generated(state.generation);
    assert.equal(state.frames, 191);
    assert.equal((await save('examples_via.json')).path.length, original.path.length + 1);
    await page.click('[data-mode="select"]');
  });

  await check('no page errors and no requests to other hosts', async () => {
    assert.deepEqual(errors, []);
    assert.deepEqual(remote, []);
  });
} finally {
  await browser.close();
  server.kill('SIGTERM');
  const exit = await serverExit;
  await check('mib serve stops cleanly on SIGTERM and wrote nothing into the data folder', async () => {
    assert.equal(exit.code, 0, serverOutput);
    assert.match(serverOutput, /mib serve: stopped/);
    assert.deepEqual(snapshot(examples), examplesBefore);
  });
  if (process.env.MIB_KEEP_OUTPUT) console.log(`output kept in ${tmp}`);
  else fs.rmSync(tmp, { recursive: true, force: true });
}

process.exit(failed() ? 1 : 0);
