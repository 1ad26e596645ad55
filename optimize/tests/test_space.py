import pytest

from upright_optimize.study import search_space
from upright_optimize.upright import UsageError, read_params, servo_speeds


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


def test_bad_names_give_clear_errors(binary):
    with pytest.raises(UsageError, match="unknown robot.*nope"):
        read_params(binary, "nope", "front")
    with pytest.raises(UsageError, match="unknown fall 'sideways'"):
        read_params(binary, "wolfgang", "sideways")


def test_servo_speeds_from_robot_toml():
    s = servo_speeds("wolfgang")
    assert s["l_knee"] == pytest.approx(4.82) and s["head_pan"] == pytest.approx(8.17)
