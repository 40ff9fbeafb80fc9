"""sharc.sim.case_study: the summary `sharc case-study` writes, for the same run."""

import json

import pytest

from conftest import assert_same, run_cli, sharc


def test_case_study_equals_cli(cli, tmp_path):
    out = tmp_path / "cli"
    ref = json.loads(run_cli(cli, "case-study", "--users", "1", "--trials", "1", "--plant", "ideal", "--out", str(out),
                             "--json").stdout)
    ours = sharc.sim.case_study(users=1, trials=1, plant="ideal")
    # Every key and number of summary.json (the case study is deterministic).
    assert_same(ours, ref, "summary")
    # The six actions of one trial, in both modes.
    assert ours["shared"]["tasks_attempted"] == 6 and ours["passive"]["tasks_attempted"] == 6
    assert ours["passive"]["force_mean"] > 0.0


def test_case_study_keywords_are_the_section(tmp_path):
    with pytest.raises(sharc.ConfigError) as info:
        sharc.sim.case_study(users=1, trials=1, plant="ideal", goal_tolerence=0.03)
    assert info.value.field == "case_study.goal_tolerence" and "unknown key" in str(info.value)
    with pytest.raises(sharc.ConfigError) as info:
        sharc.sim.case_study(users=0, plant="ideal")
    assert info.value.field == "case_study.users"
    with pytest.raises(sharc.ConfigError, match=r"^case_study.goal_tolerance: must be in \(0, 0.2\)"):
        sharc.sim.case_study(users=1, trials=1, plant="ideal", goal_tolerance=0.5)
    with pytest.raises(TypeError, match=r"users: expected an integer in range, got 1099511627776"):
        sharc.sim.case_study(users=2**40, plant="ideal")
    with pytest.raises(TypeError, match=r"seed: expected an integer in range, got -1"):
        sharc.sim.case_study(seed=-1, plant="ideal")
    with pytest.raises(ValueError, match="'lego' is not one of mujoco, ideal"):
        sharc.sim.case_study(plant="lego")
    with pytest.raises(sharc.ConfigError, match="^safety.force_limit"):
        sharc.sim.case_study({"safety": {"force_limit": -1.0}}, plant="ideal")


def test_case_study_config_object_and_logs(tmp_path):
    # A sharc.Config carries the core's sections; the same defaults give the same run as None.
    a = sharc.sim.case_study(sharc.Config(), users=1, trials=1, plant="ideal", out=tmp_path / "logs")
    b = sharc.sim.case_study(None, users=1, trials=1, plant="ideal")
    assert a["shared"] == b["shared"] and a["config"]["config"] == "<Config>"
    assert any((tmp_path / "logs").iterdir())


def test_case_study_modes_and_prediction():
    s = sharc.sim.case_study(users=1, trials=1, plant="ideal", modes=["passive", "shared"], prediction="both")
    assert s["config"]["modes"] == ["passive", "shared_paper", "shared_belief"]
    assert {"passive", "shared_paper", "shared_belief"} <= set(s)
    with pytest.raises(ValueError, match="flying"):
        sharc.sim.case_study(plant="ideal", modes=["flying"])
    with pytest.raises(ValueError, match="'vote' is not one of paper, belief, both"):
        sharc.sim.case_study(plant="ideal", prediction="vote")


def test_case_study_baselines_and_tank(cli, tmp_path):
    # The variable-admittance baselines and the tank override, as `sharc case-study --modes ... --tank off`.
    ref = json.loads(run_cli(cli, "case-study", "--users", "1", "--trials", "1", "--plant", "ideal", "--modes",
                             "variable_duchaine,variable_lecours", "--tank", "off", "--out", str(tmp_path / "cli"),
                             "--json").stdout)
    ours = sharc.sim.case_study(users=1, trials=1, plant="ideal", modes=["variable_duchaine", "variable_lecours"],
                                tank="off")
    assert_same(ours, ref, "summary")
    assert ours["config"]["tank"] is False
    assert ours["variable_lecours"]["tank_depletions"] == 0
    assert ours["variable_duchaine"]["energy_injected"]["actions"] == 6
    with pytest.raises(ValueError, match="'maybe' is not one of on, off"):
        sharc.sim.case_study(plant="ideal", tank="maybe")
