// three.js's BVHLoader, a reader that owes nothing to ours, on a BVH that posefilesink wrote.
//
//   node check-bvh.mjs NPM_PREFIX FILE.bvh [FILE.ndjson]
//
// Fails when three.js reports any problem, when the skeleton is not our 27 joints, or when a
// value is not a finite number. Given the NDJSON that a second posefilesink wrote from the same
// buffers (default camera, unit m), it also checks that the BVH has one frame per line and that
// the skeleton three.js poses from frame k puts every joint where line k's joints are
// (position_mm, camera frame), taken to the world frame of the default camera.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [prefix, bvhPath, ndjsonPath] = process.argv.slice(2);
if (!prefix || !bvhPath) {
  console.error('usage: node check-bvh.mjs NPM_PREFIX FILE.bvh [FILE.ndjson]');
  process.exit(2);
}

function fail(message) {
  process.stderr.write(`check-bvh: ${bvhPath}: ${message}\n`);
  process.exit(1);
}

// three.js reports malformed input with console.error / console.warn and goes on: count those.
const reported = [];
for (const level of ['error', 'warn']) console[level] = (...args) => reported.push(args.join(' '));

const threeDir = path.join(prefix, 'node_modules', 'three');
const THREE = await import(pathToFileURL(path.join(threeDir, 'build', 'three.module.js')).href);
const { BVHLoader } = await import(
  pathToFileURL(path.join(threeDir, 'examples', 'jsm', 'loaders', 'BVHLoader.js')).href);

let result;
try {
  result = new BVHLoader().parse(readFileSync(bvhPath, 'utf8'));
} catch (e) {
  fail(`three.js cannot read it: ${e.message}`);
}
if (reported.length) fail(`three.js says: ${reported.join('; ')}`);

const { skeleton, clip } = result;
const bones = skeleton.bones.filter((b) => b.name !== 'ENDSITE');
if (bones.length !== 27 || new Set(bones.map((b) => b.name)).size !== 27)
  fail(`${bones.length} joints: ${bones.map((b) => b.name).join(' ')}`);
if (bones[0].name !== 'Hips') fail(`the root is ${bones[0].name}`);

const track = (name, kind) => {
  const t = clip.tracks.find((x) => x.name === `${name}.${kind}`);
  if (!t) fail(`no ${kind} track for ${name}`);
  return t;
};
const frames = track('Hips', 'position').times.length;
if (frames < 1) fail('no frames');
for (const bone of bones) {
  for (const kind of ['position', 'quaternion']) {
    const t = track(bone.name, kind);
    if (t.times.length !== frames) fail(`${t.name}: ${t.times.length} keys for ${frames} frames`);
    if (!t.values.every(Number.isFinite)) fail(`${t.name}: a value is not a number`);
  }
}
const frameTime = frames > 1 ? track('Hips', 'position').times[1] : 0;

// Poses the skeleton as frame k of the clip, the way an AnimationMixer would set it.
function pose(k) {
  for (const bone of bones) {
    const p = track(bone.name, 'position').values;
    const q = track(bone.name, 'quaternion').values;
    bone.position.set(p[3 * k], p[3 * k + 1], p[3 * k + 2]);
    bone.quaternion.set(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
  }
  bones[0].updateMatrixWorld(true);
}

let summary = `${frames} frames of ${bones.length} joints, ${(1 / frameTime || 0).toFixed(3)} fps`;
if (ndjsonPath) {
  const lines = readFileSync(ndjsonPath, 'utf8').split('\n').filter((l) => l.length);
  if (lines.length !== frames) fail(`${frames} frames for ${lines.length} NDJSON lines`);
  // The default camera (libcore/render/camera.h): 1200 mm up, 3500 mm away, tilted 2° down.
  const tilt = (2 * Math.PI) / 180;
  const [s, c] = [Math.sin(tilt), Math.cos(tilt)];
  const toWorld = ([x, y, z]) => [x, 1200 - c * y - s * z, 3500 + s * y - c * z];
  let worst = 0;
  const position = new THREE.Vector3();
  lines.forEach((line, k) => {
    const joints = JSON.parse(line).joints;
    pose(k);
    for (const bone of bones) {
      const expected = toWorld(joints[bone.name].position_mm).map((v) => v / 1000);
      position.setFromMatrixPosition(bone.matrixWorld);
      worst = Math.max(worst, position.distanceTo(new THREE.Vector3(...expected)));
    }
  });
  if (!(worst < 5e-5)) fail(`a joint is ${(worst * 1000).toFixed(4)} mm from the NDJSON's`);
  summary += `; every joint within ${(worst * 1000).toFixed(4)} mm of the NDJSON's`;
}
console.log(`check-bvh: ${path.basename(bvhPath)}: three.js ${THREE.REVISION}: ${summary}`);
