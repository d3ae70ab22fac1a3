r"""The one chart style of skelbench, read from ``crates/report/chart_style.toml``.

A method's label is ``FAMILY/CONFIG`` (family = the text before the first ``/``, the whole label
if there is none). Its colour and marker are resolved by the same rules as the Rust side
(``crates/report``), so that a method looks the same on every figure of either language:

- listed family and listed configuration: the family's ``hue`` at the configuration's ``shade``
  and the configuration's ``marker``;
- listed family, unlisted configuration: the family's hue (shade 0) and
  ``fallback_markers[fnv1a64(label) % len]``;
- unlisted family: ``fallback_hues[fnv1a64(family) % len]`` and
  ``fallback_markers[fnv1a64(label) % len]``.

``fnv1a64`` is the 64-bit FNV-1a hash (offset basis 0xcbf29ce484222325, prime 0x100000001b3)
over the label's UTF-8 bytes. A shade :math:`s` mixes each sRGB channel :math:`c \in [0, 255]`
toward black (:math:`s > 0`) or white (:math:`s < 0`) by the factor :math:`k = 0.78^{|s|}`:

.. math::  c' = \mathrm{round}(c\,k) \quad (s > 0), \qquad
           c' = \mathrm{round}(255 - (255 - c)\,k) \quad (s < 0),

rounded half away from zero; the result is written ``#RRGGBB`` in upper case.

The rest of this module applies the style to matplotlib axes: legends outside the data, log
axes labelled :math:`10^k` with minor ticks, percent axes, zero values on a log axis drawn at
the axis floor with a downward triangle, the guide lines of the ``[lines]`` table, and figures
written as SVG, PNG and PDF (byte-stable: no dates, a fixed SVG hash salt) beside a CSV of
exactly the plotted points.
"""

from __future__ import annotations

import csv
import math
import sys
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

#: The style table shared with the Rust side.
TOML_PATH = Path(__file__).resolve().parents[2] / "crates" / "report" / "chart_style.toml"

#: Each darker or lighter shade step keeps this fraction of the channel's distance to black or
#: white (22 % toward it).
SHADE_FACTOR = 0.78

FNV_OFFSET = 0xCBF29CE484222325
FNV_PRIME = 0x100000001B3
_MASK64 = (1 << 64) - 1

#: The table's marker names and the matplotlib marker that draws each.
MARKERS = {"circle": "o", "square": "s", "triangle": "^", "diamond": "D", "cross": "x",
           "plus": "+", "star": "*", "triangle_down": "v"}

#: The marker of a zero (or negative) value drawn at the floor of a log axis.
FLOOR_MARKER = "v"

#: Resolution of the PNGs (dots per inch).
PNG_DPI = 150


def fnv1a64(data: str | bytes) -> int:
    """64-bit FNV-1a of ``data`` (a ``str`` is hashed as its UTF-8 bytes)."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    h = FNV_OFFSET
    for b in data:
        h ^= b
        h = (h * FNV_PRIME) & _MASK64
    return h


def _round_half_away(x: float) -> int:
    return int(math.floor(x + 0.5)) if x >= 0 else -int(math.floor(-x + 0.5))


def shade(hue: str, s: int) -> str:
    """``hue`` (``#RRGGBB``) at shade ``s``: darker for s > 0, lighter for s < 0 (see the module
    docstring); ``#RRGGBB`` upper case."""
    h = hue.lstrip("#")
    if len(h) != 6:
        raise ValueError(f"colour {hue!r}: expected #RRGGBB")
    rgb = [int(h[i:i + 2], 16) for i in (0, 2, 4)]
    k = SHADE_FACTOR ** abs(s)
    if s > 0:
        out = [_round_half_away(c * k) for c in rgb]
    elif s < 0:
        out = [_round_half_away(255 - (255 - c) * k) for c in rgb]
    else:
        out = rgb
    return "#" + "".join(f"{c:02X}" for c in out)


@dataclass(frozen=True)
class Line:
    """A guide line of the ``[lines]`` table: colour and dash pattern (on, off, ... in px;
    empty = solid)."""

    color: str
    dash: tuple[float, ...]

    def kwargs(self, linewidth: float = 1.0) -> dict:
        """matplotlib keyword arguments drawing this line (dash lengths in points: matplotlib
        scales a dash pattern by the line width, hence the division)."""
        ls = "-" if not self.dash else (0, tuple(d / linewidth for d in self.dash))
        return {"color": self.color, "linestyle": ls, "linewidth": linewidth}


@dataclass
class ChartStyle:
    """The parsed ``chart_style.toml``."""

    fallback_markers: list[str]
    fallback_hues: list[str]
    families: dict[str, dict]
    lines: dict[str, Line] = field(default_factory=dict)

    @classmethod
    def from_toml(cls, path: Path | str = TOML_PATH) -> "ChartStyle":
        path = Path(path)
        try:
            doc = tomllib.loads(path.read_text(encoding="utf-8"))
        except (OSError, tomllib.TOMLDecodeError) as e:
            raise ValueError(f"{path}: {e}") from None
        for key in ("fallback_markers", "fallback_hues"):
            if not doc.get(key):
                raise ValueError(f"{path}: `{key}` is missing or empty")
        for m in doc["fallback_markers"]:
            if m not in MARKERS:
                raise ValueError(f"{path}: fallback_markers: unknown marker {m!r}")
        families = doc.get("families", {})
        for name, fam in families.items():
            if "hue" not in fam:
                raise ValueError(f"{path}: families.{name}.hue is missing")
            for cfg, c in fam.get("configs", {}).items():
                if c.get("marker") not in MARKERS:
                    raise ValueError(f"{path}: families.{name}.configs.{cfg}.marker: unknown "
                                     f"marker {c.get('marker')!r}")
        lines = {k: Line(v["color"], tuple(v.get("dash", []))) for k, v in doc.get("lines", {}).items()}
        return cls(list(doc["fallback_markers"]), list(doc["fallback_hues"]), families, lines)

    def labels(self) -> list[str]:
        """Every listed ``FAMILY/CONFIG`` label, in the table's order."""
        return [f"{f}/{c}" for f, fam in self.families.items() for c in fam.get("configs", {})]

    def style(self, label: str) -> tuple[str, str]:
        """``(colour #RRGGBB, marker name)`` of ``label``."""
        family, _, config = label.partition("/")
        marker = self.fallback_markers[fnv1a64(label) % len(self.fallback_markers)]
        fam = self.families.get(family)
        if fam is None:
            return self.fallback_hues[fnv1a64(family) % len(self.fallback_hues)], marker
        cfg = fam.get("configs", {}).get(config)
        if cfg is None:
            return shade(fam["hue"], 0), marker
        return shade(fam["hue"], int(cfg.get("shade", 0))), cfg["marker"]

    def line(self, name: str) -> Line:
        try:
            return self.lines[name]
        except KeyError:
            raise KeyError(f"chart_style.toml: no line {name!r} in [lines]") from None


@lru_cache(maxsize=1)
def default() -> ChartStyle:
    """The committed table (read once)."""
    return ChartStyle.from_toml(TOML_PATH)


def style(label: str) -> tuple[str, str]:
    """``(colour #RRGGBB, marker name)`` of ``label`` by the committed table."""
    return default().style(label)


def mpl_style(label: str) -> dict:
    """matplotlib keyword arguments (colour, marker) of ``label``; the open markers (cross,
    plus) are drawn with a thicker edge, the others filled."""
    color, marker = style(label)
    m = MARKERS[marker]
    kw = {"color": color, "marker": m, "markersize": 6}
    if m in "x+":
        kw["markeredgewidth"] = 1.6
    return kw


# ---------------------------------------------------------------------------------------------
# matplotlib helpers


def rc() -> dict:
    """rcParams of every figure: fixed SVG hash salt and text as paths (byte-stable output)."""
    return {"svg.hashsalt": "skelbench", "svg.fonttype": "path", "font.size": 9,
            "axes.titlesize": 10, "legend.fontsize": 8, "pdf.compression": 6}


def styled(fn):
    """Run ``fn`` (a function drawing a figure) under :func:`rc`."""
    import functools

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        with plt.rc_context(rc()):
            return fn(*args, **kwargs)

    return wrapper


def log_axis(ax, which: str = "y") -> None:
    """A log axis labelled 10^k at the decades, with unlabelled minor ticks at 2..9."""
    from matplotlib.ticker import LogFormatterSciNotation, LogLocator, NullFormatter

    axis = ax.yaxis if which == "y" else ax.xaxis
    (ax.set_yscale if which == "y" else ax.set_xscale)("log")
    axis.set_major_locator(LogLocator(base=10.0, numticks=12))
    axis.set_major_formatter(LogFormatterSciNotation(base=10.0))
    axis.set_minor_locator(LogLocator(base=10.0, subs=tuple(range(2, 10)), numticks=12))
    axis.set_minor_formatter(NullFormatter())


def percent_axis(ax, which: str = "y", decimals: int | None = None) -> None:
    """Values already in percent, labelled with a % sign, with minor ticks."""
    from matplotlib.ticker import AutoMinorLocator, PercentFormatter

    axis = ax.yaxis if which == "y" else ax.xaxis
    axis.set_major_formatter(PercentFormatter(xmax=100.0, decimals=decimals))
    axis.set_minor_locator(AutoMinorLocator())


def linear_minor(ax, which: str = "both") -> None:
    from matplotlib.ticker import AutoMinorLocator

    if which in ("x", "both"):
        ax.xaxis.set_minor_locator(AutoMinorLocator())
    if which in ("y", "both"):
        ax.yaxis.set_minor_locator(AutoMinorLocator())


def guide(ax, name: str, *, y: float | None = None, x: float | None = None, label=None):
    """A horizontal (``y``) or vertical (``x``) guide line of the ``[lines]`` table. Its gid is
    ``guide:NAME``, so that it is told apart from the data series."""
    kw = default().line(name).kwargs(1.0)
    if y is not None:
        ln = ax.axhline(y, **kw, label=label if label else "_nolegend_")
    else:
        ln = ax.axvline(x, **kw, label=label if label else "_nolegend_")
    ln.set_gid(f"guide:{name}")
    return ln


def floor_legend_entry(ax, data: "FigureData", panel: str) -> None:
    """A legend entry for the floor marker where ``panel`` has values drawn at the floor."""
    if any(r["at_floor"] for r in data.rows if r["panel"] == panel):
        ln, = ax.plot([], [], linestyle="none", marker=FLOOR_MARKER, color="0.3",
                      label="zero or negative: drawn at the axis floor")
        ln.set_gid("legend:floor")


def legend_outside(ax, where: str = "right", **kw):
    """The legend beside the axes (``right``) or below them (``below``: under the tick labels
    and the axis label, measured on the drawn figure), never over the data. Call it after
    ``tight_layout``: the position is in the axes' coordinates."""
    if where == "right":
        return ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0,
                         frameon=False, **kw)
    fig = ax.figure
    fig.canvas.draw()
    tight = ax.get_tightbbox(fig.canvas.get_renderer(), bbox_extra_artists=[])
    y = ax.transAxes.inverted().transform((0.0, tight.y0))[1]
    return ax.legend(loc="upper center", bbox_to_anchor=(0.5, y - 0.02), borderaxespad=0.0,
                     frameon=False, ncol=kw.pop("ncol", 2), **kw)


class FigureData:
    """The data series drawn on a figure, one row per plotted point, for the figure's CSV.

    Columns: ``panel`` (the axes' name), ``series`` (the legend label), ``x``, ``y`` (the value
    drawn, in the axis unit), ``value`` (the value before the log floor: equal to ``y`` except
    where ``at_floor`` is 1, a zero or negative value on a log axis drawn at the axis floor).
    """

    COLUMNS = ("panel", "series", "x", "y", "value", "at_floor", "x_unit", "y_unit")

    def __init__(self):
        self.rows: list[dict] = []

    def plot(self, ax, panel: str, series: str, x, y, *, style_label: str, x_unit: str,
             y_unit: str, linestyle: str = "-", floor: float | None = None, legend=None):
        """Draw ``y`` against ``x`` in the style of ``style_label`` and record the points.

        On a log y axis pass ``floor`` (the axis' lower limit): values <= 0 are drawn there
        with a downward triangle (:data:`FLOOR_MARKER`) and flagged ``at_floor`` in the CSV,
        instead of being dropped. Returns the data Line2D; the gid of every Line2D drawn is
        ``series:PANEL:SERIES`` (``...:floor`` for the floor markers)."""
        kw = mpl_style(style_label)
        xs = [float(v) for v in x]
        vals = [float(v) for v in y]
        pos = [v > 0 or floor is None for v in vals]
        xp = [a for a, ok in zip(xs, pos) if ok]
        yp = [b for b, ok in zip(vals, pos) if ok]
        ln, = ax.plot(xp, yp, linestyle=linestyle, label=legend or series, **kw)
        ln.set_gid(f"series:{panel}:{series}")
        for a, b, ok in zip(xs, vals, pos):
            if ok:
                self.rows.append(self._row(panel, series, a, b, b, 0, x_unit, y_unit))
        low = [(a, b) for a, b, ok in zip(xs, vals, pos) if not ok]
        if low:
            fl, = ax.plot([a for a, _ in low], [floor] * len(low), linestyle="none",
                          marker=FLOOR_MARKER, color=kw["color"], markersize=7, clip_on=False,
                          label="_nolegend_", zorder=5)
            fl.set_gid(f"series:{panel}:{series}:floor")
            for a, b in low:
                self.rows.append(self._row(panel, series, a, floor, b, 1, x_unit, y_unit))
        return ln

    @staticmethod
    def _row(panel, series, x, y, value, at_floor, x_unit, y_unit) -> dict:
        return {"panel": panel, "series": series, "x": x, "y": y, "value": value,
                "at_floor": at_floor, "x_unit": x_unit, "y_unit": y_unit}

    def write_csv(self, path: Path) -> None:
        with open(path, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=self.COLUMNS, lineterminator="\n")
            w.writeheader()
            for r in self.rows:
                w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in r.items()})


def read_csv(path: Path) -> list[dict]:
    """A figure CSV back as rows (``x``, ``y``, ``value`` as floats, ``at_floor`` as int)."""
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("x", "y", "value"):
            r[k] = float(r[k])
        r["at_floor"] = int(r["at_floor"])
    return rows


def csv_path(stem: Path) -> Path:
    """The figure CSV of ``stem``: ``STEM_figure.csv`` (a study's own ``STEM.csv`` holds its
    data, every column; this one only the points drawn)."""
    stem = Path(stem)
    return stem.with_name(stem.name + "_figure.csv")


def save(fig, stem: Path, data: FigureData, csv_file: Path | None = None) -> list[Path]:
    """Write ``STEM.svg``, ``.png``, ``.pdf`` (no creation dates) and the figure CSV
    (``csv_file``, default :func:`csv_path`); return the paths."""
    import matplotlib.pyplot as plt

    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    out = csv_file or csv_path(stem)
    paths = []
    with plt.rc_context(rc()):
        paths += _savefig_all(fig, stem)
    data.write_csv(out)
    paths.append(out)
    plt.close(fig)
    return paths


def replot_command(replot, folder: str) -> int:
    """Exit status of a study's ``replot`` command: 0 once ``replot(Path(folder))`` has redrawn
    the figures from the folder's JSON, 2 with one ``error:`` line on stderr when it cannot
    (``OSError``, ``ValueError``: no study there, or one that does not parse)."""
    try:
        replot(Path(folder))
    except (OSError, ValueError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


def _savefig_all(fig, stem: Path) -> list[Path]:
    paths = []
    for ext, meta in (("svg", {"Date": None}), ("pdf", {"CreationDate": None, "ModDate": None}),
                      ("png", {"Software": None})):
        p = stem.with_name(f"{stem.name}.{ext}")
        fig.savefig(p, metadata=meta, bbox_inches="tight", pad_inches=0.05,
                    **({"dpi": PNG_DPI} if ext == "png" else {}))
        paths.append(p)
    return paths
