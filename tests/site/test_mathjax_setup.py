"""docs/javascripts/mathjax.js with the site's own MathJax, in Chromium.

Each formula is typeset once when a page loads (Material's ``document$`` emits
for that page too; typesetting on it as well did every formula twice), again
for a page reached later by instant navigation, and the MathJax 2 call that
the widgets' renderer makes, ``MathJax.Hub.Queue(["Typeset", MathJax.Hub, el])``,
typesets ``el``.
"""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGE = r"""<!doctype html><html><head><meta charset="utf-8"><link rel="icon" href="data:,">
</head><body>
<article><p class="arithmatex">\(x^2 + 1\)</p><div id="later"></div></article>
<script>
  // Material's document$: emits the page once it has loaded (to subscribers made
  // before that), and again on instant navigation (emitted here by hand)
  window.subscribers = [];
  window.document$ = {
    subscribe(fn) {
      subscribers.push(fn);
      if (document.readyState === "loading") {
        document.addEventListener("DOMContentLoaded", () => fn(document));
      } else {
        fn(document);
      }
    }
  };
  window.added = 0;
  new MutationObserver(records => {
    for (const r of records)
      for (const n of r.addedNodes) if (n.nodeName === "MJX-CONTAINER") added++;
  }).observe(document, { childList: true, subtree: true });
</script>
<script src="javascripts/mathjax.js"></script>
<script src="javascripts/vendor/mathjax/tex-mml-chtml.js"></script>
</body></html>
"""


def test_formulas_are_typeset_once_and_the_mathjax2_call_of_widgets_works(
    tmp_path, chromium, check_site
):
    from playwright.sync_api import sync_playwright

    (tmp_path / "javascripts").symlink_to(ROOT / "docs" / "javascripts")
    (tmp_path / "index.html").write_text(PAGE, encoding="utf-8")
    server, base = check_site._serve(tmp_path)
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=chromium, args=check_site.CHROMIUM_ARGS)
            page = browser.new_page()
            errors = []
            page.on("console", lambda m: m.type == "error" and errors.append(m.text))
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.goto(base + "index.html")
            page.evaluate("MathJax.startup.promise")
            page.wait_for_timeout(300)
            assert page.evaluate("added") == 1  # typeset once on load
            # instant navigation: new content in the page, then document$ emits
            page.evaluate(
                """() => {
                  document.querySelector("article p").outerHTML =
                    '<p class="arithmatex">\\\\(y - 1\\\\)</p>';
                  subscribers.forEach(fn => fn(document));
                }"""
            )
            page.evaluate("MathJax.startup.promise")
            page.wait_for_timeout(300)
            assert page.evaluate("added") == 2
            assert page.evaluate("document.querySelectorAll('mjx-container').length") == 1
            page.evaluate(
                """() => {
                  const el = document.getElementById("later");
                  el.innerHTML = '<span class="arithmatex">\\\\(\\\\alpha\\\\)</span>';
                  MathJax.Hub.Queue(["Typeset", MathJax.Hub, el]);
                }"""
            )
            page.evaluate("MathJax.startup.promise")
            assert page.evaluate("document.querySelectorAll('#later mjx-container').length") == 1
            assert errors == []
            browser.close()
    finally:
        server.shutdown()
