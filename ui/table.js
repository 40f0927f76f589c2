// A table sorted by clicking its headers (again: the other way), however
// many rows it has. It holds the rows in the DOM only around what is in view
// (a few hundred: the rest stand as two empty rows of their height, and
// scrolling draws them), so that a 10,000-match batch draws in a moment
// instead of building 100,000 cells; rows are of one height (no wrapping).
// Every row is there to sort and scroll to, but the browser's find in page
// sees only those drawn.
import {el} from './app.js';

const AROUND = 150;  // rows drawn above and below those in view

export function sortableTable(parent, columns, cells, id) {
  const body = el('tbody');
  const heads = columns.map((c, i) => el('th', {class: `sortable${c.num ? ' num' : ''}`, dataset: {col: i}}, c.label));
  const table = el('table', {class: 'grid', id}, el('thead', {}, el('tr', {}, heads)), body);
  const count = el('p', {class: 'muted'});
  parent.replaceChildren(count, table);
  let sorted = [], by = 0, dir = 1, rowHeight = 0, drawn = null, pending = false;
  const key = (c) => c.sort || ((m) => m[c.key]);
  // One row built, then cloned: cells are filled with text or a node.
  const proto = el('tr', {}, columns.map((c) => el('td', {class: c.num ? 'num' : undefined})));
  const rowOf = (m) => {
    const tr = proto.cloneNode(true);
    tr.dataset.task = m.task;
    const values = cells(m);
    for (let i = 0; i < values.length; i++) {
      const v = values[i];
      if (v instanceof Node) tr.children[i].append(v);
      else tr.children[i].textContent = v;
    }
    return tr;
  };
  const spacer = (rows) => el('tr', {class: 'spacer', 'aria-hidden': 'true'},
    el('td', {colspan: columns.length, style: `height: ${rows * rowHeight}px`}));
  // The rows from the first above the view to the last below it.
  const inView = () => {
    const h = rowHeight || 30;
    const top = Math.max(0, -body.getBoundingClientRect().top);
    const first = Math.floor(top / h);
    return [Math.max(0, first - AROUND),
            Math.min(sorted.length, first + Math.ceil(window.innerHeight / h) + AROUND)];
  };
  const drawWindow = (force) => {
    const [from, to] = inView();
    // Drawn already, with rows to spare on either side.
    if (!force && drawn && from >= drawn[0] && to <= drawn[1]) return;
    const start = Math.max(0, from - AROUND / 2), end = Math.min(sorted.length, to + AROUND / 2);
    const frag = document.createDocumentFragment();
    if (start > 0 && rowHeight) frag.append(spacer(start));
    for (let i = start; i < end; i++) frag.append(rowOf(sorted[i]));
    if (end < sorted.length && rowHeight) frag.append(spacer(sorted.length - end));
    body.replaceChildren(frag);
    drawn = [start, end];
    if (!rowHeight && end > start) {
      rowHeight = body.querySelector('tr[data-task]').getBoundingClientRect().height || 30;
      drawWindow(true);  // again, now with the spacers' height known
    }
  };
  const onScroll = () => {
    if (!body.isConnected) {  // the page was left
      window.removeEventListener('scroll', onScroll);
      window.removeEventListener('resize', onScroll);
      return;
    }
    if (pending) return;
    pending = true;
    requestAnimationFrame(() => { pending = false; drawWindow(false); });
  };
  window.addEventListener('scroll', onScroll, {passive: true});
  window.addEventListener('resize', onScroll, {passive: true});
  let rows = [];
  const draw = () => {
    const f = key(columns[by]);
    sorted = rows.slice().sort((a, b) => {
      const x = f(a), y = f(b);
      return (x < y ? -1 : x > y ? 1 : 0) * dir || a.index - b.index;
    });
    drawWindow(true);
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
