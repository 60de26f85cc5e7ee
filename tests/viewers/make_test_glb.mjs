#!/usr/bin/env node
// Writes a tiny skinned, animated two-bone glTF 2.0 binary (a square column bending at its middle
// joint) plus deliberately broken variants, so the glb checks are exercised before the station's
// exporter exists. Node built-ins only. Prints one JSON line listing the files.
//
// usage: node make_test_glb.mjs OUT_DIR
//   two_bone.glb             valid: 2 joints, 1 animation rotating the upper joint
//   broken_ibm_count.glb     inverseBindMatrices accessor has 1 matrix for 2 joints
//   broken_ibm_missing.glb   skin.inverseBindMatrices points at an accessor that does not exist
//   broken_joint_index.glb   JOINTS_0 names joint 5 of a 2-joint skin
//   broken_anim_count.glb    animation output has fewer keys than its input times
//   static_skin.glb          valid for the validator, but every vertex is bound to the root joint,
//                            which the animation does not move: the skin stands still
//   no_animation.glb         valid, skinned, but without any animation

import { mkdir, writeFile } from "node:fs/promises";
import path from "node:path";

const kFloat = 5126;
const kUnsignedByte = 5121;
const kUnsignedShort = 5123;
const kArrayBuffer = 34962;
const kElementArrayBuffer = 34963;

// Square column of half-width 0.05 m from y = 0 to y = 1 m, rings every 0.25 m; joint 1 at y = 0.5 m.
const kHalfWidth = 0.05;
const kRingHeights = [0, 0.25, 0.5, 0.75, 1.0];
const kJointHeight = 0.5;

function columnGeometry() {
  const corners = [
    [-kHalfWidth, -kHalfWidth],
    [kHalfWidth, -kHalfWidth],
    [kHalfWidth, kHalfWidth],
    [-kHalfWidth, kHalfWidth],
  ];
  const positions = [];
  for (const y of kRingHeights) for (const [x, z] of corners) positions.push(x, y, z);
  const indices = [];
  for (let ring = 0; ring + 1 < kRingHeights.length; ++ring) {
    for (let k = 0; k < 4; ++k) {
      const a = ring * 4 + k;
      const b = ring * 4 + ((k + 1) % 4);
      const c = a + 4;
      const d = b + 4;
      // Counter-clockwise seen from outside the column.
      indices.push(a, c, b, b, c, d);
    }
  }
  const top = (kRingHeights.length - 1) * 4;
  indices.push(0, 1, 2, 0, 2, 3, top, top + 2, top + 1, top, top + 3, top + 2);
  return { positions, indices };
}

// Weight of the upper joint for a vertex at height y: 0 below 0.25 m, 1 above 0.75 m, linear between.
function upperWeight(y) {
  return Math.min(1, Math.max(0, (y - 0.25) / 0.5));
}

function quaternionAboutZ(angle) {
  return [0, 0, Math.sin(angle / 2), Math.cos(angle / 2)];
}

// Builds the glTF JSON and binary chunk; `variant` selects one deliberate defect.
function buildAsset(variant) {
  const { positions, indices } = columnGeometry();
  const vertexCount = positions.length / 3;
  const joints = [];
  const weights = [];
  for (let v = 0; v < vertexCount; ++v) {
    const w = variant === "static_skin" ? 0 : upperWeight(positions[v * 3 + 1]);
    const upper = variant === "broken_joint_index" ? 5 : 1;
    // Non-zero influences first, unused slots as joint 0 with weight 0 (the validator flags a
    // joint index that is listed with zero weight: ACCESSOR_JOINTS_USED_ZERO_WEIGHT).
    const influences = [
      [0, 1 - w],
      [upper, w],
    ].filter(([, weight]) => weight > 0);
    while (influences.length < 4) influences.push([0, 0]);
    for (const [joint, weight] of influences) {
      joints.push(joint);
      weights.push(weight);
    }
  }
  // Column-major inverse bind matrices: joint 0 at the origin, joint 1 at (0, 0.5, 0).
  const identity = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  const inverseBind = [...identity, ...identity];
  inverseBind[16 + 13] = -kJointHeight;
  const times = [0, 0.5, 1.0];
  const rotations = [...quaternionAboutZ(0), ...quaternionAboutZ(Math.PI / 3), ...quaternionAboutZ(0)];

  const chunks = [];
  let byteLength = 0;
  const bufferViews = [];
  const addView = (typedArray, target) => {
    const bytes = Buffer.from(typedArray.buffer, typedArray.byteOffset, typedArray.byteLength);
    const padding = (4 - (byteLength % 4)) % 4;
    if (padding) chunks.push(Buffer.alloc(padding));
    byteLength += padding;
    const view = { buffer: 0, byteOffset: byteLength, byteLength: bytes.length };
    if (target) view.target = target;
    chunks.push(bytes);
    byteLength += bytes.length;
    bufferViews.push(view);
    return bufferViews.length - 1;
  };
  const min = [0, 1, 2].map((k) => Math.min(...positions.filter((_, i) => i % 3 === k)));
  const max = [0, 1, 2].map((k) => Math.max(...positions.filter((_, i) => i % 3 === k)));
  const accessors = [
    { bufferView: addView(new Float32Array(positions), kArrayBuffer), componentType: kFloat, count: vertexCount, type: "VEC3", min, max },
    { bufferView: addView(new Uint8Array(joints), kArrayBuffer), componentType: kUnsignedByte, count: vertexCount, type: "VEC4" },
    { bufferView: addView(new Float32Array(weights), kArrayBuffer), componentType: kFloat, count: vertexCount, type: "VEC4" },
    { bufferView: addView(new Uint16Array(indices), kElementArrayBuffer), componentType: kUnsignedShort, count: indices.length, type: "SCALAR" },
    { bufferView: addView(new Float32Array(inverseBind)), componentType: kFloat, count: variant === "broken_ibm_count" ? 1 : 2, type: "MAT4" },
    { bufferView: addView(new Float32Array(times)), componentType: kFloat, count: times.length, type: "SCALAR", min: [0], max: [1] },
    { bufferView: addView(new Float32Array(rotations)), componentType: kFloat, count: variant === "broken_anim_count" ? 2 : 3, type: "VEC4" },
  ];
  const gltf = {
    asset: { version: "2.0", generator: "station tests/viewers/make_test_glb.mjs" },
    scene: 0,
    scenes: [{ nodes: [0, 1] }],
    nodes: [
      { name: "avatar_skin", mesh: 0, skin: 0 },
      { name: "humanoid_root", children: [2] },
      { name: "vl5", translation: [0, kJointHeight, 0] },
    ],
    meshes: [
      {
        name: "column",
        primitives: [{ attributes: { POSITION: 0, JOINTS_0: 1, WEIGHTS_0: 2 }, indices: 3, material: 0 }],
      },
    ],
    materials: [{ name: "skin", pbrMetallicRoughness: { baseColorFactor: [0.85, 0.5, 0.2, 1], metallicFactor: 0 } }],
    skins: [{ name: "skeleton", joints: [1, 2], inverseBindMatrices: variant === "broken_ibm_missing" ? 42 : 4, skeleton: 1 }],
    animations: [
      {
        name: "bend",
        samplers: [{ input: 5, output: 6, interpolation: "LINEAR" }],
        channels: [{ sampler: 0, target: { node: 2, path: "rotation" } }],
      },
    ],
    accessors,
    bufferViews,
    buffers: [{ byteLength: 0 }],
  };
  if (variant === "no_animation") {
    delete gltf.animations;
    // Drop the animation data so nothing is left unused.
    gltf.accessors.length = 5;
    gltf.bufferViews.length = 5;
    byteLength = gltf.bufferViews[4].byteOffset + gltf.bufferViews[4].byteLength;
  }
  const binary = Buffer.concat(chunks).subarray(0, byteLength);
  gltf.buffers[0].byteLength = binary.length;
  return { gltf, binary };
}

// Packs JSON + BIN chunks into a GLB container (glTF 2.0 section 4.4), each chunk padded to 4 bytes.
function packGlb(gltf, binary) {
  let json = Buffer.from(JSON.stringify(gltf), "utf8");
  json = Buffer.concat([json, Buffer.alloc((4 - (json.length % 4)) % 4, 0x20)]);
  const bin = Buffer.concat([binary, Buffer.alloc((4 - (binary.length % 4)) % 4, 0)]);
  const header = Buffer.alloc(12);
  const total = 12 + 8 + json.length + 8 + bin.length;
  header.writeUInt32LE(0x46546c67, 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(total, 8);
  const jsonHeader = Buffer.alloc(8);
  jsonHeader.writeUInt32LE(json.length, 0);
  jsonHeader.writeUInt32LE(0x4e4f534a, 4);
  const binHeader = Buffer.alloc(8);
  binHeader.writeUInt32LE(bin.length, 0);
  binHeader.writeUInt32LE(0x004e4942, 4);
  return Buffer.concat([header, jsonHeader, json, binHeader, bin]);
}

const kVariants = {
  two_bone: "valid",
  broken_ibm_count: "broken_ibm_count",
  broken_ibm_missing: "broken_ibm_missing",
  broken_joint_index: "broken_joint_index",
  broken_anim_count: "broken_anim_count",
  static_skin: "static_skin",
  no_animation: "no_animation",
};

async function main() {
  const outDir = process.argv[2];
  if (!outDir) {
    process.stdout.write(`${JSON.stringify({ check: "make_test_glb", ok: false, error: "usage: node make_test_glb.mjs OUT_DIR" })}\n`);
    process.exit(2);
  }
  await mkdir(outDir, { recursive: true });
  const files = {};
  for (const [name, variant] of Object.entries(kVariants)) {
    const { gltf, binary } = buildAsset(variant);
    const file = path.join(path.resolve(outDir), `${name}.glb`);
    await writeFile(file, packGlb(gltf, binary));
    files[name] = file;
  }
  process.stdout.write(`${JSON.stringify({ check: "make_test_glb", ok: true, files })}\n`);
}

main().catch((error) => {
  process.stdout.write(`${JSON.stringify({ check: "make_test_glb", ok: false, error: String(error?.stack ?? error) })}\n`);
  process.exit(2);
});
