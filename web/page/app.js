// The page: a live top view (Fig. 4) of sharc's controller on the simulated robot. Everything the
// controller decides comes from the WebAssembly core (sharc.js, web/bindings.cpp); this file draws,
// turns the mouse into the spring's free end, and runs the 1 kHz loop in sub-steps of each frame.
// State for tests and curious users: window.sharcPage (see the end of the file).
'use strict';

(() => {
const sceneCanvas = document.getElementById('scene');
const scene = sceneCanvas.getContext('2d');
const traceCanvas = document.getElementById('trace');
const trace = traceCanvas.getContext('2d');
const $ = (id) => document.getElementById(id);

// Colours by the controller's reading of a path (Table 1) and by mode.
const behaviourColour = {
  none: '#b8bcc4', accompany: '#4f7cac', opposite: '#d1495b',
  coinciding: '#2a9d4b', coinciding_deviation: '#e8a33d',
};
const classColour = (name) => behaviourColour[name] ??
  (name.startsWith('opposite') ? behaviourColour.opposite : '#8a6fb0');
const modeColour = { idle: '#8d939c', active: '#2a9d4b', guiding: '#e8a33d', passive: '#4f7cac', hold: '#d1495b' };

const kMaxStepsPerFrame = 100;  // as Session::kMaxStepsPerAdvance: a hidden tab does not catch up
const kTraceSeconds = 10;
const kPathPoints = 6000;
const kFrameLog = 4000;

let module = null;
let session = null;
let st = null;            // the last state from the core
let periodMs = 1;
let defaults = null;      // the bundled candidates, for "default candidates"
const path = [];          // executed path of the end effector (base x, y)
const traceData = [];     // {t, hand, sensed, mode}
const frameLog = [];      // per frame {t, mode, selected, shared, steps}
const frameMs = [];       // compute time of the recent frames [ms]
const simMs = [];         // of which the core: the sub-steps and reading its state [ms]
const intervalMs = [];    // time between animation frames [ms]
let stepsDone = 0;
let wallStart = 0;
let pointer = null;       // {kind: 'handle'|'candidate'|'click', ...}
let candidateDraft = null;
let lastError = '';
let paused = false;

// ---- geometry: top view, x (forward) up the screen, y (left) to the left -------------------------
const margin = { left: 56, right: 16, top: 34, bottom: 40 };
function box() {
  const c = st.config;
  return { xmin: c.workspace_min[0], xmax: c.workspace_max[0], ymin: c.workspace_min[1], ymax: c.workspace_max[1] };
}
function layout() {
  const b = box();
  const w = sceneCanvas.width - margin.left - margin.right;
  const h = sceneCanvas.height - margin.top - margin.bottom;
  const scale = Math.min(w / (b.ymax - b.ymin), h / (b.xmax - b.xmin));  // px per metre, equal on both axes
  const left = margin.left + (w - scale * (b.ymax - b.ymin)) / 2;
  const top = margin.top + (h - scale * (b.xmax - b.xmin)) / 2;
  return { b, scale, left, top };
}
function toScreen(x, y) {
  const L = layout();
  return [L.left + (L.b.ymax - y) * L.scale, L.top + (L.b.xmax - x) * L.scale];
}
function toWorld(px, py) {
  const L = layout();
  return [L.b.xmax - (py - L.top) / L.scale, L.b.ymax - (px - L.left) / L.scale];
}
function canvasPoint(ev) {
  const r = sceneCanvas.getBoundingClientRect();
  return [(ev.clientX - r.left) * sceneCanvas.width / r.width, (ev.clientY - r.top) * sceneCanvas.height / r.height];
}
function inside(x, y) {
  const b = box();
  return x >= b.xmin && x <= b.xmax && y >= b.ymin && y <= b.ymax;
}

// ---- controls ------------------------------------------------------------------------------------
function candidatesFlat(list) {
  return list.flatMap((p) => [p[0], p[1], p[2]]);
}
function showError(text) {
  lastError = text;
  $('config-error').textContent = text;
}
function applyCandidates(list) {
  const err = session.setCandidates(candidatesFlat(list));
  showError(err);
  return err === '';
}
function applyAdmittance(mass, damping) {
  // The values go to the core as they are (NaN, Infinity and all): its validation decides, and its
  // message is what the user reads. The running controller takes them (no restart): the history goes on.
  const err = session.setAdmittance(mass, damping);
  showError(err);
  syncParams();
  return err;
}
function applyPrediction(rule) {
  // The name goes to the core as it is; the core knows the rules and words the refusal.
  const err = session.setPrediction(rule);
  showError(err);
  if (err === '') clearHistory();
  syncParams();
  return err;
}
function applyTargetSource(source) {
  // Not a live parameter: the controller restarts at the current pose; the learned places stay.
  const err = session.setTargetSource(source);
  showError(err);
  if (err === '') clearHistory();
  syncParams();
  return err;
}
// The candidates placed here (the given ones come first; learned ones follow and are not edited).
function givenPositions() {
  return st.candidates.filter((c) => !c.learned).map((c) => c.position.slice());
}
function applyInterface(profile) {
  // The session restarts at the start pose behind the new interface.
  const err = session.setInterface(profile);
  showError(err);
  if (err === '') clearHistory();
  syncParams();
  return err;
}
function syncParams() {
  const s = session.state();
  $('prediction').value = s.config.prediction;
  $('target-source').value = s.config.target_source;
  $('interface').value = s.config.interface;
  $('mass').value = s.config.mass;
  $('damping').value = s.config.damping;
  $('mass-text').value = s.config.mass;
  $('damping-text').value = s.config.damping;
}
function parseField(text) {
  // Number() of what was typed: '' and junk become NaN, '1e999' Infinity; the core refuses both.
  return text.trim() === '' ? NaN : Number(text);
}
function clearHistory() {
  path.length = 0;
  traceData.length = 0;
}
function setPaused(on) {
  paused = on;
  setToggle($('pause'), paused);
}
function setToggle(el, on) {
  el.classList.toggle('on', on);
  el.setAttribute('aria-pressed', String(on));
}

function wireControls() {
  $('shared').addEventListener('click', () => {
    session.setShared(!st.shared);
    st = session.state();
    setToggle($('shared'), st.shared);
    $('shared').textContent = st.shared ? 'shared' : 'passive';
  });
  $('watch').addEventListener('click', () => {
    session.setWatch(!st.watching);
    st = session.state();
    setToggle($('watch'), st.watching);
  });
  $('pause').addEventListener('click', () => setPaused(!paused));
  $('reset').addEventListener('click', () => {
    session.reset();
    clearHistory();
    showError('');
  });
  $('clear-candidates').addEventListener('click', () => applyCandidates([]));
  $('default-candidates').addEventListener('click', () => applyCandidates(defaults));
  $('mass').addEventListener('change', () => applyAdmittance(Number($('mass').value), st.config.damping));
  $('damping').addEventListener('change', () => applyAdmittance(st.config.mass, Number($('damping').value)));
  $('mass').addEventListener('input', () => { $('mass-text').value = $('mass').value; });
  $('damping').addEventListener('input', () => { $('damping-text').value = $('damping').value; });
  $('prediction').addEventListener('change', () => applyPrediction($('prediction').value));
  $('interface').addEventListener('change', () => applyInterface($('interface').value));
  $('target-source').addEventListener('change', () => applyTargetSource($('target-source').value));
  $('mass-text').addEventListener('change', () => applyAdmittance(parseField($('mass-text').value), st.config.damping));
  $('damping-text').addEventListener('change', () => applyAdmittance(st.config.mass, parseField($('damping-text').value)));

  sceneCanvas.addEventListener('pointerdown', onPointerDown);
  sceneCanvas.addEventListener('pointermove', onPointerMove);
  sceneCanvas.addEventListener('pointerup', onPointerUp);
  sceneCanvas.addEventListener('pointercancel', onPointerUp);
  sceneCanvas.addEventListener('lostpointercapture', () => { if (pointer) endPointer(); });
  sceneCanvas.addEventListener('dblclick', onDoubleClick);
  window.addEventListener('blur', () => { if (pointer) endPointer(); });
}

function nearestCandidate(px, py, radius) {
  let best = -1;
  let bestD = radius;
  st.candidates.forEach((c, i) => {
    if (c.learned) return;  // learned ones move with the operator's stops, not the mouse
    const [sx, sy] = toScreen(c.position[0], c.position[1]);
    const d = Math.hypot(sx - px, sy - py);
    if (d <= bestD) { best = i; bestD = d; }
  });
  return best;
}

function onPointerDown(ev) {
  if (ev.button !== 0 || !st) return;
  st = session.state();  // not the last frame's: a candidate may have moved since
  const [px, py] = canvasPoint(ev);
  sceneCanvas.setPointerCapture(ev.pointerId);
  const [hx, hy] = toScreen(st.handle[0], st.handle[1]);
  if (!st.watching && Math.hypot(px - hx, py - hy) <= 26) {
    pointer = { kind: 'handle', id: ev.pointerId };
    const [x, y] = toWorld(px, py);
    session.grab(x, y);
  } else {
    const k = nearestCandidate(px, py, 14);
    if (k >= 0) {
      pointer = { kind: 'candidate', id: ev.pointerId, index: k, moved: false };
      candidateDraft = givenPositions();
    } else {
      pointer = { kind: 'click', id: ev.pointerId, px, py, moved: false };
    }
  }
  ev.preventDefault();
}

function onPointerMove(ev) {
  if (!pointer || ev.pointerId !== pointer.id) return;
  const [px, py] = canvasPoint(ev);
  const [x, y] = toWorld(px, py);
  if (pointer.kind === 'handle') {
    session.grab(x, y);  // the spring's free end follows the mouse, even outside the box
  } else if (pointer.kind === 'candidate') {
    const b = box();
    candidateDraft[pointer.index] = [Math.min(b.xmax, Math.max(b.xmin, x)), Math.min(b.ymax, Math.max(b.ymin, y)),
                                     candidateDraft[pointer.index][2]];
    pointer.moved = true;
  } else if (Math.hypot(px - pointer.px, py - pointer.py) > 5) {
    pointer.moved = true;
  }
}

function onPointerUp(ev) {
  if (!pointer || ev.pointerId !== pointer.id) return;
  const [px, py] = canvasPoint(ev);
  if (pointer.kind === 'click' && !pointer.moved) {
    const [x, y] = toWorld(px, py);
    if (inside(x, y)) {
      const list = givenPositions();
      list.push([x, y, st.config.start[2]]);
      applyCandidates(list);
    }
  }
  endPointer();
}

function endPointer() {
  if (pointer?.kind === 'handle') session.release();
  if (pointer?.kind === 'candidate' && pointer.moved) applyCandidates(candidateDraft);
  pointer = null;
  candidateDraft = null;
}

function onDoubleClick(ev) {
  st = session.state();
  const [px, py] = canvasPoint(ev);
  const k = nearestCandidate(px, py, 14);
  if (k < 0) return;
  applyCandidates(givenPositions().filter((_, i) => i !== k));
}

// ---- drawing -------------------------------------------------------------------------------------
function arrow(ctx, x0, y0, x1, y1, colour, width) {
  const a = Math.atan2(y1 - y0, x1 - x0);
  const len = Math.hypot(x1 - x0, y1 - y0);
  ctx.strokeStyle = colour;
  ctx.fillStyle = colour;
  ctx.lineWidth = width;
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  ctx.lineTo(x1 - Math.cos(a) * Math.min(10, len), y1 - Math.sin(a) * Math.min(10, len));
  ctx.stroke();
  if (len < 3) return;
  ctx.beginPath();
  ctx.moveTo(x1, y1);
  ctx.lineTo(x1 - 12 * Math.cos(a - 0.4), y1 - 12 * Math.sin(a - 0.4));
  ctx.lineTo(x1 - 12 * Math.cos(a + 0.4), y1 - 12 * Math.sin(a + 0.4));
  ctx.closePath();
  ctx.fill();
}

function spring(ctx, x0, y0, x1, y1) {
  const len = Math.hypot(x1 - x0, y1 - y0);
  if (len < 2) return;
  const ux = (x1 - x0) / len;
  const uy = (y1 - y0) / len;
  const coils = 10;
  ctx.strokeStyle = '#9ca3af';
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(x0, y0);
  for (let i = 1; i < 2 * coils; i++) {
    const s = i / (2 * coils);
    const side = (i % 2 ? 1 : -1) * 5;
    ctx.lineTo(x0 + ux * len * s - uy * side, y0 + uy * len * s + ux * side);
  }
  ctx.lineTo(x1, y1);
  ctx.stroke();
}

// A grid label: 0.1 m steps summed from the box's edge leave -1e-17 at zero, which is not "-0.0".
const tick = (v) => (Math.abs(v) < 1e-9 ? 0 : v).toFixed(1);

function drawScene() {
  const ctx = scene;
  const L = layout();
  const W = sceneCanvas.width;
  const H = sceneCanvas.height;
  ctx.clearRect(0, 0, W, H);
  const [bx0, by0] = toScreen(L.b.xmax, L.b.ymax);
  const [bx1, by1] = toScreen(L.b.xmin, L.b.ymin);
  ctx.fillStyle = '#fbfbfc';
  ctx.fillRect(bx0, by0, bx1 - bx0, by1 - by0);
  // Grid every 0.1 m, labelled.
  ctx.font = '12px system-ui, sans-serif';
  ctx.lineWidth = 1;
  for (let x = Math.ceil(L.b.xmin * 10 - 1e-9) / 10; x <= L.b.xmax + 1e-9; x += 0.1) {
    const [, sy] = toScreen(x, 0);
    ctx.strokeStyle = '#e6e8eb';
    ctx.beginPath(); ctx.moveTo(bx0, sy); ctx.lineTo(bx1, sy); ctx.stroke();
    ctx.fillStyle = '#6b7280';
    ctx.textAlign = 'right';
    ctx.fillText(tick(x), bx0 - 6, sy + 4);
  }
  for (let y = Math.ceil(L.b.ymin * 10 - 1e-9) / 10; y <= L.b.ymax + 1e-9; y += 0.1) {
    const [sx] = toScreen(0, y);
    ctx.strokeStyle = '#e6e8eb';
    ctx.beginPath(); ctx.moveTo(sx, by0); ctx.lineTo(sx, by1); ctx.stroke();
    ctx.fillStyle = '#6b7280';
    ctx.textAlign = 'center';
    ctx.fillText(tick(y), sx, by1 + 16);
  }
  ctx.strokeStyle = '#9aa1ab';
  ctx.strokeRect(bx0, by0, bx1 - bx0, by1 - by0);
  ctx.fillStyle = '#4b5563';
  ctx.textAlign = 'center';
  ctx.fillText('y [m]  (top view: the robot base is below, at x = 0)', (bx0 + bx1) / 2, by1 + 33);
  ctx.save();
  ctx.translate(16, (by0 + by1) / 2);
  ctx.rotate(-Math.PI / 2);
  ctx.fillText('x [m]', 0, 0);
  ctx.restore();

  // Virtual paths, from the decision start to each candidate, coloured by their class.
  const shown = st.candidates.map((c, i) => (candidateDraft && !c.learned ? candidateDraft[i] : c.position));
  st.candidates.forEach((c, i) => {
    const [sx, sy] = toScreen(c.start[0], c.start[1]);
    const [ex, ey] = toScreen(shown[i][0], shown[i][1]);
    ctx.strokeStyle = behaviourColour[c.behaviour] ?? behaviourColour.none;
    ctx.lineWidth = c.selected ? 4 : 2.5;
    ctx.setLineDash(c.selectable || c.selected ? [] : [5, 5]);
    ctx.beginPath(); ctx.moveTo(sx, sy); ctx.lineTo(ex, ey); ctx.stroke();
  });
  ctx.setLineDash([]);

  // Executed path.
  if (path.length > 1) {
    ctx.strokeStyle = '#1f2937';
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    path.forEach(([x, y], i) => {
      const [sx, sy] = toScreen(x, y);
      if (i === 0) ctx.moveTo(sx, sy); else ctx.lineTo(sx, sy);
    });
    ctx.stroke();
  }

  // Candidates. Behind each, a purple disc whose area is its target belief (a uniform belief over
  // four candidates gives discs of a quarter of the full one).
  st.candidates.forEach((c, i) => {
    const [sx, sy] = toScreen(shown[i][0], shown[i][1]);
    const belief = Math.max(0, Math.min(1, c.belief));
    ctx.fillStyle = 'rgba(124, 58, 237, 0.22)';
    ctx.beginPath(); ctx.arc(sx, sy, 9 + 27 * Math.sqrt(belief), 0, 2 * Math.PI); ctx.fill();
    ctx.fillStyle = behaviourColour[c.behaviour] ?? behaviourColour.none;
    ctx.globalAlpha = c.selectable || c.selected ? 1 : 0.45;
    ctx.beginPath(); ctx.arc(sx, sy, 9, 0, 2 * Math.PI); ctx.fill();
    ctx.globalAlpha = 1;
    ctx.strokeStyle = '#111827';
    ctx.lineWidth = c.selected ? 3 : 1;
    ctx.beginPath(); ctx.arc(sx, sy, c.selected ? 14 : 9, 0, 2 * Math.PI); ctx.stroke();
    if (st.watching && st.watch_goal === i) {
      ctx.strokeStyle = '#7c3aed';
      ctx.setLineDash([3, 3]);
      ctx.beginPath(); ctx.arc(sx, sy, 19, 0, 2 * Math.PI); ctx.stroke();
      ctx.setLineDash([]);
    }
    ctx.fillStyle = '#111827';
    ctx.textAlign = 'left';
    ctx.font = '13px system-ui, sans-serif';
    ctx.fillText(`#${i}${c.learned ? ' learned' : ''}${c.selected ? ' target' : ''}`, sx + 18, sy - 8);
    ctx.fillStyle = '#6d28d9';
    ctx.font = '12px system-ui, sans-serif';
    ctx.fillText(`belief ${belief.toFixed(2)}`, sx + 18, sy + 7);
  });

  // Learned places: a teal square frame each (candidates are discs), with its visit count under the
  // candidate's labels; dashed and faint until promoted to a candidate.
  (st.learned ?? []).forEach((p) => {
    const [sx, sy] = toScreen(p.position[0], p.position[1]);
    ctx.globalAlpha = p.promoted ? 1 : 0.6;
    ctx.strokeStyle = '#0d9488';
    ctx.lineWidth = 2.5;
    ctx.setLineDash(p.promoted ? [] : [3, 3]);
    ctx.strokeRect(sx - 13, sy - 13, 26, 26);
    ctx.setLineDash([]);
    ctx.fillStyle = '#0f766e';
    ctx.font = '12px system-ui, sans-serif';
    ctx.textAlign = 'left';
    ctx.fillText(`${p.visits} visit${p.visits === 1 ? '' : 's'}${p.promoted ? '' : ' (not yet a candidate)'}`,
                 sx + 18, sy + 21);
    ctx.globalAlpha = 1;
  });

  // X_t of the motion generator, while it pulls.
  if (st.mode === 'active' || st.mode === 'guiding') {
    const [tx, ty] = toScreen(st.x_target[0], st.x_target[1]);
    ctx.strokeStyle = modeColour[st.mode];
    ctx.lineWidth = 2;
    ctx.beginPath(); ctx.moveTo(tx - 6, ty); ctx.lineTo(tx + 6, ty); ctx.moveTo(tx, ty - 6); ctx.lineTo(tx, ty + 6);
    ctx.stroke();
  }

  // End effector, the spring to the mouse, and the hand's force as an arrow with its value.
  const [hx, hy] = toScreen(st.handle[0], st.handle[1]);
  if (st.grabbing) {
    const [mx, my] = toScreen(st.mouse[0], st.mouse[1]);
    spring(ctx, hx, hy, mx, my);
    ctx.fillStyle = '#6b7280';
    ctx.beginPath(); ctx.arc(mx, my, 4, 0, 2 * Math.PI); ctx.fill();
  }
  ctx.fillStyle = '#2563eb';
  ctx.beginPath(); ctx.arc(hx, hy, 11, 0, 2 * Math.PI); ctx.fill();
  ctx.strokeStyle = '#1e3a8a';
  ctx.lineWidth = 2;
  ctx.stroke();
  const f = st.hand_force;
  const fn = Math.hypot(f[0], f[1]);
  if (fn > 0.05) {
    const pxPerN = 5;  // 10 N = 50 px
    const len = Math.min(220, fn * pxPerN);
    // Screen direction of the force: +x is up, +y is left.
    const dx = -f[1] / fn;
    const dy = -f[0] / fn;
    arrow(ctx, hx, hy, hx + dx * len, hy + dy * len, '#b91c1c', 3);
    ctx.fillStyle = '#b91c1c';
    ctx.font = 'bold 14px system-ui, sans-serif';
    ctx.textAlign = 'left';
    ctx.fillText(`${fn.toFixed(1)} N${st.watching ? ' (simulated operator)' : ''}`, hx + dx * len + 8, hy + dy * len - 6);
  }

  // Legend of the path colours, inside the box at the bottom right.
  ctx.font = '12px system-ui, sans-serif';
  ctx.textAlign = 'left';
  const legend = [['accompany', 'accompany'], ['opposite', 'opposite'], ['coinciding', 'coinciding'],
                  ['coinciding_deviation', 'coinciding deviation'], ['none', 'not classified']];
  let lx = bx1 - 8 - legend.reduce((w, [, label]) => w + ctx.measureText(label).width + 30, 0);
  const ly = by1 - 12;
  ctx.fillStyle = 'rgba(255,255,255,0.85)';
  ctx.fillRect(lx - 96, ly - 12, bx1 - lx + 96 - 2, 20);
  ctx.fillStyle = '#4b5563';
  ctx.fillText('paths read as:', lx - 90, ly + 3);
  for (const [key, label] of legend) {
    ctx.strokeStyle = behaviourColour[key];
    ctx.lineWidth = 3;
    ctx.beginPath(); ctx.moveTo(lx, ly); ctx.lineTo(lx + 18, ly); ctx.stroke();
    ctx.fillStyle = '#374151';
    ctx.fillText(label, lx + 22, ly + 4);
    lx += ctx.measureText(label).width + 30;
  }

  // Mode banner.
  ctx.font = 'bold 15px system-ui, sans-serif';
  ctx.textAlign = 'left';
  ctx.fillStyle = modeColour[st.mode] ?? '#111827';
  const target = st.selected >= 0 ? `  \u2192 target #${st.selected}` : '';
  ctx.fillText(`${st.mode.toUpperCase()}${target}`, margin.left, 22);
  ctx.fillStyle = '#4b5563';
  ctx.font = '13px system-ui, sans-serif';
  ctx.textAlign = 'right';
  ctx.fillText(`${st.shared ? 'shared' : 'passive'} control${st.watching ? ', watching the simulated operator' : ''}` +
               `   t = ${st.t.toFixed(1)} s`, W - margin.right, 22);
}

function drawTrace() {
  const ctx = trace;
  const W = traceCanvas.clientWidth;
  const H = traceCanvas.clientHeight;
  const plotTop = 18;        // the legend above the plot
  const plotH = H - 22;      // the mode strip below it
  ctx.clearRect(0, 0, W, H);
  const tEnd = st.t;
  const tStart = tEnd - kTraceSeconds;
  let fmax = 20;
  for (const p of traceData) fmax = Math.max(fmax, p.hand, p.sensed);
  fmax = Math.ceil(fmax / 10) * 10;
  const sx = (t) => 30 + (t - tStart) / kTraceSeconds * (W - 36);
  const sy = (f) => plotTop + (1 - f / fmax) * (plotH - plotTop - 4);
  // Mode strip.
  for (let i = 1; i < traceData.length; i++) {
    const a = traceData[i - 1];
    const b = traceData[i];
    ctx.fillStyle = modeColour[b.mode] ?? '#ccc';
    ctx.fillRect(sx(a.t), plotH + 4, Math.max(1, sx(b.t) - sx(a.t)), 6);
  }
  ctx.strokeStyle = '#e5e7eb';
  ctx.lineWidth = 1;
  ctx.font = '10px system-ui, sans-serif';
  ctx.fillStyle = '#6b7280';
  ctx.textAlign = 'right';
  for (let f = 0; f <= fmax; f += fmax / 2) {
    ctx.beginPath(); ctx.moveTo(30, sy(f)); ctx.lineTo(W - 6, sy(f)); ctx.stroke();
    ctx.fillText(`${f}`, 26, sy(f) + 3);
  }
  const line = (key, colour) => {
    ctx.strokeStyle = colour;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    traceData.forEach((p, i) => { if (i === 0) ctx.moveTo(sx(p.t), sy(p[key])); else ctx.lineTo(sx(p.t), sy(p[key])); });
    ctx.stroke();
  };
  line('hand', '#b91c1c');
  line('sensed', '#2563eb');
  ctx.textAlign = 'left';
  ctx.fillStyle = '#b91c1c';
  ctx.fillText('|F| of the hand [N]', 34, 10);
  ctx.fillStyle = '#2563eb';
  ctx.fillText('|F_t|, after deadband and low-pass', 130, 10);
  ctx.fillStyle = '#6b7280';
  ctx.fillText('mode', 34, H - 2);
}

// Bars are made once and then only updated: rebuilding DOM nodes every frame costs more than the
// whole 1 kHz loop.
function bars(container, n) {
  if (!container.barCache || container.barCache.length !== n) {
    container.barCache = Array.from({ length: n }, () => {
      const row = document.createElement('div');
      row.className = 'bar';
      const name = document.createElement('span');
      const track = document.createElement('span');
      track.className = 'track';
      const fill = document.createElement('span');
      fill.className = 'fill';
      track.appendChild(fill);
      const num = document.createElement('span');
      num.className = 'num';
      row.append(name, track, num);
      return { row, name, fill, num };
    });
    container.replaceChildren(...container.barCache.map((b) => b.row));
  }
  return container.barCache;
}
// Only what changed is written: a text change costs a layout, a transform does not.
function setBar(b, label, value, colour, strong) {
  if (b.label !== label) b.name.textContent = b.label = label;
  const scale = `scaleX(${Math.max(0, Math.min(1, value)).toFixed(3)})`;
  if (b.scale !== scale) b.fill.style.transform = b.scale = scale;
  if (b.colour !== colour) b.fill.style.background = b.colour = colour;
  const text = value.toFixed(2);
  if (b.text !== text) b.num.textContent = b.text = text;
  if (b.strong !== strong) b.row.classList.toggle('strong', b.strong = strong);
}
function mostBelieved() {
  let best = -1;
  st.candidates.forEach((c, i) => { if (best < 0 || c.belief > st.candidates[best].belief) best = i; });
  return best;
}
function setText(id, text) {
  const el = $(id);
  if (el.textContent !== text) el.textContent = text;
}

function drawPanel(stats) {
  if ($('mode').textContent !== st.mode) {
    setText('mode', st.mode);
    $('mode').style.background = modeColour[st.mode] ?? '#999';
  }
  setText('target', st.selected >= 0 ? `#${st.selected}` : 'none');
  setText('status', st.status === 'awaiting_release' ? 'awaiting release: let go' : st.status.replace('_', ' '));
  setText('behaviour', st.behaviour.replace('_', ' '));
  setText('post-of', st.features_target >= 0
    ? (st.selected >= 0 ? `of the executed path to #${st.selected}` : `of the leading candidate #${st.features_target}`)
    : '');
  const best = Math.max(...st.posteriors);
  bars($('bars'), st.posteriors.length).forEach((b, k) => {
    const name = st.classes[k] ?? `class ${k}`;
    setBar(b, name.replace('_', ' '), st.posteriors[k], classColour(name), st.posteriors[k] === best);
  });
  // The target belief (P(the operator heads for #i), over the candidates), the core's; with the paper's
  // rule the core does not compute it (uniform).
  bars($('belief'), st.candidates.length).forEach((b, i) =>
    setBar(b, `#${i}${st.candidates[i].selected ? ' target' : ''}`, st.candidates[i].belief, '#7c3aed',
           i === mostBelieved()));
  setText('belief-of', st.config.prediction === 'belief'
    ? `selects at ${st.config.belief_select}, gives up below ${st.config.belief_release}`
    : 'not computed: the paper\'s rule selects');
  if (frameCount % 6 !== 0) return;  // the numbers below at 10 Hz: readable, and less layout per frame
  const speed = Math.hypot(...st.velocity);
  setText('r-speed', `speed ${(speed * 1000).toFixed(0)} mm/s (limit ${(st.config.max_velocity * 1000).toFixed(0)})`);
  setText('r-features', `features: |F| ${st.features.force_norm.toFixed(1)} N, distance ` +
          `${(st.features.distance * 1000).toFixed(0)} mm, angle ${(st.features.angle * 180 / Math.PI).toFixed(0)}\u00b0`);
  setText('r-targets', `targets selected ${st.counters.targets_selected}, reached ${st.counters.targets_reached}, ` +
          `switched ${st.counters.target_switches}, given up ${st.counters.targets_released}, overridden ${st.counters.overrides}`);
  setText('r-guidance', `guidance kept ${(100 * st.guidance).toFixed(0)} % (yields from ${st.config.yield_onset} N ` +
          `against it, gone at ${st.config.yield_full} N)`);
  setText('r-frame', `frame ${stats.p50.toFixed(2)} ms median, ${stats.p95.toFixed(2)} ms p95; ` +
          `control loop ${(stats.stepRate / 1000).toFixed(2)} kHz`);
}

// ---- the loop ------------------------------------------------------------------------------------
function percentile(sorted, q) {
  if (!sorted.length) return 0;
  return sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))];
}
function frameStats() {
  const sorted = frameMs.slice().sort((a, b) => a - b);
  const sim = simMs.slice().sort((a, b) => a - b);
  const interval = intervalMs.slice().sort((a, b) => a - b);
  const wall = (performance.now() - wallStart) / 1000;
  return { p50: percentile(sorted, 0.5), p95: percentile(sorted, 0.95), p99: percentile(sorted, 0.99),
           max: sorted.length ? sorted[sorted.length - 1] : 0, frames: sorted.length,
           simP50: percentile(sim, 0.5), simP95: percentile(sim, 0.95),
           intervalP50: percentile(interval, 0.5), intervalP95: percentile(interval, 0.95),
           stepRate: wall > 0 ? stepsDone / wall : 0, steps: stepsDone, wall };
}

let last = 0;
let debtMs = 0;
let frameCount = 0;
let shownStats = null;
function frame(now) {
  const t0 = performance.now();
  try {
    const interval = now - last;
    intervalMs.push(interval);
    if (intervalMs.length > 600) intervalMs.shift();
    const owed = Math.min(Math.max(interval, 0), kMaxStepsPerFrame * periodMs);  // wall time this frame catches up
    debtMs += owed;
    last = now;
    const steps = paused ? 0 : Math.min(kMaxStepsPerFrame, Math.floor(debtMs / periodMs));
    debtMs = paused ? 0 : debtMs - steps * periodMs;
    const summary = session.advance(steps);
    stepsDone += summary.steps;
    st = session.state();
    simMs.push(performance.now() - t0);
    if (simMs.length > 600) simMs.shift();
    const h = st.handle;
    const lp = path[path.length - 1];
    if (!lp || Math.hypot(h[0] - lp[0], h[1] - lp[1]) > 5e-4) {
      path.push([h[0], h[1]]);
      if (path.length > kPathPoints) path.shift();
    }
    if (summary.steps > 0)
      traceData.push({ t: st.t, hand: summary.hand_force_peak, sensed: Math.hypot(...st.force_base), mode: st.mode });
    while (traceData.length && traceData[0].t < st.t - kTraceSeconds) traceData.shift();
    frameCount += 1;
    frameLog.push({ n: frameCount, t: st.t, mode: st.mode, selected: st.selected, shared: st.shared, steps: summary.steps,
                    owedMs: paused ? 0 : owed, status: st.status, behaviour: st.behaviour, force: summary.hand_force_last });
    if (frameLog.length > kFrameLog) frameLog.shift();
    drawScene();
    drawTrace();
    if (frameCount % 30 === 0 || !shownStats) shownStats = frameStats();
    drawPanel(shownStats);
  } catch (e) {
    showError(`page error: ${e.message ?? e}`);
  }
  frameMs.push(performance.now() - t0);
  if (frameMs.length > 600) frameMs.shift();
  requestAnimationFrame(frame);
}

async function main() {
  try {
    module = await createSharc();
    session = new module.Session();
    if (!session.ok()) throw new Error(session.error());
  } catch (e) {
    document.body.classList.add('failed');
    showError(`could not start the controller: ${e.message ?? e}`);
    return;
  }
  st = session.state();
  periodMs = st.config.period * 1000;
  // The trace fills the side panel's width, at the device's pixel density.
  const dpr = window.devicePixelRatio || 1;
  traceCanvas.width = Math.round(traceCanvas.clientWidth * dpr);
  traceCanvas.height = Math.round(traceCanvas.clientHeight * dpr);
  trace.scale(dpr, dpr);
  defaults = st.candidates.map((c) => c.position.slice());
  syncParams();
  wireControls();
  wallStart = performance.now();
  last = wallStart;
  requestAnimationFrame(frame);
  window.sharcPage.ready = true;
}

// What the page exposes: the core's state, the frame statistics, the per-frame log (frame number n,
// time, mode, selection, steps) and the scene's coordinate mapping (base x, y -> client pixels).
window.sharcPage = {
  ready: false,
  state: () => (session ? session.state() : null),
  frameCount: () => frameCount,
  setPaused: (on) => setPaused(Boolean(on)),
  stats: frameStats,
  frames: () => frameLog.slice(),
  resetStats: () => {
    frameMs.length = 0; simMs.length = 0; intervalMs.length = 0; stepsDone = 0; wallStart = performance.now();
  },
  toScreen: (x, y) => {
    const [px, py] = toScreen(x, y);
    const r = sceneCanvas.getBoundingClientRect();
    return [r.left + px * r.width / sceneCanvas.width, r.top + py * r.height / sceneCanvas.height];
  },
  lastError: () => lastError,
};
main();
})();
