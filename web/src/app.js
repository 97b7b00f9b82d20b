// hdm view's front end: the analysis served by `hdm view` (docs/view.md) as a three.js scene and uPlot
// plots, synced to one time cursor. Every number shown comes from the server's /api/session and
// /api/frames, which the library computes; nothing is recomputed here but screen geometry.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/OrbitControls.js';
import uPlot from './uPlot.esm.js';

const token = new URLSearchParams(location.search).get('token');
const status = document.getElementById('status');

async function get(path, binary, params = {}) {
  const q = new URLSearchParams(params);
  if (token) q.set('token', token);
  const r = await fetch(q.toString() ? `${path}?${q}` : path);
  if (!r.ok) throw new Error(`${path}: HTTP ${r.status}: ${await r.text()}`);
  return binary ? r.arrayBuffer() : r.json();
}

// A change sent to the server: {ok, status, text}. A refused change's text is the library's message.
async function post(path, body) {
  const q = new URLSearchParams();
  if (token) q.set('token', token);
  const r = await fetch(q.toString() ? `${path}?${q}` : path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  return { ok: r.ok, status: r.status, text: await r.text() };
}

const timings = { start: performance.now() };
let desc, data;
try {
  [desc, data] = await (window.hdmFetched || Promise.all([get('api/session'), get('api/frames', true)]));
} catch (e) {
  status.textContent = e.message;
  status.className = 'error';
  throw e;
}
timings.fetched = performance.now();
data = new Float32Array(data);
const L = desc.layout;
const F = L.floats_per_frame;
const nSeg = L.segments, nModel = L.model_markers, nMeasured = L.measured_markers, nFeet = L.feet;
const offModel = 7 * nSeg, offMeasured = offModel + 3 * nModel, offFeet = offMeasured + 3 * nMeasured;
const frames = desc.frames, rate = desc.rate_hz;
const weight = desc.model.mass_kg * 9.81;
document.getElementById('title').textContent = `${desc.trial || desc.results_dir} · ${frames} frames at ${rate.toFixed(0)} Hz · ${desc.model.name}, ${desc.model.mass_kg.toFixed(1)} kg`;

// --- Scene --------------------------------------------------------------------------------------
const host = document.getElementById('scene');
// No multisampling and one pixel per CSS pixel at most 2x: the software renderers of servers and CI
// draw the scene several times faster so.
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
host.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xeef1f4);
const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
camera.up.set(0, 0, 1);  // the world is z up
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(3, -4, 6);
scene.add(sun);
{
  // The floor: a 0.5 m grid under the whole walk.
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  for (let k = 0; k < frames; ++k) {
    x0 = Math.min(x0, data[k * F]); x1 = Math.max(x1, data[k * F]);
    y0 = Math.min(y0, data[k * F + 1]); y1 = Math.max(y1, data[k * F + 1]);
  }
  const size = 2 * Math.ceil((Math.max(x1 - x0, y1 - y0) + 4) / 2);
  const grid = new THREE.GridHelper(size, 2 * size, 0x8899aa, 0xc5ccd3);
  grid.rotation.x = Math.PI / 2;  // into the floor's x-y plane
  grid.position.set(Math.round((x0 + x1) / 2), Math.round((y0 + y1) / 2), 0);
  scene.add(grid);
}

function sideColor(name) {
  if (name.endsWith('_r')) return 0xd9825b;
  if (name.endsWith('_l')) return 0x6bb38e;
  return 0xb9b3a8;
}
function segmentGeometry(s) {
  let g;
  if (s.type === 'sphere') g = new THREE.SphereGeometry(s.radius_m, 24, 16);
  else if (s.type === 'box') g = new THREE.BoxGeometry(s.size_m[0], s.size_m[1], s.size_m[2]);
  else {
    g = new THREE.CapsuleGeometry(s.radius_m, s.length_m, 8, 16);  // along y
    if (s.axis === 0) g.rotateZ(-Math.PI / 2);
    if (s.axis === 2) g.rotateX(Math.PI / 2);
  }
  return g;
}
const segmentGroups = [], segmentMeshes = [], pickable = [];
for (const seg of desc.model.segments) {
  const mesh = new THREE.Mesh(segmentGeometry(seg.shape), new THREE.MeshLambertMaterial({ color: sideColor(seg.name) }));
  mesh.userData = { kind: 'segment', name: seg.name, mass: seg.mass_kg };
  const group = new THREE.Group();
  group.add(mesh);
  scene.add(group);
  segmentGroups.push(group);
  segmentMeshes.push(mesh);
  pickable.push(mesh);
}
// Markers are drawn over the body (no depth test), as the paper's GUI shows them; a measured marker is
// smaller than a model marker, so that each shows around the other where they meet. One instanced mesh
// per kind keeps it to two draw calls.
function markerSet(names, color, kind, radius) {
  const mesh = new THREE.InstancedMesh(new THREE.SphereGeometry(radius, 10, 6), new THREE.MeshBasicMaterial({ color, depthTest: false }), Math.max(1, names.length));
  mesh.count = names.length;
  mesh.renderOrder = kind === 'model marker' ? 10 : 11;
  mesh.frustumCulled = false;
  mesh.userData = { kind, names };
  scene.add(mesh);
  pickable.push(mesh);
  return { mesh, names, positions: names.map(() => new THREE.Vector3()), seen: names.map(() => true) };
}
const placeMatrix = new THREE.Matrix4(), hidden = new THREE.Matrix4().makeScale(0, 0, 0);
function placeMarkers(set) {
  set.positions.forEach((p, i) => set.mesh.setMatrixAt(i, set.seen[i] ? placeMatrix.makeTranslation(p.x, p.y, p.z) : hidden));
  set.mesh.instanceMatrix.needsUpdate = true;
}
const modelMarkers = markerSet(desc.model.markers.map((m) => m.name), 0x1f4fd1, 'model marker', 0.014);
const measuredMarkers = markerSet(desc.measured_labels, 0xdd3333, 'measured marker', 0.008);
const linkPairs = [];
desc.links.forEach((k, j) => { if (k >= 0) linkPairs.push([j, k]); });
const linkGeometry = new THREE.BufferGeometry();
linkGeometry.setAttribute('position', new THREE.BufferAttribute(new Float32Array(linkPairs.length * 6), 3));
linkGeometry.setAttribute('color', new THREE.BufferAttribute(new Float32Array(linkPairs.length * 6), 3));
{
  const links = new THREE.LineSegments(linkGeometry, new THREE.LineBasicMaterial({ vertexColors: true, depthTest: false }));
  links.renderOrder = 9;
  scene.add(links);
}
const arrows = [];
for (let f = 0; f < nFeet; ++f) {
  const a = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 1, f === 0 ? 0xb03a2e : 0x1e8449, 0.08, 0.05);
  a.traverse((o) => { if (o.material) { o.material.depthTest = false; o.renderOrder = 12; } });
  scene.add(a);
  arrows.push(a);
}

// --- Frames -------------------------------------------------------------------------------------
let frame = 0;
const v = new THREE.Vector3(), w = new THREE.Vector3();
const linkColor = (d) => (d < 0.01 ? [0.1, 0.65, 0.2] : d < 0.03 ? [0.95, 0.65, 0.1] : [0.85, 0.1, 0.1]);
function setFrame(k) {
  frame = Math.max(0, Math.min(frames - 1, Math.round(k)));
  const b = frame * F;
  for (let s = 0; s < nSeg; ++s) {
    const o = b + 7 * s;
    segmentGroups[s].position.set(data[o], data[o + 1], data[o + 2]);
    segmentGroups[s].quaternion.set(data[o + 4], data[o + 5], data[o + 6], data[o + 3]);
  }
  for (let m = 0; m < nModel; ++m) modelMarkers.positions[m].fromArray(data, b + offModel + 3 * m);
  for (let m = 0; m < nMeasured; ++m) {
    const o = b + offMeasured + 3 * m;
    measuredMarkers.seen[m] = Number.isFinite(data[o]);
    if (measuredMarkers.seen[m]) measuredMarkers.positions[m].fromArray(data, o);
  }
  placeMarkers(modelMarkers);
  placeMarkers(measuredMarkers);
  const pos = linkGeometry.attributes.position.array, col = linkGeometry.attributes.color.array;
  linkPairs.forEach(([j, k], i) => {
    v.fromArray(data, b + offMeasured + 3 * j);
    w.fromArray(data, b + offModel + 3 * k);
    const ok = Number.isFinite(v.x);
    const c = ok ? linkColor(v.distanceTo(w)) : [0, 0, 0];
    if (!ok) v.copy(w);
    pos.set([v.x, v.y, v.z, w.x, w.y, w.z], 6 * i);
    col.set([...c, ...c], 6 * i);
  });
  linkGeometry.attributes.position.needsUpdate = true;
  linkGeometry.attributes.color.needsUpdate = true;
  for (let f = 0; f < nFeet; ++f) {
    const o = b + offFeet + 6 * f;
    v.set(data[o], data[o + 1], data[o + 2]);
    const n = v.length();
    arrows[f].visible = n > 20;
    if (n > 20) {
      arrows[f].position.set(data[o + 3], data[o + 4], data[o + 5]);
      arrows[f].setDirection(v.clone().normalize());
      arrows[f].setLength(n / weight, 0.08, 0.05);
    }
  }
  if (follow.checked) {
    const p = segmentGroups[0].position;
    camera.position.add(v.copy(p).sub(controls.target));
    controls.target.copy(p);
    controls.update();
  }
  scrub.value = frame;
  document.getElementById('time').textContent = `frame ${frame + 1} of ${frames} · t = ${(desc.start_s + frame / rate).toFixed(3)} s`;
  if (plot && !plot.gaitCycle) plot.setCursor({ left: plot.valToPos(desc.start_s + frame / rate, 'x'), top: 10 });
  render();
}

// --- Controls -----------------------------------------------------------------------------------
const scrub = document.getElementById('scrub');
const follow = document.getElementById('follow');
const playButton = document.getElementById('play');
scrub.max = frames - 1;
scrub.addEventListener('input', () => setFrame(Number(scrub.value)));
document.getElementById('back').onclick = () => setFrame(frame - 1);
document.getElementById('fwd').onclick = () => setFrame(frame + 1);
let playing = false, last = 0, clock = 0, rendered = 0;
function tick(t) {
  if (!playing) return;
  const speed = Number(document.getElementById('speed').value);
  clock += ((t - last) / 1000) * speed * rate;
  last = t;
  const k = Math.floor(clock);
  setFrame(k % frames);
  requestAnimationFrame(tick);
}
function play(on) {
  playing = on;
  playButton.textContent = on ? '❚❚' : '▶';
  if (on) {
    clock = frame;
    last = performance.now();
    requestAnimationFrame(tick);
  }
}
playButton.onclick = () => play(!playing);
window.addEventListener('keydown', (e) => {
  if (e.target.tagName === 'SELECT') return;
  if (e.key === ' ') { play(!playing); e.preventDefault(); }
  if (e.key === 'ArrowLeft') setFrame(frame - 1);
  if (e.key === 'ArrowRight') setFrame(frame + 1);
});
const raycaster = new THREE.Raycaster();
renderer.domElement.addEventListener('click', (e) => {
  const r = renderer.domElement.getBoundingClientRect();
  raycaster.setFromCamera(new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1), camera);
  const hit = raycaster.intersectObjects(pickable, false)[0];
  if (!hit) return select(null);
  const u = hit.object.userData;
  select(u.names ? { kind: u.kind, name: u.names[hit.instanceId] } : u);
});
function select(info) {
  document.querySelectorAll('#markers tr').forEach((tr) => tr.classList.toggle('selected', !!info && tr.dataset.name === info.name));
  const el = document.getElementById('selection');
  if (!info) { el.textContent = 'click a segment or a marker'; return; }
  el.textContent = info.kind === 'segment' ? `segment ${info.name} (${info.mass.toFixed(2)} kg)` : `${info.kind} ${info.name}`;
  if (info.kind !== 'segment') editMarker(info.name);
}

// --- Plots --------------------------------------------------------------------------------------
const seriesSelect = document.getElementById('series');
const units = { angle_deg: 'deg', torque_nm: 'N m', power_w: 'W', grf_n: 'N', residual_n: 'N', residual_nm: 'N m', marker_error_mm: 'mm' };
const groups = { angle_deg: 'angles', torque_nm: 'torques', power_w: 'powers', grf_n: 'ground forces', residual_n: 'residual forces',
  residual_nm: 'residual moments', marker_error_mm: 'marker errors' };
function fillSeriesList() {
  const keep = seriesSelect.value;
  seriesSelect.textContent = '';
  for (const [kind, names] of Object.entries(desc.series)) {
    const group = document.createElement('optgroup');
    group.label = groups[kind] || kind;
    for (const name of names) {
      const o = document.createElement('option');
      o.value = `${kind}:${name}`;
      o.textContent = `${name} (${units[kind] || kind})`;
      group.appendChild(o);
    }
    seriesSelect.appendChild(group);
  }
  if (desc.gait_cycle.length) {  // the strides' mean and SD from gait_cycle.csv, over % of the stride
    const group = document.createElement('optgroup');
    group.label = 'over the gait cycle (mean ± SD of the strides)';
    for (const q of desc.gait_cycle) {
      const o = document.createElement('option');
      o.value = `gait:${q}`;
      o.textContent = `${q}, gait cycle`;
      group.appendChild(o);
    }
    seriesSelect.appendChild(group);
  }
  if ([...seriesSelect.options].some((o) => o.value === keep)) seriesSelect.value = keep;
}
fillSeriesList();
const preferred = ['angle_deg:knee_flexion_r', 'angle_deg:hip_flexion_r'].find((k) => [...seriesSelect.options].some((o) => o.value === k));
if (preferred) seriesSelect.value = preferred;
let plot = null, times = null, lastSeries = null, run = desc.run;
// A quantity over the gait cycle: each side's mean, with mean ± SD dashed; x is % of the stride.
async function showGaitCycle(quantity) {
  const r = await get('api/gait_cycle', false, { quantity });
  if (seriesSelect.value !== `gait:${quantity}`) return;
  const el = document.getElementById('plot');
  if (plot) plot.destroy();
  const percent = Array.from({ length: 101 }, (_, i) => i);
  const series = [{}], columns = [percent];
  for (const [side, color] of [['right', '#c0704b'], ['left', '#4f9a73']]) {
    const c = r[side];
    if (!c) continue;
    const band = (k) => c.mean.map((m, i) => (m == null || c.sd[i] == null ? null : m + k * c.sd[i]));
    series.push({ label: `${side} mean`, stroke: color, width: 1.5 }, { label: '+SD', stroke: color, dash: [3, 3], width: 1 }, { label: '-SD', stroke: color, dash: [3, 3], width: 1 });
    columns.push(c.mean, band(1), band(-1));
  }
  lastSeries = { values: columns[1] };
  plot = new uPlot({ width: 490, height: 240, scales: { x: { time: false } }, axes: [{ label: '% of the stride' }, { label: r.unit }], series }, columns, el);
  plot.gaitCycle = true;
}
async function showSeries() {
  const wanted = seriesSelect.value;
  const [kind, name] = wanted.split(/:(.*)/s);
  if (kind === 'gait') return showGaitCycle(name);
  const r = await get('api/series', false, { name: wanted });
  if (seriesSelect.value !== wanted) return;
  times = r.time_s;
  const values = r.values;
  lastSeries = r;
  const el = document.getElementById('plot');
  if (plot) plot.destroy();
  const series = [{}, { label: run > 0 ? `${name}, run ${run}` : name, stroke: '#2a6fdb', width: 1.5 }];
  const columns = [times, values];
  if (r.previous) {  // the run before, for comparison
    series.push({ label: `run ${run - 1}`, stroke: '#999', width: 1, dash: [4, 3] });
    columns.push(r.previous);
  }
  plot = new uPlot({
    width: 490, height: 240,
    scales: { x: { time: false } },
    axes: [{ label: 't (s)' }, { label: units[kind] || '' }],
    series,
    cursor: { drag: { x: false, y: false } },
  }, columns, el);
  plot.over.addEventListener('click', (e) => {
    const t = plot.posToVal(e.offsetX, 'x');
    setFrame((t - desc.start_s) * rate);
  });
}
seriesSelect.onchange = () => showSeries().then(() => setFrame(frame));

// --- Markers panel: attach / detach, and fit the poses again on the server -----------------------
const markerRows = document.querySelector('#markers tbody');
function fillMarkers() {
  markerRows.textContent = '';
  desc.model.markers.forEach((m, i) => {
    const tr = document.createElement('tr');
    const rms = desc.per_marker_rms_m[i];
    const attached = !desc.detached.includes(m.name);
    tr.innerHTML = `<td><input type="checkbox" ${attached ? 'checked' : ''}></td><td>${m.name}</td><td>${m.segment}</td><td>${rms == null ? '–' : (rms * 1000).toFixed(1)}</td>`;
    tr.dataset.name = m.name;
    tr.className = attached ? '' : 'detached';
    tr.querySelector('input').onchange = (e) => { tr.className = e.target.checked ? '' : 'detached'; };
    tr.onclick = (e) => { if (e.target.tagName !== 'INPUT') select({ kind: 'model marker', name: m.name }); };
    tr.querySelector('input').disabled = readOnly;
    markerRows.appendChild(tr);
  });
  document.getElementById('fit-status').textContent = `· run ${desc.run}, marker RMS ${(desc.marker_rms_m * 1000).toFixed(1)} mm` +
    (desc.kinetics_current ? '' : ' · torques, powers and forces are the analysis\' (re-run ID for these poses)');
  document.getElementById('refit').disabled = !desc.can_refit || readOnly;
}
function detachedNow() {
  return [...markerRows.querySelectorAll('tr')].filter((tr) => !tr.querySelector('input').checked).map((tr) => tr.dataset.name);
}
document.getElementById('attach-all').onclick = () => markerRows.querySelectorAll('input').forEach((c) => { c.checked = true; c.closest('tr').className = ''; });
// The session again from the server (after a fit, a run or an edit, of this page or another):
// the description, the frames, the segments' shapes, the panels and the plot.
async function reload() {
  [desc, data] = await Promise.all([get('api/session'), get('api/frames', true)]);
  data = new Float32Array(data);
  run = desc.run;
  desc.model.segments.forEach((seg, i) => {
    segmentMeshes[i].geometry.dispose();
    segmentMeshes[i].geometry = segmentGeometry(seg.shape);
    segmentMeshes[i].userData.mass = seg.mass_kg;
  });
  fillSeriesList();
  fillMarkers();
  fillJoints();
  fillSegments();
  if (editing) editMarker(editing);
  await showSeries();
  setFrame(frame);
  await fillCompare();
}
document.getElementById('refit').onclick = async () => {
  const button = document.getElementById('refit'), error = document.getElementById('fit-error');
  button.disabled = true;
  error.textContent = '';
  status.textContent = 'fitting…';
  try {
    const r = await post('api/fit', { detached: detachedNow() });
    if (!r.ok) throw new Error(r.text);
    const result = JSON.parse(r.text);
    await reload();
    status.textContent = `fit run ${result.run}: marker RMS ${(result.marker_rms_m * 1000).toFixed(1)} mm in ${result.seconds.toFixed(2)} s`;
  } catch (e) {
    error.textContent = e.message;
    status.textContent = 'the fit failed';
  } finally {
    button.disabled = !desc.can_refit || readOnly;
  }
};
document.getElementById('detach-all').onclick = () => markerRows.querySelectorAll('input').forEach((c) => { c.checked = false; c.closest('tr').className = 'detached'; });

// --- Marker editor: a marker's segment and offset, and "update anchor" from the current frame -----
let editing = null, offsetTouched = false;
const segmentSelect = document.getElementById('edit-segment');
for (const seg of desc.model.segments) {
  const o = document.createElement('option');
  o.value = o.textContent = seg.name;
  segmentSelect.appendChild(o);
}
const offsetInputs = ['edit-ox', 'edit-oy', 'edit-oz'].map((id) => document.getElementById(id));
offsetInputs.forEach((i) => { i.oninput = () => { offsetTouched = true; }; });
function editMarker(name) {
  const m = desc.model.markers.find((x) => x.name === name);
  const box = document.getElementById('marker-editor');
  if (!m) { box.hidden = true; editing = null; return; }
  editing = name;
  offsetTouched = false;
  box.hidden = false;
  document.getElementById('edit-marker').textContent = name;
  segmentSelect.value = m.segment;
  offsetInputs.forEach((input, i) => { input.value = (m.offset_m[i] * 1000).toFixed(1); });
}
async function modelEdit(body, errorEl) {
  errorEl.textContent = '';
  const r = await post('api/model', body);
  if (!r.ok) { errorEl.textContent = r.text; return false; }
  await reload();
  status.textContent = `model edited (${desc.model_edits} change${desc.model_edits === 1 ? '' : 's'} since the fit; run pose fitting to fit with them)`;
  return true;
}
document.getElementById('edit-apply').onclick = () => {
  const body = { edit: 'marker', marker: editing, segment: segmentSelect.value, frame };
  // A new segment with the offset untouched keeps the marker where it is drawn at this frame.
  if (offsetTouched || segmentSelect.value === desc.model.markers.find((x) => x.name === editing).segment)
    body.offset_m = offsetInputs.map((i) => Number(i.value) / 1000);
  return modelEdit(body, document.getElementById('edit-error'));
};
document.getElementById('anchor-one').onclick = () => modelEdit({ edit: 'anchor', markers: [editing], frame }, document.getElementById('edit-error'));
document.getElementById('anchor-all').onclick = () => modelEdit({ edit: 'anchor', markers: [], frame }, document.getElementById('fit-error'));

// --- Joints and segments panels ------------------------------------------------------------------
function fillJoints() {
  const rows = document.querySelector('#joints tbody');
  rows.textContent = '';
  for (const d of desc.model.dofs) {
    const tr = document.createElement('tr');
    tr.dataset.dof = d.name;
    tr.innerHTML = `<td>${d.name}</td><td><input class="edit lo" value="${+d.lo_deg.toFixed(2)}"></td><td><input class="edit hi" value="${+d.hi_deg.toFixed(2)}"></td><td class="message"></td>`;
    const lo = tr.querySelector('.lo'), hi = tr.querySelector('.hi');
    lo.onchange = hi.onchange = () => modelEdit({ edit: 'dof_range', dof: d.name, lo_deg: Number(lo.value), hi_deg: Number(hi.value) }, tr.querySelector('.message'));
    rows.appendChild(tr);
  }
  applyRole();
}
function fillSegments() {
  const rows = document.querySelector('#segments tbody');
  rows.textContent = '';
  for (const seg of desc.model.segments) {
    if (seg.length_m == null) continue;
    const tr = document.createElement('tr');
    tr.dataset.segment = seg.name;
    tr.innerHTML = `<td>${seg.name}</td><td><input class="edit" value="${seg.length_m.toFixed(4)}"></td><td>${seg.mass_kg.toFixed(2)} kg</td><td class="message"></td>`;
    const input = tr.querySelector('input');
    input.onchange = () => modelEdit({ edit: 'segment_length', segment: seg.name, length_m: Number(input.value) }, tr.querySelector('.message'));
    rows.appendChild(tr);
  }
  applyRole();
}

// --- Runs: a stage again on the server, its progress from the event stream, cancel ----------------
const runStatus = document.getElementById('run-status'), runProgress = document.getElementById('run-progress');
let runGoing = false;
async function startRun(stage) {
  document.getElementById('run-error').textContent = '';
  const r = await post('api/run', { stage, support: document.getElementById('run-support').value });
  if (!r.ok) { document.getElementById('run-error').textContent = r.text; return; }
  runGoing = true;
  applyRole();
}
document.getElementById('run-calibrate').onclick = () => startRun('calibrate');
document.getElementById('run-fit').onclick = () => startRun('fit');
document.getElementById('run-id').onclick = () => startRun('id');
document.getElementById('run-cancel').onclick = () => post('api/cancel', {});
async function onRun(state) {
  runGoing = state.state === 'running';
  runProgress.value = state.total > 0 ? (100 * state.done) / state.total : 0;
  if (state.state === 'running') runStatus.textContent = `· ${state.stage}: ${state.step || 'starting'} ${state.done}/${state.total}`;
  else if (state.state !== 'idle') runStatus.textContent = `· ${state.stage} ${state.state}`;
  if (state.state === 'failed') document.getElementById('run-error').textContent = state.message;
  if (state.state === 'done' || state.state === 'cancelled') { runProgress.value = state.state === 'done' ? 100 : 0; status.textContent = state.message; }
  applyRole();
  if (state.session_run !== desc.run) await reload();
}
{
  const q = token ? `?token=${encodeURIComponent(token)}` : '';
  const events = new EventSource(`api/events${q}`);
  events.addEventListener('run', (e) => onRun(JSON.parse(e.data)));
}
async function fillCompare() {
  const runs = await get('api/runs');
  const shown = runs.slice(-2);
  const rows = [['run', (r) => `${r.run} (${r.stage})`], ['marker RMS (mm)', (r) => (r.marker_rms_m * 1000).toFixed(2)],
    ['mean vertical GRF / weight', (r) => (r.mean_vertical_grf_over_weight ?? NaN).toFixed(3)],
    ['peak vertical GRF / weight', (r) => (r.peak_vertical_grf_over_weight ?? NaN).toFixed(3)],
    ['positive work (J)', (r) => (r.total_positive_work_j ?? NaN).toFixed(1)], ['negative work (J)', (r) => (r.total_negative_work_j ?? NaN).toFixed(1)],
    ['residual force RMS (N)', (r) => (r.residual_force_rms_n ?? NaN).toFixed(1)], ['run time (s)', (r) => r.seconds.toFixed(2)],
    ['torques of these poses', (r) => (r.kinetics_current ? 'yes' : 'no (re-fit only)')]];
  const table = document.getElementById('compare');
  table.innerHTML = shown.length < 2 ? '' : rows.map(([label, f]) => `<tr><th>${label}</th>${shown.map((r) => `<td class="num">${f(r)}</td>`).join('')}</tr>`).join('');
}

// --- Role: one page edits, the others look -------------------------------------------------------
let readOnly = false;
function applyRole() {
  document.getElementById('role').hidden = !readOnly;
  document.querySelectorAll('.edit, #markers input, #params input').forEach((el) => { el.disabled = readOnly || (runGoing && el.id !== 'run-cancel'); });
  document.getElementById('run-cancel').disabled = readOnly || !runGoing;
  document.getElementById('refit').disabled = readOnly || runGoing || !desc.can_refit;
}
async function pollRole() {
  try {
    const state = await get('api/state');
    const was = readOnly;
    readOnly = state.role !== 'owner';
    if (was !== readOnly) applyRole();
    if (state.session_run !== desc.run && state.run.state !== 'running') await reload();
  } catch (e) { /* the server is gone: the status line says so at the next action */ }
}
setInterval(pollRole, 2000);
fillMarkers();

// --- Parameters panel: each edit goes through the library's validation ---------------------------
async function fillParams() {
  const rows = document.querySelector('#params tbody');
  rows.textContent = '';
  for (const p of await get('api/params')) {
    // Numbers, switches, words and vectors (x,y,z, as --set takes them); tables are edited in a parameter file.
    const vector = Array.isArray(p.value) && p.value.length === 3 && p.value.every((x) => typeof x === 'number');
    if (p.value === null || (typeof p.value === 'object' && !vector)) continue;
    const tr = document.createElement('tr');
    tr.dataset.key = p.key;
    tr.innerHTML = `<td title="${p.help.replace(/"/g, '&quot;')}">${p.key}</td><td><input value="${vector ? p.value.join(',') : p.value}"></td><td>${p.unit}</td><td class="message"></td>`;
    const input = tr.querySelector('input'), message = tr.querySelector('.message');
    input.onchange = async () => {
      const q = new URLSearchParams();
      if (token) q.set('token', token);
      const r = await fetch(`api/params${q.toString() ? '?' + q : ''}`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ set: `${p.key}=${input.value}` }) });
      message.textContent = r.ok ? '' : await r.text();
      input.classList.toggle('error', !r.ok);
    };
    rows.appendChild(tr);
  }
  applyRole();
  if (token) {
    document.getElementById('save-params').href = `api/params.toml?token=${encodeURIComponent(token)}`;
    document.getElementById('save-model').href = `api/model.toml?token=${encodeURIComponent(token)}`;
    document.getElementById('download').href = `api/results.tar.gz?token=${encodeURIComponent(token)}`;
  }
}
fillParams();
fillJoints();
fillSegments();
fillCompare();
pollRole();

// --- Layout and start ---------------------------------------------------------------------------
function resize() {
  const wdt = host.clientWidth, hgt = host.clientHeight;
  renderer.setSize(wdt, hgt);
  camera.aspect = wdt / hgt;
  camera.updateProjectionMatrix();
  render();
}
function render() {
  renderer.render(scene, camera);
  ++rendered;
}
controls.addEventListener('change', render);
window.addEventListener('resize', resize);
{
  const p = new THREE.Vector3().fromArray(data, 0);
  controls.target.copy(p);
  camera.position.set(p.x + 3.2, p.y - 3.2, p.z + 1.2);
  controls.update();
}
resize();
setFrame(0);
status.textContent = `marker RMS ${desc.summary && desc.summary.marker_rms_m ? (desc.summary.marker_rms_m * 1000).toFixed(1) + ' mm' : '–'}`;

// What the end-to-end tests read (tests/view/view_e2e.cjs).
timings.ready = performance.now();
showSeries().then(() => { setFrame(frame); window.hdmView.plotReady = true; });
window.hdmView = {
  ready: true,
  timings,
  frames,
  segmentCount: segmentGroups.length,
  frame: () => frame,
  setFrame,
  plotValue: () => seriesSelect.value,
  run: () => run,
  readOnly: () => readOnly,
  modelMarker: (name) => desc.model.markers.find((m) => m.name === name),
  seriesValues: () => (lastSeries ? lastSeries.values.slice() : null),
  plotSeriesCount: () => (plot ? plot.series.length - 1 : 0),
  // A marker's position on the page (CSS pixels), kind 'model' or 'measured'.
  markerOnScreen(name, kind) {
    const set = kind === 'measured' ? measuredMarkers : modelMarkers;
    const i = set.names.indexOf(name);
    if (i < 0) return null;
    const p = set.positions[i].clone().project(camera);
    const r = renderer.domElement.getBoundingClientRect();
    return { x: r.left + ((p.x + 1) / 2) * r.width, y: r.top + ((1 - p.y) / 2) * r.height };
  },
  // Frames drawn per second while playing for `seconds`.
  async measureFps(seconds) {
    follow.checked = true;
    const start = rendered, t0 = performance.now();
    play(true);
    await new Promise((res) => setTimeout(res, seconds * 1000));
    play(false);
    return ((rendered - start) * 1000) / (performance.now() - t0);
  },
};
