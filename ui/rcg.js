// A reader of rcssserver's text game logs, versions 4 to 6 (plain or gzip,
// decompressed by the browser's DecompressionStream), as analysis/rcg_reader
// reads them in C++: the shows in file order, each with the play mode of the
// last (playmode ...) record before it and the score and team names of the
// last (team ...) record before it. A player is on the pitch when its state
// has the STAND bit (0x1): the server keeps a disabled player's card bits.
//
// readRcg streams: onFrame(log) is called as frames arrive (the replay draws
// the first one while the rest still loads). A damaged line is counted and
// skipped, as the C++ reader does without --strict.

const STAND = 0x1;
const GOALIE = 0x8;
const YELLOW = 0x40000;
const RED = 0x80000;

export class RcgLog {
  constructor() {
    this.version = 0;
    this.frames = [];      // {time, mode, left, right, ls, rs, lpen, rpen, ball: [x, y], players: Float32Array(22 * 3), states: Uint32Array(22)}
    this.damaged = 0;
    this.done = false;
    this.cutShort = false;  // the compressed stream ended early
    this.bytes = 0;  // decompressed
    this._mode = 'before_kick_off';
    this._team = {left: '', right: '', ls: 0, rs: 0, lpen: null, rpen: null};
  }

  // The first frame at or after show time t (the last frame when none).
  indexOfTime(t) {
    let lo = 0, hi = this.frames.length - 1;
    if (hi < 0) return 0;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (this.frames[mid].time < t) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }

  // A record of a kind the replay draws (show, playmode, team) is read as the
  // C++ reader reads it, and counted damaged where that one counts it so;
  // the others (server_param, player_param, player_type, msg) are not read.
  _line(line) {
    if (line.length === 0) return;
    const drawn = line.startsWith('(show ') || line.startsWith('(playmode ') || line.startsWith('(team ');
    if (drawn && !line.endsWith(')')) return void this.damaged++;  // a record cut short
    if (line.startsWith('(show ')) return this._show(line);
    if (line.startsWith('(playmode ')) {
      const parts = line.slice(10, line.lastIndexOf(')')).split(' ');
      if (parts.length !== 2 || !isInt(parts[0])) return void this.damaged++;
      this._mode = parts[1];
      return;
    }
    if (line.startsWith('(team ')) {
      const p = line.slice(6, line.lastIndexOf(')')).split(' ');
      if ((p.length !== 5 && p.length !== 9) || !isInt(p[0]) || !isInt(p[3]) || !isInt(p[4]) ||
          (p.length === 9 && !p.slice(5).every(isInt))) return void this.damaged++;
      this._team = {left: p[1], right: p[2], ls: Number(p[3]), rs: Number(p[4]),
                    lpen: p.length === 9 ? Number(p[5]) : null, rpen: p.length === 9 ? Number(p[7]) : null};
      return;
    }
    if (line.startsWith('ULG')) {
      this.version = Number(line.slice(3));
      if (!(this.version >= 4 && this.version <= 6)) {
        throw new Error(`not a text game log of version 4 to 6 (header ${line.slice(0, 8)})`);
      }
    }
  }

  // A show as the C++ reader takes one: a time, a ball of four numbers, and
  // players whose type, state and six numbers read, each with its counters
  // group (c ...); anything else makes the whole line damaged.
  _show(line) {
    const time = parseInt(line.slice(6), 10);
    const b = line.indexOf('((b) ');
    if (!(time >= 0) || b < 0) return void this.damaged++;
    const bt = line.slice(b + 5, line.indexOf(')', b + 5)).split(' ');
    if (bt.length !== 4 || !bt.every(isNumber)) return void this.damaged++;
    const players = new Float32Array(22 * 3);
    const states = new Uint32Array(22);
    let at = line.indexOf('((', b + 4);
    while (at >= 0) {
      const close = line.indexOf(')', at);
      const side = line.charCodeAt(at + 2) === 108 ? 0 : 1;  // 'l'
      const unum = parseInt(line.slice(at + 4, close), 10);
      let end = line.indexOf('(', close + 1);
      if (end < 0) end = line.length;
      const t = line.slice(close + 2, end).trim().split(' ');  // type state x y vx vy body neck [px py]
      const next = line.indexOf('((', end);
      const counters = line.indexOf('(c ', end);
      if (!(unum >= 1 && unum <= 11) || (t.length !== 8 && t.length !== 10) || !isInt(t[0]) ||
          !isState(t[1]) || !t.slice(2).every(isNumber) || counters < 0 ||
          (next >= 0 && counters > next)) return void this.damaged++;
      const i = side * 11 + unum - 1;
      states[i] = Number(t[1]);
      players[i * 3] = Number(t[2]);
      players[i * 3 + 1] = Number(t[3]);
      players[i * 3 + 2] = Number(t[6]);
      at = next;
    }
    const tm = this._team;
    this.frames.push({time, mode: this._mode, left: tm.left, right: tm.right, ls: tm.ls, rs: tm.rs,
                      lpen: tm.lpen, rpen: tm.rpen, ball: [Number(bt[0]), Number(bt[1])], players, states});
  }
}

const isInt = (s) => /^[-+]?[0-9]+$/.test(s);
const isNumber = (s) => s !== '' && Number.isFinite(Number(s));
// A player's state: hexadecimal with 0x (as the server writes it) or decimal.
const isState = (s) => /^(0x[0-9a-fA-F]+|0|[1-9][0-9]*)$/.test(s);

export function onPitch(state) { return (state & STAND) !== 0; }
export function isGoalie(state) { return (state & GOALIE) !== 0; }
export function card(state) { return state & RED ? 'red' : state & YELLOW ? 'yellow' : ''; }

// The bytes of a response body as they arrive.
async function* plain(body) {
  const reader = body.getReader();
  for (;;) {
    const {value, done} = await reader.read();
    if (done) return;
    yield value;
  }
}

// The bytes of a gzip body, decompressed as they arrive. A stream cut short
// throws, but only after everything before the cut has been yielded:
// DecompressionStream fails at its close and then drops the output it has
// not handed over yet, so it is closed only once the whole input has been
// written and nothing is left in its queue (a read of a queue that has a
// chunk answers before a timer does).
async function* gunzip(body) {
  const ds = new DecompressionStream('gzip');
  const writer = ds.writable.getWriter();
  const out = ds.readable.getReader();
  const input = body.getReader();
  const fed = (async () => {
    for (;;) {
      const {value, done} = await input.read();
      if (done) return;
      await writer.write(value);
    }
  })();
  fed.catch((e) => writer.abort(e).catch(() => {}));  // the body failed: so does the output
  const tick = () => new Promise((resolve) => setTimeout(resolve, 0));
  let closed = false;
  for (;;) {
    const next = out.read();
    if (!closed) {
      const first = await Promise.race([next.then(() => 'chunk', () => 'chunk'),
                                        fed.then(() => 'fed', () => 'chunk')]);
      if (first === 'fed' &&
          await Promise.race([next.then(() => false, () => false), tick().then(() => true)])) {
        closed = true;
        writer.close().catch(() => {});  // a cut stream fails here, and `next` with it
      }
    }
    const {value, done} = await next;
    if (done) return;
    yield value;
  }
}

// Reads the log at url (sent with the session's cookie); onFrame(log) after
// each chunk that added frames. Resolves to the log when it is all read.
export async function readRcg(url, onFrame = () => {}) {
  const res = await fetch(url, {credentials: 'same-origin'});
  if (!res.ok) throw new Error(`${url}: ${res.status}`);
  const log = new RcgLog();
  const chunks = url.split('?')[0].endsWith('.gz') ? gunzip(res.body) : plain(res.body);
  const decoder = new TextDecoder();
  let rest = '';
  try {
    for await (const value of chunks) {
      log.bytes += value.length;
      const text = rest + decoder.decode(value, {stream: true});
      let start = 0, nl;
      const before = log.frames.length;
      while ((nl = text.indexOf('\n', start)) >= 0) {
        log._line(text.slice(start, nl));
        start = nl + 1;
      }
      rest = text.slice(start);
      if (log.frames.length > before) onFrame(log);
    }
  } catch (e) {
    // A compressed stream cut short (a broken file) or a body that failed:
    // what was read stays, counted as damage as the C++ reader does.
    log.damaged++;
    log.cutShort = true;
  }
  log._line(rest + decoder.decode());  // a last line without its newline (a cut log)
  log.done = true;
  onFrame(log);
  return log;
}
