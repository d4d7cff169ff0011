"""The multi-start bound (biped.analysis.collocation.starts) and the landing's planned force ceiling
(Margins.landing_grf): seeded perturbations that repeat, the best chosen the same way whatever the
order, refusals, and (slow tier) the same answer in one process and in two."""

import math

import numpy as np
import pytest

from biped.analysis.collocation import starts
from biped.analysis.collocation.guess import Guess
from biped.analysis.collocation.problem import ROBUST, Margins, Problem
from biped.analysis.collocation.solution import Solution
from biped.model.parameters import Parameters

casadi = pytest.importorskip("casadi")
PARAMS = Parameters.configuration(1)


def _guess():
    t = np.linspace(0.0, 1.2, 61)
    phase = np.select([t <= 0.3, t <= 0.6], [0, 1], 2).astype(np.int8)
    s = np.column_stack([t, 0 * t, 0 * t, 1.0 + 0 * t, 2.0 + 0.1 * t, 1.2 + 0 * t])
    return Guess(t=t, s=s, s_d=np.ones_like(s), s_dd=np.full_like(s, 2.0), torque=np.ones((61, 3)),
                 force=np.zeros((61, 3)), phase=phase, label="g")


def test_a_perturbation_repeats_with_its_seed_and_keeps_the_ends():
    g = _guess()
    a, b, c = starts.perturbed(g, 3), starts.perturbed(g, 3), starts.perturbed(g, 4)
    for k in ("t", "s", "s_d", "s_dd", "torque"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert not np.array_equal(a.s, c.s) and a.label == "g perturbed (seed 3)"
    assert np.all(np.diff(a.t) > 0) and np.array_equal(a.phase, g.phase)
    assert np.allclose(a.s[[0, -1]], g.s[[0, -1]], atol=1e-12)  # the bump is zero at the jump's ends
    stretch = np.array(a.durations()) / np.array(g.durations())
    assert np.all((np.exp(-5 * starts.STRETCH) < stretch) & (stretch < np.exp(5 * starts.STRETCH)))
    # the rates follow the stretch of their phase
    flight = g.phase == 1
    assert np.allclose(a.s_d[flight] * stretch[1], g.s_d[flight])


@pytest.mark.parametrize("count", [0, 9, True, 2.5, "3"])
def test_a_bad_number_of_starts_is_refused(count):
    with pytest.raises(ValueError, match="count"):
        starts.start_set(_guess(), count)


def test_the_start_set_is_the_guess_then_its_seeded_perturbations():
    g = _guess()
    first = starts.start_set(g, 3)
    assert first[0] is g and [x.label for x in first[1:]] == ["g perturbed (seed 1)", "g perturbed (seed 2)"]
    assert np.array_equal(first[2].s, starts.perturbed(g, 2).s) and len(starts.start_set(g)) == starts.MAX_STARTS


def _solution(travel, objective, converged=True):
    z = np.zeros((9, 6))
    return Solution(durations=(0.3, 0.3, 0.5), t=np.arange(9.0), phase=np.repeat(np.array([0, 1, 2], np.int8), 3),
                    s=z, s_d=z, s_dd=z, s_dd_mid=z, torque=z[:, :3], torque_mid=z[:, :3], force=z[:, :3],
                    force_mid=z[:, :3], travel=travel, effort=0.1,
                    solver={"converged": converged, "status": "Solve_Succeeded" if converged else "Maximum_Iterations_Exceeded",
                            "iterations": 100, "objective": objective, "seconds": 1.0})


def test_the_best_is_the_lowest_objective_of_the_converged_ties_to_the_earlier():
    guesses = [_guess() for _ in range(5)]
    solutions = [_solution(1.2, -1.2), _solution(2.0, -2.0, converged=False), _solution(1.6, -1.6),
                 _solution(1.6 + 1e-8, -1.6 - 1e-9), _solution(1.4, -1.4)]
    result = starts.gather(Problem(), guesses, solutions)
    assert result.best.travel == 1.6 and result.agree == 2 and result.converged
    assert result.best.solver["agree"] == 2 and len(result.best.solver["starts"]) == 5
    assert [r["travel"] for r in result.starts] == [s.travel for s in solutions]
    assert [r["converged"] for r in result.starts] == [True, False, True, True, True]
    # a tie (objectives within SAME_OBJECTIVE) goes to the earlier start: reversed, to the other one
    again = starts.gather(Problem(), guesses[::-1], solutions[::-1])
    assert again.best.travel == 1.6 + 1e-8 and again.agree == 2
    apart = solutions[:3] + [_solution(1.7, -1.6 - 1e-6)]  # no tie: the lower objective wins
    assert starts.gather(Problem(), guesses[:4], apart).best.travel == 1.7


def test_no_converged_start_gives_the_first_flagged():
    result = starts.gather(Problem(), [_guess()] * 2, [_solution(1.0, -1.0, False), _solution(2.0, -2.0, False)])
    assert not result.converged and result.agree == 0 and result.best.travel == 1.0
    assert result.best.solver["agree"] == 0 and len(result.best.solver["starts"]) == 2


def test_bad_process_counts_are_refused():
    for processes in (0, -1, True, 1.5):
        with pytest.raises(ValueError, match="processes"):
            starts.solve_starts(PARAMS, Problem(), [_guess()], processes)
    with pytest.raises(ValueError, match="guesses"):
        starts.solve_starts(PARAMS, Problem(), [], 1)


def test_the_landing_ceiling_is_a_margin_under_the_checks_limit():
    from biped.analysis.collocation.transcription import bounds

    assert Margins().landing_grf is None and ROBUST.landing_grf is None
    default = bounds(PARAMS, Problem())
    assert default.landing_grf == (1.0 - Margins().fraction) * Problem().limits.max_grf
    assert bounds(PARAMS, Problem(margins=Margins(landing_grf=2.5))).landing_grf == 2.5
    with pytest.raises(ValueError, match="above the checks' max_grf"):
        bounds(PARAMS, Problem(margins=Margins(landing_grf=3.6)))
    for bad in (0, -1.0, math.inf, math.nan, True, "2.5"):
        with pytest.raises(ValueError, match="landing_grf"):
            Margins(landing_grf=bad)


def test_the_landing_ceiling_bounds_the_landing_only():
    """The program's upper bounds: 2.5 m g at every landing point where R_y is bounded (nodes, midpoints,
    check points), the stance's keep * max_grf unchanged; without it, no 2.5 at all."""
    from biped.analysis.collocation.transcription import Transcription

    problem = Problem(nodes=(3, 2, 3), margins=Margins(landing_grf=2.5))
    upper = casadi.evalf(Transcription(PARAMS, problem).opti.ubg).full().ravel()
    n = problem.nodes[2]
    points = (n + 1) + n + n * len(problem.support_points) + len(problem.contact_points)
    assert np.count_nonzero(upper == 2.5) == points
    stance = problem.nodes[0]
    keep = (1 - problem.margins.fraction) * problem.limits.max_grf
    assert np.count_nonzero(upper == keep) == stance + stance + stance * len(problem.support_points) + len(problem.contact_points)
    plain = casadi.evalf(Transcription(PARAMS, Problem(nodes=(3, 2, 3))).opti.ubg).full().ravel()
    assert np.count_nonzero(plain == 2.5) == 0 and np.count_nonzero(plain == keep) == 2 * points - 1


@pytest.mark.slow
def test_the_same_answer_in_one_process_and_in_two():
    """Two starts of a coarse mesh, in this process and in two spawned ones: the same records (but the
    seconds) and the same best, bit for bit."""
    problem = Problem(nodes=(4, 4, 5), max_iter=400)
    from biped.analysis.collocation.bound import start_guesses

    guesses = start_guesses(2)
    one = starts.solve_starts(PARAMS, problem, guesses, processes=1)
    two = starts.solve_starts(PARAMS, problem, guesses, processes=2)
    strip = lambda records: [{k: v for k, v in r.items() if k != "seconds"} for r in records]  # noqa: E731
    assert strip(one.starts) == strip(two.starts)
    assert one.best.travel == two.best.travel and np.array_equal(one.best.s, two.best.s)
