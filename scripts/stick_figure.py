"""Stick-figure drawing of a sim trace (CSV written by sim::TraceWriter).

Columns used: t, hip_x, hip_y, pitch, knee{0,1}_x/_y, foot{0,1}_x/_y, contact{0,1},
illegal. Leg 0 is drawn blue, leg 1 red; a filled foot touches the ground.
The view follows the hip, so long walks stay readable.
"""

import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import animation  # noqa: E402

MAIN_BODY_DRAWN_HEIGHT = 0.28  # m above the hip, drawing only
FOOT_RADIUS = 0.0282  # m, DESIGN.md's foot radius
VIEW_HALF_WIDTH = 0.45  # m either side of the hip
LEG_COLORS = ((0, "tab:blue"), (1, "tab:red"))


def read_trace(path):
    """Returns the trace's rows as dicts of floats."""
    with open(path, newline="") as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    if not rows:
        sys.exit(f"stick_figure: {path} has no rows")
    return rows


def draw_robot(ax, r, alpha=1.0, body_width=4.0, leg_width=2.5):
    """Draws one frame; returns the artists so an animation can remove them."""
    hx, hy, th = r["hip_x"], r["hip_y"], r["pitch"]
    top = (hx - MAIN_BODY_DRAWN_HEIGHT * math.sin(th), hy + MAIN_BODY_DRAWN_HEIGHT * math.cos(th))
    artists = ax.plot([hx, top[0]], [hy, top[1]], color="k", lw=body_width, alpha=alpha)
    for leg, color in LEG_COLORS:
        kx, ky = r[f"knee{leg}_x"], r[f"knee{leg}_y"]
        fx, fy = r[f"foot{leg}_x"], r[f"foot{leg}_y"]
        artists += ax.plot([hx, kx, fx], [hy, ky, fy], color=color, lw=leg_width, alpha=alpha)
        foot = plt.Circle((fx, fy), FOOT_RADIUS, color=color, fill=r[f"contact{leg}"] > 0.5,
                          alpha=alpha)
        ax.add_patch(foot)
        artists.append(foot)
    return artists


def frame_view(ax, center_x):
    """Ground line and a fixed-size window centred on center_x, metres on both axes."""
    ax.set_xlim(center_x - VIEW_HALF_WIDTH, center_x + VIEW_HALF_WIDTH)
    ax.set_ylim(-0.05, 0.75)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")


def draw_ground(ax, lo, hi):
    ax.axhline(0.0, color="0.4", lw=1)
    # Ticks on the ground every 0.1 m make forward motion visible in a moving view.
    for x in [0.1 * i for i in range(math.floor(lo * 10), math.ceil(hi * 10) + 1)]:
        ax.plot([x, x], [0.0, -0.02], color="0.5", lw=0.8)


def draw_strip(rows, path, title, snapshots=8):
    """Evenly spaced snapshots side by side, each centred on its hip."""
    n = max(1, min(snapshots, len(rows)))
    picks = [rows[round(i * (len(rows) - 1) / max(1, n - 1))] for i in range(n)]
    fig, axes = plt.subplots(1, n, figsize=(1.9 * n, 3.0), sharey=True, squeeze=False)
    lo = min(r["hip_x"] for r in rows) - 1.0
    hi = max(r["hip_x"] for r in rows) + 1.0
    for ax, r in zip(axes[0], picks):
        draw_ground(ax, lo, hi)
        frame_view(ax, r["hip_x"])
        draw_robot(ax, r)
        ax.set_title(f"t = {r['t']:.2f} s" + ("  FALL" if r.get("illegal", 0) > 0.5 else ""),
                     fontsize=9)
    axes[0][0].set_ylabel("y [m]")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def draw_gif(rows, path, title, fps=20, max_frames=200):
    """Animation at real time (decimated to at most max_frames), the view following the hip."""
    dt = rows[1]["t"] - rows[0]["t"] if len(rows) > 1 else 1.0
    stride = max(1, round(1.0 / (fps * dt))) if dt > 0 else 1
    frames = rows[::stride]
    if len(frames) > max_frames:
        frames = frames[:: math.ceil(len(frames) / max_frames)]
    fig, ax = plt.subplots(figsize=(4.8, 4.0))
    lo = min(r["hip_x"] for r in rows) - 1.0
    hi = max(r["hip_x"] for r in rows) + 1.0
    draw_ground(ax, lo, hi)
    ax.set_ylabel("y [m]")
    fig.suptitle(title, fontsize=9)
    label = ax.set_title("")
    drawn = []

    def update(r):
        for a in drawn:
            a.remove()
        drawn.clear()
        frame_view(ax, r["hip_x"])
        drawn.extend(draw_robot(ax, r))
        label.set_text(f"t = {r['t']:.2f} s")
        return drawn

    anim = animation.FuncAnimation(fig, update, frames=frames, interval=1000 / fps)
    anim.save(path, writer=animation.PillowWriter(fps=fps))
    plt.close(fig)
