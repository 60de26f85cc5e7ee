// Minimal PNG reader and image statistics for the viewer checks (Node built-ins only, so the
// view3dscene check works without node_modules).

import { inflateSync } from "node:zlib";

const kSignature = Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);

// Channels per pixel for each PNG colour type.
const kChannels = { 0: 1, 2: 3, 3: 1, 4: 2, 6: 4 };

function paeth(a, b, c) {
  const p = a + b - c;
  const pa = Math.abs(p - a);
  const pb = Math.abs(p - b);
  const pc = Math.abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Decodes a non-interlaced PNG (bit depth 8 or 16) into {width, height, rgba: Uint8Array}.
// Throws an Error that names the file's problem when the PNG is something we do not read.
export function decodePng(buffer) {
  if (buffer.length < 8 || !buffer.subarray(0, 8).equals(kSignature)) throw new Error("not a PNG file (bad signature)");
  let offset = 8;
  let header = null;
  let palette = null;
  let transparency = null;
  const idat = [];
  while (offset + 8 <= buffer.length) {
    const length = buffer.readUInt32BE(offset);
    const type = buffer.toString("latin1", offset + 4, offset + 8);
    const data = buffer.subarray(offset + 8, offset + 8 + length);
    offset += 12 + length;
    if (type === "IHDR") {
      header = {
        width: data.readUInt32BE(0),
        height: data.readUInt32BE(4),
        bitDepth: data[8],
        colourType: data[9],
        interlace: data[12],
      };
    } else if (type === "PLTE") {
      palette = data;
    } else if (type === "tRNS") {
      transparency = data;
    } else if (type === "IDAT") {
      idat.push(data);
    } else if (type === "IEND") {
      break;
    }
  }
  if (!header) throw new Error("PNG has no IHDR chunk");
  const { width, height, bitDepth, colourType, interlace } = header;
  if (interlace !== 0) throw new Error("interlaced PNG is not supported by this reader");
  if (bitDepth !== 8 && bitDepth !== 16) throw new Error(`PNG bit depth ${bitDepth} is not supported by this reader`);
  const channels = kChannels[colourType];
  if (!channels) throw new Error(`PNG colour type ${colourType} is unknown`);
  if (colourType === 3 && !palette) throw new Error("palette PNG without PLTE chunk");
  const bytesPerPixel = (channels * bitDepth) / 8;
  const stride = width * bytesPerPixel;
  const raw = inflateSync(Buffer.concat(idat));
  if (raw.length < height * (stride + 1)) throw new Error("PNG image data is truncated");

  // Undo the per-row filters (PNG spec section 9).
  const pixels = new Uint8Array(height * stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const row = pixels.subarray(y * stride, (y + 1) * stride);
    const prev = y > 0 ? pixels.subarray((y - 1) * stride, y * stride) : null;
    for (let x = 0; x < stride; ++x) {
      const a = x >= bytesPerPixel ? row[x - bytesPerPixel] : 0;
      const b = prev ? prev[x] : 0;
      const c = prev && x >= bytesPerPixel ? prev[x - bytesPerPixel] : 0;
      let value = src[x];
      if (filter === 1) value += a;
      else if (filter === 2) value += b;
      else if (filter === 3) value += (a + b) >> 1;
      else if (filter === 4) value += paeth(a, b, c);
      else if (filter !== 0) throw new Error(`PNG row ${y} has unknown filter ${filter}`);
      row[x] = value & 0xff;
    }
  }

  // Convert to 8-bit RGBA; 16-bit samples keep their high byte.
  const rgba = new Uint8Array(width * height * 4);
  const step = bitDepth / 8;
  for (let i = 0; i < width * height; ++i) {
    const base = i * bytesPerPixel;
    const sample = (k) => pixels[base + k * step];
    let r, g, b, alpha = 255;
    if (colourType === 0) {
      r = g = b = sample(0);
    } else if (colourType === 2) {
      r = sample(0);
      g = sample(1);
      b = sample(2);
    } else if (colourType === 3) {
      const index = pixels[base];
      r = palette[index * 3];
      g = palette[index * 3 + 1];
      b = palette[index * 3 + 2];
      if (transparency && index < transparency.length) alpha = transparency[index];
    } else if (colourType === 4) {
      r = g = b = sample(0);
      alpha = sample(1);
    } else {
      r = sample(0);
      g = sample(1);
      b = sample(2);
      alpha = sample(3);
    }
    rgba.set([r, g, b, alpha], i * 4);
  }
  return { width, height, rgba };
}

function packColour(rgba, i) {
  return ((rgba[i * 4] << 16) | (rgba[i * 4 + 1] << 8) | rgba[i * 4 + 2]) >>> 0;
}

function colourDistance(a, b, i) {
  return Math.max(
    Math.abs(a[i * 4] - b[i * 4]),
    Math.abs(a[i * 4 + 1] - b[i * 4 + 1]),
    Math.abs(a[i * 4 + 2] - b[i * 4 + 2]),
  );
}

// Statistics of one image: size, distinct colours, the dominant (background) colour and the
// fraction of pixels that differ from it by more than `tolerance` (0..255 per channel).
export function imageStats(image, tolerance = 8) {
  const count = image.width * image.height;
  const histogram = new Map();
  for (let i = 0; i < count; ++i) {
    const key = packColour(image.rgba, i);
    histogram.set(key, (histogram.get(key) ?? 0) + 1);
  }
  let dominant = 0;
  let dominantCount = -1;
  for (const [key, n] of histogram) {
    if (n > dominantCount) {
      dominant = key;
      dominantCount = n;
    }
  }
  const background = [(dominant >> 16) & 0xff, (dominant >> 8) & 0xff, dominant & 0xff];
  let foreground = 0;
  for (let i = 0; i < count; ++i) {
    const d = Math.max(
      Math.abs(image.rgba[i * 4] - background[0]),
      Math.abs(image.rgba[i * 4 + 1] - background[1]),
      Math.abs(image.rgba[i * 4 + 2] - background[2]),
    );
    if (d > tolerance) ++foreground;
  }
  return {
    width: image.width,
    height: image.height,
    distinctColours: histogram.size,
    background: `#${dominant.toString(16).padStart(6, "0")}`,
    foregroundFraction: count ? foreground / count : 0,
  };
}

// Fraction of pixels whose colour differs by more than `tolerance` between two same-size images.
export function changedFraction(first, second, tolerance = 24) {
  if (first.width !== second.width || first.height !== second.height) {
    throw new Error(`images differ in size: ${first.width}x${first.height} vs ${second.width}x${second.height}`);
  }
  const count = first.width * first.height;
  let changed = 0;
  for (let i = 0; i < count; ++i) {
    if (colourDistance(first.rgba, second.rgba, i) > tolerance) ++changed;
  }
  return count ? changed / count : 0;
}
