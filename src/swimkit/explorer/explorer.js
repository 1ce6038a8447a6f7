// swimkit explorer: draw a closed loop in shape space, read its predicted displacement per cycle.
// Vanilla JavaScript and canvas, no network. The data (packed by swimkit.explorer.data.pack) is in
// the <script id="swimkit-data"> element. Splines: the library's not-a-knot bicubic spline on the
// shape grid (nodal second derivatives V_xx = S V from the packed matrix S) and the periodic cubic
// spline in the direction of the shape velocity (M = P y from the packed matrix P).
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("swimkit-data").textContent);
  var DEG = Math.PI / 180;
  var n = D.n, axis = D.axis_rad, lo = axis[0], hi = axis[n - 1], hstep = (hi - lo) / (n - 1);
  var rangeDeg = hi / DEG, boxDeg = D.joint_limit_deg;

  function decode(b64, type) {
    var bin = atob(b64), len = bin.length, bytes = new Uint8Array(len);
    for (var i = 0; i < len; i++) bytes[i] = bin.charCodeAt(i);
    return type === "f4" ? new Float32Array(bytes.buffer) : new Float64Array(bytes.buffer);
  }

  // ---- splines -------------------------------------------------------------------------------
  // Tables (V, Vxx, Vyy, Vxxyy) of a field V[(i n + j) c + k] with c components per grid point.
  function splineTables(V, c) {
    var S = decode(D.spline_S, "f8");
    var size = n * n * c, Vxx = new Float64Array(size), Vyy = new Float64Array(size), Vxxyy = new Float64Array(size);
    var i, j, m, k, s, a, b;
    for (i = 0; i < n; i++) for (m = 0; m < n; m++) {
      s = S[i * n + m]; if (s === 0) continue;
      for (j = 0; j < n; j++) {
        a = (i * n + j) * c; b = (m * n + j) * c;
        for (k = 0; k < c; k++) Vxx[a + k] += s * V[b + k];
      }
    }
    for (j = 0; j < n; j++) for (m = 0; m < n; m++) {
      s = S[j * n + m]; if (s === 0) continue;
      for (i = 0; i < n; i++) {
        a = (i * n + j) * c; b = (i * n + m) * c;
        for (k = 0; k < c; k++) { Vyy[a + k] += s * V[b + k]; Vxxyy[a + k] += s * Vxx[b + k]; }
      }
    }
    return { V: V, Vxx: Vxx, Vyy: Vyy, Vxxyy: Vxxyy, c: c };
  }

  function weights(x) {
    var i = Math.floor((x - lo) / hstep);
    if (i < 0) i = 0; if (i > n - 2) i = n - 2;
    var h = axis[i + 1] - axis[i], b = (x - axis[i]) / h, a = 1 - b;
    return { i: i, a: [a, b], c: [(a * a * a - a) * h * h / 6, (b * b * b - b) * h * h / 6] };
  }

  // Values (c,) of the spline at (x, y) rad, added into out with factor f.
  function splineEval(T, x, y, out) {
    var wx = weights(x), wy = weights(y), c = T.c, p, q, k, idx, w1, w2, w3, w4;
    for (k = 0; k < c; k++) out[k] = 0;
    for (p = 0; p < 2; p++) for (q = 0; q < 2; q++) {
      idx = ((wx.i + p) * n + (wy.i + q)) * c;
      w1 = wx.a[p] * wy.a[q]; w2 = wx.c[p] * wy.a[q]; w3 = wx.a[p] * wy.c[q]; w4 = wx.c[p] * wy.c[q];
      for (k = 0; k < c; k++)
        out[k] += w1 * T.V[idx + k] + w2 * T.Vxx[idx + k] + w3 * T.Vyy[idx + k] + w4 * T.Vxxyy[idx + k];
    }
    return out;
  }

  var conn = null, dir = null, P = null, dcount = 0;
  function ensureTables() {
    if (conn) return;
    conn = splineTables(decode(D.connection, "f8"), 6);
    if (D.directional) {
      dcount = D.directional.d;
      var v32 = decode(D.directional.velocity, "f4"), v = new Float64Array(v32.length);
      for (var i = 0; i < v.length; i++) v[i] = v32[i];
      dir = splineTables(v, dcount * 3);
      P = decode(D.directional.periodic_P, "f8");
    }
  }

  // Unit-speed body velocity X(alpha, phi) (3,) from the direction grid: periodic cubic spline in
  // phi over the full circle (X(phi + pi) = -X(phi)).
  var halfBuf = null;
  function directionalX(x, y, phi) {
    var m = 2 * dcount, h = Math.PI / dcount, out = [0, 0, 0];
    if (!halfBuf) halfBuf = new Float64Array(dcount * 3);
    splineEval(dir, x, y, halfBuf);
    var u = phi / h; u = u - m * Math.floor(u / m);
    var k = Math.floor(u); if (k >= m) k = m - 1;
    var b = u - k, a = 1 - b, k1 = (k + 1) % m, ca = (a * a * a - a) * h * h / 6, cb = (b * b * b - b) * h * h / 6;
    for (var j = 0; j < m; j++) {
      var w = ca * P[k * m + j] + cb * P[k1 * m + j];
      if (j === k) w += a; if (j === k1) w += b;
      if (w === 0) continue;
      var sgn = j < dcount ? 1 : -1, jj = (j % dcount) * 3;
      for (var r = 0; r < 3; r++) out[r] += w * sgn * halfBuf[jj + r];
    }
    return out;
  }

  // ---- prediction ----------------------------------------------------------------------------
  var GL = [[0.5 - Math.sqrt(0.15), 5 / 18], [0.5, 8 / 18], [0.5 + Math.sqrt(0.15), 5 / 18]];

  // Net motion per cycle of the closed polygon points_deg [[a1, a2], ...] (deg): line integral of
  // the connection and (granular) the direction-aware line integral, three Gauss-Legendre points
  // on every piece of a segment (pieces of at most half a grid cell). Units: BL and rad.
  function predict(pointsDeg) {
    var pts = (pointsDeg || []).map(function (p) { return [Number(p[0]), Number(p[1])]; });
    var res = { points: pts.length, displacement_bl: NaN, lateral_bl: NaN, rotation_rad: NaN, direction_aware: null,
                inside_grid: true, inside_box: true, max_abs_deg: 0 };
    pts.forEach(function (p) {
      var m = Math.max(Math.abs(p[0]), Math.abs(p[1]));
      if (!(m <= rangeDeg + 1e-9)) res.inside_grid = false;
      if (!(m <= boxDeg + 1e-9)) res.inside_box = false;
      if (m > res.max_abs_deg) res.max_abs_deg = m;
    });
    if (pts.length < 3 || !res.inside_grid) return res;
    ensureTables();
    var line = [0, 0, 0], da = [0, 0, 0], A = new Float64Array(6);
    for (var s = 0; s < pts.length; s++) {
      var p0 = pts[s], p1 = pts[(s + 1) % pts.length];
      var x0 = p0[0] * DEG, y0 = p0[1] * DEG, dx = (p1[0] - p0[0]) * DEG, dy = (p1[1] - p0[1]) * DEG;
      var len = Math.hypot(dx, dy); if (len === 0) continue;
      var phi = Math.atan2(dy, dx);
      // pieces no longer than half a grid cell along either axis, three Gauss points on each
      var pieces = Math.max(1, Math.ceil(Math.max(Math.abs(dx), Math.abs(dy)) / (0.5 * hstep)));
      for (var q = 0; q < pieces; q++) for (var g = 0; g < 3; g++) {
        var u = (q + GL[g][0]) / pieces, w = GL[g][1] / pieces;
        var x = x0 + u * dx, y = y0 + u * dy;
        splineEval(conn, x, y, A);
        for (var r = 0; r < 3; r++) line[r] += w * (A[2 * r] * dx + A[2 * r + 1] * dy);
        if (dir) { var X = directionalX(x, y, phi); for (r = 0; r < 3; r++) da[r] += w * len * X[r]; }
      }
    }
    res.displacement_bl = line[0]; res.lateral_bl = line[1]; res.rotation_rad = line[2];
    if (dir) res.direction_aware = { displacement_bl: da[0], lateral_bl: da[1], rotation_rad: da[2] };
    return res;
  }

  // ---- colours -------------------------------------------------------------------------------
  var RDBU = [[5, 48, 97], [33, 102, 172], [67, 147, 195], [146, 197, 222], [209, 229, 240], [247, 247, 247],
              [253, 219, 199], [244, 165, 130], [214, 96, 77], [178, 24, 43], [103, 0, 31]];
  function colour(t) { // t in [0, 1]
    t = Math.min(1, Math.max(0, t)) * (RDBU.length - 1);
    var i = Math.min(RDBU.length - 2, Math.floor(t)), f = t - i, a = RDBU[i], b = RDBU[i + 1];
    return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])];
  }
  function symmetricRange(key) { var r = D.image_ranges[key], m = Math.max(Math.abs(r[0]), Math.abs(r[1])); return m > 0 ? m : 1; }

  var imageCache = {};
  function fieldImage(key) { // n x n canvas: column i = alpha1_i, row n-1-j = alpha2_j
    if (imageCache[key]) return imageCache[key];
    var v = decode(D.images[key], "f4"), m = symmetricRange(key);
    var cv = document.createElement("canvas"); cv.width = n; cv.height = n;
    var ctx = cv.getContext("2d"), img = ctx.createImageData(n, n);
    for (var i = 0; i < n; i++) for (var j = 0; j < n; j++) {
      var c = colour(0.5 + 0.5 * v[i * n + j] / m), o = ((n - 1 - j) * n + i) * 4;
      img.data[o] = c[0]; img.data[o + 1] = c[1]; img.data[o + 2] = c[2]; img.data[o + 3] = 255;
    }
    ctx.putImageData(img, 0, 0);
    imageCache[key] = cv;
    return cv;
  }

  function fmt(v, digits) { return isFinite(v) ? Number(v).toPrecision(digits || 3) : "-"; }

  function drawColorbar(cv, key, unit) {
    var ctx = cv.getContext("2d"), W = cv.width, H = cv.height, top = 20, bottom = H - 40, x0 = 8, w = 16;
    var m = symmetricRange(key);
    ctx.clearRect(0, 0, W, H);
    for (var y = top; y <= bottom; y++) {
      var c = colour(1 - (y - top) / (bottom - top));
      ctx.fillStyle = "rgb(" + (c[0] | 0) + "," + (c[1] | 0) + "," + (c[2] | 0) + ")";
      ctx.fillRect(x0, y, w, 1);
    }
    ctx.strokeStyle = "#333"; ctx.strokeRect(x0, top, w, bottom - top);
    ctx.fillStyle = "#222"; ctx.font = "11px sans-serif"; ctx.textBaseline = "middle";
    [-1, -0.5, 0, 0.5, 1].forEach(function (f) {
      var y = top + (1 - (f + 1) / 2) * (bottom - top);
      ctx.fillRect(x0 + w, y, 4, 1);
      ctx.fillText(fmt(f * m, 2), x0 + w + 6, y);
    });
    ctx.textBaseline = "alphabetic";
    ctx.fillText(unit, 2, H - 12);
  }

  // ---- the main plot -------------------------------------------------------------------------
  var plot = document.getElementById("plot"), pctx = plot.getContext("2d");
  var M = { left: 56, top: 16, size: 500 };
  function toPx(p) { return [M.left + (p[0] + rangeDeg) / (2 * rangeDeg) * M.size, M.top + (rangeDeg - p[1]) / (2 * rangeDeg) * M.size]; }
  function toDeg(x, y) {
    var a1 = (x - M.left) / M.size * 2 * rangeDeg - rangeDeg, a2 = rangeDeg - (y - M.top) / M.size * 2 * rangeDeg;
    var c = function (v) { return Math.round(Math.min(rangeDeg, Math.max(-rangeDeg, v)) * 100) / 100; };
    return [c(a1), c(a2)];
  }

  var state = { points: [], closed: false, mode: "freehand", drawing: false, drag: -1, background: "height_x",
                gIndex: 0, showEmergent: true };
  var UNITS = { height_x: "BL/rad\u00b2", total_curvature_x: "BL/rad\u00b2", height_y: "BL/rad\u00b2",
                height_theta: "rad/rad\u00b2" };

  function path(ctx, pts, close) {
    ctx.beginPath();
    pts.forEach(function (p, i) { var q = toPx(p); if (i) ctx.lineTo(q[0], q[1]); else ctx.moveTo(q[0], q[1]); });
    if (close) ctx.closePath();
  }

  function drawPlot() {
    var ctx = pctx, R = rangeDeg, half = 0.5 * hstep / DEG / (2 * R) * M.size;
    ctx.clearRect(0, 0, plot.width, plot.height);
    ctx.save();
    ctx.beginPath(); ctx.rect(M.left, M.top, M.size, M.size); ctx.clip();
    ctx.imageSmoothingEnabled = true;
    ctx.drawImage(fieldImage(state.background), M.left - half, M.top - half, M.size + 2 * half, M.size + 2 * half);
    // joint box
    var b0 = toPx([-boxDeg, boxDeg]), b1 = toPx([boxDeg, -boxDeg]);
    ctx.setLineDash([6, 4]); ctx.strokeStyle = "#444"; ctx.lineWidth = 1.2;
    ctx.strokeRect(b0[0], b0[1], b1[0] - b0[0], b1[1] - b0[1]);
    ctx.setLineDash([]);
    // emergent loop
    var em = D.emergent || [];
    if (state.showEmergent && em.length) {
      path(ctx, em[state.gIndex].points_deg, true);
      ctx.strokeStyle = "#7a3db8"; ctx.lineWidth = 2; ctx.setLineDash([3, 3]); ctx.stroke(); ctx.setLineDash([]);
    }
    // the drawn loop
    if (state.points.length) {
      path(ctx, state.points, state.closed);
      ctx.strokeStyle = "#111"; ctx.lineWidth = 2.2; ctx.stroke();
      if (!state.closed && state.points.length > 2) {
        var a = toPx(state.points[state.points.length - 1]), z = toPx(state.points[0]);
        ctx.setLineDash([2, 4]); ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(z[0], z[1]); ctx.stroke(); ctx.setLineDash([]);
      }
      if (state.points.length <= 60) {
        ctx.fillStyle = "#111";
        state.points.forEach(function (p) { var q = toPx(p); ctx.fillRect(q[0] - 2.5, q[1] - 2.5, 5, 5); });
      }
      var s = toPx(state.points[0]); ctx.fillStyle = "#0a0"; ctx.beginPath(); ctx.arc(s[0], s[1], 4, 0, 2 * Math.PI); ctx.fill();
    }
    ctx.restore();
    // axes
    ctx.strokeStyle = "#333"; ctx.lineWidth = 1; ctx.strokeRect(M.left, M.top, M.size, M.size);
    ctx.fillStyle = "#222"; ctx.font = "12px sans-serif";
    var step = R > 60 ? 30 : (R > 20 ? 10 : 5);
    for (var t = -Math.floor(R / step) * step; t <= R + 1e-9; t += step) {
      var px = toPx([t, 0])[0], py = toPx([0, t])[1];
      ctx.fillRect(px, M.top + M.size, 1, 5); ctx.fillRect(M.left - 5, py, 5, 1);
      ctx.textAlign = "center"; ctx.fillText(String(t), px, M.top + M.size + 17);
      ctx.textAlign = "right"; ctx.fillText(String(t), M.left - 8, py + 4);
    }
    ctx.textAlign = "center"; ctx.fillText("\u03b1\u2081 (deg)", M.left + M.size / 2, M.top + M.size + 34);
    ctx.save(); ctx.translate(16, M.top + M.size / 2); ctx.rotate(-Math.PI / 2); ctx.fillText("\u03b1\u2082 (deg)", 0, 0); ctx.restore();
    ctx.textAlign = "left";
  }

  // ---- prediction panel, link ----------------------------------------------------------------
  var predEl = document.getElementById("prediction");
  function setRow(id, r) {
    var row = document.getElementById(id);
    row.querySelector(".dx").textContent = r ? fmt(r.displacement_bl, 4) : "-";
    row.querySelector(".dy").textContent = r ? fmt(r.lateral_bl, 3) : "-";
    row.querySelector(".dth").textContent = r ? fmt(r.rotation_rad, 3) : "-";
  }
  function encodeLoop(pts) { return pts.map(function (p) { return p[0] + "," + p[1]; }).join(";"); }

  function update() {
    var r = predict(state.points);
    predEl.setAttribute("data-displacement-bl", String(r.displacement_bl));
    predEl.setAttribute("data-rotation-rad", String(r.rotation_rad));
    predEl.setAttribute("data-lateral-bl", String(r.lateral_bl));
    predEl.setAttribute("data-direction-aware-displacement-bl", r.direction_aware ? String(r.direction_aware.displacement_bl) : "");
    predEl.setAttribute("data-direction-aware-rotation-rad", r.direction_aware ? String(r.direction_aware.rotation_rad) : "");
    predEl.setAttribute("data-inside-box", String(r.inside_box));
    predEl.setAttribute("data-closed", String(state.closed));
    predEl.setAttribute("data-points", String(state.points.length));
    setRow("row-line", r.points >= 3 ? r : null);
    setRow("row-dir", r.direction_aware);
    var flags = [];
    if (r.points < 3) flags.push("<span class='note'>draw a loop (3 points or more)</span>");
    else {
      if (!state.closed) flags.push("<span class='note'>open: predicted as if closed by its last segment</span>");
      flags.push(r.inside_box ? "<span class='ok'>inside the joint box \u00b1" + boxDeg + " deg</span>"
                              : "<span class='flag'>leaves the joint box \u00b1" + boxDeg + " deg (peak " + fmt(r.max_abs_deg, 3) + " deg)</span>");
      if (!r.inside_grid) flags.push("<span class='flag'>leaves the field's grid \u00b1" + fmt(rangeDeg, 3) + " deg: no prediction</span>");
    }
    document.getElementById("flags").innerHTML = flags.join(" ");
    var hash = state.points.length ? "#loop=" + encodeLoop(state.points) : "";
    var base = location.href.split("#")[0];
    document.getElementById("link").value = base + hash;
    if (location.hash !== hash) {
      ignoreHash = true;
      try { history.replaceState(null, "", hash || base); } catch (e) { location.hash = hash; }
      ignoreHash = false;
    }
    drawPlot();
    return r;
  }

  function setLoop(pts, closed) { state.points = pts.map(function (p) { return [p[0], p[1]]; }); state.closed = closed; state.drag = -1; state.drawing = false; update(); }

  function parseHash(h) {
    var m = /(?:^#|&)loop=([^&]*)/.exec(h || "");
    if (!m) return null;
    var pts = decodeURIComponent(m[1]).split(";").filter(function (s) { return s.length; }).map(function (s) {
      var v = s.split(","); return [parseFloat(v[0]), parseFloat(v[1])];
    });
    return pts.every(function (p) { return isFinite(p[0]) && isFinite(p[1]); }) ? pts : null;
  }
  var ignoreHash = false;
  function loadHash() {
    if (ignoreHash) return;
    var pts = parseHash(location.hash);
    if (pts) setLoop(pts, true);
  }

  // ---- mouse ---------------------------------------------------------------------------------
  function eventPx(e) { var r = plot.getBoundingClientRect(); return [(e.clientX - r.left) * plot.width / r.width, (e.clientY - r.top) * plot.height / r.height]; }
  function nearVertex(px) {
    var best = -1, bd = 8;
    state.points.forEach(function (p, i) { var q = toPx(p), d = Math.hypot(q[0] - px[0], q[1] - px[1]); if (d < bd) { bd = d; best = i; } });
    return best;
  }
  plot.addEventListener("mousedown", function (e) {
    if (e.button !== 0) return;
    e.preventDefault();
    var px = eventPx(e), p = toDeg(px[0], px[1]), v = nearVertex(px);
    if (state.closed && v >= 0) { state.drag = v; return; }
    if (state.mode === "freehand") { state.points = [p]; state.closed = false; state.drawing = true; update(); return; }
    if (state.closed) { state.points = []; state.closed = false; }
    if (state.points.length >= 3 && v === 0) { state.closed = true; update(); return; }
    state.points.push(p); update();
  });
  plot.addEventListener("mousemove", function (e) {
    var px = eventPx(e), p = toDeg(px[0], px[1]);
    if (state.drag >= 0) { state.points[state.drag] = p; update(); return; }
    if (state.drawing) {
      var last = state.points[state.points.length - 1];
      if (Math.hypot(p[0] - last[0], p[1] - last[1]) >= 0.5) { state.points.push(p); update(); }
    }
  });
  function endStroke() {
    if (state.drag >= 0) { state.drag = -1; update(); }
    if (state.drawing) { state.drawing = false; state.closed = state.points.length >= 3; if (!state.closed) state.points = []; update(); }
  }
  window.addEventListener("mouseup", endStroke);
  plot.addEventListener("dblclick", function () { if (state.mode === "points" && state.points.length >= 3) { state.closed = true; update(); } });

  // ---- controls ------------------------------------------------------------------------------
  function $(id) { return document.getElementById(id); }
  Array.prototype.forEach.call(document.querySelectorAll("input[name=mode]"), function (el) {
    el.addEventListener("change", function () { state.mode = el.value; });
  });
  $("close").addEventListener("click", function () { if (state.points.length >= 3) { state.closed = true; update(); } });
  $("clear").addEventListener("click", function () { setLoop([], false); });
  $("background").addEventListener("change", function () { state.background = $("background").value; drawColorbar($("colorbar"), state.background, UNITS[state.background]); drawPlot(); });
  $("amp").value = D.amplitude_deg; $("period").value = D.period_s;
  function circle(amp, k) { var out = []; for (var i = 0; i < k; i++) { var t = 2 * Math.PI * i / k; out.push([Math.round(amp * Math.cos(t) * 100) / 100, Math.round(amp * Math.sin(t) * 100) / 100]); } return out; }
  $("preset-circle").addEventListener("click", function () { var a = parseFloat($("amp").value); if (a > 0) setLoop(circle(Math.min(a, rangeDeg), 72), true); });
  $("preset-square").addEventListener("click", function () {
    var b = boxDeg, pts = [], k = 10;  // counter-clockwise from (b, -b), 10 points per side
    var corners = [[b, -b], [b, b], [-b, b], [-b, -b]];
    for (var c = 0; c < 4; c++) { var p = corners[c], q = corners[(c + 1) % 4]; for (var i = 0; i < k; i++) pts.push([p[0] + (q[0] - p[0]) * i / k, p[1] + (q[1] - p[1]) * i / k]); }
    setLoop(pts, true);
  });
  if (D.optimum) {
    $("preset-optimum").addEventListener("click", function () { setLoop(D.optimum.points_deg, true); });
    $("optimum-note").textContent = "optimum: exact " + fmt(D.optimum.exact_displacement_bl, 4) + " BL per cycle, first order ("
      + D.optimum.fast_objective + ") " + fmt(D.optimum.first_order_bl, 4) + " BL; " + D.optimum.setting;
  } else { $("preset-optimum").disabled = true; $("optimum-note").textContent = "optimum not precomputed for this page (swimkit explore --no-optimum)"; }
  var em = D.emergent || [];
  function showG() {
    if (!em.length) return;
    var e = em[state.gIndex];
    $("g-value").textContent = fmt(e.G, 3);
    $("emergent-info").textContent = "simulated displacement " + fmt(e.displacement_bl, 4) + " \u00b1 " + fmt(e.displacement_std_bl, 2)
      + " BL per cycle, rotation " + fmt(e.rotation_rad, 2) + " rad, peak |\u03b1| " + fmt(e.peak_deg, 3) + " deg (command: circle "
      + D.emergent_setting.amplitude_deg + " deg, " + D.emergent_setting.cycles + " cycles, " + D.emergent_setting.discard + " discarded)";
    drawPlot();
  }
  if (em.length) {
    $("g-slider").max = String(em.length - 1);
    $("g-slider").addEventListener("input", function () { state.gIndex = parseInt($("g-slider").value, 10); showG(); });
    $("show-emergent").addEventListener("change", function () { state.showEmergent = $("show-emergent").checked; drawPlot(); });
    $("use-emergent").addEventListener("click", function () { setLoop(em[state.gIndex].points_deg, true); });
  } else { $("emergent-set").style.display = "none"; }

  function csv(pointsDeg, period) {
    var pts = pointsDeg || state.points, T = period || parseFloat($("period").value) || D.period_s, k = pts.length;
    var lines = ["t_s,alpha1_deg,alpha2_deg"];  // one header row, no comment (the project's CSV files)
    for (var i = 0; i < k; i++) lines.push((T * i / k).toPrecision(10) + "," + pts[i][0] + "," + pts[i][1]);
    return lines.join("\n") + "\n";
  }
  $("export-csv").addEventListener("click", function () {
    if (state.points.length < 3) return;
    var a = document.createElement("a");
    a.href = URL.createObjectURL(new Blob([csv()], { type: "text/csv" }));
    a.download = "swimkit-gait.csv"; document.body.appendChild(a); a.click();
    setTimeout(function () { URL.revokeObjectURL(a.href); a.remove(); }, 0);
  });

  // ---- connection panels ---------------------------------------------------------------------
  function connectionPanels() {
    var grid = $("connection-grid"), rows = [["x", "BL/rad"], ["y", "BL/rad"], ["theta", "rad/rad"]];
    rows.forEach(function (r) {
      [1, 2].forEach(function (j) {
        var key = "A_" + r[0] + j, fig = document.createElement("figure"), wrap = document.createElement("div");
        wrap.className = "plot-wrap";
        var cv = document.createElement("canvas"), cb = document.createElement("canvas");
        cv.width = 200; cv.height = 200; cb.width = 80; cb.height = 200; cv.id = "img-" + key;
        var ctx = cv.getContext("2d"); ctx.imageSmoothingEnabled = true; ctx.drawImage(fieldImage(key), 0, 0, 200, 200);
        var b0 = [(-boxDeg + rangeDeg) / (2 * rangeDeg) * 200, (rangeDeg - boxDeg) / (2 * rangeDeg) * 200];
        ctx.setLineDash([4, 3]); ctx.strokeStyle = "#444"; ctx.strokeRect(b0[0], b0[1], 200 - 2 * b0[0], 200 - 2 * b0[1]);
        drawColorbar(cb, key, r[1]);
        wrap.appendChild(cv); wrap.appendChild(cb); fig.appendChild(wrap);
        var cap = document.createElement("figcaption");
        cap.textContent = "A_" + (r[0] === "theta" ? "\u03b8" : r[0]) + "," + j + " (" + r[1] + ") over \u03b1\u2081, \u03b1\u2082 \u2208 \u00b1" + fmt(rangeDeg, 3) + " deg";
        fig.appendChild(cap); grid.appendChild(fig);
      });
    });
  }

  // ---- start ---------------------------------------------------------------------------------
  $("label").textContent = D.label + " \u2014 fields on a " + n + " x " + n + " grid over \u00b1" + fmt(rangeDeg, 3)
    + " deg; displacement in body lengths (BL), rotation in rad, per cycle; dashed: joint box \u00b1" + boxDeg + " deg";
  $("provenance").textContent = "swimkit " + D.version + " \u2014 " + JSON.stringify(D.provenance);
  drawColorbar($("colorbar"), state.background, UNITS[state.background]);
  drawPlot();
  window.swimkit = {
    predict: predict,
    points: function () { return state.points.map(function (p) { return [p[0], p[1]]; }); },
    setLoop: function (pts) { setLoop(pts, true); },
    csv: csv,
    encodeLoop: encodeLoop,
    data: { medium: D.medium, frame: D.frame, n: n, range_deg: rangeDeg, joint_limit_deg: boxDeg },
    firstPaintMs: performance.now(),
    ready: false
  };
  connectionPanels();
  showG();
  window.addEventListener("hashchange", loadHash);
  if (parseHash(location.hash)) loadHash(); else update();
  window.swimkit.ready = true;
  window.swimkit.readyMs = performance.now();
})();
