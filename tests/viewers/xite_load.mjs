#!/usr/bin/env node
// Loads an .x3d or .wrl humanoid in X_ITE (npm x_ite 15) in headless Debian Chromium, lets its
// animation run, takes screenshots at several times and reports whether the rendered skin moved
// and whether the console had errors. Prints one JSON line; exit 0 pass, 1 fail, 2 harness error, 77 skip.
//
// usage: node xite_load.mjs FILE.(x3d|wrl) [JOINT] [--shots DIR] [--frames N] [--window SECONDS]
//                          [--min-change FRACTION] [--size PIXELS] [--warmup SECONDS] [--view-all]
//   JOINT          DEF name or H-Anim name of a joint the animation drives: its rotation is read
//                  back through X_ITE's scene access at every frame and must change.
//   --shots DIR    save the screenshots as DIR/<file>_xite_<i>.png
//   --frames N     screenshots taken while the animation runs (default 5, at least 2)
//   --window S     seconds between the first and the last screenshot (default 2.0)
//   --min-change F fraction of pixels that must change between some two frames (default 0.002)
//   --size P       canvas width and height in pixels (default 480)
//   --warmup S     longest wait for the first non-empty frame, seconds (default 15)
//   --view-all     frame the whole scene (for files without a Viewpoint)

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
  sleep,
  startServer,
  startWatchdog,
  timeoutSeconds,
} from "./lib/harness.mjs";
import { changedFraction, decodePng, imageStats } from "./lib/png.mjs";

const kCheck = "xite_load";

// Page that hosts one X3D canvas; x_ite.min.js loads x_ite.css and its components itself.
function pageHtml(size) {
  return `<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>station X_ITE check</title><link rel="icon" href="data:,">
<script src="/node_modules/x_ite/dist/x_ite.min.js"></script>
<style>html, body { margin: 0; padding: 0; background: #ffffff; }
x3d-canvas { display: block; width: ${size}px; height: ${size}px; }</style>
</head><body><x3d-canvas id="canvas" splashScreen="false" notifications="false" contextMenu="false" timings="false"></x3d-canvas></body></html>`;
}

// Runs in the page: loads the scene, finds humanoids, joints and time sensors through scene access.
async function loadScene(url, jointName, viewAll) {
  const browser = X3D.getBrowser(document.getElementById("canvas"));
  try {
    await browser.loadURL(new X3D.MFString(url));
  } catch (error) {
    return { loaded: false, loadError: String(error?.message ?? error) };
  }
  const scene = browser.currentScene;
  const seen = new Set();
  const counts = {};
  const humanoids = [];
  const jointsByName = new Map();
  let visits = 0;
  const nodeTypes = new Set([X3D.X3DConstants.SFNode, X3D.X3DConstants.MFNode]);
  const visit = (node) => {
    if (!node || visits > 50000) return;
    const identity = node.getValue ? node.getValue() : node;
    if (seen.has(identity)) return;
    seen.add(identity);
    ++visits;
    const type = node.getNodeTypeName();
    counts[type] = (counts[type] ?? 0) + 1;
    if (type === "HAnimHumanoid" || type === "Humanoid") {
      const skinCoord = type === "HAnimHumanoid" ? node.skinCoord : null;
      humanoids.push({
        type,
        name: node.name,
        joints: node.joints?.length ?? 0,
        skinPoints: skinCoord?.point?.length ?? 0,
      });
    }
    if (type === "HAnimJoint" || type === "Joint") {
      if (node.name) jointsByName.set(node.name, node);
    }
    for (const field of node.getFieldDefinitions()) {
      if (!nodeTypes.has(field.dataType) || field.accessType === X3D.X3DConstants.inputOnly) continue;
      if (field.accessType === X3D.X3DConstants.outputOnly) continue;
      let value;
      try {
        value = node[field.name];
      } catch {
        continue;
      }
      if (field.dataType === X3D.X3DConstants.SFNode) visit(value);
      else for (const child of value) visit(child);
    }
  };
  for (const node of scene.rootNodes) visit(node);

  let jointFound = null;
  if (jointName) {
    let joint = null;
    for (const candidate of [jointName, `hanim_${jointName}`]) {
      try {
        joint = scene.getNamedNode(candidate);
        break;
      } catch {
        // Not a DEF name; fall back to the joint's H-Anim name below.
      }
    }
    joint = joint ?? jointsByName.get(jointName) ?? null;
    if (joint) {
      window.stationJoint = joint;
      jointFound = joint.getNodeName() || joint.name;
    }
  }
  if (viewAll) browser.viewAll(undefined, 0);
  return {
    loaded: true,
    rootNodes: scene.rootNodes.length,
    nodeCounts: counts,
    humanoids,
    jointFound,
    x_iteVersion: browser.version,
  };
}

// Runs in the page: the rotation of the joint chosen by loadScene, as "x y z angle".
function jointRotation() {
  const r = window.stationJoint?.rotation;
  if (!r) return null;
  return [r.x, r.y, r.z, r.angle].map((v) => Number(v).toFixed(4)).join(" ");
}

async function main() {
  let args;
  try {
    args = parseArgs(process.argv.slice(2), {
      shots: "value",
      frames: "value",
      window: "value",
      "min-change": "value",
      size: "value",
      warmup: "value",
      "view-all": "switch",
    });
  } catch (error) {
    return harnessError(kCheck, error);
  }
  const [file, jointName] = args.positional;
  if (!file) return harnessError(kCheck, "usage: node xite_load.mjs FILE.(x3d|wrl) [JOINT] [--shots DIR]");
  const budget = timeoutSeconds(120);
  startWatchdog(kCheck, budget);
  const problem = await inputProblem(file);
  if (problem) return harnessError(kCheck, problem, { file });
  const skipReason = await browserSkipReason();
  if (skipReason) return skip(kCheck, skipReason);

  const frames = Math.max(2, Number(args.options.frames ?? 5));
  const windowSeconds = Number(args.options.window ?? 2.0);
  const minChange = Number(args.options["min-change"] ?? 0.002);
  const size = Number(args.options.size ?? 480);
  const absolute = path.resolve(file);
  const modelUrl = `/model/${encodeURIComponent(path.basename(absolute))}`;
  const server = await startServer({
    // The model's folder, so a textured export finds its atlas (ImageTexture url "avatar.png") beside it.
    routes: { "/model/": path.dirname(absolute), "/node_modules/": path.join(kViewersDir, "node_modules") },
    pages: { "/index.html": pageHtml(size) },
  });
  const browser = await launchBrowser();
  const { page, log } = await openPage(browser, { width: size, height: size });
  await page.goto(`${server.origin}/index.html`, { waitUntil: "load", timeout: 30000 });
  await page.waitForFunction(() => typeof X3D !== "undefined", { timeout: 20000 });
  const info = await page.evaluate(loadScene, modelUrl, jointName ?? null, Boolean(args.options["view-all"]));

  const result = { check: kCheck, file: absolute, ok: false, ...info };
  if (!info.loaded) {
    Object.assign(result, { consoleErrors: log.errors, failedRequests: log.failedRequests, reason: "X_ITE could not load the file" });
    return finish(result, kExitFail);
  }

  // Let components load and shaders compile (SwiftShader is slow, more so on a busy machine): wait
  // until a frame shows something, at most --warmup seconds, before the sampling window starts.
  const canvas = await page.$("x3d-canvas");
  const warmupEnd = Date.now() + Number(args.options.warmup ?? 15) * 1000;
  const warmupStart = Date.now();
  await sleep(500);
  while (Date.now() < warmupEnd) {
    const image = decodePng(Buffer.from(await canvas.screenshot({ type: "png" })));
    if (imageStats(image).foregroundFraction >= 0.001) break;
    await sleep(500);
  }
  const warmupSeconds = (Date.now() - warmupStart) / 1000;
  const images = [];
  const stats = [];
  const rotations = [];
  const shotFiles = [];
  const stem = path.basename(absolute).replace(/\.[^.]+$/, "");
  if (args.options.shots) await mkdir(args.options.shots, { recursive: true });
  const interval = (windowSeconds * 1000) / (frames - 1);
  const start = Date.now();
  for (let i = 0; i < frames; ++i) {
    const due = start + i * interval;
    if (Date.now() < due) await sleep(due - Date.now());
    const png = Buffer.from(await canvas.screenshot({ type: "png" }));
    rotations.push(await page.evaluate(jointRotation));
    const image = decodePng(png);
    images.push(image);
    stats.push(imageStats(image));
    if (args.options.shots) {
      const out = path.join(args.options.shots, `${stem}_xite_${i}.png`);
      await writeFile(out, png);
      shotFiles.push(out);
    }
  }
  let maxChange = 0;
  for (let i = 0; i < images.length; ++i) {
    for (let j = i + 1; j < images.length; ++j) maxChange = Math.max(maxChange, changedFraction(images[i], images[j]));
  }
  const emptyFrames = stats.filter((s) => s.foregroundFraction < 0.001).length;
  const skinMoved = maxChange >= minChange;
  const jointMoved = jointName ? new Set(rotations).size > 1 : null;

  const reasons = [];
  if (log.errors.length) reasons.push(`${log.errors.length} console error(s)`);
  if (log.failedRequests.length) reasons.push(`${log.failedRequests.length} failed request(s)`);
  if (log.blocked.length) reasons.push(`${log.blocked.length} request(s) to the network were blocked`);
  if (emptyFrames) reasons.push(`${emptyFrames} frame(s) rendered nothing (one flat colour)`);
  if (!info.humanoids.length) reasons.push("no HAnimHumanoid / Humanoid node in the scene");
  if (jointName && !info.jointFound) reasons.push(`joint ${jointName} not found (neither a DEF name nor an H-Anim joint name)`);
  if (jointName && info.jointFound && !jointMoved) reasons.push(`joint ${jointName} did not rotate: the animation does not drive it`);
  if (!skinMoved) reasons.push(`skin did not move: at most ${(maxChange * 100).toFixed(3)}% of pixels changed between frames (need ${(minChange * 100).toFixed(3)}%)`);

  // Known viewer pitfalls (hanim-facts.md section 6) that explain a still skin.
  const hints = [];
  for (const humanoid of info.humanoids) {
    const jointNodes = info.nodeCounts.HAnimJoint ?? 0;
    if (humanoid.type === "HAnimHumanoid" && jointNodes && !humanoid.joints) {
      hints.push(`HAnimHumanoid ${humanoid.name}: the joints field is empty; X_ITE skins only the joints listed there`);
    }
  }

  Object.assign(result, {
    ok: reasons.length === 0,
    reasons,
    hints,
    skinMoved,
    maxChangedFraction: Number(maxChange.toFixed(5)),
    warmupSeconds,
    jointMoved,
    jointRotations: jointName ? rotations : undefined,
    frames: stats,
    consoleErrors: log.errors,
    consoleWarnings: log.warnings.slice(0, 20),
    failedRequests: log.failedRequests,
    blockedRequests: log.blocked,
    shots: shotFiles,
  });
  return finish(result, result.ok ? kExitPass : kExitFail);
}

main().catch((error) => harnessError(kCheck, error));
