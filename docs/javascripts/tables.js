// The equation index has a column per kind of link (function, callers, tests,
// notebook cells, guide pages): as a table it is several screens wide at 1280 px.
// Each of its rows is shown as a card instead: one line per column, the column's
// name on the left. The table stays the same HTML (and the same columns, whatever
// tools/mkdocs_hooks.py puts in it); only stylesheets/extra.css's "cards" layout
// changes how it is drawn. Runs before MathJax typesets the page.
(function () {
  if (!document.getElementById("equation-index")) return;
  document.querySelectorAll("article table").forEach(function (table) {
    var heads = Array.from(table.querySelectorAll("thead th")).map(function (th) {
      return th.textContent.trim();
    });
    if (heads.length < 5) return;
    table.querySelectorAll("tbody tr").forEach(function (tr) {
      Array.from(tr.children).forEach(function (td, i) {
        var label = document.createElement("span");
        label.className = "card-label";
        label.textContent = heads[i] || "";
        var value = document.createElement("div");
        value.className = "card-value";
        while (td.firstChild) value.appendChild(td.firstChild);
        td.appendChild(label);
        td.appendChild(value);
      });
    });
    table.classList.add("cards");
  });
})();
