"""`--validate N`: the best trial is run once on each of N held-out seeds, which no trial used."""

import json

import optuna

from conftest import journal, run_cli
from upright_optimize.study import Config
from upright_optimize.validate import HELD_OUT_SEED_OFFSET, validate


def test_the_best_trial_is_checked_on_held_out_seeds(tmp_path):
    j = tmp_path / "j.log"
    # The one trial is the enqueued shipped back motion, which stands up on 1 cm terrain.
    p = run_cli(["--robot", "wolfgang", "--fall", "back", "--trials", "1", "--workers", "2",
                 "--repetitions", "1", "--validate", "4", "--storage", str(j), "--study", "v",
                 "--json", str(tmp_path / "s.json"), "--quiet"], tmp_path)
    v = json.loads((tmp_path / "s.json").read_text())["validation"]
    assert v["seeds"] == [HELD_OUT_SEED_OFFSET, HELD_OUT_SEED_OFFSET + 3], v
    assert (v["runs"], v["stood"], v["failures"]) == (4, 4, {}), v
    assert 1.0 < v["median_time_to_stand_s"] < 4.0, v
    (t,) = optuna.load_study(study_name="v", storage=journal(j)).trials
    assert not set(t.user_attrs["seeds"]) & set(range(v["seeds"][0], v["seeds"][1] + 1))
    assert "held-out seeds 1000000000-1000000003" in p.stdout and "4/4 stood" in p.stdout


def test_a_set_that_does_not_stand_up_fails_its_held_out_seeds(binary):
    # Without the first CoM shift the trunk never gets over the feet.
    cfg = Config(binary=binary, robot="wolfgang", fall="back", workers=2, log=lambda s: None)
    v = validate(cfg, {"back.com_shift_1_m": 0.0}, [5, 6, 7])
    assert (v["runs"], v["stood"], v["median_time_to_stand_s"]) == (3, 0, None), v
    assert sum(v["failures"].values()) == 3, v


def test_a_side_set_is_checked_on_both_sides(binary):
    cfg = Config(binary=binary, robot="wolfgang", fall="side", workers=2, terrain_cm=0.0,
                 max_self_collision_ticks=None, log=lambda s: None)
    v = validate(cfg, {}, [0, 1])
    assert (v["runs"], v["stood"]) == (4, 4), v
