#!/usr/bin/env node
// Validates a .glb (or .gltf) with the Khronos glTF validator (npm gltf-validator) and fails on any
// error, on any warning about skins or animations, and (for an avatar) when it has no skin or no
// animation. Prints one JSON line; exit 0 pass, 1 fail, 2 harness error, 77 skip.
//
// usage: node check_gltf.mjs FILE.glb [--strict] [--allow-static]
//   --strict        fail on every warning, not only on skin/animation warnings
//   --allow-static  do not require a skin and an animation

import { readFile } from "node:fs/promises";
import path from "node:path";

import {
  finish,
  harnessError,
  inputProblem,
  kExitFail,
  kExitPass,
  parseArgs,
  skip,
  startWatchdog,
  timeoutSeconds,
} from "./lib/harness.mjs";
import { isSkinOrAnimationIssue } from "./lib/gltf_issues.mjs";

const kCheck = "check_gltf";
const kSeverity = ["error", "warning", "info", "hint"];

function summarise(message) {
  return {
    code: message.code,
    severity: kSeverity[message.severity] ?? String(message.severity),
    pointer: message.pointer,
    offset: message.offset,
    message: message.message,
  };
}

async function main() {
  let args;
  try {
    args = parseArgs(process.argv.slice(2), { strict: "switch", "allow-static": "switch" });
  } catch (error) {
    return harnessError(kCheck, error);
  }
  const [file] = args.positional;
  if (!file) return harnessError(kCheck, "usage: node check_gltf.mjs FILE.glb [--strict] [--allow-static]");
  startWatchdog(kCheck, timeoutSeconds(60));
  const problem = await inputProblem(file);
  if (problem) return harnessError(kCheck, problem, { file });
  let validator;
  try {
    validator = (await import("gltf-validator")).default;
  } catch {
    return skip(kCheck, "gltf-validator is not installed in tests/viewers/node_modules (run tools/install-viewers.sh)");
  }

  const absolute = path.resolve(file);
  const bytes = new Uint8Array(await readFile(absolute));
  let report;
  try {
    report = await validator.validateBytes(bytes, {
      uri: path.basename(absolute),
      maxIssues: 0,
      writeTimestamp: false,
      // External buffers/images beside a .gltf are read from its folder; a .glb should have none.
      externalResourceFunction: (uri) => readFile(path.resolve(path.dirname(absolute), decodeURIComponent(uri))).then((b) => new Uint8Array(b)),
    });
  } catch (error) {
    return finish({ check: kCheck, file: absolute, ok: false, reasons: [`the validator could not read the file: ${error}`] }, kExitFail);
  }
  const messages = report.issues?.messages ?? [];
  const errors = messages.filter((m) => m.severity === 0);
  const warnings = messages.filter((m) => m.severity === 1);
  const skinAnimationWarnings = warnings.filter(isSkinOrAnimationIssue);
  const info = report.info ?? {};

  const reasons = [];
  if (errors.length) reasons.push(`${errors.length} validator error(s): ${[...new Set(errors.map((m) => m.code))].join(", ")}`);
  if (skinAnimationWarnings.length) {
    reasons.push(`${skinAnimationWarnings.length} skin/animation warning(s): ${[...new Set(skinAnimationWarnings.map((m) => m.code))].join(", ")}`);
  }
  if (args.options.strict && warnings.length > skinAnimationWarnings.length) {
    reasons.push(`${warnings.length - skinAnimationWarnings.length} other warning(s) (--strict)`);
  }
  if (!args.options["allow-static"]) {
    if (!info.hasSkins) reasons.push("the asset has no skin (an avatar must be skinned; --allow-static to accept)");
    if (!info.animationCount) reasons.push("the asset has no animation (an avatar must animate; --allow-static to accept)");
  }

  const result = {
    check: kCheck,
    file: absolute,
    ok: reasons.length === 0,
    reasons,
    validatorVersion: report.validatorVersion,
    mimeType: report.mimeType,
    numErrors: report.issues?.numErrors ?? errors.length,
    numWarnings: report.issues?.numWarnings ?? warnings.length,
    numInfos: report.issues?.numInfos ?? 0,
    numHints: report.issues?.numHints ?? 0,
    skinAnimationWarnings: skinAnimationWarnings.length,
    hasSkins: Boolean(info.hasSkins),
    animationCount: info.animationCount ?? 0,
    totalVertexCount: info.totalVertexCount,
    totalTriangleCount: info.totalTriangleCount,
    maxInfluences: info.maxInfluences,
    errors: errors.slice(0, 50).map(summarise),
    warnings: warnings.slice(0, 50).map(summarise),
    infos: messages.filter((m) => m.severity >= 2).slice(0, 20).map(summarise),
  };
  return finish(result, result.ok ? kExitPass : kExitFail);
}

main().catch((error) => harnessError(kCheck, error));
