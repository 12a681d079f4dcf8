"""Interactive figures: one self-contained snippet, data that decode to the curves of the
grid point the sliders select, and bad input named.  The browser half (sliders move the
curves) is checked on the built book by .ci/check_html.py."""

import base64
import json
import re

import numpy as np
import pytest

from adaptive_servo import explorer_figures, lti
from adaptive_servo.explorer import GAP, Curve, Panel, Slider, explorer


def spec_of(html):
    (data,) = re.findall(r'<script type="application/json">(.*?)</script>', html, re.S)
    return json.loads(data.replace("<\\/", "</"))


def decode(s):
    return np.frombuffer(base64.b64decode(s), "<i2")


def small(**kw):
    x = np.linspace(0.0, 1.0, 11)
    a = np.array([0.5, 1.0, 2.0])
    y = a[:, None] * x[None, :]                     # one line per slider value
    panel = Panel((Curve(x, y, "a x"), Curve(x, x, "x")), "x [-]", "y [-]",
                  (0.0, 1.0), (0.0, 2.0), height=200)
    args = dict(name="demo", sliders=[Slider("slope a [-]", a, start=1)], panels=[panel],
                readout=[f"a = {v:g}" for v in a]) | kw
    return explorer(**args), x, y


def test_snippet_is_self_contained():
    ex, _, _ = small()
    assert ex.states == 3
    assert not re.search(r"\bsrc=|<link|@import|url\(http|https?://(?!www\.w3\.org/2000/svg)",
                         ex.html), "the snippet must load nothing"
    assert ex.html.count("<script") == 2 and 'type="range"' in ex.html
    assert "a = 1" in ex.html                        # the start read-out, before any JS


def test_data_decode_to_the_selected_grid_points_pixels():
    ex, x, y = small()
    spec = spec_of(ex.html)
    (moving,) = spec["curves"]                       # the static line needs no data
    ys = decode(moving["y"]).reshape(3, -1) / 10
    xs = decode(moving["x"]) / 10
    assert spec["sizes"] == [3] and moving["n"] == x.size
    # pixel y is linear in the data with the axis upside down: equal data steps give
    # equal pixel steps, and the three grid points keep the slopes' ratios 1 : 2 : 4
    dy = ys[:, 0:1] - ys
    assert np.allclose(dy[1] * 0.5, dy[0], atol=0.1) and np.allclose(dy[1] * 2, dy[2], atol=0.1)
    assert np.all(np.diff(xs) > 0) and np.allclose(np.diff(xs), np.diff(xs)[0], atol=0.1)
    # the path drawn before any JavaScript runs is the start grid point (a = 1)
    first = re.search(r'data-curve="0" d="([^"]*)"', ex.html).group(1)
    pts = np.array([[float(v) for v in p.split()] for p in re.split(r"[ML]", first)[1:]])
    assert np.allclose(pts[:, 1], ys[1], atol=0.06)


def test_nan_breaks_the_line_and_clipping_keeps_int16():
    x = np.linspace(0.0, 1.0, 5)
    y = np.array([[0.0, np.nan, 1.0, 1e9, 0.5]])
    ex = explorer("gap", [Slider("s [-]", (1.0,))],
                  [Panel((Curve(x, y),), "x", "y", (0, 1), (0, 1))], readout=["only"])
    ys = decode(spec_of(ex.html)["curves"][0]["y"])
    assert ys[1] == GAP and ys[3] != GAP and ys.min() >= -32768


@pytest.mark.parametrize("kw, message", [
    ({"readout": ["one", "two"]}, "readout must hold one string per grid point"),
    ({"name": "2 bad"}, "name must start with a letter"),
    ({"sliders": []}, "need at least one slider"),
])
def test_bad_input_is_named(kw, message):
    with pytest.raises(ValueError, match=message):
        small(**kw)


def test_bad_shapes_and_limits_are_named():
    x = np.linspace(0, 1, 4)
    with pytest.raises(ValueError, match=r"curves\[0\].y must have shape"):
        explorer("e", [Slider("s", (1, 2))],
                 [Panel((Curve(x, np.zeros((3, 4))),), "x", "y", (0, 1), (0, 1))], readout=["a", "b"])
    with pytest.raises(ValueError, match=r"panels\[0\].xlim must be an increasing"):
        explorer("e", [Slider("s", (1,))],
                 [Panel((Curve(x, x),), "x", "y", (0, 1), (0, 1), xlog=True)], readout=["a"])
    with pytest.raises(ValueError, match=r"start must be an integer in \[0, 1\]"):
        Slider("s", (1, 2), start=2)


@pytest.fixture(scope="module")
def notch_figure():
    return explorer_figures.notch_explorer(xis=(0.1, 0.3), depths_db=(-10.0, -20.0), n=120)


def test_notch_explorer_draws_the_loop_it_reports(notch_figure):
    from adaptive_servo import hdd, notch, paper
    fig = notch_figure
    loop = hdd.paper_loop()
    notches = [notch.design(f, loop.Ts, -20.0, 0.3) for f, _ in hdd.DEFAULT_MODES]
    with_notches = loop.with_notches(*notches)
    direct = with_notches.margins().phase_margin_deg
    # margins interpolated on a 0.1 Hz grid: 1e-5 deg is what that grid allows
    assert fig.data["phase_margin_deg"][1, 1] == pytest.approx(direct, abs=1e-5)
    L = lti.response_hz(with_notches.open_loop(), fig.data["f_hz"])
    assert np.allclose(fig.data["L"][1, 1], L, rtol=1e-9)
    # the notch takes phase at crossover: the margin falls by about what (9) loses there
    drop = loop.margins().phase_margin_deg - direct
    assert drop == pytest.approx(fig.data["phase_loss_deg"][1, 1], abs=0.5)
    assert fig.explorer.kilobytes < 300 and f"{direct:.1f}°" in fig.explorer.html
    assert paper.NOTCH_XI == 0.3                     # the start is the paper's notch


def test_lms_explorer_diverges_only_beyond_theorem_1():
    fig = explorer_figures.lms_explorer(fractions=(0.05, 0.5, 1.0, 6.0), n=8000)
    final = fig.data["final"]
    assert np.all(np.isfinite(final[:3])) and np.isnan(final[3])
    assert abs(final[0] - fig.data["lam_star"]) < 0.02      # converged to (21)
    assert np.all(np.isfinite(fig.data["bound"][:2])) and np.isnan(fig.data["bound"][2])
