#!/usr/bin/env python3
"""Checks the FMU with fmpy 0.3.32: validation, a default simulation and a scripted run with inputs.

1. ``validate_fmu`` must report no problems (they are printed, exit status 1 otherwise).
2. ``simulate_fmu(fmu)`` with default arguments must run (DefaultExperiment: 0..10 s, 0.01 s).
3. A short run with ``debug_logging=True`` exercises the FMU's logger through fmpy's callback.
4. The shared library exports every function of ``FMI2_CS_FUNCTIONS`` (fmi-sys/src/lib.rs), and
   FMU state get/set and (de)serialization through fmpy's ``FMU2Slave`` replay bit for bit.
5. The scripted run: steering_angle = 0.05 sin(2 pi 0.5 t) rad, throttle = 0.3,
   start value initial_speed = 10 m/s, communication step 0.01 s, stop time 5 s. It writes
   ``--output`` (time and every output, in model-description order) and ``--inputs-out``
   (``time,steering_angle,throttle``), all floats as Python ``repr`` (round-trip exact).

Input convention of fmpy 0.3.32 for Co-Simulation (``fmpy.simulation.simulateCS`` and
``Input.apply``/``Input.interpolate``), which a replay through ``agv fmu simulate`` must follow:

* communication points are ``t_k = start_time + k * output_interval`` (computed by
  multiplication, not accumulated); each step is ``fmi2DoStep(t_k, t_{k+1} - t_k)``;
* before every ``fmi2DoStep(t_k, .)`` (and once in Initialization Mode, at ``start_time``) every
  continuous Real input is set to the input table sampled at ``t_k``: linear interpolation between
  the two neighbouring rows, the first value before the first row, the last value after the last
  row (hold); at a repeated time (a discontinuity) the value after the jump is used;
* inputs are not changed within a step (this FMU has canInterpolateInputs="false"), i.e. a
  zero-order hold of the sampled value over ``[t_k, t_{k+1})``.

Here the input rows lie exactly on the communication grid (``t_i = i * 0.01``), so the sample at
``t_k`` is the row value itself, bit for bit; a replay that applies row k before step k, or that
interpolates linearly at its own communication points, reproduces the same inputs.
"""

import argparse
import json
import ctypes
import csv
import math
import os
import re
import shutil
import sys

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

STOP_TIME = 5.0
STEP = 0.01
STEER_AMPLITUDE = 0.05  # rad
STEER_FREQUENCY = 0.5  # Hz
THROTTLE = 0.3
INITIAL_SPEED = 10.0  # m/s


def fail(msg):
    print(f"fmpy-check: FAILED: {msg}", file=sys.stderr)
    sys.exit(1)


def check_finite(result, what):
    for name in result.dtype.names:
        column = np.asarray(result[name], dtype=float)
        if not np.all(np.isfinite(column)):
            fail(f"{what}: non-finite values in {name}")


def check_exports(root, unzipdir, md):
    """Every function the Co-Simulation FMU must export is resolvable in the shared library."""
    src = open(os.path.join(root, "fmi-sys", "src", "lib.rs")).read()
    block = src[src.index("pub const FMI2_CS_FUNCTIONS"):]
    names = re.findall(r'"(fmi2\w+)"', block[:block.index("];")])
    if len(names) != 34:
        fail(f"expected 34 names in FMI2_CS_FUNCTIONS, found {len(names)}")
    lib = ctypes.CDLL(os.path.join(unzipdir, "binaries", "linux64", md.coSimulation.modelIdentifier + ".so"))
    missing = [n for n in names if not hasattr(lib, n)]
    if missing:
        fail(f"the shared library does not export {missing}")
    print(f"exports: all {len(names)} FMI 2.0 Co-Simulation functions resolvable")


def check_fmu_state(unzipdir, md):
    """Save at t1, run to t2, restore, run again: identical; the same from serialized bytes
    restored into a second instance."""
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]

    def slave(name):
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        fmu.instantiate()
        return fmu

    def run(fmu, k0, n):
        rows = []
        for k in range(k0, k0 + n):
            t = k * STEP
            fmu.setReal([vrs["steering_angle"], vrs["throttle"]],
                        [STEER_AMPLITUDE * math.sin(2.0 * math.pi * STEER_FREQUENCY * t), THROTTLE])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=STEP)
            rows.append(fmu.getReal(outputs))
        return rows

    a = slave("a")
    a.setupExperiment(startTime=0.0)
    a.setReal([vrs["initial_speed"]], [INITIAL_SPEED])
    a.enterInitializationMode()
    a.exitInitializationMode()
    run(a, 0, 100)
    state = a.getFMUstate()
    first = run(a, 100, 100)
    a.setFMUstate(state)
    if run(a, 100, 100) != first:
        fail("fmpy: restoring the FMU state did not replay the run bit for bit")
    blob = a.serializeFMUstate(state)
    a.freeFMUstate(state)
    b = slave("b")
    restored = b.deSerializeFMUstate(blob)
    b.setFMUstate(restored)
    b.freeFMUstate(restored)
    if run(b, 100, 100) != first:
        fail("fmpy: the serialized FMU state did not replay the run bit for bit in a new instance")
    for fmu in (a, b):
        fmu.terminate()
        fmu.freeInstance()
    print(f"FMU state via fmpy: restore and serialize ({len(blob)} bytes) replay bit for bit")


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", default=os.path.join(root, "target", "fmu", "agv_plant.fmu"))
    parser.add_argument("--output", default=os.path.join(root, "results", "fmpy", "outputs.csv"))
    parser.add_argument("--inputs-out", default=os.path.join(root, "results", "fmpy", "inputs.csv"))
    parser.add_argument("--spec-out", default=os.path.join(root, "results", "fmpy", "run.json"),
                        help="JSON with the scripted run's start/stop time, step and start values, "
                             "so that another importer can replay it")
    args = parser.parse_args()

    problems = validate_fmu(args.fmu)
    if problems:
        for p in problems:
            print(f"validate_fmu: {p}", file=sys.stderr)
        fail(f"validate_fmu reported {len(problems)} problem(s)")
    print("validate_fmu: no problems")

    md = read_model_description(args.fmu)
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]

    default = simulate_fmu(args.fmu)
    check_finite(default, "default simulation")
    print(f"simulate_fmu (defaults): {len(default)} rows, t = {default['time'][0]} .. {default['time'][-1]}")
    if not math.isclose(float(default["time"][-1]), float(md.defaultExperiment.stopTime)):
        fail("default simulation did not reach the DefaultExperiment stop time")

    logged = simulate_fmu(args.fmu, stop_time=0.03, debug_logging=True)
    check_finite(logged, "simulation with debug logging")
    print("simulate_fmu (debug_logging=True): ran")

    unzipdir = extract(args.fmu)
    try:
        check_exports(root, unzipdir, md)
        check_fmu_state(unzipdir, md)
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)

    times = [i * STEP for i in range(int(round(STOP_TIME / STEP)) + 1)]
    steering = [STEER_AMPLITUDE * math.sin(2.0 * math.pi * STEER_FREQUENCY * t) for t in times]
    throttle = [THROTTLE] * len(times)
    # brake and drive_torque stay at their start value 0; they are given to fmpy only so that it
    # does not warn about missing inputs, and are left out of the inputs CSV.
    zeros = [0.0] * len(times)
    signals = np.array(list(zip(times, steering, throttle, zeros, zeros)),
                       dtype=[("time", np.float64), ("steering_angle", np.float64), ("throttle", np.float64),
                              ("brake", np.float64), ("drive_torque", np.float64)])
    result = simulate_fmu(args.fmu, start_time=0.0, stop_time=STOP_TIME, output_interval=STEP,
                          start_values={"initial_speed": INITIAL_SPEED}, input=signals, output=outputs)
    check_finite(result, "scripted run")
    if len(result) != len(times) or any(float(a) != b for a, b in zip(result["time"], times)):
        fail("scripted run: the recorded times are not the communication grid i * 0.01")

    for path in (args.output, args.inputs_out, args.spec_out):
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(args.inputs_out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", "steering_angle", "throttle"])
        for t, s, th in zip(times, steering, throttle):
            w.writerow([repr(t), repr(s), repr(th)])
    with open(args.output, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time"] + outputs)
        for row in result:
            w.writerow([repr(float(row["time"]))] + [repr(row[n].item()) for n in outputs])
    with open(args.spec_out, "w") as f:
        json.dump({"start_time": 0.0, "stop_time": STOP_TIME, "step": STEP,
                   "start_values": {"initial_speed": INITIAL_SPEED}}, f, indent=2)
    print(f"scripted run: {len(result)} rows; outputs -> {args.output}; inputs -> {args.inputs_out}")
    print(f"  final x = {float(result['x'][-1])!r} m, y = {float(result['y'][-1])!r} m, "
          f"U = {float(result['U'][-1])!r} m/s")
    print("fmpy-check: OK")


if __name__ == "__main__":
    main()
