// The snakeswarm replay viewer: reads /replay.ssr (the format of
// crates/sim/src/record/replay.rs) and draws it as the PNG snapshots do, frame by frame.
"use strict";

// The snapshots' colours (crates/sim/src/record/snapshot.rs), so both look alike.
const STATE_COLOURS = ["rgb(86,180,233)", "rgb(213,94,0)", "rgb(0,158,115)", "rgb(240,228,66)", "rgb(0,114,178)"];
const STATE_NAMES = ["0 swarming", "1 Snakebot", "2 ready to join", "3 initiating", "4 docked"];
const WALL_COLOURS = { side: "rgb(96,106,120)", low: "rgb(196,140,72)", high: "rgb(40,44,52)" };
const PHEROMONE_STOPS = [[236, 232, 246], [200, 192, 228], [158, 140, 204], [112, 80, 168], [62, 18, 118]];
const RECORD_BYTES = 24;
const HEAD_BIT = 0x80;
const FIELD_SCALE = 0.1;
const FULL_SCALE = 1000; // the level drawn at full colour, as in the snapshots
const Z_EXAGGERATION = 4;
const SIDE_HEIGHT_M = 0.12; // heights shown in the side elevation; taller walls run off its top
const MARGIN = 8;

const $ = (id) => document.getElementById(id);

function fail(message) {
  $("error").textContent = message;
  $("info").textContent = "";
}

/** Decodes a replay; throws with the reason when it is not one this viewer reads. */
function parseReplay(buf) {
  const dv = new DataView(buf);
  if (buf.byteLength < 16 || new TextDecoder().decode(new Uint8Array(buf, 0, 8)) !== "SSREPLAY") {
    throw new Error("not a snakeswarm replay");
  }
  const version = dv.getUint32(8, true);
  if (version !== 1) throw new Error(`replay format version ${version}; this viewer reads version 1 only`);
  const h = dv.getUint32(12, true);
  const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buf, 16, h)));
  let at = Math.ceil((16 + h) / 8) * 8;
  const frameTimes = new Float64Array(buf, at, header.frames);
  at += 8 * header.frames;
  const records = at;
  at += RECORD_BYTES * header.frames * header.robots;
  const fieldTimes = new Float64Array(buf, at, header.fields);
  at += 8 * header.fields;
  const [nx, ny, cell] = header.grid;
  return { header, dv, frameTimes, records, fieldTimes, fields: at, nx, ny, cell };
}

/** The last index whose time is at or before `t` (0 before the first). */
function indexAt(times, t) {
  let lo = 0, hi = times.length;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t + 1e-9) lo = mid + 1; else hi = mid;
  }
  return Math.max(0, lo - 1);
}

function robotAt(r, k, i) {
  const off = r.records + RECORD_BYTES * (k * r.header.robots + i);
  const dv = r.dv;
  const s = dv.getUint8(off + 20);
  const docked = dv.getUint16(off + 22, true);
  const imp = dv.getFloat32(off + 16, true);
  return {
    x: dv.getFloat32(off, true), y: dv.getFloat32(off + 4, true), z: dv.getFloat32(off + 8, true),
    heading: dv.getFloat32(off + 12, true), impatience: Number.isNaN(imp) ? null : imp,
    state: s & ~HEAD_BIT, head: (s & HEAD_BIT) !== 0,
    activity: r.header.activities[dv.getUint8(off + 21)], docked: docked === 0xffff ? null : docked,
  };
}

function pheromoneColour(t) {
  t = Number.isFinite(t) ? Math.min(1, Math.max(0, t)) : 0;
  const pos = t * (PHEROMONE_STOPS.length - 1);
  const i = Math.min(Math.floor(pos), PHEROMONE_STOPS.length - 2);
  const f = pos - i;
  return PHEROMONE_STOPS[i].map((a, k) => Math.round(a + (PHEROMONE_STOPS[i + 1][k] - a) * f));
}

function describe(e) {
  switch (e.kind) {
    case "state": return `robot ${e.robot}: state ${e.from} → ${e.to}`;
    case "dock": return `robot ${e.robot} docked to robot ${e.to}`;
    case "undock": return `robot ${e.robot} let go of robot ${e.from}`;
    case "checkpoint": return `checkpoint ${e.index} visited`;
    case "clear": return `robot ${e.robot} cleared all obstacles`;
    default: return e.kind;
  }
}

class Viewer {
  constructor(replay) {
    this.r = replay;
    const h = replay.header;
    this.frame = 0;
    this.time = 0;
    this.playing = false;
    this.selected = null;
    this.view = [0, Math.min(h.arena[0], 8)];
    this.fieldShown = -1;
    this.counts = new Uint16Array(h.frames * 5);
    for (let k = 0; k < h.frames; k++) {
      for (let i = 0; i < h.robots; i++) {
        const s = replay.dv.getUint8(replay.records + RECORD_BYTES * (k * h.robots + i) + 20) & ~HEAD_BIT;
        this.counts[k * 5 + Math.min(s, 4)]++;
      }
    }
    this.visitedAt = new Float64Array(h.checkpoints.length).fill(Infinity);
    for (const e of h.events) if (e.kind === "checkpoint" && e.index < this.visitedAt.length) this.visitedAt[e.index] = Math.min(this.visitedAt[e.index], e.t);
    this.heat = document.createElement("canvas");
    this.heat.width = replay.nx;
    this.heat.height = replay.ny;
    this.setUp();
    this.drawStripBackground();
    this.seekFrame(0);
  }

  setUp() {
    const h = this.r.header;
    const out = h.outcome || {};
    $("title").textContent = `${h.name} · seed ${h.seed} · ${h.robots} robots`;
    const first = out.first_cleared_s == null ? "no robot cleared" : `first clear at ${out.first_cleared_s.toFixed(1)} s`;
    $("info").textContent = `${this.r.frameTimes[h.frames - 1].toFixed(0)} s · ${out.robots_cleared ?? 0} robots cleared, ${first} · fitness ${out.fitness ?? "–"}`;
    $("scrub").max = String(h.frames - 1);
    $("counts").innerHTML = STATE_NAMES.map((n, s) =>
      `<span class="key" style="background:${STATE_COLOURS[s]}"></span>${n}: <b id="count-${s}">0</b>`).join("");
    $("scrub").addEventListener("input", (e) => { this.pause(); this.seekFrame(Number(e.target.value)); });
    $("play").addEventListener("click", () => (this.playing ? this.pause() : this.play()));
    $("prev").addEventListener("click", () => this.jumpEvent(-1));
    $("next").addEventListener("click", () => this.jumpEvent(1));
    $("fit").addEventListener("click", () => { this.view = [0, h.arena[0]]; this.draw(); });
    document.addEventListener("keydown", (e) => {
      if (e.key === " " && e.target.tagName !== "SELECT") { e.preventDefault(); this.playing ? this.pause() : this.play(); }
    });
    const arena = $("arena");
    arena.addEventListener("wheel", (e) => {
      e.preventDefault();
      const x = this.worldX(e.offsetX);
      const f = Math.exp(Math.sign(e.deltaY) * 0.15);
      const span = Math.min(h.arena[0] * 1.2, Math.max(0.3, (this.view[1] - this.view[0]) * f));
      const a = (x - this.view[0]) / (this.view[1] - this.view[0]);
      this.view = [x - a * span, x + (1 - a) * span];
      this.draw();
    }, { passive: false });
    let drag = null;
    arena.addEventListener("mousedown", (e) => { drag = { x: e.offsetX, view: this.view.slice(), moved: false }; });
    arena.addEventListener("mousemove", (e) => {
      if (!drag) return;
      const dx = (e.offsetX - drag.x) / this.scale;
      if (Math.abs(e.offsetX - drag.x) > 3) drag.moved = true;
      this.view = [drag.view[0] - dx, drag.view[1] - dx];
      this.draw();
    });
    arena.addEventListener("mouseup", (e) => { if (drag && !drag.moved) this.pick(e.offsetX, e.offsetY); drag = null; });
    arena.addEventListener("mouseleave", () => { drag = null; });
    $("strip").addEventListener("click", (e) => {
      const t = (e.offsetX / $("strip").clientWidth) * this.endTime();
      this.pause();
      this.seekFrame(indexAt(this.r.frameTimes, t));
    });
    window.addEventListener("resize", () => { this.drawStripBackground(); this.draw(); });
  }

  endTime() { return this.r.frameTimes[this.r.header.frames - 1]; }

  play() {
    if (this.frame >= this.r.header.frames - 1) this.seekFrame(0);
    this.playing = true;
    $("play").textContent = "pause";
    let last = performance.now();
    const tick = (now) => {
      if (!this.playing) return;
      this.time = Math.min(this.endTime(), this.time + ((now - last) / 1000) * Number($("speed").value));
      last = now;
      const k = indexAt(this.r.frameTimes, this.time);
      if (k !== this.frame) this.showFrame(k);
      if (this.time >= this.endTime()) this.pause(); else requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  pause() { this.playing = false; $("play").textContent = "play"; }

  seekFrame(k) {
    k = Math.max(0, Math.min(this.r.header.frames - 1, k | 0));
    this.time = this.r.frameTimes[k];
    this.showFrame(k);
  }

  showFrame(k) {
    this.frame = k;
    $("scrub").value = String(k);
    $("time").textContent = `${this.r.frameTimes[k].toFixed(1)} s`;
    for (let s = 0; s < 5; s++) $(`count-${s}`).textContent = String(this.counts[k * 5 + s]);
    document.body.dataset.frame = String(k);
    this.draw();
  }

  jumpEvent(dir) {
    const events = this.r.header.events;
    const t = this.r.frameTimes[this.frame];
    let e = null;
    if (dir > 0) e = events.find((ev) => ev.t > t + 1e-6);
    else for (let i = events.length - 1; i >= 0; i--) if (events[i].t < t - 1e-6) { e = events[i]; break; }
    if (!e) return;
    this.pause();
    this.seekFrame(indexAt(this.r.frameTimes, e.t));
    const same = events.filter((ev) => Math.abs(ev.t - e.t) < 1e-6).map(describe);
    $("event").textContent = `${e.t.toFixed(2)} s: ${same.slice(0, 4).join("; ")}${same.length > 4 ? ` and ${same.length - 4} more` : ""}`;
  }

  // ---- The arena: top view above the side elevation ----

  layout() {
    const canvas = $("arena");
    const w = canvas.clientWidth;
    const h = this.r.header;
    this.scale = (w - 2 * MARGIN) / (this.view[1] - this.view[0]);
    const top = h.arena[1] * this.scale;
    const side = SIDE_HEIGHT_M * Z_EXAGGERATION * this.scale;
    const height = Math.ceil(top + side + 3 * MARGIN + 14);
    canvas.style.height = `${height}px`;
    const dpr = window.devicePixelRatio || 1;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(height * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(height * dpr);
    }
    this.top = { y0: MARGIN, y1: MARGIN + top };
    this.side = { y0: 2 * MARGIN + top, ground: 2 * MARGIN + top + side };
    return { ctx: canvas.getContext("2d"), w, height, dpr };
  }

  px(x) { return MARGIN + (x - this.view[0]) * this.scale; }
  worldX(px) { return this.view[0] + (px - MARGIN) / this.scale; }
  topY(y) { return this.top.y1 - y * this.scale; }
  sideY(z) { return this.side.ground - z * Z_EXAGGERATION * this.scale; }

  draw() {
    const { ctx, w, height, dpr } = this.layout();
    const h = this.r.header;
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, w, height);
    const robots = [];
    for (let i = 0; i < h.robots; i++) robots.push(robotAt(this.r, this.frame, i));

    // Top view, clipped to its band.
    ctx.save();
    ctx.beginPath();
    ctx.rect(MARGIN, this.top.y0, w - 2 * MARGIN, this.top.y1 - this.top.y0);
    ctx.clip();
    this.drawHeat(ctx);
    const visible = this.r.frameTimes[this.frame];
    h.checkpoints.forEach(([x, y], k) => {
      const seen = this.visitedAt[k] <= visible + 1e-9;
      ctx.beginPath();
      ctx.arc(this.px(x), this.topY(y), Math.max(1.5, 0.012 * this.scale), 0, 2 * Math.PI);
      if (seen) { ctx.fillStyle = "rgb(60,60,60)"; ctx.fill(); } else { ctx.strokeStyle = "rgb(170,170,170)"; ctx.lineWidth = 1; ctx.stroke(); }
    });
    for (const b of h.walls) {
      ctx.fillStyle = WALL_COLOURS[b.kind] || "#888";
      // A lintel over a gap is drawn see-through: robots pass under it.
      ctx.globalAlpha = b.bottom > 0 ? 0.35 : 1;
      ctx.fillRect(this.px(b.x_min), this.topY(b.y_max), (b.x_max - b.x_min) * this.scale, (b.y_max - b.y_min) * this.scale);
    }
    ctx.globalAlpha = 1;
    this.drawCleared(ctx, this.top.y0, this.top.y1);
    this.drawLinks(ctx, robots, (r) => [this.px(r.x), this.topY(r.y)]);
    const radius = (h.diameter / 2) * this.scale;
    robots.forEach((r, i) => this.drawRobot(ctx, r, i, this.px(r.x), this.topY(r.y), radius, radius, true));
    ctx.restore();

    // Side elevation: x against height, exaggerated.
    ctx.save();
    ctx.beginPath();
    ctx.rect(MARGIN, this.side.y0, w - 2 * MARGIN, this.side.ground - this.side.y0 + 1);
    ctx.clip();
    for (const b of h.walls) {
      if (b.kind === "side") continue;
      ctx.fillStyle = WALL_COLOURS[b.kind] || "#888";
      const bottom = b.bottom || 0;
      ctx.fillRect(this.px(b.x_min), this.sideY(b.height), (b.x_max - b.x_min) * this.scale, (b.height - bottom) * Z_EXAGGERATION * this.scale);
    }
    this.drawCleared(ctx, this.side.y0, this.side.ground);
    this.drawLinks(ctx, robots, (r) => [this.px(r.x), this.sideY(r.z)]);
    robots.forEach((r, i) => this.drawRobot(ctx, r, i, this.px(r.x), this.sideY(r.z), radius, radius * Z_EXAGGERATION, false));
    ctx.restore();
    ctx.strokeStyle = "rgb(90,90,90)";
    ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(MARGIN, this.side.ground + 0.5);
    ctx.lineTo(w - MARGIN, this.side.ground + 0.5);
    ctx.stroke();
    this.drawAxis(ctx, w);
    this.drawStripCursor();
    this.drawRobotChart();
  }

  drawHeat(ctx) {
    const r = this.r;
    if (r.header.fields === 0) return;
    const f = indexAt(r.fieldTimes, r.frameTimes[this.frame]);
    if (f !== this.fieldShown) {
      const hctx = this.heat.getContext("2d");
      const img = hctx.createImageData(r.nx, r.ny);
      const cells = r.nx * r.ny;
      const base = r.fields + 2 * f * cells;
      for (let j = 0; j < r.ny; j++) {
        for (let i = 0; i < r.nx; i++) {
          const c = j * r.nx + i;
          const o = 4 * ((r.ny - 1 - j) * r.nx + i); // image rows run north to south
          if (r.header.grid_walls[c]) { img.data[o + 3] = 0; continue; }
          const level = r.dv.getUint16(base + 2 * c, true) * FIELD_SCALE;
          const [red, green, blue] = pheromoneColour(level / FULL_SCALE);
          img.data[o] = red; img.data[o + 1] = green; img.data[o + 2] = blue; img.data[o + 3] = 255;
        }
      }
      hctx.putImageData(img, 0, 0);
      this.fieldShown = f;
    }
    ctx.imageSmoothingEnabled = false;
    const size = r.cell * this.scale;
    ctx.drawImage(this.heat, this.px(0), this.topY(r.ny * r.cell), r.nx * size, r.ny * size);
  }

  drawCleared(ctx, y0, y1) {
    const x = this.r.header.cleared_x;
    if (x == null) return;
    ctx.save();
    ctx.setLineDash([6, 4]);
    ctx.strokeStyle = "rgb(200,30,30)";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    ctx.moveTo(this.px(x), y0);
    ctx.lineTo(this.px(x), y1);
    ctx.stroke();
    ctx.restore();
  }

  drawLinks(ctx, robots, at) {
    ctx.strokeStyle = "rgb(35,35,35)";
    ctx.lineCap = "round";
    ctx.lineWidth = Math.max(2, 0.03 * this.scale);
    for (const r of robots) {
      if (r.docked == null || r.docked >= robots.length) continue;
      const [ax, ay] = at(r);
      const [bx, by] = at(robots[r.docked]);
      ctx.beginPath();
      ctx.moveTo(ax, ay);
      ctx.lineTo(bx, by);
      ctx.stroke();
    }
  }

  drawRobot(ctx, r, i, cx, cy, rx, ry, top) {
    ctx.beginPath();
    ctx.ellipse(cx, cy, Math.max(rx, 2), Math.max(ry, 2), 0, 0, 2 * Math.PI);
    ctx.fillStyle = STATE_COLOURS[r.state] || "rgb(150,150,150)";
    ctx.fill();
    ctx.lineWidth = Math.min(2.5, Math.max(1, 0.14 * rx));
    ctx.strokeStyle = "rgb(20,20,20)";
    ctx.stroke();
    if (!top) return;
    // Heading tick, the impatience ring and the head's mark, as in the snapshots.
    ctx.beginPath();
    ctx.moveTo(cx, cy);
    ctx.lineTo(cx + Math.cos(r.heading) * rx, cy - Math.sin(r.heading) * rx);
    ctx.stroke();
    const threshold = this.r.header.threshold;
    if (r.impatience != null && threshold > 0) {
      const rr = rx + Math.max(0.3 * rx, 2);
      ctx.lineWidth = Math.min(3, Math.max(1.3, 0.22 * rx));
      ctx.strokeStyle = "rgb(200,200,200)";
      ctx.beginPath();
      ctx.arc(cx, cy, rr, 0, 2 * Math.PI);
      ctx.stroke();
      const f = Math.min(1, Math.max(0, r.impatience / threshold));
      if (f > 0) {
        ctx.strokeStyle = "rgb(160,20,60)";
        ctx.beginPath();
        ctx.arc(cx, cy, rr, -Math.PI / 2, -Math.PI / 2 + f * 2 * Math.PI);
        ctx.stroke();
      }
    }
    if (r.head) {
      ctx.fillStyle = "rgb(20,20,20)";
      ctx.beginPath();
      const s = Math.max(3, 0.5 * rx);
      ctx.moveTo(cx, cy - rx - 2 * s);
      ctx.lineTo(cx - s, cy - rx - s * 3.2);
      ctx.lineTo(cx + s, cy - rx - s * 3.2);
      ctx.closePath();
      ctx.fill();
    }
    if (i === this.selected) {
      ctx.strokeStyle = "rgb(220,0,120)";
      ctx.lineWidth = 2;
      ctx.beginPath();
      ctx.arc(cx, cy, rx * 1.9 + 4, 0, 2 * Math.PI);
      ctx.stroke();
    }
  }

  drawAxis(ctx, w) {
    const span = this.view[1] - this.view[0];
    const step = [0.1, 0.25, 0.5, 1, 2, 5, 10].find((s) => (s * (w - 2 * MARGIN)) / span >= 60) || 10;
    ctx.fillStyle = "rgb(80,80,80)";
    ctx.font = "11px system-ui, sans-serif";
    ctx.textAlign = "center";
    for (let x = Math.ceil(this.view[0] / step) * step; x <= this.view[1]; x += step) {
      const p = this.px(x);
      ctx.fillRect(p, this.side.ground, 1, 4);
      ctx.fillText(`${+x.toFixed(2)} m`, p, this.side.ground + 15);
    }
  }

  pick(px, py) {
    const h = this.r.header;
    let best = null, bestD = Infinity;
    for (let i = 0; i < h.robots; i++) {
      const r = robotAt(this.r, this.frame, i);
      const inTop = py <= this.top.y1 + MARGIN / 2;
      const d = Math.hypot(this.px(r.x) - px, (inTop ? this.topY(r.y) : this.sideY(r.z)) - py);
      if (d < bestD) { bestD = d; best = i; }
    }
    const reach = Math.max(8, h.diameter * this.scale);
    this.selected = bestD <= reach ? best : null;
    this.chart = null;
    this.draw();
  }

  // ---- The state strip and the selected robot's hormone ----

  fitCanvas(canvas) {
    const dpr = window.devicePixelRatio || 1;
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
    }
    const ctx = canvas.getContext("2d");
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    return { ctx, w, h };
  }

  drawStripBackground() {
    const strip = $("strip");
    const w = strip.clientWidth, hgt = strip.clientHeight;
    const dpr = window.devicePixelRatio || 1;
    const bg = document.createElement("canvas");
    bg.width = Math.max(1, Math.round(w * dpr));
    bg.height = Math.max(1, Math.round(hgt * dpr));
    const ctx = bg.getContext("2d");
    const n = this.r.header.robots;
    const end = this.endTime();
    for (let p = 0; p < bg.width; p++) {
      const k = indexAt(this.r.frameTimes, (p / bg.width) * end);
      let y = bg.height;
      for (let s = 0; s < 5; s++) {
        const hs = (this.counts[k * 5 + s] / n) * bg.height;
        ctx.fillStyle = STATE_COLOURS[s];
        ctx.fillRect(p, y - hs, 1, hs);
        y -= hs;
      }
    }
    this.stripBg = bg;
  }

  drawStripCursor() {
    const { ctx, w, h } = this.fitCanvas($("strip"));
    if (this.stripBg) ctx.drawImage(this.stripBg, 0, 0, w, h);
    const x = (this.r.frameTimes[this.frame] / this.endTime()) * w;
    ctx.fillStyle = "rgb(0,0,0)";
    ctx.fillRect(Math.round(x) - 1, 0, 2, h);
  }

  drawRobotChart() {
    const canvas = $("robot-chart");
    const { ctx, w, h } = this.fitCanvas(canvas);
    ctx.clearRect(0, 0, w, h);
    if (this.selected == null) {
      $("robot-title").textContent = "No robot selected: click one to see its state and impatience over time.";
      return;
    }
    const rh = this.r.header;
    const now = robotAt(this.r, this.frame, this.selected);
    $("robot-title").textContent = `Robot ${this.selected}: state ${STATE_NAMES[now.state] || now.state}, ${now.activity}` +
      (now.impatience == null ? "" : `, impatience ${now.impatience.toFixed(1)} of ${rh.threshold}`);
    if (!this.chart) {
      // Sampled once per pixel column when the robot is chosen.
      const cols = Math.max(1, Math.round(w));
      const states = new Uint8Array(cols), imp = new Float32Array(cols);
      for (let p = 0; p < cols; p++) {
        const r = robotAt(this.r, indexAt(this.r.frameTimes, (p / cols) * this.endTime()), this.selected);
        states[p] = r.state;
        imp[p] = r.impatience == null ? NaN : r.impatience;
      }
      this.chart = { cols, states, imp };
    }
    const { cols, states, imp } = this.chart;
    const band = 10, plotTop = band + 6, plotH = h - plotTop - 4;
    const top = Math.max(rh.threshold || 50, 1);
    for (let p = 0; p < cols; p++) {
      ctx.fillStyle = STATE_COLOURS[states[p]] || "#999";
      ctx.fillRect((p / cols) * w, 0, w / cols + 0.5, band);
    }
    ctx.strokeStyle = "rgb(200,200,200)";
    ctx.setLineDash([4, 3]);
    ctx.beginPath();
    ctx.moveTo(0, plotTop);
    ctx.lineTo(w, plotTop);
    ctx.stroke();
    ctx.setLineDash([]);
    ctx.strokeStyle = "rgb(160,20,60)";
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    let pen = false;
    for (let p = 0; p < cols; p++) {
      if (Number.isNaN(imp[p])) { pen = false; continue; }
      const x = (p / cols) * w, y = plotTop + plotH * (1 - Math.min(imp[p], top) / top);
      if (pen) ctx.lineTo(x, y); else ctx.moveTo(x, y);
      pen = true;
    }
    ctx.stroke();
    const x = (this.r.frameTimes[this.frame] / this.endTime()) * w;
    ctx.fillStyle = "rgb(0,0,0)";
    ctx.fillRect(Math.round(x) - 1, 0, 2, h);
  }
}

async function main() {
  window.addEventListener("error", (e) => fail(`error: ${e.message}`));
  const started = performance.now();
  const response = await fetch("/replay.ssr");
  if (!response.ok) throw new Error(`the server gave ${response.status} for the replay`);
  const replay = parseReplay(await response.arrayBuffer());
  if (replay.header.frames === 0) throw new Error("the replay has no frames");
  const viewer = new Viewer(replay);
  window.snakeswarmViewer = viewer;
  // A link can open the replay at a moment, a stretch and a robot: ?t=450&x=3,8&robot=5
  const q = new URLSearchParams(location.search);
  const x = (q.get("x") || "").split(",").map(Number);
  if (x.length === 2 && x[0] < x[1]) viewer.view = x;
  if (q.has("robot")) viewer.selected = Number(q.get("robot"));
  viewer.seekFrame(q.has("t") ? indexAt(replay.frameTimes, Number(q.get("t"))) : 0);
  document.body.dataset.loadMs = String(Math.round(performance.now() - started));
  document.body.dataset.ready = "1";
}

main().catch((e) => fail(`Cannot show the replay: ${e.message}`));
