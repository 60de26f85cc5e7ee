// Shared pieces of the viewer checks: exit codes, one-JSON-line results, a watchdog, a loopback-only
// static HTTP server with correct MIME types, and headless Debian Chromium driven by puppeteer-core.

import { existsSync } from "node:fs";
import { mkdtemp, readFile, rm, stat } from "node:fs/promises";
import http from "node:http";
import os from "node:os";
import path from "node:path";
import { fileURLToPath } from "node:url";

// Exit codes shared by every checker (ctest SKIP_RETURN_CODE is kExitSkip).
export const kExitPass = 0;
export const kExitFail = 1;
export const kExitError = 2;
export const kExitSkip = 77;

// The folder of the harness (tests/viewers), where node_modules lives.
export const kViewersDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), "..");

// Chromium flags from the issue: headless software WebGL, no background traffic, no first-run UI.
export const kChromiumFlags = [
  "--headless",
  "--no-sandbox",
  "--disable-gpu",
  "--disable-background-networking",
  "--disable-component-update",
  "--disable-sync",
  "--no-first-run",
  "--use-angle=swiftshader",
  "--enable-unsafe-swiftshader",
];

const kMimeTypes = {
  ".html": "text/html; charset=utf-8",
  ".css": "text/css; charset=utf-8",
  ".js": "text/javascript; charset=utf-8",
  ".mjs": "text/javascript; charset=utf-8",
  ".json": "application/json",
  ".wasm": "application/wasm",
  ".png": "image/png",
  ".jpg": "image/jpeg",
  ".jpeg": "image/jpeg",
  ".gif": "image/gif",
  ".svg": "image/svg+xml",
  ".woff": "font/woff",
  ".woff2": "font/woff2",
  ".ttf": "font/ttf",
  ".otf": "font/otf",
  ".glb": "model/gltf-binary",
  ".gltf": "model/gltf+json",
  ".bin": "application/octet-stream",
  ".x3d": "model/x3d+xml",
  ".x3dv": "model/x3d+vrml",
  ".x3dj": "model/x3d+json",
  ".wrl": "model/vrml",
  ".wrz": "model/vrml",
  ".x3dz": "model/x3d+xml",
  ".xml": "application/xml",
};

// MIME type for a file name (application/octet-stream when unknown).
export function mimeType(fileName) {
  return kMimeTypes[path.extname(fileName).toLowerCase()] ?? "application/octet-stream";
}

let cleanups = [];
let finished = false;

// Registers an async clean-up (browser close, server stop, temp dir removal) run before exit.
export function atExit(fn) {
  cleanups.push(fn);
}

async function runCleanups() {
  const list = cleanups.reverse();
  cleanups = [];
  for (const fn of list) {
    try {
      await Promise.race([fn(), new Promise((resolve) => setTimeout(resolve, 5000))]);
    } catch {
      // Best effort: a failing clean-up must not hide the check's own result.
    }
  }
}

// Prints the result as one JSON line, cleans up and exits with `code`.
export async function finish(result, code) {
  if (finished) return;
  finished = true;
  await runCleanups();
  process.stdout.write(`${JSON.stringify(result)}\n`);
  process.exit(code);
}

// Ends the check as skipped (exit 77) with a reason that says what is missing and how to get it.
export function skip(check, reason) {
  return finish({ check, ok: null, skipped: true, reason }, kExitSkip);
}

// Ends the check as a harness error (exit 2): the check could not run, which is not a verdict on the file.
export function harnessError(check, error, extra = {}) {
  return finish({ check, ok: false, error: String(error?.stack ?? error), ...extra }, kExitError);
}

// Stops the whole check after `seconds` (bounded run time even when a browser hangs).
export function startWatchdog(check, seconds) {
  const timer = setTimeout(() => {
    harnessError(check, `timed out after ${seconds} s (set VIEWER_TIMEOUT_S to change the budget)`);
  }, seconds * 1000);
  timer.unref();
}

// Budget in seconds for one check: $VIEWER_TIMEOUT_S or the given default.
export function timeoutSeconds(defaultSeconds) {
  const value = Number(process.env.VIEWER_TIMEOUT_S);
  return Number.isFinite(value) && value > 0 ? value : defaultSeconds;
}

// Parses "--flag value" / "--switch" options after the positional arguments.
// `spec` maps option names to "value" or "switch"; unknown options throw.
export function parseArgs(argv, spec) {
  const positional = [];
  const options = {};
  for (let i = 0; i < argv.length; ++i) {
    const arg = argv[i];
    if (arg.startsWith("--")) {
      const name = arg.slice(2);
      if (!(name in spec)) throw new Error(`unknown option ${arg} (known: ${Object.keys(spec).map((k) => `--${k}`).join(" ")})`);
      if (spec[name] === "switch") {
        options[name] = true;
      } else {
        if (i + 1 >= argv.length) throw new Error(`option ${arg} needs a value`);
        options[name] = argv[++i];
      }
    } else {
      positional.push(arg);
    }
  }
  return { positional, options };
}

// Checks that an input file exists and is a non-empty regular file; returns an error text or null.
export async function inputProblem(file) {
  try {
    const info = await stat(file);
    if (!info.isFile()) return `${file} is not a regular file`;
    if (info.size === 0) return `${file} is empty`;
    return null;
  } catch {
    return `${file} does not exist (was the exporter run? see tests/viewers/README.md)`;
  }
}

// Starts a static HTTP server on 127.0.0.1 (random port). `routes` maps a URL path to a file
// ("/model/a.x3d" -> "/abs/a.x3d") or, for keys ending in "/", a URL prefix to a folder.
// `pages` maps a URL path to generated HTML text. Returns {origin, requests, close}.
export async function startServer({ routes = {}, pages = {} }) {
  const requests = [];
  const prefixes = Object.entries(routes)
    .filter(([url]) => url.endsWith("/"))
    .sort((a, b) => b[0].length - a[0].length);
  const server = http.createServer(async (request, response) => {
    const url = new URL(request.url, "http://127.0.0.1");
    const pathname = decodeURIComponent(url.pathname);
    const record = { method: request.method, path: pathname, status: 200 };
    requests.push(record);
    const send = (status, type, body) => {
      record.status = status;
      const bytes = Buffer.isBuffer(body) ? body : Buffer.from(String(body), "utf8");
      response.writeHead(status, { "Content-Type": type, "Content-Length": bytes.length, "Cache-Control": "no-store" });
      response.end(request.method === "HEAD" ? undefined : bytes);
    };
    if (request.method !== "GET" && request.method !== "HEAD") return send(405, "text/plain", "method not allowed");
    if (pathname in pages) return send(200, kMimeTypes[".html"], pages[pathname]);
    let file = routes[pathname];
    if (!file) {
      for (const [prefix, folder] of prefixes) {
        if (!pathname.startsWith(prefix)) continue;
        const candidate = path.resolve(folder, `.${pathname.slice(prefix.length - 1)}`);
        // Refuse anything that escapes the mapped folder (../ tricks).
        if (candidate === folder || candidate.startsWith(folder + path.sep)) file = candidate;
        break;
      }
    }
    if (!file) return send(404, "text/plain", "not found");
    try {
      const body = await readFile(file);
      return send(200, mimeType(file), body);
    } catch {
      return send(404, "text/plain", "not found");
    }
  });
  await new Promise((resolve, reject) => {
    server.once("error", reject);
    server.listen(0, "127.0.0.1", resolve);
  });
  const close = () =>
    new Promise((resolve) => {
      server.closeAllConnections?.();
      server.close(() => resolve());
    });
  atExit(close);
  return { origin: `http://127.0.0.1:${server.address().port}`, requests, close };
}

// Path of the Chromium binary ($CHROMIUM or Debian's /usr/bin/chromium), or null when absent.
export function chromiumPath() {
  const candidate = process.env.CHROMIUM || "/usr/bin/chromium";
  return existsSync(candidate) ? candidate : null;
}

// Imports puppeteer-core from tests/viewers/node_modules, or returns null when it is not installed.
export async function loadPuppeteer() {
  try {
    return (await import("puppeteer-core")).default;
  } catch {
    return null;
  }
}

// Reports why a browser check cannot run here (missing chromium or node_modules), or null when it can.
export async function browserSkipReason() {
  if (!chromiumPath()) {
    return `chromium not found at ${process.env.CHROMIUM || "/usr/bin/chromium"} (run tools/install-viewers.sh, or set CHROMIUM)`;
  }
  if (!(await loadPuppeteer())) return "puppeteer-core is not installed in tests/viewers/node_modules (run tools/install-viewers.sh)";
  return null;
}

// Launches headless Chromium with a fresh empty profile that is removed at exit.
export async function launchBrowser() {
  const puppeteer = await loadPuppeteer();
  const userDataDir = await mkdtemp(path.join(os.tmpdir(), "station-viewers-chromium-"));
  atExit(() => rm(userDataDir, { recursive: true, force: true }));
  const launching = puppeteer.launch({
    executablePath: chromiumPath(),
    headless: true,
    userDataDir,
    args: kChromiumFlags,
    timeout: 30000,
    protocolTimeout: 60000,
    handleSIGINT: true,
    handleSIGTERM: true,
  });
  // Registered before awaiting, so a watchdog firing mid-launch still closes the browser before its
  // profile folder is removed (clean-ups run in reverse order).
  atExit(async () => {
    const browser = await launching.catch(() => null);
    if (!browser) return;
    const child = browser.process();
    await Promise.race([browser.close(), new Promise((resolve) => setTimeout(resolve, 3000))]);
    if (child && child.exitCode === null) child.kill("SIGKILL");
  });
  const browser = await launching;
  return browser;
}

// Opens a page that records console errors/warnings, page errors and failed requests, and aborts
// every request that is not to the loopback server (nothing is downloaded at run time).
export async function openPage(browser, { width, height }) {
  const page = await browser.newPage();
  await page.setViewport({ width, height, deviceScaleFactor: 1 });
  const log = { errors: [], warnings: [], blocked: [], failedRequests: [] };
  page.on("console", (message) => {
    const text = message.text();
    if (message.type() === "error") log.errors.push(text);
    // SwiftShader's "GPU stall due to ReadPixels" notes come from our own screenshots: not the file's fault.
    else if ((message.type() === "warn" || message.type() === "warning") && !text.includes("GL Driver Message")) {
      log.warnings.push(text);
    }
  });
  page.on("pageerror", (error) => log.errors.push(`page error: ${error?.message ?? error}`));
  page.on("requestfailed", (request) => {
    if (log.blocked.includes(request.url())) return;
    const error = request.failure()?.errorText;
    // Chromium reports some fetches whose 200 response was fully read as ERR_ABORTED (seen with
    // three's streamed FileLoader); the loader got its data, so that is not a failure of the file.
    const status = request.response()?.status();
    if (error === "net::ERR_ABORTED" && status >= 200 && status < 400) return;
    log.failedRequests.push(`${request.url()}: ${error}`);
  });
  page.on("response", (response) => {
    if (response.status() >= 400) log.failedRequests.push(`${response.url()}: HTTP ${response.status()}`);
  });
  await page.setRequestInterception(true);
  page.on("request", (request) => {
    const url = new URL(request.url());
    const local = url.protocol === "data:" || url.protocol === "blob:" || url.hostname === "127.0.0.1";
    if (local) {
      request.continue();
    } else {
      log.blocked.push(request.url());
      request.abort("blockedbyclient");
    }
  });
  return { page, log };
}

// Waits `ms` milliseconds.
export function sleep(ms) {
  return new Promise((resolve) => setTimeout(resolve, ms));
}
