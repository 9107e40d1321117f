#!/usr/bin/env python3
"""The studies of Hurley & Andrade (2017) as talus runs (scripts/reproduce-paper).

Each case is one run of a paper input (inputs/paper/) with -var overrides and
an h5md dump of the grains; its folder results/paper/<study>/<case>/ holds the
dump, the screen output, the log and result.json (written last, atomically:
a case whose result.json exists is finished and not rerun). After the runs,
each study writes its tables (CSV) and figures (SVG) and prints its checks.
"""
import argparse
import concurrent.futures
import json
import math
import os
import re
import shutil
import subprocess
import sys
import threading
import time

import paper_figures as figs

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
INPUTS = os.path.join(ROOT, "inputs", "paper")

# Published numbers (Table 3 of Hurley & Andrade 2017).
PAPER_EXPONENTS = {
    ("grit", "no"): (0.54, 0.75),
    ("glass", "no"): (0.64, 0.71),
    ("grit", "yes"): (0.56, 0.84),
    ("glass", "yes"): (0.63, 0.75),
}
FULL_TOLERANCE = 0.08  # issue 6: Table 3 within +-0.08 from the full set
SIGMA_TOLERANCE = 0.05  # issue 17: sigma_zz within 5 % of rho0 g cos(theta) (h - z)
# Quick: 16 grains a bin (4 x 4 cross-section) averaged over 1 s instead of
# 50 over 5 s of steady flow: the mean keeps about twice the scatter.
QUICK_SIGMA_TOLERANCE = 0.10
# issue 17: at rest below yield when the mean |v_x| is at most 1 % of the
# continuum steady mean at 21 deg (Eq. 9 on an infinite slope, 0.753 m/s
# for the 15 cm layer).
REST_FRACTION = 1e-2
# issue 17: the interior shear rate of the steady flows within 5 % of Eq. 9's.
SHEAR_RATE_TOLERANCE = 0.05
EX1_LAW = {"mu_s": 0.268, "mu_p": 0.557, "dstar": 15.0}  # Table 1


# Checks that fail for a known reason in the engine, with that reason: they
# are run and printed, but do not fail the set. A known-open check that
# passes says so (then remove it here and from docs/validation.md). None
# is open.
KNOWN_OPEN = {}


def gate(name, good):
    """(passes, word to print) of check `name`."""
    if name in KNOWN_OPEN:
        return True, ("ok (known open, now passes: remove it from KNOWN_OPEN)" if good
                      else f"KNOWN OPEN ({KNOWN_OPEN[name]})")
    return good, "ok" if good else "FAILS"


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
    # Quick: frames and thermo rows every 100 steps (0.03 s), for the stress
    # average of the last second and the onset in v_x(t).
    extra = ({"tend": "2", "nx": "4", "ny": "4", "dumpevery": "100", "thermo": "100"} if quick
             else {"tend": "30"})
    out = []
    for d in dils:
        for t in thetas:
            v = {"theta": str(t), "dilatancy": d, **extra}
            # Quick: the flows (21, 33 deg) at the Courant step, where they
            # are converged already (0.19 % at half the step, 21 deg, paper
            # size; docs/validation.md); the printed step, 13 times smaller,
            # only where the rest check needs it.
            if quick and t >= 18:
                v["dtvisc"] = "no"
            out.append(Case("ex1", f"theta{t}_dil{d}", "in.inclined_plane", v,
                            weight=float(v["tend"]), meta={"theta": t, "dilatancy": d}))
    # Full set: the time-step convergence (issue 17) of the 21-deg flow.
    if not quick:
        v = {"theta": "21", "dilatancy": "no", **extra, "dtscale": "0.5"}
        out.append(Case("ex1", "theta21_dilno_dt0.5", "in.inclined_plane", v, weight=2 * float(v["tend"]),
                        meta={"theta": 21, "dilatancy": "no", "dtscale": 0.5}))
    # Full set: also the opt-in law that rests below yield (docs/theory.md,
    # "Elastoplastic stress law", "Hourglass control") at the angles the
    # paper's statements are about.
    for t in ([] if quick else EX1_ELASTOPLASTIC_THETAS):
        v = {"theta": str(t), "dilatancy": "no", **extra, **EX1_ELASTOPLASTIC, **EX1_ELASTOPLASTIC_END.get(t, {})}
        out.append(Case("ex1", f"theta{t}_dilno_ep", "in.inclined_plane", v, weight=float(v["tend"]),
                        meta={"theta": t, "dilatancy": "no", "law": "elastoplastic"}))
    return out


# vstop 0: to 30 s even at rest (the check is max |v| at 30 s).
EX1_ELASTOPLASTIC = {"stress_law": "elastoplastic", "hourglass": "0.03", "vstop": "0"}
EX1_ELASTOPLASTIC_THETAS = [12, 15, 21, 33]
# At 33 deg the layer accelerates to about 20 m/s by 22 s, where a grain
# passed through the floor (run stopped unstable at step 74110): 20 s.
EX1_ELASTOPLASTIC_END = {33: {"tend": "20"}}


def ex1_group(meta):
    """The figure group of an Ex. 1 case: its dilatancy, with `_ep` for the
    elastoplastic law."""
    return meta["dilatancy"] + ("_ep" if meta.get("law") == "elastoplastic" else "")


def ex2_cases(quick):
    if quick:
        # Quick: grit columns 6 grains long (L0 = 6 cm instead of 9) in a
        # 4 cm slot, the paper's law only: at the printed step of Eq. 22 the
        # paper-size a = 3 column alone takes about 130,000 steps to rest;
        # these three take about 100,000 together. The elastoplastic series
        # is in the full set.
        sets = {("grit", "no"): [1, 2, 3]}
        extra = {"width": "0.04", "length": fmt(QUICK_EX2_L0)}
    else:
        sets = {(m, d): EX2_ASPECTS[m] for m in ("grit", "glass") for d in ("no", "yes")}
        extra = {}
    ep = EX2_ELASTOPLASTIC
    # (law, its variables, columns, spacing or None for the default, cost factor)
    series = [("viscous", {}, sets, None, 1)]
    if not quick:
        series.append(("elastoplastic", ep, sets, None, 1))
    if not quick:
        # The glass columns again at half the spacing, in a narrower
        # periodic slot to keep the cost at 8x, not 16x.
        fine = {(m, d): a for (m, d), a in sets.items() if m == "glass"}
        series.append(("elastoplastic", {**ep, "width": fmt(EX2_GLASS_FINE_WIDTH)}, fine, EX2_GLASS_FINE_DX, 8))
    out = []
    for law, law_vars, columns, dx, cost in series:
        spacing = {} if dx is None else {"dx": fmt(dx)}
        for (m, d), aspects in columns.items():
            for a in aspects:
                v = {"material": m, "aspect": fmt(a), "dilatancy": d, **extra, **law_vars, **spacing}
                name = f"{m}_a{fmt(a)}_dil{d}{law_suffix(law)}" + (f"_dx{fmt(dx)}" if dx else "")
                meta = {"material": m, "aspect": a, "dilatancy": d, "law": law, **({"dx": dx} if dx else {}),
                        **({"length": QUICK_EX2_L0} if quick else {})}
                out.append(Case("ex2", name, "in.column_collapse", v, weight=cost * a ** 1.5, meta=meta))
    # Full set: the time-step convergence (issue 17) at half the step.
    for a in ([] if quick else EX2_DT_ASPECTS):
        v = {"material": "grit", "aspect": fmt(a), "dilatancy": "no", "dtscale": "0.5"}
        meta = {"material": "grit", "aspect": a, "dilatancy": "no", "law": "viscous", "dtscale": 0.5}
        out.append(Case("ex2", f"grit_a{fmt(a)}_dilno_dt0.5", "in.column_collapse", v, weight=2 * a ** 1.5, meta=meta))
    return out


# L0 of the quick set's columns, m.
QUICK_EX2_L0 = 0.06
# Aspect ratios run again at half the time step (fix dt/sph scale 0.5); the
# deposits must change by less than EX2_DT_TOLERANCE (issue 17).
EX2_DT_ASPECTS = [2, 6]
EX2_DT_TOLERANCE = 0.02


# The opt-in law with memory (docs/theory.md, "Rigid regime"), as in Ex. 1;
# it stops on the script's rule (the fastest grain), as the paper's law.
EX2_ELASTOPLASTIC = {"stress_law": "elastoplastic", "hourglass": "0.03"}
# Window of the at-rest check of the Ex. 2 deposits, s.
REST_WINDOW = 0.25
# in.column_collapse's defaults per material (Table 2): spacing and L0, m.
EX2_DX = {"grit": 0.01, "glass": 0.005}
EX2_L0 = {"grit": 0.09, "glass": 0.025}
EX2_ASPECTS = {"grit": [0.5, 1, 2, 3, 4, 6, 8, 10], "glass": [0.5, 1, 1.6, 2, 2.4, 2.8, 3.2]}
# The glass deposits are 2-5 spacings high at the paper's dx = 5 mm, and
# their heights grow by 30-45 % at half of it (docs/validation.md, "Ex. 2:
# glass at half the spacing"), so the full set also runs the glass at
# 2.5 mm. Slot 2.5 cm wide (10 spacings, periodic): at dx = 5 mm the
# heights in a 2.5 cm and in the paper's 10 cm slot are the same to 0.1 mm.
EX2_GLASS_FINE_DX = 0.0025
EX2_GLASS_FINE_WIDTH = 0.025


def param_cases(quick, fine):
    base = {"length": "0.2", "aspect": "0.65", "width": "0.18"}
    if quick:
        base = {"length": "0.2", "aspect": "0.65", "width": "0.04"}
    out = []
    dxs = ["0.01"] if quick else ["0.01", "0.005"] + (["0.0025"] if fine else [])
    # Full set: every resolution stops at the stop speed of dx = 1 cm (the
    # input's default 0.08 sqrt(g dx) falls with dx while the deposits creep
    # at ~2 cm/s, so the finer columns would not stop before tend).
    stop = {} if quick else {"vstop": f"{0.08 * math.sqrt(9.81 * 0.01):.17g}"}
    # The finest (378,792 atoms, ~10,000 steps) runs to 0.71 s, when the
    # dx = 1 cm column is at rest, with a frame every 1000 steps; the two
    # finest are compared at its last time (report_param).
    finest = {"tend": "0.71", "dumpevery": "1000"}
    for dx in dxs:
        w = (0.01 / float(dx)) ** 4
        v = {**base, "dx": dx, **stop, **(finest if dx == "0.0025" else {})}
        out.append(Case("param", f"dx{dx}", "in.column_collapse", v,
                        weight=5 * w, meta={"dx": float(dx), "kappa": 1e5}))
    # Full set: the kappa study. 1e6 and 1e7: the paper's Fig. 5b read as
    # kappa = 1e5 (its "reduced bulk modulus") against a modulus 100 times
    # larger (docs/validation.md, "Ex. 2 parametric"); the Courant step
    # falls as 1/sqrt(kappa) (the printed viscous term does not depend on
    # kappa). 1e3 and 1e4 are reported.
    for k in ([] if quick else ["1e3", "1e4", "1e6", "1e7"]):
        out.append(Case("param", f"kappa{k}", "in.column_collapse", {**base, "kappa": k},
                        weight=5 * max(1.0, math.sqrt(float(k) / 1e5)),
                        meta={"dx": 0.01, "kappa": float(k)}))
    return out


def ex3_cases(quick):
    cases = ["S1"] if quick else ["S1", "S2", "S3"]
    slopes = [0, 22] if quick else [0, 10, 16, 22]
    # Quick: 4 grains across (side walls modelled) on a 1 m floor, to 0.5 s.
    extra = {"tend": "0.5", "ny": "4", "floor": "1.0"} if quick else {}
    out = []
    for c in cases:
        for s in slopes:
            out.append(Case("ex3", f"{c}_slope{s}", "in.slope_collapse",
                            {"case": c, "slope": str(s), **extra}, weight=8,
                            meta={"case": c, "slope": s}))
    return out


def run_all(todo, talus, results, nt, jobs):
    """Runs the cases of `todo`, `jobs` at a time, with a progress line (case
    k of n, ETA from the cost weights of the cases finished so far) as each
    starts. A failed case stops the set after the running ones end."""
    if jobs > 1 and not nt:
        nt = max(1, (os.cpu_count() or 1) // jobs)  # the cores shared among the jobs
    t0, done = time.time(), {"weight": 0.0, "started": 0}
    weight_all = sum(c.weight for c in todo)
    lock = threading.Lock()

    def one(c):
        with lock:
            done["started"] += 1
            eta = ""
            if done["weight"] > 0:
                rate = (time.time() - t0) / done["weight"]
                eta = f", ETA {int(rate * (weight_all - done['weight']) // 60)} min"
            print(f"[{done['started']}/{len(todo)}] {c.study}/{c.name}{eta}", flush=True)
        run_case(c, talus, results, nt)
        with lock:
            done["weight"] += c.weight

    pool = concurrent.futures.ThreadPoolExecutor(max_workers=max(1, jobs))
    try:
        for f in [pool.submit(one, c) for c in todo]:
            f.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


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
    return record_case(case, talus, folder, wall)


def record_case(case, talus, folder, wall):
    """Analyses a finished run in `folder` (screen.txt, dump.h5, log.talus)
    and writes its result.json, which marks the case done."""
    result = {"case": case.name, "study": case.study, "meta": case.meta, "wall_s": round(wall, 2)}
    dump = os.path.join(folder, "dump.h5")
    screen = open(os.path.join(folder, "screen.txt")).read()
    done = [l for l in screen.splitlines() if re.match(r"Example \d done:", l)]
    result["summary"] = done[-1] if done else ""
    # The collapses count the grains whose centre is in a wall body and
    # those that left the floor (issue 17: both must be 0).
    lost = re.search(r"(\d+) grains in a wall, (\d+) off the floor", result["summary"])
    if lost:
        result["in_wall"], result["off_floor"] = int(lost.group(1)), int(lost.group(2))
    if case.study != "ex1" and os.path.exists(dump):
        dx = case.variables.get("dx") or ("0.005" if case.variables.get("material") == "glass" else "0.01")
        a = subprocess.run([talus, "analyze", "deposit", dump, "--group", "grain", "--dx", dx, "--json"],
                           capture_output=True, text=True)
        # A run that leaves no deposit (every grain lost) is a result too.
        result["deposit"] = json.loads(a.stdout) if a.returncode == 0 else None
        if a.returncode != 0:
            result["no_deposit"] = a.stderr.strip().splitlines()[0]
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


write_csv = figs.write_csv


def with_deposit(rs):
    """(cases of `rs` with a deposit, cases without); prints the latter."""
    missing = [r for r in rs if r.get("deposit") is None]
    for r in missing:
        print(f"{r['study']}/{r['case']}: no deposit ({r.get('no_deposit', '')}): FAILS")
    return [r for r in rs if r.get("deposit") is not None], missing


def check_grains_kept(study, rs):
    """Prints and returns whether every run of `rs` kept its grains out of
    the walls and on the floor (issue 17), from the scripts' counts."""
    bad = [r for r in rs if r.get("in_wall", 0) or r.get("off_floor", 0)]
    unknown = [r for r in rs if "in_wall" not in r]
    for r in bad:
        print(f"{study}/{r['case']}: {r['in_wall']} grain centres in a wall, {r['off_floor']} off the floor: FAILS")
    for r in unknown:
        print(f"{study}/{r['case']}: the summary line does not count the grains in walls: FAILS")
    print(f"{study}: grains in a wall or off the floor at the end: "
          f"{sum(r.get('in_wall', 0) + r.get('off_floor', 0) for r in rs)} in {len(rs)} runs")
    return not bad and not unknown


def report_ex2(results, quick, talus):
    everything = load(results, "ex2")
    rs, missing = with_deposit(everything)
    if not rs:
        return not missing
    kept = check_grains_kept("ex2", everything)
    ok = check_ex2_dt(rs)
    rs = [r for r in rs if "dtscale" not in r["meta"]]
    rows, groups = [], {}
    for r in rs:
        m, d = r["meta"], r["deposit"]
        L0 = m.get("length", EX2_L0[m["material"]])
        H0 = m["aspect"] * L0
        dx = m.get("dx", EX2_DX[m["material"]])
        runout, height = d["runout_m"], d["height_m"]
        law = m.get("law", "viscous")
        # Settling: the height change over the last REST_WINDOW of the run.
        before = deposit_at(talus, dump_of(results, r), d["time_s"] - REST_WINDOW, dx)["height_m"]
        rows.append([m["material"], m["dilatancy"], m["aspect"], L0, H0, runout, height,
                     (runout - L0) / L0, H0 / height, law, height - before, dx])
        groups.setdefault((m["material"], m["dilatancy"], law, dx), []).append(rows[-1])
    folder = os.path.join(results, "ex2")
    write_csv(os.path.join(folder, "deposits.csv"),
              ["material", "dilatancy", "aspect", "L0_m", "H0_m", "L_m", "H_m", "runout_ratio", "height_ratio",
               "stress_law", "H_change_last_0.25s_m", "dx_m"], rows)
    ok &= check_ex2_rest(rows) and kept and not missing
    exps, fits = [], {}
    for key, g in sorted(groups.items(), key=lambda kv: (kv[0][2] != "viscous", kv[0])):
        m, d, law, dx = key
        g = [r for r in g if r[2] >= 1]
        if len(g) < 3:
            print(f"ex2 {m} dilatancy {d}, {law} law, dx {dx:g} m: {len(g)} columns with a >= 1, "
                  f"need 3 for the fit: FAILS")
            ok = False
            continue
        a1, l1 = fit_loglog([r[2] for r in g], [r[8] for r in g])
        a2, l2 = fit_loglog([r[2] for r in g], [r[7] for r in g])
        fits[key] = (a1, l1, a2, l2)
        exps.append([m, d, round(a1, 4), round(a2, 4), len(g), law, dx])
        p1, p2 = PAPER_EXPONENTS[(m, d)]
        if quick:
            # Quick: three columns of 6 grains at a = 1..3 cannot give Table
            # 3's exponents (fitted over a = 0.5..10 of 9-grain columns;
            # docs/validation.md, "Ex. 2: scaling (quick set)"): they are
            # printed, and the check is the paper's qualitative statement,
            # both ratios growing with a.
            by_a = sorted(g, key=lambda r: r[2])
            good = all(u[7] < v[7] and u[8] < v[8] for u, v in zip(by_a, by_a[1:]))
            ok &= good
            print(f"ex2 {m} dilatancy {d}, {law} law, dx {dx:g} m: alpha1 = {a1:.3f} (paper {p1}), alpha2 = {a2:.3f} "
                  f"(paper {p2}), {len(g)} points (not a check in the quick set); (L - L0)/L0 and H0/H grow with a: "
                  f"{'ok' if good else 'FAILS'}")
            continue
        good = abs(a1 - p1) <= FULL_TOLERANCE and abs(a2 - p2) <= FULL_TOLERANCE
        ok &= good
        print(f"ex2 {m} dilatancy {d}, {law} law, dx {dx:g} m: alpha1 = {a1:.3f} (paper {p1}), alpha2 = {a2:.3f} "
              f"(paper {p2}), {len(g)} points, tolerance {FULL_TOLERANCE}: {'ok' if good else 'FAILS'}")
    write_csv(os.path.join(folder, "exponents.csv"),
              ["material", "dilatancy", "alpha1", "alpha2", "n_points", "stress_law", "dx_m"], exps)
    pts = {k: [(r[2], r[7], r[8]) for r in g] for k, g in groups.items()}
    report_figures("ex2", figs.ex2_figures(talus, folder, pts, fits, PAPER_EXPONENTS, EX2_DX))
    return ok


def check_ex2_dt(rs):
    """Prints and returns whether the deposits run at half the time step
    (meta dtscale) differ from those at the default step by less than
    EX2_DT_TOLERANCE in runout and height."""
    ok = True
    base = {(r["meta"]["material"], r["meta"]["aspect"], r["meta"]["dilatancy"]): r for r in rs
            if "dtscale" not in r["meta"] and r["meta"].get("law") == "viscous" and "dx" not in r["meta"]}
    for r in (r for r in rs if "dtscale" in r["meta"]):
        m = r["meta"]
        b = base.get((m["material"], m["aspect"], m["dilatancy"]))
        if b is None:
            print(f"ex2/{r['case']}: no run at the default step to compare with: FAILS")
            ok = False
            continue
        dl = r["deposit"]["runout_m"] / b["deposit"]["runout_m"] - 1
        dh = r["deposit"]["height_m"] / b["deposit"]["height_m"] - 1
        good = abs(dl) < EX2_DT_TOLERANCE and abs(dh) < EX2_DT_TOLERANCE
        ok &= good
        print(f"ex2 {m['material']} a = {m['aspect']:g}: half the time step changes the runout by {100 * dl:+.2f} %, "
              f"the height by {100 * dh:+.2f} % (need < {100 * EX2_DT_TOLERANCE:g} %): {'ok' if good else 'FAILS'}")
    return ok


def check_ex2_rest(rows):
    """Prints the height change over the last REST_WINDOW of every Ex. 2
    run (rows of report_ex2) and checks that the deposits are at rest: a
    change below half a spacing, the resolution of the height rule. At the
    printed step of Eq. 22 both laws' deposits rest (docs/validation.md)."""
    ok = True
    for law in ("viscous", "elastoplastic"):
        rr = [r for r in rows if r[9] == law]
        if not rr:
            continue
        worst = max(rr, key=lambda r: abs(r[10]) / r[11])
        rel = abs(worst[10]) / worst[11]
        good = rel < 0.5
        ok &= good
        print(f"ex2 {law} law: height change over the last {REST_WINDOW} s at most {rel:.2f} dx "
              f"({worst[0]} a = {worst[2]:g}, dilatancy {worst[1]}, dx {worst[11]:g} m: "
              f"{1000 * worst[10]:+.1f} mm), need < 0.5 dx: {'ok' if good else 'FAILS'}")
    return ok


def report_figures(study, made):
    print(f"{study}: figures " + ", ".join(os.path.basename(f) for f in made))


def dump_of(results, r):
    return os.path.join(results, r["study"], r["case"], "dump.h5")


def report_param(results, talus):
    everything = load(results, "param")
    rs, missing = with_deposit(everything)
    ok = check_grains_kept("param", everything) and not missing
    if not rs:
        return ok
    rows = [[r["meta"]["dx"], r["meta"]["kappa"], r["deposit"]["runout_m"], r["deposit"]["height_m"]] for r in rs]
    write_csv(os.path.join(results, "param", "deposits.csv"), ["dx_m", "kappa_pa", "L_m", "H_m"], rows)
    by_dx = sorted((r for r in rs if r["meta"]["kappa"] == 1e5), key=lambda r: r["meta"]["dx"])
    if len(by_dx) >= 2:
        # At the same time: the last frame of the one that ended first.
        a, b = by_dx[0], by_dx[1]
        t = min(a["deposit"]["time_s"], b["deposit"]["time_s"])
        (ta, la), (tb, lb) = (runout_at(talus, dump_of(results, r), t, r["meta"]["dx"]) for r in (a, b))
        diff = abs(la - lb) / lb
        ok &= diff < 0.05
        print(f"param: runout at dx = {a['meta']['dx']} and {b['meta']['dx']}, t = {ta:.3f} and {tb:.3f} s: "
              f"{la:.4f} vs {lb:.4f} m ({diff * 100:.1f} %, need < 5 %)")
    k = {r[1]: r for r in rows if r[0] == 0.01}
    if 1e7 in k and 1e5 in k:
        # issue 17 (b): Fig. 5b compares "the reduced bulk modulus" (1e5)
        # with "the largest" (1e7); the paper says it changes little.
        diff = abs(k[1e7][2] - k[1e5][2]) / k[1e7][2]
        good = diff < 0.05
        ok &= good
        print(f"param: runout at kappa 1e5 and 1e7 (Fig. 5b, the reduced and the largest modulus): "
              f"{k[1e5][2]:.4f} vs {k[1e7][2]:.4f} m ({diff * 100:.1f} %, need < 5 %): {'ok' if good else 'FAILS'}")
    for soft in (1e3, 1e4):
        if soft in k and 1e5 in k:
            # Reported, not checked: at kappa 1e3 Eq. 4 compresses the base
            # of the 13 cm column to twice rho0 (docs/validation.md).
            diff = (k[soft][2] - k[1e5][2]) / k[1e5][2]
            print(f"param: runout at kappa {soft:g} against 1e5: {k[soft][2]:.4f} vs {k[1e5][2]:.4f} m "
                  f"({diff * 100:+.1f} %; reported, not checked), height {k[soft][3]:.4f} vs {k[1e5][3]:.4f} m")
    cases = [(r["case"], r["meta"]["dx"], r["meta"]["kappa"], dump_of(results, r)) for r in rs]
    report_figures("param", figs.param_figures(talus, os.path.join(results, "param"), cases))
    return ok


# Ex. 3 runouts are also compared at one time during the flow: on 16-22
# deg the fastest fronts reach the end of the 1.5 m floor before tend, where
# grains leave the floor, so the last frame's runout is cut there.
EX3_COMMON_TIME = 0.6


def deposit_at(talus, dump, t, dx=0.01):
    """`talus analyze deposit` of the dump frame nearest time t."""
    times = talus.analyze_json("stop", dump, "--speed", "max", "--trim", "0")["times_s"]
    frame = min(range(len(times)), key=lambda k: abs(times[k] - t))
    return talus.analyze_json("deposit", dump, "--dx", f"{dx}", "--frame", str(frame))


def runout_at(talus, dump, t, dx=0.01):
    """(time, runout) of the dump frame nearest time t."""
    d = deposit_at(talus, dump, t, dx)
    return d["time_s"], d["runout_m"]


def reached_floor_end(results, r):
    """Whether the run of result `r` warned that its flow reached the end of
    the floor (in.slope_collapse)."""
    screen = os.path.join(results, r["study"], r["case"], "screen.txt")
    return os.path.exists(screen) and "reached the end of the floor" in open(screen).read()


def check_ex3_order(rows, column, what):
    """Prints and returns whether the runouts in `column` of `rows` (case,
    slope, ...) grow with slope for each case and order S3 < S2 < S1 at 22 deg."""
    ok = True
    for c in sorted({r[0] for r in rows}):
        rr = [r[column] for r in rows if r[0] == c]
        grows = all(b > a for a, b in zip(rr, rr[1:]))
        ok &= grows
        print(f"ex3 {c}: {what} by slope {[round(x, 3) for x in rr]} m: {'grows' if grows else 'DOES NOT GROW'}")
    at22 = {r[0]: r[column] for r in rows if r[1] == 22}
    if len(at22) == 3:
        order = at22["S3"] < at22["S2"] < at22["S1"]
        ok &= order
        print(f"ex3 at 22 deg, {what}: S3 {at22['S3']:.3f} < S2 {at22['S2']:.3f} < S1 {at22['S1']:.3f}: {order}")
    return ok


def report_ex3(results, talus):
    everything = load(results, "ex3")
    rs, missing = with_deposit(everything)
    kept = check_grains_kept("ex3", everything) and not missing
    if not rs:
        return kept
    # The quick set ends at 0.5 s: then the common time is the earliest end.
    common = min([EX3_COMMON_TIME] + [r["deposit"]["time_s"] for r in rs])
    rows = []
    for r in rs:
        t, early = runout_at(talus, dump_of(results, r), common)
        rows.append([r["meta"]["case"], r["meta"]["slope"], r["deposit"]["runout_m"], r["deposit"]["height_m"],
                     r["deposit"]["time_s"], t, early])
    rows.sort()
    write_csv(os.path.join(results, "ex3", "deposits.csv"),
              ["case", "slope_deg", "L_m", "H_m", "t_end_s", "t_common_s", "L_common_m"], rows)
    # The last frames are reported; the check that counts is the common
    # time, where every front is still on the floor.
    check_ex3_order(rows, 2, "runout at the last frame (not a check)")
    cut = [f"{r['meta']['case']} {r['meta']['slope']} deg" for r in rs if reached_floor_end(results, r)]
    if cut:
        print(f"ex3: fronts that reached the end of the floor (last-frame runout cut there): {', '.join(cut)}")
    ok = check_ex3_order(rows, 6, f"runout at t = {common:.2f} s")
    cases = sorted([(r["case"], r["meta"]["case"], r["meta"]["slope"], dump_of(results, r)) for r in rs],
                   key=lambda c: (c[1], c[2]))
    report_figures("ex3", figs.ex3_figures(talus, os.path.join(results, "ex3"), cases, rows))
    return ok and kept


def report_ex1(results, quick, talus):
    rs = sorted(load(results, "ex1"), key=lambda r: (ex1_group(r["meta"]), r["meta"]["theta"]))
    if not rs:
        return True
    ok = check_ex1_dt(rs)
    rs = [r for r in rs if "dtscale" not in r["meta"]]
    rows, cases = [], []
    for r in rs:
        s = r["series"]["rows"]
        if not s:
            continue
        theta, dil, dump = r["meta"]["theta"], ex1_group(r["meta"]), dump_of(results, r)
        cases.append((r["case"], theta, dil, dump, s))
        t_end, vx_end = s[-1][0], s[-1][1]
        change, spread = late_change([(t, v) for t, v, _ in s if t >= t_end - 5])
        # Acceleration over the last quarter of the run.
        q = [row for row in s if row[0] >= 0.75 * t_end]
        accel = (q[-1][1] - q[0][1]) / (q[-1][0] - q[0][0]) if len(q) > 1 and q[-1][0] > q[0][0] else 0.0
        vmax = talus.analyze_json("stop", dump, "--speed", "max", "--trim", "0")["speeds_m_s"][-1]
        if abs(vx_end) <= REST_FRACTION * steady_mean(21):
            state = "rest"
        elif not quick and change < 0.01:
            state = "steady"
        elif accel > 0.1:
            state = "accelerating"
        else:
            state = "moving"
        rows.append([theta, dil, t_end, vx_end, vmax, change, accel, state, spread])
        print(f"ex1 theta {theta} dilatancy {dil.replace('_ep', ', elastoplastic')}: mean vx {vx_end:.4g} m/s, max |v| {vmax:.3g} m/s at "
              f"t = {t_end:g} s, change over the last {min(5, t_end):.3g} s {change * 100:.2f} % "
              f"(range of the rows {spread * 100:.2f} %), "
              f"late acceleration {accel:.3g} m/s^2: {state}")
        want = expected_state(theta, quick)
        if want:
            passed, word = gate(f"ex1 state {theta}{check_suffix(dil)}", state in want)
            ok &= passed
            print(f"  expected {' or '.join(want)} at {theta} deg: {word}")
    folder = os.path.join(results, "ex1")
    write_csv(os.path.join(folder, "states.csv"),
              ["theta_deg", "dilatancy", "t_end_s", "mean_vx_m_s", "max_speed_m_s", "late_change",
               "late_accel_m_s2", "state", "late_range"], rows)
    made, stress, velocity = figs.ex1_figures(talus, folder, cases, 1.0 if quick else 5.0)
    tol = QUICK_SIGMA_TOLERANCE if quick else SIGMA_TOLERANCE
    for name, (theta, bins, nframes) in stress.items():
        if theta > 24:
            continue
        worst = sigma_deviation(theta, bins)
        good = worst is not None and worst < tol
        passed, word = gate(f"ex1 sigma {theta}{check_suffix(name)}", good)
        ok &= passed
        print(f"ex1 {name}: mean sigma_zz over {nframes} frames off rho0 g cos(theta) (h - z) by at most "
              f"{100 * (worst or 0):.2f} % between 2 dx and h - 3 dx (need < {100 * tol:g} %): {word}")
    # The steady flows' interior shear rate (full set: 30 s runs, mean
    # profile of the last 5 s) against Eq. 9 on an infinite slope.
    for name, (theta, bins, nframes) in ([] if quick else velocity.items()):
        if theta not in (21, 24):
            continue
        rate, want = interior_shear_rate(bins), steady_rate(theta)
        good = rate is not None and abs(rate / want - 1) < SHEAR_RATE_TOLERANCE
        passed, word = gate(f"ex1 shear rate {theta}{check_suffix(name)}", good)
        # The elastoplastic law is reported, not checked (talus's extension).
        if not law_suffix(name):
            ok &= passed
        print(f"ex1 {name}: interior dv_x/dz {rate if rate is None else round(rate, 3)} 1/s over {nframes} frames "
              f"(bins 2 dx from bed and surface), Eq. 9 {want:.3f} 1/s (need within "
              f"{100 * SHEAR_RATE_TOLERANCE:g} %{'' if not law_suffix(name) else ', reported only'}): {word}")
    report_figures("ex1", made)
    return ok


# The 21-deg steady mean at half the time step must be within 1 % (issue 17).
EX1_DT_TOLERANCE = 0.01


def check_ex1_dt(rs):
    """Prints and returns whether the Ex. 1 runs at half the time step (meta
    dtscale) keep the mean v_x of the last 5 s of the default step's run
    within EX1_DT_TOLERANCE."""
    ok = True
    base = {(r["meta"]["theta"], ex1_group(r["meta"])): r for r in rs if "dtscale" not in r["meta"]}
    for r in (r for r in rs if "dtscale" in r["meta"]):
        b = base.get((r["meta"]["theta"], ex1_group(r["meta"])))
        if b is None or not r["series"]["rows"] or not b["series"]["rows"]:
            print(f"ex1/{r['case']}: no run at the default step to compare with: FAILS")
            ok = False
            continue
        means = []
        for x in (b, r):
            rows = x["series"]["rows"]
            late = [v for t, v, _ in rows if t >= rows[-1][0] - 5]
            means.append(sum(late) / len(late))
        change = means[1] / means[0] - 1
        good = abs(change) < EX1_DT_TOLERANCE
        ok &= good
        print(f"ex1 theta {r['meta']['theta']}: mean v_x of the last 5 s {means[0]:.4f} m/s, at half the step "
              f"{means[1]:.4f} m/s ({100 * change:+.2f} %, need < {100 * EX1_DT_TOLERANCE:g} %): "
              f"{'ok' if good else 'FAILS'}")
    return ok


def steady_rate(theta):
    """Eq. 9's steady strain rate on an infinite slope, D* (tan theta -
    mu_s)/(mu_p - tan theta) (eps = 0.01 h^2 changes it by < 3e-6)."""
    t = math.tan(math.radians(theta))
    return EX1_LAW["dstar"] * (t - EX1_LAW["mu_s"]) / (EX1_LAW["mu_p"] - t)


def steady_mean(theta):
    """Mean velocity of the continuum steady profile on a no-slip base,
    |D| h / 2 for the 15 cm layer."""
    return steady_rate(theta) * figs.H_LAYER / 2


def interior_shear_rate(bins):
    """Least-squares slope of v_x(z) over the bins [(z, v_x)] at least 2 dx
    from the bed and from the surface, or None."""
    dx, h = figs.DX, figs.H_LAYER
    pts = [(z, v) for z, v in bins if 2 * dx <= z <= h - 2 * dx]
    if len(pts) < 3:
        return None
    mz, mv = sum(z for z, _ in pts) / len(pts), sum(v for _, v in pts) / len(pts)
    return sum((z - mz) * (v - mv) for z, v in pts) / sum((z - mz) ** 2 for z, _ in pts)


def late_change(rows):
    """(change, range) of mean v_x over the thermo rows [(t, v_x)] of the
    last 5 s, both relative to the mean: the change is the least-squares
    trend times the window (what "changes by less than 1 %" measures, with
    the row-to-row scatter of a steady flow averaged out), the range is
    max - min (that scatter included)."""
    if len(rows) < 2:
        return 0.0, 0.0
    ts, vs = [t for t, _ in rows], [v for _, v in rows]
    mt, mv = sum(ts) / len(ts), sum(vs) / len(vs)
    stt = sum((t - mt) ** 2 for t in ts)
    if mv == 0 or stt == 0:
        return 0.0, 0.0
    slope = sum((t - mt) * (v - mv) for t, v in rows) / stt
    return abs(slope) * (ts[-1] - ts[0]) / abs(mv), (max(vs) - min(vs)) / abs(mv)


def law_suffix(label):
    """'_ep' for the elastoplastic law ('elastoplastic' or a group or case
    name ending in '_ep'), '' for the paper's viscous law."""
    return "_ep" if label == "elastoplastic" or label.endswith("_ep") else ""


def check_suffix(label):
    """' elastoplastic' in the check names of the elastoplastic law (its
    checks are not the known-open ones of the paper's law)."""
    return " elastoplastic" if law_suffix(label) else ""


def expected_state(theta, quick):
    """The states the paper's statements allow at `theta` (issue 6)."""
    if theta <= 12:
        return ["rest"]
    if theta >= 33:
        return ["accelerating"]
    if quick:
        return ["moving", "accelerating"] if theta >= 18 else None
    return ["steady"] if 18 <= theta <= 27 else None


def sigma_deviation(theta, bins):
    """Largest |(-sigma_zz) - rho0 g cos(theta) (h - z)| / (rho0 g cos(theta) (h - z))
    over the z bins from 2 dx above the bed to 3 dx below the surface."""
    dx, h = figs.DX, figs.H_LAYER
    devs = [abs(-s - figs.hydrostatic(theta, z)) / figs.hydrostatic(theta, z)
            for z, s in bins if 2 * dx <= z <= h - 3 * dx]
    return max(devs) if devs else None


def copy_figures(results, studies, dest):
    os.makedirs(dest, exist_ok=True)
    for s in studies:
        folder = os.path.join(results, s)
        for f in sorted(os.listdir(folder)):
            if f.endswith(".png"):
                shutil.copyfile(os.path.join(folder, f), os.path.join(dest, f"{s}_{f}"))
    print(f"reproduce-paper: PNG figures copied to {dest}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--talus", required=True)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--fine", action="store_true")
    ap.add_argument("--only", choices=["ex1", "ex2", "ex3", "param"])
    ap.add_argument("--nt", type=int, default=0)
    ap.add_argument("--jobs", type=int, default=1,
                    help="cases run at the same time (each with --nt threads; default: the cores divided among them)")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--cases", metavar="REGEX", default=None,
                    help="run only the cases whose study/name matches REGEX (the reports cover every finished case)")
    ap.add_argument("--results", default=None)
    ap.add_argument("--copy-figures", metavar="DIR", default=None,
                    help="copy every PNG figure to DIR/<study>_<name>.png (docs/figures/paper-quick)")
    a = ap.parse_args()
    a.talus = os.path.abspath(a.talus)  # the cases run in their own folders
    results = a.results or os.path.join(ROOT, "results", "paper" + ("-quick" if a.quick else ""))
    studies = {"ex1": ex1_cases(a.quick), "ex2": ex2_cases(a.quick),
               "param": param_cases(a.quick, a.fine), "ex3": ex3_cases(a.quick)}
    cases = [c for s, cs in studies.items() if a.only in (None, s) for c in cs
             if a.cases is None or re.search(a.cases, f"{c.study}/{c.name}")]
    todo = [c for c in cases if not c.done(results)]
    if a.list:
        for c in cases:
            print(f"{c.study}/{c.name}: {'done' if c.done(results) else 'to run'}")
        return 0
    if not a.quick and todo:
        whole = "" if a.only or a.cases else "; the full set takes hours on 2 cores (use --quick for the reduced set)"
        print(f"reproduce-paper: {len(todo)} of {len(cases)} cases to run{whole}. Results in {results}")
    run_all(todo, a.talus, results, a.nt, a.jobs)
    ok = True
    for s in studies:
        if a.only in (None, s):
            os.makedirs(os.path.join(results, s), exist_ok=True)
    talus = figs.Talus(a.talus)
    if a.only in (None, "ex1"):
        ok &= report_ex1(results, a.quick, talus)
    if a.only in (None, "ex2"):
        ok &= report_ex2(results, a.quick, talus)
    if a.only in (None, "param"):
        ok &= report_param(results, talus)
    if a.only in (None, "ex3"):
        ok &= report_ex3(results, talus)
    if a.copy_figures:
        copy_figures(results, [s for s in studies if a.only in (None, s)], a.copy_figures)
    print(f"reproduce-paper: results in {results}; checks {'passed' if ok else 'FAILED'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
