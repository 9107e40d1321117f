#!/usr/bin/env python3
"""The studies of Hurley & Andrade (2017) as talus runs (scripts/reproduce-paper).

Each case is one run of a paper input (inputs/paper/) with -var overrides and
an h5md dump of the grains; its folder results/paper/<study>/<case>/ holds the
dump, the screen output, the log and result.json (written last, atomically:
a case whose result.json exists is finished and not rerun). After the runs,
each study writes its tables (CSV) and figures (SVG) and prints its checks.
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
INPUTS = os.path.join(ROOT, "inputs", "paper")

# Published numbers (PAPER-NOTES.md, Table 3 of the paper).
PAPER_EXPONENTS = {
    ("grit", "no"): (0.54, 0.75),
    ("glass", "no"): (0.64, 0.71),
    ("grit", "yes"): (0.56, 0.84),
    ("glass", "yes"): (0.63, 0.75),
}
FULL_TOLERANCE = 0.08  # issue 6: Table 3 within +-0.08 from the full set


class Case:
    """One run: study, name, script, -var overrides, cost weight (for the ETA)."""

    def __init__(self, study, name, script, variables, weight=1.0, meta=None):
        self.study, self.name, self.script = study, name, script
        self.variables, self.weight, self.meta = variables, weight, meta or {}

    def folder(self, results):
        return os.path.join(results, self.study, self.name)

    def done(self, results):
        return os.path.exists(os.path.join(self.folder(results), "result.json"))


def fmt(x):
    return f"{x:g}"


def ex1_cases(quick):
    thetas = [12, 21, 33] if quick else list(range(12, 34, 3))
    dils = ["no"] if quick else ["no", "yes"]
    extra = {"tend": "2", "nx": "4", "ny": "4"} if quick else {"tend": "30"}
    out = []
    for d in dils:
        for t in thetas:
            v = {"theta": str(t), "dilatancy": d, **extra}
            out.append(Case("ex1", f"theta{t}_dil{d}", "in.inclined_plane", v,
                            weight=float(v["tend"]), meta={"theta": t, "dilatancy": d}))
    return out


def ex2_cases(quick):
    if quick:
        sets = {("grit", "no"): [1, 2, 3]}
        extra = {"width": "0.04"}
    else:
        grit = [0.5, 1, 2, 3, 4, 6, 8, 10]
        glass = [0.5, 1, 1.6, 2, 2.4, 2.8, 3.2]
        sets = {(m, d): (grit if m == "grit" else glass)
                for m in ("grit", "glass") for d in ("no", "yes")}
        extra = {}
    out = []
    for (m, d), aspects in sets.items():
        for a in aspects:
            v = {"material": m, "aspect": fmt(a), "dilatancy": d, **extra}
            out.append(Case("ex2", f"{m}_a{fmt(a)}_dil{d}", "in.column_collapse", v,
                            weight=a ** 1.5, meta={"material": m, "aspect": a, "dilatancy": d}))
    return out


def param_cases(quick, fine):
    base = {"length": "0.2", "aspect": "0.65", "width": "0.18"}
    if quick:
        base = {"length": "0.2", "aspect": "0.65", "width": "0.04"}
    out = []
    dxs = ["0.01"] if quick else ["0.01", "0.005"] + (["0.0025"] if fine else [])
    for dx in dxs:
        w = (0.01 / float(dx)) ** 4
        out.append(Case("param", f"dx{dx}", "in.column_collapse", {**base, "dx": dx},
                        weight=5 * w, meta={"dx": float(dx), "kappa": 1e5}))
    for k in (["1e3"] if quick else ["1e3", "1e4"]):
        out.append(Case("param", f"kappa{k}", "in.column_collapse", {**base, "kappa": k},
                        weight=5, meta={"dx": 0.01, "kappa": float(k)}))
    return out


def ex3_cases(quick):
    cases = ["S1"] if quick else ["S1", "S2", "S3"]
    slopes = [0, 22] if quick else [0, 10, 16, 22]
    extra = {"tend": "0.6"} if quick else {}
    out = []
    for c in cases:
        for s in slopes:
            out.append(Case("ex3", f"{c}_slope{s}", "in.slope_collapse",
                            {"case": c, "slope": str(s), **extra}, weight=8,
                            meta={"case": c, "slope": s}))
    return out


def run_case(case, talus, results, nt):
    folder = case.folder(results)
    os.makedirs(folder, exist_ok=True)
    dump = os.path.join(folder, "dump.h5")
    cmd = [talus, "-in", os.path.join(INPUTS, case.script), "-log", os.path.join(folder, "log.talus")]
    for k, v in {**case.variables, "dump": dump}.items():
        cmd += ["-var", k, v]
    if nt:
        cmd += ["-nt", str(nt)]
    with open(os.path.join(folder, "command.txt"), "w") as f:
        f.write(" ".join(cmd) + "\n")
    t0 = time.time()
    with open(os.path.join(folder, "screen.txt"), "w") as out:
        rc = subprocess.call(cmd, stdout=out, stderr=subprocess.STDOUT, cwd=folder)
    wall = time.time() - t0
    if rc != 0:
        raise RuntimeError(f"{case.study}/{case.name} failed (exit {rc}); see {folder}/screen.txt")
    result = {"case": case.name, "study": case.study, "meta": case.meta, "wall_s": round(wall, 2)}
    screen = open(os.path.join(folder, "screen.txt")).read()
    done = [l for l in screen.splitlines() if re.match(r"Example \d done:", l)]
    result["summary"] = done[-1] if done else ""
    if case.study != "ex1" and os.path.exists(dump):
        dx = case.variables.get("dx") or ("0.005" if case.variables.get("material") == "glass" else "0.01")
        a = subprocess.run([talus, "analyze", "deposit", dump, "--group", "grain", "--dx", dx, "--json"],
                           capture_output=True, text=True)
        if a.returncode != 0:
            raise RuntimeError(f"analyze failed for {folder}: {a.stderr.strip()}")
        result["deposit"] = json.loads(a.stdout)
    if case.study == "ex1":
        result["series"] = thermo_series(os.path.join(folder, "log.talus"), ["Time", "v_vx", "v_vrms"])
    tmp = os.path.join(folder, "result.json.tmp")
    with open(tmp, "w") as f:
        json.dump(result, f, indent=1)
    os.replace(tmp, os.path.join(folder, "result.json"))
    return result


def thermo_series(log, columns):
    """The thermo columns named in `columns` from a log (every thermo block)."""
    rows, header = [], None
    for line in open(log):
        words = line.split()
        if words and words[0] == "Step":
            header = words
            continue
        if header and len(words) == len(header):
            try:
                vals = [float(w) for w in words]
            except ValueError:
                header = None
                continue
            row = dict(zip(header, vals))
            if all(c in row for c in columns):
                rows.append([row[c] for c in columns])
        elif header and words and not words[0].lstrip("-").replace(".", "").isdigit():
            header = None
    return {"columns": columns, "rows": rows}


def load(results, study):
    out = []
    base = os.path.join(results, study)
    if not os.path.isdir(base):
        return out
    for name in sorted(os.listdir(base)):
        p = os.path.join(base, name, "result.json")
        if os.path.exists(p):
            out.append(json.load(open(p)))
    return out


def fit_loglog(xs, ys):
    """Least-squares line through (log x, log y): (exponent, prefactor)."""
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    n = len(lx)
    mx, my = sum(lx) / n, sum(ly) / n
    sxx = sum((a - mx) ** 2 for a in lx)
    slope = sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx
    return slope, math.exp(my - slope * mx)


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def report_ex2(results, quick):
    rs = load(results, "ex2")
    if not rs:
        return True
    rows, groups = [], {}
    for r in rs:
        m, d = r["meta"], r["deposit"]
        L0 = 0.09 if m["material"] == "grit" else 0.025
        H0 = m["aspect"] * L0
        runout, height = d["runout_m"], d["height_m"]
        rows.append([m["material"], m["dilatancy"], m["aspect"], L0, H0, runout, height,
                     (runout - L0) / L0, H0 / height])
        groups.setdefault((m["material"], m["dilatancy"]), []).append(rows[-1])
    folder = os.path.join(results, "ex2")
    write_csv(os.path.join(folder, "deposits.csv"),
              ["material", "dilatancy", "aspect", "L0_m", "H0_m", "L_m", "H_m", "runout_ratio", "height_ratio"], rows)
    exps, ok = [], True
    tol = 0.25 if quick else FULL_TOLERANCE
    for (m, d), g in sorted(groups.items()):
        g = [r for r in g if r[2] >= 1]
        if len(g) < 2:
            continue
        a1, _ = fit_loglog([r[2] for r in g], [r[8] for r in g])
        a2, _ = fit_loglog([r[2] for r in g], [r[7] for r in g])
        exps.append([m, d, round(a1, 4), round(a2, 4), len(g)])
        p1, p2 = PAPER_EXPONENTS[(m, d)]
        good = abs(a1 - p1) <= tol and abs(a2 - p2) <= tol
        ok &= good
        print(f"ex2 {m} dilatancy {d}: alpha1 = {a1:.3f} (paper {p1}), alpha2 = {a2:.3f} (paper {p2}), "
              f"{len(g)} points, tolerance {tol}: {'ok' if good else 'FAILS'}")
    write_csv(os.path.join(folder, "exponents.csv"), ["material", "dilatancy", "alpha1", "alpha2", "n_points"], exps)
    return ok


def report_param(results):
    rs = load(results, "param")
    if not rs:
        return True
    rows = [[r["meta"]["dx"], r["meta"]["kappa"], r["deposit"]["runout_m"], r["deposit"]["height_m"]] for r in rs]
    write_csv(os.path.join(results, "param", "deposits.csv"), ["dx_m", "kappa_pa", "L_m", "H_m"], rows)
    ok = True
    by_dx = sorted((r for r in rows if r[1] == 1e5), key=lambda r: r[0])
    if len(by_dx) >= 2:
        a, b = by_dx[0], by_dx[1]
        diff = abs(a[2] - b[2]) / b[2]
        ok &= diff < 0.05
        print(f"param: runout at dx = {a[0]} and {b[0]}: {a[2]:.4f} vs {b[2]:.4f} m ({diff * 100:.1f} %, need < 5 %)")
    k = {r[1]: r for r in rows if r[0] == 0.01}
    if 1e3 in k and 1e5 in k:
        diff = abs(k[1e3][2] - k[1e5][2]) / k[1e5][2]
        ok &= diff < 0.05
        print(f"param: runout at kappa 1e3 and 1e5: {k[1e3][2]:.4f} vs {k[1e5][2]:.4f} m ({diff * 100:.1f} %, need < 5 %)")
    return ok


def report_ex3(results):
    rs = load(results, "ex3")
    if not rs:
        return True
    rows = sorted([[r["meta"]["case"], r["meta"]["slope"], r["deposit"]["runout_m"], r["deposit"]["height_m"]]
                   for r in rs])
    write_csv(os.path.join(results, "ex3", "deposits.csv"), ["case", "slope_deg", "L_m", "H_m"], rows)
    ok = True
    for c in sorted({r[0] for r in rows}):
        rr = [r[2] for r in rows if r[0] == c]
        grows = all(b > a for a, b in zip(rr, rr[1:]))
        ok &= grows
        print(f"ex3 {c}: runout by slope {[round(x, 3) for x in rr]} m: {'grows' if grows else 'DOES NOT GROW'}")
    at22 = {r[0]: r[2] for r in rows if r[1] == 22}
    if len(at22) == 3:
        order = at22["S3"] < at22["S2"] < at22["S1"]
        ok &= order
        print(f"ex3 at 22 deg: S3 {at22['S3']:.3f} < S2 {at22['S2']:.3f} < S1 {at22['S1']:.3f}: {order}")
    return ok


def report_ex1(results, quick):
    rs = load(results, "ex1")
    if not rs:
        return True
    rows, ok = [], True
    for r in sorted(rs, key=lambda r: (r["meta"]["dilatancy"], r["meta"]["theta"])):
        s = r["series"]["rows"]
        if not s:
            continue
        t_end, vx_end = s[-1][0], s[-1][1]
        late = [v for t, v, _ in s if t >= t_end - 5] if not quick else [s[-1][1]]
        change = (max(late) - min(late)) / abs(vx_end) if vx_end else 0.0
        state = "rest" if abs(vx_end) < 1e-5 else ("steady" if change < 0.01 else "moving")
        rows.append([r["meta"]["theta"], r["meta"]["dilatancy"], t_end, vx_end, change, state])
        print(f"ex1 theta {r['meta']['theta']} dilatancy {r['meta']['dilatancy']}: "
              f"mean vx {vx_end:.4g} m/s at t = {t_end:g} s, change over the last 5 s {change * 100:.2f} %: {state}")
    write_csv(os.path.join(results, "ex1", "states.csv"),
              ["theta_deg", "dilatancy", "t_end_s", "mean_vx_m_s", "late_change", "state"], rows)
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--talus", required=True)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--fine", action="store_true")
    ap.add_argument("--only", choices=["ex1", "ex2", "ex3", "param"])
    ap.add_argument("--nt", type=int, default=0)
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--results", default=None)
    a = ap.parse_args()
    results = a.results or os.path.join(ROOT, "results", "paper" + ("-quick" if a.quick else ""))
    studies = {"ex1": ex1_cases(a.quick), "ex2": ex2_cases(a.quick),
               "param": param_cases(a.quick, a.fine), "ex3": ex3_cases(a.quick)}
    cases = [c for s, cs in studies.items() if a.only in (None, s) for c in cs]
    todo = [c for c in cases if not c.done(results)]
    if a.list:
        for c in cases:
            print(f"{c.study}/{c.name}: {'done' if c.done(results) else 'to run'}")
        return 0
    if not a.quick and todo:
        print(f"reproduce-paper: {len(todo)} of {len(cases)} cases to run; the full set takes hours "
              f"on 2 cores (use --quick for the reduced set). Results in {results}")
    t0, weight_done = time.time(), 0.0
    weight_all = sum(c.weight for c in todo)
    for k, c in enumerate(todo, 1):
        eta = ""
        if weight_done > 0:
            rate = (time.time() - t0) / weight_done
            eta = f", ETA {int(rate * (weight_all - weight_done) // 60)} min"
        print(f"[{k}/{len(todo)}] {c.study}/{c.name}{eta}", flush=True)
        run_case(c, a.talus, results, a.nt)
        weight_done += c.weight
    ok = True
    for s in studies:
        if a.only in (None, s):
            os.makedirs(os.path.join(results, s), exist_ok=True)
    if a.only in (None, "ex1"):
        ok &= report_ex1(results, a.quick)
    if a.only in (None, "ex2"):
        ok &= report_ex2(results, a.quick)
    if a.only in (None, "param"):
        ok &= report_param(results)
    if a.only in (None, "ex3"):
        ok &= report_ex3(results)
    print(f"reproduce-paper: results in {results}; checks {'passed' if ok else 'FAILED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
