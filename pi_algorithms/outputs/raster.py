"""A small line-plot renderer on Pillow: panels with axes, ticks, labels and legends, saved as PNG.

What ``outputs.run_plot`` and ``protocol.report`` need and no more. Kept instead of matplotlib
because of measured time: ``benchmarks/plot_renderers.py`` draws a trial's balance.png in a fresh
process in 0.18 s CPU with this renderer and in 1.85 s CPU with matplotlib at its fastest (Agg
canvas without pyplot, imported when drawing, the same downsampled series, fixed legend places and
layout; load 13-15, both), of which its import alone is ~0.6 s: more than the whole one-trial
budget of ``pibench compute`` (1 s) for one picture. Everything is drawn at
``SUPERSAMPLE`` times the final size and reduced by box filtering, which anti-aliases lines and
polygons. Text uses matplotlib's DejaVu Sans (found without importing matplotlib), else Pillow's
default font.

Coordinates: a ``Panel`` maps data (x right, y up; a reversed ``xlim`` inverts the axis) to pixels
of its plot area; NaN splits a line.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

#: drawing scale over the final pixel size (anti-aliasing by a box filter on saving)
SUPERSAMPLE = 2
#: matplotlib's default colour cycle ("tab10"), the colours of the earlier matplotlib figure
COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b")
TICK_LENGTH = 4  # final pixels
#: zlib level of the PNG: 3 encodes a figure ~30 % faster than Pillow's default 6, 5 % larger
PNG_COMPRESSION = 3
#: colours of the saved PNG's palette: a figure of a few line colours and their anti-aliased
#: blends needs no more, and 1 byte a pixel encodes in half the time of RGB (Pillow's PNG filter
#: pass is most of the encoding), the file half the size
PALETTE_COLORS = 256
#: tick steps tried, times a power of ten
NICE_STEPS = (1.0, 2.0, 2.5, 5.0, 10.0)


def _font_file() -> str | None:
    """DejaVu Sans of matplotlib's data folder, located without importing matplotlib."""
    spec = importlib.util.find_spec("matplotlib")
    if spec is None or not spec.submodule_search_locations:
        return None
    path = (
        Path(list(spec.submodule_search_locations)[0])
        / "mpl-data"
        / "fonts"
        / "ttf"
        / "DejaVuSans.ttf"
    )
    return str(path) if path.is_file() else None


_FONTS: dict[float, ImageFont.FreeTypeFont] = {}


def font(points: float) -> ImageFont.FreeTypeFont:
    """The text font at ``points`` pt (110 dpi, supersampled)."""
    if points not in _FONTS:
        size = round(points * 110 / 72 * SUPERSAMPLE)
        file = _font_file()
        _FONTS[points] = ImageFont.truetype(file, size) if file else ImageFont.load_default(size)
    return _FONTS[points]


def nice_ticks(low: float, high: float, target: int = 6) -> np.ndarray:
    """Round tick values within [low, high], about ``target`` of them (steps 1, 2, 2.5, 5 ×
    10^k).
    """
    if not (math.isfinite(low) and math.isfinite(high)) or high <= low:
        return np.array([low]) if math.isfinite(low) else np.array([])
    raw = (high - low) / target
    power = 10.0 ** math.floor(math.log10(raw))
    step = next(s * power for s in NICE_STEPS if s * power >= raw)
    first = math.ceil(low / step - 1e-9)
    ticks = (first + np.arange(int(math.floor(high / step + 1e-9)) - first + 1)) * step
    return np.where(np.abs(ticks) < step * 1e-9, 0.0, ticks)


def tick_labels(ticks: np.ndarray) -> list[str]:
    """Tick values with the decimals their step needs (``−0.05``, ``0.00``, ``0.05``; minus sign
    U+2212 as matplotlib writes it).
    """
    step = float(np.min(np.diff(ticks))) if len(ticks) > 1 else 1.0
    decimals = next(
        (d for d in range(12) if abs(step * 10**d - round(step * 10**d)) < 1e-6 * step * 10**d), 12
    )
    return [f"{t:.{decimals}f}".replace("-", "\u2212") for t in ticks]


class Canvas:
    """A white figure of ``width`` x ``height`` final pixels."""

    def __init__(self, width: int, height: int) -> None:
        self.width, self.height = width, height
        self.image = Image.new("RGB", (width * SUPERSAMPLE, height * SUPERSAMPLE), "white")
        self.draw = ImageDraw.Draw(self.image)

    def text(
        self,
        xy: tuple[float, float],
        text: str,
        points: float = 10,
        anchor: str = "mm",
        fill: str = "black",
        rotate: bool = False,
    ) -> None:
        """``text`` at final pixel ``xy`` (``anchor`` as Pillow's, e.g. "mm", "rt"); ``rotate``:
        reading upwards (a y-axis label), centred at ``xy``.
        """
        x, y = xy[0] * SUPERSAMPLE, xy[1] * SUPERSAMPLE
        if not rotate:
            self.draw.text((x, y), text, fill=fill, font=font(points), anchor=anchor)
            return
        left, top, right, bottom = font(points).getbbox(text, anchor="lt")
        label = Image.new("L", (right + 2, bottom + 2), 0)
        ImageDraw.Draw(label).text((0, 0), text, fill=255, font=font(points), anchor="lt")
        label = label.rotate(90, expand=True)
        self.image.paste(fill, (round(x - label.width / 2), round(y - label.height / 2)), label)

    def text_width(self, text: str, points: float = 10) -> float:
        """Width of ``text`` in final pixels."""
        return font(points).getlength(text) / SUPERSAMPLE

    def legend(
        self,
        xy: tuple[float, float],
        entries: list[tuple[str, str, str]],
        columns: int,
        anchor: str = "rt",
        points: float = 8,
    ) -> None:
        """A framed legend of ``(label, colour, kind)`` entries (kind "line" or "patch") in
        ``columns`` columns, its corner ``anchor`` ("rt": right top, "mt": middle top) at ``xy``.
        """
        rows = -(-len(entries) // columns)
        swatch, gap, row_height = 24, 10, points * 110 / 72 + 5
        widths = [
            max(self.text_width(e[0], points) for e in entries[c::columns]) + swatch + gap
            for c in range(min(columns, len(entries)))
        ]
        width, height = sum(widths) + gap, rows * row_height + 6
        left = xy[0] - width if anchor[0] == "r" else xy[0] - width / 2
        top = xy[1]
        s = SUPERSAMPLE
        self.draw.rectangle(
            [left * s, top * s, (left + width) * s, (top + height) * s],
            fill="white",
            outline="#cccccc",
            width=s,
        )
        for k, (label, color, kind) in enumerate(entries):
            column, row = k % columns, k // columns
            x = left + gap / 2 + sum(widths[:column])
            y = top + 3 + (row + 0.5) * row_height
            if kind == "patch":
                self.draw.rectangle(
                    [(x + 2) * s, (y - 4) * s, (x + swatch - 4) * s, (y + 4) * s],
                    fill=color,
                    outline="#666666",
                    width=s,
                )
            else:
                self.draw.line(
                    [(x + 2) * s, y * s, (x + swatch - 4) * s, y * s], fill=color, width=2 * s
                )
            self.text((x + swatch, y), label, points, anchor="lm")

    def save(self, path: str | Path) -> Path:
        """Reduce to the final size (box filter) and write the PNG (palette of the image's
        ``PALETTE_COLORS`` most used colours, fast octree).
        """
        path = Path(path)
        final = self.image.reduce(SUPERSAMPLE)
        final.quantize(PALETTE_COLORS, method=Image.Quantize.FASTOCTREE).save(
            path, format="PNG", compress_level=PNG_COMPRESSION
        )
        return path


class Panel:
    """A plot area at final pixels ``box = (left, top, width, height)`` of ``canvas``, showing
    ``xlim`` x ``ylim`` (data units).
    """

    def __init__(
        self,
        canvas: Canvas,
        box: tuple[float, float, float, float],
        xlim: tuple[float, float],
        ylim: tuple[float, float],
    ) -> None:
        self.canvas, self.box = canvas, box
        self.xlim, self.ylim = xlim, ylim
        s = SUPERSAMPLE
        self.layer = Image.new("RGB", (round(box[2] * s), round(box[3] * s)), "white")
        self.draw = ImageDraw.Draw(self.layer)

    def pixels(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Data -> supersampled pixels of the plot area."""
        (x0, x1), (y0, y1) = self.xlim, self.ylim
        w, h = self.layer.size
        return (np.asarray(x, float) - x0) / (x1 - x0) * w, (y1 - np.asarray(y, float)) / (
            y1 - y0
        ) * h

    def line(self, x: np.ndarray, y: np.ndarray, color: str, width: float = 1.0) -> None:
        """The polyline through ``(x, y)``, broken where a point is not finite."""
        px, py = self.pixels(x, y)
        finite = np.isfinite(px) & np.isfinite(py)
        breaks = np.flatnonzero(np.diff(np.r_[0, finite.astype(np.int8), 0]))
        for start, stop in zip(breaks[::2], breaks[1::2], strict=False):
            points = np.column_stack([px[start:stop], py[start:stop]]).ravel().tolist()
            if len(points) == 2:
                points *= 2
            self.draw.line(points, fill=color, width=max(1, round(width * SUPERSAMPLE * 1.4)))

    def fill(self, x: np.ndarray, y: np.ndarray, color: str, edge: str) -> None:
        """The filled polygon with corners ``(x, y)``."""
        px, py = self.pixels(x, y)
        self.draw.polygon(
            np.column_stack([px, py]).ravel().tolist(), fill=color, outline=edge, width=SUPERSAMPLE
        )

    def hline(self, y: float, color: str = "black", width: float = 0.8) -> None:
        """A horizontal line at data height ``y`` across the x range (width in pixels)."""
        self.line(np.array(self.xlim), np.array([y, y]), color, width)

    def vline(
        self, x: float, color: str = "#808080", width: float = 1.0, dash: float = 0.0
    ) -> None:
        """A vertical line at ``x``; ``dash`` > 0: dashes of that many final pixels."""
        y = np.linspace(*self.ylim, 2 if dash <= 0 else max(2, round(self.box[3] / dash) | 1))
        if dash > 0:  # every other segment left out
            y = np.insert(y, np.arange(2, len(y), 2), np.nan)
        self.line(np.full(len(y), x), y, color, width)

    def markers(self, x: np.ndarray, y: np.ndarray, color: str, radius: float = 3.0) -> None:
        """Filled circles of ``radius`` final pixels at the finite points."""
        px, py = self.pixels(x, y)
        r = radius * SUPERSAMPLE
        for cx, cy in zip(px, py, strict=True):
            if np.isfinite(cx) and np.isfinite(cy):
                self.draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=color)

    def error_bars(
        self, x: np.ndarray, low: np.ndarray, high: np.ndarray, color: str, cap: float = 3.0
    ) -> None:
        """Vertical bars from ``low`` to ``high`` at ``x``, with caps of ``cap`` final pixels."""
        for xk, lk, hk in zip(x, low, high, strict=True):
            if np.isfinite(lk) and np.isfinite(hk):
                self.line(np.array([xk, xk]), np.array([lk, hk]), color)
                for end in (lk, hk):
                    px, py = self.pixels(np.array([xk]), np.array([end]))
                    c = cap * SUPERSAMPLE
                    self.draw.line(
                        [px[0] - c, py[0], px[0] + c, py[0]], fill=color, width=SUPERSAMPLE
                    )

    def grid(self, color: str = "#e6e6e6") -> None:
        """Light lines at the ticks of both axes (draw first: data go over them)."""
        for value in nice_ticks(*sorted(self.xlim)):
            self.line(np.array([value, value]), np.array(self.ylim), color, 0.7)
        for value in nice_ticks(*sorted(self.ylim)):
            self.line(np.array(self.xlim), np.array([value, value]), color, 0.7)

    def finish(
        self, xlabel: str = "", ylabel: str = "", title: str = "", xticks: bool = True
    ) -> None:
        """Paste the plot area onto the canvas and draw its frame, ticks and labels."""
        canvas, (left, top, width, height), s = self.canvas, self.box, SUPERSAMPLE
        canvas.image.paste(self.layer, (round(left * s), round(top * s)))
        canvas.draw.rectangle(
            [left * s, top * s, (left + width) * s, (top + height) * s], outline="black", width=s
        )
        bottom = top + height
        label_right = left
        for value, text in zip(yt := nice_ticks(*sorted(self.ylim)), tick_labels(yt), strict=True):
            y = top + (self.ylim[1] - value) / (self.ylim[1] - self.ylim[0]) * height
            canvas.draw.line(
                [(left - TICK_LENGTH) * s, y * s, left * s, y * s], fill="black", width=s
            )
            canvas.text((left - TICK_LENGTH - 3, y), text, 10, anchor="rm")
            label_right = min(label_right, left - TICK_LENGTH - 3 - canvas.text_width(text))
        if xticks:
            for value, text in zip(
                xt := nice_ticks(*sorted(self.xlim)), tick_labels(xt), strict=True
            ):
                x = left + (value - self.xlim[0]) / (self.xlim[1] - self.xlim[0]) * width
                canvas.draw.line(
                    [x * s, bottom * s, x * s, (bottom + TICK_LENGTH) * s], fill="black", width=s
                )
                canvas.text((x, bottom + TICK_LENGTH + 2), text, 10, anchor="mt")
        if xlabel:
            canvas.text((left + width / 2, bottom + TICK_LENGTH + 22), xlabel, 10, anchor="mt")
        if ylabel:
            canvas.text((label_right - 12, top + height / 2), ylabel, 10, rotate=True)
        if title:
            canvas.text((left + width / 2, top - 6), title, 12, anchor="mb")


def limits(*arrays: np.ndarray, margin: float = 0.05) -> tuple[float, float]:
    """The finite range of ``arrays`` widened by ``margin`` of it on each side (±0.5 around a
    constant, (0, 1) when nothing is finite).
    """
    finite = [a[np.isfinite(a)] for a in map(np.asarray, arrays)]
    finite = [a for a in finite if a.size]
    if not finite:
        return 0.0, 1.0
    low, high = min(float(a.min()) for a in finite), max(float(a.max()) for a in finite)
    if high - low < 1e-12:
        return low - 0.5, high + 0.5
    pad = (high - low) * margin
    return low - pad, high + pad


def equal_aspect(
    xlim: tuple[float, float], ylim: tuple[float, float], width: float, height: float
) -> tuple[tuple[float, float], tuple[float, float]]:
    """Limits widened about their centres so that a metre spans as many pixels on both axes."""
    per_pixel = max((xlim[1] - xlim[0]) / width, (ylim[1] - ylim[0]) / height)
    cx, cy = sum(xlim) / 2, sum(ylim) / 2
    return (
        (cx - per_pixel * width / 2, cx + per_pixel * width / 2),
        (cy - per_pixel * height / 2, cy + per_pixel * height / 2),
    )
