// The index page's sorting: click a heading (again to reverse), or open it
// with ?sort=KEY&order=asc|desc; ?test writes the row order and any errors
// into the DOM for the browser tests.
(function () {
  "use strict";
  var params = new URLSearchParams(location.search);
  var table = document.getElementById("scenes");
  var body = table.tBodies[0];
  function sortBy(key, order) {
    var rows = Array.prototype.slice.call(body.rows);
    var value = function (r) {
      if (key === "name") return r.dataset.name;
      if (key === "passed") return parseFloat(r.dataset.passed);
      var cell = r.querySelector("[data-" + key.replace(/_/g, "-") + "]") ||
        r.querySelector("[data-" + key + "]");
      return cell ? parseFloat(cell.getAttribute("data-" + key)) : 0;
    };
    rows.sort(function (p, q) {
      var a = value(p), b = value(q);
      var c = typeof a === "string" ? a.localeCompare(b) : a - b;
      return order === "desc" ? -c : c;
    });
    rows.forEach(function (r) { body.appendChild(r); });
    table.querySelectorAll("th[data-key]").forEach(function (th) {
      if (th.dataset.key === key) th.setAttribute("aria-sort", order === "desc" ? "descending" : "ascending");
      else th.removeAttribute("aria-sort");
    });
  }
  table.querySelectorAll("th[data-key]").forEach(function (th) {
    th.addEventListener("click", function () {
      var asc = th.getAttribute("aria-sort") === "ascending";
      sortBy(th.dataset.key, asc ? "desc" : "asc");
    });
  });
  if (params.get("sort")) sortBy(params.get("sort"), params.get("order") === "desc" ? "desc" : "asc");
  if (params.has("test")) {
    var images = Array.prototype.slice.call(document.images);
    Promise.all(images.map(function (i) { return i.decode().catch(function () {}); })).then(function () {
      var out = document.createElement("pre");
      out.id = "test-results";
      out.textContent = JSON.stringify({
        order: Array.prototype.map.call(body.rows, function (r) { return r.dataset.name; }),
        images: images.map(function (i) {
          return { src: i.getAttribute("src"), loaded: i.complete && i.naturalWidth > 0 };
        }),
        errors: window.vitrumErrors.slice(),
      });
      document.body.appendChild(out);
    });
  }
})();
