"""The whole workflow in one script: make a world, save it, label it, train a ranking network on
it, plan with that network, and write the plan's pictures and 3D view.

    python python/examples/workflow.py OUT_DIR [--quick]

Writes OUT_DIR/world, OUT_DIR/labels, OUT_DIR/model and OUT_DIR/plan (open plan/plan.html in a
browser). The `small` preset takes about a minute on two cores; --quick trains one epoch on one
view. Every step resumes: run it again after Ctrl-C and it goes on where it stopped.
"""

import pathlib
import sys

import mpao

args = [a for a in sys.argv[1:] if a != "--quick"]
if len(args) != 1:
    sys.exit(__doc__)
out = pathlib.Path(args[0])
quick = "--quick" in sys.argv

world = mpao.World.generate("small", seed=0)
world.save(out / "world")
print(f"world: {len(world.objects)} objects in {out / 'world'}")


def show(event):
    """Prints labelling and training progress on one line."""
    if event["event"] == "labelled":
        print(f"\r  labelled {event['object']}", end="", flush=True)
    elif event["event"] == "epoch":
        print(f"\n  epoch {event['epoch']}: validation AP {event['val_average_precision']:.3f}", end="", flush=True)


done = mpao.label(out / "world", out / "labels", progress=show)
print(f"\nlabels: {done['labelled']} objects labelled now, {done['in_shard']} in all")
metrics = mpao.train(
    out / "labels",
    out / "model",
    epochs=1 if quick else 6,
    views=1 if quick else 2,
    progress=show,
)
print(f"\nmodel: {len(metrics)} epochs in {out / 'model'}")

model = mpao.Model.load(out / "model")
test = [o for o in world.objects if o["split"] == "test"] or list(world.objects)
for obj in test:
    result = model.plan(world, obj["id"], out=out / "plan")
    if result["found"]:
        break
print(
    f"{obj['id']} ({obj['category']}): plan found {result['found']} after {result['tries']} tries; "
    f"pictures and 3D view in {out / 'plan'}"
)
