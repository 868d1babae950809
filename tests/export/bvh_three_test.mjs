// kcgmm export --to bvh, read by a standard BVH reader: three.js's BVHLoader
// (examples/jsm/loaders/BVHLoader.js, three from tests/export/package-lock.json,
// installed by `npm ci` into the build tree). For each model it checks the
// joint names, the frame count, and that three's own forward kinematics (the
// AnimationMixer driving the Bones, then their world matrices) puts every
// model joint and site where the poses file has it, within 1 mm; for the body
// also with Mixamo's and Unity's bone names (the T-pose rig).
//
//   node bvh_three_test.mjs --kcgmm BIN --fixture BIN --modules NODE_MODULES --work DIR [MODEL...]
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { makeFail, parseArgs } from './cli.mjs';

const fail = makeFail('bvh_three_test');
const args = parseArgs(fail, ['hand', 'body', 'arm']);

const loaderPath = join(args.modules, 'three/examples/jsm/loaders/BVHLoader.js');
const threePath = join(args.modules, 'three/build/three.module.js');
if (!existsSync(loaderPath) || !existsSync(threePath))
  fail(`three.js is not installed in ${args.modules} (expected ${loaderPath}); ` +
       'the export_node_modules test runs `npm ci` there from tests/export/package-lock.json (needs npm and the registry or its cache)');
const THREE = await import(pathToFileURL(threePath).href);
const { BVHLoader } = await import(pathToFileURL(loaderPath).href);

const TOLERANCE = 1e-3;  // m
let failures = 0;
function check(ok, message) {
  if (!ok) {
    console.error(`bvh_three_test: FAIL: ${message}`);
    ++failures;
  }
}

for (const name of args.models) {
  const dir = join(args.work, name);
  mkdirSync(dir, { recursive: true });
  execFileSync(args.fixture, [name, '12', '5', dir], { stdio: 'inherit' });
  const info = JSON.parse(readFileSync(join(dir, 'model.json'), 'utf8'));
  const poses = readFileSync(join(dir, 'poses.jsonl'), 'utf8').split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l));
  const bvhPath = join(dir, `${name}.bvh`);
  execFileSync(args.kcgmm, ['export', '--poses', join(dir, 'poses.jsonl'), '--to', 'bvh', '--out', bvhPath, '--force', '--quiet'],
               { stdio: 'inherit' });

  // Warnings from the loader (console.error/warn on malformed input) fail the test.
  const complaints = [];
  const [error, warn] = [console.error, console.warn];
  console.error = console.warn = (...m) => complaints.push(m.join(' '));
  const { skeleton, clip } = new BVHLoader().parse(readFileSync(bvhPath, 'utf8'));
  [console.error, console.warn] = [error, warn];
  check(complaints.length === 0, `${name}: BVHLoader complained: ${complaints.join('; ')}`);

  const bones = skeleton.bones;
  const joints = bones.filter((b) => b.name !== 'ENDSITE');
  const endSites = bones.filter((b) => b.name === 'ENDSITE');
  check(bones[0].name === info.root, `${name}: root bone '${bones[0].name}', expected the root segment '${info.root}'`);
  const got = joints.slice(1).map((b) => b.name).sort();
  const want = [...info.joints].sort();
  check(JSON.stringify(got) === JSON.stringify(want), `${name}: joint names ${got} differ from the model's ${want}`);
  check(endSites.length >= info.sites.length, `${name}: ${endSites.length} End Sites for ${info.sites.length} sites`);
  check(poses.length === info.frames, `${name}: poses file has ${poses.length} frames, expected ${info.frames}`);
  for (const track of clip.tracks)
    check(track.times.length === info.frames, `${name}: track ${track.name} has ${track.times.length} keys, expected ${info.frames}`);
  check(clip.tracks.length === 2 * joints.length, `${name}: ${clip.tracks.length} tracks for ${joints.length} joints`);

  const mixer = new THREE.AnimationMixer(bones[0]);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce, 1);
  action.clampWhenFinished = true;
  action.play();
  const frameTime = clip.tracks[0].times.length > 1 ? clip.tracks[0].times[1] - clip.tracks[0].times[0] : 0;
  const p = new THREE.Vector3();
  // BVH Y-up → kcgmm Z-up: (x, y, z) → (x, −z, y).
  const world = (bone) => { bone.getWorldPosition(p); return [p.x, -p.z, p.y]; };
  const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
  let worst = 0;
  for (let f = 0; f < info.frames; ++f) {
    mixer.setTime(f * frameTime);
    bones[0].updateMatrixWorld(true);
    const truth = poses[f].joints;
    const rootCenter = poses[f].segments[info.root].center;
    const e0 = distance(world(bones[0]), rootCenter);
    worst = Math.max(worst, e0);
    check(e0 < TOLERANCE, `${name} frame ${f}: root at ${world(bones[0])}, root segment centre ${rootCenter}`);
    for (const bone of joints.slice(1)) {
      const e = distance(world(bone), truth[bone.name]);
      worst = Math.max(worst, e);
      check(e < TOLERANCE, `${name} frame ${f}: joint ${bone.name} is ${(e * 1000).toFixed(3)} mm from the poses file`);
    }
    for (const site of info.sites) {
      const e = Math.min(...endSites.map((b) => distance(world(b), truth[site])));
      worst = Math.max(worst, e);
      check(e < TOLERANCE, `${name} frame ${f}: no End Site within 1 mm of site ${site} (nearest ${(e * 1000).toFixed(3)} mm)`);
    }
  }
  console.log(`bvh_three_test: ${name}: ${joints.length} joints, ${endSites.length} End Sites, ${info.frames} frames; ` +
              `largest joint/site distance to the poses file ${worst.toExponential(2)} m (three r${THREE.REVISION}, node ${process.version})`);
}
// The humanoid rigs on the body (--bone-names mixamo|unity, T-pose rest): three's
// forward kinematics puts every rig bone on the model joint or site at its head.
const RIG = [  // [Mixamo, Unity, the model's point]
  ['Hips', 'Hips', 'pelvis'], ['Neck', 'Neck', 'neck'],
  ['LeftArm', 'LeftUpperArm', 'left_shoulder'], ['LeftForeArm', 'LeftLowerArm', 'left_elbow'],
  ['LeftHand', 'LeftHand', 'left_wrist'], ['RightArm', 'RightUpperArm', 'right_shoulder'],
  ['RightForeArm', 'RightLowerArm', 'right_elbow'], ['RightHand', 'RightHand', 'right_wrist'],
  ['LeftUpLeg', 'LeftUpperLeg', 'left_hip'], ['LeftLeg', 'LeftLowerLeg', 'left_knee'],
  ['LeftFoot', 'LeftFoot', 'left_ankle'], ['RightUpLeg', 'RightUpperLeg', 'right_hip'],
  ['RightLeg', 'RightLowerLeg', 'right_knee'], ['RightFoot', 'RightFoot', 'right_ankle'],
];
if (args.models.includes('body')) {
  const dir = join(args.work, 'body');
  const poses = readFileSync(join(dir, 'poses.jsonl'), 'utf8').split('\n').filter((l) => l.trim()).map((l) => JSON.parse(l));
  for (const [rig, column] of [['mixamo', 0], ['unity', 1]]) {
    const bvhPath = join(dir, `body-${rig}.bvh`);
    execFileSync(args.kcgmm, ['export', '--poses', join(dir, 'poses.jsonl'), '--to', 'bvh', '--bone-names', rig,
                              '--out', bvhPath, '--force', '--quiet'], { stdio: 'inherit' });
    const { skeleton, clip } = new BVHLoader().parse(readFileSync(bvhPath, 'utf8'));
    const prefix = rig === 'mixamo' ? 'mixamorig:' : '';
    check(skeleton.bones[0].name === `${prefix}Hips`, `body ${rig}: root bone '${skeleton.bones[0].name}'`);
    // three's PropertyBinding reserves ':' and cannot bind the BVHLoader's tracks
    // ("mixamorig:Hips.position") of "mixamorig:..." bones: rename bones and
    // tracks as GLTFLoader does with node names (sanitizeNodeName drops the ':').
    const sanitize = THREE.PropertyBinding.sanitizeNodeName;
    for (const b of skeleton.bones) b.name = sanitize(b.name);
    for (const t of clip.tracks) t.name = t.name.replace(/^(.*)(\.position|\.quaternion)$/, (_, n, p) => sanitize(n) + p);
    const byName = new Map(skeleton.bones.map((b) => [b.name, b]));
    for (const bone of ['Spine', 'Head']) check(byName.has(sanitize(prefix + bone)), `body ${rig}: no bone ${prefix}${bone}`);
    const mixer = new THREE.AnimationMixer(skeleton.bones[0]);
    const action = mixer.clipAction(clip);
    action.setLoop(THREE.LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    const frameTime = clip.tracks[0].times[1] - clip.tracks[0].times[0];
    const p = new THREE.Vector3();
    let worst = 0;
    for (let f = 0; f < poses.length; ++f) {
      mixer.setTime(f * frameTime);
      skeleton.bones[0].updateMatrixWorld(true);
      for (const entry of RIG) {
        const bone = byName.get(sanitize(prefix + entry[column]));
        if (!bone) { check(false, `body ${rig}: no bone ${prefix}${entry[column]}`); continue; }
        bone.getWorldPosition(p);
        const e = Math.hypot(p.x - poses[f].joints[entry[2]][0], -p.z - poses[f].joints[entry[2]][1], p.y - poses[f].joints[entry[2]][2]);
        worst = Math.max(worst, e);
        check(e < TOLERANCE, `body ${rig} frame ${f}: ${bone.name} is ${(e * 1000).toFixed(3)} mm from ${entry[2]}`);
      }
    }
    console.log(`bvh_three_test: body --bone-names ${rig}: ${RIG.length} rig bones, ${poses.length} frames; ` +
                `largest distance to the poses file ${worst.toExponential(2)} m`);
  }
}
if (failures) fail(`${failures} check(s) failed`);
console.log('bvh_three_test: OK');
