// Headless-browser test of the HTML report (registered in CTest by
// src/report/CMakeLists.txt). Generates a short synthetic sequence with
// kcgmm-report-fixture, makes its report with `kcgmm report`, opens it in
// Debian's chromium driven by playwright-core and checks that
//   - the page logs no console error and makes no network request;
//   - every plot draws, and the WebGL viewer draws (a screenshot is not blank);
//   - moving the slider changes the frame shown (label, state, and pixels);
//   - play advances frames; clicking a joint names it with its error;
//   - lost and warning frames are marked on the timeline;
// then runs `kcgmm demo` on a short hand sequence (--demo-frames, default 60)
// and checks that it says where its report and rendered frame are, that the
// report opens the same way (no console error or request, plots and viewer
// draw, the paper's hand numbers in the summary) and that the PNG is not blank.
// Screenshots go to --screenshots (the build tree's report-screenshots/;
// demo-*.png are the demo's; scripts/screenshots.sh copies them to docs/images).
//
//   node tests/report/report_browser_test.mjs --kcgmm BIN --fixture BIN --modules NODE_MODULES \
//        --work DIR --screenshots DIR [--demo-frames N]
//   node tests/report/report_browser_test.mjs --modules NODE_MODULES --measure REPORT.html [--screenshots DIR]
// The second form only opens a report and prints its load time and frame-step time.
import { createRequire } from 'node:module';
import { execFileSync } from 'node:child_process';
import { copyFileSync, mkdirSync, mkdtempSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { inflateSync } from 'node:zlib';
import { join, resolve } from 'node:path';
import { tmpdir } from 'node:os';
import { pathToFileURL } from 'node:url';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
if (!args.modules) {
  console.error('report_browser_test: --modules (the build tree\'s web/node_modules) is required');
  process.exit(2);
}
const require = createRequire(join(resolve(args.modules), '..', 'package.json'));
const { chromium } = require('playwright-core');
const CHROMIUM = '/usr/bin/chromium';

// ---------------------------------------------------------------------------
// A small PNG decoder (8-bit RGB/RGBA, not interlaced: what Chromium writes).
function decodePng(buffer) {
  let offset = 8, width = 0, height = 0, colorType = 0;
  const idat = [];
  while (offset < buffer.length) {
    const length = buffer.readUInt32BE(offset);
    const type = buffer.toString('ascii', offset + 4, offset + 8);
    const data = buffer.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0);
      height = data.readUInt32BE(4);
      if (data[8] !== 8 || data[12] !== 0) throw new Error('PNG: only 8-bit, non-interlaced');
      colorType = data[9];
    } else if (type === 'IDAT') idat.push(data);
    offset += 12 + length;
  }
  const bpp = colorType === 6 ? 4 : colorType === 2 ? 3 : 0;
  if (!bpp) throw new Error(`PNG: colour type ${colorType} not supported`);
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * bpp;
  const out = Buffer.alloc(width * height * 4);
  let previous = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) {
    const filter = raw[y * (stride + 1)];
    const line = Buffer.from(raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1)));
    for (let x = 0; x < stride; x++) {
      const a = x >= bpp ? line[x - bpp] : 0, b = previous[x], c = x >= bpp ? previous[x - bpp] : 0;
      let p;
      switch (filter) {
        case 0: p = 0; break;
        case 1: p = a; break;
        case 2: p = b; break;
        case 3: p = (a + b) >> 1; break;
        case 4: {
          const pa = Math.abs(b - c), pb = Math.abs(a - c), pc = Math.abs(a + b - 2 * c);
          p = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
          break;
        }
        default: throw new Error(`PNG: bad filter ${filter}`);
      }
      line[x] = (line[x] + p) & 0xff;
    }
    for (let x = 0; x < width; x++) {
      out[(y * width + x) * 4] = line[x * bpp];
      out[(y * width + x) * 4 + 1] = line[x * bpp + 1];
      out[(y * width + x) * 4 + 2] = line[x * bpp + 2];
      out[(y * width + x) * 4 + 3] = bpp === 4 ? line[x * bpp + 3] : 255;
    }
    previous = line;
  }
  return { width, height, pixels: out };
}

function nonWhite(image) {
  let n = 0;
  for (let i = 0; i < image.pixels.length; i += 4)
    if (image.pixels[i] < 245 || image.pixels[i + 1] < 245 || image.pixels[i + 2] < 245) n++;
  return n;
}

function differing(a, b) {
  let n = 0;
  for (let i = 0; i < a.pixels.length; i += 4)
    if (Math.abs(a.pixels[i] - b.pixels[i]) + Math.abs(a.pixels[i + 1] - b.pixels[i + 1]) + Math.abs(a.pixels[i + 2] - b.pixels[i + 2]) > 30) n++;
  return n;
}

// ---------------------------------------------------------------------------
async function launch() {
  const profile = mkdtempSync(join(tmpdir(), 'kcgmm-chromium-'));
  // launchPersistentContext: a fresh --user-data-dir of our own.
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    viewport: { width: 1400, height: 1000 },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
      '--disable-sync', '--no-first-run', '--enable-unsafe-swiftshader', '--use-angle=swiftshader'],
  });
  return { context, close: async () => { await context.close(); rmSync(profile, { recursive: true, force: true }); } };
}

async function openReport(context, file, log) {
  const page = context.pages()[0] || await context.newPage();
  page.on('console', (m) => { if (m.type() === 'error') log.consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => log.consoleErrors.push(`page error: ${e.message}`));
  page.on('request', (r) => { if (!/^(file|data|blob|about):/.test(r.url())) log.requests.push(r.url()); });
  const t0 = Date.now();
  await page.goto(pathToFileURL(file).href, { waitUntil: 'load', timeout: 120000 });
  const loadMs = Date.now() - t0;
  await page.waitForFunction(() => document.documentElement.dataset.kcgmmReady, null, { timeout: 120000 });
  const readyMs = Date.now() - t0;
  return { page, loadMs, readyMs };
}

// The page from its top to the end of the viewer's controls (summary tables,
// 3-D view), as a screenshot clip.
async function pageTop(page) {
  await page.evaluate(() => window.scrollTo(0, 0));
  return page.evaluate(() => {
    const r = document.getElementById('viewer-section').getBoundingClientRect();
    return { x: 0, y: 0, width: document.documentElement.clientWidth, height: Math.ceil(r.bottom + window.scrollY) + 12 };
  });
}

// ---------------------------------------------------------------------------
let passed = 0, failed = 0;
function check(name, ok, detail = '') {
  if (ok) passed++;
  else failed++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}${detail ? ` (${detail})` : ''}`);
}

async function measure() {
  const file = resolve(args.measure);
  const { context, close } = await launch();
  const log = { consoleErrors: [], requests: [] };
  try {
    const { page, loadMs, readyMs } = await openReport(context, file, log);
    const stats = await page.evaluate(async () => {
      const r = window.kcgmmReport;
      const n = r.frameCount, steps = Math.min(100, n);
      const t0 = performance.now();
      for (let k = 0; k < steps; k++) r.setFrame(Math.floor((k * (n - 1)) / Math.max(1, steps - 1)));
      const stepMs = (performance.now() - t0) / steps;
      const nav = performance.getEntriesByType('navigation')[0];
      return { frames: n, startMs: r.startMs, timings: r.timings, domContentLoadedMs: nav.domContentLoadedEventEnd, loadEventMs: nav.loadEventEnd, stepMs, heapMB: performance.memory ? performance.memory.usedJSHeapSize / 1e6 : null };
    });
    if (args.screenshots) {
      mkdirSync(args.screenshots, { recursive: true });
      await page.screenshot({ path: join(args.screenshots, 'measure-page.png'), fullPage: false });
      await page.screenshot({ path: join(args.screenshots, 'measure-page-top.png'), fullPage: true, clip: await pageTop(page) });
      await page.locator('#viewer').screenshot({ path: join(args.screenshots, 'measure-viewer.png') });
      for (const id of ['plot-error-time', 'plot-histograms', 'plot-per-joint', 'plot-diagnostics', 'camera-views'])
        if (await page.locator(`#${id}`).count()) await page.locator(`#${id}`).screenshot({ path: join(args.screenshots, `measure-${id}.png`) });
    }
    const result = { file, bytes: statSync(file).size, loadMs, readyMs, ...stats, consoleErrors: log.consoleErrors, requests: log.requests };
    console.log(JSON.stringify(result, null, 1));
  } finally {
    await close();
  }
}

async function test() {
  const work = resolve(args.work);
  const shots = resolve(args.screenshots);
  rmSync(work, { recursive: true, force: true });
  mkdirSync(work, { recursive: true });
  mkdirSync(shots, { recursive: true });
  const seq = join(work, 'seq');
  execFileSync(args.fixture, ['--model', 'body', '--frames', '40', '--voxel', '0.03', '--out', seq,
    '--lost-from', '25', '--lost-to', '30', '--empty', '33'], { stdio: 'inherit' });
  const report = join(work, 'report.html');
  execFileSync(args.kcgmm, ['report', '--poses', join(seq, 'poses.jsonl'), '--truth', join(seq, 'truth.jsonl'),
    '--frames', join(seq, 'frames'), '--out', report], { stdio: 'inherit' });

  const { context, close } = await launch();
  const log = { consoleErrors: [], requests: [] };
  try {
    const { page, loadMs, readyMs } = await openReport(context, report, log);
    console.log(`report ${statSync(report).size} bytes, load ${loadMs} ms, ready ${readyMs} ms`);
    check('page started', await page.evaluate(() => document.documentElement.dataset.kcgmmReady) === 'true');
    const info = await page.evaluate(() => ({
      webgl: !!window.kcgmmReport.viewer.renderer.getContext(),
      renderer: (() => {
        const gl = window.kcgmmReport.viewer.renderer.getContext();
        const ext = gl.getExtension('WEBGL_debug_renderer_info');
        return ext ? gl.getParameter(ext.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
      })(),
      frames: window.kcgmmReport.frameCount,
    }));
    console.log(`WebGL renderer: ${info.renderer}`);
    check('all 40 frames are in the page', info.frames === 40, `${info.frames}`);

    // Plots: every chart canvas has drawn something.
    const charts = await page.evaluate(() => window.kcgmmReport.plots.charts.map((c) => {
      const ctx = c.canvas.getContext('2d');
      const { width, height } = c.canvas;
      const data = ctx.getImageData(0, 0, width, height).data;
      let drawn = 0;
      for (let i = 3; i < data.length; i += 4) if (data[i] > 0) drawn++;
      return { title: c.options.plugins.title && c.options.plugins.title.text, drawn, total: width * height, datasets: c.data.datasets.length };
    }));
    check('at least 8 plots (error over time, 4 histograms, 3 per-component, diagnostics)', charts.length >= 8, `${charts.length}`);
    for (const c of charts) check(`plot "${c.title}" draws`, c.drawn > 0.02 * c.total, `${c.drawn} of ${c.total} pixels`);

    // The viewer: WebGL draws, and a screenshot of it is not blank.
    const viewer = page.locator('#viewer');
    await viewer.scrollIntoViewIfNeeded();
    const gl0 = await page.evaluate(() => window.kcgmmReport.viewerPixels());
    check('WebGL canvas draws (readPixels)', gl0.drawn > 0.02 * gl0.width * gl0.height, `${gl0.drawn} of ${gl0.width * gl0.height}`);
    const shot0 = decodePng(await viewer.screenshot({ path: join(shots, 'viewer-frame-0.png') }));
    check('viewer screenshot at frame 0 is not blank', nonWhite(shot0) > 0.02 * shot0.width * shot0.height, `${nonWhite(shot0)} px`);

    // The slider changes the frame shown.
    const slider = page.locator('#frame-slider');
    await slider.fill('20');
    const state = await page.evaluate(() => ({ frame: document.documentElement.dataset.frame, label: document.getElementById('frame-label').textContent, info: document.getElementById('frame-info').textContent }));
    check('slider moves to frame 20', state.frame === '20' && state.label === 'frame 20', JSON.stringify(state.label));
    check('frame info follows the slider', state.info.includes('Frame 20'), state.info.slice(0, 80));
    const gl20 = await page.evaluate(() => window.kcgmmReport.viewerPixels());
    check('WebGL pixels differ between frames 0 and 20', gl20.hash !== gl0.hash);
    const shot20 = decodePng(await viewer.screenshot({ path: join(shots, 'viewer-frame-20.png') }));
    const diff = differing(shot0, shot20);
    check('viewer screenshots differ between frames 0 and 20', diff > 500, `${diff} px differ`);

    // A lost frame: info says so; the timeline marks it in red.
    await slider.fill('27');
    check('frame 27 is shown as lost', (await page.locator('#frame-info').textContent()).includes('LOST'));
    const timeline = await page.evaluate(() => {
      const c = document.getElementById('timeline');
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let red = 0, orange = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (d[i] > 200 && d[i + 1] < 60 && d[i + 2] < 60) red++;
        if (d[i] > 240 && d[i + 1] > 140 && d[i + 1] < 180 && d[i + 2] < 30) orange++;
      }
      return { red, orange };
    });
    check('timeline marks lost (red) and warning (orange) frames', timeline.red > 0 && timeline.orange > 0, JSON.stringify(timeline));

    // Clicking a joint names it and gives its error.
    await slider.fill('10');
    const box = await page.locator('#viewer canvas').boundingBox();
    const at = await page.evaluate(() => window.kcgmmReport.jointScreenPosition('left_knee'));
    await page.mouse.click(box.x + at.x, box.y + at.y);
    const pick = await page.locator('#pick-info').textContent();
    check('clicking a joint shows its name and error', pick.includes('left_knee') && pick.includes('error this frame'), pick.slice(0, 100));
    await viewer.screenshot({ path: join(shots, 'viewer-picked.png') });

    // Play advances frames, pause stops.
    await page.locator('#play').click();
    await page.waitForTimeout(600);
    await page.locator('#play').click();
    const after = Number(await page.evaluate(() => document.documentElement.dataset.frame));
    check('play advances the frame', after !== 10, `frame ${after}`);

    // The orbit camera turns the view when dragged.
    await viewer.scrollIntoViewIfNeeded();
    const drag = await page.locator('#viewer canvas').boundingBox();
    const before = await page.evaluate(() => window.kcgmmReport.viewerPixels().hash);
    await page.mouse.move(drag.x + drag.width / 2, drag.y + drag.height / 2);
    await page.mouse.down();
    await page.mouse.move(drag.x + drag.width / 2 + 120, drag.y + drag.height / 2 + 20, { steps: 5 });
    await page.mouse.up();
    check('dragging orbits the camera', (await page.evaluate(() => window.kcgmmReport.viewerPixels().hash)) !== before);

    await page.screenshot({ path: join(shots, 'report-page.png'), fullPage: true });
    await page.locator('#plot-error-time').screenshot({ path: join(shots, 'plot-error-time.png') });
    await page.locator('#plot-histograms').screenshot({ path: join(shots, 'plot-histograms.png') });
    await page.locator('#plot-per-joint').screenshot({ path: join(shots, 'plot-per-joint.png') });

    check('no console errors', log.consoleErrors.length === 0, log.consoleErrors.join(' | ').slice(0, 400));
    check('no network requests', log.requests.length === 0, log.requests.join(' ').slice(0, 400));
    writeFileSync(join(shots, 'timing.json'), JSON.stringify({ bytes: statSync(report).size, loadMs, readyMs }, null, 1));
  } finally {
    await close();
  }
}

// The demo: `kcgmm demo` writes its report and a rendered frame and prints
// their absolute paths; the report opens cleanly, the PNG shows something.
async function testDemo() {
  const work = resolve(args.work, 'demo');
  const shots = resolve(args.screenshots);
  const frames = Number(args['demo-frames'] || 60);
  const stdout = execFileSync(args.kcgmm, ['demo', '--force', '--count', String(frames), '--out', work, '-q'], { encoding: 'utf8' });
  process.stdout.write(stdout);
  const reportLine = stdout.match(/^Report: (.*)$/m), renderLine = stdout.match(/^Rendered frame (\d+): (.*)$/m);
  check('demo prints the absolute path of its report', !!reportLine && reportLine[1].startsWith('/') && reportLine[1].endsWith('.html'),
    reportLine ? reportLine[1] : 'no "Report:" line');
  check('demo prints the absolute path of its rendered frame', !!renderLine && renderLine[2].startsWith('/') && renderLine[2].endsWith('.png'),
    renderLine ? renderLine[2] : 'no "Rendered frame" line');
  if (!reportLine || !renderLine) return;
  const report = reportLine[1], png = renderLine[2];
  check('the demo report is where it says', statSync(report, { throwIfNoEntry: false })?.isFile() === true, report);

  const image = decodePng(readFileSync(png));
  const drawn = nonWhite(image);
  check('the demo\'s rendered frame is not blank', drawn > 0.05 * image.width * image.height, `${drawn} of ${image.width * image.height} px`);
  copyFileSync(png, join(shots, 'demo-render.png'));

  const { context, close } = await launch();
  const log = { consoleErrors: [], requests: [] };
  try {
    const { page, loadMs, readyMs } = await openReport(context, report, log);
    console.log(`demo report ${statSync(report).size} bytes, load ${loadMs} ms, ready ${readyMs} ms`);
    const state = await page.evaluate(() => ({ frames: window.kcgmmReport.frameCount, summary: document.getElementById('summary-five')?.textContent || '' }));
    check(`the demo report has its ${frames} frames`, state.frames === frames, `${state.frames}`);
    check('the demo summary shows the paper\'s hand numbers (0.50 cm, 0.33 cm, 8.51°)',
      state.summary.includes('Paper, mean abs.') && state.summary.includes('0.50') && state.summary.includes('0.33') && state.summary.includes('8.51'));
    const charts = await page.evaluate(() => window.kcgmmReport.plots.charts.map((c) => {
      const data = c.canvas.getContext('2d').getImageData(0, 0, c.canvas.width, c.canvas.height).data;
      let drawn = 0;
      for (let i = 3; i < data.length; i += 4) if (data[i] > 0) drawn++;
      return drawn / (c.canvas.width * c.canvas.height);
    }));
    check('every plot of the demo report draws', charts.length >= 8 && charts.every((f) => f > 0.02), charts.map((f) => f.toFixed(3)).join(' '));
    const viewer = page.locator('#viewer');
    await viewer.scrollIntoViewIfNeeded();
    const gl = await page.evaluate(() => window.kcgmmReport.viewerPixels());
    check('the demo viewer draws', gl.drawn > 0.02 * gl.width * gl.height, `${gl.drawn} of ${gl.width * gl.height}`);
    // The frame the demo renders (a sixth into the wave: fingers half closed).
    const shown = Math.floor(frames / 6);
    await page.locator('#frame-slider').fill(String(shown));
    check('the demo slider moves', (await page.evaluate(() => document.documentElement.dataset.frame)) === String(shown));
    await viewer.screenshot({ path: join(shots, 'demo-viewer.png') });
    // The page from its top to the end of the viewer's controls (summary
    // beside the paper, 3-D view), and the error plots.
    await page.screenshot({ path: join(shots, 'demo-page-top.png'), fullPage: true, clip: await pageTop(page) });
    await page.locator('#plot-error-time').screenshot({ path: join(shots, 'demo-plot-error-time.png') });
    await page.locator('#plot-histograms').screenshot({ path: join(shots, 'demo-plot-histograms.png') });
    await page.screenshot({ path: join(shots, 'demo-report-page.png'), fullPage: true });
    check('the demo report logs no console errors', log.consoleErrors.length === 0, log.consoleErrors.join(' | ').slice(0, 400));
    check('the demo report makes no network requests', log.requests.length === 0, log.requests.join(' ').slice(0, 400));
  } finally {
    await close();
  }
}

// The camera views: a 4-frame synthetic body clip (synth body, carve, track),
// its report with --cameras (pictures of frames 0 and 2): every camera's
// picture loads, follows the slider to the nearest pictured frame at or
// before it, its caption gives the IoU the page holds, and the IoU plot draws.
async function testCameras() {
  const work = resolve(args.work, 'cameras');
  rmSync(work, { recursive: true, force: true });
  const run = (...a) => execFileSync(args.kcgmm, a, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] });
  run('synth', 'body', '--motion', 'data/mocap/bandai-namco/dataset-2_walk_normal_001.bvh', '--out', work, '--count', '4', '-q');
  run('carve', '--cameras', `${work}/cameras.json`, '--silhouettes', `${work}/silhouettes`, '--voxel-size', '0.02', '--min-views', '4',
    '--out', `${work}/frames`, '--quiet');
  run('track', '--force', '--model', 'body', '--frames', `${work}/frames`, '--init', `${work}/init.json`, '--out', `${work}/poses.jsonl`, '-q');
  const report = `${work}/report.html`;
  run('report', '--poses', `${work}/poses.jsonl`, '--cameras', `${work}/cameras.json`, '--images', `${work}/images`,
    '--silhouettes', `${work}/silhouettes`, '--camera-every', '2', '--out', report, '-q');
  const { context, close } = await launch();
  const log = { consoleErrors: [], requests: [] };
  try {
    const { page } = await openReport(context, report, log);
    const at = (f) => page.evaluate((f) => {
      window.kcgmmReport.setFrame(f);
      const s = document.getElementById('camera-views');
      const imgs = [...s.querySelectorAll('img')];
      return { picture: s.dataset.pictureFrame, loaded: imgs.map((i) => i.complete && i.naturalWidth > 0),
        src: imgs.map((i) => i.src.length), captions: [...s.querySelectorAll('figcaption')].map((c) => c.textContent),
        iou: window.kcgmmReport.data.cameras.iou.map((row) => row[f]) };
    }, f);
    await at(0);
    await page.waitForFunction(() => [...document.querySelectorAll('#camera-views img')].every((i) => i.complete && i.naturalWidth > 0));
    const first = await at(0), later = await at(3);
    check('camera views: a picture per camera, loaded', first.loaded.length === 4 && first.loaded.every(Boolean), first.loaded.join(' '));
    check('camera views follow the slider to the nearest pictured frame at or before it',
      first.picture === '0' && later.picture === '2', `${first.picture}, ${later.picture}`);
    check('camera views change their pictures with the frame', first.src.join() !== later.src.join());
    check('camera captions give the page\'s IoU of the pictured frame',
      first.captions.every((c, k) => c.includes(`IoU ${first.iou[k].toFixed(3)}`)) && first.iou.every((v) => v > 0.5),
      first.captions.join(' | '));
    const plot = await page.evaluate(() => {
      const c = window.kcgmmReport.cameras.chart.canvas;
      const data = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let drawn = 0;
      for (let i = 3; i < data.length; i += 4) if (data[i] > 0) drawn++;
      return drawn / (c.width * c.height);
    });
    check('the camera IoU plot draws', plot > 0.02, plot.toFixed(3));
    await page.locator('#camera-views').screenshot({ path: join(resolve(args.screenshots), 'camera-views.png') });
    check('the camera report logs no console errors', log.consoleErrors.length === 0, log.consoleErrors.join(' | ').slice(0, 400));
    check('the camera report makes no network requests', log.requests.length === 0, log.requests.join(' ').slice(0, 400));
  } finally {
    await close();
  }
}

try {
  if (args.measure) await measure();
  else {
    await test();
    await testDemo();
    await testCameras();
  }
} catch (e) {
  console.error(e);
  failed++;
}
if (!args.measure) console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
