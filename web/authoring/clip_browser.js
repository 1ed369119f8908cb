// Clips: the BVH files of the data folders as the server lists them, each clip's motion fetched
// once (ClipStore), and the browser panel that filters the list and scrubs a clip's frames with
// its skeleton drawn, to pick a pose for a keyframe (optionally mirrored).
import { getJson } from './api.js';
import { groundGrid } from './ground.js';

const { Motion, SkeletonView, colour } = window.MibMotion;

// /api/clip answers, kept per clip and mirroring. Frames of a keys file count in the clip file's
// rate; the motion is at the model's, as the server resamples it (ClipFrameCache::frame_of).
export class ClipStore {
  constructor() {
    this.entries = new Map();
  }

  static key(clip, mirror) {
    return `${mirror ? 'mirror' : 'plain'}|${clip}`;
  }

  // A promise of {clip, mirror, fileFrames, fileFps, fps, motion, roots [{x, z, yaw}]}.
  get(clip, mirror) {
    const key = ClipStore.key(clip, mirror);
    if (!this.entries.has(key)) {
      const url = `/api/clip?clip=${encodeURIComponent(clip)}&mirror=${mirror ? 'true' : 'false'}`;
      const entry = { data: null };
      entry.promise = getJson(url).then((answer) => {
        entry.data = {
          clip,
          mirror,
          fileFrames: answer.file_frames,
          fileFps: answer.file_fps,
          fps: answer.fps,
          motion: new Motion(answer.motion),
          roots: answer.roots.map(([x, z, yaw]) => ({ x, z, yaw })),
        };
        return entry.data;
      }, (error) => {
        this.entries.delete(key);  // so that a later try asks again
        throw error;
      });
      this.entries.set(key, entry);
    }
    return this.entries.get(key).promise;
  }

  // The data when already loaded, else null.
  peek(clip, mirror) {
    const entry = this.entries.get(ClipStore.key(clip, mirror));
    return entry ? entry.data : null;
  }

  // The motion frame that file frame `frame` becomes.
  static motionFrame(data, frame) {
    const f = Math.round((frame * data.fps) / data.fileFps);
    return Math.max(0, Math.min(data.motion.numFrames - 1, f));
  }

  // The root a pose {clip, frame, mirror} has in its clip, or null when not loaded.
  root(pose) {
    const data = this.peek(pose.clip, pose.mirror);
    return data ? data.roots[ClipStore.motionFrame(data, pose.frame)] : null;
  }
}

export class ClipBrowser {
  // `elements`: filter, list, preview, slider, frame, mirror, info; `onError(error)`.
  constructor(elements, store, onError) {
    this.elements = elements;
    this.store = store;
    this.onError = onError;
    this.clips = [];
    this.selected = null;  // {clip, frame, mirror, data}
    this.dirty = true;
    this.setUpPreview();
    elements.filter.addEventListener('input', () => this.showList());
    elements.slider.addEventListener('input', () => this.setFrame(Number(elements.slider.value)));
    elements.frame.addEventListener('change', () => this.setFrame(Number(elements.frame.value)));
    elements.mirror.addEventListener('change', () => {
      if (this.selected) this.select(this.selected.clip, this.selected.frame, elements.mirror.checked);
    });
  }

  setUpPreview() {
    const element = this.elements.preview;
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(colour.background);
    element.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8c8f94, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(3, 6, 4);
    this.scene.add(sun);
    this.grid = groundGrid(12, colour.gridFine, colour.grid);
    this.scene.add(this.grid);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 100);
    this.controls = new THREE.OrbitControls(this.camera, this.renderer.domElement);
    this.controls.maxPolarAngle = Math.PI * 0.495;
    this.controls.addEventListener('change', () => { this.dirty = true; });
    this.material = new THREE.MeshLambertMaterial({ color: colour.body });
    this.view = null;
    const resize = () => {
      const width = Math.max(1, element.clientWidth);
      const height = Math.max(1, element.clientHeight);
      this.renderer.setSize(width, height);
      this.camera.aspect = width / height;
      this.camera.updateProjectionMatrix();
      this.dirty = true;
    };
    window.addEventListener('resize', resize);
    resize();
  }

  setClips(clips) {
    this.clips = clips;
    this.showList();
  }

  showList() {
    const filter = this.elements.filter.value.trim().toLowerCase();
    const list = this.elements.list;
    list.textContent = '';
    const shown = this.clips.filter((c) => c.clip.toLowerCase().includes(filter)).slice(0, 2000);
    for (const entry of shown) {
      const item = document.createElement('li');
      item.textContent = entry.clip;
      item.title = entry.clip;
      item.dataset.clip = entry.clip;
      if (this.selected && this.selected.clip === entry.clip) item.className = 'selected';
      item.addEventListener('click', () => this.select(entry.clip, 0, this.elements.mirror.checked));
      list.appendChild(item);
    }
    if (shown.length === 0) {
      const item = document.createElement('li');
      item.className = 'empty';
      item.textContent = this.clips.length === 0 ? 'no .bvh clips in the data folders' : 'no match';
      list.appendChild(item);
    }
  }

  // Shows `clip` at file frame `frame`.
  async select(clip, frame, mirror) {
    this.elements.info.textContent = `loading ${clip}…`;
    let data;
    try {
      data = await this.store.get(clip, mirror);
    } catch (error) {
      this.elements.info.textContent = '';
      this.onError(error);
      return;
    }
    const fresh = !this.selected || this.selected.data !== data;
    this.selected = { clip, frame: 0, mirror, data };
    this.elements.mirror.checked = mirror;
    this.elements.slider.max = String(data.fileFrames - 1);
    this.elements.frame.max = String(data.fileFrames - 1);
    if (fresh) {
      if (this.view) this.view.dispose();
      this.view = new SkeletonView(this.scene, data.motion, this.material);
      const f = ClipStore.motionFrame(data, frame);
      const [x, z] = [data.motion.centres[2 * f], data.motion.centres[2 * f + 1]];
      const h = data.motion.height;
      this.controls.target.set(x, h * 0.5, z);
      this.camera.position.set(x + h * 1.4, h * 0.9, z + h * 1.8);
      this.controls.update();
    }
    for (const item of this.elements.list.children) {
      item.classList.toggle('selected', item.dataset.clip === clip);
    }
    this.setFrame(frame);
  }

  setFrame(frame) {
    const selected = this.selected;
    if (!selected) return;
    const data = selected.data;
    const f = Math.max(0, Math.min(data.fileFrames - 1, Math.round(Number(frame) || 0)));
    selected.frame = f;
    this.elements.slider.value = String(f);
    this.elements.frame.value = String(f);
    this.elements.info.textContent =
        `${selected.clip}${selected.mirror ? ' (mirrored)' : ''}: frame ${f} of ` +
        `0..${data.fileFrames - 1} at ${data.fileFps.toFixed(3).replace(/\.?0+$/, '')} fps`;
    const m = ClipStore.motionFrame(data, f);
    // The camera follows the body along the clip.
    const dx = data.motion.centres[2 * m] - this.controls.target.x;
    const dz = data.motion.centres[2 * m + 1] - this.controls.target.z;
    this.controls.target.x += dx;
    this.controls.target.z += dz;
    this.camera.position.x += dx;
    this.camera.position.z += dz;
    this.controls.update();
    this.grid.position.set(Math.round(this.controls.target.x), 0, Math.round(this.controls.target.z));
    this.view.show(m);
    this.dirty = true;
  }

  // The pose shown: {clip, frame, mirror}, or null before a clip is chosen.
  pose() {
    const s = this.selected;
    return s ? { clip: s.clip, frame: s.frame, mirror: s.mirror } : null;
  }

  render() {
    if (!this.dirty) return;
    this.renderer.render(this.scene, this.camera);
    this.dirty = false;
  }
}
