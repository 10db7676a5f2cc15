// Screenshots of demo pages for docs/demo/: each PAGE.html at a time late in
// its first step, the whole page, in Debian's headless Chromium.
// usage: node screenshots.mjs TIME_S OUT.png PAGE.html [OUT2.png PAGE2.html ...]
import { chromium } from "playwright-core";

const [time, ...pairs] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
});
for (let k = 0; k + 1 < pairs.length; k += 2) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 1000 } });
  await page.goto("file://" + pairs[k + 1], { waitUntil: "domcontentloaded", timeout: 120000 });
  await page.waitForFunction(() => window.rigDemo && window.rigDemo.panels().length > 0, null, { timeout: 120000 });
  await page.evaluate((t) => { window.rigDemo.pause(); window.rigDemo.setTime(t); }, +time);
  await new Promise((r) => setTimeout(r, 800));
  await page.screenshot({ path: pairs[k] });
  console.log("wrote " + pairs[k]);
  await page.close();
}
await browser.close();
