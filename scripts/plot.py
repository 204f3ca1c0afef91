#!/usr/bin/env python3
"""Draws voltex's --plot PNGs from the CSV files its commands write, with matplotlib.

Usage: plot.py KIND CSV OUT.png [--machine TEXT] [--title TEXT] [KIND's options]

  memory           voltex memory --csv: bytes per encoding, per volume, target and total
                   [--budget BYTES] [--baseline ENC]... [--volume-name NAME]...
  compress-time    voltex bench compress --csv: encode time against threads
  compress-psnr    voltex bench compress --csv: PSNR against speed at one thread
  render           voltex bench render --csv: frame time per orbit frame
  tradeoff-time    voltex tradeoff --csv: PSNR against frame time, Pareto front marked
  tradeoff-memory  voltex tradeoff --csv: PSNR against device memory, Pareto front marked

Without --machine, the CSV's leading '# ...' line (how the benchmark was measured) names the
machine. voltex runs this script for every --plot; it also redraws a plot from a kept CSV.
Errors are one line on stderr and exit status 1, and OUT.png is then left as it was.
"""
import argparse
import csv
import math
import os
import secrets
import sys
import textwrap


def fail(message):
    # One line: voltex passes it on as the cause in its own one-line error.
    print("plot.py: " + " ".join(str(message).split()), file=sys.stderr)
    sys.exit(1)


try:
    import matplotlib

    matplotlib.use("Agg")  # no display on CI machines or over ssh
    import matplotlib.pyplot as plt
    from matplotlib import ticker
except ImportError as e:
    fail(f"matplotlib not found ({e}): install python3-matplotlib")

MIB = float(1 << 20)
MARKERS = "osD^v<>pP*Xh"
OUR_QUALITIES = ("fast", "balanced", "best")  # other encoders in bench compress are the peers


class Table:
    """A CSV's rows as dicts, its '#' comment lines kept apart."""

    def __init__(self, path, columns):
        self.path = path
        try:
            with open(path, newline="") as f:
                lines = f.read().splitlines()
        except OSError as e:
            fail(f"{path}: {e.strerror}")
        self.comments = [l[1:].strip() for l in lines if l.startswith("#")]
        reader = csv.DictReader(l for l in lines if l and not l.startswith("#"))
        self.rows = list(reader)
        header = reader.fieldnames or []
        missing = [c for c in columns if c not in header]
        if missing:
            fail(f"{path}: no column {', '.join(missing)} (columns: {', '.join(header) or 'none'})")
        if not self.rows:
            fail(f"{path}: no data rows")

    def num(self, row, column):
        try:
            return float(row[column])
        except (TypeError, ValueError):
            fail(f"{self.path}: {column} '{row[column]}' is not a number")


def finite(*values):
    return all(math.isfinite(v) for v in values)


class PlainLogFormatter(ticker.LogFormatter):
    """LogFormatter's choice of which ticks to label (minor ones too on a short axis), with
    plain numbers (0.01, 40, 2000) instead of 1e-02."""

    def _num_to_string(self, x, vmin, vmax):
        return f"{x:g}"


def plain_log(axis):
    axis.set_major_formatter(PlainLogFormatter())
    axis.set_minor_formatter(PlainLogFormatter(labelOnlyBase=False))


def figure(args, table, default_title, size, columns=1):
    fig, axes = plt.subplots(1, columns, figsize=size, dpi=100, layout="constrained", squeeze=False)
    fig.suptitle(args.title or default_title, fontsize=14, fontweight="bold")
    machine = args.machine or (table.comments[0] if table.comments else "")
    if machine:
        # As the figure's bottom label, so constrained layout keeps room for it under the axes.
        fig.supxlabel("\n".join(textwrap.wrap(machine, 140)), fontsize=8, color="0.35")
    return fig, list(axes[0])


def save(fig, out):
    # A temporary file in the same folder, renamed over OUT: readers never see half a PNG,
    # and a failure leaves the previous file alone.
    tmp = f"{out}.tmp-{secrets.token_hex(8)}"
    try:
        with open(tmp, "xb") as f:
            fig.savefig(f, format="png")
        os.replace(tmp, out)
    except OSError as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        fail(f"{out}: cannot write: {e.strerror or e}")
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def mib_text(mib):
    return f"{mib:.0f}" if mib >= 10 else f"{mib:.1f}"


def plot_memory(args):
    t = Table(args.csv, ["encoding", "volume", "brick", "bytes"])
    encodings, per_volume, target, total = [], {}, {}, {}
    for r in t.rows:
        e = r["encoding"]
        if e not in encodings:
            encodings.append(e)
        mib = t.num(r, "bytes") / MIB
        if r["brick"] == "all":
            per_volume.setdefault(e, {})[int(t.num(r, "volume"))] = mib
        elif r["brick"] == "target":
            target[e] = mib
        elif r["brick"] == "total":
            total[e] = mib
    volumes = sorted({v for d in per_volume.values() for v in d})
    names = args.volume_name or []
    bars = [(f"volume {v}: {names[v]}" if v < len(names) else f"volume {v}",
             [per_volume.get(e, {}).get(v, 0) for e in encodings]) for v in volumes]
    bars.append(("render target", [target.get(e, 0) for e in encodings]))
    bars.append(("total", [total.get(e, 0) for e in encodings]))

    fig, (ax,) = figure(args, t, "Device memory per texture encoding", (10, 6.5))
    width = 0.8 / len(bars)
    for i, (label, values) in enumerate(bars):
        xs = [g + (i - (len(bars) - 1) / 2) * width for g in range(len(encodings))]
        # Totals in black so they stand out from their parts.
        rects = ax.bar(xs, values, width, label=label, color="0.15" if label == "total" else None)
        ax.bar_label(rects, labels=[mib_text(v) for v in values], fontsize=7, padding=2)
    if args.budget:
        ax.axhline(args.budget / MIB, color="firebrick", linestyle="--", linewidth=1.5,
                   label=f"budget {mib_text(args.budget / MIB)} MiB")
    baseline = set(args.baseline or [])
    ax.set_xticks(range(len(encodings)), [e + ("\n(baseline)" if e in baseline else "") for e in encodings])
    ax.set_xlabel("texture encoding" + ("; baseline: a scalar texture, the TF applied in the shader" if baseline else ""))
    ax.set_ylabel("device memory (MiB)")
    ax.set_ylim(0, ax.get_ylim()[1] * 1.08)  # room for the value labels
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=9)
    save(fig, args.out)


def plot_compress_time(args):
    t = Table(args.csv, ["volume", "encoder", "threads", "seconds_median"])
    lines = {}
    for r in t.rows:
        if r["encoder"] in OUR_QUALITIES:
            lines.setdefault((r["volume"], r["encoder"]), []).append(
                (t.num(r, "threads"), t.num(r, "seconds_median")))
    if not lines:
        fail(f"{t.path}: no rows for the fast, balanced or best encoder")
    volumes = sorted({v for v, _ in lines})
    fig, (ax,) = figure(args, t, "BC3 encode time against threads", (10, 6.5))
    # Colour tells the volume, line style and marker the quality.
    style = {"fast": ("o", ":"), "balanced": ("s", "--"), "best": ("D", "-")}
    threads = set()
    for (volume, quality), points in sorted(lines.items(), key=lambda kv: (kv[0][0], OUR_QUALITIES.index(kv[0][1]))):
        points.sort()
        threads.update(x for x, _ in points)
        marker, ls = style[quality]
        ax.plot([x for x, _ in points], [y for _, y in points], marker=marker, linestyle=ls,
                color=f"C{volumes.index(volume)}", label=f"{volume}, {quality}")
    ax.set_yscale("log")
    plain_log(ax.yaxis)
    ax.set_xticks(sorted(threads))
    ax.set_xlabel("encoder threads")
    ax.set_ylabel("encode time (s, median of repeats; log scale)")
    ax.grid(which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1), title="volume, quality")
    save(fig, args.out)


def plot_compress_psnr(args):
    t = Table(args.csv, ["volume", "encoder", "threads", "mvoxels_per_s", "psnr_rgba_nonconst"])
    rows = [r for r in t.rows if t.num(r, "threads") == 1]
    if not rows:
        fail(f"{t.path}: no rows at 1 thread")
    encoders = list(dict.fromkeys(r["encoder"] for r in rows))
    volumes = list(dict.fromkeys(r["volume"] for r in rows))
    fig, (ax,) = figure(args, t, "BC3 quality against encode speed (one thread)", (10, 6.5))
    # Colour tells the encoder, marker the volume: two legends.
    for r in rows:
        x, y = t.num(r, "mvoxels_per_s"), t.num(r, "psnr_rgba_nonconst")
        if finite(x, y) and x > 0:
            ax.scatter(x, y, s=60, color=f"C{encoders.index(r['encoder']) % 10}",
                       marker=MARKERS[volumes.index(r["volume"]) % len(MARKERS)], edgecolor="black", linewidth=0.5)
    enc = [plt.Line2D([], [], linestyle="", marker="o", markersize=8, color=f"C{i % 10}",
                      label=e + (" (voltex)" if e in OUR_QUALITIES else "")) for i, e in enumerate(encoders)]
    vol = [plt.Line2D([], [], linestyle="", marker=MARKERS[i % len(MARKERS)], markersize=8, color="0.5", label=v)
           for i, v in enumerate(volumes)]
    ax.add_artist(ax.legend(handles=enc, title="encoder", fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1)))
    ax.legend(handles=vol, title="volume", fontsize=8, loc="lower left", bbox_to_anchor=(1.01, 0))
    ax.set_xscale("log")
    plain_log(ax.xaxis)
    ax.set_xlabel("encode speed (Mvoxels/s, one thread; log scale)")
    ax.set_ylabel("RGBA PSNR on non-constant blocks (dB)")
    ax.grid(which="both", alpha=0.3)
    save(fig, args.out)


def plot_render(args):
    t = Table(args.csv, ["encoding", "frame", "frame_ms"])
    series = {}
    for r in t.rows:
        series.setdefault(r["encoding"], []).append((t.num(r, "frame"), t.num(r, "frame_ms")))
    fig, (ax,) = figure(args, t, "Frame time per orbit frame", (12, 6))
    # More series than the ten default colours (the peers' run has 14): tab20 keeps them apart.
    colours = plt.get_cmap("tab20").colors if len(series) > 10 else [f"C{i}" for i in range(10)]
    for i, (encoding, points) in enumerate(series.items()):
        points.sort()
        ms = sorted(y for _, y in points)
        median = (ms[(len(ms) - 1) // 2] + ms[len(ms) // 2]) / 2
        colour = colours[i % len(colours)]
        ax.plot([x for x, _ in points], [y for _, y in points], marker=MARKERS[i % len(MARKERS)], color=colour,
                label=f"{encoding} (median {median:.1f} ms)")
        ax.axhline(median, color=colour, linestyle="--", linewidth=1)
    ax.set_ylim(0, ax.get_ylim()[1] * 1.05)  # from zero, so ratios between the lines read true
    ax.xaxis.get_major_locator().set_params(integer=True)
    ax.set_xlabel("orbit frame (after one warm-up frame)")
    ax.set_ylabel("frame time (ms, geometry + GPU; dashed: median)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1))
    save(fig, args.out)


def plot_prepare(args):
    t = Table(args.csv, ["scene", "threads", "read_ms", "classify_ms", "encode_ms", "total_ms"])
    series = {}
    for r in t.rows:
        series.setdefault(r["scene"], {}).setdefault(t.num(r, "threads"), []).append(r)
    if not series:
        fail(f"{t.path}: no rows")
    fig, (ax,) = figure(args, t, "Scene preparation time against threads", (10, 6.5))
    stages = [("total_ms", "-", "o", "total"), ("read_ms", ":", "v", "read (gunzip, resample)"),
              ("classify_ms", "--", "s", "classify"), ("encode_ms", "-.", "D", "encode")]
    threads = set()
    for i, (scene, by_threads) in enumerate(series.items()):
        xs = sorted(by_threads)
        threads.update(xs)
        for column, ls, marker, label in stages:
            ys = []
            for x in xs:
                v = sorted(t.num(r, column) for r in by_threads[x])
                ys.append((v[(len(v) - 1) // 2] + v[len(v) // 2]) / 2)
            ax.plot(xs, ys, linestyle=ls, marker=marker, color=f"C{i}", label=f"{scene}: {label}")
    ax.set_xscale("log", base=2)
    ax.set_xticks(sorted(threads))
    ax.get_xaxis().set_major_formatter(ticker.ScalarFormatter())
    ax.set_yscale("log")
    plain_log(ax.yaxis)
    ax.set_xlabel("worker threads")
    ax.set_ylabel("time (ms, median of repeats; log scale)")
    ax.grid(which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1), title="scene: stage")
    save(fig, args.out)


def label_spacings(ax, points, color):
    """Writes each point's slice spacing beside it; points that would print on top of each
    other (within a few per cent of the axes) share one label, e.g. "1, 0.5", between them."""
    ax.autoscale_view()
    to_axes = ax.transData + ax.transAxes.inverted()
    groups = []  # [spacings, axes x, axes y, data points]
    for spacing, x, y in points:
        fx, fy = to_axes.transform((x, y))
        near = [g for g in groups if abs(g[1] - fx) < 0.04 and abs(g[2] - fy) < 0.03]
        if near:
            near[0][0].append(spacing)
            near[0][3].append((x, y))
        else:
            groups.append([[spacing], fx, fy, [(x, y)]])
    for spacings, _, _, xy in groups:
        at = (max(x for x, _ in xy), sum(y for _, y in xy) / len(xy))
        ax.annotate(", ".join(f"{s:g}" for s in spacings), at, textcoords="offset points", xytext=(7, -3),
                    fontsize=7, color=color)


def plot_tradeoff(args, x_column, pareto_column, x_label, default_title):
    t = Table(args.csv, ["dataset", "encoding", "quality", "spacing", "framebuffer", x_column, "psnr", pareto_column])
    scale = 1 / MIB if x_column == "device_bytes" else 1
    # Frame time follows the slice spacing, memory does not: only the time plot joins a sweep
    # into a line.
    join = x_column != "device_bytes"
    datasets = list(dict.fromkeys(r["dataset"] for r in t.rows))
    fig, axes = figure(args, t, default_title, (7 * len(datasets) + 2.5, 7), len(datasets))

    def setting(r):  # everything but the spacing; the quality only matters to BC3
        flags = " ".join(f for f, column in (("pre-integrated", "preintegrated"), ("shaded", "shading"))
                         if r.get(column, "0") == "1")
        return (r["encoding"], r["quality"] if r["encoding"] == "bc3" else "", r["framebuffer"], flags)

    settings = list(dict.fromkeys(setting(r) for r in t.rows))
    handles = {}
    for ax, dataset in zip(axes, datasets):
        rows = [r for r in t.rows if r["dataset"] == dataset and finite(t.num(r, x_column), t.num(r, "psnr"))]
        front = sorted((t.num(r, x_column) * scale, t.num(r, "psnr")) for r in rows if t.num(r, pareto_column))
        if front:
            (handles["Pareto front"],) = ax.plot(*zip(*front), color="0.8", linewidth=9, solid_capstyle="round",
                                                 zorder=1, label="Pareto front")
        sweeps = []
        for i, key in enumerate(settings):
            points = sorted((t.num(r, "spacing"), t.num(r, x_column) * scale, t.num(r, "psnr"))
                            for r in rows if setting(r) == key)
            if not points:
                continue
            # A sweep (3+ spacings) is labelled point by point; a few points name their
            # spacings in the legend instead, where they cannot collide with the sweeps' labels.
            sweep = len(points) >= 3
            label = " ".join(k for k in (key[0], key[1], key[3]) if k) + f", {key[2]} target"
            if not sweep:
                label += " (spacing " + ", ".join(sorted({f"{p[0]:g}" for p in points}, key=float, reverse=True)) + ")"
            color = f"C{i % 10}"
            (handles[label],) = ax.plot([p[1] for p in points], [p[2] for p in points], color=color,
                                        marker=MARKERS[i % len(MARKERS)], markersize=7, zorder=2, label=label,
                                        linestyle="-" if join and sweep else "", linewidth=1)
            if sweep:
                sweeps.append((points, color))
        ax.set_xscale("log")
        plain_log(ax.xaxis)
        for points, color in sweeps:
            label_spacings(ax, points, color)
        ax.set_title(dataset)
        ax.set_xlabel(x_label)
        ax.set_ylabel("PSNR against the CPU reference (dB)")
        ax.grid(which="both", alpha=0.3)
    axes[-1].legend(handles=list(handles.values()), fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1),
                    title="setting (numbers: slice spacing, voxels)", title_fontsize=8)
    save(fig, args.out)


KINDS = {
    "memory": plot_memory,
    "compress-time": plot_compress_time,
    "compress-psnr": plot_compress_psnr,
    "render": plot_render,
    "prepare": plot_prepare,
    "tradeoff-time": lambda a: plot_tradeoff(a, "frame_ms", "pareto_time", "frame time (ms, median; log scale)",
                                             "Image error against frame time"),
    "tradeoff-memory": lambda a: plot_tradeoff(a, "device_bytes", "pareto_memory",
                                               "device memory (MiB, textures + render target; log scale)",
                                               "Image error against device memory"),
}


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("kind", choices=KINDS)
    p.add_argument("csv")
    p.add_argument("out")
    p.add_argument("--machine", help="machine and device the data was measured on (default: the CSV's '#' line)")
    p.add_argument("--title")
    p.add_argument("--budget", type=float, help="memory: budget line, in bytes")
    p.add_argument("--baseline", action="append", help="memory: an encoding voltex does not render with")
    p.add_argument("--volume-name", action="append", help="memory: the name of volume 0, 1, ... in turn")
    args = p.parse_args()
    try:
        KINDS[args.kind](args)
    except SystemExit:
        raise
    except Exception as e:  # anything unforeseen still ends as one line
        fail(f"{args.out}: {type(e).__name__}: {e}")


if __name__ == "__main__":
    main()
