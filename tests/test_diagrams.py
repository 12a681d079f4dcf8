"""Block diagrams: each draws on the Axes it is given, names the blocks and signals of
the paper's figure, and keeps every label inside the drawing and clear of the others."""

import itertools

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from adaptive_servo import diagrams  # noqa: E402

EXPECTED = {
    "track_following_loop": ("r = 0", "PES = −y", "C(z)", "N(z)", "e: excitation",
                             "P(z)", "y: head", "L = C·N·P"),
    "estimator_chain": ("tones (10)", "loop", "PES", "band-pass", "2-tap FIR (13)",
                        r"[1,\ -2\lambda,\ 1]", "LMS on λ (31)", "λ*", "notch redesign",
                        "new N(z)"),
    "fxlms_structure": ("d(k)", "G_d(q^{-1})", r"\hat W(k)", r"\hat d_0 + \hat d_1",
                        "G_u(q^{-1})", r"\hat G_u(q^{-1})", "y(k)", "error e",
                        "x(k)", "FXLMS", "P = $G_u/\\hat G_u$ (8)"),
}


def _inside(inner, outer):
    return (inner.x0 >= outer.x0 and inner.x1 <= outer.x1
            and inner.y0 >= outer.y0 and inner.y1 <= outer.y1)


def draw(name):
    fig, ax = plt.subplots(figsize=diagrams.FIGSIZE[name])
    out = getattr(diagrams, name)(ax)
    fig.canvas.draw()
    return fig, ax, out


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_returns_its_axes_with_the_papers_labels(name):
    fig, ax, out = draw(name)
    try:
        assert out is ax
        texts = [t.get_text() for t in ax.texts]
        missing = [want for want in EXPECTED[name] if not any(want in t for t in texts)]
        assert not missing, f"labels missing from {name}: {missing}"
        assert len(ax.patches) >= 4, "a block diagram has boxes"
        assert not ax.axison
    finally:
        plt.close(fig)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_labels_stay_inside_and_apart(name):
    fig, ax, _ = draw(name)
    try:
        renderer = fig.canvas.get_renderer()
        frame = ax.get_window_extent(renderer)
        boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in ax.texts
                 if t.get_text()]          # arrows are empty annotations
        outside = [s for s, b in boxes
                   if b.x0 < frame.x0 - 1 or b.x1 > frame.x1 + 1
                   or b.y0 < frame.y0 - 1 or b.y1 > frame.y1 + 1]
        assert not outside, f"labels cut off by the frame: {outside}"
        clash = [(a, b) for (a, ba), (b, bb) in itertools.combinations(boxes, 2)
                 if ba.overlaps(bb)]
        assert not clash, f"labels drawn over each other: {clash}"
        blocks = [p.get_window_extent(renderer) for p in ax.patches]
        astride = [s for s, b in boxes for p in blocks
                   if b.overlaps(p) and not _inside(b, p)]
        assert not astride, f"labels across the edge of a block or junction: {astride}"
    finally:
        plt.close(fig)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_rejects_what_is_not_an_axes(name):
    with pytest.raises(ValueError, match="ax must be a matplotlib Axes"):
        getattr(diagrams, name)(plt.figure())
    plt.close("all")
