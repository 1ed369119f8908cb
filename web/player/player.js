// The mib motion player: draws a skeleton from world joint positions with three.js (the global
// THREE, inlined before this script) and plays it in a loop.
//
// Data: the JSON in the element #mib-data, written by src/offline/html_player.cc:
//   title, fps, frames (M), names and parents of the points (joints, then end sites; -1 = root),
//   context (leading context frames), keys [{frame, label}], positions (integers in millimetres,
//   frame-major, then point, then x y z; Y up).
// State for tests and scripts: window.mibPlayer = {frame, frames, playing}, kept up to date.
(function () {
  'use strict';

  const data = JSON.parse(document.getElementById('mib-data').textContent);
  const numFrames = data.frames;
  const numPoints = data.names.length;
  const parents = data.parents;
  const positions = Float32Array.from(data.positions, (mm) => mm / 1000);
  const keyFrames = new Set(data.keys.map((key) => key.frame));
  const last = Math.max(1, numFrames - 1);

  const state = { frame: 0, frames: numFrames, playing: numFrames > 1 };
  window.mibPlayer = state;

  const colour = {
    background: 0xf2f3f5,
    body: 0x2f6fba,
    context: 0x8d939d,
    key: 0xe0762b,
    grid: 0xb4b9c1,
    gridFine: 0xd5d8dd,
  };

  function point(frame, index, out) {
    const at = (frame * numPoints + index) * 3;
    return out.set(positions[at], positions[at + 1], positions[at + 2]);
  }
  const p = new THREE.Vector3();
  const a = new THREE.Vector3();
  const b = new THREE.Vector3();

  // --- Bones: links of rigid length. A link whose length changes is an animated offset (e.g. a
  // fixed reference root above the moving hips), not a bone: it is left out, and so are the points
  // that only such links reach. ---------------------------------------------------------------
  const bones = [];
  const drawn = new Array(numPoints).fill(false);
  for (let j = 0; j < numPoints; ++j) {
    if (parents[j] < 0) continue;
    let shortest = Infinity;
    let longest = 0;
    for (let f = 0; f < numFrames; ++f) {
      const length = point(f, parents[j], a).distanceTo(point(f, j, b));
      shortest = Math.min(shortest, length);
      longest = Math.max(longest, length);
    }
    if (longest - shortest > Math.max(0.02, 0.1 * longest)) continue;
    bones.push([parents[j], j]);
    drawn[parents[j]] = drawn[j] = true;
  }
  const points = [];
  for (let j = 0; j < numPoints; ++j) {
    if (drawn[j] || bones.length === 0) points.push(j);
  }

  // --- Extent of the motion: body height, floor, where the body travels --------------------------
  // The body's centre on the ground: the mean of the drawn points (the camera follows it).
  const centres = new Float32Array(numFrames * 2);
  let minY = Infinity;
  let maxY0 = -Infinity;
  let minY0 = Infinity;
  const travelMin = new THREE.Vector3(Infinity, 0, Infinity);
  const travelMax = new THREE.Vector3(-Infinity, 0, -Infinity);
  for (let f = 0; f < numFrames; ++f) {
    let x = 0;
    let z = 0;
    for (const j of points) {
      point(f, j, p);
      x += p.x;
      z += p.z;
      minY = Math.min(minY, p.y);
      if (f === 0) {
        minY0 = Math.min(minY0, p.y);
        maxY0 = Math.max(maxY0, p.y);
      }
    }
    centres[2 * f] = x / points.length;
    centres[2 * f + 1] = z / points.length;
    travelMin.min(p.set(centres[2 * f], 0, centres[2 * f + 1]));
    travelMax.max(p);
  }
  const height = maxY0 - minY0 > 0.05 ? maxY0 - minY0 : 1.7;
  const floorY = Math.min(0, minY);

  // --- Scene -------------------------------------------------------------------------------------
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setClearColor(colour.background);
  view.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.fog = new THREE.Fog(colour.background, height * 6, height * 18);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8c8f94, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, 6, 4);
  scene.add(sun);

  // A grid of 0.5 m cells (1 m lines darker) over the area the root travels, on the floor.
  const span = Math.max(travelMax.x - travelMin.x, travelMax.z - travelMin.z);
  const gridSize = 2 * Math.ceil((span + 6 * height) / 2);
  const gridCentre = new THREE.Vector3(Math.round((travelMin.x + travelMax.x) / 2), floorY,
                                       Math.round((travelMin.z + travelMax.z) / 2));
  const fine = new THREE.GridHelper(gridSize, gridSize * 2, colour.gridFine, colour.gridFine);
  const coarse = new THREE.GridHelper(gridSize, gridSize, colour.grid, colour.grid);
  fine.position.copy(gridCentre);
  coarse.position.copy(gridCentre).setY(floorY + 0.001);
  scene.add(fine, coarse);

  // --- Skeletons: joints as spheres, bones as cylinders, one instanced mesh each -----------------
  const jointRadius = height * 0.022;
  const boneRadius = height * 0.012;
  const sphere = new THREE.SphereGeometry(1, 12, 8);
  const cylinder = new THREE.CylinderGeometry(1, 1, 1, 8, 1);
  const up = new THREE.Vector3(0, 1, 0);
  const m = new THREE.Matrix4();
  const q = new THREE.Quaternion();
  const mid = new THREE.Vector3();
  const size = new THREE.Vector3();

  class SkeletonView {
    constructor(material, dynamic) {
      this.joints = new THREE.InstancedMesh(sphere, material, Math.max(1, points.length));
      this.joints.count = points.length;
      this.bones = new THREE.InstancedMesh(cylinder, material, Math.max(1, bones.length));
      this.bones.count = bones.length;
      for (const mesh of [this.joints, this.bones]) {
        // The instances move with the motion, far from where a bounding sphere was first taken.
        mesh.frustumCulled = false;
        if (dynamic) mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
        scene.add(mesh);
      }
    }

    show(frame) {
      points.forEach((j, i) => {
        point(frame, j, a);
        m.makeScale(jointRadius, jointRadius, jointRadius).setPosition(a);
        this.joints.setMatrixAt(i, m);
      });
      bones.forEach(([parent, child], i) => {
        point(frame, parent, a);
        point(frame, child, b);
        const length = b.distanceTo(a);
        mid.addVectors(a, b).multiplyScalar(0.5);
        if (length > 1e-6) q.setFromUnitVectors(up, b.sub(a).divideScalar(length));
        else q.identity();
        this.bones.setMatrixAt(i, m.compose(mid, q, size.set(boneRadius, length, boneRadius)));
      });
      this.joints.instanceMatrix.needsUpdate = true;
      this.bones.instanceMatrix.needsUpdate = true;
    }
  }

  // Ghosts: the key poses where they are, translucent.
  const ghostMaterial = new THREE.MeshLambertMaterial({
    color: colour.key, transparent: true, opacity: 0.22, depthWrite: false,
  });
  for (const key of data.keys) new SkeletonView(ghostMaterial, false).show(key.frame);

  const bodyMaterial = new THREE.MeshLambertMaterial({ color: colour.body });
  const body = new SkeletonView(bodyMaterial, true);

  // --- Camera: orbit around the character, following it -----------------------------------------
  const camera = new THREE.PerspectiveCamera(40, 1, 0.05, height * 60);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  const [x0, z0] = [centres[0], centres[1]];
  controls.target.set(x0, floorY + height * 0.5, z0);
  camera.position.set(x0 + height * 1.8, floorY + height * 0.9, z0 + height * 2.2);
  controls.maxPolarAngle = Math.PI * 0.495;
  controls.update();

  function follow(frame) {
    const dx = centres[2 * frame] - controls.target.x;
    const dz = centres[2 * frame + 1] - controls.target.z;
    controls.target.x += dx;
    controls.target.z += dz;
    camera.position.x += dx;
    camera.position.z += dz;
    controls.update();
  }

  // --- Timeline ----------------------------------------------------------------------------------
  const slider = document.getElementById('slider');
  const counter = document.getElementById('counter');
  const button = document.getElementById('play');
  const ticks = document.getElementById('ticks');
  const labels = document.getElementById('labels');
  slider.max = String(numFrames - 1);
  // Where frame f sits along the track (see player.css: the thumb is 14 px wide).
  const along = (f) => `calc(7px + (100% - 14px) * ${f / last})`;

  if (data.context > 0) {
    document.getElementById('context-shade').style.width = along(data.context - 0.5);
  }
  data.keys.forEach((key, k) => {
    const tick = document.createElement('div');
    tick.className = 'tick';
    tick.style.left = along(key.frame);
    tick.title = key.label;
    ticks.appendChild(tick);
    const label = document.createElement('div');
    label.className = k % 2 ? 'label row1' : 'label';
    label.style.left = along(key.frame);
    label.textContent = key.label;
    label.title = `frame ${key.frame}: ${key.label}`;
    label.addEventListener('click', () => {
      setPlaying(false);
      show(key.frame);
    });
    labels.appendChild(label);
  });

  // --- Playback ----------------------------------------------------------------------------------
  let dirty = true;
  function show(frame) {
    state.frame = frame;
    body.show(frame);
    if (keyFrames.has(frame)) bodyMaterial.color.setHex(colour.key);
    else bodyMaterial.color.setHex(frame < data.context ? colour.context : colour.body);
    follow(frame);
    slider.value = String(frame);
    counter.textContent = `frame ${frame} / ${numFrames}`;
    dirty = true;
  }

  function setPlaying(playing) {
    state.playing = playing && numFrames > 1;
    button.textContent = state.playing ? 'Pause' : 'Play';
  }

  function step(delta) {
    setPlaying(false);
    show((state.frame + delta + numFrames) % numFrames);
  }

  button.addEventListener('click', () => {
    setPlaying(!state.playing);
    button.blur();  // so that space does not press it again
  });
  slider.addEventListener('input', () => {
    setPlaying(false);
    show(Number(slider.value));
  });
  slider.addEventListener('change', () => slider.blur());
  window.addEventListener('keydown', (event) => {
    if (event.code === 'Space') setPlaying(!state.playing);
    else if (event.code === 'ArrowLeft') step(-1);
    else if (event.code === 'ArrowRight') step(1);
    else return;
    event.preventDefault();
  });
  controls.addEventListener('change', () => { dirty = true; });

  function resize() {
    const width = Math.max(1, view.clientWidth);
    const h = Math.max(1, view.clientHeight);
    renderer.setSize(width, h);
    camera.aspect = width / h;
    camera.updateProjectionMatrix();
    dirty = true;
  }
  window.addEventListener('resize', resize);
  resize();
  setPlaying(state.playing);
  show(0);

  // Frames advance with the clock at the motion's rate; only changed views are drawn.
  let before = performance.now();
  let pending = 0;
  function tick(now) {
    const seconds = Math.min(0.25, Math.max(0, (now - before) / 1000));
    before = now;
    if (state.playing) {
      pending += seconds * data.fps;
      const steps = Math.floor(pending);
      if (steps > 0) {
        pending -= steps;
        show((state.frame + steps) % numFrames);
      }
    } else {
      pending = 0;
    }
    if (dirty) {
      renderer.render(scene, camera);
      dirty = false;
    }
    requestAnimationFrame(tick);
  }
  requestAnimationFrame(tick);
})();
