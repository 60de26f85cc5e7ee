#!/usr/bin/env node
// Opens a session's report.html in headless Chromium as a user would: every picture decodes, the
// embedded X_ITE viewer loads the avatar and its skin moves, no console errors and nothing fetched from the
// network. Saves a full-page screenshot. Prints one JSON line; exit 0 pass, 1 fail, 2 harness error, 77 skip.
//
// usage: node report_check.mjs SESSIONS_DIR_OR_REPORT [--shot FILE.png] [--warmup SECONDS]

import { readdir, stat, writeFile } from "node:fs/promises";
import path from "node:path";

import {
  browserSkipReason,
  finish,
  harnessError,
  kExitFail,
  kExitPass,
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

const kCheck = "report_check";

// The report: the file itself, or the newest session folder's report.html under a sessions folder.
async function findReport(target) {
  if (target.endsWith(".html")) return path.resolve(target);
  let best = null;
  for (const name of await readdir(target)) {
    const file = path.join(target, name, "report.html");
    try {
      const s = await stat(file);
      if (!best || s.mtimeMs > best.mtime) best = { file, mtime: s.mtimeMs };
    } catch {}
  }
  return best ? path.resolve(best.file) : null;
}

async function main() {
  let args;
  try {
    args = parseArgs(process.argv.slice(2), { shot: "value", warmup: "value" });
  } catch (error) {
    return harnessError(kCheck, error);
  }
  const [target] = args.positional;
  if (!target) return harnessError(kCheck, "usage: node report_check.mjs SESSIONS_DIR_OR_REPORT [--shot FILE.png]");
  startWatchdog(kCheck, timeoutSeconds(150));
  const report = await findReport(target).catch(() => null);
  if (!report) return harnessError(kCheck, `no report.html under ${target}`);
  const skipReason = await browserSkipReason();
  if (skipReason) return skip(kCheck, skipReason);

  const server = await startServer({ routes: { "/report.html": report } });
  const browser = await launchBrowser();
  const { page, log } = await openPage(browser, { width: 1280, height: 900 });
  await page.goto(`${server.origin}/report.html`, { waitUntil: "load", timeout: 60000 });
  const images = await page.evaluate(() =>
    [...document.images].map((i) => ({ alt: i.alt, ok: i.complete && i.naturalWidth > 0, width: i.naturalWidth })));
  const hasViewer = await page.evaluate(() => Boolean(document.getElementById("avatar-canvas")));
  let viewer = { present: hasViewer };
  if (hasViewer) {
    const deadline = Date.now() + Number(args.options.warmup ?? 60) * 1000;
    let state = "";
    while (Date.now() < deadline) {
      state = await page.evaluate(() => document.getElementById("viewer-state")?.dataset.loaded ? "loaded"
        : document.getElementById("viewer-state")?.textContent ?? "");
      if (state === "loaded" || state.startsWith("viewer error")) break;
      await sleep(500);
    }
    viewer.state = state;
    const canvas = await page.$("x3d-canvas");
    await canvas.scrollIntoView();
    // Wait until the avatar is drawn, then sample the animation.
    let first = null;
    for (let i = 0; i < 30; ++i) {
      first = decodePng(Buffer.from(await canvas.screenshot({ type: "png" })));
      if (imageStats(first).foregroundFraction > 0.01) break;
      await sleep(500);
    }
    await sleep(1500);
    const second = decodePng(Buffer.from(await canvas.screenshot({ type: "png" })));
    viewer.foreground = imageStats(second).foregroundFraction;
    viewer.changed = changedFraction(first, second);
  }
  if (args.options.shot) await writeFile(args.options.shot, Buffer.from(await page.screenshot({ type: "png", fullPage: true })));

  // X_ITE asks for its UI font and an optional tangent generator; both fail quietly offline and change
  // nothing in the picture, so they are listed but not counted.
  const optional = (url) => /\/assets\/fonts\/|\/assets\/lib\/mikktspace|\/favicon\.ico/.test(url);
  const ignoredRequests = log.failedRequests.filter(optional);
  log.failedRequests = log.failedRequests.filter((u) => !optional(u));
  log.errors = log.errors.filter((e) => !e.startsWith("Failed to load resource") || log.failedRequests.length);
  const reasons = [];
  const broken = images.filter((i) => !i.ok);
  if (images.length < 4) reasons.push(`only ${images.length} pictures in the report`);
  if (broken.length) reasons.push(`${broken.length} picture(s) do not decode: ${broken.map((b) => b.alt).join(", ")}`);
  if (log.errors.length) reasons.push(`${log.errors.length} console error(s): ${log.errors.slice(0, 3).join(" | ")}`);
  if (log.blocked.length) reasons.push(`${log.blocked.length} request(s) to the network: ${log.blocked.slice(0, 3).join(", ")}`);
  if (log.failedRequests.length) reasons.push(`failed requests: ${log.failedRequests.slice(0, 3).join(", ")}`);
  if (hasViewer) {
    if (viewer.state !== "loaded") reasons.push(`the 3D viewer did not load the avatar: ${viewer.state}`);
    else if (viewer.foreground < 0.01) reasons.push("the 3D viewer shows nothing");
    else if (viewer.changed < 0.002) reasons.push("the avatar in the 3D viewer does not move");
  } else {
    reasons.push("no 3D viewer in the report (X_ITE not bundled?)");
  }
  const result = { check: kCheck, report, ok: reasons.length === 0, images: images.length, viewer, ignoredRequests, reasons };
  return finish(result, reasons.length ? kExitFail : kExitPass);
}

main().catch((error) => harnessError(kCheck, error));
