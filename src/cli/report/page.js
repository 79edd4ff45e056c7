// The report page's behaviour: the A/B flip (button, key F), the split
// (button, key S, drag), the zoom, the pixel lens that follows the pointer,
// the worst pixels that zoom there when clicked, and the self-test that
// `?test` runs for the browser tests. The query string also sets the view:
// mode=split, split=PERCENT, show=b, scale=K, pin=N, layout=bare.
(function () {
  "use strict";
  var params = new URLSearchParams(location.search);
  var $ = function (id) { return document.getElementById(id); };
  var data = JSON.parse($("pixels").textContent);
  var W = data.w, H = data.h;
  function decode(s) {
    if (!s) return null;
    var bin = atob(s), out = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }
  var pixA = decode(data.a), pixB = decode(data.b), pixF = decode(data.flip);
  var viewer = $("viewer"), imgA = $("img-a"), imgB = $("img-b"), line = $("split-line");
  var lens = $("lens"), lensA = $("lens-a"), lensB = $("lens-b"), values = $("lens-values");
  var marker = $("marker"), zoom = $("zoom");
  var labelA = imgA.alt.replace(/^A: /, ""), labelB = imgB.alt.replace(/^B: /, "");
  // Lens: LENS x LENS image pixels, each CELL screen pixels.
  var LENS = 11, CELL = 15;

  function clamp(v, lo, hi) { return Math.min(hi, Math.max(lo, v)); }
  // The largest whole scale at which the image fits about 800 x 600.
  var fit = clamp(Math.floor(Math.min(800 / W, 600 / H)), 1, 16);
  var state = {
    mode: params.get("mode") === "split" ? "split" : "flip",
    showing: params.get("show") === "b" ? "b" : "a",
    split: clamp((parseFloat(params.get("split")) || 50) / 100, 0, 1),
    scale: clamp(parseInt(params.get("scale"), 10) || fit, 1, 16),
    pinned: null,
  };
  if (params.get("layout") === "bare") document.body.classList.add("bare");

  [1, 2, 3, 4, 6, 8, 12, 16].concat([state.scale]).filter(function (v, i, a) {
    return a.indexOf(v) === i;
  }).sort(function (p, q) { return p - q; }).forEach(function (s) {
    var o = document.createElement("option");
    o.value = s; o.textContent = s + "×";
    zoom.appendChild(o);
  });

  function show() {
    var s = state.scale;
    viewer.style.width = W * s + "px";
    viewer.style.height = H * s + "px";
    [imgA, imgB].forEach(function (i) { i.style.width = W * s + "px"; i.style.height = H * s + "px"; });
    // The maps at half the scale (whole numbers only), so both fit a row.
    var m = Math.max(1, Math.floor(s / 2));
    [$("img-diff"), $("img-flip")].forEach(function (i) {
      i.style.width = W * m + "px"; i.style.height = H * m + "px";
    });
    zoom.value = s;
    viewer.dataset.mode = state.mode;
    viewer.dataset.showing = state.showing;
    if (state.mode === "flip") {
      imgA.style.clipPath = "none";
      imgA.style.visibility = state.showing === "a" ? "visible" : "hidden";
      line.hidden = true;
      $("showing").textContent = "Showing " + state.showing.toUpperCase() + ": " +
        (state.showing === "a" ? labelA : labelB);
    } else {
      imgA.style.visibility = "visible";
      // Whole screen pixels, so the split falls between image pixels at 50 %.
      var cut = Math.round(state.split * W * s);
      imgA.style.clipPath = "inset(0 " + (W * s - cut) + "px 0 0)";
      line.hidden = false;
      line.style.left = cut + "px";
      $("showing").textContent = "Split at " + Math.round(100 * state.split) + " %: A left, B right";
    }
    if (state.pinned) placeMarker(state.pinned.x, state.pinned.y);
  }

  function flip() {
    state.mode = "flip";
    state.showing = state.showing === "a" ? "b" : "a";
    show();
  }
  function toggleSplit() {
    state.mode = state.mode === "split" ? "flip" : "split";
    show();
  }
  $("flip-button").addEventListener("click", flip);
  $("split-button").addEventListener("click", toggleSplit);
  zoom.addEventListener("change", function () { state.scale = parseInt(zoom.value, 10); show(); });
  document.addEventListener("keydown", function (e) {
    if (e.target && e.target.tagName === "SELECT") return;
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    if (e.key === "f" || e.key === "F") { flip(); e.preventDefault(); }
    else if (e.key === "s" || e.key === "S") { toggleSplit(); e.preventDefault(); }
    else if (e.key === "Escape") { unpin(); }
  });

  // The image pixel under a pointer over element `el` showing the image.
  function pixelAt(el, e) {
    var r = el.getBoundingClientRect();
    return {
      x: clamp(Math.floor((e.clientX - r.left) / r.width * W), 0, W - 1),
      y: clamp(Math.floor((e.clientY - r.top) / r.height * H), 0, H - 1),
    };
  }

  var dragging = false;
  viewer.addEventListener("pointerdown", function (e) {
    if (state.mode !== "split") return;
    dragging = true;
    // A synthetic event (the self-test's) has no pointer to capture.
    try { viewer.setPointerCapture(e.pointerId); } catch (err) { /* none */ }
    moveSplit(e);
  });
  viewer.addEventListener("pointerup", function () { dragging = false; });
  function moveSplit(e) {
    var r = viewer.getBoundingClientRect();
    state.split = clamp((e.clientX - r.left) / r.width, 0, 1);
    show();
  }

  function value(pix, i) {
    return pix ? pix[3 * i] + ", " + pix[3 * i + 1] + ", " + pix[3 * i + 2] : "(not embedded)";
  }
  function drawLens(canvas, img, x, y) {
    var ctx = canvas.getContext("2d"), half = (LENS - 1) / 2;
    ctx.imageSmoothingEnabled = false;
    ctx.fillStyle = "#808080";
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    for (var dy = -half; dy <= half; dy++) {
      for (var dx = -half; dx <= half; dx++) {
        var sx = x + dx, sy = y + dy;
        if (sx < 0 || sy < 0 || sx >= W || sy >= H) continue;
        ctx.drawImage(img, sx, sy, 1, 1, (dx + half) * CELL, (dy + half) * CELL, CELL, CELL);
      }
    }
    ctx.strokeStyle = "#0af";
    ctx.lineWidth = 2;
    ctx.strokeRect(half * CELL + 1, half * CELL + 1, CELL - 2, CELL - 2);
  }
  function lensAt(x, y, clientX, clientY) {
    drawLens(lensA, imgA, x, y);
    drawLens(lensB, imgB, x, y);
    var i = y * W + x;
    var f = pixF ? ((pixF[2 * i] | (pixF[2 * i + 1] << 8)) / 65535).toFixed(4) : "?";
    values.textContent = "(" + x + ", " + y + ")  FLIP " + f +
      "\nA " + value(pixA, i) + "\nB " + value(pixB, i);
    lens.hidden = false;
    // Beside the pointer, kept on screen.
    var lw = lens.offsetWidth, lh = lens.offsetHeight;
    var left = clientX + 24 + lw > innerWidth ? clientX - 24 - lw : clientX + 24;
    var top = clamp(clientY + 24, 0, Math.max(0, innerHeight - lh));
    lens.style.left = Math.max(0, left) + "px";
    lens.style.top = top + "px";
  }

  [viewer, $("img-diff"), $("img-flip")].forEach(function (el) {
    el.addEventListener("pointermove", function (e) {
      if (el === viewer && dragging) moveSplit(e);
      if (state.pinned) return;
      var p = pixelAt(el === viewer ? imgB : el, e);
      lensAt(p.x, p.y, e.clientX, e.clientY);
    });
    el.addEventListener("pointerleave", function () { if (!state.pinned) lens.hidden = true; });
  });

  function placeMarker(x, y) {
    var s = state.scale;
    marker.hidden = false;
    marker.style.left = x * s - 2 + "px";
    marker.style.top = y * s - 2 + "px";
    marker.style.width = marker.style.height = s + 4 + "px";
  }
  function pin(row) {
    var x = parseInt(row.dataset.x, 10), y = parseInt(row.dataset.y, 10);
    document.querySelectorAll(".worst-row.selected").forEach(function (r) { r.classList.remove("selected"); });
    row.classList.add("selected");
    state.pinned = { x: x, y: y };
    viewer.scrollIntoView({ block: "nearest" });
    placeMarker(x, y);
    var r = viewer.getBoundingClientRect(), s = state.scale;
    lensAt(x, y, r.left + (x + 0.5) * s, r.top + (y + 0.5) * s);
  }
  function unpin() {
    state.pinned = null;
    marker.hidden = true;
    lens.hidden = true;
    document.querySelectorAll(".worst-row.selected").forEach(function (r) { r.classList.remove("selected"); });
  }
  document.querySelectorAll(".worst-row").forEach(function (row) {
    row.addEventListener("click", function () { pin(row); });
    row.addEventListener("keydown", function (e) { if (e.key === "Enter") pin(row); });
  });
  lens.addEventListener("click", unpin);

  show();
  // ?pin=N opens with the Nth worst pixel pinned (a link to a finding).
  window.addEventListener("load", function () {
    var rows = document.querySelectorAll(".worst-row");
    var row = rows[(parseInt(params.get("pin"), 10) || 0) - 1];
    if (row) pin(row);
  });

  // ?test: exercise the page as a person would and write what it showed
  // into the DOM, where `--dump-dom` reads it.
  function shown() {
    var r = viewer.getBoundingClientRect();
    var el = document.elementFromPoint(r.left + 3, r.top + 3);
    return el ? el.id : null;
  }
  function selfTest() {
    var images = Array.prototype.slice.call(document.images);
    return Promise.all(images.map(function (i) { return i.decode().catch(function () {}); })).then(function () {
      var result = {
        images: images.map(function (i) {
          return { src: i.getAttribute("src"), loaded: i.complete && i.naturalWidth > 0,
                   width: i.naturalWidth, height: i.naturalHeight };
        }),
      };
      viewer.scrollIntoView({ block: "start" });
      var flips = { start: shown() };
      document.dispatchEvent(new KeyboardEvent("keydown", { key: "f", bubbles: true }));
      flips.afterKey = shown();
      $("flip-button").click();
      flips.afterButton = shown();
      result.flip = flips;
      // The lens follows a pointer over the viewer: the last pixel.
      var r = viewer.getBoundingClientRect(), s = state.scale;
      var at = function (x, y) {
        return { clientX: r.left + (x + 0.5) * s, clientY: r.top + (y + 0.5) * s,
                 bubbles: true, pointerId: 1 };
      };
      viewer.dispatchEvent(new PointerEvent("pointermove", at(W - 1, H - 1)));
      result.hover = { hidden: lens.hidden, text: values.textContent };
      // A drag in split mode moves the line to the pointer: a quarter in.
      toggleSplit();
      viewer.dispatchEvent(new PointerEvent("pointerdown", at(W / 4, 0)));
      viewer.dispatchEvent(new PointerEvent("pointerup", at(W / 4, 0)));
      result.drag = { split: state.split, line: line.style.left, shown: shown() };
      toggleSplit();
      var row = document.querySelector(".worst-row");
      if (row) {
        row.click();
        result.lens = { hidden: lens.hidden, text: values.textContent, pinned: state.pinned,
                        marker: !marker.hidden };
        unpin();
      }
      result.embedded = pixA !== null;
      result.errors = window.vitrumErrors.slice();
      var out = document.createElement("pre");
      out.id = "test-results";
      out.textContent = JSON.stringify(result);
      document.body.appendChild(out);
    });
  }
  if (params.has("test")) selfTest();
})();
