// The page in a real browser: Debian's Chromium, headless, driven over the DevTools protocol by
// puppeteer-core, loading build/web/ from a static server on 127.0.0.1. It moves the mouse as a
// person would (pointer events, over real time) and asserts on the state the page exposes
// (window.sharcPage): the core's output of the last frame and a per-frame log.
//
//   node web/test/browser_test.mjs --site BUILD/web --node-modules BUILD/web-node/node_modules
//        [--screenshot BUILD/web/screenshot.png] [--chromium /usr/bin/chromium] [--viewport 1440x820]
//
// Exit 0: passed; 1: failed; 77: skipped (no Chromium, or emscripten absent so the page was not built).
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { join, resolve } from 'node:path';
import { serve } from '../serve.mjs';

const args = Object.fromEntries(process.argv.slice(2).reduce((a, v, i, all) =>
  (v.startsWith('--') ? [...a, [v.slice(2), all[i + 1]]] : a), []));
const site = args.site;
const chromium = args.chromium ?? '/usr/bin/chromium';
const screenshot = args.screenshot ?? (site && join(site, 'screenshot.png'));
const SKIP = 77;
const [viewWidth, viewHeight] = (args.viewport ?? '1440x820').split('x').map(Number);

function skip(why) {
  console.log(`SKIPPED: ${why}`);
  process.exit(SKIP);
}
if (!existsSync(chromium)) skip(`no Chromium at ${chromium} (scripts/setup.sh installs Debian's chromium)`);
if (!site || !existsSync(join(site, 'sharc.wasm'))) {
  if (!args.emscripten || !existsSync(args.emscripten))
    skip('emscripten is not installed, so the page was not built (scripts/setup.sh installs it)');
  console.error(`FAILED: emscripten is installed but ${site}/sharc.wasm is missing: run scripts/build_web.sh`);
  process.exit(1);
}
let puppeteer;
try {
  puppeteer = createRequire(join(resolve(args['node-modules'] ?? '.'), '..', 'package.json'))('puppeteer-core');
} catch (e) {
  console.error(`FAILED: puppeteer-core not found in ${args['node-modules']} (scripts/build_web.sh installs it ` +
                `with npm ci from web/package-lock.json): ${e.message}`);
  process.exit(1);
}

const failures = [];
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
function check(ok, what, detail = '') {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${detail ? `: ${detail}` : ''}`);
  if (!ok) failures.push(what);
}
const fmt = (v) => v.map((x) => x.toFixed(3)).join(', ');
function allFinite(o) {
  if (typeof o === 'number') return Number.isFinite(o);
  if (Array.isArray(o)) return o.every(allFinite);
  if (o && typeof o === 'object') return Object.values(o).every(allFinite);
  return true;
}

const { server, url } = await serve(site, 0);
const profile = mkdtempSync(join(tmpdir(), 'sharc-chromium-'));
const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: false,  // the flag is given below as it is, not puppeteer's variant of it
  userDataDir: profile,
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
         '--disable-sync', '--no-first-run', `--user-data-dir=${profile}`, `--window-size=${viewWidth},${viewHeight}`],
  defaultViewport: { width: viewWidth, height: viewHeight, deviceScaleFactor: 1 },
  protocolTimeout: 60000,
});
const states = [];  // every state read, for the no-NaN check
let exitCode = 1;
try {
  const page = await browser.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  page.on('request', (r) => { if (!r.url().startsWith(url) && !r.url().startsWith('data:')) pageErrors.push(`network: ${r.url()}`); });
  await page.goto(url, { waitUntil: 'load' });
  await page.waitForFunction(() => window.sharcPage?.ready === true, { timeout: 20000 });

  const state = async () => {
    const s = await page.evaluate(() => window.sharcPage.state());
    states.push(s);
    return s;
  };
  // Client coordinates of a base-frame point, with the scene scrolled into view first (a button click
  // may have scrolled it away in a small window).
  const screen = (x, y) => page.evaluate((a, b) => {
    document.getElementById('scene').scrollIntoView({ block: 'nearest', inline: 'nearest' });
    return window.sharcPage.toScreen(a, b);
  }, x, y);
  const waitOk = () => page.waitForFunction(() => window.sharcPage.state().status === 'ok', { timeout: 5000 });
  const click = (id) => page.click(`#${id}`);
  async function resetPage() {
    await click('reset');
    await waitOk();
  }
  // Presses the left button on the handle, then moves the mouse every frame to
  //   origin + P (handle - origin) + offset      (base frame x, y; P a 2x2 matrix, row-major)
  // computed in the page from the handle's latest position, so that the hand does not lag the robot
  // by a round trip more than it must; lets go at the end unless `keep`. `onFrame(probe)` may end the
  // drag early by returning true. A drag lasts `seconds` of the page's simulated time, not of wall
  // time, so that a machine that starves Chromium for a while (the page then runs fewer control
  // periods, at most 100 per frame) does not shorten the motion the checks measure; the wall time is
  // capped at four times as long. (The frame-time and 1 kHz checks are where wall time counts.)
  const probeIn = (rule) => page.evaluate((r) => {
    const s = window.sharcPage.state();
    const h = [s.handle[0] - r.origin[0], s.handle[1] - r.origin[1]];
    const x = r.origin[0] + r.P[0] * h[0] + r.P[1] * h[1] + r.offset[0];
    const y = r.origin[1] + r.P[2] * h[0] + r.P[3] * h[1] + r.offset[1];
    return { t: s.t, handle: s.handle, velocity: s.velocity, force: s.force_base, mode: s.mode, status: s.status,
             selected: s.selected, behaviour: s.behaviour, candidates: s.candidates.map((c) => c.behaviour),
             beliefs: s.candidates.map((c) => c.belief),
             to: window.sharcPage.toScreen(x, y) };
  }, rule).then((p) => { states.push(p); return p; });
  async function drag(rule, seconds, { keep = false, onFrame = null } = {}) {
    let p = await probeIn(rule);
    const [hx, hy] = await screen(p.handle[0], p.handle[1]);
    await page.mouse.move(hx, hy);
    await page.mouse.down();
    const t0 = Date.now();
    const start = p.t;
    while (p.t - start < seconds && Date.now() - t0 < 4000 * seconds) {
      p = await probeIn(rule);
      await page.mouse.move(p.to[0], p.to[1]);
      if (onFrame && onFrame(p) === true) break;
      await sleep(10);
    }
    if (!keep) await page.mouse.up();
    return state();
  }
  const pull = (offset) => ({ origin: [0, 0], P: [1, 0, 0, 1], offset });
  // The hand stays on the line from `from` along `u`, `lead` metres ahead of the handle's projection.
  const along = (from, u, lead) => ({ origin: from, P: [u[0] * u[0], u[0] * u[1], u[1] * u[0], u[1] * u[1]],
                                      offset: [lead * u[0], lead * u[1]] });
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1];
  const norm = (a) => Math.hypot(a[0], a[1]);

  await waitOk();
  let s = await state();
  check(s.classes.length === 4 && s.candidates.length === 4 && s.config.mass === 10 && s.config.damping === 255,
        'the bundled configuration and model are loaded',
        `${s.candidates.length} candidates, M ${s.config.mass} kg, D ${s.config.damping} N s/m, classes ${s.classes}`);

  // 1. A drag moves the robot the way it points (here +x, up the screen: toward no candidate).
  const start = s.handle.slice(0, 2);
  const aim = [1, 0];
  s = await drag(pull([0.07 * aim[0], 0.07 * aim[1]]), 1.5);
  let moved = sub(s.handle, start);
  const cosine = dot(moved, aim) / (norm(moved) || 1);
  check(dot(moved, aim) > 0.05 && cosine > Math.cos(Math.PI / 12), 'a drag moves the robot the way it points',
        `moved (${fmt(moved)}) m for a drag along (${fmt(aim)}): ${(Math.acos(Math.min(1, cosine)) * 180 / Math.PI).toFixed(1)} deg off`);

  // 2. Dragging along a candidate's path: read as coinciding, and that candidate is selected.
  await resetPage();
  s = await state();
  const goal = 0;
  const from = s.candidates[goal].start.slice(0, 2);
  const to = s.candidates[goal].position.slice(0, 2);
  const u = sub(to, from).map((c) => c / norm(sub(to, from)));
  const seen = new Set();
  let selectedAt = null;
  s = await drag(along(from, u, 0.05), 4, {
    keep: true,
    onFrame: (p) => {
      seen.add(p.candidates[goal]);
      if (p.selected >= 0 && selectedAt === null) selectedAt = p;
      return selectedAt !== null && p.t - selectedAt.t > 0.25;  // the robot takes over: time to let go
    },
  });
  check(seen.has('coinciding'), `dragging along the path to #${goal} is read as coinciding`, `read as: ${[...seen].join(', ')}`);
  check(selectedAt?.selected === goal, `... and selects #${goal}`,
        selectedAt ? `selected #${selectedAt.selected} at t = ${selectedAt.t.toFixed(2)} s` : 'nothing selected in 4 s');
  // The target belief (the default rule, belief, selects by it): on #0 when it is selected.
  const beliefs = selectedAt?.beliefs ?? [];
  const beliefSum = beliefs.reduce((a, b) => a + b, 0);
  check(s.config.prediction === 'belief' && beliefs.length === 4 && Math.abs(beliefSum - 1) < 1e-9 &&
        beliefs.every((b, i) => i === goal || b < beliefs[goal]) && beliefs[goal] >= s.config.belief_select,
        `... with the target belief on #${goal}`, `belief at the selection: ${beliefs.map((b) => b.toFixed(3)).join(', ')} ` +
        `(selects at ${s.config.belief_select})`);
  if (screenshot) {
    // Paused while the picture is taken (it takes longer than a frame): the robot must not run past
    // the hand meanwhile, which would read as the hand holding it back.
    await page.evaluate(() => window.sharcPage.setPaused(true));
    await page.mouse.move(...(await probeIn(along(from, u, 0.05))).to);
    await sleep(100);
    await page.screenshot({ path: screenshot });
    console.log(`screenshot: ${screenshot}`);
    await page.evaluate(() => window.sharcPage.setPaused(false));
  }

  // 3. Pushing against the motion turns the controller passive. (Let go first: the robot carries on
  // toward the target by itself; then grab it again and hold it back.)
  await page.mouse.up();
  await sleep(150);
  let passiveAt = null;
  const opposeFrom = await state();
  const opposeStart = opposeFrom.t;
  check(opposeFrom.mode === 'active' || opposeFrom.mode === 'guiding', 'the robot carries on toward the target',
        `mode ${opposeFrom.mode}`);
  if (process.env.SHARC_DEBUG) console.log((await page.evaluate(() => window.sharcPage.frames())).slice(-80).map((f) => `${f.t.toFixed(3)} ${f.mode} ${f.behaviour} ${f.selected} ${f.force.toFixed(1)}`).join('\n'));
  s = await drag(pull([-0.08 * u[0], -0.08 * u[1]]), 2, {
    onFrame: (p) => {
      if (p.mode === 'passive' && passiveAt === null) passiveAt = p;
      return passiveAt !== null;
    },
  });
  check(passiveAt !== null, 'pushing against the motion turns the controller passive',
        passiveAt ? `passive after ${(passiveAt.t - opposeStart).toFixed(2)} s of opposing (behaviour ${passiveAt.behaviour})`
                  : `mode still ${s.mode}`);

  // 4. Passive mode never selects a target, even when dragged straight along a candidate's path.
  await resetPage();
  await click('shared');
  s = await state();
  const selectedBefore = s.counters.targets_selected;
  const firstPassiveFrame = await page.evaluate(() => window.sharcPage.frameCount()) + 1;
  const p0 = s.handle.slice(0, 2);
  s = await drag(along(from, u, 0.05), 3);
  if (process.env.SHARC_DEBUG) console.log((await page.evaluate(() => window.sharcPage.frames())).slice(-200).map((f) => `P ${f.n} ${f.t.toFixed(3)} ${f.mode} ${f.status} ${f.behaviour} ${f.selected} ${f.force.toFixed(1)}`).join('\n'));
  const frames = (await page.evaluate(() => window.sharcPage.frames())).filter((f) => f.n >= firstPassiveFrame);
  const selectedFrames = frames.filter((f) => f.selected >= 0 || !(f.mode === 'passive' || f.mode === 'hold'));
  check(!s.shared && frames.length > 100 && selectedFrames.length === 0 && s.counters.targets_selected === selectedBefore,
        'passive mode never selects a target',
        `${frames.length} frames, ${selectedFrames.length} with a selection or another mode; moved ` +
        `${dot(sub(s.handle, p0), u).toFixed(3)} m along the path to #${goal}`);
  check(dot(sub(s.handle, p0), u) > 0.1, '... while the drag did move the robot along that path');
  await click('shared');

  // 5. Frame time at 1 kHz sub-stepping, with the simulated operator driving (watch mode). Measured
  // from a DevTools trace as the main thread's CPU time per frame: the animation-frame callback (the
  // sub-steps of the core and the drawing) plus the style, layout and paint after it. CPU time, not
  // wall time, so that another process taking the core away from Chromium on a shared machine is not
  // counted as the page's cost; the wall time is reported beside it.
  await resetPage();
  await click('watch');
  await page.evaluate(() => window.sharcPage.resetStats());
  const firstWatchFrame = await page.evaluate(() => window.sharcPage.frameCount()) + 1;
  await page.tracing.start({ categories: ['devtools.timeline'] });
  await sleep(6000);
  const stats = await page.evaluate(() => window.sharcPage.stats());  // before the trace is collected
  const traceEvents = JSON.parse(Buffer.from(await page.tracing.stop()).toString('utf8')).traceEvents;
  s = await state();
  await click('watch');
  const fired = traceEvents.filter((e) => e.name === 'FireAnimationFrame' && e.ph === 'X').sort((a, b) => a.ts - b.ts);
  const frameCost = fired.map((e) => ({ ts: e.ts, cpu: 0, wall: 0 }));
  // Each frame: its callback and the rendering work after it, up to the next frame's callback. Only
  // outermost events count (Paint nests in Paint, a forced Layout can nest in the callback).
  const counted = new Set(['FireAnimationFrame', 'UpdateLayoutTree', 'Layout', 'PrePaint', 'Paint', 'Layerize', 'HitTest']);
  const mainThread = traceEvents.filter((x) => counted.has(x.name) && x.ph === 'X' && fired.length &&
                                        x.pid === fired[0].pid && x.tid === fired[0].tid).sort((a, b) => a.ts - b.ts);
  let k = 0;
  let coveredUntil = -Infinity;
  for (const e of mainThread) {
    if (e.ts < coveredUntil) continue;  // inside an event already counted
    coveredUntil = e.ts + e.dur;
    while (k + 1 < frameCost.length && frameCost[k + 1].ts <= e.ts) k += 1;
    if (frameCost.length && e.ts >= frameCost[k].ts) {
      frameCost[k].cpu += e.tdur ?? e.dur;
      frameCost[k].wall += e.dur;
    }
  }
  if (process.env.SHARC_DEBUG) {
    for (const f of frameCost.filter((x) => x.cpu > 8000)) {
      const inside = traceEvents.filter((e) => e.ph === 'X' && e.ts >= f.ts && e.ts < f.ts + f.wall && e.dur > 300)
        .map((e) => `${e.name} ${(e.dur / 1000).toFixed(1)}/${((e.tdur ?? 0) / 1000).toFixed(1)} ms`);
      console.log(`frame cpu ${(f.cpu / 1000).toFixed(1)} ms wall ${(f.wall / 1000).toFixed(1)} ms: ${inside.join(', ')}`);
    }
  }
  const q = (values, p) => { const v = values.slice().sort((a, b) => a - b); return v[Math.min(v.length - 1, Math.floor(p * v.length))] ?? NaN; };
  const cpuMs = frameCost.map((f) => f.cpu / 1000);
  const wallMs = frameCost.map((f) => f.wall / 1000);
  // Each frame runs one 1 ms step per millisecond since the previous frame (the remainder carried):
  // the loop's own bookkeeping, whatever else the machine is doing.
  const watchFrames = (await page.evaluate(() => window.sharcPage.frames())).filter((f) => f.n >= firstWatchFrame);
  const stepsRun = watchFrames.reduce((n, f) => n + f.steps, 0);
  const msOwed = watchFrames.reduce((n, f) => n + f.owedMs, 0);
  // The wall-clock rate follows from that bookkeeping unless a frame came 100 ms or more late, where the
  // page drops time on purpose (no burst of catch-up steps). Such a frame says the machine was too busy
  // (CI shares it), not that the loop is wrong, so the rate is only held to 1 kHz when none was capped.
  const cappedFrames = watchFrames.filter((f) => f.owedMs >= 100).length;
  check(stats.frames > 200 && (cappedFrames > 0 || (stats.stepRate > 950 && stats.stepRate < 1050)),
        'the control loop runs at 1 kHz (unless the machine was too busy and frames were capped)',
        `${stats.steps} steps in ${stats.wall.toFixed(2)} s over ${stats.frames} frames: ` +
        `${(stats.stepRate / 1000).toFixed(3)} kHz, ${cappedFrames} frames capped at 100 steps`);
  check(watchFrames.length > 200 && Math.abs(stepsRun - msOwed / (s.config.period * 1000)) <= 1,
        'each frame runs one control period per elapsed millisecond',
        `${stepsRun} steps for ${msOwed.toFixed(1)} ms over ${watchFrames.length} frames, ` +
        `${watchFrames.filter((f) => f.owedMs >= 100).length} frames capped at 100 steps`);
  check(cpuMs.length > 200 && Math.max(...cpuMs) < 16, 'every frame (1 kHz sub-steps + drawing + rendering) below 16 ms',
        `${cpuMs.length} frames, main-thread CPU per frame: median ${q(cpuMs, 0.5).toFixed(2)} ms, p95 ` +
        `${q(cpuMs, 0.95).toFixed(2)} ms, max ${Math.max(...cpuMs).toFixed(2)} ms; wall: median ${q(wallMs, 0.5).toFixed(2)} ms, ` +
        `p95 ${q(wallMs, 0.95).toFixed(2)} ms, max ${Math.max(...wallMs).toFixed(2)} ms; the core alone (wall, page's ` +
        `own clock): median ${stats.simP50.toFixed(2)} ms, p95 ${stats.simP95.toFixed(2)} ms`);
  check(s.counters.targets_selected >= 1, 'watch mode: the simulated operator gets a target selected',
        `selected ${s.counters.targets_selected}, reached ${s.counters.targets_reached}`);

  // 6. Hostile values typed into the fields are refused with the core's message; nothing breaks.
  const typeInto = async (id, text) => {
    await page.click(`#${id}`, { clickCount: 3 });
    await page.keyboard.press('Backspace');
    await page.keyboard.type(text);
    await page.keyboard.press('Enter');
    return page.$eval('#config-error', (e) => e.textContent);
  };
  // The core's texts (ControllerConfig::validate), whole; the last one's explanation follows the number.
  const hostile = [
    ['mass-text', 'abc', 'admittance.mass[0]: must be > 0 [kg]'],
    ['mass-text', '1e999', 'admittance.mass[0]: must be > 0 [kg]'],
    ['mass-text', '-4', 'admittance.mass[0]: must be > 0 [kg]'],
    ['damping-text', 'NaN', 'admittance.damping[0]: must be > 0 [N s/m]'],
    ['damping-text', '0', 'admittance.damping[0]: must be > 0 [N s/m]'],
    ['mass-text', '0.1', 'admittance.damping[0]: damping * period / mass = 2.550000 >= 1: the discrete admittance'],
  ];
  for (const [field, text, message] of hostile) {
    const shown = await typeInto(field, text);
    check(message.endsWith('admittance') ? shown.startsWith(message) : shown === message,
          `'${text}' in ${field} is refused with the core's message`, shown);
  }
  s = await state();
  check(s.config.mass === 10 && s.config.damping === 255, '... and the admittance is unchanged');
  const countersBefore = s.counters;
  const accepted = await typeInto('mass-text', '12.5');
  s = await state();
  check(accepted === '' && s.config.mass === 12.5, 'a valid M is accepted', `M = ${s.config.mass} kg`);
  // The running controller takes it: no restart, no re-tare, the counters go on.
  check(s.counters.cycles >= countersBefore.cycles && s.status !== 'taring' &&
        Object.keys(countersBefore).every((k) => s.counters[k] >= countersBefore[k]),
        'a slider does not reset the counters', `cycles ${countersBefore.cycles} -> ${s.counters.cycles}, status ${s.status}`);
  await typeInto('mass-text', '10');

  // The prediction rule: chosen from the selector and checked by the core, which also refuses a name
  // it does not know (an option edited in the page, as a hostile user could).
  await page.select('#prediction', 'paper');
  s = await state();
  const paperMessage = await page.$eval('#config-error', (e) => e.textContent);
  check(s.config.prediction === 'paper' && paperMessage === '', 'the prediction rule can be switched to the paper\'s',
        `rule ${s.config.prediction}`);
  await page.$eval('#prediction option[value=belief]', (o) => { o.value = 'vote'; });
  await page.select('#prediction', 'vote');
  const voteMessage = await page.$eval('#config-error', (e) => e.textContent);
  s = await state();
  check(voteMessage === "targets.prediction: 'vote' is not one of paper, belief" && s.config.prediction === 'paper',
        'an unknown prediction rule is refused with the core\'s message', `${voteMessage}; rule ${s.config.prediction}`);
  await page.$eval('#prediction option[value=vote]', (o) => { o.value = 'belief'; });
  await page.select('#prediction', 'belief');
  s = await state();
  check(s.config.prediction === 'belief', '... and switched back to belief', `rule ${s.config.prediction}`);

  // The robot's interface: the real arm's delay and ripple, chosen from the selector; the session
  // refuses a profile it does not know with the simulator's message.
  await page.select('#interface', 'iiwa_stack');
  s = await state();
  check(s.config.interface === 'iiwa_stack', 'the arm can be put behind the iiwa_stack interface',
        `interface ${s.config.interface}`);
  await page.$eval('#interface option[value=none]', (o) => { o.value = 'fri'; });
  await page.select('#interface', 'fri');
  const friMessage = await page.$eval('#config-error', (e) => e.textContent);
  s = await state();
  check(friMessage.includes("'fri' is not one of none, iiwa_stack") && s.config.interface === 'iiwa_stack',
        'an unknown interface profile is refused', `${friMessage}; interface ${s.config.interface}`);
  await page.$eval('#interface option[value=fri]', (o) => { o.value = 'none'; });
  await page.select('#interface', 'none');
  s = await state();
  check(s.config.interface === 'none', '... and switched back to none', `interface ${s.config.interface}`);

  // 7. Candidates: a click adds one, a drag moves it, a double-click removes it.
  await resetPage();
  const [cx, cy] = await screen(0.7, 0.0);
  await page.mouse.click(cx, cy);
  await page.waitForFunction(() => window.sharcPage.state().candidates.length === 5, { timeout: 2000 }).catch(() => {});
  s = await state();
  check(s.candidates.length === 5 && Math.abs(s.candidates[4].position[0] - 0.7) < 0.005 &&
        Math.abs(s.candidates[4].position[1]) < 0.005, 'a click adds a candidate there',
        `${s.candidates.length} candidates, the new one at (${fmt(s.candidates.at(-1).position)})`);
  const [dx, dy] = await screen(0.7, -0.2);
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  await page.mouse.move(dx, dy, { steps: 8 });
  await page.mouse.up();
  s = await state();
  check(Math.abs(s.candidates[4].position[1] + 0.2) < 0.005, 'dragging a candidate moves it',
        `now at (${fmt(s.candidates[4].position)})`);
  await page.mouse.click(dx, dy, { count: 2 });
  await page.waitForFunction(() => window.sharcPage.state().candidates.length === 4, { timeout: 2000 }).catch(() => {});
  s = await state();
  check(s.candidates.length === 4, 'a double-click removes it', `${s.candidates.length} candidates`);

  // 8. Learned targets: with targets.source both, two stops of the hand at a spot, each left back toward
  // home (a stop is a visit once it is left turning), make it a candidate, shown as learned beside the
  // given ones; back to given, only those remain.
  await page.select('#target-source', 'both');
  await waitOk();
  s = await state();
  check(s.config.target_source === 'both' && s.candidates.length === 4, 'the targets can also be learned',
        `targets.source ${s.config.target_source}, ${s.candidates.length} candidates`);
  if (s.shared) await click('shared');  // passive: only the hand moves the arm
  const home = [s.handle[0], s.handle[1]];
  const spot = [home[0] + 0.15, home[1] + 0.1];
  const at = (p) => ({ origin: [0, 0], P: [0, 0, 0, 0], offset: p });
  for (const to of [spot, home, spot, home]) await drag(at(to), 2.5);
  s = await state();
  // The dwell begins as the spring's pull over D falls below dwell_speed: dwell_speed D / k short of
  // the spot (2.55 cm with the bundled values; tests/test_web_session.cpp works it out).
  const near = (p) => Math.hypot(p[0] - spot[0], p[1] - spot[1]) < 0.0355;
  const place = s.learned.find((p) => near(p.position));
  check(place !== undefined && place.promoted && place.visits >= 2, 'two stops at a spot, each left, make it a learned place',
        s.learned.map((p) => `(${fmt(p.position)}) ${p.visits} visits${p.promoted ? ', promoted' : ''}`).join('; '));
  check(s.candidates.slice(0, 4).every((c) => !c.learned) && s.candidates.slice(4).some((c) => c.learned && near(c.position)),
        '... and a candidate, marked learned after the given ones',
        s.candidates.map((c) => `(${fmt(c.position)})${c.learned ? ' learned' : ''}`).join('; '));
  await page.select('#target-source', 'given');
  await waitOk();
  s = await state();
  check(s.candidates.length === 4 && s.candidates.every((c) => !c.learned), '... and only the given ones with given targets',
        `${s.candidates.length} candidates`);
  if (!s.shared) await click('shared');

  // 9. A yank far beyond the force limit: a protective stop, never a NaN; released, it recovers.
  s = await drag(pull([0.6, -0.6]), 0.8);
  const stopped = (await page.evaluate(() => window.sharcPage.frames())).some((f) => f.status === 'protective_stop');
  check(stopped, 'a yank above the 140 N force limit makes a protective stop');
  await waitOk();
  check(states.every(allFinite), 'every state read was finite', `${states.length} states`);
  check(pageErrors.length === 0, 'no page errors, no requests off the local server', pageErrors.join(' | '));
  exitCode = failures.length === 0 ? 0 : 1;
} catch (e) {
  console.error(`FAILED: ${e.stack ?? e}`);
} finally {
  await browser.close();
  server.close();
  rmSync(profile, { recursive: true, force: true });
}
console.log(failures.length === 0 && exitCode === 0 ? 'browser test passed' : `browser test FAILED: ${failures.join('; ')}`);
process.exit(exitCode);
