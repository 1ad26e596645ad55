"""--write changes exactly the optimized values of motions.toml and keeps everything else."""

import re
import tomllib

import optuna

from conftest import FAST, journal, run_cli

VALUE = re.compile(r"value = [-0-9.e]+")


def test_write_changes_only_the_optimized_values(tmp_path, robot_copy):
    path = robot_copy / "motions.toml"
    before = path.read_text()
    j = tmp_path / "j.log"
    p = run_cli(["--robot", str(robot_copy), "--fall", "front", "--sampler", "random", "--trials", "2",
                 "--workers", "2", "--no-enqueue-current", "--storage", str(j), "--study", "w",
                 "--write", "--seed", "3", *FAST], tmp_path)
    after = path.read_text()
    study = optuna.load_study(study_name="w", storage=journal(j))
    from upright_optimize.scoring import best_trial

    best = best_trial(study.trials).params
    old, new = tomllib.loads(before), tomllib.loads(after)
    changed = set()
    for section, table in old.items():
        for key, entry in table.items():
            name = f"{section}.{key}"
            if name in best:
                assert new[section][key]["value"] == round(best[name], 6), name
                changed.add(name)
            else:
                assert new[section][key] == entry, name
            for f in ("unit", "min", "max"):
                assert new[section][key][f] == entry[f]
    assert changed == set(best) and best
    # Layout: same lines, comments untouched, only the value fields of those lines differ.
    b, a = before.splitlines(), after.splitlines()
    assert len(a) == len(b)
    for lb, la in zip(b, a):
        if lb.startswith("#") or not lb.strip():
            assert la == lb
        elif lb != la:
            assert VALUE.sub("value = X", lb) == VALUE.sub("value = X", la), (lb, la)
            assert lb.split("=")[0].strip() in {n.split(".", 1)[1] for n in best}
    # The diff is printed.
    assert "--- " in p.stdout and "+++ " in p.stdout
    assert sum(1 for line in p.stdout.splitlines() if line.startswith("+") and "value" in line) == len(best)
