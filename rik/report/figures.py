"""Figures of the book: each function draws one of the paper's figures from rik results.

matplotlib is imported here only, so the numerical library does not depend on it.
"""
from __future__ import annotations

import hashlib
import itertools
import re

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np

METHOD_LABELS = {"pinv": "pseudo-inverse", "scheme1": "Scheme 1", "scheme2": "Scheme 2",
                 "optimal": "optimal loop", "rmp": "repetitive-motion tracker"}
PANEL = "abcdefgh"
# a colour (Okabe & Ito's, told apart also with a colour-vision deficiency) and a line style
# per joint: joints whose angles cross or run together (the PUMA's wrist) stay distinct
JOINT_STYLES = [("#0072B2", "-"), ("#E69F00", "--"), ("#009E73", "-."), ("#D55E00", "-"),
                ("#CC79A7", (0, (5, 1.5))), ("#000000", (0, (1, 1.2))), ("#56B4E9", "-."),
                ("#8C6D1F", (0, (5, 1.5)))]


def _ordinal(n: int) -> str:
    """'2nd', '3rd', '9th', '11th', '21st' (a legend's "every 9th j").

    >>> [_ordinal(n) for n in (1, 2, 3, 4, 11, 12, 13, 21, 22, 101)]
    ['1st', '2nd', '3rd', '4th', '11th', '12th', '13th', '21st', '22nd', '101st']
    """
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"{n}{suffix}"


def use_book_style():
    """Sizes and colours shared by every figure of the book (deterministic PNG output)."""
    mpl.rcParams.update({
        "figure.dpi": 100, "savefig.dpi": 100, "font.size": 9, "axes.titlesize": 10,
        "axes.labelsize": 9, "legend.fontsize": 8, "axes.grid": True, "grid.alpha": 0.3,
        "figure.constrained_layout.use": True, "animation.embed_limit": 40.0,
    })


def label(loop) -> str:
    return METHOD_LABELS.get(loop.method, loop.method)


def joint_trajectories(loops, title=None, height=3.0):
    """Figs. 6, 7, 9, 10: the joint angles q_j(s) in degrees, one panel per method.

    A hollow marker at s = 1 shows q(1); on an open loop it differs from q(0).
    """
    fig, axes = plt.subplots(1, len(loops), figsize=(3.1 * len(loops), height), sharey=True,
                             squeeze=False)
    for ax, tag, loop in zip(axes[0], PANEL, loops):
        for j in range(loop.q.shape[1]):
            color, style = JOINT_STYLES[j % len(JOINT_STYLES)]
            ax.plot(loop.s, loop.q_deg[:, j], color=color, ls=style, lw=1.5,
                    label=f"$q_{j + 1}$")
            ax.plot([1.0], [loop.q_deg[-1, j]], "o", mfc="white", color=color, ms=4)
        ax.set_title(f"{tag}) {label(loop)}")
        ax.set_xlabel("s")
        ax.set_xlim(0, 1)
    axes[0, 0].set_ylabel("joint angle [°]")
    axes[0, -1].legend(loc="center left", bbox_to_anchor=(1.02, 0.5), frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def draw_planar_arm(ax, robot, q, color="C0", alpha=1.0, lw=2.0, joints=True):
    """The pendulum at configuration q, in the plane (any robot with ``link_points(q)``: the
    joints' and the tip's positions, which the robot interface does not require)."""
    if not callable(getattr(robot, "link_points", None)):
        raise TypeError(f"drawing an arm needs its links: {getattr(robot, 'name', robot)!r} has "
                        "no link_points(q) (the positions of its joints and tip)")
    pts = robot.link_points(q)[:, :2]
    ax.plot(pts[:, 0], pts[:, 1], "-", color=color, lw=lw, alpha=alpha, solid_capstyle="round")
    if joints:
        ax.plot(pts[:-1, 0], pts[:-1, 1], "o", color=color, ms=4, alpha=alpha)
    return pts


def pendulum_structure(robot, q):
    """Fig. 3: the 3-DOF planar pendulum drawn at q, with its joint angles and links."""
    fig, ax = plt.subplots(figsize=(4.6, 4.2))
    pts = draw_planar_arm(ax, robot, q, color="k", lw=2.5)
    ax.plot(*pts[-1], "s", color="C3", ms=6, label="end-effector (x, y)")
    heading = np.cumsum(q)
    prev = np.concatenate([[0.0], heading[:-1]])
    for j in range(3):
        r = 0.28
        arc = np.linspace(prev[j], heading[j], 30)
        ax.plot(pts[j, 0] + r * np.cos(arc), pts[j, 1] + r * np.sin(arc), color="C0", lw=1)
        ax.plot(pts[j, 0] + np.array([0, 0.45 * np.cos(prev[j])]),
                pts[j, 1] + np.array([0, 0.45 * np.sin(prev[j])]), ":", color="0.5", lw=1)
        mid = 0.5 * (prev[j] + heading[j])
        ax.annotate(f"$q_{j + 1}$", pts[j, :2] + 0.42 * np.array([np.cos(mid), np.sin(mid)]),
                    color="C0", ha="center", va="center")
        centre = 0.5 * (pts[j] + pts[j + 1])
        normal = np.array([-np.sin(heading[j]), np.cos(heading[j])])
        ax.annotate(f"$a_{j + 1}$", centre[:2] + 0.15 * normal, ha="center", va="center")
    ax.plot([-0.15, 0.15], [0, 0], color="k", lw=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(loc="lower right")
    return fig


def puma_structure(robot, q):
    """Fig. 4: the PUMA's positional structure at q in 3-D (links of eq. 19, metres)."""
    fig = plt.figure(figsize=(5.2, 4.6))
    ax = fig.add_subplot(projection="3d")
    pts = robot.link_points(q)
    names = ["base (joints 1, 2)", "shoulder offset $d_2$", "elbow (joint 3)",
             "wrist (joints 4, 5)", "tool point"]
    ax.plot(pts[:, 0], pts[:, 1], pts[:, 2], "-", color="k", lw=2.5)
    for p, name, c in zip(pts, names, plt.cm.tab10.colors):
        ax.scatter(*p, color=c, s=30, label=name, depthshade=False)
    ax.plot([0, 0], [0, 0], [-0.25, 0], color="0.4", lw=5)  # the column of the base
    _equal_3d(ax, np.vstack([pts, [[0, 0, -0.25]]]))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left", fontsize=7)
    return fig


def _equal_3d(ax, pts, pad=0.05):
    lo, hi = pts.min(0), pts.max(0)
    centre, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max() + pad
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)


def paths_figure(paths, n=400):
    """Fig. 5: the closed paths in 3-D, with x(0) and the direction of travel marked."""
    fig = plt.figure(figsize=(3.3 * len(paths), 3.3))
    s = np.linspace(0, 1, n)
    for k, path in enumerate(paths):
        ax = fig.add_subplot(1, len(paths), k + 1, projection="3d")
        x = path(s)
        ax.plot(x[:, 0], x[:, 1], x[:, 2], color="C0")
        ax.scatter(*x[0], color="C3", s=25, depthshade=False, label="x(0) = x(1)")
        ax.quiver(*x[0], *(x[8] - x[0]) * 3, color="C3", arrow_length_ratio=0.4)
        ax.set_title(f"{PANEL[k]}) {path.name.replace('path', 'Path ')}")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
        ax.legend(loc="upper left")
    return fig


def stroboscopic(robot, loops, path=None, frames=20, titles=None):
    """Fig. 8: postures of the pendulum along the path, every 1/frames of s, per method."""
    fig, axes = plt.subplots(1, len(loops), figsize=(3.1 * len(loops), 3.3), sharex=True,
                             sharey=True, squeeze=False)
    for ax, tag, loop in zip(axes[0], PANEL, loops):
        pick = np.unique(np.searchsorted(loop.s, np.linspace(0, 1, frames + 1)).clip(0, len(loop.s) - 1))
        shades = plt.cm.viridis(np.linspace(0, 0.9, len(pick)))
        for i, c in zip(pick, shades):
            draw_planar_arm(ax, robot, loop.q[i], color=c, alpha=0.8, lw=1.2, joints=False)
        if path is not None:
            xs = path(np.linspace(0, 1, 300))
            ax.plot(xs[:, 0], xs[:, 1], "k--", lw=0.8)
        draw_planar_arm(ax, robot, loop.q[0], color="C3", lw=1.8)
        draw_planar_arm(ax, robot, loop.q[-1], color="k", lw=1.0)
        ax.set_title(f"{tag}) {label(loop) if titles is None else titles[PANEL.index(tag)]}")
        ax.set_aspect("equal")
        ax.set_xlabel("x")
    axes[0, 0].set_ylabel("y")
    return fig


def animation_html(robot, loops, path=None, frames=60, interval=80):
    """The stroboscopic view as a JavaScript animation (HTML), one panel per method."""
    from matplotlib.animation import FuncAnimation

    fig, axes = plt.subplots(1, len(loops), figsize=(2.6 * len(loops), 2.4), sharex=True,
                             sharey=True, squeeze=False, dpi=64)
    lines, traces = [], []
    pts = np.concatenate([robot.link_points(loop.q)[..., :2].reshape(-1, 2) for loop in loops])
    lo, hi = pts.min(0) - 0.15, pts.max(0) + 0.15
    for ax, tag, loop in zip(axes[0], PANEL, loops):
        if path is not None:
            xs = path(np.linspace(0, 1, 300))
            ax.plot(xs[:, 0], xs[:, 1], "k--", lw=0.8)
        draw_planar_arm(ax, robot, loop.q[0], color="C3", alpha=0.35, lw=1.2)
        lines.append(ax.plot([], [], "o-", color="C0", lw=2, ms=3)[0])
        traces.append(ax.plot([], [], "-", color="C1", lw=1)[0])
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.set_title(f"{tag}) {label(loop)}")
    s_frames = np.linspace(0, 1, frames)

    def update(k):
        for line, trace, loop in zip(lines, traces, loops):
            i = min(np.searchsorted(loop.s, s_frames[k]), len(loop.s) - 1)
            pts = robot.link_points(loop.q[i])[:, :2]
            line.set_data(pts[:, 0], pts[:, 1])
            tip = loop.x[: i + 1]
            trace.set_data(tip[:, 0], tip[:, 1])
        return lines + traces

    fig.canvas.draw()  # lay the figure out once; re-running the layout engine per frame is slow
    fig.set_layout_engine("none")
    anim = FuncAnimation(fig, update, frames=frames, interval=interval, blit=True)
    html = anim.to_jshtml(default_mode="loop")
    plt.close(fig)
    return _offline_and_stable(html)


_ANIMATIONS = itertools.count()

# The animation buttons' icons as small drawings of their own (16 x 16, in the text's colour
# and size): matplotlib's HTML takes them from Font Awesome on a CDN, which an offline reader
# has not got, in the book or in Jupyter. Each is polygons (x,y pairs) and bars (x, width).
_BAR = "<rect x='{}' y='2' width='{}' height='12'/>"
_ICON_SHAPES = {
    "fa-minus": ([], [], "<rect x='2' y='7' width='12' height='2'/>"),
    "fa-plus": ([], [], "<rect x='2' y='7' width='12' height='2'/>"
                        "<rect x='7' y='2' width='2' height='12'/>"),
    "fa-fast-backward": (["15,2 9,8 15,14", "9,2 3,8 9,14"], [(1, 2)], ""),
    "fa-step-backward": (["14,2 5,8 14,14"], [(2, 3)], ""),
    "fa-play fa-flip-horizontal": (["12,2 3,8 12,14"], [], ""),
    "fa-pause": ([], [(3, 4), (9, 4)], ""),
    "fa-play": (["4,2 13,8 4,14"], [], ""),
    "fa-step-forward": (["2,2 11,8 2,14"], [(11, 3)], ""),
    "fa-fast-forward": (["1,2 7,8 1,14", "7,2 13,8 7,14"], [(13, 2)], ""),
}


def _icon_svg(polygons, bars, extra) -> str:
    body = "".join(f"<polygon points='{p}'/>" for p in polygons)
    body += "".join(_BAR.format(x, w) for x, w in bars) + extra
    return ("<svg viewBox='0 0 16 16' width='1em' height='1em' fill='currentColor' "
            f"aria-hidden='true' style='vertical-align: -0.125em'>{body}</svg>")


_ICONS = {name: _icon_svg(*shape) for name, shape in _ICON_SHAPES.items()}


def _offline_and_stable(html: str) -> str:
    """Matplotlib's animation HTML without its stylesheet from a CDN (the book is read
    offline), its buttons' Font Awesome icons drawn inline instead (:data:`_ICONS`, so that
    they show wherever the HTML is read: the book, Jupyter, a saved page; an icon not in
    the table is left to a Font Awesome the page may have), and its random element ids
    (uuid4) replaced by a digest of the animation itself, so that two builds write the same
    page."""
    html = re.sub(r"<link\s[^>]*font-awesome[^>]*>\s*", "", html)
    html = re.sub(r'<i class="fa ([^"]+)"></i>',
                  lambda m: _ICONS.get(m.group(1), m.group(0)), html)
    ids = set(re.findall(r"_anim_img([0-9a-f]{32})", html))
    for old in ids:  # the process's count of animations too: two alike differ on one page
        seed = f"{next(_ANIMATIONS)}:{html.replace(old, '')}"
        new = hashlib.sha1(seed.encode()).hexdigest()[:32]
        html = html.replace(old, new)
    return html


def node_phases(loops, path, max_labels=10):
    """Figs. 1a/1b: node points on the path, each marked by the phase that added it.

    Each phase has a colour and a marker of its own (phase 0 is x(0) = k(q(0)), drawn once
    although it is both the first and the last node), named in one legend below the panels:
    numbers written beside the nodes ran into each other where nodes are close. With more
    than ``max_labels`` phases the markers are left alike and a discrete colour bar names
    the phases instead.
    """
    fig, axes = plt.subplots(1, len(loops), figsize=(3.6 * len(loops), 3.6), squeeze=False)
    xs = path(np.linspace(0, 1, 400))
    top = max(max(int(loop.phase.max()) for loop in loops), 1)
    colors = plt.cm.plasma(np.linspace(0, 0.85, top + 1))
    few = top < max_labels
    markers = ["*"] + list(itertools.islice(itertools.cycle("osD^vp<>h"), top))
    words = dict.fromkeys("phase" if loop.method == "scheme1" else "level" for loop in loops)
    shown = {}
    for ax, tag, loop in zip(axes[0], PANEL, loops):
        ax.plot(xs[:, 0], xs[:, 1], color="0.75", lw=1, zorder=1)
        pts, phase = path(loop.s)[:-1], np.asarray(loop.phase[:-1])  # s = 1 is x(0) again
        for ph in np.unique(phase):
            at = pts[phase == ph]
            mark = markers[ph] if few else ("*" if ph == 0 else "o")
            name = "0: x(0) = k(q(0))" if ph == 0 else str(ph)
            shown[ph] = ax.scatter(at[:, 0], at[:, 1], color=colors[ph], marker=mark,
                                   s=70 if ph == 0 else 26, edgecolors="k",
                                   linewidths=0.4, zorder=3 + (ph == 0), label=name)
        ax.set_title(f"{tag}) {label(loop)}: {loop.n_points} points")
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
    title = " / ".join(words)
    if few:
        order = sorted(shown)
        # about four entries to a panel's width in a row, more rows where they do not fit
        fig.legend([shown[ph] for ph in order], [shown[ph].get_label() for ph in order],
                   loc="outside lower center", ncol=min(len(order), 4 * len(loops)),
                   title=title, frameon=False,
                   handletextpad=0.2, columnspacing=1.2)
    else:
        cmap = mpl.colors.ListedColormap(colors)
        norm = mpl.colors.BoundaryNorm(np.arange(-0.5, top + 1), cmap.N)
        bar = fig.colorbar(mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes[0].tolist(),
                           shrink=0.8, label=title)
        bar.set_ticks(range(top + 1))
    return fig


def newton_evolution(robot, iterates, goal, path=None, postures=6, compare=None, dots=30,
                     run_label="with null-space optimisation",
                     compare_label="plain Newton ($\\xi_2 = 0$)"):
    """Fig. 2: a Newton run from its start to its node point.

    Left: the task-space trace k(q_j) of the iterates, as dots (about ``dots`` of them, every
    so many iterates, as the legend says: all of them would merge into a line), under a few
    postures of the arm. Right: the joint angles of the iterates against the iteration
    number, and dashed those of ``compare`` (another run's iterates), if given; the legend
    names the two runs ``run_label`` and ``compare_label``.
    """
    iterates = np.asarray(iterates)
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(8.2, 3.5), gridspec_kw={"width_ratios": [1, 1.2]})
    if path is not None:
        xs = path(np.linspace(0, 1, 300))
        ax.plot(xs[:, 0], xs[:, 1], "k--", lw=0.8, label="path")
    tip = robot.fk(iterates)
    every = max(1, -(-(len(iterates) - 1) // max(int(dots), 1)))
    trace = tip[::every]
    # the trace first, under the arm: a posture's link that lies along the trace stays seen
    ax.plot(trace[:, 0], trace[:, 1], "o", ls="none", color="C1", ms=3.5, mec="none",
            label="$k(q_j)$" + ("" if every == 1 else f", every {_ordinal(every)} $j$"))
    pick = np.linspace(0, len(iterates) - 1, postures).round().astype(int)
    shades = plt.cm.viridis(np.linspace(0, 0.9, len(pick)))
    for i, c in zip(pick, shades):
        draw_planar_arm(ax, robot, iterates[i], color=c, lw=1.3, alpha=0.9)
    ax.plot(*goal, "*", color="C3", ms=11, label="node point $x(s_m)$", zorder=4)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.legend(loc="upper left", fontsize=7)  # the arm's base is at the lower left
    ax.set_title("a) task space")
    deg = np.rad2deg(iterates)
    for j in range(deg.shape[1]):
        bx.plot(deg[:, j], color=f"C{j}", label=f"$q_{j + 1}$")
        if compare is not None:
            bx.plot(np.rad2deg(compare)[:, j], "--", color=f"C{j}", lw=1)
    if compare is not None:  # which line is which run, in the legend and not only the caption
        bx.plot([], [], "-", color="0.3", label=run_label)
        bx.plot([], [], "--", color="0.3", lw=1, label=compare_label)
    bx.set_xlabel("iteration j")
    bx.set_ylabel("joint angle [°]")
    bx.legend(fontsize=7)
    bx.set_title("b) configuration $q_j$")
    return fig


def start_and_end(robot, loops, path=None):
    """The arm at s = 0 and at s = 1 for each loop: the same tool point, the same posture?"""
    fig, axes = plt.subplots(1, len(loops), figsize=(3.3 * len(loops), 3.4), sharex=True,
                             sharey=True, squeeze=False, layout="constrained")
    for ax, tag, loop in zip(axes[0], PANEL, loops):
        if path is not None:
            xs = path(np.linspace(0, 1, 300))
            ax.plot(xs[:, 0], xs[:, 1], "k--", lw=0.8, label="path")
        draw_planar_arm(ax, robot, loop.q[0], color="C3", lw=3.5, alpha=0.6)
        draw_planar_arm(ax, robot, loop.q[-1], color="k", lw=1.2)
        ax.plot([], [], color="C3", lw=3.5, alpha=0.6, label="q(0)")
        ax.plot([], [], color="k", lw=1.2, label="q(1)")
        ax.set_title(f"{tag}) {label(loop)}: gap {loop.closure_deg:.2f}°")
        ax.set_aspect("equal")
        ax.set_xlabel("x")
    axes[0, 0].set_ylabel("y")
    # one legend below the panels: inside, it would cover the arm's base or the path
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside lower center", ncol=3,
               frameon=False)
    return fig


def midpoint_error_by_phase(loops, robot, path):
    """d of eq. (12) of the loop made of the nodes of phases 0..p, against its node count."""
    from .tables import d_by_phase

    fig, ax = plt.subplots(figsize=(5.0, 3.2))
    for loop in loops:
        counts, ds = d_by_phase(loop, robot, path)
        ax.loglog(counts, ds, "o-", ms=3, label=label(loop))
    ref = np.array([8.0, 256.0])
    ax.loglog(ref, 0.5 * (ref / 8.0) ** -2, ":", color="0.4", label="slope −2")
    ax.set_xlabel("number of node points")
    ax.set_ylabel("d, eq. (12)")
    ax.legend()
    return fig


def drift_figure(records, gain=None, linthresh=0.1):
    """Gap to q(0) after each cycle, per method (records of rik.beyond.drift.repeat_path).

    The gaps span 0 (a closed loop) to half a turn, so the axis is symmetric-logarithmic:
    linear up to ``linthresh`` degrees, logarithmic above, where a small gap (the
    repetitive-motion tracker's) is told from 0 as well as a large one from the others.
    Methods with the same gaps (the closed loops, all at 0) each have a marker of their own,
    drawn a little beside the cycle they belong to. ``gain``, if given, is the tracker's
    gain κ, named in its legend entry.
    """
    fig, ax = plt.subplots(figsize=(5.6, 3.6))
    methods = list(dict.fromkeys(r["method"] for r in records))
    markers, dodge = "os^Dv<>ph", 0.6 / max(len(methods) - 1, 1)
    for k, m in enumerate(methods):
        rows = [r for r in records if r["method"] == m]
        name = METHOD_LABELS.get(m, m)
        if m == "rmp" and gain is not None:
            name += f" (κ = {gain:g})"
        shift = (k - (len(methods) - 1) / 2) * dodge
        ax.plot([r["cycle"] + shift for r in rows], [r["gap_deg"] for r in rows],
                marker=markers[k % len(markers)], ms=4, lw=1.2, color=f"C{k}", label=name)
    ax.set_yscale("symlog", linthresh=linthresh, linscale=0.8)
    ax.set_ylim(bottom=-0.4 * linthresh)  # 0 above the frame, its markers whole
    ax.set_xlabel("cycle")
    ax.set_ylabel("gap ‖q − q(0)‖ after the cycle [°]")
    # below the axes: inside, it would cover the tracker's points or the large gaps
    fig.legend(*ax.get_legend_handles_labels(), fontsize=7, loc="outside lower center",
               ncol=3, frameon=False)
    return fig


def manifold_scan(curves, labels, marks):
    """Loop length against the position of q(0) on its self-motion manifold, one line per path."""
    fig, ax = plt.subplots(figsize=(6.0, 3.2))
    for k, (lengths, name, mark) in enumerate(zip(curves, labels, marks)):
        t = np.linspace(0, 1, len(lengths), endpoint=False)
        ax.plot(t, lengths, "-", color=f"C{k}", label=name)
        ax.plot(t[mark], lengths[mark], "*", color=f"C{k}", ms=11, mec="k")
    ax.set_xlabel("position of q(0) along the self-motion manifold of x(0) (fraction of a turn)")
    ax.set_ylabel("optimal loop length [°]")
    ax.legend()
    return fig


def obstacle_figure(robot, loops, disc, path, frames=24, titles=None):
    """Stroboscopic views of loops beside a disc obstacle (drawn in grey)."""
    fig = stroboscopic(robot, loops, path, frames, titles)
    for ax in fig.axes:
        ax.add_patch(plt.Circle(disc.center, disc.radius, color="0.3", alpha=0.6, zorder=5))
    return fig


def placement_map(df, marker=None, label=None):
    """Heat map of the optimal loop length over path centres; grey where there is no loop."""
    xs, ys = np.sort(df["x"].unique()), np.sort(df["y"].unique())
    grid = df.pivot(index="y", columns="x", values="length_deg").reindex(index=ys, columns=xs)
    fig, ax = plt.subplots(figsize=(5.4, 4.4))
    ax.set_facecolor("0.85")
    step = (xs[1] - xs[0]) / 2 if len(xs) > 1 else 0.5
    step_y = (ys[1] - ys[0]) / 2 if len(ys) > 1 else step  # rows may be spaced otherwise
    im = ax.imshow(grid.to_numpy(), origin="lower", cmap="viridis",
                   extent=(xs[0] - step, xs[-1] + step, ys[0] - step_y, ys[-1] + step_y))
    fig.colorbar(im, ax=ax, label="optimal loop length [°]")
    missing = df[df["status"] != "ok"]
    for status, mk in (("out of reach", "x"), ("no loop found", "+")):
        part = missing[missing["status"] == status]
        ax.plot(part["x"], part["y"], mk, color="0.4", ms=4, ls="none", label=status)
    if marker is not None:
        ax.plot(*marker, "*", color="C3", ms=14, mec="k", label=label)
    ax.plot(0, 0, "ks", ms=5, label="base of the arm")
    ax.set_xlabel("path centre $x_c$")
    ax.set_ylabel("path centre $y_c$")
    ax.legend(loc="upper left", fontsize=7, framealpha=0.9)
    return fig


def scaling_figure(records, exponents):
    """Time against the number of node points, log-log, per set-up and method (rik.bench
    scaling records), with each series' fitted growth exponent in the legend."""
    from .tables import setup_name
    robots = list(dict.fromkeys((r["robot"], r["path"]) for r in records))
    fig, axes = plt.subplots(1, len(robots), figsize=(3.6 * len(robots), 3.2), sharey=True,
                             squeeze=False)
    names = {**METHOD_LABELS, "ipopt": "IPOPT (solve call)"}
    for ax, (robot, path) in zip(axes[0], robots):
        methods = list(dict.fromkeys(r["method"] for r in records
                                     if (r["robot"], r["path"]) == (robot, path)))
        for k, m in enumerate(methods):
            rows = [r for r in records if (r["robot"], r["path"], r["method"]) == (robot, path, m)]
            n = [r["n_points"] for r in rows]
            preset = rows[0].get("variant")  # the preset its loop ran in, where recorded
            name = names.get(m, m) + (f" (preset '{preset}')" if preset else "")
            ax.loglog(n, [r["seconds"] for r in rows], "o-", ms=3, color=f"C{k}",
                      label=f"{name}: N^{exponents[(robot, path, m)]:.2f}")
        number = str(path).removeprefix("path")  # a paper path's records hold "path1"
        ax.set_title(setup_name((robot, int(number))) if number.isdigit() else f"{robot}, {path}")
        ax.set_xlabel("node points N")
        ax.legend(fontsize=7)
    axes[0][0].set_ylabel("time [s]")
    return fig


def reproduction_figure(checks, classes=None):
    """Each printed quantity's |difference| as a fraction of its tolerance, by class of result.

    ``checks`` is :func:`rik.report.verdicts.reproduction_checks`. The top panel holds the
    substantive checks, the bottom one those that hold by construction or only check the
    inputs; a point left of the dashed line is within its tolerance.
    """
    kinds = [("substantive", "substantive checks"),
             (("by construction", "input consistency"), "by construction / inputs")]
    classes = classes or list(dict.fromkeys(checks["class"]))
    fig, axes = plt.subplots(2, 1, figsize=(8.0, 4.6), sharex=True, layout="constrained",
                             gridspec_kw={"height_ratios": [4, 3]})
    rng = np.random.default_rng(0)
    for ax, (kind, title) in zip(axes, kinds):
        part = checks[checks["kind"].isin(np.atleast_1d(kind))]
        rows = [(c, k) for c in classes for k in dict.fromkeys(part["kind"])
                if ((part["class"] == c) & (part["kind"] == k)).any()]
        for y, (cls, k) in enumerate(rows):
            sub = part[(part["class"] == cls) & (part["kind"] == k)]
            ratio = _ratios(sub)
            ok = sub["verdict"].to_numpy() == "reproduced"
            jitter = rng.uniform(-0.18, 0.18, len(sub))
            ax.scatter(ratio[ok], y + jitter[ok], s=22, color="C0", alpha=0.8)
            ax.scatter(ratio[~ok], y + jitter[~ok], s=30, color="C3", marker="x")
        labels = [f"{c} ({int(((part['class'] == c) & (part['kind'] == k)).sum())})"
                  + ("" if k == "substantive" else f", {k}") for c, k in rows]
        ax.set_yticks(range(len(rows)), labels)
        ax.set_ylim(len(rows) - 0.5, -0.5)
        ax.axvline(1.0, color="k", ls="--", lw=1)
        ax.set_title(title, loc="left", fontsize=10)
        ax.grid(axis="x", alpha=0.3)
    axes[-1].set_xlabel("|ours − paper| / tolerance  (point counts: exact match = 0)")
    axes[-1].set_xlim(-0.03, max(1.2, float(np.nanmax(_ratios(checks))) * 1.1))
    return fig


def _ratios(checks):
    """|difference| / tolerance per check; 0 where the tolerance is 0 (exact checks)."""
    tol = checks["tolerance"].to_numpy(float)
    return np.where(tol > 0, np.abs(checks["difference"].to_numpy(float)) / np.where(
        tol > 0, tol, 1), 0.0)
