"""Wall time as the median of repeated runs after one warm-up run."""
import statistics
import time
from dataclasses import dataclass

MIN_RUNS = 5
MAX_RUNS = 51
TARGET_SECONDS = 0.5  # fast calls are repeated more, up to MAX_RUNS, to steady the median


@dataclass
class Timing:
    result: object  # what the warm-up call returned
    warm_up: float
    seconds: float = None  # median of the timed runs; None when the warm-up exceeded the budget
    runs: int = 0


def measure(call, budget=float("inf"), min_runs=MIN_RUNS):
    """Warm up once; unless that took longer than `budget` seconds, time at least min_runs more runs."""
    started = time.perf_counter()
    result = call()
    warm = time.perf_counter() - started
    if warm > budget:
        return Timing(result, warm)
    runs = max(min_runs, min(MAX_RUNS, int(TARGET_SECONDS / max(warm, 1e-9))))
    times = []
    for _ in range(runs):
        started = time.perf_counter()
        call()
        times.append(time.perf_counter() - started)
    return Timing(result, warm, statistics.median(times), runs)
