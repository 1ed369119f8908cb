// The composition the page edits, and its keys.json form (docs/keys_format.md): what the page
// sends the server to in-between, saves, and loads back.
//
// State (plain data, so that undo can keep copies):
//   keys: the keyframes in time order; keys[0] is the start. Each {id, clip, frame, mirror,
//     frames (the segment that ends at it, in model frames; unused for the start), place (null:
//     stays where it is in its clip, else {x, z, facing, relative}: metres and degrees, world or
//     relative to the start's root), style (null: carry on; a style name; or {name: weight}),
//     extra (fields of a loaded file the page does not edit, written back as they were)}.
//   path: whether the root follows a path; it runs through the start, every key's root and the
//     via points, in time order.
//   via: extra path points {id, key (the id of the key whose segment holds it), u (0..1 along the
//     segment's time), x, z (in the path's frame), extra}.
//   pathRelative: path coordinates relative to the start's root (as loaded), else world.
//   tau: the trajectory control (null: the model's default).
//   extra: top-level fields the page does not edit.
//
// Roots are {x, z, yaw}: a ground position in metres and a facing in degrees (0 = +Z, 90 = +X).

export const DEFAULT_SEGMENT_FRAMES = 30;

export function emptyComposition() {
  return { keys: [], path: false, via: [], pathRelative: false, tau: null, extra: {}, nextId: 1 };
}

export function copy(state) {
  return JSON.parse(JSON.stringify(state));
}

export function newId(state) {
  state.nextId = (state.nextId || 1) + 1;
  return state.nextId;
}

// (x, z) turned by `deg` about the vertical, as a yaw rotation turns +Z toward +X.
export function turn(x, z, deg) {
  const r = (deg * Math.PI) / 180;
  return [x * Math.cos(r) + z * Math.sin(r), -x * Math.sin(r) + z * Math.cos(r)];
}

export function toWorld(x, z, start) {
  const [dx, dz] = turn(x, z, start.yaw);
  return [start.x + dx, start.z + dz];
}

export function fromWorld(x, z, start) {
  return turn(x - start.x, z - start.z, -start.yaw);
}

export function normaliseDegrees(deg) {
  let d = ((deg + 180) % 360 + 360) % 360 - 180;
  if (Math.abs(d) < 1e-9) d = 0;
  return Math.round(d * 100) / 100;
}

// The frame of each key counted from the start (the start is 0).
export function keyFrames(state) {
  const frames = [0];
  for (let k = 1; k < state.keys.length; ++k) frames.push(frames[k - 1] + state.keys[k].frames);
  return frames;
}

// A key's root in the world. `clipRoot(key)` gives the root its pose has in its clip (or null
// when that clip is not loaded yet).
export function keyRoot(state, index, clipRoot) {
  const key = state.keys[index];
  if (index > 0 && key.place) {
    if (!key.place.relative) return { x: key.place.x, z: key.place.z, yaw: key.place.facing };
    const start = keyRoot(state, 0, clipRoot);
    if (!start) return null;
    const [x, z] = toWorld(key.place.x, key.place.z, start);
    return { x, z, yaw: start.yaw + key.place.facing };
  }
  return key.clip ? clipRoot(key) : null;
}

// A place of key `index` that puts its root at world `root`, in the frame it had (world unless it
// was relative).
export function placeAt(state, index, root, clipRoot) {
  const key = state.keys[index];
  const relative = Boolean(key.place && key.place.relative);
  if (!relative) return { x: root.x, z: root.z, facing: normaliseDegrees(root.yaw), relative };
  const start = keyRoot(state, 0, clipRoot);
  const [x, z] = fromWorld(root.x, root.z, start);
  return { x, z, facing: normaliseDegrees(root.yaw - start.yaw), relative };
}

// World position of a via point.
export function viaWorld(state, via, clipRoot) {
  if (!state.pathRelative) return [via.x, via.z];
  const start = keyRoot(state, 0, clipRoot);
  return start ? toWorld(via.x, via.z, start) : null;
}

export function viaFromWorld(state, x, z, clipRoot) {
  if (!state.pathRelative) return [x, z];
  return fromWorld(x, z, keyRoot(state, 0, clipRoot));
}

// Time in seconds of a via point, or null when its key is the start or gone.
export function viaTime(state, via, fps) {
  const k = state.keys.findIndex((key) => key.id === via.key);
  if (k < 1) return null;
  const frames = keyFrames(state);
  return (frames[k - 1] + via.u * (frames[k] - frames[k - 1])) / fps;
}

const round = (value, step) => Math.round(value / step) * step;
const metres = (value) => Number(round(value, 1e-4).toFixed(4));

function poseFields(key) {
  const out = { ...key.extra };
  if (key.clip !== null) {
    out.clip = key.clip;
    out.frame = key.frame;
  }
  if (key.mirror) out.mirror = true;
  return out;
}

// The keys.json document of `state` at `fps`. Throws an Error with a message for the page when a
// key root the path needs is not known yet.
export function toKeysFile(state, fps, clipRoot) {
  const frames = keyFrames(state);
  const doc = { ...state.extra };
  doc.start = poseFields(state.keys[0]);
  doc.keys = state.keys.slice(1).map((key, i) => {
    const out = poseFields(key);
    out.time = Number((frames[i + 1] / fps).toFixed(6));
    if (key.place) {
      out.place = {
        position: [metres(key.place.x), metres(key.place.z)],
        facing: Number(key.place.facing.toFixed(2)),
      };
      if (key.place.relative) out.place.relative = true;
    }
    if (key.style !== null && key.style !== undefined) out.style = key.style;
    return out;
  });
  if (state.path && state.keys.length > 1) {
    const start = keyRoot(state, 0, clipRoot);
    const points = [];
    for (let k = 0; k < state.keys.length; ++k) {
      const key = state.keys[k];
      let position;
      if (state.pathRelative && k === 0) {
        position = [0, 0];
      } else if (k > 0 && key.place && key.place.relative === state.pathRelative) {
        position = [key.place.x, key.place.z];  // already in the path's frame: exact
      } else {
        const root = keyRoot(state, k, clipRoot);
        if (!root || !start) throw new Error('the clips of the keyframes are still loading');
        position = state.pathRelative ? fromWorld(root.x, root.z, start) : [root.x, root.z];
      }
      points.push({ time: frames[k] / fps, position });
    }
    for (const via of state.via) {
      const time = viaTime(state, via, fps);
      if (time !== null) points.push({ ...via.extra, time, position: [via.x, via.z] });
    }
    points.sort((a, b) => a.time - b.time);
    doc.path = points.map((p) => ({
      ...p, time: Number(p.time.toFixed(6)), position: p.position.map(metres),
    }));
    if (state.pathRelative) doc.path_relative = true;
  }
  if (state.tau !== null) doc.trajectory_control = state.tau;
  return doc;
}

function without(object, names) {
  const out = {};
  for (const [name, value] of Object.entries(object || {})) {
    if (!names.includes(name)) out[name] = value;
  }
  return out;
}

// The state of a keys.json document (checked by the server's /api/keys). Path points at the start
// or a key's time are the path's own (it always runs through the keys); the others become via
// points, and those outside the keys' times are dropped (listed in `dropped`).
export function fromKeysFile(doc, fps) {
  const state = emptyComposition();
  state.extra = without(doc, ['start', 'keys', 'path', 'path_relative', 'trajectory_control']);
  const pose = (spec) => ({
    id: newId(state),
    clip: typeof spec.clip === 'string' ? spec.clip : null,
    frame: spec.frame || 0,
    mirror: Boolean(spec.mirror),
    frames: DEFAULT_SEGMENT_FRAMES,
    place: null,
    style: null,
    extra: without(spec, ['clip', 'frame', 'mirror', 'time', 'place', 'style']),
  });
  state.keys.push(pose(doc.start));
  let previous = 0;
  const times = [0];
  for (const spec of doc.keys) {
    const key = pose(spec);
    const at = Math.round(spec.time * fps);
    key.frames = Math.max(1, at - previous);
    previous += key.frames;
    times.push(spec.time);
    if (spec.place) {
      key.place = {
        x: spec.place.position[0],
        z: spec.place.position[1],
        facing: spec.place.facing || 0,
        relative: Boolean(spec.place.relative),
      };
    }
    if (spec.style !== undefined) key.style = spec.style;
    state.keys.push(key);
  }
  state.pathRelative = Boolean(doc.path_relative);
  state.tau = typeof doc.trajectory_control === 'number' ? doc.trajectory_control : null;
  const dropped = [];
  if (Array.isArray(doc.path)) {
    state.path = true;
    const near = (a, b) => Math.abs(a - b) * fps < 0.5;
    for (const point of doc.path) {
      if (times.some((t) => near(t, point.time))) continue;
      const k = times.findIndex((t) => t > point.time);
      if (k < 1) {
        dropped.push(point.time);
        continue;
      }
      state.via.push({
        id: newId(state),
        key: state.keys[k].id,
        u: (point.time - times[k - 1]) / (times[k] - times[k - 1]),
        x: point.position[0],
        z: point.position[1],
        extra: without(point, ['time', 'position']),
      });
    }
  }
  return { state, dropped };
}

// Undo and redo over copies of the state.
export class History {
  constructor(limit = 200) {
    this.limit = limit;
    this.done = [];
    this.undone = [];
  }

  // Records `before` (the state before an edit).
  push(before) {
    this.done.push(copy(before));
    if (this.done.length > this.limit) this.done.shift();
    this.undone = [];
  }

  undo(current) {
    if (this.done.length === 0) return null;
    this.undone.push(copy(current));
    return this.done.pop();
  }

  redo(current) {
    if (this.undone.length === 0) return null;
    this.done.push(copy(current));
    return this.undone.pop();
  }
}
