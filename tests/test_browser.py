"""The built book in a real browser: math typeset by the local MathJax, figures loaded.

Runs where Debian's chromium is installed and the book has been built (`make book`); skipped
otherwise, unless RIK_REQUIRE_BROWSER=1 (set by .ci/run) turns the skip into a failure.
"""
import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import tempfile
import threading
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
REQUIRED = os.environ.get("RIK_REQUIRE_BROWSER") == "1"

if not (CHROMIUM and (HTML / "index.html").exists()):
    reason = "needs chromium and a built book (make book)"
    if REQUIRED:
        pytest.fail(reason, pytrace=False)
    pytest.skip(reason, allow_module_level=True)

PAGES = sorted(p.relative_to(HTML).as_posix() for p in (HTML / "book").glob("*.html"))

# a same-origin harness page: loads a chapter in an iframe, waits for MathJax, then reports
HARNESS = """<!doctype html><html><body><pre id="out">pending</pre><script>
const f = document.createElement('iframe'); f.width = 1280; f.height = 900;
f.src = new URLSearchParams(location.search).get('page');
f.onload = () => setTimeout(async () => {
  const d = f.contentDocument;
  const imgs = [...d.querySelectorAll('img')].filter(i => !i.id.startsWith('_anim_img'));
  // the executed notebook offered for download: follow the link, count the code outputs
  const link = d.querySelector('a.download[href$=".ipynb"]');
  let notebook = null;
  if (link) {
    const r = await fetch(link.href);
    const nb = r.ok ? await r.json() : {cells: []};
    const code = nb.cells.filter(c => c.cell_type === 'code');
    notebook = {status: r.status, code_cells: code.length,
                outputs: code.reduce((n, c) => n + (c.outputs || []).length, 0)};
  }
  document.getElementById('out').textContent = JSON.stringify({
    math: d.querySelectorAll('mjx-container').length,
    raw_math: d.querySelectorAll('.math').length,
    images: imgs.length,
    broken: imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src),
    // code cells that need a horizontal scroll bar at this width
    wide_code: [...d.querySelectorAll('div.cell_input pre')]
      .filter(p => p.scrollWidth > p.clientWidth + 1).map(p => p.textContent.slice(0, 60)),
    // the animations' buttons: each with its icon, drawn inline (rik.report.figures._ICONS)
    bare_buttons: [...d.querySelectorAll('.anim-buttons button')]
      .filter(b => !b.querySelector('svg')).map(b => b.title),
    notebook: notebook});
}, 4000);
document.body.appendChild(f);
</script></body></html>"""


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def server():
    (HTML / "_harness.html").write_text(HARNESS)
    handler = functools.partial(QuietHandler, directory=str(HTML))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    (HTML / "_harness.html").unlink()


def render(url):
    with tempfile.TemporaryDirectory() as profile:
        out = subprocess.run(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
             "--no-first-run", "--disable-background-networking", "--disable-component-update",
             "--disable-sync", f"--user-data-dir={profile}", "--virtual-time-budget=15000",
             "--dump-dom", url], capture_output=True, text=True, timeout=120)
    text = out.stdout.split('<pre id="out">', 1)[1].split("</pre>", 1)[0]
    return json.loads(text.replace("&quot;", '"'))


# chapter pages link their executed notebooks; the front page (a notebook only for the
# summary it glues), the references and the API page do not
NOT_NOTEBOOKS = {"book/index.html", "book/references.html", "book/api.html"}


@pytest.mark.parametrize("page", PAGES)
def test_page_typesets_math_and_loads_figures(server, page):
    result = render(f"{server}/_harness.html?page=/{page}")
    if result["raw_math"]:
        assert result["math"] > 0, "formulas left as raw TeX: MathJax did not run"
    assert result["broken"] == []
    assert result["wide_code"] == [], "code wider than the page at 1280 px"
    assert result["bare_buttons"] == [], "animation buttons without their icons"
    if page not in NOT_NOTEBOOKS:
        # the page links its executed notebook, the link resolves, the notebook has outputs
        nb = result["notebook"]
        assert nb is not None, "no link to the executed .ipynb"
        assert nb["status"] == 200 and nb["code_cells"] > 0 and nb["outputs"] > 0


def test_no_page_loads_anything_from_the_network():
    # the book is read offline: scripts, stylesheets and images come from the build itself
    # (a link to read elsewhere, an <a href>, is fine)
    remote = re.compile(r"<(?:script|img|iframe)\b[^>]*\bsrc=[\"']?(?:https?:)?//"
                        r"|<link\b[^>]*\bhref=[\"']?(?:https?:)?//", re.I)
    found = {p.relative_to(HTML).as_posix(): m.group(0)
             for p in HTML.rglob("*.html") for m in [remote.search(p.read_text())] if m}
    # nor do the stylesheets (a font or a sheet imported from elsewhere)
    css = re.compile(r"url\(\s*[\"']?(?:https?:)?//|@import\s+(?:url\()?\s*[\"']?(?:https?:)?//", re.I)
    found.update({p.relative_to(HTML).as_posix(): m.group(0) for p in HTML.rglob("*.css")
                  for m in [css.search(p.read_text(errors="replace"))] if m})
    assert found == {}


def test_mathjax_is_served_locally():
    html = (HTML / "book" / "02-newton.html").read_text()
    assert "_static/mathjax/tex-chtml.js" in html and "cdn.jsdelivr" not in html
    assert (HTML / "_static" / "mathjax" / "tex-chtml.js").exists()
