// Every script error, failed image load and console error, kept for the
// page's self-test (?test) to report.
window.vitrumErrors = [];
window.addEventListener("error", function (e) {
  var t = e.target;
  if (t && t !== window && t.tagName) {
    window.vitrumErrors.push("failed to load " + (t.getAttribute("src") || t.tagName));
  } else {
    window.vitrumErrors.push(String(e.message || e.error || "script error"));
  }
}, true);
window.addEventListener("unhandledrejection", function (e) {
  window.vitrumErrors.push("unhandled rejection: " + String(e.reason));
});
(function () {
  var original = console.error;
  console.error = function () {
    window.vitrumErrors.push("console.error: " + Array.prototype.join.call(arguments, " "));
    return original.apply(console, arguments);
  };
})();
