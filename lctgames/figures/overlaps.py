"""Checks of a drawn figure's layout: legends that cover data or each other.

The figure families keep every legend off the data (:func:`lctgames.figures.plotting.
legend_outside`, :func:`~lctgames.figures.plotting.figure_legend`); the tests check each
figure they write with :func:`legend_overlaps`, in display coordinates.
"""

from __future__ import annotations

import numpy as np

__all__ = ["legend_overlaps"]


def _display_points(ax, renderer) -> list[tuple[str, np.ndarray]]:
    """Data drawn in ``ax`` as display-coordinate points (lines densified, so a line
    passing under a legend counts even between its vertices)."""
    out = []
    for line in ax.get_lines():
        if not line.get_visible():
            continue
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), dtype=float))
        xy = xy[np.all(np.isfinite(xy), axis=1)]
        if len(xy) > 1 and line.get_linestyle() not in ("None", "", " ", "none"):
            t = np.linspace(0.0, 1.0, 25)[:, None, None]
            xy = (xy[:-1][None] * (1 - t) + xy[1:][None] * t).reshape(-1, 2)
        out.append((f"line {line.get_label()!r}", xy))
    for coll in ax.collections:
        if not coll.get_visible():
            continue
        pts = []
        offsets = np.asarray(coll.get_offsets(), dtype=float)
        paths = coll.get_paths()
        if len(offsets) and len(paths) <= 1:  # scatter: the marker positions
            pts.append(coll.get_offset_transform().transform(offsets))
        else:
            tr = coll.get_transform()
            for p in paths:
                v = np.asarray(p.vertices, dtype=float)
                if len(v):
                    pts.append(tr.transform(v))
        if pts:
            out.append((f"{type(coll).__name__} {coll.get_label()!r}", np.concatenate(pts)))
    for patch in ax.patches:
        bb = patch.get_window_extent(renderer)
        if bb.width > 0 and bb.height > 0:
            xs = np.linspace(bb.x0, bb.x1, 8)
            ys = np.linspace(bb.y0, bb.y1, 8)
            out.append((f"patch {patch.get_label()!r}", np.array([(x, y) for x in xs for y in ys])))
    for text in ax.texts:
        bb = text.get_window_extent(renderer)
        out.append((f"text {text.get_text()!r}", np.array([[bb.x0, bb.y0], [bb.x1, bb.y1]])))
    for im in ax.images:
        bb = im.get_window_extent(renderer)
        out.append(("image", np.array([[bb.x0, bb.y0], [bb.x1, bb.y1], [bb.x0, bb.y1]])))
    return out


def legend_overlaps(fig) -> list[str]:
    """Legends that cover drawn data, as messages (empty when every legend is clear).

    Each legend's box (axes legends and figure legends) is compared in display
    coordinates with the points of every line (densified), collection, bar, text and
    image of every axes, clipped to that axes' area, and with the other legends' boxes.
    """
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = [(ax, ax.get_legend()) for ax in fig.axes if ax.get_legend() is not None]
    legends += [(None, leg) for leg in fig.legends]
    problems = []
    boxes = [leg.get_window_extent(renderer).shrunk(0.98, 0.98) for _, leg in legends]
    for a in range(len(boxes)):
        for b in range(a):
            if boxes[a].overlaps(boxes[b]):
                problems.append(f"legends {b} and {a} cover each other")
    for (owner, _), box in zip(legends, boxes, strict=True):
        for k, ax in enumerate(fig.axes):
            area = ax.get_window_extent(renderer)
            for what, pts in _display_points(ax, renderer):
                if not len(pts):
                    continue
                inside_ax = (
                    (pts[:, 0] >= area.x0)
                    & (pts[:, 0] <= area.x1)
                    & (pts[:, 1] >= area.y0)
                    & (pts[:, 1] <= area.y1)
                )
                p = pts[inside_ax]
                hit = (p[:, 0] > box.x0) & (p[:, 0] < box.x1)
                hit &= (p[:, 1] > box.y0) & (p[:, 1] < box.y1)
                if hit.any():
                    where = "figure legend" if owner is None else "legend"
                    problems.append(f"axes {k} ({ax.get_title()!r}): {where} covers {what}")
    return problems
