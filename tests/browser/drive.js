// Drives Debian's chromium (never a downloaded browser) with playwright-core for g1cc's viewer
// and report tests. Usage: node drive.js viewer|notebook|report URL OUTPUT_FOLDER; prints a JSON
// summary. "notebook": a page holding the viewer in an iframe, as a Jupyter cell does.
const { chromium } = require("playwright-core");
const [kind, url, out] = process.argv.slice(2);
const ARGS = ["--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
  "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run"];

(async () => {
  const browser = await chromium.launch({ executablePath: "/usr/bin/chromium", args: ARGS });
  const page = await browser.newPage({ viewport: { width: 900, height: 700 } });
  const errors = [];
  const failed = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("requestfailed", (r) => failed.push(r.url().slice(0, 80)));
  page.on("response", (r) => { if (r.status() >= 400) failed.push(`${r.status()} ${r.url().slice(0, 80)}`); });
  await page.goto(url, { waitUntil: "load" });
  const summary = { errors, failed };
  if (kind === "viewer") {
    await page.waitForFunction(() => window.G1CC_READY === true, null, { timeout: 60000 });
    await page.locator("#view").screenshot({ path: `${out}/isophotes.png` });
    await page.selectOption("#mode", "5");
    await page.locator("#view").screenshot({ path: `${out}/patches.png` });
    const box = await page.locator("#view").boundingBox();
    await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
    summary.pick = await page.locator("#pick").textContent();
  } else if (kind === "notebook") {
    const frame = page.frames().find((f) => f !== page.mainFrame());
    await frame.waitForFunction(() => window.G1CC_READY === true, null, { timeout: 60000 });
    await page.locator("iframe").screenshot({ path: `${out}/notebook.png` });
    await frame.selectOption("#mode", "5");
    await page.locator("iframe").screenshot({ path: `${out}/notebook_patches.png` });
  } else {
    summary.images = await page.evaluate(() => Array.from(document.images).map((i) => [i.complete, i.naturalWidth]));
  }
  console.log(JSON.stringify(summary));
  await browser.close();
})().catch((error) => { console.error(String(error)); process.exit(1); });
