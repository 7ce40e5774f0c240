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
    ("chain7.yaml", ["--projection", "violated", "--nr-tol", "1e-8", "--t-end", "1"],
     {"projection": "violated", "nr_tol": 1e-8, "t_end": 1.0}),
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
    with pytest.raises(ValueError, match="fourbar.yaml: projection must be 'always' or 'violated', not 'nope'"):
        skymbd.simulate(example("fourbar.yaml"), projection="nope")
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


def test_spatial_bdf_and_genalpha_run():
    path = spatial("rssr.yaml")
    m = skymbd.load(path)
    # bdf: the default run's motion to its tolerance, unit quaternions
    ref = skymbd.simulate(m, t_end=0.2, tol=1e-9, nr_tol=1e-10)
    r = skymbd.simulate(m, integrator="bdf", t_end=0.2, error_norm="rms", rtol=1e-9, atol=1e-9, nr_tol=1e-10)
    assert r.columns == ref.columns and r.data.shape == ref.data.shape
    assert np.all(np.isfinite(r.data))
    assert np.max(np.abs(r.data - ref.data)) < 1e-4
    # generalized-alpha (and 'implicit', its name) steps spatial models, as the CLI runs them
    s = skymbd.Simulation(m, integrator="genalpha", step=0.01)
    s.step(n=10)
    t, q, qd = s.state()
    assert abs(t - 0.1) < 1e-12
    for b in range(len(q) // 7):
        assert abs(np.linalg.norm(q[7 * b + 3:7 * b + 7]) - 1.0) < 1e-14
    r = skymbd.simulate(m, integrator="implicit", t_end=0.2)
    assert r.data.shape[0] == 21 and np.all(np.isfinite(r.data))
    with pytest.raises(skymbd.ModelError, match=r"rssr\.yaml.*t_end"):
        skymbd.simulate(m, t_end=-1.0)


# spatial state vectors: q 7 per body (r, quaternion), qd and qdd 6 (r', and the angular velocity
# and acceleration in body axes); body_values turns them into the result's columns (global axes)

def rotation(p):
    w, x, y, z = p
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def spatial_state_of_row(row, nb):
    """(q, qd, qdd-in-global-axes) from a result row: w turned into body axes, w' = A^T w."""
    q, qd, alpha = [], [], []
    for b in range(nb):
        c = row[1 + 19 * b: 1 + 19 * (b + 1)]
        A = rotation(c[3:7])
        q.extend(c[0:7])
        qd.extend(np.concatenate([c[7:10], A.T @ c[10:13]]))
        alpha.append(c[13:19])
    return np.array(q), np.array(qd), np.array(alpha)


@pytest.mark.parametrize("name", ["rssr.yaml", "double_pendulum.yaml", "heavy_top.yaml"])
def test_spatial_analysis_equals_the_cli_first_row(tmp_path, name):
    p, columns, data = cli_run(tmp_path, spatial(name), "--t-end", "0.05")
    assert p.returncode == 0, p.stderr
    m = skymbd.load(spatial(name))
    nb = len(m.bodies)
    a = skymbd.Analysis(m)
    assert (a.nq, a.nv) == (7 * nb, 6 * nb) == (m.nq, m.nv)
    # at the assembled initial state (the step-by-step simulation's first): to the last bit
    t, q, qd = skymbd.Simulation(m).state()
    assert t == 0.0 and q.shape == (7 * nb,) and qd.shape == (6 * nb,)
    qdd, lam = a.acceleration(q, qd)
    assert qdd.shape == (6 * nb,) and lam.shape == (a.nc,)
    assert same_bits(m.body_values(q, qd, qdd).ravel(), data[0, 1:1 + 19 * nb])
    # from the CSV row itself (w in global axes, turned into body axes): to rounding
    q2, qd2, ref = spatial_state_of_row(data[0], nb)
    qdd2, _ = a.acceleration(q2, qd2)
    got = m.body_values(q2, qd2, qdd2)[:, 13:19]
    assert np.max(np.abs(got - ref)) <= 1e-12 * max(1.0, np.max(np.abs(ref)))
    # initial_state: the file's, angular velocity in body axes
    q0, qd0 = a.initial_state()
    assert q0.shape == (7 * nb,) and qd0.shape == (6 * nb,)
    w = m.body_values(q0, qd0, np.zeros(6 * nb))[:, 10:13]
    w_file = np.array([rotation(q0[7 * b + 3:7 * b + 7]) @ qd0[6 * b + 3:6 * b + 6] for b in range(nb)])
    assert np.max(np.abs(w - w_file)) < 1e-14 * max(1.0, np.max(np.abs(w)))


def test_spatial_position_keeps_quaternions_unit_and_meets_the_constraints():
    m = skymbd.load(spatial("rssr.yaml"))
    a = skymbd.Analysis(m)
    _, q, qd = skymbd.Simulation(m).state()
    assert a.residuals(q, qd)[0] < 1e-10
    rng = np.random.default_rng(14)
    off = q + 1e-2 * rng.standard_normal(q.size)  # off the constraints, quaternions not unit
    assert a.residuals(off, qd)[0] > 1e-3
    fixed = a.position(off, tol=1e-12)
    pos, _ = a.residuals(fixed, qd)
    assert pos < 1e-10
    norms = np.linalg.norm(fixed.reshape(-1, 7)[:, 3:7], axis=1)
    assert np.max(np.abs(norms - 1.0)) < 1e-14
    assert np.max(np.abs(fixed - q)) < 0.1
    # the velocities onto the constraints at that position
    qd2 = a.velocity(fixed, qd + 0.1)
    assert a.residuals(fixed, qd2)[1] < 1e-10


def test_spatial_steps_equal_a_fixed_step_run():
    name = spatial("double_pendulum.yaml")
    r = skymbd.simulate(name, t_end=0.2, report_step=0.01, integrator="rk4", fixed_step=0.01)
    sim = skymbd.Simulation(name, step=0.01, integrator="rk4")
    m = sim.model
    nb = len(m.bodies)
    assert (sim.nq, sim.nv) == (14, 12) and sim.qd.shape == (12,)
    for k in range(1, 21):
        sim.step()
        qdd, _ = sim.accelerations()
        row = m.body_values(sim.q, sim.qd, qdd).ravel()
        assert np.max(np.abs(row - r.data[k, 1:1 + 19 * nb])) < 1e-12, k
    assert sim.t == pytest.approx(0.2) and sim.steps == 20
    norms = np.linalg.norm(np.asarray(sim.q).reshape(-1, 7)[:, 3:7], axis=1)
    assert np.max(np.abs(norms - 1.0)) < 1e-14
    # set_state: back to the start, the same steps again, bit for bit
    again = skymbd.Simulation(name, step=0.01, integrator="rk4")
    t0, q0, qd0 = again.state()
    again.step(n=20)
    sim.set_state(q0, qd0, t=0.0, project=False)
    sim.step(n=20)
    assert np.array_equal(sim.q, again.q) and np.array_equal(sim.qd, again.qd)


@pytest.mark.parametrize("name", ["rssr.yaml", "double_pendulum.yaml"])
def test_spatial_reactions_equal_the_cli(tmp_path, name):
    p, columns, data = cli_run(tmp_path, spatial(name), "--reactions", "--t-end", "0.2")
    assert p.returncode == 0, p.stderr
    m = skymbd.load(spatial(name))
    nb, nj = len(m.bodies), len(m.joints)
    r = skymbd.simulate(m, t_end=0.2, reactions=True)
    assert r.columns == columns == m.columns(reactions=True)
    assert columns[1 + 19 * nb:1 + 19 * nb + 12] == [m.joints[0] + "." + e + "." + c for e in "ij"
                                                    for c in ["fx", "fy", "fz", "tx", "ty", "tz"]]
    assert len(columns) == 1 + 19 * nb + 12 * nj
    assert same_bits(r.data, data)
    # per state: at the assembled initial state, the CLI's first row
    a = skymbd.Analysis(m)
    sim = skymbd.Simulation(m)
    _, q, qd = sim.state()
    assert a.reaction_columns == sim.reaction_columns == columns[1 + 19 * nb:]
    assert same_bits(a.reactions(q, qd), data[0, 1 + 19 * nb:])
    assert same_bits(sim.reactions(), data[0, 1 + 19 * nb:])
    # a joint's forces on its two bodies: equal and opposite
    react = a.reactions(q, qd).reshape(nj, 2, 6)
    assert np.max(np.abs(react[:, 0, :3] + react[:, 1, :3])) < 1e-12 * np.max(np.abs(react))


def free_body(orientation=(1.0, 0.0, 0.0, 0.0), inertia=(0.1, 0.2, 0.3), gravity=(0.0, -9.81, 0.0)):
    return {"dimension": 3, "name": "free", "gravity": list(gravity),
            "bodies": [{"name": "b", "mass": 2.0, "inertia": list(inertia), "position": [0.1, 0.2, 0.3],
                        "orientation": list(orientation)}],
            "simulation": {"t_end": 1.0}}


def test_spatial_applied_force_and_torque_on_a_free_body():
    # r'' = g + F / m; at rest w'' = J^-1 A^T tau (body axes), so the global alpha = A J^-1 A^T tau
    p = np.array([0.8, 0.2, -0.4, 0.4])
    p /= np.linalg.norm(p)
    d = free_body(orientation=p.tolist())
    F, tau = np.array([4.0, 1.0, -2.0]), np.array([0.3, -0.6, 0.9])
    J = np.diag([0.1, 0.2, 0.3])
    A = rotation(p)
    alpha = A @ np.linalg.solve(J, A.T @ tau)
    for make in (skymbd.Analysis, skymbd.Simulation):
        s = make(d)
        s.apply("b", force=F, torque=tuple(tau))
        assert np.array_equal(s.applied, np.concatenate([F, tau]))
        if make is skymbd.Analysis:
            q, qd = s.initial_state()
            qdd, _ = s.acceleration(q, qd)
        else:
            q, qd = s.q, s.qd
            qdd, _ = s.accelerations()
        assert np.max(np.abs(qdd[:3] - (np.array([0.0, -9.81, 0.0]) + F / 2.0))) < 1e-14
        got = s.model.body_values(q, qd, qdd)[0, 16:19]
        assert np.max(np.abs(got - alpha)) < 1e-13
        s.apply("b")  # nothing given: nothing applied
        assert not np.any(s.applied)


def test_spatial_applied_torque_stays_fixed_in_space():
    # a ball (J = c I: no gyroscopic term) from rest under a constant global torque: w = tau t / c
    # in global axes while the body turns through a large angle (a torque turned with the body
    # would be off by O(1)); to rk4's error, since the state integrated is w' in body axes
    c = 0.05
    sim = skymbd.Simulation(free_body(inertia=(c, c, c), gravity=(0, 0, 0)), step=1e-2, integrator="rk4")
    tau = np.array([0.1, 0.05, -0.08])
    sim.apply("b", torque=tau)
    sim.step(n=100)
    qdd, _ = sim.accelerations()
    row = sim.model.body_values(sim.q, sim.qd, qdd)[0]
    assert np.max(np.abs(row[10:13] - tau * sim.t / c)) < 1e-8
    assert np.max(np.abs(row[16:19] - tau / c)) < 1e-12  # at this q, exactly
    turned = 2 * math.acos(min(1.0, abs(sim.q[3])))
    assert turned > 1.0
    # the energy: kinetic = work of the torque, tau . theta = |tau|^2 t^2 / (2 c)
    assert sim.energy() == pytest.approx(np.dot(tau, tau) * sim.t ** 2 / (2 * c), rel=1e-8)


def test_spatial_energy_is_the_run_energy(tmp_path):
    m = skymbd.load(spatial("heavy_top.yaml"))
    r = skymbd.simulate(m, t_end=0.05, energy=True)
    sim = skymbd.Simulation(m)
    assert sim.energy() == r["energy.kinetic"][0] + r["energy.potential"][0]
    # closed form at the start: (m v^2 + w'.J w') / 2 + m g y
    _, q, qd = sim.state()
    J = np.diag([0.002, 0.002, 0.003])
    ke = 0.5 * (np.dot(qd[:3], qd[:3]) + qd[3:6] @ J @ qd[3:6])
    assert sim.energy() == pytest.approx(ke + 9.81 * q[1], rel=1e-13)


def test_spatial_wrong_lengths_say_what_they_hold():
    m = skymbd.load(spatial("rssr.yaml"))
    a = skymbd.Analysis(m)
    sim = skymbd.Simulation(m)
    _, q, qd = sim.state()
    with pytest.raises(ValueError, match=r"^q must be a vector of 21 values \(x, y, z, qw, qx, qy, qz per body\), not of shape 18$"):
        a.acceleration(q[:18], qd)
    with pytest.raises(ValueError, match=r"^qd must be a vector of 18 values \(vx, vy, vz, then the angular velocity in body axes, per body\), not of shape 21$"):
        a.acceleration(q, q)
    with pytest.raises(ValueError, match=r"^qdd must be a writable contiguous float64 vector of 18 values$"):
        a.acceleration(q, qd, qdd=np.empty(21))
    with pytest.raises(ValueError, match="qd must be a vector of 18 values"):
        sim.set_state(q, np.zeros(21))
    with pytest.raises(ValueError, match="q must be a vector of 21 values"):
        a.position(np.zeros(18))
    with pytest.raises(ValueError, match="qdd must be a vector of 18 values"):
        m.body_values(q, qd, np.zeros(21))
    with pytest.raises(ValueError, match=r"^force \(fx, fy, fz\) must be a vector of 3 values, not of shape 2$"):
        sim.apply("crank", force=(1.0, 2.0))
    with pytest.raises(ValueError, match=r"spatial model takes force=\(fx, fy, fz\)"):
        sim.apply("crank", fx=1.0)
    with pytest.raises(ValueError, match=r"^torque \(tx, ty, tz\) must be a vector of 3 values"):
        sim.apply("crank", torque=1.0)
    zero = q.copy()
    zero[3:7] = 0.0
    with pytest.raises(ValueError, match=r"^q: the quaternion \(qw, qx, qy, qz\) of body 'crank' is not a rotation \(its norm is 0\); it must be unit"):
        a.acceleration(zero, qd)
    with pytest.raises(ValueError, match="of body 'crank' is not a rotation"):
        a.position(zero)
    with pytest.raises(ValueError, match="of body 'crank' is not a rotation"):
        sim.set_state(zero, qd)
    # a quaternion a little off unit (an integration stage's) is used as given
    near = q.copy()
    near[3:7] *= 1 + 1e-9
    assert np.all(np.isfinite(a.acceleration(near, qd)[0]))


def test_planar_apply_keeps_its_signature():
    sim = skymbd.Simulation(pendulum_dict())
    sim.apply("rod", 1.0, 2.0, 3.0)
    assert sim.applied.tolist() == [1.0, 2.0, 3.0]
    sim.apply("rod", torque=4.0)
    assert sim.applied.tolist() == [0.0, 0.0, 4.0]
    sim.apply("rod", force=(5.0, 6.0), torque=7.0)
    assert sim.applied.tolist() == [5.0, 6.0, 7.0]
    with pytest.raises(ValueError, match="not both"):
        sim.apply("rod", fx=1.0, force=(1.0, 2.0))
    with pytest.raises(TypeError, match="torque must be a number"):
        sim.apply("rod", torque="x")
    with pytest.raises(ValueError, match=r"^qd must be a vector of 3 values \(vx, vy, w per body\)"):
        sim.set_state(sim.q, np.zeros(4))
