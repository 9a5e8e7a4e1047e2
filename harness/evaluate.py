"""``python -m harness.evaluate``: run controllers over seeded worlds and write a results folder.

With no arguments: the paper's two suites (Figs. 7 and 8), five seeds each, the default controller on
the MuJoCo plant, and a summary table, in about 10 s. See ``--help`` and the README.

Bad input (an unknown suite or controller, a malformed seed range, an unreadable or invalid scenario
file, an output folder holding another configuration's run) exits with status 2 and one line on stderr,
before anything is written. An exception inside one episode becomes that episode's ``error`` row.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as _dt
import hashlib
import json
import math
import os
import pathlib
import platform
import subprocess
import sys
import time
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from multiprocessing import get_context

from harness import THREAD_VARIABLES
from harness.controllers import ControllerSpecError, check_controller, default_controller
from harness.episode import EpisodeSpec, run_episode
from harness.plant import PlantConfig, plant_names
from harness.results import RUN_JSON, EpisodeLog, format_table, row_key, summarize, write_atomic, write_summaries
from harness.scenario import Scenario, ScenarioError, load_scenario
from harness.sonar import SonarNoise

DEFAULT_SUITES = ("paper-multi", "paper-single")
DEFAULT_SEEDS = "0-4"
REPO_ROOT = pathlib.Path(__file__).resolve().parents[1]
MAX_SEEDS = 1_000_000


class UsageError(Exception):
    """Bad input from the command line: one line on stderr, exit status 2, nothing written."""


def parse_seeds(text: str) -> list[int]:
    """``0-99``, ``7``, ``0,3,10-19`` -> sorted unique seeds."""
    seeds: set[int] = set()
    for part in text.split(","):
        part = part.strip()
        lo, sep, hi = part.partition("-")
        try:
            start = int(lo)
            stop = int(hi) if sep else start
        except ValueError:
            raise UsageError(
                f"--seeds {text!r}: {part!r} is not a seed or a range; write e.g. 0-99 or 0,3,10-19") from None
        if start < 0 or stop < 0:
            raise UsageError(f"--seeds {text!r}: seeds are non-negative integers")
        if stop < start:
            raise UsageError(f"--seeds {text!r}: the range {part!r} goes down; write {stop}-{start}")
        if stop - start + len(seeds) >= MAX_SEEDS:
            raise UsageError(f"--seeds {text!r}: more than {MAX_SEEDS} seeds; split the sweep")
        seeds.update(range(start, stop + 1))
    return sorted(seeds)


@dataclass(frozen=True)
class Plan:
    """The episodes of one command, in a fixed order (the summary follows it, whatever the workers do)."""

    episodes: list[tuple[str, int, str, str, Scenario | None]]  # suite, seed, controller, plant, file scenario
    plant_config: PlantConfig
    time_limit_s: float | None
    current_mps: tuple[float, float] | None = None  # --current: replaces every world's water velocity

    def settings(self) -> dict:
        """The configuration a folder holds (run.json's, and what a resume must match)."""
        return {"plant_config": dataclasses.asdict(self.plant_config), "time_limit_s": self.time_limit_s,
                "current_mps": None if self.current_mps is None else list(self.current_mps)}

    def fingerprint(self) -> str:
        """What must match for a folder to be resumed: the configuration, not the episode list."""
        settings = self.settings()
        if settings["current_mps"] is None:  # left out, so folders made before --current still resume
            del settings["current_mps"]
        text = json.dumps(settings, sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def suite_scenario_name(suite: str, seed: int) -> str:
    """The name ``harness.suites.make_scenario`` gives a suite's world (a test holds them equal)."""
    return f"{suite}-{seed}"


def _episode_key(item) -> tuple:
    suite, seed, controller, plant, scenario = item
    name = scenario.name if scenario is not None else suite_scenario_name(suite, seed)
    return (suite, name, seed, controller, plant)


def _run_one(item, plant_config: PlantConfig, time_limit_s: float | None, outputs=None,
             current_mps: tuple[float, float] | None = None) -> dict:
    """Worker body: build the world (suite worlds are generated here, in parallel) and run it.

    ``outputs`` (a ``harness.recording.EpisodeOutputs``, only with --rerun/--figures) records the episode
    and writes its .rrd/.png after the row is final; without it no recorder exists at all.
    """
    suite, seed, controller, plant, scenario = item
    setup_start = time.perf_counter()
    if scenario is None:
        from harness.suites import make_scenario

        try:
            scenario = make_scenario(suite, seed)
        except Exception as exc:  # a world that cannot be generated is this episode's error
            return {"suite": suite, "scenario": suite_scenario_name(suite, seed), "seed": seed,
                    "controller": controller, "plant": plant, "outcome": "error", "success": False, "collision": False,
                    "time_to_goal_s": None, "error": f"{type(exc).__name__}: {exc}", "wall_time_s": 0.0}
    elif scenario.reference_path_m is None:
        scenario = _with_reference_path(scenario)
    if current_mps is not None:
        scenario = dataclasses.replace(scenario, current_mps=current_mps)
    spec = EpisodeSpec(suite=suite, scenario=scenario, seed=seed, controller=controller, plant=plant,
                       plant_config=plant_config, time_limit_s=time_limit_s)
    setup = time.perf_counter() - setup_start
    recorder = outputs.recorder(spec) if outputs is not None else None
    row = run_episode(spec, recorder)
    if recorder is not None:
        recorder.close(row)  # after the row's wall time: recordings never change a result
    row["world_setup_s"] = setup  # generating the world and its reference path, before the episode
    row["wall_time_s"] += setup
    return row


def _with_reference_path(scenario: Scenario) -> Scenario:
    from harness.feasibility import shortest_feasible_path
    from harness.suites import DESIGN_TURN_RADIUS_M

    found = shortest_feasible_path(scenario, turn_radius_m=DESIGN_TURN_RADIUS_M)
    return dataclasses.replace(scenario, reference_path_m=found.length_m if found else None)


def _worker_init() -> None:
    """One thread per worker: MuJoCo is single-threaded; BLAS threads were pinned through the environment
    the workers inherit (they load numpy before this runs); OpenCV's pool is pinned here."""
    try:
        import cv2

        cv2.setNumThreads(1)
    except ImportError:
        pass


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m harness.evaluate",
        description="Evaluate obstacle-avoidance controllers over seeded worlds on the MuJoCo hull or the "
                    "ideal Dubins plant, and write a results folder (episodes.jsonl, summary.json/.csv, run.json).",
    )
    p.add_argument("--suite", action="append", metavar="NAME",
                   help="a registered suite (repeatable); default: paper-multi and paper-single unless "
                        "--scenario is given. --list shows the suites")
    p.add_argument("--scenario", action="append", metavar="FILE", type=pathlib.Path,
                   help="a scenario JSON file (repeatable); its suite name in the results is 'file'")
    p.add_argument("--seeds", default=DEFAULT_SEEDS, metavar="SPEC",
                   help=f"seeds: a range 0-99, a list 0,3,10-19 (default {DEFAULT_SEEDS}). A suite's seed picks "
                        "its world and the sensor noise; a scenario file's seed picks the noise")
    p.add_argument("--controller", action="append", metavar="NAME",
                   help="a registered controller or a plug-in package.module:Factory (repeatable); "
                        "default: the paper's method")
    p.add_argument("--plant", action="append", choices=plant_names(),
                   help="mujoco (the physical hull) or dubins (the paper's ideal model); repeatable; default mujoco")
    p.add_argument("--workers", type=int, default=1, metavar="N",
                   help="local worker processes (default 1); with --backend ray, the CPUs of the local Ray "
                        "runtime it starts")
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local: worker processes on this machine; ray: tasks on a Ray runtime (pip install "
                        "-e '.[ray]'), local or a cluster given by --ray-address. Same rows either way")
    p.add_argument("--ray-address", metavar="ADDR",
                   help="a running Ray cluster to join (e.g. 10.0.0.5:6379 from `ray start --head`, or auto); "
                        "default with --backend ray: start a local Ray runtime")
    p.add_argument("--out", type=pathlib.Path, metavar="DIR",
                   help="results folder (default results/runs/<timestamp>); rerunning with the same --out "
                        "resumes: finished episodes are skipped")
    p.add_argument("--time-limit", type=float, metavar="S",
                   help="seconds of simulated time per episode (default: the scenario's, 60 s + 4 x the "
                        "straight-line distance at 1 m/s)")
    p.add_argument("--sonar-noise", metavar="SPEC",
                   help="the echo sounder's error model: 'ideal' (no error), or NAME=VALUE pairs separated by "
                        "commas over range_sigma_m, range_sigma_frac, outlier_rate, dropout_rate, "
                        "multipath_share, zero_share, starting from the defaults (0.05, 0.01, 0.05, 0.05, 0.6, "
                        "0.2); e.g. outlier_rate=0.2,dropout_rate=0.1. A scenario file's own sonar block still "
                        "sets the fields it names")
    p.add_argument("--current", metavar="VX,VY",
                   help="water current in m/s (world frame, east and north) for every world, replacing the "
                        "scenario's; e.g. 0,0.3 for 0.3 m/s northward, -0.3,0 against an eastward route. The Dubins "
                        "plant drifts with it")
    p.add_argument("--rerun", action="store_true",
                   help="write a Rerun recording per episode: <out>/rrd/<suite>-<seed>-<controller>-<plant>.rrd "
                        "(open with `rerun FILE.rrd`)")
    p.add_argument("--figures", action="store_true",
                   help="write a Fig. 7/8-style PNG per episode (<out>/figures/<same>.png) and a success/collision "
                        "chart of the run (<out>/figures/summary.png)")
    p.add_argument("--list", action="store_true", help="list the suites and controllers, then exit")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    return p


def _plan(args: argparse.Namespace) -> Plan:
    from harness.suites import suite_names

    if args.workers < 1:
        raise UsageError(f"--workers {args.workers}: give at least 1 worker process")
    if args.ray_address and args.backend != "ray":
        raise UsageError(f"--ray-address {args.ray_address}: only with --backend ray; add --backend ray")
    if args.backend == "ray":
        try:
            import ray  # noqa: F401
        except ImportError:
            raise UsageError("--backend ray: Ray is not installed; install it with pip install -e '.[ray]'") from None
    if args.time_limit is not None and not (args.time_limit > 0 and args.time_limit < 1e7):
        raise UsageError(f"--time-limit {args.time_limit}: give a positive number of seconds")
    seeds = parse_seeds(args.seeds)
    suites = args.suite or ([] if args.scenario else list(DEFAULT_SUITES))
    known = suite_names()
    for suite in suites:
        if suite not in known:
            raise UsageError(f"--suite {suite!r}: unknown suite; choose one of: {', '.join(known)}")
    files: list[Scenario] = []
    for path in args.scenario or []:
        try:
            files.append(load_scenario(path))
        except ScenarioError as exc:
            raise UsageError(f"--scenario: {exc}") from exc
        except OSError as exc:
            raise UsageError(f"--scenario {path}: cannot read it ({exc.strerror})") from exc
    names = [s.name for s in files]
    if len(set(names)) != len(names):
        raise UsageError(f"--scenario: two files share the scenario name {names!r}; give each a unique 'name'")
    controllers = args.controller or [default_controller()]
    for spec in controllers:
        try:
            check_controller(spec)
        except ControllerSpecError as exc:
            raise UsageError(f"--controller: {exc}") from exc
    plants = args.plant or ["mujoco"]
    items = []
    for suite in suites:
        items += [(suite, seed, c, p, None) for seed in seeds for c in controllers for p in plants]
    for scenario in files:
        items += [("file", seed, c, p, scenario) for seed in seeds for c in controllers for p in plants]
    plant_config = PlantConfig(noise=parse_sonar_noise(args.sonar_noise)) if args.sonar_noise is not None \
        else PlantConfig()
    current = parse_current(args.current) if args.current is not None else None
    return Plan(episodes=items, plant_config=plant_config, time_limit_s=args.time_limit, current_mps=current)


NOISE_FIELDS = ("range_sigma_m", "range_sigma_frac", "outlier_rate", "dropout_rate", "multipath_share", "zero_share")


def parse_sonar_noise(text: str) -> SonarNoise:
    """``ideal`` or ``name=value,...`` over ``SonarNoise``'s fields, from its defaults."""
    if text.strip() == "ideal":
        return SonarNoise.ideal()
    changes: dict[str, float] = {}
    for part in text.split(","):
        name, sep, value = (x.strip() for x in part.partition("="))
        name = {"range_sigma": "range_sigma_m"}.get(name, name)  # the scenario file's spelling
        if name == "ideal":
            raise UsageError(f"--sonar-noise {text!r}: 'ideal' stands alone; to start from it, give every field, "
                             "e.g. range_sigma_m=0,range_sigma_frac=0,outlier_rate=0.1,dropout_rate=0")
        if not sep or name not in NOISE_FIELDS:
            raise UsageError(f"--sonar-noise {text!r}: {part.strip()!r} is not NAME=VALUE with NAME one of "
                             f"{', '.join(NOISE_FIELDS)}; or give 'ideal'")
        if name in changes:
            raise UsageError(f"--sonar-noise {text!r}: {name} is given twice; give it once")
        try:
            changes[name] = float(value)
        except ValueError:
            raise UsageError(f"--sonar-noise {text!r}: {name}={value!r} is not a number") from None
    try:
        return SonarNoise(**changes)
    except ValueError as exc:
        raise UsageError(f"--sonar-noise {text!r}: {exc}") from None


MAX_CURRENT_MPS = 2.0  # twice the cruise speed: beyond it no controller can make headway


def parse_current(text: str) -> tuple[float, float]:
    parts = text.split(",")
    try:
        vx, vy = (float(v) for v in parts)
    except ValueError:
        raise UsageError(f"--current {text!r}: give two numbers VX,VY in m/s, e.g. 0,0.3") from None
    if not (math.isfinite(vx) and math.isfinite(vy)):
        raise UsageError(f"--current {text!r}: give finite numbers VX,VY in m/s, e.g. 0,0.3")
    speed = (vx * vx + vy * vy) ** 0.5
    if not speed <= MAX_CURRENT_MPS:
        raise UsageError(f"--current {text!r}: {speed:g} m/s is not a current up to {MAX_CURRENT_MPS:g} m/s "
                         "(the hull cruises at 1 m/s); give a smaller one")
    return (vx + 0.0, vy + 0.0)


def _versions() -> dict:
    """Installed versions, read from package metadata: importing rerun or cv2 just to ask costs a second."""
    from importlib import metadata

    out = {"python": platform.python_version()}
    for key, dist in (("mujoco", "mujoco"), ("dm_control", "dm-control"), ("numpy", "numpy"),
                      ("opencv", "opencv-python-headless"), ("rerun", "rerun-sdk"), ("ray", "ray")):
        try:
            out[key] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[key] = None
    return out


def _git_commit() -> dict:
    def git(*args):
        return subprocess.run(["git", *args], cwd=REPO_ROOT, capture_output=True, text=True, timeout=10)

    try:
        head = git("rev-parse", "HEAD")
        dirty = git("status", "--porcelain", "--untracked-files=no")
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": head.stdout.strip() or None, "dirty": bool(dirty.stdout.strip())}


def _prepare_folder(args: argparse.Namespace, plan: Plan) -> pathlib.Path:
    out = args.out or REPO_ROOT / "results" / "runs" / _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    run_json = out / RUN_JSON
    if run_json.exists():
        try:
            previous = json.loads(run_json.read_text())
        except (OSError, ValueError) as exc:
            raise UsageError(f"--out {out}: its {RUN_JSON} is unreadable ({exc}); choose another folder") from exc
        if previous.get("fingerprint") != plan.fingerprint():
            raise UsageError(f"--out {out}: it holds a run with another configuration "
                             f"({_differences(previous, plan)}); choose another folder to keep both")
    elif out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    out.mkdir(parents=True, exist_ok=True)
    return out


def _scenario_files(out: pathlib.Path, plan: Plan) -> dict:
    """The file scenarios of this run and of earlier runs into the folder, by name: replay needs them
    whatever the directory it runs from and whatever has happened to the files since."""
    known = {}
    try:
        known = json.loads((out / RUN_JSON).read_text())["configuration"].get("scenario_files") or {}
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        pass
    for item in plan.episodes:
        if item[4] is not None:
            known[item[4].name] = item[4].to_json()
    return known


def _differences(previous: dict, plan: Plan) -> str:
    """Which setting differs from a folder's run.json, as 'name: stored -> given'."""
    def flat(value, prefix=""):
        if isinstance(value, dict):
            return {k2: v2 for k, v in value.items() for k2, v2 in flat(v, f"{prefix}{k}.").items()}
        return {prefix[:-1]: value}

    stored = flat(json.loads(json.dumps(previous.get("configuration", {}), default=repr)))
    given = flat(json.loads(json.dumps(plan.settings(), default=repr)))
    diffs = [f"{k}: {stored.get(k)!r} there, {given[k]!r} now" for k in sorted(given) if stored.get(k) != given[k]]
    return "; ".join(diffs[:3]) if diffs else "the plant's defaults changed since it was made"


def _write_run_json(out: pathlib.Path, argv: Sequence[str], plan: Plan, resumed: int) -> None:
    info = {
        "command": ["python", "-m", "harness.evaluate", *argv],
        "fingerprint": plan.fingerprint(),
        "episodes_planned": len(plan.episodes),
        "episodes_found_on_start": resumed,
        "configuration": {
            **plan.settings(),
            "scenario_files": _scenario_files(out, plan),
            "suites": sorted({e[0] for e in plan.episodes}),
            "controllers": sorted({e[2] for e in plan.episodes}),
            "plants": sorted({e[3] for e in plan.episodes}),
            "seeds": sorted({e[1] for e in plan.episodes}),
        },
        "versions": _versions(),
        "git": _git_commit(),
        "machine": {"platform": platform.platform(), "cpus": os.cpu_count(), "node": platform.node()},
        "started": _dt.datetime.now().isoformat(timespec="seconds"),
    }
    write_atomic(out / RUN_JSON, json.dumps(info, indent=2, default=repr) + "\n")


class _Progress:
    def __init__(self, total: int, quiet: bool) -> None:
        self.total, self.done, self.quiet = total, 0, quiet
        self.start = time.perf_counter()

    def update(self, row: dict) -> None:
        self.done += 1
        if self.quiet:
            return
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.done * (self.total - self.done)
        width = len(str(self.total))
        sim = row.get("sim_time_s")
        print(f"[{self.done:>{width}}/{self.total}] {row['suite']} seed {row['seed']} {row['controller']}/"
              f"{row['plant']}: {row['outcome']}" + (f" after {sim:.0f} s" if sim is not None else "")
              + f" ({row.get('wall_time_s', 0.0):.1f} s wall, ETA {eta:.0f} s)", file=sys.stderr, flush=True)


def normalise_argv(argv: Sequence[str]) -> list[str]:
    """``--current -0.3,0`` -> ``--current=-0.3,0``: argparse takes a value starting with '-' for an option."""
    out, items = [], list(argv)
    for i, arg in enumerate(items):
        if i and items[i - 1] == "--current" and arg.startswith("-"):
            out[-1] = f"--current={arg}"
        else:
            out.append(arg)
    return out


def run(argv: Sequence[str]) -> int:
    args = build_parser().parse_args(normalise_argv(argv))
    if args.list:
        from harness.controllers import controller_names
        from harness.suites import suite_names

        print("suites:      " + ", ".join(suite_names()))
        print("controllers: " + ", ".join(controller_names()) + " (or a plug-in package.module:Factory)")
        print("plants:      " + ", ".join(plant_names()))
        return 0
    plan = _plan(args)
    out = _prepare_folder(args, plan)
    log = EpisodeLog(out)
    done = log.done_keys()
    keys = [_episode_key(item) for item in plan.episodes]
    todo = [item for item, key in zip(plan.episodes, keys, strict=True) if key not in done]
    _write_run_json(out, argv, plan, resumed=len(plan.episodes) - len(todo))
    if not args.quiet:
        where = f"Ray at {args.ray_address}" if args.ray_address else f"{args.workers} worker(s)"
        if args.backend == "ray" and not args.ray_address:
            where = f"a local Ray runtime of {args.workers} CPU(s)"
        print(f"{len(plan.episodes)} episodes ({len(plan.episodes) - len(todo)} already in {out}), {where}",
              file=sys.stderr)
    progress = _Progress(len(todo), args.quiet)
    outputs = None
    if args.rerun or args.figures:
        from harness.recording import EpisodeOutputs

        outputs = EpisodeOutputs(out, rerun=args.rerun, figures=args.figures)
    try:
        if args.backend == "ray":
            _run_ray(todo, plan, args.workers, args.ray_address, log, progress, outputs)
        elif args.workers == 1 or len(todo) <= 1:
            for item in todo:
                row = _run_one(item, plan.plant_config, plan.time_limit_s, outputs, plan.current_mps)
                log.append(row)
                progress.update(row)
        else:
            _run_pool(todo, plan, args.workers, log, progress, outputs)
    except KeyboardInterrupt:
        print(f"\ninterrupted: {len(log.rows)} episodes are saved in {out}; rerun the same command with "
              f"--out {out} to finish", file=sys.stderr)
        return 130
    order = {key: i for i, key in enumerate(keys)}
    rows = sorted((r for r in log.rows if row_key(r) in order), key=lambda r: order[row_key(r)])
    summary = summarize(rows)
    write_summaries(out, summary)
    if args.figures:
        from harness.figures import summary_chart

        summary_chart(summary, out / "figures" / "summary.png")
    print(format_table(summary))
    errors = [r for r in rows if r["outcome"] == "error"]
    if errors:
        print(f"{len(errors)} episode(s) ended in an error, e.g. {errors[0]['suite']} seed {errors[0]['seed']}: "
              f"{errors[0]['error']}", file=sys.stderr)
    print(f"results: {out}")
    return 0


def _run_pool(todo, plan: Plan, workers: int, log: EpisodeLog, progress: _Progress, outputs=None) -> None:
    for var in THREAD_VARIABLES:  # inherited by the workers, which load BLAS after they start
        os.environ[var] = "1"
    context = get_context("forkserver")
    shared = (plan.plant_config, plan.time_limit_s, outputs, plan.current_mps)
    with ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_worker_init) as pool:
        pending = set()
        queue = iter(todo)
        for item in queue:  # keep twice as many in flight as workers: no idle core, little lost on a kill
            pending.add(pool.submit(_run_one, item, *shared))
            if len(pending) >= 2 * workers:
                break
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                row = future.result()
                log.append(row)
                progress.update(row)
                nxt = next(queue, None)
                if nxt is not None:
                    pending.add(pool.submit(_run_one, nxt, *shared))


def _run_ray(todo, plan: Plan, workers: int, address: str | None, log: EpisodeLog, progress: _Progress,
             outputs=None) -> None:
    """The same episodes as Ray tasks; rows stream back into the same resumable log as they finish.

    An episode is a pure function of its inputs, so a row computed on any node equals the local one (wall
    time aside). Workers run one thread each, as local workers do.
    """
    import logging

    import ray

    started = not ray.is_initialized()
    if started:
        ray.init(address=address, num_cpus=None if address else workers, include_dashboard=False,
                 log_to_driver=False, logging_level=logging.WARNING,
                 runtime_env={"env_vars": dict.fromkeys(THREAD_VARIABLES, "1")})
    try:
        task = ray.remote(num_cpus=1)(_run_one)
        in_flight = 2 * max(1, int(ray.cluster_resources().get("CPU", workers)))
        queue = iter(todo)
        pending = []
        for item in queue:
            pending.append(task.remote(item, plan.plant_config, plan.time_limit_s, outputs, plan.current_mps))
            if len(pending) >= in_flight:
                break
        while pending:
            finished, pending = ray.wait(pending, num_returns=1)
            row = ray.get(finished[0])
            log.append(row)
            progress.update(row)
            nxt = next(queue, None)
            if nxt is not None:
                pending.append(task.remote(nxt, plan.plant_config, plan.time_limit_s, outputs, plan.current_mps))
    finally:
        if started:
            ray.shutdown()


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        return run(argv)
    except UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
