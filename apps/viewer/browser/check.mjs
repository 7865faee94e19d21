// Drives the system Chromium against the viewer page (run by tests/browser.rs).
// Usage: node check.mjs CONFIG.json. Talks only to the 127.0.0.1 URLs in CONFIG.
// Exit status 0 when every check passed; prints one line per check.
import { readFileSync } from "node:fs";
import { chromium } from "playwright-core";

const cfg = JSON.parse(readFileSync(process.argv[2], "utf8"));
const expected = cfg.expected; // per cycle: { keeper: [x, y, heading] | null, ball: [x, y] | null, behaviour }
let passed = 0, failed = 0;
const check = (name, ok, detail = "") => {
  if (ok) passed++; else failed++;
  console.log(`${ok ? "ok  " : "FAIL"} ${name}${detail ? ": " + detail : ""}`);
  return ok;
};

for (const u of [cfg.url, cfg.bad_url, cfg.live_url, cfg.camera_url, cfg.camera_live_url]) {
  if (!/^http:\/\/127\.0\.0\.1:\d+\/$/.test(u)) throw new Error(`refusing a non-local URL ${u}`);
}

// A fresh profile directory (playwright passes it as --user-data-dir).
const browser = await chromium.launchPersistentContext(cfg.profile_dir, {
  executablePath: cfg.chromium,
  headless: true,
  args: ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  viewport: { width: 1400, height: 820 },
  timeout: 60000,
});
try {
  const page = await browser.newPage();
  page.on("pageerror", (e) => check("no script error on the page", false, String(e)));
  await page.goto(cfg.url);
  await page.waitForSelector("body[data-loaded=true]", { timeout: 60000 });

  // What the page draws, read in one go so cycle and drawing belong together.
  const read = () => page.evaluate(() => {
    const $ = (id) => document.getElementById(id);
    const visible = (el) => el.getAttribute("visibility") === "visible";
    const m = /translate\(([^ ]+) ([^)]+)\) rotate\(([^)]+)\)/.exec($("keeper").getAttribute("transform") || "");
    return {
      cycle: Number($("field").getAttribute("data-cycle")),
      cycleText: $("cycle").textContent,
      keeper: visible($("keeper")) && m ? [Number(m[1]), Number(m[2]), Number(m[3]) * Math.PI / 180] : null,
      ball: visible($("ball")) ? [Number($("ball").getAttribute("cx")), Number($("ball").getAttribute("cy"))] : null,
      behaviour: $("behaviour").textContent,
    };
  });
  const near = (a, b, tol) => Math.abs(a - b) <= tol;
  const angleNear = (a, b) => near(Math.atan2(Math.sin(a - b), Math.cos(a - b)), 0, 1e-9);
  const matches = (s) => {
    const e = expected[s.cycle];
    if (!e) return `cycle ${s.cycle} is not in the recording`;
    if (String(s.cycle) !== s.cycleText) return `cycle label ${s.cycleText} ≠ drawn cycle ${s.cycle}`;
    if ((e.keeper === null) !== (s.keeper === null)) return `keeper shown ${s.keeper !== null}, expected ${e.keeper !== null}`;
    if (e.keeper && !(near(s.keeper[0], e.keeper[0], 1e-9) && near(s.keeper[1], e.keeper[1], 1e-9) && angleNear(s.keeper[2], e.keeper[2])))
      return `keeper drawn at ${s.keeper}, recorded ${e.keeper}`;
    if ((e.ball === null) !== (s.ball === null)) return `ball shown ${s.ball !== null}, expected ${e.ball !== null}`;
    if (e.ball && !(near(s.ball[0], e.ball[0], 1e-9) && near(s.ball[1], e.ball[1], 1e-9)))
      return `ball drawn at ${s.ball}, recorded ${e.ball}`;
    if (s.behaviour !== e.behaviour) return `behaviour label ${s.behaviour}, recorded ${e.behaviour}`;
    return "";
  };

  let s = await read();
  check("first cycle shown after loading", s.cycle === 0 && matches(s) === "", matches(s));

  // Stepping: one cycle per click, each drawn as recorded.
  let bad = "";
  for (let i = 1; i <= cfg.steps; i++) {
    await page.click("#step");
    s = await read();
    if (s.cycle !== i) { bad = `after ${i} steps the page shows cycle ${s.cycle}`; break; }
    const why = matches(s);
    if (why) { bad = why; break; }
  }
  check(`${cfg.steps} steps forward, each cycle as recorded`, bad === "", bad);
  await page.click("#step-back");
  s = await read();
  check("a step back", s.cycle === cfg.steps - 1 && matches(s) === "", `cycle ${s.cycle} ${matches(s)}`);

  // Scrubbing the timeline.
  const scrub = (i) => page.evaluate((i) => {
    const t = document.getElementById("timeline");
    t.value = String(i);
    t.dispatchEvent(new Event("input", { bubbles: true }));
  }, i);
  bad = "";
  for (const i of cfg.scrub_to) {
    await scrub(i);
    s = await read();
    if (s.cycle !== i) { bad = `scrubbed to ${i}, page shows ${s.cycle}`; break; }
    const why = matches(s);
    if (why) { bad = `at ${i}: ${why}`; break; }
  }
  check(`timeline scrubbed to ${cfg.scrub_to.length} places`, bad === "", bad);

  // Playing: the drawn cycle advances and each sampled one is drawn as recorded.
  // At 1× a 30 Hz recording advances ~30 cycles a second: 2 s of samples stay
  // well inside it, so the pause below is checked away from the end.
  await scrub(0);
  await page.selectOption("#speed", "1");
  await page.click("#play");
  const seen = [];
  bad = "";
  for (let k = 0; k < 20; k++) {
    await page.waitForTimeout(100);
    s = await read();
    seen.push(s.cycle);
    const why = matches(s);
    if (why) { bad = why; break; }
  }
  const rising = seen.every((c, i) => i === 0 || c >= seen[i - 1]);
  const distinct = new Set(seen).size;
  check("playing advances the cycles, each drawn as recorded", bad === "" && rising && distinct >= 5,
        `${bad} sampled ${seen.join(",")}`);
  await page.click("#play"); // pause
  const a = (await read()).cycle;
  await page.waitForTimeout(400);
  const b = (await read()).cycle;
  check("pause stops the playhead (before the end)", a === b && b < expected.length - 1,
        `${a} then ${b} of ${expected.length}`);

  // A picture of an interesting cycle.
  await scrub(cfg.screenshot_cycle);
  s = await read();
  check("screenshot cycle drawn as recorded", s.cycle === cfg.screenshot_cycle && matches(s) === "", matches(s));
  await page.screenshot({ path: cfg.screenshot, fullPage: true });

  // A bad recording gives a readable error on the page.
  await page.goto(cfg.bad_url);
  await page.waitForSelector("#error:not([hidden])", { timeout: 30000 });
  const text = await page.textContent("#error");
  check("a bad recording shows a readable error", text.includes(cfg.bad_message), JSON.stringify(text));

  // Live, two robots: the first is drawn in full, the other as a grey body; the
  // robot selector switches.
  await page.goto(cfg.live_url);
  await page.waitForSelector("#field[data-robot]", { timeout: 30000 });
  const [r1, r2] = cfg.live;
  const liveMatch = (s, e) => s.cycle === e.cycle && s.keeper &&
    near(s.keeper[0], e.keeper[0], 1e-9) && near(s.keeper[1], e.keeper[1], 1e-9) &&
    angleNear(s.keeper[2], e.keeper[2]) && s.behaviour === e.behaviour;
  s = await read();
  const others = await page.$$eval("#others rect", (els) => els.map((e) => e.getAttribute("data-robot")));
  const options = await page.$$eval("#robot option", (els) => els.length);
  check("live: robot 1 drawn as sent, robot 2 as another body", liveMatch(s, r1) &&
        others.length === 1 && others[0] === String(r2.robot) && options === 2,
        `${JSON.stringify(s)} others ${others} options ${options}`);
  await page.selectOption("#robot", String(r2.robot));
  s = await read();
  check("live: selecting robot 2 draws it", liveMatch(s, r2), JSON.stringify(s));

  // The camera page: each frame through the set's calibration and the fitted
  // one, drawn as the Rust side computed it (centre and annulus from the
  // files, posts, line points and pose from its own localizer run).
  await page.goto(cfg.camera_url);
  await page.waitForSelector("body[data-loaded=true]", { timeout: 60000 });
  const readCam = () => page.evaluate(() => {
    const $ = (id) => document.getElementById(id);
    const n = (el, a) => Number(el.getAttribute(a));
    return {
      frame: Number($("overlay").getAttribute("data-frame")),
      calibration: $("overlay").getAttribute("data-calibration"),
      centre: [n($("centre-v"), "x1"), n($("centre-h"), "y1")],
      annulus: [n($("body"), "r"), n($("rim"), "r")],
      posts: $("posts").children.length,
      lines: $("lines").children.length,
      posed: !$("pose").textContent.startsWith("none"),
      classesWidth: $("classes").naturalWidth,
      frameWidth: $("frame").naturalWidth,
      blind: [...$("blind").querySelectorAll("polygon")].map((p) =>
        p.getAttribute("points").trim().split(/\s+/).map((xy) => xy.split(",").map(Number))),
    };
  });
  // Even-odd ray test: is pixel p inside the polygon?
  const insidePolygon = (p, poly) => {
    let inside = false;
    for (let i = 0, j = poly.length - 1; i < poly.length; j = i++) {
      const [xi, yi] = poly[i], [xj, yj] = poly[j];
      if ((yi > p[1]) !== (yj > p[1]) && p[0] < (xj - xi) * (p[1] - yi) / (yj - yi) + xi) inside = !inside;
    }
    return inside;
  };
  const camMatch = (s, e) => {
    if (s.frame !== e.frame || s.calibration !== e.calibration) return `shows frame ${s.frame} ${s.calibration}, expected ${e.frame} ${e.calibration}`;
    if (!(near(s.centre[0], e.centre[0], 1e-6) && near(s.centre[1], e.centre[1], 1e-6))) return `centre drawn at ${s.centre}, calibration says ${e.centre}`;
    if (!(near(s.annulus[0], e.annulus[0], 1e-6) && near(s.annulus[1], e.annulus[1], 1e-6))) return `annulus ${s.annulus}, calibration says ${e.annulus}`;
    if (s.posts !== e.posts || s.lines !== e.lines || s.posed !== e.posed) return `posts ${s.posts} lines ${s.lines} posed ${s.posed}, localizer gives ${e.posts} ${e.lines} ${e.posed}`;
    if (s.classesWidth !== s.frameWidth || s.frameWidth === 0) return `classes ${s.classesWidth} px wide, frame ${s.frameWidth}`;
    if (s.blind.length !== 1 || s.blind[0].length < 4 || !insidePolygon(e.blind_inside, s.blind[0]))
      return `blind sector ${JSON.stringify(s.blind)} does not hold ${e.blind_inside}`;
    return "";
  };
  const camWait = async (click) => {
    await page.click(click);
    await page.waitForSelector("body[data-loaded=true]", { timeout: 30000 });
  };
  const frames = Math.max(...cfg.camera.map((e) => e.frame)) + 1;
  bad = "";
  for (const [ci, cal] of ["set", "after"].entries()) {
    await camWait(`#cal-${ci}`);
    for (let f = 0; f < frames; f++) {
      const e = cfg.camera.find((x) => x.frame === f && x.calibration === cal);
      const s = await readCam();
      const why = camMatch(s, e);
      if (why) { bad = why; break; }
      await camWait("#next");
    }
    if (bad) break;
  }
  check(`camera page: ${frames} frames through both calibrations, drawn as computed (blind sector included)`, bad === "", bad);
  const fitted = cfg.camera.filter((e) => e.calibration === "after" && e.posed).length;
  check("camera page: the fitted calibration poses every frame", fitted === frames, `${fitted} of ${frames}`);
  await camWait("#cal-1");
  await page.screenshot({ path: cfg.camera_screenshot, fullPage: true });
  await page.goto(cfg.camera_live_url);
  await page.waitForSelector("body[data-loaded=true]", { timeout: 60000 });
  const live = await readCam();
  const where = await page.textContent("#position");
  check("camera page, live: the newest frame and its overlay", where.startsWith("live") && live.frame >= 1 && live.classesWidth === live.frameWidth && live.frameWidth > 0, `${where} ${JSON.stringify(live)}`);
} catch (e) {
  check("browser run", false, String(e && e.stack || e));
} finally {
  await browser.close();
}
console.log(`browser: ${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);
