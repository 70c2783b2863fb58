#!/usr/bin/python3
"""Draws docs/detect-frame.png: Dome's (GPD's) hand frame convention.

usage: /usr/bin/python3 tools/draw_frame_convention.py [OUT.png]
Top view of the hand in its approach-binormal plane (the axis points out of
the page), with the default hand geometry.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.patches as patches
import matplotlib.pyplot as plt

fw, outer, depth = 0.01, 0.12, 0.06  # finger width, outer diameter, hand depth
aperture = outer - 2 * fw
bottom, top, center = -0.045, 0.015, 0.012  # closing region along approach, lateral centre

fig, ax = plt.subplots(figsize=(7.2, 5.2), dpi=110)
grey = "#5b6770"
# Fingers and base in the (approach = x, binormal = y) plane, drawn with
# approach pointing right.
ax.add_patch(patches.Rectangle((bottom, center - aperture / 2 - fw), depth, fw, color=grey))
ax.add_patch(patches.Rectangle((bottom, center + aperture / 2), depth, fw, color=grey))
ax.add_patch(patches.Rectangle((bottom - 0.012, center - outer / 2), 0.012, outer, color=grey))
ax.add_patch(patches.Rectangle((bottom - 0.045, center - 0.006), 0.033, 0.012, color=grey))
# Closing region.
ax.add_patch(patches.Rectangle((bottom, center - aperture / 2), top - bottom, aperture, fill=False,
                               ls="--", color="#2a9d8f", lw=1.5))
ax.text(top - 0.002, center - aperture / 2 + 0.004, "closing region", color="#2a9d8f", ha="right", fontsize=9)
# Object between the fingers.
ax.add_patch(patches.Ellipse((0.012, 0.012), 0.05, 0.06, color="#e9c46a", alpha=0.6))
ax.text(0.012, 0.03, "object", ha="center", fontsize=9)


def arrow(x, y, dx, dy, text, colour):
    ax.annotate("", xy=(x + dx, y + dy), xytext=(x, y), arrowprops=dict(arrowstyle="->", lw=2, color=colour))
    ax.text(x + dx * 1.08, y + dy * 1.08, text, color=colour, fontsize=10, ha="center", va="center")


arrow(bottom, center, 0.085, 0, "", "#d62828")
ax.text(bottom + 0.1, center, "approach (x)", color="#d62828", fontsize=10, va="center")
arrow(bottom, center, 0, 0.035, "", "#2b7a0b")
ax.text(bottom + 0.003, center + 0.04, "binormal (y), closing direction", color="#2b7a0b", fontsize=10)
ax.plot([bottom], [center], "o", color="#1d3557", ms=8, mfc="white", mew=2)
ax.text(bottom - 0.05, center + 0.012, "axis (z) = approach x binormal,\nout of the page", fontsize=8,
        ha="center", color="#1d3557")
ax.plot([bottom], [center], "o", color="k", ms=4)
ax.annotate("position: hand base centre\n= R (bottom, center, 0) + sample", xy=(bottom, center),
            xytext=(-0.135, -0.06), fontsize=9, arrowprops=dict(arrowstyle="->", color="k"))
mid = ((bottom + top) / 2, center)
ax.plot(*mid, "s", color="#2a9d8f", ms=6)
ax.annotate("center: closing-region centre", xy=mid, xytext=(-0.02, -0.072), fontsize=9,
            arrowprops=dict(arrowstyle="->", color="#2a9d8f"))
ax.plot([0], [0], "*", color="#e76f51", ms=12)
ax.annotate("sample (hand-frame origin)", xy=(0, 0), xytext=(0.03, -0.035), fontsize=9,
            arrowprops=dict(arrowstyle="->", color="#e76f51"))
# Dimension marks.
ax.annotate("", xy=(bottom, 0.09), xytext=(top, 0.09), arrowprops=dict(arrowstyle="<->", color=grey))
ax.text((bottom + top) / 2, 0.094, "hand_depth: bottom (base) .. top (fingertips)", ha="center", fontsize=8, color=grey)
ax.annotate("", xy=(0.03, center - aperture / 2), xytext=(0.03, center + aperture / 2),
            arrowprops=dict(arrowstyle="<->", color=grey))
ax.text(0.032, center + 0.025, "aperture\n= outer diameter\n- 2 finger widths", fontsize=8, color=grey, va="center")
ax.set_xlim(-0.14, 0.1)
ax.set_ylim(-0.08, 0.1)
ax.set_aspect("equal")
ax.axis("off")
ax.set_title("Dome / GPD hand frame: rotation columns = approach, binormal, axis\n"
             "quaternion_wxyz is this rotation; width = extent of the points along the binormal", fontsize=10)
out = sys.argv[1] if len(sys.argv) > 1 else "docs/detect-frame.png"
fig.savefig(out, bbox_inches="tight")
print("wrote", out)
