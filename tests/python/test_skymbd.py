"""The Python module against the command line and against physics (ctest: python_module).

The environment gives SKYMBD_CLI (the built program) and SKYMBD_SOURCE_DIR; PYTHONPATH holds the
build tree's python/ directory.
"""

import math
import os
import subprocess
import warnings

import numpy as np
import pytest

import skymbd

CLI = os.environ["SKYMBD_CLI"]
SRC = os.environ["SKYMBD_SOURCE_DIR"]


def example(name):
    return os.path.join(SRC, "examples", name)


def cli_run(tmp_path, model, *args):
    out = tmp_path / "out.csv"
    p = subprocess.run([CLI, "run", model, "-o", str(out), "-q", *args], capture_output=True, text=True)
    columns, data = None, None
    if out.exists() and out.stat().st_size > 0:
        with open(out) as f:
            columns = f.readline().strip().split(",")
        data = np.genfromtxt(out, delimiter=",", skip_header=1, ndmin=2, missing_values="", filling_values=np.nan)
    return p, columns, data


def same_bits(a, b):
    """Equal to the last bit, NaN where the other is NaN (an empty CSV cell)."""
    return a.shape == b.shape and np.array_equal(np.isnan(a), np.isnan(b)) and np.array_equal(
        np.nan_to_num(a), np.nan_to_num(b))


# ---- results equal the command line's ---------------------------------------------------------

@pytest.mark.parametrize("name, args, kw", [
    ("chain7.yaml", [], {}),
    ("fourbar.yaml", [], {}),
    ("fourbar.yaml", ["--reactions", "--energy"], {"reactions": True, "energy": True}),
    ("chain7.yaml", ["--integrator", "dopri5", "--error-norm", "rms", "--rtol", "1e-9", "--t-end", "1"],
     {"integrator": "dopri5", "error_norm": "rms", "rtol": 1e-9, "t_end": 1.0}),
    ("fourbar.yaml", ["--solver", "conventional", "--t-end", "1"], {"solver": "conventional", "t_end": 1.0}),
])
def test_simulate_equals_cli_to_the_last_bit(tmp_path, name, args, kw):
    p, columns, data = cli_run(tmp_path, example(name), *args)
    assert p.returncode == 0, p.stderr
    r = skymbd.simulate(skymbd.load(example(name)), **kw)
    assert r.ok and r.columns == columns
    assert same_bits(r.data, data)
    assert r.data.flags["C_CONTIGUOUS"] and r.data.dtype == np.float64


def test_result_columns_and_pandas():
    r = skymbd.simulate(example("fourbar.yaml"), t_end=0.1)
    assert r.columns[:4] == ["t", "crank.x", "crank.y", "crank.phi"]
    assert np.shares_memory(r["crank.phi"], r.data)
    assert r.t[0] == 0.0 and r.t[-1] == pytest.approx(0.1)
    with pytest.raises(KeyError, match="crank.x"):
        r["crank.z"]
    pandas = pytest.importorskip("pandas")
    df = r.to_pandas()
    assert list(df.columns) == r.columns and len(df) == len(r)
    assert isinstance(df, pandas.DataFrame) and df["crank.phi"].iloc[-1] == r["crank.phi"][-1]


def test_model_written_and_read_back_is_the_same_model(tmp_path):
    m = skymbd.load(example("quick_return.yaml"))
    again = skymbd.parse(m.to_yaml(), "again")
    assert again.bodies == m.bodies and again.joints == m.joints and again.loads == m.loads
    assert same_bits(skymbd.simulate(again, t_end=0.3).data, skymbd.simulate(m, t_end=0.3).data)


# ---- models from dicts ---------------------------------------------------------------------------

def pendulum_dict(mass=2.0, length=1.0, gravity=(0.0, -9.81), angle=-math.pi / 2 + 0.3):
    return {
        "name": "pendulum",
        "gravity": list(gravity),
        "bodies": [{"name": "rod", "mass": mass, "inertia": mass * length ** 2 / 12,
                    "position": [0.5 * length * math.cos(angle), 0.5 * length * math.sin(angle)], "angle": angle}],
        "joints": [{"name": "pin", "type": "revolute", "body_i": "ground", "body_j": "rod",
                    "point_i": [0, 0], "point_j": [-0.5 * length, 0]}],
        "simulation": {"t_end": 1.0, "report_step": 0.01},
    }


def test_dict_is_the_yaml_model(tmp_path):
    d = pendulum_dict()
    path = tmp_path / "p.yaml"
    import json
    path.write_text(json.dumps(d))  # JSON is YAML
    a, b = skymbd.simulate(d), skymbd.simulate(skymbd.load(str(path)))
    assert same_bits(a.data, b.data)
    # numpy values in the dict
    d["bodies"][0]["position"] = np.array(d["bodies"][0]["position"])
    d["bodies"][0]["mass"] = np.float64(2.0)
    assert same_bits(skymbd.simulate(d).data, a.data)


def test_dict_errors_name_the_entry():
    d = pendulum_dict()
    d["bodies"][0]["mass"] = -1.0
    with pytest.raises(skymbd.ModelError) as e:
        skymbd.Model.from_dict(d)
    assert str(e.value).startswith("<dict>: bodies[0].mass: ") and "mass" in e.value.detail
    d = pendulum_dict()
    d["joints"][0]["body_j"] = "rood"
    with pytest.raises(skymbd.ModelError, match=r"^<dict>: joints\[0\]\.body_j: .*rod"):
        skymbd.from_dict(d)
    with pytest.raises(TypeError, match="bodies"):
        skymbd.from_dict({"name": "x", "bodies": [{"name": "b", "mass": object()}]})


# ---- errors: the command line's messages ---------------------------------------------------------

def test_file_errors_are_the_cli_messages(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(example("fourbar.yaml")).read().replace("mass: 3,", "mass: -3,"))
    p, _, _ = cli_run(tmp_path, str(bad))
    assert p.returncode == 2
    with pytest.raises(skymbd.ModelError) as e:
        skymbd.load(str(bad))
    assert isinstance(e.value, ValueError)
    assert "skymbd: " + str(e.value) == p.stderr.strip()
    assert e.value.file == str(bad) and e.value.line == 6 and e.value.column > 0
    assert str(e.value).startswith(f"{bad}:6:")


@pytest.mark.parametrize("args, kw", [
    (["--integrator", "rk4"], {"integrator": "rk4"}),
    (["--t-end", "1", "--fixed-step", "2"], {"t_end": 1.0, "fixed_step": 2.0}),
])
def test_setting_errors_are_the_cli_messages(tmp_path, args, kw):
    p, _, _ = cli_run(tmp_path, example("fourbar.yaml"), *args)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        skymbd.simulate(example("fourbar.yaml"), **kw)
    assert "skymbd: " + str(e.value) == p.stderr.strip().splitlines()[-1]


def test_names_the_command_line_checks_are_checked_too():
    # what CLI11 refuses on the command line, the library refuses by name
    with pytest.raises(ValueError, match="integrator 'nope'.*rkf45"):
        skymbd.simulate(example("fourbar.yaml"), integrator="nope")
    with pytest.raises(ValueError, match="solver"):
        skymbd.simulate(example("fourbar.yaml"), solver="nope")
    # options named as Python names them
    with pytest.raises(ValueError, match=r"fourbar.yaml: threads applies to the partitioned solver only \(add solver='partitioned'\)"):
        skymbd.simulate(example("fourbar.yaml"), threads=2)


def test_failed_run_keeps_its_rows(tmp_path):
    model = os.path.join(SRC, "tests", "models", "toggle_lock.yaml")
    p, columns, data = cli_run(tmp_path, model)
    assert p.returncode == 3
    with pytest.raises(skymbd.SimulationError) as e:
        skymbd.simulate(model)
    assert isinstance(e.value, RuntimeError)
    assert str(e.value) in p.stderr + p.stdout
    r = e.value.result
    assert not r.ok and r.columns == columns and same_bits(r.data, data) and len(r) > 5
    assert not skymbd.simulate(model, check=False).ok


def test_unknown_option_and_bad_state():
    with pytest.raises(TypeError, match="t_ned"):
        skymbd.Simulation(example("fourbar.yaml"), t_ned=1.0)
    a = skymbd.Analysis(example("fourbar.yaml"))
    with pytest.raises(ValueError, match="9 values"):
        a.acceleration(np.zeros(5), np.zeros(9))


# ---- analyses at a given state -------------------------------------------------------------------

def test_analysis_equals_the_run_at_its_reports():
    r = skymbd.simulate(example("fourbar.yaml"), t_end=0.2, reactions=True)
    a = skymbd.Analysis(example("fourbar.yaml"))
    nq = a.nq
    row = r.data[-1]
    q, qd, qdd = (np.array([row[1 + 9 * b + 3 * k + i] for b in range(nq // 3) for i in range(3)]) for k in range(3))
    got, lam = a.acceleration(q, qd, t=row[0])
    assert np.array_equal(got, qdd)
    react = a.reactions(q, qd, t=row[0])
    assert a.reaction_columns == r.columns[1 + 3 * nq:]
    assert np.array_equal(react, row[1 + 3 * nq:])
    # out arrays filled in place
    out_a, out_l = np.empty(nq), np.empty(a.nc)
    res = a.acceleration(q, qd, row[0], qdd=out_a, lam=out_l)
    assert res[0] is out_a and np.array_equal(out_a, qdd) and np.array_equal(out_l, lam)
    # the projections: a disturbed state back onto the constraints
    q2 = a.position(q + 1e-3)
    assert np.max(np.abs(q2 - q)) < 1e-2
    qd2 = a.velocity(q, qd + 0.1)
    g2, _ = a.acceleration(q2, a.velocity(q2, qd))
    assert np.all(np.isfinite(g2)) and np.all(np.isfinite(qd2))


def test_free_body_under_an_applied_force():
    # a free body (no joint): qdd = (g + F/m, tau/J)
    d = {"name": "free", "gravity": [0, -9.81],
         "bodies": [{"name": "b", "mass": 2.0, "inertia": 0.5, "position": [0, 0], "angle": 0}]}
    a = skymbd.Analysis(d)
    a.applied[:] = [4.0, 1.0, 3.0]
    qdd, _ = a.acceleration(np.zeros(3), np.zeros(3))
    assert qdd.tolist() == [2.0, 0.5 - 9.81, 6.0]


# ---- step by step --------------------------------------------------------------------------------

def test_steps_equal_a_fixed_step_run():
    r = skymbd.simulate(example("chain7.yaml"), t_end=0.1, report_step=0.01, integrator="rk4", fixed_step=0.01)
    sim = skymbd.Simulation(example("chain7.yaml"), step=0.01, integrator="rk4")
    nq = len(sim.q)
    for k in range(1, 11):
        sim.step()
        q = np.array([r.data[k, 1 + 9 * b + i] for b in range(nq // 3) for i in range(3)])
        assert np.max(np.abs(sim.q - q)) < 1e-13
    assert sim.t == pytest.approx(0.1) and sim.steps == 10
    with pytest.raises(ValueError):
        sim.q[0] = 1.0  # a read-only view


def test_set_state_projects_and_restarts():
    sim = skymbd.Simulation(example("fourbar.yaml"), step=1e-3, integrator="rk4")
    t0, q0, qd0 = sim.state()
    sim.step(n=50)
    sim.set_state(q0 + 1e-4, qd0, t=0.0)  # off the constraints: projected back
    assert np.max(np.abs(sim.q - q0)) < 1e-3 and sim.t == 0.0
    a = skymbd.Analysis(example("fourbar.yaml"))
    assert np.max(np.abs(a.position(np.array(sim.q), tol=1e-14) - sim.q)) < 1e-10
    sim.set_state(q0, qd0, t=0.0, project=False)  # the start state exactly: the same 50 steps again
    sim.step(n=50)
    again = skymbd.Simulation(example("fourbar.yaml"), step=1e-3, integrator="rk4")
    again.step(n=50)
    assert np.array_equal(sim.q, again.q)
    before = sim.state()
    bad = q0.copy()
    bad[4] = np.nan
    with pytest.raises(skymbd.AssemblyError, match="^set_state: .*not converge"):
        sim.set_state(bad, qd0)
    after = sim.state()  # the state is left as it was
    assert after[0] == before[0] and np.array_equal(after[1], before[1]) and np.array_equal(after[2], before[2])


def test_pd_controller_on_a_pinned_rod():
    """A rod pinned at one end in a horizontal plane (no gravity), its pin driven by a PD torque
    to an angle: J theta'' = -kp (theta - target) - kd theta', the closed form of a damped
    oscillator; the torque is held over each step of 1 ms."""
    m, L, kp, kd, target = 2.0, 1.0, 40.0, 6.0, 0.5
    d = pendulum_dict(mass=m, length=L, gravity=(0.0, 0.0), angle=0.0)
    J = m * L ** 2 / 3  # about the pin
    sim = skymbd.Simulation(d, step=1e-3, integrator="rk4")
    wn, zeta = math.sqrt(kp / J), kd / (2 * math.sqrt(kp * J))
    wd = wn * math.sqrt(1 - zeta ** 2)
    worst = 0.0
    while sim.t < 3.0 - 1e-12:
        theta, w = sim.q[2], sim.qd[2]
        sim.apply("rod", torque=-kp * (theta - target) - kd * w)
        sim.step()
        t = sim.t
        exact = target - target * math.exp(-zeta * wn * t) * (math.cos(wd * t) + zeta * wn / wd * math.sin(wd * t))
        worst = max(worst, abs(sim.q[2] - exact))
    assert worst < 2e-3  # the zero-order hold of the torque: O(h)
    assert abs(sim.q[2] - target) < 2e-3 and abs(sim.qd[2]) < 1e-2
    # the rod turns about the pin: its centre stays at L/2 from it
    assert math.hypot(sim.q[0], sim.q[1]) == pytest.approx(0.5 * L, abs=1e-10)
    # the pin's reaction: the rod's centre moves on a circle, so the pin pulls it inwards
    _, lam = sim.accelerations()
    assert len(sim.reactions()) == len(sim.reaction_columns)


def test_docs_python_example_runs():
    """docs/api.md's Python example, as a file (examples/python/pendulum.py)."""
    p = subprocess.run([os.environ.get("PYTHON", "python3"), os.path.join(SRC, "examples", "python", "pendulum.py")],
                       capture_output=True, text=True, env=dict(os.environ))
    assert p.returncode == 0, p.stderr
    assert "period" in p.stdout


def test_warnings_for_options_that_do_nothing():
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        skymbd.simulate(example("fourbar.yaml"), t_end=0.05, rtol=1e-6)
    assert any("rms norm" in str(x.message) for x in w)


def test_dict_values_that_are_not_numbers_name_their_entry():
    for value, what in [(float("nan"), "mass"), (float("inf"), "mass"), ("heavy", "mass"), ([1, 2], "mass")]:
        d = pendulum_dict()
        d["bodies"][0]["mass"] = value
        with pytest.raises(skymbd.ModelError, match=r"^<dict>: bodies\[0\]\.mass: "):
            skymbd.from_dict(d)
    d = pendulum_dict()
    d["bodies"][0]["position"] = [0.1]
    with pytest.raises(skymbd.ModelError, match=r"^<dict>: bodies\[0\]\.position"):
        skymbd.from_dict(d)
    with pytest.raises(TypeError, match="keys must be strings"):
        skymbd.from_dict({"name": "x", 3: 4})
    with pytest.raises(TypeError, match="not a list"):
        skymbd.from_dict([1, 2])


def test_ctrl_c_stops_a_run():
    import signal
    import threading
    import time
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        skymbd.simulate(skymbd.chain(200), t_end=1000.0, report_step=1.0)
    assert time.monotonic() - t0 < 30.0
    timer.join()


def test_per_state_reactions_leave_the_undetermined_ones_nan():
    # parallelogram5: a third parallel link, rows removed as redundant at the initial state
    f = os.path.join(SRC, "tests", "models", "parallelogram5.yaml")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = skymbd.simulate(f, t_end=0.1, reactions=True)
        a = skymbd.Analysis(f)
        sim = skymbd.Simulation(f)
    nq = a.nq
    row = r.data[-1]
    q = np.array([row[1 + 9 * b + i] for b in range(nq // 3) for i in range(3)])
    qd = np.array([row[1 + 9 * b + 3 + i] for b in range(nq // 3) for i in range(3)])
    ref = row[1 + 3 * nq:]
    assert np.isnan(ref).sum() > 0
    assert same_bits(a.reactions(q, qd, t=row[0]), ref)
    assert np.array_equal(np.isnan(sim.reactions()), np.isnan(ref))


def test_ctrl_c_stops_a_kinematic_run():
    import signal
    import threading
    import time
    threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
    t0 = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        skymbd.simulate(example("crank_rocker_driven.yaml"), t_end=2000.0, report_step=0.001)
    assert time.monotonic() - t0 < 20.0


def test_from_dict_names_and_paths():
    d = pendulum_dict()
    d["bodies"][0]["name"] = "rod\U0001F600"
    d["joints"][0]["body_j"] = "rod\U0001F600"
    assert skymbd.from_dict(d).bodies == ["rod\U0001F600"]
    d = pendulum_dict()
    del d["bodies"][0]["position"]
    with pytest.raises(skymbd.ModelError, match=r"^<dict>: bodies\[0\]: .*position"):
        skymbd.from_dict(d)
    d = pendulum_dict()
    d["bodies"][0]["position"] = [[0.5, 0.0]]
    with pytest.raises(skymbd.ModelError, match=r"^<dict>: bodies\[0\]\.position: "):
        skymbd.from_dict(d)


def test_simulation_settings_checks():
    d = pendulum_dict()
    d["simulation"]["t_end"] = 0.001
    sim = skymbd.Simulation(d, step=0.01)  # t_end is a whole run's, not a stepper's
    sim.step(n=5)
    assert sim.t == pytest.approx(0.05)
    with pytest.raises(ValueError, match="finite"):
        sim.set_state(sim.q, sim.qd, t=float("nan"))
    with pytest.raises(ValueError, match="t_end must be positive"):
        skymbd.simulate(example("fourbar.yaml"), t_end=-1.0)
    with pytest.raises(ValueError, match="threads must be 1 to 1024"):
        skymbd.simulate(example("fourbar.yaml"), solver="partitioned", threads=0)
    with pytest.raises(TypeError, match="max_steps"):
        skymbd.simulate(example("fourbar.yaml"), max_steps=2 ** 70)
    with pytest.raises(TypeError, match="t_end"):
        skymbd.simulate(example("fourbar.yaml"), t_end="long")


# ---- spatial models (dimension: 3) ------------------------------------------------------------

def spatial(name):
    return os.path.join(SRC, "examples", "spatial", name)


SPATIAL_FIELDS = ["x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz", "ax", "ay", "az",
                  "alphax", "alphay", "alphaz"]


@pytest.mark.parametrize("name, args, kw", [
    ("rssr.yaml", [], {}),
    ("double_pendulum.yaml", ["--t-end", "2"], {"t_end": 2.0}),
    ("heavy_top.yaml", ["--t-end", "1", "--energy"], {"t_end": 1.0, "energy": True}),
    ("spatial_chain7_revolute.yaml", ["--t-end", "0.5", "--solver", "partitioned", "--threads", "2"],
     {"t_end": 0.5, "solver": "partitioned", "threads": 2}),
    ("spatial_chain7_spherical.yaml", ["--t-end", "0.5", "--integrator", "dopri5", "--solver", "conventional"],
     {"t_end": 0.5, "integrator": "dopri5", "solver": "conventional"}),
])
def test_spatial_simulate_equals_cli_to_the_last_bit(tmp_path, name, args, kw):
    p, columns, data = cli_run(tmp_path, spatial(name), *args)
    assert p.returncode == 0, p.stderr
    m = skymbd.load(spatial(name))
    r = skymbd.simulate(m, **kw)
    assert r.ok and r.columns == columns
    assert r.columns[1:20] == [m.bodies[0] + "." + f for f in SPATIAL_FIELDS]
    assert len(r.columns) == 1 + 19 * len(m.bodies) + (4 if kw.get("energy") else 0)
    assert len(r) > 10
    assert same_bits(r.data, data)
    assert m.columns(energy=kw.get("energy", False)) == columns


@pytest.mark.parametrize("name", ["heavy_top.yaml", "double_pendulum.yaml", "spatial_chain7_spherical.yaml"])
def test_spatial_quaternions_stay_unit_while_they_turn(name):
    m = skymbd.load(spatial(name))
    r = skymbd.simulate(m, t_end=2.0)
    for b in m.bodies:
        q = np.stack([r[b + ".qw"], r[b + ".qx"], r[b + ".qy"], r[b + ".qz"]], axis=1)
        assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1.0)) < 1e-13, b
        # the body turns: its quaternion moves well away from where it started
        assert np.max(np.linalg.norm(q - q[0], axis=1)) > 0.05, b


def test_spatial_angular_velocity_is_the_quaternions_rate():
    # w (global axes) = 2 dp/dt (x) p* (vector part): the columns agree with each other, by
    # central differences of the quaternion columns at fine reports
    r = skymbd.simulate(spatial("heavy_top.yaml"), t_end=0.05, report_step=2e-4, tol=1e-10, nr_tol=1e-10)
    p = np.stack([r["top.qw"], r["top.qx"], r["top.qy"], r["top.qz"]], axis=1)
    h = r.t[1] - r.t[0]
    dp = (p[2:] - p[:-2]) / (2 * h)
    pc = p[1:-1]
    # vector part of dp (x) conj(p), doubled
    w0, v0 = dp[:, 0], dp[:, 1:]
    w1, v1 = pc[:, 0], -pc[:, 1:]
    vec = w0[:, None] * v1 + w1[:, None] * v0 + np.cross(v0, v1)
    w = np.stack([r["top.wx"], r["top.wy"], r["top.wz"]], axis=1)[1:-1]
    assert np.max(np.abs(2 * vec - w)) < 3e-5 * np.max(np.abs(w))  # (the differences err by h^2 |w|^3 / 6)
    assert np.max(np.abs(w)) > 1.0


def test_spatial_model_properties():
    m = skymbd.load(spatial("rssr.yaml"))
    assert m.dimension == 3 and skymbd.load(example("fourbar.yaml")).dimension == 2
    assert m.bodies == ["crank", "coupler", "rocker"] and m.joints == ["A", "B", "C", "D"]
    assert m.nq == 21 and m.nv == 18
    assert m.gravity == (0.0, -9.81, 0.0)
    assert m.body_index("rocker") == 2
    with pytest.raises(ValueError, match="crank, coupler, rocker"):
        m.body_index("nope")
    assert "spatial" in repr(m) and "3 bodies" in repr(m)
    again = skymbd.parse(m.to_yaml(), "again")
    assert again.dimension == 3 and again.bodies == m.bodies
    assert same_bits(skymbd.simulate(again, t_end=0.3).data, skymbd.simulate(m, t_end=0.3).data)


def test_spatial_dict_is_the_yaml_model(tmp_path):
    d = {"dimension": 3, "name": "spin",
         "bodies": [{"name": "rod", "mass": 1.0, "inertia": [5e-05, 0.0833583333333, 0.0833583333333],
                     "position": [0.5, 0.0, 0.0], "angular_velocity": [0.0, 1.0, 0.5]}],
         "joints": [{"name": "J", "type": "spherical", "body_i": "ground", "point_i": [0, 0, 0], "body_j": "rod",
                     "point_j": [-0.5, 0, 0]}],
         "simulation": {"t_end": 0.5}}
    path = tmp_path / "spin.yaml"
    path.write_text(skymbd.from_dict(d).to_yaml())
    p, columns, data = cli_run(tmp_path, str(path))
    assert p.returncode == 0, p.stderr
    r = skymbd.simulate(d)
    assert r.columns == columns and same_bits(r.data, data)
    with pytest.raises(skymbd.ModelError, match=r"bodies\[0\]\.inertia"):
        skymbd.from_dict({**d, "bodies": [{**d["bodies"][0], "inertia": [1, 1, 3]}]})


def test_spatial_what_python_does_not_take_yet_says_so():
    path = spatial("rssr.yaml")
    m = skymbd.load(path)
    with pytest.raises(ValueError, match=r"rssr\.yaml: reactions: not available for spatial models"):
        skymbd.simulate(m, reactions=True)
    with pytest.raises(ValueError, match="reactions: not available for spatial models"):
        m.columns(reactions=True)
    with pytest.raises(ValueError, match=r"rssr\.yaml: Analysis: not available for spatial models .*simulate\(\) runs them"):
        skymbd.Analysis(m)
    with pytest.raises(ValueError, match=r"rssr\.yaml: Simulation \(step by step\): not available for spatial models"):
        skymbd.Simulation(m)
    with pytest.raises(ValueError, match=r"rssr\.yaml: integrator bdf does not take spatial models"):
        skymbd.simulate(m, integrator="bdf")
    with pytest.raises(skymbd.ModelError, match=r"rssr\.yaml.*t_end"):
        skymbd.simulate(m, t_end=-1.0)
