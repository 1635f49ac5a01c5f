"""Reads a report's trials.csv (one row per trial, RFC 4180) with the standard library, pools each
condition's test trials with the catch trials, and fits it with ballistic as the report does (the
model of highest likelihood): the threshold at d' = 0.25 per condition. pandas reads the same file: pandas.read_csv(path).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/analyse_trials.py REPORT_DIR/trials.csv
"""
import csv
import sys
from collections import defaultdict

import ballistic


def main(path):
    counts = defaultdict(lambda: defaultdict(lambda: [0, 0]))  # condition -> level -> [positive, n]
    catch = [0, 0]
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["put_back"] == "1":
                continue
            positive = row["positive"] == "1"
            if row["kind"] == "catch":
                catch[0] += positive
                catch[1] += 1
            elif row["kind"] == "test":
                cell = counts[row["condition"]][float(row["level"])]
                cell[0] += positive
                cell[1] += 1
    for condition, by_level in sorted(counts.items()):
        levels = [0.0] + sorted(by_level)
        k = [catch[0]] + [by_level[x][0] for x in levels[1:]]
        n = [catch[1]] + [by_level[x][1] for x in levels[1:]]
        # As the report does: the model of highest likelihood among those that reach d' = 0.25.
        best = None
        for family in ("sdt", "sdt-linear", "weibull"):
            try:
                fit = ballistic.fit(levels, k, n, task="yesno", family=family)
                threshold = fit.threshold(dprime=0.25)
            except (ValueError, ArithmeticError):
                continue
            if fit.converged and (best is None or fit.loglik > best[0].loglik):
                best = (fit, family, threshold)
        print(f"{condition}: {sum(n) - catch[1]} trials ({best[1]}), threshold at d' = 0.25: {best[2]:.3f}")


if __name__ == "__main__":
    main(sys.argv[1])
