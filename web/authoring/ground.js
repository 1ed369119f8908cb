// The ground grid of the authoring tool's views: 0.5 m cells with darker 1 m lines, made of
// cell-long segments rather than GridHelper's long lines, because some WebGL implementations
// (SwiftShader, the software renderer of headless and GPU-less browsers) drop a whole line when
// one end lies behind the camera, which would blank the ground right under the character.

export function groundGrid(size, fine, coarse) {
  const cell = 0.5;
  const n = Math.round(size / cell);
  const half = (n * cell) / 2;
  const lines = { fine: [], coarse: [] };
  for (let i = 0; i <= n; ++i) {
    const at = -half + i * cell;
    const list = i % 2 === 0 ? lines.coarse : lines.fine;
    for (let j = 0; j < n; ++j) {
      const a = -half + j * cell;
      const b = a + cell;
      list.push(at, 0, a, at, 0, b);  // along z
      list.push(a, 0, at, b, 0, at);  // along x
    }
  }
  const group = new THREE.Group();
  for (const [name, color, lift] of [['fine', fine, 0], ['coarse', coarse, 0.001]]) {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(lines[name], 3));
    const mesh = new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ color }));
    mesh.position.y = lift;
    group.add(mesh);
  }
  return group;
}
