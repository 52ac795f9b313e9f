// The page of `bigrasp view` and `bigrasp validate --html`: draws the grasp described by the
// JSON in <script id="bigrasp-data"> (written by plugin/view/src/grasp_view.cc) with three.js.
// World frame W: z up, metres. Recorded motion is stored as offsets from the planned poses in
// integer units of data.quantum (m for positions, rad for rotation vectors, N for forces).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { ConvexGeometry } from 'three/examples/jsm/geometries/ConvexGeometry.js';

const kColors = {
  background: 0xf4f4f0,
  object: 0xc89a5a,
  hand: 0x8a9099,
  planned: 0x1040ff,   // planned force arrows (unlit: the page test looks for this colour)
  measured: 0xe000e0,  // measured (Bullet) force arrows
  contact: 0x111111,
  trace: 0xff6a00,
};

const data = JSON.parse(document.getElementById('bigrasp-data').textContent);
const state = { run: 0, sample: 0, exaggerate: 1, playing: false, layers: {} };

// --- Poses -------------------------------------------------------------------------------
// A pose is [x, y, z, qx, qy, qz, qw] (metres, unit quaternion).
function PoseMatrix(pose) {
  const m = new THREE.Matrix4();
  m.compose(new THREE.Vector3(pose[0], pose[1], pose[2]),
            new THREE.Quaternion(pose[3], pose[4], pose[5], pose[6]), new THREE.Vector3(1, 1, 1));
  return m;
}
// The pose X0 moved by the offset d = [dp (quantum m), r (quantum rad)] scaled by k:
// p = p0 + k dp, R = exp(k r) R0.
function OffsetPose(pose0, d, k) {
  const q = data.quantum;
  const p = new THREE.Vector3(pose0[0] + k * q.position_m * d[0], pose0[1] + k * q.position_m * d[1],
                              pose0[2] + k * q.position_m * d[2]);
  const r = new THREE.Vector3(d[3], d[4], d[5]).multiplyScalar(k * q.rotation_rad);
  const angle = r.length();
  const dq = angle > 0 ? new THREE.Quaternion().setFromAxisAngle(r.clone().normalize(), angle)
                       : new THREE.Quaternion();
  const q0 = new THREE.Quaternion(pose0[3], pose0[4], pose0[5], pose0[6]);
  const m = new THREE.Matrix4();
  m.compose(p, dq.multiply(q0), new THREE.Vector3(1, 1, 1));
  return m;
}

// --- Scene -------------------------------------------------------------------------------
const container = document.getElementById('scene');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
renderer.setClearColor(kColors.background);
container.insertBefore(renderer.domElement, container.firstChild);
const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(35, 1, 0.001, 50);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
controls.enableDamping = false;
scene.add(new THREE.HemisphereLight(0xffffff, 0x555555, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.4);
sun.position.set(0.5, -0.8, 1.2);
scene.add(sun);

const layers = {};
function Layer(name, label, visible = true) {
  const group = new THREE.Group();
  group.name = name;
  group.visible = visible;
  scene.add(group);
  layers[name] = { group, label };
  state.layers[name] = visible;
  return group;
}
const handLayer = Layer('hands', 'Hands');
const objectLayer = Layer('object', 'Object');
const contactLayer = Layer('contacts', 'Contacts');
const plannedLayer = Layer('planned', 'Planned forces');
const measuredLayer = Layer('measured', 'Measured forces');
const coneLayer = Layer('cones', 'Friction cones');
const traceLayer = Layer('trace', 'Drift trace');
const gridLayer = Layer('grid', 'Grid', true);

// The object: its own frame O, moved as a whole; contacts live in O so they follow it.
const objectFrame = new THREE.Group();
objectFrame.matrixAutoUpdate = false;
scene.add(objectFrame);
const objectMaterial = new THREE.MeshStandardMaterial({ color: kColors.object, roughness: 0.7 });
let objectMesh;
if (data.object.shape === 'ellipsoid') {
  const a = data.object.semi_axes;
  objectMesh = new THREE.Mesh(new THREE.SphereGeometry(1, 64, 32), objectMaterial);
  objectMesh.scale.set(a[0], a[1], a[2]);
} else {
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(
      data.object.vertices.map((v) => v * data.object.vertex_unit_m), 3));
  g.setIndex(data.object.triangles);
  g.computeVertexNormals();
  objectMesh = new THREE.Mesh(g, objectMaterial);
}
objectLayer.add(objectMesh);

// The hands: one group per drawn link, posed from the plan or the recorded samples.
const handMaterial = new THREE.MeshStandardMaterial({ color: kColors.hand, roughness: 0.5,
                                                      metalness: 0.1 });
function GeometryMesh(geom) {
  let g;
  if (geom.shape === 'sphere') g = new THREE.SphereGeometry(geom.radius, 24, 16);
  else if (geom.shape === 'box') g = new THREE.BoxGeometry(geom.size[0], geom.size[1], geom.size[2]);
  else if (geom.shape === 'cylinder') {
    g = new THREE.CylinderGeometry(geom.radius, geom.radius, geom.length, 24);
    g.rotateX(Math.PI / 2);  // three's cylinder is along y, URDF's along z
  } else if (geom.shape === 'convex') {
    const points = [];
    for (let i = 0; i < geom.vertices.length; i += 3) {
      points.push(new THREE.Vector3(geom.vertices[i], geom.vertices[i + 1], geom.vertices[i + 2]));
    }
    g = new ConvexGeometry(points);
  } else {
    return null;
  }
  const mesh = new THREE.Mesh(g, handMaterial);
  mesh.matrixAutoUpdate = false;
  mesh.matrix.copy(PoseMatrix(geom.X_LG));
  return mesh;
}
const linkGroups = data.hands.map((hand) => hand.links.map((link) => {
  const group = new THREE.Group();
  group.matrixAutoUpdate = false;
  for (const geom of link.geoms) {
    const mesh = GeometryMesh(geom);
    if (mesh) group.add(mesh);
  }
  handLayer.add(group);
  return group;
}));

// Contacts: the point, the planned and measured force arrows (pointing into the object and
// ending at the point: the force the finger applies), the friction cone of the forces the
// finger may apply without slipping (half-angle atan mu about the inward normal), drawn outside
// the object around -n where the finger pushes from, coloured by the plan's utilisation.
function UtilizationColor(u) {
  // 0 green, 0.5 yellow, 1 red, beyond 1 dark red.
  if (!Number.isFinite(u)) return new THREE.Color(0x999999);
  if (u > 1) return new THREE.Color(0x7a0000);
  return new THREE.Color().setHSL((1 - u) / 3, 0.9, 0.45);
}
function ArrowMesh(color, order) {
  // A unit arrow along +y from (0,-1,0) to the origin: tail out, tip at the contact. Drawn over
  // everything (the fingertip that applies the force would hide it), in `order`.
  const material = new THREE.MeshBasicMaterial({ color, depthTest: false, depthWrite: false });
  const group = new THREE.Group();
  const shaft = new THREE.Mesh(new THREE.CylinderGeometry(1, 1, 1, 12), material);
  const head = new THREE.Mesh(new THREE.ConeGeometry(1, 1, 16), material);
  shaft.renderOrder = order;
  head.renderOrder = order;
  group.add(shaft, head);
  group.userData = { shaft, head };
  return group;
}
// Places the arrow for force f (world, N) ending at p (object frame): length |f| * scale.
function SetArrow(arrow, p_O, f_O, scale, radius) {
  const length = f_O.length() * scale;
  arrow.visible = length > 1e-6;
  if (!arrow.visible) return;
  const headLength = Math.min(length * 0.35, radius * 6);
  const { shaft, head } = arrow.userData;
  shaft.scale.set(radius, Math.max(length - headLength, 1e-6), radius);
  shaft.position.set(0, -(length - headLength) / 2 - headLength, 0);
  head.scale.set(radius * 2.5, headLength, radius * 2.5);
  head.position.set(0, -headLength / 2, 0);
  head.rotation.set(0, 0, 0);
  arrow.position.copy(p_O);
  arrow.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), f_O.clone().normalize());
}

const X_WO0 = PoseMatrix(data.X_WO);
const X_OW0 = X_WO0.clone().invert();
const R_OW0 = new THREE.Matrix3().setFromMatrix4(X_OW0);
const objectSize = new THREE.Box3().setFromObject(objectMesh).getSize(new THREE.Vector3()).length();
const arrowRadius = objectSize * 0.008;
const contactViews = data.contacts.map((c) => {
  const p_O = new THREE.Vector3(...c.p_W).applyMatrix4(X_OW0);
  const n_O = new THREE.Vector3(...c.n_W).applyMatrix3(R_OW0).normalize();
  const dot = new THREE.Mesh(new THREE.SphereGeometry(arrowRadius * 1.8, 12, 8),
                             new THREE.MeshBasicMaterial({ color: kColors.contact }));
  dot.position.copy(p_O);
  contactLayer.add(dot);
  const planned = ArrowMesh(kColors.planned, 10);
  plannedLayer.add(planned);
  const measured = ArrowMesh(kColors.measured, 11);
  measuredLayer.add(measured);
  const coneHeight = objectSize * 0.12;
  const coneRadius = coneHeight * data.mu;
  const coneGeometry = new THREE.ConeGeometry(coneRadius, coneHeight, 32, 1, true);
  // Apex at the contact, opening along -n (outwards): three's cone points along +y with its
  // apex at +h/2.
  coneGeometry.translate(0, -coneHeight / 2, 0);
  const coneMaterial = new THREE.MeshBasicMaterial({ transparent: true, opacity: 0.35,
                                                     side: THREE.DoubleSide, depthWrite: false });
  const cone = new THREE.Mesh(coneGeometry, coneMaterial);
  cone.position.copy(p_O);
  cone.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), n_O);
  coneLayer.add(cone);
  return { p_O, n_O, planned, measured, cone, coneMaterial };
});
for (const layer of [contactLayer, plannedLayer, measuredLayer, coneLayer]) {
  scene.remove(layer);
  objectFrame.add(layer);
}
scene.remove(objectLayer);
objectFrame.add(objectLayer);

// Arrow scale: the largest planned force of any run is a quarter of the object's size.
let largestForce = 0;
for (const run of data.runs) {
  for (const f of run.planned_force) largestForce = Math.max(largestForce, Math.hypot(...f));
}
for (const f of data.plan.forces) largestForce = Math.max(largestForce, Math.hypot(...f));
const forceScale = largestForce > 0 ? objectSize * 0.25 / largestForce : 0;

// The drift trace: the object origin's path in the current run (with the motion scale).
const traceGeometry = new THREE.BufferGeometry();
const traceLine = new THREE.Line(traceGeometry, new THREE.LineBasicMaterial({ color: kColors.trace }));
traceLayer.add(traceLine);

// --- Runs --------------------------------------------------------------------------------
function CurrentRun() { return data.runs.length > 0 ? data.runs[state.run] : null; }
function SampleCount() { const r = CurrentRun(); return r ? r.t_ms.length : 0; }
function PlannedForces() { const r = CurrentRun(); return r ? r.planned_force : data.plan.forces; }
function PlannedUtilization() {
  const r = CurrentRun();
  return r ? r.planned_friction_utilization : data.plan.friction_utilization;
}

function ApplySample() {
  const run = CurrentRun();
  const k = state.exaggerate;
  const n = SampleCount();
  const i = Math.min(state.sample, Math.max(0, n - 1));
  // Object.
  const X_WO = n > 0 ? OffsetPose(data.X_WO, run.X_WO[i], k) : X_WO0.clone();
  objectFrame.matrix.copy(X_WO);
  objectFrame.matrixWorldNeedsUpdate = true;
  // Links.
  data.hands.forEach((hand, h) => hand.links.forEach((link, l) => {
    const X_WL = n > 0 ? OffsetPose(link.X_WL, run.links[h][i].slice(6 * l, 6 * l + 6), k)
                       : PoseMatrix(link.X_WL);
    linkGroups[h][l].matrix.copy(X_WL);
    linkGroups[h][l].matrixWorldNeedsUpdate = true;
  }));
  // Forces, in the object frame of this sample.
  const R_OW = new THREE.Matrix3().setFromMatrix4(X_WO.clone().invert());
  const planned = PlannedForces();
  const utilization = PlannedUtilization();
  contactViews.forEach((c, j) => {
    SetArrow(c.planned, c.p_O, new THREE.Vector3(...planned[j]).applyMatrix3(R_OW), forceScale,
             arrowRadius);
    if (n > 0) {
      const f = run.force[i].slice(3 * j, 3 * j + 3).map((v) => v * data.quantum.force_N);
      SetArrow(c.measured, c.p_O, new THREE.Vector3(...f).applyMatrix3(R_OW), forceScale,
               arrowRadius * 0.5);
    } else {
      c.measured.visible = false;
    }
    c.coneMaterial.color = UtilizationColor(utilization[j]);
  });
  // Trace.
  if (n > 0) {
    const points = [];
    for (let s = 0; s <= i; ++s) {
      const X = OffsetPose(data.X_WO, run.X_WO[s], k);
      points.push(new THREE.Vector3().setFromMatrixPosition(X));
    }
    if (points.length === 1) points.push(points[0].clone());
    traceGeometry.setFromPoints(points);
  }
  const t = n > 0 ? run.t_ms[i] / 1000 : 0;
  document.getElementById('clock').textContent = `t = ${t.toFixed(3)} s`;
  document.getElementById('time').value = String(i);
  DrawDrift();
  Render();
}

// Translation (mm) and rotation (deg) of the object from its planned pose, per sample.
function Drift(run) {
  const q = data.quantum;
  return run.X_WO.map((d) => [1e3 * q.position_m * Math.hypot(d[0], d[1], d[2]),
                              (180 / Math.PI) * q.rotation_rad * Math.hypot(d[3], d[4], d[5])]);
}
function DrawDrift() {
  const canvas = document.getElementById('drift');
  const ctx = canvas.getContext('2d');
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const run = CurrentRun();
  if (!run || run.t_ms.length === 0) {
    ctx.fillStyle = '#777';
    ctx.fillText('no recorded hold', 10, 20);
    return;
  }
  const drift = Drift(run);
  const tEnd = Math.max(run.t_ms[run.t_ms.length - 1], 1);
  const w = canvas.width, h = canvas.height, pad = 16;
  for (const [col, color, unit] of [[0, '#ff6a00', 'mm'], [1, '#1b7f9e', 'deg']]) {
    const top = Math.max(...drift.map((d) => d[col]), 1e-12);
    ctx.strokeStyle = color;
    ctx.beginPath();
    drift.forEach((d, s) => {
      const x = pad + (w - 2 * pad) * run.t_ms[s] / tEnd;
      const y = h - pad - (h - 2 * pad) * d[col] / top;
      if (s === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    });
    ctx.stroke();
    ctx.fillStyle = color;
    ctx.fillText(`${col === 0 ? 'translation' : 'rotation'} max ${top.toPrecision(3)} ${unit}`,
                 pad + col * 160, 11);
  }
  const x = pad + (w - 2 * pad) * run.t_ms[Math.min(state.sample, run.t_ms.length - 1)] / tEnd;
  ctx.strokeStyle = '#000';
  ctx.beginPath();
  ctx.moveTo(x, pad);
  ctx.lineTo(x, h - pad);
  ctx.stroke();
  ctx.fillStyle = '#777';
  ctx.fillText(`0 .. ${(tEnd / 1000).toFixed(2)} s`, pad, h - 3);
}

// --- Panel -------------------------------------------------------------------------------
function Verdict(v) {
  const cls = v === 'pass' ? 'pass' : v === 'fail' ? 'fail' : 'none';
  return `<span class="verdict ${cls}">${v || 'not run'}</span>`;
}
function Fmt(x, digits = 4) {
  return typeof x === 'number' && Number.isFinite(x) ? Number(x.toPrecision(digits)).toString()
                                                     : String(x ?? '-');
}
function Table(rows) {
  return `<table>${rows.map((r) => `<tr><td>${r[0]}</td><td>${r[1]}</td></tr>`).join('')}</table>`;
}
function Escape(s) {
  return String(s).replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;',
                                                 '"': '&quot;' }[c]));
}
document.title = data.title;
document.getElementById('title').textContent = data.title;
document.getElementById('subtitle').innerHTML =
    `${Escape(data.source)}<br>overall ${Verdict(data.verdict)}`;
document.getElementById('plan').innerHTML = Table([
  ['GFO status', Escape(data.plan.status)], ['method / cost', Escape(data.plan.method)],
  ['objective', Fmt(data.plan.objective)], ['capacity (x load)', Fmt(data.plan.capacity)],
  ['max friction utilisation', Fmt(Math.max(...data.plan.friction_utilization))],
  ['mu (scene)', Fmt(data.mu)],
]);
const runSelect = document.getElementById('run');
data.runs.forEach((run, i) => {
  const option = document.createElement('option');
  option.value = String(i);
  option.textContent = `${run.name}: ${run.verdict}${run.judged ? '' : ' (not judged)'}`;
  runSelect.appendChild(option);
});
if (data.runs.length === 0) {
  const option = document.createElement('option');
  option.textContent = 'plan only (no hold simulated)';
  runSelect.appendChild(option);
}
function ShowRun() {
  const run = CurrentRun();
  const time = document.getElementById('time');
  time.max = String(Math.max(0, SampleCount() - 1));
  if (!run) {
    document.getElementById('runinfo').innerHTML = '<span class="muted">no hold recorded</span>';
  } else {
    const m = run.metrics;
    document.getElementById('runinfo').innerHTML = Verdict(run.verdict) + Table([
      ['translation max / final (mm)', `${Fmt(m.translation_mm_max)} / ${Fmt(m.translation_mm_final)}`],
      ['rotation max / final (deg)', `${Fmt(m.rotation_deg_max)} / ${Fmt(m.rotation_deg_final)}`],
      ['friction utilisation max', Fmt(m.friction_max_utilization)],
      ['friction violation steps', Fmt(m.friction_violation_steps)],
      ['contacts lost', Fmt(m.contacts_lost)], ['saturation steps', Fmt(m.saturation_steps)],
      ['slip max (mm)', Fmt(m.max_slip_mm)], ['force error max', Fmt(m.force_error_max_rel)],
      ['samples', `${run.t_ms.length} at ${Fmt(data.record_rate_hz)} Hz`],
    ]) + (run.note ? `<div class="muted">${Escape(run.note)}</div>` : '') +
        run.reasons.map((r) => `<div>${Escape(r)}</div>`).join('');
  }
  const planned = PlannedForces();
  const utilization = PlannedUtilization();
  const rows = data.contacts.map((c, j) => {
    const measured = run ? run.contacts[j] : null;
    return `<tr><td>${Escape(c.hand)} ${Escape(c.finger)}</td><td>${Fmt(Math.hypot(...planned[j]), 3)}</td>` +
           `<td><span class="swatch" style="background:#${UtilizationColor(utilization[j]).getHexString()}"></span>${Fmt(utilization[j], 3)}</td>` +
           `<td>${measured ? Fmt(measured.max_utilization, 3) : '-'}</td>` +
           `<td>${measured ? Fmt(measured.force_error_max_rel, 3) : '-'}</td></tr>`;
  });
  document.getElementById('contacts').innerHTML =
      '<table><tr><th>contact</th><th>|f| N</th><th>util. plan</th><th>util. max</th>' +
      `<th>f err</th></tr>${rows.join('')}</table>`;
  state.sample = Math.min(state.sample, Math.max(0, SampleCount() - 1));
  ApplySample();
}
runSelect.addEventListener('change', () => { state.run = Number(runSelect.value); ShowRun(); });
document.getElementById('legend').innerHTML =
    `<span class="swatch" style="background:#${new THREE.Color(kColors.planned).getHexString()}"></span>planned force ` +
    `<span class="swatch" style="background:#${new THREE.Color(kColors.measured).getHexString()}"></span>measured force ` +
    `(1 N = ${Fmt(1e3 * forceScale, 3)} mm); cones: friction utilisation of the plan, ` +
    '<span class="swatch" style="background:#0c0"></span>0 to <span class="swatch" style="background:#d00"></span>1.';

const layerBox = document.getElementById('layers');
for (const [name, layer] of Object.entries(layers)) {
  const label = document.createElement('label');
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = layer.group.visible;
  box.id = `layer-${name}`;
  box.addEventListener('change', () => SetLayer(name, box.checked));
  label.append(box, ` ${layer.label}`);
  layerBox.appendChild(label);
}
function SetLayer(name, visible) {
  layers[name].group.visible = visible;
  state.layers[name] = visible;
  document.getElementById(`layer-${name}`).checked = visible;
  Render();
}

// --- Time --------------------------------------------------------------------------------
const timeInput = document.getElementById('time');
timeInput.addEventListener('input', () => { state.sample = Number(timeInput.value); ApplySample(); });
const playButton = document.getElementById('play');
let playStart = 0, playFrom = 0;
function Play() {
  if (SampleCount() < 2) return;
  state.playing = true;
  playButton.textContent = 'Pause';
  const run = CurrentRun();
  if (state.sample >= SampleCount() - 1) state.sample = 0;
  playFrom = run.t_ms[state.sample];
  playStart = performance.now();
  requestAnimationFrame(Tick);
}
function Pause() { state.playing = false; playButton.textContent = 'Play'; }
function Tick(now) {
  if (!state.playing) return;
  const run = CurrentRun();
  const t = playFrom + (now - playStart);
  let i = state.sample;
  while (i + 1 < run.t_ms.length && run.t_ms[i + 1] <= t) ++i;
  state.sample = i;
  ApplySample();
  if (i >= run.t_ms.length - 1) Pause(); else requestAnimationFrame(Tick);
}
playButton.addEventListener('click', () => (state.playing ? Pause() : Play()));
const exaggerate = document.getElementById('exaggerate');
exaggerate.addEventListener('change', () => { state.exaggerate = Number(exaggerate.value); ApplySample(); });

// --- View --------------------------------------------------------------------------------
function Render() { renderer.render(scene, camera); }
function Resize() {
  const w = container.clientWidth, h = container.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  Render();
}
controls.addEventListener('change', Render);
window.addEventListener('resize', Resize);
objectFrame.matrix.copy(X_WO0);
ShowRun();
scene.updateMatrixWorld(true);
const fit = new THREE.Box3();
// The hands and the object only: arrows and cones (some hidden, at unit size) would not fit.
for (const group of [handLayer, objectMesh]) fit.expandByObject(group);
const center = fit.getCenter(new THREE.Vector3());
const radius = fit.getSize(new THREE.Vector3()).length() / 2;
// The grid: 1 cm cells, 1 m square, under everything.
const grid = new THREE.GridHelper(1, 100, 0xbbbbbb, 0xdddddd);
grid.rotateX(Math.PI / 2);
grid.position.set(center.x, center.y, fit.min.z - 0.005);
gridLayer.add(grid);
controls.target.copy(center);
// From the fingertips' side (the hands reach along -x in the paper grasps), above.
camera.position.copy(center).add(new THREE.Vector3(-0.9, -1.0, 0.75).normalize()
                                     .multiplyScalar(0.8 * radius / Math.sin(THREE.MathUtils.degToRad(17))));
camera.near = radius / 50;
camera.far = radius * 50;
controls.update();
Resize();

// For tests and scripts: the state of the page.
window.bigraspView = {
  runs: () => data.runs.map((r) => r.name),
  setRun(i) { state.run = i; runSelect.value = String(i); ShowRun(); },
  sampleCount: SampleCount,
  setSample(i) { state.sample = i; ApplySample(); },
  setExaggeration(k) { state.exaggerate = k; exaggerate.value = String(k); ApplySample(); },
  setLayer: SetLayer,
  layers: () => ({ ...state.layers }),
  // The drawn object's origin in W (m), with the motion scale applied.
  objectPosition: () => new THREE.Vector3().setFromMatrixPosition(objectFrame.matrix).toArray(),
  // Where a world point lands on the canvas (CSS pixels from its top left).
  project(p_W) {
    const v = new THREE.Vector3(...p_W).project(camera);
    const rect = renderer.domElement.getBoundingClientRect();
    return [(v.x + 1) / 2 * rect.width, (1 - v.y) / 2 * rect.height];
  },
  colors: { ...kColors },
  ready: true,
};
