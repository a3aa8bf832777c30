// The widget manager typesets widget labels through MathJax 2's `MathJax.Hub.Queue`; the site
// loads MathJax 3, which has no Hub. Give every MathJax object the site sees a Hub whose Queue
// typesets with MathJax 3, so labels with math render and the call does not throw.
(function () {
  "use strict";
  function typeset(job) {
    var element = Array.isArray(job) ? job[2] : undefined;
    var mathjax = window.MathJax;
    if (mathjax && mathjax.startup && mathjax.startup.promise && mathjax.typesetPromise) {
      mathjax.startup.promise.then(function () {
        return mathjax.typesetPromise(element ? [element] : undefined);
      });
    }
  }
  var current = window.MathJax;
  function withHub(value) {
    if (value && typeof value === "object" && !value.Hub) {
      Object.defineProperty(value, "Hub", { value: { Queue: typeset }, enumerable: false });
    }
    return value;
  }
  Object.defineProperty(window, "MathJax", {
    configurable: true,
    get: function () { return current; },
    set: function (value) { current = withHub(value); },
  });
  withHub(current);
})();
