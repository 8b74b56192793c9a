"""Bad values raise ValueError with the C++ message; a fault in the loop is a returned Status."""

import math
import os
import pathlib

import numpy as np
import pytest

import grindforce as g


def cli_error(cli, *args):
    """The message after 'grindforce: error: ' the command line prints for a bad input."""
    done = cli(*args, check=False)
    assert done.returncode != 0
    prefix = "grindforce: error: "
    line = done.stderr.strip().splitlines()[-1]
    assert line.startswith(prefix), done.stderr
    return line[len(prefix):]


def test_impedance_params_raise_the_cpp_message():
    with pytest.raises(ValueError) as e:
        g.ImpedanceParams(sigma=1.5)
    assert str(e.value) == "ImpedanceParams.sigma = 1.5 is out of range: must satisfy 0 < sigma < 1"
    with pytest.raises(ValueError, match=r"^ImpedanceParams\.m = 0 is out of range"):
        g.ImpedanceParams(m=0.0)
    # a field the law does not read is not checked, as in C++
    assert g.ImpedanceParams(law=g.ImpedanceLaw.cic, sigma=1.5, use_ntd=False).sigma == 1.5
    with pytest.raises(TypeError, match="unknown field 'sigmaa'"):
        g.ImpedanceParams(sigmaa=0.1)
    with pytest.raises(TypeError):
        g.ImpedanceParams(m="heavy")


def test_a_bad_override_raises_what_the_command_line_prints(cli, tmp_path):
    for key, value in [("controllers.dpavic.sigma", 1.5), ("plant.environment.stiffness", -3.0),
                       ("controllers.dpavic.nosuchkey", 1.0)]:
        expected = cli_error(cli, "simulate", "paper-6.1-flat", "--out", tmp_path, f"--set={key}={value!r}")
        with pytest.raises(ValueError) as e:
            g.load_scenario("paper-6.1-flat", {key: value})
        assert str(e.value) == expected


def test_an_unstable_loop_is_refused_with_the_command_lines_message(cli, tmp_path):
    sets = {"plant.environment.stiffness": 1e6}
    expected = cli_error(cli, "simulate", "paper-6.1-flat", "--controller", "dpavic", "--out", tmp_path,
                         "--set=plant.environment.stiffness=1e6")
    scenario = g.load_scenario("paper-6.1-flat", sets)
    with pytest.raises(ValueError) as e:
        g.simulate(scenario, "dpavic")
    assert str(e.value) == expected
    assert g.stability_refusal(scenario, "dpavic") == expected
    # allowed, it runs
    assert len(g.simulate(scenario, "dpavic", allow_unstable=True)) == scenario.samples


def test_unknown_controller_bad_range_and_bad_shapes_raise():
    scenario = g.load_scenario("paper-6.1-flat")
    with pytest.raises(ValueError, match=r"no controller 'pid' in this scenario \(it has: cic, avic, dpavic\)"):
        g.simulate(scenario, "pid")
    with pytest.raises(ValueError, match="stiffness_range"):
        g.stability(scenario, "dpavic", stiffness_range=(1e6, 10.0))
    c = g.ImpedanceController(g.ImpedanceParams())
    with pytest.raises(ValueError, match="equal length"):
        c.run(np.zeros(3), np.zeros(4))
    with pytest.raises(ValueError, match="1-D"):
        c.run(np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="unknown series 'x'"):
        c.run(np.zeros(2), np.zeros(2), outputs=["dx", "x"])
    with pytest.raises(ValueError, match=r"LoopPlant\.stiffness|stiffness = 0"):
        g.LoopPlant(stiffness=0.0)
    with pytest.raises(ValueError, match="TrackingDifferentiator|h"):
        g.TrackingDifferentiator(r=100.0, h=1e-4, ts=1e-3)


def test_calibration_inputs_raise():
    poses = g.synthesize_poses(g.GravityParams.paper(), g.suggest_poses(8, 60.0))
    with pytest.raises(ValueError, match=r"shape \(N, 10\)"):
        g.calibrate(poses[:, :9])
    bad = poses.copy()
    bad[2, 5] = math.nan
    with pytest.raises(ValueError, match=r"row 2, column 5 'fy'"):
        g.calibrate(bad)
    bad = poses.copy()
    bad[1, 0] *= 1.1
    with pytest.raises(ValueError, match="row 1: the quaternion's norm"):
        g.calibrate(bad)
    # too few poses: the C++ identification's own message
    with pytest.raises(ValueError, match="3"):
        g.calibrate(poses[:2])
    with pytest.raises(ValueError):
        g.suggest_poses(2, 60.0)
    with pytest.raises(ValueError):
        g.suggest_poses(10, 0.0)


def test_a_fault_in_the_loop_is_a_status_and_the_command_is_held():
    c = g.ImpedanceController(g.ImpedanceParams())
    assert c.step(10.0, 0.0) == g.Status.ok
    held = c.command_offset
    assert c.step(math.nan, 0.0) == g.Status.non_finite_input
    assert c.command_offset == held
    out = c.run(np.array([10.0, math.inf, 10.0]), np.zeros(3))
    assert list(out["status"]) == [int(g.Status.ok), int(g.Status.non_finite_input), int(g.Status.ok)]
    assert out["dx"][1] == out["dx"][0]
    comp = g.GravityCompensator(g.GravityParams.paper())
    status, contact = comp.compensate(np.zeros(6), [0.5, 0.5, 0.5, 0.5 * 1.01])
    assert status == g.Status.input_out_of_range and contact is None


def test_a_non_utf8_path_says_the_argument_is_not_utf8():
    # load_scenario(b"\xff\xfe") raised ValueError('')
    with pytest.raises(ValueError) as e:
        g.load_scenario(b"\xff\xfe")
    assert str(e.value) == ("load_scenario: name_or_path: b'\\xff\\xfe' is not UTF-8 text (byte 0xff at offset 0); "
                            "grindforce takes scenario names and paths as UTF-8")
    # the same bytes through os.fsdecode: a str with surrogates
    with pytest.raises(ValueError, match=r"name_or_path: '/tmp/\\udcff\.yaml' is not UTF-8 text: the character "
                                         r"U\+DCFF at index 5 is a surrogate"):
        g.load_scenario(os.fsdecode(b"/tmp/\xff.yaml"))
    with pytest.raises(ValueError, match=r"override 'duration': '\\udcfe' is not UTF-8 text"):
        g.load_scenario("paper-6.1-flat", {"duration": "\udcfe"})
    with pytest.raises(TypeError, match="name_or_path: expected a str, bytes or os.PathLike, got int"):
        g.load_scenario(3)
    # a path-like and UTF-8 bytes are paths as any other
    path = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "paper-6.1-flat.yaml"
    assert g.load_scenario(path).name == g.load_scenario(os.fsencode(path)).name == "paper-6.1-flat"


def test_a_non_utf8_scenario_file_says_where_it_is_not_utf8(tmp_path):
    # a key or a name that is not UTF-8 raised ValueError('')
    text = (pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "paper-6.1-flat.yaml").read_bytes()
    # an unknown key the loader quotes, and a name it would load: both in Latin-1
    named = text.replace(b"\nname: ", b"\nname: caf\xe9", 1)
    for content, at in [(text + b"extra\xff: 1\n", len(text) + 5), (named, named.index(b"caf\xe9") + 3)]:
        path = tmp_path / "latin1.yaml"
        path.write_bytes(content)
        line = content[:at].count(b"\n") + 1
        column = at - content.rfind(b"\n", 0, at)
        with pytest.raises(ValueError) as e:
            g.load_scenario(str(path))
        assert str(e.value) == (f"{path}: the file is not UTF-8 text: byte 0x{content[at]:02x} at line {line}, "
                                f"column {column} (a scenario is YAML, which is UTF-8; save the file as UTF-8)")

