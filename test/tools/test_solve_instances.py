#!/usr/bin/env python3
"""End-to-end check of cbmpc_solve_instances: solve the first instances of each benchmark level
through the C API and let the benchmark's own scorer judge them.

Usage: test_solve_instances.py PATH/TO/cbmpc_solve_instances PATH/TO/shared/bench
Asserts for every level: every row present and feasible (violation <= 1e-6, success true),
and all but at most 2 of the 40 within 1e-3 of the best known cost per level (the problem
is non-convex; a few instances have other local optima). At n20 at most 4 of the 40 may need
more than one SLSQP run: the face predictor settles the rest in one (7 of these 40 needed
more before it, 2 with it).
"""
import json
import pathlib
import subprocess
import sys
import tempfile

LIMIT = 40
MAX_MULTI_RUN_N20 = 4


def main():
    tool, bench = sys.argv[1], pathlib.Path(sys.argv[2])
    if not (bench / "score.py").is_file():
        print(f"benchmark folder {bench} has no score.py")
        return 1
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for level in ("n0", "n5", "n20"):
            instances = bench / "instances" / f"{level}.json"
            results = pathlib.Path(tmp) / f"{level}.json"
            summary = pathlib.Path(tmp) / f"{level}_summary.json"
            # Timing is the benchmark's business, not this test's: a generous budget keeps a
            # loaded or sanitized build from turning solves into braking fallbacks.
            run = subprocess.run([tool, str(instances), str(results), "--limit", str(LIMIT),
                                  "--set", "max_solve_time=2.0"],
                                 capture_output=True, text=True)
            print(run.stdout.strip())
            if run.returncode != 0:
                failures.append(f"{level}: tool exited {run.returncode}: {run.stderr}")
                continue
            score = subprocess.run(
                [sys.executable, str(bench / "score.py"), "--instances", str(instances),
                 "--results", str(results), "--best", str(bench / "best_costs.json"),
                 "--level", level, "--limit", str(LIMIT), "--json", str(summary)],
                capture_output=True, text=True)
            print(score.stdout.strip())
            if score.returncode != 0:
                failures.append(f"{level}: score.py exited {score.returncode}: {score.stderr}")
                continue
            text = score.stdout
            ok_line = next(line for line in text.splitlines() if line.startswith("ok:"))
            ok = int(ok_line.split()[1].split("/")[0])
            gap_line = next(line for line in text.splitlines() if line.startswith("gap >"))
            off_best = int(gap_line.split(":")[1].split("/")[0])
            viol_line = next(line for line in text.splitlines() if line.startswith("max violation"))
            violation = float(viol_line.split(":")[1].split()[0])
            if ok != LIMIT:
                failures.append(f"{level}: {ok}/{LIMIT} feasible with success")
            if off_best > 2:
                failures.append(f"{level}: {off_best} instances more than 1e-3 above best")
            if not violation <= 1e-6:
                failures.append(f"{level}: max violation {violation}")
            json.loads(summary.read_text())  # the scorer's machine-readable summary parses
            if level == "n20":
                rows = json.loads(results.read_text())["results"]
                multi = sum(1 for row in rows if row["inner_solves"] > 1)
                print(f"n20: {multi} of {len(rows)} instances needed more than one SLSQP run")
                if multi > MAX_MULTI_RUN_N20:
                    failures.append(f"n20: {multi} instances needed more than one SLSQP run "
                                    f"(at most {MAX_MULTI_RUN_N20})")
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
