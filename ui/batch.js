// A batch: progress, outcomes and their reasons, the batch's reports as
// `kickoff report` prints them, plots, and the results table (sortable) with
// a link to each match. Live while the batch runs.
import {act, api, el, fmtDuration, fmtNumber, poll, setCrumbs} from './app.js';
import {sortableTable} from './table.js';
import {barChart, lineChart, rangeChart} from './plots.js';

function card(label, value, field) {
  return el('div', {class: 'card'}, el('div', {class: 'value', dataset: {field}}, value),
            el('div', {class: 'label'}, label));
}

function confirmDialog(text) {
  return new Promise((resolve) => {
    const done = (answer) => { backdrop.remove(); resolve(answer); };
    const yes = el('button', {class: 'danger', id: 'confirm-yes', onclick: () => done(true)}, 'Yes');
    const backdrop = el('div', {class: 'dialog-backdrop'},
      el('div', {class: 'dialog', role: 'dialog', 'aria-modal': 'true'}, el('p', {}, text),
         el('div', {class: 'buttons'},
            el('button', {id: 'confirm-no', onclick: () => done(false)}, 'No'), yes)));
    document.body.append(backdrop);
    yes.focus();
  });
}

const RESULT_COLUMNS = [
  {key: 'index', label: '#', num: true},
  {key: 'left', label: 'Left'},
  {key: 'score', label: 'Score', num: true, sort: (m) => (m.left_score ?? -1) - (m.right_score ?? -1)},
  {key: 'right', label: 'Right'},
  {key: 'outcome', label: 'Outcome', sort: (m) => m.outcome || m.state},
  {key: 'detail', label: 'Reason', sort: (m) => m.detail || m.error || ''},
  {key: 'duration', label: 'Duration', num: true, sort: (m) => m.duration_ms ?? -1},
  {key: 'worker', label: 'Worker', sort: (m) => m.worker || ''},
  {key: 'attempts', label: 'Attempts', num: true},
];

function resultCells(m) {
  const score = m.left_score === null || m.left_score === undefined ? '' :
    `${m.left_score} : ${m.right_score}` +
    (m.left_penalty !== null && m.left_penalty !== undefined ? ` (${m.left_penalty} : ${m.right_penalty} p)` : '');
  const outcome = m.outcome || m.state;
  return [
    el('a', {href: `/ui/matches/${m.task}`}, String(m.index)),
    m.left,
    el('a', {href: `/ui/matches/${m.task}`}, score),
    m.right,
    el('span', {class: `state ${outcome}`}, outcome),
    (m.detail || m.error || '').split('\n')[0],
    m.duration_ms ? fmtDuration(m.duration_ms / 1000) : '',
    m.worker || '',
    String(m.attempts),
  ];
}

function tasks(n, what = '') {
  return `${n} ${what}task${n === 1 ? '' : 's'}`;
}

function outcomeCounts(results) {
  const counts = {};
  for (const m of results.matches) {
    const k = m.outcome || m.state;
    counts[k] = (counts[k] || 0) + 1;
  }
  return counts;
}

export function render(main, id) {
  setCrumbs(el('a', {href: '/ui/'}, 'Batches'), `Batch ${id}`);
  const title = el('h1', {id: 'batch-title'}, `Batch ${id}`);
  const cancel = el('button', {class: 'danger', id: 'cancel'}, 'Cancel batch');
  const retry = el('button', {id: 'retry'}, 'Retry failed');
  const note = el('span', {class: 'muted', id: 'action-note'});
  const cards = el('section', {class: 'cards', id: 'progress'});
  const outcomes = el('section', {id: 'outcomes'});
  const reports = el('section', {id: 'reports'});
  const plots = el('section', {class: 'plots', id: 'plots'});
  const results = el('section', {id: 'results'});
  main.replaceChildren(el('section', {class: 'toolbar'}, title, cancel, retry, note), cards,
                       el('h2', {}, 'Outcomes'), outcomes, el('h2', {}, 'Report'), reports,
                       el('h2', {}, 'Plots'), plots, el('h2', {}, 'Matches'), results);
  const table = sortableTable(results, RESULT_COLUMNS, resultCells, 'results-table');
  const charts = {};

  const action = async (what, question) => {
    if (!(await confirmDialog(question))) return;
    try {
      const r = await act(`/v1/batches/${id}/${what}`);
      note.textContent = what === 'cancel' ? `${tasks(r.cancelled_tasks)} cancelled` :
                                             `${tasks(r.requeued_tasks, 'failed ')} queued again`;
      refreshNow();
    } catch (e) {
      note.textContent = `${what}: ${e.message}`;
    }
  };
  cancel.addEventListener('click', () => action('cancel', `Cancel batch ${id}? Its queued and running matches stop.`));
  retry.addEventListener('click', () => action('retry', `Queue batch ${id}'s failed tasks again?`));

  let lastState = null, slow = 0;
  const refresh = async () => {
    const b = await api(`/v1/batches/${id}`);
    title.textContent = `Batch ${b.id}: ${b.name}` + (b.label ? ` [${b.label}]` : '');
    cancel.disabled = b.state !== 'running';
    retry.disabled = b.tasks.match.failed + b.tasks.extract.failed + b.tasks.train.failed === 0;
    const m = b.matches;
    cards.replaceChildren(
      card('state', el('span', {class: `state ${b.state}`}, b.state), 'state'),
      card('matches done / planned', `${m.done} / ${m.planned}`, 'done'),
      card('failed', String(m.failed), 'failed'),
      card('cancelled', String(m.cancelled), 'cancelled'),
      card('not needed', String(m.not_needed), 'not_needed'),
      card('matches per hour', fmtNumber(b.matches_per_hour), 'rate'),
      card('ETA', b.state === 'running' ? fmtDuration(b.eta_seconds) : '—', 'eta'));
    // The heavier reads every 5th refresh while it runs, and once at its end.
    const changed = b.state !== lastState;
    lastState = b.state;
    if (changed || slow++ % 5 === 0) {
      // The reports and plots are drawn while the results (the largest
      // read) still come.
      const results = api(`/v1/batches/${id}/results?brief=1`);
      results.catch(() => {});  // awaited below; not unhandled meanwhile
      const [rep, models] = await Promise.all([
        api(`/v1/batches/${id}/report`), api(`/v1/models?batch=${id}&curves=1`)]);
      reports.replaceChildren(...rep.reports.map((r) => el('div', {class: 'report-block', dataset: {kind: r.kind}},
        el('p', {class: 'muted'}, r.command), el('pre', {class: 'report'}, r.text))));
      drawPlots(plots, charts, b, rep, models);
      const rs = await results;
      const counts = outcomeCounts(rs);
      outcomes.replaceChildren(
        el('ul', {id: 'outcome-counts'}, Object.entries(counts).map(([k, n]) =>
          el('li', {dataset: {outcome: k}}, el('span', {class: `state ${k}`}, k), ` ${n}`))),
        rep.outcomes ? el('pre', {class: 'report', id: 'outcome-reasons'}, rep.outcomes) : '');
      table.set(rs.matches);
      // When the page first drew everything, since it was opened (the
      // benchmark reads it): a task after the frame that has it all.
      const rows = rs.matches.length;
      requestAnimationFrame(() => setTimeout(() => {
        window.kickoffBatch ??= {renderedMs: performance.now(), rows};
      }));
    }
    return b.state === 'running';
  };
  let stop = poll(refresh);
  const refreshNow = () => { stop(); lastState = null; stop = poll(refresh); };
}

function drawPlots(plots, charts, b, rep, models) {
  const want = [];
  // Goal difference per pairing: how often each difference happened.
  if (rep.pairings.some((p) => p.goal_difference.length > 0)) {
    const all = rep.pairings.flatMap((p) => p.goal_difference);
    const lo = Math.min(...all), hi = Math.max(...all);
    const labels = [];
    for (let d = lo; d <= hi; d++) labels.push(String(d));
    want.push(['goal-difference', 'Goal difference per match (team − opponent)', () => barChart(labels,
      rep.pairings.map((p) => ({label: `${p.team} vs ${p.opponent}`,
                                data: labels.map((d) => p.goal_difference.filter((x) => x === Number(d)).length)})),
      'matches')]);
  }
  // Win rate with its 95% Wilson interval, per team and opponent.
  if (rep.pairings.some((p) => p.matches > 0)) {
    want.push(['win-rate', 'Win rate with its 95% Wilson interval', () => rangeChart(
      rep.pairings.map((p) => `${p.team} vs ${p.opponent}`),
      rep.pairings.map((p) => [p.win_rate_low, p.win_rate_high]),
      rep.pairings.map((p) => p.win_rate))]);
  }
  // The sequential test's LLR after each unit, against its bounds.
  if (b.sequential && b.sequential.llr_path.length > 0) {
    const s = b.sequential;
    const xs = s.llr_path.map((_, i) => i + 1);
    want.push(['llr', `Sequential test: LLR after each unit (${s.candidate} vs ${s.baseline})`, () => lineChart(xs, [
      {label: 'LLR', data: s.llr_path},
      {label: `upper bound (H1) ${s.upper.toFixed(2)}`, data: xs.map(() => s.upper), dashed: true},
      {label: `lower bound (H0) ${s.lower.toFixed(2)}`, data: xs.map(() => s.lower), dashed: true}], 'units')]);
  }
  // Learning curves of the batch's models.
  for (const m of models.models) {
    const curve = (m.metrics && m.metrics.curve) || [];
    if (curve.length === 0) continue;
    const xs = curve.map((e) => e.epoch);
    want.push([`curve-${m.task}`, `Learning curve: ${m.team}, level ${m.level}`, () => lineChart(xs, [
      {label: 'training loss', data: curve.map((e) => e.train_loss)},
      {label: 'validation loss', data: curve.map((e) => e.validation_loss)},
      {label: 'validation top-1', data: curve.map((e) => e.validation_top1), right: true},
      {label: 'validation top-2', data: curve.map((e) => e.validation_top2), right: true}], 'epoch', true)]);
  }
  if (want.length === 0) {
    plots.replaceChildren(el('p', {class: 'muted'}, 'No match has completed yet.'));
    return;
  }
  if (plots.querySelector('p.muted')) plots.replaceChildren();
  for (const [key, heading, make] of want) {
    let box = plots.querySelector(`[data-plot="${key}"]`);
    if (!box) {
      box = el('figure', {class: 'plot', dataset: {plot: key}}, el('figcaption', {}, heading), el('canvas'));
      plots.append(box);
    }
    if (charts[key]) charts[key].destroy();
    charts[key] = new Chart(box.querySelector('canvas'), make());
  }
}
