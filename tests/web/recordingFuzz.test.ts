// A seeded fuzz of the recording reader (issue 15 §3): each mutated copy of a demo recording must
// either read, as the page reads it (parsed, then resampled to the model's rate), as a valid and
// finite recording, or be refused with the reader's own error saying where the file is wrong.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import type { Mat3 } from '../../web/lib/kinematics/rotations';
import { NUM_JOINTS } from '../../web/lib/kinematics/skeleton';
import { FPS_RANGE, MAX_FRAMES, parseRecording, type Recording, RecordingError, ROOM_RADIUS_M } from '../../web/src/recording/recording';
import { MODEL_FPS, resampleRecording } from '../../web/src/recording/resample';
import { generator, pick } from './seeded';

const walk = readFileSync(join(__dirname, '../../public/recordings/walk.json'), 'utf8');
const CASES_PER_CLASS = 60;

type Json = null | boolean | number | string | Json[] | { [key: string]: Json };
type Path = (string | number)[];
/** What a mutated file must give: refused (naming `names`), accepted, or either. */
interface Case { what: string; text: string; verdict: 'refused' | 'accepted' | 'either'; names?: string }

const isContainer = (v: Json): v is Json[] | { [key: string]: Json } => typeof v === 'object' && v !== null;
const get = (data: Json, path: Path): Json => path.reduce<Json>((node, key) => (node as never)[key], data);
const parentOf = (data: Json, path: Path) => get(data, path.slice(0, -1)) as Record<string | number, Json>;
/** The name the reader's message must use: the keys down to the first list index. */
function nameOf(path: Path): string {
  const index = path.findIndex((k) => typeof k === 'number');
  return path.slice(0, index < 0 ? path.length : index).join('.');
}
const show = (path: Path) => path.map((k) => (typeof k === 'number' ? `[${k}]` : `.${k}`)).join('').slice(1);

/** The paths a random walk from the root passes, down to a leaf. */
function walkDown(r: () => number, data: Json): Path[] {
  const paths: Path[] = [];
  for (let node = data, path: Path = []; isContainer(node);) {
    const keys: (string | number)[] = Array.isArray(node) ? node.map((_, i) => i) : Object.keys(node);
    if (!keys.length) break;
    path = [...path, pick(r, keys)];
    paths.push(path);
    node = get(data, path);
  }
  return paths;
}

const typeOf = (v: Json) => (Array.isArray(v) ? 'list' : v === null ? 'null' : typeof v);
const OTHER_VALUES: Json[] = [null, true, 'x', 7, [], {}];
const ABSURD = [1e-9, -1e-9, 1e9, 1e30, -1e30, 1e308, -1e308, 5e-324, Infinity, -Infinity];
const DIGITS = '0123456789';
const NOISE = `${DIGITS}-.e,:[]{}" x\u0000é`;
// JSON has no infinities, but 1e400 reads as one: written in through a placeholder.
const toText = (data: Json) => JSON.stringify(data, (_, v) => (v === Infinity ? '@inf' : v === -Infinity ? '@-inf' : v))
  .replace(/"@inf"/g, '1e400').replace(/"@-inf"/g, '-1e400');
const OPTIONAL = ['source', 'licence', 'ground_truth', 'synthesis'];

const classes: Record<string, (r: () => number, data: Json) => Case> = {
  truncation: (r) => {
    const at = Math.floor(r() * walk.length);
    return { what: `cut at ${at}`, text: walk.slice(0, at), verdict: 'refused', names: 'not valid JSON' };
  },
  'byte noise': (r) => {
    const chars = [...walk];
    const n = 1 + Math.floor(r() * 8);
    const noise = [...(r() < 0.5 ? DIGITS : NOISE)];  // digits alone mostly leave valid JSON
    for (let i = 0; i < n; i++) chars[Math.floor(r() * chars.length)] = pick(r, noise);
    return { what: `${n} characters changed`, text: chars.join(''), verdict: 'either' };
  },
  'wrong types': (r, data) => {
    const path = pick(r, walkDown(r, data));
    const value = pick(r, OTHER_VALUES.filter((v) => typeOf(v) !== typeOf(get(data, path))));
    parentOf(data, path)[path[path.length - 1]] = value;
    return { what: `${show(path)} = ${JSON.stringify(value)}`, text: toText(data), verdict: 'refused', names: nameOf(path) };
  },
  'missing keys': (r, data) => {
    const path = pick(r, walkDown(r, data).filter((p) => typeof p[p.length - 1] === 'string'));
    const parent = parentOf(data, path);
    const key = path[path.length - 1] as string;
    if (r() < 0.5) {  // misspelt: what it holds must not be dropped unsaid, even where the key is optional
      const typo = `${key.slice(0, -1)}${pick(r, [...'aeiou_'].filter((c) => c !== key.at(-1)))}`;
      parent[typo] = parent[key];
      delete parent[key];
      // Without its format a file is not a recording at all: that is what the reader says first.
      const names = path.length === 1 && key === 'format' ? 'format' : nameOf([...path.slice(0, -1), typo]);
      return { what: `${show(path)} misspelt ${typo}`, text: toText(data), verdict: 'refused', names };
    }
    delete parent[key];
    const optional = path.length === 1 && OPTIONAL.includes(key);
    return { what: `${show(path)} deleted`, text: toText(data), verdict: optional ? 'accepted' : 'refused', names: nameOf(path) };
  },
  'wrong lengths': (r, data) => {
    const lists = walkDown(r, data).filter((p) => Array.isArray(get(data, p)));
    if (r() < 0.2) {  // the frame count, against the lists
      const frames = pick(r, [0, 1, 85, 87, 172, MAX_FRAMES + 1]);
      (data as Record<string, Json>).frames = frames;
      return { what: `frames = ${frames}`, text: toText(data), verdict: 'refused', names: 'frames' };
    }
    if (!lists.length) return classes['wrong lengths'](r, data);
    const path = pick(r, lists);
    const list = get(data, path) as Json[];
    const at = Math.floor(r() * list.length);
    const grow = r() < 0.5;
    if (grow) list.splice(at, 0, structuredClone(list[at]));
    else list.splice(at, 1);
    return { what: `${show(path)} ${grow ? 'one longer' : 'one shorter'}`, text: toText(data), verdict: 'refused', names: nameOf(path) };
  },
  'absurd numbers': (r, data) => {
    if (r() < 0.3) {  // a whole track of positions off in space
      const path = pick(r, [['tracking', pick(r, ['head', 'left_wrist', 'right_wrist']), 'pos'], ['ground_truth', 'root_pos']]);
      const scale = pick(r, [1e6, 1e30, -1e30]);
      parentOf(data, path)[path[path.length - 1]] = (get(data, path) as number[][]).map((p) => p.map((v) => v * scale));
      return { what: `${show(path)} × ${scale}`, text: toText(data), verdict: 'refused', names: nameOf(path) };
    }
    const path = walkDown(r, data).pop()!;
    if (typeof get(data, path) !== 'number') return classes['absurd numbers'](r, data);
    const value = pick(r, ABSURD);
    parentOf(data, path)[path[path.length - 1]] = value;
    const name = nameOf(path);
    // A quaternion need not be normalised, and a position may be tiny: those may read.
    const mayRead = /quat$/.test(name) || (/pos$/.test(name) && Math.abs(value) <= ROOM_RADIUS_M);
    return { what: `${show(path)} = ${value}`, text: toText(data), verdict: mayRead ? 'either' : 'refused', names: name };
  },
};

/** How far `m` is from a rotation (orthonormal, determinant 1). */
function rotationError(m: Mat3): number {
  let worst = 0;
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) {
    const dot = m[3 * i] * m[3 * j] + m[3 * i + 1] * m[3 * j + 1] + m[3 * i + 2] * m[3 * j + 2];
    worst = Math.max(worst, Math.abs(dot - (i === j ? 1 : 0)));
  }
  const det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
  return Math.max(worst, Math.abs(det - 1));
}

/** What is wrong with a recording that was read (empty: nothing). */
function problems(rec: Recording): string[] {
  const out: string[] = [];
  const check = (ok: boolean, what: string) => { if (!ok) out.push(what); };
  const position = (p: number[], where: string) => check(p.length === 3 && p.every(Number.isFinite) && Math.hypot(...p) <= ROOM_RADIUS_M, `${where} position ${p}`);
  const rotation = (m: Mat3, where: string) => check(rotationError(m) < 1e-9, `${where} rotation ${Array.from(m)}`);
  check(rec.fps >= FPS_RANGE[0] && rec.fps <= FPS_RANGE[1], `fps ${rec.fps}`);
  check(Number.isInteger(rec.frames) && rec.frames >= 2 && rec.frames <= MAX_FRAMES, `frames ${rec.frames}`);
  check(typeof rec.source === 'string' && typeof rec.licence === 'string', 'source or licence');
  check(rec.tracking.length === rec.frames, `${rec.tracking.length} tracking frames`);
  rec.tracking.forEach((f, i) => f.pos.forEach((p, k) => {
    position(p, `tracking[${i}][${k}]`);
    rotation(f.rot[k], `tracking[${i}][${k}]`);
  }));
  for (const body of [rec.groundTruth, rec.synthesis]) {
    if (!body) continue;
    check(body.rootPos.length === rec.frames && body.localRot.length === rec.frames, 'body length');
    body.rootPos.forEach((p, i) => position(p, `root[${i}]`));
    body.localRot.forEach((joints, i) => {
      check(joints.length === NUM_JOINTS, `body[${i}] has ${joints.length} joints`);
      joints.forEach((m, j) => rotation(m, `body[${i}][${j}]`));
    });
  }
  return out.slice(0, 3);
}

/** Whether the page read the case, and why the case fails (null: it passes). */
function verdictOf(c: Case): { read: boolean; why: string | null } {
  try {
    const read = parseRecording(c.text);
    const rec = resampleRecording(read, MODEL_FPS);
    const wrong = [...problems(read), ...problems(rec)];
    if (rec.fps !== MODEL_FPS) wrong.push(`resampled to ${rec.fps} Hz`);
    if (wrong.length) return { read: true, why: `read, but wrong: ${wrong.join('; ')}` };
  } catch (err) {
    const m = (err as Error)?.message;
    const why = !(err instanceof RecordingError) ? `threw ${(err as Error)?.constructor?.name}: ${m}`
      : c.verdict === 'accepted' ? `refused: ${m}`
        : m.length > 300 || /undefined|\[object|NaN/.test(m) ? `unclear message: ${m.slice(0, 300)}`
          : c.names && !m.includes(c.names) ? `message does not name ${c.names}: ${m}` : null;
    return { read: false, why };
  }
  return { read: true, why: c.verdict === 'refused' ? 'read, but it should have been refused' : null };
}

describe('recording reader fuzz', () => {
  Object.entries(classes).forEach(([name, mutate], k) => {
    it(`${name}: ${CASES_PER_CLASS} seeded cases, each read as valid or refused with a specific message`, () => {
      const r = generator(1000 + k);
      const outcomes = { read: 0, refused: 0 };
      const failures: string[] = [];
      for (let i = 0; i < CASES_PER_CLASS; i++) {
        const c = mutate(r, JSON.parse(walk));
        const { read, why } = verdictOf(c);
        if (why) failures.push(`case ${i} (${c.what}): ${why}`);
        outcomes[read ? 'read' : 'refused']++;
      }
      expect(failures).toEqual([]);
      if (name === 'byte noise') {  // noise both breaks files and leaves some readable
        expect(outcomes.read).toBeGreaterThan(0);
        expect(outcomes.refused).toBeGreaterThan(0);
      }
    });
  });
});
