// What the browser tests share: headless Chromium as they launch it, named checks that report
// "ok NAME" / "FAILED NAME: why" and go on, and a pixel count of a screenshot.
import { chromium } from 'playwright-core';

// Debian's Chromium (MIB_CHROMIUM overrides the path), headless, with software WebGL and without
// the background services that would reach the network.
export function launchChromium() {
  return chromium.launch({
    executablePath: process.env.MIB_CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: [
      '--no-sandbox', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--disable-quic', '--no-first-run', '--use-angle=swiftshader',
      '--enable-unsafe-swiftshader',
    ],
  });
}

// check(name, body) runs one check; failed() says whether any has failed so far.
export function createChecks() {
  let failed = false;
  async function check(name, body) {
    try {
      await body();
      console.log(`ok ${name}`);
    } catch (error) {
      failed = true;
      console.log(`FAILED ${name}: ${error.message}`);
    }
  }
  return { check, failed: () => failed };
}

// Pixels of a PNG screenshot, decoded by the browser itself (no image library needed): how many
// differ from the `background` colour and how many have the skeleton's lit blue.
export async function countPixels(browser, png, background) {
  const scratch = await browser.newPage();
  try {
    return await scratch.evaluate(async ({ base64, bg }) => {
      const image = new Image();
      image.src = `data:image/png;base64,${base64}`;
      await image.decode();
      const canvas = document.createElement('canvas');
      canvas.width = image.width;
      canvas.height = image.height;
      const context = canvas.getContext('2d');
      context.drawImage(image, 0, 0);
      const pixels = context.getImageData(0, 0, image.width, image.height).data;
      let differing = 0;
      let body = 0;
      for (let i = 0; i < pixels.length; i += 4) {
        const [r, g, b] = [pixels[i], pixels[i + 1], pixels[i + 2]];
        if (Math.abs(r - bg[0]) + Math.abs(g - bg[1]) + Math.abs(b - bg[2]) > 24) ++differing;
        if (b > r + 40 && b > g + 10) ++body;  // the skeleton's blue, lit
      }
      return { total: pixels.length / 4, differing, body };
    }, { base64: png.toString('base64'), bg: background });
  } finally {
    await scratch.close();
  }
}
