(function () {
  'use strict';
  var D = JSON.parse(document.getElementById('viewer-data').textContent);
  // The SVG namespace, from an inline <svg> of the page (no URL written in the page).
  var NS = document.getElementById('viewer-stick-0').namespaceURI;
  var COLORS = { nominal: '#1f77b4', optimal: '#d62728' };
  var walks = D.walks, w0 = walks[0];
  var slider = document.getElementById('viewer-slider');
  var tEnd = w0.series.t[w0.series.t.length - 1];
  var view = [w0.series.t[0], tEnd];
  var cur = 0;
  function el(tag, attrs, parent) {
    var e = document.createElementNS(NS, tag);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (parent) parent.appendChild(e);
    return e;
  }
  function fmt(v) {
    if (v === null || !isFinite(v)) return 'n/a';
    return Math.abs(v) >= 100 ? Math.round(v).toLocaleString('en-US') : v.toPrecision(4);
  }
  function nearest(frames, t) {
    var best = 0;
    for (var i = 1; i < frames.length; i++) if (Math.abs(frames[i].t - t) < Math.abs(frames[best].t - t)) best = i;
    return best;
  }
  // The stick panels share one world window (the walks' body bounding box with a margin), x right, z up.
  var bb = D.bbox, pad = 0.15 * Math.max(bb[1] - bb[0], bb[3] - bb[2]);
  var win = [bb[0] - pad, bb[1] + pad, bb[2] - pad, bb[3] + pad];
  // Each panel follows its robot: a square window of the walks' body height, centred on the frame's body.
  function drawStick(k, f, w) {
    var svg = document.getElementById('viewer-stick-' + k), h = win[3] - win[2];
    var xs = [];
    f.seg.forEach(function (s) { xs.push(s[0], s[2]); });
    var cx = xs.length ? 0.5 * (Math.min.apply(null, xs) + Math.max.apply(null, xs)) : 0.5 * (win[0] + win[1]);
    svg.setAttribute('viewBox', [cx - h / 2, -win[3], h, h].join(' '));
    svg.setAttribute('aria-label', w.posture + ' walk at t = ' + f.t + ' s');
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    var lw = 0.006 * h;
    var ground = D.terrain.map(function (p) { return p[0] + ',' + (-p[1]); });
    ground.push(D.terrain[D.terrain.length - 1][0] + ',' + (-win[2]), D.terrain[0][0] + ',' + (-win[2]));
    el('polygon', { points: ground.join(' '), fill: '#d9cbb5', stroke: '#8c7a5b', 'stroke-width': lw / 2 }, svg);
    f.frozen.forEach(function (s) {
      el('line', { x1: s[0], y1: -s[1], x2: s[2], y2: -s[3], stroke: '#ccc', 'stroke-width': lw }, svg);
    });
    f.seg.forEach(function (s) {
      el('line', { x1: s[0], y1: -s[1], x2: s[2], y2: -s[3], stroke: s[4] ? '#888' : '#222', 'stroke-width': lw,
        'stroke-linecap': 'round' }, svg);
    });
    f.ell.forEach(function (e) {
      if (!(e[2] > 0)) return;
      el('ellipse', { cx: e[0], cy: -e[1], rx: e[2], ry: Math.max(e[3], lw / 4), fill: COLORS[w.posture] || '#2ca02c',
        'fill-opacity': 0.25, stroke: COLORS[w.posture] || '#2ca02c', 'stroke-width': lw / 2,
        transform: 'rotate(' + (-e[4] * 180 / Math.PI) + ' ' + e[0] + ' ' + (-e[1]) + ')' }, svg);
    });
    var title = el('text', { x: cx - h / 2 + 0.03 * h, y: -win[3] + 0.07 * h, 'font-size': 0.05 * h }, svg);
    title.textContent = w.posture + ', DRMSI ' + fmt(f.drmsi);
  }
  // A time plot of one quantity for every walk, x = the zoom window, a cursor at the frame's time.
  function drawPlot(id, key, label, scaleBy) {
    var svg = document.getElementById(id), L = 60, B = 22, T = 26, H = 150;
    // Drawn at the element's own width, so that its text stays at its pixel size on a phone.
    var W = Math.max(280, Math.round(svg.getBoundingClientRect().width) || 600);
    svg.setAttribute('viewBox', '0 0 ' + W + ' ' + H);
    svg.setAttribute('aria-label', label + ' over time');
    while (svg.firstChild) svg.removeChild(svg.firstChild);
    var lo = Infinity, hi = -Infinity;
    walks.forEach(function (w) {
      w.series.t.forEach(function (t, i) {
        var v = w.series[key][i];
        if (t >= view[0] && t <= view[1] && v !== null) { lo = Math.min(lo, v * scaleBy); hi = Math.max(hi, v * scaleBy); }
      });
    });
    var log = key === 'drmsi' && lo > 0 && hi / lo > 20;
    var f = log ? function (v) { return Math.log(v) / Math.LN10; } : function (v) { return v; };
    if (!(hi > lo)) { hi = lo + 1; lo -= 1; }
    var X = function (t) { return L + (W - L - 8) * (t - view[0]) / (view[1] - view[0]); };
    var Y = function (v) { return T + (H - B - T) * (1 - (f(v) - f(lo)) / (f(hi) - f(lo))); };
    el('rect', { x: L, y: T, width: W - L - 8, height: H - B - T, fill: 'none', stroke: '#bbb' }, svg);
    [lo, hi].forEach(function (v) {
      var t = el('text', { x: L - 4, y: Y(v) + 4, 'font-size': 11, 'text-anchor': 'end' }, svg);
      t.textContent = fmt(v);
    });
    [view[0], view[1]].forEach(function (t, j) {
      var x = el('text', { x: X(t), y: H - 6, 'font-size': 11, 'text-anchor': j ? 'end' : 'start' }, svg);
      x.textContent = t.toFixed(2) + ' s';
    });
    var name = el('text', { x: L, y: 16, 'font-size': 13 }, svg);
    name.textContent = label + (log ? ' (log scale)' : '');
    walks.forEach(function (w) {
      var pts = [];
      w.series.t.forEach(function (t, i) {
        var v = w.series[key][i];
        if (t >= view[0] && t <= view[1] && v !== null) pts.push(X(t).toFixed(1) + ',' + Y(v * scaleBy).toFixed(1));
      });
      el('polyline', { points: pts.join(' '), fill: 'none', stroke: COLORS[w.posture] || '#2ca02c',
        'stroke-width': 1.4, 'stroke-dasharray': w.posture === 'nominal' ? '5 3' : '' }, svg);
    });
    var t = w0.frames[cur].t;
    if (t >= view[0] && t <= view[1]) {
      el('line', { x1: X(t), y1: T, x2: X(t), y2: H - B, stroke: '#000', 'stroke-width': 1, id: id + '-cursor' }, svg);
    }
  }
  function drawPlots() {
    drawPlot('viewer-plot-drmsi', 'drmsi', 'DRMSI (' + D.sigma_unit + '), nominal dashed, optimal solid', 1);
    drawPlot('viewer-plot-head', 'head_z', 'head height (mm)', 1000);
    drawPlot('viewer-plot-zmp', 'zmp_margin_mm', 'ZMP margin to the support edge (mm)', 1);
    document.getElementById('viewer-window').textContent = view[0].toFixed(2) + '–' + view[1].toFixed(2) + ' s';
  }
  function show(k) {
    cur = Math.max(0, Math.min(w0.frames.length - 1, k));
    var t = w0.frames[cur].t, parts = [];
    walks.forEach(function (w, j) {
      var f = w.frames[nearest(w.frames, t)];
      drawStick(j, f, w);
      parts.push(w.posture + ' <b id="viewer-drmsi-' + w.posture + '">' + fmt(f.drmsi) + '</b>');
    });
    document.getElementById('viewer-t').textContent = t.toFixed(2);
    document.getElementById('viewer-frame').textContent = (cur + 1) + ' of ' + w0.frames.length;
    document.getElementById('viewer-drmsi').innerHTML = 'DRMSI at this frame: ' + parts.join(', ');
    drawPlots();
  }
  function zoom(f) {
    var t = w0.frames[cur].t, half = 0.5 * (view[1] - view[0]) * f;
    half = Math.max(0.05, Math.min(half, 0.5 * (tEnd - w0.series.t[0])));
    view = [Math.max(w0.series.t[0], t - half), Math.min(tEnd, t + half)];
    drawPlots();
  }
  document.getElementById('viewer-caption').textContent = D.gain + ': the nominal and optimal walks side by side ' +
    'with their DRMEs (σ scaled by ' + D.scale.toPrecision(3) + ' m per ' + D.sigma_unit + '); drag the slider, ' +
    'or open this page with #t=SECONDS.';
  if (walks.length < 2) document.getElementById('viewer-stick-1').style.display = 'none';
  slider.max = w0.frames.length - 1;
  slider.addEventListener('input', function () { show(parseInt(slider.value, 10)); });
  document.getElementById('viewer-zoom-in').addEventListener('click', function () { zoom(0.5); });
  document.getElementById('viewer-zoom-out').addEventListener('click', function () { zoom(2); });
  document.getElementById('viewer-all').addEventListener('click', function () { view = [w0.series.t[0], tEnd]; drawPlots(); });
  document.getElementById('viewer-paper').addEventListener('click', function () { view = [2.76, 3.53]; drawPlots(); });
  function fromHash() {
    var m = /t=([0-9.]+)/.exec(location.hash);
    slider.value = m ? nearest(w0.frames, parseFloat(m[1])) : 0;
    slider.dispatchEvent(new Event('input'));
  }
  window.addEventListener('hashchange', fromHash);
  window.addEventListener('resize', drawPlots);
  fromHash();
})();
