// The page runs the same core as the command line: one input stream through the WebAssembly build
// (under Node, the SINGLE_FILE build sharc_node.js, row by row through CoreController.update) and
// through `sharc replay`, every output column compared: numbers to 1e-9, names exactly. Twice: with the
// stream's recorded poses (`--pose recorded`; the sample stream was recorded under pure admittance, and
// for its last fifth the test knocks the recorded arm 8 cm up, off its path, so the controller finds that
// the robot did not follow it: a tracking hold) and with the previous command as the pose (`--pose
// command`, an ideal robot: it selects and reaches a target).
//
//   node web/test/replay_equivalence.mjs --wasm BUILD/web-wasm/sharc_node.js --sharc BUILD/bin/sharc
//        --stream data/sample_stream.csv --config config/default.yaml --model models/default.json --work DIR
//
// Exit 0: equal; 1: different; 77: skipped (emscripten absent, so there is no WebAssembly build).
import { execFileSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join, resolve } from 'node:path';

const args = Object.fromEntries(process.argv.slice(2).reduce((a, v, i, all) =>
  (v.startsWith('--') ? [...a, [v.slice(2), all[i + 1]]] : a), []));
const kTolerance = 1e-9;

if (!args.wasm || !existsSync(args.wasm)) {
  if (!args.emscripten || !existsSync(args.emscripten)) {
    console.log('SKIPPED: emscripten is not installed, so there is no WebAssembly build (scripts/setup.sh installs it)');
    process.exit(77);
  }
  console.error(`FAILED: emscripten is installed but ${args.wasm} is missing: run scripts/build_web.sh`);
  process.exit(1);
}

function readCsv(text) {
  // As io::read_csv: comment lines before the header are skipped.
  const lines = text.trim().split('\n').filter((l, i, all) => !(l.startsWith('#') && all.slice(0, i).every((p) => p.startsWith('#'))));
  const header = lines[0].split(',');
  return { header, rows: lines.slice(1).map((l) => l.split(',')) };
}

const createSharc = createRequire(import.meta.url)(resolve(args.wasm));
const sharc = await createSharc();
const original = readCsv(readFileSync(args.stream, 'utf8'));
const col = (name) => original.header.indexOf(name);
const num = (row, name, fallback) => (col(name) >= 0 ? Number(row[col(name)]) : fallback);
mkdirSync(args.work, { recursive: true });
// The recorded arm knocked 8 cm up for the last fifth of the rows (the poses the controller reads).
const knocked = {
  header: original.header,
  rows: original.rows.map((r, i) => (i < 0.8 * original.rows.length ? r
    : r.map((v, c) => (c === col('z') ? (Number(v) + 0.08).toFixed(6) : v)))),
};
const knockedPath = join(args.work, 'knocked_stream.csv');
writeFileSync(knockedPath, [knocked.header.join(','), ...knocked.rows.map((r) => r.join(','))].join('\n') + '\n');

function compare(pose) {
  const stream = pose === 'recorded' ? knocked : original;
  // 1. The command line.
  const nativeOut = join(args.work, `native_${pose}.csv`);
  execFileSync(args.sharc, ['replay', '--config', args.config, '--model', args.model, '--input',
                            pose === 'recorded' ? knockedPath : args.stream, '--out', nativeOut, '--pose', pose],
               { stdio: 'inherit' });
  const native = readCsv(readFileSync(nativeOut, 'utf8'));

  // 2. The WebAssembly build, fed the same rows the way io::replay() feeds them.
  const controller = new sharc.CoreController();
  if (controller.error()) {
    console.error(`FAILED: the WebAssembly build could not load its bundle: ${controller.error()}`);
    process.exit(1);
  }
  controller.setPoseFromCommand(pose === 'command');
  const wasmRows = [];
  let previousT = null;
  for (const row of stream.rows) {
    const t = num(row, 't');
    const dt = previousT === null ? controller.period() : t - previousT;
    previousT = t;
    wasmRows.push(controller.update(dt, num(row, 'x'), num(row, 'y'), num(row, 'z'),
                                    num(row, 'qx', 0), num(row, 'qy', 0), num(row, 'qz', 0), num(row, 'qw', 1),
                                    num(row, 'fx'), num(row, 'fy'), num(row, 'fz'),
                                    num(row, 'tx', 0), num(row, 'ty', 0), num(row, 'tz', 0), num(row, 'age', 0)));
  }
  controller.delete();

  // 3. Column by column.
  let failures = 0;
  if (native.rows.length !== wasmRows.length) {
    console.error(`FAILED: ${native.rows.length} rows from sharc replay, ${wasmRows.length} from the WebAssembly build`);
    return false;
  }
  const worst = {};
  native.header.forEach((name, c) => {
    if (name === 't') return;
    worst[name] = 0;
    for (let i = 0; i < native.rows.length; i++) {
      const a = native.rows[i][c];
      const b = wasmRows[i][name];
      if (b === undefined) {
        console.error(`FAILED: the WebAssembly build has no column '${name}'`);
        failures += 1;
        return;
      }
      if (typeof b === 'string') {  // an enum's name
        if (a !== b) {
          if (failures++ < 10) console.error(`row ${i + 1} ${name}: sharc replay '${a}', WebAssembly '${b}'`);
        }
        continue;
      }
      const d = Math.abs(Number(a) - Number(b));
      if (!(d <= kTolerance)) {
        if (failures++ < 10) console.error(`row ${i + 1} ${name}: sharc replay ${a}, WebAssembly ${b} (|diff| ${d})`);
      }
      worst[name] = Math.max(worst[name], d);
    }
  });

  // The comparison means something only if the stream makes the controller do something.
  const modes = new Set(wasmRows.map((r) => r.mode));
  const statuses = new Set(wasmRows.map((r) => r.status));
  const selectedRows = wasmRows.filter((r) => r.selected_target >= 0).length;
  const moved = Math.hypot(wasmRows.at(-1).x - wasmRows[0].x, wasmRows.at(-1).y - wasmRows[0].y);
  const exercised = modes.size >= 3 && selectedRows > 100 && moved > 0.05 &&
                    (pose === 'command' || statuses.has('tracking_error'));
  console.log(`--pose ${pose}: ${native.rows.length} rows, ${native.header.length - 1} columns; modes ` +
              `${[...modes].join(', ')}; statuses ${[...statuses].join(', ')}; ${selectedRows} rows with a selected ` +
              `target; the command moved ${moved.toFixed(3)} m`);
  const largest = Object.entries(worst).sort((p, q) => q[1] - p[1]).slice(0, 5);
  console.log(`--pose ${pose}: largest differences: ${largest.map(([n, d]) => `${n} ${d.toExponential(2)}`).join(', ')}`);
  if (!exercised) {
    console.error(`FAILED: --pose ${pose}: the stream does not exercise the controller (fewer than 3 modes, no ` +
                  'selection, no motion, or with the recorded poses no tracking hold)');
  }
  if (failures) console.log(`--pose ${pose}: ${failures} differences above ${kTolerance}`);
  return failures === 0 && exercised;
}

// The page's state (Session.state) shows every field of the core's Output table, read here from
// include/sharc/controller.hpp, that the binding does not exclude with a reason.
function stateShowsEveryOutputField() {
  const header = readFileSync(new URL('../../include/sharc/controller.hpp', import.meta.url), 'utf8');
  const table = header.slice(header.indexOf('#define SHARC_OUTPUT_FIELDS(F)'));
  const names = [...table.slice(0, table.indexOf('\n\n')).matchAll(/\bF\((\w+),/g)].map((m) => m[1]);
  const fields = new Map(sharc.outputFields().map((f) => [f.name, f]));
  const session = new sharc.Session();
  session.advance(10);
  const state = session.state();
  session.delete();
  const missing = [];
  for (const name of names) {
    const f = fields.get(name);
    if (!f) missing.push(`${name} (not visited)`);
    else if (f.excluded === null && (f.keys.length === 0 || f.keys.some((k) => !(k in state)))) missing.push(name);
    else if (f.excluded !== null && !f.excluded) missing.push(`${name} (excluded without a reason)`);
  }
  if (names.length < 20 || missing.length) {
    console.error(`FAILED: the page's state misses Output fields: ${missing.join(', ')} (${names.length} in the table)`);
    return false;
  }
  console.log(`the page's state shows all ${names.length} Output fields but ` +
              `${[...fields.values()].filter((f) => f.excluded !== null).map((f) => f.name).join(', ')} (excluded)`);
  return true;
}

const passed = ['recorded', 'command'].map(compare).every(Boolean) && stateShowsEveryOutputField();
if (!passed) {
  console.log('replay equivalence FAILED');
  process.exit(1);
}
console.log(`replay equivalence passed: every value within ${kTolerance}, every name equal, both pose sources`);
