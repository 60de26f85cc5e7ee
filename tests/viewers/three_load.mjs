#!/usr/bin/env node
// Loads a .glb with three.js's GLTFLoader (npm three) in headless Debian Chromium, checks one bone
// per skin joint (same nodes, same order, same names), plays the first animation and checks that
// the CPU-skinned vertex positions (SkinnedMesh.getVertexPosition) change between animation times;
// renders each pose with WebGL too. Prints one JSON line; exit 0 pass, 1 fail, 2 harness error, 77 skip.
//
// usage: node three_load.mjs FILE.glb [--shots DIR] [--frames N] [--clip NAME] [--min-move METRES] [--size PIXELS]
//   --shots DIR      save the rendered poses as DIR/<file>_three_<i>.png
//   --frames N       animation times sampled over one clip duration (default 5, at least 2)
//   --clip NAME      animation clip to play (default: the first)
//   --min-move M     largest vertex displacement that counts as moving, metres (default 0.001)
//   --size P         canvas width and height in pixels (default 480)

import { mkdir, writeFile } from "node:fs/promises";
import path from "node:path";

import {
  browserSkipReason,
  finish,
  harnessError,
  inputProblem,
  kExitFail,
  kExitPass,
  kViewersDir,
  launchBrowser,
  openPage,
  parseArgs,
  skip,
  startServer,
  startWatchdog,
  timeoutSeconds,
} from "./lib/harness.mjs";
import { changedFraction, decodePng, imageStats } from "./lib/png.mjs";

const kCheck = "three_load";

// Page with an import map for three and its addons; defines window.stationLoad / stationPose.
function pageHtml(size) {
  return `<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>station three.js check</title><link rel="icon" href="data:,">
<style>html, body { margin: 0; padding: 0; background: #ffffff; } canvas { display: block; }</style>
<script type="importmap">{ "imports": {
  "three": "/node_modules/three/build/three.module.js",
  "three/addons/": "/node_modules/three/examples/jsm/" } }</script>
</head><body><canvas id="canvas" width="${size}" height="${size}"></canvas>
<script type="module">
import * as THREE from "three";
import { GLTFLoader } from "three/addons/loaders/GLTFLoader.js";

let state = null;

function nodeIndexOf(associations, object) {
  for (let o = object; o; o = o.parent) {
    const mapping = associations.get(o);
    if (mapping && mapping.nodes !== undefined) return mapping.nodes;
  }
  return undefined;
}

function skinnedPositions(meshes) {
  const out = [];
  const v = new THREE.Vector3();
  for (const mesh of meshes) {
    mesh.skeleton.update();
    const count = mesh.geometry.attributes.position.count;
    for (let i = 0; i < count; ++i) {
      mesh.getVertexPosition(i, v);
      v.applyMatrix4(mesh.matrixWorld);
      out.push(v.x, v.y, v.z);
    }
  }
  return out;
}

window.stationLoad = async (url, clipName, size) => {
  const gltf = await new GLTFLoader().loadAsync(url);
  const json = gltf.parser.json;
  const associations = gltf.parser.associations;
  const scene = gltf.scene;
  const meshes = [];
  scene.traverse((o) => { if (o.isSkinnedMesh) meshes.push(o); });
  const skins = (json.skins ?? []).map((skin, skinIndex) => {
    const expected = skin.joints;
    const users = meshes.filter((m) => json.nodes[nodeIndexOf(associations, m)]?.skin === skinIndex);
    const bones = users.length ? users[0].skeleton.bones : [];
    const boneNodes = bones.map((b) => associations.get(b)?.nodes);
    return {
      skin: skinIndex,
      joints: expected.length,
      skinnedMeshes: users.length,
      bones: bones.length,
      sameNodes: bones.length === expected.length && boneNodes.every((n, i) => n === expected[i]),
      jointNames: expected.map((j) => json.nodes[j]?.name ?? null),
      boneNames: bones.map((b) => b.name),
    };
  });
  const clips = gltf.animations.map((clip) => ({ name: clip.name, duration: clip.duration, tracks: clip.tracks.length }));
  const clip = clipName ? gltf.animations.find((c) => c.name === clipName) : gltf.animations[0];
  const boneNames = new Set(meshes.flatMap((m) => m.skeleton.bones.map((b) => b.name)));
  const animatedBones = clip
    ? [...new Set(clip.tracks.map((t) => THREE.PropertyBinding.parseTrackName(t.name).nodeName))].filter((n) => boneNames.has(n)).length
    : 0;

  const mixer = new THREE.AnimationMixer(scene);
  if (clip) mixer.clipAction(clip).play();
  mixer.setTime(0);
  scene.updateMatrixWorld(true);
  const rest = skinnedPositions(meshes);
  const box = new THREE.Box3();
  for (let i = 0; i < rest.length; i += 3) box.expandByPoint(new THREE.Vector3(rest[i], rest[i + 1], rest[i + 2]));

  const renderer = new THREE.WebGLRenderer({ canvas: document.getElementById("canvas"), antialias: false, preserveDrawingBuffer: true });
  renderer.setSize(size, size, false);
  renderer.setClearColor(0xffffff, 1);
  const world = new THREE.Scene();
  world.add(new THREE.HemisphereLight(0xffffff, 0x444444, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(1, 2, 3);
  world.add(sun);
  world.add(scene);
  // Front view: the H-Anim visitor faces +Z, so the camera sits on +Z looking back at the body.
  const centre = box.getCenter(new THREE.Vector3());
  const extent = box.getSize(new THREE.Vector3());
  const radius = Math.max(extent.x, extent.y, extent.z, 1e-3);
  const camera = new THREE.PerspectiveCamera(35, 1, radius / 100, radius * 100);
  camera.position.set(centre.x, centre.y, centre.z + radius * 2.2);
  camera.lookAt(centre);
  state = { mixer, scene, meshes, rest, renderer, world, camera };
  return {
    skinnedMeshes: meshes.length,
    vertices: rest.length / 3,
    skins,
    clips,
    clipPlayed: clip ? clip.name : null,
    clipDuration: clip ? clip.duration : 0,
    animatedBones,
    bounds: { min: box.min.toArray(), max: box.max.toArray() },
  };
};

window.stationPose = (time) => {
  const { mixer, scene, meshes, rest, renderer, world, camera } = state;
  mixer.setTime(time);
  scene.updateMatrixWorld(true);
  const positions = skinnedPositions(meshes);
  let nonFinite = 0;
  let maxDisplacement = 0;
  for (let i = 0; i < positions.length; i += 3) {
    const dx = positions[i] - rest[i], dy = positions[i + 1] - rest[i + 1], dz = positions[i + 2] - rest[i + 2];
    if (![positions[i], positions[i + 1], positions[i + 2]].every(Number.isFinite)) ++nonFinite;
    else maxDisplacement = Math.max(maxDisplacement, Math.hypot(dx, dy, dz));
  }
  renderer.render(world, camera);
  return { time, nonFinite, maxDisplacement };
};
window.stationReady = true;
</script></body></html>`;
}

async function main() {
  let args;
  try {
    args = parseArgs(process.argv.slice(2), { shots: "value", frames: "value", clip: "value", "min-move": "value", size: "value" });
  } catch (error) {
    return harnessError(kCheck, error);
  }
  const [file] = args.positional;
  if (!file) return harnessError(kCheck, "usage: node three_load.mjs FILE.glb [--shots DIR]");
  startWatchdog(kCheck, timeoutSeconds(120));
  const problem = await inputProblem(file);
  if (problem) return harnessError(kCheck, problem, { file });
  const skipReason = await browserSkipReason();
  if (skipReason) return skip(kCheck, skipReason);

  const frames = Math.max(2, Number(args.options.frames ?? 5));
  const minMove = Number(args.options["min-move"] ?? 0.001);
  const size = Number(args.options.size ?? 480);
  const absolute = path.resolve(file);
  const modelUrl = `/model/${encodeURIComponent(path.basename(absolute))}`;
  const server = await startServer({
    routes: { [decodeURIComponent(modelUrl)]: absolute, "/node_modules/": path.join(kViewersDir, "node_modules") },
    pages: { "/index.html": pageHtml(size) },
  });
  const browser = await launchBrowser();
  const { page, log } = await openPage(browser, { width: size, height: size });
  await page.goto(`${server.origin}/index.html`, { waitUntil: "load", timeout: 30000 });
  const result = { check: kCheck, file: absolute, ok: false };
  try {
    await page.waitForFunction(() => window.stationReady === true, { timeout: 20000 });
  } catch {
    Object.assign(result, { reasons: ["three.js page did not start"], consoleErrors: log.errors, failedRequests: log.failedRequests });
    return finish(result, kExitFail);
  }
  let info;
  try {
    info = await page.evaluate(
      (url, clip, s) => window.stationLoad(url, clip, s).catch((e) => ({ loadError: String(e?.message ?? e) })),
      modelUrl,
      args.options.clip ?? null,
      size,
    );
  } catch (error) {
    info = { loadError: String(error?.message ?? error) };
  }
  if (info.loadError) {
    Object.assign(result, { reasons: [`GLTFLoader could not load the file: ${info.loadError}`], consoleErrors: log.errors });
    return finish(result, kExitFail);
  }

  const canvas = await page.$("canvas");
  const stem = path.basename(absolute).replace(/\.[^.]+$/, "");
  if (args.options.shots) await mkdir(args.options.shots, { recursive: true });
  const poses = [];
  const images = [];
  const shotFiles = [];
  for (let i = 0; i < frames; ++i) {
    const time = (info.clipDuration * i) / frames;
    poses.push(await page.evaluate((t) => window.stationPose(t), time));
    const png = Buffer.from(await canvas.screenshot({ type: "png" }));
    images.push(decodePng(png));
    if (args.options.shots) {
      const out = path.join(args.options.shots, `${stem}_three_${i}.png`);
      await writeFile(out, png);
      shotFiles.push(out);
    }
  }
  const maxDisplacement = Math.max(...poses.map((p) => p.maxDisplacement));
  const nonFinite = Math.max(...poses.map((p) => p.nonFinite));
  let maxChange = 0;
  for (let i = 1; i < images.length; ++i) maxChange = Math.max(maxChange, changedFraction(images[0], images[i]));
  const frameStats = images.map((image) => imageStats(image));
  const emptyFrames = frameStats.filter((s) => s.foregroundFraction < 0.001).length;

  const reasons = [];
  if (!info.skinnedMeshes) reasons.push("no SkinnedMesh in the scene (the glb has no skinned mesh)");
  if (!info.skins.length) reasons.push("the glb has no skin");
  for (const skin of info.skins) {
    if (!skin.skinnedMeshes) reasons.push(`skin ${skin.skin} is used by no mesh`);
    else if (!skin.sameNodes) reasons.push(`skin ${skin.skin}: ${skin.joints} joints but three.js built ${skin.bones} bones that are not the same nodes in the same order`);
  }
  if (!info.clips.length) reasons.push("the glb has no animation");
  else if (!info.clipPlayed) reasons.push(`no animation clip named ${args.options.clip}`);
  else if (!(info.clipDuration > 0)) reasons.push(`animation ${info.clipPlayed} has zero duration`);
  if (info.clipPlayed && !info.animatedBones) reasons.push(`animation ${info.clipPlayed} drives no bone of any skeleton`);
  if (nonFinite) reasons.push(`${nonFinite} skinned vertices are not finite`);
  if (maxDisplacement < minMove) reasons.push(`skin did not move: largest vertex displacement ${maxDisplacement.toExponential(3)} m (need ${minMove} m)`);
  if (emptyFrames) reasons.push(`${emptyFrames} rendered frame(s) are one flat colour`);
  if (log.errors.length) reasons.push(`${log.errors.length} console error(s)`);
  if (log.failedRequests.length) reasons.push(`${log.failedRequests.length} failed request(s)`);
  if (log.blocked.length) reasons.push(`${log.blocked.length} request(s) to the network were blocked`);

  const boneCount = info.skins.reduce((n, s) => n + s.bones, 0);
  Object.assign(result, {
    ok: reasons.length === 0,
    reasons,
    threeRevision: await page.evaluate(() => import("three").then((t) => t.REVISION)),
    boneCount,
    jointNames: info.skins.flatMap((s) => s.jointNames),
    boneNames: info.skins.flatMap((s) => s.boneNames),
    animationCount: info.clips.length,
    skinMoved: maxDisplacement >= minMove,
    maxDisplacementMetres: Number(maxDisplacement.toPrecision(6)),
    renderedChangedFraction: Number(maxChange.toFixed(5)),
    ...info,
    poses,
    frames: frameStats,
    consoleErrors: log.errors,
    consoleWarnings: log.warnings.slice(0, 20),
    failedRequests: log.failedRequests,
    blockedRequests: log.blocked,
    shots: shotFiles,
  });
  return finish(result, result.ok ? kExitPass : kExitFail);
}

main().catch((error) => harnessError(kCheck, error));
