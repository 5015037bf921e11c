"""Beyond one process: Hydra's submitit launcher, SLURM ranks, the DDP sampler, and a cache
shared by many processes at once. Everything here runs on the CPU; SLURM is faked with its
environment variables, the way ``srun`` sets them for each task."""

from __future__ import annotations

import importlib.util
import json
import multiprocessing as mp
import os
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from lightning.fabric.plugins.environments import SLURMEnvironment
from lightning.fabric.utilities import rank_zero as fabric_rank_zero
from lightning.pytorch.utilities import rank_zero as pytorch_rank_zero
from lightning_utilities.core import rank_zero as utils_rank_zero

import cache_workers
from helpers import CONF, compose_cfg
from sketchpatch.data.datasets import SeededSampler
from sketchpatch.data.mining import mine_exemplars
from sketchpatch.runtime.files import save_npy
from sketchpatch.training.trainer import build_trainer

TESTS = Path(__file__).resolve().parent
SRC = TESTS.parent / "src"
EXPERIMENTS = TESTS.parent / "experiments"
needs_submitit = pytest.mark.skipif(
    importlib.util.find_spec("hydra_plugins.hydra_submitit_launcher") is None,
    reason="hydra-submitit-launcher not installed (pip install -e '.[cluster]')",
)


def _env(**extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith(("SLURM_", "MASTER_"))}
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(SRC), env.get("PYTHONPATH")]))
    env["OMP_NUM_THREADS"] = "1"
    return {**env, **extra}


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _slurm_task_env(rank: int, ntasks: int, per_node: int, port: int) -> dict[str, str]:
    """The variables srun sets for task ``rank`` of ``ntasks`` (``per_node`` per node)."""
    return {
        "SLURM_JOB_ID": "4242",
        "SLURM_JOB_NAME": "sketchpatch",
        "SLURM_NTASKS": str(ntasks),
        "SLURM_NTASKS_PER_NODE": str(per_node),
        "SLURM_NNODES": str(ntasks // per_node),
        "SLURM_NODELIST": "127.0.0.1",
        "SLURM_PROCID": str(rank),
        "SLURM_LOCALID": str(rank % per_node),
        "SLURM_NODEID": str(rank // per_node),
        "MASTER_PORT": str(port),
    }


# -- 1. sweeps through Hydra's submitit launcher ----------------------------------------------
@needs_submitit
@pytest.mark.slow
def test_submitit_local_smoke_sweep_writes_both_checkpoints(tmp_path):
    sweep = tmp_path / "sweep"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "sketchpatch.train",
            "-m",
            "hydra/launcher=submitit_local",
            "experiment=smoke",
            "loss=recon,full",
            "preview.enabled=false",
            "trainer.enable_progress_bar=false",
            f"hydra.sweep.dir={sweep}",
            f"paths.cache_dir={tmp_path / 'cache'}",
            "hydra.launcher.timeout_min=10",
            "hydra.launcher.cpus_per_task=1",
            "hydra.launcher.tasks_per_node=1",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=_env(),
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Submitit 'local' sweep output dir" in proc.stdout + proc.stderr
    runs = {p.name.split("loss=")[1].split(",")[0]: p for p in sweep.glob("*_loss=*")}
    assert set(runs) == {"recon", "full"}
    for loss, run in runs.items():
        state = torch.load(run / "checkpoints" / "last.ckpt", weights_only=True)["state_dict"]
        assert any(k.startswith("discriminator.") for k in state) == (loss == "full")
    assert list((sweep / ".submitit").iterdir())  # the jobs ran through submitit
    # both jobs started at once on one cache: one complete patch file, no temp files
    assert [p.suffix for p in (tmp_path / "cache").iterdir()] == [".npy"]


# -- 2. SLURM: configs, ranks, a two-task DDP run ---------------------------------------------
@needs_submitit
def test_slurm_launcher_and_trainer_compose(monkeypatch):
    monkeypatch.setenv("SLURM_NTASKS_PER_NODE", "4")
    monkeypatch.setenv("SLURM_NNODES", "2")
    monkeypatch.setenv("SKETCHPATCH_SLURM_PARTITION", "gpu")
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(
            "train",
            ["hydra/launcher=slurm", "trainer=slurm", "experiment=paper", "style=beads"],
            return_hydra_config=True,
        )
    launcher = cfg.hydra.launcher
    assert launcher._target_.endswith("SlurmLauncher")
    assert launcher.partition == "gpu" and launcher.account is None
    assert launcher.tasks_per_node == launcher.gpus_per_node == 1
    assert cfg.trainer.devices == 4 and cfg.trainer.num_nodes == 2
    assert cfg.trainer.accelerator == "gpu" and cfg.trainer.strategy.startswith("ddp")
    assert cfg.trainer.max_epochs == 200 and cfg.model.generator.n_blocks == 9


def test_slurm_trainer_outside_slurm_is_one_device(tmp_path):
    cfg = compose_cfg("train", ["trainer=slurm"], tmp_path / "run", tmp_path / "c")
    assert cfg.trainer.devices == 1 and cfg.trainer.num_nodes == 1


def test_fake_slurm_task_maps_to_lightning_ranks(tmp_path, monkeypatch):
    # task 3 of 4, 2 per node: the second task on the second node
    for key, value in _slurm_task_env(3, 4, 2, 29500).items():
        monkeypatch.setenv(key, value)
    monkeypatch.setenv("SLURM_NODELIST", "gpu[07-08]")
    monkeypatch.setenv("MASTER_ADDR", "unset")
    monkeypatch.delenv("MASTER_ADDR")  # restored (removed) after the test
    # the DDP strategy sets the process-wide rank-zero flag to 3: put it back afterwards, or
    # later tests in this process would log nothing (loggers only write on rank 0)
    for module in (fabric_rank_zero, pytorch_rank_zero, utils_rank_zero):
        monkeypatch.setattr(module.rank_zero_only, "rank", module.rank_zero_only.rank)
    cfg = compose_cfg(
        "train",
        ["trainer=slurm", "trainer.accelerator=cpu", "~logger"],
        tmp_path / "run",
        tmp_path / "c",
    )
    trainer = build_trainer(cfg, output_dir=str(tmp_path / "run"))
    env = trainer.strategy.cluster_environment
    assert isinstance(env, SLURMEnvironment)
    assert (trainer.global_rank, trainer.local_rank, trainer.node_rank) == (3, 1, 1)
    assert trainer.world_size == 4 and trainer.num_nodes == 2 and trainer.num_devices == 2
    assert env.main_address == "gpu07" and env.main_port == 29500


def _probe(out: Path, n: int) -> list[dict]:
    """Two SLURM tasks of one node started the way srun starts them; their JSON records."""
    out.mkdir(parents=True)
    port = _free_port()
    procs = [
        subprocess.Popen(
            [sys.executable, str(TESTS / "slurm_rank_probe.py"), str(out), str(n)],
            env=_env(**_slurm_task_env(rank, 2, 2, port)),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        for rank in range(2)
    ]
    logs = [p.communicate(timeout=300)[0] for p in procs]
    for p, log in zip(procs, logs, strict=True):
        assert p.returncode == 0, log[-3000:]
    return [json.loads((out / f"rank{r}.json").read_text()) for r in range(2)]


@pytest.mark.slow
def test_two_slurm_tasks_gloo_disjoint_seeded_shards(tmp_path):
    n, batch = 43, 4  # odd: one item per epoch is left out so that the shards stay disjoint
    records = _probe(tmp_path / "probe", n)
    assert [r["rank"] for r in records] == [0, 1] and {r["world_size"] for r in records} == {2}
    assert {r["environment"] for r in records} == {"SLURMEnvironment"}
    assert {r["sampler"] for r in records} == {"SeededSampler"}  # not wrapped by Lightning
    for epoch in (0, 1):
        seen = [[tuple(item) for item in r["epochs"][str(epoch)]] for r in records]
        assert not set(seen[0]) & set(seen[1])
        for rank in (0, 1):
            # exactly the shard that the seed gives, recomputed here in another process
            # (so a rerun sees the same data): 21 items, 5 full batches of 4
            expected = SeededSampler(n, seed=7, num_replicas=2, rank=rank)
            expected.set_epoch(epoch)
            assert seen[rank] == list(expected)[: (n // 2) // batch * batch]
    assert records[0]["epochs"]["0"] != records[0]["epochs"]["1"]  # new order every epoch


FAKE_SRUN = """#!/bin/bash
# srun on one node: SLURM_NTASKS copies of the command, each with its task's variables
pids=()
for ((r = 0; r < SLURM_NTASKS; r++)); do
  SLURM_PROCID=$r SLURM_LOCALID=$r SLURM_NODEID=0 "$@" > "task$r.log" 2>&1 &
  pids+=($!)
done
rc=0
for p in "${pids[@]}"; do wait "$p" || rc=1; done
exit $rc
"""


@pytest.mark.slow
def test_sbatch_script_under_fake_srun_trains_two_gloo_ranks(tmp_path):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "srun").write_text(FAKE_SRUN)
    (bin_dir / "srun").chmod(0o755)
    env = _env(
        **_slurm_task_env(0, 2, 2, _free_port()),
        PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}",
        PYTHON=sys.executable,
        SKETCHPATCH_CACHE=str(tmp_path / "cache"),
    )
    proc = subprocess.run(
        [
            "bash",
            str(EXPERIMENTS / "cluster" / "train_ddp.sbatch"),
            "experiment=smoke",
            "preview.enabled=false",
            "trainer.accelerator=cpu",
            "trainer.max_epochs=1",
            "trainer.enable_progress_bar=false",
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=300,
    )
    logs = [(tmp_path / f"task{r}.log").read_text() for r in range(2)]
    assert proc.returncode == 0, "\n".join(log[-2000:] for log in logs)
    for rank, log in enumerate(logs):
        assert f"GLOBAL_RANK: {rank}, MEMBER: {rank + 1}/2" in log
    assert "distributed_backend=gloo" in logs[0]
    run = tmp_path / "outputs" / "train" / "slurm-4242"
    assert torch.load(run / "checkpoints" / "last.ckpt", weights_only=True)["global_step"] > 0
    assert [p.suffix for p in (tmp_path / "cache").iterdir()] == [".npy"]


@pytest.mark.slow
@needs_submitit
def test_paper_styles_script_composes_one_job_per_style(tmp_path):
    shim = tmp_path / "python"
    shim.write_text('#!/bin/bash\nprintf "%s\\n" "$@" > "$ARGV_OUT"\n')
    shim.chmod(0o755)
    argv_out = tmp_path / "argv.txt"
    env = _env(PYTHON=str(shim), ARGV_OUT=str(argv_out), GPUS="4")
    script = EXPERIMENTS / "cluster" / "paper_styles.sh"
    subprocess.run(["bash", str(script), "seed=1"], check=True, env=env, timeout=60)
    argv = argv_out.read_text().splitlines()
    assert argv[:3] == ["-m", "sketchpatch.train", "-m"]
    overrides = argv[3:]
    assert "style=hatched,beads,double,barbed" in overrides
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        for style in ("hatched", "barbed"):  # two of the sweep's points
            point = [f"style={style}" if o.startswith("style=") else o for o in overrides]
            cfg = compose("train", point, return_hydra_config=True)
            assert cfg.hydra.launcher._target_.endswith("SlurmLauncher")
            assert cfg.hydra.launcher.gpus_per_node == cfg.hydra.launcher.tasks_per_node == 4
            assert cfg.data.batch_size == 16 and cfg.model.generator.ngf == 64
            assert cfg.style.pattern == style and cfg.seed == 1


def test_seeded_sampler_shards_split_the_single_rank_order():
    for n, world in [(50, 1), (50, 2), (43, 2), (10, 4)]:
        single = list(SeededSampler(n, seed=3))
        shards = [list(SeededSampler(n, seed=3, num_replicas=world, rank=r)) for r in range(world)]
        assert {len(s) for s in shards} == {n // world}
        interleaved = [shards[i % world][i // world] for i in range(world * (n // world))]
        assert interleaved == single[: world * (n // world)]
    with pytest.raises(ValueError):
        SeededSampler(10, num_replicas=2, rank=2)


# -- 3. one cache, many processes at once -----------------------------------------------------
def test_concurrent_mine_cached_one_complete_file(tmp_path, paired_images):
    starts = 4
    ctx = mp.get_context("spawn")
    with ctx.Manager() as manager, ctx.Pool(starts) as pool:
        barrier = manager.Barrier(starts)  # one task per worker: all wait, then all go
        jobs = [(list(paired_images), tmp_path, barrier)] * starts
        paths = pool.starmap(cache_workers.mine_at_once, jobs)
    assert len(set(paths)) == 1
    assert [p.name for p in tmp_path.iterdir()] == [Path(paths[0]).name]  # no temp file left
    expected = mine_exemplars([paired_images], cache_workers.MINING)
    np.testing.assert_array_equal(np.load(paths[0]), expected)


def test_save_npy_concurrent_writers_readers_never_see_partial_files(tmp_path):
    path = tmp_path / "shared.npy"
    save_npy(np.zeros(cache_workers.SHAPE, np.uint8), path)
    ctx = mp.get_context("spawn")
    with ctx.Manager() as manager, ctx.Pool(4) as pool:
        barrier, done = manager.Barrier(4), manager.Event()
        readers = pool.starmap_async(cache_workers.read_until, [(path, barrier, done)] * 2)
        writers = pool.starmap_async(
            cache_workers.write_many, [(path, v, barrier) for v in (1, 2)]
        )
        writers.get(timeout=120)
        done.set()
        assert min(readers.get(timeout=120)) > 0
    assert [p.name for p in tmp_path.iterdir()] == [path.name]
    assert int(np.load(path)[0, 0]) in (1, 2)
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask  # as readable as any file (shared)
