// MathJax 3 for Markdown pages (pymdownx.arithmatex, class "arithmatex") and
// for notebook pages (mkdocs-jupyter renders Markdown cells with the class
// "jp-MarkdownOutput" and leaves $...$ in the text). Material's documented
// settings process "arithmatex" only, and their ignoreHtmlClass ".*|" also
// matches elements with no class at all, so the <p> inside a notebook cell
// would be skipped even when the cell itself is processed. ".+" ignores only
// elements that have a class: inside a processed cell, plain <p>, <li> and
// <em> are typeset; everything under Material's own (classed) containers is not.
//
// MathJax itself is served by the site (javascripts/vendor/mathjax, loaded
// after this file), so formulas render with no network.
//
// The widgets' renderer (@jupyter-widgets/html-manager) typesets widget labels
// through the MathJax 2 API, MathJax.Hub.Queue(["Typeset", MathJax.Hub, el]);
// MathJax 3 has no Hub, so a small shim maps that call onto typesetPromise.
(function () {
  function typesetLater(elements) {
    var mj = window.MathJax;
    if (!mj || !mj.startup || !mj.startup.promise) return;
    mj.startup.promise = mj.startup.promise
      .then(function () { return mj.typesetPromise(elements); })
      .catch(function (err) { console.warn("MathJax:", err); });
  }

  var hub = {
    Queue: function () {
      for (var i = 0; i < arguments.length; i++) {
        var call = arguments[i];
        if (Array.isArray(call) && call[0] === "Typeset") {
          typesetLater(call[2] ? [call[2]] : undefined);
        }
      }
    }
  };

  window.MathJax = {
    tex: {
      inlineMath: [["\\(", "\\)"], ["$", "$"]],
      displayMath: [["\\[", "\\]"], ["$$", "$$"]],
      processEscapes: true,
      processEnvironments: true
    },
    options: {
      ignoreHtmlClass: ".+",
      processHtmlClass: "arithmatex|jp-MarkdownOutput|jp-RenderedMarkdown|jp-RenderedLatex"
    },
    startup: {
      ready: function () {
        MathJax.startup.defaultReady();
        MathJax.Hub = hub; // MathJax 3 replaced this object: put the shim back
      }
    },
    Hub: hub // for a widget that renders before MathJax has loaded
  };

  // MathJax typesets the page it loads on by itself. Material's document$
  // emits for that same page too (and again for each page reached by instant
  // navigation, when enabled): typesetting on the first emission as well
  // typeset every formula twice, so only later pages are typeset here.
  var first = true;
  document$.subscribe(function () {
    if (first) {
      first = false;
      return;
    }
    var mj = window.MathJax;
    if (mj && mj.typesetPromise) {
      mj.startup.output.clearCache();
      mj.typesetClear();
      mj.texReset();
      mj.typesetPromise();
    }
  });
})();
