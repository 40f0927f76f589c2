// A batch: its progress, outcomes and results (filled in below).
import {api, el, poll, setCrumbs} from './app.js';

export function render(main, id) {
  setCrumbs(el('a', {href: '/ui/'}, 'Batches'), `Batch ${id}`);
  const head = el('h1', {}, `Batch ${id}`);
  main.replaceChildren(head);
  poll(async () => {
    const b = await api(`/v1/batches/${id}`);
    head.textContent = `Batch ${b.id}: ${b.name}`;
    return b.state === 'running';
  });
}
