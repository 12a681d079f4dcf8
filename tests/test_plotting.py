"""The book's figure style: retina PNGs of unchanged displayed size inside a kernel,
nothing changed outside one, and the shared helpers' labels."""

import base64
import struct

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from adaptive_servo import plotting  # noqa: E402

FIGURE_CELL = """
import matplotlib.pyplot as plt
from adaptive_servo import plotting
{setup}
fig, ax = plt.subplots(figsize=(7.0, 4.6))
ax.plot([0, 1], [0, 1])
plt.show()
"""


def png_size(data):
    """(width, height) in pixels from a PNG's IHDR chunk."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def figures_in_kernel(*setups):
    """Execute one figure cell per setup, in order, in one new kernel: (width, height,
    metadata) of each cell's PNG."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        FIGURE_CELL.format(setup=setup)) for setup in setups])
    nbclient.NotebookClient(nb, timeout=120, kernel_name="python3").execute()
    figures = []
    for cell in nb.cells:
        (out,) = [o for o in cell.outputs if "image/png" in o.get("data", {})]
        width, height = png_size(base64.b64decode(out["data"]["image/png"]))
        figures.append((width, height, out.get("metadata", {}).get("image/png", {})))
    return figures


def test_kernel_figures_are_retina_at_their_displayed_size():
    # the plain figure comes first, before the style is set, in the same kernel
    (plain_w, plain_h, plain_meta), (w, h, meta) = figures_in_kernel(
        "", "plotting.use_book_style()")
    assert "width" not in plain_meta        # IPython's default PNG: no size hint
    # twice the pixels of the displayed size, which is what the plain PNG shows
    assert (meta["width"], meta["height"]) == (w // 2, h // 2)
    assert w >= 1.8 * meta["width"]
    assert abs(meta["width"] - plain_w) <= 0.02 * plain_w
    assert abs(meta["height"] - plain_h) <= 0.02 * plain_h


def test_outside_a_kernel_nothing_but_the_style_changes():
    assert plotting._retina_inline_figures() is False
    plotting.use_book_style()
    assert plt.rcParams["legend.fontsize"] == plotting.STYLE["legend.fontsize"]


def test_style_is_readable_on_a_projector():
    # at figure.dpi 100, 10 pt is 14 px: the smallest text the book's figures use
    plotting.use_book_style()
    sizes = [plt.rcParams[k] for k in ("font.size", "axes.labelsize", "xtick.labelsize",
                                       "ytick.labelsize", "legend.fontsize")]
    assert min(sizes) >= 10


def test_bode_labels_both_axes_with_units():
    plotting.use_book_style()
    f = np.geomspace(10, 1e4, 50)
    fig, (ag, ap) = plotting.bode(f, 1 / (1 + 1j * f / 100), label="low-pass")
    try:
        assert ag.get_ylabel() == "gain [dB]" and ap.get_ylabel() == "phase [deg]"
        assert ap.get_xlabel() == "frequency [Hz]"
        gain = ag.get_lines()[0].get_ydata()
        assert np.allclose(gain, -10 * np.log10(1 + (f / 100) ** 2), atol=1e-12)
        assert ag.get_legend().get_texts()[0].get_fontsize() >= 10
    finally:
        plt.close(fig)
