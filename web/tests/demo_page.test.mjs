// The demo page in Debian's headless Chromium, driven by playwright-core:
// a page written by `rig demo` loads from disk with no console errors, its 3D
// view draws and moves, its trace holds every sample of the record, and the
// scrubber moves the cursor; `rig demo --serve` reruns the scene when a
// slider moves, listens on 127.0.0.1 only, refuses paths outside its
// directory and stops on Ctrl-C.
//
// usage: node demo_page.test.mjs RIG_BINARY SCENE.yaml WORK_DIR
import { spawn, execFileSync } from "node:child_process";
import fs from "node:fs";
import net from "node:net";
import os from "node:os";
import path from "node:path";
import { chromium } from "playwright-core";

const [rig, scene, work] = process.argv.slice(2);
if (!rig || !scene || !work) {
  console.error("usage: node demo_page.test.mjs RIG_BINARY SCENE.yaml WORK_DIR");
  process.exit(2);
}
let failures = 0;
function check(ok, what, detail = "") {
  console.log(`${ok ? "ok  " : "FAIL"} ${what}${detail ? ": " + detail : ""}`);
  if (!ok) failures++;
}
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

async function waitFor(page, fn, arg, ms, what) {
  try {
    await page.waitForFunction(fn, arg, { timeout: ms, polling: 100 });
    return true;
  } catch {
    check(false, what, "timed out after " + ms / 1000 + " s");
    return false;
  }
}

// The 3D view's pixels: how many differ from its background.
const drawnPixels = () => {
  const v = document.querySelector(".panel .view");
  const c = document.createElement("canvas");
  c.width = v.width; c.height = v.height;
  const g = c.getContext("2d");
  g.drawImage(v, 0, 0);
  const d = g.getImageData(0, 0, c.width, c.height).data;
  let n = 0;
  for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - 250) + Math.abs(d[i + 1] - 250) + Math.abs(d[i + 2] - 250) > 30) n++;
  return n;
};

fs.rmSync(work, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist"],
});

// --- a page from disk ---
{
  execFileSync(rig, ["demo", scene, "--out", work, "-q"], { stdio: "inherit" });
  const file = path.join(work, "demo.html");
  const size = fs.statSync(file).size;
  check(size > 10000 && size < 20e6, "the page is written and under 20 MB", (size / 1e6).toFixed(2) + " MB");
  const page = await browser.newPage({ viewport: { width: 1100, height: 900 } });
  const errors = [], requests = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("request", (r) => { if (!r.url().startsWith("file:") && !r.url().startsWith("data:")) requests.push(r.url()); });
  await page.goto("file://" + file);
  await waitFor(page, () => window.rigDemo && window.rigDemo.panels().length === 1, null, 20000, "the page starts");
  const info = (await page.evaluate(() => window.rigDemo.panels()))[0];
  // The record: pre_record + steps x (pour + wait) at the sample rate.
  const run = JSON.parse(await page.evaluate(() => document.getElementById("rig-runs").textContent))[0];
  const pour = run.step_mass / run.flux;
  const expected = Math.round((run.pre_record + run.steps.length * (pour + 0.4)) * run.sample_rate);
  check(Math.abs(info.samples - expected) <= 2, "the trace holds every sample", `${info.samples} points, expected ${expected}`);
  check(info.frames > 20, "the run has frames at about 30 per simulated second", `${info.frames} frames`);
  await page.evaluate(() => { window.rigDemo.pause(); window.rigDemo.setTime(0.5); });
  await sleep(400);
  const drawn = await page.evaluate(drawnPixels);
  check(drawn > 2000, "the 3D view draws the tube and the grains", `${drawn} pixels off the background`);
  const shotA = await page.locator(".panel .view").screenshot();
  await page.evaluate(() => window.rigDemo.setTime(1.0));
  await sleep(400);
  const shotB = await page.locator(".panel .view").screenshot();
  check(!shotA.equals(shotB), "the 3D view changes between two times");
  const grains = (await page.evaluate(() => window.rigDemo.panels()))[0].grains;
  check(grains >= 40, "the grains poured by t = 1 s are shown", `${grains}`);
  // The scrubber moves the clock and the cursor: 90 % of the way is 90 % of the record.
  await page.evaluate(() => window.rigDemo.setTime(0));
  await sleep(300);
  const before = (await page.evaluate(() => window.rigDemo.panels()))[0].cursorX;
  await page.locator("#scrub").fill("900");
  await sleep(300);
  const t = await page.evaluate(() => window.rigDemo.time);
  const after = (await page.evaluate(() => window.rigDemo.panels()))[0].cursorX;
  const end = -run.pre_record + info.samples / run.sample_rate, want = -run.pre_record + 0.9 * (end + run.pre_record);
  check(Math.abs(t - want) < 0.01 && after > before + 100, "the scrubber moves the time and the cursor",
        `t = ${t.toFixed(3)} s (expected ${want.toFixed(3)}), cursor ${before.toFixed(0)} -> ${after.toFixed(0)} px`);
  // The cases' wall force against h/d on one small plot under the panels.
  const summaryInk = await page.evaluate(() => {
    const c = document.getElementById("summary_plot"), d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - d[i + 2]) > 60) n++;
    return n;
  });
  check(summaryInk > 100, "the summary plot draws the wall force against h/d", `${summaryInk} coloured pixels`);
  // The load carried grows with depth in the bed at the record's end.
  await page.evaluate(() => window.rigDemo.setTime(1e9));
  await sleep(300);
  const [low, high] = (await page.evaluate(() => window.rigDemo.panels()))[0].loadByHeight;
  check(low > 1.5 * high, "the load carried grows with depth in the resting bed",
        `lowest third ${low.toFixed(2)}, highest third ${high.toFixed(2)} own weights`);
  // The whole column in view: the tube's top and every step's release point.
  const framing = (await page.evaluate(() => window.rigDemo.panels()))[0];
  check(framing.topInView && framing.releaseInView, "the tube's top and the release point are in the 3D view",
        `top ${framing.topInView}, release ${framing.releaseInView}`);
  await page.evaluate(() => window.rigDemo.setTime(1.0));
  await sleep(300);
  // Colour by the load carried redraws the grains.
  await page.selectOption("#colour", "load");
  await sleep(300);
  const shotC = await page.locator(".panel .view").screenshot();
  check(!shotC.equals(await page.locator(".panel .view").screenshot()) || !shotC.equals(shotB), "colouring by the load carried redraws");
  check(errors.length === 0, "no console errors", errors.join(" | "));
  check(requests.length === 0, "no network requests", requests.join(" "));
  await page.close();
}

// --- the colouring by load on a deeper bed (the high_pour preset, 8 layers) ---
{
  const dir = path.join(work, "high_pour");
  execFileSync(rig, ["demo", "high_pour", "--out", dir, "-q"], { stdio: "inherit" });
  const page = await browser.newPage({ viewport: { width: 1100, height: 900 } });
  await page.goto("file://" + path.join(dir, "demo.html"));
  await waitFor(page, () => window.rigDemo && window.rigDemo.panels().length === 1, null, 20000, "the preset's page starts");
  await page.evaluate(() => { window.rigDemo.pause(); window.rigDemo.setTime(1e9); });
  // The colouring by load, read off the drawn view of the bed close up: at
  // the centres of the front row of grains, the lowest third of the resting
  // bed is drawn lighter (the scale runs from dark purple to yellow) than the
  // highest third.
  await page.selectOption("#colour", "load");
  await page.selectOption("#framing", "bed");
  await sleep(400);
  const luma = await page.evaluate(() => {
    const view = document.querySelector(".panel .view"), c = document.createElement("canvas");
    c.width = view.width; c.height = view.height;
    const g = c.getContext("2d");
    g.drawImage(view, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    const [low, high] = window.rigDemo.panels()[0].grainPixels;
    const mean = (pts) => {
      let w = 0, n = 0;
      for (const [x, y] of pts) {
        if (x < 0 || y < 0 || x >= c.width || y >= c.height) continue;
        const i = 4 * (y * c.width + x);
        w += 0.299 * d[i] + 0.587 * d[i + 1] + 0.114 * d[i + 2];
        n++;
      }
      return n ? w / n : NaN;
    };
    return [mean(low), mean(high), low.length, high.length];
  });
  check(luma[0] > luma[1] + 20, "coloured by load, the drawn bed is lighter at the bottom than at the top",
        `luma: lowest third ${luma[0].toFixed(0)}, highest third ${luma[1].toFixed(0)} (${luma[2]}, ${luma[3]} grains)`);
  await page.close();
}

// --- live mode ---
{
  // A port the system says is free (a fixed or pid-derived one can be taken).
  const port = await new Promise((resolve, reject) => {
    const probe = net.createServer();
    probe.on("error", reject);
    probe.listen(0, "127.0.0.1", () => { const p = probe.address().port; probe.close(() => resolve(p)); });
  });
  const server = spawn(rig, ["demo", scene, "--serve", "--port", String(port), "--out", work], { stdio: ["ignore", "pipe", "inherit"] });
  let out = "";
  server.stdout.on("data", (d) => { out += d; });
  for (let k = 0; k < 100 && !out.includes("serving"); k++) await sleep(100);
  check(out.includes("http://127.0.0.1:" + port), "the server says where it listens", out.trim());
  // Listening on loopback only: /proc/net/tcp lists the port at 127.0.0.1 (0100007F).
  const hex = port.toString(16).toUpperCase().padStart(4, "0");
  const listening = fs.readFileSync("/proc/net/tcp", "utf8").split("\n").filter((l) => l.includes(":" + hex + " ") && l.includes(" 0A "));
  check(listening.length === 1 && listening[0].includes("0100007F:" + hex), "it listens on 127.0.0.1 alone", listening.join(" / ").trim());
  const outside = Object.values(os.networkInterfaces()).flat().find((i) => i && i.family === "IPv4" && !i.internal);
  if (outside) {
    const refused = await new Promise((resolve) => {
      const s = net.connect(port, outside.address);
      s.on("connect", () => { s.destroy(); resolve(false); });
      s.on("error", () => resolve(true));
    });
    check(refused, "it refuses a connection on " + outside.address);
  }
  // Paths outside the served directory, raw (no client-side normalisation).
  for (const p of ["/../../../../etc/passwd", "/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "/..%2f..%2f..%2fetc/passwd"]) {
    const status = await new Promise((resolve) => {
      const s = net.connect(port, "127.0.0.1", () => s.write(`GET ${p} HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n`));
      let reply = "";
      s.on("data", (d) => { reply += d; });
      s.on("end", () => resolve(reply.split(" ")[1]));
      s.on("error", () => resolve("error"));
    });
    check(status !== "200", "it refuses " + p, "status " + status);
  }
  fs.writeFileSync(path.join(work, "inside.txt"), "inside\n");
  const inside = await fetch(`http://127.0.0.1:${port}/inside.txt`);
  check(inside.status === 200 && (await inside.text()) === "inside\n", "it serves a file inside its directory");
  const bad = await fetch(`http://127.0.0.1:${port}/api/run?pour_height=0.02&wall_friction=0.3&restitution=7&flux=0.01`, { method: "POST" });
  check(bad.status === 400 && (await bad.text()).includes("restitution"), "it refuses a slider value out of range, naming it");
  const bare = await fetch(`http://127.0.0.1:${port}/api/run`, { method: "POST" });
  const bareText = await bare.text();
  check(bare.status >= 400 && bare.status < 500 && bareText.includes("error"), "a POST with nothing in it is refused with a reason",
        `${bare.status} ${bareText.slice(0, 80)}`);

  const page = await browser.newPage({ viewport: { width: 1100, height: 900 } });
  const errors = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto(`http://127.0.0.1:${port}/`);
  if (await waitFor(page, () => window.rigDemo && window.rigDemo.runId >= 1, null, 60000, "the first live run arrives")) {
    const first = (await page.evaluate(() => window.rigDemo.panels()))[0];
    // The scene's own values on the sliders (tiny_demo: release 6 cm, wall friction 0.3, restitution 0.5, 10 g/s).
    const start = await page.evaluate(() => ["s_pour", "s_wallmu", "s_rest", "s_flux"].map((id) => +document.getElementById(id).value));
    check(Math.abs(start[0] - 6) < 0.26 && Math.abs(start[1] - 0.3) < 0.026 && Math.abs(start[2] - 0.5) < 0.026 && Math.abs(start[3] - 10) < 0.6,
          "the sliders start at the scene's values", start.join(", "));
    const placeholder = await page.evaluate(() => document.getElementById("panels").textContent.includes("waiting for the first run"));
    check(!placeholder, "the placeholder goes when the first run arrives");
    await page.evaluate(() => { const s = document.getElementById("s_rest"); s.value = "0.9"; s.dispatchEvent(new Event("input")); });
    await page.evaluate(() => { const s = document.getElementById("s_pour"); s.value = "2"; s.dispatchEvent(new Event("input")); });
    if (await waitFor(page, () => window.rigDemo.runId >= 2, null, 60000, "a slider change brings a new run")) {
      const second = (await page.evaluate(() => window.rigDemo.panels()))[0];
      check(second.checksum !== first.checksum, "the new run's trace differs", `${first.checksum} -> ${second.checksum}`);
      const title = await page.evaluate(() => document.querySelector(".panel h2").textContent);
      check(title.includes("2.0 cm") && title.includes("restitution 0.90"), "the title follows the sliders' run", title);
    }
  }
  check(errors.length === 0, "no console errors in live mode", errors.join(" | "));
  await page.close();
  server.kill("SIGINT");
  const code = await new Promise((resolve) => {
    const timer = setTimeout(() => resolve("still running after 10 s"), 10000);
    server.on("exit", (c) => { clearTimeout(timer); resolve(c); });
  });
  check(code === 0, "Ctrl-C stops the server cleanly", "exit " + code);
}

await browser.close();

// --- the same page in a browser without WebGL: a message instead of the 3D view, the traces and the table still drawn ---
{
  const bare = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-webgl", "--disable-webgl2", "--disable-3d-apis", "--disable-gpu"],
  });
  const page = await bare.newPage({ viewport: { width: 1100, height: 900 } });
  const errors = [];
  page.on("pageerror", (e) => errors.push(String(e)));
  await page.goto("file://" + path.join(work, "demo.html"));
  await waitFor(page, () => window.rigDemo && window.rigDemo.panels().length === 1, null, 20000, "without WebGL: the page starts");
  const note = await page.evaluate(() => (document.querySelector(".panel .no-webgl") || {}).textContent || "");
  check(note.includes("3D view needs WebGL"), "without WebGL: the message stands in the 3D view's place", note.slice(0, 80));
  const rows = await page.evaluate(() => document.querySelectorAll(".panel .steps tr").length);
  check(rows >= 2, "without WebGL: the step table is drawn", `${rows} rows`);
  const traced = await page.evaluate(() => {
    const c = document.querySelector(".panel .trace"), d = c.getContext("2d").getImageData(0, 0, c.width, c.height).data;
    let n = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i + 3] > 0 && Math.abs(d[i] - d[i + 2]) > 40) n++;
    return n;
  });
  check(traced > 200, "without WebGL: the traces are drawn", `${traced} coloured pixels`);
  check(errors.length === 0, "without WebGL: no uncaught errors", errors.join(" | "));
  await bare.close();
}

console.log(failures ? `${failures} check(s) failed` : "all checks passed");
process.exit(failures ? 1 : 0);
