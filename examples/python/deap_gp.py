"""Evolve the impatience increment rule with DEAP's genetic programming, with each
individual's fitness the mean Equation 2 fitness of trials run by snakeswarm.

    pip install deap
    python examples/python/deap_gp.py [--population 10] [--generations 3] [--seeds 2] ...

The defaults are small, to see it work in a few minutes on two cores on the
flat engine; Table 3's settings are --population 200 --generations 40 --seeds 1
--seconds 1000 --engine 3d. The primitive set is the one `snakeswarm evolve
--trees single` uses: + - * and protected division over the four perceptions of
Table 2, with float constants in [0, 1] and integer constants in [0, 100]. An
individual has one tree per state, as `snakeswarm evolve`'s genomes do (DESIGN
§2); crossover and mutation each change one of them.
"""

import argparse
import copy
import operator
import os
import random
from concurrent.futures import ThreadPoolExecutor

from deap import algorithms, base, creator, gp, tools

import snakeswarm

PERCEPTIONS = ["lowestPH", "requests", "largestModuleSize", "moduleImpact"]


def protected_div(a, b):
    """a / b, or 1 when the divisor is under 1e-10 in magnitude, as in snakeswarm's GP."""
    return 1.0 if abs(b) < 1e-10 else a / b


def float01():
    return random.random()


def int100():
    return float(random.randint(0, 100))


def primitive_set():
    pset = gp.PrimitiveSet("increment", len(PERCEPTIONS))
    pset.renameArguments(**{f"ARG{i}": name for i, name in enumerate(PERCEPTIONS)})
    for f in (operator.add, operator.sub, operator.mul):
        pset.addPrimitive(f, 2)
    pset.addPrimitive(protected_div, 2, name="div")
    pset.addEphemeralConstant("float01", float01)
    pset.addEphemeralConstant("int100", int100)
    return pset


STATES = 5
MAX_HEIGHT = 10

# A rule in the shape of Algorithm 1, written with these primitives alone: swarming
# robots fire on explored ground while no Snakebot of 6 is about, ready robots
# while no head is known, a Snakebot module after about a minute, and any module
# at once when a larger Snakebot is about. Random rules almost never get a
# Snakebot going (all 8 of a 3D generation 0 of this script scored 60), so the
# first population holds this one as well, for small runs to have something to
# select and vary. It scored 499 and 420 in 3D on seeds 1 and 2, where Algorithm
# 1 scores 459 and 439.
ALGORITHM1_LIKE = [
    "mul(div(lowestPH, 100.0), sub(6.0, largestModuleSize))",
    "add(add(2.0, 0.5001), mul(moduleImpact, 5.0))",
    "mul(div(lowestPH, 100.0), sub(1.0, largestModuleSize))",
    "mul(moduleImpact, 5.0)",
    "mul(moduleImpact, 5.0)",
]


def as_rule(trees, pset):
    """An individual's trees as an increment rule(p, state) for snakeswarm."""
    fs = [gp.compile(t, pset) for t in trees]

    def rule(p, state):
        return fs[state](p.lowest_ph, p.requests, p.largest_module_size, p.module_impact)

    return rule


def within_height(make):
    """`make` on one tree of each individual, undone where a tree grows too tall
    (DEAP's staticLimit, for an individual of several trees)."""

    def limited(*individuals):
        before = [copy.deepcopy(ind) for ind in individuals]
        out = make(*individuals)
        for ind, old in zip(out, before):
            if any(t.height > MAX_HEIGHT for t in ind):
                ind[:] = old
        return out

    return limited


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--population", type=int, default=10)
    ap.add_argument("--generations", type=int, default=3)
    ap.add_argument("--seeds", type=int, default=2, help="trials per individual")
    ap.add_argument("--seconds", type=float, default=1000.0, help="simulated seconds a trial")
    ap.add_argument("--engine", default="flat", choices=["3d", "flat"])
    ap.add_argument("--threads", type=int, default=0, help="trials at once; 0: one per core")
    ap.add_argument("--seed", type=int, default=1, help="seed of the evolution")
    args = ap.parse_args()
    random.seed(args.seed)
    scenario = snakeswarm.Scenario.load("corridor")
    pset = primitive_set()

    creator.create("FitnessMax", base.Fitness, weights=(1.0,))
    creator.create("Individual", list, fitness=creator.FitnessMax)
    toolbox = base.Toolbox()
    toolbox.register("expr", gp.genHalfAndHalf, pset=pset, min_=1, max_=4)
    toolbox.register("tree", tools.initIterate, gp.PrimitiveTree, toolbox.expr)
    toolbox.register("individual", tools.initRepeat, creator.Individual, toolbox.tree, STATES)
    toolbox.register("population", tools.initRepeat, list, toolbox.individual)
    toolbox.register("select", tools.selTournament, tournsize=4)
    toolbox.register("expr_mut", gp.genFull, min_=0, max_=2)

    @within_height
    def mate(a, b):
        s = random.randrange(STATES)
        a[s], b[s] = gp.cxOnePoint(a[s], b[s])
        return a, b

    @within_height
    def mutate(a):
        s = random.randrange(STATES)
        (a[s],) = gp.mutUniform(a[s], toolbox.expr_mut, pset)
        return (a,)

    toolbox.register("mate", mate)
    toolbox.register("mutate", mutate)

    generation = 0

    def evaluate(trees):
        # Fresh trial seeds every generation, the same for every individual of it,
        # so that a rule must do well on seeds it has not met.
        seeds = [1000 * generation + i for i in range(1, args.seeds + 1)]
        summaries = snakeswarm.evaluate_many(
            scenario, seeds, as_rule(trees, pset), 1, args.seconds, args.engine
        )
        return (sum(s["fitness"] for s in summaries) / len(summaries),)

    toolbox.register("evaluate", evaluate)
    population = toolbox.population(n=args.population - 1)
    population.append(
        creator.Individual(gp.PrimitiveTree.from_string(t, pset) for t in ALGORITHM1_LIKE)
    )
    hall = tools.HallOfFame(1)
    stats = tools.Statistics(lambda ind: ind.fitness.values[0])
    for name, f in [("mean", lambda v: sum(v) / len(v)), ("max", max)]:
        stats.register(name, f)

    pool = ThreadPoolExecutor(args.threads or os.cpu_count())
    # eaSimple, written out so that each generation draws its own trial seeds.
    logbook = tools.Logbook()
    for generation in range(args.generations + 1):
        if generation > 0:
            population = algorithms.varAnd(toolbox.select(population, len(population)), toolbox, 0.9, 0.1)
        # evaluate_many releases the GIL, so Python threads run individuals side by side.
        for ind, fit in zip(population, pool.map(toolbox.evaluate, population)):
            ind.fitness.values = fit
        hall.update(population)
        logbook.record(gen=generation, **stats.compile(population))
        print(logbook.stream if generation == 0 else logbook.stream.splitlines()[-1], flush=True)

    best = hall[0]
    print(f"best: fitness {best.fitness.values[0]:.1f}")
    for state, tree in enumerate(best):
        print(f"  state {state}: {tree}")


if __name__ == "__main__":
    main()
