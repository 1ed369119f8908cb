// The main 3D view of the authoring tool: the ground, the keyframes (translucent key poses, a
// marker on the ground with the facing and a handle to turn it), the root path and its via
// points, and the in-betweened motion with its predicted foot contacts. It draws what the app
// hands it and reports pointer gestures; the app owns the composition.
//
// Three.js (THREE) and motion_view.js (MibMotion) are globals loaded before the page's modules.

import { groundGrid } from './ground.js';

const { SkeletonView, colour } = window.MibMotion;

const palette = {
  start: 0x2e9d5b,
  key: colour.key,
  selected: 0xd63a3a,
  path: 0x7a5cc2,
  contact: 0x2fbf71,
};

// Shared geometry of the markers, flat on the ground (y up).
const ringGeometry = new THREE.RingGeometry(0.2, 0.26, 40).rotateX(-Math.PI / 2);
const discGeometry = new THREE.CircleGeometry(0.32, 32).rotateX(-Math.PI / 2);
const arrowGeometry = new THREE.ConeGeometry(0.08, 0.22, 12).rotateX(Math.PI / 2);
const handleGeometry = new THREE.SphereGeometry(0.07, 16, 12);
const viaGeometry = new THREE.SphereGeometry(0.08, 16, 12);
const contactGeometry = new THREE.SphereGeometry(1, 12, 8);
const shadowGeometry = new THREE.CircleGeometry(0.07, 20).rotateX(-Math.PI / 2);
const HANDLE_DISTANCE = 0.75;

function flat(color, opacity = 1) {
  return new THREE.MeshBasicMaterial({
    color, transparent: opacity < 1, opacity, depthWrite: opacity >= 1,
  });
}

export class Stage {
  // `callbacks`: select(kind, id), drag(kind, id, point {x, z}, done), click(point | null); kinds
  // are 'key' (a key's marker), 'handle' (its facing handle) and 'via' (a via point).
  constructor(element, callbacks) {
    this.element = element;
    this.callbacks = callbacks;
    this.dirty = true;
    this.follow = false;

    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(colour.background);
    element.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8c8f94, 2.2));
    const sun = new THREE.DirectionalLight(0xffffff, 1.6);
    sun.position.set(3, 6, 4);
    this.scene.add(sun);
    this.grid = groundGrid(40, colour.gridFine, colour.grid);
    this.scene.add(this.grid);

    this.camera = new THREE.PerspectiveCamera(40, 1, 0.05, 200);
    this.camera.position.set(4, 2.5, 5);
    this.controls = new THREE.OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0.8, 0);
    this.controls.maxPolarAngle = Math.PI * 0.495;
    this.controls.update();
    // The grid stays under what the camera looks at (in whole metres, so its lines do not move).
    this.controls.addEventListener('change', () => {
      this.grid.position.set(Math.round(this.controls.target.x), 0,
                             Math.round(this.controls.target.z));
      this.dirty = true;
    });

    this.markers = new THREE.Group();
    this.scene.add(this.markers);
    this.ghosts = new Map();  // key id -> {signature, group, view}
    this.ghostMaterial = new THREE.MeshLambertMaterial({
      color: colour.key, transparent: true, opacity: 0.25, depthWrite: false,
    });
    this.startGhostMaterial = new THREE.MeshLambertMaterial({
      color: palette.start, transparent: true, opacity: 0.25, depthWrite: false,
    });
    this.bodyMaterial = new THREE.MeshLambertMaterial({ color: colour.body });
    this.contactMaterial = flat(palette.contact);
    this.shadowMaterial = flat(palette.contact, 0.55);
    this.body = null;
    this.contacts = [];
    this.targets = [];  // meshes the pointer can pick, with userData {kind, id}

    this.raycaster = new THREE.Raycaster();
    this.ground = new THREE.Plane(new THREE.Vector3(0, 1, 0), 0);
    this.listen();
    window.addEventListener('resize', () => this.resize());
    this.resize();
  }

  resize() {
    const width = Math.max(1, this.element.clientWidth);
    const height = Math.max(1, this.element.clientHeight);
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  render() {
    if (!this.dirty) return;
    this.renderer.render(this.scene, this.camera);
    this.dirty = false;
  }

  // --- The composition ------------------------------------------------------------------------

  // markers: [{id, start, selected, root {x, z, yaw}}]; ghosts: [{id, start, motion, frame,
  // from (the pose's root in its clip), to (its root here)}]; path: [[x, z]...] (empty: none);
  // via: [{id, x, z, selected}].
  showComposition({ markers, ghosts, path, via }) {
    for (const child of [...this.markers.children]) this.markers.remove(child);
    this.targets = [];
    for (const marker of markers) this.addMarker(marker);
    if (path.length > 1) {
      const points = path.map(([x, z]) => new THREE.Vector3(x, 0.02, z));
      const geometry = new THREE.BufferGeometry().setFromPoints(points);
      this.markers.add(new THREE.Line(geometry, new THREE.LineBasicMaterial({ color: palette.path })));
    }
    for (const point of via) {
      const sphere = new THREE.Mesh(viaGeometry, flat(point.selected ? palette.selected : palette.path));
      sphere.position.set(point.x, 0.08, point.z);
      sphere.userData = { kind: 'via', id: point.id };
      this.markers.add(sphere);
      this.targets.push(sphere);
    }
    this.showGhosts(ghosts);
    this.dirty = true;
  }

  addMarker({ id, start, selected, root }) {
    const group = new THREE.Group();
    group.position.set(root.x, 0.004, root.z);
    group.rotation.y = (root.yaw * Math.PI) / 180;
    const tint = selected ? palette.selected : start ? palette.start : palette.key;
    const disc = new THREE.Mesh(discGeometry, flat(tint, 0.14));
    disc.userData = { kind: 'key', id };
    const ring = new THREE.Mesh(ringGeometry, flat(tint));
    const arrow = new THREE.Mesh(arrowGeometry, flat(tint));
    arrow.position.set(0, 0.03, 0.38);
    group.add(disc, ring, arrow);
    this.targets.push(disc);
    if (!start) {
      const handle = new THREE.Mesh(handleGeometry, flat(tint));
      handle.position.set(0, 0.07, HANDLE_DISTANCE);
      handle.userData = { kind: 'handle', id };
      const stem = new THREE.Line(
          new THREE.BufferGeometry().setFromPoints(
              [new THREE.Vector3(0, 0.03, 0.5), new THREE.Vector3(0, 0.06, HANDLE_DISTANCE)]),
          new THREE.LineBasicMaterial({ color: tint }));
      group.add(handle, stem);
      this.targets.push(handle);
    }
    this.markers.add(group);
  }

  // Each key pose, moved from its root in its clip to its root here (a turn about the vertical
  // and a shift on the ground), as one group matrix over the clip's own skeleton view.
  showGhosts(ghosts) {
    const keep = new Set();
    for (const ghost of ghosts) {
      keep.add(ghost.id);
      const signature = `${ghost.motion.data.title}|${ghost.frame}|${ghost.start}`;
      let entry = this.ghosts.get(ghost.id);
      if (!entry || entry.signature !== signature) {
        if (entry) this.dropGhost(ghost.id);
        const group = new THREE.Group();
        group.matrixAutoUpdate = false;
        const material = ghost.start ? this.startGhostMaterial : this.ghostMaterial;
        const view = new SkeletonView(group, ghost.motion, material, { dynamic: false });
        view.show(ghost.frame);
        this.scene.add(group);
        entry = { signature, group, view };
        this.ghosts.set(ghost.id, entry);
      }
      const delta = ((ghost.to.yaw - ghost.from.yaw) * Math.PI) / 180;
      const move = new THREE.Matrix4().makeTranslation(ghost.to.x, 0, ghost.to.z);
      move.multiply(new THREE.Matrix4().makeRotationY(delta));
      move.multiply(new THREE.Matrix4().makeTranslation(-ghost.from.x, 0, -ghost.from.z));
      entry.group.matrix.copy(move);
      entry.group.matrixWorldNeedsUpdate = true;
    }
    for (const id of [...this.ghosts.keys()]) {
      if (!keep.has(id)) this.dropGhost(id);
    }
  }

  dropGhost(id) {
    const entry = this.ghosts.get(id);
    entry.view.dispose();
    this.scene.remove(entry.group);
    this.ghosts.delete(id);
  }

  // Looks at a ground point (e.g. the start) from where the camera is.
  lookAt(x, z) {
    const dx = x - this.controls.target.x;
    const dz = z - this.controls.target.z;
    this.controls.target.x += dx;
    this.controls.target.z += dz;
    this.camera.position.x += dx;
    this.camera.position.z += dz;
    this.controls.update();
    this.dirty = true;
  }

  // Moves the camera back along its direction until the ground points [[x, z]...] and the body
  // around them are in view.
  frame(points) {
    if (points.length === 0) return;
    let [minX, minZ, maxX, maxZ] = [Infinity, Infinity, -Infinity, -Infinity];
    for (const [x, z] of points) {
      [minX, minZ] = [Math.min(minX, x), Math.min(minZ, z)];
      [maxX, maxZ] = [Math.max(maxX, x), Math.max(maxZ, z)];
    }
    const centre = new THREE.Vector3((minX + maxX) / 2, 0.8, (minZ + maxZ) / 2);
    const radius = Math.hypot(maxX - minX, maxZ - minZ) / 2 + 1.5;
    const direction = this.camera.position.clone().sub(this.controls.target).normalize();
    const fov = (Math.min(this.camera.fov, this.camera.fov * this.camera.aspect) * Math.PI) / 180;
    this.controls.target.copy(centre);
    this.camera.position.copy(centre).addScaledVector(direction, radius / Math.sin(fov / 2));
    this.controls.update();
    this.dirty = true;
  }

  // --- The in-betweened motion ------------------------------------------------------------------

  // `result`: {motion (MibMotion.Motion), contactPoints [point], contacts [[value]]}, or null.
  showResult(result) {
    if (this.body) this.body.dispose();
    for (const mesh of this.contacts) this.scene.remove(mesh.sphere, mesh.shadow);
    this.body = null;
    this.contacts = [];
    this.result = result;
    if (result) {
      this.body = new SkeletonView(this.scene, result.motion, this.bodyMaterial);
      const radius = result.motion.height * 0.03;
      for (const point of result.contactPoints) {
        const sphere = new THREE.Mesh(contactGeometry, this.contactMaterial);
        sphere.scale.setScalar(radius);
        const shadow = new THREE.Mesh(shadowGeometry, this.shadowMaterial);
        this.scene.add(sphere, shadow);
        this.contacts.push({ point, sphere, shadow });
      }
    }
    this.dirty = true;
  }

  showFrame(frame) {
    const result = this.result;
    if (!result) return;
    const motion = result.motion;
    this.body.show(frame);
    const isKey = motion.keys.some((key) => key.frame === frame);
    this.bodyMaterial.color.setHex(
        isKey ? colour.key : frame < motion.context ? colour.context : colour.body);
    const values = result.contacts[frame] || [];
    const p = new THREE.Vector3();
    this.contacts.forEach(({ point, sphere, shadow }, i) => {
      const touching = values[i] >= 0.5 && point >= 0;
      sphere.visible = touching;
      shadow.visible = touching;
      if (touching) {
        motion.point(frame, point, p);
        sphere.position.copy(p);
        shadow.position.set(p.x, 0.006, p.z);
      }
    });
    if (this.follow) {
      this.lookAt(motion.centres[2 * frame], motion.centres[2 * frame + 1]);
    }
    this.dirty = true;
  }

  // --- Pointer gestures ---------------------------------------------------------------------------

  groundPoint(event) {
    const rect = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1,
                                  -((event.clientY - rect.top) / rect.height) * 2 + 1);
    this.raycaster.setFromCamera(ndc, this.camera);
    const hit = new THREE.Vector3();
    if (!this.raycaster.ray.intersectPlane(this.ground, hit)) return null;
    return { x: hit.x, z: hit.z };
  }

  pick() {
    const hits = this.raycaster.intersectObjects(this.targets, false);
    // Handles and via points sit on top of the discs: prefer them.
    const rank = { handle: 0, via: 1, key: 2 };
    hits.sort((a, b) => rank[a.object.userData.kind] - rank[b.object.userData.kind] ||
                        a.distance - b.distance);
    return hits.length > 0 ? hits[0].object.userData : null;
  }

  listen() {
    const canvas = this.renderer.domElement;
    let drag = null;
    let press = null;
    canvas.addEventListener('pointerdown', (event) => {
      if (event.button !== 0) return;
      const point = this.groundPoint(event);
      const hit = this.pick();
      press = { x: event.clientX, y: event.clientY, point };
      if (hit) {
        drag = { ...hit, moved: false };
        this.controls.enabled = false;
        canvas.setPointerCapture(event.pointerId);
        this.callbacks.select(hit.kind, hit.id);
      }
    });
    canvas.addEventListener('pointermove', (event) => {
      if (!drag) return;
      const point = this.groundPoint(event);
      if (!point) return;
      drag.moved = true;
      this.callbacks.drag(drag.kind, drag.id, point, false);
    });
    const finish = (event) => {
      if (drag) {
        // A drag ends with the point under the pointer (null when off the ground: keep the last).
        if (drag.moved) this.callbacks.drag(drag.kind, drag.id, this.groundPoint(event), true);
        drag = null;
        this.controls.enabled = true;
      } else if (press && Math.hypot(event.clientX - press.x, event.clientY - press.y) < 5) {
        this.callbacks.click(press.point);
      }
      press = null;
    };
    canvas.addEventListener('pointerup', finish);
    canvas.addEventListener('pointercancel', () => {
      drag = null;
      press = null;
      this.controls.enabled = true;
    });
  }
}
