// The robotd dashboard (docs/dashboard.md). Plain JavaScript, no build step, nothing fetched from
// elsewhere: the camera as JPEG long polls (/api/frame), the daemon's event streams as
// Server-Sent Events (/api/events: stats, nav, detections), snapshots (/api/status, /api/map,
// /api/pose, /api/world) and the two moving commands (/api/goto, /api/cancel) with the token.
'use strict';

const SVG = 'http://www.w3.org/2000/svg';
const $ = (id) => document.getElementById(id);

// What the page knows; also read by the browser test (tests/browser).
const state = {
  framesShown: 0,
  frame: null,            // {sequence, exposure_s, width_px, height_px}
  detections: null,       // the last `detections` event
  detectionsDrawn: 0,     // detections drawn on frames so far
  navEvents: 0,
  goal: null,             // {goal_id, node, state}
  localized: null,        // node name
  current: null,          // node reached last
  next: null,
  path: [],
  map: null,
  world: null,
  poses: {odometry: null, true_pose: null},
  stats: [],              // [{t, fps, p50, p95, p99, misses}]
  usage: [],              // [{t, cpu, memory}]
  streamOpen: false,
};
window.robotdDashboard = state;

// ---------------------------------------------------------------- token
function token() { return localStorage.getItem('robotd.token') || ''; }
function showTokenState() {
  $('token-state').textContent = token() ? 'set' : 'none: goto/cancel off';
}
(function takeTokenFromFragment() {
  // http://127.0.0.1:8080/#token=... : the fragment never reaches the server or its logs.
  const match = location.hash.match(/token=([^&]+)/);
  if (match) {
    localStorage.setItem('robotd.token', decodeURIComponent(match[1]));
    history.replaceState(null, '', location.pathname + location.search);
  }
})();
$('token-form').addEventListener('submit', (e) => {
  e.preventDefault();
  localStorage.setItem('robotd.token', $('token').value.trim());
  $('token').value = '';
  showTokenState();
});
showTokenState();

async function getJson(path) {
  const response = await fetch(path, {cache: 'no-store'});
  const body = await response.json();
  if (!body.ok) throw new Error(body.error ? body.error.message : response.statusText);
  return body.result;
}

async function command(path, args) {
  const response = await fetch(path, {
    method: 'POST',
    headers: {'Content-Type': 'application/json', 'Authorization': 'Bearer ' + token()},
    body: JSON.stringify(args),
  });
  let body = null;
  try { body = await response.json(); } catch (e) { /* no body */ }
  if (!response.ok || !body || !body.ok) {
    const message = body && body.error ? body.error.message : response.status + ' ' + response.statusText;
    throw new Error(message);
  }
  return body.result;
}

function goalMessage(text, isError) {
  const element = $('goal-message');
  element.textContent = text;
  element.className = isError ? 'error' : '';
}

// ---------------------------------------------------------------- camera
const camera = $('camera');
const cameraContext = camera.getContext('2d');

function drawDetections(frame) {
  const event = state.detections;
  const list = $('detections');
  if (!event || !frame) return;
  // Detections belong to the frame they were found in; drawn over later frames only while recent.
  const age = frame.exposure_s - event.exposure_s;
  if (age > 1.5 || age < -1.5) {
    list.replaceChildren();
    return;
  }
  const sx = camera.width / event.width_px, sy = camera.height / event.height_px;
  cameraContext.lineWidth = 2;
  cameraContext.font = '14px system-ui, sans-serif';
  const items = [];
  for (const d of event.detections) {
    const color = d.method === 'vt' ? '#f59e0b' : '#22c55e';
    cameraContext.strokeStyle = color;
    cameraContext.beginPath();
    if (d.outline_px && d.outline_px.length > 2) {
      d.outline_px.forEach(([x, y], i) => (i ? cameraContext.lineTo(x * sx, y * sy) : cameraContext.moveTo(x * sx, y * sy)));
      cameraContext.closePath();
    } else {
      cameraContext.rect(d.box.x_px * sx, d.box.y_px * sy, d.box.width_px * sx, d.box.height_px * sy);
    }
    cameraContext.stroke();
    const label = `${d.object} ${d.method} ${Number(d.score).toFixed(0)}`;
    const x = d.box.x_px * sx, y = Math.max(16, d.box.y_px * sy - 4);
    cameraContext.fillStyle = '#000a';
    cameraContext.fillRect(x, y - 14, cameraContext.measureText(label).width + 6, 17);
    cameraContext.fillStyle = color;
    cameraContext.fillText(label, x + 3, y);
    const item = document.createElement('li');
    item.className = 'detection';
    item.textContent = `${d.object}: ${d.method}, score ${Number(d.score).toFixed(1)}` +
        (d.inliers !== undefined ? `, ${d.inliers} inliers` : '') + ` (frame ${event.frame_sequence})`;
    items.push(item);
    state.detectionsDrawn += 1;
  }
  list.replaceChildren(...items);
}

async function frameLoop() {
  let have = 0;
  for (;;) {
    try {
      const response = await fetch('/api/frame?have=' + have, {cache: 'no-store'});
      if (response.status === 204) continue;  // no new frame within the poll
      if (!response.ok) throw new Error(response.status);
      const frame = {
        sequence: Number(response.headers.get('X-Frame-Sequence')),
        exposure_s: Number(response.headers.get('X-Frame-Exposure-S')),
        width_px: Number(response.headers.get('X-Frame-Width')),
        height_px: Number(response.headers.get('X-Frame-Height')),
      };
      const bitmap = await createImageBitmap(await response.blob());
      if (camera.width !== bitmap.width || camera.height !== bitmap.height) {
        camera.width = bitmap.width;
        camera.height = bitmap.height;
      }
      cameraContext.drawImage(bitmap, 0, 0);
      bitmap.close();
      have = frame.sequence;
      state.frame = frame;
      state.framesShown += 1;
      camera.dataset.frames = String(state.framesShown);
      camera.dataset.sequence = String(frame.sequence);
      drawDetections(frame);
      $('frame-info').textContent = `frame ${frame.sequence}, ${frame.width_px}×${frame.height_px}`;
    } catch (error) {
      $('frame-info').textContent = 'no camera image: ' + error.message;
      await new Promise((r) => setTimeout(r, 1000));
    }
  }
}

// ---------------------------------------------------------------- map
function svg(tag, attributes, parent) {
  const element = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attributes)) element.setAttribute(k, v);
  if (parent) parent.appendChild(element);
  return element;
}

function poseMarker(pose, cls, parent) {
  // A triangle pointing along the heading; y is flipped (the world's y points up).
  const t = (pose.theta_deg * Math.PI) / 180, r = 0.25;
  const points = [[r, 0], [-r * 0.7, r * 0.6], [-r * 0.7, -r * 0.6]].map(([a, b]) => {
    const x = pose.x_m + a * Math.cos(t) - b * Math.sin(t);
    const y = pose.y_m + a * Math.sin(t) + b * Math.cos(t);
    return `${x.toFixed(3)},${(-y).toFixed(3)}`;
  });
  svg('polygon', {points: points.join(' '), class: cls}, parent);
}

function drawMap() {
  const root = $('map');
  root.replaceChildren();
  const nodes = state.map ? state.map.nodes : [];
  const xs = [], ys = [];
  const world = state.world;
  if (world) {
    for (const p of world.panels) { xs.push(p.from[0], p.to[0]); ys.push(-p.from[1], -p.to[1]); }
  }
  for (const n of nodes) { xs.push(n.pose_hint.x_m); ys.push(-n.pose_hint.y_m); }
  if (xs.length) {
    const minX = Math.min(...xs) - 0.5, minY = Math.min(...ys) - 0.5;
    const w = Math.max(...xs) - minX + 0.5, h = Math.max(...ys) - minY + 0.5;
    root.setAttribute('viewBox', `${minX} ${minY} ${Math.max(w, 1)} ${Math.max(h, 1)}`);
  }
  if (world) {
    for (const p of world.panels) {
      svg('line', {x1: p.from[0], y1: -p.from[1], x2: p.to[0], y2: -p.to[1], class: p.obstacle ? 'wall' : 'poster'}, root);
    }
  }
  const byName = new Map(nodes.map((n) => [n.name, n]));
  const onPath = new Set(state.path);
  const pathEdges = new Set();
  for (let i = 1; i < state.path.length; ++i) pathEdges.add([state.path[i - 1], state.path[i]].sort().join('\n'));
  if (state.map) {
    for (const e of state.map.edges) {
      const a = byName.get(e.from), b = byName.get(e.to);
      if (!a || !b) continue;
      const cls = 'edge' + (e.traversable ? '' : ' blocked') + (pathEdges.has([e.from, e.to].sort().join('\n')) ? ' path' : '');
      svg('line', {x1: a.pose_hint.x_m, y1: -a.pose_hint.y_m, x2: b.pose_hint.x_m, y2: -b.pose_hint.y_m, class: cls}, root);
    }
  }
  for (const n of nodes) {
    const classes = ['node'];
    if (n.name === state.localized) classes.push('localized');
    if (n.name === state.next) classes.push('next');
    if (onPath.has(n.name)) classes.push('path');
    const g = svg('g', {class: classes.join(' '), 'data-node': n.name}, root);
    const x = n.pose_hint.x_m, y = -n.pose_hint.y_m;
    svg('circle', {cx: x, cy: y, r: 0.18}, g);
    const label = svg('text', {x: x + 0.22, y: y - 0.12}, g);
    label.textContent = n.name;
    svg('image', {href: '/api/thumbnail?node=' + encodeURIComponent(n.name), x: x - 1.5, y: y - 0.95, width: 3, height: 0.75,
                  preserveAspectRatio: 'none'}, g);
    const title = svg('title', {}, g);
    title.textContent = `${n.name}: ${n.features} features; click to go there`;
    g.addEventListener('click', () => startGoto(n.name));
    g.addEventListener('mouseenter', () => { hoveredNode = n.name; showNode(); });
    g.addEventListener('mouseleave', () => { hoveredNode = null; showNode(); });
  }
  showNode();
  if (state.poses.odometry) poseMarker(state.poses.odometry, 'odometry', root);
  if (state.poses.true_pose) poseMarker(state.poses.true_pose, 'truth', root);
  $('map-info').textContent = state.map ? `${nodes.length} nodes, ${state.map.edges.length} edges` +
      (state.localized ? `; localized at ${state.localized}` : '') : 'no map';
}

// The panorama thumbnail of the hovered node, else of the node the robot is localized at.
let hoveredNode = null;
$('map').addEventListener('mouseleave', () => { hoveredNode = null; showNode(); });
function showNode() {
  const name = hoveredNode || state.localized;
  const what = hoveredNode ? 'node' : 'localized at';
  const figure = $('node-preview');
  if (!name) { figure.hidden = true; return; }
  const source = '/api/thumbnail?node=' + encodeURIComponent(name);
  if ($('node-thumbnail').getAttribute('src') !== source) $('node-thumbnail').setAttribute('src', source);
  $('node-caption').textContent = `${what} ${name}: its panorama`;
  figure.hidden = false;
}

async function refreshMap() {
  try {
    state.map = await getJson('/api/map');
    const select = $('goal-node');
    const chosen = select.value;
    select.replaceChildren(new Option('node…', ''), ...state.map.nodes.map((n) => new Option(n.name, n.name)));
    select.value = chosen;
  } catch (error) {
    $('map-info').textContent = 'map: ' + error.message;
  }
  drawMap();
}

async function refreshPoses() {
  try {
    state.poses = await getJson('/api/pose');
    drawMap();
  } catch (error) { /* the next poll tries again */ }
}

// ---------------------------------------------------------------- goals
async function startGoto(node) {
  if (!node) return;
  goalMessage(`goto ${node}…`);
  try {
    const reply = await command('/api/goto', {node});
    state.goal = {goal_id: reply.goal_id, node, state: reply.state};
    $('cancel-button').disabled = false;
    goalMessage(`goal ${reply.goal_id}: goto ${node} ${reply.state}`);
  } catch (error) {
    goalMessage(`goto ${node} refused: ${error.message}`, true);
  }
}

$('goto-button').addEventListener('click', () => startGoto($('goal-node').value));
$('cancel-button').addEventListener('click', async () => {
  if (!state.goal) return;
  try {
    await command('/api/cancel', {goal_id: state.goal.goal_id});
    goalMessage(`goal ${state.goal.goal_id}: cancel requested`);
  } catch (error) {
    goalMessage(`cancel refused: ${error.message}`, true);
  }
});

function describeNav(d) {
  const parts = [`#${d.goal_id} ${d.kind}`, d.state];
  if (d.phase) parts.push(d.phase);
  if (d.phase === 'panorama' && d.shots) parts.push(`shot ${d.shot}/${d.shots}`);
  if (d.phase === 'localized') parts.push(`at ${d.node} (confidence ${Number(d.confidence).toFixed(2)})`);
  if (d.phase === 'homing') parts.push(`→ ${d.next_node} step ${d.step} ${d.action || ''}`);
  if (d.phase === 'approach') parts.push(`→ ${d.next_node}`);
  if (d.phase === 'arrived') parts.push(d.node);
  if (d.phase === 'replan') parts.push(`at ${d.at}, expected ${d.expected}`);
  if (d.error) parts.push(`${d.error.code}: ${d.error.message}`);
  if (d.state === 'succeeded' && d.result && d.result.true_error_m !== undefined) {
    parts.push(`true error ${Number(d.result.true_error_m).toFixed(2)} m`);
  }
  return parts.join(' ');
}

function onNav(d) {
  state.navEvents += 1;
  const item = document.createElement('li');
  item.className = 'nav-event';
  item.textContent = new Date().toLocaleTimeString() + ' ' + describeNav(d);
  const log = $('nav-log');
  log.prepend(item);
  while (log.children.length > 60) log.lastChild.remove();
  if (d.phase === 'localized' && d.node) state.localized = d.node;
  if (d.phase === 'arrived' && d.node) { state.localized = d.node; state.current = d.node; }
  if (d.phase === 'homing') {
    if (d.path) state.path = d.path;
    if (d.next_node) state.next = d.next_node;
    if (d.current_node) state.current = d.current_node;
  }
  if (d.kind === 'goto' && d.state === 'accepted') {
    state.goal = {goal_id: d.goal_id, node: d.node, state: d.state};
    state.path = [];
    state.next = null;
  }
  const finished = ['succeeded', 'failed', 'cancelled'].includes(d.state);
  if (state.goal && state.goal.goal_id === d.goal_id) state.goal.state = d.state;
  if (finished) {
    state.next = null;
    if (d.state === 'succeeded' && d.kind === 'goto') state.localized = d.result ? d.result.node : state.localized;
  }
  const badge = $('goal-state');
  badge.textContent = state.goal ? `goal ${state.goal.goal_id} ${state.goal.node || ''} ${state.goal.state}` : 'no goal';
  badge.className = 'badge ' + (finished ? (d.state === 'succeeded' ? 'ok' : 'off') : 'busy');
  $('cancel-button').disabled = finished || !state.goal;
  if (d.kind === 'map.add_node' && finished) refreshMap();
  drawMap();
}

// ---------------------------------------------------------------- health
function plot(id, series, max) {
  const canvas = $(id), c = canvas.getContext('2d');
  c.clearRect(0, 0, canvas.width, canvas.height);
  const values = series.flatMap((s) => s.values).filter((v) => Number.isFinite(v));
  const top = Math.max(max || 0, ...values, 1e-9) * 1.1;
  const colors = ['#2563eb', '#f59e0b', '#dc2626'];
  series.forEach((s, k) => {
    c.strokeStyle = colors[k % colors.length];
    c.beginPath();
    s.values.forEach((v, i) => {
      const x = (i / Math.max(1, s.values.length - 1)) * canvas.width;
      const y = canvas.height - (Number.isFinite(v) ? v / top : 0) * (canvas.height - 2) - 1;
      i ? c.lineTo(x, y) : c.moveTo(x, y);
    });
    c.stroke();
  });
}

let lastStats = null;
function onStats(d) {
  const now = performance.now() / 1000;
  const frames = d.camera ? d.camera.frames : 0;
  const health = d.camera && d.camera.health;
  if (health) {
    // streaming, or stalled / wrong_size / disconnected with the reason (goals fail on those).
    const streaming = health.state === 'streaming';
    $('camera-state').textContent = 'camera ' + health.state;
    $('camera-state').title = streaming ? 'frames arriving' : health.last_error;
    $('camera-state').className = 'badge ' + (streaming ? 'ok' : 'off');
  }
  const misses = d.scheduler ? d.scheduler.deadline_misses : 0;
  const latency = (d.scheduler && d.scheduler.latency_ms) || {};
  if (lastStats) {
    const dt = Math.max(1e-3, now - lastStats.t);
    state.stats.push({t: now, fps: (frames - lastStats.frames) / dt, misses: (misses - lastStats.misses) / dt,
                      p50: latency.p50, p95: latency.p95, p99: latency.p99});
    if (state.stats.length > 120) state.stats.shift();
  }
  lastStats = {t: now, frames, misses};
  const s = state.stats;
  if (!s.length) return;
  const last = s[s.length - 1];
  $('val-fps').textContent = last.fps.toFixed(1);
  $('val-misses').textContent = last.misses.toFixed(2) + ` (total ${misses})`;
  $('val-latency').textContent = [last.p50, last.p95, last.p99].map((v) => (Number.isFinite(v) ? v.toFixed(0) : '-')).join('/');
  plot('plot-fps', [{values: s.map((x) => x.fps)}]);
  plot('plot-latency', [{values: s.map((x) => x.p50)}, {values: s.map((x) => x.p95)}, {values: s.map((x) => x.p99)}]);
  plot('plot-misses', [{values: s.map((x) => x.misses)}], 1);
  if (d.scheduler && d.scheduler.methods) {
    const methods = Object.entries(d.scheduler.methods).map(([m, n]) => `${m} ${n}`).join(', ');
    $('selector-choice').dataset.methods = methods;
  }
}

function cell(row, text, cls) {
  const td = row.insertCell();
  td.textContent = text;
  if (cls) td.className = cls;
}

async function refreshStatus() {
  try {
    const status = await getJson('/api/status');
    $('healthy').textContent = status.healthy ? 'healthy' : 'a loop is stuck';
    $('healthy').className = 'badge ' + (status.healthy ? 'ok' : 'off');
    $('uptime').textContent = `robotd ${status.version}, up ${Math.round(status.uptime_s)} s, recognition ${status.recognition.state}`;
    const devices = $('devices').tBodies[0];
    devices.replaceChildren();
    for (const [name, d] of Object.entries(status.drivers)) {
      const row = devices.insertRow();
      cell(row, name);
      cell(row, d.driver);
      if (d.driver === 'none') { cell(row, '-'); cell(row, ''); continue; }
      cell(row, d.connected ? 'connected' : 'down', d.connected ? 'ok' : 'bad');
      cell(row, d.last_error ? `${d.last_error} (${d.errors} errors, ${d.reconnects} reconnects)` : '');
    }
    const threads = $('threads').tBodies[0];
    threads.replaceChildren();
    for (const [name, t] of Object.entries(status.threads)) {
      const row = threads.insertRow();
      cell(row, name);
      const fresh = t.running && t.seconds_since_progress < 2;
      cell(row, t.running ? (fresh ? 'beating' : 'stalled') : 'stopped', fresh ? 'ok' : 'bad');
      cell(row, t.seconds_since_progress < 1e8 ? t.seconds_since_progress.toFixed(2) + ' s ago' : 'never');
    }
    if (status.process) {
      const now = performance.now() / 1000;
      state.usage.push({t: now, cpu: status.process.cpu_percent, memory: status.process.resident_mb});
      if (state.usage.length > 120) state.usage.shift();
      const u = state.usage;
      const cpu = u[u.length - 1].cpu;
      $('val-cpu').textContent = Number.isFinite(cpu) ? cpu.toFixed(0) : '-';
      $('val-memory').textContent = status.process.resident_mb.toFixed(0);
      plot('plot-cpu', [{values: u.map((x) => x.cpu)}], 100);
      plot('plot-memory', [{values: u.map((x) => x.memory)}]);
    }
    if (!status.dashboard.moving_commands) $('token-state').textContent = 'the daemon has no token: read-only';
  } catch (error) {
    $('healthy').textContent = 'no status: ' + error.message;
    $('healthy').className = 'badge off';
  }
}

// ---------------------------------------------------------------- events
function onDetections(d) {
  state.detections = d;
  $('selector-choice').textContent = `${d.method} at scale ${d.scale} (frame ${d.frame_sequence})` +
      ($('selector-choice').dataset.methods ? `; so far ${$('selector-choice').dataset.methods}` : '');
}

function openEvents() {
  const source = new EventSource('/api/events');
  const connection = $('connection');
  source.addEventListener('hello', () => {
    state.streamOpen = true;
    connection.textContent = 'live';
    connection.className = 'badge ok';
  });
  source.addEventListener('stats', (e) => onStats(JSON.parse(e.data)));
  source.addEventListener('nav', (e) => onNav(JSON.parse(e.data)));
  source.addEventListener('detections', (e) => onDetections(JSON.parse(e.data)));
  source.addEventListener('dropped', (e) => {
    connection.textContent = `live (missed ${JSON.parse(e.data).missed})`;
  });
  source.onerror = () => {
    state.streamOpen = false;
    connection.textContent = 'reconnecting';
    connection.className = 'badge off';
  };
}

async function start() {
  openEvents();
  frameLoop();
  try { state.world = await getJson('/api/world'); } catch (error) { state.world = null; }
  await refreshMap();
  refreshStatus();
  refreshPoses();
  setInterval(refreshStatus, 2000);
  setInterval(refreshPoses, 500);
  setInterval(refreshMap, 15000);
}
start();
