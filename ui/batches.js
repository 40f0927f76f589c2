// The batches: newest first, live, filtered by label (?label=L in the URL).
import {api, el, fmtDuration, fmtNumber, fmtTime, poll, setCrumbs} from './app.js';

const COLUMNS = ['Batch', 'Name', 'Label', 'State', 'Done / planned', 'Failed', 'Matches/h', 'ETA',
                 'Created'];

function row(b) {
  const state = b.cancelled ? 'cancelled' : b.finished_at ? 'finished' : 'running';
  const pct = b.matches_planned > 0 ? (100 * b.matches_done) / b.matches_planned : 0;
  return el('tr', {dataset: {batch: b.id}},
    el('td', {class: 'num'}, el('a', {href: `/ui/batches/${b.id}`}, String(b.id))),
    el('td', {}, el('a', {href: `/ui/batches/${b.id}`}, b.name)),
    el('td', {}, b.label ?? ''),
    el('td', {}, el('span', {class: `state ${state}`}, state)),
    el('td', {class: 'num', dataset: {field: 'progress'}},
       `${b.matches_done} / ${b.matches_planned}`,
       el('span', {class: 'bar'}, el('span', {style: `width:${pct.toFixed(1)}%`}))),
    el('td', {class: 'num', dataset: {field: 'failed'}}, String(b.matches_failed)),
    el('td', {class: 'num'}, fmtNumber(b.matches_per_hour)),
    el('td', {class: 'num'}, state === 'running' ? fmtDuration(b.eta_seconds) : ''),
    el('td', {}, fmtTime(b.created_at)));
}

export function render(main) {
  setCrumbs('Batches');
  const params = new URLSearchParams(location.search);
  const label = params.get('label') || '';
  const filter = el('input', {type: 'search', id: 'label-filter', placeholder: 'label', value: label,
                              list: 'labels', 'aria-label': 'Filter by label'});
  const labels = el('datalist', {id: 'labels'});
  const count = el('span', {class: 'muted', id: 'batch-count'});
  const body = el('tbody');
  main.replaceChildren(
    el('section', {class: 'toolbar'},
       el('h1', {}, 'Batches'),
       el('form', {onsubmit: (e) => {
         e.preventDefault();
         const q = filter.value.trim();
         location.assign(q ? `/ui/?label=${encodeURIComponent(q)}` : '/ui/');
       }}, filter, labels, el('button', {type: 'submit'}, 'Filter')),
       count),
    el('table', {class: 'grid', id: 'batches'},
       el('thead', {}, el('tr', {}, COLUMNS.map((c) => el('th', {}, c)))), body));
  const known = new Set();
  poll(async () => {
    const q = label ? `&label=${encodeURIComponent(label)}` : '';
    const list = await api(`/v1/batches?last=500${q}`);
    body.replaceChildren(...list.batches.map(row));
    count.textContent = `${list.batches.length} batch${list.batches.length === 1 ? '' : 'es'}` +
                        (label ? ` labelled ${label}` : '');
    for (const b of list.batches) {
      if (b.label && !known.has(b.label)) {
        known.add(b.label);
        labels.append(el('option', {value: b.label}));
      }
    }
    if (list.batches.length === 0) {
      body.append(el('tr', {}, el('td', {colspan: COLUMNS.length, class: 'muted'},
                                   label ? `No batch has the label ${label}.` : 'No batch yet: kickoff submit SPEC --teams FILE')));
    }
  });
}
