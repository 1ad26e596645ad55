"""`--fall side` scores both side falls in every trial: one side roll serves both."""

import optuna

from conftest import journal, run_cli


def test_a_side_trial_runs_each_seed_on_both_sides(tmp_path):
    j = tmp_path / "j.log"
    # The enqueued trial is the shipped side roll; guards off: the roll asks more than the
    # servos give and the legs lie on each other (see the README).
    run_cli(["--robot", "wolfgang", "--fall", "side", "--sections", "side", "--sampler", "cmaes",
             "--trials", "1", "--workers", "1", "--repetitions", "1", "--terrain-cm", "0",
             "--speed-guard", "off", "--max-self-collision-ticks", "-1", "--quiet",
             "--storage", str(j), "--study", "s"], tmp_path)
    (t,) = optuna.load_study(study_name="s", storage=journal(j)).trials
    assert t.state.name == "COMPLETE"
    assert t.user_attrs["repetitions"] == 2, t.user_attrs
    assert t.user_attrs["successes"] == 2, t.user_attrs
    assert sorted(t.params) == sorted(f"side.{k}" for k in (
        "time_tuck_s", "time_roll_s", "wait_roll_s", "roll_leg_length_m", "roll_hip_angle_deg",
        "roll_arm_reach_m", "roll_push_x_m", "roll_push_y_m", "roll_push_z_m"))
