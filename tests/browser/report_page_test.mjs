// Opens a report.html of `armctl reproduce` in headless Chromium (Debian's, driven by
// playwright-core) and checks what a reader gets: no console error, no network request, the
// contents links open their sections, tables sort, the comparison and the claims are there, and
// the arm animation draws both links at the angles of the run's CSV (runs/NAME.csv) at the time
// the slider is set to, to 1e-6 rad. Then the page without JavaScript: every figure and table is
// still there.
//
// usage: node report_page_test.mjs REPORT_DIR [--screenshot FILE] [--thesis]
// Exit 0 when every check passes; 1 with one line per failed check; 2 on bad usage.

import { chromium } from 'playwright-core';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
const dir = args[0];
const shotAt = args.indexOf('--screenshot');
const screenshot = shotAt >= 0 ? args[shotAt + 1] : null;
const thesis = args.includes('--thesis');
if (!dir || !fs.existsSync(path.join(dir, 'report.html')) || (shotAt >= 0 && !screenshot)) {
  console.error('usage: node report_page_test.mjs REPORT_DIR [--screenshot FILE] [--thesis]');
  process.exit(2);
}
const page_url = pathToFileURL(path.resolve(dir, 'report.html')).href;
const failures = [];
let checks = 0;
function check(ok, what) {
  checks++;
  if (!ok) failures.push(what);
}

// The probe's flags: no background traffic, no sandbox (CI may run as root).
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
         '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});

// A CSV's rows as numbers, by column name.
function readCsv(file) {
  const lines = fs.readFileSync(file, 'utf8').trim().split('\n');
  const header = lines[0].split(',');
  const rows = lines.slice(1).map((l) => l.split(',').map(Number));
  const col = (name) => rows.map((r) => r[header.indexOf(name)]);
  return { t: col('t'), q1: col('q1'), q2: col('q2') };
}

// The CSV's angles at t, linearly interpolated between its rows (held after the last).
function csvAngles(csv, t) {
  const n = csv.t.length;
  if (t >= csv.t[n - 1]) return [csv.q1[n - 1], csv.q2[n - 1]];
  let k = 0;
  while (k < n - 2 && csv.t[k + 1] <= t) k++;
  const w = (t - csv.t[k]) / (csv.t[k + 1] - csv.t[k]);
  return [csv.q1[k] + w * (csv.q1[k + 1] - csv.q1[k]), csv.q2[k] + w * (csv.q2[k + 1] - csv.q2[k])];
}

// The difference of two angles, wrapped to (-pi, pi].
function angleDiff(a, b) {
  let d = (a - b) % (2 * Math.PI);
  if (d > Math.PI) d -= 2 * Math.PI;
  if (d <= -Math.PI) d += 2 * Math.PI;
  return Math.abs(d);
}

try {
  // --- The page with JavaScript. ---
  const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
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

  check(await page.locator('#comparison').count() === 1, 'no element with id="comparison"');
  // The report opens with its recommendation: the first section, a sentence naming a strategy
  // (or saying why none).
  const firstSection = await page.locator('details.section').first().getAttribute('id');
  check(firstSection === 'recommendation', `the first section is "${firstSection}", not the recommendation`);
  const recommendation = await page.locator('#recommendation').innerText();
  check(/Use \S+:|No strategy can be recommended/.test(recommendation),
        'the recommendation names no strategy');
  // No literal Markdown in the page's text.
  const bodyText = await page.locator('body').innerText();
  check(!/`/.test(bodyText), 'a Markdown backtick in the page text');
  check(!/\*\*/.test(bodyText), 'Markdown bold (**) in the page text');
  // At 1024 px wide, nothing scrolls the page sideways: a wide table scrolls in its box.
  await page.setViewportSize({ width: 1024, height: 800 });
  const widths = await page.evaluate(() => ({
    page: document.documentElement.scrollWidth, window: document.documentElement.clientWidth,
  }));
  check(widths.page <= widths.window,
        `at 1024 px the page scrolls sideways (${widths.page} px wide in ${widths.window})`);
  await page.setViewportSize({ width: 1280, height: 900 });
  check(await page.locator('#arm-player').count() === 1, 'no element with id="arm-player"');
  const comparisonText = await page.locator('#comparison').innerText();
  check(/Pareto-optimal/.test(comparisonText), 'the comparison names no Pareto-optimal set');
  if (thesis) {
    const claims = await page.locator('#claims').innerText();
    for (const word of ['reproduced', 'contradicted', 'not reproducible']) {
      check(claims.includes(word), `the claims checklist has no claim marked "${word}"`);
    }
  } else {
    check(await page.locator('#claims').count() === 0, 'a claims checklist outside the thesis');
  }

  // Contents: each link, with its section collapsed first, opens it and scrolls to it.
  const links = await page.locator('#contents a').evaluateAll((as) => as.map((a) => a.getAttribute('href')));
  check(links.length >= 5, `only ${links.length} contents links`);
  for (const href of links) {
    const id = href.slice(1);
    await page.evaluate((id) => { document.getElementById(id).open = false; window.scrollTo(0, 0); }, id);
    await page.click(`#contents a[href="${href}"]`);
    await page.waitForTimeout(50);
    const state = await page.evaluate((id) => {
      const el = document.getElementById(id);
      const r = el.getBoundingClientRect();
      const bottom = window.scrollY + window.innerHeight >= document.documentElement.scrollHeight - 2;
      return { hash: location.hash, open: el.open, top: r.top, height: window.innerHeight, bottom };
    }, id);
    check(state.hash === href, `contents link ${href}: the address shows ${state.hash}`);
    check(state.open === true, `contents link ${href}: its section stays collapsed`);
    // At the top of the window, or as far as the page scrolls (the last sections).
    check(state.top >= -2 && (state.top < state.height / 2 || state.bottom),
          `contents link ${href}: the section is at ${state.top} px, not at the top`);
  }

  // Sorting: a click on a numeric column's header orders its rows.
  const sorted = await page.evaluate(() => {
    const table = document.querySelector('#comparison table.sortable:nth-of-type(2)') ||
                  document.querySelectorAll('#comparison table.sortable')[1];
    const th = table.querySelectorAll('thead th')[3];
    th.click();
    const values = Array.from(table.tBodies[0].rows).map((r) => parseFloat(r.cells[3].textContent));
    const finite = values.filter((v) => !Number.isNaN(v));
    return { values: finite, ordered: finite.every((v, i) => i === 0 || finite[i - 1] <= v), sort: th.getAttribute('aria-sort') };
  });
  check(sorted.ordered && sorted.values.length > 0 && sorted.sort === 'ascending',
        `sorting the comparison by its 4th column gave ${JSON.stringify(sorted)}`);

  // The animation: at times on and between the samples, the drawn links' angles are the CSV's.
  await page.locator('#animation').evaluate((el) => el.scrollIntoView());
  const panels = await page.locator('#arm-player figure.arm-panel').evaluateAll((fs) => fs.map((f) => f.dataset.run));
  check(panels.length >= 2, `the player shows ${panels.length} runs side by side, not several`);
  let worst = 0;
  const lengths = await page.evaluate(() => {
    const d = JSON.parse(document.getElementById('arm-data').textContent);
    return { l1: d.l1, l2: d.l2 };
  });
  for (const run of panels.slice(0, 4)) {
    const csv = readCsv(path.join(dir, 'runs', run + '.csv'));
    const n = csv.t.length;
    const times = [0, csv.t[1], 0.5 * (csv.t[n >> 2] + csv.t[(n >> 2) + 1]), csv.t[n >> 1],
                   0.37 * csv.t[n - 1], csv.t[n - 1]];
    for (const t of times) {
      const drawn = await page.evaluate(({ run, t }) => {
        const slider = document.getElementById('arm-time');
        slider.value = String(t);
        slider.dispatchEvent(new Event('input'));
        const fig = document.querySelector(`#arm-player figure[data-run="${run}"]`);
        const get = (cls) => ['x1', 'y1', 'x2', 'y2'].map((a) => parseFloat(fig.querySelector(cls).getAttribute(a)));
        return { t: parseFloat(slider.value), l1: get('.link1'), l2: get('.link2') };
      }, { run, t });
      // x right, y up, q from the upright, counter-clockwise: x = -l sin(q), y = l cos(q).
      const q1 = Math.atan2(-(drawn.l1[2] - drawn.l1[0]), drawn.l1[3] - drawn.l1[1]);
      const q12 = Math.atan2(-(drawn.l2[2] - drawn.l2[0]), drawn.l2[3] - drawn.l2[1]);
      const want = csvAngles(csv, drawn.t);
      const err = Math.max(angleDiff(q1, want[0]), angleDiff(q12 - q1, want[1]));
      worst = Math.max(worst, err);
      check(Math.abs(drawn.t - t) <= 1e-12 * Math.max(1, t), `${run}: the slider took ${drawn.t} for ${t}`);
      check(err <= 1e-6, `${run} at t = ${t}: drawn angles differ from the CSV's by ${err} rad`);
      // The links keep their lengths (to scale).
      const len1 = Math.hypot(drawn.l1[2] - drawn.l1[0], drawn.l1[3] - drawn.l1[1]);
      const len2 = Math.hypot(drawn.l2[2] - drawn.l2[0], drawn.l2[3] - drawn.l2[1]);
      check(drawn.l1[2] === drawn.l2[0] && drawn.l1[3] === drawn.l2[1], `${run}: link 2 does not start at link 1's end`);
      check(Math.abs(len1 - lengths.l1) <= 1e-12 && Math.abs(len2 - lengths.l2) <= 1e-12,
            `${run}: links drawn ${len1}, ${len2} m long, not ${lengths.l1}, ${lengths.l2}`);
    }
  }
  // Play moves time forward; pause stops it.
  await page.evaluate(() => { const s = document.getElementById('arm-time'); s.value = '0'; s.dispatchEvent(new Event('input')); });
  await page.click('#arm-play');
  await page.waitForTimeout(400);
  await page.click('#arm-play');
  const played = await page.evaluate(() => parseFloat(document.getElementById('arm-time').value));
  await page.waitForTimeout(200);
  const paused = await page.evaluate(() => parseFloat(document.getElementById('arm-time').value));
  check(played > 0.05, `play advanced time to ${played} s in 0.4 s at 1x`);
  check(paused === played, `pause did not stop time (${played} then ${paused})`);

  const images = await page.locator('img').count();
  const tables = await page.locator('table').count();
  if (screenshot) {
    await page.evaluate(() => { window.scrollTo(0, 0); });
    await page.locator('#animation').evaluate((el) => el.scrollIntoView());
    await page.screenshot({ path: screenshot });
  }
  check(errors.length === 0, `console errors: ${errors.join(' | ')}`);
  check(requests.length === 0, `network requests: ${requests.join(' ')}`);
  await context.close();

  // --- The page without JavaScript: the same figures and tables. ---
  const plain = await browser.newContext({ javaScriptEnabled: false });
  const p2 = await plain.newPage();
  await p2.goto(page_url, { waitUntil: 'load' });
  check(images > 0 && (await p2.locator('img').count()) === images,
        `without JavaScript ${await p2.locator('img').count()} figures, with it ${images}`);
  check(tables > 0 && (await p2.locator('table').count()) === tables,
        `without JavaScript ${await p2.locator('table').count()} tables, with it ${tables}`);
  check(await p2.locator('details[open]').count() === await p2.locator('details.section').count(),
        'without JavaScript some section is collapsed');
  await plain.close();
  console.log(`report_page_test: ${checks - failures.length} of ${checks} checks passed; ` +
              `${links.length} contents links, ${panels.length} runs animated, largest angle ` +
              `difference ${worst.toExponential(2)} rad, ${images} figures, ${tables} tables` +
              (screenshot ? `; screenshot ${screenshot}` : ''));
} finally {
  await browser.close();
}
for (const f of failures) console.error('FAIL: ' + f);
process.exit(failures.length ? 1 : 0);
