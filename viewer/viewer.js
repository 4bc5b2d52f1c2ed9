// migu's plan viewer: draws the bodies and the poses migu computed (no kinematics here),
// and plays them back. The page embeds three.js as the global THREE and the data as JSON in
// the script element #migu-data.
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('migu-data').textContent);
  const $ = (id) => document.getElementById(id);
  const canvas = $('view');

  let renderer;
  try {
    // preserveDrawingBuffer: the picture can be read back (screenshots, the browser test).
    renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    $('status').textContent = 'WebGL is not available in this browser: ' + e.message;
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const world = new THREE.Scene();
  world.background = new THREE.Color('#f3f4f6');
  world.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 1.6));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(3, -2, 6);
  world.add(sun);
  world.add(new THREE.AmbientLight(0xffffff, 0.25));

  // Geometry in scene conventions: cylinders and capsules along local z.
  function geometry(shape) {
    switch (shape.type) {
      case 'box': {
        const h = shape.half_extents;
        return new THREE.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]);
      }
      case 'sphere':
        return new THREE.SphereGeometry(shape.radius, 28, 18);
      case 'cylinder':
        return new THREE.CylinderGeometry(shape.radius, shape.radius, shape.length, 32).rotateX(Math.PI / 2);
      case 'capsule':
        return new THREE.CapsuleGeometry(shape.radius, shape.length, 8, 20).rotateX(Math.PI / 2);
      case 'mesh': {
        const g = new THREE.BufferGeometry();
        g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(shape.vertices.flat()), 3));
        g.setIndex(shape.triangles.flat());
        g.computeVertexNormals();
        return g;
      }
      default:
        return null;
    }
  }

  function place(object3d, pose) {
    object3d.position.set(pose[0], pose[1], pose[2]);
    object3d.quaternion.set(pose[3], pose[4], pose[5], pose[6]);
  }

  const bounds = { min: [Infinity, Infinity, Infinity], max: [-Infinity, -Infinity, -Infinity] };
  function grow(p) {
    for (let i = 0; i < 3; i++) {
      bounds.min[i] = Math.min(bounds.min[i], p[i]);
      bounds.max[i] = Math.max(bounds.max[i], p[i]);
    }
  }

  const nodes = data.bodies.map((body) => {
    const node = new THREE.Group();
    const transparent = body.opacity < 1;
    const material = new THREE.MeshStandardMaterial({
      color: body.color,
      roughness: 0.75,
      metalness: 0.05,
      transparent,
      opacity: body.opacity,
      depthWrite: !transparent,
      side: body.parts.some((p) => p.shape.type === 'mesh') ? THREE.DoubleSide : undefined,
    });
    for (const part of body.parts) {
      const g = geometry(part.shape);
      if (!g) continue;
      const mesh = new THREE.Mesh(g, material);
      place(mesh, part.origin);
      node.add(mesh);
    }
    place(node, body.pose);
    grow(body.pose);
    world.add(node);
    return node;
  });

  // The grounding: pointing rays, candidates coloured by belief, the chosen one ringed.
  const beliefColor = (b) => new THREE.Color().setHSL(0.66 * (1 - b), 0.85, 0.5);
  if (data.grounding) {
    for (const ref of data.grounding.references) {
      const best = Math.max(1e-12, ...ref.candidates.map((c) => c.belief));
      let reach = 0;
      for (const c of ref.candidates) {
        if (!c.best_point) continue;
        const chosen = c.index === ref.chosen;
        const marker = new THREE.Mesh(
          new THREE.SphereGeometry(chosen ? 0.035 : 0.025, 20, 14),
          new THREE.MeshStandardMaterial({ color: beliefColor(c.belief / best), roughness: 0.4 }),
        );
        marker.position.set(...c.best_point);
        world.add(marker);
        grow(c.best_point);
        if (ref.fingertip) {
          const d = c.best_point.map((x, i) => x - ref.fingertip[i]);
          reach = Math.max(reach, Math.hypot(...d));
        }
      }
      if (ref.fingertip && ref.direction) {
        const length = (reach || 2) + 0.3;
        const end = ref.fingertip.map((x, i) => x + length * ref.direction[i]);
        const ray = new THREE.BufferGeometry().setFromPoints([
          new THREE.Vector3(...ref.fingertip),
          new THREE.Vector3(...end),
        ]);
        world.add(new THREE.Line(ray, new THREE.LineBasicMaterial({ color: '#ff7a00' })));
        const tip = new THREE.Mesh(
          new THREE.SphereGeometry(0.02, 16, 12),
          new THREE.MeshStandardMaterial({ color: '#ff7a00' }),
        );
        tip.position.set(...ref.fingertip);
        world.add(tip);
        grow(ref.fingertip);
      }
    }
  }

  // Frame everything drawn so far: the camera looks at its centre from the front right.
  const box = new THREE.Box3().setFromObject(world);
  const lo = box.isEmpty() ? bounds.min : [box.min.x, box.min.y, box.min.z];
  const hi = box.isEmpty() ? bounds.max : [box.max.x, box.max.y, box.max.z];
  const centre = [0, 1, 2].map((i) => (lo[i] + hi[i]) / 2);
  const radius = Math.max(0.5, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2);
  const cells = Math.ceil(2 * Math.max(hi[0] - lo[0], hi[1] - lo[1], 2)) + 2;
  const grid = new THREE.GridHelper(cells, cells * 4, 0xb8bcc4, 0xdadde2);
  grid.rotateX(Math.PI / 2);
  grid.position.set(Math.round(centre[0]), Math.round(centre[1]), Math.min(0, lo[2]));
  world.add(grid);

  const camera = new THREE.PerspectiveCamera(40, 1, 0.02, 500);
  camera.up.set(0, 0, 1);
  const distance = radius / Math.sin((20 * Math.PI) / 180);
  // Rooms are seen from higher up than a table.
  const view = radius > 2 ? [0.4, -0.55, 0.8] : [0.55, -0.7, 0.45];
  const norm = Math.hypot(...view);
  camera.position.set(...centre.map((c, i) => c + (distance * view[i]) / norm));
  const controls = new THREE.OrbitControls(camera, canvas);
  controls.target.set(...centre);
  controls.update();

  // Playback.
  const times = data.times;
  const duration = times.length ? times[times.length - 1] : 0;
  const moving = data.moving;
  let now = 0;
  let playing = false;
  let speed = 1;
  const qa = new THREE.Quaternion();
  const qb = new THREE.Quaternion();

  function sampleAt(t) {
    let lo = 0;
    let hi = times.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= t) lo = mid;
      else hi = mid - 1;
    }
    return lo;
  }

  function currentAction(t) {
    const acts = data.actions;
    for (let i = 0; i < acts.length; i++) {
      if (t < acts[i].end || i === acts.length - 1) return t >= acts[i].start ? i : -1;
    }
    return -1;
  }

  const actionItems = [];
  const list = $('actions');
  data.actions.forEach((a, i) => {
    const li = document.createElement('li');
    li.textContent = `(${a.action} ${a.args.join(' ')})`;
    li.title = Object.entries(a.values || {}).map(([k, v]) => `${k}: ${v}`).join('\n');
    li.addEventListener('click', () => setTime(a.start + 1e-6));
    list.appendChild(li);
    actionItems.push(li);
  });

  function setTime(t) {
    now = Math.min(Math.max(t, 0), duration);
    if (times.length) {
      const k = sampleAt(now);
      const k2 = Math.min(k + 1, times.length - 1);
      const span = times[k2] - times[k];
      const alpha = span > 0 ? (now - times[k]) / span : 0;
      const a = data.poses[k];
      const b = data.poses[k2];
      moving.forEach((body, i) => {
        const o = 7 * i;
        const node = nodes[body];
        node.position.set(
          a[o] + alpha * (b[o] - a[o]),
          a[o + 1] + alpha * (b[o + 1] - a[o + 1]),
          a[o + 2] + alpha * (b[o + 2] - a[o + 2]),
        );
        qa.set(a[o + 3], a[o + 4], a[o + 5], a[o + 6]);
        qb.set(b[o + 3], b[o + 4], b[o + 5], b[o + 6]);
        node.quaternion.slerpQuaternions(qa, qb, alpha);
      });
    }
    const i = currentAction(now);
    const act = data.actions[i];
    $('action').textContent = act
      ? `${i + 1}/${data.actions.length}  (${act.action} ${act.args.join(' ')})`
      : 'start';
    $('action-values').textContent = act
      ? Object.entries(act.values || {}).map(([k, v]) => `${k}: ${v}`).join('\n')
      : '';
    actionItems.forEach((li, j) => li.classList.toggle('current', j === i));
    $('clock').textContent = `${now.toFixed(2)} / ${duration.toFixed(2)} s`;
    const slider = $('slider');
    if (document.activeElement !== slider || playing) slider.value = String(duration > 0 ? now / duration : 0);
    draw();
  }

  function resize() {
    const w = canvas.clientWidth;
    const h = canvas.clientHeight;
    if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(1, h);
      camera.updateProjectionMatrix();
    }
  }

  function draw() {
    resize();
    renderer.render(world, camera);
  }

  let last = null;
  function tick(stamp) {
    if (playing) {
      if (last !== null) setTime(now + ((stamp - last) / 1000) * speed);
      last = stamp;
      if (now >= duration) {
        playing = false;
        $('play').textContent = 'Play';
      }
      requestAnimationFrame(tick);
    } else {
      last = null;
    }
  }

  $('play').addEventListener('click', () => {
    playing = !playing;
    $('play').textContent = playing ? 'Pause' : 'Play';
    if (playing) {
      if (now >= duration) setTime(0);
      requestAnimationFrame(tick);
    }
  });
  $('slider').addEventListener('input', (e) => setTime(Number(e.target.value) * duration));
  $('speed').addEventListener('change', (e) => {
    speed = Number(e.target.value);
  });
  controls.addEventListener('change', draw);
  window.addEventListener('resize', draw);

  // The panel: title, notes, the grounding's references, questions and goal.
  $('title').textContent = data.title;
  $('notes').textContent = data.notes.join('\n');
  if (data.grounding) {
    const g = data.grounding;
    const box = $('grounding');
    box.hidden = false;
    const add = (tag, text, cls) => {
      const el = document.createElement(tag);
      el.textContent = text;
      if (cls) el.className = cls;
      box.appendChild(el);
      return el;
    };
    add('p', `“${g.instruction}”`, 'instruction');
    for (const ref of g.references) {
      add('h3', ref.phrase || '(reference)');
      const best = Math.max(1e-12, ...ref.candidates.map((c) => c.belief));
      const ul = add('ul', '', 'candidates');
      [...ref.candidates].sort((a, b) => b.belief - a.belief).forEach((c) => {
        const li = document.createElement('li');
        const swatch = document.createElement('span');
        swatch.className = 'swatch';
        swatch.style.background = '#' + beliefColor(c.belief / best).getHexString();
        li.appendChild(swatch);
        li.appendChild(document.createTextNode(`${c.id || c.label}  ${c.belief.toFixed(3)}`));
        if (c.index === ref.chosen) li.className = 'chosen';
        ul.appendChild(li);
      });
    }
    for (const q of g.questions) {
      const answer = q.answer === null || q.answer === undefined ? 'no answer' : q.answer ? 'yes' : 'no';
      add('p', `Q: ${q.question}  A: ${answer}`, 'question');
    }
    if (g.goal.length) add('p', `goal: ${g.goal.join(' ')}`, 'goal');
  }

  window.miguViewer = {
    duration,
    setTime,
    time: () => now,
    action: () => $('action').textContent,
  };
  setTime(0);
  // Ready once the first picture is drawn: milliseconds since navigation began.
  window.miguViewer.readyAt = performance.now();
  window.miguViewer.ready = true;
})();
