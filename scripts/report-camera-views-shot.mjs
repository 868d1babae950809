// JPEG screenshot of a report's camera views in headless Chromium (playwright-core from the build tree),
// the slider at the last frame: used by scripts/real-footage.sh --docs.
// Usage: node scripts/report-camera-views-shot.mjs BUILD/web/node_modules REPORT.html OUT.jpg
import { createRequire } from 'node:module';
import { join, resolve } from 'node:path';

const [modules, file, out] = process.argv.slice(2);
if (!out) {
  console.error('usage: node scripts/report-camera-views-shot.mjs NODE_MODULES REPORT.html OUT.jpg');
  process.exit(2);
}
const require = createRequire(join(resolve(modules), '..', 'package.json'));
const { chromium } = require('playwright-core');
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu'] });
try {
  const page = await browser.newPage({ viewport: { width: 1300, height: 900 } });
  await page.goto('file://' + resolve(file));
  await page.waitForFunction(() => document.documentElement.dataset.kcgmmReady);
  const ready = await page.evaluate(() => document.documentElement.dataset.kcgmmReady);
  if (ready !== 'true') throw new Error(`${file}: the report failed to start`);
  if (!(await page.locator('#camera-views').count())) throw new Error(`${file}: no camera views (kcgmm report --cameras)`);
  await page.evaluate(() => window.kcgmmReport.setFrame(window.kcgmmReport.frameCount - 1));
  await page.locator('#camera-views').screenshot({ path: out, type: 'jpeg', quality: 80 });
} finally {
  await browser.close();
}
