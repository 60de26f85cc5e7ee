#!/usr/bin/env node
// Writes defective copies of an X3D HAnim file so the checks are shown to fail on them (a check
// that cannot fail is a defect). Each mutation must apply, or the script stops with exit 2.
// Prints one JSON line listing the files.
//
// usage: node make_variants.mjs SOURCE.x3d OUT_DIR
//   <stem>_nojoints.x3d    the HAnimHumanoid joints field emptied: X_ITE no longer skins
//   <stem>_copycoord.x3d   the skin Shape gets a copy of skinCoord instead of USE: view3dscene no longer skins
//   <stem>_invalid.x3d     an attribute the X3D 4.0 schema does not know, on HAnimHumanoid
//   <stem>_empty.x3d       a valid scene with only a Background: nothing to draw

import { mkdir, readFile, writeFile } from "node:fs/promises";
import path from "node:path";

function fail(message) {
  process.stdout.write(`${JSON.stringify({ check: "make_variants", ok: false, error: message })}\n`);
  process.exit(2);
}

// Applies `replace` to `text`, requiring that the pattern matched at least once.
function mutate(text, pattern, replace, what) {
  let count = 0;
  const out = text.replace(pattern, (...match) => {
    ++count;
    return typeof replace === "function" ? replace(...match) : replace;
  });
  if (!count) fail(`cannot make the ${what} variant: pattern ${pattern} not found in the source`);
  return out;
}

async function main() {
  const [source, outDir] = process.argv.slice(2);
  if (!source || !outDir) fail("usage: node make_variants.mjs SOURCE.x3d OUT_DIR");
  const text = await readFile(source, "utf8").catch(() => fail(`${source} cannot be read`));
  await mkdir(outDir, { recursive: true });
  const stem = path.basename(source).replace(/\.[^.]+$/, "");
  const files = {};
  const write = async (name, content) => {
    const file = path.join(path.resolve(outDir), `${stem}_${name}.x3d`);
    await writeFile(file, content);
    files[name] = file;
  };

  await write("nojoints", mutate(text, /\s*<HAnimJoint\s+USE='[^']*'\s+containerField='joints'\s*\/>/g, "", "nojoints"));

  const def = /<Coordinate\s+DEF='([^']+)'[^>]*\spoint='([^']*)'[^>]*\/>/.exec(text);
  if (!def) fail("cannot make the copycoord variant: no <Coordinate DEF=... point=...> in the source");
  const [, defName, points] = def;
  const use = new RegExp(`<Coordinate\\s+USE='${defName}'\\s*/>`, "g");
  await write("copycoord", mutate(text, use, `<Coordinate point='${points}'/>`, "copycoord"));

  await write("invalid", mutate(text, /<HAnimHumanoid\s/, "<HAnimHumanoid stationBogusField='1' ", "invalid"));

  await write("empty", mutate(text, /<Scene>[\s\S]*<\/Scene>/, "<Scene><Background skyColor='1 1 1'/></Scene>", "empty"));

  process.stdout.write(`${JSON.stringify({ check: "make_variants", ok: true, source: path.resolve(source), files })}\n`);
}

main().catch((error) => fail(String(error?.stack ?? error)));
