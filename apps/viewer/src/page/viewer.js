// The viewer page: draws telemetry frames (world frame, metres) into the SVG.
// A recording arrives whole and is played here; live frames are drawn as they come.
"use strict";
(() => {
  const $ = (id) => document.getElementById(id);
  const NS = "http://www.w3.org/2000/svg";
  const state = {
    mode: null,        // "recording" | "live"
    frames: [],        // recording: every frame; live: newest per robot (by id)
    total: 0,
    index: 0,
    playing: false,
    playT: 0,          // playhead on the frames' backend clock, s
    lastWall: null,
    fieldDrawn: false,
    live: new Map(),
  };

  const set = (el, attrs) => { for (const k in attrs) el.setAttribute(k, attrs[k]); };
  const show = (el, on) => el.setAttribute("visibility", on ? "visible" : "hidden");
  const fmt = (x, d = 2) => (x === null || x === undefined) ? "–" : Number(x).toFixed(d);
  const pts = (list) => list.map((p) => `${p[0]},${p[1]}`).join(" ");

  function fail(message) {
    const e = $("error");
    e.textContent = message;
    e.hidden = false;
    $("status").textContent = "error";
  }

  function drawField(f) {
    if (state.fieldDrawn) return;
    state.fieldDrawn = true;
    const L = f.length_m, W = f.width_m, m = 1.0;
    set($("field"), { viewBox: `${-L / 2 - m} ${-W / 2 - m} ${L + 2 * m} ${W + 2 * m}` });
    set($("carpet"), { x: -L / 2 - m, y: -W / 2 - m, width: L + 2 * m, height: W + 2 * m });
    const g = $("lines");
    const add = (tag, attrs, cls) => {
      const el = document.createElementNS(NS, tag);
      set(el, attrs);
      if (cls) el.setAttribute("class", cls);
      g.appendChild(el);
    };
    add("rect", { x: -L / 2, y: -W / 2, width: L, height: W });
    add("line", { x1: 0, y1: -W / 2, x2: 0, y2: W / 2 });
    add("circle", { cx: 0, cy: 0, r: f.centre_circle_radius_m });
    for (const s of [-1, 1]) {
      const gx = s * L / 2;
      add("rect", { x: s < 0 ? gx : gx - f.goal_area_depth_m, y: -f.goal_area_width_m / 2,
                    width: f.goal_area_depth_m, height: f.goal_area_width_m });
      const own = Math.abs(gx - f.own_goal_centre[0]) < 1e-6;
      add("rect", { x: s < 0 ? gx - f.goal_depth_m : gx, y: -f.goal_width_m / 2,
                    width: f.goal_depth_m, height: f.goal_width_m }, own ? "goal own" : "goal");
    }
    const [kl, kw] = f.keeper_size_m;
    set($("keeper-body"), { x: -kl / 2, y: -kw / 2, width: kl, height: kw });
    set($("keeper-heading"), { x2: kl / 2 + 0.15 });
  }

  function drawRobotBody(group, frames, main) {
    group.replaceChildren();
    for (const f of frames) {
      if (f === main || !f.keeper) continue;
      const el = document.createElementNS(NS, "rect");
      const [kl, kw] = f.field.keeper_size_m;
      const k = f.keeper;
      set(el, { x: -kl / 2, y: -kw / 2, width: kl, height: kw, class: "other",
                transform: `translate(${k.position[0]} ${k.position[1]}) rotate(${k.heading_rad * 180 / Math.PI})`,
                "data-robot": f.robot });
      group.appendChild(el);
    }
  }

  function draw(f, others) {
    drawField(f.field);
    const svg = $("field");
    svg.setAttribute("data-cycle", f.cycle);
    svg.setAttribute("data-robot", f.robot);
    set($("danger-zone"), { points: pts(f.danger_zone) });
    const a = f.arc, n = 48, arc = [];
    for (let i = 0; i <= n; i++) {
      const t = a.angles_rad[0] + (a.angles_rad[1] - a.angles_rad[0]) * i / n;
      arc.push([a.centre[0] + a.radius_m * Math.cos(t), a.centre[1] + a.radius_m * Math.sin(t)]);
    }
    set($("arc"), { points: pts(arc), "data-radius": a.radius_m });
    show($("defending-line"), !!f.defending_line);
    if (f.defending_line) {
      const [d0, d1] = f.defending_line;
      set($("defending-line"), { x1: d0[0], y1: d0[1], x2: d1[0], y2: d1[1] });
    }

    const tm = $("teammates");
    tm.replaceChildren();
    for (const p of f.teammates) {
      const c = document.createElementNS(NS, "circle");
      set(c, { cx: p[0], cy: p[1], r: 0.25, class: "teammate" });
      tm.appendChild(c);
    }
    drawRobotBody($("others"), others, f);

    const k = f.keeper;
    show($("keeper"), !!k);
    show($("keeper-std"), !!(k && k.position_std_m));
    show($("command"), !!k && Math.abs(f.command.linear_mps) > 1e-9);
    if (k) {
      const deg = k.heading_rad * 180 / Math.PI;
      set($("keeper"), { transform: `translate(${k.position[0]} ${k.position[1]}) rotate(${deg})`,
                         "data-x": k.position[0], "data-y": k.position[1] });
      $("keeper-body").setAttribute("class", k.suspect ? "keeper suspect" : "keeper");
      if (k.position_std_m) set($("keeper-std"), { cx: k.position[0], cy: k.position[1], r: k.position_std_m });
      const u = f.command.linear_mps;
      set($("command"), { x1: k.position[0], y1: k.position[1],
                          x2: k.position[0] + u * Math.cos(k.heading_rad),
                          y2: k.position[1] + u * Math.sin(k.heading_rad) });
      $("keeper-text").textContent = `(${fmt(k.position[0])}, ${fmt(k.position[1])}) m, ` +
        `${fmt(deg, 0)}°, ${k.source}, fixed ${fmt(k.age_s, 1)} s ago${k.suspect ? ", SUSPECT" : ""}` +
        (k.position_std_m ? `, σ ${fmt(k.position_std_m)} m` : ", σ not estimated");
    } else {
      $("keeper-text").textContent = "no pose";
    }
    show($("target"), !!f.target);
    if (f.target) $("target").setAttribute("transform", `translate(${f.target[0]} ${f.target[1]})`);

    const b = f.ball;
    show($("ball"), !!b);
    show($("ball-std"), !!(b && b.position_std_m));
    show($("ball-velocity"), !!(b && b.velocity_mps));
    if (b) {
      set($("ball"), { cx: b.position[0], cy: b.position[1], r: f.field.ball_radius_m, "data-status": b.status });
      if (b.position_std_m) set($("ball-std"), { cx: b.position[0], cy: b.position[1], r: b.position_std_m });
      if (b.velocity_mps) {
        const v = b.velocity_mps;
        set($("ball-velocity"), { x1: b.position[0], y1: b.position[1],
                                  x2: b.position[0] + 0.5 * v[0], y2: b.position[1] + 0.5 * v[1] });
      }
      $("ball-text").textContent = `(${fmt(b.position[0])}, ${fmt(b.position[1])}) m, ${b.status}` +
        (b.velocity_mps ? `, v (${fmt(b.velocity_mps[0])}, ${fmt(b.velocity_mps[1])}) m/s` : "") +
        (b.position_std_m ? `, σ ${fmt(b.position_std_m, 3)} m` : "");
    } else {
      $("ball-text").textContent = "not seen";
    }
    set($("ball-path"), { points: pts(f.predicted_path) });
    show($("intercept"), !!f.intercept);
    if (f.intercept) set($("intercept"), { cx: f.intercept[0], cy: f.intercept[1] });

    $("cycle").textContent = f.cycle;
    $("time").textContent = `${fmt(f.time_s)} s (clock ${fmt(f.stamp_s)} s)`;
    $("behaviour").textContent = f.behaviour;
    $("task").textContent = f.task;
    const ul = $("predicates");
    ul.replaceChildren();
    for (const p of f.predicates) {
      const li = document.createElement("li");
      li.textContent = p;
      ul.appendChild(li);
    }
    $("switch").textContent = f.last_switch || "–";
    const c = f.command;
    $("command-text").textContent = `u ${fmt(c.linear_mps)} m/s, ω ${fmt(c.angular_radps)} rad/s` +
      `${c.kick ? ", KICK" : ""}, vision ${c.vision}`;
    const s = f.score;
    $("score").textContent = s ? `${s.saves} saves, ${s.goals} goals, ${s.wide} wide, ${s.stopped} stopped`
                               : "not in this source";
    const h = f.health;
    const okText = (ok) => ok ? "ok" : "FAILED";
    $("health").innerHTML = "";
    $("health").append(
      span(`odometry ${okText(h.odometry_ok)}`, h.odometry_ok), ", ",
      span(`ranges ${okText(h.ranges_ok)}`, h.ranges_ok), ", ",
      `${h.dropped_frames} frames dropped, watchdog stops ${h.watchdog_stops ?? "not recorded"}` +
      (h.command_failures !== null && h.command_failures !== undefined ? `, ${h.command_failures} refused commands` : ""));
    const r = f.referee;
    $("referee").textContent = r ? `restart ${r.restarts}${r.restart_now ? " (now)" : ""}` : "none";
    $("fault").textContent = f.fault || "none";
  }

  function span(text, ok) {
    const el = document.createElement("span");
    el.textContent = text;
    el.className = ok ? "ok" : "bad";
    return el;
  }

  // --- recording playback ---
  function showIndex(i) {
    if (!state.frames.length) return;
    state.index = Math.max(0, Math.min(state.frames.length - 1, i));
    const f = state.frames[state.index];
    state.playT = f.stamp_s;
    $("timeline").value = state.index;
    $("position").textContent = `${state.index + 1} / ${state.frames.length}`;
    draw(f, []);
  }

  function setPlaying(on) {
    state.playing = on && state.mode === "recording" && state.frames.length > 0;
    $("play").textContent = state.playing ? "pause" : "play";
    state.lastWall = null;
  }

  function tick(wall) {
    if (state.playing) {
      if (state.lastWall !== null) {
        const speed = Number($("speed").value) || 1;
        state.playT += (wall - state.lastWall) / 1000 * speed;
        let i = state.index;
        const fr = state.frames;
        // A gap of more than a second (a restart, a stall) is skipped, not waited out.
        if (i + 1 < fr.length && fr[i + 1].stamp_s - state.playT > 1.0) state.playT = fr[i + 1].stamp_s;
        while (i + 1 < fr.length && fr[i + 1].stamp_s <= state.playT) i++;
        if (i !== state.index) { const t = state.playT; showIndex(i); state.playT = t; }
        if (i + 1 >= fr.length) setPlaying(false);
      }
      state.lastWall = wall;
    }
    requestAnimationFrame(tick);
  }

  $("play").addEventListener("click", () => setPlaying(!state.playing));
  $("step").addEventListener("click", () => { setPlaying(false); showIndex(state.index + 1); });
  $("step-back").addEventListener("click", () => { setPlaying(false); showIndex(state.index - 1); });
  $("timeline").addEventListener("input", (e) => { setPlaying(false); showIndex(Number(e.target.value)); });
  document.addEventListener("keydown", (e) => {
    if (e.key === " ") { e.preventDefault(); setPlaying(!state.playing); }
    else if (e.key === "ArrowRight") { setPlaying(false); showIndex(state.index + 1); }
    else if (e.key === "ArrowLeft") { setPlaying(false); showIndex(state.index - 1); }
  });

  // --- live ---
  function drawLive() {
    const frames = [...state.live.values()].sort((a, b) => a.robot - b.robot);
    const sel = $("robot");
    if (sel.options.length !== frames.length) {
      const keep = sel.value;
      sel.replaceChildren(...frames.map((f) => new Option(`robot ${f.robot}`, f.robot)));
      if (keep) sel.value = keep;
    }
    const main = frames.find((f) => String(f.robot) === sel.value) || frames[0];
    if (main) draw(main, frames);
    $("status").textContent = `live: ${frames.length} robot${frames.length === 1 ? "" : "s"}`;
  }

  // --- the websocket ---
  function connect() {
    const ws = new WebSocket(`ws://${location.host}/ws`);
    ws.onmessage = (ev) => {
      let m;
      try { m = JSON.parse(ev.data); } catch (e) { fail(`bad message from the viewer: ${e}`); return; }
      switch (m.kind) {
        case "error": fail(m.message); break;
        case "recording":
          state.mode = "recording";
          state.total = m.total;
          state.frames = [];
          $("source").textContent = `recording ${m.name}` +
            (m.trailing_bytes ? ` (${m.trailing_bytes} bytes after the last complete cycle ignored)` : "");
          $("timeline").max = Math.max(0, m.total - 1);
          break;
        case "frames":
          if (state.mode === "recording") {
            for (const f of m.frames) state.frames.push(f);
            $("status").textContent = `loading ${state.frames.length} / ${state.total}`;
            if (state.frames.length === m.frames.length) showIndex(0);
          } else {
            for (const f of m.frames) state.live.set(f.robot, f);
            drawLive();
          }
          break;
        case "done":
          $("status").textContent = `${state.frames.length} cycles loaded`;
          document.body.setAttribute("data-loaded", "true");
          break;
        case "live":
          state.mode = "live";
          $("source").textContent = "live telemetry";
          $("status").textContent = "live: waiting for telemetry";
          for (const id of ["play", "step", "step-back", "timeline", "speed"]) $(id).disabled = true;
          $("robot-row").hidden = false;
          document.body.setAttribute("data-loaded", "true");
          break;
        default: fail(`unknown message kind ${m.kind}`);
      }
    };
    ws.onerror = () => { if (!state.mode) fail(`cannot reach the viewer at ${location.host}`); };
    ws.onclose = () => {
      if ($("error").hidden) $("status").textContent += " (connection closed)";
    };
  }
  $("robot").addEventListener("change", drawLive);
  connect();
  requestAnimationFrame(tick);
})();
