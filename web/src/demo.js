// The page of `rig demo`: for each run, the grains in 3D (three.js) beside the
// wall and base traces, on one clock; in live mode (rig demo --serve) the
// sliders ask the server for a new run and the page swaps it in when ready.
// The runs' format is described in app/demo.hpp.
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const G = 9.81;
const CM = 100; // the scene is drawn in centimetres

function decode(run) {
  const bin = atob(run.data);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  const types = { f64: Float64Array, f32: Float32Array, u32: Uint32Array };
  const a = {};
  for (const [name, [offset, count, type]] of Object.entries(run.arrays)) a[name] = new types[type](bytes.buffer, offset, count);
  return a;
}

// A perceptual blue-green-yellow ramp (after viridis), v in [0, 1].
const RAMP = [[0.267, 0.005, 0.329], [0.229, 0.322, 0.546], [0.128, 0.567, 0.551], [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]];
function ramp(v, out) {
  const x = Math.min(Math.max(v, 0), 1) * (RAMP.length - 1);
  const i = Math.min(Math.floor(x), RAMP.length - 2), f = x - i;
  for (let k = 0; k < 3; k++) out[k] = RAMP[i][k] * (1 - f) + RAMP[i + 1][k] * f;
  return out;
}

// Colour by load: log10(1 + load) over log10(1 + LOAD_MAX), the load in the grain's own weights.
const LOAD_MAX = 50;

// The colour scale of the colouring chosen, with its units.
function drawColourBar(canvas, by, vmax) {
  const g = canvas.getContext("2d"), W = canvas.width, H = canvas.height, bar = 14, c = [0, 0, 0];
  g.clearRect(0, 0, W, H);
  for (let x = 0; x < W; x++) {
    ramp(x / (W - 1), c);
    g.fillStyle = `rgb(${255 * c[0]},${255 * c[1]},${255 * c[2]})`;
    g.fillRect(x, 0, 1, bar);
  }
  g.fillStyle = "#333";
  g.font = "11px sans-serif";
  const label = (v, text) => {
    const x = Math.min(W - g.measureText(text).width, Math.max(0, v * (W - 1) - g.measureText(text).width / 2));
    g.fillText(text, x, H - 4);
  };
  if (by === "load") {
    for (const w of [0, 1, 5, 20]) label(Math.log10(1 + w) / Math.log10(1 + LOAD_MAX), String(w));
    label(1, LOAD_MAX + " own weights");
  } else {
    for (const f of [0, 0.5]) label(f, (f * vmax).toFixed(1));
    label(1, vmax.toFixed(1) + " m/s");
  }
}

// Every panel's F_w,z / (M g) against h/d, DEM (line) and gauges (markers),
// on one small plot: the cases compared step by step.
const CASE_COLOURS = ["#c62828", "#1565c0", "#2e7d32", "#6a1b9a"];
function drawSummary(canvas, runs) {
  if (!canvas) return;
  const g = canvas.getContext("2d"), W = canvas.width, H = canvas.height;
  const left = 56, right = 12, top = 22, bottom = 34;
  g.clearRect(0, 0, W, H);
  g.fillStyle = "#fff"; g.fillRect(0, 0, W, H);
  const pts = runs.flatMap((r) => r.steps.flatMap((s) => [[s.h_over_d, s.dem_wall_norm], [s.h_over_d, s.wall_norm]]));
  if (pts.length === 0) return;
  let x0 = 0, x1 = Math.max(...pts.map((p) => p[0])) * 1.1 || 1;
  let y0 = Math.min(0, ...pts.map((p) => p[1])), y1 = Math.max(0, ...pts.map((p) => p[1]));
  const pad = 0.1 * (y1 - y0 || 0.01); y0 -= pad; y1 += pad;
  const X = (v) => left + (v - x0) / (x1 - x0) * (W - left - right), Y = (v) => top + (y1 - v) / (y1 - y0) * (H - top - bottom);
  g.strokeStyle = "#bbb"; g.strokeRect(left, top, W - left - right, H - top - bottom);
  g.beginPath(); g.moveTo(left, Y(0)); g.lineTo(W - right, Y(0)); g.stroke();
  g.fillStyle = "#333"; g.font = "12px sans-serif";
  g.fillText("F_w,z / (M g) against h/d: DEM (lines), gauges (circles)", left, 14);
  g.fillText("h/d", W - right - 24, H - 8);
  for (const v of [y0 + pad, 0, y1 - pad]) g.fillText(v.toFixed(3), 4, Y(v) + 4);
  for (let v = 0; v <= x1; v += Math.max(1, Math.round(x1 / 5))) g.fillText(String(v), X(v) - 4, H - 20);
  runs.forEach((r, k) => {
    const c = CASE_COLOURS[k % CASE_COLOURS.length];
    g.strokeStyle = c; g.fillStyle = c; g.lineWidth = 2;
    g.beginPath();
    r.steps.forEach((s, i) => { i ? g.lineTo(X(s.h_over_d), Y(s.dem_wall_norm)) : g.moveTo(X(s.h_over_d), Y(s.dem_wall_norm)); });
    g.stroke();
    for (const s of r.steps) { g.beginPath(); g.arc(X(s.h_over_d), Y(s.wall_norm), 3.5, 0, 2 * Math.PI); g.stroke(); }
    g.fillText(r.name, left + 8, top + 16 + 15 * k);
  });
}

// The mean of each run of n values ending at i (shorter at the start).
function movingMean(a, n) {
  const out = new Float32Array(a.length);
  let sum = 0;
  for (let i = 0; i < a.length; i++) {
    sum += a[i];
    if (i >= n) sum -= a[i - n];
    out[i] = sum / Math.min(i + 1, n);
  }
  return out;
}

// The index of the last value <= t in a sorted array (-1 if none).
function lastAtOrBefore(arr, t) {
  let lo = 0, hi = arr.length - 1, best = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (arr[mid] <= t) { best = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return best;
}

class Panel {
  constructor(parent, clock) {
    this.clock = clock;
    this.el = document.createElement("div");
    this.el.className = "panel";
    this.el.innerHTML = '<h2></h2><div class="caption"></div><canvas class="view"></canvas><canvas class="trace"></canvas>' +
      '<div class="legend">grey: gauges (the lab\'s reading, 50 ms means); orange: DEM force (the truth before mounts and gauges); ' +
      'blue bars: the gauges\' step means over each step\'s averaging window; red line: now</div><table class="steps"></table>';
    parent.appendChild(this.el);
    this.title = this.el.querySelector("h2");
    this.caption = this.el.querySelector(".caption");
    this.view = this.el.querySelector(".view");
    this.traceCanvas = this.el.querySelector(".trace");
    // Without WebGL the 3D view gives way to a message; the traces and the table still show.
    try {
      this.renderer = new THREE.WebGLRenderer({ canvas: this.view, antialias: true, preserveDrawingBuffer: true });
      this.renderer.localClippingEnabled = true;
    } catch (e) {
      this.renderer = null;
      const note = document.createElement("div");
      note.className = "no-webgl";
      note.textContent = "3D view needs WebGL, which this browser does not offer (" + (e && e.message ? e.message : e) +
        "). The traces and the table below show the run.";
      this.view.replaceWith(note);
      this.view = note;
    }
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xfafafa);
    this.camera = new THREE.PerspectiveCamera(35, 1, 0.1, 1000);
    this.controls = new OrbitControls(this.camera, this.view);
    this.scene.add(new THREE.AmbientLight(0xffffff, 0.9));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(30, 60, 40);
    this.scene.add(sun);
    this.cutPlane = new THREE.Plane(new THREE.Vector3(0, 0, -1), 0);
    this.colour = [0, 0, 0];
  }

  setRun(run) {
    this.run = run;
    this.a = decode(run);
    this.ranges = null;
    const d = run.particle_diameter, R = run.tube.diameter / 2, L = run.tube.length;
    this.title.textContent = run.name + (run.title && run.title !== run.name ? " (" + run.title + ")" : "");
    for (const o of this.meshes || []) this.scene.remove(o);
    const tubeMat = new THREE.MeshPhysicalMaterial({ color: 0x90a4ae, transparent: true, opacity: 0.28, side: THREE.DoubleSide,
      depthWrite: false, roughness: 0.2, clippingPlanes: this.clock.cut ? [this.cutPlane] : [] });
    this.tubeMat = tubeMat;
    const tube = new THREE.Mesh(new THREE.CylinderGeometry(R * CM, R * CM, L * CM, 64, 1, true), tubeMat);
    tube.position.y = (run.tube.gap + L / 2) * CM;
    const base = new THREE.Mesh(new THREE.CylinderGeometry(1.5 * R * CM, 1.5 * R * CM, 0.4, 48),
      new THREE.MeshLambertMaterial({ color: 0x78909c }));
    base.position.y = -0.2;
    let most = 0;
    for (let f = 0; f + 1 < this.a.frame_start.length; f++) most = Math.max(most, this.a.frame_start[f + 1] - this.a.frame_start[f]);
    const grains = new THREE.InstancedMesh(new THREE.SphereGeometry(1, 14, 10), new THREE.MeshLambertMaterial({ color: 0xffffff }),
      Math.max(1, most));
    grains.count = 0;
    grains.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
    grains.setColorAt(0, new THREE.Color(1, 1, 1));
    this.grains = grains;
    // The release point: a ring of the release radius where this step's
    // grains enter (it rises with the surface when the hopper follows it).
    const ring = new THREE.Mesh(new THREE.TorusGeometry(Math.max(run.release_radius, 0.4 * d) * CM, 0.06 * d * CM + 0.02, 8, 48),
      new THREE.MeshLambertMaterial({ color: 0xe65100 }));
    ring.rotation.x = Math.PI / 2;
    this.releaseRing = ring;
    this.meshes = [tube, base, grains, ring];
    for (const o of this.meshes) this.scene.add(o);
    this.placeRelease(0);
    // Two framings: the whole column, from the base to the tube's top and the
    // highest release point (so that a high and a low pour look different),
    // and the bed close up from the side (its colours layer by layer).
    const top = Math.max((run.tube.gap + L) * CM, ...run.steps.map((s) => s.release_height * CM), 6 * d * CM);
    const fov = (this.camera.fov * Math.PI) / 180, dist = (0.62 * top) / Math.tan(fov / 2) + 2 * R * CM;
    const last = run.steps[run.steps.length - 1];
    const fill = Math.min(L, Math.max(4 * d, last ? last.h_over_d * d : 0.3 * L)) * CM;
    const near = (0.75 * Math.max(fill, 2 * R * CM)) / Math.tan(fov / 2) + 2 * R * CM;
    this.framings = {
      column: { target: [0, 0.5 * top, 0], camera: [0.35 * dist, 0.5 * top + 0.25 * dist, 0.95 * dist] },
      bed: { target: [0, 0.5 * fill, 0], camera: [0.3 * near, 0.5 * fill + 0.2 * near, 0.95 * near] },
    };
    this.frame(this.clock.framing || "column");
    this.vmax = Math.max(0.5, Math.sqrt(2 * G * Math.max(run.release_height, run.pour_height_above_surface || 0)));
    this.mass = this.grainMass();
    this.drawnFrame = -1;
    this.tStart = -run.pre_record;
    this.tEnd = this.tStart + this.a.wall_gauge.length / run.sample_rate;
    this.drawTraceBackground();
    const sign = (v) => (v >= 0 ? "+" : "") + v.toFixed(3);
    this.el.querySelector(".steps").innerHTML = "<tr><th>step</th><th>loaded mass (g)</th><th>h/d</th>" +
      "<th>F<sub>w,z</sub> / (M g), gauges</th><th>F<sub>w,z</sub> / (M g), DEM</th></tr>" +
      run.steps.map((s) => `<tr><td>${s.index}</td><td>${(s.loaded_mass * 1000).toFixed(1)}` +
        (s.short_pour ? ` <span class="warn" title="${s.short_pour}">(${Math.round(100 * s.poured_share)} % poured)</span>` : "") +
        `</td><td>${s.h_over_d.toFixed(1)}</td>` +
        `<td>${sign(s.wall_norm)}</td><td>${sign(s.dem_wall_norm)}</td></tr>`).join("");
  }

  // The mean load carried (in own weights) by the lowest and the highest
  // third of the grains shown at time t: a resting bed's grows with depth.
  loadByHeight(t) {
    const a = this.a, f = lastAtOrBefore(a.frame_time, t);
    if (f < 0) return [0, 0];
    const idx = [];
    for (let k = a.frame_start[f]; k < a.frame_start[f + 1]; k++) idx.push(k);
    idx.sort((u, v) => a.position[3 * u + 2] - a.position[3 * v + 2]);
    const third = Math.max(1, Math.floor(idx.length / 3)), mean = (l) => l.reduce((s, k) => s + a.load[k], 0) / l.length;
    return [mean(idx.slice(0, third)), mean(idx.slice(idx.length - third))];
  }

  // Puts the camera on one of the framings (column, bed).
  frame(name) {
    const f = this.framings[name] || this.framings.column;
    this.controls.target.set(...f.target);
    this.camera.position.set(...f.camera);
    this.controls.update();
  }

  // The ring at the release height of the step under way at time t.
  placeRelease(t) {
    const steps = this.run.steps;
    if (!steps.length) { this.releaseRing.visible = false; return; }
    let s = steps[0];
    for (const q of steps) if (q.start <= t) s = q;
    this.releaseRing.position.set(0, s.release_height * CM, 0);
  }

  // Whether a point (m, the DEM's frame) is inside the 3D view.
  inView(x, y, z) {
    this.camera.updateMatrixWorld();
    const p = new THREE.Vector3(x * CM, z * CM, -y * CM).project(this.camera);
    return Math.abs(p.x) <= 1 && Math.abs(p.y) <= 1 && p.z < 1;
  }

  // Where the centres of the lowest and the highest third of the front row
  // of grains (those against the cut-away half of the tube, which nothing
  // hides) fall in the 3D view's canvas (device pixels), for a test to read
  // their colours.
  grainPixels() {
    const a = this.a, f = this.drawnFrame;
    if (f < 0 || !this.renderer) return [[], []];
    const R = this.run.tube.diameter / 2, cam = this.camera.position, h = Math.hypot(cam.x, cam.z) || 1;
    const ux = cam.x / h, uz = cam.z / h;  // from the axis towards the camera, in the scene's plane
    const idx = [];
    for (let k = a.frame_start[f]; k < a.frame_start[f + 1]; k++) {
      const toward = a.position[3 * k] * ux - a.position[3 * k + 1] * uz;  // scene z is -y
      if (toward > R - 2.2 * a.radius[k]) idx.push(k);
    }
    idx.sort((u, v) => a.position[3 * u + 2] - a.position[3 * v + 2]);
    const third = Math.max(1, Math.floor(idx.length / 3)), W = this.view.width, H = this.view.height;
    const px = (k) => {
      const p = new THREE.Vector3(a.position[3 * k] * CM, a.position[3 * k + 2] * CM, -a.position[3 * k + 1] * CM).project(this.camera);
      return [Math.round((p.x + 1) / 2 * (W - 1)), Math.round((1 - p.y) / 2 * (H - 1))];
    };
    return [idx.slice(0, third).map(px), idx.slice(idx.length - third).map(px)];
  }

  grainMass() {
    const r = this.run, d = r.particle_diameter;
    const s = r.steps[0];
    const f = this.a.frame_start;
    // The mean grain's mass from the first step's load and its grains, else glass.
    if (s && f.length > 1) {
      const i = lastAtOrBefore(this.a.frame_time, s.end);
      const n = i >= 0 ? f[i + 1] - f[i] : 0;
      if (n > 0) return s.loaded_mass / n;
    }
    return 2500 * Math.PI / 6 * d * d * d;
  }

  resize() {
    for (const c of [this.view, this.traceCanvas]) {
      const w = c.clientWidth, h = c.clientHeight, dpr = window.devicePixelRatio || 1;
      if (c === this.view) {
        if (!this.renderer) continue;
        this.renderer.setPixelRatio(dpr);
        this.renderer.setSize(w, h, false);
        this.camera.aspect = w / h;
        this.camera.updateProjectionMatrix();
      } else if (c.width !== Math.round(w * dpr)) {
        c.width = Math.round(w * dpr);
        c.height = Math.round(h * dpr);
        this.drawTraceBackground();
      }
    }
  }

  // Each path's value range for the traces: the 50 ms means of the gauges
  // and of the DEM force, and the step means; the DEM force's impact spikes
  // go past it (clipped, and marked so), and the plateaus stay readable.
  traceRanges() {
    if (this.ranges) return this.ranges;
    const rate = this.run.sample_rate;
    this.smoothed = [this.a.wall_gauge, this.a.base_gauge].map((gauge) => movingMean(gauge, Math.max(1, Math.round(0.05 * rate))));
    const means = [(s) => s.wall_gauge, (s) => s.base_norm * s.loaded_mass];
    this.ranges = [this.a.wall_truth, this.a.base_truth].map((truth, k) => {
      const sm = this.smoothed[k], st = movingMean(truth, Math.max(1, Math.round(0.05 * rate)));
      let lo = Infinity, hi = -Infinity;
      for (const arr of [sm, st]) for (let i = 0; i < arr.length; i++) { lo = Math.min(lo, arr[i]); hi = Math.max(hi, arr[i]); }
      for (const s of this.run.steps) { lo = Math.min(lo, means[k](s)); hi = Math.max(hi, means[k](s)); }
      if (!(hi > lo)) { lo -= 0.001; hi += 0.001; }
      const pad = 0.08 * (hi - lo);
      return [lo - pad, hi + pad];
    });
    return this.ranges;
  }

  // The two traces (wall above, base below) with their step means, once per run and size.
  drawTraceBackground() {
    if (!this.run) return;
    const c = this.traceCanvas, W = c.width || 600, H = c.height || 260;
    const bg = document.createElement("canvas");
    bg.width = W; bg.height = H;
    const g = bg.getContext("2d"), dpr = window.devicePixelRatio || 1;
    g.fillStyle = "#fff"; g.fillRect(0, 0, W, H);
    const left = 62 * dpr, right = 10 * dpr, top = 8 * dpr, gapY = 26 * dpr, bottom = 24 * dpr;
    const h = (H - top - bottom - gapY) / 2;
    const rate = this.run.sample_rate;
    const x = (t) => left + (t - this.tStart) / (this.tEnd - this.tStart) * (W - left - right);
    this.timeToX = x;
    this.plotBox = { left, right: W - right, top, bottom: H - bottom };
    const plots = [
      { gauge: this.a.wall_gauge, truth: this.a.wall_truth, y0: top, label: "wall F_z (g)", mean: (s) => s.wall_gauge },
      { gauge: this.a.base_gauge, truth: this.a.base_truth, y0: top + h + gapY, label: "base F_z (g)", mean: (s) => s.base_norm * s.loaded_mass },
    ];
    g.font = `${11 * dpr}px system-ui, sans-serif`;
    const ranges = this.traceRanges();
    plots.forEach((p, k) => {
      p.smooth = this.smoothed[k];
      // One scale per load path for every panel (the page's shared range when set).
      const [lo, hi] = this.clock.sharedRanges ? this.clock.sharedRanges[k] : ranges[k];
      let clipped = false;
      for (const arr of [p.smooth, p.truth]) for (let i = 0; i < arr.length && !clipped; i += 2) clipped = arr[i] < lo || arr[i] > hi;
      const y = (v) => p.y0 + h - (Math.min(Math.max(v, lo), hi) - lo) / (hi - lo) * h;
      g.strokeStyle = "#ccc"; g.lineWidth = 1;
      g.strokeRect(left, p.y0, W - left - right, h);
      if (lo < 0 && hi > 0) { g.beginPath(); g.moveTo(left, y(0)); g.lineTo(W - right, y(0)); g.stroke(); }
      g.fillStyle = "#444";
      g.fillText(p.label, 4 * dpr, p.y0 + 12 * dpr);
      g.fillText((hi * 1000).toFixed(1), 4 * dpr, p.y0 + 26 * dpr);
      g.fillText((lo * 1000).toFixed(1), 4 * dpr, p.y0 + h - 2 * dpr);
      for (const [arr, colour, width] of [[p.smooth, "rgba(90,90,90,0.9)", 1.0], [p.truth, "rgba(230,120,20,0.9)", 1.0]]) {
        g.strokeStyle = colour; g.lineWidth = width * dpr; g.beginPath();
        for (let i = 0; i < arr.length; i++) { const X = x(this.tStart + i / rate), Y = y(arr[i]); i ? g.lineTo(X, Y) : g.moveTo(X, Y); }
        g.stroke();
      }
      g.strokeStyle = "#1565c0"; g.lineWidth = 3 * dpr;
      for (const s of this.run.steps) { g.beginPath(); g.moveTo(x(s.average_from), y(p.mean(s))); g.lineTo(x(s.end), y(p.mean(s))); g.stroke(); }
      if (clipped) {
        g.fillStyle = "#b71c1c";
        const text = "impact spikes clipped at the edges";
        g.fillText(text, W - right - g.measureText(text).width - 4 * dpr, p.y0 + 12 * dpr);
      }
    });
    g.fillStyle = "#444";
    for (let t = Math.ceil(this.tStart); t <= this.tEnd; t += Math.max(1, Math.round((this.tEnd - this.tStart) / 10))) {
      g.fillText(t + " s", x(t) - 8 * dpr, H - 8 * dpr);
    }
    this.traceBg = bg;
  }

  draw(t) {
    if (!this.run) return;
    if (this.view.clientWidth !== this.sizedWidth) {
      this.sizedWidth = this.view.clientWidth;
      this.resize();
    }
    const a = this.a;
    const f = lastAtOrBefore(a.frame_time, t);
    if (!this.renderer) this.grainsShown = f >= 0 ? a.frame_start[f + 1] - a.frame_start[f] : 0;
    else if (f !== this.drawnFrame || this.clock.colourChanged) {
      const m = new THREE.Matrix4(), col = new THREE.Color();
      const first = f >= 0 ? a.frame_start[f] : 0, n = f >= 0 ? a.frame_start[f + 1] - first : 0;
      for (let i = 0; i < n; i++) {
        const k = first + i, r = a.radius[k] * CM;
        m.makeScale(r, r, r);
        m.setPosition(a.position[3 * k] * CM, a.position[3 * k + 2] * CM, -a.position[3 * k + 1] * CM);
        this.grains.setMatrixAt(i, m);
        const v = this.clock.colourBy === "load" ? Math.log10(1 + a.load[k]) / Math.log10(1 + LOAD_MAX) : a.speed[k] / this.vmax;
        ramp(v, this.colour);
        this.grains.setColorAt(i, col.setRGB(this.colour[0], this.colour[1], this.colour[2]));
      }
      this.grains.count = n;
      this.grains.instanceMatrix.needsUpdate = true;
      if (this.grains.instanceColor) this.grains.instanceColor.needsUpdate = true;
      this.drawnFrame = f;
      this.grainsShown = n;
    }
    if (this.renderer) {
      this.placeRelease(t);
      // The cut-away keeps the half of the tube away from the camera.
      const dir = new THREE.Vector3().subVectors(this.controls.target, this.camera.position);
      dir.y = 0;
      if (dir.lengthSq() > 0) this.cutPlane.normal.copy(dir.normalize());
      this.tubeMat.clippingPlanes = this.clock.cut ? [this.cutPlane] : [];
      this.tubeMat.needsUpdate = true;
      this.renderer.render(this.scene, this.camera);
    }

    const c = this.traceCanvas, g = c.getContext("2d");
    if (this.traceBg) g.drawImage(this.traceBg, 0, 0);
    const X = this.timeToX(Math.min(Math.max(t, this.tStart), this.tEnd));
    g.strokeStyle = "#c62828"; g.lineWidth = 1.5 * (window.devicePixelRatio || 1);
    g.beginPath(); g.moveTo(X, this.plotBox.top); g.lineTo(X, this.plotBox.bottom); g.stroke();
    this.cursorX = X;

    // Caption: the load so far and the wall force over the last 0.25 s.
    const n = this.grainsShown || 0, M = n * this.mass;
    const rate = this.run.sample_rate, i1 = Math.min(a.wall_gauge.length, Math.max(0, Math.round((t - this.tStart) * rate)));
    const i0 = Math.max(0, i1 - Math.round(0.25 * rate));
    let w = 0;
    for (let i = i0; i < i1; i++) w += a.wall_gauge[i];
    w = i1 > i0 ? w / (i1 - i0) : 0;
    const area = Math.PI * this.run.tube.diameter ** 2 / 4;
    const hd = M / (0.6 * 2500 * area) / this.run.particle_diameter;
    this.caption.textContent = `t = ${t.toFixed(2)} s   loaded mass M = ${(M * 1000).toFixed(1)} g   h/d ≈ ${hd.toFixed(1)}   ` +
      `wall force F_w,z / (M g) = ${M > 0 ? (w / M >= 0 ? "+" : "") + (w / M).toFixed(3) : "-"}`;
  }
}

function main() {
  const config = JSON.parse(document.getElementById("rig-config").textContent);
  const runs = JSON.parse(document.getElementById("rig-runs").textContent);
  const clock = { t: 0, playing: true, speed: 1, colourBy: "speed", cut: true, colourChanged: false, framing: "column" };
  const panels = [];
  const holder = document.getElementById("panels");
  const scrub = document.getElementById("scrub"), play = document.getElementById("play");
  const span = () => {
    let lo = Infinity, hi = -Infinity;
    for (const p of panels) if (p.run) { lo = Math.min(lo, p.tStart); hi = Math.max(hi, p.tEnd); }
    return isFinite(lo) ? [lo, hi] : [0, 1];
  };
  const show = (list) => {
    if (panels.length === 0 && list.length > 0) holder.textContent = "";  // the placeholder goes
    clock.sharedRanges = null;
    list.forEach((run, k) => {
      if (!panels[k]) panels.push(new Panel(holder, clock));
      panels[k].setRun(run);
    });
    // One y-scale per load path across the panels, so their plateaus compare at a glance.
    const all = panels.filter((p) => p.run).map((p) => p.traceRanges());
    clock.sharedRanges = [0, 1].map((k) => [Math.min(...all.map((r) => r[k][0])), Math.max(...all.map((r) => r[k][1]))]);
    panels.forEach((p) => { p.resize(); p.drawTraceBackground(); });
    drawSummary(document.getElementById("summary_plot"), panels.filter((p) => p.run).map((p) => p.run));
  };
  show(runs);
  if (panels.length === 0) holder.textContent = "waiting for the first run...";
  play.onclick = () => { clock.playing = !clock.playing; play.textContent = clock.playing ? "Pause" : "Play"; };
  document.getElementById("speed").onchange = (e) => { clock.speed = +e.target.value; };
  const bar = document.getElementById("colourbar");
  const redrawBar = () => { if (bar) drawColourBar(bar, clock.colourBy, panels.length ? panels[0].vmax : 1); };
  redrawBar();
  document.getElementById("colour").onchange = (e) => { clock.colourBy = e.target.value; clock.colourChanged = true; redrawBar(); };
  document.getElementById("framing").onchange = (e) => {
    clock.framing = e.target.value;
    for (const p of panels) if (p.renderer) p.frame(clock.framing);
  };
  document.getElementById("cut").onchange = (e) => { clock.cut = e.target.checked; };
  scrub.oninput = () => { const [lo, hi] = span(); clock.t = lo + (hi - lo) * scrub.value / 1000; };
  window.addEventListener("resize", () => panels.forEach((p) => p.resize()));

  let last = performance.now();
  const tick = (now) => {
    const [lo, hi] = span();
    if (clock.playing) {
      clock.t += Math.min(0.1, (now - last) / 1000) * clock.speed;
      if (clock.t > hi) clock.t = lo;
    }
    last = now;
    scrub.value = String(Math.round((clock.t - lo) / (hi - lo) * 1000));
    for (const p of panels) p.draw(clock.t);
    clock.colourChanged = false;
    requestAnimationFrame(tick);
  };
  clock.t = 0;
  requestAnimationFrame(tick);

  // What the page's tests read and drive.
  window.rigDemo = {
    get time() { return clock.t; },
    setTime(t) { clock.t = t; },
    pause() { clock.playing = false; play.textContent = "Play"; },
    play() { clock.playing = true; play.textContent = "Pause"; },
    runId: 0,
    panels: () => panels.map((p) => ({ name: p.run.name, samples: p.a.wall_gauge.length, frames: p.a.frame_time.length,
      grains: p.grainsShown || 0, cursorX: p.cursorX, steps: p.run.steps, loadByHeight: p.loadByHeight(clock.t),
      topInView: p.renderer ? p.inView(0, 0, p.run.tube.gap + p.run.tube.length) : false,
      releaseInView: p.renderer ? p.run.steps.every((s) => p.inView(0, 0, s.release_height)) : false,
      grainPixels: p.grainPixels(),
      checksum: p.a.wall_truth.reduce((s, v, i) => s + v * ((i % 97) + 1), 0) })),
  };
  if (config.live) live(show, panels, config.preset);
}

// Live mode: each slider change asks the server for a run with the sliders'
// values; the page shows progress and swaps the new run in when it is ready.
function live(show, panels, preset) {
  const box = document.getElementById("live");
  box.hidden = false;
  const status = document.getElementById("status"), bar = document.getElementById("progress");
  const sliders = { pour: "s_pour", wall_friction: "s_wallmu", restitution: "s_rest", flux: "s_flux" };
  const value = (k) => +document.getElementById(sliders[k]).value;
  // The sliders start at the preset's values (cm and g/s on the page).
  if (preset) {
    document.getElementById("s_pour").value = String(100 * preset.pour_height);
    document.getElementById("s_wallmu").value = String(preset.wall_friction);
    document.getElementById("s_rest").value = String(preset.restitution);
    document.getElementById("s_flux").value = String(1000 * preset.flux);
  }
  const label = () => {
    document.getElementById("v_pour").textContent = value("pour").toFixed(1);
    document.getElementById("v_wallmu").textContent = value("wall_friction").toFixed(2);
    document.getElementById("v_rest").textContent = value("restitution").toFixed(2);
    document.getElementById("v_flux").textContent = value("flux").toFixed(0);
  };
  label();
  let shown = 0, timer = null;
  const ask = () => {
    const q = new URLSearchParams({ pour_height: (value("pour") / 100).toString(), wall_friction: value("wall_friction").toString(),
      restitution: value("restitution").toString(), flux: (value("flux") / 1000).toString() });
    fetch("/api/run?" + q, { method: "POST" }).catch(() => { status.textContent = "the server is not answering"; });
  };
  for (const id of Object.values(sliders)) {
    document.getElementById(id).addEventListener("input", () => { label(); clearTimeout(timer); timer = setTimeout(ask, 350); });
  }
  const poll = async () => {
    try {
      const s = await (await fetch("/api/status")).json();
      bar.value = s.progress;
      status.textContent = s.error ? "error: " + s.error : s.running ? `running ${Math.round(100 * s.progress)} %` : "ready";
      if (s.id > shown) {
        const run = await (await fetch("/api/result")).json();
        shown = s.id;
        show([run]);
        window.rigDemo.runId = shown;
      }
    } catch (e) {
      status.textContent = "the server is not answering";
    }
    setTimeout(poll, 300);
  };
  poll();
}

main();
