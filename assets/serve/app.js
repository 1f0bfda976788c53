// The explorer's page: controls <-> the URL's query (bookmarkable), one
// request in flight at a time (a change while it runs is sent when it
// returns, so a drag never queues stale frames), images swapped in when
// all of them have decoded.
'use strict';

const DEFAULTS = {
  models: 'gouraud,phong', pair: 'gouraud,phong', light: 'directional', az: '-30', el: '35',
  dist: '5', cutoff: '20', exponent: '10', shininess: '40', specular: 'blinn',
  components: 'ambient,diffuse,specular,emission', mesh: 'uv-sphere', slices: '12', stacks: '8',
  subdivisions: '3', local: '0', twosided: '0', size: '512', overlay: 'none',
};
const KEYS = Object.keys(DEFAULTS);
const client = Math.random().toString(36).slice(2, 12).replace(/[^a-z0-9]/g, '') || 'page';
const $ = (id) => document.getElementById(id);
const checked = (name) => Array.from(document.querySelectorAll('input[name="' + name + '"]'))
  .filter((i) => i.checked).map((i) => i.value);

let state = {};
let inFlight = false;
let pending = false;
let changedAt = 0;
let frames = 0;
// Control change to updated panels, in ms (read by the benchmark).
window.shadelabLatencies = [];
window.shadelabFrames = () => frames;

function readUrl() {
  const query = new URLSearchParams(location.search);
  state = Object.assign({}, DEFAULTS);
  for (const k of KEYS) if (query.has(k)) state[k] = query.get(k);
}

function shininessToSlider(s) { return Math.round(1000 * Math.log(s / 0.5) / Math.log(512)); }
function sliderToShininess(t) { return +(0.5 * Math.pow(512, t / 1000)).toPrecision(4); }

function fillPairSelects() {
  const models = state.models.split(',');
  const [test, reference] = state.pair.split(',');
  for (const [id, value] of [['test', test], ['reference', reference]]) {
    const select = $(id);
    select.innerHTML = '';
    for (const m of models) select.add(new Option(m, m, false, m === value));
  }
}

function stateToControls() {
  for (const id of ['az', 'el', 'dist', 'cutoff', 'exponent', 'slices', 'stacks', 'subdivisions']) $(id).value = state[id];
  $('shininess').value = shininessToSlider(parseFloat(state.shininess) || 40);
  for (const id of ['light', 'specular', 'mesh', 'size']) $(id).value = state[id];
  $('local').checked = state.local === '1';
  $('twosided').checked = state.twosided === '1';
  const set = (name, list) => document.querySelectorAll('input[name="' + name + '"]')
    .forEach((i) => { i.checked = list.includes(i.value); });
  set('model', state.models.split(','));
  set('component', state.components.split(','));
  set('overlay', state.overlay.split(','));
  fillPairSelects();
  showOutputs();
}

function showOutputs() {
  document.querySelectorAll('output').forEach((o) => {
    const id = o.htmlFor.value;
    o.textContent = id === 'shininess' ? state.shininess : $(id).value;
  });
}

function controlsToState() {
  for (const id of ['az', 'el', 'dist', 'cutoff', 'exponent', 'slices', 'stacks', 'subdivisions', 'light', 'specular', 'mesh', 'size']) state[id] = $(id).value;
  state.shininess = String(sliderToShininess(+$('shininess').value));
  state.local = $('local').checked ? '1' : '0';
  state.twosided = $('twosided').checked ? '1' : '0';
  const models = checked('model');
  if (models.length >= 2 && models.length <= 4) state.models = models.join(',');
  let test = $('test').value;
  let reference = $('reference').value;
  const list = state.models.split(',');
  if (!list.includes(test)) test = list[0];
  if (!list.includes(reference) || reference === test) reference = list.find((m) => m !== test);
  state.pair = test + ',' + reference;
  const components = checked('component');
  if (components.length) state.components = components.join(',');
  const overlay = checked('overlay');
  state.overlay = overlay.length ? overlay.join(',') : 'none';
}

function query() {
  const q = new URLSearchParams();
  for (const k of KEYS) if (state[k] !== DEFAULTS[k]) q.set(k, state[k]);
  return q.toString();
}

function changed() {
  controlsToState();
  stateToControls();
  history.replaceState(null, '', query() ? '?' + query() : location.pathname);
  changedAt = performance.now();
  request();
}

async function request() {
  if (inFlight) { pending = true; return; }
  inFlight = true;
  pending = false;
  const started = changedAt;
  try {
    const q = query();
    const response = await fetch('/frame?' + q + (q ? '&' : '') + 'client=' + client);
    const body = response.ok ? await response.json() : await response.text();
    if (response.ok) {
      await show(body);
      // Updated means painted: wait for the frame that shows the new images.
      await new Promise((resolve) => requestAnimationFrame(() => resolve()));
      frames += 1;
      window.shadelabMetrics = body.metrics;
      const ms = performance.now() - started;
      window.shadelabLatencies.push(ms);
      $('status').textContent = 'updated in ' + ms.toFixed(0) + ' ms (render ' + body.render_ms.toFixed(0) +
        ' ms, server ' + body.total_ms.toFixed(0) + ' ms), ' + body.triangles + ' triangles';
      $('error').textContent = '';
    } else if (response.status !== 409) {
      $('error').textContent = 'The server refused the view: ' + body;
    }
  } catch (e) {
    $('error').textContent = 'No answer from the server: ' + e;
  }
  inFlight = false;
  if (pending) request();
}

async function show(frame) {
  const panels = $('panels');
  while (panels.children.length > frame.panels.length) panels.lastChild.remove();
  while (panels.children.length < frame.panels.length) {
    const figure = document.createElement('figure');
    figure.append(document.createElement('figcaption'), document.createElement('img'));
    attachDrag(figure.lastChild);
    panels.append(figure);
  }
  const images = [];
  frame.panels.forEach((p, i) => {
    const figure = panels.children[i];
    figure.firstChild.textContent = p.model;
    images.push([figure.lastChild, 'data:image/png;base64,' + p.png]);
  });
  images.push([$('diff'), 'data:image/png;base64,' + frame.difference_png]);
  // Decode off-screen first, then swap every image at once.
  const decoded = await Promise.all(images.map(async ([img, src]) => {
    const next = new Image();
    next.src = src;
    await next.decode();
    return [img, src];
  }));
  for (const [img, src] of decoded) { img.src = src; img.dataset.model = ''; }
  frame.panels.forEach((p, i) => { panels.children[i].lastChild.dataset.model = p.model; });
  $('pair').textContent = 'difference ' + frame.test + ' against ' + frame.reference + ' (log scale)';
  const m = frame.metrics;
  const rows = [['max difference', m.max_difference], ['mean abs', m.mean_absolute_error.toFixed(3)],
    ['RMSE', m.rmse.toFixed(3)], ['PSNR dB', m.psnr_db == null ? 'inf' : m.psnr_db.toFixed(2)]]
    .concat(m.over.map((o) => ['> ' + o.levels + ' levels %', o.percent.toFixed(2)]))
    .concat([['pixels counted', m.counted_pixels]]);
  $('metrics').innerHTML = '';
  for (const [k, v] of rows) {
    const tr = $('metrics').insertRow();
    tr.insertCell().textContent = k;
    tr.insertCell().textContent = v;
  }
  $('command').textContent = frame.command;
}

function attachDrag(img) {
  let dragging = false;
  const move = (e) => {
    const r = img.getBoundingClientRect();
    const x = 2 * (e.clientX - r.left) / r.width - 1;
    const y = 1 - 2 * (e.clientY - r.top) / r.height;
    const d = Math.min(1, Math.hypot(x, y));
    const z = Math.sqrt(Math.max(0, 1 - d * d));
    const scale = d > 0 ? Math.min(1, 1 / Math.hypot(x, y)) : 1;
    const [px, py] = [x * scale, y * scale];
    $('az').value = Math.round(Math.atan2(px, z) * 180 / Math.PI);
    $('el').value = Math.round(Math.asin(Math.max(-1, Math.min(1, py))) * 180 / Math.PI);
    changed();
  };
  img.addEventListener('pointerdown', (e) => { dragging = true; img.setPointerCapture(e.pointerId); move(e); });
  img.addEventListener('pointermove', (e) => { if (dragging) move(e); });
  img.addEventListener('pointerup', () => { dragging = false; });
  img.addEventListener('dragstart', (e) => e.preventDefault());
}

async function save() {
  const response = await fetch('/save?' + query());
  if (!response.ok) { $('error').textContent = 'Save failed: ' + await response.text(); return; }
  const blob = await response.blob();
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob);
  a.download = 'shadelab-compare.json';
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

readUrl();
stateToControls();
$('controls').addEventListener('input', changed);
$('save').addEventListener('click', save);
changedAt = performance.now();
request();
