// Unit tests (node:test) of the harness pieces every check relies on: the loopback server's MIME
// types and path confinement, the PNG reader and image statistics, and the glTF issue classifier.
// Run: node --test tests/viewers/harness_test.mjs

import assert from "node:assert/strict";
import http from "node:http";
import path from "node:path";
import test from "node:test";
import zlib from "node:zlib";

import { isSkinOrAnimationIssue } from "./lib/gltf_issues.mjs";
import { kViewersDir, mimeType, startServer } from "./lib/harness.mjs";
import { changedFraction, decodePng, imageStats } from "./lib/png.mjs";

function crc32(buffer) {
  let crc = 0xffffffff;
  for (const byte of buffer) {
    crc ^= byte;
    for (let k = 0; k < 8; ++k) crc = crc & 1 ? (crc >>> 1) ^ 0xedb88320 : crc >>> 1;
  }
  return (crc ^ 0xffffffff) >>> 0;
}

function chunk(type, data) {
  const length = Buffer.alloc(4);
  length.writeUInt32BE(data.length);
  const body = Buffer.concat([Buffer.from(type, "latin1"), data]);
  const crc = Buffer.alloc(4);
  crc.writeUInt32BE(crc32(body));
  return Buffer.concat([length, body, crc]);
}

// Encodes an 8-bit RGB PNG; each row uses filter `filterFor(y)` (0 none, 1 sub, 2 up) to exercise the reader.
function encodeRgbPng(width, height, pixel, filterFor = () => 0) {
  const rows = [];
  let previous = Buffer.alloc(width * 3);
  for (let y = 0; y < height; ++y) {
    const row = Buffer.alloc(width * 3);
    for (let x = 0; x < width; ++x) row.set(pixel(x, y), x * 3);
    const filter = filterFor(y);
    const out = Buffer.alloc(width * 3);
    for (let i = 0; i < row.length; ++i) {
      const left = i >= 3 ? row[i - 3] : 0;
      out[i] = filter === 1 ? (row[i] - left) & 0xff : filter === 2 ? (row[i] - previous[i]) & 0xff : row[i];
    }
    rows.push(Buffer.from([filter]), out);
    previous = row;
  }
  const header = Buffer.alloc(13);
  header.writeUInt32BE(width, 0);
  header.writeUInt32BE(height, 4);
  header[8] = 8;
  header[9] = 2;
  return Buffer.concat([
    Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]),
    chunk("IHDR", header),
    chunk("IDAT", zlib.deflateSync(Buffer.concat(rows))),
    chunk("IEND", Buffer.alloc(0)),
  ]);
}

function get(origin, urlPath) {
  return new Promise((resolve, reject) => {
    http
      .get(`${origin}${urlPath}`, (response) => {
        const parts = [];
        response.on("data", (d) => parts.push(d));
        response.on("end", () => resolve({ status: response.statusCode, type: response.headers["content-type"], body: Buffer.concat(parts) }));
      })
      .on("error", reject);
  });
}

test("MIME types: CSS, JS modules, WASM, fonts and models are typed (X_ITE needs text/css)", () => {
  assert.match(mimeType("x_ite.css"), /^text\/css/);
  assert.match(mimeType("three.module.js"), /^text\/javascript/);
  assert.match(mimeType("a.mjs"), /^text\/javascript/);
  assert.equal(mimeType("a.wasm"), "application/wasm");
  assert.equal(mimeType("a.woff2"), "font/woff2");
  assert.equal(mimeType("avatar.glb"), "model/gltf-binary");
  assert.equal(mimeType("avatar.x3d"), "model/x3d+xml");
  assert.equal(mimeType("avatar.wrl"), "model/vrml");
  assert.equal(mimeType("unknown.xyz"), "application/octet-stream");
});

test("server: binds 127.0.0.1, serves files with their MIME type, refuses paths outside its folders", async () => {
  const server = await startServer({
    routes: { "/model/package.json": path.join(kViewersDir, "package.json"), "/lib/": path.join(kViewersDir, "lib") },
    pages: { "/index.html": "<p>hello</p>" },
  });
  try {
    assert.match(server.origin, /^http:\/\/127\.0\.0\.1:\d+$/);
    const page = await get(server.origin, "/index.html");
    assert.equal(page.status, 200);
    assert.match(page.type, /^text\/html/);
    assert.equal(page.body.toString(), "<p>hello</p>");
    const script = await get(server.origin, "/lib/png.mjs");
    assert.equal(script.status, 200);
    assert.match(script.type, /^text\/javascript/);
    const model = await get(server.origin, "/model/package.json");
    assert.equal(model.status, 200);
    assert.equal(model.type, "application/json");
    assert.equal((await get(server.origin, "/lib/%2e%2e/package.json")).status, 404);
    assert.equal((await get(server.origin, "/lib/missing.js")).status, 404);
    assert.equal((await get(server.origin, "/elsewhere")).status, 404);
  } finally {
    await server.close();
  }
});

test("PNG reader: decodes filtered rows exactly", () => {
  const pixel = (x, y) => [x * 40, y * 30, (x * y) % 256];
  const png = encodeRgbPng(5, 4, pixel, (y) => y % 3);
  const image = decodePng(png);
  assert.equal(image.width, 5);
  assert.equal(image.height, 4);
  for (let y = 0; y < 4; ++y) {
    for (let x = 0; x < 5; ++x) {
      const i = (y * 5 + x) * 4;
      assert.deepEqual([...image.rgba.subarray(i, i + 4)], [...pixel(x, y), 255], `pixel ${x},${y}`);
    }
  }
  assert.throws(() => decodePng(Buffer.from("not a png")), /not a PNG/);
});

test("image statistics: a flat image has no foreground; a drawn square is found and its motion measured", () => {
  const flat = decodePng(encodeRgbPng(20, 20, () => [255, 255, 255]));
  assert.equal(imageStats(flat).foregroundFraction, 0);
  assert.equal(imageStats(flat).distinctColours, 1);
  const square = (x0) => decodePng(encodeRgbPng(20, 20, (x, y) => (x >= x0 && x < x0 + 4 && y >= 8 && y < 12 ? [200, 100, 0] : [255, 255, 255])));
  const a = square(2);
  const b = square(10);
  assert.equal(imageStats(a).background, "#ffffff");
  assert.equal(imageStats(a).foregroundFraction, 16 / 400);
  assert.equal(changedFraction(a, a), 0);
  assert.equal(changedFraction(a, b), 32 / 400);
});

test("glTF issue classifier: skin, joint, weight and animation issues are recognised, others are not", () => {
  assert.ok(isSkinOrAnimationIssue({ code: "INVALID_IBM_ACCESSOR_COUNT", pointer: "/skins/0/inverseBindMatrices" }));
  assert.ok(isSkinOrAnimationIssue({ code: "UNRESOLVED_REFERENCE", pointer: "/animations/0/channels/0/target/node" }));
  assert.ok(isSkinOrAnimationIssue({ code: "ACCESSOR_JOINTS_USED_ZERO_WEIGHT", pointer: "/meshes/0/primitives/0/attributes/JOINTS_0" }));
  assert.ok(isSkinOrAnimationIssue({ code: "NODE_SKINNED_MESH_NON_ROOT", pointer: "/nodes/3" }));
  assert.ok(!isSkinOrAnimationIssue({ code: "UNUSED_OBJECT", pointer: "/textures/0" }));
  assert.ok(!isSkinOrAnimationIssue({ code: "MESH_PRIMITIVE_GENERATED_TANGENT_SPACE", pointer: "/meshes/0/primitives/0/material" }));
  assert.ok(!isSkinOrAnimationIssue({ code: "ACCESSOR_MIN_MISMATCH", pointer: "/skinsomething" }));
});
