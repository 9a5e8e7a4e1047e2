"""Closed-loop cost against bare physics: ``python -m harness.bench`` (or ``... closed_loop``).

One world of 40 obstacles, the same simulated seconds for each stage, all on the same trajectory:

(a) physics only: ``mj_step`` over the compiled world, replaying the thrust of run (c);
(b) the MuJoCo plant (sonar pings with noise, low-level loops, contact bookkeeping), replaying the
    yaw-rate and speed commands of run (c);
(c) the full closed loop with a controller (default ``paper``: mapping, NFC, safe controller);
(d) (c) with Rerun logging, the recording written at the end.

Prints steps/s and real-time factors (medians over repeats) and each stage's ratio to (a) (the median of
its per-repeat ratios to that repeat's (a)), then ``closed_loop_over_physics=<median per-repeat ratio of
(c) to (a)>``. Then the same per control decision: physics, what the plant adds, what the controller adds
(and its decisions' median and tail, timed in the untimed first run), and what a target ratio would leave the
controller (``decision_budget_us``): the figure that says whether a target can be met by harness work at all.
Then a real sweep of the paper suites against bare physics on its worlds (``harness.bench.sweep_cost``) and
``sweep_over_physics=<ratio>``. Times are CPU times by default.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import pathlib
import statistics
import tempfile
import time

import numpy as np

from avoidance.interface import Task, controller_telemetry
from harness.bench.plant import physics_only
from harness.runs.controllers import resolve_controller
from harness.runs.episode import EpisodeSpec, episode_streams
from harness.runs.sweep import worker_init
from harness.sim.acoustic_sounder import SONAR_MODELS
from harness.sim.plant import PlantConfig
from harness.sim.vehicle import make_plant
from harness.worlds.scenario import Box, Cylinder, Scenario

SEED = 0


def forty_obstacle_world(seed: int = SEED) -> Scenario:
    """40 obstacles (cylinders and boxes, 1-4 m) scattered over a 200 m mission, 8 m of water between any
    two (the suites' fairness rule), so the controller maps, avoids and plans all the way."""
    rng = np.random.default_rng(seed)
    placed: list[tuple[float, float, float]] = []
    obstacles = []
    while len(obstacles) < 40:
        x, y, r = float(rng.uniform(20, 190)), float(rng.uniform(-35, 35)), float(rng.uniform(0.5, 2.0))
        if any(math.hypot(x - px, y - py) < r + pr + 8.0 for px, py, pr in placed):
            continue
        placed.append((x, y, r))
        if len(obstacles) % 2:
            obstacles.append(Cylinder(center=(x, y), radius=r))
        else:
            obstacles.append(Box(center=(x, y), size=(2 * r, 1.4 * r), yaw=float(rng.uniform(0, math.pi))))
    return Scenario(name="bench-40", start=(0.0, 0.0, 0.0), goal=(260.0, 0.0), obstacles=tuple(obstacles),
                    time_limit_s=10_000.0)


def _task(scenario: Scenario, plant, config: PlantConfig) -> Task:
    return Task(scenario.start[0], scenario.start[1], scenario.start[2], scenario.goal[0], scenario.goal[1],
                scenario.goal_radius_m, scenario.effective_time_limit_s, config.ctrl_dt_s, plant.vehicle, config.sonar)


TARGET = 0.7  # issue 17: the closed loop at >= 0.7x bare physics


def decision_budget_us(physics_us: float, plant_us: float, target: float = TARGET) -> tuple[float, float]:
    """What a closed-loop ratio of ``target`` leaves the controller per decision [us]: with this plant
    (``plant_us``: physics and plant per decision, stage (b)) and with a plant that costs nothing beyond the
    physics (``physics_us``, stage (a)). Negative: the target is out of reach whatever the controller."""
    allowed = physics_us / target  # the whole decision's time at the target ratio
    return allowed - plant_us, allowed - physics_us


def closed_loop(scenario: Scenario, config: PlantConfig, controller: str, n_ctrl: int, recorder=None,
                record: bool = False, clock=time.process_time, decision_s: list | None = None):
    """Run (c) or (d); returns (seconds, physics steps, commands, thrust rows).

    ``record`` keeps the commands and the thrust of every loop step, for (a) and (b) to replay; the
    timed runs leave it off, as ``harness.evaluate`` does. ``decision_s``: a list to append each
    decision's time to (``ctrl.step`` alone, ``time.perf_counter``).
    """
    streams = episode_streams(SEED)
    plant = make_plant("mujoco", scenario, config, streams["sonar"])
    task = _task(scenario, plant, config)
    ctrl = resolve_controller(controller)()
    ctrl.reset(task, streams["controller"])
    commands: list = []
    thrust: list = []
    if record:
        plant.thrust_log = thrust
    if recorder is not None:
        recorder.begin(EpisodeSpec("bench", scenario, SEED, controller), plant, task)
    start = clock()
    obs = plant.observe()
    for _ in range(n_ctrl):
        if decision_s is not None:
            t0 = time.perf_counter()
            command = ctrl.step(obs)
            decision_s.append(time.perf_counter() - t0)
        else:
            command = ctrl.step(obs)
        telemetry = controller_telemetry(ctrl)
        plant.apply(command)
        plant.advance()
        obs = plant.observe()
        if recorder is not None:
            recorder.step(obs, command, telemetry, plant)
        if record:
            commands.append(command)
    if recorder is not None:
        row = {"suite": "bench", "scenario": scenario.name, "seed": SEED, "controller": controller,
               "plant": "mujoco", "outcome": "timeout", "valid_returns": plant.valid_returns}
        recorder.end(row, plant)
        recorder.close(row)
    return clock() - start, n_ctrl * plant.steps_per_ctrl, commands, np.array(thrust)


def plant_replay(scenario: Scenario, config: PlantConfig, commands, clock=time.process_time) -> tuple[float, int]:
    plant = make_plant("mujoco", scenario, config, episode_streams(SEED)["sonar"])
    start = clock()
    for command in commands:
        plant.observe()
        plant.apply(command)
        plant.advance()
    return clock() - start, len(commands) * plant.steps_per_ctrl


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m harness.bench", description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="repeats, interleaved; medians printed (7)")
    parser.add_argument("--seconds", type=float, default=150.0, help="simulated seconds per stage (150)")
    parser.add_argument("--controller", default="paper", help="controller of (c) and (d) (paper)")
    parser.add_argument("--no-rerun", action="store_true", help="skip stage (d)")
    parser.add_argument("--physics-dt-ms", type=float, help="physics step in ms (default: the plant's)")
    parser.add_argument("--sonar-model", choices=SONAR_MODELS, default="geometric",
                        help="the echo sounder of (b)-(d) (default geometric; acoustic: issue 15's target >= 0.4)")
    parser.add_argument("--clock", choices=("cpu", "wall"), default="cpu",
                        help="cpu: process CPU time (default: a shared machine's load inflates it less); wall")
    parser.add_argument("--sweep-seeds", default="0-9",
                        help="seeds of each paper suite for the sweep_over_physics line (0-9); 'none' skips it")
    args = parser.parse_args(argv)
    clock = time.process_time if args.clock == "cpu" else time.perf_counter
    worker_init()  # one OpenCV thread, as in a sweep worker
    scenario, config = forty_obstacle_world(), PlantConfig(sonar_model=args.sonar_model)
    if args.physics_dt_ms is not None:
        water = dataclasses.replace(config.water, physics_dt_s=args.physics_dt_ms / 1e3)
        config = dataclasses.replace(config, water=water)
    n_ctrl = round(args.seconds / config.ctrl_dt_s)
    decisions: list[float] = []
    _, _, commands, thrust = closed_loop(scenario, config, args.controller, n_ctrl, record=True,
                                         decision_s=decisions)  # to replay
    rates: dict[str, list[float]] = {"a": [], "b": [], "c": [], "d": []}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeats):
            for stage, run in (("a", lambda: physics_only(scenario, config, thrust, clock)),
                               ("b", lambda: plant_replay(scenario, config, commands, clock)),
                               ("c", lambda: closed_loop(scenario, config, args.controller, n_ctrl, clock=clock)[:2])):
                wall, steps = run()
                rates[stage].append(steps / wall)
            if not args.no_rerun:
                from harness.review.outputs import EpisodeRecorder

                recorder = EpisodeRecorder(pathlib.Path(tmp) / f"bench-{k}.rrd", None)
                wall, steps = closed_loop(scenario, config, args.controller, n_ctrl, recorder, clock=clock)[:2]
                rates["d"].append(steps / wall)
        size = (pathlib.Path(tmp) / "bench-0.rrd").stat().st_size if not args.no_rerun else None
    dt = config.water.physics_dt_s
    med = {k: statistics.median(v) for k, v in rates.items() if v}
    # Ratios pair each stage with the (a) of its own repeat: this machine's speed drifts by tens of per
    # cent over seconds, and a drift between repeats cancels in a pair but not in a ratio of medians.
    ratio = {k: statistics.median(r / a for r, a in zip(v, rates["a"], strict=True)) for k, v in rates.items() if v}
    print(f"world: {len(scenario.obstacles)} obstacles, physics dt {dt * 1e3:g} ms, control {config.ctrl_dt_s * 1e3:g} "
          f"ms, ping {config.sonar.ping_hz:g} Hz, {config.sonar_model} sounder; {args.seconds:g} s simulated per "
          f"stage, median of {args.repeats}")
    names = {"a": "(a) physics only", "b": "(b) MuJoCo plant", "c": f"(c) closed loop ({args.controller})",
             "d": "(d) (c) + Rerun logging"}
    for key, rate in med.items():
        print(f"{names[key]:<28} {rate:10.0f} steps/s   real-time x{rate * dt:6.0f}   "
              f"ratio to (a) {ratio[key]:.3f}")
    if size is not None:
        print(f"one recording of {args.seconds:g} s: {size / 1e6:.2f} MB")
    # Per control decision: each stage's time for one control step, paired per repeat as the ratios are.
    steps = round(config.ctrl_dt_s / dt)
    per = {k: [steps / r * 1e6 for r in v] for k, v in rates.items() if v}
    physics_us = statistics.median(per["a"])
    plant_us = statistics.median(b - a for a, b in zip(per["a"], per["b"], strict=True))
    ctrl_us = statistics.median(c - b for b, c in zip(per["b"], per["c"], strict=True))
    budget, free_plant = decision_budget_us(physics_us, physics_us + plant_us)
    times = sorted(decisions)
    heavy = [x for x in times if x > 100e-6]  # the plans and mapping batches
    print(f"per decision ({config.ctrl_dt_s * 1e3:g} ms simulated): physics {physics_us:.0f} us, plant +{plant_us:.0f} "
          f"us, controller ({args.controller}) +{ctrl_us:.0f} us (its decisions alone: median "
          f"{statistics.median(times) * 1e6:.0f} us, mean {statistics.fmean(times) * 1e6:.0f}, p99 "
          f"{times[int(0.99 * (len(times) - 1))] * 1e6:.0f}; the {len(heavy)} over 100 us hold "
          f"{100 * sum(heavy) / sum(times):.0f} % of their time)")
    print(f"closed_loop_over_physics >= {TARGET:g} leaves the controller {budget:.0f} us a decision with this plant, "
          f"{free_plant:.0f} us with a plant costing nothing beyond the physics")
    print(f"closed_loop_over_physics={ratio['c']:.3f}")
    if args.sweep_seeds != "none":
        from harness.bench.sweep_cost import print_result, sweep_over_physics

        if config != PlantConfig():
            print("sweep_over_physics: the sweep runs the plant's defaults; leave --physics-dt-ms and --sonar-model "
                  "out for it")
        else:
            print_result(sweep_over_physics(args.sweep_seeds, 2, args.controller))
    return 0
