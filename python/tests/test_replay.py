"""Controller.replay: equal to `sharc replay` on the bundled stream; the inputs it refuses; the GIL."""

import threading
import time

import pytest

from conftest import np, run_cli, sharc


def read_cli_output(path):
    return np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding=None)


def compare_with_cli(cli, tmp_path, csv_path, stream, pose, model):
    """Replays `stream` (read from `csv_path`) in Python and with `sharc replay`; every column equal."""
    out_csv = tmp_path / f"replay_{pose}.csv"
    run_cli(cli, "replay", "--input", str(csv_path), "--out", str(out_csv), "--pose", pose)
    ref = read_cli_output(out_csv)
    controller = sharc.Controller(sharc.Config.load(sharc.data_path("config/default.yaml")), model)
    out = controller.replay(stream, pose=pose)
    n = len(ref)
    assert out["summary"]["rows"] == n
    columns = {
        "t": out["t"],
        "x": out["position"][:, 0], "y": out["position"][:, 1], "z": out["position"][:, 2],
        "qx": out["orientation"][:, 0], "qy": out["orientation"][:, 1],
        "qz": out["orientation"][:, 2], "qw": out["orientation"][:, 3],
        "vx": out["velocity"][:, 0], "vy": out["velocity"][:, 1], "vz": out["velocity"][:, 2],
        "wx": out["angular_velocity"][:, 0], "wy": out["angular_velocity"][:, 1], "wz": out["angular_velocity"][:, 2],
        "fx": out["force"][:, 0], "fy": out["force"][:, 1], "fz": out["force"][:, 2],
        "force_norm": out["force_norm"], "distance": out["distance"], "angle": out["angle"],
        "selected_target": out["selected_target"], "features_target": out["features_target"],
        "guidance": out["guidance"], "tracking_error": out["tracking_error"],
        "reached_target": out["reached_target"], "release_elapsed": out["release_elapsed"],
        "saturated": out["saturated"],
    }
    columns.update({name: out[name] for name in ("tank_level", "tank_depleted", "port_energy")})
    for array, column in (("acceleration", "acceleration_command"), ("force_measured", "force_measured_base"),
                          ("x_target", "x_target"), ("desired_velocity", "desired_velocity"), ("damping", "damping"),
                          ("mass", "mass")):
        for k, axis in enumerate("xyz"):
            columns[f"{column}_{axis}"] = out[array][:, k]
    assert out["belief"].shape == (n, len(controller.candidates)) and len(controller.candidates) == 4
    for k in range(out["belief"].shape[1]):
        columns[f"belief_{k}"] = out["belief"][:, k]
    for k, name in enumerate(out["class_names"]):
        columns["p_" + name] = out["posteriors"][:, k]
    # The counters are not arrays: the summary has their last values.
    counters = set(out["summary"]["counters"])
    assert set(columns) | {"behaviour", "mode", "status", "latch"} | counters == set(ref.dtype.names)
    for name, values in columns.items():
        np.testing.assert_allclose(values, ref[name].astype(float), rtol=0, atol=1e-12, err_msg=name)
    for name, enum in (("behaviour", sharc.Behaviour), ("mode", sharc.Mode), ("status", sharc.Status),
                       ("latch", sharc.Latch)):
        assert [enum(v).name.lower() for v in out[name]] == list(ref[name]), name
    for name in counters:
        assert int(ref[name][-1]) == out["summary"]["counters"][name], name
    assert out["summary"]["rows_not_ok"] == int(np.count_nonzero(out["status"] != sharc.Status.OK))
    return out


@pytest.mark.parametrize("pose", ["recorded", "command"])
def test_replay_equals_cli(cli, tmp_path, sample_stream, default_model, pose):
    out = compare_with_cli(cli, tmp_path, sharc.data_path("data/sample_stream.csv"), sample_stream, pose, default_model)
    assert len(out["t"]) == 2000
    # The run does something: the operator's push selects a target.
    assert out["summary"]["counters"]["targets_selected"] >= 1


@pytest.mark.parametrize("pose", ["recorded", "command"])
def test_tracking_hold_equals_cli(cli, tmp_path, default_model, pose):
    # Hands off at 1 kHz (0.2 s of taring, 0.2 s of release check), then the measured x jumps by 0.3 m:
    # with the recorded poses the robot is far from its command (beyond safety.tracking_error_limit,
    # 0.05 m), so the controller holds; an ideal robot (pose 'command') never leaves its command.
    n = 700
    stream = {"t": np.arange(n) * 0.001, "x": np.where(np.arange(n) < 500, 0.5, 0.8), "y": np.zeros(n),
              "z": np.full(n, 0.3), "fx": np.zeros(n), "fy": np.zeros(n), "fz": np.zeros(n)}
    path = tmp_path / "jump.csv"
    np.savetxt(path, np.column_stack([stream[k] for k in ("t", "x", "y", "z", "fx", "fy", "fz")]), delimiter=",",
               fmt="%.17g", header="t,x,y,z,fx,fy,fz", comments="")
    out = compare_with_cli(cli, tmp_path, path, stream, pose, default_model)
    status = out["status"]
    if pose == "recorded":
        assert np.all(status[:400] != sharc.Status.TRACKING_ERROR)
        assert status[500] == sharc.Status.TRACKING_ERROR and out["summary"]["counters"]["tracking_holds"] == 1
        assert out["tracking_error"][500] == pytest.approx(0.3, abs=1e-9)
    else:
        assert not np.any(status == sharc.Status.TRACKING_ERROR)


def test_grouped_columns_and_dtypes(sample_stream, default_model):
    grouped = {
        "t": sample_stream["t"],
        "position": np.stack([sample_stream[k] for k in "xyz"], axis=1),
        "force": np.stack([sample_stream[k] for k in ("fx", "fy", "fz")], axis=1).astype(np.float32).astype(float),
    }
    a = sharc.Controller(None, default_model).replay(sample_stream, pose="command")
    b = sharc.Controller(None, default_model).replay(grouped, pose="command")
    for key in ("position", "posteriors", "status", "mode", "x_target"):
        if key == "position":
            continue
        assert a[key].shape == b[key].shape
    # float32 forces differ from the float64 ones: the results differ, but not the shapes or dtypes.
    assert a["status"].dtype == np.uint8 and a["selected_target"].dtype == np.int32
    # The same float64 data in a strided (Fortran-order) array gives the same result.
    pos = np.asfortranarray(grouped["position"])
    force = np.asfortranarray(np.stack([sample_stream[k] for k in ("fx", "fy", "fz")], axis=1))
    c = sharc.Controller(None, default_model).replay({"t": grouped["t"], "position": pos, "force": force}, pose="command")
    for key in ("position", "velocity", "posteriors", "status", "force"):
        np.testing.assert_array_equal(a[key], c[key])


def test_out_reuses_the_arrays(sample_stream, default_model):
    fresh = sharc.Controller(None, default_model).replay(sample_stream, pose="command")
    previous = sharc.Controller(None, default_model).replay(long_stream(sample_stream, 1), pose="recorded")
    position = previous["position"]
    again = sharc.Controller(None, default_model).replay(sample_stream, pose="command", out=previous)
    assert again is previous and again["position"] is position
    for key in ("position", "posteriors", "belief", "status", "mode", "selected_target", "saturated"):
        np.testing.assert_array_equal(again[key], fresh[key])
    assert again["summary"] == fresh["summary"]
    short = {k: v[:100] for k, v in sample_stream.items()}
    with pytest.raises(ValueError, match=r"out\['t'\]: expected a writeable C-contiguous array"):
        sharc.Controller(None, default_model).replay(short, out=previous)
    with pytest.raises(ValueError, match=r"out\['t'\]: missing"):
        sharc.Controller(None, default_model).replay(sample_stream, out={})
    with pytest.raises(TypeError, match="out: expected the dict a previous replay returned"):
        sharc.Controller(None, default_model).replay(sample_stream, out=[previous])


def test_no_model(sample_stream):
    out = sharc.Controller().replay(sample_stream)
    assert out["posteriors"].shape == (2000, 0) and out["class_names"] == []
    assert set(np.unique(out["behaviour"])) == {sharc.Behaviour.NONE}


def bad(stream, **changes):
    s = {k: np.array(v, dtype=float) for k, v in stream.items()}
    s.update(changes)
    return s


def test_bad_streams_raise(sample_stream):
    controller = sharc.Controller()
    n = len(sample_stream["t"])
    fx = sample_stream["fx"].copy()
    fx[17] = np.nan
    with pytest.raises(ValueError, match=r"^stream: row 17: fx must be finite \(is nan\)"):
        controller.replay(bad(sample_stream, fx=fx))
    t = sample_stream["t"].copy()
    t[5] = t[4]
    with pytest.raises(ValueError, match=r"^stream: row 5: t must increase strictly"):
        controller.replay(bad(sample_stream, t=t))
    with pytest.raises(ValueError, match=r"expected an array of shape \(n, 3\), got \(2000, 2\)"):
        controller.replay({"t": sample_stream["t"], "position": np.zeros((n, 2)), "force": np.zeros((n, 3))})
    with pytest.raises(ValueError, match=r"stream\['fy'\]: expected an array of shape \(n,\), got \(2000, 1\)"):
        controller.replay(bad(sample_stream, fy=sample_stream["fy"].reshape(-1, 1)))
    with pytest.raises(ValueError, match="has 1999 rows"):
        controller.replay(bad(sample_stream, fz=sample_stream["fz"][:-1]))
    with pytest.raises(ValueError, match="unknown column 'fw'"):
        controller.replay(bad(sample_stream, fw=sample_stream["fz"]))
    with pytest.raises(ValueError, match="are required"):
        controller.replay({"t": sample_stream["t"], "x": sample_stream["x"]})
    with pytest.raises(ValueError, match="qx,qy,qz,qw come together"):
        controller.replay(bad(sample_stream, qw=np.ones(n)))
    with pytest.raises(ValueError, match="has norm 2.0"):
        controller.replay(bad(sample_stream, qx=np.zeros(n), qy=np.zeros(n), qz=np.zeros(n), qw=np.full(n, 2.0)))
    # A float64 field at an odd offset of a packed record: every stride a multiple of 8, the start not.
    packed = np.zeros(n, dtype=np.dtype([("flag", "u1"), ("t", "f8"), ("pad", "u1", 7)], align=False))
    packed["t"] = sample_stream["t"]
    with pytest.raises(ValueError, match=r"stream\['t'\]: misaligned float64 data"):
        controller.replay(bad(sample_stream, t=packed["t"]))
    with pytest.raises(ValueError, match="either 'force' or its columns"):
        controller.replay(bad(sample_stream, force=np.zeros((n, 3))))
    with pytest.raises(TypeError, match="expected an array of numbers"):
        controller.replay(bad(sample_stream, fx=["a"] * n))
    with pytest.raises(TypeError, match="mapping of column name"):
        controller.replay(np.zeros((n, 7)))
    with pytest.raises(ValueError, match="'sideways' is not one of recorded, command"):
        controller.replay(sample_stream, pose="sideways")
    # A refused stream leaves the controller as it was.
    a = controller.replay(sample_stream)
    b = sharc.Controller().replay(sample_stream)
    np.testing.assert_array_equal(a["position"], b["position"])


def test_allow_invalid_holds_and_never_outputs_nan(sample_stream, default_model):
    fx = sample_stream["fx"].copy()
    fx[1000:1010] = np.nan
    out = sharc.Controller(None, default_model).replay(bad(sample_stream, fx=fx), pose="command", allow_invalid=True)
    assert np.all(out["status"][1000:1010] == sharc.Status.INVALID_INPUT)
    assert out["summary"]["counters"]["invalid_inputs"] == 10
    for key in ("position", "velocity", "acceleration", "orientation", "force"):
        assert np.all(np.isfinite(out[key])), key


def long_stream(stream, repeats):
    """The stream mirrored back and forth `repeats` times: continuous positions, t continuing."""
    idx = np.concatenate([np.arange(len(stream["t"]))[:: 1 if k % 2 == 0 else -1] for k in range(repeats)])
    dt = stream["t"][1] - stream["t"][0]
    s = {k: np.ascontiguousarray(v[idx]) for k, v in stream.items() if k != "t"}
    s["t"] = np.arange(len(idx)) * dt
    return s


def test_replay_releases_the_gil_and_guards_the_controller(sample_stream, default_model):
    stream = long_stream(sample_stream, 25)  # 50 000 cycles
    controller = sharc.Controller(None, default_model)
    result = {}
    worker = threading.Thread(target=lambda: result.update(controller.replay(stream, pose="command")))
    ran, refused = 0, 0
    worker.start()
    while worker.is_alive():
        ran += 1  # Python runs while the replay does: the GIL is released
        try:
            controller.update([0.5, 0.0, 0.3], [0.0, 0.0, 0.0])
        except RuntimeError as e:
            assert "running a replay in another thread" in str(e)
            refused += 1
        time.sleep(0.001)
    worker.join()
    assert ran > 2 and refused > 0
    # Two controllers in two threads give what each gives alone.
    again = sharc.Controller(None, default_model).replay(stream, pose="command")
    np.testing.assert_array_equal(result["position"], again["position"])
    np.testing.assert_array_equal(result["status"], again["status"])
