// How the e2e starts headless Chromium: software rendering, and for WebGPU SwiftShader's Vulkan.

/** Chromium's command-line flags for a run on `mode` ("webgpu" or "webgl2"). */
export function chromiumArgs(mode) {
  const args = [
    "--no-sandbox", "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--no-first-run", "--enable-unsafe-swiftshader", "--enable-precise-memory-info",
  ];
  if (mode === "webgpu") {
    args.push("--enable-unsafe-webgpu", "--enable-features=Vulkan", "--use-vulkan=swiftshader", "--use-angle=swiftshader");
  }
  return args;
}
