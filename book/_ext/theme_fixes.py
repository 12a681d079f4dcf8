"""Two workarounds for JavaScript errors that `make check-html` found in the built book.

1. Duplicate scripts.
sphinx-thebe 0.3.1 and sphinx-togglebutton, as pulled in by Jupyter Book 1, end up with
their inline configuration scripts twice in every page (once with file name None, once
with ""), so every page
declares `const THEBE_JS_URL` twice and the browser logs "Identifier 'THEBE_JS_URL' has
already been declared".  `make check-html` found it; this extension keeps the first of
scripts that share file name and attributes, just before each page is rendered.

2. Empty theme mode.
sphinx-book-theme 1.3 renders `dataset.mode = localStorage.getItem("mode") || ""`, and
pydata-sphinx-theme then logs "Got invalid theme mode: ." on a reader's first visit (it
does not accept the `default_mode` option here).  A one-line script sets "auto" when no
mode is stored, which is what the theme falls back to anyway.
"""

_DEFAULT_MODE = ('if (!document.documentElement.dataset.mode) '
                 '{ document.documentElement.dataset.mode = "auto"; }')


def _dedupe(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return
    seen, unique = set(), []
    for script in scripts:
        # inline scripts come with filename None from one extension and "" from the other
        key = (str(getattr(script, "filename", script) or ""),
               tuple(sorted((k, str(v)) for k, v in getattr(script, "attributes", {}).items())))
        if key not in seen:
            seen.add(key)
            unique.append(script)
    context["script_files"] = unique


def setup(app):
    app.connect("html-page-context", _dedupe, priority=900)
    app.add_js_file(None, body=_DEFAULT_MODE, priority=100)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
