"""What prediction is worth, with the whole tank: the causal laws, tuned, against the non-causal
optimum on the same realisations.

The study (``wave-ocp`` has no command for it; ``make prediction`` or
``python -m wave_actuator_ocp.studies.prediction OUT``):

1. **Tuning** (:func:`simulation.tuning.tune_policy`): the paper rule (the spring alone), the
   check valves (cracking pressures and spring), latching (release pressure and spring) and
   pressure-lead feedback (set pressures, lead and spring), each over the tuning realisations
   (seeds ``tune_seeds``, ``tune_duration_s`` each). They are not the evaluation seeds, so no
   law is scored on the waves it was tuned on.
2. **Evaluation**: every tuned law in every evaluation realisation (seeds ``seeds``,
   ``duration_s`` after the ramp), the mean speed with surge ± its standard error, the capture
   width; and, from the best tuned law of each realisation, the non-causal optimum (perfect
   knowledge of that realisation's waves; :mod:`ocp.noncausal_tank`), its relaxed value beside
   it.
3. **Like for like**: on each realisation, the difference of two runs' speed series sample by
   sample (the same waves in both), its mean ± standard error (:func:`simulation.irregular.
   mean_and_stderr` on the difference series), and over the realisations the mean of the
   per-realisation means ± the standard error of that mean.

Every run is one JSON file in ``OUT/runs/`` written atomically; a run already there is not
repeated (the study resumes after an interruption; a file from other settings is refused).
``OUT/prediction.json`` holds every figure, ``OUT/prediction.md`` the tables and
``OUT/prediction.png`` the speeds with their error bars.
"""
from __future__ import annotations

import json
import math
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from wave_actuator_ocp.models.errors import InputError, require_range

#: The laws compared, in the table's order.
LAWS = ("paper-rule", "check-valve", "latching", "pressure-lead")
NON_CAUSAL = "non-causal"
SAMPLE_DT_S = 0.05  #: spacing of the speed samples compared like for like, s


@dataclass(frozen=True)
class PredictionSettings:
    """The study's sea, realisations and tuning effort (SI units)."""

    hm0_m: float = 1.0
    tp_s: float = 4.0
    gamma: float = 3.3
    seeds: tuple[int, ...] = (7, 8, 9)
    duration_s: float = 1200.0
    tune_seeds: tuple[int, ...] = (101, 102)
    tune_duration_s: float = 300.0
    max_evals: int = 30
    speed_m_s: float = 0.3
    ramp_s: float = 20.0
    non_causal: bool = True
    laws: tuple[str, ...] = field(default=LAWS)

    def __post_init__(self) -> None:
        require_range("hm0_m", self.hm0_m, 0.05, 10.0, unit="m")
        require_range("tp_s", self.tp_s, 1.0, 25.0, unit="s")
        require_range("gamma", self.gamma, 1.0, 7.0, unit="-")
        require_range("duration_s", self.duration_s, 10.0, 7200.0, unit="s")
        require_range("tune_duration_s", self.tune_duration_s, 10.0, 3600.0, unit="s")
        require_range("max_evals", self.max_evals, 1, 1000, unit="-")
        require_range("speed_m_s", self.speed_m_s, 0.0, 5.0, unit="m/s")
        require_range("ramp_s", self.ramp_s, 0.0, 600.0, unit="s")
        for name, seeds in (("seeds", self.seeds), ("tune_seeds", self.tune_seeds)):
            if not seeds or len(set(seeds)) != len(seeds) or \
                    any(not isinstance(s, int) or not 0 <= s < 2**31 for s in seeds):
                raise InputError(name, "distinct integers in [0, 2^31)", seeds)
        if set(self.seeds) & set(self.tune_seeds):
            raise InputError("tune_seeds", "none of the evaluation seeds", self.tune_seeds)
        from wave_actuator_ocp.simulation.laws import LAWS as REGISTERED
        for name in self.laws:
            if name not in REGISTERED:
                raise InputError("laws", f"names of {', '.join(REGISTERED)}", name)


def _sea(st: PredictionSettings, seed: int, duration: float):
    from wave_actuator_ocp.models.spectra import SpectralSea
    return SpectralSea("jonswap", st.hm0_m, st.tp_s, gamma=st.gamma, seed=seed,
                       duration_s=duration)


def _write_json(path: Path, data: dict) -> None:
    from wave_actuator_ocp.result_dir import atomic_write
    atomic_write(path, json.dumps(data, indent=1, allow_nan=True) + "\n")


def _read_run(path: Path, settings: dict) -> dict | None:
    """A finished run's record, None if absent; InputError if it is from other settings."""
    if not path.exists():
        return None
    try:
        rec = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise InputError(str(path), "a run record of this study (JSON)", str(exc)) from None
    if not isinstance(rec, dict) or rec.get("settings") != settings:
        raise InputError(str(path), "a run of these settings (another study's folder?)",
                         "other settings")
    return rec


def _tune(st: PredictionSettings, name: str) -> dict:
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.simulation.tuning import tune_policy
    sea = _sea(st, st.tune_seeds[0], st.tune_duration_s)
    t0 = time.perf_counter()
    tr = tune_policy(Boat(), sea, name, count=len(st.tune_seeds),
                     duration_s=st.tune_duration_s, max_evals=st.max_evals,
                     speed=st.speed_m_s, ramp_s=st.ramp_s)
    seeds = [sea.seed + i for i in range(len(st.tune_seeds))]
    return {"law": name, **tr.as_dict(), "tuning_seeds": seeds,
            "wall_time_s": time.perf_counter() - t0}


def _policy_of(rec: dict):
    from wave_actuator_ocp.simulation.laws import Policy
    return Policy.make(rec["law"], rec["parameters"]), float(rec["c_t_N_per_m"])


def _speeds(res) -> np.ndarray:
    rec = res.t >= res.summary["record_start_s"] - 1e-9
    return np.asarray(res.outputs["speed"][rec], dtype=float)


def _evaluate(st: PredictionSettings, tuned: dict, seed: int) -> tuple[dict, np.ndarray]:
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.simulation.irregular_record import simulate_record
    policy, c_t = _policy_of(tuned)
    boat = Boat().with_tank(stiffness=c_t)
    res = simulate_record(boat, _sea(st, seed, st.duration_s), policy, speed=st.speed_m_s,
                          duration=st.duration_s, ramp_s=st.ramp_s, sample_dt=SAMPLE_DT_S)
    return _run_record(res.summary), _speeds(res)


def _run_record(s: dict) -> dict:
    keys = ("mean_speed_m_s", "mean_speed_stderr_m_s", "mean_speed_volume_balanced_m_s",
            "stored_volume_change_m3", "capture_width_m", "capture_width_ratio",
            "absorbed_power_W", "valve_switches", "wall_time_s")
    return {k: s.get(k) for k in keys} | {"energy_audit_error_rel":
                                          s["energy_audit"]["balance_error_rel"]}


def _non_causal(st: PredictionSettings, tuned: dict, seed: int) -> tuple[dict, np.ndarray]:
    from wave_actuator_ocp.models import Boat
    from wave_actuator_ocp.ocp.noncausal_tank import non_causal_tank
    policy, c_t = _policy_of(tuned)
    boat = Boat().with_tank(stiffness=c_t)
    nc = non_causal_tank(boat, _sea(st, seed, st.duration_s), policy, speed=st.speed_m_s,
                         duration=st.duration_s, ramp_s=st.ramp_s)
    rec = _run_record(nc.result.summary)
    d = nc.as_dict()
    rec.update(status=nc.status, success=bool(nc.success), start_law=tuned["law"],
               start_law_mean_speed_m_s=d["start_mean_speed_m_s"],
               relaxed_mean_thrust_N=d["relaxed_mean_thrust_N"],
               on_off_mean_thrust_N=d["on_off_mean_thrust_N"],
               start_mean_thrust_N=d["start_mean_thrust_N"],
               windows=d["windows"], windows_improved=d["windows_improved"],
               solves=d["solves"], chatter=d["chatter"], wall_time_s=nc.wall_time_s)
    return rec, _speeds(nc.result)


def _paired(a: np.ndarray, b: np.ndarray) -> tuple[float, float]:
    """Mean ± standard error of a - b sample by sample: two speed series over the same record
    at uniform (possibly different) spacings, the finer one taken at the coarser's times."""
    from wave_actuator_ocp.simulation.irregular import mean_and_stderr
    if a.size != b.size:
        n = min(a.size, b.size)
        grid = np.linspace(0.0, 1.0, n)
        a, b = (np.interp(grid, np.linspace(0.0, 1.0, x.size), x) for x in (a, b))
    m, se, _ = mean_and_stderr(a - b)
    return m, se


def _say(line: str) -> None:
    print(line, flush=True)


def run_prediction_study(out: str | Path, settings: PredictionSettings | None = None,
                         progress=_say, workers: int = 1) -> dict:
    """Run (or resume) the study into ``out`` (module text) on ``workers`` processes;
    returns prediction.json's data."""
    from .executors import open_executor
    st = settings or PredictionSettings()
    out = Path(out)
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    # a run's identity: every setting but whether the non-causal stage runs
    key = {k: v for k, v in json.loads(json.dumps(asdict(st))).items() if k != "non_causal"}
    t_start = time.perf_counter()

    def done(label: str, i: int, n: int) -> None:
        el = time.perf_counter() - t_start
        progress(f"[{i}/{n}] {label} ({el:.0f} s)")

    with open_executor(workers) as (ex, _):
        tuned: dict[str, dict] = {}
        todo = []
        for name in st.laws:
            rec = _read_run(runs / f"tune-{name}.json", key)
            if rec is None:
                todo.append(name)
            else:
                tuned[name] = rec
        futs = {name: ex.submit(_tune, st, name) for name in todo}
        for i, (name, fut) in enumerate(futs.items(), 1):
            rec = {"settings": key, **fut.result()}
            _write_json(runs / f"tune-{name}.json", rec)
            tuned[name] = rec
            done(f"tuned {name}", i, len(futs))
        for name in st.laws:
            rec = tuned[name]
            progress(f"  {name}: {rec['cruise_speed_m_s']:.4f} m/s over the tuning seeds, "
                     f"c_t {rec['c_t_N_per_m']:.3g} N/m, {rec['parameters']}")
        evals: dict[str, dict[int, dict]] = {n: {} for n in (*st.laws, NON_CAUSAL)}
        speeds: dict[tuple[str, int], np.ndarray] = {}
        _stage(ex, runs, key, [(n, s_) for s_ in st.seeds for n in st.laws],
               lambda n, s_: ex.submit(_evaluate, st, tuned[n], s_), evals, speeds, done)
        if st.non_causal:
            best = {s_: max(st.laws, key=lambda n: evals[n][s_]["mean_speed_m_s"])
                    for s_ in st.seeds}
            _stage(ex, runs, key, [(NON_CAUSAL, s_) for s_ in st.seeds],
                   lambda n, s_: ex.submit(_non_causal, st, tuned[best[s_]], s_), evals,
                   speeds, done)
    for name in (*st.laws, NON_CAUSAL):
        for seed, rec in sorted(evals[name].items()):
            progress(f"  seed {seed} {name}: {rec['mean_speed_m_s']:.4f} +- "
                     f"{rec['mean_speed_stderr_m_s']:.4f} m/s"
                     + (f" ({rec['status']})" if "status" in rec else ""))
    data = summarise(st, tuned, evals, speeds)
    _write_json(out / "prediction.json", data)
    from wave_actuator_ocp.result_dir import atomic_write
    atomic_write(out / "prediction.md", report_text(data))
    plot(data, out / "prediction.png")
    return data


def _stage(ex, runs: Path, key: dict, items: list[tuple[str, int]], submit, evals: dict,
           speeds: dict, done) -> None:
    """Run the (law, seed) ``items`` not on disk yet (``submit(law, seed)`` -> a future of
    (record, speeds)), each written as it finishes; then read every item back."""
    def paths(n: str, s_: int) -> tuple[Path, Path]:
        return runs / f"eval-{n}-{s_}.json", runs / f"eval-{n}-{s_}.npy"
    todo = [(n, s_) for n, s_ in items
            if _read_run(paths(n, s_)[0], key) is None or not paths(n, s_)[1].exists()]
    futs = [((n, s_), submit(n, s_)) for n, s_ in todo]
    for i, ((n, s_), fut) in enumerate(futs, 1):
        rec, sp = fut.result()
        js, npy = paths(n, s_)
        tmp = npy.with_suffix(".tmp.npy")
        np.save(tmp, sp)
        tmp.replace(npy)
        _write_json(js, {"settings": key, **rec})
        done(f"{n}, seed {s_}", i, len(futs))
    for n, s_ in items:
        js, npy = paths(n, s_)
        evals[n][s_] = _read_run(js, key)
        speeds[(n, s_)] = np.load(npy, allow_pickle=False)


def summarise(st: PredictionSettings, tuned: dict, evals: dict,
              speeds: dict[tuple[str, int], np.ndarray]) -> dict:
    """Per law: the mean over the realisations of its mean speed ± the standard error of that
    mean (between realisations) and each realisation's own; the paired differences."""
    names = [n for n in (*st.laws, NON_CAUSAL) if evals.get(n)]
    rows = {}
    for n in names:
        per = [evals[n][s]["mean_speed_m_s"] for s in st.seeds if s in evals[n]]
        se_within = [evals[n][s]["mean_speed_stderr_m_s"] for s in st.seeds if s in evals[n]]
        cw = [evals[n][s].get("capture_width_m") for s in st.seeds if s in evals[n]]
        k = len(per)
        rows[n] = {
            "mean_speed_m_s": float(np.mean(per)),
            "stderr_between_m_s": float(np.std(per, ddof=1) / math.sqrt(k)) if k > 1
            else math.nan,
            "stderr_within_m_s": float(math.sqrt(sum(e * e for e in se_within)) / k),
            "per_seed_m_s": per,
            "capture_width_m": float(np.mean([c for c in cw if c is not None]))
            if any(c is not None for c in cw) else math.nan,
            "status": [evals[n][s].get("status", "simulated") for s in st.seeds
                       if s in evals[n]],
        }
        if n in tuned:
            rows[n].update(c_t_N_per_m=tuned[n]["c_t_N_per_m"],
                           parameters=tuned[n]["parameters"],
                           tuning_speed_m_s=tuned[n]["cruise_speed_m_s"])
    pairs = []
    base = names[0]  # the first law of the settings (the paper rule by default)
    for a in names:
        for b in names:
            if a == b or (b != base and not (a == NON_CAUSAL)):
                continue
            per = [_paired(speeds[(a, s)], speeds[(b, s)]) for s in st.seeds
                   if (a, s) in speeds and (b, s) in speeds]
            if not per:
                continue
            m = [diff for diff, _ in per]
            k = len(m)
            pairs.append({"a": a, "b": b, "mean_difference_m_s": float(np.mean(m)),
                          "stderr_m_s": float(np.std(m, ddof=1) / math.sqrt(k)) if k > 1
                          else per[0][1],
                          "per_seed": [{"difference_m_s": diff, "stderr_m_s": se}
                                       for diff, se in per]})
    return {"settings": json.loads(json.dumps(asdict(st))), "laws": rows, "paired": pairs}


def report_text(data: dict) -> str:
    """prediction.md: the speeds table and the paired differences."""
    st = data["settings"]
    lines = [f"# What prediction is worth (the whole tank)", "",
             f"JONSWAP H_m0 {st['hm0_m']} m, T_p {st['tp_s']} s, gamma {st['gamma']}; "
             f"evaluation seeds {st['seeds']} x {st['duration_s']:g} s after a {st['ramp_s']:g} s "
             f"ramp; laws tuned on seeds {st['tune_seeds']} x {st['tune_duration_s']:g} s "
             f"({st['max_evals']} simulations each).", "",
             "| law | mean speed (m/s) | s.e. between seeds | s.e. within | c_t (N/m) | "
             "capture width (m) | per seed |", "|---|---|---|---|---|---|---|"]
    for n, r in data["laws"].items():
        ct = f"{r['c_t_N_per_m']:.3g}" if "c_t_N_per_m" in r else "(start law's)"
        lines.append(f"| {n} | {r['mean_speed_m_s']:.4f} | {r['stderr_between_m_s']:.4f} | "
                     f"{r['stderr_within_m_s']:.4f} | {ct} | {r['capture_width_m']:.3g} | "
                     + ", ".join(f"{v:.4f}" for v in r["per_seed_m_s"]) + " |")
    lines += ["", "Like for like (the same waves, speed series differenced sample by sample):",
              "", "| a − b | mean difference (m/s) | s.e. |", "|---|---|---|"]
    for p in data["paired"]:
        lines.append(f"| {p['a']} − {p['b']} | {p['mean_difference_m_s']:+.4f} | "
                     f"{p['stderr_m_s']:.4f} |")
    return "\n".join(lines) + "\n"


def plot(data: dict, path: Path) -> None:
    """The laws' mean speeds with their between-seed standard errors, and each seed's."""
    import matplotlib.pyplot as plt
    names = list(data["laws"])
    fig, ax = plt.subplots(figsize=(7, 3.8))
    for i, n in enumerate(names):
        r = data["laws"][n]
        ax.errorbar(i, r["mean_speed_m_s"], yerr=r["stderr_between_m_s"], fmt="o", capsize=4,
                    color="C0" if n != NON_CAUSAL else "C3")
        ax.plot([i] * len(r["per_seed_m_s"]), r["per_seed_m_s"], "x", color="0.5")
    ax.set_xticks(range(len(names)), names, rotation=15)
    ax.set_ylabel("mean speed with surge (m/s)")
    ax.set_title("tuned causal laws and the non-causal optimum (x: each realisation)")
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)


def main(argv: list[str] | None = None) -> int:
    """``python -m wave_actuator_ocp.studies.prediction OUT [--quick] [--workers N]``: exit 0
    when done, 2 with one line on a bad input, 130 on Ctrl-C (the runs finished so far are
    kept: a rerun resumes)."""
    import argparse
    ap = argparse.ArgumentParser(prog="prediction", description="what prediction is worth "
                                 "with the whole tank (module text of studies/prediction.py)")
    ap.add_argument("out", help="output folder (resumed when it holds this study's runs)")
    ap.add_argument("--quick", action="store_true",
                    help="one 120 s realisation, laws tuned on one 60 s one (a smoke run)")
    ap.add_argument("--workers", default="1", help="processes (default 1)")
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    st = PredictionSettings(seeds=(7,), duration_s=120.0, tune_seeds=(101,),
                            tune_duration_s=60.0, max_evals=6) if args.quick \
        else PredictionSettings()
    try:
        from wave_actuator_ocp.models.errors import check_int
        workers = check_int("workers", _int_or_text(args.workers), 1, 64)
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise InputError("out", "a folder (new, or this study's)", str(out))
        run_prediction_study(out, st, workers=workers)
    except InputError as exc:
        print(f"prediction: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"prediction: error: out: {exc.strerror or exc} ({exc.filename})", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("prediction: interrupted (the runs finished so far are kept; rerun to resume)",
              file=sys.stderr)
        return 130
    return 0


def _int_or_text(v: str):
    try:
        return int(v)
    except ValueError:
        return v


if __name__ == "__main__":
    raise SystemExit(main())
