"""Cost of logging one jump to a Rerun recording, for ``make bench`` (the issue's bound: < 0.2 s).

Only the writing is timed (``biped.reports.recording.write_recording``: arrays, columns, blueprint, file,
rename); the jump is simulated once beforehand.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path


def bench_recording(repeats: int = 7, config: str = "config1") -> float:
    """Median wall time, s, of writing one jump's ``.rrd`` over ``repeats`` runs (after one warm-up)."""
    from biped.engine.jump import simulate
    from biped.model.parameters import Parameters
    from biped.reports.recording import write_recording

    trajectory = simulate(Parameters.configuration(config))
    with tempfile.TemporaryDirectory() as directory:
        path = Path(directory) / f"{config}.rrd"
        write_recording(trajectory, path)  # warm-up: first use of the Rerun SDK in this process
        times = []
        for _ in range(repeats):
            start = time.perf_counter()
            write_recording(trajectory, path)
            times.append(time.perf_counter() - start)
    return statistics.median(times)


if __name__ == "__main__":
    print(f"writing one jump's recording: {bench_recording():.4f} s (median)")
