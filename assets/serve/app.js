// The explorer's page: controls <-> the URL's query (bookmarkable), one
// request in flight at a time (a change while it runs is sent when it
// returns, so a drag never queues stale frames). Frames come from
// /frame.raw as raw RGBA pixels (docs/serve.md, "Frames on the wire") and
// are put on canvases all at once: nothing to decode. While a slider or
// the light is dragged the page asks for half-resolution previews and, when
// the drag stops, the full frame (docs/serve.md, "How it stays responsive").
'use strict';

const DEFAULTS = {
  models: 'gouraud,phong', pair: 'gouraud,phong', light: 'directional', az: '-30', el: '35',
  dist: '5', cutoff: '20', exponent: '10', shininess: '40', specular: 'blinn',
  // The server says which mesh its views start on: a model it was given.
  components: 'ambient,diffuse,specular,emission', mesh: document.documentElement.dataset.mesh || 'uv-sphere',
  slices: '12', stacks: '8',
  subdivisions: '3', local: '0', twosided: '0', size: '512', overlay: 'none',
  // The profile's row; empty: the highlight's row, found in each frame.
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
// A pointer is held on a slider or a panel: frames are previews.
let held = false;
// The last frame shown was a preview (a full one is owed).
let shownPreview = false;
// The last frame's light projection (LightMarkerJson) and sizes.
let camera = null;
let lastFrame = null;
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

// The row shown: the chosen one, or the highlight's of the last full frame.
let highlightRow = null;
function profileRow() {
  if (state.row !== '') return +state.row;
  return highlightRow === null ? Math.floor(+state.size / 2) : highlightRow;
}

// Which controls apply to the state, in one place: a control whose rule
// fails is disabled (and greyed with its label).
const APPLIES = {
  dist: (s) => s.light !== 'directional',
  cutoff: (s) => s.light === 'spot',
  exponent: (s) => s.light === 'spot',
  slices: (s) => s.mesh === 'uv-sphere',
  stacks: (s) => s.mesh === 'uv-sphere',
  subdivisions: (s) => s.mesh === 'icosphere',
  shininess: (s) => s.components.split(',').includes('specular'),
  specular: (s) => s.components.split(',').includes('specular'),
};
window.shadelabApplies = APPLIES;

function applyRules() {
  for (const [id, rule] of Object.entries(APPLIES)) {
    const on = rule(state);
    $(id).disabled = !on;
    $(id).closest('label').classList.toggle('off', !on);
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
  $('row').max = String(+state.size - 1);
  $('row').value = String(profileRow());
  $('onhighlight').checked = state.row === '';
  fillPairSelects();
  applyRules();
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
  // The server's pair without one is the first model against the last.
  const models = state.models.split(',');
  const implied = { pair: models[0] + ',' + models[models.length - 1] };
  for (const k of KEYS) if (state[k] !== (k in implied ? implied[k] : DEFAULTS[k])) q.set(k, state[k]);
  return q.toString();
}

function changed(event) {
  const id = event && event.target ? event.target.id : '';
  if (id === 'row') state.row = $('row').value;
  if (id === 'onhighlight') state.row = $('onhighlight').checked ? '' : String(profileRow());
  if (id === 'lod') return;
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
  const preview = held && $('lod').checked;
  try {
    const q = query() + (preview ? (query() ? '&' : '') + 'preview=1' : '');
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
        decode: decodedAt - parsed, update: shown - decodedAt, paint: started + ms - shown,
        preview: body.preview });
      $('status').textContent = statusLine(body, ms);
      $('error').textContent = '';
    } else if (response.status !== 409) {
      $('error').textContent = 'The server refused the view: ' + body;
    }
  } catch (e) {
    $('error').textContent = 'No answer from the server: ' + e;
  }
  inFlight = false;
  if (pending || (shownPreview && !held)) request();
}

// A drag starts on a slider or a panel: frames become previews until the
// pointer is let go, then the full frame is asked for.
function hold() { held = true; }
function release() {
  if (!held) return;
  held = false;
  if (shownPreview || inFlight) { changedAt = performance.now(); request(); }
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
  const side = frame.panels[0].pixels ? frame.panels[0].pixels.width : +state.size;
  return page + server + ', ' + frame.panels.length + ' panels of ' + frame.triangles + ' triangles at ' +
    side + 'x' + side + (frame.preview ? ' (preview while dragging)' : '');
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
    const light = document.createElement('div');
    light.className = 'light';
    light.hidden = true;
    const note = document.createElement('div');
    note.className = 'light-note';
    frameBox.append(canvas, marker, light, note);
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
  // A preview's row is in its own, smaller pixels.
  const height = frame.panels[0].pixels ? frame.panels[0].pixels.height : +state.size;
  panels.querySelectorAll('.marker').forEach((m) => {
    m.style.top = (100 * (frame.profile.row + 0.5) / height) + '%';
  });
  shownPreview = frame.preview;
  if (!frame.preview) {
    highlightRow = frame.profile.row;
    if (state.row === '') { $('row').value = String(highlightRow); showOutputs(); }
  }
  camera = frame.light;
  // A preview's map has the full frame's colour bar on a smaller map, so
  // another shape: the layout keeps the full frame's (and the canvas
  // fits the preview into it), so nothing jumps while dragging.
  if (!frame.preview || !lastFrame) {
    const d = frame.difference_pixels;
    lastFrame = { diffAspect: d ? d.width / d.height : 1.15 };
  }
  placeLights();
  window.shadelabProfile = frame.profile;
  drawProfile(frame.profile);
  // Short enough for the map's width at 1280x720.
  $('pair').textContent = frame.test + ' against ' + frame.reference + ' (log)';
  $('pair').title = 'difference of ' + frame.test + ' against ' + frame.reference + ', log scale';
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
  layout();
}

// The light's position on a panel, as fractions of its width and height,
// through the projection the render uses (the frame's light.matrix): a
// point or spot light at its position, a directional one on the scene's
// bounding sphere towards it. null when it is behind the eye.
function lightDirection() {
  const az = +state.az * Math.PI / 180;
  const el = +state.el * Math.PI / 180;
  return [Math.sin(az) * Math.cos(el), Math.sin(el), Math.cos(az) * Math.cos(el)];
}
function lightRadius() { return state.light === 'directional' ? camera.radius : +state.dist; }
function transform(m, [x, y, z, w]) {
  return [0, 1, 2, 3].map((r) => m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r] * w);
}
function lightOnPanel() {
  if (!camera) return null;
  const r = lightRadius();
  const p = lightDirection().map((v) => v * r);
  const clip = transform(camera.matrix, [p[0], p[1], p[2], 1]);
  if (clip[3] <= 1e-6) return null;
  const [fx, fy] = [(clip[0] / clip[3] + 1) / 2, (clip[1] / clip[3] + 1) / 2];
  // A directional light's point on the far side of its sphere.
  const e = camera.eye;
  const facing = p[0] * (e[0] - p[0]) + p[1] * (e[1] - p[1]) + p[2] * (e[2] - p[2]) >= 0;
  return { x: fx, y: fy, behind: state.light === 'directional' && !facing };
}
window.shadelabLightOnPanel = lightOnPanel;

function placeLights() {
  const at = lightOnPanel();
  const inside = at && at.x >= 0 && at.x <= 1 && at.y >= 0 && at.y <= 1;
  // Where the light cannot be drawn, the panel says why.
  const note = inside ? '' : at ? 'the light is outside the view' : 'the light is behind the eye';
  document.querySelectorAll('#panels .light-note').forEach((n) => { n.textContent = note; });
  document.querySelectorAll('#panels .light').forEach((l) => {
    l.hidden = !inside;
    if (!inside) return;
    l.style.left = (100 * at.x) + '%';
    l.style.top = (100 * at.y) + '%';
    l.classList.toggle('behind', at.behind);
  });
}

// A pointer at fractions (fx, fy) of a panel back to a light direction: the
// ray through that pixel (the inverse projection) meets the light's sphere
// (the near side; the far side when the eye is inside it), or passes it,
// and then the sphere's nearest point to the ray is taken.
function pointToDirection(fx, fy) {
  const ndc = [2 * fx - 1, 2 * fy - 1];
  const unproject = (depth) => {
    const p = transform(camera.inverse, [ndc[0], ndc[1], depth, 1]);
    return [p[0] / p[3], p[1] / p[3], p[2] / p[3]];
  };
  const o = unproject(0);
  const far = unproject(1);
  let d = far.map((v, i) => v - o[i]);
  const len = Math.hypot(...d);
  d = d.map((v) => v / len);
  // With the eye inside a point or spot light's sphere the ray meets it
  // only beyond the surface, which would light the far side: the
  // direction is then taken from the scene's sphere, as for a
  // directional light (the light is at its distance that way, behind the
  // eye, and the panel says so).
  const eyeInside = Math.hypot(...camera.eye) < lightRadius();
  const r = eyeInside ? camera.radius : lightRadius();
  const b = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
  const c = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - r * r;
  const disc = b * b - c;
  let t = -b;
  if (disc >= 0) { t = -b - Math.sqrt(disc); if (t < 0) t = -b + Math.sqrt(disc); }
  const p = o.map((v, i) => v + t * d[i]);
  const n = Math.hypot(...p) || 1;
  return [p[0] / n, p[1] / n, p[2] / n];
}

// Sizes the panels, the difference map and the profile to the window, so
// that all of them are in view without scrolling (the controls scroll in
// their own column). Presentation mode puts the difference map beside the
// panels and the profile under them, with larger text.
function layout() {
  const view = $('view');
  const box = view.getBoundingClientRect();
  const font = parseFloat(getComputedStyle(document.body).fontSize);
  const gap = 0.8 * font;
  const caption = 1.5 * 1.05 * font;
  const W = box.width;
  const H = window.innerHeight - box.top - 0.6 * font - ($('error').textContent ? 2 * font : 0);
  const n = Math.max(1, $('panels').children.length || state.models.split(',').length);
  const aspect = lastFrame ? lastFrame.diffAspect : 1.15;
  const metrics = $('metrics').getBoundingClientRect();
  const metricsW = metrics.width || 12 * font;
  const legend = 1.5 * font;
  // The lower row holds at least the metrics table and a readable profile.
  const presenting = document.body.classList.contains('presenting');
  const lowest = Math.max(metrics.height + (presenting ? 0 : 1.6 * font), legend + 8 * font);
  let side;
  let diffH;
  let profileW;
  let profileH;
  const tallest = H - 2 * caption - gap - lowest;
  // Two panels leave room for the difference map beside them when
  // presenting; more take the whole width.
  const beside = presenting && n <= 2;
  view.classList.toggle('beside', beside);
  if (beside) {
    side = Math.min((W - n * gap) / (n + aspect), 0.66 * (H - 2 * caption - gap), tallest);
    diffH = side;
    const lower = H - side - 2 * caption - gap - legend;
    profileW = Math.min(n * side + (n - 1) * gap, W - metricsW - gap);
    profileH = lower;
  } else {
    side = Math.min((W - (n - 1) * gap) / n, 0.55 * (H - 2 * caption - gap), tallest);
    const lower = H - side - 2 * caption - gap;
    // The profile keeps at least half of the row's width.
    diffH = Math.min(lower, 0.5 * (W - metricsW - 2 * gap) / aspect);
    profileW = W - diffH * aspect - metricsW - 2 * gap;
    profileH = lower - legend;
  }
  side = Math.max(64, Math.floor(side));
  document.querySelectorAll('#panels canvas').forEach((c) => {
    c.style.width = side + 'px';
    c.style.height = side + 'px';
  });
  $('diff').style.height = Math.max(40, Math.floor(diffH)) + 'px';
  $('diff').style.width = Math.max(40, Math.floor(diffH * aspect)) + 'px';
  const profile = $('profile');
  const [pw, ph] = [Math.max(160, Math.floor(profileW)), Math.max(100, Math.floor(profileH))];
  if (profile.width !== pw || profile.height !== ph) {
    profile.width = pw;
    profile.height = ph;
    if (window.shadelabProfile) drawProfile(window.shadelabProfile);
  }
}

function present(on) {
  document.body.classList.toggle('presenting', on);
  $('present').textContent = on ? 'leave presentation (Esc)' : 'present (P)';
  layout();
  if (window.shadelabProfile) drawProfile(window.shadelabProfile);
}

// The live profile: luma 0 to 1 along the row, one curve per model (gaps
// where there is no surface) and the analytic sphere where the scene is the
// unit sphere, as `shadelab compare --profile` plots it.
function drawProfile(profile) {
  const canvas = $('profile');
  const ctx = canvas.getContext('2d');
  const [w, h] = [canvas.width, canvas.height];
  // Text as large as the page's (presentation mode enlarges it).
  const px = Math.round(0.86 * parseFloat(getComputedStyle(document.body).fontSize));
  const box = { left: 4 * px, right: w - 14, top: px, bottom: h - 3 * px };
  ctx.clearRect(0, 0, w, h);
  ctx.font = px + 'px system-ui, sans-serif';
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
  ctx.fillText('pixel along row ' + profile.row + ' (luma, 0 to 1)', (box.left + box.right) / 2, box.bottom + 1.6 * px);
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
  // Dragging puts the light under the pointer: the pixel back through the
  // render's projection onto the light's sphere (pointToDirection).
  const move = (e) => {
    if (!camera) return;
    const r = canvas.getBoundingClientRect();
    const [x, y, z] = pointToDirection((e.clientX - r.left) / r.width, (e.clientY - r.top) / r.height);
    $('az').value = Math.round(Math.atan2(x, z) * 180 / Math.PI);
    $('el').value = Math.round(Math.asin(Math.max(-1, Math.min(1, y))) * 180 / Math.PI);
    changed();
    placeLights();
  };
  canvas.addEventListener('pointerdown', (e) => {
    dragging = true;
    hold();
    if (canvas.setPointerCapture && e.pointerId !== undefined) {
      try { canvas.setPointerCapture(e.pointerId); } catch (_) { /* a synthetic event has no pointer */ }
    }
    move(e);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (dragging) { move(e); return; }
    if (!$('follow').checked) return;
    const r = canvas.getBoundingClientRect();
    const size = +state.size;
    const row = Math.max(0, Math.min(size - 1, Math.floor(size * (e.clientY - r.top) / r.height)));
    if (row !== profileRow()) { $('row').value = String(row); state.row = String(row); changed(); }
  });
  canvas.addEventListener('pointerup', () => { dragging = false; release(); });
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
// A slider held down is a drag: previews until it is let go.
$('controls').addEventListener('pointerdown', (e) => { if (e.target.type === 'range') hold(); });
window.addEventListener('pointerup', release);
window.addEventListener('pointercancel', release);
$('controls').addEventListener('change', (e) => { if (e.target.type === 'range') release(); });
$('save').addEventListener('click', save);
$('present').addEventListener('click', () => present(!document.body.classList.contains('presenting')));
document.addEventListener('keydown', (e) => {
  if (e.ctrlKey || e.metaKey || e.altKey || (e.target && e.target.tagName === 'SELECT')) return;
  if (e.key === 'p' || e.key === 'P') present(!document.body.classList.contains('presenting'));
  else if (e.key === 'Escape') present(false);
});
window.addEventListener('resize', layout);
layout();
changedAt = performance.now();
request();
