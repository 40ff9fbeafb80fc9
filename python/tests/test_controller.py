"""Controller.update and the candidate calls: physics the admittance predicts, refusals, enums."""

import math
import os
import re

import pytest

from conftest import SOURCE_DIR, np, sharc

# Pure admittance (shared control off, no model) with the force reaching Eq. 6 unchanged: no taring,
# low-pass or deadband.
PLAIN = {
    "wrench": {"tare_samples": 0, "lowpass_cutoff": 0.0, "force_deadband": 0.0},
    "shared": {"enabled": False},
}


def run_constant_force(controller, force, seconds, start=(0.5, 0.0, 0.4), settle=0.3, dt=0.001):
    """Hands off for `settle` s (the start-up release check), then `force` [N] for `seconds`; the robot
    follows its command (ideal). Returns the last output."""
    position = np.array(start)
    out = None
    for k in range(int(round((settle + seconds) / dt))):
        f = [0.0, 0.0, 0.0] if k * dt < settle else force
        out = controller.update(position, f, dt=dt)
        position = out.position
    return out


def test_free_motion_speed_is_force_over_damping():
    # Eq. 6 with X_d' = X_d'' = 0: M v' = F - D v, so the speed settles at F / D (0.1 m/s for 25.5 N and
    # D = 255 N s/m); the time constant M / D = 39 ms, so after 2 s the transient is e^-51 of it.
    controller = sharc.Controller(PLAIN)
    out = run_constant_force(controller, [25.5, 0.0, 0.0], 2.0)
    assert out.status == sharc.Status.OK and out.mode == sharc.Mode.PASSIVE
    np.testing.assert_allclose(out.velocity, [0.1, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(out.force, [25.5, 0.0, 0.0], atol=1e-12)
    assert out.position[0] == pytest.approx(0.5 + 0.1 * 2.0 - 0.1 * 10.0 / 255.0, abs=2e-4)
    # Twice the damping, half the speed.
    d = dict(PLAIN, admittance={"damping": [510.0, 510.0, 510.0]})
    out = run_constant_force(sharc.Controller(d), [0.0, 25.5, 0.0], 2.0)
    np.testing.assert_allclose(out.velocity, [0.0, 0.05, 0.0], atol=1e-12)


def test_speed_limit_holds():
    # 100 N would be 0.39 m/s; safety.max_velocity is 0.25 m/s.
    out = run_constant_force(sharc.Controller(PLAIN), [100.0, 0.0, 0.0], 1.0, start=(0.3, 0.0, 0.4))
    assert np.linalg.norm(out.velocity) == pytest.approx(0.25, abs=1e-9)
    assert out.saturated and out.counters["saturated_cycles"] > 0


def test_start_up_release_and_overload_status():
    controller = sharc.Controller(PLAIN)
    # A push from the first cycle: the start-up check refuses to activate.
    out = controller.update([0.5, 0.0, 0.4], [10.0, 0.0, 0.0])
    assert out.status == sharc.Status.AWAITING_RELEASE and out.mode == sharc.Mode.HOLD
    assert isinstance(out.status, sharc.Status) and out.latch == sharc.Latch.AWAITING_RELEASE
    out = run_constant_force(controller, [0.0, 0.0, 0.0], 0.1)
    assert out.status == sharc.Status.OK
    # Above safety.force_limit (140 N): protective stop.
    out = controller.update(out.position, [200.0, 0.0, 0.0])
    assert out.status == sharc.Status.PROTECTIVE_STOP and out.counters["protective_stops"] == 1


def test_update_equals_replay(sample_stream, default_model):
    # The single-cycle path and the replay loop give the same numbers for the same inputs.
    a = sharc.Controller(None, default_model)
    out = a.replay(sample_stream)
    b = sharc.Controller(None, default_model)
    t = sample_stream["t"]
    for i in range(0, 600):
        o = b.update([sample_stream[k][i] for k in "xyz"], [sample_stream[k][i] for k in ("fx", "fy", "fz")],
                     dt=None if i == 0 else t[i] - t[i - 1])
        np.testing.assert_array_equal(o.position, out["position"][i])
        np.testing.assert_array_equal(o.posteriors, out["posteriors"][i])
        assert o.status == out["status"][i] and o.mode == out["mode"][i]


def test_bad_inputs_raise():
    controller = sharc.Controller(PLAIN)
    with pytest.raises(ValueError, match=r"^force\[1\] is nan"):
        controller.update([0.5, 0.0, 0.4], [0.0, math.nan, 0.0])
    with pytest.raises(ValueError, match=r"^position: expected an array of shape \(3,\), got \(2,\)"):
        controller.update([0.5, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"orientation: quaternion \[x, y, z, w\] has norm 2"):
        controller.update([0.5, 0.0, 0.4], [0.0, 0.0, 0.0], orientation=[0.0, 0.0, 0.0, 2.0])
    with pytest.raises(ValueError, match="dt is not finite"):
        controller.update([0.5, 0.0, 0.4], [0.0, 0.0, 0.0], dt=math.inf)
    with pytest.raises(ValueError, match=r"dt: must be > 0"):
        controller.update([0.5, 0.0, 0.4], [0.0, 0.0, 0.0], dt=-0.001)
    with pytest.raises(ValueError, match=r"sample_age: must be >= 0"):
        controller.update([0.5, 0.0, 0.4], [0.0, 0.0, 0.0], sample_age=-1.0)
    with pytest.raises(TypeError):
        controller.update("here", [0.0, 0.0, 0.0])
    # Nothing reached the controller: the first valid cycle is still its first.
    out = controller.update([0.5, 0.0, 0.4], [0.0, 0.0, 0.0])
    assert out.counters["cycles"] == 1 and out.counters["invalid_inputs"] == 0
    # Passed through on purpose, the core holds and says why.
    out = controller.update([0.5, 0.0, 0.4], [0.0, math.nan, 0.0], allow_invalid=True)
    assert out.status == sharc.Status.INVALID_INPUT and np.all(np.isfinite(out.position))
    assert out.counters["invalid_inputs"] == 1


def test_config_and_model_errors(default_model):
    with pytest.raises(sharc.ConfigError) as info:
        sharc.Controller({"motion": {"omega": 0.0}})
    assert info.value.field == "motion.omega" and str(info.value) == "motion.omega: must be > 0 [rad/s]"
    # A model whose class has no behaviour in intention.behaviours.
    with pytest.raises(sharc.ConfigError) as info:
        sharc.Controller({"intention": {"behaviours": {"opposite": "opposite"}}}, default_model)
    assert info.value.field.startswith("intention.behaviours")


def test_candidates_selection_and_clear():
    controller = sharc.Controller(PLAIN)
    run_constant_force(controller, [0.0, 0.0, 0.0], 0.05)
    with pytest.raises(ValueError, match="at most 32 candidates, got 33"):
        controller.set_candidates(np.full((33, 3), 0.5))
    with pytest.raises(ValueError, match=r"positions\[1, 2\] is nan"):
        controller.set_candidates([[0.5, 0.2, 0.3], [0.5, 0.1, math.nan]])
    with pytest.raises(ValueError, match="beyond 1000 m"):
        controller.set_candidates([[5000.0, 0.0, 0.0]])
    controller.set_candidates([[0.6, 0.2, 0.3], [0.6, -0.2, 0.3]])
    assert len(controller.candidates) == 2
    np.testing.assert_array_equal(controller.candidates[1]["position"], [0.6, -0.2, 0.3])
    with pytest.raises(IndexError, match="index 2 is not a candidate"):
        controller.select_target(2)
    controller.shared_enabled = True
    controller.select_target(1)
    out = controller.update([0.5, 0.0, 0.4], [0.0, 0.0, 0.0])
    assert out.selected_target == 1 and out.mode == sharc.Mode.ACTIVE
    np.testing.assert_array_equal(out.x_target, [0.6, -0.2, 0.3])
    controller.clear_target()
    out = controller.update(out.position, [0.0, 0.0, 0.0])
    assert out.selected_target == -1 and out.mode == sharc.Mode.IDLE


def test_enums_match_the_cli_text():
    assert [s.name.lower() for s in sharc.Status] == [
        "ok", "taring", "awaiting_release", "invalid_input", "stale_sensor", "protective_stop",
        "nonfinite_recovered", "tracking_error"]
    assert sharc.Mode(3) is sharc.Mode.PASSIVE and int(sharc.Behaviour.OPPOSITE) == 2


def table_rows(macro):
    """The field names of an X-macro table in include/sharc (the C++ declaration, read independently)."""
    for header in ("controller.hpp", "decision.hpp"):
        with open(os.path.join(SOURCE_DIR, "include", "sharc", header)) as f:
            text = f.read()
        start = text.find("#define " + macro + "(F)")
        if start >= 0:
            body = text[start:text.find("\n\n", start)]
            return re.findall(r"\bF\((\w+),", body)
    raise AssertionError(f"no table {macro}")


def test_output_has_a_property_for_every_field_of_the_table():
    fields = table_rows("SHARC_OUTPUT_FIELDS")
    assert "tank_level" in fields and "counters" in fields
    assert set(sharc.Output.FIELDS) | set(sharc.Output.EXCLUDED) == set(fields)
    assert all(reason for reason in sharc.Output.EXCLUDED.values())
    out = sharc.Controller().update([0.5, 0.0, 0.4], [0.0, 0.0, 0.0])
    for name, field in sharc.Output.FIELDS.items():
        assert field["description"] and field["attributes"], name
        for attribute in field["attributes"]:
            assert getattr(out, attribute) is not None, attribute
    assert out.tank_level >= 0.0 and out.tank_depleted is False and out.damping.shape == (3,)


def test_counters_are_every_counter_of_the_tables():
    out = sharc.Controller().update([0.5, 0.0, 0.4], [0.0, 0.0, 0.0])
    expected = table_rows("SHARC_CONTROLLER_COUNTERS") + table_rows("SHARC_DECISION_COUNTERS")
    assert len(expected) == 14 and "tank_depletions" in expected
    assert list(out.counters) == expected


def test_set_changes_the_running_controller_without_a_reset():
    # D 255 -> 100 while pushing: the speed follows F / D (0.078 -> 0.2 m/s for 20 N), the counters
    # go on, and a change the YAML refuses raises naming the field and changes nothing.
    controller = sharc.Controller(PLAIN)
    out = run_constant_force(controller, [0.0, 20.0, 0.0], 1.0, start=(0.5, -0.4, 0.4))
    np.testing.assert_allclose(out.velocity, [0.0, 20.0 / 255.0, 0.0], atol=1e-9)
    cycles = out.counters["cycles"]
    controller.set(damping=100.0)
    assert controller.live["admittance.damping"][0] == 255.0  # in force from the next update
    position = out.position
    for _ in range(2000):  # 20 time constants M / D
        out = controller.update(position, [0.0, 20.0, 0.0])
        position = out.position
    np.testing.assert_allclose(out.velocity, [0.0, 0.2, 0.0], atol=1e-9)
    assert out.counters["cycles"] == cycles + 2000
    assert out.counters["saturated_cycles"] == 0
    with pytest.raises(sharc.ConfigError) as info:
        controller.set({"admittance.damping[1]": -1.0})
    assert info.value.field == "admittance.damping[1]"
    with pytest.raises(sharc.ConfigError) as info:
        controller.set({"admittance.mass": 0.05})  # D tau / M = 100 * 0.001 / 0.05 >= 1
    assert info.value.field.startswith("admittance.damping")
    with pytest.raises(sharc.ConfigError) as info:
        controller.set(damping=150.0, max_velocity=1.0)  # all or none
    assert info.value.field == "safety.max_velocity"
    with pytest.raises(sharc.ConfigError):
        controller.set(stiffness=1.0)
    out = controller.update(position, [0.0, 20.0, 0.0])
    np.testing.assert_allclose(controller.live["admittance.damping"], [100.0, 100.0, 100.0])
    np.testing.assert_allclose(controller.live["admittance.mass"], [10.0, 10.0, 10.0])
    controller.set({"admittance.damping[0]": 255.0}, shared=False)
    out = controller.update(out.position, [0.0, 20.0, 0.0])
    np.testing.assert_allclose(controller.live["admittance.damping"], [255.0, 100.0, 100.0])
    assert controller.live["shared.enabled"] is False


def test_learned_places_are_shown_and_marked_among_the_candidates():
    # A session that starts with one learned place (promoted: 2 visits), beside one given candidate;
    # teaching adds the measured position at once, forgetting removes both learned ones.
    d = dict(PLAIN, targets={"source": "both", "candidates": [[0.5, 0.3, 0.4]],
                             "learned": [{"position": [0.6, -0.2, 0.35], "visits": 2, "idle": 0.0}]})
    controller = sharc.Controller(d)
    places = controller.learned_places
    assert len(places) == 1 and places[0]["visits"] == 2 and places[0]["promoted"] is True
    np.testing.assert_allclose(places[0]["position"], [0.6, -0.2, 0.35])
    assert [c["learned"] for c in controller.candidates] == [False, True]
    assert controller.teach_target() is False  # no measured pose yet
    out = controller.update([0.45, 0.1, 0.3], [0.0, 0.0, 0.0])
    assert [c["learned"] for c in out.candidates] == [False, True]
    assert controller.teach_target() is True
    assert len(controller.learned_places) == 2
    np.testing.assert_allclose(controller.learned_places[1]["position"], [0.45, 0.1, 0.3])
    assert [c["learned"] for c in controller.candidates] == [False, True, True]
    controller.forget_targets()
    assert controller.learned_places == []
    assert [c["learned"] for c in controller.candidates] == [False]
    # With the given targets only, a learned place is kept but never a candidate.
    given = sharc.Controller(dict(d, targets=dict(d["targets"], source="given")))
    assert [c["learned"] for c in given.candidates] == [False]
    assert len(given.learned_places) == 1
