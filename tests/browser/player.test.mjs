// Browser test of the HTML player: `mib convert` writes a page, headless Chromium opens it from
// file:// and the test checks that it plays, draws the skeleton, answers the keyboard, and asks
// for nothing over the network.
//
//   MIB_BIN=build/tools/mib node tests/browser/player.test.mjs   (run.sh sets it up)
// Environment: MIB_BIN (required), MIB_CHROMIUM (default /usr/bin/chromium), MIB_KEEP_OUTPUT=1
// keeps the temporary folder with the page and the screenshot.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

import { countPixels, createChecks, launchChromium } from './harness.mjs';

const sourceDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const mib = process.env.MIB_BIN;
assert.ok(mib, 'set MIB_BIN to the built mib binary');

const background = [0xf2, 0xf3, 0xf5];  // the player's clear colour (web/player/player.js)

const tmp = fs.mkdtempSync(path.join(os.tmpdir(), 'mib-browser-'));
const page_path = path.join(tmp, 'walk.html');
const summary = execFileSync(
  mib, ['convert', path.join(sourceDir, 'examples/walk_normal.bvh'), '-o', page_path],
  { encoding: 'utf8' });
assert.match(summary, /wrote .*walk\.html: 60 frames at 30 fps/);

const browser = await launchChromium();

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const errors = [];
const remote = [];
const { check, failed } = createChecks();

try {
  const page = await browser.newPage({ viewport: { width: 960, height: 640 } });
  page.on('pageerror', (error) => errors.push(`page error: ${error.message}`));
  page.on('console', (message) => {
    if (message.type() === 'error') errors.push(`console error: ${message.text()}`);
  });
  page.on('request', (request) => {
    if (!/^(file|data|blob):/.test(request.url())) remote.push(request.url());
  });

  await page.goto(pathToFileURL(page_path).href);
  await page.waitForFunction(() => window.mibPlayer && window.mibPlayer.frames > 0,
                             null, { timeout: 15000 });

  await check('the player starts playing all 60 frames', async () => {
    const state = await page.evaluate(() => ({ ...window.mibPlayer }));
    assert.equal(state.frames, 60);
    assert.equal(state.playing, true);
  });

  await check('frames advance over a second', async () => {
    const first = await page.evaluate(() => window.mibPlayer.frame);
    await sleep(1000);
    const second = await page.evaluate(() => window.mibPlayer.frame);
    const advanced = (second - first + 60) % 60;
    assert.ok(advanced >= 5, `frame went from ${first} to ${second} in 1 s (30 fps clip)`);
  });

  await check('the counter shows "frame N / 60"', async () => {
    assert.match(await page.textContent('#counter'), /^frame \d+ \/ 60$/);
  });

  await check('the WebGL view shows the skeleton', async () => {
    const png = await page.locator('#view').screenshot();
    fs.writeFileSync(path.join(tmp, 'view.png'), png);
    const { total, differing, body } = await countPixels(browser, png, background);
    assert.ok(differing > total * 0.02,
              `only ${differing} of ${total} pixels differ from the background`);
    assert.ok(body > 300, `only ${body} pixels have the skeleton's colour`);
  });

  await check('space pauses, arrows step', async () => {
    await page.keyboard.press('Space');
    const paused = await page.evaluate(() => ({ ...window.mibPlayer }));
    assert.equal(paused.playing, false);
    await sleep(300);
    assert.equal(await page.evaluate(() => window.mibPlayer.frame), paused.frame);
    await page.keyboard.press('ArrowRight');
    assert.equal(await page.evaluate(() => window.mibPlayer.frame), (paused.frame + 1) % 60);
    await page.keyboard.press('Space');
    assert.equal(await page.evaluate(() => window.mibPlayer.playing), true);
  });

  await check('no errors and no network requests', async () => {
    assert.deepEqual(errors, []);
    assert.deepEqual(remote, []);
  });
} finally {
  await browser.close();
  if (process.env.MIB_KEEP_OUTPUT) console.log(`output kept in ${tmp}`);
  else fs.rmSync(tmp, { recursive: true, force: true });
}

process.exit(failed() ? 1 : 0);
