// The viewer in a real browser: Debian's Chromium, driven by playwright-core, network off.
//
//   node viewer/tests/browser.mjs [--shots DIR] PAGE.html...
//
// For every page: it loads from its file with the network off and requests nothing but the
// file itself. For a plan viewer page (it has #migu-data), also: the canvas is not blank,
// moving the slider changes the picture and the action label, and (with --shots) pictures
// at three times. For a report page: it holds SVG plots. Prints one JSON line per page and
// exits 1 on the first failure.
import { chromium } from 'playwright-core';
import { statSync, mkdirSync } from 'node:fs';
import { basename, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
let shots = null;
const pages = [];
for (let i = 0; i < args.length; i++) {
  if (args[i] === '--shots') shots = args[++i];
  else pages.push(args[i]);
}
if (!pages.length) {
  console.error('usage: node viewer/tests/browser.mjs [--shots DIR] PAGE.html...');
  process.exit(2);
}
if (shots) mkdirSync(shots, { recursive: true });

const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
const browser = await chromium.launch({
  executablePath,
  args: [
    '--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--use-angle=swiftshader',
    '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
  ],
});

function fail(page, message) {
  console.error(`FAIL ${page}: ${message}`);
  process.exitCode = 1;
}

// Pixels of the canvas that differ from the page's background, and how many differ from
// the picture read before (kept in the page: the pixels never cross to node).
async function picture(page) {
  return page.evaluate(() => {
    const src = document.getElementById('view');
    const c = document.createElement('canvas');
    c.width = src.width;
    c.height = src.height;
    const ctx = c.getContext('2d');
    ctx.drawImage(src, 0, 0);
    const px = ctx.getImageData(0, 0, c.width, c.height).data;
    const before = window.__miguPixels;
    const bg = [0xf3, 0xf4, 0xf6];
    let differing = 0;
    let changed = 0;
    for (let i = 0; i < px.length; i += 4) {
      if (Math.abs(px[i] - bg[0]) + Math.abs(px[i + 1] - bg[1]) + Math.abs(px[i + 2] - bg[2]) > 24) differing++;
      if (before && Math.abs(px[i] - before[i]) + Math.abs(px[i + 1] - before[i + 1]) + Math.abs(px[i + 2] - before[i + 2]) > 24) changed++;
    }
    window.__miguPixels = px;
    return { differing, changed, total: px.length / 4 };
  });
}

async function slide(page, fraction) {
  await page.evaluate((f) => {
    const s = document.getElementById('slider');
    s.value = String(f);
    s.dispatchEvent(new Event('input', { bubbles: true }));
  }, fraction);
}

for (const path of pages) {
  const file = resolve(path);
  const url = pathToFileURL(file).href;
  const context = await browser.newContext({ offline: true, viewport: { width: 1280, height: 760 } });
  const page = await context.newPage();
  const requests = [];
  const errors = [];
  page.on('request', (r) => requests.push(r.url()));
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  const started = Date.now();
  await page.goto(url, { waitUntil: 'load' });
  const viewer = await page.evaluate(() => !!document.getElementById('migu-data'));
  const result = { page: basename(file), bytes: statSync(file).size };
  if (viewer) {
    await page.waitForFunction(() => window.miguViewer && window.miguViewer.ready, null, { timeout: 30000 })
      .catch(() => fail(path, 'the viewer never became ready'));
  }
  result.load_ms = viewer
    ? Math.round(await page.evaluate(() => window.miguViewer.readyAt))
    : Date.now() - started;
  const foreign = requests.filter((r) => r !== url);
  if (foreign.length) fail(path, `requests beyond the file: ${foreign.join(', ')}`);
  if (errors.length) fail(path, `errors in the page: ${errors.join('; ')}`);
  if (viewer) {
    const first = await picture(page);
    const label0 = await page.evaluate(() => window.miguViewer.action());
    result.drawn = +(first.differing / first.total).toFixed(3);
    if (first.differing < 0.01 * first.total) fail(path, `the canvas is blank (${first.differing} pixels drawn)`);
    await slide(page, 0.5);
    const second = await picture(page);
    const label1 = await page.evaluate(() => window.miguViewer.action());
    result.labels = [label0, label1];
    result.changed = second.changed;
    if (result.changed === 0) fail(path, 'moving the slider does not change the picture');
    if (label0 === label1) fail(path, `moving the slider does not change the action label (${label0})`);
    if (shots) {
      for (const f of [0.2, 0.5, 0.8]) {
        await slide(page, f);
        const name = `${basename(file, '.html')}-${Math.round(f * 100)}.png`;
        await page.screenshot({ path: `${shots}/${name}` });
      }
    }
  } else {
    const svgs = await page.evaluate(() => [...document.querySelectorAll('svg')].map((s) => s.querySelectorAll('*').length));
    result.svg = svgs.length;
    if (!svgs.length || svgs.some((n) => n < 3)) fail(path, `expected SVG plots, found ${JSON.stringify(svgs)}`);
    if (shots) await page.screenshot({ path: `${shots}/${basename(file, '.html')}.png`, fullPage: true });
  }
  console.log(JSON.stringify(result));
  await context.close();
}
await browser.close();
