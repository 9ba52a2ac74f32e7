"""docs/results.md from benchmarks/results/: every measurement, with the machine and date it was taken on, so
that the figures in the documentation are those of the files and cannot drift from them.

    python -m benchmarks.report            # writes docs/results.md
    python -m benchmarks.report --check    # exit 1 when docs/results.md is not what this writes

A benchmark whose module renders its JSON (`table(result) -> str`) is rendered from the JSON; the others from
the table it printed (its `.txt`). A results file no section names gets a section of its own at the end: a new
benchmark is listed without a change here (give it a title and its command in SECTIONS).
"""

from __future__ import annotations

import argparse
import importlib
import json
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
DOC = ROOT / "docs" / "results.md"


@dataclass(frozen=True)
class Section:
    stem: str  # benchmarks/results/STEM.json and/or STEM.txt
    title: str
    what: str
    command: str
    module: str | None = None  # a benchmarks module whose table(result) renders the JSON


SECTIONS = [
    Section("latest", "The control step, against pink, mink and DAQP",
            "µs per control step, median / p99, of whole-body IK through each engine on the same model, targets "
            "and steps (sotshell and DAQP strict priorities, pink and mink weighted tasks)",
            "python -m benchmarks --json benchmarks/results/latest.json"),
    Section("bench_control", "One control iteration through the graph",
            "Talos {feet, CoM, hand, posture}: the stack's control pulled through the signal graph",
            "python benchmarks/bench_control.py --json benchmarks/results/bench_control.json"),
    Section("bench_floor", "The compiled stack, its general path and the floor",
            "sotshell's step (the stack compiled) against the same script on the stack's general path, the same "
            "control as one flat program (no entity, no signal; the same Pinocchio calls and solver) and the peers, "
            "in turns: what the compiled stack saves and what a compiled plan could at best reach",
            "python benchmarks/bench_floor.py --json benchmarks/results/bench_floor.json", "bench_floor"),
    Section("bench_solver", "The hierarchical solver alone",
            "the strict-priority solve of eq. 8-9 on the Talos stack, by path, against a naive implementation",
            "python benchmarks/bench_solver.py --json benchmarks/results/bench_solver.json"),
    Section("bench_graph", "Signals, parsing and start-up",
            "a recomputed signal and a cached read, parsing speed, `--check` and the prompt's start",
            "python benchmarks/bench_graph.py --json benchmarks/results/bench_graph.json"),
    Section("bench_tick", "The MuJoCo tick, real-time mode, memory",
            "`demos/reach.sot` in fast mode (Talos, G1), 60 s paced to the clock, peak memory",
            "python benchmarks/bench_tick.py --json benchmarks/results/bench_tick.json"),
    Section("bench_walk", "Walking",
            "`demos/walk.sot`, 10 steps: real-time factor, distance, foot slip, ZMP and CoM errors",
            "python benchmarks/bench_walk.py --json benchmarks/results/bench_walk.json"),
    Section("bench_force", "Force control (paper IV)",
            "the force graph's tick (WSOT weighted by A(q)), `demos/force.sot`'s real-time factor, and how "
            "closely the wrist follows f/B",
            "python benchmarks/bench_force.py --json benchmarks/results/bench_force.json", "bench_force"),
    Section("bench_web", "The `--web` view's cost",
            "`demos/walk.sot` with and without the page served, a client, a headless Chromium",
            "python benchmarks/bench_web.py --json benchmarks/results/bench_web.json", "bench_web"),
    Section("bench_corba", "The CORBA server",
            "round trips with the MuJoCo loop running in real time; eight clients at once",
            "python benchmarks/bench_corba.py --json benchmarks/results/bench_corba.json", "bench_corba"),
    Section("serve_cycles", "Serve/stop cycles",
            "`sotshell SCRIPT --serve` stopped by SIGTERM, with and without a connected client: exit status and "
            "summary of each",
            "python -m benchmarks.serve_cycles --cycles 200 --json benchmarks/results/serve_cycles.json",
            "serve_cycles"),
    Section("sweep", "Sweeps on Dask",
            "`sotshell sweep` throughput on 1 and 2 workers, the overhead per run",
            "python benchmarks/bench_sweep.py --json benchmarks/results/sweep.json", "bench_sweep"),
    Section("push-map", "Push recovery, Talos and G1",
            "0.2 s on the chest mid-walk, 8 directions: the smallest force that made the robot fall",
            "sotshell sweep demos/walk-push.sot --param robot=talos,g1 --param force=15,30,60,120 "
            "--param angle=0:315:45 --param stabilizer=start,stop -o benchmarks/results/push-map.json"),
    Section("push-map-g1-no-step-adjustment", "Push recovery over a gait cycle, G1 without step adjustment",
            "as push-map-g1-cycle, 30 N, the step adjustment off",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=30 --param stepadjustment=off --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-no-step-adjustment.json"),
    Section("push-map-g1-no-stabilizer", "Push recovery over a gait cycle, G1 with the stabilizer stopped",
            "as push-map-g1-cycle, 30 N, the stabilizer stopped (no foot compliance, no landing tilt)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=30 --param stabilizer=stop --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-no-stabilizer.json"),
    Section("push-map-talos-cycle", "Push recovery over a gait cycle, Talos",
            "0.2 s on the chest at 8 instants of one gait cycle (every 250 ms) x 8 directions, 60 and 90 N, the walk "
            "going on to its end (docs/push-map.md)",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=60 --param aftertick=2100 --workers 1 (and force=90), the two files' rows together"),
    Section("push-map-g1-cycle", "Push recovery over a gait cycle, G1",
            "as above, G1 at 30 N",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=30 --param aftertick=2100 --workers 2 -o benchmarks/results/push-map-g1-cycle.json"),
    Section("push-map-talos-25ms", "Push recovery every 25 ms over a gait cycle, Talos",
            "60 N x 0.2 s on the chest at every 25 ms of one gait cycle (pushticks 720-1115) x 8 directions, the "
            "walk going on to its end, with the stabilizer's landing tilt",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1115:5 --param angle=0:315:45 "
            "--param force=60 --param aftertick=2100 --workers 2 -o benchmarks/results/push-map-talos-25ms.json"),
    Section("push-map-talos-90n", "Push recovery over a gait cycle, Talos at 90 N",
            "as push-map-talos-cycle, 90 N, with the landing tilt and the landing descent",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=90 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-90n.json"),
    Section("push-map-talos-0.1s", "Push recovery every 25 ms over a gait cycle, Talos, 0.1 s pushes",
            "120 N x 0.1 s (the impulse of 60 N x 0.2 s) on the chest at every 25 ms of one gait cycle x 8 "
            "directions, with the landing tilt",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1115:5 --param angle=0:315:45 "
            "--param force=120 --param duration=0.1 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-0.1s.json"),
    Section("push-map-talos-0.4s", "Push recovery over a gait cycle, Talos, 0.4 s pushes",
            "as push-map-talos-cycle, 30 N x 0.4 s (the same impulse), with the landing tilt",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=30 --param duration=0.4 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-0.4s.json"),
    Section("push-map-talos-pelvis", "Push recovery over a gait cycle, Talos pushed at the pelvis",
            "as push-map-talos-cycle, 60 N x 0.2 s at the pelvis, with the landing tilt",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=60 --param point=waist --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-pelvis.json"),
    Section("push-map-talos-pelvis-25ms", "Push recovery every 25 ms over a gait cycle, Talos pushed at the pelvis",
            "as push-map-talos-25ms, 60 N x 0.2 s at the pelvis, with the landing tilt",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1115:5 --param angle=0:315:45 "
            "--param force=60 --param point=waist --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-pelvis-25ms.json"),
    Section("push-map-talos-0.4s-25ms", "Push recovery every 25 ms over a gait cycle, Talos, 0.4 s pushes",
            "as push-map-talos-25ms, 30 N x 0.4 s (the same impulse), with the landing tilt",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1115:5 --param angle=0:315:45 "
            "--param force=30 --param duration=0.4 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-0.4s-25ms.json"),
    Section("push-map-talos-turn", "Push recovery during the turn and the side steps, Talos",
            "demos/walk-turn-push.sot, 60 N x 0.2 s at 15 instants x 8 directions, before and with the landing "
            "descent (the rows' `landingdescent`)",
            "sotshell sweep demos/walk-turn-push.sot --robot talos --param pushtick=720:2470:125 "
            "--param angle=0:315:45 --param force=60 --workers 2 -o benchmarks/results/push-map-talos-turn.json "
            "(once before the landing descent, once with it; the two files' rows together)"),
    Section("push-map-talos-whole-walk", "Push recovery over the whole walk, Talos",
            "demos/walk-push.sot, 60 N x 0.2 s every 100 ticks (0.5 s) from the steps' start to 0.8 s after the "
            "walk's end x 8 directions: the still start, the initial double support, all ten steps, standing",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=60 --param aftertick=2100 --workers 2 -o benchmarks/results/push-map-talos-whole-walk.json"),
    Section("push-map-g1-whole-walk", "Push recovery over the whole walk, G1",
            "as push-map-talos-whole-walk at 30 N, with the landing descent and the held lift-off",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=30 --param aftertick=2100 --workers 2 -o benchmarks/results/push-map-g1-whole-walk.json"),
    Section("push-map-talos-whole-walk-90n", "Push recovery over the whole walk, Talos at 90 N",
            "as push-map-talos-whole-walk at 90 N",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=90 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-whole-walk-90n.json"),
    Section("push-map-g1-whole-walk-20n", "Push recovery over the whole walk, G1 at 20 N",
            "as push-map-g1-whole-walk at 20 N",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=20 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-20n.json"),
    Section("push-map-talos-whole-walk-offset", "Push recovery over the whole walk, Talos, other instants",
            "as push-map-talos-whole-walk, the instants 27 ticks later (37, 137, ... 2737: between the map's, which "
            "the walking was not tuned on)",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=37:2737:100 --param angle=0:315:45 "
            "--param force=60 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-whole-walk-offset.json"),
    Section("push-map-g1-whole-walk-20n-offset", "Push recovery over the whole walk, G1 at 20 N, other instants",
            "as push-map-g1-whole-walk-20n, the instants 27 ticks later (37, 137, ... 2737)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=37:2737:100 --param angle=0:315:45 "
            "--param force=20 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-20n-offset.json"),
    Section("push-map-g1-random-30n", "Push recovery at random instants and directions, G1 at 30 N",
            "demos/walk-push.sot, 160 pushes of 30 N x 0.2 s at random instants of the whole walk (10-2700 ticks), "
            "random directions (0-359 deg), on the chest or the pelvis, with the foot force difference control "
            "(stop 44; the same sample before it: 12 fell, docs/push-map.md)",
            "sotshell sweep demos/walk-push.sot --robot g1 --samples 160 --seed 44 --param pushtick=10:2700:1 "
            "--param angle=0:359:1 --param force=30 --param point=chest,waist --param aftertick=2700 --workers 2 "
            "-o benchmarks/results/push-map-g1-random-30n.json"),
    Section("push-map-g1-random-30n-hold-dcm", "Push recovery at random instants and directions, G1 at 30 N, the "
            "lift-off held on the DCM",
            "as push-map-g1-random-30n (the same sample: seed 44), with the lift-off held at the lift-off while the "
            "measured DCM is beyond the plan's toward the next stance foot (robots/g1.toml hold_dcm, stop 45; "
            "without it: 10 fell)",
            "sotshell sweep demos/walk-push.sot --robot g1 --samples 160 --seed 44 --param pushtick=10:2700:1 "
            "--param angle=0:359:1 --param force=30 --param point=chest,waist --param aftertick=2700 --workers 2 "
            "-o benchmarks/results/push-map-g1-random-30n-hold-dcm.json"),
    Section("push-map-g1-whole-walk-hold-dcm", "Push recovery over the whole walk, G1 at 30 N, the lift-off held on "
            "the DCM",
            "as push-map-g1-whole-walk-momentum, with the foot force difference control (stop 44) and the lift-off "
            "held on the DCM (hold_dcm, stop 45; without it: 14 fell, 1010/270 the one exchanged)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-hold-dcm.json"),
    Section("push-map-g1-whole-walk-25n-hold-dcm", "Push recovery over the whole walk, G1 at 25 N, the lift-off held "
            "on the DCM",
            "as push-map-g1-whole-walk-25n-momentum, with the foot force difference control (stop 44) and the "
            "lift-off held on the DCM (hold_dcm, stop 45; without it the same: 1 fell)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param force=25 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-25n-hold-dcm.json"),
    Section("push-map-g1-cycle-hold-dcm", "Push recovery over a gait cycle, G1 at 30 N, the lift-off held on the DCM",
            "as push-map-g1-cycle-momentum, with the foot force difference control (stop 44) and the lift-off held "
            "on the DCM (hold_dcm, stop 45): the same 8 cells fall",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-cycle-hold-dcm.json"),
    Section("push-map-g1-whole-walk-step-timing", "Push recovery over the whole walk, G1 at 30 N, the landing time "
            "chosen",
            "as push-map-g1-whole-walk-hold-dcm, with the landing time chosen on the DCM's whole divergence "
            "(robots/g1.toml step_timing 0.03, stop 45; without it: 13 fell)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-step-timing.json"),
    Section("push-map-g1-random-30n-step-timing", "Push recovery at random instants and directions, G1 at 30 N, the "
            "landing time chosen",
            "as push-map-g1-random-30n-hold-dcm (seed 44), with the landing time chosen (step_timing 0.03, stop 45; "
            "without it: 9 fell)",
            "sotshell sweep demos/walk-push.sot --robot g1 --samples 160 --seed 44 --param pushtick=10:2700:1 "
            "--param angle=0:359:1 --param force=30 --param point=chest,waist --param aftertick=2700 --workers 2 "
            "-o benchmarks/results/push-map-g1-random-30n-step-timing.json"),
    Section("push-map-g1-cycle-step-timing", "Push recovery over a gait cycle, G1 at 30 N, the landing time chosen",
            "as push-map-g1-cycle-hold-dcm, with the landing time chosen (step_timing 0.03, stop 45; without it: 8 "
            "fell)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-cycle-step-timing.json"),
    Section("push-map-g1-velocity-step-timing", "Push recovery in the velocity mode, G1 at 30 N, the landing time "
            "chosen",
            "as push-map-g1-velocity-hold-dcm, with the landing time chosen (step_timing 0.03, stop 45; without it: "
            "20 fell)",
            "sotshell sweep demos/walk-velocity-push.sot --robot g1 --param pushtick=150:2950:200 "
            "--param angle=0:315:45 --param force=30 --workers 2 "
            "-o benchmarks/results/push-map-g1-velocity-step-timing.json"),
    Section("push-map-g1-cycle-footroll", "Push recovery over a gait cycle, G1 at 30 N, the foot compliance about "
            "the pitch axis only",
            "as push-map-g1-cycle-step-timing, with G1's foot compliance about the pitch axis only (robots/g1.toml "
            "footroll 0, stop 46; with the roll axis: 7 fell)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-cycle-footroll.json"),
    Section("push-map-g1-whole-walk-footroll", "Push recovery over the whole walk, G1 at 30 N, the foot compliance "
            "about the pitch axis only",
            "as push-map-g1-whole-walk-step-timing, with footroll 0 (stop 46; with the roll axis: 11 fell)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-footroll.json"),
    Section("push-map-g1-random-30n-footroll", "Push recovery at random instants and directions, G1 at 30 N, the foot "
            "compliance about the pitch axis only",
            "as push-map-g1-random-30n-step-timing (seed 44), with footroll 0 (stop 46; with the roll axis: 7 fell)",
            "sotshell sweep demos/walk-push.sot --robot g1 --samples 160 --seed 44 --param pushtick=10:2700:1 "
            "--param angle=0:359:1 --param force=30 --param point=chest,waist --param aftertick=2700 --workers 2 "
            "-o benchmarks/results/push-map-g1-random-30n-footroll.json"),
    Section("push-map-g1-random-30n-seed45-footroll", "Push recovery at random instants and directions, G1 at 30 N "
            "(seed 45), the foot compliance about the pitch axis only",
            "the seed-45 sample of stop 45 (2 fell with the roll axis; one survivor slid 9.3 cm), with footroll 0 "
            "(stop 46): none falls, the largest slip 1.8 cm",
            "sotshell sweep demos/walk-push.sot --robot g1 --samples 160 --seed 45 --param pushtick=10:2700:1 "
            "--param angle=0:359:1 --param force=30 --param point=chest,waist --param aftertick=2700 --workers 2 "
            "-o benchmarks/results/push-map-g1-random-30n-seed45-footroll.json"),
    Section("push-map-g1-velocity-footroll", "Push recovery in the velocity mode, G1 at 30 N, the foot compliance "
            "about the pitch axis only",
            "as push-map-g1-velocity-step-timing, with footroll 0 (stop 46; with the roll axis: 13 fell)",
            "sotshell sweep demos/walk-velocity-push.sot --robot g1 --param pushtick=150:2950:200 "
            "--param angle=0:315:45 --param force=30 --workers 2 "
            "-o benchmarks/results/push-map-g1-velocity-footroll.json"),
    Section("push-map-g1-turn", "Push recovery during the turn and the side steps, G1 at 30 N",
            "demos/walk-turn-push.sot (walk-turn.sot's plan: a quarter turn of 6 steps, then side steps), 30 N x 0.2 s "
            "at 15 instants x 8 directions (world axes), first measured at stop 47: 11 fall, 2 during the first swing "
            "toward the stance side, 2 in the turn, 7 in the side steps pushed toward the robot's left (the way it "
            "steps) or its diagonals; the survivors' slip up to 11.1 cm (docs/push-map.md)",
            "sotshell sweep demos/walk-turn-push.sot --robot g1 --param pushtick=720:2470:125 "
            "--param angle=0:315:45 --param force=30 --workers 2 -o benchmarks/results/push-map-g1-turn.json"),
    Section("push-map-g1-cycle-25ms", "Push recovery over a gait cycle every 25 ms, G1 at 30 N",
            "demos/walk-push.sot, 30 N x 0.2 s at the chest, 16 instants 25 ms apart (issue 23's sampling) x 8 "
            "directions, stop 48: 5 of 128 fall, 4 where the capture bound is under 30 N (26-29 N: toward the stance "
            "foot as a swing begins) and 1 below it (870/225, bound 79 N: the stance ankle's pitch on its 35 N.m "
            "limit, docs/push-map.md)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1095:25 --param angle=0:315:45 "
            "--param force=30 --param aftertick=2100 --workers 2 -o benchmarks/results/push-map-g1-cycle-25ms.json"),
    Section("push-map-g1-pelvis-footroll", "Push recovery over a gait cycle at the pelvis, G1 at 30 N, the foot "
            "compliance about the pitch axis only",
            "stop 45's pelvis map (2 fell), with footroll 0 (stop 46): 1 falls",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=30 --param point=waist --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-pelvis-footroll.json"),
    Section("push-map-g1-0.1s-footroll", "Push recovery over a gait cycle in 0.1 s, G1 at 60 N, the foot "
            "compliance about the pitch axis only",
            "stop 45's 0.1 s map (8 fell), with footroll 0 (stop 46): the same 8 cells",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=60 --param duration=0.1 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.1s-footroll.json"),
    Section("push-map-g1-0.4s-footroll", "Push recovery over a gait cycle in 0.4 s, G1 at 15 N, the foot "
            "compliance about the pitch axis only",
            "stop 45's 0.4 s map (2 fell), with footroll 0 (stop 46): the same 2 cells",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=15 --param duration=0.4 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.4s-footroll.json"),
    Section("walk-plans-g1-footroll", "Other plans, unpushed, G1, the foot compliance about the pitch axis only",
            "as walk-plans-g1-momentum (36 plans of walk.sot), with footroll 0 (stop 46): all walk",
            "sotshell sweep demos/walk.sot --robot g1 --param step_length=-0.1,0.1,0.2,0.25 "
            "--param single_support=0.6,0.8,1.0 --param double_support=0.1,0.2,0.3 --workers 2 "
            "-o benchmarks/results/walk-plans-g1-footroll.json"),
    Section("push-map-g1-cycle-hip", "Push recovery over a gait cycle, G1, the hip strategy",
            "as push-map-g1-cycle (30 N), with the hip strategy (robots/g1.toml [hip_strategy])",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=30 --param aftertick=2100 --workers 2 -o benchmarks/results/push-map-g1-cycle-hip.json"),
    Section("push-map-g1-whole-walk-hip", "Push recovery over the whole walk, G1 at 30 N, the hip strategy",
            "as push-map-g1-whole-walk (30 N), with the hip strategy (robots/g1.toml [hip_strategy])",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=30 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-hip.json"),
    Section("push-map-g1-whole-walk-25n-hip", "Push recovery over the whole walk, G1 at 25 N, the hip strategy",
            "as push-map-g1-whole-walk-25n, with the hip strategy (robots/g1.toml [hip_strategy])",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=25 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-25n-hip.json"),
    Section("push-map-g1-whole-walk-20n-hip", "Push recovery over the whole walk, G1 at 20 N, the hip strategy",
            "as push-map-g1-whole-walk-20n, with the hip strategy (robots/g1.toml [hip_strategy])",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=20 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-20n-hip.json"),
    Section("push-map-g1-whole-walk-25n-momentum", "Push recovery over the whole walk, G1 at 25 N, the angular "
            "momentum held",
            "as push-map-g1-whole-walk-25n-hip, the angular momentum held at zero while walking (stop 38)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=25 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-25n-momentum.json"),
    Section("push-map-g1-whole-walk-20n-momentum", "Push recovery over the whole walk, G1 at 20 N, the angular "
            "momentum held",
            "as push-map-g1-whole-walk-20n-hip, the angular momentum held at zero while walking (stop 38)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=20 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-20n-momentum.json"),
    Section("push-map-g1-whole-walk-20n-offset-hip", "Push recovery over the whole walk, G1 at 20 N, other "
            "instants, the hip strategy",
            "as push-map-g1-whole-walk-20n-offset, with the hip strategy",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=37:2737:100 --param angle=0:315:45 "
            "--param force=20 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-20n-offset-hip.json"),
    Section("push-map-g1-cycle-momentum", "Push recovery over a gait cycle, G1, the angular momentum held",
            "as push-map-g1-cycle-hip (30 N), the angular momentum about the CoM (pitch, yaw) held at zero while "
            "walking (walk-graph.sot's taskMomentum)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-cycle-momentum.json"),
    Section("push-map-g1-whole-walk-momentum",
            "Push recovery over the whole walk, G1 at 30 N, the angular momentum held",
            "as push-map-g1-whole-walk-hip, the angular momentum held at zero while walking",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-momentum.json"),
    Section("push-map-g1-whole-walk-20n-offset-momentum",
            "Push recovery over the whole walk, G1 at 20 N, other instants, the angular momentum held",
            "as push-map-g1-whole-walk-20n-offset-hip, the angular momentum held at zero while walking",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=37:2737:100 --param force=20 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-20n-offset-momentum.json"),
    Section("push-map-g1-pelvis-momentum",
            "Push recovery over a gait cycle, G1 at the pelvis, the angular momentum held",
            "as push-map-g1-pelvis-hip, the angular momentum held at zero while walking",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 "
            "--param force=30 --param point=waist "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-pelvis-momentum.json"),
    Section("push-map-g1-0.1s-momentum",
            "Push recovery over a gait cycle, G1, 60 N x 0.1 s, the angular momentum held",
            "as push-map-g1-0.1s-hip, the angular momentum held at zero while walking",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 "
            "--param force=60 --param duration=0.1 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.1s-momentum.json"),
    Section("push-map-g1-0.4s-momentum",
            "Push recovery over a gait cycle, G1, 15 N x 0.4 s, the angular momentum held",
            "as push-map-g1-0.4s-hip, the angular momentum held at zero while walking",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 "
            "--param force=15 --param duration=0.4 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.4s-momentum.json"),
    Section("push-map-g1-cycle-momentum-epyc",
            "Push recovery over a gait cycle, G1, the angular momentum held (AMD EPYC)",
            "push-map-g1-cycle-momentum again on stop 40's machine, the baseline of the yaw-only maps",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-cycle-momentum-epyc.json"),
    Section("push-map-g1-cycle-yaw-only",
            "Push recovery over a gait cycle, G1, the yaw momentum alone held",
            "as push-map-g1-cycle-momentum-epyc, the angular momentum task on its yaw row only (selec 100)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=30 "
            "--param angle=0:315:45 --param aftertick=2100 --param momentumselec=100 --workers 2 "
            "-o benchmarks/results/push-map-g1-cycle-yaw-only.json"),
    Section("push-map-g1-0.1s-momentum-epyc",
            "Push recovery over a gait cycle, G1, 60 N x 0.1 s, the angular momentum held (AMD EPYC)",
            "push-map-g1-0.1s-momentum again on stop 40's machine",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=60 "
            "--param duration=0.1 --param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.1s-momentum-epyc.json"),
    Section("push-map-g1-0.1s-yaw-only",
            "Push recovery over a gait cycle, G1, 60 N x 0.1 s, the yaw momentum alone held",
            "as push-map-g1-0.1s-momentum-epyc, the yaw row only",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=60 "
            "--param duration=0.1 --param angle=0:315:45 --param aftertick=2100 --param momentumselec=100 "
            "--workers 2 -o benchmarks/results/push-map-g1-0.1s-yaw-only.json"),
    Section("push-map-g1-0.4s-momentum-epyc",
            "Push recovery over a gait cycle, G1, 15 N x 0.4 s, the angular momentum held (AMD EPYC)",
            "push-map-g1-0.4s-momentum again on stop 40's machine",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=15 "
            "--param duration=0.4 --param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.4s-momentum-epyc.json"),
    Section("push-map-g1-0.4s-yaw-only",
            "Push recovery over a gait cycle, G1, 15 N x 0.4 s, the yaw momentum alone held",
            "as push-map-g1-0.4s-momentum-epyc, the yaw row only",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=15 "
            "--param duration=0.4 --param angle=0:315:45 --param aftertick=2100 --param momentumselec=100 "
            "--workers 2 -o benchmarks/results/push-map-g1-0.4s-yaw-only.json"),
    Section("push-map-g1-pelvis-momentum-epyc",
            "Push recovery over a gait cycle, G1 at the pelvis, the angular momentum held (AMD EPYC)",
            "push-map-g1-pelvis-momentum again on stop 40's machine",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=30 "
            "--param point=waist --param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-pelvis-momentum-epyc.json"),
    Section("push-map-g1-pelvis-yaw-only",
            "Push recovery over a gait cycle, G1 at the pelvis, the yaw momentum alone held",
            "as push-map-g1-pelvis-momentum-epyc, the yaw row only",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param force=30 "
            "--param point=waist --param angle=0:315:45 --param aftertick=2100 --param momentumselec=100 "
            "--workers 2 -o benchmarks/results/push-map-g1-pelvis-yaw-only.json"),
    Section("push-map-talos-25ms-momentum",
            "Push recovery over a gait cycle every 25 ms, Talos, the angular momentum held",
            "as push-map-talos-25ms (60 N at the chest), the angular momentum held at zero while walking",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1115:5 --param force=60 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-25ms-momentum.json"),
    Section("push-map-talos-pelvis-25ms-momentum",
            "Push recovery over a gait cycle every 25 ms, Talos at the pelvis, the angular momentum held",
            "as push-map-talos-pelvis-25ms (60 N at the waist), the angular momentum held at zero while walking",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1115:5 --param force=60 "
            "--param point=waist --param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-pelvis-25ms-momentum.json"),
    Section("push-map-talos-0.1s-50ms-momentum",
            "Push recovery over a gait cycle every 50 ms, Talos, 120 N x 0.1 s, the angular momentum held",
            "as push-map-talos-0.1s (the chest's 60 N x 0.2 s impulse in 0.1 s) every 50 ms, the angular momentum "
            "held at zero while walking",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1115:10 --param force=120 "
            "--param duration=0.1 --param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-0.1s-50ms-momentum.json"),
    Section("push-map-talos-0.4s-50ms-momentum",
            "Push recovery over a gait cycle every 50 ms, Talos, 30 N x 0.4 s, the angular momentum held",
            "as push-map-talos-0.4s-25ms (the same impulse in 0.4 s) every 50 ms, the angular momentum held at zero "
            "while walking",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1115:10 --param force=30 "
            "--param duration=0.4 --param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-0.4s-50ms-momentum.json"),
    Section("push-map-talos-0.1s-between-momentum",
            "Push recovery at the instants between, Talos, 120 N x 0.1 s, the angular momentum held",
            "push-map-talos-0.1s-50ms-momentum's cycle at the 40 instants 25 ms after each of its own (with it: the "
            "cycle every 25 ms, 640 pairs), on the compiled stack (stop 38: the same bits as the general path)",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=725:1120:10 --param force=120 "
            "--param duration=0.1 --param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-0.1s-between-momentum.json"),
    Section("push-map-talos-0.4s-between-momentum",
            "Push recovery at the instants between, Talos, 30 N x 0.4 s, the angular momentum held",
            "push-map-talos-0.4s-50ms-momentum's cycle at the 40 instants 25 ms after each of its own (with it: the "
            "cycle every 25 ms, 640 pairs), on the compiled stack",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=725:1120:10 --param force=30 "
            "--param duration=0.4 --param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-0.4s-between-momentum.json"),
    Section("push-map-talos-turn-momentum", "Push recovery during the turn and the side steps, Talos, the angular "
            "momentum held", "as push-map-talos-turn (60 N x 0.2 s, 15 instants x 8 directions), the angular momentum "
            "held at zero while walking (stop 38, on the compiled stack)",
            "sotshell sweep demos/walk-turn-push.sot --robot talos --param pushtick=720:2470:125 "
            "--param angle=0:315:45 --param force=60 --workers 2 "
            "-o benchmarks/results/push-map-talos-turn-momentum.json"),
    Section("push-map-talos-90n-momentum", "Push recovery at 90 N, Talos, the angular momentum held",
            "as push-map-talos-90n (90 N x 0.2 s, one cycle every 250 ms), the angular momentum held at zero while "
            "walking (stop 38)",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=90 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-90n-momentum.json"),
    Section("push-map-talos-velocity-momentum", "Push recovery walking from a velocity command, Talos, the angular "
            "momentum held", "as push-map-talos-velocity (60 N x 0.2 s over the velocity walk), the angular momentum "
            "held at zero while walking (stop 38)",
            "sotshell sweep demos/walk-velocity-push.sot --robot talos --param pushtick=150:2950:200 "
            "--param angle=0:315:45 --param force=60 --workers 2 "
            "-o benchmarks/results/push-map-talos-velocity-momentum.json"),
    Section("push-map-talos-whole-walk-momentum", "Push recovery over the whole walk, Talos, the angular momentum held",
            "as push-map-talos-whole-walk (60 N), the angular momentum held at zero while walking",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=10:2810:100 --param force=60 "
            "--param angle=0:315:45 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-whole-walk-momentum.json"),
    Section("push-map-g1-whole-walk-25n", "Push recovery over the whole walk, G1 at 25 N",
            "as push-map-g1-whole-walk at 25 N",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=10:2810:100 --param angle=0:315:45 "
            "--param force=25 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-whole-walk-25n.json"),
    Section("push-map-talos-velocity", "Push recovery in the velocity mode, Talos",
            "demos/walk-velocity-push.sot (0.2 m/s forward, steps planned on line), 60 N x 0.2 s every 200 ticks "
            "(1 s) x 8 directions, the walk going on 7.5 s after the push, then stopping",
            "sotshell sweep demos/walk-velocity-push.sot --robot talos --param pushtick=150:2950:200 "
            "--param angle=0:315:45 --param force=60 --workers 2 -o benchmarks/results/push-map-talos-velocity.json"),
    Section("push-map-g1-velocity", "Push recovery in the velocity mode, G1",
            "as push-map-talos-velocity, G1 at 30 N",
            "sotshell sweep demos/walk-velocity-push.sot --robot g1 --param pushtick=150:2950:200 "
            "--param angle=0:315:45 --param force=30 --workers 2 -o benchmarks/results/push-map-g1-velocity.json"),
    Section("push-map-g1-velocity-hold-dcm", "Push recovery in the velocity mode, G1, stop 45",
            "as push-map-g1-velocity (30 N), with what stop 45 has: the hip strategy, the angular momentum held, "
            "the foot force difference control, the lift-off held on the force and on the DCM (37 fell at stop 35)",
            "sotshell sweep demos/walk-velocity-push.sot --robot g1 --param pushtick=150:2950:200 "
            "--param angle=0:315:45 --param force=30 --workers 2 "
            "-o benchmarks/results/push-map-g1-velocity-hold-dcm.json"),
    Section("push-map-talos-no-step-adjustment", "Push recovery over a gait cycle, Talos without step adjustment",
            "as push-map-talos-cycle at 60 N, the step adjustment off",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=60 --param stepadjustment=off --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-no-step-adjustment.json"),
    Section("push-map-talos-no-stabilizer", "Push recovery over a gait cycle, Talos with the stabilizer stopped",
            "as push-map-talos-cycle at 60 N, the stabilizer stopped (no foot compliance, no landing tilt)",
            "sotshell sweep demos/walk-push.sot --robot talos --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=60 --param stabilizer=stop --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-talos-no-stabilizer.json"),
    Section("push-map-g1-pelvis", "Push recovery over a gait cycle, G1 pushed at the pelvis",
            "as push-map-g1-cycle, 30 N x 0.2 s at the pelvis",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=30 --param point=waist --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-pelvis.json"),
    Section("push-map-g1-0.1s", "Push recovery over a gait cycle, G1, 0.1 s pushes",
            "as push-map-g1-cycle, 60 N x 0.1 s (the same impulse)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=60 --param duration=0.1 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.1s.json"),
    Section("push-map-g1-0.4s", "Push recovery over a gait cycle, G1, 0.4 s pushes",
            "as push-map-g1-cycle, 15 N x 0.4 s (the same impulse)",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=15 --param duration=0.4 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.4s.json"),
    Section("push-map-g1-pelvis-hip", "Push recovery over a gait cycle, G1 pushed at the pelvis, the hip strategy",
            "as push-map-g1-pelvis, with the hip strategy (robots/g1.toml [hip_strategy])",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=30 --param point=waist --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-pelvis-hip.json"),
    Section("push-map-g1-0.1s-hip", "Push recovery over a gait cycle, G1, 0.1 s pushes, the hip strategy",
            "as push-map-g1-0.1s, with the hip strategy",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=60 --param duration=0.1 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.1s-hip.json"),
    Section("push-map-g1-0.4s-hip", "Push recovery over a gait cycle, G1, 0.4 s pushes, the hip strategy",
            "as push-map-g1-0.4s, with the hip strategy",
            "sotshell sweep demos/walk-push.sot --robot g1 --param pushtick=720:1070:50 --param angle=0:315:45 "
            "--param force=15 --param duration=0.4 --param aftertick=2100 --workers 2 "
            "-o benchmarks/results/push-map-g1-0.4s-hip.json"),
    Section("sessions2010", "2010 sessions: the share of commands that run",
            "the repo's 2010-style sessions and the 2010 forms of the real ones, command by command on the "
            "kinematic Talos (before the forms of issue 24: 554 / 579, 95.7 %)",
            "python -m benchmarks.sessions2010 --json benchmarks/results/sessions2010.json", "sessions2010"),
    Section("long_lines", "The longest lines",
            "a line of words at the language's limit parsed, and a 1 MB line refused with its place",
            "python -m benchmarks.long_lines --json benchmarks/results/long_lines.json", "long_lines"),
    Section("fuzz_lines", "Fuzzed command lines",
            "token soups, commands on the graph's names, mutated demo lines and raw text on a kinematic stack",
            "python benchmarks/fuzz_lines.py --lines 100000 --json benchmarks/results/fuzz_lines.json",
            "fuzz_lines"),
    Section("tick-loop-ab", "Before / after: one tick loop for both robots",
            "the commit before and the branch, run alternately on one machine", "(see the file)"),
    Section("value-read-ab", "Before / after: Interpreter.value's cached read",
            "the commit before and the branch, run alternately on one machine", "(see the file)"),
    Section("core-v2-ab", "Before / after: core v2", "sotshell's median over DAQP's, the commit before and the "
            "branch, run alternately on one machine", "(see the file)"),
    Section("walk-plans-talos", "Other plans, unpushed: Talos",
            "`demos/walk.sot`'s 10 steps at other step lengths (the robot's 0.2 m, backward too) and timings (single "
            "support + double support), nothing pushing: which walk to their end",
            "sotshell sweep demos/walk.sot --robot talos --param step_length=-0.1,0.1,0.3,0.35 "
            "--param single_support=0.6,0.8,1.0 --param double_support=0.1,0.2,0.3 --workers 2 "
            "-o benchmarks/results/walk-plans-talos.json"),
    Section("walk-plans-g1", "Other plans, unpushed: G1",
            "as walk-plans-talos, G1's steps (its 0.15 m; its longest step 0.299 m)",
            "sotshell sweep demos/walk.sot --robot g1 --param step_length=-0.1,0.1,0.2,0.25 "
            "--param single_support=0.6,0.8,1.0 --param double_support=0.1,0.2,0.3 --workers 2 "
            "-o benchmarks/results/walk-plans-g1.json"),
    Section("walk-plans-talos-momentum", "Other plans, unpushed: Talos, the angular momentum held",
            "as walk-plans-talos, the angular momentum about the CoM (pitch, yaw) held at zero while walking",
            "sotshell sweep demos/walk.sot --robot talos --param step_length=-0.1,0.1,0.3,0.35 "
            "--param single_support=0.6,0.8,1.0 --param double_support=0.1,0.2,0.3 --workers 2 "
            "-o benchmarks/results/walk-plans-talos-momentum.json"),
    Section("walk-plans-g1-momentum", "Other plans, unpushed: G1, the angular momentum held",
            "as walk-plans-g1, the angular momentum held at zero while walking",
            "sotshell sweep demos/walk.sot --robot g1 --param step_length=-0.1,0.1,0.2,0.25 "
            "--param single_support=0.6,0.8,1.0 --param double_support=0.1,0.2,0.3 --workers 2 "
            "-o benchmarks/results/walk-plans-g1-momentum.json"),
    Section("walk-plans-talos-fast", "Faster plans, unpushed: Talos before the angular momentum was held",
            "Talos's 10 steps of 0.32-0.4 m in 0.55-0.7 s single support and 0.15 or 0.2 s double support, with the "
            "walk-graph.sot of commit 3edd069 (no angular momentum task)",
            "sotshell sweep demos/walk.sot --robot talos --param step_length=0.32,0.35,0.38,0.4 "
            "--param single_support=0.55,0.6,0.65,0.7 --param double_support=0.15,0.2 --workers 2 "
            "-o benchmarks/results/walk-plans-talos-fast.json   (at commit 3edd069)"),
    Section("walk-plans-talos-fast-momentum", "Faster plans, unpushed: Talos, the angular momentum held",
            "as walk-plans-talos-fast, the angular momentum held at zero while walking",
            "sotshell sweep demos/walk.sot --robot talos --param step_length=0.32,0.35,0.38,0.4 "
            "--param single_support=0.55,0.6,0.65,0.7 --param double_support=0.15,0.2 --workers 2 "
            "-o benchmarks/results/walk-plans-talos-fast-momentum.json"),
    Section("bench_limits", "Inequalities: talos-limits against DAQP hierarchical and mink",
            "Talos with hard joint position and velocity limits > feet > CoM in the support polygon > a hand target "
            "out of reach > posture: µs per step and how far each engine leaves the limits and the higher tasks",
            "python benchmarks/bench_limits.py --json benchmarks/results/bench_limits.json"),
    Section("bench_hqp", "The HQP solver on random hierarchies and on talos-limits' problems",
            "5 levels, 40 variables, mixed equalities and bounds: sotshell's cascade (cold, warm) and DAQP's "
            "hierarchical mode, each against the level-by-level reference; then the HQPs talos-limits' stack "
            "solves, tick after tick, by DAQP (warm, cold) and the exact engine, against the same reference",
            "python benchmarks/bench_hqp.py --json benchmarks/results/bench_hqp.json"),
    Section("bench_breakdown", "Where a tick's time goes",
            "the graph's bookkeeping against each entity's maths, on talos-paper-stack and g1-8-tasks",
            "python benchmarks/bench_breakdown.py --json benchmarks/results/bench_breakdown.json"),
    Section("bench_kernel", "The solver's kernel, four ways",
            "the hierarchy's fast path by LAPACK through scipy from Python, the same calls from C (the solver's "
            "compiled kernel), numba and numpy, on the workloads' own stacks, in turns; what building and loading "
            "each costs",
            "python benchmarks/bench_kernel.py --json benchmarks/results/bench_kernel.json"),
    Section("bench_mujoco", "The SoT's tick against MuJoCo's own step",
            "each demo's whole tick, its control and its physics, against `mj_step` of the same model for the same "
            "sub-steps, in one process, both robots",
            "python benchmarks/bench_mujoco.py --json benchmarks/results/bench_mujoco.json"),
    Section("bench_python_face", "The Python face",
            "the same graph built from Python and from .sot, ticked in turns, and what driving it from Python costs",
            "python benchmarks/bench_python_face.py --json benchmarks/results/bench_python_face.json"),
    Section("bench_ros", "ROS 2 over Zenoh and MCAP recordings",
            "what publishing, joint states and a rosbag2 (MCAP) recording cost demos/walk.sot's tick, and what the "
            "recordings weigh",
            "python benchmarks/bench_ros.py --json benchmarks/results/bench_ros.json"),
    Section("tick-ab", "Before / after: the tick branch (issue 20)",
            "figures before and after the compiled-tick branch, in turns in one session", "(see the file)"),
    Section("wave3-ab", "Before / after: wave 3 (issues 20-26)", "the wave's start and main after its merges, "
            "`python -m benchmarks`, `bench_control` and G1's workload alone, in turns on one quiet machine",
            "(see the file)"),
]

#: Stop 37's machine: this project's 2-core VM on an Intel Xeon host with AVX-512 (the earlier stops': AMD EPYC).
_XEON = "the 2-core shared VM (Intel Xeon, AVX-512), 2 workers"

#: Where a results file does not carry its machine and date: what the commit that recorded it says.
_EPYC = "the 2-core shared VM (AMD EPYC), 2 workers"

RECORDED = {
    "push-map-g1-random-30n": f"2026-12-25 07:52-07:56, {_EPYC}, alone on the machine (stop 44)",
    "push-map-g1-whole-walk-25n-hold-dcm": f"2026-12-25 08:55:53-08:59:24, {_EPYC}, alone on the machine (stop 45)",
    "push-map-g1-random-30n-hold-dcm": f"2026-12-25 08:59:25-09:02:09, {_EPYC}, alone on the machine (stop 45)",
    "push-map-g1-whole-walk-hold-dcm": f"2026-12-25 09:02:10-09:05:39, {_EPYC}, alone on the machine (stop 45)",
    "push-map-g1-cycle-hold-dcm": f"2026-12-25 09:11:10-09:12:01, {_EPYC}, alone on the machine (stop 45)",
    "push-map-g1-velocity-hold-dcm": f"2026-12-25 09:51:26-09:54:18, {_EPYC}, alone on the machine (stop 45)",
    "push-map-g1-whole-walk-step-timing": f"2026-12-25 10:13:01-10:17:37, {_EPYC}, four unpushed demo runs beside "
                                          "it at its start (stop 45)",
    "push-map-g1-random-30n-step-timing": f"2026-12-25 10:17:37-10:21:10, {_EPYC}, alone on the machine (stop 45)",
    "push-map-g1-cycle-step-timing": f"2026-12-25 10:24:24-10:25:26, {_EPYC}, alone on the machine (stop 45)",
    "push-map-g1-velocity-step-timing": f"2026-12-25 10:38:24-10:42:07, {_EPYC}, alone on the machine (stop 45)",
    "push-map-g1-cycle-footroll": f"2026-12-25 13:17:11-13:18:11, {_EPYC}, alone on the machine (stop 46)",
    "push-map-g1-whole-walk-footroll": f"2026-12-25 13:18:20-13:23:00, {_EPYC}, four unpushed demo runs and the "
                                       "parity test beside it (stop 46)",
    "push-map-g1-random-30n-footroll": f"2026-12-25 13:23:00-13:26:14, {_EPYC}, alone on the machine (stop 46)",
    "push-map-g1-random-30n-seed45-footroll": f"2026-12-25 13:34:36-13:38:41, {_EPYC}, alone on the machine "
                                              "(stop 46)",
    "push-map-g1-velocity-footroll": f"2026-12-25 13:26:14-13:29:30, {_EPYC}, alone on the machine (stop 46)",
    "push-map-g1-pelvis-footroll": f"2026-12-25 13:30:23-13:31:53, {_EPYC}, the parity test beside it (stop 46)",
    "push-map-g1-turn": f"2026-12-25 15:00:40-15:03:59, {_EPYC}, alone on the machine (stop 47)",
    "push-map-g1-cycle-25ms": f"2026-12-25 16:56:49-16:59:40, {_EPYC}, alone on the machine (stop 48)",
    "push-map-g1-0.1s-footroll": f"2026-12-25 13:31:54-13:33:11, {_EPYC}, alone on the machine (stop 46)",
    "push-map-g1-0.4s-footroll": f"2026-12-25 13:33:12-13:34:33, {_EPYC}, alone on the machine (stop 46)",
    "walk-plans-g1-footroll": f"2026-12-25 13:29:31-13:30:22, {_EPYC}, alone on the machine (stop 46)",
    "push-map-g1-cycle-momentum-epyc": f"2026-12-25 00:39:45-00:41:09, {_EPYC}, alone on the machine (stop 40)",
    "push-map-g1-0.1s-momentum-epyc": f"2026-12-25 00:41:09-00:42:29, {_EPYC}, alone on the machine (stop 40)",
    "push-map-g1-cycle-yaw-only": f"2026-12-25 01:28:29-01:30:01, {_EPYC}, alone on the machine (stop 40)",
    "push-map-g1-0.1s-yaw-only": f"2026-12-25 01:30:01-01:31:23, {_EPYC}, alone on the machine (stop 40)",
    "push-map-g1-0.4s-yaw-only": f"2026-12-25 01:31:23-01:32:56, {_EPYC}, alone on the machine (stop 40)",
    "push-map-g1-pelvis-yaw-only": f"2026-12-25 01:32:56-01:35:17, {_EPYC}, alone on the machine (stop 40)",
    "push-map-g1-0.4s-momentum-epyc": f"2026-12-25 01:35:17-01:36:39, {_EPYC}, alone on the machine (stop 40)",
    "push-map-g1-pelvis-momentum-epyc": f"2026-12-25 01:36:39-01:38:07, {_EPYC}, alone on the machine (stop 40)",
    "walk-plans-talos-momentum": f"2026-12-24 18:52-18:53, {_XEON}, alone on the machine (stop 37)",
    "walk-plans-talos-fast": f"2026-12-24 18:53-18:54, {_XEON}, alone on the machine; demos/walk.sot with the "
                             "walk-graph.sot of commit 3edd069 (copied aside: the file's script path), stop 37",
    "walk-plans-talos-fast-momentum": f"2026-12-24 18:53, {_XEON}, alone on the machine (stop 37)",
    "push-map-g1-cycle-momentum": f"2026-12-24 18:56-18:58, {_XEON}, single demo runs beside it (stop 37)",
    "push-map-talos-whole-walk-momentum": f"2026-12-24 18:58-19:08, {_XEON}, single demo runs beside it at "
                                          "times (stop 37)",
    "walk-plans-g1-momentum": f"2026-12-24 19:08-19:09, {_XEON}, alone on the machine (stop 37)",
    "push-map-g1-whole-walk-20n-offset-momentum": f"2026-12-24 19:17-19:24, {_XEON}, tests beside it at times "
                                                  "(stop 37)",
    "push-map-g1-pelvis-momentum": f"2026-12-24 19:24-19:26, {_XEON}, tests beside it at times (stop 37)",
    "push-map-g1-0.1s-momentum": f"2026-12-24 19:26-19:29, {_XEON}, tests beside it at times (stop 37)",
    "push-map-g1-0.4s-momentum": f"2026-12-24 19:29-19:31, {_XEON}, alone on the machine (stop 37)",
    "push-map-talos-pelvis-25ms-momentum": f"2026-12-24 19:56-20:17, {_XEON}, alone on the machine (stop 37)",
    "push-map-talos-0.1s-50ms-momentum": f"2026-12-24 20:30-20:40, {_XEON}, alone on the machine (stop 37)",
    "push-map-talos-0.4s-50ms-momentum": f"2026-12-24 20:40-20:49, {_XEON}, alone on the machine (stop 37)",
    "push-map-talos-0.1s-between-momentum": f"2026-12-24 22:19-22:28, {_XEON}, alone on the machine (stop 38)",
    "push-map-talos-0.4s-between-momentum": f"2026-12-24 22:28-22:37, {_XEON}, a one-minute test run beside (stop 38)",
    "push-map-talos-turn-momentum": f"2026-12-24 22:39-22:43, {_XEON}, alone on the machine (stop 38)",
    "push-map-talos-90n-momentum": f"2026-12-24 22:43-22:44, {_XEON}, alone on the machine (stop 38)",
    "push-map-talos-velocity-momentum": f"2026-12-24 22:44-22:49, {_XEON}, alone on the machine (stop 38)",
    "push-map-g1-whole-walk-20n-momentum": f"2026-12-24 22:59-23:07, {_XEON}, alone on the machine (stop 38)",
    "push-map-g1-whole-walk-25n-momentum": f"2026-12-24 23:07-23:14, {_XEON}, alone on the machine (stop 38)",
    "push-map-talos-25ms-momentum": f"2026-12-24 19:32-19:56, {_XEON}, alone on the machine but for a commit "
                                    "and a fuzz run (stop 37)",
    "push-map-g1-whole-walk-momentum": f"2026-12-24 19:09-19:16, {_XEON}, tests beside it at times (stop 37)",
    "push-map-g1-pelvis-hip": "2026-12-24 17:41-17:44, the 2-core shared VM (AMD EPYC), 2 workers, alone on the "
                              "machine (stop 36)",
    "push-map-g1-0.1s-hip": "2026-12-24 17:44-17:47, the 2-core shared VM (AMD EPYC), 2 workers, alone on the machine "
                            "(stop 36)",
    "push-map-g1-0.4s-hip": "2026-12-24 17:47-17:50, the 2-core shared VM (AMD EPYC), 2 workers, alone on the machine "
                            "(stop 36)",
    "tick-ab": "2026-12-23 18:06-18:44, the 2-core shared VM (AMD EPYC), in turns in one session, load 2.2-11 "
               "(the file gives each run's; commit f6e8038)",
    "walk-plans-talos": "2026-12-24 17:12-17:14, the 2-core shared VM (AMD EPYC), 2 workers, alone on the machine "
                        "(stop 36)",
    "walk-plans-g1": "2026-12-24 17:14-17:15, the 2-core shared VM (AMD EPYC), 2 workers, alone on the machine "
                     "(stop 36)",
    "push-map-g1-whole-walk-25n-hip": "2026-12-24 15:47-15:56, the 2-core shared VM (AMD EPYC), 2 workers, alone on "
                                      "the machine (the hip strategy of commit 741e02e)",
    "push-map-g1-whole-walk-hip": "2026-12-24 15:30-15:44, the 2-core shared VM (AMD EPYC), 2 workers, the test "
                                  "suite beside it at first (commit 741e02e)",
    "push-map-g1-cycle-hip": "2026-12-24 15:26-15:30, the 2-core shared VM (AMD EPYC), 2 workers, the test suite "
                             "beside it (commit 741e02e)",
    "push-map-g1-whole-walk-20n-hip": "2026-12-24 15:15-15:26, the 2-core shared VM (AMD EPYC), 2 workers, unit tests "
                                      "beside it at times (commit 741e02e)",
    "push-map-g1-whole-walk-20n-offset-hip": "2026-12-24 15:04-15:13, the 2-core shared VM (AMD EPYC), 2 workers, "
                                             "other runs beside it at times (the hip strategy of commit 741e02e)",
    "push-map-talos-whole-walk-offset": "2026-12-24 14:05-14:12, the 2-core shared VM (AMD EPYC), 2 workers, alone on "
                                        "the machine (commit b9fd481)",
    "push-map-g1-whole-walk-20n-offset": "2026-12-24 14:21-14:30, the 2-core shared VM (AMD EPYC), 2 workers, with "
                                         "other work on the machine (commit c46a360; the walking as in b9fd481)",
    "push-map-g1-whole-walk-25n":
        "2026-12-24 13:33, the 2-core shared VM (AMD EPYC), 2 workers, alone on the machine, with the landing "
        "descent and the held lift-off (commit f7da693; the walking as in 0e2f012)",
    "push-map-talos-whole-walk-90n": "2026-12-24 09:06, the 2-core shared VM (AMD EPYC), 2 workers, load 2 (commit "
                                     "edaba37)",
    "push-map-g1-whole-walk-20n":
        "2026-12-24 11:01, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3, with the landing descent and the "
        "held lift-off (commit 0e2f012; before it: 08:10, commit b5c817f, 23 fell)",
    "push-map-talos-velocity": "2026-12-24 08:25, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3 (commit "
                               "31aed4e)",
    "push-map-g1-velocity":
        "2026-12-24 11:18, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3, with the landing descent and the "
        "held lift-off (commit 0e2f012; before it: 08:31, commit 31aed4e, the same 37)",
    "push-map-g1-whole-walk":
        "2026-12-24 11:10, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3, with the landing descent and the "
        "held lift-off (commit 0e2f012; before it: 07:47, commit beaa338, 41 fell)",
    "push-map-talos-whole-walk": "2026-12-24 07:21, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3 (commit "
                                 "b1454cf)",
    "push-map": "2026-12-17, the 2-core shared VM (AMD EPYC), 2 workers (commit d3c40e2)",
    "push-map-g1-no-step-adjustment": "2026-12-24 08:04, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3, "
                                      "with the landing descent (commit beaa338; the landing tilt alone: 3d98c60)",
    "push-map-g1-no-stabilizer": "2026-12-24 05:15, the 2-core shared VM (AMD EPYC), 2 workers, load 4-6 (commit "
                                 "3d98c60)",
    "push-map-talos-cycle": "2026-12-23, the 2-core shared VM (AMD EPYC), 1 worker, load 2-9 (commit 48d6468)",
    "push-map-g1-cycle":
        "2026-12-24 10:50, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3, with the landing descent and the "
        "held lift-off (commit 0e2f012; before it: 07:56, commit beaa338, the same 12)",
    "push-map-talos-25ms": "2026-12-24 02:44, the 2-core shared VM (AMD EPYC), 2 workers, load 2-4, with the landing "
                           "tilt (commit 4bc2e2e)",
    "push-map-g1-pelvis":
        "2026-12-24 10:52, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3, with the landing descent and the "
        "held lift-off (commit 0e2f012; before it: 07:58, commit beaa338, the same 5)",
    "push-map-g1-0.1s":
        "2026-12-24 10:54, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3, with the landing descent and the "
        "held lift-off (commit 0e2f012; before it: 08:00, commit beaa338, the same 15)",
    "push-map-g1-0.4s":
        "2026-12-24 10:56, the 2-core shared VM (AMD EPYC), 2 workers, load 2-3, with the landing descent and the "
        "held lift-off (commit 0e2f012; before it: 08:02, commit beaa338, 9 fell)",
    "push-map-talos-90n": "2026-12-24 06:12, the 2-core shared VM (AMD EPYC), 2 workers, load 2-4, "
                          "with the landing tilt and the landing descent (commit 966937c; before: 0dbaa45, 3 fell)",
    "push-map-talos-0.1s": "2026-12-24 03:32, the 2-core shared VM (AMD EPYC), 2 workers, load 2-4, "
                          "with the landing tilt (commit 4677031)",
    "push-map-talos-0.4s": "2026-12-24 02:52, the 2-core shared VM (AMD EPYC), 2 workers, load 2-4, "
                          "with the landing tilt (commit 0dbaa45)",
    "push-map-talos-pelvis": "2026-12-24 02:49, the 2-core shared VM (AMD EPYC), 2 workers, load 2-4, "
                          "with the landing tilt (commit 0dbaa45)",
    "push-map-talos-pelvis-25ms": "2026-12-24 05:16, the 2-core shared VM (AMD EPYC), 2 workers, load 2-6, with the "
                                  "landing tilt (commit 984dc92)",
    "push-map-talos-0.4s-25ms": "2026-12-24 05:55, the 2-core shared VM (AMD EPYC), 2 workers, load 2-6, with the "
                                "landing tilt (commit ab26918)",
    "push-map-talos-turn": "2026-12-24 05:33 and 06:15, the 2-core shared VM (AMD EPYC), 2 workers, load 2-6 (commits "
                           "3d98c60 and 966937c)",
    "push-map-talos-no-step-adjustment": "2026-12-24 03:00, the 2-core shared VM (AMD EPYC), 2 workers, load 2-4, "
                          "with the landing tilt (commit 0dbaa45)",
    "push-map-talos-no-stabilizer": "2026-12-24 03:02, the 2-core shared VM (AMD EPYC), 2 workers, load 2-4, "
                          "with the landing tilt (commit 0dbaa45)",
}


def _load(stem: str) -> tuple[Any, str | None]:
    j, t = RESULTS / f"{stem}.json", RESULTS / f"{stem}.txt"
    data = json.loads(j.read_text()) if j.is_file() else None
    return data, (t.read_text() if t.is_file() else None)


def _find(d: Any, key: str) -> Any:
    """The first value of `key` in nested dicts (breadth first)."""
    todo = [d]
    while todo:
        x = todo.pop(0)
        if isinstance(x, dict):
            if key in x:
                return x[key]
            todo += list(x.values())
        elif isinstance(x, list):
            todo += x[:3]
    return None


def where_and_when(stem: str, data: Any, text: str | None) -> str:
    """"DATE on CPU (N cores), PLATFORM; load L" from the file, else what its text or RECORDED says."""
    m = _find(data, "machine") if data is not None else None
    if isinstance(m, dict) and m.get("date"):
        out = f"{m['date']} on {m.get('cpu', '?')} ({m.get('cores', '?')} cores), {m.get('platform', '?')}"
        load = None
        for k in ("load_average_at_start", "load_average_1min", "load"):
            v = _find(data, k)
            if isinstance(v, (int, float)) or (isinstance(v, list) and v and isinstance(v[0], (int, float))):
                load = v
                break
        if load is not None:
            vals = load if isinstance(load, list) else [load]
            out += "; load average " + " / ".join(f"{x:.1f}" for x in vals)
        return out
    if stem in RECORDED:
        return RECORDED[stem]
    if text:
        mach = re.search(r"^Machine: (.*)$", text, re.M)
        date = re.search(r"\b(20\d\d-\d\d-\d\d)\b", text)
        if mach or date:
            return ", ".join(x for x in ((date.group(1) if date else None), (mach.group(1) if mach else None)) if x)
    return "not recorded in the file"


def push_table(data: dict[str, Any]) -> str:
    """The smallest force (N) that made the robot fall, per robot, stabilizer, step adjustment and direction."""
    rows = data["rows"]
    angles = sorted({int(r["angle"]) for r in rows})
    groups: dict[tuple[str, str, str], dict[int, list[float]]] = {}
    for r in rows:
        key = (str(r.get("robot", "talos")), str(r.get("stabilizer", "start")), str(r.get("stepadjustment", "on")))
        fell = r.get("status") == "fell" or bool(r.get("fell"))
        groups.setdefault(key, {}).setdefault(int(r["angle"]), [])
        if fell:
            groups[key][int(r["angle"])].append(float(r["force"]))
    forces = sorted({float(r["force"]) for r in rows})
    head = "| robot | stabilizer | step adjustment | " + " | ".join(f"{a}°" for a in angles) + " |"
    out = [f"forces tried: {', '.join(f'{f:g}' for f in forces)} N; — : it took every one", "", head,
           "|" + "---|" * (3 + len(angles))]
    for (robot, stab, adj), by_angle in groups.items():
        cells = [f"{min(by_angle[a]):g}" if by_angle.get(a) else "—" for a in angles]
        out.append(f"| {robot} | {'on' if stab == 'start' else 'off'} | {adj} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def sample_table(data: dict[str, Any]) -> str:
    """A random sample of pushes (`sweep --samples`): how many fell, the falls (instant, direction, point) and the
    survivors' largest slip."""
    rows = data["rows"]
    fell = sorted((r for r in rows if r.get("status") == "fell" or r.get("fell")), key=lambda r: float(r["pushtick"]))
    ok = [r for r in rows if r.get("status") == "ok"]
    slip = max((float(r.get("walk.max_foot_slip_m") or 0.0) for r in ok), default=math.nan)
    forces = sorted({float(r["force"]) for r in rows})
    out = [f"{len(rows)} pushes of {', '.join(f'{f:g}' for f in forces)} N: {len(fell)} fell; the survivors' largest "
           f"slip {100 * slip:.2f} cm", "", "| fell: tick | direction | point |", "|---|---|---|"]
    out += [f"| {float(r['pushtick']):g} | {float(r['angle']):g}° | {r.get('point', 'chest')} |" for r in fell]
    return "\n".join(out)


def plan_table(data: dict[str, Any]) -> str:
    """Unpushed walks of other plans: per step length and timing, whether the walk went on to its end (its
    largest foot slip, cm) or fell (when, s)."""
    rows = data["rows"]
    timings = sorted({(float(r["single_support"]), float(r["double_support"])) for r in rows})
    lengths = sorted({float(r["step_length"]) for r in rows})
    cell = {(float(r["step_length"]), float(r["single_support"]), float(r["double_support"])): r for r in rows}
    out = ["cells: 'ok' and the largest foot slip (cm), or 'fell' and when (s from the start)", "",
           "| step (m) | " + " | ".join(f"{ss:g} s + {ds:g} s" for ss, ds in timings) + " |",
           "|" + "---|" * (1 + len(timings))]
    for sl in lengths:
        cells = []
        for ss, ds in timings:
            r = cell.get((sl, ss, ds))
            if r is None:
                cells.append("")
            elif r.get("status") == "fell" or r.get("fell"):
                cells.append(f"**fell** {float(r['sim_time_s']):.1f}")
            else:
                cells.append(f"ok {100 * float(r['walk.max_foot_slip_m']):.1f}")
        out.append(f"| {sl:g} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def body(sec: Section, data: Any, text: str | None) -> str:
    if sec.module is not None and data is not None:
        return importlib.import_module(f"benchmarks.{sec.module}").table(data).rstrip("\n")
    if sec.stem.startswith("push-map") and data is not None:
        return sample_table(data) if data.get("sweep", {}).get("samples") else push_table(data)
    if sec.stem.startswith("walk-plans") and data is not None:
        return plan_table(data)
    if text is not None:
        return text.rstrip("\n")
    return json.dumps(data, indent=1)[:4000]


def section(sec: Section) -> str:
    data, text = _load(sec.stem)
    files = ", ".join(f"`benchmarks/results/{p.name}`" for p in sorted(RESULTS.glob(f"{sec.stem}.*")))
    return "\n".join([f"## {sec.title}", "", f"What: {sec.what}.", "",
                      f"- measured: {where_and_when(sec.stem, data, text)}",
                      f"- command: `{sec.command}`" if not sec.command.startswith("(") else "- command: in the file",
                      f"- files: {files}", "", "```text", body(sec, data, text), "```", ""])


def render() -> str:
    stems = {s.stem for s in SECTIONS}
    extra = sorted({p.stem for p in RESULTS.iterdir() if p.suffix in (".json", ".txt")} - stems)
    secs = [s for s in SECTIONS if any(RESULTS.glob(f"{s.stem}.*"))]
    secs += [Section(stem, stem, "a results file without a section in benchmarks/report.py", "(see the file)")
             for stem in extra]
    head = ["# Measurements", "",
            "Generated by `python -m benchmarks.report` from `benchmarks/results/` (edit those, or the benchmarks, "
            "not this file: `tests/test_results_doc.py` checks it is what the command writes). Each section says",
            "what was measured, when and on what machine, the command that measured it, and its table as the",
            "benchmark printed it. Timings on a shared 2-core VM move by tens of percent from run to run: compare",
            "figures of one section, taken on one machine, rather than across sections.", "",
            "| section | measured |", "|---|---|"]
    for s in secs:
        data, text = _load(s.stem)
        anchor = re.sub(r"[^a-z0-9 -]", "", s.title.lower()).replace(" ", "-")
        date = re.search(r"20\d\d-\d\d-\d\d(T[\d:]+)?", where_and_when(s.stem, data, text))
        head.append(f"| [{s.title}](#{anchor}) | {date.group(0).replace('T', ' ') if date else 'not recorded'} |")
    return "\n".join(head + [""] + [section(s) for s in secs]).rstrip("\n") + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--check", action="store_true", help="exit 1 if docs/results.md differs from what is generated")
    a = p.parse_args(argv)
    text = render()
    if a.check:
        same = DOC.is_file() and DOC.read_text() == text
        print("docs/results.md is up to date" if same else "docs/results.md differs: run python -m benchmarks.report")
        return 0 if same else 1
    DOC.write_text(text)
    print(f"wrote {DOC.relative_to(ROOT)} ({text.count(chr(10))} lines)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
