"""What an increment rule written in Python costs: the same trials with the
built-in Algorithm 1 and with algorithm1.py, on one thread, and the cost per call.

    python examples/python/rule_cost.py [--seconds 1000] [--seeds 1,2,3] [--repeats 3]

It runs on the flat engine, where the rule's share of a trial is largest; a call
costs the same in 3D. Each setting is timed --repeats times and the quickest
kept, since the machine's other work only ever adds time.
"""

import argparse
import time

import snakeswarm
from algorithm1 import algorithm1


def deterministic(summary):
    return {k: v for k, v in summary.items() if k not in ("wall_s", "realtime_factor")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=1000.0)
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    python_rule = algorithm1()
    calls = 0

    def counted(p, state):
        nonlocal calls
        calls += 1
        return python_rule(p, state)

    def timed(controller):
        t = time.perf_counter()
        out = [snakeswarm.run("corridor", s, controller, args.seconds, "flat") for s in seeds]
        return time.perf_counter() - t, out

    built_in = python = float("inf")
    for _ in range(args.repeats):
        calls = 0
        t_built_in, a = timed("hormone")
        t_python, b = timed(counted)
        assert list(map(deterministic, a)) == list(map(deterministic, b)), (
            "the Python Algorithm 1 differs from the built-in one"
        )
        built_in, python = min(built_in, t_built_in), min(python, t_python)
    print(
        f"built-in {built_in:.3f} s, Python rule {python:.3f} s, {calls} calls: "
        f"{1e6 * (python - built_in) / calls:.2f} us a call "
        f"(summaries identical on seeds {args.seeds}, {args.seconds:g} s each)"
    )


if __name__ == "__main__":
    main()
