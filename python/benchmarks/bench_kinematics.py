"""FK, FK + Jacobian and IK from Python: per-call time, batched throughput, and pinocchio's Python
API beside them when `pin` is installed (same machine, same run). Prints medians; asserts nothing.

    python python/benchmarks/bench_kinematics.py
"""

import pathlib
import statistics
import time

import numpy as np

import mpao

URDF = pathlib.Path(__file__).resolve().parents[2] / "crates" / "mpao-robot" / "assets" / "panda.urdf"


def median_seconds(f, repeat=7, number=2000):
    runs = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            f()
        runs.append((time.perf_counter() - t) / number)
    return statistics.median(runs)


def main():
    robot = mpao.Robot.panda()
    rng = np.random.default_rng(0)
    q = rng.uniform(robot.lower_limits, robot.upper_limits)
    batch = rng.uniform(robot.lower_limits, robot.upper_limits, size=(100_000, 7))
    print(f"mpao fk, one call:              {1e6 * median_seconds(lambda: robot.fk(q)):.2f} µs")
    print(f"mpao fk + jacobian, one call:   {1e6 * median_seconds(lambda: robot.jacobian(q)):.2f} µs")
    t = min(median_seconds(lambda: robot.fk(batch), repeat=1, number=1) for _ in range(5))
    print(f"mpao fk, batch of 100 000:      {len(batch) / t / 1e6:.2f} M/s")
    t = min(median_seconds(lambda: robot.jacobian(batch), repeat=1, number=1) for _ in range(5))
    print(f"mpao fk + jacobian, batch:      {len(batch) / t / 1e6:.2f} M/s")
    targets = robot.fk(batch[:200])
    seeds = batch[:200] + 0.05
    times = []
    for target, seed in zip(targets, seeds):
        t = time.perf_counter()
        robot.ik(target, seed=seed)
        times.append(time.perf_counter() - t)
    print(f"mpao ik from a seed 0.05 rad away, median of 200: {1e6 * statistics.median(times):.2f} µs")
    try:
        import pinocchio as pin
    except ImportError:
        print("pinocchio (`pip install pin`) not installed: no side-by-side figures")
        return
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    frame = model.getFrameId(robot.tip_link)
    qp = np.zeros(model.nq)
    qp[:7] = q

    def pin_fk():
        pin.forwardKinematics(model, data, qp)
        pin.updateFramePlacement(model, data, frame)

    def pin_jac():
        pin.computeFrameJacobian(model, data, qp, frame, pin.LOCAL_WORLD_ALIGNED)

    print(f"pinocchio fk (frame), one call: {1e6 * median_seconds(pin_fk):.2f} µs")
    print(f"pinocchio frame jacobian, one call: {1e6 * median_seconds(pin_jac):.2f} µs")
    qs = np.zeros((20_000, model.nq))
    qs[:, :7] = batch[:20_000]
    t = time.perf_counter()
    for row in qs:
        pin.forwardKinematics(model, data, row)
        pin.updateFramePlacement(model, data, frame)
    print(f"pinocchio fk, loop over 20 000: {len(qs) / (time.perf_counter() - t) / 1e6:.2f} M/s")


if __name__ == "__main__":
    main()
