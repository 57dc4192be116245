"""Plans a drawer pull with the shipped model and plots its ranking heat map (paper Fig. 7b).

    python python/examples/plan_drawer.py [OUT.png]

Needs matplotlib (`pip install matplotlib`); without it, prints the plan only.
"""

import sys

import numpy as np

import mpao

world = mpao.World.generate("paper", seed=0)
model = mpao.Model.load()
# The first test drawer the query opens (most are: 88 % within 10 tries).
for drawer in (o for o in world.objects if o["split"] == "test" and o["type"] == "prismatic"):
    result = model.plan(world, drawer["id"])
    if result["found"]:
        break
print(
    f"{drawer['id']} ({drawer['category']}): plan found {result['found']} after {result['tries']} tries, "
    f"feasible in the full scene: {result['full_check_feasible']}, "
    f"{1000 * result['seconds']['total']:.1f} ms, trajectory {result['trajectory'].shape}"
)

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    sys.exit(0)

scores = result["scores"]                       # (40, 11, 16): arm × height, grid rows, columns
best = (1 / (1 + np.exp(-scores))).max(axis=0)  # per base cell, the best arm and height
fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
a.imshow(result["view_images"]["rgb"])
a.set_title(f"view of {drawer['id']}")
a.axis("off")
im = b.imshow(best, cmap="viridis", origin="lower")
b.set_title("best arm and height per base cell")
b.set_xlabel("column (across the handle)")
b.set_ylabel("row (away from the handle)")
fig.colorbar(im, ax=b, label="predicted success")
out = sys.argv[1] if len(sys.argv) > 1 else "plan_drawer.png"
fig.tight_layout()
fig.savefig(out, dpi=120)
print(f"wrote {out}")
