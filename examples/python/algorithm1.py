"""The paper's Algorithm 1 written in Python, as an increment rule for snakeswarm.

`snakeswarm.run(..., controller=algorithm1())` gives the same summary as the
built-in rule (`controller="hormone"`) with the same constants.
"""


def algorithm1(pheromone_ceiling=600.0, request_ceiling=100.0, head_modules=1):
    """Algorithm 1 with its three constants (PHEROMONECEILING, REQUESTCEILING,
    NHEADMODULES), as a rule(p, state) -> float."""

    def rule(p, state):
        # Line 1: only an explored neighbourhood or much asking stirs impatience.
        if not (p.lowest_ph > pheromone_ceiling or p.requests > request_ceiling):
            return 0.0
        add = 2.0  # line 2
        # Lines 3-10: the first branch that applies adds its share; line 3 reads
        # the impatience after line 2's addition.
        if state == 1 and p.impatience + add >= 39.9:
            add += 0.5001
        elif state in (1, 3, 4) and p.module_impact > 0.0:
            add += 5.0
        elif state == 0 and p.largest_module_size < 6.0:
            add += 5.0
        elif state == 2 and p.largest_module_size < head_modules:
            add += 5.0
        return add

    return rule
