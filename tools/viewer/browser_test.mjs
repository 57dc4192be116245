// Opens plan.html from disk in headless Chromium with every network request refused, plays the
// plan to its end, and checks that screenshots at the start and at the end show the robot (pixels
// in its orange) in different places. Screenshots go to OUT_DIR.
// Usage: node browser_test.mjs PLAN.html OUT_DIR [CHROMIUM]
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';
import { PNG } from 'pngjs';

const [page_path, out_dir, executable = '/usr/bin/chromium'] = process.argv.slice(2);
fs.mkdirSync(out_dir, { recursive: true });

// The robot's shell colour (sRGB 0.93, 0.55, 0.15) keeps its hue and saturation under the page's
// lighting; wood fronts share the hue but are far less saturated, yellow clutter has another hue.
function robot_pixels(png) {
  const mask = new Uint8Array(png.width * png.height);
  let count = 0, sx = 0, sy = 0;
  for (let y = 0; y < png.height; y++) {
    for (let x = 0; x < png.width; x++) {
      const i = (y * png.width + x) * 4;
      const [r, g, b] = [png.data[i], png.data[i + 1], png.data[i + 2]];
      const max = Math.max(r, g, b), min = Math.min(r, g, b);
      if (max < 90 || max !== r) continue;
      const saturation = (max - min) / max;
      const hue = 60 * ((g - b) / (max - min));
      if (saturation > 0.68 && hue > 15 && hue < 42) {
        mask[y * png.width + x] = 1;
        count++; sx += x; sy += y;
      }
    }
  }
  return { mask, count, centroid: count ? [sx / count, sy / count] : [NaN, NaN] };
}

const browser = await chromium.launch({
  executablePath: executable,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--disable-background-networking',
    '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
});
const context = await browser.newContext({ viewport: { width: 1000, height: 760 }, offline: true });
const external = [];
await context.route('**/*', route => {
  const url = route.request().url();
  if (/^(file|data|blob):/.test(url)) return route.continue();
  external.push(url);
  return route.abort();
});
const page = await context.newPage();
const errors = [];
page.on('pageerror', e => errors.push(String(e)));
await page.goto(pathToFileURL(path.resolve(page_path)).href);
await page.waitForSelector('body[data-ready="true"]', { timeout: 120000 });
await page.waitForTimeout(1500);
const start_png = await page.screenshot({ path: path.join(out_dir, 'start.png') });
const duration = await page.evaluate(() => document.getElementById('viewer').duration);
await page.click('#play');
await page.waitForSelector('body[data-ended="true"]', { timeout: (duration + 120) * 1000 });
await page.waitForTimeout(1500);
const end_png = await page.screenshot({ path: path.join(out_dir, 'end.png') });
const readout = await page.textContent('#readout');
await browser.close();

const [a, b] = [robot_pixels(PNG.sync.read(start_png)), robot_pixels(PNG.sync.read(end_png))];
let changed = 0, union = 0;
for (let i = 0; i < a.mask.length; i++) {
  if (a.mask[i] || b.mask[i]) union++;
  if (a.mask[i] !== b.mask[i]) changed++;
}
const moved = Math.hypot(a.centroid[0] - b.centroid[0], a.centroid[1] - b.centroid[1]);
const report = { duration_s: duration, robot_pixels_start: a.count, robot_pixels_end: b.count,
  centroid_start: a.centroid, centroid_end: b.centroid, centroid_moved_px: moved,
  changed_share: union ? changed / union : 0, external_requests: external, page_errors: errors, readout };
fs.writeFileSync(path.join(out_dir, 'browser_test.json'), JSON.stringify(report, null, 1));
console.log(JSON.stringify(report));
const failures = [];
if (external.length) failures.push(`the page requested ${external.length} external URLs: ${external.slice(0, 3)}`);
if (errors.length) failures.push(`page errors: ${errors.slice(0, 3)}`);
if (a.count < 300 || b.count < 300) failures.push(`too few robot pixels (${a.count} at the start, ${b.count} at the end)`);
if (report.changed_share < 0.2 || moved < 3) failures.push(`the robot did not move on screen (${(100 * report.changed_share).toFixed(1)} % of its pixels changed, centroid ${moved.toFixed(1)} px)`);
if (!/state (\d+) \/ \1/.test(readout)) failures.push(`the readout is not at the last state: ${readout}`);
if (failures.length) { console.error('browser test FAILED:\n  ' + failures.join('\n  ')); process.exit(1); }
console.log(`browser test passed: screenshots in ${out_dir}`);
