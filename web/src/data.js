// The report's embedded data (written by src/report/report.cpp):
//   #kcgmm-data   JSON: model, per-frame diagnostics, poses as base64 float32,
//                 evaluation (statistics, per-frame errors, histograms);
//   #kcgmm-voxels text: one line per frame, the frame's shown voxels as
//                 base64(zlib(delta-varint(sorted linear grid indices))).
import { unzlibSync } from 'fflate';

function bytesOf(base64) {
  const text = atob(base64);
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  return bytes;
}

// base64 little-endian float32 → Float32Array (NaN: missing).
export function float32(base64) {
  if (base64 === null || base64 === undefined) return null;
  const bytes = bytesOf(base64);
  return new Float32Array(bytes.buffer, 0, bytes.length / 4);
}

export function readData(document) {
  const data = JSON.parse(document.getElementById('kcgmm-data').textContent);
  const voxelText = document.getElementById('kcgmm-voxels').textContent;
  // The element's text starts with a newline; then one line per frame.
  const lines = voxelText.split('\n').slice(1, data.frames.count + 1);
  data.voxelLines = lines;
  data.estimate.segmentArray = float32(data.estimate.segments);
  data.estimate.pointArray = float32(data.estimate.points);
  if (data.truth) {
    data.truth.segmentArray = float32(data.truth.segments);
    data.truth.pointArray = float32(data.truth.points);
  }
  if (data.evaluation) {
    const pf = data.evaluation.per_frame;
    data.evaluation.perFrame = {
      joint: float32(pf.joint),
      relative: float32(pf.relative),
      center: float32(pf.center),
      angle: float32(pf.angle),
      jointByPoint: float32(pf.joint_by_point),
    };
  }
  return data;
}

// Voxel centres of frame f as a Float32Array (x, y, z, ...), with the cell edge;
// decoded on first use, a few hundred frames kept.
export class VoxelFrames {
  constructor(data) {
    this.lines = data.voxelLines;
    this.meta = data.voxels.frames || [];
    this.cache = new Map();
    this.capacity = 256;
  }

  get(f) {
    const meta = this.meta[f];
    const line = this.lines[f];
    if (!meta || !line) return null;
    if (this.cache.has(f)) {
      const hit = this.cache.get(f);
      this.cache.delete(f);
      this.cache.set(f, hit);
      return hit;
    }
    const bytes = unzlibSync(bytesOf(line));
    const [, ny, nz] = meta.dims;
    const [ox, oy, oz] = meta.origin;
    const cell = meta.cell;
    const positions = new Float32Array(meta.n * 3);
    let previous = 0, value = 0, scale = 1, n = 0;
    for (let i = 0; i < bytes.length; i++) {
      const b = bytes[i];
      value += (b & 0x7f) * scale;
      if (b & 0x80) {
        scale *= 128;
        continue;
      }
      previous += value;
      value = 0;
      scale = 1;
      // previous = (i·ny + j)·nz + k, exact: below 2^53 by construction.
      const k = previous % nz;
      const rest = (previous - k) / nz;
      const j = rest % ny;
      const iCell = (rest - j) / ny;
      if (n < meta.n) {
        positions[3 * n] = ox + cell * iCell;
        positions[3 * n + 1] = oy + cell * j;
        positions[3 * n + 2] = oz + cell * k;
      }
      n++;
    }
    if (n !== meta.n) console.warn(`frame ${f}: ${n} voxels decoded, ${meta.n} expected`);
    const frame = { positions, count: Math.min(n, meta.n), cell, total: meta.total, coarsening: meta.coarsening };
    this.cache.set(f, frame);
    if (this.cache.size > this.capacity) this.cache.delete(this.cache.keys().next().value);
    return frame;
  }
}
