"""Budgets a scene may set or inherit: the work any one of its computations is allowed."""

MAX_NODES = 2 ** 21  # nodes of each adaptive integral ([output] max_nodes)
