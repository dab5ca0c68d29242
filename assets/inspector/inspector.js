// The Inspector of report.html (src/inspector): decodes the embedded race,
// draws the track and the field, and links the timeline, the runner panel,
// the factor arrows, the plots and the page's address (#t=5.00&runner=3).
(function () {
  'use strict';
  var body = document.body;
  var meta = JSON.parse(document.getElementById('gi-meta').textContent);
  var R = meta.boxes.length, N = meta.rows, C = meta.columns.length;
  var D = null;
  var col = {};
  meta.columns.forEach(function (c, i) { col[c] = i; });
  var FACTOR_COLOURS = ['#e6194b', '#3cb44b', '#ffe119', '#4363d8', '#f58231', '#911eb4', '#46f0f0',
    '#f032e6', '#bcf60c', '#fabebe', '#008080', '#e6beff', '#9a6324', '#fffac8', '#800000', '#aaffc3'];
  var KIND_COLOURS = {};
  meta.kind_colours.forEach(function (kc) { KIND_COLOURS[kc[0]] = kc[1]; });
  var S = { row: 0, sel: -1, also: [], playing: false, speed: 1, follow: false, perceived: false, view: null, on: meta.factors.map(function () { return true; }), note: '' };
  var $ = function (id) { return document.getElementById(id); };
  var canvas = $('gi-canvas'), ctx = canvas.getContext('2d');

  function v(name, r, i) { return D[(col[name] * R + r) * N + i]; }
  function factor(f, r, i) {
    var c = meta.factors[f];
    return [D[(col[c + '_x'] * R + r) * N + i], D[(col[c + '_y'] * R + r) * N + i]];
  }
  // An element built by the DOM: attributes set one by one and children
  // (a string is a text node), so no text ever reaches the page as markup.
  function el(tag, attrs, kids) {
    var e = document.createElement(tag);
    Object.keys(attrs || {}).forEach(function (k) {
      if (k === 'style') e.style.cssText = attrs[k]; else e.setAttribute(k, attrs[k]);
    });
    (kids || []).forEach(function (c) { e.appendChild(typeof c === 'string' ? document.createTextNode(c) : c); });
    return e;
  }
  function fill(parent, kids) {
    parent.textContent = '';
    kids.forEach(function (c) { parent.appendChild(c); });
  }
  // What was wrong with the page's address (a deep link), shown on the page.
  var linkProblems = [];
  function said(msg) { linkProblems.push(msg); }
  function short(s) { s = String(s); return s.length > 40 ? s.slice(0, 40) + '...' : s; }
  function unescapeLink(text, what) {
    try { return decodeURIComponent(text); } catch (e) {
      said(what + ': `' + short(text) + '` is not valid percent-encoding; ignored.');
      return null;
    }
  }
  function showLink() {
    var m = $('gi-link');
    m.textContent = linkProblems.length ? 'This link: ' + linkProblems.join(' ') : '';
    m.hidden = !linkProblems.length;
    if (linkProblems.length) body.setAttribute('data-link-problems', String(linkProblems.length)); else body.removeAttribute('data-link-problems');
  }

  // To 2 decimals, a negative that rounds to zero as 0.00.
  function fixed(x) { if (!isFinite(x)) return '-'; var s = x.toFixed(2); return s === '-0.00' ? '0.00' : s; }

  function decode() {
    var text = $('gi-data').textContent.trim();
    var bin = atob(text), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('deflate'));
    return new Response(stream).arrayBuffer().then(function (buf) {
      var d = new Int32Array(buf), out = new Float64Array(d.length);
      for (var k = 0; k < C * R; k++) {
        var acc = 0, o = k * N;
        for (var j = 0; j < N; j++) { acc = (acc + d[o + j]) | 0; out[o + j] = acc / 1e6; }
      }
      return out;
    });
  }

  // The view: a pixel is (ox + x * scale, oy - y * scale).
  function fit() {
    var xs = [], ys = [];
    meta.rails[1].forEach(function (p) { xs.push(p[0]); ys.push(p[1]); });
    var x0 = Math.min.apply(null, xs), x1 = Math.max.apply(null, xs);
    var y0 = Math.min.apply(null, ys), y1 = Math.max.apply(null, ys);
    var m = 20, scale = Math.min((canvas.width - 2 * m) / (x1 - x0), (canvas.height - 2 * m) / (y1 - y0));
    S.view = { scale: scale, ox: canvas.width / 2 - scale * (x0 + x1) / 2, oy: canvas.height / 2 + scale * (y0 + y1) / 2 };
    S.fitScale = scale;
  }
  function px(x, y) { return [S.view.ox + x * S.view.scale, S.view.oy - y * S.view.scale]; }
  function zoom(k, cx, cy) {
    var w = S.view;
    w.ox = cx - (cx - w.ox) * k; w.oy = cy - (cy - w.oy) * k; w.scale *= k;
    draw();
  }
  // The zoom buttons (and do=zoom): about the chosen runner, brought to
  // the canvas's centre, else about the centre; not into the infield.
  function zoomButton(k) {
    if (S.sel >= 0) {
      var p = px(v('x', S.sel, S.row), v('y', S.sel, S.row));
      S.view.ox += canvas.width / 2 - p[0]; S.view.oy += canvas.height / 2 - p[1];
    }
    zoom(k, canvas.width / 2, canvas.height / 2);
  }
  function keepInView() {
    if (!S.follow || S.sel < 0) return;
    var p = px(v('x', S.sel, S.row), v('y', S.sel, S.row));
    S.view.ox += canvas.width / 2 - p[0]; S.view.oy += canvas.height / 2 - p[1];
  }

  function path(points) {
    ctx.beginPath();
    points.forEach(function (p, i) { var q = px(p[0], p[1]); if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
    ctx.closePath();
  }
  function arrow(x, y, dx, dy, colour, dash) {
    // px per m/s at the fitted view, growing with the zoom so an arrow
    // keeps its size against the runner's body.
    var a = px(x, y), k = (Number($('gi-scale').value) || 0) * (S.view.scale / (S.fitScale || S.view.scale));
    var b = [a[0] + dx * k, a[1] - dy * k];
    ctx.strokeStyle = colour; ctx.fillStyle = colour; ctx.lineWidth = 2; ctx.setLineDash(dash ? [5, 3] : []);
    ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke(); ctx.setLineDash([]);
    var ang = Math.atan2(b[1] - a[1], b[0] - a[0]), h = 7;
    ctx.beginPath(); ctx.moveTo(b[0], b[1]);
    ctx.lineTo(b[0] - h * Math.cos(ang - 0.4), b[1] - h * Math.sin(ang - 0.4));
    ctx.lineTo(b[0] - h * Math.cos(ang + 0.4), b[1] - h * Math.sin(ang + 0.4));
    ctx.closePath(); ctx.fill();
  }
  function runnerRadius() { return Math.max(5, meta.radius * S.view.scale); }

  // Whom runner r perceived at row i (runners.csv's `perceived`, a bit per
  // box), as runner indices.
  function perceivedOf(r, i) {
    if (col.perceived === undefined) return [];
    var mask = Math.round(v('perceived', r, i) * 1e6), out = [];
    for (var q = 0; q < R; q++) {
      var b = meta.boxes[q];
      if (q !== r && b >= 1 && b <= 31 && (mask & (1 << (b - 1)))) out.push(q);
    }
    return out;
  }
  // Where a runner perceives runner q at row i: where q was a perception
  // delay ago (less at the start, before that much race), carried forward
  // at its velocity then, from the latest kept row at or before that time.
  function perceivedAt(q, i) {
    var lag = Math.min(meta.perception_delay, meta.times[i] - meta.times[0]), t = meta.times[i] - lag, j = i;
    while (j > 0 && meta.times[j] > t + 1e-9) j--;
    var dt = meta.times[i] - meta.times[j];
    return [v('x', q, j) + v('vx', q, j) * dt, v('y', q, j) + v('vy', q, j) * dt];
  }
  function drawPerceived(r, i, rad) {
    var a = px(v('x', r, i), v('y', r, i)), drawn = [];
    ctx.strokeStyle = '#ff00ff'; ctx.lineWidth = 2; ctx.setLineDash([4, 3]);
    perceivedOf(r, i).forEach(function (q) {
      var e = perceivedAt(q, i), b = px(e[0], e[1]);
      drawn.push(meta.boxes[q] + ':' + e[0].toFixed(3) + ':' + e[1].toFixed(3));
      ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke();
      ctx.beginPath(); ctx.arc(b[0], b[1], rad, 0, 2 * Math.PI); ctx.stroke();
    });
    ctx.setLineDash([]);
    // What was drawn, box:x:y in m, for a test to read.
    canvas.setAttribute('data-perceived', drawn.join(' '));
  }

  function draw() {
    keepInView();
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = '#2e6b30'; ctx.fillRect(0, 0, canvas.width, canvas.height);
    path(meta.rails[1]); ctx.fillStyle = '#c8a46e'; ctx.fill();
    path(meta.rails[0]); ctx.fillStyle = '#3f8a41'; ctx.fill();
    ctx.lineWidth = 2; ctx.strokeStyle = '#ffffff'; path(meta.rails[0]); ctx.stroke(); path(meta.rails[1]); ctx.stroke();
    var lure = meta.lure[S.row];
    if (lure && isFinite(lure[0])) {
      var l = px(lure[0], lure[1]);
      ctx.fillStyle = '#ffffff'; ctx.fillRect(l[0] - 4, l[1] - 4, 8, 8);
    }
    var rad = runnerRadius();
    for (var r = 0; r < R; r++) {
      var p = px(v('x', r, S.row), v('y', r, S.row));
      ctx.beginPath(); ctx.arc(p[0], p[1], rad, 0, 2 * Math.PI);
      ctx.fillStyle = meta.rugs[r][0]; ctx.fill();
      var picked = r === S.sel, involved = S.also.indexOf(r) >= 0;
      ctx.lineWidth = picked || involved ? 3 : 1; ctx.strokeStyle = picked ? '#ff9900' : (involved ? '#00e5ff' : '#000000'); ctx.stroke();
      ctx.fillStyle = meta.rugs[r][1]; ctx.font = 'bold ' + Math.round(rad * 1.3) + 'px sans-serif';
      ctx.textAlign = 'center'; ctx.textBaseline = 'middle'; ctx.fillText(String(meta.boxes[r]), p[0], p[1] + 0.5);
    }
    if (S.sel >= 0) {
      var x = v('x', S.sel, S.row), y = v('y', S.sel, S.row), sx = 0, sy = 0;
      meta.factors.forEach(function (_, f) {
        var d = factor(f, S.sel, S.row);
        if (!S.on[f]) return;
        sx += d[0]; sy += d[1];
        arrow(x, y, d[0], d[1], FACTOR_COLOURS[f % FACTOR_COLOURS.length], false);
      });
      arrow(x, y, sx, sy, '#000000', true);
      if (S.perceived) drawPerceived(S.sel, S.row, rad);
    }
    canvas.setAttribute('data-view', [S.view.scale, S.view.ox, S.view.oy].join(' '));
    clock(); panel(); plots();
  }

  function clock() {
    var i = S.row, sec = meta.sections[v('section', 0, i)] || '';
    var who = S.sel >= 0 ? meta.sections[v('section', S.sel, i)] : sec;
    $('gi-clock').textContent = 't ' + meta.times[i].toFixed(2) + ' s, tick ' + meta.ticks[i] + ', ' + (who || '');
    $('gi-slider').value = String(i);
  }

  // Running order at this tick: finished runners by their places, then by distance run.
  function placeNow(r) {
    var key = function (q) {
      var done = v('finished', q, S.row) > 0.5 && meta.places[q];
      return done ? -1e9 + meta.places[q] : (v('fell', q, S.row) > 0.5 ? 1e9 : -v('distance', q, S.row));
    };
    var me = key(r), ahead = 0;
    for (var q = 0; q < R; q++) if (q !== r && (key(q) < me || (key(q) === me && q < r))) ahead++;
    return ahead + 1;
  }

  function panel() {
    var box = $('gi-panel');
    if (S.sel < 0) { fill(box, [el('p', {}, ['Click a runner, or pick it above.'])]); return; }
    var r = S.sel, i = S.row, rows = [];
    var status = v('fell', r, i) > 0.5 ? 'fell' : (v('finished', r, i) > 0.5 ? 'finished' : 'running');
    var field = function (k, label, text) {
      rows.push(el('tr', {}, [el('td', { 'class': 'gi-k' }, [label]), el('td', { 'data-field': k }, [String(text)])]));
    };
    field('box', 'box', String(meta.boxes[r]) + (meta.names[r] ? ' (' + meta.names[r] + ')' : ''));
    field('t', 'time (s)', meta.times[i].toFixed(2));
    field('tick', 'tick', String(meta.ticks[i]));
    field('x', 'x (m)', fixed(v('x', r, i)));
    field('y', 'y (m)', fixed(v('y', r, i)));
    field('speed', 'speed (m/s)', fixed(v('speed', r, i)));
    field('heading', 'heading (rad)', fixed(v('heading', r, i)));
    field('yaw_rate', 'yaw rate (rad/s)', fixed(v('yaw_rate', r, i)));
    field('lateral_jerk', 'lateral jerk (m/s^3)', fixed(v('lateral_jerk', r, i)));
    field('distance', 'distance run (m)', fixed(v('distance', r, i)));
    field('rail_offset', 'rail offset (m)', fixed(v('rail_offset', r, i)));
    field('section', 'section', meta.sections[v('section', r, i)] || '');
    field('style', 'style', meta.styles[r] || '');
    field('place', 'place now', String(placeNow(r)) + (meta.places[r] ? ' (finished ' + meta.places[r] + ')' : ''));
    field('status', 'status', status);
    var seen = perceivedOf(r, i);
    field('perceived', 'perceives', seen.length ? seen.map(function (q) { return 'box ' + meta.boxes[q]; }).join(', ') : 'none');
    if (S.also.length) field('with', 'incident with', S.also.map(function (q) { return 'box ' + meta.boxes[q]; }).join(', '));
    var head = ['', 'factor', 'x (m/s)', 'y (m/s)', '|a| (m/s^2)'].map(function (t) { return el('th', {}, [t]); });
    var f = [el('tr', {}, head)], sx = 0, sy = 0;
    meta.factors.forEach(function (name, k) {
      var d = factor(k, r, i);
      if (S.on[k]) { sx += d[0]; sy += d[1]; }
      var cb = el('input', S.on[k] ? { type: 'checkbox', 'data-factor': String(k), checked: '' } : { type: 'checkbox', 'data-factor': String(k) });
      cb.addEventListener('change', function () { S.on[k] = cb.checked; draw(); });
      var swatch = el('i', { 'class': 'gi-sw', style: 'background:' + FACTOR_COLOURS[k % FACTOR_COLOURS.length] });
      f.push(el('tr', {}, [el('td', {}, [cb]), el('td', { 'class': 'gi-k' }, [swatch, String(name)]),
        el('td', { 'data-factor-x': String(name) }, [fixed(d[0])]), el('td', { 'data-factor-y': String(name) }, [fixed(d[1])]),
        el('td', {}, [fixed(Math.hypot(d[0], d[1]) / meta.dt)])]));
    });
    f.push(el('tr', {}, [el('td'), el('td', { 'class': 'gi-k' }, [el('b', {}, ['sum']), ' (dashed arrow)']),
      el('td', { 'data-field': 'sum_x' }, [fixed(sx)]), el('td', { 'data-field': 'sum_y' }, [fixed(sy)]),
      el('td', {}, [fixed(Math.hypot(sx, sy) / meta.dt)])]));
    var every = meta.record_every * meta.every, kids = [el('table', {}, rows)];
    if (every > 1) kids.push(el('p', { 'class': 'gi-note' }, ['Rows are ' + every + ' ticks apart: the sum is the velocity change of one tick, the recorded one, not of the ' + every + ' between rows.']));
    if (S.note) kids.push(el('p', { 'class': 'gi-note', id: 'gi-snap' }, [S.note]));
    kids.push(el('p', {}, ['Velocity change this tick by factor and correction, m/s (their sum is the change of velocity; |a| is it over dt):']));
    kids.push(el('table', {}, f));
    fill(box, kids);
  }

  function plot(id, name, unit) {
    var c = $(id), g = c.getContext('2d');
    g.setTransform(1, 0, 0, 1, 0, 0); g.fillStyle = '#ffffff'; g.fillRect(0, 0, c.width, c.height);
    g.fillStyle = '#000000'; g.font = '12px sans-serif'; g.textAlign = 'left'; g.textBaseline = 'top';
    if (S.sel < 0) { g.fillText(name + ': pick a runner', 8, 6); return; }
    var lo = Infinity, hi = -Infinity;
    for (var i = 0; i < N; i++) { var y = v(name, S.sel, i); if (isFinite(y)) { lo = Math.min(lo, y); hi = Math.max(hi, y); } }
    if (!(hi > lo)) { hi = lo + 1; }
    var m = 22, w = c.width - 2 * m, h = c.height - 2 * m;
    g.strokeStyle = meta.rugs[S.sel][0] === '#f5f5f5' ? '#777777' : meta.rugs[S.sel][0]; g.lineWidth = 1.5; g.beginPath();
    for (var j = 0; j < N; j++) {
      var X = m + w * j / Math.max(1, N - 1), Y = m + h * (1 - (v(name, S.sel, j) - lo) / (hi - lo));
      if (j) g.lineTo(X, Y); else g.moveTo(X, Y);
    }
    g.stroke();
    var cx = m + w * S.row / Math.max(1, N - 1);
    g.strokeStyle = '#000000'; g.beginPath(); g.moveTo(cx, m); g.lineTo(cx, m + h); g.stroke();
    g.fillText(name.replace('_', ' ') + ' (' + unit + ') of box ' + meta.boxes[S.sel] + ': ' + fixed(v(name, S.sel, S.row)) +
      '  [' + fixed(lo) + ', ' + fixed(hi) + ']', 8, 4);
  }
  function plots() { plot('gi-plot-speed', 'speed', 'm/s'); plot('gi-plot-yaw', 'yaw_rate', 'rad/s'); }

  function nearestRow(t) {
    var best = 0;
    for (var i = 1; i < N; i++) if (Math.abs(meta.times[i] - t) < Math.abs(meta.times[best] - t)) best = i;
    return best;
  }
  function setRow(i, why) {
    S.row = Math.max(0, Math.min(N - 1, i));
    S.note = why || '';
    draw(); link();
  }
  function select(r, also) {
    S.sel = r;
    S.also = also || [];
    document.querySelectorAll('#gi-runners button').forEach(function (b, k) { b.classList.toggle('gi-on', k === r); });
    draw(); link();
  }
  function link() {
    var h = '#t=' + meta.times[S.row].toFixed(2) + (S.sel >= 0 ? '&runner=' + meta.boxes[S.sel] : '');
    if (location.hash !== h && history.replaceState) history.replaceState(null, '', h);
  }
  // The address's t= and runner= (a colleague's link, or typed): a bad
  // escape, a value that is no number, a runner not in the race or a time
  // outside it is said on the page; a time outside the race is clamped.
  function fromLink() {
    linkProblems = [];
    var q = {};
    location.hash.replace(/^#/, '').split('&').forEach(function (kv) {
      var at = kv.indexOf('='), k = at < 0 ? kv : kv.slice(0, at);
      if (!k || k === 'do') return;
      var d = unescapeLink(at < 0 ? '' : kv.slice(at + 1), k);
      if (d !== null) q[k] = d;
    });
    if (q.runner !== undefined) {
      var k = q.runner === '' ? -1 : meta.boxes.indexOf(Number(q.runner));
      if (k >= 0) S.sel = k; else said('runner=' + short(q.runner) + ' is not a box of this race (' + meta.boxes.join(', ') + ').');
    }
    if (q.t !== undefined) {
      var t = Number(q.t), lo = meta.times[0], hi = meta.times[N - 1];
      if (q.t === '' || !isFinite(t)) {
        said('t=' + short(q.t) + ' is not a time in seconds.');
      } else {
        if (t < lo || t > hi) said('t=' + short(q.t) + ' s is outside the race (' + lo.toFixed(2) + ' to ' + hi.toFixed(2) + ' s): clamped.');
        var tc = Math.max(lo, Math.min(hi, t)), i = nearestRow(tc);
        S.row = i;
        S.note = Math.abs(meta.times[i] - tc) > 5e-7 ? 't = ' + tc + ' s is not a recorded tick: showing the nearest, tick ' + meta.ticks[i] +
          ' (t = ' + meta.times[i].toFixed(4) + ' s)' : '';
      }
    }
  }

  function controls() {
    var slider = $('gi-slider');
    slider.max = String(N - 1);
    slider.addEventListener('input', function () { setRow(Number(slider.value)); });
    $('gi-back').addEventListener('click', function () { setRow(S.row - 1); });
    $('gi-fwd').addEventListener('click', function () { setRow(S.row + 1); });
    $('gi-play').addEventListener('click', toggle);
    $('gi-speed').addEventListener('change', function () { S.speed = Number($('gi-speed').value); });
    $('gi-scale').addEventListener('input', draw);
    $('gi-zoom-in').addEventListener('click', function () { zoomButton(1.25); });
    $('gi-zoom-out').addEventListener('click', function () { zoomButton(0.8); });
    $('gi-fit').addEventListener('click', function () { fit(); draw(); });
    $('gi-follow').addEventListener('change', function () { S.follow = $('gi-follow').checked; draw(); });
    $('gi-perceived').addEventListener('change', function () { S.perceived = $('gi-perceived').checked; draw(); });
    document.addEventListener('keydown', function (e) {
      var tag = (e.target && e.target.tagName) || '';
      if (tag === 'INPUT' && e.target.type !== 'range' || tag === 'SELECT') return;
      if (e.key === 'ArrowLeft') { setRow(S.row - 1); e.preventDefault(); }
      else if (e.key === 'ArrowRight') { setRow(S.row + 1); e.preventDefault(); }
      else if (e.key === ' ') { toggle(); e.preventDefault(); }
    });
    var drag = null;
    canvas.addEventListener('mousedown', function (e) { drag = { x: e.offsetX, y: e.offsetY, moved: false }; });
    canvas.addEventListener('mousemove', function (e) {
      if (!drag) return;
      var dx = e.offsetX - drag.x, dy = e.offsetY - drag.y;
      if (Math.abs(dx) + Math.abs(dy) > 2) drag.moved = true;
      if (drag.moved) { S.view.ox += dx; S.view.oy += dy; drag.x = e.offsetX; drag.y = e.offsetY; draw(); }
    });
    canvas.addEventListener('mouseup', function (e) { if (drag && !drag.moved) pick(e.offsetX, e.offsetY); drag = null; });
    canvas.addEventListener('wheel', function (e) { e.preventDefault(); zoom(e.deltaY < 0 ? 1.15 : 1 / 1.15, e.offsetX, e.offsetY); }, { passive: false });
    ['gi-plot-speed', 'gi-plot-yaw'].forEach(function (id) {
      $(id).addEventListener('click', function (e) {
        var c = $(id), m = 22, f = (e.offsetX - m) / (c.width - 2 * m);
        setRow(Math.round(Math.max(0, Math.min(1, f)) * (N - 1)));
      });
    });
  }
  function pick(x, y) {
    var best = -1, bestD = Math.max(12, runnerRadius() + 4);
    for (var r = 0; r < R; r++) {
      var p = px(v('x', r, S.row), v('y', r, S.row)), d = Math.hypot(p[0] - x, p[1] - y);
      if (d <= bestD) { best = r; bestD = d; }
    }
    if (best >= 0) select(best);
  }
  var last = null;
  function toggle() {
    S.playing = !S.playing;
    $('gi-play').textContent = S.playing ? 'pause' : 'play';
    last = null;
    if (S.playing) requestAnimationFrame(step);
  }
  function step(now) {
    if (!S.playing) return;
    if (last !== null) {
      var t = meta.times[S.row] + (now - last) / 1000 * S.speed, i = S.row;
      while (i < N - 1 && meta.times[i + 1] <= t) i++;
      if (i !== S.row) setRow(i);
      if (i >= N - 1) { toggle(); return; }
    }
    last = now;
    requestAnimationFrame(step);
  }

  function runnerButtons() {
    fill($('gi-runners'), meta.boxes.map(function (b, r) {
      var button = el('button', { 'data-runner': String(r), style: 'background:' + meta.rugs[r][0] + ';color:' + meta.rugs[r][1],
        title: String(meta.names[r] || ('box ' + b)) }, [String(b)]);
      button.addEventListener('click', function () { select(r); });
      return button;
    }));
  }
  function marks() {
    var kinds = {};
    fill($('gi-marks'), meta.events.map(function (e, k) {
      kinds[e.kind] = true;
      var i = nearestTick(e.tick), left = 100 * i / Math.max(1, N - 1);
      var button = el('button', { 'data-event': String(k), 'class': 'gi-mark gi-' + e.kind, style: 'left:' + left.toFixed(3) + '%;background:' + KIND_COLOURS[e.kind],
        title: e.kind + ' at ' + e.t.toFixed(2) + ' s: box ' + e.boxes.join(' and ') });
      button.addEventListener('click', function () {
        S.row = nearestTick(e.tick);
        var involved = e.boxes.map(function (b) { return meta.boxes.indexOf(b); });
        select(involved[0], involved.slice(1));
      });
      return button;
    }));
    fill($('gi-mark-legend'), Object.keys(kinds).map(function (k) {
      return el('span', {}, [el('i', { style: 'background:' + KIND_COLOURS[k] }), String(k)]);
    }));
  }
  function nearestTick(tick) {
    var best = 0;
    for (var i = 1; i < N; i++) if (Math.abs(meta.ticks[i] - tick) < Math.abs(meta.ticks[best] - tick)) best = i;
    return best;
  }

  // Actions from the address, run through the same handlers as a user's
  // input (`#t=5&runner=3&do=click:120:80,key:ArrowRight,mark:0,slider:40,
  // follow,zoom:3,perceived`):
  // a colleague's link can replay steps, and a headless browser test drives
  // the page with them.
  // Each value is checked: a bad escape, a number that is none, an
  // unknown action or key is said on the page and skipped; counts and
  // positions are clamped (at most 40 zoom or follow steps, a click inside
  // the canvas, the slider within the race), so no link freezes the tab.
  var MAX_STEPS = 40;
  function count(text, what) {
    if (text === undefined || text === '') return 1;
    var n = Number(text);
    if (!isFinite(n) || n < 1) { said(what + ':' + short(text) + ' is not a count of 1 or more; skipped.'); return 0; }
    if (n > MAX_STEPS) { said(what + ':' + short(text) + ' clamped to ' + MAX_STEPS + '.'); return MAX_STEPS; }
    return Math.floor(n);
  }
  function action(p) {
    if (p[0] === 'click') {
      var cx = Number(p[1]), cy = Number(p[2]);
      if (p[1] === undefined || p[2] === undefined || !isFinite(cx) || !isFinite(cy)) { said('click:' + short(p.slice(1).join(':')) + ' is not x:y in pixels; skipped.'); return; }
      var rect = canvas.getBoundingClientRect();
      var x = rect.left + Math.max(0, Math.min(rect.width, cx)), y = rect.top + Math.max(0, Math.min(rect.height, cy));
      ['mousedown', 'mouseup'].forEach(function (type) {
        canvas.dispatchEvent(new MouseEvent(type, { clientX: x, clientY: y, bubbles: true }));
      });
    } else if (p[0] === 'key') {
      if (['ArrowLeft', 'ArrowRight', 'Space'].indexOf(p[1]) < 0) { said('key:' + short(p[1]) + ' is not ArrowLeft, ArrowRight or Space; skipped.'); return; }
      document.dispatchEvent(new KeyboardEvent('keydown', { key: p[1] === 'Space' ? ' ' : p[1], bubbles: true }));
    } else if (p[0] === 'mark') {
      var m = Number(p[1]);
      if (!(m >= 0 && m < meta.events.length && Math.floor(m) === m)) { said('mark:' + short(p[1]) + ' is not an incident of this race (0 to ' + (meta.events.length - 1) + '); skipped.'); return; }
      $('gi-marks').children[m].click();
    } else if (p[0] === 'zoom' || p[0] === 'follow') {
      for (var k = 0, n = count(p[1], p[0]); k < n; k++) $(p[0] === 'zoom' ? 'gi-zoom-in' : 'gi-follow').click();
    } else if (p[0] === 'perceived') {
      if (!$('gi-perceived').checked) $('gi-perceived').click();
    } else if (p[0] === 'slider') {
      var at = Number(p[1]);
      if (p[1] === undefined || p[1] === '' || !isFinite(at)) { said('slider:' + short(p[1]) + ' is not a row; skipped.'); return; }
      var sl = $('gi-slider');
      sl.value = String(Math.max(0, Math.min(N - 1, Math.round(at)))); sl.dispatchEvent(new Event('input', { bubbles: true }));
    } else {
      said('`' + short(p[0]) + '` is not an action (click, key, mark, zoom, follow, perceived, slider); skipped.');
    }
  }
  // Every do= of the link, in order; its steps separated by commas (a `;`
  // is said on the page, not taken for a separator).
  function actions(all) {
    var steps = 0;
    all.forEach(function (m) {
      var text = unescapeLink(m, 'do');
      if (text === null) return;
      if (text.indexOf(';') >= 0) said('do= steps are separated by commas, not `;`: ' + short(text) + ' was read as one step.');
      text.split(',').forEach(function (a) {
        if (++steps > 200) return;
        try { action(a.split(':')); } catch (e) { said('do=' + short(a) + ' failed: ' + short(e)); }
      });
    });
    if (steps > 200) said('do= has ' + steps + ' steps: the first 200 were run.');
  }

  var todo = [], re = /(?:^#|&)do=([^&]*)/g, found;
  while ((found = re.exec(location.hash)) !== null) todo.push(found[1]);
  // A link that asks for a time, a runner or steps opens at the Inspector.
  var deep = /(?:^#|&)(t|runner|do)=/.test(location.hash);
  decode().then(function (d) {
    D = d;
    fit(); runnerButtons(); marks(); controls(); fromLink();
    if (S.sel >= 0) select(S.sel); else draw();
    actions(todo);
    showLink();
    // Only when the canvas is not wholly in the window already (a report
    // with its video above the Inspector).
    var cr = canvas.getBoundingClientRect();
    if (deep && (cr.top < 0 || cr.bottom > window.innerHeight)) {
      var h = document.getElementById('inspector'); if (h && h.scrollIntoView) h.scrollIntoView();
    }
    body.setAttribute('data-scroll', [window.scrollX, window.scrollY].join(' '));
    var rect = canvas.getBoundingClientRect();
    body.setAttribute('data-canvas-rect', [rect.left + window.scrollX, rect.top + window.scrollY].join(' '));
    window.addEventListener('hashchange', function () { fromLink(); showLink(); select(S.sel); });
    body.setAttribute('data-inspector-ready', '1');
    body.setAttribute('data-inspector-ms', String(Math.round(performance.now())));
    body.setAttribute('data-errors', String(window.__errors || 0));
  }).catch(function (e) {
    body.setAttribute('data-inspector-error', String(e));
    window.__errors = (window.__errors || 0) + 1;
    body.setAttribute('data-errors', String(window.__errors));
  });
})();
