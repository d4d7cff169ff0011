"""The two tiers of the tests: `make test` (the fast tier, ``-m "not slow"``) and `make test-all` (every test).

A test is ``slow`` when its file marks it so (``@pytest.mark.slow``), or, marked by :func:`mark` (from
``pytest_collection_modifyitems`` in conftest.py), when it uses the ``smoke_reports`` fixture (the smoke
build of every notebook run) or its node id starts with one of :data:`SLOW`. The fast tier keeps the unit
and property tests and one small notebook run (tests/test_notebooks.py, ``test_one_notebook_run_headless``).
The measured seconds of each tier and of the slowest tests, with the commands, are in docs/speed.md.
"""

from __future__ import annotations

from pathlib import Path

import pytest

#: Node ids (or their beginnings: a test without its parameters) of the slow tests that do not use
#: ``smoke_reports``: end-to-end tests in a browser, of worker processes and clusters, of signals and full
#: disks, of the campaign's processes; and of the property tests run for every case of the paper's jumps (and
#: both formulations), the body formulation's cases after the first.
SLOW = (
    "tests/test_lab.py::test_jupyterlab_shows_the_viewer_inline_offline_and_it_draws_the_robot",
    "tests/test_recording.py::test_web_viewer_draws_the_robot",
    "tests/test_sweep.py::test_local_dask_cluster_of_two_workers_writes_the_same_bytes",
    "tests/test_sweep.py::test_a_scheduler_address_runs_the_chunks_as_tasks_of_that_cluster",
    "tests/test_sweep.py::test_working_memory_per_jump_is_not_below_the_measured_peak",
    "tests/test_sweep.py::test_a_signal_stops_an_in_process_sweep_at_once",
    "tests/test_sweep.py::test_a_signal_the_sweep_started_with_ignored_stays_ignored",
    "tests/test_sweep.py::test_a_signal_stops_every_worker_of_a_local_cluster",
    "tests/test_hostile.py::test_jump_on_a_real_full_disk",
    "tests/test_hostile.py::test_two_jumps_into_one_folder_at_once_leave_one_of_them_whole",
    "tests/test_jump.py::test_formulations_agree[config1-zero-force]",
    "tests/test_jump.py::test_formulations_agree[config2-",
    "tests/test_jump.py::test_joint_constraints_hold[config1-zero-force-body]",
    "tests/test_jump.py::test_joint_constraints_hold[config2-paper-body]",
    "tests/test_jump.py::test_joint_constraints_hold[config2-zero-force-body]",
    "tests/test_landing.py::test_body_and_reduced_formulations_agree_through_the_landing",
    "tests/test_landing.py::test_landing_runs_keep_zmp_and_momentum_and_end_at_rest[config2_landing]",
    "tests/test_landing.py::test_mujoco_replay_of_the_landing_runs_stands_and_the_papers_does_not",
    "tests/test_jump.py::test_stance_zmp_momentum_and_profile[config1-zero-force-body]",
    "tests/test_jump.py::test_stance_zmp_momentum_and_profile[config2-paper-body]",
    "tests/test_jump.py::test_stance_zmp_momentum_and_profile[config2-zero-force-body]",
    "tests/test_error_control.py::test_near_singular_jump_is_right_or_unresolved[body]",
    "tests/test_mujoco_replay.py::test_the_landing_aware_jump_stands_where_the_papers_falls",
    "tests/test_sim.py::test_the_campaign_in_parallel_is_the_serial_campaign",
    # the H1's 3D replay of a 2 s crouch (5001 steps of the 19-joint model)
    "tests/test_h1_replay.py::test_the_h1_crouches_and_rises_on_its_feet",
    # the closed loop's cases beyond its nominal landing (test_closed_loop_replans_and_stands_nominally)
    "tests/test_campaign.py::test_the_robot_weighs_itself_and_the_controller_puts_the_difference_on_the_torso",
    "tests/test_campaign.py::test_the_closed_loop_weighs_a_heavy_torso_and_flies_with_the_angular_momentum_it_measured",
    "tests/test_campaign.py::test_without_a_plan_the_closed_loop_keeps_the_plans_clock",
    "tests/test_campaign.py::test_without_a_plan_the_closed_loop_scales_the_flights_clock_and_stands",
    "tests/test_campaign.py::test_with_the_foot_flat_the_closed_loop_holds_the_ankle_to_its_bound",
    "tests/test_campaign.py::test_the_closed_loops_stiffer_flight_ankle_keeps_the_foot_flatter",
)

#: Notebooks whose runs read other notebooks' products, and those notebooks: notebook 9's comparison reads
#: notebook 8's records (reports/runs/safe_jump*.json).
AFTER = {"09_optimal_jump": ("08_safe_jump",)}

#: The notebooks in order of their smoke runs' length, longest first (notebook 8 first all the same: notebook
#: 9, the longest, waits for it), so that the parallel smoke build does not end on one long run while the
#: other cores idle; notebooks not named come after, in order. The seconds: docs/speed.md.
SMOKE_LONGEST_FIRST = ("08_safe_jump", "09_optimal_jump", "10_h1_jump", "07_dynamics", "01_derivation", "03_flight_and_jump",
                       "05_jump_map", "06_obstacle_jump", "02_support_phase", "04_calibration")


#: The node ids of the session's collected tests, before ``-m`` deselects any (for tests/test_tiers.py).
collected: list[str] = []


def slow(nodeid: str, fixtures) -> bool:
    """Whether the test of ``nodeid`` using ``fixtures`` (their names) is of the full tier only."""
    return "smoke_reports" in fixtures or nodeid.startswith(SLOW)


def mark(items: list[pytest.Item]) -> None:
    """Mark ``slow`` the tests of the full tier only (module docstring)."""
    collected[:] = [item.nodeid for item in items]
    for item in items:
        if slow(item.nodeid, getattr(item, "fixturenames", ())):
            item.add_marker(pytest.mark.slow)


def smoke_order(run_files: list[Path]) -> list[Path]:
    """``run_files`` (notebooks/runs/<notebook>/<run>.yaml) longest first: by :data:`SMOKE_LONGEST_FIRST`,
    then in their order."""
    rank = {name: k for k, name in enumerate(SMOKE_LONGEST_FIRST)}
    return sorted(run_files, key=lambda f: rank.get(f.parent.name, len(rank)))
