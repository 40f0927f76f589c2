// A match: score, outcome and reason, provenance (server version and seeds,
// options, programs and their hashes, CPU, timings), artifact downloads,
// and the replay of its game.rcg.gz.
import {api, el, fmtDuration, fmtTime, setCrumbs} from './app.js';
import {mountReplay} from './replay.js';

function facts(pairs) {
  return el('dl', {class: 'facts'}, pairs.filter(([, v]) => v !== undefined && v !== null && v !== '')
    .flatMap(([k, v]) => [el('dt', {}, k), el('dd', {}, typeof v === 'object' && !(v instanceof Node) ? JSON.stringify(v) : v)]));
}

function fmtBytes(n) {
  return n >= 1 << 20 ? `${(n / (1 << 20)).toFixed(1)} MB` : n >= 1024 ? `${(n / 1024).toFixed(1)} KB` : `${n} B`;
}

function lines(v) {
  return Array.isArray(v) ? v.join('\n') : v;
}

function programs(list) {
  return (list || []).map((p) => `${p.path}  sha256 ${p.sha256}`).join('\n');
}

export async function render(main, task) {
  setCrumbs(el('a', {href: '/ui/'}, 'Batches'), `Match ${task}`);
  const view = await api(`/v1/tasks/${task}/match`);
  const m = view.matches[0];
  setCrumbs(el('a', {href: '/ui/'}, 'Batches'), el('a', {href: `/ui/batches/${view.batch}`}, `Batch ${view.batch}`),
            `Match ${m.index}`);
  const p = m.provenance || {};
  const outcome = m.outcome || m.state;
  const score = m.left_score === null || m.left_score === undefined ? '–' : `${m.left_score} : ${m.right_score}`;
  const hasLog = m.artifacts.some((a) => a.name === 'game.rcg.gz');
  const replay = el('section', {id: 'replay'});
  main.replaceChildren(
    el('h1', {id: 'match-title'}, `${m.left} `, el('span', {id: 'match-score'}, score), ` ${m.right}`),
    el('p', {}, el('span', {class: `state ${outcome}`, id: 'match-outcome'}, outcome), ' ',
       el('span', {id: 'match-reason'}, m.detail || m.error || '')),
    el('h2', {}, 'Replay'),
    hasLog ? replay : el('p', {class: 'muted'}, 'This match has no game log.'),
    el('h2', {}, 'Match'),
    facts([['batch', el('a', {href: `/ui/batches/${view.batch}`}, String(view.batch))], ['match index', m.index],
           ['task', m.task], ['seed', m.seed], ['attempts', m.attempts], ['worker', m.worker],
           ['host', p.host], ['port', m.port], ['finished', fmtTime(m.finished_at_ms)],
           ['duration', m.duration_ms ? fmtDuration(m.duration_ms / 1000) : ''],
           ['left penalties', m.left_penalty], ['right penalties', m.right_penalty]]),
    el('h2', {}, 'Provenance'),
    facts([['server version', p.server_version], ['seeds', lines(p.seeds)],
           ['server argv (its options)', (p.argv?.server || []).join(' ')],
           ['left argv', (p.argv?.left || []).join(' ')], ['right argv', (p.argv?.right || []).join(' ')],
           ['left programs', programs(p.programs?.left)], ['right programs', programs(p.programs?.right)],
           ['server programs', programs(p.programs?.server)],
           ['CPU seconds', p.cpu_seconds], ['CPUs', p.cpus], ['scheduling', p.scheduling],
           ['timings', Object.keys(m.timings || {}).length ? m.timings : null],
           ['validity', Object.keys(m.validity || {}).length ? m.validity : null]]),
    el('details', {}, el('summary', {}, 'All of the provenance (JSON)'),
       el('pre', {class: 'report', id: 'provenance-json'}, JSON.stringify(p, null, 2))),
    el('h2', {}, 'Artifacts'),
    el('table', {class: 'grid', id: 'artifacts'},
       el('thead', {}, el('tr', {}, el('th', {}, 'Name'), el('th', {class: 'num'}, 'Size'), el('th', {}, 'sha256'))),
       el('tbody', {}, m.artifacts.map((a) => el('tr', {},
         el('td', {}, el('a', {href: `/v1/tasks/${m.task}/artifacts/${encodeURIComponent(a.name)}`, download: a.name}, a.name)),
         el('td', {class: 'num'}, fmtBytes(a.size)), el('td', {}, el('code', {}, a.sha256)))))));
  if (hasLog) mountReplay(replay, `/v1/tasks/${m.task}/artifacts/game.rcg.gz`);
}
