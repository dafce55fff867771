"""Time the symbolic phases in this fresh interpreter; print them as one JSON line.

derive: the derivation chain; check: the equation audit, the solutions and the theorems;
emit: rendering every generated file (kernels and LaTeX) in memory.
"""
import json
import time


def main():
    seconds = {}
    started = time.perf_counter()
    from derive.registry import derivation

    derivation()
    seconds["derive"] = time.perf_counter() - started

    started = time.perf_counter()
    from checks.equations import audit
    from checks.solutions import check_solutions
    from checks.theorems import check_theorems

    verdicts = audit()
    check_solutions()
    check_theorems()
    seconds["check"] = time.perf_counter() - started

    started = time.perf_counter()
    from derive import emit

    emit.render([verdict.as_json() for verdict in verdicts])
    seconds["emit"] = time.perf_counter() - started
    print(json.dumps(seconds))


if __name__ == "__main__":
    main()
