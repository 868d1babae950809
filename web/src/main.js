// The kcgmm report page: reads the embedded data, builds the viewer with its
// frame controls and the plots. Everything the page needs is inlined; it makes
// no network request.
import { readData, VoxelFrames } from './data.js';
import { Viewer, PALETTE } from './viewer.js';
import { Plots } from './plots.js';
import { CameraViews } from './cameras.js';

function el(tag, attributes = {}, children = []) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attributes)) {
    if (k === 'text') e.textContent = v;
    else if (k === 'class') e.className = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.appendChild(typeof c === 'string' ? document.createTextNode(c) : c);
  return e;
}

function cm(v) { return Number.isFinite(v) ? `${(v * 100).toFixed(2)} cm` : '–'; }

// Marks on the timeline: lost (red), warning (orange), empty (grey).
function drawTimeline(canvas, data, flags) {
  const w = canvas.clientWidth || 600, h = canvas.clientHeight || 14;
  const ratio = window.devicePixelRatio || 1;
  canvas.width = Math.round(w * ratio);
  canvas.height = Math.round(h * ratio);
  const ctx = canvas.getContext('2d');
  ctx.scale(ratio, ratio);
  ctx.fillStyle = '#eef0f3';
  ctx.fillRect(0, 0, w, h);
  const n = data.frames.count;
  const x = (f) => (n <= 1 ? 0 : (f / (n - 1)) * (w - 2) + 1);
  const mark = (f, color, top, height) => {
    ctx.fillStyle = color;
    ctx.fillRect(Math.floor(x(f)) - 0.5, top, 2, height);
  };
  for (let f = 0; f < n; f++) {
    if (flags.empty[f]) mark(f, '#888', 0, h);
    if (flags.warning[f]) mark(f, '#ff9f00', 0, h / 2);
    if (flags.lost[f]) mark(f, '#d62728', h / 2, h / 2);
  }
}

function frameFlags(data) {
  const n = data.frames.count;
  const lost = new Array(n).fill(false);
  if (data.evaluation) for (const f of data.evaluation.lost) lost[f] = true;
  return {
    lost,
    warning: data.frames.warnings.map((w) => w.length > 0),
    empty: data.frames.empty.map(Boolean),
  };
}

function start() {
  const timings = { 'html and script parse': window.kcgmmScriptStart, 'library init': performance.now() - window.kcgmmScriptStart };
  let t = performance.now();
  const lap = (name) => { const now = performance.now(); timings[name] = now - t; t = now; };
  const data = readData(document);
  lap('data');
  const voxels = new VoxelFrames(data);
  const flags = frameFlags(data);
  const app = document.getElementById('app');
  const n = data.frames.count;

  // Viewer and its controls.
  const section = el('section', { id: 'viewer-section' }, [el('h2', { text: '3-D view' })]);
  app.appendChild(section);
  const layout = el('div', { class: 'viewer-layout' });
  const viewport = el('div', { id: 'viewer', class: 'viewer' });
  const side = el('div', { class: 'viewer-side' });
  layout.append(viewport, side);
  section.appendChild(layout);

  const slider = el('input', { type: 'range', id: 'frame-slider', min: '0', max: String(n - 1), value: '0', step: '1', 'aria-label': 'Frame' });
  const play = el('button', { id: 'play', type: 'button', text: '▶ Play' });
  const speed = el('select', { id: 'speed', 'aria-label': 'Playback speed' }, ['5', '10', '25', '50'].map((v) => el('option', { value: v, text: `${v} fps` })));
  speed.value = '25';
  const frameLabel = el('span', { id: 'frame-label', class: 'frame-label' });
  const timeline = el('canvas', { id: 'timeline', class: 'timeline', title: 'red: lost, orange: warning, grey: empty' });
  const controls = el('div', { class: 'frame-controls' }, [
    el('div', { class: 'row' }, [el('button', { id: 'step-back', type: 'button', text: '◀' }), play,
      el('button', { id: 'step-forward', type: 'button', text: '▶|' }), speed, frameLabel]),
    slider, timeline,
    el('div', { class: 'legend' }, [
      el('span', { class: 'swatch lost' }), 'lost ', el('span', { class: 'swatch warning' }), 'warning ',
      el('span', { class: 'swatch empty' }), 'empty frame']),
  ]);
  section.appendChild(controls);

  const sigmaSelect = el('select', { id: 'sigma' }, [el('option', { value: '1', text: '1σ' }), el('option', { value: '2', text: '2σ' })]);
  sigmaSelect.value = String(data.view.sigma || 2);
  const voxelSelect = el('select', { id: 'voxel-mode' }, ['points', 'cubes', 'off'].map((v) => el('option', { value: v, text: v })));
  const check = (id, label, checked) => {
    const input = el('input', { type: 'checkbox', id });
    input.checked = checked;
    return [input, el('label', { for: id, text: label })];
  };
  const [ellipsoidBox, ellipsoidLabel] = check('show-ellipsoids', 'ellipsoids', true);
  const [skeletonBox, skeletonLabel] = check('show-skeleton', 'skeleton', true);
  const [truthBox, truthLabel] = check('show-truth', 'truth skeleton', true);
  const [truthEllBox, truthEllLabel] = check('show-truth-ellipsoids', 'truth ellipsoids', false);
  const [followBox, followLabel] = check('follow', 'follow the body', false);
  const options = el('div', { class: 'options' }, [
    el('div', {}, ['Voxels ', voxelSelect]),
    el('div', {}, ['Ellipsoids at ', sigmaSelect, ' ', ellipsoidBox, ellipsoidLabel]),
    el('div', {}, [skeletonBox, skeletonLabel]),
    ...(data.truth ? [el('div', {}, [truthBox, truthLabel]), ...(data.truth.segments ? [el('div', {}, [truthEllBox, truthEllLabel])] : [])] : []),
    el('div', {}, [followBox, followLabel]),
  ]);
  const info = el('div', { id: 'frame-info', class: 'info' });
  const pickInfo = el('div', { id: 'pick-info', class: 'info' }, [el('em', { text: 'Click a joint to see its name and error.' })]);
  const key = el('div', { class: 'key' }, [
    el('p', {}, [el('b', { text: 'Key: ' }),
      `ellipsoids are the fitted Gaussians N(μ, RΛRᵀ) drawn at the chosen σ (2σ by default: for a uniform solid ` +
      'about its extent); grey: voxels; black: estimated skeleton; ' + (data.truth ? 'green: ground truth.' : 'no ground truth given.')]),
    el('ul', { class: 'segments' }, data.model.segments.map((s, i) => el('li', {}, [
      el('span', { class: 'swatch', style: `background:#${PALETTE[i % PALETTE.length].toString(16).padStart(6, '0')}` }), s.name]))),
  ]);
  side.append(options, info, pickInfo, key);

  let current = 0;
  const viewer = new Viewer(viewport, data, voxels, (p) => showPick(p));
  lap('viewer');
  // The camera views sit under the 3-D view; their IoU plot is a time chart of the plots.
  const cameraParent = el('div', { id: 'camera-views-slot' });
  app.appendChild(cameraParent);
  const plots = new Plots(app, data, (f) => setFrame(f));
  lap('plots');
  const cameras = data.cameras ? new CameraViews(cameraParent, data, plots) : null;

  function showPick(p) {
    pickInfo.textContent = '';
    if (p < 0) {
      pickInfo.appendChild(el('em', { text: 'Click a joint to see its name and error.' }));
      return;
    }
    const name = data.model.points[p];
    const P = data.model.points.length;
    const lines = [el('b', { text: name })];
    const e = data.estimate.pointArray, i = (current * P + p) * 3;
    lines.push(el('div', { text: `estimate (${e[i].toFixed(3)}, ${e[i + 1].toFixed(3)}, ${e[i + 2].toFixed(3)}) m` }));
    if (data.truth) {
      const t = data.truth.pointArray;
      if (Number.isFinite(t[i])) lines.push(el('div', { text: `truth (${t[i].toFixed(3)}, ${t[i + 1].toFixed(3)}, ${t[i + 2].toFixed(3)}) m` }));
    }
    if (data.evaluation) {
      const err = data.evaluation.perFrame.jointByPoint[current * P + p];
      lines.push(el('div', { id: 'pick-error', text: `error this frame: ${cm(err)}` }));
      const s = data.evaluation.per_joint[name];
      if (s) lines.push(el('div', { text: `over the sequence: mean ${cm(s.mean)}, RMS ${cm(s.rms)}, 95th ${cm(s.p95)}` }));
    }
    pickInfo.append(...lines);
  }

  function showInfo(f) {
    const fr = data.frames;
    const parts = [`Frame ${fr.number[f]} (${f + 1} of ${n})`];
    const meta = data.voxels.frames && data.voxels.frames[f];
    if (meta) parts.push(`${meta.total} voxels` + (meta.n !== meta.total ? `, ${meta.n} shown` + (meta.coarsening ? ` on a ${2 ** meta.coarsening}× coarser grid` : ' (surface)') : ''));
    else if (data.voxels.frames) parts.push('no frame file');
    if (fr.iterations[f] !== null) parts.push(`${fr.iterations[f]} iterations` + (fr.converged[f] === false ? ', not converged' : ''));
    if (fr.seconds[f] !== null) parts.push(`${(fr.seconds[f] * 1000).toFixed(1)} ms`);
    if (data.evaluation) {
      const err = data.evaluation.perFrame.joint[f];
      parts.push(Number.isFinite(err) ? `mean joint error ${cm(err)}` : 'not evaluated');
      if (flags.lost[f]) parts.push('LOST');
    }
    info.textContent = '';
    info.appendChild(el('div', { text: parts.join(' · ') }));
    if (fr.source[f]) info.appendChild(el('div', { class: 'source', text: fr.source[f] }));
    if (fr.empty[f]) info.appendChild(el('div', { class: 'warning', text: 'empty frame: the previous pose was carried forward' }));
    for (const w of fr.warnings[f]) info.appendChild(el('div', { class: 'warning', text: `warning: ${w}` }));
  }

  function setFrame(f) {
    current = Math.max(0, Math.min(n - 1, f | 0));
    slider.value = String(current);
    frameLabel.textContent = `frame ${data.frames.number[current]}`;
    viewer.setFrame(current);
    plots.setFrame(current);
    if (cameras) cameras.setFrame(current);
    showInfo(current);
    if (viewer.selected >= 0) showPick(viewer.selected);
    document.documentElement.dataset.frame = String(current);
  }

  slider.addEventListener('input', () => setFrame(Number(slider.value)));
  controls.querySelector('#step-back').addEventListener('click', () => setFrame(current - 1));
  controls.querySelector('#step-forward').addEventListener('click', () => setFrame(current + 1));
  timeline.addEventListener('click', (e) => {
    const rect = timeline.getBoundingClientRect();
    setFrame(Math.round(((e.clientX - rect.left) / rect.width) * (n - 1)));
  });
  let timer = null;
  const stop = () => { clearInterval(timer); timer = null; play.textContent = '▶ Play'; };
  play.addEventListener('click', () => {
    if (timer) return stop();
    play.textContent = '❚❚ Pause';
    timer = setInterval(() => setFrame(current + 1 >= n ? 0 : current + 1), 1000 / Number(speed.value));
  });
  speed.addEventListener('change', () => { if (timer) { stop(); play.click(); } });
  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== 'range') return;
    if (e.key === 'ArrowRight') setFrame(current + 1);
    else if (e.key === 'ArrowLeft') setFrame(current - 1);
    else if (e.key === ' ') { e.preventDefault(); play.click(); }
  });
  sigmaSelect.addEventListener('change', () => { viewer.sigma = Number(sigmaSelect.value); viewer.setFrame(current); });
  voxelSelect.addEventListener('change', () => { viewer.show.voxels = voxelSelect.value; viewer.setFrame(current); });
  ellipsoidBox.addEventListener('change', () => { viewer.show.ellipsoids = ellipsoidBox.checked; viewer.setFrame(current); });
  skeletonBox.addEventListener('change', () => { viewer.show.skeleton = skeletonBox.checked; viewer.setFrame(current); });
  truthBox.addEventListener('change', () => { viewer.show.truth = truthBox.checked; viewer.setFrame(current); });
  truthEllBox.addEventListener('change', () => { viewer.show.truthEllipsoids = truthEllBox.checked; viewer.setFrame(current); });
  followBox.addEventListener('change', () => { viewer.follow = followBox.checked; viewer.setFrame(current); });
  new ResizeObserver(() => drawTimeline(timeline, data, flags)).observe(timeline);

  drawTimeline(timeline, data, flags);
  setFrame(0);
  lap('first frame');

  // For tests and for the curious: the page's state from the console.
  window.kcgmmReport = {
    data, viewer, plots, cameras, timings,
    frameCount: n,
    get frame() { return current; },
    setFrame,
    chartCount: () => plots.charts.length,
    viewerPixels: () => viewer.pixelStats(),
    jointScreenPosition: (name) => viewer.screenPosition(data.model.points.indexOf(name)),
  };
  document.documentElement.dataset.kcgmmReady = 'true';
}

try {
  const t0 = performance.now();
  start();
  window.kcgmmReport.startMs = performance.now() - t0;
} catch (error) {
  console.error('kcgmm report:', error);
  const app = document.getElementById('app');
  if (app) app.prepend(Object.assign(document.createElement('p'), { className: 'error', textContent: `The report failed to start: ${error.message}` }));
  document.documentElement.dataset.kcgmmReady = 'error';
}
