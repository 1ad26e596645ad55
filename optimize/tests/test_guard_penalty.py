"""The speed guard inside a study: samplers that cannot model its constraint (CMA-ES, random)
get a value that grows with the violation; the others get the constraint and plain values."""

import optuna
import pytest

from conftest import FAST, journal, run_cli
from upright_optimize.scoring import WORST
from upright_optimize.study import VIOLATION_PENALTY_PER_S

# At a fifth of their no-load speed the servos are too slow for every phase of the shipped
# motions, so every trial is too fast; `reject` skips the simulation.
TOO_SLOW_SERVOS = ["--speed-factor", "0.2", "--speed-guard", "reject", "--objectives", "ST"]


def _trials(tmp_path, sampler: str):
    j = tmp_path / f"{sampler}.log"
    run_cli(["--robot", "wolfgang", "--fall", "back", "--sampler", sampler, "--trials", "4",
             "--workers", "2", "--seed", "3", "--storage", str(j), "--study", sampler,
             *TOO_SLOW_SERVOS, *FAST], tmp_path)
    trials = optuna.load_study(study_name=sampler, storage=journal(j)).trials
    assert len(trials) == 4 and all(t.state.name == "COMPLETE" for t in trials)
    assert all(t.user_attrs.get("rejected") for t in trials)
    return trials


def test_a_too_fast_cmaes_trial_is_worse_the_more_it_asks_of_the_servos(tmp_path):
    trials = _trials(tmp_path, "cmaes")
    violations = [t.system_attrs["constraints:speed_violation_s"] for t in trials]
    assert all(v > 0 for v in violations)
    for t, v in zip(trials, violations):
        assert t.value == pytest.approx(2 * WORST + VIOLATION_PENALTY_PER_S * v)
    # The ranking CMA-ES sees follows the violation, not a tie at the worst value.
    assert len({t.value for t in trials}) == len(trials)


def test_tpe_gets_the_constraint_and_an_unpenalized_value(tmp_path):
    for t in _trials(tmp_path, "tpe"):
        assert t.system_attrs["constraints:speed_violation_s"] > 0
        assert t.value == 2 * WORST
