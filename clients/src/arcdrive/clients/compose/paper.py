"""``arcdrive experiment paper``: every comparison of Sec. 5.3 run on the twin."""
from __future__ import annotations

from arcdrive.clients.compose.scenarios import LAWS, Scenario, paper_scenarios
from arcdrive.clients.compose.simulate import Run, run_closed_loop
from arcdrive.service.law import Controller, make_law
from arcdrive.twin import Stage


def run_scenario(scenario: Scenario, law_name: str) -> Run:
    return run_closed_loop(Controller(make_law(law_name)), Stage(scenario.params), scenario.trajectory)


def summarize(run: Run) -> dict:
    out = run.indices().as_dict()
    out["theta_within_bounds"] = run.theta_within_bounds()
    return out


def run_paper(sine_duration_s: float | None = None, scenarios: list[str] | None = None,
              laws: tuple[str, ...] = LAWS) -> tuple[dict, dict[str, dict[str, Run]]]:
    """Run the scenarios; return the JSON-ready results and the runs themselves (for plots)."""
    all_scenarios = paper_scenarios() if sine_duration_s is None else paper_scenarios(sine_duration_s)
    chosen = scenarios or list(all_scenarios)
    results: dict = {"scenarios": {}}
    runs: dict[str, dict[str, Run]] = {}
    for name in chosen:
        scenario = all_scenarios[name]
        runs[name] = {law: run_scenario(scenario, law) for law in laws}
        results["scenarios"][name] = {law: summarize(run) for law, run in runs[name].items()}
    return results, runs
