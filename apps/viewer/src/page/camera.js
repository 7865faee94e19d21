// The camera page: an omni frame, its colour classes and the features the
// vision finds, through each calibration the viewer was given. All drawing is in
// image pixels (the SVG's viewBox is the frame), so a test reads attributes.
"use strict";
(() => {
  const $ = (id) => document.getElementById(id);
  const NS = "http://www.w3.org/2000/svg";
  const state = { info: null, frame: 0, cal: 0, seq: 0, busy: false };
  const set = (el, attrs) => { for (const k in attrs) el.setAttribute(k, attrs[k]); };
  const show = (el, on) => el.setAttribute("visibility", on ? "visible" : "hidden");
  const fmt = (x, d = 2) => (x === null || x === undefined) ? "–" : Number(x).toFixed(d);
  const CLASSES = ["green", "white", "blue", "yellow", "orange", "black", "unknown"];

  function fail(message) {
    const e = $("error");
    e.textContent = message;
    e.hidden = false;
    $("status").textContent = "error";
  }

  async function get(url) {
    const r = await fetch(url);
    if (!r.ok) throw new Error(`${url}: ${await r.text()}`);
    return r.json();
  }

  function dots(group, points, cls, r) {
    const g = $(group);
    g.replaceChildren();
    for (const p of points) {
      const c = document.createElementNS(NS, "circle");
      set(c, { cx: p[0], cy: p[1], r, class: cls });
      g.appendChild(c);
    }
  }

  function draw(a) {
    const svg = $("overlay");
    set(svg, { "data-frame": a.frame, "data-calibration": a.calibration });
    const [cx, cy] = a.centre;
    set($("centre-h"), { x1: cx - 12, y1: cy, x2: cx + 12, y2: cy });
    set($("centre-v"), { x1: cx, y1: cy - 12, x2: cx, y2: cy + 12 });
    set($("body"), { cx, cy, r: a.annulus_px[0] });
    set($("rim"), { cx, cy, r: a.annulus_px[1] });
    const posts = $("posts");
    posts.replaceChildren();
    for (const p of a.posts) {
      const l = document.createElementNS(NS, "line");
      set(l, { x1: p.from[0], y1: p.from[1], x2: p.to[0], y2: p.to[1], class: "post", "data-bearing": p.bearing_deg });
      posts.appendChild(l);
    }
    dots("feet", a.feet, "foot", 2);
    dots("lines", a.lines, "linept", 1.6);
    const robots = $("robots");
    robots.replaceChildren();
    for (const r of a.robots) {
      const c = document.createElementNS(NS, "circle");
      set(c, { cx: r.pixel[0], cy: r.pixel[1], r: 10, class: "robotmark" });
      robots.appendChild(c);
    }
    if (a.ball) set($("ball"), { cx: a.ball.pixel[0], cy: a.ball.pixel[1] });
    show($("ball"), a.ball !== null);
    $("file").textContent = a.file ?? `live frame ${a.frame}`;
    $("cal-text").textContent = `${a.calibration}: centre (${fmt(a.centre[0])}, ${fmt(a.centre[1])}) px, ` +
      `rotation ${fmt(a.rotation_deg)}°, ${a.mirrored ? "mirrored" : "not mirrored"}, annulus ${fmt(a.annulus_px[0], 1)}–${fmt(a.annulus_px[1], 1)} px`;
    $("pose").textContent = a.pose ? `x ${fmt(a.pose[0], 3)} m  y ${fmt(a.pose[1], 3)} m  ${fmt(a.pose[2], 1)}°` : `none: ${a.failure}`;
    $("post-text").textContent = a.posts.length ? a.posts.map((p) => `${fmt(p.bearing_deg, 1)}°` + (p.range_m === null ? "" : ` at ${fmt(p.range_m)} m`)).join(", ") : "none";
    $("feet-text").textContent = String(a.feet.length);
    $("lines-text").textContent = String(a.lines.length);
    $("ball-text").textContent = a.ball ? `(${fmt(a.ball.floor[0])}, ${fmt(a.ball.floor[1])}) m` : "none";
    $("robots-text").textContent = a.robots.length ? a.robots.map((r) => `(${fmt(r.floor[0])}, ${fmt(r.floor[1])}) m`).join(", ") : "none";
    const blind = $("blind");
    blind.replaceChildren();
    if (a.blind && a.blind.length > 2) {
      const poly = document.createElementNS(NS, "polygon");
      set(poly, { points: a.blind.map((p) => `${p[0]},${p[1]}`).join(" "), class: "blindmark" });
      blind.appendChild(poly);
    }
    $("blind-text").textContent = a.blind ? "the kicker's (red): not classified" : "none";
    const total = a.class_pixels.reduce((s, n) => s + n, 0) || 1;
    const list = $("class-list");
    list.replaceChildren();
    a.class_pixels.forEach((n, i) => {
      const li = document.createElement("li");
      li.textContent = `${CLASSES[i]} ${fmt(100 * n / total, 1)} %`;
      li.dataset.pixels = n;
      list.appendChild(li);
    });
  }

  // The analysis first (a live camera's newest frame), then its images.
  async function load() {
    if (state.busy) return;
    state.busy = true;
    document.body.dataset.loaded = "false";
    try {
      const live = state.info.frames === null;
      const a = await get(`/camera/analysis?frame=${live ? 0 : state.frame}&cal=${state.cal}`);
      state.seq = a.frame;
      const wait = (img, src) => new Promise((ok, bad) => {
        img.onload = ok;
        img.onerror = () => bad(new Error(`${src} did not load`));
        img.src = src;
      });
      await Promise.all([
        wait($("frame"), `/camera/frame.png?frame=${a.frame}`),
        wait($("classes"), `/camera/classes.png?frame=${a.frame}&cal=${state.cal}`),
      ]);
      draw(a);
      $("position").textContent = live ? `live ${a.frame}` : `${state.frame + 1} / ${state.info.frames}`;
      $("status").textContent = "";
      document.body.dataset.loaded = "true";
    } catch (e) {
      fail(String(e.message || e));
    } finally {
      state.busy = false;
    }
  }

  function step(d) {
    if (state.info.frames === null) { load(); return; }
    state.frame = (state.frame + d + state.info.frames) % state.info.frames;
    load();
  }

  async function start() {
    try {
      state.info = await get("/camera/info");
    } catch (e) { fail(String(e.message || e)); return; }
    const info = state.info;
    $("source").textContent = info.source;
    set($("overlay"), { viewBox: `0 0 ${info.width} ${info.height}` });
    const buttons = $("cal-buttons");
    info.calibrations.forEach((name, i) => {
      const b = document.createElement("button");
      b.textContent = name;
      b.id = `cal-${i}`;
      b.onclick = () => {
        state.cal = i;
        for (const o of buttons.children) o.classList.toggle("on", o === b);
        load();
      };
      if (i === 0) b.classList.add("on");
      buttons.appendChild(b);
    });
    $("prev").onclick = () => step(-1);
    $("next").onclick = () => step(1);
    $("show-classes").onchange = (e) => { $("classes").style.visibility = e.target.checked ? "visible" : "hidden"; };
    $("show-features").onchange = (e) => { $("overlay").style.visibility = e.target.checked ? "visible" : "hidden"; };
    document.addEventListener("keydown", (e) => {
      if (e.key === "ArrowRight") step(1);
      if (e.key === "ArrowLeft") step(-1);
    });
    await load();
  }
  start();
})();
