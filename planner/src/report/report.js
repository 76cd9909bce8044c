// The report's replay: a small flat-shaded polygon renderer on a 2D canvas (no WebGL), an orbit
// camera, play / pause / time slider, and a self-test run when the page's hash is #selftest (which
// also checks that every joint has its four plots drawn, jerk included).
// Poses are 3 x 4 row-major affine matrices (12 numbers) computed by tamp; no kinematics here.
(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('data').textContent);
  var canvas = document.getElementById('scene');
  var ctx = canvas.getContext('2d');
  var slider = document.getElementById('slider');
  var clock = document.getElementById('clock');
  var BG = [238, 241, 245];
  var IDENTITY = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0];

  // ---- affine maths ------------------------------------------------------------------------
  function mul(a, b) {
    var o = new Array(12);
    for (var r = 0; r < 3; r++) {
      for (var c = 0; c < 4; c++) {
        var v = a[4 * r] * b[c] + a[4 * r + 1] * b[4 + c] + a[4 * r + 2] * b[8 + c];
        if (c === 3) { v += a[4 * r + 3]; }
        o[4 * r + c] = v;
      }
    }
    return o;
  }
  function apply(m, p) {
    return [
      m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3],
      m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
      m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]
    ];
  }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function norm(a) { var l = Math.sqrt(dot(a, a)) || 1; return [a[0] / l, a[1] / l, a[2] / l]; }

  // ---- meshes (vertices in the shape's frame, faces as vertex index lists) -----------------
  function boxMesh(h) {
    var v = [];
    for (var i = 0; i < 8; i++) {
      v.push([(i & 1 ? 1 : -1) * h[0], (i & 2 ? 1 : -1) * h[1], (i & 4 ? 1 : -1) * h[2]]);
    }
    return { v: v, f: [[0, 1, 3, 2], [4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]] };
  }
  function cylinderMesh(r, hh, ri, n) {
    var v = [], f = [], i, a;
    for (i = 0; i < n; i++) {
      a = 2 * Math.PI * i / n;
      v.push([r * Math.cos(a), r * Math.sin(a), -hh], [r * Math.cos(a), r * Math.sin(a), hh]);
    }
    for (i = 0; i < n; i++) {
      var j = (i + 1) % n;
      f.push([2 * i, 2 * j, 2 * j + 1, 2 * i + 1]);
    }
    if (ri && ri > 0) {
      var o = v.length;
      for (i = 0; i < n; i++) {
        a = 2 * Math.PI * i / n;
        v.push([ri * Math.cos(a), ri * Math.sin(a), -hh], [ri * Math.cos(a), ri * Math.sin(a), hh]);
      }
      for (i = 0; i < n; i++) {
        var k = (i + 1) % n;
        f.push([o + 2 * i, o + 2 * k, o + 2 * k + 1, o + 2 * i + 1]);
        f.push([2 * i, 2 * k, o + 2 * k, o + 2 * i]);
        f.push([2 * i + 1, 2 * k + 1, o + 2 * k + 1, o + 2 * i + 1]);
      }
    } else {
      var bottom = [], top = [];
      for (i = 0; i < n; i++) { bottom.push(2 * i); top.push(2 * i + 1); }
      f.push(bottom, top);
    }
    return { v: v, f: f };
  }
  function sphereMesh(r, c, nu, nv) {
    var v = [], f = [], i, j;
    for (j = 0; j <= nv; j++) {
      var th = Math.PI * j / nv;
      for (i = 0; i < nu; i++) {
        var ph = 2 * Math.PI * i / nu;
        v.push([c[0] + r * Math.sin(th) * Math.cos(ph), c[1] + r * Math.sin(th) * Math.sin(ph), c[2] + r * Math.cos(th)]);
      }
    }
    for (j = 0; j < nv; j++) {
      for (i = 0; i < nu; i++) {
        var i2 = (i + 1) % nu;
        f.push([j * nu + i, j * nu + i2, (j + 1) * nu + i2, (j + 1) * nu + i]);
      }
    }
    return { v: v, f: f };
  }
  function merge(a, b) {
    var o = a.v.length;
    return { v: a.v.concat(b.v), f: a.f.concat(b.f.map(function (face) { return face.map(function (k) { return k + o; }); })) };
  }
  function transformMesh(m, pose) {
    return { v: m.v.map(function (p) { return apply(pose, p); }), f: m.f };
  }
  function capsuleMesh(a, b, r) {
    var d = sub(b, a), len = Math.sqrt(dot(d, d));
    var z = len > 1e-12 ? norm(d) : [0, 0, 1];
    var x = Math.abs(z[0]) < 0.9 ? norm(cross([1, 0, 0], z)) : norm(cross([0, 1, 0], z));
    var y = cross(z, x);
    var mid = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2];
    var pose = [x[0], y[0], z[0], mid[0], x[1], y[1], z[1], mid[1], x[2], y[2], z[2], mid[2]];
    var m = transformMesh(cylinderMesh(r, len / 2, 0, 14), pose);
    m = merge(m, sphereMesh(r, a, 10, 6));
    return merge(m, sphereMesh(r, b, 10, 6));
  }
  function shapeMesh(s) {
    var m;
    if (s.type === 'box') { m = boxMesh(s.half); }
    else if (s.type === 'cylinder') { m = cylinderMesh(s.radius, s.half_height, s.inner_radius, 20); }
    else if (s.type === 'capsule') { m = capsuleMesh(s.a, s.b, s.radius); }
    else if (s.type === 'sphere') { m = sphereMesh(s.radius, [0, 0, 0], 12, 8); }
    else { throw new Error('unknown shape type ' + s.type); }
    return s.pose ? transformMesh(m, s.pose) : m;
  }

  // ---- the scene ---------------------------------------------------------------------------
  var ROBOT = [242, 140, 40], GRIPPER = [110, 118, 130], TABLE = [196, 170, 130], BAR = [150, 156, 166];
  var DISC_COLOURS = [[46, 134, 222], [39, 174, 96], [192, 57, 43], [142, 68, 173], [241, 196, 15], [22, 160, 133],
    [211, 84, 0], [52, 73, 94], [232, 67, 147], [0, 168, 255], [120, 144, 156], [109, 76, 65]];
  var bodies = D.bodies.map(function (b) {
    var mesh = { v: [], f: [] };
    b.shapes.forEach(function (s) { mesh = merge(mesh, shapeMesh(s)); });
    var grip = b.name.indexOf('gripper') === 0 || b.name.indexOf('finger') === 0;
    return { name: b.name, frame: b.frame, mesh: mesh, colour: grip ? GRIPPER : ROBOT };
  });
  var statics = D.statics.map(function (s) {
    return { name: s.name, mesh: shapeMesh(s.shape), colour: s.name.indexOf('table') === 0 ? TABLE : BAR };
  });
  var discs = D.discs.map(function (d, i) {
    return { name: d.name, spans: d.spans, mesh: shapeMesh(d.shape), colour: DISC_COLOURS[(d.disc - 1 + 12) % 12] || DISC_COLOURS[i % 12] };
  });

  // ---- camera ------------------------------------------------------------------------------
  var cam = { az: -0.9, el: 0.45, dist: 2.1, target: [0.35, 0.0, 0.25] };
  function cameraBasis() {
    var ce = Math.cos(cam.el);
    var eye = [cam.target[0] + cam.dist * ce * Math.cos(cam.az), cam.target[1] + cam.dist * ce * Math.sin(cam.az),
      cam.target[2] + cam.dist * Math.sin(cam.el)];
    var fwd = norm(sub(cam.target, eye));
    var right = norm(cross(fwd, [0, 0, 1]));
    var up = cross(right, fwd);
    return { eye: eye, fwd: fwd, right: right, up: up, f: 1.6 * canvas.height };
  }
  function project(c, p) {
    var d = sub(p, c.eye), z = dot(d, c.fwd);
    if (z < 0.05) { return null; }
    return [canvas.width / 2 + c.f * dot(d, c.right) / z, canvas.height / 2 - c.f * dot(d, c.up) / z, z];
  }

  // ---- state -------------------------------------------------------------------------------
  var frame = 0, playing = false, lastStamp = null, playTime = 0;
  slider.max = String(Math.max(0, D.times.length - 1));
  var LIGHT = norm([0.4, -0.3, 0.85]);

  function discPose(d, t, poses) {
    var span = d.spans[0];
    for (var i = 0; i < d.spans.length; i++) { if (d.spans[i].from <= t + 1e-9) { span = d.spans[i]; } }
    if (!span) { return IDENTITY; }
    return span.carried ? mul(poses[D.tool_frame], span.pose) : span.pose;
  }

  function draw() {
    var c = cameraBasis();
    var poses = D.poses[frame] || [];
    var t = D.times[frame] || 0;
    ctx.fillStyle = 'rgb(' + BG.join(',') + ')';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    // Floor grid on z = 0.
    ctx.strokeStyle = 'rgba(120,130,145,0.35)';
    ctx.lineWidth = 1;
    var lines = [], g;
    for (g = -6; g <= 12; g++) { lines.push([[g / 10, -0.6, 0], [g / 10, 0.6, 0]]); }
    for (g = -6; g <= 6; g++) { lines.push([[-0.6, g / 10, 0], [1.2, g / 10, 0]]); }
    lines.forEach(function (l) {
      var a = project(c, l[0]), b = project(c, l[1]);
      if (a && b) { ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke(); }
    });
    var polys = [];
    function add(mesh, pose, colour) {
      var world = mesh.v.map(function (p) { return apply(pose, p); });
      var screen = world.map(function (p) { return project(c, p); });
      mesh.f.forEach(function (face) {
        var pts = [], depth = 0;
        for (var i = 0; i < face.length; i++) {
          var s = screen[face[i]];
          if (!s) { return; }
          pts.push(s); depth += s[2];
        }
        var n = norm(cross(sub(world[face[1]], world[face[0]]), sub(world[face[2]], world[face[0]])));
        var shade = 0.4 + 0.6 * Math.abs(dot(n, LIGHT));
        polys.push({ pts: pts, depth: depth / face.length, colour: colour, shade: shade });
      });
    }
    statics.forEach(function (s) { add(s.mesh, IDENTITY, s.colour); });
    discs.forEach(function (d) { add(d.mesh, discPose(d, t, poses), d.colour); });
    bodies.forEach(function (b) { add(b.mesh, poses[b.frame] || IDENTITY, b.colour); });
    polys.sort(function (a, b) { return b.depth - a.depth; });
    polys.forEach(function (p) {
      var col = p.colour.map(function (x) { return Math.round(x * p.shade); });
      ctx.fillStyle = 'rgb(' + col.join(',') + ')';
      ctx.strokeStyle = ctx.fillStyle;
      ctx.beginPath();
      ctx.moveTo(p.pts[0][0], p.pts[0][1]);
      for (var i = 1; i < p.pts.length; i++) { ctx.lineTo(p.pts[i][0], p.pts[i][1]); }
      ctx.closePath();
      ctx.fill();
      ctx.stroke();
    });
    // Reduced-speed zones: amber dashed wire boxes over the scene, named with their speed.
    ctx.save();
    ctx.strokeStyle = 'rgba(230,150,0,0.95)';
    ctx.fillStyle = 'rgba(160,95,0,1)';
    ctx.lineWidth = 1.5;
    ctx.setLineDash([5, 4]);
    ctx.font = '12px sans-serif';
    (D.zones || []).forEach(function (z) {
      var a = z.min, b = z.max, corners = [];
      for (var i = 0; i < 8; i++) { corners.push(project(c, [i & 1 ? b[0] : a[0], i & 2 ? b[1] : a[1], i & 4 ? b[2] : a[2]])); }
      [[0, 1], [2, 3], [4, 5], [6, 7], [0, 2], [1, 3], [4, 6], [5, 7], [0, 4], [1, 5], [2, 6], [3, 7]].forEach(function (e) {
        var p = corners[e[0]], q = corners[e[1]];
        if (p && q) { ctx.beginPath(); ctx.moveTo(p[0], p[1]); ctx.lineTo(q[0], q[1]); ctx.stroke(); }
      });
      if (corners[7]) { ctx.fillText(z.name + ' ≤ ' + z.max_speed + ' m/s', corners[7][0] + 4, corners[7][1] - 4); }
    });
    ctx.restore();
    // The TCP's path: the whole of it faint, the part done so far strong.
    var trace = D.tcp || [];
    [[trace.length, 'rgba(33,96,196,0.55)', 1.5], [frame + 1, 'rgba(33,96,196,0.95)', 2.5]].forEach(function (pass) {
      ctx.strokeStyle = pass[1];
      ctx.lineWidth = pass[2];
      ctx.beginPath();
      var started = false;
      for (var i = 0; i < Math.min(pass[0], trace.length); i++) {
        var p = project(c, trace[i]);
        if (!p) { started = false; continue; }
        if (started) { ctx.lineTo(p[0], p[1]); } else { ctx.moveTo(p[0], p[1]); started = true; }
      }
      ctx.stroke();
    });
    // The bars' numbers above their tops.
    ctx.font = 'bold 16px sans-serif';
    ctx.textAlign = 'center';
    (D.bar_labels || []).forEach(function (b) {
      var p = project(c, b.at);
      if (!p) { return; }
      ctx.lineWidth = 4;
      ctx.strokeStyle = 'rgba(255,255,255,0.9)';
      ctx.strokeText(b.label, p[0], p[1]);
      ctx.fillStyle = '#1d2330';
      ctx.fillText(b.label, p[0], p[1]);
    });
    ctx.textAlign = 'start';
    clock.textContent = t.toFixed(3) + ' s';
    var ev = null;
    (D.events || []).forEach(function (e) { if (e.time <= t + 1e-9) { ev = e; } });
    eventName.textContent = ev ? ev.label + ' (at ' + ev.time.toFixed(2) + ' s)' : 'start';
    moveCursors(t);
  }

  var eventName = document.getElementById('event');
  var area = document.querySelector('.plot-area');
  var plots = Array.prototype.slice.call(document.querySelectorAll('svg.plot'));
  var cursors = Array.prototype.slice.call(document.querySelectorAll('svg.plot .cursor'));
  var LEFT = area ? parseFloat(area.getAttribute('data-left')) : 0;
  var RIGHT = area ? parseFloat(area.getAttribute('data-right')) : 1;
  var DUR = area ? (parseFloat(area.getAttribute('data-duration')) || 1) : 1;
  var BOTTOM = area ? parseFloat(area.getAttribute('data-bottom')) : 0;
  // The time range every plot shows: zoomed with the wheel, panned by dragging, reset by a
  // double click or the button; all plots follow.
  var view = { t0: 0, t1: DUR };
  function xOf(t) { return LEFT + (RIGHT - LEFT) * (t - view.t0) / (view.t1 - view.t0); }
  function moveCursors(t) {
    if (!area) { return; }
    var x = xOf(t);
    var shown = x >= LEFT - 0.01 && x <= RIGHT + 0.01;
    cursors.forEach(function (l) {
      l.setAttribute('x1', x.toFixed(1)); l.setAttribute('x2', x.toFixed(1));
      l.style.display = shown ? '' : 'none';
    });
  }
  function niceTicks(lo, hi, most) {
    if (!(hi > lo)) { return []; }
    var raw = (hi - lo) / most, p = Math.pow(10, Math.floor(Math.log10(raw))), step = 10 * p;
    [1, 2, 5, 10].some(function (m) { if (m * p >= raw * (1 - 1e-9)) { step = m * p; return true; } return false; });
    var out = [];
    for (var k = Math.ceil(lo / step); k <= Math.floor(hi / step); k++) { out.push(Math.abs(k * step) < 1e-12 ? 0 : k * step); }
    return out;
  }
  function tickText(v) {
    var a = Math.abs(v);
    return v === 0 ? '0' : a >= 100 ? v.toFixed(0) : a >= 10 ? v.toFixed(1) : v.toFixed(2);
  }
  var NS = plots.length ? plots[0].namespaceURI : null; // the SVG namespace, without a URL in the page
  function setView(t0, t1) {
    var span = Math.max(Math.min(t1 - t0, DUR), Math.min(DUR, 0.02));
    t0 = Math.max(0, Math.min(DUR - span, t0));
    view = { t0: t0, t1: t0 + span };
    var k = DUR / span, tx = LEFT * (1 - k) - (RIGHT - LEFT) * t0 / span;
    var transform = 'translate(' + tx.toFixed(3) + ',0) scale(' + k.toFixed(6) + ',1)';
    plots.forEach(function (svg) {
      var g = svg.querySelector('g.zoom');
      if (g) { g.setAttribute('transform', transform); }
      var ticks = svg.querySelector('g.xticks');
      if (!ticks) { return; }
      while (ticks.firstChild) { ticks.removeChild(ticks.firstChild); }
      niceTicks(view.t0, view.t1, 5).forEach(function (t) {
        var x = xOf(t).toFixed(1);
        var line = document.createElementNS(NS, 'line');
        line.setAttribute('class', 'tickmark');
        line.setAttribute('x1', x); line.setAttribute('x2', x);
        line.setAttribute('y1', String(BOTTOM)); line.setAttribute('y2', String(BOTTOM + 3));
        var text = document.createElementNS(NS, 'text');
        text.setAttribute('class', 'tick'); text.setAttribute('x', x); text.setAttribute('y', String(BOTTOM + 12));
        text.setAttribute('text-anchor', 'middle'); text.setAttribute('data-value', String(t));
        text.textContent = tickText(t);
        ticks.appendChild(line); ticks.appendChild(text);
      });
    });
    var range = document.getElementById('range');
    if (range) { range.textContent = view.t0.toFixed(2) + ' s – ' + view.t1.toFixed(2) + ' s'; }
    moveCursors(D.times[frame] || 0);
  }
  function svgX(svg, clientX) {
    var r = svg.getBoundingClientRect();
    return (clientX - r.left) * svg.viewBox.baseVal.width / (r.width || 1);
  }
  var pan = null;
  plots.forEach(function (svg) {
    svg.addEventListener('wheel', function (e) {
      e.preventDefault();
      var span = view.t1 - view.t0;
      var tm = view.t0 + span * Math.max(0, Math.min(1, (svgX(svg, e.clientX) - LEFT) / (RIGHT - LEFT)));
      var f = Math.exp(e.deltaY * 0.002);
      setView(tm - (tm - view.t0) * f, tm + (view.t1 - tm) * f);
    }, { passive: false });
    svg.addEventListener('pointerdown', function (e) { pan = { svg: svg, x: svgX(svg, e.clientX), t0: view.t0, t1: view.t1 }; });
    svg.addEventListener('dblclick', function () { setView(0, DUR); });
  });
  window.addEventListener('pointermove', function (e) {
    if (!pan) { return; }
    var dt = -(svgX(pan.svg, e.clientX) - pan.x) / (RIGHT - LEFT) * (pan.t1 - pan.t0);
    setView(pan.t0 + dt, pan.t1 + dt);
  });
  window.addEventListener('pointerup', function () { pan = null; });
  var reset = document.getElementById('zoom-reset');
  if (reset) { reset.addEventListener('click', function () { setView(0, DUR); }); }
  var radBox = document.getElementById('units-rad');
  function setUnits() { document.body.classList.toggle('units-rad', !!(radBox && radBox.checked)); }
  if (radBox) { radBox.addEventListener('change', setUnits); }

  function setFrame(k) {
    frame = Math.max(0, Math.min(D.times.length - 1, k | 0));
    slider.value = String(frame);
    draw();
  }
  function frameAt(t) {
    var lo = 0, hi = D.times.length - 1;
    while (lo < hi) { var mid = (lo + hi + 1) >> 1; if (D.times[mid] <= t) { lo = mid; } else { hi = mid - 1; } }
    return lo;
  }
  slider.addEventListener('input', function () { playing = false; setFrame(parseInt(slider.value, 10)); });
  document.getElementById('play').addEventListener('click', function () {
    if (frame >= D.times.length - 1) { setFrame(0); }
    playTime = D.times[frame] || 0; lastStamp = null; playing = true; requestAnimationFrame(tick);
  });
  document.getElementById('pause').addEventListener('click', function () { playing = false; });
  function tick(stamp) {
    if (!playing) { return; }
    if (lastStamp !== null) { playTime += (stamp - lastStamp) / 1000; }
    lastStamp = stamp;
    if (playTime >= D.duration) { playTime = D.duration; playing = false; }
    setFrame(frameAt(playTime));
    if (playing) { requestAnimationFrame(tick); }
  }

  // Orbit and zoom.
  var drag = null;
  canvas.addEventListener('pointerdown', function (e) { drag = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener('pointerup', function () { drag = null; });
  canvas.addEventListener('pointermove', function (e) {
    if (!drag) { return; }
    cam.az -= (e.clientX - drag[0]) * 0.01;
    cam.el = Math.max(-0.2, Math.min(1.5, cam.el + (e.clientY - drag[1]) * 0.01));
    drag = [e.clientX, e.clientY];
    draw();
  });
  canvas.addEventListener('wheel', function (e) {
    e.preventDefault();
    cam.dist = Math.max(0.4, Math.min(8, cam.dist * Math.exp(e.deltaY * 0.001)));
    draw();
  }, { passive: false });

  function toolScreen() {
    var poses = D.poses[frame] || [];
    var m = poses[D.tool_frame] || IDENTITY;
    return project(cameraBasis(), [m[3], m[7], m[11]]);
  }
  window.__tamp = { setFrame: setFrame, toolScreen: toolScreen, frames: D.times.length, setView: setView };
  draw();

  // ---- self-test ---------------------------------------------------------------------------
  function pixels() { return ctx.getImageData(0, 0, canvas.width, canvas.height).data; }
  function selftest() {
    var out = { errors: [], checks: {} };
    var ok = false;
    try {
      setFrame(0);
      var a = toolScreen(), img0 = pixels();
      // The frame whose tool0 lies farthest on screen from frame 0's.
      var best = 0, bestD = -1;
      for (var i = 1; i <= 20; i++) {
        var k = Math.round(i * (D.times.length - 1) / 20);
        setFrame(k);
        var p = toolScreen();
        var dd = a && p ? Math.hypot(p[0] - a[0], p[1] - a[1]) : 0;
        if (dd > bestD) { bestD = dd; best = k; }
      }
      setFrame(0);
      slider.value = String(best);
      slider.dispatchEvent(new Event('input', { bubbles: true }));
      var b = toolScreen(), img1 = pixels();
      var changed = 0, drawn = 0;
      for (var j = 0; j < img1.length; j += 4) {
        if (img0[j] !== img1[j] || img0[j + 1] !== img1[j + 1] || img0[j + 2] !== img1[j + 2]) { changed++; }
        if (Math.abs(img1[j] - BG[0]) + Math.abs(img1[j + 1] - BG[1]) + Math.abs(img1[j + 2] - BG[2]) > 30) { drawn++; }
      }
      var total = img1.length / 4;
      out.checks.slider_frame = frame;
      out.checks.tool_moved_px = a && b ? Math.round(Math.hypot(b[0] - a[0], b[1] - a[1])) : 0;
      out.checks.pixels_changed = changed;
      out.checks.drawn_fraction = Math.round(1000 * drawn / total) / 1000;
      // Every joint has a drawn line of each quantity, jerk included, with its two limits.
      var plots = {}, plotsOk = true;
      ['position', 'velocity', 'acceleration', 'jerk'].forEach(function (q) {
        var svgs = document.querySelectorAll('svg.plot[data-quantity="' + q + '"]');
        plots[q] = svgs.length;
        Array.prototype.forEach.call(svgs, function (svg) {
          var line = svg.querySelector('polyline.line');
          var box = line ? line.getBBox() : null;
          if (!box || box.width <= 0 || svg.querySelectorAll('line.limit').length !== 2) { plotsOk = false; }
        });
      });
      out.checks.plots = plots;
      // Zooming to the second quarter of the time range moves every plot and its time ticks.
      setView(DUR / 4, DUR / 2);
      var zoomed = 0, ticksIn = true;
      Array.prototype.forEach.call(document.querySelectorAll('svg.plot'), function (svg) {
        var g = svg.querySelector('g.zoom');
        if (g && /scale\(4(\.0*)?,1\)/.test(g.getAttribute('transform') || '')) { zoomed++; }
        Array.prototype.forEach.call(svg.querySelectorAll('g.xticks text'), function (t) {
          var v = parseFloat(t.getAttribute('data-value'));
          if (!(v >= DUR / 4 - 1e-9 && v <= DUR / 2 + 1e-9)) { ticksIn = false; }
        });
      });
      out.checks.zoomed_plots = zoomed;
      setView(0, DUR);
      // Degrees by default; the rad toggle swaps the titles and ticks.
      var degShown = document.querySelector('svg.plot tspan.deg').getBoundingClientRect().width > 0;
      if (radBox) { radBox.checked = true; setUnits(); }
      var radShown = document.querySelector('svg.plot tspan.rad').getBoundingClientRect().width > 0 &&
        document.querySelector('svg.plot tspan.deg').getBoundingClientRect().width === 0;
      if (radBox) { radBox.checked = false; setUnits(); }
      out.checks.units = { deg_default: degShown, rad_toggle: radShown };
      out.checks.event = eventName.textContent;
      plotsOk = plotsOk && zoomed === document.querySelectorAll('svg.plot').length && ticksIn && degShown && radShown && plots.jerk > 0 && plots.jerk === plots.position && plots.jerk === plots.velocity &&
        plots.jerk === plots.acceleration;
      ok = frame === best && best > 0 && out.checks.tool_moved_px >= 3 && changed >= 100 && drawn / total > 0.02 && plotsOk;
    } catch (e) {
      window.__errors.push('self-test: ' + e);
    }
    out.errors = window.__errors.slice();
    ok = ok && out.errors.length === 0;
    document.getElementById('selftest').textContent = 'SELFTEST ' + (ok ? 'PASS' : 'FAIL') + ' ' + JSON.stringify(out);
  }
  if (window.location.hash === '#selftest') { selftest(); }

  // ---- layout for a test that looks at a screenshot (#measure) -----------------------------
  // Writes into #selftest, as JSON, where things are on the page at frame 0 (page coordinates,
  // CSS px): the canvas, the box of the robot's projected vertices, the bar labels, every plot
  // and its line's box, and every piece of text that lies outside the viewport's width, its
  // section or its SVG (cut at an edge); and the script's time since the navigation started.
  function measure() {
    var out = { render_ms: Math.round(performance.now()) };
    try {
      setFrame(0);
      var sx = window.scrollX, sy = window.scrollY;
      var page = function (r) { return { left: r.left + sx, top: r.top + sy, width: r.width, height: r.height }; };
      var de = document.documentElement;
      out.doc = { width: de.scrollWidth, height: de.scrollHeight, viewport: de.clientWidth };
      var cr = canvas.getBoundingClientRect(), k = cr.width / canvas.width;
      out.canvas = page(cr);
      var c = cameraBasis(), poses = D.poses[0] || [];
      var toPage = function (p) { return [cr.left + sx + k * p[0], cr.top + sy + k * p[1]]; };
      var lo = [Infinity, Infinity], hi = [-Infinity, -Infinity], n = 0;
      bodies.forEach(function (b) {
        b.mesh.v.forEach(function (v) {
          var s = project(c, apply(poses[b.frame] || IDENTITY, v));
          if (!s) { return; }
          var q = toPage(s); n++;
          lo = [Math.min(lo[0], q[0]), Math.min(lo[1], q[1])];
          hi = [Math.max(hi[0], q[0]), Math.max(hi[1], q[1])];
        });
      });
      out.robot = { left: lo[0], top: lo[1], width: hi[0] - lo[0], height: hi[1] - lo[1], vertices: n };
      out.labels = (D.bar_labels || []).map(function (b) {
        var s = project(c, b.at);
        return { label: b.label, at: s ? toPage(s) : null };
      });
      out.tcp_points_in_view = (D.tcp || []).filter(function (p) {
        var s = project(c, p);
        return s && s[0] >= 0 && s[0] <= canvas.width && s[1] >= 0 && s[1] <= canvas.height;
      }).length;
      out.plots = plots.map(function (svg) {
        var line = svg.querySelector('polyline.line');
        return {
          quantity: svg.getAttribute('data-quantity'), joint: svg.getAttribute('data-joint'),
          rect: page(svg.getBoundingClientRect()), line: line ? page(line.getBoundingClientRect()) : null
        };
      });
      // Text cut at an edge: a text node's boxes against the viewport's width, its section and
      // its SVG (scrolled lists only across).
      var cut = [], texts = 0, walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
      var vw = de.clientWidth;
      for (var node = walker.nextNode(); node; node = walker.nextNode()) {
        var el = node.parentElement;
        if (!node.textContent.trim() || !el || el.closest('script, style, #selftest')) { continue; }
        var range = document.createRange();
        range.selectNodeContents(node);
        var rects = Array.prototype.slice.call(range.getClientRects()).filter(function (r) { return r.width > 0 && r.height > 0; });
        if (!rects.length) { continue; }
        texts++;
        var svgEl = el.closest('svg'), sec = el.closest('section, header');
        var box = svgEl ? svgEl.getBoundingClientRect() : sec ? sec.getBoundingClientRect() : null;
        var scrolled = !!el.closest('ol');
        rects.forEach(function (r) {
          var bad = r.left < -0.5 || r.right > vw + 0.5;
          if (box) {
            bad = bad || r.left < box.left - 0.5 || r.right > box.right + 0.5;
            if (!scrolled) { bad = bad || r.top < box.top - 0.5 || r.bottom > box.bottom + 0.5; }
          }
          if (bad) { cut.push({ text: node.textContent.slice(0, 60), rect: page(r), box: box ? page(box) : null }); }
        });
      }
      out.texts = texts;
      out.cut = cut.slice(0, 20);
      out.cut_count = cut.length;
      var shown = function (sel) { var e = document.querySelector(sel); return e ? e.getBoundingClientRect().width > 0 : null; };
      out.units = {
        plot_deg: shown('svg.plot tspan.deg'), plot_rad: shown('svg.plot tspan.rad'),
        table_deg: shown('table.peaks .deg'), table_rad: shown('table.peaks .rad')
      };
      out.summary = Array.prototype.map.call(document.querySelectorAll('#summary tr'), function (tr) {
        return [tr.cells[0] ? tr.cells[0].textContent : '', tr.cells[1] ? tr.cells[1].textContent : ''];
      });
      // The current event is named: the middle of the replay.
      setFrame(Math.floor(D.times.length / 2));
      out.event_at_middle = { time: D.times[frame], name: eventName.textContent };
      setFrame(0);
      out.event_at_start = eventName.textContent;
    } catch (e) {
      window.__errors.push('measure: ' + e);
    }
    out.errors = window.__errors.slice();
    document.getElementById('selftest').textContent = 'MEASURE ' + JSON.stringify(out);
  }
  if (window.location.hash === '#measure') { measure(); }
})();
