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
    this.bytes = 0;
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

  _line(line) {
    if (line.length === 0) return;
    if (line.startsWith('(show ')) return this._show(line);
    if (line.startsWith('(playmode ')) {
      const parts = line.slice(10, line.lastIndexOf(')')).split(' ');
      if (parts.length !== 2 || !(Number(parts[0]) >= 0)) return void this.damaged++;
      this._mode = parts[1];
      return;
    }
    if (line.startsWith('(team ')) {
      const p = line.slice(6, line.lastIndexOf(')')).split(' ');
      if (p.length !== 5 && p.length !== 9) return void this.damaged++;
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
    // server_param, player_param, player_type, msg: not drawn.
  }

  _show(line) {
    const time = parseInt(line.slice(6), 10);
    const b = line.indexOf('((b) ');
    if (!(time >= 0) || b < 0) return void this.damaged++;
    const bt = line.slice(b + 5, line.indexOf(')', b + 5)).split(' ');
    const players = new Float32Array(22 * 3);
    const states = new Uint32Array(22);
    let at = line.indexOf('((', b + 4);
    while (at >= 0) {
      const close = line.indexOf(')', at);
      const side = line.charCodeAt(at + 2) === 108 ? 0 : 1;  // 'l'
      const unum = parseInt(line.slice(at + 4, close), 10);
      let end = line.indexOf('(', close + 1);
      if (end < 0) end = line.length;
      const t = line.slice(close + 2, end).trim().split(' ');  // type state x y vx vy body neck ...
      if (!(unum >= 1 && unum <= 11) || t.length < 8) return void this.damaged++;
      const i = side * 11 + unum - 1;
      states[i] = t[1] === '0' ? 0 : parseInt(t[1], 16);
      players[i * 3] = Number(t[2]);
      players[i * 3 + 1] = Number(t[3]);
      players[i * 3 + 2] = Number(t[6]);
      at = line.indexOf('((', end);
    }
    const tm = this._team;
    this.frames.push({time, mode: this._mode, left: tm.left, right: tm.right, ls: tm.ls, rs: tm.rs,
                      lpen: tm.lpen, rpen: tm.rpen, ball: [Number(bt[0]), Number(bt[1])], players, states});
  }
}

export function onPitch(state) { return (state & STAND) !== 0; }
export function isGoalie(state) { return (state & GOALIE) !== 0; }
export function card(state) { return state & RED ? 'red' : state & YELLOW ? 'yellow' : ''; }

// Reads the log at url (sent with the session's cookie); onFrame(log) after
// each chunk that added frames. Resolves to the log when it is all read.
export async function readRcg(url, onFrame = () => {}) {
  const res = await fetch(url, {credentials: 'same-origin'});
  if (!res.ok) throw new Error(`${url}: ${res.status}`);
  const log = new RcgLog();
  let stream = res.body;
  if (url.split('?')[0].endsWith('.gz')) stream = stream.pipeThrough(new DecompressionStream('gzip'));
  const reader = stream.pipeThrough(new TextDecoderStream()).getReader();
  let rest = '';
  for (;;) {
    const {value, done} = await reader.read();
    if (done) break;
    log.bytes += value.length;
    const text = rest + value;
    let start = 0, nl;
    const before = log.frames.length;
    while ((nl = text.indexOf('\n', start)) >= 0) {
      log._line(text.slice(start, nl));
      start = nl + 1;
    }
    rest = text.slice(start);
    if (log.frames.length > before) onFrame(log);
  }
  log._line(rest);  // a last line without its newline (a cut log)
  log.done = true;
  onFrame(log);
  return log;
}
