// The report's plots (Chart.js): error over time (fig. 7–8), histograms
// (fig. 4), per-joint and per-segment statistics (fig. 5–6), and tracking
// diagnostics over time. Units: cm and degrees.
import {
  Chart, LineController, LineElement, PointElement, BarController, BarElement, LinearScale,
  CategoryScale, Legend, Tooltip, Title, Filler,
} from 'chart.js';

Chart.register(LineController, LineElement, PointElement, BarController, BarElement, LinearScale, CategoryScale,
  Legend, Tooltip, Title, Filler);
Chart.defaults.animation = false;
Chart.defaults.font.family = 'system-ui, sans-serif';
Chart.defaults.maintainAspectRatio = false;

const COLORS = {
  joint: '#1f77b4', relative: '#ff7f0e', center: '#2ca02c', angle: '#9467bd',
  mean: '#1f77b4', rms: '#ff7f0e', median: '#2ca02c', mode: '#d62728', p95: '#9467bd',
  lost: 'rgba(214, 39, 40, 0.14)', warning: 'rgba(255, 160, 0, 0.9)', cursor: '#111',
};
const STATS = [['mean', 'Mean abs.'], ['rms', 'RMS'], ['median', 'Median'], ['mode', 'Mode'], ['p95', '95th']];

// Draws the current frame as a vertical line and the lost frames as bands.
const framePlugin = {
  id: 'kcgmmFrames',
  beforeDatasetsDraw(chart, _args, options) {
    const { ctx, chartArea, scales } = chart;
    if (!options.lost || !options.lost.length) return;
    const x = scales.x;
    ctx.save();
    ctx.fillStyle = COLORS.lost;
    for (const [a, b] of options.lost) {
      const left = x.getPixelForValue(a - 0.5), right = x.getPixelForValue(b + 0.5);
      ctx.fillRect(left, chartArea.top, Math.max(1, right - left), chartArea.bottom - chartArea.top);
    }
    ctx.restore();
  },
  afterDatasetsDraw(chart) {
    // The current frame is kept on the chart itself: draw() does not re-resolve options.
    if (chart.$kcgmmFrame === undefined || chart.$kcgmmFrame === null) return;
    const { ctx, chartArea, scales } = chart;
    const px = scales.x.getPixelForValue(chart.$kcgmmFrame);
    if (px < chartArea.left || px > chartArea.right) return;
    ctx.save();
    ctx.strokeStyle = COLORS.cursor;
    ctx.lineWidth = 1;
    ctx.setLineDash([4, 3]);
    ctx.beginPath();
    ctx.moveTo(px, chartArea.top);
    ctx.lineTo(px, chartArea.bottom);
    ctx.stroke();
    ctx.restore();
  },
};
Chart.register(framePlugin);

function ranges(indices, numbers) {
  const out = [];
  for (const f of indices) {
    const n = numbers[f];
    if (out.length && out[out.length - 1][1] === numbers[f - 1] && f > 0) out[out.length - 1][1] = n;
    else out.push([n, n]);
  }
  return out;
}

function section(parent, id, title, description) {
  const s = document.createElement('section');
  s.id = id;
  s.className = 'plots';
  const h = document.createElement('h2');
  h.textContent = title;
  s.appendChild(h);
  if (description) {
    const p = document.createElement('p');
    p.className = 'note';
    p.textContent = description;
    s.appendChild(p);
  }
  parent.appendChild(s);
  return s;
}

function canvasBox(parent, cls = 'plot') {
  const box = document.createElement('div');
  box.className = cls;
  const canvas = document.createElement('canvas');
  box.appendChild(canvas);
  parent.appendChild(box);
  return canvas;
}

function series(numbers, values, scale) {
  const out = new Array(numbers.length);
  for (let f = 0; f < numbers.length; f++) {
    const v = values[f];
    out[f] = { x: numbers[f], y: Number.isFinite(v) ? v * scale : null };
  }
  return out;
}

function axis(title, extra = {}) {
  return { type: 'linear', title: { display: true, text: title }, ...extra };
}

export class Plots {
  constructor(parent, data, onFrame) {
    this.data = data;
    this.onFrame = onFrame;
    this.timeCharts = [];
    this.charts = [];
    const numbers = data.frames.number;
    const lost = data.evaluation ? ranges(data.evaluation.lost, numbers) : [];
    this.timeOptions = { lost };
    if (data.evaluation) {
      this.errorOverTime(parent, numbers);
      this.histograms(parent);
      this.perComponent(parent);
    }
    this.diagnostics(parent, numbers);
  }

  timeChart(canvas, config) {
    config.options = config.options || {};
    config.options.parsing = false;
    config.options.normalized = true;
    config.options.interaction = { mode: 'nearest', axis: 'x', intersect: false };
    config.options.plugins = { ...(config.options.plugins || {}), kcgmmFrames: { ...this.timeOptions } };
    config.options.onClick = (event, _elements, chart) => {
      const value = chart.scales.x.getValueForPixel(event.x);
      this.onFrame(this.nearestIndex(value));
    };
    const chart = new Chart(canvas, config);
    this.timeCharts.push(chart);
    this.charts.push(chart);
    return chart;
  }

  nearestIndex(frameNumber) {
    const numbers = this.data.frames.number;
    let lo = 0, hi = numbers.length - 1;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (numbers[mid] < frameNumber) lo = mid + 1;
      else hi = mid;
    }
    if (lo > 0 && Math.abs(numbers[lo - 1] - frameNumber) < Math.abs(numbers[lo] - frameNumber)) lo--;
    return lo;
  }

  errorOverTime(parent, numbers) {
    const ev = this.data.evaluation, pf = ev.perFrame;
    const s = section(parent, 'plot-error-time', 'Error over time',
      'Mean error per frame against ground truth (as the paper\'s fig. 7–8). Red bands: lost frames ' +
      `(mean joint error above ${(ev.lost_threshold * 100).toFixed(1)} cm). Click to show a frame.`);
    const datasets = [{
      label: 'Joint position error, absolute (cm)', data: series(numbers, pf.joint, 100), borderColor: COLORS.joint,
      yAxisID: 'y', pointRadius: 0, borderWidth: 1.5, spanGaps: false,
    }];
    if (ev.relative) datasets.push({
      label: `Joint position error rel. to ${ev.relative_to} (cm)`, data: series(numbers, pf.relative, 100),
      borderColor: COLORS.relative, yAxisID: 'y', pointRadius: 0, borderWidth: 1.5,
    });
    if (ev.center) datasets.push({
      label: 'Segment centre error (cm)', data: series(numbers, pf.center, 100), borderColor: COLORS.center,
      yAxisID: 'y', pointRadius: 0, borderWidth: 1.5,
    });
    // The lost threshold (15 cm by default) would flatten errors of a few
    // millimetres (the hand) to the axis: when it is far above every plotted
    // error it starts hidden (off the scale; a click on its legend shows it).
    let largest = 0;
    for (const values of [pf.joint, ev.relative ? pf.relative : null, ev.center ? pf.center : null])
      if (values) for (const v of values) if (Number.isFinite(v) && v > largest) largest = v;
    const offScale = ev.lost_threshold > 3 * largest;
    datasets.push({
      label: `Lost threshold (${(ev.lost_threshold * 100).toFixed(1)} cm${offScale ? ', off the scale: click to show' : ''})`,
      data: [{ x: numbers[0], y: ev.lost_threshold * 100 }, { x: numbers[numbers.length - 1], y: ev.lost_threshold * 100 }],
      borderColor: '#d62728', borderDash: [6, 4], borderWidth: 1, pointRadius: 0, yAxisID: 'y', hidden: offScale,
    });
    const scales = { x: axis('Frame'), y: axis('Error (cm)', { min: 0, position: 'left' }) };
    if (ev.angle) {
      datasets.push({
        label: 'Segment angle error (°, right axis)', data: series(numbers, pf.angle, 1), borderColor: COLORS.angle,
        yAxisID: 'y2', pointRadius: 0, borderWidth: 1.5,
      });
      scales.y2 = axis('Angle error (°)', { min: 0, position: 'right', grid: { drawOnChartArea: false } });
    }
    this.timeChart(canvasBox(s, 'plot wide'), {
      type: 'line', data: { datasets },
      options: { scales, plugins: { title: { display: true, text: 'Mean error per frame' } } },
    });
  }

  histograms(parent) {
    const ev = this.data.evaluation, h = ev.histograms;
    const s = section(parent, 'plot-histograms', 'Error histograms',
      'Every joint (or segment) of every evaluated frame (as the paper\'s fig. 4). The bins are those of the ' +
      'mode statistic, so the tallest bin is centred on the mode; vertical lines: mean, median, 95th percentile.');
    const grid = document.createElement('div');
    grid.className = 'plot-grid';
    s.appendChild(grid);
    const items = [
      ['joint', 'Joint position error', ev.joint, 100],
      ['relative', `Joint position error rel. to ${ev.relative_to}`, ev.relative, 100],
      ['center', 'Segment centre error', ev.center, 100],
      ['angle', 'Segment angle error', ev.angle, 1],
    ];
    for (const [key, title, stats, scale] of items) {
      const hist = h[key];
      if (!hist || !stats) continue;
      const width = hist.width || 1e-9;
      const bars = hist.counts.map((c, k) => ({ x: hist.min + (k + 0.5) * width, y: c }));
      const top = Math.max(...hist.counts);
      const marker = (label, value, color, dash) => ({
        type: 'line', label: `${label} ${(value * scale).toFixed(2)} ${hist.unit}`,
        data: [{ x: value * scale, y: 0 }, { x: value * scale, y: top * 1.05 }],
        borderColor: color, borderDash: dash, borderWidth: 2, pointRadius: 0,
      });
      const canvas = canvasBox(grid);
      canvas.dataset.histogram = key;
      this.charts.push(new Chart(canvas, {
        type: 'bar',
        data: {
          datasets: [
            { type: 'bar', label: `Count (bin ${width.toFixed(3)} ${hist.unit})`, data: bars, backgroundColor: 'rgba(31,119,180,0.65)',
              barPercentage: 1, categoryPercentage: 1, grouped: false },
            marker('Mean', stats.mean, COLORS.mean, [6, 3]),
            marker('Median', stats.median, COLORS.median, [2, 2]),
            marker('Mode', stats.mode, COLORS.mode, []),
            marker('95th', stats.p95, COLORS.p95, [8, 3, 2, 3]),
          ],
        },
        options: {
          parsing: true,
          scales: {
            // From 0 (errors are ≥ 0) to a round tick past the last bin.
            x: axis(`${title} (${hist.unit})`, { min: Math.min(0, hist.min), suggestedMax: hist.min + hist.counts.length * width, offset: false }),
            y: axis('Count', { min: 0 }),
          },
          plugins: { title: { display: true, text: title } },
        },
      }));
    }
  }

  statsBars(canvas, title, unit, names, statsOf, scale) {
    const datasets = STATS.map(([key, label]) => ({
      label, backgroundColor: COLORS[key], data: names.map((n) => {
        const s = statsOf(n);
        return s ? s[key] * scale : null;
      }),
    }));
    this.charts.push(new Chart(canvas, {
      type: 'bar',
      data: { labels: names, datasets },
      options: {
        scales: {
          x: { type: 'category', ticks: { autoSkip: false, maxRotation: 60, minRotation: 40 } },
          y: axis(unit, { min: 0 }),
        },
        plugins: { title: { display: true, text: title } },
      },
    }));
  }

  perComponent(parent) {
    const ev = this.data.evaluation;
    const s = section(parent, 'plot-per-joint', 'Per joint and per segment',
      'Mean absolute, RMS, median, mode and 95th percentile over the evaluated frames, overall and by ' +
      'joint (as the paper\'s fig. 6) and by segment (fig. 5).');
    const joints = ['overall', ...Object.keys(ev.per_joint)];
    this.statsBars(canvasBox(s, 'plot wide'), 'Joint position error by joint', 'Error (cm)', joints,
      (n) => (n === 'overall' ? ev.joint : ev.per_joint[n]), 100);
    const segments = Object.keys(ev.per_segment);
    if (segments.length && ev.center) {
      const names = ['overall', ...segments];
      this.statsBars(canvasBox(s, 'plot wide'), 'Segment centre error by segment', 'Error (cm)', names,
        (n) => (n === 'overall' ? ev.center : ev.per_segment[n].center), 100);
      this.statsBars(canvasBox(s, 'plot wide'), 'Segment angle error by segment', 'Error (°)', names,
        (n) => (n === 'overall' ? ev.angle : ev.per_segment[n].angle), 1);
    }
  }

  diagnostics(parent, numbers) {
    const fr = this.data.frames;
    const has = (key) => fr[key].some((v) => v !== null);
    if (!has('iterations') && !has('seconds') && !has('objective') && !has('points')) return;
    const s = section(parent, 'plot-diagnostics', 'Tracking diagnostics',
      'What the tracker recorded for each frame: EM iterations, time, objective (penalised log-likelihood, eq. 6/8) ' +
      'and the number of voxels it fitted. Orange points: frames with warnings. Click to show a frame.');
    const grid = document.createElement('div');
    grid.className = 'plot-grid';
    s.appendChild(grid);
    const line = (key, scale) => fr[key].map((v, f) => ({ x: numbers[f], y: v === null ? null : v * scale }));
    const warned = [];
    fr.warnings.forEach((w, f) => { if (w.length && fr.iterations[f] !== null) warned.push({ x: numbers[f], y: fr.iterations[f] }); });
    if (has('iterations') || has('seconds')) {
      const datasets = [];
      if (has('iterations')) datasets.push({ label: 'EM iterations', data: line('iterations', 1), borderColor: '#1f77b4', yAxisID: 'y', pointRadius: 0, borderWidth: 1 });
      if (warned.length) datasets.push({ label: 'Frames with warnings', data: warned, type: 'line', showLine: false, pointRadius: 3, backgroundColor: COLORS.warning, borderColor: COLORS.warning, yAxisID: 'y' });
      if (has('seconds')) datasets.push({ label: 'Time per frame (ms, right axis)', data: line('seconds', 1000), borderColor: '#ff7f0e', yAxisID: 'y2', pointRadius: 0, borderWidth: 1 });
      this.timeChart(canvasBox(grid), {
        type: 'line', data: { datasets },
        options: {
          scales: { x: axis('Frame'), y: axis('Iterations', { min: 0 }), y2: axis('Time (ms)', { min: 0, position: 'right', grid: { drawOnChartArea: false } }) },
          plugins: { title: { display: true, text: 'EM iterations and time per frame' } },
        },
      });
    }
    if (has('objective') || has('points')) {
      const datasets = [];
      if (has('objective')) datasets.push({ label: 'Objective F (eq. 6/8)', data: line('objective', 1), borderColor: '#2ca02c', yAxisID: 'y', pointRadius: 0, borderWidth: 1 });
      if (has('points')) datasets.push({ label: 'Voxels fitted (right axis)', data: line('points', 1), borderColor: '#8c564b', yAxisID: 'y2', pointRadius: 0, borderWidth: 1 });
      this.timeChart(canvasBox(grid), {
        type: 'line', data: { datasets },
        options: {
          scales: { x: axis('Frame'), y: axis('Objective'), y2: axis('Voxels', { min: 0, position: 'right', grid: { drawOnChartArea: false } }) },
          plugins: { title: { display: true, text: 'Objective and voxel count per frame' } },
        },
      });
    }
  }

  setFrame(f) {
    const n = this.data.frames.number[f];
    for (const chart of this.timeCharts) {
      chart.$kcgmmFrame = n;
      chart.draw();
    }
  }
}
