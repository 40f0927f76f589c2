// A match: its result, provenance and artifacts (filled in below).
import {el, setCrumbs} from './app.js';

export function render(main, task) {
  setCrumbs(el('a', {href: '/ui/'}, 'Batches'), `Match ${task}`);
  main.replaceChildren(el('h1', {}, `Match ${task}`));
}
