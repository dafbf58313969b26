// Drives Debian's chromium (never a downloaded browser) with playwright-core for g1cc's viewer
// and report tests. Usage: node drive.js viewer|edit|notebook|report URL OUTPUT_FOLDER [ARGS_JSON];
// prints a JSON summary. "viewer": every mode, a pick, the sample slider, and the GPU's positions
// at a k×k grid per patch (ARGS_JSON {"k": k}); "edit": a served page, one cage vertex moved
// through the server (ARGS_JSON {"k", "vertex", "position"}), positions before and after;
// "screens": screenshots of ARGS_JSON's {"modes"} only; "positions": the GPU's positions only; "frames": load-to-first-frame and milliseconds a frame at each of ARGS_JSON's {"samples"};
// "notebook": a page holding the viewer in an iframe, as a Jupyter cell does.
const fs = require("fs");
const { chromium } = require("playwright-core");
const [kind, url, out, argsJson] = process.argv.slice(2);
const args = argsJson ? JSON.parse(argsJson) : {};
const ARGS = ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
  "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"];
const MODES = ["shaded", "isophotes", "zebra", "gauss", "mean", "patches"];

(async () => {
  const browser = await chromium.launch({ executablePath: "/usr/bin/chromium", args: ARGS });
  const page = await browser.newPage({ viewport: { width: 900, height: 700 } });
  const errors = [];
  const failed = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("requestfailed", (r) => failed.push(`${r.url().slice(0, 80)} ${r.failure() ? r.failure().errorText : ""}`.trim()));
  page.on("response", (r) => { if (r.status() >= 400) failed.push(`${r.status()} ${r.url().slice(0, 80)}`); });
  await page.goto(url, { waitUntil: "load" });
  const summary = { errors, failed };
  const ready = async (frame) => {
    await frame.waitForFunction(() => window.G1CC_READY === true || document.getElementById("pick").textContent.startsWith("error"),
      null, { timeout: 120000 });
    summary.status = await frame.locator("#pick").textContent();
    summary.firstFrameMs = await frame.evaluate(() => window.G1CC_FIRST_FRAME_MS);
  };
  if (kind === "viewer") {
    await ready(page);
    const view = page.locator("#view");
    for (let m = 0; m < MODES.length; m++) {
      await page.selectOption("#mode", String(m));
      await view.screenshot({ path: `${out}/${MODES[m]}.png` });
    }
    await page.selectOption("#mode", "1");
    const box = await view.boundingBox();
    await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
    summary.pick = await page.locator("#pick").textContent();
    summary.picked = await page.evaluate(([x, y]) => window.G1CC_VIEWER.pick(x, y), [box.x + box.width / 2, box.y + box.height / 2]);
    summary.samples = [await page.evaluate(() => window.G1CC_VIEWER.samples())];
    await page.locator("#samples").fill("3");
    summary.samples.push(await page.evaluate(() => window.G1CC_VIEWER.samples()));
    await view.screenshot({ path: `${out}/samples3.png` });
    await page.locator("#samples").fill("24");
    summary.samples.push(await page.evaluate(() => window.G1CC_VIEWER.samples()));
    await view.screenshot({ path: `${out}/samples24.png` });
    summary.positions = await page.evaluate((k) => window.G1CC_VIEWER.positions(k), args.k || 3);
  } else if (kind === "screens") {
    await ready(page);
    for (const mode of args.modes) {
      await page.selectOption("#mode", String(MODES.indexOf(mode)));
      await page.locator("#view").screenshot({ path: `${out}/${mode}.png`, timeout: 300000 });
    }
  } else if (kind === "positions") {
    await ready(page);
    summary.positions = await page.evaluate((k) => window.G1CC_VIEWER.positions(k), args.k);
  } else if (kind === "frames") {
    await ready(page);
    summary.renderer = await page.evaluate(() => {
      const gl = document.createElement("canvas").getContext("webgl2");
      const info = gl && gl.getExtension("WEBGL_debug_renderer_info");
      return info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : "unknown";
    });
    summary.frameMs = {};
    for (const k of args.samples || [8]) {
      await page.evaluate((k) => window.G1CC_VIEWER.setSamples(k), k);
      summary.frameMs[k] = await page.evaluate((n) => window.G1CC_VIEWER.frameTime(n), args.frames || 10);
    }
  } else if (kind === "edit") {
    await ready(page);
    summary.before = await page.evaluate((k) => window.G1CC_VIEWER.positions(k), args.k);
    await page.evaluate(([v, p]) => window.G1CC_VIEWER.move(v, p), [args.vertex, args.position]);
    summary.after = await page.evaluate((k) => window.G1CC_VIEWER.positions(k), args.k);
    await page.locator("#view").screenshot({ path: `${out}/edited.png` });
    // Dragging another cage vertex 40 pixels with the mouse: the page sends it on release.
    const start = await page.evaluate((v) => window.G1CC_VIEWER.cageVertex(v), args.dragged);
    await page.mouse.move(start.screen[0], start.screen[1]);
    await page.mouse.down();
    await page.mouse.move(start.screen[0] + 20, start.screen[1] - 10, { steps: 4 });
    await page.mouse.move(start.screen[0] + 40, start.screen[1] - 20, { steps: 4 });
    await page.mouse.up();
    await page.evaluate(() => window.G1CC_VIEWER.edited());
    summary.dragged = { from: start.position, to: (await page.evaluate((v) => window.G1CC_VIEWER.cageVertex(v), args.dragged)).position };
    summary.afterDrag = await page.evaluate((k) => window.G1CC_VIEWER.positions(k), args.k);
    // The test's server moves a vertex from Python when asked (ARGS_JSON {"pythonMove": path});
    // the page's "reload" fetches the nets.
    if (args.pythonMove) {
      await page.evaluate(async (u) => { const r = await fetch(u, { method: "POST", body: "{}" }); const text = await r.text(); if (!r.ok) throw new Error(text); }, args.pythonMove);
      await page.evaluate(() => window.G1CC_VIEWER.reload());
      summary.afterReload = await page.evaluate((k) => window.G1CC_VIEWER.positions(k), args.k);
    }
  } else if (kind === "notebook") {
    const frame = page.frames().find((f) => f !== page.mainFrame());
    await ready(frame);
    await page.locator("iframe").screenshot({ path: `${out}/notebook.png` });
    await frame.selectOption("#mode", "5");
    await page.locator("iframe").screenshot({ path: `${out}/notebook_patches.png` });
  } else {
    summary.images = await page.evaluate(() => Array.from(document.images).map((i) => [i.complete, i.naturalWidth]));
  }
  fs.writeFileSync(`${out}/summary.json`, JSON.stringify(summary));
  console.log(JSON.stringify({ errors, failed, status: summary.status }));
  await browser.close();
})().catch((error) => { console.error(String(error)); process.exit(1); });
