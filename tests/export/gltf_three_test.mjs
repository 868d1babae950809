// kcgmm export --to gltf, read by a standard glTF reader: three.js's GLTFLoader
// (examples/jsm/loaders/GLTFLoader.js, three from tests/export/package-lock.json,
// installed by `npm ci` into the build tree), both .glb and .gltf. For each
// model it checks the node names, the animation's tracks and key counts, and
// that three's AnimationMixer, playing the animation, puts every segment node
// at its segment's centre and every skeleton node at its joint or site, frame
// by frame, within 1 mm; and the body's Mixamo and Unity rigs.
//
//   node gltf_three_test.mjs --kcgmm BIN --fixture BIN --modules NODE_MODULES --work DIR [MODEL...]
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { makeFail, parseArgs } from './cli.mjs';

const fail = makeFail('gltf_three_test');
const args = parseArgs(fail, ['hand', 'arm']);

const loaderPath = join(args.modules, 'three/examples/jsm/loaders/GLTFLoader.js');
const threePath = join(args.modules, 'three/build/three.module.js');
if (!existsSync(loaderPath) || !existsSync(threePath))
  fail(`three.js is not installed in ${args.modules} (expected ${loaderPath}); ` +
       'the export_node_modules test runs `npm ci` there from tests/export/package-lock.json (needs npm and the registry or its cache)');
// Shim: three's FileLoader (used for the .gltf's embedded data: URI buffer)
// reports progress with the browser's ProgressEvent, which Node lacks.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
  constructor(type, init = {}) {
    super(type);
    Object.assign(this, init);
  }
};
const THREE = await import(pathToFileURL(threePath).href);
const { GLTFLoader } = await import(pathToFileURL(loaderPath).href);

const TOLERANCE = 1e-3;  // m
let failures = 0;
function check(ok, message) {
  if (!ok) {
    console.error(`gltf_three_test: FAIL: ${message}`);
    ++failures;
  }
}

function load(path) {
  const bytes = readFileSync(path);
  const data = path.endsWith('.glb') ? bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength)
                                     : bytes.toString('utf8');
  return new Promise((resolve, reject) => new GLTFLoader().parse(data, '', resolve, reject));
}

for (const name of args.models) {
  const dir = join(args.work, name);
  mkdirSync(dir, { recursive: true });
  execFileSync(args.fixture, [name, '12', '9', dir], { stdio: 'inherit' });
  const info = JSON.parse(readFileSync(join(dir, 'model.json'), 'utf8'));
  const poses = readFileSync(join(dir, 'poses.jsonl'), 'utf8').split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l));
  for (const file of [`${name}.glb`, `${name}.gltf`]) {
    const label = `${name} (${file})`;
    const out = join(dir, file);
    execFileSync(args.kcgmm, ['export', '--poses', join(dir, 'poses.jsonl'), '--to', 'gltf', '--out', out, '--force', '--fps', '30',
                              '--quiet'], { stdio: 'inherit' });
    let gltf;
    try {
      gltf = await load(out);
    } catch (e) {
      check(false, `${label}: GLTFLoader failed: ${e}`);
      continue;
    }
    const scene = gltf.scene;
    const node = (n) => scene.getObjectByName(n);
    const wanted = [...info.segments.map((s) => `segment-${s}`), ...info.segments.map((s) => `ellipsoid-${s}`),
                    `joint-${info.root}`, ...info.joints.map((j) => `joint-${j}`), ...info.sites.map((s) => `site-${s}`)];
    for (const n of wanted) check(node(n) !== undefined, `${label}: no node '${n}'`);
    check(gltf.animations.length === 1, `${label}: ${gltf.animations.length} animations, expected 1`);
    if (gltf.animations.length !== 1) continue;
    const clip = gltf.animations[0];
    const S = info.segments.length, J = info.joints.length;
    check(clip.tracks.length === 2 * S + 2 + J, `${label}: ${clip.tracks.length} tracks, expected ${2 * S + 2 + J}`);
    for (const track of clip.tracks)
      check(track.times.length === info.frames, `${label}: track ${track.name} has ${track.times.length} keys`);

    const mixer = new THREE.AnimationMixer(scene);
    const action = mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    const p = new THREE.Vector3();
    // glTF Y-up → kcgmm Z-up: (x, y, z) → (x, −z, y).
    const world = (object) => { object.getWorldPosition(p); return [p.x, -p.z, p.y]; };
    const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    let worst = 0;
    const near = (object, truth, what) => {
      const e = distance(world(object), truth);
      worst = Math.max(worst, e);
      check(e < TOLERANCE, `${label}: ${what} is ${(e * 1000).toFixed(3)} mm from the poses file`);
    };
    for (let f = 0; f < info.frames; ++f) {
      mixer.setTime(f / 30);
      scene.updateMatrixWorld(true);
      for (const s of info.segments) near(node(`segment-${s}`), poses[f].segments[s].center, `frame ${f} segment ${s}`);
      for (const j of info.joints) near(node(`joint-${j}`), poses[f].joints[j], `frame ${f} joint ${j}`);
      for (const s of info.sites) near(node(`site-${s}`), poses[f].joints[s], `frame ${f} site ${s}`);
    }
    console.log(`gltf_three_test: ${label}: ${clip.tracks.length} tracks, ${info.frames} frames; largest distance ` +
                `to the poses file ${worst.toExponential(2)} m (three r${THREE.REVISION}, node ${process.version})`);
  }
}
// The body's humanoid rigs (--bone-names unity|mixamo, T-pose rest, one skin):
// GLTFLoader makes the skin's joints Bones, named as the rig (the ':' of
// "mixamorig:" dropped, as GLTFLoader sanitizes node names), and the animation
// puts each on its model joint or site.
const RIG = [  // [Mixamo, Unity, the model's point]
  ['Hips', 'Hips', 'pelvis'], ['Neck', 'Neck', 'neck'],
  ['LeftArm', 'LeftUpperArm', 'left_shoulder'], ['LeftForeArm', 'LeftLowerArm', 'left_elbow'],
  ['LeftHand', 'LeftHand', 'left_wrist'], ['RightArm', 'RightUpperArm', 'right_shoulder'],
  ['RightForeArm', 'RightLowerArm', 'right_elbow'], ['RightHand', 'RightHand', 'right_wrist'],
  ['LeftUpLeg', 'LeftUpperLeg', 'left_hip'], ['LeftLeg', 'LeftLowerLeg', 'left_knee'],
  ['LeftFoot', 'LeftFoot', 'left_ankle'], ['RightUpLeg', 'RightUpperLeg', 'right_hip'],
  ['RightLeg', 'RightLowerLeg', 'right_knee'], ['RightFoot', 'RightFoot', 'right_ankle'],
];
{
  const dir = join(args.work, 'body-rig');
  mkdirSync(dir, { recursive: true });
  execFileSync(args.fixture, ['body', '12', '9', dir], { stdio: 'inherit' });
  const poses = readFileSync(join(dir, 'poses.jsonl'), 'utf8').split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l));
  for (const [rig, column] of [['mixamo', 0], ['unity', 1]]) {
    const out = join(dir, `body-${rig}.glb`);
    execFileSync(args.kcgmm, ['export', '--poses', join(dir, 'poses.jsonl'), '--to', 'gltf', '--bone-names', rig, '--out', out,
                              '--force', '--fps', '30', '--quiet'], { stdio: 'inherit' });
    const gltf = await load(out);
    const scene = gltf.scene;
    const prefix = rig === 'mixamo' ? 'mixamorig' : '';
    const mixer = new THREE.AnimationMixer(scene);
    const action = mixer.clipAction(gltf.animations[0]);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    const p = new THREE.Vector3();
    let worst = 0;
    for (const entry of RIG) {
      const bone = scene.getObjectByName(prefix + entry[column]);
      check(bone !== undefined && bone.isBone, `body ${rig}: no Bone '${prefix + entry[column]}'`);
    }
    for (const n of ['Spine', 'Head']) check(scene.getObjectByName(prefix + n)?.isBone, `body ${rig}: no Bone '${prefix + n}'`);
    for (let f = 0; f < poses.length; ++f) {
      mixer.setTime(f / 30);
      scene.updateMatrixWorld(true);
      for (const entry of RIG) {
        const bone = scene.getObjectByName(prefix + entry[column]);
        if (!bone) continue;
        bone.getWorldPosition(p);
        const t = poses[f].joints[entry[2]];
        const e = Math.hypot(p.x - t[0], -p.z - t[1], p.y - t[2]);
        worst = Math.max(worst, e);
        check(e < TOLERANCE, `body ${rig} frame ${f}: ${bone.name} is ${(e * 1000).toFixed(3)} mm from ${entry[2]}`);
      }
    }
    console.log(`gltf_three_test: body --bone-names ${rig}: ${RIG.length} rig bones, ${poses.length} frames; ` +
                `largest distance to the poses file ${worst.toExponential(2)} m`);
  }
}
if (failures) fail(`${failures} check(s) failed`);
console.log('gltf_three_test: OK');
