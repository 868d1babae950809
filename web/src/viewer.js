// The 3-D viewer: voxels, the fitted Gaussians as ellipsoids, the skeleton and
// the ground truth of one frame at a time (three.js, OrbitControls).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export const PALETTE = [
  0xe6194b, 0x3cb44b, 0x4363d8, 0xf58231, 0x911eb4, 0x42d4f4, 0xf032e6, 0xbfef45,
  0xfabed4, 0x469990, 0xdcbeff, 0x9a6324, 0xfffac8, 0x800000, 0xaaffc3, 0x808000,
  0xffd8b1, 0x000075, 0xa9a9a9, 0x2f4f4f,
];

const UP = {
  x: [1, 0, 0], '+x': [1, 0, 0], '-x': [-1, 0, 0],
  y: [0, 1, 0], '+y': [0, 1, 0], '-y': [0, -1, 0],
  z: [0, 0, 1], '+z': [0, 0, 1], '-z': [0, 0, -1],
};

function finite3(a, i) {
  return Number.isFinite(a[i]) && Number.isFinite(a[i + 1]) && Number.isFinite(a[i + 2]);
}

export class Viewer {
  constructor(container, data, voxels, onPick) {
    this.data = data;
    this.voxels = voxels;
    this.onPick = onPick;
    this.frame = 0;
    this.K = data.model.segments.length;
    this.P = data.model.points.length;
    this.edges = data.model.edges;
    this.sigma = data.view.sigma || 2;
    this.show = { voxels: 'points', ellipsoids: true, skeleton: true, truth: true, truthEllipsoids: false };
    this.follow = false;
    this.selected = -1;

    const width = container.clientWidth || 800, height = container.clientHeight || 560;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.setSize(width, height);
    this.renderer.setClearColor(0xffffff, 1);
    container.appendChild(this.renderer.domElement);
    this.canvas = this.renderer.domElement;

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(35, width / height, 0.001, 1000);
    this.camera.up.fromArray(UP[data.view.up] || UP.z);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x606070, 1.6));
    const light = new THREE.DirectionalLight(0xffffff, 1.8);
    light.position.set(0.4, 0.6, 1);
    this.camera.add(light);
    this.scene.add(this.camera);

    this.extent = this.sequenceExtent();
    this.buildVoxels();
    this.buildEllipsoids();
    this.buildSkeletons();

    this.controls = new OrbitControls(this.camera, this.canvas);
    this.controls.addEventListener('change', () => this.render());
    this.frameCamera();

    this.raycaster = new THREE.Raycaster();
    this.pointer = new THREE.Vector2();
    let down = null;
    this.canvas.addEventListener('pointerdown', (e) => { down = [e.clientX, e.clientY]; });
    this.canvas.addEventListener('pointerup', (e) => {
      if (down && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 4) this.pick(e);
      down = null;
    });
    new ResizeObserver(() => this.resize(container)).observe(container);
  }

  // Bounding box of every estimated segment centre and joint over the sequence.
  sequenceExtent() {
    const box = new THREE.Box3();
    const v = new THREE.Vector3();
    const seg = this.data.estimate.segmentArray, pts = this.data.estimate.pointArray;
    for (let i = 0; i < seg.length; i += 7) if (finite3(seg, i)) box.expandByPoint(v.set(seg[i], seg[i + 1], seg[i + 2]));
    for (let i = 0; i < pts.length; i += 3) if (finite3(pts, i)) box.expandByPoint(v.set(pts[i], pts[i + 1], pts[i + 2]));
    // The size of one frame's body, for markers: the first frame's joint spread.
    const first = new THREE.Box3();
    for (let p = 0; p < this.P; p++) if (finite3(pts, 3 * p)) first.expandByPoint(v.set(pts[3 * p], pts[3 * p + 1], pts[3 * p + 2]));
    const bodySize = first.isEmpty() ? box.getSize(v).length() : first.getSize(new THREE.Vector3()).length();
    return { box, bodySize: bodySize || 1 };
  }

  buildVoxels() {
    const metas = this.data.voxels.frames || [];
    const capacity = Math.max(1, ...metas.map((m) => (m && m.n) || 0));
    this.voxelCapacity = capacity;
    const box = new THREE.BoxGeometry(1, 1, 1);
    this.voxelCubes = new THREE.InstancedMesh(box, new THREE.MeshLambertMaterial({ color: 0xb4b4b4 }), capacity);
    this.voxelCubes.count = 0;
    this.voxelCubes.frustumCulled = false;
    this.scene.add(this.voxelCubes);
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(capacity * 3), 3));
    geometry.setDrawRange(0, 0);
    // Points are one colour, so their order does not matter: they write no depth
    // and the ellipsoids, drawn after them, always show over the voxels.
    this.voxelPoints = new THREE.Points(geometry, new THREE.PointsMaterial({ color: 0xa8a8a8, size: 0.01, sizeAttenuation: true, depthWrite: false }));
    this.voxelPoints.frustumCulled = false;
    this.scene.add(this.voxelPoints);
  }

  buildEllipsoids() {
    const sphere = new THREE.SphereGeometry(1, 32, 16);
    this.ellipsoids = this.data.model.segments.map((s, i) => {
      const mesh = new THREE.Mesh(sphere, new THREE.MeshPhongMaterial({
        color: PALETTE[i % PALETTE.length], transparent: true, opacity: 0.7, shininess: 40,
      }));
      mesh.userData.segment = i;
      this.scene.add(mesh);
      return mesh;
    });
    const wire = new THREE.MeshBasicMaterial({ color: 0x1a9850, wireframe: true, transparent: true, opacity: 0.35 });
    this.truthEllipsoids = this.data.model.segments.map(() => {
      const mesh = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 8), wire);
      mesh.visible = false;
      this.scene.add(mesh);
      return mesh;
    });
  }

  buildSkeletons() {
    const radius = 0.009 * this.extent.bodySize;
    const ball = new THREE.SphereGeometry(radius, 16, 8);
    const make = (color, clickable) => {
      const lines = new THREE.LineSegments(
        new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(this.edges.length * 6), 3)),
        new THREE.LineBasicMaterial({ color, depthTest: false, transparent: true }));
      lines.renderOrder = 10;
      lines.frustumCulled = false;
      const joints = new THREE.InstancedMesh(ball, new THREE.MeshBasicMaterial({ color: 0xffffff, depthTest: false, transparent: true }), this.P);
      joints.renderOrder = 11;
      joints.frustumCulled = false;
      for (let p = 0; p < this.P; p++) joints.setColorAt(p, new THREE.Color(color));
      joints.userData.clickable = clickable;
      this.scene.add(lines, joints);
      return { lines, joints, color: new THREE.Color(color) };
    };
    this.skeleton = make(0x202020, true);
    this.truthSkeleton = make(0x00a050, false);
  }

  frameCamera() {
    const center = this.extent.box.getCenter(new THREE.Vector3());
    const up = this.camera.up.clone();
    // A front-left view from a little above: the up axis with a horizontal offset.
    const side = Math.abs(up.z) > 0.5 ? new THREE.Vector3(0.55, -1, 0) : new THREE.Vector3(0.55, 0, 1);
    const direction = side.normalize().addScaledVector(up, 0.35).normalize();
    // The nearest distance at which every estimated joint and segment centre
    // of the sequence (at most ~20 000 of them, evenly picked), padded by a
    // sphere for the ellipsoids and voxels beyond them, is in view with a 6 %
    // margin at the view's aspect: a tall body and a compact hand both fill it.
    const forward = direction.clone().negate();
    const right = new THREE.Vector3().crossVectors(forward, up).normalize();
    const screenUp = new THREE.Vector3().crossVectors(right, forward);
    const tanV = 0.94 * Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2));
    const tanH = tanV * (this.camera.aspect || 1);
    const pad = 0.08 * this.extent.bodySize;
    let distance = 1e-3;
    const v = new THREE.Vector3();
    const fit = (array, step) => {
      const n = array.length / step, stride = Math.max(1, Math.floor(n / 10000));
      for (let k = 0; k < n; k += stride) {
        const i = k * step;
        if (!finite3(array, i)) continue;
        v.set(array[i], array[i + 1], array[i + 2]).sub(center);
        const toward = v.dot(direction) + pad;
        distance = Math.max(distance, toward + (Math.abs(v.dot(screenUp)) + pad) / tanV,
          toward + (Math.abs(v.dot(right)) + pad) / tanH);
      }
    };
    fit(this.data.estimate.pointArray, 3);
    fit(this.data.estimate.segmentArray, 7);
    this.camera.position.copy(center).addScaledVector(direction, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 100;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(center);
    this.controls.update();
  }

  resize(container) {
    const width = container.clientWidth, height = container.clientHeight;
    if (!width || !height) return;
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.renderer.setSize(width, height);
    this.render();
  }

  setFrame(f) {
    this.frame = f;
    this.updateVoxels(f);
    this.updateEllipsoids(f);
    this.updateSkeleton(this.skeleton, this.data.estimate, f, this.show.skeleton);
    if (this.data.truth) this.updateSkeleton(this.truthSkeleton, this.data.truth, f, this.show.truth);
    else this.truthSkeleton.lines.visible = this.truthSkeleton.joints.visible = false;
    if (this.follow) this.followRoot(f);
    this.render();
  }

  updateVoxels(f) {
    const v = this.show.voxels !== 'off' ? this.voxels.get(f) : null;
    this.voxelInfo = v;
    const n = v ? v.count : 0;
    const cubes = this.show.voxels === 'cubes';
    this.voxelCubes.visible = cubes && n > 0;
    this.voxelPoints.visible = !cubes && n > 0;
    if (!n) return;
    if (cubes) {
      const m = this.voxelCubes.instanceMatrix.array;
      const s = v.cell * 0.94;
      for (let i = 0; i < n; i++) {
        const o = 16 * i;
        m.fill(0, o, o + 16);
        m[o] = s; m[o + 5] = s; m[o + 10] = s; m[o + 15] = 1;
        m[o + 12] = v.positions[3 * i]; m[o + 13] = v.positions[3 * i + 1]; m[o + 14] = v.positions[3 * i + 2];
      }
      this.voxelCubes.count = n;
      this.voxelCubes.instanceMatrix.needsUpdate = true;
    } else {
      const attribute = this.voxelPoints.geometry.getAttribute('position');
      attribute.array.set(v.positions.subarray(0, 3 * n));
      attribute.needsUpdate = true;
      this.voxelPoints.geometry.setDrawRange(0, n);
      // three's attenuated point size is size · (viewport height / 2) / depth:
      // one cell on screen is that over tan(fov / 2).
      this.voxelPoints.material.size = (v.cell * 0.9) / Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2));
    }
  }

  updateEllipsoids(f) {
    const k = this.sigma;
    const place = (meshes, array, visible) => {
      for (let s = 0; s < this.K; s++) {
        const mesh = meshes[s];
        const i = (f * this.K + s) * 7;
        if (!array || !visible || !finite3(array, i)) {
          mesh.visible = false;
          continue;
        }
        const sigma = this.data.model.segments[s].sigma;
        mesh.visible = true;
        mesh.position.set(array[i], array[i + 1], array[i + 2]);
        mesh.quaternion.set(array[i + 3], array[i + 4], array[i + 5], array[i + 6]);
        mesh.scale.set(k * sigma[0], k * sigma[1], k * sigma[2]);
      }
    };
    place(this.ellipsoids, this.data.estimate.segmentArray, this.show.ellipsoids);
    place(this.truthEllipsoids, this.data.truth && this.data.truth.segmentArray, this.show.truthEllipsoids);
  }

  // Node positions: the points of frame f, then the segment centres (a missing
  // centre, e.g. truth with joints only, is the mean of its segment's points).
  nodes(source, f) {
    const P = this.P, K = this.K;
    const out = new Float32Array((P + K) * 3).fill(NaN);
    out.set(source.pointArray.subarray(f * P * 3, (f + 1) * P * 3));
    const seg = source.segmentArray;
    for (let s = 0; s < K; s++) {
      const i = (f * K + s) * 7;
      if (seg && finite3(seg, i)) out.set([seg[i], seg[i + 1], seg[i + 2]], 3 * (P + s));
    }
    for (let s = 0; s < K; s++) {
      const c = 3 * (P + s);
      if (Number.isFinite(out[c])) continue;
      let sum = [0, 0, 0], n = 0;
      for (const [a, b] of this.edges) {
        if (a !== P + s || !Number.isFinite(out[3 * b])) continue;
        for (let d = 0; d < 3; d++) sum[d] += out[3 * b + d];
        n++;
      }
      if (n) for (let d = 0; d < 3; d++) out[c + d] = sum[d] / n;
    }
    return out;
  }

  updateSkeleton(skeleton, source, f, visible) {
    skeleton.lines.visible = skeleton.joints.visible = visible;
    if (!visible) return;
    const nodes = this.nodes(source, f);
    const positions = skeleton.lines.geometry.getAttribute('position');
    const a = positions.array;
    let e = 0;
    for (const [from, to] of this.edges) {
      if (!finite3(nodes, 3 * from) || !finite3(nodes, 3 * to)) continue;
      a.set(nodes.subarray(3 * from, 3 * from + 3), 6 * e);
      a.set(nodes.subarray(3 * to, 3 * to + 3), 6 * e + 3);
      e++;
    }
    skeleton.lines.geometry.setDrawRange(0, 2 * e);
    positions.needsUpdate = true;
    const m = new THREE.Matrix4();
    const hidden = new THREE.Matrix4().makeScale(0, 0, 0);
    for (let p = 0; p < this.P; p++) {
      if (finite3(nodes, 3 * p)) m.makeTranslation(nodes[3 * p], nodes[3 * p + 1], nodes[3 * p + 2]);
      skeleton.joints.setMatrixAt(p, finite3(nodes, 3 * p) ? m : hidden);
      const selected = skeleton === this.skeleton && p === this.selected;
      skeleton.joints.setColorAt(p, selected ? new THREE.Color(0xffd400) : skeleton.color);
    }
    skeleton.joints.instanceMatrix.needsUpdate = true;
    skeleton.joints.instanceColor.needsUpdate = true;
    skeleton.joints.computeBoundingSphere();
  }

  followRoot(f) {
    const pts = this.data.estimate.pointArray;
    const center = new THREE.Vector3(), v = new THREE.Vector3();
    let n = 0;
    for (let p = 0; p < this.P; p++) {
      const i = (f * this.P + p) * 3;
      if (finite3(pts, i)) { center.add(v.set(pts[i], pts[i + 1], pts[i + 2])); n++; }
    }
    if (!n) return;
    center.divideScalar(n);
    const offset = this.camera.position.clone().sub(this.controls.target);
    this.controls.target.copy(center);
    this.camera.position.copy(center).add(offset);
    this.controls.update();
  }

  pick(event) {
    const rect = this.canvas.getBoundingClientRect();
    this.pointer.set(((event.clientX - rect.left) / rect.width) * 2 - 1, -((event.clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(this.pointer, this.camera);
    const hits = this.skeleton.joints.visible ? this.raycaster.intersectObject(this.skeleton.joints, false) : [];
    this.selected = hits.length ? hits[0].instanceId : -1;
    this.setFrame(this.frame);
    this.onPick(this.selected);
  }

  // The screen position (CSS pixels in the canvas) of point p in the current frame, or null.
  screenPosition(p) {
    const pts = this.data.estimate.pointArray, i = (this.frame * this.P + p) * 3;
    if (!finite3(pts, i)) return null;
    const v = new THREE.Vector3(pts[i], pts[i + 1], pts[i + 2]).project(this.camera);
    const rect = this.canvas.getBoundingClientRect();
    return { x: ((v.x + 1) / 2) * rect.width, y: ((1 - v.y) / 2) * rect.height };
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }

  // For tests: how many pixels differ from the background, and a checksum.
  pixelStats() {
    this.render();
    const gl = this.renderer.getContext();
    const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
    const pixels = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
    let drawn = 0, hash = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      if (pixels[i] < 250 || pixels[i + 1] < 250 || pixels[i + 2] < 250) drawn++;
      hash = (hash * 31 + pixels[i] + 7 * pixels[i + 1] + 13 * pixels[i + 2]) >>> 0;
    }
    return { width: w, height: h, drawn, hash };
  }
}
