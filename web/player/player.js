// The mib motion player: draws a skeleton from world joint positions with three.js (the global
// THREE) and motion_view.js (the global MibMotion), both inlined before this script, and plays it
// in a loop.
//
// Data: the JSON in the element #mib-data, written by src/offline/html_player.cc; motion_view.js
// documents the layout.
// State for tests and scripts: window.mibPlayer = {frame, frames, playing}, kept up to date.
(function () {
  'use strict';

  const data = JSON.parse(document.getElementById('mib-data').textContent);
  const { Motion, SkeletonView, colour } = window.MibMotion;
  const motion = new Motion(data);
  const numFrames = motion.numFrames;
  const { centres, height, floorY, travelMin, travelMax } = motion;
  const keyFrames = new Set(data.keys.map((key) => key.frame));
  const last = Math.max(1, numFrames - 1);

  const state = { frame: 0, frames: numFrames, playing: numFrames > 1 };
  window.mibPlayer = state;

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

  // Ghosts: the key poses where they are, translucent.
  const ghostMaterial = new THREE.MeshLambertMaterial({
    color: colour.key, transparent: true, opacity: 0.22, depthWrite: false,
  });
  for (const key of data.keys) {
    new SkeletonView(scene, motion, ghostMaterial, { dynamic: false }).show(key.frame);
  }

  const bodyMaterial = new THREE.MeshLambertMaterial({ color: colour.body });
  const body = new SkeletonView(scene, motion, bodyMaterial);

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
