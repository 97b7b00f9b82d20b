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

const timings = { start: performance.now() };
let desc, data;
try {
  [desc, data] = await Promise.all([get('api/session'), get('api/frames', true)]);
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
const segmentGroups = [], pickable = [];
for (const seg of desc.model.segments) {
  const s = seg.shape;
  let g;
  if (s.type === 'sphere') g = new THREE.SphereGeometry(s.radius_m, 24, 16);
  else if (s.type === 'box') g = new THREE.BoxGeometry(s.size_m[0], s.size_m[1], s.size_m[2]);
  else {
    g = new THREE.CapsuleGeometry(s.radius_m, s.length_m, 8, 16);  // along y
    if (s.axis === 0) g.rotateZ(-Math.PI / 2);
    if (s.axis === 2) g.rotateX(Math.PI / 2);
  }
  const mesh = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: sideColor(seg.name) }));
  mesh.userData = { kind: 'segment', name: seg.name, mass: seg.mass_kg };
  const group = new THREE.Group();
  group.add(mesh);
  scene.add(group);
  segmentGroups.push(group);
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
  if (plot) plot.setCursor({ left: plot.valToPos(desc.start_s + frame / rate, 'x'), top: 10 });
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
}

// --- Plots --------------------------------------------------------------------------------------
const seriesSelect = document.getElementById('series');
const units = { angle_deg: 'deg', torque_nm: 'N m', power_w: 'W', grf_n: 'N' };
for (const [kind, names] of Object.entries(desc.series)) {
  for (const name of names) {
    const o = document.createElement('option');
    o.value = `${kind}:${name}`;
    o.textContent = `${name} (${units[kind] || kind})`;
    seriesSelect.appendChild(o);
  }
}
const preferred = ['angle_deg:knee_flexion_r', 'angle_deg:hip_flexion_r'].find((k) => [...seriesSelect.options].some((o) => o.value === k));
if (preferred) seriesSelect.value = preferred;
let plot = null, times = null, lastSeries = null, run = desc.run;
async function showSeries() {
  const wanted = seriesSelect.value;
  const [kind, name] = wanted.split(/:(.*)/s);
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
    markerRows.appendChild(tr);
  });
  document.getElementById('fit-status').textContent = `· run ${desc.run}, marker RMS ${(desc.marker_rms_m * 1000).toFixed(1)} mm` +
    (desc.kinetics_current ? '' : ' · torques, powers and forces are the analysis\' (re-run ID for these poses)');
  document.getElementById('refit').disabled = !desc.can_refit;
}
function detachedNow() {
  return [...markerRows.querySelectorAll('tr')].filter((tr) => !tr.querySelector('input').checked).map((tr) => tr.dataset.name);
}
document.getElementById('attach-all').onclick = () => markerRows.querySelectorAll('input').forEach((c) => { c.checked = true; c.closest('tr').className = ''; });
document.getElementById('refit').onclick = async () => {
  const button = document.getElementById('refit'), error = document.getElementById('fit-error');
  button.disabled = true;
  error.textContent = '';
  status.textContent = 'fitting…';
  try {
    const q = new URLSearchParams();
    if (token) q.set('token', token);
    const r = await fetch(`api/fit${q.toString() ? '?' + q : ''}`, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify({ detached: detachedNow() }) });
    const text = await r.text();
    if (!r.ok) throw new Error(text);
    const result = JSON.parse(text);
    [desc, data] = await Promise.all([get('api/session'), get('api/frames', true)]);
    data = new Float32Array(data);
    run = desc.run;
    fillMarkers();
    await showSeries();
    setFrame(frame);
    status.textContent = `fit run ${result.run}: marker RMS ${(result.marker_rms_m * 1000).toFixed(1)} mm in ${result.seconds.toFixed(2)} s`;
  } catch (e) {
    error.textContent = e.message;
    status.textContent = 'the fit failed';
  } finally {
    button.disabled = !desc.can_refit;
  }
};
fillMarkers();

// --- Parameters panel: each edit goes through the library's validation ---------------------------
async function fillParams() {
  const rows = document.querySelector('#params tbody');
  rows.textContent = '';
  for (const p of await get('api/params')) {
    if (p.value === null || typeof p.value === 'object') continue;  // vectors and tables are edited in a parameter file
    const tr = document.createElement('tr');
    tr.dataset.key = p.key;
    tr.innerHTML = `<td title="${p.help.replace(/"/g, '&quot;')}">${p.key}</td><td><input value="${p.value}"></td><td>${p.unit}</td><td class="message"></td>`;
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
  if (token) {
    document.getElementById('save-params').href = `api/params.toml?token=${encodeURIComponent(token)}`;
    document.getElementById('save-model').href = `files/subject.toml?token=${encodeURIComponent(token)}`;
  }
}
fillParams();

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
