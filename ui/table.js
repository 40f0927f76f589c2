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
    // One row built, then cloned: cells are filled with text or a node.
    const frag = document.createDocumentFragment();
    const proto = el('tr', {}, columns.map((c) => el('td', {class: c.num ? 'num' : undefined})));
    for (const m of sorted) {
      const tr = proto.cloneNode(true);
      tr.dataset.task = m.task;
      const values = cells(m);
      for (let i = 0; i < values.length; i++) {
        const v = values[i];
        if (v instanceof Node) tr.children[i].append(v);
        else tr.children[i].textContent = v;
      }
      frag.append(tr);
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
