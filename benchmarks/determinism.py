"""Can environment variables pin torch / NumPy to one numerical path, so that a run is bit-identical on
x86 CPUs of different ISA (AVX-512 vs AVX2-only)? Prints one JSON line per setting, then a JSON summary.

Each setting is a set of environment variables given to a fresh child interpreter (so they are in place
before torch, MKL, oneDNN and OpenBLAS load):

* ``ATEN_CPU_CAPABILITY`` — which of torch's compiled ATen kernel sets the dispatcher uses
  (``default`` = no explicit SIMD, ``avx2``, ``avx512``; never above what the CPU has);
* ``MKL_CBWR`` — oneMKL's conditional numerical reproducibility branch (torch's fp32 ``Linear`` is an
  MKL SGEMM): ``AVX2`` (documented: same results on every Intel CPU with AVX2, fixed thread count),
  ``COMPATIBLE`` (SSE2 without rcpps/rsqrtps), ``AUTO``, optional ``,STRICT``;
* ``ONEDNN_MAX_CPU_ISA`` — the highest ISA oneDNN's JIT may target (torch's Conv1d/Conv2d and nn.LSTM);
* ``OPENBLAS_CORETYPE`` / ``OPENBLAS_NUM_THREADS`` — kernel set and threads of NumPy's DYNAMIC_ARCH OpenBLAS;
* ``NPY_DISABLE_CPU_FEATURES`` / ``NPY_ENABLE_CPU_FEATURES`` — NumPy's own ufunc SIMD dispatch.

The child (``--child``) runs, each timed:

1. DQN on gymnasium CartPole-v1 with chapter 3's configuration (``priorlib.experiments.ch03.CONTROL["dqn"]``,
   RL-Zoo's hyperparameters, seed 0) for ``--steps`` steps (default 8000 instead of the default
   profile's 50 000), then 5 deterministic evaluation episodes seeded as ch03 does (10 000 + 1000·seed):
   sha256 of the policy's float32 parameters (q_net and q_net_target) and the mean return;
2. pure torch: a fixed-seed 64-64 MLP, 500 Adam steps on fixed random data (sha256 of its parameters);
   ATen elementwise / reduction ops (exp, tanh, sigmoid, sum, norm, softmax); a small Conv2d + Conv1d +
   LSTM model, 30 Adam steps, with oneDNN enabled (``onednn``) and disabled (``no_onednn``);
3. NumPy: ``np.linalg.solve`` and matmuls (OpenBLAS / LAPACK) on fixed random matrices, and NumPy ufuncs
   (exp, log1p, tanh, sin, sum); each repeated ``REPEATS`` times (hash checked stable, best time kept).

It also reports what actually took effect: torch's CPU capability, MKL's CNR branch
(``mkl_serv_cbwr_get`` in libtorch_cpu: 1 = CNR off, 2 AUTO, 3 COMPATIBLE, 10 AVX2), OpenBLAS's core type
and threads (threadpoolctl), NumPy's enabled dispatch targets and the variables the child saw. The
parameters are written to a temporary .npz so the parent can report the largest absolute parameter
difference from ``native`` and from ``pinned_avx2``.

The summary groups settings with identical hashes per part, and gives each setting's time against
``native`` measured in the same run (per part, the fastest of ``native``, ``native_repeat`` and
``native_end``, which also check same-machine reproducibility). ``late_*`` settings set the variables
from Python after ``import torch`` (before / after the first torch op), to test whether that is early
enough. Every child imports ``priorlib`` first, with ``PRIORLIB_NUMERICS=native`` so that priorlib's own
pinning (``priorlib.numerics``, where present) leaves the setting's environment alone;
``priorlib_default`` instead lets ``import priorlib`` pin what it pins by default. ``--probe`` runs one
extra short child with ``MKL_VERBOSE`` / ``ONEDNN_VERBOSE`` and counts, per part, the calls that reach
each library.

Run: ``.venv/bin/python benchmarks/determinism.py [--steps 8000] [--settings native,pinned_avx2] [--probe]``
(the full list with ``--probe`` takes about 5 minutes on 2 cores).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PINNED_AVX2 = {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "AVX2", "ONEDNN_MAX_CPU_ISA": "AVX2",
               "OPENBLAS_CORETYPE": "Haswell"}
NPY_NO_AVX512 = "X86_V4 AVX512_ICL AVX512_SPR"     # NumPy 2.4's x86 dispatch targets above X86_V3 (AVX2)
#: pinned_avx2, NumPy's ufuncs held to X86_V3 (AVX2; valid on any AVX2 CPU, unlike disabling AVX-512 names,
#: which warns where they are missing) and fixed thread counts (OpenBLAS defaults to one thread per core)
RECOMMENDED = PINNED_AVX2 | {"NPY_ENABLE_CPU_FEATURES": "X86_V3", "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}

#: name -> (environment set before the interpreter starts, environment set late by the child, when)
SETTINGS: dict[str, tuple[dict[str, str], dict[str, str], str]] = {
    "native": ({}, {}, ""),
    "native_repeat": ({}, {}, ""),
    "aten_avx2_only": ({"ATEN_CPU_CAPABILITY": "avx2"}, {}, ""),
    "mkl_cbwr_only": ({"MKL_CBWR": "AVX2"}, {}, ""),
    "mkl_cbwr_auto": ({"MKL_CBWR": "AUTO"}, {}, ""),
    "onednn_avx2_only": ({"ONEDNN_MAX_CPU_ISA": "AVX2"}, {}, ""),
    "openblas_haswell_only": ({"OPENBLAS_CORETYPE": "Haswell"}, {}, ""),
    "openblas_1thread": ({"OPENBLAS_NUM_THREADS": "1"}, {}, ""),
    "pinned_avx2": (dict(PINNED_AVX2), {}, ""),
    "pinned_avx2_strict": (PINNED_AVX2 | {"MKL_CBWR": "AVX2,STRICT"}, {}, ""),
    "pinned_avx2_npy": (PINNED_AVX2 | {"NPY_DISABLE_CPU_FEATURES": NPY_NO_AVX512}, {}, ""),
    "pinned_compatible": (PINNED_AVX2 | {"MKL_CBWR": "COMPATIBLE"}, {}, ""),
    "aten_default": ({"ATEN_CPU_CAPABILITY": "default"}, {}, ""),
    "recommended": (dict(RECOMMENDED), {}, ""),
    "recommended_strict": (RECOMMENDED | {"MKL_CBWR": "AVX2,STRICT"}, {}, ""),
    "recommended_compatible": (RECOMMENDED | {"MKL_CBWR": "COMPATIBLE"}, {}, ""),
    "late_after_import": ({}, {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "AVX2"}, "import"),
    "late_after_op": ({}, {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "AVX2"}, "op"),
    "priorlib_default": ({}, {}, ""),   # whatever `import priorlib` pins by default (priorlib.numerics), if anything
    "native_end": ({}, {}, ""),
}
NATIVE = ("native", "native_repeat", "native_end")     # the time baseline: per part, the fastest of these
#: variables the parent removes from the child's environment unless the setting gives them
CONTROLLED = ("ATEN_CPU_CAPABILITY", "MKL_CBWR", "ONEDNN_MAX_CPU_ISA", "DNNL_MAX_CPU_ISA", "OPENBLAS_CORETYPE",
              "NPY_DISABLE_CPU_FEATURES", "NPY_ENABLE_CPU_FEATURES", "MKL_ENABLE_INSTRUCTIONS",
              "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "PRIORLIB_NUMERICS", "MKL_VERBOSE",
              "ONEDNN_VERBOSE", "DNNL_VERBOSE")
PARTS = ("dqn_sha", "dqn_return", "mlp_sha", "torch_ops_sha", "onednn_sha", "no_onednn_sha", "numpy_sha",
         "numpy_ufunc_sha")
TIMES = ("dqn_s", "eval_us_per_step", "mlp_s", "onednn_s", "no_onednn_s", "torch_ops_s", "numpy_s", "numpy_ufunc_s",
         "child_wall_s")
MLP_STEPS = 500
EVAL_EPISODES = 5
CONV_STEPS = 30
REPEATS = 10                 # the short torch-op / NumPy parts run this many times (timed together; hash of the last)


# ---- child -------------------------------------------------------------------------------------------
def _sha(arrays) -> str:
    h = hashlib.sha256()
    for a in arrays:
        h.update(a.tobytes())
    return h.hexdigest()[:16]


def _mkl_branch(torch) -> int | None:
    """oneMKL's CNR branch as mkl_cbwr_get(MKL_CBWR_BRANCH) returns it (1 = CNR off, 2 AUTO, 3 COMPATIBLE,
    10 AVX2, 12 AVX512, 14 AVX512_E1; +0x10000 STRICT is not part of the branch)."""
    import ctypes
    try:
        lib = ctypes.CDLL(os.path.join(os.path.dirname(torch.__file__), "lib", "libtorch_cpu.so"))
        get = lib.mkl_serv_cbwr_get
    except (OSError, AttributeError):
        return None
    get.restype, get.argtypes = ctypes.c_int, [ctypes.c_int]
    return int(get(1))


def _mark(probe: bool, part: str) -> None:
    """In a probe child, a line that splits the libraries' verbose output (C stdio) by part."""
    if probe:
        import ctypes
        sys.stdout.flush()
        ctypes.CDLL(None).fflush(None)
        print(f"@@PART {part}", flush=True)


def _conv_lstm(torch, n_steps: int):
    """A small Conv2d + Conv1d + LSTM model, ``n_steps`` Adam steps on fixed data: (sha256, flat parameters)."""
    import numpy as np
    from torch import nn
    g = torch.Generator().manual_seed(2)
    img, scan = torch.randn(16, 3, 64, 64, generator=g), torch.randn(16, 1, 100, generator=g)
    seq, target = torch.randn(10, 16, 32, generator=g), torch.randn(16, 4, generator=g)
    torch.manual_seed(0)
    cnn = nn.Sequential(nn.Conv2d(3, 5, 5, stride=2), nn.ReLU(), nn.Conv2d(5, 10, 5, stride=2), nn.ReLU(),
                        nn.AdaptiveAvgPool2d(1), nn.Flatten())
    c1d = nn.Sequential(nn.Conv1d(1, 8, 5, stride=2), nn.ReLU(), nn.AdaptiveAvgPool1d(1), nn.Flatten())
    lstm, head = nn.LSTM(32, 32), nn.Linear(10 + 8 + 32, 4)
    mods = nn.ModuleList([cnn, c1d, lstm, head])
    opt = torch.optim.Adam(mods.parameters(), lr=1e-3)
    for _ in range(n_steps):
        h = torch.cat([cnn(img), c1d(scan), lstm(seq)[0][-1]], dim=1)
        loss = nn.functional.mse_loss(head(h), target)
        opt.zero_grad()
        loss.backward()
        opt.step()
    params = [p.detach().numpy() for p in mods.parameters()]
    return _sha(params), np.concatenate([p.ravel() for p in params])


def child(steps: int, npz: str | None, probe: bool) -> dict:
    t_start = time.perf_counter()
    late = json.loads(os.environ.pop("DETERMINISM_LATE_ENV", "{}"))
    when = os.environ.pop("DETERMINISM_LATE_WHEN", "")
    before = dict(os.environ)
    import priorlib  # noqa: F401  (first, as a real run does: it may pin numerics, see priorlib.numerics)
    set_by_priorlib = {k: v for k, v in os.environ.items() if before.get(k) != v}
    import torch
    if when == "op":
        torch.ones(40).exp().sum()
        a = torch.ones(8, 8)
        a @ a
    os.environ.update(late)

    import gymnasium as gym
    import numpy as np
    import threadpoolctl

    from priorlib.agents.training import evaluate, train_logged
    from priorlib.experiments.ch03 import CONTROL

    out: dict = {"import_s": round(time.perf_counter() - t_start, 3),
                 "env_seen": {k: os.environ[k] for k in CONTROLLED if k in os.environ},
                 "set_by_priorlib": set_by_priorlib}
    saved: dict[str, np.ndarray] = {}

    # 1. DQN on CartPole-v1, chapter 3's configuration, seed 0
    env_id, cfg, _ = CONTROL["dqn"]
    seed = 0
    t0 = time.perf_counter()
    model, episodes = train_logged(cfg, gym.make(env_id), steps, seed)
    log = episodes.arrays()
    out["dqn_s"] = round(time.perf_counter() - t0, 3)
    params = [p.detach().cpu().numpy().astype(np.float32) for p in model.policy.state_dict().values()]
    out["dqn_sha"] = _sha(params)
    out["dqn_train_returns_sha"] = _sha([np.asarray(log["returns"], dtype=np.float64)])
    out["dqn_train_episodes"] = int(len(log["returns"]))
    saved["dqn"] = np.concatenate([p.ravel() for p in params])
    t0 = time.perf_counter()
    ev = evaluate(model, gym.make(env_id), EVAL_EPISODES, seed=10_000 + 1_000 * seed, deterministic=True)
    out["eval_s"] = round(time.perf_counter() - t0, 3)
    out["dqn_return"] = ev["mean_return"]
    out["eval_us_per_step"] = round(1e6 * out["eval_s"] / sum(ev["lengths"]), 1)   # eval_s depends on episode lengths

    _mark(probe, "mlp")
    # 2. pure torch: a fixed-seed 64-64 MLP, 500 Adam steps on fixed random data
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    g = torch.Generator().manual_seed(0)
    x, y = torch.randn(256, 16, generator=g), torch.randn(256, 4, generator=g)
    torch.manual_seed(0)
    mlp = torch.nn.Sequential(torch.nn.Linear(16, 64), torch.nn.ReLU(), torch.nn.Linear(64, 64), torch.nn.ReLU(),
                              torch.nn.Linear(64, 4))
    opt = torch.optim.Adam(mlp.parameters(), lr=1e-3)
    for k in range(MLP_STEPS if not probe else 5):
        idx = torch.arange(k * 64 % 256, k * 64 % 256 + 64)
        loss = torch.nn.functional.mse_loss(mlp(x[idx]), y[idx])
        opt.zero_grad()
        loss.backward()
        opt.step()
    out["mlp_s"] = round(time.perf_counter() - t0, 3)
    mparams = [p.detach().numpy() for p in mlp.parameters()]
    out["mlp_sha"] = _sha(mparams)
    saved["mlp"] = np.concatenate([p.ravel() for p in mparams])

    z = torch.randn(100_003, generator=torch.Generator().manual_seed(1))
    shas, best = set(), float("inf")
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        ops = [z.exp(), z.tanh(), torch.sigmoid(z), z.sum().reshape(1), z.norm().reshape(1), z.softmax(0)]
        best = min(best, time.perf_counter() - t0)
        shas.add(_sha([o.numpy() for o in ops]))
    out["torch_ops_sha"] = _sha([o.numpy() for o in ops])
    out["torch_ops_stable"] = len(shas) == 1          # the same bits on every repetition in this process
    out["torch_ops_s"] = round(best, 5)               # best of REPEATS (short parts: robust to a busy core)

    _mark(probe, "conv_lstm")
    # 2b. oneDNN: torch's fp32 Conv1d / Conv2d and nn.LSTM run as oneDNN primitives (priorlib's CameraCNN /
    # LidarConv1D encoders, RecurrentPPO); then the same with torch.backends.mkldnn disabled (ATen + MKL paths)
    for key, enabled in (("onednn", True), ("no_onednn", False)):
        with torch.backends.mkldnn.flags(enabled=enabled):
            t0 = time.perf_counter()
            sha, flat = _conv_lstm(torch, CONV_STEPS if not probe else 2)
            out[f"{key}_sha"], out[f"{key}_s"] = sha, round(time.perf_counter() - t0, 3)
            saved[key] = flat

    _mark(probe, "numpy")
    # 3. NumPy: OpenBLAS / LAPACK, then NumPy's own ufunc loops
    rng = np.random.default_rng(0)
    A, B = rng.standard_normal((500, 500)), rng.standard_normal((500, 16))
    A32 = A.astype(np.float32)
    shas, best = set(), float("inf")
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        res = [np.linalg.solve(A, B), A @ A.T, A32 @ A32.T, A @ B[:, 0]]
        best = min(best, time.perf_counter() - t0)
        shas.add(_sha(res))
    out["numpy_sha"] = _sha(res)
    out["numpy_stable"] = len(shas) == 1
    out["numpy_s"] = round(best, 5)
    v = rng.standard_normal(100_003)
    v32 = v.astype(np.float32)
    shas, best = set(), float("inf")
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        uf = [np.exp(v), np.log1p(np.abs(v)), np.tanh(v), np.sin(v), np.sum(v).reshape(1), np.exp(v32),
              np.tanh(v32), np.sin(v32), np.sum(v32).reshape(1)]
        best = min(best, time.perf_counter() - t0)
        shas.add(_sha(uf))
    out["numpy_ufunc_sha"] = _sha(uf)
    out["numpy_ufunc_stable"] = len(shas) == 1
    out["numpy_ufunc_s"] = round(best, 5)

    # what took effect
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__
    out["cpu_capability"] = torch.backends.cpu.get_cpu_capability()
    out["mkl_cbwr_branch"] = _mkl_branch(torch)
    out["openblas_coretype"] = next((i.get("architecture") for i in threadpoolctl.threadpool_info()
                                     if i.get("internal_api") == "openblas"), None)
    out["openblas_threads"] = next((i.get("num_threads") for i in threadpoolctl.threadpool_info()
                                    if i.get("internal_api") == "openblas"), None)
    out["numpy_dispatch"] = [f for f in __cpu_dispatch__ if __cpu_features__.get(f)]
    if npz:
        np.savez(npz, **saved)
    out["child_wall_s"] = round(time.perf_counter() - t_start, 3)
    return out


# ---- parent ------------------------------------------------------------------------------------------
def run_setting(name: str, steps: int, tmp: Path, extra_env: dict[str, str] | None = None,
                probe: bool = False) -> tuple[dict, str]:
    early, late, when = SETTINGS[name]
    env = {k: v for k, v in os.environ.items() if k not in CONTROLLED}
    if name != "priorlib_default":
        env["PRIORLIB_NUMERICS"] = "native"     # `import priorlib` must not fill in what the setting leaves unset
    env.update(early)
    env.update(extra_env or {})
    if late:
        env["DETERMINISM_LATE_ENV"], env["DETERMINISM_LATE_WHEN"] = json.dumps(late), when
    npz = tmp / (f"{name}.npz" if not probe else "probe.npz")
    cmd = [sys.executable, os.path.abspath(__file__), "--child", "--steps", str(steps), "--npz", str(npz)]
    if probe:
        cmd.append("--probe-child")
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"setting {name} failed:\n{proc.stderr[-4000:]}")
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("{\"import_s\"")][-1]
    rec = {"setting": name, "env": early, "late_env": late or None, "late_when": when or None,
           **json.loads(line), "process_wall_s": round(wall, 3)}
    return rec, proc.stdout + proc.stderr


def probe(steps: int, tmp: Path) -> dict:
    """Which libraries the workload reaches: a short native run with MKL_VERBOSE and ONEDNN_VERBOSE on."""
    _, text = run_setting("native", steps, tmp, {"MKL_VERBOSE": "1", "ONEDNN_VERBOSE": "1"}, probe=True)
    parts: dict[str, list[str]] = {"dqn": []}
    cur = "dqn"
    for ln in text.splitlines():
        if ln.startswith("@@PART "):
            cur = ln.split()[1]
            parts[cur] = []
        else:
            parts[cur].append(ln)
    out: dict = {"probe_steps": steps}
    for part, lines in parts.items():
        mkl = [ln for ln in lines
               if ln.startswith("MKL_VERBOSE ") and re.match(r"[A-Z0-9_]+\(", ln.split(maxsplit=1)[1])]
        dnn = [ln for ln in lines if ln.startswith("onednn_verbose") and ",exec," in ln]
        funcs: dict[str, int] = {}
        for ln in mkl:
            f = ln.split()[1].split("(")[0]
            funcs[f] = funcs.get(f, 0) + 1
        prims: dict[str, int] = {}
        for ln in dnn:
            f = ln.split(",")
            prim = next((f[i + 1] for i in range(len(f) - 1) if f[i] == "cpu"), "?")
            prims[prim] = prims.get(prim, 0) + 1
        out[part] = {"mkl_functions": funcs, "onednn_primitives": prims}
    return out


def summarize(records: list[dict], tmp: Path) -> dict:
    import numpy as np
    by = {r["setting"]: r for r in records}
    groups = {}
    for part in PARTS:
        g: dict[str, list[str]] = {}
        for r in records:
            g.setdefault(str(r[part]), []).append(r["setting"])
        groups[part] = list(g.values())
    same_as = {r["setting"]: {ref: [p for p in PARTS if r[p] == by[ref][p]] for ref in ("native", "pinned_avx2")
                              if ref in by} for r in records}
    ratios = {}
    natives = [by[n] for n in NATIVE if n in by]
    if natives:
        base = {t: min(n[t] for n in natives) for t in TIMES}
        for r in records:
            ratios[r["setting"]] = {t: round(r[t] / base[t], 3) if base[t] else None for t in TIMES}
    diffs = {}
    for ref in ("native", "pinned_avx2"):
        if ref not in by:
            continue
        a = np.load(tmp / f"{ref}.npz")
        diffs[ref] = {}
        for r in records:
            b = np.load(tmp / f"{r['setting']}.npz")
            diffs[ref][r["setting"]] = {k: float(np.max(np.abs(a[k].astype(np.float64) - b[k]))) for k in a.files}
    return {"summary": True, "identical_groups": groups, "parts_equal_to": same_as,
            "time_ratio_vs_native": ratios, "time_baseline": "per part, the fastest of " + ", ".join(NATIVE),
            "max_abs_param_diff": diffs}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=8000, help="DQN training steps per child (default 8000)")
    ap.add_argument("--settings", default=",".join(SETTINGS), help="comma-separated subset of: " + ", ".join(SETTINGS))
    ap.add_argument("--probe", action="store_true", help="also count MKL / oneDNN calls in a short native run")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--probe-child", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--npz", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        print(json.dumps(child(args.steps, args.npz, args.probe_child)), flush=True)
        return
    names = [s for s in args.settings.split(",") if s]
    unknown = [s for s in names if s not in SETTINGS]
    if unknown:
        sys.exit(f"unknown settings {unknown}; available: {', '.join(SETTINGS)}")
    with tempfile.TemporaryDirectory(prefix="determinism_") as d:
        tmp = Path(d)
        records = []
        for name in names:
            rec, _ = run_setting(name, args.steps, tmp)
            records.append(rec)
            print(json.dumps(rec), flush=True)
        summary = summarize(records, tmp)
        summary["steps"] = args.steps
        if args.probe:
            summary["probe"] = probe(min(args.steps, 1500), tmp)
        print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
