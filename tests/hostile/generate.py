#!/usr/bin/env python3
"""Hostile-input campaign for the skymbd CLI: writes the hostile model files and command lines.

    python3 tests/hostile/generate.py OUT

writes OUT/models/*.yaml (the model files), OUT/cases.json (every case: its class, what it
tests, the command line and the expected outcome) and OUT/cmdlines.txt (the command lines,
readable). tests/hostile/run.py runs them. Python 3 standard library only; the YAML text is
written by hand (so that it can be damaged exactly where intended). Deterministic: the same
files every time (the few random mutations come from a fixed seed).

The schema the damage targets is docs/model-format.md, as read by src/io/model_io.cpp and the
element readers (src/elements/registry.cpp).

Expectations (one per case; run.py checks them):
  fail1     must fail with exit 1 (usage)
  fail2     must fail with exit 2 (bad model file or option value)
  fail3     must fail with exit 3 (the analysis failed, e.g. an unassemblable loop)
  fail      must fail, with 1, 2 or 3
  succeed   must exit 0
  0or3      a valid model: exit 0 or 3, never a crash, a hang or a NaN
  0or3warn  redundant constraints or a singular configuration: exit 0 or 3, and on 0 the
            stderr must hold a 'warning'
  may       valid or not, hostile anyway: 0, 2 or 3, never a crash, a hang or a NaN
  sigterm   stopped by SIGTERM: exit 143
"""

import copy
import json
import math
import os
import random
import re
import sys

SEED = 20240607
EXPECTATIONS = ("fail1", "fail2", "fail3", "fail", "succeed", "0or3", "0or3warn", "may", "sigterm")

# the run of a model case: short, bounded (valid hostile models finish fast)
RUN_SHORT = ["run", "{model}", "-o", "{out}", "--t-end", "0.1", "--report-step", "0.02", "--max-steps", "100000"]
# for the cases that damage the simulation settings: the file's settings, no override
RUN_FILE_SETTINGS = ["run", "{model}", "-o", "{out}", "--max-steps", "100000"]


# ---------------------------------------------------------------------------------------------
# YAML text by hand

class Raw(str):
    """Text written into the YAML as it is (a damaged value, a tag, an alias...)."""


class Entry:
    """A mapping entry written verbatim ('key: value' text), e.g. a duplicate key."""

    def __init__(self, text):
        self.text = text


_PLAIN = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_RESERVED = {"null", "Null", "NULL", "true", "True", "TRUE", "false", "False", "FALSE", "y", "Y", "n", "N",
             "yes", "Yes", "YES", "no", "No", "NO", "on", "On", "ON", "off", "Off", "OFF"}


def scalar(v):
    if isinstance(v, Raw):
        return str(v)
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        assert math.isfinite(v)
        return repr(v)
    if isinstance(v, str):
        if _PLAIN.match(v) and v not in _RESERVED:
            return v
        return json.dumps(v, ensure_ascii=False)
    raise TypeError(type(v))


def flow(v):
    if isinstance(v, dict):
        parts = []
        for k, x in v.items():
            if isinstance(x, Entry):
                parts.append(x.text)
            else:
                parts.append(k + ": " + flow(x))
        return "{" + ", ".join(parts) + "}"
    if isinstance(v, list):
        return "[" + ", ".join(flow(x) for x in v) + "]"
    return scalar(v)


def emit(model, style="flow"):
    """The model as YAML: top-level block mapping; list items as one flow mapping per line
    ('flow', as skymbd gen writes) or as block mappings ('block')."""
    out = []
    for key, value in model.items():
        if isinstance(value, Entry):
            out.append(value.text)
        elif isinstance(value, list) and value and all(isinstance(x, dict) for x in value):
            out.append(key + ":")
            for item in value:
                if style == "block":
                    first = True
                    for k, x in item.items():
                        text = x.text if isinstance(x, Entry) else k + ": " + flow(x)
                        out.append(("  - " if first else "    ") + text)
                        first = False
                    if first:
                        out.append("  - {}")
                else:
                    out.append("  - " + flow(item))
        elif isinstance(value, dict) and style == "block" and value:
            out.append(key + ":")
            for k, x in value.items():
                out.append("  " + (x.text if isinstance(x, Entry) else k + ": " + flow(x)))
        elif isinstance(value, Raw) and str(value) == "":
            out.append(key + ":")
        else:
            out.append(key + ": " + flow(value))
    return "\n".join(out) + "\n"


# ---------------------------------------------------------------------------------------------
# valid base models (from docs/model-format.md and examples/)

R12 = 0.0833333333333  # m L^2 / 12 of a 1 kg, 1 m rod
SIM = {"t_end": 0.1, "report_step": 0.02}


def body(name, mass, inertia, position, angle=None, **kw):
    b = {"name": name, "mass": mass, "inertia": inertia, "position": list(position)}
    if angle is not None:
        b["angle"] = angle
    b.update(kw)
    return b


def pin(name, bi, pi, bj, pj):
    return {"name": name, "type": "revolute", "body_i": bi, "point_i": list(pi), "body_j": bj, "point_j": list(pj)}


def pendulum():
    return {"name": "pendulum", "gravity": [0, -9.81],
            "bodies": [body("rod", 1, R12, [0.5, 0], 0, velocity=[0, 0], angular_velocity=0)],
            "joints": [pin("pivot", "ground", [0, 0], "rod", [-0.5, 0])],
            "simulation": dict(SIM)}


def hanging():
    """A pendulum at -0.4 rad from the x axis (statics converges from there)."""
    return {"name": "hanging", "bodies": [body("rod", 1, R12, [0.5 * math.cos(-0.4), 0.5 * math.sin(-0.4)], -0.4)],
            "joints": [pin("pivot", "ground", [0, 0], "rod", [-0.5, 0])], "simulation": dict(SIM)}


def double_pendulum():
    return {"name": "double", "bodies": [body("upper", 1, R12, [0.5, 0]), body("lower", 1, R12, [1.5, 0])],
            "joints": [pin("J1", "ground", [0, 0], "upper", [-0.5, 0]), pin("J2", "upper", [0.5, 0], "lower", [-0.5, 0])]}


def slider_crank():
    return {"name": "slider_crank", "gravity": [0, -9.81],
            "bodies": [
                body("crank", 0.5, 0.0104166666667, [0.176776695297, 0.176776695297], 0.785398163397,
                     velocity=[-1.11072073454, 1.11072073454], angular_velocity=6.28318530718),
                body("rod", 1.5, 0.28125, [1.08242237745, 0.176776695297], -0.23794112483,
                     velocity=[-2.49083081667, 1.11072073454], angular_velocity=-1.5238962757),
                body("slider", 0.5, 0.002, [1.8112913643, 0], 0, velocity=[-2.76022016426, 0])],
            "joints": [
                pin("O", "ground", [0, 0], "crank", [-0.25, 0]),
                pin("B", "crank", [0.25, 0], "rod", [-0.75, 0]),
                pin("C", "rod", [0.75, 0], "slider", [0, 0]),
                {"name": "rail", "type": "translational", "body_i": "ground", "point_i": [0, 0], "axis": [1, 0],
                 "body_j": "slider", "point_j": [0, 0], "angle": 0}],
            "simulation": {"t_end": 0.5, "report_step": 0.01}}


def fourbar():
    return {"name": "fourbar", "gravity": [0, -9.81],
            "bodies": [
                body("crank", 1, 0.08333333333333333, [0, 0.5], 1.5707963267948966),
                body("coupler", 3, 2.25, [1.3075311374099094, 1.7350934122297295], 0.5121611931861502),
                body("follower", 2.5, 1.3020833333333333, [2.8075311374099092, 1.2350934122297295], 1.7253864163355368)],
            "joints": [
                pin("A", "ground", [0, 0], "crank", [-0.5, 0]),
                pin("B", "crank", [0.5, 0], "coupler", [-1.5, 0]),
                pin("C", "coupler", [1.5, 0], "follower", [1.25, 0]),
                pin("D", "follower", [-1.25, 0], "ground", [3, 0])],
            "simulation": {"t_end": 0.5, "report_step": 0.02}}


def chain(n, name=None):
    bodies = [body("link%d" % i, 1, R12, [i - 0.5, 0], 0) for i in range(1, n + 1)]
    joints = [pin("J1", "ground", [0, 0], "link1", [-0.5, 0])]
    joints += [pin("J%d" % i, "link%d" % (i - 1), [0.5, 0], "link%d" % i, [-0.5, 0]) for i in range(2, n + 1)]
    return {"name": name or "chain%d" % n, "gravity": [0, -9.81], "bodies": bodies, "joints": joints}


def chain6_split():
    m = chain(6, "chain6split")
    m["subsystems"] = [{"name": "S1", "bodies": ["link1", "link2", "link3"]},
                       {"name": "S2", "bodies": ["link4", "link5", "link6"]}]
    m["simulation"] = {"t_end": 0.1, "report_step": 0.02, "solver": "partitioned"}
    return m


# one host model per element type: (model, section, index of the element whose fields are broken)
def host_revolute():
    return double_pendulum(), "joints", 1


def host_translational():
    return ({"name": "rail", "bodies": [body("block", 1, 0.01, [0, 0], -0.5235987756)],
             "joints": [{"name": "rail", "type": "translational", "body_i": "ground", "point_i": [0, 0],
                         "axis": [0.866025403784, -0.5], "body_j": "block", "point_j": [0, 0], "angle": -0.5235987756}]},
            "joints", 0)


def host_fixed():
    return ({"name": "welded", "bodies": [body("rod", 1, R12, [0.5, 0]), body("bob", 2, 0.01, [1.1, 0])],
             "joints": [pin("pivot", "ground", [0, 0], "rod", [-0.5, 0]),
                        {"name": "glue", "type": "fixed", "body_i": "rod", "point_i": [0.5, 0], "body_j": "bob",
                         "point_j": [-0.1, 0], "angle": 0}]}, "joints", 1)


def host_distance():
    return ({"name": "string", "bodies": [body("bob", 1, 0.001, [0.8, -0.6])],
             "joints": [{"name": "string", "type": "distance", "body_i": "ground", "point_i": [0, 0], "body_j": "bob",
                         "point_j": [0, 0], "distance": 1}]}, "joints", 0)


def host_pin_slider():
    return ({"name": "trolley", "bodies": [body("rod", 1, R12, [0.5, 1], 0)],
             "joints": [{"name": "hanger", "type": "revolute_translational", "body_i": "ground", "point_i": [0, 0],
                         "axis": [1, 0], "body_j": "rod", "point_j": [-0.5, 0], "distance": 1}]}, "joints", 0)


def host_slot():
    return ({"name": "ladder", "bodies": [body("ladder", 10, 3.33333333333, [0.5, 0.866025403784], 2.09439510239)],
             "joints": [{"name": "floor", "type": "point_on_line", "body_i": "ground", "point_i": [0, 0], "axis": [1, 0],
                         "body_j": "ladder", "point_j": [-1, 0]},
                        {"name": "wall", "type": "slot", "body_i": "ground", "point_i": [0, 0], "axis": [0, 1],
                         "body_j": "ladder", "point_j": [1, 0]}]}, "joints", 0)


def host_gear():
    return ({"name": "gears", "bodies": [body("pinion", 1, 0.005, [0, 0]), body("wheel", 4, 0.08, [0.3, 0])],
             "joints": [pin("P", "ground", [0, 0], "pinion", [0, 0]), pin("W", "ground", [0.3, 0], "wheel", [0, 0]),
                        {"name": "mesh", "type": "gear", "body_i": "pinion", "body_j": "wheel", "ratio": -0.5,
                         "carrier": "ground", "angle": 0}],
             "forces": [{"name": "motor", "type": "torque", "body": "pinion", "torque": 1}]}, "joints", 2)


def host_rack():
    return ({"name": "rack", "bodies": [body("rack", 2, 0.2, [0, 0]), body("pinion", 0.5, 0.0025, [0, 0.1])],
             "joints": [{"name": "guide", "type": "translational", "body_i": "ground", "point_i": [0, 0], "axis": [1, 0],
                         "body_j": "rack", "point_j": [0, 0]},
                        pin("bearing", "ground", [0, 0.1], "pinion", [0, 0]),
                        {"name": "mesh", "type": "rack_pinion", "body_i": "rack", "point_i": [0, 0], "axis": [1, 0],
                         "body_j": "pinion", "point_j": [0, 0], "radius": 0.1, "offset": 0}],
             "forces": [{"name": "motor", "type": "torque", "body": "pinion", "torque": 0.5}]}, "joints", 2)


def host_coordinate_driver():
    return ({"name": "shaker", "bodies": [body("cart", 2, 0.1, [0, 0]), body("arm", 1, R12, [0, -0.5], -1.57079632679)],
             "joints": [{"name": "rail", "type": "translational", "body_i": "ground", "point_i": [0, 0], "axis": [1, 0],
                         "body_j": "cart", "point_j": [0, 0]},
                        pin("hinge", "cart", [0, 0], "arm", [-0.5, 0])],
             "drivers": [{"name": "shaker", "type": "coordinate", "body": "cart", "coordinate": "x",
                          "position": "0.1*sin(2*pi*t)"}]}, "drivers", 0)


def host_joint_driver():
    return ({"name": "motor", "bodies": [body("crank", 1, R12, [0.5, 0])],
             "joints": [pin("O", "ground", [0, 0], "crank", [-0.5, 0])],
             "drivers": [{"name": "motor", "type": "joint", "joint": "O", "position": "2*pi*t"}]}, "drivers", 0)


def loads_model():
    return {"name": "loads", "bodies": [body("rod", 1, R12, [0.5, 0])],
            "joints": [pin("pivot", "ground", [0, 0], "rod", [-0.5, 0])],
            "forces": [{"name": "push", "type": "force", "body": "rod", "point": [0.5, 0], "force": [0, 2], "frame": "global"},
                       {"name": "motor", "type": "torque", "body": "rod", "torque": 0.3}]}


def host_force():
    return loads_model(), "forces", 0


def host_torque():
    return loads_model(), "forces", 1


def host_spring():
    return ({"name": "spring", "bodies": [body("block", 1, 0.01, [0, -1])],
             "joints": [{"name": "guide", "type": "translational", "body_i": "ground", "point_i": [0, 0], "axis": [0, 1],
                         "body_j": "block", "point_j": [0, 0]}],
             "forces": [{"name": "spring", "type": "spring_damper", "body_i": "ground", "point_i": [0, 0], "body_j": "block",
                         "point_j": [0, 0], "stiffness": 100, "free_length": 0.8, "damping": 2, "actuator": 0}]},
            "forces", 0)


def host_rot_spring():
    return ({"name": "coil", "bodies": [body("rod", 1, R12, [0.5, 0])],
             "joints": [pin("pivot", "ground", [0, 0], "rod", [-0.5, 0])],
             "forces": [{"name": "coil", "type": "rotational_spring_damper", "body_i": "ground", "body_j": "rod",
                         "stiffness": 20, "free_angle": 0.5, "damping": 0.2, "actuator": 0}]}, "forces", 0)


# field kinds: what a value must be (docs/model-format.md)
#   num any finite number; pos > 0; posinv > 0 with 1/v finite; nonneg >= 0; nonzero != 0;
#   unit in [100 eps, 1); vec2 [x, y]; axis a nonzero [x, y]; func a number or an expression of t;
#   func2 [f, f]; name a free name; nameref a name other elements refer to; ref a body name;
#   jref a joint name; choice one of a few words
JOINT_COMMON = [("name", "name", True), ("type", "choice", True), ("body_i", "ref", True), ("body_j", "ref", True)]
HOSTS = {
    "revolute": (host_revolute, JOINT_COMMON + [("point_i", "vec2", True), ("point_j", "vec2", True)]),
    "translational": (host_translational, JOINT_COMMON + [("point_i", "vec2", True), ("point_j", "vec2", True),
                                                          ("axis", "axis", True), ("angle", "num", False)]),
    "fixed": (host_fixed, JOINT_COMMON + [("point_i", "vec2", True), ("point_j", "vec2", True), ("angle", "num", False)]),
    "distance": (host_distance, JOINT_COMMON + [("point_i", "vec2", True), ("point_j", "vec2", True),
                                                ("distance", "pos", False)]),
    "revolute_translational": (host_pin_slider, JOINT_COMMON + [("point_i", "vec2", True), ("point_j", "vec2", True),
                                                                ("axis", "axis", True), ("distance", "num", False)]),
    "point_on_line": (host_slot, JOINT_COMMON + [("point_i", "vec2", True), ("point_j", "vec2", True),
                                                 ("axis", "axis", True)]),
    "gear": (host_gear, JOINT_COMMON + [("ratio", "nonzero", True), ("carrier", "ref", False), ("angle", "num", False)]),
    "rack_pinion": (host_rack, JOINT_COMMON + [("point_i", "vec2", True), ("point_j", "vec2", False), ("axis", "axis", True),
                                               ("radius", "nonzero", True), ("offset", "num", False)]),
    "coordinate": (host_coordinate_driver, [("name", "name", True), ("type", "choice", True), ("body", "ref", True),
                                            ("coordinate", "choice", True), ("position", "func", True)]),
    "joint": (host_joint_driver, [("name", "name", True), ("type", "choice", True), ("joint", "jref", True),
                                  ("position", "func", True)]),
    "force": (host_force, [("name", "name", False), ("type", "choice", True), ("body", "ref", True), ("point", "vec2", False),
                           ("force", "func2", True), ("frame", "choice", False)]),
    "torque": (host_torque, [("name", "name", False), ("type", "choice", True), ("body", "ref", True),
                             ("torque", "func", True)]),
    "spring_damper": (host_spring, [("name", "name", False), ("type", "choice", True), ("body_i", "ref", True),
                                    ("point_i", "vec2", False), ("body_j", "ref", True), ("point_j", "vec2", False),
                                    ("stiffness", "nonneg", False), ("free_length", "nonneg", False),
                                    ("damping", "nonneg", False), ("actuator", "func", False)]),
    "rotational_spring_damper": (host_rot_spring, [("name", "name", False), ("type", "choice", True),
                                                   ("body_i", "ref", True), ("body_j", "ref", True),
                                                   ("stiffness", "nonneg", False), ("free_angle", "num", False),
                                                   ("damping", "nonneg", False), ("actuator", "func", False)]),
}
# a field each type does not take, but another type does (an error that says so)
FOREIGN = {"revolute": ("axis", "[1, 0]"), "translational": ("ratio", "2"), "fixed": ("axis", "[1, 0]"),
           "distance": ("radius", "1"), "revolute_translational": ("angle", "0"), "point_on_line": ("distance", "1"),
           "gear": ("point_i", "[0, 0]"), "rack_pinion": ("carrier", "ground"), "coordinate": ("joint", "O"),
           "joint": ("coordinate", "x"), "force": ("torque", "1"), "torque": ("force", "[1, 0]"),
           "spring_damper": ("free_angle", "0"), "rotational_spring_damper": ("point_i", "[0, 0]")}
ALIASES = {"revolute": "pin", "translational": "prismatic", "fixed": "weld", "distance": "rod",
           "revolute_translational": "pin_slider", "point_on_line": "slot", "gear": "gear_pair",
           "rack_pinion": "rack_and_pinion"}

# ---------------------------------------------------------------------------------------------
# wrong types: the value text, then its expectation per field kind

TYPE_VALUES = [
    ("word", "abc"), ("quoted-number", '"1"'), ("single-quoted-number", "'2.5'"), ("bool", "true"),
    ("empty", ""), ("tilde", "~"), ("null-word", "null"), ("empty-string", '""'), ("list2", "[1, 2]"),
    ("list0", "[]"), ("list1", "[1]"), ("list3", "[1, 2, 3]"), ("map", "{a: 1}"), ("map0", "{}"),
    ("str-tag", "!!str 1"), ("custom-tag", "!foo 1"), ("nested-list", "[[1, 2], [3, 4]]"), ("list-word", "[abc, 1]"),
    ("list-null", "[~, 1]"), ("list-quoted", '["1", 2]'), ("list-expr", '["t", 0]'), ("binary", "!!binary aGVsbG8="),
]
# the shorter lists of the default campaign (--full takes every value everywhere): for the bodies,
# the top level and the settings, and for the fields of the elements (many hosts)
TYPE_VALUES_MEDIUM = ["word", "quoted-number", "bool", "empty", "tilde", "empty-string", "list2", "list0", "list3",
                      "map", "str-tag", "custom-tag", "list-word", "list-expr"]

NUMBER_KINDS = ("num", "pos", "posinv", "nonneg", "nonzero", "unit")


def type_expect(kind, label):
    if label in ("custom-tag", "binary"):
        return "may"  # tags the documentation does not mention
    if kind in NUMBER_KINDS:
        return "fail2"
    if kind in ("vec2", "axis"):
        return "0or3" if label == "list2" else "fail2"
    if kind == "func":
        return "0or3" if label in ("quoted-number", "single-quoted-number", "str-tag") else "fail2"
    if kind == "func2":
        return "0or3" if label in ("list2", "list-quoted", "list-expr") else "fail2"
    if kind == "name":
        return "0or3" if label in ("word", "quoted-number", "single-quoted-number", "bool", "str-tag") else "fail2"
    # nameref, ref, jref, choice: no value here names something that exists
    return "fail2"


# ---------------------------------------------------------------------------------------------
# numeric extremes: the value text, and what the reader makes of it

NUM_VALUES = ["0", "-0", "-1", "1", "-1e-300", "1e-300", "1e308", "-1e308", "1.7976931348623157e308",
              "2.2250738585072014e-308", "4.9e-324", "1e-320", "nan", ".nan", "NaN", ".NaN", "inf", "-inf", ".inf",
              "-.inf", ".Inf", "infinity", "0x10", "0o17", "010", "1e400", "-1e400", "1e-400", "+1", "1_000", ".5", "5.",
              "1E3", "1e+2", "00001", "1e", "e1", "--1", "1.2.3", "0b101", "1e308e1", "12345678901234567890123"]
NUM_VALUES_MEDIUM = ["0", "-0", "-1", "1e-300", "1e308", "-1e308", "1.7976931348623157e308", "2.2250738585072014e-308",
                     "4.9e-324", "nan", ".nan", "inf", ".inf", "-.inf", "0x10", "0o17", "010", "1e400", "1e-400", "+1",
                     "1_000", "5.", "1e", "12345678901234567890123"]
NUM_VALUES_SHORT = ["0", "-0", "1e308", "4.9e-324", ".nan", "0x10", "1e400", "+1"]
NUM_VALUES_ELEMENTS_FULL = ["0", "-0", "-1", "1e-300", "1e308", "-1e308", "4.9e-324", "nan", ".nan", "inf", ".inf", "-.inf",
                    "0x10", "010", "1e400", "1e-400", "+1", "1_000", "5.", "1e"]
_DECIMAL = re.compile(r"^-?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def reader_number(text):
    """('ok', v), ('bad', None) or ('unknown', None): what model_io.cpp reads from a plain scalar."""
    if _DECIMAL.match(text):
        v = float(text)
        if math.isinf(v):
            return "bad", None  # too large for a double: rejected (documented)
        mantissa = re.sub(r"[eE].*$", "", text)
        if v == 0.0 and re.search(r"[1-9]", mantissa):
            return "unknown", None  # underflow to zero: yaml-cpp's stream conversion decides
        return "ok", v
    if text == "+1":
        return "unknown", None  # not from_chars; yaml-cpp's stream conversion reads +1
    return "bad", None


def func_number(text):
    """An expression field: a plain number is a constant, any other text an expression."""
    status, _ = reader_number(text)
    if status == "ok":
        return "ok"
    if text in ("+1",):
        return "ok"  # an expression: unary plus
    if text == "1e-400":
        return "unknown"
    if text == "5.":
        return "ok"
    return "bad"


def kind_ok(kind, v):
    if kind == "num":
        return True
    if kind == "pos":
        return v > 0
    if kind == "posinv":
        return v > 0 and math.isfinite(1.0 / v)
    if kind == "nonneg":
        return v >= 0
    if kind == "nonzero":
        return v != 0
    if kind == "unit":
        return 100 * 2.220446049250313e-16 <= v < 1
    raise ValueError(kind)


# ---------------------------------------------------------------------------------------------
# the campaign

class Campaign:
    def __init__(self, out, full=False):
        self.out = out
        self.full = full
        self.count = {}
        self.offsets = {}
        self.models = os.path.join(out, "models")
        os.makedirs(self.models, exist_ok=True)
        self.cases = []
        self.rng = random.Random(SEED)

    def pick(self, values, n):
        """All the values with --full; else n of them, the next n each call (cyclically), so that
        the fields of one kind share the values out between them."""
        if self.full or n >= len(values):
            return list(values)
        key = tuple(values)
        k = self.offsets.get(key, 0)
        self.offsets[key] = (k + n) % len(values)
        return [values[(k + j) % len(values)] for j in range(n)]

    def _id(self, cls):
        self.count[cls] = self.count.get(cls, 0) + 1
        return "%s-%04d" % (cls, self.count[cls])

    def model(self, cls, desc, text, expect, argv=None, model_error=True, **extra):
        """A model file case: text is str (UTF-8) or bytes."""
        assert expect in EXPECTATIONS, expect
        cid = self._id(cls)
        fname = cid + ".yaml"
        data = text.encode("utf-8") if isinstance(text, str) else text
        with open(os.path.join(self.models, fname), "wb") as f:
            f.write(data)
        case = {"id": cid, "class": cls, "desc": desc, "model": "models/" + fname,
                "argv": list(argv or RUN_SHORT), "expect": expect, "model_error": model_error}
        case.update(extra)
        self.cases.append(case)
        return case

    def command(self, cls, desc, argv, expect, model=None, model_error=False, **extra):
        assert expect in EXPECTATIONS, expect
        case = {"id": self._id(cls), "class": cls, "desc": desc, "model": model, "argv": list(argv),
                "expect": expect, "model_error": model_error}
        case.update(extra)
        self.cases.append(case)
        return case

    def write_manifest(self):
        ids = [c["id"] for c in self.cases]
        assert len(ids) == len(set(ids))
        with open(os.path.join(self.out, "cases.json"), "w") as f:
            json.dump({"seed": SEED, "cases": self.cases}, f, indent=1, sort_keys=True)
            f.write("\n")
        with open(os.path.join(self.out, "cmdlines.txt"), "w") as f:
            f.write("# skymbd hostile command lines: {model} the model file, {out} the output, {tmp} a scratch folder\n")
            for c in self.cases:
                if c["class"] == "cmdline":
                    f.write("%s [%s] %s\n    skymbd %s\n" % (c["id"], c["expect"], c["desc"], " ".join(c["argv"])))


def with_field(model, section, index, field, value):
    m = copy.deepcopy(model)
    target = m[section][index] if index is not None else m[section]
    target[field] = value
    return m


# ---- 1. syntax damage ------------------------------------------------------------------------

def gen_syntax(c):
    block = emit(slider_crank(), "block")
    flowtext = emit(fourbar(), "flow")
    jsontext = json.dumps(pendulum(), indent=2) + "\n"
    # truncation at every few bytes of a valid model (the whole text is valid: included once)
    for cut in list(range(0, len(block), 24 if c.full else 40)) + [len(block) - 1, len(block)]:
        c.model("syntax", "slider_crank (block style) truncated to %d of %d bytes" % (cut, len(block)), block[:cut],
                "succeed" if cut == len(block) else "may")
    for cut in range(0, len(flowtext), 53):
        c.model("syntax", "fourbar (flow style) truncated to %d of %d bytes" % (cut, len(flowtext)), flowtext[:cut], "may")
    for cut in range(0, len(jsontext), 61):
        c.model("syntax", "pendulum (JSON) truncated to %d of %d bytes" % (cut, len(jsontext)), jsontext[:cut], "may")
    c.model("syntax", "pendulum as JSON", jsontext, "succeed")
    c.model("syntax", "JSON with a trailing comma", jsontext.replace('"gravity": [\n    0,\n    -9.81\n  ]',
                                                                     '"gravity": [0, -9.81,]'), "may")
    c.model("syntax", "JSON with a // comment", "// a comment\n" + jsontext, "fail2")

    lines = block.split("\n")
    # bad indentation, line by line
    for k in (3, 5, 8, 12, 20, 27, 33, 40):
        if k >= len(lines) - 1 or not lines[k].strip():
            continue
        for what, new in (("indented one more", " " + lines[k]), ("indented one less", lines[k][1:]),
                          ("not indented", lines[k].lstrip()), ("indented by a tab", "\t" + lines[k].lstrip()),
                          ("tab after the indentation", lines[k].replace("  ", "\t", 1))):
            t = "\n".join(lines[:k] + [new] + lines[k + 1:])
            c.model("syntax", "line %d %s" % (k + 1, what), t, "may")
    c.model("syntax", "tab between key and value", block.replace("mass: 0.5", "mass:\t0.5", 1), "may")
    c.model("syntax", "whole file indented by tabs", block.replace("    ", "\t\t").replace("  ", "\t"), "fail2")
    # unclosed quotes and brackets
    c.model("syntax", "unclosed double quote in a name", block.replace("name: crank", 'name: "crank', 1), "fail2")
    c.model("syntax", "unclosed single quote in a name", block.replace("name: crank", "name: 'crank", 1), "fail2")
    c.model("syntax", "unclosed quote in a flow mapping", flowtext.replace("{name: crank,", '{name: "crank,', 1), "fail2")
    c.model("syntax", "unclosed bracket in a vector", block.replace("point_i: [0, 0]", "point_i: [0, 0", 1), "fail2")
    c.model("syntax", "unclosed brace of a flow body", flowtext.replace("1.5707963267948966}", "1.5707963267948966", 1),
            "fail2")
    c.model("syntax", "extra closing bracket", block.replace("point_i: [0, 0]", "point_i: [0, 0]]", 1), "fail2")
    c.model("syntax", "extra closing brace", flowtext.replace("1.5707963267948966}", "1.5707963267948966}}", 1), "fail2")
    c.model("syntax", "bracket closed by a brace", block.replace("point_i: [0, 0]", "point_i: [0, 0}", 1), "fail2")
    c.model("syntax", "unclosed flow list at the end", flowtext + "forces: [\n", "fail2")
    c.model("syntax", "100000 unclosed brackets", "bodies: " + "[" * 100000 + "\n", "fail2")
    c.model("syntax", "stray comma on its own line", block.replace("joints:", ",\njoints:", 1), "fail2")
    c.model("syntax", "stray comma at the end", block + ",\n", "fail2")
    c.model("syntax", "key without a colon", block.replace("gravity: [0, -9.81]", "gravity [0, -9.81]", 1), "fail2")
    c.model("syntax", "two colons", block.replace("mass: 0.5", "mass: : 0.5", 1), "fail2")
    c.model("syntax", "complex key", "? [a, b]\n: 1\n" + block, "fail2")
    c.model("syntax", "flow mapping as a key", "{a: 1}: 2\n" + block, "fail2")
    c.model("syntax", "duplicate top-level key", block + "gravity: [0, 0]\n", "fail2")
    c.model("syntax", "a second document", block + "---\nname: other\n", "fail2")
    c.model("syntax", "a second, empty document", block + "---\n", "may")
    c.model("syntax", "document start marker", "---\n" + block, "succeed")
    c.model("syntax", "document end marker", block + "...\n", "succeed")
    c.model("syntax", "YAML 1.2 directive", "%YAML 1.2\n---\n" + block, "succeed")
    c.model("syntax", "YAML 9.9 directive", "%YAML 9.9\n---\n" + block, "may")
    c.model("syntax", "TAG directive", "%TAG !e! tag:example.com,2000:\n---\n" + block, "may")
    c.model("syntax", "directive without a document", "%YAML 1.2\n", "fail2")
    c.model("syntax", "a literal block scalar as a name", block.replace("name: crank", "name: |\n      crank", 1), "fail2")
    c.model("syntax", "a folded scalar as a number", block.replace("mass: 0.5", "mass: >\n      0.5", 1), "fail2")
    c.model("syntax", "empty file", "", "fail2")
    c.model("syntax", "only blanks and newlines", "   \n\n  \n", "fail2")
    c.model("syntax", "only comments", "# a model\n# nothing else\n", "fail2")
    c.model("syntax", "only a document marker", "---\n", "fail2")
    c.model("syntax", "only a document end", "...\n", "fail2")
    c.model("syntax", "a scalar document", "hello\n", "fail2")
    c.model("syntax", "a list document", "- 1\n- 2\n", "fail2")
    c.model("syntax", "null document", "null\n", "fail2")
    c.model("syntax", "an empty mapping", "{}\n", "fail2")
    # BOM, line endings
    c.model("syntax", "UTF-8 byte order mark", b"\xef\xbb\xbf" + block.encode(), "0or3")
    c.model("syntax", "two byte order marks", b"\xef\xbb\xbf\xef\xbb\xbf" + block.encode(), "may")
    c.model("syntax", "byte order mark in the middle", block.replace("joints:", "\ufeffjoints:", 1), "may")
    c.model("syntax", "UTF-16 LE with its BOM", b"\xff\xfe" + block.encode("utf-16-le"), "fail2")
    c.model("syntax", "UTF-16 BE with its BOM", b"\xfe\xff" + block.encode("utf-16-be"), "fail2")
    c.model("syntax", "UTF-32 LE with its BOM", b"\xff\xfe\x00\x00" + block.encode("utf-32-le"), "fail2")
    c.model("syntax", "UTF-16 LE without a BOM", block.encode("utf-16-le"), "fail2")
    c.model("syntax", "CRLF line endings", block.replace("\n", "\r\n"), "succeed")
    c.model("syntax", "mixed CRLF and LF", "".join(l + ("\r\n" if i % 2 else "\n") for i, l in enumerate(lines)), "succeed")
    c.model("syntax", "lone CR line endings", block.replace("\n", "\r"), "may")
    c.model("syntax", "CR inside a line", block.replace("mass: 0.5", "mass:\r 0.5", 1), "may")
    c.model("syntax", "no final newline", block.rstrip("\n"), "succeed")
    # NUL and other control bytes, invalid UTF-8
    for where, at in (("at the start", 0), ("in a name", block.index("crank") + 2), ("in a number", block.index("0.5") + 1),
                      ("in a comment", None), ("at the end", len(block))):
        for byte in c.pick([b"\x00", b"\x01", b"\x08", b"\x1b", b"\x7f"], 2):
            raw = block.encode()
            if at is None:
                raw = raw + b"# note " + byte + b"\n"
            else:
                raw = raw[:at] + byte + raw[at:]
            c.model("syntax", "control byte %r %s" % (byte, where), raw, "fail2")
    c.model("syntax", "a NUL byte in a quoted name",
            block.replace("name: crank", 'name: "cr\x00ank"', 1).encode(), "fail2")
    c.model("syntax", "escaped NUL in a quoted name", block.replace("name: crank", 'name: "cr\\0ank"', 1), "fail2")
    c.model("syntax", "escaped newline in a quoted name", block.replace("name: crank", 'name: "cr\\nank"', 1), "fail2")
    for what, bad in (("a stray continuation byte", b"\x80"), ("0xff", b"\xff"), ("a truncated sequence", b"\xc3"),
                      ("an overlong slash", b"\xc0\xaf"), ("a surrogate", b"\xed\xa0\x80"),
                      ("a code point above U+10FFFF", b"\xf4\x90\x80\x80")):
        raw = block.encode()
        i = raw.index(b"crank") + 5
        c.model("syntax", "invalid UTF-8 (%s) in a body name" % what, raw[:i] + bad + raw[i:], "fail2")
        c.model("syntax", "invalid UTF-8 (%s) in a comment" % what, raw + b"# " + bad + b"\n", "fail2")
    c.model("syntax", "Latin-1 text (an e acute) in a comment", block.encode() + b"# caf\xe9\n", "fail2")
    c.model("syntax", "invalid UTF-8 in a key", block.encode().replace(b"mass:", b"ma\xffss:", 1), "fail2")
    c.model("syntax", "NEL (U+0085) as a line break", block.replace("\n", "\u0085"), "may")
    c.model("syntax", "line separator U+2028", block.replace("\n", "\u2028"), "may")
    c.model("syntax", "unicode names", block.replace("name: crank", 'name: "Kurbel-\u00e9\u4e2d\U0001f600"', 1)
            .replace("body_j: crank", 'body_j: "Kurbel-\u00e9\u4e2d\U0001f600"', 1)
            .replace("body_i: crank", 'body_i: "Kurbel-\u00e9\u4e2d\U0001f600"', 1), "0or3")
    # very long lines
    c.model("syntax", "a 1 MB comment line", block + "# " + "x" * (1 << 20) + "\n", "succeed")
    c.model("syntax", "a 1 MB blank line", block + " " * (1 << 20) + "\n", "may")
    c.model("syntax", "a 100 kB body name", block.replace("crank", "c" * 100000), "0or3")
    c.model("syntax", "a 100 kB unknown key", block + "k" * 100000 + ": 1\n", "fail2")
    c.model("syntax", "a 100 kB quoted unknown key", block + '"' + "k" * 100000 + '": 1\n', "fail2")
    c.model("syntax", "a number with 100000 digits after the point",
            block.replace("mass: 0.5", "mass: 0.5" + "0" * 100000 + "1", 1), "0or3")
    c.model("syntax", "a number with 400 digits (1e400)", block.replace("mass: 0.5", "mass: 1" + "0" * 400, 1), "fail2")
    c.model("syntax", "a number with 100000 leading zeros", block.replace("mass: 0.5", "mass: " + "0" * 100000 + "1", 1),
            "0or3")
    c.model("syntax", "a 1 MB vector", block.replace("point_i: [0, 0]", "point_i: [" + ", ".join(["0"] * 200000) + "]", 1),
            "fail2")
    # deep nesting
    for n in (10000, 100000):
        c.model("syntax", "%d nested flow lists" % n, "bodies: " + "[" * n + "]" * n + "\n", "fail2")
        c.model("syntax", "%d nested flow mappings" % n, "bodies: " + "{a: " * n + "1" + "}" * n + "\n", "fail2")
        c.model("syntax", "%d nested lists and mappings" % n, "bodies: " + "[{a: " * (n // 2) + "1" + "}]" * (n // 2) + "\n",
                "fail2")
        c.model("syntax", "%d nested block lists" % n, "bodies:\n" + "- " * n + "1\n", "fail2")
    c.model("syntax", "2000 nested block mappings",
            "bodies:\n" + "".join("  " * (k + 1) + "a:\n" for k in range(2000)) + "  " * 2001 + "b: 1\n", "fail2")
    c.model("syntax", "10000 nested lists in a body's position",
            block.replace("position: [0.176776695297, 0.176776695297]", "position: " + "[" * 10000 + "]" * 10000, 1), "fail2")
    c.model("syntax", "10000 nested lists in an unknown field of the simulation",
            block.replace("simulation:", "simulation:\n  deep: " + "[" * 10000 + "]" * 10000, 1), "fail2")
    # huge numbers of keys and elements
    # yaml-cpp reads the whole tree first: 100000 elements (10 MB) take several seconds
    big = 100000 if c.full else 20000
    slow = {"timeout": 60} if c.full else {}
    c.model("syntax", "%d unknown top-level keys" % big, block + "".join("k%d: %d\n" % (i, i) for i in range(big)), "fail2",
            **slow)
    c.model("syntax", "%d unknown keys in a body" % big,
            "bodies:\n  - name: a\n" + "".join("    k%d: 1\n" % i for i in range(big)), "fail2", **slow)
    c.model("syntax", "the same key %d times" % big, "bodies:\n  - name: a\n" + "    mass: 1\n" * big, "fail2", **slow)
    c.model("syntax", "%d joints to an unknown body" % big,
            "bodies:\n  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\njoints:\n" +
            "".join("  - {name: J%d, type: revolute, body_i: ground, point_i: [0, 0], body_j: zz, point_j: [0, 0]}\n" % i
                    for i in range(big)), "fail2", **slow)
    c.model("syntax", "%d bodies with one name" % big,
            "bodies:\n" + "  - {name: a, mass: 1, inertia: 1, position: [0, 0]}\n" * big, "fail2", **slow)
    free = {"name": "free", "bodies": [body("b%d" % i, 1, 1, [i, 0]) for i in range(5000)]}
    c.model("syntax", "5000 free bodies", emit(free), "0or3",
            argv=["run", "{model}", "-o", "{out}", "--t-end", "0.01", "--report-step", "0.01"])
    c.model("syntax", "a chain of 2000 links", emit(chain(2000)), "0or3",
            argv=["run", "{model}", "-o", "{out}", "--t-end", "0.002", "--report-step", "0.001", "--max-steps", "20000"])
    # random damage of the block text: a byte changed, inserted or removed (fixed seed)
    punct = b"[]{}:,-#&*!|>'\"%@`?\t\n "
    raw = block.encode()
    for k in range(40 if c.full else 20):
        i = c.rng.randrange(len(raw))
        op = k % 3
        if op == 0:
            t = raw[:i] + bytes([punct[c.rng.randrange(len(punct))]]) + raw[i + 1:]
            what = "changed"
        elif op == 1:
            t = raw[:i] + bytes([punct[c.rng.randrange(len(punct))]]) + raw[i:]
            what = "inserted"
        else:
            t = raw[:i] + raw[i + 1:]
            what = "removed"
        c.model("syntax", "random damage %d: a byte %s at %d" % (k + 1, what, i), t, "may")


# ---- 2. wrong types: bodies, top level, sections, simulation -------------------------------------

def gen_types(c):
    base = pendulum()
    medium = [(l, t) for l, t in TYPE_VALUES if l in TYPE_VALUES_MEDIUM]
    body_fields = [("name", "nameref"), ("mass", "posinv"), ("inertia", "posinv"), ("position", "vec2"),
                   ("angle", "num"), ("velocity", "vec2"), ("angular_velocity", "num")]
    for field, kind in body_fields:
        for label, text in (TYPE_VALUES if c.full else c.pick(medium, 8)):
            m = with_field(base, "bodies", 0, field, Raw(text))
            c.model("types", "body %s = %s (%s)" % (field, text or "<empty>", label), emit(m), type_expect(kind, label))
    for field, kind in (("name", "name"), ("gravity", "vec2")):
        for label, text in (TYPE_VALUES if c.full else c.pick(medium, 8)):
            m = copy.deepcopy(base)
            m[field] = Raw(text)
            c.model("types", "top-level %s = %s (%s)" % (field, text or "<empty>", label), emit(m), type_expect(kind, label))
    sim_fields = [("t_end", "pos"), ("report_step", "pos"), ("tol", "unit"), ("nr_tol", "unit"), ("solver", "choice"),
                  ("ordering", "choice")]
    for field, kind in sim_fields:
        for label, text in (TYPE_VALUES if c.full else c.pick(medium, 8)):
            m = with_field(base, "simulation", None, field, Raw(text))
            c.model("types", "simulation %s = %s (%s)" % (field, text or "<empty>", label), emit(m),
                    type_expect(kind, label), argv=RUN_FILE_SETTINGS)
    # the vector fields' components
    for field in ("position", "velocity"):
        for label, text in (("word", "abc"), ("bool", "true"), ("null", "~"), ("quoted", '"1"'), ("list", "[1]"),
                            ("map", "{a: 1}"), ("expression", '"t"')):
            m = with_field(base, "bodies", 0, field, [Raw(text), 0])
            c.model("types", "body %s x = %s (%s)" % (field, text, label), emit(m), "fail2")
    # the sections themselves
    sections = {
        "bodies": {"": "fail2", "~": "fail2", "[]": "fail2", "{}": "fail2", "1": "fail2", "abc": "fail2", "[1]": "fail2",
                   "[[]]": "fail2", "[~]": "fail2", "[{}]": "fail2", '"bodies"': "fail2"},
        "joints": {"": "fail2", "~": "fail2", "null": "fail2", "[]": "0or3", "{}": "fail2", "1": "fail2", "abc": "fail2",
                   "[1]": "fail2", "[[]]": "fail2", "[~]": "fail2", "[{}]": "fail2"},
        "drivers": {"": "fail2", "~": "fail2", "[]": "0or3", "{}": "fail2", "1": "fail2", "[1]": "fail2", "[~]": "fail2",
                    "[{}]": "fail2"},
        "forces": {"": "fail2", "~": "fail2", "[]": "0or3", "{}": "fail2", "1": "fail2", "[1]": "fail2", "[~]": "fail2",
                   "[{}]": "fail2"},
        "subsystems": {"": "fail2", "~": "fail2", "[]": "may", "{}": "fail2", "1": "fail2", "[1]": "fail2", "[~]": "fail2",
                       "[{}]": "fail2"},
        "simulation": {"": "fail2", "~": "fail2", "{}": "0or3", "[]": "fail2", "1": "fail2", "[1]": "fail2",
                       "[{}]": "fail2"},
    }
    for section, values in sections.items():
        for text, expect in values.items():
            m = copy.deepcopy(base)
            m[section] = Raw(text)
            c.model("types", "section %s = %s" % (section, text or "<empty>"), emit(m), expect)
    for text, expect in (("[]", "fail2"), ("1", "fail2"), ("abc", "fail2"), ('"x"', "fail2")):
        c.model("types", "the whole document is %s" % text, text + "\n", expect)
    m = copy.deepcopy(base)
    m["extra"] = 1
    c.model("types", "unknown top-level key", emit(m), "fail2")
    m = copy.deepcopy(base)
    m["Bodies"] = m.pop("bodies")
    c.model("types", "top-level key in the wrong case", emit(m), "fail2")
    m = copy.deepcopy(base)
    del m["bodies"]
    c.model("types", "no bodies section", emit(m), "fail2")
    for field in ("name", "mass", "inertia", "position"):
        m = copy.deepcopy(base)
        del m["bodies"][0][field]
        c.model("types", "body without %s" % field, emit(m), "fail2")
    for field in ("angle", "velocity", "angular_velocity"):
        m = copy.deepcopy(base)
        del m["bodies"][0][field]
        c.model("types", "body without %s (it has a default)" % field, emit(m), "0or3")
    m = with_field(base, "bodies", 0, "mas", 1)
    c.model("types", "body with a misspelt field", emit(m), "fail2")
    m = with_field(base, "bodies", 0, "dup", Entry("mass: 2"))
    c.model("types", "body with mass given twice", emit(m), "fail2")


# ---- 3. numeric extremes in every numeric field ----------------------------------------------

def gen_numeric(c):
    base = pendulum()
    NUM = NUM_VALUES if c.full else NUM_VALUES_MEDIUM
    NUM_EL = NUM_VALUES_ELEMENTS_FULL if c.full else NUM_VALUES_SHORT
    n_pick = {id(NUM): 12, id(NUM_EL): 5}
    targets = []  # (description, make(model, text), kind, component or None, other component, argv, values)
    for field, kind in (("mass", "posinv"), ("inertia", "posinv"), ("angle", "num"), ("angular_velocity", "num")):
        targets.append(("body " + field, base, ("bodies", 0, field, None), kind, RUN_SHORT, NUM))
    for field, comp in (("position", 0), ("position", 1), ("velocity", 0)):
        targets.append(("body %s %s" % (field, "xy"[comp]), base, ("bodies", 0, field, comp), "num", RUN_SHORT, NUM))
    targets.append(("gravity y", base, (None, None, "gravity", 1), "num", RUN_SHORT, NUM))
    for field in ("t_end", "report_step", "tol", "nr_tol"):
        kind = "unit" if "tol" in field else "pos"
        targets.append(("simulation " + field, base, ("simulation", None, field, None), kind, RUN_FILE_SETTINGS, NUM))
    # the elements' numeric fields
    for etype, field, comp, kind in (
            ("revolute", "point_i", 0, "num"), ("revolute", "point_j", 1, "num"),
            ("translational", "axis", 0, "axis"), ("translational", "angle", None, "num"),
            ("fixed", "angle", None, "num"), ("fixed", "point_j", 0, "num"),
            ("distance", "distance", None, "pos"), ("distance", "point_j", 0, "num"),
            ("revolute_translational", "distance", None, "num"), ("revolute_translational", "axis", 1, "axis"),
            ("point_on_line", "axis", 0, "axis"), ("gear", "ratio", None, "nonzero"), ("gear", "angle", None, "num"),
            ("rack_pinion", "radius", None, "nonzero"), ("rack_pinion", "offset", None, "num"),
            ("rack_pinion", "point_j", 0, "num"),
            ("spring_damper", "stiffness", None, "nonneg"), ("spring_damper", "free_length", None, "nonneg"),
            ("spring_damper", "damping", None, "nonneg"), ("spring_damper", "actuator", None, "func"),
            ("rotational_spring_damper", "stiffness", None, "nonneg"),
            ("rotational_spring_damper", "free_angle", None, "num"),
            ("rotational_spring_damper", "damping", None, "nonneg"),
            ("force", "point", 0, "num"), ("force", "force", 0, "func"), ("torque", "torque", None, "func"),
            ("coordinate", "position", None, "func"), ("joint", "position", None, "func")):
        model, section, index = HOSTS[etype][0]()
        targets.append(("%s %s%s" % (etype, field, "" if comp is None else " " + "xy"[comp]), model,
                        (section, index, field, comp), kind, RUN_SHORT, NUM_EL))
    for desc, model, (section, index, field, comp), kind, argv, values in targets:
        for text in c.pick(values, n_pick[id(values)]):
            m = copy.deepcopy(model)
            holder = m if section is None else (m[section] if index is None else m[section][index])
            if comp is None:
                holder[field] = Raw(text)
            else:
                vec = list(holder[field])
                vec[comp] = Raw(text)
                holder[field] = vec
            if kind == "func":
                status = func_number(text)
                expect = {"ok": "0or3", "bad": "fail2", "unknown": "may"}[status]
            else:
                status, v = reader_number(text)
                if status == "bad":
                    expect = "fail2"
                elif status == "unknown":
                    expect = "may"
                elif kind == "axis":
                    other = holder[field][1 - comp]
                    expect = "0or3" if (v != 0 or float(other) != 0) else "fail2"
                elif kind_ok(kind, v):
                    expect = "0or3"
                    if field == "t_end" and v / 0.02 > 1e7:
                        expect = "fail2"
                    if field == "report_step" and 0.1 / v > 1e7:
                        expect = "fail2"
                else:
                    expect = "fail2"
            c.model("numeric", "%s = %s" % (desc, text), emit(m), expect, argv=argv)


# ---- 4. references -----------------------------------------------------------------------------

def gen_refs(c):
    def case(desc, m, expect, argv=None):
        c.model("refs", desc, emit(m), expect, argv=argv)

    dp = double_pendulum()
    for field in ("body_i", "body_j"):
        case("joint %s names an unknown body" % field, with_field(dp, "joints", 1, field, "nobody"), "fail2")
        case("joint %s names a body in the wrong case" % field, with_field(dp, "joints", 1, field, "Upper"), "fail2")
        case("joint %s is 'Ground' (case)" % field, with_field(dp, "joints", 0, field, "Ground"), "fail2")
    m, s, i = host_joint_driver()
    case("joint driver names an unknown joint", with_field(m, s, i, "joint", "nojoint"), "fail2")
    case("joint driver names a body, not a joint", with_field(m, s, i, "joint", "crank"), "fail2")
    case("joint driver names itself", with_field(m, s, i, "joint", "motor"), "fail2")
    m, s, i = host_coordinate_driver()
    case("coordinate driver on an unknown body", with_field(m, s, i, "body", "nobody"), "fail2")
    case("coordinate driver on the ground", with_field(m, s, i, "body", "ground"), "fail2")
    for etype in ("force", "torque"):
        m, s, i = HOSTS[etype][0]()
        case("%s on an unknown body" % etype, with_field(m, s, i, "body", "nobody"), "fail2")
        case("%s on the ground" % etype, with_field(m, s, i, "body", "ground"), "fail2")
    for etype in ("spring_damper", "rotational_spring_damper"):
        m, s, i = HOSTS[etype][0]()
        case("%s body_j unknown" % etype, with_field(m, s, i, "body_j", "nobody"), "fail2")
        other = m[s][i]["body_j"]
        case("%s joins a body to itself" % etype, with_field(m, s, i, "body_i", other), "fail2")
        case("%s between the ground and the ground" % etype, with_field(m, s, i, "body_j", "ground"), "fail2")
    m, s, i = host_gear()
    case("gear carrier unknown", with_field(m, s, i, "carrier", "nobody"), "fail2")
    case("gear carrier is body_i", with_field(m, s, i, "carrier", "pinion"), "fail2")
    case("gear carrier is body_j", with_field(m, s, i, "carrier", "wheel"), "fail2")
    mm = copy.deepcopy(m)
    del mm["joints"][1]
    case("gear whose wheel is not pinned to the carrier", mm, "fail2")
    mm = copy.deepcopy(m)
    mm["joints"][1]["type"] = "distance"
    case("gear whose wheel is held by a rod, not a pin", mm, "fail2")
    # self-joints, ground-to-ground, for every joint type
    for etype, (make, _) in HOSTS.items():
        if etype not in ALIASES:
            continue
        m, s, i = make()
        j = m[s][i]
        other = j["body_j"] if j["body_i"] == "ground" else j["body_i"]
        case("%s joint joins a body to itself" % etype,
             with_field(with_field(m, s, i, "body_i", other), s, i, "body_j", other), "fail2")
        case("%s joint between the ground and the ground" % etype,
             with_field(with_field(m, s, i, "body_i", "ground"), s, i, "body_j", "ground"), "fail2")
    # duplicates
    m = copy.deepcopy(dp)
    m["bodies"][1]["name"] = "upper"
    case("two bodies with one name", m, "fail2")
    m = copy.deepcopy(dp)
    m["joints"][1]["name"] = "J1"
    case("two joints with one name", m, "fail2")
    m, s, i = host_joint_driver()
    case("a driver named as a joint", with_field(m, s, i, "name", "O"), "fail2")
    m, s, i = host_coordinate_driver()
    m["drivers"].append({"name": "shaker", "type": "coordinate", "body": "arm", "coordinate": "phi", "position": 0})
    case("two drivers with one name", m, "fail2")
    m, s, i = host_coordinate_driver()
    m["drivers"].append({"name": "second", "type": "coordinate", "body": "cart", "coordinate": "x", "position": 0})
    case("two drivers on one coordinate", m, "fail2")
    m, s, i = host_joint_driver()
    m["drivers"].append({"name": "second", "type": "joint", "joint": "O", "position": "t"})
    case("two drivers on one joint", m, "fail2")
    m = loads_model()
    m["forces"][1]["name"] = "push"
    case("two loads with one name (allowed)", m, "0or3")
    m = loads_model()
    for f in m["forces"]:
        del f["name"]
    case("loads without names (default names)", m, "0or3")
    m = copy.deepcopy(dp)
    m["bodies"][0]["name"] = "ground"
    case("a body named ground", m, "fail2")
    m = copy.deepcopy(dp)
    m["bodies"][0]["name"] = "Ground"
    for j in m["joints"]:
        for k in ("body_i", "body_j"):
            if j[k] == "upper":
                j[k] = "Ground"
    case("a body named Ground (case differs: allowed)", m, "0or3")
    # driver on a joint of the wrong type
    for jt in ("fixed", "distance", "gear", "point_on_line"):
        make = {"fixed": host_fixed, "distance": host_distance, "gear": host_gear, "point_on_line": host_slot}[jt]
        m, s, i = make()
        m["drivers"] = [{"name": "drv", "type": "joint", "joint": m["joints"][i]["name"], "position": "t"}]
        case("joint driver on a %s joint" % jt, m, "fail2")
    m, s, i = host_coordinate_driver()
    for coord in ("z", "X", "PHI", "theta", "0"):
        case("coordinate driver coordinate '%s'" % coord, with_field(m, s, i, "coordinate", coord), "fail2")
    m = loads_model()
    m["forces"][0]["frame"] = "local"
    case("force frame 'local'", m, "fail2")
    # names that are hard to print or to put into a CSV header
    for desc, name, expect in (("a comma", "a,b", "0or3"), ("a double quote", 'a"b', "0or3"), ("a hash", "a #b", "0or3"),
                               ("only a space", " ", "0or3"), ("leading and trailing spaces", " rod ", "0or3"),
                               ("a tab escape", "a\tb", "fail2"), ("a newline escape", "a\nb", "fail2"),
                               ("an escape character", "a\x1bb", "fail2"), ("a DEL", "a\x7fb", "fail2"),
                               ("'null' quoted", "null", "0or3"), ("a number", "12", "0or3"), ("10000 characters", "r" * 10000,
                                                                                              "0or3"),
                               ("the variable t", "t", "0or3"), ("a colon and space", "a: b", "0or3"),
                               ("a percent sign", "%d%s%n", "0or3"), ("a backslash", "a\\b", "0or3"),
                               ("unicode", "\u03b8\u2081", "0or3"), ("a right-to-left mark", "a\u200fb", "0or3")):
        m = pendulum()
        m["bodies"][0]["name"] = name
        m["joints"][0]["body_j"] = name
        case("body name with %s" % desc, m, expect)
    m = pendulum()
    m["name"] = "x" * 100000
    case("a model name of 100000 characters", m, "0or3")
    m = pendulum()
    m["name"] = "%s%n%s%n"
    case("a model name with printf conversions", m, "0or3")
    # every body tied to the ground only (each its own pendulum)
    m = {"name": "pendulums", "bodies": [body("p%d" % k, 1, R12, [0.5, -k]) for k in range(5)],
         "joints": [pin("J%d" % k, "ground", [0, -k], "p%d" % k, [-0.5, 0]) for k in range(5)]}
    case("five bodies, each joined to the ground only", m, "0or3")
    m = {"name": "loose", "bodies": [body("a", 1, R12, [0, 0]), body("b", 1, R12, [3, 0])],
         "joints": [pin("J", "ground", [-0.5, 0], "a", [-0.5, 0])]}
    case("a body no joint refers to (it falls free)", m, "0or3")


# ---- 5. every joint, driver and load type, each field broken in turn ---------------------------

def gen_elements(c):
    medium = [(label, text) for label, text in TYPE_VALUES if label in TYPE_VALUES_MEDIUM]
    for etype, (make, fields) in HOSTS.items():
        model, section, index = make()
        element = model[section][index]
        for field, kind, required in fields:
            if field not in element:
                continue
            # a name other elements refer to
            if field == "name" and section == "joints" and any(
                    d.get("joint") == element["name"] for d in model.get("drivers", [])):
                kind = "nameref"
            if field == "type":
                m = copy.deepcopy(model)
                del m[section][index]["type"]
                c.model("elements", "%s: without type" % etype, emit(m), "fail2")
                for text in (("Revolute", "unknown", "", "~", "[revolute]", "1", '"%s "' % etype) if c.full else
                             ("Revolute", "", '"%s "' % etype)):
                    m = with_field(model, section, index, field, Raw(text))
                    c.model("elements", "%s: type = %s" % (etype, text or "<empty>"), emit(m), "fail2")
                continue
            for label, text in c.pick(medium, 3):
                m = with_field(model, section, index, field, Raw(text))
                c.model("elements", "%s: %s = %s (%s)" % (etype, field, text or "<empty>", label), emit(m),
                        type_expect(kind, label))
            m = copy.deepcopy(model)
            del m[section][index][field]
            c.model("elements", "%s: without %s" % (etype, field), emit(m), "fail2" if required else "0or3")
            if c.full or required:
                m = with_field(model, section, index, "dup_" + field, Entry("%s: %s" % (field, flow(element[field]))))
                c.model("elements", "%s: %s given twice" % (etype, field), emit(m), "fail2")
        foreign, text = FOREIGN[etype]
        m = with_field(model, section, index, foreign, Raw(text))
        c.model("elements", "%s: with field '%s' of another type" % (etype, foreign), emit(m), "fail2")
        m = with_field(model, section, index, "colour", Raw("red"))
        c.model("elements", "%s: with an unknown field" % etype, emit(m), "fail2")
        if etype in ALIASES:
            m = with_field(model, section, index, "type", ALIASES[etype])
            c.model("elements", "%s: by its alias %s" % (etype, ALIASES[etype]), emit(m), "0or3")
        m = copy.deepcopy(model)
        m[section][index] = Raw("{}")
        c.model("elements", "%s: an empty mapping" % etype, emit(m), "fail2")
        m = copy.deepcopy(model)
        m[section] = [Raw(flow(e)) if k != index else Raw("just text") for k, e in enumerate(m[section])]
        c.model("elements", "%s: a scalar instead of a mapping" % etype, emit(m), "fail2")
        c.model("elements", "%s: the valid host model" % etype, emit(model), "succeed")
        c.model("elements", "%s: the valid host model in block style" % etype, emit(model, "block"), "succeed")


# ---- 6. expressions ----------------------------------------------------------------------------

def gen_expressions(c):
    syntax_bad = ["2*", "(t", "t)", "2t", "t**2", "sin()", "sin(t, t)", "atan2(t)", "step(t, 0, 0)", "", " ", "t +* 2",
                  "1e", "1e+", "..5", "t^", "^t", "()", "sin t", "SIN(t)", "Pi", "x", "e", "T", "t t", "t;1", "t, 1", "[t]",
                  "$t", "t%2", "t==1", "t>1", "t&&1", "1?2:3", "unknown(t)", "sqrt", "sin(", "\u03c0*t", "t\u00b72",
                  "_t", "t_", "1..2", "exp", "pi()", "t(2)", "2 3", "0x10*t", "1_000*t", "inf*t", "nan",
                  "t/", "/t", "atan2(1, 2, 3)", "step(t, 0, 0, 1)", "step(t, 0, 0, 1, 1, 1)", "abs()", "log(t, 2)",
                  "sinh t", "#t", "t #c", "\\t", "'t'", "t\\n"]
    constant_bad = ["1/0", "0/0", "sqrt(-1)", "log(0)", "log(-1)", "asin(2)", "acos(-2)", "10^400", "exp(1000)",
                    "step(t, 1, 0, 0, 1)", "step(t, 0, 0, 0, 1)", "1e308*10", "-1/0", "(-8)^(1/3)", "0^-1", "atanh(1)",
                    "log(0)*t", "sqrt(-4)*t+1", "asin(2)+t"]
    constant_odd = ["tan(pi/2)", "0^0", "1e-400", "exp(-1000)", "1e308*1e308*t", "sin(1e300)"]
    # (expression, expectation for a torque, for a driver's position)
    runtime = [("1/t", "fail3", "fail3"), ("log(t)", "fail3", "fail3"), ("sqrt(t)", "0or3", "fail3"),
               ("sqrt(t-1)", "fail3", "fail3"), ("1/(t-0.05)", "0or3", "0or3"), ("exp(1000*t)", "0or3", "0or3"),
               ("exp(1e5*t)", "0or3", "0or3"), ("t^-1", "fail3", "fail3"), ("abs(t)", "0or3", "0or3"),
               ("step(t, 0, 0, 0.05, 1)", "0or3", "0or3"), ("tan(100*t)", "0or3", "0or3"), ("1/sin(t)", "fail3", "fail3"),
               ("log(abs(t))", "fail3", "fail3"), ("t^t", "0or3", "fail3"), ("sin(1e6*t)", "0or3", "0or3"),
               ("1e300*t", "0or3", "0or3"), ("1e308*t*t", "0or3", "0or3"), ("asin(10*t)", "0or3", "0or3"),
               ("acos(t+0.99)", "fail3", "fail3"), ("step(t, t, 0, 1, 1)", "0or3", "0or3"),
               ("atan2(t, 0)", "0or3", "0or3"), ("atan2(0, 0)", "may", "may"), ("2^3^2*t", "0or3", "0or3"),
               ("-t^2", "0or3", "0or3"), ("2*-t+3", "0or3", "0or3"), ("t/t", "0or3", "0or3"), ("t - t", "0or3", "0or3"),
               ("1e-320*t", "0or3", "0or3"), ("cosh(1e4*t)", "0or3", "0or3"), ("exp(-1/t)", "may", "may"),
               ("(t-0.05)^(1/3)", "may", "may"), ("abs(t-0.05)", "0or3", "0or3"), ("--t", "0or3", "0or3"),
               ("t---t", "0or3", "0or3"), ("+-+-t", "0or3", "0or3")]
    long_ok = [("t" + "+t" * 10000, "10001 terms t+t+...+t"), ("+".join("sin(%d*t)" % k for k in range(1, 301)),
                                                              "300 different sines"),
               ("sin(" * 50 + "t" + ")" * 50, "50 nested sines"),
               ("*".join(["t"] * 1000), "t*t*...*t, 1000 factors"), ("1." + "0" * 100000 + "1*t", "a 100000-digit number"),
               ("t" + " " * 100000, "100000 trailing blanks"), ("2*pi*t" + "\n" * 3, "line breaks at the end")]
    long_hostile = [("(" * 1000 + "t" + ")" * 1000, "1000 nested parentheses"),
                    ("(" * 100000 + "t" + ")" * 100000, "100000 nested parentheses"),
                    ("-" * 100000 + "t", "100000 unary minus signs"), ("t^" * 10000 + "1", "10000 chained powers"),
                    ("t" + "*t" * 20000, "t*t*...*t, 20001 factors"), ("sin(" * 1000 + "t" + ")" * 1000, "1000 nested sines"),
                    ("t" * 10000, "a 10000-character variable name"), ("(" * 100000 + "t", "100000 unclosed parentheses"),
                    ("+".join("t^%d" % k for k in range(1, 2001)), "a polynomial of degree 2000"),
                    ("exp(" * 30 + "t" + ")" * 30, "30 nested exponentials")]

    def torque_model(expr):
        m = loads_model()
        m["forces"][1]["torque"] = expr
        return m

    def driver_model(expr):
        m, s, i = host_joint_driver()
        m[s][i]["position"] = expr
        return m

    def coord_model(expr):
        m, s, i = host_coordinate_driver()
        m[s][i]["position"] = expr
        return m

    def force_model(expr):
        m = loads_model()
        m["forces"][0]["force"] = [expr, 0]
        return m

    def actuator_model(expr):
        m, s, i = host_spring()
        m[s][i]["actuator"] = expr
        return m

    for k, expr in enumerate(syntax_bad):
        for where, make in (("torque", torque_model), ("joint driver", driver_model)):
            if where != "torque" and k >= 20 and not c.full:
                continue
            c.model("expressions", "%s '%s' (bad syntax or unknown name)" % (where, expr), emit(make(expr)), "fail2")
    for expr in syntax_bad[:12]:
        c.model("expressions", "force x '%s' (bad syntax)" % expr, emit(force_model(expr)), "fail2")
        c.model("expressions", "actuator '%s' (bad syntax)" % expr, emit(actuator_model(expr)), "fail2")
    for expr in constant_bad:
        for where, make in (("torque", torque_model), ("joint driver", driver_model), ("coordinate driver", coord_model)):
            c.model("expressions", "%s '%s' (a constant part not finite or not real)" % (where, expr), emit(make(expr)),
                    "fail2")
    for expr in constant_odd:
        for where, make in (("torque", torque_model), ("joint driver", driver_model)):
            c.model("expressions", "%s '%s' (an odd constant)" % (where, expr), emit(make(expr)), "may")
    for expr, e_torque, e_driver in runtime:
        c.model("expressions", "torque '%s'" % expr, emit(torque_model(expr)), e_torque)
        c.model("expressions", "joint driver '%s'" % expr, emit(driver_model(expr)), e_driver)
        if c.full or len(expr) % 2:  # about half of them on the coordinate driver and the actuator
            c.model("expressions", "coordinate driver '%s'" % expr, emit(coord_model(expr)), e_driver)
            c.model("expressions", "actuator '%s'" % expr, emit(actuator_model(expr)), e_torque)
    for expr, desc in long_ok:
        c.model("expressions", "torque: %s" % desc, emit(torque_model(expr)), "0or3")
        # a driver needs f'' too: 50 nested sines differentiate twice into 328 801 characters,
        # more than muparser takes, and the driver is refused at its field (exit 2)
        c.model("expressions", "joint driver: %s" % desc, emit(driver_model(expr)),
                "fail2" if "nested sines" in desc else "0or3")
    for expr, desc in long_hostile:
        c.model("expressions", "torque: %s" % desc, emit(torque_model(expr)), "may")
        c.model("expressions", "joint driver: %s" % desc, emit(driver_model(expr)), "may")
    # expressions written in other ways
    m = loads_model()
    m["forces"][1]["torque"] = Raw("t^2")
    c.model("expressions", "an unquoted expression (plain scalar t^2)", emit(m), "0or3")
    m = loads_model()
    m["forces"][1]["torque"] = Raw("-t")
    c.model("expressions", "an unquoted expression (plain scalar -t)", emit(m), "0or3")
    m = loads_model()
    m["forces"][1]["torque"] = Raw("*t")
    c.model("expressions", "an unquoted expression starting with * (an alias)", emit(m), "fail2")
    m = loads_model()
    m["forces"][1]["torque"] = Raw("'sin(t)'")
    c.model("expressions", "single-quoted expression", emit(m), "0or3")
    text = emit(loads_model()).replace("torque: 0.3", 'torque: "2*\n      t"')
    c.model("expressions", "an expression broken over two lines", text, "0or3")
    text = emit(loads_model(), "block").replace("torque: 0.3", "torque: |\n      2*pi*\n      t")
    c.model("expressions", "an expression in a literal block scalar", text, "0or3")


# ---- 7. anchors, aliases, merges ----------------------------------------------------------------

def gen_aliases(c):
    def mk(text, desc, expect):
        c.model("aliases", desc, text, expect)

    b = "bodies:\n  - {name: rod, mass: &m 1, inertia: &j 0.0833333333333, position: &p [0.5, 0]}\n"
    j = "joints:\n  - {name: pivot, type: revolute, body_i: ground, point_i: [0, 0], body_j: rod, point_j: [-0.5, 0]}\n"
    mk(b + "  - {name: rod2, mass: *m, inertia: *j, position: [1.5, 0]}\n" + j, "numbers shared by aliases", "0or3")
    mk(b + "  - {name: rod2, mass: *m, inertia: *j, position: *p}\n" + j, "a vector shared by an alias", "0or3")
    mk("bodies:\n  - &rod {name: rod, mass: 1, inertia: 1, position: [0, 0]}\n  - *rod\n", "a body repeated by an alias",
       "fail2")
    mk("bodies: &bs\n  - {name: rod, mass: 1, inertia: 1, position: [0, 0]}\njoints: *bs\n",
       "the bodies list reused as joints", "fail2")
    mk(b + j + "forces:\n  - {name: f, type: torque, body: rod, torque: *m}\n", "an alias of a number as a torque", "0or3")
    mk("bodies:\n  - {name: rod, mass: 1, inertia: 1, position: [0, 0], angle: &e \"t\"}\n",
       "an anchored expression text as an angle", "fail2")
    mk(b + j + "forces:\n  - {name: f, type: torque, body: rod, torque: &tq \"sin(t)\"}\n"
       "  - {name: g, type: torque, body: rod, torque: *tq}\n", "an expression shared by an alias", "0or3")
    # recursion
    mk("bodies: &a [*a]\n", "a list that contains itself", "fail2")
    mk("&a {bodies: *a}\n", "the root mapping inside itself", "fail2")
    mk("bodies: &a [[[[*a]]]]\n", "a list that contains itself four levels down", "fail2")
    mk("bodies:\n  - &b {name: rod, mass: 1, inertia: 1, position: [0, 0], velocity: *b}\n", "a body inside itself", "fail2")
    mk("bodies: &a\n  - name: rod\n    mass: 1\n    inertia: 1\n    position: *a\n", "block style self-reference", "fail2")
    mk("a: &a [*b]\n", "an alias to an anchor defined nowhere", "fail2")
    mk("bodies:\n  - {name: rod, mass: *m, inertia: 1, position: [0, 0]}\n  - {name: r2, mass: &m 1, inertia: 1, position: [0, 0]}\n",
       "an alias before its anchor", "fail2")
    mk(b + j + "simulation: {t_end: *nope}\n", "an undefined alias", "fail2")
    mk(b + j + "*m : 1\n", "an alias as a key", "fail2")
    mk(b.replace("&m 1", "&m 2", 1) + "  - {name: rod2, mass: &m 3, inertia: *j, position: [1.5, 0]}\n"
       "  - {name: rod3, mass: *m, inertia: *j, position: [2.5, 0]}\n" + j, "an anchor defined twice", "0or3")
    mk("bodies:\n  - {name: rod, mass: &n , inertia: 1, position: [0, 0]}\n  - {name: r2, mass: *n, inertia: 1, position: [1, 0]}\n",
       "an alias of an empty value", "fail2")
    mk(b + j + "simulation: &s {t_end: 0.1}\n", "an anchor nothing refers to", "0or3")
    mk(b + j + "&dangling\n", "an anchor on nothing at the end", "may")
    mk(b.replace("&m", "&m[x]", 1), "an anchor name with brackets", "may")
    mk(b.replace("&m 1", "!!float &m 1", 1) + "  - {name: r2, mass: *m, inertia: *j, position: [1.5, 0]}\n" + j,
       "a tag and an anchor", "0or3")
    # bombs
    text = "bodies:\n  - {name: rod, mass: 1, inertia: 1, position: [0, 0]}\nname: &x0 \"lol\"\nsimulation:\n"
    text += "".join("  k%d: &x%d [%s]\n" % (k, k, ", ".join(["*x%d" % (k - 1)] * 9)) for k in range(1, 10))
    mk(text, "billion laughs: 9 levels of 9 aliases in unknown settings", "fail2")
    text = "bodies: &x0 [{name: rod, mass: 1, inertia: 1, position: [0, 0]}]\nforces:\n"
    for k in range(1, 12):
        text += "  - &x%d [%s]\n" % (k, ", ".join(["*x%d" % (k - 1)] * 10))
    mk(text, "11 levels of 10 aliases in the forces", "fail2")
    text = "a: &a [" + ", ".join(["1"] * 100000) + "]\nbodies: [" + ", ".join(["*a"] * 200) + "]\n"
    mk(text, "a 100000-item list aliased 200 times (2e7 nodes)", "fail2")
    text = "a: &a [" + ", ".join(["1"] * 1000) + "]\nb: &b [" + ", ".join(["*a"] * 100) + "]\nname: [" + \
           ", ".join(["*b"] * 50) + "]\nbodies:\n  - {name: rod, mass: 1, inertia: 1, position: [0, 0]}\n"
    mk(text, "5e6 nodes through aliases, below the limit", "fail2")
    text = "bodies:\n  - {name: rod, mass: 1, inertia: 1, position: &p [0, 0]}\n" + \
           "".join("  - {name: r%d, mass: 1, inertia: 1, position: *p}\n" % k for k in range(3000))
    mk(text, "one vector aliased by 3000 bodies", "0or3")
    # merge keys (not supported: documented)
    mk("base: &base {mass: 1, inertia: 1}\nbodies:\n  - {<<: *base, name: rod, position: [0, 0]}\n",
       "a merge key in a body (and an unknown top-level key)", "fail2")
    mk("bodies:\n  - &base {name: rod, mass: 1, inertia: 1, position: [0, 0]}\n  - {<<: *base, name: r2}\n",
       "a merge key in a body", "fail2")
    mk(b + j + "simulation: {<<: {t_end: 0.1}}\n", "a merge key in the settings", "fail2")
    mk("bodies:\n  - &a {name: rod, mass: 1}\n  - &b {inertia: 1, position: [0, 0]}\n  - {<<: [*a, *b], name: r2}\n",
       "a merge of two mappings", "fail2")
    mk("bodies:\n  - &a {name: rod, mass: 1, inertia: 1, position: [0, 0], <<: *a}\n", "a merge of a mapping into itself",
       "fail2")
    mk("<<: {name: x}\n" + b + j, "a merge key at the top", "fail2")


# ---- 8. physically hostile mechanisms ------------------------------------------------------------

def fourbar_model(name, a, b, cc, d, theta, driven=None, t_end=None):
    """A four-bar: ground pivots A = (0, 0), D = (d, 0); crank AB (a), coupler BC (b), follower DC (cc),
    assembled (if it can be) at crank angle theta, elbow up; unit-density rods."""
    Bx, By = a * math.cos(theta), a * math.sin(theta)
    dx, dy = d - Bx, -By
    L = math.hypot(dx, dy)
    if L == 0:
        L = 1e-12
    # C on circles |C - B| = b and |C - D| = cc
    x = (b * b - cc * cc + L * L) / (2 * L)
    h2 = b * b - x * x
    h = math.sqrt(h2) if h2 > 0 else 0.0
    ux, uy = dx / L, dy / L
    Cx, Cy = Bx + x * ux - h * uy, By + x * uy + h * ux
    if h2 < 0:  # cannot close: put the coupler along BD anyway (the assembly must fail)
        Cx, Cy = Bx + b * ux, By + b * uy

    def rod(nm, P, Q, L0):
        m = L0
        ang = math.atan2(Q[1] - P[1], Q[0] - P[0])
        return body(nm, m, m * L0 * L0 / 12, [(P[0] + Q[0]) / 2, (P[1] + Q[1]) / 2], ang)
    m = {"name": name, "gravity": [0, -9.81],
         "bodies": [rod("crank", (0, 0), (Bx, By), a), rod("coupler", (Bx, By), (Cx, Cy), b),
                    rod("follower", (d, 0), (Cx, Cy), cc)],
         "joints": [pin("A", "ground", [0, 0], "crank", [-a / 2, 0]), pin("B", "crank", [a / 2, 0], "coupler", [-b / 2, 0]),
                    pin("C", "coupler", [b / 2, 0], "follower", [cc / 2, 0]),
                    pin("D", "follower", [-cc / 2, 0], "ground", [d, 0])]}
    if driven:
        m["drivers"] = [driven]
    return m


def gen_physics(c):
    def case(desc, m, expect, argv=None, **kw):
        c.model("physics", desc, emit(m), expect, argv=argv, **kw)

    p = pendulum()
    for field, v, expect in (("mass", 0, "fail2"), ("mass", -1, "fail2"), ("inertia", 0, "fail2"),
                             ("inertia", -1, "fail2"), ("mass", 1e-300, "0or3"), ("mass", 1e300, "0or3"),
                             ("inertia", 1e-300, "0or3"), ("inertia", 1e300, "0or3"), ("mass", 5e-324, "fail2"),
                             ("velocity", [1e300, 0], "0or3"), ("angular_velocity", 1e300, "0or3"),
                             ("angular_velocity", 1e6, "0or3"), ("angle", 1e300, "0or3"), ("position", [1e17, 0], "0or3"),
                             ("position", [1e300, -1e300], "0or3")):
        case("pendulum with %s %r" % (field, v), with_field(p, "bodies", 0, field, v), expect)
    dp = double_pendulum()
    for m1, m2 in ((1e-12, 1e12), (1e12, 1e-12), (1e-150, 1e150)):
        m = copy.deepcopy(dp)
        m["bodies"][0]["mass"], m["bodies"][1]["mass"] = m1, m2
        m["bodies"][0]["inertia"], m["bodies"][1]["inertia"] = m1 / 12, m2 / 12
        case("double pendulum with masses %g and %g" % (m1, m2), m, "0or3")
    m = chain(8)
    for k, b in enumerate(m["bodies"]):
        b["mass"] = 1e-9 if k % 2 else 1e9
        b["inertia"] = b["mass"] / 12
    case("a chain of 8 with masses alternating 1e-9 and 1e9", m, "0or3")
    # far away
    for off in (1e17, 1e100):
        m = pendulum()
        m["bodies"][0]["position"] = [off + 0.5, 0.0]
        m["joints"][0]["point_i"] = [off, 0.0]
        case("a pendulum %g m from the origin" % off, m, "0or3")
    m = {"name": "far", "bodies": [body("b", 1, 1, [1e17, 1e17])]}
    case("a free body 1e17 m away", m, "0or3")
    m = {"name": "far", "gravity": [0, 0], "bodies": [body("b", 1, 1, [1e300, 0], velocity=[1e300, 0])]}
    case("a free body at 1e300 m moving at 1e300 m/s", m, "0or3")
    # unassemblable
    case("a four-bar whose links cannot close (ground 10, links 1)", fourbar_model("open4", 1, 1, 1, 10, 1.0), "fail3")
    case("a four-bar whose links cannot close (ground 3, coupler 0.2)", fourbar_model("open4b", 1, 0.2, 0.5, 3, 0.5), "fail3")
    m = slider_crank()
    m["joints"][3]["point_i"] = [0, 5]
    case("a slider-crank whose rail is out of reach", m, "fail3")
    m = {"name": "twostrings", "bodies": [body("bob", 1, 0.01, [2.5, 0])],
         "joints": [{"name": "s1", "type": "distance", "body_i": "ground", "point_i": [0, 0], "body_j": "bob",
                     "point_j": [0, 0], "distance": 1},
                    {"name": "s2", "type": "distance", "body_i": "ground", "point_i": [5, 0], "body_j": "bob",
                     "point_j": [0, 0], "distance": 1}]}
    case("a bob on two strings that cannot both reach it", m, "fail3")
    m = {"name": "ring", "bodies": [body("r%d" % k, 1, R12, [k + 0.5, 0], 0) for k in range(6)],
         "joints": [pin("J0", "ground", [0, 0], "r0", [-0.5, 0])] +
                   [pin("J%d" % k, "r%d" % (k - 1), [0.5, 0], "r%d" % k, [-0.5, 0]) for k in range(1, 6)] +
                   [pin("Jend", "r5", [0.5, 0], "ground", [20, 0])]}
    case("a chain of 6 pinned to the ground 20 m away at its end", m, "fail3")
    # locked structures (nq == nc, no driver)
    m = {"name": "truss", "bodies": [body("left", 1, 1 / 6, [0.5, 0.5], math.pi / 4),
                                     body("right", 1, 1 / 6, [1.5, 0.5], 3 * math.pi / 4)],
         "joints": [pin("A", "ground", [0, 0], "left", [-0.7071067811865476, 0]),
                    pin("B", "ground", [2, 0], "right", [-0.7071067811865476, 0]),
                    pin("C", "left", [0.7071067811865476, 0], "right", [0.7071067811865476, 0])]}
    case("a locked truss (nq = nc = 6, no driver)", m, "0or3")
    case("a locked truss with --reactions --energy", m, "0or3", argv=RUN_SHORT + ["--reactions", "--energy"])
    m = {"name": "welded", "bodies": [body("w", 1, 1, [1, 1])],
         "joints": [{"name": "weld", "type": "fixed", "body_i": "ground", "point_i": [1, 1], "body_j": "w", "point_j": [0, 0]}]}
    case("a body welded to the ground (nq = nc = 3)", m, "0or3")
    c.model("physics", "statics of a body welded to the ground", emit(m), "0or3",
            argv=["statics", "{model}", "-o", "{out}"])
    c.model("physics", "statics of a locked truss",
            emit({"name": "truss2", "bodies": [body("left", 1, 1 / 6, [0.5, 0.5], math.pi / 4),
                                              body("right", 1, 1 / 6, [1.5, 0.5], 3 * math.pi / 4)],
                  "joints": [pin("A", "ground", [0, 0], "left", [-0.7071067811865476, 0]),
                             pin("B", "ground", [2, 0], "right", [-0.7071067811865476, 0]),
                             pin("C", "left", [0.7071067811865476, 0], "right", [0.7071067811865476, 0])]}), "0or3",
            argv=["statics", "{model}", "-o", "{out}"])
    # over-constrained (redundant): these are being changed to run with a warning
    m = pendulum()
    m["joints"].append(pin("pivot2", "ground", [0, 0], "rod", [-0.5, 0]))
    case("a pin given twice", m, "0or3warn")
    c.model("physics", "statics of a pin given twice", emit(m), "0or3warn", argv=["statics", "{model}", "-o", "{out}"])
    c.model("physics", "matrix of a pin given twice", emit(m), "may", argv=["matrix", "{model}", "-o", "{out}"])
    c.model("physics", "bench of a pin given twice", emit(m), "may", argv=["bench", "{model}", "--evals", "10"])
    m = pendulum()
    m["joints"].append({"name": "glue", "type": "fixed", "body_i": "ground", "point_i": [0.5, 0], "body_j": "rod",
                        "point_j": [0, 0]})
    case("a pinned rod also welded to the ground", m, "0or3warn")
    m = pendulum()
    m["joints"].append({"name": "rod2", "type": "distance", "body_i": "ground", "point_i": [0, 0], "body_j": "rod",
                        "point_j": [0.5, 0]})
    case("a pendulum held by a pin and a rod along it (redundant)", m, "0or3warn")
    m = {"name": "parallelogram", "gravity": [0, -9.81],
         "bodies": [body("left", 1, R12, [0, 0.5], math.pi / 2), body("top", 1, R12, [1, 1], 0),
                    body("right", 1, R12, [2, 0.5], math.pi / 2), body("middle", 1, R12, [1, 0.5], math.pi / 2)],
         "joints": [pin("A", "ground", [0, 0], "left", [-0.5, 0]), pin("B", "left", [0.5, 0], "top", [-1, 0]),
                    pin("C", "top", [1, 0], "right", [0.5, 0]), pin("D", "right", [-0.5, 0], "ground", [2, 0]),
                    pin("E", "ground", [1, 0], "middle", [-0.5, 0]), pin("F", "middle", [0.5, 0], "top", [0, 0])]}
    case("a parallelogram with a third parallel link", m, "0or3warn")
    c.model("physics", "statics of a parallelogram with a third link", emit(m), "0or3warn",
            argv=["statics", "{model}", "-o", "{out}"])
    m, s, i = host_gear()
    m["joints"].append({"name": "mesh2", "type": "gear", "body_i": "pinion", "body_j": "wheel", "ratio": -0.5})
    case("a gear mesh given twice", m, "0or3warn")
    m, s, i = host_coordinate_driver()
    m["joints"].append({"name": "rail2", "type": "translational", "body_i": "ground", "point_i": [0, 0], "axis": [1, 0],
                        "body_j": "cart", "point_j": [0, 0]})
    case("a driven cart on a rail given twice", m, "0or3warn")
    m, s, i = host_joint_driver()
    m["drivers"].append({"name": "phi", "type": "coordinate", "body": "crank", "coordinate": "phi", "position": "2*pi*t"})
    case("a crank driven twice (joint and coordinate)", m, "0or3warn")
    m, s, i = host_joint_driver()
    m["drivers"].append({"name": "phi", "type": "coordinate", "body": "crank", "coordinate": "phi", "position": "t"})
    case("a crank driven twice, inconsistently", m, "fail3")
    # toggle and dead-centre positions
    lx = 3.125
    theta = math.atan2(math.sqrt(16 - lx * lx), lx)
    m = fourbar_model("toggle", 1, 3, 2.5, 3, theta)
    case("a crank-rocker started at the toggle (crank and coupler in line)", m, "0or3")
    m = fourbar_model("toggle_driven", 1, 3, 2.5, 3, theta)
    phiD = m["bodies"][2]["angle"]
    m["drivers"] = [{"name": "rocker", "type": "joint", "joint": "D", "position": "%r + 0.5*t" % -phiD}]
    case("a crank-rocker driven at its rocker from the toggle position", m, "0or3warn")
    m = fourbar_model("flat", 1, 2, 1, 2, 0.0)
    case("a parallelogram four-bar started flat (all joints in line)", m, "0or3warn")
    m = fourbar_model("flat_driven", 1, 2, 1, 2, 0.0)
    m["drivers"] = [{"name": "motor", "type": "joint", "joint": "A", "position": "2*pi*t"}]
    case("a parallelogram four-bar driven from the flat position", m, "0or3warn",
         argv=["run", "{model}", "-o", "{out}", "--t-end", "1", "--report-step", "0.05"])
    m = fourbar_model("change", 1, 2, 1, 2, 0.3)
    # passing a singular point between two evaluated states is allowed (docs/model-format.md,
    # "Singular configurations during a run"): the warning comes only when an evaluation lands
    # within a pivot ratio of 1e-5 of it; never a crash, a NaN or a hang
    case("a parallelogram four-bar falling through its flat position", m, "0or3",
         argv=["run", "{model}", "-o", "{out}", "--t-end", "2", "--report-step", "0.05", "--max-steps", "100000"])
    m = slider_crank()
    case("a slider-crank through its dead centres", m, "0or3",
         argv=["run", "{model}", "-o", "{out}", "--t-end", "1.5", "--report-step", "0.05", "--max-steps", "100000"])
    m = slider_crank()
    m["drivers"] = [{"name": "motor", "type": "joint", "joint": "O", "position": "0.785398163397 + 2*pi*t"}]
    case("a slider-crank driven at the crank through its dead centres", m, "0or3",
         argv=["run", "{model}", "-o", "{out}", "--t-end", "1", "--report-step", "0.05"])
    m = slider_crank()
    m["drivers"] = [{"name": "push", "type": "coordinate", "body": "slider", "coordinate": "x",
                     "position": "1.8112913643 + 2*t"}]
    case("a slider-crank driven at the slider past its dead centre", m, "0or3warn",
         argv=["run", "{model}", "-o", "{out}", "--t-end", "0.5", "--report-step", "0.01"])
    th, w = 1.0, 20.0  # crank = rod = 1: the slider reaches the crank's pivot at th = pi/2 (a bifurcation)
    m = {"name": "isosceles", "gravity": [0, -9.81],
         "bodies": [body("crank", 1, R12, [0.5 * math.cos(th), 0.5 * math.sin(th)], th, angular_velocity=w,
                         velocity=[-0.5 * math.sin(th) * w, 0.5 * math.cos(th) * w]),
                    body("rod", 1, R12, [1.5 * math.cos(th), 0.5 * math.sin(th)], -th, angular_velocity=-w,
                         velocity=[-1.5 * math.sin(th) * w, 0.5 * math.cos(th) * w]),
                    body("slider", 0.5, 0.002, [2 * math.cos(th), 0], 0, velocity=[-2 * math.sin(th) * w, 0])],
         "joints": [pin("O", "ground", [0, 0], "crank", [-0.5, 0]), pin("B", "crank", [0.5, 0], "rod", [-0.5, 0]),
                    pin("C", "rod", [0.5, 0], "slider", [0, 0]),
                    {"name": "rail", "type": "translational", "body_i": "ground", "point_i": [0, 0], "axis": [1, 0],
                     "body_j": "slider", "point_j": [0, 0]}]}
    case("an isosceles slider-crank (crank = rod) through its bifurcation", m, "0or3warn",
         argv=["run", "{model}", "-o", "{out}", "--t-end", "0.3", "--report-step", "0.01", "--max-steps", "100000"])
    m = copy.deepcopy(m)
    m["drivers"] = [{"name": "motor", "type": "joint", "joint": "O", "position": "1 + 6*t"}]
    case("an isosceles slider-crank driven through its bifurcation", m, "0or3",
         argv=["run", "{model}", "-o", "{out}", "--t-end", "0.3", "--report-step", "0.01"])
    # stiff, negative, huge
    for k in ("1e15", "1e300"):
        mm, s, i = host_spring()
        mm[s][i]["stiffness"] = Raw(k)
        case("a spring with stiffness %s" % k, mm, "0or3")
        mm, s, i = host_rot_spring()
        mm[s][i]["stiffness"] = Raw(k)
        case("a torsion spring with stiffness %s" % k, mm, "0or3")
    for etype in ("spring_damper", "rotational_spring_damper"):
        for field in ("damping", "stiffness"):
            mm, s, i = HOSTS[etype][0]()
            mm[s][i][field] = -1
            case("%s with negative %s" % (etype, field), mm, "fail2")
        mm, s, i = HOSTS[etype][0]()
        mm[s][i]["damping"] = Raw("1e300")
        case("%s with damping 1e300" % etype, mm, "0or3")
    mm, s, i = host_spring()
    mm[s][i]["free_length"] = 0
    mm["bodies"][0]["position"] = [0, 0]
    case("a spring of free length 0 between coincident points", mm, "0or3")
    mm, s, i = host_distance()
    mm[s][i]["point_i"] = [0.8, -0.6]
    del mm[s][i]["distance"]
    case("a rod of default length between coincident points (length 0)", mm, "fail2")
    for g in ([0, -1e300], [1e308, 1e308], [0, 0], [0, 1e10]):
        mm = pendulum()
        mm["gravity"] = [Raw(repr(float(x))) for x in g]
        case("gravity %r" % (g,), mm, "0or3")
    mm = fourbar()
    mm["gravity"] = [0, Raw("-1e200")]
    case("a four-bar under gravity 1e200", mm, "0or3")
    # time settings
    def sim_case(desc, sim, expect, model=None, argv=None):
        mm = model or pendulum()
        mm["simulation"] = {k: Raw(v) for k, v in sim.items()}
        case(desc, mm, expect, argv=argv or RUN_FILE_SETTINGS)
    sim_case("t_end 1e-300", {"t_end": "1e-300"}, "0or3")
    sim_case("t_end 1e-300 with report_step 1e-300", {"t_end": "1e-300", "report_step": "1e-300"}, "0or3")
    sim_case("t_end 1e300 with report_step 1e299", {"t_end": "1e300", "report_step": "1e299"}, "0or3")
    sim_case("t_end 1e300 with report_step 1e299, a free body in empty space", {"t_end": "1e300", "report_step": "1e299"},
             "0or3", model={"name": "free", "gravity": [0, 0], "bodies": [body("b", 1, 1, [0, 0], velocity=[1, 0])]})
    sim_case("t_end 1e5 (1e7 report times of 0.01 s: too many rows for the step limit)", {"t_end": "1e5", "report_step": "0.01"},
             "0or3", argv=["run", "{model}", "-o", "{out}", "--max-steps", "2000"])
    sim_case("report_step larger than t_end", {"t_end": "0.1", "report_step": "10"}, "0or3")
    sim_case("report_step equal to t_end", {"t_end": "0.1", "report_step": "0.1"}, "0or3")
    sim_case("t_end not a multiple of report_step", {"t_end": "0.1", "report_step": "0.03"}, "0or3")
    sim_case("report_step such that t_end / report_step = 1e7 + 1", {"t_end": "0.1", "report_step": "9.9999999e-9"},
             "fail2")
    sim_case("tol 100 epsilon exactly", {"t_end": "0.1", "tol": "2.220446049250313e-14"}, "0or3")
    # the documentation's table rounds 100 epsilon = 2.220446049250313e-14 to 2.2e-14: below the limit
    sim_case("tol 2.2e-14 (the documented lower limit, rounded: below 100 epsilon)", {"t_end": "0.1", "tol": "2.2e-14"},
             "fail2")
    sim_case("tol just below 100 epsilon", {"t_end": "0.1", "tol": "2.2204e-14"}, "fail2")
    sim_case("tol 0.999999", {"t_end": "0.1", "tol": "0.999999"}, "0or3")
    sim_case("tol 1", {"t_end": "0.1", "tol": "1"}, "fail2")
    sim_case("nr_tol 100 epsilon", {"t_end": "0.1", "nr_tol": "2.220446049250313e-14"}, "0or3")
    sim_case("nr_tol 0.999999", {"t_end": "0.1", "nr_tol": "0.999999"}, "0or3")
    sim_case("both tolerances at 100 epsilon on a slider-crank", {"t_end": "0.1", "tol": "2.220446049250313e-14",
                                                                  "nr_tol": "2.220446049250313e-14"}, "0or3",
             model=slider_crank())
    sim_case("both tolerances 0.999999 on a slider-crank", {"t_end": "0.5", "tol": "0.999999", "nr_tol": "0.999999"},
             "0or3", model=slider_crank())
    # drivers that ask too much
    m = slider_crank()
    m["drivers"] = [{"name": "push", "type": "coordinate", "body": "slider", "coordinate": "x", "position": "1.8112913643 + 10*t"}]
    case("a slider driven out of the crank's reach", m, "0or3warn",
         argv=["run", "{model}", "-o", "{out}", "--t-end", "0.5", "--report-step", "0.01"])
    m, s, i = host_joint_driver()
    m[s][i]["position"] = "1e10*t"
    case("a crank driven at 1e10 rad/s", m, "0or3")
    m, s, i = host_joint_driver()
    m[s][i]["position"] = "1e300*t*t"
    case("a crank driven at 1e300 t^2", m, "0or3", argv=RUN_SHORT + ["--reactions", "--energy"])
    m, s, i = host_coordinate_driver()
    m[s][i]["position"] = "1e200*sin(t)"
    case("a cart shaken with amplitude 1e200", m, "0or3")
    m, s, i = host_gear()
    m[s][i]["ratio"] = Raw("1e-300")
    case("a gear ratio of 1e-300", m, "0or3")
    m, s, i = host_gear()
    m[s][i]["ratio"] = Raw("1e300")
    case("a gear ratio of 1e300", m, "0or3")
    m, s, i = host_rack()
    m[s][i]["radius"] = Raw("1e-300")
    case("a pinion radius of 1e-300", m, "0or3")
    m, s, i = host_slot()
    m["bodies"][0]["velocity"] = [Raw("1e150"), Raw("-1e150")]
    case("a ladder thrown at 1e150 m/s", m, "0or3")
    # the other commands on hostile models
    free = {"name": "free", "bodies": [body("b", 1, 1, [0, 0])]}
    c.model("physics", "statics of a free body (no equilibrium)", emit(free), "fail3",
            argv=["statics", "{model}", "-o", "{out}"])
    c.model("physics", "pattern of a model without joints", emit(free), "fail2", argv=["pattern", "{model}", "-o", "{out}"])
    c.model("physics", "matrix of a model without joints", emit(free), "may", argv=["matrix", "{model}", "-o", "{out}"])
    c.model("physics", "bench of a model without joints", emit(free), "may", argv=["bench", "{model}", "--evals", "10"])
    m, s, i = host_gear()
    del m["forces"]
    c.model("physics", "statics of a gear train with no load (free to spin; it starts in equilibrium)", emit(m), "0or3",
            argv=["statics", "{model}", "-o", "{out}"])
    # the pendulum of docs/model-format.md, released horizontal (the docs: a pendulum converges)
    c.model("physics", "statics of the horizontal pendulum", emit(pendulum()), "succeed",
            argv=["statics", "{model}", "-o", "{out}"])
    c.model("physics", "statics of a pendulum at -0.4 rad", emit(hanging()), "succeed",
            argv=["statics", "{model}", "-o", "{out}"])
    c.model("physics", "statics of an unassemblable four-bar", emit(fourbar_model("open4s", 1, 1, 1, 10, 1.0)), "fail3",
            argv=["statics", "{model}", "-o", "{out}"])
    c.model("physics", "matrix of an unassemblable four-bar", emit(fourbar_model("open4m", 1, 1, 1, 10, 1.0)), "fail3",
            argv=["matrix", "{model}", "-o", "{out}"])
    c.model("physics", "pattern of an unassemblable four-bar", emit(fourbar_model("open4p", 1, 1, 1, 10, 1.0)), "fail3",
            argv=["pattern", "{model}", "-o", "{out}"])
    c.model("physics", "bench of an unassemblable four-bar", emit(fourbar_model("open4b2", 1, 1, 1, 10, 1.0)), "fail3",
            argv=["bench", "{model}", "--evals", "10"])
    mm, s, i = host_spring()
    mm[s][i]["stiffness"] = Raw("1e15")
    c.model("physics", "statics of a block on a spring of stiffness 1e15", emit(mm), "0or3",
            argv=["statics", "{model}", "-o", "{out}"])
    c.model("physics", "statics of a four-bar under gravity 1e200", emit(dict(fourbar(), gravity=[0, Raw("-1e200")])),
            "0or3", argv=["statics", "{model}", "-o", "{out}"])
    for solver in ("conventional", "partitioned"):
        c.model("physics", "a pin given twice, %s solver" % solver,
                emit(dict(pendulum(), joints=[pin("p1", "ground", [0, 0], "rod", [-0.5, 0]),
                                              pin("p2", "ground", [0, 0], "rod", [-0.5, 0])])),
                "0or3warn", argv=RUN_SHORT + ["--solver", solver])
        c.model("physics", "an unassemblable four-bar, %s solver" % solver, emit(fourbar_model("o", 1, 1, 1, 10, 1.0)),
                "fail3", argv=RUN_SHORT + ["--solver", solver])
        c.model("physics", "a parallelogram four-bar started flat, %s solver" % solver,
                emit(fourbar_model("flat", 1, 2, 1, 2, 0.0)), "0or3warn", argv=RUN_SHORT + ["--solver", solver])


# ---- 9. subsystems ------------------------------------------------------------------------------

def gen_subsystems(c):
    base = chain6_split()

    def case(desc, subs, expect, argv=None, model=None):
        m = copy.deepcopy(model or base)
        m["subsystems"] = subs
        c.model("subsystems", desc, emit(m), expect, argv=argv)

    case("the valid split", base["subsystems"], "succeed")
    case("empty list", Raw("[]"), "may")
    case("no value", Raw(""), "fail2")
    case("null", Raw("~"), "fail2")
    case("a mapping", Raw("{S1: [link1]}"), "fail2")
    case("a scalar", Raw("S1"), "fail2")
    case("a subsystem that is a list", [Raw("[link1, link2]")], "fail2")
    case("a subsystem without bodies", [{"name": "S1"}, {"name": "S2", "bodies": ["link%d" % k for k in range(1, 7)]}],
         "fail2")
    case("a subsystem with an empty body list", [{"name": "S1", "bodies": Raw("[]")},
                                                 {"name": "S2", "bodies": ["link%d" % k for k in range(1, 7)]}], "fail2")
    case("a subsystem whose bodies is null", [{"name": "S1", "bodies": Raw("~")},
                                              {"name": "S2", "bodies": ["link%d" % k for k in range(1, 7)]}], "fail2")
    case("bodies a scalar", [{"name": "S1", "bodies": "link1"}], "fail2")
    case("bodies a mapping", [{"name": "S1", "bodies": Raw("{a: link1}")}], "fail2")
    case("a body list of lists", [{"name": "S1", "bodies": Raw("[[link1, link2, link3]]")},
                                  {"name": "S2", "bodies": ["link4", "link5", "link6"]}], "fail2")
    case("without a name", [{"bodies": ["link1", "link2", "link3"]}, {"name": "S2", "bodies": ["link4", "link5", "link6"]}],
         "fail2")
    case("name null", [{"name": Raw("~"), "bodies": ["link1", "link2", "link3"]},
                       {"name": "S2", "bodies": ["link4", "link5", "link6"]}], "fail2")
    case("a numeric name", [{"name": 1, "bodies": ["link1", "link2", "link3"]},
                            {"name": 2, "bodies": ["link4", "link5", "link6"]}], "succeed")
    case("an unknown body", [{"name": "S1", "bodies": ["link1", "link2", "link3", "link7"]},
                             {"name": "S2", "bodies": ["link4", "link5", "link6"]}], "fail2")
    case("the ground", [{"name": "S1", "bodies": ["ground", "link1", "link2", "link3"]},
                        {"name": "S2", "bodies": ["link4", "link5", "link6"]}], "fail2")
    case("overlapping subsystems", [{"name": "S1", "bodies": ["link1", "link2", "link3", "link4"]},
                                    {"name": "S2", "bodies": ["link3", "link4", "link5", "link6"]}], "fail2")
    case("one body in two subsystems", [{"name": "S1", "bodies": ["link1", "link2", "link3"]},
                                        {"name": "S2", "bodies": ["link3", "link4", "link5", "link6"]}], "fail2")
    case("a body listed twice in one subsystem", [{"name": "S1", "bodies": ["link1", "link1", "link2", "link3"]},
                                                  {"name": "S2", "bodies": ["link4", "link5", "link6"]}], "fail2")
    case("a body in no subsystem", [{"name": "S1", "bodies": ["link1", "link2", "link3"]},
                                    {"name": "S2", "bodies": ["link4", "link5"]}], "fail2")
    case("two subsystems with one name", [{"name": "S1", "bodies": ["link1", "link2", "link3"]},
                                          {"name": "S1", "bodies": ["link4", "link5", "link6"]}], "fail2")
    case("an unknown field", [{"name": "S1", "bodies": ["link1", "link2", "link3"], "solver": "x"},
                              {"name": "S2", "bodies": ["link4", "link5", "link6"]}], "fail2")
    case("each body its own subsystem", [{"name": "S%d" % k, "bodies": ["link%d" % k]} for k in range(1, 7)], "succeed")
    case("one subsystem with every body", [{"name": "all", "bodies": ["link%d" % k for k in range(1, 7)]}], "succeed")
    case("subsystems that are not connected inside", [{"name": "odd", "bodies": ["link1", "link3", "link5"]},
                                                      {"name": "even", "bodies": ["link2", "link4", "link6"]}], "0or3")
    case("the split with the proposed solver (ignored)", base["subsystems"], "succeed",
         argv=RUN_SHORT + ["--solver", "proposed"])
    case("the split overridden by --partition 3", base["subsystems"], "succeed", argv=RUN_SHORT + ["--partition", "3"])
    case("--partition 6 on 6 bodies", base["subsystems"], "0or3", argv=RUN_SHORT + ["--partition", "6"])
    case("--partition 7 on 6 bodies", base["subsystems"], "may", argv=RUN_SHORT + ["--partition", "7"])
    case("--partition 100000 on 6 bodies", base["subsystems"], "may", argv=RUN_SHORT + ["--partition", "100000"])
    case("--threads 1024", base["subsystems"], "0or3", argv=RUN_SHORT + ["--threads", "1024"])
    case("--threads 1", base["subsystems"], "succeed", argv=RUN_SHORT + ["--threads", "1"])
    m = chain(300, "chain300")
    m["simulation"] = {"solver": "partitioned"}
    case("300 subsystems of one body each", [{"name": "S%d" % k, "bodies": ["link%d" % k]} for k in range(1, 301)], "0or3",
         model=m, argv=["run", "{model}", "-o", "{out}", "--t-end", "0.01", "--report-step", "0.01"])
    m = {"name": "free", "bodies": [body("a", 1, 1, [0, 0]), body("b", 1, 1, [1, 0])],
         "simulation": {"solver": "partitioned"}}
    case("subsystems of free bodies (no joints)", [{"name": "S1", "bodies": ["a"]}, {"name": "S2", "bodies": ["b"]}], "0or3",
         model=m)
    m = copy.deepcopy(base)
    m["joints"].append(pin("J2b", "link1", [0.5, 0], "link2", [-0.5, 0]))
    case("a pin given twice inside a subsystem", base["subsystems"], "0or3warn", model=m)
    m = copy.deepcopy(base)
    m["joints"].append(pin("J4b", "link3", [0.5, 0], "link4", [-0.5, 0]))
    case("the interface pin given twice", base["subsystems"], "0or3warn", model=m)
    m = copy.deepcopy(base)
    m["joints"].append(pin("Jend", "link6", [0.5, 0], "ground", [20, 0]))
    case("an unassemblable loop across the interface", base["subsystems"], "fail3", model=m)


# ---- 9b. spatial models (dimension: 3) -----------------------------------------------------------

ROD3 = [5.0e-5, 0.0833583333333, 0.0833583333333]  # a 1 kg, 1 m thin cylinder (radius 0.01) along body x


def spatial_pendulum():
    """The spatial double pendulum of docs/model-format.md (spherical joints)."""
    return {"dimension": 3, "name": "spatial_double", "gravity": [0, -9.81, 0],
            "bodies": [{"name": "upper", "mass": 1, "inertia": list(ROD3), "position": [0.5, 0, 0]},
                       {"name": "lower", "mass": 1, "inertia": list(ROD3), "position": [1, -0.5, 0],
                        "orientation": {"axis": [0, 0, 1], "angle": -1.5707963267948966},
                        "velocity": [0, 0, -0.5], "angular_velocity": [1, 0, 0]}],
            "joints": [{"name": "J1", "type": "spherical", "body_i": "ground", "point_i": [0, 0, 0], "body_j": "upper",
                        "point_j": [-0.5, 0, 0]},
                       {"name": "J2", "type": "spherical", "body_i": "upper", "point_i": [0.5, 0, 0], "body_j": "lower",
                        "point_j": [-0.5, 0, 0]}],
            "simulation": dict(SIM)}


def gen_spatial(c):
    """Spatial model files: valid ones run and check (exit 0), damaged ones exit 2."""
    base = spatial_pendulum()
    c.model("spatial", "the valid spatial double pendulum", emit(base), "succeed")
    c.model("spatial", "the valid spatial double pendulum in block style", emit(base, "block"), "succeed")
    c.model("spatial", "the valid spatial double pendulum, checked", emit(base), "succeed", argv=["check", "{model}"])

    def bad(desc, change):
        m = copy.deepcopy(base)
        change(m)
        c.model("spatial", desc, emit(m), "fail2")

    def body_field(k, field, value):
        return lambda m: m["bodies"][k].__setitem__(field, value)

    def joint_field(k, field, value):
        return lambda m: m["joints"][k].__setitem__(field, value)

    bad("dimension 4", lambda m: m.__setitem__("dimension", 4))
    bad("dimension quoted", lambda m: m.__setitem__("dimension", Raw('"3"')))
    bad("a 2-vector position", body_field(0, "position", [0.5, 0]))
    bad("a quaternion of norm 2", body_field(0, "orientation", [2, 0, 0, 0]))
    bad("a zero rotation axis", body_field(1, "orientation", {"axis": [0, 0, 0], "angle": 1}))
    bad("inertia not positive definite", body_field(0, "inertia", [1, 1, 1, 2, 0, 0]))
    bad("inertia against the triangle inequality", body_field(0, "inertia", [1, 1, 3]))
    bad("a planar angle on a spatial body", body_field(0, "angle", 0.3))
    bad("a planar inertia (one number)", body_field(0, "inertia", 0.1))
    bad("universal axes not normal", lambda m: m["joints"][1].update(
        {"type": "universal", "axis_i": [0, 0, 1], "axis_j": [0, 1, 1]}))
    bad("a field the spherical joint does not use", joint_field(0, "axis_i", [0, 0, 1]))
    bad("a driver on a spherical joint", lambda m: m.__setitem__(
        "drivers", [{"name": "d", "joint": "J1", "position": "2*pi*t"}]))
    with_subs = copy.deepcopy(base)
    with_subs["subsystems"] = [{"name": "S1", "bodies": ["upper"]}, {"name": "S2", "bodies": ["lower"]}]
    c.model("spatial", "subsystems in a spatial model", emit(with_subs), "succeed")
    c.model("spatial", "subsystems in a spatial model, partitioned solver", emit(with_subs), "succeed",
            argv=RUN_SHORT + ["--solver", "partitioned"])
    bad("a spatial subsystem with an unknown body", lambda m: m.__setitem__(
        "subsystems", [{"name": "S", "bodies": ["upper", "lowr"]}]))
    bad("a spatial subsystem listing a joint", lambda m: m.__setitem__(
        "subsystems", [{"name": "S", "bodies": ["upper", "J2"]}]))
    bad("a body in two spatial subsystems", lambda m: m.__setitem__(
        "subsystems", [{"name": "S1", "bodies": ["upper", "lower"]}, {"name": "S2", "bodies": ["lower"]}]))
    bad("a body in no spatial subsystem", lambda m: m.__setitem__("subsystems", [{"name": "S1", "bodies": ["upper"]}]))
    bad("a force of two components", lambda m: m.__setitem__(
        "forces", [{"name": "f", "type": "force", "body": "lower", "force": [0, 1]}]))
    c.command("spatial", "gen spatial-chain 5", ["gen", "spatial-chain", "5"], "succeed")


# ---- 10. command lines --------------------------------------------------------------------------

def gen_cmdline(c):
    valid = os.path.join(c.models, "cmdline-valid.yaml")
    with open(valid, "w") as f:
        f.write(emit(pendulum()))
    split = os.path.join(c.models, "cmdline-split.yaml")
    with open(split, "w") as f:
        f.write(emit(chain6_split()))
    longrun = os.path.join(c.models, "cmdline-long.yaml")
    with open(longrun, "w") as f:
        m = chain(40, "long")
        m["simulation"] = {"t_end": 1000, "report_step": 0.5}
        f.write(emit(m))
    with open(os.path.join(c.models, "cmdline-hanging.yaml"), "w") as f:
        f.write(emit(hanging()))
    V, S, L = "models/cmdline-valid.yaml", "models/cmdline-split.yaml", "models/cmdline-long.yaml"
    H = "models/cmdline-hanging.yaml"  # for statics: it converges from there

    def cmd(desc, argv, expect, model=V, model_error=False, **kw):
        c.command("cmdline", desc, argv, expect, model=model, model_error=model_error, **kw)

    cmd("no arguments", [], "fail1", model=None)
    cmd("an unknown command", ["fly"], "fail1", model=None)
    cmd("an empty command", [""], "fail1", model=None)
    cmd("--help", ["--help"], "succeed", model=None)
    cmd("--help-all", ["--help-all"], "succeed", model=None)
    cmd("--version", ["--version"], "succeed", model=None)
    cmd("run --help", ["run", "--help"], "succeed", model=None)
    cmd("an unknown global option", ["--bogus"], "fail1", model=None)
    cmd("run without a model", ["run"], "fail1", model=None)
    cmd("run without -o", ["run", "{model}"], "fail1")
    cmd("run with -o and no value", ["run", "{model}", "-o"], "fail1")
    cmd("run with an extra argument", ["run", "{model}", "extra.yaml", "-o", "{out}"], "fail1")
    cmd("run with an unknown option", ["run", "{model}", "-o", "{out}", "--bogus"], "fail1")
    cmd("run with an unknown option with a value", ["run", "{model}", "-o", "{out}", "--speed=3"], "fail1")
    cmd("--order followed by another option", ["run", "{model}", "-o", "{out}", "--order", "--tol", "1e-3"], "fail")
    cmd("--tol followed by another option", ["run", "{model}", "-o", "{out}", "--tol", "--t-end", "1"], "fail")
    cmd("--t-end as the last argument", ["run", "{model}", "-o", "{out}", "--t-end"], "fail1")
    cmd("--tol given twice", ["run", "{model}", "-o", "{out}", "--t-end", "0.1", "--tol", "1e-3", "--tol", "1e-4"], "fail")
    cmd("-o given twice", ["run", "{model}", "-o", "{out}", "-o", "{out}2", "--t-end", "0.1"], "fail")
    cmd("the model given twice", ["run", "{model}", "{model}", "-o", "{out}"], "fail1")
    cmd("--quiet given twice", ["run", "{model}", "-o", "{out}", "-q", "-q", "--t-end", "0.1"], "may")
    for opt, vals in (("--tol", ["1e-400", "0", "1", "-1", "nan", "inf", "2e-14", "abc", "", "0x1p-3", "1e-3x", " 1e-3"]),
                      ("--nr-tol", ["1e-400", "0", "1.5", "nan", "-0"]),
                      ("--t-end", ["-1", "0", "-0", "nan", "inf", "1e400", "abc", "", "+1"]),
                      ("--report-step", ["0", "-1", "1e-300", "nan", "1e400"]),
                      ("--max-steps", ["0", "-1", "1e3", "1.5", "99999999999999999999", "abc"]),
                      ("--solver", ["bogus", "", "PROPOSED"]), ("--order", ["bogus", "", "Sloan"])):
        for v in vals:
            expect = "fail2"
            if opt == "--t-end" and v == "+1":
                expect = "0or3"
            cmd("run %s '%s'" % (opt, v), ["run", "{model}", "-o", "{out}", opt, v], expect)
    cmd("run --t-end 1e308 (too many report times)", ["run", "{model}", "-o", "{out}", "--t-end", "1e308"], "fail2")
    cmd("run --t-end=0.1 (equals sign)", ["run", "{model}", "-o", "{out}", "--t-end=0.1"], "succeed")
    cmd("run --t-end= (equals sign, no value)", ["run", "{model}", "-o", "{out}", "--t-end="], "fail")
    cmd("run --max-steps 1", ["run", "{model}", "-o", "{out}", "--max-steps", "1"], "fail3", model_error=True)
    cmd("--threads without the partitioned solver", ["run", "{model}", "-o", "{out}", "--threads", "2"], "fail2")
    cmd("--partition without the partitioned solver", ["run", "{model}", "-o", "{out}", "--partition", "2"], "fail2")
    for v in ("0", "-1", "1e9", "1025", "99999999999", "abc"):
        cmd("--threads %s" % v, ["run", "{model}", "-o", "{out}", "--solver", "partitioned", "--threads", v], "fail2", model=S)
    for v in ("0", "-1", "1e9", "100001", "2.5"):
        cmd("--partition %s" % v, ["run", "{model}", "-o", "{out}", "--solver", "partitioned", "--partition", v], "fail2",
            model=S)
    cmd("--partition 010 (decimal, not octal)", ["run", "{model}", "-o", "{out}", "--solver", "partitioned", "--partition",
                                                 "010", "--t-end", "0.1"], "may", model=S)
    # gen
    for v, expect in (("0", "fail2"), ("-1", "fail2"), ("99999999999", "fail2"), ("1000001", "fail2"), ("1e3", "fail2"),
                      ("abc", "fail2"), ("", "fail2"), ("010", "succeed"), ("1", "succeed"), ("100000", "succeed")):
        cmd("gen chain '%s'" % v, ["gen", "chain", v], expect, model=None)
    cmd("gen without a kind", ["gen"], "fail1", model=None)
    cmd("gen an unknown kind", ["gen", "pretzel"], "fail2", model=None)
    cmd("gen chain with two counts", ["gen", "chain", "3", "4"], "fail1", model=None)
    cmd("gen ladder 0", ["gen", "ladder", "0"], "fail2", model=None)
    cmd("gen fourbar to /dev/full", ["gen", "fourbar"], "fail2", model=None, stdout="/dev/full")
    cmd("--help to /dev/full", ["--help"], "fail2", model=None, stdout="/dev/full")
    cmd("run to /dev/full, summary on stdout to /dev/full", ["run", "{model}", "-o", "{out}", "--t-end", "0.1"], "fail2",
        stdout="/dev/full")
    # outputs
    cmd("-o /dev/full", ["run", "{model}", "-o", "/dev/full", "--t-end", "0.1"], "fail")
    cmd("statics -o /dev/full", ["statics", "{model}", "-o", "/dev/full"], "fail", model=H)
    cmd("matrix -o /dev/full", ["matrix", "{model}", "-o", "/dev/full"], "fail")
    cmd("pattern -o /dev/full", ["pattern", "{model}", "-o", "/dev/full"], "fail")
    cmd("-o a directory", ["run", "{model}", "-o", "{tmp}", "--t-end", "0.1"], "fail2")
    cmd("-o in a directory that does not exist", ["run", "{model}", "-o", "{tmp}/no/such/dir/out.csv", "--t-end", "0.1"],
        "fail2")
    cmd("-o the model file itself", ["run", "{model}", "-o", "{model}", "--t-end", "0.1"], "fail2")
    cmd("-o an empty path", ["run", "{model}", "-o", "", "--t-end", "0.1"], "fail")
    cmd("-o /dev/null", ["run", "{model}", "-o", "/dev/null", "--t-end", "0.1"], "succeed")
    cmd("-o a 5000-character path", ["run", "{model}", "-o", "{tmp}/" + "x" * 5000, "--t-end", "0.1"], "fail2")
    cmd("statics -o a directory", ["statics", "{model}", "-o", "{tmp}"], "fail2", model=H)
    cmd("matrix -o a missing directory", ["matrix", "{model}", "-o", "{tmp}/no/such/m.mtx"], "fail2")
    cmd("pattern -o a directory", ["pattern", "{model}", "-o", "{tmp}"], "fail2")
    cmd("pattern --cell 0", ["pattern", "{model}", "-o", "{out}", "--cell", "0"], "fail2")
    cmd("pattern --cell 65", ["pattern", "{model}", "-o", "{out}", "--cell", "65"], "fail2")
    cmd("pattern --cell 64", ["pattern", "{model}", "-o", "{out}", "--cell", "64"], "succeed")
    cmd("matrix --order bogus", ["matrix", "{model}", "-o", "{out}", "--order", "bogus"], "fail2")
    # check, animate, plot (issue 11): a result that is no result, outputs that cannot be written
    cmd("check", ["check", "{model}"], "succeed")
    cmd("check without a model", ["check"], "fail1", model=None)
    cmd("check a missing file", ["check", "{tmp}/no/such.yaml"], "fail2", model=None)
    cmd("animate the model as its result", ["animate", "{model}", "{model}", "-o", "{out}"], "fail2")
    cmd("animate an empty result", ["animate", "{model}", "/dev/null", "-o", "{out}"], "fail2")
    cmd("animate a missing result", ["animate", "{model}", "{tmp}/no/such.csv", "-o", "{out}"], "fail2")
    cmd("animate a directory as the result", ["animate", "{model}", "{tmp}", "-o", "{out}"], "fail2")
    cmd("animate -o the model", ["animate", "{model}", "/dev/null", "-o", "{model}"], "fail2")
    cmd("animate --trace with no body", ["animate", "{model}", "/dev/null", "-o", "{out}", "--trace", ""], "fail2")
    cmd("animate --trace nan point", ["animate", "{model}", "/dev/null", "-o", "{out}", "--trace", "x@nan,1"], "fail2")
    cmd("run -o /dev/null --animate", ["run", "{model}", "-o", "/dev/null", "--t-end", "0.1", "--animate", "{out}"],
        "fail2")
    cmd("run --animate /dev/full", ["run", "{model}", "-o", "{out}", "--t-end", "0.1", "--animate", "/dev/full"], "fail2")
    cmd("run --animate the model", ["run", "{model}", "-o", "{out}", "--t-end", "0.1", "--animate", "{model}"], "fail2")
    cmd("run --animate the result", ["run", "{model}", "-o", "{out}", "--t-end", "0.1", "--animate", "{out}"], "fail2")
    cmd("run --animate a missing directory", ["run", "{model}", "-o", "{out}", "--t-end", "0.1", "--animate",
                                              "{tmp}/no/such/a.html"], "fail2")
    cmd("plot the model as a result", ["plot", "{model}", "--y", "a.x", "-o", "{out}.png"], "fail2")
    cmd("plot an empty result", ["plot", "/dev/null", "--y", "a.x", "-o", "{out}.png"], "fail2", model=None)
    cmd("plot to .txt", ["plot", "/dev/null", "--y", "a.x", "-o", "{out}.txt"], "fail2", model=None)
    cmd("plot --width 5", ["plot", "/dev/null", "--y", "a.x", "-o", "{out}.png", "--width", "5"], "fail2", model=None)
    cmd("plot without --y", ["plot", "/dev/null", "-o", "{out}.png"], "fail1", model=None)
    cmd("plot --y empty", ["plot", "/dev/null", "--y", "", "-o", "{out}.png"], "fail", model=None)
    cmd("bench --evals 0", ["bench", "{model}", "--evals", "0"], "fail2")
    cmd("bench --evals 10", ["bench", "{model}", "--evals", "10"], "succeed")
    cmd("bench --solver bogus", ["bench", "{model}", "--solver", "bogus"], "fail2")
    cmd("bench --threads 2 without partitioned", ["bench", "{model}", "--threads", "2"], "fail2")
    # sweep: a model file, nothing, a directory as the study file (docs/sweep.md; the study
    # file's own bad cases: tests/cli/sweep_test.cpp)
    cmd("sweep a model file as the study", ["sweep", "{model}", "-o", "{out}"], "fail2")
    cmd("sweep /dev/null as the study", ["sweep", "/dev/null", "-o", "{out}"], "fail2", model=None)
    cmd("sweep a directory as the study", ["sweep", "{tmp}", "-o", "{out}"], "fail2", model=None)
    cmd("sweep a missing study", ["sweep", "{tmp}/no/such.yaml", "-o", "{out}"], "fail2", model=None)
    cmd("sweep without -o", ["sweep", "{model}"], "fail1")
    cmd("sweep --jobs 0", ["sweep", "{model}", "-o", "{out}", "--jobs", "0"], "fail2")
    cmd("statics without -o", ["statics", "{model}"], "fail1")
    cmd("statics with an extra option", ["statics", "{model}", "-o", "{out}", "--t-end", "1"], "fail1")
    # model paths
    for desc, path, expect in (("a directory", "{tmp}", "fail2"), ("/dev/null", "/dev/null", "fail2"),
                               ("a file that does not exist", "{tmp}/missing.yaml", "fail2"),
                               ("in a directory that does not exist", "{tmp}/no/such/m.yaml", "fail2"),
                               ("an empty path", "", "fail2"), ("a 5000-character path", "{tmp}/" + "m" * 5000, "fail2"),
                               ("/", "/", "fail2"), ("'-' (not standard input)", "-", "fail")):
        for sub in ("run", "statics", "matrix", "pattern", "bench"):
            argv = [sub, path] + (["-o", "{out}"] if sub != "bench" else [])
            cmd("%s: the model is %s" % (sub, desc), argv, expect, model=None, model_error=(path not in ("", "-")))
    empty = os.path.join(c.models, "cmdline-empty.yaml")
    open(empty, "w").close()
    cmd("the model is an empty file", ["run", "{model}", "-o", "{out}"], "fail2", model="models/cmdline-empty.yaml",
        model_error=True)
    cmd("the model is a FIFO that brings a valid model", ["run", "{fifo}", "-o", "{out}", "--t-end", "0.1"], "succeed",
        model=None, fifo=emit(pendulum()), model_error=True)
    cmd("the model is a FIFO that brings nothing", ["run", "{fifo}", "-o", "{out}"], "fail2", model=None, fifo="",
        model_error=True)
    cmd("the model is a FIFO that brings damage", ["run", "{fifo}", "-o", "{out}"], "fail2", model=None,
        fifo="bodies: [[[\n", model_error=True)
    cmd("the model file cannot be read (mode 000)", ["run", "{unreadable}", "-o", "{out}", "--t-end", "0.1"], "may",
        model=V, unreadable=True, model_error=True)
    cmd("a model path with spaces and unicode", ["run", "{tmp}/a model \u00e9.yaml", "-o", "{out}", "--t-end", "0.1"],
        "succeed", model=V, copy_model_to="{tmp}/a model \u00e9.yaml", model_error=True)
    cmd("a model path that starts with a dash, after --", ["run", "-o", "{out}", "--t-end", "0.1", "--", "-m.yaml"],
        "succeed", model=V, copy_model_to="{tmp}/-m.yaml")
    cmd("stopped by SIGTERM during a long run", ["run", "{model}", "-o", "{out}"], "sigterm", model=L,
        sigterm_after=1.0, timeout=30)
    cmd("run --reactions --energy on the split chain", ["run", "{model}", "-o", "{out}", "--reactions", "--energy"],
        "succeed", model=S)
    # HDF5 results, --bodies, --every (the "scale" issue; docs/output.md)
    for v in ("0", "-1", "1.5", "abc", "", "1e3", "99999999999", "0x10", "+", "3 "):
        cmd("run --every '%s'" % v, ["run", "{model}", "-o", "{out}", "--t-end", "0.1", "--every", v], "fail2")
    cmd("run --every 3", ["run", "{model}", "-o", "{out}", "--t-end", "0.2", "--every", "3"], "succeed")
    cmd("run --every 1000000000 (one row)", ["run", "{model}", "-o", "{out}", "--t-end", "0.2", "--every", "1000000000"],
        "succeed")
    for v, expect in (("rod", "succeed"), ("rod,rod", "succeed"), ("Rod", "fail2"), ("ground", "fail2"),
                      ("nobody", "fail2"), ("rod,", "fail2"), (",", "fail2"), ("", "fail"), ("rod,,rod", "fail2"),
                      ("rod,x\ny", "fail2"), ("r" * 5000, "fail2"), ("%s%n", "fail2")):
        cmd("run --bodies '%s'" % v[:40], ["run", "{model}", "-o", "{out}", "--t-end", "0.1", "--bodies", v], expect)
    cmd("run --bodies and --animate", ["run", "{model}", "-o", "{out}", "--t-end", "0.1", "--bodies", "link1",
                                       "--animate", "{out}.html"], "fail2", model=S)
    cmd("run --bodies of the split chain to HDF5", ["run", "{model}", "-o", "{out}.h5", "--t-end", "0.1", "--bodies",
                                                    "link6,link2", "--every", "2"], "succeed", model=S)
    cmd("run -o .h5", ["run", "{model}", "-o", "{out}.h5", "--t-end", "0.1"], "succeed")
    cmd("run -o .HDF5 --reactions --energy", ["run", "{model}", "-o", "{out}.HDF5", "--t-end", "0.1", "--reactions",
                                              "--energy"], "succeed")
    cmd("run -o .h5 in a missing directory", ["run", "{model}", "-o", "{tmp}/no/such/dir/r.h5", "--t-end", "0.1"], "fail2")
    cmd("run -o .h5 under /proc", ["run", "{model}", "-o", "/proc/r.h5", "--t-end", "0.1"], "fail2")
    cmd("run -o a directory named .h5", ["run", "{model}", "-o", "{tmp}/d.h5", "--t-end", "0.1"], "fail2",
        mkdir="{tmp}/d.h5")
    cmd("run -o .h5, a 5000-character name", ["run", "{model}", "-o", "{tmp}/" + "x" * 5000 + ".h5", "--t-end", "0.1"],
        "fail2")
    cmd("run -o .h5 of a run that fails (--max-steps 1)", ["run", "{model}", "-o", "{out}.h5", "--max-steps", "1"], "fail3",
        model_error=True)
    cmd("run -o .h5 stopped by SIGTERM during a long run", ["run", "{model}", "-o", "{out}.h5"], "sigterm", model=L,
        sigterm_after=1.0, timeout=30)
    cmd("statics -o .h5", ["statics", "{model}", "-o", "{out}.h5"], "succeed", model=H)
    # damaged HDF5 results given to plot and animate (run.py makes the file with skymbd run, then damages it)
    damages = [("truncated to %g of its bytes" % f, {"truncate": f}, "fail2")
               for f in (0, 0.001, 0.01, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99, 0.999)]
    damages += [("%d random bytes changed (seed %d)" % (n, seed), {"flip": n, "seed": seed}, "may")
                for n, seed in ((1, 1), (1, 2), (1, 3), (4, 4), (4, 5), (16, 6), (16, 7), (64, 8), (256, 9), (1024, 10))]
    damages += [("its second half zeroed", {"zero_from": 0.5}, "fail2"), ("its first 512 bytes zeroed", {"zero_to": 512}, "fail2"),
                ("a CSV named .h5", {"text": "t,rod.x\n0,1\n"}, "fail2"), ("a text named .h5", {"text": "hello\n"}, "fail2"),
                ("the HDF5 signature alone", {"text": "\x89HDF\r\n\x1a\n"}, "fail2"),
                ("the file of a failed run (--max-steps 30)", {"failed_run": True}, "may")]
    for desc, damage, expect in damages:
        cmd("plot a result .h5 %s" % desc, ["plot", "{result}", "--y", "rod.x,rod.w", "-o", "{out}.png"], expect,
            h5_result=damage)
        cmd("animate a result .h5 %s" % desc, ["animate", "{model}", "{result}", "-o", "{out}.html"], expect,
            h5_result=damage)
    cmd("plot a directory named .h5", ["plot", "{tmp}/d.h5", "--y", "rod.x", "-o", "{out}.png"], "fail2", mkdir="{tmp}/d.h5")
    cmd("plot a missing .h5", ["plot", "{tmp}/missing.h5", "--y", "rod.x", "-o", "{out}.png"], "fail2")


def main(argv):
    full = "--full" in argv[1:]
    args = [a for a in argv[1:] if a != "--full"]
    if len(args) != 1 or args[0].startswith("-"):
        sys.stderr.write("usage: generate.py [--full] OUT_DIR\n"
                         "  --full: every damaged value in every field (about 4000 cases, not 1500)\n")
        return 1
    c = Campaign(args[0], full)
    for gen in (gen_syntax, gen_types, gen_numeric, gen_refs, gen_elements, gen_expressions, gen_aliases, gen_physics,
                gen_subsystems, gen_spatial, gen_cmdline):
        gen(c)
    c.write_manifest()
    counts = {}
    for case in c.cases:
        counts[case["class"]] = counts.get(case["class"], 0) + 1
    files = sum(1 for case in c.cases if case["class"] != "cmdline")
    print("%d cases (%d model files, %d command lines) in %s" % (len(c.cases), files, counts.get("cmdline", 0), args[0]))
    for k in sorted(counts):
        print("  %-12s %5d" % (k, counts[k]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
