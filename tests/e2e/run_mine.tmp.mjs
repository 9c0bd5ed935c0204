import { chromium } from "playwright-core";
import { inflateSync } from "node:zlib";
import { checkLessonScreens } from "./lesson_screens.mjs";
import { checkKeyboard } from "./keyboard.mjs";
import { axeCheck, checkA11y } from "./a11y.mjs";
const [url, mode, which] = process.argv.slice(2);
const args = ["--no-sandbox", "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run", "--enable-unsafe-swiftshader"];
if (mode === "webgpu") args.push("--enable-unsafe-webgpu", "--enable-features=Vulkan", "--use-vulkan=swiftshader", "--use-angle=swiftshader");
function decodePng(buf) {
  let pos = 8, width = 0, height = 0, colorType = 0; const idat = [];
  while (pos < buf.length) { const len = buf.readUInt32BE(pos); const type = buf.toString("ascii", pos + 4, pos + 8); const data = buf.subarray(pos + 8, pos + 8 + len);
    if (type === "IHDR") { width = data.readUInt32BE(0); height = data.readUInt32BE(4); colorType = data[9]; } if (type === "IDAT") idat.push(data); pos += 12 + len; }
  const bpp = colorType === 6 ? 4 : 3; const raw = inflateSync(Buffer.concat(idat)); const stride = width * bpp; const out = Buffer.alloc(width * height * 4);
  const prev = Buffer.alloc(stride), cur = Buffer.alloc(stride);
  for (let y = 0; y < height; y++) { const f = raw[y * (stride + 1)]; const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; x++) { const a = x >= bpp ? cur[x - bpp] : 0, b = prev[x], c = x >= bpp ? prev[x - bpp] : 0; let v = line[x];
      if (f === 1) v += a; else if (f === 2) v += b; else if (f === 3) v += (a + b) >> 1; else if (f === 4) { const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c); v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c; }
      cur[x] = v & 255; }
    for (let x = 0; x < width; x++) { for (let k = 0; k < 3; k++) out[(y * width + x) * 4 + k] = cur[x * bpp + k]; out[(y * width + x) * 4 + 3] = 255; } cur.copy(prev); }
  return { width, height, data: out };
}
function changedFraction(a, b) { let changed = 0; const n = a.width * a.height;
  for (let i = 0; i < n; i++) { const d = Math.abs(a.data[4 * i] - b.data[4 * i]) + Math.abs(a.data[4 * i + 1] - b.data[4 * i + 1]) + Math.abs(a.data[4 * i + 2] - b.data[4 * i + 2]); if (d > 24) changed++; }
  return changed / n; }
const failures = [];
const check = (ok, what) => { console.log(`${ok ? "ok  " : "FAIL"} [${mode}] ${what}`); if (!ok) failures.push(what); };
const browser = await chromium.launch({ executablePath: "/usr/bin/chromium", headless: true, args });
const ctx = { browser, url, mode, check, decodePng, changedFraction, axe: mode === "webgl2" ? (p, name) => axeCheck(p, name, check) : null };
try {
  if (which.includes("s")) await checkLessonScreens(ctx);
  if (which.includes("k")) await checkKeyboard(ctx);
  if (which.includes("a")) await checkA11y(ctx);
} finally { await browser.close(); }
console.log(`${failures.length} failures`);
