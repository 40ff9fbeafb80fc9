"""sharc.Model and sharc.learn: the forward pass by hand, the features by hand, and train / evaluate /
generate equal to the CLI's on the same data."""

import json
import math

import pytest

from conftest import assert_same, np, run_cli, sharc


def forward(model, x):
    """The MLP of the model file in numpy: standardise, layers, softmax of the logits."""
    a = (np.atleast_2d(x) - model.input_mean) / model.input_std
    act = {"tanh": np.tanh, "relu": lambda v: np.maximum(v, 0.0), "sigmoid": lambda v: 1.0 / (1.0 + np.exp(-v)),
           "linear": lambda v: v}
    for layer in model.layers:
        a = act[layer["activation"]](a @ layer["weights"].T + layer["bias"])
    e = np.exp(a - a.max(axis=1, keepdims=True))
    return e / e.sum(axis=1, keepdims=True)


def test_default_model_posteriors_are_the_forward_pass(default_model):
    m = default_model
    assert m.num_inputs == 3 and m.class_names == ["accompany", "opposite", "coinciding", "coinciding_deviation"]
    assert list(m.feature_names) == list(sharc.FEATURE_NAMES)
    rng = np.random.default_rng(4)
    x = np.column_stack([rng.uniform(0, 30, 257), rng.uniform(0, math.pi, 257), rng.uniform(0, 0.5, 257)])
    p = m.predict_proba(x)
    assert p.shape == (257, 4)
    np.testing.assert_allclose(p.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(p, forward(m, x), atol=1e-12)
    np.testing.assert_array_equal(m.predict(x), p.argmax(axis=1))
    np.testing.assert_allclose(m.predict_proba(x[3]), p[3:4], atol=1e-15)  # one row
    np.testing.assert_array_equal(m.features(x), x)  # no direction memory: the inputs are the features


def test_model_errors(default_model, tmp_path):
    with pytest.raises(ValueError, match=r"X: expected an array of shape \(n, 3\), got \(4, 2\)"):
        default_model.predict_proba(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"X\[2, 1\] is nan"):
        default_model.predict_proba(np.array([[1, 1, 1], [1, 1, 1], [1, math.nan, 1]], dtype=float))
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "sharc-mlp", "version": 2}')
    with pytest.raises(sharc.InputError, match="bad.json"):
        sharc.Model.load(bad)
    with pytest.raises(sharc.InputError, match="cannot open for reading"):
        sharc.Model.load(tmp_path / "none.json")


def test_model_round_trip(default_model, tmp_path):
    path = tmp_path / "m.json"
    default_model.save(path)
    again = sharc.Model.load(path)
    x = np.array([[5.0, 0.3, 0.1], [12.0, 2.9, 0.02]])
    np.testing.assert_array_equal(again.predict_proba(x), default_model.predict_proba(x))
    assert sharc.Model.from_json(default_model.to_json()).class_names == default_model.class_names


def test_features_by_hand():
    start, end = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]
    f = sharc.features([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 1.0, 0.0]],
                       [[0.5, 0.3, 0.0], [0.5, 0.0, 0.0], [0.2, 0.0, 0.4], [0.0, 0.0, 0.0], [0.5, 0.0, 0.0]],
                       start, end)
    np.testing.assert_allclose(f[:, 0], [2.0, 3.0, 1.0, 0.0, math.sqrt(2.0)], atol=1e-15)       # ||F||
    np.testing.assert_allclose(f[:, 1], [0.0, math.pi / 2, math.pi, math.pi / 2, math.pi / 4], atol=1e-12)  # angle
    np.testing.assert_allclose(f[:, 2], [0.3, 0.0, 0.4, 0.0, 0.0], atol=1e-15)                # to C_p
    with pytest.raises(ValueError, match="x_c: expected 1 or 5 rows, got 2"):
        sharc.features(np.zeros((5, 3)), np.zeros((2, 3)), start, end)


@pytest.fixture(scope="module")
def generated(cli, tmp_path_factory):
    """A small dataset written by `sharc generate`, and read back as arrays."""
    path = tmp_path_factory.mktemp("learn") / "data.csv"
    run_cli(cli, "generate", "--users", "2", "--samples", "800", "--seed", "5", "--out", str(path), "--quiet")
    rows = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding=None)
    x = np.column_stack([rows["force_norm"], rows["angle"], rows["distance"]]).astype(float)
    return path, x, list(rows["label"]), rows["user"].astype(float), rows["t"].astype(float)


def test_generate_refuses_what_the_cli_refuses():
    with pytest.raises(ValueError, match=r"first_user: must be in \[0, 1000000000\]"):
        sharc.learn.generate(users=2, samples=800, first_user=2**31 - 10)
    with pytest.raises(ValueError, match=r"samples: must be at most 100000000"):
        sharc.learn.generate(users=2, samples=10**9)


def test_generate_equals_cli(generated):
    _, x, labels, user, t = generated
    d = sharc.learn.generate(users=2, samples=800, seed=5)
    assert d["X"].shape == (800, 3) and d["class_names"] == ["accompany", "opposite", "coinciding", "coinciding_deviation"]
    # The CLI writes the features with 9 significant digits.
    np.testing.assert_allclose(d["X"], x, rtol=1e-8, atol=1e-12)
    assert [d["class_names"][k] for k in d["y"]] == labels
    np.testing.assert_array_equal(d["user"], user)
    np.testing.assert_allclose(d["t"], t, atol=1e-6)
    other = sharc.learn.generate(users=2, samples=800, seed=6)
    assert not np.array_equal(other["X"], d["X"])
    with pytest.raises(ValueError, match="at least 4 per user"):
        sharc.learn.generate(users=2, samples=7)


def test_train_and_evaluate_equal_cli(cli, generated, tmp_path):
    path, x, labels, user, t = generated
    model_path = tmp_path / "m.json"
    run_cli(cli, "train", "--data", str(path), "--arch", "paper", "--epochs", "20", "--seed", "3", "--out",
            str(model_path), "--quiet")
    cli_model = sharc.Model.load(model_path)
    model = sharc.learn.train(x, labels, user=user, t=t, arch="paper", epochs=20, seed=3)
    assert model.class_names == cli_model.class_names
    for ours, theirs in zip(model.layers, cli_model.layers):
        np.testing.assert_allclose(ours["weights"], theirs["weights"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(ours["bias"], theirs["bias"], rtol=0, atol=1e-12)
    assert model.provenance["trainer"]["epochs_run"] == 20
    ref = json.loads(run_cli(cli, "evaluate", "--model", str(model_path), "--data", str(path), "--json").stdout)
    ours = sharc.learn.evaluate(model, x, labels, t=t, user=user)
    assert set(ref) - {"model", "data"} == set(ours)
    for key in set(ours):
        assert_same(ours[key], ref[key], key)
    assert ours["accuracy"] > 0.5  # four classes: chance is 0.25
    # Integer labels with class_names give the same model.
    k = [model.class_names.index(label) for label in labels]
    again = sharc.learn.train(x, np.array(k), class_names=model.class_names, user=user, t=t, arch="paper", epochs=20, seed=3)
    np.testing.assert_array_equal(again.layers[0]["weights"], model.layers[0]["weights"])


def test_memory_model_features_and_predict(generated):
    _, x, labels, user, t = generated
    model = sharc.learn.train(x, labels, user=user, t=t, epochs=5, seed=2)  # arch 'memory', as `sharc train`
    assert model.reads_direction_memory and model.num_inputs == 5
    inputs = model.features(x, t=t, user=user)
    assert inputs.shape == (800, 5)
    np.testing.assert_array_equal(inputs[:, :3], x)
    # The memory is the running mean of (cos, sin) of the angle: inside the unit disc.
    assert np.all(np.hypot(inputs[:, 3], inputs[:, 4]) <= 1.0 + 1e-12)
    assert model.predict_proba(inputs).shape == (800, len(model.class_names))
    with pytest.raises(ValueError, match="reads the direction memory"):
        model.predict_proba(x)
    with pytest.raises(ValueError, match="give t="):
        model.features(x)


def test_training_errors(generated):
    _, x, labels, user, t = generated
    with pytest.raises(ValueError, match=r"X: expected an array of shape \(n, 3\)"):
        sharc.learn.train(x[:, :2], labels, arch="paper")
    with pytest.raises(ValueError, match="799 labels for 800 rows"):
        sharc.learn.train(x, labels[:-1], arch="paper")
    bad = x.copy()
    bad[9, 0] = math.nan
    with pytest.raises(ValueError, match="row 9: features must be finite"):
        sharc.learn.train(bad, labels, arch="paper")
    bad = x.copy()
    bad[4, 1] = 4.0
    with pytest.raises(ValueError, match=r"row 4: angle must be in \[0, pi\] \[rad\]"):
        sharc.learn.train(bad, labels, arch="paper")
    with pytest.raises(ValueError, match="give class_names"):
        sharc.learn.train(x, np.zeros(800, dtype=int), arch="paper")
    with pytest.raises(ValueError, match="direction memory in time"):
        sharc.learn.train(x, labels)
    with pytest.raises(ValueError, match="'deep' is not one of paper"):
        sharc.learn.train(x, labels, arch="deep")
    with pytest.raises(ValueError, match="only one class"):
        sharc.learn.train(x, ["accompany"] * 800, arch="paper")
    with pytest.raises(ValueError, match="not a class of the model"):
        sharc.learn.evaluate(sharc.Model.default(), x, ["wave"] * 800, t=t)
