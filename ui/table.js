// A table sorted by clicking its headers (again: the other way). Rows are
// built in one fragment, so that a 10,000-match batch draws at once.
import {el} from './app.js';

export function sortableTable(parent, columns, cells, id) {
  const body = el('tbody');
  const heads = columns.map((c, i) => el('th', {class: `sortable${c.num ? ' num' : ''}`, dataset: {col: i}}, c.label));
  const table = el('table', {class: 'grid', id}, el('thead', {}, el('tr', {}, heads)), body);
  const count = el('p', {class: 'muted'});
  parent.replaceChildren(count, table);
  let rows = [], by = 0, dir = 1;
  const key = (c) => c.sort || ((m) => m[c.key]);
  const draw = () => {
    const f = key(columns[by]);
    const sorted = rows.slice().sort((a, b) => {
      const x = f(a), y = f(b);
      return (x < y ? -1 : x > y ? 1 : 0) * dir || a.index - b.index;
    });
    const frag = document.createDocumentFragment();
    for (const m of sorted) {
      frag.append(el('tr', {dataset: {task: m.task}},
                     cells(m).map((c, i) => el('td', {class: columns[i].num ? 'num' : undefined}, c))));
    }
    body.replaceChildren(frag);
    heads.forEach((h, i) => h.setAttribute('aria-sort', i === by ? (dir > 0 ? 'ascending' : 'descending') : 'none'));
    count.textContent = `${rows.length} match${rows.length === 1 ? '' : 'es'}; click a column to sort`;
  };
  heads.forEach((h, i) => h.addEventListener('click', () => {
    dir = by === i ? -dir : 1;
    by = i;
    draw();
  }));
  return {set(newRows) { rows = newRows; draw(); }};
}
