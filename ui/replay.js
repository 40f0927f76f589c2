// The replay of a match's game log on a canvas: the pitch, both teams with
// their uniform numbers and colours, the ball, the score, cycle and play
// mode. Play, pause, step, seek (slider; keyboard: space, ←/→ a cycle,
// shift+←/→ 100 cycles), speed 0.25x to 16x. The address keeps the cycle
// (#t=3844). Drawn on every animation frame, positions eased between two
// cycles while it plays; 1x is the server's 10 cycles a second.
import {el} from './app.js';
import {card, isGoalie, onPitch, readRcg} from './rcg.js';

const PITCH_L = 105, PITCH_W = 68, MARGIN = 3.5;
const SPEEDS = [0.25, 0.5, 1, 2, 4, 8, 16];
const LEFT = '#e8b923', LEFT_GOALIE = '#a3e635', RIGHT = '#3b82f6', RIGHT_GOALIE = '#f472b6';

function cycleOfHash() {
  const m = /(?:^#|&)t=(\d+)/.exec(location.hash);
  return m ? Number(m[1]) : null;
}

export function mountReplay(parent, url) {
  const canvas = el('canvas', {id: 'replay-canvas', tabindex: '0', 'aria-label': 'replay'});
  const score = el('span', {class: 'scoreline', id: 'replay-score'}, '');
  const cycle = el('span', {id: 'replay-cycle', class: 'muted'}, '');
  const mode = el('span', {id: 'replay-mode', class: 'muted'}, '');
  const status = el('span', {id: 'replay-status', class: 'muted'}, 'loading…');
  const play = el('button', {id: 'replay-play', type: 'button'}, 'Play');
  const back = el('button', {id: 'replay-back', type: 'button', title: 'one cycle back (←)'}, '◀');
  const fwd = el('button', {id: 'replay-forward', type: 'button', title: 'one cycle on (→)'}, '▶');
  const slider = el('input', {id: 'replay-seek', type: 'range', min: 0, max: 0, value: 0, step: 1, 'aria-label': 'seek'});
  const speed = el('select', {id: 'replay-speed', 'aria-label': 'speed'},
                   SPEEDS.map((s) => el('option', {value: s, selected: s === 1}, `${s}x`)));
  parent.replaceChildren(el('div', {class: 'replay'},
    el('div', {class: 'controls'}, score, cycle, mode, status), canvas,
    el('div', {class: 'controls'}, back, play, fwd, slider, speed)));

  const ctx = canvas.getContext('2d');
  const st = {log: null, pos: 0, playing: false, last: 0, speed: 1, fps: {frames: 0, since: 0, value: 0}, wanted: cycleOfHash()};
  window.kickoffReplay = st;  // for the tests and benchmarks: position, frames per second

  const frameAt = (i) => st.log.frames[Math.max(0, Math.min(st.log.frames.length - 1, i))];
  const seek = (i, fromHash = false) => {
    if (!st.log || st.log.frames.length === 0) return;
    st.pos = Math.max(0, Math.min(st.log.frames.length - 1, i));
    if (!fromHash) history.replaceState(null, '', `#t=${frameAt(Math.floor(st.pos)).time}`);
  };
  const toggle = () => {
    st.playing = !st.playing;
    st.fps.playingSince = st.playing ? performance.now() : 0;
    play.textContent = st.playing ? 'Pause' : 'Play';
    if (!st.playing) seek(Math.floor(st.pos));
  };
  play.addEventListener('click', toggle);
  back.addEventListener('click', () => seek(Math.floor(st.pos) - 1));
  fwd.addEventListener('click', () => seek(Math.floor(st.pos) + 1));
  slider.addEventListener('input', () => seek(Number(slider.value)));
  speed.addEventListener('change', () => { st.speed = Number(speed.value); });
  document.addEventListener('keydown', (e) => {
    if (e.target instanceof HTMLInputElement && e.target.type !== 'range') return;
    if (e.target instanceof HTMLSelectElement) return;
    const step = e.shiftKey ? 100 : 1;
    if (e.key === ' ') { toggle(); e.preventDefault(); }
    else if (e.key === 'ArrowRight') { seek(Math.floor(st.pos) + step); e.preventDefault(); }
    else if (e.key === 'ArrowLeft') { seek(Math.floor(st.pos) - step); e.preventDefault(); }
  });
  window.addEventListener('hashchange', () => {
    const t = cycleOfHash();
    if (t !== null && st.log) seek(st.log.indexOfTime(t), true);
  });

  const tick = (now) => {
    if (st.log && st.log.frames.length > 0) {
      if (st.playing && st.last) {
        st.pos += ((now - st.last) / 100) * st.speed;
        if (st.pos >= st.log.frames.length - 1) {
          st.pos = st.log.frames.length - 1;
          if (st.log.done) toggle();
        }
      }
      draw(ctx, canvas, st.log, st.pos, st.playing);
      if (st.firstDrawMs === undefined) st.firstDrawMs = now;  // since the page was opened
      const f = frameAt(Math.floor(st.pos));
      score.textContent = `${f.left || '?'} ${f.ls} : ${f.rs} ${f.right || '?'}` +
                          (f.lpen !== null ? ` (penalties ${f.lpen} : ${f.rpen})` : '');
      cycle.textContent = `cycle ${f.time}`;
      mode.textContent = f.mode;
      slider.max = String(st.log.frames.length - 1);
      slider.value = String(Math.floor(st.pos));
      // Frames drawn per second, over each second of playing: the last and
      // the fewest since play started.
      st.fps.frames++;
      if (now - st.fps.since >= 1000) {
        st.fps.value = (st.fps.frames * 1000) / (now - st.fps.since);
        if (st.playing && st.fps.playingSince && now - st.fps.playingSince > 1000) {
          st.fps.min = Math.min(st.fps.min ?? Infinity, st.fps.value);
        }
        st.fps.frames = 0;
        st.fps.since = now;
      }
      if (st.playing && Math.floor(now / 500) !== Math.floor(st.last / 500)) {
        history.replaceState(null, '', `#t=${f.time}`);
      }
    }
    st.last = now;
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);

  const started = performance.now();
  readRcg(url, (log) => {
    if (!st.log) {
      st.log = log;
      st.firstFrameMs = performance.now() - started;
    }
    if (st.wanted !== null) {
      const i = log.indexOfTime(st.wanted);
      if (log.frames[i] && (log.frames[i].time >= st.wanted || log.done)) {
        seek(i, true);
        st.wanted = null;
      }
    }
    status.textContent = log.done ? `${log.frames.length} shows, version ${log.version}` +
      (log.damaged ? `, ${log.damaged} damaged lines skipped` : '') +
      (log.cutShort ? ', the log is cut short' : '') : `loading… ${log.frames.length} shows`;
    if (log.done) st.loadedMs = performance.now() - started;
  }).catch((e) => {
    status.textContent = `cannot replay: ${e.message}`;
    status.className = 'error';
  });
  return st;
}

function draw(ctx, canvas, log, pos, playing) {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  const sx = w / (PITCH_L + 2 * MARGIN), sy = h / (PITCH_W + 2 * MARGIN);
  const s = Math.min(sx, sy);
  const X = (x) => w / 2 + x * s, Y = (y) => h / 2 + y * s;
  ctx.fillStyle = '#3a7d3a';
  ctx.fillRect(0, 0, w, h);
  // The pitch: lines, centre circle, penalty areas, goal areas, goals.
  ctx.strokeStyle = 'rgba(255,255,255,.85)';
  ctx.lineWidth = Math.max(1, 0.15 * s);
  ctx.strokeRect(X(-PITCH_L / 2), Y(-PITCH_W / 2), PITCH_L * s, PITCH_W * s);
  ctx.beginPath(); ctx.moveTo(X(0), Y(-PITCH_W / 2)); ctx.lineTo(X(0), Y(PITCH_W / 2)); ctx.stroke();
  ctx.beginPath(); ctx.arc(X(0), Y(0), 9.15 * s, 0, 2 * Math.PI); ctx.stroke();
  for (const side of [-1, 1]) {
    const gx = side * PITCH_L / 2;
    ctx.strokeRect(Math.min(X(gx), X(gx - side * 16.5)), Y(-20.16), 16.5 * s, 40.32 * s);
    ctx.strokeRect(Math.min(X(gx), X(gx - side * 5.5)), Y(-9.16), 5.5 * s, 18.32 * s);
    ctx.fillStyle = 'rgba(255,255,255,.9)';
    ctx.fillRect(Math.min(X(gx), X(gx + side * 1.5)), Y(-7.01), 1.5 * s, 14.02 * s);
  }
  const i = Math.floor(pos);
  const a = log.frames[Math.max(0, Math.min(log.frames.length - 1, i))];
  const b = playing && i + 1 < log.frames.length ? log.frames[i + 1] : a;
  const f = playing ? pos - i : 0;
  const lerp = (p, q) => p + (q - p) * f;
  // The players: a disc in the team's colour (goalies their own), the body's
  // direction, the uniform number; a card as a small square.
  const r = Math.max(3, 1.1 * s);
  ctx.font = `bold ${Math.max(8, Math.round(1.25 * s))}px system-ui, "DejaVu Sans", sans-serif`;
  ctx.textAlign = 'center';
  ctx.textBaseline = 'middle';
  for (let k = 0; k < 22; k++) {
    const state = a.states[k];
    if (!onPitch(state)) continue;
    const x = X(lerp(a.players[k * 3], b.players[k * 3]));
    const y = Y(lerp(a.players[k * 3 + 1], b.players[k * 3 + 1]));
    const left = k < 11;
    ctx.fillStyle = isGoalie(state) ? (left ? LEFT_GOALIE : RIGHT_GOALIE) : (left ? LEFT : RIGHT);
    ctx.beginPath(); ctx.arc(x, y, r, 0, 2 * Math.PI); ctx.fill();
    ctx.strokeStyle = '#111';
    ctx.lineWidth = Math.max(1, 0.12 * s);
    ctx.stroke();
    const body = (a.players[k * 3 + 2] * Math.PI) / 180;
    ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + Math.cos(body) * r * 1.6, y + Math.sin(body) * r * 1.6); ctx.stroke();
    ctx.fillStyle = '#111';
    ctx.fillText(String((k % 11) + 1), x, y + 0.5);
    const c = card(state);
    if (c) {
      ctx.fillStyle = c === 'red' ? '#dc2626' : '#facc15';
      ctx.fillRect(x + r * 0.6, y - r * 1.6, r * 0.7, r * 0.9);
    }
  }
  // The ball, over everything.
  ctx.fillStyle = '#fff';
  ctx.strokeStyle = '#111';
  ctx.beginPath();
  ctx.arc(X(lerp(a.ball[0], b.ball[0])), Y(lerp(a.ball[1], b.ball[1])), Math.max(2.5, 0.55 * s), 0, 2 * Math.PI);
  ctx.fill();
  ctx.stroke();
}
