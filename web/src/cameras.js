// The report's camera views: each camera's picture with the model drawn over
// it (embedded JPEG, every N-th frame: the nearest pictured frame at or before
// the slider's is shown) and the IoU of the projected model with the
// silhouette per camera and frame, as a plot that follows the slider.
const CAMERA_COLORS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2', '#17becf'];

function el(tag, attributes = {}, text = '') {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attributes)) {
    if (k === 'class') e.className = v;
    else e.setAttribute(k, v);
  }
  if (text) e.textContent = text;
  return e;
}

export class CameraViews {
  constructor(parent, data, plots) {
    this.data = data;
    const cams = data.cameras;
    this.names = cams.names;
    this.iou = cams.iou;
    this.records = cams.pictures.records;  // record indices with a picture, ascending
    this.section = el('section', { id: 'camera-views', class: 'plots' });
    this.section.appendChild(el('h2', {}, 'Camera views'));
    const every = this.records.length > 1 ? this.records[1] - this.records[0] : 1;
    this.section.appendChild(el('p', { class: 'note' },
      'Each camera\'s frame with the fitted model drawn over it (outlines: the segments\' 2σ ellipsoids projected; ' +
      'dark lines: the skeleton; blue tint: the silhouette). Pictures are embedded for ' +
      `${this.records.length} of ${data.frames.count} frames (every ${every}); the slider shows the nearest ` +
      'pictured frame at or before its own. IoU: |model ∩ silhouette| / |model ∪ silhouette| over the pixels, ' +
      'as kcgmm render --cameras; near 0 means the model has left the subject.'));
    const grid = el('div', { class: 'camera-grid' });
    this.section.appendChild(grid);
    this.tiles = this.names.map((name, c) => {
      const figure = el('figure', { class: 'camera-view', 'data-camera': name });
      const img = el('img', { alt: `camera ${name}`, width: String(cams.pictures.width[c] || ''), height: String(cams.pictures.height || '') });
      const caption = el('figcaption');
      figure.append(img, caption);
      grid.appendChild(figure);
      return { img, caption, shown: -1 };
    });
    parent.appendChild(this.section);
    if (this.iou) this.iouPlot(plots);
  }

  iouPlot(plots) {
    const numbers = this.data.frames.number;
    const box = el('div', { class: 'plot', id: 'plot-camera-iou' });
    const canvas = document.createElement('canvas');
    box.appendChild(canvas);
    this.section.appendChild(box);
    const datasets = this.names.map((name, c) => ({
      label: name, borderColor: CAMERA_COLORS[c % CAMERA_COLORS.length], backgroundColor: CAMERA_COLORS[c % CAMERA_COLORS.length], pointRadius: 0, borderWidth: 1.5,
      data: this.iou[c].map((v, f) => ({ x: numbers[f], y: v === null ? null : v })),
    }));
    this.chart = plots.timeChart(canvas, {
      type: 'line', data: { datasets },
      options: {
        scales: { x: { type: 'linear', title: { display: true, text: 'Frame' } },
          y: { type: 'linear', min: 0, max: 1, title: { display: true, text: 'IoU' } } },
        plugins: { title: { display: true, text: 'IoU of the projected model with the silhouette, per camera' } },
      },
    });
  }

  // The pictured record at or before record f (the first picture before any).
  pictureIndex(f) {
    let lo = 0, hi = this.records.length - 1, best = 0;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      if (this.records[mid] <= f) { best = mid; lo = mid + 1; } else hi = mid - 1;
    }
    return best;
  }

  setFrame(f) {
    if (!this.records.length) return;
    const k = this.pictureIndex(f);
    const r = this.records[k];
    const cams = this.data.cameras;
    this.tiles.forEach((tile, c) => {
      if (tile.shown !== k) {
        tile.img.src = `data:${cams.pictures.format};base64,${cams.pictures.data[c][k]}`;
        tile.shown = k;
      }
      const v = this.iou ? this.iou[c][r] : null;
      tile.caption.textContent = `${this.names[c]} · frame ${this.data.frames.number[r]}` +
        (v === null ? '' : ` · IoU ${v.toFixed(3)}`);
    });
    this.section.dataset.pictureFrame = String(this.data.frames.number[r]);
  }
}
