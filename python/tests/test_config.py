"""sharc.Config: every parameter through the tables, round trips, and the CLI's errors."""

import math
import os
import re

import pytest

from conftest import SOURCE_DIR, run_cli, sharc


def test_defaults_are_the_bundled_file():
    assert sharc.Config() == sharc.Config.load(sharc.data_path("config/default.yaml"))
    d = sharc.Config().to_dict()
    assert d["period"] == 0.001
    assert d["admittance"]["mass"] == [10.0, 10.0, 10.0]
    assert d["admittance"]["damping"] == [255.0, 255.0, 255.0]
    assert d["safety"]["force_limit"] == 140.0
    assert d["wrench"]["sensor_to_tool"] == [0.0, 0.0, 0.0, 1.0]
    assert d["targets"]["prediction"] in ("paper", "belief")
    assert d["intention"]["behaviours"]["opposite_deviation"] == "opposite"


def test_round_trip_is_exact():
    d = sharc.Config().to_dict()
    d["safety"]["force_limit"] = 100.0 / 3.0  # not a short decimal: must survive exactly
    d["admittance"]["damping"] = [100.0, 200.0, 100.0 + 1.0 / 3.0]
    d["targets"]["candidates"] = [[0.5, 0.1, 0.3], [0.4, -0.2, 0.35]]
    d["admittance"]["rotation_enabled"] = [True, False, True]
    d["shared"]["enabled"] = False
    d["admittance"]["law"] = "lecours"  # an enum, written back as its name
    d["tank"]["enabled"] = False
    c = sharc.Config.from_dict(d)
    back = c.to_dict()
    assert back == d
    assert back["safety"]["force_limit"] == 100.0 / 3.0
    assert sharc.Config.from_yaml(c.to_yaml()) == c
    assert sharc.Config.from_yaml(c.to_yaml(comments=False)) == c


def test_partial_dict_keeps_defaults():
    c = sharc.Config.from_dict({"safety": {"max_velocity": 0.1}})
    d = c.to_dict()
    assert d["safety"]["max_velocity"] == 0.1
    d["safety"]["max_velocity"] = 0.25
    assert d == sharc.Config().to_dict()
    assert sharc.Config.from_dict({}) == sharc.Config()


def test_every_parameter_is_covered(cli):
    # The dump of `sharc config` is the tables' text; Config.to_yaml() is the same writer on the same tables.
    out = run_cli(cli, "config", "--dump").stdout
    assert sharc.Config().to_yaml() in out
    # Every parameter of the core's tables is in docs/PARAMETERS.md and in to_dict().
    with open(os.path.join(SOURCE_DIR, "docs", "PARAMETERS.md")) as f:
        documented = set(re.findall(r"^\| `([a-z_.]+)` \|", f.read(), re.M))
    rows = sharc.Config.parameters()
    keys = {r["key"] for r in rows}
    assert len(rows) > 50 and keys <= documented
    d = sharc.Config().to_dict()
    for key in keys:
        node = d
        for part in key.split("."):
            node = node[part]
    force_limit = next(r for r in rows if r["key"] == "safety.force_limit")
    assert force_limit["unit"] == "N" and force_limit["value"] == 140.0 and "> 0" in force_limit["bounds"]


@pytest.mark.parametrize(
    "section, key, value, field, message",
    [
        ("safety", "force_limit", -1.0, "safety.force_limit", "safety.force_limit: must be > 0 [N]"),
        ("safety", "force_limit", "abc", "safety.force_limit", "safety.force_limit: 'abc' is not a number"),
        ("safety", "force_limt", 1.0, "safety.force_limt", "safety.force_limt: unknown key (expected one of: "),
        ("admittance", "mass", [10.0, 10.0], "admittance.mass", "admittance.mass: expected a list of 3 numbers"),
        ("targets", "prediction", "vote", "targets.prediction", "targets.prediction: 'vote' is not one of paper, belief"),
        ("wrench", "tare_samples", 1.5, "wrench.tare_samples", "wrench.tare_samples: '1.5' is not an integer"),
    ],
)
def test_bad_dict_raises_config_error_as_the_cli(cli, tmp_path, section, key, value, field, message):
    with pytest.raises(sharc.ConfigError) as info:
        sharc.Config.from_dict({section: {key: value}})
    e = info.value
    assert isinstance(e, ValueError) and isinstance(e, sharc.InputError)
    assert e.field == field
    assert str(e).startswith(message) and e.message == str(e)
    assert e.file is None and e.line is None
    # The same document as a YAML file: the CLI prints "sharc: error: file:line:column: <message>", and
    # Config.load raises with exactly that text.
    text = f"{section}:\n  {key}: {value!r}\n".replace("'", '"') if not isinstance(value, list) else \
        f"{section}:\n  {key}: {value}\n"
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    proc = run_cli(cli, "config", "--config", str(path), check=False)
    assert proc.returncode == 2
    with pytest.raises(sharc.ConfigError) as loaded:
        sharc.Config.load(path)
    assert proc.stderr.strip() == "sharc: error: " + str(loaded.value)
    assert loaded.value.file == str(path) and loaded.value.line == 2 and loaded.value.field == field
    assert str(loaded.value).endswith(e.message)


def test_nonfinite_and_structural_errors():
    with pytest.raises(sharc.ConfigError, match=r"^admittance.mass\[1\]: must be finite") as info:
        sharc.Config.from_dict({"admittance": {"mass": [10.0, math.nan, 10.0]}})
    assert info.value.field == "admittance.mass[1]"
    with pytest.raises(sharc.ConfigError, match="^safety: expected a mapping"):
        sharc.Config.from_dict({"safety": 5})
    with pytest.raises(sharc.ConfigError, match="^brakes: unknown section") as info:
        sharc.Config.from_dict({"brakes": {}})
    assert info.value.field == "brakes"
    # Checks across parameters (the core's validate()): release_force < force_limit.
    with pytest.raises(sharc.ConfigError) as info:
        sharc.Config.from_dict({"safety": {"release_force": 200.0}})
    assert info.value.field.startswith("safety.")
    with pytest.raises(TypeError, match="keys must be strings"):
        sharc.Config.from_dict({"safety": {1: 2}})
    with pytest.raises(TypeError, match="is not a configuration value"):
        sharc.Config.from_dict({"safety": {"force_limit": object()}})


def test_a_config_equals_only_configs():
    assert sharc.Config() == sharc.Config() and sharc.Config() != 3 and sharc.Config() != {"safety": {}}


def test_a_dict_that_contains_itself_raises():
    d = {}
    d["safety"] = d
    with pytest.raises(ValueError, match="nested more than 32 levels deep"):
        sharc.Config.from_dict(d)


def test_missing_file_and_yaml_syntax(tmp_path):
    with pytest.raises(sharc.InputError, match="cannot open for reading"):
        sharc.Config.load(tmp_path / "none.yaml")
    bad = tmp_path / "syntax.yaml"
    bad.write_text("safety: [1, 2\n")
    with pytest.raises(sharc.InputError, match="YAML syntax") as info:
        sharc.Config.load(bad)
    assert not isinstance(info.value, sharc.ConfigError) and info.value.line is not None
