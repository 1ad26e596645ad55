import warnings

import optuna
import pytest

from conftest import FAST, journal, run_cli
from upright_optimize.study import make_sampler, search_space
from upright_optimize.upright import UsageError, joint_trajectory, read_params, servo_speeds


def test_search_space_comes_from_upright_params(binary):
    params = read_params(binary, "wolfgang", "front")
    by_name = {p.name: p for p in params}
    p = by_name["front.time_to_squat_s"]
    assert (p.section, p.key, p.unit) == ("front", "time_to_squat_s", "s")
    assert p.low < p.value <= p.high
    assert all(p.low <= p.value <= p.high for p in params)
    traj, fixed = search_space(params, "trajectory")
    assert {p.section for p in traj} >= {"front"} and "stabilizer" not in {p.section for p in traj}
    stab, rest = search_space(params, "stabilizer")
    assert stab and {p.section for p in stab} == {"stabilizer"}
    assert {p.name for p in stab} | {p.name for p in rest} == set(by_name)
    back = {p.name for p in read_params(binary, "wolfgang", "back")}
    assert "back.time_legs_close_s" in back and "front.time_to_squat_s" not in back


def test_sections_narrow_the_search_to_those_sections(binary):
    params = read_params(binary, "wolfgang", "right")
    side, fixed = search_space(params, "trajectory", ["side"])
    assert side and {p.section for p in side} == {"side"}
    assert "side.roll_hip_angle_deg" in {p.name for p in side}
    assert {p.name for p in side} | {p.name for p in fixed} == {p.name for p in params}
    two, _ = search_space(params, "trajectory", ["side", "rise"])
    assert {p.section for p in two} == {"side", "rise"}
    with pytest.raises(UsageError, match="--sections sid: this motion has no such section"):
        search_space(params, "trajectory", ["sid"])
    with pytest.raises(UsageError, match="stage trajectory in sections stabilizer"):
        search_space(params, "trajectory", ["stabilizer"])


def test_bad_names_give_clear_errors(binary):
    with pytest.raises(UsageError, match="unknown robot.*nope"):
        read_params(binary, "nope", "front")
    with pytest.raises(UsageError, match="unknown fall 'sideways'"):
        read_params(binary, "wolfgang", "sideways")


def test_servo_speeds_from_robot_toml():
    s = servo_speeds("wolfgang")
    assert s["l_knee"] == pytest.approx(4.82) and s["head_pan"] == pytest.approx(8.17)


def test_the_speed_guard_sees_a_leg_jump_inside_a_long_enough_phase():
    from upright_optimize import guards
    header = ["t_s", "phase", "l_knee", "r_ankle_pitch", "head_pan"]
    speeds = {"l_knee": 4.0, "r_ankle_pitch": 4.0, "head_pan": 8.0}
    # A 1 s phase moving the knee by 1 rad is slow enough (peak 15/8 rad/s < 4) ...
    smooth = [[i * 0.005, "p", min(i * 0.005, 1.0), 0.0, 0.0] for i in range(201)]
    assert not guards.too_fast(guards.phase_checks(header, smooth, speeds))
    tick = guards.fastest_tick(header, smooth, speeds)
    assert tick.joint == "l_knee" and not tick.too_fast
    # ... but the same phase with the ankle jumping 2 rad in one tick is not.
    jumpy = [r[:3] + [2.0 if r[0] >= 0.5 else 0.0, 0.0] for r in smooth]
    assert not guards.too_fast(guards.phase_checks(header, jumpy, speeds))
    tick = guards.fastest_tick(header, jumpy, speeds)
    assert tick.too_fast and tick.joint == "r_ankle_pitch"
    assert tick.ratio == pytest.approx(2.0 / 0.005 / 4.0)
    assert tick.violation_s == pytest.approx(2.0 / 4.0 - 0.005)
    # The tick check looks at the legs only (the arms' and head's IK is best effort): a head
    # jump is left to the phase bound.
    head_jump = [r[:4] + [2.0 if r[0] >= 0.5 else 0.0] for r in smooth]
    assert not guards.fastest_tick(header, head_jump, speeds).too_fast
    assert guards.fastest_tick(header, head_jump, speeds, joints=lambda j: True).joint == "head_pan"


def test_the_speed_guard_checks_the_plan_of_the_shipped_front_motion(binary):
    """The plan's leg joints before the engine's limit (`upright trajectory --targets`): the
    shipped Wolfgang front passes at 1x, and a foot_ground phase a third as long does not,
    though its goals (limited by the engine) never move faster than the servos. The shipped
    front passes the phase bound too (the optimizer's tests and users start from it with the
    default guards)."""
    from upright_optimize import guards
    speeds = servo_speeds("wolfgang")
    planned = joint_trajectory(binary, "wolfgang", "front", {}, targets=True)
    assert not guards.fastest_tick(*planned, speeds).too_fast
    assert not guards.too_fast(guards.phase_checks(*joint_trajectory(binary, "wolfgang", "front", {}), speeds))
    short = {"front.time_foot_ground_front_s": 0.2}
    tick = guards.fastest_tick(*joint_trajectory(binary, "wolfgang", "front", short, targets=True), speeds)
    assert tick.too_fast and tick.phase == "foot_ground" and guards.is_leg(tick.joint)
    goals = guards.fastest_tick(*joint_trajectory(binary, "wolfgang", "front", short), speeds)
    assert goals.ratio <= 1.0 + 1e-3


def test_the_speed_guard_bounds_a_move_from_rest_to_rest_across_phases():
    from upright_optimize import guards
    header = ["t_s", "phase", "l_elbow", "l_knee"]
    speeds = {"l_elbow": 4.0, "l_knee": 4.0}
    # Phase a lasts 0.2 s, phase b 0.8 s. The knee rests at the end of a (its limb has a
    # keyframe there): 0.2 rad in a, 1 rad in b. The elbow moves 2 rad from 0 to 1 s without
    # stopping at the end of a (its limb has no keyframe there).
    rows = []
    for i in range(201):
        t = i * 0.005
        knee = 0.2 * _rest_to_rest(t / 0.2) + _rest_to_rest((t - 0.2) / 0.8)
        rows.append([t, "a" if t <= 0.2 else "b", 2.0 * _rest_to_rest(t), knee])
    checks = {c.phase: c for c in guards.phase_checks(header, rows, speeds)}
    # The knee, phase by phase: 15/8 * 0.2 / 4 = 0.094 s and 15/8 * 1 / 4 = 0.469 s.
    assert checks["a"].joint == "l_knee" and checks["a"].min_duration_s == pytest.approx(0.094, abs=0.005)
    assert checks["b"].joint == "l_knee" and checks["b"].min_duration_s == pytest.approx(0.469, abs=0.005)
    # The elbow, one move over both. An arm's move needs its travel at the servo's speed:
    # 2 / 4 = 0.5 s of the 1 s. Phase by phase, as if it rested at the end of a, its 1.88 rad in
    # b would have needed 0.47 s of b's 0.8 s.
    both = checks["a+b"]
    assert both.joint == "l_elbow" and both.duration_s == pytest.approx(1.0)
    assert both.min_duration_s == pytest.approx(0.5, abs=0.01)
    assert not guards.too_fast(list(checks.values()))
    # A servo at 1.5 rad/s cannot make that move in 1 s even at full speed (1.33 s).
    slow = guards.too_fast(guards.phase_checks(header, rows, {"l_elbow": 1.5, "l_knee": 4.0}))
    assert [c.phase for c in slow] == ["a+b"]
    # The same move by a leg joint is bounded by the quintic's peak: 15/8 * 2 / 4 = 0.94 s, and a
    # servo at 3 rad/s (1.25 s) is too slow for it, where it would do for an arm (0.67 s).
    leg = ["t_s", "phase", "l_ankle_pitch", "l_knee"]
    both = {c.phase: c for c in guards.phase_checks(leg, rows, {"l_ankle_pitch": 4.0, "l_knee": 4.0})}["a+b"]
    assert both.joint == "l_ankle_pitch" and both.min_duration_s == pytest.approx(0.9375, abs=0.01)
    assert [c.phase for c in guards.too_fast(guards.phase_checks(leg, rows, {"l_ankle_pitch": 3.0, "l_knee": 4.0}))] == ["a+b"]
    assert not guards.too_fast(guards.phase_checks(header, rows, {"l_elbow": 3.0, "l_knee": 4.0}))


def _rest_to_rest(u: float) -> float:
    """The quintic from 0 to 1 with zero velocity and acceleration at both ends, u in [0, 1]."""
    u = min(max(u, 0.0), 1.0)
    return u ** 3 * (10 - 15 * u + 6 * u ** 2)


def test_cmaes_starts_at_the_given_values_without_deprecation_warnings():
    x0 = {"x": 0.3, "y": 0.7}
    with warnings.catch_warnings():
        warnings.simplefilter("error", FutureWarning)
        sampler = make_sampler("cmaes", 1, seed=0, startup=0, x0=x0, sigma0=1e-3)
        study = optuna.create_study(sampler=sampler)
        study.optimize(lambda t: t.suggest_float("x", 0, 1) + t.suggest_float("y", 0, 1), n_trials=4)
    for t in study.trials[1:]:  # the first trial fixes the search space, sampled independently
        assert abs(t.params["x"] - 0.3) < 0.02 and abs(t.params["y"] - 0.7) < 0.02, t.params


def test_cmaes_from_scratch_starts_at_the_centre_of_the_space_not_at_motions_toml(tmp_path, binary):
    # The experiment's studies start from scratch; a CMA-ES centred on the tuned motions.toml
    # values would search around them where the other samplers start from nothing. Servos at a
    # fifth of their speed with `reject`: every trial is told without a simulation.
    params = {p.name: p for p in read_params(binary, "wolfgang", "back")}
    for flags, from_scratch in ((["--no-enqueue-current"], True), ([], False)):
        j = tmp_path / f"{from_scratch}.log"
        run_cli(["--robot", "wolfgang", "--fall", "back", "--sections", "back", "--sampler", "cmaes",
                 "--cmaes-sigma", "0.01", "--trials", "5", "--workers", "1", "--seed", "3",
                 "--speed-factor", "0.2", "--speed-guard", "reject", "--objectives", "ST",
                 "--storage", str(j), "--study", "s", *flags, *FAST], tmp_path)
        trials = optuna.load_study(study_name="s", storage=journal(j)).trials
        assert len(trials) == 5
        for t in trials[1:]:  # the first is the enqueued values or an independent sample
            for name, v in t.params.items():
                p = params[name]
                start = (p.low + p.high) / 2 if from_scratch else p.value
                assert abs(v - start) < 0.05 * (p.high - p.low), (from_scratch, t.number, name, v)
