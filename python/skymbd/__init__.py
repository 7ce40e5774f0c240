"""skymbd: planar and spatial multibody dynamics by the local parametrization method and a skyline solver.

    import skymbd
    model = skymbd.load("fourbar.yaml")            # or skymbd.Model.from_dict({...})
    result = skymbd.simulate(model, t_end=2.0)     # the rows of `skymbd run`
    result.columns, result.data                    # column names, 2-D numpy array
    result["crank.phi"]                            # one column (a view)

    sim = skymbd.Simulation(model, step=1e-3, integrator="rk4")   # a caller's loop
    while sim.t < 1.0:
        sim.apply("crank", torque=-10.0 * sim.qd[2])
        sim.step()

Spatial models (dimension: 3) load and run with simulate (19 columns a body: x, y, z, the
quaternion qw..qz, velocities, angular velocities, accelerations, global axes), and take
Analysis and Simulation (step by step) too: there q is 7 numbers a body (x, y, z, qw, qx, qy,
qz), qd and qdd 6 (r' and the angular velocity or acceleration in BODY axes, as MuJoCo's free
joint); model.body_values(q, qd, qdd) gives the result columns (global axes). Forces:
sim.apply("top", force=(fx, fy, fz), torque=(tx, ty, tz)), global axes.

Errors are exceptions with the messages of the command line: ModelError (a ValueError, with
file, line, column), AssemblyError, SimulationError (a failed run: its rows so far in .result).
docs/api.md has the whole interface.
"""

import json
import math
import numbers

from . import _skymbd
from ._skymbd import AssemblyError, ModelError, SimulationError, chain, fourbar, load, parse

__all__ = ["Model", "Result", "Analysis", "Simulation", "load", "parse", "from_dict", "simulate", "chain",
           "fourbar", "ModelError", "AssemblyError", "SimulationError"]

Model = _skymbd.Model


# ---- models from dicts -----------------------------------------------------------------------

def _scalar(value, path):
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, numbers.Integral):
        return str(int(value))
    if isinstance(value, numbers.Real):
        v = float(value)
        if not math.isfinite(v):
            return ".nan" if math.isnan(v) else (".inf" if v > 0 else "-.inf")
        return repr(v)  # the shortest text that reads back as the same double
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # a double-quoted scalar; control characters escaped
    raise TypeError(f"{path or 'the model'}: a {type(value).__name__} is not a number, a string, a list or a dict")


def _plain(v):
    return v.tolist() if hasattr(v, "tolist") else v  # numpy arrays and scalars


def _is_flat(seq):
    return all(not isinstance(_plain(v), (dict, list, tuple)) for v in seq)


def _emit(value, path, indent, lines, paths):
    """The value as JSON (which is YAML) laid out one entry per line, its opening bracket
    already written at the end of lines[-1]: paths[k] is the entry of line k + 1. The reader
    marks a collection at its opening bracket, an entry at its value, so an error's line names
    the entry it is about (a missing field: the dict; a bad value: its key)."""
    pad = "  " * indent
    items = list(value.items()) if isinstance(value, dict) else list(enumerate(value))
    for n, (key, v) in enumerate(items):
        v = _plain(v)
        if isinstance(value, dict):
            if not isinstance(key, str):
                raise TypeError(f"{path or 'the model'}: keys must be strings, not {key!r}")
            sub = f"{path}.{key}" if path else key
            head = f"{pad}{json.dumps(key, ensure_ascii=False)}: "
        else:
            sub = f"{path}[{key}]"
            head = pad
        comma = "," if n + 1 < len(items) else ""
        if isinstance(v, dict) or (isinstance(v, (list, tuple)) and not _is_flat(v)):
            lines.append(head + ("{" if isinstance(v, dict) else "["))
            paths.append(sub)
            _emit(v, sub, indent + 1, lines, paths)
            lines.append(pad + ("}" if isinstance(v, dict) else "]") + comma)
            paths.append(sub)
        else:
            lines.append(head + _inline(v, sub) + comma)
            paths.append(sub)


def _inline(v, path):
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_scalar(_plain(x), f"{path}[{k}]") for k, x in enumerate(v)) + "]"
    return _scalar(v, path)


def from_dict(d, name="<dict>"):
    """A model from a dict laid out as a model file (docs/model-format.md): what yaml.safe_load of
    the file gives. An error names the entry: ModelError("<dict>: bodies[1].mass: ...")."""
    if not isinstance(d, dict):
        raise TypeError(f"a model is a dict, not a {type(d).__name__}")
    lines, paths = ["{"], [""]
    _emit(d, "", 1, lines, paths)
    lines.append("}")
    paths.append("")
    text = "\n".join(lines) + "\n"
    try:
        return parse(text, name)
    except ModelError as e:
        line = getattr(e, "line", 0)
        where = paths[line - 1] if 0 < line <= len(paths) else ""
        err = ModelError(f"{name}: {where + ': ' if where else ''}{getattr(e, 'detail', str(e))}")
        err.file, err.line, err.column, err.detail = name, 0, 0, getattr(e, "detail", str(e))
        err.path = where
        raise err from None


Model.from_dict = staticmethod(from_dict)


def _as_model(model):
    if isinstance(model, dict):
        return from_dict(model)
    if isinstance(model, str):
        return load(model)
    return model


class Analysis(_skymbd.Analysis):
    __doc__ = _skymbd.Analysis.__doc__

    def __init__(self, model, **settings):
        """The analyses at states the caller gives. model: a Model, a dict or a path; settings:
        solver, ordering, ... as simulate's."""
        super().__init__(_as_model(model), **settings)


class Simulation(_skymbd.Simulation):
    __doc__ = _skymbd.Simulation.__doc__

    def __init__(self, model, step=1e-3, **settings):
        """A simulation advanced by the caller, step by step (fixed steps of `step` s by default,
        no error control, projected onto the constraints after each). model: a Model, a dict or a
        path; settings: integrator (default the model's), solver, nr_tol, ... as simulate's. It
        starts at the model's assembled initial state, t = 0."""
        super().__init__(_as_model(model), step, **settings)


# ---- whole runs ------------------------------------------------------------------------------

class Result:
    """The rows of a run: .columns (the CSV's column names), .data (rows x columns, float64),
    .info (steps, evaluations, residuals, wall time, ...), .ok and .error."""

    def __init__(self, columns, data, info):
        self.columns = list(columns)
        self.data = data
        self.info = dict(info)
        self._index = {c: k for k, c in enumerate(self.columns)}

    ok = property(lambda self: self.info["ok"])
    error = property(lambda self: self.info["error"])
    t = property(lambda self: self.data[:, 0])

    def __getitem__(self, column):
        """One column by name (a view into .data)."""
        try:
            return self.data[:, self._index[column]]
        except KeyError:
            near = [c for c in self.columns if c.split(".")[0] == column.split(".")[0]][:9]
            raise KeyError(f"no column {column!r}" + (f" (columns of that body: {', '.join(near)})" if near else "")) from None

    def __len__(self):
        return self.data.shape[0]

    def to_pandas(self):
        """A pandas DataFrame of the rows, indexed by t (pandas must be installed)."""
        import pandas
        return pandas.DataFrame(self.data, columns=self.columns).set_index("t", drop=False)

    def __repr__(self):
        return f"<skymbd.Result: {len(self)} rows x {len(self.columns)} columns, {'ok' if self.ok else 'failed'}>"


def simulate(model, t_end=None, *, report_step=None, solver=None, ordering=None, integrator=None, tol=None,
             nr_tol=None, error_norm=None, rtol=None, atol=None, fixed_step=None, max_steps=None, reactions=False,
             energy=False, redundant="remove", partition=None, threads=None, check=True, projection=None):
    """Runs a model as `skymbd run` does, with the same options (None: the model's setting).
    model: a Model, a dict (from_dict) or a file's path. Returns a Result; a failed run raises
    SimulationError with the rows up to the failure in .result (check=False returns it instead)."""
    model = _as_model(model)
    columns, data, info = _skymbd._simulate(
        model, reactions=reactions, energy=energy, t_end=t_end, report_step=report_step, solver=solver,
        ordering=ordering, integrator=integrator, tol=tol, nr_tol=nr_tol, error_norm=error_norm, rtol=rtol,
        atol=atol, fixed_step=fixed_step, max_steps=max_steps, redundant=redundant, partition=partition,
        threads=threads, projection=projection)
    result = Result(columns, data, info)
    if check and not result.ok:
        err = SimulationError(result.error)
        err.result = result
        raise err
    return result
