// Click a figure on a notebook page to see it at full size (Escape or a click closes it).
// Markdown pages use the glightbox plugin; on notebook pages it would copy every
// base64 figure into a link next to it (twice the page's weight) and would miss the
// figures that widgets draw after the page has loaded, so this one listens on the
// page instead and works for both.
(function () {
  var overlay = null;

  function close() {
    if (overlay) {
      overlay.remove();
      overlay = null;
    }
  }

  function open(img) {
    close();
    overlay = document.createElement("div");
    overlay.className = "figure-zoom";
    overlay.setAttribute("role", "dialog");
    overlay.setAttribute("aria-label", "figure at full size (click or Escape to close)");
    var big = document.createElement("img");
    big.src = img.currentSrc || img.src;
    big.alt = img.alt || "figure";
    overlay.appendChild(big);
    overlay.addEventListener("click", close);
    document.body.appendChild(overlay);
  }

  document.addEventListener("click", function (event) {
    var img = event.target.closest && event.target.closest(".jupyter-wrapper .jp-OutputArea-output img");
    if (img && !overlay) {
      event.preventDefault();
      open(img);
    }
  });
  document.addEventListener("keydown", function (event) {
    if (event.key === "Escape") close();
  });
})();
