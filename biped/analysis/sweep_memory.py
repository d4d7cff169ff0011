"""What a sweep needs in memory, checked before any jump runs (:mod:`biped.analysis.sweep`, ``python -m biped sweep``).

Bytes of the results a jump adds (:func:`result_bytes`), of one chunk in flight and of each running jump
(:func:`memory_needed`, :func:`jump_bytes`), against what this machine can give (:func:`available_memory`).
"""

from __future__ import annotations

import os

from ..engine import phases
from ..model.parameters import PROFILES, Parameters
from .sweep_sampling import DRAWS_PER_SAMPLE

#: Working memory of :func:`biped.analysis.batch.simulate_batch` per configuration of a chunk, results
#: included, bytes: a bound on how much a process's peak resident size grows per configuration over a
#: chunk (resident size, so that what a compiled engine allocates counts; ``tests/test_sweep.py`` checks
#: it, docs/sweeps.md "Speed and memory" gives the measured growth and its command).
CHUNK_BYTES_PER_JUMP = 2_600

#: Bytes a running jump holds per RK4 step of the passes it keeps at once (per thread of a chunk: the
#: samples of the jump at dt and at dt/2, 37 floats a step, and its outcomes' temporaries): a bound on
#: the peak resident size per step held (``tests/test_sweep.py`` checks it on one jump; docs/sweeps.md
#: "Speed and memory" gives the measured sizes, the jumps and the command).
STEP_BYTES = 500


def result_bytes(params: Parameters, profile: str) -> int:
    """Bytes one jump takes in the results (every array of :meth:`BatchResult.arrays`), measured on a
    jump of one step per phase (a few milliseconds)."""
    from .batch import simulate_batch

    profiles = PROFILES if profile == "mixed" else (profile,)
    size = 0
    for name in profiles:  # a mixed sweep's profile strings are as wide as the longest name
        probe = simulate_batch(params, chunk_size=1, Ts=[params.dt], profile=[name]).arrays()
        size = max(size, sum(a.itemsize for a in probe.values()))
    return size


def jump_bytes(steps: int) -> int:
    """Bytes one running jump of ``steps`` RK4 steps at dt holds at most: :data:`STEP_BYTES` for each step
    of the two passes :func:`biped.engine.kernel.solve` keeps at once (dt and dt/2, or a halving and its half),
    3 x 2**REFINEMENTS x ``steps`` at the finest, and never more than the bound on the steps it may take,
    :data:`biped.engine.phases.MAX_STEPS` (the passes it holds are among the steps it took)."""
    return STEP_BYTES * (min(3 * 2**phases.REFINEMENTS * steps, phases.MAX_STEPS) + 2)


def memory_needed(samples: int, chunk_size: int, per_jump: int, chunks_here: int, steps: int,
                  threads: int = 1) -> dict[str, int]:
    """Bytes a sweep needs: ``results`` (the arrays this process gathers, ``samples * per_jump``) and
    ``chunk`` (one chunk in flight: :data:`CHUNK_BYTES_PER_JUMP` a configuration plus its results, its
    samples drawn in :data:`DRAWS_PER_SAMPLE` doubles each, and for each of the chunk's ``threads`` the
    running jump, :func:`jump_bytes` of the longest jump's ``steps``), and ``here``, what this machine holds
    with ``chunks_here`` chunks running on it at once."""
    size = min(chunk_size, samples)
    chunk = size * (CHUNK_BYTES_PER_JUMP + per_jump + 8 * DRAWS_PER_SAMPLE) + min(threads, size) * jump_bytes(steps)
    results = samples * per_jump
    return {"results": results, "chunk": chunk, "here": results + chunks_here * chunk}


def available_memory() -> int:
    """Bytes this machine can still give (``MemAvailable`` of /proc/meminfo, else free pages)."""
    try:
        with open("/proc/meminfo") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")


def size_text(n: float) -> str:
    """Bytes as ``"1.2 GB"`` (powers of 1000)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1000
