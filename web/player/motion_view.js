// Motions and their skeletons drawn with three.js (the global THREE): shared by the HTML player
// (player.js, which mib inlines after this script) and the authoring tool (web/authoring/, which
// `mib serve` serves with this file), so both read the same data and draw the same figure.
//
// A motion is the JSON that src/offline/html_player.cc writes (html_player_data_json): title, fps,
// frames (M), names and parents of the points (joints, then end sites; -1 = root), context
// (leading context frames), keys [{frame, label}], positions (integers in millimetres,
// frame-major, then point, then x y z; Y up).
// Defines the global MibMotion = {Motion, SkeletonView, colour}.
(function () {
  'use strict';

  const colour = {
    background: 0xf2f3f5,
    body: 0x2f6fba,
    context: 0x8d939d,
    key: 0xe0762b,
    grid: 0xb4b9c1,
    gridFine: 0xd5d8dd,
  };

  class Motion {
    constructor(data) {
      this.data = data;
      this.fps = data.fps;
      this.numFrames = data.frames;
      this.numPoints = data.names.length;
      this.parents = data.parents;
      this.context = data.context || 0;
      this.keys = data.keys || [];
      this.positions = Float32Array.from(data.positions, (mm) => mm / 1000);
      this.findBones();
      this.measure();
    }

    point(frame, index, out) {
      const at = (frame * this.numPoints + index) * 3;
      return out.set(this.positions[at], this.positions[at + 1], this.positions[at + 2]);
    }

    // Bones: links of rigid length. A link whose length changes is an animated offset (e.g. a
    // fixed reference root above the moving hips), not a bone: it is left out, and so are the
    // points that only such links reach.
    findBones() {
      const a = new THREE.Vector3();
      const b = new THREE.Vector3();
      this.bones = [];
      const drawn = new Array(this.numPoints).fill(false);
      for (let j = 0; j < this.numPoints; ++j) {
        const parent = this.parents[j];
        if (parent < 0) continue;
        let shortest = Infinity;
        let longest = 0;
        for (let f = 0; f < this.numFrames; ++f) {
          const length = this.point(f, parent, a).distanceTo(this.point(f, j, b));
          shortest = Math.min(shortest, length);
          longest = Math.max(longest, length);
        }
        if (longest - shortest > Math.max(0.02, 0.1 * longest)) continue;
        this.bones.push([parent, j]);
        drawn[parent] = drawn[j] = true;
      }
      this.points = [];
      for (let j = 0; j < this.numPoints; ++j) {
        if (drawn[j] || this.bones.length === 0) this.points.push(j);
      }
    }

    // Body height (from the first frame), the floor, and the body's centre on the ground per
    // frame (the mean of the drawn points: what a camera follows).
    measure() {
      const p = new THREE.Vector3();
      this.centres = new Float32Array(this.numFrames * 2);
      let minY = Infinity;
      let minY0 = Infinity;
      let maxY0 = -Infinity;
      this.travelMin = new THREE.Vector3(Infinity, 0, Infinity);
      this.travelMax = new THREE.Vector3(-Infinity, 0, -Infinity);
      for (let f = 0; f < this.numFrames; ++f) {
        let x = 0;
        let z = 0;
        for (const j of this.points) {
          this.point(f, j, p);
          x += p.x;
          z += p.z;
          minY = Math.min(minY, p.y);
          if (f === 0) {
            minY0 = Math.min(minY0, p.y);
            maxY0 = Math.max(maxY0, p.y);
          }
        }
        this.centres[2 * f] = x / this.points.length;
        this.centres[2 * f + 1] = z / this.points.length;
        this.travelMin.min(p.set(this.centres[2 * f], 0, this.centres[2 * f + 1]));
        this.travelMax.max(p);
      }
      this.height = maxY0 - minY0 > 0.05 ? maxY0 - minY0 : 1.7;
      this.floorY = Math.min(0, minY);
    }
  }

  let sphere = null;
  let cylinder = null;
  const up = new THREE.Vector3(0, 1, 0);
  const m = new THREE.Matrix4();
  const q = new THREE.Quaternion();
  const a = new THREE.Vector3();
  const b = new THREE.Vector3();
  const mid = new THREE.Vector3();
  const size = new THREE.Vector3();

  // One pose of a motion: joints as spheres and bones as cylinders, one instanced mesh each,
  // added to `parent` (a scene or group). Radii scale with `height` (default: the motion's).
  class SkeletonView {
    constructor(parent, motion, material, { dynamic = true, height = motion.height } = {}) {
      sphere = sphere || new THREE.SphereGeometry(1, 12, 8);
      cylinder = cylinder || new THREE.CylinderGeometry(1, 1, 1, 8, 1);
      this.motion = motion;
      this.parent = parent;
      this.jointRadius = height * 0.022;
      this.boneRadius = height * 0.012;
      const { points, bones } = motion;
      this.joints = new THREE.InstancedMesh(sphere, material, Math.max(1, points.length));
      this.joints.count = points.length;
      this.bones = new THREE.InstancedMesh(cylinder, material, Math.max(1, bones.length));
      this.bones.count = bones.length;
      for (const mesh of [this.joints, this.bones]) {
        // The instances move with the motion, far from where a bounding sphere was first taken.
        mesh.frustumCulled = false;
        if (dynamic) mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
        parent.add(mesh);
      }
    }

    show(frame) {
      const { motion, jointRadius, boneRadius } = this;
      motion.points.forEach((j, i) => {
        motion.point(frame, j, a);
        m.makeScale(jointRadius, jointRadius, jointRadius).setPosition(a);
        this.joints.setMatrixAt(i, m);
      });
      motion.bones.forEach(([parent, child], i) => {
        motion.point(frame, parent, a);
        motion.point(frame, child, b);
        const length = b.distanceTo(a);
        mid.addVectors(a, b).multiplyScalar(0.5);
        if (length > 1e-6) q.setFromUnitVectors(up, b.sub(a).divideScalar(length));
        else q.identity();
        this.bones.setMatrixAt(i, m.compose(mid, q, size.set(boneRadius, length, boneRadius)));
      });
      this.joints.instanceMatrix.needsUpdate = true;
      this.bones.instanceMatrix.needsUpdate = true;
    }

    set visible(visible) {
      this.joints.visible = visible;
      this.bones.visible = visible;
    }

    // Removes the meshes (the shared geometry and the caller's material stay).
    dispose() {
      this.parent.remove(this.joints, this.bones);
      this.joints.dispose();
      this.bones.dispose();
    }
  }

  window.MibMotion = { Motion, SkeletonView, colour };
})();
