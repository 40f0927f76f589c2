// The dashboard's entry: picks the page from the path, and holds what every
// page uses (reading the API, building elements, formatting, polling).
// Pages never put data into innerHTML: every text goes through el() as a
// text node.

export const csrf = document.querySelector('meta[name="kickoff-csrf"]').content;

// GET a JSON route of the API with the session's cookie.
export async function api(path) {
  const res = await fetch(path, {credentials: 'same-origin', headers: {Accept: 'application/json'}});
  if (res.status === 401) {
    location.reload();  // the session ended: the server's page says how to log in again
    throw new Error('not logged in');
  }
  const body = await res.json();
  if (!res.ok) {
    throw new Error(`${path}: ${res.status} ${body.detail || body.error || ''}`);
  }
  return body;
}

// POST an action (cancel, retry) with the session's CSRF token.
export async function act(path) {
  const res = await fetch(path, {method: 'POST', credentials: 'same-origin',
                                 headers: {'X-Kickoff-CSRF': csrf, 'Content-Type': 'application/json'},
                                 body: '{}'});
  const body = await res.json().catch(() => ({}));
  if (!res.ok) {
    throw new Error(`${res.status} ${body.detail || body.error || ''}`);
  }
  return body;
}

// el('td', {class: 'num'}, 'text', child, ...): an element with attributes
// (on* keys become listeners) and children (strings become text nodes).
export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else if (k === 'dataset') Object.assign(e.dataset, v);
    else e.setAttribute(k, v === true ? '' : String(v));
  }
  for (const c of children.flat()) {
    if (c === undefined || c === null || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

export function fmtNumber(x, digits = 0) {
  return x === null || x === undefined ? '—' : Number(x).toFixed(digits);
}

export function fmtDuration(seconds) {
  if (seconds === null || seconds === undefined) return '—';
  if (seconds < 10) return `${seconds.toFixed(1)}s`;
  const s = Math.round(seconds);
  const h = Math.floor(s / 3600), m = Math.floor((s % 3600) / 60), r = s % 60;
  return h > 0 ? `${h}h${String(m).padStart(2, '0')}m` : m > 0 ? `${m}m${String(r).padStart(2, '0')}s` : `${r}s`;
}

export function fmtTime(ms) {
  if (!ms) return '—';
  const d = new Date(ms);
  const p = (n) => String(n).padStart(2, '0');
  return `${d.getFullYear()}-${p(d.getMonth() + 1)}-${p(d.getDate())} ${p(d.getHours())}:${p(d.getMinutes())}`;
}

export function setCrumbs(...parts) {
  const nav = document.getElementById('crumbs');
  nav.replaceChildren(...parts.map((p) => (typeof p === 'string' ? el('span', {}, p) : p)));
}

export function showError(where, err) {
  where.replaceChildren(el('p', {class: 'error', role: 'alert'}, String(err.message || err)));
}

// Runs refresh() now and every `ms` while the page is shown; the header's
// dot says when the last refresh worked. Returns a function that stops it.
export function poll(refresh, ms = 2000) {
  const live = document.getElementById('live');
  let timer = null, stopped = false;
  const tick = async () => {
    try {
      const more = await refresh();
      live.className = 'live ok';
      live.title = `refreshed ${new Date().toLocaleTimeString()}`;
      if (more === false) return;
    } catch (e) {
      live.className = 'live failed';
      live.title = String(e.message || e);
    }
    if (!stopped) timer = setTimeout(tick, ms);
  };
  tick();
  return () => { stopped = true; clearTimeout(timer); };
}

async function route() {
  const main = document.getElementById('main');
  const parts = location.pathname.split('/').filter(Boolean);  // ["ui", ...]
  try {
    // Awaited: a page that fails to build says why here, not as an
    // unhandled rejection.
    if (parts.length === 1) {
      await (await import('./batches.js')).render(main);
    } else if (parts[1] === 'batches') {
      await (await import('./batch.js')).render(main, Number(parts[2]));
    } else if (parts[1] === 'matches') {
      await (await import('./match.js')).render(main, Number(parts[2]));
    }
  } catch (e) {
    showError(main, e);
  }
}

document.getElementById('logout-button').addEventListener('click', async () => {
  await fetch('/ui/logout', {method: 'POST', credentials: 'same-origin', headers: {'X-Kickoff-CSRF': csrf}});
  location.assign('/ui/');
});

route();
