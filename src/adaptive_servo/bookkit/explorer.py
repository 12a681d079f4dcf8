"""Interactive figures for the static book: curves precomputed over a parameter grid,
one slider per parameter, a numeric read-out, all in one self-contained HTML snippet.

The browser needs no kernel, no network and no library: the snippet holds an inline
SVG (axes, ticks and labels drawn here), the curves of every grid point as inline JSON
(pixel coordinates, 0.1 px steps, as base64 int16), and a few lines of plain JavaScript
that redraw the curves' paths and the read-out when a slider moves.  The first grid
point is also drawn into the SVG itself, so the figure shows even without JavaScript.

A figure is a list of :class:`Slider` (the grid, one axis per slider), a list of
:class:`Panel` (axes with :class:`Curve` objects) and one read-out string per grid point;
:func:`explorer` lays them out and returns an :class:`Explorer` (``.html``; Jupyter
displays it).  A curve's ``x`` and ``y`` are either one array of n points (the same for
every grid point) or an array of shape ``(*grid, n)``.
"""

import base64
import html
import json
import re
from dataclasses import dataclass

import numpy as np
from matplotlib import ticker

from ..base.checks import (count, finite_array, finite_vector, flag, instance, positive,
                           sequence, text)

__all__ = [
    "GAP", "COLOURS", "FONT_PX", "Slider", "Curve", "Panel", "Explorer", "explorer"
]

GAP = -32768
"""Encoded coordinate that breaks a line (NaN in the data)."""

COLOURS = ("#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#555555")
"""Curve colours, in the order curves without an explicit colour get them."""

FONT_PX = 13
"""SVG text size [px]: the figure is drawn 680 px wide, the width of the book's column."""

_MARGIN = {"left": 62, "right": 12, "top": 10, "bottom": 44}


@dataclass(frozen=True)
class Slider:
    """One parameter: its label (with unit), grid ``values`` and the starting index."""

    label: str
    values: tuple
    fmt: str = "{:g}"
    start: int = 0

    def __post_init__(self):
        text("label", self.label)
        values = sequence("values", self.values)
        if not values:
            raise ValueError(f"Slider {self.label!r}: values must not be empty")
        object.__setattr__(self, "values", values)
        count("start", self.start, 0, high=len(values) - 1)



@dataclass(frozen=True)
class Curve:
    """A line (or, with ``marker=True``, dots) of a panel; see the module docstring."""

    x: np.ndarray
    y: np.ndarray
    label: str = ""
    colour: str = None
    dash: str = ""
    width: float = 2.0
    marker: bool = False

    def __post_init__(self):
        for name in ("x", "y"):             # NaN is a gap in the line
            if finite_array(name, getattr(self, name), check_finite=False).ndim == 0:
                raise ValueError(f"{name} must be an array (n,) or (*grid, n), got "
                                 f"{getattr(self, name)!r:.60}")
        text("label", self.label)
        positive("width", self.width)
        flag("marker", self.marker)


@dataclass(frozen=True)
class Panel:
    """Axes: limits, labels, log scales, curves, and the size of the plot area [px]."""

    curves: tuple
    xlabel: str
    ylabel: str
    xlim: tuple
    ylim: tuple
    xlog: bool = False
    ylog: bool = False
    height: int = 230
    width: int = None
    legend: str = "upper right"

    def __post_init__(self):
        for i, c in enumerate(sequence("curves", self.curves)):
            instance(f"curves[{i}]", c, Curve)
        text("xlabel", self.xlabel), text("ylabel", self.ylabel)
        for name in ("xlim", "ylim"):
            lo, hi = finite_vector(name, getattr(self, name), 2)
            if not lo < hi:
                raise ValueError(f"{name} must be (low, high) with low < high, got "
                                 f"{getattr(self, name)!r}")
        flag("xlog", self.xlog), flag("ylog", self.ylog)
        count("height", self.height, 1, high=10**4)
        if self.width is not None:
            count("width", self.width, 1, high=10**4)


@dataclass(frozen=True)
class Explorer:
    """A finished interactive figure: ``html`` is the snippet, ``states`` its grid size."""

    name: str
    html: str
    states: int

    @property
    def kilobytes(self):
        """Size of the snippet [kB], what it adds to the page."""
        return len(self.html.encode()) / 1000

    def _repr_html_(self):
        return self.html


def _axis_map(lim, log, lo_px, hi_px, name):
    a, b = (float(v) for v in lim)
    if not (np.isfinite(a) and np.isfinite(b) and a < b) or (log and a <= 0):
        raise ValueError(f"{name} must be an increasing finite pair{' > 0' if log else ''}, "
                         f"got {lim!r}")
    f = np.log10 if log else (lambda v: np.asarray(v, float))
    fa, fb = f(a), f(b)

    def to_px(v):
        with np.errstate(divide="ignore", invalid="ignore"):
            return lo_px + (f(np.asarray(v, float)) - fa) / (fb - fa) * (hi_px - lo_px)
    return to_px


def _ticks(lim, log):
    loc = ticker.LogLocator(numticks=8) if log else ticker.MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10])
    t = loc.tick_values(*lim)
    return [v for v in t if lim[0] - 1e-12 * abs(lim[0]) <= v <= lim[1] + 1e-12 * abs(lim[1])]


def _tick_text(v, log):
    if log:
        return f"{v:g}" if 1e-3 <= abs(v) < 1e5 else f"1e{int(round(np.log10(v)))}"
    return f"{v:.10g}".replace("-", "−")


def _encode(px, lo, hi):
    """Pixel coordinates -> base64 int16 in 0.1 px steps, clipped to [lo, hi]; NaN -> GAP."""
    px = np.asarray(px, float)
    q = np.round(np.clip(px, lo, hi) * 10)
    q = np.where(np.isfinite(px), q, GAP).astype("<i2")
    return base64.b64encode(q.tobytes()).decode("ascii")


def _path(xs, ys, marker, r=4.5):
    """SVG path data of one grid point's curve (the same drawing the JavaScript does)."""
    parts, pen = [], "M"
    for x, y in zip(xs, ys):
        if not (np.isfinite(x) and np.isfinite(y)):
            pen = "M"
            continue
        x, y = round(float(x), 1), round(float(y), 1)
        if marker:
            parts.append(f"M{x - r:g} {y:g}a{r:g} {r:g} 0 1 0 {2 * r:g} 0a{r:g} {r:g} 0 1 0 {-2 * r:g} 0")
        else:
            parts.append(f"{pen}{x:g} {y:g}")
            pen = "L"
    return "".join(parts)


def _as_grid(name, a, grid, n=None):
    a = finite_array(name, a, ndim=(1, 1 + len(grid)), check_finite=False)
    if a.ndim == 1:
        return a[None, :], False
    if a.shape[:-1] != tuple(grid) or (n is not None and a.shape[-1] != n):
        raise ValueError(f"{name} must have shape (n,) or {(*grid, n or 'n')}, got {a.shape}")
    return a.reshape(-1, a.shape[-1]), True


def _svg_text(x, y, text, anchor="middle", extra=""):
    return (f'<text x="{x:.1f}" y="{y:.1f}" text-anchor="{anchor}" {extra}>'
            f"{html.escape(text)}</text>")


def _panel_svg(k, panel, left, top, w, grid, start, spec_curves):
    """Static SVG of one panel (frame, grid, ticks, labels, legend) and its curves."""
    h = panel.height
    X = _axis_map(panel.xlim, panel.xlog, left, left + w, f"panels[{k}].xlim")
    Y = _axis_map(panel.ylim, panel.ylog, top + h, top, f"panels[{k}].ylim")
    out = [f'<clipPath id="{{uid}}-clip{k}"><rect x="{left}" y="{top}" width="{w}" '
           f'height="{h}"/></clipPath>',
           f'<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="white" '
           f'stroke="#444"/>']
    for v in _ticks(panel.xlim, panel.xlog):
        px = float(X(v))
        out.append(f'<line x1="{px:.1f}" y1="{top}" x2="{px:.1f}" y2="{top + h}" class="as-grid"/>')
        out.append(_svg_text(px, top + h + 16, _tick_text(v, panel.xlog)))
    for v in _ticks(panel.ylim, panel.ylog):
        py = float(Y(v))
        out.append(f'<line x1="{left}" y1="{py:.1f}" x2="{left + w}" y2="{py:.1f}" class="as-grid"/>')
        out.append(_svg_text(left - 6, py + 4, _tick_text(v, panel.ylog), anchor="end"))
    out.append(_svg_text(left + w / 2, top + h + 34, panel.xlabel))
    out.append(_svg_text(left - 46, top + h / 2, panel.ylabel,
                         extra=f'transform="rotate(-90 {left - 46} {top + h / 2:.1f})"'))
    legend, auto = [], iter(COLOURS * len(panel.curves))
    for j, c in enumerate(panel.curves):
        colour = c.colour or next(auto)
        style = (f'fill="{colour}" stroke="none"' if c.marker else
                 f'fill="none" stroke="{colour}" stroke-width="{c.width}" '
                 f'stroke-linejoin="round"' + (f' stroke-dasharray="{c.dash}"' if c.dash else ""))
        xs, x_moves = _as_grid(f"panels[{k}].curves[{j}].x", c.x, grid)
        ys, y_moves = _as_grid(f"panels[{k}].curves[{j}].y", c.y, grid, xs.shape[-1])
        n = ys.shape[-1]
        if xs.shape[-1] != n:
            raise ValueError(f"panels[{k}].curves[{j}]: x has {xs.shape[-1]} points, y {n}")
        px, py = X(xs), Y(ys)
        first = _path(px[start if x_moves else 0], py[start if y_moves else 0], c.marker)
        attrs = f'clip-path="url(#{{uid}}-clip{k})" {style}'
        if x_moves or y_moves:
            cid = len(spec_curves)
            spec_curves.append({"id": cid, "n": n, "marker": c.marker,
                                "x": _encode(px, left - w, left + 2 * w),
                                "y": _encode(py, top - h, top + 2 * h)})
            out.append(f'<path data-curve="{cid}" d="{first}" {attrs}/>')
        else:
            out.append(f'<path d="{first}" {attrs}/>')
        if c.label:
            legend.append((c.label, style, c.marker))
    if legend and panel.legend:
        lx = left + w - 8 if "right" in panel.legend else left + 8
        ly = top + 8 if "upper" in panel.legend else top + h - 8 - 18 * len(legend)
        anchor = "end" if "right" in panel.legend else "start"
        box_w = 40 + 0.6 * FONT_PX * max(len(label) for label, _, _ in legend)
        out.append(f'<rect x="{lx - box_w if anchor == "end" else lx - 4:.1f}" '
                   f'y="{ly - 2}" width="{box_w + 4:.1f}" height="{18 * len(legend) + 4}" '
                   f'fill="white" fill-opacity="0.85" stroke="none"/>')
        for i, (label, style, marker) in enumerate(legend):
            yy = ly + 18 * i + 9
            sx = lx - 22 if anchor == "end" else lx
            sample = (f'<circle cx="{sx + 11}" cy="{yy}" r="4" {style}/>' if marker else
                      f'<line x1="{sx}" y1="{yy}" x2="{sx + 22}" y2="{yy}" {style}/>')
            tx = sx - 5 if anchor == "end" else sx + 27
            out.append(sample + _svg_text(tx, yy + 4, label, anchor=anchor,
                                          extra='class="as-legend"'))
    return out


_SCRIPT = """(function () {
  var root = document.currentScript.parentElement;
  var spec = JSON.parse(root.querySelector('script[type="application/json"]').textContent);
  function dec(s) {
    var b = atob(s), u = new Uint8Array(b.length);
    for (var i = 0; i < b.length; i++) u[i] = b.charCodeAt(i);
    return new Int16Array(u.buffer);
  }
  var curves = spec.curves.map(function (c) {
    return {x: dec(c.x), y: dec(c.y), n: c.n, marker: c.marker,
            el: root.querySelector('[data-curve="' + c.id + '"]')};
  });
  var sliders = Array.prototype.slice.call(root.querySelectorAll('input[type=range]'));
  var shown = root.querySelectorAll('.as-value'), out = root.querySelector('output');
  function update() {
    var idx = 0;
    sliders.forEach(function (s, k) {
      idx = idx * spec.sizes[k] + Number(s.value);
      shown[k].textContent = spec.labels[k][Number(s.value)];
    });
    curves.forEach(function (c) {
      var xo = c.x.length > c.n ? idx * c.n : 0, yo = c.y.length > c.n ? idx * c.n : 0;
      var d = '', pen = 'M', r = 4.5;
      for (var i = 0; i < c.n; i++) {
        var X = c.x[xo + i], Y = c.y[yo + i];
        if (X === %(gap)d || Y === %(gap)d) { pen = 'M'; continue; }
        X /= 10; Y /= 10;
        if (c.marker) d += 'M' + (X - r) + ' ' + Y + 'a' + r + ' ' + r + ' 0 1 0 ' + 2 * r +
                           ' 0a' + r + ' ' + r + ' 0 1 0 ' + (-2 * r) + ' 0';
        else { d += pen + X + ' ' + Y; pen = 'L'; }
      }
      c.el.setAttribute('d', d);
    });
    out.textContent = spec.readout[idx];
  }
  sliders.forEach(function (s) { s.addEventListener('input', update); });
  update();
})();""" % {"gap": GAP}

_STYLE = """<style>
.as-explorer {max-width: 100%%; margin: 0.5em 0 1em 0; font-size: %(font)dpx;
  text-align: left;}
.as-explorer svg {display: block; width: 100%%; height: auto; font-size: %(font)dpx;
  font-family: inherit;}
.as-explorer .as-grid {stroke: #ddd; stroke-width: 1;}
.as-explorer .as-sliders {display: grid; grid-template-columns: max-content 1fr 5em;
  gap: 0.2em 0.8em; align-items: center; margin: 0.4em 0;}
.as-explorer input[type=range] {width: 100%%; min-width: 0;}
.as-explorer .as-value {font-variant-numeric: tabular-nums; font-weight: 600;}
.as-explorer output {display: block; white-space: pre-line; padding: 0.4em 0.6em;
  background: #f3f6fa; border-left: 3px solid #1f77b4; font-variant-numeric: tabular-nums;}
</style>""" % {"font": FONT_PX}


def explorer(name, sliders, panels, *, readout, width=680, columns=1):
    """Build an interactive figure; returns an :class:`Explorer`.

    ``name`` identifies it on the page (letters, digits, '-'); ``readout`` holds one
    string per grid point in C order of the sliders (shape of the grid or flat);
    ``columns`` > 1 puts that many panels side by side (a panel's ``width`` sets its
    plot area, the rest share what is left).
    """
    if not re.fullmatch(r"[A-Za-z][\w-]*", text("name", name)):
        raise ValueError(f"name must start with a letter and hold only letters, digits, "
                         f"'_' or '-', got {name!r}")
    sliders, panels = sequence("sliders", sliders), sequence("panels", panels)
    for i, s in enumerate(sliders):
        instance(f"sliders[{i}]", s, Slider)
    for i, p in enumerate(panels):
        instance(f"panels[{i}]", p, Panel)
    width = count("width", width, 100, high=10**4)
    if not sliders or not panels:
        raise ValueError(f"need at least one slider and one panel, got {len(sliders)} and "
                         f"{len(panels)}")
    grid = tuple(len(s.values) for s in sliders)
    states = int(np.prod(grid))
    readout = [str(r) for r in np.asarray(readout, dtype=object).ravel()]
    if len(readout) != states:
        raise ValueError(f"readout must hold one string per grid point ({states}), "
                         f"got {len(readout)}")
    start = int(np.ravel_multi_index([s.start for s in sliders], grid))
    columns = count("columns", columns, 1, high=len(panels))
    body, spec_curves, top = [], [], _MARGIN["top"]
    for r0 in range(0, len(panels), columns):
        row = panels[r0:r0 + columns]
        fixed = sum(p.width or 0 for p in row)
        free = [p for p in row if not p.width]
        room = width - len(row) * (_MARGIN["left"] + _MARGIN["right"]) - fixed
        left = 0
        for k, p in enumerate(row, start=r0):
            w = p.width or room / max(len(free), 1)
            left += _MARGIN["left"]
            body += _panel_svg(k, p, left, top, w, grid, start, spec_curves)
            left += w + _MARGIN["right"]
        top += max(p.height for p in row) + _MARGIN["bottom"] + _MARGIN["top"]
    uid = f"as-{name}"
    svg = (f'<svg viewBox="0 0 {width} {top}" role="img" aria-label="{html.escape(name)}" '
           f'xmlns="http://www.w3.org/2000/svg">' + "".join(body).replace("{uid}", uid)
           + "</svg>")
    controls = "".join(
        f'<label for="{uid}-s{i}">{html.escape(s.label)}</label>'
        f'<input type="range" id="{uid}-s{i}" min="0" max="{len(s.values) - 1}" step="1" '
        f'value="{s.start}" aria-label="{html.escape(s.label)}">'
        f'<span class="as-value">{html.escape(s.fmt.format(s.values[s.start]))}</span>'
        for i, s in enumerate(sliders))
    spec = {"sizes": grid, "labels": [[s.fmt.format(v) for v in s.values] for s in sliders],
            "readout": readout, "curves": spec_curves}
    data = json.dumps(spec, separators=(",", ":")).replace("</", "<\\/")
    snippet = (f'<div class="as-explorer" id="{uid}">{_STYLE}{svg}'
               f'<div class="as-sliders">{controls}</div>'
               f'<output for="{" ".join(f"{uid}-s{i}" for i in range(len(sliders)))}">'
               f"{html.escape(readout[start])}</output>"
               f'<script type="application/json">{data}</script>'
               f"<script>{_SCRIPT}</script></div>")
    return Explorer(name=str(name), html=snippet, states=states)
