#!/usr/bin/env python3
"""Runs bench_peers at a small count with --ompl-log and checks that every log it writes has
the structure OMPL's ompl_benchmark_statistics.py reads (the text format of
ompl::tools::Benchmark::saveResultsToFile): the header lines in order, one section per
competitor, "N runs" matching the rows that follow and the runs asked for, every row with one
value per declared property, values of the declared types, and each section's solved count
equal to the one bench_peers printed in its table. That run is --one-process; then it runs
again in its default mode (each competitor in processes of its own, in rounds) and checks
that every competitor planned every seed to the same result: solved, unsafe, path length,
segments and tree size run by run (the planners are seeded, so where a run is planned must
not change what it finds). Standard library only.

    check_ompl_log.py --bench build/bench_peers --out build/peers_log_test
"""
import argparse
import os
import re
import subprocess
import sys

TYPES = {"REAL", "INTEGER", "BOOLEAN", "ENUM", "STRING"}
RUNS, PAIRS = 3, 2
RANGES = ["1"]
PARTS = ["example1", "random_default"]
FAMILIES = ["ompl", "ompl_safe", "ccplan_rrtconnect", "ccplan_irrt", "ccplan_planner"]


class LogError(Exception):
    pass


class Reader:
    def __init__(self, path):
        with open(path) as f:
            self.lines = f.read().split("\n")
        if self.lines and self.lines[-1] == "":
            self.lines.pop()
        self.i = 0
        self.path = path

    def peek(self):
        return self.lines[self.i] if self.i < len(self.lines) else None

    def next(self, what):
        line = self.peek()
        if line is None:
            raise LogError("%s: end of file, expected %s" % (self.path, what))
        self.i += 1
        return line

    def expect(self, pattern, what):
        line = self.next(what)
        m = re.fullmatch(pattern, line)
        if not m:
            raise LogError("%s line %d: expected %s, got %r" % (self.path, self.i, what, line))
        return m

    def block(self, what):
        self.expect(r"<<<\|", what + " start")
        text = []
        while not self.peek().startswith("|>>>"):
            text.append(self.next(what))
        self.next(what + " end")
        return "\n".join(text)


def check_value(value, ptype, enum_size, where):
    if value == "":
        return  # a property a run does not have (solution length of a failed run)
    try:
        if ptype == "REAL":
            float(value)
        elif ptype == "INTEGER":
            int(value)
        elif ptype == "BOOLEAN":
            if value not in ("0", "1"):
                raise ValueError
        elif ptype == "ENUM":
            if not 0 <= int(value) < enum_size:
                raise ValueError
    except ValueError:
        raise LogError("%s: %r is not a valid %s" % (where, value, ptype))


def parse(path):
    """The experiment as {planner: {"common": {...}, "properties": [...], "runs": [dict]}}."""
    r = Reader(path)
    if r.peek() and re.fullmatch(r"\S+ version( .*)?", r.peek()):
        r.next("version")
    r.expect(r"Experiment \S+", "experiment name")
    m = re.fullmatch(r"(\d+) experiment properties", r.peek() or "")
    if m:
        r.next("experiment properties")
        for _ in range(int(m.group(1))):
            r.expect(r"\S+ [A-Z]+ = .*", "experiment property")
    r.expect(r"Running on \S+", "host")
    r.expect(r"Starting at .+", "date")
    r.block("setup")
    if r.peek() and r.peek().startswith("<<<|"):
        r.block("cpu info")
    r.expect(r"\d+ is the random seed", "seed")
    r.expect(r"[-+.e\d]+ seconds per run", "time limit")
    r.expect(r"[-+.e\d]+ MB per run", "memory limit")
    runs_per_planner = int(r.expect(r"(\d+) runs per planner", "runs per planner").group(1))
    r.expect(r"[-+.e\d]+ seconds spent to collect the data", "total time")
    enums = {}
    n_enums = int(r.expect(r"(\d+) enum types?", "enum count").group(1))
    for _ in range(n_enums):
        fields = r.next("enum").split("|")
        enums[fields[0]] = len(fields) - 1
    n_planners = int(r.expect(r"(\d+) planners", "planner count").group(1))
    planners = {}
    for _ in range(n_planners):
        name = r.next("planner name")
        if name in planners:
            raise LogError("%s: planner %s twice" % (path, name))
        n_common = int(r.expect(r"(\d+) common properties", "common count").group(1))
        common = {}
        for _ in range(n_common):
            m = r.expect(r"(.+ [A-Z]+) = (.*)", "common property")
            common[m.group(1)] = m.group(2)
        n_props = int(r.expect(r"(\d+) properties for each run", "property count").group(1))
        props = []
        for _ in range(n_props):
            line = r.next("property")
            ptype = line.split()[-1]
            if ptype not in TYPES or len(line.split()) < 2:
                raise LogError("%s: property %r has no type of %s" % (path, line, sorted(TYPES)))
            props.append((" ".join(line.split()[:-1]), ptype))
        n_runs = int(r.expect(r"(\d+) runs", "run count").group(1))
        rows = []
        for j in range(n_runs):
            line = r.next("run")
            if not line.endswith("; "):
                raise LogError("%s: run %d of %s does not end with '; '" % (path, j, name))
            values = line.split("; ")[:-1]
            if len(values) != n_props:
                raise LogError("%s: run %d of %s has %d values for %d properties" % (path, j, name, len(values), n_props))
            row = {}
            for (pname, ptype), v in zip(props, values):
                check_value(v, ptype, enums.get(pname, 0), "%s: %s run %d %s" % (path, name, j, pname))
                row[pname] = v
            rows.append(row)
        r.expect(r"\.", "end of planner section")
        if n_runs != runs_per_planner:
            raise LogError("%s: %s has %d runs, the header says %d per planner" % (path, name, n_runs, runs_per_planner))
        planners[name] = {"common": common, "properties": dict(props), "runs": rows}
    if r.peek() is not None:
        raise LogError("%s: text after the last planner: %r" % (path, r.peek()))
    return planners


def run_bench(bench, prefix, extra):
    """Runs bench_peers writing logs with this prefix; its standard output."""
    for part in PARTS:
        if os.path.exists(prefix + part + ".log"):
            os.remove(prefix + part + ".log")
    cmd = [bench, "--runs", str(RUNS), "--pairs", str(PAIRS), "--ranges", ",".join(RANGES), "--time-limit", "0.2",
           "--parts", ",".join(PARTS), "--families", ",".join(FAMILIES), "--ompl-log", prefix] + extra
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
    if p.returncode != 0:
        print(p.stdout)
        raise LogError("%s exited with %d" % (" ".join(cmd), p.returncode))
    return p.stdout


# What a seeded run finds, whichever process planned it.
OUTCOME = ("seed", "solved", "unsafe", "solution length", "solution segments", "graph states")


def check_isolated(bench, prefix, planners_by_part):
    """The default, isolated mode plans every seed to the same outcome as one process does."""
    run_bench(bench, prefix, ["--rounds", "2"])
    for part in PARTS:
        isolated = parse(prefix + part + ".log")
        one = planners_by_part[part]
        if set(isolated) != set(one):
            raise LogError("%s isolated: planners %s, expected %s" % (part, sorted(isolated), sorted(one)))
        for name in one:
            a = [tuple(x.get(k, "") for k in OUTCOME) for x in one[name]["runs"]]
            b = [tuple(x.get(k, "") for k in OUTCOME) for x in isolated[name]["runs"]]
            if a != b:
                raise LogError("%s %s: one process planned %s, isolated %s (fields %s)" % (part, name, a, b, OUTCOME))
        print("%s: the isolated processes planned every run as one process did" % part)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bench", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    prefix = os.path.join(a.out, "peers_")
    stdout = run_bench(a.bench, prefix, ["--one-process"])
    planners_by_part = {}
    # The table's rows: "| label | range | median | ratio | CPU median | solved/runs | unsafe | length |".
    tables = {}
    for block in stdout.split("## ")[1:]:
        tables[block.split()[0]] = block
    expected_names = set()
    for f in FAMILIES:
        if f in ("ccplan_irrt", "ccplan_planner"):
            expected_names.add(f)
        else:
            expected_names.update("%s_range_%s" % (f, r) for r in ["default"] + RANGES)
    for part in PARTS:
        planners = parse(prefix + part + ".log")
        planners_by_part[part] = planners
        if set(planners) != expected_names:
            raise LogError("%s: planners %s, expected %s" % (part, sorted(planners), sorted(expected_names)))
        runs = RUNS if part.startswith("example") else PAIRS
        for name, sec in planners.items():
            if len(sec["runs"]) != runs:
                raise LogError("%s %s: %d runs, asked for %d" % (part, name, len(sec["runs"]), runs))
            for prop in ("time", "cpu time", "solved", "status", "unsafe", "seed"):
                if prop not in sec["properties"]:
                    raise LogError("%s %s: no property %r" % (part, name, prop))
            if [int(x["seed"]) for x in sec["runs"]] != list(range(runs)):
                raise LogError("%s %s: seeds %s" % (part, name, [x["seed"] for x in sec["runs"]]))
        # The irrt row of the printed table against the log.
        m = re.search(r"\| ccplan plan\(\), irrt defaults[^|]*\| [^|]*\| [^|]*\| [^|]*\| [^|]*\| (\d+)/(\d+) \| (\d+) \|",
                      tables.get(part, ""))
        if not m:
            raise LogError("%s: no ccplan irrt row in the printed table" % part)
        solved = sum(x["solved"] == "1" for x in planners["ccplan_irrt"]["runs"])
        unsafe = sum(x["unsafe"] == "1" for x in planners["ccplan_irrt"]["runs"])
        if (solved, runs, unsafe) != (int(m.group(1)), int(m.group(2)), int(m.group(3))):
            raise LogError("%s: log says %d/%d solved, %d unsafe; table says %s" % (part, solved, runs, unsafe,
                                                                                     m.group(0)))
        print("%s: %d planners x %d runs, structure ok" % (part, len(planners), runs))
    check_isolated(a.bench, os.path.join(a.out, "peers_isolated_"), planners_by_part)
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except LogError as e:
        print("check_ompl_log: " + str(e))
        sys.exit(1)
