// The explorer's page: controls <-> the URL's query (bookmarkable), one
// request in flight at a time (a change while it runs is sent when it
// returns, so a drag never queues stale frames). Frames come from
// /frame.raw as raw RGBA pixels (docs/serve.md, "Frames on the wire") and
// are put on canvases all at once: nothing to decode.
'use strict';

const DEFAULTS = {
  models: 'gouraud,phong', pair: 'gouraud,phong', light: 'directional', az: '-30', el: '35',
  dist: '5', cutoff: '20', exponent: '10', shininess: '40', specular: 'blinn',
  components: 'ambient,diffuse,specular,emission', mesh: 'uv-sphere', slices: '12', stacks: '8',
  subdivisions: '3', local: '0', twosided: '0', size: '512', overlay: 'none',
  // The profile's row; empty: the middle row, whatever the size.
  row: '',
};
// Curve colours of the profile, as shadelab's plots draw the models.
const SERIES = ['#d55e00', '#0072b2', '#009e73', '#cc79a7'];
const TRUTH = '#e0e0e0';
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
let decodedAt = 0;
// Control change to updated panels, in ms (read by the benchmark).
window.shadelabLatencies = [];
// The server's breakdown of each of those frames.
window.shadelabTimings = [];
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

function profileRow() {
  return state.row === '' ? Math.floor(+state.size / 2) : +state.row;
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
  $('row').max = String(+state.size - 1);
  $('row').value = String(profileRow());
  fillPairSelects();
  showOutputs();
}

function showOutputs() {
  document.querySelectorAll('output').forEach((o) => {
    const id = o.htmlFor.value;
    o.textContent = id === 'shininess' ? state.shininess : id === 'row' ? profileRow() : $(id).value;
  });
}

function controlsToState() {
  for (const id of ['az', 'el', 'dist', 'cutoff', 'exponent', 'slices', 'stacks', 'subdivisions', 'light', 'specular', 'mesh', 'size']) state[id] = $(id).value;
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
  // A row beyond a smaller image moves to its last row.
  if (state.row !== '' && +state.row >= +state.size) state.row = String(+state.size - 1);
}

function query() {
  const q = new URLSearchParams();
  for (const k of KEYS) if (state[k] !== DEFAULTS[k]) q.set(k, state[k]);
  return q.toString();
}

function changed(event) {
  if (event && event.target && event.target.id === 'row') state.row = $('row').value;
  // Only the slider itself changes the shininess: read back from its
  // rounded position it would drift (80 became 80.23).
  if (event && event.target && event.target.id === 'shininess') {
    state.shininess = String(sliderToShininess(+$('shininess').value));
  }
  if (event && event.target && event.target.id === 'follow') return;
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
    const url = new URL('/frame.raw?' + q + (q ? '&' : '') + 'client=' + client, location.href).href;
    const response = await fetch(url);
    const headers = performance.now();
    const timing = /handled;dur=([0-9.]+)/.exec(response.headers.get('Server-Timing') || '');
    const raw = response.ok ? await response.arrayBuffer() : await response.text();
    const received = performance.now();
    const bodyBytes = response.ok ? raw.byteLength : raw.length;
    const frame = response.ok ? parseFrame(raw) : null;
    const body = response.ok ? frame.json : raw;
    if (response.ok) {
      const parsed = performance.now();
      show(body, frame.pixels);
      const shown = performance.now();
      // Updated means painted: wait for the frame that shows the new images.
      await new Promise((resolve) => requestAnimationFrame(() => resolve()));
      frames += 1;
      window.shadelabMetrics = body.metrics;
      const ms = performance.now() - started;
      window.shadelabLatencies.push(ms);
      // Page-side steps: to the response head (server time and the
      // request's way there), the body, JSON, decoding the images, the
      // rest of the page update, and the wait for the painted frame.
      window.shadelabTimings.push({ page: ms, prepare: body.prepare_ms, render: body.render_ms,
        measure: body.measure_ms, encode: body.encode_ms, server: body.total_ms, bytes: bodyBytes,
        draws: body.renders.map((r) => r.draw_ms), devices: body.renders.map((r) => r.device_draw_ms),
        readbacks: body.renders.map((r) => r.readback_ms), handled: timing ? +timing[1] : null,
        head: headers - started, ...requestTiming(url, started), body: received - headers, json: parsed - received,
        decode: decodedAt - parsed, update: shown - decodedAt, paint: started + ms - shown });
      $('status').textContent = statusLine(body, ms);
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

// The server's own clock gives render, measure-and-encode and total time.
// The page's clock gives the time to the painted panels, but only a real
// clock does: under a headless browser's virtual time (a scripted
// screenshot) it can read less than the server's own total, so it is
// shown only when it is at least that.
function statusLine(frame, pageMs) {
  const server = 'server ' + frame.total_ms.toFixed(0) + ' ms (render ' + frame.render_ms.toFixed(0) +
    ', measure ' + frame.measure_ms.toFixed(0) + ', encode ' + frame.encode_ms.toFixed(0) + ')';
  const page = pageMs >= frame.total_ms ? 'updated in ' + pageMs.toFixed(0) + ' ms, ' : '';
  return page + server + ', ' + frame.panels.length + ' panels of ' + frame.triangles + ' triangles at ' +
    state.size + 'x' + state.size;
}

// The browser's own timing of the request (Resource Timing): from the
// control change to the request sent (connection set up), and from there
// to the response's first byte (the server's time and the loopback trip).
function requestTiming(url, started) {
  const entries = performance.getEntriesByName(url);
  const entry = entries[entries.length - 1];
  // The buffer holds a few hundred entries; a long drag would fill it.
  performance.clearResourceTimings();
  if (!entry || !entry.requestStart) return { sent: null, waited: null };
  return { sent: entry.requestStart - started, waited: entry.responseStart - entry.requestStart };
}

// A binary frame: the pixel block's length (u32, little-endian), the block
// (the images' RGBA pixels), then the JSON that points into it.
function parseFrame(buffer) {
  const length = new DataView(buffer).getUint32(0, true);
  const json = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4 + length)));
  return { json, pixels: new Uint8ClampedArray(buffer, 4, length) };
}

// An image of the frame: the fill colour everywhere, then each row's
// span of pixels copied in.
function imageData(pixels, at) {
  const { width, height } = at;
  const out = new Uint8ClampedArray(width * height * 4);
  const [r, g, b, a] = at.fill;
  // The 32-bit view is little-endian on every platform a browser runs on
  // here (x86, ARM): red is the lowest byte.
  new Uint32Array(out.buffer).fill((r | (g << 8) | (b << 16) | (a << 24)) >>> 0);
  const rows = new Uint16Array(pixels.buffer, pixels.byteOffset + at.rows, 2 * height);
  let from = at.offset;
  for (let y = 0; y < height; y++) {
    const [first, end] = [rows[2 * y], rows[2 * y + 1]];
    if (end <= first) continue;
    const bytes = 4 * (end - first);
    out.set(pixels.subarray(from, from + bytes), 4 * (y * width + first));
    from += bytes;
  }
  return new ImageData(out, width, height);
}

function paint(canvas, image) {
  if (canvas.width !== image.width) canvas.width = image.width;
  if (canvas.height !== image.height) canvas.height = image.height;
  // A canvas kept in memory: an accelerated one would hand every frame to
  // the browser's GPU process, which in a headless browser (and on any
  // machine without a GPU) is a software rasterizer competing with
  // lavapipe for the CPU.
  canvas.getContext('2d', { willReadFrequently: true }).putImageData(image, 0, 0);
}

function show(frame, pixels) {
  const panels = $('panels');
  while (panels.children.length > frame.panels.length) panels.lastChild.remove();
  while (panels.children.length < frame.panels.length) {
    const figure = document.createElement('figure');
    const frameBox = document.createElement('div');
    frameBox.className = 'frame';
    const canvas = document.createElement('canvas');
    const marker = document.createElement('div');
    marker.className = 'marker';
    frameBox.append(canvas, marker);
    figure.append(document.createElement('figcaption'), frameBox);
    attachDrag(canvas);
    panels.append(figure);
  }
  const images = frame.panels.map((p, i) => [panels.children[i].querySelector('canvas'), imageData(pixels, p.pixels)]);
  images.push([$('diff'), imageData(pixels, frame.difference_pixels)]);
  decodedAt = performance.now();
  for (const [canvas, image] of images) paint(canvas, image);
  frame.panels.forEach((p, i) => {
    const figure = panels.children[i];
    figure.querySelector('figcaption').textContent = p.model;
    figure.querySelector('canvas').dataset.model = p.model;
  });
  const size = +state.size;
  panels.querySelectorAll('.marker').forEach((m) => {
    m.style.top = (100 * (frame.profile.row + 0.5) / size) + '%';
  });
  window.shadelabProfile = frame.profile;
  drawProfile(frame.profile);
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

// The live profile: luma 0 to 1 along the row, one curve per model (gaps
// where there is no surface) and the analytic sphere where the scene is the
// unit sphere, as `shadelab compare --profile` plots it.
function drawProfile(profile) {
  const canvas = $('profile');
  const ctx = canvas.getContext('2d');
  const [w, h] = [canvas.width, canvas.height];
  const box = { left: 46, right: w - 14, top: 12, bottom: h - 34 };
  ctx.clearRect(0, 0, w, h);
  ctx.font = '12px system-ui, sans-serif';
  ctx.lineWidth = 1;
  const n = Math.max(2, profile.series.length ? profile.series[0].values.length : 2);
  const xOf = (i) => box.left + (box.right - box.left) * i / (n - 1);
  const yOf = (v) => box.bottom - (box.bottom - box.top) * v;
  ctx.strokeStyle = '#3a3d45';
  ctx.fillStyle = '#9aa';
  ctx.textAlign = 'right';
  ctx.textBaseline = 'middle';
  for (let k = 0; k <= 4; k++) {
    const y = yOf(k / 4);
    ctx.beginPath(); ctx.moveTo(box.left, y); ctx.lineTo(box.right, y); ctx.stroke();
    ctx.fillText((k / 4).toFixed(2), box.left - 6, y);
  }
  ctx.textAlign = 'center';
  ctx.textBaseline = 'top';
  for (let k = 0; k <= 4; k++) {
    const i = Math.round((n - 1) * k / 4);
    ctx.beginPath(); ctx.moveTo(xOf(i), box.bottom); ctx.lineTo(xOf(i), box.bottom + 4); ctx.stroke();
    ctx.fillText(String(i), xOf(i), box.bottom + 6);
  }
  ctx.fillText('pixel along row ' + profile.row + ' (luma, 0 to 1)', (box.left + box.right) / 2, box.bottom + 20);
  const legend = $('profile-legend');
  legend.innerHTML = '';
  profile.series.forEach((s, k) => {
    const truth = s.label === 'analytic sphere';
    const colour = truth ? TRUTH : SERIES[k % SERIES.length];
    ctx.strokeStyle = colour;
    ctx.lineWidth = truth ? 1 : 2;
    ctx.beginPath();
    let drawing = false;
    s.values.forEach((v, i) => {
      if (v === null) { drawing = false; return; }
      if (drawing) ctx.lineTo(xOf(i), yOf(v)); else ctx.moveTo(xOf(i), yOf(v));
      drawing = true;
    });
    ctx.stroke();
    const item = document.createElement('span');
    item.textContent = s.label;
    item.style.setProperty('--colour', colour);
    legend.append(item);
  });
  $('profile-caption').textContent = 'intensity along row ' + profile.row;
}

function attachDrag(canvas) {
  let dragging = false;
  const move = (e) => {
    const r = canvas.getBoundingClientRect();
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
  canvas.addEventListener('pointerdown', (e) => { dragging = true; canvas.setPointerCapture(e.pointerId); move(e); });
  canvas.addEventListener('pointermove', (e) => {
    if (dragging) { move(e); return; }
    if (!$('follow').checked) return;
    const r = canvas.getBoundingClientRect();
    const size = +state.size;
    const row = Math.max(0, Math.min(size - 1, Math.floor(size * (e.clientY - r.top) / r.height)));
    if (row !== profileRow()) { $('row').value = String(row); state.row = String(row); changed(); }
  });
  canvas.addEventListener('pointerup', () => { dragging = false; });
  canvas.addEventListener('dragstart', (e) => e.preventDefault());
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
