#!/usr/bin/env node
// Judges one view3dscene run (called by view3dscene.sh): the first screenshot must not be one flat
// colour, view3dscene must not have reported an error; the change between the two screenshots is
// reported, and required with --require-motion. Prints one JSON line; exit 0 pass, 1 fail.
//
// usage: node view3dscene_report.mjs FILE SHOT1.png SHOT2.png STDERR_FILE EXIT_CODE TIME1 TIME2 [--require-motion]

import { readFile } from "node:fs/promises";

import { changedFraction, decodePng, imageStats } from "./png.mjs";

const kCheck = "view3dscene";
// Fraction of pixels that must differ from the background for an image to count as non-empty.
const kMinForeground = 0.001;
// Fraction of pixels that must change between the two times for the scene to count as moving.
const kMinChange = 0.002;

async function main() {
  const argv = process.argv.slice(2);
  const requireMotion = argv.includes("--require-motion");
  const [file, shot1, shot2, stderrFile, exitCode, time1, time2] = argv.filter((a) => a !== "--require-motion");
  const stderr = await readFile(stderrFile, "utf8").catch(() => "");
  const lines = stderr.split("\n").map((l) => l.trim()).filter(Boolean);
  const errors = lines.filter((l) => /\berror\b|exception/i.test(l));
  const warnings = lines.filter((l) => /\bwarning\b/i.test(l) && !errors.includes(l));
  const reasons = [];
  if (Number(exitCode) !== 0) reasons.push(`view3dscene exited with code ${exitCode}${Number(exitCode) === 124 ? " (timed out)" : ""}`);
  if (errors.length) reasons.push(`view3dscene reported ${errors.length} error line(s)`);

  const images = [];
  for (const shot of [shot1, shot2]) {
    try {
      images.push(decodePng(await readFile(shot)));
    } catch (error) {
      images.push(null);
      reasons.push(`screenshot ${shot} unreadable: ${error.message}`);
    }
  }
  const stats = images.map((image) => (image ? imageStats(image) : null));
  if (stats[0] && stats[0].foregroundFraction < kMinForeground) {
    reasons.push(`screenshot at t=${time1} s is one flat colour (${stats[0].background}): nothing was rendered`);
  }
  let change = null;
  if (images[0] && images[1]) change = changedFraction(images[0], images[1]);
  const moved = change !== null && change >= kMinChange;
  if (requireMotion && !moved) {
    reasons.push(`scene did not move between t=${time1} s and t=${time2} s (${((change ?? 0) * 100).toFixed(3)}% of pixels changed)`);
  }
  const result = {
    check: kCheck,
    file,
    ok: reasons.length === 0,
    reasons,
    shots: [shot1, shot2],
    times: [Number(time1), Number(time2)],
    frames: stats,
    changedFraction: change === null ? null : Number(change.toFixed(5)),
    moved,
    errors,
    warnings: warnings.slice(0, 20),
  };
  process.stdout.write(`${JSON.stringify(result)}\n`);
  process.exit(result.ok ? 0 : 1);
}

main().catch((error) => {
  process.stdout.write(`${JSON.stringify({ check: kCheck, ok: false, error: String(error?.stack ?? error) })}\n`);
  process.exit(2);
});
