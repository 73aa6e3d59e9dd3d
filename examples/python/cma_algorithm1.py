"""Tune Algorithm 1's three constants (PHEROMONECEILING, REQUESTCEILING and
NHEADMODULES) with CMA-ES, each candidate scored by the mean Equation 2 fitness
of trials run by snakeswarm.

    pip install cma
    python examples/python/cma_algorithm1.py [--iterations 4] [--popsize 6] [--seeds 2] ...

CMA-ES searches a scaled space, x = (ceiling / 1000, request ceiling / 100,
head modules), starting from the paper's (600, 100, 1); the head count is
rounded. The defaults are small, to see it work in a few minutes on two cores
on the flat engine.
"""

import argparse
import warnings

# cma warns that it cannot plot without matplotlib, which this does not need.
warnings.filterwarnings("ignore", message="Could not import matplotlib")
import cma  # noqa: E402

import snakeswarm


def constants(x):
    """The scenario overrides a point of the search space stands for."""
    return {
        "hormone.pheromone_ceiling": round(1000.0 * float(x[0]), 1),
        "hormone.request_ceiling": round(100.0 * float(x[1]), 1),
        "hormone.head_modules": int(round(float(x[2]))),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--iterations", type=int, default=4)
    ap.add_argument("--popsize", type=int, default=6)
    ap.add_argument("--seeds", type=int, default=2, help="trials per candidate")
    ap.add_argument("--seconds", type=float, default=600.0, help="simulated seconds a trial")
    ap.add_argument("--engine", default="flat", choices=["3d", "flat"])
    ap.add_argument("--threads", type=int, default=0, help="0: one per core")
    ap.add_argument("--seed", type=int, default=1, help="seed of CMA-ES")
    args = ap.parse_args()
    corridor = snakeswarm.Scenario.load("corridor")
    seeds = list(range(1, args.seeds + 1))

    def loss(x):
        scenario = corridor.with_overrides(constants(x))
        summaries = snakeswarm.evaluate_many(
            scenario, seeds, "hormone", args.threads, args.seconds, args.engine
        )
        return -sum(s["fitness"] for s in summaries) / len(summaries)

    es = cma.CMAEvolutionStrategy(
        [0.6, 1.0, 1.0],
        0.3,
        {
            "popsize": args.popsize,
            "maxiter": args.iterations,
            "seed": args.seed,
            "bounds": [[0.05, 0.05, 0.5], [5.0, 10.0, 5.49]],
            "verbose": -9,
        },
    )
    paper = -loss([0.6, 1.0, 1.0])
    print(f"the paper's constants {constants([0.6, 1.0, 1.0])}: fitness {paper:.1f}")
    while not es.stop():
        xs = es.ask()
        losses = [loss(x) for x in xs]
        es.tell(xs, losses)
        print(f"iteration {es.countiter}: best {-min(losses):.1f}, mean {-sum(losses) / len(losses):.1f}", flush=True)
    best = es.result.xbest
    print(f"best {constants(best)}: fitness {-es.result.fbest:.1f}")


if __name__ == "__main__":
    main()
