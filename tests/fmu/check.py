"""Validates a railsim FMU with fmpy, simulates it, and compares every output channel
with the CSV of `railsim run` on the same scenario, bit for bit (f64). Also checks that a
communication step off the dt grid is rejected and that FMU states (in memory and
serialised) continue bit-identically.

usage: python3 check.py NAME.fmu native.csv [STOP_TIME]

STOP_TIME (default: the FMU's default experiment) shortens the FMU run; the CSV rows up
to it are compared.
"""
import csv
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu, extract
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu


def main(fmu, native_csv, stop=None):
    problems = validate_fmu(fmu)
    if problems:
        print("fmpy validation FAILED:")
        for p in problems:
            print("  ", p)
        return 1
    md = read_model_description(fmu)
    ex = md.defaultExperiment
    step = float(ex.stepSize)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    print(f"fmpy validation: ok ({len(md.modelVariables)} variables, {len(outputs)} outputs, "
          f"step {step} s, stop {ex.stopTime} s)")

    stop = float(stop) if stop is not None else float(ex.stopTime)
    res = simulate_fmu(fmu, stop_time=stop, output_interval=step, output=outputs)
    with open(native_csv) as f:
        r = csv.reader(f)
        header = next(r)
        native = np.array([[float(x) for x in row] for row in r])
    native = native[native[:, 0] <= stop]
    if header != outputs:
        print("channel names differ between the FMU and the CSV")
        return 1
    # FMU rows: t = 0, step, 2 step, ...; CSV rows: after every `output_every` steps.
    t_fmu = {v.tobytes(): i for i, v in enumerate(res["t"])}
    rows = [t_fmu.get(t.tobytes()) for t in native[:, 0]]
    if any(i is None for i in rows):
        missing = sum(i is None for i in rows)
        print(f"{missing} CSV rows have no FMU row with the same t")
        return 1
    worst = 0
    for k, name in enumerate(outputs):
        a = np.asarray(res[name], dtype=np.float64)[rows]
        b = native[:, k]
        diff = np.count_nonzero(a.view(np.uint64) != b.view(np.uint64))
        if diff:
            print(f"  {name}: {diff} values differ, max |d| = {np.max(np.abs(a - b)):.3e}")
            worst = max(worst, diff)
    if worst:
        print("MISMATCH between the FMU and railsim run")
        return 1
    print(f"fmpy simulate_fmu: {len(rows)} rows x {len(outputs)} channels bit-identical to railsim run")

    # The FMI boundary itself: off-grid steps, FMU states.
    vr = {v.name: v.valueReference for v in md.modelVariables}
    dt = next(float(v.start) for v in md.modelVariables if v.name == "dt")
    unzip = extract(fmu)
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="check")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.setReal([vr["speed"]], [20.0])
    try:
        s.doStep(0.0, 1.5 * dt)
        print("FAIL: a communication step of 1.5 dt was accepted")
        return 1
    except Exception:
        pass
    out = [vr[n] for n in outputs]
    t = 0.0
    for _ in range(10):
        s.doStep(t, 5 * dt)
        t += 5 * dt
    state = s.getFMUstate()
    ser = s.serializeFMUstate(state)
    after = []
    for _ in range(10):
        s.doStep(t + len(after) * 5 * dt, 5 * dt)
        after.append(s.getReal(out))
    for how, st in (("in memory", state), ("serialised", s.deSerializeFMUstate(ser))):
        s.setFMUstate(st)
        again = []
        for _ in range(10):
            s.doStep(t + len(again) * 5 * dt, 5 * dt)
            again.append(s.getReal(out))
        if np.asarray(again).tobytes() != np.asarray(after).tobytes():
            print(f"FAIL: FMU state ({how}) does not continue bit-identically")
            return 1
    s.terminate()
    s.freeInstance()
    print("fmi2 boundary: off-grid step rejected; get/set and (de)serialised FMU states bit-identical")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
