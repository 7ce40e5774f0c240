#!/usr/bin/env python3
"""Runs the hostile-input campaign of tests/hostile/generate.py against the skymbd CLI.

    python3 tests/hostile/generate.py OUT
    python3 tests/hostile/run.py --cli build/bin/skymbd --cases OUT [--workdir DIR] [--jobs N]

or, generating into the work folder first (as the CTest test does):

    python3 tests/hostile/run.py --cli build/bin/skymbd --workdir DIR --generate [--full]

Every case runs with a timeout, and its outcome is one of (the first that applies):

  CRASH        killed by a signal, an exit code outside {0, 1, 2, 3} (unless the case expects
               SIGTERM's 143), or a sanitizer report on stderr
  HANG         the timeout passed
  NaN          'nan' or 'inf' in a row of the output CSV or in stdout
  EXIT0-WRONG  exit 0 where the case must fail, exit 0 with 'error' on stderr, or exit 0 on a
               redundant or singular model without a 'warning' on stderr
  BAD-MESSAGE  a non-zero exit with an empty stderr, with more than one line on stderr (warning
               lines aside), with a line not starting 'skymbd: ', or, for a model file, without
               the file's name
  WRONG-CODE   a clean exit code the case does not expect (2 for a valid model, 3 for a bad
               file, 1 for a bad value...)
  OK

It prints the counts per class and outcome, every non-OK case (its command, exit code and first
stderr line) and exits 1 if any case is CRASH, HANG, NaN or EXIT0-WRONG (with --strict: any
case that is not OK). Standard library only.
"""

import argparse
import json
import math
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor

OUTCOMES = ["CRASH", "HANG", "NaN", "EXIT0-WRONG", "BAD-MESSAGE", "WRONG-CODE", "OK"]
FATAL = {"CRASH", "HANG", "NaN", "EXIT0-WRONG"}
ALLOWED = {"fail1": {1}, "fail2": {2}, "fail3": {3}, "fail": {1, 2, 3}, "succeed": {0}, "0or3": {0, 3},
           "0or3warn": {0, 3}, "may": {0, 2, 3}, "sigterm": {143}}
SANITIZER = re.compile(r"AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|ThreadSanitizer|MemorySanitizer|"
                       r"runtime error:|terminate called|Segmentation fault|stack-overflow|Assertion .* failed")
NONFINITE = re.compile(r"(?<![A-Za-z_])[-+]?(nan|inf|infinity)(?![A-Za-z_])", re.IGNORECASE)
HERE = os.path.dirname(os.path.abspath(__file__))


def substitute(text, values):
    for k, v in values.items():
        text = text.replace("{" + k + "}", v)
    return text


def fifo_writer(path, data, stop):
    """Writes data into the FIFO once a reader opens it (polls without blocking, gives up on stop)."""
    while not stop.is_set():
        try:
            fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
        except OSError:  # ENXIO: no reader yet
            time.sleep(0.01)
            continue
        try:
            os.set_blocking(fd, True)
            view = memoryview(data.encode("utf-8"))
            while view and not stop.is_set():
                n = os.write(fd, view)
                view = view[n:]
        except OSError:
            pass
        finally:
            os.close(fd)
        return


def limit_memory(megabytes):
    """An address-space limit for this process, which every run inherits (set here rather than in
    each child: a preexec_fn makes every start a full fork)."""
    if megabytes > 0:
        import resource
        limit = megabytes * 1024 * 1024
        soft, hard = resource.getrlimit(resource.RLIMIT_AS)
        if hard != resource.RLIM_INFINITY:
            limit = min(limit, hard)
        resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


def csv_nonfinite(path):
    """The first row (after the header) holding a field that is not a finite number, or None."""
    try:
        with open(path, "r", errors="replace") as f:
            f.readline()
            for k, line in enumerate(f, start=2):
                for field in line.rstrip("\r\n").split(","):
                    try:
                        if not math.isfinite(float(field)):
                            return "line %d: %s" % (k, field)
                    except ValueError:
                        if NONFINITE.search(field):
                            return "line %d: %s" % (k, field)
    except (OSError, UnicodeError):
        return None
    return None


def model_path_of(argv):
    """The model path argument: the first positional argument after the command."""
    for a in argv[1:]:
        if a == "--":
            continue
        if a.startswith("-") and a != "-":
            return None
        return a
    return None


def classify(case, code, timed_out, stdout, stderr, out_file, argv):
    expect = case["expect"]
    allowed = ALLOWED[expect]
    lines = [l for l in stderr.splitlines() if l.strip()]
    if SANITIZER.search(stderr):
        return "CRASH", "sanitizer or runtime report on stderr"
    if timed_out:
        return "HANG", "no exit within the timeout"
    if code < 0:
        return "CRASH", "killed by signal %d (%s)" % (-code, signal.Signals(-code).name if -code in
                                                       signal.valid_signals() else "?")
    if code not in (0, 1, 2, 3) and code not in allowed:
        return "CRASH", "exit code %d" % code
    # a NaN or an infinity in the output
    if out_file and os.path.isfile(out_file) and out_file.endswith(".csv"):
        bad = csv_nonfinite(out_file)
        if bad:
            return "NaN", "output CSV " + bad
    scan = stdout
    for p in sorted({a for a in argv if len(a) > 3}, key=len, reverse=True):
        scan = scan.replace(p, "<arg>")  # paths and names given on the command line are not results
    if case.get("stdout") is None and case["argv"][:1] != ["gen"]:
        for line in scan.splitlines():
            if NONFINITE.search(line):
                return "NaN", "stdout: " + line.strip()[:200]
    if code == 0:
        if 0 not in allowed:
            return "EXIT0-WRONG", "exit 0, expected %s" % expect
        if re.search(r"\berror\b", stderr, re.IGNORECASE):
            return "EXIT0-WRONG", "exit 0 with an error on stderr"
        if expect == "0or3warn" and "warning" not in stderr.lower():
            return "EXIT0-WRONG", "exit 0 on a redundant or singular model without a warning"
    else:
        if not lines:
            return "BAD-MESSAGE", "exit %d with nothing on stderr" % code
        errors = [l for l in lines if "warning" not in l.lower()]
        if len(errors) > 1:
            return "BAD-MESSAGE", "%d lines on stderr" % len(errors)
        if errors and not errors[0].startswith("skymbd: "):
            return "BAD-MESSAGE", "stderr does not start with 'skymbd: '"
        if case.get("model_error") and code in (2, 3):
            path = model_path_of(argv)
            if path and path not in stderr:
                return "BAD-MESSAGE", "the message does not name the model file"
    if code not in allowed:
        return "WRONG-CODE", "exit %d, expected %s" % (code, expect)
    return "OK", ""


def make_h5_result(damage, args, values, tmp):
    """An HDF5 result of skymbd run on the case's model, damaged as the case says; its path."""
    path = os.path.join(tmp, "result.h5")
    if "text" in damage:
        with open(path, "wb") as f:
            f.write(damage["text"].encode("latin-1"))
        return path
    made = os.path.join(tmp, "made.h5")
    extra = ["--max-steps", "30"] if damage.get("failed_run") else []
    subprocess.run([args.cli, "run", values["model"], "-q", "--t-end", "0.5", "--report-step", "0.01", "-o", made] + extra,
                   stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=60)
    with open(made, "rb") as f:
        data = bytearray(f.read())
    if "truncate" in damage:
        data = data[:int(len(data) * damage["truncate"])]
    if "flip" in damage:
        rnd = random.Random(damage["seed"])
        for _ in range(damage["flip"]):
            k = rnd.randrange(len(data))
            data[k] ^= rnd.randrange(1, 256)
    if "zero_from" in damage:
        k = int(len(data) * damage["zero_from"])
        data[k:] = bytes(len(data) - k)
    if "zero_to" in damage:
        data[:damage["zero_to"]] = bytes(damage["zero_to"])
    with open(path, "wb") as f:
        f.write(bytes(data))
    return path


def run_case(case, args, gen_dir, work):
    tmp = os.path.join(work, "tmp", case["id"])
    shutil.rmtree(tmp, ignore_errors=True)
    os.makedirs(tmp)
    out_file = os.path.join(work, "out", case["id"] + (".png" if case["argv"][:1] == ["pattern"] else
                                                      ".mtx" if case["argv"][:1] == ["matrix"] else ".csv"))
    values = {"out": out_file, "tmp": tmp, "gen": gen_dir}
    if case.get("model"):
        values["model"] = os.path.join(gen_dir, case["model"])
    stop = threading.Event()
    writer = None
    if "fifo" in case:
        fifo = os.path.join(tmp, "model.fifo")
        try:
            os.mkfifo(fifo)
        except (OSError, AttributeError):
            return case, "OK", "skipped: cannot make a FIFO", None, 0.0, []
        values["fifo"] = fifo
        writer = threading.Thread(target=fifo_writer, args=(fifo, case["fifo"], stop), daemon=True)
        writer.start()
    if case.get("unreadable"):
        path = os.path.join(tmp, "unreadable.yaml")
        shutil.copyfile(values["model"], path)
        os.chmod(path, 0)
        values["unreadable"] = path
    if case.get("mkdir"):
        os.makedirs(substitute(case["mkdir"], values), exist_ok=True)
    if case.get("h5_result"):
        values["result"] = make_h5_result(case["h5_result"], args, values, tmp)
    if case.get("copy_model_to"):
        shutil.copyfile(values["model"], substitute(case["copy_model_to"], values))
    argv = [substitute(a, values) for a in case["argv"]]
    stdout_target = subprocess.PIPE
    devnull = None
    if case.get("stdout"):
        devnull = open(case["stdout"], "wb")
        stdout_target = devnull
    timeout = max(case.get("timeout", 0), args.timeout)
    t0 = time.monotonic()
    timed_out = False
    env = dict(os.environ)
    env.setdefault("OMP_NUM_THREADS", "1")
    proc = subprocess.Popen([args.cli] + argv, stdin=subprocess.DEVNULL, stdout=stdout_target, stderr=subprocess.PIPE,
                            cwd=tmp, start_new_session=True, env=env)
    timer = None
    if case.get("sigterm_after"):
        timer = threading.Timer(case["sigterm_after"], lambda: proc.poll() is None and proc.send_signal(signal.SIGTERM))
        timer.start()
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except OSError:
            pass
        stdout, stderr = proc.communicate()
    finally:
        if timer:
            timer.cancel()
        stop.set()
        if devnull:
            devnull.close()
    elapsed = time.monotonic() - t0
    stdout = (stdout or b"").decode("utf-8", "replace")
    stderr = (stderr or b"").decode("utf-8", "replace")
    outcome, why = classify(case, proc.returncode, timed_out, stdout, stderr, out_file, argv)
    result = {"code": None if timed_out else proc.returncode, "stderr": stderr[:2000], "stdout": stdout[:2000],
              "why": why, "seconds": round(elapsed, 3)}
    if not args.keep:
        shutil.rmtree(tmp, ignore_errors=True)
        if outcome == "OK" and os.path.exists(out_file):
            os.remove(out_file)
    return case, outcome, why, result, elapsed, argv


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", required=True, help="the skymbd executable")
    ap.add_argument("--cases", help="the folder generate.py wrote (default: WORKDIR/cases)")
    ap.add_argument("--workdir", help="scratch and output folder (default: CASES/../run)")
    ap.add_argument("--generate", action="store_true", help="run generate.py into the cases folder first")
    ap.add_argument("--full", action="store_true", help="with --generate: the full campaign (generate.py --full)")
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds per invocation (default 20)")
    ap.add_argument("--jobs", type=int, default=1, help="cases run at once (default 1)")
    ap.add_argument("--memory-limit", type=int, default=None,
                    help="address-space limit per run in MiB (default 4096; 0 = none, as a sanitizer build needs)")
    ap.add_argument("--filter", help="run only the cases whose id, class or description matches this regex")
    ap.add_argument("--strict", action="store_true", help="exit 1 on any outcome but OK")
    ap.add_argument("--keep", action="store_true", help="keep every output and scratch folder")
    ap.add_argument("--report", help="write every result as JSON to this file")
    args = ap.parse_args()

    args.cli = os.path.abspath(args.cli)
    if not os.access(args.cli, os.X_OK):
        sys.stderr.write("run.py: %s is not an executable\n" % args.cli)
        return 2
    if args.cases is None and args.workdir is None:
        ap.error("give --cases or --workdir")
    work = os.path.abspath(args.workdir or os.path.join(args.cases, os.pardir, "run"))
    gen_dir = os.path.abspath(args.cases or os.path.join(work, "cases"))
    if args.generate:
        shutil.rmtree(gen_dir, ignore_errors=True)
        subprocess.check_call([sys.executable, os.path.join(HERE, "generate.py")] + (["--full"] if args.full else []) +
                              [gen_dir], stdout=subprocess.DEVNULL)
    if args.memory_limit is None:
        with open(args.cli, "rb") as f:
            data = f.read()
        sanitized = b"__asan_" in data or b"__tsan_" in data or b"__msan_" in data  # they reserve terabytes
        args.memory_limit = 0 if sanitized else 4096
    limit_memory(args.memory_limit)
    with open(os.path.join(gen_dir, "cases.json")) as f:
        cases = json.load(f)["cases"]
    if args.filter:
        rx = re.compile(args.filter)
        cases = [c for c in cases if rx.search(c["id"]) or rx.search(c["class"]) or rx.search(c["desc"])]
    for d in ("out", "tmp"):
        shutil.rmtree(os.path.join(work, d), ignore_errors=True)
        os.makedirs(os.path.join(work, d))

    t0 = time.monotonic()
    results = []
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for r in pool.map(lambda c: run_case(c, args, gen_dir, work), cases):
            results.append(r)
    wall = time.monotonic() - t0

    classes = sorted({c["class"] for c in cases})
    counts = {k: {o: 0 for o in OUTCOMES} for k in classes}
    for case, outcome, why, result, elapsed, argv in results:
        counts[case["class"]][outcome] += 1
    width = max([len(k) for k in classes] + [5])
    print("hostile inputs: %d cases against %s in %.1f s" % (len(results), args.cli, wall))
    print("%-*s %6s " % (width, "class", "cases") + " ".join("%11s" % o for o in OUTCOMES))
    total = {o: 0 for o in OUTCOMES}
    for k in classes:
        n = sum(counts[k].values())
        print("%-*s %6d " % (width, k, n) + " ".join("%11d" % counts[k][o] for o in OUTCOMES))
        for o in OUTCOMES:
            total[o] += counts[k][o]
    print("%-*s %6d " % (width, "total", len(results)) + " ".join("%11d" % total[o] for o in OUTCOMES))
    bad = [r for r in results if r[1] != "OK"]
    bad.sort(key=lambda r: (OUTCOMES.index(r[1]), r[0]["id"]))
    if bad:
        print("\nnot OK:")
    for case, outcome, why, result, elapsed, argv in bad:
        first = next((l for l in result["stderr"].splitlines() if l.strip()), "") if result else ""
        code = result["code"] if result else None
        print("%-11s %s [%s] %s" % (outcome, case["id"], case["expect"], case["desc"]))
        print("    $ skymbd %s" % " ".join(a if len(a) < 120 else a[:100] + "...(%d chars)" % len(a) for a in argv))
        print("    exit %s (%s, %.2f s); stderr: %s" % (code, why, elapsed, first[:300]))
    slow = sorted(results, key=lambda r: -r[4])[:5]
    print("\nslowest: " + ", ".join("%s %.2f s" % (r[0]["id"], r[4]) for r in slow))
    if args.report:
        with open(args.report, "w") as f:
            json.dump([{"id": c["id"], "class": c["class"], "desc": c["desc"], "expect": c["expect"], "argv": a,
                        "outcome": o, "why": w, "result": r} for c, o, w, r, e, a in results], f, indent=1)
    failed = [r for r in results if r[1] in FATAL or (args.strict and r[1] != "OK")]
    if failed:
        print("\nFAILED: %d cases are %s" % (len(failed), ", ".join(sorted({r[1] for r in failed}))))
        return 1
    print("\npassed: no CRASH, HANG, NaN or EXIT0-WRONG")
    return 0


if __name__ == "__main__":
    sys.exit(main())
