"""The intro's reproduction-status table, generated from what the chapters asserted.

Each chapter ends with `report.assert_all(rows, chapter=...)`, which records its
"paper versus this book" rows when the environment variable
`ADAPTIVE_SERVO_STATUS_DIR` names a folder.  This extension sets that variable before
any notebook executes, and the `{reproduction-status}` directive is replaced, after all
chapters have run, by a table built from the recorded rows: it cannot claim more than
the chapters assert.  A chapter that recorded nothing, or a row that failed, is a build
warning (and `-W` makes it an error).
"""

import html
import json
import os
import pathlib
import shutil

from docutils import nodes
from sphinx.util import logging
from sphinx.util.docutils import SphinxDirective

ENV = "ADAPTIVE_SERVO_STATUS_DIR"
logger = logging.getLogger(__name__)


class status_placeholder(nodes.General, nodes.Element):
    pass


class ReproductionStatus(SphinxDirective):
    has_content = False

    def run(self):
        return [status_placeholder()]


def _status_dir(app):
    return pathlib.Path(app.outdir).parent / "status"


def _start(app):
    folder = _status_dir(app)
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    os.environ[ENV] = str(folder)


def _chapters(app):
    """Notebook chapters in table-of-contents order."""
    order, stack = [], [app.config.root_doc]
    while stack:
        doc = stack.pop(0)
        if doc not in order:
            order.append(doc)
            stack[:0] = app.env.toctree_includes.get(doc, [])
    notebooks = {d for d in app.env.found_docs if str(app.env.doc2path(d, base=False)).endswith(".ipynb")}
    return [d for d in order if d in notebooks] + sorted(notebooks - set(order))


def _table(app, fromdoc):
    folder = _status_dir(app)
    rows_html = []
    for doc in _chapters(app):
        name = doc.split("/")[-1]
        path = folder / f"{name}.json"
        if not path.exists():
            logger.warning(f"reproduction status: chapter {doc} recorded no comparisons")
            continue
        rows = json.loads(path.read_text())
        title = app.env.titles[doc].astext() if doc in app.env.titles else name
        link = app.builder.get_relative_uri(fromdoc, doc)
        by_source = {}
        for r in rows:
            by_source.setdefault(r["source"], []).append(r)
            if not r["ok"]:
                logger.warning(f"reproduction status: {doc}: '{r['quantity']}' {r['verdict']}")
        for source, group in by_source.items():
            agree = sum(r["verdict"] == "agrees" for r in group)
            differ = sum(r["verdict"] == "differs (explained)" for r in group)
            failed = len(group) - agree - differ
            status = "reproduced" if not differ and not failed else (
                "FAILS" if failed else ("differs, cause shown" if not agree else "reproduced; some values differ, cause shown"))
            quantities = "; ".join(html.escape(r["quantity"]) for r in group)
            rows_html.append(
                f"<tr><td><a href=\"{link}\">{html.escape(title)}</a></td><td>{html.escape(source)}</td>"
                f"<td>{quantities}</td><td>{agree}</td><td>{differ}</td><td>{failed}</td><td>{status}</td></tr>")
    head = ("<table class=\"table\"><thead><tr><th>chapter</th><th>paper item</th><th>checked quantities</th>"
            "<th>agree</th><th>differ, explained</th><th>fail</th><th>status</th></tr></thead><tbody>")
    return head + "".join(rows_html) + "</tbody></table>"


def _resolve(app, doctree, docname):
    for node in doctree.findall(status_placeholder):
        node.replace_self(nodes.raw("", _table(app, docname), format="html"))


def setup(app):
    app.add_node(status_placeholder)
    app.add_directive("reproduction-status", ReproductionStatus)
    app.connect("builder-inited", _start)
    app.connect("doctree-resolved", _resolve)
    return {"parallel_read_safe": False, "parallel_write_safe": True}
