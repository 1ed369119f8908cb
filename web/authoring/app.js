// The authoring tool's page: wires the clip browser, the composition panel, the 3D stage and the
// timeline to one composition (composition.js), with undo and redo, and asks the server to
// in-between it after every edit (debounced; an answer to an older edit is dropped).
//
// State for tests and scripts: window.mibAuthoring = {ready, keys, generation (answers shown so
// far), generating, frames, frame, playing, error (the message shown, or null)}.
import { download, getJson, postForBlob, postJson } from './api.js';
import { ClipBrowser, ClipStore } from './clip_browser.js';
import * as C from './composition.js';
import { KeyPanel } from './key_panel.js';
import { Stage } from './stage.js';
import { Timeline } from './timeline.js';

const $ = (id) => document.getElementById(id);
const GENERATE_DELAY_MS = 200;

const status = {
  ready: false, keys: 0, generation: 0, generating: false, frames: 0, frame: 0, playing: true,
  error: null,
};
window.mibAuthoring = status;

let fps = 30;
let state = C.emptyComposition();
const history = new C.History();
let selected = null;  // {kind: 'key' | 'via', id}
let mode = 'select';
let fileName = 'keys.json';
const store = new ClipStore();

// --- Messages ------------------------------------------------------------------------------------

function showError(message) {
  $('error-text').textContent = message;
  $('error').hidden = false;
  status.error = message;
}

function clearError() {
  $('error').hidden = true;
  status.error = null;
}

function setStatus(text) {
  $('status').textContent = text;
}

const clipRoot = (key) => (key.clip ? store.root(key) : null);

// --- Edits -----------------------------------------------------------------------------------------

// Applies `edit(state, clipRoot)` as one undoable step, then redraws and in-betweens again.
function change(edit) {
  const before = C.copy(state);
  edit(state, clipRoot);
  history.push(before);
  updated();
}

function updated({ generate = true } = {}) {
  if (selected) {
    const list = selected.kind === 'key' ? state.keys : state.via;
    if (!list.some((item) => item.id === selected.id)) selected = null;
  }
  status.keys = state.keys.length;
  panel.render(state, { fps, selected });
  showComposition();
  $('undo').disabled = history.done.length === 0;
  $('redo').disabled = history.undone.length === 0;
  if (generate) scheduleGenerate();
}

// Selecting a keyframe also shows its pose in the clip browser, to compare or to start from.
function select(kind, id) {
  selected = { kind, id };
  updated({ generate: false });
  const key = kind === 'key' ? state.keys.find((k) => k.id === id) : null;
  if (key && key.clip) browser.select(key.clip, key.frame, key.mirror);
}

// Loads the clips of every keyframe (their poses and roots), then draws again.
function loadClips() {
  const pending = state.keys.filter((key) => key.clip && !store.peek(key.clip, key.mirror));
  return Promise.all(pending.map((key) => store.get(key.clip, key.mirror))).then(() => {
    if (pending.length > 0) showComposition();
  });
}

function showComposition() {
  const markers = [];
  const ghosts = [];
  let missing = false;
  state.keys.forEach((key, i) => {
    const root = C.keyRoot(state, i, clipRoot);
    const data = key.clip ? store.peek(key.clip, key.mirror) : null;
    if (!root || (key.clip && !data)) {
      missing = missing || Boolean(key.clip);
      return;
    }
    const isSelected = selected && selected.kind === 'key' && selected.id === key.id;
    markers.push({ id: key.id, start: i === 0, selected: isSelected, root });
    if (data) {
      const frame = ClipStore.motionFrame(data, key.frame);
      ghosts.push({ id: key.id, start: i === 0, motion: data.motion, frame,
                    from: data.roots[frame], to: root });
    }
  });
  const path = [];
  const via = [];
  if (state.path && state.keys.length > 1) {
    const frames = C.keyFrames(state);
    const points = [];
    state.keys.forEach((key, i) => {
      const root = C.keyRoot(state, i, clipRoot);
      if (root) points.push({ t: frames[i] / fps, x: root.x, z: root.z });
    });
    for (const point of state.via) {
      const t = C.viaTime(state, point, fps);
      const world = C.viaWorld(state, point, clipRoot);
      if (t === null || !world) continue;
      points.push({ t, x: world[0], z: world[1] });
      via.push({ id: point.id, x: world[0], z: world[1],
                 selected: selected && selected.kind === 'via' && selected.id === point.id });
    }
    points.sort((a, b) => a.t - b.t);
    for (const p of points) path.push([p.x, p.z]);
  }
  stage.showComposition({ markers, ghosts, path, via });
  if (missing) loadClips().catch((error) => showError(error.message));
}

// --- In-betweening -------------------------------------------------------------------------------

let timer = null;
let reframe = false;  // frame the next motion (after a load)
let sequence = 0;
let inFlight = null;

function scheduleGenerate() {
  clearTimeout(timer);
  timer = setTimeout(generate, GENERATE_DELAY_MS);
}

function showResult(answer) {
  if (!answer) {
    stage.showResult(null);
    timeline.load(0, fps, [], 0);
    status.frames = 0;
    return;
  }
  const motion = new window.MibMotion.Motion(answer.motion);
  stage.showResult({
    motion,
    contactPoints: answer.contact_points.map((c) => c.point),
    contacts: answer.contacts,
  });
  timeline.load(answer.frames, answer.fps, answer.key_frames, answer.context_frames);
  status.frames = answer.frames;
}

async function generate() {
  const id = ++sequence;
  if (inFlight) inFlight.abort();
  inFlight = null;
  if (state.keys.length < 2) {
    showResult(null);
    status.generating = false;
    setStatus(state.keys.length === 0 ? 'Add a start and a keyframe to in-between.' :
                                        'Add a keyframe after the start to in-between.');
    return;
  }
  status.generating = true;
  setStatus('in-betweening…');
  try {
    await loadClips();  // the path runs through the keys' roots
    if (id !== sequence) return;
    const body = JSON.stringify(C.toKeysFile(state, fps, clipRoot));
    inFlight = new AbortController();
    const began = performance.now();
    const answer = await postJson('/api/generate', body, inFlight.signal);
    if (id !== sequence) return;
    showResult(answer);
    // The first motion of a composition (or of a loaded file) is shown whole.
    if (status.generation === 0 || reframe) frameAll();
    reframe = false;
    status.generation += 1;
    clearError();
    const reach = answer.reach.map((r) => `${r.position_cm.toFixed(1)} cm`).join(', ');
    setStatus(`${answer.frames} frames (${answer.context_frames} context); in-betweened in ` +
              `${answer.ms.in_betweening.toFixed(0)} ms, ${(performance.now() - began).toFixed(0)} ` +
              `ms round trip; reach errors ${reach}`);
  } catch (error) {
    if (error.name === 'AbortError' || id !== sequence) return;
    setStatus('the last edit could not be in-betweened (see the message)');
    showError(error.message);
  } finally {
    if (id === sequence) {
      status.generating = false;
      inFlight = null;
    }
  }
}

// --- Adding keyframes and path points ------------------------------------------------------------

function browserPose() {
  const pose = browser.pose();
  if (!pose) showError('Pick a clip and a frame in the clip browser first.');
  return pose;
}

function newKey(pose, place) {
  return { id: C.newId(state), ...pose, frames: C.DEFAULT_SEGMENT_FRAMES, place, style: null,
           extra: {} };
}

async function setStart() {
  const pose = browserPose();
  if (!pose) return;
  if (state.keys.length === 0) change((s) => { s.keys.push(newKey(pose, null)); });
  else change((s) => Object.assign(s.keys[0], pose));
  const data = await store.get(pose.clip, pose.mirror).catch(() => null);
  if (data && state.keys.length === 1) {
    const root = data.roots[ClipStore.motionFrame(data, pose.frame)];
    stage.lookAt(root.x, root.z);
  }
}

// A key from the browser's pose, placed ahead of the last keyframe along its facing by as far as
// the pose's own clip moves in a segment (at least half a metre), or at `at` (a ground point).
async function addKey(at = null) {
  const pose = browserPose();
  if (!pose) return;
  if (state.keys.length === 0) {
    await setStart();
    return;
  }
  let data;
  try {
    [data] = await Promise.all([store.get(pose.clip, pose.mirror), loadClips()]);
  } catch (error) {
    showError(error.message);
    return;
  }
  const last = C.keyRoot(state, state.keys.length - 1, clipRoot) || { x: 0, z: 0, yaw: 0 };
  let place;
  if (at) {
    const dx = at.x - last.x;
    const dz = at.z - last.z;
    const yaw = Math.hypot(dx, dz) > 0.05 ? (Math.atan2(dx, dz) * 180) / Math.PI : last.yaw;
    place = { x: at.x, z: at.z, facing: C.normaliseDegrees(yaw), relative: false };
  } else {
    const m = ClipStore.motionFrame(data, pose.frame);
    const a = Math.max(0, m - 1);
    const b = Math.min(data.roots.length - 1, m + 1);
    const speed = b > a ? Math.hypot(data.roots[b].x - data.roots[a].x,
                                     data.roots[b].z - data.roots[a].z) * data.fps / (b - a) : 0;
    const distance = Math.max(0.5, (speed * C.DEFAULT_SEGMENT_FRAMES) / fps);
    const r = (last.yaw * Math.PI) / 180;
    place = { x: last.x + distance * Math.sin(r), z: last.z + distance * Math.cos(r),
              facing: C.normaliseDegrees(last.yaw), relative: false };
  }
  change((s) => { s.keys.push(newKey(pose, place)); });
  selected = { kind: 'key', id: state.keys[state.keys.length - 1].id };
  updated({ generate: false });
}

// A via point where the ground was clicked, in the segment whose straight line passes nearest.
function addVia(point) {
  if (state.keys.length < 2) {
    showError('Path points go between keyframes: add a start and a keyframe first.');
    return;
  }
  let best = null;
  for (let k = 1; k < state.keys.length; ++k) {
    const a = C.keyRoot(state, k - 1, clipRoot);
    const b = C.keyRoot(state, k, clipRoot);
    if (!a || !b) continue;
    const [ex, ez] = [b.x - a.x, b.z - a.z];
    const length2 = ex * ex + ez * ez;
    const t = length2 > 1e-9 ? ((point.x - a.x) * ex + (point.z - a.z) * ez) / length2 : 0.5;
    const u = Math.min(0.95, Math.max(0.05, t));
    const d = Math.hypot(point.x - (a.x + u * ex), point.z - (a.z + u * ez));
    if (!best || d < best.d) best = { k, u, d };
  }
  if (!best) return;
  const key = state.keys[best.k].id;
  // Two points at one time would not make a path: nudge apart.
  let u = best.u;
  while (state.via.some((v) => v.key === key && Math.abs(v.u - u) < 1e-3)) u += 2e-3;
  const [x, z] = C.viaFromWorld(state, point.x, point.z, clipRoot);
  change((s) => {
    s.path = true;
    s.via.push({ id: C.newId(s), key, u: Math.min(u, 0.99), x, z, extra: {} });
  });
}

// --- Stage gestures ------------------------------------------------------------------------------

let dragBefore = null;
let warnedStart = false;

function drag(kind, id, point, done) {
  if (!dragBefore) dragBefore = C.copy(state);
  if (point) {
    if (kind === 'via') {
      const via = state.via.find((v) => v.id === id);
      if (via) [via.x, via.z] = C.viaFromWorld(state, point.x, point.z, clipRoot);
    } else {
      const index = state.keys.findIndex((key) => key.id === id);
      const root = index >= 0 ? C.keyRoot(state, index, clipRoot) : null;
      if (index === 0) {
        if (!warnedStart) showError('The start stays where it is in its clip: move the keys.');
        warnedStart = true;
      } else if (root) {
        const target = kind === 'handle' ?
            { x: root.x, z: root.z, yaw: (Math.atan2(point.x - root.x, point.z - root.z) * 180) / Math.PI } :
            { x: point.x, z: point.z, yaw: root.yaw };
        state.keys[index].place = C.placeAt(state, index, target, clipRoot);
      }
    }
  }
  if (done) {
    if (JSON.stringify(dragBefore) !== JSON.stringify(state)) history.push(dragBefore);
    dragBefore = null;
    updated();
  } else {
    updated({ generate: false });
  }
}

function click(point) {
  if (mode === 'add-key' && point) addKey(point);
  else if (mode === 'add-via' && point) addVia(point);
  else if (selected) {
    selected = null;
    updated({ generate: false });
  }
}

// Every keyframe's root and the motion's path on the ground.
function frameAll() {
  const points = [];
  state.keys.forEach((key, i) => {
    const root = C.keyRoot(state, i, clipRoot);
    if (root) points.push([root.x, root.z]);
  });
  const result = stage.result;
  if (result) {
    const { travelMin, travelMax } = result.motion;
    points.push([travelMin.x, travelMin.z], [travelMax.x, travelMax.z]);
  }
  stage.frame(points);
}

function deleteSelected() {
  if (!selected) return;
  const { kind, id } = selected;
  change((s) => {
    if (kind === 'via') {
      s.via = s.via.filter((v) => v.id !== id);
    } else {
      s.keys = s.keys.filter((key) => key.id !== id);
      if (s.keys.length > 0) s.keys[0].place = null;
      s.via = s.via.filter((v) => v.key !== id);
    }
  });
}

function undo() {
  const previous = history.undo(state);
  if (previous) {
    state = previous;
    updated();
  }
}

function redo() {
  const next = history.redo(state);
  if (next) {
    state = next;
    updated();
  }
}

// --- Files ----------------------------------------------------------------------------------------

const stem = () => fileName.replace(/\.json$/i, '') || 'keys';

async function keysFileText() {
  await loadClips();
  return JSON.stringify(C.toKeysFile(state, fps, clipRoot), null, 2) + '\n';
}

async function save() {
  if (state.keys.length < 2) {
    showError('A keys file needs a start and at least one keyframe.');
    return;
  }
  try {
    download(new Blob([await keysFileText()], { type: 'application/json' }), fileName);
  } catch (error) {
    showError(error.message);
  }
}

async function exportMotion(format) {
  if (state.keys.length < 2) {
    showError('Add a start and a keyframe before exporting.');
    return;
  }
  try {
    const body = await keysFileText();
    const blob = await postForBlob(
        `/api/export?format=${format}&name=${encodeURIComponent(stem())}`, body);
    download(blob, `${stem()}.${format}`);
  } catch (error) {
    showError(error.message);
  }
}

async function load(file) {
  try {
    const text = await file.text();
    const answer = await postJson(`/api/keys?name=${encodeURIComponent(file.name)}`, text);
    const { state: loaded, dropped } = C.fromKeysFile(answer.keys_file, fps);
    history.push(state);
    state = loaded;
    selected = null;
    fileName = file.name;
    reframe = true;
    clearError();
    updated();
    if (dropped.length > 0) {
      showError(`${file.name}: path points outside the keys' times were dropped (at ` +
                `${dropped.join(', ')} s): the tool's path runs from the start to the last key.`);
    }
    const data = state.keys[0].clip ? await store.get(state.keys[0].clip, state.keys[0].mirror) : null;
    const root = data && clipRoot(state.keys[0]);
    if (root) stage.lookAt(root.x, root.z);
  } catch (error) {
    showError(error.message);
  }
}

// --- Set-up -----------------------------------------------------------------------------------------

const stage = new Stage($('stage'), { select, drag, click });
const timeline = new Timeline({
  play: $('play'), slider: $('slider'), ticks: $('ticks'), shade: $('context-shade'),
  counter: $('counter'), loop: $('loop'), speed: $('speed'),
}, (frame) => stage.showFrame(frame));
const browser = new ClipBrowser({
  filter: $('clip-filter'), list: $('clip-list'), preview: $('preview'),
  slider: $('preview-slider'), frame: $('preview-frame'), mirror: $('preview-mirror'),
  info: $('preview-info'),
}, store, (error) => showError(error.message));
const panel = new KeyPanel({
  root: $('composition'), keys: $('key-list'), total: $('total'), via: $('via-list'),
  pathOn: $('path-on'), tau: $('tau'), tauValue: $('tau-value'), tauDefault: $('tau-default'),
}, { change, select, error: showError, browserPose });

$('set-start').addEventListener('click', () => setStart());
$('add-key').addEventListener('click', () => addKey());
$('undo').addEventListener('click', undo);
$('redo').addEventListener('click', redo);
$('save').addEventListener('click', save);
$('export-bvh').addEventListener('click', () => exportMotion('bvh'));
$('export-glb').addEventListener('click', () => exportMotion('glb'));
$('load').addEventListener('change', (event) => {
  const [file] = event.target.files;
  event.target.value = '';  // so that loading the same file again fires
  if (file) load(file);
});
$('error-close').addEventListener('click', clearError);
$('frame-all').addEventListener('click', frameAll);
$('follow').addEventListener('change', () => {
  stage.follow = $('follow').checked;
  stage.showFrame(timeline.frame);
});
for (const button of document.querySelectorAll('[data-mode]')) {
  button.addEventListener('click', () => {
    mode = button.dataset.mode;
    for (const b of document.querySelectorAll('[data-mode]')) {
      b.classList.toggle('active', b === button);
    }
  });
}
window.addEventListener('keydown', (event) => {
  // Keys typed into a field keep their meaning there, and so do space and enter on a button.
  const target = event.target.closest ? event.target : document.body;
  const field = target.closest('input, select, textarea');
  const button = target.closest('button');
  const ctrl = event.ctrlKey || event.metaKey;
  if (ctrl && event.code === 'KeyZ' && !field) {
    if (event.shiftKey) redo();
    else undo();
  } else if (ctrl && event.code === 'KeyY' && !field) {
    redo();
  } else if (field || ctrl || (button && (event.code === 'Space' || event.code === 'Enter'))) {
    return;
  } else if (event.code === 'Space') {
    $('play').click();
  } else if (event.code === 'ArrowLeft') {
    timeline.step(-1);
  } else if (event.code === 'ArrowRight') {
    timeline.step(1);
  } else if (event.code === 'Delete' || event.code === 'Backspace') {
    deleteSelected();
  } else if (event.code === 'KeyF') {
    frameAll();
  } else {
    return;
  }
  event.preventDefault();
});

let before = performance.now();
function tick(now) {
  timeline.tick(Math.min(0.25, Math.max(0, (now - before) / 1000)));
  before = now;
  status.frame = timeline.frame;
  status.playing = timeline.playing;
  stage.render();
  browser.render();
  requestAnimationFrame(tick);
}

async function start() {
  try {
    const [info, clips] = await Promise.all([getJson('/api/info'), getJson('/api/clips')]);
    fps = info.model.fps;
    panel.styles = info.model.styles;
    $('model').textContent = `${info.model.name} · ${info.data_folders.join(', ')}`;
    browser.setClips(clips.clips);
    if (clips.truncated) showError(`Only the first ${clips.clips.length} clips are listed.`);
    updated({ generate: false });
    setStatus('Pick a clip frame on the left: "Set as start", then "Add keyframe".');
    status.ready = true;
  } catch (error) {
    showError(error.message);
  }
  requestAnimationFrame(tick);
}

start();
