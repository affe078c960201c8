// Opens the report.html of `armctl reproduce` on a [robot] scenario (issue 37) in headless
// Chromium and checks what a reader gets: no console error and no request, no sideways scroll at
// 1024 px, and the 3-D arm player drawing rigid links: at every time the slider is set to, each
// segment between two joint circles keeps the length it has at t = 0 (to 1e-5 m) while the arm
// moves, the base stays at the origin; in the front view each circle is drawn at its world x
// and z (the orthographic projection), and dragging an arm turns the view.
//
// usage: node robot_page_test.mjs REPORT_DIR JOINTS [--screenshot FILE]
// Exit 0 when every check passes; 1 with one line per failed check; 2 on bad usage.

import { chromium } from 'playwright-core';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
const dir = args[0];
const joints = Number(args[1]);
const shotAt = args.indexOf('--screenshot');
const screenshot = shotAt >= 0 ? args[shotAt + 1] : null;
if (!dir || !fs.existsSync(path.join(dir, 'report.html')) || !(joints >= 1) ||
    (shotAt >= 0 && !screenshot)) {
  console.error('usage: node robot_page_test.mjs REPORT_DIR JOINTS [--screenshot FILE]');
  process.exit(2);
}
const page_url = pathToFileURL(path.resolve(dir, 'report.html')).href;
const failures = [];
let checks = 0;
function check(ok, what) {
  checks++;
  if (!ok) failures.push(what);
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});

// The circles of the first panel: their world positions and where they are drawn.
async function circles(page) {
  return page.locator('#chain-player figure.chain-panel').first().locator('circle').evaluateAll(
      (cs) => cs.map((c) => ({x: +c.dataset.x, y: +c.dataset.y, z: +c.dataset.z,
                              cx: +c.getAttribute('cx'), cy: +c.getAttribute('cy')})));
}
function lengths(points) {
  const out = [];
  for (let i = 1; i < points.length; i++) {
    out.push(Math.hypot(points[i].x - points[i - 1].x, points[i].y - points[i - 1].y,
                        points[i].z - points[i - 1].z));
  }
  return out;
}
async function setTime(page, t) {
  await page.evaluate((t) => {
    const s = document.getElementById('chain-time');
    s.value = t;
    s.dispatchEvent(new Event('input'));
  }, t);
}

try {
  const context = await browser.newContext({ viewport: { width: 1024, height: 800 } });
  const page = await context.newPage();
  const errors = [], requests = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
  page.on('pageerror', (e) => errors.push(String(e)));
  page.on('request', (r) => { if (r.url() !== page_url && !r.url().startsWith('data:')) requests.push(r.url()); });
  await context.route('**/*', (route) => {
    const u = route.request().url();
    return u === page_url || u.startsWith('data:') ? route.continue() : route.abort();
  });
  await page.goto(page_url, { waitUntil: 'load' });
  const widths = await page.evaluate(() => ({
    page: document.documentElement.scrollWidth, window: document.documentElement.clientWidth,
  }));
  check(widths.page <= widths.window,
        `at 1024 px the page scrolls sideways (${widths.page} px wide in ${widths.window})`);
  check(await page.locator('#chain-player').count() === 1, 'no element with id="chain-player"');
  const bodyText = await page.locator('body').innerText();
  check(!/`/.test(bodyText), 'a Markdown backtick in the page text');
  const panels = await page.locator('#chain-player figure.chain-panel').count();
  check(panels >= 1, 'no run is animated');
  const links = await page.locator('#chain-player figure.chain-panel').first().locator('line.link').count();
  check(links === joints + 1, `${links} links drawn for an arm of ${joints} joints (and its tip)`);

  await setTime(page, 0);
  const start = await circles(page);
  check(start.length === joints + 2, `${start.length} circles, not base, ${joints} joints and tip`);
  check(Math.hypot(start[0].x, start[0].y, start[0].z) === 0, 'the base is not at the origin');
  const rest = lengths(start);
  const tEnd = await page.evaluate(() => +document.getElementById('chain-time').max);
  let worst = 0, moved = 0;
  for (const t of [0.05, 0.2, 0.5, 1.0, tEnd]) {
    await setTime(page, Math.min(t, tEnd));
    const now = await circles(page);
    lengths(now).forEach((l, i) => { worst = Math.max(worst, Math.abs(l - rest[i])); });
    moved = Math.max(moved, Math.hypot(now.at(-1).x - start.at(-1).x, now.at(-1).y - start.at(-1).y,
                                       now.at(-1).z - start.at(-1).z));
  }
  // Interpolation between frames shortens a turning segment slightly: 1e-5 m at 600 frames.
  check(worst <= 1e-5, `a link's length changes by ${worst.toExponential(2)} m over the run`);
  check(moved > 1e-3, `the tip moves only ${moved.toExponential(2)} m over the run`);

  // The front view draws world x right and z up: cx = x, cy = z (y flipped by the group).
  await page.locator('.chain-views button', { hasText: 'front' }).click();
  const front = await circles(page);
  const off = Math.max(...front.map((c) => Math.max(Math.abs(c.cx - c.x), Math.abs(c.cy - c.z))));
  check(off <= 1e-6, `in the front view a joint is drawn ${off.toExponential(2)} m from its x, z`);
  // Dragging turns it.
  const svg = page.locator('#chain-player figure.chain-panel').first().locator('svg.arm');
  const box = await svg.boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 60, box.y + box.height / 2 + 20, { steps: 4 });
  await page.mouse.up();
  const turned = await circles(page);
  const change = Math.max(...turned.map((c, i) => Math.abs(c.cx - front[i].cx)));
  check(change > 1e-3, 'dragging the arm does not turn the view');
  check(errors.length === 0, `console errors: ${errors.join('; ')}`);
  check(requests.length === 0, `requests: ${requests.join(', ')}`);
  if (screenshot) {
    await page.locator('.chain-views button', { hasText: 'oblique' }).click();
    await page.locator('#animation').evaluate((el) => el.scrollIntoView());
    await page.screenshot({ path: screenshot });
  }
  console.log(`robot_page_test: ${checks - failures.length} of ${checks} checks passed; ` +
              `${panels} runs animated, links rigid to ${worst.toExponential(2)} m` +
              (screenshot ? `; screenshot ${screenshot}` : ''));
} finally {
  await browser.close();
}
for (const f of failures) console.error('FAIL: ' + f);
process.exit(failures.length ? 1 : 0);
